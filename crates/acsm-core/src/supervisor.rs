//! The supervisor: the integrated program of App. G (`acsm_main`) and the architecture of
//! §4.8.8, sans-IO.
//!
//! ```text
//!  AwaitingPath ─path─▶ ToStart ─arrived─▶ Verifying ─crack in view─▶ Following ─end─▶ Ended(EndOfCrack)
//!        ▲                 ▲                  │ no crack                 │ lost / max offset
//!        │ teach (Mode 2)  │ updated path     ▼                          ▼
//!        └──────────▶ AwaitingUpdate ◀─ Centring ◀──found── Searching ─nothing─▶ no_crack
//! ```
//!
//! * **Mode 1** (§4.8.4): the tool walks the ICU's path open-loop; the LSS only verifies.
//!   No crack for `max_coast_mm`, or an offset beyond `max_offset_mm` (§4.8.8 (a)), stops
//!   the walk: search if needed, centre, report `crack_pos`, wait for the corrected path.
//! * **Mode 2** (§4.8.5): the LSS gives position and orientation — the [`PathTracker`]. The
//!   manual override is [`Supervisor::teach`]: a start taught by pendant and no ICU path.
//!   A found crack is reported, but nothing waits for the ICU.
//! * **Mode 3** (§4.8.6): the orientation is the ICU's direction as a function of world x;
//!   the LSS closes the position loop. The controller remembers the crack's lateral
//!   deviation from the path where the scan line crossed it (the sensor leads the tool), and
//!   puts each target on the path shifted by the deviation remembered at that arc. An offset
//!   beyond `max_offset_mm` is reported to the ICU (`crack_pos`) without stopping, so the ICU
//!   can correct the path (§4.8.4); an updated path is taken on the fly.
//!
//! Loss and search are the same in every mode (§4.8.7): `beg_srch` to the ICU, the App. G
//! search at right angles to the last crack direction (bounded, refused points end a side),
//! `beg_ctr` and the App. G centring, `crack_pos`, or `no_crack`.
//!
//! Every call returns a [`Step`]: the command, at most one ICU signal, and the state
//! transition if there was one — the driver logs every transition. Nothing allocates.

use crate::geometry::{Point, Pose};
use crate::law::{PathTracker, Search, SearchConfig, SearchStep, TrackState, TrackerConfig};
use crate::path::{PathError, PlannedPath, Waypoint};

/// §4.8.1: which source sets position and orientation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The ICU's path, verified by the LSS.
    PathVerified = 1,
    /// The LSS for position and orientation.
    Lss = 2,
    /// The LSS for position, the VSS direction for orientation.
    LssWithVssDirection = 3,
}

impl Mode {
    pub fn from_number(n: u8) -> Option<Self> {
        match n {
            1 => Some(Mode::PathVerified),
            2 => Some(Mode::Lss),
            3 => Some(Mode::LssWithVssDirection),
            _ => None,
        }
    }
    pub fn number(self) -> u8 {
        self as u8
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The last point of the path was reached (§4.8.8 (5)): `end_crack`.
    EndOfCrack,
    /// Searched both sides and found nothing (App. G): `no_crack`.
    NoCrack,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    AwaitingPath,
    ToStart,
    Verifying,
    Following,
    Searching,
    Centring,
    AwaitingUpdate,
    Ended(End),
}

impl State {
    pub fn name(&self) -> &'static str {
        match self {
            State::AwaitingPath => "awaiting_path",
            State::ToStart => "to_start",
            State::Verifying => "verifying",
            State::Following => "following",
            State::Searching => "searching",
            State::Centring => "centring",
            State::AwaitingUpdate => "awaiting_update",
            State::Ended(End::EndOfCrack) => "end_crack",
            State::Ended(End::NoCrack) => "no_crack",
        }
    }

    /// A number per state, in the order above (0 = awaiting_path … 8 = no_crack), so a plot
    /// can draw the state over time.
    pub fn code(&self) -> u8 {
        match self {
            State::AwaitingPath => 0,
            State::ToStart => 1,
            State::Verifying => 2,
            State::Following => 3,
            State::Searching => 4,
            State::Centring => 5,
            State::AwaitingUpdate => 6,
            State::Ended(End::EndOfCrack) => 7,
            State::Ended(End::NoCrack) => 8,
        }
    }
}

/// Why a transition happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    PathReceived,
    /// Mode 2 override: start taught by pendant.
    Taught,
    AtStart,
    CrackInView,
    /// The scan line is past the path's end: nothing to verify, the tool finishes the path.
    ScanLinePastEnd,
    NoCrackAtStart,
    CrackLost,
    OffsetTooLarge,
    Found,
    Centred,
    /// Centring lost the crack or ran out of steps.
    CentringFailed,
    SearchedBothSides,
    SearchLimit,
    EndOfPath,
}

impl Reason {
    pub fn text(&self) -> &'static str {
        match self {
            Reason::PathReceived => "path received",
            Reason::Taught => "start taught (manual override)",
            Reason::AtStart => "at the start",
            Reason::CrackInView => "crack in view",
            Reason::ScanLinePastEnd => "the scan line is past the path's end",
            Reason::NoCrackAtStart => "no crack at the start",
            Reason::CrackLost => "crack lost",
            Reason::OffsetTooLarge => "offset beyond the maximum",
            Reason::Found => "crack found",
            Reason::Centred => "centred",
            Reason::CentringFailed => "centring failed",
            Reason::SearchedBothSides => "searched both sides",
            Reason::SearchLimit => "too many searches",
            Reason::EndOfPath => "last point reached",
        }
    }
}

/// What a received path did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathUse {
    /// Going to its start.
    Start(Transition),
    /// Mode 3: the directions were replaced while following.
    Updated,
    /// It answers an older report; still waiting for the answer to the latest.
    Stale,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transition {
    pub from: State,
    pub to: State,
    pub reason: Reason,
}

/// A status message for the ICU (App. G `point_send` data types; the codec is in acsm-karel).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    BeginSearch,
    BeginCentre,
    NoCrack,
    CrackPosition,
    EndCrack,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Signal {
    pub kind: SignalKind,
    /// The crack position for `CrackPosition`, the tool's pose otherwise.
    pub at: Pose,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Issue this target.
    Move(Pose),
    /// Issue nothing this cycle; read the LSS again.
    Wait,
    /// Stop: the job is over (or waits on the ICU with the tool at rest).
    Hold,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub command: Command,
    pub signal: Option<Signal>,
    pub transition: Option<Transition>,
    /// The law's state while following (for logs): "following", "coasting", "turning".
    pub detail: &'static str,
}

impl Step {
    fn of(command: Command) -> Self {
        Self {
            command,
            signal: None,
            transition: None,
            detail: "",
        }
    }
}

/// What the driver knows each cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cycle {
    /// The tool pose when the profile was taken (lag compensation, §4.7.5).
    pub sensed_at: Pose,
    /// The LSS offset (`None` = no crack found).
    pub offset_mm: Option<f64>,
    /// The last commanded target (where the next move starts).
    pub from: Pose,
    /// The robot's pose now and the moves not yet reached.
    pub pose: Pose,
    pub moves_pending: u32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorConfig {
    pub mode: Mode,
    pub tracker: TrackerConfig,
    pub search: SearchConfig,
    /// Searches allowed per crack (Mode 2; the ICU decides in Modes 1 and 3).
    pub max_searches: u32,
    /// §4.8.8 (a): the largest offset (mm) accepted inside the field of view.
    pub max_offset_mm: f64,
    /// App. G `center`: gain on the offset per step, the tolerance, and the most steps.
    pub centre_gain: f64,
    pub centre_tolerance_mm: f64,
    pub centre_max_steps: u32,
    /// Readings with no crack at the start before searching.
    pub verify_readings: u32,
    /// The tool is at a target when this close and no moves are pending (mm).
    pub arrive_tolerance_mm: f64,
    /// The end of the path is reached this close to its last point (mm).
    pub end_tolerance_mm: f64,
    /// Modes 1 and 3: at the path's last point, while the LSS still sees the crack, follow
    /// it on in Mode 2 until it ends (the VSS may have missed its last tiles). The report
    /// stops at the last point (§4.8.8 (5)).
    pub follow_past_path_end: bool,
    /// Before the lateral search, sweep the scan line around the last crack point seen.
    pub corner_sweep: bool,
    /// The farthest the tool may go back along its way to reach that point (mm): less than
    /// the slide's monotonic tolerance (App. F).
    pub max_backtrack_mm: f64,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            mode: Mode::Lss,
            tracker: TrackerConfig::default(),
            search: SearchConfig::default(),
            max_searches: 10,
            max_offset_mm: 20.0,
            centre_gain: 1.0,
            centre_tolerance_mm: 2.0,
            centre_max_steps: 100,
            verify_readings: 3,
            arrive_tolerance_mm: 1.0,
            end_tolerance_mm: 15.0,
            follow_past_path_end: true,
            corner_sweep: true,
            max_backtrack_mm: 25.0,
        }
    }
}

/// The corner sweep (beyond App. G): a crack that turns sharply leaves the field of view
/// sideways from the corner, not after it. The tool goes back to the last crack point seen
/// and turns there, `recover_turn_deg` at a time up to `recover_max_deg`, first toward the
/// side the crack was last seen on, then the other; the scan line, which leads the tool,
/// sweeps an arc that crosses a crack leaving the corner at any angle. Then the lateral
/// search of App. G from where the crack was lost.
#[derive(Clone, Copy, Debug)]
struct Sweep {
    centre: Pose,
    side: f64,
    k: u32,
    second: bool,
    resume: Pose,
}

/// Following cycles without progress before the supervisor searches.
const STALL_CYCLES: u32 = 6;

/// Mode 3's memory: where the scan line crossed the crack, as (arc along the path, lateral
/// deviation), oldest first, plus the world point to re-locate on a new path.
const MEMORY: usize = 32;

#[derive(Clone, Copy, Debug)]
struct Deviation {
    arc_mm: f32,
    lateral_mm: f32,
    world: [f32; 2],
}

#[derive(Clone, Debug)]
pub struct Supervisor {
    cfg: SupervisorConfig,
    state: State,
    path: PlannedPath,
    /// A path with one point is a taught start: no end is known.
    tracker: PathTracker,
    search: Option<Search>,
    sweep: Option<Sweep>,
    /// Following cycles in a row without progress along the job.
    stalled: u32,
    /// The farthest following target along the job (see `not_behind`).
    furthest: Option<f64>,
    /// The crack point the last centring move aims at.
    centre_crack: Option<Point>,
    /// The path segments the tool and the crack point were last found on (search hints).
    hint_tool: usize,
    hint_crack: usize,
    /// The sweep that found the crack (for the found step).
    found_by_sweep: Option<Sweep>,
    memory: [Deviation; MEMORY],
    memory_len: usize,
    coast_mm: f64,
    last_offset_mm: f64,
    misses: u32,
    centre_steps: u32,
    start_issued: bool,
    /// Where `ToStart` goes: the path's point nearest the tool, or its first.
    start: Pose,
    /// Past the end of the ICU's path, following on with the LSS alone.
    past_end: bool,
    /// The crack position last reported while waiting for a corrected path.
    last_report: Option<Point>,
    /// Modes 1 and 3: the newest crack point the LSS saw.
    last_crack: Option<Point>,
    /// Mode 3: a `crack_pos` was sent for the current excursion beyond the maximum offset.
    reported_excursion: bool,
    pub searches: u32,
    pub lost_events: u32,
    pub centrings: u32,
    pub paths: u32,
}

impl Supervisor {
    pub fn new(cfg: SupervisorConfig) -> Self {
        Self {
            cfg,
            state: State::AwaitingPath,
            path: PlannedPath::default(),
            tracker: PathTracker::new(cfg.tracker, &Pose::default()),
            search: None,
            sweep: None,
            found_by_sweep: None,
            stalled: 0,
            furthest: None,
            centre_crack: None,
            hint_tool: 0,
            hint_crack: 0,
            memory: [Deviation {
                arc_mm: 0.0,
                lateral_mm: 0.0,
                world: [0.0; 2],
            }; MEMORY],
            memory_len: 0,
            coast_mm: 0.0,
            last_offset_mm: 0.0,
            misses: 0,
            centre_steps: 0,
            start_issued: false,
            start: Pose::default(),
            past_end: false,
            last_report: None,
            last_crack: None,
            reported_excursion: false,
            searches: 0,
            lost_events: 0,
            centrings: 0,
            paths: 0,
        }
    }

    pub fn state(&self) -> State {
        self.state
    }
    pub fn mode(&self) -> Mode {
        self.cfg.mode
    }
    pub fn config(&self) -> &SupervisorConfig {
        &self.cfg
    }
    pub fn path(&self) -> &PlannedPath {
        &self.path
    }
    /// The path's waypoints, first to last.
    pub fn path_points(&self) -> impl Iterator<Item = Waypoint> + '_ {
        (0..self.path.len()).map(|i| self.path.waypoint(i))
    }
    /// Following the crack (the state in which the offsets count, SPEC §2.2).
    pub fn following(&self) -> bool {
        self.state == State::Following
    }

    fn go(&mut self, to: State, reason: Reason) -> Transition {
        let t = Transition {
            from: self.state,
            to,
            reason,
        };
        self.state = to;
        t
    }

    /// The manual override (§4.8.5, §4.8.8 (b)): the tool is at the start and aligned with
    /// the crack by pendant; Mode 2 follows from here with no ICU path.
    pub fn teach(&mut self, start: &Pose) -> Transition {
        self.cfg.mode = Mode::Lss;
        self.path = PlannedPath::new(&[Waypoint {
            x_mm: start.x_mm,
            y_mm: start.y_mm,
            heading_rad: start.heading_rad,
        }])
        .unwrap_or_default();
        self.tracker.reset(start);
        self.search = None;
        self.furthest = None;
        self.go(State::Following, Reason::Taught)
    }

    /// A path from the ICU (App. G `icu_points`). Waiting or ended: go to its start. While
    /// following in Mode 3: the new directions are taken at once. While waiting for the
    /// answer to a `crack_pos`, a path that leaves the reported crack farther than
    /// `max_offset_mm` away answers an older report: it is kept, and the wait goes on.
    pub fn path_received(&mut self, points: &[Waypoint]) -> Result<PathUse, PathError> {
        let path = PlannedPath::new(points)?;
        self.path = path;
        self.paths += 1;
        if self.state == State::Following && self.cfg.mode == Mode::LssWithVssDirection {
            self.relocate_memory();
            self.reported_excursion = false;
            return Ok(PathUse::Updated);
        }
        if self.state == State::AwaitingUpdate {
            if let Some(p) = self.last_report {
                if self.path.locate(p).lateral_mm.abs() > self.cfg.max_offset_mm {
                    return Ok(PathUse::Stale);
                }
            }
        }
        self.start_issued = false;
        self.misses = 0;
        self.search = None;
        self.sweep = None;
        self.last_report = None;
        Ok(PathUse::Start(
            self.go(State::ToStart, Reason::PathReceived),
        ))
    }

    /// One cycle: the newest LSS reading and the robot's state in, the next command out.
    pub fn step(&mut self, c: &Cycle) -> Step {
        let offset = c
            .offset_mm
            .filter(|o| o.abs() < self.cfg.tracker.saturation_mm);
        match self.state {
            State::AwaitingPath | State::AwaitingUpdate => Step::of(Command::Wait),
            State::Ended(_) => Step::of(Command::Hold),
            State::ToStart => {
                if !self.start_issued {
                    // The start of what is left of the path: its first point, or the point
                    // nearest the tool if the tool is already past that (a path answering
                    // an older report), so the robot never goes back along the crack.
                    // And never farther behind the tool along the job than the slide
                    // allows (App. F): the first point of the path that is not.
                    let way = self.job_direction();
                    let mut arc = self.path.locate(c.from.position()).arc_mm.max(0.0);
                    let behind =
                        |a: f64| -(self.path.at_arc(a).position() - c.from.position()).dot(&way);
                    while arc < self.path.length_mm() && behind(arc) > self.cfg.max_backtrack_mm {
                        arc += 5.0;
                    }
                    let arc = arc.min(self.path.length_mm());
                    self.start = if arc > 0.0 {
                        let p = self.path.at_arc(arc);
                        Pose::new(p.x_mm, p.y_mm, self.path.direction_at_x(p.x_mm))
                    } else {
                        self.path.start()
                    };
                    self.start_issued = true;
                    return Step::of(Command::Move(self.start));
                }
                let start = self.start;
                if self.at_rest_near(c, &start) {
                    let t = self.go(State::Verifying, Reason::AtStart);
                    return Step {
                        transition: Some(t),
                        ..Step::of(Command::Wait)
                    };
                }
                Step::of(Command::Wait)
            }
            State::Verifying => {
                // Only a profile taken at the start counts.
                if (c.sensed_at.position() - c.from.position()).norm()
                    > self.cfg.arrive_tolerance_mm
                {
                    return Step::of(Command::Wait);
                }
                match offset {
                    Some(o) => {
                        if self.cfg.mode != Mode::Lss && o.abs() > self.cfg.max_offset_mm {
                            return self.begin_centring(c, o, Reason::OffsetTooLarge);
                        }
                        let t = self.go(State::Following, Reason::CrackInView);
                        self.start_following(&c.from);
                        let mut s = self.follow(c, offset);
                        s.transition = s.transition.or(Some(t));
                        s
                    }
                    None => {
                        self.misses += 1;
                        // Less path left than the sensor leads by: the scan line is past the
                        // path's end, so the crack ended before it (§4.8.8 (5)).
                        let left =
                            self.path.length_mm() - self.path.locate(c.from.position()).arc_mm;
                        if self.path.len() >= 2 && left < self.cfg.tracker.lookahead_mm {
                            let t = self.go(State::Following, Reason::ScanLinePastEnd);
                            self.start_following(&c.from);
                            let mut s = self.follow(c, None);
                            s.transition = s.transition.or(Some(t));
                            return s;
                        }
                        if self.misses >= self.cfg.verify_readings {
                            self.begin_search(c, Reason::NoCrackAtStart)
                        } else {
                            Step::of(Command::Wait)
                        }
                    }
                }
            }
            State::Following => self.follow(c, offset),
            State::Searching => self.searching(c, offset),
            State::Centring => self.centring(c, offset),
        }
    }

    /// The robot refused the last target (out of range). While searching, that side of the
    /// search ends (App. G's bounded search never leaves the workspace); anywhere else the
    /// driver has a fault to handle: `None`.
    pub fn refused(&mut self, c: &Cycle) -> Option<Step> {
        if self.state == State::Centring {
            // The crack is in view but the centring move is out of reach (a slanted normal
            // goes back in x): report where the crack is, as centred, and let the ICU
            // correct the path from there.
            let crack = self.centre_crack?;
            self.last_report = Some(crack);
            let t = self.go(State::AwaitingUpdate, Reason::Centred);
            return Some(Step {
                command: Command::Wait,
                signal: Some(Signal {
                    kind: SignalKind::CrackPosition,
                    at: Pose::new(crack.x, crack.y, c.from.heading_rad),
                }),
                transition: Some(t),
                detail: "",
            });
        }
        if self.state != State::Searching {
            return None;
        }
        if let Some(w) = self.sweep {
            // The corner is out of reach: search sideways from where the crack was lost.
            return Some(self.lateral_search(c, w.resume));
        }
        let s = self.search.as_mut()?.refused();
        Some(self.search_outcome(c, s))
    }

    fn at_rest_near(&self, c: &Cycle, target: &Pose) -> bool {
        c.moves_pending == 0
            && (c.pose.position() - target.position()).norm() <= self.cfg.arrive_tolerance_mm
    }

    fn start_following(&mut self, at: &Pose) {
        self.tracker.reset(at);
        self.furthest = None;
        self.past_end = false;
        self.last_crack = None;
        self.memory_len = 0;
        self.coast_mm = 0.0;
        self.reported_excursion = false;
    }

    fn follow(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        if self.past_end {
            return self.follow_lss(c, offset);
        }
        match self.cfg.mode {
            Mode::Lss => self.follow_lss(c, offset),
            Mode::PathVerified | Mode::LssWithVssDirection => self.follow_path(c, offset),
        }
    }

    /// The end of a known path: the last point commanded, or the crack running out under the
    /// scan line within a lookahead and a coast of it.
    fn near_end(&self, from: &Pose, sensed_at: &Pose, lost: bool) -> bool {
        if self.path.len() < 2 {
            return false;
        }
        let end = self.path.end();
        (from.position() - end).norm() < self.cfg.end_tolerance_mm
            || (lost
                && (sensed_at.position() - end).norm()
                    < self.cfg.tracker.lookahead_mm + self.cfg.tracker.max_coast_mm)
    }

    fn end_of_crack(&mut self, c: &Cycle) -> Step {
        let t = self.go(State::Ended(End::EndOfCrack), Reason::EndOfPath);
        Step {
            command: Command::Hold,
            signal: Some(Signal {
                kind: SignalKind::EndCrack,
                at: c.pose,
            }),
            transition: Some(t),
            detail: "",
        }
    }

    /// Mode 2: the path-memory tracker.
    /// The way the job runs along the slide (world x, App. F): the sense in which the
    /// path's start (taught or planned) heads.
    fn job_direction(&self) -> Point {
        let forward = libm::cos(self.path.start().heading_rad) >= 0.0;
        Point::new(if forward { 1.0 } else { -1.0 }, 0.0)
    }

    /// A following target never more than a step behind the farthest one along the job's
    /// direction: a crack monotonic in x is followed forward (App. F), so targets going back
    /// are the tracker misled (by a stain, say), and steps back, each within the slide's
    /// tolerance, would add up. A little back is allowed: a sharp turn's targets may dip.
    fn not_behind(&mut self, target: Pose) -> Pose {
        let way = self.job_direction();
        let along = target.position().dot(&way);
        let floor = self
            .furthest
            .map_or(along, |f| f - self.cfg.tracker.step_mm);
        self.furthest = Some(self.furthest.map_or(along, |f| f.max(along)));
        if along >= floor {
            return target;
        }
        let p = target.position() + way * (floor - along);
        Pose::new(p.x, p.y, target.heading_rad)
    }

    fn follow_lss(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let mut s = self.tracker.step(&c.sensed_at, offset, &c.from);
        s.target = self.not_behind(s.target);
        // Held back for several cycles without turning: the tracker is misled; search.
        let progress = (s.target.position() - c.from.position()).dot(&self.job_direction());
        let turning = matches!(s.state, TrackState::Turning { .. });
        self.stalled = if progress < 0.1 * self.cfg.tracker.step_mm && !turning && !self.past_end {
            self.stalled + 1
        } else {
            0
        };
        if self.stalled >= STALL_CYCLES {
            self.stalled = 0;
            self.last_offset_mm = self.tracker.last_offset_mm();
            return self.begin_search(c, Reason::CrackLost);
        }
        let lost = s.state == TrackState::Lost;
        if (self.past_end && lost) || (!self.past_end && self.near_end(&c.from, &c.sensed_at, lost))
        {
            return self.end_of_crack(c);
        }
        let detail = match s.state {
            TrackState::Following => "following",
            TrackState::Coasting { .. } => "coasting",
            TrackState::Turning { .. } => "turning",
            TrackState::Lost => {
                self.last_offset_mm = self.tracker.last_offset_mm();
                return self.begin_search(c, Reason::CrackLost);
            }
        };
        Step {
            detail,
            ..Step::of(Command::Move(s.target))
        }
    }

    /// Modes 1 and 3: walk the path; Mode 3 shifts it by the deviation the LSS measured.
    fn follow_path(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let cfg = self.cfg;
        let (here, seg) = self.path.locate_near(c.from.position(), self.hint_tool);
        self.hint_tool = seg;
        // §4.8.8 (5): the last point of the path reached (it was the last target).
        if here.arc_mm >= self.path.length_mm() - 0.5 {
            if cfg.follow_past_path_end {
                if offset.is_some() {
                    self.past_end = true;
                    self.tracker.reset(&c.from);
                    let mut s = self.follow_lss(c, offset);
                    s.detail = "past the path";
                    return s;
                }
                // The crack ended under the scan line: finish at the last crack point seen
                // if it lies ahead (the lead sensor saw it before the tool got there).
                if let Some(p) = self.last_crack.take() {
                    if self.path.locate(p).arc_mm > here.arc_mm + 2.0 {
                        return Step {
                            detail: "past the path",
                            ..Step::of(Command::Move(Pose::new(p.x, p.y, c.from.heading_rad)))
                        };
                    }
                }
            }
            return self.end_of_crack(c);
        }
        let mut signal = None;
        match offset {
            Some(o) => {
                self.coast_mm = 0.0;
                self.last_offset_mm = o;
                let crack = c.sensed_at.at(cfg.tracker.lookahead_mm, o);
                self.last_crack = Some(crack);
                let (at, seg) = self.path.locate_near(crack, self.hint_crack);
                self.hint_crack = seg;
                if cfg.mode == Mode::PathVerified {
                    if at.lateral_mm.abs() > cfg.max_offset_mm {
                        return self.begin_centring(c, o, Reason::OffsetTooLarge);
                    }
                } else {
                    self.remember(at.arc_mm, at.lateral_mm, crack);
                    if at.lateral_mm.abs() > cfg.max_offset_mm {
                        if !self.reported_excursion {
                            self.reported_excursion = true;
                            signal = Some(Signal {
                                kind: SignalKind::CrackPosition,
                                at: Pose::new(crack.x, crack.y, c.sensed_at.heading_rad),
                            });
                        }
                    } else {
                        self.reported_excursion = false;
                    }
                }
            }
            None => {
                self.coast_mm += cfg.tracker.step_mm;
                if self.coast_mm > cfg.tracker.max_coast_mm {
                    if self.near_end(&c.from, &c.sensed_at, true) {
                        return self.end_of_crack(c);
                    }
                    return self.begin_search(c, Reason::CrackLost);
                }
            }
        }
        let arc = (here.arc_mm + cfg.tracker.step_mm).min(self.path.length_mm());
        let on_path = self.path.at_arc(arc);
        let target = if cfg.mode == Mode::PathVerified {
            let h = self.path.direction_at_x(on_path.x_mm);
            Pose::new(on_path.x_mm, on_path.y_mm, h)
        } else {
            let e = self.deviation_at(arc);
            let p = on_path.position() + on_path.normal() * e;
            Pose::new(p.x, p.y, self.path.direction_at_x(p.x))
        };
        Step {
            command: Command::Move(target),
            signal,
            transition: None,
            detail: if self.coast_mm > 0.0 {
                "coasting"
            } else {
                "following"
            },
        }
    }

    fn remember(&mut self, arc_mm: f64, lateral_mm: f64, world: Point) {
        if self.memory_len > 0 && arc_mm <= self.memory[self.memory_len - 1].arc_mm as f64 + 1.0 {
            // Not ahead of the newest: replace it (the scan line moved back or stood still).
            self.memory_len -= 1;
        }
        if self.memory_len == MEMORY {
            self.memory.copy_within(1.., 0);
            self.memory_len -= 1;
        }
        self.memory[self.memory_len] = Deviation {
            arc_mm: arc_mm as f32,
            lateral_mm: lateral_mm as f32,
            world: [world.x as f32, world.y as f32],
        };
        self.memory_len += 1;
    }

    /// A new path in Mode 3: re-express the remembered crack points against it.
    fn relocate_memory(&mut self) {
        let n = self.memory_len;
        self.memory_len = 0;
        for k in 0..n {
            let d = self.memory[k];
            let w = Point::new(d.world[0] as f64, d.world[1] as f64);
            let at = self.path.locate(w);
            self.remember(at.arc_mm, at.lateral_mm, w);
        }
    }

    /// The deviation at `arc`, interpolated between remembered crossings (the nearest one
    /// outside them; zero before any).
    fn deviation_at(&self, arc: f64) -> f64 {
        let m = &self.memory[..self.memory_len];
        let Some(last) = m.last() else { return 0.0 };
        if arc >= last.arc_mm as f64 {
            return last.lateral_mm as f64;
        }
        if arc <= m[0].arc_mm as f64 {
            return m[0].lateral_mm as f64;
        }
        let k = m.partition_point(|d| (d.arc_mm as f64) < arc);
        let (a, b) = (m[k - 1], m[k]);
        let f = (arc - a.arc_mm as f64) / ((b.arc_mm - a.arc_mm) as f64).max(1e-6);
        a.lateral_mm as f64 + f * (b.lateral_mm - a.lateral_mm) as f64
    }

    fn begin_search(&mut self, c: &Cycle, reason: Reason) -> Step {
        self.lost_events += 1;
        if self.cfg.mode == Mode::Lss && self.searches >= self.cfg.max_searches {
            return self.no_crack(c, Reason::SearchLimit);
        }
        self.searches += 1;
        let t = self.go(State::Searching, reason);
        // A crack lost while following: first the corner sweep from where it was last seen.
        let corner = match self.cfg.mode {
            Mode::Lss => self.tracker.newest(),
            _ => self.last_crack,
        };
        let mut s = match corner.filter(|_| self.cfg.corner_sweep && reason == Reason::CrackLost) {
            Some(p) => {
                // Back toward the corner, no farther than the slide allows.
                let back = c.from.position() - p;
                let d = back.norm();
                let p = if d > self.cfg.max_backtrack_mm {
                    c.from.position() - back * (self.cfg.max_backtrack_mm / d)
                } else {
                    p
                };
                // The crack's direction when it was lost (not the tool's heading, which a
                // turn in place may have changed).
                let sensed_rad = match self.cfg.mode {
                    Mode::Lss => self.tracker.direction_rad(),
                    _ => self.path.direction_at_x(p.x),
                };
                let job = self.job_direction();
                let way_rad = if Pose::new(0.0, 0.0, sensed_rad).tangent().dot(&job) > 0.1 {
                    sensed_rad
                } else {
                    libm::atan2(job.y, job.x)
                };
                let sweep = Sweep {
                    centre: Pose::new(p.x, p.y, way_rad),
                    side: if self.last_offset_mm < 0.0 { -1.0 } else { 1.0 },
                    k: 0,
                    second: false,
                    resume: c.from,
                };
                self.sweep = Some(sweep);
                Step {
                    detail: "searching",
                    ..Step::of(Command::Move(sweep.centre))
                }
            }
            None => self.lateral_search(c, c.from),
        };
        s.transition = Some(t);
        s.signal = s.signal.or(Some(Signal {
            kind: SignalKind::BeginSearch,
            at: c.from,
        }));
        s
    }

    /// App. G: right angles to the last crack direction, first on the side it was last seen
    /// (§4.8.7), from `origin`, where the robot came to rest.
    fn lateral_search(&mut self, c: &Cycle, origin: Pose) -> Step {
        self.sweep = None;
        let mut search = Search::new(self.cfg.search, origin, self.last_offset_mm);
        let first = search.step(&origin, None);
        self.search = Some(search);
        self.search_outcome(c, first)
    }

    /// The next heading of the corner sweep, or the lateral search once both sides are done.
    fn sweep_step(&mut self, c: &Cycle) -> Step {
        let Some(mut w) = self.sweep else {
            return self.lateral_search(c, c.from);
        };
        let step = self.cfg.tracker.recover_turn_deg.to_radians();
        let most = self.cfg.tracker.recover_max_deg.to_radians();
        w.k += 1;
        if w.k as f64 * step > most + 1e-9 {
            if w.second {
                return self.lateral_search(c, w.resume);
            }
            w.second = true;
            w.side = -w.side;
            w.k = 1;
        }
        self.sweep = Some(w);
        let h = crate::angle::wrap_rad(w.centre.heading_rad + w.side * step * w.k as f64);
        Step {
            detail: "searching",
            ..Step::of(Command::Move(Pose::new(w.centre.x_mm, w.centre.y_mm, h)))
        }
    }

    fn searching(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        if self.sweep.is_some() {
            if let Some(o) = offset {
                let w = self.sweep.take();
                // A crack running back against the way the tool came cannot be followed
                // (paths are monotonic, App. F): sweep on.
                let runs_back = c.sensed_at.tangent().dot(&self.job_direction()) <= 0.1;
                if runs_back {
                    self.sweep = w;
                    return self.sweep_step(c);
                }
                self.found_by_sweep = w;
                return self.search_outcome(
                    c,
                    SearchStep::Found {
                        at: c.sensed_at,
                        offset_mm: o,
                    },
                );
            }
            return self.sweep_step(c);
        }
        let Some(search) = self.search.as_mut() else {
            return self.no_crack(c, Reason::SearchedBothSides);
        };
        let s = search.step(&c.sensed_at, offset);
        self.search_outcome(c, s)
    }

    fn search_outcome(&mut self, c: &Cycle, s: SearchStep) -> Step {
        match s {
            SearchStep::Move(p) => Step {
                detail: "searching",
                ..Step::of(Command::Move(p))
            },
            SearchStep::NotFound => self.no_crack(c, Reason::SearchedBothSides),
            SearchStep::Found { at, offset_mm } => {
                self.search = None;
                self.last_offset_mm = offset_mm;
                if self.cfg.mode == Mode::Lss {
                    // Mode 2: the tracker starts afresh heading for the crack point; its first
                    // step is the centring. The ICU, if any, hears where the crack is.
                    // Found by the corner sweep, the scan line crossed the crack at the
                    // heading it was turned to: that is the crack's direction. Found sideways,
                    // the crack runs on from the tool toward the point.
                    let crack = at.at(self.cfg.tracker.lookahead_mm, offset_mm);
                    let from = c.from;
                    self.furthest = None;
                    let t = self.go(State::Following, Reason::Found);
                    let target = if let Some(w) = self.found_by_sweep.take() {
                        // The sweep found the crack leaving the corner: put the tool on the
                        // crack, heading from the corner through the point found, and start
                        // afresh from there — on the crack point, or farther along the crack
                        // if that point lies more than the slide allows behind the way the
                        // tool came.
                        let way = self.job_direction();
                        // The crack runs from the corner through the point found.
                        let d = crack - w.centre.position();
                        let heading = if d.norm() > 1.0 {
                            libm::atan2(d.y, d.x)
                        } else {
                            at.heading_rad
                        };
                        let along = Pose::new(crack.x, crack.y, heading).tangent();
                        let behind = -(crack - w.resume.position()).dot(&way);
                        let ahead = along.dot(&way);
                        let shift = if behind > self.cfg.max_backtrack_mm && ahead > 0.1 {
                            (behind - self.cfg.max_backtrack_mm) / ahead
                        } else {
                            0.0
                        };
                        let p = crack + along * shift;
                        let on = Pose::new(p.x, p.y, heading);
                        self.tracker.reset(&on);
                        on
                    } else {
                        let d = crack - from.position();
                        self.tracker
                            .reset(&Pose::new(from.x_mm, from.y_mm, libm::atan2(d.y, d.x)));
                        self.tracker.step(&at, Some(offset_mm), &from).target
                    };
                    Step {
                        command: Command::Move(target),
                        signal: Some(Signal {
                            kind: SignalKind::CrackPosition,
                            at: Pose::new(crack.x, crack.y, at.heading_rad),
                        }),
                        transition: Some(t),
                        detail: "following",
                    }
                } else {
                    let cyc = Cycle {
                        sensed_at: at,
                        ..*c
                    };
                    self.begin_centring(&cyc, offset_mm, Reason::Found)
                }
            }
        }
    }

    fn no_crack(&mut self, c: &Cycle, reason: Reason) -> Step {
        self.search = None;
        self.sweep = None;
        // Modes 1 and 3: the ICU decides what comes next (§4.8.8 (3)); Mode 2 ends.
        let (to, command) = if self.cfg.mode == Mode::Lss {
            (State::Ended(End::NoCrack), Command::Hold)
        } else {
            (State::AwaitingUpdate, Command::Wait)
        };
        let t = self.go(to, reason);
        Step {
            command,
            signal: Some(Signal {
                kind: SignalKind::NoCrack,
                at: c.pose,
            }),
            transition: Some(t),
            detail: "",
        }
    }

    /// App. G `center`: move along the normal by the gain times the offset; the lead sensor
    /// makes one step nearly enough.
    fn begin_centring(&mut self, c: &Cycle, offset_mm: f64, reason: Reason) -> Step {
        self.centrings += 1;
        self.centre_steps = 0;
        self.misses = 0;
        let t = self.go(State::Centring, reason);
        let mut s = self.centre_move(c, offset_mm);
        s.transition = Some(t);
        s.signal = Some(Signal {
            kind: SignalKind::BeginCentre,
            at: c.from,
        });
        s
    }

    fn centre_move(&mut self, c: &Cycle, offset_mm: f64) -> Step {
        self.centre_steps += 1;
        self.centre_crack = Some(c.sensed_at.at(self.cfg.tracker.lookahead_mm, offset_mm));
        let from = c.from;
        let p = from.position() + from.normal() * (self.cfg.centre_gain * offset_mm);
        Step {
            detail: "centring",
            ..Step::of(Command::Move(Pose::new(p.x, p.y, from.heading_rad)))
        }
    }

    fn centring(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        // A reading counts once the last centring move is done and the profile was taken
        // there; an older one would be corrected twice.
        if !(self.at_rest_near(c, &c.from)
            && (c.sensed_at.position() - c.from.position()).norm() <= self.cfg.arrive_tolerance_mm)
        {
            return Step::of(Command::Wait);
        }
        match offset {
            Some(o) if o.abs() <= self.cfg.centre_tolerance_mm => {
                let crack = c.sensed_at.at(self.cfg.tracker.lookahead_mm, o);
                self.last_report = Some(crack);
                let t = self.go(State::AwaitingUpdate, Reason::Centred);
                Step {
                    command: Command::Wait,
                    signal: Some(Signal {
                        kind: SignalKind::CrackPosition,
                        at: Pose::new(crack.x, crack.y, c.sensed_at.heading_rad),
                    }),
                    transition: Some(t),
                    detail: "",
                }
            }
            Some(o) if self.centre_steps < self.cfg.centre_max_steps => self.centre_move(c, o),
            Some(_) => self.no_crack(c, Reason::CentringFailed),
            None => {
                self.misses += 1;
                if self.misses >= self.cfg.verify_readings {
                    self.begin_search(c, Reason::CentringFailed)
                } else {
                    Step::of(Command::Wait)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
