//! The one error type of the core. Every public function that can receive bad input returns
//! `Result<T>`; nothing panics across the FFI boundary.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum DeorbitError {
    /// A user-supplied value is out of range or malformed. `field` names the input (its path in
    /// the configuration), `message` says what is allowed; `bound` holds the same as data when the
    /// value broke an interval, so that a caller can say it in its own names and units.
    #[error("invalid {field}: {message}")]
    InvalidInput {
        field: String,
        message: String,
        bound: Option<Box<Bound>>,
    },
    /// A data table (coefficients, indices, EOP) is malformed or does not cover the request.
    #[error("data error: {0}")]
    Data(String),
    /// The numerical integration failed (step size underflow, too many steps, non-finite state).
    #[error("integration failed: {0}")]
    Integration(String),
}

pub type Result<T> = std::result::Result<T, DeorbitError>;

/// The interval a value broke, as data: what `InvalidInput` says in words.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    /// The offending value (SI), NaN or infinite included.
    pub value: f64,
    pub lo: f64,
    pub hi: f64,
    /// `lo` itself is not allowed.
    pub lo_open: bool,
    /// `hi` itself is not allowed.
    pub hi_open: bool,
    /// The SI unit of value and limits ("" for a number).
    pub unit: &'static str,
    /// The kind of quantity (`"length"`, `"time"`, `"angle"`, ...; `"number"` without a unit).
    pub quantity: &'static str,
    /// The key of the `limits::LIMITS` entry ("" for an ad-hoc range).
    pub limit: &'static str,
}

/// The kind of quantity an SI unit measures (for a caller choosing its own unit).
pub fn quantity_of(unit: &str) -> &'static str {
    match unit {
        "" => "number",
        "m" => "length",
        "s" => "time",
        "kg" => "mass",
        "rad" => "angle",
        "rad/s" => "angular rate",
        "m/s" => "speed",
        "m2" => "area",
        "m2/kg" => "ballistic coefficient",
        "kg m2" => "moment of inertia",
        "N" => "force",
        "T" => "magnetic flux density",
        "A m2" => "magnetic dipole",
        "A m2 s/T" => "B-dot gain",
        "sfu" => "solar flux",
        "W" => "power",
        "J" => "energy",
        "K" => "temperature",
        "Hz" => "frequency",
        "dB" => "ratio in decibels",
        _ => "other",
    }
}

/// Shorthand for `DeorbitError::InvalidInput`.
pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> DeorbitError {
    DeorbitError::InvalidInput {
        field: field.into(),
        message: message.into(),
        bound: None,
    }
}

/// `InvalidInput` with the interval as data.
pub fn out_of_bound(
    field: impl Into<String>,
    message: impl Into<String>,
    bound: Bound,
) -> DeorbitError {
    DeorbitError::InvalidInput {
        field: field.into(),
        message: message.into(),
        bound: Some(Box::new(bound)),
    }
}

impl DeorbitError {
    /// The same error with the field path's leading `from` replaced by `to` (a shared part checked
    /// under its own names, reported where the caller's configuration holds it).
    pub fn renamed(self, from: &str, to: &str) -> DeorbitError {
        match self {
            DeorbitError::InvalidInput {
                field,
                message,
                bound,
            } => DeorbitError::InvalidInput {
                field: match field.strip_prefix(from) {
                    Some(rest) => format!("{to}{rest}"),
                    None => field,
                },
                message,
                bound,
            },
            other => other,
        }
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
    let bound = Bound {
        value,
        lo,
        hi,
        lo_open: false,
        hi_open: false,
        unit: "",
        quantity: "other",
        limit: "",
    };
    out_of_bound(
        field,
        format!("must be between {lo} and {hi}, got {value}"),
        bound,
    )
}

/// Returns `Err(InvalidInput)` unless `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        let bound = Bound {
            value,
            lo: 0.0,
            hi: f64::INFINITY,
            lo_open: true,
            hi_open: false,
            unit: "",
            quantity: "other",
            limit: "",
        };
        Err(out_of_bound(
            field,
            format!("must be a finite number > 0, got {value}"),
            bound,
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

    #[test]
    fn a_range_error_carries_its_interval_and_can_be_renamed() {
        let e = check_range("a.lat_deg", 91.0, -90.0, 90.0).unwrap_err();
        let e = e.renamed("a.", "b.");
        match &e {
            DeorbitError::InvalidInput { field, bound, .. } => {
                assert_eq!(field, "b.lat_deg");
                let b = bound.as_ref().expect("a bound");
                assert_eq!((b.value, b.lo, b.hi, b.lo_open), (91.0, -90.0, 90.0, false));
            }
            other => panic!("{other:?}"),
        }
        assert!(e
            .to_string()
            .starts_with("invalid b.lat_deg: must be between -90 and 90"));
        assert_eq!(quantity_of("m"), "length");
        assert_eq!(quantity_of(""), "number");
    }
}
