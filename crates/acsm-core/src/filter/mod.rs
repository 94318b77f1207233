//! Low-pass filtering of the LSS offset (§3.3.2, §4.7.4).
//!
//! The report runs every crack offset through a second-order Chebyshev type I low-pass
//! (4 Hz cutoff at the 33 Hz profile rate) before it reaches the robot, and notes that
//! field tests "may reveal the need to use a higher order filter" (§4.7.4). So the design
//! is general: [`design`] turns a [`LowpassSpec`] into second-order sections laid out
//! exactly as `scipy.signal.cheby1(..., output='sos')`, and [`Sos`] runs them sample by
//! sample with a separate [`SosState`] (coefficients apart from state: one design, many
//! channels).

mod complex;
pub mod design;
pub mod sos;

pub use design::{DesignError, FilterKind, LowpassSpec, design};
pub use sos::{Biquad, MAX_SECTIONS, Sos, SosState};
