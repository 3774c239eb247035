//! Orbit propagation and element conversions.

use crate::columns::{Col, Columns};
use crate::errors::{config_error, to_py};
use crate::progress::run_with_progress;
use deorbit_core::analysis::series::{
    elements_series as core_elements_series, energy_semi_major_axis_series, ELEMENT_COLUMNS,
};
use deorbit_core::constants::MU_EARTH_M3_S2;
use deorbit_core::error::invalid;
use deorbit_core::frames::elements::true_from_mean_anomaly_checked;
use deorbit_core::frames::KeplerElements;
use deorbit_core::sim::propagate::propagate_with;
use deorbit_core::sim::propagation_input::PropagationInput;
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Keplerian elements (a_m, e, i, raan, argp, ta in rad) -> (r, v) in the same inertial frame
/// (the bounds are the core's, `elements.a_m` and `elements.angle_rad`).
#[pyfunction]
fn elements_to_state(
    a_m: f64,
    e: f64,
    i_rad: f64,
    raan_rad: f64,
    argp_rad: f64,
    ta_rad: f64,
) -> PyResult<([f64; 3], [f64; 3])> {
    let el = KeplerElements {
        a_m,
        e,
        i_rad,
        raan_rad,
        argp_rad,
        ta_rad,
    };
    let (r, v) = el.to_state_checked(MU_EARTH_M3_S2).map_err(to_py)?;
    Ok(([r.x, r.y, r.z], [v.x, v.y, v.z]))
}

/// State -> osculating elements (a_m, e, i, raan, argp, ta) in rad.
#[pyfunction]
fn state_to_elements(r: [f64; 3], v: [f64; 3]) -> PyResult<(f64, f64, f64, f64, f64, f64)> {
    deorbit_core::limits::check_state("r", &r, "v", &v).map_err(to_py)?;
    let el = KeplerElements::from_state(&Vector3::from(r), &Vector3::from(v), MU_EARTH_M3_S2)
        .map_err(to_py)?;
    Ok((el.a_m, el.e, el.i_rad, el.raan_rad, el.argp_rad, el.ta_rad))
}

/// Converts mean to true anomaly for given e (rad).
#[pyfunction]
fn true_from_mean_anomaly(e: f64, m_rad: f64) -> PyResult<f64> {
    true_from_mean_anomaly_checked(e, m_rad).map_err(to_py)
}

/// Propagates an orbit: `request` is the core's `PropagationInput` as a dict (epoch, r_gcrf_m,
/// v_gcrf_m_s, duration_s and any options; the defaults and conversions are the core's). Returns a
/// dict of numpy arrays and scalars.
#[pyfunction]
fn propagate<'py>(py: Python<'py>, request: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let input: PropagationInput =
        pythonize::depythonize(request).map_err(|e| config_error("propagation request", e))?;
    let cfg = input.to_config().map_err(to_py)?;
    // Ctrl-C is checked (with the GIL) about every 200 integration steps
    let res = run_with_progress(py, None, |cb| {
        let mut n = 0u64;
        propagate_with(&cfg, &mut |_| {
            n += 1;
            !n.is_multiple_of(200) || cb(0.0)
        })
    })?;
    let t = &res.trajectory;
    let d = PyDict::new(py);
    d.set_item("t_s", PyArray1::from_slice(py, &t.t_s))?;
    let to2 = |v: &Vec<[f64; 3]>| -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = v.iter().map(|x| x.to_vec()).collect();
        PyArray2::from_vec2(py, &rows)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    };
    d.set_item("r_gcrf_m", to2(&t.r_gcrf_m)?)?;
    d.set_item("v_gcrf_m_s", to2(&t.v_gcrf_m_s)?)?;
    d.set_item(
        "drag_work_J_kg",
        PyArray1::from_slice(py, &t.drag_work_J_kg),
    )?;
    d.set_item("altitude_m", PyArray1::from_slice(py, &t.altitude_m))?;
    d.set_item("reentry_time_s", res.reentry_time_s)?;
    d.set_item("final_t_s", res.final_t_s)?;
    d.set_item("final_state", res.final_state.to_vec())?;
    d.set_item("n_steps", res.n_steps)?;
    d.set_item("n_evals", res.n_evals)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(elements_to_state, m)?)?;
    m.add_function(wrap_pyfunction!(state_to_elements, m)?)?;
    m.add_function(wrap_pyfunction!(true_from_mean_anomaly, m)?)?;
    m.add_function(wrap_pyfunction!(propagate, m)?)?;
    m.add_function(wrap_pyfunction!(elements_series, m)?)?;
    m.add_function(wrap_pyfunction!(check_epoch, m)?)?;
    m.add_function(wrap_pyfunction!(energy_sma_series, m)?)?;
    m.add_function(wrap_pyfunction!(elements_columns, m)?)?;
    m.add_function(wrap_pyfunction!(energy_sma_columns, m)?)?;
    Ok(())
}

/// Osculating elements of a state series: dict of arrays a_m, e, i_rad, raan_rad, argp_rad, ta_rad,
/// perigee_alt_m, apogee_alt_m (altitudes above the equatorial radius).
#[pyfunction]
pub fn elements_series<'py>(
    py: Python<'py>,
    r: numpy::PyReadonlyArray2<'py, f64>,
    v: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = rows3(&r, "r")?;
    let v = rows3(&v, "v")?;
    let table = core_elements_series(&r, &v).map_err(to_py)?;
    let d = PyDict::new(py);
    for (k, name) in ELEMENT_COLUMNS.iter().enumerate() {
        let col: Vec<f64> = table.iter().map(|row| row[k]).collect();
        d.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// An (N, 3) array as rows.
fn rows3(a: &numpy::PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<[f64; 3]>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(to_py(invalid(name, "must be an (N, 3) array")));
    }
    Ok((0..a.nrows())
        .map(|k| [a[(k, 0)], a[(k, 1)], a[(k, 2)]])
        .collect())
}

/// Validates an ISO epoch; returns it normalised (UTC, ms) with its MJD (UTC) and decimal year.
#[pyfunction]
pub fn check_epoch(text: &str) -> PyResult<(String, f64, f64)> {
    let e = Epoch::from_iso(text).map_err(to_py)?;
    Ok((e.to_iso_utc(), e.mjd_utc(), e.decimal_year_utc()))
}

/// "Energy" semi-major axis a_E = −μ / (2E), E = v²/2 + U_J2 (J2 about the true pole): constant
/// under gravity alone, so it shows only what thrust and drag do (P1 Fig 6's staircase).
#[pyfunction]
pub fn energy_sma_series<'py>(
    py: Python<'py>,
    epoch: &str,
    t_s: numpy::PyReadonlyArray1<'py, f64>,
    r: numpy::PyReadonlyArray2<'py, f64>,
    v: numpy::PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let e0 = Epoch::from_iso(epoch).map_err(to_py)?;
    let t: Vec<f64> = t_s.as_array().iter().copied().collect();
    let out = energy_semi_major_axis_series(&e0, &t, &rows3(&r, "r")?, &rows3(&v, "v")?)
        .map_err(to_py)?;
    Ok(PyArray1::from_vec(py, out))
}

/// `elements_series` of the (n, 3) series `r` and `v` of a `Columns` table, as a new `Columns`
/// (a_m, e, i_rad, raan_rad, argp_rad, ta_rad, perigee_alt_m, apogee_alt_m); no numpy involved.
#[pyfunction]
#[pyo3(signature = (columns, r="r_gcrf_m", v="v_gcrf_m_s"))]
pub fn elements_columns(columns: &Columns, r: &str, v: &str) -> PyResult<Columns> {
    let table = core_elements_series(&columns.rows3(r)?, &columns.rows3(v)?).map_err(to_py)?;
    let mut out = Columns::default();
    for (k, name) in ELEMENT_COLUMNS.iter().enumerate() {
        out.push(*name, Col::F64(table.iter().map(|row| row[k]).collect()))?;
    }
    Ok(out)
}

/// `energy_sma_series` of the columns `t`, `r`, `v` of a `Columns` table, as a new `Columns` of one
/// column `energy_sma_m`.
#[pyfunction]
#[pyo3(signature = (columns, epoch, t="t_s", r="r_gcrf_m", v="v_gcrf_m_s"))]
pub fn energy_sma_columns(
    columns: &Columns,
    epoch: &str,
    t: &str,
    r: &str,
    v: &str,
) -> PyResult<Columns> {
    let e0 = Epoch::from_iso(epoch).map_err(to_py)?;
    let a = energy_semi_major_axis_series(
        &e0,
        columns.f64s(t)?,
        &columns.rows3(r)?,
        &columns.rows3(v)?,
    )
    .map_err(to_py)?;
    let mut out = Columns::default();
    out.push("energy_sma_m", Col::F64(a))?;
    Ok(out)
}
