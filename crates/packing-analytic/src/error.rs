//! The error type of `packing-analytic`: every variant names the failing quantity and value.

use thiserror::Error;

/// Errors of the packing models. Library code never panics on user data; it returns one of these.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PackingError {
    /// A number that must be finite is NaN or infinite.
    #[error("{field} must be a finite number, got {value} ({context})")]
    NotFinite {
        /// Name of the field, e.g. `diameter_mm`.
        field: &'static str,
        /// Where it was found (class index, option name).
        context: String,
        /// The value found.
        value: f64,
    },
    /// A number outside its admissible range.
    #[error("{field} must be in {range}, got {value} ({context})")]
    OutOfRange {
        /// Name of the field.
        field: &'static str,
        /// Where it was found.
        context: String,
        /// The value found.
        value: f64,
        /// The admissible range in words, e.g. `(0, 1]`.
        range: &'static str,
    },
    /// No size class carries any solid volume.
    #[error("the mixture is empty: {classes} size classes, total volume fraction {total}")]
    EmptyMixture {
        /// Number of classes given.
        classes: usize,
        /// Sum of their volume fractions.
        total: f64,
    },
    /// Volume fractions must sum to 1 (use [`crate::Mixture::normalised`] to rescale).
    #[error("volume fractions must sum to 1 within {tolerance}, got {total}")]
    FractionsDoNotSumToOne {
        /// Sum found.
        total: f64,
        /// Tolerance applied.
        tolerance: f64,
    },
    /// The model produced a specific volume below 1 (a solid fraction above 1): the mixture-model
    /// coefficients (Eq 2.6) were extrapolated too far from the packings they were fitted on.
    #[error(
        "non-physical specific volume {specific_volume} < 1 at controlling size {controlling_size_mm} mm \
         (initial packing density rho0 = {rho0}); Eq 2.6 is extrapolated too far outside its fit range"
    )]
    SpecificVolumeBelowOne {
        /// The specific volume found.
        specific_volume: f64,
        /// The initial packing density of the mixing zone.
        rho0: f64,
        /// The controlling size of the zone.
        controlling_size_mm: f64,
    },
    /// The initial packing density of a mixing zone lies outside the range Eq 2.6 was fitted on,
    /// and the options ask to refuse rather than extrapolate.
    #[error("initial packing density rho0 = {rho0} is outside the fit range [{lo}, {hi}] of Eq 2.6")]
    OutsideFitRange {
        /// The zone's initial packing density.
        rho0: f64,
        /// Lower end of the fit range.
        lo: f64,
        /// Upper end of the fit range.
        hi: f64,
    },
    /// A reading of an ambiguous printed equation that cannot give a physical number.
    #[error("reading {reading} is impossible here: {why}")]
    ImpossibleReading {
        /// The reading's name, e.g. `Eq 2.18b as printed`.
        reading: &'static str,
        /// Why it fails, with the numbers.
        why: String,
    },
    /// Calibration target could not be reached.
    #[error("calibration failed: {why}")]
    Calibration {
        /// What was tried and what came out.
        why: String,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, context: impl Fn() -> String, value: f64) -> Result<f64, PackingError> {
    if !value.is_finite() {
        return Err(PackingError::NotFinite { field, context: context(), value });
    }
    if value <= 0.0 {
        return Err(PackingError::OutOfRange { field, context: context(), value, range: "(0, inf)" });
    }
    Ok(value)
}

/// Checks that `value` is finite and in `[lo, hi]` (or `(lo, hi]` when `open_lo`).
pub(crate) fn in_range(
    field: &'static str,
    context: impl Fn() -> String,
    value: f64,
    lo: f64,
    hi: f64,
    open_lo: bool,
    range: &'static str,
) -> Result<f64, PackingError> {
    if !value.is_finite() {
        return Err(PackingError::NotFinite { field, context: context(), value });
    }
    let below = if open_lo { value <= lo } else { value < lo };
    if below || value > hi {
        return Err(PackingError::OutOfRange { field, context: context(), value, range });
    }
    Ok(value)
}
