//! The shipped space-weather table, compiled into the core, as text for the lifetime forecast.

use pyo3::prelude::*;

/// The CSSI table `data/space_weather/SpaceWeather-All-v1.2.txt` that the core uses by default.
#[pyfunction]
fn shipped_space_weather_text() -> &'static str {
    deorbit_core::environment::space_weather::SHIPPED_TEXT
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(shipped_space_weather_text, m)?)?;
    Ok(())
}
