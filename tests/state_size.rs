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

/// The supervisor (issue #5) holds its tracker, the ICU's path (99 waypoints in f32), the
/// search and Mode 3's memory: with the filter and the slide solver, the whole controller.
#[test]
fn the_whole_controller_with_its_supervisor_fits_in_four_kib() {
    let sup = std::mem::size_of::<acsm_core::supervisor::Supervisor>();
    let rest = std::mem::size_of::<acsm_core::filter::Sos>()
        + std::mem::size_of::<SosState>()
        + std::mem::size_of::<SlideSolver>();
    eprintln!(
        "Supervisor {sup} bytes, with filter and slide solver {} bytes",
        sup + rest
    );
    assert!(sup + rest < 4096, "{}", sup + rest);
}
