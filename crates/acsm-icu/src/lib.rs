//! # acsm-icu — the Integration and Control Unit's end of the ACSM (§4.3.3, §4.8.4, §4.8.8)
//!
//! * [`tiles`] — the VSS's output as the ICU receives it: 2 × 2 in tiles with direction
//!   numbers, placed in the robot's frame by the VOC;
//! * [`planner`] — the path planning module: isolated points, growing, thinning, the visited
//!   path, the eq 4-1 Bézier spline and the download with exact or eq 4-16 directions;
//! * [`end`] — the ICU end, sans-IO: it answers the RPS's status frames and corrects the path;
//! * [`serial`] (feature `serial`, on by default) — the ICU's program over a serial line.
//!
//! It may import the core and the protocols, never the controller program, the simulator or
//! the sensor emulator: it speaks to the RPS only in the wire's terms.

pub mod end;
pub mod planner;
#[cfg(feature = "serial")]
pub mod serial;
pub mod tiles;
