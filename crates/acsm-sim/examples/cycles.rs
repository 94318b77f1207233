//! Every supervisor step of one run, between two times: what the supervisor was given (the
//! pose the profile was taken at, the offset, the last target) and what it decided — for
//! looking at a run that went wrong.
//!
//!   cargo run --release -p acsm-sim --example cycles -- SCENARIO SEED MODE [FROM_S [TO_S]]

use acsm_core::supervisor::{Command, Cycle, Step, Supervisor};
use acsm_sim::config::SimConfig;
use acsm_sim::sim::{Recorder, run};
use acsm_sim::sweep::RunSpec;

/// From, to (s), and whether to print Mode 2's path memory; the tracker before this step.
struct Print(f64, f64, bool, Option<acsm_core::law::PathTracker>);

impl Recorder for Print {
    fn profile(
        &mut self,
        t_s: f64,
        tool: &acsm_core::geometry::Pose,
        heights: &[f32],
        reading: &acsm_lss::LssReading,
    ) {
        if t_s < self.0 || t_s > self.1 {
            return;
        }
        // ACSM_DUMP_PROFILES=FILE: every profile in the window as a JSON line.
        if let Some(path) = std::env::var_os("ACSM_DUMP_PROFILES") {
            use std::io::Write;
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .expect("the dump file");
            let h: Vec<String> = heights.iter().map(|v| format!("{v}")).collect();
            writeln!(
                f,
                "{{\"t_s\": {t_s}, \"x\": {}, \"y\": {}, \"heading_rad\": {}, \"raw\": {}, \"heights\": [{}]}}",
                tool.x_mm,
                tool.y_mm,
                tool.heading_rad,
                reading.raw.map_or("null".into(), |c| format!("{}", c.offset_mm)),
                h.join(",").replace("NaN", "null")
            )
            .unwrap();
        }
    }

    fn cycle(&mut self, t_s: f64, c: &Cycle, s: &Step, sup: &Supervisor) {
        let before = self.3.replace(sup.tracker().clone());
        if t_s < self.0 || t_s > self.1 {
            return;
        }
        if std::env::var_os("ACSM_DUMP_TRACKER").is_some() {
            println!("      before: {before:?}");
        }
        if let Some(mut tr) = before {
            let again = tr.step(&c.sensed_at, c.offset_mm, &c.from);
            println!(
                "      the tracker alone: ({:.1}, {:.1}, {:.1}°) {:?}",
                again.target.x_mm,
                again.target.y_mm,
                again.target.heading_rad.to_degrees(),
                again.state
            );
        }
        let p = |p: &acsm_core::geometry::Pose| {
            format!(
                "({:.1}, {:.1}, {:.1}°)",
                p.x_mm,
                p.y_mm,
                p.heading_rad.to_degrees()
            )
        };
        let cmd = match s.command {
            Command::Move(t) => format!("move {}", p(&t)),
            Command::Wait => "wait".into(),
            Command::Hold => "hold".into(),
        };
        println!(
            "{t_s:.3} sensed {} offset {} from {} pose {} pending {} -> {cmd} {:?}{}",
            p(&c.sensed_at),
            c.offset_mm.map_or("none".into(), |o| format!("{o:.2}")),
            p(&c.from),
            p(&c.pose),
            c.moves_pending,
            s.detail,
            s.transition.map_or(String::new(), |t| format!(
                " [{:?} -> {:?}: {:?}]",
                t.from, t.to, t.reason
            ))
        );
        if self.2 {
            let pts: Vec<String> = sup
                .tracker()
                .points()
                .collect::<Vec<_>>()
                .iter()
                .rev()
                .take(6)
                .map(|p| format!("({:.1}, {:.1})", p.x, p.y))
                .collect();
            println!(
                "      path memory, newest first: {} (extension {:.1}°)",
                pts.join(" "),
                sup.tracker().direction_rad().to_degrees()
            );
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let base = SimConfig::default();
    let spec = RunSpec {
        scenario: &a[0],
        seed: a[1].parse().expect("seed"),
        mode: Some(a[2].parse().expect("mode")),
        base: &base,
    };
    let (crack, cfg) = spec.prepare().expect("scenario");
    let from = a.get(3).map_or(0.0, |v| v.parse().unwrap());
    let to = a.get(4).map_or(f64::INFINITY, |v| v.parse().unwrap());
    let out = run(
        &crack,
        &cfg,
        spec.seed,
        &mut Print(from, to, spec.mode == Some(2), None),
    )
    .expect("run");
    println!(
        "completed {}, max {:.1} mm",
        out.summary.completed, out.summary.max_offset_mm
    );
}
