//! The ICU's path planning module (§4.3.3; Lasky & Ravani 1993) and its path correction
//! (§4.8.4), sans-IO.
//!
//! From the VSS tiles ([`crate::tiles`]) to the path the RPS follows:
//! 1. **remove isolated points** — a crack tile with no crack tile among its 8 neighbours;
//! 2. **grow endpoints** — the end of one segment (8-connected component) is joined to the
//!    start of the next when it lies within `grow_tiles`, by filling the tiles on the line
//!    between them (these tiles get no direction number);
//! 3. **thin to unit width** — paths are monotonic in x (App. F), so one point per tile
//!    column: the centre of the column's run of tiles nearest the path so far;
//! 4. **visited points** — the component spanning the most x, clipped to the workspace, is
//!    the one path across it;
//! 5. **Bézier spline** — eq 4-1 through the visited points, tangents from the direction
//!    numbers (or from the neighbours for a filled tile), a third of the neighbouring chord
//!    long; the ends extended by half a tile, since the crack may end anywhere in its tile;
//! 6. **the download** — points every `spacing_mm` along the spline with the direction at
//!    each, exact or by eq 4-16 ([`TangentMethod`]); the two are compared in [`Plan::stats`].
//!
//! The ICU end that holds the plan and corrects it is [`crate::end::Icu`].

use crate::tiles::{Tile, TileMap};
use acsm_core::bezier::{Spline, TangentMethod, chord_error};
use acsm_core::geometry::Point;
use acsm_core::path::{CAPACITY, Waypoint};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Largest gap (tiles) that growing bridges.
    pub grow_tiles: f64,
    /// Waypoint spacing of the download (mm of arc).
    pub spacing_mm: f64,
    /// How the download's directions are computed: exact or eq 4-16.
    pub tangent: TangentChoice,
    /// The part of the path the robot can reach: x range and |y| (mm).
    pub workspace_x_mm: [f64; 2],
    pub workspace_y_mm: f64,
    /// After the RPS reports `no_crack`, try the path again this far on (mm)…
    pub skip_mm: f64,
    /// …at most this many times per crack.
    pub max_skips: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TangentChoice {
    Exact,
    Chord,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            grow_tiles: 3.0,
            spacing_mm: 25.0,
            tangent: TangentChoice::Exact,
            workspace_x_mm: [-50.0, 1150.0],
            workspace_y_mm: 450.0,
            skip_mm: 50.0,
            max_skips: 3,
        }
    }
}

impl TangentChoice {
    pub fn method(self) -> TangentMethod {
        match self {
            TangentChoice::Exact => TangentMethod::Exact,
            TangentChoice::Chord => TangentMethod::Chord,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the VSS saw no crack tiles that survive filtering")]
    NoCrack,
    #[error(
        "the planned crack has only {0} visited point(s) in the workspace; at least 2 are needed"
    )]
    TooShort(usize),
}

/// What the planner did, for logs and `docs/results.md`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlanStats {
    pub tiles: usize,
    pub isolated_removed: usize,
    pub grown: usize,
    pub visited: usize,
    /// Exact tangent against eq 4-16 over the spline (deg): the largest and the RMS.
    pub chord_error_max_deg: f64,
    pub chord_error_rms_deg: f64,
}

#[derive(Clone, Debug)]
pub struct Plan {
    pub points: Vec<Point>,
    pub tangents: Vec<Point>,
    pub stats: PlanStats,
}

const NEIGHBOURS: [(i64, i64); 8] = [
    (-1, -1),
    (0, -1),
    (1, -1),
    (-1, 0),
    (1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
];

fn occupied(m: &TileMap, c: i64, r: i64) -> bool {
    c >= 0
        && r >= 0
        && (c as usize) < m.cols
        && (r as usize) < m.rows
        && m.get(c as usize, r as usize).is_some()
}

/// 8-connected components: a label per cell (usize::MAX = empty) and their count.
fn components(m: &TileMap) -> (Vec<usize>, usize) {
    let mut label = vec![usize::MAX; m.cols * m.rows];
    let mut n = 0;
    for start in 0..label.len() {
        if m.cells[start].is_none() || label[start] != usize::MAX {
            continue;
        }
        let mut stack = vec![start];
        label[start] = n;
        while let Some(k) = stack.pop() {
            let (c, r) = ((k % m.cols) as i64, (k / m.cols) as i64);
            for (dc, dr) in NEIGHBOURS {
                let (cc, rr) = (c + dc, r + dr);
                if occupied(m, cc, rr) {
                    let kk = rr as usize * m.cols + cc as usize;
                    if label[kk] == usize::MAX {
                        label[kk] = n;
                        stack.push(kk);
                    }
                }
            }
        }
        n += 1;
    }
    (label, n)
}

/// The mean row of a component's tiles in a column, if it has any.
fn column_row(m: &TileMap, label: &[usize], comp: usize, col: usize) -> Option<f64> {
    let rows: Vec<usize> = (0..m.rows)
        .filter(|&r| label[r * m.cols + col] == comp)
        .collect();
    (!rows.is_empty()).then(|| rows.iter().sum::<usize>() as f64 / rows.len() as f64)
}

/// Plans the path from the VSS tiles (steps 1–5 above).
pub fn plan(tiles: &TileMap, cfg: &PlannerConfig) -> Result<Plan, PlanError> {
    let mut m = tiles.clone();
    let mut stats = PlanStats {
        tiles: m.count(),
        ..PlanStats::default()
    };
    // 1. Isolated points.
    let isolated: Vec<(usize, usize)> = (0..m.rows)
        .flat_map(|r| (0..m.cols).map(move |c| (c, r)))
        .filter(|&(c, r)| {
            m.get(c, r).is_some()
                && !NEIGHBOURS
                    .iter()
                    .any(|(dc, dr)| occupied(&m, c as i64 + dc, r as i64 + dr))
        })
        .collect();
    for &(c, r) in &isolated {
        m.set(c, r, None);
    }
    stats.isolated_removed = isolated.len();

    // 2. Grow: join each segment's right end to a later segment's left end nearby.
    let (label, n) = components(&m);
    let ends: Vec<((f64, f64), (f64, f64))> = (0..n)
        .map(|k| {
            let cols: Vec<usize> = (0..m.cols)
                .filter(|&c| column_row(&m, &label, k, c).is_some())
                .collect();
            let (c0, c1) = (cols[0], *cols.last().expect("a component has tiles"));
            (
                (c0 as f64, column_row(&m, &label, k, c0).expect("occupied")),
                (c1 as f64, column_row(&m, &label, k, c1).expect("occupied")),
            )
        })
        .collect();
    for a in 0..n {
        let (_, right) = ends[a];
        let best = (0..n)
            .filter(|&b| b != a && ends[b].0.0 > right.0)
            .map(|b| {
                let left = ends[b].0;
                (
                    b,
                    ((left.0 - right.0).powi(2) + (left.1 - right.1).powi(2)).sqrt(),
                )
            })
            .filter(|&(_, d)| d <= cfg.grow_tiles + 1.0)
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((b, d)) = best {
            let left = ends[b].0;
            let steps = (d * 2.0).ceil() as usize;
            for s in 1..steps {
                let f = s as f64 / steps as f64;
                let c = (right.0 + f * (left.0 - right.0)).round() as usize;
                let r = (right.1 + f * (left.1 - right.1)).round() as usize;
                if m.get(c, r).is_none() {
                    m.set(c, r, Some(Tile { direction: None }));
                    stats.grown += 1;
                }
            }
        }
    }

    // 3–4. The component spanning the most columns, thinned to one point per column.
    let (label, n) = components(&m);
    if n == 0 {
        return Err(PlanError::NoCrack);
    }
    let span = |k: usize| {
        let cols: Vec<usize> = (0..m.cols)
            .filter(|&c| (0..m.rows).any(|r| label[r * m.cols + c] == k))
            .collect();
        (cols[0], *cols.last().expect("a component has tiles"))
    };
    let best = (0..n)
        .max_by_key(|&k| {
            let (a, b) = span(k);
            (b - a, usize::MAX - a)
        })
        .expect("n > 0");
    let (c0, c1) = span(best);
    let mut visited: Vec<(Point, Option<f64>)> = Vec::new();
    let mut chosen_rows: Vec<f64> = Vec::new();
    for col in c0..=c1 {
        // The runs of this column; the one nearest to where the path is heading.
        let rows: Vec<usize> = (0..m.rows)
            .filter(|&r| label[r * m.cols + col] == best)
            .collect();
        let mut runs: Vec<Vec<usize>> = Vec::new();
        for r in rows {
            match runs.last_mut() {
                Some(run) if *run.last().expect("runs are not empty") + 1 == r => run.push(r),
                _ => runs.push(vec![r]),
            }
        }
        // Where the path is heading: the last row plus the last step.
        let predicted = match chosen_rows.as_slice() {
            [] => None,
            [r] => Some(*r),
            [.., a, b] => Some(2.0 * b - a),
        };
        let run = runs
            .iter()
            .min_by(|a, b| {
                let mid = |v: &Vec<usize>| v.iter().sum::<usize>() as f64 / v.len() as f64;
                let p = predicted.unwrap_or(mid(a));
                (mid(a) - p).abs().total_cmp(&(mid(b) - p).abs())
            })
            .expect("a component's column has tiles");
        let row = run.iter().sum::<usize>() as f64 / run.len() as f64;
        chosen_rows.push(row);
        let p = m.centre(col as f64, row);
        // The direction numbers of the run, averaged modulo 180° (doubled angles).
        let mut sum = Point::zeros();
        for &r in run {
            if let Some(Tile { direction: Some(d) }) = m.get(col, r) {
                let a = 2.0 * m.direction_rad(d);
                sum += Point::new(a.cos(), a.sin());
            }
        }
        let dir = (sum.norm() > 1e-9).then(|| 0.5 * sum.y.atan2(sum.x));
        if p.x >= cfg.workspace_x_mm[0]
            && p.x <= cfg.workspace_x_mm[1]
            && p.y.abs() <= cfg.workspace_y_mm
        {
            visited.push((p, dir));
        }
    }
    stats.visited = visited.len();
    if visited.len() < 2 {
        return Err(PlanError::TooShort(visited.len()));
    }

    // 5. Tangents: the direction number in the sense of travel (+x), or the chord of the
    // neighbours for a filled-in tile.
    let k_last = visited.len() - 1;
    let mut points: Vec<Point> = visited.iter().map(|v| v.0).collect();
    let mut units: Vec<Point> = (0..=k_last)
        .map(|k| {
            let chord = points[(k + 1).min(k_last)] - points[k.saturating_sub(1)];
            match visited[k].1 {
                Some(a) => {
                    let u = Point::new(a.cos(), a.sin());
                    if u.dot(&chord) < 0.0 { -u } else { u }
                }
                None => chord.normalize(),
            }
        })
        .collect();
    // Half a tile beyond each end, along the end tangents.
    let half = 0.5 * tiles.tile_mm;
    points.insert(0, points[0] - units[0] * half);
    units.insert(0, units[0]);
    points.push(points[points.len() - 1] + units[units.len() - 1] * half);
    units.push(units[units.len() - 1]);
    // Lengths: a third of the chord at the ends, a sixth of the neighbours' span inside
    // (the mean of the two adjacent chords, thirded), so no segment overshoots.
    let n = points.len() - 1;
    let tangents: Vec<Point> = (0..=n)
        .map(|k| {
            let span = (points[(k + 1).min(n)] - points[k.saturating_sub(1)]).norm();
            units[k] * (span / if k == 0 || k == n { 3.0 } else { 6.0 })
        })
        .collect();
    let plan = Plan {
        points,
        tangents,
        stats,
    };
    let (max, rms) = plan.chord_error_deg();
    Ok(Plan {
        stats: PlanStats {
            chord_error_max_deg: max,
            chord_error_rms_deg: rms,
            ..plan.stats.clone()
        },
        ..plan
    })
}

impl Plan {
    pub fn spline(&self) -> Spline<'_> {
        Spline {
            points: &self.points,
            tangents: &self.tangents,
        }
    }

    /// Exact against eq 4-16 tangents, sampled every mm of x (deg): (max, RMS).
    pub fn chord_error_deg(&self) -> (f64, f64) {
        let s = self.spline();
        let (mut max, mut sum, mut n) = (0.0f64, 0.0, 0usize);
        for k in 0..s.segments() {
            let b = s.segment(k);
            max = max.max(chord_error(&b, 8).to_degrees());
            let (x0, x1) = (b.g[0].x, b.g[3].x);
            let m = (x1 - x0).ceil().max(1.0) as usize;
            for i in 0..=m {
                let x = x0 + (x1 - x0) * i as f64 / m as f64;
                let e = acsm_core::angle::wrap_rad(
                    b.heading_at_x(x, TangentMethod::Exact)
                        - b.heading_at_x(x, TangentMethod::Chord),
                )
                .to_degrees();
                max = max.max(e.abs());
                sum += e * e;
                n += 1;
            }
        }
        (max, (sum / n.max(1) as f64).sqrt())
    }

    /// Waypoints every `spacing_mm` of arc from the point nearest `from_x` on (all of the
    /// path for `f64::NEG_INFINITY`), shifted by `shift`, at most [`CAPACITY`] of them.
    pub fn download(
        &self,
        spacing_mm: f64,
        method: TangentMethod,
        from_x: f64,
        shift: Point,
    ) -> Vec<Waypoint> {
        let s = self.spline();
        let mut out = Vec::new();
        for k in 0..s.segments() {
            let b = s.segment(k);
            let chord = (b.g[3] - b.g[0]).norm();
            let n = (chord / spacing_mm).ceil().max(1.0) as usize;
            let last = k + 1 == s.segments();
            for i in 0..(n + usize::from(last)) {
                let t = i as f64 / n as f64;
                let p = b.point(t);
                if p.x < from_x {
                    continue;
                }
                let h = b.heading_at_x(p.x, method);
                let q = p + shift;
                out.push(Waypoint {
                    x_mm: q.x,
                    y_mm: q.y,
                    heading_rad: h,
                });
            }
        }
        if out.len() > CAPACITY {
            // Too many for one download: thin evenly, keeping both ends.
            let n = out.len();
            out = (0..CAPACITY)
                .map(|i| out[i * (n - 1) / (CAPACITY - 1)])
                .collect();
        }
        out
    }
}
