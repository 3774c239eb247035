//! Environment queries.

use crate::errors::to_py;
use deorbit_core::environment::atmosphere::AtmosphereModel;
use deorbit_core::environment::atmosphere::{ExponentialAtmosphere, Us76};
use deorbit_core::environment::magnetic::FieldModel;
use deorbit_core::environment::magnetic::{Igrf, IgrfGeneration};
use deorbit_core::environment::space_weather::SpaceWeatherAt;
use deorbit_core::error::{check_range, invalid};
use deorbit_core::frames::{dcm_ned_itrf, itrf_from_geodetic};
use deorbit_core::sim::environment::{
    build_atmosphere, build_magnetic_field, check_space_weather_coverage,
    SpaceWeatherConfig as SpaceWeatherSpec,
};
use deorbit_core::time::Epoch;
use pyo3::prelude::*;

fn epoch(text: &str) -> PyResult<Epoch> {
    Epoch::from_iso(text).map_err(to_py)
}

/// Geomagnetic field (north, east, down) in nT at a geodetic point.
#[pyfunction]
#[pyo3(signature = (model, date, lat_deg, lon_deg, alt_km))]
fn field_ned_nT(
    model: &str,
    date: &str,
    lat_deg: f64,
    lon_deg: f64,
    alt_km: f64,
) -> PyResult<(f64, f64, f64)> {
    let e = epoch(date)?;
    let model = FieldModel::from_tag(model).map_err(to_py)?;
    let gen = match model {
        FieldModel::Igrf14 => Some(IgrfGeneration::Igrf14),
        FieldModel::Igrf13 => Some(IgrfGeneration::Igrf13),
        FieldModel::Igrf12 => Some(IgrfGeneration::Igrf12),
        _ => None,
    };
    if let Some(g) = gen {
        let m = Igrf::new(g);
        let [n, ea, d] = m
            .field_ned_nT(&e, lat_deg, lon_deg, alt_km)
            .map_err(to_py)?;
        return Ok((n, ea, d));
    }
    check_range("lat_deg", lat_deg, -90.0, 90.0).map_err(to_py)?;
    check_range("lon_deg", lon_deg, -360.0, 360.0).map_err(to_py)?;
    check_range("alt_km", alt_km, 0.0, 100_000.0).map_err(to_py)?;
    let field = build_magnetic_field(model, &e).map_err(to_py)?;
    let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
    let r = itrf_from_geodetic(lat, lon, alt_km * 1000.0).map_err(to_py)?;
    let b = dcm_ned_itrf(lat, lon) * field.field_itrf_T(&e, &r) * 1e9;
    Ok((b.x, b.y, b.z))
}

/// Total mass density (kg/m^3). Indices: constants if all three are given, else the shipped table.
#[pyfunction]
#[pyo3(signature = (model, alt_km, lat_deg=0.0, lon_deg=0.0, date="2018-01-01T00:00:00Z", f107=None, f107a=None, ap=None))]
#[allow(clippy::too_many_arguments)]
fn density_kg_m3(
    model: &str,
    alt_km: f64,
    lat_deg: f64,
    lon_deg: f64,
    date: &str,
    f107: Option<f64>,
    f107a: Option<f64>,
    ap: Option<f64>,
) -> PyResult<f64> {
    check_range("lat_deg", lat_deg, -90.0, 90.0).map_err(to_py)?;
    check_range("lon_deg", lon_deg, -360.0, 360.0).map_err(to_py)?;
    let model = AtmosphereModel::from_tag(model).map_err(to_py)?;
    match model {
        AtmosphereModel::Us76 => {
            return Us76::new()
                .density_at_altitude(alt_km * 1000.0)
                .map_err(to_py);
        }
        AtmosphereModel::Exponential => {
            return ExponentialAtmosphere::new()
                .density_at_altitude(alt_km * 1000.0)
                .map_err(to_py);
        }
        _ => {}
    }
    check_range("alt_km", alt_km, 0.0, 1000.0).map_err(to_py)?;
    let e = epoch(date)?;
    let atm = build_atmosphere(model, false).ok_or_else(|| {
        to_py(invalid(
            "model",
            "'none' has no density; allowed: us76, nrlmsise00, exponential",
        ))
    })?;
    let spec = match (f107, f107a, ap) {
        (Some(a), Some(b), Some(c)) => SpaceWeatherSpec::Constant {
            f107: a,
            f107a: b,
            ap: c,
            continuous_time: false,
        },
        (None, None, None) => SpaceWeatherSpec::Table {
            text: None,
            interpolation: deorbit_core::environment::space_weather::Interpolation::Step,
            ap_history: false,
        },
        _ => {
            return Err(to_py(invalid(
                "f107",
                "give all of f107, f107a and ap, or none of them (shipped table)",
            )))
        }
    };
    let sw = spec.build().map_err(to_py)?;
    check_space_weather_coverage(sw.as_ref(), &e, &e).map_err(to_py)?;
    let at: SpaceWeatherAt = sw.at(&e);
    let (lat, lon) = (lat_deg.to_radians(), lon_deg.to_radians());
    let r = itrf_from_geodetic(lat, lon, alt_km * 1000.0).map_err(to_py)?;
    Ok(atm.density_kg_m3(&e, &r, alt_km * 1000.0, &at))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(field_ned_nT, m)?)?;
    m.add_function(wrap_pyfunction!(density_kg_m3, m)?)?;
    Ok(())
}
