//! The error type of the crate: every variant names the failing field and carries the value.

use thiserror::Error;

/// Errors of `mixdesign`. Library functions return `Result<_, MixDesignError>` and never panic on
/// user data.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MixDesignError {
    /// A quantity that must be finite is NaN or infinite.
    #[error("{field} must be a finite number, got {value} ({context})")]
    NotFinite {
        /// Name of the field.
        field: &'static str,
        /// The value found.
        value: f64,
        /// Where (row, specimen, mixture).
        context: String,
    },
    /// A quantity outside its admissible range.
    #[error("{field} must be in {range}, got {value} ({context})")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// The value found.
        value: f64,
        /// Printed admissible range, e.g. `(0, 100]`.
        range: &'static str,
        /// Where.
        context: String,
    },
    /// Two columns that must have the same length do not.
    #[error("{what}: {left_name} has {left} values but {right_name} has {right}")]
    LengthMismatch {
        /// What was being built.
        what: &'static str,
        /// First column.
        left_name: &'static str,
        /// Its length.
        left: usize,
        /// Second column.
        right_name: &'static str,
        /// Its length.
        right: usize,
    },
    /// A column that must increase strictly does not.
    #[error("{field} must increase strictly: row {} (1-based) has {value} after {previous}", .index + 1)]
    NotIncreasing {
        /// Name of the column.
        field: &'static str,
        /// Row (0-based) of the offending value.
        index: usize,
        /// The previous value.
        previous: f64,
        /// The offending value.
        value: f64,
    },
    /// Not enough data for the requested computation.
    #[error("{what} needs at least {needed} points, found {found}")]
    TooFewPoints {
        /// The computation.
        what: String,
        /// Minimum number of points.
        needed: usize,
        /// Number available.
        found: usize,
    },
    /// The compaction log does not cover a gyration the analysis needs.
    #[error("{what} needs gyration {gyration}, but the log covers gyrations {first}..={last}")]
    GyrationNotCovered {
        /// The quantity (e.g. "initial density at Nini").
        what: &'static str,
        /// The gyration needed.
        gyration: u32,
        /// First logged gyration.
        first: u32,
        /// Last logged gyration.
        last: u32,
    },
    /// The curve never reaches a density level (CEI needs 92 %Gmm, TDI needs 98 %Gmm).
    #[error(
        "{what} is undefined: the curve never reaches {target_pct_gmm} %Gmm (highest {max_pct_gmm:.3} %Gmm at \
        gyration {at_gyration})"
    )]
    NeverReaches {
        /// The index that needs the level.
        what: &'static str,
        /// Level in %Gmm.
        target_pct_gmm: f64,
        /// Highest density of the curve.
        max_pct_gmm: f64,
        /// Where it occurs.
        at_gyration: u32,
    },
    /// Inconsistent parameters (e.g. Nini >= Ndes).
    #[error("invalid parameters: {0}")]
    InvalidParams(String),
    /// A least-squares problem without a unique solution.
    #[error("{what}: the design matrix is rank deficient (collinear or constant regressors)")]
    RankDeficient {
        /// The fit.
        what: String,
    },
    /// A root that does not exist in the requested bracket.
    #[error("no sign change of {what} between {lo} and {hi} (values {f_lo} and {f_hi})")]
    NoRoot {
        /// The function.
        what: String,
        /// Lower end of the bracket.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Function value at `lo`.
        f_lo: f64,
        /// Function value at `hi`.
        f_hi: f64,
    },
    /// A specification file that cannot be read.
    #[error("specification data: {0}")]
    Spec(String),
    /// A material record failed validation.
    #[error(transparent)]
    Material(#[from] units_and_materials::MaterialError),
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64, context: &str) -> Result<f64, MixDesignError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MixDesignError::NotFinite { field, value, context: context.to_string() })
    }
}

/// Checks that `value` is finite and in `(lo, hi]` when `open_lo`, else `[lo, hi]`.
pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    open_lo: bool,
    range: &'static str,
    context: &str,
) -> Result<f64, MixDesignError> {
    finite(field, value, context)?;
    let ok_lo = if open_lo { value > lo } else { value >= lo };
    if ok_lo && value <= hi {
        Ok(value)
    } else {
        Err(MixDesignError::OutOfRange { field, value, range, context: context.to_string() })
    }
}
