//! Issue #11, the LSS link: `acsm follow` against LSS lines that are late, noisy or silent,
//! over pseudo-terminals. The rules under test are `docs/protocols.md`, "Which byte answers
//! which request": a byte is a reading only if it answers the one request outstanding within
//! the timeout, alone (no second byte within the guard), on a link in sync; anything else is
//! dropped, and no usable reading for the silence budget holds the robot with code 1001
//! (nothing came) or 1004 (bytes came, none usable).
#![cfg(unix)]

mod common;
use acsm_karel::icu::StatusKind;
use acsm_karel::motion::{Command, LineDecoder, Reply};
use acsm_rps::signals::{LSS_NOISY, LSS_SILENT, PORT_CLOSED};
use common::*;
use serialport::SerialPort;
use std::io::Write;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// What a faulty LSS line did to a run through the rig: the controller's exit, its output,
/// the status codes the ICU end logged and the rig's summary.
struct Faulted {
    follow_ok: bool,
    follow_out: String,
    codes: Vec<u64>,
    rig: serde_json::Value,
}

/// The `straight` crack through the rig with `fault` on the line from the LSS to the
/// controller, `acsm follow` at the default 100 ms timeout (or `follow_extra`).
fn through_a_faulty_line(tag: &str, fault: LineFault, follow_extra: &[&str]) -> Faulted {
    let mut c = Chain::new(tag);
    let (lss_rig, lss_ctl) = c.faulty_cable(fault);
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, icu_end) = c.cable();
    let rig_json = c.tmp.join("rig.json");
    let icu_log = c.tmp.join("icu.jsonl");
    let rig = spawn_rig(
        &lss_rig,
        &mot_rig,
        "straight",
        &[
            "--max-s",
            "30",
            "--summary-json",
            rig_json.to_str().unwrap(),
        ],
    );
    let mut args = vec!["--lss-timeout-ms", "100"];
    args.extend_from_slice(follow_extra);
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &args);
    let icu = spawn(&[
        "icu",
        "--port",
        &icu_end,
        "--scenario",
        "straight",
        "--plan",
        "exact",
        "--log",
        icu_log.to_str().unwrap(),
    ]);
    let relays = c.connect(&[&rig, &follow, &icu]);
    let _ = wait(icu, Duration::from_secs(60));
    let (follow_ok, out, err) = wait(follow, Duration::from_secs(40));
    let _ = wait(rig, Duration::from_secs(45));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    let codes = std::fs::read_to_string(&icu_log)
        .unwrap_or_default()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["code"]
                .as_u64()
                .unwrap()
        })
        .collect();
    let rig = std::fs::read_to_string(&rig_json)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(serde_json::Value::Null);
    Faulted {
        follow_ok,
        follow_out: format!("{out}\n{err}"),
        codes,
        rig,
    }
}

/// The controller held the robot before it moved at all, and told the ICU 1004.
fn held_unmoved_with_noisy(r: &Faulted) {
    held_unmoved(r, LSS_NOISY);
}

/// The controller held the robot before it moved at all, and told the ICU `code`.
fn held_unmoved(r: &Faulted, code: u16) {
    assert!(!r.follow_ok, "{}", r.follow_out);
    assert!(
        r.follow_out.contains("silent or unreadable"),
        "{}",
        r.follow_out
    );
    assert_eq!(r.codes.last(), Some(&(code as u64)), "{:?}", r.codes);
    assert_eq!(r.rig["moves"], 0, "{}", r.rig);
    assert_eq!(r.rig["holds"], 1, "{}", r.rig);
}

/// Replies 150 ms late (the timeout is 100 ms): each lands after its request timed out,
/// so none is used — before the rule, 60 of 63 such replies were used as fresh readings.
#[test]
fn replies_150_ms_late_are_never_used() {
    let _one = one_at_a_time();
    let r = through_a_faulty_line("late150", LineFault::Late(Duration::from_millis(150)), &[]);
    held_unmoved_with_noisy(&r);
}

/// Replies 250 ms late: the first request (after the 100 ms start-up quiet) times out, and
/// the budget runs out before its reply comes: no byte at all in time, so 1001.
#[test]
fn replies_250_ms_late_are_never_used() {
    let _one = one_at_a_time();
    let r = through_a_faulty_line("late250", LineFault::Late(Duration::from_millis(250)), &[]);
    held_unmoved(&r, LSS_SILENT);
}

/// A byte of noise in the same write as every reply: each reply is a burst, never a
/// reading. (Before the rule, the first byte of each pair was used.)
#[test]
fn a_junk_byte_glued_to_every_reply_is_a_burst_never_a_reading() {
    let _one = one_at_a_time();
    let r = through_a_faulty_line("glued", LineFault::Glued(0x5A), &[]);
    held_unmoved_with_noisy(&r);
    assert!(
        r.follow_out.contains("two bytes within the guard"),
        "{}",
        r.follow_out
    );
}

/// 0xFF every 7 ms: the line is never quiet for 100 ms, so no request is ever sent.
#[test]
fn a_stream_of_0xff_is_never_a_reading() {
    let _one = one_at_a_time();
    let stream = LineFault::Stream {
        every: Duration::from_millis(7),
        byte: Some(0xFF),
    };
    held_unmoved_with_noisy(&through_a_faulty_line("ff", stream, &[]));
}

/// Random bytes every 7 ms: as 0xFF.
#[test]
fn a_stream_of_random_bytes_is_never_a_reading() {
    let _one = one_at_a_time();
    let stream = LineFault::Stream {
        every: Duration::from_millis(7),
        byte: None,
    };
    held_unmoved_with_noisy(&through_a_faulty_line("random", stream, &[]));
}

/// Three bytes of noise 10 ms after each reply: they land in the next request's window as a
/// burst and are dropped; the link resynchronises, but the noise after the probation reply
/// lands in the next window again, so no reply is ever usable: held before any move, 1004.
/// (Before the rule, 214 such bytes were used and the robot was led 739 mm off the crack.)
#[test]
fn noise_bursts_after_each_reply_are_never_readings() {
    let _one = one_at_a_time();
    let noise = LineFault::After {
        bytes: vec![0x11, 0x22, 0x33],
        after: Duration::from_millis(10),
    };
    let r = through_a_faulty_line("burst", noise, &[]);
    held_unmoved_with_noisy(&r);
    assert!(
        r.follow_out.contains("two bytes within the guard"),
        "{}",
        r.follow_out
    );
}

/// The test as the LSS and the robot: `answers` replies to the first requests, then silence
/// (or a hang-up of the LSS line). Returns the times (from the last answer) of the requests
/// after it and of the robot's HOLD, and the ICU's status codes.
struct Timed {
    polls_after: Vec<Duration>,
    hold_after: Option<Duration>,
    codes: Vec<StatusKind>,
    follow_err: String,
}

fn lss_then_silence(answers: usize, hang_up: bool, follow_extra: &[&str]) -> Timed {
    let mut c = Chain::new(if hang_up { "hangup" } else { "timed" });
    let (lss_ctl, mut lss) = c.end();
    let (mot_ctl, mut motion) = c.end();
    let (icu_ctl, mut icu) = c.end();
    for p in [&mut lss, &mut motion, &mut icu] {
        p.set_timeout(Duration::from_millis(1)).unwrap();
    }
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, follow_extra);
    let relays = c.connect(&[&follow]);
    let (crack, _) = acsm_sim::scenario::build("straight", 1).unwrap();
    icu.write_all(&acsm_karel::icu::encode_path(&acsm_sim::icu_link::path_for(&crack)).unwrap())
        .unwrap();
    let start = acsm_sim::icu_link::path_for(&crack)[0];
    let (mut x, mut y) = (start.x_mm as f64, start.y_mm as f64);
    let mut lines = LineDecoder::default();
    let mut status = acsm_karel::icu::StatusDecoder::default();
    let mut codes = Vec::new();
    let mut buf = [0u8; 256];
    let mut answered = 0;
    let mut last_answer = None;
    let mut polls_after = Vec::new();
    let mut hold_after = None;
    let mut lss = Some(lss);
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(20) && !has_exited(follow.id()) {
        if let Some(l) = lss.as_mut() {
            let n = read_through_hangup(l, &mut buf);
            for _ in buf[..n].iter().filter(|&&b| b == acsm_karel::lss::REQUEST) {
                if answered < answers {
                    // A crack right under the sensor: offset 0 (GMF).
                    l.write_all(&[0]).unwrap();
                    answered += 1;
                    last_answer = Some(Instant::now());
                } else if let Some(t) = last_answer {
                    polls_after.push(t.elapsed());
                }
            }
            if hang_up
                && answered == answers
                && last_answer.is_some_and(|t| t.elapsed() > Duration::from_millis(20))
            {
                lss = None; // the LSS's cable pulled
                last_answer = Some(Instant::now());
            }
        }
        let n = read_through_hangup(&mut motion, &mut buf);
        let mut replies = Vec::new();
        lines.commands_each(&buf[..n], |cmd| {
            replies.push(match cmd {
                Ok(Command::Move { x_mm, y_mm, .. }) => {
                    (x, y) = (x_mm, y_mm);
                    Reply::Ok
                }
                Ok(Command::Pos) => Reply::Pos {
                    x_mm: x,
                    y_mm: y,
                    heading_deg: 0.0,
                    pending: 0,
                },
                Ok(Command::Hold) => {
                    hold_after = hold_after.or(last_answer.map(|t| t.elapsed()));
                    Reply::Ok
                }
                Err(e) => Reply::Err(e.to_string()),
            })
        });
        for r in replies {
            motion.write_all(r.encode().as_bytes()).unwrap();
        }
        let n = read_through_hangup(&mut icu, &mut buf);
        codes.extend(
            status_frames(&mut status, &buf[..n])
                .into_iter()
                .map(|f| f.kind),
        );
    }
    let (_, _, follow_err) = wait(follow, Duration::from_secs(10));
    let n = read_through_hangup(&mut icu, &mut buf);
    codes.extend(
        status_frames(&mut status, &buf[..n])
            .into_iter()
            .map(|f| f.kind),
    );
    drop(lss);
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    Timed {
        polls_after,
        hold_after,
        codes,
        follow_err,
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The LSS answers 30 requests, then falls silent: the controller asks once at once, once
/// more after the timeout and the quiet (100 + 100 ms), and holds when 3 × 100 ms have
/// passed without a usable reading: code 1001. Measured here: HOLD 300–315 ms after the
/// last answer, 2 polls after it.
#[test]
fn a_silent_lss_is_held_after_its_budget_with_code_1001() {
    let _one = one_at_a_time();
    let t = lss_then_silence(30, false, &["--lss-timeout-ms", "100"]);
    let hold = t.hold_after.expect("HOLD");
    eprintln!(
        "polls after the last answer at {:?} ms; HOLD at {:.1} ms",
        t.polls_after
            .iter()
            .map(|&d| ms(d).round())
            .collect::<Vec<_>>(),
        ms(hold)
    );
    assert!(
        (300.0..340.0).contains(&ms(hold)),
        "HOLD {:.1} ms after the last answer",
        ms(hold)
    );
    assert_eq!(t.polls_after.len(), 2, "{:?}", t.polls_after);
    assert!(ms(t.polls_after[1]) >= 200.0, "{:?}", t.polls_after);
    assert_eq!(
        t.codes.last(),
        Some(&StatusKind::KarelError(LSS_SILENT)),
        "{:?}",
        t.codes
    );
    assert!(t.follow_err.contains("0 bytes dropped"), "{}", t.follow_err);
}

/// `--lss-timeout-ms 50 --max-lss-timeouts 5`: a 250 ms budget. Measured: HOLD 250–265 ms
/// after the last answer.
#[test]
fn the_silence_budget_follows_the_timeout_and_its_count() {
    let _one = one_at_a_time();
    let t = lss_then_silence(
        30,
        false,
        &["--lss-timeout-ms", "50", "--max-lss-timeouts", "5"],
    );
    let hold = t.hold_after.expect("HOLD");
    eprintln!(
        "polls after the last answer at {:?} ms; HOLD at {:.1} ms",
        t.polls_after
            .iter()
            .map(|&d| ms(d).round())
            .collect::<Vec<_>>(),
        ms(hold)
    );
    assert!(
        (250.0..290.0).contains(&ms(hold)),
        "HOLD {:.1} ms after the last answer",
        ms(hold)
    );
    assert_eq!(
        t.codes.last(),
        Some(&StatusKind::KarelError(LSS_SILENT)),
        "{:?}",
        t.codes
    );
}

/// The LSS's line hangs up: HOLD at once (measured: within 5 ms), code 1003.
#[test]
fn an_lss_hang_up_is_held_at_once_with_code_1003() {
    let _one = one_at_a_time();
    let t = lss_then_silence(30, true, &["--lss-timeout-ms", "100"]);
    let hold = t.hold_after.expect("HOLD");
    eprintln!("HOLD {:.1} ms after the hang-up", ms(hold));
    assert!(ms(hold) < 20.0, "HOLD {:.1} ms after the hang-up", ms(hold));
    assert_eq!(
        t.codes.last(),
        Some(&StatusKind::KarelError(PORT_CLOSED)),
        "{:?}",
        t.codes
    );
}
