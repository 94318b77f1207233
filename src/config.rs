//! Every gain, rate and limit of a simulation, loaded from TOML at the edge.
//!
//! Defaults are the report's GMF A-510 set-up — arm, slide, KAREL plant (App. A dynamics),
//! LSS (75 mm, 33 Hz), serial timing (4800 baud) — driven by our path-memory tracker with
//! the scan line 50 mm ahead of the tool. `law.kind = "report-gmf"` (or the
//! `--preset report-gmf` flag) runs the report's own program, `lssint` of App. D, with its
//! gains and its 4 Hz Chebyshev filter.

use crate::planner::PlannerConfig;
use crate::vss::VssConfig;
use acsm_core::detector::DetectorConfig;
use acsm_core::filter::{FilterKind, LowpassSpec};
use acsm_core::law::SearchConfig;
use acsm_core::law::{Orientation, ReportGains, TrackerConfig};
use acsm_core::supervisor::{Mode, SupervisorConfig};
use acsm_lss::ScanConfig;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    pub scan: ScanConfig,
    pub detector: DetectorToml,
    pub filter: FilterToml,
    pub law: LawToml,
    pub plant: PlantConfig,
    pub timing: TimingConfig,
    pub slide: SlideToml,
    pub run: RunConfig,
    pub supervisor: SupervisorToml,
    pub vss: VssConfig,
    pub planner: PlannerConfig,
    pub icu: IcuLinkConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            scan: ScanConfig::default(),
            detector: DetectorToml::default(),
            filter: FilterToml {
                enabled: false,
                ..FilterToml::default()
            },
            law: LawToml::default(),
            plant: PlantConfig::default(),
            timing: TimingConfig::default(),
            slide: SlideToml::default(),
            run: RunConfig::default(),
            supervisor: SupervisorToml::default(),
            vss: VssConfig::default(),
            planner: PlannerConfig::default(),
            icu: IcuLinkConfig::default(),
        }
    }
}

impl SimConfig {
    /// The report's own set-up: App. D's `lssint` with the GMF gains, the LSS filter on, the
    /// scan line at the tool (no lookahead), `$SPEED` 400.
    pub fn report_gmf() -> Self {
        let mut c = Self::default();
        c.law.kind = LawKind::ReportGmf;
        c.filter.enabled = true;
        c.scan.lookahead_mm = 0.0;
        c
    }

    pub fn from_toml(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// A named starting point: `default` or `report-gmf`.
    pub fn preset(name: &str) -> Result<Self, String> {
        match name {
            "default" => Ok(Self::default()),
            "report-gmf" => Ok(Self::report_gmf()),
            other => Err(format!(
                "unknown preset {other:?}; presets: default, report-gmf"
            )),
        }
    }

    /// This configuration with the keys of a TOML document laid over it, key by key.
    pub fn with_toml(&self, text: &str) -> Result<Self, String> {
        let mut base = toml::Value::try_from(self).map_err(|e| e.to_string())?;
        let over: toml::Value = toml::from_str(text).map_err(|e| e.to_string())?;
        merge(&mut base, over);
        base.try_into().map_err(|e: toml::de::Error| e.to_string())
    }

    /// The supervisor's configuration (App. G, §4.8) from the law and supervisor sections.
    pub fn supervisor_config(&self) -> Result<SupervisorConfig, String> {
        let mode = Mode::from_number(self.supervisor.mode).ok_or_else(|| {
            format!(
                "supervisor.mode = {}: modes are 1, 2 and 3",
                self.supervisor.mode
            )
        })?;
        let s = &self.supervisor;
        Ok(SupervisorConfig {
            mode,
            tracker: self.law.tracker(&self.scan, self.scan.fov_mm / 2.0),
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
            end_tolerance_mm: self.run.end_tolerance_mm,
            follow_past_path_end: s.follow_past_path_end,
            corner_sweep: s.corner_sweep,
            max_backtrack_mm: (self.slide.monotonic_tolerance_mm - 5.0).max(0.0),
        })
    }

    pub fn filter_spec(&self) -> Option<LowpassSpec> {
        self.filter.enabled.then(|| LowpassSpec {
            kind: match self.filter.kind {
                FilterFamily::Chebyshev1 => FilterKind::Chebyshev1 {
                    ripple_db: self.filter.ripple_db,
                },
                FilterFamily::Butterworth => FilterKind::Butterworth,
            },
            order: self.filter.order,
            cutoff_hz: self.filter.cutoff_hz,
            sample_rate_hz: self.scan.rate_hz,
        })
    }
}

fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorToml {
    pub edge_factor: f64,
    pub min_depth_sigma: f64,
    pub min_depth_mm: f64,
    pub min_width_mm: f64,
    pub max_width_mm: f64,
}

impl Default for DetectorToml {
    fn default() -> Self {
        let d = DetectorConfig::default();
        Self {
            edge_factor: d.edge_factor,
            min_depth_sigma: d.min_depth_sigma,
            min_depth_mm: d.min_depth_mm,
            min_width_mm: d.min_width_mm,
            max_width_mm: d.max_width_mm,
        }
    }
}

impl From<DetectorToml> for DetectorConfig {
    fn from(d: DetectorToml) -> Self {
        Self {
            edge_factor: d.edge_factor,
            min_depth_sigma: d.min_depth_sigma,
            min_depth_mm: d.min_depth_mm,
            min_width_mm: d.min_width_mm,
            max_width_mm: d.max_width_mm,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FilterFamily {
    Chebyshev1,
    Butterworth,
}

/// The LSS low-pass (§3.3.2). Off by default for the tracker, which places every raw
/// reading in the world frame (a 4 Hz filter delays the offset ≈ 70 ms, 28 mm at 400 mm/s);
/// on for the report's law, which needs it (§4.7.4).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterToml {
    pub enabled: bool,
    pub kind: FilterFamily,
    pub order: usize,
    pub cutoff_hz: f64,
    pub ripple_db: f64,
}

impl Default for FilterToml {
    fn default() -> Self {
        Self {
            enabled: true,
            kind: FilterFamily::Chebyshev1,
            order: 2,
            cutoff_hz: 4.0,
            ripple_db: 0.5,
        }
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
pub struct LawToml {
    pub kind: LawKind,
    /// Tracker: arc length per cycle (mm).
    pub step_mm: f64,
    pub fit_span_mm: f64,
    pub max_coast_mm: f64,
    pub max_turn_per_step_deg: f64,
    /// Tracker: a newest segment this far (deg) off the fitted direction is a kink.
    pub kink_deg: f64,
    /// Tracker: step factor while turning hard.
    pub turn_slowdown: f64,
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

impl Default for LawToml {
    fn default() -> Self {
        let t = TrackerConfig::default();
        Self {
            kind: LawKind::Tracker,
            step_mm: t.step_mm,
            fit_span_mm: t.fit_span_mm,
            max_coast_mm: t.max_coast_mm,
            max_turn_per_step_deg: t.max_turn_per_step_deg,
            kink_deg: t.kink_deg,
            turn_slowdown: t.turn_slowdown,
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

impl LawToml {
    pub fn tracker(&self, scan: &ScanConfig, saturation_mm: f64) -> TrackerConfig {
        TrackerConfig {
            lookahead_mm: scan.lookahead_mm,
            step_mm: self.step_mm,
            fit_span_mm: self.fit_span_mm,
            max_coast_mm: self.max_coast_mm,
            min_point_spacing_mm: TrackerConfig::default().min_point_spacing_mm,
            max_turn_per_step_deg: self.max_turn_per_step_deg,
            saturation_mm: saturation_mm - 1.0,
            kink_deg: self.kink_deg,
            turn_slowdown: self.turn_slowdown,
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

/// How the robot takes motion commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interface {
    /// KAREL point-to-point moves, two pending at most (§4.5, §4.7.1).
    PointToPoint,
    /// A corrected setpoint every `stream_period_s` (VAL II `ALTER`, 28 ms; RSI/EGM, 4 ms).
    Streaming,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    pub interface: Interface,
    /// `$SPEED` (mm/s; App. D: 400).
    pub speed_mm_s: f64,
    pub accel_mm_s2: f64,
    /// Wrist rate (App. H: 300°/s).
    pub rotation_deg_s: f64,
    /// Per-axis second-order dynamics of App. A: 36864 / (s² + 105.6 s + 36864).
    pub natural_frequency_rad_s: f64,
    pub damping: f64,
    pub max_pending_moves: usize,
    pub stream_period_s: f64,
    /// Integration step of the plant (and the metric's sampling).
    pub dt_s: f64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self {
            interface: Interface::PointToPoint,
            speed_mm_s: 400.0,
            accel_mm_s2: 4000.0,
            rotation_deg_s: 300.0,
            natural_frequency_rad_s: 192.0,
            damping: 105.6 / (2.0 * 192.0),
            max_pending_moves: 2,
            stream_period_s: 0.004,
            dt_s: 0.001,
        }
    }
}

/// The multirate loop's delays (§4.7.2–4.7.3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimingConfig {
    pub baud: f64,
    /// Bits per byte on the wire: start, 8 data, odd parity, stop.
    pub bits_per_byte: f64,
    /// LSS PC time to analyse and filter a profile (s).
    pub lss_processing_s: f64,
    /// Controller time to compute a target (KAREL is slow, §4.7.3).
    pub controller_compute_s: f64,
}

impl Default for TimingConfig {
    fn default() -> Self {
        Self {
            baud: 4800.0,
            bits_per_byte: 11.0,
            lss_processing_s: 0.005,
            controller_compute_s: 0.002,
        }
    }
}

impl TimingConfig {
    pub fn byte_time_s(&self) -> f64 {
        self.bits_per_byte / self.baud
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SlideToml {
    pub min_mm: f64,
    pub max_mm: f64,
    pub arc_radius_mm: f64,
    pub monotonic_tolerance_mm: f64,
}

impl Default for SlideToml {
    fn default() -> Self {
        let s = acsm_core::kinematics::SlideLimits::default();
        // App. F's monotonic-x rule is for planned paths; sensor-driven corrections (the
        // report's PD kick on a 1 in start error is 18 mm along n̂) may step back a little.
        Self {
            min_mm: s.min_mm,
            max_mm: s.max_mm,
            arc_radius_mm: s.arc_radius_mm,
            monotonic_tolerance_mm: 30.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// The tool starts this far to the left of the crack start (mm), as if badly taught.
    pub start_offset_mm: f64,
    /// Give up after this multiple of the crack's length at `$SPEED`, plus 5 s.
    pub timeout_factor: f64,
    /// Within this distance of the crack's end the crack counts as followed (mm).
    pub end_tolerance_mm: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            start_offset_mm: 0.0,
            timeout_factor: 4.0,
            end_tolerance_mm: 15.0,
        }
    }
}

/// The supervisor (App. G, §4.8): the mode and the rules around following.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorToml {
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
    /// On a loss, sweep the scan line around the last crack point before the lateral
    /// search (a sharp turn leaves the field of view from the corner).
    pub corner_sweep: bool,
}

impl Default for SupervisorToml {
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
            corner_sweep: d.corner_sweep,
        }
    }
}

/// The ICU's side of the link in simulation: how long it takes to plan and send.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IcuLinkConfig {
    /// The ICU line's rate (App. G: the same 4800 baud, odd parity).
    pub baud: f64,
    /// ICU time to correct and re-plan a path (s).
    pub compute_s: f64,
}

impl Default for IcuLinkConfig {
    fn default() -> Self {
        Self {
            baud: 4800.0,
            compute_s: 0.05,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn toml_overrides_and_rejects_unknown_keys() {
        let c = SimConfig::from_toml("[plant]\nspeed_mm_s = 250\n[law]\nkind = \"report-gmf\"\n")
            .unwrap();
        assert_eq!(c.plant.speed_mm_s, 250.0);
        assert_eq!(c.law.kind, LawKind::ReportGmf);
        assert_eq!(c.scan.fov_mm, 75.0);
        let e = SimConfig::from_toml("[plant]\nsped = 1\n").unwrap_err();
        assert!(e.to_string().contains("sped"), "{e}");
        // Overrides lay over a preset key by key; unknown keys are refused.
        let r = SimConfig::report_gmf()
            .with_toml("[plant]\nspeed_mm_s = 300\n")
            .unwrap();
        assert_eq!(
            (r.plant.speed_mm_s, r.law.kind, r.filter.enabled),
            (300.0, LawKind::ReportGmf, true)
        );
        assert!(
            SimConfig::default()
                .with_toml("[plant]\nsped = 1\n")
                .unwrap_err()
                .contains("sped")
        );
        assert!(SimConfig::preset("nope").is_err());
        // The default file round-trips.
        let text = toml::to_string(&SimConfig::default()).unwrap();
        assert_eq!(SimConfig::from_toml(&text).unwrap(), SimConfig::default());
    }
    #[test]
    fn damping_is_the_reports() {
        assert!((PlantConfig::default().damping - 0.275).abs() < 1e-12);
    }
}
