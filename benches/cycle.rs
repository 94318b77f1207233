//! Latency of one control cycle and its stages (issue #2). `full`: a 512-point profile →
//! detect → filter → tracker law → slide/IK; `profile_floor`: one pass that only reads the
//! same profile (the memory floor).

use acsm_core::detector::{DetectorConfig, Method, Scratch, detect_with};
use acsm_core::filter::{LowpassSpec, SosState, design};
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{Scara, SlideLimits, SlideSolver};
use acsm_core::law::{PathTracker, ReportGains, ReportLaw, TrackerConfig};
use acsm_core::path::Waypoint;
use acsm_core::supervisor::{Command, Cycle, Mode, Supervisor, SupervisorConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// A representative LSS profile: the emulator's scan of a 6 mm, 10 mm deep crack 7 mm left
/// of centre on the default pavement (0.3 mm RMS texture, 2 mm correlation, 0.05 mm noise,
/// 2% dropouts), tilted by the emulator's texture field.
fn profile() -> Vec<f32> {
    use acsm_core::geometry::Point;
    let crack = acsm_lss::Crack::from_vertices(
        &[Point::new(-100.0, 7.0), Point::new(500.0, 7.0)],
        6.0,
        10.0,
    );
    let mut lss = acsm_lss::LssEmulator::new(
        acsm_lss::ScanConfig {
            lookahead_mm: 0.0,
            ..Default::default()
        },
        3,
    );
    let mut h = vec![0f32; 512];
    lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut h);
    h
}

/// A harder profile for the edge walk: white noise (every step is a candidate edge).
fn white_profile() -> Vec<f32> {
    let mut state = 0x1234_5678u64;
    (0..512)
        .map(|i| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = ((state >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 0.3;
            let x = (i as f32 - 255.5) * (75.0 / 511.0);
            noise + 0.01 * x - if (x - 7.0).abs() < 3.0 { 6.0 } else { 0.0 }
        })
        .collect()
}

/// [`white_profile`] without its crack.
fn crack_free_profile() -> Vec<f32> {
    white_profile()
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let x = (i as f32 - 255.5) * (75.0 / 511.0);
            if (x - 7.0).abs() < 3.0 { v + 6.0 } else { v }
        })
        .collect()
}

/// A crack-free road with three runs of 4 dropped points whose neighbours differ by 1 mm
/// (as a wall's shadow's do): the detector's second look.
fn shadowed_profile() -> Vec<f32> {
    let mut h = crack_free_profile();
    for at in [100, 250, 400] {
        h[at..at + 4].fill(f32::NAN);
        h[at + 4] += 1.0;
    }
    h
}

fn benches(c: &mut Criterion) {
    let prof = profile();
    let spacing = 75.0 / 511.0;
    let det = DetectorConfig::default();
    let sos = design(&LowpassSpec::default()).unwrap();
    let mut g = c.benchmark_group("stage");
    // The detector in working arrays kept from call to call, as the LSS pipeline runs it.
    let mut scratch = Scratch::new();
    g.bench_function("detect", |b| {
        b.iter(|| detect_with(&mut scratch, &det, black_box(&prof), spacing))
    });
    let white = white_profile();
    g.bench_function("detect_white_noise", |b| {
        b.iter(|| detect_with(&mut scratch, &det, black_box(&white), spacing))
    });
    // The detector's worst case but for the second opinion: nothing found, and runs of
    // dropped points that may be shadows, so the profile is looked at twice (session 28).
    let shadowed = shadowed_profile();
    assert!(
        detect_with(&mut scratch, &det, &shadowed, spacing)
            .unwrap()
            .crack()
            .is_none()
    );
    g.bench_function("detect_shadows_no_crack", |b| {
        b.iter(|| detect_with(&mut scratch, &det, black_box(&shadowed), spacing))
    });
    // The same road with nothing dropped: one look.
    let road = crack_free_profile();
    g.bench_function("detect_no_crack", |b| {
        b.iter(|| detect_with(&mut scratch, &det, black_box(&road), spacing))
    });
    // The detector it replaced (issue #16), in the same run.
    let gradient = DetectorConfig {
        method: Method::Gradient,
        ..det
    };
    g.bench_function("detect_gradient", |b| {
        b.iter(|| detect_with(&mut scratch, &gradient, black_box(&prof), spacing))
    });
    // Folded: the groove method on the means of 2 and 4 points.
    let (fold2, fold4) = (
        DetectorConfig { fold: 2, ..det },
        DetectorConfig { fold: 4, ..det },
    );
    for (name, det) in [("detect_fold2", fold2), ("detect_fold4", fold4)] {
        g.bench_function(name, |b| {
            b.iter(|| detect_with(&mut scratch, &det, black_box(&prof), spacing))
        });
    }
    let mut st = SosState::new();
    g.bench_function("filter", |b| {
        b.iter(|| sos.process(&mut st, black_box(1.0)))
    });
    let mut tr = PathTracker::new(TrackerConfig::default(), &Pose::new(0.0, 0.0, 0.0));
    let mut pose = Pose::new(0.0, 0.0, 0.0);
    g.bench_function("tracker", |b| {
        b.iter(|| {
            let s = tr.step(&pose, Some(black_box(0.5)), &pose);
            pose = Pose::new(s.target.x_mm % 500.0, s.target.y_mm, s.target.heading_rad);
        })
    });
    let mut law = ReportLaw::new(ReportGains::GMF, 0.0);
    g.bench_function("report_law", |b| {
        b.iter(|| law.step(black_box(&Pose::new(1.0, 2.0, 0.1)), Some(0.5)))
    });
    // The supervisor's step while following (issue #5): Mode 2 wraps the tracker; Modes 1
    // and 3 locate the tool on the ICU's 40-point path and walk it.
    let path: Vec<Waypoint> = (0..40)
        .map(|k| Waypoint {
            x_mm: 25.0 * k as f64,
            y_mm: 0.0,
            heading_rad: 0.0,
        })
        .collect();
    for (name, mode) in [
        ("supervisor_mode1", Mode::PathVerified),
        ("supervisor_mode2", Mode::Lss),
        ("supervisor_mode3", Mode::LssWithVssDirection),
    ] {
        let mut sup = Supervisor::new(SupervisorConfig {
            mode,
            ..SupervisorConfig::default()
        });
        sup.path_received(&path).unwrap();
        let mut from = Pose::new(0.0, 0.0, 0.0);
        g.bench_function(name, |b| {
            b.iter(|| {
                // A straight crack along y = 0, where the scan line (50 mm ahead, across
                // the heading) crosses it.
                let s = from.at(50.0, 0.0);
                let c = Cycle {
                    sensed_at: from,
                    offset_mm: Some(black_box(-s.y / from.normal().y)),
                    from,
                    pose: from,
                    moves_pending: 0,
                };
                let ended = match sup.step(&c).command {
                    Command::Move(p) => {
                        from = p;
                        false
                    }
                    Command::Wait => false,
                    Command::Hold => true,
                };
                if ended || from.x_mm > 900.0 {
                    // A new job on the same path, from its start (a fresh supervisor: within
                    // one job the slide never goes back).
                    sup = Supervisor::new(SupervisorConfig {
                        mode,
                        ..SupervisorConfig::default()
                    });
                    from = Pose::new(0.0, 0.0, 0.0);
                    sup.path_received(&path).unwrap();
                }
            })
        });
    }
    let mut slide = SlideSolver::new(Scara::default(), SlideLimits::default());
    slide.start(0.0, 0.0, 0.0).unwrap();
    g.bench_function("slide_ik", |b| {
        b.iter(|| {
            slide.start(0.0, 0.0, 0.0).unwrap();
            slide.step(black_box(10.0), 1.0, 0.05)
        })
    });
    g.finish();

    let mut g = c.benchmark_group("cycle");
    g.bench_function("profile_floor", |b| {
        b.iter(|| black_box(&prof).iter().fold(0.0f32, |a, &h| a + h))
    });
    let mut st = SosState::new();
    let mut tr = PathTracker::new(TrackerConfig::default(), &Pose::new(0.0, 0.0, 0.0));
    let mut slide = SlideSolver::new(Scara::default(), SlideLimits::default());
    // The walk below is a path the solver takes without an error (so the bench times the
    // solution, not an early return).
    slide.start(0.0, 0.0, 0.0).unwrap();
    for k in 1..40 {
        slide
            .step(14.0 * k as f64 + 14.0, 0.0, 0.0)
            .expect("a reachable walk");
    }
    slide.start(0.0, 0.0, 0.0).unwrap();
    // `full` with the groove detector, `full_gradient` with the one it replaced (issue #16),
    // `full_fold2` / `full_fold4` with the groove detector folded.
    for (name, det) in [
        ("full", det),
        ("full_gradient", gradient),
        ("full_fold2", fold2),
        ("full_fold4", fold4),
    ] {
        let mut k = 0u32;
        g.bench_function(name, |b| {
            b.iter(|| {
                let d = detect_with(&mut scratch, &det, black_box(&prof), spacing).unwrap();
                let raw = d.crack().map(|c| c.offset_mm);
                let f = raw.map(|o| sos.process(&mut st, o));
                let from = Pose::new(0.0, 0.0, 0.0);
                let s = tr.step(&from, f, &from);
                // One slide/IK step per cycle, as the controller takes them: each target 14 mm
                // on from the last along the path, which starts afresh every 40 cycles (560 mm;
                // the restart, `startslide`, is not part of a cycle and is amortised here).
                k = (k + 1) % 40;
                if k == 0 {
                    slide.start(0.0, 0.0, 0.0).unwrap();
                }
                let x = 14.0 * k as f64 + s.target.x_mm;
                black_box(slide.step(x, s.target.y_mm, s.target.heading_rad))
            })
        });
    }
    g.finish();
}

criterion_group!(cycle, benches);
criterion_main!(cycle);
