//! The controller's loop (§4.8.8, App. G `acsm_main`) on any links: the ICU's path downloads
//! in (the first, and each corrected one, checked against the workspace and acknowledged),
//! the LSS handshake for every reading, the robot's pose and moves, and the supervisor's
//! signals out as status frames, with an update frame for every move. `acsm follow` runs it
//! on serial ports ([`crate::follow`]); a board on its UARTs (`firmware/src/bin/
//! controller.rs`). The I/O is the caller's — [`Links`] and [`MotionInterface`] — and so is
//! the time: this is the same code on both, no_std with `alloc`.
//!
//! Faults (issue #4) are [`Fault`]s: a silent LSS, a target the robot refuses (outside a
//! search), a robot that does not answer, a port that fails. The caller holds the robot and
//! tells the ICU ([`safe_state`]).

use crate::signals::{
    INTERNAL_FAULT, LSS_NOISY, LSS_SILENT, OUT_OF_RANGE, PATH_OUT_OF_REACH, PORT_CLOSED,
    status_kind,
};
use crate::workspace::{Workspace, path_in_workspace};
use acsm_core::geometry::Pose;
use acsm_core::path::Waypoint;
use acsm_core::supervisor::{Command as Next, Cycle, End, PathUse, State, Supervisor, Transition};
use acsm_karel::icu::{PATH_ACK, PathDecoder, PathEvent, PathPoint, StatusFrame, StatusKind};
use acsm_karel::lss::{ControllerLink, Dialect, LinkEvent, LinkTiming, LssReading};
use acsm_karel::motion::{Command, LineDecoder, Reply};
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::time::Duration;

/// The controller's two byte links besides the robot's, and its clock.
pub trait Links {
    /// What a failed read or write is.
    type Error;
    fn icu_read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error>;
    fn icu_write(&mut self, bytes: &[u8]) -> Result<(), Self::Error>;
    fn lss_read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error>;
    fn lss_write(&mut self, bytes: &[u8]) -> Result<(), Self::Error>;
    /// Time since any fixed instant; never runs back.
    fn now(&self) -> Duration;
    /// Between two polls that found nothing (a host sleeps a little; a board need not).
    fn pause(&mut self) {}
    /// Whether this error is the other end closing its line.
    fn closed(e: &Self::Error) -> bool;
}

/// What the controller needs of a robot: its pose (and moves pending), a move that may block
/// while two are pending, and a hold. A motion link over a serial port is one; a vendor
/// interface (RSI, EGM) would be another.
pub trait MotionInterface {
    type Error;
    fn pose(&mut self) -> Result<(Pose, u32), Fault<Self::Error>>;
    fn move_to(&mut self, p: &Pose) -> Result<(), Fault<Self::Error>>;
    fn hold(&mut self) -> Result<(), Fault<Self::Error>>;
}

/// One byte line with its clock: what [`MotionLink`] speaks the motion protocol over.
pub trait Line {
    type Error;
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error>;
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), Self::Error>;
    /// Time since any fixed instant; never runs back.
    fn now(&self) -> Duration;
    /// Wait about this long (a host sleeps; a board may spin).
    fn pause(&mut self, d: Duration);
}

/// The robot's motion link (`docs/protocols.md`, KAREL-style lines) over any [`Line`]: the
/// rig's robot, or a real controller's serial port.
pub struct MotionLink<T: Line> {
    line: T,
    lines: LineDecoder,
    buf: [u8; 256],
}

/// The robot answers every command within this long.
const REPLY_TIMEOUT: Duration = Duration::from_millis(500);

impl<T: Line> MotionLink<T> {
    pub fn new(line: T) -> Self {
        Self {
            line,
            lines: LineDecoder::default(),
            buf: [0; 256],
        }
    }

    fn call(&mut self, c: Command) -> Result<Reply, Fault<T::Error>> {
        self.line
            .write_all(c.encode().as_bytes())
            .map_err(Fault::Port)?;
        let deadline = self.line.now() + REPLY_TIMEOUT;
        loop {
            let n = self.line.read(&mut self.buf).map_err(Fault::Port)?;
            let mut reply = None;
            self.lines.replies_each(&self.buf[..n], |r| {
                reply.get_or_insert(r);
            });
            if let Some(r) = reply {
                return r.map_err(|e| Fault::Robot(e.to_string()));
            }
            if self.line.now() > deadline {
                return Err(Fault::Robot("no reply within 500 ms".into()));
            }
            self.line.pause(Duration::from_micros(300));
        }
    }
}

impl<T: Line> MotionInterface for MotionLink<T> {
    type Error = T::Error;

    fn pose(&mut self) -> Result<(Pose, u32), Fault<T::Error>> {
        match self.call(Command::Pos)? {
            Reply::Pos {
                x_mm,
                y_mm,
                heading_deg,
                pending,
            } => Ok((Pose::new(x_mm, y_mm, heading_deg.to_radians()), pending)),
            other => Err(Fault::Robot(format!("POS answered {other:?}"))),
        }
    }

    /// Issues a move, waiting while two are pending (a third blocks, §4.7.1).
    fn move_to(&mut self, p: &Pose) -> Result<(), Fault<T::Error>> {
        let c = Command::Move {
            x_mm: p.x_mm,
            y_mm: p.y_mm,
            heading_deg: p.heading_rad.to_degrees(),
        };
        loop {
            match self.call(c)? {
                Reply::Ok => return Ok(()),
                Reply::Busy => self.line.pause(Duration::from_millis(1)),
                Reply::Err(e) => return Err(Fault::Refused(e)),
                other => return Err(Fault::Robot(format!("MOVE answered {other:?}"))),
            }
        }
    }

    fn hold(&mut self) -> Result<(), Fault<T::Error>> {
        self.call(Command::Hold).map(|_| ())
    }
}

/// Why the controller stopped short of the job's end; each one holds the robot.
#[derive(Debug)]
pub enum Fault<E> {
    /// A link failed under it.
    Port(E),
    /// No valid path from the ICU within this long.
    NoPath(Duration),
    /// No usable reading for `ms` (`timeouts` timeouts, `dropped` bytes that answered
    /// nothing).
    LssSilent {
        ms: u64,
        timeouts: u32,
        dropped: u32,
    },
    /// The robot refused a target (outside a search, where a refusal ends that side).
    Refused(String),
    /// The robot's link: no answer, or one that makes no sense.
    Robot(String),
    /// A panic in the loop (a bug), caught at its boundary where the platform can.
    Panic(String),
}

impl<E> Fault<E> {
    /// The ICU's code for it (`signals`).
    pub fn code(&self) -> u16 {
        match self {
            Fault::LssSilent { dropped: 0, .. } => LSS_SILENT,
            Fault::LssSilent { .. } => LSS_NOISY,
            Fault::Refused(_) => OUT_OF_RANGE,
            Fault::Panic(_) => INTERNAL_FAULT,
            _ => PORT_CLOSED,
        }
    }
}

/// What the controller runs with.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    pub timing: LinkTiming,
    pub dialect: Dialect,
    /// With no valid path from the ICU within this long, stop.
    pub path_timeout: Duration,
    /// The controller's model of the robot: every download and every target is checked
    /// against it first.
    pub workspace: Workspace,
    /// Fault injection for tests: panic after this many moves (the safe state must follow).
    pub panic_after_moves: Option<u64>,
}

/// How the run went.
#[derive(Debug, Clone, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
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

/// A status frame to the ICU.
pub fn status<L: Links>(links: &mut L, kind: StatusKind, p: &Pose) -> Result<(), L::Error> {
    let f = StatusFrame {
        kind,
        x_mm: libm::round(p.x_mm) as i16,
        y_mm: libm::round(p.y_mm) as i16,
        r_deg: libm::round(p.heading_rad.to_degrees()) as i16,
    };
    links.icu_write(&f.encode())
}

/// Path downloads as they arrive on the ICU line; malformed ones are logged and the decoder
/// resyncs. A whole one is acknowledged (App. G: one byte when all points are in) only once
/// [`take`] has checked it against the workspace.
pub struct PathInbox {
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
    pub fn poll<L: Links>(
        &mut self,
        links: &mut L,
        report: &mut FollowReport,
        log: &mut dyn FollowSink,
    ) -> Result<Option<Vec<PathPoint>>, L::Error> {
        let n = links.icu_read(&mut self.buf)?;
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
pub fn take<L: Links>(
    links: &mut L,
    workspace: &Workspace,
    sup: &mut Supervisor,
    p: &[PathPoint],
    report: &mut FollowReport,
    log: &mut dyn FollowSink,
) -> Result<bool, L::Error> {
    if let Err((k, why)) = path_in_workspace(workspace, p) {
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
        status(links, StatusKind::KarelError(PATH_OUT_OF_REACH), &at)?;
        return Ok(false);
    }
    links.icu_write(&[PATH_ACK])?;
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

/// 1. The first path (App. G `icu_points`): waits for a download the workspace admits.
pub fn first_path<L: Links>(
    links: &mut L,
    s: &Settings,
    sup: &mut Supervisor,
    paths: &mut PathInbox,
    report: &mut FollowReport,
    log: &mut dyn FollowSink,
) -> Result<(), Fault<L::Error>> {
    let t0 = links.now();
    loop {
        if let Some(p) = paths.poll(links, report, log).map_err(Fault::Port)? {
            if take(links, &s.workspace, sup, &p, report, log).map_err(Fault::Port)? {
                return Ok(());
            }
        }
        if links.now().saturating_sub(t0) > s.path_timeout {
            return Err(Fault::NoPath(s.path_timeout));
        }
        links.pause();
    }
}

/// 2–5. The supervisor's loop, to the job's end (`report.end` says which) or a fault.
#[allow(clippy::too_many_arguments)]
pub fn follow<L: Links, R: MotionInterface<Error = L::Error>>(
    s: &Settings,
    links: &mut L,
    robot: &mut R,
    sup: &mut Supervisor,
    paths: &mut PathInbox,
    report: &mut FollowReport,
    log: &mut dyn FollowSink,
) -> Result<(), Fault<L::Error>> {
    let timing = s.timing;
    let mut link = ControllerLink::new(s.dialect, timing);
    let mut workspace = s.workspace;
    let (mut last_target, _) = robot.pose()?;
    // The controller's model of the robot's solver, from where the robot is: every target
    // is admitted by it before it is commanded, so the robot never has to refuse one.
    workspace.begin(last_target.x_mm, last_target.y_mm, last_target.heading_rad);
    let mut buf = [0u8; 64];
    let t0 = links.now();
    let since = |links: &L| links.now().saturating_sub(t0);
    link.start(since(links));
    // Modes 1 and 3 after no_crack: the ICU decides; if it sends nothing, the job is over.
    let mut waiting_since: Option<Duration> = None;
    loop {
        match paths.poll(links, report, log) {
            Ok(Some(p)) => {
                take(links, &s.workspace, sup, &p, report, log).map_err(Fault::Port)?;
            }
            Ok(None) => {}
            // The ICU ended the job while the RPS, at rest, waited for its answer.
            Err(e) if L::closed(&e) && sup.state() == State::AwaitingUpdate => {
                report.end =
                    "the ICU closed its line while the RPS waited for a path: stopped".into();
                log.line(&report.end);
                return Ok(());
            }
            Err(e) => return Err(Fault::Port(e)),
        }
        if sup.state() == State::AwaitingUpdate {
            let at = *waiting_since.get_or_insert_with(|| links.now());
            if links.now().saturating_sub(at) > s.path_timeout {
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
            if let Some(b) = link.request(since(links)) {
                links.lss_write(&[b]).map_err(Fault::Port)?;
            }
            let n = links.lss_read(&mut buf).map_err(Fault::Port)?;
            let mut fault = false;
            for &b in &buf[..n] {
                if let Some(e) = link.on_byte(b, since(links)) {
                    fault |= note_link(&e, report, log);
                }
            }
            match link.poll(since(links)) {
                Some(LinkEvent::Reading { reading, .. }) => break Some(reading),
                Some(LinkEvent::Silent {
                    timeouts, dropped, ..
                }) => {
                    return Err(Fault::LssSilent {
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
            links.pause();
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
                status(links, status_kind(sig.kind), &sig.at).map_err(Fault::Port)?;
                report.signals.push(format!("{:?}", sig.kind));
            }
            match step.command {
                Next::Move(target) => {
                    let before = workspace;
                    let moved = workspace
                        .admit(target.x_mm, target.y_mm, target.heading_rad)
                        .map_err(|e| {
                            Fault::Refused(format!(
                                "outside the controller's workspace, not commanded: {e}"
                            ))
                        })
                        .and_then(|()| robot.move_to(&target));
                    if moved.is_err() {
                        // Not taken: the model stays where the robot is.
                        workspace = before;
                    }
                    match moved {
                        Ok(()) => {
                            report.moves += 1;
                            last_target = target;
                            log.moved(&target, sup.state());
                            status(links, StatusKind::Update, &target).map_err(Fault::Port)?;
                            if s.panic_after_moves == Some(report.moves) {
                                panic!(
                                    "injected after {} moves (--inject-panic-after-moves)",
                                    report.moves
                                );
                            }
                        }
                        Err(Fault::Refused(why)) => {
                            // A search point out of reach ends that side of the search (App. G);
                            // anywhere else a refusal is a fault.
                            log.line(&format!("target refused: {why}"));
                            match sup.refused(&cycle) {
                                Some(s) => {
                                    step = s;
                                    continue;
                                }
                                None => return Err(Fault::Refused(why)),
                            }
                        }
                        Err(e) => return Err(e),
                    }
                }
                Next::Wait => {}
                Next::Hold => {
                    // At the end of the crack the moves already issued still seal it: let
                    // the robot finish them (at most 5 s), then hold. Holding at once left the
                    // tool up to two steps (~15–30 mm) short of the crack's end.
                    if sup.state() == State::Ended(End::EndOfCrack) {
                        let t_end = links.now();
                        while robot.pose()?.1 > 0
                            && links.now().saturating_sub(t_end) < Duration::from_secs(5)
                        {
                            links.pause();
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

/// The safe state after a fault: hold, and tell the ICU what happened (its code, where the
/// tool stands). Logged; true if the robot took the hold.
pub fn safe_state<L: Links, R: MotionInterface<Error = L::Error>>(
    fault: &Fault<L::Error>,
    describe: &str,
    links: &mut L,
    robot: &mut R,
    start: Pose,
    log: &mut dyn FollowSink,
) -> bool {
    let held = robot.hold().is_ok();
    let at = robot.pose().map(|p| p.0).unwrap_or(start);
    let _ = status(links, StatusKind::KarelError(fault.code()), &at);
    log.line(&format!(
        "fault: {describe}; motion {}",
        if held { "held" } else { "not reachable" }
    ));
    held
}

/// The fault's words for the log, as `acsm follow` prints its errors.
impl<E: core::fmt::Display> core::fmt::Display for Fault<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Fault::Port(e) => write!(f, "{e}"),
            Fault::NoPath(d) => write!(f, "no valid path from the ICU within {d:?}"),
            Fault::LssSilent {
                ms,
                timeouts,
                dropped,
            } => write!(
                f,
                "the LSS was silent or unreadable: no usable reading for {ms} ms ({timeouts} timeouts, {dropped} bytes dropped)"
            ),
            Fault::Refused(why) => write!(f, "the robot refused a target: {why}; motion held"),
            Fault::Robot(why) => write!(f, "the robot link: {why}"),
            Fault::Panic(why) => write!(f, "an internal fault (a panic: {why}); motion held"),
        }
    }
}
