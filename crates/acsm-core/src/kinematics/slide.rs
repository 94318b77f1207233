//! The linear-slide redundancy solver (App. F, `int2_arc`).
//!
//! The arm keeps its tool on a semicircular arc of radius R = 561 mm in its base frame, in
//! front of the base (+x), which is single-valued in base y; the slide, along world x, does
//! the rest: `slide = x − √(R² − y²)` with |y| clamped to R. Between consecutive path points
//! `Δslide = Δx + √(R² − y₁²) − √(R² − y₂²)`, clamped at the slide limits (at a limit the arm
//! takes the rest). Paths must be monotonic in x (App. F, assumption 2). The KAREL controller
//! solves the arm's inverse kinematics *before* the slide moves (App. F), so every target
//! must also be reachable from the slide position of the previous point: a point too far for
//! that is [`SlideError::StepTooFar`], the reason the report's points are close together.
//!
//! Decisions on the garbled listing: `startslide`'s condition (`if x = -53`) is read as
//! "the start point can be put on the arc without passing the rear limit"; otherwise the
//! slide goes to the rear limit (−615 mm) and the arm takes the rest. The limits are the
//! listing's ±615 mm (the text's 46 in of travel is 1168 mm; both are configurable).

use super::scara::{ArmConfig, Joints, KinematicsError, Scara};
use core::fmt;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlideLimits {
    pub min_mm: f64,
    pub max_mm: f64,
    /// Radius of the arm's arc in its base frame (App. F: 561 mm).
    pub arc_radius_mm: f64,
    /// Backward x motion tolerated before a path counts as non-monotonic (sensor noise).
    pub monotonic_tolerance_mm: f64,
}

impl Default for SlideLimits {
    fn default() -> Self {
        Self {
            min_mm: -615.0,
            max_mm: 615.0,
            arc_radius_mm: 561.0,
            monotonic_tolerance_mm: 2.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SlideError {
    /// The arm cannot reach the point even with the slide at its best position.
    Unreachable {
        x_mm: f64,
        y_mm: f64,
        why: KinematicsError,
    },
    /// The point moves against the path's x direction by more than the tolerance.
    NonMonotonic { x_mm: f64, previous_x_mm: f64 },
    /// The point is reachable only in the other arm configuration: the path crosses region
    /// B of Fig E.3 from one side to the other. The arm cannot change configuration with
    /// the tool on the crack (the elbow swings through the straight-arm pose), so the path
    /// ends here.
    ConfigurationChange {
        x_mm: f64,
        y_mm: f64,
        config: ArmConfig,
        why: KinematicsError,
    },
    /// The arm cannot reach the point from the slide position of the previous point.
    StepTooFar {
        x_mm: f64,
        y_mm: f64,
        slide_mm: f64,
        why: KinematicsError,
    },
}

impl fmt::Display for SlideError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unreachable { x_mm, y_mm, why } => {
                write!(f, "point ({x_mm:.1}, {y_mm:.1}) mm is out of range: {why}")
            }
            Self::NonMonotonic {
                x_mm,
                previous_x_mm,
            } => write!(
                f,
                "path is not monotonic in x: {x_mm:.1} mm after {previous_x_mm:.1} mm"
            ),
            Self::ConfigurationChange {
                x_mm,
                y_mm,
                config,
                why,
            } => write!(
                f,
                "point ({x_mm:.1}, {y_mm:.1}) mm needs the other arm configuration than {config:?} (the path crosses region B of Fig E.3): {why}"
            ),
            Self::StepTooFar {
                x_mm,
                y_mm,
                slide_mm,
                why,
            } => {
                write!(
                    f,
                    "point ({x_mm:.1}, {y_mm:.1}) mm is out of range from the slide at {slide_mm:.1} mm: {why}"
                )
            }
        }
    }
}

impl core::error::Error for SlideError {}

/// One solved point: where the slide goes and the arm's joints there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlideMove {
    pub slide_mm: f64,
    pub config: ArmConfig,
    pub joints: Joints,
}

/// Solver state for one path: the previous point, slide position and x direction.
#[derive(Clone, Copy, Debug)]
pub struct SlideSolver {
    pub arm: Scara,
    pub limits: SlideLimits,
    prev: Option<(f64, f64, SlideMove)>,
    direction: f64,
    /// x of the path's first point: without a telling heading, the direction is set once
    /// the path has gone more than the tolerance from it (small steps add up).
    start_x: f64,
}

impl SlideSolver {
    pub fn new(arm: Scara, limits: SlideLimits) -> Self {
        Self {
            arm,
            limits,
            prev: None,
            direction: 0.0,
            start_x: 0.0,
        }
    }

    /// The slide position that puts the tool at `(x, y)` on the arc, before clamping.
    pub fn arc_slide(&self, x_mm: f64, y_mm: f64) -> f64 {
        x_mm - self.arc_x(y_mm)
    }

    /// How far in front of the base the arc is at base y (|y| clamped to the radius).
    fn arc_x(&self, y_mm: f64) -> f64 {
        let r = self.limits.arc_radius_mm;
        // max/min, not clamp: a negative radius (a bad config the caller should have
        // refused) must not panic in the control cycle.
        let y = y_mm.max(-r).min(r);
        libm::sqrt(r * r - y * y)
    }

    /// Solves the arm at the slide position `slide` (in configuration `current` if given).
    fn solve(
        &self,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
        slide: f64,
        current: Option<ArmConfig>,
    ) -> Result<SlideMove, SlideError> {
        let (config, joints) = match current {
            // Mid-path the configuration stays what it is (App. F: chosen by region at the
            // path's start); a point only the other one reaches ends the path.
            Some(c) => self
                .arm
                .inverse(x_mm - slide, y_mm, heading_rad, c)
                .map(|j| (c, j))
                .map_err(|why| {
                    let other = c.other();
                    if self
                        .arm
                        .inverse(x_mm - slide, y_mm, heading_rad, other)
                        .is_ok()
                    {
                        SlideError::ConfigurationChange {
                            x_mm,
                            y_mm,
                            config: c,
                            why,
                        }
                    } else {
                        SlideError::Unreachable { x_mm, y_mm, why }
                    }
                })?,
            None => self
                .arm
                .choose(x_mm - slide, y_mm, heading_rad, None)
                .map_err(|why| SlideError::Unreachable { x_mm, y_mm, why })?,
        };
        Ok(SlideMove {
            slide_mm: slide,
            config,
            joints,
        })
    }

    /// Makes `m` at `(x, y)` the path's last point.
    fn commit(&mut self, x_mm: f64, y_mm: f64, m: SlideMove) -> SlideMove {
        self.prev = Some((x_mm, y_mm, m));
        m
    }

    /// Slide position of the last solved point.
    pub fn slide_mm(&self) -> Option<f64> {
        self.prev.map(|p| p.2.slide_mm)
    }

    /// Ends the path under way: the next [`Self::step`] starts a new one (`startslide`), so
    /// its first point may lie either way along the slide (a move to a new path's start).
    pub fn end_path(&mut self) {
        self.prev = None;
        self.direction = 0.0;
    }

    /// Starts a new path at `(x, y, heading)` (`startslide`).
    pub fn start(
        &mut self,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
    ) -> Result<SlideMove, SlideError> {
        self.prev = None;
        self.direction = 0.0;
        self.start_x = x_mm;
        let slide = self
            .arc_slide(x_mm, y_mm)
            .max(self.limits.min_mm)
            .min(self.limits.max_mm);
        let m = self.solve(x_mm, y_mm, heading_rad, slide, None)?;
        Ok(self.commit(x_mm, y_mm, m))
    }

    /// The next point of the path (`int2`). Starts the path if none is under way.
    pub fn step(
        &mut self,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
    ) -> Result<SlideMove, SlideError> {
        let Some((x1, _, prev)) = self.prev else {
            return self.start(x_mm, y_mm, heading_rad);
        };
        let dx = x_mm - x1;
        let travelled = x_mm - self.start_x;
        if self.direction == 0.0 {
            // The path runs the way the tool heads along it (a crack is followed forward); a
            // sideways move (a search) does not say which way the path goes.
            let c = libm::cos(heading_rad);
            if c.abs() > 0.5 {
                self.direction = c.signum();
            } else if travelled.abs() > self.limits.monotonic_tolerance_mm {
                self.direction = travelled.signum();
            }
        }
        if self.direction != 0.0 && dx * self.direction < -self.limits.monotonic_tolerance_mm {
            return Err(SlideError::NonMonotonic {
                x_mm,
                previous_x_mm: x1,
            });
        }
        // App. F's increment Δslide = Δx + √(R² − y₁²) − √(R² − y₂²), summed from a start on
        // the arc, is x − √(R² − y²): taken whole, not as increments, so that what a clamp
        // at a slide limit cut off is not lost — the arm goes back to its arc as soon as the
        // slide can move again (issue #12: summed increments left the arm off its arc after
        // a clamped start and ran out of reach 1.4 m later).
        let slide = self
            .arc_slide(x_mm, y_mm)
            .max(self.limits.min_mm)
            .min(self.limits.max_mm);
        // Where the point is out of the workspace (or of this configuration's part of it),
        // that is the reason, not the step.
        let m = self.solve(x_mm, y_mm, heading_rad, slide, Some(prev.config))?;
        // KAREL solves the arm before the slide moves: the point must be within the arm's
        // full reach from the slide's current position.
        let full = self.arm.limits.link1_mm + self.arm.limits.link2_mm;
        let base_x = x_mm - prev.slide_mm;
        self.arm
            .inverse_within(base_x, y_mm, heading_rad, prev.config, full)
            .map_err(|why| SlideError::StepTooFar {
                x_mm,
                y_mm,
                slide_mm: prev.slide_mm,
                why,
            })?;
        Ok(self.commit(x_mm, y_mm, m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn solver() -> SlideSolver {
        SlideSolver::new(Scara::default(), SlideLimits::default())
    }

    #[test]
    fn start_puts_the_tool_on_the_arc() {
        let mut s = solver();
        let m = s.start(300.0, 200.0, 0.0).unwrap();
        let want = 300.0 - (561.0f64 * 561.0 - 200.0 * 200.0).sqrt();
        assert!((m.slide_mm - want).abs() < 1e-9);
        let (x, y, _) = s.arm.forward(&m.joints);
        assert!((x + m.slide_mm - 300.0).abs() < 5e-4 && (y - 200.0).abs() < 5e-4);
    }

    #[test]
    fn slide_clamps_and_the_arm_takes_the_rest() {
        let mut s = solver();
        // Far behind: the arc would need the slide at −900 mm; it stops at −615.
        let m = s.start(-339.0, 0.0, 0.0).unwrap();
        assert_eq!(m.slide_mm, -615.0);
        let (x, _, _) = s.arm.forward(&m.joints);
        assert!((x - 276.0).abs() < 5e-4);
    }

    #[test]
    fn the_arm_returns_to_its_arc_once_the_slide_can_move() {
        // A start behind the arc: the slide clamps at −615 and the arm reaches back. As the
        // path runs on in +x the slide waits at its limit until the tool meets the arc
        // (x = −615 + √(561² − 300²) = −141 mm), then the arm rides its arc to the far end.
        let mut s = solver();
        let y = 300.0;
        let arc = (561.0f64 * 561.0 - y * y).sqrt();
        assert_eq!(s.start(-1000.0, y, 0.0).unwrap().slide_mm, -615.0);
        let mut x = -1000.0;
        while x < 615.0 + arc - 1.0 {
            x = (x + 10.0).min(615.0 + arc - 1.0);
            let m = s
                .step(x, y, 0.0)
                .unwrap_or_else(|e| panic!("at x = {x}: {e}"));
            let want = (x - arc).clamp(-615.0, 615.0);
            assert!(
                (m.slide_mm - want).abs() < 1e-9,
                "x = {x}: slide {}",
                m.slide_mm
            );
            if x > -615.0 + arc && x < 615.0 + arc {
                let (ax, ay, _) = s.arm.forward(&m.joints);
                assert!(
                    ((ax * ax + ay * ay).sqrt() - 561.0).abs() < 5e-4,
                    "x = {x}: off the arc"
                );
            }
        }
        // Summed increments (the listing read literally) would have left the slide 859 mm
        // ahead of the arc: at the front limit with the arm 385 mm behind the base, it runs
        // out of reach 1.4 m on (issue #12). Here the tool is at the far end, 1 mm inside.
        assert!((x - (615.0 + arc - 1.0)).abs() < 1e-9);
    }

    #[test]
    fn the_configuration_stays_through_a_path() {
        // Above the slide's axis a path starts in Left, below it in Right (region B, Fig E.3).
        assert_eq!(
            solver().start(0.0, 100.0, 0.0).unwrap().config,
            ArmConfig::Left
        );
        assert_eq!(
            solver().start(0.0, -100.0, 0.0).unwrap().config,
            ArmConfig::Right
        );
        // A path from above the axis to below it in front of the base keeps Left: both reach.
        let mut s = solver();
        s.start(0.0, 200.0, -0.5).unwrap();
        for k in 1..=40 {
            let m = s
                .step(5.0 * k as f64, 200.0 - 10.0 * k as f64, -0.5)
                .unwrap();
            assert_eq!(m.config, ArmConfig::Left);
        }
    }

    #[test]
    fn typed_errors() {
        let mut s = solver();
        s.start(0.0, 0.0, 0.0).unwrap();
        s.step(20.0, 0.0, 0.0).unwrap();
        assert!(matches!(
            s.step(10.0, 0.0, 0.0),
            Err(SlideError::NonMonotonic { .. })
        ));
        // Small steps add up: the direction comes from the distance from the start, so a
        // step back after many small steps forward is caught too.
        let mut s = solver();
        s.start(0.0, 0.0, 0.0).unwrap();
        for k in 1..=10 {
            s.step(1.5 * k as f64, 0.0, 0.0).unwrap();
        }
        assert!(matches!(
            s.step(5.0, 0.0, 0.0),
            Err(SlideError::NonMonotonic { .. })
        ));
        // 300 mm in one step from a tool already at full arc radius: out of reach first.
        assert!(matches!(
            s.step(320.0, 0.0, 0.0),
            Err(SlideError::StepTooFar { .. })
        ));
        assert!(matches!(
            solver().start(0.0, 700.0, 0.0),
            Err(SlideError::Unreachable { .. })
        ));
    }

    proptest! {
        /// Every solved point of a random monotonic path keeps the arm within its usable
        /// reach, the slide within its limits, the joints within theirs, and FK of the
        /// solution plus the slide gives back the point.
        #[test]
        fn solved_paths_stay_in_limits(y0 in -400.0f64..400.0, steps in proptest::collection::vec((0.0f64..12.0, -8.0f64..8.0, -0.3f64..0.3), 1..150)) {
            let mut s = solver();
            let (mut x, mut y, mut h) = (-100.0, y0, 0.0);
            let mut moves = vec![s.start(x, y, h).unwrap()];
            for (dx, dy, dh) in steps {
                x += dx;
                y = (y + dy).clamp(-450.0, 450.0);
                h = crate::angle::wrap_rad(h + dh);
                match s.step(x, y, h) {
                    Ok(m) => moves.push(m),
                    Err(SlideError::Unreachable { .. } | SlideError::StepTooFar { .. }) => break,
                    Err(e) => prop_assert!(false, "{e}"),
                }
                let m = *moves.last().unwrap();
                prop_assert!(m.slide_mm >= -615.0 && m.slide_mm <= 615.0);
                let (ax, ay, ah) = s.arm.forward(&m.joints);
                prop_assert!((ax * ax + ay * ay).sqrt() <= 561.0 + 5e-4);
                prop_assert!((ax + m.slide_mm - x).abs() < 5e-4 && (ay - y).abs() < 5e-4);
                prop_assert!(crate::angle::wrap_rad(ah - h).abs() < 1e-9);
                prop_assert!(m.joints.shoulder_rad.abs() <= 150f64.to_radians() + 1e-6);
                prop_assert!(m.joints.elbow_rad.abs() <= 150f64.to_radians() + 1e-6);
            }
        }
    }
}
