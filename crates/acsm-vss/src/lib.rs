//! # acsm-vss — the Vision Sensing System's crack detectors
//!
//! The VSS (§4.3.3; SPEC §1.9, after Kirschke & Velinsky 1992) looks at the lane through a
//! line-scan camera: each scan line is 1/16 in deep and 12 ft wide, and the scans are
//! buffered into 2 × 2 in tiles of 32 × 32 pixels. A detector says, for every tile, whether
//! a crack runs through it and in which of the 22.5° directions — the *direction number* the
//! path planner reads (§4.3.3, Fig 4.8). Two detectors share that output:
//!
//! * [`histogram`] — the report's: a grey-level histogram and a statistical moment per
//!   tile, then a 5 × 5 comparison grid per tile and direction (the centre and the "D" tiles
//!   along the direction must all exceed every flanking "C" tile);
//! * [`bar`] — a modern baseline for comparison: an oriented bar filter (Hessian
//!   orientation, a dark centre below *both* flanks, hysteresis), counted per tile.
//!
//! Frames: an [`Image`] is `lines` scan lines of `width` pixels; line *l* lies at x = *l* ·
//! pixel along the lane (the vehicle's travel), pixel *p* at y = *p* · pixel across it.
//! Tile (*i*, *j*) covers lines 32*i*‥32*i* + 31 and pixels 32*j*‥32*j* + 31; direction
//! number *n* is the heading *n* · 22.5° from +x towards +y, modulo 180° (a crack has no
//! sense of travel), so 0‥7.
//!
//! `no_std` with `alloc`: the detectors run on the supervisory computer or a camera's
//! processor, not in the 33 Hz control cycle, so they may allocate their tile buffers.

#![no_std]

extern crate alloc;

pub mod bar;
pub mod histogram;

use alloc::vec;
use alloc::vec::Vec;

/// Pixels on a tile's side (§4.3.3).
pub const TILE_PX: usize = 32;
/// Direction numbers modulo 180°: 8 of 22.5°.
pub const DIRECTIONS: u8 = 8;
/// The direction quantum (deg).
pub const DIRECTION_STEP_DEG: f32 = 22.5;

/// A grey image as the line-scan camera builds it: `lines` rows of `width` pixels.
#[derive(Clone, Copy, Debug)]
pub struct Image<'a> {
    pixels: &'a [u8],
    width: usize,
    lines: usize,
}

/// An image whose buffer does not match its size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageSizeError {
    pub len: usize,
    pub width: usize,
    pub lines: usize,
}

impl core::fmt::Display for ImageSizeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "an image of {} lines × {} pixels needs {} bytes, not {}",
            self.lines,
            self.width,
            self.lines.saturating_mul(self.width),
            self.len
        )
    }
}

impl<'a> Image<'a> {
    pub fn new(pixels: &'a [u8], width: usize, lines: usize) -> Result<Self, ImageSizeError> {
        if width.checked_mul(lines) != Some(pixels.len()) {
            return Err(ImageSizeError {
                len: pixels.len(),
                width,
                lines,
            });
        }
        Ok(Self {
            pixels,
            width,
            lines,
        })
    }
    pub fn width(&self) -> usize {
        self.width
    }
    pub fn lines(&self) -> usize {
        self.lines
    }
    pub fn line(&self, l: usize) -> &'a [u8] {
        &self.pixels[l * self.width..(l + 1) * self.width]
    }
    /// Whole tiles along (lines) and across (pixels).
    pub fn tiles(&self) -> (usize, usize) {
        (self.lines / TILE_PX, self.width / TILE_PX)
    }
}

/// A detector's answer: a direction number per tile, or `None`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TileDirections {
    /// Tiles along the lane (x).
    pub along: usize,
    /// Tiles across it (y).
    pub across: usize,
    /// Row-major across: index `j * along + i` for tile `(i, j)`, as the ICU's tile map.
    pub cells: Vec<Option<u8>>,
}

impl TileDirections {
    pub fn empty(along: usize, across: usize) -> Self {
        Self {
            along,
            across,
            cells: vec![None; along * across],
        }
    }
    pub fn get(&self, i: usize, j: usize) -> Option<u8> {
        self.cells[j * self.along + i]
    }
    pub fn set(&mut self, i: usize, j: usize, d: Option<u8>) {
        self.cells[j * self.along + i] = d;
    }
    pub fn count(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }
}

/// The direction number nearest a heading (rad), modulo 180°.
pub fn direction_number(heading_rad: f32) -> u8 {
    let deg = heading_rad.to_degrees();
    let n = libm::roundf(deg / DIRECTION_STEP_DEG) as i32;
    n.rem_euclid(DIRECTIONS as i32) as u8
}

/// The number of 22.5° steps between two direction numbers, modulo 180° (0‥4).
pub fn direction_steps(a: u8, b: u8) -> u8 {
    let d = (a as i32 - b as i32).rem_euclid(DIRECTIONS as i32) as u8;
    d.min(DIRECTIONS - d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headings_round_to_direction_numbers_modulo_180_degrees() {
        for (deg, n) in [
            (0.0f32, 0u8),
            (22.5, 1),
            (90.0, 4),
            (170.0, 0),
            (180.0, 0),
            (-22.5, 7),
            (202.5, 1),
            (-90.0, 4),
        ] {
            assert_eq!(direction_number(deg.to_radians()), n, "{deg}");
        }
        assert_eq!(direction_steps(0, 7), 1);
        assert_eq!(direction_steps(1, 5), 4);
        assert_eq!(direction_steps(6, 2), 4);
    }

    #[test]
    fn an_image_must_match_its_buffer() {
        let px = [0u8; 12];
        assert!(Image::new(&px, 4, 3).is_ok());
        let e = Image::new(&px, 5, 3).unwrap_err();
        assert_eq!(
            alloc::format!("{e}"),
            "an image of 3 lines × 5 pixels needs 15 bytes, not 12"
        );
        assert!(Image::new(&px, usize::MAX, 2).is_err());
    }
}
