//! Environment models: gravity, atmospheres, geomagnetic field, space weather, Sun.
//!
//! Plug-in seams are traits ([`Atmosphere`], [`MagneticField`], [`SpaceWeather`]); scenario tags
//! select implementations through the `build_*` functions of each submodule.

pub mod atmosphere;
pub mod gravity;
pub mod magnetic;
pub mod moon;
pub mod space_weather;
pub mod sun;

pub use atmosphere::Atmosphere;
pub use gravity::{Gravity, GravityModel};
pub use magnetic::MagneticField;
pub use space_weather::{SpaceWeather, SpaceWeatherAt};
