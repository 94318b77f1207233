//! Loss and search (App. G `search`, §4.8.7): the corner sweep from the last crack point
//! seen, then the lateral search at right angles to the crack, and what a found crack or an
//! empty search leads to.

use super::*;

impl Supervisor {
    pub(super) fn begin_search(&mut self, c: &Cycle, reason: Reason) -> Step {
        // The end of the coast's second stage continues the search the sweep began: the
        // lateral search, with no new count or `beg_srch`.
        if reason == Reason::CrackLost && core::mem::take(&mut self.coasting_on) {
            let mut s = self.lateral_search(c, c.from);
            s.transition = s.transition.or(Some(Transition {
                from: State::Following,
                to: State::Searching,
                reason,
            }));
            return s;
        }
        self.lost_events += 1;
        if self.cfg.mode == Mode::Lss && self.searches >= self.cfg.max_searches {
            return self.no_crack(c, Reason::SearchLimit);
        }
        self.searches += 1;
        let from = self.phase.state();
        // No crack at the start, but one seen on the way there: search first on its side
        // (§4.8.7's rule, the side the crack was last seen on; the lateral search's first
        // side is the sign of `last_offset_mm`, 0 — the left — when nothing was seen).
        if reason == Reason::NoCrackAtStart
            && let Some(p) = self.seen_on_approach
        {
            let (_, n) = c.from.frame();
            self.last_offset_mm = (p - c.from.position()).dot(&n);
        }
        // A crack lost while following: first the corner sweep from where it was last seen.
        let corner = match self.cfg.mode {
            Mode::Lss => self.tracker.newest(),
            _ => self.last_crack,
        };
        // Modes 1 and 3 also sweep when centring lost the crack: it was seen a moment ago
        // at the scan line, and a crack that turned or ended there is found or ruled out
        // at that corner.
        let sweeps = reason == Reason::CrackLost
            || (reason == Reason::CentringFailed && self.cfg.mode != Mode::Lss);
        let mut s = match corner.filter(|_| self.cfg.corner_sweep && sweeps) {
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
                    waited: 0,
                    candidate: None,
                    after_loss: reason == Reason::CrackLost,
                };
                self.phase = Phase::Searching(Hunt::Corner(sweep));
                Step {
                    detail: Detail::Searching,
                    ..Step::of(Command::Move(sweep.centre))
                }
            }
            None => self.lateral_search(c, c.from),
        };
        s.transition = Some(Transition {
            from,
            to: State::Searching,
            reason,
        });
        s.signal = s.signal.or(Some(Signal {
            kind: SignalKind::BeginSearch,
            at: c.from,
        }));
        s
    }

    /// App. G: right angles to the last crack direction, first on the side it was last seen
    /// (§4.8.7), from `origin`, where the robot came to rest.
    pub(super) fn lateral_search(&mut self, c: &Cycle, origin: Pose) -> Step {
        let mut search = Search::new(self.cfg.search, origin, self.last_offset_mm);
        let first = search.step(&origin, None);
        self.phase = Phase::Searching(Hunt::Lateral(search));
        self.search_outcome(c, first, None)
    }

    /// The next heading of the corner sweep, or the lateral search once both sides are done.
    pub(super) fn sweep_step(&mut self, c: &Cycle, mut w: Sweep) -> Step {
        let step = self.cfg.tracker.recover_turn_deg.to_radians();
        let most = self.cfg.tracker.recover_max_deg.to_radians();
        w.k += 1;
        w.waited = 0;
        if w.k as f64 * step > most + 1e-9 {
            if w.second {
                // Modes 1 and 3 near the path's end: the crack ended under the scan line
                // (§4.8.8 (5)) — the sweep at the last crack point seen found no turn. Its
                // end lies between that point and the scan line of the first profile
                // without it: finish there. The job used to search sideways and end in
                // `no_crack` 15–100 mm short of the end: the pending moves had carried the
                // scan line, 50 mm ahead of the tool, past it (`rough-voc` Mode 1, 30 of
                // 200 development seeds).
                if self.cfg.mode != Mode::Lss
                    && let Some(last) = self.last_crack
                    && self.near_end(&c.from, &c.sensed_at, true)
                {
                    // Along the crack's direction there, not the tool's (turned by the sweep).
                    let along = Pose::new(last.x, last.y, self.path.direction_at_x(last.x));
                    let end = follow::crack_end(last, self.first_empty_scan, &along);
                    return self.finish_at(c, last, end, Reason::CrackEnded);
                }
                // Modes 1 and 3 short of the end: walk on along the path as the coast did.
                // (Not after a centring that lost the crack: the tool has not followed
                // it there, and the path may lie beside it by the VSS's error — walking
                // it as following ran the tool up to 80 mm off, `rough-voc` Mode 3 on the
                // physical scan.)
                if self.cfg.mode != Mode::Lss && self.cfg.coast_after_sweep_mm > 0.0 && w.after_loss
                {
                    let t = self.coast_on_after_sweep();
                    self.coasting_on = true;
                    self.coast_mm =
                        (self.cfg.tracker.max_coast_mm - self.cfg.coast_after_sweep_mm).max(0.0);
                    return Step {
                        transition: Some(t),
                        detail: Detail::Coasting,
                        ..Step::of(Command::Wait)
                    };
                }
                // Mode 2: no turn at the corner; the crack may run on beyond a gap longer
                // than the coast — coast on along its line, then search sideways.
                if self.cfg.mode == Mode::Lss
                    && self.cfg.coast_after_sweep_mm > 0.0
                    && w.after_loss
                    && self.tracker.newest().is_some()
                {
                    let t = self.coast_on_after_sweep();
                    self.coasting_on = true;
                    self.tracker.coast_on(self.cfg.coast_after_sweep_mm);
                    let on = Pose::new(w.centre.x_mm, w.centre.y_mm, self.tracker.direction_rad());
                    let s = self.tracker.step(&on, None, &on);
                    return Step {
                        transition: Some(t),
                        detail: Detail::Coasting,
                        ..Step::of(Command::Move(s.target))
                    };
                }
                return self.lateral_search(c, w.resume);
            }
            w.second = true;
            w.side = -w.side;
            w.k = 1;
        }
        self.phase = Phase::Searching(Hunt::Corner(w));
        Step {
            detail: Detail::Searching,
            ..Step::of(Command::Move(w.pose(step)))
        }
    }

    /// Back to following for the coast's second stage: the same spell of following as the
    /// one that lost the crack, so its readings are judged by the plausibility gate against
    /// that crack's line (a fresh gate took the first reading on trust: a false crack 54 mm
    /// beside the end of a crack that ended, taken while the wrist swung back from the
    /// sweep).
    fn coast_on_after_sweep(&mut self) -> Transition {
        let gate = (self.gate, self.gate_candidate, self.gate_refused);
        let t = self.go(Phase::FOLLOWING, Reason::NoTurnAtCorner);
        (self.gate, self.gate_candidate, self.gate_refused) = gate;
        t
    }

    pub(super) fn searching(&mut self, c: &Cycle, hunt: Hunt, offset: Option<f64>) -> Step {
        match hunt {
            Hunt::Corner(w) => {
                // A crack running back against the way the tool came cannot be followed
                // (paths are monotonic, App. F): sweep on.
                let step = self.cfg.tracker.recover_turn_deg.to_radians();
                let look = self.cfg.tracker.lookahead_mm;
                let looked = w.looked(&c.sensed_at, step, look);
                let wait = |me: &mut Self, mut w: Sweep| {
                    w.waited += 1;
                    me.phase = Phase::Searching(Hunt::Corner(w));
                    Step {
                        detail: Detail::Searching,
                        ..Step::of(Command::Wait)
                    }
                };
                match offset {
                    Some(o) if c.sensed_at.tangent().dot(&self.job_direction()) > 0.1 => {
                        let seen = c.sensed_at.at(look, o);
                        // Seen again from this heading, where the first sighting's crack
                        // runs on: found.
                        let confirmed = w.candidate.is_some_and(|first| {
                            looked
                                && (seen - first).norm()
                                    <= self.cfg.plausible_jump_mm
                                        + self.cfg.plausible_slope * step * look
                        });
                        // At the sweep's first heading (on the way back to the corner too),
                        // on the crack's own line within the gate's jump of it: the crack
                        // running on past a gap, where the plausibility gate would have
                        // taken it while following.
                        let straight_on = w.candidate.is_none()
                            && w.k == 0
                            && !w.second
                            && crate::angle::wrap_rad(
                                c.sensed_at.heading_rad - w.centre.heading_rad,
                            )
                            .abs()
                                <= 0.5 * step
                            && o.abs() <= self.cfg.plausible_jump_mm;
                        if confirmed || straight_on {
                            let found = SearchStep::Found {
                                at: c.sensed_at,
                                offset_mm: o,
                            };
                            return self.search_outcome(c, found, Some(w));
                        }
                        match w.candidate {
                            // The profile of the first sighting's heading, or one on the
                            // way to the next: wait for a look from the next heading.
                            Some(_) if !looked && w.waited < SETTLE_CYCLES => wait(self, w),
                            // A first sighting (or one the last did not confirm): look
                            // again from the next heading.
                            _ => {
                                let mut w = w;
                                w.candidate = Some(seen);
                                self.sweep_step(c, w)
                            }
                        }
                    }
                    _ => {
                        // No crack, but was the scan line where this step puts it?
                        if !looked && w.waited < SETTLE_CYCLES {
                            return wait(self, w);
                        }
                        let mut w = w;
                        w.candidate = None;
                        self.sweep_step(c, w)
                    }
                }
            }
            Hunt::Lateral(mut search) => {
                let s = search.step(&c.sensed_at, offset);
                self.phase = Phase::Searching(Hunt::Lateral(search));
                self.search_outcome(c, s, None)
            }
        }
    }

    /// What a search step means; `by_sweep` is the corner sweep that found the crack.
    pub(super) fn search_outcome(
        &mut self,
        c: &Cycle,
        s: SearchStep,
        by_sweep: Option<Sweep>,
    ) -> Step {
        match s {
            SearchStep::Move(p) => Step {
                detail: Detail::Searching,
                ..Step::of(Command::Move(p))
            },
            SearchStep::NotFound => self.no_crack(c, Reason::SearchedBothSides),
            SearchStep::Found { at, offset_mm } => {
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
                    let t = self.go(Phase::FOLLOWING, Reason::Found);
                    let target = if let Some(w) = by_sweep {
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
                        detail: Detail::Following,
                    }
                } else {
                    let cyc = Cycle {
                        sensed_at: at,
                        ..*c
                    };
                    // Mode 3 found by the corner sweep (seen from two headings, or straight
                    // on): follow from here, on the path corrected at the crack point and
                    // led in from the tool — its position loop closes on the LSS, so the
                    // stop to centre and look again at rest buys it nothing the sweep's
                    // second look has not. Mode 1 walks the corrected path open loop and
                    // centres first (without it: held out 199 → 198, worst 61 → 100 mm).
                    if by_sweep.is_some() && self.cfg.mode == Mode::LssWithVssDirection {
                        let crack = at.at(self.cfg.tracker.lookahead_mm, offset_mm);
                        if let Some(s) = self.follow_on_from(&cyc, crack, offset_mm, Reason::Found)
                        {
                            return s;
                        }
                    }
                    self.begin_centring(&cyc, offset_mm, Reason::Found)
                }
            }
        }
    }

    pub(super) fn no_crack(&mut self, c: &Cycle, reason: Reason) -> Step {
        // Modes 1 and 3: the ICU decides what comes next (§4.8.8 (3)); Mode 2 ends.
        let (to, command) = if self.cfg.mode == Mode::Lss {
            (Phase::Ended(End::NoCrack), Command::Hold)
        } else {
            (Phase::AwaitingUpdate { report: None }, Command::Wait)
        };
        let t = self.go(to, reason);
        Step {
            command,
            signal: Some(Signal {
                kind: SignalKind::NoCrack,
                at: c.pose,
            }),
            transition: Some(t),
            detail: Detail::None,
        }
    }
}
