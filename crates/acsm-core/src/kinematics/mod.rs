//! The GMF A-510 SCARA on its linear slide (§2.2, App. E, F, H).

pub mod scara;
pub mod slide;

pub use scara::{ArmConfig, Joints, Scara, ScaraLimits, KinematicsError};
pub use slide::{SlideSolver, SlideLimits, SlideError, SlideMove};
