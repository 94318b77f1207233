//! How a simulated run ended: a typed reason with a human `Display`, kept in the JSON summary
//! as both a stable code (`end_code`, for scripts and tests) and the text (`end_reason`, SPEC
//! §2.2's readable summary).

use serde::ser::SerializeStruct;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EndReason {
    /// The run took longer than `run.timeout_factor` allows.
    Timeout,
    /// The tool followed the crack to within `run.end_tolerance_mm` of its end.
    EndOfCrack,
    /// The supervisor reached the last point of the ICU's path (§4.8.8 (5)).
    EndOfPath,
    /// The ICU gave up on the crack after `no_crack` (§4.8.4).
    IcuNoCrack,
    /// The ICU ended the job at `end_crack`.
    IcuEndCrack,
    /// Lost, searched both sides, found nothing (App. G `search`).
    SearchFoundNothing,
    /// Lost with no search left.
    Lost,
    /// The robot controller refused a target (e.g. out of range).
    ControllerError(String),
    /// The robot controller was busy when a move had to go out.
    ControllerBusy,
    /// Stopped from outside (SIGINT or SIGTERM): the log was finished, the run was not.
    Interrupted,
    /// The ICU planned no path from what the VSS saw (Modes 1 and 3): the robot never
    /// started. Why, in the planner's words.
    NoPath(String),
    /// The crack leaves the robot's workspace (Fig E.3): the tool followed it to the edge, or
    /// a target beyond it was not commanded. Where and why.
    WorkspaceEdge(String),
}

impl EndReason {
    /// A stable identifier.
    pub fn code(&self) -> &'static str {
        match self {
            EndReason::Timeout => "timeout",
            EndReason::EndOfCrack => "end_of_crack",
            EndReason::EndOfPath => "end_of_path",
            EndReason::IcuNoCrack => "icu_no_crack",
            EndReason::IcuEndCrack => "icu_end_crack",
            EndReason::SearchFoundNothing => "search_found_nothing",
            EndReason::Lost => "lost",
            EndReason::ControllerError(_) => "controller_error",
            EndReason::ControllerBusy => "controller_busy",
            EndReason::Interrupted => "interrupted",
            EndReason::NoPath(_) => "no_path",
            EndReason::WorkspaceEdge(_) => "workspace_edge",
        }
    }

    /// The supervisor's `no_crack` ended the run, one way or another.
    pub fn is_no_crack(&self) -> bool {
        matches!(self, EndReason::IcuNoCrack | EndReason::SearchFoundNothing)
    }

    fn from_code(code: &str, text: &str) -> Option<Self> {
        Some(match code {
            "timeout" => EndReason::Timeout,
            "end_of_crack" => EndReason::EndOfCrack,
            "end_of_path" => EndReason::EndOfPath,
            "icu_no_crack" => EndReason::IcuNoCrack,
            "icu_end_crack" => EndReason::IcuEndCrack,
            "search_found_nothing" => EndReason::SearchFoundNothing,
            "lost" => EndReason::Lost,
            "controller_error" => EndReason::ControllerError(
                text.strip_prefix("controller error: ")
                    .unwrap_or(text)
                    .to_string(),
            ),
            "controller_busy" => EndReason::ControllerBusy,
            "interrupted" => EndReason::Interrupted,
            "no_path" => EndReason::NoPath(
                text.strip_prefix("no path planned: ")
                    .unwrap_or(text)
                    .to_string(),
            ),
            "workspace_edge" => EndReason::WorkspaceEdge(
                text.strip_prefix("at the edge of the workspace: ")
                    .unwrap_or(text)
                    .to_string(),
            ),
            _ => return None,
        })
    }
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EndReason::Timeout => f.write_str("timeout"),
            EndReason::EndOfCrack => f.write_str("reached the end of the crack"),
            EndReason::EndOfPath => f.write_str("end of the path: end_crack"),
            EndReason::IcuNoCrack => f.write_str("ICU: no_crack, nothing to follow"),
            EndReason::IcuEndCrack => f.write_str("ICU: end_crack"),
            EndReason::SearchFoundNothing => {
                f.write_str("crack lost: the search found nothing (no_crack)")
            }
            EndReason::Lost => f.write_str("crack lost"),
            EndReason::ControllerError(e) => write!(f, "controller error: {e}"),
            EndReason::ControllerBusy => f.write_str("controller busy"),
            EndReason::Interrupted => f.write_str("interrupted (SIGINT or SIGTERM)"),
            EndReason::NoPath(e) => write!(f, "no path planned: {e}"),
            EndReason::WorkspaceEdge(e) => write!(f, "at the edge of the workspace: {e}"),
        }
    }
}

/// In a summary (flattened): `"end_reason": text, "end_code": code`.
impl Serialize for EndReason {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_struct("EndReason", 2)?;
        m.serialize_field("end_reason", &self.to_string())?;
        m.serialize_field("end_code", self.code())?;
        m.end()
    }
}

impl<'de> Deserialize<'de> for EndReason {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Wire {
            end_reason: String,
            end_code: String,
        }
        let w = Wire::deserialize(d)?;
        EndReason::from_code(&w.end_code, &w.end_reason)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown end_code {:?}", w.end_code)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_reason_round_trips_through_json() {
        for r in [
            EndReason::Timeout,
            EndReason::EndOfCrack,
            EndReason::EndOfPath,
            EndReason::IcuNoCrack,
            EndReason::IcuEndCrack,
            EndReason::SearchFoundNothing,
            EndReason::Lost,
            EndReason::ControllerError("point (1, 2) out of range".into()),
            EndReason::WorkspaceEdge("the crack leaves the workspace at (1, 2) mm".into()),
            EndReason::ControllerBusy,
        ] {
            let j = serde_json::to_value(&r).unwrap();
            assert_eq!(j["end_code"], r.code());
            assert_eq!(j["end_reason"], r.to_string());
            assert_eq!(serde_json::from_value::<EndReason>(j).unwrap(), r);
        }
    }
}
