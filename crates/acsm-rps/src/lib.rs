//! # acsm-rps — the deployable controller program of the ACSM Robot Positioning System
//!
//! What runs on the robot's side (§4.8.8, App. G `acsm_main`): the supervisor of
//! [`acsm_core::supervisor`] in Mode 1, 2 or 3 against real ports — the ICU's path downloads
//! in, the LSS handshake for every reading, moves out to the robot, status frames back to the
//! ICU ([`follow`]). Its own configuration ([`config::RpsConfig`]), the robot seam
//! ([`follow::MotionInterface`]) and the mapping from the supervisor's signals to the wire's
//! status codes ([`signals`]) live here, written once.
//!
//! It may import the core and the protocols (`acsm-core`, `acsm-karel`), never the
//! simulator, the sensor emulator, the log writer or a CLI crate.

//!
//! Without its `std` feature it is what a board needs of it: [`signals`], [`workspace`] and
//! [`defaults`]
//! (no_std with `alloc`), which `firmware/src/bin/controller.rs` runs the same loop with.
#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

#[cfg(feature = "std")]
pub mod config;
pub mod controller;
pub mod defaults;
#[cfg(feature = "std")]
pub mod follow;
pub mod signals;
pub mod workspace;

#[cfg(feature = "std")]
pub use config::RpsConfig;
