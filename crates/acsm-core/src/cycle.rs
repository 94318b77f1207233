//! One whole control cycle, profile to joint angles — the LSS PC's program (§3.3, Fig 3.4),
//! the supervisor's step in its mode (App. G, §4.8) and the slide/IK solution of the target
//! (App. F) — and the record format of the fixtures that replay it on a target board
//! (issue #15: the same answers on the Cortex-M4F as on the host).
//!
//! In the machine the cycle runs on two computers (the LSS PC, and the controller with the
//! robot's own IK); here it is one function so that a board can run it whole and its cost
//! can be counted whole.

use crate::detector::{MAX_POINTS, ProfileError};
use crate::filter::DesignError;
use crate::geometry::Pose;
use crate::kinematics::{Scara, SlideError, SlideLimits, SlideMove, SlideSolver};
use crate::path::{CAPACITY as MAX_WAYPOINTS, Waypoint};
use crate::pipeline::{LssPipeline, LssReading, PipelineConfig};
use crate::supervisor::{Command, Cycle, Mode, Supervisor, SupervisorConfig};

/// What the driver measured for a cycle besides the profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensed {
    /// The tool pose when the profile was taken.
    pub sensed_at: Pose,
    /// The robot's pose now and the moves it has not reached.
    pub pose: Pose,
    pub moves_pending: u32,
}

/// The stages of a cycle, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The LSS PC: detector, saturation and filter.
    Lss,
    /// The supervisor's step (the tracker in Mode 2, the path walk in Modes 1 and 3).
    Supervisor,
    /// The slide/IK solution of the target (nothing for a wait or a hold).
    Slide,
}

/// Everything one cycle decided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleOutput {
    /// The LSS's reading: the filtered offset (saturated while no crack is in view) and this
    /// profile's detection.
    pub reading: LssReading,
    pub command: Command,
    /// For a move, the slide position and joints that reach its target (or why none do).
    pub solution: Option<Result<SlideMove, SlideError>>,
}

/// The LSS pipeline, the supervisor and the slide solver, stepped together.
pub struct ControlCycle {
    pub lss: LssPipeline,
    pub supervisor: Supervisor,
    pub slide: SlideSolver,
    last_target: Option<Pose>,
}

impl ControlCycle {
    pub fn new(
        pipeline: PipelineConfig,
        supervisor: SupervisorConfig,
        arm: Scara,
        limits: SlideLimits,
    ) -> Result<Self, DesignError> {
        Ok(Self {
            lss: LssPipeline::new(pipeline)?,
            supervisor: Supervisor::new(supervisor),
            slide: SlideSolver::new(arm, limits),
            last_target: None,
        })
    }

    /// One cycle on a profile (`heights_mm`, NaN = dropped, every `spacing_mm`).
    pub fn step(
        &mut self,
        heights_mm: &[f32],
        spacing_mm: f64,
        s: &Sensed,
    ) -> Result<CycleOutput, ProfileError> {
        self.step_marked(heights_mm, spacing_mm, s, &mut |_| {})
    }

    /// [`Self::step`], calling `mark` as each stage ends (a board reads its clock there: the
    /// cost of each stage without a copy of the cycle).
    pub fn step_marked(
        &mut self,
        heights_mm: &[f32],
        spacing_mm: f64,
        s: &Sensed,
        mark: &mut impl FnMut(Stage),
    ) -> Result<CycleOutput, ProfileError> {
        let reading = self.lss.process(heights_mm, spacing_mm)?;
        mark(Stage::Lss);
        let c = Cycle {
            sensed_at: s.sensed_at,
            offset_mm: reading.crack_in_view().then_some(reading.offset_mm),
            from: self.last_target.unwrap_or(s.pose),
            pose: s.pose,
            moves_pending: s.moves_pending,
        };
        let step = self.supervisor.step(&c);
        mark(Stage::Supervisor);
        let solution = match step.command {
            Command::Move(p) => {
                self.last_target = Some(p);
                Some(self.slide.step(p.x_mm, p.y_mm, p.heading_rad))
            }
            // A hold ends the path the slide was solving (`startslide` begins the next).
            Command::Hold => {
                self.slide = SlideSolver::new(self.slide.arm, self.slide.limits);
                None
            }
            Command::Wait => None,
        };
        mark(Stage::Slide);
        Ok(CycleOutput {
            reading,
            command: step.command,
            solution,
        })
    }
}

/// The fixtures' record format: little-endian, no allocation to read (a board reads it from
/// flash). A header (`MAGIC`, the mode's number, the spacing as f64, the points per profile
/// as u32), then records, each a tag byte:
/// - `TEACH`: a pose (3 × f64) — Mode 2's taught start;
/// - `PATH`: u32 n, then n waypoints (3 × f64) — an ICU download (at most the path's
///   `CAPACITY`);
/// - `CYCLE`: the [`Sensed`] (7 × f64, u32), the profile (`points` × i16 µm, `i16::MIN` for a
///   dropped point) and the host's [`Outputs`] (`OUTPUTS` × f64).
pub mod fixture {
    use super::*;

    pub const MAGIC: [u8; 8] = *b"ACSMCYC1";
    pub const TEACH: u8 = 1;
    pub const PATH: u8 = 2;
    pub const CYCLE: u8 = 3;
    /// The values a cycle's outputs flatten to (see [`flatten`]).
    pub const OUTPUTS: usize = 16;
    /// Their names, for a report of a mismatch.
    pub const NAMES: [&str; OUTPUTS] = [
        "crack found",
        "raw offset",
        "raw width",
        "raw depth",
        "raw score",
        "filtered offset",
        "profiles since crack",
        "command",
        "target x",
        "target y",
        "target heading",
        "solution",
        "slide",
        "shoulder",
        "elbow",
        "wrist",
    ];

    pub type Outputs = [f64; OUTPUTS];

    /// A height as the fixture stores it: whole micrometres (a profile spans ±32 mm; the
    /// sensor resolves 10 µm at best), NaN as `i16::MIN`.
    pub fn quantise(h_mm: f32) -> i16 {
        if h_mm.is_nan() {
            i16::MIN
        } else {
            libm::roundf(h_mm * 1000.0).clamp(-32767.0, 32767.0) as i16
        }
    }

    /// The height a stored value stands for (the host replays these, not its own floats).
    pub fn height(q: i16) -> f32 {
        if q == i16::MIN {
            f32::NAN
        } else {
            q as f32 * 0.001
        }
    }

    /// A cycle's outputs as numbers: NaN where a value does not exist.
    pub fn flatten(o: &CycleOutput) -> Outputs {
        let nan = f64::NAN;
        let raw = o.reading.raw;
        let (kind, target) = match o.command {
            Command::Move(p) => (0.0, p),
            Command::Wait => (1.0, Pose::new(nan, nan, nan)),
            Command::Hold => (2.0, Pose::new(nan, nan, nan)),
        };
        let (sol, m) = match o.solution {
            None => (0.0, None),
            Some(Ok(m)) => (1.0, Some(m)),
            Some(Err(_)) => (2.0, None),
        };
        [
            if raw.is_some() { 1.0 } else { 0.0 },
            raw.map_or(nan, |c| c.offset_mm),
            raw.map_or(nan, |c| c.width_mm),
            raw.map_or(nan, |c| c.depth_mm),
            raw.map_or(nan, |c| c.score),
            o.reading.offset_mm,
            o.reading.profiles_since_crack as f64,
            kind,
            target.x_mm,
            target.y_mm,
            target.heading_rad,
            sol,
            m.map_or(nan, |m| m.slide_mm),
            m.map_or(nan, |m| m.joints.shoulder_rad),
            m.map_or(nan, |m| m.joints.elbow_rad),
            m.map_or(nan, |m| m.joints.wrist_rad),
        ]
    }

    /// The outputs that differ by more than `tolerance` (NaN matches only NaN), as a bit mask.
    pub fn differ(a: &Outputs, b: &Outputs, tolerance: f64) -> u32 {
        let mut mask = 0;
        for (k, (&x, &y)) in a.iter().zip(b).enumerate() {
            let same = (x.is_nan() && y.is_nan()) || (x - y).abs() <= tolerance;
            if !same {
                mask |= 1 << k;
            }
        }
        mask
    }

    /// Appends the header (`sink` takes bytes in order).
    pub fn write_header(sink: &mut impl FnMut(&[u8]), mode: Mode, spacing_mm: f64, points: u32) {
        sink(&MAGIC);
        sink(&[mode.number()]);
        sink(&spacing_mm.to_le_bytes());
        sink(&points.to_le_bytes());
    }

    fn write_pose(sink: &mut impl FnMut(&[u8]), p: &Pose) {
        for v in [p.x_mm, p.y_mm, p.heading_rad] {
            sink(&v.to_le_bytes());
        }
    }

    pub fn write_teach(sink: &mut impl FnMut(&[u8]), start: &Pose) {
        sink(&[TEACH]);
        write_pose(sink, start);
    }

    pub fn write_path(sink: &mut impl FnMut(&[u8]), path: &[Waypoint]) {
        sink(&[PATH]);
        sink(&(path.len() as u32).to_le_bytes());
        for w in path {
            write_pose(sink, &w.pose());
        }
    }

    /// A cycle: `heights` already quantised (the host computed `expected` from them).
    pub fn write_cycle(
        sink: &mut impl FnMut(&[u8]),
        s: &Sensed,
        heights: &[i16],
        expected: &Outputs,
    ) {
        sink(&[CYCLE]);
        write_pose(sink, &s.sensed_at);
        write_pose(sink, &s.pose);
        sink(&s.moves_pending.to_le_bytes());
        for &h in heights {
            sink(&h.to_le_bytes());
        }
        for v in expected {
            sink(&v.to_le_bytes());
        }
    }

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum FixtureError {
        /// Not a fixture (its first bytes are not [`MAGIC`]), or an unknown mode.
        Header,
        /// The bytes end inside a record (at this offset).
        Truncated(usize),
        /// A tag that is no record, at this offset.
        Tag(u8, usize),
        /// A path longer than the path's `CAPACITY`, or profiles longer than [`MAX_POINTS`].
        TooLong(usize),
    }

    /// One record, its profile and path decoded into the reader's caller's buffers.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum Record {
        Teach(Pose),
        /// The path is the first `n` of the caller's waypoint buffer.
        Path(usize),
        /// The profile is the first `points` of the caller's height buffer.
        Cycle {
            sensed: Sensed,
            expected: Outputs,
        },
    }

    /// Reads a fixture record by record.
    pub struct Reader<'a> {
        bytes: &'a [u8],
        at: usize,
        pub mode: Mode,
        pub spacing_mm: f64,
        pub points: usize,
    }

    impl<'a> Reader<'a> {
        pub fn new(bytes: &'a [u8]) -> Result<Self, FixtureError> {
            if bytes.len() < 21 || bytes[..8] != MAGIC {
                return Err(FixtureError::Header);
            }
            let mode = Mode::from_number(bytes[8]).ok_or(FixtureError::Header)?;
            let mut r = Self {
                bytes,
                at: 9,
                mode,
                spacing_mm: 0.0,
                points: 0,
            };
            r.spacing_mm = r.f64()?;
            r.points = r.u32()? as usize;
            if r.points > MAX_POINTS {
                return Err(FixtureError::TooLong(r.points));
            }
            Ok(r)
        }

        fn take(&mut self, n: usize) -> Result<&'a [u8], FixtureError> {
            let s = self
                .bytes
                .get(self.at..self.at + n)
                .ok_or(FixtureError::Truncated(self.at))?;
            self.at += n;
            Ok(s)
        }
        fn f64(&mut self) -> Result<f64, FixtureError> {
            let mut b = [0u8; 8];
            b.copy_from_slice(self.take(8)?);
            Ok(f64::from_le_bytes(b))
        }
        fn u32(&mut self) -> Result<u32, FixtureError> {
            let mut b = [0u8; 4];
            b.copy_from_slice(self.take(4)?);
            Ok(u32::from_le_bytes(b))
        }
        fn pose(&mut self) -> Result<Pose, FixtureError> {
            Ok(Pose::new(self.f64()?, self.f64()?, self.f64()?))
        }

        /// The next record (`None` at the end).
        pub fn next(
            &mut self,
            heights: &mut [f32; MAX_POINTS],
            path: &mut [Waypoint; MAX_WAYPOINTS],
        ) -> Option<Result<Record, FixtureError>> {
            if self.at >= self.bytes.len() {
                return None;
            }
            let r = self.record(heights, path);
            if r.is_err() {
                // Nothing after a broken record can be trusted: the reading ends.
                self.at = self.bytes.len();
            }
            Some(r)
        }

        fn record(
            &mut self,
            heights: &mut [f32; MAX_POINTS],
            path: &mut [Waypoint; MAX_WAYPOINTS],
        ) -> Result<Record, FixtureError> {
            let at = self.at;
            let tag = self.take(1)?[0];
            match tag {
                TEACH => Ok(Record::Teach(self.pose()?)),
                PATH => {
                    let n = self.u32()? as usize;
                    if n > MAX_WAYPOINTS {
                        return Err(FixtureError::TooLong(n));
                    }
                    for w in &mut path[..n] {
                        let p = self.pose()?;
                        *w = Waypoint {
                            x_mm: p.x_mm,
                            y_mm: p.y_mm,
                            heading_rad: p.heading_rad,
                        };
                    }
                    Ok(Record::Path(n))
                }
                CYCLE => {
                    let sensed_at = self.pose()?;
                    let pose = self.pose()?;
                    let moves_pending = self.u32()?;
                    for h in &mut heights[..self.points] {
                        let b = self.take(2)?;
                        *h = height(i16::from_le_bytes([b[0], b[1]]));
                    }
                    let mut expected = [0.0; OUTPUTS];
                    for v in &mut expected {
                        *v = self.f64()?;
                    }
                    Ok(Record::Cycle {
                        sensed: Sensed {
                            sensed_at,
                            pose,
                            moves_pending,
                        },
                        expected,
                    })
                }
                t => Err(FixtureError::Tag(t, at)),
            }
        }
    }

    /// The standard set-up a fixture is replayed with: the core's defaults in its mode (the
    /// report's GMF A-510 on its ±615 mm slide).
    pub fn control_cycle(mode: Mode) -> Result<ControlCycle, DesignError> {
        ControlCycle::new(
            PipelineConfig::default(),
            SupervisorConfig {
                mode,
                ..SupervisorConfig::default()
            },
            Scara::default(),
            SlideLimits::default(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::fixture::*;
    use super::*;

    /// A reader's buffers: one profile and one path.
    fn buffers() -> ([f32; MAX_POINTS], [Waypoint; MAX_WAYPOINTS]) {
        let w = Waypoint {
            x_mm: 0.0,
            y_mm: 0.0,
            heading_rad: 0.0,
        };
        ([0f32; MAX_POINTS], [w; MAX_WAYPOINTS])
    }

    /// A fixture written and read back gives the same records, and a replay gives the same
    /// outputs as the cycle that wrote them; a cut or a garbled byte is a typed error.
    #[test]
    fn a_fixture_round_trips_and_replays() {
        let mode = Mode::Lss;
        let spacing = 75.0 / 511.0;
        let mut bytes = std::vec::Vec::new();
        let mut sink = |b: &[u8]| bytes.extend_from_slice(b);
        write_header(&mut sink, mode, spacing, 512);
        let start = Pose::new(0.0, 0.0, 0.0);
        write_teach(&mut sink, &start);
        let mut cc = control_cycle(mode).unwrap();
        cc.supervisor.teach(&start);
        let mut expected_all = std::vec::Vec::new();
        for k in 0..12 {
            let x = 14.0 * k as f64;
            let heights: std::vec::Vec<i16> = (0..512)
                .map(|i| {
                    let y = (i as f64 - 255.5) * spacing;
                    let h = if (y - 3.0).abs() < 3.0 {
                        -6.0
                    } else {
                        0.01 * ((i * 37) % 11) as f64
                    };
                    if i == 100 {
                        i16::MIN
                    } else {
                        quantise(h as f32)
                    }
                })
                .collect();
            let h: std::vec::Vec<f32> = heights.iter().map(|&q| height(q)).collect();
            let sensed = Sensed {
                sensed_at: Pose::new(x, 0.0, 0.0),
                pose: Pose::new(x, 0.0, 0.0),
                moves_pending: 0,
            };
            let out = flatten(&cc.step(&h, spacing, &sensed).unwrap());
            write_cycle(&mut sink, &sensed, &heights, &out);
            expected_all.push(out);
        }
        let mut r = Reader::new(&bytes).unwrap();
        assert_eq!((r.mode, r.points), (mode, 512));
        let mut cc = control_cycle(r.mode).unwrap();
        let (mut h, mut path) = buffers();
        let mut k = 0;
        let mut moves = 0;
        while let Some(rec) = r.next(&mut h, &mut path) {
            match rec.unwrap() {
                Record::Teach(p) => {
                    cc.supervisor.teach(&p);
                }
                Record::Path(_) => unreachable!(),
                Record::Cycle { sensed, expected } => {
                    let out = flatten(&cc.step(&h[..512], r.spacing_mm, &sensed).unwrap());
                    assert_eq!(differ(&out, &expected, 0.0), 0, "cycle {k}");
                    assert_eq!(differ(&expected, &expected_all[k], 0.0), 0);
                    moves += (out[7] == 0.0) as u32;
                    k += 1;
                }
            }
        }
        assert_eq!(k, 12);
        assert!(moves > 0, "the supervisor moved");
        // A cut inside the last record, and a bad tag.
        let mut r = Reader::new(&bytes[..bytes.len() - 3]).unwrap();
        let mut last = None;
        while let Some(rec) = r.next(&mut h, &mut path) {
            last = Some(rec);
        }
        assert!(
            matches!(last, Some(Err(FixtureError::Truncated(_)))),
            "{last:?}"
        );
        let mut bad = bytes.clone();
        bad[21] = 9;
        let mut r = Reader::new(&bad).unwrap();
        assert_eq!(
            r.next(&mut h, &mut path),
            Some(Err(FixtureError::Tag(9, 21)))
        );
        assert_eq!(Reader::new(&bytes[..5]).err(), Some(FixtureError::Header));
    }

    /// The committed fixtures (what the board replays) are this core's answers: a change to
    /// the core that changes them fails here first (`scripts/m4f.sh --regenerate` rewrites
    /// them from a closed-loop run).
    #[test]
    fn the_committed_fixtures_are_this_cores_answers() {
        for (name, bytes) in [
            (
                "mode1",
                &include_bytes!("../../../fixtures/m4f/mode1.bin")[..],
            ),
            (
                "mode2",
                &include_bytes!("../../../fixtures/m4f/mode2.bin")[..],
            ),
            (
                "mode3",
                &include_bytes!("../../../fixtures/m4f/mode3.bin")[..],
            ),
        ] {
            let mut r = Reader::new(bytes).unwrap();
            let mut cc = control_cycle(r.mode).unwrap();
            let (mut h, mut path) = buffers();
            let (mut cycles, mut moves, mut cracks) = (0, 0, 0);
            while let Some(rec) = r.next(&mut h, &mut path) {
                match rec.unwrap() {
                    Record::Teach(p) => {
                        cc.supervisor.teach(&p);
                    }
                    Record::Path(n) => {
                        let _ = cc.supervisor.path_received(&path[..n]);
                    }
                    Record::Cycle { sensed, expected } => {
                        let out = flatten(&cc.step(&h[..r.points], r.spacing_mm, &sensed).unwrap());
                        let mask = differ(&out, &expected, 0.0);
                        assert_eq!(
                            mask, 0,
                            "{name} cycle {cycles}: {:?} vs {:?} (scripts/m4f.sh --regenerate)",
                            out, expected
                        );
                        moves += (out[7] == 0.0) as u32;
                        cracks += (out[0] == 1.0) as u32;
                        cycles += 1;
                    }
                }
            }
            // Each fixture exercises following: cracks found and moves solved.
            assert!(
                cycles >= 100 && moves >= 20 && cracks >= 20,
                "{name}: {cycles} {moves} {cracks}"
            );
        }
    }
}
