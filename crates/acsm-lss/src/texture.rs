//! Pavement macrotexture as a height field over the road.
//!
//! Two octaves of smooth value noise on square lattices (cells of `correlation_mm` and a
//! third of it), scaled so the field's RMS is `roughness_mm`. It is a function of the world
//! point, so the sensor sees the same road when it passes a spot twice.

use crate::rng::lattice;

#[derive(Clone, Copy, Debug)]
pub struct Texture {
    pub seed: u64,
    pub roughness_mm: f64,
    pub correlation_mm: f64,
}

/// RMS of one octave of bilinear value noise on uniform [−1, 1) lattice values (variance
/// 1/3) with smoothstep weights s: E[v²] = ⅓·(E[s² + (1−s)²])², and for the smoothstep
/// E[s²] = 9/5 − 2 + 4/7, so E[s² + (1−s)²] = 1 − 2(½ − E[s²]) = 0.742857 and
/// RMS = √(0.742857²/3) = 0.428889.
const OCTAVE_RMS: f64 = 0.428889;

impl Texture {
    pub fn height_mm(&self, x_mm: f64, y_mm: f64) -> f64 {
        let a = octave(self.seed, x_mm / self.correlation_mm, y_mm / self.correlation_mm);
        let b = octave(self.seed.wrapping_add(0x51_7CC1), 3.0 * x_mm / self.correlation_mm, 3.0 * y_mm / self.correlation_mm);
        // Weights 1 and 0.5: total RMS √(1 + 0.25)·OCTAVE_RMS.
        (a + 0.5 * b) * self.roughness_mm / (OCTAVE_RMS * 1.25f64.sqrt())
    }
}

fn octave(seed: u64, u: f64, v: f64) -> f64 {
    let (i, j) = (u.floor(), v.floor());
    let (fu, fv) = (smooth(u - i), smooth(v - j));
    let (i, j) = (i as i64, j as i64);
    let a = lattice(seed, i, j);
    let b = lattice(seed, i + 1, j);
    let c = lattice(seed, i, j + 1);
    let d = lattice(seed, i + 1, j + 1);
    let top = a + (b - a) * fu;
    let bottom = c + (d - c) * fu;
    top + (bottom - top) * fv
}

fn smooth(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn rms_is_the_configured_roughness_and_the_field_repeats() {
        let t = Texture { seed: 3, roughness_mm: 0.4, correlation_mm: 3.0 };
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
}
