//! Following: Mode 2's path-memory tracker (§4.8.5), Modes 1 and 3 along the ICU's path
//! (§4.8.4, §4.8.6), the end of the crack (§4.8.8 (5)) and App. F's monotonic rule.

use super::*;

impl Supervisor {
    pub(super) fn start_following(&mut self, at: &Pose) {
        self.tracker.reset(at);
        self.furthest = None;
        self.last_crack = None;
        self.memory_len = 0;
        self.coast_mm = 0.0;
    }

    pub(super) fn follow(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        if self.past_end() {
            return self.follow_lss(c, offset);
        }
        match self.cfg.mode {
            Mode::Lss => self.follow_lss(c, offset),
            Mode::PathVerified | Mode::LssWithVssDirection => self.follow_path(c, offset),
        }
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

    /// Mode 2: the path-memory tracker.
    /// The way the job runs along the slide (world x, App. F): the sense in which the
    /// path's start (taught or planned) heads.
    pub(super) fn job_direction(&self) -> Point {
        let forward = libm::cos(self.path.start().heading_rad) >= 0.0;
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

    pub(super) fn follow_lss(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let mut s = self.tracker.step(&c.sensed_at, offset, &c.from);
        s.target = self.not_behind(s.target);
        // Held back for several cycles without turning: the tracker is misled; search.
        let progress = (s.target.position() - c.from.position()).dot(&self.job_direction());
        let turning = matches!(s.state, TrackState::Turning { .. });
        self.stalled = if progress < 0.1 * self.cfg.tracker.step_mm && !turning && !self.past_end()
        {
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
        let past_end = self.past_end();
        if (past_end && lost) || (!past_end && self.near_end(&c.from, &c.sensed_at, lost)) {
            return self.end_of_crack(c);
        }
        let detail = match s.state {
            TrackState::Following => Detail::Following,
            TrackState::Coasting { .. } => Detail::Coasting,
            TrackState::Turning { .. } => Detail::Turning,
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
    pub(super) fn follow_path(&mut self, c: &Cycle, offset: Option<f64>) -> Step {
        let cfg = self.cfg;
        let (here, seg) = self.path.locate_near(c.from.position(), self.hint_tool);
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
                // The crack ended under the scan line: finish at the last crack point seen
                // if it lies ahead (the lead sensor saw it before the tool got there).
                if let Some(p) = self.last_crack.take() {
                    if self.path.locate(p).arc_mm > here.arc_mm + 2.0 {
                        return Step {
                            detail: Detail::PastThePath,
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
                Detail::Coasting
            } else {
                Detail::Following
            },
        }
    }
}
