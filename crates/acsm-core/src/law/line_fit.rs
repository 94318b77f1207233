//! Least-squares crack direction through recent crack points (§4.7.5, §6.2.1).
//!
//! "The direction can be estimated geometrically from a line fitted through the most recent
//! crack points" — no time step, so no noisy numerical derivative. We fit the principal axis
//! (total least squares, so a crack running along y is as well-posed as one along x) and
//! orient it from the oldest point toward the newest.

use crate::geometry::Point;

/// Direction (rad) of the best line through `points` (oldest first), pointing from the first
/// toward the last; `None` for fewer than two distinct points.
pub fn fit_direction(points: impl Iterator<Item = Point> + Clone) -> Option<f64> {
    let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
    let mut first = None;
    let mut last = None;
    for p in points.clone() {
        n += 1.0;
        sx += p.x;
        sy += p.y;
        if first.is_none() {
            first = Some(p);
        }
        last = Some(p);
    }
    let (first, last) = (first?, last?);
    if n < 2.0 {
        return None;
    }
    let (mx, my) = (sx / n, sy / n);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p.x - mx, p.y - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    if sxx + syy < 1e-18 {
        return None;
    }
    let (x, y) = (sxx - syy, 2.0 * sxy);
    let theta = 0.5 * libm::atan2(y, x);
    // Which way the axis (cos θ, sin θ) points against first → last, without the cosine and
    // sine (software f64 calls on the Cortex-M4F, issue #15): by the half-angle identity
    // tan θ = y / (x + r), r = √(x² + y²), the axis is (x + r, y) scaled by a positive
    // number wherever x + r > 0; (0, ±1) on the half-line y = 0 > x, where θ = ±π/2 by
    // the sign of y's zero (atan2's); and (1, 0) at x = y = 0. The sign agrees with the
    // trigonometric form's but where the two vectors are perpendicular to rounding.
    let d = last - first;
    let xr = x + libm::sqrt(x * x + y * y);
    let along = if xr > 0.0 {
        d.x * xr + d.y * y
    } else if x < 0.0 {
        if theta >= 0.0 { d.y } else { -d.y }
    } else {
        // x = y = 0 (points spread alike every way): atan2(0, 0) = 0, the axis is x.
        d.x
    };
    Some(if along >= 0.0 {
        theta
    } else {
        crate::angle::wrap_rad(theta + core::f64::consts::PI)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn fits_lines_in_every_direction() {
        for k in 0..36 {
            let a = (k as f64 * 10.0 - 175.0).to_radians();
            let pts: Vec<Point> = (0..5)
                .map(|i| {
                    Point::new(
                        3.0 + i as f64 * 9.0 * a.cos(),
                        -2.0 + i as f64 * 9.0 * a.sin(),
                    ) + Point::new(-a.sin(), a.cos()) * if i % 2 == 0 { 0.2 } else { -0.2 }
                })
                .collect();
            let d = fit_direction(pts.iter().copied()).unwrap();
            assert!(crate::angle::wrap_rad(d - a).abs() < 0.02, "{a} -> {d}");
        }
        assert_eq!(fit_direction([Point::new(1.0, 1.0)].into_iter()), None);
    }

    /// The orientation without the cosine and sine is the trigonometric one: on point sets
    /// in every direction, each way round, on axes along x and y exactly (the half-line
    /// y = 0 > x of the identity) and isotropic ones (atan2(0, 0)).
    #[test]
    fn the_axis_is_oriented_as_the_trigonometric_form_orients_it() {
        let trig = |pts: &[Point]| {
            let n = pts.len() as f64;
            let m = pts.iter().fold(Point::zeros(), |a, p| a + p) / n;
            let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
            for p in pts {
                let d = p - m;
                sxx += d.x * d.x;
                syy += d.y * d.y;
                sxy += d.x * d.y;
            }
            let theta = 0.5 * libm::atan2(2.0 * sxy, sxx - syy);
            let along = (pts[pts.len() - 1] - pts[0]).dot(&Point::new(theta.cos(), theta.sin()));
            if along >= 0.0 {
                theta
            } else {
                crate::angle::wrap_rad(theta + core::f64::consts::PI)
            }
        };
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut sets: Vec<Vec<Point>> = Vec::new();
        for k in 0..720 {
            let a = (k as f64 * 0.5 - 180.0).to_radians();
            let n = 2 + k % 7;
            sets.push(
                (0..n)
                    .map(|i| {
                        Point::new(i as f64 * a.cos(), i as f64 * a.sin())
                            * (1.0 + 20.0 * rnd().abs())
                            + Point::new(rnd(), rnd()) * 0.3
                    })
                    .collect(),
            );
        }
        for &(dx, dy) in &[
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (3.0, 3.0),
            (-2.0, 2.0),
        ] {
            sets.push(
                (0..5)
                    .map(|i| Point::new(dx * i as f64, dy * i as f64))
                    .collect(),
            );
        }
        // Isotropic: the corners of a square, each way round.
        sets.push(vec![
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(0.0, 1.0),
        ]);
        sets.push(vec![
            Point::new(0.0, 1.0),
            Point::new(1.0, 1.0),
            Point::new(1.0, 0.0),
            Point::new(0.0, 0.0),
        ]);
        for pts in &sets {
            let got = fit_direction(pts.iter().copied()).unwrap();
            assert_eq!(got.to_bits(), trig(pts).to_bits(), "{pts:?}");
        }
    }
}
