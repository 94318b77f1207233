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
use crate::texture::Texture;
use acsm_core::geometry::Pose;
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
}

impl LssEmulator {
    pub fn new(cfg: ScanConfig, seed: u64) -> Self {
        let texture = Texture { seed, roughness_mm: cfg.roughness_mm, correlation_mm: cfg.correlation_mm };
        Self { cfg, texture, rng: Rng::new(seed.wrapping_add(1)) }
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
        // Only segments that come near the scan line matter.
        let mut near: [usize; 16] = [0; 16];
        let mut count = 0;
        for (k, s) in crack.segments.iter().enumerate() {
            if s.visible() && s.closest(centre).1 < half + s.width_mm + 2.0 * self.cfg.wall_mm && count < near.len() {
                near[count] = k;
                count += 1;
            }
        }
        let spacing = self.cfg.spacing_mm();
        for (i, h) in out.iter_mut().enumerate() {
            let u = -half + i as f64 * spacing;
            let p = centre + normal * u;
            let mut z = self.texture.height_mm(p.x, p.y);
            let mut cut: f64 = 0.0;
            for &k in &near[..count] {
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
            z += self.cfg.noise_mm * self.rng.gauss();
            *h = if self.rng.uniform() < self.cfg.dropout { f32::NAN } else { z as f32 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use acsm_core::detector::{detect, DetectorConfig};
    use acsm_core::geometry::Point;

    /// The detector finds the true crack in emulated profiles, at any heading and offset.
    #[test]
    fn detector_finds_the_true_crack_in_emulated_profiles() {
        let crack = Crack::from_vertices(&[Point::new(-500.0, 20.0), Point::new(1500.0, 20.0 + 2000.0 * 0.3f64.tan())], 6.0, 8.0);
        let mut lss = LssEmulator::new(ScanConfig::default(), 4);
        let mut prof = vec![0f32; 512];
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            let x = k as f64 * 2.5;
            let heading = 0.3 + ((k % 7) as f64 - 3.0) * 0.05;
            // The tool beside the crack by up to ±25 mm.
            let side = ((k % 11) as f64 - 5.0) * 5.0;
            let on = Point::new(x, 20.0 + (x + 500.0) * 0.3f64.tan());
            let tool = Pose::new(on.x - side * heading.sin(), on.y + side * heading.cos(), heading);
            lss.scan(&crack, &tool, &mut prof);
            // True offset: where the scan line crosses the centreline, along n̂.
            let c = lss.scan_centre(&tool);
            let n = tool.normal();
            let dir = Point::new(0.3f64.cos(), 0.3f64.sin());
            let r = Point::new(-500.0, 20.0) - c;
            let det = n.x * (-dir.y) - n.y * (-dir.x);
            let truth = (r.x * (-dir.y) - r.y * (-dir.x)) / det;
            let d = detect(&DetectorConfig::default(), &prof, lss.cfg.spacing_mm()).unwrap();
            let got = d.crack().unwrap_or_else(|| panic!("scan {k}: no crack, truth {truth}"));
            // The crack is crossed obliquely: its width along the scan line grows by 1/cos.
            worst = worst.max((got.offset_mm - truth).abs());
        }
        assert!(worst < 0.5, "worst offset error {worst} mm");
    }

    #[test]
    fn gaps_are_invisible() {
        let crack = Crack::from_rows(&[(Point::new(0.0, 0.0), 0.0, 10.0), (Point::new(1000.0, 0.0), 6.0, 10.0)]);
        let mut lss = LssEmulator::new(ScanConfig::default(), 5);
        let mut prof = vec![0f32; 512];
        lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut prof);
        let d = detect(&DetectorConfig::default(), &prof, lss.cfg.spacing_mm()).unwrap();
        assert!(d.crack().is_none(), "{d:?}");
    }
}
