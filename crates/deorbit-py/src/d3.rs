//! D3 dart attitude bindings: the simulation (nested dict mirroring `D3AttitudeConfig`, SI, in;
//! series arrays + summary out), the dart's mass properties and aerodynamic torque at given boom
//! lengths, and the aerodynamic stability altitude. Defaults and checks are the core's.

use crate::arrays::rows;
use crate::errors::{config_error, to_py};
use crate::progress::run_with_progress;
use deorbit_core::limits::check_at;
use deorbit_core::sim::d3::run::velocity_aligned_quat;
use deorbit_core::sim::d3::stability::StabilityPoint;
use deorbit_core::sim::d3::{
    simulate_d3_attitude, D3AttitudeConfig, D3AttitudeDefaults, StabilitySweep,
};
use deorbit_core::spacecraft::dart::{Dart, DartConfig, DartState, N_BOOMS};
use deorbit_core::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn dart_state(lengths_m: [f64; N_BOOMS], dart: Option<&Bound<'_, PyAny>>) -> PyResult<DartState> {
    let cfg: DartConfig = match dart {
        Some(d) => pythonize::depythonize(d).map_err(|e| config_error("dart config", e))?,
        None => DartConfig::default(),
    };
    let model = Dart::new(cfg).map_err(to_py)?;
    model.state(&lengths_m).map_err(to_py)
}

/// The defaults of every section but the orbit, as a nested dict (the core's).
#[pyfunction]
fn d3_attitude_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    pythonize::pythonize(py, &D3AttitudeDefaults::default())
        .map_err(|e| config_error("d3 defaults", e))
}

/// The defaults of the stability sweep (the core's `StabilitySweep`, SI), as a dict.
#[pyfunction]
fn d3_stability_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    pythonize::pythonize(py, &StabilitySweep::default())
        .map_err(|e| config_error("d3 stability defaults", e))
}

/// Mass (kg), inertia about the CoM (kg m², body), CoM from the bus centre (m), principal moments
/// (ascending) and the minimum axis, at boom lengths (m: +x, +y, −x, −y).
#[pyfunction]
#[pyo3(signature = (lengths_m, dart=None))]
fn d3_dart_properties<'py>(
    py: Python<'py>,
    lengths_m: [f64; N_BOOMS],
    dart: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = dart_state(lengths_m, dart)?;
    let j = s.mass.inertia_kg_m2();
    let out = PyDict::new(py);
    out.set_item("mass_kg", s.mass.mass_kg())?;
    let rows_j: Vec<[f64; 3]> = (0..3).map(|i| [j[(i, 0)], j[(i, 1)], j[(i, 2)]]).collect();
    out.set_item("inertia_kg_m2", rows_j)?;
    out.set_item("com_m", <[f64; 3]>::from(s.com_m))?;
    out.set_item("principal_moments_kg_m2", s.mass.principal_moments_kg_m2())?;
    out.set_item("min_inertia_axis", <[f64; 3]>::from(s.min_inertia_axis()))?;
    Ok(out)
}

/// Aerodynamic force (N) and torque about the CoM (N m), body axes, of the facet model.
#[pyfunction]
#[pyo3(signature = (lengths_m, v_rel_body_m_s, density_kg_m3, dart=None))]
fn d3_aero_force_torque(
    lengths_m: [f64; N_BOOMS],
    v_rel_body_m_s: [f64; 3],
    density_kg_m3: f64,
    dart: Option<&Bound<'_, PyAny>>,
) -> PyResult<([f64; 3], [f64; 3])> {
    check_at("density_kg_m3", "d3.aero.density_kg_m3", density_kg_m3).map_err(to_py)?;
    for (i, v) in v_rel_body_m_s.iter().enumerate() {
        check_at(&format!("v_rel_body_m_s[{i}]"), "d3.aero.v_rel_m_s", *v).map_err(to_py)?;
    }
    let s = dart_state(lengths_m, dart)?;
    let (f, t) = s.aero_force_torque_body(&Vector3::from(v_rel_body_m_s), density_kg_m3);
    Ok((f.into(), t.into()))
}

/// The stability sweep: `config` is the core's `StabilitySweep` as a dict (SI; every key optional,
/// the defaults and checks are the core's). Returns the peak torques at each altitude and their
/// crossover (SI: m, rad, N m).
#[pyfunction]
fn d3_stability<'py>(py: Python<'py>, config: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let sweep: StabilitySweep =
        pythonize::depythonize(config).map_err(|e| config_error("d3 stability sweep", e))?;
    let res = sweep.run().map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("crossover_altitude_m", res.crossover_altitude_m)?;
    out.set_item("peak_alpha_rad", res.peak_alpha_rad)?;
    out.set_item(
        "peak_restoring_torque_per_q_m3",
        res.peak_restoring_torque_per_q_m3,
    )?;
    let col = |f: fn(&StabilityPoint) -> f64| res.points.iter().map(f).collect::<Vec<f64>>();
    for (k, f) in [
        (
            "altitudes_m",
            (|p| p.altitude_m) as fn(&StabilityPoint) -> f64,
        ),
        ("density_kg_m3", |p| p.density_kg_m3),
        ("aero_peak_N_m", |p| p.aero_peak_N_m),
        ("gravity_gradient_peak_N_m", |p| p.gravity_gradient_peak_N_m),
    ] {
        out.set_item(k, PyArray1::from_vec(py, col(f)))?;
    }
    Ok(out)
}

/// Quaternion (scalar last, GCRF → body) with +z on `v`, +y toward the zenith, turned by
/// `offset_rad` about body x.
#[pyfunction]
#[pyo3(signature = (r_gcrf_m, v_gcrf_m_s, offset_rad=0.0))]
fn d3_velocity_aligned_quaternion(
    r_gcrf_m: [f64; 3],
    v_gcrf_m_s: [f64; 3],
    offset_rad: f64,
) -> PyResult<[f64; 4]> {
    deorbit_core::limits::check_state("r_gcrf_m", &r_gcrf_m, "v_gcrf_m_s", &v_gcrf_m_s)
        .map_err(to_py)?;
    check_at("offset_rad", "d3.velocity_aligned.offset_rad", offset_rad).map_err(to_py)?;
    let q = velocity_aligned_quat(
        &Vector3::from(r_gcrf_m),
        &Vector3::from(v_gcrf_m_s),
        offset_rad,
    )
    .map_err(to_py)?;
    Ok([q[0], q[1], q[2], q[3]])
}

/// Runs the D3 attitude simulation; `progress(fraction)` is called now and then (with the GIL).
#[pyfunction]
#[pyo3(signature = (config, progress=None))]
fn d3_attitude_simulate<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: D3AttitudeConfig =
        pythonize::depythonize(config).map_err(|e| config_error("d3_attitude config", e))?;
    cfg.validate().map_err(to_py)?;
    let res = run_with_progress(py, progress, |cb| simulate_d3_attitude(&cfg, cb))?;
    let s = &res.series;
    let series = PyDict::new(py);
    series.set_item("t_s", PyArray1::from_slice(py, &s.t_s))?;
    series.set_item("r_gcrf_m", rows(py, &s.r_gcrf_m)?)?;
    series.set_item("v_gcrf_m_s", rows(py, &s.v_gcrf_m_s)?)?;
    series.set_item("quaternion", rows(py, &s.quaternion)?)?;
    series.set_item("omega_body_rad_s", rows(py, &s.omega_body_rad_s)?)?;
    series.set_item("boom_lengths_m", rows(py, &s.boom_lengths_m)?)?;
    series.set_item("dipole_A_m2", rows(py, &s.dipole_A_m2)?)?;
    for (k, v) in [
        ("velocity_error_deg", &s.velocity_error_deg),
        ("nadir_error_deg", &s.nadir_error_deg),
        ("altitude_m", &s.altitude_m),
        ("density_kg_m3", &s.density_kg_m3),
        ("aero_torque_N_m", &s.aero_torque_N_m),
        (
            "gravity_gradient_torque_N_m",
            &s.gravity_gradient_torque_N_m,
        ),
        ("magnetic_torque_N_m", &s.magnetic_torque_N_m),
        ("torquer_power_W", &s.torquer_power_W),
    ] {
        series.set_item(k, PyArray1::from_slice(py, v))?;
    }
    // the core's summary as it is (field names, SI)
    let summary =
        pythonize::pythonize(py, &res.summary).map_err(|e| config_error("d3 summary", e))?;
    let out = PyDict::new(py);
    out.set_item("series", series)?;
    out.set_item("summary", summary)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(d3_attitude_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(d3_attitude_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(d3_dart_properties, m)?)?;
    m.add_function(wrap_pyfunction!(d3_aero_force_torque, m)?)?;
    m.add_function(wrap_pyfunction!(d3_stability, m)?)?;
    m.add_function(wrap_pyfunction!(d3_stability_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(d3_velocity_aligned_quaternion, m)?)?;
    Ok(())
}
