//! An SVG figure in the manner of the report's Fig 5.9–5.14: the crack against the tool
//! path (top), the true offset over time (middle), the orientation error (bottom).
//! Hand-written SVG: polyline panels with axes, 1-2-5 ticks and a grid ([`nice_ticks`]) need
//! no plotting library (issue #14 weighed `plotters`: its SVG backend draws the same
//! elements, for a dependency tree and a coordinate API this file does not need). The
//! three-sensor comparison ([`crate::compare::svg`]) draws on the same panels.

use crate::sim::SimOutput;
use acsm_lss::Crack;
use std::fmt::Write;

const W: f64 = 900.0;

/// Tick values in `[lo, hi]` at a step of 1, 2 or 5 × 10ᵏ: the step whose count of ticks in
/// the range is nearest `target`, never fewer than two when the range is finite and non-empty.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![];
    }
    let target = target.max(2) as i64;
    let count = |step: f64| (hi / step).floor() as i64 - (lo / step).ceil() as i64 + 1;
    let top = 10f64.powf((hi - lo).log10().ceil());
    // Steps from the range's decade down: 10ᵏ, 5·10ᵏ⁻¹, 2·10ᵏ⁻¹, 10ᵏ⁻¹, …
    let mut best = top;
    for k in 0..12 {
        let decade = top / 10f64.powi(k);
        for step in [decade, decade / 2.0, decade / 5.0] {
            let n = count(step);
            let better = (n - target).abs() < (count(best) - target).abs();
            if n >= 2 && (count(best) < 2 || better) {
                best = step;
            }
        }
    }
    let (first, last) = ((lo / best).ceil() as i64, (hi / best).floor() as i64);
    (first..=last).map(|k| k as f64 * best).collect()
}

/// A tick's label: as many decimals as the step needs.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!(
        "{:.*}",
        decimals,
        if v.abs() < step * 1e-9 { 0.0 } else { v }
    )
}

pub(crate) struct Panel {
    pub x0: f64,
    pub y0: f64,
    pub w: f64,
    pub h: f64,
    pub xr: (f64, f64),
    pub yr: (f64, f64),
}

impl Panel {
    pub(crate) fn px(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x - self.xr.0) / (self.xr.1 - self.xr.0).max(1e-9);
        let fy = (y - self.yr.0) / (self.yr.1 - self.yr.0).max(1e-9);
        (self.x0 + fx * self.w, self.y0 + self.h - fy * self.h)
    }
    pub(crate) fn polyline(
        &self,
        svg: &mut String,
        xs: &[f64],
        ys: &[f64],
        colour: &str,
        stride: usize,
    ) {
        let mut pts = String::new();
        for k in (0..xs.len()).step_by(stride.max(1)) {
            let (a, b) = self.px(xs[k], ys[k]);
            let _ = write!(pts, "{a:.1},{b:.1} ");
        }
        let _ = writeln!(
            svg,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{pts}"/>"#
        );
    }
    pub(crate) fn frame(&self, svg: &mut String, title: &str, xlabel: &str, ylabel: &str) {
        let _ = writeln!(
            svg,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#fff" stroke="#444"/>"##,
            self.x0, self.y0, self.w, self.h
        );
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="14" font-family="sans-serif">{title}</text>"#,
            self.x0,
            self.y0 - 8.0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="11" font-family="sans-serif" text-anchor="end">{xlabel}</text>"#,
            self.x0 + self.w,
            self.y0 + self.h + 28.0
        );
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" font-size="11" font-family="sans-serif">{ylabel}</text>"#,
            self.x0 + 4.0,
            self.y0 + 14.0
        );
        // Ticks and grid on both axes.
        let xt = nice_ticks(self.xr.0, self.xr.1, (self.w / 70.0).round() as usize);
        let yt = nice_ticks(
            self.yr.0,
            self.yr.1,
            (self.h / 40.0).round().max(2.0) as usize,
        );
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        for v in &xt {
            let (x, _) = self.px(*v, self.yr.0);
            let _ = writeln!(
                svg,
                r##"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="#e2e2e2"/><line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="#444"/><text x="{x:.1}" y="{}" font-size="10" font-family="sans-serif" text-anchor="middle">{}</text>"##,
                self.y0,
                self.y0 + self.h,
                self.y0 + self.h,
                self.y0 + self.h + 4.0,
                self.y0 + self.h + 14.0,
                tick_label(*v, xstep)
            );
        }
        for v in &yt {
            let (_, y) = self.px(self.xr.0, *v);
            let _ = writeln!(
                svg,
                r##"<line x1="{}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#e2e2e2"/><line x1="{}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#444"/><text x="{}" y="{:.1}" font-size="10" font-family="sans-serif" text-anchor="end">{}</text>"##,
                self.x0,
                self.x0 + self.w,
                self.x0 - 4.0,
                self.x0,
                self.x0 - 6.0,
                y + 3.5,
                tick_label(*v, ystep)
            );
        }
    }
}

/// Renders the figure for one run.
pub fn svg(crack: &Crack, out: &SimOutput, title: &str) -> String {
    let s = &out.series;
    let (lo, hi) = crack.bounds();
    let (mut x0, mut x1, mut y0, mut y1) = (lo.x, hi.x, lo.y, hi.y);
    for k in 0..s.x_mm.len() {
        x0 = x0.min(s.x_mm[k]);
        x1 = x1.max(s.x_mm[k]);
        y0 = y0.min(s.y_mm[k]);
        y1 = y1.max(s.y_mm[k]);
    }
    // Equal scales on x and y for the path.
    let pw = W - 100.0;
    let span = (x1 - x0).max(1.0);
    let ph = ((y1 - y0 + 20.0) / span * pw).clamp(120.0, 420.0);
    let yc = 0.5 * (y0 + y1);
    let half_y = 0.5 * ph / pw * span;
    let path = Panel {
        x0: 70.0,
        y0: 60.0,
        w: pw,
        h: ph,
        xr: (x0, x0 + span),
        yr: (yc - half_y, yc + half_y),
    };
    let tmax = s.t_s.last().copied().unwrap_or(1.0);
    let omax = s.true_offset_mm.iter().cloned().fold(1.0, f64::max);
    let off = Panel {
        x0: 70.0,
        y0: 60.0 + ph + 70.0,
        w: pw,
        h: 160.0,
        xr: (0.0, tmax),
        yr: (0.0, omax * 1.1),
    };
    let herr: Vec<f64> = s.heading_error_rad.iter().map(|h| h.to_degrees()).collect();
    let hmax = herr.iter().map(|h| h.abs()).fold(5.0, f64::max).min(90.0);
    let hp = Panel {
        x0: 70.0,
        y0: off.y0 + 160.0 + 70.0,
        w: pw,
        h: 160.0,
        xr: (0.0, tmax),
        yr: (-hmax, hmax),
    };
    let height = hp.y0 + hp.h + 50.0;

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{height:.0}" viewBox="0 0 {W} {height:.0}"><rect width="100%" height="100%" fill="#fafafa"/>"##
    );
    let m = &out.summary;
    let _ = writeln!(
        svg,
        r#"<text x="70" y="24" font-size="16" font-family="sans-serif" font-weight="bold">{title} — RMS {:.2} mm, max {:.2} mm, {:.0} mm/s, {}</text>"#,
        m.rms_offset_mm,
        m.max_offset_mm,
        m.mean_speed_mm_s,
        if m.completed {
            "completed"
        } else {
            "not completed"
        }
    );
    path.frame(
        &mut svg,
        "crack (grey) and tool path (blue)",
        "x (mm)",
        "y (mm)",
    );
    // The crack: visible segments thick grey, gaps dashed.
    for seg in &crack.segments {
        let (a, b) = (path.px(seg.a.x, seg.a.y), path.px(seg.b.x, seg.b.y));
        let style = if seg.visible() {
            r##"stroke="#999" stroke-width="5""##
        } else {
            r##"stroke="#999" stroke-width="1.5" stroke-dasharray="3,3""##
        };
        let _ = writeln!(
            svg,
            r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" {style}/>"#,
            a.0, a.1, b.0, b.1
        );
    }
    let stride = (s.x_mm.len() / 3000).max(1);
    path.polyline(&mut svg, &s.x_mm, &s.y_mm, "#1f5fbf", stride);
    off.frame(
        &mut svg,
        "true distance from the tool to the crack centreline",
        "time (s)",
        "mm",
    );
    let limit = 25.4f64.min(omax * 1.1);
    if limit < omax * 1.1 {
        let (a, b) = (off.px(0.0, limit), off.px(tmax, limit));
        let _ = writeln!(
            svg,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#c33" stroke-dasharray="4,3"/>"##,
            a.0, a.1, b.0, b.1
        );
    }
    off.polyline(&mut svg, &s.t_s, &s.true_offset_mm, "#1f5fbf", stride);
    hp.frame(
        &mut svg,
        "orientation error: crack heading − tool heading",
        "time (s)",
        "deg",
    );
    hp.polyline(&mut svg, &s.t_s, &herr, "#bf5f1f", stride);
    svg.push_str("</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_step_by_one_two_or_five_and_stay_in_range() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        assert_eq!(nice_ticks(-0.5, 12.0, 3), vec![0.0, 5.0, 10.0]);
        // ±44.7°: a step of 50 would leave the 0 tick alone.
        assert_eq!(
            nice_ticks(-44.7, 44.7, 4),
            vec![-40.0, -20.0, 0.0, 20.0, 40.0]
        );
        for (lo, hi, n) in [
            (0.013, 0.087, 8),
            (-37.3, 91.8, 4),
            (3.0, 3.4, 5),
            (-1e5, 7.0, 6),
        ] {
            let t = nice_ticks(lo, hi, n);
            let eps = 1e-9 * (hi - lo);
            assert!(
                t.len() >= 2 && t[0] >= lo - eps && *t.last().unwrap() <= hi + eps,
                "{t:?}"
            );
            let step = t[1] - t[0];
            let mantissa = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
                "{lo} {hi}: step {step}"
            );
        }
        assert!(nice_ticks(1.0, 1.0, 5).is_empty() && nice_ticks(0.0, f64::NAN, 5).is_empty());
        assert_eq!(tick_label(2.5, 0.5), "2.5");
        assert_eq!(tick_label(-1e-17, 0.01), "0.00");
    }
}
