#![allow(unsafe_code)] // a counting allocator needs `unsafe impl GlobalAlloc`
//! The control cycle allocates nothing (issue #2): a counting global allocator watches
//! detect → filter → tracker → slide/IK over many cycles.

use acsm_core::detector::{DetectorConfig, detect};
use acsm_core::filter::{LowpassSpec, SosState, design};
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{Scara, SlideLimits, SlideSolver};
use acsm_core::law::{PathTracker, TrackerConfig};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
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
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..1000 {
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
    assert_eq!(ALLOCATIONS.load(Ordering::SeqCst) - before, 0);
}
