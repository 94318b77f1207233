//! Bring-up: the spectrum of the LSS offsets while following, and the low-pass filter it
//! calls for (§4.7.4, issue #14 `acsm lss-spectrum`).
//!
//! §4.7.4 chose the LSS filter — second-order Chebyshev I, 4 Hz at 33 Hz — by looking at
//! what the offsets hold: the crack's own lateral motion at low frequency, sensor and
//! texture noise spread flat over the band. The same, measured on a log:
//!
//! 1. the raw offsets while a crack is in view, resampled at the profile rate over the
//!    longest stretch without a gap, the linear trend removed, a (periodic) Hann window;
//! 2. a one-sided periodogram (mm²/Hz; a direct DFT: a run has a few hundred samples) —
//!    `scipy.signal.periodogram(x, fs, window="hann", detrend="linear")` to rounding;
//! 3. the **noise floor**: the median density over the upper half of the band;
//! 4. the **signal edge**: the highest frequency below the upper half where the density,
//!    smoothed over three bins, stands `SIGNAL_OVER_FLOOR` (10 dB) above the floor;
//! 5. the **cutoff**: that edge, rounded up to 0.5 Hz; the **order**: the lowest (1–8)
//!    whose Chebyshev I (0.5 dB ripple) attenuates twice the cutoff (or the band's top, if
//!    lower) by the asked rejection.

use acsm_core::filter::{FilterKind, LowpassSpec, design};
use std::fmt::Write;

/// How far above the noise floor a density counts as signal (10 dB).
pub const SIGNAL_OVER_FLOOR: f64 = 10.0;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    #[error("only {0} offsets with a crack in view in one stretch; at least 32 are needed")]
    TooFew(usize),
    #[error("the offsets' times do not increase (a sample period of {0} s)")]
    BadTimes(f64),
    #[error("the asked rejection {0} dB is not between 1 and 120 dB")]
    Rejection(f64),
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spectrum {
    pub sample_hz: f64,
    pub samples: usize,
    pub freq_hz: Vec<f64>,
    /// One-sided power spectral density (mm²/Hz).
    pub psd_mm2_hz: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Recommendation {
    pub noise_floor_mm2_hz: f64,
    pub signal_edge_hz: f64,
    pub cutoff_hz: f64,
    pub order: usize,
    /// Where the rejection is asked (Hz) and what the recommended filter gives there (dB).
    pub rejection_at_hz: f64,
    pub rejection_db: f64,
    pub asked_db: f64,
}

impl Recommendation {
    /// The `[filter]` section of a config that sets it.
    pub fn toml(&self) -> String {
        format!(
            "[filter]\nenabled = true\nkind = \"chebyshev1\"\norder = {}\ncutoff_hz = {}\nripple_db = 0.5\n",
            self.order, self.cutoff_hz
        )
    }
}

/// The longest run of finite offsets, resampled at the median period.
fn stretch(t_s: &[f64], offset_mm: &[f64]) -> Result<(f64, Vec<f64>), SpectrumError> {
    let pts: Vec<(f64, f64)> = t_s
        .iter()
        .zip(offset_mm)
        .filter(|(t, _)| t.is_finite())
        .map(|(&t, &o)| (t, o))
        .collect();
    let mut dts: Vec<f64> = pts.windows(2).map(|w| w[1].0 - w[0].0).collect();
    if dts.len() < 31 {
        return Err(SpectrumError::TooFew(
            pts.iter().filter(|p| p.1.is_finite()).count(),
        ));
    }
    dts.sort_by(f64::total_cmp);
    // The median (of the middle two for an even count).
    let m = dts.len() / 2;
    let period = if dts.len() % 2 == 0 {
        0.5 * (dts[m - 1] + dts[m])
    } else {
        dts[m]
    };
    if !(period.is_finite() && period > 0.0) {
        return Err(SpectrumError::BadTimes(period));
    }
    // Runs of finite offsets; a missing one (no crack) or a pause over 3 periods ends one.
    let (mut best, mut run): (Vec<(f64, f64)>, Vec<(f64, f64)>) = (Vec::new(), Vec::new());
    for &(t, o) in &pts {
        let joins = run.last().is_some_and(|&(tl, _)| t - tl <= 3.0 * period);
        if !o.is_finite() || !joins {
            if run.len() > best.len() {
                best = std::mem::take(&mut run);
            }
            run.clear();
        }
        if o.is_finite() {
            run.push((t, o));
        }
    }
    if run.len() > best.len() {
        best = run;
    }
    if best.len() < 32 {
        return Err(SpectrumError::TooFew(best.len()));
    }
    let (t0, t1) = (best[0].0, best[best.len() - 1].0);
    let n = ((t1 - t0) / period).floor() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    for i in 0..n {
        let t = t0 + i as f64 * period;
        while k + 2 < best.len() && best[k + 1].0 < t {
            k += 1;
        }
        let (a, b) = (best[k], best[(k + 1).min(best.len() - 1)]);
        let f = if b.0 > a.0 {
            ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(a.1 + f * (b.1 - a.1));
    }
    Ok((1.0 / period, out))
}

/// The periodogram of the offsets at times `t_s` (NaN: no crack in view).
pub fn spectrum(t_s: &[f64], offset_mm: &[f64]) -> Result<Spectrum, SpectrumError> {
    let (fs, mut x) = stretch(t_s, offset_mm)?;
    let n = x.len();
    // Linear trend out (a crack at a slant to the path is a ramp, not a frequency).
    let (mt, mx) = ((n as f64 - 1.0) / 2.0, x.iter().sum::<f64>() / n as f64);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        sxy += (i as f64 - mt) * (v - mx);
        sxx += (i as f64 - mt).powi(2);
    }
    let slope = sxy / sxx.max(1e-12);
    let mut wsum = 0.0;
    for (i, v) in x.iter_mut().enumerate() {
        // The periodic Hann window, as `scipy.signal.periodogram(window="hann")`.
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos();
        *v = (*v - mx - slope * (i as f64 - mt)) * w;
        wsum += w * w;
    }
    let bins = n / 2 + 1;
    let (mut freq, mut psd) = (Vec::with_capacity(bins), Vec::with_capacity(bins));
    for k in 0..bins {
        let (mut re, mut im) = (0.0, 0.0);
        let w = -2.0 * std::f64::consts::PI * k as f64 / n as f64;
        for (i, v) in x.iter().enumerate() {
            let (s, c) = (w * i as f64).sin_cos();
            re += v * c;
            im += v * s;
        }
        let one_sided = if k == 0 || (n % 2 == 0 && k == n / 2) {
            1.0
        } else {
            2.0
        };
        freq.push(k as f64 * fs / n as f64);
        psd.push(one_sided * (re * re + im * im) / (fs * wsum));
    }
    Ok(Spectrum {
        sample_hz: fs,
        samples: n,
        freq_hz: freq,
        psd_mm2_hz: psd,
    })
}

/// The spectrum of a log's raw offsets (`/lss/offset`: `log_time_s`, `raw_mm`) and the
/// filter it calls for — what `acsm lss-spectrum` and `acsm.lss_spectrum` report.
pub fn of_log(
    cols: &crate::log::Columns,
    rejection_db: f64,
) -> Result<(Spectrum, Recommendation), SpectrumError> {
    let empty = Vec::new();
    let off = cols.get("/lss/offset");
    let col = |k: &str| off.and_then(|c| c.get(k)).unwrap_or(&empty);
    let s = spectrum(col("log_time_s"), col("raw_mm"))?;
    let r = recommend(&s, rejection_db)?;
    Ok((s, r))
}

/// |H(f)| of a design.
pub fn gain(spec: &LowpassSpec, f_hz: f64) -> f64 {
    let Ok(sos) = design(spec) else {
        return f64::NAN;
    };
    let w = 2.0 * std::f64::consts::PI * f_hz / spec.sample_rate_hz;
    let (c1, s1, c2, s2) = (w.cos(), -w.sin(), (2.0 * w).cos(), -(2.0 * w).sin());
    sos.sections().iter().fold(1.0, |g, q| {
        let num = (
            q.b[0] + q.b[1] * c1 + q.b[2] * c2,
            q.b[1] * s1 + q.b[2] * s2,
        );
        let den = (1.0 + q.a[0] * c1 + q.a[1] * c2, q.a[0] * s1 + q.a[1] * s2);
        g * num.0.hypot(num.1) / den.0.hypot(den.1)
    })
}

/// The filter `s` calls for, rejecting noise by `rejection_db` (module docs).
pub fn recommend(s: &Spectrum, rejection_db: f64) -> Result<Recommendation, SpectrumError> {
    if !(1.0..=120.0).contains(&rejection_db) {
        return Err(SpectrumError::Rejection(rejection_db));
    }
    let nyq = s.sample_hz / 2.0;
    let upper: Vec<f64> = {
        let mut v: Vec<f64> = s
            .freq_hz
            .iter()
            .zip(&s.psd_mm2_hz)
            .filter(|(f, _)| **f >= nyq / 2.0)
            .map(|(_, p)| *p)
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let floor = upper[upper.len() / 2].max(1e-30);
    let smooth = |k: usize| {
        let lo = k.saturating_sub(1);
        let hi = (k + 1).min(s.psd_mm2_hz.len() - 1);
        s.psd_mm2_hz[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64
    };
    let bin = s.freq_hz[1];
    let edge = (1..s.freq_hz.len())
        .filter(|&k| s.freq_hz[k] < nyq / 2.0 && smooth(k) >= floor * SIGNAL_OVER_FLOOR)
        .map(|k| s.freq_hz[k])
        .fold(bin, f64::max);
    let cutoff = ((edge.max(2.0 * bin) * 2.0).ceil() / 2.0).min(0.45 * s.sample_hz);
    let at = (2.0 * cutoff).min(0.49 * s.sample_hz);
    let spec = |order| LowpassSpec {
        kind: FilterKind::Chebyshev1 { ripple_db: 0.5 },
        order,
        cutoff_hz: cutoff,
        sample_rate_hz: s.sample_hz,
    };
    let db = |order| -20.0 * gain(&spec(order), at).log10();
    let order = (1..=8).find(|&n| db(n) >= rejection_db).unwrap_or(8);
    Ok(Recommendation {
        noise_floor_mm2_hz: floor,
        signal_edge_hz: edge,
        cutoff_hz: cutoff,
        order,
        rejection_at_hz: at,
        rejection_db: db(order),
        asked_db: rejection_db,
    })
}

/// The spectrum in dB with the floor, the edge and the recommended filter's response, as
/// SVG: real axes, ticks every 2 Hz and 10 dB.
pub fn svg(s: &Spectrum, r: &Recommendation, title: &str) -> String {
    let (w, h, x0, y0, pw, ph) = (820.0, 460.0, 70.0, 40.0, 720.0, 360.0);
    let nyq = s.sample_hz / 2.0;
    let db: Vec<f64> = s
        .psd_mm2_hz
        .iter()
        .map(|p| 10.0 * p.max(1e-30).log10())
        .collect();
    let floor_db = 10.0 * r.noise_floor_mm2_hz.log10();
    let top = db.iter().cloned().fold(floor_db, f64::max);
    let (ymax, ymin) = (
        (top / 10.0).ceil() * 10.0,
        ((floor_db - 40.0) / 10.0).floor() * 10.0,
    );
    let px = |f: f64| x0 + f / nyq * pw;
    let py = |d: f64| y0 + ph - (d.clamp(ymin, ymax) - ymin) / (ymax - ymin) * ph;
    let mut o = String::new();
    let _ = writeln!(
        o,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif"><rect width="100%" height="100%" fill="#fff"/>"##
    );
    let _ = writeln!(o, r#"<text x="{x0}" y="24" font-size="15">{title}</text>"#);
    let mut f = 0.0;
    while f <= nyq + 1e-9 {
        let x = px(f);
        let _ = writeln!(
            o,
            r##"<line x1="{x:.1}" y1="{y0}" x2="{x:.1}" y2="{}" stroke="#ddd"/><text x="{x:.1}" y="{}" font-size="11" text-anchor="middle">{f:.0}</text>"##,
            y0 + ph,
            y0 + ph + 16.0
        );
        f += 2.0;
    }
    let mut d = ymin;
    while d <= ymax + 1e-9 {
        let y = py(d);
        let _ = writeln!(
            o,
            r##"<line x1="{x0}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" font-size="11" text-anchor="end">{d:.0}</text>"##,
            x0 + pw,
            x0 - 6.0,
            y + 4.0
        );
        d += 10.0;
    }
    let _ = writeln!(
        o,
        r##"<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="#444"/><text x="{}" y="{}" font-size="12" text-anchor="middle">frequency (Hz)</text><text x="16" y="{}" font-size="12" transform="rotate(-90 16 {})" text-anchor="middle">offset PSD (dB re 1 mm²/Hz)</text>"##,
        x0 + pw / 2.0,
        y0 + ph + 34.0,
        y0 + ph / 2.0,
        y0 + ph / 2.0
    );
    let line = |o: &mut String, pts: &[(f64, f64)], colour: &str, dash: &str| {
        let p: String = pts
            .iter()
            .map(|(a, b)| format!("{:.1},{:.1} ", px(*a), py(*b)))
            .collect();
        let _ = writeln!(
            o,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1.6" stroke-dasharray="{dash}" points="{p}"/>"#
        );
    };
    let pts: Vec<(f64, f64)> = s.freq_hz.iter().cloned().zip(db.iter().cloned()).collect();
    line(&mut o, &pts, "#1f77b4", "");
    line(
        &mut o,
        &[(0.0, floor_db), (nyq, floor_db)],
        "#7f7f7f",
        "6 4",
    );
    let spec = LowpassSpec {
        kind: FilterKind::Chebyshev1 { ripple_db: 0.5 },
        order: r.order,
        cutoff_hz: r.cutoff_hz,
        sample_rate_hz: s.sample_hz,
    };
    // The filter's response, drawn from the top of the spectrum down.
    let resp: Vec<(f64, f64)> = (0..=200)
        .map(|i| {
            let f = nyq * i as f64 / 200.0;
            (f, ymax + 20.0 * gain(&spec, f).max(1e-12).log10())
        })
        .collect();
    line(&mut o, &resp, "#d62728", "");
    for (f, label, colour) in [
        (r.signal_edge_hz, "signal edge", "#2ca02c"),
        (r.cutoff_hz, "cutoff", "#d62728"),
    ] {
        let x = px(f);
        let _ = writeln!(
            o,
            r#"<line x1="{x:.1}" y1="{y0}" x2="{x:.1}" y2="{}" stroke="{colour}" stroke-dasharray="3 3"/><text x="{:.1}" y="{}" font-size="11" fill="{colour}">{label} {f:.1} Hz</text>"#,
            y0 + ph,
            x + 4.0,
            y0 + 14.0 + if label == "cutoff" { 14.0 } else { 0.0 }
        );
    }
    let _ = writeln!(
        o,
        r##"<text x="{}" y="{}" font-size="11" text-anchor="end">blue: offsets · grey: noise floor · red: order-{} Chebyshev I at {} Hz ({:.0} dB at {:.1} Hz)</text></svg>"##,
        x0 + pw,
        y0 + ph - 8.0,
        r.order,
        r.cutoff_hz,
        r.rejection_db,
        r.rejection_at_hz
    );
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1.5 Hz "crack wander" of 3 mm plus white noise of 0.3 mm at 33 Hz: the floor is the
    /// noise's density (σ²/(fs/2)), the edge just above 1.5 Hz, and the order rejects by
    /// what is asked at twice the cutoff.
    #[test]
    fn a_wander_in_white_noise_is_found_and_filtered() {
        let fs = 33.0;
        let mut state = 12345u64;
        let mut noise = || {
            // Box–Muller on a small LCG: deterministic, no dependency.
            let mut u = || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
        };
        let n = 660;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|t| 3.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin() + 0.3 * noise())
            .collect();
        let s = spectrum(&t, &x).unwrap();
        assert!((s.sample_hz - fs).abs() < 1e-9 && s.samples == n);
        // The peak at 1.5 Hz.
        let k = (0..s.psd_mm2_hz.len())
            .max_by(|&a, &b| s.psd_mm2_hz[a].total_cmp(&s.psd_mm2_hz[b]))
            .unwrap();
        assert!(
            (s.freq_hz[k] - 1.5).abs() <= s.freq_hz[1],
            "{}",
            s.freq_hz[k]
        );
        // Parseval: the noise floor is the white noise's density, within a factor of 2.
        let r = recommend(&s, 40.0).unwrap();
        let want = 0.09 / (fs / 2.0);
        assert!(
            r.noise_floor_mm2_hz > want / 2.0 && r.noise_floor_mm2_hz < want * 2.0,
            "{r:?}"
        );
        assert!(r.signal_edge_hz >= 1.4 && r.signal_edge_hz < 3.0, "{r:?}");
        assert!(r.cutoff_hz >= r.signal_edge_hz && r.cutoff_hz <= r.signal_edge_hz + 0.5);
        assert!(r.rejection_db >= 40.0, "{r:?}");
        // One order less would not do.
        if r.order > 1 {
            let spec = LowpassSpec {
                kind: FilterKind::Chebyshev1 { ripple_db: 0.5 },
                order: r.order - 1,
                cutoff_hz: r.cutoff_hz,
                sample_rate_hz: fs,
            };
            assert!(-20.0 * gain(&spec, r.rejection_at_hz).log10() < 40.0);
        }
        assert!(svg(&s, &r, "test").contains("</svg>"));
    }

    #[test]
    fn the_report_filter_s_gain_is_scipy_s() {
        // scipy.signal.cheby1(2, 0.5, 4, fs=33, output='sos'); sosfreqz at 0, 4 and 8 Hz:
        // |H| = 0.94406088 (an even order's ripple, −0.5 dB, at DC and at the edge) and
        // 0.26670152.
        let spec = LowpassSpec::default();
        for (f, want) in [
            (0.0, 0.944_060_88),
            (4.0, 0.944_060_88),
            (8.0, 0.266_701_52),
        ] {
            assert!(
                (gain(&spec, f) - want).abs() < 1e-6,
                "{f} Hz: {}",
                gain(&spec, f)
            );
        }
    }

    #[test]
    fn too_few_offsets_or_a_bad_rejection_are_typed_errors() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.03).collect();
        assert!(matches!(spectrum(&t, &t), Err(SpectrumError::TooFew(_))));
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.03).collect();
        let mut x: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        // Gaps every 20 samples: no stretch of 32.
        for k in (0..100).step_by(20) {
            x[k] = f64::NAN;
        }
        assert!(matches!(spectrum(&t, &x), Err(SpectrumError::TooFew(19))));
        let x: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let s = spectrum(&t, &x).unwrap();
        assert!(matches!(
            recommend(&s, 0.0),
            Err(SpectrumError::Rejection(_))
        ));
    }
}
