//! The MVS-30 laser-line sensor, emulated (§3.2, §4.3.2).
//!
//! The scan line lies across the tool's heading (along n̂), centred `lookahead_mm` ahead of
//! the tool, so the reading is a *relative* proximity: the distance along the scan line,
//! which depends on the tool's orientation (§4.3.2, §4.4.5). Each profile samples the road
//! surface — [`Texture`] plus every visible crack segment's cross-section — at `points`
//! positions over `fov_mm`, adds measurement noise and drops points at random (specular
//! returns, dust). The offset is never computed from geometry: the detector must find it.

use crate::crack::Crack;
use crate::rng::Rng;
use crate::texture::{Texture, TextureCache};
use acsm_core::geometry::{Point, Pose};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScanConfig {
    /// Field of view along the scan line (§3.2: ≈ 75 mm).
    pub fov_mm: f64,
    /// Points per profile (spacing fov/(points−1): 0.147 mm at 512, under §3.2's 0.4 mm).
    pub points: usize,
    /// Profile rate (§3.2: 33 Hz).
    pub rate_hz: f64,
    /// Scan line ahead of the tool centre along the heading.
    pub lookahead_mm: f64,
    pub roughness_mm: f64,
    pub correlation_mm: f64,
    /// RMS of white measurement noise per point.
    pub noise_mm: f64,
    /// Probability that a point is dropped (NaN).
    pub dropout: f64,
    /// Crack walls slope over this width (mm) on each side; 0 = vertical.
    pub wall_mm: f64,
}

impl Default for ScanConfig {
    fn default() -> Self {
        Self {
            fov_mm: 75.0,
            points: 512,
            rate_hz: 33.0,
            lookahead_mm: 50.0,
            roughness_mm: 0.3,
            correlation_mm: 2.0,
            noise_mm: 0.05,
            dropout: 0.02,
            wall_mm: 0.3,
        }
    }
}

impl ScanConfig {
    pub fn spacing_mm(&self) -> f64 {
        self.fov_mm / (self.points - 1) as f64
    }
}

pub struct LssEmulator {
    pub cfg: ScanConfig,
    texture: Texture,
    rng: Rng,
    /// Standard normals drawn once; each profile reads them from a random start with a
    /// random odd stride, so that noise costs no transcendental per point.
    noise: Vec<f64>,
    /// The segments the last scan line crossed, kept for the next (see [`Self::scan`]).
    near: Vec<(usize, (f64, f64))>,
}

const NOISE_TABLE: usize = 1 << 14;

impl LssEmulator {
    pub fn new(cfg: ScanConfig, seed: u64) -> Self {
        let texture = Texture {
            seed,
            roughness_mm: cfg.roughness_mm,
            correlation_mm: cfg.correlation_mm,
        };
        let mut rng = Rng::new(seed.wrapping_add(1));
        let noise = (0..NOISE_TABLE).map(|_| rng.gauss()).collect();
        Self {
            cfg,
            texture,
            rng,
            noise,
            near: Vec::new(),
        }
    }

    /// Centre of the scan line for a tool at `tool`.
    pub fn scan_centre(&self, tool: &Pose) -> acsm_core::geometry::Point {
        tool.at(self.cfg.lookahead_mm, 0.0)
    }

    /// Scans the road under the sensor of a tool at `tool` into `out` (`cfg.points` long).
    pub fn scan(&mut self, crack: &Crack, tool: &Pose, out: &mut [f32]) {
        let n = self.cfg.points;
        assert_eq!(out.len(), n, "profile buffer must hold ScanConfig::points");
        let centre = self.scan_centre(tool);
        let normal = tool.normal();
        let half = self.cfg.fov_mm / 2.0;
        // Only segments whose band (half-width plus wall) the scan line crosses within the
        // field of view matter, each over the stretch [lo, hi] of the line where it can cut.
        // All of them: a digitised crack with vertices 0.5 mm apart puts a hundred segments
        // near the line (a fixed list of the first 16 near the centre lost the crack after
        // 55 mm, issue #11). The list is kept between scans, so a scan allocates nothing
        // once it has grown.
        let spacing = self.cfg.spacing_mm();
        let mut near = core::mem::take(&mut self.near);
        near.clear();
        for (k, s) in crack.segments.iter().enumerate() {
            if !s.visible() || s.closest(centre).1 > half + s.width_mm + 2.0 * self.cfg.wall_mm {
                continue;
            }
            let (lo, hi) = band_interval(
                s.a,
                s.b,
                s.width_mm / 2.0 + self.cfg.wall_mm,
                centre,
                normal,
            );
            if lo <= hi && hi >= -half && lo <= half {
                near.push((k, (lo, hi)));
            }
        }
        let mut cache = TextureCache::default();
        let mut k_noise = (self.rng.next_u64() as usize) % NOISE_TABLE;
        let stride = (self.rng.next_u64() as usize % (NOISE_TABLE / 2)) | 1;
        // Dropouts: 16 bits of a random word per point, so probabilities resolve to 1/65536.
        let drop_below = (self.cfg.dropout.clamp(0.0, 1.0) * 65536.0) as u64;
        let mut bits = 0u64;
        for (i, h) in out.iter_mut().enumerate() {
            let u = -half + i as f64 * spacing;
            let p = centre + normal * u;
            let mut z = self.texture.height_cached(p.x, p.y, &mut cache);
            let mut cut: f64 = 0.0;
            for &(k, (lo, hi)) in &near {
                if u < lo || u > hi {
                    continue;
                }
                let s = &crack.segments[k];
                let (_, d) = s.closest(p);
                let hw = s.width_mm / 2.0;
                let depth = if d <= hw - self.cfg.wall_mm {
                    s.depth_mm
                } else if d < hw && self.cfg.wall_mm > 0.0 {
                    s.depth_mm * (hw - d) / self.cfg.wall_mm
                } else {
                    0.0
                };
                cut = cut.max(depth);
            }
            z -= cut;
            z += self.cfg.noise_mm * self.noise[k_noise];
            k_noise = (k_noise + stride) % NOISE_TABLE;
            if i % 4 == 0 {
                bits = self.rng.next_u64();
            }
            let drop = (bits & 0xFFFF) < drop_below;
            bits >>= 16;
            *h = if drop { f32::NAN } else { z as f32 };
        }
        self.near = near;
    }
}

/// The interval of `u` for which `c + u·n` lies within `r` of the segment `a–b` (a capsule:
/// the union of a rectangle and two discs, convex, so the answer is one interval), or an
/// empty interval (lo > hi).
fn band_interval(a: Point, b: Point, r: f64, c: Point, n: Point) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    // Discs at the ends: |c + u n − e|² = r².
    for e in [a, b] {
        let q = c - e;
        let bq = q.dot(&n);
        let disc = bq * bq - (q.norm_squared() - r * r);
        if disc >= 0.0 {
            let s = disc.sqrt();
            lo = lo.min(-bq - s);
            hi = hi.max(-bq + s);
        }
    }
    // The rectangle: along-segment coordinate in [0, L], across in [−r, r] (slab clipping).
    let ab = b - a;
    let len = ab.norm();
    if len > 1e-12 {
        let t = ab / len;
        let m = Point::new(-t.y, t.x);
        let (mut ulo, mut uhi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (axis, min, max) in [(t, 0.0, len), (m, -r, r)] {
            let p0 = (c - a).dot(&axis);
            let dp = n.dot(&axis);
            if dp.abs() < 1e-12 {
                if p0 < min || p0 > max {
                    ulo = f64::INFINITY;
                }
            } else {
                let (u1, u2) = ((min - p0) / dp, (max - p0) / dp);
                ulo = ulo.max(u1.min(u2));
                uhi = uhi.min(u1.max(u2));
            }
        }
        if ulo <= uhi {
            lo = lo.min(ulo);
            hi = hi.max(uhi);
        }
    }
    (lo - 1e-9, hi + 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;
    use acsm_core::detector::{DetectorConfig, detect};

    /// The analytic band interval agrees with brute force along the line.
    #[test]
    fn band_interval_matches_sampling() {
        let mut rng = Rng::new(9);
        for _ in 0..500 {
            let p = |rng: &mut Rng| {
                Point::new(100.0 * rng.uniform() - 50.0, 100.0 * rng.uniform() - 50.0)
            };
            let (a, b, c) = (p(&mut rng), p(&mut rng), p(&mut rng));
            let ang = 6.3 * rng.uniform();
            let n = Point::new(ang.cos(), ang.sin());
            let r = 1.0 + 5.0 * rng.uniform();
            let (lo, hi) = band_interval(a, b, r, c, n);
            let seg = crate::crack::Segment {
                a,
                b,
                width_mm: 2.0 * r,
                depth_mm: 1.0,
                start_mm: 0.0,
            };
            for k in 0..2000 {
                let u = -200.0 + 0.2 * k as f64;
                let inside = seg.closest(c + n * u).1 <= r;
                assert!(
                    !inside || (lo <= u && u <= hi),
                    "u {u} inside but outside [{lo}, {hi}]"
                );
                if u < lo - 0.3 || u > hi + 0.3 {
                    assert!(!inside);
                }
            }
        }
    }
    use acsm_core::geometry::Point;

    /// The detector finds the true crack in emulated profiles, at any heading and offset.
    #[test]
    fn detector_finds_the_true_crack_in_emulated_profiles() {
        let crack = Crack::from_vertices(
            &[
                Point::new(-500.0, 20.0),
                Point::new(1500.0, 20.0 + 2000.0 * 0.3f64.tan()),
            ],
            6.0,
            8.0,
        );
        let mut lss = LssEmulator::new(ScanConfig::default(), 4);
        let mut prof = vec![0f32; 512];
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            let x = k as f64 * 2.5;
            let heading = 0.3 + ((k % 7) as f64 - 3.0) * 0.05;
            // The tool beside the crack by up to ±25 mm.
            let side = ((k % 11) as f64 - 5.0) * 5.0;
            let on = Point::new(x, 20.0 + (x + 500.0) * 0.3f64.tan());
            let tool = Pose::new(
                on.x - side * heading.sin(),
                on.y + side * heading.cos(),
                heading,
            );
            lss.scan(&crack, &tool, &mut prof);
            // True offset: where the scan line crosses the centreline, along n̂.
            let c = lss.scan_centre(&tool);
            let n = tool.normal();
            let dir = Point::new(0.3f64.cos(), 0.3f64.sin());
            let on = Point::new(-500.0, 20.0);
            let truth =
                acsm_core::geometry::line_crosses_segment(c, n, on - dir * 1e4, on + dir * 1e4)
                    .expect("the scan line crosses the crack's line");
            let d = detect(&DetectorConfig::default(), &prof, lss.cfg.spacing_mm()).unwrap();
            let got = d
                .crack()
                .unwrap_or_else(|| panic!("scan {k}: no crack, truth {truth}"));
            // The crack is crossed obliquely: its width along the scan line grows by 1/cos.
            worst = worst.max((got.offset_mm - truth).abs());
        }
        assert!(worst < 0.5, "worst offset error {worst} mm");
    }

    #[test]
    fn gaps_are_invisible() {
        let crack = Crack::from_rows(&[
            (Point::new(0.0, 0.0), 0.0, 10.0),
            (Point::new(1000.0, 0.0), 6.0, 10.0),
        ]);
        let mut lss = LssEmulator::new(ScanConfig::default(), 5);
        let mut prof = vec![0f32; 512];
        lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut prof);
        let d = detect(&DetectorConfig::default(), &prof, lss.cfg.spacing_mm()).unwrap();
        assert!(d.crack().is_none(), "{d:?}");
    }
}
