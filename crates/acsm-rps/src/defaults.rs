//! `acsm follow`'s defaults as plain values, for a controller with no configuration file (a
//! board: `firmware/src/bin/controller.rs`). [`crate::config::RpsConfig::default`] gives the
//! same (a test holds them equal); with `std` the file's values override them.

use acsm_core::law::tracker::TrackerConfig;
use acsm_core::supervisor::{Mode, SupervisorConfig};
use acsm_karel::lss::LinkTiming;
use core::time::Duration;

/// The MVS-30's field of view along its scan line (mm, §3.2).
pub const FOV_MM: f64 = 75.0;
/// With no valid path from the ICU within this long, the controller stops.
pub const PATH_TIMEOUT: Duration = Duration::from_secs(30);

/// The supervisor in `mode` with the controller's defaults: the core's, but the LSS
/// saturating 1 mm inside its half view (the mount's, not the core's round 36 mm).
pub fn supervisor(mode: Mode) -> SupervisorConfig {
    let d = SupervisorConfig::default();
    SupervisorConfig {
        mode,
        tracker: TrackerConfig {
            saturation_mm: FOV_MM / 2.0 - 1.0,
            ..d.tracker
        },
        ..d
    }
}

/// The LSS link's timing: a 100 ms timeout, three of them silence, 100 ms quiet after a
/// byte out of turn, 3 ms guard (`[link]`).
pub fn link_timing() -> LinkTiming {
    let ms = Duration::from_millis;
    LinkTiming {
        timeout: ms(100),
        quiet: ms(100),
        guard: ms(3),
        silence: ms(300),
    }
}
