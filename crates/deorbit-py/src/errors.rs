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

create_exception!(
    _native,
    LimitError,
    InputError,
    "A value is outside its interval; `value`, `lo`, `hi`, `lo_open`, `hi_open`, `unit` (SI), `quantity` and \
     `limit` (the limits table's key, '' if none) hold it as data."
);

/// The core's error as a Python exception. Every input error carries `field` (the path in the
/// core's configuration) and `reason` (what is allowed, in the core's words and SI units); a
/// `LimitError` also carries the interval as data, so that the Python layer can say it in the
/// scenario's names and units without reading the sentence.
pub fn to_py(e: CoreError) -> PyErr {
    let text = e.to_string();
    match e {
        CoreError::InvalidInput {
            field,
            message,
            bound,
        } => Python::with_gil(|py| {
            let err = match &bound {
                Some(_) => LimitError::new_err(text),
                None => InputError::new_err(text),
            };
            let value = err.value(py);
            let set = || -> PyResult<()> {
                value.setattr("field", field)?;
                value.setattr("reason", message)?;
                if let Some(b) = bound {
                    value.setattr("value", b.value)?;
                    value.setattr("lo", b.lo)?;
                    value.setattr("hi", b.hi)?;
                    value.setattr("lo_open", b.lo_open)?;
                    value.setattr("hi_open", b.hi_open)?;
                    value.setattr("unit", b.unit)?;
                    value.setattr("quantity", b.quantity)?;
                    value.setattr("limit", b.limit)?;
                }
                Ok(())
            };
            match set() {
                Ok(()) => err,
                Err(e) => e,
            }
        }),
        CoreError::Data(_) => DataError::new_err(text),
        CoreError::Integration(_) => IntegrationError::new_err(text),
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
    m.add("LimitError", py.get_type::<LimitError>())?;
    Ok(())
}
