//! The one error type of the core. Every public function that can receive bad input returns
//! `Result<T>`; nothing panics across the FFI boundary.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum DeorbitError {
    /// A user-supplied value is out of range or malformed. `field` names the input, `message`
    /// says what is allowed.
    #[error("invalid {field}: {message}")]
    InvalidInput { field: String, message: String },
    /// A data table (coefficients, indices, EOP) is malformed or does not cover the request.
    #[error("data error: {0}")]
    Data(String),
    /// The numerical integration failed (step size underflow, too many steps, non-finite state).
    #[error("integration failed: {0}")]
    Integration(String),
}

pub type Result<T> = std::result::Result<T, DeorbitError>;

/// Shorthand for `DeorbitError::InvalidInput`.
pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> DeorbitError {
    DeorbitError::InvalidInput {
        field: field.into(),
        message: message.into(),
    }
}

/// Returns `Err(InvalidInput)` unless `lo <= value <= hi` and `value` is finite.
#[inline]
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(out_of_range(field, value, lo, hi))
    }
}

#[cold]
#[inline(never)]
fn out_of_range(field: &str, value: f64, lo: f64, hi: f64) -> DeorbitError {
    invalid(field, format!("must be between {lo} and {hi}, got {value}"))
}

/// Returns `Err(InvalidInput)` unless `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(invalid(
            field,
            format!("must be a finite number > 0, got {value}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_checks_name_the_field() {
        let e = check_range("lat_deg", 91.0, -90.0, 90.0).unwrap_err();
        assert!(e.to_string().contains("lat_deg"));
        assert!(check_range("x", f64::NAN, 0.0, 1.0).is_err());
        assert!(check_positive("mass_kg", 0.0).is_err());
        assert_eq!(check_positive("mass_kg", 2.0).unwrap(), 2.0);
    }
}
