//! Core errors -> Python exceptions (`DeorbitError` and its subclasses).

use deorbit_core::DeorbitError as CoreError;
use pyo3::create_exception;
use pyo3::prelude::*;

create_exception!(
    _native,
    DeorbitError,
    pyo3::exceptions::PyException,
    "Base class of deorbit errors."
);
create_exception!(
    _native,
    InputError,
    DeorbitError,
    "A value is out of range or malformed; the message names it."
);
create_exception!(
    _native,
    DataError,
    DeorbitError,
    "A data table is malformed or does not cover the request."
);
create_exception!(
    _native,
    IntegrationError,
    DeorbitError,
    "The numerical integration failed."
);

pub fn to_py(e: CoreError) -> PyErr {
    match &e {
        CoreError::InvalidInput { .. } => InputError::new_err(e.to_string()),
        CoreError::Data(_) => DataError::new_err(e.to_string()),
        CoreError::Integration(_) => IntegrationError::new_err(e.to_string()),
    }
}

/// A configuration dict that does not match the core's types (unknown key, wrong type).
pub fn config_error(what: &str, e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(format!("invalid {what}: {e}"))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DeorbitError", py.get_type::<DeorbitError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("DataError", py.get_type::<DataError>())?;
    m.add("IntegrationError", py.get_type::<IntegrationError>())?;
    Ok(())
}
