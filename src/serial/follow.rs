//! `acsm follow`: the controller. It takes the path from the ICU (path download), moves the
//! robot to its start over the motion link, then runs Mode 2 — the LSS handshake for every
//! reading, the path-memory tracker for every target — and reports to the ICU (status
//! upload) as each move is issued, and at the end.
//!
//! Faults (issue #4), each a typed error, a logged line and a safe state — motion held, the
//! ICU signalled — never a restart by itself:
//! * a silent LSS: no byte within the timeout, [`FollowOptions::max_lss_timeouts`] times in
//!   a row → [`FollowError::LssSilent`], ICU code [`LSS_SILENT`];
//! * garbage from the LSS (bytes no request asked for) is logged and dropped;
//! * a closed port → [`FollowError::Port`]; the robot is held if its link still works;
//! * a truncated or malformed path is logged; the controller waits for a valid one;
//! * a target the robot refuses → [`FollowError::Refused`], ICU code [`OUT_OF_RANGE`].

use super::{open_polled, poll};
use crate::config::SimConfig;
use acsm_core::geometry::{Point, Pose};
use acsm_core::law::{PathTracker, TrackState};
use acsm_karel::icu::{PATH_ACK, PathDecoder, PathEvent, PathPoint, StatusFrame, StatusKind};
use acsm_karel::lss::{ControllerLink, Dialect, LinkError, LssReading};
use acsm_karel::motion::{Command, LineDecoder, Reply};
use acsm_karel::transport::{TransportError, write_all};
use serialport::SerialPort;
use std::time::{Duration, Instant};

/// ICU error code: the LSS fell silent (a KAREL-style code, App. G `handl_err`).
pub const LSS_SILENT: u16 = 1001;
/// ICU error code: the robot refused a target (out of range).
pub const OUT_OF_RANGE: u16 = 1002;
/// ICU error code: a port closed under the controller.
pub const PORT_CLOSED: u16 = 1003;

pub struct FollowOptions<'a> {
    pub lss_port: &'a str,
    pub motion_port: &'a str,
    pub icu_port: &'a str,
    pub cfg: &'a SimConfig,
    pub baud: u32,
    pub dialect: Dialect,
    pub lss_timeout: Duration,
    pub max_lss_timeouts: u32,
    pub path_timeout: Duration,
}

#[derive(Debug, thiserror::Error)]
pub enum FollowError {
    #[error("{0}")]
    Port(#[from] TransportError),
    #[error("no valid path from the ICU within {0:?}")]
    NoPath(Duration),
    #[error("the LSS was silent {0} times in a row; motion held")]
    LssSilent(u32),
    #[error("the robot refused a target: {0}; motion held")]
    Refused(String),
    #[error("the robot link: {0}")]
    Robot(String),
}

#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct FollowReport {
    pub points_received: usize,
    pub moves: u64,
    pub readings: u64,
    pub lss_timeouts: u64,
    pub lss_garbage: u64,
    pub path_errors: u64,
    pub end: String,
}

/// What the controller needs of a robot: its pose (and moves pending), a move that may block
/// while two are pending, and a hold. The motion link over a serial port ([`SerialRobot`])
/// is one; a vendor interface (RSI, EGM) would be another.
pub trait MotionInterface {
    fn pose(&mut self) -> Result<(Pose, u32), FollowError>;
    fn move_to(&mut self, p: &Pose) -> Result<(), FollowError>;
    fn hold(&mut self) -> Result<(), FollowError>;
}

/// The rig's motion link (`docs/protocols.md`).
pub struct SerialRobot {
    port: Box<dyn SerialPort>,
    lines: LineDecoder,
    buf: [u8; 256],
}

impl MotionInterface for SerialRobot {
    fn pose(&mut self) -> Result<(Pose, u32), FollowError> {
        self.pos()
    }
    fn move_to(&mut self, p: &Pose) -> Result<(), FollowError> {
        SerialRobot::move_to(self, p)
    }
    fn hold(&mut self) -> Result<(), FollowError> {
        self.call(Command::Hold).map(|_| ())
    }
}

impl SerialRobot {
    fn call(&mut self, c: Command) -> Result<Reply, FollowError> {
        write_all(&mut *self.port, c.encode().as_bytes())?;
        let deadline = Instant::now() + Duration::from_millis(500);
        loop {
            let n = poll(&mut *self.port, &mut self.buf)?;
            if let Some(r) = self.lines.replies(&self.buf[..n]).into_iter().next() {
                return r.map_err(|e| FollowError::Robot(e.to_string()));
            }
            if Instant::now() > deadline {
                return Err(FollowError::Robot("no reply within 500 ms".into()));
            }
            std::thread::sleep(Duration::from_micros(300));
        }
    }

    fn pos(&mut self) -> Result<(Pose, u32), FollowError> {
        match self.call(Command::Pos)? {
            Reply::Pos {
                x_mm,
                y_mm,
                heading_deg,
                pending,
            } => Ok((Pose::new(x_mm, y_mm, heading_deg.to_radians()), pending)),
            other => Err(FollowError::Robot(format!("POS answered {other:?}"))),
        }
    }

    /// Issues a move, waiting while two are pending (a third blocks, §4.7.1).
    fn move_to(&mut self, p: &Pose) -> Result<(), FollowError> {
        let c = Command::Move {
            x_mm: p.x_mm,
            y_mm: p.y_mm,
            heading_deg: p.heading_rad.to_degrees(),
        };
        loop {
            match self.call(c)? {
                Reply::Ok => return Ok(()),
                Reply::Busy => std::thread::sleep(Duration::from_millis(1)),
                Reply::Err(e) => return Err(FollowError::Refused(e)),
                other => return Err(FollowError::Robot(format!("MOVE answered {other:?}"))),
            }
        }
    }
}

fn status(icu: &mut dyn SerialPort, kind: StatusKind, p: &Pose) -> Result<(), TransportError> {
    let f = StatusFrame {
        kind,
        x_mm: p.x_mm.round() as i16,
        y_mm: p.y_mm.round() as i16,
        r_deg: p.heading_rad.to_degrees().round() as i16,
    };
    write_all(icu, &f.encode())
}

pub fn run(o: &FollowOptions, log: &mut dyn FnMut(&str)) -> Result<FollowReport, FollowError> {
    let mut report = FollowReport::default();
    let mut icu = open_polled(o.icu_port, o.baud)?;
    let mut lss = open_polled(o.lss_port, o.baud)?;
    let mut robot = SerialRobot {
        port: open_polled(o.motion_port, o.baud)?,
        lines: LineDecoder::default(),
        buf: [0; 256],
    };

    // 1. The path (App. G `icu_points`).
    let mut dec = PathDecoder::default();
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    let path: Vec<PathPoint> = loop {
        let n = poll(&mut *icu, &mut buf)?;
        let mut got = None;
        for e in dec.feed(&buf[..n]) {
            match e {
                PathEvent::Path(p) => got = Some(p),
                PathEvent::Error(e) => {
                    report.path_errors += 1;
                    log(&format!("ICU: {e}"));
                }
            }
        }
        if let Some(p) = got {
            write_all(&mut *icu, &[PATH_ACK])?;
            break p;
        }
        if t0.elapsed() > o.path_timeout {
            return Err(FollowError::NoPath(o.path_timeout));
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    report.points_received = path.len();
    log(&format!("path of {} points received", path.len()));
    let pt = |p: &PathPoint| Point::new(p.x_mm as f64, p.y_mm as f64);
    let start = Pose::new(
        path[0].x_mm as f64,
        path[0].y_mm as f64,
        (path[0].phi_deg as f64).to_radians(),
    );
    let end = pt(path.last().expect("a path has points"));

    // 2. To the start, and wait until the robot is there.
    let result = follow(
        o,
        &mut robot,
        &mut lss,
        &mut *icu,
        &start,
        end,
        &mut report,
        log,
    );
    if let Err(e) = &result {
        // The safe state: hold, and tell the ICU what happened.
        let held = robot.hold().is_ok();
        let at = robot.pose().map(|p| p.0).unwrap_or(start);
        let code = match e {
            FollowError::LssSilent(_) => LSS_SILENT,
            FollowError::Refused(_) => OUT_OF_RANGE,
            _ => PORT_CLOSED,
        };
        let _ = status(&mut *icu, StatusKind::KarelError(code), &at);
        log(&format!(
            "fault: {e}; motion {}",
            if held { "held" } else { "not reachable" }
        ));
    }
    result.map(|()| report)
}

#[allow(clippy::too_many_arguments)]
fn follow(
    o: &FollowOptions,
    robot: &mut dyn MotionInterface,
    lss: &mut Box<dyn SerialPort>,
    icu: &mut dyn SerialPort,
    start: &Pose,
    end: Point,
    report: &mut FollowReport,
    log: &mut dyn FnMut(&str),
) -> Result<(), FollowError> {
    robot.move_to(start)?;
    loop {
        let (p, pending) = robot.pose()?;
        if pending == 0 && (p.position() - start.position()).norm() < 0.5 {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let cfg = o.cfg;
    let mut tracker = PathTracker::new(cfg.law.tracker(&cfg.scan, cfg.scan.fov_mm / 2.0), start);
    let mut link = ControllerLink::new(o.dialect, o.lss_timeout);
    let mut last_target = *start;
    let mut silent = 0u32;
    let mut buf = [0u8; 64];
    let t0 = Instant::now();
    loop {
        // 3. A reading (the handshake).
        write_all(&mut **lss, &[link.request(t0.elapsed())])?;
        let reading = loop {
            let n = poll(&mut **lss, &mut buf)?;
            let mut got = None;
            for &b in &buf[..n] {
                match link.on_byte(b) {
                    Ok(r) => got = Some(r),
                    Err(e) => {
                        report.lss_garbage += 1;
                        log(&format!("LSS: {e}"));
                    }
                }
            }
            if let Some(r) = got {
                break Some(r);
            }
            if let Err(LinkError::Timeout { .. }) = link.poll(t0.elapsed()) {
                break None;
            }
            std::thread::sleep(Duration::from_micros(500));
        };
        let Some(reading) = reading else {
            silent += 1;
            report.lss_timeouts += 1;
            log(&format!(
                "LSS: no reply within {:?} ({silent} in a row)",
                o.lss_timeout
            ));
            if silent >= o.max_lss_timeouts {
                return Err(FollowError::LssSilent(silent));
            }
            // Motion is held while the LSS is silent: nothing new is issued.
            continue;
        };
        silent = 0;
        report.readings += 1;
        // The pose it goes with: asked for as soon as the byte is in, a processing time and a
        // byte time after the profile was taken (≈ 7 ms, §4.7.2) — the closest the controller
        // can get to the pose of the scan (lag compensation, §4.7.5).
        let (pose, _) = robot.pose()?;
        let offset = match reading {
            LssReading::Offset(mm) => Some(mm),
            LssReading::NoCrack => None,
        };
        // 4. The next target (Mode 2).
        let s = tracker.step(&pose, offset, &last_target);
        // 5. The end of the path (App. G: the last point reached): the commanded target
        // there, or the crack running out under the scan line within a lookahead and a coast
        // of it — the crack ends where the ICU's path ends.
        let near_end = (last_target.position() - end).norm() < cfg.run.end_tolerance_mm
            || (s.state == TrackState::Lost
                && (pose.position() - end).norm() < cfg.scan.lookahead_mm + cfg.law.max_coast_mm);
        if near_end {
            robot.hold()?;
            status(icu, StatusKind::EndCrack, &pose)?;
            report.end = "end of the crack: end_crack sent".into();
            log(&report.end);
            return Ok(());
        }
        if s.state == TrackState::Lost {
            status(icu, StatusKind::NoCrack, &pose)?;
            robot.hold()?;
            report.end = "crack lost: no_crack sent".into();
            log(&report.end);
            return Ok(());
        }
        robot.move_to(&s.target)?;
        report.moves += 1;
        last_target = s.target;
        status(icu, StatusKind::Update, &s.target)?;
    }
}
