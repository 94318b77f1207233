//! Today's detector until issue #16: the report's gradient rule (§3.2) made robust — kept
//! beside the groove detector as `method = "gradient"` so that the two can be compared on
//! the same profiles (`docs/results.md`, "The detector on families it was not written for").
//!
//! 1. (dropped points are bridged by the caller, [`super::bridge`]);
//! 2. single-point spikes are removed by a 3-point median (a crack ≥ 3 points wide survives);
//! 3. a tilted or slightly curved road is removed by a least-squares quadratic baseline,
//!    refitted without the points that lie below it (the crack itself);
//! 4. the *average roughness* is the mean |difference| of consecutive residual heights; an
//!    edge is a run of consecutive steps steeper than `edge_factor` times it;
//! 5. a candidate is a falling edge followed by a rising edge, `min_width_mm..max_width_mm`
//!    apart, whose floor lies at least `min_depth_sigma` RMS roughnesses (and
//!    `min_depth_mm`) below the surface, and whose walls each drop at least 60% of that depth;
//! 6. of several candidates the deepest wins.
//!
//! Its weakness (issue #16): the edge test compares a *per-point* step with a threshold that
//! tracks the mean |Δh|, so a V groove's sloped walls (slope 2d/w below about 1) are never an
//! edge, and denser sampling makes that worse.

use super::{CrackReading, Detection, DetectorConfig, MAX_POINTS, NoCrack, lane_sums, median3};

/// Analyses a bridged profile `h` (every value finite; the buffer is reused as scratch, and
/// `scratch`, at least as long, takes the despiked profile).
pub(super) fn detect(
    cfg: &DetectorConfig,
    h: &mut [f32],
    scratch: &mut [f32],
    spacing_mm: f64,
) -> Detection {
    let n = h.len();
    // 2. Remove single-point spikes: 3-point median.
    let r = &mut scratch[..n];
    r[0] = h[0];
    r[n - 1] = h[n - 1];
    for i in 1..n - 1 {
        r[i] = median3(h[i - 1], h[i], h[i + 1]);
    }

    // The bridged heights are no longer needed: their buffer takes the residual.
    let d = h;

    // 3. Quadratic baseline on every FIT_STRIDE-th point: it is smooth, so an eighth of the
    // points fixes it to well under the roughness (64 of 512: its error is about 0.2σ, and
    // the roughness itself is measured on every point in step 6). Against every 4th point it
    // costs 0.4% more misses of 4σ cracks (524 against 488 of 10 000) and no false cracks
    // (2 against 3), for a quarter of the cycle. A wide crack bends the first fit into a
    // bowl around itself, so the refits drop what lies a little below, then what lies clearly
    // below. The refits start coarse (every 16th point) and end on every 8th. The strided
    // points are gathered once; each fit works on the residual of the one before (small
    // numbers, so f32 lanes lose nothing) and corrects its coefficients.
    let ([c0, c1, c2], fit_rms) = baseline(r);
    // Residual in f32 (heights are f32): the loop vectorises.
    let inv_half = (2.0 / (n - 1) as f64) as f32;
    for (i, (di, &ri)) in d.iter_mut().zip(r.iter()).enumerate() {
        let t = i as i32 as f32 * inv_half - 1.0;
        *di = ri - (c0 + t * (c1 + t * c2));
    }

    // 4. Edge threshold from the report's "average surface roughness": mean |Δh|, summed in
    // eight lanes (one running sum is bound by the adder's latency).
    let mut abs = [0f32; LANES];
    for (a, b) in d[..n - 1]
        .chunks_exact(LANES)
        .zip(d[1..].chunks_exact(LANES))
    {
        for j in 0..LANES {
            abs[j] += (b[j] - a[j]).abs();
        }
    }
    let mut sum_abs: f64 = abs.iter().map(|&v| v as f64).sum();
    for i in (n - 1) / LANES * LANES..n - 1 {
        sum_abs += (d[i + 1] - d[i]).abs() as f64;
    }
    let thr = (cfg.edge_factor * sum_abs / (n - 1) as f64).max(1e-6) as f32;

    // 5. Walk the edges for candidates. The trimmed fit's RMS is a lower bound of the
    // roughness, so it sets a relaxed depth here; the real test comes after step 6.
    let relaxed = 0.5 * (cfg.min_depth_sigma * fit_rms).max(cfg.min_depth_mm);
    let found = walk(cfg, d, thr, relaxed, spacing_mm);
    if found.len == 0 {
        return Detection::NoCrack(NoCrack::NoEdgePair);
    }

    // 6. Roughness: the spread of the residual over every point but the candidates (and
    // two points around them): sum over the gaps between the merged candidate spans.
    let mut spans = [(0usize, 0usize); Candidates::CAP];
    for (slot, c) in spans.iter_mut().zip(&found.list[..found.len]) {
        *slot = (c.first.saturating_sub(2), (c.last + 2).min(n - 1));
    }
    let spans = &mut spans[..found.len];
    // At most eight, nearly in order (the walk goes left to right): insertion sort.
    for k in 1..spans.len() {
        let mut j = k;
        while j > 0 && spans[j - 1].0 > spans[j].0 {
            spans.swap(j - 1, j);
            j -= 1;
        }
    }
    let (mut sum, mut sum_sq, mut count) = (0.0f64, 0.0f64, 0usize);
    let mut from = 0usize;
    for &(a, b) in spans.iter().chain(core::iter::once(&(n, n))) {
        if a > from {
            let (s1, s2) = lane_sums(&d[from..a]);
            sum += s1 as f64;
            sum_sq += s2 as f64;
            count += a - from;
        }
        from = from.max(b + 1);
    }
    // The trimmed baseline sits a little above the surface: take the spread about the mean.
    let count = count.max(1) as f64;
    let mean = sum / count;
    let sigma = libm::sqrt((sum_sq / count - mean * mean).max(0.0)).max(1e-6);

    // 7. Walk again with the real depth test: a shallow step on a crack floor no longer
    // pairs with the crack's near wall, so the far wall does. The deepest candidate wins.
    let min_depth = (cfg.min_depth_sigma * sigma).max(cfg.min_depth_mm);
    // When every candidate of the relaxed walk passes the real test, no shallow pairing took
    // a wall from a deep one, and the strict walk would find the same pairs: skip it.
    let strict = if found.list[..found.len]
        .iter()
        .all(|c| c.depth_mm >= min_depth)
    {
        found
    } else {
        walk(cfg, d, thr, min_depth, spacing_mm)
    };
    let best = strict.list[..strict.len]
        .iter()
        .max_by(|a, b| a.depth_mm.total_cmp(&b.depth_mm));
    match best {
        Some(c) => {
            let snr = c.depth_mm / sigma;
            let confidence =
                ((snr - cfg.min_depth_sigma) / (4.0 * cfg.min_depth_sigma)).clamp(0.0, 1.0);
            Detection::Crack(CrackReading {
                offset_mm: c.offset_mm,
                width_mm: c.width_mm,
                depth_mm: c.depth_mm,
                confidence,
                score: snr,
                roughness_mm: sigma,
            })
        }
        None => Detection::NoCrack(NoCrack::NoEdgePair),
    }
}

/// The trimmed least-squares quadratic baseline `c0 + c1·t + c2·t²` (t ∈ [−1, 1] over the
/// profile) of heights `r` (step 3 of the module docs; the groove detector uses it too).
/// Also returns the trimmed fit's RMS residual (a lower bound of the roughness).
pub(super) fn baseline(r: &[f32]) -> ([f32; 3], f64) {
    let n = r.len();
    let mut grid = FitGrid::EMPTY;
    grid.gather(r, n);
    let mut fit = grid.fit(
        Quadratic::level(&grid),
        Level::Coarse,
        f32::NEG_INFINITY,
        f32::INFINITY,
    );
    for (below, level) in [
        (1.0, Level::Coarse),
        (1.5, Level::Coarse),
        (2.0, Level::Fine),
    ] {
        let rms = fit.rms as f32;
        fit = grid.fit(fit, level, -below * rms, 3.0 * rms);
    }
    ([fit.c[0] as f32, fit.c[1] as f32, fit.c[2] as f32], fit.rms)
}

/// Lanes of the vectorised reductions.
const LANES: usize = 8;

/// A candidate of the edge walk.
#[derive(Clone, Copy, Default)]
struct Candidate {
    offset_mm: f64,
    width_mm: f64,
    depth_mm: f64,
    /// First and last index of its walls.
    first: usize,
    last: usize,
}

/// The deepest candidates of a profile (at most [`Candidates::CAP`]).
#[derive(Clone, Copy)]
struct Candidates {
    list: [Candidate; Candidates::CAP],
    len: usize,
}

impl Candidates {
    const CAP: usize = 8;

    fn offer(&mut self, c: Candidate) {
        if self.len < Self::CAP {
            self.list[self.len] = c;
            self.len += 1;
        } else if let Some(k) =
            (0..Self::CAP).min_by(|&a, &b| self.list[a].depth_mm.total_cmp(&self.list[b].depth_mm))
        {
            if c.depth_mm > self.list[k].depth_mm {
                self.list[k] = c;
            }
        }
    }
}

/// Step 5: falling walls followed by rising walls, in one pass over the residual `d`.
fn walk(cfg: &DetectorConfig, d: &[f32], thr: f32, min_depth: f64, spacing_mm: f64) -> Candidates {
    let n = d.len();
    let mut found = Candidates {
        list: [Candidate::default(); Candidates::CAP],
        len: 0,
    };
    let mut falling: Option<Wall> = None;
    let mut i = 0;
    while i + 1 < n {
        // Most of a profile is surface: skip eight flat steps at a time.
        if i + LANES < n {
            let mut steep = false;
            for j in 0..LANES {
                steep |= (d[i + j + 1] - d[i + j]).abs() > thr;
            }
            if !steep {
                i += LANES;
                continue;
            }
        }
        let step = d[i + 1] - d[i];
        if step.abs() <= thr {
            i += 1;
            continue;
        }
        // Merge consecutive steep steps of the same sign into one wall.
        let sign = step.signum();
        let start = i;
        let mut drop = 0.0f32;
        while i + 1 < n {
            let s = d[i + 1] - d[i];
            if s.signum() != sign || s.abs() <= thr {
                break;
            }
            drop += s;
            i += 1;
        }
        if i == start {
            // A step that is neither flat nor steep — NaN, from heights near f32::MAX whose
            // differences overflow (issue #16: 1e37 with ±inf looped for ever) — is skipped.
            i += 1;
            continue;
        }
        let wall = Wall {
            first: start,
            last: i,
            height: drop.abs() as f64,
        };
        // A wall lower than half the least crack depth cannot bound a crack.
        if wall.height < 0.5 * min_depth {
            continue;
        }
        if sign < 0.0 {
            // Of two falls with no rise between, the higher is the crack's wall; the other
            // is texture on the crack floor or the surface.
            if falling.as_ref().is_none_or(|f| wall.height >= f.height) {
                falling = Some(wall);
            }
        } else if let Some(f) = &falling {
            if let Some(c) = candidate(cfg, d, f, &wall, spacing_mm, min_depth) {
                found.offer(c);
                falling = None;
            }
        }
    }
    found
}

/// Each wall must drop at least this share of the crack's depth: a crack has steep walls,
/// a texture valley reaches its depth over gentle slopes.
const WALL_SHARE: f64 = 0.6;

/// The baseline is fitted to every this-many-th point.
const FIT_STRIDE: usize = 8;

/// Points on each side of a candidate that set the surface level.
const SURFACE_POINTS: usize = 6;

struct Wall {
    /// Index of the surface point before the wall's first steep step.
    first: usize,
    /// Index of the point after the wall's last steep step.
    last: usize,
    height: f64,
}

/// A fall and a rise as a crack: width within limits, floor at least `min_depth` below the
/// surface on either side, and each wall at least [`WALL_SHARE`] of that depth.
fn candidate(
    cfg: &DetectorConfig,
    r: &[f32],
    fall: &Wall,
    rise: &Wall,
    spacing_mm: f64,
    min_depth: f64,
) -> Option<Candidate> {
    let n = r.len();
    // Edge positions: the middle of each wall.
    let left = (fall.first + fall.last) as f64 * 0.5;
    let right = (rise.first + rise.last) as f64 * 0.5;
    let width_mm = (right - left) * spacing_mm;
    if width_mm < cfg.min_width_mm || width_mm > cfg.max_width_mm {
        return None;
    }
    // Floor: the mean between the walls.
    let (a, b) = (fall.last, rise.first);
    if b < a {
        return None;
    }
    let floor = r[a..=b].iter().map(|&v| v as f64).sum::<f64>() / (b - a + 1) as f64;
    // Surface: a few points outside each wall, so one bump of texture does not set it.
    let k = SURFACE_POINTS;
    let lo = fall.first.saturating_sub(k - 1);
    let hi = (rise.last + k).min(n);
    let side = |s: &[f32]| s.iter().map(|&v| v as f64).sum::<f64>() / s.len() as f64;
    let surface = 0.5 * (side(&r[lo..=fall.first]) + side(&r[rise.last..hi]));
    let depth_mm = surface - floor;
    if depth_mm < min_depth
        || fall.height < WALL_SHARE * depth_mm
        || rise.height < WALL_SHARE * depth_mm
    {
        return None;
    }
    let centre = 0.5 * (left + right);
    let offset_mm = (centre - (n - 1) as f64 * 0.5) * spacing_mm;
    Some(Candidate {
        offset_mm,
        width_mm,
        depth_mm,
        first: fall.first,
        last: rise.last,
    })
}

/// Least-squares quadratic `c0 + c1·t + c2·t²` in `t ∈ [−1, 1]`, and its RMS residual.
#[derive(Clone, Copy)]
struct Quadratic {
    c: [f64; 3],
    rms: f64,
}

/// The baseline's points, gathered once: every [`FIT_STRIDE`]-th height and its `t` (fine),
/// and every second of those (coarse), each contiguous so the fits run in f32 lanes.
struct FitGrid {
    fine: Points,
    coarse: Points,
}

struct Points {
    t: [f32; MAX_POINTS / FIT_STRIDE],
    y: [f32; MAX_POINTS / FIT_STRIDE],
    len: usize,
}

impl Points {
    const EMPTY: Self = Self {
        t: [0.0; MAX_POINTS / FIT_STRIDE],
        y: [0.0; MAX_POINTS / FIT_STRIDE],
        len: 0,
    };

    /// Every `stride`-th point of `r`, in place (the arrays are large: no moves).
    fn gather(&mut self, r: &[f32], n: usize, stride: usize) {
        let inv_half = 2.0 / (n - 1) as f32;
        self.len = n.div_ceil(stride);
        for (k, &v) in r.iter().step_by(stride).enumerate() {
            self.t[k] = (k * stride) as f32 * inv_half - 1.0;
            self.y[k] = v;
        }
        let full = self.len.div_ceil(FIT_LANES) * FIT_LANES;
        self.y[self.len..full].fill(f32::NAN);
    }
}

/// Lanes of the fit's moments: nine accumulators of four lanes fill SSE2's registers
/// without spilling (eight lanes would not).
const FIT_LANES: usize = 4;

/// Which of the grid's point sets a fit uses.
#[derive(Clone, Copy)]
enum Level {
    Coarse,
    Fine,
}

impl FitGrid {
    const EMPTY: Self = Self {
        fine: Points::EMPTY,
        coarse: Points::EMPTY,
    };

    fn gather(&mut self, r: &[f32], n: usize) {
        self.fine.gather(r, n, FIT_STRIDE);
        self.coarse.gather(r, n, 2 * FIT_STRIDE);
    }

    /// Refits on the `level`'s points whose residual from `prev` lies in (lo, hi): the
    /// least-squares correction of `prev`, from weighted moments summed in f32 lanes.
    fn fit(&self, prev: Quadratic, level: Level, lo: f32, hi: f32) -> Quadratic {
        let pts = match level {
            Level::Coarse => &self.coarse,
            Level::Fine => &self.fine,
        };
        let [p0, p1, p2] = prev.c.map(|v| v as f32);
        // Moments Σw, Σwt, Σwt², Σwt³, Σwt⁴, Σwe, Σwet, Σwet², Σwe², per lane. The padding
        // after the last point is NaN, which no band holds: it weighs 0 (selected, never
        // multiplied, so the NaN goes nowhere).
        let mut m = [[0f32; FIT_LANES]; 9];
        let full = pts.len.div_ceil(FIT_LANES) * FIT_LANES;
        for c in (0..full).step_by(FIT_LANES) {
            for j in 0..FIT_LANES {
                let (tk, yk) = (pts.t[c + j], pts.y[c + j]);
                let e = yk - (p0 + tk * (p1 + tk * p2));
                let inside = e > lo && e < hi;
                let w = if inside { 1.0f32 } else { 0.0 };
                let we = if inside { e } else { 0.0 };
                let t2 = tk * tk;
                m[0][j] += w;
                m[1][j] += w * tk;
                m[2][j] += w * t2;
                m[3][j] += w * t2 * tk;
                m[4][j] += w * t2 * t2;
                m[5][j] += we;
                m[6][j] += we * tk;
                m[7][j] += we * t2;
                m[8][j] += we * we;
            }
        }
        let [s0, s1, s2, s3, s4, y0, y1, y2, yy] =
            m.map(|l| l.iter().map(|&v| v as f64).sum::<f64>());
        // Normal equations, symmetric 3×3, by Cramer's rule.
        let mat = [[s0, s1, s2], [s1, s2, s3], [s2, s3, s4]];
        let det = det3(mat);
        if s0 < 3.0 || det.abs() < 1e-12 {
            let mean = if s0 > 0.0 { y0 / s0 } else { 0.0 };
            let var = if s0 > 0.0 {
                (yy / s0 - mean * mean).max(0.0)
            } else {
                0.0
            };
            return Quadratic {
                c: [prev.c[0] + mean, prev.c[1], prev.c[2]],
                rms: libm::sqrt(var),
            };
        }
        let rhs = [y0, y1, y2];
        let mut dc = [0.0; 3];
        for (col, d) in dc.iter_mut().enumerate() {
            let mut mk = mat;
            for row in 0..3 {
                mk[row][col] = rhs[row];
            }
            *d = det3(mk) / det;
        }
        // Residual sum of squares from the moments: Σ(e − ê)² = Σe² − Δcᵀ·rhs at the optimum.
        let sse = (yy - (dc[0] * y0 + dc[1] * y1 + dc[2] * y2)).max(0.0);
        Quadratic {
            c: [prev.c[0] + dc[0], prev.c[1] + dc[1], prev.c[2] + dc[2]],
            rms: libm::sqrt(sse / s0),
        }
    }
}

impl Quadratic {
    /// The level of the grid's mean height: where the first fit starts from, so that it
    /// too works on small residuals.
    fn level(g: &FitGrid) -> Self {
        let p = &g.coarse;
        let mean = p.y[..p.len].iter().map(|&v| v as f64).sum::<f64>() / p.len as f64;
        Self {
            c: [mean, 0.0, 0.0],
            rms: 0.0,
        }
    }
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}
