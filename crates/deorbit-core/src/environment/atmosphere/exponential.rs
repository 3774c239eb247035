//! Piecewise exponential atmosphere (Vallado, Fundamentals of Astrodynamics, Table 8-4).
//! OWNER: env helper.

use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::Result;
use crate::time::Epoch;
use crate::Vector3;

#[derive(Clone, Debug, Default)]
pub struct ExponentialAtmosphere {}

impl ExponentialAtmosphere {
    pub fn new() -> ExponentialAtmosphere {
        ExponentialAtmosphere {}
    }
    /// Density at geodetic altitude; errors below 0 m (names `alt_km`).
    pub fn density_at_altitude(&self, _alt_m: f64) -> Result<f64> {
        todo!()
    }
}

impl Atmosphere for ExponentialAtmosphere {
    fn density_kg_m3(
        &self,
        _epoch: &Epoch,
        _r: &Vector3,
        _alt_m: f64,
        _sw: &SpaceWeatherAt,
    ) -> f64 {
        todo!()
    }
    fn name(&self) -> &'static str {
        "exponential"
    }
}
