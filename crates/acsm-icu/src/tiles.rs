//! The VSS's output as the ICU receives it (§4.3.3, Fig 4.8): a grid of 2 × 2 in tiles, each
//! crack tile with a direction number in 22.5° steps, placed in the robot's frame by the VOC.

use acsm_core::geometry::Point;

/// One crack tile: its direction number (0‥15 of `direction_step_deg`, modulo 180°, so
/// 0‥7 for 22.5°), or `None` for a tile the planner filled in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub direction: Option<u8>,
}

/// The VSS output in the robot frame: a grid of tiles, and where the VOC puts each centre.
#[derive(Clone, Debug)]
pub struct TileMap {
    pub cols: usize,
    pub rows: usize,
    pub tile_mm: f64,
    pub direction_step_deg: f64,
    /// Where the VOC puts the tiles in the robot frame.
    pub placement: VocPlacement,
    pub cells: Vec<Option<Tile>>,
}

/// How the VOC carries the camera's tile grid into the robot's frame (§4.8.2): the centre
/// of tile (0, 0) as the camera saw it, plus the VOC's error — an offset, and a drift
/// across the lane for every mm along x (wheel slip and resolution).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VocPlacement {
    pub origin: Point,
    pub offset: Point,
    pub drift_per_mm: f64,
}

impl TileMap {
    /// An empty map of `cols` × `rows` tiles.
    pub fn new(
        cols: usize,
        rows: usize,
        tile_mm: f64,
        direction_step_deg: f64,
        placement: VocPlacement,
    ) -> Self {
        Self {
            cols,
            rows,
            tile_mm,
            direction_step_deg,
            placement,
            cells: vec![None; cols * rows],
        }
    }

    pub fn get(&self, col: usize, row: usize) -> Option<Tile> {
        self.cells[row * self.cols + col]
    }

    pub fn set(&mut self, col: usize, row: usize, t: Option<Tile>) {
        self.cells[row * self.cols + col] = t;
    }

    /// Where the VOC reports the centre of tile (col, row), in the robot frame.
    pub fn centre(&self, col: f64, row: f64) -> Point {
        let p = &self.placement;
        let true_centre = p.origin + Point::new(col, row) * self.tile_mm;
        true_centre + p.offset + Point::new(0.0, p.drift_per_mm * (true_centre.x - p.origin.x))
    }

    /// The direction (rad, in (−90°, 90°]) of a direction number.
    pub fn direction_rad(&self, n: u8) -> f64 {
        let a = (n as f64 * self.direction_step_deg).to_radians();
        if a > std::f64::consts::FRAC_PI_2 {
            a - std::f64::consts::PI
        } else {
            a
        }
    }

    pub fn count(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }
}
