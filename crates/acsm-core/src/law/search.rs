//! The search for a lost crack (App. G `search`, §4.8.7), sans-IO.
//!
//! App. G: with the tangential speed zero, step 10 mm at right angles to the crack direction
//! up to 10 times, reading the LSS after each step; if the crack is found, centre on it;
//! otherwise return to the start and do the same on the other side; if it is still not
//! found, signal `no_crack`. The listing writes `x + 10·cos r, y − 10·cos r` — cos twice; the
//! intent is the normal (±n̂), which is what this does. The first side is the side the crack
//! was last seen on (the sign of the saturated error, §3.3.3). The distance is bounded by
//! `max_steps`, and a point the controller refuses (out of range) ends that side early, so
//! the search never leaves the workspace.

use crate::geometry::Pose;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchConfig {
    pub step_mm: f64,
    pub max_steps: u32,
}

impl Default for SearchConfig {
    /// App. G: 10 mm, 10 steps each side.
    fn default() -> Self {
        Self {
            step_mm: 10.0,
            max_steps: 10,
        }
    }
}

/// What the search asks for next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SearchStep {
    /// Move here (heading unchanged), then call [`Search::step`] with the reading there.
    Move(Pose),
    /// The crack is in view: `offset_mm` along the scan line of the tool at `at`.
    Found { at: Pose, offset_mm: f64 },
    /// Both sides searched: `no_crack` (App. G).
    NotFound,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    cfg: SearchConfig,
    origin: Pose,
    side: f64,
    /// Steps taken on the current side.
    k: u32,
    second_side: bool,
}

impl Search {
    /// Starts at `origin` (where the crack was lost), first toward `first_side` (+1 = left,
    /// along n̂; −1 = right).
    pub fn new(cfg: SearchConfig, origin: Pose, first_side: f64) -> Self {
        Self {
            cfg,
            origin,
            side: if first_side < 0.0 { -1.0 } else { 1.0 },
            k: 0,
            second_side: false,
        }
    }

    /// Steps taken so far on this side, and whether this is the second side.
    pub fn progress(&self) -> (u32, bool) {
        (self.k, self.second_side)
    }

    /// The reading at the pose reached (`None` = no crack) → the next step.
    pub fn step(&mut self, at: &Pose, offset_mm: Option<f64>) -> SearchStep {
        if let Some(o) = offset_mm {
            return SearchStep::Found {
                at: *at,
                offset_mm: o,
            };
        }
        if self.k >= self.cfg.max_steps {
            return self.turn_back();
        }
        self.k += 1;
        SearchStep::Move(self.point(self.k))
    }

    /// The controller refused the last point (out of range): search the other side.
    pub fn refused(&mut self) -> SearchStep {
        self.turn_back()
    }

    fn turn_back(&mut self) -> SearchStep {
        if self.second_side {
            return SearchStep::NotFound;
        }
        self.second_side = true;
        self.side = -self.side;
        self.k = 1;
        // "move to point1" first (the start), then on: one move to the first point on the
        // other side passes through the start.
        SearchStep::Move(self.point(1))
    }

    fn point(&self, k: u32) -> Pose {
        let p = self.origin.at(0.0, self.side * self.cfg.step_mm * k as f64);
        Pose::new(p.x, p.y, self.origin.heading_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_out_on_the_first_side_then_the_other_then_gives_up() {
        let mut s = Search::new(SearchConfig::default(), Pose::new(100.0, 0.0, 0.0), -1.0);
        let here = Pose::new(100.0, 0.0, 0.0);
        let mut ys = Vec::new();
        loop {
            match s.step(&here, None) {
                SearchStep::Move(p) => {
                    assert_eq!((p.x_mm, p.heading_rad), (100.0, 0.0));
                    ys.push(p.y_mm.round() as i32);
                }
                SearchStep::NotFound => break,
                SearchStep::Found { .. } => unreachable!(),
            }
        }
        // Right first (−n̂ = −y at heading 0): −10 … −100, then left +10 … +100.
        let want: Vec<i32> = (1..=10)
            .map(|k| -10 * k)
            .chain((1..=10).map(|k| 10 * k))
            .collect();
        assert_eq!(ys, want);
    }

    #[test]
    fn stops_when_the_crack_is_in_view_and_turns_back_when_refused() {
        let mut s = Search::new(SearchConfig::default(), Pose::new(0.0, 0.0, 0.0), 1.0);
        let here = Pose::new(0.0, 0.0, 0.0);
        assert!(matches!(s.step(&here, None), SearchStep::Move(p) if (p.y_mm - 10.0).abs() < 1e-9));
        // Out of range: the other side at once.
        assert!(matches!(s.refused(), SearchStep::Move(p) if (p.y_mm + 10.0).abs() < 1e-9));
        let at = Pose::new(0.0, -20.0, 0.0);
        assert_eq!(
            s.step(&at, Some(4.0)),
            SearchStep::Found { at, offset_mm: 4.0 }
        );
        // Refused on the second side too: no crack.
        assert_eq!(s.refused(), SearchStep::NotFound);
    }
}
