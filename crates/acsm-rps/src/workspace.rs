//! The controller's own model of where the robot can put the tool (App. F, Fig E.3): every
//! path download and every target is checked against it before it is acknowledged or
//! commanded, so the robot never has to refuse one. No std: a board runs it too.

use acsm_core::kinematics::{KinematicsError, Scara, SlideError, SlideLimits, SlideSolver};
use acsm_core::path::Waypoint;
use acsm_karel::icu::PathPoint;
use alloc::format;
use alloc::string::{String, ToString};

/// How far a target may go back along the slide, as `acsm follow`'s configuration has it
/// (`[limits] monotonic_tolerance_mm`): the slide's own tolerance, of which the supervisor
/// keeps 5 mm in hand (the core's `SlideLimits` default, 2 mm, is the solver's strictest).
pub const MONOTONIC_TOLERANCE_MM: f64 = 30.0;

/// The controller's defaults: the GMF A-510 on its ±615 mm slide, [`MONOTONIC_TOLERANCE_MM`].
pub fn default_limits() -> SlideLimits {
    SlideLimits {
        monotonic_tolerance_mm: MONOTONIC_TOLERANCE_MM,
        ..SlideLimits::default()
    }
}

/// Where the robot can put the tool: a point is in the workspace if the arm reaches it
/// with the slide at its best position (App. F `startslide`), heading included.
#[derive(Clone, Copy, Debug)]
pub struct Workspace {
    solver: SlideSolver,
}

impl Workspace {
    /// The A-510 arm on a slide of these limits.
    pub fn new(limits: SlideLimits) -> Self {
        Self {
            solver: SlideSolver::new(Scara::default(), limits),
        }
    }

    /// The slide's limits it was made with.
    pub fn limits(&self) -> SlideLimits {
        self.solver.limits
    }

    /// `Ok` if the tool can be put at `(x, y)` heading `heading_rad`; else why not.
    pub fn reaches(&self, x_mm: f64, y_mm: f64, heading_rad: f64) -> Result<(), SlideError> {
        if !(x_mm.is_finite() && y_mm.is_finite() && heading_rad.is_finite()) {
            return Err(SlideError::Unreachable {
                x_mm,
                y_mm,
                why: KinematicsError::NotFinite,
            });
        }
        let mut s = self.solver;
        s.start(x_mm, y_mm, heading_rad).map(|_| ())
    }

    /// Starts the model of the robot's own solver where the robot is (App. F `startslide`).
    pub fn begin(&mut self, x_mm: f64, y_mm: f64, heading_rad: f64) {
        let _ = self.solver.start(x_mm, y_mm, heading_rad);
    }

    /// Whether the robot will take `(x, y, heading)` as its next target: solved from the
    /// slide position of the last target admitted, monotonic along the slide (App. F) — the
    /// robot's own check, made before the move is commanded. Admitted, it becomes the last.
    pub fn admit(&mut self, x_mm: f64, y_mm: f64, heading_rad: f64) -> Result<(), SlideError> {
        self.reaches(x_mm, y_mm, heading_rad)?;
        let mut trial = self.solver;
        trial.step(x_mm, y_mm, heading_rad)?;
        self.solver = trial;
        Ok(())
    }
}

/// The first point of `p` outside `ws`, or going back along x by more than the slide's
/// tolerance (App. F's monotonic paths), with why.
pub fn path_in_workspace(ws: &Workspace, p: &[PathPoint]) -> Result<(), (usize, String)> {
    let tol = ws.limits().monotonic_tolerance_mm;
    let way = match (p.first(), p.last()) {
        (Some(a), Some(b)) if b.x_mm != a.x_mm => (b.x_mm - a.x_mm).signum() as f64,
        _ => 0.0,
    };
    let mut furthest = f64::NEG_INFINITY;
    for (k, q) in p.iter().enumerate() {
        let w = Waypoint::from_wire(q.x_mm, q.y_mm, q.phi_deg);
        ws.reaches(w.x_mm, w.y_mm, w.heading_rad)
            .map_err(|e| (k, e.to_string()))?;
        let along = w.x_mm * way;
        if along < furthest - tol {
            return Err((
                k,
                format!(
                    "x = {} mm goes back {:.0} mm along the slide (tolerance {tol} mm, App. F)",
                    q.x_mm,
                    furthest - along
                ),
            ));
        }
        furthest = furthest.max(along);
    }
    Ok(())
}
