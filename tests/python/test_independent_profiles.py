"""The crack detector on profiles from a second, independent generator
(`profile_physics.py`: spectral and aggregate textures, ray-cast occlusion, sections and
sensor effects the Rust emulator does not make; issue #16). Seeds 1–100 of each family, a
set the detector's rules were not chosen on; the bounds are what it reaches there less a
margin, so that a change that loses ground on data it was not tuned to fails here. What it
does not reach yet is asserted as the limit it has (a raised band's edge, a hairline crack
the camera cannot see into): `docs/results.md`, "Independent profiles"."""

import numpy as np
import pytest

import acsm
import profile_physics as pp

SEEDS = range(1, 101)


@pytest.fixture(scope="module")
def groove():
    return pp.measure(lambda h, s: acsm.detect_crack(h, s), SEEDS)


@pytest.fixture(scope="module")
def gradient():
    return pp.measure(lambda h, s: acsm.detect_crack(h, s, method="gradient"), SEEDS,
                      families=list(pp.CRACK_FAMILIES))


def rate(r: dict, key: str) -> float:
    return r[key] / r["n"]


# Sloped walls, steep walls, broken walls, a fault and a raised floor on dense-asphalt
# macrotexture; a fine texture; other sensors' points; a worse sensor.
@pytest.mark.parametrize("family,at_least", [
    ("v-spectral", 0.95), ("u-spectral", 0.95), ("trapezoid-spectral", 0.95),
    ("asymmetric-spectral", 0.93), ("raveled-spectral", 0.95), ("faulted-spectral", 0.90),
    ("debris-spectral", 0.80), ("any-fine", 0.97), ("any-long-wave", 0.93),
    ("any-spectral-256", 0.90), ("any-spectral-1023", 0.93),
    # Rolled 4–10°: 84 of these 100 until a jump of the opening one line fits the road
    # through was a roll's, not a step's (session 22), 90 since.
    ("any-spectral-rolled", 0.88), ("any-spectral-bowed", 0.88),
    ("any-spectral-rough-sensor", 0.90), ("any-chip-seal", 0.88),
    # Open graded: 82 of these 100 until a coarse texture's spread stood for a binder floor
    # (session 21), 90 since.
    ("any-open-graded", 0.86), ("any-tined", 0.75),
])
def test_cracks_of_the_independent_families_are_found(groove, gradient, family, at_least):
    g = groove[family]
    assert rate(g, "found") >= at_least, f"{family}: {g['found']} of {g['n']}"
    # Where it finds a crack it finds it where it is: within ½ in (12.7 mm) always, and
    # the median within 1.5 mm.
    assert g["errors"].max() <= 12.7 / 2 and np.median(g["errors"]) <= 1.5
    # And it finds more than the method it replaced.
    assert g["found"] > gradient[family]["found"]


# A hairline crack (1–2 mm wide, up to 12 mm deep) is mostly in the camera's shadow: its
# floor is no reading, and bridged over by a line it is gone. Half were found (as many as
# the gradient method) until a shadow was looked at again held at its floor's level where
# nothing else was found (session 28): three in four since, the limit this asserts.
def test_a_hairline_crack_in_the_cameras_shadow_is_found_three_times_in_four(groove, gradient):
    assert rate(groove["hairline-spectral"], "found") >= 0.65
    assert groove["hairline-spectral"]["found"] > gradient["hairline-spectral"]["found"]


@pytest.mark.parametrize("family,at_most", [
    ("none-spectral", 0.02), ("none-fine", 0.01), ("none-chip-seal", 0.01),
    ("none-open-graded", 0.02), ("none-tined", 0.03), ("none-spectral-rough-sensor", 0.05),
    ("none-spectral-rolled", 0.03),
    ("flush-seal", 0.05), ("none-long-wave", 0.10),
])
def test_crack_free_profiles_of_the_independent_families_read_few_cracks(groove, family, at_most):
    g = groove[family]
    assert rate(g, "false") <= at_most, f"{family}: {g['false']} of {g['n']} read a crack"


# The lower road beside a raised band that runs out of view (an overbanded seal's edge) is,
# in one profile, what a crack the view cuts is: 35–40 % read one (session 20), 15–17 % since
# no notch's spread is measured on a coating (session 21; 12 of these 100), 10–14.5 % since
# a notch at the foot of a raised edge is measured from the road it lies in and a coating
# is no road for the floor test (session 22; 7 of these 100), 5–6 % since a coating the
# block test finds beside a cut crack's wall is that coating's edge and a coating is told
# from its pavement better (session 25; 2 of these 100). The limit this asserts; telling the rest apart needs the profiles before and after
# (the band's edge never shows a second wall).
def test_the_edge_of_an_overband_reads_as_a_cut_crack_at_most_once_in_12(groove):
    assert rate(groove["overband"], "false") <= 0.08


# A road that bows 0.5–2 mm from the middle of the view to its ends (an uncalibrated lens,
# a rut's curvature) left a wide shallow valley under the opening's flat element, and the
# ends of a droop read as cracks the view cuts: 10–12.5 % false on 200 seeds. A plain fitted
# curvature taken out first had cost the emulator's families 30–40 cracks and 15–22 false
# readings in 1 000 (the curvature fitted to a coarse texture's stones is theirs); a bow is
# taken out since session 23 only where a parabola through the road's tops is clean, has no
# edge in view and holds to both ends: 2.5–3.5 % false, the emulator's families as before.
def test_a_bowed_road_reads_a_crack_at_most_once_in_16(groove):
    assert rate(groove["none-spectral-bowed"], "false") <= 0.06


def test_the_generator_is_physical():
    """The generator's own claims: a crack at least 3 texture RMS deep with walls of slope
    0.2 or more; the occlusion hides only what lies below the camera's ray."""
    for name, make in pp.CRACK_FAMILIES.items():
        for seed in range(1, 6):
            c = make(np.random.default_rng([pp.hash_name(name), seed]))
            t = c.truth
            assert t.depth_mm >= 3 * t.texture_rms_mm - 1e-9 and t.slope >= 0.2 - 1e-9, name
            assert np.isfinite(c.heights_mm).sum() > len(c.heights_mm) // 2, name
    # A vertical step seen from the low side hides the low road next to it, as deep as the
    # step times tan(camera angle) — and from the high side hides nothing.
    x, dx = pp.fine_grid(512)
    z = np.where(x > 0, 0.0, -5.0)
    for side, hidden in [(1.0, True), (-1.0, False)]:
        s = pp.Sensor(spot_mm=0.0, camera_deg=30.0, camera_side=side, noise_mm=0.0)
        h = pp.look(np.random.default_rng(1), x, z, 512, s)
        xs = x[::pp.FINE]
        shadow = np.isnan(h) & (xs < 0)
        if hidden:
            width = shadow.sum() * 75.0 / 511
            assert abs(width - 5.0 * np.tan(np.radians(30.0))) < 0.3
        else:
            assert not np.isnan(h).any()


def test_the_confidence_is_calibrated_on_the_independent_profiles(groove):
    """Issue #16's calibrated confidence on profiles its table was not measured on (the
    knots come from the emulator's families, seeds 1–1000): the readings under 0.98 — the
    weak routes and the low scores, an eighth of them — were the crack as often as their
    mean confidence says, within 2 points (seeds 1–100: 0.924 against 93.5 % of 230;
    session 16's table, before session 31, read 0.957 against 92.9 % of 183)."""
    uncertain = [(c, y) for f in groove.values() for c, y in f["readings"] if c < 0.98]
    assert len(uncertain) >= 150, len(uncertain)
    mean = np.mean([c for c, _ in uncertain])
    share = np.mean([y for _, y in uncertain])
    assert abs(mean - share) <= 0.02, (mean, share, len(uncertain))
