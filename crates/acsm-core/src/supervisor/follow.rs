//! Following: Mode 2's path-memory tracker (§4.8.5), Modes 1 and 3 along the ICU's path
//! (§4.8.4, §4.8.6), the end of the crack (§4.8.8 (5)) and App. F's monotonic rule.

use super::*;

/// What the plausibility gate makes of a reading.
enum Gate {
    /// Use it (a crack point, or no crack).
    Take(Option<f64>),
    /// Not yet: issue nothing this cycle.
    Wait,
    /// Turned away too often in a row: no crack.
    Lost,
}

impl Supervisor {
    pub(super) fn start_following(&mut self, at: &Pose) {
        self.tracker.reset(at);
        self.furthest = None;
        self.last_crack = None;
        self.first_empty_scan = None;
        self.memory_len = 0;
        self.coast_mm = 0.0;
        self.gate = None;
        self.gate_candidate = None;
        self.gate_refused = 0;
        self.stall_mark = None;
    }

    pub(super) fn follow(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let (offset, turned_away) = match self.plausible(c, offset) {
            Gate::Take(o) => (o, false),
            Gate::Lost => (None, true),
            Gate::Wait => {
                return Step {
                    detail: Detail::Implausible,
                    ..Step::of(Command::Wait)
                };
            }
        };
        let mut s = if self.past_end() {
            self.follow_lss(c, offset)
        } else {
            match self.cfg.mode {
                Mode::Lss => self.follow_lss(c, offset),
                Mode::PathVerified | Mode::LssWithVssDirection => self.follow_path(c, offset),
            }
        };
        if turned_away && s.transition.is_none() {
            s.detail = Detail::Implausible;
        }
        s
    }

    /// The plausibility gate ([`SupervisorConfig::plausible_jump_mm`]).
    ///
    /// A crack point is taken if it lies within `plausible_jump_mm + plausible_slope ×
    /// travel` of the line the crack ran along (travel: how far the scan line moved since
    /// the last reading taken) — as far as the sharpest turn let through can move it. One
    /// farther is where the crack cannot be: the supervisor waits (the moves already issued
    /// go on) and takes it only if the next reading confirms it (lies within the same bound
    /// of it); three in a row turned away are no crack, and the tracker's gap and search
    /// logic takes over. A turn within the bound costs nothing: a reading's latency at a
    /// sharp turn lets the crack leave the field of view (tried: a median max offset of 28
    /// mm instead of 5 on `rough`, seeds 1–100).
    fn plausible(&mut self, c: &Cycle, offset: Option<f64>) -> Gate {
        let Some(o) = offset else {
            self.gate_refused = 0;
            return Gate::Take(None);
        };
        let ahead = self.cfg.tracker.lookahead_mm;
        let (t, n) = self.frame_at(&c.sensed_at);
        let here = GateRef {
            crack: c.sensed_at.at_in(t, n, ahead, o),
            scan: c.sensed_at.at_in(t, n, ahead, 0.0),
            // Until the crack has run a millimetre, it runs the way the tool heads.
            along: t,
        };
        let Some(g) = self.gate else {
            self.gate = Some(here);
            return Gate::Take(Some(o));
        };
        let (floor, slope) = (self.cfg.plausible_jump_mm, self.cfg.plausible_slope);
        // How far (signed: + left) `p` lies off the line the crack ran along through `g`.
        let off = |p: &GateRef| {
            let v = p.crack - g.crack;
            g.along.x * v.y - g.along.y * v.x
        };
        let taken = |r: &GateRef, p: &GateRef| {
            let v = p.crack - r.crack;
            GateRef {
                along: if v.norm() > 1.0 {
                    v / v.norm()
                } else {
                    r.along
                },
                ..*p
            }
        };
        let d = off(&here);
        // Travel along the crack's line, not the scan line's whole path: a corner sweep
        // swings the scan line 100 mm round the corner without taking it a millimetre
        // further along the crack.
        let turn = floor + slope * (here.scan - g.scan).dot(&g.along).abs();
        let candidate = self.gate_candidate.take();
        if d.abs() <= turn {
            self.gate = Some(taken(&g, &here));
            self.gate_refused = 0;
            return Gate::Take(Some(o));
        }
        // Confirmed: the reading before was as far off the same way, within the jump of
        // this one (a crack where no turn could put it, but there twice: a branch taken,
        // a crack offset across a joint).
        if let Some(k) = candidate.filter(|k| {
            (k.crack - here.crack).norm() <= floor + slope * (here.scan - k.scan).norm()
        }) {
            self.gate = Some(taken(&k, &here));
            self.gate_refused = 0;
            return Gate::Take(Some(o));
        }
        self.gate_candidate = Some(here);
        self.implausible += 1;
        self.gate_refused += 1;
        if self.gate_refused >= 3 {
            self.gate_refused = 0;
            return Gate::Lost;
        }
        Gate::Wait
    }

    /// The end of a known path: the last point commanded, or the crack running out under the
    /// scan line within a lookahead and a coast of it.
    pub(super) fn near_end(&self, from: &Pose, sensed_at: &Pose, lost: bool) -> bool {
        if self.path.len() < 2 {
            return false;
        }
        let end = self.path.end();
        (from.position() - end).norm() < self.cfg.end_tolerance_mm
            || (lost
                && (sensed_at.position() - end).norm()
                    < self.cfg.tracker.lookahead_mm + self.cfg.tracker.max_coast_mm)
    }

    pub(super) fn end_of_crack(&mut self, c: &Cycle) -> Step {
        let t = self.go(Phase::Ended(End::EndOfCrack), Reason::EndOfPath);
        Step {
            command: Command::Hold,
            signal: Some(Signal {
                kind: SignalKind::EndCrack,
                at: c.pose,
            }),
            transition: Some(t),
            detail: Detail::None,
        }
    }

    /// Modes 1 and 3: the crack ended under the scan line; finish at its end. That lies
    /// between the last crack point seen and the scan line of the first profile without
    /// it (33 Hz at 350 mm/s: 10 mm apart); `offset`, this cycle's reading, may be that
    /// first profile (the path's end is checked before the reading is). Ahead of the tool
    /// along its heading, not along the path: past the path's end (a VOC error along the
    /// crack puts it short) every point projects onto that end, and the tool stopped
    /// there, 15–20 mm short of the crack's.
    pub(super) fn finish_in_view(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let empty = self.first_empty_scan.take().or_else(|| {
            offset
                .is_none()
                .then(|| c.sensed_at.at(self.cfg.tracker.lookahead_mm, 0.0))
        });
        match self.last_crack.take() {
            Some(last) => {
                let end = crack_end(last, empty, &c.from);
                self.finish_at(c, last, end, Reason::EndOfPath)
            }
            None => self.end_of_crack(c),
        }
    }

    /// The job's last moves: onto `last`, the last crack point the LSS saw, if it lies
    /// ahead of the tool (after a corner sweep the tool stands on it), then on along the
    /// path's direction to `end` if that lies beyond it; then `end_crack`.
    pub(super) fn finish_at(&mut self, c: &Cycle, last: Point, end: Point, reason: Reason) -> Step {
        let heading = self.path.direction_at_x(last.x);
        let along = Pose::new(last.x, last.y, heading).tangent();
        let ahead = |p: Point| (p - c.from.position()).dot(&c.from.tangent()) > 2.0;
        let to_end = ((end - last).dot(&along) > 2.0 && ahead(end))
            .then(|| Pose::new(end.x, end.y, heading));
        let (first, then) = if ahead(last) {
            (Some(Pose::new(last.x, last.y, heading)), to_end)
        } else {
            (to_end, None)
        };
        let Some(first) = first else {
            return self.end_of_crack(c);
        };
        let tr = self.go(Phase::Finishing { then }, reason);
        Step {
            transition: (tr.from != tr.to).then_some(tr),
            detail: Detail::PastThePath,
            ..Step::of(Command::Move(first))
        }
    }

    /// The way the job runs along the slide (world x, App. F): the sense in which the
    /// path's start (taught or planned) heads.
    pub(super) fn job_direction(&self) -> Point {
        // cos φ ≥ 0 for the wrapped heading, without the cosine (a software f64 call on the
        // Cortex-M4F, several a cycle: issue #15).
        let forward = self.path.start().heading_rad.abs() <= core::f64::consts::FRAC_PI_2;
        Point::new(if forward { 1.0 } else { -1.0 }, 0.0)
    }

    /// A following target never more than a step behind the farthest one along the job's
    /// direction: a crack monotonic in x is followed forward (App. F), so targets going back
    /// are the tracker misled (by a stain, say), and steps back, each within the slide's
    /// tolerance, would add up. A little back is allowed: a sharp turn's targets may dip.
    pub(super) fn not_behind(&mut self, target: Pose) -> Pose {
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

    /// Mode 2: the path-memory tracker.
    pub(super) fn follow_lss(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        if self.past_end() {
            // Where the crack was last seen and the scan line of the first profile without
            // it: its end lies between (see `finish_at_crack_end`).
            let look = self.cfg.tracker.lookahead_mm;
            match offset.filter(|o| o.abs() < self.cfg.tracker.saturation_mm) {
                Some(o) => {
                    let (t, n) = self.frame_at(&c.sensed_at);
                    self.last_crack = Some(c.sensed_at.at_in(t, n, look, o));
                    self.first_empty_scan = None;
                }
                None if self.last_crack.is_some() && self.first_empty_scan.is_none() => {
                    self.first_empty_scan = Some(c.sensed_at.at(look, 0.0));
                }
                None => {}
            }
        }
        if offset.is_some() {
            self.coasting_on = false;
        }
        let frame = offset.map(|_| self.frame_at(&c.sensed_at));
        let mut s = self.tracker.step_in(&c.sensed_at, frame, offset, &c.from);
        s.target = self.not_behind(s.target);
        // Held back for several cycles without turning: the tracker is misled; search.
        // Progress is net, from where the tool last got on: targets that go to and fro
        // between two points (a tracker caught in a limit cycle) make none, and a move
        // forward followed by one back must not reset the count.
        let along = s.target.position().dot(&self.job_direction());
        let mark = *self
            .stall_mark
            .get_or_insert(c.from.position().dot(&self.job_direction()));
        let turning = matches!(s.state, TrackState::Turning { .. });
        if along - mark >= 0.1 * self.cfg.tracker.step_mm || turning || self.past_end() {
            self.stalled = 0;
            self.stall_mark = Some(along.max(mark));
        } else {
            self.stalled += 1;
        }
        if self.stalled >= STALL_CYCLES {
            self.stalled = 0;
            self.last_offset_mm = self.tracker.last_offset_mm();
            return self.begin_search(c, Reason::CrackLost);
        }
        let lost = s.state == TrackState::Lost;
        let past_end = self.past_end();
        if past_end && lost && self.cfg.finish_at_crack_end {
            // Past the path's end the LSS alone shows where the crack ends.
            if let Some(end) = self.lss_crack_end(c.from.position(), &c.from) {
                return self.finish_lss(end, Reason::CrackEnded);
            }
        }
        if (past_end && lost) || (!past_end && self.near_end(&c.from, &c.sensed_at, lost)) {
            return self.end_of_crack(c);
        }
        let detail = match s.state {
            TrackState::Following => Detail::Following,
            TrackState::Coasting { .. } => Detail::Coasting,
            TrackState::Turning { .. } => Detail::Turning,
            TrackState::Lost => {
                // The coast after a sweep starts from rest: its setpoints run ahead of the
                // tool, so the scan line has not yet looked where they lead. Let the tool
                // get there first (a bounded wait).
                if self.coasting_on
                    && self.settle < SETTLE_CYCLES
                    && (c.pose.position() - c.from.position()).norm() > self.cfg.tracker.step_mm
                {
                    self.settle += 1;
                    return Step {
                        detail: Detail::Coasting,
                        ..Step::of(Command::Wait)
                    };
                }
                self.settle = 0;
                self.last_offset_mm = self.tracker.last_offset_mm();
                return self.begin_search(c, Reason::CrackLost);
            }
        };
        Step {
            detail,
            ..Step::of(Command::Move(s.target))
        }
    }

    /// Following with the LSS alone: where the crack ended, if that lies ahead of `from` —
    /// halfway from the last crack point seen to the scan line of the first profile without
    /// it, measured along `sensing`'s heading (the scan lines lie across it), headed the way
    /// the crack ran.
    pub(super) fn lss_crack_end(&self, from: Point, sensing: &Pose) -> Option<Pose> {
        let last = self.last_crack?;
        let end = crack_end(last, self.first_empty_scan, sensing);
        let heading = self.tracker.direction_rad();
        ((end - from).dot(&self.job_direction()) > 2.0).then(|| Pose::new(end.x, end.y, heading))
    }

    /// The move to the crack's end `end`, then the end of the job.
    pub(super) fn finish_lss(&mut self, end: Pose, reason: Reason) -> Step {
        let t = self.go(Phase::Finishing { then: None }, reason);
        Step {
            transition: Some(t),
            detail: Detail::PastThePath,
            ..Step::of(Command::Move(end))
        }
    }

    /// Modes 1 and 3: walk the path; Mode 3 shifts it by the deviation the LSS measured.
    pub(super) fn follow_path(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let cfg = self.cfg;
        let (mut here, seg) = self.path.locate_near(c.from.position(), self.hint_tool);
        self.hint_tool = seg;
        // §4.8.8 (5): the last point of the path reached (it was the last target).
        if here.arc_mm >= self.path.length_mm() - 0.5 {
            if cfg.follow_past_path_end {
                if offset.is_some() {
                    if let Phase::Following { past_end, .. } = &mut self.phase {
                        *past_end = true;
                    }
                    self.tracker.reset(&c.from);
                    let mut s = self.follow_lss(c, offset);
                    s.detail = Detail::PastThePath;
                    return s;
                }
                // The crack ended under the scan line (the lead sensor saw its end before
                // the tool got there): finish at it.
                return self.finish_in_view(c, offset);
            }
            return self.end_of_crack(c);
        }
        let mut signal = None;
        match offset {
            Some(o) => {
                self.coast_mm = 0.0;
                self.coasting_on = false;
                self.last_offset_mm = o;
                let crack = c.sensed_at.at(cfg.tracker.lookahead_mm, o);
                self.last_crack = Some(crack);
                self.first_empty_scan = None;
                let (at, seg) = self.path.locate_near(crack, self.hint_crack);
                self.hint_crack = seg;
                if cfg.mode == Mode::PathVerified {
                    if at.lateral_mm.abs() > cfg.max_offset_mm {
                        // Following on (issue #12): the correction the ICU will make, made
                        // here at once and reported (`correct_path`); App. G stops, centres
                        // and waits 1–2 s for the ICU's.
                        let Some(report) = self.correct_path(c, crack) else {
                            return self.begin_centring(c, o, Reason::OffsetTooLarge);
                        };
                        here = self.path.locate(c.from.position());
                        signal = Some(report);
                    }
                } else {
                    self.remember(at.arc_mm, at.lateral_mm, crack);
                    if let Phase::Following { reported, .. } = &mut self.phase {
                        if at.lateral_mm.abs() > cfg.max_offset_mm {
                            if !*reported {
                                *reported = true;
                                signal = Some(Signal {
                                    kind: SignalKind::CrackPosition,
                                    at: Pose::new(crack.x, crack.y, c.sensed_at.heading_rad),
                                });
                            }
                        } else {
                            *reported = false;
                        }
                    }
                }
            }
            None => {
                if self.last_crack.is_some() && self.first_empty_scan.is_none() {
                    self.first_empty_scan = Some(c.sensed_at.at(cfg.tracker.lookahead_mm, 0.0));
                }
                self.coast_mm += cfg.tracker.step_mm;
                // Within a lookahead and a coast of the path's end the walk goes on to it:
                // there the path is what knows where the crack ends (the VSS saw it), and
                // a crack that turned out of view near its end is not seen again from the
                // corner — the scan line sweeps a circle a lookahead round it, and the
                // rest lies inside.
                let left = self.path.length_mm() - here.arc_mm;
                let reach = cfg.tracker.max_coast_mm + cfg.coast_after_sweep_mm;
                let near_the_end = left <= cfg.tracker.lookahead_mm + reach;
                if self.coast_mm > cfg.tracker.max_coast_mm && !near_the_end {
                    // The scan line past the path's end: the crack ended under it. Short of
                    // it, the corner sweep tells a turn from an end (and finishes if nothing
                    // turns near the end).
                    let scan = c.sensed_at.at(cfg.tracker.lookahead_mm, 0.0);
                    if self.near_end(&c.from, &c.sensed_at, true)
                        && self.path.locate(scan).arc_mm >= self.path.length_mm()
                    {
                        return self.finish_in_view(c, None);
                    }
                    return self.begin_search(c, Reason::CrackLost);
                }
            }
        }
        // On from the last target's own arc, not from where the last target projects back
        // onto the path: far off a path's bend (a deviation wider than the bend's radius)
        // that projection falls behind the arc the target was placed at, and the next target
        // went back to the same place — `rough-voc` seed 299 in Mode 3 stood still 1 180
        // moves until the run timed out.
        let from_arc = match self.target_arc {
            Some((a, len))
                if len == self.path.length_mm()
                    && a > here.arc_mm + 0.5 * cfg.tracker.step_mm
                    && a <= here.arc_mm + 3.0 * cfg.tracker.step_mm =>
            {
                a
            }
            _ => here.arc_mm,
        };
        let arc = (from_arc + cfg.tracker.step_mm).min(self.path.length_mm());
        self.target_arc = Some((arc, self.path.length_mm()));
        let on_path = self.path.at_arc(arc);
        let target = if cfg.mode == Mode::PathVerified {
            let h = self.heading_at_x(on_path.x_mm);
            Pose::new(on_path.x_mm, on_path.y_mm, h)
        } else {
            let e = self.deviation_at(arc);
            let p = on_path.position() + on_path.normal() * e;
            let h = crate::angle::wrap_rad(self.heading_at_x(p.x) + self.lean_at(arc, e));
            Pose::new(p.x, p.y, h)
        };
        Step {
            command: Command::Move(target),
            signal,
            transition: None,
            detail: if self.coast_mm > 0.0 {
                Detail::Coasting
            } else {
                Detail::Following
            },
        }
    }
}

/// Where a crack ends that the LSS last saw at `last` and no longer saw with the scan line
/// at `empty` (if a profile without it was taken): halfway between the two along `along`'s
/// heading, on the crack's line (not halfway to the scan line's centre, which lies off the
/// crack by the offset, up to the view's half width: the tool finished 9–12 mm beside the
/// crack's end).
pub(super) fn crack_end(last: Point, empty: Option<Point>, along: &Pose) -> Point {
    let Some(empty) = empty else { return last };
    let t = along.tangent();
    last + t * (0.5 * (empty - last).dot(&t)).max(0.0)
}
