//! The controller itself on its target (issue #15, item 5): `acsm follow`'s loop, on QEMU's
//! `mps2-an386` Cortex-M4F, with its three links on the board's UARTs — UART0 the ICU,
//! UART1 the LSS, UART2 the robot's motion link (`docs/protocols.md`) — and the no_std
//! codecs of `acsm-karel` and the supervisor of `acsm-core` between them. With QEMU's
//! `-serial` on the pseudo-terminals of `acsm rig` (arm, slide, crack, LSS) and of an ICU
//! end, it follows a crack end to end (`scripts/m4f_rig.sh`).
//!
//! What it does is `acsm follow`'s loop itself (`acsm_rps::controller`, the one copy): wait for
//! a path download (checked against the workspace, then acknowledged), then read the LSS by
//! its handshake, ask the robot for its pose, step the supervisor, admit each target to the
//! workspace model before commanding it, and send every signal and move to the ICU as status
//! frames. A silent LSS, a refused target or a robot that does not answer holds the robot
//! and tells the ICU (the same codes); so does a panic (the panic handler below, where the
//! host has its unwinding boundary). At the end it prints a summary through semihosting and
//! exits 0, or 1 on a fault.
//!
//! Time is SysTick's: with QEMU running free (no `-icount`) its 25 MHz clock follows the
//! host's, so the link's timeouts and guard times are the real ones the rig sees.
#![no_std]
#![no_main]

extern crate alloc;

use acsm_core::supervisor::{Mode, Supervisor};
use acsm_karel::lss::Dialect;
use acsm_rps::controller::{
    self, FollowReport, FollowSink, Line, Links, MotionLink, PathInbox, Settings,
};
use acsm_rps::defaults::{PATH_TIMEOUT, link_timing, supervisor};
use acsm_rps::workspace::{Workspace, default_limits};
use alloc::string::ToString;
use core::sync::atomic::{AtomicU32, Ordering};
use core::time::Duration;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use embedded_alloc::LlffHeap as Heap;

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

/// A panic (a bug) still holds the robot and tells the ICU, as `acsm follow`'s unwinding
/// boundary does (issue #11): `HOLD` on the motion line and an `INTERNAL_FAULT` status
/// frame, written without the heap, then the panic's words and a non-zero exit.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    Uart::at(MOTION_UART).write_all(b"HOLD\n");
    let frame = acsm_karel::icu::StatusFrame {
        kind: acsm_karel::icu::StatusKind::KarelError(acsm_rps::signals::INTERNAL_FAULT),
        x_mm: 0,
        y_mm: 0,
        r_deg: 0,
    };
    Uart::at(ICU_UART).write_all(&frame.encode());
    hprintln!("m4f controller: panic: {}; motion held", info);
    linger();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

/// The board's UARTs the links are on (MPS2 AN386 memory map).
const ICU_UART: usize = 0x4000_4000;
const LSS_UART: usize = 0x4000_5000;
const MOTION_UART: usize = 0x4000_6000;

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

/// A pause before the emulator exits: the last bytes written (the hold, the ICU's fault or
/// end_crack) are in the pseudo-terminals' buffers, and a reader that has not taken them
/// when QEMU closes its side loses them (`M4F_PANIC_AFTER=20 scripts/m4f_rig.sh`: the ICU
/// missed code 1005 once in six, session 16). 300 ms by the board's clock, bounded by a
/// spin count should the clock not run (a panic inside its interrupt).
fn linger() {
    let t0 = now();
    let mut spins = 0u32;
    while since(t0) < Duration::from_millis(300) && spins < 50_000_000 {
        spins += 1;
        cortex_m::asm::nop();
    }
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

/// A UART never fails; the board has no way to tell a closed line.
#[derive(Debug)]
struct NoError;

impl core::fmt::Display for NoError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("a UART")
    }
}

/// UART0 the ICU's line, UART1 the LSS's; SysTick the clock.
struct Uarts {
    icu: Uart,
    lss: Uart,
}

impl Links for Uarts {
    type Error = NoError;
    fn icu_read(&mut self, buf: &mut [u8]) -> Result<usize, NoError> {
        Ok(self.icu.read(buf))
    }
    fn icu_write(&mut self, bytes: &[u8]) -> Result<(), NoError> {
        self.icu.write_all(bytes);
        Ok(())
    }
    fn lss_read(&mut self, buf: &mut [u8]) -> Result<usize, NoError> {
        Ok(self.lss.read(buf))
    }
    fn lss_write(&mut self, bytes: &[u8]) -> Result<(), NoError> {
        self.lss.write_all(bytes);
        Ok(())
    }
    fn now(&self) -> Duration {
        now()
    }
    fn closed(_: &NoError) -> bool {
        false
    }
}

/// UART2, the robot's motion link (`docs/protocols.md`), and SysTick.
struct MotionUart(Uart);

impl Line for MotionUart {
    type Error = NoError;
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, NoError> {
        Ok(self.0.read(buf))
    }
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), NoError> {
        self.0.write_all(bytes);
        Ok(())
    }
    fn now(&self) -> Duration {
        now()
    }
    fn pause(&mut self, d: Duration) {
        let until = now() + d;
        while now() < until {}
    }
}

/// The controller's log lines, through semihosting.
struct Semihosting;

impl FollowSink for Semihosting {
    fn line(&mut self, text: &str) {
        hprintln!("m4f controller: {}", text);
    }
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

    let mut links = Uarts {
        icu: Uart::at(ICU_UART),
        lss: Uart::at(LSS_UART),
    };
    let motion = Uart::at(MOTION_UART);
    for u in [&links.icu, &links.lss, &motion] {
        u.init();
    }
    let mut robot = MotionLink::new(MotionUart(motion));
    // `acsm follow`'s defaults (a host test holds them equal to its configuration's).
    let s = Settings {
        timing: link_timing(),
        dialect: Dialect::Gmf,
        path_timeout: PATH_TIMEOUT,
        workspace: Workspace::new(default_limits()),
        // A test's fault injection (`scripts/m4f_rig.sh` with `M4F_PANIC_AFTER=N`).
        panic_after_moves: option_env!("ACSM_PANIC_AFTER_MOVES").and_then(|n| n.parse().ok()),
    };
    let mut sup = Supervisor::new(supervisor(MODE));
    let mut paths = PathInbox::default();
    let mut report = FollowReport::default();
    let log = &mut Semihosting;
    let t0 = now();

    // The same loop as `acsm follow`'s: the first path, then the supervisor's loop; a fault
    // holds the robot and tells the ICU.
    let result = controller::first_path(&mut links, &s, &mut sup, &mut paths, &mut report, log)
        .and_then(|()| {
            controller::follow(
                &s,
                &mut links,
                &mut robot,
                &mut sup,
                &mut paths,
                &mut report,
                log,
            )
        });
    if let Err(e) = &result {
        let start = sup.path().start();
        controller::safe_state(e, &e.to_string(), &mut links, &mut robot, start, log);
    }
    hprintln!(
        "m4f controller (Mode {}): {}; {} paths, {} path errors, {} readings, {} moves, {} LSS timeouts, {} LSS bytes dropped, {:.1} s",
        MODE as u8,
        if result.is_ok() {
            report.end.as_str()
        } else {
            "fault"
        },
        report.paths,
        report.path_errors,
        report.readings,
        report.moves,
        report.lss_timeouts,
        report.lss_dropped,
        since(t0).as_secs_f64()
    );
    linger();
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
