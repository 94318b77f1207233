//! The supervisor: the integrated program of App. G (`acsm_main`) and the architecture of
//! §4.8.8, sans-IO.
//!
//! ```text
//!  AwaitingPath ─path─▶ ToStart ─arrived─▶ Verifying ─crack in view─▶ Following ─end─▶ Ended(EndOfCrack)
//!        ▲                 ▲                  │ no crack     ▲ centred,    │ lost     ▲ crack ended
//!        │ teach (Mode 2)  │ updated path     ▼              │ following on ▼          │ (Finishing)
//!        └──────────▶ AwaitingUpdate ◀─ Centring ◀──found── Searching ─nothing─▶ no_crack
//! ```
//!
//! * **Mode 1** (§4.8.4): the tool walks the ICU's path open-loop; the LSS only verifies.
//!   No crack for `max_coast_mm` (then the corner sweep, and `coast_after_sweep_mm` more)
//!   stops the walk: search, centre, report `crack_pos`. An
//!   offset beyond `max_offset_mm` (§4.8.8 (a)) is reported too. With
//!   `follow_on_correction` (issue #12) the supervisor makes the ICU's correction itself
//!   and follows on, without stopping on the offset; without it (App. G) it centres on the
//!   offset and waits for the corrected path.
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
    /// Modes 1 and 3: the crack left the scan line near the path's end (while centring, or
    /// the corner sweep found no turn there); the tool finishes at the crack's end (§4.8.8
    /// (5)).
    CrackEnded,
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
    /// The corner sweep found no turn: the coast's second stage (`coast_after_sweep_mm`).
    NoTurnAtCorner,
}

impl Reason {
    pub fn text(&self) -> &'static str {
        match self {
            Reason::PathReceived => "path received",
            Reason::Taught => "start taught (manual override)",
            Reason::AtStart => "at the start",
            Reason::CrackInView => "crack in view",
            Reason::ScanLinePastEnd => "the scan line is past the path's end",
            Reason::CrackEnded => "the crack ended under the scan line",
            Reason::NoCrackAtStart => "no crack at the start",
            Reason::CrackLost => "crack lost",
            Reason::OffsetTooLarge => "offset beyond the maximum",
            Reason::Found => "crack found",
            Reason::Centred => "centred",
            Reason::CentringFailed => "centring failed",
            Reason::SearchedBothSides => "searched both sides",
            Reason::SearchLimit => "too many searches",
            Reason::EndOfPath => "last point reached",
            Reason::NoTurnAtCorner => "no turn at the corner: coasting on",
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

/// What a move is for, beyond the state (for logs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Nothing beyond the state.
    None,
    /// Following the crack in view.
    Following,
    /// No crack in view: on along the extension of the path memory (a gap).
    Coasting,
    /// The tracker turning in place toward where the crack left the view.
    Turning,
    /// Modes 1 and 3: past the ICU path's last point, on with the LSS alone.
    PastThePath,
    /// A search move (the corner sweep or App. G's lateral search).
    Searching,
    /// An App. G centring move.
    Centring,
    /// A reading the plausibility gate turned away: on as if in a gap.
    Implausible,
}

impl Detail {
    /// Its name in logs; `None` is the state's own.
    pub fn label(self, state: State) -> &'static str {
        match self {
            Detail::None => state.name(),
            Detail::Following => "following",
            Detail::Coasting => "coasting",
            Detail::Turning => "turning",
            Detail::PastThePath => "past the path",
            Detail::Searching => "searching",
            Detail::Centring => "centring",
            Detail::Implausible => "implausible reading",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub command: Command,
    pub signal: Option<Signal>,
    pub transition: Option<Transition>,
    /// What a move is for (for logs).
    pub detail: Detail,
}

impl Step {
    fn of(command: Command) -> Self {
        Self {
            command,
            signal: None,
            transition: None,
            detail: Detail::None,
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
    /// Mode 3: after centring on a crack off the path, correct the path as the ICU will
    /// and follow on, instead of waiting for the ICU's (issue #12).
    pub follow_on_correction: bool,
    /// Before the lateral search, sweep the scan line around the last crack point seen.
    pub corner_sweep: bool,
    /// The farthest the tool may go back along its way to reach that point (mm): less than
    /// the slide's monotonic tolerance (App. F).
    pub max_backtrack_mm: f64,
    /// The plausibility gate while following (issue #11; `follow.rs`, `plausible`): a
    /// reading is a target if its crack point lies within `plausible_jump_mm +
    /// plausible_slope × travel` of the line the crack was last seen running along (travel:
    /// how far the scan line moved since the last reading taken). Farther is where the
    /// crack cannot be — line noise, a stain, a second crack — and waits for the next
    /// reading to confirm it; three in a row are no crack. The slope is tan of the sharpest
    /// turn let through (2.0: 63°); `inf` turns the gate off.
    pub plausible_jump_mm: f64,
    pub plausible_slope: f64,
    /// Modes 1 and 3, following on with the LSS alone past the ICU path's end: when the
    /// crack is lost there it ended, and the tool goes on to its end — halfway from the
    /// last crack point seen to the scan line of the first profile without it — before
    /// `end_crack`. Off, the job ends where the tool stands, which a coast shorter than the
    /// lookahead leaves short of the end by the difference.
    pub finish_at_crack_end: bool,
    /// A coast in two stages: after a corner sweep that found no turn, coast on this much
    /// farther (Mode 2 along the crack's last line, Modes 1 and 3 along the path) before the
    /// lateral search (mm; 0: none). With the first stage (`max_coast_mm`, 40 mm) shorter
    /// than the lookahead, the tool never runs past the last crack point seen before the
    /// sweep has looked for a turn there, and a gap longer than it is still crossed
    /// (`docs/design.md`, "The coast in two stages").
    pub coast_after_sweep_mm: f64,
    /// Modes 1 and 3: each target's heading is the path's direction averaged over x ±
    /// this (mm), so the wrist turns *before* a turn of the VSS path, spread over twice
    /// this much travel, instead of at it (issue #12; 0: the direction at the target's x).
    /// The wrist turns 300°/s, the tool runs 400 mm/s: 0.75° per mm of travel, so a 60°
    /// turn taken at full speed needs 80 mm — hence 40 (`docs/design.md`, "Pre-turning").
    pub preturn_mm: f64,
    /// Mode 3: each target's heading leans off the path's direction by the trend of the
    /// crack's remembered deviation from the path over this much arc (mm; 0: none) — the
    /// VOC's error turns the path where the crack does not (issue #12, session 17;
    /// `docs/design.md`, "Leaning on the deviation's trend").
    pub trend_span_mm: f64,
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
            follow_on_correction: true,
            corner_sweep: true,
            max_backtrack_mm: 25.0,
            plausible_jump_mm: 6.0,
            plausible_slope: 2.0,
            finish_at_crack_end: true,
            coast_after_sweep_mm: 30.0,
            preturn_mm: 40.0,
            trend_span_mm: 100.0,
        }
    }
}

/// The corner sweep (beyond App. G): a crack that turns sharply leaves the field of view
/// sideways from the corner, not after it. The tool goes back to the last crack point seen
/// and turns there, `recover_turn_deg` at a time up to `recover_max_deg`, first toward the
/// side the crack was last seen on, then the other; the scan line, which leads the tool,
/// sweeps an arc that crosses a crack leaving the corner at any angle. Then the lateral
/// search of App. G from where the crack was lost. A crack is found when two headings in a
/// row see it where one straight crack from the corner could be (within the plausibility
/// gate's bound): a crack leaving the corner stays in view over five or six headings, while
/// a texture mark is one profile's (`rough` seed 24: the sweep took a mark 40 mm beside the
/// crack for it and lost the job). Each heading is judged by a profile
/// taken there: the wrist turns at `rotation_deg_s` (300°/s), slower than a step a profile
/// (12° in 30 ms is 400°/s), and the swing from one side to the other takes a third of a
/// second — judged by whatever profile came next, the sweep on the 4 ms stream finished its
/// second side before the tool had turned back to the first heading (`rough` seed 1027 at
/// 2 MPH: a 60° kink to the right never looked at, the crack lost).
#[derive(Clone, Copy, Debug)]
struct Sweep {
    centre: Pose,
    side: f64,
    k: u32,
    second: bool,
    resume: Pose,
    /// Cycles waited for a profile at the present heading (bounded by `SETTLE_CYCLES`).
    waited: u32,
    /// A crack point seen at the last heading, to be seen again at this one.
    candidate: Option<Point>,
    /// Begun by a crack lost while following (not by a centring that lost it): only then
    /// may the coast go on along the crack's line or the path after an empty sweep.
    after_loss: bool,
}

impl Sweep {
    /// The pose this step of the sweep commands.
    fn pose(&self, step_rad: f64) -> Pose {
        let h =
            crate::angle::wrap_rad(self.centre.heading_rad + self.side * step_rad * self.k as f64);
        Pose::new(self.centre.x_mm, self.centre.y_mm, h)
    }

    /// Whether a profile taken at `sensed_at` looked where this step puts the scan line:
    /// its centre within half a step's arc of the intended one.
    fn looked(&self, sensed_at: &Pose, step_rad: f64, lookahead_mm: f64) -> bool {
        let want = self.pose(step_rad).at(lookahead_mm, 0.0);
        (sensed_at.at(lookahead_mm, 0.0) - want).norm() <= 0.5 * step_rad * lookahead_mm
    }
}

/// Following cycles without progress before the supervisor searches.
const STALL_CYCLES: u32 = 6;

/// Most cycles the supervisor waits for the tool: at the end of the coast after a sweep,
/// and at each heading of the corner sweep for a profile taken there.
const SETTLE_CYCLES: u32 = 100;

/// Mode 3's memory: where the scan line crossed the crack, as (arc along the path, lateral
/// deviation), oldest first, plus the world point to re-locate on a new path.
const MEMORY: usize = 32;

#[derive(Clone, Copy, Debug)]
struct Deviation {
    arc_mm: f32,
    lateral_mm: f32,
    world: [f32; 2],
}

/// Where a search is: the corner sweep, then App. G's lateral search.
#[derive(Clone, Copy, Debug)]
enum Hunt {
    Corner(Sweep),
    Lateral(Search),
}

/// The state, with the data that is valid only in it ([`State`] is its name).
#[derive(Clone, Copy, Debug)]
enum Phase {
    AwaitingPath,
    /// Going to where the path starts for the tool: `None` until that move is issued.
    ToStart {
        start: Option<Pose>,
    },
    /// At the start; readings without a crack so far.
    Verifying {
        misses: u32,
    },
    /// `past_end`: past the ICU path's last point, on with the LSS alone. `reported`
    /// (Mode 3): `crack_pos` was sent for the current excursion beyond the maximum offset.
    Following {
        past_end: bool,
        reported: bool,
    },
    Searching(Hunt),
    /// `crack`: where the last centring move aims; `steps` moves so far; `misses` readings
    /// without a crack since the last one.
    Centring {
        crack: Point,
        steps: u32,
        misses: u32,
    },
    /// `report`: the crack position reported last, to tell an answer to an older report.
    AwaitingUpdate {
        report: Option<Point>,
    },
    /// On the way to the crack's end: the move onto the last crack point seen is issued,
    /// `then` the one along the crack to its end; the job ends on the cycle after (the
    /// offsets of both count as following's).
    Finishing {
        then: Option<Pose>,
    },
    Ended(End),
}

impl Phase {
    fn state(&self) -> State {
        match self {
            Phase::AwaitingPath => State::AwaitingPath,
            Phase::ToStart { .. } => State::ToStart,
            Phase::Verifying { .. } => State::Verifying,
            Phase::Following { .. } | Phase::Finishing { .. } => State::Following,
            Phase::Searching(_) => State::Searching,
            Phase::Centring { .. } => State::Centring,
            Phase::AwaitingUpdate { .. } => State::AwaitingUpdate,
            Phase::Ended(e) => State::Ended(*e),
        }
    }

    const FOLLOWING: Phase = Phase::Following {
        past_end: false,
        reported: false,
    };
}

/// See [`SupervisorConfig::plausible_jump_mm`].
#[derive(Clone, Copy, Debug, PartialEq)]
struct GateRef {
    crack: Point,
    scan: Point,
    /// Unit vector.
    along: Point,
}

#[derive(Clone, Debug)]
pub struct Supervisor {
    cfg: SupervisorConfig,
    phase: Phase,
    path: PlannedPath,
    /// A path with one point is a taught start: no end is known.
    tracker: PathTracker,
    /// Following cycles in a row without progress along the job.
    stalled: u32,
    /// Mode 2: the coast after a corner sweep is under way (the next loss searches sideways).
    coasting_on: bool,
    /// Cycles waited at that coast's end for the tool to reach its last setpoint.
    settle: u32,
    /// How far along the job the tool had got when it last made progress (see `follow`).
    stall_mark: Option<f64>,
    /// The farthest following target along the job (see `not_behind`).
    furthest: Option<f64>,
    /// The farthest target of any kind along the job since the slide's path began (see
    /// `within_slide`).
    slide_furthest: Option<f64>,
    /// Modes 1 and 3: the arc of the last following target along the path, and the path's
    /// length then (a new path's arcs are not this one's). See `follow_path`.
    target_arc: Option<(f64, f64)>,
    /// The path segments the tool and the crack point were last found on (search hints).
    hint_tool: usize,
    hint_crack: usize,
    memory: [Deviation; MEMORY],
    memory_len: usize,
    coast_mm: f64,
    last_offset_mm: f64,
    /// Modes 1 and 3: the newest crack point the LSS saw.
    last_crack: Option<Point>,
    /// The newest crack point the LSS saw on the way to the start and at it: the side to
    /// search first when no crack is in view there (see `begin_search`).
    seen_on_approach: Option<Point>,
    /// …and where the scan line was at the first profile after it with no crack: the
    /// crack's end lies between the two.
    first_empty_scan: Option<Point>,
    /// The plausibility gate's reference: the last crack point taken, where the scan line
    /// was, and the direction the crack ran there.
    gate: Option<GateRef>,
    /// A reading off that line by a turn's worth, waiting for the next to confirm it.
    gate_candidate: Option<GateRef>,
    /// Readings in a row the gate turned away.
    gate_refused: u8,
    /// The task frame of the last pose a profile was taken at, with its heading's bits: the
    /// plausibility gate and the tracker both place this cycle's crack point in it, and on
    /// the Cortex-M4F each sine and cosine in `f64` is a software call of about 1 800
    /// instructions (issue #15). The same heading gives the same frame to the bit.
    sensed_frame: (u64, Point, Point),
    /// Readings the gate turned away.
    pub implausible: u32,
    pub searches: u32,
    pub lost_events: u32,
    pub centrings: u32,
    pub paths: u32,
}

impl Supervisor {
    /// [`Pose::frame`] of `sensed_at`, once a heading ([`Self::sensed_frame`]).
    pub(super) fn frame_at(&mut self, sensed_at: &Pose) -> (Point, Point) {
        let key = sensed_at.heading_rad.to_bits();
        if self.sensed_frame.0 != key {
            let (t, n) = sensed_at.frame();
            self.sensed_frame = (key, t, n);
        }
        (self.sensed_frame.1, self.sensed_frame.2)
    }

    pub fn new(cfg: SupervisorConfig) -> Self {
        Self {
            cfg,
            phase: Phase::AwaitingPath,
            path: PlannedPath::default(),
            tracker: PathTracker::new(cfg.tracker, &Pose::default()),
            stalled: 0,
            coasting_on: false,
            settle: 0,
            stall_mark: None,
            furthest: None,
            slide_furthest: None,
            target_arc: None,
            hint_tool: 0,
            hint_crack: 0,
            gate: None,
            gate_candidate: None,
            gate_refused: 0,
            sensed_frame: (f64::NAN.to_bits(), Point::zeros(), Point::zeros()),
            implausible: 0,
            memory: [Deviation {
                arc_mm: 0.0,
                lateral_mm: 0.0,
                world: [0.0; 2],
            }; MEMORY],
            memory_len: 0,
            coast_mm: 0.0,
            last_offset_mm: 0.0,
            last_crack: None,
            seen_on_approach: None,
            first_empty_scan: None,
            searches: 0,
            lost_events: 0,
            centrings: 0,
            paths: 0,
        }
    }

    /// Mode 2's path-memory tracker (its points for a log or a plot).
    pub fn tracker(&self) -> &PathTracker {
        &self.tracker
    }

    pub fn state(&self) -> State {
        self.phase.state()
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
        matches!(
            self.phase,
            Phase::Following { .. } | Phase::Finishing { .. }
        )
    }

    fn go(&mut self, to: Phase, reason: Reason) -> Transition {
        let t = Transition {
            from: self.phase.state(),
            to: to.state(),
            reason,
        };
        if t.from != t.to {
            // The plausibility gate judges readings against the crack being followed: each
            // spell of following starts it afresh (after a search, the crack is where the
            // search found it).
            self.gate = None;
            self.gate_candidate = None;
            self.gate_refused = 0;
            self.stall_mark = None;
            self.target_arc = None;
            // A coast's second stage belongs to the spell of following it began.
            self.coasting_on = false;
            self.settle = 0;
        }
        self.phase = to;
        t
    }

    /// Following past the ICU path's end.
    fn past_end(&self) -> bool {
        matches!(self.phase, Phase::Following { past_end: true, .. })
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
        self.furthest = None;
        self.slide_furthest = None;
        self.go(Phase::FOLLOWING, Reason::Taught)
    }

    /// A path from the ICU (App. G `icu_points`). Waiting or ended: go to its start. While
    /// following in Mode 3: the new directions are taken at once. While waiting for the
    /// answer to a `crack_pos`, a path that leaves the reported crack farther than
    /// `max_offset_mm` away answers an older report: it is kept, and the wait goes on.
    pub fn path_received(&mut self, points: &[Waypoint]) -> Result<PathUse, PathError> {
        let path = PlannedPath::new(points)?;
        let previous = core::mem::replace(&mut self.path, path);
        self.paths += 1;
        if let Phase::Following { reported, .. } = &mut self.phase
            && self.cfg.mode == Mode::LssWithVssDirection
        {
            *reported = false;
            self.relocate_memory();
            return Ok(PathUse::Updated);
        }
        // Mode 3 following on from its own correction: the ICU's path answers a crack_pos
        // already acted on, and arrives a second or two later, into whatever the job is
        // doing by then (a search, a start): it replaces the path and interrupts nothing —
        // taken as a new start it had sent the robot back to a report long passed.
        if self.cfg.mode != Mode::Lss
            && self.cfg.follow_on_correction
            && !matches!(
                self.phase,
                Phase::AwaitingPath | Phase::AwaitingUpdate { .. } | Phase::Ended(_)
            )
        {
            // The controller's own correction began at the tool (`led_in_from`); the ICU's
            // begins at the reported point: keep what lies behind it, the lead-in the tool
            // may be walking (a path of the reported point alone, at the crack's end, had
            // left nothing to walk).
            self.path = self.path.spliced_after(&previous)?;
            return Ok(PathUse::Updated);
        }
        if let Phase::AwaitingUpdate { report: Some(p) } = self.phase
            && self.path.locate(p).lateral_mm.abs() > self.cfg.max_offset_mm
        {
            return Ok(PathUse::Stale);
        }
        // A path for a new job (nothing under way) begins a new slide path; a correction
        // within the job does not.
        if matches!(self.phase, Phase::AwaitingPath | Phase::Ended(_)) {
            self.slide_furthest = None;
        }
        Ok(PathUse::Start(
            self.go(Phase::ToStart { start: None }, Reason::PathReceived),
        ))
    }

    /// One cycle: the newest LSS reading and the robot's state in, the next command out.
    /// No target lies more than `max_backtrack_mm` behind the farthest one of the slide's
    /// path along the job (App. F's monotonic rule, which the robot's slide solver enforces
    /// with its own tolerance): a search or centring move that would is shifted forward.
    pub fn step(&mut self, c: &Cycle) -> Step {
        let mut s = self.step_phase(c);
        match s.command {
            Command::Move(p) => {
                let q = self.within_slide(p);
                // The move to a start shifted forward is the start now: the arrival is
                // judged against where the robot was sent (it waited at the shifted point
                // for a start it was never sent to until the run timed out: `rough-voc`
                // seed 427 in Mode 1, a path received after a search near the slide's end).
                if let Phase::ToStart { start: Some(start) } = &mut self.phase
                    && *start == p
                {
                    *start = q;
                }
                s.command = Command::Move(q);
            }
            // A hold ends the slide's path; the next move starts one (`startslide`).
            Command::Hold => self.slide_furthest = None,
            Command::Wait => {}
        }
        s
    }

    /// `p`, or `p` moved forward along the job to `max_backtrack_mm` behind the farthest
    /// target so far (at 2 MPH on the streaming plant a corner sweep's first move once went
    /// 30.1 mm back in x and the robot refused it: `rough` seeds 18 and 24).
    fn within_slide(&mut self, p: Pose) -> Pose {
        let way = self.job_direction();
        let along = p.position().dot(&way);
        let floor = self
            .slide_furthest
            .map_or(along, |f| f - self.cfg.max_backtrack_mm);
        self.slide_furthest = Some(self.slide_furthest.map_or(along, |f| f.max(along)));
        if along >= floor {
            return p;
        }
        let q = p.position() + way * (floor - along);
        Pose::new(q.x, q.y, p.heading_rad)
    }

    /// The side the crack left the view by, from a saturated reading (§3.3.3, App. G).
    fn saw_at_edge(&mut self, offset_mm: f64) {
        if !offset_mm.is_finite() {
            return;
        }
        match self.cfg.mode {
            Mode::Lss => self.tracker.saw_at_edge(offset_mm),
            _ if self.past_end() => self.tracker.saw_at_edge(offset_mm),
            _ => self.last_offset_mm = offset_mm,
        }
    }

    fn step_phase(&mut self, c: &Cycle) -> Step {
        let offset = c
            .offset_mm
            .filter(|o| o.abs() < self.cfg.tracker.saturation_mm);
        // A saturated reading is no crack point, but it says which side the crack left by.
        if let Some(o) = c
            .offset_mm
            .filter(|o| o.abs() >= self.cfg.tracker.saturation_mm)
            && matches!(self.phase, Phase::Following { .. })
        {
            self.saw_at_edge(o);
        }
        // On the way to the start the scan line sweeps the road beside it: a crack seen
        // there says on which side of the start it lies when the start does not show it
        // (the VSS's error can put the path's start beyond the field of view).
        if let Some(o) = offset
            && matches!(
                self.phase,
                Phase::ToStart { start: Some(_) } | Phase::Verifying { .. }
            )
        {
            let (t, n) = self.frame_at(&c.sensed_at);
            let look = self.cfg.tracker.lookahead_mm;
            self.seen_on_approach = Some(c.sensed_at.at_in(t, n, look, o));
        }
        match self.phase {
            Phase::AwaitingPath | Phase::AwaitingUpdate { .. } => Step::of(Command::Wait),
            Phase::Ended(_) => Step::of(Command::Hold),
            Phase::ToStart { start: None } => {
                {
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
                    let start = if arc > 0.0 {
                        let p = self.path.at_arc(arc);
                        Pose::new(p.x_mm, p.y_mm, self.heading_at_x(p.x_mm))
                    } else {
                        self.path.start()
                    };
                    self.phase = Phase::ToStart { start: Some(start) };
                    self.seen_on_approach = None;
                    Step::of(Command::Move(start))
                }
            }
            Phase::ToStart { start: Some(start) } => {
                if self.at_rest_near(c, &start) {
                    let t = self.go(Phase::Verifying { misses: 0 }, Reason::AtStart);
                    return Step {
                        transition: Some(t),
                        ..Step::of(Command::Wait)
                    };
                }
                Step::of(Command::Wait)
            }
            Phase::Verifying { misses } => {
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
                        let t = self.go(Phase::FOLLOWING, Reason::CrackInView);
                        self.start_following(&c.from);
                        let mut s = self.follow(c, offset);
                        s.transition = s.transition.or(Some(t));
                        s
                    }
                    None => {
                        let misses = misses + 1;
                        self.phase = Phase::Verifying { misses };
                        // Less path left than the sensor leads by: the scan line is past the
                        // path's end, so the crack ended before it (§4.8.8 (5)).
                        let left =
                            self.path.length_mm() - self.path.locate(c.from.position()).arc_mm;
                        if self.path.len() >= 2 && left < self.cfg.tracker.lookahead_mm {
                            let t = self.go(Phase::FOLLOWING, Reason::ScanLinePastEnd);
                            self.start_following(&c.from);
                            let mut s = self.follow(c, None);
                            s.transition = s.transition.or(Some(t));
                            return s;
                        }
                        if misses >= self.cfg.verify_readings {
                            self.begin_search(c, Reason::NoCrackAtStart)
                        } else {
                            Step::of(Command::Wait)
                        }
                    }
                }
            }
            Phase::Following { .. } => self.follow(c, offset),
            Phase::Finishing { then: Some(end) } => {
                self.phase = Phase::Finishing { then: None };
                Step {
                    detail: Detail::PastThePath,
                    ..Step::of(Command::Move(end))
                }
            }
            Phase::Finishing { then: None } => self.end_of_crack(c),
            Phase::Searching(hunt) => self.searching(c, hunt, offset),
            Phase::Centring { steps, misses, .. } => self.centring(c, steps, misses, offset),
        }
    }

    /// The robot refused the last target (out of range). While searching, that side of the
    /// search ends (App. G's bounded search never leaves the workspace); anywhere else the
    /// driver has a fault to handle: `None`.
    pub fn refused(&mut self, c: &Cycle) -> Option<Step> {
        if let Phase::Centring { crack, .. } = self.phase {
            // The crack is in view but the centring move is out of reach (a slanted normal
            // goes back in x): report where the crack is, as centred, and let the ICU
            // correct the path from there.
            let t = self.go(
                Phase::AwaitingUpdate {
                    report: Some(crack),
                },
                Reason::Centred,
            );
            return Some(Step {
                command: Command::Wait,
                signal: Some(Signal {
                    kind: SignalKind::CrackPosition,
                    at: Pose::new(crack.x, crack.y, c.from.heading_rad),
                }),
                transition: Some(t),
                detail: Detail::None,
            });
        }
        match self.phase {
            // The corner is out of reach: search sideways from where the crack was lost.
            Phase::Searching(Hunt::Corner(w)) => Some(self.lateral_search(c, w.resume)),
            Phase::Searching(Hunt::Lateral(mut search)) => {
                let s = search.refused();
                self.phase = Phase::Searching(Hunt::Lateral(search));
                Some(self.search_outcome(c, s, None))
            }
            _ => None,
        }
    }

    fn at_rest_near(&self, c: &Cycle, target: &Pose) -> bool {
        c.moves_pending == 0
            && (c.pose.position() - target.position()).norm() <= self.cfg.arrive_tolerance_mm
    }
}

mod centre;
mod follow;
mod mode3;
mod search;

#[cfg(test)]
mod tests;
