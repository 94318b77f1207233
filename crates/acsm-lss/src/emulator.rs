//! The MVS-30 laser-line sensor, emulated (§3.2, §4.3.2).
//!
//! The scan line lies across the tool's heading (along n̂), centred `lookahead_mm` ahead of
//! the tool, so the reading is a *relative* proximity: the distance along the scan line,
//! which depends on the tool's orientation (§4.3.2, §4.4.5). Each profile samples the road
//! surface — [`Texture`] plus every visible crack segment's cross-section — at `points`
//! positions over `fov_mm`, adds measurement noise and drops points at random (specular
//! returns, dust). The offset is never computed from geometry: the detector must find it.

use crate::crack::Crack;
use crate::rng::Rng;
use crate::texture::{Texture, TextureCache};
use acsm_core::geometry::{Point, Pose};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScanConfig {
    /// Field of view along the scan line (§3.2: ≈ 75 mm).
    pub fov_mm: f64,
    /// Points per profile (spacing fov/(points−1): 0.147 mm at 512, under §3.2's 0.4 mm).
    pub points: usize,
    /// Profile rate (§3.2: 33 Hz).
    pub rate_hz: f64,
    /// Scan line ahead of the tool centre along the heading.
    pub lookahead_mm: f64,
    pub roughness_mm: f64,
    pub correlation_mm: f64,
    /// RMS of white measurement noise per point.
    pub noise_mm: f64,
    /// Probability that a point is dropped (NaN).
    pub dropout: f64,
    /// Crack walls slope over this width (mm) on each side; 0 = vertical (`section = "box"`).
    pub wall_mm: f64,
    /// The road surface model (`"value"`, `"dense"`, `"open-graded"`, `"chip-seal"`,
    /// `"tined"`).
    pub texture: crate::texture::TextureKind,
    /// `texture = "tined"`: the grooves' nominal spacing, width and depth (mm) and their
    /// direction (degrees from the world's +x); see [`crate::texture::Tines`].
    pub tine_spacing_mm: f64,
    pub tine_width_mm: f64,
    pub tine_depth_mm: f64,
    pub tine_deg: f64,
    /// The crack's cross-section (`"box"`, `"v"`, `"u"`, `"trapezoid"`, `"spalled"`,
    /// `"branched"`).
    pub section: Section,
    /// The crack is sealed: a smooth band flush with the road, no depth (a look-alike).
    pub sealed: bool,
    /// A sealed crack's band of sealant is this wide (mm, edge to edge, centred on the
    /// crack: an overband, the sealant squeegeed over the road on both sides); 0 = the
    /// crack's own width. Beyond the crack the sealant fills the texture's voids up to its
    /// top and the stones that stand higher show through it.
    pub overband_mm: f64,
    /// How far the sealant's top stands above the road's mean level (mm; 0 = flush): an
    /// overband's thickness, thinning to nothing over [`FEATHER_MM`] at its edges.
    pub overband_height_mm: f64,
    /// A second, parallel crack at this signed distance (mm, + = left of the crack's
    /// direction) from the crack's centreline; 0 = none. Its width and depth are the crack's
    /// times `second_crack_scale`.
    pub second_crack_mm: f64,
    pub second_crack_scale: f64,
    /// A paint stripe 100 mm wide whose near edge lies at this signed distance from the
    /// crack (0 = none), `paint_height_mm` proud of the road, its top smooth.
    pub paint_mm: f64,
    pub paint_height_mm: f64,
    /// Beyond this signed distance from the crack the road is `step_mm` lower (the edge of a
    /// pothole or a milled patch; 0 = none).
    pub step_at_mm: f64,
    pub step_mm: f64,
    /// The road's cross slope: height gained per mm along the world y axis.
    pub cross_slope: f64,
    /// The sensor rolled about its heading: a tilt of the whole profile (degrees).
    pub roll_deg: f64,
    /// A constant error of the sensor's range (mm).
    pub range_offset_mm: f64,
    /// The bow of the sensor's line: the height it reads at either end of the view less
    /// that at the middle (mm), quadratic in between — an uncalibrated lens's radial
    /// distortion, or a laser fan that is not quite a plane (the "smile" of a line
    /// generator). 0 = a straight line.
    pub bow_mm: f64,
    /// The laser spot's blur: a Gaussian of this σ (mm) along the scan line; 0 = sharp.
    pub blur_mm: f64,
    /// Triangulation occlusion: the camera views the laser line from this angle off the
    /// vertical, from the left end of the line (negative: from the right); points it cannot
    /// see behind a wall are dropped. 0 = no occlusion.
    pub occlusion_deg: f64,
    /// The height resolution: heights are rounded to multiples of this (mm); 0 = none.
    pub quantum_mm: f64,
    /// Dropped points come in runs of this mean length (points; 1 = single points).
    pub dropout_run: f64,
    /// Multi-point spikes (specular multipath): mean runs per profile, the longest run in
    /// points, and their height (mm, either sign).
    pub spikes: f64,
    pub spike_points: u32,
    pub spike_mm: f64,
}

/// Over how many millimetres an overband's sealant thins to nothing at its edges (a
/// squeegee leaves a feathered edge, not a step).
pub const FEATHER_MM: f64 = 3.0;

/// A crack's cross-section across its centreline (issue #16: the emulator's own cracks had
/// only steep walls, so a detector blind to sloped walls was never caught).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Section {
    /// Vertical walls, sloped over `wall_mm` (a fresh crack).
    #[default]
    Box,
    /// Straight walls meeting at the centre (a weathered crack).
    V,
    /// A rounded floor, walls vertical at the rim.
    U,
    /// A flat floor half the width, straight walls over the outer quarters.
    Trapezoid,
    /// A deep core half the width with shallow chipped shoulders (30 % of the depth).
    Spalled,
    /// Two branches of a fork side by side, each a third of the width with a rounded floor,
    /// the intact ridge between them at the road's level (where a crack splits, or two
    /// cracks run together).
    Branched,
}

impl Section {
    /// Depth below the road at distance `d` from the centreline of a crack `hw` half-wide
    /// and `depth` deep.
    pub fn depth_at(self, d: f64, hw: f64, depth: f64, wall_mm: f64) -> f64 {
        if d >= hw {
            return 0.0;
        }
        match self {
            Self::Box => {
                if d <= hw - wall_mm {
                    depth
                } else if wall_mm > 0.0 {
                    depth * (hw - d) / wall_mm
                } else {
                    0.0
                }
            }
            Self::V => depth * (1.0 - d / hw),
            Self::U => depth * (1.0 - (d / hw) * (d / hw)).sqrt(),
            Self::Trapezoid => {
                if d <= 0.5 * hw {
                    depth
                } else {
                    depth * (hw - d) / (0.5 * hw)
                }
            }
            Self::Spalled => {
                if d <= 0.5 * hw {
                    depth
                } else {
                    0.3 * depth * (hw - d) / (0.5 * hw)
                }
            }
            Self::Branched => {
                let b = hw / 3.0;
                let e = (d - 2.0 * b).abs() / b;
                if e < 1.0 {
                    depth * (1.0 - e * e).sqrt()
                } else {
                    0.0
                }
            }
        }
    }
}

impl Default for ScanConfig {
    fn default() -> Self {
        Self {
            fov_mm: 75.0,
            points: 512,
            rate_hz: 33.0,
            lookahead_mm: 50.0,
            roughness_mm: 0.3,
            correlation_mm: 2.0,
            noise_mm: 0.05,
            dropout: 0.02,
            wall_mm: 0.3,
            texture: crate::texture::TextureKind::Value,
            tine_spacing_mm: 19.0,
            tine_width_mm: 3.0,
            tine_depth_mm: 3.0,
            tine_deg: 0.0,
            section: Section::Box,
            sealed: false,
            overband_mm: 0.0,
            overband_height_mm: 0.0,
            second_crack_mm: 0.0,
            second_crack_scale: 0.5,
            paint_mm: 0.0,
            paint_height_mm: 2.5,
            step_at_mm: 0.0,
            step_mm: 0.0,
            cross_slope: 0.0,
            roll_deg: 0.0,
            range_offset_mm: 0.0,
            bow_mm: 0.0,
            blur_mm: 0.0,
            occlusion_deg: 0.0,
            quantum_mm: 0.0,
            dropout_run: 1.0,
            spikes: 0.0,
            spike_points: 2,
            spike_mm: 5.0,
        }
    }
}

impl ScanConfig {
    pub fn spacing_mm(&self) -> f64 {
        self.fov_mm / (self.points - 1) as f64
    }

    /// Half the width of a sealed crack's band of sealant, for a crack `width_mm` wide.
    fn band_half_width(&self, width_mm: f64) -> f64 {
        if self.sealed {
            0.5 * width_mm.max(self.overband_mm)
        } else {
            0.5 * width_mm
        }
    }

    /// Whether any look-alike beside the crack is on (they need the signed distance).
    fn distractors(&self) -> bool {
        self.second_crack_mm != 0.0 || self.paint_mm != 0.0 || self.step_at_mm != 0.0
    }

    /// Whether any sensor effect after sampling is on.
    fn sensor_effects(&self) -> bool {
        self.blur_mm > 0.0
            || self.occlusion_deg != 0.0
            || self.quantum_mm > 0.0
            || self.spikes > 0.0
            || self.dropout_run > 1.0
            || self.roll_deg != 0.0
            || self.range_offset_mm != 0.0
            || self.bow_mm != 0.0
    }
}

pub struct LssEmulator {
    pub cfg: ScanConfig,
    texture: Texture,
    rng: Rng,
    /// Standard normals drawn once; each profile reads them from a random start with a
    /// random odd stride, so that noise costs no transcendental per point.
    noise: Vec<f64>,
    /// The segments the last scan line crossed, kept for the next (see [`Self::scan`]).
    near: Vec<(usize, (f64, f64))>,
    /// Scratch of the sensor effects: the ideal heights and a blurred copy.
    ideal: Vec<f64>,
    blurred: Vec<f64>,
    /// The road's marks the laser sees by their height (issue #13): paint raised, a joint
    /// with depth a groove; stains, shadows and tyre marks none (the camera's, not the
    /// laser's). See [`Self::with_marks`].
    marks: Vec<crate::world::Mark>,
    /// The marks the last scan line crossed (kept: no allocation once grown).
    near_marks: Vec<usize>,
}

const NOISE_TABLE: usize = 1 << 14;

impl LssEmulator {
    pub fn new(cfg: ScanConfig, seed: u64) -> Self {
        let texture = Texture {
            seed,
            roughness_mm: cfg.roughness_mm,
            correlation_mm: cfg.correlation_mm,
            kind: cfg.texture,
            tines: crate::texture::Tines {
                spacing_mm: cfg.tine_spacing_mm,
                width_mm: cfg.tine_width_mm,
                depth_mm: cfg.tine_depth_mm,
                direction_deg: cfg.tine_deg,
            },
        };
        let mut rng = Rng::new(seed.wrapping_add(1));
        let noise = (0..NOISE_TABLE).map(|_| rng.gauss()).collect();
        Self {
            cfg,
            texture,
            rng,
            noise,
            near: Vec::new(),
            ideal: Vec::new(),
            blurred: Vec::new(),
            marks: Vec::new(),
            near_marks: Vec::new(),
        }
    }

    /// Scans a road with these marks beside the crack (a road file's, `acsm_lss::world`).
    pub fn with_marks(mut self, marks: Vec<crate::world::Mark>) -> Self {
        self.marks = marks;
        self
    }

    /// Centre of the scan line for a tool at `tool`.
    pub fn scan_centre(&self, tool: &Pose) -> acsm_core::geometry::Point {
        tool.at(self.cfg.lookahead_mm, 0.0)
    }

    /// Scans the road under the sensor of a tool at `tool` into `out` (`cfg.points` long).
    pub fn scan(&mut self, crack: &Crack, tool: &Pose, out: &mut [f32]) {
        let n = self.cfg.points;
        assert_eq!(out.len(), n, "profile buffer must hold ScanConfig::points");
        let centre = self.scan_centre(tool);
        let normal = tool.normal();
        let half = self.cfg.fov_mm / 2.0;
        // Only segments whose band (half-width plus wall) the scan line crosses within the
        // field of view matter, each over the stretch [lo, hi] of the line where it can cut.
        // All of them: a digitised crack with vertices 0.5 mm apart puts a hundred segments
        // near the line (a fixed list of the first 16 near the centre lost the crack after
        // 55 mm, issue #11). The list is kept between scans, so a scan allocates nothing
        // once it has grown.
        let spacing = self.cfg.spacing_mm();
        let mut near = core::mem::take(&mut self.near);
        near.clear();
        for (k, s) in crack.segments.iter().enumerate() {
            let reach = self.cfg.band_half_width(s.width_mm) + self.cfg.wall_mm;
            if !s.visible() || s.closest(centre).1 > half + 2.0 * reach {
                continue;
            }
            let (lo, hi) = band_interval(s.a, s.b, reach, centre, normal);
            if lo <= hi && hi >= -half && lo <= half {
                near.push((k, (lo, hi)));
            }
        }
        // Look-alikes beside the crack are placed by the signed distance from its centreline:
        // every segment within 250 mm of the scan line may be the nearest.
        let beside = self.cfg.distractors();
        let mut beside_segments: Vec<usize> = Vec::new();
        if beside {
            beside_segments.extend(
                (0..crack.segments.len())
                    .filter(|&k| crack.segments[k].closest(centre).1 < half + 250.0),
            );
        }
        // Marks whose box the scan line's box meets, and that have a height to see.
        let mut near_marks = core::mem::take(&mut self.near_marks);
        near_marks.clear();
        let (a, b) = (centre - normal * half, centre + normal * half);
        let (lo, hi) = (a.inf(&b), a.sup(&b));
        for (k, m) in self.marks.iter().enumerate() {
            let (mlo, mhi) = m.bounds();
            if m.height_mm != 0.0
                && mlo.x <= hi.x
                && mhi.x >= lo.x
                && mlo.y <= hi.y
                && mhi.y >= lo.y
            {
                near_marks.push(k);
            }
        }
        let sensor = self.cfg.sensor_effects();
        let mut ideal = core::mem::take(&mut self.ideal);
        if sensor {
            ideal.clear();
            ideal.resize(n, 0.0);
        }
        let mut cache = TextureCache::default();
        let mut k_noise = (self.rng.next_u64() as usize) % NOISE_TABLE;
        let stride = (self.rng.next_u64() as usize % (NOISE_TABLE / 2)) | 1;
        // Dropouts: 16 bits of a random word per point, so probabilities resolve to 1/65536.
        let drop_below = (self.cfg.dropout.clamp(0.0, 1.0) * 65536.0) as u64;
        let mut bits = 0u64;
        for (i, h) in out.iter_mut().enumerate() {
            let u = -half + i as f64 * spacing;
            let p = centre + normal * u;
            let texture = self.texture.height_cached(p.x, p.y, &mut cache);
            let mut z = texture;
            let mut cut: f64 = 0.0;
            let mut sealed_here = false;
            // The sealant's top above the road's mean where a band covers this point (the
            // highest of the bands of the segments near it).
            let mut sealant: Option<f64> = None;
            for &(k, (lo, hi)) in &near {
                if u < lo || u > hi {
                    continue;
                }
                let s = &crack.segments[k];
                let (_, d) = s.closest(p);
                let hw = s.width_mm / 2.0;
                if self.cfg.sealed {
                    sealed_here |= d < hw;
                    let hb = self.cfg.band_half_width(s.width_mm);
                    if d < hb && (self.cfg.overband_mm > 0.0 || self.cfg.overband_height_mm > 0.0) {
                        // Feathered: the layer thins linearly to nothing at the band's edge.
                        let top = self.cfg.overband_height_mm * ((hb - d) / FEATHER_MM).min(1.0);
                        sealant = Some(sealant.map_or(top, |t: f64| t.max(top)));
                    }
                    continue;
                }
                cut = cut.max(
                    self.cfg
                        .section
                        .depth_at(d, hw, s.depth_mm, self.cfg.wall_mm),
                );
            }
            if let Some(top) = sealant {
                // An overband: over the crack the sealant's smooth top (a faint trace of the
                // texture under it); beside it the voids filled to that top, the stones
                // standing higher showing through.
                let smooth = top + 0.1 * texture;
                z = if sealed_here {
                    smooth
                } else {
                    texture.max(smooth)
                };
            } else if sealed_here {
                // Sealant levelled flush with the road: the band is smooth.
                z = 0.1 * texture;
            }
            if beside {
                z += self.beside(crack, &beside_segments, p, texture, &mut cut);
            }
            for &m in &near_marks {
                let mark = &self.marks[m];
                if mark.signed_distance(p) < 0.0 {
                    z += match mark.kind {
                        // Paint fills the texture and stands proud of the road's mean.
                        crate::world::MarkKind::Paint => mark.height_mm - 0.9 * texture,
                        _ => mark.height_mm,
                    };
                }
            }
            z -= cut;
            z += self.cfg.cross_slope * p.y;
            if sensor {
                ideal[i] = z;
            }
            z += self.cfg.noise_mm * self.noise[k_noise];
            k_noise = (k_noise + stride) % NOISE_TABLE;
            if i % 4 == 0 {
                bits = self.rng.next_u64();
            }
            let drop = (bits & 0xFFFF) < drop_below;
            bits >>= 16;
            *h = if drop { f32::NAN } else { z as f32 };
        }
        self.near = near;
        self.near_marks = near_marks;
        if sensor {
            self.sensor_effects(&ideal, out);
        }
        self.ideal = ideal;
    }

    /// The height change (mm) of the look-alikes beside the crack at `p` (whose texture
    /// height is `texture`), and the second crack's cut into `cut`.
    fn beside(
        &self,
        crack: &Crack,
        segments: &[usize],
        p: Point,
        texture: f64,
        cut: &mut f64,
    ) -> f64 {
        // Signed distance from the nearest segment: + on the left of its direction.
        let mut best: Option<(f64, f64, &crate::crack::Segment)> = None;
        for &k in segments {
            let s = &crack.segments[k];
            let (_, d) = s.closest(p);
            if best.is_none_or(|(bd, _, _)| d < bd) {
                let ab = s.b - s.a;
                let ap = p - s.a;
                let side = if ab.x * ap.y - ab.y * ap.x >= 0.0 {
                    1.0
                } else {
                    -1.0
                };
                best = Some((d, side * d, s));
            }
        }
        let Some((_, sd, s)) = best else {
            return 0.0;
        };
        let c = &self.cfg;
        let mut dz = 0.0;
        if c.second_crack_mm != 0.0 {
            let k = c.second_crack_scale;
            let d2 = (sd - c.second_crack_mm).abs();
            *cut = cut.max(
                c.section
                    .depth_at(d2, 0.5 * k * s.width_mm, k * s.depth_mm, c.wall_mm),
            );
        }
        let beyond = |at: f64| at != 0.0 && (sd - at) * at.signum() >= 0.0;
        if beyond(c.paint_mm) && (sd - c.paint_mm).abs() <= 100.0 {
            // Paint fills the texture and stands proud of the road's mean.
            dz += c.paint_height_mm - 0.9 * texture;
        }
        if beyond(c.step_at_mm) {
            dz -= c.step_mm;
        }
        dz
    }

    /// The sensor after sampling (issue #16): roll and range offset, the spot's blur, the
    /// camera's occlusion, quantisation, runs of dropped points and multi-point spikes, on
    /// the profile `out` whose noise-free heights are `ideal`. Random draws happen only here
    /// and only when an effect is on, so a run without them is what it always was.
    fn sensor_effects(&mut self, ideal: &[f64], out: &mut [f32]) {
        let n = out.len();
        let c = self.cfg;
        let spacing = c.spacing_mm();
        let half = c.fov_mm / 2.0;
        // The noise each point got, kept apart from the surface it measured.
        let mut blurred = core::mem::take(&mut self.blurred);
        blurred.clear();
        blurred.extend_from_slice(ideal);
        let tilt = c.roll_deg.to_radians().tan();
        if c.blur_mm > 0.0 {
            let sigma = c.blur_mm / spacing;
            let reach = (3.0 * sigma).ceil() as isize;
            let weights: Vec<f64> = (-reach..=reach)
                .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
                .collect();
            for (i, b) in blurred.iter_mut().enumerate() {
                let (mut s, mut w) = (0.0, 0.0);
                for (kk, &wk) in weights.iter().enumerate() {
                    let j = i as isize + kk as isize - reach;
                    if j >= 0 && (j as usize) < n {
                        s += wk * ideal[j as usize];
                        w += wk;
                    }
                }
                *b = s / w;
            }
        }
        for (i, h) in out.iter_mut().enumerate() {
            if h.is_nan() {
                continue;
            }
            let u = -half + i as f64 * spacing;
            let noise = *h as f64 - ideal[i];
            let bow = c.bow_mm * (u / half) * (u / half);
            let mut z = blurred[i] + noise + u * tilt + c.range_offset_mm + bow;
            if c.quantum_mm > 0.0 {
                z = (z / c.quantum_mm).round() * c.quantum_mm;
            }
            *h = z as f32;
        }
        if c.occlusion_deg != 0.0 {
            // Visible if no point between it and the camera rises above its line of sight:
            // key = z − u·cot θ must be at least that of every point nearer the camera.
            let cot = 1.0 / c.occlusion_deg.abs().to_radians().tan();
            let from_left = c.occlusion_deg > 0.0;
            let mut horizon = f64::NEG_INFINITY;
            for k in 0..n {
                let i = if from_left { k } else { n - 1 - k };
                let u = -half + i as f64 * spacing;
                let key = ideal[i] + if from_left { u * cot } else { -u * cot };
                if key < horizon - 1e-9 {
                    out[i] = f32::NAN;
                }
                horizon = horizon.max(key);
            }
        }
        if c.dropout_run > 1.0 {
            let start = c.dropout.clamp(0.0, 1.0) / c.dropout_run;
            let mut left = 0usize;
            for h in out.iter_mut() {
                if left == 0 && self.rng.uniform() < start {
                    // Geometric run length with the configured mean.
                    let g = -(1.0 - self.rng.uniform()).ln() * c.dropout_run;
                    left = (g.ceil() as usize).max(1);
                }
                if left > 0 {
                    *h = f32::NAN;
                    left -= 1;
                }
            }
        }
        if c.spikes > 0.0 {
            // Poisson count of runs (Knuth's method: the mean is small).
            let limit = (-c.spikes).exp();
            let mut prod = self.rng.uniform();
            while prod > limit {
                let len = 1 + (self.rng.next_u64() % c.spike_points.max(1) as u64) as usize;
                let at = (self.rng.next_u64() % n as u64) as usize;
                let sign = if self.rng.uniform() < 0.5 { -1.0 } else { 1.0 };
                let height = sign * c.spike_mm * (0.5 + self.rng.uniform());
                for h in out[at..(at + len).min(n)].iter_mut() {
                    *h = (*h as f64 + height) as f32;
                }
                prod *= self.rng.uniform();
            }
        }
        self.blurred = blurred;
    }
}

/// The interval of `u` for which `c + u·n` lies within `r` of the segment `a–b` (a capsule:
/// the union of a rectangle and two discs, convex, so the answer is one interval), or an
/// empty interval (lo > hi).
fn band_interval(a: Point, b: Point, r: f64, c: Point, n: Point) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    // Discs at the ends: |c + u n − e|² = r².
    for e in [a, b] {
        let q = c - e;
        let bq = q.dot(&n);
        let disc = bq * bq - (q.norm_squared() - r * r);
        if disc >= 0.0 {
            let s = disc.sqrt();
            lo = lo.min(-bq - s);
            hi = hi.max(-bq + s);
        }
    }
    // The rectangle: along-segment coordinate in [0, L], across in [−r, r] (slab clipping).
    let ab = b - a;
    let len = ab.norm();
    if len > 1e-12 {
        let t = ab / len;
        let m = Point::new(-t.y, t.x);
        let (mut ulo, mut uhi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (axis, min, max) in [(t, 0.0, len), (m, -r, r)] {
            let p0 = (c - a).dot(&axis);
            let dp = n.dot(&axis);
            if dp.abs() < 1e-12 {
                if p0 < min || p0 > max {
                    ulo = f64::INFINITY;
                }
            } else {
                let (u1, u2) = ((min - p0) / dp, (max - p0) / dp);
                ulo = ulo.max(u1.min(u2));
                uhi = uhi.min(u1.max(u2));
            }
        }
        if ulo <= uhi {
            lo = lo.min(ulo);
            hi = hi.max(uhi);
        }
    }
    (lo - 1e-9, hi + 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;
    use acsm_core::detector::{DetectorConfig, detect};

    /// A fork's cross-section: two round-floored branches, a third of the width each, the
    /// ridge between them at the road's level.
    #[test]
    fn a_branched_section_is_two_branches_and_a_ridge() {
        let (hw, depth) = (9.0, 4.0);
        let at = |d: f64| Section::Branched.depth_at(d, hw, depth, 0.3);
        assert_eq!(at(0.0), 0.0);
        assert_eq!(at(2.9), 0.0);
        assert!((at(6.0) - depth).abs() < 1e-12);
        assert!(at(4.0) > 0.0 && at(4.0) < depth && (at(4.0) - at(8.0)).abs() < 1e-12);
        assert_eq!(at(9.0), 0.0);
        assert_eq!(at(20.0), 0.0);
    }

    /// The analytic band interval agrees with brute force along the line.
    #[test]
    fn band_interval_matches_sampling() {
        let mut rng = Rng::new(9);
        for _ in 0..500 {
            let p = |rng: &mut Rng| {
                Point::new(100.0 * rng.uniform() - 50.0, 100.0 * rng.uniform() - 50.0)
            };
            let (a, b, c) = (p(&mut rng), p(&mut rng), p(&mut rng));
            let ang = 6.3 * rng.uniform();
            let n = Point::new(ang.cos(), ang.sin());
            let r = 1.0 + 5.0 * rng.uniform();
            let (lo, hi) = band_interval(a, b, r, c, n);
            let seg = crate::crack::Segment {
                a,
                b,
                width_mm: 2.0 * r,
                depth_mm: 1.0,
                start_mm: 0.0,
            };
            for k in 0..2000 {
                let u = -200.0 + 0.2 * k as f64;
                let inside = seg.closest(c + n * u).1 <= r;
                assert!(
                    !inside || (lo <= u && u <= hi),
                    "u {u} inside but outside [{lo}, {hi}]"
                );
                if u < lo - 0.3 || u > hi + 0.3 {
                    assert!(!inside);
                }
            }
        }
    }
    use acsm_core::geometry::Point;

    /// The detector finds the true crack in emulated profiles, at any heading and offset.
    #[test]
    fn detector_finds_the_true_crack_in_emulated_profiles() {
        let crack = Crack::from_vertices(
            &[
                Point::new(-500.0, 20.0),
                Point::new(1500.0, 20.0 + 2000.0 * 0.3f64.tan()),
            ],
            6.0,
            8.0,
        );
        let mut lss = LssEmulator::new(ScanConfig::default(), 4);
        let mut prof = vec![0f32; 512];
        let mut worst: f64 = 0.0;
        for k in 0..400 {
            let x = k as f64 * 2.5;
            let heading = 0.3 + ((k % 7) as f64 - 3.0) * 0.05;
            // The tool beside the crack by up to ±25 mm.
            let side = ((k % 11) as f64 - 5.0) * 5.0;
            let on = Point::new(x, 20.0 + (x + 500.0) * 0.3f64.tan());
            let tool = Pose::new(
                on.x - side * heading.sin(),
                on.y + side * heading.cos(),
                heading,
            );
            lss.scan(&crack, &tool, &mut prof);
            // True offset: where the scan line crosses the centreline, along n̂.
            let c = lss.scan_centre(&tool);
            let n = tool.normal();
            let dir = Point::new(0.3f64.cos(), 0.3f64.sin());
            let on = Point::new(-500.0, 20.0);
            let truth =
                acsm_core::geometry::line_crosses_segment(c, n, on - dir * 1e4, on + dir * 1e4)
                    .expect("the scan line crosses the crack's line");
            let d = detect(&DetectorConfig::default(), &prof, lss.cfg.spacing_mm()).unwrap();
            let got = d
                .crack()
                .unwrap_or_else(|| panic!("scan {k}: no crack, truth {truth}"));
            // The crack is crossed obliquely: its width along the scan line grows by 1/cos.
            worst = worst.max((got.offset_mm - truth).abs());
        }
        assert!(worst < 0.5, "worst offset error {worst} mm");
    }

    /// A bowed line reads the same road `bow_mm` higher at either end than at its middle,
    /// quadratic in between, and nothing else changes: the same draws, the same noise.
    #[test]
    fn a_bowed_line_adds_a_parabola_and_nothing_else() {
        let crack =
            Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 6.0, 5.0);
        let scan = |bow_mm: f64| {
            let cfg = ScanConfig {
                bow_mm,
                ..ScanConfig::default()
            };
            let mut lss = LssEmulator::new(cfg, 23);
            let mut prof = vec![0f32; cfg.points];
            lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut prof);
            prof
        };
        let (straight, bowed) = (scan(0.0), scan(-1.5));
        let n = straight.len();
        let mut compared = 0;
        for (i, (a, b)) in straight.iter().zip(&bowed).enumerate() {
            assert_eq!(a.is_nan(), b.is_nan(), "point {i}");
            if a.is_nan() {
                continue;
            }
            let u = (2 * i) as f64 / (n - 1) as f64 - 1.0;
            let bow = (b - a) as f64;
            assert!((bow - -1.5 * u * u).abs() < 1e-3, "point {i}: {bow}");
            compared += 1;
        }
        assert!(compared > n / 2);
    }

    #[test]
    fn gaps_are_invisible() {
        let crack = Crack::from_rows(&[
            (Point::new(0.0, 0.0), 0.0, 10.0),
            (Point::new(1000.0, 0.0), 6.0, 10.0),
        ]);
        let mut lss = LssEmulator::new(ScanConfig::default(), 5);
        let mut prof = vec![0f32; 512];
        lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut prof);
        let d = detect(&DetectorConfig::default(), &prof, lss.cfg.spacing_mm()).unwrap();
        assert!(d.crack().is_none(), "{d:?}");
    }

    #[test]
    fn the_laser_sees_paint_raised_and_a_stain_or_a_shadow_not_at_all() {
        use crate::world::{Mark, MarkKind};
        let crack =
            Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 6.0, 10.0);
        let band = |kind, y0: f64, y1: f64| {
            let mut m = Mark::new(kind, vec![Point::new(50.0, y0), Point::new(150.0, y0)]);
            if kind.is_area() {
                m.points = vec![
                    Point::new(50.0, y0),
                    Point::new(150.0, y0),
                    Point::new(150.0, y1),
                    Point::new(50.0, y1),
                ];
            } else {
                m.width_mm = y1 - y0;
                m.points = vec![
                    Point::new(50.0, 0.5 * (y0 + y1)),
                    Point::new(150.0, 0.5 * (y0 + y1)),
                ];
            }
            m
        };
        let cfg = ScanConfig {
            lookahead_mm: 0.0,
            dropout: 0.0,
            ..ScanConfig::default()
        };
        let scan = |marks: Vec<Mark>| {
            let mut lss = LssEmulator::new(cfg.clone(), 9).with_marks(marks);
            let mut prof = vec![0f32; 512];
            lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut prof);
            (prof, lss.cfg.spacing_mm(), lss.cfg.fov_mm)
        };
        let (bare, spacing, fov) = scan(Vec::new());
        // A stain and a shadow over the whole field of view: not a height.
        for kind in [MarkKind::Stain, MarkKind::Shadow, MarkKind::Tyre] {
            let (seen, _, _) = scan(vec![band(kind, 15.0, 35.0)]);
            assert_eq!(seen, bare, "{kind:?}");
        }
        // Paint from y = 15 to 35 mm: 2.5 mm proud of the road there, nowhere else.
        let (painted, _, _) = scan(vec![band(MarkKind::Paint, 15.0, 35.0)]);
        let y = |i: usize| -fov / 2.0 + i as f64 * spacing;
        let (mut inside, mut n_in, mut outside) = (0.0, 0, 0.0f64);
        for i in 0..512 {
            let dz = (painted[i] - bare[i]) as f64;
            // The tool looks along +x: the scan line's +u is +y.
            if y(i) > 17.0 && y(i) < 33.0 {
                inside += dz;
                n_in += 1;
            } else if y(i) < 13.0 || y(i) > 37.0 {
                outside = outside.max(dz.abs());
            }
        }
        assert!(
            n_in > 50 && (inside / n_in as f64 - 2.5).abs() < 0.4,
            "{}",
            inside / n_in as f64
        );
        assert_eq!(outside, 0.0);
        // The crack is still read where it is.
        let d = detect(&DetectorConfig::default(), &painted, spacing).unwrap();
        assert!(d.crack().is_some_and(|c| c.offset_mm.abs() < 1.5), "{d:?}");
    }

    /// An overband raises a sealed crack's smooth band by its height, raises the road beside
    /// the crack to no less than its top inside the band, and leaves everything beyond the
    /// band as the flush seal has it — the same texture, the same noise.
    #[test]
    fn an_overband_raises_the_band_by_its_height_and_nothing_beyond_it() {
        let crack =
            Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 6.0, 5.0);
        let (band, height) = (40.0, 2.0);
        let scan = |overband_mm: f64, overband_height_mm: f64| {
            let cfg = ScanConfig {
                sealed: true,
                overband_mm,
                overband_height_mm,
                lookahead_mm: 0.0,
                dropout: 0.0,
                ..ScanConfig::default()
            };
            let mut lss = LssEmulator::new(cfg, 31);
            let mut prof = vec![0f32; cfg.points];
            lss.scan(&crack, &Pose::new(100.0, 0.0, 0.0), &mut prof);
            (prof, cfg.spacing_mm(), cfg.fov_mm)
        };
        let (flush, spacing, fov) = scan(0.0, 0.0);
        let (raised, _, _) = scan(band, height);
        let y = |i: usize| -fov / 2.0 + i as f64 * spacing;
        let (mut over_crack, mut beside, mut beyond) = (0, 0, 0);
        for i in 0..flush.len() {
            let (a, b) = (flush[i] as f64, raised[i] as f64);
            let d = y(i).abs();
            if d < 2.5 {
                // Over the crack: the flush seal's smooth top, `height` higher.
                assert!((b - a - height).abs() < 1e-4, "point {i}: {a} -> {b}");
                over_crack += 1;
            } else if d > 3.5 && d < band / 2.0 - FEATHER_MM {
                // Beside it, inside the band: the voids filled to the top, stones above it.
                assert!(b >= a - 1e-4 && b >= height - 0.5, "point {i}: {a} -> {b}");
                beside += 1;
            } else if d > band / 2.0 + 0.5 {
                assert_eq!(a, b, "point {i}");
                beyond += 1;
            }
        }
        assert!(
            over_crack > 20 && beside > 150 && beyond > 200,
            "{over_crack} {beside} {beyond}"
        );
    }
}
