//! Mission bindings (`deorbit mission`): the steppable pieces the mission simulation drives with
//! the flight software in the loop — the P2 truth orbit (`MissionOrbit`), guidance generation
//! (`MissionGuidance`) and the EKF + LQR tracker (`MissionTracker`), the D3 dart attitude plant
//! (`DartAttitude`) and the B-dot law (`BDotLaw`). Configurations are the core's types as dicts
//! (`P2Config`, `D3AttitudeConfig`); checks are the core's. Vectors are 3-tuples, SI.

use crate::errors::{config_error, to_py};
use crate::p2::config_from_dict;
use crate::progress::run_with_progress;
use deorbit_core::gnc::bdot::BDot;
use deorbit_core::gnc::guidance::targeting::{great_circle_distance_m, GroundPoint};
use deorbit_core::limits;
use deorbit_core::sim::d3::D3AttitudeConfig;
use deorbit_core::sim::mission::score;
use deorbit_core::sim::mission::{
    checked_cb_from_boom_lengths, AttitudeStepper, Guidance, OrbitSample, OrbitStepper, Tracker,
};
use deorbit_core::sim::p2::run::start_altitude_m_with;
use deorbit_core::sim::p2::Target;
use deorbit_core::spacecraft::drag_device::DragDeviceConfig;
use deorbit_core::spacecraft::Magnetorquers;
use deorbit_core::Vector3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

type V3 = (f64, f64, f64);

fn v3(v: &Vector3) -> V3 {
    (v.x, v.y, v.z)
}

fn vec(v: V3) -> Vector3 {
    Vector3::new(v.0, v.1, v.2)
}

fn orbit_dict<'py>(py: Python<'py>, s: &OrbitSample) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t_s", s.t_s)?;
    d.set_item("r_gcrf_m", v3(&s.r_gcrf_m))?;
    d.set_item("v_gcrf_m_s", v3(&s.v_gcrf_m_s))?;
    d.set_item("altitude_m", s.altitude_m)?;
    d.set_item("lat_deg", s.lat_rad.to_degrees())?;
    d.set_item("lon_deg", s.lon_rad.to_degrees())?;
    d.set_item("sma_m", s.sma_m)?;
    d.set_item("density_error", s.density_error)?;
    d.set_item("stopped", s.stopped)?;
    Ok(d)
}

/// The truth orbit of a mission (the P2 closed loop's plant), advanced by chunks.
#[pyclass(name = "MissionOrbit", module = "deorbit._native", unsendable)]
pub struct PyMissionOrbit {
    inner: OrbitStepper,
}

#[pymethods]
impl PyMissionOrbit {
    /// `config`: a P2 configuration dict; a circular orbit at `altitude_m`; the truth
    /// environment spans `span_s` from the configuration's epoch.
    #[new]
    fn new(config: &Bound<'_, PyAny>, altitude_m: f64, span_s: f64) -> PyResult<Self> {
        let cfg = config_from_dict(config)?;
        Ok(PyMissionOrbit {
            inner: OrbitStepper::new(&cfg, altitude_m, span_s).map_err(to_py)?,
        })
    }

    /// Advances by `dt_s` with `cb_m2_kg` held; returns where the truth is.
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        dt_s: f64,
        cb_m2_kg: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = py
            .allow_threads(|| self.inner.advance(dt_s, cb_m2_kg))
            .map_err(to_py)?;
        orbit_dict(py, &s)
    }

    fn sample<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.sample();
        orbit_dict(py, &s)
    }

    /// A GPS solution (position, velocity) with the configured noise.
    fn gps(&mut self) -> (V3, V3) {
        let (r, v) = self.inner.gps();
        (v3(&r), v3(&v))
    }

    /// The truth's crossing of the de-orbit altitude: (t_s, lat_deg, lon_deg, r_gcrf_m) or None.
    fn crossing(&mut self) -> Option<(f64, f64, f64, V3)> {
        self.inner
            .crossing()
            .map(|(t, lat, lon, r)| (t, lat.to_degrees(), lon.to_degrees(), v3(&r)))
    }

    /// The onboard mean semi-major axis of a fix (one orbit of the guidance model averaged), m.
    fn mean_sma_m(&mut self, t_s: f64, r: V3, v: V3, cb_m2_kg: f64) -> PyResult<f64> {
        self.inner
            .mean_sma_m(t_s, &vec(r), &vec(v), cb_m2_kg)
            .map_err(to_py)
    }

    /// The truth's crossings scored as the P2 closed loop scores them, against the target
    /// (degrees, both or neither) and the guidance in force: `{"deorbit_altitude": ...,
    /// "final_altitude": ...}`, each None until crossed, else `{t_s, lat_rad, lon_rad,
    /// miss_target_m, miss_guidance_m, tracking_error_m}`.
    #[pyo3(signature = (guidance=None, target_lat_deg=None, target_lon_deg=None))]
    fn reentry_metrics<'py>(
        &mut self,
        py: Python<'py>,
        guidance: Option<PyRef<'_, PyMissionGuidance>>,
        target_lat_deg: Option<f64>,
        target_lon_deg: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let target = match (target_lat_deg, target_lon_deg) {
            (Some(lat), Some(lon)) => {
                limits::check_lat_lon_deg("target_lat_deg", lat, "target_lon_deg", lon)
                    .map_err(to_py)?;
                Some(Target {
                    lat_rad: lat.to_radians(),
                    lon_rad: lon.to_radians(),
                })
            }
            _ => None,
        };
        let m = self
            .inner
            .reentry_metrics(guidance.as_ref().map(|g| &g.inner), target.as_ref());
        pythonize::pythonize(py, &m).map_err(|e| config_error("reentry metrics", e))
    }

    /// Samples the tracking error now against `guidance` (m; None outside its track); the core
    /// keeps the largest.
    fn track_sample(&mut self, guidance: PyRef<'_, PyMissionGuidance>) -> Option<f64> {
        self.inner.track_sample(&guidance.inner)
    }

    /// The largest tracking error of the samples so far (m; 0 before any).
    #[getter]
    fn max_tracking_error_m(&self) -> f64 {
        self.inner.max_tracking_error().max_m
    }

    #[getter]
    fn t_s(&self) -> f64 {
        self.inner.t_s()
    }
}

/// One onboard guidance (generated, replayed on the control grid).
#[pyclass(name = "MissionGuidance", module = "deorbit._native", unsendable)]
pub struct PyMissionGuidance {
    inner: Guidance,
}

#[pymethods]
impl PyMissionGuidance {
    /// Generates a guidance at mission time `t_s` from a navigation fix to the target. `progress(fraction)`
    /// is called during the generation; an exception it raises (or Ctrl-C) ends the generation.
    #[new]
    #[pyo3(signature = (config, t_s, r, v, target_lat_deg, target_lon_deg, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        config: &Bound<'_, PyAny>,
        t_s: f64,
        r: V3,
        v: V3,
        target_lat_deg: f64,
        target_lon_deg: f64,
        progress: Option<PyObject>,
    ) -> PyResult<Self> {
        let cfg = config_from_dict(config)?;
        limits::check_lat_lon_deg(
            "target_lat_deg",
            target_lat_deg,
            "target_lon_deg",
            target_lon_deg,
        )
        .map_err(to_py)?;
        let target = Target {
            lat_rad: target_lat_deg.to_radians(),
            lon_rad: target_lon_deg.to_radians(),
        };
        let inner = run_with_progress(py, progress, |cb| {
            Guidance::generate_with(&cfg, t_s, &vec(r), &vec(v), target, cb)
        })?;
        Ok(PyMissionGuidance { inner })
    }

    /// Summary: start, re-entry (the replayed track's crossing of the de-orbit altitude), error
    /// to the target, convergence, compute time, the C_b profile.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let (t, lat, lon) = self.inner.reentry();
        let g = self.inner.result();
        d.set_item("start_s", self.inner.start_s())?;
        d.set_item("reentry_s", t)?;
        d.set_item("reentry_lat_deg", lat.to_degrees())?;
        d.set_item("reentry_lon_deg", lon.to_degrees())?;
        d.set_item("error_m", self.inner.error_m())?;
        d.set_item("converged", g.converged)?;
        d.set_item("compute_s", self.inner.compute_s)?;
        d.set_item("terminal_cb_m2_kg", g.terminal_cb_m2_kg)?;
        d.set_item(
            "profile",
            pythonize::pythonize(py, &g.profile).map_err(|e| config_error("guidance", e))?,
        )?;
        Ok(d)
    }

    fn position_at(&self, t_s: f64) -> Option<V3> {
        self.inner.position_at(t_s).map(|r| v3(&r))
    }

    fn cb_at(&self, t_s: f64) -> f64 {
        self.inner.cb_at(t_s)
    }
}

/// The EKF + LQR tracker along a guidance.
#[pyclass(name = "MissionTracker", module = "deorbit._native", unsendable)]
pub struct PyMissionTracker {
    inner: Tracker,
}

#[pymethods]
impl PyMissionTracker {
    /// A fresh tracker, or one that takes over `carry`'s covariance and density estimate.
    #[new]
    #[pyo3(signature = (config, carry=None))]
    fn new(
        config: &Bound<'_, PyAny>,
        carry: Option<PyRef<'_, PyMissionTracker>>,
    ) -> PyResult<Self> {
        let cfg = config_from_dict(config)?;
        let inner = Tracker::new(&cfg, carry.as_ref().map(|c| &c.inner)).map_err(to_py)?;
        Ok(PyMissionTracker { inner })
    }

    /// One control step: GPS fix in, C_b command out (`cb_actual_m2_kg`: the mean C_b the booms
    /// gave since the previous step).
    fn command<'py>(
        &mut self,
        py: Python<'py>,
        guidance: PyRef<'_, PyMissionGuidance>,
        t_s: f64,
        r: V3,
        v: V3,
        cb_actual_m2_kg: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let c = self
            .inner
            .command(&guidance.inner, t_s, &vec(r), &vec(v), cb_actual_m2_kg)
            .map_err(to_py)?;
        let d = PyDict::new(py);
        d.set_item("cb_guidance_m2_kg", c.cb_guidance_m2_kg)?;
        d.set_item("cb_command_m2_kg", c.cb_command_m2_kg)?;
        d.set_item("saturated", c.saturated)?;
        d.set_item("density_error_est", c.density_error_est)?;
        d.set_item("estimate", c.estimate.to_vec())?;
        d.set_item("past_guidance", c.past_guidance)?;
        Ok(d)
    }
}

/// The D3 dart's attitude plant (orbit + attitude), advanced with a held dipole and booms.
#[pyclass(name = "DartAttitude", module = "deorbit._native", unsendable)]
pub struct PyDartAttitude {
    inner: AttitudeStepper,
}

#[pymethods]
impl PyDartAttitude {
    /// `config`: a `d3_attitude` configuration dict (orbit, attitude, dart, control,
    /// simulation, environment); the environment spans `span_s`.
    #[new]
    fn new(config: &Bound<'_, PyAny>, span_s: f64) -> PyResult<Self> {
        let cfg: D3AttitudeConfig =
            pythonize::depythonize(config).map_err(|e| config_error("d3 attitude config", e))?;
        Ok(PyDartAttitude {
            inner: AttitudeStepper::new(&cfg, span_s).map_err(to_py)?,
        })
    }

    /// Advances by `dt_s`; returns (t_s, body rate rad/s, field body T, boom lengths m).
    #[allow(non_snake_case)]
    fn advance(
        &mut self,
        dt_s: f64,
        dipole_A_m2: V3,
        boom_lengths_m: [f64; 4],
    ) -> PyResult<(f64, V3, V3, [f64; 4])> {
        let s = self
            .inner
            .advance(dt_s, vec(dipole_A_m2), boom_lengths_m)
            .map_err(to_py)?;
        Ok((
            s.t_s,
            v3(&s.rate_body_rad_s),
            v3(&s.field_body_T),
            s.boom_lengths_m,
        ))
    }

    /// The sensors now: (t_s, body rate, field body T, boom lengths).
    fn sample(&self) -> (f64, V3, V3, [f64; 4]) {
        let s = self.inner.sample();
        (
            s.t_s,
            v3(&s.rate_body_rad_s),
            v3(&s.field_body_T),
            s.boom_lengths_m,
        )
    }
}

/// The core's B-dot law (finite difference of magnetometer samples, clipped by the torquers).
#[pyclass(name = "BDotLaw", module = "deorbit._native", unsendable)]
pub struct PyBDotLaw {
    inner: BDot,
}

#[pymethods]
impl PyBDotLaw {
    #[new]
    #[allow(non_snake_case)]
    fn new(gain: f64, period_s: f64, max_dipole_A_m2: f64) -> PyResult<Self> {
        let torquers = Magnetorquers::new(max_dipole_A_m2).map_err(to_py)?;
        Ok(PyBDotLaw {
            inner: BDot::new(gain, period_s, torquers).map_err(to_py)?,
        })
    }

    /// The dipole (A·m², body) for a new magnetometer sample (T, body).
    #[allow(non_snake_case)]
    fn dipole(&mut self, field_body_T: V3) -> V3 {
        v3(&self.inner.command(&vec(field_body_T)))
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    #[getter]
    fn gain(&self) -> f64 {
        self.inner.k
    }

    #[setter]
    fn set_gain(&mut self, gain: f64) -> PyResult<()> {
        self.inner.set_gain(gain).map_err(to_py)
    }
}

/// C_b of four booms of (possibly) different lengths (each a quarter of the device's area).
#[pyfunction]
#[pyo3(signature = (lengths_m, device=None))]
fn cb_from_boom_lengths_m2_kg(
    lengths_m: Vec<f64>,
    device: Option<&Bound<'_, PyAny>>,
) -> PyResult<f64> {
    let d: DragDeviceConfig = match device {
        Some(x) => pythonize::depythonize(x).map_err(|e| config_error("drag device", e))?,
        None => DragDeviceConfig::default(),
    };
    checked_cb_from_boom_lengths(&d, &lengths_m).map_err(to_py)
}

/// The targeting horizon of a P2 configuration: `orbit.altitude_m` if set, else the circular
/// altitude whose lifetime at mid C_b is `orbit.lifetime_s` under the guidance's model, m.
#[pyfunction]
fn p2_start_altitude_m(py: Python<'_>, config: &Bound<'_, PyAny>) -> PyResult<f64> {
    let cfg = config_from_dict(config)?;
    // Ctrl-C is checked between the search's trial propagations (a mission's start, ~0.7 s under load)
    run_with_progress(py, None, |progress| start_altitude_m_with(&cfg, progress))
}

/// Great-circle distance between two geodetic points (deg) on the mean Earth sphere, m.
#[pyfunction]
fn ground_distance_m(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> PyResult<f64> {
    limits::check_lat_lon_deg("lat1_deg", lat1_deg, "lon1_deg", lon1_deg).map_err(to_py)?;
    limits::check_lat_lon_deg("lat2_deg", lat2_deg, "lon2_deg", lon2_deg).map_err(to_py)?;
    let p = |lat: f64, lon: f64| GroundPoint {
        lat_rad: lat.to_radians(),
        lon_rad: lon.to_radians(),
    };
    Ok(great_circle_distance_m(
        &p(lat1_deg, lon1_deg),
        &p(lat2_deg, lon2_deg),
    ))
}

/// The mission success score's numbers (the core's `sim::mission::score`): `outcome` is the core's
/// `MissionOutcome` as a dict (km, deg; every key optional). Returns each item's score and the
/// total (percent).
#[pyfunction]
#[pyo3(signature = (outcome, rpm_weight_pct=score::RPM_WEIGHT_PCT, cb_tolerance_fraction=score::CB_TOLERANCE_FRACTION))]
fn mission_score<'py>(
    py: Python<'py>,
    outcome: &Bound<'py, PyAny>,
    rpm_weight_pct: f64,
    cb_tolerance_fraction: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let o: score::MissionOutcome =
        pythonize::depythonize(outcome).map_err(|e| config_error("mission outcome", e))?;
    let s = score::score(&o, rpm_weight_pct, cb_tolerance_fraction).map_err(to_py)?;
    pythonize::pythonize(py, &s).map_err(|e| config_error("mission score", e))
}

/// The mission score's weights and thresholds (the core's constants, by name).
#[pyfunction]
fn mission_score_constants(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for (k, v) in [
        ("CB_WEIGHT_PCT", score::CB_WEIGHT_PCT),
        ("INTERVAL_WEIGHT_PCT", score::INTERVAL_WEIGHT_PCT),
        ("RPM_WEIGHT_PCT", score::RPM_WEIGHT_PCT),
        (
            "RPM_WEIGHT_AS_PRINTED_PCT",
            score::RPM_WEIGHT_AS_PRINTED_PCT,
        ),
        ("VELOCITY_WEIGHT_PCT", score::VELOCITY_WEIGHT_PCT),
        ("NADIR_WEIGHT_PCT", score::NADIR_WEIGHT_PCT),
        ("ALIGNMENT_LIMIT_DEG", score::ALIGNMENT_LIMIT_DEG),
        ("RDV_START_KM", score::RDV_START_KM),
        ("RDV_STEP_KM", score::RDV_STEP_KM),
        ("RDV_MAX_PCT", score::RDV_MAX_PCT),
        ("TGT_START_KM", score::TGT_START_KM),
        ("TGT_STEP_KM", score::TGT_STEP_KM),
        ("TGT_MAX_PCT", score::TGT_MAX_PCT),
        ("TRACKING_PENALTY_PCT", score::TRACKING_PENALTY_PCT),
        ("CB_TOLERANCE_FRACTION", score::CB_TOLERANCE_FRACTION),
    ] {
        out.set_item(k, v)?;
    }
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(mission_score, m)?)?;
    m.add_function(wrap_pyfunction!(mission_score_constants, m)?)?;
    m.add_function(wrap_pyfunction!(ground_distance_m, m)?)?;
    m.add_function(wrap_pyfunction!(p2_start_altitude_m, m)?)?;
    m.add_class::<PyMissionOrbit>()?;
    m.add_class::<PyMissionGuidance>()?;
    m.add_class::<PyMissionTracker>()?;
    m.add_class::<PyDartAttitude>()?;
    m.add_class::<PyBDotLaw>()?;
    m.add_function(wrap_pyfunction!(cb_from_boom_lengths_m2_kg, m)?)?;
    Ok(())
}
