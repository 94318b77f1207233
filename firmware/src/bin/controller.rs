//! The controller itself on its target (issue #15, item 5): `acsm follow`'s loop, on QEMU's
//! `mps2-an386` Cortex-M4F, with its three links on the board's UARTs — UART0 the ICU,
//! UART1 the LSS, UART2 the robot's motion link (`docs/protocols.md`) — and the no_std
//! codecs of `acsm-karel` and the supervisor of `acsm-core` between them. With QEMU's
//! `-serial` on the pseudo-terminals of `acsm rig` (arm, slide, crack, LSS) and of an ICU
//! end, it follows a crack end to end (`scripts/m4f_rig.sh`).
//!
//! What it does, as `crates/acsm-rps/src/follow.rs` does it (that is the reference; this is
//! the same loop on bare metal): wait for a path download (checked against the workspace,
//! then acknowledged), then read the LSS by its handshake, ask the robot for its pose, step
//! the supervisor, admit each target to its own workspace model before commanding it, and
//! send every signal and move to the ICU as status frames. A silent LSS, a refused target or
//! a robot that does not answer holds the robot and tells the ICU (the same codes). At the
//! end it prints a summary through semihosting and exits 0, or 1 on a fault.
//!
//! Time is SysTick's: with QEMU running free (no `-icount`) its 25 MHz clock follows the
//! host's, so the link's timeouts and guard times are the real ones the rig sees.
#![no_std]
#![no_main]

extern crate alloc;

use acsm_core::geometry::Pose;
use acsm_core::path::Waypoint;
use acsm_core::supervisor::{Command as Next, Cycle, End, Mode, State, Supervisor};
use acsm_karel::icu::{PATH_ACK, PathDecoder, PathEvent, PathPoint, StatusFrame, StatusKind};
use acsm_karel::lss::{ControllerLink, Dialect, LinkEvent, LssReading};
use acsm_karel::motion::{Command, LineDecoder, Reply};
use acsm_rps::defaults::{PATH_TIMEOUT, link_timing, supervisor};
use acsm_rps::signals::{
    LSS_NOISY, LSS_SILENT, OUT_OF_RANGE, PATH_OUT_OF_REACH, PORT_CLOSED, status_kind,
};
use acsm_rps::workspace::{Workspace, default_limits, path_in_workspace};
use alloc::vec::Vec;
use core::sync::atomic::{AtomicU32, Ordering};
use core::time::Duration;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use embedded_alloc::LlffHeap as Heap;
use panic_semihosting as _;

/// `acsm-karel`'s codecs keep lines and paths on the heap (a few hundred bytes live at a
/// time).
#[global_allocator]
static HEAP: Heap = Heap::empty();
const HEAP_BYTES: usize = 64 * 1024;

/// The control mode (§4.8), chosen when the firmware is built: `ACSM_MODE=1|2|3` (default
/// 2, the supervisor's default).
const MODE: Mode = match option_env!("ACSM_MODE") {
    Some(m) if m.len() == 1 && m.as_bytes()[0] == b'1' => Mode::PathVerified,
    Some(m) if m.len() == 1 && m.as_bytes()[0] == b'3' => Mode::LssWithVssDirection,
    _ => Mode::Lss,
};
/// The robot answers every command within this long.
const REPLY_TIMEOUT: Duration = Duration::from_millis(500);

// ---- Time: SysTick at 1 kHz -------------------------------------------------------------

static MILLIS: AtomicU32 = AtomicU32::new(0);
/// The board's processor clock (mps2-an386: 25 MHz).
const CLOCK_HZ: u32 = 25_000_000;

#[exception]
fn SysTick() {
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

fn now() -> Duration {
    // The millisecond count and the counter within it, read together with interrupts off: a
    // reload since the last interrupt (SysTick pending) is a millisecond the count has not
    // taken yet.
    cortex_m::interrupt::free(|_| {
        let mut ms = MILLIS.load(Ordering::Relaxed);
        let left = cortex_m::peripheral::SYST::get_current();
        if cortex_m::peripheral::SCB::is_pendst_pending() {
            ms += 1;
            // The counter may have reloaded after the pending bit was read.
            let left = cortex_m::peripheral::SYST::get_current();
            return at(ms, left);
        }
        at(ms, left)
    })
}

/// Time since `t` (never negative).
fn since(t: Duration) -> Duration {
    now().saturating_sub(t)
}

fn at(ms: u32, left: u32) -> Duration {
    let within = (CLOCK_HZ / 1000 - 1 - left) as u64 * 1_000_000_000 / CLOCK_HZ as u64;
    Duration::from_millis(ms as u64) + Duration::from_nanos(within)
}

// ---- The board's UARTs (ARM CMSDK APB UART) ---------------------------------------------

/// One CMSDK APB UART: DATA at 0, STATE at 4 (bit 0 transmit full, bit 1 receive full),
/// CTRL at 8 (bit 0 transmit, bit 1 receive enabled), BAUDDIV at 0x10.
struct Uart {
    base: usize,
}

impl Uart {
    /// UART0–2 of the MPS2 board (AN386 memory map).
    const fn at(base: usize) -> Self {
        Self { base }
    }

    fn reg(&self, off: usize) -> *mut u32 {
        (self.base + off) as *mut u32
    }

    fn init(&self) {
        // SAFETY: the UART's own registers, memory-mapped on this board; nothing else
        // touches them.
        unsafe {
            // 25 MHz / 5208 ≈ 4800 baud (QEMU paces nothing by it; a board would).
            core::ptr::write_volatile(self.reg(0x10), CLOCK_HZ / 4800);
            core::ptr::write_volatile(self.reg(0x08), 0b11);
        }
    }

    fn read(&self, buf: &mut [u8]) -> usize {
        let mut n = 0;
        // SAFETY: as in `init`.
        unsafe {
            while n < buf.len() && core::ptr::read_volatile(self.reg(0x04)) & 2 != 0 {
                buf[n] = core::ptr::read_volatile(self.reg(0x00)) as u8;
                n += 1;
            }
        }
        n
    }

    fn write_all(&self, bytes: &[u8]) {
        for &b in bytes {
            // SAFETY: as in `init`.
            unsafe {
                while core::ptr::read_volatile(self.reg(0x04)) & 1 != 0 {}
                core::ptr::write_volatile(self.reg(0x00), b as u32);
            }
        }
    }
}

// ---- The links --------------------------------------------------------------------------

#[derive(Debug)]
enum Fault {
    LssSilent { dropped: u32 },
    Refused,
    RobotSilent,
}

struct Robot {
    uart: Uart,
    lines: LineDecoder,
}

impl Robot {
    fn call(&mut self, c: Command) -> Result<Reply, Fault> {
        self.uart.write_all(c.encode().as_bytes());
        let deadline = now() + REPLY_TIMEOUT;
        let mut buf = [0u8; 64];
        loop {
            let n = self.uart.read(&mut buf);
            let mut reply = None;
            self.lines.replies_each(&buf[..n], |r| {
                reply.get_or_insert(r);
            });
            match reply {
                Some(Ok(r)) => return Ok(r),
                Some(Err(_)) => return Err(Fault::RobotSilent),
                None if now() > deadline => return Err(Fault::RobotSilent),
                None => {}
            }
        }
    }

    fn pose(&mut self) -> Result<(Pose, u32), Fault> {
        match self.call(Command::Pos)? {
            Reply::Pos {
                x_mm,
                y_mm,
                heading_deg,
                pending,
            } => Ok((Pose::new(x_mm, y_mm, heading_deg.to_radians()), pending)),
            _ => Err(Fault::RobotSilent),
        }
    }

    /// A move, waiting while two are pending (a third blocks, §4.7.1).
    fn move_to(&mut self, p: &Pose) -> Result<(), Fault> {
        let c = Command::Move {
            x_mm: p.x_mm,
            y_mm: p.y_mm,
            heading_deg: p.heading_rad.to_degrees(),
        };
        loop {
            match self.call(c)? {
                Reply::Ok => return Ok(()),
                Reply::Busy => {
                    let until = now() + Duration::from_millis(1);
                    while now() < until {}
                }
                Reply::Err(_) => return Err(Fault::Refused),
                _ => return Err(Fault::RobotSilent),
            }
        }
    }
}

fn status(icu: &Uart, kind: StatusKind, p: &Pose) {
    let f = StatusFrame {
        kind,
        x_mm: libm::round(p.x_mm) as i16,
        y_mm: libm::round(p.y_mm) as i16,
        r_deg: libm::round(p.heading_rad.to_degrees()) as i16,
    };
    icu.write_all(&f.encode());
}

/// Takes a checked download (acknowledged) or refuses it (status code 1006 at the point).
fn take(icu: &Uart, sup: &mut Supervisor, p: &[PathPoint]) -> bool {
    if let Err((k, why)) = path_in_workspace(&Workspace::new(default_limits()), p) {
        hprintln!(
            "m4f controller: ICU path of {} points refused, not acknowledged: point {}: {}",
            p.len(),
            k,
            why
        );
        let at = Pose::new(
            p[k].x_mm as f64,
            p[k].y_mm as f64,
            (p[k].phi_deg as f64).to_radians(),
        );
        status(icu, StatusKind::KarelError(PATH_OUT_OF_REACH), &at);
        return false;
    }
    icu.write_all(&[PATH_ACK]);
    let points: Vec<Waypoint> = p
        .iter()
        .map(|q| Waypoint::from_wire(q.x_mm, q.y_mm, q.phi_deg))
        .collect();
    match sup.path_received(&points) {
        Ok(u) => {
            hprintln!("m4f controller: a path of {} points: {:?}", p.len(), u);
            true
        }
        Err(e) => {
            hprintln!(
                "m4f controller: a path of {} points refused: {:?}",
                p.len(),
                e
            );
            false
        }
    }
}

fn poll_path(icu: &Uart, dec: &mut PathDecoder, errors: &mut u32) -> Option<Vec<PathPoint>> {
    let mut buf = [0u8; 64];
    let n = icu.read(&mut buf);
    let mut got = None;
    dec.feed_each(&buf[..n], |e| match e {
        PathEvent::Path(p) => got = Some(p),
        PathEvent::Error(_) => *errors += 1,
    });
    got
}

#[derive(Default)]
struct Report {
    moves: u32,
    readings: u32,
    timeouts: u32,
    dropped: u32,
    path_errors: u32,
    paths: u32,
}

#[entry]
fn main() -> ! {
    {
        use core::mem::MaybeUninit;
        static mut ARENA: [MaybeUninit<u8>; HEAP_BYTES] = [MaybeUninit::uninit(); HEAP_BYTES];
        // SAFETY: called once, before the first allocation; the arena is used by nothing
        // else.
        unsafe { HEAP.init(core::ptr::addr_of_mut!(ARENA) as usize, HEAP_BYTES) }
    }
    let mut cp = cortex_m::Peripherals::take().unwrap();
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(CLOCK_HZ / 1000 - 1);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();

    let icu = Uart::at(0x4000_4000);
    let lss = Uart::at(0x4000_5000);
    let mut robot = Robot {
        uart: Uart::at(0x4000_6000),
        lines: LineDecoder::default(),
    };
    for u in [&icu, &lss, &robot.uart] {
        u.init();
    }
    let mut report = Report::default();
    // `acsm follow`'s defaults (a host test holds them equal to its configuration's).
    let mut sup = Supervisor::new(supervisor(MODE));
    let mut paths = PathDecoder::default();

    // 1. The first path (App. G `icu_points`).
    let t0 = now();
    loop {
        if let Some(p) = poll_path(&icu, &mut paths, &mut report.path_errors) {
            report.paths += 1;
            if take(&icu, &mut sup, &p) {
                break;
            }
        }
        if since(t0) > PATH_TIMEOUT {
            hprintln!("m4f controller: no valid path from the ICU within 30 s");
            debug::exit(debug::EXIT_FAILURE);
        }
    }
    let start = sup.path().start();

    // 2–5. The supervisor's loop; a fault holds the robot and tells the ICU.
    let result = follow(&icu, &lss, &mut robot, &mut sup, &mut paths, &mut report);
    let end = match &result {
        Ok(end) => *end,
        Err(e) => {
            let held = robot.call(Command::Hold).is_ok();
            let at = robot.pose().map(|p| p.0).unwrap_or(start);
            let code = match e {
                Fault::LssSilent { dropped: 0 } => LSS_SILENT,
                Fault::LssSilent { .. } => LSS_NOISY,
                Fault::Refused => OUT_OF_RANGE,
                // The robot's link gave no answer: as `acsm follow` reports a port that
                // failed under it.
                Fault::RobotSilent => PORT_CLOSED,
            };
            status(&icu, StatusKind::KarelError(code), &at);
            hprintln!(
                "m4f controller: fault {:?}; motion {}",
                e,
                if held { "held" } else { "not reachable" }
            );
            "fault"
        }
    };
    hprintln!(
        "m4f controller (Mode {}): {}; {} paths, {} path errors, {} readings, {} moves, {} LSS timeouts, {} LSS bytes dropped, {:.1} s",
        MODE as u8,
        end,
        report.paths,
        report.path_errors,
        report.readings,
        report.moves,
        report.timeouts,
        report.dropped,
        since(t0).as_secs_f64()
    );
    debug::exit(if result.is_ok() {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Only without a debugger to exit to (a real board): wait there, the robot held.
    loop {
        cortex_m::asm::wfi();
    }
}

fn follow(
    icu: &Uart,
    lss: &Uart,
    robot: &mut Robot,
    sup: &mut Supervisor,
    paths: &mut PathDecoder,
    report: &mut Report,
) -> Result<&'static str, Fault> {
    let mut link = ControllerLink::new(Dialect::Gmf, link_timing());
    let mut workspace = Workspace::new(default_limits());
    let (mut last_target, _) = robot.pose()?;
    // The model of the robot's own solver, from where the robot is: every target is
    // admitted by it before it is commanded.
    workspace.begin(last_target.x_mm, last_target.y_mm, last_target.heading_rad);
    let mut buf = [0u8; 16];
    let t0 = now();
    link.start(since(t0));
    let mut waiting_since: Option<Duration> = None;
    loop {
        if let Some(p) = poll_path(icu, paths, &mut report.path_errors) {
            report.paths += 1;
            take(icu, sup, &p);
        }
        if sup.state() == State::AwaitingUpdate {
            let since = *waiting_since.get_or_insert_with(now);
            if now().saturating_sub(since) > PATH_TIMEOUT {
                return Ok("no updated path from the ICU: stopped");
            }
        } else {
            waiting_since = None;
        }
        // A reading by the handshake: used only if it answers its request.
        let reading = loop {
            if let Some(b) = link.request(since(t0)) {
                lss.write_all(&[b]);
            }
            let n = lss.read(&mut buf);
            let mut fault = false;
            for &b in &buf[..n] {
                if let Some(e) = link.on_byte(b, since(t0)) {
                    fault |= note_link(&e, report);
                }
            }
            match link.poll(since(t0)) {
                Some(LinkEvent::Reading { reading, .. }) => break Some(reading),
                Some(LinkEvent::Silent { dropped, .. }) => {
                    return Err(Fault::LssSilent { dropped });
                }
                Some(e) => fault |= note_link(&e, report),
                None => {}
            }
            if fault {
                break None;
            }
        };
        // Motion is held while the LSS gives nothing usable.
        let Some(reading) = reading else { continue };
        report.readings += 1;
        let (pose, pending) = robot.pose()?;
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
            if let Some(sig) = step.signal {
                status(icu, status_kind(sig.kind), &sig.at);
            }
            match step.command {
                Next::Move(target) => {
                    let before = workspace;
                    let moved = match workspace.admit(target.x_mm, target.y_mm, target.heading_rad)
                    {
                        Ok(()) => robot.move_to(&target),
                        Err(_) => Err(Fault::Refused),
                    };
                    if moved.is_err() {
                        // Not taken: the model stays where the robot is.
                        workspace = before;
                    }
                    match moved {
                        Ok(()) => {
                            report.moves += 1;
                            last_target = target;
                            status(icu, StatusKind::Update, &target);
                        }
                        // A search point out of reach ends that side of the search (App. G).
                        Err(Fault::Refused) => match sup.refused(&cycle) {
                            Some(s) => {
                                step = s;
                                continue;
                            }
                            None => return Err(Fault::Refused),
                        },
                        Err(e) => return Err(e),
                    }
                }
                Next::Wait => {}
                Next::Hold => {
                    // The moves already issued still seal the crack's end (at most 5 s).
                    if sup.state() == State::Ended(End::EndOfCrack) {
                        let t_end = now();
                        while robot.pose()?.1 > 0 && since(t_end) < Duration::from_secs(5) {}
                    }
                    robot.call(Command::Hold)?;
                    return Ok(match sup.state() {
                        State::Ended(End::EndOfCrack) => "end of the crack: end_crack sent",
                        _ => "crack lost: no_crack sent",
                    });
                }
            }
            break;
        }
    }
}

/// Counts a link event that is not a reading; true if it was one.
fn note_link(e: &LinkEvent, report: &mut Report) -> bool {
    match e {
        LinkEvent::Timeout { .. } => report.timeouts += 1,
        LinkEvent::Dropped { count, .. } => report.dropped += *count as u32,
        _ => return false,
    }
    true
}
