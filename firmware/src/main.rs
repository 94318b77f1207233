//! The control core on its target (issue #15). On QEMU's `mps2-an386` (a Cortex-M4 with the
//! single-precision FPU) this replays the host's fixtures (`fixtures/m4f/mode{1,2,3}.bin`,
//! written by `cargo run -p acsm-sim --example m4f_fixtures`) through the whole control
//! cycle — 512-point profile → detector → saturation and filter → the supervisor's step in
//! its mode (the tracker in Mode 2) → slide/IK — checks every output against the host's,
//! and counts each stage's instructions.
//!
//! The count: under `-icount shift=0` QEMU runs one instruction per nanosecond of virtual
//! time, and SysTick counts the 25 MHz processor clock of the board in that time, so a tick
//! is 40 instructions; a loop of known length checks the ratio first. It counts
//! instructions, not cycles: QEMU models no pipeline, wait states, cache or flash latency.
//! On a real Cortex-M4F most instructions take one cycle; loads, branches taken and
//! divisions take two or more, so cycles run somewhat above the count.
//!
//! Prints through semihosting and exits 0 when every output matches, 1 otherwise.
#![no_std]
#![no_main]

use acsm_core::cycle::Stage;
use acsm_core::cycle::fixture::{NAMES, OUTPUTS, Reader, Record, control_cycle, differ, flatten};
use acsm_core::detector::{DetectorConfig, MAX_POINTS, Method, Scratch, detect_with};
use acsm_core::path::{CAPACITY, Waypoint};
use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use panic_semihosting as _;

static FIXTURES: [(&str, &[u8]); 3] = [
    ("mode1", include_bytes!("../../fixtures/m4f/mode1.bin")),
    ("mode2", include_bytes!("../../fixtures/m4f/mode2.bin")),
    ("mode3", include_bytes!("../../fixtures/m4f/mode3.bin")),
];

/// Outputs may differ by this much (mm, rad) and still match. The target computes in the
/// same IEEE-754 arithmetic as the host (hardware f32, software f64, the same `libm`), so
/// the replay is expected to match to the last bit; this is the stated bound.
const TOLERANCE: f64 = 1e-9;

/// Cycles replayed per fixture: all of them, or a few for an instruction trace.
#[cfg(not(feature = "profile"))]
const REPLAYED: u32 = u32::MAX;
#[cfg(feature = "profile")]
const REPLAYED: u32 = 12;

/// The most cycles a fixture holds.
const MAX_CYCLES: usize = 256;

/// SysTick's current value: it counts down from 2²⁴ − 1.
fn now() -> u32 {
    SYST::get_current()
}

fn ticks(from: u32, to: u32) -> u32 {
    from.wrapping_sub(to) & 0x00FF_FFFF
}

/// `n` turns of a two-instruction loop (subs, bne): 2n instructions. Never inlined: a trace
/// names it, and `scripts/m4f_profile.py` leaves it out (inlined into `main`, its 2 M
/// instructions were counted as the firmware's own loop).
#[inline(never)]
fn spin(n: u32) {
    // SAFETY: a register countdown; touches no memory.
    unsafe {
        core::arch::asm!("1:", "subs {0}, #1", "bne 1b", inout(reg) n => _, options(nomem, nostack));
    }
}

/// Median and maximum of the first `n` values (sorts them).
fn median_max(v: &mut [u32]) -> (u32, u32) {
    if v.is_empty() {
        return (0, 0);
    }
    v.sort_unstable();
    (v[v.len() / 2], v[v.len() - 1])
}

struct Costs {
    n: usize,
    lss: [u32; MAX_CYCLES],
    supervisor: [u32; MAX_CYCLES],
    slide: [u32; MAX_CYCLES],
    whole: [u32; MAX_CYCLES],
    detect: [u32; MAX_CYCLES],
    floor: [u32; MAX_CYCLES],
    /// The gradient method (the detector before issue #16), on the same profile.
    gradient: [u32; MAX_CYCLES],
}

#[entry]
fn main() -> ! {
    let mut cp = cortex_m::Peripherals::take().unwrap();
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();

    // The clock against a loop of known length (2 000 000 instructions).
    let t0 = now();
    spin(1_000_000);
    let calib = ticks(t0, now());
    let per_tick = 2_000_000.0 / calib as f64;
    hprintln!(
        "m4f: SysTick {} ticks for 2000000 instructions: {:.2} instructions a tick",
        calib,
        per_tick
    );
    let instr = |t: u32| (t as f64 * per_tick) as u32;

    let mut heights = [0f32; MAX_POINTS];
    let mut path = [Waypoint {
        x_mm: 0.0,
        y_mm: 0.0,
        heading_rad: 0.0,
    }; CAPACITY];
    let det = DetectorConfig::default();
    // The detector's working arrays, kept as the pipeline keeps its own.
    let mut scratch = Scratch::new();
    let gradient = DetectorConfig {
        method: Method::Gradient,
        ..det
    };
    let mut failed = 0u32;
    let mut costs = Costs {
        n: 0,
        lss: [0; MAX_CYCLES],
        supervisor: [0; MAX_CYCLES],
        slide: [0; MAX_CYCLES],
        whole: [0; MAX_CYCLES],
        detect: [0; MAX_CYCLES],
        floor: [0; MAX_CYCLES],
        gradient: [0; MAX_CYCLES],
    };
    for (name, bytes) in FIXTURES {
        let mut r = match Reader::new(bytes) {
            Ok(r) => r,
            Err(e) => {
                hprintln!("m4f: {}: not a fixture: {:?}", name, e);
                failed += 1;
                continue;
            }
        };
        let mut cc = control_cycle(r.mode).unwrap();
        let (mut cycles, mut mismatched, mut moves) = (0u32, 0u32, 0u32);
        costs.n = 0;
        while let Some(rec) = r.next(&mut heights, &mut path) {
            if cycles >= REPLAYED {
                break;
            }
            match rec {
                Err(e) => {
                    hprintln!("m4f: {}: broken record: {:?}", name, e);
                    failed += 1;
                    break;
                }
                Ok(Record::Teach(p)) => {
                    cc.supervisor.teach(&p);
                }
                Ok(Record::Path(n)) => {
                    let _ = cc.supervisor.path_received(&path[..n]);
                }
                Ok(Record::Cycle { sensed, expected }) => {
                    let h = &heights[..r.points];
                    let mut marks = [0u32; 3];
                    let start = now();
                    let out = cc.step_marked(h, r.spacing_mm, &sensed, &mut |s| {
                        marks[s as usize] = now();
                    });
                    let end = now();
                    let out = match out {
                        Ok(o) => flatten(&o),
                        Err(e) => {
                            hprintln!("m4f: {} cycle {}: {:?}", name, cycles, e);
                            failed += 1;
                            break;
                        }
                    };
                    // The detector alone (it keeps no state), and one plain pass over the
                    // profile: the floor a cycle is measured against.
                    // (An instruction trace is of the cycle alone.)
                    let reference = !cfg!(feature = "profile");
                    let d0 = now();
                    let d = reference.then(|| detect_with(&mut scratch, &det, h, r.spacing_mm));
                    let d1 = now();
                    let sum = h.iter().fold(0f32, |a, &v| a + v);
                    let f1 = now();
                    let g =
                        reference.then(|| detect_with(&mut scratch, &gradient, h, r.spacing_mm));
                    let g1 = now();
                    let _ = core::hint::black_box((d, sum, g));
                    let k = costs.n;
                    if k < MAX_CYCLES {
                        let lss_end = marks[Stage::Lss as usize];
                        let sup_end = marks[Stage::Supervisor as usize];
                        costs.lss[k] = instr(ticks(start, lss_end));
                        costs.supervisor[k] = instr(ticks(lss_end, sup_end));
                        costs.slide[k] = instr(ticks(sup_end, end));
                        costs.whole[k] = instr(ticks(start, end));
                        costs.detect[k] = instr(ticks(d0, d1));
                        costs.floor[k] = instr(ticks(d1, f1));
                        costs.gradient[k] = instr(ticks(f1, g1));
                        costs.n += 1;
                    }
                    let mask = differ(&out, &expected, TOLERANCE);
                    if mask != 0 {
                        mismatched += 1;
                        if mismatched <= 3 {
                            for j in 0..OUTPUTS {
                                if mask & (1 << j) != 0 {
                                    hprintln!(
                                        "m4f: {} cycle {}: {} = {} on the target, {} on the host",
                                        name,
                                        cycles,
                                        NAMES[j],
                                        out[j],
                                        expected[j]
                                    );
                                }
                            }
                        }
                    }
                    moves += (out[7] == 0.0) as u32;
                    cycles += 1;
                }
            }
        }
        failed += mismatched;
        let n = costs.n;
        let (lss, lss_max) = median_max(&mut costs.lss[..n]);
        let (sup, sup_max) = median_max(&mut costs.supervisor[..n]);
        let (sl, sl_max) = median_max(&mut costs.slide[..n]);
        let (whole, whole_max) = median_max(&mut costs.whole[..n]);
        let (dt, dt_max) = median_max(&mut costs.detect[..n]);
        let (fl, _) = median_max(&mut costs.floor[..n]);
        let (gr, gr_max) = median_max(&mut costs.gradient[..n]);
        hprintln!(
            "m4f: {} (Mode {}): {} cycles, {} moves, {} outputs differ from the host's",
            name,
            r.mode.number(),
            cycles,
            moves,
            mismatched
        );
        hprintln!(
            "m4f: {} instructions median/max: cycle {}/{}, lss {}/{} (detector {}/{}; the gradient method {}/{}), supervisor {}/{}, slide {}/{}; profile read once {}; cycle/read {:.1}",
            name,
            whole,
            whole_max,
            lss,
            lss_max,
            dt,
            dt_max,
            gr,
            gr_max,
            sup,
            sup_max,
            sl,
            sl_max,
            fl,
            whole as f64 / fl.max(1) as f64
        );
    }
    if failed == 0 {
        hprintln!("m4f: every output matches the host's");
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("m4f: {} failures", failed);
        debug::exit(debug::EXIT_FAILURE);
    }
    loop {}
}
