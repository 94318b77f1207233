//! Pavement macrotexture as a height field over the road.
//!
//! Every model is a function of the world point (the sensor sees the same road when it
//! passes a spot twice) scaled so that the field's RMS is `roughness_mm`:
//! - [`TextureKind::Value`]: two octaves of smooth value noise on square lattices (cells of
//!   `correlation_mm` and a third of it) — the texture of every run before issue #16;
//! - [`TextureKind::Dense`]: dense-graded asphalt as a fractal (self-affine) surface: five
//!   octaves from `correlation_mm` down to 1/16 of it, amplitude ∝ wavelength^0.8 (a
//!   Hurst exponent of 0.8, in the range measured on asphalt macrotexture profiles);
//! - [`TextureKind::OpenGraded`]: aggregate particles — one stone per lattice cell of
//!   `correlation_mm` (the nominal stone size), jittered, each a rounded cap of its own
//!   height, the voids between them a deep binder floor: a surface skewed downward, whose
//!   voids are short, deep valleys (what makes open-graded mixes hard for a crack finder);
//! - [`TextureKind::ChipSeal`]: a chip seal — flat-topped cubical chips packed closer,
//!   shallow gaps between them, steep chip sides.

use crate::rng::lattice;
use serde::{Deserialize, Serialize};

/// Which pavement surface ([`Texture`]); `[scan] texture` in a config.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TextureKind {
    #[default]
    Value,
    Dense,
    OpenGraded,
    ChipSeal,
}

#[derive(Clone, Copy, Debug)]
pub struct Texture {
    pub seed: u64,
    pub roughness_mm: f64,
    pub correlation_mm: f64,
    pub kind: TextureKind,
}

/// Octaves of the dense-graded fractal and their amplitudes (wavelength^0.8, halving).
const DENSE_OCTAVES: usize = 5;
const DENSE_GAIN: f64 = 0.574_349; // 2^−0.8

/// RMS of the particle models before scaling, measured once per model over 400 000 points
/// (`particle_rms_constants` in the tests recomputes them).
const OPEN_RMS: f64 = 0.400;
const CHIP_RMS: f64 = 0.243;
const OPEN_MEAN: f64 = -0.559;
const CHIP_MEAN: f64 = -0.146;

/// RMS of one octave of bilinear value noise on uniform [−1, 1) lattice values (variance
/// 1/3) with smoothstep weights s: E[v²] = ⅓·(E[s² + (1−s)²])², and for the smoothstep
/// E[s²] = 9/5 − 2 + 4/7, so E[s² + (1−s)²] = 1 − 2(½ − E[s²]) = 0.742857 and
/// RMS = √(0.742857²/3) = 0.428889.
const OCTAVE_RMS: f64 = 0.428889;

impl Texture {
    pub fn height_mm(&self, x_mm: f64, y_mm: f64) -> f64 {
        self.height_cached(x_mm, y_mm, &mut TextureCache::default())
    }

    /// As [`Texture::height_mm`], reusing the lattice corners of the previous call: points
    /// along a scan line fall in the same cell ten or more times running.
    pub fn height_cached(&self, x_mm: f64, y_mm: f64, cache: &mut TextureCache) -> f64 {
        match self.kind {
            TextureKind::Value => self.value(x_mm, y_mm, cache),
            TextureKind::Dense => self.dense(x_mm, y_mm, cache),
            TextureKind::OpenGraded => {
                self.particles(x_mm, y_mm, false) * self.roughness_mm / OPEN_RMS
            }
            TextureKind::ChipSeal => {
                self.particles(x_mm, y_mm, true) * self.roughness_mm / CHIP_RMS
            }
        }
    }

    fn dense(&self, x_mm: f64, y_mm: f64, cache: &mut TextureCache) -> f64 {
        let mut k = 1.0 / self.correlation_mm;
        let (mut amp, mut sum, mut power) = (1.0, 0.0, 0.0);
        for (o, cell) in cache.dense.iter_mut().enumerate() {
            // Each octave on its own lattice, rotated a little (no grid-aligned ridges).
            let (c, s) = ROTATIONS[o];
            let (u, v) = (c * x_mm - s * y_mm, s * x_mm + c * y_mm);
            sum += amp * cell.sample(self.seed.wrapping_add(0xD5_0000 + o as u64), u * k, v * k);
            power += amp * amp;
            amp *= DENSE_GAIN;
            k *= 2.0;
        }
        sum * self.roughness_mm / (OCTAVE_RMS * power.sqrt())
    }

    /// Aggregate particles in unit-free heights (mean ≈ 0); `chips` = flat-topped chips.
    fn particles(&self, x_mm: f64, y_mm: f64, chips: bool) -> f64 {
        let size = self.correlation_mm;
        let (u, v) = (x_mm / size, y_mm / size);
        let (ci, cj) = (floor(u) as i64, floor(v) as i64);
        // Open-graded: stones of 0.35–0.5 cell radius over a binder floor 0.9 down;
        // chip seal: chips of 0.42–0.5 cell half-size embedded in binder 0.45 down.
        let (floor_level, r_lo, r_span) = if chips {
            (-0.45, 0.42, 0.08)
        } else {
            (-0.9, 0.35, 0.15)
        };
        let mut z: f64 = floor_level;
        for di in -1..=1 {
            for dj in -1..=1 {
                let (i, j) = (ci + di, cj + dj);
                let h = |k: u64| 0.5 * (lattice(self.seed.wrapping_add(k), i, j) + 1.0);
                let (cx, cy) = (i as f64 + 0.25 + 0.5 * h(11), j as f64 + 0.25 + 0.5 * h(12));
                let r = r_lo + r_span * h(13);
                let top = 0.25 * (h(14) - 0.5);
                let (dx, dy) = (u - cx, v - cy);
                let cap = if chips {
                    // A cubical chip seen from above, its edges worn round: a flat-ish top
                    // falling off as the fourth power of the (superelliptic) distance.
                    let e = (dx.powi(4) + dy.powi(4)).sqrt().sqrt() / r;
                    if e < 1.0 {
                        top + 0.15 - 0.6 * e.powi(4)
                    } else {
                        f64::NEG_INFINITY
                    }
                } else {
                    let e2 = (dx * dx + dy * dy) / (r * r);
                    if e2 < 1.0 {
                        top + 0.3 - 1.2 * e2
                    } else {
                        f64::NEG_INFINITY
                    }
                };
                z = z.max(cap);
            }
        }
        // Stones are not polished: a microtexture of a fifth of the stone size, 4 % of the
        // model's height range.
        let micro = 0.04 * lattice_noise(self.seed.wrapping_add(0x4D1C), 5.0 * u, 5.0 * v);
        // The models' means (measured with the RMS constants) taken out.
        z + micro - if chips { CHIP_MEAN } else { OPEN_MEAN }
    }

    fn value(&self, x_mm: f64, y_mm: f64, cache: &mut TextureCache) -> f64 {
        let k = 1.0 / self.correlation_mm;
        let a = cache.fine[0].sample(self.seed, x_mm * k, y_mm * k);
        let b = cache.fine[1].sample(
            self.seed.wrapping_add(0x51_7CC1),
            3.0 * x_mm * k,
            3.0 * y_mm * k,
        );
        // Weights 1 and 0.5: total RMS √(1 + 0.25)·OCTAVE_RMS.
        (a + 0.5 * b) * self.roughness_mm / (OCTAVE_RMS * 1.25f64.sqrt())
    }
}

/// Small rotations of the dense-graded octaves' lattices (cos, sin).
const ROTATIONS: [(f64, f64); DENSE_OCTAVES] = [
    (1.0, 0.0),
    (0.921_061, 0.389_418),
    (0.696_707, 0.717_356),
    (0.362_358, 0.932_039),
    (-0.029_200, 0.999_574),
];

/// The lattice corners of the last cell sampled, per octave.
#[derive(Clone, Copy, Debug, Default)]
pub struct TextureCache {
    fine: [Cell; 2],
    dense: [Cell; DENSE_OCTAVES],
}

#[derive(Clone, Copy, Debug, Default)]
struct Cell {
    key: Option<(i64, i64)>,
    corners: [f64; 4],
}

impl Cell {
    fn sample(&mut self, seed: u64, u: f64, v: f64) -> f64 {
        let (fi, fj) = (floor(u), floor(v));
        let (fu, fv) = (smooth(u - fi), smooth(v - fj));
        let (i, j) = (fi as i64, fj as i64);
        if self.key != Some((i, j)) {
            self.key = Some((i, j));
            self.corners = [
                lattice(seed, i, j),
                lattice(seed, i + 1, j),
                lattice(seed, i, j + 1),
                lattice(seed, i + 1, j + 1),
            ];
        }
        let [a, b, c, d] = self.corners;
        let top = a + (b - a) * fu;
        let bottom = c + (d - c) * fu;
        top + (bottom - top) * fv
    }
}

/// Bilinear value noise with smoothstep weights at lattice coordinates (u, v), uncached.
fn lattice_noise(seed: u64, u: f64, v: f64) -> f64 {
    Cell::default().sample(seed, u, v)
}

/// `f64::floor` without the libm call that baseline x86-64 (no SSE4.1 `roundsd`) makes.
#[inline]
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

fn smooth(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn rms_is_the_configured_roughness_and_the_field_repeats() {
        let t = Texture {
            seed: 3,
            roughness_mm: 0.4,
            correlation_mm: 3.0,
            kind: TextureKind::Value,
        };
        let n = 200_000;
        let mut sum2 = 0.0;
        for k in 0..n {
            let x = (k % 1000) as f64 * 0.77;
            let y = (k / 1000) as f64 * 1.31;
            sum2 += t.height_mm(x, y).powi(2);
        }
        let rms = (sum2 / n as f64).sqrt();
        assert!((rms - 0.4).abs() < 0.04, "rms {rms}");
        assert_eq!(t.height_mm(12.3, -4.5), t.height_mm(12.3, -4.5));
    }

    /// Every model's RMS is the configured roughness (within 10 %) and its mean about zero;
    /// `--nocapture` prints the particle models' raw moments (the constants above).
    #[test]
    fn particle_rms_constants() {
        for kind in [
            TextureKind::Value,
            TextureKind::Dense,
            TextureKind::OpenGraded,
            TextureKind::ChipSeal,
        ] {
            let t = Texture {
                seed: 5,
                roughness_mm: 0.5,
                correlation_mm: 6.0,
                kind,
            };
            let n = 400_000;
            let (mut s1, mut s2) = (0.0, 0.0);
            let mut cache = TextureCache::default();
            for k in 0..n {
                let x = (k % 2000) as f64 * 0.173;
                let y = (k / 2000) as f64 * 1.7;
                let z = t.height_cached(x, y, &mut cache);
                s1 += z;
                s2 += z * z;
            }
            let mean = s1 / n as f64;
            let rms = (s2 / n as f64 - mean * mean).sqrt();
            eprintln!(
                "{kind:?}: mean {mean:.4} rms {rms:.4} (raw rms {:.4})",
                rms / 0.5
                    * match kind {
                        TextureKind::OpenGraded => OPEN_RMS,
                        TextureKind::ChipSeal => CHIP_RMS,
                        _ => 1.0,
                    }
            );
            assert!((rms - 0.5).abs() < 0.05, "{kind:?}: rms {rms}");
            assert!(mean.abs() < 0.05, "{kind:?}: mean {mean}");
        }
    }
}
