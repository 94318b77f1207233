//! `acsm follow`: the controller. It runs the supervisor of App. G
//! ([`acsm_core::supervisor`]) in Mode 1, 2 or 3 against real ports: the ICU's path
//! downloads in (any time: the first, and each corrected one, acknowledged), the LSS
//! handshake for every reading, the robot's pose and moves over the motion link, and the
//! supervisor's signals out as status frames (`beg_srch`, `beg_ctr`, `crack_pos`,
//! `no_crack`, `end_crack`), with an update frame for every move. Every transition is
//! logged. The supervisor issues nothing until the first reading: a silent LSS leaves the
//! robot where it is.
//!
//! Faults (issue #4), each a typed error, a logged line and a safe state — motion held, the
//! ICU signalled — never a restart by itself:
//! * a silent LSS: no usable reading for `link.max_lss_timeouts` timeouts' time →
//!   [`FollowError::LssSilent`], ICU code [`LSS_SILENT`] ([`LSS_NOISY`] if bytes came but
//!   none could be matched to its request);
//! * a byte that cannot be told to answer its request — late, unrequested, part of a burst,
//!   the first after a resync — is logged and dropped, never used (`ControllerLink`);
//! * a closed port → [`FollowError::Port`]; the robot is held if its link still works (the
//!   ICU closing its line while the RPS waits at rest for a path ends the job cleanly);
//! * a truncated or malformed path is logged; the controller waits for a valid one;
//! * a target the robot refuses → the search's other side if searching, else
//!   [`FollowError::Refused`], ICU code [`OUT_OF_RANGE`]; a target outside the
//!   controller's own workspace model is treated the same way without being commanded;
//! * a download with a point outside the workspace (or going back along the slide) is
//!   refused: not acknowledged, ICU code [`PATH_OUT_OF_REACH`];
//! * a panic in the loop → hold, ICU code [`INTERNAL_FAULT`].

use crate::config::RpsConfig;
use crate::controller::{self, Fault, Line, Links, MotionLink, PathInbox, Settings};
pub use crate::controller::{FollowReport, FollowSink, MotionInterface};
use acsm_core::supervisor::Supervisor;
use acsm_karel::lss::Dialect;
use acsm_karel::transport::{TransportError, open_polled, read_some as poll, write_all};
use serialport::SerialPort;
use std::time::{Duration, Instant};

pub struct FollowOptions<'a> {
    pub lss_port: &'a str,
    pub motion_port: &'a str,
    pub icu_port: &'a str,
    pub cfg: &'a RpsConfig,
    pub baud: u32,
    pub dialect: Dialect,
    /// Fault injection for tests: panic after this many moves (the safe state must follow).
    pub panic_after_moves: Option<u64>,
}

#[derive(Debug, thiserror::Error)]
pub enum FollowError {
    #[error("{0}")]
    Port(#[from] TransportError),
    #[error("no valid path from the ICU within {0:?}")]
    NoPath(Duration),
    #[error(
        "the LSS was silent or unreadable: no usable reading for {ms} ms ({timeouts} timeouts, {dropped} bytes dropped)"
    )]
    LssSilent {
        ms: u64,
        timeouts: u32,
        dropped: u32,
    },
    #[error("the robot refused a target: {0}; motion held")]
    Refused(String),
    #[error("the robot link: {0}")]
    Robot(String),
    #[error("configuration: {0}")]
    Config(#[from] acsm_core::config::ConfigError),
    #[error("an internal fault (a panic: {0}); motion held")]
    Panic(String),
}

impl From<Fault<TransportError>> for FollowError {
    fn from(f: Fault<TransportError>) -> Self {
        match f {
            Fault::Port(e) => FollowError::Port(e),
            Fault::NoPath(d) => FollowError::NoPath(d),
            Fault::LssSilent {
                ms,
                timeouts,
                dropped,
            } => FollowError::LssSilent {
                ms,
                timeouts,
                dropped,
            },
            Fault::Refused(why) => FollowError::Refused(why),
            Fault::Robot(why) => FollowError::Robot(why),
            Fault::Panic(why) => FollowError::Panic(why),
        }
    }
}

/// A serial port and the host's clock: the robot's motion link rides on it.
pub struct SerialLine {
    port: Box<dyn SerialPort>,
    t0: Instant,
}

impl Line for SerialLine {
    type Error = TransportError;
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, TransportError> {
        poll(&mut *self.port, buf)
    }
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        write_all(&mut *self.port, bytes)
    }
    fn now(&self) -> Duration {
        self.t0.elapsed()
    }
    fn pause(&mut self, d: Duration) {
        std::thread::sleep(d);
    }
}

/// The rig's motion link (`docs/protocols.md`) on a serial port.
pub type SerialRobot = MotionLink<SerialLine>;

/// The ICU's and the LSS's serial ports, and the host's clock.
struct SerialLinks {
    icu: Box<dyn SerialPort>,
    lss: Box<dyn SerialPort>,
    t0: Instant,
}

impl Links for SerialLinks {
    type Error = TransportError;
    fn icu_read(&mut self, buf: &mut [u8]) -> Result<usize, TransportError> {
        poll(&mut *self.icu, buf)
    }
    fn icu_write(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        write_all(&mut *self.icu, bytes)
    }
    fn lss_read(&mut self, buf: &mut [u8]) -> Result<usize, TransportError> {
        poll(&mut *self.lss, buf)
    }
    fn lss_write(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        write_all(&mut *self.lss, bytes)
    }
    fn now(&self) -> Duration {
        self.t0.elapsed()
    }
    fn pause(&mut self) {
        std::thread::sleep(Duration::from_micros(500));
    }
    fn closed(e: &TransportError) -> bool {
        matches!(e, TransportError::Closed)
    }
}

pub fn run(o: &FollowOptions, log: &mut dyn FollowSink) -> Result<FollowReport, FollowError> {
    let mut report = FollowReport::default();
    // Every setting checked before a port opens (and so before anything can move).
    let sup_cfg = o.cfg.supervisor_config()?;
    let s = Settings {
        timing: o.cfg.link.lss_timing(),
        dialect: o.dialect,
        path_timeout: Duration::from_secs_f64(o.cfg.link.path_timeout_s),
        workspace: o.cfg.limits.workspace(),
        panic_after_moves: o.panic_after_moves,
    };
    let icu = open_polled(o.icu_port, o.baud)?;
    let lss = open_polled(o.lss_port, o.baud)?;
    let mut robot: SerialRobot = MotionLink::new(SerialLine {
        port: open_polled(o.motion_port, o.baud)?,
        t0: Instant::now(),
    });
    let mut links = SerialLinks {
        icu,
        lss,
        t0: Instant::now(),
    };
    let mut sup = Supervisor::new(sup_cfg);
    let mut paths = PathInbox::default();

    // 1. The first path (App. G `icu_points`).
    controller::first_path(&mut links, &s, &mut sup, &mut paths, &mut report, log)?;
    let start = sup.path().start();

    // 2–5. The supervisor's loop, inside an unwinding boundary: a panic anywhere in it
    // (a bug) still reaches the safe state below — hold, and tell the ICU — instead of
    // leaving the robot on its last moves with no word to anyone (issue #11).
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        controller::follow(
            &s,
            &mut links,
            &mut robot,
            &mut sup,
            &mut paths,
            &mut report,
            log,
        )
    }))
    .unwrap_or_else(|p| {
        let why = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic".into());
        Err(Fault::Panic(why))
    });
    if let Err(e) = &result {
        // The safe state: hold, and tell the ICU what happened.
        controller::safe_state(e, &e.to_string(), &mut links, &mut robot, start, log);
    }
    result.map_err(FollowError::from).map(|()| report)
}
