//! The VOC from wheel encoders (issue #13; §4.8.2): the camera is 40 ft (12.2 m) ahead of
//! the robot's workspace, so the VSS's map reaches the robot only after the vehicle has
//! driven that far, and the Vehicle Orientation and Control system knows how far only from
//! its wheels.
//!
//! The vehicle drives `camera_ahead_mm` straight on. Each of the two encoded wheels rolls
//! the distance with its own slip (the tyre's path is `slip` longer or shorter, seeded per
//! run), its true diameter differs from the nominal one the VOC assumes by
//! `diameter_error` (wear, pressure, load), and the encoder counts whole counts of
//! `counts_per_rev`. The VOC takes the mean of the two wheels for the distance and their
//! difference over the `track_mm` for the turn, as dead reckoning does. Its errors are then:
//! * along the lane: the true distance less the measured one — a map carried too far back
//!   (or not far enough);
//! * the turn it believes the vehicle made, which it did not: the map rotated by that
//!   angle, a drift across the lane of `tan θ` per mm along it ([`VocPlacement`]), and,
//!   integrated over the drive (a constant turn rate), a shift across the lane of D·θ/2.
//!
//! `[vss.voc] model = "configured"` (the default) keeps the configured `voc_offset_mm` and
//! `voc_drift_mm_per_m` (the scenarios' errors, as before); `"encoders"` replaces them by
//! this model's, per seed.

use acsm_core::geometry::Point;
use acsm_lss::rng::Rng;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VocModel {
    /// The configured offset and drift.
    #[default]
    Configured,
    /// Dead reckoning from two wheel encoders over the 40 ft drive.
    Encoders,
}

/// `[vss.voc]`: the VOC's model and its wheels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VocConfig {
    pub model: VocModel,
    /// From the camera's scan line to the robot's workspace (mm): 40 ft.
    pub camera_ahead_mm: f64,
    /// The wheels' nominal diameter (mm).
    pub wheel_diameter_mm: f64,
    /// The true diameter's relative error, RMS per wheel (0.05 %: a calibrated pair; the
    /// difference between the two wheels turns the map, the dominant error).
    pub diameter_error: f64,
    /// The tyre's slip: its path's relative error over the drive, RMS per wheel.
    pub slip: f64,
    /// Encoder counts per wheel revolution.
    pub counts_per_rev: u32,
    /// Between the encoded wheels (mm).
    pub track_mm: f64,
}

impl Default for VocConfig {
    fn default() -> Self {
        Self {
            model: VocModel::Configured,
            camera_ahead_mm: 12_192.0,
            wheel_diameter_mm: 700.0,
            diameter_error: 0.0005,
            slip: 0.0005,
            counts_per_rev: 1024,
            track_mm: 1800.0,
        }
    }
}

/// The VOC's error carried into the map: (offset in x and y, drift across per mm along).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VocError {
    pub offset: Point,
    pub drift_per_mm: f64,
}

impl VocConfig {
    pub fn check(&self) -> Result<(), acsm_core::config::ConfigError> {
        acsm_core::config::ConfigError::ranges(&[
            (
                "vss.voc.camera_ahead_mm",
                self.camera_ahead_mm,
                0.0,
                1e6,
                "0 to 1e6 mm",
            ),
            (
                "vss.voc.wheel_diameter_mm",
                self.wheel_diameter_mm,
                10.0,
                1e4,
                "10 to 1e4 mm",
            ),
            (
                "vss.voc.diameter_error",
                self.diameter_error,
                0.0,
                0.2,
                "0 to 0.2",
            ),
            ("vss.voc.slip", self.slip, 0.0, 0.2, "0 to 0.2"),
            (
                "vss.voc.counts_per_rev",
                self.counts_per_rev as f64,
                1.0,
                1e7,
                "1 to 1e7",
            ),
            (
                "vss.voc.track_mm",
                self.track_mm,
                100.0,
                1e4,
                "100 to 1e4 mm",
            ),
        ])
    }

    /// The drive's dead-reckoning error for a run's seed.
    pub fn error(&self, seed: u64) -> VocError {
        let mut rng = Rng::new(seed ^ 0x0000_0C0C);
        let mut wheel = || {
            (
                1.0 + self.diameter_error * rng.gauss(),
                self.slip * rng.gauss(),
            )
        };
        let (left, right) = (wheel(), wheel());
        self.dead_reckon([left.0, right.0], [left.1, right.1])
    }

    /// The error with the wheels' true diameters (as ratios to the nominal) and slips given.
    pub fn dead_reckon(&self, diameter_ratio: [f64; 2], slip: [f64; 2]) -> VocError {
        let d = self.camera_ahead_mm;
        let circumference = std::f64::consts::PI * self.wheel_diameter_mm;
        let mut measured = [0.0; 2];
        for (m, (ratio, s)) in measured
            .iter_mut()
            .zip(diameter_ratio.into_iter().zip(slip))
        {
            let rolled = d * (1.0 + s);
            // Whole counts of the true wheel, read as the nominal wheel's.
            let counts = (rolled / (circumference * ratio) * self.counts_per_rev as f64).floor();
            *m = counts / self.counts_per_rev as f64 * circumference;
        }
        let distance = 0.5 * (measured[0] + measured[1]);
        // Left wheel first: a right wheel that measures more is a turn to the left (+y).
        let turn = (measured[1] - measured[0]) / self.track_mm;
        VocError {
            // The map is carried back by what the VOC measured, the crack by what was driven.
            offset: Point::new(d - distance, 0.5 * d * turn),
            drift_per_mm: turn.tan(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_wheels_carry_the_map_to_within_one_count() {
        let cfg = VocConfig {
            diameter_error: 0.0,
            slip: 0.0,
            ..VocConfig::default()
        };
        let count = std::f64::consts::PI * cfg.wheel_diameter_mm / cfg.counts_per_rev as f64;
        for seed in 0..20 {
            let e = cfg.error(seed);
            assert!(e.offset.x >= 0.0 && e.offset.x < count, "{e:?}");
            assert_eq!((e.offset.y, e.drift_per_mm), (0.0, 0.0));
        }
    }

    #[test]
    fn a_wheel_one_percent_large_carries_the_map_short_and_turns_it() {
        let cfg = VocConfig::default();
        let d = cfg.camera_ahead_mm;
        let count = std::f64::consts::PI * cfg.wheel_diameter_mm / cfg.counts_per_rev as f64;
        // Both wheels 1 % larger than the VOC thinks: it counts 1 % too few turns.
        let e = cfg.dead_reckon([1.01, 1.01], [0.0, 0.0]);
        assert!((e.offset.x - d * (1.0 - 1.0 / 1.01)).abs() < count, "{e:?}");
        assert!(e.offset.y.abs() < 1e-9 && e.drift_per_mm.abs() < 1e-9);
        // The right wheel alone: the VOC believes the vehicle turned right (−y) by the
        // difference over the track.
        let e = cfg.dead_reckon([1.0, 1.01], [0.0, 0.0]);
        let turn = (d / 1.01 - d) / cfg.track_mm;
        assert!(
            (e.drift_per_mm - turn.tan()).abs() < 2.0 * count / cfg.track_mm,
            "{e:?}"
        );
        assert!(
            (e.offset.y - 0.5 * d * turn).abs() < d * count / cfg.track_mm,
            "{e:?}"
        );
        assert!(e.offset.y < -30.0, "{e:?}");
    }

    #[test]
    fn the_errors_spread_as_the_wheels_do() {
        let cfg = VocConfig::default();
        let n = 4000;
        let (mut sx, mut sy, mut sd) = (0.0, 0.0, 0.0);
        for seed in 0..n {
            let e = cfg.error(seed);
            sx += e.offset.x * e.offset.x;
            sy += e.offset.y * e.offset.y;
            sd += e.drift_per_mm * e.drift_per_mm;
        }
        let (rx, ry, rd) = (
            (sx / n as f64).sqrt(),
            (sy / n as f64).sqrt(),
            (sd / n as f64).sqrt(),
        );
        // Along: D · √(σd² + σs²) / √2 for the mean of two wheels (6 mm by default).
        let per_wheel = (cfg.diameter_error.powi(2) + cfg.slip.powi(2)).sqrt();
        let along = cfg.camera_ahead_mm * per_wheel / 2f64.sqrt();
        assert!((rx / along - 1.0).abs() < 0.08, "{rx} vs {along}");
        // The turn: D · √2 · σ / track; across: D/2 of it.
        let turn = cfg.camera_ahead_mm * per_wheel * 2f64.sqrt() / cfg.track_mm;
        assert!((rd / turn - 1.0).abs() < 0.08, "{rd} vs {turn}");
        assert!(
            (ry / (0.5 * cfg.camera_ahead_mm * turn) - 1.0).abs() < 0.08,
            "{ry}"
        );
    }
}
