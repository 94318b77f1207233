//! The supervisor against a small kinematic world: the robot reaches each target at once,
//! and the LSS reads where its scan line (lookahead ahead of the tool, across the heading)
//! crosses the crack, within the ±37.5 mm field of view.

use super::*;
use std::vec::Vec;

struct World {
    crack: Vec<Point>,
}

impl World {
    fn line(y: f64) -> Self {
        Self {
            crack: std::vec![Point::new(-200.0, y), Point::new(1200.0, y)],
        }
    }

    fn read(&self, tool: &Pose, lookahead: f64) -> Option<f64> {
        let s = tool.at(lookahead, 0.0);
        let n = tool.normal();
        self.crack
            .windows(2)
            .filter_map(|w| crate::geometry::line_crosses_segment(s, n, w[0], w[1]))
            .find(|u| u.abs() <= 37.5)
    }

    fn distance(&self, p: Point) -> f64 {
        self.crack
            .windows(2)
            .map(|w| {
                let d = w[1] - w[0];
                let t = ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                (w[0] + d * t - p).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }
}

fn path_along(y: f64, x0: f64, x1: f64) -> Vec<Waypoint> {
    (0..=((x1 - x0) / 25.0) as usize)
        .map(|k| Waypoint {
            x_mm: x0 + 25.0 * k as f64,
            y_mm: y,
            heading_rad: 0.0,
        })
        .collect()
}

#[derive(Default)]
struct Log {
    steps: Vec<(State, Step)>,
    targets: Vec<Pose>,
    signals: Vec<Signal>,
    following_error: Vec<f64>,
}

impl Log {
    fn kinds(&self) -> Vec<SignalKind> {
        self.signals.iter().map(|s| s.kind).collect()
    }
    fn searched(&self) -> Vec<Pose> {
        self.steps
            .iter()
            .filter_map(|(_, s)| match s.command {
                Command::Move(p) if s.detail == Detail::Searching => Some(p),
                _ => None,
            })
            .collect()
    }
    fn reasons(&self) -> Vec<Reason> {
        self.steps
            .iter()
            .filter_map(|(_, s)| s.transition.map(|t| t.reason))
            .collect()
    }
}

/// Runs until the supervisor holds (ended) or `cycles` pass. `icu` answers each signal,
/// perhaps with a new path.
fn run(
    sup: &mut Supervisor,
    world: &World,
    pose: Pose,
    cycles: usize,
    icu: impl FnMut(&Signal, &Supervisor) -> Option<Vec<Waypoint>>,
) -> Log {
    run_reading(sup, world, pose, cycles, icu, |_, r| r)
}

/// As [`run`], with each reading passed through `line(cycle, reading)` (a faulty link).
fn run_reading(
    sup: &mut Supervisor,
    world: &World,
    mut pose: Pose,
    cycles: usize,
    mut icu: impl FnMut(&Signal, &Supervisor) -> Option<Vec<Waypoint>>,
    mut line: impl FnMut(usize, Option<f64>) -> Option<f64>,
) -> Log {
    let mut log = Log::default();
    let mut from = pose;
    let lookahead = sup.config().tracker.lookahead_mm;
    for k in 0..cycles {
        let before = sup.state();
        let c = Cycle {
            sensed_at: pose,
            offset_mm: line(k, world.read(&pose, lookahead)),
            from,
            pose,
            moves_pending: 0,
        };
        let s = sup.step(&c);
        // Every change of state comes with its transition, and only then.
        assert_eq!(
            s.transition.is_some(),
            sup.state() != before || s.transition.is_some_and(|t| t.from == t.to),
            "{before:?} → {:?} without a transition ({s:?})",
            sup.state()
        );
        if let Some(t) = s.transition {
            assert_eq!((t.from, t.to), (before, sup.state()));
        }
        if sup.following() {
            log.following_error.push(world.distance(pose.position()));
        }
        log.steps.push((sup.state(), s));
        if let Some(sig) = s.signal {
            log.signals.push(sig);
            if let Some(p) = icu(&sig, sup) {
                sup.path_received(&p).unwrap();
            }
        }
        match s.command {
            Command::Move(p) => {
                log.targets.push(p);
                from = p;
                pose = p;
            }
            Command::Wait => {}
            Command::Hold => break,
        }
    }
    log
}

fn cfg(mode: Mode) -> SupervisorConfig {
    SupervisorConfig {
        mode,
        ..SupervisorConfig::default()
    }
}

/// The ICU of §4.8.4: shift the path by the reported crack position's deviation and send
/// the rest of it from there.
fn correcting_icu(
    path_y: &mut f64,
) -> impl FnMut(&Signal, &Supervisor) -> Option<Vec<Waypoint>> + '_ {
    move |sig, _| {
        (sig.kind == SignalKind::CrackPosition).then(|| {
            *path_y = sig.at.y_mm;
            path_along(*path_y, sig.at.x_mm, 1000.0)
        })
    }
}

#[test]
fn mode_1_with_a_3_in_path_error_searches_centres_reports_and_follows_the_corrected_path() {
    // Waiting for the ICU's corrected path (App. G) and following on from its own.
    for follow_on in [false, true] {
        let world = World::line(76.2);
        let mut sup = Supervisor::new(SupervisorConfig {
            follow_on_correction: follow_on,
            ..cfg(Mode::PathVerified)
        });
        sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
        let mut path_y = 0.0;
        let log = run(
            &mut sup,
            &world,
            Pose::new(0.0, -100.0, 0.0),
            2000,
            correcting_icu(&mut path_y),
        );
        assert_eq!(sup.state(), State::Ended(End::EndOfCrack));
        assert_eq!(
            log.kinds(),
            [
                SignalKind::BeginSearch,
                SignalKind::BeginCentre,
                SignalKind::CrackPosition,
                SignalKind::EndCrack
            ]
        );
        let mut reasons = std::vec![
            Reason::AtStart,
            Reason::NoCrackAtStart,
            Reason::Found,
            Reason::Centred,
        ];
        if !follow_on {
            // The corrected path arrives (its transition is path_received's), then:
            reasons.extend([Reason::AtStart, Reason::CrackInView]);
        }
        // Following on, it follows from where it centred: the tool stands on the crack.
        // The crack runs on 200 mm past the path's end: the LSS follows it there, and the
        // tool finishes at its end.
        reasons.extend([Reason::CrackEnded, Reason::EndOfPath]);
        assert_eq!(log.reasons(), reasons, "follow on {follow_on}");
        // The search went left (the crack is at +76 mm) and stayed within 10 steps of 10 mm.
        let searched = log.searched();
        assert!(!searched.is_empty());
        assert!(searched.iter().all(|p| p.y_mm.abs() <= 100.0 + 1e-9));
        // The reported crack position is on the crack, and the corrected path put the tool
        // there.
        assert!((path_y - 76.2).abs() < 2.0, "reported y {path_y}");
        assert!(
            log.following_error.iter().all(|&e| e < 2.5),
            "{:?}",
            log.following_error
        );
        assert!(log.targets.last().unwrap().x_mm > 1200.0 - 10.0);
    }
}

#[test]
fn a_false_crack_ends_in_no_crack_after_a_bounded_search_on_both_sides() {
    // The VSS saw a stain: there is nothing for the LSS.
    let world = World { crack: Vec::new() };
    let mut sup = Supervisor::new(cfg(Mode::PathVerified));
    sup.path_received(&path_along(-150.0, 0.0, 600.0)).unwrap();
    let mut no_crack_answered = false;
    let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 500, |s, _| {
        no_crack_answered |= s.kind == SignalKind::NoCrack;
        None
    });
    assert!(no_crack_answered);
    assert_eq!(sup.state(), State::AwaitingUpdate);
    assert_eq!(log.kinds(), [SignalKind::BeginSearch, SignalKind::NoCrack]);
    let searched = log.searched();
    // 10 steps of 10 mm to each side of the start, nothing further.
    assert_eq!(searched.len(), 20);
    for p in &searched {
        assert!(
            (p.y_mm + 150.0).abs() <= 100.0 + 1e-9 && p.x_mm.abs() < 1e-9,
            "{p:?}"
        );
    }
    assert_eq!(
        log.reasons(),
        [
            Reason::AtStart,
            Reason::NoCrackAtStart,
            Reason::SearchedBothSides
        ]
    );
}

#[test]
fn a_refused_search_point_turns_the_search_to_the_other_side() {
    let mut sup = Supervisor::new(cfg(Mode::PathVerified));
    sup.path_received(&path_along(0.0, 0.0, 600.0)).unwrap();
    let start = Pose::new(0.0, 0.0, 0.0);
    let mut c = Cycle {
        sensed_at: start,
        offset_mm: None,
        from: start,
        pose: start,
        moves_pending: 0,
    };
    let mut moves = Vec::new();
    for _ in 0..6 {
        if let Command::Move(p) = sup.step(&c).command {
            moves.push(p);
            c.from = p;
            c.pose = p;
            c.sensed_at = p;
        }
    }
    assert_eq!(sup.state(), State::Searching);
    // The last point (left, +y) was out of range: the next is on the right.
    let s = sup.refused(&c).expect("a search handles a refusal");
    let Command::Move(p) = s.command else {
        panic!("{s:?}")
    };
    assert!(p.y_mm < 0.0, "{p:?} after {moves:?}");
    // Refused there too: no crack, and no further command.
    let s = sup.refused(&c).unwrap();
    assert_eq!(s.signal.map(|s| s.kind), Some(SignalKind::NoCrack));
    assert_eq!(sup.state(), State::AwaitingUpdate);
    // Outside a search a refusal is the driver's fault to handle.
    assert_eq!(sup.refused(&c), None);
}

#[test]
fn mode_1_corrects_its_path_when_the_offset_passes_the_maximum() {
    // The crack drifts away from the planned path: 1 in every 500 mm. Waiting for the ICU
    // (App. G), Mode 1 centres and asks for a new path each time the offset passes the
    // maximum; following on (issue #12) it makes the ICU's correction itself without
    // stopping and reports where the crack is all the same.
    let world = World {
        crack: std::vec![Point::new(-100.0, -5.08), Point::new(1200.0, 61.0)],
    };
    for follow_on in [false, true] {
        let mut sup = Supervisor::new(SupervisorConfig {
            follow_on_correction: follow_on,
            ..cfg(Mode::PathVerified)
        });
        sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
        let log = run(
            &mut sup,
            &world,
            Pose::new(0.0, 0.0, 0.0),
            3000,
            |sig, _| {
                (sig.kind == SignalKind::CrackPosition).then(|| {
                    // The ICU shifts its straight path to pass through the reported point.
                    path_along(sig.at.y_mm, sig.at.x_mm, 1000.0)
                })
            },
        );
        assert_eq!(
            sup.state(),
            State::Ended(End::EndOfCrack),
            "{:?}",
            log.reasons()
        );
        let corrections = log
            .reasons()
            .iter()
            .filter(|r| **r == Reason::OffsetTooLarge)
            .count();
        let reports = log
            .kinds()
            .iter()
            .filter(|k| **k == SignalKind::CrackPosition)
            .count();
        assert!(reports >= 1, "{:?}", log.kinds());
        if follow_on {
            assert_eq!((corrections, sup.centrings), (0, 0), "{:?}", log.reasons());
        } else {
            assert!(corrections >= 1, "{:?}", log.reasons());
        }
        assert_eq!(sup.searches, 0);
        // Between corrections the open-loop error stays under the maximum plus a step's
        // drift.
        let worst = log.following_error.iter().fold(0.0f64, |a, &b| a.max(b));
        assert!(worst < 20.0 + 2.0, "follow on {follow_on}: worst {worst}");
    }
}

#[test]
fn mode_3_follows_an_offset_crack_with_the_path_direction() {
    // The path has the crack's shape (a 30° bend) but lies 40 mm to its right.
    let bend = |x: f64| {
        if x < 400.0 {
            0.0
        } else {
            (x - 400.0) * 30f64.to_radians().tan()
        }
    };
    let world = World {
        crack: (0..=60)
            .map(|k| {
                Point::new(
                    -200.0 + 25.0 * k as f64,
                    bend(-200.0 + 25.0 * k as f64) + 40.0,
                )
            })
            .collect(),
    };
    let path: Vec<Waypoint> = (0..=40)
        .map(|k| {
            let x = 25.0 * k as f64;
            Waypoint {
                x_mm: x,
                y_mm: bend(x),
                heading_rad: if x < 400.0 { 0.0 } else { 30f64.to_radians() },
            }
        })
        .collect();
    // The crack runs on past the path's end; here the run stops at the path's end, as the
    // report's does (§4.8.8 (5)).
    let mut sup = Supervisor::new(SupervisorConfig {
        follow_past_path_end: false,
        ..cfg(Mode::LssWithVssDirection)
    });
    sup.path_received(&path).unwrap();
    // Start 40 mm off: the crack is in view (offset 40 > max 20 → centre first).
    let log = run(
        &mut sup,
        &world,
        Pose::new(0.0, 0.0, 0.0),
        3000,
        |sig, s| {
            // The ICU shifts the path by the reported point's deviation from it (on the
            // straight part the deviation is a shift in y).
            (sig.kind == SignalKind::CrackPosition).then(|| {
                let shift = s.path().locate(sig.at.position()).lateral_mm;
                s.path_points()
                    .map(|w| Waypoint {
                        y_mm: w.y_mm + shift,
                        ..w
                    })
                    .collect()
            })
        },
    );
    assert_eq!(
        sup.state(),
        State::Ended(End::EndOfCrack),
        "{:?}",
        log.reasons()
    );
    let worst = log.following_error.iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(worst < 1.5, "worst {worst}");
    // The heading of every following target is the path's direction averaged over its x
    // ± `preturn_mm` (a Riemann sum of 4 000 samples here), so the turn begins before the
    // bend: some target short of x = 375 (where the path's heading starts turning) is turned.
    let half = sup.config().preturn_mm;
    assert!(half > 0.0);
    let mut turned_early = false;
    for (_, s) in &log.steps {
        if let (Command::Move(p), Detail::Following) = (s.command, s.detail) {
            let mean = (0..4000)
                .map(|k| {
                    let x = p.x_mm - half + 2.0 * half * (k as f64 + 0.5) / 4000.0;
                    sup.path().direction_at_x(x)
                })
                .sum::<f64>()
                / 4000.0;
            assert!((p.heading_rad - mean).abs() < 1e-4, "{p:?} vs {mean}");
            turned_early |= p.x_mm < 375.0 && p.heading_rad > 1e-3;
        }
    }
    assert!(turned_early);
}

#[test]
fn mode_3_corrects_the_path_itself_and_follows_on_while_the_icus_comes() {
    // The path lies 40 mm right of the crack: the supervisor centres, reports crack_pos,
    // shifts the path as the ICU will (the 40 mm across it) and follows on — the ICU's own
    // correction never comes here, and the crack is followed to its end all the same. Set
    // to wait for it (App. G), the supervisor would still be waiting.
    let world = World::line(40.0);
    for follow_on in [true, false] {
        let mut sup = Supervisor::new(SupervisorConfig {
            follow_on_correction: follow_on,
            ..cfg(Mode::LssWithVssDirection)
        });
        sup.path_received(&path_along(0.0, 0.0, 900.0)).unwrap();
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
            None
        });
        assert!(log.kinds().contains(&SignalKind::CrackPosition));
        if !follow_on {
            assert!(
                matches!(sup.state(), State::AwaitingUpdate),
                "{:?}",
                sup.state()
            );
            continue;
        }
        assert_eq!(
            sup.state(),
            State::Ended(End::EndOfCrack),
            "{:?}",
            log.reasons()
        );
        assert!(log.following_error.iter().all(|&e| e < 1.0));
        // The corrected path runs on the crack, from the reported point.
        let p = sup.path();
        assert!((p.start().y_mm - 40.0).abs() < 0.5 && (p.end().y - 40.0).abs() < 0.5);
        // The ICU's path, when it comes late, replaces the path and interrupts nothing.
        let mut sup2 = Supervisor::new(cfg(Mode::LssWithVssDirection));
        sup2.path_received(&path_along(0.0, 0.0, 900.0)).unwrap();
        let late = run(
            &mut sup2,
            &world,
            Pose::new(0.0, 0.0, 0.0),
            3000,
            |sig, _| (sig.kind == SignalKind::CrackPosition).then(|| path_along(40.0, 60.0, 900.0)),
        );
        assert_eq!(sup2.state(), State::Ended(End::EndOfCrack));
        assert_eq!(
            late.reasons()
                .iter()
                .filter(|r| **r == Reason::PathReceived)
                .count(),
            0,
            "{:?}",
            late.reasons()
        );
    }
}

#[test]
fn mode_3_closes_position_on_the_lss_without_any_path_correction() {
    // A 15 mm VOC error that the ICU never corrects: the LSS alone takes it out.
    let world = World::line(15.0);
    let mut sup = Supervisor::new(cfg(Mode::LssWithVssDirection));
    sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
    let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
        None
    });
    assert_eq!(sup.state(), State::Ended(End::EndOfCrack));
    // The first targets close the 15 mm; after 100 mm the tool is on the crack.
    let tail = &log.following_error[10..];
    assert!(tail.iter().all(|&e| e < 0.5), "{tail:?}");
    assert!(log.targets.iter().all(|p| p.heading_rad == 0.0));
}

#[test]
fn mode_2_from_a_taught_start_follows_and_says_no_crack_when_it_runs_out() {
    let world = World {
        crack: std::vec![Point::new(-100.0, 0.0), Point::new(500.0, 0.0)],
    };
    let mut sup = Supervisor::new(cfg(Mode::Lss));
    let t = sup.teach(&Pose::new(0.0, 3.0, 0.0));
    assert_eq!((t.to, t.reason), (State::Following, Reason::Taught));
    let log = run(&mut sup, &world, Pose::new(0.0, 3.0, 0.0), 3000, |_, _| {
        None
    });
    // No path end is known: at the crack's end it searches, finds nothing and ends.
    assert_eq!(sup.state(), State::Ended(End::NoCrack));
    assert_eq!(log.kinds(), [SignalKind::BeginSearch, SignalKind::NoCrack]);
    assert!(log.targets.iter().filter(|p| p.x_mm < 400.0).count() > 20);
    let tail = &log.following_error[6..log.following_error.len() - 8];
    assert!(tail.iter().all(|&e| e < 0.5), "{tail:?}");
}

#[test]
fn mode_2_with_an_icu_path_signals_end_crack_at_its_end() {
    let world = World::line(0.0);
    let mut sup = Supervisor::new(cfg(Mode::Lss));
    sup.path_received(&path_along(0.0, 0.0, 600.0)).unwrap();
    let log = run(&mut sup, &world, Pose::new(0.0, 20.0, 0.0), 3000, |_, _| {
        None
    });
    assert_eq!(sup.state(), State::Ended(End::EndOfCrack));
    assert_eq!(log.kinds(), [SignalKind::EndCrack]);
    assert!((log.targets.last().unwrap().x_mm - 600.0).abs() < 20.0);
}

/// The sensed pose's frame is kept a heading (issue #15), and a new heading is a new frame:
/// every heading asked in turn — repeated, alternated, ±0 — gets [`Pose::frame`]'s bits.
#[test]
fn the_kept_task_frame_is_the_frame_of_the_heading_asked() {
    let mut sup = Supervisor::new(SupervisorConfig::default());
    for h in [0.3, 0.3, -1.2, 0.3, 0.0, -0.0, 2.9, 2.9, -3.1, 0.3] {
        let pose = Pose::new(10.0, -5.0, h);
        let (t, n) = sup.frame_at(&pose);
        let (t0, n0) = pose.frame();
        for (a, b) in [(t.x, t0.x), (t.y, t0.y), (n.x, n0.x), (n.y, n0.y)] {
            assert_eq!(a.to_bits(), b.to_bits(), "heading {h}");
        }
    }
}

#[test]
fn the_supervisor_is_small_and_fixed_size() {
    assert!(
        core::mem::size_of::<Supervisor>() < 4096,
        "{}",
        core::mem::size_of::<Supervisor>()
    );
}

#[test]
fn past_the_paths_end_the_lss_follows_on_until_the_crack_ends() {
    // The VSS missed the last 300 mm of the crack: the path ends at x = 700.
    let world = World {
        crack: std::vec![Point::new(-200.0, 0.0), Point::new(1000.0, 0.0)],
    };
    for mode in [Mode::PathVerified, Mode::LssWithVssDirection] {
        let mut sup = Supervisor::new(cfg(mode));
        sup.path_received(&path_along(0.0, 0.0, 700.0)).unwrap();
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
            None
        });
        assert_eq!(sup.state(), State::Ended(End::EndOfCrack), "{mode:?}");
        let last = log.targets.last().unwrap();
        // The crack ends under the scan line at x = 1000: the tool gets within a
        // lookahead and a coast of it, and the ICU hears end_crack.
        assert!(last.x_mm > 1000.0 - 50.0 - 60.0, "{mode:?}: {last:?}");
        assert_eq!(log.kinds(), [SignalKind::EndCrack]);
        assert!(log.following_error.iter().all(|&e| e < 1.0), "{mode:?}");
    }
}

#[test]
fn at_the_paths_end_the_tool_goes_on_to_where_the_crack_ended() {
    // The VOC error along the crack puts the path's end 20 mm short of the crack's: by then
    // the scan line is past the crack's end, and the tool finishes between the last crack
    // point seen and the first empty scan — within half a scan's spacing (a 14 mm step
    // here) of the end, not at the path's end or the last point seen.
    for end in [1000.0, 1004.0, 1009.0] {
        let world = World {
            crack: std::vec![Point::new(-200.0, 0.0), Point::new(end, 0.0)],
        };
        let mut sup = Supervisor::new(cfg(Mode::LssWithVssDirection));
        sup.path_received(&path_along(0.0, 0.0, end - 20.0))
            .unwrap();
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
            None
        });
        assert_eq!(sup.state(), State::Ended(End::EndOfCrack));
        let last = log.targets.last().unwrap();
        assert!(
            (last.x_mm - end).abs() <= 7.0 + 1e-9,
            "crack end {end}: {last:?}"
        );
    }
}

#[test]
fn a_sharp_turn_is_found_again_by_the_corner_sweep() {
    // 70° left at x = 400: the crack leaves the field of view sideways.
    let a = 70f64.to_radians();
    let corner = Point::new(400.0, 0.0);
    let world = World {
        crack: std::vec![
            Point::new(-200.0, 0.0),
            corner,
            corner + Point::new(a.cos(), a.sin()) * 400.0
        ],
    };
    let mut sup = Supervisor::new(cfg(Mode::Lss));
    sup.teach(&Pose::new(0.0, 0.0, 0.0));
    let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
        None
    });
    // One search at the corner, which finds it; one where the branch ends (Mode 2 from a
    // taught start knows no end), which does not.
    assert_eq!(sup.searches, 2);
    assert_eq!(
        log.reasons()
            .iter()
            .filter(|r| **r == Reason::Found)
            .count(),
        1
    );
    assert_eq!(sup.state(), State::Ended(End::NoCrack));
    // The sweep found it (no lateral step was needed) and the tool followed the new branch.
    let turned = log.targets.iter().filter(|p| p.y_mm > 200.0).count();
    assert!(turned > 5, "{:?}", log.reasons());
    let lateral = log
        .steps
        .iter()
        .filter(|(_, s)| {
            matches!(s.command, Command::Move(p)
                if s.detail == Detail::Searching && (p.position() - corner).norm() > 60.0
                    && p.y_mm < 300.0)
        })
        .count();
    assert_eq!(lateral, 0);
}

/// The plausibility gate (issue #11): one reading in ten is a noise byte that got past the
/// link, 30 mm off the crack — farther than a 63° turn could move the crack in one 7 mm
/// step (6 + 2 × 7 = 20 mm). Each is turned away (the supervisor waits a cycle) and the
/// tool stays on the crack; without the gate the same readings pull it off.
#[test]
fn readings_where_the_crack_cannot_be_are_turned_away() {
    let world = World {
        crack: std::vec![Point::new(-100.0, 0.0), Point::new(2000.0, 0.0)],
    };
    let noisy = |k: usize, r: Option<f64>| if k % 10 == 5 { Some(30.0) } else { r };
    let follow = |gate: f64| {
        let mut c = cfg(Mode::Lss);
        c.tracker.step_mm = 7.0;
        let mut sup = Supervisor::new(SupervisorConfig {
            plausible_jump_mm: gate,
            ..c
        });
        sup.teach(&Pose::new(0.0, 0.0, 0.0));
        let log = run_reading(
            &mut sup,
            &world,
            Pose::new(0.0, 0.0, 0.0),
            200,
            |_, _| None,
            noisy,
        );
        let worst = log.following_error.iter().copied().fold(0.0, f64::max);
        (sup.implausible, worst, log)
    };
    let (turned_away, worst, log) = follow(6.0);
    assert_eq!(turned_away, 20);
    assert!(worst < 0.5, "{worst}");
    assert!(
        log.steps
            .iter()
            .any(|(_, s)| s.detail == Detail::Implausible)
    );
    let (_, worst_ungated, _) = follow(f64::INFINITY);
    assert!(worst_ungated > 2.0, "{worst_ungated}");
}

/// The gate lets real turns through: cracks that turn 45° and 60° at a corner are followed
/// around it, the turn costing at most a reading or two (each a candidate the next one
/// confirms), and the tool back on the crack after it.
#[test]
fn the_gate_lets_sharp_turns_through() {
    for turn_deg in [45.0f64, 60.0] {
        let t = turn_deg.to_radians();
        let corner = Point::new(300.0, 0.0);
        let world = World {
            crack: std::vec![
                Point::new(-100.0, 0.0),
                corner,
                corner + Point::new(libm::cos(t), libm::sin(t)) * 600.0,
            ],
        };
        let mut sup = Supervisor::new(cfg(Mode::Lss));
        sup.teach(&Pose::new(0.0, 0.0, 0.0));
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 150, |_, _| None);
        assert!(sup.implausible <= 2, "{turn_deg}°: {}", sup.implausible);
        assert!(
            log.targets.iter().any(|p| p.y_mm > 200.0),
            "{turn_deg}°: round the corner"
        );
        let after: Vec<f64> = log
            .targets
            .iter()
            .filter(|p| p.y_mm > 100.0 && p.y_mm < 300.0)
            .map(|p| world.distance(p.position()))
            .collect();
        assert!(
            after.len() > 5 && after.iter().all(|&e| e < 0.5),
            "{turn_deg}°: {after:?}"
        );
    }
}

/// Three readings in a row where the crack cannot be, none confirming the one before, are
/// no crack: the tracker's gap logic takes over, rather than the supervisor waiting for
/// ever. (Two alike in a row confirm each other: a crack that jumped, taken.)
#[test]
fn three_implausible_readings_in_a_row_are_a_gap() {
    let world = World::line(0.0);
    let mut c = cfg(Mode::Lss);
    c.tracker.step_mm = 7.0;
    let mut sup = Supervisor::new(c);
    sup.teach(&Pose::new(0.0, 0.0, 0.0));
    let jump = |k: usize, r: Option<f64>| match k {
        20 | 22 => Some(-30.0),
        21 => Some(30.0),
        _ => r,
    };
    let log = run_reading(
        &mut sup,
        &world,
        Pose::new(0.0, 0.0, 0.0),
        40,
        |_, _| None,
        jump,
    );
    let details: Vec<Detail> = log.steps[19..24].iter().map(|(_, s)| s.detail).collect();
    assert_eq!(
        details,
        [
            Detail::Following,
            Detail::Implausible,
            Detail::Implausible,
            Detail::Implausible,
            Detail::Following
        ],
        "{details:?}"
    );
    assert!(
        matches!(log.steps[22].1.command, Command::Move(_)),
        "the third: a gap step"
    );
    assert!(log.following_error.iter().all(|&e| e < 0.5));
}

/// Waypoints every 10 mm along a polyline, headed along it (a VSS path that saw the crack
/// as it is).
fn path_on(crack: &[Point]) -> Vec<Waypoint> {
    let mut out = Vec::new();
    for w in crack.windows(2) {
        let d = w[1] - w[0];
        let n = (d.norm() / 10.0).ceil() as usize;
        for k in 0..n {
            let p = w[0] + d * (k as f64 / n as f64);
            out.push(Waypoint {
                x_mm: p.x,
                y_mm: p.y,
                heading_rad: libm::atan2(d.y, d.x),
            });
        }
    }
    let (a, b) = (crack[crack.len() - 2], crack[crack.len() - 1]);
    out.push(Waypoint {
        x_mm: b.x,
        y_mm: b.y,
        heading_rad: libm::atan2(b.y - a.y, b.x - a.x),
    });
    out
}

/// Near the path's end a crack that turns out of view is not looked for from the corner —
/// the rest of it lies inside the circle the sweep's scan line draws round the corner, a
/// lookahead out, and is never seen — the walk goes on along the path, which saw the turn,
/// to its end. Here the crack turns 60° 30 mm before its end; Modes 1 and 3 finish within
/// a few mm of that end, with no search.
#[test]
fn near_the_paths_end_a_crack_that_turns_out_of_view_is_finished_along_the_path() {
    let t = 60f64.to_radians();
    let corner = Point::new(560.0, 0.0);
    let end = corner + Point::new(libm::cos(t), libm::sin(t)) * 30.0;
    let world = World {
        crack: std::vec![Point::new(-200.0, 0.0), corner, end],
    };
    for coast in [40.0, 60.0] {
        for mode in [Mode::PathVerified, Mode::LssWithVssDirection] {
            let mut c = cfg(mode);
            c.tracker.max_coast_mm = coast;
            let mut sup = Supervisor::new(c);
            sup.path_received(&path_on(&[Point::new(0.0, 0.0), corner, end]))
                .unwrap();
            let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
                None
            });
            assert_eq!(sup.state(), State::Ended(End::EndOfCrack), "{mode:?}");
            assert_eq!(sup.searches, 0, "{mode:?}: {:?}", log.reasons());
            let last = log.targets.last().unwrap().position();
            assert!(
                (last - end).norm() < 5.0,
                "{mode:?}, coast {coast}: {last:?} against {end:?}"
            );
        }
    }
}

/// Past the path's end the LSS alone shows where the crack ends, and the tool goes on to
/// it — halfway between the last crack point seen and the first empty scan — whatever the
/// coast: a coast shorter than the lookahead used to leave it short by the difference.
#[test]
fn past_the_paths_end_the_tool_finishes_at_the_cracks_end_whatever_the_coast() {
    let world = World {
        crack: std::vec![Point::new(-200.0, 0.0), Point::new(1000.0, 0.0)],
    };
    for coast in [30.0, 60.0] {
        for mode in [Mode::PathVerified, Mode::LssWithVssDirection] {
            let mut c = cfg(mode);
            c.tracker.max_coast_mm = coast;
            let mut sup = Supervisor::new(c);
            sup.path_received(&path_along(0.0, 0.0, 700.0)).unwrap();
            let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 3000, |_, _| {
                None
            });
            assert_eq!(sup.state(), State::Ended(End::EndOfCrack), "{mode:?}");
            let last = log.targets.last().unwrap();
            // Scans 14 mm apart: the end is known to 7 mm.
            assert!(
                last.x_mm > 1000.0 - 8.0 && last.x_mm < 1000.0 + 15.0,
                "{mode:?}, coast {coast}: {last:?}"
            );
        }
    }
}

/// The coast in two stages (`coast_after_sweep_mm`): a 40 mm coast, the corner sweep, then
/// 30 mm more along the crack's line. A straight crack with a 62 mm gap is lost; the sweep
/// from the last crack point sees 50 mm ahead — still inside the gap — and finds nothing;
/// the second stage carries the scan line past the gap and the crack is followed to its
/// end. With the first stage alone the lateral search finds nothing and the job ends
/// there, 300 mm short.
#[test]
fn a_coast_in_two_stages_crosses_a_gap_longer_than_the_first() {
    let world = World {
        crack: std::vec![
            Point::new(-200.0, 0.0),
            Point::new(300.0, 0.0),
            Point::new(f64::NAN, f64::NAN),
            Point::new(362.0, 0.0),
            Point::new(700.0, 0.0),
        ],
    };
    let follow = |after: f64| {
        let mut c = cfg(Mode::Lss);
        c.tracker.max_coast_mm = 40.0;
        c.coast_after_sweep_mm = after;
        let mut sup = Supervisor::new(c);
        sup.teach(&Pose::new(0.0, 0.0, 0.0));
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 400, |_, _| None);
        let furthest = log.targets.iter().map(|p| p.x_mm).fold(0.0, f64::max);
        (sup.searches, furthest, log)
    };
    let (_, furthest, log) = follow(30.0);
    // Across the gap after one sweep (the second stage is no search), on to the end.
    assert_eq!(
        log.reasons()[..2],
        [Reason::CrackLost, Reason::NoTurnAtCorner],
        "{:?}",
        log.reasons()
    );
    assert!(furthest > 650.0, "{furthest}: {:?}", log.reasons());
    let (_, furthest_one_stage, _) = follow(0.0);
    assert!(furthest_one_stage < 400.0, "{furthest_one_stage}");
}

/// The centring moves from where the profile that found the crack was taken. A lateral
/// search issues its next step each profile, so the reading that finds the crack was taken
/// a step before the last target: centred from the target, the move overshot by that step
/// and took a second one (`rough-voc` Mode 3 seed 1: 10 mm over, two centring moves).
#[test]
fn a_crack_found_on_the_move_is_centred_from_where_it_was_seen() {
    let world = World::line(60.0);
    let mut sup = Supervisor::new(cfg(Mode::LssWithVssDirection));
    sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
    let lookahead = sup.config().tracker.lookahead_mm;
    let start = Pose::new(0.0, 0.0, 0.0);
    // Each profile is taken where the robot was a cycle ago (the LSS's latency).
    let (mut sensed, mut from) = (start, start);
    let mut centring_moves = Vec::new();
    let mut found_at = None;
    for _ in 0..200 {
        let c = Cycle {
            sensed_at: sensed,
            offset_mm: world.read(&sensed, lookahead),
            from,
            pose: from,
            moves_pending: 0,
        };
        let s = sup.step(&c);
        if s.transition.is_some_and(|t| t.reason == Reason::Found) {
            found_at = Some((sensed, from));
        }
        sensed = from;
        if let Command::Move(p) = s.command {
            if s.detail == Detail::Centring {
                centring_moves.push(p);
            }
            from = p;
        }
        if sup.following() {
            break;
        }
    }
    let (seen, target) = found_at.expect("the search found the crack");
    // The search had gone on a step past where the crack came into view.
    assert!(target.y_mm > seen.y_mm + 5.0, "{seen:?} {target:?}");
    // One move, onto the crack (the scan line's centre on it), then following.
    assert_eq!(centring_moves.len(), 1, "{centring_moves:?}");
    assert!(
        (centring_moves[0].y_mm - 60.0).abs() < 1e-6,
        "{centring_moves:?}"
    );
    assert!(sup.following(), "{:?}", sup.state());
}

/// App. G: the first side of a search is the saturated error's sign. A kink taken fast
/// moves the crack from the centre of the view to its edge between two profiles; that
/// reading is no crack point, but the corner sweep turns toward it first — before, it
/// turned the way of the last crack point's offset (here +0), away from the crack.
#[test]
fn the_corner_sweep_turns_first_toward_the_side_a_saturated_reading_showed() {
    let a = (-60f64).to_radians();
    let world = World {
        crack: std::vec![
            Point::new(-200.0, 0.0),
            Point::new(300.0, 0.0),
            Point::new(300.0 + 400.0 * a.cos(), 400.0 * a.sin()),
        ],
    };
    let mut sup = Supervisor::new(cfg(Mode::Lss));
    sup.teach(&Pose::new(0.0, 0.0, 0.0));
    // The crack at the centre, then at the edge (−37 mm: saturated), then out of view for
    // the next few profiles (the tool has run on past the kink), then as the world has it.
    let mut edge_at = None;
    let log = run_reading(
        &mut sup,
        &world,
        Pose::new(0.0, 0.0, 0.0),
        200,
        |_, _| None,
        |k, r| match (edge_at, r) {
            (None, Some(o)) if o.abs() < 1.0 => Some(0.0),
            (None, _) => {
                edge_at = Some(k);
                Some(-37.0)
            }
            (Some(e), _) if k < e + 4 => None,
            (_, r) => r,
        },
    );
    let sweep: Vec<f64> = log
        .steps
        .iter()
        .filter_map(|(_, s)| match s.command {
            Command::Move(p) if s.detail == Detail::Searching => Some(p.heading_rad),
            _ => None,
        })
        .collect();
    assert!(sweep.len() >= 2, "{:?}", log.reasons());
    // Its first move is to the corner at the crack's heading (0), then it turns right.
    assert!(sweep[1] < sweep[0] - 1e-6, "{sweep:?}");
    assert!(
        log.reasons().contains(&Reason::Found),
        "{:?}",
        log.reasons()
    );
}

/// As [`run`], with a wrist that turns at most `deg_per_cycle` toward the commanded heading
/// each cycle (the position is reached at once): a move is pending until the heading is.
fn run_with_wrist(
    sup: &mut Supervisor,
    world: &World,
    pose: Pose,
    cycles: usize,
    deg_per_cycle: f64,
) -> Log {
    run_with_wrist_reading(sup, world, pose, cycles, deg_per_cycle, |_, _, r| r)
}

/// As [`run_with_wrist`], with each reading passed through `line(state, pose, reading)`.
fn run_with_wrist_reading(
    sup: &mut Supervisor,
    world: &World,
    mut pose: Pose,
    cycles: usize,
    deg_per_cycle: f64,
    mut line: impl FnMut(State, &Pose, Option<f64>) -> Option<f64>,
) -> Log {
    let mut log = Log::default();
    let mut target = pose;
    let lookahead = sup.config().tracker.lookahead_mm;
    let most = deg_per_cycle.to_radians();
    for _ in 0..cycles {
        let turn = crate::angle::wrap_rad(target.heading_rad - pose.heading_rad);
        pose = Pose::new(
            target.x_mm,
            target.y_mm,
            pose.heading_rad + turn.clamp(-most, most),
        );
        let pending = (turn.abs() > most) as u32;
        let c = Cycle {
            sensed_at: pose,
            offset_mm: line(sup.state(), &pose, world.read(&pose, lookahead)),
            from: target,
            pose,
            moves_pending: pending,
        };
        let s = sup.step(&c);
        if sup.following() {
            log.following_error.push(world.distance(pose.position()));
        }
        log.steps.push((sup.state(), s));
        match s.command {
            Command::Move(p) => {
                log.targets.push(p);
                target = p;
            }
            Command::Wait => {}
            Command::Hold => break,
        }
    }
    log
}

impl World {
    /// A crack along y = 0 to x = 300 that goes on at −70° beyond a 45 mm gap at the corner:
    /// going straight, the scan line never sees the piece after the gap.
    fn turning_beyond_a_gap() -> Self {
        let a = (-70f64).to_radians();
        let dir = Point::new(a.cos(), a.sin());
        let corner = Point::new(300.0, 0.0);
        Self {
            crack: std::vec![
                Point::new(-200.0, 0.0),
                corner,
                Point::new(f64::NAN, f64::NAN),
                corner + dir * 45.0,
                corner + dir * 400.0,
            ],
        }
    }
}

/// The corner sweep judges each heading by a profile taken there. With a wrist slower than a
/// sweep step a profile (300°/s against 12° in 30 ms on the 4 ms stream), a sweep that
/// stepped on every profile finished its second side before the tool had swung back from
/// the first (`rough` seed 1027 at 2 MPH): a crack that turned to that side was never
/// looked at. Here the crack goes on at −70° beyond a gap at the corner, and the sweep
/// turns left first (the last offsets were on the centre line).
#[test]
fn the_corner_sweep_waits_for_the_wrist_and_finds_a_turn_on_its_second_side() {
    let world = World::turning_beyond_a_gap();
    let mut sup = Supervisor::new(cfg(Mode::Lss));
    sup.teach(&Pose::new(0.0, 0.0, 0.0));
    let log = run_with_wrist(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 400, 5.0);
    let reasons = log.reasons();
    assert!(reasons.contains(&Reason::Found), "{reasons:?}");
    // Found by the sweep, then followed down the turned crack to its end.
    let lowest = log.targets.iter().map(|p| p.y_mm).fold(0.0, f64::min);
    assert!(lowest < -300.0, "{lowest}: {reasons:?}");
}

/// A mark seen at one heading of the sweep is not a crack: a crack leaving the corner stays
/// in view over several headings. The sweep took a texture mark 40 mm beside the crack for
/// it (`rough` seed 24) and lost the job.
#[test]
fn the_corner_sweep_takes_a_crack_seen_from_two_headings_not_a_mark_seen_from_one() {
    let world = World::turning_beyond_a_gap();
    // The sweep turns left first, where there is no crack; with `mark`, the first profile
    // it takes turned 20° or more left shows a mark 10 mm left of the scan line's centre.
    let follow = |mark: bool| {
        let mut sup = Supervisor::new(cfg(Mode::Lss));
        sup.teach(&Pose::new(0.0, 0.0, 0.0));
        let mut marked = false;
        let log = run_with_wrist_reading(
            &mut sup,
            &world,
            Pose::new(0.0, 0.0, 0.0),
            400,
            360.0,
            |state, pose, r| {
                if mark && !marked && state == State::Searching && pose.heading_rad > 0.34 {
                    marked = true;
                    return Some(10.0);
                }
                r
            },
        );
        assert_eq!(marked, mark);
        log
    };
    let clean = follow(false);
    let marked = follow(true);
    // The mark changes nothing: the same search, the same crack found and followed.
    assert_eq!(marked.reasons(), clean.reasons());
    assert_eq!(marked.targets.len(), clean.targets.len());
    let lowest = marked.targets.iter().map(|p| p.y_mm).fold(0.0, f64::min);
    assert!(lowest < -300.0, "{lowest}: {:?}", marked.reasons());
}

/// A centring that loses the crack sweeps the corner (Modes 1 and 3), but an empty sweep
/// there goes on to the lateral search: the coast on along the path is for a crack lost
/// while following, not for one the tool never got onto — walking the path, which may lie
/// beside the crack by the VSS's error, counted as following up to 80 mm off it.
#[test]
fn after_a_centring_that_lost_the_crack_an_empty_sweep_searches_sideways() {
    for mode in [Mode::PathVerified, Mode::LssWithVssDirection] {
        let world = World { crack: Vec::new() };
        let mut sup = Supervisor::new(cfg(mode));
        sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
        // The first reading at the start shows a crack 25 mm off (beyond the 20 mm the
        // job accepts: centre on it), then none: a mark, or a crack that ends there.
        let log = run_reading(
            &mut sup,
            &world,
            Pose::new(0.0, 0.0, 0.0),
            600,
            |_, _| None,
            |k, r| if k <= 2 { Some(25.0) } else { r },
        );
        let reasons = log.reasons();
        assert!(
            reasons.contains(&Reason::CentringFailed),
            "{mode:?}: {reasons:?}"
        );
        assert!(
            !reasons.contains(&Reason::NoTurnAtCorner),
            "{mode:?}: {reasons:?}"
        );
        assert_eq!(
            reasons.last(),
            Some(&Reason::SearchedBothSides),
            "{mode:?}: {reasons:?}"
        );
        assert!(log.following_error.is_empty(), "{mode:?}: followed nothing");
    }
}

/// Mode 3 follows on from a crack the corner sweep found (seen from two headings) without
/// stopping to centre: its position loop closes on the LSS. Mode 1, which walks the
/// corrected path open loop, centres first.
#[test]
fn mode_3_follows_on_from_a_crack_the_sweep_found_and_mode_1_centres_first() {
    let a = 60f64.to_radians();
    let corner = Point::new(400.0, 0.0);
    let world = World {
        crack: std::vec![
            Point::new(-200.0, 0.0),
            corner,
            corner + Point::new(a.cos(), a.sin()) * 400.0
        ],
    };
    for (mode, after) in [
        (Mode::LssWithVssDirection, State::Following),
        (Mode::PathVerified, State::Centring),
    ] {
        let mut sup = Supervisor::new(cfg(mode));
        // The VSS missed the turn: its path runs straight on.
        sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 400, |_, _| None);
        let found = log
            .steps
            .iter()
            .find(|(_, s)| s.transition.is_some_and(|t| t.reason == Reason::Found))
            .unwrap_or_else(|| panic!("{mode:?}: {:?}", log.reasons()));
        assert_eq!(found.1.transition.unwrap().to, after, "{mode:?}");
        // Found at the corner by the sweep, on the turned crack.
        let at = found.1.signal.map(|s| s.at);
        if mode == Mode::LssWithVssDirection {
            let p = at.expect("the crack's position reported");
            assert!(world.distance(p.position()) < 2.0, "{p:?}");
            assert!(p.y_mm > 20.0, "{p:?}");
        }
    }
}

/// The VSS's error can put the path's start beyond the field of view of the crack. The
/// scan line swept the road on the way there and saw it on the right: the search at the
/// start goes right first (it went left, the default side, and back: `rough-voc` Mode 3,
/// seed 1, 0.45 s).
#[test]
fn no_crack_at_the_start_is_searched_for_first_where_the_approach_saw_it() {
    let world = World::line(-50.0);
    let first_search_y = |approach_reads: bool| {
        let mut sup = Supervisor::new(cfg(Mode::LssWithVssDirection));
        sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
        let lookahead = sup.config().tracker.lookahead_mm;
        let home = Pose::new(-150.0, -40.0, 0.0);
        let mut c = Cycle {
            sensed_at: home,
            offset_mm: None,
            from: home,
            pose: home,
            moves_pending: 0,
        };
        let Command::Move(start) = sup.step(&c).command else {
            panic!("no move to the start")
        };
        // On the way: a profile taken between home and the start.
        let between = Pose::new(-75.0, -20.0, 0.0);
        c = Cycle {
            sensed_at: between,
            offset_mm: world.read(&between, lookahead).filter(|_| approach_reads),
            from: start,
            pose: between,
            moves_pending: 1,
        };
        assert!(approach_reads == c.offset_mm.is_some(), "{c:?}");
        sup.step(&c);
        // At the start the crack is 50 mm off: out of view.
        c = Cycle {
            sensed_at: start,
            offset_mm: world.read(&start, lookahead),
            from: start,
            pose: start,
            moves_pending: 0,
        };
        assert_eq!(c.offset_mm, None);
        for _ in 0..10 {
            let s = sup.step(&c);
            if let Command::Move(p) = s.command {
                assert_eq!(sup.state(), State::Searching);
                return p.y_mm;
            }
        }
        panic!("no search: {:?}", sup.state())
    };
    assert!(first_search_y(true) < 0.0);
    // Nothing seen on the way: the default side, the left.
    assert!(first_search_y(false) > 0.0);
}

/// Mode 3's heading leans by the trend of the crack's remembered deviation from the path
/// (`trend_span_mm`): a crack that diverges from the ICU's straight path at 1 in 5 (the VOC's
/// drift) is headed along at atan(0.2) = 11.3° once the memory spans the trend's arc; with
/// the lean off, along the path's 0°.
#[test]
fn mode_3_leans_by_the_deviations_trend() {
    let heading_far_on = |span: f64| {
        let world = World {
            crack: std::vec![Point::new(-200.0, -40.0), Point::new(1200.0, 240.0)],
        };
        let mut sup = Supervisor::new(SupervisorConfig {
            trend_span_mm: span,
            ..cfg(Mode::LssWithVssDirection)
        });
        sup.path_received(&path_along(0.0, 0.0, 1000.0)).unwrap();
        let log = run(&mut sup, &world, Pose::new(0.0, 0.0, 0.0), 400, |_, _| None);
        let far: Vec<f64> = log
            .steps
            .iter()
            .filter_map(|(_, s)| match (s.command, s.detail) {
                (Command::Move(p), Detail::Following) if p.x_mm > 300.0 && p.x_mm < 600.0 => {
                    Some(p.heading_rad.to_degrees())
                }
                _ => None,
            })
            .collect();
        assert!(far.len() > 10, "{:?}", log.reasons());
        far.iter().sum::<f64>() / far.len() as f64
    };
    let leaning = heading_far_on(SupervisorConfig::default().trend_span_mm);
    assert!(
        (leaning - 0.2f64.atan().to_degrees()).abs() < 1.0,
        "{leaning}"
    );
    assert!(heading_far_on(0.0).abs() < 1e-6);
}
