//! Cubic Bézier path segments and the crack direction as a function of world x (§4.3.3,
//! eq 4-1 to 4-16).
//!
//! The path planner joins consecutive visited tile points P_k, P_{k+1} with the cubic of
//! eq 4-1: g0 = P_k, g1 = P_k + t_k, g2 = P_{k+1} − t_{k+1}, g3 = P_{k+1}, where t_k is the
//! tangent at P_k *with its length* (the report leaves the length open; the planner uses a
//! third of the chord, which makes the parameter uniform along a straight run — the
//! assumption `ds/dt` constant of eq 4-12).
//!
//! The controller needs the tangent as a function of x (Mode 3, §4.8.6). Two ways:
//! * [`TangentMethod::Exact`]: solve the cubic x(t) = X for the t in [0, 1] (the report:
//!   "somewhat tedious"), then the Bernstein derivative of eq 4-4;
//! * [`TangentMethod::Chord`]: eq 4-16, t ≈ (X − X_k)/(X_{k+1} − X_k), no cubic to solve.
//!
//! [`chord_error`] measures how far apart they are on a segment; `docs/results.md` reports
//! it for planned paths.
//!
//! The cubic is solved by a safeguarded Newton iteration on the bracket [0, 1] rather than
//! Cardano's formula: a path monotonic in x (App. F) has exactly one root there, and the
//! closed form loses digits near the double roots a nearly-vertical tangent produces.

use crate::geometry::Point;

/// One cubic segment by its four control points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bezier {
    pub g: [Point; 4],
}

/// How t is found for a given x.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentMethod {
    /// Solve x(t) = X (exact).
    Exact,
    /// Eq 4-16: t ≈ (X − X_k)/(X_{k+1} − X_k).
    Chord,
}

impl Bezier {
    /// Eq 4-1: the segment from `p0` (tangent `t0`) to `p1` (tangent `t1`); the tangents
    /// carry their lengths.
    pub fn from_points(p0: Point, t0: Point, p1: Point, t1: Point) -> Self {
        Self {
            g: [p0, p0 + t0, p1 - t1, p1],
        }
    }

    /// α(t) in Bernstein form (eq 4-6).
    pub fn point(&self, t: f64) -> Point {
        let s = 1.0 - t;
        let [g0, g1, g2, g3] = self.g;
        g0 * (s * s * s) + g1 * (3.0 * s * s * t) + g2 * (3.0 * s * t * t) + g3 * (t * t * t)
    }

    /// dα/dt by eq 4-4: n Σ Δg_j B_j^{n−1}(t), n = 3.
    pub fn derivative(&self, t: f64) -> Point {
        let s = 1.0 - t;
        let [g0, g1, g2, g3] = self.g;
        ((g1 - g0) * (s * s) + (g2 - g1) * (2.0 * s * t) + (g3 - g2) * (t * t)) * 3.0
    }

    /// The t of the point whose x is `x` (clamped to [0, 1]).
    pub fn t_for_x(&self, x: f64, method: TangentMethod) -> f64 {
        let (x0, x3) = (self.g[0].x, self.g[3].x);
        let chord = if (x3 - x0).abs() > 1e-12 {
            ((x - x0) / (x3 - x0)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        match method {
            TangentMethod::Chord => chord,
            TangentMethod::Exact => self.solve_x(x, chord),
        }
    }

    /// Safeguarded Newton on f(t) = x(t) − X over [0, 1], started at the chord estimate.
    fn solve_x(&self, x: f64, guess: f64) -> f64 {
        let f = |t: f64| self.point(t).x - x;
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let (flo, fhi) = (f(lo), f(hi));
        if flo == 0.0 {
            return lo;
        }
        if fhi == 0.0 {
            return hi;
        }
        if flo.signum() == fhi.signum() {
            // X outside the segment's x range: the nearer end.
            return if flo.abs() < fhi.abs() { lo } else { hi };
        }
        let rising = fhi > 0.0;
        let mut t = guess;
        for _ in 0..60 {
            let ft = f(t);
            if ft.abs() < 1e-12 {
                break;
            }
            if (ft > 0.0) == rising {
                hi = t;
            } else {
                lo = t;
            }
            let d = self.derivative(t).x;
            let newton = t - ft / d;
            t = if d.abs() > 1e-12 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo < 1e-15 {
                break;
            }
        }
        t
    }

    /// The tangent direction (rad) at world x.
    pub fn heading_at_x(&self, x: f64, method: TangentMethod) -> f64 {
        let d = self.derivative(self.t_for_x(x, method));
        libm::atan2(d.y, d.x)
    }
}

/// The largest difference (rad) between the exact tangent and the eq 4-16 tangent over
/// `samples` evenly spaced x values of the segment.
pub fn chord_error(b: &Bezier, samples: usize) -> f64 {
    let (x0, x3) = (b.g[0].x, b.g[3].x);
    let mut worst = 0.0f64;
    for k in 0..=samples {
        let x = x0 + (x3 - x0) * k as f64 / samples.max(1) as f64;
        let e = crate::angle::wrap_rad(
            b.heading_at_x(x, TangentMethod::Exact) - b.heading_at_x(x, TangentMethod::Chord),
        );
        worst = worst.max(e.abs());
    }
    worst
}

/// A Bézier spline over points with tangents (lengths included), monotonic in x.
#[derive(Clone, Copy, Debug)]
pub struct Spline<'a> {
    pub points: &'a [Point],
    pub tangents: &'a [Point],
}

impl Spline<'_> {
    pub fn segments(&self) -> usize {
        self.points.len().min(self.tangents.len()).saturating_sub(1)
    }

    pub fn segment(&self, k: usize) -> Bezier {
        Bezier::from_points(
            self.points[k],
            self.tangents[k],
            self.points[k + 1],
            self.tangents[k + 1],
        )
    }

    /// The segment whose x range holds `x` (the first or last outside the path).
    pub fn segment_for_x(&self, x: f64) -> Option<usize> {
        let n = self.segments();
        if n == 0 {
            return None;
        }
        let k = self.points[1..=n].partition_point(|p| p.x < x);
        Some(k.min(n - 1))
    }

    /// The crack direction at world x (Mode 3's open-loop orientation).
    pub fn heading_at_x(&self, x: f64, method: TangentMethod) -> Option<f64> {
        self.segment_for_x(x)
            .map(|k| self.segment(k).heading_at_x(x, method))
    }

    /// The point of the spline at world x (exact).
    pub fn point_at_x(&self, x: f64) -> Option<Point> {
        self.segment_for_x(x).map(|k| {
            let b = self.segment(k);
            b.point(b.t_for_x(x, TangentMethod::Exact))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn p(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    #[test]
    fn control_points_follow_eq_4_1() {
        let b = Bezier::from_points(p(0.0, 0.0), p(10.0, 0.0), p(30.0, 30.0), p(0.0, 10.0));
        assert_eq!(
            b.g,
            [p(0.0, 0.0), p(10.0, 0.0), p(30.0, 20.0), p(30.0, 30.0)]
        );
        assert_eq!(b.point(0.0), p(0.0, 0.0));
        assert_eq!(b.point(1.0), p(30.0, 30.0));
        // End derivatives are 3·t_k (eq 4-4 at t = 0, 1).
        assert_eq!(b.derivative(0.0), p(30.0, 0.0));
        assert_eq!(b.derivative(1.0), p(0.0, 30.0));
    }

    #[test]
    fn on_a_straight_run_with_third_chord_tangents_the_chord_rule_is_exact() {
        // Eq 4-16's assumption holds exactly: x(t) is linear.
        let a = p(0.0, 0.0);
        let c = p(90.0, 30.0);
        let t = (c - a) / 3.0;
        let b = Bezier::from_points(a, t, c, t);
        for k in 0..=10 {
            let x = 9.0 * k as f64;
            let te = b.t_for_x(x, TangentMethod::Exact);
            let tc = b.t_for_x(x, TangentMethod::Chord);
            assert!((te - tc).abs() < 1e-12, "{te} {tc}");
        }
        assert!(chord_error(&b, 50) < 1e-12);
    }

    #[test]
    fn on_a_bend_the_chord_rule_errs_and_the_exact_one_does_not() {
        // A quarter-turn-like bend: tangent from 0° to 60°.
        let a = p(0.0, 0.0);
        let c = p(50.0, 40.0);
        let len = (c - a).norm() / 3.0;
        let t0 = p(1.0, 0.0) * len;
        let t1 = p(0.5, 0.75f64.sqrt()) * len;
        let b = Bezier::from_points(a, t0, c, t1);
        let e = chord_error(&b, 200);
        assert!(e > 0.01, "the approximation should show on a bend: {e}");
        assert!(e < 0.35, "but stay a fraction of the turn: {e}");
        // Exact: x(t) = X to 1e-9 and the heading is the derivative's.
        for k in 1..10 {
            let x = 5.0 * k as f64;
            let t = b.t_for_x(x, TangentMethod::Exact);
            assert!((b.point(t).x - x).abs() < 1e-9);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 500, rng_seed: proptest::test_runner::RngSeed::Fixed(0x0416), ..ProptestConfig::default() })]
        /// For any segment monotonic in x, the exact t solves x(t) = X, and the tangent it
        /// gives matches a finite difference of the curve.
        #[test]
        fn exact_t_solves_the_cubic(
            dx in 20.0f64..200.0, dy in -150.0f64..150.0,
            a0 in -1.2f64..1.2, a1 in -1.2f64..1.2, f in 0.0f64..1.0,
        ) {
            let c = p(dx, dy);
            let len = c.norm() / 3.0;
            let b = Bezier::from_points(p(0.0, 0.0), p(a0.cos(), a0.sin()) * len, c, p(a1.cos(), a1.sin()) * len);
            // Monotonic in x: every x-derivative coefficient positive.
            prop_assume!(b.g[1].x > 0.0 && b.g[2].x > b.g[1].x - 1e-9 && b.g[3].x > b.g[2].x);
            let x = dx * f;
            let t = b.t_for_x(x, TangentMethod::Exact);
            prop_assert!((b.point(t).x - x).abs() < 1e-8);
            let h = 1e-6;
            let (ta, tb) = ((t - h).max(0.0), (t + h).min(1.0));
            let fd = (b.point(tb) - b.point(ta)) / (tb - ta);
            let d = b.derivative(t);
            prop_assert!((fd - d).norm() < 1e-4 * d.norm().max(1.0));
        }
    }

    #[test]
    fn a_spline_finds_the_segment_by_x() {
        let pts = [p(0.0, 0.0), p(50.0, 0.0), p(100.0, 50.0)];
        let tg = [
            p(50.0 / 3.0, 0.0),
            p(15.0, 5.0),
            p(0.0, 70.0f64.sqrt() * 2.0),
        ];
        let s = Spline {
            points: &pts,
            tangents: &tg,
        };
        assert_eq!(s.segments(), 2);
        assert_eq!(s.segment_for_x(-5.0), Some(0));
        assert_eq!(s.segment_for_x(25.0), Some(0));
        assert_eq!(s.segment_for_x(75.0), Some(1));
        assert_eq!(s.segment_for_x(500.0), Some(1));
        assert!(s.heading_at_x(10.0, TangentMethod::Exact).unwrap().abs() < 0.2);
        let q = s.point_at_x(75.0).unwrap();
        assert!((q.x - 75.0).abs() < 1e-9);
    }
}
