//! Task-frame hybrid laws (§4.1–4.3, §4.7, App. B–D).
//!
//! Each law turns a sensed offset (and the pose it was sensed at) into the next
//! point-to-point target: a tangential feed-forward step, a normal correction toward the
//! crack, and a new heading aligned with the estimated crack direction. Sign convention:
//! see [`crate::geometry`]. All state is fixed-size; nothing allocates.

pub mod force;
pub mod line_fit;
pub mod pid;
pub mod report;
pub mod search;
pub mod tracker;

pub use force::{ForceGains, ForceLaw};
pub use line_fit::fit_direction;
pub use pid::{Pid, PidGains};
pub use report::{Orientation, ReportGains, ReportLaw};
pub use search::{Search, SearchConfig, SearchStep};
pub use tracker::{PathTracker, TrackState, TrackerConfig, TrackerStep};
