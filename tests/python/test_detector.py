"""The crack detector's Python face (issue #16): its conventions, its parameter checks, and
that it finds a sloped-wall V groove the gradient detector missed."""

import math

import numpy as np
import pytest

import acsm

SPACING = 75.0 / 511.0
X = (np.arange(512) - 255.5) * SPACING


def v_groove(centre_mm: float, width_mm: float, depth_mm: float) -> np.ndarray:
    """A V groove on a flat road with 0.02 mm noise (issue #16's failing case: 17 mm wide,
    8.8 mm deep, wall slope 1.04)."""
    rng = np.random.default_rng(7)
    h = rng.normal(0.0, 0.02, 512)
    d = np.abs(X - centre_mm)
    return h - np.where(d < width_mm / 2, depth_mm * (1 - d / (width_mm / 2)), 0.0)


def test_a_v_groove_is_found_where_it_is_and_the_gradient_detector_misses_it():
    h = v_groove(12.0, 17.0, 8.8)
    c = acsm.detect_crack(h, SPACING)
    assert c is not None
    # Left of the heading is positive offset; the width is at half depth (half a V's).
    assert abs(c["offset_mm"] - 12.0) < 0.15
    assert abs(c["width_mm"] - 8.5) < 0.5
    assert abs(c["depth_mm"] - 8.8) < 0.3
    assert 0.9 <= c["confidence"] <= 1.0 and c["score"] > 10
    assert acsm.detect_crack(h, SPACING, method="gradient") is None


def test_the_sign_of_the_offset_follows_the_side():
    for centre in (-20.0, 20.0):
        c = acsm.detect_crack(v_groove(centre, 8.0, 4.0), SPACING)
        assert c is not None and math.copysign(1.0, c["offset_mm"]) == math.copysign(1.0, centre)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"edge_factor": 0.0},
        {"edge_factor": -1.0},
        {"edge_factor": float("nan")},
        {"min_depth_sigma": float("nan")},
        {"min_score": -1.0},
        {"spike_points": 9},
        {"min_floor_margin": -0.1},
        {"min_floor_margin": float("nan")},
        {"fold": 3},
        {"fold": 0},
        {"method": "hough"},
    ],
)
def test_bad_parameters_are_value_errors(kwargs):
    with pytest.raises(ValueError):
        acsm.detect_crack(v_groove(0.0, 8.0, 4.0), SPACING, **kwargs)


def test_profiles_outside_the_limits_are_value_errors():
    with pytest.raises(ValueError, match="16..=1024"):
        acsm.detect_crack(np.zeros(8), SPACING)
    with pytest.raises(ValueError, match="spacing"):
        acsm.detect_crack(np.zeros(512), 0.0)


def test_two_adjacent_outliers_are_not_a_crack():
    h = v_groove(-20.0, 8.0, 4.0)
    h[300], h[301] = -4.5, -5.5
    c = acsm.detect_crack(h, SPACING)
    assert c is not None and abs(c["offset_mm"] + 20.0) < 0.2


@pytest.mark.parametrize(
    "stones, radius, gap",
    [((-6.0, 6.0), 5.0, 0.0), ((-3.0, 16.0, 24.0, 36.0), 6.0, 6.5)],
)
def test_a_gap_between_stones_is_no_crack_unless_the_floor_test_is_off(stones, radius, gap):
    # Rounded stones 3 mm high and 10-12 mm wide on a flat binder (seen on the left): by
    # shape the gap between two of them is a crack; its floor is the binder.
    x = (np.arange(512) - 255.5) * SPACING
    h = np.zeros(512)
    for centre in stones:
        u = (x - centre) / radius
        h = np.maximum(h, 3.0 * np.sqrt(np.clip(1.0 - u * u, 0.0, None)))
    h += np.random.default_rng(7).normal(0.0, 0.05, 512)
    assert acsm.detect_crack(h, SPACING) is None
    off = acsm.detect_crack(h, SPACING, min_floor_margin=0.0)
    assert off is not None and abs(off["offset_mm"] - gap) < 3.0
    # The same gap cut 3 mm below the binder is a crack.
    h[np.abs(x - gap) < 2.0] = -3.0
    c = acsm.detect_crack(h, SPACING)
    assert c is not None and abs(c["offset_mm"] - gap) < 1.0


@pytest.mark.parametrize("points", [128, 256, 384, 640, 768, 1000, 1023, 1024])
def test_another_sensors_points_read_the_groove_where_it_is(points):
    """Any count of points over the same 75 mm: the detector looks at them on 512 (resampled,
    folded or as a fold), and maps its reading back onto the sensor's own scan line."""
    spacing = 75.0 / (points - 1)
    x = (np.arange(points) - (points - 1) / 2) * spacing
    rng = np.random.default_rng(points)
    d = np.abs(x - 12.0)
    h = rng.normal(0.0, 0.02, points) - np.where(d < 8.5, 8.8 * (1 - d / 8.5), 0.0)
    c = acsm.detect_crack(h, spacing)
    assert c is not None
    # Within the sensor's own spacing: a coarse view samples the V's tip short of it, and
    # its width at half of what it saw is wider.
    assert abs(c["offset_mm"] - 12.0) < max(0.3, spacing)
    assert abs(c["width_mm"] - 8.5) < max(0.6, 2.5 * spacing)
    assert abs(c["depth_mm"] - 8.8) < max(0.4, 2 * spacing)
