//! The path-memory tracker: our law for a sensor that leads the tool (beyond the report).
//!
//! The report closes a loop on the offset at the tool and differentiates crack points for the
//! direction (§4.7.1); its own conclusions name the weak spots: the noisy numerical
//! derivative, sensor data older than the pose (§4.7.5), and turns over 45° (§6). Here the
//! LSS scan line is mounted `lookahead_mm` ahead of the tool along t̂, so every reading is a
//! crack point *in the world frame* (`sensor pose + offset·n̂`) that the tool has not reached
//! yet. The tracker keeps the last [`CAPACITY`] of them as a polyline — the crack as sensed —
//! and each cycle:
//!
//! * **tangential**: walks `step_mm` along that polyline from the projection of the last
//!   commanded target (feed-forward along the crack, not along the heading);
//! * **normal**: the projection itself is the normal correction — the target lies on the
//!   sensed crack, so an offset is removed in one step without a gain to tune;
//! * **orientation**: heads the tool at the crack point `lookahead_mm` further on, which keeps
//!   the scan line across the crack through a turn; past the newest point the polyline is
//!   extended along the least-squares direction of the points within `fit_span_mm` (§4.7.5).
//!
//! A reading of "no crack" (or a saturated one, §3.3.3) adds nothing: the tool coasts along
//! the extension, which crosses gaps; after `max_coast_mm` without a crack the tracker says
//! [`TrackState::Lost`] and holds, for the supervisor to search (§4.8.7, App. G).
//! Sensor lag is compensated by giving [`PathTracker::step`] the pose the profile was
//! *taken* at, not the pose when the reading arrived.

use super::line_fit::fit_direction;
use crate::angle::wrap_rad;
use crate::geometry::{NEAR_MARGIN_MM, Point, Pose, f32_trusted, segment_distance_f32};

/// Crack points remembered.
pub const CAPACITY: usize = 32;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerConfig {
    /// Scan line ahead of the tool centre along t̂ (mm).
    pub lookahead_mm: f64,
    /// Arc length advanced per cycle (mm).
    pub step_mm: f64,
    /// Crack points within this distance of the newest set the extension's direction.
    pub fit_span_mm: f64,
    /// Distance travelled without a crack before [`TrackState::Lost`].
    pub max_coast_mm: f64,
    /// A new crack point closer than this to the newest one is not stored.
    pub min_point_spacing_mm: f64,
    /// Largest heading change per cycle (deg).
    pub max_turn_per_step_deg: f64,
    /// Readings at or beyond this |offset| are saturation, not a crack (§3.3.3).
    pub saturation_mm: f64,
    /// When the newest segment turns more than this from the fitted direction, it is a kink
    /// and the extension follows the newest segment alone (deg).
    pub kink_deg: f64,
    /// While the commanded heading turns faster than `max_turn_per_step_deg / 2` per cycle,
    /// the step shrinks by this factor, so the sensor scans a sharp turn more densely.
    pub turn_slowdown: f64,
    /// Paced turns (a streaming interface, issue #12): `max_turn_per_step_deg` is what the
    /// wrist turns in one period, and when the aim asks for more the step shrinks in
    /// proportion — the tool moves on only as fast as its heading can follow the crack —
    /// down to `turn_slowdown` of it. Off, the point-to-point rule above holds (KAREL's own
    /// interpolator slows a move for its turn, §4.7.1).
    pub paced_turns: bool,
    /// Paced: the step while coasting (mm; 0: `step_mm`). At 2 MPH on a 4 ms stream the
    /// tool covers 27 mm between two profiles and the reading that shows a crack lost
    /// arrives 30–60 mm after the scan line lost it, so a coast ran the tool past a kink
    /// before the corner sweep looked for it; a shorter step while no crack is seen keeps
    /// the sensor's evidence as dense in travel as on the point-to-point plant (`acsm-sim`
    /// derives it from 300 mm/s × the stream's period: a profile every 9 mm).
    pub coast_step_mm: f64,
    /// A crack lost right after a reading this far off centre (mm) left the field of view
    /// sideways — a turn, not a gap: the tool holds its position and turns toward that side.
    pub recover_offset_mm: f64,
    /// Heading change per cycle while turning to find it again (deg), and the most in all.
    pub recover_turn_deg: f64,
    pub recover_max_deg: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            lookahead_mm: 50.0,
            step_mm: 14.0,
            fit_span_mm: 20.0,
            max_coast_mm: 40.0,
            min_point_spacing_mm: 2.0,
            max_turn_per_step_deg: 25.0,
            saturation_mm: 36.0,
            kink_deg: 15.0,
            turn_slowdown: 0.5,
            paced_turns: false,
            coast_step_mm: 0.0,
            recover_offset_mm: 28.0,
            recover_turn_deg: 12.0,
            recover_max_deg: 100.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrackState {
    Following,
    /// No crack under the scan line for this distance; moving along the extension.
    Coasting {
        distance_mm: f64,
    },
    /// The crack left the field of view sideways; turning in place toward it.
    Turning {
        turned_deg: f64,
    },
    /// Coasted past `max_coast_mm`, or turned `recover_max_deg` without finding the crack:
    /// the target holds the last commanded pose.
    Lost,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerStep {
    pub target: Pose,
    pub state: TrackState,
}

#[derive(Clone, Debug)]
pub struct PathTracker {
    cfg: TrackerConfig,
    points: [Point; CAPACITY],
    /// Index of the oldest point and the number stored.
    head: usize,
    len: usize,
    /// Direction of the extension past the newest point (rad), and its unit vector (kept
    /// with it: a cycle walks the extension several times, and on a single-precision FPU
    /// each cos/sin in f64 costs about a thousand instructions — issue #15).
    extension_rad: f64,
    extension_dir: Point,
    coast_mm: f64,
    /// How far the last target went from where its move started (mm): with paced turns the
    /// distance a coast covers is counted by what was commanded, not by `step_mm`.
    last_advance_mm: f64,
    /// Offset of the last crack reading (for the side a lost crack went to).
    last_offset_mm: f64,
    /// While turning to find the crack: the signed turn so far (rad).
    turning: Option<f64>,
    /// A saturated reading since the last crack point ([`Self::saw_at_edge`]).
    edge_mm: Option<f64>,
}

/// The unit vector at `rad`.
fn unit(rad: f64) -> Point {
    Point::new(libm::cos(rad), libm::sin(rad))
}

impl PathTracker {
    /// Starts with the taught start pose's heading as the crack direction (Mode 2, §4.8.5).
    pub fn new(cfg: TrackerConfig, start: &Pose) -> Self {
        Self {
            cfg,
            points: [Point::zeros(); CAPACITY],
            head: 0,
            len: 0,
            extension_rad: start.heading_rad,
            extension_dir: unit(start.heading_rad),
            coast_mm: 0.0,
            last_advance_mm: 0.0,
            last_offset_mm: 0.0,
            turning: None,
            edge_mm: None,
        }
    }

    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    /// Lets a coast that ended go on for `extra_mm` more along the extension (after a
    /// corner sweep found no turn: the crack may run on beyond a gap).
    pub fn coast_on(&mut self, extra_mm: f64) {
        self.coast_mm = (self.cfg.max_coast_mm - extra_mm).max(0.0);
        self.turning = None;
    }

    /// Forgets the sensed crack (after a search has re-centred the tool, say).
    pub fn reset(&mut self, start: &Pose) {
        *self = Self::new(self.cfg, start);
    }

    fn point(&self, k: usize) -> Point {
        self.points[(self.head + k) % CAPACITY]
    }

    fn push(&mut self, p: Point) {
        if self.len == CAPACITY {
            self.points[self.head] = p;
            self.head = (self.head + 1) % CAPACITY;
        } else {
            self.points[(self.head + self.len) % CAPACITY] = p;
            self.len += 1;
        }
    }

    /// The offset of the last crack reading (its sign is the side a lost crack went to).
    pub fn last_offset_mm(&self) -> f64 {
        self.last_offset_mm
    }

    /// A reading at or beyond saturation (the crack at the edge of the view, §3.3.3): not a
    /// crack point, but the side the crack is leaving by — App. G takes a search's first
    /// side from the saturated error's sign. Call it before [`Self::step`] with no crack:
    /// that step coasts as for any empty reading (the crack is often back in view at the
    /// next profile: turning in place at once cost `rough` on the physical scan 198 → 197),
    /// and a crack then lost is swept for on this side first. At 2 MPH a 45–60° kink moves
    /// the crack from the centre to the edge between two profiles 27 mm apart (`rough` seed
    /// 1002 on the 4 ms stream: 0.5 mm, then −37.3 mm; the sweep turned the other way and
    /// followed a texture mark 85 mm off).
    pub fn saw_at_edge(&mut self, offset_mm: f64) {
        if offset_mm.is_finite() && self.len > 0 && self.turning.is_none() {
            self.edge_mm = Some(offset_mm);
        }
    }

    /// The crack's direction as sensed (rad): the direction the extension past the newest
    /// point runs in.
    pub fn direction_rad(&self) -> f64 {
        self.extension_rad
    }

    /// The path memory, oldest first (for a log or a plot).
    pub fn points(&self) -> impl Iterator<Item = Point> + '_ {
        (0..self.len).map(|k| self.point(k))
    }

    /// The newest sensed crack point, if any.
    pub fn newest(&self) -> Option<Point> {
        (self.len > 0).then(|| self.point(self.len - 1))
    }

    /// One cycle. `sensed_at` is the tool pose when the profile was taken, `offset_mm` the
    /// reading (`None` = no crack), `from` the last commanded target (where the next move
    /// starts). Returns the next target.
    pub fn step(&mut self, sensed_at: &Pose, offset_mm: Option<f64>, from: &Pose) -> TrackerStep {
        self.step_in(sensed_at, None, offset_mm, from)
    }

    /// [`Self::step`] with `sensed_at`'s task frame ([`Pose::frame`]) if the caller has it
    /// (a sine and a cosine fewer a cycle; the same bits).
    pub fn step_in(
        &mut self,
        sensed_at: &Pose,
        frame: Option<(Point, Point)>,
        offset_mm: Option<f64>,
        from: &Pose,
    ) -> TrackerStep {
        let cfg = self.cfg;
        match offset_mm.filter(|o| o.abs() < cfg.saturation_mm) {
            Some(o) => {
                let (t, n) = frame.unwrap_or_else(|| sensed_at.frame());
                let c = sensed_at.at_in(t, n, cfg.lookahead_mm, o);
                if self
                    .newest()
                    .is_none_or(|n| (c - n).norm() >= cfg.min_point_spacing_mm)
                {
                    self.push(c);
                }
                self.coast_mm = 0.0;
                self.last_offset_mm = o;
                self.turning = None;
                self.edge_mm = None;
                self.update_extension();
            }
            None => {
                // Lost sideways (the last reading was well off centre): turn toward it in
                // place, sweeping the scan line, which leads the tool, across the turn.
                if self.turning.is_some()
                    || (self.coast_mm == 0.0 && self.last_offset_mm.abs() >= cfg.recover_offset_mm)
                {
                    let side = if self.last_offset_mm >= 0.0 {
                        1.0
                    } else {
                        -1.0
                    };
                    let turned =
                        self.turning.unwrap_or(0.0) + side * cfg.recover_turn_deg.to_radians();
                    if turned.abs() > cfg.recover_max_deg.to_radians() {
                        self.turning = None;
                        return TrackerStep {
                            target: *from,
                            state: TrackState::Lost,
                        };
                    }
                    self.turning = Some(turned);
                    let heading =
                        wrap_rad(from.heading_rad + side * cfg.recover_turn_deg.to_radians());
                    return TrackerStep {
                        target: Pose::new(from.x_mm, from.y_mm, heading),
                        state: TrackState::Turning {
                            turned_deg: turned.to_degrees(),
                        },
                    };
                }
                // Paced, a step is as long as the turn allows, down to a fifth of
                // `step_mm`: count what was commanded, or 60 mm of nominal steps could be
                // 12 mm of travel and a coast would end before it crossed a gap.
                self.coast_mm += if cfg.paced_turns {
                    self.last_advance_mm
                } else {
                    cfg.step_mm
                };
                if let Some(edge) = self.edge_mm.take() {
                    self.last_offset_mm = edge;
                }
            }
        }
        if self.coast_mm > cfg.max_coast_mm {
            return TrackerStep {
                target: *from,
                state: TrackState::Lost,
            };
        }
        let state = if self.coast_mm > 0.0 {
            TrackState::Coasting {
                distance_mm: self.coast_mm,
            }
        } else {
            TrackState::Following
        };

        let (seg0, at) = self.project(from.position());
        let mut step = cfg.step_mm;
        let (mut out, asked) = self.aim(seg0, at, step, from);
        let max_turn = cfg.max_turn_per_step_deg.to_radians();
        if cfg.paced_turns {
            // The wrist turns at most `max_turn` a period: move on by the share of the step
            // it can keep up with, so the scan line never trails the crack's turn; and as
            // the crack drifts out toward the edge of the view (beyond a third of the way to
            // saturation), slower still — the heading then has the time to bring it back
            // before it is lost sideways.
            let turn = if asked.abs() > max_turn {
                max_turn / asked.abs()
            } else {
                1.0
            };
            let free = cfg.saturation_mm / 3.0;
            let drift = ((cfg.saturation_mm - self.last_offset_mm.abs())
                / (cfg.saturation_mm - free))
                .clamp(0.0, 1.0);
            // Coasting, no faster than `coast_step_mm` allows (not below the floor either).
            let coast = if self.coast_mm > 0.0 && cfg.coast_step_mm > 0.0 {
                (cfg.coast_step_mm / cfg.step_mm).min(1.0)
            } else {
                1.0
            };
            let f = turn.min(drift).min(coast).max(cfg.turn_slowdown);
            if f < 1.0 {
                step *= f;
                out = self.aim(seg0, at, step, from).0;
            }
        } else if wrap_rad(out.heading_rad - from.heading_rad).abs() > 0.5 * max_turn {
            // A sharp turn ahead: take it in shorter steps (the sensor's 33 Hz then samples
            // it more densely, and the scan line stays across the crack).
            step *= cfg.turn_slowdown;
            out = self.aim(seg0, at, step, from).0;
        }
        self.last_advance_mm = (out.position() - from.position()).norm();
        TrackerStep { target: out, state }
    }

    /// The target `step` along the path from `at` on `seg`, headed at the point a lookahead
    /// further on, with the turn limited relative to `from`; and the turn it asked for
    /// before the limit (rad).
    fn aim(&self, seg: usize, at: Point, step: f64, from: &Pose) -> (Pose, f64) {
        let cfg = self.cfg;
        let (seg, target) = self.walk(seg, at, step);
        let (_, look) = self.walk(seg, target, cfg.lookahead_mm);
        let d = look - target;
        let heading = if d.norm() > 1e-9 {
            libm::atan2(d.y, d.x)
        } else {
            from.heading_rad
        };
        let max_turn = cfg.max_turn_per_step_deg.to_radians();
        let asked = wrap_rad(heading - from.heading_rad);
        let turn = asked.clamp(-max_turn, max_turn);
        (
            Pose::new(target.x, target.y, wrap_rad(from.heading_rad + turn)),
            asked,
        )
    }

    fn update_extension(&mut self) {
        let Some(newest) = self.newest() else { return };
        // The newest points within fit_span_mm (at least two when there are two).
        let mut first = self.len - 1;
        while first > 0
            && ((newest - self.point(first - 1)).norm() <= self.cfg.fit_span_mm
                || self.len - first < 2)
        {
            first -= 1;
        }
        if let Some(d) = fit_direction((first..self.len).map(|k| self.point(k))) {
            self.extension_rad = d;
            // A kink: the newest segment leaves the fitted line; extend along it alone.
            if self.len >= 2 {
                let last = newest - self.point(self.len - 2);
                let seg = libm::atan2(last.y, last.x);
                if wrap_rad(seg - d).abs() > self.cfg.kink_deg.to_radians() {
                    self.extension_rad = seg;
                }
            }
            self.extension_dir = unit(self.extension_rad);
        }
    }

    /// Segment `k` runs from point k to k+1; segment `len − 1` is the extension ray from the
    /// newest point; with no points the path is the ray from `p` itself. Returns the segment
    /// and the closest point on it to `p`.
    fn project(&self, p: Point) -> (usize, Point) {
        if self.len == 0 {
            return (usize::MAX, p);
        }
        let mut start = self.len.saturating_sub(16);
        // The window reaches back to the tool: when the tool moves slowly (paced turns) the
        // points arrive densely and the newest 16 can all lie ahead of it; projected onto
        // the window's first point, the tool jumped to it whatever the step.
        while start > 0
            && start + 1 < self.len
            && (p - self.point(start)).dot(&(self.point(start + 1) - self.point(start))) < 0.0
        {
            start -= 1;
        }
        // Before the first point: the path starts at `p` itself, heading for point 0. Only
        // while the memory still starts where following began (the window holds its first
        // point): once it has wrapped, its oldest point is any point of the crack behind the
        // tool, and the direction of its oldest segment says nothing about where the tool is
        // (a rough crack's points step back now and then; a backward oldest segment sent the
        // tool back toward it at a crack's end — `rough` seed 174). The first direction is
        // taken over `fit_span_mm`, not one segment, for the same reason.
        if start == 0 {
            let p0 = self.point(0);
            let first_dir = (1..self.len)
                .map(|k| self.point(k) - p0)
                .find(|d| d.norm() >= self.cfg.fit_span_mm)
                .unwrap_or_else(|| {
                    if self.len > 1 {
                        self.point(self.len - 1) - p0
                    } else {
                        self.extension()
                    }
                });
            if (p - p0).dot(&first_dir) < 0.0 {
                return (usize::MAX - 1, p);
            }
        }
        self.nearest_of(p, start, self.near_segments(p, start))
    }

    /// The exact projection over the segments `start..len` in `mask` (bit k: segment k), in
    /// order — the nearest, later ones winning ties.
    fn nearest_of(&self, p: Point, start: usize, mask: u32) -> (usize, Point) {
        let mut best = (f64::INFINITY, 0usize, p);
        for k in start..self.len {
            if mask & (1 << k) == 0 {
                continue;
            }
            let a = self.point(k);
            let (q, on_ray) = if k + 1 < self.len {
                let b = self.point(k + 1);
                let ab = b - a;
                let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-12)).clamp(0.0, 1.0);
                (a + ab * t, false)
            } else {
                let e = self.extension();
                (a + e * (p - a).dot(&e).max(0.0), true)
            };
            let dist = (p - q).norm();
            // Prefer the later segment on ties, so progress never goes backward.
            if dist <= best.0 + 1e-9 || (on_ray && dist < best.0 + 1e-6) {
                best = (dist, k, q);
            }
        }
        (best.1, best.2)
    }

    /// The segments `start..len` that can be the nearest to `p`, as a mask for
    /// [`Self::nearest_of`]: those whose distance, taken in `f32` on the FPU, lies within
    /// [`NEAR_MARGIN_MM`] of the least. The exact pass in `f64` then looks at those alone,
    /// and finds what it finds over all of them: in `f32` a distance in the workspace is
    /// good to a few thousandths of a millimetre, so the nearest segment and every segment
    /// within the ties' 10⁻⁶ mm of it are in the mask, and a segment farther off can win no
    /// comparison against them, before or after (issue #15: the projection was a third of
    /// the supervisor's step on the Cortex-M4F, 16 segments of software `f64` a cycle).
    /// Coordinates beyond [`F32_TRUSTED_MM`](crate::geometry::F32_TRUSTED_MM) take every
    /// segment.
    fn near_segments(&self, p: Point, start: usize) -> u32 {
        let all = (start..self.len).fold(0u32, |m, k| m | 1 << k);
        if !f32_trusted(p) {
            return all;
        }
        let f = |v: Point| (v.x as f32, v.y as f32);
        let pf = f(p);
        let mut dist = [f32::INFINITY; CAPACITY];
        let mut least = f32::INFINITY;
        for k in start..self.len {
            let a = self.point(k);
            let af = f(a);
            let d = if k + 1 < self.len {
                let b = self.point(k + 1);
                if !f32_trusted(a) || !f32_trusted(b) {
                    return all;
                }
                let ab = (b.x as f32 - af.0, b.y as f32 - af.1);
                let l2 = (ab.0 * ab.0 + ab.1 * ab.1).max(1e-12);
                segment_distance_f32(pf, af, ab, l2, true, true)
            } else {
                // The extension ray from the newest point (a unit direction).
                if !f32_trusted(a) {
                    return all;
                }
                segment_distance_f32(pf, af, f(self.extension()), 1.0, true, false)
            };
            if !d.is_finite() {
                return all;
            }
            dist[k] = d;
            least = least.min(d);
        }
        let limit = least + NEAR_MARGIN_MM;
        (start..self.len).fold(0u32, |m, k| if dist[k] <= limit { m | 1 << k } else { m })
    }

    fn extension(&self) -> Point {
        self.extension_dir
    }

    /// Moves `dist` along the path from `at` on segment `seg`.
    fn walk(&self, mut seg: usize, mut at: Point, mut dist: f64) -> (usize, Point) {
        if seg == usize::MAX {
            return (seg, at + self.extension() * dist);
        }
        if seg == usize::MAX - 1 {
            // Not yet at the first sensed point: head straight for it.
            let to = self.point(0) - at;
            let l = to.norm();
            if dist <= l {
                return (seg, at + to * (dist / l.max(1e-12)));
            }
            dist -= l;
            at = self.point(0);
            seg = 0;
        }
        while seg + 1 < self.len {
            let b = self.point(seg + 1);
            let l = (b - at).norm();
            if dist <= l {
                return (seg, at + (b - at) * (dist / l.max(1e-12)));
            }
            dist -= l;
            at = b;
            seg += 1;
        }
        (seg, at + self.extension() * dist)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]
        /// The projection over the segments the `f32` pass keeps is the projection over all
        /// of them, to the bit (issue #15): on memories of random walks — wrapped, with
        /// repeated points (zero-length segments), steps down to 10⁻⁴ mm, anywhere in the
        /// workspace and beyond the coordinates `f32` is trusted at — and the tool anywhere
        /// near them, including on the bisector of two segments (a tie).
        #[test]
        fn the_f32_prefilter_keeps_the_nearest_segment(
            origin in (-1500.0f64..1500.0, -800.0f64..800.0),
            far in prop::bool::weighted(0.05),
            steps in prop::collection::vec((0.0f64..25.0, -1.2f64..1.2, prop::bool::weighted(0.1), prop::bool::weighted(0.1)), 1..48),
            heading in -3.2f64..3.2,
            tool in (-40.0f64..40.0, -40.0f64..40.0),
            pick in 0usize..48,
            tie in prop::bool::weighted(0.2),
        ) {
            let mut t = PathTracker::new(TrackerConfig::default(), &Pose::new(0.0, 0.0, heading));
            let mut at = Point::new(origin.0, origin.1) * if far { 5.0 } else { 1.0 };
            let mut dir = heading;
            for &(len, turn, repeat, tiny) in &steps {
                dir += turn * 0.5;
                let l = if repeat { 0.0 } else if tiny { 1e-4 } else { len };
                at += unit(dir) * l;
                t.push(at);
            }
            t.extension_rad = dir;
            t.extension_dir = unit(dir);
            let k = pick % t.len;
            let p = if tie && k + 2 < t.len {
                // Equidistant from segments k and k + 1 (on their corner's bisector).
                let (a, b, c) = (t.point(k), t.point(k + 1), t.point(k + 2));
                let (u, v) = ((a - b).normalize(), (c - b).normalize());
                let bis = u + v;
                if bis.norm() > 1e-6 { b + bis.normalize() * tool.0.abs() } else { b }
            } else {
                t.point(k) + Point::new(tool.0, tool.1)
            };
            for start in [0, t.len.saturating_sub(16), t.len - 1] {
                let all = (start..t.len).fold(0u32, |m, k| m | 1 << k);
                let (s_all, q_all) = t.nearest_of(p, start, all);
                let (s_near, q_near) = t.nearest_of(p, start, t.near_segments(p, start));
                prop_assert_eq!(s_all, s_near, "segment, start {}", start);
                prop_assert_eq!(q_all.x.to_bits(), q_near.x.to_bits());
                prop_assert_eq!(q_all.y.to_bits(), q_near.y.to_bits());
            }
        }
    }

    /// Offset of the crack polyline `crack` along the scan line of the sensor at `pose`.
    fn sense(crack: &[Point], pose: &Pose, lookahead: f64) -> Option<f64> {
        let s = pose.at(lookahead, 0.0);
        let n = pose.normal();
        let mut best: Option<f64> = None;
        for w in crack.windows(2) {
            let Some(u) = crate::geometry::line_crosses_segment(s, n, w[0], w[1]) else {
                continue;
            };
            if u.abs() < 37.5 && best.is_none_or(|o| u.abs() < o.abs()) {
                best = Some(u);
            }
        }
        best
    }

    fn distance_to(crack: &[Point], p: Point) -> f64 {
        crack
            .windows(2)
            .map(|w| {
                let ab = w[1] - w[0];
                let t = ((p - w[0]).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                (p - (w[0] + ab * t)).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn follow(crack: &[Point], start: Pose, steps: usize) -> (f64, Pose) {
        let cfg = TrackerConfig::default();
        let mut tr = PathTracker::new(cfg, &start);
        let mut pose = start;
        let mut worst = 0.0f64;
        for _ in 0..steps {
            let o = sense(crack, &pose, cfg.lookahead_mm);
            let s = tr.step(&pose, o, &pose);
            assert_ne!(s.state, TrackState::Lost);
            pose = s.target;
            worst = worst.max(distance_to(crack, pose.position()));
        }
        (worst, pose)
    }

    /// Paced turns (a streaming interface, issue #12): the heading turns no more than the
    /// wrist's 1.2° a period, the step shrinks while the crack turns faster (to no less
    /// than `turn_slowdown` of it), and the tool still gets round a 60° corner on the
    /// crack; a straight run keeps the whole step.
    #[test]
    fn paced_turns_keep_to_the_wrist_and_slow_the_step_in_a_turn() {
        let cfg = TrackerConfig {
            step_mm: 3.6,
            max_turn_per_step_deg: 1.2,
            paced_turns: true,
            turn_slowdown: 0.05,
            ..TrackerConfig::default()
        };
        let corner = Point::new(300.0, 0.0);
        let crack = [
            Point::new(0.0, 0.0),
            corner,
            corner + Point::new(60f64.to_radians().cos(), 60f64.to_radians().sin()) * 400.0,
        ];
        let mut tr = PathTracker::new(cfg, &Pose::new(0.0, 0.0, 0.0));
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        let (mut worst, mut shortest, mut straight_steps) = (0.0f64, f64::INFINITY, Vec::new());
        while pose.y_mm < 200.0 {
            let o = sense(&crack, &pose, cfg.lookahead_mm);
            let s = tr.step(&pose, o, &pose);
            assert_eq!(s.state, TrackState::Following, "{pose:?}");
            let turn = wrap_rad(s.target.heading_rad - pose.heading_rad).to_degrees();
            assert!(turn.abs() <= 1.2 + 1e-9, "turned {turn}° in a period");
            let step = (s.target.position() - pose.position()).norm();
            if pose.x_mm > 60.0 && pose.x_mm < 200.0 {
                straight_steps.push(step);
            }
            shortest = shortest.min(step);
            pose = s.target;
            worst = worst.max(distance_to(&crack, pose.position()));
        }
        assert!(
            straight_steps.iter().all(|&d| (d - 3.6).abs() < 0.05),
            "{straight_steps:?}"
        );
        assert!(
            shortest < 3.6 * 0.5 && shortest >= 3.6 * 0.05 - 1e-9,
            "{shortest}"
        );
        assert!(worst < 12.7, "{worst}");
    }

    /// Paced, a coast steps `coast_step_mm` (the sensor's evidence as dense in travel as at
    /// 300 mm/s) and counts what it commanded: a crack with a 20 mm gap is crossed at the
    /// coast's step, the whole step before and after it, and the tool never lost.
    #[test]
    fn a_paced_coast_steps_short_and_still_crosses_a_gap() {
        let cfg = TrackerConfig {
            step_mm: 3.6,
            max_turn_per_step_deg: 1.2,
            paced_turns: true,
            turn_slowdown: 0.2,
            coast_step_mm: 1.2,
            ..TrackerConfig::default()
        };
        let mut tr = PathTracker::new(cfg, &Pose::new(0.0, 0.0, 0.0));
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        let (mut coasting, mut following) = (Vec::new(), Vec::new());
        while pose.x_mm < 400.0 {
            // The crack along y = 3 with a gap over x in 250..270 (the scan line's x).
            let scan = pose.at(cfg.lookahead_mm, 0.0).x;
            let crack = [Point::new(-100.0, 3.0), Point::new(1000.0, 3.0)];
            let o =
                sense(&crack, &pose, cfg.lookahead_mm).filter(|_| !(250.0..270.0).contains(&scan));
            let s = tr.step(&pose, o, &pose);
            assert_ne!(s.state, TrackState::Lost, "{pose:?}");
            let step = (s.target.position() - pose.position()).norm();
            match s.state {
                TrackState::Coasting { .. } => coasting.push(step),
                _ if pose.x_mm > 60.0 => following.push(step),
                _ => {}
            }
            pose = s.target;
        }
        assert!(coasting.len() >= 10, "{coasting:?}");
        assert!(
            coasting.iter().all(|&d| (d - 1.2).abs() < 0.01),
            "{coasting:?}"
        );
        assert!(
            following.iter().all(|&d| (d - 3.6).abs() < 0.05),
            "{following:?}"
        );
    }

    /// A crack point that steps back (a rough crack's points do, now and then) does not
    /// send the tool back to it: `rough` seed 174 Mode 2, where the memory's oldest segment
    /// pointed backward and the tool turned round at the crack's end.
    #[test]
    fn a_point_that_steps_back_does_not_turn_the_tool_round() {
        let crack = [Point::new(0.0, 0.0), Point::new(2000.0, 0.0)];
        let mut t = PathTracker::new(TrackerConfig::default(), &Pose::new(0.0, 0.0, 0.0));
        // The first reading puts a point at x = 100, the second one at x = 97.
        let mut from = t
            .step(
                &Pose::new(50.0, 0.0, 0.0),
                Some(0.0),
                &Pose::new(50.0, 0.0, 0.0),
            )
            .target;
        from = t.step(&Pose::new(47.0, 0.0, 0.0), Some(0.0), &from).target;
        let mut furthest = from.x_mm;
        for _ in 0..60 {
            // The profile is taken where the tool is; the crack runs along y = 0.
            let s = t.step(&from, sense(&crack, &from, 50.0), &from);
            assert!(
                s.target.x_mm >= from.x_mm - 1e-9,
                "back from {from:?} to {:?} ({:?})",
                s.target,
                s.state
            );
            from = s.target;
            furthest = furthest.max(from.x_mm);
        }
        assert!(furthest > 700.0, "{furthest}");
    }

    #[test]
    fn follows_a_sixty_degree_turn() {
        let a = 60f64.to_radians();
        let crack = [
            Point::new(0.0, 0.0),
            Point::new(300.0, 0.0),
            Point::new(300.0 + 400.0 * a.cos(), 400.0 * a.sin()),
        ];
        let (worst, end) = follow(&crack, Pose::new(0.0, 0.0, 0.0), 40);
        assert!(worst < 4.0, "worst distance {worst}");
        assert!(
            end.y_mm > 100.0 && wrap_rad(end.heading_rad - a).abs() < 0.1,
            "{end:?}"
        );
    }

    #[test]
    fn converges_from_either_side() {
        let crack = [Point::new(-100.0, 0.0), Point::new(1000.0, 0.0)];
        for side in [-15.0, 15.0] {
            let (_, end) = follow(&crack, Pose::new(0.0, side, 0.0), 20);
            assert!(end.y_mm.abs() < 0.5, "from {side}: {end:?}");
        }
    }

    /// A crack lost right after a reading far to the right: the tracker holds position and
    /// turns right (clockwise) step by step, resumes when the crack reappears, and gives up
    /// after `recover_max_deg`.
    #[test]
    fn turns_toward_the_side_a_crack_was_lost_on() {
        let cfg = TrackerConfig::default();
        let mut tr = PathTracker::new(cfg, &Pose::new(0.0, 0.0, 0.0));
        let mut pose = Pose::new(0.0, 0.0, 0.0);
        for o in [0.0, 0.0, 0.0, -32.0] {
            pose = tr.step(&pose, Some(o), &pose).target;
        }
        let held = pose;
        let s = tr.step(&pose, None, &pose);
        assert!(
            matches!(s.state, TrackState::Turning { turned_deg } if (turned_deg + cfg.recover_turn_deg).abs() < 1e-9),
            "{:?}",
            s.state
        );
        assert_eq!((s.target.x_mm, s.target.y_mm), (held.x_mm, held.y_mm));
        assert!(
            (s.target.heading_rad - (held.heading_rad - cfg.recover_turn_deg.to_radians())).abs()
                < 1e-12
        );
        let s2 = tr.step(&s.target, Some(-5.0), &s.target);
        assert_eq!(s2.state, TrackState::Following);
        // Never found: Lost after recover_max_deg of turning.
        let mut p = s2.target;
        tr.step(&p, Some(-33.0), &p);
        let mut n = 0;
        loop {
            let s = tr.step(&p, None, &p);
            if s.state == TrackState::Lost {
                break;
            }
            p = s.target;
            n += 1;
            assert!(n < 20);
        }
        assert_eq!(n, (cfg.recover_max_deg / cfg.recover_turn_deg) as usize);
    }

    /// A saturated reading (the crack at the view's edge, not a crack point) is coasted
    /// through like an empty one, but it is the side a crack then lost went to (App. G's
    /// first search side); a crack point after it forgets it.
    #[test]
    fn a_saturated_reading_is_no_crack_point_but_the_side_the_crack_left_by() {
        let cfg = TrackerConfig::default();
        let follow = |edge: Option<f64>, then: usize| {
            let mut tr = PathTracker::new(cfg, &Pose::new(0.0, 0.0, 0.0));
            let mut pose = Pose::new(0.0, 0.0, 0.0);
            for o in [0.0, 0.0, 1.5] {
                pose = tr.step(&pose, Some(o), &pose).target;
            }
            if let Some(e) = edge {
                tr.saw_at_edge(e);
            }
            let s = tr.step(&pose, None, &pose);
            // More profiles without the crack: the coast goes on, the side stays.
            let mut p = s.target;
            for _ in 0..then {
                p = tr.step(&p, None, &p).target;
            }
            (s.state, tr.newest(), tr.last_offset_mm())
        };
        let (state, newest, side) = follow(Some(-37.3), 0);
        // Coasting, not turning in place (the crack is often back at the next profile).
        assert!(matches!(state, TrackState::Coasting { .. }), "{state:?}");
        assert_eq!(side, -37.3);
        assert_eq!(follow(Some(-37.3), 2).2, -37.3);
        // The crack point memory is the same as without the reading, whose side was the
        // last crack point's.
        assert_eq!(newest, follow(None, 0).1);
        assert_eq!(follow(None, 2).2, 1.5);
        // Garbage is not a side.
        assert_eq!(follow(Some(f64::NAN), 0).2, 1.5);
    }

    #[test]
    fn follows_a_seventy_five_degree_corner() {
        let a = (-75f64).to_radians();
        let crack = [
            Point::new(0.0, 0.0),
            Point::new(200.0, 0.0),
            Point::new(200.0 + 400.0 * a.cos(), 400.0 * a.sin()),
        ];
        let (worst, end) = follow(&crack, Pose::new(0.0, 0.0, 0.0), 38);
        assert!(
            worst < 6.0 && end.y_mm < -250.0,
            "worst {worst}, end {end:?}"
        );
    }

    #[test]
    fn coasts_over_a_gap_then_is_lost() {
        let cfg = TrackerConfig::default();
        let start = Pose::new(0.0, 0.0, 0.2);
        let mut tr = PathTracker::new(cfg, &start);
        let mut pose = start;
        for k in 0..5 {
            let s = tr.step(&pose, Some(0.0), &pose);
            pose = s.target;
            assert_eq!(s.state, TrackState::Following, "{k}");
        }
        let mut states = Vec::new();
        for _ in 0..6 {
            let s = tr.step(&pose, None, &pose);
            pose = s.target;
            states.push(s.state);
        }
        assert!(matches!(states[0], TrackState::Coasting { .. }));
        assert_eq!(*states.last().unwrap(), TrackState::Lost);
        assert!((pose.heading_rad - 0.2).abs() < 1e-9);
    }
}
