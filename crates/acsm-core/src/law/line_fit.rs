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
    let theta = 0.5 * libm::atan2(2.0 * sxy, sxx - syy);
    let (c, s) = (libm::cos(theta), libm::sin(theta));
    let along = (last - first).dot(&Point::new(c, s));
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
}
