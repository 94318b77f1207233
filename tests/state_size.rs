//! The controller's state is small (issue #2: goal under 4 KiB). Kept apart from
//! tests/no_alloc.rs, whose counting allocator must see no other test's allocations.

use acsm_core::filter::SosState;
use acsm_core::kinematics::SlideSolver;
use acsm_core::law::PathTracker;

/// The controller's whole per-cycle state stays under 4 KiB (issue #2); printed for the README.
#[test]
fn controller_state_fits_in_four_kib() {
    use acsm_core::law::ReportLaw;
    let sizes = [
        ("PathTracker", std::mem::size_of::<PathTracker>()),
        ("ReportLaw", std::mem::size_of::<ReportLaw>()),
        (
            "Sos + SosState",
            std::mem::size_of::<acsm_core::filter::Sos>() + std::mem::size_of::<SosState>(),
        ),
        ("SlideSolver", std::mem::size_of::<SlideSolver>()),
    ];
    let total: usize = sizes.iter().map(|s| s.1).sum();
    eprintln!("{sizes:?} total {total} bytes");
    assert!(total < 4096, "{total} bytes");
}
