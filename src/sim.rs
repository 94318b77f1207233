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

use crate::config::{Interface, LawKind, SimConfig};
use crate::plant::{IssueError, KarelPlant};
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{Scara, ScaraLimits, SlideError, SlideLimits, SlideSolver};
use acsm_core::law::{PathTracker, ReportLaw, Search, SearchConfig, SearchStep, TrackState};
use acsm_lss::{Crack, LssEmulator, LssPipeline, LssReading, PipelineConfig};
use serde::Serialize;

/// The summary of SPEC §2.2 (and a little more).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    pub completed: bool,
    pub rms_offset_mm: f64,
    pub max_offset_mm: f64,
    pub lost_events: u32,
    pub searches: u32,
    /// Time spent searching and getting back onto the crack (not counted in the offsets).
    pub searching_s: f64,
    pub duration_s: f64,
    pub mean_speed_mm_s: f64,
    pub crack_length_mm: f64,
    pub cycles: u64,
    pub end_reason: String,
    pub law: String,
    pub profiles: u64,
    pub plant_steps: u64,
    pub followed_mm: f64,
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

/// Hooks for a log writer (MCAP): called as the simulation runs.
pub trait Recorder {
    fn profile(&mut self, _t_s: f64, _tool: &Pose, _heights: &[f32], _reading: &LssReading) {}
    fn plant(&mut self, _t_s: f64, _pose: &Pose, _true_offset_mm: f64) {}
    fn command(&mut self, _t_s: f64, _target: &Pose, _state: &str) {}
    fn event(&mut self, _t_s: f64, _text: &str) {}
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
    #[error("configuration: {0}")]
    Config(String),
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
    Tracker {
        tracker: PathTracker,
        search: Option<Search>,
        searches: u32,
    },
    Report(ReportLaw),
}

impl Program {
    fn searching(&self) -> bool {
        matches!(
            self,
            Program::Tracker {
                search: Some(_),
                ..
            }
        )
    }

    /// Why a run ended on a lost crack.
    fn lost_reason(&self) -> String {
        if self.searches() > 0 {
            "crack lost: the search found nothing (no_crack)".into()
        } else {
            "crack lost".into()
        }
    }

    fn searches(&self) -> u32 {
        match self {
            Program::Tracker { searches, .. } => *searches,
            Program::Report(_) => 0,
        }
    }

    /// The controller refused a target: while searching, that side of the search ends.
    fn refused(&mut self) -> Option<Decision> {
        match self {
            Program::Tracker {
                search: Some(s), ..
            } => Some(match s.refused() {
                SearchStep::Move(p) => Decision::Move(p, "searching"),
                _ => Decision::Lost,
            }),
            _ => None,
        }
    }
}

pub fn run(
    crack: &Crack,
    cfg: &SimConfig,
    seed: u64,
    recorder: &mut dyn Recorder,
) -> Result<SimOutput, SimError> {
    validate(cfg)?;
    let dt = cfg.plant.dt_s;
    // The taught start (Mode 2, §4.8.5): the crack's start and direction, possibly off it.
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
    let slide = SlideLimits {
        min_mm: cfg.slide.min_mm,
        max_mm: cfg.slide.max_mm,
        arc_radius_mm: cfg.slide.arc_radius_mm,
        monotonic_tolerance_mm: cfg.slide.monotonic_tolerance_mm,
    };
    let mut plant =
        KarelPlant::new(cfg.plant, SlideSolver::new(arm, slide), start).map_err(SimError::Start)?;
    let mut lss = LssEmulator::new(cfg.scan, seed);
    let pcfg = PipelineConfig {
        detector: cfg.detector.into(),
        filter: cfg.filter_spec(),
        saturation_mm: cfg.scan.fov_mm / 2.0,
    };
    let mut pipeline = LssPipeline::new(pcfg)?;
    let mut program = match cfg.law.kind {
        LawKind::Tracker => Program::Tracker {
            tracker: PathTracker::new(cfg.law.tracker(&cfg.scan, pcfg.saturation_mm), &start),
            search: None,
            searches: 0,
        },
        LawKind::ReportGmf | LawKind::ReportAdept => {
            Program::Report(ReportLaw::new(cfg.law.report(), h0.to_degrees()))
        }
    };
    let law_name = match cfg.law.kind {
        LawKind::Tracker => "tracker",
        LawKind::ReportGmf => "report-gmf",
        LawKind::ReportAdept => "report-adept",
    };

    let length = crack.length_mm();
    let timeout_s = cfg.run.timeout_factor * length / cfg.plant.speed_mm_s + 5.0;
    let byte_s = cfg.timing.byte_time_s();
    let profile_period = 1.0 / cfg.scan.rate_hz;

    let mut series = Series::default();
    let mut readings = Vec::new();
    let mut commands = Vec::new();
    let mut profile = vec![0f32; cfg.scan.points];

    let mut t = 0.0f64;
    let mut steps = 0u64;
    let mut next_profile_s = 0.0;
    // A profile being processed: (ready at, heights taken at pose).
    let mut processing: Option<(f64, Pose)> = None;
    let mut request_at_lss_s: Option<f64> = None;
    let mut reply: Option<(f64, LssReading, Pose)> = None;
    let mut latest_for_stream: Option<(LssReading, Pose)> = None;
    let mut next_stream_s = 0.0;
    let mut phase = Phase::Request;
    let mut cycles = 0u64;
    let mut lost_events = 0u32;
    let mut profiles = 0u64;
    let (mut sum_sq, mut n_samples, mut max_off) = (0.0f64, 0u64, 0.0f64);
    let mut best_arc = 0.0f64;
    let mut nearest_segment = 0usize;
    let mut off_crack = false;
    let mut searching_s = 0.0f64;
    let mut end_reason = String::from("timeout");
    let mut completed = false;
    let streaming = cfg.plant.interface == Interface::Streaming;

    loop {
        plant.step();
        t += dt;
        steps += 1;
        let pose = plant.pose();

        // True error: distance to the centreline while the crack is being followed. The
        // search starts from the last nearest segment (a full search every 100 steps keeps
        // it honest should the tool ever jump).
        let (dist, arc, seg) = if steps % 100 == 1 {
            let (d, a) = crack.locate(pose.position());
            let k = crack
                .segments
                .iter()
                .position(|g| a <= g.start_mm + g.length_mm())
                .unwrap_or(0);
            (d, a, k)
        } else {
            crack.locate_near(pose.position(), nearest_segment, 8)
        };
        nearest_segment = seg;
        best_arc = best_arc.max(arc);
        let crack_heading = crack.heading_of(seg);
        // SPEC §2.2: sampled while following. A search (and the way back onto the crack,
        // until the tool is within 2 mm of it again) is not following.
        if program.searching() {
            off_crack = true;
        } else if off_crack && dist < 2.0 {
            off_crack = false;
        }
        if off_crack {
            searching_s += dt;
        } else {
            sum_sq += dist * dist;
            n_samples += 1;
            max_off = max_off.max(dist);
        }
        series.t_s.push(t);
        series.x_mm.push(pose.x_mm);
        series.y_mm.push(pose.y_mm);
        series.heading_rad.push(pose.heading_rad);
        series.true_offset_mm.push(dist);
        series
            .heading_error_rad
            .push(acsm_core::angle::wrap_rad(crack_heading - pose.heading_rad));
        recorder.plant(t, &pose, dist);

        if best_arc >= length - cfg.run.end_tolerance_mm {
            completed = true;
            end_reason = "reached the end of the crack".into();
            break;
        }
        if t > timeout_s {
            break;
        }

        // The LSS PC: scan at its own rate, analyse, answer a pending request.
        if t + 1e-12 >= next_profile_s && processing.is_none() {
            lss.scan(crack, &pose, &mut profile);
            processing = Some((t + cfg.timing.lss_processing_s, pose));
            next_profile_s += profile_period;
        }
        if let Some((ready, at)) = processing {
            if t + 1e-12 >= ready {
                processing = None;
                let spacing = cfg.scan.spacing_mm();
                let r = pipeline
                    .process(&profile, spacing)
                    .map_err(|e| SimError::Config(e.to_string()))?;
                profiles += 1;
                recorder.profile(t, &at, &profile, &r);
                latest_for_stream = Some((r, at));
                if streaming || request_at_lss_s.is_some_and(|q| q <= t) {
                    request_at_lss_s = None;
                    reply = Some((t + byte_s, r, at));
                }
            }
        }

        // The controller program.
        if streaming {
            if t + 1e-12 >= next_stream_s {
                next_stream_s += cfg.plant.stream_period_s;
                if let Some((r, at)) = latest_for_stream {
                    match decide(&mut program, cfg, &plant, &r, &at, &mut lost_events) {
                        Decision::Move(target, state) => {
                            if let Err(e) = plant.issue(target) {
                                // A refused search point: the other side of the search.
                                let retry = match program.refused() {
                                    Some(Decision::Move(p, _)) => plant.issue(p).is_ok(),
                                    _ => false,
                                };
                                if !retry {
                                    end_reason = controller_error(e);
                                    break;
                                }
                            }
                            cycles += 1;
                            commands.push(CommandSample {
                                t_s: t,
                                target,
                                state: state.into(),
                            });
                            recorder.command(t, &target, state);
                        }
                        Decision::Lost => {
                            end_reason = program.lost_reason();
                            recorder.event(t, &end_reason);
                            break;
                        }
                    }
                }
            }
            continue;
        }
        match phase {
            Phase::Request => {
                request_at_lss_s = Some(t + byte_s);
                phase = Phase::Await;
            }
            Phase::Await => {
                if let Some((arrive, r, at)) = reply {
                    if t + 1e-12 >= arrive {
                        reply = None;
                        readings.push(ReadingSample {
                            t_s: t,
                            filtered_mm: r.offset_mm,
                            raw_mm: r.raw.map(|c| c.offset_mm),
                            in_view: r.crack_in_view(),
                        });
                        match decide(&mut program, cfg, &plant, &r, &at, &mut lost_events) {
                            Decision::Move(target, state) => {
                                phase = Phase::Computing {
                                    until_s: t + cfg.timing.controller_compute_s,
                                    target,
                                    state,
                                }
                            }
                            Decision::Lost => {
                                end_reason = program.lost_reason();
                                recorder.event(t, &end_reason);
                                break;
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
                    cycles += 1;
                    commands.push(CommandSample {
                        t_s: t,
                        target,
                        state: state.into(),
                    });
                    recorder.command(t, &target, state);
                    phase = Phase::Request;
                }
                Err(IssueError::Busy) => {}
                Err(e) => match program.refused() {
                    // A search point out of range ends that side of the search (App. G
                    // bounded search; never a command outside the workspace).
                    Some(Decision::Move(p, state)) => phase = Phase::Blocked { target: p, state },
                    Some(Decision::Lost) => {
                        end_reason = program.lost_reason();
                        recorder.event(t, &end_reason);
                        break;
                    }
                    None => {
                        end_reason = controller_error(e);
                        recorder.event(t, &end_reason);
                        break;
                    }
                },
            }
        }
    }

    let followed = best_arc.min(length);
    let summary = Summary {
        completed,
        rms_offset_mm: (sum_sq / n_samples.max(1) as f64).sqrt(),
        max_offset_mm: max_off,
        lost_events,
        searches: program.searches(),
        searching_s,
        duration_s: t,
        mean_speed_mm_s: followed / t.max(1e-9),
        crack_length_mm: length,
        cycles,
        end_reason,
        law: law_name.into(),
        profiles,
        plant_steps: steps,
        followed_mm: followed,
    };
    Ok(SimOutput {
        summary,
        series,
        readings,
        commands,
    })
}

enum Decision {
    Move(Pose, &'static str),
    Lost,
}

fn decide(
    program: &mut Program,
    cfg: &SimConfig,
    plant: &KarelPlant,
    r: &LssReading,
    at: &Pose,
    lost: &mut u32,
) -> Decision {
    match program {
        Program::Tracker {
            tracker,
            search,
            searches,
        } => {
            let sensed_at = if cfg.law.lag_compensation {
                *at
            } else {
                plant.pose()
            };
            let offset = r.crack_in_view().then_some(r.offset_mm);
            if let Some(s) = search {
                return match s.step(&sensed_at, offset) {
                    SearchStep::Move(p) => Decision::Move(p, "searching"),
                    SearchStep::NotFound => Decision::Lost,
                    SearchStep::Found { at, offset_mm } => {
                        // Found (App. G `center`): start the path afresh, heading for the crack.
                        let from = plant.last_target();
                        let c = at.at(cfg.scan.lookahead_mm, offset_mm);
                        let d = c - from.position();
                        let heading = d.y.atan2(d.x);
                        tracker.reset(&Pose::new(from.x_mm, from.y_mm, heading));
                        *search = None;
                        let s = tracker.step(&at, Some(offset_mm), &from);
                        Decision::Move(s.target, "following")
                    }
                };
            }
            let s = tracker.step(&sensed_at, offset, &plant.last_target());
            match s.state {
                TrackState::Following => Decision::Move(s.target, "following"),
                TrackState::Coasting { .. } => Decision::Move(s.target, "coasting"),
                TrackState::Turning { .. } => Decision::Move(s.target, "turning"),
                TrackState::Lost => {
                    *lost += 1;
                    if *searches >= cfg.law.max_searches {
                        return Decision::Lost;
                    }
                    // Search at right angles to the crack, first on the side it was last seen.
                    *searches += 1;
                    let sc = SearchConfig {
                        step_mm: cfg.law.search_step_mm,
                        max_steps: cfg.law.search_max_steps,
                    };
                    let origin = plant.last_target();
                    let mut srch = Search::new(sc, origin, tracker.last_offset_mm());
                    let first = srch.step(&origin, None);
                    *search = Some(srch);
                    match first {
                        SearchStep::Move(p) => Decision::Move(p, "searching"),
                        _ => Decision::Lost,
                    }
                }
            }
        }
        Program::Report(law) => {
            // §3.3.3: the GMF program sees the saturated, filtered value while the crack is
            // out of view, never "no crack found".
            let target = law.step(&plant.pose(), Some(r.offset_mm));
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

fn controller_error(e: IssueError) -> String {
    match e {
        IssueError::Controller(s) => format!("controller error: {s}"),
        IssueError::Busy => "controller busy".into(),
    }
}

fn validate(cfg: &SimConfig) -> Result<(), SimError> {
    let bad = |what: &str| Err(SimError::Config(what.to_string()));
    if !(cfg.plant.dt_s > 0.0 && cfg.plant.dt_s <= 0.01) {
        return bad("plant.dt_s must be in (0, 0.01] s");
    }
    if cfg.plant.speed_mm_s <= 0.0 || cfg.plant.accel_mm_s2 <= 0.0 {
        return bad("plant.speed_mm_s and plant.accel_mm_s2 must be positive");
    }
    if cfg.plant.max_pending_moves == 0 {
        return bad("plant.max_pending_moves must be at least 1");
    }
    if cfg.scan.rate_hz <= 0.0
        || cfg.scan.points < acsm_core::detector::MIN_POINTS
        || cfg.scan.points > acsm_core::detector::MAX_POINTS
    {
        return bad("scan.rate_hz must be positive and scan.points within 16..=1024");
    }
    if cfg.law.step_mm <= 0.0 {
        return bad("law.step_mm must be positive");
    }
    Ok(())
}

#[cfg(test)]
mod tests;
