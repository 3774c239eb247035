//! Model selection by tag (the one place scenario tags become trait objects).

use crate::environment::atmosphere::{Atmosphere, ExponentialAtmosphere, Nrlmsise00, Us76};
use crate::environment::magnetic::{Dipole, Igrf, IgrfGeneration, MagneticField};
use crate::environment::space_weather::{
    ConstantSpaceWeather, CssiTable, Interpolation, SpaceWeather, SpaceWeatherAt, TableSpaceWeather,
};
use crate::error::{check_range, invalid, Result};
use crate::time::Epoch;
use std::sync::Arc;

pub const ATMOSPHERE_TAGS: &str = "none, us76, nrlmsise00, exponential";
pub const FIELD_TAGS: &str = "igrf14, igrf13, igrf12, dipole";

/// `none` -> None. NRLMSISE-00 uses the integer day of year, as published.
pub fn build_atmosphere(tag: &str) -> Result<Option<Arc<dyn Atmosphere>>> {
    build_atmosphere_with(tag, false)
}

/// As [`build_atmosphere`]; `continuous_time` gives NRLMSISE-00 a fractional day of year so its
/// density has no jump at UTC midnight (SPEC B.8, with cubic index interpolation).
pub fn build_atmosphere_with(
    tag: &str,
    continuous_time: bool,
) -> Result<Option<Arc<dyn Atmosphere>>> {
    Ok(match tag {
        "none" => None,
        "us76" => Some(Arc::new(Us76::new())),
        "nrlmsise00" => Some(Arc::new(
            Nrlmsise00::new().with_continuous_doy(continuous_time),
        )),
        "exponential" => Some(Arc::new(ExponentialAtmosphere::new())),
        other => {
            return Err(invalid(
                "atmosphere",
                format!("unknown model '{other}'; allowed: {ATMOSPHERE_TAGS}"),
            ))
        }
    })
}

/// Geomagnetic field by tag; `epoch` is used for the tilted dipole and to check IGRF validity.
pub fn build_magnetic_field(tag: &str, epoch: &Epoch) -> Result<Arc<dyn MagneticField>> {
    let igrf = |g| -> Result<Arc<dyn MagneticField>> {
        let m = Igrf::new(g);
        m.check_epoch(epoch)?;
        Ok(Arc::new(m))
    };
    match tag {
        "igrf14" | "igrf" => igrf(IgrfGeneration::Igrf14),
        "igrf13" => igrf(IgrfGeneration::Igrf13),
        "igrf12" => igrf(IgrfGeneration::Igrf12),
        "dipole" => Ok(Arc::new(Dipole::tilted_igrf(epoch))),
        "aligned_dipole" => Ok(Arc::new(Dipole::aligned(29.87e-6))),
        other => Err(invalid(
            "magnetic_field",
            format!("unknown model '{other}'; allowed: {FIELD_TAGS}, aligned_dipole"),
        )),
    }
}

/// How space weather is supplied.
#[derive(Clone, Debug, PartialEq)]
pub enum SpaceWeatherSpec {
    Constant {
        f107: f64,
        f107a: f64,
        ap: f64,
    },
    /// The shipped CSSI table, or a user table given as text.
    Table {
        text: Option<String>,
        interpolation: Interpolation,
        ap_history: bool,
    },
}

pub fn build_space_weather(spec: &SpaceWeatherSpec) -> Result<Arc<dyn SpaceWeather>> {
    match spec {
        SpaceWeatherSpec::Constant { f107, f107a, ap } => {
            check_range("f107", *f107, 0.0, 1000.0)?;
            check_range("f107a", *f107a, 0.0, 1000.0)?;
            check_range("ap", *ap, 0.0, 400.0)?;
            Ok(Arc::new(ConstantSpaceWeather(SpaceWeatherAt {
                f107: *f107,
                f107a: *f107a,
                ap_daily: *ap,
                ap_history: None,
            })))
        }
        SpaceWeatherSpec::Table {
            text,
            interpolation,
            ap_history,
        } => {
            let table = match text {
                Some(t) => Arc::new(CssiTable::parse(t)?),
                None => CssiTable::shipped_arc(),
            };
            Ok(Arc::new(TableSpaceWeather::new(
                table,
                *interpolation,
                *ap_history,
            )))
        }
    }
}

/// Errors (naming `epoch`) unless the source (a table; constant indices always pass) covers
/// [start, end].
pub fn check_space_weather_coverage(
    space_weather: &dyn SpaceWeather,
    start: &Epoch,
    end: &Epoch,
) -> Result<()> {
    if let Some((lo, hi)) = space_weather.coverage_mjd() {
        for e in [start, end] {
            let m = e.mjd_utc();
            if m < lo + 3.0 || m > hi - 1.0 {
                let day = |mjd: f64| {
                    let (y, mo, d) = crate::time::calendar_from_mjd(mjd.floor() as i64);
                    format!("{y:04}-{mo:02}-{d:02}")
                };
                return Err(invalid(
                    "epoch",
                    format!(
                        "{e} is outside the space-weather table, which covers {} to {} (3 days of history \
                         are needed before the start); use constant indices or a newer table",
                        day(lo + 3.0),
                        day(hi - 1.0)
                    ),
                ));
            }
        }
    }
    Ok(())
}
