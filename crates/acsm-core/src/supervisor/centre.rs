//! App. G `center`: move along the normal by the gain times the offset until the crack is
//! within tolerance, then report its position and wait for a corrected path.

use super::*;

impl Supervisor {
    /// App. G `center`: move along the normal by the gain times the offset; the lead sensor
    /// makes one step nearly enough.
    pub(super) fn begin_centring(&mut self, c: &Cycle, offset_mm: f64, reason: Reason) -> Step {
        self.centrings += 1;
        let from = self.phase.state();
        let mut s = self.centre_move(c, 0, 0, offset_mm);
        let t = Transition {
            from,
            to: State::Centring,
            reason,
        };
        s.transition = Some(t);
        s.signal = Some(Signal {
            kind: SignalKind::BeginCentre,
            at: c.from,
        });
        s
    }

    /// Following on (Modes 1 and 3, `follow_on_correction`): the path corrected at `crack`
    /// and led in from the tool, and the `crack_pos` report to send; `None` (the path as it
    /// was) when not following on or where that path cannot be made.
    pub(super) fn correct_path(&mut self, c: &Cycle, crack: Point) -> Option<Signal> {
        if self.cfg.mode == Mode::Lss || !self.cfg.follow_on_correction {
            return None;
        }
        self.path = self
            .path
            .corrected_at(crack)
            .and_then(|p| p.led_in_from(&c.from))
            .ok()?;
        self.hint_tool = 0;
        self.hint_crack = 0;
        Some(Signal {
            kind: SignalKind::CrackPosition,
            at: Pose::new(crack.x, crack.y, c.sensed_at.heading_rad),
        })
    }

    /// Following on (Modes 1 and 3) from the crack point `crack`, seen at offset `offset_mm`
    /// in `c`'s profile: the path corrected there and led in from the tool ([`Self::correct_path`]),
    /// the `crack_pos` report sent, following from this cycle. `None` when not following on.
    pub(super) fn follow_on_from(
        &mut self,
        c: &Cycle,
        crack: Point,
        offset_mm: f64,
        reason: Reason,
    ) -> Option<Step> {
        let report = self.correct_path(c, crack)?;
        let t = self.go(Phase::FOLLOWING, reason);
        self.start_following(&c.from);
        let mut s = self.follow(c, Some(offset_mm));
        s.transition = s.transition.or(Some(t));
        s.signal = s.signal.or(Some(report));
        Some(s)
    }

    /// The next centring move, after `steps` of them and `misses` readings without a crack.
    pub(super) fn centre_move(
        &mut self,
        c: &Cycle,
        steps: u32,
        misses: u32,
        offset_mm: f64,
    ) -> Step {
        let crack = c.sensed_at.at(self.cfg.tracker.lookahead_mm, offset_mm);
        self.phase = Phase::Centring {
            crack,
            steps: steps + 1,
            misses,
        };
        // The newest crack point seen (where the job finishes if the crack ends here).
        self.last_crack = Some(crack);
        self.first_empty_scan = None;
        // Onto the crack point seen, across the heading of the last target (where the
        // move starts): the offset itself is across the scan line of the pose the profile
        // was taken at. A search that finds the crack on the move has sent the robot on a
        // step since (`rough-voc` Mode 3 seed 1: 10 mm on, so centring by the offset from
        // the target overshot by 10 mm and took a second move); while following, the
        // profile's pose lags the target along the crack, and the point seen lies across
        // the target's scan line as across its own. At rest on the target the two are one.
        let from = c.from;
        let (t, n) = from.frame();
        let scan = from.at_in(t, n, self.cfg.tracker.lookahead_mm, 0.0);
        let lateral_mm = (crack - scan).dot(&n);
        let p = from.position() + n * (self.cfg.centre_gain * lateral_mm);
        Step {
            detail: Detail::Centring,
            ..Step::of(Command::Move(Pose::new(p.x, p.y, from.heading_rad)))
        }
    }

    pub(super) fn centring(
        &mut self,
        c: &Cycle,
        steps: u32,
        misses: u32,
        offset: Option<f64>,
    ) -> Step {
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
                // Modes 1 and 3 following on (issue #12; App. G waits for the ICU's path,
                // 1–2 s at 4800 baud): the supervisor makes the ICU's correction itself,
                // led in from the tool, which stands at rest on the crack with the crack
                // point straight ahead at the scan line — so it follows from here, with no
                // move to a start and no second look.
                if let Some(s) = self.follow_on_from(c, crack, o, Reason::Centred) {
                    return s;
                }
                let signal = Some(Signal {
                    kind: SignalKind::CrackPosition,
                    at: Pose::new(crack.x, crack.y, c.sensed_at.heading_rad),
                });
                let t = self.go(
                    Phase::AwaitingUpdate {
                        report: Some(crack),
                    },
                    Reason::Centred,
                );
                Step {
                    command: Command::Wait,
                    signal,
                    transition: Some(t),
                    detail: Detail::None,
                }
            }
            Some(o) if steps < self.cfg.centre_max_steps => self.centre_move(c, steps, misses, o),
            Some(_) => self.no_crack(c, Reason::CentringFailed),
            None => {
                let misses = misses + 1;
                if let Phase::Centring { misses: m, .. } = &mut self.phase {
                    *m = misses;
                }
                if misses >= self.cfg.verify_readings {
                    let scan = c.sensed_at.at(self.cfg.tracker.lookahead_mm, 0.0);
                    let empty = *self.first_empty_scan.get_or_insert(scan);
                    // The path's end within a lookahead of the tool: the scan line is past
                    // it, and the pending moves carried it past the crack's end (§4.8.8
                    // (5)). Finish there; elsewhere the corner sweep tells a turn, a gap
                    // and an end apart.
                    if let Some(last) = self.last_crack
                        && (c.from.position() - self.path.end()).norm()
                            < self.cfg.tracker.lookahead_mm
                    {
                        let end = follow::crack_end(last, Some(empty), &c.from);
                        return self.finish_at(c, last, end, Reason::CrackEnded);
                    }
                    self.begin_search(c, Reason::CentringFailed)
                } else {
                    Step::of(Command::Wait)
                }
            }
        }
    }
}
