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
//!   taking secant lines") the direction comes from the tool's own motion. Its scan line is
//!   the LSS's: 75 mm (±1.48 in) long across the heading. Out of view it reads nothing, and
//!   the loop keeps its last error, as App. D's `lss_read` does with a "no crack" byte.
//!   (Issue #14: an unbounded scan line crossed the kink's far segment from the start
//!   transient — a 44 % dip at x ≈ 2.2 in, before the kink — and crossed y = x at a grazing
//!   angle for a 4.4 in jump in one step.)
//!
//! One law for the three: the force sensor runs [`ForceLaw`] (the tool preloaded against
//! the path as a compliant wall, so `|F| − F0` is the signed distance), the proximity
//! sensors the same [`Pid`] on their error (App. A's `gain`).

use acsm_core::angle::wrap_rad;
use acsm_core::geometry::line_crosses_segment;
use acsm_core::geometry::{Point, Pose};
use acsm_core::law::{ForceGains, ForceLaw, Pid, PidGains};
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
    /// The tool's heading less the path's direction at the tool (rad; Fig 5.2).
    pub heading_error_rad: Vec<f64>,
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
/// Half the LSS's field of view, 75 mm, in inches.
pub const FOV_HALF_IN: f64 = 75.0 / 2.0 / 25.4;
/// The force sensor's preload (the contact force held on the path, App. B's F0) and the
/// wall's stiffness (per inch): larger than any error here, so the contact never lifts off.
const PRELOAD: f64 = 10.0;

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

/// Distance along the scan line (across `pose`'s heading, + = left) to the path, if the
/// path crosses it within the field of view.
fn along_scan_line(c: &Crack, pose: &Pose) -> Option<f64> {
    let (n, s) = (pose.normal(), pose.position());
    c.segments
        .iter()
        .filter_map(|seg| line_crosses_segment(s, n, seg.a, seg.b))
        .filter(|u| u.abs() <= FOV_HALF_IN)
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
    let gains = PidGains {
        kp: KP,
        ki: KI,
        kd: 0.0,
        dt_s: DT,
    };
    let mut force_law = ForceLaw::new(ForceGains {
        kp: KP,
        ki: KI,
        kd: 0.0,
        dt_s: DT,
        setpoint: PRELOAD,
        step_mm: 0.0,
    });
    let mut pid = Pid::new(gains);
    let mut last_reading = 0.0;
    let mut prev_pos = start;
    let mut tr = Trace {
        sensor,
        t_s: vec![],
        x_in: vec![],
        y_in: vec![],
        error_in: vec![],
        heading_error_rad: vec![],
        start_error_in: 0.0,
        overshoot: 0.0,
        settling_s: None,
        rms_in: 0.0,
    };
    let e0 = signed_distance(c, start).0;
    tr.start_error_in = e0;
    let mut t = 0.0;
    for _ in 0..steps {
        let pose = Pose::new(plant.pos[0], plant.pos[1], heading);
        let (true_e, path_dir) = signed_distance(c, pose.position());
        // The correction (a velocity, App. A) and the direction it acts in.
        let (frame, u) = match sensor {
            Sensor::Force => {
                // The path as a compliant wall on the tool's right, the tool preloaded
                // against it: the force is along the path's left normal, F0 − e strong.
                let wall = Pose::new(0.0, 0.0, path_dir).normal() * (PRELOAD - true_e).max(0.0);
                let (normal, u) = force_law.normal_and_correction(heading, wall.x, wall.y);
                (normal - core::f64::consts::FRAC_PI_2, u)
            }
            Sensor::AbsoluteProximity => (heading, pid.update(-true_e)),
            Sensor::RelativeProximity => {
                if let Some(e) = along_scan_line(c, &pose) {
                    last_reading = e;
                }
                (heading, pid.update(last_reading))
            }
        };
        let nrm = Pose::new(0.0, 0.0, frame).normal();
        plant.drive([u * nrm.x, u * nrm.y]);
        // Orientation for the tangential move: the force's, or the secant of the tool's own
        // motion.
        heading = match sensor {
            Sensor::Force => frame,
            Sensor::AbsoluteProximity | Sensor::RelativeProximity => {
                let d = plant.at() - prev_pos;
                if d.norm() > 1e-9 {
                    d.y.atan2(d.x)
                } else {
                    heading
                }
            }
        };
        heading = wrap_rad(heading);
        prev_pos = plant.at();
        let tan = Pose::new(0.0, 0.0, heading).tangent();
        plant.drive([speed_in_s * tan.x, speed_in_s * tan.y]);
        t += 2.0 * DT;
        let (err, dir) = signed_distance(c, plant.at());
        tr.heading_error_rad.push(wrap_rad(heading - dir));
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

    /// Issue #14: the two paths are one line up to x = 4 in, so every sensor's run is the
    /// same on both until the tool is within the field of view of the kink; and no 0.04 s
    /// step moves further than the tangential speed and a saturated correction allow.
    #[test]
    fn the_kink_is_not_seen_before_it_is_in_view() {
        for s in Sensor::ALL {
            let (a, b) = (run(s, "yx"), run(s, "kink"));
            let before = a
                .x_in
                .iter()
                .zip(&a.y_in)
                .take_while(|(x, y)| (*x - 4.0).hypot(*y - 4.0) > FOV_HALF_IN + 0.1)
                .count();
            assert!(before > 10, "{s:?}: only {before} steps before the kink");
            for k in 0..before {
                assert_eq!(
                    (a.x_in[k], a.y_in[k]),
                    (b.x_in[k], b.y_in[k]),
                    "{s:?} step {k}"
                );
            }
            for t in [&a, &b] {
                for k in 1..t.x_in.len() {
                    let d = (t.x_in[k] - t.x_in[k - 1]).hypot(t.y_in[k] - t.y_in[k - 1]);
                    assert!(d < 0.6, "{s:?}: a {d:.2} in step at {k}");
                }
            }
        }
    }

    /// Fig 5.2: with the LSS the heading, taken from the tool's own secants, swings while the
    /// offset closes and then settles on the path's direction; force sensing holds the
    /// path's direction from the first step.
    #[test]
    fn the_lss_heading_error_swings_then_settles() {
        let r = run(Sensor::RelativeProximity, "yx");
        let early = r.heading_error_rad[..10]
            .iter()
            .fold(0.0f64, |m, e| m.max(e.abs()));
        let late = r.heading_error_rad[r.heading_error_rad.len() - 20..]
            .iter()
            .fold(0.0f64, |m, e| m.max(e.abs()));
        assert!(early > 0.2 && late < 0.02, "early {early}, late {late}");
        let f = run(Sensor::Force, "yx");
        assert!(f.heading_error_rad.iter().all(|e| e.abs() < 1e-9));
    }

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
                r.overshoot > 2.0 * f.overshoot,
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

/// An SVG of the three sensors against the path (the report's Fig 4.12, 5.1 and 5.3): the
/// tool paths over the path (left, equal scales, inches) and the distance to the path over
/// time (right), on axes with ticks and a grid ([`crate::plot`]'s panels).
pub fn svg(crack: &Crack, traces: &[Trace], title: &str) -> String {
    use crate::plot::Panel;
    use std::fmt::Write;
    let (w, h) = (980.0, 470.0);
    let path_panel = Panel {
        x0: 60.0,
        y0: 60.0,
        w: 380.0,
        h: 360.0,
        xr: (-0.5, 9.0),
        yr: (-0.5, 8.5),
    };
    let tmax = traces
        .iter()
        .filter_map(|t| t.t_s.last().copied())
        .fold(1.0, f64::max);
    let (elo, ehi) = traces
        .iter()
        .flat_map(|t| t.error_in.iter().copied())
        .fold((-0.1f64, 0.1f64), |(lo, hi), e| (lo.min(e), hi.max(e)));
    let err_panel = Panel {
        x0: 540.0,
        y0: 60.0,
        w: 410.0,
        h: 360.0,
        xr: (0.0, tmax),
        yr: (elo - 0.05, ehi + 0.05),
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><rect width="100%" height="100%" fill="#fff"/>"##
    );
    let _ = writeln!(
        s,
        r#"<text x="60" y="24" font-size="15" font-family="sans-serif">{title}</text>"#
    );
    path_panel.frame(&mut s, "path (grey) and end-effector", "x (in)", "y (in)");
    let (cx0, cy0) = (path_panel.x0, path_panel.y0);
    let _ = writeln!(
        s,
        r#"<clipPath id="path-area"><rect x="{cx0}" y="{cy0}" width="{}" height="{}"/></clipPath><g clip-path="url(#path-area)">"#,
        path_panel.w, path_panel.h
    );
    for seg in &crack.segments {
        let (a, b) = (
            path_panel.px(seg.a.x, seg.a.y),
            path_panel.px(seg.b.x, seg.b.y),
        );
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#bbb" stroke-width="6"/>"##,
            a.0, a.1, b.0, b.1
        );
    }
    let colours = ["#1f5fbf", "#2a9d4b", "#c0392b"];
    for (k, t) in traces.iter().enumerate() {
        path_panel.polyline(&mut s, &t.x_in, &t.y_in, colours[k % 3], 1);
    }
    s.push_str("</g>\n");
    err_panel.frame(
        &mut s,
        "distance to the path (+ = left of it)",
        "time (s)",
        "in",
    );
    let (a, b) = (err_panel.px(0.0, 0.0), err_panel.px(tmax, 0.0));
    let _ = writeln!(
        s,
        r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#888"/>"##,
        a.0, a.1, b.0, b.1
    );
    for (k, t) in traces.iter().enumerate() {
        err_panel.polyline(&mut s, &t.t_s, &t.error_in, colours[k % 3], 1);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" font-size="12" font-family="sans-serif" fill="{}">{}: overshoot {:.0}%, RMS {:.3} in</text>"#,
            err_panel.x0 + 10.0,
            err_panel.y0 + err_panel.h - 12.0 - 16.0 * (traces.len() - 1 - k) as f64,
            colours[k % 3],
            t.sensor.name(),
            100.0 * t.overshoot,
            t.rms_in
        );
    }
    s.push_str("</svg>\n");
    s
}
