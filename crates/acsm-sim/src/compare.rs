//! The report's comparison of three sensors on one plant (§4.4, §5.1, Fig 5.1–5.3, App. A).
//!
//! The MATLAB simulation of App. A, rebuilt: per Cartesian axis the plant
//! 36864 / (s² + 105.6 s + 36864) (position in, position out), a loop step dt = 0.02 s in
//! which the end-effector first moves along the estimated normal with the velocity of a PID
//! on the sensed error (kp 20, ki 10) and then along the estimated tangent with velocity v.
//! Units are inches, as in the report's figures. The three sensors differ in what they give:
//!
//! * **force** — the distance to the path and the path's direction (the force vector);
//! * **absolute proximity** — the shortest distance only; the direction comes from the
//!   tool's own motion (secant of its last two positions);
//! * **relative proximity (the LSS)** — the distance *along the scan line*, which lies across
//!   the tool's heading, so the reading depends on the orientation; as in the report's
//!   simulation (§5.1.2: "determined by looking at previous positions of the end-effector and
//!   taking secant lines") the direction comes from the tool's own motion.

use acsm_core::angle::wrap_rad;
use acsm_core::geometry::line_crosses_segment;
use acsm_core::geometry::{Point, Pose};
use acsm_lss::Crack;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sensor {
    Force,
    AbsoluteProximity,
    RelativeProximity,
}

impl Sensor {
    pub const ALL: [Sensor; 3] = [
        Sensor::Force,
        Sensor::AbsoluteProximity,
        Sensor::RelativeProximity,
    ];
    pub fn name(&self) -> &'static str {
        match self {
            Self::Force => "force",
            Self::AbsoluteProximity => "absolute proximity",
            Self::RelativeProximity => "relative proximity (LSS)",
        }
    }
}

/// One run of App. A's loop.
#[derive(Clone, Debug)]
pub struct Trace {
    pub sensor: Sensor,
    pub t_s: Vec<f64>,
    pub x_in: Vec<f64>,
    pub y_in: Vec<f64>,
    /// Signed true distance to the path (in, + = left of the path's direction).
    pub error_in: Vec<f64>,
    pub start_error_in: f64,
    /// Largest excursion past the path, as a share of the start error.
    pub overshoot: f64,
    /// Time after which |error| stays under 2% of the start error (s); `None` if never.
    pub settling_s: Option<f64>,
    pub rms_in: f64,
}

/// The report's two paths (Fig 4.12): `yx`, y = x; `kink`, y = x up to x = 4 then slope 0.5.
pub fn path(name: &str) -> Option<Crack> {
    let p = Point::new;
    match name {
        "yx" => Some(Crack::from_vertices(
            &[p(-1.0, -1.0), p(30.0, 30.0)],
            0.25,
            0.4,
        )),
        "kink" => Some(Crack::from_vertices(
            &[p(-1.0, -1.0), p(4.0, 4.0), p(30.0, 17.0)],
            0.25,
            0.4,
        )),
        _ => None,
    }
}

const WN: f64 = 192.0;
const ZETA: f64 = 105.6 / (2.0 * 192.0);
const DT: f64 = 0.02;
const SUB: usize = 80;
const KP: f64 = 20.0;
const KI: f64 = 10.0;

/// Signed distance from `p` to the polyline and the path direction there.
fn signed_distance(c: &Crack, p: Point) -> (f64, f64) {
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for s in &c.segments {
        let (t, d) = s.closest(p);
        if d < best.0.abs() {
            let dir = s.b - s.a;
            let q = s.a + dir * t;
            let side = dir.x * (p.y - q.y) - dir.y * (p.x - q.x);
            best = (if side >= 0.0 { d } else { -d }, dir.y.atan2(dir.x), 0.0);
        }
    }
    (best.0, best.1)
}

/// Distance along the scan line (across `pose`'s heading, + = left) to the path.
fn along_scan_line(c: &Crack, pose: &Pose) -> Option<f64> {
    let (n, s) = (pose.normal(), pose.position());
    c.segments
        .iter()
        .filter_map(|seg| line_crosses_segment(s, n, seg.a, seg.b))
        .fold(None, |best: Option<f64>, u| match best {
            Some(b) if b.abs() <= u.abs() => Some(b),
            _ => Some(u),
        })
}

struct Plant {
    pos: [f64; 2],
    vel: [f64; 2],
    cmd: [f64; 2],
}

impl Plant {
    /// Moves the command at velocity `v` for `DT`, integrating the axis dynamics.
    fn drive(&mut self, v: [f64; 2]) {
        let h = DT / SUB as f64;
        for _ in 0..SUB {
            for k in 0..2 {
                self.cmd[k] += v[k] * h;
                let acc = WN * WN * (self.cmd[k] - self.pos[k]) - 2.0 * ZETA * WN * self.vel[k];
                self.vel[k] += acc * h;
                self.pos[k] += self.vel[k] * h;
            }
        }
    }
    fn at(&self) -> Point {
        Point::new(self.pos[0], self.pos[1])
    }
}

/// Runs App. A's loop for `steps` steps from `start` with tangential speed `speed_in_s`.
pub fn simulate(
    c: &Crack,
    sensor: Sensor,
    start: Point,
    heading0: f64,
    speed_in_s: f64,
    steps: usize,
) -> Trace {
    let mut plant = Plant {
        pos: [start.x, start.y],
        vel: [0.0; 2],
        cmd: [start.x, start.y],
    };
    let mut heading = heading0;
    let (mut gi, mut prev_e) = (0.0, 0.0);
    let mut prev_pos = start;
    let mut tr = Trace {
        sensor,
        t_s: vec![],
        x_in: vec![],
        y_in: vec![],
        error_in: vec![],
        start_error_in: 0.0,
        overshoot: 0.0,
        settling_s: None,
        rms_in: 0.0,
    };
    let e0 = signed_distance(c, start).0;
    tr.start_error_in = e0;
    let mut t = 0.0;
    for k in 0..steps {
        let pose = Pose::new(plant.pos[0], plant.pos[1], heading);
        let (true_e, path_dir) = signed_distance(c, pose.position());
        // What the sensor gives, expressed as the error along the estimated normal n̂(heading).
        let (e, direction) = match sensor {
            Sensor::Force => (true_e.abs() * -true_e.signum(), Some(path_dir)),
            Sensor::AbsoluteProximity => (-true_e, None),
            Sensor::RelativeProximity => (
                along_scan_line(c, &pose).unwrap_or(-true_e.signum() * 2.0),
                None,
            ),
        };
        // Force: the normal is the path's own normal; the error is the distance to move.
        // PID on the error (trapezoidal integral, as App. A's `gain`).
        gi += KI * DT * 0.5 * (e + if k == 0 { 0.0 } else { prev_e });
        prev_e = e;
        let u = KP * e + gi;
        let frame = match sensor {
            Sensor::Force => path_dir,
            _ => heading,
        };
        let nrm = Pose::new(0.0, 0.0, frame).normal();
        plant.drive([u * nrm.x, u * nrm.y]);
        // Orientation for the tangential move.
        heading = match (sensor, direction) {
            (_, Some(d)) => d,
            (Sensor::AbsoluteProximity | Sensor::RelativeProximity, None) => {
                let d = plant.at() - prev_pos;
                if d.norm() > 1e-9 {
                    d.y.atan2(d.x)
                } else {
                    heading
                }
            }
            _ => heading,
        };
        heading = wrap_rad(heading);
        prev_pos = plant.at();
        let tan = Pose::new(0.0, 0.0, heading).tangent();
        plant.drive([speed_in_s * tan.x, speed_in_s * tan.y]);
        t += 2.0 * DT;
        let (err, _) = signed_distance(c, plant.at());
        tr.t_s.push(t);
        tr.x_in.push(plant.pos[0]);
        tr.y_in.push(plant.pos[1]);
        tr.error_in.push(err);
    }
    let n = tr.error_in.len().max(1) as f64;
    tr.rms_in = (tr.error_in.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    tr.overshoot = tr
        .error_in
        .iter()
        .map(|e| -e * e0.signum())
        .fold(0.0, f64::max)
        / e0.abs().max(1e-9);
    let band = 0.02 * e0.abs();
    let last_out = tr.error_in.iter().rposition(|e| e.abs() > band);
    tr.settling_s = match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < tr.t_s.len() => Some(tr.t_s[i + 1]),
        _ => None,
    };
    tr
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(sensor: Sensor, p: &str) -> Trace {
        simulate(
            &path(p).unwrap(),
            sensor,
            Point::new(0.0, 1.0),
            0.754,
            5.0,
            120,
        )
    }

    /// §5.1: force sensing follows with a heavily damped response; the proximity loops,
    /// whose direction is the secant of the tool's own motion, overshoot more and couple the
    /// loops (§4.3.2), yet all three keep following the path.
    #[test]
    fn force_is_damped_and_the_lss_overshoots_more() {
        for p in ["yx", "kink"] {
            let f = run(Sensor::Force, p);
            assert!((f.start_error_in.abs() - 0.5f64.sqrt()).abs() < 1e-9);
            assert!(
                f.overshoot < 0.05 && f.settling_s.is_some_and(|t| t < 2.0),
                "{p}: force {f:?}"
            );
            let r = run(Sensor::RelativeProximity, p);
            assert!(
                r.overshoot > 2.0 * f.overshoot && r.rms_in > f.rms_in,
                "{p}: LSS {} vs force {}",
                r.overshoot,
                f.overshoot
            );
            for s in Sensor::ALL {
                let t = run(s, p);
                let tail = &t.error_in[t.error_in.len() - 20..];
                assert!(
                    tail.iter().all(|e| e.abs() < 0.1),
                    "{p} {s:?} does not keep to the path: {tail:?}"
                );
            }
        }
    }
}

/// An SVG of the three sensors' paths against the crack path (the report's Fig 5.1–5.3).
pub fn svg(crack: &Crack, traces: &[Trace], title: &str) -> String {
    use std::fmt::Write;
    let (w, h) = (640.0, 480.0);
    let (x0, x1, y0, y1) = (-0.5, 12.0, -0.5, 9.0);
    let px = |x: f64, y: f64| {
        (
            40.0 + (x - x0) / (x1 - x0) * (w - 60.0),
            h - 40.0 - (y - y0) / (y1 - y0) * (h - 80.0),
        )
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}"><rect width="100%" height="100%" fill="#fff"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="40" y="24" font-size="15" font-family="sans-serif">{title}</text>"#
    );
    for seg in &crack.segments {
        let (a, b) = (px(seg.a.x, seg.a.y), px(seg.b.x, seg.b.y));
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#aaa" stroke-width="6"/>"##,
            a.0, a.1, b.0, b.1
        );
    }
    let colours = ["#1f5fbf", "#2a9d4b", "#c0392b"];
    for (k, t) in traces.iter().enumerate() {
        let pts: String = t
            .x_in
            .iter()
            .zip(&t.y_in)
            .filter(|(x, y)| **x <= x1 && **y <= y1)
            .map(|(x, y)| {
                let (a, b) = px(*x, *y);
                format!("{a:.1},{b:.1} ")
            })
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.6" points="{pts}"/>"#,
            colours[k % 3]
        );
        let _ = writeln!(
            s,
            r#"<text x="60" y="{}" font-size="12" font-family="sans-serif" fill="{}">{}: overshoot {:.0}%, RMS {:.3} in</text>"#,
            50.0 + 16.0 * k as f64,
            colours[k % 3],
            t.sensor.name(),
            100.0 * t.overshoot,
            t.rms_in
        );
    }
    s.push_str("</svg>\n");
    s
}
