//! The serial tests' cabling, shared by `serial_rig.rs` and `lss_link.rs`: pseudo-terminal
//! pairs (real ttys), relays between their masters that can add the line faults of issue
//! #11 (late bytes, noise, streams), the programs spawned on them, and helpers to read
//! status frames.
#![allow(dead_code)]

use serialport::{SerialPort, TTYPort};
use std::io::{Read, Write};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread;
use std::time::{Duration, Instant};

pub const BIN: &str = env!("CARGO_BIN_EXE_acsm");

/// One test at a time: a child spawned by one test would inherit another test's freshly
/// opened ptys (before FD_CLOEXEC is set on them) and keep them from hanging up.
pub static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// A pty pair whose slave a child process will open by name.
pub struct Pty {
    pub master: Option<TTYPort>,
    pub slave: Option<TTYPort>,
    pub name: String,
}

/// Children must not inherit this process's ends of the cables: a child holding the other
/// side's pty would keep it from ever hanging up.
pub fn cloexec(p: &TTYPort) {
    use nix::fcntl::{FcntlArg, FdFlag, fcntl};
    use std::os::fd::AsRawFd;
    fcntl(p.as_raw_fd(), FcntlArg::F_SETFD(FdFlag::FD_CLOEXEC)).expect("FD_CLOEXEC");
}

pub fn pty() -> Pty {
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
pub fn relay(a: TTYPort, b: TTYPort, stop: Arc<AtomicBool>) -> thread::JoinHandle<()> {
    relay_faulty(a, b, stop, LineFault::None)
}

/// What a faulty line does to the bytes from its first side to its second (issue #11).
#[derive(Clone, Debug)]
pub enum LineFault {
    None,
    /// `junk` rides in the same write as every chunk: it always follows a reply at once.
    Glued(u8),
    /// `bytes` arrive `after` each chunk.
    After {
        bytes: Vec<u8>,
        after: Duration,
    },
    /// Every chunk arrives `by` late.
    Late(Duration),
    /// A byte every `every`, whatever else happens: `byte`, or random ones (a fixed seed).
    Stream {
        every: Duration,
        byte: Option<u8>,
    },
    /// Nothing gets through (a cable pulled half out).
    Silence,
    /// The line hangs up: the relay ends and both sides see the hang-up.
    HangUp,
}

/// As [`relay`], with `fault` on the line from `a` to `b`.
pub fn relay_faulty(
    mut a: TTYPort,
    mut b: TTYPort,
    stop: Arc<AtomicBool>,
    fault: LineFault,
) -> thread::JoinHandle<()> {
    if !matches!(fault, LineFault::None | LineFault::Glued(_)) {
        // Timed faults need a finer clock than the default 5 ms read timeout.
        a.set_timeout(Duration::from_millis(1)).unwrap();
        b.set_timeout(Duration::from_millis(1)).unwrap();
    }
    relay_switched(a, b, stop, Arc::new(std::sync::Mutex::new(fault)))
}

/// As [`relay_faulty`], with the fault read from `fault` as the relay goes, so a test can
/// switch it (the soak test's fault schedule).
pub fn relay_switched(
    mut a: TTYPort,
    mut b: TTYPort,
    stop: Arc<AtomicBool>,
    fault: Arc<std::sync::Mutex<LineFault>>,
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
        // Bytes due on the a → b line: (when, bytes), in order of time.
        let mut due: std::collections::VecDeque<(Instant, Vec<u8>)> = Default::default();
        let mut next_tick = Instant::now();
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        loop {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            let fault = fault.lock().unwrap().clone();
            if matches!(fault, LineFault::HangUp) {
                break;
            }
            let now = Instant::now();
            if let LineFault::Stream { every, byte } = &fault {
                while next_tick <= now {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    due.push_back((next_tick, vec![byte.unwrap_or(seed as u8)]));
                    next_tick += *every;
                }
            }
            let forward = match a.read(&mut buf[..511]) {
                Ok(0) => false,
                Ok(n) => {
                    let chunk = buf[..n].to_vec();
                    match &fault {
                        LineFault::None | LineFault::Stream { .. } => due.push_back((now, chunk)),
                        LineFault::Silence | LineFault::HangUp => {}
                        LineFault::Glued(j) => {
                            let mut c = chunk;
                            c.push(*j);
                            due.push_back((now, c));
                        }
                        LineFault::After { bytes, after } => {
                            due.push_back((now, chunk));
                            due.push_back((now + *after, bytes.clone()));
                        }
                        LineFault::Late(by) => due.push_back((now + *by, chunk)),
                    }
                    true
                }
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => true,
                Err(_) => {
                    for (_, c) in due.drain(..) {
                        let _ = b.write_all(&c);
                    }
                    drain(&a, &mut b, &mut buf);
                    false
                }
            };
            if !forward {
                break;
            }
            let mut sorted: Vec<_> = due.drain(..).collect();
            sorted.sort_by_key(|x| x.0);
            let now = Instant::now();
            let mut ok = true;
            for (t, c) in sorted {
                if t <= now {
                    ok &= b.write_all(&c).is_ok();
                } else {
                    due.push_back((t, c));
                }
            }
            if !ok {
                break;
            }
            let back = match b.read(&mut buf[..511]) {
                Ok(0) => false,
                Ok(n) => a.write_all(&buf[..n]).is_ok(),
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => true,
                Err(_) => {
                    drain(&b, &mut a, &mut buf);
                    false
                }
            };
            if !back {
                break;
            }
        }
        // Give the reader time before the hang-up reaches it.
        thread::sleep(Duration::from_millis(300));
    })
}

pub fn spawn(args: &[&str]) -> Child {
    Command::new(BIN)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn acsm")
}

/// `acsm rig` on `lss` and `motion` for `scenario`, with `extra` arguments.
pub fn spawn_rig(lss: &str, motion: &str, scenario: &str, extra: &[&str]) -> Child {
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
pub fn spawn_follow(lss: &str, motion: &str, icu: &str, extra: &[&str]) -> Child {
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

pub fn wait(mut c: Child, limit: Duration) -> (bool, String, String) {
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
pub fn cable(stop: &Arc<AtomicBool>) -> (Pty, Pty, Box<dyn FnOnce() -> thread::JoinHandle<()>>) {
    let mut a = pty();
    let mut b = pty();
    let (ma, mb) = (a.master.take().unwrap(), b.master.take().unwrap());
    let stop = stop.clone();
    (a, b, Box::new(move || relay(ma, mb, stop)))
}

pub fn release(p: &mut Pty) {
    p.slave.take();
}

/// The cabling of one run: rig ↔ controller (LSS and motion), controller ↔ ICU end.
pub struct Chain {
    pub stop: Arc<AtomicBool>,
    pub ptys: Vec<Pty>,
    pub relays: Vec<Box<dyn FnOnce() -> thread::JoinHandle<()>>>,
    pub tmp: std::path::PathBuf,
}

impl Chain {
    pub fn new(tag: &str) -> Self {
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
    pub fn cable(&mut self) -> (String, String) {
        let (a, b, r) = cable(&self.stop);
        let names = (a.name.clone(), b.name.clone());
        self.ptys.push(a);
        self.ptys.push(b);
        self.relays.push(r);
        names
    }
    /// A cable with `fault` on the line from its first side to its second.
    pub fn faulty_cable(&mut self, fault: LineFault) -> (String, String) {
        let mut a = pty();
        let mut b = pty();
        let (ma, mb) = (a.master.take().unwrap(), b.master.take().unwrap());
        let names = (a.name.clone(), b.name.clone());
        self.ptys.push(a);
        self.ptys.push(b);
        let stop = self.stop.clone();
        self.relays
            .push(Box::new(move || relay_faulty(ma, mb, stop, fault)));
        names
    }
    /// A cable whose fault on the line from its first side to its second the test switches
    /// as it runs.
    pub fn switched_cable(&mut self, fault: Arc<std::sync::Mutex<LineFault>>) -> (String, String) {
        let mut a = pty();
        let mut b = pty();
        let (mut ma, mut mb) = (a.master.take().unwrap(), b.master.take().unwrap());
        ma.set_timeout(Duration::from_millis(1)).unwrap();
        mb.set_timeout(Duration::from_millis(1)).unwrap();
        let names = (a.name.clone(), b.name.clone());
        self.ptys.push(a);
        self.ptys.push(b);
        let stop = self.stop.clone();
        self.relays
            .push(Box::new(move || relay_switched(ma, mb, stop, fault)));
        names
    }
    /// A pty whose master this test keeps (to play a peer itself).
    pub fn end(&mut self) -> (String, TTYPort) {
        let mut p = pty();
        let m = p.master.take().unwrap();
        let name = p.name.clone();
        self.ptys.push(p);
        (name, m)
    }
    /// Waits until `children` hold every slave of this chain, then lets go of this
    /// process's slave handles and starts the relays.
    pub fn connect(&mut self, children: &[&Child]) -> Vec<thread::JoinHandle<()>> {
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
pub fn await_open(children: &[&Child], names: &[&str]) {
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
pub fn has_exited(pid: u32) -> bool {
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
pub fn open_files(pid: u32) -> Vec<String> {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| std::fs::read_link(e.path()).ok())
        .map(|p| p.to_string_lossy().into_owned())
        .collect()
}

pub fn path_json(dir: &std::path::Path, scenario: &str) -> std::path::PathBuf {
    let (crack, _) = acsm_sim::scenario::build(scenario, 1).unwrap();
    let pts: Vec<[i32; 3]> = acsm_sim::icu_link::path_for(&crack)
        .iter()
        .map(|p| [p.x_mm, p.y_mm, p.phi_deg])
        .collect();
    let f = dir.join("path.json");
    std::fs::write(&f, serde_json::to_string(&pts).unwrap()).unwrap();
    f
}

/// Status frames in bytes from the ICU line (the path's `D` acknowledgement skipped).
pub fn status_frames(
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
pub fn read_through_hangup(p: &mut TTYPort, buf: &mut [u8]) -> usize {
    match p.read(buf) {
        Ok(n) => n,
        Err(e) if e.kind() == std::io::ErrorKind::TimedOut => 0,
        Err(_) => {
            use std::os::fd::AsRawFd;
            nix::unistd::read(p.as_raw_fd(), buf).unwrap_or(0)
        }
    }
}
