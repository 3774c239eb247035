//! Data files of the D3 analyses, compiled in so that an installed wheel carries them.

use pyo3::prelude::*;

/// The D3 component budget and panel layout (`data/d3/budget.toml`), as text.
#[pyfunction]
fn d3_budget_toml() -> &'static str {
    include_str!("../../../data/d3/budget.toml")
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(d3_budget_toml, m)?)?;
    Ok(())
}
