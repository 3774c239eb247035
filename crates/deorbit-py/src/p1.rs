//! P1 simulation binding: the nested configuration (plain dicts mirroring `P1Config`, SI units)
//! in, series arrays + summary dict out. Defaults and checks are the core's.

use crate::arrays::rows;
use crate::errors::{config_error, to_py};
use crate::progress::run_with_progress;
use deorbit_core::sim::p1::{simulate_p1, P1Config};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The core configuration of a dict (unknown keys, wrong types and bad values are errors).
pub fn config_from_dict(d: &Bound<'_, PyAny>) -> PyResult<P1Config> {
    let cfg: P1Config = pythonize::depythonize(d).map_err(|e| config_error("p1 config", e))?;
    cfg.validate().map_err(to_py)?;
    Ok(cfg)
}

/// The defaults of every P1 configuration section (the orbit excepted), as a nested dict.
#[pyfunction]
fn p1_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let e = deorbit_core::time::Epoch::from_iso("2018-01-01T00:00:00Z").map_err(to_py)?;
    let cfg = P1Config::new(deorbit_core::sim::InitialState {
        epoch: e,
        r_gcrf_m: [0.0; 3],
        v_gcrf_m_s: [0.0; 3],
    });
    let d = pythonize::pythonize(py, &cfg).map_err(|e| config_error("p1 defaults", e))?;
    d.del_item("orbit")?;
    Ok(d)
}

/// Runs a P1 simulation. `progress(fraction)` is called now and then (with the GIL); if it raises,
/// or Ctrl-C is pressed, the run stops with that error.
#[pyfunction]
#[pyo3(signature = (config, progress=None))]
fn p1_simulate<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_from_dict(config)?;
    let res = run_with_progress(py, progress, |cb| simulate_p1(&cfg, cb))?;
    let s = &res.series;
    let series = PyDict::new(py);
    series.set_item("t_s", PyArray1::from_slice(py, &s.t_s))?;
    series.set_item("r_gcrf_m", rows(py, &s.r_gcrf_m)?)?;
    series.set_item("v_gcrf_m_s", rows(py, &s.v_gcrf_m_s)?)?;
    series.set_item("quaternion", rows(py, &s.quaternion)?)?;
    series.set_item("omega_body_rad_s", rows(py, &s.omega_body_rad_s)?)?;
    series.set_item("dipole_A_m2", rows(py, &s.dipole_A_m2)?)?;
    series.set_item("b_body_T", rows(py, &s.b_body_T)?)?;
    series.set_item("thruster_on", PyArray1::from_vec(py, s.thruster_on.clone()))?;
    series.set_item(
        "tracking_error_deg",
        PyArray1::from_slice(py, &s.tracking_error_deg),
    )?;
    series.set_item("b_lvlh_x_T", PyArray1::from_slice(py, &s.b_lvlh_x_T))?;
    series.set_item("altitude_m", PyArray1::from_slice(py, &s.altitude_m))?;
    series.set_item("mass_kg", PyArray1::from_slice(py, &s.mass_kg))?;
    // the core's summary as it is (field names, SI)
    let summary =
        pythonize::pythonize(py, &res.summary).map_err(|e| config_error("p1 summary", e))?;
    let out = PyDict::new(py);
    out.set_item("series", series)?;
    out.set_item("summary", summary)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(p1_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(p1_defaults, m)?)?;
    Ok(())
}
