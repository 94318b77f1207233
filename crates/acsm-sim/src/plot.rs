//! An SVG figure in the manner of the report's Fig 5.9–5.14: the crack against the tool
//! path (top), the true offset over time (middle), the orientation error (bottom).
//! Hand-written SVG: three polyline panels need no plotting library.

use crate::sim::SimOutput;
use acsm_lss::Crack;
use std::fmt::Write;

const W: f64 = 900.0;

struct Panel {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
    xr: (f64, f64),
    yr: (f64, f64),
}

impl Panel {
    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x - self.xr.0) / (self.xr.1 - self.xr.0).max(1e-9);
        let fy = (y - self.yr.0) / (self.yr.1 - self.yr.0).max(1e-9);
        (self.x0 + fx * self.w, self.y0 + self.h - fy * self.h)
    }
    fn polyline(&self, svg: &mut String, xs: &[f64], ys: &[f64], colour: &str, stride: usize) {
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
    fn frame(&self, svg: &mut String, title: &str, xlabel: &str, ylabel: &str) {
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
        for (v, anchor_x, anchor_y) in [
            (self.yr.0, self.x0 - 4.0, self.y0 + self.h),
            (self.yr.1, self.x0 - 4.0, self.y0 + 10.0),
        ] {
            let _ = writeln!(
                svg,
                r#"<text x="{anchor_x}" y="{anchor_y}" font-size="10" font-family="sans-serif" text-anchor="end">{v:.0}</text>"#
            );
        }
        for (v, ax) in [(self.xr.0, self.x0), (self.xr.1, self.x0 + self.w)] {
            let _ = writeln!(
                svg,
                r#"<text x="{ax}" y="{}" font-size="10" font-family="sans-serif" text-anchor="middle">{v:.0}</text>"#,
                self.y0 + self.h + 14.0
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
