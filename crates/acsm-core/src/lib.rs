//! # acsm-core — the control core of the ACSM Robot Positioning System
//!
//! Everything the crack-following controller computes each cycle, with no I/O, no
//! allocation and no std (Kahrl & Ravani 1992, "On-line control of an industrial robot for
//! crack sealing using proximity sensing"; section numbers (§) refer to that report):
//!
//! * [`filter`] — Chebyshev/Butterworth low-pass design and second-order sections (§3.3.2);
//! * [`detector`] — the crack-profile gradient detector of the LSS (§3.2);
//! * [`law`] — the task-frame hybrid laws: the report's listings (App. C, D), geometric
//!   orientation (§4.7.5), Mode 3 path orientation (§4.3.3), force sensing (App. B), and our
//!   path-memory tracker;
//! * [`kinematics`] — the GMF A-510 SCARA and the linear-slide redundancy solver (App. E, F);
//! * [`supervisor`] — the integrated program of App. G: Modes 1–3, search, centring, the
//!   max-offset rule and ICU signalling (§4.8), over the ICU's [`path`];
//! * [`pipeline`] — the LSS PC's program: detector, saturation and filter (§3.3, Fig 3.4);
//! * [`cycle`] — one whole control cycle, profile to joint angles, and the record format of
//!   the fixtures a target board replays (issue #15);
//! * [`bezier`] — the path planner's cubic Bézier segments and the tangent as a function of
//!   x, exact and by the chord rule of eq 4-16 (§4.3.3);
//! * [`angle`] and [`geometry`] — wrapping and the task frame;
//! * [`config`] — the typed error of every configuration check.
//!
//! The `serde` feature derives `Serialize`/`Deserialize` on the configurations that an
//! application loads as they are ([`detector::DetectorConfig`]).
#![cfg_attr(not(any(test, feature = "std")), no_std)]

pub mod angle;
pub mod bezier;
pub mod config;
pub mod cycle;
pub mod detector;
pub mod filter;
pub mod geometry;
pub mod kinematics;
pub mod law;
pub mod path;
pub mod pipeline;
pub mod supervisor;
