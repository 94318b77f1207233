//! Issue #4: the real binaries over pseudo-terminal pairs. `acsm rig` (arm, slide, crack and
//! LSS), `acsm follow` (the controller) and the ICU end each open a pty slave; this test is
//! the cable between them (a relay thread copies bytes between master ends). A whole crack is
//! followed through the rig, the ICU end sends the path and receives the status words, and
//! the rig's true error is compared with the in-process `acsm sim` run of the same crack.
#![cfg(unix)]

mod common;
use common::*;
use std::io::Write;
use std::process::{Command, Stdio};
use std::sync::atomic::Ordering;
use std::thread;
use std::time::{Duration, Instant};

/// The Python ICU peer (pyserial, from docs/protocols.md): the same crack through the rig,
/// with a truncated download first.
#[test]
fn an_independent_python_icu_peer_drives_the_same_run() {
    let _one = one_at_a_time();
    let mut c = Chain::new("py");
    let (lss_rig, lss_ctl) = c.cable();
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, icu_end) = c.cable();
    let log = c.tmp.join("icu.jsonl");
    let path = path_json(&c.tmp, "turn25");
    let rig = spawn_rig(&lss_rig, &mot_rig, "turn25", &["--max-s", "30"]);
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &[]);
    let peer = Command::new("python3")
        .args([
            concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/icu_peer.py"),
            &icu_end,
            path.to_str().unwrap(),
            log.to_str().unwrap(),
            "--truncate-first",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("python3 with pyserial");
    let relays = c.connect(&[&rig, &follow, &peer]);
    let (peer_ok, _, peer_err) = wait(peer, Duration::from_secs(60));
    let (follow_ok, follow_out, follow_err) = wait(follow, Duration::from_secs(30));
    let (rig_ok, rig_out, _) = wait(rig, Duration::from_secs(40));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    assert!(
        peer_ok,
        "python peer: {peer_err}\nfollow: {follow_out}\n{follow_err}\nrig: {rig_out}"
    );
    assert!(
        follow_ok && rig_ok,
        "follow: {follow_out}\n{follow_err}\nrig: {rig_out}"
    );
    assert!(
        follow_out.contains("1 path errors"),
        "the truncated download is reported: {follow_out}"
    );
    let frames: Vec<serde_json::Value> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(
        frames.len() > 20 && frames.last().unwrap()["code"] == 32,
        "{} frames",
        frames.len()
    );
}

/// A silent LSS: no byte within the timeout three times running — the robot is held, the
/// ICU gets error code 1001, the controller stops with an error and never restarts motion.
#[test]
fn a_silent_lss_holds_motion_and_signals_the_icu() {
    let _one = one_at_a_time();
    let mut c = Chain::new("silent");
    let (mot_rig, mot_ctl) = c.cable();
    let (lss_rig, _rig_lss_master) = c.end(); // the rig's LSS line goes nowhere
    let (lss_ctl, _silent) = c.end(); // the controller's LSS never answers
    let (icu_ctl, mut icu) = c.end(); // this test is the ICU
    let rig_json = c.tmp.join("rig.json");
    let rig = spawn_rig(
        &lss_rig,
        &mot_rig,
        "straight",
        &[
            "--max-s",
            "20",
            "--summary-json",
            rig_json.to_str().unwrap(),
        ],
    );
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &["--lss-timeout-ms", "50"]);
    let relays = c.connect(&[&rig, &follow]);
    let (crack, _) = acsm_sim::scenario::build("straight", 1).unwrap();
    icu.write_all(&acsm_karel::icu::encode_path(&acsm_sim::icu_link::path_for(&crack)).unwrap())
        .unwrap();
    let mut dec = acsm_karel::icu::StatusDecoder::default();
    let mut frames = Vec::new();
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    while frames.is_empty() && t0.elapsed() < Duration::from_secs(10) {
        let n = read_through_hangup(&mut icu, &mut buf);
        frames.extend(status_frames(&mut dec, &buf[..n]));
    }
    let (follow_ok, _, follow_err) = wait(follow, Duration::from_secs(10));
    assert!(!follow_ok, "the controller must stop with an error");
    assert!(follow_err.contains("silent"), "{follow_err}");
    assert_eq!(
        frames.first().map(|f| f.kind),
        Some(acsm_karel::icu::StatusKind::KarelError(
            acsm_rps::signals::LSS_SILENT
        ))
    );
    let (_, rig_out, _) = wait(rig, Duration::from_secs(30));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig_json).unwrap()).unwrap();
    // Held, with no move after the fault: the supervisor issues its first move (to the
    // start) only on a reading, so a silent LSS leaves the robot where it was.
    assert_eq!(r["holds"], 1, "{rig_out}");
    assert_eq!(r["moves"], 0, "{r}");
}

#[test]
fn a_crack_followed_through_the_rig_over_serial_lines() {
    let _one = one_at_a_time();
    let mut c = Chain::new("rig");
    let (lss_rig, lss_ctl) = c.cable();
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, icu_end) = c.cable();
    let rig_json = c.tmp.join("rig.json");
    let icu_log = c.tmp.join("icu.jsonl");
    let rig = spawn_rig(
        &lss_rig,
        &mot_rig,
        "turn45",
        &[
            "--max-s",
            "30",
            "--summary-json",
            rig_json.to_str().unwrap(),
        ],
    );
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &[]);
    let icu = spawn(&[
        "icu",
        "--port",
        &icu_end,
        "--scenario",
        "turn45",
        "--plan",
        "exact",
        "--log",
        icu_log.to_str().unwrap(),
    ]);
    let relays = c.connect(&[&rig, &follow, &icu]);

    let (icu_ok, icu_out, icu_err) = wait(icu, Duration::from_secs(60));
    let (follow_ok, follow_out, follow_err) = wait(follow, Duration::from_secs(30));
    // The rig stops when the controller's cable is pulled (its ports hang up), not at its
    // 30 s limit.
    let (rig_ok, rig_out, rig_err) = wait(rig, Duration::from_secs(40));
    assert!(rig_out.contains("was closed"), "rig: {rig_out}");
    c.stop.store(true, Ordering::Relaxed);
    for r in relays {
        r.join().unwrap();
    }
    assert!(follow_ok, "follow: {follow_out}\n{follow_err}");
    assert!(icu_ok, "icu: {icu_out}\n{icu_err}");
    assert!(rig_ok, "rig: {rig_out}\n{rig_err}");

    // The ICU received status words: updates, then end_crack.
    let frames: Vec<serde_json::Value> = std::fs::read_to_string(&icu_log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(frames.len() > 20, "{} frames", frames.len());
    // Updates before the end; in real time the tracker may lose the crack at the 45° turn
    // and find it again (beg_srch 2, crack_pos 16: seen about 1 run in 10 in a 50-run
    // loop), but never a fault code.
    assert!(
        frames[..frames.len() - 1]
            .iter()
            .all(|f| [1, 2, 16].contains(&f["code"].as_u64().unwrap())),
        "only updates, or a search that found the crack, before the end: {:?}",
        frames.iter().map(|f| f["code"].clone()).collect::<Vec<_>>()
    );
    assert_eq!(frames.last().unwrap()["code"], 32, "end_crack last");

    // The rig followed the crack, within a stated tolerance of the in-process simulation.
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig_json).unwrap()).unwrap();
    let (crack, _) = acsm_sim::scenario::build("turn45", 1).unwrap();
    let sim = acsm_sim::sim::run(
        &crack,
        &acsm_sim::config::SimConfig::default(),
        1,
        &mut acsm_sim::sim::NoRecorder,
    )
    .unwrap()
    .summary;
    let (rig_max, rig_rms) = (
        r["max_offset_mm"].as_f64().unwrap(),
        r["rms_offset_mm"].as_f64().unwrap(),
    );
    eprintln!(
        "rig: RMS {rig_rms:.2} mm, max {rig_max:.2} mm; in-process: RMS {:.2} mm, max {:.2} mm",
        sim.rms_offset_mm, sim.max_offset_mm
    );
    assert!(
        r["followed_mm"].as_f64().unwrap() > sim.crack_length_mm - 40.0,
        "{r}"
    );
    // Within ½ in (the mission's tolerance) and the in-process RMS + 2 mm: the link adds a
    // byte time, the guard (3 ms) and the pose asked after the byte (≈ 7 ms at 300 mm/s is
    // 2–3 mm at a turn); on a machine busy with other real-time programs the rig's max
    // was 6.7 mm against 1.1 in process, so a bound of in-process + 5 mm was flaky.
    assert!(
        rig_max < 12.7 && rig_rms < sim.rms_offset_mm + 2.0,
        "rig max {rig_max}, RMS {rig_rms} vs sim RMS {}: {r}",
        sim.rms_offset_mm
    );
    assert!(
        rig_rms < sim.rms_offset_mm + 2.0,
        "rig RMS {rig_rms} vs sim {}",
        sim.rms_offset_mm
    );
    assert_eq!(r["refused"].as_u64().unwrap(), 0);
}

/// `acsm lss-serve --replay`: the LSS PC end alone sends only when asked, one byte per
/// request, each a recorded filtered offset; noise from the controller's side is counted.
#[test]
fn lss_serve_replays_a_log_one_byte_per_request() {
    let _one = one_at_a_time();
    let mut c = Chain::new("serve");
    let log = c.tmp.join("run.mcap");
    assert!(
        Command::new(BIN)
            .args([
                "sim",
                "--scenario",
                "turn25",
                "--mcap",
                log.to_str().unwrap()
            ])
            .output()
            .unwrap()
            .status
            .success()
    );
    let recorded = acsm_sim::log::read_columns(&log).unwrap()["/lss/offset"]["filtered_mm"].clone();
    let bytes: std::collections::BTreeSet<u8> = recorded
        .iter()
        .map(|&v| acsm_karel::lss::Dialect::Gmf.encode(acsm_karel::lss::LssReading::Offset(v)))
        .collect();
    let (port, mut ctl) = c.end();
    let serve = spawn(&[
        "lss-serve",
        "--port",
        &port,
        "--replay",
        log.to_str().unwrap(),
    ]);
    c.connect(&[&serve]);
    let mut buf = [0u8; 64];
    // Not asked: nothing comes.
    thread::sleep(Duration::from_millis(100));
    assert_eq!(read_through_hangup(&mut ctl, &mut buf), 0);
    ctl.write_all(b"xy").unwrap();
    let mut got = Vec::new();
    for _ in 0..10 {
        ctl.write_all(&[acsm_karel::lss::REQUEST]).unwrap();
        let t0 = Instant::now();
        let mut n = 0;
        while n == 0 && t0.elapsed() < Duration::from_secs(2) {
            n = read_through_hangup(&mut ctl, &mut buf);
        }
        assert_eq!(n, 1, "one byte per request");
        got.push(buf[0]);
    }
    assert!(
        got.iter().all(|b| bytes.contains(b)),
        "{got:?} not all recorded values"
    );
    drop(ctl);
    let (ok, out, err) = wait(serve, Duration::from_secs(10));
    assert!(ok, "{out}{err}");
    assert!(
        out.contains("the port was closed")
            && out.contains("10 sent")
            && out.contains("2 noise bytes"),
        "{out}"
    );
}

/// The rig's ports vanish mid-crack (the robot side is killed): the controller stops with an
/// error, tells the ICU (code 1003, or 1001 if it notices the silent LSS first) and does not
/// restart anything.
#[test]
fn a_vanished_robot_port_stops_the_controller_and_signals_the_icu() {
    let _one = one_at_a_time();
    let mut c = Chain::new("vanish");
    let (lss_rig, lss_ctl) = c.cable();
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, mut icu) = c.end();
    let mut rig = spawn_rig(&lss_rig, &mot_rig, "straight", &["--max-s", "30"]);
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &[]);
    let relays = c.connect(&[&rig, &follow]);
    let (crack, _) = acsm_sim::scenario::build("straight", 1).unwrap();
    icu.write_all(&acsm_karel::icu::encode_path(&acsm_sim::icu_link::path_for(&crack)).unwrap())
        .unwrap();
    let mut dec = acsm_karel::icu::StatusDecoder::default();
    let mut frames = Vec::new();
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    let mut killed = false;
    while t0.elapsed() < Duration::from_secs(15) {
        let n = read_through_hangup(&mut icu, &mut buf);
        frames.extend(status_frames(&mut dec, &buf[..n]));
        if !killed && frames.len() >= 10 {
            rig.kill().unwrap();
            killed = true;
        }
        if frames
            .last()
            .is_some_and(|f| matches!(f.kind, acsm_karel::icu::StatusKind::KarelError(_)))
        {
            break;
        }
    }
    let (follow_ok, _, follow_err) = wait(follow, Duration::from_secs(10));
    let _ = rig.wait();
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    assert!(killed && !follow_ok, "{follow_err}");
    assert!(follow_err.contains("fault"), "{follow_err}");
    // The rig held both the LSS and the motion ports: whichever the controller was using
    // when they went is the fault it reports — a closed port, or a silent LSS.
    let last = frames.last().map(|f| f.kind);
    assert!(
        [
            acsm_rps::signals::PORT_CLOSED,
            acsm_rps::signals::LSS_SILENT
        ]
        .iter()
        .any(|&code| last == Some(acsm_karel::icu::StatusKind::KarelError(code))),
        "{frames:?}"
    );
}

/// One crack through the rig, `acsm follow --mode M` and the planning ICU end
/// (`acsm icu`, the VSS path with the scenario's errors): the ICU's result, the status
/// frames it logged, the controller's output and the rig's summary.
struct ModeRun {
    icu_ok: bool,
    icu_out: String,
    follow_ok: bool,
    follow_out: String,
    codes: Vec<u64>,
    rig: serde_json::Value,
}

fn mode_run(tag: &str, scenario: &str, mode: &str, follow_extra: &[&str]) -> ModeRun {
    let mut c = Chain::new(tag);
    let (lss_rig, lss_ctl) = c.cable();
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, icu_end) = c.cable();
    let rig_json = c.tmp.join("rig.json");
    let icu_log = c.tmp.join("icu.jsonl");
    let rig = spawn_rig(
        &lss_rig,
        &mot_rig,
        scenario,
        &[
            "--max-s",
            "40",
            "--summary-json",
            rig_json.to_str().unwrap(),
        ],
    );
    let mut args = vec!["--mode", mode];
    args.extend_from_slice(follow_extra);
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &args);
    let icu = spawn(&[
        "icu",
        "--port",
        &icu_end,
        "--scenario",
        scenario,
        "--log",
        icu_log.to_str().unwrap(),
    ]);
    let relays = c.connect(&[&rig, &follow, &icu]);
    let (icu_ok, icu_out, icu_err) = wait(icu, Duration::from_secs(60));
    let (follow_ok, follow_out, follow_err) = wait(follow, Duration::from_secs(40));
    let (_, rig_out, rig_err) = wait(rig, Duration::from_secs(45));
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
    ModeRun {
        icu_ok,
        icu_out: format!("{icu_out}\n{icu_err}"),
        follow_ok,
        follow_out: format!("{follow_out}\n{follow_err}\nrig: {rig_out}\n{rig_err}"),
        codes,
        rig,
    }
}

/// Issue #5 over the serial links: Mode 1 with a 3 in VOC offset — the RPS searches,
/// centres and reports `crack_pos`, the ICU corrects the path and sends it again, and the
/// crack is followed to its end (`end_crack`), with no target refused.
#[test]
fn mode_1_with_a_3_inch_voc_offset_over_serial_links() {
    let _one = one_at_a_time();
    let r = mode_run("m1voc", "voc-3in", "1", &[]);
    assert!(
        r.icu_ok && r.follow_ok,
        "icu: {}\nfollow: {}",
        r.icu_out,
        r.follow_out
    );
    let pos = |code| r.codes.iter().position(|&c| c == code);
    let (search, found, end) = (pos(2), pos(16), pos(32));
    assert!(search.is_some() && found.is_some(), "{:?}", r.codes);
    assert!(search < found && found < end, "{:?}", r.codes);
    assert!(r.icu_out.contains("corrections"), "{}", r.icu_out);
    assert!(!r.icu_out.contains("(0 corrections)"), "{}", r.icu_out);
    assert_eq!(r.rig["completed"], true, "{}", r.rig);
    assert_eq!(r.rig["refused"], 0, "{}", r.rig);
}

/// Issue #5 over the serial links: a false crack (a sealed crack the VSS sees) ends in
/// `no_crack` after bounded searches; the robot refused no target (none left the
/// workspace), and the controller stops when no path comes.
#[test]
fn a_false_crack_over_serial_links_ends_in_no_crack() {
    let _one = one_at_a_time();
    let r = mode_run("m1false", "false-crack", "1", &["--path-timeout-s", "2"]);
    assert!(!r.icu_ok && r.icu_out.contains("NoCrack"), "{}", r.icu_out);
    assert!(r.follow_ok, "{}", r.follow_out);
    assert_eq!(r.codes.last(), Some(&8), "{:?}", r.codes);
    assert!(r.codes.contains(&2), "searched: {:?}", r.codes);
    assert_eq!(r.rig["refused"], 0, "{}", r.rig);
    assert_eq!(r.rig["completed"], false, "{}", r.rig);
}

/// Issue #5 over the serial links: Mode 3 (the LSS for position, the VSS direction for
/// orientation) crosses the 20 and 40 mm gaps and follows the crack to its end. The coast's
/// first stage is 40 mm (issue #12): the 40 mm gap may be looked across by one corner sweep
/// (one `beg_srch`, 1 run in 10 over the ptys, where the readings' timing varies), never
/// more.
#[test]
fn mode_3_crosses_the_gaps_over_serial_links() {
    let _one = one_at_a_time();
    let r = mode_run("m3gap", "gap", "3", &[]);
    assert!(
        r.icu_ok && r.follow_ok,
        "icu: {}\nfollow: {}",
        r.icu_out,
        r.follow_out
    );
    assert_eq!(r.codes.last(), Some(&32), "{:?}", r.codes);
    assert!(
        r.codes.iter().filter(|&&c| c == 2).count() <= 1,
        "crossed with at most one search: {:?}",
        r.codes
    );
    assert_eq!(r.rig["completed"], true, "{}", r.rig);
    assert!(r.rig["max_offset_mm"].as_f64().unwrap() < 25.4, "{}", r.rig);
}

/// Issue #11: a panic inside the control loop (injected after 5 moves) still holds the
/// robot and tells the ICU (code 1005), and the controller exits with an error; the robot
/// moves no more after the hold.
#[test]
fn a_panic_in_the_control_loop_holds_the_robot_and_signals_the_icu() {
    let _one = one_at_a_time();
    let mut c = Chain::new("panic");
    let (lss_rig, lss_ctl) = c.cable();
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, mut icu) = c.end();
    let rig_json = c.tmp.join("rig.json");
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
    let follow = spawn_follow(
        &lss_ctl,
        &mot_ctl,
        &icu_ctl,
        &["--inject-panic-after-moves", "5"],
    );
    let relays = c.connect(&[&rig, &follow]);
    let (crack, _) = acsm_sim::scenario::build("straight", 1).unwrap();
    icu.write_all(&acsm_karel::icu::encode_path(&acsm_sim::icu_link::path_for(&crack)).unwrap())
        .unwrap();
    let mut dec = acsm_karel::icu::StatusDecoder::default();
    let mut frames = Vec::new();
    let mut buf = [0u8; 256];
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(15) {
        let n = read_through_hangup(&mut icu, &mut buf);
        frames.extend(status_frames(&mut dec, &buf[..n]));
        if frames
            .last()
            .is_some_and(|f| matches!(f.kind, acsm_karel::icu::StatusKind::KarelError(_)))
        {
            break;
        }
    }
    let (follow_ok, _, follow_err) = wait(follow, Duration::from_secs(10));
    drop(icu);
    let (_, rig_out, _) = wait(rig, Duration::from_secs(30));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    assert!(!follow_ok, "{follow_err}");
    assert!(
        follow_err.contains("internal fault") && follow_err.contains("injected"),
        "{follow_err}"
    );
    assert_eq!(
        frames.last().map(|f| f.kind),
        Some(acsm_karel::icu::StatusKind::KarelError(
            acsm_rps::signals::INTERNAL_FAULT
        )),
        "{frames:?}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig_json).unwrap()).unwrap();
    assert_eq!(r["holds"], 1, "{rig_out}");
    assert_eq!(r["moves"], 5, "{r}");
}

/// Issue #11: a download with a point the robot cannot reach (X = −9999, and X = 99999) is
/// refused by the controller itself — not acknowledged, status code 1006 at that point, no
/// move — and the valid download after it is acknowledged and followed.
#[test]
fn a_download_outside_the_workspace_is_refused_before_it_is_acknowledged() {
    let _one = one_at_a_time();
    let mut c = Chain::new("reach");
    let (lss_rig, lss_ctl) = c.cable();
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, mut icu) = c.end();
    let rig_json = c.tmp.join("rig.json");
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
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &[]);
    let relays = c.connect(&[&rig, &follow]);
    let (crack, _) = acsm_sim::scenario::build("straight", 1).unwrap();
    let good = acsm_sim::icu_link::path_for(&crack);
    let mut dec = acsm_karel::icu::StatusDecoder::default();
    let mut buf = [0u8; 256];
    let mut refusals = Vec::new();
    for x in [-9999, 99999] {
        let mut bad = good.clone();
        bad[1].x_mm = x;
        icu.write_all(&acsm_karel::icu::encode_path(&bad).unwrap())
            .unwrap();
        let t0 = Instant::now();
        let mut got = Vec::new();
        let mut acked = false;
        while got.is_empty() && t0.elapsed() < Duration::from_secs(5) {
            let n = read_through_hangup(&mut icu, &mut buf);
            acked |= buf[..n].contains(&acsm_karel::icu::PATH_ACK);
            got.extend(status_frames(&mut dec, &buf[..n]));
        }
        assert!(!acked, "X = {x}: acknowledged");
        refusals.push(got[0]);
    }
    for (f, x) in refusals.iter().zip([-9999, 99999]) {
        assert_eq!(
            f.kind,
            acsm_karel::icu::StatusKind::KarelError(acsm_rps::signals::PATH_OUT_OF_REACH)
        );
        assert_eq!(f.x_mm as i32, x.clamp(-32768, 32767), "{f:?}");
    }
    // The valid path: acknowledged, and the robot moves along it.
    icu.write_all(&acsm_karel::icu::encode_path(&good).unwrap())
        .unwrap();
    let t0 = Instant::now();
    let mut updates = 0;
    let mut acked = false;
    while updates < 5 && t0.elapsed() < Duration::from_secs(10) {
        let n = read_through_hangup(&mut icu, &mut buf);
        acked |= buf[..n].contains(&acsm_karel::icu::PATH_ACK);
        updates += status_frames(&mut dec, &buf[..n])
            .iter()
            .filter(|f| f.kind == acsm_karel::icu::StatusKind::Update)
            .count();
    }
    drop(icu);
    let (_, _, follow_err) = wait(follow, Duration::from_secs(20));
    let _ = wait(rig, Duration::from_secs(30));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    assert!(acked && updates >= 5, "{follow_err}");
    assert!(
        follow_err.contains("refused, not acknowledged"),
        "{follow_err}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig_json).unwrap()).unwrap();
    assert_eq!(r["refused"], 0, "{r}");
}

/// Issue #11: `acsm icu` ends at once when the controller's line hangs up (it waited out
/// its whole `--timeout-s`): measured here, under a second.
#[test]
fn the_icu_end_stops_when_the_controller_hangs_up() {
    let _one = one_at_a_time();
    let mut c = Chain::new("icuhup");
    let (icu_end, mut ctl) = c.end();
    let icu = spawn(&[
        "icu",
        "--port",
        &icu_end,
        "--scenario",
        "straight",
        "--timeout-s",
        "60",
    ]);
    let relays = c.connect(&[&icu]);
    // The download arrives; then the controller's end goes.
    let mut buf = [0u8; 1024];
    let t0 = Instant::now();
    let mut got = 0;
    while got == 0 && t0.elapsed() < Duration::from_secs(10) {
        got += read_through_hangup(&mut ctl, &mut buf);
    }
    assert!(got > 0 && buf[0] == b'D');
    let hung_up = Instant::now();
    drop(ctl);
    let (ok, _, err) = wait(icu, Duration::from_secs(10));
    let took = hung_up.elapsed();
    relays.into_iter().for_each(|r| r.join().unwrap());
    assert!(!ok && err.contains("closed"), "{err}");
    assert!(took < Duration::from_secs(1), "{took:?}");
}
