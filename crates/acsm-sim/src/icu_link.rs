//! The ICU end in simulated time (§4.8.4, App. G): it plans from the emulated VSS, sends
//! paths down the 4800 baud line — a path of N points takes 3 + 14 N bytes — and answers
//! status frames (10 bytes each) after their byte time. [`path_for`] is the other ICU of the
//! tests and the rig: a crack's own vertices as one download.

use crate::config::SimConfig;
use acsm_core::geometry::Pose;
use acsm_core::path::Waypoint;
use acsm_core::supervisor::Signal;
use acsm_icu::end::{Icu, IcuAction};
use acsm_icu::planner::{PlanError, plan};
use acsm_icu::tiles::TileMap;
use acsm_karel::icu::{MAX_POINTS, PathPoint, StatusKind};
use acsm_lss::Crack;
use std::collections::VecDeque;

/// Bytes of one status frame (five 16-bit words).
const STATUS_FRAME_BYTES: f64 = 10.0;

pub struct IcuSim {
    pub icu: Icu,
    /// Paths on their way down, with the time their last byte arrives.
    to_rps: VecDeque<(f64, Vec<Waypoint>)>,
    /// Status frames on their way up, with the time they arrive.
    to_icu: VecDeque<(f64, StatusKind, Pose)>,
    byte_s: f64,
    compute_s: f64,
    /// The ICU ended the job for this crack: with which status.
    pub finished: Option<StatusKind>,
}

impl IcuSim {
    /// The ICU as it is when the crack reaches the robot: the VSS has seen it (`tiles`), the
    /// planner has made the path.
    pub fn plan(tiles: &TileMap, cfg: &SimConfig) -> Result<Self, PlanError> {
        let plan = plan(tiles, &cfg.planner)?;
        Ok(Self {
            icu: Icu::new(plan, &cfg.planner),
            to_rps: VecDeque::new(),
            to_icu: VecDeque::new(),
            byte_s: cfg.timing.bits_per_byte / cfg.icu.baud,
            compute_s: cfg.icu.compute_s,
            finished: None,
        })
    }

    /// The RPS sent a status frame at `now`.
    pub fn receive(&mut self, now: f64, sig: Signal) {
        let at = now + STATUS_FRAME_BYTES * self.byte_s;
        let kind = acsm_rps::signals::status_kind(sig.kind);
        self.to_icu.push_back((at, kind, sig.at));
    }

    /// The ICU answers every frame that has arrived by `now`.
    pub fn answer(&mut self, now: f64) {
        while self.to_icu.front().is_some_and(|m| m.0 <= now) {
            let (_, kind, at) = self.to_icu.pop_front().expect("checked");
            match self.icu.on_status(kind, &at) {
                IcuAction::SendPath(p) => self.send(now, p),
                IcuAction::Finish(k) => self.finished = Some(k),
                IcuAction::None => {}
            }
        }
    }

    /// The next path whose last byte has arrived by `now`.
    pub fn delivered(&mut self, now: f64) -> Option<Vec<Waypoint>> {
        if self.to_rps.front().is_some_and(|m| m.0 <= now) {
            self.to_rps.pop_front().map(|m| m.1)
        } else {
            None
        }
    }

    /// Queues a path: computed, then its bytes after any path still on the line. The path
    /// as the link carries it ([`Waypoint::wire_fields`]).
    fn send(&mut self, now: f64, path: Vec<Waypoint>) {
        let wire: Vec<Waypoint> = path
            .iter()
            .map(|w| {
                let (x, y, phi) = w.wire_fields();
                Waypoint::from_wire(x, y, phi)
            })
            .collect();
        let bytes = 3 + 14 * wire.len();
        let last = self.to_rps.back().map_or(now, |m| m.0);
        let at = last.max(now) + self.compute_s + bytes as f64 * self.byte_s;
        self.to_rps.push_back((at, wire));
    }
}

/// The crack as a path download: its start, then points along it every `crack/98` of its
/// length, with the direction of the crack at each.
pub fn path_for(crack: &Crack) -> Vec<PathPoint> {
    let n = MAX_POINTS.min(crack.segments.len() + 1).max(2);
    (0..n)
        .map(|k| {
            let (p, h) = crack.at(crack.length_mm() * k as f64 / (n - 1) as f64);
            PathPoint {
                x_mm: p.x.round() as i32,
                y_mm: p.y.round() as i32,
                phi_deg: h.to_degrees().round() as i32,
            }
        })
        .collect()
}
