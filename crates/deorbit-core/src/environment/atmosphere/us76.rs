//! U.S. Standard Atmosphere 1976, 0–1000 km, from the model's own equations: hydrostatic
//! molecular-temperature layers below 86 km, the species diffusion/temperature profile above.
//! OWNER: env helper.

use crate::environment::atmosphere::Atmosphere;
use crate::environment::space_weather::SpaceWeatherAt;
use crate::error::Result;
use crate::time::Epoch;
use crate::Vector3;

/// US76 model (precomputed table on a fine altitude grid with log-cubic interpolation is fine if
/// it reproduces the equations within 0.01 %).
#[derive(Clone, Debug)]
pub struct Us76 {
    // helper: fields
}

impl Us76 {
    pub fn new() -> Us76 {
        todo!()
    }
    /// Density (kg/m^3) at geometric altitude `alt_m`. Errors outside [0, 1000 km] (names `alt_km`).
    pub fn density_at_altitude(&self, _alt_m: f64) -> Result<f64> {
        todo!()
    }
}

impl Default for Us76 {
    fn default() -> Self {
        Us76::new()
    }
}

impl Atmosphere for Us76 {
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
        "us76"
    }
}
