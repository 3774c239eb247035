//! P1 simulation binding: the nested configuration (plain dicts mirroring `P1Config`, SI units)
//! in, the series as `Columns` (buffers kept in Rust, numpy arrays on demand) + summary dict out. Defaults and checks are the core's.

use crate::columns::{Col, Columns};
use crate::errors::{config_error, to_py};
use crate::progress::run_with_progress;
use deorbit_core::sim::p1::{simulate_p1, P1Config};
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
    let s = res.series;
    let mut series = Columns::default();
    series.push("t_s", Col::F64(s.t_s))?;
    series.push("r_gcrf_m", Col::rows(&s.r_gcrf_m))?;
    series.push("v_gcrf_m_s", Col::rows(&s.v_gcrf_m_s))?;
    series.push("quaternion", Col::rows(&s.quaternion))?;
    series.push("omega_body_rad_s", Col::rows(&s.omega_body_rad_s))?;
    series.push("dipole_A_m2", Col::rows(&s.dipole_A_m2))?;
    series.push("b_body_T", Col::rows(&s.b_body_T))?;
    series.push("thruster_on", Col::Bool(s.thruster_on))?;
    series.push("tracking_error_deg", Col::F64(s.tracking_error_deg))?;
    series.push("b_lvlh_x_T", Col::F64(s.b_lvlh_x_T))?;
    series.push("altitude_m", Col::F64(s.altitude_m))?;
    series.push("mass_kg", Col::F64(s.mass_kg))?;
    // the core's summary as it is (field names, SI)
    let summary =
        pythonize::pythonize(py, &res.summary).map_err(|e| config_error("p1 summary", e))?;
    let out = PyDict::new(py);
    out.set_item("series", Py::new(py, series)?)?;
    out.set_item("summary", summary)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(p1_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(p1_defaults, m)?)?;
    Ok(())
}
