//! A modern baseline beside the report's detector: an oriented bar filter with hysteresis,
//! counted per tile into the same direction numbers.
//!
//! A crack in a camera image is a thin dark line: across it the grey level dips and comes
//! back up on *both* sides. The edge of a stain, a shadow or a sealant band is a step: dark
//! on one side only. The filter therefore asks, at every pixel of the smoothed image
//! (Gaussian, `sigma_px`):
//! 1. across which direction does the grey curve most (the Hessian's larger eigenvalue λ₁
//!    and its eigenvector, the line's normal), and is it a valley (λ₁ > 0) that is longer
//!    than it is wide (|λ₂| ≤ `anisotropy` · λ₁: a pit in the aggregate is round)?
//! 2. how far below *both* flanks, `flank_px` away along the normal, is the centre,
//!    relative to them: the bar strength (m − I(p)) / m with m = min(I(p + r n), I(p − r n)).
//!    A step gives about zero — the flank on its dark side is as dark as the centre. As a
//!    ratio it does not change when a shadow, the light's fall across the lane or the lens
//!    scales the grey.
//!
//! The thresholds are in units of the texture's own spread of that strength (per tile the
//! median and 1.4826 × MAD; per block of 8 × 4 tiles the median of the medians and the
//! upper quartile of the spreads — smooth paint or sealant tiles do not shrink it, nor do
//! the few crack tiles raise it: a coarse, contrasty texture raises the thresholds, a fine
//! one lowers them), and never below `min_relative`. Pixels above `high` seed the crack, and pixels above `low`
//! that touch a seed (8-connected) join it (hysteresis, Canny 1986). A tile is a crack
//! tile when it holds at least `min_pixels` of them; its direction number is the
//! strength-weighted mean of the lines' orientations (doubled angles, so modulo 180°).
//!
//! The image is processed in strips of one tile row (32 lines) with a margin, as the
//! camera's scans arrive; hysteresis does not reach beyond a strip's margin.

use crate::{Image, TILE_PX, TileDirections, direction_number};
pub use acsm_core::config::ConfigError;
use alloc::vec;
use alloc::vec::Vec;

/// The baseline's parameters (`[vss.bar]` in the simulator's config). The defaults were
/// chosen on the built-in roads with seeds 1–3 under the default and the harsh camera
/// (`examples/vss_tune.rs`); `docs/results.md` measures them on seeds 1001 on and under a
/// third camera they were not chosen on.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BarConfig {
    /// Gaussian smoothing before the Hessian (pixels).
    pub sigma_px: f32,
    /// Distance from the centre to each flank (pixels): past half the widest crack.
    pub flank_px: f32,
    /// Seed strength (the texture's spreads above its median).
    pub high: f32,
    /// Join strength (the texture's spreads above its median).
    pub low: f32,
    /// Neither below this relative darkness (a crack's centre this much below its flanks).
    pub min_relative: f32,
    /// |λ₂| / λ₁ at most: lines, not round pits.
    pub anisotropy: f32,
    /// Crack pixels a tile needs.
    pub min_pixels: u32,
}

impl Default for BarConfig {
    fn default() -> Self {
        Self {
            sigma_px: 1.5,
            flank_px: 6.0,
            high: 4.0,
            low: 2.5,
            min_relative: 0.1,
            anisotropy: 0.5,
            min_pixels: 24,
        }
    }
}

impl BarConfig {
    /// Every parameter in its range; the error names the key as `[vss.bar]` spells it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ConfigError::ranges(&[
            (
                "vss.bar.sigma_px",
                self.sigma_px as f64,
                0.5,
                8.0,
                "0.5 to 8 pixels",
            ),
            (
                "vss.bar.flank_px",
                self.flank_px as f64,
                1.0,
                16.0,
                "1 to 16 pixels",
            ),
            (
                "vss.bar.low",
                self.low as f64,
                0.1,
                100.0,
                "0.1 to 100 spreads of the texture",
            ),
            (
                "vss.bar.high",
                self.high as f64,
                self.low as f64,
                100.0,
                "from low to 100 spreads of the texture",
            ),
            (
                "vss.bar.min_relative",
                self.min_relative as f64,
                0.0,
                1.0,
                "0 to 1",
            ),
            (
                "vss.bar.anisotropy",
                self.anisotropy as f64,
                0.01,
                1.0,
                "0.01 to 1",
            ),
            (
                "vss.bar.min_pixels",
                self.min_pixels as f64,
                1.0,
                1024.0,
                "1 to 1024 pixels of a tile",
            ),
        ])
    }

    /// Lines a strip needs beyond its tile row: the smoothing kernel, the flanks and the
    /// Hessian's neighbours.
    fn margin(&self) -> usize {
        (libm::ceilf(3.0 * self.sigma_px + self.flank_px) as usize) + 2
    }
}

/// The bar filter over a whole image.
pub fn detect(image: &Image<'_>, cfg: &BarConfig) -> Result<TileDirections, ConfigError> {
    cfg.validate()?;
    let (along, across) = image.tiles();
    let mut out = TileDirections::empty(along, across);
    let mut strip = Strip::new(image.width(), cfg);
    for i0 in (0..along).step_by(STRIP_TILES) {
        let n = STRIP_TILES.min(along - i0);
        strip.run(image, i0, n, cfg);
        for di in 0..n {
            for j in 0..across {
                let t = &strip.tiles[di * across + j];
                if t.count >= cfg.min_pixels {
                    let h = 0.5 * libm::atan2f(t.sin2, t.cos2);
                    out.set(i0 + di, j, Some(direction_number(h)));
                }
            }
        }
    }
    Ok(out)
}

/// Tile rows per strip: the margins cost less the longer the strip.
const STRIP_TILES: usize = 4;
/// Tiles across per block whose texture sets the thresholds (8: 406 mm, within which the
/// light across the lane changes little).
const BLOCK_TILES: usize = 8;

/// The median of `v` and its spread as a standard deviation (1.4826 × the median absolute
/// deviation); `v` is reordered.
fn median_and_scale(v: &mut [f32]) -> (f32, f32) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mid = v.len() / 2;
    let median = *v.select_nth_unstable_by(mid, f32::total_cmp).1;
    for x in v.iter_mut() {
        *x = (*x - median).abs();
    }
    let mad = *v.select_nth_unstable_by(mid, f32::total_cmp).1;
    (median, 1.4826 * mad)
}

#[derive(Clone, Copy, Default)]
struct TileSum {
    count: u32,
    cos2: f32,
    sin2: f32,
}

/// Scratch for one strip of lines (reused: the whole image allocates it once).
struct Strip {
    width: usize,
    margin: usize,
    kernel: Vec<f32>,
    tmp: Vec<f32>,
    smooth: Vec<f32>,
    /// Bar strength (0 where not a valley line) and the line's doubled heading (cos, sin).
    strength: Vec<f32>,
    cos2: Vec<f32>,
    sin2: Vec<f32>,
    /// 0: none, 1: weak, 2: crack.
    label: Vec<u8>,
    stack: Vec<usize>,
    sample: Vec<f32>,
    /// (median, spread) per tile of a block.
    tile_stats: Vec<(f32, f32)>,
    /// (low, high) per block across.
    thresholds: Vec<(f32, f32)>,
    tiles: Vec<TileSum>,
}

impl Strip {
    fn new(width: usize, cfg: &BarConfig) -> Self {
        let margin = cfg.margin();
        let rows = STRIP_TILES * TILE_PX + 2 * margin;
        let radius = libm::ceilf(3.0 * cfg.sigma_px) as usize;
        let mut kernel: Vec<f32> = (0..=2 * radius)
            .map(|k| {
                let x = k as f32 - radius as f32;
                libm::expf(-0.5 * x * x / (cfg.sigma_px * cfg.sigma_px))
            })
            .collect();
        let sum: f32 = kernel.iter().sum();
        kernel.iter_mut().for_each(|k| *k /= sum);
        let n = width * rows;
        Self {
            width,
            margin,
            kernel,
            tmp: vec![0.0; n],
            smooth: vec![0.0; n],
            strength: vec![0.0; n],
            cos2: vec![0.0; n],
            sin2: vec![0.0; n],
            label: vec![0; n],
            stack: Vec::new(),
            sample: Vec::new(),
            tile_stats: Vec::new(),
            thresholds: Vec::new(),
            tiles: vec![TileSum::default(); STRIP_TILES * (width / TILE_PX)],
        }
    }

    /// Tile rows `i0 ‥ i0 + n`: lines 32 i0 − margin ‥ 32 (i0 + n) + margin (clamped at the
    /// image's ends).
    fn run(&mut self, image: &Image<'_>, i0: usize, n: usize, cfg: &BarConfig) {
        let (w, margin) = (self.width, self.margin);
        let rows = n * TILE_PX + 2 * margin;
        let first = (i0 * TILE_PX) as isize - margin as isize;
        let last_line = image.lines() as isize - 1;
        // Smooth along each line, then across lines (separable Gaussian, edges clamped).
        let radius = (self.kernel.len() / 2) as isize;
        for r in 0..rows {
            let l = (first + r as isize).clamp(0, last_line) as usize;
            let line = image.line(l);
            let rad = radius as usize;
            for p in 0..w {
                let mut acc = 0.0;
                if p >= rad && p + rad < w {
                    for (&g, &v) in self.kernel.iter().zip(&line[p - rad..=p + rad]) {
                        acc += g * v as f32;
                    }
                } else {
                    for (k, &g) in self.kernel.iter().enumerate() {
                        let q = (p as isize + k as isize - radius).clamp(0, w as isize - 1);
                        acc += g * line[q as usize] as f32;
                    }
                }
                self.tmp[r * w + p] = acc;
            }
        }
        for r in 0..rows {
            let out = &mut self.smooth[r * w..(r + 1) * w];
            out.fill(0.0);
            for (k, &g) in self.kernel.iter().enumerate() {
                let q = (r as isize + k as isize - radius).clamp(0, rows as isize - 1) as usize;
                for (o, &v) in out.iter_mut().zip(&self.tmp[q * w..(q + 1) * w]) {
                    *o += g * v;
                }
            }
        }
        // Every pixel's bar response, relative to its flanks' grey (a shadow, the light's
        // fall across the lane and the lens's vignetting scale a crack's contrast and the
        // texture's alike: the ratio does not change), and whether it is a valley line.
        let s = &self.smooth;
        let at = |r: f32, p: f32| -> f32 {
            // Bilinear, clamped.
            let r = r.clamp(0.0, (rows - 1) as f32);
            let p = p.clamp(0.0, (w - 1) as f32);
            let (r0, p0) = (libm::floorf(r) as usize, libm::floorf(p) as usize);
            let (r1, p1) = ((r0 + 1).min(rows - 1), (p0 + 1).min(w - 1));
            let (fr, fp) = (r - r0 as f32, p - p0 as f32);
            let top = s[r0 * w + p0] * (1.0 - fp) + s[r0 * w + p1] * fp;
            let bottom = s[r1 * w + p0] * (1.0 - fp) + s[r1 * w + p1] * fp;
            top * (1.0 - fr) + bottom * fr
        };
        self.strength[..rows * w].fill(0.0);
        self.label[..rows * w].fill(0);
        let edge = 2usize;
        for r in edge..rows - edge {
            for p in 1..w - 1 {
                let k = r * w + p;
                // x along the lane is the line index, y across is the pixel.
                let ixx = s[k + w] - 2.0 * s[k] + s[k - w];
                let iyy = s[k + 1] - 2.0 * s[k] + s[k - 1];
                let ixy = 0.25 * (s[k + w + 1] - s[k + w - 1] - s[k - w + 1] + s[k - w - 1]);
                let half = 0.5 * (ixx - iyy);
                let root = libm::sqrtf(half * half + ixy * ixy);
                let mean = 0.5 * (ixx + iyy);
                let (l1, l2) = (mean + root, mean - root);
                // The normal's doubled angle (x towards y) from the Hessian, without trig:
                // cos 2n = (Ixx − Iyy) / 2 root, sin 2n = Ixy / root; the line is at n + 90°.
                let (c2, s2) = if root > 0.0 {
                    (half / root, ixy / root)
                } else {
                    (1.0, 0.0)
                };
                let nx = libm::sqrtf((0.5 * (1.0 + c2)).max(0.0));
                let ny = libm::sqrtf((0.5 * (1.0 - c2)).max(0.0)).copysign(s2);
                let (rf, pf) = (r as f32, p as f32);
                let a = at(rf + cfg.flank_px * nx, pf + cfg.flank_px * ny);
                let b = at(rf - cfg.flank_px * nx, pf - cfg.flank_px * ny);
                let flank = a.min(b);
                self.strength[k] = (flank - s[k]) / flank.max(1.0);
                self.cos2[k] = -c2;
                self.sin2[k] = -s2;
                if l1 > 0.0 && l2.abs() <= cfg.anisotropy * l1 {
                    self.label[k] = 1;
                }
            }
        }
        // The texture's own spread of the response, per block of tiles across the strip
        // (median and MAD: robust to the few crack pixels among them); thresholds in its
        // units, never below `min_relative`.
        let block_px = BLOCK_TILES * TILE_PX;
        let blocks = w.div_ceil(block_px);
        self.thresholds.clear();
        for bk in 0..blocks {
            // Each tile's own median and spread; the block's median of medians and upper
            // quartile of spreads. Smooth tiles (paint, sealant, a flat patch) would
            // shrink a pooled spread and let the texture beside them through; a quartile
            // ignores up to three tiles in four of them, and the few crack tiles too.
            self.tile_stats.clear();
            for di in 0..n {
                for tj in bk * BLOCK_TILES..((bk + 1) * BLOCK_TILES).min(w / TILE_PX) {
                    self.sample.clear();
                    for r in (margin + di * TILE_PX..margin + (di + 1) * TILE_PX).step_by(2) {
                        for p in (tj * TILE_PX..(tj + 1) * TILE_PX).step_by(2) {
                            self.sample.push(self.strength[r * w + p]);
                        }
                    }
                    self.tile_stats.push(median_and_scale(&mut self.sample));
                }
            }
            let (median, spread) = if self.tile_stats.is_empty() {
                (0.0, 0.0)
            } else {
                let k = self.tile_stats.len();
                let mid = k / 2;
                let median = self
                    .tile_stats
                    .select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0))
                    .1
                    .0;
                let q3 = (3 * k) / 4;
                let spread = self
                    .tile_stats
                    .select_nth_unstable_by(q3.min(k - 1), |a, b| a.1.total_cmp(&b.1))
                    .1
                    .1;
                (median, spread)
            };
            let floor = cfg.min_relative;
            self.thresholds.push((
                (median + cfg.low * spread).max(floor),
                (median + cfg.high * spread).max(floor),
            ));
        }
        // Hysteresis within the strip.
        for k in 0..rows * w {
            if self.label[k] == 1 && self.strength[k] < self.thresholds[(k % w) / block_px].0 {
                self.label[k] = 0;
            }
        }
        for k in 0..rows * w {
            if self.label[k] == 1 && self.strength[k] >= self.thresholds[(k % w) / block_px].1 {
                self.label[k] = 2;
                self.stack.push(k);
                while let Some(q) = self.stack.pop() {
                    let (qr, qp) = ((q / w) as isize, (q % w) as isize);
                    for dr in -1isize..=1 {
                        for dp in -1isize..=1 {
                            let (nr, np) = (qr + dr, qp + dp);
                            if nr < 0 || np < 0 || nr >= rows as isize || np >= w as isize {
                                continue;
                            }
                            let n = nr as usize * w + np as usize;
                            if self.label[n] == 1 {
                                self.label[n] = 2;
                                self.stack.push(n);
                            }
                        }
                    }
                }
            }
        }
        // Count the tile row's crack pixels per tile.
        self.tiles.fill(TileSum::default());
        let across = w / TILE_PX;
        for r in margin..margin + n * TILE_PX {
            let di = (r - margin) / TILE_PX;
            for p in 0..across * TILE_PX {
                let k = r * w + p;
                if self.label[k] == 2 {
                    let t = &mut self.tiles[di * across + p / TILE_PX];
                    let g = self.strength[k];
                    t.count += 1;
                    t.cos2 += g * self.cos2[k];
                    t.sin2 += g * self.sin2[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 160-line, 160-pixel image: grey 150, with `dark` pixels at grey 60.
    fn image(dark: impl Fn(f32, f32) -> bool) -> Vec<u8> {
        let mut px = vec![150u8; 160 * 160];
        for l in 0..160 {
            for p in 0..160 {
                if dark(l as f32 + 0.5, p as f32 + 0.5) {
                    px[l * 160 + p] = 60;
                }
            }
        }
        px
    }

    #[test]
    fn a_dark_line_is_found_and_a_dark_step_is_not() {
        let cfg = BarConfig::default();
        // A line 4 px wide along the lane at pixel 80: direction 0 in tile column 2.
        let line = image(|_, p| (p - 80.0).abs() < 2.0);
        let t = detect(&Image::new(&line, 160, 160).unwrap(), &cfg).unwrap();
        for i in 0..5 {
            assert_eq!(t.get(i, 2), Some(0), "tile {i}: {:?}", t.cells);
        }
        assert_eq!(t.count(), 5, "{:?}", t.cells);
        // The edge of a shadow: dark beyond pixel 80.
        let step = image(|_, p| p > 80.0);
        let t = detect(&Image::new(&step, 160, 160).unwrap(), &cfg).unwrap();
        assert_eq!(t.count(), 0, "{:?}", t.cells);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let px = [0u8; 64 * 64];
        let img = Image::new(&px, 64, 64).unwrap();
        for cfg in [
            BarConfig {
                sigma_px: 0.0,
                ..Default::default()
            },
            BarConfig {
                flank_px: f32::NAN,
                ..Default::default()
            },
            BarConfig {
                low: 9.0,
                high: 6.0,
                ..Default::default()
            },
            BarConfig {
                anisotropy: 0.0,
                ..Default::default()
            },
        ] {
            assert!(detect(&img, &cfg).is_err(), "{cfg:?}");
        }
    }
}
