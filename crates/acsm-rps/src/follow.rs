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
use crate::signals::{
    INTERNAL_FAULT, LSS_NOISY, LSS_SILENT, OUT_OF_RANGE, PATH_OUT_OF_REACH, PORT_CLOSED,
    status_kind,
};
use crate::workspace::path_in_workspace;
use acsm_core::geometry::Pose;
use acsm_core::path::Waypoint;
use acsm_core::supervisor::{Command as Next, Cycle, End, PathUse, State, Supervisor, Transition};
use acsm_karel::icu::{PATH_ACK, PathDecoder, PathEvent, PathPoint, StatusFrame, StatusKind};
use acsm_karel::lss::{ControllerLink, Dialect, LinkEvent, LssReading};
use acsm_karel::motion::{Command, LineDecoder, Reply};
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

#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct FollowReport {
    pub points_received: usize,
    pub moves: u64,
    pub readings: u64,
    pub lss_timeouts: u64,
    /// LSS bytes not used: late, unrequested, bursts, probation replies.
    pub lss_dropped: u64,
    pub path_errors: u64,
    /// Downloads refused because a point lies outside the workspace (code 1006).
    pub paths_refused: u64,
    /// Paths received (the first and every correction).
    pub paths: u64,
    /// Status messages sent besides updates, in order.
    pub signals: Vec<String>,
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
            let mut reply = None;
            self.lines.replies_each(&self.buf[..n], |r| {
                reply.get_or_insert(r);
            });
            if let Some(r) = reply {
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

/// What the controller tells whoever watches it (a terminal, a live view, a test): every
/// logged line, and — for a view of the run — each reading with the pose it goes with, each
/// move, each supervisor transition, each path taken and each status signal, as they happen.
/// A closure `FnMut(&str)` is a sink of lines alone.
pub trait FollowSink {
    fn line(&mut self, text: &str);
    fn reading(&mut self, _reading: LssReading, _pose: &Pose) {}
    fn moved(&mut self, _target: &Pose, _state: State) {}
    fn transition(&mut self, _mode: acsm_core::supervisor::Mode, _t: &Transition) {}
    fn path(&mut self, _points: &[Waypoint]) {}
    fn signal(&mut self, _kind: StatusKind, _at: &Pose) {}
}

impl<F: FnMut(&str)> FollowSink for F {
    fn line(&mut self, text: &str) {
        self(text)
    }
}

pub fn run(o: &FollowOptions, log: &mut dyn FollowSink) -> Result<FollowReport, FollowError> {
    let mut report = FollowReport::default();
    // Every setting checked before a port opens (and so before anything can move).
    let sup_cfg = o.cfg.supervisor_config()?;
    let mut icu = open_polled(o.icu_port, o.baud)?;
    let mut lss = open_polled(o.lss_port, o.baud)?;
    let mut robot = SerialRobot {
        port: open_polled(o.motion_port, o.baud)?,
        lines: LineDecoder::default(),
        buf: [0; 256],
    };
    let path_timeout = Duration::from_secs_f64(o.cfg.link.path_timeout_s);
    let mut sup = Supervisor::new(sup_cfg);
    let mut paths = PathInbox::default();

    // 1. The first path (App. G `icu_points`).
    let t0 = Instant::now();
    loop {
        if let Some(p) = paths.poll(&mut *icu, &mut report, log)? {
            if take(&mut *icu, o.cfg, &mut sup, &p, &mut report, log)? {
                break;
            }
        }
        if t0.elapsed() > path_timeout {
            return Err(FollowError::NoPath(path_timeout));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let start = sup.path().start();

    // 2–5. The supervisor's loop, inside an unwinding boundary: a panic anywhere in it
    // (a bug) still reaches the safe state below — hold, and tell the ICU — instead of
    // leaving the robot on its last moves with no word to anyone (issue #11).
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        follow(
            o,
            &mut robot,
            &mut lss,
            &mut *icu,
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
        Err(FollowError::Panic(why))
    });
    if let Err(e) = &result {
        // The safe state: hold, and tell the ICU what happened.
        let held = robot.hold().is_ok();
        let at = robot.pose().map(|p| p.0).unwrap_or(start);
        let code = match e {
            FollowError::LssSilent { dropped: 0, .. } => LSS_SILENT,
            FollowError::LssSilent { .. } => LSS_NOISY,
            FollowError::Refused(_) => OUT_OF_RANGE,
            FollowError::Panic(_) => INTERNAL_FAULT,
            _ => PORT_CLOSED,
        };
        let _ = status(&mut *icu, StatusKind::KarelError(code), &at);
        log.line(&format!(
            "fault: {e}; motion {}",
            if held { "held" } else { "not reachable" }
        ));
    }
    result.map(|()| report)
}

/// Path downloads as they arrive on the ICU line; malformed ones are logged and the decoder
/// resyncs. A whole one is acknowledged (App. G: one byte when all points are in) only once
/// [`take`] has checked it against the workspace.
struct PathInbox {
    dec: PathDecoder,
    buf: [u8; 256],
}

impl Default for PathInbox {
    fn default() -> Self {
        Self {
            dec: PathDecoder::default(),
            buf: [0; 256],
        }
    }
}

impl PathInbox {
    fn poll(
        &mut self,
        icu: &mut dyn SerialPort,
        report: &mut FollowReport,
        log: &mut dyn FollowSink,
    ) -> Result<Option<Vec<PathPoint>>, FollowError> {
        let n = poll(icu, &mut self.buf)?;
        let mut got = None;
        self.dec.feed_each(&self.buf[..n], |e| match e {
            PathEvent::Path(p) => got = Some(p),
            PathEvent::Error(e) => {
                report.path_errors += 1;
                log.line(&format!("ICU: {e}"));
            }
        });
        Ok(got)
    }
}

fn waypoints(path: &[PathPoint]) -> Vec<Waypoint> {
    path.iter()
        .map(|p| Waypoint::from_wire(p.x_mm, p.y_mm, p.phi_deg))
        .collect()
}

/// Checks a download against the controller's own workspace (every point reachable, the
/// path monotonic in x within the slide's tolerance, App. F), then acknowledges it and gives
/// it to the supervisor — or refuses it: no acknowledgement, status code
/// [`PATH_OUT_OF_REACH`] at the first point that fails, and the supervisor keeps what it had.
fn take(
    icu: &mut dyn SerialPort,
    cfg: &RpsConfig,
    sup: &mut Supervisor,
    p: &[PathPoint],
    report: &mut FollowReport,
    log: &mut dyn FollowSink,
) -> Result<bool, FollowError> {
    if let Err((k, why)) = path_in_workspace(&cfg.limits.workspace(), p) {
        report.path_errors += 1;
        report.paths_refused += 1;
        log.line(&format!(
            "ICU path of {} points refused, not acknowledged: point {k}: {why}",
            p.len()
        ));
        let at = Pose::new(
            p[k].x_mm as f64,
            p[k].y_mm as f64,
            (p[k].phi_deg as f64).to_radians(),
        );
        status(icu, StatusKind::KarelError(PATH_OUT_OF_REACH), &at)?;
        return Ok(false);
    }
    write_all(icu, &[PATH_ACK])?;
    accept(sup, p, report, log);
    Ok(true)
}

/// Gives a checked download to the supervisor and logs what it did with it.
fn accept(
    sup: &mut Supervisor,
    p: &[PathPoint],
    report: &mut FollowReport,
    log: &mut dyn FollowSink,
) {
    report.points_received += p.len();
    report.paths += 1;
    let points = waypoints(p);
    log.path(&points);
    match sup.path_received(&points) {
        Ok(PathUse::Start(t)) => {
            log.transition(sup.mode(), &t);
            log.line(&transition_line(&t, p.len()))
        }
        Ok(PathUse::Updated) => log.line(&format!(
            "path of {} points: directions updated while following",
            p.len()
        )),
        Ok(PathUse::Stale) => log.line(&format!(
            "path of {} points answers an older report: kept, still waiting",
            p.len()
        )),
        Err(e) => {
            report.path_errors += 1;
            log.line(&format!("ICU path refused: {e}"));
        }
    }
}

fn transition_line(t: &Transition, points: usize) -> String {
    let mut line = format!(
        "state: {} → {} ({})",
        t.from.name(),
        t.to.name(),
        t.reason.text()
    );
    if points > 0 {
        line += &format!(", path of {points} points");
    }
    line
}

#[allow(clippy::too_many_arguments)]
fn follow(
    o: &FollowOptions,
    robot: &mut dyn MotionInterface,
    lss: &mut Box<dyn SerialPort>,
    icu: &mut dyn SerialPort,
    sup: &mut Supervisor,
    paths: &mut PathInbox,
    report: &mut FollowReport,
    log: &mut dyn FollowSink,
) -> Result<(), FollowError> {
    let timing = o.cfg.link.lss_timing();
    let path_timeout = Duration::from_secs_f64(o.cfg.link.path_timeout_s);
    let mut link = ControllerLink::new(o.dialect, timing);
    let mut workspace = o.cfg.limits.workspace();
    let (mut last_target, _) = robot.pose()?;
    // The controller's model of the robot's solver, from where the robot is: every target
    // is admitted by it before it is commanded, so the robot never has to refuse one.
    workspace.begin(last_target.x_mm, last_target.y_mm, last_target.heading_rad);
    let mut buf = [0u8; 64];
    let t0 = Instant::now();
    link.start(t0.elapsed());
    // Modes 1 and 3 after no_crack: the ICU decides; if it sends nothing, the job is over.
    let mut waiting_since: Option<Instant> = None;
    loop {
        match paths.poll(icu, report, log) {
            Ok(Some(p)) => {
                take(icu, o.cfg, sup, &p, report, log)?;
            }
            Ok(None) => {}
            // The ICU ended the job while the RPS, at rest, waited for its answer.
            Err(FollowError::Port(TransportError::Closed))
                if sup.state() == State::AwaitingUpdate =>
            {
                report.end =
                    "the ICU closed its line while the RPS waited for a path: stopped".into();
                log.line(&report.end);
                return Ok(());
            }
            Err(e) => return Err(e),
        }
        if sup.state() == State::AwaitingUpdate {
            let since = *waiting_since.get_or_insert_with(Instant::now);
            if since.elapsed() > path_timeout {
                report.end = "no updated path from the ICU: stopped".into();
                log.line(&report.end);
                return Ok(());
            }
        } else {
            waiting_since = None;
        }
        // A reading (the handshake): asked for when the link's rules allow, used only if it
        // answers that request. Anything else goes back round the loop (the ICU line too).
        let reading = loop {
            if let Some(b) = link.request(t0.elapsed()) {
                write_all(&mut **lss, &[b])?;
            }
            let n = poll(&mut **lss, &mut buf)?;
            let mut fault = false;
            for &b in &buf[..n] {
                if let Some(e) = link.on_byte(b, t0.elapsed()) {
                    fault |= note_link(&e, report, log);
                }
            }
            match link.poll(t0.elapsed()) {
                Some(LinkEvent::Reading { reading, .. }) => break Some(reading),
                Some(LinkEvent::Silent {
                    timeouts, dropped, ..
                }) => {
                    return Err(FollowError::LssSilent {
                        ms: timing.silence.as_millis() as u64,
                        timeouts,
                        dropped,
                    });
                }
                Some(e) => fault |= note_link(&e, report, log),
                None => {}
            }
            if fault {
                break None;
            }
            std::thread::sleep(Duration::from_micros(500));
        };
        // Motion is held while the LSS gives nothing usable: nothing new is issued.
        let Some(reading) = reading else { continue };
        report.readings += 1;
        // The pose it goes with: asked for as soon as the byte is in, a processing time and a
        // byte time after the profile was taken (≈ 7 ms, §4.7.2) — the closest the controller
        // can get to the pose of the scan (lag compensation, §4.7.5).
        let (pose, pending) = robot.pose()?;
        log.reading(reading, &pose);
        let cycle = Cycle {
            sensed_at: pose,
            offset_mm: match reading {
                LssReading::Offset(mm) => Some(mm),
                LssReading::NoCrack => None,
            },
            from: last_target,
            pose,
            moves_pending: pending,
        };
        let mut step = sup.step(&cycle);
        loop {
            if let Some(t) = step.transition {
                log.transition(sup.mode(), &t);
                log.line(&transition_line(&t, 0));
            }
            if let Some(sig) = step.signal {
                log.signal(status_kind(sig.kind), &sig.at);
                status(icu, status_kind(sig.kind), &sig.at)?;
                report.signals.push(format!("{:?}", sig.kind));
            }
            match step.command {
                Next::Move(target) => match {
                    let before = workspace;
                    let r = workspace
                        .admit(target.x_mm, target.y_mm, target.heading_rad)
                        .map_err(|e| {
                            FollowError::Refused(format!(
                                "outside the controller's workspace, not commanded: {e}"
                            ))
                        })
                        .and_then(|()| robot.move_to(&target));
                    if r.is_err() {
                        // Not taken: the model stays where the robot is.
                        workspace = before;
                    }
                    r
                } {
                    Ok(()) => {
                        report.moves += 1;
                        last_target = target;
                        log.moved(&target, sup.state());
                        status(icu, StatusKind::Update, &target)?;
                        if o.panic_after_moves == Some(report.moves) {
                            panic!(
                                "injected after {} moves (--inject-panic-after-moves)",
                                report.moves
                            );
                        }
                    }
                    Err(FollowError::Refused(why)) => {
                        // A search point out of reach ends that side of the search (App. G);
                        // anywhere else a refusal is a fault.
                        log.line(&format!("target refused: {why}"));
                        match sup.refused(&cycle) {
                            Some(s) => {
                                step = s;
                                continue;
                            }
                            None => return Err(FollowError::Refused(why)),
                        }
                    }
                    Err(e) => return Err(e),
                },
                Next::Wait => {}
                Next::Hold => {
                    // At the end of the crack the moves already issued still seal it: let
                    // the robot finish them (at most 5 s), then hold. Holding at once left the
                    // tool up to two steps (~15–30 mm) short of the crack's end.
                    if sup.state() == State::Ended(End::EndOfCrack) {
                        let t_end = Instant::now();
                        while robot.pose()?.1 > 0 && t_end.elapsed() < Duration::from_secs(5) {
                            std::thread::sleep(Duration::from_millis(5));
                        }
                    }
                    robot.hold()?;
                    report.end = match sup.state() {
                        State::Ended(End::EndOfCrack) => "end of the crack: end_crack sent".into(),
                        _ => "crack lost: no_crack sent".into(),
                    };
                    log.line(&report.end);
                    return Ok(());
                }
            }
            break;
        }
    }
}

/// Counts and logs a link event that is not a reading; true if it was one.
fn note_link(e: &LinkEvent, report: &mut FollowReport, log: &mut dyn FollowSink) -> bool {
    match e {
        LinkEvent::Timeout { .. } => report.lss_timeouts += 1,
        LinkEvent::Dropped { count, .. } => report.lss_dropped += *count as u64,
        _ => return false,
    }
    if let Some(err) = e.error() {
        log.line(&format!("LSS: {err}"));
    }
    true
}
