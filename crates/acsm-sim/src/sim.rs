//! The closed loop in simulated time: LSS, serial handshake, controller program and plant,
//! each at its own rate (§4.7.2–4.7.3).
//!
//! Timeline, in plant steps of `plant.dt_s`:
//! * the LSS takes a profile every 1/`scan.rate_hz` at the tool's pose *then*; its result is
//!   ready `lss_processing_s` later and becomes the latest filtered value;
//! * the controller's request (ASCII 26, §3.3.1) reaches the LSS one byte time after it is
//!   sent; the LSS answers with the next new value only while a request is pending, so the
//!   reply arrives a byte time after that value is ready (handshake delay up to ≈ 40 ms);
//! * the program then computes (`controller_compute_s`) and issues the move, blocking while
//!   two moves are pending (§4.7.1), and requests again.
//! Sensor data is therefore older than the pose it is used with; the tracker is given the
//! pose the profile was taken at (the controller's pose log at arrival minus the known
//! latency), the report's law `curpos`, as listed.

use crate::config::{Interface, SimConfig};
use crate::icu_link::IcuSim;
use crate::metrics::OffsetStats;
use crate::outcome::EndReason;
use crate::plant::{IssueError, KarelPlant};
use acsm_core::config::ConfigError;
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{PathReach, Scara, ScaraLimits, SlideError, SlideSolver, Workspace};
use acsm_core::law::ReportLaw;
use acsm_core::path::Waypoint;
use acsm_core::supervisor::{Command, Cycle, End, Mode, PathUse, State, Supervisor, Transition};
use acsm_karel::icu::StatusKind;
use acsm_lss::{Crack, LssEmulator, LssPipeline, LssReading};
use acsm_rps::config::LawKind;
use serde::Serialize;

/// The summary of SPEC §2.2 (and a little more).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    pub completed: bool,
    pub rms_offset_mm: f64,
    pub max_offset_mm: f64,
    pub lost_events: u32,
    pub searches: u32,
    /// Readings the supervisor's plausibility gate turned away (issue #11).
    #[serde(default)]
    pub implausible_readings: u32,
    /// Time spent searching and getting back onto the crack (not counted in the offsets).
    pub searching_s: f64,
    pub duration_s: f64,
    pub mean_speed_mm_s: f64,
    pub crack_length_mm: f64,
    /// How much of the crack, from its start, the robot can reach (Fig E.3) and a sensor can
    /// see: all of it, up to where it leaves the workspace, or up to the end of its last
    /// segment that shows (a crack that ends in a gap); `completed` means this part was
    /// followed.
    #[serde(default)]
    pub reachable_mm: f64,
    /// Where and why the crack leaves the workspace, if it does.
    #[serde(default)]
    pub workspace_exit: Option<String>,
    pub cycles: u64,
    /// `end_reason` (the text) and `end_code` (a stable identifier) in JSON.
    #[serde(flatten)]
    pub end: EndReason,
    pub law: String,
    pub profiles: u64,
    pub plant_steps: u64,
    pub followed_mm: f64,
    /// The control mode (§4.8.1): 1, 2 or 3.
    pub mode: u8,
    /// Paths the RPS received from the ICU (the first and every correction, §4.8.4).
    pub paths_received: u32,
    /// Times the supervisor centred on the crack (App. G `center`).
    pub centrings: u32,
    /// Status messages sent to the ICU (updates excluded).
    pub icu_messages: u32,
}

/// Time series for plots and analysis (one sample per plant step).
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub t_s: Vec<f64>,
    pub x_mm: Vec<f64>,
    pub y_mm: Vec<f64>,
    pub heading_rad: Vec<f64>,
    pub true_offset_mm: Vec<f64>,
    /// Signed crack heading minus tool heading (rad).
    pub heading_error_rad: Vec<f64>,
}

/// One LSS reading as the controller received it.
#[derive(Clone, Debug)]
pub struct ReadingSample {
    pub t_s: f64,
    pub filtered_mm: f64,
    pub raw_mm: Option<f64>,
    pub in_view: bool,
}

#[derive(Clone, Debug)]
pub struct CommandSample {
    pub t_s: f64,
    pub target: Pose,
    pub state: String,
}

pub struct SimOutput {
    pub summary: Summary,
    pub series: Series,
    pub readings: Vec<ReadingSample>,
    pub commands: Vec<CommandSample>,
}

/// A message on the ICU link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IcuMessage<'a> {
    /// RPS → ICU: a status frame's data type and the pose it reports.
    Status { kind: StatusKind, at: Pose },
    /// ICU → RPS: a path download.
    Path(&'a [Waypoint]),
}

impl IcuMessage<'_> {
    /// As a log writes it: the direction (`to_icu`, `to_rps`), the kind (App. G's name, or
    /// `path`), the pose and the path's points.
    pub fn parts(&self) -> (&'static str, &'static str, Pose, &[Waypoint]) {
        match *self {
            IcuMessage::Status { kind, at } => ("to_icu", kind.name(), at, &[]),
            // A path's pose is its start (an empty path, which no planner sends, the origin).
            IcuMessage::Path(p) => (
                "to_rps",
                "path",
                p.first().map_or(Pose::new(0.0, 0.0, 0.0), Waypoint::pose),
                p,
            ),
        }
    }
}

/// Hooks for a log writer (MCAP): called as the simulation runs.
pub trait Recorder {
    fn profile(&mut self, _t_s: f64, _tool: &Pose, _heights: &[f32], _reading: &LssReading) {}
    fn plant(&mut self, _t_s: f64, _pose: &Pose, _true_offset_mm: f64) {}
    fn command(&mut self, _t_s: f64, _target: &Pose, _state: &str) {}
    /// A supervisor step: what it was given and what it decided (for replaying a run's
    /// decisions, e.g. into a target board's fixture, or looking at one).
    fn cycle(
        &mut self,
        _t_s: f64,
        _cycle: &Cycle,
        _step: &acsm_core::supervisor::Step,
        _supervisor: &Supervisor,
    ) {
    }
    fn event(&mut self, _t_s: f64, _text: &str) {}
    /// A supervisor transition (every one is logged, App. G).
    fn state(&mut self, _t_s: f64, _mode: Mode, _transition: &Transition) {}
    /// A message on the ICU link.
    fn icu(&mut self, _t_s: f64, _message: IcuMessage) {}
    /// The tiles the VSS reported, as the ICU plans from them (Modes 1 and 3).
    fn tiles(&mut self, _t_s: f64, _tiles: &acsm_icu::tiles::TileMap) {}
    /// True when the run should stop now (a signal): it ends with
    /// [`EndReason::Interrupted`], and the recorder can still finish its log.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Records nothing.
pub struct NoRecorder;
impl Recorder for NoRecorder {}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("filter design: {0}")]
    Filter(#[from] acsm_core::filter::DesignError),
    #[error("the start pose is out of the robot's workspace: {0}")]
    Start(SlideError),
    /// App. F: a path runs one way along the slide. Refused before anything moves.
    #[error(
        "the crack turns back along x: at ({x_mm:.1}, {y_mm:.1}) mm, on its segment from vertex {vertex}, it is {tolerance_mm} mm behind the furthest x before it ({furthest_x_mm:.1} mm) (App. F: paths are monotonic in x, within slide.monotonic_tolerance_mm); split it into cracks that each run one way"
    )]
    NonMonotonic {
        vertex: usize,
        x_mm: f64,
        y_mm: f64,
        furthest_x_mm: f64,
        tolerance_mm: f64,
    },
    #[error("configuration: {0}")]
    Config(#[from] ConfigError),
    #[error("the planned path: {0}")]
    PlannedPath(#[from] acsm_core::path::PathError),
    #[error(
        "mode {0}: the report's lssint (App. D) runs Mode 2 and, with the VSS path's heading, Mode 3 (§4.8.6); Mode 1 runs on the supervisor (law.kind = \"tracker\")"
    )]
    ReportLawMode(u8),
    #[error("the LSS pipeline: {0}")]
    Profile(#[from] acsm_core::detector::ProfileError),
}

enum Phase {
    Request,
    Await,
    Computing {
        until_s: f64,
        target: Pose,
        state: &'static str,
    },
    Blocked {
        target: Pose,
        state: &'static str,
    },
}

enum Program {
    Supervised {
        // Boxed: the supervisor (3 KiB, its path inside) dwarfs the report's law.
        sup: Box<Supervisor>,
        icu: Option<IcuSim>,
    },
    /// The report's `lssint` (App. D). In Mode 3 (§4.3.3, §4.8.6) its heading comes
    /// open-loop from the VSS path at the tool's x (`heading_path`), after a first move to
    /// the path's start (§4.8.8 step 2); its PD closes the position loop on the LSS alone.
    Report {
        law: ReportLaw,
        // Boxed as the supervisor is: the path is most of the program.
        heading_path: Option<Box<acsm_core::path::PlannedPath>>,
        approach: Approach,
    },
}

/// Modes 1 and 3: the ICU end, planned from what the VSS saw of the road — or, when that
/// makes no path, why the run ends before the robot starts.
fn plan_from_vss(
    crack: &Crack,
    marks: &[acsm_lss::world::Mark],
    cfg: &SimConfig,
    seed: u64,
    recorder: &mut dyn Recorder,
) -> Result<IcuSim, EndReason> {
    let tiles = crate::vss::observe_on_road(crack, marks, &cfg.vss, seed);
    recorder.tiles(0.0, &tiles);
    IcuSim::plan(&tiles, cfg).map_err(|e| {
        let why = EndReason::NoPath(e.to_string());
        recorder.event(0.0, &why.to_string());
        why
    })
}

/// The report's Mode 3 program before `lssint` runs: the move to the ICU path's start.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Approach {
    /// Not yet issued.
    To(Pose),
    /// Issued: `lssint` starts once the robot is there (a KAREL `MOVE TO` before the loop).
    Moving,
    Done,
}

impl Program {
    /// The controller program of `law.kind`, with its path: Mode 2 taught at `start`
    /// (§4.8.5), Modes 1 and 3 with the first path the ICU planned from the VSS — or, when
    /// it planned none, why the run ends before it starts.
    fn new(
        crack: &Crack,
        marks: &[acsm_lss::world::Mark],
        cfg: &SimConfig,
        seed: u64,
        start: &Pose,
        recorder: &mut dyn Recorder,
    ) -> Result<(Self, Option<EndReason>), SimError> {
        let sup_cfg = cfg.supervisor_config()?;
        let mode = sup_cfg.mode;
        match cfg.law.kind {
            LawKind::Tracker => {
                let mut sup = Box::new(Supervisor::new(sup_cfg));
                let icu = if mode == Mode::Lss {
                    let t = sup.teach(start);
                    recorder.state(0.0, mode, &t);
                    None
                } else {
                    let icu = match plan_from_vss(crack, marks, cfg, seed, recorder) {
                        Ok(icu) => icu,
                        // What the VSS saw made no path: the robot never starts.
                        Err(why) => {
                            return Ok((Program::Supervised { sup, icu: None }, Some(why)));
                        }
                    };
                    // The first path is in before the run starts: it was planned and sent
                    // while the crack travelled the 40 ft from the camera to the robot (§1.1).
                    let first = icu.icu.initial_path();
                    recorder.icu(0.0, IcuMessage::Path(&first));
                    if let PathUse::Start(tr) = sup.path_received(&first)? {
                        recorder.state(0.0, mode, &tr);
                    }
                    Some(icu)
                };
                Ok((Program::Supervised { sup, icu }, None))
            }
            LawKind::ReportGmf | LawKind::ReportAdept => {
                let report = |heading_rad: f64, heading_path, approach| Program::Report {
                    law: ReportLaw::new(cfg.law.report(), heading_rad.to_degrees()),
                    heading_path,
                    approach,
                };
                match mode {
                    Mode::Lss => Ok((report(start.heading_rad, None, Approach::Done), None)),
                    Mode::LssWithVssDirection => {
                        let first = match plan_from_vss(crack, marks, cfg, seed, recorder) {
                            Ok(icu) => icu.icu.initial_path(),
                            Err(why) => {
                                let program = report(start.heading_rad, None, Approach::Done);
                                return Ok((program, Some(why)));
                            }
                        };
                        recorder.icu(0.0, IcuMessage::Path(&first));
                        let path = acsm_core::path::PlannedPath::new(&first)?;
                        let at = path.start();
                        Ok((
                            report(at.heading_rad, Some(Box::new(path)), Approach::To(at)),
                            None,
                        ))
                    }
                    other => Err(SimError::ReportLawMode(other.number())),
                }
            }
        }
    }

    fn law_name(&self, cfg: &SimConfig) -> &'static str {
        match cfg.law.kind {
            LawKind::Tracker => "tracker",
            LawKind::ReportGmf => "report-gmf",
            LawKind::ReportAdept => "report-adept",
        }
    }

    /// The ICU link at `t`, both ways: the ICU answers the frames that have arrived, and the
    /// paths that have arrived go to the supervisor. `Some` when the ICU ended the job.
    fn exchange_with_icu(&mut self, t: f64, recorder: &mut dyn Recorder) -> Option<EndReason> {
        let Program::Supervised {
            sup,
            icu: Some(icu),
        } = self
        else {
            return None;
        };
        icu.answer(t);
        while let Some(path) = icu.delivered(t) {
            recorder.icu(t, IcuMessage::Path(&path));
            match sup.path_received(&path) {
                Ok(PathUse::Start(tr)) => recorder.state(t, sup.mode(), &tr),
                Ok(PathUse::Updated) => recorder.event(t, "path updated while following"),
                Ok(PathUse::Stale) => recorder.event(
                    t,
                    "path answers an older report (the crack is off it): kept, still waiting",
                ),
                Err(e) => recorder.event(t, &format!("ICU path refused: {e}")),
            }
        }
        let why = match icu.finished? {
            StatusKind::NoCrack => EndReason::IcuNoCrack,
            _ => EndReason::IcuEndCrack,
        };
        recorder.event(t, &why.to_string());
        Some(why)
    }

    /// Searching for a lost crack (App. G).
    fn searching(&self) -> bool {
        matches!(self, Program::Supervised { sup, .. } if sup.state() == State::Searching)
    }

    /// Following the crack: the state in which offsets count (SPEC §2.2).
    fn following(&self) -> bool {
        match self {
            // The moves that finish the path still follow the crack.
            Program::Supervised { sup, .. } => {
                sup.following() || sup.state() == State::Ended(End::EndOfCrack)
            }
            Program::Report { approach, .. } => *approach == Approach::Done,
        }
    }
}

pub fn run(
    crack: &Crack,
    cfg: &SimConfig,
    seed: u64,
    recorder: &mut dyn Recorder,
) -> Result<SimOutput, SimError> {
    run_on_road(crack, &[], cfg, seed, recorder)
}

/// As [`run`], with a road's `marks` beside the crack (a road file, issue #13): the LSS sees
/// them by their height (paint raised, stains not at all), the VSS camera (`[vss] source =
/// "image"`) by their grey.
pub fn run_on_road(
    crack: &Crack,
    marks: &[acsm_lss::world::Mark],
    cfg: &SimConfig,
    seed: u64,
    recorder: &mut dyn Recorder,
) -> Result<SimOutput, SimError> {
    cfg.check()?;
    let dt = cfg.plant.dt_s;
    let sup_cfg = cfg.supervisor_config()?;
    let mode = sup_cfg.mode;
    // The taught start (Mode 2, §4.8.5): the crack's start and direction, possibly off it.
    // In Modes 1 and 3 the robot starts there too and goes to the start of the ICU's path.
    let h0 = crack.start_heading();
    let start = Pose::new(0.0, 0.0, h0);
    let s0 = crack.start() + Pose::new(0.0, 0.0, h0).normal() * cfg.run.start_offset_mm;
    let start = Pose {
        x_mm: s0.x,
        y_mm: s0.y,
        ..start
    };

    let arm = Scara {
        limits: ScaraLimits::default(),
    };
    let slide = cfg.slide_limits();
    let mut plant =
        KarelPlant::new(cfg.plant, SlideSolver::new(arm, slide), start).map_err(SimError::Start)?;
    // The whole crack against the workspace before anything moves (issue #12): a crack
    // that turns back in x is refused; one that leaves the workspace is followed to the
    // edge and the run says where.
    let ws = Workspace::new(arm, slide);
    let vertices: Vec<(f64, f64)> = crack.vertices().map(|(p, _, _)| (p.x, p.y)).collect();
    let reach = ws.check_path(vertices.iter().copied(), 5.0);
    let exit = workspace_exit(&reach, &ws);
    if let Some(stop) = reach.stop {
        if let SlideError::NonMonotonic { previous_x_mm, .. } = stop.error {
            return Err(SimError::NonMonotonic {
                vertex: stop.vertex,
                x_mm: stop.x_mm,
                y_mm: stop.y_mm,
                furthest_x_mm: previous_x_mm,
                tolerance_mm: slide.monotonic_tolerance_mm,
            });
        }
    }
    if let Some(e) = &exit {
        recorder.event(0.0, &format!("notice: {e}"));
    }
    // The end to reach: the workspace's, and no further than the crack shows (a crack that
    // ends in a gap ended where it was last seen: rough seeds 1105 and 1025 stopped there
    // and were counted short of the invisible end).
    let reachable = reach.reachable_mm.min(crack.visible_length_mm());
    let mut lss = LssPc::new(cfg, seed, marks)?;
    let (mut program, unplanned) = Program::new(crack, marks, cfg, seed, &start, recorder)?;
    if let Program::Report {
        approach: Approach::To(_),
        ..
    } = &program
    {
        plant.begin_path();
    }

    let length = crack.length_mm();
    // Modes 1 and 3 wait for paths on a 4800 baud line: allow for a few.
    let icu_allowance = if mode == Mode::Lss { 0.0 } else { 20.0 };
    let timeout_s = cfg.run.timeout_factor * length / cfg.plant.speed_mm_s + 5.0 + icu_allowance;

    let mut readings = Vec::new();

    let mut t = 0.0f64;
    let mut steps = 0u64;
    let mut next_stream_s = 0.0;
    let mut phase = Phase::Request;
    let mut truth = Truth::new(mode != Mode::Lss);
    let mut end_reason = EndReason::Timeout;
    let mut completed = false;
    let mut icu_messages = 0u32;
    let mut issues = Issues::default();
    // The program has ended (end_crack or no_crack): the moves already issued finish.
    let mut stopping: Option<EndReason> = unplanned;
    let streaming = cfg.plant.interface == Interface::Streaming;
    // The LSS profile count at the streaming program's last decision.
    let mut decided_profile = u64::MAX;

    loop {
        plant.step();
        t += dt;
        steps += 1;
        let pose = plant.pose();

        // The moves issued while following are following until the plant has done them.
        let finishing = !streaming && plant.moves_completed() < issues.last_following;
        let dist = truth.sample(crack, t, steps, &pose, program.following() || finishing, dt);
        recorder.plant(t, &pose, dist);

        if truth
            .offsets
            .reached_end(reachable, cfg.run.end_tolerance_mm)
        {
            completed = true;
            end_reason = match &exit {
                None => EndReason::EndOfCrack,
                Some(e) => EndReason::WorkspaceEdge(e.clone()),
            };
            break;
        }
        if t > timeout_s {
            break;
        }
        if steps % 64 == 0 && recorder.cancelled() {
            end_reason = EndReason::Interrupted;
            break;
        }
        if let Some(why) = &stopping {
            if plant.idle() {
                end_reason = why.clone();
                break;
            }
            continue;
        }

        // The ICU link, both ways.
        if let Some(why) = program.exchange_with_icu(t, recorder) {
            end_reason = why.clone();
            stopping = Some(why);
            continue;
        }

        // The LSS PC: scan at its own rate, analyse, answer a pending request.
        lss.step(t, crack, &pose, streaming, recorder)?;

        // The controller program.
        let mut ctx = Ctx {
            cfg,
            t,
            recorder: &mut *recorder,
            icu_messages: &mut icu_messages,
        };
        if streaming {
            if t + 1e-12 >= next_stream_s {
                next_stream_s += cfg.plant.stream_period_s;
                // A search steps on a new profile only: each period brings the newest
                // reading, and for several periods that is the same one — the search had
                // stepped through both sides in 80 ms on two profiles (issue #12, `rough`
                // at 2 MPH: 33 of 200 runs lost so). Following uses it every period.
                let fresh = lss.profiles != decided_profile;
                let latest = lss.latest.filter(|_| fresh || !program.searching());
                if latest.is_some() {
                    decided_profile = lss.profiles;
                }
                if let Some((r, at)) = latest {
                    match decide(&mut program, &mut ctx, &plant, &r, &at) {
                        Decision::Move(target, state) => {
                            let mut issued = plant.issue(target).map(|()| target);
                            if issued.is_err() {
                                // A refused search point: the other side of the search.
                                if let Some(Decision::Move(p, _)) =
                                    refused(&mut program, &mut ctx, &plant, &at)
                                {
                                    issued = plant.issue(p).map(|()| p);
                                }
                            }
                            match issued {
                                Ok(target) => issues.record(
                                    t,
                                    target,
                                    state,
                                    program.following(),
                                    &mut *recorder,
                                ),
                                Err(e) => match to_the_edge(&mut plant, target, &e, &exit) {
                                    Some((edge, why)) => {
                                        issues.record(
                                            t,
                                            edge,
                                            state,
                                            program.following(),
                                            &mut *recorder,
                                        );
                                        recorder.event(t, &why.to_string());
                                        stopping = Some(why);
                                    }
                                    None => {
                                        end_reason = controller_error(e);
                                        break;
                                    }
                                },
                            }
                        }
                        Decision::Wait => {}
                        Decision::Stop(why) => {
                            recorder.event(t, &why.to_string());
                            stopping = Some(why);
                        }
                    }
                }
            }
            continue;
        }
        match phase {
            Phase::Request => {
                lss.request(t);
                phase = Phase::Await;
            }
            Phase::Await => {
                if let Some((arrive, r, at)) = lss.reply {
                    if t + 1e-12 >= arrive {
                        lss.reply = None;
                        readings.push(ReadingSample {
                            t_s: t,
                            filtered_mm: r.offset_mm,
                            raw_mm: r.raw.map(|c| c.offset_mm),
                            in_view: r.crack_in_view(),
                        });
                        match decide(&mut program, &mut ctx, &plant, &r, &at) {
                            Decision::Move(target, state) => {
                                phase = Phase::Computing {
                                    until_s: t + cfg.timing.controller_compute_s,
                                    target,
                                    state,
                                }
                            }
                            Decision::Wait => phase = Phase::Request,
                            Decision::Stop(why) => {
                                recorder.event(t, &why.to_string());
                                stopping = Some(why);
                                continue;
                            }
                        }
                    }
                }
            }
            Phase::Computing {
                until_s,
                target,
                state,
            } => {
                if t + 1e-12 >= until_s {
                    phase = Phase::Blocked { target, state };
                }
            }
            Phase::Blocked { .. } => {}
        }
        if let Phase::Blocked { target, state } = phase {
            match plant.issue(target) {
                Ok(()) => {
                    issues.record(t, target, state, program.following(), &mut *recorder);
                    phase = Phase::Request;
                }
                Err(IssueError::Busy) => {}
                Err(e) => {
                    let why = format!("target refused: {}", controller_error(e.clone()));
                    ctx.recorder.event(t, &why);
                    let answer = refused(&mut program, &mut ctx, &plant, &plant.pose());
                    match answer {
                        // A search point out of range ends that side of the search (App. G
                        // bounded search; never a command outside the workspace).
                        Some(Decision::Move(p, state)) => {
                            phase = Phase::Blocked { target: p, state }
                        }
                        Some(Decision::Wait) => phase = Phase::Request,
                        Some(Decision::Stop(why)) => {
                            recorder.event(t, &why.to_string());
                            stopping = Some(why);
                        }
                        None => match to_the_edge(&mut plant, target, &e, &exit) {
                            Some((edge, why)) => {
                                issues.record(t, edge, state, program.following(), &mut *recorder);
                                recorder.event(t, &why.to_string());
                                stopping = Some(why);
                                phase = Phase::Request;
                            }
                            None => {
                                end_reason = controller_error(e);
                                recorder.event(t, &end_reason.to_string());
                                break;
                            }
                        },
                    }
                }
            }
        }
    }

    let followed = truth.offsets.followed_mm(length);
    let (searches, centrings, paths_received, lost_events, implausible_readings) = match &program {
        Program::Supervised { sup, .. } => (
            sup.searches,
            sup.centrings,
            sup.paths,
            sup.lost_events,
            sup.implausible,
        ),
        Program::Report { .. } => (0, 0, 0, 0, 0),
    };
    let summary = Summary {
        completed,
        rms_offset_mm: truth.offsets.rms_mm(),
        max_offset_mm: truth.offsets.max_mm(),
        lost_events,
        searches,
        implausible_readings,
        searching_s: truth.searching_s,
        duration_s: t,
        mean_speed_mm_s: followed / t.max(1e-9),
        crack_length_mm: length,
        reachable_mm: reachable,
        workspace_exit: exit,
        cycles: issues.cycles,
        end: end_reason,
        law: program.law_name(cfg).into(),
        profiles: lss.profiles,
        plant_steps: steps,
        followed_mm: followed,
        mode: mode.number(),
        paths_received,
        centrings,
        icu_messages,
    };
    Ok(SimOutput {
        summary,
        series: truth.series,
        readings,
        commands: issues.commands,
    })
}

/// The LSS PC in simulated time (§3.3.1, §4.7.2): it scans every 1/`scan.rate_hz` at the
/// tool's pose then, its result is ready `lss_processing_s` later and becomes the latest
/// filtered value, and it answers the controller's request (ASCII 26, one byte time on the
/// line each way) with the first new value after the request arrived.
struct LssPc {
    sensor: LssEmulator,
    pipeline: LssPipeline,
    profile: Vec<f32>,
    period_s: f64,
    processing_s: f64,
    byte_s: f64,
    spacing_mm: f64,
    next_profile_s: f64,
    /// A profile being processed: (ready at, heights taken at pose).
    processing: Option<(f64, Pose)>,
    /// When the pending request reached the LSS PC.
    request_at_s: Option<f64>,
    /// The reply on its way: (arrives at, reading, pose of its profile).
    reply: Option<(f64, LssReading, Pose)>,
    /// The newest reading (a streaming interface takes it every period).
    latest: Option<(LssReading, Pose)>,
    profiles: u64,
}

impl LssPc {
    fn new(cfg: &SimConfig, seed: u64, marks: &[acsm_lss::world::Mark]) -> Result<Self, SimError> {
        Ok(Self {
            sensor: LssEmulator::new(cfg.scan, seed).with_marks(marks.to_vec()),
            pipeline: LssPipeline::new(cfg.pipeline())?,
            profile: vec![0f32; cfg.scan.points],
            period_s: 1.0 / cfg.scan.rate_hz,
            processing_s: cfg.timing.lss_processing_s,
            byte_s: cfg.timing.byte_time_s(),
            spacing_mm: cfg.scan.spacing_mm(),
            next_profile_s: 0.0,
            processing: None,
            request_at_s: None,
            reply: None,
            latest: None,
            profiles: 0,
        })
    }

    /// The controller sends a request at `t`; it arrives a byte time later.
    fn request(&mut self, t: f64) {
        self.request_at_s = Some(t + self.byte_s);
    }

    /// One plant step at `t` with the tool at `pose`: scan, finish processing, answer.
    /// `streaming`: every new value goes out (no handshake).
    fn step(
        &mut self,
        t: f64,
        crack: &Crack,
        pose: &Pose,
        streaming: bool,
        recorder: &mut dyn Recorder,
    ) -> Result<(), SimError> {
        if t + 1e-12 >= self.next_profile_s && self.processing.is_none() {
            self.sensor.scan(crack, pose, &mut self.profile);
            self.processing = Some((t + self.processing_s, *pose));
            self.next_profile_s += self.period_s;
        }
        if let Some((ready, at)) = self.processing {
            if t + 1e-12 >= ready {
                self.processing = None;
                let r = self.pipeline.process(&self.profile, self.spacing_mm)?;
                self.profiles += 1;
                recorder.profile(t, &at, &self.profile, &r);
                self.latest = Some((r, at));
                if streaming || self.request_at_s.is_some_and(|q| q <= t) {
                    self.request_at_s = None;
                    self.reply = Some((t + self.byte_s, r, at));
                }
            }
        }
        Ok(())
    }
}

/// The true error, sampled at every plant step (SPEC §2.2): the distance to the centreline
/// while the crack is being followed, the series for plots, and the time off the crack.
struct Truth {
    offsets: OffsetStats,
    series: Series,
    /// The crack segment the tool was nearest last step (the search starts there).
    nearest_segment: usize,
    /// Off the crack: searching, centring, waiting for the ICU or on the way back.
    off_crack: bool,
    /// Following again for this long since the last time off the crack.
    rejoin_s: f64,
    searching_s: f64,
}

impl Truth {
    fn new(off_crack: bool) -> Self {
        Self {
            offsets: OffsetStats::default(),
            series: Series::default(),
            nearest_segment: 0,
            off_crack,
            rejoin_s: 0.0,
            searching_s: 0.0,
        }
    }

    /// One plant step at `t` (the `steps`th) with the tool at `pose`; `following`: the
    /// program follows (or the plant completes moves issued while it did). Returns the
    /// distance to the centreline.
    fn sample(
        &mut self,
        crack: &Crack,
        t: f64,
        steps: u64,
        pose: &Pose,
        following: bool,
        dt: f64,
    ) -> f64 {
        // The search starts from the last nearest segment (a full search every 100 steps
        // keeps it honest should the tool ever jump).
        let (dist, arc, seg) = if steps % 100 == 1 {
            let (d, a) = crack.locate(pose.position());
            let k = crack
                .segments
                .iter()
                .position(|g| a <= g.start_mm + g.length_mm())
                .unwrap_or(0);
            (d, a, k)
        } else {
            crack.locate_near(pose.position(), self.nearest_segment, 8)
        };
        self.nearest_segment = seg;
        let crack_heading = crack.heading_of(seg);
        // A search, a centring, a wait for the ICU and the way back onto the crack (until
        // the tool is within 2 mm of it again, or has followed for half a second) are not
        // following.
        if !following {
            self.off_crack = true;
            self.rejoin_s = 0.0;
        } else if self.off_crack {
            self.rejoin_s += dt;
            if dist < 2.0 || self.rejoin_s >= 0.5 {
                self.off_crack = false;
            }
        }
        if self.off_crack {
            self.searching_s += dt;
        } else {
            self.offsets.add(dist, arc);
        }
        let s = &mut self.series;
        s.t_s.push(t);
        s.x_mm.push(pose.x_mm);
        s.y_mm.push(pose.y_mm);
        s.heading_rad.push(pose.heading_rad);
        s.true_offset_mm.push(dist);
        s.heading_error_rad
            .push(acsm_core::angle::wrap_rad(crack_heading - pose.heading_rad));
        dist
    }
}

/// The moves the plant accepted.
#[derive(Default)]
struct Issues {
    cycles: u64,
    /// How many had been issued when the last one decided while following went out.
    last_following: u64,
    commands: Vec<CommandSample>,
}

impl Issues {
    fn record(
        &mut self,
        t: f64,
        target: Pose,
        state: &str,
        following: bool,
        recorder: &mut dyn Recorder,
    ) {
        self.cycles += 1;
        if following {
            self.last_following = self.cycles;
        }
        self.commands.push(CommandSample {
            t_s: t,
            target,
            state: state.into(),
        });
        recorder.command(t, &target, state);
    }
}

enum Decision {
    Move(Pose, &'static str),
    /// Nothing to issue: read the LSS again.
    Wait,
    /// The program is over: the reason.
    Stop(EndReason),
}

/// What the program's decisions need besides the program and the plant.
struct Ctx<'a> {
    cfg: &'a SimConfig,
    t: f64,
    recorder: &'a mut dyn Recorder,
    icu_messages: &'a mut u32,
}

/// Logs a supervisor step's transition and signal, queues the signal for the ICU, and
/// turns its command into a decision.
fn supervised(
    sup: &Supervisor,
    icu: &mut Option<IcuSim>,
    ctx: &mut Ctx,
    s: acsm_core::supervisor::Step,
) -> Decision {
    let t = ctx.t;
    if let Some(tr) = s.transition {
        ctx.recorder.state(t, sup.mode(), &tr);
    }
    if let Some(sig) = s.signal {
        *ctx.icu_messages += 1;
        let kind = acsm_rps::signals::status_kind(sig.kind);
        ctx.recorder.icu(t, IcuMessage::Status { kind, at: sig.at });
        if let Some(icu) = icu {
            icu.receive(t, sig);
        }
    }
    match s.command {
        Command::Move(p) => Decision::Move(p, s.detail.label(sup.state())),
        Command::Wait => Decision::Wait,
        Command::Hold => Decision::Stop(match sup.state() {
            State::Ended(End::EndOfCrack) => EndReason::EndOfPath,
            State::Ended(End::NoCrack) if sup.searches > 0 => EndReason::SearchFoundNothing,
            _ => EndReason::Lost,
        }),
    }
}

fn cycle_of(cfg: &SimConfig, plant: &KarelPlant, r: Option<&LssReading>, at: &Pose) -> Cycle {
    Cycle {
        sensed_at: if cfg.law.lag_compensation {
            *at
        } else {
            plant.pose()
        },
        offset_mm: r.and_then(|r| r.crack_in_view().then_some(r.offset_mm)),
        from: plant.last_target(),
        pose: plant.pose(),
        moves_pending: plant.pending() as u32,
    }
}

fn decide(
    program: &mut Program,
    ctx: &mut Ctx,
    plant: &KarelPlant,
    r: &LssReading,
    at: &Pose,
) -> Decision {
    match program {
        Program::Supervised { sup, icu } => {
            let c = cycle_of(ctx.cfg, plant, Some(r), at);
            let s = sup.step(&c);
            ctx.recorder.cycle(ctx.t, &c, &s, sup);
            supervised(sup, icu, ctx, s)
        }
        Program::Report {
            law,
            heading_path,
            approach,
        } => {
            match *approach {
                Approach::To(at) => {
                    *approach = Approach::Moving;
                    return Decision::Move(at, "to the path's start");
                }
                Approach::Moving if !plant.idle() => return Decision::Wait,
                Approach::Moving => *approach = Approach::Done,
                Approach::Done => {}
            }
            // §3.3.3: the GMF program sees the saturated, filtered value while the crack is
            // out of view, never "no crack found".
            let pose = plant.pose();
            let target = match heading_path {
                Some(path) => law.step_with_heading(
                    &pose,
                    Some(r.offset_mm),
                    path.direction_at_x(pose.x_mm).to_degrees(),
                ),
                None => law.step(&pose, Some(r.offset_mm)),
            };
            Decision::Move(
                target,
                if r.crack_in_view() {
                    "following"
                } else {
                    "saturated"
                },
            )
        }
    }
}

/// The controller refused the last target: the search's answer, or `None` for a fault.
fn refused(
    program: &mut Program,
    ctx: &mut Ctx,
    plant: &KarelPlant,
    at: &Pose,
) -> Option<Decision> {
    match program {
        Program::Supervised { sup, icu } => {
            let c = cycle_of(ctx.cfg, plant, None, at);
            let s = sup.refused(&c)?;
            Some(supervised(sup, icu, ctx, s))
        }
        Program::Report { .. } => None,
    }
}

/// Where and why a crack leaves the workspace, in words: how far along, the point, the
/// segment, the robot's reason and the usable x at that y.
fn workspace_exit(reach: &PathReach, ws: &Workspace) -> Option<String> {
    let s = reach.stop?;
    if matches!(s.error, SlideError::NonMonotonic { .. }) {
        return None;
    }
    let usable = ws
        .usable_x(s.y_mm)
        .map_or_else(|| "no x".to_string(), |u| u.to_string());
    Some(format!(
        "the crack leaves the workspace {:.0} mm along (of {:.0} mm), at ({:.1}, {:.1}) mm on its segment from vertex {}: {}; the usable workspace at y = {:.0} mm is {usable}",
        s.along_mm, reach.length_mm, s.x_mm, s.y_mm, s.vertex, s.error, s.y_mm
    ))
}

/// A target outside the workspace while following (refused for being out of the robot's
/// reach or configuration, not for a step too long or a turn back): the controller goes as
/// far toward it as the workspace allows — the last admissible point on the way, to 0.1 mm —
/// and ends the job there. Never a command outside the workspace (issue #12).
fn to_the_edge(
    plant: &mut KarelPlant,
    target: Pose,
    e: &IssueError,
    exit: &Option<String>,
) -> Option<(Pose, EndReason)> {
    let IssueError::Controller(
        err @ (SlideError::Unreachable { .. } | SlideError::ConfigurationChange { .. }),
    ) = e
    else {
        return None;
    };
    let from = plant.last_target();
    let along = |f: f64| Pose {
        x_mm: from.x_mm + (target.x_mm - from.x_mm) * f,
        y_mm: from.y_mm + (target.y_mm - from.y_mm) * f,
        heading_rad: target.heading_rad,
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let span = (target.position() - from.position()).norm();
    while (hi - lo) * span > 0.1 {
        let mid = 0.5 * (lo + hi);
        if plant.admits(&along(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let edge = along(lo);
    plant.issue(edge).ok()?;
    let why = exit.clone().unwrap_or_else(|| {
        format!(
            "a target at ({:.1}, {:.1}) mm is outside it and was not commanded: {err}",
            target.x_mm, target.y_mm
        )
    });
    Some((edge, EndReason::WorkspaceEdge(why)))
}

fn controller_error(e: IssueError) -> EndReason {
    match e {
        IssueError::Controller(s) => EndReason::ControllerError(s.to_string()),
        IssueError::Busy => EndReason::ControllerBusy,
    }
}

#[cfg(test)]
mod tests;
