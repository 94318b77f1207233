//! `acsm icu`: the ICU's program over a serial line. [`serve`] sends the planned path,
//! corrects it on `crack_pos` and answers `no_crack` (§4.8.4) through [`crate::end::Icu`];
//! [`run`] sends one fixed path (e.g. a crack's own vertices). Either way it hands every
//! status frame to the caller until the RPS reports the end of the crack, no crack, or an
//! error.

use crate::end::{Icu, IcuAction};
use acsm_core::geometry::Pose;
use acsm_core::path::Waypoint;
use acsm_karel::icu::{
    PATH_ACK, PathPoint, StatusDecoder, StatusEvent, StatusFrame, StatusKind, encode_path,
};
use acsm_karel::transport::{TransportError, open_polled, read_some as poll, write_all};
use std::time::{Duration, Instant};

#[derive(Debug, thiserror::Error)]
pub enum IcuError {
    #[error("{0}")]
    Port(#[from] TransportError),
    #[error("path: {0}")]
    Path(#[from] acsm_karel::icu::EncodeError),
    #[error("no acknowledgement of the path within {0:?}")]
    NoAck(Duration),
    #[error("no end of the crack within {0:?}")]
    Timeout(Duration),
}

pub fn run(
    port: &str,
    baud: u32,
    path: &[PathPoint],
    timeout: Duration,
    on_frame: &mut dyn FnMut(&StatusFrame),
) -> Result<StatusKind, IcuError> {
    let mut p = open_polled(port, baud)?;
    write_all(&mut *p, &encode_path(path)?)?;
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    let mut acked = false;
    let mut dec = StatusDecoder::default();
    loop {
        let n = poll(&mut *p, &mut buf)?;
        let mut bytes = &buf[..n];
        if !acked {
            if let Some(i) = bytes.iter().position(|&b| b == PATH_ACK) {
                acked = true;
                bytes = &bytes[i + 1..];
            } else if t0.elapsed() > Duration::from_secs(5) {
                return Err(IcuError::NoAck(Duration::from_secs(5)));
            }
        }
        if acked {
            let mut end = None;
            dec.feed_each(bytes, |e| {
                if let StatusEvent::Frame(f) = e
                    && end.is_none()
                {
                    on_frame(&f);
                    if let StatusKind::EndCrack | StatusKind::NoCrack | StatusKind::KarelError(_) =
                        f.kind
                    {
                        end = Some(f.kind);
                    }
                }
            });
            if let Some(kind) = end {
                return Ok(kind);
            }
        }
        if t0.elapsed() > timeout {
            return Err(IcuError::Timeout(timeout));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The path as the ICU line carries it ([`Waypoint::wire_fields`]).
pub fn to_wire(path: &[Waypoint]) -> Vec<PathPoint> {
    path.iter()
        .map(|w| {
            let (x_mm, y_mm, phi_deg) = w.wire_fields();
            PathPoint {
                x_mm,
                y_mm,
                phi_deg,
            }
        })
        .collect()
}

/// What [`serve`] did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct IcuReport {
    pub paths_sent: u32,
    pub corrections: u32,
    pub frames: u64,
    pub line_errors: u64,
}

/// The planning ICU end (§4.8.4, §4.8.8): sends the planned path, answers `crack_pos` with
/// a corrected path and `no_crack` with the path further on (or the end of the job), and
/// stops at `end_crack`, the last `no_crack`, or a KAREL error. Acknowledgements of later
/// downloads arrive between status frames; the status decoder skips them.
pub fn serve(
    port: &str,
    baud: u32,
    icu: &mut Icu,
    timeout: Duration,
    report: &mut IcuReport,
    on_frame: &mut dyn FnMut(&StatusFrame),
) -> Result<StatusKind, IcuError> {
    let mut p = open_polled(port, baud)?;
    let send = |p: &mut dyn serialport::SerialPort,
                path: &[Waypoint],
                report: &mut IcuReport|
     -> Result<(), IcuError> {
        write_all(p, &encode_path(&to_wire(path))?)?;
        report.paths_sent += 1;
        Ok(())
    };
    send(&mut *p, &icu.initial_path(), report)?;
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    let mut dec = StatusDecoder::default();
    loop {
        let n = poll(&mut *p, &mut buf)?;
        // Acknowledgements ('D') arrive between frames; the decoder skips them as it
        // resyncs on the start word (filtering the byte out would cut 0x44 out of a frame's
        // words too: a y of 68 mm is 0x0044).
        for e in dec.feed(&buf[..n]) {
            let f = match e {
                StatusEvent::Frame(f) => f,
                // An acknowledgement, or noise.
                StatusEvent::Error(_) => {
                    report.line_errors += 1;
                    continue;
                }
            };
            report.frames += 1;
            on_frame(&f);
            let at = Pose::new(f.x_mm as f64, f.y_mm as f64, (f.r_deg as f64).to_radians());
            match icu.on_status(f.kind, &at) {
                IcuAction::SendPath(path) => {
                    if f.kind == StatusKind::CrackPosition {
                        report.corrections += 1;
                    }
                    send(&mut *p, &path, report)?;
                }
                IcuAction::Finish(kind) => return Ok(kind),
                IcuAction::None => {}
            }
        }
        if t0.elapsed() > timeout {
            return Err(IcuError::Timeout(timeout));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An acknowledgement between status frames is skipped by the decoder's resync, and a
    /// frame whose words hold the acknowledgement's byte (68 = 0x44) comes through whole.
    #[test]
    fn acknowledgements_between_frames_leave_the_frames_whole() {
        let f = StatusFrame {
            kind: StatusKind::CrackPosition,
            x_mm: 68,
            y_mm: 0x4444,
            r_deg: 68,
        };
        let mut bytes = vec![PATH_ACK];
        bytes.extend_from_slice(&f.encode());
        bytes.push(PATH_ACK);
        bytes.extend_from_slice(&f.encode());
        let frames: Vec<StatusFrame> = StatusDecoder::default()
            .feed(&bytes)
            .into_iter()
            .filter_map(|e| match e {
                StatusEvent::Frame(f) => Some(f),
                StatusEvent::Error(_) => None,
            })
            .collect();
        assert_eq!(frames, [f, f]);
    }
}
