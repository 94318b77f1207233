//! The GMF A-510 SCARA on its linear slide (§2.2, App. E, F, H).

pub mod scara;
pub mod slide;
pub mod workspace;

pub use scara::{ArmConfig, Joints, KinematicsError, Scara, ScaraLimits};
pub use slide::{SlideError, SlideLimits, SlideMove, SlideSolver};
pub use workspace::{PathReach, PathStop, Region, UsableX, Workspace};
