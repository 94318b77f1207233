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

    /// The next centring move, after `steps` of them and `misses` readings without a crack.
    pub(super) fn centre_move(
        &mut self,
        c: &Cycle,
        steps: u32,
        misses: u32,
        offset_mm: f64,
    ) -> Step {
        self.phase = Phase::Centring {
            crack: c.sensed_at.at(self.cfg.tracker.lookahead_mm, offset_mm),
            steps: steps + 1,
            misses,
        };
        let from = c.from;
        let p = from.position() + from.normal() * (self.cfg.centre_gain * offset_mm);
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
                let signal = Some(Signal {
                    kind: SignalKind::CrackPosition,
                    at: Pose::new(crack.x, crack.y, c.sensed_at.heading_rad),
                });
                // Mode 3 takes its position from the LSS: it makes the ICU's correction
                // itself and follows on while the corrected path comes down the line
                // (issue #12; App. G waits for it, 1–2 s at 4800 baud).
                if self.cfg.mode == Mode::LssWithVssDirection && self.cfg.follow_on_correction {
                    if let Ok(p) = self.path.corrected_at(crack) {
                        self.path = p;
                        let t = self.go(Phase::ToStart { start: None }, Reason::Centred);
                        return Step {
                            command: Command::Wait,
                            signal,
                            transition: Some(t),
                            detail: Detail::None,
                        };
                    }
                }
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
                    self.begin_search(c, Reason::CentringFailed)
                } else {
                    Step::of(Command::Wait)
                }
            }
        }
    }
}
