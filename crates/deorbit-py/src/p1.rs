//! P1 simulation binding: a flat config dict (SI) in, series arrays + summary dict out.

use crate::errors::to_py;
use deorbit_core::environment::gravity::GravityModel;
use deorbit_core::environment::space_weather::Interpolation;
use deorbit_core::error::invalid;
use deorbit_core::sim::models::SpaceWeatherSpec;
use deorbit_core::sim::p1::{simulate_p1, AttitudeMode, ControlLaw, InitialAttitude, P1Config};
use deorbit_core::spacecraft::{Geometry, MassProperties, ThrustModel, Thruster};
use deorbit_core::time::Epoch;
use deorbit_core::{Matrix3, Vector3};
use nalgebra::Vector4;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn get<'py, T: FromPyObject<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<T>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => v
            .extract::<T>()
            .map(Some)
            .map_err(|e| to_py(invalid(key, format!("has the wrong type: {e}")))),
    }
}

fn req<'py, T: FromPyObject<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
    get(d, key)?.ok_or_else(|| to_py(invalid(key, "is required")))
}

/// `space_weather` = "constant" (with `f107`, `f107a`, `ap`; the default) or "table" (with the
/// optional `space_weather_text`, `interpolation`, `ap_history`).
fn space_weather_from_dict(d: &Bound<'_, PyDict>) -> PyResult<SpaceWeatherSpec> {
    let kind = get::<String>(d, "space_weather")?.unwrap_or_else(|| "constant".into());
    match kind.as_str() {
        "constant" => Ok(SpaceWeatherSpec::Constant {
            f107: get(d, "f107")?.unwrap_or(150.0),
            f107a: get(d, "f107a")?.unwrap_or(150.0),
            ap: get(d, "ap")?.unwrap_or(4.0),
        }),
        "table" => {
            let interp = get::<String>(d, "interpolation")?.unwrap_or_else(|| "step".into());
            Ok(SpaceWeatherSpec::Table {
                text: get(d, "space_weather_text")?,
                interpolation: Interpolation::from_tag(&interp, "environment.interpolation")
                    .map_err(to_py)?,
                ap_history: get(d, "ap_history")?.unwrap_or(false),
            })
        }
        o => Err(to_py(invalid(
            "environment.space_weather",
            format!("unknown '{o}'; allowed: constant, table"),
        ))),
    }
}

/// Builds a validated core config from the dict written by `deorbit.p1.core_config`.
pub fn config_from_dict(d: &Bound<'_, PyDict>) -> PyResult<P1Config> {
    let epoch = Epoch::from_iso(&req::<String>(d, "epoch")?).map_err(to_py)?;
    let r0: [f64; 3] = req(d, "r0_gcrf_m")?;
    let v0: [f64; 3] = req(d, "v0_gcrf_m_s")?;
    let mut c = P1Config::new(epoch, Vector3::from(r0), Vector3::from(v0));
    if let Some(j) = get::<[[f64; 3]; 3]>(d, "inertia_kg_m2")? {
        let m = Matrix3::from_fn(|i, k| j[i][k]);
        let mass = get::<f64>(d, "mass_kg")?.unwrap_or(c.mass.mass_kg());
        c.mass = MassProperties::new(mass, m).map_err(to_py)?;
    } else if let Some(mass) = get::<f64>(d, "mass_kg")? {
        c.mass = c.mass.with_mass(mass).map_err(to_py)?;
    }
    if let Some(cd) = get(d, "cd")? {
        c.cd = cd;
    }
    let area: String = get(d, "drag_area")?.unwrap_or_else(|| "box".into());
    let mut geometry = match area.as_str() {
        "box" => {
            let dims: [f64; 3] = get(d, "dims_m")?.unwrap_or([0.3, 0.1, 0.1]);
            Geometry::box_m(dims[0], dims[1], dims[2]).map_err(to_py)?
        }
        "constant" => {
            Geometry::constant_area(get(d, "constant_area_m2")?.unwrap_or(0.02)).map_err(to_py)?
        }
        o => {
            return Err(to_py(invalid(
                "spacecraft.drag_area",
                format!("unknown '{o}'; allowed: box, constant"),
            )))
        }
    };
    if let Some(off) = get::<[f64; 3]>(d, "com_offset_body_m")? {
        geometry = geometry
            .with_com_offset(Vector3::from(off))
            .map_err(to_py)?;
    }
    c.geometry = geometry;
    if let Some(a) = get(d, "aero_torque")? {
        c.aero_torque = a;
    }
    c.attitude_mode = match get::<String>(d, "attitude_mode")?
        .as_deref()
        .unwrap_or("full")
    {
        "full" => AttitudeMode::Full,
        "ideal_tracking" => AttitudeMode::IdealTracking,
        o => {
            return Err(to_py(invalid(
                "attitude.mode",
                format!("unknown '{o}'; allowed: full, ideal_tracking"),
            )))
        }
    };
    if let Some(q) = get::<[f64; 4]>(d, "quaternion")? {
        c.initial_attitude = InitialAttitude::Quaternion(Vector4::from(q));
    } else if let Some(a) = get::<f64>(d, "initial_error_rad")? {
        c.initial_attitude = InitialAttitude::ErrorAngle(a);
    }
    if let Some(w) = get::<[f64; 3]>(d, "omega0_body_rad_s")? {
        c.omega0_body_rad_s = Vector3::from(w);
    }
    macro_rules! set {
        ($field:ident, $key:expr) => {
            if let Some(v) = get(d, $key)? {
                c.$field = v;
            }
        };
    }
    set!(k1, "k1");
    set!(k2, "k2");
    set!(bdot_gain, "bdot_gain");
    if let Some(w) = get::<f64>(d, "detumble_until_rad_s")? {
        c.detumble_until_rad_s = Some(w);
    }
    set!(torquer_on_s, "torquer_on_s");
    set!(measure_s, "measure_s");
    set!(dipole_max_a_m2, "dipole_max_a_m2");
    set!(propellant_depletion, "propellant_depletion");
    set!(magnetometer_sigma_t, "magnetometer_sigma_t");
    set!(gyro_sigma_rad_s, "gyro_sigma_rad_s");
    set!(gps_sigma_m, "gps_sigma_m");
    set!(gps_sigma_m_s, "gps_sigma_m_s");
    set!(atmosphere, "atmosphere");
    c.space_weather = space_weather_from_dict(d)?;
    set!(magnetic_field, "magnetic_field");
    set!(onboard_field, "onboard_field");
    set!(gravity_gradient, "gravity_gradient");
    set!(use_eop, "use_eop");
    set!(duration_s, "duration_s");
    set!(stop_altitude_m, "stop_altitude_m");
    set!(substeps_torquer, "substeps_torquer");
    set!(substeps_measure, "substeps_measure");
    set!(sample_interval_s, "sample_interval_s");
    set!(seed, "seed");
    if let Some(b) = get::<[f64; 3]>(d, "magnetometer_bias_t")? {
        c.magnetometer_bias_t = Vector3::from(b);
    }
    if let Some(b) = get::<[f64; 3]>(d, "gyro_bias_rad_s")? {
        c.gyro_bias_rad_s = Vector3::from(b);
    }
    c.law = match get::<String>(d, "law")?.as_deref().unwrap_or("gyro") {
        "gyro" => ControlLaw::Gyro,
        "magnetometer" => ControlLaw::Magnetometer,
        o => {
            return Err(to_py(invalid(
                "control.law",
                format!("unknown '{o}'; allowed: gyro, magnetometer"),
            )))
        }
    };
    if let Some(g) = get::<String>(d, "gravity")? {
        c.gravity = GravityModel::from_tag(&g).map_err(to_py)?;
    }
    if let Some(m) = get::<String>(d, "thrust_model")? {
        c.thrust_model = ThrustModel::from_tag(&m).map_err(to_py)?;
    }
    let engine: String = get(d, "engine")?.unwrap_or_else(|| "electrospray".into());
    let mut thruster = if engine == "custom" {
        let t: f64 = req(d, "thrust_n")?;
        let isp: f64 = req(d, "isp_s")?;
        Thruster::new("custom", t, isp, 0.0, 0.0, None).map_err(to_py)?
    } else {
        Thruster::from_tag(&engine).map_err(to_py)?
    };
    if engine != "custom" {
        if let Some(t) = get::<f64>(d, "thrust_n")? {
            thruster.thrust_n = t;
        }
        if let Some(i) = get::<f64>(d, "isp_s")? {
            thruster.isp_s = i;
        }
    }
    if let Some(l) = get::<f64>(d, "lifetime_s")? {
        thruster.lifetime_s = Some(l);
        c.enforce_lifetime = true;
    }
    c.thruster = thruster;
    c.validate().map_err(to_py)?;
    Ok(c)
}

fn rows<'py, const N: usize>(
    py: Python<'py>,
    v: &[[f64; N]],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flat_map(|r| r.iter().copied()).collect();
    PyArray1::from_vec(py, flat).reshape([v.len(), N])
}

/// Runs a P1 simulation. `progress(fraction)` is called now and then (with the GIL); if it raises,
/// or Ctrl-C is pressed, the run stops with that error.
#[pyfunction]
#[pyo3(signature = (config, progress=None))]
fn p1_simulate<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyDict>,
    progress: Option<PyObject>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_from_dict(config)?;
    let mut py_err: Option<PyErr> = None;
    let res = py.allow_threads(|| {
        let mut cb = |f: f64| -> bool {
            Python::with_gil(|py| {
                if let Err(e) = py.check_signals() {
                    py_err = Some(e);
                    return false;
                }
                if let Some(p) = &progress {
                    if let Err(e) = p.call1(py, (f,)) {
                        py_err = Some(e);
                        return false;
                    }
                }
                true
            })
        };
        simulate_p1(&cfg, &mut cb)
    });
    if let Some(e) = py_err {
        return Err(e);
    }
    let res = res.map_err(to_py)?;
    let s = &res.series;
    let series = PyDict::new(py);
    series.set_item("t_s", PyArray1::from_slice(py, &s.t_s))?;
    series.set_item("r_gcrf_m", rows(py, &s.r_gcrf_m)?)?;
    series.set_item("v_gcrf_m_s", rows(py, &s.v_gcrf_m_s)?)?;
    series.set_item("quaternion", rows(py, &s.quaternion)?)?;
    series.set_item("omega_body_rad_s", rows(py, &s.omega_body_rad_s)?)?;
    series.set_item("dipole_a_m2", rows(py, &s.dipole_a_m2)?)?;
    series.set_item("b_body_t", rows(py, &s.b_body_t)?)?;
    series.set_item("thruster_on", PyArray1::from_vec(py, s.thruster_on.clone()))?;
    series.set_item(
        "tracking_error_deg",
        PyArray1::from_slice(py, &s.tracking_error_deg),
    )?;
    series.set_item("b_lvlh_x_t", PyArray1::from_slice(py, &s.b_lvlh_x_t))?;
    series.set_item("altitude_m", PyArray1::from_slice(py, &s.altitude_m))?;
    series.set_item("mass_kg", PyArray1::from_slice(py, &s.mass_kg))?;
    let m = &res.summary;
    let summary = PyDict::new(py);
    summary.set_item("deorbited", m.deorbited)?;
    summary.set_item("deorbit_time_s", m.deorbit_time_s)?;
    summary.set_item("end_time_s", m.end_time_s)?;
    summary.set_item("initial_perigee_altitude_m", m.initial_perigee_altitude_m)?;
    summary.set_item("final_perigee_altitude_m", m.final_perigee_altitude_m)?;
    summary.set_item("final_apogee_altitude_m", m.final_apogee_altitude_m)?;
    summary.set_item("final_altitude_m", m.final_altitude_m)?;
    summary.set_item(
        "tracking_error_deg_median_after_1d",
        m.tracking_error_deg_median_after_1d,
    )?;
    summary.set_item(
        "tracking_error_deg_max_after_1d",
        m.tracking_error_deg_max_after_1d,
    )?;
    summary.set_item("thruster_on_time_s", m.thruster_on_time_s)?;
    summary.set_item("thruster_duty_fraction", m.thruster_duty_fraction)?;
    summary.set_item("thruster_exhausted", m.thruster_exhausted)?;
    summary.set_item("propellant_used_kg", m.propellant_used_kg)?;
    summary.set_item("cycles", m.cycles)?;
    summary.set_item("steps", m.steps)?;
    let out = PyDict::new(py);
    out.set_item("series", series)?;
    out.set_item("summary", summary)?;
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(p1_simulate, m)?)?;
    Ok(())
}
