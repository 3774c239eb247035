//! Orbit propagation and element conversions.

use crate::errors::to_py;
use deorbit_core::constants::MU_EARTH_M3_S2;
use deorbit_core::dynamics::BallisticSchedule;
use deorbit_core::environment::gravity::GravityModel;
use deorbit_core::environment::space_weather::Interpolation;
use deorbit_core::error::invalid;
use deorbit_core::frames::KeplerElements;
use deorbit_core::integrate::Method;
use deorbit_core::sim::models::SpaceWeatherSpec;
use deorbit_core::sim::{propagate as core_propagate, PropagationConfig};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Keplerian elements (a_m, e, i, raan, argp, ta in rad) -> (r, v) in the same inertial frame.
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
    let (r, v) = el.to_state(MU_EARTH_M3_S2).map_err(to_py)?;
    Ok(([r.x, r.y, r.z], [v.x, v.y, v.z]))
}

/// State -> osculating elements (a_m, e, i, raan, argp, ta) in rad.
#[pyfunction]
fn state_to_elements(r: [f64; 3], v: [f64; 3]) -> PyResult<(f64, f64, f64, f64, f64, f64)> {
    let el = KeplerElements::from_state(&Vector3::from(r), &Vector3::from(v), MU_EARTH_M3_S2)
        .map_err(to_py)?;
    Ok((el.a_m, el.e, el.i_rad, el.raan_rad, el.argp_rad, el.ta_rad))
}

/// Converts mean to true anomaly for given e (rad).
#[pyfunction]
fn true_from_mean_anomaly(e: f64, m_rad: f64) -> PyResult<f64> {
    if !(0.0..1.0).contains(&e) {
        return Err(to_py(invalid(
            "eccentricity",
            format!("must be in [0, 1), got {e}"),
        )));
    }
    let el = KeplerElements {
        a_m: 7.0e6,
        e,
        i_rad: 0.0,
        raan_rad: 0.0,
        argp_rad: 0.0,
        ta_rad: 0.0,
    };
    Ok(el.with_mean_anomaly(m_rad).ta_rad)
}

/// Propagates an orbit. Returns a dict of numpy arrays and scalars.
#[pyfunction]
#[pyo3(signature = (
    epoch, r_gcrf_m, v_gcrf_m_s, duration_s, *, gravity="j2", atmosphere="none",
    f107=None, f107a=None, ap=None, space_weather_text=None, interpolation="step", ap_history=false,
    cd=2.2, area_m2=0.0, mass_kg=1.0, stop_altitude_km=None, output_step_s=60.0,
    method="dop853", rtol=1e-10, atol_m=1e-4, use_eop=true
))]
#[allow(clippy::too_many_arguments)]
fn propagate<'py>(
    py: Python<'py>,
    epoch: &str,
    r_gcrf_m: [f64; 3],
    v_gcrf_m_s: [f64; 3],
    duration_s: f64,
    gravity: &str,
    atmosphere: &str,
    f107: Option<f64>,
    f107a: Option<f64>,
    ap: Option<f64>,
    space_weather_text: Option<String>,
    interpolation: &str,
    ap_history: bool,
    cd: f64,
    area_m2: f64,
    mass_kg: f64,
    stop_altitude_km: Option<f64>,
    output_step_s: f64,
    method: &str,
    rtol: f64,
    atol_m: f64,
    use_eop: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let e = Epoch::from_iso(epoch).map_err(to_py)?;
    let mut cfg = PropagationConfig::new(
        e,
        Vector3::from(r_gcrf_m),
        Vector3::from(v_gcrf_m_s),
        duration_s,
    );
    cfg.gravity = GravityModel::from_tag(gravity).map_err(to_py)?;
    cfg.atmosphere = atmosphere.to_string();
    let interp = Interpolation::from_tag(interpolation, "interpolation").map_err(to_py)?;
    cfg.space_weather = match (f107, f107a, ap) {
        (Some(a), Some(b), Some(c)) => SpaceWeatherSpec::Constant {
            f107: a,
            f107a: b,
            ap: c,
        },
        (None, None, None) => SpaceWeatherSpec::Table {
            text: space_weather_text,
            interpolation: interp,
            ap_history,
        },
        _ => {
            return Err(to_py(invalid(
                "f107",
                "give all of f107, f107a and ap, or none of them (table)",
            )))
        }
    };
    cfg.ballistic = if atmosphere == "none" {
        BallisticSchedule::None
    } else {
        BallisticSchedule::from_cd_area_mass(cd, area_m2, mass_kg).map_err(to_py)?
    };
    cfg.stop_altitude_m = stop_altitude_km.map(|h| h * 1000.0);
    cfg.output_step_s = output_step_s;
    cfg.method = match method {
        "dop853" => Method::DormandPrince853,
        "dopri5" => Method::DormandPrince54,
        o => {
            return Err(to_py(invalid(
                "method",
                format!("unknown '{o}'; allowed: dop853, dopri5"),
            )))
        }
    };
    cfg.rtol = rtol;
    cfg.atol_m = atol_m;
    cfg.use_eop = use_eop;
    let res = py.allow_threads(|| core_propagate(&cfg)).map_err(to_py)?;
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
        "drag_work_j_kg",
        PyArray1::from_slice(py, &t.drag_work_j_kg),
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
    let r = r.as_array();
    let v = v.as_array();
    if r.shape() != v.shape() || r.ncols() != 3 {
        return Err(to_py(invalid("r", "r and v must both be (N, 3) arrays")));
    }
    let n = r.nrows();
    let mut cols: Vec<Vec<f64>> = (0..8).map(|_| Vec::with_capacity(n)).collect();
    let re = deorbit_core::constants::R_EARTH_EQ_M;
    for k in 0..n {
        let rv = Vector3::new(r[(k, 0)], r[(k, 1)], r[(k, 2)]);
        let vv = Vector3::new(v[(k, 0)], v[(k, 1)], v[(k, 2)]);
        let vals = match KeplerElements::from_state(&rv, &vv, MU_EARTH_M3_S2) {
            Ok(el) => [
                el.a_m,
                el.e,
                el.i_rad,
                el.raan_rad,
                el.argp_rad,
                el.ta_rad,
                el.perigee_radius_m() - re,
                el.apogee_radius_m() - re,
            ],
            Err(_) => [f64::NAN; 8],
        };
        for (c, x) in cols.iter_mut().zip(vals) {
            c.push(x);
        }
    }
    let d = PyDict::new(py);
    for (name, c) in [
        "a_m",
        "e",
        "i_rad",
        "raan_rad",
        "argp_rad",
        "ta_rad",
        "perigee_alt_m",
        "apogee_alt_m",
    ]
    .iter()
    .zip(cols)
    {
        d.set_item(*name, PyArray1::from_vec(py, c))?;
    }
    Ok(d)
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
    use deorbit_core::environment::gravity::Gravity;
    let e0 = Epoch::from_iso(epoch).map_err(to_py)?;
    let (t, r, v) = (t_s.as_array(), r.as_array(), v.as_array());
    if r.shape() != v.shape() || r.ncols() != 3 || r.nrows() != t.len() {
        return Err(to_py(invalid(
            "r",
            "t (N), r and v (N, 3) must have matching shapes",
        )));
    }
    let g = Gravity::new(GravityModel::J2);
    let mut frame = deorbit_core::frames::TerrestrialFrame::new(true);
    let out: Vec<f64> = (0..t.len())
        .map(|k| {
            let dcm = frame.dcm_itrf_gcrf(&e0.plus_seconds(t[k]));
            let pole = Vector3::new(dcm[(2, 0)], dcm[(2, 1)], dcm[(2, 2)]);
            let rv = Vector3::new(r[(k, 0)], r[(k, 1)], r[(k, 2)]);
            let vv = Vector3::new(v[(k, 0)], v[(k, 1)], v[(k, 2)]);
            let e = 0.5 * vv.norm_squared() + g.potential(&rv, &pole);
            -MU_EARTH_M3_S2 / (2.0 * e)
        })
        .collect();
    Ok(PyArray1::from_vec(py, out))
}
