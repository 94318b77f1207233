//! The emulated VSS ([`acsm_sim::vss`]) through the ICU's planner and its path correction
//! (`acsm_icu`, §4.3.3, §4.8.4).

use acsm_core::bezier::TangentMethod;
use acsm_core::geometry::{Point, Pose};
use acsm_core::path::{CAPACITY, PlannedPath, Waypoint};
use acsm_icu::end::{Icu, IcuAction};
use acsm_icu::planner::{PlannerConfig, plan};
use acsm_icu::tiles::Tile;
use acsm_karel::icu::StatusKind;
use acsm_lss::Crack;
use acsm_sim::vss::{VssConfig, observe};

fn true_error(crack: &Crack, path: &[Waypoint]) -> f64 {
    path.iter()
        .map(|w| crack.locate(Point::new(w.x_mm, w.y_mm)).0)
        .fold(0.0, f64::max)
}

#[test]
fn a_straight_crack_plans_to_within_half_a_tile() {
    let crack = Crack::from_vertices(
        &[Point::new(0.0, 10.0), Point::new(1000.0, 10.0)],
        6.0,
        10.0,
    );
    let m = observe(&crack, &VssConfig::default(), 1);
    let plan = plan(&m, &PlannerConfig::default()).unwrap();
    assert_eq!(plan.stats.visited, 20);
    let path = plan.download(
        25.0,
        TangentMethod::Exact,
        f64::NEG_INFINITY,
        Point::zeros(),
    );
    assert!(path.len() > 40 && path.len() <= CAPACITY);
    assert!(
        true_error(&crack, &path) <= 25.4,
        "{}",
        true_error(&crack, &path)
    );
    assert!(path.iter().all(|w| w.heading_rad.abs() < 1e-9));
    // Straight with third-chord tangents: eq 4-16 is exact.
    assert!(plan.stats.chord_error_max_deg < 1e-6);
    // Monotonic, as App. F needs.
    assert!(PlannedPath::new(&path).is_ok());
    // The ends reach past the crack's (half a tile beyond the last tile's centre).
    assert!(path[0].x_mm <= 0.0 && path.last().unwrap().x_mm >= 1000.0);
}

#[test]
fn isolated_tiles_go_gaps_are_grown_over_and_the_longest_segment_wins() {
    let crack = Crack::from_rows(&[
        (Point::new(0.0, 0.0), 6.0, 10.0),
        (Point::new(400.0, 80.0), 0.0, 10.0),
        (Point::new(520.0, 104.0), 6.0, 10.0),
        (Point::new(1000.0, 200.0), 6.0, 10.0),
    ]);
    let cfg = VssConfig {
        sees_sealed: false,
        // A short stain far off: its own component, shorter than the crack.
        false_cracks: vec![vec![[100.0, -300.0], [250.0, -300.0]]],
        ..VssConfig::default()
    };
    let mut m = observe(&crack, &cfg, 1);
    // A speck.
    m.set(3, 3, Some(Tile { direction: Some(0) }));
    let p = plan(&m, &PlannerConfig::default()).unwrap();
    assert_eq!(p.stats.isolated_removed, 1);
    assert!(p.stats.grown >= 1, "{:?}", p.stats);
    let path = p.download(
        25.0,
        TangentMethod::Exact,
        f64::NEG_INFINITY,
        Point::zeros(),
    );
    // One path across the gap, on the crack (not the stain).
    assert!(path.first().unwrap().x_mm < 30.0 && path.last().unwrap().x_mm > 980.0);
    assert!(
        true_error(&crack, &path) < 30.0,
        "{}",
        true_error(&crack, &path)
    );
}

#[test]
fn on_a_bend_the_chord_tangent_differs_from_the_exact_one_and_is_reported() {
    let crack = Crack::from_vertices(
        &[
            Point::new(0.0, 0.0),
            Point::new(400.0, 0.0),
            Point::new(700.0, 300.0),
        ],
        6.0,
        10.0,
    );
    let m = observe(&crack, &VssConfig::default(), 1);
    let p = plan(&m, &PlannerConfig::default()).unwrap();
    assert!(p.stats.chord_error_max_deg > 0.1, "{:?}", p.stats);
    assert!(p.stats.chord_error_rms_deg < p.stats.chord_error_max_deg);
    let exact = p.download(
        25.0,
        TangentMethod::Exact,
        f64::NEG_INFINITY,
        Point::zeros(),
    );
    let chord = p.download(
        25.0,
        TangentMethod::Chord,
        f64::NEG_INFINITY,
        Point::zeros(),
    );
    let worst = exact
        .iter()
        .zip(&chord)
        .map(|(a, b)| acsm_core::angle::wrap_rad(a.heading_rad - b.heading_rad).abs())
        .fold(0.0, f64::max)
        .to_degrees();
    assert!(worst > 0.0 && worst <= p.stats.chord_error_max_deg + 1e-6);
}

#[test]
fn the_icu_removes_a_voc_offset_from_one_reported_position() {
    let crack = Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 6.0, 10.0);
    let cfg = VssConfig {
        voc_offset_mm: [0.0, 76.2],
        ..VssConfig::default()
    };
    let p = plan(&observe(&crack, &cfg, 1), &PlannerConfig::default()).unwrap();
    let mut icu = Icu::new(p, &PlannerConfig::default());
    let before = true_error(&crack, &icu.initial_path());
    assert!(before > 50.0, "{before}");
    // The RPS found the crack at (300, 0).
    let IcuAction::SendPath(path) =
        icu.on_status(StatusKind::CrackPosition, &Pose::new(300.0, 0.0, 0.0))
    else {
        panic!("a found crack gets a corrected path");
    };
    assert_eq!((path[0].x_mm, path[0].y_mm), (300.0, 0.0));
    assert!(path.iter().all(|w| w.x_mm >= 300.0));
    // On the crack (y = 0) from there to past its end.
    assert!(path.iter().all(|w| w.y_mm.abs() < 1e-3), "{path:?}");
    // No crack at x = 300: the path again from 50 mm on, three times, then no more.
    for k in 0..3 {
        let IcuAction::SendPath(p) = icu.on_status(
            StatusKind::NoCrack,
            &Pose::new(300.0 + 60.0 * k as f64, 0.0, 0.0),
        ) else {
            panic!("try {k}: the rest of the path");
        };
        assert!(
            p[0].x_mm >= 350.0 + 60.0 * k as f64 - 1.0 && p[0].x_mm < 380.0 + 60.0 * k as f64,
            "{:?}",
            p[0]
        );
    }
    assert_eq!(
        icu.on_status(StatusKind::NoCrack, &Pose::new(500.0, 0.0, 0.0)),
        IcuAction::Finish(StatusKind::NoCrack)
    );
}
