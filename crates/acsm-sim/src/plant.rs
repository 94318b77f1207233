//! The industrial controller as plant (§4.4.1, §4.5, §4.7.1, App. A).
//!
//! KAREL point-to-point semantics: a move's destination cannot change once issued; at most
//! two moves whose destinations are not yet reached; a third move command blocks the
//! program until one completes ([`KarelPlant::issue`] answers [`IssueError::Busy`]). Termination
//! NODECEL: with a next move queued the interpolator carries its speed through the corner;
//! with none it decelerates to stop at the destination. The interpolated reference then
//! passes through the per-axis second-order dynamics of App. A (ωn = 192 rad/s, ζ = 0.275),
//! which is where the tool actually is. Every destination goes through the App. F slide
//! solver first; an unreachable one is a controller error, as on the robot.
//! [`Interface::Streaming`] instead takes a new setpoint every period (VAL II `ALTER`).

use crate::config::{Interface, PlantConfig};
use acsm_core::angle::wrap_rad;
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{SlideError, SlideMove, SlideSolver};
use std::collections::VecDeque;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IssueError {
    Busy,
    /// The controller refused the point (out of range, non-monotonic, step too far).
    Controller(SlideError),
}

#[derive(Clone, Copy, Debug)]
struct Move {
    from: Pose,
    to: Pose,
    length_mm: f64,
    /// Heading change (rad, shortest way).
    turn_rad: f64,
}

#[derive(Clone, Copy, Debug, Default)]
struct Axis {
    pos: f64,
    vel: f64,
}

impl Axis {
    fn step(&mut self, reference: f64, wn: f64, zeta: f64, dt: f64) {
        // Semi-implicit Euler of x'' = ωn²(r − x) − 2ζωn x'.
        let acc = wn * wn * (reference - self.pos) - 2.0 * zeta * wn * self.vel;
        self.vel += acc * dt;
        self.pos += self.vel * dt;
    }
}

pub struct KarelPlant {
    pub cfg: PlantConfig,
    solver: SlideSolver,
    queue: VecDeque<Move>,
    /// Progress along the front move (mm) and the interpolator's speed.
    progress_mm: f64,
    speed_mm_s: f64,
    reference: Pose,
    /// Unwrapped reference heading, so the dynamics never see a ±π jump.
    reference_heading: f64,
    /// Streaming: the last setpoint, which the reference approaches at no more than
    /// `$SPEED` and the wrist rate however far it is.
    setpoint: Pose,
    axes: [Axis; 3],
    /// Moves (or setpoints) issued and not yet through the dead time, with when they are.
    incoming: VecDeque<(f64, Move)>,
    clock_s: f64,
    last_target: Pose,
    last_solution: Option<SlideMove>,
    moves_completed: u64,
}

/// Integration substeps per plant step: ωn·dt must stay small for the explicit scheme.
const SUBSTEPS: usize = 4;

impl KarelPlant {
    /// A plant at rest with the tool at `start` (after `startslide`).
    pub fn new(cfg: PlantConfig, mut solver: SlideSolver, start: Pose) -> Result<Self, SlideError> {
        let sol = solver.start(start.x_mm, start.y_mm, start.heading_rad)?;
        Ok(Self {
            cfg,
            solver,
            queue: VecDeque::with_capacity(cfg.max_pending_moves.max(1)),
            progress_mm: 0.0,
            speed_mm_s: 0.0,
            reference: start,
            reference_heading: start.heading_rad,
            setpoint: start,
            axes: [
                Axis {
                    pos: start.x_mm,
                    vel: 0.0,
                },
                Axis {
                    pos: start.y_mm,
                    vel: 0.0,
                },
                Axis {
                    pos: start.heading_rad,
                    vel: 0.0,
                },
            ],
            incoming: VecDeque::new(),
            clock_s: 0.0,
            last_target: start,
            last_solution: Some(sol),
            moves_completed: 0,
        })
    }

    /// Where the tool is (`curpos`).
    pub fn pose(&self) -> Pose {
        Pose::new(
            self.axes[0].pos,
            self.axes[1].pos,
            wrap_rad(self.axes[2].pos),
        )
    }

    /// The interpolator's reference pose.
    pub fn reference(&self) -> Pose {
        self.reference
    }

    /// The last destination issued.
    pub fn last_target(&self) -> Pose {
        self.last_target
    }

    /// Whether the controller would take `to` as the next target (its solver asked on a
    /// copy; nothing changes).
    pub fn admits(&self, to: &Pose) -> bool {
        let mut trial = self.solver;
        trial.step(to.x_mm, to.y_mm, to.heading_rad).is_ok()
    }

    /// Moves not yet completed (the executing one included).
    pub fn pending(&self) -> usize {
        self.queue.len() + self.incoming.len()
    }

    pub fn moves_completed(&self) -> u64 {
        self.moves_completed
    }

    /// True when nothing is queued and the interpolator has stopped.
    pub fn idle(&self) -> bool {
        self.queue.is_empty() && self.incoming.is_empty()
    }

    /// The next move starts a new path (App. F's `startslide`): it may go either way along
    /// the slide, as a move to a downloaded path's start does.
    pub fn begin_path(&mut self) {
        self.solver.end_path();
    }

    /// Issues a move to `to` (point-to-point), or replaces the setpoint (streaming).
    pub fn issue(&mut self, to: Pose) -> Result<(), IssueError> {
        if self.cfg.interface == Interface::PointToPoint
            && self.pending() >= self.cfg.max_pending_moves
        {
            return Err(IssueError::Busy);
        }
        let sol = self
            .solver
            .step(to.x_mm, to.y_mm, to.heading_rad)
            .map_err(IssueError::Controller)?;
        self.last_solution = Some(sol);
        let from = self.last_target;
        let m = Move {
            from,
            to,
            length_mm: (to.position() - from.position()).norm(),
            turn_rad: wrap_rad(to.heading_rad - from.heading_rad),
        };
        self.last_target = to;
        if self.cfg.dead_time_s > 0.0 {
            self.incoming
                .push_back((self.clock_s + self.cfg.dead_time_s, m));
        } else {
            self.take(m);
        }
        Ok(())
    }

    /// A move through the dead time reaches the interpolator.
    fn take(&mut self, m: Move) {
        match self.cfg.interface {
            Interface::PointToPoint => self.queue.push_back(m),
            // RSI/EGM/ALTER: each setpoint goes to the servo loops (the App. A dynamics)
            // with no interpolator, but never faster than the speed limit: a step too long
            // for one period is spread over more (issue #12: a 14 mm step every 4 ms had run
            // at 3 400 mm/s).
            Interface::Streaming => self.setpoint = m.to,
        }
    }

    /// Holds motion (a fault's safe state): pending moves are dropped and the interpolator
    /// stops where it is; the servo settles there.
    pub fn hold(&mut self) {
        self.queue.clear();
        self.incoming.clear();
        self.progress_mm = 0.0;
        self.speed_mm_s = 0.0;
        self.last_target = self.reference;
        self.setpoint = self.reference;
    }

    /// Advances the plant by one step of `cfg.dt_s`.
    pub fn step(&mut self) {
        let dt = self.cfg.dt_s;
        // A move issued at t with dead time d is interpolated from t + d on.
        while let Some(&(at, m)) = self.incoming.front() {
            if at > self.clock_s + 1e-9 {
                break;
            }
            self.incoming.pop_front();
            self.take(m);
        }
        self.clock_s += dt;
        match self.cfg.interface {
            Interface::PointToPoint => self.interpolate(dt),
            Interface::Streaming => self.approach_setpoint(dt),
        }
        let sub = dt / SUBSTEPS as f64;
        let (wn, z) = (self.cfg.natural_frequency_rad_s, self.cfg.damping);
        let r = [
            self.reference.x_mm,
            self.reference.y_mm,
            self.reference_heading,
        ];
        for _ in 0..SUBSTEPS {
            for (a, &ri) in self.axes.iter_mut().zip(&r) {
                a.step(ri, wn, z, sub);
            }
        }
    }

    /// Streaming: the reference moves toward the setpoint by at most `$SPEED`·dt and the
    /// wrist rate·dt.
    fn approach_setpoint(&mut self, dt: f64) {
        let d = self.setpoint.position() - self.reference.position();
        let far = d.norm();
        let reach = self.cfg.speed_mm_s * dt;
        let p = if far > reach {
            self.reference.position() + d * (reach / far)
        } else {
            self.setpoint.position()
        };
        let turn = wrap_rad(self.setpoint.heading_rad - self.reference.heading_rad);
        let rot = self.cfg.rotation_deg_s.to_radians() * dt;
        let dh = turn.clamp(-rot, rot);
        self.reference_heading += dh;
        self.reference = Pose::new(p.x, p.y, wrap_rad(self.reference.heading_rad + dh));
    }

    fn interpolate(&mut self, dt: f64) {
        let mut budget = dt;
        while let Some(m) = self.queue.front().copied() {
            // Progress runs along an effective length: the translation, or the wrist's turn
            // at $SPEED-equivalent rate if that takes longer (a pure rotation takes time).
            let rot = self.cfg.rotation_deg_s.to_radians();
            let length = m
                .length_mm
                .max(m.turn_rad.abs() * self.cfg.speed_mm_s / rot);
            let remaining = length - self.progress_mm;
            // NODECEL: decelerate only for the last queued move.
            let last = self.queue.len() == 1;
            let a = self.cfg.accel_mm_s2;
            let v_stop = if last {
                (2.0 * a * remaining.max(0.0)).sqrt()
            } else {
                f64::INFINITY
            };
            let target_v = self.cfg.speed_mm_s.min(v_stop);
            let dv = (target_v - self.speed_mm_s).clamp(-a * budget, a * budget);
            self.speed_mm_s = (self.speed_mm_s + dv).max(if last { 0.0 } else { 1.0 });
            let advance = self.speed_mm_s * budget;
            if advance >= remaining || length < 1e-9 || (last && remaining < 1e-3) {
                // Destination reached: the move completes; carry the rest of the step on.
                let used = if self.speed_mm_s > 0.0 {
                    (remaining.max(0.0) / self.speed_mm_s).min(budget)
                } else {
                    budget
                };
                budget -= used;
                self.set_reference(&m, 1.0);
                self.queue.pop_front();
                self.progress_mm = 0.0;
                self.moves_completed += 1;
                if self.queue.is_empty() {
                    self.speed_mm_s = 0.0;
                }
                if budget <= 1e-12 {
                    break;
                }
            } else {
                self.progress_mm += advance;
                self.set_reference(&m, self.progress_mm / length);
                break;
            }
        }
    }

    fn set_reference(&mut self, m: &Move, f: f64) {
        let p = m.from.position() + (m.to.position() - m.from.position()) * f;
        let prev = self.reference.heading_rad;
        let h = wrap_rad(m.from.heading_rad + m.turn_rad * f);
        self.reference_heading += wrap_rad(h - prev);
        self.reference = Pose::new(p.x, p.y, h);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use acsm_core::kinematics::{Scara, SlideLimits};

    fn plant() -> KarelPlant {
        plant_with(PlantConfig::default())
    }

    fn plant_with(cfg: PlantConfig) -> KarelPlant {
        KarelPlant::new(
            cfg,
            SlideSolver::new(Scara::default(), SlideLimits::default()),
            Pose::new(0.0, 0.0, 0.0),
        )
        .unwrap()
    }

    /// A move issued with a dead time starts that much later and otherwise runs the same;
    /// it counts as pending while it waits.
    #[test]
    fn a_dead_time_delays_the_move_and_nothing_else() {
        let run = |dead: f64| {
            let mut p = plant_with(PlantConfig {
                dead_time_s: dead,
                ..PlantConfig::default()
            });
            p.issue(Pose::new(20.0, 0.0, 0.0)).unwrap();
            assert_eq!(p.pending(), 1);
            let mut xs = vec![];
            for _ in 0..300 {
                p.step();
                xs.push(p.pose().x_mm);
            }
            xs
        };
        let (a, b) = (run(0.0), run(0.025));
        assert!(b[..24].iter().all(|x| x.abs() < 1e-12), "{:?}", &b[..30]);
        for k in 0..250 {
            assert!(
                (a[k] - b[k + 25]).abs() < 1e-9,
                "{k}: {} vs {}",
                a[k],
                b[k + 25]
            );
        }
    }

    #[test]
    fn two_moves_pend_and_the_third_blocks() {
        let mut p = plant();
        p.issue(Pose::new(10.0, 0.0, 0.0)).unwrap();
        p.issue(Pose::new(20.0, 0.0, 0.0)).unwrap();
        assert_eq!(p.issue(Pose::new(30.0, 0.0, 0.0)), Err(IssueError::Busy));
        assert_eq!(p.pending(), 2);
        let mut t = 0;
        while p.pending() == 2 {
            p.step();
            t += 1;
        }
        // The first 10 mm from rest at 4000 mm/s²: 2·√(10/4000)... accelerating the whole
        // way (v reaches 283 mm/s < 400): t = √(2·10/4000) = 70.7 ms.
        assert!((69..=73).contains(&t), "first move took {t} ms");
        p.issue(Pose::new(30.0, 0.0, 0.0)).unwrap();
    }

    #[test]
    fn move_time_follows_speed_and_acceleration() {
        let mut p = plant();
        p.issue(Pose::new(150.0, 0.0, 0.0)).unwrap();
        let mut t = 0.0f64;
        while !p.idle() {
            p.step();
            t += 0.001;
        }
        // Trapezoid: d/v + v/a = 0.375 + 0.1 = 0.475 s (the 1 ms interpolator ends the
        // deceleration ramp up to a couple of percent early).
        assert!((t - 0.475).abs() < 0.012, "{t}");
        // The tool settles on the destination through the App. A dynamics.
        for _ in 0..200 {
            p.step();
        }
        assert!((p.pose().x_mm - 150.0).abs() < 1e-3);
    }

    #[test]
    fn streaming_setpoints_go_straight_to_the_servo() {
        let cfg = PlantConfig {
            interface: Interface::Streaming,
            ..PlantConfig::default()
        };
        let mut p = plant_with(cfg);
        for k in 1..=100 {
            // 1.6 mm every 4 ms: 400 mm/s, the speed limit: the reference is at each
            // setpoint by the end of its period.
            p.issue(Pose::new(1.6 * k as f64, 0.0, 0.0)).unwrap();
            for _ in 0..4 {
                p.step();
            }
            assert!((p.reference().x_mm - 1.6 * k as f64).abs() < 1e-9);
        }
        // Mid-stream the servo trails the staircase of setpoints (a ramp lag of 2ζ/ωn·v ≈
        // 1.1 mm less half a step); at the end it has had one period to close in.
        let lag = 160.0 - p.pose().x_mm;
        assert!(lag > 0.1 && lag < 3.5, "lag {lag}");
        assert!(p.idle());
    }

    #[test]
    fn a_streamed_step_too_long_for_its_period_keeps_the_speed_limit() {
        // Issue #12: `speed_mm_s = 900` with a 14 mm step every 4 ms ran at 3 400 mm/s.
        let cfg = PlantConfig {
            interface: Interface::Streaming,
            speed_mm_s: 900.0,
            ..PlantConfig::default()
        };
        let mut p = plant_with(cfg);
        let (mut r, mut fastest) = (p.reference().x_mm, 0.0f64);
        let mut half = 0.0;
        for k in 1..=50 {
            p.issue(Pose::new(14.0 * k as f64, 0.0, 0.0)).unwrap();
            for _ in 0..4 {
                p.step();
                fastest = fastest.max((p.reference().x_mm - r) / cfg.dt_s);
                r = p.reference().x_mm;
            }
            if k == 25 {
                half = p.pose().x_mm;
            }
        }
        // The reference never passes the limit; the tool, through the App. A dynamics (ζ =
        // 0.275 overshoots its speed for a moment at the start), averages it: 0.1 s at
        // 900 mm/s over the second half is 90 mm, not 350.
        assert!(fastest <= 900.0 * (1.0 + 1e-9), "{fastest}");
        let second_half = p.pose().x_mm - half;
        assert!((second_half - 90.0).abs() < 2.0, "{second_half}");
    }

    #[test]
    fn hold_stops_where_it_is() {
        let mut p = plant();
        p.issue(Pose::new(100.0, 0.0, 0.0)).unwrap();
        p.issue(Pose::new(150.0, 0.0, 0.0)).unwrap();
        for _ in 0..100 {
            p.step();
        }
        p.hold();
        let at = p.reference();
        assert!(p.idle() && at.x_mm > 5.0 && at.x_mm < 100.0);
        for _ in 0..300 {
            p.step();
        }
        assert_eq!(p.reference(), at);
        assert!((p.pose().x_mm - at.x_mm).abs() < 1e-3);
    }

    #[test]
    fn a_pure_rotation_takes_wrist_time() {
        let mut p = plant();
        p.issue(Pose::new(0.0, 0.0, 90f64.to_radians())).unwrap();
        let mut t = 0.0f64;
        while !p.idle() {
            p.step();
            t += 0.001;
        }
        // 90° at 300°/s is 0.3 s, plus the speed ramp (0.1 s at 4000 mm/s²).
        assert!(t > 0.3 && t < 0.42, "{t}");
    }

    #[test]
    fn destination_cannot_change_and_out_of_range_is_an_error() {
        let mut p = plant();
        p.issue(Pose::new(10.0, 0.0, 0.0)).unwrap();
        // A point beyond the arm's reach from the slide: a controller error, nothing queued.
        assert!(matches!(
            p.issue(Pose::new(10.0, 900.0, 0.0)),
            Err(IssueError::Controller(_))
        ));
        assert_eq!(p.pending(), 1);
        assert_eq!(p.last_target(), Pose::new(10.0, 0.0, 0.0));
    }

    #[test]
    fn app_a_step_response_overshoots_as_zeta_says() {
        // ζ = 0.275: overshoot exp(−ζπ/√(1−ζ²)) = 40.7%.
        let mut a = Axis::default();
        let mut peak: f64 = 0.0;
        for _ in 0..4000 {
            a.step(1.0, 192.0, 0.275, 0.00025);
            peak = peak.max(a.pos);
        }
        let want = (-0.275 * std::f64::consts::PI / (1.0f64 - 0.275 * 0.275).sqrt()).exp();
        assert!((peak - 1.0 - want).abs() < 0.01, "overshoot {}", peak - 1.0);
    }
}
