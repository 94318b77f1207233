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
}

/// Why a transition happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    PathReceived,
    /// Mode 2 override: start taught by pendant.
    Taught,
    AtStart,
    CrackInView,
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
        }
    }
}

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
    memory: [Deviation; MEMORY],
    memory_len: usize,
    coast_mm: f64,
    last_offset_mm: f64,
    misses: u32,
    centre_steps: u32,
    start_issued: bool,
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
        self.go(State::Following, Reason::Taught)
    }

    /// A path from the ICU (App. G `icu_points`). Waiting or ended: go to its start. While
    /// following in Mode 3: the new directions are taken at once.
    pub fn path_received(&mut self, points: &[Waypoint]) -> Result<Option<Transition>, PathError> {
        let path = PlannedPath::new(points)?;
        self.path = path;
        self.paths += 1;
        if self.state == State::Following && self.cfg.mode == Mode::LssWithVssDirection {
            self.relocate_memory();
            self.reported_excursion = false;
            return Ok(None);
        }
        self.start_issued = false;
        self.misses = 0;
        self.search = None;
        Ok(Some(self.go(State::ToStart, Reason::PathReceived)))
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
                let start = self.path.start();
                if !self.start_issued {
                    self.start_issued = true;
                    return Step::of(Command::Move(start));
                }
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
        if self.state != State::Searching {
            return None;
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
        self.memory_len = 0;
        self.coast_mm = 0.0;
        self.reported_excursion = false;
    }

    fn follow(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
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
    fn follow_lss(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let s = self.tracker.step(&c.sensed_at, offset, &c.from);
        if self.near_end(&c.from, &c.sensed_at, s.state == TrackState::Lost) {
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
        let here = self.path.locate(c.from.position());
        if here.arc_mm >= self.path.length_mm() - cfg.end_tolerance_mm {
            return self.end_of_crack(c);
        }
        let mut signal = None;
        match offset {
            Some(o) => {
                self.coast_mm = 0.0;
                self.last_offset_mm = o;
                let crack = c.sensed_at.at(cfg.tracker.lookahead_mm, o);
                let at = self.path.locate(crack);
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
        // Right angles to the last crack direction, first on the side it was last seen
        // (§4.8.7); from the last commanded target, where the robot comes to rest.
        let origin = c.from;
        let mut search = Search::new(self.cfg.search, origin, self.last_offset_mm);
        let first = search.step(&origin, None);
        self.search = Some(search);
        let t = self.go(State::Searching, reason);
        let mut s = self.search_outcome(c, first);
        s.transition = Some(t);
        s.signal = s.signal.or(Some(Signal {
            kind: SignalKind::BeginSearch,
            at: c.from,
        }));
        s
    }

    fn searching(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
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
                    let crack = at.at(self.cfg.tracker.lookahead_mm, offset_mm);
                    let from = c.from;
                    let d = crack - from.position();
                    self.tracker
                        .reset(&Pose::new(from.x_mm, from.y_mm, libm::atan2(d.y, d.x)));
                    let t = self.go(State::Following, Reason::Found);
                    let s = self.tracker.step(&at, Some(offset_mm), &from);
                    Step {
                        command: Command::Move(s.target),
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
