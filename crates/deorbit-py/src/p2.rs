//! P2 binding (drag re-entry targeting): the nested configuration (plain dicts mirroring
//! `P2Config`, SI units) in; the guidance, the spliced C_b profile and the summary as dicts and
//! the closed-loop series as arrays out. Defaults and checks are the core's.

use crate::arrays::rows;
use crate::errors::{config_error, to_py};
use crate::progress::run_with_progress;
use deorbit_core::sim::p2::config::P2Config;
use deorbit_core::sim::p2::run::{run_guidance, run_p2, P2Output};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The core configuration of a dict (unknown keys, wrong types and bad values are errors).
pub fn config_from_dict(d: &Bound<'_, PyAny>) -> PyResult<P2Config> {
    let cfg: P2Config = pythonize::depythonize(d).map_err(|e| config_error("p2 config", e))?;
    cfg.validate().map_err(to_py)?;
    Ok(cfg)
}

/// The defaults of every P2 configuration section, as a nested dict.
#[pyfunction]
fn p2_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    pythonize::pythonize(py, &P2Config::default()).map_err(|e| config_error("p2 defaults", e))
}

fn output<'py>(py: Python<'py>, res: &P2Output) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let err = |e: pythonize::PythonizeError| config_error("p2 output", e);
    out.set_item(
        "guidance",
        pythonize::pythonize(py, &res.guidance).map_err(err)?,
    )?;
    out.set_item(
        "guidances",
        pythonize::pythonize(py, &res.guidances).map_err(err)?,
    )?;
    out.set_item(
        "cb_profile",
        pythonize::pythonize(py, &res.cb_profile).map_err(err)?,
    )?;
    out.set_item(
        "summary",
        pythonize::pythonize(py, &res.summary).map_err(err)?,
    )?;
    match &res.series {
        None => out.set_item("series", py.None())?,
        Some(s) => {
            let d = PyDict::new(py);
            d.set_item("t_s", PyArray1::from_slice(py, &s.t_s))?;
            d.set_item("r_gcrf_m", rows(py, &s.r_gcrf_m)?)?;
            d.set_item("v_gcrf_m_s", rows(py, &s.v_gcrf_m_s)?)?;
            d.set_item("dr_m", rows(py, &s.dr_m)?)?;
            d.set_item("dv_m_s", rows(py, &s.dv_m_s)?)?;
            d.set_item("est", rows(py, &s.est)?)?;
            for (k, v) in [
                ("altitude_m", &s.altitude_m),
                ("lat_deg", &s.lat_deg),
                ("lon_deg", &s.lon_deg),
                ("guidance_lat_deg", &s.guidance_lat_deg),
                ("guidance_lon_deg", &s.guidance_lon_deg),
                ("guidance_altitude_m", &s.guidance_altitude_m),
                ("density_error", &s.density_error),
                ("density_error_est", &s.density_error_est),
                ("cb_guidance_m2_kg", &s.cb_guidance_m2_kg),
                ("cb_command_m2_kg", &s.cb_command_m2_kg),
                ("cb_actual_m2_kg", &s.cb_actual_m2_kg),
                ("boom_length_m", &s.boom_length_m),
            ] {
                d.set_item(k, PyArray1::from_slice(py, v))?;
            }
            d.set_item("motor_on", PyArray1::from_vec(py, s.motor_on.clone()))?;
            d.set_item("saturated", PyArray1::from_vec(py, s.saturated.clone()))?;
            out.set_item("series", d)?;
        }
    }
    Ok(out)
}

/// Runs a P2 scenario: guidance, then the closed loop unless `simulation.closed_loop` is false.
/// `progress(fraction)` is called now and then (with the GIL); if it raises, or Ctrl-C is
/// pressed, the run stops with that error.
#[pyfunction]
#[pyo3(signature = (config, progress=None))]
fn p2_run<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_from_dict(config)?;
    let res = run_with_progress(py, progress, |cb| run_p2(&cfg, cb))?;
    output(py, &res)
}

/// The guidance alone.
#[pyfunction]
#[pyo3(signature = (config, progress=None))]
fn p2_guidance<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_from_dict(config)?;
    let res = run_with_progress(py, progress, |cb| run_guidance(&cfg, cb))?;
    output(py, &res)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(p2_run, m)?)?;
    m.add_function(wrap_pyfunction!(p2_guidance, m)?)?;
    m.add_function(wrap_pyfunction!(p2_defaults, m)?)?;
    Ok(())
}
