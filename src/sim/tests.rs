use super::*;
use crate::scenario;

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

/// A crack that simply ends: the search is bounded (10 steps of 10 mm each side, App. G),
/// stays in the workspace, and ends in no_crack.
#[test]
fn a_crack_that_ends_is_searched_for_then_given_up() {
    use acsm_core::geometry::Point;
    let crack = Crack::from_rows(&[
        (Point::new(0.0, 0.0), 6.0, 10.0),
        (Point::new(300.0, 0.0), 0.0, 10.0),
        (Point::new(1000.0, 0.0), 0.0, 10.0),
    ]);
    let out = run(&crack, &SimConfig::default(), 1, &mut NoRecorder).unwrap();
    let s = &out.summary;
    assert!(!s.completed && s.searches == 1, "{s:?}");
    assert!(s.end_reason.contains("no_crack"), "{}", s.end_reason);
    let widest = out.series.y_mm.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    assert!(widest <= 100.0 + 5.0, "searched {widest} mm to the side");
    assert!(out.commands.iter().any(|c| c.state == "searching"));
}
