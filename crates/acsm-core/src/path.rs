//! The ICU's path as the controller holds it (§4.8.8 (1), App. G `icu_points`): up to
//! [`CAPACITY`] waypoints, each a crack point and the crack direction there, in order of
//! increasing x (App. F's monotonic paths).
//!
//! Mode 1 walks the polyline through the points; Mode 3 takes the direction as a function
//! of world x from it (§4.8.6: "the direction of the crack will be sent to the RPS according
//! to its location along the x axis"), interpolated between waypoints. Stored in `f32`: the
//! download carries whole millimetres and degrees (App. G), so nothing is lost, and the
//! controller's whole state stays small.

use crate::angle::wrap_rad;
use crate::geometry::{NEAR_MARGIN_MM, Point, Pose, f32_trusted, segment_distance_f32};

/// The most waypoints one download carries (NUMPOINTS is two ASCII digits, App. G).
pub const CAPACITY: usize = 99;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_rad: f64,
}

impl Waypoint {
    pub fn pose(&self) -> Pose {
        Pose::new(self.x_mm, self.y_mm, self.heading_rad)
    }

    /// The point as the ICU line carries it (App. G `icu_com`): whole millimetres for X and
    /// Y, whole degrees for PHI, each rounded half away from zero.
    pub fn wire_fields(&self) -> (i32, i32, i32) {
        (
            libm::round(self.x_mm) as i32,
            libm::round(self.y_mm) as i32,
            libm::round(self.heading_rad.to_degrees()) as i32,
        )
    }

    /// A point received on the ICU line (the inverse of [`Self::wire_fields`]).
    pub fn from_wire(x_mm: i32, y_mm: i32, phi_deg: i32) -> Self {
        Self {
            x_mm: x_mm as f64,
            y_mm: y_mm as f64,
            heading_rad: (phi_deg as f64).to_radians(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathError {
    Empty,
    TooMany(usize),
    /// Waypoint `index` goes back in x by more than the tolerance (App. F).
    NotMonotonic {
        index: usize,
    },
    NotFinite {
        index: usize,
    },
}

impl core::fmt::Display for PathError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PathError::Empty => write!(f, "the path has no points"),
            PathError::TooMany(n) => write!(f, "{n} points; at most {CAPACITY}"),
            PathError::NotMonotonic { index } => {
                write!(
                    f,
                    "point {index} goes back in x (paths are monotonic in x, App. F)"
                )
            }
            PathError::NotFinite { index } => write!(f, "point {index} is not a finite number"),
        }
    }
}

impl core::error::Error for PathError {}

/// Where a point lies relative to the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located {
    /// Arc length of the nearest path point from the start (mm).
    pub arc_mm: f64,
    /// Signed distance to the path, + = left of its direction (the sign convention of
    /// [`crate::geometry`]).
    pub lateral_mm: f64,
}

#[derive(Clone, Debug)]
pub struct PlannedPath {
    x: [f32; CAPACITY],
    y: [f32; CAPACITY],
    heading: [f32; CAPACITY],
    /// Cumulative arc length at each waypoint.
    arc: [f32; CAPACITY],
    len: usize,
}

impl Default for PlannedPath {
    fn default() -> Self {
        Self {
            x: [0.0; CAPACITY],
            y: [0.0; CAPACITY],
            heading: [0.0; CAPACITY],
            arc: [0.0; CAPACITY],
            len: 0,
        }
    }
}

/// x may go back by this much between waypoints (rounding to whole mm).
const MONOTONIC_TOLERANCE_MM: f64 = 1.0;

impl PlannedPath {
    pub fn new(points: &[Waypoint]) -> Result<Self, PathError> {
        if points.is_empty() {
            return Err(PathError::Empty);
        }
        if points.len() > CAPACITY {
            return Err(PathError::TooMany(points.len()));
        }
        let mut p = Self::default();
        for w in points {
            p.push(*w)?;
        }
        Ok(p)
    }

    pub fn len(&self) -> usize {
        self.len
    }

    /// The correction the ICU makes when told where the crack is (§4.8.4, `crack_pos`):
    /// the path shifted across itself by the crack's lateral offset there, from the crack
    /// point on (it becomes the start). The controller computes it at once and follows on
    /// while the ICU's own arrives over the 4800-baud line (issue #12: a download of 50
    /// points is 1.6 s); the two are the same path, rounded to whole mm by the wire.
    pub fn corrected_at(&self, crack: Point) -> Result<Self, PathError> {
        if self.len < 2 {
            return Err(PathError::Empty);
        }
        let here = self.locate(crack);
        let shift = self.at_arc(here.arc_mm).normal() * here.lateral_mm;
        let mut p = Self::default();
        p.push(Waypoint {
            x_mm: crack.x,
            y_mm: crack.y,
            heading_rad: self.direction_at_x(crack.x),
        })?;
        for i in 0..self.len {
            let w = self.waypoint(i);
            let (x, y) = (w.x_mm + shift.x, w.y_mm + shift.y);
            if x > crack.x + 1.0 && p.len < CAPACITY {
                p.push(Waypoint {
                    x_mm: x,
                    y_mm: y,
                    heading_rad: w.heading_rad,
                })?;
            }
        }
        Ok(p)
    }

    /// This path with `tool` as its first point, where the tool stands behind the path's
    /// start along x (a path of `CAPACITY` points loses its last). After centring, the tool
    /// stands on the crack with the crack point just reported straight ahead at the scan
    /// line: the corrected path begins there, and the tool walks the lead-in along the
    /// crack instead of jumping to the reported point unfollowed (issue #12).
    pub fn led_in_from(&self, tool: &Pose) -> Result<Self, PathError> {
        if self.len == 0 || tool.x_mm > self.x[0] as f64 - 1.0 {
            return Ok(self.clone());
        }
        let mut p = Self::default();
        p.push(Waypoint {
            x_mm: tool.x_mm,
            y_mm: tool.y_mm,
            heading_rad: self.heading[0] as f64,
        })?;
        for i in 0..self.len.min(CAPACITY - 1) {
            p.push(self.waypoint(i))?;
        }
        Ok(p)
    }

    /// This path behind `previous`'s part that lies before its start along x: the ICU's
    /// answer to a `crack_pos` runs from the reported point on, and replaces what the tool
    /// follows from there; what lies behind it (the lead-in the tool is walking) stays.
    /// The farthest-back points go first if the two exceed `CAPACITY`.
    pub fn spliced_after(&self, previous: &Self) -> Result<Self, PathError> {
        if self.len == 0 {
            return Ok(self.clone());
        }
        let start = self.x[0] as f64 - 1.0;
        let behind = (0..previous.len)
            .filter(|&i| (previous.x[i] as f64) < start)
            .count();
        let keep = behind.min(CAPACITY.saturating_sub(self.len));
        let mut p = Self::default();
        for i in behind - keep..behind {
            p.push(previous.waypoint(i))?;
        }
        for i in 0..self.len.min(CAPACITY - keep) {
            p.push(self.waypoint(i))?;
        }
        Ok(p)
    }

    /// Appends a waypoint (within capacity, finite, monotonic in x).
    fn push(&mut self, w: Waypoint) -> Result<(), PathError> {
        let i = self.len;
        if i >= CAPACITY {
            return Err(PathError::TooMany(i + 1));
        }
        if !(w.x_mm.is_finite() && w.y_mm.is_finite() && w.heading_rad.is_finite()) {
            return Err(PathError::NotFinite { index: i });
        }
        if i > 0 && w.x_mm < self.x[i - 1] as f64 - MONOTONIC_TOLERANCE_MM {
            return Err(PathError::NotMonotonic { index: i });
        }
        self.x[i] = w.x_mm as f32;
        self.y[i] = w.y_mm as f32;
        self.heading[i] = wrap_rad(w.heading_rad) as f32;
        self.arc[i] = if i == 0 {
            0.0
        } else {
            self.arc[i - 1] + (self.point(i) - self.point(i - 1)).norm() as f32
        };
        self.len = i + 1;
        Ok(())
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn point(&self, i: usize) -> Point {
        Point::new(self.x[i] as f64, self.y[i] as f64)
    }

    pub fn waypoint(&self, i: usize) -> Waypoint {
        Waypoint {
            x_mm: self.x[i] as f64,
            y_mm: self.y[i] as f64,
            heading_rad: self.heading[i] as f64,
        }
    }

    /// The first waypoint as a tool pose.
    pub fn start(&self) -> Pose {
        Pose::new(self.x[0] as f64, self.y[0] as f64, self.heading[0] as f64)
    }

    pub fn end(&self) -> Point {
        self.point(self.len.saturating_sub(1))
    }

    pub fn length_mm(&self) -> f64 {
        self.arc[self.len.saturating_sub(1)] as f64
    }

    /// Direction of segment `k` (waypoint k to k+1), or the waypoint's heading if the two
    /// coincide or the path has one point.
    fn segment_heading(&self, k: usize) -> f64 {
        if k + 1 >= self.len {
            return self.heading[self.len.saturating_sub(1)] as f64;
        }
        let d = self.point(k + 1) - self.point(k);
        if d.norm() < 1e-6 {
            self.heading[k] as f64
        } else {
            libm::atan2(d.y, d.x)
        }
    }

    /// [`Self::locate`], looking first at the segments around `hint` (the segment found
    /// last time): the answer is the same, since it is taken from the window only when no
    /// segment outside can be nearer — the path is monotonic in x, so a segment left of the
    /// window is at least `p.x − x(window start)` away, and one right of it at least
    /// `x(window end) − p.x` (less the monotonic tolerance). Otherwise the whole path is
    /// scanned. Returns the segment for the next call's hint.
    pub fn locate_near(&self, p: Point, hint: usize) -> (Located, usize) {
        const WINDOW: usize = 4;
        if self.len < 2 {
            return (self.locate(p), 0);
        }
        let last = self.len - 2;
        let lo = hint.min(last).saturating_sub(WINDOW);
        let hi = (hint + WINDOW).min(last);
        let (best, k) = self.nearest_in(p, lo, hi);
        let margin = MONOTONIC_TOLERANCE_MM;
        let left_ok = lo == 0 || p.x - self.x[lo] as f64 - margin >= best.0;
        let right_ok = hi == last || self.x[hi + 1] as f64 - p.x - margin >= best.0;
        let (best, k) = if left_ok && right_ok {
            (best, k)
        } else {
            self.nearest_in(p, 0, last)
        };
        (
            Located {
                arc_mm: best.1,
                lateral_mm: best.2,
            },
            k,
        )
    }

    /// The nearest of segments `lo..=hi` (the first and the last of the path extended):
    /// (distance, arc, lateral) and its index.
    fn nearest_in(&self, p: Point, lo: usize, hi: usize) -> ((f64, f64, f64), usize) {
        self.nearest_of(p, lo, hi, self.near_segments(p, lo, hi))
    }

    /// [`Self::nearest_in`] over the segments in `mask` (bit k: segment k) alone, in order.
    fn nearest_of(&self, p: Point, lo: usize, hi: usize, mask: u128) -> ((f64, f64, f64), usize) {
        let last = self.len - 2;
        let mut best = (f64::INFINITY, 0.0, 0.0);
        let mut at = lo;
        for k in lo..=hi {
            if mask & (1 << k) == 0 {
                continue;
            }
            let a = self.point(k);
            let d = self.point(k + 1) - a;
            let l = d.norm();
            if l < 1e-9 {
                continue;
            }
            let u = d / l;
            let mut s = (p - a).dot(&u);
            if k > 0 {
                s = s.max(0.0);
            }
            if k < last {
                s = s.min(l);
            }
            let q = a + u * s;
            let dist = (p - q).norm();
            if dist < best.0 {
                let n = Point::new(-u.y, u.x);
                best = (dist, self.arc[k] as f64 + s, (p - q).dot(&n));
                at = k;
            }
        }
        (best, at)
    }

    /// The segments of `lo..=hi` that can be the nearest to `p`, for [`Self::nearest_of`]:
    /// those whose distance in `f32` (the path's own precision, on the Cortex-M4F's FPU)
    /// lies within [`NEAR_MARGIN_MM`] of the least, and those shorter than 10⁻⁶ mm, which the
    /// exact pass may skip and so may not set the least. The exact pass in `f64` finds over
    /// them what it finds over all: the first segment at the least distance, where an `f32`
    /// distance errs by thousandths of a millimetre (issue #15: over the whole path, 99
    /// segments of software `f64`, the walk was the supervisor's largest step in Modes 1
    /// and 3). `p` beyond [`F32_TRUSTED_MM`](crate::geometry::F32_TRUSTED_MM) takes every
    /// segment.
    fn near_segments(&self, p: Point, lo: usize, hi: usize) -> u128 {
        let all = (lo..=hi).fold(0u128, |m, k| m | 1 << k);
        if !f32_trusted(p) {
            return all;
        }
        let last = self.len - 2;
        let (px, py) = (p.x as f32, p.y as f32);
        let mut dist = [f32::INFINITY; CAPACITY];
        let mut tiny = 0u128;
        let mut least = f32::INFINITY;
        for k in lo..=hi {
            let (ax, ay) = (self.x[k], self.y[k]);
            let (dx, dy) = (self.x[k + 1] - ax, self.y[k + 1] - ay);
            let l2 = dx * dx + dy * dy;
            if !(l2 >= 1e-12) {
                tiny |= 1 << k;
                continue;
            }
            // The first and last segments run on past the path's ends.
            let d = segment_distance_f32((px, py), (ax, ay), (dx, dy), l2, k > 0, k < last);
            if !d.is_finite() {
                return all;
            }
            dist[k] = d;
            least = least.min(d);
        }
        let limit = least + NEAR_MARGIN_MM;
        (lo..=hi).fold(tiny, |m, k| if dist[k] <= limit { m | 1 << k } else { m })
    }

    /// The nearest point of the polyline to `p`: its arc length and `p`'s signed lateral
    /// distance. Before the start and past the end the path continues along its first and
    /// last segments, so a point ahead of the end gets an arc past the length.
    pub fn locate(&self, p: Point) -> Located {
        if self.len == 1 {
            let h = self.heading[0] as f64;
            let d = p - self.point(0);
            let (t, n) = (
                Point::new(libm::cos(h), libm::sin(h)),
                Point::new(-libm::sin(h), libm::cos(h)),
            );
            return Located {
                arc_mm: d.dot(&t),
                lateral_mm: d.dot(&n),
            };
        }
        let (best, _) = self.nearest_in(p, 0, self.len - 2);
        Located {
            arc_mm: best.1,
            lateral_mm: best.2,
        }
    }

    /// The point `arc_mm` along the path (extended along the end segments) and the path's
    /// direction there.
    pub fn at_arc(&self, arc_mm: f64) -> Pose {
        if self.len == 1 {
            let h = self.heading[0] as f64;
            return Pose::new(
                self.x[0] as f64 + arc_mm * libm::cos(h),
                self.y[0] as f64 + arc_mm * libm::sin(h),
                h,
            );
        }
        let k = self.arc[1..self.len - 1].partition_point(|&a| (a as f64) < arc_mm);
        let h = self.segment_heading(k);
        let along = arc_mm - self.arc[k] as f64;
        let a = self.point(k);
        Pose::new(a.x + along * libm::cos(h), a.y + along * libm::sin(h), h)
    }

    /// The crack direction at world x: the waypoints' headings interpolated linearly in x
    /// (the shorter way round); the first and last outside the path.
    pub fn direction_at_x(&self, x: f64) -> f64 {
        let n = self.len;
        if n == 1 || x <= self.x[0] as f64 {
            return self.heading[0] as f64;
        }
        if x >= self.x[n - 1] as f64 {
            return self.heading[n - 1] as f64;
        }
        let k = self.x[1..n].partition_point(|&v| (v as f64) < x);
        let (x0, x1) = (self.x[k] as f64, self.x[k + 1] as f64);
        let (h0, h1) = (self.heading[k] as f64, self.heading[k + 1] as f64);
        let f = if x1 - x0 > 1e-9 {
            (x - x0) / (x1 - x0)
        } else {
            0.0
        };
        wrap_rad(h0 + f * wrap_rad(h1 - h0))
    }

    /// The mean of [`Self::direction_at_x`] over world x in `x ± half_mm` (exact: the
    /// direction is linear in x between waypoints, so each piece is a trapezoid; the
    /// angles are taken relative to the direction at `x`, the shorter way round). A turn
    /// of Δ at a waypoint is spread over `2·half_mm` of x: it begins `half_mm` before it.
    /// At most a walk over the waypoints in the window; `half_mm ≤ 0` is the direction.
    pub fn mean_direction_over_x(&self, x: f64, half_mm: f64) -> f64 {
        let centre = self.direction_at_x(x);
        let n = self.len;
        if n < 2 || !(half_mm > 0.0) || !x.is_finite() {
            return centre;
        }
        let (lo, hi) = (x - half_mm, x + half_mm);
        let rel = |v: f64| wrap_rad(v - centre);
        let (first, last) = (self.x[0] as f64, self.x[n - 1] as f64);
        let mut area = 0.0;
        // Before the first waypoint and past the last the direction is constant.
        if lo < first {
            area += (first.min(hi) - lo) * rel(self.heading[0] as f64);
        }
        if hi > last {
            area += (hi - last.max(lo)) * rel(self.heading[n - 1] as f64);
        }
        let k0 = self.x[1..n].partition_point(|&v| (v as f64) <= lo);
        for k in k0..n - 1 {
            let (x0, x1) = (self.x[k] as f64, self.x[k + 1] as f64);
            if x0 >= hi {
                break;
            }
            let (a, b) = (x0.max(lo), x1.min(hi));
            if b > a {
                // The direction on this segment, linear in x (as `direction_at_x` takes it).
                let (h0, h1) = (self.heading[k] as f64, self.heading[k + 1] as f64);
                let turn = wrap_rad(h1 - h0);
                let at = |v: f64| wrap_rad(h0 + (v - x0) / (x1 - x0) * turn);
                area += (b - a) * 0.5 * (rel(at(a)) + rel(at(b)));
            }
        }
        wrap_rad(centre + area / (hi - lo))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prop_assume;

    fn w(x: f64, y: f64, deg: f64) -> Waypoint {
        Waypoint {
            x_mm: x,
            y_mm: y,
            heading_rad: deg.to_radians(),
        }
    }

    /// The window's mean against a Riemann sum of the direction (an independent
    /// reference: the trapezoids are exact for a direction linear between waypoints),
    /// across the ends, and the shorter way round across ±180°.
    #[test]
    fn the_mean_direction_over_x_is_the_directions_average() {
        let p = PlannedPath::new(&[
            w(0.0, 0.0, 0.0),
            w(30.0, 0.0, 10.0),
            w(45.0, 5.0, 60.0),
            w(100.0, 40.0, -20.0),
        ])
        .unwrap();
        let riemann = |p: &PlannedPath, x: f64, half: f64| {
            let n = 20_000;
            (0..n)
                .map(|k| {
                    let v = x - half + 2.0 * half * (k as f64 + 0.5) / n as f64;
                    wrap_rad(p.direction_at_x(v) - p.direction_at_x(x))
                })
                .sum::<f64>()
                / n as f64
                + p.direction_at_x(x)
        };
        for x in [-50.0, -10.0, 0.0, 12.0, 30.0, 44.0, 70.0, 99.0, 130.0] {
            for half in [1.0, 10.0, 40.0, 200.0] {
                let (got, want) = (p.mean_direction_over_x(x, half), riemann(&p, x, half));
                assert!((got - want).abs() < 1e-5, "x {x} ± {half}: {got} vs {want}");
            }
            assert_eq!(p.mean_direction_over_x(x, 0.0), p.direction_at_x(x));
            assert_eq!(p.mean_direction_over_x(x, f64::NAN), p.direction_at_x(x));
        }
        // Headed backwards (−x), through ±180°: the mean stays near 180°, not near 0.
        let back = PlannedPath::new(&[w(0.0, 0.0, 170.0), w(50.0, 0.0, -170.0)]).unwrap();
        let m = back.mean_direction_over_x(25.0, 25.0);
        assert!(wrap_rad(m - core::f64::consts::PI).abs() < 1e-5, "{m}");
    }

    #[test]
    fn locates_points_left_and_right_along_the_arc() {
        let p = PlannedPath::new(&[w(0.0, 0.0, 0.0), w(100.0, 0.0, 0.0), w(200.0, 100.0, 45.0)])
            .unwrap();
        assert!((p.length_mm() - (100.0 + 100.0 * 2f64.sqrt())).abs() < 1e-3);
        let l = p.locate(Point::new(50.0, 7.0));
        assert!((l.arc_mm - 50.0).abs() < 1e-4 && (l.lateral_mm - 7.0).abs() < 1e-4);
        let r = p.locate(Point::new(50.0, -3.0));
        assert!((r.lateral_mm + 3.0).abs() < 1e-4);
        // Past the end, along the last segment.
        let e = p.locate(Point::new(250.0, 150.0));
        assert!((e.arc_mm - (p.length_mm() + 50.0 * 2f64.sqrt())).abs() < 1e-3);
        assert!(e.lateral_mm.abs() < 1e-3);
        let q = p.at_arc(150.0);
        assert!((q.x_mm - (100.0 + 50.0 / 2f64.sqrt())).abs() < 1e-3);
        assert!((q.heading_rad - 45f64.to_radians()).abs() < 1e-6);
    }

    #[test]
    fn direction_is_interpolated_in_x_the_short_way_round() {
        let p = PlannedPath::new(&[w(0.0, 0.0, 170.0), w(10.0, 0.0, -170.0)]).unwrap();
        assert!((p.direction_at_x(5.0).abs() - core::f64::consts::PI).abs() < 1e-6);
        let q = PlannedPath::new(&[w(0.0, 0.0, 0.0), w(100.0, 0.0, 40.0)]).unwrap();
        assert!((q.direction_at_x(25.0) - 10f64.to_radians()).abs() < 1e-6);
        assert_eq!(q.direction_at_x(-5.0), 0.0);
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config { cases: 400, rng_seed: proptest::test_runner::RngSeed::Fixed(0x10CA7E), ..proptest::test_runner::Config::default() })]
        /// The hinted search gives exactly the full scan's answer, whatever the hint.
        #[test]
        fn locate_near_equals_locate(
            steps in proptest::collection::vec((5.0f64..40.0, -30.0f64..30.0), 2..60),
            px in -100.0f64..1500.0, py in -400.0f64..400.0, hint in 0usize..80,
        ) {
            let mut x = 0.0;
            let mut y = 0.0;
            let pts: Vec<Waypoint> = core::iter::once((0.0, 0.0)).chain(steps.iter().copied()).map(|(dx, dy)| {
                x += dx;
                y += dy;
                w(x, y, 0.0)
            }).collect();
            let path = PlannedPath::new(&pts[..pts.len().min(CAPACITY)]).unwrap();
            let p = Point::new(px, py);
            let full = path.locate(p);
            let (near, _) = path.locate_near(p, hint);
            proptest::prop_assert_eq!(full, near);
        }

        /// The exact pass over the segments the `f32` pass keeps answers as over all of them,
        /// to the bit (issue #15): on paths with repeated waypoints and segments down to
        /// 10⁻⁷ mm (which the exact pass skips below 10⁻⁹), over windows and the whole path,
        /// at points on and off it, beyond its ends, equidistant from two segments, and
        /// beyond the coordinates `f32` is trusted at.
        #[test]
        fn the_f32_prefilter_keeps_the_nearest_path_segment(
            steps in proptest::collection::vec((0.0f64..40.0, -30.0f64..30.0, 0u8..10), 1..110),
            origin in -1200.0f64..1200.0,
            px in -150.0f64..1500.0, py in -400.0f64..400.0,
            window in (0usize..100, 0usize..12),
            snap in proptest::bool::weighted(0.3),
            far in proptest::bool::weighted(0.05),
        ) {
            let (mut x, mut y) = (origin, 0.0);
            let pts: Vec<Waypoint> = core::iter::once((0.0, 0.0, 9)).chain(steps.iter().copied()).map(|(dx, dy, kind)| {
                // Repeated waypoints and tiny steps as well as whole ones.
                let (dx, dy) = match kind { 0 => (0.0, 0.0), 1 => (1e-7, 0.0), 2 => (dx * 1e-3, dy * 1e-3), _ => (dx, dy) };
                x += dx;
                y += dy;
                w(x, y, 0.0)
            }).collect();
            let path = PlannedPath::new(&pts[..pts.len().min(CAPACITY)]).unwrap();
            prop_assume!(path.len() >= 2);
            let last = path.len() - 2;
            let mut p = Point::new(origin + px, py) * if far { 5.0 } else { 1.0 };
            if snap {
                // On a waypoint's normal bisector: as near to two segments.
                let k = window.0 % path.len();
                p = path.point(k) + Point::new(0.0, py.signum() * 3.0);
            }
            let lo = window.0.min(last);
            let hi = (lo + window.1).min(last);
            for (a, b) in [(0, last), (lo, hi)] {
                let every = (a..=b).fold(0u128, |m, k| m | 1 << k);
                let (e, ke) = path.nearest_of(p, a, b, every);
                let (f, kf) = path.nearest_in(p, a, b);
                proptest::prop_assert_eq!(ke, kf);
                proptest::prop_assert_eq!([e.0.to_bits(), e.1.to_bits(), e.2.to_bits()], [f.0.to_bits(), f.1.to_bits(), f.2.to_bits()]);
            }
        }
    }

    /// A segment too short for the `f32` pass (10⁻⁷ mm) that is the nearest: kept for the
    /// exact pass, which finds it (a step up at x = 10 mm, the point above it).
    #[test]
    fn the_f32_prefilter_keeps_a_tiny_nearest_segment() {
        let path = PlannedPath::new(&[
            w(0.0, 0.0, 0.0),
            w(10.0, 0.0, 0.0),
            w(10.0, 1e-7, 90.0),
            w(20.0, -10.0, -45.0),
        ])
        .unwrap();
        let p = Point::new(10.0, 5.0);
        let every = (0..=2).fold(0u128, |m, k| m | 1 << k);
        assert_eq!(path.nearest_of(p, 0, 2, every).1, 1);
        assert_eq!(path.nearest_in(p, 0, 2).1, 1);
        assert_eq!(
            path.nearest_in(p, 0, 2).0.0.to_bits(),
            path.nearest_of(p, 0, 2, every).0.0.to_bits()
        );
    }

    #[test]
    fn a_correction_is_led_in_from_the_tool_and_spliced_behind_the_icus_answer() {
        let path = |pts: &[(f64, f64)]| {
            PlannedPath::new(&pts.iter().map(|&(x, y)| w(x, y, 0.0)).collect::<Vec<_>>()).unwrap()
        };
        let xs = |p: &PlannedPath| (0..p.len()).map(|i| p.waypoint(i).x_mm).collect::<Vec<_>>();
        // The crack point 50 mm ahead of the tool, 30 mm left of the path.
        let planned = path(&[(0.0, 0.0), (100.0, 0.0), (200.0, 0.0)]);
        let corrected = planned.corrected_at(Point::new(150.0, 30.0)).unwrap();
        let led = corrected.led_in_from(&Pose::new(100.0, 25.0, 0.0)).unwrap();
        assert_eq!(xs(&led), [100.0, 150.0, 200.0]);
        assert_eq!(led.start().position(), Point::new(100.0, 25.0));
        assert_eq!(led.end(), Point::new(200.0, 30.0));
        // A tool at or past the path's start adds nothing.
        assert_eq!(
            xs(&corrected.led_in_from(&Pose::new(150.0, 30.0, 0.0)).unwrap()),
            [150.0, 200.0]
        );
        // The ICU's answer from the reported point on keeps the lead-in behind it.
        let icu = path(&[(150.0, 30.0), (200.0, 31.0)]);
        let spliced = icu.spliced_after(&led).unwrap();
        assert_eq!(xs(&spliced), [100.0, 150.0, 200.0]);
        assert_eq!(spliced.end(), Point::new(200.0, 31.0));
        // Nothing behind: the answer as it is; too many: the farthest back go first.
        assert_eq!(xs(&icu.spliced_after(&icu).unwrap()), [150.0, 200.0]);
        let long: Vec<(f64, f64)> = (0..CAPACITY).map(|k| (k as f64, 0.0)).collect();
        let tail = path(&[(110.0, 0.0), (120.0, 0.0)]);
        let s = tail.spliced_after(&path(&long)).unwrap();
        assert_eq!(s.len(), CAPACITY);
        assert_eq!(xs(&s)[..2], [2.0, 3.0]);
        assert_eq!(xs(&s)[CAPACITY - 2..], [110.0, 120.0]);
    }

    #[test]
    fn bad_paths_are_refused_with_the_point() {
        assert_eq!(PlannedPath::new(&[]).unwrap_err(), PathError::Empty);
        assert_eq!(
            PlannedPath::new(&[w(0.0, 0.0, 0.0), w(-5.0, 0.0, 0.0)]).unwrap_err(),
            PathError::NotMonotonic { index: 1 }
        );
        assert_eq!(
            PlannedPath::new(&[w(0.0, f64::NAN, 0.0)]).unwrap_err(),
            PathError::NotFinite { index: 0 }
        );
        let many = [w(0.0, 0.0, 0.0); 100];
        assert_eq!(
            PlannedPath::new(&many).unwrap_err(),
            PathError::TooMany(100)
        );
    }
}
