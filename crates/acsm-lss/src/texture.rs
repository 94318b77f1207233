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
        self.height_cached(x_mm, y_mm, &mut TextureCache::default())
    }

    /// As [`Texture::height_mm`], reusing the lattice corners of the previous call: points
    /// along a scan line fall in the same cell ten or more times running.
    pub fn height_cached(&self, x_mm: f64, y_mm: f64, cache: &mut TextureCache) -> f64 {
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

/// The lattice corners of the last cell sampled, per octave.
#[derive(Clone, Copy, Debug, Default)]
pub struct TextureCache {
    fine: [Cell; 2],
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
}
