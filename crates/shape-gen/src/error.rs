//! The error type of `shape-gen`.

/// Everything `shape-gen` refuses, with the failing quantity.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ShapeError {
    /// A spectrum descriptor D_k or a decay slope is NaN, infinite or negative.
    #[error("spectrum parameter `{field}` = {value} is invalid: {reason}")]
    InvalidSpectrum {
        /// The parameter name (`d2`, `d3`, `d8`, `decay_a`, `decay_b`, `max_degree`).
        field: &'static str,
        /// Its value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Every draw of the random field had a vertex with radius <= the minimum allowed radius:
    /// the spectrum is so strong that the surface is not star-shaped.
    #[error(
        "radius not positive after {attempts} draws (smallest radius {min_radius:.4} <= {min_allowed}); \
         point standard deviation {point_std:.3} of the mean radius is too large for a star-shaped particle"
    )]
    RadiusNotPositive {
        /// Draws tried.
        attempts: usize,
        /// Smallest vertex radius of the last draw (relative to the mean radius 1).
        min_radius: f64,
        /// The smallest admissible radius.
        min_allowed: f64,
        /// sqrt(sum 2 D_k^2), the point standard deviation of the radius.
        point_std: f64,
    },
    /// A mesh is unusable (too few vertices, zero or negative volume, NaN coordinates).
    #[error("degenerate mesh: {reason} (value {value})")]
    DegenerateMesh {
        /// What is wrong.
        reason: &'static str,
        /// The offending quantity.
        value: f64,
    },
    /// An eigen-decomposition failed to converge.
    #[error("eigen-decomposition of the {n}x{n} covariance failed")]
    Eigen {
        /// Matrix size.
        n: usize,
    },
    /// A clump or fit parameter is out of range.
    #[error("parameter `{field}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Parameter name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Writing an export file failed.
    #[error("writing {what}: {message}")]
    Io {
        /// What was being written.
        what: &'static str,
        /// The underlying error message.
        message: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, ShapeError>;
