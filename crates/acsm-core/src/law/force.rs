//! The force-sensing variant (§4.6, App. B): compliant motion along a surface with the
//! Adept-3's force sensor, kept for the report's comparison of sensors (§4.4, §5.1).
//!
//! The force vector gives both the task frame and the error: the normal is the direction of
//! the sensed force, `atan2(Fy, Fx)`, the error `|F| − F0`; a PID (kp = −3, ki = −0.1)
//! turns the error into a move along that normal, and the tangential step `vg` moves along
//! the surface (the normal turned −90°, i.e. travel with the surface on the left).

use super::pid::{Pid, PidGains};
use crate::geometry::Pose;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    pub dt_s: f64,
    /// Contact force to hold, `F0`.
    pub setpoint: f64,
    pub step_mm: f64,
}

impl ForceGains {
    fn pid(&self) -> PidGains {
        PidGains {
            kp: self.kp,
            ki: self.ki,
            kd: self.kd,
            dt_s: self.dt_s,
        }
    }

    /// App. B.
    pub const ADEPT: Self = Self {
        kp: -3.0,
        ki: -0.1,
        kd: 0.0,
        dt_s: 0.3,
        setpoint: 1.0,
        step_mm: 8.0,
    };
}

#[derive(Clone, Debug)]
pub struct ForceLaw {
    gains: ForceGains,
    pid: Pid,
}

impl ForceLaw {
    pub fn new(gains: ForceGains) -> Self {
        Self {
            gains,
            pid: Pid::new(gains.pid()),
        }
    }

    /// The sensed force `(fx, fy)` as the task frame and the correction: the outward normal
    /// `atan2(Fy, Fx)` (or, with no force, the left of `heading_rad`), and the PID's output on
    /// `|F| − F0`, the distance (or, in App. A's velocity form, the speed) to move along it.
    pub fn normal_and_correction(&mut self, heading_rad: f64, fx: f64, fy: f64) -> (f64, f64) {
        let mag = libm::hypot(fx, fy);
        let u = self.pid.update(mag - self.gains.setpoint);
        let normal = if mag > 1e-12 {
            libm::atan2(fy, fx)
        } else {
            heading_rad + core::f64::consts::FRAC_PI_2
        };
        (normal, u)
    }

    /// Next target from the current position and the sensed force `(fx, fy)`.
    pub fn step(&mut self, pose: &Pose, fx: f64, fy: f64) -> Pose {
        // The contact force points away from the surface: it is the outward normal.
        let (normal, u) = self.normal_and_correction(pose.heading_rad, fx, fy);
        let heading = crate::angle::wrap_rad(normal - core::f64::consts::FRAC_PI_2);
        let frame = Pose::new(pose.x_mm, pose.y_mm, heading);
        // n̂(heading) is the outward normal; with kp < 0, too little force (err < 0) gives
        // u > 0, which must move toward the surface, i.e. along −n̂.
        let p = frame.at(self.gains.step_mm, -u);
        Pose::new(p.x, p.y, heading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A compliant wall below the tool, stiffness 0.2 N/mm: F = (0, 0.2·max(0, 5 − y)) away from
    /// the wall when closer than 5 mm. The law settles at |F| = F0 and travels along +x.
    #[test]
    fn holds_the_contact_force_and_slides_along() {
        let mut law = ForceLaw::new(ForceGains::ADEPT);
        let mut pose = Pose::new(0.0, 8.0, 0.0);
        let force = |p: &Pose| (0.0, 0.2 * (5.0 - p.y_mm).max(0.0));
        for _ in 0..200 {
            let (fx, fy) = force(&pose);
            pose = law.step(&pose, fx, fy);
        }
        let (_, fy) = force(&pose);
        assert!((fy - 1.0).abs() < 0.05, "force {fy}, y {}", pose.y_mm);
        assert!(pose.x_mm > 1000.0 && pose.heading_rad.abs() < 1e-9);
    }
}
