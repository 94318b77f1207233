//! The VSS's line-scan camera, emulated from the road (issue #13; §4.3.3, SPEC §1.9): grey
//! images of a [`Road`] at 1/16 in pixels, 2 304 to a 12 ft scan line, deterministic by seed.
//!
//! What sets a pixel's grey, in the order light meets it:
//! * **aggregate texture**: the road's albedo follows the same dense-graded height field
//!   the LSS scans ([`acsm_lss::texture`]): stone tops catch the light, the voids between
//!   them are in shade (`texture_contrast` grey per mm of height), plus a per-pixel stone
//!   albedo speckle (`speckle`);
//! * **patches** replace the road's grey by theirs (`shade`) with a finer texture; **paint**
//!   is bright and smooth; both have crisp edges, anti-aliased over the pixel;
//! * **cracks** darken by their *visible* width and depth: the visible width is the true
//!   width plus ravelled edges (`spall_mm`); light reaches less of a deep, narrow crack's
//!   floor, so its darkness is `crack_darkness` · (1 − e^(−2 depth / width)); a crack
//!   narrower than a pixel darkens the pixel by the fraction it covers;
//! * **sealed** stretches (width 0, SPEC §2.1) are a smooth band of sealant `sealant_band_mm`
//!   wide at `sealant_shade`; **joints** are a filled line of their width at their shade;
//! * **tyre marks**, **stains** and **shadows** multiply what lies below by their shade:
//!   tyre marks and oil stains fade in over `soft_edge_mm`, shadows over a penumbra
//!   `penumbra_mm`;
//! * the **illumination** falls across the lane (`illumination_gradient`, a light on one
//!   side of the truck) and the lens **vignettes** (`vignetting` at the line's ends, ∝ u²);
//! * **camera noise** (`noise_grey`, Gaussian), then 8-bit quantisation.
//!
//! Frame: line *l* images the strip x ∈ [x0 + l·px, x0 + (l + 1)·px) of the road, pixel *p*
//! y ∈ [y0 + p·px, …); the image's tile (i, j) is the planner's tile (col i, row j).

use acsm_core::geometry::Point;
use acsm_lss::texture::{Texture, TextureCache, TextureKind};
use acsm_lss::world::{MarkKind, Road, distance_to_segment};
use acsm_vss::{Image, TILE_PX, TileDirections, direction_number, direction_steps};
use serde::{Deserialize, Serialize};

/// The camera and its lighting (`[camera]` in a config).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Pixel size (mm): 1/16 in.
    pub pixel_mm: f64,
    /// Pixels per scan line: 12 ft.
    pub pixels: usize,
    /// The road's mean grey (0‥255).
    pub road_grey: f64,
    /// Grey per mm of texture height (stone tops bright, voids dark).
    pub texture_contrast: f64,
    /// RMS height (mm) and stone size (mm) of the texture the camera sees.
    pub texture_rms_mm: f64,
    pub texture_correlation_mm: f64,
    /// Per-pixel albedo speckle (fraction of the grey, RMS).
    pub speckle: f64,
    /// Darkness of a deep, narrow crack (fraction of the grey removed).
    pub crack_darkness: f64,
    /// Ravelled edges: the visible width beyond the true width (mm).
    pub spall_mm: f64,
    pub sealant_band_mm: f64,
    pub sealant_shade: f64,
    pub soft_edge_mm: f64,
    pub penumbra_mm: f64,
    /// Fall of the light across the lane (fraction, from one side to the other).
    pub illumination_gradient: f64,
    /// Fall of the lens's light at the ends of a line (fraction).
    pub vignetting: f64,
    /// Camera noise (grey levels, RMS).
    pub noise_grey: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            pixel_mm: 25.4 / 16.0,
            pixels: 2304,
            road_grey: 135.0,
            texture_contrast: 40.0,
            texture_rms_mm: 0.35,
            texture_correlation_mm: 8.0,
            speckle: 0.06,
            crack_darkness: 0.7,
            spall_mm: 1.0,
            sealant_band_mm: 60.0,
            sealant_shade: 0.35,
            soft_edge_mm: 40.0,
            penumbra_mm: 6.0,
            illumination_gradient: 0.2,
            vignetting: 0.15,
            noise_grey: 3.0,
        }
    }
}

impl CameraConfig {
    /// Every setting in its range; keys as `[vss.camera]` spells them.
    pub fn check(&self) -> Result<(), acsm_core::config::ConfigError> {
        acsm_core::config::ConfigError::ranges(&[
            (
                "vss.camera.pixel_mm",
                self.pixel_mm,
                0.01,
                100.0,
                "0.01 to 100 mm",
            ),
            (
                "vss.camera.pixels",
                self.pixels as f64,
                32.0,
                65536.0,
                "32 to 65536",
            ),
            (
                "vss.camera.road_grey",
                self.road_grey,
                0.0,
                255.0,
                "0 to 255",
            ),
            (
                "vss.camera.texture_contrast",
                self.texture_contrast,
                0.0,
                1000.0,
                "0 to 1000 grey per mm",
            ),
            (
                "vss.camera.texture_rms_mm",
                self.texture_rms_mm,
                0.0,
                10.0,
                "0 to 10 mm",
            ),
            (
                "vss.camera.texture_correlation_mm",
                self.texture_correlation_mm,
                0.1,
                1000.0,
                "0.1 to 1000 mm",
            ),
            ("vss.camera.speckle", self.speckle, 0.0, 1.0, "0 to 1"),
            (
                "vss.camera.crack_darkness",
                self.crack_darkness,
                0.0,
                1.0,
                "0 to 1",
            ),
            (
                "vss.camera.spall_mm",
                self.spall_mm,
                0.0,
                100.0,
                "0 to 100 mm",
            ),
            (
                "vss.camera.sealant_band_mm",
                self.sealant_band_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
            (
                "vss.camera.sealant_shade",
                self.sealant_shade,
                0.0,
                2.0,
                "0 to 2",
            ),
            (
                "vss.camera.soft_edge_mm",
                self.soft_edge_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
            (
                "vss.camera.penumbra_mm",
                self.penumbra_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
            (
                "vss.camera.illumination_gradient",
                self.illumination_gradient,
                -1.0,
                1.0,
                "-1 to 1",
            ),
            ("vss.camera.vignetting", self.vignetting, 0.0, 1.0, "0 to 1"),
            (
                "vss.camera.noise_grey",
                self.noise_grey,
                0.0,
                255.0,
                "0 to 255 grey levels",
            ),
        ])
    }
}

/// A rendered image and where it lies on the road.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: usize,
    pub lines: usize,
    pub pixels: Vec<u8>,
    pub pixel_mm: f64,
    /// The road point at the near left corner of pixel (0, 0): x of line 0, y of pixel 0.
    pub origin: Point,
}

impl Frame {
    pub fn image(&self) -> Image<'_> {
        Image::new(&self.pixels, self.width, self.lines).expect("a frame matches its size")
    }

    /// The road point at the centre of tile (i, j).
    pub fn tile_centre(&self, i: usize, j: usize) -> Point {
        let t = TILE_PX as f64 * self.pixel_mm;
        self.origin + Point::new((i as f64 + 0.5) * t, (j as f64 + 0.5) * t)
    }

    /// As a PNG (the `image` crate): lines down the page (the vehicle's travel), the lane
    /// across it.
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), image::ImageError> {
        image::save_buffer(
            path,
            &self.pixels,
            self.width as u32,
            self.lines as u32,
            image::ColorType::L8,
        )
    }
}

/// The whole lane, as the camera sees it driving its length.
pub fn render(road: &Road, cfg: &CameraConfig, seed: u64) -> Frame {
    let lines = (road.length_mm / cfg.pixel_mm).floor() as usize;
    let origin = Point::new(0.0, -(cfg.pixels as f64) * cfg.pixel_mm / 2.0);
    render_window(road, cfg, seed, origin, lines, cfg.pixels)
}

/// `lines` lines of `width` pixels from `origin` (a window of the road: the workspace's
/// part of the image, a test's few tiles).
pub fn render_window(
    road: &Road,
    cfg: &CameraConfig,
    seed: u64,
    origin: Point,
    lines: usize,
    width: usize,
) -> Frame {
    let mut frame = Frame {
        width,
        lines,
        pixels: vec![0; width * lines],
        pixel_mm: cfg.pixel_mm,
        origin,
    };
    let mut strip = vec![0.0f32; width * TILE_PX];
    let mut dark = vec![0.0f32; width * TILE_PX];
    let mut first = 0;
    while first < lines {
        let n = TILE_PX.min(lines - first);
        render_strip(
            road,
            cfg,
            seed,
            &frame,
            first,
            n,
            &mut strip[..n * width],
            &mut dark[..n * width],
        );
        frame.pixels[first * width..(first + n) * width]
            .iter_mut()
            .zip(&strip[..n * width])
            .for_each(|(p, &g)| *p = g.round().clamp(0.0, 255.0) as u8);
        first += n;
    }
    frame
}

/// A stateless hash of (seed, line, pixel) to 64 bits.
fn hash(seed: u64, a: u64, b: u64) -> u64 {
    let mut z =
        seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// An approximately standard normal deviate from 64 bits: the sum of four 16-bit uniforms
/// (Irwin–Hall, variance 4/12), scaled.
fn normal(h: u64) -> f32 {
    let s: u32 = (0..4).map(|k| ((h >> (16 * k)) & 0xFFFF) as u32).sum();
    (s as f32 / 65535.0 - 2.0) * 1.732_050_8
}

fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[allow(clippy::too_many_arguments)]
fn render_strip(
    road: &Road,
    cfg: &CameraConfig,
    seed: u64,
    frame: &Frame,
    first: usize,
    n: usize,
    grey: &mut [f32],
    dark: &mut [f32],
) {
    let (w, px) = (frame.width, cfg.pixel_mm);
    let centre = |l: usize, p: usize| {
        frame.origin + Point::new((first + l) as f64 + 0.5, p as f64 + 0.5) * px
    };
    // The strip's extent on the road, and the pixels a box covers.
    let (x_lo, x_hi) = (
        frame.origin.x + first as f64 * px,
        frame.origin.x + (first + n) as f64 * px,
    );
    let (y_lo, y_hi) = (frame.origin.y, frame.origin.y + w as f64 * px);
    let span = |lo: Point, hi: Point| -> Option<(usize, usize, usize, usize)> {
        if hi.x < x_lo || lo.x > x_hi || hi.y < y_lo || lo.y > y_hi {
            return None;
        }
        let l0 = (((lo.x - frame.origin.x) / px).floor() as isize - first as isize).max(0) as usize;
        let l1 = ((((hi.x - frame.origin.x) / px).ceil() as isize - first as isize).max(0)
            as usize)
            .min(n);
        let p0 = (((lo.y - y_lo) / px).floor().max(0.0)) as usize;
        let p1 = ((((hi.y - y_lo) / px).ceil()).max(0.0) as usize).min(w);
        (l0 < l1 && p0 < p1).then_some((l0, l1, p0, p1))
    };

    // The road's grey: texture albedo, speckle; patches' own grey and finer texture.
    let texture = Texture {
        seed: seed ^ 0x7E47,
        roughness_mm: cfg.texture_rms_mm,
        correlation_mm: cfg.texture_correlation_mm,
        kind: TextureKind::Dense,
        tines: Default::default(),
    };
    let patches: Vec<_> = road
        .marks
        .iter()
        .filter(|m| m.kind == MarkKind::Patch)
        .filter(|m| {
            let (lo, hi) = m.bounds();
            span(lo, hi).is_some()
        })
        .collect();
    let mut cache = TextureCache::default();
    for l in 0..n {
        for p in 0..w {
            let c = centre(l, p);
            let mut base = cfg.road_grey;
            let mut contrast = cfg.texture_contrast;
            for m in &patches {
                let inside = (0.5 - m.signed_distance(c) / px).clamp(0.0, 1.0);
                base *= 1.0 + (m.shade - 1.0) * inside;
                contrast *= 1.0 - 0.5 * inside;
            }
            let h = texture.height_cached(c.x, c.y, &mut cache);
            let speckle = normal(hash(seed, (first + l) as u64, p as u64)) as f64 * cfg.speckle;
            grey[l * w + p] = ((base + contrast * h) * (1.0 + speckle)) as f32;
        }
    }

    // Paint: bright, smooth, crisp.
    for m in road.marks.iter().filter(|m| m.kind == MarkKind::Paint) {
        let (lo, hi) = m.bounds();
        let Some((l0, l1, p0, p1)) = span(lo, hi) else {
            continue;
        };
        for l in l0..l1 {
            for p in p0..p1 {
                let c = centre(l, p);
                let cover = (0.5 - m.signed_distance(c) / px).clamp(0.0, 1.0);
                if cover > 0.0 {
                    let k = l * w + p;
                    let paint = cfg.road_grey
                        * m.shade
                        * (1.0
                            + 0.02
                                * normal(hash(seed ^ 0xFA17, (first + l) as u64, p as u64)) as f64);
                    grey[k] = (grey[k] as f64 * (1.0 - cover) + paint * cover) as f32;
                }
            }
        }
    }

    // Cracks: the darkest crack over a pixel sets it (segments meet without doubling);
    // sealed stretches lay their band.
    dark.fill(0.0);
    let mut seal = vec![0.0f32; w * n];
    for crack in &road.cracks {
        for s in &crack.segments {
            let sealed = !s.visible();
            let half = if sealed {
                0.5 * cfg.sealant_band_mm
            } else {
                0.5 * (s.width_mm + cfg.spall_mm)
            };
            let reach = Point::new(half + px, half + px);
            let Some((l0, l1, p0, p1)) = span(s.a.inf(&s.b) - reach, s.a.sup(&s.b) + reach) else {
                continue;
            };
            let darkness =
                cfg.crack_darkness * (1.0 - (-2.0 * s.depth_mm / s.width_mm.max(0.1)).exp());
            for l in l0..l1 {
                for p in p0..p1 {
                    let d = distance_to_segment(centre(l, p), s.a, s.b);
                    let cover = ((half - d) / px + 0.5).clamp(0.0, 1.0) as f32;
                    let k = l * w + p;
                    if sealed {
                        seal[k] = seal[k].max(cover);
                    } else {
                        dark[k] = dark[k].max(darkness as f32 * cover);
                    }
                }
            }
        }
    }
    // Joints: a filled line at their shade.
    for m in road.marks.iter().filter(|m| m.kind == MarkKind::Joint) {
        let (lo, hi) = m.bounds();
        let Some((l0, l1, p0, p1)) = span(lo - Point::new(px, px), hi + Point::new(px, px)) else {
            continue;
        };
        for l in l0..l1 {
            for p in p0..p1 {
                let cover = (0.5 - m.signed_distance(centre(l, p)) / px).clamp(0.0, 1.0);
                let k = l * w + p;
                dark[k] = dark[k].max(((1.0 - m.shade) * cover) as f32);
            }
        }
    }
    let sealant = (cfg.road_grey * cfg.sealant_shade) as f32;
    for k in 0..w * n {
        grey[k] *= 1.0 - dark[k];
        grey[k] += (sealant - grey[k]) * seal[k];
    }

    // Tyre marks, stains and shadows: multiplicative, soft-edged.
    for m in road
        .marks
        .iter()
        .filter(|m| matches!(m.kind, MarkKind::Tyre | MarkKind::Stain | MarkKind::Shadow))
    {
        let soft = if m.kind == MarkKind::Shadow {
            cfg.penumbra_mm
        } else {
            cfg.soft_edge_mm
        };
        let (lo, hi) = m.bounds();
        let Some((l0, l1, p0, p1)) = span(lo, hi) else {
            continue;
        };
        for l in l0..l1 {
            for p in p0..p1 {
                let d = m.signed_distance(centre(l, p));
                let inside = if m.kind == MarkKind::Shadow {
                    (0.5 - d / soft.max(px)).clamp(0.0, 1.0)
                } else {
                    smoothstep(-d / soft.max(px))
                };
                if inside > 0.0 {
                    grey[l * w + p] *= (1.0 - (1.0 - m.shade) * inside) as f32;
                }
            }
        }
    }

    // Light across the lane, the lens, the sensor.
    let full = cfg.pixels.max(1) as f64;
    for p in 0..w {
        let y = centre(0, p).y;
        let v = ((y + full * px / 2.0) / (full * px)).clamp(0.0, 1.0);
        let u = 2.0 * v - 1.0;
        let gain =
            ((1.0 + cfg.illumination_gradient * (0.5 - v)) * (1.0 - cfg.vignetting * u * u)) as f32;
        for l in 0..n {
            let k = l * w + p;
            grey[k] = grey[k] * gain
                + cfg.noise_grey as f32
                    * normal(hash(seed ^ 0xCA3E7A, (first + l) as u64, p as u64));
        }
    }
}

/// The tiles a crack's visible centreline crosses, each with the crack's mean direction
/// there (doubled angles: modulo 180°): what a perfect detector reports. Sealed stretches
/// are not cracks to seal.
pub fn truth_tiles(road: &Road, frame: &Frame) -> TileDirections {
    let (along, across) = frame.image().tiles();
    let tile = TILE_PX as f64 * frame.pixel_mm;
    let mut sums = vec![Point::zeros(); along * across];
    for crack in &road.cracks {
        for s in crack.segments.iter().filter(|s| s.visible()) {
            let d = s.b - s.a;
            let steps = (d.norm() / 2.0).ceil().max(1.0) as usize;
            let h = d.y.atan2(d.x);
            for k in 0..=steps {
                let q = s.a + d * (k as f64 / steps as f64) - frame.origin;
                let (i, j) = ((q.x / tile).floor(), (q.y / tile).floor());
                if i >= 0.0 && j >= 0.0 && (i as usize) < along && (j as usize) < across {
                    sums[j as usize * along + i as usize] +=
                        Point::new((2.0 * h).cos(), (2.0 * h).sin());
                }
            }
        }
    }
    let mut out = TileDirections::empty(along, across);
    for (k, s) in sums.iter().enumerate() {
        if *s != Point::zeros() {
            out.cells[k] = Some(direction_number((0.5 * s.y.atan2(s.x)) as f32));
        }
    }
    out
}

/// A detector's tiles against the truth, with one tile's tolerance (§4.3.3's planner joins
/// neighbours anyway).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TileScore {
    /// Detected tiles with a true crack tile within one tile.
    pub true_positive: usize,
    pub false_positive: usize,
    /// True crack tiles with no detected tile within one tile.
    pub missed: usize,
    pub truth: usize,
    pub precision: f64,
    pub recall: f64,
    pub f1: f64,
    /// Mean direction error (deg) of detected tiles on a true crack tile.
    pub direction_error_deg: f64,
    /// Of those, the share more than one 22.5° step off.
    pub direction_wrong: f64,
}

pub fn score(detected: &TileDirections, truth: &TileDirections) -> TileScore {
    let (along, across) = (truth.along, truth.across);
    let near = |t: &TileDirections, i: usize, j: usize| {
        (i.saturating_sub(1)..(i + 2).min(along))
            .any(|a| (j.saturating_sub(1)..(j + 2).min(across)).any(|b| t.get(a, b).is_some()))
    };
    let mut s = TileScore::default();
    let (mut err, mut wrong, mut on) = (0.0, 0usize, 0usize);
    for j in 0..across {
        for i in 0..along {
            if let Some(d) = detected.get(i, j) {
                if near(truth, i, j) {
                    s.true_positive += 1;
                } else {
                    s.false_positive += 1;
                }
                if let Some(t) = truth.get(i, j) {
                    let steps = direction_steps(d, t);
                    err += steps as f64 * 22.5;
                    wrong += (steps > 1) as usize;
                    on += 1;
                }
            }
            if truth.get(i, j).is_some() {
                s.truth += 1;
                if !near(detected, i, j) {
                    s.missed += 1;
                }
            }
        }
    }
    let detected_n = s.true_positive + s.false_positive;
    s.precision = if detected_n == 0 {
        1.0
    } else {
        s.true_positive as f64 / detected_n as f64
    };
    s.recall = if s.truth == 0 {
        1.0
    } else {
        1.0 - s.missed as f64 / s.truth as f64
    };
    s.f1 = if s.precision + s.recall > 0.0 {
        2.0 * s.precision * s.recall / (s.precision + s.recall)
    } else {
        0.0
    };
    if on > 0 {
        s.direction_error_deg = err / on as f64;
        s.direction_wrong = wrong as f64 / on as f64;
    }
    s
}

/// Marks to draw over an image: tiles in a colour, and paths (road points) in a colour.
pub struct Overlay<'a> {
    pub tiles: Vec<(&'a TileDirections, [u8; 3])>,
    pub paths: Vec<(&'a [Point], [u8; 3])>,
}

/// The image in colour, `scale` times smaller (block means), with each detector's tiles as
/// a stroke along its direction through the tile's centre and each path as a line: the
/// figure a person checks a detector with.
pub fn overlay(frame: &Frame, marks: &Overlay<'_>, scale: usize) -> image::RgbImage {
    let scale = scale.max(1);
    let (w, h) = (frame.width / scale, frame.lines / scale);
    // Lines down the page, as the grey PNG.
    let mut img = image::RgbImage::new(w as u32, h as u32);
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0u32;
            for l in y * scale..(y + 1) * scale {
                for p in x * scale..(x + 1) * scale {
                    sum += frame.pixels[l * frame.width + p] as u32;
                }
            }
            let g = (sum / (scale * scale) as u32) as u8;
            img.put_pixel(x as u32, y as u32, image::Rgb([g, g, g]));
        }
    }
    // Road point → (column, row) of the scaled image.
    let to_px = |q: Point| {
        let d = (q - frame.origin) / (frame.pixel_mm * scale as f64);
        (d.y, d.x)
    };
    let tile = TILE_PX as f64 * frame.pixel_mm;
    for (tiles, colour) in &marks.tiles {
        for j in 0..tiles.across {
            for i in 0..tiles.along {
                if let Some(n) = tiles.get(i, j) {
                    let c = frame.tile_centre(i, j);
                    let a = (n as f64 * 22.5).to_radians();
                    let d = Point::new(a.cos(), a.sin()) * (0.42 * tile);
                    stroke(&mut img, to_px(c - d), to_px(c + d), *colour);
                }
            }
        }
    }
    for (path, colour) in &marks.paths {
        for w in path.windows(2) {
            stroke(&mut img, to_px(w[0]), to_px(w[1]), *colour);
        }
    }
    img
}

/// A straight stroke from `a` to `b` (pixels), clipped to the image.
fn stroke(img: &mut image::RgbImage, a: (f64, f64), b: (f64, f64), colour: [u8; 3]) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            img.put_pixel(x as u32, y as u32, image::Rgb(colour));
        }
    }
}
