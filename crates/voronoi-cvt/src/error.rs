//! The one error type of the crate.

/// Everything that can go wrong in a tessellation, a constrained tessellation or a filling.
///
/// Every variant names the offending quantity and its value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VoronoiError {
    /// The domain has a non-finite or non-positive dimension, or too few prism sides.
    #[error("degenerate domain: {what} = {value} (must be finite and give a positive volume)")]
    DegenerateDomain {
        /// Which dimension.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// No seeds were given.
    #[error("no seeds given: a tessellation needs at least one")]
    NoSeeds,
    /// A seed coordinate is NaN or infinite.
    #[error("seed {index} has a non-finite coordinate: {position:?}")]
    NonFiniteSeed {
        /// 0-based seed index.
        index: usize,
        /// Its coordinates.
        position: [f64; 3],
    },
    /// A seed lies outside the domain (by more than the tolerance).
    #[error("seed {index} at {position:?} lies outside the domain by {distance:e}")]
    SeedOutsideDomain {
        /// 0-based seed index.
        index: usize,
        /// Its coordinates.
        position: [f64; 3],
        /// How far outside (length units).
        distance: f64,
    },
    /// Two seeds are closer than the coincidence tolerance, so their bisector is undefined.
    #[error("seeds {first} and {second} coincide: distance {distance:e} is below the tolerance {tolerance:e}")]
    CoincidentSeeds {
        /// The smaller index.
        first: usize,
        /// The larger index.
        second: usize,
        /// Their distance.
        distance: f64,
        /// The tolerance used (relative tolerance times the domain size).
        tolerance: f64,
    },
    /// A weight (power diagram) is NaN or infinite.
    #[error("weight of seed {index} is not finite: {value}")]
    NonFiniteWeight {
        /// 0-based seed index.
        index: usize,
        /// The weight.
        value: f64,
    },
    /// Two slices that must match the seeds in length do not.
    #[error("{what} has {got} entries but there are {expected} seeds")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of seeds.
        expected: usize,
    },
    /// The clipping of a cell met a numerically degenerate configuration it cannot resolve.
    #[error("cell {index}: degenerate geometry (the region cut off by a plane was not a disc)")]
    DegenerateCell {
        /// 0-based seed index.
        index: usize,
    },
    /// A target volume is not finite or not positive.
    #[error("target volume {index} = {value}: {reason}")]
    InvalidTarget {
        /// 0-based index into the target slice.
        index: usize,
        /// The value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A numerical parameter is out of range.
    #[error("parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A particle vertex is not finite or sits at the particle centre.
    #[error("particle vertex {index} = {position:?}: {reason}")]
    InvalidParticle {
        /// 0-based vertex index.
        index: usize,
        /// The vertex.
        position: [f64; 3],
        /// Why it is refused.
        reason: &'static str,
    },
}
