//! `acsm icu`: the ICU end. Sends a path (the crack's vertices as the VSS would plan them,
//! at most 99 points) and prints and logs the status stream until the RPS reports the end
//! of the crack, no crack, or an error.

use super::{open_polled, poll};
use acsm_karel::icu::{
    MAX_POINTS, PATH_ACK, PathPoint, StatusDecoder, StatusEvent, StatusFrame, StatusKind,
    encode_path,
};
use acsm_karel::transport::{TransportError, write_all};
use acsm_lss::Crack;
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

/// The crack as a path download: its start, then points along it every `crack/98` of its
/// length, with the direction of the crack at each.
pub fn path_for(crack: &Crack) -> Vec<PathPoint> {
    let n = MAX_POINTS.min(crack.segments.len() + 1).max(2);
    (0..n)
        .map(|k| {
            let (p, h) = crack.at(crack.length_mm() * k as f64 / (n - 1) as f64);
            PathPoint {
                x_mm: p.x.round() as i32,
                y_mm: p.y.round() as i32,
                phi_deg: h.to_degrees().round() as i32,
            }
        })
        .collect()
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
            for e in dec.feed(bytes) {
                if let StatusEvent::Frame(f) = e {
                    on_frame(&f);
                    match f.kind {
                        StatusKind::EndCrack | StatusKind::NoCrack | StatusKind::KarelError(_) => {
                            return Ok(f.kind);
                        }
                        _ => {}
                    }
                }
            }
        }
        if t0.elapsed() > timeout {
            return Err(IcuError::Timeout(timeout));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}
