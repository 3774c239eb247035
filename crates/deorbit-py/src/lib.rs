//! PyO3 bindings of deorbit-core. Thin: argument conversion, error mapping, GIL release.

use pyo3::prelude::*;

mod env;
mod errors;
mod floquet;
mod orbit;
mod p1;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    env::register(m)?;
    orbit::register(m)?;
    floquet::register(m)?;
    p1::register(m)?;
    Ok(())
}
