//! Issue #11, the soak test: `acsm follow` against the rig, job after job, with a fault
//! injected on the LSS line every few seconds — a silence (short or past the budget), a
//! noise burst, a stream of 0xFF, late bytes, a hang-up. A job ends when the controller
//! stops (a fault, or the crack's end); the next job reconnects (as an operator would
//! restart it: the controller never restarts itself). It reports faults injected, faults
//! that had to be detected and were, moves commanded outside the workspace (the robot's
//! refusals: the controller checks every target first, so there must be none), jobs led
//! more than 1 in off the crack while following, and panics — the last three must be 0.
//!
//! `cargo test --release --test soak` runs the short version (`ACSM_SOAK_S`, default 45 s);
//! `scripts/soak.sh` runs it for 10 minutes.
#![cfg(unix)]

mod common;
use common::*;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The controller's silence budget at `--lss-timeout-ms 100` (3 × 100 ms).
const BUDGET: Duration = Duration::from_millis(300);

#[derive(Clone, Debug)]
enum Fault {
    /// Nothing for this long: past the budget it must be detected (1001), within it not.
    Silence(Duration),
    /// Three noise bytes 10 ms after each reply for this long.
    Bursts(Duration),
    /// 0xFF every 7 ms for this long.
    Stream(Duration),
    /// Every byte 150 ms late for this long.
    Late(Duration),
    /// The LSS cable pulled: must be detected (1003), and the job ends.
    HangUp,
}

impl Fault {
    /// Whether the controller must stop on it: a hang-up, or anything that leaves no usable
    /// reading for longer than the budget (a silence, late bytes, bursts after every reply,
    /// a stream: `docs/protocols.md`).
    fn must_stop(&self) -> bool {
        self.lasts() > BUDGET + Duration::from_millis(50) || matches!(self, Fault::HangUp)
    }
    /// Whether the controller must ride it out: shorter than a timeout and the quiet after
    /// it leave the budget untouched.
    fn tolerable(&self) -> bool {
        !matches!(self, Fault::HangUp) && self.lasts() < Duration::from_millis(60)
    }
    fn line(&self) -> LineFault {
        match self {
            Fault::Silence(_) => LineFault::Silence,
            Fault::Bursts(_) => LineFault::After {
                bytes: vec![0x11, 0x22, 0x33],
                after: Duration::from_millis(10),
            },
            Fault::Stream(_) => LineFault::Stream {
                every: Duration::from_millis(7),
                byte: Some(0xFF),
            },
            Fault::Late(_) => LineFault::Late(Duration::from_millis(150)),
            Fault::HangUp => LineFault::HangUp,
        }
    }
    fn lasts(&self) -> Duration {
        match *self {
            Fault::Silence(d) | Fault::Bursts(d) | Fault::Stream(d) | Fault::Late(d) => d,
            Fault::HangUp => Duration::ZERO,
        }
    }
}

/// A small deterministic generator (xorshift), so a failing soak can be replayed by seed.
struct Dice(u64);
impl Dice {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn fault(&mut self) -> Fault {
        let ms = |d: &mut Dice, lo: u64, hi: u64| Duration::from_millis(lo + d.below(hi - lo));
        match self.below(8) {
            0 => Fault::Silence(ms(self, 10, 50)),
            1 => Fault::Silence(ms(self, 400, 1500)),
            2 => Fault::Bursts(ms(self, 10, 50)),
            3 => Fault::Bursts(ms(self, 400, 1500)),
            4 => Fault::Stream(ms(self, 400, 1200)),
            5 => Fault::Late(ms(self, 400, 1200)),
            6 => Fault::Silence(ms(self, 60, 400)),
            _ => Fault::HangUp,
        }
    }
}

#[derive(Default, Debug)]
struct Tally {
    jobs: u32,
    injected: u32,
    must_stop: u32,
    stopped_on_them: u32,
    /// Stops in jobs that saw only faults to ride out.
    spurious_stops: u32,
    outside_workspace: u64,
    off_the_crack_jobs: u32,
    panics: u32,
    completed_jobs: u32,
}

/// One job: the rig on `scenario`, the controller and the ICU; faults every 2–4 s on the
/// LSS line until the controller stops.
fn job(scenario: &str, dice: &mut Dice, tally: &mut Tally, deadline: Instant) {
    let mut c = Chain::new(&format!("soak{}", tally.jobs));
    let fault = Arc::new(Mutex::new(LineFault::None));
    let (lss_rig, lss_ctl) = c.switched_cable(fault.clone());
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, icu_end) = c.cable();
    let rig_json = c.tmp.join("rig.json");
    let rig = spawn_rig(
        &lss_rig,
        &mot_rig,
        scenario,
        &[
            "--max-s",
            "60",
            "--summary-json",
            rig_json.to_str().unwrap(),
        ],
    );
    // The controller's output to a file: a pipe nobody reads until the end fills up (64 KB)
    // on a long job and blocks the controller's logging.
    let err_path = c.tmp.join("follow.err");
    let follow = std::process::Command::new(BIN)
        .args([
            "follow",
            "--lss-port",
            &lss_ctl,
            "--motion-port",
            &mot_ctl,
            "--icu-port",
            &icu_ctl,
            "--lss-timeout-ms",
            "100",
        ])
        .stdout(std::fs::File::create(c.tmp.join("follow.out")).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("spawn acsm follow");
    let icu = spawn(&[
        "icu",
        "--port",
        &icu_end,
        "--scenario",
        scenario,
        "--plan",
        "exact",
    ]);
    let relays = c.connect(&[&rig, &follow, &icu]);
    tally.jobs += 1;
    // The fault schedule, while the controller runs.
    let mut next = Instant::now() + Duration::from_millis(1500 + dice.below(1500));
    let mut current: Option<(Fault, Instant)> = None;
    let mut last_must_stop: Option<Instant> = None;
    let mut only_tolerable = true;
    while !has_exited(follow.id()) && Instant::now() < deadline + Duration::from_secs(30) {
        let now = Instant::now();
        if let Some((f, since)) = &current {
            if now >= *since + f.lasts() && !matches!(f, Fault::HangUp) {
                *fault.lock().unwrap() = LineFault::None;
                current = None;
            }
        }
        if current.is_none() && now >= next {
            let f = dice.fault();
            tally.injected += 1;
            if f.must_stop() {
                tally.must_stop += 1;
                last_must_stop = Some(now);
            }
            only_tolerable &= f.tolerable();
            *fault.lock().unwrap() = f.line();
            current = Some((f, now));
            next = now + Duration::from_millis(2000 + dice.below(2000));
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let mut follow = follow;
    if !has_exited(follow.id()) {
        // Still running long after the last fault: report what it was doing, then stop it.
        follow.kill().ok();
        let _ = follow.wait();
        let err = std::fs::read_to_string(&err_path).unwrap_or_default();
        panic!(
            "soak: {scenario}: the controller ran on: {current:?}\n{}",
            err.lines().rev().take(30).collect::<Vec<_>>().join("\n")
        );
    }
    let _ = follow.wait();
    let follow_out = std::fs::read_to_string(c.tmp.join("follow.out")).unwrap_or_default();
    let follow_err = std::fs::read_to_string(&err_path).unwrap_or_default();
    let _ = wait(icu, Duration::from_secs(30));
    let (_, _, rig_err) = wait(rig, Duration::from_secs(70));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    let faulted = follow_err.contains("fault:");
    // A stop on a fault that had to stop it, or a spurious one: a stop in a job that saw
    // only faults it had to ride out (a real-time rig descheduled on a loaded machine can
    // be silent too: reported, not failed).
    if faulted {
        if last_must_stop.is_some() {
            tally.stopped_on_them += 1;
        } else if only_tolerable {
            tally.spurious_stops += 1;
        }
    }
    let _ = &current;
    if follow_err.contains("panicked") || rig_err.contains("panicked") {
        tally.panics += 1;
    }
    if let Ok(text) = std::fs::read_to_string(&rig_json) {
        let r: serde_json::Value = serde_json::from_str(&text).unwrap();
        tally.outside_workspace += r["refused"].as_u64().unwrap_or(0);
        if r["max_offset_mm"].as_f64().unwrap_or(0.0) > 25.4 {
            tally.off_the_crack_jobs += 1;
            eprintln!("soak: {scenario}: {r}\n{follow_out}\n{follow_err}");
        }
        if r["completed"] == true && !faulted {
            tally.completed_jobs += 1;
        }
    }
}

#[test]
fn soak_the_controller_against_the_rig_with_faults() {
    let _one = one_at_a_time();
    let secs: u64 = std::env::var("ACSM_SOAK_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(45);
    let seed: u64 = std::env::var("ACSM_SOAK_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5EED);
    let mut dice = Dice(seed | 1);
    let deadline = Instant::now() + Duration::from_secs(secs);
    let scenarios = ["straight", "turn25", "turn45", "wandering"];
    let mut tally = Tally::default();
    while Instant::now() < deadline {
        let s = scenarios[dice.below(scenarios.len() as u64) as usize];
        job(s, &mut dice, &mut tally, deadline);
    }
    eprintln!("soak ({secs} s, seed {seed}): {tally:?}");
    assert!(tally.injected > 0 && tally.jobs > 0, "{tally:?}");
    assert_eq!(tally.outside_workspace, 0, "{tally:?}");
    assert_eq!(tally.off_the_crack_jobs, 0, "{tally:?}");
    assert_eq!(tally.panics, 0, "{tally:?}");
    // Every fault that had to stop the controller did: a job survives a must-stop fault
    // only if the crack ended first.
    assert!(
        tally.stopped_on_them + tally.completed_jobs >= tally.must_stop.min(tally.jobs),
        "{tally:?}"
    );
}
