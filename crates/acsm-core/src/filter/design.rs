//! Digital low-pass design: analog prototype → prewarped bilinear transform → sections.
//!
//! The steps and the pairing of poles and zeros follow `scipy.signal.iirfilter` and
//! `zpk2sos(pairing='nearest')`, so coefficients agree with scipy to rounding
//! (fixtures in `fixtures/filters.json`, made by `scripts/make_filter_fixtures.py`).

use super::complex::Complex;
use super::sos::{Biquad, MAX_SECTIONS, Sos};
use core::f64::consts::PI;
use core::fmt;

/// Highest order [`design`] accepts (four sections).
pub const MAX_ORDER: usize = 2 * MAX_SECTIONS;

/// Which analog prototype.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterKind {
    /// Chebyshev type I with this passband ripple (dB) — the report's choice (§3.3.2).
    Chebyshev1 { ripple_db: f64 },
    /// Maximally flat.
    Butterworth,
}

/// What to design. The default is the report's filter (§3.3.2, Fig 4.22): second-order
/// Chebyshev I, 4 Hz at the LSS's 33 Hz. The report does not give the ripple; we take
/// 0.5 dB, the smaller of the two usual choices, which overshoots less on a step of offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowpassSpec {
    pub kind: FilterKind,
    pub order: usize,
    pub cutoff_hz: f64,
    pub sample_rate_hz: f64,
}

impl Default for LowpassSpec {
    fn default() -> Self {
        Self {
            kind: FilterKind::Chebyshev1 { ripple_db: 0.5 },
            order: 2,
            cutoff_hz: 4.0,
            sample_rate_hz: 33.0,
        }
    }
}

/// Why a [`LowpassSpec`] cannot be designed; each variant names the bad parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DesignError {
    /// `order` must be 1..=8.
    Order(usize),
    /// `cutoff_hz` must lie strictly between 0 and half of `sample_rate_hz`.
    Cutoff { cutoff_hz: f64, nyquist_hz: f64 },
    /// `sample_rate_hz` must be positive and finite.
    SampleRate(f64),
    /// `ripple_db` must be positive and finite.
    Ripple(f64),
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Order(n) => write!(f, "filter order {n} is outside 1..={MAX_ORDER}"),
            Self::Cutoff {
                cutoff_hz,
                nyquist_hz,
            } => {
                write!(
                    f,
                    "cutoff {cutoff_hz} Hz is not inside (0, {nyquist_hz}) Hz (Nyquist)"
                )
            }
            Self::SampleRate(fs) => write!(f, "sample rate {fs} Hz must be positive"),
            Self::Ripple(r) => write!(f, "passband ripple {r} dB must be positive"),
        }
    }
}

impl core::error::Error for DesignError {}

/// Designs the low-pass described by `spec`.
pub fn design(spec: &LowpassSpec) -> Result<Sos, DesignError> {
    let n = spec.order;
    if n == 0 || n > MAX_ORDER {
        return Err(DesignError::Order(n));
    }
    let fs = spec.sample_rate_hz;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(DesignError::SampleRate(fs));
    }
    let nyquist_hz = fs / 2.0;
    if !(spec.cutoff_hz > 0.0 && spec.cutoff_hz < nyquist_hz) {
        return Err(DesignError::Cutoff {
            cutoff_hz: spec.cutoff_hz,
            nyquist_hz,
        });
    }

    // Analog prototype poles (cutoff 1 rad/s) and gain, as scipy's cheb1ap/buttap.
    let mut poles = [Complex::new(0.0, 0.0); MAX_ORDER];
    let mut gain;
    match spec.kind {
        FilterKind::Chebyshev1 { ripple_db } => {
            if !(ripple_db.is_finite() && ripple_db > 0.0) {
                return Err(DesignError::Ripple(ripple_db));
            }
            let eps = libm::sqrt(libm::pow(10.0, 0.1 * ripple_db) - 1.0);
            let mu = libm::asinh(1.0 / eps) / n as f64;
            for (i, p) in poles[..n].iter_mut().enumerate() {
                let m = -(n as f64) + 1.0 + 2.0 * i as f64;
                let theta = PI * m / (2.0 * n as f64);
                // p = -sinh(mu + iθ)
                *p = Complex::new(
                    -libm::sinh(mu) * libm::cos(theta),
                    -libm::cosh(mu) * libm::sin(theta),
                );
            }
            let mut k = Complex::new(1.0, 0.0);
            for p in &poles[..n] {
                k = k.mul(p.scale(-1.0));
            }
            gain = k.re;
            if n % 2 == 0 {
                gain /= libm::sqrt(1.0 + eps * eps);
            }
        }
        FilterKind::Butterworth => {
            for (i, p) in poles[..n].iter_mut().enumerate() {
                let m = -(n as f64) + 1.0 + 2.0 * i as f64;
                let a = PI * m / (2.0 * n as f64);
                *p = Complex::new(-libm::cos(a), -libm::sin(a));
            }
            gain = 1.0;
        }
    }

    // Prewarp, scale to the cutoff, bilinear transform (scipy's normalised fs = 2).
    let wn = spec.cutoff_hz / nyquist_hz;
    let warped = 4.0 * libm::tan(PI * wn / 2.0);
    let fs2 = Complex::new(4.0, 0.0);
    let mut den = Complex::new(1.0, 0.0);
    for p in &mut poles[..n] {
        *p = p.scale(warped);
        gain *= warped;
        den = den.mul(fs2.sub(*p));
        *p = fs2.add(*p).div(fs2.sub(*p));
    }
    gain /= den.re;

    Ok(pair_sections(&poles[..n], gain))
}

/// Digital pole groups: one entry per conjugate pair (the member with Im > 0) or real pole.
struct PoleGroup {
    pole: Complex,
    real: bool,
}

/// `zpk2sos(pairing='nearest')` specialised to a low-pass: every zero is at z = −1, and an
/// odd order gets an extra pole and zero at the origin. Sections are filled worst pole
/// (closest to the unit circle) first and then reversed, so the worst pair is applied last;
/// the gain goes into the first section applied.
fn pair_sections(poles: &[Complex], gain: f64) -> Sos {
    let n = poles.len();
    const TOL: f64 = 1e-9;
    let mut groups: [Option<PoleGroup>; MAX_SECTIONS + 1] = Default::default();
    let mut count = 0;
    let mut real_pole: Option<f64> = None;
    for p in poles {
        if p.im.abs() <= TOL * (1.0 + p.abs()) {
            real_pole = Some(p.re);
        } else if p.im > 0.0 {
            groups[count] = Some(PoleGroup {
                pole: *p,
                real: false,
            });
            count += 1;
        }
    }
    if let Some(r) = real_pole {
        groups[count] = Some(PoleGroup {
            pole: Complex::new(r, 0.0),
            real: true,
        });
        count += 1;
    }
    // Zeros: n at −1, and one at the origin for an odd order.
    let mut zeros_at_minus_one = n;
    let mut zero_at_origin = n % 2 == 1;

    let mut out = [Biquad::IDENTITY; MAX_SECTIONS];
    let mut used = [false; MAX_SECTIONS + 1];
    for si in 0..count {
        // Worst remaining pole.
        let mut best = usize::MAX;
        let mut best_d = f64::INFINITY;
        for (gi, g) in groups[..count].iter().enumerate() {
            let g = g.as_ref().expect("groups[..count] are filled");
            let d = (1.0 - g.pole.abs()).abs();
            if !used[gi] && d < best_d {
                best_d = d;
                best = gi;
            }
        }
        used[best] = true;
        let g = groups[best].as_ref().expect("chosen group exists");
        let p1 = g.pole;
        // Nearest zero to p1 first, then the nearest real zero (all zeros are real here).
        let mut take_zero = || -> f64 {
            let d_origin = p1.abs();
            let d_minus_one = p1.sub(Complex::new(-1.0, 0.0)).abs();
            if zero_at_origin && (zeros_at_minus_one == 0 || d_origin < d_minus_one) {
                zero_at_origin = false;
                0.0
            } else {
                zeros_at_minus_one -= 1;
                -1.0
            }
        };
        let z1 = take_zero();
        let z2 = take_zero();
        let (a1, a2) = if g.real {
            // The real pole is paired with the pole at the origin.
            (-p1.re, 0.0)
        } else {
            (-2.0 * p1.re, p1.re * p1.re + p1.im * p1.im)
        };
        out[si] = Biquad {
            b: [1.0, -(z1 + z2), z1 * z2],
            a: [a1, a2],
        };
    }
    out[..count].reverse();
    for b in &mut out[0].b {
        *b *= gain;
    }
    Sos::from_sections(&out[..count]).expect("at most MAX_SECTIONS groups")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SPEC §1.2 quotes scipy.signal.cheby1(2, 0.5, 4/16.5): the report's default filter.
    #[test]
    fn default_is_the_reports_filter() {
        let sos = design(&LowpassSpec::default()).unwrap();
        let q = sos.sections()[0];
        let want_b = [0.1264852, 0.25297039, 0.1264852];
        let want_a = [-0.83473497, 0.37065463];
        for i in 0..3 {
            assert!((q.b[i] - want_b[i]).abs() < 1e-8);
        }
        for i in 0..2 {
            assert!((q.a[i] - want_a[i]).abs() < 1e-8);
        }
        // Even-order Chebyshev I sits at the bottom of its ripple at DC.
        assert!((sos.dc_gain() - libm::pow(10.0, -0.5 / 20.0)).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_named() {
        let mut s = LowpassSpec::default();
        s.order = 9;
        assert_eq!(design(&s), Err(DesignError::Order(9)));
        s.order = 2;
        s.cutoff_hz = 16.5;
        assert!(matches!(design(&s), Err(DesignError::Cutoff { .. })));
        s.cutoff_hz = 4.0;
        s.kind = FilterKind::Chebyshev1 { ripple_db: -1.0 };
        assert_eq!(design(&s), Err(DesignError::Ripple(-1.0)));
    }
}
