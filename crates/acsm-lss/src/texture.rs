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
//!   shallow gaps between them, steep chip sides;
//! - [`TextureKind::Tined`]: tined portland-cement concrete — the dense fractal as the
//!   mortar's drag texture (`roughness_mm`, `correlation_mm`) and [`Tines`] raked into it:
//!   grooves about 3 mm wide and 3 mm deep every 12–25 mm (FHWA's tining practice), each
//!   groove a little off its nominal place, width and depth, its depth varying along it (the
//!   concrete slumps behind the rake). A scan line across them sees a row of notches as
//!   narrow and as deep as a fine crack: a crack finder must tell the crack by standing out
//!   of the row, not by being a notch.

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
    Tined,
}

#[derive(Clone, Copy, Debug)]
pub struct Texture {
    pub seed: u64,
    pub roughness_mm: f64,
    pub correlation_mm: f64,
    pub kind: TextureKind,
    /// The grooves of [`TextureKind::Tined`] (unused by the other models).
    pub tines: Tines,
}

/// The tining of a concrete road ([`TextureKind::Tined`]; `[scan] tine_*`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tines {
    /// Nominal distance between grooves (mm); each groove lies up to 15 % of it off.
    pub spacing_mm: f64,
    /// Nominal groove width (mm; ±15 % groove to groove).
    pub width_mm: f64,
    /// Nominal groove depth (mm; ±25 % groove to groove, ±15 % along a groove).
    pub depth_mm: f64,
    /// The grooves' direction in the world frame, degrees from +x (0: longitudinal tining
    /// along x).
    pub direction_deg: f64,
}

impl Default for Tines {
    /// FHWA's uniform longitudinal tining: 3 mm by 3 mm every 19 mm.
    fn default() -> Self {
        Self {
            spacing_mm: 19.0,
            width_mm: 3.0,
            depth_mm: 3.0,
            direction_deg: 0.0,
        }
    }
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
            TextureKind::Tined => self.dense(x_mm, y_mm, cache) - self.tine_cut(x_mm, y_mm),
        }
    }

    /// How deep the tining's grooves cut at (x, y) (mm, ≥ 0).
    fn tine_cut(&self, x_mm: f64, y_mm: f64) -> f64 {
        let t = &self.tines;
        let (s, c) = t.direction_deg.to_radians().sin_cos();
        let (across, along) = (c * y_mm - s * x_mm, c * x_mm + s * y_mm);
        let k = floor(across / t.spacing_mm) as i64;
        let mut cut: f64 = 0.0;
        for j in k - 1..=k + 1 {
            let at = |salt: u64| lattice(self.seed.wrapping_add(salt), j, 0);
            let centre = (j as f64 + 0.5 + 0.15 * at(0x7101)) * t.spacing_mm;
            let hw = 0.5 * t.width_mm * (1.0 + 0.15 * at(0x7102));
            let d = (across - centre).abs();
            if d >= hw {
                continue;
            }
            let depth = t.depth_mm
                * (1.0 + 0.25 * at(0x7103))
                * (1.0
                    + 0.15
                        * lattice_noise(
                            self.seed.wrapping_add(0x7104 ^ ((j as u64) << 20)),
                            along / 25.0,
                            0.5,
                        ));
            // The groove's edges break as the rake lifts: its walls slope over a quarter of
            // its half-width.
            cut = cut.max(depth * ((hw - d) / (0.25 * hw)).min(1.0));
        }
        cut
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
            tines: Default::default(),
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
                tines: Default::default(),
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

    /// The tining's grooves lie where FHWA's rake puts them: across 2 m of road one every
    /// spacing (±15 %), each 0.85–1.15 of the nominal width and 0.64–1.44 of the nominal
    /// depth, the mortar between them at the dense texture's level.
    #[test]
    fn tines_are_grooves_of_their_spacing_width_and_depth() {
        let tines = Tines {
            spacing_mm: 19.0,
            width_mm: 3.0,
            depth_mm: 3.0,
            direction_deg: 30.0,
        };
        let t = Texture {
            seed: 9,
            roughness_mm: 0.1,
            correlation_mm: 2.0,
            kind: TextureKind::Tined,
            tines,
        };
        // Across the grooves (their normal at 120°), 0.01 mm steps.
        let (c, s) = (120f64.to_radians().cos(), 120f64.to_radians().sin());
        let (mut runs, mut inside, mut start, mut deepest) = (Vec::new(), false, 0.0, 0f64);
        for k in 0..200_000 {
            let u = k as f64 * 0.01;
            let cut = t.tine_cut(u * c, u * s);
            if cut > 0.0 && !inside {
                (inside, start, deepest) = (true, u, 0.0);
            }
            if inside {
                deepest = deepest.max(cut);
                if cut == 0.0 {
                    inside = false;
                    runs.push((start, u - start, deepest));
                }
            }
        }
        assert!((100..=110).contains(&runs.len()), "{} grooves", runs.len());
        for w in runs.windows(2) {
            let gap = w[1].0 - w[0].0;
            assert!((19.0 * 0.65..=19.0 * 1.35).contains(&gap), "spacing {gap}");
        }
        for &(_, width, depth) in &runs {
            assert!((2.5..=3.5).contains(&width), "width {width}");
            assert!((1.9..=4.4).contains(&depth), "depth {depth}");
        }
        // Between the grooves the mortar: the dense texture's own heights.
        let between = runs[10].0 + runs[10].1 + 4.0;
        let (x, y) = (between * c, between * s);
        let dense = Texture {
            kind: TextureKind::Dense,
            ..t
        };
        assert_eq!(t.height_mm(x, y), dense.height_mm(x, y));
    }
}
