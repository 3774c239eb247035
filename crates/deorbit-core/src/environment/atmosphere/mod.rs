//! Neutral-atmosphere density models.

pub mod exponential;
pub mod nrlmsise00;
pub mod us76;

use crate::environment::space_weather::SpaceWeatherAt;
use crate::time::Epoch;
use crate::Vector3;

pub use exponential::ExponentialAtmosphere;
pub use nrlmsise00::Nrlmsise00;
pub use us76::Us76;

crate::tagged_enum! {
    /// Atmosphere model by scenario tag.
    pub enum AtmosphereModel: "atmosphere" {
        /// No atmosphere (no drag).
        None = "none",
        /// US Standard Atmosphere 1976, 0–1000 km.
        Us76 = "us76",
        /// NRLMSISE-00 with space-weather indices.
        #[default]
        Nrlmsise00 = "nrlmsise00" | "msis",
        /// Piecewise exponential (Vallado's table).
        Exponential = "exponential",
    }
}

/// A total mass density model.
pub trait Atmosphere: Send + Sync {
    /// Total mass density (kg/m^3) at an ITRF position. `alt_m` is the geodetic (WGS-84) height of
    /// that position, which the caller has usually computed already. Returns 0 above the model's
    /// top and never a negative or non-finite value.
    fn density_kg_m3(
        &self,
        epoch: &Epoch,
        r_itrf_m: &Vector3,
        alt_m: f64,
        sw: &SpaceWeatherAt,
    ) -> f64;
    /// Whether the model reads space-weather indices (lets callers skip the look-up).
    fn uses_space_weather(&self) -> bool {
        false
    }
    /// Short tag, as used in scenario files.
    fn name(&self) -> &'static str;
}
