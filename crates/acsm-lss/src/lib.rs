//! # acsm-lss — the Local Sensing System
//!
//! The laser-line sensor at the end-effector (§3.2–3.3): a [`crack::Crack`] world with
//! [`texture::Texture`] pavement, an [`emulator::LssEmulator`] that scans it along the tool's
//! scan line into height profiles, and (from acsm-core, re-exported) the
//! [`pipeline::LssPipeline`] that runs every profile
//! through the acsm-core detector, saturation (§3.3.3) and the Chebyshev filter (§3.3.2),
//! keeping the latest filtered offset for the controller. The same pipeline serves emulated
//! and recorded profiles.

pub mod crack;
pub mod emulator;
pub mod families;
/// The LSS PC's program lives in the control core (it is what a target board runs too).
pub use acsm_core::pipeline;
pub mod rng;
pub mod texture;
pub mod world;

pub use crack::{Crack, CrackFileError, CrackLoadError, Segment};
pub use emulator::{LssEmulator, ScanConfig, Section};
pub use pipeline::{LssPipeline, LssReading, PipelineConfig};
pub use texture::TextureKind;
pub use world::{Mark, MarkKind, Road};
