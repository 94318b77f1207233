//! The report's discrete PID (App. A's `gain`, App. B's `for_law`): a trapezoidal integral
//! and a backward-difference derivative on the sampled error, `u = kp·e + ki·∫e + kd·ė`.
//! One implementation for the force law and the three-sensor comparison of §5.1.

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// The sample period the integral and derivative are taken over (s).
    pub dt_s: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct Pid {
    gains: PidGains,
    prev_err: f64,
    integral: f64,
    first: bool,
}

impl Pid {
    pub fn new(gains: PidGains) -> Self {
        Self {
            gains,
            prev_err: 0.0,
            integral: 0.0,
            first: true,
        }
    }

    pub fn gains(&self) -> PidGains {
        self.gains
    }

    /// The output for this sample's error. The first sample integrates from zero and has no
    /// derivative, as App. A starts `e(1) = 0`.
    pub fn update(&mut self, err: f64) -> f64 {
        let g = self.gains;
        let prev = if self.first { 0.0 } else { self.prev_err };
        self.integral += g.ki * g.dt_s * 0.5 * (err + prev);
        let derivative = if self.first {
            0.0
        } else {
            (err - prev) / g.dt_s
        };
        self.prev_err = err;
        self.first = false;
        g.kp * err + self.integral + g.kd * derivative
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the closed forms: a constant error e gives kp·e + ki·e·dt·(k − ½) at sample k
    /// (the first trapezoid is from 0 to e), and a ramp e = r·k·dt has derivative r.
    #[test]
    fn integral_and_derivative_are_the_trapezoid_and_the_difference() {
        let g = PidGains {
            kp: 2.0,
            ki: 0.5,
            kd: 0.0,
            dt_s: 0.1,
        };
        let mut pid = Pid::new(g);
        for k in 1..=20 {
            let u = pid.update(3.0);
            let want = 2.0 * 3.0 + 0.5 * 3.0 * 0.1 * (k as f64 - 0.5);
            assert!((u - want).abs() < 1e-12, "sample {k}: {u} vs {want}");
        }
        let mut pd = Pid::new(PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 1.5,
            dt_s: 0.1,
        });
        assert_eq!(pd.update(0.0), 0.0);
        for k in 1..10 {
            let u = pd.update(0.7 * k as f64 * 0.1);
            assert!((u - 1.5 * 0.7).abs() < 1e-12, "{u}");
        }
    }
}
