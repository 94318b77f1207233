//! # acsm-sim — the ACSM simulator and test rig
//!
//! `acsm sim` closes the crack-following loop of the 1992 report (Kahrl & Ravani) in
//! simulation: the emulated LSS ([`acsm_lss`]) scans a crack world across the tool's
//! heading, the LSS pipeline detects and filters, a controller program (the report's
//! `lssint`, App. D, or the App. G supervisor over our path-memory tracker) computes
//! point-to-point targets, and the [`plant::KarelPlant`] executes them with the GMF KAREL
//! controller's semantics (§4.5, §4.7.1) through the slide solver of App. F. Metrics use the
//! true distance from the tool to the crack centreline at every plant step.
//!
//! * [`sim`] — the closed loop; [`plant`] — the KAREL plant; [`icu_link`] — the ICU end in
//!   simulated time; [`scenario`] — the built-in cracks; [`vss`] — the VSS/VOC emulation;
//! * [`config`] — the whole configuration, composed of the crates' own sections;
//! * [`sweep`] — many seeds on threads (the CLI and Python share it);
//! * [`compare`] — the report's three-sensor comparison (§5.1);
//! * [`log`] — the MCAP recorder and reader; [`plot`] — SVG figures;
//! * [`rig`] and [`lss_serve`] — the simulation behind real serial ports.
//!
//! It may import every crate below it (core, protocols, sensor emulator, controller, ICU);
//! nothing deployable imports it.

pub mod camera;
pub mod compare;
pub mod config;
pub mod icu_link;
pub mod identify;
#[cfg(feature = "live")]
pub mod live;
pub mod log;
pub mod lss_serve;
pub mod metrics;
pub mod outcome;
pub mod plant;
pub mod plot;
pub mod rig;
pub mod scenario;
pub mod sim;
pub mod spectrum;
pub mod sweep;
pub mod voc;
pub mod vss;

pub use config::SimConfig;
pub use sim::{SimError, SimOutput, Summary, run};
