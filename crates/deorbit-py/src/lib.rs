//! PyO3 bindings of deorbit-core. Thin: argument conversion, error mapping, GIL release.

// Unit suffixes that cannot be misread are part of the names: `_T`, `_nT`, `_N_m`, `_A_m2`.
#![allow(non_snake_case)]

use pyo3::prelude::*;

mod arrays;
mod columns;
mod d3;
mod d3data;
mod deployer;
mod env;
mod errors;
mod floquet;
mod lifetime;
mod mission;
mod orbit;
mod p1;
mod p2;
mod progress;
mod sun;
mod swdata;
mod vocab;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    columns::register(m)?;
    vocab::register(m)?;
    env::register(m)?;
    sun::register(m)?;
    d3data::register(m)?;
    swdata::register(m)?;
    orbit::register(m)?;
    floquet::register(m)?;
    lifetime::register(m)?;
    p1::register(m)?;
    p2::register(m)?;
    d3::register(m)?;
    deployer::register(m)?;
    mission::register(m)?;
    Ok(())
}
