"""A second, independent profile generator for the crack detector (issue #16): written from
pavement-surface and laser-triangulation physics in numpy, sharing no code, model or
parameter with the Rust emulator's families (`crates/acsm-lss/src/families.rs`), so that
the detector is judged on profiles its rules were not set on.

What differs from the emulator, on purpose:
- Textures. *Spectral*: a Gaussian field whose power spectral density falls as a power of
  the wavenumber between macrotexture wavelengths (ISO 13473-4's 0.5–50 mm band), drawn by
  FFT with random phases — not the emulator's value noise. *Aggregate*: stones of a
  gradation (sizes uniform in [d_min, d_max]) placed along the line as a Poisson process,
  each a half-ellipse cap standing out of a binder at its own embedment, the surface the
  upper envelope of caps and binder (chip seal: one-size stones, dense; open-graded: a
  range of sizes, voids down to a deep binder). *Tined*: grooves at the random spacings
  of a tining rake (ACPA's 16–32 mm pattern, scaled to the view), in a mortar of spectral
  texture.
- Cracks. V, U (half-ellipse), trapezoid, asymmetric V (one wall steeper), raveled (walls
  broken back by random chips), debris-filled (a rough floor raised part way), faulted (the
  road on one side lower by up to half the crack's depth), and hairline (1–2 mm, deep).
- Sensor. The surface is built on a grid 8 times finer than the sensor's and looked at as
  a laser-line triangulation head does: a laser spot of Gaussian width (blur), a camera
  at an angle to the laser in the plane of the line, so a point the surface hides from the
  camera is no reading (the occlusion is a ray cast, not a rule on walls), speckle noise
  with a heavy-tailed part, quantisation, specular spikes in runs, dark runs, a roll and a
  range offset of the head, and a bow of its lens (a roll of 4–10° and a bow of 0.5–2 mm
  are families of their own).

Every family draws from a `numpy.random.Generator`, so a seed set is reproducible and a
fresh one is data the detector has not seen. `FAMILIES` maps names to makers returning a
`Case` (heights in mm, up positive, NaN where no reading; the truth or None).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

FOV_MM = 75.0
FINE = 8  # fine-grid points per sensor point


@dataclass
class Truth:
    offset_mm: float
    width_mm: float
    depth_mm: float
    slope: float  # the walls' mean slope, 2·depth / width
    texture_rms_mm: float


@dataclass
class Case:
    heights_mm: np.ndarray
    spacing_mm: float
    truth: Optional[Truth]


def fine_grid(points: int) -> tuple[np.ndarray, float]:
    """The fine grid's positions (mm from the view's centre) and its spacing."""
    spacing = FOV_MM / (points - 1)
    m = (points - 1) * FINE + 1
    x = (np.arange(m) - (m - 1) / 2) * (spacing / FINE)
    return x, spacing / FINE


# --- textures -------------------------------------------------------------------------


def spectral(rng: np.random.Generator, x: np.ndarray, dx: float, rms: float,
             exponent: float, lo_mm: float = 0.5, hi_mm: float = 50.0,
             corner_mm: Optional[float] = None) -> np.ndarray:
    """A Gaussian texture of RMS `rms`: PSD ∝ k^−exponent for wavelengths lo_mm..hi_mm —
    or, with `corner_mm`, flat at wavelengths longer than that and falling so below it
    (a self-affine surface with a correlation length: the aggregate's size)."""
    m = len(x)
    pad = 1 << int(math.ceil(math.log2(m * 2)))
    k = np.fft.rfftfreq(pad, dx)  # cycles per mm
    band = (k >= 1.0 / hi_mm) & (k <= 1.0 / lo_mm)
    amp = np.zeros_like(k)
    if corner_mm is None:
        amp[band] = k[band] ** (-exponent / 2.0)
    else:
        amp[band] = (1.0 + (k[band] * corner_mm) ** exponent) ** -0.5
    phase = rng.uniform(0.0, 2 * np.pi, len(k))
    spec = amp * np.exp(1j * phase) * rng.rayleigh(1.0, len(k))
    z = np.fft.irfft(spec, pad)[:m]
    z -= z.mean()
    s = z.std()
    return z * (rms / s) if s > 0 else z


def aggregate(rng: np.random.Generator, x: np.ndarray, d_min: float, d_max: float,
              gap_mm: float, binder_depth: float, stand_out: tuple[float, float]) -> np.ndarray:
    """Stones on a binder, packed along the line as a chip spreader lays them: sizes
    uniform in [d_min, d_max], each the last one's neighbour after a gap drawn from an
    exponential law of mean `gap_mm` (a one-size chip seal packs tight, an open-graded mix
    leaves voids); each a cap of a rounded stone (a superellipse, flatter than a circle)
    standing out of the binder by a share `stand_out` of its size, its top within ±15 % of
    the binder's depth of the others'; the binder lies `binder_depth` below the mean stone
    top, with a fine texture of its own."""
    z = -binder_depth + spectral(rng, x, x[1] - x[0], 0.03, 2.0, 0.2, 5.0)
    edge = x[0] - rng.uniform(0, d_max)
    while edge < x[-1]:
        size = rng.uniform(d_min, d_max)
        c = edge + size / 2
        half = size / 2
        height = size * rng.uniform(*stand_out)
        top = rng.normal(0.0, 0.15 * binder_depth)
        sel = np.abs(x - c) < half
        u = np.abs(x[sel] - c) / half
        cap = top - height + height * (1 - u ** 3) ** (1 / 3)
        z[sel] = np.maximum(z[sel], cap)
        edge += size + rng.exponential(gap_mm)
    return z


def tines(rng: np.random.Generator, x: np.ndarray, depth: float, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Transverse tining: grooves `width` wide at a rake's random spacings (10–22 mm here,
    the view being 75 mm), rounded U sections, each depth ±25 %; and the grooves' centres."""
    z = np.zeros_like(x)
    centres = []
    c = x[0] - rng.uniform(0, 20)
    while c < x[-1] + 20:
        centres.append(c)
        d = depth * rng.uniform(0.75, 1.25)
        w = width * rng.uniform(0.85, 1.15)
        u = (x - c) / (w / 2)
        inside = np.abs(u) < 1
        z[inside] = np.minimum(z[inside], -d * np.sqrt(1 - u[inside] ** 4))
        c += rng.uniform(10.0, 22.0)
    return z, np.array(centres)


# --- crack sections -------------------------------------------------------------------


SECTIONS = ("v", "u", "trapezoid", "asymmetric", "raveled", "debris", "faulted", "hairline")


def crack_section(rng: np.random.Generator, x: np.ndarray, kind: str, c: float, w: float,
                  d: float) -> np.ndarray:
    """The crack's depth below the road (≥ 0) at every fine point, and a fault's offset of
    the road beyond it (for `faulted`: the far side lower, included)."""
    t = (x - c) / (w / 2)
    a = np.abs(t)
    z = np.zeros_like(x)
    inside = a < 1
    if kind in ("v", "hairline"):
        z[inside] = d * (1 - a[inside])
    elif kind == "u":
        z[inside] = d * np.sqrt(1 - a[inside] ** 2)
    elif kind == "trapezoid":
        floor = rng.uniform(0.3, 0.7)
        z[inside] = d * np.clip((1 - a[inside]) / (1 - floor), 0, 1)
    elif kind == "asymmetric":
        # The deepest point off-centre: one wall 2–4 times the other's slope.
        k = rng.uniform(-0.6, 0.6)
        left = t < k
        z[inside & left] = d * (t[inside & left] + 1) / (k + 1)
        z[inside & ~left] = d * (1 - t[inside & ~left]) / (1 - k)
    elif kind == "raveled":
        # A box whose walls are broken back by chips of 0.3–1.5 mm, each a V notch.
        z[inside] = d
        for side in (-1, 1):
            edge = c + side * w / 2
            for _ in range(rng.integers(1, 4)):
                cw = rng.uniform(0.3, 1.5)
                cd = d * rng.uniform(0.2, 0.7)
                cc = edge + side * rng.uniform(0, cw / 2)
                chip = cd * np.clip(1 - np.abs(x - cc) / (cw / 2), 0, 1)
                z = np.maximum(z, chip)
    elif kind == "debris":
        z[inside] = d * np.sqrt(1 - a[inside] ** 2)
        fill = d * rng.uniform(0.2, 0.5) + np.abs(spectral(rng, x, x[1] - x[0], 0.2 * d, 2.0, 0.3, 5.0))
        z[inside] = np.maximum(z[inside] - fill[inside], 0.1 * z[inside])
    elif kind == "faulted":
        z[inside] = d * (1 - a[inside])
        z += np.where(t > 0, rng.uniform(0.2, 0.5) * d, 0.0)
    return z


# --- the sensor -----------------------------------------------------------------------


@dataclass
class Sensor:
    spot_mm: float = 0.15  # the laser spot's standard deviation
    camera_deg: float = 30.0  # the camera's angle from the laser, in the line's plane
    camera_side: float = 1.0  # +1: the camera looks from +x
    noise_mm: float = 0.03
    tail: float = 0.0  # share of the noise drawn from a Laplace law 5 times wider
    quantum_mm: float = 0.0
    spike_rate: float = 0.0  # specular spikes per point, each a run of 1–3 points
    dark_rate: float = 0.0  # dark runs (no return) per point, each 2–12 points
    roll_deg: float = 0.0
    range_mm: float = 0.0
    bow_mm: float = 0.0  # the lens's bow, edge against centre


def look(rng: np.random.Generator, x: np.ndarray, z: np.ndarray, points: int,
         s: Sensor) -> np.ndarray:
    """The sensor's reading of the fine surface z(x)."""
    dx = x[1] - x[0]
    # Occlusion: a point is seen if no surface lies above the camera's ray from it.
    cot = 1.0 / math.tan(math.radians(s.camera_deg))
    zz = z if s.camera_side > 0 else z[::-1]
    u = zz - np.arange(len(zz)) * dx * cot
    ahead = np.maximum.accumulate(u[::-1])[::-1]
    hidden = np.empty(len(zz), bool)
    hidden[:-1] = u[:-1] < ahead[1:] - 1e-9
    hidden[-1] = False
    if s.camera_side < 0:
        hidden = hidden[::-1]
    # The spot: a Gaussian blur of the surface (the centroid of a spot's return).
    if s.spot_mm > 0:
        half = int(math.ceil(3 * s.spot_mm / dx))
        k = np.exp(-0.5 * (np.arange(-half, half + 1) * dx / s.spot_mm) ** 2)
        k /= k.sum()
        zp = np.pad(z, half, mode="edge")
        z = np.convolve(zp, k, mode="valid")
    idx = np.arange(points) * FINE
    h = z[idx].copy()
    xs = x[idx]
    h += math.tan(math.radians(s.roll_deg)) * xs + s.range_mm + s.bow_mm * (2 * xs / FOV_MM) ** 2
    noise = rng.normal(0.0, s.noise_mm, points)
    if s.tail > 0:
        heavy = rng.random(points) < s.tail
        noise[heavy] = rng.laplace(0.0, 5 * s.noise_mm, heavy.sum())
    h += noise
    if s.quantum_mm > 0:
        h = np.round(h / s.quantum_mm) * s.quantum_mm
    h[hidden[idx]] = np.nan
    i = 0
    while i < points:
        if rng.random() < s.spike_rate:
            run = rng.integers(1, 4)
            h[i:i + run] += rng.choice([-1, 1]) * rng.uniform(2.0, 8.0)
            i += run
        elif rng.random() < s.dark_rate:
            run = rng.integers(2, 13)
            h[i:i + run] = np.nan
            i += run
        else:
            i += 1
    return h


def plain_sensor(rng: np.random.Generator) -> Sensor:
    """A good sensor: its own spot, camera angle and side, little noise."""
    return Sensor(spot_mm=rng.uniform(0.05, 0.2), camera_deg=rng.uniform(20, 35),
                  camera_side=rng.choice([-1.0, 1.0]), noise_mm=rng.uniform(0.01, 0.04),
                  roll_deg=rng.uniform(-2, 2), range_mm=rng.uniform(-5, 5))


def rough_sensor(rng: np.random.Generator) -> Sensor:
    """A worse one: each effect at a strength of a real triangulation head, on or off."""
    s = plain_sensor(rng)
    on = rng.random(6) < 0.5
    if on[0]:
        s.noise_mm = rng.uniform(0.05, 0.15)
        s.tail = rng.uniform(0.0, 0.05)
    if on[1]:
        s.quantum_mm = rng.uniform(0.1, 0.3)
    if on[2]:
        s.spike_rate = rng.uniform(0.002, 0.01)
    if on[3]:
        s.dark_rate = rng.uniform(0.002, 0.01)
    if on[4]:
        s.spot_mm = rng.uniform(0.2, 0.5)
    if on[5]:
        s.bow_mm = rng.uniform(-0.5, 0.5)
        s.roll_deg = rng.uniform(-4, 4)
    return s


# --- families -------------------------------------------------------------------------


def texture(rng: np.random.Generator, kind: str, x: np.ndarray, dx: float) -> tuple[np.ndarray, float]:
    """A texture and its RMS about its mean."""
    if kind == "spectral":
        # Dense asphalt's macrotexture: the spectrum's corner at the aggregate's size.
        z = spectral(rng, x, dx, rng.uniform(0.15, 0.45), rng.uniform(2.0, 3.5),
                     corner_mm=rng.uniform(4.0, 16.0))
    elif kind == "long-wave":
        # A pure power law down to 50 mm: most of the relief at the view's own length
        # (megatexture and unevenness more than macrotexture) — a stress family.
        z = spectral(rng, x, dx, rng.uniform(0.15, 0.45), rng.uniform(2.0, 3.5))
    elif kind == "fine":
        z = spectral(rng, x, dx, rng.uniform(0.03, 0.1), rng.uniform(1.5, 2.5), 0.3, 10.0)
    elif kind == "chip-seal":
        z = aggregate(rng, x, 6.0, 10.0, rng.uniform(0.3, 1.0), rng.uniform(1.0, 2.0), (0.25, 0.4))
    elif kind == "open-graded":
        z = aggregate(rng, x, 3.0, 12.0, rng.uniform(1.0, 4.0), rng.uniform(1.5, 3.0), (0.25, 0.4))
    elif kind == "tined":
        t, _ = tines(rng, x, rng.uniform(1.5, 4.0), rng.uniform(2.5, 3.5))
        z = spectral(rng, x, dx, rng.uniform(0.03, 0.12), 2.0, 0.3, 10.0) + t
    else:
        raise ValueError(kind)
    return z, float(z.std())


def rolled(rng: np.random.Generator) -> Sensor:
    """A plain sensor rolled 4–10° against the road (a superelevated curve's cross-slope
    and the head's own roll), either way."""
    s = plain_sensor(rng)
    s.roll_deg = rng.choice([-1.0, 1.0]) * rng.uniform(4.0, 10.0)
    return s


def bowed(rng: np.random.Generator) -> Sensor:
    """A plain sensor whose line bows 0.5–2 mm from its middle to its ends (an uncalibrated
    lens, or a rut's curvature), either way."""
    s = plain_sensor(rng)
    s.bow_mm = rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 2.0)
    return s


def crack_case(rng: np.random.Generator, tex: str, section: Optional[str] = None,
               rough: bool = False, points: int = 512,
               sensor: Optional[Callable[[np.random.Generator], Sensor]] = None) -> Case:
    """A crack of a random section, width and depth (depth at least 3 times the texture's
    RMS, the walls' slope at least 0.2), across the line at a random place in view."""
    x, dx = fine_grid(points)
    z, rms = texture(rng, tex, x, dx)
    kind = section or rng.choice([k for k in SECTIONS if k != "hairline"])
    if kind == "hairline":
        w = rng.uniform(1.0, 2.0)
    else:
        w = rng.uniform(3.0, 25.0)
    lo_depth = max(3.0 * rms, 0.1 * w, 1.0)
    d = rng.uniform(lo_depth, max(lo_depth * 1.2, 12.0))
    c = rng.uniform(-FOV_MM / 2 + w / 2 + 4, FOV_MM / 2 - w / 2 - 4)
    z = z - crack_section(rng, x, kind, c, w, d)
    s = sensor(rng) if sensor else rough_sensor(rng) if rough else plain_sensor(rng)
    h = look(rng, x, z, points, s)
    return Case(h, FOV_MM / (points - 1), Truth(c, w, d, 2 * d / w, rms))


def clear_case(rng: np.random.Generator, tex: str, rough: bool = False, points: int = 512,
               sensor: Optional[Callable[[np.random.Generator], Sensor]] = None) -> Case:
    x, dx = fine_grid(points)
    z, _ = texture(rng, tex, x, dx)
    s = sensor(rng) if sensor else rough_sensor(rng) if rough else plain_sensor(rng)
    return Case(look(rng, x, z, points, s), FOV_MM / (points - 1), None)


def overband_case(rng: np.random.Generator) -> Case:
    """A crack sealed with an overband: a smooth hump of sealant 30–60 mm wide, 1–3 mm
    high, on spectral texture — no crack to follow (§2.1's sealed look-alike)."""
    x, dx = fine_grid(512)
    z, _ = texture(rng, "spectral", x, dx)
    c, w, hgt = rng.uniform(-20, 20), rng.uniform(30, 60), rng.uniform(1.0, 3.0)
    band = np.abs(x - c) < w / 2
    edge = np.clip((w / 2 - np.abs(x - c)) / 2.0, 0, 1)  # feathered 2 mm edges
    z = np.where(band, np.maximum(z, hgt * edge + 0.02 * np.sin(x)), z)
    return Case(look(rng, x, z, 512, plain_sensor(rng)), FOV_MM / 511, None)


def flush_seal_case(rng: np.random.Generator) -> Case:
    """A crack sealed flush: a smooth band 5–30 mm wide at the road's mean level."""
    x, dx = fine_grid(512)
    z, _ = texture(rng, "spectral", x, dx)
    c, w = rng.uniform(-25, 25), rng.uniform(5, 30)
    band = np.abs(x - c) < w / 2
    z[band] = z.mean() + spectral(rng, x, dx, 0.02, 2.0, 0.3, 5.0)[band]
    return Case(look(rng, x, z, 512, plain_sensor(rng)), FOV_MM / 511, None)


Maker = Callable[[np.random.Generator], Case]

CRACK_FAMILIES: dict[str, Maker] = {
    **{f"{s}-spectral": (lambda s: lambda r: crack_case(r, "spectral", s))(s) for s in SECTIONS},
    "any-fine": lambda r: crack_case(r, "fine"),
    "any-long-wave": lambda r: crack_case(r, "long-wave"),
    "any-spectral-rough-sensor": lambda r: crack_case(r, "spectral", rough=True),
    "any-chip-seal": lambda r: crack_case(r, "chip-seal"),
    "any-open-graded": lambda r: crack_case(r, "open-graded"),
    "any-tined": lambda r: crack_case(r, "tined"),
    "any-spectral-rolled": lambda r: crack_case(r, "spectral", sensor=rolled),
    "any-spectral-bowed": lambda r: crack_case(r, "spectral", sensor=bowed),
    "any-spectral-256": lambda r: crack_case(r, "spectral", points=256),
    "any-spectral-1023": lambda r: crack_case(r, "spectral", points=1023),
}

CLEAR_FAMILIES: dict[str, Maker] = {
    "none-spectral": lambda r: clear_case(r, "spectral"),
    "none-long-wave": lambda r: clear_case(r, "long-wave"),
    "none-fine": lambda r: clear_case(r, "fine"),
    "none-spectral-rough-sensor": lambda r: clear_case(r, "spectral", rough=True),
    "none-spectral-rolled": lambda r: clear_case(r, "spectral", sensor=rolled),
    "none-spectral-bowed": lambda r: clear_case(r, "spectral", sensor=bowed),
    "none-chip-seal": lambda r: clear_case(r, "chip-seal"),
    "none-open-graded": lambda r: clear_case(r, "open-graded"),
    "none-tined": lambda r: clear_case(r, "tined"),
    "overband": overband_case,
    "flush-seal": flush_seal_case,
}


def hit(case: Case, reading: Optional[dict]) -> bool:
    """Issue #16's hit: |offset − truth| ≤ max(w/2, 1.5 mm)."""
    t = case.truth
    return (t is not None and reading is not None
            and abs(reading["offset_mm"] - t.offset_mm) <= max(t.width_mm / 2, 1.5))


def measure(detect: Callable[[np.ndarray, float], Optional[dict]], seeds: range,
            families: Optional[list[str]] = None) -> dict[str, dict]:
    """Per family: found (crack families) or false (clear ones) counts over `seeds`, for
    hits the offset errors, and (confidence, was the crack) of every reading."""
    out = {}
    for name, make in {**CRACK_FAMILIES, **CLEAR_FAMILIES}.items():
        if families is not None and name not in families:
            continue
        found, false, confident_false, errors, n, readings = 0, 0, 0, [], 0, []
        for seed in seeds:
            rng = np.random.default_rng([hash_name(name), seed])
            case = make(rng)
            r = detect(case.heights_mm, case.spacing_mm)
            n += 1
            if r is not None:
                readings.append((r["confidence"], hit(case, r)))
            if case.truth is None:
                false += r is not None
                confident_false += r is not None and r["confidence"] >= 0.5
            elif hit(case, r):
                found += 1
                errors.append(abs(r["offset_mm"] - case.truth.offset_mm))
        out[name] = dict(n=n, found=found, false=false, confident_false=confident_false,
                         errors=np.array(errors), readings=readings)
    return out


def hash_name(name: str) -> int:
    """A stable integer of a family's name (Python's hash() is salted per process)."""
    return sum((i + 1) * ord(ch) for i, ch in enumerate(name))


if __name__ == "__main__":
    import sys

    import acsm

    first = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    methods = {"groove": lambda h, s: acsm.detect_crack(h, s),
               "gradient": lambda h, s: acsm.detect_crack(h, s, method="gradient")}
    res = {m: measure(f, range(first, first + count)) for m, f in methods.items()}
    print(f"| family ({count} seeds from {first}) | groove | gradient | groove error median / 95th (mm) |")
    print("|---|---|---|---|")
    for name in res["groove"]:
        g, b = res["groove"][name], res["gradient"][name]
        if name in CRACK_FAMILIES:
            e = g["errors"]
            err = f"{np.median(e):.2f} / {np.percentile(e, 95):.2f}" if len(e) else "–"
            print(f"| {name} | {100 * g['found'] / g['n']:.1f} % | {100 * b['found'] / b['n']:.1f} % | {err} |")
        else:
            print(f"| {name} | {100 * g['false'] / g['n']:.1f} % false ({g['confident_false']} ≥ 0.5) | "
                  f"{100 * b['false'] / b['n']:.1f} % false | – |")
