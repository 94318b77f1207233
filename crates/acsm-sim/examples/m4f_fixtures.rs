//! Writes the fixtures the Cortex-M4F firmware replays (issue #15, `firmware/`): for each
//! mode, a closed-loop simulation's profiles (the LSS emulator's, at the tool poses the run
//! had) and ICU downloads, replayed through `acsm_core::cycle::ControlCycle` on this host,
//! with every cycle's outputs. The board replays the same records and compares.
//!
//!   cargo run --release -p acsm-sim --example m4f_fixtures -- [OUT_DIR]   # fixtures/m4f
//!
//! Deterministic: the same bytes every time (a test checks the committed files against a
//! fresh replay on the host).

use acsm_core::cycle::Sensed;
use acsm_core::cycle::fixture::{
    control_cycle, flatten, height, quantise, write_cycle, write_header, write_path, write_teach,
};
use acsm_core::geometry::Pose;
use acsm_core::path::Waypoint;
use acsm_core::supervisor::Mode;
use acsm_lss::LssReading;
use acsm_sim::config::SimConfig;
use acsm_sim::sim::{IcuMessage, Recorder, run};
use acsm_sim::sweep::RunSpec;

/// Cycles per fixture: enough to cover the start, following, turns and, in Modes 1 and 3, an
/// ICU update (about 120 KB each).
const CYCLES: usize = 120;

enum Event {
    Path(Vec<Waypoint>),
    Profile { tool: Pose, heights: Vec<i16> },
}

#[derive(Default)]
struct Capture {
    events: Vec<Event>,
    profiles: usize,
}

impl Recorder for Capture {
    fn profile(&mut self, _t_s: f64, tool: &Pose, heights: &[f32], _reading: &LssReading) {
        if self.profiles < CYCLES {
            self.profiles += 1;
            self.events.push(Event::Profile {
                tool: *tool,
                heights: heights.iter().map(|&h| quantise(h)).collect(),
            });
        }
    }
    fn icu(&mut self, _t_s: f64, message: IcuMessage) {
        if let IcuMessage::Path(p) = message {
            if self.profiles < CYCLES {
                self.events.push(Event::Path(p.to_vec()));
            }
        }
    }
}

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fixtures/m4f".to_string());
    std::fs::create_dir_all(&out).expect("the output folder");
    let base = SimConfig::default();
    for (name, scenario, mode) in [
        ("mode1", "rough-voc", Mode::PathVerified),
        ("mode2", "rough", Mode::Lss),
        ("mode3", "rough-voc", Mode::LssWithVssDirection),
    ] {
        // The replay is open loop: every profile of the run, at the pose it was taken at,
        // at rest, through the whole cycle — the run's poses, not the replayed commands'.
        // It follows the crack only while the replayed supervisor decides as the run's did,
        // and where a decision waits on the robot (a centring at rest) the two can part:
        // the replay then waits while the recorded tool follows on. So the fixture is the
        // first seed whose replay follows (20 moves or more): since session 17's start
        // search, seed 1's replay of Modes 1 and 3 parted at the centring.
        for seed in 1..=20 {
            if write_fixture(&out, name, scenario, mode, seed, &base) >= 20 {
                break;
            }
        }
    }
}

/// The fixture of one run, written to `out`; returns the moves the replay made.
fn write_fixture(
    out: &str,
    name: &str,
    scenario: &str,
    mode: Mode,
    seed: u64,
    base: &SimConfig,
) -> u32 {
    {
        let spec = RunSpec {
            scenario,
            seed,
            mode: Some(mode.number()),
            base,
        };
        let (crack, cfg) = spec.prepare().expect("a built-in scenario");
        let mut cap = Capture::default();
        run(&crack, &cfg, seed, &mut cap).expect("the run");
        let spacing = cfg.scan.spacing_mm();
        let points = cfg.scan.points;

        // The replay on this host: the board must give these outputs.
        let mut cc = control_cycle(mode).expect("the default filter");
        let mut bytes = Vec::new();
        let mut sink = |b: &[u8]| bytes.extend_from_slice(b);
        write_header(&mut sink, mode, spacing, points as u32);
        if mode == Mode::Lss {
            // The run's taught start (as `acsm_sim::sim::run` teaches it).
            let h0 = crack.start_heading();
            let s0 = crack.start() + Pose::new(0.0, 0.0, h0).normal() * cfg.run.start_offset_mm;
            let start = Pose::new(s0.x, s0.y, h0);
            cc.supervisor.teach(&start);
            write_teach(&mut sink, &start);
        }
        let (mut cycles, mut moves, mut paths) = (0, 0, 0);
        for e in &cap.events {
            match e {
                Event::Path(p) => {
                    // A download the supervisor cannot use is still replayed as it was.
                    let _ = cc.supervisor.path_received(p);
                    write_path(&mut sink, p);
                    paths += 1;
                }
                Event::Profile { tool, heights } => {
                    let h: Vec<f32> = heights.iter().map(|&q| height(q)).collect();
                    let sensed = Sensed {
                        sensed_at: *tool,
                        pose: *tool,
                        moves_pending: 0,
                    };
                    let o = cc.step(&h, spacing, &sensed).expect("a valid profile");
                    let f = flatten(&o);
                    moves += (f[7] == 0.0) as u32;
                    write_cycle(&mut sink, &sensed, heights, &f);
                    cycles += 1;
                }
            }
        }
        let path = format!("{out}/{name}.bin");
        std::fs::write(&path, &bytes).expect("the fixture");
        println!(
            "{path}: {scenario} seed {seed}, Mode {}: {cycles} cycles ({moves} moves), {paths} paths, {} bytes",
            mode.number(),
            bytes.len()
        );
        moves
    }
}
