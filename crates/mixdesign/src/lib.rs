//! # mixdesign
//!
//! What a materials lab runs every week, and the statistics of chapters 4 and 5 of the dissertation:
//!
//! * [`compaction`]: gyratory compaction-curve analysis (AASHTO T 312 height logs or %Gmm curves):
//!   initial density, compaction slope, the four locking-point definitions, CEI and TDI.
//!
//! The crate depends on `units-and-materials` (and `gradation` for the gradation-based models); it
//! never depends on the DEM (`dem-core`, `sgc-sim`): the gyratory simulator hands its curves to
//! [`compaction::CompactionCurve`].
#![warn(missing_docs)]

pub mod compaction;
pub mod design_loop;
pub mod error;
pub mod models;
pub mod spec;
pub mod stats;
pub mod volumetrics;

pub use compaction::{
    AreaRule, CompactionCurve, CompactionParams, CompactionReport, LockingPointRule, LockingPoints, SpecimenProperties,
};
pub use error::MixDesignError;
