//! Python bindings of the ACSM control core and simulator: a thin layer — numpy in, slices
//! to the Rust crates, numpy out; errors become `ValueError` (bad input) or `OSError` (files).
//! The Python package is `acsm` (`python/acsm`), this extension `acsm._acsm`.

use acsm_core::detector::{Detection, DetectorConfig, Method, detect};
use acsm_core::filter::{Biquad, FilterKind, LowpassSpec, Sos, SosState, design};
use acsm_core::geometry::Pose;
use acsm_core::kinematics::{
    ArmConfig, Joints, Scara, SlideLimits, SlideMove, SlideSolver as CoreSlide, Workspace,
};
use acsm_core::law::{
    PathTracker as CoreTracker, ReportGains, ReportLaw as CoreReport, TrackState, TrackerConfig,
};
use acsm_lss::Crack;
use acsm_sim::config::SimConfig;
use acsm_sim::sim::{NoRecorder, Summary, run};
use acsm_sim::sweep::RunSpec;
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2,
    PyReadonlyArray3,
};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn sos_array<'py>(py: Python<'py>, sos: &Sos) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = sos
        .sections()
        .iter()
        .map(|q| vec![q.b[0], q.b[1], q.b[2], 1.0, q.a[0], q.a[1]])
        .collect();
    PyArray2::from_vec2(py, &rows).expect("rows of six")
}

/// Chebyshev type I low-pass as an (n, 6) SOS array, like `scipy.signal.cheby1(order,
/// ripple_db, cutoff_hz, fs=fs, output='sos')`.
#[pyfunction]
fn cheby1_sos<'py>(
    py: Python<'py>,
    order: usize,
    ripple_db: f64,
    cutoff_hz: f64,
    fs: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let spec = LowpassSpec {
        kind: FilterKind::Chebyshev1 { ripple_db },
        order,
        cutoff_hz,
        sample_rate_hz: fs,
    };
    Ok(sos_array(py, &design(&spec).map_err(value_error)?))
}

/// Butterworth low-pass as an (n, 6) SOS array, like `scipy.signal.butter(..., output='sos')`.
#[pyfunction]
fn butter_sos<'py>(
    py: Python<'py>,
    order: usize,
    cutoff_hz: f64,
    fs: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let spec = LowpassSpec {
        kind: FilterKind::Butterworth,
        order,
        cutoff_hz,
        sample_rate_hz: fs,
    };
    Ok(sos_array(py, &design(&spec).map_err(value_error)?))
}

/// The cascade of an (n, 6) SOS array (a0 = 1), checked.
fn sos_from(sos: &PyReadonlyArray2<'_, f64>) -> PyResult<Sos> {
    let a = sos.as_array();
    if a.ncols() != 6 {
        return Err(value_error(format!(
            "sos must have 6 columns, not {}",
            a.ncols()
        )));
    }
    let mut sections = Vec::with_capacity(a.nrows());
    for (k, row) in a.rows().into_iter().enumerate() {
        if !row.iter().all(|v| v.is_finite()) {
            return Err(value_error(format!("section {k}: {row} is not finite")));
        }
        if (row[3] - 1.0).abs() > 1e-12 {
            return Err(value_error(format!(
                "section {k}: a0 is {}, must be 1",
                row[3]
            )));
        }
        sections.push(Biquad {
            b: [row[0], row[1], row[2]],
            a: [row[4], row[5]],
        });
    }
    Sos::from_sections(&sections).ok_or_else(|| {
        value_error(format!(
            "{} sections; at most {}",
            sections.len(),
            acsm_core::filter::MAX_SECTIONS
        ))
    })
}

/// The rows of `x` ((rows, n), each filtered alone from its own state `zi` (rows, sections,
/// 2), zeros if none): `(y, zf)`. The array handling of `acsm.sosfilt` (casts, any stride,
/// `axis`) is numpy's, in the Python wrapper.
#[pyfunction]
#[pyo3(signature = (sos, x, zi=None))]
fn _sosfilt_rows<'py>(
    py: Python<'py>,
    sos: PyReadonlyArray2<'py, f64>,
    x: PyReadonlyArray2<'py, f64>,
    zi: Option<PyReadonlyArray3<'py, f64>>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>)> {
    let s = sos_from(&sos)?;
    let n_sec = s.sections().len();
    let x = x.as_array();
    let (rows, n) = x.dim();
    let zi = zi.map(|z| z.as_array().to_owned());
    if let Some(z) = &zi {
        if z.dim() != (rows, n_sec, 2) {
            return Err(value_error(format!(
                "zi has shape {:?}; these sections and x need {:?}",
                z.dim(),
                (rows, n_sec, 2)
            )));
        }
    }
    let mut y = numpy::ndarray::Array2::<f64>::zeros((rows, n));
    let mut zf = numpy::ndarray::Array3::<f64>::zeros((rows, n_sec, 2));
    for r in 0..rows {
        let mut st = SosState::new();
        if let Some(z) = &zi {
            let mut init = [[0.0; 2]; acsm_core::filter::MAX_SECTIONS];
            for k in 0..n_sec {
                init[k] = [z[(r, k, 0)], z[(r, k, 1)]];
            }
            st = SosState::from_sections(&init[..n_sec]);
        }
        for (out, &v) in y.row_mut(r).iter_mut().zip(x.row(r).iter()) {
            *out = s.process(&mut st, v);
        }
        for (k, d) in st.sections(n_sec).iter().enumerate() {
            zf[(r, k, 0)] = d[0];
            zf[(r, k, 1)] = d[1];
        }
    }
    Ok((
        PyArray2::from_owned_array(py, y),
        PyArray3::from_owned_array(py, zf),
    ))
}

/// The initial state for a step response at steady state, like `scipy.signal.sosfilt_zi`:
/// (sections, 2); multiply by the first sample to start at rest on it.
#[pyfunction]
fn sosfilt_zi<'py>(
    py: Python<'py>,
    sos: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let s = sos_from(&sos)?;
    let n_sec = s.sections().len();
    let mut st = SosState::new();
    s.settle(&mut st, 1.0);
    let mut z = numpy::ndarray::Array2::<f64>::zeros((n_sec, 2));
    for (k, d) in st.sections(n_sec).iter().enumerate() {
        z[(k, 0)] = d[0];
        z[(k, 1)] = d[1];
    }
    Ok(PyArray2::from_owned_array(py, z))
}

/// The LSS crack detector on one profile (NaN = dropped point). Returns a dict with
/// `offset_mm`, `width_mm`, `depth_mm`, `confidence`, `score`, `roughness_mm`, or None for
/// no crack. Conventions in `acsm_core::detector` (and the `.pyi`).
#[pyfunction]
#[pyo3(signature = (heights, spacing_mm, method=None, edge_factor=None, min_depth_sigma=None,
    min_score=None, min_depth_mm=None, min_width_mm=None, max_width_mm=None, spike_points=None,
    min_floor_margin=None, fold=None))]
#[allow(clippy::too_many_arguments)]
fn detect_crack<'py>(
    py: Python<'py>,
    heights: PyReadonlyArray1<'py, f64>,
    spacing_mm: f64,
    method: Option<&str>,
    edge_factor: Option<f64>,
    min_depth_sigma: Option<f64>,
    min_score: Option<f64>,
    min_depth_mm: Option<f64>,
    min_width_mm: Option<f64>,
    max_width_mm: Option<f64>,
    spike_points: Option<u32>,
    min_floor_margin: Option<f64>,
    fold: Option<u32>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let h: Vec<f32> = heights
        .as_slice()
        .map_err(value_error)?
        .iter()
        .map(|&v| v as f32)
        .collect();
    let mut cfg = DetectorConfig::default();
    if let Some(m) = method {
        cfg.method = match m {
            "groove" => Method::Groove,
            "gradient" => Method::Gradient,
            "report" => Method::Report,
            other => {
                return Err(PyValueError::new_err(format!(
                    "method {other:?}: expected 'groove', 'gradient' or 'report'"
                )));
            }
        };
    }
    for (slot, v) in [
        (&mut cfg.edge_factor, edge_factor),
        (&mut cfg.min_depth_sigma, min_depth_sigma),
        (&mut cfg.min_score, min_score),
        (&mut cfg.min_depth_mm, min_depth_mm),
        (&mut cfg.min_width_mm, min_width_mm),
        (&mut cfg.max_width_mm, max_width_mm),
        (&mut cfg.min_floor_margin, min_floor_margin),
    ] {
        if let Some(v) = v {
            *slot = v;
        }
    }
    if let Some(k) = spike_points {
        cfg.spike_points = k;
    }
    if let Some(k) = fold {
        cfg.fold = k;
    }
    match detect(&cfg, &h, spacing_mm).map_err(value_error)? {
        Detection::NoCrack(_) => Ok(None),
        Detection::Crack(c) => {
            let d = PyDict::new(py);
            d.set_item("offset_mm", c.offset_mm)?;
            d.set_item("width_mm", c.width_mm)?;
            d.set_item("depth_mm", c.depth_mm)?;
            d.set_item("confidence", c.confidence)?;
            d.set_item("score", c.score)?;
            d.set_item("roughness_mm", c.roughness_mm)?;
            Ok(Some(d))
        }
    }
}

#[pyclass]
struct ReportLaw(CoreReport);

#[pymethods]
impl ReportLaw {
    #[new]
    #[pyo3(signature = (preset="gmf", phi0_deg=0.0, least_squares_points=0))]
    fn new(preset: &str, phi0_deg: f64, least_squares_points: usize) -> PyResult<Self> {
        let mut g = match preset {
            "gmf" => ReportGains::GMF,
            "adept" => ReportGains::ADEPT,
            other => {
                return Err(value_error(format!(
                    "unknown preset {other:?}; presets: gmf, adept"
                )));
            }
        };
        if least_squares_points >= 2 {
            g.orientation = acsm_core::law::Orientation::LeastSquares {
                points: least_squares_points,
            };
        }
        Ok(Self(CoreReport::new(g, phi0_deg)))
    }

    /// Next target `(x_mm, y_mm, heading_deg)` from the pose and the LSS offset (None = no crack).
    fn step(
        &mut self,
        x_mm: f64,
        y_mm: f64,
        heading_deg: f64,
        offset_mm: Option<f64>,
    ) -> (f64, f64, f64) {
        let t = self
            .0
            .step(&Pose::new(x_mm, y_mm, heading_deg.to_radians()), offset_mm);
        (t.x_mm, t.y_mm, t.heading_rad.to_degrees())
    }
}

/// Our path-memory tracker (scan line `lookahead_mm` ahead of the tool).
#[pyclass]
struct PathTracker(CoreTracker);

#[pymethods]
impl PathTracker {
    #[new]
    #[pyo3(signature = (x_mm, y_mm, heading_deg, lookahead_mm=50.0, step_mm=14.0))]
    fn new(x_mm: f64, y_mm: f64, heading_deg: f64, lookahead_mm: f64, step_mm: f64) -> Self {
        let cfg = TrackerConfig {
            lookahead_mm,
            step_mm,
            ..TrackerConfig::default()
        };
        Self(CoreTracker::new(
            cfg,
            &Pose::new(x_mm, y_mm, heading_deg.to_radians()),
        ))
    }

    /// One cycle: the pose `(x_mm, y_mm, heading_deg)` the profile was taken at, the offset
    /// (None = no crack), the last commanded target. Returns `(x_mm, y_mm, heading_deg, state)`.
    fn step(
        &mut self,
        sensed_at: (f64, f64, f64),
        offset_mm: Option<f64>,
        commanded: (f64, f64, f64),
    ) -> (f64, f64, f64, String) {
        let p = |t: (f64, f64, f64)| Pose::new(t.0, t.1, t.2.to_radians());
        let s = self.0.step(&p(sensed_at), offset_mm, &p(commanded));
        let state = match s.state {
            TrackState::Following => "following",
            TrackState::Coasting { .. } => "coasting",
            TrackState::Turning { .. } => "turning",
            TrackState::Lost => "lost",
        };
        (
            s.target.x_mm,
            s.target.y_mm,
            s.target.heading_rad.to_degrees(),
            state.into(),
        )
    }
}

fn arm_config(name: &str) -> PyResult<ArmConfig> {
    match name {
        "left" => Ok(ArmConfig::Left),
        "right" => Ok(ArmConfig::Right),
        other => Err(value_error(format!(
            "arm configuration {other:?}: left or right"
        ))),
    }
}

/// A-510 forward kinematics: joints (rad) → `(x_mm, y_mm, heading_rad)` in the base frame.
#[pyfunction]
fn scara_forward(shoulder_rad: f64, elbow_rad: f64, wrist_rad: f64) -> (f64, f64, f64) {
    Scara::default().forward(&Joints {
        shoulder_rad,
        elbow_rad,
        wrist_rad,
    })
}

/// A-510 inverse kinematics: `(shoulder, elbow, wrist)` in rad; ValueError when out of reach.
#[pyfunction]
#[pyo3(signature = (x_mm, y_mm, heading_rad, config="right"))]
fn scara_inverse(
    x_mm: f64,
    y_mm: f64,
    heading_rad: f64,
    config: &str,
) -> PyResult<(f64, f64, f64)> {
    let j = Scara::default()
        .inverse(x_mm, y_mm, heading_rad, arm_config(config)?)
        .map_err(value_error)?;
    Ok((j.shoulder_rad, j.elbow_rad, j.wrist_rad))
}

fn move_dict<'py>(py: Python<'py>, m: &SlideMove) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("slide_mm", m.slide_mm)?;
    d.set_item(
        "config",
        if m.config == ArmConfig::Left {
            "left"
        } else {
            "right"
        },
    )?;
    d.set_item(
        "joints_rad",
        (
            m.joints.shoulder_rad,
            m.joints.elbow_rad,
            m.joints.wrist_rad,
        ),
    )?;
    Ok(d)
}

/// The App. F slide solver: `start` a path, then `step` through its points.
#[pyclass]
struct SlideSolver(CoreSlide);

#[pymethods]
impl SlideSolver {
    #[new]
    #[pyo3(signature = (min_mm=-615.0, max_mm=615.0, arc_radius_mm=561.0, monotonic_tolerance_mm=2.0))]
    fn new(
        min_mm: f64,
        max_mm: f64,
        arc_radius_mm: f64,
        monotonic_tolerance_mm: f64,
    ) -> PyResult<Self> {
        acsm_core::config::ConfigError::ranges(&[
            ("min_mm", min_mm, -1e5, 1e5, "-1e5 to 1e5 mm"),
            (
                "max_mm",
                max_mm,
                min_mm + 1.0,
                1e5,
                "more than min_mm + 1 mm, at most 1e5 mm",
            ),
            ("arc_radius_mm", arc_radius_mm, 1.0, 1e5, "1 to 1e5 mm"),
            (
                "monotonic_tolerance_mm",
                monotonic_tolerance_mm,
                0.0,
                1000.0,
                "0 to 1000 mm",
            ),
        ])
        .map_err(value_error)?;
        Ok(Self(CoreSlide::new(
            Scara::default(),
            SlideLimits {
                min_mm,
                max_mm,
                arc_radius_mm,
                monotonic_tolerance_mm,
            },
        )))
    }
    fn start<'py>(
        &mut self,
        py: Python<'py>,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        move_dict(
            py,
            &self.0.start(x_mm, y_mm, heading_rad).map_err(value_error)?,
        )
    }
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        x_mm: f64,
        y_mm: f64,
        heading_rad: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        move_dict(
            py,
            &self.0.step(x_mm, y_mm, heading_rad).map_err(value_error)?,
        )
    }

    /// Where world point (x, y) lies in this slide's workspace (Fig E.3): "arc", "rear",
    /// "b-left", "b-right" (region B, one configuration only), "a" (region A) or "outside".
    fn region(&self, x_mm: f64, y_mm: f64) -> &'static str {
        use acsm_core::kinematics::{ArmConfig, Region};
        match Workspace::new(self.0.arm, self.0.limits).region(x_mm, y_mm) {
            Region::Arc => "arc",
            Region::Rear => "rear",
            Region::B(ArmConfig::Left) => "b-left",
            Region::B(ArmConfig::Right) => "b-right",
            Region::A => "a",
            Region::Outside => "outside",
        }
    }

    /// A whole path, an (n, 2) array of x_mm, y_mm, checked against the workspace before
    /// anything moves (issue #12): length_mm, reachable_mm and stop (None, or where and why
    /// the robot would stop: vertex, x_mm, y_mm, along_mm, why).
    #[pyo3(signature = (vertices, spacing_mm=5.0))]
    fn check_path<'py>(
        &self,
        py: Python<'py>,
        vertices: PyReadonlyArray2<'py, f64>,
        spacing_mm: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let a = vertices.as_array();
        if a.ncols() != 2 || a.nrows() < 2 {
            return Err(value_error(format!(
                "vertices must be an (n, 2) array with n >= 2 of x_mm, y_mm; got {:?}",
                a.shape()
            )));
        }
        if !(spacing_mm.is_finite() && (0.1..=1000.0).contains(&spacing_mm)) {
            return Err(value_error(format!(
                "spacing_mm = {spacing_mm}: 0.1 to 1000 mm"
            )));
        }
        if let Some(k) = a.iter().position(|v| !v.is_finite()) {
            return Err(value_error(format!(
                "vertices row {}: not a finite number",
                k / 2
            )));
        }
        let pts: Vec<(f64, f64)> = a.rows().into_iter().map(|r| (r[0], r[1])).collect();
        let r =
            Workspace::new(self.0.arm, self.0.limits).check_path(pts.iter().copied(), spacing_mm);
        let d = PyDict::new(py);
        d.set_item("length_mm", r.length_mm)?;
        d.set_item("reachable_mm", r.reachable_mm)?;
        match r.stop {
            None => d.set_item("stop", py.None())?,
            Some(st) => {
                let s = PyDict::new(py);
                s.set_item("vertex", st.vertex)?;
                s.set_item("x_mm", st.x_mm)?;
                s.set_item("y_mm", st.y_mm)?;
                s.set_item("along_mm", st.along_mm)?;
                s.set_item("why", st.error.to_string())?;
                d.set_item("stop", s)?;
            }
        }
        Ok(d)
    }
}

fn config_from(preset: &str, config: Option<&str>) -> PyResult<SimConfig> {
    let base = SimConfig::preset(preset).map_err(value_error)?;
    match config {
        Some(text) => base.with_toml(text).map_err(value_error),
        None => Ok(base),
    }
}

/// A crack given as a CSV path or an `(n, 2..4)` array.
fn crack_from(c: &Bound<'_, PyAny>) -> PyResult<Crack> {
    if let Ok(path) = c.extract::<std::path::PathBuf>() {
        return match Crack::read_csv_file(&path) {
            Ok(c) => Ok(c),
            Err(e @ acsm_lss::CrackLoadError::Io { .. }) => Err(PyOSError::new_err(e.to_string())),
            Err(e) => Err(value_error(e)),
        };
    }
    let a: PyReadonlyArray2<f64> = c.extract().map_err(|_| {
        value_error(
            "crack must be a CSV path or an (n, 2..4) array of x_mm, y_mm[, width_mm[, depth_mm]]",
        )
    })?;
    let a = a.as_array();
    if !(2..=4).contains(&a.ncols()) {
        return Err(value_error(format!(
            "crack array has {} columns; 2 to 4",
            a.ncols()
        )));
    }
    let rows: Vec<(f64, f64, f64, f64)> = a
        .rows()
        .into_iter()
        .map(|r| {
            (
                r[0],
                r[1],
                if r.len() > 2 { r[2] } else { 6.0 },
                if r.len() > 3 { r[3] } else { 10.0 },
            )
        })
        .collect();
    Crack::try_from_rows(&rows).map_err(value_error)
}

fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("completed", s.completed)?;
    d.set_item("rms_offset_mm", s.rms_offset_mm)?;
    d.set_item("max_offset_mm", s.max_offset_mm)?;
    d.set_item("lost_events", s.lost_events)?;
    d.set_item("searches", s.searches)?;
    d.set_item("searching_s", s.searching_s)?;
    d.set_item("duration_s", s.duration_s)?;
    d.set_item("mean_speed_mm_s", s.mean_speed_mm_s)?;
    d.set_item("crack_length_mm", s.crack_length_mm)?;
    d.set_item("reachable_mm", s.reachable_mm)?;
    d.set_item("workspace_exit", s.workspace_exit.as_deref())?;
    d.set_item("cycles", s.cycles)?;
    d.set_item("end_reason", s.end.to_string())?;
    d.set_item("end_code", s.end.code())?;
    d.set_item("law", &s.law)?;
    d.set_item("profiles", s.profiles)?;
    d.set_item("followed_mm", s.followed_mm)?;
    d.set_item("plant_steps", s.plant_steps)?;
    d.set_item("mode", s.mode)?;
    d.set_item("paths_received", s.paths_received)?;
    d.set_item("centrings", s.centrings)?;
    d.set_item("icu_messages", s.icu_messages)?;
    Ok(d)
}

/// `mode`, if given, is 1, 2 or 3; not given, the configuration's `[supervisor] mode` holds
/// (issue #14: a default of 2 silently overrode it).
fn check_mode(mode: Option<u8>) -> PyResult<()> {
    match mode {
        Some(m) if !(1..=3).contains(&m) => {
            Err(value_error(format!("mode {m}: modes are 1, 2 and 3")))
        }
        _ => Ok(()),
    }
}

/// Runs `acsm sim` in-process: returns `(summary, series)`, the summary with the fields of
/// `--summary-json` and the series as numpy arrays (`t_s`, `x_mm`, `y_mm`, `heading_rad`,
/// `true_offset_mm`, `heading_error_rad`). The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (crack=None, scenario=None, mode=None, seed=1, config=None, preset="default"))]
fn simulate<'py>(
    py: Python<'py>,
    crack: Option<&Bound<'py, PyAny>>,
    scenario: Option<&str>,
    mode: Option<u8>,
    seed: u64,
    config: Option<&str>,
    preset: &str,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    check_mode(mode)?;
    let base = config_from(preset, config)?;
    let (crack, cfg) = match (crack, scenario) {
        (Some(_), Some(_)) => return Err(value_error("give crack or scenario, not both")),
        (Some(c), None) => {
            let mut cfg = base;
            if let Some(m) = mode {
                cfg.supervisor.mode = m;
            }
            (crack_from(c)?, cfg)
        }
        (None, name) => RunSpec {
            scenario: name.unwrap_or("wandering"),
            seed,
            mode,
            base: &base,
        }
        .prepare()
        .map_err(value_error)?,
    };
    cfg.check().map_err(value_error)?;
    let out = py
        .detach(|| run(&crack, &cfg, seed, &mut NoRecorder))
        .map_err(value_error)?;
    let series = PyDict::new(py);
    let s = out.series;
    series.set_item("t_s", PyArray1::from_vec(py, s.t_s))?;
    series.set_item("x_mm", PyArray1::from_vec(py, s.x_mm))?;
    series.set_item("y_mm", PyArray1::from_vec(py, s.y_mm))?;
    series.set_item("heading_rad", PyArray1::from_vec(py, s.heading_rad))?;
    series.set_item("true_offset_mm", PyArray1::from_vec(py, s.true_offset_mm))?;
    series.set_item(
        "heading_error_rad",
        PyArray1::from_vec(py, s.heading_error_rad),
    )?;
    Ok((summary_dict(py, &out.summary)?, series))
}

/// Runs a scenario for each seed in Rust threads with the GIL released; `progress(done,
/// total)` is called from this thread as runs finish. Returns the summaries in seed order.
#[pyfunction]
#[pyo3(signature = (seeds, scenario="rough", config=None, preset="default", threads=None, progress=None, mode=None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    seeds: Vec<u64>,
    scenario: &str,
    config: Option<&str>,
    preset: &str,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    mode: Option<u8>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    check_mode(mode)?;
    let cfg = config_from(preset, config)?;
    cfg.check().map_err(value_error)?;
    acsm_sim::scenario::build(scenario, 0).map_err(value_error)?;
    let threads = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()))
        .max(1);
    let total = seeds.len();
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let summaries = std::thread::scope(|scope| -> PyResult<_> {
        let worker = scope.spawn(|| {
            acsm_sim::sweep::sweep(&cfg, scenario, &seeds, mode, threads, &done, &cancel)
        });
        // Wait without the GIL; report progress with it. An exception in the callback (or
        // Ctrl-C raised there) stops the workers before their next run.
        let mut reported = usize::MAX;
        while !worker.is_finished() {
            let now = py.detach(|| {
                std::thread::sleep(std::time::Duration::from_millis(20));
                done.load(Ordering::Acquire)
            });
            let checked = py.check_signals().and_then(|()| match &progress {
                Some(cb) if now != reported => {
                    reported = now;
                    cb.call1((now, total)).map(|_| ())
                }
                _ => Ok(()),
            });
            if let Err(e) = checked {
                cancel.store(true, Ordering::Relaxed);
                let _ = worker.join();
                return Err(e);
            }
        }
        if let Some(cb) = &progress {
            if reported != total {
                cb.call1((total, total))?;
            }
        }
        Ok(worker.join().expect("the sweep does not panic"))
    })?;
    summaries
        .map_err(value_error)?
        .iter()
        .map(|s| summary_dict(py, s))
        .collect()
}

/// A log's columns and where it is cut short, if it is (GIL released): `OSError` if it
/// cannot be read, `ValueError` if it is not an MCAP file of JSON messages.
/// A log read whole: one cut short is a ValueError that says how to recover it.
fn read_whole_log(py: Python<'_>, path: &std::path::Path) -> PyResult<acsm_sim::log::Columns> {
    let (cols, cut) = read_log(py, path)?;
    match cut {
        None => Ok(cols),
        Some(cut) => Err(value_error(format!(
            "{}: {cut}; `acsm log recover` rewrites it as a complete file",
            path.display()
        ))),
    }
}

fn read_log(
    py: Python<'_>,
    path: &std::path::Path,
) -> PyResult<(acsm_sim::log::Columns, Option<acsm_sim::log::Cut>)> {
    py.detach(|| acsm_sim::log::read_columns_whole(path))
        .map_err(|e| match e {
            acsm_sim::log::ReadError::Io(io) => {
                PyOSError::new_err(format!("{}: {io}", path.display()))
            }
            other => value_error(format!("{}: {other}", path.display())),
        })
}

/// An `acsm sim --mcap` log as numpy columns: `{topic: {field: array}}` (numbers only, nested
/// fields joined with dots, `log_time_s` added; a field a message lacks is NaN). A file cut
/// short (a killed run) gives what is whole, with a `RuntimeWarning` saying where it stops.
#[pyfunction]
fn read_mcap<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let (cols, cut) = read_log(py, &path)?;
    if let Some(cut) = cut {
        let msg = std::ffi::CString::new(format!(
            "{}: {cut}; `acsm log recover` rewrites it as a complete file",
            path.display()
        ))
        .unwrap_or_default();
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyRuntimeWarning>(),
            &msg,
            1,
        )?;
    }
    let out = PyDict::new(py);
    for (topic, fields) in cols {
        let d = PyDict::new(py);
        for (k, v) in fields {
            d.set_item(k, PyArray1::from_vec(py, v))?;
        }
        out.set_item(topic, d)?;
    }
    Ok(out)
}

/// Bring-up (§4.7.4, `acsm lss-spectrum`): the spectrum of a log's raw LSS offsets while
/// following and the filter it calls for. Returns `freq_hz`, `psd_mm2_hz` (arrays),
/// `sample_hz`, `samples`, `noise_floor_mm2_hz`, `signal_edge_hz`, `cutoff_hz`, `order`,
/// `rejection_at_hz`, `rejection_db` and `filter_toml` (a `[filter]` section).
#[pyfunction]
#[pyo3(signature = (path, rejection_db=40.0))]
fn lss_spectrum<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    rejection_db: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let cols = read_whole_log(py, &path)?;
    let (s, r) = acsm_sim::spectrum::of_log(&cols, rejection_db)
        .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
    let d = PyDict::new(py);
    d.set_item("freq_hz", PyArray1::from_slice(py, &s.freq_hz))?;
    d.set_item("psd_mm2_hz", PyArray1::from_slice(py, &s.psd_mm2_hz))?;
    d.set_item("sample_hz", s.sample_hz)?;
    d.set_item("samples", s.samples)?;
    d.set_item("noise_floor_mm2_hz", r.noise_floor_mm2_hz)?;
    d.set_item("signal_edge_hz", r.signal_edge_hz)?;
    d.set_item("cutoff_hz", r.cutoff_hz)?;
    d.set_item("order", r.order)?;
    d.set_item("rejection_at_hz", r.rejection_at_hz)?;
    d.set_item("rejection_db", r.rejection_db)?;
    d.set_item("filter_toml", r.toml())?;
    Ok(d)
}

/// Bring-up (§4.4.1, §4.7.1, `acsm identify`): the plant model fitted to a log's issued
/// moves and measured poses. Returns `speed_mm_s`, `accel_mm_s2`, `natural_frequency_rad_s`,
/// `damping`, `dead_time_s`, `max_pending_moves`, `rms_residual_mm`, `commands`, `poses`,
/// `evaluations`, `move_times_s` (distance mm → s) and `plant_toml` (a `[plant]` section).
/// What is not fitted comes from `preset` and `config` (TOML text).
#[pyfunction]
#[pyo3(signature = (path, preset="default", config=None))]
fn identify_plant<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    preset: &str,
    config: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use acsm_sim::identify;
    let base = config_from(preset, config)?.plant;
    let cols = read_whole_log(py, &path)?;
    let rec = identify::of_log(&cols);
    let fit = py
        .detach(|| identify::identify(&rec, &base))
        .map_err(|e| value_error(format!("{}: {e}", path.display())))?;
    let d = PyDict::new(py);
    d.set_item("speed_mm_s", fit.speed_mm_s)?;
    d.set_item("accel_mm_s2", fit.accel_mm_s2)?;
    d.set_item("natural_frequency_rad_s", fit.natural_frequency_rad_s)?;
    d.set_item("damping", fit.damping)?;
    d.set_item("dead_time_s", fit.dead_time_s)?;
    d.set_item("max_pending_moves", fit.max_pending_moves)?;
    d.set_item("rms_residual_mm", fit.rms_residual_mm)?;
    d.set_item("commands", fit.commands)?;
    d.set_item("poses", fit.poses)?;
    d.set_item("evaluations", fit.evaluations)?;
    let plant = fit.plant(&base);
    let times = PyDict::new(py);
    for dist in [2.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
        times.set_item(dist, identify::move_time_s(&plant, dist))?;
    }
    d.set_item("move_times_s", times)?;
    d.set_item("plant_toml", fit.toml())?;
    Ok(d)
}

/// The report's comparison of sensors on the App. A plant (§5.1): one run of `sensor`
/// ("force", "absolute", "relative") on `path` ("yx" or "kink"), in inches. Returns
/// `t_s`, `x_in`, `y_in`, `error_in`, `heading_error_rad` arrays and `overshoot`,
/// `settling_s`, `rms_in`.
#[pyfunction]
#[pyo3(signature = (sensor, path="yx", steps=120, speed_in_s=5.0))]
fn compare_sensor<'py>(
    py: Python<'py>,
    sensor: &str,
    path: &str,
    steps: usize,
    speed_in_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use acsm_sim::compare::{Sensor, path as report_path, simulate as run_sensor};
    let s = match sensor {
        "force" => Sensor::Force,
        "absolute" => Sensor::AbsoluteProximity,
        "relative" | "lss" => Sensor::RelativeProximity,
        other => {
            return Err(value_error(format!(
                "unknown sensor {other:?}: force, absolute or relative"
            )));
        }
    };
    let crack = report_path(path)
        .ok_or_else(|| value_error(format!("unknown path {path:?}: yx or kink")))?;
    let t = run_sensor(
        &crack,
        s,
        acsm_core::geometry::Point::new(0.0, 1.0),
        0.754,
        speed_in_s,
        steps,
    );
    let d = PyDict::new(py);
    d.set_item("t_s", PyArray1::from_vec(py, t.t_s))?;
    d.set_item("x_in", PyArray1::from_vec(py, t.x_in))?;
    d.set_item("y_in", PyArray1::from_vec(py, t.y_in))?;
    d.set_item("error_in", PyArray1::from_vec(py, t.error_in))?;
    d.set_item(
        "heading_error_rad",
        PyArray1::from_vec(py, t.heading_error_rad),
    )?;
    d.set_item("overshoot", t.overshoot)?;
    d.set_item("settling_s", t.settling_s)?;
    d.set_item("rms_in", t.rms_in)?;
    Ok(d)
}

/// The built-in scenario names.
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    acsm_sim::scenario::SCENARIOS
        .iter()
        .map(|s| s.name)
        .collect()
}

/// The VSS camera's image of a road (issue #13): a built-in road by name or a road/crack
/// CSV file, rendered at 1/16 in pixels — `(lines, pixels)` uint8, lines along the lane. The
/// buffer moves into numpy (no copy). With `x_mm` and `lines`, only that stretch.
#[pyfunction]
#[pyo3(signature = (road=None, seed=1, config=None, preset="default", x_mm=None, lines=None))]
fn render_road<'py>(
    py: Python<'py>,
    road: Option<&Bound<'py, PyAny>>,
    seed: u64,
    config: Option<&str>,
    preset: &str,
    x_mm: Option<f64>,
    lines: Option<usize>,
) -> PyResult<(Bound<'py, PyArray2<u8>>, Bound<'py, PyDict>)> {
    use acsm_lss::world::Road;
    let cfg = config_from(preset, config)?;
    cfg.check().map_err(value_error)?;
    let road = match road {
        None => Road::scenario("lane", seed).expect("a built-in road"),
        Some(road) => road_from(road, seed)?,
    };
    let cam = &cfg.vss.camera;
    let frame = match (x_mm, lines) {
        (None, None) => py.detach(|| acsm_sim::camera::render(&road, cam, seed)),
        (x, n) => {
            let x = x.unwrap_or(0.0);
            if !x.is_finite() {
                return Err(value_error(format!("x_mm {x} is not finite")));
            }
            let n = n.unwrap_or(((road.length_mm - x) / cam.pixel_mm).max(0.0) as usize);
            if n == 0 || n > 1 << 20 {
                return Err(value_error(format!("lines {n}: 1 to {}", 1 << 20)));
            }
            let origin =
                acsm_core::geometry::Point::new(x, -(cam.pixels as f64) * cam.pixel_mm / 2.0);
            py.detach(|| acsm_sim::camera::render_window(&road, cam, seed, origin, n, cam.pixels))
        }
    };
    let truth = acsm_sim::camera::truth_tiles(&road, &frame);
    let info = PyDict::new(py);
    info.set_item("pixel_mm", frame.pixel_mm)?;
    info.set_item("x0_mm", frame.origin.x)?;
    info.set_item("y0_mm", frame.origin.y)?;
    info.set_item("truth", tiles_dict(py, &truth, &frame)?)?;
    let (lines, width) = (frame.lines, frame.width);
    let arr = PyArray1::from_vec(py, frame.pixels)
        .reshape([lines, width])
        .map_err(value_error)?;
    Ok((arr, info))
}

/// A built-in road by name, or a road/crack CSV file.
fn road_from(road: &Bound<'_, PyAny>, seed: u64) -> PyResult<acsm_lss::world::Road> {
    use acsm_lss::world::Road;
    if let Ok(name) = road.extract::<String>() {
        match Road::scenario(&name, seed) {
            Some(r) => Ok(r),
            None if std::path::Path::new(&name).exists() => road_file(&name),
            None => {
                return Err(value_error(format!(
                    "no built-in road {name:?} (one of {}) and no such file",
                    Road::SCENARIOS.join(", ")
                )));
            }
        }
    } else {
        let path: std::path::PathBuf = road
            .extract()
            .map_err(|_| value_error("road must be a built-in road's name or a CSV path"))?;
        road_file(&path)
    }
}

fn road_file(path: impl AsRef<std::path::Path>) -> PyResult<acsm_lss::world::Road> {
    match acsm_lss::world::Road::read_csv_file(path.as_ref()) {
        Ok(r) => Ok(r),
        Err(e @ acsm_lss::CrackLoadError::Io { .. }) => Err(PyOSError::new_err(e.to_string())),
        Err(e) => Err(value_error(e)),
    }
}

/// Tiles as a dict of arrays: `i` (along), `j` (across), `direction` (0‥7 of 22.5°), and
/// the tile centres `x_mm`, `y_mm` on the road.
fn tiles_dict<'py>(
    py: Python<'py>,
    t: &acsm_vss::TileDirections,
    frame: &acsm_sim::camera::Frame,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut i, mut j, mut d, mut x, mut y) = (vec![], vec![], vec![], vec![], vec![]);
    for b in 0..t.across {
        for a in 0..t.along {
            if let Some(n) = t.get(a, b) {
                let c = frame.tile_centre(a, b);
                i.push(a as i64);
                j.push(b as i64);
                d.push(n);
                x.push(c.x);
                y.push(c.y);
            }
        }
    }
    let out = PyDict::new(py);
    out.set_item("i", PyArray1::from_vec(py, i))?;
    out.set_item("j", PyArray1::from_vec(py, j))?;
    out.set_item("direction", PyArray1::from_vec(py, d))?;
    out.set_item("x_mm", PyArray1::from_vec(py, x))?;
    out.set_item("y_mm", PyArray1::from_vec(py, y))?;
    Ok(out)
}

/// The crack tiles of a camera image (`(lines, pixels)` uint8, any strides): the report's
/// histogram detector or the bar filter, thresholds from `config`'s `[vss.histogram]` /
/// `[vss.bar]`. `x0_mm`, `y0_mm` and `pixel_mm` place the tile centres on the road.
#[pyfunction]
#[pyo3(signature = (image, detector="histogram", config=None, preset="default", x0_mm=0.0, y0_mm=None, pixel_mm=None))]
#[allow(clippy::too_many_arguments)]
fn vss_tiles<'py>(
    py: Python<'py>,
    image: PyReadonlyArray2<'py, u8>,
    detector: &str,
    config: Option<&str>,
    preset: &str,
    x0_mm: f64,
    y0_mm: Option<f64>,
    pixel_mm: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_from(preset, config)?;
    cfg.check().map_err(value_error)?;
    let a = image.as_array();
    let (lines, width) = a.dim();
    if lines < acsm_vss::TILE_PX || width < acsm_vss::TILE_PX {
        return Err(value_error(format!(
            "an image of {lines} × {width} pixels holds no 32 × 32 tile"
        )));
    }
    let pixels: Vec<u8> = a.iter().copied().collect();
    let img = acsm_vss::Image::new(&pixels, width, lines).map_err(value_error)?;
    let found = match detector {
        "histogram" => py.detach(|| acsm_vss::histogram::detect(&img, &cfg.vss.histogram)),
        "bar" => py.detach(|| acsm_vss::bar::detect(&img, &cfg.vss.bar)),
        other => {
            return Err(value_error(format!(
                "detector {other:?}: \"histogram\" (the report's) or \"bar\""
            )));
        }
    }
    .map_err(value_error)?;
    let px = pixel_mm.unwrap_or(cfg.vss.camera.pixel_mm);
    if !(px.is_finite() && px > 0.0 && x0_mm.is_finite()) {
        return Err(value_error("pixel_mm must be positive and x0_mm finite"));
    }
    let frame = acsm_sim::camera::Frame {
        width,
        lines,
        pixels: Vec::new(),
        pixel_mm: px,
        origin: acsm_core::geometry::Point::new(
            x0_mm,
            y0_mm.unwrap_or(-(cfg.vss.camera.pixels as f64) * px / 2.0),
        ),
    };
    tiles_dict(py, &found, &frame)
}

/// What Modes 1 and 3 start from (issue #13): the camera's image of the tile grid over
/// the workspace for a crack or scenario, the tiles `[vss] detector` finds in it (with
/// `[vss] source = "image"`; the emulated output otherwise), the true tiles, and the path
/// the ICU plans from them — or why it plans none. Robot frame, mm.
#[pyfunction]
#[pyo3(signature = (crack=None, scenario=None, seed=1, config=None, preset="default"))]
fn vss_plan<'py>(
    py: Python<'py>,
    crack: Option<&Bound<'py, PyAny>>,
    scenario: Option<&str>,
    seed: u64,
    config: Option<&str>,
    preset: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let base = config_from(preset, config)?;
    let (crack, cfg) = match (crack, scenario) {
        (Some(_), Some(_)) => return Err(value_error("give crack or scenario, not both")),
        (Some(c), None) => (crack_from(c)?, base),
        (None, name) => RunSpec {
            scenario: name.unwrap_or("wandering"),
            seed,
            mode: None,
            base: &base,
        }
        .prepare()
        .map_err(value_error)?,
    };
    cfg.check().map_err(value_error)?;
    let acsm_sim::vss::View {
        frame,
        map,
        found,
        truth,
    } = py.detach(|| acsm_sim::vss::view(&crack, &[], &cfg.vss, seed));
    let out = PyDict::new(py);
    out.set_item("tiles", tiles_dict(py, &found, &frame)?)?;
    out.set_item("truth", tiles_dict(py, &truth, &frame)?)?;
    out.set_item("pixel_mm", frame.pixel_mm)?;
    out.set_item("x0_mm", frame.origin.x)?;
    out.set_item("y0_mm", frame.origin.y)?;
    let crack_xy: Vec<[f64; 2]> = crack
        .segments
        .iter()
        .map(|s| [s.a.x, s.a.y])
        .chain(crack.segments.last().map(|s| [s.b.x, s.b.y]))
        .collect();
    out.set_item(
        "crack_mm",
        PyArray2::from_vec2(py, &crack_xy.iter().map(|p| p.to_vec()).collect::<Vec<_>>())
            .map_err(value_error)?,
    )?;
    match acsm_icu::planner::plan(&map, &cfg.planner) {
        Ok(plan) => {
            let xy: Vec<Vec<f64>> = plan.points.iter().map(|p| vec![p.x, p.y]).collect();
            out.set_item(
                "path_mm",
                PyArray2::from_vec2(py, &xy).map_err(value_error)?,
            )?;
            out.set_item("plan_error", py.None())?;
        }
        Err(e) => {
            out.set_item("path_mm", numpy::PyArray2::<f64>::zeros(py, [0, 2], false))?;
            out.set_item("plan_error", e.to_string())?;
        }
    }
    let (lines, width) = (frame.lines, frame.width);
    let arr = PyArray1::from_vec(py, frame.pixels)
        .reshape([lines, width])
        .map_err(value_error)?;
    out.set_item("image", arr)?;
    Ok(out)
}

#[pymodule(gil_used = false)]
mod _acsm {
    #[pymodule_export]
    use super::{
        _sosfilt_rows, PathTracker, ReportLaw, SlideSolver, butter_sos, cheby1_sos, compare_sensor,
        detect_crack, identify_plant, lss_spectrum, read_mcap, render_road, scara_forward,
        scara_inverse, scenarios, simulate, sosfilt_zi, sweep, vss_plan, vss_tiles,
    };

    #[pymodule_export]
    #[allow(non_upper_case_globals)]
    const __version__: &str = env!("CARGO_PKG_VERSION");
}
