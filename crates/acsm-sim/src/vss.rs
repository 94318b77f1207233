//! The Vision Sensing System and the VOC as error sources (§4.3.3, §4.8.2), emulated.
//!
//! The VSS camera sees the road in 2×2 in tiles; a tile holds a crack if its grey-level
//! moment stands out along one of 16 directions of a 5×5 comparison grid (Fig 4.8), so
//! what reaches the path planner is a set of tile centres with directions quantised to
//! 22.5°. This emulation starts at that output: a tile is a crack tile when the crack's
//! centreline crosses it, with the crack's mean direction there rounded to the nearest
//! 22.5° (modulo 180°: a tile has no sense of travel). On top come the errors of §4.8.2:
//!
//! * **tile quantisation**: the crack is somewhere in a 50.8 mm tile, reported at its centre;
//! * **direction quantisation**: 22.5° steps;
//! * **VOC offset and drift**: the tiles are carried 40 ft to the robot by wheel encoders
//!   that slip; the reported positions are off by `voc_offset_mm` plus `voc_drift_mm_per_m`
//!   (across the lane) for every metre along x;
//! * **missed tiles**: each crack tile is lost with `miss_probability`;
//! * **false cracks**: stains, shadows and sealed cracks look like cracks to a camera that
//!   sees only grey shades — `false_cracks` are polylines only the VSS sees, and sealed
//!   stretches of a crack (width 0, SPEC §2.1) are seen unless `sees_sealed` is off;
//! * **speckle**: isolated false tiles with `speckle_probability` per tile.
//!
//! With `source = "image"` (issue #13) the tiles come from pixels instead: the crack (and
//! the false cracks, drawn as filled joints: dark lines with no depth) is laid in a road,
//! the [`crate::camera`] renders the grid's window of it, and the report's histogram
//! detector (`detector = "histogram"`) or the bar-filter baseline (`"bar"`) finds the crack
//! tiles ([`acsm_vss`]); misses and false tiles are then the detector's own, not
//! configured. The VOC's placement is the same in both.

use crate::camera::{self, CameraConfig};
use acsm_core::geometry::Point;
use acsm_icu::tiles::{Tile, TileMap, VocPlacement};
use acsm_lss::Crack;
use acsm_lss::rng::Rng;
use acsm_lss::world::{Mark, MarkKind, Road};
use acsm_vss::{bar::BarConfig, histogram::HistogramConfig};
use serde::{Deserialize, Serialize};

/// Where the tiles come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VssSource {
    /// Emulated at the output: the tiles the centreline crosses, with configured errors.
    #[default]
    Emulated,
    /// Rendered by the camera and found by a detector.
    Image,
}

/// Which detector reads the image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VssDetector {
    /// The report's histogram moments and 5 × 5 comparisons (§4.3.3).
    #[default]
    Histogram,
    /// The oriented bar filter with hysteresis (the modern baseline).
    Bar,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VssConfig {
    /// Tile side (mm): 2 in.
    pub tile_mm: f64,
    /// Where the tile grid starts (mm), relative to the robot's origin: the phase of the
    /// quantisation.
    pub grid_origin_mm: [f64; 2],
    /// Direction quantum (deg): 22.5.
    pub direction_step_deg: f64,
    /// VOC error (mm) in x and y.
    pub voc_offset_mm: [f64; 2],
    /// VOC drift across the lane (mm per metre of x).
    pub voc_drift_mm_per_m: f64,
    pub miss_probability: f64,
    pub speckle_probability: f64,
    /// Sealed stretches (width 0) look like cracks to the camera.
    pub sees_sealed: bool,
    /// Stains, shadows, sealed cracks: polylines `[[x, y], …]` only the VSS sees.
    pub false_cracks: Vec<Vec<[f64; 2]>>,
    /// `emulated` (the default) or `image`.
    pub source: VssSource,
    /// With `source = "image"`: `histogram` (the report's) or `bar`.
    pub detector: VssDetector,
    pub camera: CameraConfig,
    pub histogram: HistogramConfig,
    pub bar: BarConfig,
    /// How the VOC's error arises: configured (`voc_offset_mm`, `voc_drift_mm_per_m`) or
    /// from its wheel encoders over the 40 ft drive.
    pub voc: crate::voc::VocConfig,
}

impl Default for VssConfig {
    fn default() -> Self {
        Self {
            tile_mm: 50.8,
            grid_origin_mm: [-508.0, -609.6],
            direction_step_deg: 22.5,
            voc_offset_mm: [0.0, 0.0],
            voc_drift_mm_per_m: 0.0,
            miss_probability: 0.0,
            speckle_probability: 0.0,
            sees_sealed: true,
            false_cracks: Vec::new(),
            source: VssSource::Emulated,
            detector: VssDetector::Histogram,
            camera: CameraConfig::default(),
            histogram: HistogramConfig::default(),
            bar: BarConfig::default(),
            voc: crate::voc::VocConfig::default(),
        }
    }
}

/// The tile grid over the robot's workspace: 48 × 24 tiles from the grid's origin.
const GRID: (usize, usize) = (48, 24);

/// What the VSS reports for `crack` (and the false cracks of `cfg`), seeded.
pub fn observe(crack: &Crack, cfg: &VssConfig, seed: u64) -> TileMap {
    observe_on_road(crack, &[], cfg, seed)
}

/// As [`observe`], with a road's marks beside the crack: the camera (`source = "image"`)
/// sees them; the emulated output does not (its look-alikes are `false_cracks`).
pub fn observe_on_road(crack: &Crack, marks: &[Mark], cfg: &VssConfig, seed: u64) -> TileMap {
    match cfg.source {
        VssSource::Emulated => observe_output(crack, cfg, seed),
        VssSource::Image => observe_image(crack, marks, cfg, seed),
    }
}

/// Where the VOC puts the grid: the configured error, or its wheels' (`[vss.voc]`).
fn placement(cfg: &VssConfig, seed: u64) -> VocPlacement {
    let origin = Point::new(cfg.grid_origin_mm[0], cfg.grid_origin_mm[1]);
    let (offset, drift_per_mm) = match cfg.voc.model {
        crate::voc::VocModel::Configured => (
            Point::new(cfg.voc_offset_mm[0], cfg.voc_offset_mm[1]),
            cfg.voc_drift_mm_per_m / 1000.0,
        ),
        crate::voc::VocModel::Encoders => {
            let e = cfg.voc.error(seed);
            (e.offset, e.drift_per_mm)
        }
    };
    VocPlacement {
        origin: origin + Point::new(0.5, 0.5) * cfg.tile_mm,
        offset,
        drift_per_mm,
    }
}

fn empty_map(cfg: &VssConfig, seed: u64) -> TileMap {
    TileMap::new(
        GRID.0,
        GRID.1,
        cfg.tile_mm,
        cfg.direction_step_deg,
        placement(cfg, seed),
    )
}

/// The tiles a detector finds in the camera's image of the grid's window of the road.
/// The image's tiles are the grid's (32 pixels of `camera.pixel_mm` each: the config's
/// `tile_mm` should be their 50.8 mm, as `SimConfig::check` insists).
pub fn observe_image(crack: &Crack, marks: &[Mark], cfg: &VssConfig, seed: u64) -> TileMap {
    detect_in(&camera_frame(crack, marks, cfg, seed), cfg, seed)
}

/// The tiles `cfg.detector` finds in the grid's `frame`, placed by the VOC.
fn detect_in(frame: &camera::Frame, cfg: &VssConfig, seed: u64) -> TileMap {
    let found = match cfg.detector {
        VssDetector::Histogram => acsm_vss::histogram::detect(&frame.image(), &cfg.histogram)
            .expect("SimConfig::check validates the detector"),
        VssDetector::Bar => acsm_vss::bar::detect(&frame.image(), &cfg.bar)
            .expect("SimConfig::check validates the detector"),
    };
    let mut map = empty_map(cfg, seed);
    for (cell, d) in map.cells.iter_mut().zip(&found.cells) {
        *cell = d.map(|n| Tile { direction: Some(n) });
    }
    map
}

/// What the VSS sees of a crack, for figures and analysis: the camera's image of the grid,
/// the tiles it reports (from that image with `source = "image"`, rendered once), the same
/// as direction numbers on the image's tiles, and the true crack tiles.
pub struct View {
    pub frame: camera::Frame,
    pub map: TileMap,
    pub found: acsm_vss::TileDirections,
    pub truth: acsm_vss::TileDirections,
}

pub fn view(crack: &Crack, marks: &[Mark], cfg: &VssConfig, seed: u64) -> View {
    let frame = camera_frame(crack, marks, cfg, seed);
    let map = match cfg.source {
        VssSource::Emulated => observe_output(crack, cfg, seed),
        VssSource::Image => detect_in(&frame, cfg, seed),
    };
    let found = acsm_vss::TileDirections {
        along: map.cols,
        across: map.rows,
        cells: map
            .cells
            .iter()
            .map(|c| c.and_then(|t| t.direction))
            .collect(),
    };
    let truth = camera::truth_tiles(&Road::around(crack.clone()), &frame);
    View {
        frame,
        map,
        found,
        truth,
    }
}

/// The camera's image of the tile grid's window: the crack, the road's `marks`, and the
/// false cracks drawn as filled joints, in a lane around it.
pub fn camera_frame(crack: &Crack, marks: &[Mark], cfg: &VssConfig, seed: u64) -> camera::Frame {
    let mut road = Road::around(crack.clone());
    road.marks.extend_from_slice(marks);
    for line in &cfg.false_cracks {
        if line.len() >= 2 {
            road.marks.push(Mark::new(
                MarkKind::Joint,
                line.iter().map(|p| Point::new(p[0], p[1])).collect(),
            ));
        }
    }
    let origin = Point::new(cfg.grid_origin_mm[0], cfg.grid_origin_mm[1]);
    let px = acsm_vss::TILE_PX;
    camera::render_window(&road, &cfg.camera, seed, origin, GRID.0 * px, GRID.1 * px)
}

fn observe_output(crack: &Crack, cfg: &VssConfig, seed: u64) -> TileMap {
    let tile = cfg.tile_mm;
    let origin = Point::new(cfg.grid_origin_mm[0], cfg.grid_origin_mm[1]);
    let (cols, rows) = GRID;
    let mut map = empty_map(cfg, seed);
    // Per tile, the sum of the doubled-angle unit vectors of the crack inside it (a mean
    // direction modulo 180°).
    let mut sums = vec![Point::zeros(); cols * rows];
    let mark = |p: Point, heading: f64, sums: &mut Vec<Point>| {
        let c = ((p.x - origin.x) / tile).floor();
        let r = ((p.y - origin.y) / tile).floor();
        if c >= 0.0 && r >= 0.0 && (c as usize) < cols && (r as usize) < rows {
            let k = r as usize * cols + c as usize;
            sums[k] += Point::new((2.0 * heading).cos(), (2.0 * heading).sin());
        }
    };
    for s in &crack.segments {
        if !s.visible() && !cfg.sees_sealed {
            continue;
        }
        walk(s.a, s.b, |p, h| mark(p, h, &mut sums));
    }
    for line in &cfg.false_cracks {
        for w in line.windows(2) {
            let (a, b) = (Point::new(w[0][0], w[0][1]), Point::new(w[1][0], w[1][1]));
            walk(a, b, |p, h| mark(p, h, &mut sums));
        }
    }
    let mut rng = Rng::new(seed ^ 0x0055_5000);
    let quanta = (180.0 / cfg.direction_step_deg).round().max(1.0) as u32;
    for (k, s) in sums.iter().enumerate() {
        if *s != Point::zeros() {
            if rng.uniform() < cfg.miss_probability {
                continue;
            }
            let deg = (0.5 * s.y.atan2(s.x)).to_degrees().rem_euclid(180.0);
            let n = ((deg / cfg.direction_step_deg).round() as u32) % quanta;
            map.cells[k] = Some(Tile {
                direction: Some(n as u8),
            });
        } else if rng.uniform() < cfg.speckle_probability {
            map.cells[k] = Some(Tile {
                direction: Some((rng.next_u64() % quanta as u64) as u8),
            });
        }
    }
    map
}

/// Points every 2 mm along a segment, with its heading.
fn walk(a: Point, b: Point, mut f: impl FnMut(Point, f64)) {
    let d = b - a;
    let n = (d.norm() / 2.0).ceil().max(1.0) as usize;
    let h = d.y.atan2(d.x);
    for k in 0..=n {
        f(a + d * (k as f64 / n as f64), h);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_crack_marks_one_row_of_tiles_with_direction_zero() {
        let crack =
            Crack::from_vertices(&[Point::new(0.0, 10.0), Point::new(500.0, 10.0)], 6.0, 10.0);
        let m = observe(&crack, &VssConfig::default(), 1);
        let tiles: Vec<(usize, usize, Tile)> = (0..m.rows)
            .flat_map(|r| (0..m.cols).map(move |c| (c, r)))
            .filter_map(|(c, r)| m.get(c, r).map(|t| (c, r, t)))
            .collect();
        // 0..500 mm from a grid starting at −508: columns 10..=19, one row.
        assert_eq!(tiles.len(), 10);
        assert!(
            tiles
                .iter()
                .all(|t| t.1 == tiles[0].1 && t.2.direction == Some(0))
        );
        // The reported centre is within half a tile of the crack: the quantisation error.
        let c = m.centre(tiles[0].0 as f64, tiles[0].1 as f64);
        assert!((c.y - 10.0).abs() <= 25.4 + 1e-9, "{c:?}");
    }

    #[test]
    fn directions_are_quantised_to_22_5_degrees_modulo_180() {
        for (deg, want) in [(30.0, 1u8), (45.0, 2), (-45.0, 6), (80.0, 4), (-10.0, 0)] {
            let a: f64 = f64::to_radians(deg);
            let crack = Crack::from_vertices(
                &[
                    Point::new(0.0, 0.0),
                    Point::new(200.0 * a.cos(), 200.0 * a.sin()),
                ],
                6.0,
                10.0,
            );
            let m = observe(&crack, &VssConfig::default(), 1);
            let dirs: Vec<u8> = m
                .cells
                .iter()
                .flatten()
                .filter_map(|t| t.direction)
                .collect();
            let majority = (0..8u8).max_by_key(|d| dirs.iter().filter(|x| *x == d).count());
            assert_eq!(majority, Some(want), "{deg}°: {dirs:?}");
            assert!((m.direction_rad(want).to_degrees() - deg).abs() <= 11.25 + 1e-9);
        }
    }

    #[test]
    fn the_voc_offset_and_drift_move_every_centre() {
        let cfg = VssConfig {
            voc_offset_mm: [10.0, 76.2],
            voc_drift_mm_per_m: 25.4,
            ..VssConfig::default()
        };
        let crack =
            Crack::from_vertices(&[Point::new(0.0, 0.0), Point::new(1000.0, 0.0)], 6.0, 10.0);
        let m = observe(&crack, &cfg, 1);
        let exact = observe(&crack, &VssConfig::default(), 1);
        assert_eq!(m.count(), exact.count());
        let d0 = m.centre(0.0, 0.0) - exact.centre(0.0, 0.0);
        let d20 = m.centre(20.0, 0.0) - exact.centre(20.0, 0.0);
        assert!((d0 - Point::new(10.0, 76.2)).norm() < 1e-9);
        assert!((d20.y - 76.2 - 25.4 * 20.0 * 50.8 / 1000.0).abs() < 1e-9);
    }

    #[test]
    fn false_cracks_and_sealed_stretches_are_seen_missed_tiles_are_not() {
        let crack = Crack::from_rows(&[
            (Point::new(0.0, 0.0), 6.0, 10.0),
            (Point::new(300.0, 0.0), 0.0, 10.0),
            (Point::new(600.0, 0.0), 6.0, 10.0),
        ]);
        let all = observe(&crack, &VssConfig::default(), 1).count();
        let unsealed = observe(
            &crack,
            &VssConfig {
                sees_sealed: false,
                ..VssConfig::default()
            },
            1,
        )
        .count();
        assert!(unsealed < all && unsealed >= 5, "{unsealed} of {all}");
        let stain = VssConfig {
            false_cracks: vec![vec![[0.0, 300.0], [200.0, 300.0]]],
            ..VssConfig::default()
        };
        // x = 0..200 mm crosses columns 10..=13 of a grid starting at −508 mm.
        assert_eq!(observe(&crack, &stain, 1).count(), all + 4);
        let missing = observe(
            &crack,
            &VssConfig {
                miss_probability: 0.5,
                ..VssConfig::default()
            },
            7,
        )
        .count();
        assert!(missing > 0 && missing < all, "{missing}");
    }
}
