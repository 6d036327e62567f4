//! The one error type of `dem-core`.
//!
//! Every variant names the offending field and value, so that a message from the CLI is enough to fix the input.
//! The DEM step itself never returns an error: it stops and explains itself in its
//! [`StepReport`](crate::scene::StepReport).

use std::path::PathBuf;

/// Errors of scene construction, scene files, cloud files and checkpoints.
#[derive(Debug, thiserror::Error)]
pub enum DemError {
    /// A scalar parameter is not finite or outside its admissible range.
    #[error("{field} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Which parameter (scene-file key or builder method).
        field: String,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A vector parameter (position, normal, axis) is not finite or degenerate.
    #[error("{field} = {value:?} is invalid: {reason}")]
    InvalidVector {
        /// Which parameter.
        field: String,
        /// The offending value.
        value: [f64; 3],
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A particle refers to a material that was never added.
    #[error("particle {particle} uses material {material}, but only {n_materials} materials exist")]
    UnknownMaterial {
        /// Index of the particle.
        particle: usize,
        /// Material index used.
        material: usize,
        /// Number of materials in the scene.
        n_materials: usize,
    },
    /// A required parameter was not given (dt, gravity and damping have no defaults).
    #[error("{field} is required and has no default")]
    Missing {
        /// Which parameter.
        field: &'static str,
    },
    /// The scene has no particles.
    #[error("the scene has no particles")]
    NoParticles,
    /// The time step is above the safety fraction of the critical time step.
    #[error(
        "dt = {dt_s:e} s exceeds {safety} x the critical time step {critical_dt_s:e} s ({criterion}); \
         use dt <= {suggested_dt_s:e} s or override with allow_unsafe_dt"
    )]
    TimeStepTooLarge {
        /// The requested step.
        dt_s: f64,
        /// The critical step estimate.
        critical_dt_s: f64,
        /// The admissible fraction.
        safety: f64,
        /// The largest accepted step.
        suggested_dt_s: f64,
        /// Which estimate limited it (Rayleigh, spring-mass, Burgers Maxwell spring).
        criterion: &'static str,
    },
    /// Two particles overlap too much at the start.
    #[error("sphere {i} and {partner} overlap by {overlap_m:e} m ({ratio:.3} of the smaller radius) at the start")]
    InitialOverlap {
        /// First particle.
        i: usize,
        /// The other sphere or wall.
        partner: String,
        /// Overlap in metres.
        overlap_m: f64,
        /// Overlap over the smaller radius.
        ratio: f64,
    },
    /// The state at the start cannot be integrated (the forces at t = 0 are not finite).
    #[error("sphere {particle}: {reason} at the start")]
    InitialState {
        /// The sphere (user order).
        particle: usize,
        /// What is wrong.
        reason: String,
    },
    /// A clump definition is unusable.
    #[error("clump {clump}: {reason}")]
    InvalidClump {
        /// Index of the clump.
        clump: usize,
        /// Why.
        reason: String,
    },
    /// A wall definition is unusable.
    #[error("wall {wall}: {reason}")]
    InvalidWall {
        /// Index of the wall.
        wall: usize,
        /// Why.
        reason: String,
    },
    /// A scene file could not be parsed or is inconsistent.
    #[error("scene file {path}: {message}")]
    SceneFile {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the key.
        message: String,
    },
    /// A particle cloud file (`x y z r` per line) is malformed.
    #[error("cloud file {path}, line {line}: {message}")]
    CloudFile {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A checkpoint does not belong to this scene or is corrupt.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An I/O error with the path involved.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The thread pool could not be created.
    #[error("could not create a thread pool with {threads} threads: {message}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// The rayon message.
        message: String,
    },
}

impl DemError {
    /// Shorthand for an [`DemError::InvalidParameter`].
    pub fn param(field: impl Into<String>, value: f64, reason: &'static str) -> Self {
        DemError::InvalidParameter { field: field.into(), value, reason }
    }

    /// Wraps an I/O error with its path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        DemError::Io { path: path.into(), source }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, DemError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DemError::param(field, value, "must be finite and > 0"))
    }
}

/// Checks that `value` is finite and >= 0.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, DemError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(DemError::param(field, value, "must be finite and >= 0"))
    }
}

/// Checks that `value` is finite and inside `[lo, hi]`.
pub(crate) fn in_range(field: &str, value: f64, lo: f64, hi: f64, reason: &'static str) -> Result<f64, DemError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(DemError::param(field, value, reason))
    }
}

/// Checks that all components are finite.
pub(crate) fn finite_vec(field: &str, v: [f64; 3]) -> Result<[f64; 3], DemError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(v)
    } else {
        Err(DemError::InvalidVector { field: field.into(), value: v, reason: "components must be finite" })
    }
}

/// Checks a direction: finite and of non-negligible length; returns it normalised.
pub(crate) fn unit_vec(field: &str, v: [f64; 3]) -> Result<[f64; 3], DemError> {
    let v = finite_vec(field, v)?;
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 1e-12 {
        Ok([v[0] / n, v[1] / n, v[2] / n])
    } else {
        Err(DemError::InvalidVector { field: field.into(), value: v, reason: "direction must have non-zero length" })
    }
}
