//! The true offset while following (SPEC §2.2): the distance from the tool to the crack's
//! centreline, sampled at every plant step that counts, and how far along the crack the
//! tool got. The in-process loop and the serial rig measure the same way.

/// Running statistics of the true offset.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OffsetStats {
    sum_sq: f64,
    samples: u64,
    max_mm: f64,
    best_arc_mm: f64,
}

impl OffsetStats {
    /// One sample: the distance to the centreline and the arc of the nearest point on it.
    pub fn add(&mut self, distance_mm: f64, arc_mm: f64) {
        self.best_arc_mm = self.best_arc_mm.max(arc_mm);
        self.sum_sq += distance_mm * distance_mm;
        self.samples += 1;
        self.max_mm = self.max_mm.max(distance_mm);
    }

    pub fn rms_mm(&self) -> f64 {
        (self.sum_sq / self.samples.max(1) as f64).sqrt()
    }

    pub fn max_mm(&self) -> f64 {
        self.max_mm
    }

    /// How far along a crack of `length_mm` the tool got while following.
    pub fn followed_mm(&self, length_mm: f64) -> f64 {
        self.best_arc_mm.min(length_mm)
    }

    /// The tool got within `tolerance_mm` of the end of a crack of `length_mm`.
    pub fn reached_end(&self, length_mm: f64, tolerance_mm: f64) -> bool {
        self.best_arc_mm >= length_mm - tolerance_mm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_max_and_progress() {
        let mut s = OffsetStats::default();
        assert_eq!((s.rms_mm(), s.max_mm()), (0.0, 0.0));
        s.add(3.0, 100.0);
        s.add(4.0, 90.0);
        assert!((s.rms_mm() - 12.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(s.max_mm(), 4.0);
        assert_eq!(s.followed_mm(95.0), 95.0);
        assert_eq!(s.followed_mm(1000.0), 100.0);
        assert!(s.reached_end(110.0, 10.0) && !s.reached_end(111.0, 10.0));
    }
}
