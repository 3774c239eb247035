//! Model selection by tag (the one place scenario tags become trait objects).

use crate::environment::atmosphere::{Atmosphere, ExponentialAtmosphere, Nrlmsise00, Us76};
use crate::environment::magnetic::{Dipole, Igrf, IgrfGeneration, MagneticField};
use crate::environment::space_weather::{
    ConstantSpaceWeather, CssiTable, Interpolation, SpaceWeather, SpaceWeatherAt,
};
use crate::error::{check_range, invalid, Result};
use crate::time::Epoch;
use std::sync::Arc;

pub const ATMOSPHERE_TAGS: &str = "none, us76, nrlmsise00, exponential";
pub const FIELD_TAGS: &str = "igrf14, igrf13, igrf12, dipole";

/// `none` -> None.
pub fn build_atmosphere(tag: &str) -> Result<Option<Arc<dyn Atmosphere>>> {
    Ok(match tag {
        "none" => None,
        "us76" => Some(Arc::new(Us76::new())),
        "nrlmsise00" => Some(Arc::new(Nrlmsise00::new())),
        "exponential" => Some(Arc::new(ExponentialAtmosphere::new())),
        other => {
            return Err(invalid("atmosphere", format!("unknown model '{other}'; allowed: {ATMOSPHERE_TAGS}")))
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
        other => Err(invalid("magnetic_field", format!("unknown model '{other}'; allowed: {FIELD_TAGS}, aligned_dipole"))),
    }
}

/// How space weather is supplied.
#[derive(Clone, Debug, PartialEq)]
pub enum SpaceWeatherSpec {
    Constant { f107: f64, f107a: f64, ap: f64 },
    /// The shipped CSSI table, or a user table given as text.
    Table { text: Option<String>, interpolation: Interpolation, ap_history: bool },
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
        SpaceWeatherSpec::Table { text, interpolation, ap_history } => {
            let table = match text {
                Some(t) => TableRef::Owned(Arc::new(CssiTable::parse(t)?)),
                None => TableRef::Shipped(CssiTable::shipped()),
            };
            Ok(Arc::new(TableIndices { table, interpolation: *interpolation, ap_history: *ap_history }))
        }
    }
}

enum TableRef {
    Shipped(&'static CssiTable),
    Owned(Arc<CssiTable>),
}

/// Indices read from a CSSI table. Coverage is checked before a run starts
/// ([`check_space_weather_coverage`]); should a call still fall outside, the nearest covered
/// instant is used rather than failing mid-integration.
struct TableIndices {
    table: TableRef,
    interpolation: Interpolation,
    ap_history: bool,
}

impl TableIndices {
    fn table(&self) -> &CssiTable {
        match &self.table {
            TableRef::Shipped(t) => t,
            TableRef::Owned(t) => t,
        }
    }
}

impl SpaceWeather for TableIndices {
    fn at(&self, epoch: &Epoch) -> SpaceWeatherAt {
        let t = self.table();
        match t.indices(epoch, self.interpolation, self.ap_history) {
            Ok(v) => v,
            Err(_) => {
                let (lo, hi) = t.coverage_mjd();
                let mjd = epoch.mjd_utc().clamp(lo + 3.0, hi - 1.0);
                let e = epoch.plus_seconds((mjd - epoch.mjd_utc()) * 86_400.0);
                t.indices(&e, self.interpolation, self.ap_history).unwrap_or_default()
            }
        }
    }
}

/// Errors (naming `epoch`) unless the shipped or given table covers [start, end].
pub fn check_space_weather_coverage(spec: &SpaceWeatherSpec, start: &Epoch, end: &Epoch) -> Result<()> {
    if let SpaceWeatherSpec::Table { text, .. } = spec {
        let owned;
        let table: &CssiTable = match text {
            Some(t) => {
                owned = CssiTable::parse(t)?;
                &owned
            }
            None => CssiTable::shipped(),
        };
        let (lo, hi) = table.coverage_mjd();
        for e in [start, end] {
            let m = e.mjd_utc();
            if m < lo + 3.0 || m > hi - 1.0 {
                return Err(invalid(
                    "epoch",
                    format!("{e} is outside the space-weather table ({lo:.0}..{hi:.0} MJD, with 3 days of history needed); use constant indices or a newer table"),
                ));
            }
        }
    }
    Ok(())
}
