//! The controller's configuration: every gain, rate and limit `acsm follow` uses, loaded from
//! TOML at the edge (the binary) and checked once before the first move. Defaults are the
//! report's GMF A-510 set-up driven by our path-memory tracker; `law.kind = "report-gmf"`
//! selects the report's own program (App. D `lssint`) where a driver runs it.
//!
//! The simulator composes its own configuration from these sections (`acsm_sim::config`),
//! so a `[law]` or `[supervisor]` section means the same thing to both.

use acsm_core::config::ConfigError;
use acsm_core::law::{Orientation, ReportGains, SearchConfig, TrackerConfig};
use acsm_core::supervisor::{Mode, SupervisorConfig};
use serde::{Deserialize, Serialize};

pub use crate::workspace::Workspace;

/// Everything the controller program needs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RpsConfig {
    pub law: LawConfig,
    pub supervisor: SupervisorSection,
    pub mount: SensorMount,
    pub limits: MotionLimits,
    pub link: LinkConfig,
}

/// Where the LSS is on the tool (§3.2): the scan line's distance ahead of the tool and the
/// width it sees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorMount {
    /// The scan line leads the tool by this much (mm); 0 is the report's mounting.
    pub lookahead_mm: f64,
    /// Field of view along the scan line (mm): 75 for the MVS-30.
    pub fov_mm: f64,
}

impl Default for SensorMount {
    fn default() -> Self {
        Self {
            lookahead_mm: 50.0,
            fov_mm: crate::defaults::FOV_MM,
        }
    }
}

/// Limits of the motion the controller asks for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionLimits {
    /// How far (mm) a target may go back along the slide's x (App. F's monotonic paths; the
    /// slide's own tolerance, of which the supervisor keeps 5 mm in hand).
    pub monotonic_tolerance_mm: f64,
    /// The end of the path counts as reached this close (mm).
    pub end_tolerance_mm: f64,
    /// The slide's travel and the arm's arc (App. F; the A-510 on its ±615 mm slide): the
    /// controller's own model of the workspace, which every path download and every target
    /// is checked against before it is acknowledged or commanded.
    pub slide_min_mm: f64,
    pub slide_max_mm: f64,
    pub arc_radius_mm: f64,
}

impl Default for MotionLimits {
    fn default() -> Self {
        let s = acsm_core::kinematics::SlideLimits::default();
        Self {
            monotonic_tolerance_mm: crate::workspace::MONOTONIC_TOLERANCE_MM,
            end_tolerance_mm: 15.0,
            slide_min_mm: s.min_mm,
            slide_max_mm: s.max_mm,
            arc_radius_mm: s.arc_radius_mm,
        }
    }
}

impl MotionLimits {
    /// The controller's model of the robot: the GMF A-510 arm on the slide.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(acsm_core::kinematics::SlideLimits {
            min_mm: self.slide_min_mm,
            max_mm: self.slide_max_mm,
            arc_radius_mm: self.arc_radius_mm,
            monotonic_tolerance_mm: self.monotonic_tolerance_mm,
        })
    }
}

/// The LSS and ICU links' timing (§3.3.1, App. G).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkConfig {
    /// No LSS byte within this long after a request is a timeout (ms).
    pub lss_timeout_ms: u64,
    /// No usable reading for this many timeouts' time holds the robot (ICU code 1001, or
    /// 1004 if bytes came but none could be used).
    pub max_lss_timeouts: u32,
    /// After a timeout or a byte out of turn, the LSS line must be quiet this long before
    /// the next request (ms; `docs/protocols.md`, "Which byte answers which request").
    pub lss_quiet_ms: u64,
    /// A reply followed by another byte within this is line noise, not a reading (ms).
    pub lss_guard_ms: u64,
    /// With no valid path from the ICU within this long, stop (s).
    pub path_timeout_s: f64,
}

impl LinkConfig {
    /// The LSS handshake's timing rules.
    pub fn lss_timing(&self) -> acsm_karel::lss::LinkTiming {
        let ms = std::time::Duration::from_millis;
        acsm_karel::lss::LinkTiming {
            timeout: ms(self.lss_timeout_ms),
            quiet: ms(self.lss_quiet_ms),
            guard: ms(self.lss_guard_ms),
            silence: ms(self
                .lss_timeout_ms
                .saturating_mul(self.max_lss_timeouts as u64)),
        }
    }
}

impl Default for LinkConfig {
    /// `defaults::link_timing()`, written as the file's keys.
    fn default() -> Self {
        let t = crate::defaults::link_timing();
        Self {
            lss_timeout_ms: t.timeout.as_millis() as u64,
            max_lss_timeouts: (t.silence.as_millis() / t.timeout.as_millis()) as u32,
            lss_quiet_ms: t.quiet.as_millis() as u64,
            lss_guard_ms: t.guard.as_millis() as u64,
            path_timeout_s: crate::defaults::PATH_TIMEOUT.as_secs_f64(),
        }
    }
}

impl RpsConfig {
    /// The supervisor's configuration (App. G, §4.8); the error names the key.
    pub fn supervisor_config(&self) -> Result<SupervisorConfig, ConfigError> {
        self.check()?;
        let mode = self.mode()?;
        let s = &self.supervisor;
        Ok(SupervisorConfig {
            mode,
            tracker: self.law.tracker(&self.mount),
            search: SearchConfig {
                step_mm: self.law.search_step_mm,
                max_steps: self.law.search_max_steps,
            },
            max_searches: self.law.max_searches,
            max_offset_mm: s.max_offset_mm,
            centre_gain: s.centre_gain,
            centre_tolerance_mm: s.centre_tolerance_mm,
            centre_max_steps: s.centre_max_steps,
            verify_readings: s.verify_readings,
            arrive_tolerance_mm: s.arrive_tolerance_mm,
            end_tolerance_mm: self.limits.end_tolerance_mm,
            follow_past_path_end: s.follow_past_path_end,
            follow_on_correction: s.follow_on_correction,
            corner_sweep: s.corner_sweep,
            plausible_jump_mm: s.plausible_jump_mm,
            plausible_slope: s.plausible_slope,
            finish_at_crack_end: s.finish_at_crack_end,
            coast_after_sweep_mm: self.law.coast_after_sweep_mm,
            preturn_mm: s.preturn_mm,
            trend_span_mm: s.trend_span_mm,
            max_backtrack_mm: (self.limits.monotonic_tolerance_mm - 5.0).max(0.0),
        })
    }

    /// The control mode of `supervisor.mode`.
    pub fn mode(&self) -> Result<Mode, ConfigError> {
        Mode::from_number(self.supervisor.mode).ok_or(ConfigError {
            key: "supervisor.mode",
            value: self.supervisor.mode as f64,
            expected: "1, 2 or 3",
        })
    }

    /// Every setting the controller depends on, checked once, before any port opens or
    /// anything moves: each key against its range (NaN is in none; `inf` only where said).
    /// The ranges are wide — they keep out what cannot work (a negative step, a turn
    /// limit of NaN, a 64 GB queue), not what is merely unusual.
    pub fn check(&self) -> Result<(), ConfigError> {
        self.mode()?;
        let (w, s, m, lim, l) = (
            &self.law,
            &self.supervisor,
            &self.mount,
            &self.limits,
            &self.link,
        );
        let inf = f64::INFINITY;
        ConfigError::ranges(&[
            ("law.step_mm", w.step_mm, 0.1, 100.0, "0.1 to 100 mm"),
            ("law.fit_span_mm", w.fit_span_mm, 1.0, 500.0, "1 to 500 mm"),
            (
                "law.max_coast_mm",
                w.max_coast_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
            (
                "law.coast_after_sweep_mm",
                w.coast_after_sweep_mm,
                0.0,
                1000.0,
                "0 (none) to 1000 mm",
            ),
            (
                "law.max_turn_per_step_deg",
                w.max_turn_per_step_deg,
                0.1,
                90.0,
                "0.1 to 90 degrees",
            ),
            ("law.kink_deg", w.kink_deg, 0.0, 180.0, "0 to 180 degrees"),
            ("law.turn_slowdown", w.turn_slowdown, 0.0, 1.0, "0 to 1"),
            (
                "law.coast_step_mm",
                w.coast_step_mm,
                0.0,
                100.0,
                "0 (the step) to 100 mm",
            ),
            (
                "law.recover_offset_mm",
                w.recover_offset_mm,
                0.0,
                100.0,
                "0 to 100 mm",
            ),
            (
                "law.recover_turn_deg",
                w.recover_turn_deg,
                0.0,
                90.0,
                "0 to 90 degrees",
            ),
            (
                "law.recover_max_deg",
                w.recover_max_deg,
                0.0,
                360.0,
                "0 to 360 degrees",
            ),
            (
                "law.search_step_mm",
                w.search_step_mm,
                0.1,
                100.0,
                "0.1 to 100 mm",
            ),
            (
                "law.search_max_steps",
                w.search_max_steps as f64,
                1.0,
                1000.0,
                "1 to 1000",
            ),
            (
                "law.max_searches",
                w.max_searches as f64,
                0.0,
                1000.0,
                "0 to 1000",
            ),
            (
                "law.report_step_mm",
                w.report_step_mm,
                0.0,
                100.0,
                "0 (the preset's) to 100 mm",
            ),
            (
                "law.report_fit_points",
                w.report_fit_points as f64,
                0.0,
                99.0,
                "0 to 99 points",
            ),
            (
                "supervisor.max_offset_mm",
                s.max_offset_mm,
                0.1,
                100.0,
                "0.1 to 100 mm",
            ),
            (
                "supervisor.centre_gain",
                s.centre_gain,
                0.01,
                2.0,
                "0.01 to 2 (above 2 a centring step overshoots more than it corrects)",
            ),
            (
                "supervisor.centre_tolerance_mm",
                s.centre_tolerance_mm,
                0.1,
                50.0,
                "0.1 to 50 mm",
            ),
            (
                "supervisor.centre_max_steps",
                s.centre_max_steps as f64,
                1.0,
                10_000.0,
                "1 to 10000",
            ),
            (
                "supervisor.verify_readings",
                s.verify_readings as f64,
                1.0,
                1000.0,
                "1 to 1000",
            ),
            (
                "supervisor.arrive_tolerance_mm",
                s.arrive_tolerance_mm,
                0.01,
                50.0,
                "0.01 to 50 mm",
            ),
            (
                "supervisor.plausible_jump_mm",
                s.plausible_jump_mm,
                0.5,
                inf,
                "at least 0.5 mm (inf: no gate)",
            ),
            (
                "supervisor.trend_span_mm",
                s.trend_span_mm,
                0.0,
                1000.0,
                "0 (none) to 1000 mm",
            ),
            (
                "supervisor.preturn_mm",
                s.preturn_mm,
                0.0,
                500.0,
                "0 (the direction at the target) to 500 mm",
            ),
            (
                "supervisor.plausible_slope",
                s.plausible_slope,
                0.0,
                inf,
                "at least 0",
            ),
            (
                "mount.lookahead_mm",
                m.lookahead_mm,
                0.0,
                500.0,
                "0 to 500 mm",
            ),
            ("mount.fov_mm", m.fov_mm, 4.0, 500.0, "4 to 500 mm"),
            (
                "limits.monotonic_tolerance_mm",
                lim.monotonic_tolerance_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
            (
                "limits.end_tolerance_mm",
                lim.end_tolerance_mm,
                0.1,
                1000.0,
                "0.1 to 1000 mm",
            ),
            (
                "limits.slide_min_mm",
                lim.slide_min_mm,
                -100_000.0,
                100_000.0,
                "-1e5 to 1e5 mm",
            ),
            (
                "limits.slide_max_mm",
                lim.slide_max_mm,
                lim.slide_min_mm + 1.0,
                100_000.0,
                "more than limits.slide_min_mm + 1 mm, at most 1e5 mm",
            ),
            (
                "limits.arc_radius_mm",
                lim.arc_radius_mm,
                1.0,
                100_000.0,
                "1 to 1e5 mm",
            ),
            (
                "link.path_timeout_s",
                l.path_timeout_s,
                0.001,
                1e6,
                "0.001 to 1e6 s",
            ),
            (
                "link.lss_timeout_ms",
                l.lss_timeout_ms as f64,
                1.0,
                10_000.0,
                "1 to 10000 ms",
            ),
            (
                "link.max_lss_timeouts",
                l.max_lss_timeouts as f64,
                1.0,
                1000.0,
                "1 to 1000",
            ),
            (
                "link.lss_quiet_ms",
                l.lss_quiet_ms as f64,
                0.0,
                10_000.0,
                "0 to 10000 ms",
            ),
            (
                "link.lss_guard_ms",
                l.lss_guard_ms as f64,
                0.0,
                100.0,
                "0 to 100 ms",
            ),
        ])
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    Tracker,
    ReportGmf,
    ReportAdept,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LawConfig {
    pub kind: LawKind,
    /// Tracker: arc length per cycle (mm).
    pub step_mm: f64,
    pub fit_span_mm: f64,
    pub max_coast_mm: f64,
    /// After a corner sweep that found no turn, coast on this much farther (mm; 0: none)
    /// before the lateral search: a coast in two stages, the sweep between (`docs/design.md`).
    pub coast_after_sweep_mm: f64,
    pub max_turn_per_step_deg: f64,
    /// Tracker: a newest segment this far (deg) off the fitted direction is a kink.
    pub kink_deg: f64,
    /// Tracker: step factor while turning hard.
    pub turn_slowdown: f64,
    /// Tracker: paced turns (a streaming interface): `max_turn_per_step_deg` is the wrist's
    /// turn in one period and the step shrinks while the crack turns faster, down to
    /// `turn_slowdown` of it.
    pub paced_turns: bool,
    /// Tracker, paced: the step while coasting (mm; 0: `step_mm`) — on a stream at 2 MPH
    /// the sensor's evidence kept as dense in travel as at 300 mm/s (`docs/design.md`).
    pub coast_step_mm: f64,
    /// Tracker: a crack lost after a reading this far off centre (mm) is searched for by
    /// turning in place toward that side, `recover_turn_deg` per cycle up to `recover_max_deg`.
    pub recover_offset_mm: f64,
    pub recover_turn_deg: f64,
    pub recover_max_deg: f64,
    /// Mode 2 search when the tracker loses the crack (App. G): step, steps per side, and
    /// how many searches a run may make (0 = no search).
    pub search_step_mm: f64,
    pub search_max_steps: u32,
    pub max_searches: u32,
    /// Tracker: use the pose when the profile was taken (lag compensation, §4.7.5).
    pub lag_compensation: bool,
    /// Report law: override the preset's step `vg` (mm); 0 keeps the preset's.
    pub report_step_mm: f64,
    /// Report law: 0 = the listing's secant; N ≥ 2 = least squares through N points.
    pub report_fit_points: usize,
}

impl Default for LawConfig {
    fn default() -> Self {
        let t = TrackerConfig::default();
        Self {
            kind: LawKind::Tracker,
            step_mm: t.step_mm,
            fit_span_mm: t.fit_span_mm,
            max_coast_mm: t.max_coast_mm,
            coast_after_sweep_mm: SupervisorConfig::default().coast_after_sweep_mm,
            max_turn_per_step_deg: t.max_turn_per_step_deg,
            kink_deg: t.kink_deg,
            turn_slowdown: t.turn_slowdown,
            paced_turns: t.paced_turns,
            coast_step_mm: t.coast_step_mm,
            recover_offset_mm: t.recover_offset_mm,
            recover_turn_deg: t.recover_turn_deg,
            recover_max_deg: t.recover_max_deg,
            search_step_mm: 10.0,
            search_max_steps: 10,
            max_searches: 10,
            lag_compensation: true,
            report_step_mm: 0.0,
            report_fit_points: 0,
        }
    }
}

impl LawConfig {
    /// The tracker's configuration with the sensor where `mount` puts it; a reading lost
    /// at the edge of the field of view saturates 1 mm inside it (§3.3.3).
    pub fn tracker(&self, mount: &SensorMount) -> TrackerConfig {
        let saturation_mm = mount.fov_mm / 2.0;
        TrackerConfig {
            lookahead_mm: mount.lookahead_mm,
            step_mm: self.step_mm,
            fit_span_mm: self.fit_span_mm,
            max_coast_mm: self.max_coast_mm,
            min_point_spacing_mm: TrackerConfig::default().min_point_spacing_mm,
            max_turn_per_step_deg: self.max_turn_per_step_deg,
            saturation_mm: saturation_mm - 1.0,
            kink_deg: self.kink_deg,
            turn_slowdown: self.turn_slowdown,
            paced_turns: self.paced_turns,
            coast_step_mm: self.coast_step_mm,
            recover_offset_mm: self.recover_offset_mm,
            recover_turn_deg: self.recover_turn_deg,
            recover_max_deg: self.recover_max_deg,
        }
    }

    pub fn report(&self) -> ReportGains {
        let mut g = match self.kind {
            LawKind::ReportAdept => ReportGains::ADEPT,
            _ => ReportGains::GMF,
        };
        if self.report_step_mm > 0.0 {
            g.step_mm = self.report_step_mm;
        }
        if self.report_fit_points >= 2 {
            g.orientation = Orientation::LeastSquares {
                points: self.report_fit_points,
            };
        }
        g
    }
}

/// The supervisor (App. G, §4.8): the mode and the rules around following.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorSection {
    /// 1: the ICU's path verified by the LSS; 2: the LSS alone (taught start); 3: the LSS
    /// for position, the VSS direction for orientation.
    pub mode: u8,
    /// §4.8.8 (a): the largest offset accepted inside the field of view (mm).
    pub max_offset_mm: f64,
    /// App. G `center`: gain on the offset per step, tolerance (mm), most steps.
    pub centre_gain: f64,
    pub centre_tolerance_mm: f64,
    pub centre_max_steps: u32,
    /// Readings without a crack at the start before searching.
    pub verify_readings: u32,
    /// At a target: this close (mm) with no moves pending.
    pub arrive_tolerance_mm: f64,
    /// Modes 1 and 3: follow on with the LSS past the path's last point while the crack
    /// is still in view (the report stops there).
    pub follow_past_path_end: bool,
    /// Mode 3: after centring, correct the path as the ICU will and follow on while its
    /// corrected path comes down the line (true), or wait for it as App. G does (false).
    pub follow_on_correction: bool,
    /// On a loss, sweep the scan line around the last crack point before the lateral
    /// search (a sharp turn leaves the field of view from the corner).
    pub corner_sweep: bool,
    /// The plausibility gate: a reading's crack point may lie this far (mm) off the line
    /// the crack ran along, plus `plausible_slope` × the scan line's travel since the last
    /// reading taken; farther is no crack (issue #11; `docs/design.md`).
    pub plausible_jump_mm: f64,
    pub plausible_slope: f64,
    /// Modes 1 and 3 following past the path's end with the LSS alone: when the crack is
    /// lost there, go on to where it ended (true), or end where the tool stands.
    pub finish_at_crack_end: bool,
    /// Modes 1 and 3: the path's direction is averaged over x ± this for each target's
    /// heading, so the wrist turns before a corner (mm; 0: none).
    pub preturn_mm: f64,
    /// Mode 3: the heading leans by the trend of the crack's deviation from the path over
    /// this much arc (mm; 0: none).
    pub trend_span_mm: f64,
}

impl Default for SupervisorSection {
    fn default() -> Self {
        let d = SupervisorConfig::default();
        Self {
            mode: 2,
            max_offset_mm: d.max_offset_mm,
            centre_gain: d.centre_gain,
            centre_tolerance_mm: d.centre_tolerance_mm,
            centre_max_steps: d.centre_max_steps,
            verify_readings: d.verify_readings,
            arrive_tolerance_mm: d.arrive_tolerance_mm,
            follow_past_path_end: d.follow_past_path_end,
            follow_on_correction: d.follow_on_correction,
            corner_sweep: d.corner_sweep,
            plausible_jump_mm: d.plausible_jump_mm,
            plausible_slope: d.plausible_slope,
            finish_at_crack_end: d.finish_at_crack_end,
            preturn_mm: d.preturn_mm,
            trend_span_mm: d.trend_span_mm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_value_is_refused_with_its_key() {
        let mut c = RpsConfig::default();
        c.law.step_mm = f64::NAN;
        assert_eq!(c.supervisor_config().unwrap_err().key, "law.step_mm");
        let mut c = RpsConfig::default();
        c.supervisor.mode = 4;
        let e = c.supervisor_config().unwrap_err();
        assert_eq!((e.key, e.value), ("supervisor.mode", 4.0));
        let mut c = RpsConfig::default();
        c.link.path_timeout_s = -1.0;
        assert_eq!(c.check().unwrap_err().key, "link.path_timeout_s");
        assert!(RpsConfig::default().supervisor_config().is_ok());
    }

    /// A board's controller, with no configuration file, runs what `acsm follow` runs with
    /// none: the same supervisor in every mode, the same link timing, the same workspace.
    #[test]
    fn the_plain_defaults_are_the_configurations_defaults() {
        for mode in [1u8, 2, 3] {
            let mut c = RpsConfig::default();
            c.supervisor.mode = mode;
            assert_eq!(
                c.supervisor_config().unwrap(),
                crate::defaults::supervisor(
                    acsm_core::supervisor::Mode::from_number(mode).unwrap()
                )
            );
        }
        let c = RpsConfig::default();
        assert_eq!(c.link.lss_timing(), crate::defaults::link_timing());
        assert_eq!(
            c.link.path_timeout_s,
            crate::defaults::PATH_TIMEOUT.as_secs_f64()
        );
        assert_eq!(c.mount.fov_mm, crate::defaults::FOV_MM);
        assert_eq!(
            c.limits.workspace().limits(),
            crate::workspace::default_limits()
        );
    }

    #[test]
    fn the_file_round_trips_and_refuses_unknown_keys() {
        let text = toml_text(&RpsConfig::default());
        let back: RpsConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, RpsConfig::default());
        assert!(toml::from_str::<RpsConfig>("[link]\nlss_timout_ms = 5\n").is_err());
        let c: RpsConfig = toml::from_str("[mount]\nlookahead_mm = 0\n").unwrap();
        assert_eq!(c.supervisor_config().unwrap().tracker.lookahead_mm, 0.0);
    }

    /// Issue #11: `[law] max_turn_per_step_deg = nan` in `acsm follow --config` panicked
    /// after one move. Every numeric key × {NaN, inf, −1, 1e308} is refused — by its type
    /// or by the check, naming that key — except where the range allows it (`inf`: the gate
    /// off; −1 mm: a slide end).
    #[test]
    fn every_numeric_key_refuses_what_cannot_work_by_name() {
        let base = toml::Value::try_from(RpsConfig::default()).unwrap();
        let mut tried = 0;
        for (section, table) in base.as_table().unwrap() {
            for (key, value) in table.as_table().unwrap() {
                if !(value.is_integer() || value.is_float()) {
                    continue;
                }
                for bad in [f64::NAN, f64::INFINITY, -1.0, 1e308] {
                    let mut v = base.clone();
                    v[section.as_str()][key.as_str()] = if value.is_integer() && bad == -1.0 {
                        toml::Value::Integer(-1)
                    } else {
                        toml::Value::Float(bad)
                    };
                    tried += 1;
                    let Ok(c) = v.try_into::<RpsConfig>() else {
                        continue;
                    };
                    let name = format!("{section}.{key}");
                    match c.check() {
                        Err(e) => assert_eq!(e.key, name, "{name} = {bad}"),
                        // The gate's `inf` turns it off; a slide may lie at negative x.
                        Ok(()) => assert!(
                            (name.starts_with("supervisor.plausible") && bad > 0.0)
                                || (name.starts_with("limits.slide_") && bad == -1.0),
                            "{name} = {bad} accepted"
                        ),
                    }
                }
            }
        }
        assert!(tried > 100, "{tried}");
    }

    fn toml_text(c: &RpsConfig) -> String {
        toml::to_string(c).unwrap()
    }
}
