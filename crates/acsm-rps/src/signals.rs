//! The supervisor's signals on the wire (App. G `point_send`; SPEC §1.7), and the controller's
//! own error codes, sent the way KAREL's are (`handl_err`). Every driver — the follow
//! program, the simulator's ICU link, the logs — maps through here.

use acsm_core::supervisor::SignalKind;
use acsm_karel::icu::StatusKind;

/// ICU error code: the LSS fell silent (a KAREL-style code, App. G `handl_err`).
pub const LSS_SILENT: u16 = 1001;
/// ICU error code: the robot refused a target (out of range).
pub const OUT_OF_RANGE: u16 = 1002;
/// ICU error code: a port closed under the controller.
pub const PORT_CLOSED: u16 = 1003;
/// ICU error code: bytes came from the LSS, but none that could be matched to its request
/// within the silence budget (noise, or late replies).
pub const LSS_NOISY: u16 = 1004;
/// ICU error code: the controller itself failed (a panic caught at the cycle's boundary);
/// the robot was held.
pub const INTERNAL_FAULT: u16 = 1005;
/// ICU status code: a path download refused, not acknowledged — its point at (x, y) is
/// outside the controller's workspace, or goes back along the slide (App. F).
pub const PATH_OUT_OF_REACH: u16 = 1006;

/// The status frame's data type for a supervisor signal.
pub fn status_kind(k: SignalKind) -> StatusKind {
    match k {
        SignalKind::BeginSearch => StatusKind::BeginSearch,
        SignalKind::BeginCentre => StatusKind::BeginCenter,
        SignalKind::NoCrack => StatusKind::NoCrack,
        SignalKind::CrackPosition => StatusKind::CrackPosition,
        SignalKind::EndCrack => StatusKind::EndCrack,
    }
}
