//! Lifetime prediction (the averaged and numerical propagators) and TEME -> GCRF / ITRF.

use crate::errors::to_py;
use crate::progress::run_with_progress;
use deorbit_core::frames::teme;
use deorbit_core::frames::EarthOrientation;
use deorbit_core::lifetime::{predict_decay as core_predict_decay, DecayConfig, DecayMethod};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

type State = ([f64; 3], [f64; 3]);

fn teme_with(
    epoch: &str,
    r: [f64; 3],
    v: [f64; 3],
    use_eop: bool,
    to_gcrf: bool,
) -> PyResult<State> {
    let e = Epoch::from_iso(epoch).map_err(to_py)?;
    let eop = use_eop.then(EarthOrientation::shipped);
    let (r, v) = (Vector3::from(r), Vector3::from(v));
    let (ro, vo) = if to_gcrf {
        teme::teme_to_gcrf(&e, &r, &v, eop)
    } else {
        teme::teme_to_itrf(&e, &r, &v, eop)
    }
    .map_err(to_py)?;
    Ok(([ro.x, ro.y, ro.z], [vo.x, vo.y, vo.z]))
}

/// A TEME state (m, m/s) in GCRF (Vallado et al. 2006 reduction, shipped EOP).
#[pyfunction]
#[pyo3(signature = (epoch, r_teme_m, v_teme_m_s, *, use_eop=true))]
fn teme_to_gcrf(
    epoch: &str,
    r_teme_m: [f64; 3],
    v_teme_m_s: [f64; 3],
    use_eop: bool,
) -> PyResult<State> {
    teme_with(epoch, r_teme_m, v_teme_m_s, use_eop, true)
}

/// A TEME state (m, m/s) in ITRF (Earth-fixed velocity).
#[pyfunction]
#[pyo3(signature = (epoch, r_teme_m, v_teme_m_s, *, use_eop=true))]
fn teme_to_itrf(
    epoch: &str,
    r_teme_m: [f64; 3],
    v_teme_m_s: [f64; 3],
    use_eop: bool,
) -> PyResult<State> {
    teme_with(epoch, r_teme_m, v_teme_m_s, use_eop, false)
}

/// Predicts the orbit's decay to the re-entry altitude. Returns a dict of arrays and scalars.
#[pyfunction]
#[pyo3(signature = (
    epoch, r_gcrf_m, v_gcrf_m_s, *, ballistic_coefficient_m2_kg, density_scale=1.0,
    space_weather_text=None, method="auto", reentry_altitude_m=120.0e3,
    max_duration_s=100.0 * 365.25 * 86400.0, record_step_s=None, handover_margin_m=None,
    averaged_rtol=None, averaged_max_step_s=None, averaged_nodes=None, progress=None
))]
#[allow(clippy::too_many_arguments)]
fn predict_decay<'py>(
    py: Python<'py>,
    epoch: &str,
    r_gcrf_m: [f64; 3],
    v_gcrf_m_s: [f64; 3],
    ballistic_coefficient_m2_kg: f64,
    density_scale: f64,
    space_weather_text: Option<String>,
    method: &str,
    reentry_altitude_m: f64,
    max_duration_s: f64,
    record_step_s: Option<f64>,
    handover_margin_m: Option<f64>,
    averaged_rtol: Option<f64>,
    averaged_max_step_s: Option<f64>,
    averaged_nodes: Option<usize>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let e = Epoch::from_iso(epoch).map_err(to_py)?;
    let mut cfg = DecayConfig::new(
        e,
        Vector3::from(r_gcrf_m),
        Vector3::from(v_gcrf_m_s),
        ballistic_coefficient_m2_kg,
    );
    cfg.density_scale = density_scale;
    cfg.space_weather_text = space_weather_text;
    cfg.method = DecayMethod::from_tag(method).map_err(to_py)?;
    cfg.reentry_altitude_m = reentry_altitude_m;
    cfg.max_duration_s = max_duration_s;
    cfg.record_step_s = record_step_s;
    if let Some(m) = handover_margin_m {
        cfg.handover_margin_m = m;
    }
    if let Some(t) = averaged_rtol {
        cfg.averaged_rtol = t;
    }
    if let Some(h) = averaged_max_step_s {
        cfg.averaged_max_step_s = h;
    }
    cfg.averaged_nodes = averaged_nodes;
    let out = run_with_progress(py, progress, |cb| core_predict_decay(&cfg, cb))?;
    let d = PyDict::new(py);
    d.set_item("reentered", out.reentered)?;
    d.set_item("reentry_time_s", out.reentry_time_s)?;
    d.set_item("method", out.method.tag())?;
    d.set_item("horizon_s", out.horizon_s)?;
    d.set_item("horizon_limited_by_table", out.horizon_limited_by_table)?;
    d.set_item("handover_time_s", out.handover_time_s)?;
    d.set_item("t_s", PyArray1::from_slice(py, &out.t_s))?;
    d.set_item(
        "mean_altitude_km",
        PyArray1::from_slice(py, &out.mean_altitude_km),
    )?;
    d.set_item("perigee_km", PyArray1::from_slice(py, &out.perigee_km))?;
    d.set_item("apogee_km", PyArray1::from_slice(py, &out.apogee_km))?;
    d.set_item("averaged_steps", out.averaged_steps)?;
    d.set_item("third_bodies", out.third_bodies)?;
    d.set_item("averaged_density_evals", out.averaged_density_evals)?;
    d.set_item("numerical_steps", out.numerical_steps)?;
    Ok(d)
}

/// Whether a lifetime prediction from this GCRF state includes the Moon and the Sun by default
/// (the start's osculating apogee above 2000 km).
#[pyfunction]
fn third_bodies_by_default(r_gcrf_m: [f64; 3], v_gcrf_m_s: [f64; 3]) -> PyResult<bool> {
    deorbit_core::limits::check_state("r_gcrf_m", &r_gcrf_m, "v_gcrf_m_s", &v_gcrf_m_s)
        .map_err(to_py)?;
    Ok(deorbit_core::lifetime::decay::third_bodies_by_default(
        &deorbit_core::Vector3::from(r_gcrf_m),
        &deorbit_core::Vector3::from(v_gcrf_m_s),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(third_bodies_by_default, m)?)?;
    m.add_function(wrap_pyfunction!(teme_to_gcrf, m)?)?;
    m.add_function(wrap_pyfunction!(teme_to_itrf, m)?)?;
    m.add_function(wrap_pyfunction!(predict_decay, m)?)?;
    Ok(())
}
