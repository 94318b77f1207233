//! Plant identification from a log (issue #14; §4.4.1, §4.7.1, App. A): what a bring-up
//! engineer needs to put this controller on a new robot.
//!
//! Given the moves a program issued (`/command`: when, and to where) and where the tool was
//! (`/tool/true_offset`'s pose, every 10 ms), fit the model the simulator runs
//! ([`crate::plant::KarelPlant`]): the interpolator's `$SPEED` and acceleration (which make
//! the move-time law), the per-axis second-order response (ωn, ζ) and the dead time between
//! a move's issue and its start. It is an output-error fit: every candidate replays the
//! issued moves, at their issue times, through the model and is scored by the squared
//! distance between the replayed and the logged tool positions; Nelder–Mead minimises it
//! over the logarithms of the five parameters, from a start read off the data (the 95th
//! percentile of the measured speed) and generic guesses for the rest, with restarts.
//! Hand-written: a 5-parameter simplex is 60 lines, and no optimisation crate is in the
//! tree. The pending-move limit is read off the same replay: the most moves outstanding
//! when one is issued (the third issue of KAREL blocks until one completes, §4.5).

use crate::config::{Interface, PlantConfig};
use crate::plant::KarelPlant;
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{Scara, SlideLimits, SlideSolver};

/// What the log holds: the moves issued and the tool's measured poses, both in time order.
#[derive(Clone, Debug, Default)]
pub struct MotionRecord {
    pub commands: Vec<(f64, Pose)>,
    pub poses: Vec<(f64, Pose)>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum IdentifyError {
    #[error("the log has {0} issued moves: identification needs at least 5 (`/command`)")]
    TooFewCommands(usize),
    #[error("the log has {0} tool poses: identification needs at least 50 (`/tool/true_offset`)")]
    TooFewPoses(usize),
    #[error("the tool does not move in the log (95th percentile speed {0:.2} mm/s)")]
    NoMotion(f64),
    #[error("{topic} at message {index}: t = {t_s} s goes back in time")]
    NotInTimeOrder {
        topic: &'static str,
        index: usize,
        t_s: f64,
    },
    #[error("{topic} at message {index}: a time or coordinate that is not a finite number")]
    NotFinite { topic: &'static str, index: usize },
}

/// The fit uses the first this many seconds of a log (from its first pose): a minute of
/// moves is hundreds of them, and every candidate replays what it uses.
pub const MAX_SPAN_S: f64 = 60.0;

/// The fitted model.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlantFit {
    pub speed_mm_s: f64,
    pub accel_mm_s2: f64,
    pub natural_frequency_rad_s: f64,
    pub damping: f64,
    pub dead_time_s: f64,
    pub max_pending_moves: usize,
    /// RMS of the replayed position against the logged one (mm).
    pub rms_residual_mm: f64,
    pub commands: usize,
    pub poses: usize,
    /// Model replays the fit took.
    pub evaluations: usize,
}

impl PlantFit {
    /// The plant section of a simulator config (`acsm sim --config`).
    pub fn toml(&self) -> String {
        format!(
            "# acsm identify: RMS residual {:.3} mm over {} poses and {} moves\n[plant]\nspeed_mm_s = {:.1}\naccel_mm_s2 = {:.0}\nnatural_frequency_rad_s = {:.1}\ndamping = {:.3}\ndead_time_s = {:.4}\nmax_pending_moves = {}\n",
            self.rms_residual_mm,
            self.poses,
            self.commands,
            self.speed_mm_s,
            self.accel_mm_s2,
            self.natural_frequency_rad_s,
            self.damping,
            self.dead_time_s,
            self.max_pending_moves
        )
    }

    /// The fitted model as the simulator's plant section, the rest from `base`.
    pub fn plant(&self, base: &PlantConfig) -> PlantConfig {
        PlantConfig {
            speed_mm_s: self.speed_mm_s,
            accel_mm_s2: self.accel_mm_s2,
            natural_frequency_rad_s: self.natural_frequency_rad_s,
            damping: self.damping,
            dead_time_s: self.dead_time_s,
            max_pending_moves: self.max_pending_moves,
            ..*base
        }
    }
}

/// The move-time law of a plant: how long a point-to-point move of `distance_mm` along x
/// takes from rest to rest, dead time included — about `d/v + v/a` when it reaches `$SPEED`
/// and `2·√(d/a)` when it does not, as the plant's interpolator runs it (the plant stepped).
pub fn move_time_s(plant: &PlantConfig, distance_mm: f64) -> f64 {
    let p = PlantConfig {
        interface: Interface::PointToPoint,
        ..*plant
    };
    let solver = SlideSolver::new(Scara::default(), SlideLimits::default());
    let Ok(mut robot) = KarelPlant::new(p, solver, Pose::new(0.0, 0.0, 0.0)) else {
        return f64::NAN;
    };
    if robot.issue(Pose::new(distance_mm, 0.0, 0.0)).is_err() {
        return f64::NAN;
    }
    let mut steps = 0u32;
    while !robot.idle() && steps < 10_000_000 {
        robot.step();
        steps += 1;
    }
    steps as f64 * p.dt_s
}

/// The continuous parameters searched, as logarithms (all positive). The dead time is
/// searched apart, on the plant's step: the plant takes a move on a step, so the fit's
/// cost is a staircase in it that a simplex cannot descend.
#[derive(Clone, Copy, Debug)]
struct Theta([f64; 4]);

impl Theta {
    fn of(speed: f64, accel: f64, wn: f64, zeta: f64) -> Self {
        Theta([speed.ln(), accel.ln(), wn.ln(), zeta.ln()])
    }
    fn plant(&self, base: &PlantConfig, dead_time_s: f64) -> PlantConfig {
        let e = |k: usize| self.0[k].exp();
        PlantConfig {
            interface: Interface::PointToPoint,
            speed_mm_s: e(0).clamp(1.0, 5000.0),
            accel_mm_s2: e(1).clamp(1.0, 1e6),
            natural_frequency_rad_s: e(2).clamp(1.0, 5000.0),
            damping: e(3).clamp(0.01, 10.0),
            dead_time_s,
            // The replay issues what the robot took, when it took it: never refuse.
            max_pending_moves: 1000,
            ..*base
        }
    }
}

/// The replay of `rec` through the model `cfg`: the sum of squared position errors, the
/// samples compared and the most moves outstanding at an issue.
fn replay(rec: &MotionRecord, cfg: &PlantConfig) -> (f64, usize, usize) {
    let start = rec.poses[0].1;
    let solver = SlideSolver::new(Scara::default(), SlideLimits::default());
    let Ok(mut plant) = KarelPlant::new(*cfg, solver, start) else {
        return (f64::INFINITY, 0, 0);
    };
    let dt = cfg.dt_s;
    let t0 = rec.poses[0].0;
    let end = rec.poses.last().map_or(t0, |p| p.0);
    let (mut sse, mut n, mut most) = (0.0, 0usize, 0usize);
    let (mut ci, mut pi) = (0usize, 1usize);
    // Commands before the first pose are the robot's history: issue them at once.
    let mut t = t0;
    while ci < rec.commands.len() && rec.commands[ci].0 <= t0 + 1e-9 {
        plant.begin_path();
        let _ = plant.issue(rec.commands[ci].1);
        ci += 1;
    }
    while t < end + 0.5 * dt {
        plant.step();
        t += dt;
        while pi < rec.poses.len() && rec.poses[pi].0 <= t + 0.5 * dt {
            let (d, p) = (plant.pose(), rec.poses[pi].1);
            sse += (d.x_mm - p.x_mm).powi(2) + (d.y_mm - p.y_mm).powi(2);
            n += 1;
            pi += 1;
        }
        while ci < rec.commands.len() && rec.commands[ci].0 <= t + 0.5 * dt {
            most = most.max(plant.pending() + 1);
            if plant.issue(rec.commands[ci].1).is_err() {
                // A new path (a move back along the slide, App. F's startslide).
                plant.begin_path();
                let _ = plant.issue(rec.commands[ci].1);
            }
            ci += 1;
        }
    }
    (sse, n, most)
}

const N: usize = 4;

/// Nelder–Mead on `f` from `x0` with initial steps `step`; at most `max_evals` calls.
fn nelder_mead(
    f: &mut dyn FnMut(&[f64; N]) -> f64,
    x0: [f64; N],
    step: [f64; N],
    max_evals: usize,
) -> ([f64; N], f64, usize) {
    let mut simplex = [(x0, 0.0); N + 1];
    for (k, vertex) in simplex.iter_mut().enumerate().skip(1) {
        vertex.0[k - 1] += step[k - 1];
    }
    let mut evals = 0;
    for v in simplex.iter_mut() {
        v.1 = f(&v.0);
        evals += 1;
    }
    while evals < max_evals {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread = simplex[N].1 - simplex[0].1;
        if spread.abs() <= 1e-10 * simplex[0].1.abs().max(1e-12) {
            break;
        }
        let mut centroid = [0.0; N];
        for v in &simplex[..N] {
            for k in 0..N {
                centroid[k] += v.0[k] / N as f64;
            }
        }
        let toward = |c: f64| {
            let mut x = [0.0; N];
            for k in 0..N {
                x[k] = centroid[k] + c * (simplex[N].0[k] - centroid[k]);
            }
            x
        };
        let reflected = toward(-1.0);
        let fr = f(&reflected);
        evals += 1;
        if fr < simplex[0].1 {
            let expanded = toward(-2.0);
            let fe = f(&expanded);
            evals += 1;
            simplex[N] = if fe < fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr < simplex[N - 1].1 {
            simplex[N] = (reflected, fr);
        } else {
            let contracted = if fr < simplex[N].1 {
                toward(-0.5)
            } else {
                toward(0.5)
            };
            let fc = f(&contracted);
            evals += 1;
            if fc < simplex[N].1.min(fr) {
                simplex[N] = (contracted, fc);
            } else {
                // Shrink toward the best.
                let best = simplex[0].0;
                for v in simplex.iter_mut().skip(1) {
                    for k in 0..N {
                        v.0[k] = best[k] + 0.5 * (v.0[k] - best[k]);
                    }
                    v.1 = f(&v.0);
                    evals += 1;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    (simplex[0].0, simplex[0].1, evals)
}

fn check_order(topic: &'static str, xs: &[(f64, Pose)]) -> Result<(), IdentifyError> {
    for (index, (t, p)) in xs.iter().enumerate() {
        if !(t.is_finite() && p.x_mm.is_finite() && p.y_mm.is_finite() && p.heading_rad.is_finite())
        {
            return Err(IdentifyError::NotFinite { topic, index });
        }
    }
    for (index, w) in xs.windows(2).enumerate() {
        if w[1].0 < w[0].0 || !w[1].0.is_finite() {
            return Err(IdentifyError::NotInTimeOrder {
                topic,
                index: index + 1,
                t_s: w[1].0,
            });
        }
    }
    Ok(())
}

/// Fits the plant model to `rec`; `base` gives what is not fitted (the wrist rate, the
/// integration step).
pub fn identify(rec: &MotionRecord, base: &PlantConfig) -> Result<PlantFit, IdentifyError> {
    if rec.commands.len() < 5 {
        return Err(IdentifyError::TooFewCommands(rec.commands.len()));
    }
    if rec.poses.len() < 50 {
        return Err(IdentifyError::TooFewPoses(rec.poses.len()));
    }
    check_order("/command", &rec.commands)?;
    check_order("/tool/true_offset", &rec.poses)?;
    // The first MAX_SPAN_S of the log: the replay's work is bounded whatever its times say.
    let until = rec.poses[0].0 + MAX_SPAN_S;
    let rec = &MotionRecord {
        commands: rec
            .commands
            .iter()
            .copied()
            .filter(|c| c.0 <= until)
            .collect(),
        poses: rec.poses.iter().copied().filter(|p| p.0 <= until).collect(),
    };
    // The speed the tool reaches: the 95th percentile of the measured speed over 30 ms
    // (three samples, so that 0.05 mm of noise is 2 mm/s, not 7).
    let mut speeds: Vec<f64> = rec
        .poses
        .windows(4)
        .filter_map(|w| {
            let dt = w[3].0 - w[0].0;
            (dt > 0.0).then(|| (w[3].1.position() - w[0].1.position()).norm() / dt)
        })
        .collect();
    speeds.sort_by(f64::total_cmp);
    let v95 = speeds.get(speeds.len() * 95 / 100).copied().unwrap_or(0.0);
    if v95.is_nan() || v95 <= 1.0 {
        return Err(IdentifyError::NoMotion(v95));
    }
    let mut evaluations = 0;
    let mut cost = |x: &[f64; N], dead: f64| {
        evaluations += 1;
        let (sse, n, _) = replay(rec, &Theta(*x).plant(base, dead));
        if n == 0 {
            f64::INFINITY
        } else {
            sse / n as f64
        }
    };
    let dt = base.dt_s;
    // Starts read off the data (the speed) and generic ones for the rest: a servo of 50,
    // 120 or 300 rad/s, lightly to heavily damped, an acceleration reaching the speed in
    // 0.1 s. The best start is refined, its dead time scanned, and so on until it settles.
    let step = [0.3, 0.7, 0.5, 0.5];
    let mut best = ([0.0; N], 0.0, f64::INFINITY);
    // A slow servo and a dead time both delay the tool: start from several of each, so the
    // simplex does not trade one for the other.
    for wn in [50.0, 120.0, 300.0] {
        for zeta in [0.2, 0.5, 1.0] {
            for dead in [0.0, 0.01, 0.03] {
                let x0 = Theta::of(v95, 10.0 * v95, wn, zeta).0;
                let (x, fx, _) = nelder_mead(&mut |x| cost(x, dead), x0, step, 120);
                if fx < best.2 {
                    best = (x, dead, fx);
                }
            }
        }
    }
    // The profile over the dead time: the simplex refined at each step of it near the best
    // (a slow servo and a dead time trade along a narrow valley, so each is fitted with the
    // other free), until the best dead time is inside the span scanned.
    let mut scanned: Vec<(f64, f64)> = vec![];
    for _ in 0..8 {
        let centre = best.1;
        let mut moved = false;
        for k in -4i32..=4 {
            let dead = centre + k as f64 * dt;
            if dead < -1e-12 || scanned.iter().any(|(d, _)| (d - dead).abs() < 0.5 * dt) {
                continue;
            }
            let dead = dead.max(0.0);
            let (x, fx, _) =
                nelder_mead(&mut |x| cost(x, dead), best.0, step.map(|s| s * 0.3), 250);
            scanned.push((dead, fx));
            if fx < best.2 {
                moved |= (dead - centre).abs() > 0.5 * dt;
                best = (x, dead, fx);
            }
        }
        if !moved {
            break;
        }
    }
    // A last polish at the best dead time.
    let dead = best.1;
    let (x, fx, _) = nelder_mead(&mut |x| cost(x, dead), best.0, step.map(|s| s * 0.1), 400);
    if fx < best.2 {
        best = (x, dead, fx);
    }
    let cfg = Theta(best.0).plant(base, best.1);
    let (sse, n, most) = replay(rec, &cfg);
    Ok(PlantFit {
        speed_mm_s: cfg.speed_mm_s,
        accel_mm_s2: cfg.accel_mm_s2,
        natural_frequency_rad_s: cfg.natural_frequency_rad_s,
        damping: cfg.damping,
        dead_time_s: cfg.dead_time_s,
        max_pending_moves: most,
        rms_residual_mm: (sse / n.max(1) as f64).sqrt(),
        commands: rec.commands.len(),
        poses: rec.poses.len(),
        evaluations,
    })
}

/// The motion record of an `acsm sim --mcap` log (or a real robot's in the same form):
/// `/command`'s targets and `/tool/true_offset`'s poses.
pub fn of_log(cols: &crate::log::Columns) -> MotionRecord {
    let series = |topic: &str| -> Vec<(f64, Pose)> {
        let Some(c) = cols.get(topic) else {
            return vec![];
        };
        let get = |k: &str| c.get(k).cloned().unwrap_or_default();
        let (t, x, y, h) = (get("t_s"), get("x_mm"), get("y_mm"), get("heading_deg"));
        let n = t.len().min(x.len()).min(y.len()).min(h.len());
        (0..n)
            .map(|k| (t[k], Pose::new(x[k], y[k], h[k].to_radians())))
            .collect()
    };
    MotionRecord {
        commands: series("/command"),
        poses: series("/tool/true_offset"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;
    use crate::log::McapRecorder;
    use acsm_lss::rng::Rng;

    /// A run of the simulator logged to MCAP and read back, as `acsm identify` reads it.
    fn logged(cfg: &SimConfig, scenario: &str, seed: u64) -> MotionRecord {
        let dir = std::env::temp_dir().join(format!(
            "acsm-identify-{}-{scenario}-{seed}-{}",
            std::process::id(),
            cfg.plant.dead_time_s
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.mcap");
        let (crack, off) = crate::scenario::build(scenario, seed).unwrap();
        let mut c = cfg.clone();
        c.run.start_offset_mm = off;
        let mut rec = McapRecorder::create(&path, &crack).unwrap();
        crate::sim::run(&crack, &c, seed, &mut rec).unwrap();
        rec.finish().unwrap();
        let cols = crate::log::read_columns(&path).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        of_log(&cols)
    }

    fn close(got: f64, want: f64, share: f64) -> bool {
        (got - want).abs() <= share * want.abs()
    }

    /// The simulator's own plant, from its own log with 0.05 mm of measurement noise added:
    /// ωn = 192 rad/s and ζ = 0.275 within 5 %, `$SPEED` and the acceleration within 5 %,
    /// two pending moves, and move times within 5 % of the plant's own over 2–100 mm.
    #[test]
    fn recovers_the_simulators_plant_from_a_noisy_log() {
        let cfg = SimConfig::default();
        let mut rec = logged(&cfg, "rough", 3);
        let mut rng = Rng::new(17);
        for (_, p) in rec.poses.iter_mut() {
            p.x_mm += 0.05 * rng.gauss();
            p.y_mm += 0.05 * rng.gauss();
        }
        let fit = identify(&rec, &cfg.plant).unwrap();
        eprintln!("{fit:?}");
        let p = cfg.plant;
        assert!(close(fit.natural_frequency_rad_s, 192.0, 0.05), "{fit:?}");
        assert!(close(fit.damping, 0.275, 0.05), "{fit:?}");
        assert!(close(fit.speed_mm_s, p.speed_mm_s, 0.05), "{fit:?}");
        assert!(close(fit.accel_mm_s2, p.accel_mm_s2, 0.05), "{fit:?}");
        assert!(fit.dead_time_s < 0.002, "{fit:?}");
        assert_eq!(fit.max_pending_moves, p.max_pending_moves, "{fit:?}");
        let fitted = fit.plant(&p);
        for d in [2.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
            let (got, want) = (move_time_s(&fitted, d), move_time_s(&p, d));
            assert!(close(got, want, 0.05), "{d} mm: {got} vs {want}");
        }
        // The law's closed form, for a move long enough to cruise: d/v + v/a.
        let cruise = move_time_s(&p, 100.0);
        assert!(
            close(cruise, 100.0 / 400.0 + 400.0 / 4000.0, 0.03),
            "{cruise}"
        );
        assert!(fit.rms_residual_mm < 0.08, "{fit:?}");
    }

    /// A robot unlike the report's — stiffer, better damped, faster, with a 12 ms dead
    /// time — is recovered as well: the fit is not the defaults coming back.
    #[test]
    fn recovers_another_robot_with_a_dead_time() {
        let mut cfg = SimConfig::default();
        cfg.plant.natural_frequency_rad_s = 120.0;
        cfg.plant.damping = 0.6;
        cfg.plant.speed_mm_s = 550.0;
        cfg.plant.accel_mm_s2 = 2500.0;
        cfg.plant.dead_time_s = 0.012;
        let rec = logged(&cfg, "wandering", 5);
        let fit = identify(&rec, &cfg.plant).unwrap();
        assert!(close(fit.natural_frequency_rad_s, 120.0, 0.05), "{fit:?}");
        assert!(close(fit.damping, 0.6, 0.05), "{fit:?}");
        assert!(close(fit.speed_mm_s, 550.0, 0.05), "{fit:?}");
        assert!(close(fit.accel_mm_s2, 2500.0, 0.05), "{fit:?}");
        assert!((fit.dead_time_s - 0.012).abs() < 0.002, "{fit:?}");
    }

    #[test]
    fn too_little_data_is_a_typed_error() {
        let rec = MotionRecord::default();
        assert_eq!(
            identify(&rec, &PlantConfig::default()),
            Err(IdentifyError::TooFewCommands(0))
        );
        let still = MotionRecord {
            commands: (0..6)
                .map(|k| (k as f64, Pose::new(0.0, 0.0, 0.0)))
                .collect(),
            poses: (0..60)
                .map(|k| (k as f64 * 0.01, Pose::new(0.0, 0.0, 0.0)))
                .collect(),
        };
        assert!(matches!(
            identify(&still, &PlantConfig::default()),
            Err(IdentifyError::NoMotion(_))
        ));
        let mut back = still.clone();
        back.poses[10].0 = -1.0;
        assert!(matches!(
            identify(&back, &PlantConfig::default()),
            Err(IdentifyError::NotInTimeOrder { index: 10, .. })
        ));
        let mut nan = still.clone();
        nan.commands[3].1.x_mm = f64::NAN;
        assert_eq!(
            identify(&nan, &PlantConfig::default()),
            Err(IdentifyError::NotFinite {
                topic: "/command",
                index: 3
            })
        );
    }

    /// A log whose times run to 10¹² s (or whose moves lie out of any reach) is fitted on its
    /// first minute, in bounded time: no input makes the replay run on.
    #[test]
    fn absurd_times_and_targets_are_bounded() {
        let cfg = SimConfig::default();
        let mut rec = logged(&cfg, "straight", 1);
        let last = rec.poses.len() - 1;
        rec.poses[last].0 = 1e12;
        rec.commands.push((1e12, Pose::new(1e9, -1e9, 0.0)));
        let fit = identify(&rec, &cfg.plant).unwrap();
        assert!(
            fit.poses < rec.poses.len() && fit.commands < rec.commands.len(),
            "{fit:?}"
        );
        assert!(close(fit.speed_mm_s, 400.0, 0.1), "{fit:?}");
    }
}
