//! The core's vocabulary (allowed tags) and numeric limits, for the Python schema and CLI.

use deorbit_core::limits::LIMITS;
use deorbit_core::vocab::vocabulary as core_vocabulary;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// {field: [allowed tags]} of every enumerated configuration choice.
#[pyfunction]
fn vocabulary(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for (field, tags) in core_vocabulary() {
        d.set_item(field, tags)?;
    }
    Ok(d)
}

/// {key: (lo, hi, lo_exclusive, hi_exclusive, unit)} of every numeric configuration value (SI).
#[pyfunction]
fn limits(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for l in LIMITS {
        d.set_item(l.key, (l.lo, l.hi, l.lo_open, l.hi_open, l.unit))?;
    }
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(vocabulary, m)?)?;
    m.add_function(wrap_pyfunction!(limits, m)?)?;
    Ok(())
}
