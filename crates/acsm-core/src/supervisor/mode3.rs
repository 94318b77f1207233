//! Mode 3's memory (§4.8.6): the crack's lateral deviation from the ICU path where the
//! scan line crossed it, interpolated at the target's arc and carried over to a new path.

use super::*;

/// The most a Mode 3 heading leans off the path's direction ([`Supervisor::lean_at`]).
const LEAN_MAX_RAD: f64 = core::f64::consts::FRAC_PI_4;

impl Supervisor {
    /// The heading a target of Modes 1 and 3 at world x takes: the path's direction
    /// averaged over `preturn_mm` either side, so that the wrist's turn at a corner of the
    /// VSS path begins before it (§4.8.6's orientation from the VSS, pre-turned).
    pub(super) fn heading_at_x(&self, x: f64) -> f64 {
        self.path.mean_direction_over_x(x, self.cfg.preturn_mm)
    }

    pub(super) fn remember(&mut self, arc_mm: f64, lateral_mm: f64, world: Point) {
        if self.memory_len > 0 && arc_mm <= self.memory[self.memory_len - 1].arc_mm as f64 + 1.0 {
            // Not ahead of the newest: replace it (the scan line moved back or stood still).
            self.memory_len -= 1;
        }
        if self.memory_len == MEMORY {
            self.memory.copy_within(1.., 0);
            self.memory_len -= 1;
        }
        self.memory[self.memory_len] = Deviation {
            arc_mm: arc_mm as f32,
            lateral_mm: lateral_mm as f32,
            world: [world.x as f32, world.y as f32],
        };
        self.memory_len += 1;
    }

    /// A new path in Mode 3: re-express the remembered crack points against it.
    pub(super) fn relocate_memory(&mut self) {
        let n = self.memory_len;
        self.memory_len = 0;
        for k in 0..n {
            let d = self.memory[k];
            let w = Point::new(d.world[0] as f64, d.world[1] as f64);
            let at = self.path.locate(w);
            self.remember(at.arc_mm, at.lateral_mm, w);
        }
    }

    /// How far a Mode 3 target's heading leans off the path's direction (rad): the trend of
    /// the crack's remembered deviation from the path over the last `trend_span_mm` of arc
    /// before `arc` (where the deviation is `deviation`), as an angle, at most 45° either way.
    /// The VOC's error moves the path partly along the crack and drifts it (§4.3.3), so
    /// where the crack turns the path turns elsewhere, and the path's direction there is
    /// wrong by the angle the crack diverges from it — which the LSS measured.
    pub(super) fn lean_at(&self, arc: f64, deviation: f64) -> f64 {
        let span = self.cfg.trend_span_mm;
        if !(span > 0.0) {
            return 0.0;
        }
        let slope = (deviation - self.deviation_at(arc - span)) / span;
        libm::atan(slope).clamp(-LEAN_MAX_RAD, LEAN_MAX_RAD)
    }

    /// The deviation at `arc`, interpolated between remembered crossings (the nearest one
    /// outside them; zero before any).
    pub(super) fn deviation_at(&self, arc: f64) -> f64 {
        let m = &self.memory[..self.memory_len];
        let Some(last) = m.last() else { return 0.0 };
        if arc >= last.arc_mm as f64 {
            return last.lateral_mm as f64;
        }
        if arc <= m[0].arc_mm as f64 {
            return m[0].lateral_mm as f64;
        }
        let k = m.partition_point(|d| (d.arc_mm as f64) < arc);
        let (a, b) = (m[k - 1], m[k]);
        let f = (arc - a.arc_mm as f64) / ((b.arc_mm - a.arc_mm) as f64).max(1e-6);
        a.lateral_mm as f64 + f * (b.lateral_mm - a.lateral_mm) as f64
    }
}
