//! The one environment builder: scenario tags become the model objects every simulation uses
//! (gravity, atmosphere, space-weather indices, geomagnetic field), built once per run and shared
//! by the force models (docs/architecture.md).

use crate::environment::atmosphere::{
    Atmosphere, AtmosphereModel, ExponentialAtmosphere, Nrlmsise00, Us76,
};
use crate::environment::gravity::{Gravity, GravityModel};
use crate::environment::magnetic::{Dipole, FieldModel, Igrf, IgrfGeneration, MagneticField};
use crate::environment::space_weather::{
    ConstantSpaceWeather, CssiTable, Interpolation, SpaceWeather, SpaceWeatherAt, TableSpaceWeather,
};
use crate::error::{invalid, Result};
use crate::frames::TerrestrialFrame;
use crate::limits::check;
use crate::time::Epoch;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Equatorial field of the aligned dipole (T), the value the Floquet analysis uses.
pub const ALIGNED_DIPOLE_B0_T: f64 = 29.87e-6;

/// How the space-weather indices are supplied.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpaceWeatherConfig {
    /// Constant F10.7 (sfu), 81-day mean F10.7 and daily Ap. `continuous_time` gives
    /// NRLMSISE-00 a fractional day of year (no density jump at UTC midnight; the P2 guidance's
    /// continuous-time density).
    Constant {
        f107: f64,
        f107a: f64,
        ap: f64,
        #[serde(default)]
        continuous_time: bool,
    },
    /// The shipped CSSI table (`text` = None), or a user table given as text.
    Table {
        #[serde(default)]
        text: Option<String>,
        #[serde(default)]
        interpolation: Interpolation,
        #[serde(default)]
        ap_history: bool,
    },
}

impl Default for SpaceWeatherConfig {
    fn default() -> Self {
        SpaceWeatherConfig::Constant {
            f107: 150.0,
            f107a: 150.0,
            ap: 4.0,
            continuous_time: false,
        }
    }
}

impl SpaceWeatherConfig {
    /// Whether NRLMSISE-00 reads these indices continuously in time (cubic table): it then also
    /// takes a fractional day of year, so its density has no jump at UTC midnight.
    pub fn is_continuous(&self) -> bool {
        matches!(
            self,
            SpaceWeatherConfig::Table {
                interpolation: Interpolation::Cubic,
                ..
            } | SpaceWeatherConfig::Constant {
                continuous_time: true,
                ..
            }
        )
    }

    /// How often an atmosphere reading these indices jumps (s): every UTC midnight (the integer
    /// day of year of NRLMSISE-00, even with constant indices, and the daily indices), or every
    /// 3 h with the Ap history; None in continuous time.
    pub fn jump_interval_s(&self) -> Option<f64> {
        match self {
            SpaceWeatherConfig::Constant {
                continuous_time: true,
                ..
            } => None,
            SpaceWeatherConfig::Constant { .. } => Some(crate::constants::DAY_S),
            SpaceWeatherConfig::Table {
                interpolation: Interpolation::Cubic,
                ..
            } => None,
            SpaceWeatherConfig::Table {
                ap_history: true, ..
            } => Some(3.0 * crate::constants::HOUR_S),
            SpaceWeatherConfig::Table { .. } => Some(crate::constants::DAY_S),
        }
    }

    pub fn validate(&self) -> Result<()> {
        if let SpaceWeatherConfig::Constant {
            f107, f107a, ap, ..
        } = self
        {
            check("environment.f107", *f107)?;
            check("environment.f107a", *f107a)?;
            check("environment.ap", *ap)?;
        }
        Ok(())
    }

    /// The index provider.
    pub fn build(&self) -> Result<Arc<dyn SpaceWeather>> {
        self.validate()?;
        match self {
            SpaceWeatherConfig::Constant {
                f107, f107a, ap, ..
            } => Ok(Arc::new(ConstantSpaceWeather(SpaceWeatherAt {
                f107: *f107,
                f107a: *f107a,
                ap_daily: *ap,
                ap_history: None,
            }))),
            SpaceWeatherConfig::Table {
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
}

/// Which environment models a simulation uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvironmentConfig {
    pub gravity: GravityModel,
    pub atmosphere: AtmosphereModel,
    pub space_weather: SpaceWeatherConfig,
    /// The true geomagnetic field; None: no field is needed (orbit-only runs).
    pub magnetic_field: Option<FieldModel>,
    /// The onboard field model (flight software); None: the same as the truth.
    pub onboard_field: Option<FieldModel>,
    /// IERS Earth-orientation parameters in the GCRF ↔ ITRF rotation.
    pub use_eop: bool,
}

impl Default for EnvironmentConfig {
    fn default() -> Self {
        EnvironmentConfig {
            gravity: GravityModel::J2,
            atmosphere: AtmosphereModel::Nrlmsise00,
            space_weather: SpaceWeatherConfig::default(),
            magnetic_field: None,
            onboard_field: None,
            use_eop: true,
        }
    }
}

/// The built models, shared by every force model of a run.
#[derive(Clone)]
pub struct Environment {
    pub gravity: Gravity,
    pub atmosphere: Option<Arc<dyn Atmosphere>>,
    pub space_weather: Arc<dyn SpaceWeather>,
    pub magnetic_field: Option<Arc<dyn MagneticField>>,
    /// The onboard model; the same object as `magnetic_field` when they are the same model.
    pub onboard_field: Option<Arc<dyn MagneticField>>,
    pub onboard_is_truth: bool,
    /// Density multiplier applied to the model (1 = none).
    pub density_scale: f64,
    pub use_eop: bool,
    /// The frame every [`Environment::frame`] clones: its precession–nutation node cache is
    /// shared by all of them.
    frame_proto: TerrestrialFrame,
}

impl Environment {
    /// Builds the models of `cfg` for a run over [start, end]: the space-weather table must cover
    /// it (when the atmosphere reads indices) and IGRF must be valid at both ends.
    pub fn build(cfg: &EnvironmentConfig, start: &Epoch, end: &Epoch) -> Result<Environment> {
        let atmosphere = build_atmosphere(cfg.atmosphere, cfg.space_weather.is_continuous());
        let space_weather = cfg.space_weather.build()?;
        let field = |m: Option<FieldModel>| -> Result<Option<Arc<dyn MagneticField>>> {
            m.map(|m| {
                build_magnetic_field(m, start)?;
                build_magnetic_field(m, end)
            })
            .transpose()
        };
        let magnetic_field = field(cfg.magnetic_field)?;
        let onboard_is_truth =
            cfg.onboard_field.is_none() || cfg.onboard_field == cfg.magnetic_field;
        let onboard_field = if onboard_is_truth {
            magnetic_field.clone()
        } else {
            field(cfg.onboard_field)?
        };
        let env = Environment {
            gravity: Gravity::new(cfg.gravity),
            atmosphere,
            space_weather,
            magnetic_field,
            onboard_field,
            onboard_is_truth,
            density_scale: 1.0,
            use_eop: cfg.use_eop,
            frame_proto: TerrestrialFrame::new(cfg.use_eop),
        };
        env.check_coverage(start, end)?;
        Ok(env)
    }

    /// Whether the atmosphere reads space-weather indices.
    pub fn uses_space_weather(&self) -> bool {
        self.atmosphere
            .as_ref()
            .is_some_and(|a| a.uses_space_weather())
    }

    /// Errors (naming `epoch`) unless the indices cover [start, end] when they are needed.
    pub fn check_coverage(&self, start: &Epoch, end: &Epoch) -> Result<()> {
        if self.uses_space_weather() {
            check_space_weather_coverage(self.space_weather.as_ref(), start, end)?;
        }
        Ok(())
    }

    /// A fresh Earth-orientation evaluator (each integrator keeps its own cache).
    pub fn frame(&self) -> TerrestrialFrame {
        self.frame_proto.clone()
    }
}

/// The atmosphere of a tag (`None` for no atmosphere). `continuous_time` gives NRLMSISE-00 a
/// fractional day of year (docs/models.md#nrlmsise-00).
pub fn build_atmosphere(
    model: AtmosphereModel,
    continuous_time: bool,
) -> Option<Arc<dyn Atmosphere>> {
    match model {
        AtmosphereModel::None => None,
        AtmosphereModel::Us76 => Some(Arc::new(Us76::new())),
        AtmosphereModel::Nrlmsise00 => Some(Arc::new(
            Nrlmsise00::new().with_continuous_doy(continuous_time),
        )),
        AtmosphereModel::Exponential => Some(Arc::new(ExponentialAtmosphere::new())),
    }
}

/// The geomagnetic field of a tag; `epoch` fixes the tilted dipole and is checked against the
/// IGRF generation's validity.
pub fn build_magnetic_field(model: FieldModel, epoch: &Epoch) -> Result<Arc<dyn MagneticField>> {
    let igrf = |g| -> Result<Arc<dyn MagneticField>> {
        let m = Igrf::new(g);
        m.check_epoch(epoch)?;
        Ok(Arc::new(m))
    };
    match model {
        FieldModel::Igrf14 => igrf(IgrfGeneration::Igrf14),
        FieldModel::Igrf13 => igrf(IgrfGeneration::Igrf13),
        FieldModel::Igrf12 => igrf(IgrfGeneration::Igrf12),
        FieldModel::Dipole => Ok(Arc::new(Dipole::tilted_igrf(epoch))),
        FieldModel::AlignedDipole => Ok(Arc::new(Dipole::aligned(ALIGNED_DIPOLE_B0_T))),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constants::DAY_S;

    #[test]
    fn onboard_field_shares_the_truth_object_when_the_same() {
        let e = Epoch::from_iso("2018-01-01").unwrap();
        let cfg = EnvironmentConfig {
            magnetic_field: Some(FieldModel::Igrf12),
            ..Default::default()
        };
        let env = Environment::build(&cfg, &e, &e.plus_seconds(DAY_S)).unwrap();
        assert!(env.onboard_is_truth);
        let a = env.magnetic_field.as_ref().unwrap();
        let b = env.onboard_field.as_ref().unwrap();
        assert!(Arc::ptr_eq(a, b));
        let cfg = EnvironmentConfig {
            magnetic_field: Some(FieldModel::Igrf12),
            onboard_field: Some(FieldModel::Dipole),
            ..Default::default()
        };
        let env = Environment::build(&cfg, &e, &e).unwrap();
        assert!(!env.onboard_is_truth);
        assert_eq!(env.onboard_field.as_ref().unwrap().name(), "dipole");
    }

    #[test]
    fn igrf_validity_is_checked_at_both_ends() {
        let e = Epoch::from_iso("2019-12-01").unwrap();
        let cfg = EnvironmentConfig {
            magnetic_field: Some(FieldModel::Igrf12),
            ..Default::default()
        };
        // IGRF-12 is defined to 2020.0
        assert!(Environment::build(&cfg, &e, &e.plus_seconds(200.0 * DAY_S)).is_err());
    }

    #[test]
    fn index_jumps_daily_unless_continuous() {
        // NRLMSISE-00's integer day of year jumps at UTC midnight even with constant indices
        assert_eq!(
            SpaceWeatherConfig::default().jump_interval_s(),
            Some(crate::constants::DAY_S)
        );
        let table = |interpolation, ap_history| SpaceWeatherConfig::Table {
            text: None,
            interpolation,
            ap_history,
        };
        assert_eq!(
            table(Interpolation::Step, true).jump_interval_s(),
            Some(3.0 * crate::constants::HOUR_S)
        );
        assert_eq!(table(Interpolation::Cubic, true).jump_interval_s(), None);
        assert!(table(Interpolation::Cubic, false).is_continuous());
        let smooth = SpaceWeatherConfig::Constant {
            f107: 150.0,
            f107a: 150.0,
            ap: 4.0,
            continuous_time: true,
        };
        assert!(smooth.is_continuous());
        assert_eq!(smooth.jump_interval_s(), None);
    }

    #[test]
    fn constant_indices_are_range_checked() {
        let sw = SpaceWeatherConfig::Constant {
            f107: f64::NAN,
            f107a: 150.0,
            ap: 4.0,
            continuous_time: false,
        };
        let e = sw.build().err().unwrap().to_string();
        assert!(e.contains("environment.f107"), "{e}");
    }
}
