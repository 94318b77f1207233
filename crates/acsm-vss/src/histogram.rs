//! The report's detector (§4.3.3, Fig 4.8; SPEC §1.9; Kirschke & Velinsky 1992): a
//! grey-level histogram and a statistical moment per 32 × 32 tile, then, for every tile, a
//! 5 × 5 comparison grid per direction.
//!
//! A crack tile holds dark crack pixels among bright road: its histogram is wider than a
//! road tile's, so its moment about the mean is larger. Fig 4.8 draws the grid for a crack
//! running north-east: the centre "0" and the "D" tiles on the diagonal, blank tiles beside
//! it, "C" tiles in the two far corners. *A crack will be said to exist if all of the tiles
//! labeled 'D' and the center tile are greater than the moments of all of the tiles labeled
//! 'C'.* The grids of the other directions are built the same way (here, for any of the 8
//! directions modulo 180°): D tiles are where the direction's line through the centre
//! crosses the rings at one and two tiles; C tiles lie at least `flank_distance_tiles` from
//! that line (1.2 reproduces Fig 4.8 exactly: the north-east C tiles are 1.41 and more
//! away, the blank ones 0.71); tiles between are not compared.
//!
//! Two readings the report leaves open, and what we chose:
//! * "independent 5 × 5 tile areas": every tile is the centre of its own grid (a sliding
//!   window); areas that did not overlap would classify only one tile in 25. Tiles within
//!   two of the image's edge have no full grid and are never crack tiles.
//! * "a statistical moment": the central moment of order `moment_order` of the tile's
//!   histogram, as its k-th root so that it is in grey levels (2: the standard deviation);
//!   an odd order is taken of the dark side (−m₃: a dark crack in bright road is positive).
//!   When several directions pass, the one with the largest ratio min(D, centre) / max(C)
//!   wins.
//! * the D tiles of the in-between directions (22.5°, 67.5°, …) are where the line crosses
//!   the rings when it passes through the centre tile's centre; a crack through the tile's
//!   edge misses them. `offset_lines` (off: the report) adds the grids of lines 0.3 tile to
//!   either side.
//!
//! What it cannot tell apart is in its principle: any tile with more contrast than its
//! flanks — the edge of a stain, of a shadow, of a sealant band — passes for a crack
//! (§4.3.3 names grease stains, shadows and sealed cracks). `docs/results.md` measures how
//! often.

use crate::{DIRECTION_STEP_DEG, DIRECTIONS, Image, TILE_PX, TileDirections};
pub use acsm_core::config::ConfigError;
use alloc::vec;
use alloc::vec::Vec;

/// The detector's thresholds (`[vss.histogram]` in the simulator's config).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct HistogramConfig {
    /// Order of the histogram's central moment (2, 3 or 4).
    pub moment_order: u8,
    /// The centre and D tiles must exceed `margin` × the largest C tile (1: the report).
    pub margin: f32,
    /// And the centre's moment must be at least this (grey levels; 0: the report).
    pub min_moment: f32,
    /// C tiles lie at least this far (tiles) from the direction's line (Fig 4.8: 1.2).
    pub flank_distance_tiles: f32,
    /// Also try, per direction, the lines 0.3 tile either side of the centre tile's
    /// centre (beyond the report, which draws one grid a direction: a crack at 22.5° that
    /// does not pass near the centre misses its D tiles; `docs/results.md` measures both).
    pub offset_lines: bool,
}

impl Default for HistogramConfig {
    fn default() -> Self {
        Self {
            moment_order: 2,
            margin: 1.0,
            min_moment: 0.0,
            flank_distance_tiles: 1.2,
            offset_lines: false,
        }
    }
}

impl HistogramConfig {
    /// Every threshold in its range; the error names the key as `[vss.histogram]` spells it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::ranges(&[
            (
                "vss.histogram.moment_order",
                self.moment_order as f64,
                2.0,
                4.0,
                "2, 3 or 4",
            ),
            (
                "vss.histogram.margin",
                self.margin as f64,
                1.0,
                1e6,
                "at least 1 (the report's: 1)",
            ),
            (
                "vss.histogram.min_moment",
                self.min_moment as f64,
                0.0,
                255.0,
                "0 to 255 grey levels",
            ),
            (
                "vss.histogram.flank_distance_tiles",
                self.flank_distance_tiles as f64,
                0.51,
                2.8,
                "0.51 to 2.8 tiles: C tiles off the line, inside the grid",
            ),
        ])
    }
}

/// One direction's comparison grid: D offsets and C offsets (along, across), in tiles.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grid {
    pub d: [(i8, i8); 4],
    pub c: Vec<(i8, i8)>,
}

/// The comparison grid of direction number `n` (module docs).
pub fn grid(n: u8, flank_distance_tiles: f32) -> Grid {
    grid_through(n, flank_distance_tiles, 0.0)
}

/// The grid of direction `n` for the line through the centre tile `offset` tiles to the
/// side of its centre (0: the report's grids).
pub fn grid_through(n: u8, flank_distance_tiles: f32, offset: f32) -> Grid {
    let h = (n % DIRECTIONS) as f32 * DIRECTION_STEP_DEG.to_radians();
    let (s, c) = (libm::sinf(h), libm::cosf(h));
    let (ox, oy) = (-s * offset, c * offset);
    let mut d = [(0i8, 0i8); 4];
    for (slot, k) in d.iter_mut().zip([-2i8, -1, 1, 2]) {
        let k = k as f32;
        *slot = if c.abs() >= s.abs() - 1e-6 {
            (k as i8, libm::roundf(oy + (k - ox) * s / c) as i8)
        } else {
            (libm::roundf(ox + (k - oy) * c / s) as i8, k as i8)
        };
    }
    let mut flanks = Vec::new();
    for dy in -2i8..=2 {
        for dx in -2i8..=2 {
            if (-(dx as f32 - ox) * s + (dy as f32 - oy) * c).abs() >= flank_distance_tiles {
                flanks.push((dx, dy));
            }
        }
    }
    Grid { d, c: flanks }
}

/// Every grid the detector tries, with its direction number.
fn grids(cfg: &HistogramConfig) -> Vec<(u8, Grid)> {
    let offsets: &[f32] = if cfg.offset_lines {
        &[0.0, 0.3, -0.3]
    } else {
        &[0.0]
    };
    let mut out: Vec<(u8, Grid)> = Vec::new();
    for n in 0..DIRECTIONS {
        for &o in offsets {
            let g = grid_through(n, cfg.flank_distance_tiles, o);
            if !out.iter().any(|(m, h)| *m == n && *h == g) {
                out.push((n, g));
            }
        }
    }
    out
}

/// The moment (grey levels) of every tile: index `j * along + i`.
pub fn tile_moments(image: &Image<'_>, moment_order: u8) -> (usize, usize, Vec<f32>) {
    let (along, across) = image.tiles();
    let mut out = vec![0.0f32; along * across];
    let mut hist = [0u32; 256];
    for i in 0..along {
        for j in 0..across {
            hist.fill(0);
            for l in i * TILE_PX..(i + 1) * TILE_PX {
                for &g in &image.line(l)[j * TILE_PX..(j + 1) * TILE_PX] {
                    hist[g as usize] += 1;
                }
            }
            out[j * along + i] = moment(&hist, moment_order);
        }
    }
    (along, across, out)
}

/// The central moment of order `k` of a histogram, as its k-th root (grey levels); odd
/// orders of the dark side.
pub fn moment(hist: &[u32; 256], k: u8) -> f32 {
    let n: u32 = hist.iter().sum();
    if n == 0 {
        return 0.0;
    }
    let n = n as f64;
    let mean = hist
        .iter()
        .enumerate()
        .map(|(g, &c)| g as f64 * c as f64)
        .sum::<f64>()
        / n;
    let mut m = 0.0f64;
    for (g, &c) in hist.iter().enumerate() {
        if c != 0 {
            let d = g as f64 - mean;
            let mut p = 1.0;
            for _ in 0..k {
                p *= d;
            }
            m += p * c as f64;
        }
    }
    m /= n;
    if k % 2 == 1 {
        m = -m;
    }
    let r = libm::pow(m.abs(), 1.0 / k as f64);
    (if m < 0.0 { -r } else { r }) as f32
}

/// The report's detector over a whole image.
pub fn detect(image: &Image<'_>, cfg: &HistogramConfig) -> Result<TileDirections, ConfigError> {
    cfg.validate()?;
    let (along, across, moments) = tile_moments(image, cfg.moment_order);
    Ok(compare(along, across, &moments, cfg))
}

/// The 5 × 5 comparisons over tile moments (index `j * along + i`).
pub fn compare(
    along: usize,
    across: usize,
    moments: &[f32],
    cfg: &HistogramConfig,
) -> TileDirections {
    let grids = grids(cfg);
    let mut out = TileDirections::empty(along, across);
    let at = |i: usize, j: usize, (dx, dy): (i8, i8)| {
        moments[(j as isize + dy as isize) as usize * along + (i as isize + dx as isize) as usize]
    };
    for j in 2..across.saturating_sub(2) {
        for i in 2..along.saturating_sub(2) {
            let centre = moments[j * along + i];
            if centre < cfg.min_moment {
                continue;
            }
            let mut best: Option<(f32, u8)> = None;
            for (n, g) in &grids {
                let low = g.d.iter().map(|&o| at(i, j, o)).fold(centre, f32::min);
                let high = g.c.iter().map(|&o| at(i, j, o)).fold(f32::MIN, f32::max);
                if low > cfg.margin * high {
                    let ratio = low / high.max(1e-6);
                    if best.is_none_or(|(r, _)| ratio > r) {
                        best = Some((ratio, *n));
                    }
                }
            }
            out.set(i, j, best.map(|b| b.1));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fig 4.8, north-east: rows from the top (north, +y) down, columns west to east.
    #[test]
    fn the_north_east_grid_is_the_reports_figure_4_8() {
        let g = grid(2, 1.2);
        let mut drawn = [[' '; 5]; 5];
        for &(dx, dy) in &g.d {
            drawn[(2 - dy) as usize][(dx + 2) as usize] = 'D';
        }
        for &(dx, dy) in &g.c {
            drawn[(2 - dy) as usize][(dx + 2) as usize] = 'C';
        }
        drawn[2][2] = '0';
        let rows: Vec<alloc::string::String> = drawn.iter().map(|r| r.iter().collect()).collect();
        assert_eq!(
            rows,
            ["CCC D", "CC D ", "C 0 C", " D CC", "D CCC"],
            "{rows:#?}"
        );
    }

    #[test]
    fn every_grid_has_four_d_tiles_on_its_line_and_c_tiles_on_both_sides() {
        for n in 0..DIRECTIONS {
            let g = grid(n, 1.2);
            let h = n as f32 * DIRECTION_STEP_DEG.to_radians();
            let (s, c) = (libm::sinf(h), libm::cosf(h));
            for &(dx, dy) in &g.d {
                let off = -(dx as f32) * s + dy as f32 * c;
                assert!(off.abs() < 0.5 + 1e-4, "{n}: D {dx},{dy} is {off} off");
            }
            let sides: Vec<f32> =
                g.c.iter()
                    .map(|&(dx, dy)| -(dx as f32) * s + dy as f32 * c)
                    .collect();
            assert!(sides.iter().any(|&o| o > 0.0) && sides.iter().any(|&o| o < 0.0));
            assert!(g.c.len() >= 10 && g.c.len() <= 12, "{n}: {}", g.c.len());
        }
    }

    #[test]
    fn the_moment_of_a_histogram_is_its_standard_deviation_or_dark_skew() {
        let mut h = [0u32; 256];
        h[100] = 512;
        h[140] = 512;
        assert!((moment(&h, 2) - 20.0).abs() < 1e-4);
        assert!(moment(&h, 3).abs() < 1e-3);
        // A few dark pixels in bright road: a positive dark-side skew.
        let mut h = [0u32; 256];
        h[150] = 1000;
        h[40] = 24;
        assert!(moment(&h, 3) > 10.0);
        assert_eq!(moment(&[0; 256], 2), 0.0);
    }

    #[test]
    fn bad_thresholds_are_refused_by_name() {
        for (cfg, what) in [
            (
                HistogramConfig {
                    moment_order: 5,
                    ..Default::default()
                },
                "moment_order",
            ),
            (
                HistogramConfig {
                    margin: f32::NAN,
                    ..Default::default()
                },
                "margin",
            ),
            (
                HistogramConfig {
                    margin: 0.5,
                    ..Default::default()
                },
                "margin",
            ),
            (
                HistogramConfig {
                    min_moment: -1.0,
                    ..Default::default()
                },
                "min_moment",
            ),
            (
                HistogramConfig {
                    flank_distance_tiles: 3.0,
                    ..Default::default()
                },
                "flank",
            ),
        ] {
            let e = cfg.validate().unwrap_err();
            assert!(alloc::format!("{e}").contains(what), "{e}");
        }
    }
}
