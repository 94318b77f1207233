//! Every gain, rate and limit of a simulation, loaded from TOML at the edge.
//!
//! Defaults are the report's GMF A-510 set-up — arm, slide, KAREL plant (App. A dynamics),
//! LSS (75 mm, 33 Hz), serial timing (4800 baud) — driven by our path-memory tracker with
//! the scan line 50 mm ahead of the tool. `law.kind = "report-gmf"` (or the
//! `--preset report-gmf` flag) runs the report's own program, `lssint` of App. D, with its
//! gains and its 4 Hz Chebyshev filter.

//!
//! The configuration is a composition: the controller's sections (`[law]`, `[supervisor]`)
//! are `acsm_rps`'s, the detector's is `acsm_core`'s, the planner's `acsm_icu`'s, each
//! written once; [`SimConfig::rps`] is the one rule that turns the rest into the
//! controller's configuration.

use crate::vss::VssConfig;
use acsm_core::config::ConfigError;
use acsm_core::detector::DetectorConfig;
use acsm_core::filter::{FilterKind, LowpassSpec};
use acsm_core::supervisor::SupervisorConfig;
use acsm_icu::planner::PlannerConfig;
use acsm_lss::ScanConfig;
use acsm_rps::config::{
    LawConfig, LawKind, MotionLimits, RpsConfig, SensorMount, SupervisorSection,
};
use serde::{Deserialize, Serialize};

/// A configuration file or override that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ConfigFileError {
    #[error("unknown preset {0:?}; presets: default, report-gmf")]
    UnknownPreset(String),
    #[error("{0}")]
    Toml(#[from] toml::de::Error),
    #[error("{0}")]
    Serialise(#[from] toml::ser::Error),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    pub scan: ScanConfig,
    pub detector: DetectorConfig,
    pub filter: FilterToml,
    pub law: LawConfig,
    pub plant: PlantConfig,
    pub timing: TimingConfig,
    pub slide: SlideToml,
    pub run: RunConfig,
    pub supervisor: SupervisorSection,
    pub vss: VssConfig,
    pub planner: PlannerConfig,
    pub icu: IcuLinkConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            scan: ScanConfig::default(),
            detector: DetectorConfig::default(),
            filter: FilterToml {
                enabled: false,
                ..FilterToml::default()
            },
            law: LawConfig::default(),
            plant: PlantConfig::default(),
            timing: TimingConfig::default(),
            slide: SlideToml::default(),
            run: RunConfig::default(),
            supervisor: SupervisorSection::default(),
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
        let mut c: Self = toml::from_str(text)?;
        let over: toml::Value = toml::from_str(text)?;
        c.derive_stream_step(&Self::default(), &over);
        Ok(c)
    }

    /// On the streaming interface the tracker's step is what the robot covers in one
    /// period at `$SPEED` (`plant.speed_mm_s × plant.stream_period_s`) unless `law.step_mm`
    /// is set: the point-to-point default of 14 mm every 4 ms would ask for 3 500 mm/s
    /// (issue #12; the plant keeps its speed limit whatever the step).
    ///
    /// Likewise the turn: unless `law.max_turn_per_step_deg` or `law.paced_turns` is set, a
    /// stream's turn per step is what the wrist turns in a period (`plant.rotation_deg_s ×
    /// plant.stream_period_s`, 1.2° at 300°/s and 4 ms) and the turns are paced (the step
    /// shrinks while the crack turns faster than that): a setpoint's heading was otherwise
    /// asked for up to 25° a period, 6 250°/s, which the wrist cannot give, and the scan
    /// line trailed the crack out of view at a 60° kink.
    fn derive_stream_step(&mut self, base: &Self, over: &toml::Value) {
        /// The speed of a coast on a stream (mm/s): see `law.coast_step_mm`.
        const COAST_SPEED_MM_S: f64 = 300.0;
        if self.plant.interface != Interface::Streaming
            || base.plant.interface == Interface::Streaming
        {
            return;
        }
        let law = over.get("law");
        let set = |key: &str| law.and_then(|l| l.get(key)).is_some();
        let d = LawConfig::default();
        if !set("step_mm") && base.law.step_mm == d.step_mm {
            self.law.step_mm = self.plant.speed_mm_s * self.plant.stream_period_s;
        }
        if !set("max_turn_per_step_deg")
            && !set("paced_turns")
            && base.law.max_turn_per_step_deg == d.max_turn_per_step_deg
            && !base.law.paced_turns
        {
            self.law.max_turn_per_step_deg = self.plant.rotation_deg_s * self.plant.stream_period_s;
            self.law.paced_turns = true;
            // Paced, the slowdown is a floor: down to a fifth of the speed while the wrist
            // catches up (chosen on the development seeds 1–200: 0.5, 0.2, 0.1 and 0.05
            // completed 192, 197, 186 and 186 of them).
            if !set("turn_slowdown") && base.law.turn_slowdown == d.turn_slowdown {
                self.law.turn_slowdown = 0.2;
            }
            // And while coasting, a step of 300 mm/s × the period: the sensor's 33 Hz then
            // samples the road every 9 mm of travel, as on the point-to-point plant the
            // coast and the corner sweep were designed on, not every 27 mm (session 17:
            // development seeds 1–1 000 and 2001–3 000, 7 runs lost → 4; every one of
            // the 7 a kink within a lookahead of the crack's end).
            if !set("coast_step_mm") && base.law.coast_step_mm == d.coast_step_mm {
                self.law.coast_step_mm =
                    (COAST_SPEED_MM_S * self.plant.stream_period_s).min(self.law.step_mm);
            }
        }
    }

    /// A named starting point: `default` or `report-gmf`.
    pub fn preset(name: &str) -> Result<Self, ConfigFileError> {
        match name {
            "default" => Ok(Self::default()),
            "report-gmf" => Ok(Self::report_gmf()),
            other => Err(ConfigFileError::UnknownPreset(other.to_string())),
        }
    }

    /// This configuration with the keys of a TOML document laid over it, key by key.
    pub fn with_toml(&self, text: &str) -> Result<Self, ConfigFileError> {
        let mut base = toml::Value::try_from(self)?;
        let over: toml::Value = toml::from_str(text)?;
        merge(&mut base, over.clone());
        let mut c: Self = base.try_into()?;
        c.derive_stream_step(self, &over);
        Ok(c)
    }

    /// The controller's configuration: its own sections, the sensor where `[scan]` mounts
    /// it, and the motion limits of `[slide]` and `[run]`.
    pub fn rps(&self) -> RpsConfig {
        RpsConfig {
            law: self.law,
            supervisor: self.supervisor,
            mount: SensorMount {
                lookahead_mm: self.scan.lookahead_mm,
                fov_mm: self.scan.fov_mm,
            },
            limits: MotionLimits {
                monotonic_tolerance_mm: self.slide.monotonic_tolerance_mm,
                end_tolerance_mm: self.run.end_tolerance_mm,
                slide_min_mm: self.slide.min_mm,
                slide_max_mm: self.slide.max_mm,
                arc_radius_mm: self.slide.arc_radius_mm,
            },
            ..RpsConfig::default()
        }
    }

    /// The supervisor's configuration (App. G, §4.8); the error names the key.
    pub fn supervisor_config(&self) -> Result<SupervisorConfig, ConfigError> {
        self.rps().supervisor_config()
    }

    /// Every setting a run depends on, checked once before anything is created or moves;
    /// the error names the key and the range.
    pub fn check(&self) -> Result<(), ConfigError> {
        let (sc, d, f, p, t, sl, r, v, pl, icu) = (
            &self.scan,
            &self.detector,
            &self.filter,
            &self.plant,
            &self.timing,
            &self.slide,
            &self.run,
            &self.vss,
            &self.planner,
            &self.icu,
        );
        let (min_points, max_points) = (
            acsm_core::detector::MIN_POINTS as f64,
            acsm_core::detector::MAX_POINTS as f64,
        );
        ConfigError::ranges(&[
            ("scan.fov_mm", sc.fov_mm, 4.0, 500.0, "4 to 500 mm"),
            (
                "scan.points",
                sc.points as f64,
                min_points,
                max_points,
                "16 to 1024 points",
            ),
            ("scan.rate_hz", sc.rate_hz, 0.1, 1000.0, "0.1 to 1000 Hz"),
            (
                "scan.lookahead_mm",
                sc.lookahead_mm,
                0.0,
                500.0,
                "0 to 500 mm",
            ),
            (
                "scan.roughness_mm",
                sc.roughness_mm,
                0.0,
                10.0,
                "0 to 10 mm",
            ),
            (
                "scan.correlation_mm",
                sc.correlation_mm,
                0.01,
                100.0,
                "0.01 to 100 mm",
            ),
            ("scan.noise_mm", sc.noise_mm, 0.0, 10.0, "0 to 10 mm"),
            (
                "scan.dropout",
                sc.dropout,
                0.0,
                1.0,
                "a probability, 0 to 1",
            ),
            ("scan.wall_mm", sc.wall_mm, 0.0, 50.0, "0 to 50 mm"),
            (
                "scan.overband_mm",
                sc.overband_mm,
                0.0,
                500.0,
                "0 to 500 mm",
            ),
            (
                "scan.overband_height_mm",
                sc.overband_height_mm,
                0.0,
                50.0,
                "0 to 50 mm",
            ),
            (
                "scan.second_crack_mm",
                sc.second_crack_mm,
                -500.0,
                500.0,
                "−500 to 500 mm",
            ),
            (
                "scan.second_crack_scale",
                sc.second_crack_scale,
                0.0,
                10.0,
                "0 to 10",
            ),
            (
                "scan.paint_mm",
                sc.paint_mm,
                -500.0,
                500.0,
                "−500 to 500 mm",
            ),
            (
                "scan.paint_height_mm",
                sc.paint_height_mm,
                0.0,
                50.0,
                "0 to 50 mm",
            ),
            (
                "scan.step_at_mm",
                sc.step_at_mm,
                -500.0,
                500.0,
                "−500 to 500 mm",
            ),
            ("scan.step_mm", sc.step_mm, -100.0, 100.0, "−100 to 100 mm"),
            ("scan.cross_slope", sc.cross_slope, -0.5, 0.5, "−0.5 to 0.5"),
            ("scan.roll_deg", sc.roll_deg, -45.0, 45.0, "−45 to 45°"),
            (
                "scan.range_offset_mm",
                sc.range_offset_mm,
                -100.0,
                100.0,
                "−100 to 100 mm",
            ),
            ("scan.bow_mm", sc.bow_mm, -10.0, 10.0, "−10 to 10 mm"),
            ("scan.blur_mm", sc.blur_mm, 0.0, 10.0, "0 to 10 mm"),
            (
                "scan.tine_spacing_mm",
                sc.tine_spacing_mm,
                5.0,
                100.0,
                "5 to 100 mm",
            ),
            (
                "scan.tine_width_mm",
                sc.tine_width_mm,
                0.5,
                20.0,
                "0.5 to 20 mm",
            ),
            (
                "scan.tine_depth_mm",
                sc.tine_depth_mm,
                0.0,
                20.0,
                "0 to 20 mm",
            ),
            ("scan.tine_deg", sc.tine_deg, -180.0, 180.0, "−180 to 180°"),
            (
                "scan.occlusion_deg",
                sc.occlusion_deg,
                -80.0,
                80.0,
                "−80 to 80° (0 = none)",
            ),
            ("scan.quantum_mm", sc.quantum_mm, 0.0, 10.0, "0 to 10 mm"),
            (
                "scan.dropout_run",
                sc.dropout_run,
                1.0,
                1000.0,
                "1 to 1000 points",
            ),
            ("scan.spikes", sc.spikes, 0.0, 100.0, "0 to 100 per profile"),
            (
                "scan.spike_points",
                sc.spike_points as f64,
                1.0,
                64.0,
                "1 to 64 points",
            ),
            ("scan.spike_mm", sc.spike_mm, 0.0, 100.0, "0 to 100 mm"),
            ("detector.min_score", d.min_score, 0.0, 1000.0, "0 to 1000"),
            (
                "detector.min_floor_margin",
                d.min_floor_margin,
                0.0,
                10.0,
                "0 to 10",
            ),
            (
                "detector.min_depth_rms",
                d.min_depth_rms,
                0.0,
                100.0,
                "0 to 100",
            ),
            (
                "detector.spike_points",
                d.spike_points as f64,
                0.0,
                8.0,
                "0 to 8 points",
            ),
            (
                "detector.edge_factor",
                d.edge_factor,
                0.1,
                100.0,
                "0.1 to 100",
            ),
            (
                "detector.min_depth_sigma",
                d.min_depth_sigma,
                0.0,
                100.0,
                "0 to 100",
            ),
            (
                "detector.min_depth_mm",
                d.min_depth_mm,
                0.0,
                100.0,
                "0 to 100 mm",
            ),
            (
                "detector.min_width_mm",
                d.min_width_mm,
                0.0,
                500.0,
                "0 to 500 mm",
            ),
            (
                "detector.max_width_mm",
                d.max_width_mm,
                d.min_width_mm,
                500.0,
                "at least detector.min_width_mm, at most 500 mm",
            ),
            ("filter.order", f.order as f64, 1.0, 8.0, "1 to 8"),
            (
                "filter.cutoff_hz",
                f.cutoff_hz,
                0.01,
                sc.rate_hz / 2.0 * 0.999,
                "above 0, below half of scan.rate_hz (Nyquist)",
            ),
            ("filter.ripple_db", f.ripple_db, 0.01, 10.0, "0.01 to 10 dB"),
            (
                "plant.speed_mm_s",
                p.speed_mm_s,
                1.0,
                5000.0,
                "1 to 5000 mm/s",
            ),
            (
                "plant.accel_mm_s2",
                p.accel_mm_s2,
                1.0,
                100_000.0,
                "1 to 100000 mm/s²",
            ),
            (
                "plant.rotation_deg_s",
                p.rotation_deg_s,
                1.0,
                10_000.0,
                "1 to 10000 °/s",
            ),
            (
                "plant.natural_frequency_rad_s",
                p.natural_frequency_rad_s,
                1.0,
                10_000.0,
                "1 to 10000 rad/s",
            ),
            ("plant.damping", p.damping, 0.01, 10.0, "0.01 to 10"),
            (
                "plant.max_pending_moves",
                p.max_pending_moves as f64,
                1.0,
                64.0,
                "1 to 64 moves",
            ),
            (
                "plant.stream_period_s",
                p.stream_period_s,
                0.0005,
                0.1,
                "0.0005 to 0.1 s",
            ),
            ("plant.dt_s", p.dt_s, 1e-5, 0.01, "1e-5 to 0.01 s"),
            ("plant.dead_time_s", p.dead_time_s, 0.0, 1.0, "0 to 1 s"),
            ("timing.baud", t.baud, 50.0, 10_000_000.0, "50 to 1e7 baud"),
            (
                "timing.bits_per_byte",
                t.bits_per_byte,
                7.0,
                13.0,
                "7 to 13 bits",
            ),
            (
                "timing.lss_processing_s",
                t.lss_processing_s,
                0.0,
                1.0,
                "0 to 1 s",
            ),
            (
                "timing.controller_compute_s",
                t.controller_compute_s,
                0.0,
                1.0,
                "0 to 1 s",
            ),
            (
                "slide.min_mm",
                sl.min_mm,
                -100_000.0,
                100_000.0,
                "-1e5 to 1e5 mm",
            ),
            (
                "slide.max_mm",
                sl.max_mm,
                sl.min_mm + 1.0,
                100_000.0,
                "more than slide.min_mm + 1 mm, at most 1e5 mm",
            ),
            (
                "slide.arc_radius_mm",
                sl.arc_radius_mm,
                1.0,
                100_000.0,
                "1 to 1e5 mm",
            ),
            (
                "slide.monotonic_tolerance_mm",
                sl.monotonic_tolerance_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
            (
                "run.start_offset_mm",
                r.start_offset_mm,
                -1000.0,
                1000.0,
                "-1000 to 1000 mm",
            ),
            (
                "run.timeout_factor",
                r.timeout_factor,
                0.1,
                1000.0,
                "0.1 to 1000",
            ),
            (
                "run.end_tolerance_mm",
                r.end_tolerance_mm,
                0.1,
                1000.0,
                "0.1 to 1000 mm",
            ),
            ("vss.tile_mm", v.tile_mm, 1.0, 1000.0, "1 to 1000 mm"),
            (
                "vss.grid_origin_mm[0]",
                v.grid_origin_mm[0],
                -1e5,
                1e5,
                "-1e5 to 1e5 mm",
            ),
            (
                "vss.grid_origin_mm[1]",
                v.grid_origin_mm[1],
                -1e5,
                1e5,
                "-1e5 to 1e5 mm",
            ),
            (
                "vss.direction_step_deg",
                v.direction_step_deg,
                0.1,
                90.0,
                "0.1 to 90 degrees",
            ),
            (
                "vss.voc_offset_mm[0]",
                v.voc_offset_mm[0],
                -1000.0,
                1000.0,
                "-1000 to 1000 mm",
            ),
            (
                "vss.voc_offset_mm[1]",
                v.voc_offset_mm[1],
                -1000.0,
                1000.0,
                "-1000 to 1000 mm",
            ),
            (
                "vss.voc_drift_mm_per_m",
                v.voc_drift_mm_per_m,
                -1000.0,
                1000.0,
                "-1000 to 1000 mm/m",
            ),
            (
                "vss.miss_probability",
                v.miss_probability,
                0.0,
                1.0,
                "a probability, 0 to 1",
            ),
            (
                "vss.speckle_probability",
                v.speckle_probability,
                0.0,
                1.0,
                "a probability, 0 to 1",
            ),
            (
                "planner.grow_tiles",
                pl.grow_tiles,
                0.0,
                100.0,
                "0 to 100 tiles",
            ),
            (
                "planner.spacing_mm",
                pl.spacing_mm,
                1.0,
                1000.0,
                "1 to 1000 mm",
            ),
            (
                "planner.workspace_x_mm[0]",
                pl.workspace_x_mm[0],
                -1e5,
                1e5,
                "-1e5 to 1e5 mm",
            ),
            (
                "planner.workspace_x_mm[1]",
                pl.workspace_x_mm[1],
                pl.workspace_x_mm[0] + 1.0,
                1e5,
                "more than planner.workspace_x_mm[0] + 1 mm",
            ),
            (
                "planner.workspace_y_mm",
                pl.workspace_y_mm,
                1.0,
                1e5,
                "1 to 1e5 mm",
            ),
            (
                "planner.skip_mm",
                pl.skip_mm,
                0.0,
                10_000.0,
                "0 to 10000 mm",
            ),
            (
                "planner.max_skips",
                pl.max_skips as f64,
                0.0,
                1000.0,
                "0 to 1000",
            ),
            ("icu.baud", icu.baud, 50.0, 10_000_000.0, "50 to 1e7 baud"),
            ("icu.compute_s", icu.compute_s, 0.0, 100.0, "0 to 100 s"),
        ])?;
        v.histogram.validate()?;
        v.bar.validate()?;
        v.camera.check()?;
        v.voc.check()?;
        if v.source == crate::vss::VssSource::Image {
            // The image's tiles are 32 pixels: the grid must be too.
            let image_tile = acsm_vss::TILE_PX as f64 * v.camera.pixel_mm;
            ConfigError::check(
                "vss.tile_mm",
                v.tile_mm,
                "32 × vss.camera.pixel_mm with source = \"image\" (50.8 mm by default)",
                |t| (t - image_tile).abs() < 1e-6,
            )?;
        }
        for c in &v.false_cracks {
            for p in c {
                ConfigError::ranges(&[
                    ("vss.false_cracks (x)", p[0], -1e5, 1e5, "-1e5 to 1e5 mm"),
                    ("vss.false_cracks (y)", p[1], -1e5, 1e5, "-1e5 to 1e5 mm"),
                ])?;
            }
        }
        self.rps().check()
    }

    /// The slide's limits of `[slide]` (App. F).
    pub fn slide_limits(&self) -> acsm_core::kinematics::SlideLimits {
        let s = &self.slide;
        acsm_core::kinematics::SlideLimits {
            min_mm: s.min_mm,
            max_mm: s.max_mm,
            arc_radius_mm: s.arc_radius_mm,
            monotonic_tolerance_mm: s.monotonic_tolerance_mm,
        }
    }

    /// The LSS PC's pipeline: the detector, the filter, and saturation at the edge of the
    /// field of view (§3.3.3).
    pub fn pipeline(&self) -> acsm_lss::PipelineConfig {
        acsm_lss::PipelineConfig {
            detector: self.detector,
            filter: self.filter_spec(),
            saturation_mm: self.scan.fov_mm / 2.0,
        }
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
    /// The controller's dead time: a move (or setpoint) issued reaches the interpolator
    /// this long after it is taken (s; 0 in the defaults — the report gives no figure —
    /// and what `acsm identify` measures on a real robot's log).
    pub dead_time_s: f64,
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
            dead_time_s: 0.0,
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
                .to_string()
                .contains("sped")
        );
        assert!(SimConfig::preset("nope").is_err());
        // The default file round-trips.
        let text = toml::to_string(&SimConfig::default()).unwrap();
        assert_eq!(SimConfig::from_toml(&text).unwrap(), SimConfig::default());
    }

    #[test]
    fn the_streaming_step_is_speed_times_period_unless_set() {
        let c = SimConfig::default()
            .with_toml("[plant]\ninterface = \"streaming\"\nspeed_mm_s = 894\n")
            .unwrap();
        assert!((c.law.step_mm - 894.0 * 0.004).abs() < 1e-12);
        // The wrist's turn in a period, paced, down to a fifth of the speed.
        assert!((c.law.max_turn_per_step_deg - 300.0 * 0.004).abs() < 1e-12);
        assert!(c.law.paced_turns && c.law.turn_slowdown == 0.2);
        let c =
            SimConfig::from_toml("[plant]\ninterface = \"streaming\"\nstream_period_s = 0.028\n")
                .unwrap();
        assert!((c.law.step_mm - 400.0 * 0.028).abs() < 1e-12);
        let c = SimConfig::default()
            .with_toml("[plant]\ninterface = \"streaming\"\n[law]\nstep_mm = 2.5\n")
            .unwrap();
        assert_eq!(c.law.step_mm, 2.5);
        // Point to point keeps the tracker's own step.
        let c = SimConfig::default()
            .with_toml("[plant]\nspeed_mm_s = 900\n")
            .unwrap();
        assert_eq!(c.law.step_mm, LawConfig::default().step_mm);
    }
    #[test]
    fn the_controllers_defaults_are_the_simulations() {
        // `acsm follow` with no config file runs what `acsm sim` runs.
        assert_eq!(SimConfig::default().rps(), RpsConfig::default());
    }

    #[test]
    fn damping_is_the_reports() {
        assert!((PlantConfig::default().damping - 0.275).abs() < 1e-12);
    }
}
