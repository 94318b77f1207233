//! `acsm rig`: the hardware-in-the-loop rig. The simulation's own plant, LSS emulator and
//! pipeline run in real time; the LSS link (the LSS PC's end: pending request, one byte per
//! new value) and the robot motion link are exposed on serial ports, so `acsm follow` runs
//! against it unchanged. Metrics are the simulator's: the true distance from the tool to the
//! crack centreline at every 1 ms step.

use crate::config::SimConfig;
use crate::metrics::OffsetStats;
use crate::plant::{IssueError, KarelPlant};
use crate::sim::Recorder;
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{Scara, SlideSolver};
use acsm_karel::lss::{Dialect, LssReading, SensorLink};
use acsm_karel::motion::{Command, LineDecoder, Reply};
use acsm_karel::transport::{TransportError, open_polled, read_some as poll, write_all};
use acsm_lss::{Crack, LssEmulator, LssPipeline};
use std::time::{Duration, Instant};

#[derive(Debug, Clone, serde::Serialize)]
pub struct RigSummary {
    pub duration_s: f64,
    pub rms_offset_mm: f64,
    pub max_offset_mm: f64,
    pub followed_mm: f64,
    pub crack_length_mm: f64,
    pub completed: bool,
    pub moves: u64,
    pub refused: u64,
    pub holds: u64,
    pub lss_bytes_sent: u64,
    pub line_errors: u64,
    pub end_reason: String,
}

/// What stops the rig (or `lss-serve`, which shares it): a port, or its set-up.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    #[error("{0}")]
    Port(#[from] TransportError),
    #[error("the start pose is out of the robot's workspace: {0}")]
    Start(#[from] acsm_core::kinematics::SlideError),
    #[error("filter design: {0}")]
    Filter(#[from] acsm_core::filter::DesignError),
    #[error("the LSS pipeline: {0}")]
    Profile(#[from] acsm_core::detector::ProfileError),
}

pub struct RigOptions<'a> {
    pub lss_port: &'a str,
    pub motion_port: &'a str,
    pub crack: &'a Crack,
    pub cfg: &'a SimConfig,
    pub seed: u64,
    pub baud: u32,
    pub dialect: Dialect,
    /// Stop after this long (s) whatever happens.
    pub max_s: f64,
}

/// Runs the rig until the controller holds, a port closes or `max_s` passes; `recorder`
/// sees what a simulation log holds (the tool, the profiles and offsets, the moves taken,
/// events) — a live view (`acsm rig --foxglove`), or nothing.
pub fn run(o: &RigOptions, recorder: &mut dyn Recorder) -> Result<RigSummary, RigError> {
    let cfg = o.cfg;
    let mut lss_port = open_polled(o.lss_port, o.baud)?;
    let mut motion_port = open_polled(o.motion_port, o.baud)?;
    let slide = cfg.slide_limits();
    // The robot waits at a rest pose until the controller moves it to the crack's start.
    let h0 = o.crack.start_heading();
    let rest = o.crack.start() - Pose::new(0.0, 0.0, h0).tangent() * 60.0;
    let mut plant = KarelPlant::new(
        cfg.plant,
        SlideSolver::new(Scara::default(), slide),
        Pose::new(rest.x, rest.y, h0),
    )?;
    let mut lss = LssEmulator::new(cfg.scan, o.seed);
    let mut pipeline = LssPipeline::new(cfg.pipeline())?;
    let mut sensor = SensorLink::default();
    let mut lines = LineDecoder::default();
    let mut profile = vec![0f32; cfg.scan.points];
    let mut buf = [0u8; 256];
    let dt = cfg.plant.dt_s;
    let start = Instant::now();
    let (mut t, mut next_profile) = (0.0f64, 0.0f64);
    let mut offsets = OffsetStats::default();
    let mut following = false;
    let mut s = RigSummary {
        duration_s: 0.0,
        rms_offset_mm: 0.0,
        max_offset_mm: 0.0,
        followed_mm: 0.0,
        crack_length_mm: o.crack.length_mm(),
        completed: false,
        moves: 0,
        refused: 0,
        holds: 0,
        lss_bytes_sent: 0,
        line_errors: 0,
        end_reason: String::from("time limit"),
    };
    let length = o.crack.length_mm();
    loop {
        plant.step();
        t += dt;
        let pose = plant.pose();
        let (dist, arc) = o.crack.locate(pose.position());
        // Following starts when the tool first reaches the crack (wherever: after a search
        // in Modes 1 and 3 that is past its start), and ends at the controller's first
        // HOLD (the end of the crack, or a fault). The rig cannot tell a search from
        // following: its offsets include any search after the start.
        following |= s.holds == 0 && dist < 5.0;
        if s.holds > 0 {
            following = false;
        }
        if following {
            offsets.add(dist, arc);
        }
        recorder.plant(t, &pose, dist);
        if t >= next_profile {
            next_profile += 1.0 / cfg.scan.rate_hz;
            lss.scan(o.crack, &pose, &mut profile);
            let r = pipeline.process(&profile, cfg.scan.spacing_mm())?;
            recorder.profile(t, &pose, &profile, &r);
            if let Some(byte) = sensor.on_new_value(o.dialect, LssReading::Offset(r.offset_mm)) {
                write_all(&mut *lss_port, &[byte])?;
                s.lss_bytes_sent += 1;
            }
        }
        match poll(&mut *lss_port, &mut buf) {
            Ok(k) => buf[..k].iter().for_each(|&b| sensor.on_byte(b)),
            Err(TransportError::Closed) => {
                s.end_reason = "the LSS port was closed".into();
                break;
            }
            Err(e) => return Err(e.into()),
        }
        let got = match poll(&mut *motion_port, &mut buf) {
            Ok(k) => k,
            Err(TransportError::Closed) => {
                s.end_reason = "the motion port was closed".into();
                break;
            }
            Err(e) => return Err(e.into()),
        };
        for c in lines.commands(&buf[..got]) {
            let reply = match c {
                Ok(Command::Move {
                    x_mm,
                    y_mm,
                    heading_deg,
                }) => match plant.issue(Pose::new(x_mm, y_mm, heading_deg.to_radians())) {
                    Ok(()) => {
                        if s.moves == 0 {
                            recorder.event(t, "the controller's first move");
                        }
                        s.moves += 1;
                        recorder.command(t, &plant.last_target(), "move");
                        Reply::Ok
                    }
                    Err(IssueError::Busy) => Reply::Busy,
                    Err(IssueError::Controller(e)) => {
                        s.refused += 1;
                        Reply::Err(e.to_string())
                    }
                },
                Ok(Command::Pos) => {
                    let p = plant.pose();
                    Reply::Pos {
                        x_mm: p.x_mm,
                        y_mm: p.y_mm,
                        heading_deg: p.heading_rad.to_degrees(),
                        pending: plant.pending() as u32,
                    }
                }
                Ok(Command::Hold) => {
                    plant.hold();
                    s.holds += 1;
                    recorder.event(t, "HOLD from the controller");
                    Reply::Ok
                }
                Err(e) => {
                    s.line_errors += 1;
                    Reply::Err(e.to_string())
                }
            };
            write_all(&mut *motion_port, reply.encode().as_bytes())?;
        }
        if t > o.max_s {
            break;
        }
        // Real time: sleep until this step's wall-clock time.
        let due = Duration::from_secs_f64(t);
        if let Some(wait) = due.checked_sub(start.elapsed()) {
            std::thread::sleep(wait);
        }
    }
    recorder.event(t, &format!("rig ended: {}", s.end_reason));
    s.duration_s = t;
    s.rms_offset_mm = offsets.rms_mm();
    s.max_offset_mm = offsets.max_mm();
    s.followed_mm = offsets.followed_mm(length);
    // To where the crack last shows (see `sim::run_on_road`).
    s.completed = offsets.reached_end(
        length.min(o.crack.visible_length_mm()),
        cfg.run.end_tolerance_mm,
    );
    Ok(s)
}
