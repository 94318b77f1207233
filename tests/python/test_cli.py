"""The CLI's outside contracts (issue #14): `-` writes a JSON file to standard output (the
human summary then goes to stderr), the sweep's aggregate JSON, and every subcommand's help
has text for every flag and ends with an example."""
import json
import pathlib
import re
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "acsm"


def run(*args):
    return subprocess.run([str(BIN), *args], check=True, capture_output=True, text=True)


def test_sim_summary_json_to_stdout_is_json_alone():
    r = run("sim", "--scenario", "straight", "--summary-json", "-")
    s = json.loads(r.stdout)
    assert s["completed"] is True and s["crack_length_mm"] > 0
    assert "acsm sim" in r.stderr and "true offset" in r.stderr


def test_sweep_writes_its_aggregate_and_jsonl_to_stdout():
    r = run("sweep", "--scenario", "straight", "--seeds", "3", "--summary-json", "-")
    s = json.loads(r.stdout)
    assert s["completed"] == 3 and s["seeds"] == 3 and s["mode"] == 2
    assert s["max_offset_mm"]["median"] <= s["max_offset_mm"]["worst"]
    assert "acsm sweep" in r.stderr
    r = run("sweep", "--scenario", "straight", "--seeds", "2", "--first-seed", "5", "--jsonl", "-")
    lines = [json.loads(l) for l in r.stdout.splitlines()]
    assert [l["seed"] for l in lines] == [5, 6] and all(l["summary"]["completed"] for l in lines)


def test_every_flag_has_help_and_every_subcommand_an_example():
    top = run("--help").stdout
    subs = re.findall(r"^  ([a-z-]+)\s{2,}\S", top.split("Commands:")[1].split("Options:")[0], re.M)
    subs = [c for c in subs if c != "help"]
    assert {"sim", "sweep", "follow", "rig", "icu", "lss-serve", "config"} <= set(subs), subs
    for c in subs:
        h = run(c, "--help").stdout
        assert re.search(r"^Examples?", h, re.M), f"{c}: no example"
        options = h.split("Options:")[1] if "Options:" in h else ""
        # Each option line, with its help on the same line or the next ones (clap wraps).
        blocks = re.split(r"\n(?=\s+(?:-\w, )?--)", options.split("\nExample")[0])
        for b in blocks:
            m = re.match(r"\s+(?:-\w, )?(--[\w-]+)(?: <[^>]+>)?\s*(.*)", b, re.S)
            if m:
                assert m.group(2).strip(), f"{c} {m.group(1)}: no help text"


def test_vss_scores_both_detectors_and_writes_the_images(tmp_path):
    png, overlay = tmp_path / "road.png", tmp_path / "tiles.png"
    r = run("vss", "--road", "directions", "--seed", "3", "--png", str(png),
            "--overlay", str(overlay), "--overlay-scale", "4", "--summary-json", "-")
    s = json.loads(r.stdout)
    assert s["lines"] == int(20000 / (25.4 / 16)) and s["pixels"] == 2304
    assert s["truth_tiles"] > 100
    bar, hist = s["detectors"]["bar"], s["detectors"]["histogram"]
    assert bar["recall"] > 0.95 and bar["precision"] > 0.95
    assert 0.5 < hist["recall"] <= 1.0 and hist["false_tiles_per_m"] >= 0
    assert s["render_lines_per_s"] > 0 and "acsm vss" in r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert overlay.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_vss_refuses_a_bad_road_file_and_an_unknown_road_by_name(tmp_path):
    bad = tmp_path / "road.csv"
    bad.write_text("feature,id,x_mm,y_mm\nstain,a,0,0\nstain,a,10,10\n")
    r = subprocess.run([str(BIN), "vss", "--road-file", str(bad)], capture_output=True, text=True)
    assert r.returncode != 0 and "line 2" in r.stderr and "polygon" in r.stderr, r.stderr
    r = subprocess.run([str(BIN), "vss", "--road", "motorway"], capture_output=True, text=True)
    assert r.returncode != 0 and "no built-in road" in r.stderr and "lane" in r.stderr


def test_sim_follows_the_crack_of_a_road_file_past_paint_and_a_stain(tmp_path):
    """Issue #13: a road file's marks lie beside the crack for the LSS (paint raised 2.5 mm,
    a stain not there) and for the camera; the crack is followed as from a crack file."""
    road = tmp_path / "road.csv"
    road.write_text(
        "feature,id,x_mm,y_mm,width_mm,depth_mm,shade\n"
        "crack,c,0,0,6,10,\ncrack,c,500,30,6,10,\ncrack,c,1000,0,6,10,\n"
        "paint,p,-200,65,80,2.5,\npaint,p,1300,65,80,2.5,\n"
        "stain,s,300,-60,,,0.4\nstain,s,600,-60,,,\nstain,s,600,80,,,\nstain,s,300,80,,,\n"
    )
    plain = tmp_path / "crack.csv"
    plain.write_text("x_mm,y_mm\n0,0\n500,30\n1000,0\n")
    cfg = tmp_path / "image.toml"
    cfg.write_text('[vss]\nsource = "image"\ndetector = "bar"\n')
    for mode, extra in (("2", []), ("3", ["--config", str(cfg)])):
        s = json.loads(run("sim", "--crack", str(road), "--mode", mode, *extra,
                           "--summary-json", "-").stdout)
        assert s["completed"] and s["max_offset_mm"] < 12.7, (mode, s)
    # The marks change what the sensors see, not which crack is followed.
    a = json.loads(run("sim", "--crack", str(road), "--summary-json", "-").stdout)
    b = json.loads(run("sim", "--crack", str(plain), "--summary-json", "-").stdout)
    assert a["crack_length_mm"] == b["crack_length_mm"]
    two = tmp_path / "two.csv"
    two.write_text("feature,id,x_mm,y_mm\ncrack,a,0,0\ncrack,a,900,0\ncrack,b,0,300\ncrack,b,900,300\n")
    r = subprocess.run([str(BIN), "sim", "--crack", str(two)], capture_output=True, text=True)
    assert r.returncode != 0 and "one crack to follow, not 2" in r.stderr, r.stderr


def test_sim_exit_status_says_whether_the_run_completed(tmp_path):
    """Issue #12: `acsm sim` exits 3 when the run does not complete (documented in --help),
    0 with --allow-incomplete; a crack that leaves the workspace is followed to the edge and
    completes; one that turns back in x is bad input (1), named."""
    r = subprocess.run([str(BIN), "sim", "--scenario", "false-crack"], capture_output=True, text=True)
    assert r.returncode == 3 and "did not complete" in r.stderr, (r.returncode, r.stderr)
    r = subprocess.run([str(BIN), "sim", "--scenario", "false-crack", "--allow-incomplete"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    helptext = subprocess.run([str(BIN), "sim", "--help"], capture_output=True, text=True).stdout
    assert "Exit status" in helptext and "--allow-incomplete" in helptext
    part = tmp_path / "part.csv"
    part.write_text("x_mm,y_mm\n0,300\n700,300\n1400,300\n")
    s = json.loads(run("sim", "--crack", str(part), "--summary-json", "-").stdout)
    assert s["completed"] and s["end_code"] == "workspace_edge" and s["reachable_mm"] < 1090, s
    back = tmp_path / "back.csv"
    back.write_text("x_mm,y_mm\n0,0\n300,100\n200,250\n500,300\n")
    r = subprocess.run([str(BIN), "sim", "--crack", str(back)], capture_output=True, text=True)
    assert r.returncode == 1 and "turns back along x" in r.stderr and "vertex 1" in r.stderr, r.stderr
    # A sweep exits 0 with lost runs (they are counted), non-zero if a run errs.
    r = subprocess.run([str(BIN), "sweep", "--scenario", "false-crack", "--seeds", "2"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_lss_spectrum_is_scipy_s_periodogram_and_recommends_a_filter(tmp_path):
    """Issue #14 bring-up (§4.7.4): `acsm lss-spectrum` and `acsm.lss_spectrum` give the
    periodogram scipy gives of the same offsets (the longest stretch with a crack in view,
    resampled at the profile rate), and a cutoff and order whose Chebyshev I rejects the
    asked dB at twice the cutoff (checked with scipy's own design)."""
    import numpy as np
    from scipy import signal
    import acsm
    log = tmp_path / "r.mcap"
    run("sim", "--scenario", "rough", "--seed", "3", "--mcap", str(log))
    j = json.loads(run("lss-spectrum", str(log), "--rejection-db", "30", "--summary-json", "-",
                       "--plot", str(tmp_path / "s.svg")).stdout)
    py = acsm.lss_spectrum(str(log), rejection_db=30.0)
    r = j["recommendation"]
    assert r["order"] == py["order"] and r["cutoff_hz"] == py["cutoff_hz"]
    assert "[filter]" in j["filter_toml"] and f"order = {r['order']}" in j["filter_toml"]
    assert (tmp_path / "s.svg").read_text().rstrip().endswith("</svg>")
    # The same stretch, resampled, through scipy.
    off = acsm.read_mcap(str(log))["/lss/offset"]
    t, x = off["log_time_s"], off["raw_mm"]
    fin = np.isfinite(x)
    period = np.median(np.diff(t))
    best, cur = [], []
    for k in range(len(t)):
        if fin[k] and cur and t[k] - t[cur[-1]] <= 3 * period:
            cur.append(k)
        else:
            best = max(best, cur, key=len)
            cur = [k] if fin[k] else []
    best = max(best, cur, key=len)
    tt = t[best[0]] + period * np.arange(int(np.floor((t[best[-1]] - t[best[0]]) / period)) + 1)
    xs = np.interp(tt, t[best], x[best])
    f, p = signal.periodogram(xs, fs=1 / period, window="hann", detrend="linear")
    assert len(f) == len(py["freq_hz"]) == j["spectrum"]["samples"] // 2 + 1
    np.testing.assert_allclose(py["freq_hz"], f, rtol=1e-9)
    np.testing.assert_allclose(py["psd_mm2_hz"], p, rtol=1e-6, atol=1e-12 * p.max())
    sos = signal.cheby1(r["order"], 0.5, r["cutoff_hz"], fs=1 / period, output="sos")
    _, h = signal.sosfreqz(sos, worN=[r["rejection_at_hz"]], fs=1 / period)
    assert -20 * np.log10(abs(h[0])) >= 30.0 - 1e-6
    assert abs(-20 * np.log10(abs(h[0])) - r["rejection_db"]) < 1e-6
    if r["order"] > 1:
        sos = signal.cheby1(r["order"] - 1, 0.5, r["cutoff_hz"], fs=1 / period, output="sos")
        _, h = signal.sosfreqz(sos, worN=[r["rejection_at_hz"]], fs=1 / period)
        assert -20 * np.log10(abs(h[0])) < 30.0


def test_identify_recovers_a_robot_from_its_log_and_its_plant_section_runs(tmp_path):
    """Issue #14 bring-up (§4.4.1, §4.7.1): a robot unlike the defaults (ωn 150 rad/s,
    ζ 0.45, 500 mm/s, 3000 mm/s², 8 ms dead time) logged by `acsm sim --mcap`; `acsm
    identify` and `acsm.identify_plant` recover it within 5 %, and the `[plant]` section it
    prints is a config `acsm sim` runs. The move-time law for a long move is about d/v + v/a
    (the interpolator, stepped at 1 ms, starts braking on the step it must: 3 % sooner)."""
    import acsm
    robot = tmp_path / "robot.toml"
    robot.write_text("[plant]\nnatural_frequency_rad_s = 150.0\ndamping = 0.45\n"
                     "speed_mm_s = 500.0\naccel_mm_s2 = 3000.0\ndead_time_s = 0.008\n")
    log = tmp_path / "r.mcap"
    run("sim", "--scenario", "wandering", "--seed", "2", "--config", str(robot), "--mcap", str(log))
    j = json.loads(run("identify", str(log), "--summary-json", "-").stdout)
    fit = j["fit"]
    for key, want in [("natural_frequency_rad_s", 150.0), ("damping", 0.45),
                      ("speed_mm_s", 500.0), ("accel_mm_s2", 3000.0)]:
        assert abs(fit[key] - want) <= 0.05 * want, (key, fit)
    assert abs(fit["dead_time_s"] - 0.008) <= 0.002 and fit["max_pending_moves"] == 2, fit
    long = [m["time_s"] for m in j["move_times_s"] if m["distance_mm"] == 100.0][0]
    assert abs(long - (100.0 / 500.0 + 500.0 / 3000.0 + 0.008)) <= 0.05 * long, long
    py = acsm.identify_plant(str(log))
    assert abs(py["natural_frequency_rad_s"] - fit["natural_frequency_rad_s"]) < 1e-9
    section = tmp_path / "fitted.toml"
    section.write_text(j["plant_toml"])
    again = json.loads(run("sim", "--scenario", "wandering", "--seed", "2", "--config", str(section),
                           "--summary-json", "-").stdout)
    assert again["completed"], again
    bad = subprocess.run([str(BIN), "identify", str(robot)], capture_output=True, text=True)
    assert bad.returncode != 0 and "robot.toml" in bad.stderr, bad
