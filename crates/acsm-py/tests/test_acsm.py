"""pytest for the acsm Python package: the Rust core against scipy.signal, the detector on
numpy profiles, simulate() against `acsm sim --summary-json`, sweeps, logs, typed errors."""
import json
import pathlib
import subprocess
import time

import numpy as np
import pytest
from scipy import signal

import acsm

ROOT = pathlib.Path(__file__).resolve().parents[3]
BIN = ROOT / "target" / "release" / "acsm"
RNG = np.random.default_rng(20261214)


@pytest.mark.parametrize("case", range(60))
def test_cheby1_and_sosfilt_match_scipy(case):
    order = int(RNG.integers(1, 9))
    ripple = float(RNG.uniform(0.05, 3.0))
    fs = float(RNG.uniform(10.0, 1000.0))
    cutoff = float(RNG.uniform(0.02, 0.45)) * fs
    ours = acsm.cheby1_sos(order, ripple, cutoff, fs)
    ref = signal.cheby1(order, ripple, cutoff, fs=fs, output="sos")
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-9)
    x = RNG.standard_normal(500)
    np.testing.assert_allclose(acsm.sosfilt(ours, x), signal.sosfilt(ref, x), rtol=0, atol=1e-9)


@pytest.mark.parametrize("case", range(40))
def test_butter_matches_scipy(case):
    order = int(RNG.integers(1, 9))
    fs = 33.0
    cutoff = float(RNG.uniform(0.3, 16.0))
    np.testing.assert_allclose(acsm.butter_sos(order, cutoff, fs), signal.butter(order, cutoff, fs=fs, output="sos"), rtol=0, atol=1e-9)


def test_sosfilt_takes_what_scipy_takes_with_axis_and_zi():
    """Issue #14: sosfilt rejected float32, ints, lists, strided slices and 2-D input and had
    no zi or axis. Against scipy.signal to 1e-12: every input kind, both axes of 2-D and the
    middle one of 3-D, zi in and zf out (chained halves equal one whole run), and
    sosfilt_zi."""
    sos = acsm.cheby1_sos(4, 0.5, 4.0, 33.0)
    rng = np.random.default_rng(7)
    base = rng.standard_normal((3, 240))
    inputs = [
        base[0],                                   # 1-D float64
        base[1].astype(np.float32),                # float32
        (base[2] * 100).astype(np.int32),          # ints
        list(base[0][:50]),                        # a list
        base[:, ::3][1],                           # a strided view
        base,                                      # 2-D
        np.asfortranarray(base),                   # 2-D, column-major
        base.T[::2],                               # 2-D, strided, transposed
    ]
    for x in inputs:
        xa = np.asarray(x)
        for axis in range(-xa.ndim, xa.ndim):
            got = acsm.sosfilt(sos, x, axis=axis)
            ref = signal.sosfilt(sos, xa, axis=axis)
            assert got.shape == ref.shape and got.dtype == np.float64
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(acsm.sosfilt_zi(sos), signal.sosfilt_zi(sos), rtol=0, atol=1e-12)
    # zi and zf: a 3-D input along its middle axis, started at rest on its first samples.
    x3 = rng.standard_normal((2, 150, 4))
    # zi: (sections,) + x3's shape with the axis replaced by 2 = (sections, 2, 2, 4).
    zi = signal.sosfilt_zi(sos)[:, None, :, None] * x3[None, :, :1, :]
    y, zf = acsm.sosfilt(sos, x3, axis=1, zi=zi)
    ry, rzf = signal.sosfilt(sos, x3, axis=1, zi=zi)
    np.testing.assert_allclose(y, ry, rtol=0, atol=1e-12)
    np.testing.assert_allclose(zf, rzf, rtol=0, atol=1e-12)
    # Two halves chained through zf are the whole.
    y1, z1 = acsm.sosfilt(sos, x3[:, :70], axis=1, zi=zi)
    y2, _ = acsm.sosfilt(sos, x3[:, 70:], axis=1, zi=z1)
    np.testing.assert_allclose(np.concatenate([y1, y2], axis=1), y, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="zi has shape"):
        acsm.sosfilt(sos, x3, axis=1, zi=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="axis 3"):
        acsm.sosfilt(sos, x3, axis=3)
    with pytest.raises(ValueError, match="numbers"):
        acsm.sosfilt(sos, ["a", "b"])


def test_bad_filter_parameters_raise_value_error():
    with pytest.raises(ValueError, match="order 9"):
        acsm.cheby1_sos(9, 0.5, 4.0, 33.0)
    with pytest.raises(ValueError, match="cutoff"):
        acsm.butter_sos(2, 20.0, 33.0)
    with pytest.raises(ValueError, match="6 columns"):
        acsm.sosfilt(np.zeros((1, 5)), np.zeros(3))
    with pytest.raises(ValueError, match="a0"):
        acsm.sosfilt(np.array([[1, 0, 0, 2, 0, 0.0]]), np.zeros(3))


SPACING = 75.0 / 511.0


def profile(centre_mm=None, width_mm=6.0, depth_mm=3.0, sigma=0.2, seed=0):
    """A rough surface (AR(1) texture, 2 mm correlation) with a box crack, built in numpy."""
    rng = np.random.default_rng(seed)
    rho = np.exp(-SPACING / 2.0)
    t = np.empty(512)
    t[0] = rng.standard_normal() * sigma
    for i in range(1, 512):
        t[i] = rho * t[i - 1] + np.sqrt(1 - rho * rho) * sigma * rng.standard_normal()
    x = (np.arange(512) - 255.5) * SPACING
    h = t + 0.03 * x
    if centre_mm is not None:
        h[np.abs(x - centre_mm) < width_mm / 2] -= depth_mm
    return h


def test_detector_on_numpy_profiles():
    for seed, centre in enumerate(np.linspace(-30, 30, 25)):
        c = acsm.detect_crack(profile(centre, seed=seed), SPACING)
        assert c is not None and abs(c["offset_mm"] - centre) <= SPACING, (centre, c)
        # depth_mm is the deepest point below the road beside the crack (issue #16): the
        # floor's own texture puts it up to about a millimetre below a 3 mm box's floor.
        assert abs(c["width_mm"] - 6.0) <= 2 * SPACING and 2.5 < c["depth_mm"] < 4.5
    flat = [acsm.detect_crack(profile(None, seed=100 + k), SPACING) for k in range(200)]
    # On this AR(1) texture (rough at every scale) the groove method reads a crack in about
    # 2 % of crack-free profiles (docs/results.md, issue #16: 216 of 10 000); the gradient
    # method in none.
    assert sum(c is not None for c in flat) <= 4
    gradient = [
        acsm.detect_crack(profile(None, seed=100 + k), SPACING, method="gradient")
        for k in range(200)
    ]
    assert all(c is None for c in gradient)
    h = profile(5.0, seed=3)
    h[::7] = np.nan
    assert abs(acsm.detect_crack(h, SPACING)["offset_mm"] - 5.0) <= 2 * SPACING
    with pytest.raises(ValueError, match="16"):
        acsm.detect_crack(np.zeros(4), SPACING)
    # Folded (the means of 2 or 4 points): the same cracks, placed within a spacing or two.
    for fold in (2, 4):
        for seed, centre in enumerate(np.linspace(-30, 30, 13)):
            c = acsm.detect_crack(profile(centre, seed=seed), SPACING, fold=fold)
            assert c is not None and abs(c["offset_mm"] - centre) <= 2 * SPACING, (fold, c)
    with pytest.raises(ValueError, match="fold"):
        acsm.detect_crack(profile(0.0), SPACING, fold=3)


def test_report_law_takes_the_listing_step():
    law = acsm.ReportLaw("gmf", phi0_deg=0.0)
    assert law.step(0.0, 0.0, 0.0, 5.0) == pytest.approx((10.0, 0.0, 0.0))
    x, y, h = law.step(10.0, 0.0, 0.0, 5.0)
    assert (x, y, h) == pytest.approx((20.0, 4.1, 0.0))
    with pytest.raises(ValueError, match="preset"):
        acsm.ReportLaw("kuka")


def test_tracker_and_kinematics():
    tr = acsm.PathTracker(0.0, 0.0, 0.0)
    x, y, h, state = tr.step((0.0, 0.0, 0.0), 3.0, (0.0, 0.0, 0.0))
    assert state == "following" and x > 10.0
    j = acsm.scara_inverse(400.0, 150.0, 0.3, "left")
    # The joint angles are single precision (issue #15, the M4F's FPU): the tool within 0.5 µm,
    # its heading exact (the wrist is taken in f64 from the other two).
    fx, fy, fh = acsm.scara_forward(*j)
    assert (fx, fy) == pytest.approx((400.0, 150.0), abs=5e-4) and fh == pytest.approx(0.3, abs=1e-9)
    with pytest.raises(ValueError, match="beyond the usable reach"):
        acsm.scara_inverse(700.0, 0.0, 0.0)
    s = acsm.SlideSolver()
    m = s.start(300.0, 200.0, 0.0)
    assert m["slide_mm"] == pytest.approx(300.0 - np.sqrt(561.0**2 - 200.0**2))
    s.step(310.0, 200.0, 0.0)
    with pytest.raises(ValueError, match="not monotonic"):
        s.step(290.0, 200.0, 0.0)


def test_simulate_agrees_with_the_cli(tmp_path):
    out = tmp_path / "s.json"
    for scenario, seed in (("turn45", 3), ("rough", 7)):
        subprocess.run([str(BIN), "sim", "--scenario", scenario, "--seed", str(seed), "--summary-json", str(out)], check=True, capture_output=True)
        cli = json.loads(out.read_text())
        summary, series = acsm.simulate(scenario=scenario, seed=seed)
        for k in ("completed", "rms_offset_mm", "max_offset_mm", "lost_events", "searches", "duration_s", "mean_speed_mm_s", "crack_length_mm", "cycles"):
            assert summary[k] == cli[k], k
        assert len(series["t_s"]) == cli["plant_steps"] and series["true_offset_mm"].max() == pytest.approx(cli["max_offset_mm"])


def test_simulate_takes_arrays_configs_and_refuses_bad_input():
    crack = np.array([[0.0, 0.0], [500.0, 0.0], [900.0, 100.0]])
    s, _ = acsm.simulate(crack=crack, config="[plant]\nspeed_mm_s = 300\n")
    assert s["completed"] and s["mean_speed_mm_s"] < 300.0
    with pytest.raises(ValueError, match="row 1"):
        acsm.simulate(crack=np.array([[0.0, 0.0], [0.0, 0.0]]))
    with pytest.raises(ValueError, match="sped"):
        acsm.simulate(scenario="straight", config="[plant]\nsped = 1\n")
    with pytest.raises(ValueError, match="unknown scenario"):
        acsm.simulate(scenario="moon")
    with pytest.raises(OSError):
        acsm.simulate(crack="/nonexistent/crack.csv")


def test_a_crack_is_checked_against_the_workspace_before_the_robot_moves():
    """Issue #12: a crack that leaves the workspace is followed to the edge and says where; one
    that turns back in x is refused before anything moves."""
    # y = 300 mm: the usable workspace ends at x = 615 + sqrt(561^2 - 300^2) = 1089 mm.
    edge = 615.0 + (561.0**2 - 300.0**2) ** 0.5
    s, series = acsm.simulate(crack=np.array([[0.0, 300.0], [700.0, 300.0], [1400.0, 300.0]]))
    assert s["completed"] and s["end_code"] == "workspace_edge", s
    assert abs(s["reachable_mm"] - edge) < 1.0 and s["crack_length_mm"] == 1400.0
    assert "1089" in s["workspace_exit"] and "y = 300" in s["workspace_exit"]
    assert series["x_mm"].max() <= edge + 0.5
    # All of it in: reachable is the whole length, no exit.
    s, _ = acsm.simulate(crack=np.array([[0.0, 300.0], [900.0, 300.0]]))
    assert s["reachable_mm"] == s["crack_length_mm"] and s["workspace_exit"] is None
    with pytest.raises(ValueError, match="turns back along x"):
        acsm.simulate(crack=np.array([[0.0, 0.0], [300.0, 100.0], [200.0, 250.0], [500.0, 300.0]]))


def test_the_workspace_by_region_and_a_path_checked_before_moving():
    s = acsm.SlideSolver()
    assert s.region(0.0, 0.0) == "arc" and s.region(-615.0, 50.0) == "a"
    assert s.region(-921.4, 257.1) == "b-left" and s.region(-921.4, -257.1) == "b-right"
    assert s.region(1300.0, 0.0) == "outside"
    r = s.check_path(np.array([[0.0, 300.0], [800.0, 300.0], [1400.0, 300.0]]))
    assert r["length_mm"] == 1400.0 and r["stop"]["vertex"] == 1
    assert abs(r["reachable_mm"] - (615.0 + (561.0**2 - 300.0**2) ** 0.5)) < 0.2
    assert "out of range" in r["stop"]["why"]
    assert s.check_path(np.array([[0.0, 300.0], [900.0, 300.0]]))["stop"] is None
    # Across region B lobe to lobe: the arm would have to change configuration.
    r = s.check_path(np.array([[-950.0, 257.0], [-900.0, -257.0]]), 2.0)
    assert "other arm configuration" in r["stop"]["why"]
    for bad in (np.zeros((1, 2)), np.zeros((3, 3)), np.array([[0.0, 0.0], [np.nan, 1.0]])):
        with pytest.raises(ValueError):
            s.check_path(bad)


def test_a_sweep_of_100_runs(capsys):
    calls = []
    t0 = time.perf_counter()
    runs = acsm.sweep(list(range(1, 101)), scenario="rough", progress=lambda d, n: calls.append((d, n)))
    sweep_s = time.perf_counter() - t0
    t1 = time.perf_counter()
    acsm.simulate(scenario="rough", seed=1)
    single_s = time.perf_counter() - t1
    assert len(runs) == 100 and calls[-1] == (100, 100)
    assert sum(r["completed"] for r in runs) >= 70
    # Seed order is kept: run k is seed k + 1.
    one, _ = acsm.simulate(scenario="rough", seed=5)
    assert runs[4]["rms_offset_mm"] == one["rms_offset_mm"]
    with capsys.disabled():
        print(f"\nsweep of 100 runs: {sweep_s:.3f} s; one run: {single_s * 1000:.1f} ms ({sweep_s / single_s:.0f}× one run)")


def test_read_mcap_gives_numpy_columns(tmp_path):
    log = tmp_path / "run.mcap"
    subprocess.run([str(BIN), "sim", "--scenario", "turn60", "--mcap", str(log)], check=True, capture_output=True)
    cols = acsm.read_mcap(log)
    off = cols["/lss/offset"]
    assert off["filtered_mm"].dtype == np.float64 and len(off["filtered_mm"]) == len(off["log_time_s"]) > 50
    assert np.all(np.diff(off["log_time_s"]) > 0)
    assert np.isfinite(cols["/tool/pose"]["pose.position.x"]).all()
    with pytest.raises(OSError):
        acsm.read_mcap(tmp_path / "missing.mcap")
    (tmp_path / "bad.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(ValueError, match="MCAP"):
        acsm.read_mcap(tmp_path / "bad.mcap")


def test_compare_sensor_reproduces_the_reports_ordering():
    f = acsm.compare_sensor("force", "kink")
    r = acsm.compare_sensor("relative", "kink")
    assert f["overshoot"] < 0.05 and r["overshoot"] > 2 * f["overshoot"]


def test_modes_1_and_3_run_with_the_scenario_s_vss_errors_and_match_the_cli(tmp_path):
    """simulate(mode=...) is `acsm sim --mode ...`, field by field, VSS/VOC errors included."""
    import json

    for mode in (1, 3):
        summary, series = acsm.simulate(scenario="voc-3in", mode=mode)
        assert summary["mode"] == mode and summary["completed"]
        assert summary["paths_received"] >= 2 and summary["searches"] >= 1
        out = tmp_path / f"m{mode}.json"
        subprocess.run(
            [str(BIN), "sim", "--allow-incomplete", "--scenario", "voc-3in", "--mode", str(mode), "--summary-json", str(out)],
            check=True,
            capture_output=True,
        )
        cli = json.loads(out.read_text())
        for k, v in summary.items():
            assert cli[k] == pytest.approx(v), k
    with pytest.raises(ValueError, match="modes are 1, 2 and 3"):
        acsm.simulate(mode=4)


def test_a_false_crack_ends_in_no_crack_in_every_mode():
    for mode in (1, 2, 3):
        s, _ = acsm.simulate(scenario="false-crack", mode=mode)
        assert not s["completed"] and s["end_code"] in ("icu_no_crack", "search_found_nothing"), (mode, s)
    runs = acsm.sweep([1, 2, 3], scenario="rough-voc", mode=3, threads=2)
    assert [r["mode"] for r in runs] == [3, 3, 3]


def test_the_configuration_s_mode_holds_when_no_mode_is_given():
    """Issue #14: a default mode=2 silently overrode `[supervisor] mode` of the config."""
    cfg = "[supervisor]\nmode = 3\n"
    s, _ = acsm.simulate(scenario="voc-1in", config=cfg)
    assert s["mode"] == 3
    assert [r["mode"] for r in acsm.sweep([1, 2], scenario="rough-voc", config=cfg, threads=2)] == [3, 3]
    # Given, the argument wins; neither given, Mode 2 (the configuration's default).
    assert acsm.simulate(scenario="voc-1in", config=cfg, mode=1)[0]["mode"] == 1
    assert acsm.simulate(scenario="voc-1in")[0]["mode"] == 2
    with pytest.raises(ValueError, match="modes are 1, 2 and 3"):
        acsm.sweep([1], mode=0)


def test_bad_values_raise_value_error_naming_them_never_panic():
    """Issue #11: SlideSolver and config errors raised PanicException; NaN passed through
    scara_inverse silently. Every bad value is a ValueError that names it."""
    for kw, name in [(dict(min_mm=600.0, max_mm=-600.0), "max_mm"), (dict(arc_radius_mm=float("nan")), "arc_radius_mm")]:
        with pytest.raises(ValueError, match=name):
            acsm.SlideSolver(**kw)
    for x, y, h in [(float("nan"), 0.0, 0.0), (400.0, float("inf"), 0.0), (400.0, 0.0, float("nan"))]:
        with pytest.raises(ValueError, match="not a finite number"):
            acsm.scara_inverse(x, y, h)
    for toml, key in [
        ("[law]\nmax_turn_per_step_deg = nan\n", "law.max_turn_per_step_deg"),
        ("[plant]\nspeed_mm_s = nan\n", "plant.speed_mm_s"),
        ("[plant]\ndamping = -1.0\n", "plant.damping"),
        ("[plant]\nmax_pending_moves = 1000000000\n", "plant.max_pending_moves"),
        ("[slide]\nmin_mm = 600.0\nmax_mm = -600.0\n", "slide.max_mm"),
        ("[supervisor]\nplausible_slope = -1.0\n", "supervisor.plausible_slope"),
    ]:
        with pytest.raises(ValueError, match=key.replace(".", r"\.")):
            acsm.simulate(scenario="straight", config=toml)


def test_render_road_gives_the_camera_image_and_vss_tiles_find_its_cracks(tmp_path):
    img, info = acsm.render_road("directions", seed=3, x_mm=0.0, lines=2000)
    assert img.dtype == np.uint8 and img.shape == (2000, 2304)
    assert img.flags["C_CONTIGUOUS"]
    assert info["pixel_mm"] == pytest.approx(25.4 / 16)
    truth = info["truth"]
    assert len(truth["i"]) > 10
    # The same seed, the same image; another seed, another.
    again, _ = acsm.render_road("directions", seed=3, x_mm=0.0, lines=2000)
    assert np.array_equal(img, again)
    assert not np.array_equal(img, acsm.render_road("directions", seed=4, x_mm=0.0, lines=2000)[0])
    # The report's detector has no 5 x 5 grid within two tiles of the image's ends.
    for detector, least in (("histogram", 0.7), ("bar", 0.9)):
        t = acsm.vss_tiles(img, detector=detector, y0_mm=info["y0_mm"])
        found = set(zip(t["i"].tolist(), t["j"].tolist()))
        near = sum(
            any((i + a, j + b) in found for a in (-1, 0, 1) for b in (-1, 0, 1))
            for i, j in zip(truth["i"].tolist(), truth["j"].tolist())
        )
        assert near >= least * len(truth["i"]), (detector, near, len(truth["i"]))
        assert t["direction"].dtype == np.uint8 and t["direction"].max() <= 7
        # Tile centres on the road: 50.8 mm apart, as the tiles.
        assert np.allclose(t["x_mm"], (t["i"] + 0.5) * 50.8)
    # A strided view (every other pixel across) is read as it is.
    half = acsm.vss_tiles(img[:, ::2], detector="bar")
    assert len(half["i"]) > 0
    # A road file, and bad input: ValueError naming the problem.
    road = tmp_path / "road.csv"
    road.write_text("feature,id,x_mm,y_mm\ncrack,a,100,0\ncrack,a,900,40\nlane,,1500,3657.6\n")
    img2, info2 = acsm.render_road(str(road), seed=1)
    assert img2.shape == (int(1500 / info2["pixel_mm"]), 2304) and len(info2["truth"]["i"]) >= 15
    with pytest.raises(ValueError, match="no built-in road"):
        acsm.render_road("motorway")
    with pytest.raises(ValueError, match="detector"):
        acsm.vss_tiles(img, detector="canny")
    with pytest.raises(ValueError, match="no 32 × 32 tile"):
        acsm.vss_tiles(np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match="vss.bar.low"):
        acsm.vss_tiles(img, detector="bar", config="[vss.bar]\nlow = -1\n")
    bad = tmp_path / "bad.csv"
    bad.write_text("feature,x_mm,y_mm\nstain,0,0\nstain,1,1\n")
    with pytest.raises(ValueError, match="line 2"):
        acsm.render_road(str(bad))


def test_vss_plan_gives_the_grid_the_tiles_and_the_icus_path():
    cfg = '[vss]\nsource = "image"\ndetector = "bar"\n'
    p = acsm.vss_plan(scenario="rough", seed=3, config=cfg)
    assert p["image"].shape == (48 * 32, 24 * 32) and p["plan_error"] is None
    # The path runs along the crack: every path point within a tile of the centreline.
    crack = p["crack_mm"]
    for x, y in p["path_mm"]:
        d = np.min(np.hypot(crack[:, 0] - x, crack[:, 1] - y))
        assert d < 50.8, (x, y, d)
    assert len(p["path_mm"]) >= 10
    # A sealed crack alone: the bar filter sees no crack, the ICU plans no path.
    sealed = np.array([[0.0, 0.0, 0.0], [900.0, 20.0, 0.0]])
    q = acsm.vss_plan(crack=sealed, config=cfg)
    assert q["plan_error"] and len(q["path_mm"]) == 0
