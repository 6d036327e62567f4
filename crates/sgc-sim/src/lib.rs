//! `sgc-sim`: the Superpave gyratory compactor (AASHTO T 312) on `dem-core`, and the DEM packing
//! measurements the dissertation used (chapter 3 sections 3.3-3.5, chapter 5 section 6.4).
//!
//! * [`kinematics`]: the gyration in the physical frame: mould axis tilted by the internal angle,
//!   tilt direction precessing, no spin (parallel transport, `Omega = a x a_dot`).
//! * [`servo`]: the constant-pressure ram, `v = alpha (F_t - F) / (K_c dt)` with a speed cap.
//! * [`measure`]: solid fraction in the central zone, CN_c (Eq 3.12), contact probability
//!   (section 3.3.3), on plain particle data.
//! * [`force_pdf`]: the normalised contact-force distribution (Eq 5.14) and its fit (Eq 5.15).
//! * [`sweep`]: manifests of independent cases, shards from the launcher's rank variables, merge.
//!
//! Accuracy and refusals are stated on each module.
#![warn(missing_docs)]
// Component loops `for i in 0..3` over 3-vectors read as the formulas do; iterators would hide that.
#![allow(clippy::needless_range_loop)]

pub mod compactor;
pub mod error;
pub mod force_pdf;
pub mod kinematics;
pub mod measure;
pub mod servo;
pub mod spec;
pub mod specimen;
pub mod sweep;
pub mod vec3;
pub mod vtk;

pub use compactor::{run, GyrationRecord, Observer, SgcReport, Silent};
pub use error::SgcError;
pub use spec::SgcSpec;
