//! The shared error vocabulary: variants carry the failing field and value.

use thiserror::Error;

/// Errors raised when a material record or a unit value is invalid.
///
/// Every variant names the field and carries the offending value, so a message such as
/// `bulk_specific_gravity of stockpile "CA coarse" must be finite and > 0, got -2.6`
/// can be shown to a lab user unchanged.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MaterialError {
    /// A quantity that must be finite is NaN or infinite.
    #[error("{field} of {context} must be a finite number, got {value}")]
    NotFinite {
        /// Name of the field.
        field: &'static str,
        /// Where it was read (stockpile name, file, table).
        context: String,
        /// The value found.
        value: f64,
    },
    /// A quantity outside its admissible range.
    #[error("{field} of {context} must be in {range}, got {value}")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// Where it was read.
        context: String,
        /// The value found.
        value: f64,
        /// Human-readable admissible range, e.g. `(0, 5]`.
        range: &'static str,
    },
    /// A unit string that is not one of the supported units.
    #[error("unknown unit \"{unit}\" for {field}; expected one of {expected}")]
    UnknownUnit {
        /// Name of the field.
        field: &'static str,
        /// The unit found.
        unit: String,
        /// The accepted units.
        expected: &'static str,
    },
    /// A sieve designation that is not in the standard series.
    #[error("unknown sieve \"{name}\"; use a size in mm or a US name such as \"#8\" or \"3/8 in\"")]
    UnknownSieve {
        /// The designation found.
        name: String,
    },
    /// A required field is missing.
    #[error("missing field {field} in {context}")]
    MissingField {
        /// Name of the field.
        field: &'static str,
        /// Where it was expected.
        context: String,
    },
}

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(field: &'static str, context: &str, value: f64) -> Result<f64, MaterialError> {
    if !value.is_finite() {
        return Err(MaterialError::NotFinite { field, context: context.to_string(), value });
    }
    if value <= 0.0 {
        return Err(MaterialError::OutOfRange { field, context: context.to_string(), value, range: "(0, inf)" });
    }
    Ok(value)
}

/// Checks that `value` is finite and within `[lo, hi]`; `range` is its printed form.
pub fn require_in_range(
    field: &'static str,
    context: &str,
    value: f64,
    lo: f64,
    hi: f64,
    range: &'static str,
) -> Result<f64, MaterialError> {
    if !value.is_finite() {
        return Err(MaterialError::NotFinite { field, context: context.to_string(), value });
    }
    if value < lo || value > hi {
        return Err(MaterialError::OutOfRange { field, context: context.to_string(), value, range });
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_field_and_value() {
        let e = require_positive("bulk_specific_gravity", "stockpile \"CA\"", -2.6).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("bulk_specific_gravity") && s.contains("-2.6") && s.contains("CA"), "{s}");
        let e = require_in_range("absorption_pct", "x", f64::NAN, 0.0, 100.0, "[0, 100]").unwrap_err();
        assert!(matches!(e, MaterialError::NotFinite { .. }));
    }
}
