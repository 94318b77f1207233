//! `acsm lss-serve`: the LSS PC end on its own (§3.3, Fig 3.4). Each new filtered offset —
//! from live emulated profiles of a tool held over a crack, or replayed from an `acsm sim
//! --mcap` log — goes out as one byte if the controller has asked (ASCII 26); otherwise the
//! LSS goes on to the next profile.

use crate::config::SimConfig;
use acsm_core::geometry::Pose;
use acsm_karel::lss::{Dialect, LssReading, SensorLink};
use acsm_karel::transport::{TransportError, open_polled, read_some as poll, write_all};
use acsm_lss::{Crack, LssEmulator, LssPipeline};
use std::time::{Duration, Instant};

/// Where the offsets come from.
pub enum Source<'a> {
    /// A tool at rest over `crack`, `offset_mm` to the left of its start (live profiles).
    Live {
        crack: &'a Crack,
        offset_mm: f64,
        seed: u64,
    },
    /// The `/lss/offset` channel of an MCAP log: filtered offsets, in order.
    Replay { offsets_mm: Vec<f64> },
}

#[derive(Debug, Default, serde::Serialize)]
pub struct ServeReport {
    pub values: u64,
    pub sent: u64,
    pub noise_bytes: u64,
    pub end: String,
}

/// The LSS PC end fails as the rig does: a port, or its set-up (the same LSS pipeline).
pub use crate::rig::RigError as ServeError;

/// Serves `source` on `port` at `rate_hz` until it runs out, the port closes or `max_s` passes.
pub fn run(
    port: &str,
    baud: u32,
    dialect: Dialect,
    cfg: &SimConfig,
    source: Source,
    rate_hz: f64,
    max_s: f64,
) -> Result<ServeReport, ServeError> {
    let mut p = open_polled(port, baud)?;
    let mut link = SensorLink::default();
    let mut report = ServeReport::default();
    let mut live = match &source {
        Source::Live {
            crack,
            offset_mm,
            seed,
        } => {
            let h = crack.start_heading();
            let at = crack.start() + Pose::new(0.0, 0.0, h).normal() * *offset_mm;
            let pipeline = LssPipeline::new(cfg.pipeline())?;
            Some((
                LssEmulator::new(cfg.scan, *seed),
                pipeline,
                Pose::new(at.x, at.y, h),
                vec![0f32; cfg.scan.points],
                *crack,
            ))
        }
        Source::Replay { .. } => None,
    };
    let replay = match &source {
        Source::Replay { offsets_mm } => offsets_mm.as_slice(),
        Source::Live { .. } => &[],
    };
    let t0 = Instant::now();
    let mut buf = [0u8; 64];
    let mut k = 0usize;
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    loop {
        // The controller's requests (and any noise on the line, counted).
        let n = match poll(&mut *p, &mut buf) {
            Ok(n) => n,
            Err(TransportError::Closed) => {
                report.end = "the port was closed".into();
                break;
            }
            Err(e) => return Err(e.into()),
        };
        buf[..n].iter().for_each(|&b| link.on_byte(b));
        if t0.elapsed() >= period * k as u32 {
            let value = match live.as_mut() {
                Some((emu, pipe, pose, profile, crack)) => {
                    emu.scan(crack, pose, profile);
                    Some(pipe.process(profile, cfg.scan.spacing_mm())?.offset_mm)
                }
                None => replay.get(k).copied(),
            };
            let Some(v) = value else {
                report.end = "end of the recording".into();
                break;
            };
            k += 1;
            report.values += 1;
            if let Some(byte) = link.on_new_value(dialect, LssReading::Offset(v)) {
                write_all(&mut *p, &[byte])?;
                report.sent += 1;
            }
        }
        if t0.elapsed().as_secs_f64() > max_s {
            report.end = "time limit".into();
            break;
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    report.noise_bytes = link.ignored;
    Ok(report)
}
