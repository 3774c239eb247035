//! The one-shot propagation as its callers give it (the `propagate` binding, the Python
//! `deorbit.orbit.propagate`): every option with its default, in the callers' units and tags, and
//! the conversion to a [`PropagationConfig`] (tags parsed, km to m, C_d·A/m to a ballistic
//! coefficient, the space weather from the three indices or a table).

use crate::dynamics::ballistic::BallisticSchedule;
use crate::environment::atmosphere::AtmosphereModel;
use crate::environment::gravity::GravityModel;
use crate::environment::space_weather::Interpolation;
use crate::error::{invalid, Result};
use crate::integrate::Method;
use crate::sim::environment::SpaceWeatherConfig;
use crate::sim::propagate::PropagationConfig;
use crate::time::Epoch;
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// A propagation request: the start (ISO epoch, GCRF state), the duration and the options; the
/// defaults are J2 without atmosphere, the shipped space-weather table, C_d 2.2 (used only with an atmosphere), 60 s output,
/// DOP853 at rtol 1e-10 and atol 1e-4 m, with the EOP. Tags and the epoch stay text until
/// [`PropagationInput::to_config`], which checks them with the core's own parsers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PropagationInput {
    pub epoch: String,
    pub r_gcrf_m: [f64; 3],
    pub v_gcrf_m_s: [f64; 3],
    pub duration_s: f64,
    pub gravity: String,
    pub atmosphere: String,
    /// Constant indices: all three or none (then the table).
    pub f107: Option<f64>,
    pub f107a: Option<f64>,
    pub ap: Option<f64>,
    /// A space-weather table (CSSI format); None: the shipped one.
    pub space_weather_text: Option<String>,
    pub interpolation: String,
    pub ap_history: bool,
    pub cd: f64,
    pub area_m2: f64,
    pub mass_kg: f64,
    pub stop_altitude_km: Option<f64>,
    pub output_step_s: f64,
    pub method: String,
    pub rtol: f64,
    pub atol_m: f64,
    pub use_eop: bool,
    /// The Moon's and the Sun's gravity (off: the P1/P2 simulations and `deorbit propagate` are
    /// LEO; the lifetime fit turns it on beyond LEO, as its predictions do).
    pub third_bodies: bool,
}

impl Default for PropagationInput {
    fn default() -> Self {
        PropagationInput {
            epoch: String::new(),
            r_gcrf_m: [0.0; 3],
            v_gcrf_m_s: [0.0; 3],
            duration_s: 0.0,
            gravity: GravityModel::J2.tag().into(),
            atmosphere: AtmosphereModel::None.tag().into(),
            f107: None,
            f107a: None,
            ap: None,
            space_weather_text: None,
            interpolation: Interpolation::Step.tag().into(),
            ap_history: false,
            cd: 2.2,
            area_m2: 0.0,
            mass_kg: 1.0,
            stop_altitude_km: None,
            output_step_s: 60.0,
            method: Method::DormandPrince853.tag().into(),
            rtol: 1e-10,
            atol_m: 1e-4,
            use_eop: true,
            third_bodies: false,
        }
    }
}

impl PropagationInput {
    /// The core's configuration (checked further by the propagator itself).
    pub fn to_config(&self) -> Result<PropagationConfig> {
        let e = Epoch::from_iso(&self.epoch)?;
        let mut cfg = PropagationConfig::new(
            e,
            Vector3::from(self.r_gcrf_m),
            Vector3::from(self.v_gcrf_m_s),
            self.duration_s,
        );
        cfg.gravity = GravityModel::from_tag(&self.gravity)?;
        cfg.atmosphere = AtmosphereModel::from_tag(&self.atmosphere)?;
        let interp = Interpolation::from_tag(&self.interpolation)?;
        cfg.space_weather = match (self.f107, self.f107a, self.ap) {
            (Some(a), Some(b), Some(c)) => SpaceWeatherConfig::Constant {
                f107: a,
                f107a: b,
                ap: c,
                continuous_time: false,
            },
            (None, None, None) => SpaceWeatherConfig::Table {
                text: self.space_weather_text.clone(),
                interpolation: interp,
                ap_history: self.ap_history,
            },
            _ => {
                return Err(invalid(
                    "f107",
                    "give all of f107, f107a and ap, or none of them (table)",
                ))
            }
        };
        cfg.ballistic = if cfg.atmosphere == AtmosphereModel::None {
            BallisticSchedule::None
        } else {
            BallisticSchedule::from_cd_area_mass(self.cd, self.area_m2, self.mass_kg)?
        };
        cfg.stop_altitude_m = self.stop_altitude_km.map(|h| h * 1000.0);
        cfg.output_step_s = self.output_step_s;
        cfg.method = Method::from_tag(&self.method)?;
        cfg.rtol = self.rtol;
        cfg.atol_m = self.atol_m;
        cfg.use_eop = self.use_eop;
        cfg.third_bodies = self.third_bodies;
        Ok(cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_propagation_configs() {
        let input = PropagationInput {
            epoch: "2018-01-01T00:00:00Z".into(),
            r_gcrf_m: [6.778e6, 0.0, 0.0],
            v_gcrf_m_s: [0.0, 7.67e3, 0.0],
            duration_s: 3600.0,
            ..Default::default()
        };
        let cfg = input.to_config().unwrap();
        let mut want = PropagationConfig::new(
            Epoch::from_iso("2018-01-01T00:00:00Z").unwrap(),
            Vector3::new(6.778e6, 0.0, 0.0),
            Vector3::new(0.0, 7.67e3, 0.0),
            3600.0,
        );
        // the one difference: without indices the space weather is the shipped table
        want.space_weather = SpaceWeatherConfig::Table {
            text: None,
            interpolation: Interpolation::Step,
            ap_history: false,
        };
        assert_eq!(format!("{cfg:?}"), format!("{want:?}"));
        let bad = PropagationInput {
            f107: Some(70.0),
            ..input
        };
        assert!(bad.to_config().unwrap_err().to_string().contains("f107"));
    }
}
