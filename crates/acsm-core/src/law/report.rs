//! The report's hybrid law as listed: `gen_point`, `for_law`, `r_law` (App. D, GMF A-510)
//! and the Adept-3 version (App. C).
//!
//! Step i (angles in degrees, lengths in mm, as in the listings):
//! * normal loop, PD on the offset: `fg = kp·err_i + kd·(err_i − err_{i−1})/dt` (§4.7.4:
//!   integral action here made the loop unstable, so none);
//! * crack direction from the two previous crack points `p_k = pose_k + err_k·n̂_k` (secant),
//!   or the least-squares line through the last N ([`Orientation::LeastSquares`], §4.7.5),
//!   or taken from the VSS path ([`ReportLaw::step_with_heading`], Mode 3, §4.3.3);
//! * orientation loop, PID on `rerr = direction − φ_{i−1}` wrapped to ±180° with the
//!   trapezoidal integral `gi_i = ki·dt/2·(rerr_i + rerr_{i−1}) + gi_{i−1}`;
//! * `φ_i = φ_{i−1} + rg`, and the next point `pose_i + vg·t̂(φ_i) + fg·n̂(φ_i)`.
//!
//! Decisions on the garbled listing: `|dx| < 0.01 → dx = ±0.01` keeps dx's sign (the
//! listing sets +0.01, which flips a crack running in −x); the listing's `gi[2] = ki·dt·.5`
//! lacks the `rerr` factor and rerr₂ = 0, so gi₂ = 0; the normal correction is applied along
//! +n̂ (see the sign convention in [`crate::geometry`]); `φ_{i−1}` is the previous *commanded*
//! heading, as the listing overwrites `phi[i]` after reading it from `curpos`.

use super::line_fit::fit_direction;
use crate::angle::wrap_deg;
use crate::geometry::{Point, Pose};

/// How the crack direction is estimated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Orientation {
    /// The listing: the direction between the two previous crack points.
    Secant,
    /// Least squares through the last `points` crack points (2..=[`HISTORY`]).
    LeastSquares { points: usize },
}

/// Crack points kept for the direction estimate.
pub const HISTORY: usize = 8;

/// Gains and step of the report's law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReportGains {
    pub normal_kp: f64,
    /// Per second: divided by `dt_s`.
    pub normal_kd: f64,
    pub rotation_kp: f64,
    pub rotation_ki: f64,
    pub rotation_kd: f64,
    /// The *estimated* step the derivative and integral use (not measured, App. D).
    pub dt_s: f64,
    /// Tangential feed-forward per step, `vg` (mm).
    pub step_mm: f64,
    pub orientation: Orientation,
}

impl ReportGains {
    /// App. D, GMF A-510: kp .12, kd .035, rotation kp .04, ki .007, dt .05, vg 10.
    pub const GMF: Self = Self {
        normal_kp: 0.12,
        normal_kd: 0.035,
        rotation_kp: 0.04,
        rotation_ki: 0.007,
        rotation_kd: 0.0,
        dt_s: 0.05,
        step_mm: 10.0,
        orientation: Orientation::Secant,
    };
    /// App. C, Adept-3: kp .1, kd 0, rotation kp .05, ki 0, dt .3, vg 8.
    pub const ADEPT: Self = Self {
        normal_kp: 0.1,
        normal_kd: 0.0,
        rotation_kp: 0.05,
        rotation_ki: 0.0,
        rotation_kd: 0.0,
        dt_s: 0.3,
        step_mm: 8.0,
        orientation: Orientation::Secant,
    };
}

#[derive(Clone, Copy, Debug, Default)]
struct Sample {
    x: f64,
    y: f64,
    phi_deg: f64,
    err: f64,
}

/// The law's state across steps: fixed-size history, no allocation.
#[derive(Clone, Debug)]
pub struct ReportLaw {
    gains: ReportGains,
    phi0_deg: f64,
    /// Steps taken so far (the listing's `i`, starting at 1 for the taught start).
    i: u32,
    hist: [Sample; HISTORY],
    prev_err: f64,
    prev_rerr: f64,
    gi: f64,
}

impl ReportLaw {
    /// Starts at the taught start heading `phi0_deg` (`spoint`, App. D).
    pub fn new(gains: ReportGains, phi0_deg: f64) -> Self {
        Self {
            gains,
            phi0_deg,
            i: 0,
            hist: [Sample::default(); HISTORY],
            prev_err: 0.0,
            prev_rerr: 0.0,
            gi: 0.0,
        }
    }

    pub fn gains(&self) -> &ReportGains {
        &self.gains
    }

    fn sample(&self, back: u32) -> &Sample {
        // hist[(i − back) mod HISTORY]; callers ensure back < i.
        &self.hist[((self.i - back) as usize) % HISTORY]
    }

    /// One step of `gen_point`: `pose` is the robot's current pose (`curpos`), `offset_mm` the
    /// latest LSS reading (`None` = "no crack found": the previous error is reused, as
    /// `sens_com` does). Returns the next target pose.
    pub fn step(&mut self, pose: &Pose, offset_mm: Option<f64>) -> Pose {
        self.advance(pose, offset_mm, None)
    }

    /// Mode 3 (§4.3.3, §4.8.6): the heading comes open-loop from the VSS path direction at
    /// this x (`path_heading_deg`); the LSS closes the position loop only.
    pub fn step_with_heading(
        &mut self,
        pose: &Pose,
        offset_mm: Option<f64>,
        path_heading_deg: f64,
    ) -> Pose {
        self.advance(pose, offset_mm, Some(path_heading_deg))
    }

    fn advance(&mut self, pose: &Pose, offset_mm: Option<f64>, heading: Option<f64>) -> Pose {
        let g = self.gains;
        self.i += 1;
        let i = self.i;
        let err = if i == 1 {
            0.0
        } else {
            offset_mm.unwrap_or(self.prev_err)
        };
        // for_law: PD on the offset.
        let fg = g.normal_kp * err
            + if i == 1 {
                g.normal_kd * err / g.dt_s
            } else {
                g.normal_kd * (err - self.prev_err) / g.dt_s
            };
        let phi = if let Some(h) = heading {
            wrap_deg(h)
        } else if i <= 2 {
            self.prev_rerr = 0.0;
            self.gi = 0.0;
            self.phi0_deg
        } else {
            let direction = self.direction_deg();
            let rerr = wrap_deg(direction - self.sample(1).phi_deg);
            // r_law: PID with the trapezoidal integral.
            self.gi += g.rotation_ki * g.dt_s * 0.5 * (rerr + self.prev_rerr);
            let rg =
                g.rotation_kp * rerr + self.gi + g.rotation_kd * (rerr - self.prev_rerr) / g.dt_s;
            self.prev_rerr = rerr;
            wrap_deg(self.sample(1).phi_deg + rg)
        };
        self.hist[(i as usize) % HISTORY] = Sample {
            x: pose.x_mm,
            y: pose.y_mm,
            phi_deg: phi,
            err,
        };
        self.prev_err = err;
        let target = Pose::new(pose.x_mm, pose.y_mm, phi.to_radians());
        let next = target.at(g.step_mm, fg);
        Pose::new(next.x, next.y, phi.to_radians())
    }

    /// Crack direction (deg) from the crack points of the previous steps.
    fn direction_deg(&self) -> f64 {
        let crack_point = |s: &Sample| Pose::new(s.x, s.y, s.phi_deg.to_radians()).at(0.0, s.err);
        match self.gains.orientation {
            Orientation::Secant => {
                let p1 = crack_point(self.sample(2));
                let p2 = crack_point(self.sample(1));
                let mut dx = p2.x - p1.x;
                let dy = p2.y - p1.y;
                if dx.abs() < 0.01 {
                    dx = if dx < 0.0 { -0.01 } else { 0.01 };
                }
                libm::atan2(dy, dx).to_degrees()
            }
            Orientation::LeastSquares { points } => {
                // Steps 1..i−1 hold samples; use the last `points` of them.
                let avail = (self.i - 1) as usize;
                let k = points.clamp(2, HISTORY).min(avail);
                let pts = (0..k).rev().map(|b| crack_point(self.sample(b as u32 + 1)));
                fit_direction(pts.clone().map(|p: Point| p))
                    .map(f64::to_degrees)
                    .unwrap_or(self.sample(1).phi_deg)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// App. D by hand: start at (0, 0) heading 0°, the crack a line y = 5 (5 mm to the left).
    #[test]
    fn first_steps_match_the_listing_by_hand() {
        let mut law = ReportLaw::new(ReportGains::GMF, 0.0);
        // i = 1: err forced to 0 (err[1]=0): fg = 0, φ = φ0 → (10, 0).
        let t1 = law.step(&Pose::new(0.0, 0.0, 0.0), Some(5.0));
        assert!((t1.x_mm - 10.0).abs() < 1e-12 && t1.y_mm.abs() < 1e-12);
        // i = 2: err = 5: fg = .12·5 + .035·(5 − 0)/.05 = 0.6 + 3.5 = 4.1, φ = φ0 → (20, 4.1).
        let t2 = law.step(&Pose::new(10.0, 0.0, 0.0), Some(5.0));
        assert!(
            (t2.x_mm - 20.0).abs() < 1e-12 && (t2.y_mm - 4.1).abs() < 1e-12,
            "{t2:?}"
        );
        // i = 3 at (20, 4.1), err = 0.9: fg = .12·.9 + .035·(.9 − 5)/.05 = .108 − 2.87 = −2.762.
        // crack points: p1 = (0, 0) + 0·n̂ = (0, 0); p2 = (10, 0) + 5·n̂ = (10, 5):
        // direction = atan2(5, 10) = 26.565°, rerr = 26.565 − 0,
        // gi = .007·.05/2·(26.565 + 0) = .0046489, rg = .04·26.565 + .0046489 = 1.067250.
        let t3 = law.step(&Pose::new(20.0, 4.1, 0.0), Some(0.9));
        let dir = (5.0f64).atan2(10.0).to_degrees();
        let rg = 0.04 * dir + 0.007 * 0.05 / 2.0 * dir;
        let phi = rg.to_radians();
        let fg = 0.12 * 0.9 + 0.035 * (0.9 - 5.0) / 0.05;
        assert!((t3.heading_rad - phi).abs() < 1e-12);
        let want_x = 20.0 + 10.0 * phi.cos() - fg * phi.sin();
        let want_y = 4.1 + 10.0 * phi.sin() + fg * phi.cos();
        assert!(
            (t3.x_mm - want_x).abs() < 1e-12 && (t3.y_mm - want_y).abs() < 1e-12,
            "{t3:?}"
        );
    }

    /// The loop pulls the tool onto a straight crack from either side (sign convention).
    #[test]
    fn converges_from_both_sides() {
        for presets in [ReportGains::GMF, ReportGains::ADEPT] {
            for start_offset in [-20.0, 20.0] {
                let gains = ReportGains {
                    orientation: Orientation::LeastSquares { points: 5 },
                    ..presets
                };
                let mut law = ReportLaw::new(gains, 0.0);
                // Crack: the line y = 0; tool starts at y = −offset (crack at +offset on the left).
                let mut pose = Pose::new(0.0, -start_offset, 0.0);
                for _ in 0..300 {
                    // Relative proximity: the crack's distance along the scan line (n̂).
                    let n = pose.normal();
                    let offset = -pose.y_mm / n.y;
                    pose = law.step(&pose, Some(offset));
                }
                assert!(
                    pose.y_mm.abs() < 0.5,
                    "{presets:?} from {start_offset}: y = {}",
                    pose.y_mm
                );
                assert!(
                    pose.heading_rad.abs() < 0.05,
                    "heading {}",
                    pose.heading_rad
                );
            }
        }
    }

    #[test]
    fn mode3_takes_the_path_heading() {
        let mut law = ReportLaw::new(ReportGains::GMF, 0.0);
        for _ in 0..3 {
            law.step_with_heading(&Pose::new(0.0, 0.0, 0.0), Some(0.0), 30.0);
        }
        let t = law.step_with_heading(&Pose::new(0.0, 0.0, 0.0), Some(0.0), 30.0);
        assert!((t.heading_rad.to_degrees() - 30.0).abs() < 1e-9);
        assert!((t.x_mm - 10.0 * 30f64.to_radians().cos()).abs() < 1e-9);
    }
}
