use super::*;
use crate::scenario;
use acsm_core::geometry::Point;
use acsm_core::kinematics::{Scara, ScaraLimits, SlideLimits, SlideSolver};

fn go(name: &str, cfg: &SimConfig) -> Summary {
    let (crack, off) = scenario::build(name, 1).unwrap();
    let mut cfg = cfg.clone();
    cfg.run.start_offset_mm = off;
    run(&crack, &cfg, 1, &mut NoRecorder).unwrap().summary
}

#[test]
fn default_scenario_completes_within_the_reports_tolerance() {
    let s = go("wandering", &SimConfig::default());
    assert!(s.completed, "{s:?}");
    assert!(s.max_offset_mm < 25.4, "{s:?}");
}

#[test]
fn report_yx_converges_from_one_inch_off() {
    for cfg in [SimConfig::default(), SimConfig::report_gmf()] {
        let (crack, _) = scenario::build("report-yx", 1).unwrap();
        let mut c = cfg.clone();
        c.run.start_offset_mm = 25.4;
        let out = run(&crack, &c, 1, &mut NoRecorder).unwrap();
        assert!(out.summary.completed, "{:?}", out.summary);
        // After the first third of the crack the tool stays within a few mm.
        let n = out.series.true_offset_mm.len();
        let tail = &out.series.true_offset_mm[n / 2..];
        let worst = tail.iter().cloned().fold(0.0, f64::max);
        assert!(
            worst < 6.0,
            "{}: worst tail offset {worst}",
            out.summary.law
        );
        assert!(out.series.true_offset_mm[0] > 25.0);
    }
}

#[test]
fn same_seed_same_result() {
    let a = go("rough", &SimConfig::default());
    let b = go("rough", &SimConfig::default());
    assert_eq!(a, b);
}

#[test]
fn unreachable_start_is_an_error() {
    let crack = Crack::from_vertices(
        &[
            acsm_core::geometry::Point::new(0.0, 900.0),
            acsm_core::geometry::Point::new(100.0, 900.0),
        ],
        6.0,
        10.0,
    );
    assert!(matches!(
        run(&crack, &SimConfig::default(), 1, &mut NoRecorder),
        Err(SimError::Start(_))
    ));
}

/// Issue #3 (b): the streaming interface (a setpoint every 4 ms, as RSI/EGM) follows too.
#[test]
fn streaming_interface_follows_a_sixty_degree_turn() {
    let mut cfg = SimConfig::default();
    cfg.plant.interface = crate::config::Interface::Streaming;
    cfg.plant.stream_period_s = 0.004;
    cfg.law.step_mm = cfg.plant.speed_mm_s * cfg.plant.stream_period_s;
    let s = go("turn60", &cfg);
    assert!(
        s.completed && s.max_offset_mm < 6.0 && s.mean_speed_mm_s > 350.0,
        "{s:?}"
    );
}

/// Issue #3: held-out rough cracks — most are followed end to end within the report's
/// tolerance (Mode 2 has no search yet, so a few are lost at kinks).
#[test]
fn most_rough_cracks_are_followed() {
    let cfg = SimConfig::default();
    let mut done = 0;
    for seed in 501..541 {
        let (crack, _) = scenario::build("rough", seed).unwrap();
        let s = run(&crack, &cfg, seed, &mut NoRecorder).unwrap().summary;
        assert!(s.max_offset_mm < 40.0, "seed {seed}: {s:?}");
        if s.completed && s.max_offset_mm < 25.4 {
            done += 1;
        }
    }
    assert!(done >= 28, "{done} of 40 rough cracks followed");
}

/// App. G search: a crack that resumes 60 mm to the side (outside the ±37.5 mm field of
/// view) after a gap is found by stepping at right angles, and followed to its end.
#[test]
fn a_crack_resuming_to_the_side_is_found_by_the_search() {
    use acsm_core::geometry::Point;
    let p = Point::new;
    let crack = Crack::from_rows(&[
        (p(0.0, 0.0), 6.0, 10.0),
        (p(400.0, 0.0), 0.0, 10.0),
        (p(440.0, -60.0), 6.0, 10.0),
        (p(1000.0, -60.0), 6.0, 10.0),
    ]);
    let out = run(&crack, &SimConfig::default(), 1, &mut NoRecorder).unwrap();
    let s = &out.summary;
    assert!(s.completed, "{s:?}");
    assert!(s.searches >= 1 && s.lost_events >= 1, "{s:?}");
    // The coast across the gap runs straight on, up to the 60 mm jog off the centreline;
    // once the search has found the crack again the tool stays on it.
    assert!(s.max_offset_mm < 45.0, "{s:?}");
    let found_s = out
        .commands
        .iter()
        .filter(|c| c.state == "searching")
        .map(|c| c.t_s)
        .fold(0.0, f64::max);
    let after = out
        .series
        .t_s
        .iter()
        .zip(&out.series.true_offset_mm)
        .filter(|(t, _)| **t > found_s + 0.5)
        .map(|(_, d)| *d)
        .fold(0.0, f64::max);
    assert!(after < 5.0, "after the search: {after}");
}

/// A crack that stops for longer than a search reaches (its last 10 mm 700 mm on: a crack
/// that ends in a gap ends where it was last seen, and a run that gets there is complete):
/// the search is bounded (10 steps of 10 mm each side, App. G), stays in the workspace, and
/// ends in no_crack.
#[test]
fn a_crack_that_ends_is_searched_for_then_given_up() {
    use acsm_core::geometry::Point;
    let crack = Crack::from_rows(&[
        (Point::new(0.0, 0.0), 6.0, 10.0),
        (Point::new(300.0, 0.0), 0.0, 10.0),
        (Point::new(1000.0, 0.0), 6.0, 10.0),
        (Point::new(1010.0, 0.0), 6.0, 10.0),
    ]);
    let out = run(&crack, &SimConfig::default(), 1, &mut NoRecorder).unwrap();
    let s = &out.summary;
    assert!(!s.completed && s.searches == 1, "{s:?}");
    assert_eq!(s.end, EndReason::SearchFoundNothing, "{s:?}");
    let widest = out.series.y_mm.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    assert!(widest <= 100.0 + 5.0, "searched {widest} mm to the side");
    assert!(out.commands.iter().any(|c| c.state == "searching"));
}

/// Runs a built-in scenario (with its VSS/VOC errors) in `mode`.
fn go_mode(name: &str, mode: u8, seed: u64, rec: &mut dyn Recorder) -> SimOutput {
    go_mode_with(name, mode, seed, SimConfig::default(), rec)
}

fn go_mode_with(
    name: &str,
    mode: u8,
    seed: u64,
    base: SimConfig,
    rec: &mut dyn Recorder,
) -> SimOutput {
    let spec = crate::sweep::RunSpec {
        scenario: name,
        seed,
        mode: Some(mode),
        base: &base,
    };
    let (crack, cfg) = spec.prepare().unwrap();
    run(&crack, &cfg, seed, rec).unwrap()
}

/// Keeps what the ICU sent and every state transition.
#[derive(Default)]
struct Capture {
    paths: Vec<Vec<Waypoint>>,
    to_icu: Vec<String>,
    states: Vec<(String, String)>,
}

impl Recorder for Capture {
    fn state(&mut self, _t: f64, _m: Mode, tr: &Transition) {
        self.states
            .push((tr.from.name().into(), tr.to.name().into()));
    }
    fn icu(&mut self, _t: f64, message: IcuMessage) {
        match message {
            IcuMessage::Path(path) => self.paths.push(path.to_vec()),
            IcuMessage::Status { kind, .. } => self.to_icu.push(kind.name().into()),
        }
    }
}

/// Issue #5, done when: Mode 1 with a 3 in VOC offset finds the crack and follows it.
#[test]
fn mode_1_with_a_3_inch_voc_offset_finds_the_crack_and_follows_it() {
    let mut cap = Capture::default();
    let out = go_mode("voc-3in", 1, 1, &mut cap);
    let s = &out.summary;
    assert!(s.completed, "{s:?}");
    // The path was off the crack by 3 in: the crack was not in view at the start; the RPS
    // searched, centred, reported, and the ICU corrected the path (§4.8.4).
    assert!(s.searches >= 1 && s.centrings >= 1, "{s:?}");
    assert!(s.paths_received >= 2, "{s:?}");
    let first = cap.to_icu.iter().position(|k| k == "beg_srch").unwrap();
    assert!(
        cap.to_icu[first..].iter().any(|k| k == "crack_pos"),
        "{:?}",
        cap.to_icu
    );
    // Open loop on the corrected path, the tool carries the VSS's tile quantisation
    // (±1 in) up to the max-offset rule's 20 mm and a step beyond it.
    assert!(s.rms_offset_mm < 12.7 && s.max_offset_mm < 31.75, "{s:?}");
    assert_eq!(s.mode, 1);
}

/// Issue #12: development seeds of `rough-voc` that Mode 1 lost before it followed on and
/// finished at the crack's end — each ended in `no_crack` or short of the end, where the
/// pending moves had carried the scan line past the crack's end, or waited 1–2 s for
/// each correction (105 mm/s over 200 seeds). Following on, all are followed to the end;
/// waiting for the ICU as App. G does, those that ended under the scan line are too.
#[test]
fn modes_1_and_3_follow_on_and_finish_at_the_cracks_end() {
    let mut speeds = Vec::new();
    for seed in [2, 7, 12, 15, 16, 38, 65, 163] {
        let s = go_mode("rough-voc", 1, seed, &mut NoRecorder).summary;
        assert!(s.completed, "seed {seed}: {s:?}");
        speeds.push(s.mean_speed_mm_s);
    }
    let mean = speeds.iter().sum::<f64>() / speeds.len() as f64;
    assert!(mean > 200.0, "{speeds:?}");
    // Mode 3 at the end: seed 62's crack turns 60° 60 mm before its end, where the VSS path
    // still runs straight on; the coast past the corner used to finish the job there. The
    // corner sweep finds the turn; seed 47 ended short at a path's end in the first
    // versions of this work.
    for seed in [47, 62] {
        let s = go_mode("rough-voc", 3, seed, &mut NoRecorder).summary;
        assert!(s.completed, "Mode 3, seed {seed}: {s:?}");
    }
    // Seeds 2 and 24 kink within a lookahead of their ends, where the VSS path ends short:
    // the last piece lies inside the corner sweep's blind circle, and the coast in two
    // stages (which stops before running past a corner) finished the job 20 and 41 mm short
    // of the end — the cost of the two stages (`docs/design.md`); the single 60 mm coast
    // reached those ends by running straight on past the kink. Since the centring moves
    // from where the crack was seen, seed 2 reaches its end (a different history: one
    // centring move fewer at the start); following on from the sweep's find without
    // centring, seed 24 finishes 48 mm short (41 before): either way, within 50 mm of it.
    for seed in [2, 24] {
        let s = go_mode("rough-voc", 3, seed, &mut NoRecorder).summary;
        assert!(
            matches!(s.end, EndReason::EndOfPath | EndReason::EndOfCrack)
                && s.followed_mm > s.crack_length_mm - 50.0,
            "Mode 3, seed {seed}: {s:?}"
        );
    }
    let mut base = SimConfig::default();
    base.supervisor.follow_on_correction = false;
    for seed in [7, 16, 38, 65] {
        let spec = crate::sweep::RunSpec {
            scenario: "rough-voc",
            seed,
            mode: Some(1),
            base: &base,
        };
        let (crack, cfg) = spec.prepare().unwrap();
        let s = run(&crack, &cfg, seed, &mut NoRecorder).unwrap().summary;
        assert!(s.completed, "waiting, seed {seed}: {s:?}");
    }
}

/// Issue #5, done when: a false crack ends in no_crack after a bounded search that stays
/// inside the workspace — in every mode.
#[test]
fn a_false_crack_ends_in_no_crack_after_a_bounded_search_in_the_workspace() {
    let (crack, _) = scenario::build("false-crack", 1).unwrap();
    let cfg = SimConfig::default();
    let slide = SlideLimits::default();
    for mode in [1, 2, 3] {
        let mut cap = Capture::default();
        let out = go_mode("false-crack", mode, 1, &mut cap);
        let s = &out.summary;
        assert!(!s.completed && s.end.is_no_crack(), "mode {mode}: {s:?}");
        assert!(s.searches >= 1 && s.searches <= 4, "mode {mode}: {s:?}");
        assert_eq!(
            cap.to_icu.last().map(String::as_str),
            Some("no_crack"),
            "mode {mode}"
        );
        // Every command the robot accepted is one the slide solver can reach: replaying
        // them through a fresh solver meets no error, and none strays more than the
        // search's 100 mm (plus the path's half-tile ends) from the false crack.
        let mut solver = SlideSolver::new(
            Scara {
                limits: ScaraLimits::default(),
            },
            SlideLimits {
                monotonic_tolerance_mm: cfg.slide.monotonic_tolerance_mm,
                ..slide
            },
        );
        for (k, c) in out.commands.iter().enumerate() {
            let r = if k == 0 {
                solver.start(c.target.x_mm, c.target.y_mm, c.target.heading_rad)
            } else {
                solver.step(c.target.x_mm, c.target.y_mm, c.target.heading_rad)
            };
            assert!(r.is_ok(), "mode {mode}: command {k} {:?}: {r:?}", c.target);
            let (d, _) = crack.locate(c.target.position());
            assert!(
                d <= 100.0 + 40.0,
                "mode {mode}: {:?} is {d:.0} mm off",
                c.target
            );
        }
        assert!(!out.commands.is_empty());
    }
}

/// Issue #5, done when: Mode 3 follows with the VSS direction (here without the lean on the
/// deviation's trend, `trend_span_mm = 0`, so that every heading is the path's).
#[test]
fn mode_3_follows_the_crack_with_the_vss_direction() {
    for name in ["wandering", "voc-2in", "turn60"] {
        let mut cap = Capture::default();
        let mut base = SimConfig::default();
        base.supervisor.trend_span_mm = 0.0;
        let out = go_mode_with(name, 3, 1, base, &mut cap);
        let s = &out.summary;
        assert!(s.completed && s.max_offset_mm < 25.4, "{name}: {s:?}");
        // Every target decided while following the path has the heading the ICU's path
        // gives about its x (as the supervisor holds it: f32 whole-degree directions,
        // averaged over x ± `preturn_mm`, here by a Riemann sum) — or, while the ICU's
        // correction is on its way, the supervisor's own copy of it (issue #12), which the
        // wire has not yet rounded to whole mm and degrees: within 1°.
        let half = base_preturn();
        assert!(half > 0.0);
        let mut checked = 0;
        for c in out.commands.iter().filter(|c| c.state == "following") {
            let ok = cap.paths.iter().any(|p| {
                let held = acsm_core::path::PlannedPath::new(p).unwrap();
                let x = c.target.x_mm;
                let mean = (0..400)
                    .map(|k| {
                        let v = x - half + 2.0 * half * (k as f64 + 0.5) / 400.0;
                        acsm_core::angle::wrap_rad(held.direction_at_x(v) - held.direction_at_x(x))
                    })
                    .sum::<f64>()
                    / 400.0
                    + held.direction_at_x(x);
                (acsm_core::angle::wrap_rad(c.target.heading_rad - mean)).abs() < 1f64.to_radians()
            });
            if ok {
                checked += 1;
            }
        }
        let following = out
            .commands
            .iter()
            .filter(|c| c.state == "following")
            .count();
        assert!(
            checked * 10 >= following * 9 && following > 20,
            "{name}: {checked} of {following}"
        );
    }
}

/// Issue #5, done when: a 20 mm gap is crossed or searched across (the gap scenario has
/// gaps of 20 and 40 mm), in every mode. The coast's first stage is 40 mm: a 40 mm gap may
/// be looked across by the corner sweep (at most one search, which finds the crack at its
/// first heading, straight on), a 20 mm one is coasted over.
#[test]
fn gaps_of_20_and_40_mm_are_crossed_in_every_mode() {
    for mode in [1, 2, 3] {
        let out = go_mode("gap", mode, 1, &mut NoRecorder);
        let s = &out.summary;
        assert!(s.completed && s.max_offset_mm < 5.0, "mode {mode}: {s:?}");
        assert!(s.searches <= 1, "mode {mode}: crossed, not searched: {s:?}");
        assert!(s.searching_s < 0.6, "mode {mode}: {s:?}");
    }
}

/// A crack that leaves the field of view at a sharp (70°) turn: found again in every mode.
#[test]
fn a_crack_leaving_the_view_at_a_sharp_turn_is_found_again() {
    for mode in [1, 2, 3] {
        let mut cap = Capture::default();
        let s = go_mode("sharp-turn", mode, 1, &mut cap).summary;
        assert!(s.completed, "mode {mode}: {s:?}");
    }
}

/// Every transition is logged, and in order: each starts where the last one ended.
#[test]
fn every_transition_is_logged_in_order() {
    let mut cap = Capture::default();
    go_mode("voc-4in", 1, 1, &mut cap);
    // Start, verify, search, centre, follow (on from the centring: issue #12).
    assert!(cap.states.len() >= 5, "{:?}", cap.states);
    for w in cap.states.windows(2) {
        assert_eq!(w[0].1, w[1].0, "{:?}", cap.states);
    }
}

/// Bad VSS, planner, ICU or supervisor settings are refused by name, before anything runs.
#[test]
fn bad_mode_settings_are_refused_by_name() {
    let (crack, _) = scenario::build("wandering", 1).unwrap();
    for (toml, key) in [
        ("[planner]\nspacing_mm = 0\n", "planner.spacing_mm"),
        ("[vss]\ntile_mm = -1\n", "vss.tile_mm"),
        ("[vss]\nmiss_probability = 2\n", "vss.miss_probability"),
        ("[icu]\nbaud = 0\n", "icu.baud"),
        (
            "[supervisor]\nmax_offset_mm = 0\n",
            "supervisor.max_offset_mm",
        ),
        ("[supervisor]\nmode = 7\n", "supervisor.mode"),
    ] {
        let mut cfg = SimConfig::default().with_toml(toml).unwrap();
        cfg.supervisor.mode = if key == "supervisor.mode" { 7 } else { 1 };
        let e = run(&crack, &cfg, 1, &mut NoRecorder)
            .err()
            .expect(key)
            .to_string();
        assert!(e.contains(key), "{key}: {e}");
    }
}

/// Issue #11: a digitised crack with vertices closer than 2.5 mm was lost (1 mm spacing
/// after 54.9 mm): the emulator kept only the first 16 segments near the scan line. The
/// same straight crack and a wandering one, resampled at 0.5 and 1 mm, are followed to
/// their end in Modes 1, 2 and 3 (within ½ in in Modes 2 and 3), and the dense and the
/// sparse copies give the same RMS within 0.5 mm.
#[test]
fn cracks_with_dense_vertices_are_followed() {
    let (wandering, _) = scenario::build("wandering", 1).unwrap();
    let straight = Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 5.0, 5.0);
    for (name, sparse) in [("straight", straight), ("wandering", wandering)] {
        for spacing in [0.5, 1.0] {
            let n = (sparse.length_mm() / spacing) as usize;
            let dense_rows: Vec<(Point, f64, f64)> = (0..=n)
                .map(|k| {
                    let (p, _) = sparse.at(k as f64 * spacing);
                    (p, sparse.segments[0].width_mm, sparse.segments[0].depth_mm)
                })
                .collect();
            let dense = Crack::from_rows(&dense_rows);
            assert!(dense.segments.len() >= 900, "{}", dense.segments.len());
            for mode in [1, 2, 3] {
                let mut cfg = SimConfig::default();
                cfg.supervisor.mode = mode;
                let d = run(&dense, &cfg, 1, &mut NoRecorder).unwrap().summary;
                let s = run(&sparse, &cfg, 1, &mut NoRecorder).unwrap().summary;
                let what = format!("{name} at {spacing} mm, Mode {mode}");
                // Dense vertices cost no loss: as many as the sparse crack's (the one at a
                // taught start's end, where Mode 2 knows no end but a loss).
                assert!(
                    d.completed && d.lost_events <= s.lost_events,
                    "{what}: {d:?} {s:?}"
                );
                // Mode 1 follows the VSS's path: its offsets are the VSS's (issue #12).
                assert!(mode == 1 || d.max_offset_mm < 12.7, "{what}: {d:?}");
                assert!(
                    (d.rms_offset_mm - s.rms_offset_mm).abs() < 0.5,
                    "{what}: {} vs {}",
                    d.rms_offset_mm,
                    s.rms_offset_mm
                );
            }
        }
    }
}

/// Issue #12: a crack that leaves the workspace part way (y = 300 mm, on to x = 1400 mm; the
/// usable x there ends at 615 + √(561² − 300²) = 1089 mm) is followed to the edge in every
/// mode and on both interfaces: `completed` for the reachable part, `reachable_mm` and the
/// exit in the summary, and no target beyond the edge ever commanded.
#[test]
fn a_crack_leaving_the_workspace_is_followed_to_its_edge_in_every_mode() {
    let edge = 615.0 + (561.0f64 * 561.0 - 300.0 * 300.0).sqrt();
    let crack = Crack::from_vertices(
        &[
            Point::new(0.0, 300.0),
            Point::new(700.0, 300.0),
            Point::new(1400.0, 300.0),
        ],
        6.0,
        8.0,
    );
    let streaming = SimConfig::default()
        .with_toml("[plant]\ninterface = \"streaming\"\nspeed_mm_s = 894\naccel_mm_s2 = 9000\n")
        .unwrap();
    for (mode, base) in [
        (2, SimConfig::default()),
        (1, SimConfig::default()),
        (3, SimConfig::default()),
        (2, streaming),
    ] {
        let mut cfg = base.clone();
        cfg.supervisor.mode = mode;
        let out = run(&crack, &cfg, 1, &mut NoRecorder).unwrap();
        let s = &out.summary;
        let what = format!("mode {mode}, {:?}: {s:?}", cfg.plant.interface);
        assert!(s.completed, "{what}");
        assert!(matches!(s.end, EndReason::WorkspaceEdge(_)), "{what}");
        assert!((s.reachable_mm - edge).abs() < 1.0, "{what}");
        assert!(
            s.workspace_exit.as_deref().unwrap().contains("vertex 1"),
            "{what}"
        );
        assert!(s.max_offset_mm < 12.7, "{what}");
        for c in &out.commands {
            assert!(
                c.target.x_mm <= edge + 0.5,
                "{what}: commanded x = {}",
                c.target.x_mm
            );
        }
    }
}

/// A crack that turns back in x (App. F forbids it) is refused before anything moves, with
/// where; within the slide's tolerance (30 mm) it is not.
#[test]
fn a_crack_that_turns_back_in_x_is_refused_naming_where() {
    let back = Crack::from_vertices(
        &[
            Point::new(0.0, 0.0),
            Point::new(300.0, 100.0),
            Point::new(200.0, 250.0),
            Point::new(500.0, 300.0),
        ],
        6.0,
        8.0,
    );
    match run(&back, &SimConfig::default(), 1, &mut NoRecorder) {
        Err(SimError::NonMonotonic {
            vertex,
            furthest_x_mm,
            x_mm,
            ..
        }) => {
            assert_eq!(vertex, 1);
            assert!((furthest_x_mm - 300.0).abs() < 1e-9);
            assert!((x_mm - 270.0).abs() < 5.0, "{x_mm}");
        }
        other => panic!("{:?}", other.map(|o| o.summary)),
    }
    let wobble = Crack::from_vertices(
        &[
            Point::new(0.0, 0.0),
            Point::new(300.0, 100.0),
            Point::new(290.0, 250.0),
            Point::new(600.0, 300.0),
        ],
        6.0,
        8.0,
    );
    assert!(run(&wobble, &SimConfig::default(), 1, &mut NoRecorder).is_ok());
}

/// Issue #14: the report's own Mode 3 (§4.3.3, §4.8.6) — `lssint`'s PD on the LSS offset,
/// its heading open-loop from the VSS path at the tool's x — starts at the ICU path's start
/// (2 in of VOC error off the crack here), closes onto the crack and follows it; Mode 1 has
/// no report form.
#[test]
fn the_reports_mode_3_follows_with_the_vss_heading() {
    let (crack, _) = scenario::build("voc-2in", 1).unwrap();
    let mut cfg = SimConfig::report_gmf();
    scenario::configure("voc-2in", 1, &mut cfg);
    cfg.supervisor.mode = 3;
    let out = run(&crack, &cfg, 1, &mut NoRecorder).unwrap();
    let s = &out.summary;
    assert!(s.completed && s.paths_received == 0, "{s:?}");
    let offsets = &out.series.true_offset_mm;
    let settled = &offsets[offsets.len() / 4..];
    assert!(
        settled.iter().all(|o| *o < 25.4),
        "worst {:?}",
        settled.iter().cloned().fold(0.0, f64::max)
    );
    // The heading is the VSS path's, not the crack points' secant: Mode 2's law on the same
    // crack turns with its own estimate and differs.
    let mut m2 = cfg.clone();
    m2.supervisor.mode = 2;
    let out2 = run(&crack, &m2, 1, &mut NoRecorder).unwrap();
    assert_ne!(out.series.heading_error_rad, out2.series.heading_error_rad);
    cfg.supervisor.mode = 1;
    assert!(matches!(
        run(&crack, &cfg, 1, &mut NoRecorder),
        Err(SimError::ReportLawMode(1))
    ));
}

/// A tracker caught in a limit cycle — its targets going to and fro between two points a
/// few mm apart, each cycle a little progress forward or back — is stalled, and searches
/// (recorded: `rough` seed 70, Mode 2, a 35 mm coast; the sweep put the tool on the crack
/// beyond a kink and the targets alternated between (254, −116) and (256, −118) mm until the
/// 16 s timeout). The stall count now measures net progress along the job.
#[test]
fn a_tracker_going_to_and_fro_is_stalled_not_left_to_time_out() {
    let (crack, _) = scenario::build("rough", 70).unwrap();
    let mut cfg = SimConfig::default()
        .with_toml("[law]\nmax_coast_mm = 35\n")
        .unwrap();
    scenario::configure("rough", 70, &mut cfg);
    let out = run(&crack, &cfg, 70, &mut NoRecorder).unwrap();
    let s = &out.summary;
    assert!(!matches!(s.end, EndReason::Timeout), "{s:?}");
    assert!(s.followed_mm > 0.9 * s.crack_length_mm, "{s:?}");
}

fn base_preturn() -> f64 {
    SimConfig::default().supervisor.preturn_mm
}

/// Session 17: `voc-2in`'s VOC error moves the path 60 mm along the crack, so the path turns
/// its 45° bend where the crack runs straight; a Mode 3 heading that is the path's alone ran
/// the tool 13 mm off there. Leaning on the trend of the deviation the LSS measured keeps it
/// within ½ in (and within 6 mm) — and the lean is all that changed.
#[test]
fn mode_3_leans_on_the_deviations_trend_where_the_voc_error_turns_the_path() {
    let worst = |span: f64| {
        let mut base = SimConfig::default();
        base.supervisor.trend_span_mm = span;
        let s = go_mode_with("voc-2in", 3, 1, base, &mut Capture::default()).summary;
        assert!(s.completed, "{s:?}");
        s.max_offset_mm
    };
    let (with, without) = (
        worst(SimConfig::default().supervisor.trend_span_mm),
        worst(0.0),
    );
    assert!(with < 6.0, "with the lean: {with}");
    assert!(without > 12.7, "without: {without}");
}

/// Session 17: far off a bend of the ICU's path (the crack's deviation wider than the bend's
/// radius) a Mode 3 target projects back onto the path behind the arc it was placed at, and
/// the next target, a step on from that projection, was the same place again: `rough-voc`
/// seed 299 stood still for 1 180 moves until the run timed out. The next target is now a
/// step on from the last one's own arc.
#[test]
fn a_mode_3_target_far_off_a_bend_of_the_path_still_moves_on() {
    let s = go_mode("rough-voc", 3, 299, &mut Capture::default()).summary;
    assert!(s.completed, "{s:?}");
    assert!(s.mean_speed_mm_s > 200.0, "{s:?}");
}

/// Session 17: a move to a start that the slide's backtrack limit shifted forward was judged
/// against the unshifted start, and the robot, at rest where it was sent, waited for an
/// arrival that never came: `rough-voc` seed 427 in Mode 1 (a path after a search near the
/// slide's end) hung from 10.6 s until the run timed out. It ends now, whatever its end.
#[test]
fn a_start_shifted_by_the_slide_is_arrived_at() {
    let s = go_mode("rough-voc", 1, 427, &mut Capture::default()).summary;
    assert!(!matches!(s.end, EndReason::Timeout), "{s:?}");
    assert!(s.duration_s < 20.0, "{s:?}");
}

/// A crack that ends in a gap ends where it was last seen: the run that follows it there
/// completed (SPEC §2.2 `completed`: "reached the crack's end"), with the visible part as
/// the reachable length — as rough seeds 1105 (chip-seal scan) and 1025 (physical scan),
/// whose last 22–26 mm are a gap, were not.
#[test]
fn a_crack_that_ends_in_a_gap_is_completed_at_its_last_visible_point() {
    let crack = Crack::parse_csv("x_mm,y_mm,width_mm\n0,0,6\n600,0,0\n660,0,0\n").unwrap();
    assert!((crack.visible_length_mm() - 600.0).abs() < 1e-9);
    assert!((crack.length_mm() - 660.0).abs() < 1e-9);
    let s = run(&crack, &SimConfig::default(), 1, &mut NoRecorder)
        .unwrap()
        .summary;
    assert!(s.completed, "{s:?}");
    assert!((s.reachable_mm - 600.0).abs() < 1e-9, "{s:?}");
    assert!(s.followed_mm < 645.0, "the gap's end is not reached: {s:?}");
}
