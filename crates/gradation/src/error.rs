//! The error type of the `gradation` crate: every variant names the sieve, field or value.

use thiserror::Error;
use units_and_materials::MaterialError;

/// Everything that can go wrong when building or analysing a gradation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GradationError {
    /// No sieve at all.
    #[error("gradation is empty: at least one sieve with its percent_passing is required")]
    Empty,
    /// The two columns have different lengths.
    #[error("{sieves} sieve sizes but {passing} percent_passing values")]
    LengthMismatch {
        /// Number of sieve sizes.
        sieves: usize,
        /// Number of passing values.
        passing: usize,
    },
    /// A value is NaN or infinite.
    #[error("{field}[{index}] (zero-based) must be a finite number, got {value}")]
    NotFinite {
        /// `sieve_mm` or `percent_passing`.
        field: &'static str,
        /// Zero-based position in the input.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A sieve size that is zero or negative.
    #[error("sieve_mm[{index}] (zero-based) must be > 0, got {sieve_mm}")]
    NonPositiveSieve {
        /// Zero-based position.
        index: usize,
        /// The value found.
        sieve_mm: f64,
    },
    /// The same sieve twice.
    #[error("duplicate sieve {sieve_mm} mm (sieve_mm[{first}] and [{second}], zero-based)")]
    DuplicateSieve {
        /// The repeated size.
        sieve_mm: f64,
        /// First position.
        first: usize,
        /// Second position.
        second: usize,
    },
    /// Sieves must run from coarse to fine.
    #[error("sieve sizes must be strictly decreasing (coarse to fine): {sieve_mm} mm follows {previous_mm} mm")]
    SievesNotDecreasing {
        /// The out-of-order size.
        sieve_mm: f64,
        /// The size before it.
        previous_mm: f64,
    },
    /// Percent passing outside 0..=100.
    #[error("percent_passing on sieve {sieve_mm} mm must be in [0, 100], got {value}")]
    PassingOutOfRange {
        /// The sieve.
        sieve_mm: f64,
        /// The value found.
        value: f64,
    },
    /// More passes a finer sieve than a coarser one.
    #[error(
        "percent_passing must not increase as sieves get finer: {value} % on sieve {sieve_mm} mm \
         exceeds {coarser_value} % on sieve {coarser_mm} mm"
    )]
    NonMonotonePassing {
        /// The finer sieve.
        sieve_mm: f64,
        /// Its passing.
        value: f64,
        /// The coarser sieve before it.
        coarser_mm: f64,
        /// Its passing.
        coarser_value: f64,
    },
    /// A size outside the sieve range, where the passing is not known.
    #[error(
        "size {size_mm} mm is outside the sieves [{finest_mm}, {coarsest_mm}] mm and the passing there is unknown"
    )]
    OutsideSieveRange {
        /// The size asked for.
        size_mm: f64,
        /// Finest sieve.
        finest_mm: f64,
        /// Coarsest sieve.
        coarsest_mm: f64,
    },
    /// Blend mass percentages must add to 100.
    #[error("blend proportions must sum to 100 % (tolerance {tolerance_pct}), got {sum_pct}")]
    BlendSum {
        /// The sum found.
        sum_pct: f64,
        /// The accepted tolerance in percentage points.
        tolerance_pct: f64,
    },
    /// One blend proportion is negative or not finite.
    #[error("blend proportion of component {index} ({name}) must be a finite number in [0, 100], got {value}")]
    BlendProportion {
        /// Zero-based component index.
        index: usize,
        /// Component name, when known.
        name: String,
        /// The value found.
        value: f64,
    },
    /// A blend without components.
    #[error("a blend needs at least one component")]
    EmptyBlend,
    /// A blend component's gradation cannot answer what the blend asks of it (a sieve outside its range).
    #[error("{name} of the blend: {source}")]
    InComponent {
        /// Component name.
        name: String,
        /// What went wrong in it.
        #[source]
        source: Box<GradationError>,
    },
    /// No sieve retains more than the NMAS threshold.
    #[error("no sieve retains more than {threshold_pct} %: the nominal maximum aggregate size is undefined")]
    NmasUndefined {
        /// The threshold in percent.
        threshold_pct: f64,
    },
    /// The first sieve retaining more than the threshold is the top sieve: the NMAS sieve is not in the data.
    #[error(
        "the top sieve {sieve_mm} mm already retains {retained_pct} % (> {threshold_pct} %): \
         add the next larger sieve to define the NMAS"
    )]
    NmasAboveTopSieve {
        /// The top sieve.
        sieve_mm: f64,
        /// What it retains.
        retained_pct: f64,
        /// The threshold.
        threshold_pct: f64,
    },
    /// A numerical parameter out of its admissible range.
    #[error("{field} must be {range}, got {value}")]
    InvalidParameter {
        /// Parameter name.
        field: &'static str,
        /// The value found.
        value: f64,
        /// Admissible range in words.
        range: &'static str,
    },
    /// The data do not determine the RRSB parameters.
    #[error("RRSB fit impossible: {reason}")]
    FitDegenerate {
        /// Why.
        reason: String,
    },
    /// The fit did not converge.
    #[error("RRSB fit did not converge in {iterations} iterations (last rms residual {rms_residual} %)")]
    FitNotConverged {
        /// Iterations run.
        iterations: usize,
        /// Last residual.
        rms_residual: f64,
    },
    /// A material property needed by a computation is missing or invalid.
    #[error(transparent)]
    Material(#[from] MaterialError),
    /// A malformed input file or record.
    #[error("{context}: {message}")]
    Parse {
        /// File and field, e.g. `ca.toml: field "percent_passing"`.
        context: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// A field has an unknown unit.
    #[error("{context}: unknown unit \"{unit}\" for {field}; expected one of {expected}")]
    UnknownUnit {
        /// Where.
        context: String,
        /// Field name.
        field: &'static str,
        /// Unit found.
        unit: String,
        /// Accepted units.
        expected: &'static str,
    },
    /// A key the format does not know (a misspelling would otherwise be ignored without a word).
    #[error("{context}: unknown field \"{field}\"; expected one of {expected}")]
    UnknownField {
        /// Where.
        context: String,
        /// The key found.
        field: String,
        /// The keys this table accepts.
        expected: String,
    },
    /// A required field is absent.
    #[error("{context}: missing field \"{field}\"")]
    MissingField {
        /// Where.
        context: String,
        /// Field name.
        field: String,
    },
    /// A field has the wrong type.
    #[error("{context}: field \"{field}\" must be {expected}, got {found}")]
    WrongType {
        /// Where.
        context: String,
        /// Field name.
        field: String,
        /// Expected type.
        expected: &'static str,
        /// What was found.
        found: String,
    },
    /// A worksheet that is not in the workbook.
    #[error("{context}: no worksheet \"{sheet}\"; the workbook has {available}")]
    MissingSheet {
        /// The file.
        context: String,
        /// The sheet asked for.
        sheet: String,
        /// The sheets there are, quoted and comma-separated.
        available: String,
    },
}
