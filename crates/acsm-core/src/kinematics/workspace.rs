//! The usable workspace of the A-510 on its slide (Fig E.3, App. F), and a whole path
//! checked against it before anything moves.
//!
//! Under App. F's rule the slide sits at `clamp(x − √(R² − y²))`. That divides the plane
//! (R = 561 mm, slide from `min` to `max`, the arm's minimum radius r₀ = 204 mm with the
//! elbow at its ±150°):
//!
//! * **the arc** — the slide moves, the tool is on the arm's arc in front of the base:
//!   `min + √(R² − y²) ≤ x ≤ max + √(R² − y²)`; both arm configurations reach it;
//! * **the rear** — the slide is at its rear limit and the arm alone reaches behind the arc,
//!   down to `x = min − √(R² − y²)` ("all motion is performed by the robot axes at the
//!   slide limit at the rear of the workspace", F-2);
//! * **region A** — within r₀ of the base at the rear limit: the arm cannot reach "directly
//!   underneath itself" and the slide may not back away (App. F); no path may have a point
//!   there (Fig E.3);
//! * **region B** — behind the base at the rear limit, the two lobes where the shoulder's
//!   ±150° leaves one configuration only: bearing from the shoulder between 150° − α and
//!   210° − α above the slide's axis (`Left` only) and the mirror image below it (`Right`
//!   only), α being the shoulder–tool angle of the elbow (36–55° within the usable annulus);
//!   straight behind the base both reach. A path may enter and leave B on one side, but not
//!   pass through from one lobe to the other (Fig E.3): the arm would have to change
//!   configuration with the tool on the crack, which swings the elbow through the
//!   straight-arm pose. The configuration rule by region ([`Scara::choose`]) therefore
//!   starts a path above the axis in `Left` and below it in `Right`.
//!
//! The figure itself is lost from our copy of the report; these regions are derived from
//! the listed geometry and joint limits (SPEC §1.8) and the caption's two rules.
//! [`Workspace::check_path`] walks a path through the same [`SlideSolver`] the robot runs,
//! point by point at close spacing, so what it accepts the robot takes and where it stops
//! is where the robot would.

use super::scara::{ArmConfig, Scara};
use super::slide::{SlideError, SlideLimits, SlideSolver};

/// Where a point lies in the workspace (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// On the arm's arc, the slide between its limits.
    Arc,
    /// Behind the arc at the rear slide limit, both configurations reach.
    Rear,
    /// Region B: behind the base at the rear limit, only this configuration reaches.
    B(ArmConfig),
    /// Region A: within the arm's minimum radius of the base at the rear limit.
    A,
    /// Out of reach (beyond R of the base wherever the slide can be).
    Outside,
}

impl Region {
    /// Whether a path may have a point here.
    pub fn usable(self) -> bool {
        matches!(self, Self::Arc | Self::Rear | Self::B(_))
    }
}

/// The usable x at one world y: from `min_x_mm` to `max_x_mm`, less region A's `hole` if
/// the line passes within the arm's minimum radius of the base at the rear limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UsableX {
    pub min_x_mm: f64,
    pub max_x_mm: f64,
    pub hole: Option<(f64, f64)>,
}

impl core::fmt::Display for UsableX {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.hole {
            None => write!(f, "x from {:.0} to {:.0} mm", self.min_x_mm, self.max_x_mm),
            Some((a, b)) => write!(
                f,
                "x from {:.0} to {:.0} mm and from {:.0} to {:.0} mm (region A between)",
                self.min_x_mm, a, b, self.max_x_mm
            ),
        }
    }
}

/// Where and why a path leaves the workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathStop {
    /// The path's vertex the leaving segment starts from (0-based).
    pub vertex: usize,
    /// The last point the robot reaches, on that segment, and how far along the path.
    pub x_mm: f64,
    pub y_mm: f64,
    pub along_mm: f64,
    /// What the robot says of the first point beyond it.
    pub error: SlideError,
}

/// A path checked against the workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathReach {
    pub length_mm: f64,
    /// From the path's start to where it leaves the workspace (all of it if it does not).
    pub reachable_mm: f64,
    /// `None` when the robot can follow the whole path.
    pub stop: Option<PathStop>,
}

impl PathReach {
    pub fn whole(&self) -> bool {
        self.stop.is_none()
    }
}

/// The arm and slide as the robot's own solver sees them.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Workspace {
    pub arm: Scara,
    pub limits: SlideLimits,
}

impl Workspace {
    pub fn new(arm: Scara, limits: SlideLimits) -> Self {
        Self { arm, limits }
    }

    fn solver(&self) -> SlideSolver {
        SlideSolver::new(self.arm, self.limits)
    }

    /// The region of world point `(x, y)`.
    pub fn region(&self, x_mm: f64, y_mm: f64) -> Region {
        if !(x_mm.is_finite() && y_mm.is_finite()) {
            return Region::Outside;
        }
        let s = self.solver();
        let slide = s
            .arc_slide(x_mm, y_mm)
            .max(self.limits.min_mm)
            .min(self.limits.max_mm);
        let bx = x_mm - slide;
        let r = libm::hypot(bx, y_mm);
        if r > self.arm.max_radius_mm() + 1e-9 {
            return Region::Outside;
        }
        if r < self.arm.min_radius_mm() - 1e-9 {
            return Region::A;
        }
        let left = self.arm.inverse(bx, y_mm, 0.0, ArmConfig::Left).is_ok();
        let right = self.arm.inverse(bx, y_mm, 0.0, ArmConfig::Right).is_ok();
        match (left, right) {
            (true, true) if s.arc_slide(x_mm, y_mm) < self.limits.min_mm - 1e-9 => Region::Rear,
            (true, true) => Region::Arc,
            (true, false) => Region::B(ArmConfig::Left),
            (false, true) => Region::B(ArmConfig::Right),
            (false, false) => Region::Outside,
        }
    }

    /// The usable x at world `y` (module docs), `None` if no x is.
    pub fn usable_x(&self, y_mm: f64) -> Option<UsableX> {
        let r = self.arm.max_radius_mm();
        if !y_mm.is_finite() || y_mm.abs() > r {
            return None;
        }
        let half = libm::sqrt(r * r - y_mm * y_mm);
        let r0 = self.arm.min_radius_mm();
        let hole = (y_mm.abs() < r0).then(|| {
            let h = libm::sqrt(r0 * r0 - y_mm * y_mm);
            (self.limits.min_mm - h, self.limits.min_mm + h)
        });
        Some(UsableX {
            min_x_mm: self.limits.min_mm - half,
            max_x_mm: self.limits.max_mm + half,
            hole,
        })
    }

    /// Walks `vertices` (world x, y in mm, in order) through the robot's slide solver from
    /// its first vertex, at most `spacing_mm` apart, the tool heading along each segment:
    /// how far the robot can follow it, and where and why it stops. A stop at vertex 0 with
    /// nothing reachable means the path's start is out of reach. The path must also run one
    /// way along x as a whole (App. F): a point more than the monotonic tolerance behind the
    /// furthest one so far is [`SlideError::NonMonotonic`], however small the steps back
    /// (the solver itself, at run time, only checks each step).
    pub fn check_path<I>(&self, vertices: I, spacing_mm: f64) -> PathReach
    where
        I: IntoIterator<Item = (f64, f64)> + Clone,
    {
        // The way the path runs along x: from its first vertex to its last.
        let way = {
            let mut it = vertices.clone().into_iter();
            match (it.next(), it.last()) {
                (Some(a), Some(b)) if b.0 != a.0 => (b.0 - a.0).signum(),
                _ => 0.0,
            }
        };
        let mut furthest = f64::NEG_INFINITY;
        let spacing = if spacing_mm.is_finite() && spacing_mm > 0.1 {
            spacing_mm
        } else {
            0.1
        };
        let mut solver = self.solver();
        let mut it = vertices.into_iter();
        let mut reach = PathReach {
            length_mm: 0.0,
            reachable_mm: 0.0,
            stop: None,
        };
        let Some(mut a) = it.next() else {
            return reach;
        };
        let mut started = false;
        for (k, b) in it.enumerate() {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = libm::hypot(dx, dy);
            let heading = libm::atan2(dy, dx);
            if !started {
                started = true;
                if let Err(error) = solver.start(a.0, a.1, heading) {
                    reach.stop = Some(PathStop {
                        vertex: 0,
                        x_mm: a.0,
                        y_mm: a.1,
                        along_mm: 0.0,
                        error,
                    });
                }
            }
            if reach.stop.is_none() && len.is_finite() {
                let n = libm::ceil(len / spacing).max(1.0) as u64;
                let mut done = 0.0;
                for j in 1..=n {
                    let f = j as f64 / n as f64;
                    let before = solver;
                    let (x, y) = (a.0 + dx * f, a.1 + dy * f);
                    let back = furthest - x * way;
                    // The last point taken is `f` of the way along this segment.
                    let mut stop_at = |f: f64, error: SlideError| {
                        reach.reachable_mm = reach.length_mm + f * len;
                        reach.stop = Some(PathStop {
                            vertex: k,
                            x_mm: a.0 + dx * f,
                            y_mm: a.1 + dy * f,
                            along_mm: reach.reachable_mm,
                            error,
                        });
                    };
                    if back > self.limits.monotonic_tolerance_mm {
                        stop_at(
                            done,
                            SlideError::NonMonotonic {
                                x_mm: x,
                                previous_x_mm: furthest * way,
                            },
                        );
                        break;
                    }
                    furthest = furthest.max(x * way);
                    if let Err(error) = solver.step(x, y, heading) {
                        // The edge between the last point taken and this one, to 0.1 mm.
                        let (mut lo, mut hi) = (done, f);
                        while (hi - lo) * len > 0.1 {
                            let mid = 0.5 * (lo + hi);
                            let mut trial = before;
                            if trial.step(a.0 + dx * mid, a.1 + dy * mid, heading).is_ok() {
                                lo = mid;
                            } else {
                                hi = mid;
                            }
                        }
                        stop_at(lo, error);
                        break;
                    }
                    done = f;
                }
            }
            reach.length_mm += if len.is_finite() { len } else { 0.0 };
            if reach.stop.is_none() {
                reach.reachable_mm = reach.length_mm;
            }
            a = b;
        }
        reach
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn on_the_slides_axis_a_crack_stops_at_region_a_and_beside_it_is_whole() {
        // The example: y = 0 from x = −1000 to 1000 mm starts behind the arc at the
        // rear limit (slide clamped at −615) and must not run out of reach part way.
        let ws = Workspace::default();
        let r = ws.check_path([(-1000.0, 0.0), (1000.0, 0.0)], 5.0);
        // Region A (the base's own footprint at the rear limit) lies on y = 0.
        let stop = r
            .stop
            .expect("y = 0 passes under the base at the rear limit");
        assert!(matches!(stop.error, SlideError::Unreachable { .. }));
        let a = ws.usable_x(0.0).unwrap().hole.unwrap();
        assert!((stop.x_mm - a.0).abs() < 0.2, "{stop:?} vs region A {a:?}");
        // 300 mm to the side of the axis the same crack is whole.
        let r = ws.check_path([(-1000.0, 300.0), (1000.0, 300.0)], 5.0);
        assert!(r.whole(), "{r:?}");
        assert!((r.reachable_mm - 2000.0).abs() < 1e-9);
    }

    #[test]
    fn the_path_stops_where_it_leaves_the_workspace() {
        let ws = Workspace::default();
        // y = 300: usable x to 615 + √(561² − 300²) = 1089 mm.
        let edge = ws.usable_x(300.0).unwrap().max_x_mm;
        let r = ws.check_path([(0.0, 300.0), (800.0, 300.0), (1400.0, 300.0)], 5.0);
        let stop = r.stop.unwrap();
        assert_eq!(stop.vertex, 1);
        assert!((stop.x_mm - edge).abs() < 0.2, "{} vs {edge}", stop.x_mm);
        assert!((r.reachable_mm - edge).abs() < 0.2);
        assert!((r.length_mm - 1400.0).abs() < 1e-9);
        // Out of reach at the start: nothing reachable.
        let r = ws.check_path([(0.0, 700.0), (100.0, 700.0)], 5.0);
        assert_eq!(r.reachable_mm, 0.0);
        assert_eq!(r.stop.unwrap().vertex, 0);
        // Going back along x is the monotonic rule, not the workspace: caught however small
        // the steps back, once they add up to the tolerance (2 mm here), not before.
        let r = ws.check_path(
            [(0.0, 0.0), (200.0, 0.0), (100.0, 100.0), (300.0, 100.0)],
            1.0,
        );
        let stop = r.stop.unwrap();
        assert!(
            matches!(stop.error, SlideError::NonMonotonic { .. }),
            "{stop:?}"
        );
        assert_eq!(stop.vertex, 1);
        assert!((stop.x_mm - 198.0).abs() < 1.0, "{stop:?}");
        assert!(
            ws.check_path(
                [(0.0, 0.0), (200.0, 0.0), (198.5, 100.0), (300.0, 100.0)],
                1.0
            )
            .whole()
        );
    }

    #[test]
    fn regions_follow_fig_e3() {
        let ws = Workspace::default();
        assert_eq!(ws.region(0.0, 0.0), Region::Arc);
        assert_eq!(ws.region(1000.0, 300.0), Region::Arc);
        assert_eq!(ws.region(-700.0, 500.0), Region::Rear);
        // Under the base at the rear limit.
        assert_eq!(ws.region(-615.0, 50.0), Region::A);
        // 400 mm from the shoulder at a bearing of ±140° (α = 48.7° there: the lobes span
        // 101–161°): one configuration each side of the axis; straight behind, both.
        assert_eq!(ws.region(-921.4, 257.1), Region::B(ArmConfig::Left));
        assert_eq!(ws.region(-921.4, -257.1), Region::B(ArmConfig::Right));
        assert_eq!(ws.region(-1000.0, 20.0), Region::Rear);
        assert_eq!(ws.region(1300.0, 0.0), Region::Outside);
        assert_eq!(ws.region(0.0, 600.0), Region::Outside);
        assert_eq!(ws.region(f64::NAN, 0.0), Region::Outside);
    }

    #[test]
    fn a_path_through_region_b_from_lobe_to_lobe_stops_at_the_other_lobe() {
        // Behind the base at the rear limit, crossing the slide's axis: Left above it, Right
        // below; the arm would have to change configuration with the tool on the crack.
        let ws = Workspace::default();
        let r = ws.check_path([(-950.0, 257.0), (-900.0, -257.0)], 2.0);
        let stop = r.stop.expect("crossing B lobe to lobe");
        assert!(
            matches!(
                stop.error,
                SlideError::ConfigurationChange {
                    config: ArmConfig::Left,
                    ..
                }
            ),
            "{stop:?}"
        );
        assert_eq!(ws.region(stop.x_mm, stop.y_mm), Region::Rear, "{stop:?}");
        assert!(stop.y_mm < 0.0, "{stop:?}");
        // The same path begun below the axis stops, in `Right`, where the upper lobe starts.
        let r = ws.check_path([(-950.0, -257.0), (-900.0, 257.0)], 2.0);
        assert!(matches!(
            r.stop.unwrap().error,
            SlideError::ConfigurationChange {
                config: ArmConfig::Right,
                ..
            }
        ));
        // Into the upper lobe and out of it on the same side is allowed.
        assert_eq!(ws.region(-900.0, 150.0), Region::B(ArmConfig::Left));
        let r = ws.check_path([(-950.0, 257.0), (-900.0, 150.0), (-850.0, 300.0)], 2.0);
        assert!(r.whole(), "{r:?}");
    }

    proptest! {
        /// The region of a point and `usable_x` agree: a point is usable exactly when its x
        /// is within the usable x at its y (and outside region A's hole).
        #[test]
        fn regions_and_usable_x_agree(x in -1300.0f64..1300.0, y in -600.0f64..600.0) {
            let ws = Workspace::default();
            let usable = ws.region(x, y).usable();
            let by_x = ws.usable_x(y).is_some_and(|u| {
                x >= u.min_x_mm - 1e-6
                    && x <= u.max_x_mm + 1e-6
                    && u.hole.is_none_or(|(a, b)| x <= a + 1e-6 || x >= b - 1e-6)
            });
            // Within 1e-6 mm of a boundary either answer is right.
            let near = ws.usable_x(y).is_some_and(|u| {
                (x - u.min_x_mm).abs() < 1e-3
                    || (x - u.max_x_mm).abs() < 1e-3
                    || u.hole.is_some_and(|(a, b)| (x - a).abs() < 1e-3 || (x - b).abs() < 1e-3)
            });
            prop_assert!(usable == by_x || near, "({x}, {y}): region {:?}, usable_x {:?}", ws.region(x, y), ws.usable_x(y));
        }

        /// Every point the check accepts the solver takes, and its stop is where the solver
        /// stops: a fresh solver walked along the path at another spacing takes every point
        /// up to `reachable_mm` less 0.5 mm, and refuses one within 0.5 mm past it.
        #[test]
        fn the_check_is_what_the_solver_does(y0 in -500.0f64..500.0, x0 in -1100.0f64..200.0,
            legs in proptest::collection::vec((5.0f64..200.0, -60.0f64..60.0), 1..8)) {
            let ws = Workspace::default();
            let mut pts = vec![(x0, y0)];
            for (dx, dy) in legs {
                let (x, y) = *pts.last().unwrap();
                pts.push((x + dx, y + dy));
            }
            let r = ws.check_path(pts.iter().copied(), 5.0);
            prop_assert!(r.reachable_mm <= r.length_mm + 1e-9);
            prop_assert_eq!(r.stop.is_none(), (r.reachable_mm - r.length_mm).abs() < 1e-9);
            // The path at 3 mm spacing, each point with its distance along.
            let mut walk = Vec::new();
            let mut along = 0.0;
            for w in pts.windows(2) {
                let (a, b) = (w[0], w[1]);
                let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
                let h = (b.1 - a.1).atan2(b.0 - a.0);
                let n = (len / 3.0).ceil().max(1.0) as usize;
                for j in 0..n {
                    let f = j as f64 / n as f64;
                    walk.push((along + f * len, a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f, h));
                }
                along += len;
            }
            let mut s = SlideSolver::new(ws.arm, ws.limits);
            let mut first_refused = None;
            for (k, &(d, x, y, h)) in walk.iter().enumerate() {
                let ok = if k == 0 { s.start(x, y, h).is_ok() } else { s.step(x, y, h).is_ok() };
                if !ok {
                    first_refused = Some(d);
                    break;
                }
            }
            match (first_refused, r.stop) {
                (Some(d), Some(_)) => prop_assert!(d >= r.reachable_mm - 0.5 && d <= r.reachable_mm + 3.5,
                    "refused at {d} mm, check says {} mm", r.reachable_mm),
                (Some(d), None) => prop_assert!(false, "refused at {d} mm, check says whole"),
                (None, Some(st)) => prop_assert!(r.reachable_mm > along - 3.5, "check stops at {st:?}, solver takes all"),
                (None, None) => {}
            }
        }
    }
}
