//! The deployable programs over serial lines (issue #4): `acsm rig` (the simulation behind
//! ports: arm, slide, crack world and LSS), `acsm follow` (the controller), `acsm icu`
//! (the ICU end) and `acsm lss-serve` (the LSS PC end alone). Byte formats: `docs/protocols.md`. The codecs are `acsm_karel`'s; these
//! loops only move bytes, keep time and decide what a fault does.

pub mod follow;
pub mod icu;
pub mod lss_serve;
pub mod rig;

use acsm_karel::transport::{self, LineSettings, TransportError};
use serialport::SerialPort;
use std::time::Duration;

/// Opens a port for a loop that polls: reads return at once (timeout 0).
pub fn open_polled(path: &str, baud: u32) -> Result<Box<dyn SerialPort>, TransportError> {
    let s = LineSettings {
        baud,
        timeout: Duration::ZERO,
        ..LineSettings::default()
    };
    transport::open(path, &s)
}

/// Reads what is waiting, without blocking: `Ok(0)` when nothing is.
pub fn poll(port: &mut dyn SerialPort, buf: &mut [u8]) -> Result<usize, TransportError> {
    transport::read_some(port, buf)
}
