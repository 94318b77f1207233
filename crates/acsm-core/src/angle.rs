//! Angle wrapping. The KAREL listings keep every angle in ±180° (App. D, `gen_point`).

use core::f64::consts::PI;

/// Wraps degrees into (−180, 180].
pub fn wrap_deg(a: f64) -> f64 {
    let mut r = libm::fmod(a, 360.0);
    if r > 180.0 {
        r -= 360.0;
    } else if r <= -180.0 {
        r += 360.0;
    }
    r
}

/// Wraps radians into (−π, π].
pub fn wrap_rad(a: f64) -> f64 {
    let mut r = libm::fmod(a, 2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    } else if r <= -PI {
        r += 2.0 * PI;
    }
    r
}

/// Wraps radians into (−π, π], in f32 (the target's FPU is single precision, issue #15).
pub fn wrap_rad_f32(a: f32) -> f32 {
    use core::f32::consts::PI;
    let mut r = libm::fmodf(a, 2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    } else if r <= -PI {
        r += 2.0 * PI;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn wraps_into_half_open_interval() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(725.0), 5.0);
        assert!((wrap_rad(3.0 * PI) - PI).abs() < 1e-12);
    }
}
