//! # acsm — the ACSM Robot Positioning System: simulator, controller programs and CLI
//!
//! `acsm sim` closes the crack-following loop of the 1992 report (Kahrl & Ravani) in
//! simulation: the emulated LSS ([`acsm_lss`]) scans a crack world across the tool's
//! heading, the LSS pipeline detects and filters, a controller program (the report's
//! `lssint`, App. D, or our path-memory tracker) computes point-to-point targets, and the
//! [`plant::KarelPlant`] executes them with the GMF KAREL controller's semantics (§4.5,
//! §4.7.1) through the slide solver of App. F. Metrics use the true distance from the tool
//! to the crack centreline at every plant step.

pub mod compare;
pub mod config;
pub mod log;
pub mod planner;
pub mod plant;
pub mod plot;
pub mod scenario;
pub mod serial;
pub mod sim;
pub mod vss;

pub use config::SimConfig;
pub use sim::{SimError, SimOutput, Summary, run};
