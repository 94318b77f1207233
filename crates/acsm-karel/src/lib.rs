//! # acsm-karel — the serial protocols of the ACSM RPS (App. C, D, G; SPEC §1.3, §1.7)
//!
//! Sans-IO codecs and state machines: they take bytes (and the time, as an argument) and
//! return readings, frames, bytes to send, or typed errors that say what and where; they never
//! touch a port. [`transport`] is the thin `serialport` edge. Byte formats, with examples and
//! every decision taken on the garbled listings: `docs/protocols.md`.
//!
//! * [`lss`] — the LSS offset byte in the Adept (offset binary) and GMF (signed) dialects, and
//!   the ASCII 26 request/response handshake for both ends;
//! * [`icu`] — the ICU path download (`icu_com`) and status upload (`point_send`).
//!
//! `no_std` with `alloc` (paths and text lines are heap values); the `serialport` feature (on
//! by default) adds [`transport`] and needs `std`. Without default features the crate builds
//! for `thumbv7em-none-eabihf` (CI does).
#![cfg_attr(not(any(test, feature = "std")), no_std)]

extern crate alloc;

pub mod icu;
pub mod lss;
pub mod motion;
#[cfg(feature = "serialport")]
pub mod transport;
