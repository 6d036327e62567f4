//! `shape-study`: the chapter-5 virtual experiment (dissertation sections 5.3.2-5.5, Tables 5.5-5.7, Figures
//! 5.15-5.23) as a thing a researcher can run: particle shape -> ODEC clump specimens -> virtual gyratory
//! compaction -> the regressions of initial density and compaction slope on the five shape descriptors.
//!
//! * [`spec`]: the study file (size distribution, particles per specimen, shape design, clump resolution,
//!   compactor, seeds) and its expansion into an `sgc_sim::sweep` manifest, so `aggpack sweep run` runs the
//!   cases resumably, in shards, as a Slurm array or under `mpirun`.
//! * [`design`]: the shape design over (D2, D3, D8): a list, a grid, or a maximin Latin hypercube.
//! * [`sizes`]: the particle sizes (Eq 5.9, RRSB as percent retained, cut to 2.36-12.5 mm), stratified.
//! * [`templates`]: shape-gen particles, their descriptors (Eqs 5.1-5.4), ODEC clumps and clump quality; the
//!   flat-and-elongated particles of section 5.4.1.
//! * [`case`]: one mixture through `sgc-sim` (Burgers contacts, Table 5.4), recorded with its descriptors,
//!   clump quality, compaction curve, initial density at N_ini, slope, microstructure and run times.
//! * [`analysis`]: the merged sweep -> descriptor correlations (Figure 5.15), Box-Cox lambda, the OLS/ANOVA
//!   models of Tables 5.5 and 5.6, coordination against shape (Figures 5.20-5.22), the contact-force fits
//!   (Table 5.7), the flat-and-elongated threshold (Figure 5.19).
//!
//! The crate joins shape-gen, sgc-sim and mixdesign; nothing below it knows of it (ARCHITECTURE.md).
//! Nothing here is written by hand that a library crate of the workspace already does: the regressions are
//! `mixdesign::stats`, the compaction analysis `mixdesign::compaction`, the RRSB law `gradation::rrsb`.
//!
//! # Example
//! ```
//! use shape_study::spec::StudySpec;
//! let study = StudySpec::parse(
//!     "name = \"two\"\nparticles = 40\n[design]\nkind = \"list\"\nspectra = [[0.1, 0.05, 0.01], [0.25, 0.0, 0.0]]\n",
//!     "example",
//! )?;
//! let manifest = study.manifest()?; // for `aggpack sweep run`
//! assert!(manifest.contains("shape-002"));
//! # Ok::<(), shape_study::StudyError>(())
//! ```
#![warn(missing_docs)]

pub mod analysis;
pub mod case;
pub mod design;
pub mod error;
pub mod sizes;
pub mod spec;
pub mod templates;

pub use error::StudyError;

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
