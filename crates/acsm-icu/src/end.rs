//! The ICU end of the link (§4.8.4, §4.8.8), sans-IO: it holds the plan, answers the RPS's
//! status messages and corrects the path when the RPS reports where it found the crack —
//! the path is shifted across itself by the reported point's deviation, and the rest of it
//! from that point on is sent again; after `no_crack` it tries the path further on.
//! Status messages come in as the wire's [`StatusKind`]: the ICU speaks the link, not the
//! controller's types.

use crate::planner::{Plan, PlannerConfig};
use acsm_core::bezier::TangentMethod;
use acsm_core::geometry::{Point, Pose};
use acsm_core::path::{CAPACITY, PlannedPath, Waypoint};
use acsm_karel::icu::StatusKind;

/// What the ICU does about a status message.
#[derive(Clone, Debug, PartialEq)]
pub enum IcuAction {
    /// Nothing to send.
    None,
    /// A corrected path from the reported crack position on.
    SendPath(Vec<Waypoint>),
    /// The job for this crack is over.
    Finish(StatusKind),
}

/// The ICU end: the plan, the correction so far, and the answers to the RPS.
#[derive(Clone, Debug)]
pub struct Icu {
    pub plan: Plan,
    pub shift: Point,
    pub spacing_mm: f64,
    pub method: TangentMethod,
    pub corrections: u32,
    /// After `no_crack`, the path is tried again this far on (mm), at most `max_skips` times.
    pub skip_mm: f64,
    pub max_skips: u32,
    pub skips: u32,
}

impl Icu {
    pub fn new(plan: Plan, cfg: &PlannerConfig) -> Self {
        Self {
            plan,
            shift: Point::zeros(),
            spacing_mm: cfg.spacing_mm,
            method: cfg.tangent.method(),
            corrections: 0,
            skip_mm: cfg.skip_mm,
            max_skips: cfg.max_skips,
            skips: 0,
        }
    }

    /// The first download: the whole path.
    pub fn initial_path(&self) -> Vec<Waypoint> {
        self.plan
            .download(self.spacing_mm, self.method, f64::NEG_INFINITY, self.shift)
    }

    /// §4.8.4: a status message from the RPS → what to send back.
    pub fn on_status(&mut self, kind: StatusKind, at: &Pose) -> IcuAction {
        match kind {
            StatusKind::CrackPosition => {
                let current = self.initial_path();
                let Ok(path) = PlannedPath::new(&current) else {
                    return IcuAction::None;
                };
                let here = path.locate(at.position());
                let normal = path.at_arc(here.arc_mm).normal();
                self.shift += normal * here.lateral_mm;
                self.corrections += 1;
                // From the reported point on: it becomes the start.
                let mut rest =
                    self.plan
                        .download(self.spacing_mm, self.method, f64::NEG_INFINITY, self.shift);
                rest.retain(|w| w.x_mm > at.x_mm + 1.0);
                let heading = path.direction_at_x(at.x_mm);
                rest.insert(
                    0,
                    Waypoint {
                        x_mm: at.x_mm,
                        y_mm: at.y_mm,
                        heading_rad: heading,
                    },
                );
                if rest.len() > CAPACITY {
                    rest.truncate(CAPACITY);
                }
                IcuAction::SendPath(rest)
            }
            StatusKind::NoCrack => {
                // The crack may be sealed or worn for a stretch (a gap the coast could not
                // cross): try the path further on, a few times, before giving it up.
                let path = self.initial_path();
                let Ok(planned) = PlannedPath::new(&path) else {
                    return IcuAction::Finish(kind);
                };
                let from = planned.locate(at.position()).arc_mm + self.skip_mm;
                let rest: Vec<Waypoint> = path
                    .iter()
                    .filter(|w| planned.locate(Point::new(w.x_mm, w.y_mm)).arc_mm >= from)
                    .copied()
                    .collect();
                let long_enough = rest.len() >= 2
                    && PlannedPath::new(&rest).is_ok_and(|p| p.length_mm() >= 2.0 * self.skip_mm);
                if self.skips < self.max_skips && long_enough {
                    self.skips += 1;
                    IcuAction::SendPath(rest)
                } else {
                    IcuAction::Finish(kind)
                }
            }
            // The end of the crack, or the controller's fault: the job for it is over.
            StatusKind::EndCrack | StatusKind::KarelError(_) => IcuAction::Finish(kind),
            StatusKind::Update | StatusKind::BeginSearch | StatusKind::BeginCenter => {
                IcuAction::None
            }
        }
    }
}
