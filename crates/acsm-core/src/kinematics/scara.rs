//! Forward and inverse kinematics of the GMF A-510 in the road plane (App. E, App. H).
//!
//! Links 16.0 in (406.4 mm) and 13.1 in (332.7 mm); axis 1 (shoulder) and axis 3 (elbow)
//! ±150°, wrist 540° of travel (±270°). z is a separate ball-screw axis and plays no part in
//! the planar problem. Positions are in the arm's base frame (base on the slide carriage).
//! The tool's heading is θ1 + θ3 + θ4.

use crate::angle::{wrap_rad, wrap_rad_f32};
use core::fmt;

/// Elbow configuration. `Right`: θ3 < 0 (elbow clockwise of the shoulder–tool line seen
/// from above); `Left`: θ3 > 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArmConfig {
    Left,
    Right,
}

impl ArmConfig {
    /// The other elbow configuration.
    pub fn other(self) -> Self {
        match self {
            Self::Left => Self::Right,
            Self::Right => Self::Left,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joints {
    pub shoulder_rad: f64,
    pub elbow_rad: f64,
    pub wrist_rad: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaraLimits {
    pub link1_mm: f64,
    pub link2_mm: f64,
    pub shoulder_max_rad: f64,
    pub elbow_max_rad: f64,
    pub wrist_max_rad: f64,
    /// The usable workspace's radius. App. F calls it "75% of maximum extension (22.1 in.
    /// from center)" and the listing uses 561 mm; 75% of 739.1 mm would be 554 mm, so the
    /// listing's number is taken (≈ 76%).
    pub usable_radius_mm: f64,
}

impl Default for ScaraLimits {
    fn default() -> Self {
        Self {
            link1_mm: 406.4,
            link2_mm: 332.7,
            shoulder_max_rad: 150f64.to_radians(),
            elbow_max_rad: 150f64.to_radians(),
            wrist_max_rad: 270f64.to_radians(),
            usable_radius_mm: 561.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KinematicsError {
    /// Further than the usable reach (75% of full extension).
    BeyondReach { radius_mm: f64, max_mm: f64 },
    /// Closer to the shoulder than the elbow limit allows.
    InsideMinimumRadius { radius_mm: f64, min_mm: f64 },
    /// Reachable, but a joint would pass its limit in this configuration.
    JointLimit {
        joint: &'static str,
        angle_deg: f64,
        limit_deg: f64,
    },
    /// A coordinate or the heading is NaN or infinite: no pose at all.
    NotFinite,
}

impl fmt::Display for KinematicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::BeyondReach { radius_mm, max_mm } => write!(
                f,
                "point {radius_mm:.1} mm from the shoulder is beyond the usable reach {max_mm:.1} mm"
            ),
            Self::InsideMinimumRadius { radius_mm, min_mm } => write!(
                f,
                "point {radius_mm:.1} mm from the shoulder is inside the minimum radius {min_mm:.1} mm"
            ),
            Self::JointLimit {
                joint,
                angle_deg,
                limit_deg,
            } => write!(
                f,
                "{joint} would be at {angle_deg:.1}°, past its ±{limit_deg:.1}° limit"
            ),
            Self::NotFinite => write!(f, "a coordinate or the heading is not a finite number"),
        }
    }
}

impl core::error::Error for KinematicsError {}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scara {
    pub limits: ScaraLimits,
}

impl Default for Scara {
    fn default() -> Self {
        Self {
            limits: ScaraLimits::default(),
        }
    }
}

impl Scara {
    /// Usable reach (561 mm for the A-510, App. F).
    pub fn max_radius_mm(&self) -> f64 {
        self.limits
            .usable_radius_mm
            .min(self.limits.link1_mm + self.limits.link2_mm)
    }

    /// Closest reach, with the elbow at its limit.
    pub fn min_radius_mm(&self) -> f64 {
        let l = &self.limits;
        libm::sqrt(
            l.link1_mm * l.link1_mm
                + l.link2_mm * l.link2_mm
                + 2.0 * l.link1_mm * l.link2_mm * libm::cos(l.elbow_max_rad),
        )
    }

    /// Tool position and heading in the base frame.
    pub fn forward(&self, j: &Joints) -> (f64, f64, f64) {
        let l = &self.limits;
        let a = j.shoulder_rad;
        let b = j.shoulder_rad + j.elbow_rad;
        (
            l.link1_mm * libm::cos(a) + l.link2_mm * libm::cos(b),
            l.link1_mm * libm::sin(a) + l.link2_mm * libm::sin(b),
            wrap_rad(b + j.wrist_rad),
        )
    }

    /// Joints that put the tool at `(x, y)` with `heading_rad`, in configuration `config`,
    /// within the usable workspace.
    pub fn inverse(
        &self,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
        config: ArmConfig,
    ) -> Result<Joints, KinematicsError> {
        self.inverse_within(x_mm, y_mm, heading_rad, config, self.max_radius_mm())
    }

    /// As [`Scara::inverse`], allowing reach up to `max_radius_mm` (the controller's own
    /// out-of-range check uses the arm's full reach, not the usable 561 mm).
    pub fn inverse_within(
        &self,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
        config: ArmConfig,
        max_radius_mm: f64,
    ) -> Result<Joints, KinematicsError> {
        if !(x_mm.is_finite() && y_mm.is_finite() && heading_rad.is_finite()) {
            return Err(KinematicsError::NotFinite);
        }
        let l = &self.limits;
        // The reach in f64 on the squared radius (a boundary decision the controller's
        // workspace model and the robot's solver must take alike; no square root unless it
        // is refused); the angles in f32 — the Cortex-M4F's FPU is single precision and f64
        // trigonometry is software there (issue #15). Error budget: f32 carries 7 digits,
        // 0.1 µm at the 739 mm reach; acosf, atan2f, sinf and cosf are within an ulp or two,
        // so a joint angle is good to ~2·10⁻⁷ rad and the tool to ~0.2 µm (tested: IK then
        // FK within 0.5 µm over the workspace) — far under the LSS's 0.15 mm spacing.
        let r2 = x_mm * x_mm + y_mm * y_mm;
        let max = max_radius_mm.min(l.link1_mm + l.link2_mm);
        if r2 > (max + 1e-9) * (max + 1e-9) {
            return Err(KinematicsError::BeyondReach {
                radius_mm: libm::sqrt(r2),
                max_mm: max,
            });
        }
        let (l1, l2) = (l.link1_mm as f32, l.link2_mm as f32);
        let c3 = (r2 as f32 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        // Inside the minimum radius: the elbow would bend past its limit (the radius is
        // l1² + l2² + 2·l1·l2·cos θ3, so r < r_min is cos θ3 < cos θ3max).
        if c3 < libm::cosf(l.elbow_max_rad as f32) {
            return Err(KinematicsError::InsideMinimumRadius {
                radius_mm: libm::sqrt(r2),
                min_mm: self.min_radius_mm(),
            });
        }
        let c3 = c3.clamp(-1.0, 1.0);
        let mut elbow = libm::acosf(c3);
        if config == ArmConfig::Right {
            elbow = -elbow;
        }
        let shoulder = wrap_rad_f32(
            libm::atan2f(y_mm as f32, x_mm as f32)
                - libm::atan2f(l2 * libm::sinf(elbow), l1 + l2 * libm::cosf(elbow)),
        );
        let (shoulder, elbow) = (shoulder as f64, elbow as f64);
        // The wrist has more than a turn of travel: pick the equivalent angle nearest zero.
        // In f64 from the f32 angles, so that the three sum to the heading exactly (the
        // tool's orientation is the command's); the terms lie within ±3π, so two
        // corrections by a turn wrap it without a remainder.
        let heading =
            if heading_rad > -core::f64::consts::PI && heading_rad <= core::f64::consts::PI {
                heading_rad
            } else {
                wrap_rad(heading_rad)
            };
        let mut wrist = heading - shoulder - elbow;
        for _ in 0..2 {
            if wrist > core::f64::consts::PI {
                wrist -= core::f64::consts::TAU;
            } else if wrist <= -core::f64::consts::PI {
                wrist += core::f64::consts::TAU;
            }
        }
        let j = Joints {
            shoulder_rad: shoulder,
            elbow_rad: elbow,
            wrist_rad: wrist,
        };
        for (joint, angle, limit) in [
            ("shoulder (axis 1)", shoulder, l.shoulder_max_rad),
            ("elbow (axis 3)", elbow, l.elbow_max_rad),
            ("wrist (axis 4)", wrist, l.wrist_max_rad),
        ] {
            // In f32 the elbow can land an ulp past its limit at the minimum radius.
            if angle.abs() > limit + 1e-6 {
                return Err(KinematicsError::JointLimit {
                    joint,
                    angle_deg: angle.to_degrees(),
                    limit_deg: limit.to_degrees(),
                });
            }
        }
        Ok(j)
    }

    /// The configuration rule by workspace region (App. F: "a simple matter to write code to
    /// determine the best arm configuration for various areas of the workspace"; Fig E.3):
    /// keep `current` while it reaches the point; otherwise `Left` (θ3 > 0) for y ≥ 0 in the
    /// base frame and `Right` for y < 0 — the one configuration that reaches region B on
    /// that side (behind the base at the rear slide limit, where the shoulder's ±150° leaves
    /// one elbow only), so a crack that starts on one side of the slide's axis and runs
    /// behind the base on that side needs no change of configuration. In front of the base
    /// (the arc of App. F) both configurations reach every point; the other is taken only
    /// when the preferred one cannot reach.
    pub fn choose(
        &self,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
        current: Option<ArmConfig>,
    ) -> Result<(ArmConfig, Joints), KinematicsError> {
        if let Some(c) = current {
            if let Ok(j) = self.inverse(x_mm, y_mm, heading_rad, c) {
                return Ok((c, j));
            }
        }
        let preferred = if y_mm >= 0.0 {
            ArmConfig::Left
        } else {
            ArmConfig::Right
        };
        let other = preferred.other();
        match self.inverse(x_mm, y_mm, heading_rad, preferred) {
            Ok(j) => Ok((preferred, j)),
            Err(e) => self
                .inverse(x_mm, y_mm, heading_rad, other)
                .map(|j| (other, j))
                .map_err(|_| e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn reach_matches_the_report() {
        let s = Scara::default();
        assert_eq!(s.max_radius_mm(), 561.0);
        assert!(
            (s.min_radius_mm() - 204.1).abs() < 0.1,
            "{}",
            s.min_radius_mm()
        );
        let (x, y, h) = s.forward(&Joints {
            shoulder_rad: 0.0,
            elbow_rad: 0.0,
            wrist_rad: 0.0,
        });
        assert!((x - 739.1).abs() < 1e-9 && y == 0.0 && h == 0.0);
    }

    #[test]
    fn analytic_pose_at_right_angle_elbow() {
        // θ1 = 0, θ3 = 90°: tool at (l1, l2), heading 90° + θ4.
        let s = Scara::default();
        let (x, y, h) = s.forward(&Joints {
            shoulder_rad: 0.0,
            elbow_rad: core::f64::consts::FRAC_PI_2,
            wrist_rad: -0.5,
        });
        assert!(
            (x - 406.4).abs() < 1e-9
                && (y - 332.7).abs() < 1e-9
                && (h - (core::f64::consts::FRAC_PI_2 - 0.5)).abs() < 1e-12
        );
        let j = s.inverse(406.4, 332.7, h, ArmConfig::Left).unwrap();
        // The angles are f32's (issue #15): good to a few 10⁻⁷ rad.
        assert!(
            j.shoulder_rad.abs() < 1e-6
                && (j.elbow_rad - core::f64::consts::FRAC_PI_2).abs() < 1e-6,
            "{j:?}"
        );
    }

    #[test]
    fn unreachable_points_are_typed_errors() {
        let s = Scara::default();
        assert!(matches!(
            s.inverse(600.0, 0.0, 0.0, ArmConfig::Left),
            Err(KinematicsError::BeyondReach { .. })
        ));
        assert!(matches!(
            s.inverse(50.0, 0.0, 0.0, ArmConfig::Left),
            Err(KinematicsError::InsideMinimumRadius { .. })
        ));
        // With the shoulder limited to ±90°, a point behind the base needs more.
        let mut narrow = s;
        narrow.limits.shoulder_max_rad = 90f64.to_radians();
        assert!(matches!(
            narrow.inverse(-400.0, 0.0, 0.0, ArmConfig::Right),
            Err(KinematicsError::JointLimit {
                joint: "shoulder (axis 1)",
                ..
            })
        ));
        assert!(narrow.choose(-400.0, 0.0, 0.0, None).is_err());
    }

    proptest! {
        /// IK then FK returns the pose within 0.5 µm (f32 angles, issue #15) over the usable workspace, in both
        /// configurations, and every solution is within the joint limits.
        #[test]
        fn inverse_then_forward_is_identity(r in 0.0f64..1.0, a in -1.5f64..1.5, h in -3.1f64..3.1, left in any::<bool>()) {
            let s = Scara::default();
            let radius = s.min_radius_mm() + r * (s.max_radius_mm() - s.min_radius_mm());
            let (x, y) = (radius * a.cos(), radius * a.sin());
            let cfg = if left { ArmConfig::Left } else { ArmConfig::Right };
            match s.inverse(x, y, h, cfg) {
                Ok(j) => {
                    let (fx, fy, fh) = s.forward(&j);
                    prop_assert!((fx - x).abs() < 5e-4 && (fy - y).abs() < 5e-4, "{fx} {fy}");
                    prop_assert!(wrap_rad(fh - h).abs() < 1e-6);
                    prop_assert!(j.shoulder_rad.abs() <= s.limits.shoulder_max_rad + 1e-6);
                    prop_assert!(j.elbow_rad.abs() <= s.limits.elbow_max_rad + 1e-6);
                }
                Err(KinematicsError::JointLimit { .. }) => {
                    // Then the rule's other configuration must reach it (the front half-plane).
                    prop_assert!(s.choose(x, y, h, None).is_ok());
                }
                Err(e) => prop_assert!(false, "{e}"),
            }
        }
    }
}
