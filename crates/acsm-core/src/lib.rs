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
//! * [`angle`] and [`geometry`] — wrapping and the task frame.
#![cfg_attr(not(any(test, feature = "std")), no_std)]

pub mod angle;
pub mod detector;
pub mod filter;
pub mod geometry;
pub mod kinematics;
pub mod law;
