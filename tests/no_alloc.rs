#![allow(unsafe_code)] // a counting allocator needs `unsafe impl GlobalAlloc`
//! The control cycle allocates nothing (issue #2): a counting global allocator watches
//! detect → filter → tracker → slide/IK over many cycles, and the supervisor's cycle in
//! each mode (issue #5). Only allocations on the test's own thread count: the test
//! harness's threads may allocate meanwhile.

use acsm_core::detector::{DetectorConfig, detect};
use acsm_core::filter::{LowpassSpec, SosState, design};
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{Scara, SlideLimits, SlideSolver};
use acsm_core::law::{PathTracker, TrackerConfig};
use acsm_core::path::Waypoint;
use acsm_core::supervisor::{Command, Cycle, Mode, State, Supervisor, SupervisorConfig};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Const-initialised, no destructor: reading it inside the allocator allocates nothing.
    static WATCHED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if WATCHED.with(|w| w.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn control_cycle_allocates_nothing() {
    let prof: Vec<f32> = (0..512)
        .map(|i| {
            if (240..280).contains(&i) {
                -5.0
            } else {
                ((i * 37) % 11) as f32 * 0.02
            }
        })
        .collect();
    let det = DetectorConfig::default();
    let sos = design(&LowpassSpec::default()).unwrap();
    let mut st = SosState::new();
    let mut tr = PathTracker::new(TrackerConfig::default(), &Pose::new(0.0, 0.0, 0.0));
    let mut slide = SlideSolver::new(Scara::default(), SlideLimits::default());
    slide.start(0.0, 0.0, 0.0).unwrap();
    let mut pose = Pose::new(0.0, 0.0, 0.0);
    let path: Vec<Waypoint> = (0..40)
        .map(|k| Waypoint {
            x_mm: 25.0 * k as f64,
            y_mm: 0.0,
            heading_rad: 0.0,
        })
        .collect();
    let mut sups: Vec<Supervisor> = [Mode::PathVerified, Mode::Lss, Mode::LssWithVssDirection]
        .into_iter()
        .map(|mode| {
            let mut s = Supervisor::new(SupervisorConfig {
                mode,
                ..SupervisorConfig::default()
            });
            s.path_received(&path).unwrap();
            s
        })
        .collect();
    let mut froms = [Pose::new(0.0, 0.0, 0.0); 3];
    WATCHED.with(|w| w.set(true));
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..1000 {
        for (sup, from) in sups.iter_mut().zip(froms.iter_mut()) {
            let c = Cycle {
                sensed_at: *from,
                offset_mm: Some(1.0),
                from: *from,
                pose: *from,
                moves_pending: 0,
            };
            if let Command::Move(p) = sup.step(&c).command {
                *from = p;
            }
            if from.x_mm > 900.0 {
                // A new job on the same path: a fresh supervisor (no allocation either; the
                // tool cannot jump back within one job — the slide keeps its way).
                let mode = sup.mode();
                *sup = Supervisor::new(SupervisorConfig {
                    mode,
                    ..SupervisorConfig::default()
                });
                sup.path_received(&path).unwrap();
                *from = Pose::new(0.0, 0.0, 0.0);
            }
        }
        let d = detect(&det, &prof, 75.0 / 511.0).unwrap();
        let o = d.crack().map(|c| sos.process(&mut st, c.offset_mm));
        let s = tr.step(&pose, o, &pose);
        pose = s.target;
        if pose.x_mm > 400.0 {
            pose.x_mm = 0.0;
            slide.start(0.0, 0.0, 0.0).unwrap();
        }
        let _ = slide.step(pose.x_mm, pose.y_mm, pose.heading_rad);
    }
    let allocated = ALLOCATIONS.load(Ordering::SeqCst) - before;
    WATCHED.with(|w| w.set(false));
    assert_eq!(allocated, 0);
    // The supervisors really ran: each went through its states and moved.
    assert!(froms.iter().all(|p| p.x_mm > 0.0 || p.y_mm != 0.0));
    assert!(sups.iter().all(|s| s.state() != State::AwaitingPath));
}
