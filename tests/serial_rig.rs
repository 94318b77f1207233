//! Issue #4: the real binaries over pseudo-terminal pairs. `acsm rig` (arm, slide, crack and
//! LSS), `acsm follow` (the controller) and the ICU end each open a pty slave; this test is
//! the cable between them (a relay thread copies bytes between master ends). A whole crack is
//! followed through the rig, the ICU end sends the path and receives the status words, and
//! the rig's true error is compared with the in-process `acsm sim` run of the same crack.
#![cfg(unix)]

use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_acsm");

/// One test at a time: a child spawned by one test would inherit another test's freshly
/// opened ptys (before FD_CLOEXEC is set on them) and keep them from hanging up.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// A pty pair whose slave a child process will open by name.
struct Pty {
    master: Option<TTYPort>,
    slave: Option<TTYPort>,
    name: String,
}

/// Children must not inherit this process's ends of the cables: a child holding the other
/// side's pty would keep it from ever hanging up.
fn cloexec(p: &TTYPort) {
    use nix::fcntl::{FcntlArg, FdFlag, fcntl};
    use std::os::fd::AsRawFd;
    fcntl(p.as_raw_fd(), FcntlArg::F_SETFD(FdFlag::FD_CLOEXEC)).expect("FD_CLOEXEC");
}

fn pty() -> Pty {
    let (mut master, slave) = TTYPort::pair().expect("pty pair");
    cloexec(&master);
    cloexec(&slave);
    master.set_timeout(Duration::from_millis(5)).unwrap();
    let name = slave.name().expect("slave name");
    Pty {
        master: Some(master),
        slave: Some(slave),
        name,
    }
}

/// Copies bytes both ways until either side hangs up, then drops both masters.
fn relay(a: TTYPort, b: TTYPort, stop: Arc<AtomicBool>) -> thread::JoinHandle<()> {
    relay_noisy(a, b, stop, None)
}

/// As [`relay`], adding `junk` after every chunk from `a` to `b` (noise on the line).
fn relay_noisy(
    mut a: TTYPort,
    mut b: TTYPort,
    stop: Arc<AtomicBool>,
    junk: Option<u8>,
) -> thread::JoinHandle<()> {
    thread::spawn(move || {
        let mut buf = [0u8; 512];
        // serialport reports a hang-up before the bytes still waiting on that pty: on a
        // hang-up, read those with read(2) and deliver them, as a cable would.
        let drain = |from: &TTYPort, to: &mut TTYPort, buf: &mut [u8]| {
            use std::os::fd::AsRawFd;
            while let Ok(n) = nix::unistd::read(from.as_raw_fd(), buf) {
                if n == 0 || to.write_all(&buf[..n]).is_err() {
                    break;
                }
            }
        };
        // `extra` rides in the same write as a forwarded chunk, so it always follows that
        // chunk and arrives with it (a junk byte after a reply, never before the next one).
        let mut pump = |from: &mut TTYPort, to: &mut TTYPort, extra: Option<u8>| -> bool {
            match from.read(&mut buf[..511]) {
                Ok(0) => false,
                Ok(n) => {
                    let mut len = n;
                    if let Some(j) = extra {
                        buf[n] = j;
                        len += 1;
                    }
                    to.write_all(&buf[..len]).is_ok()
                }
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => true,
                Err(_) => {
                    drain(from, to, &mut buf);
                    false
                }
            }
        };
        while !stop.load(Ordering::Relaxed) {
            if !pump(&mut a, &mut b, junk) || !pump(&mut b, &mut a, None) {
                break;
            }
        }
        // Give the reader time before the hang-up reaches it.
        thread::sleep(Duration::from_millis(300));
    })
}

fn spawn(args: &[&str]) -> Child {
    Command::new(BIN)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn acsm")
}

/// `acsm rig` on `lss` and `motion` for `scenario`, with `extra` arguments.
fn spawn_rig(lss: &str, motion: &str, scenario: &str, extra: &[&str]) -> Child {
    let mut args = vec![
        "rig",
        "--lss-port",
        lss,
        "--motion-port",
        motion,
        "--scenario",
        scenario,
    ];
    args.extend_from_slice(extra);
    spawn(&args)
}

/// `acsm follow` on `lss`, `motion` and `icu`, with `extra` arguments. Tests that are not
/// about the LSS timeout give it 300 ms instead of the default 100: on a loaded 2-core
/// machine (a build beside the tests) a real-time rig can be descheduled for longer than
/// 100 ms three times in a row, which is a silent LSS to the controller, not what such a test
/// measures.
fn spawn_follow(lss: &str, motion: &str, icu: &str, extra: &[&str]) -> Child {
    let mut args = vec![
        "follow",
        "--lss-port",
        lss,
        "--motion-port",
        motion,
        "--icu-port",
        icu,
    ];
    if !extra.contains(&"--lss-timeout-ms") {
        args.extend_from_slice(&["--lss-timeout-ms", "300"]);
    }
    args.extend_from_slice(extra);
    spawn(&args)
}

fn wait(mut c: Child, limit: Duration) -> (bool, String, String) {
    let t0 = Instant::now();
    loop {
        if let Some(status) = c.try_wait().unwrap() {
            let mut out = String::new();
            let mut err = String::new();
            c.stdout.take().unwrap().read_to_string(&mut out).unwrap();
            c.stderr.take().unwrap().read_to_string(&mut err).unwrap();
            return (status.success(), out, err);
        }
        if t0.elapsed() > limit {
            c.kill().ok();
            panic!("a child ran past {limit:?}");
        }
        thread::sleep(Duration::from_millis(20));
    }
}

/// Links two children's slaves (one pty pair each) through this process; the relay owns
/// both masters, so a hang-up on one side reaches the other.
fn cable(stop: &Arc<AtomicBool>) -> (Pty, Pty, Box<dyn FnOnce() -> thread::JoinHandle<()>>) {
    let mut a = pty();
    let mut b = pty();
    let (ma, mb) = (a.master.take().unwrap(), b.master.take().unwrap());
    let stop = stop.clone();
    (a, b, Box::new(move || relay(ma, mb, stop)))
}

fn release(p: &mut Pty) {
    p.slave.take();
}

/// The cabling of one run: rig ↔ controller (LSS and motion), controller ↔ ICU end.
struct Chain {
    stop: Arc<AtomicBool>,
    ptys: Vec<Pty>,
    relays: Vec<Box<dyn FnOnce() -> thread::JoinHandle<()>>>,
    tmp: std::path::PathBuf,
}

impl Chain {
    fn new(tag: &str) -> Self {
        let tmp = std::env::temp_dir().join(format!("acsm-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        Self {
            stop: Arc::new(AtomicBool::new(false)),
            ptys: Vec::new(),
            relays: Vec::new(),
            tmp,
        }
    }
    /// A cable: returns the two slave names.
    fn cable(&mut self) -> (String, String) {
        let (a, b, r) = cable(&self.stop);
        let names = (a.name.clone(), b.name.clone());
        self.ptys.push(a);
        self.ptys.push(b);
        self.relays.push(r);
        names
    }
    /// A cable with noise: `junk` follows everything the first side sends.
    fn noisy_cable(&mut self, junk: u8) -> (String, String) {
        let mut a = pty();
        let mut b = pty();
        let (ma, mb) = (a.master.take().unwrap(), b.master.take().unwrap());
        let names = (a.name.clone(), b.name.clone());
        self.ptys.push(a);
        self.ptys.push(b);
        let stop = self.stop.clone();
        self.relays
            .push(Box::new(move || relay_noisy(ma, mb, stop, Some(junk))));
        names
    }
    /// A pty whose master this test keeps (to play a peer itself).
    fn end(&mut self) -> (String, TTYPort) {
        let mut p = pty();
        let m = p.master.take().unwrap();
        let name = p.name.clone();
        self.ptys.push(p);
        (name, m)
    }
    /// Waits until `children` hold every slave of this chain, then lets go of this
    /// process's slave handles and starts the relays.
    fn connect(&mut self, children: &[&Child]) -> Vec<thread::JoinHandle<()>> {
        let names: Vec<&str> = self.ptys.iter().map(|p| p.name.as_str()).collect();
        await_open(children, &names);
        for p in &mut self.ptys {
            release(p);
        }
        self.relays.drain(..).map(|r| r()).collect()
    }
}

/// Waits until each of `names` is open in one of `children`, read from their
/// `/proc/PID/fd` links. A pty whose slave nobody holds hangs up, and the relay then reads
/// EIO and closes every cable: so this process lets go of its own slave handles only once
/// each program holds its port. A fixed sleep is not enough: python3 with pyserial takes
/// 0.3–0.5 s to open its port on a loaded 2-core machine (issue #11).
fn await_open(children: &[&Child], names: &[&str]) {
    let limit = Duration::from_secs(20);
    let t0 = Instant::now();
    loop {
        let open: Vec<String> = children.iter().flat_map(|c| open_files(c.id())).collect();
        let missing: Vec<&&str> = names
            .iter()
            .filter(|n| !open.iter().any(|o| o == *n))
            .collect();
        if missing.is_empty() {
            return;
        }
        // A child that has exited (a zombie until it is waited for) will never open one.
        if let Some(c) = children.iter().find(|c| has_exited(c.id())) {
            panic!("child {} exited before {missing:?} were opened", c.id());
        }
        assert!(
            t0.elapsed() < limit,
            "{missing:?} not opened by any child within {limit:?}"
        );
        thread::sleep(Duration::from_millis(5));
    }
}

/// Whether a child has exited (`/proc/PID/stat` state `Z`; gone altogether counts too).
fn has_exited(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map(|s| {
            s.rsplit(')')
                .next()
                .unwrap_or("")
                .trim_start()
                .starts_with('Z')
        })
        .unwrap_or(true)
}

/// The paths of a process's open files (empty once it has exited).
fn open_files(pid: u32) -> Vec<String> {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| std::fs::read_link(e.path()).ok())
        .map(|p| p.to_string_lossy().into_owned())
        .collect()
}

fn path_json(dir: &std::path::Path, scenario: &str) -> std::path::PathBuf {
    let (crack, _) = acsm_sim::scenario::build(scenario, 1).unwrap();
    let pts: Vec<[i32; 3]> = acsm_sim::icu_link::path_for(&crack)
        .iter()
        .map(|p| [p.x_mm, p.y_mm, p.phi_deg])
        .collect();
    let f = dir.join("path.json");
    std::fs::write(&f, serde_json::to_string(&pts).unwrap()).unwrap();
    f
}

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
    assert!(
        frames[..frames.len() - 1].iter().all(|f| f["code"] == 1),
        "all updates before the end"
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
    assert!(
        rig_max < 25.4 && rig_max < sim.max_offset_mm + 5.0,
        "rig max {rig_max} vs sim {}: {r}",
        sim.max_offset_mm
    );
    assert!(
        rig_rms < sim.rms_offset_mm + 2.0,
        "rig RMS {rig_rms} vs sim {}",
        sim.rms_offset_mm
    );
    assert_eq!(r["refused"].as_u64().unwrap(), 0);
}

/// Status frames in bytes from the ICU line (the path's `D` acknowledgement skipped).
fn status_frames(
    dec: &mut acsm_karel::icu::StatusDecoder,
    bytes: &[u8],
) -> Vec<acsm_karel::icu::StatusFrame> {
    let bytes = if bytes.first() == Some(&b'D') {
        &bytes[1..]
    } else {
        bytes
    };
    dec.feed(bytes)
        .into_iter()
        .filter_map(|e| {
            if let acsm_karel::icu::StatusEvent::Frame(f) = e {
                Some(f)
            } else {
                None
            }
        })
        .collect()
}

/// Read what a peer sent, including the bytes it wrote just before hanging up.
fn read_through_hangup(p: &mut TTYPort, buf: &mut [u8]) -> usize {
    match p.read(buf) {
        Ok(n) => n,
        Err(e) if e.kind() == std::io::ErrorKind::TimedOut => 0,
        Err(_) => {
            use std::os::fd::AsRawFd;
            nix::unistd::read(p.as_raw_fd(), buf).unwrap_or(0)
        }
    }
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

/// Garbage on the LSS line — a byte no request asked for after every reply — is logged and
/// dropped; the crack is still followed to its end.
#[test]
fn garbage_on_the_lss_line_is_logged_and_dropped() {
    let _one = one_at_a_time();
    let mut c = Chain::new("noise");
    let (lss_rig, lss_ctl) = c.noisy_cable(0x5A);
    let (mot_rig, mot_ctl) = c.cable();
    let (icu_ctl, icu_end) = c.cable();
    let rig = spawn_rig(&lss_rig, &mot_rig, "straight", &["--max-s", "30"]);
    let follow = spawn_follow(&lss_ctl, &mot_ctl, &icu_ctl, &[]);
    let icu = spawn(&["icu", "--port", &icu_end, "--scenario", "straight"]);
    let relays = c.connect(&[&rig, &follow, &icu]);
    let (icu_ok, icu_out, _) = wait(icu, Duration::from_secs(60));
    let (follow_ok, follow_out, follow_err) = wait(follow, Duration::from_secs(30));
    let _ = wait(rig, Duration::from_secs(40));
    c.stop.store(true, Ordering::Relaxed);
    relays.into_iter().for_each(|r| r.join().unwrap());
    assert!(icu_ok && follow_ok, "{icu_out}\n{follow_out}\n{follow_err}");
    let garbage: u64 = follow_out
        .split(", ")
        .find(|s| s.ends_with("garbage bytes"))
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(garbage > 10, "garbage counted: {follow_out}");
    assert!(
        follow_err.contains("unrequested byte 0x5a"),
        "garbage logged"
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
    ModeRun {
        icu_ok,
        icu_out: format!("{icu_out}\n{icu_err}"),
        follow_ok,
        follow_out: format!("{follow_out}\n{follow_err}"),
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
/// orientation) crosses the 20 and 40 mm gaps and follows the crack to its end.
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
        !r.codes.contains(&2),
        "crossed without a search: {:?}",
        r.codes
    );
    assert_eq!(r.rig["completed"], true, "{}", r.rig);
    assert!(r.rig["max_offset_mm"].as_f64().unwrap() < 25.4, "{}", r.rig);
}
