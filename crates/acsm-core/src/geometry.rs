//! Poses and the task frame (§4.3.1).
//!
//! **Sign convention (one for the whole project; SPEC §1.4 note).** The task frame of a
//! pose with heading φ has tangent t̂ = (cos φ, sin φ) and normal n̂ = k̂ × t̂ =
//! (−sin φ, cos φ), i.e. n̂ points to the *left* of travel. The LSS scan line lies along n̂
//! and an offset is the crack centre's coordinate along n̂: **positive = crack to the left
//! of the sensor centre**. The crack point is then `sensor + offset·n̂`, which is the
//! listing's `x − err·sin φ, y + err·cos φ` (App. D). A correction toward the crack moves
//! *along +n̂* for a positive offset. The listing instead moves `+fg·sin φ, −fg·cos φ`
//! (along −n̂): that only converges if the sensor was mounted reversed on the A-510, so we
//! fold that flip into the mounting, not into the law. Tests in `law` check convergence
//! from both sides.

use nalgebra::Vector2;

/// A planar point in millimetres (world frame of the robot base unless said otherwise).
pub type Point = Vector2<f64>;

/// Tool pose in the road plane: position (mm) and heading (rad, from world +x, CCW).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose {
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_rad: f64,
}

impl Pose {
    pub const fn new(x_mm: f64, y_mm: f64, heading_rad: f64) -> Self {
        Self {
            x_mm,
            y_mm,
            heading_rad,
        }
    }
    pub fn position(&self) -> Point {
        Point::new(self.x_mm, self.y_mm)
    }
    /// t̂: along the heading.
    pub fn tangent(&self) -> Point {
        Point::new(libm::cos(self.heading_rad), libm::sin(self.heading_rad))
    }
    /// n̂ = k̂ × t̂: to the left of the heading.
    pub fn normal(&self) -> Point {
        Point::new(-libm::sin(self.heading_rad), libm::cos(self.heading_rad))
    }
    /// The task frame (t̂, n̂) from one sine and one cosine (on the Cortex-M4F each is a
    /// software f64 call of ~1 000 instructions, issue #15).
    pub fn frame(&self) -> (Point, Point) {
        let (s, c) = (libm::sin(self.heading_rad), libm::cos(self.heading_rad));
        (Point::new(c, s), Point::new(-s, c))
    }
    /// The point `ahead_mm` along t̂ and `left_mm` along n̂ from this pose.
    pub fn at(&self, ahead_mm: f64, left_mm: f64) -> Point {
        let (t, n) = self.frame();
        self.at_in(t, n, ahead_mm, left_mm)
    }
    /// [`Self::at`] in a frame already taken ([`Self::frame`]): the same sums in the same
    /// order, so the same bits.
    pub fn at_in(&self, t: Point, n: Point, ahead_mm: f64, left_mm: f64) -> Point {
        self.position() + t * ahead_mm + n * left_mm
    }
}

/// Where the line `origin + u·dir` crosses the segment `a`–`b`: `u` (signed, in units of
/// `dir`; mm along a unit `dir`), or `None` when the two are parallel or the crossing lies off
/// the segment. An LSS scan line is `origin` = the scan centre, `dir` = n̂, so `u` is the
/// offset it reads of a crack through `a`–`b`.
pub fn line_crosses_segment(origin: Point, dir: Point, a: Point, b: Point) -> Option<f64> {
    // Solve origin + u·dir = a + t·(b − a) by Cramer's rule.
    let ab = b - a;
    let det = dir.x * (-ab.y) - dir.y * (-ab.x);
    if det.abs() < 1e-12 {
        return None;
    }
    let r = a - origin;
    let u = (r.x * (-ab.y) - r.y * (-ab.x)) / det;
    let t = (dir.x * r.y - dir.y * r.x) / det;
    (0.0..=1.0).contains(&t).then_some(u)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn normal_is_left_of_travel() {
        let p = Pose::new(0.0, 0.0, 0.0);
        assert_eq!(p.normal(), Point::new(-0.0, 1.0));
        let q = Pose::new(1.0, 2.0, core::f64::consts::FRAC_PI_2);
        let a = q.at(10.0, 5.0);
        assert!((a.x - (1.0 - 5.0)).abs() < 1e-12 && (a.y - 12.0).abs() < 1e-12);
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config { cases: 2000, rng_seed: proptest::test_runner::RngSeed::Fixed(0xF4A3E), ..proptest::test_runner::Config::default() })]
        /// One sine and cosine give the same frame and points, to the bit, as a sine and a
        /// cosine for each (issue #15 took the duplicates out of the cycle); and a wrapped
        /// heading's |φ| ≤ π/2 is its cos φ ≥ 0 (the job's direction, without the cosine).
        #[test]
        fn one_frame_gives_the_same_bits(
            x in -2000.0f64..2000.0, y in -2000.0f64..2000.0, h in -10.0f64..10.0,
            ahead in -100.0f64..100.0, left in -100.0f64..100.0,
        ) {
            let p = Pose::new(x, y, h);
            let (t, n) = p.frame();
            proptest::prop_assert_eq!((t, n), (p.tangent(), p.normal()));
            let expected = p.position() + p.tangent() * ahead + p.normal() * left;
            proptest::prop_assert_eq!(p.at(ahead, left), expected);
            proptest::prop_assert_eq!(p.at_in(t, n, ahead, left), expected);
            let w = crate::angle::wrap_rad(h);
            proptest::prop_assert_eq!(w.abs() <= core::f64::consts::FRAC_PI_2, libm::cos(w) >= 0.0);
        }
    }
}

/// The `f32` pass of the nearest-segment searches (the tracker's crack memory, the ICU's
/// path; issue #15, `docs/design.md`, "f32 to choose, f64 to answer"): how much farther
/// than the nearest a segment may seem in `f32` and still be looked at exactly (mm). In
/// `f32` a coordinate under [`F32_TRUSTED_MM`] is good to 2.4 × 10⁻⁴ mm and a distance to a
/// few times that; the margin is a hundred times it.
pub(crate) const NEAR_MARGIN_MM: f32 = 0.05;
/// Coordinates (mm) up to which the `f32` distances are trusted: twice the slide's length
/// and the arm's reach together.
pub(crate) const F32_TRUSTED_MM: f64 = 4096.0;

/// Whether `v` lies where [`segment_distance_f32`] is trusted.
pub(crate) fn f32_trusted(v: Point) -> bool {
    v.x.abs() < F32_TRUSTED_MM && v.y.abs() < F32_TRUSTED_MM
}

/// The distance in `f32` from `p` to the point `a + d·s` nearest it, `s = (p − a)·d / l2`
/// (`l2`: `|d|²`, or 1 for a unit `d`), held at or above 0 when `from_start` and at or
/// below 1 when `to_end` (a segment; without either bound the line runs on past that end).
#[inline]
pub(crate) fn segment_distance_f32(
    p: (f32, f32),
    a: (f32, f32),
    d: (f32, f32),
    l2: f32,
    from_start: bool,
    to_end: bool,
) -> f32 {
    let mut s = ((p.0 - a.0) * d.0 + (p.1 - a.1) * d.1) / l2;
    if from_start {
        s = s.max(0.0);
    }
    if to_end {
        s = s.min(1.0);
    }
    let (ex, ey) = (p.0 - (a.0 + d.0 * s), p.1 - (a.1 + d.1 * s));
    libm::sqrtf(ex * ex + ey * ey)
}
