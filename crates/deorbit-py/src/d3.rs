//! D3 dart attitude bindings: the simulation (nested dict mirroring `D3AttitudeConfig`, SI, in;
//! series arrays + summary out), the dart's mass properties and aerodynamic torque at given boom
//! lengths, and the aerodynamic stability altitude. Defaults and checks are the core's.

use crate::arrays::rows;
use crate::errors::{config_error, to_py};
use crate::progress::run_with_progress;
use deorbit_core::environment::atmosphere::AtmosphereModel;
use deorbit_core::environment::space_weather::SpaceWeatherAt;
use deorbit_core::error::invalid;
use deorbit_core::sim::d3::run::velocity_aligned_quat;
use deorbit_core::sim::d3::stability::{
    crossover_altitude_m, mean_density_kg_m3, peak_restoring_torque_per_q_m3, stability_point,
};
use deorbit_core::sim::d3::{simulate_d3_attitude, D3AttitudeConfig};
use deorbit_core::sim::environment::build_atmosphere;
use deorbit_core::sim::InitialState;
use deorbit_core::spacecraft::dart::{Dart, DartConfig, DartState, N_BOOMS};
use deorbit_core::time::Epoch;
use deorbit_core::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Sanity bounds of the aerodynamic-torque arguments: the density at sea level is 1.2 kg/m³, and no
/// orbit is faster than escape at the surface (11.2 km/s).
const MAX_DENSITY_KG_M3: f64 = 10.0;
const MAX_SPEED_M_S: f64 = 2.0e4;

fn dart_state(lengths_m: [f64; N_BOOMS], dart: Option<&Bound<'_, PyAny>>) -> PyResult<DartState> {
    let cfg: DartConfig = match dart {
        Some(d) => pythonize::depythonize(d).map_err(|e| config_error("dart config", e))?,
        None => DartConfig::default(),
    };
    let model = Dart::new(cfg).map_err(to_py)?;
    model.state(&lengths_m).map_err(to_py)
}

/// The defaults of every section but the orbit, as a nested dict.
#[pyfunction]
fn d3_attitude_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let e = Epoch::from_iso("2018-01-01T00:00:00Z").map_err(to_py)?;
    let cfg = D3AttitudeConfig::new(InitialState {
        epoch: e,
        r_gcrf_m: [0.0; 3],
        v_gcrf_m_s: [0.0; 3],
    });
    let d = pythonize::pythonize(py, &cfg).map_err(|e| config_error("d3 defaults", e))?;
    d.del_item("orbit")?;
    Ok(d)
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
    if !(density_kg_m3.is_finite() && (0.0..=MAX_DENSITY_KG_M3).contains(&density_kg_m3)) {
        return Err(to_py(invalid(
            "density_kg_m3",
            format!("must be >= 0 and <= {MAX_DENSITY_KG_M3} kg/m3; got {density_kg_m3}"),
        )));
    }
    for (i, v) in v_rel_body_m_s.iter().enumerate() {
        if !(v.is_finite() && v.abs() <= MAX_SPEED_M_S) {
            return Err(to_py(invalid(
                format!("v_rel_body_m_s[{i}]"),
                format!("must be >= -{MAX_SPEED_M_S} and <= {MAX_SPEED_M_S} m/s; got {v}"),
            )));
        }
    }
    let s = dart_state(lengths_m, dart)?;
    let (f, t) = s.aero_force_torque_body(&Vector3::from(v_rel_body_m_s), density_kg_m3);
    Ok((f.into(), t.into()))
}

/// Peak aerodynamic restoring and gravity-gradient torques over altitudes (km) and their crossover
/// in [lo_km, hi_km]. `atmosphere`: us76, exponential or nrlmsise00 (constant indices, density
/// averaged over latitudes and local times at `epoch`).
#[pyfunction]
#[pyo3(signature = (altitudes_km, atmosphere="us76", epoch="2018-06-01T00:00:00Z", f107=150.0, f107a=150.0, ap=4.0, lengths_m=None, lo_km=200.0, hi_km=1000.0, dart=None))]
#[allow(clippy::too_many_arguments)]
fn d3_stability<'py>(
    py: Python<'py>,
    altitudes_km: Vec<f64>,
    atmosphere: &str,
    epoch: &str,
    f107: f64,
    f107a: f64,
    ap: f64,
    lengths_m: Option<[f64; N_BOOMS]>,
    lo_km: f64,
    hi_km: f64,
    dart: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = AtmosphereModel::from_tag(atmosphere).map_err(to_py)?;
    let atm = build_atmosphere(model, false)
        .ok_or_else(|| to_py(invalid("atmosphere", "'none' has no density")))?;
    let e = Epoch::from_iso(epoch).map_err(to_py)?;
    for (name, v) in [("f107", f107), ("f107a", f107a), ("ap", ap)] {
        deorbit_core::limits::check(&format!("environment.{name}"), v).map_err(to_py)?;
    }
    let sw = SpaceWeatherAt {
        f107,
        f107a,
        ap_daily: ap,
        ap_history: None,
    };
    let s = dart_state(
        lengths_m.unwrap_or([deorbit_core::spacecraft::drag_device::D3_BOOM_LENGTH_M; N_BOOMS]),
        dart,
    )?;
    let most = deorbit_core::limits::limit("count.sweep_points").hi;
    if altitudes_km.is_empty() || altitudes_km.len() as f64 > most {
        return Err(to_py(invalid(
            "altitudes_km",
            format!(
                "must hold 1 to {most} altitudes, got {}",
                altitudes_km.len()
            ),
        )));
    }
    for (name, v) in [("lo_km", lo_km), ("hi_km", hi_km)] {
        if !(v.is_finite() && v > 0.0 && v <= 1000.0) {
            return Err(to_py(invalid(
                name,
                format!("must be > 0 and <= 1000 km; got {v}"),
            )));
        }
    }
    if lo_km >= hi_km {
        return Err(to_py(invalid(
            "lo_km",
            format!("must be below hi_km ({hi_km} km); got {lo_km}"),
        )));
    }
    for h in &altitudes_km {
        if !(h.is_finite() && *h > 0.0 && *h <= 1000.0) {
            return Err(to_py(invalid(
                "altitudes_km",
                format!("each must be in (0, 1000] km, got {h}"),
            )));
        }
    }
    let mut rho = |h_m: f64| mean_density_kg_m3(atm.as_ref(), &e, &sw, h_m);
    let points = altitudes_km
        .iter()
        .map(|h| Ok(stability_point(&s, h * 1000.0, rho(h * 1000.0)?)))
        .collect::<deorbit_core::Result<Vec<_>>>()
        .map_err(to_py)?;
    let crossover =
        crossover_altitude_m(&s, &mut rho, lo_km * 1000.0, hi_km * 1000.0).map_err(to_py)?;
    let (alpha, per_q) = peak_restoring_torque_per_q_m3(&s);
    let out = PyDict::new(py);
    out.set_item("crossover_altitude_km", crossover.map(|h| h / 1000.0))?;
    out.set_item("peak_alpha_deg", alpha.to_degrees())?;
    out.set_item("peak_restoring_torque_per_q_m3", per_q)?;
    out.set_item("altitudes_km", PyArray1::from_slice(py, &altitudes_km))?;
    let col = |f: fn(&deorbit_core::sim::d3::stability::StabilityPoint) -> f64| {
        points.iter().map(f).collect::<Vec<f64>>()
    };
    out.set_item(
        "density_kg_m3",
        PyArray1::from_vec(py, col(|p| p.density_kg_m3)),
    )?;
    out.set_item(
        "aero_peak_N_m",
        PyArray1::from_vec(py, col(|p| p.aero_peak_N_m)),
    )?;
    out.set_item(
        "gravity_gradient_peak_N_m",
        PyArray1::from_vec(py, col(|p| p.gravity_gradient_peak_N_m)),
    )?;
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
    if !(offset_rad.is_finite() && offset_rad.abs() <= 100.0) {
        return Err(to_py(invalid(
            "offset_rad",
            format!("must be finite and within ±100 rad; got {offset_rad}"),
        )));
    }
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
    m.add_function(wrap_pyfunction!(d3_velocity_aligned_quaternion, m)?)?;
    Ok(())
}
