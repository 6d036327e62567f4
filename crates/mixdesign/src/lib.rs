//! # mixdesign
//!
//! What a materials lab runs every week, and the statistics of chapters 4 and 5 of the dissertation:
//!
//! * [`volumetrics`]: Gmb (T 166), Gmm (T 209), blend Gsb, Va, VMA, VFA, Gse, Pba, Pbe, dust proportion,
//!   Gmm at another binder content (AASHTO R 35 / Asphalt Institute MS-2 equations).
//! * [`spec`]: AASHTO M 323 / R 35 criteria as overridable TOML data (min VMA per NMAS, VFA and %Gmm
//!   limits and gyration levels per traffic, dust proportion), each check with its margin.
//! * [`design_loop`]: the filler/binder loop of Figure 4.3 (Eqs 4.3-4.9, Eq 4.7 corrected) and its
//!   iteration with any source of trial measurements.
//! * [`compaction`]: gyratory compaction-curve analysis (T 312 height logs or %Gmm curves): initial
//!   density, compaction slope, the four locking-point definitions, CEI (baseline stated) and TDI.
//! * [`stats`]: OLS with the ANOVA table, standard errors, t and p values (faer QR, statrs
//!   distributions), min-max normalisation, Box-Cox with a lambda search, a seeded self-organising map.
//! * [`models`]: the published prediction models (Tables 4.10, 4.13, Eq 4.14 corrected, Tables 5.5, 5.6).
//!
//! Accuracy: the volumetric equations are closed forms (tested to 1e-9 against a hand computation);
//! the compaction slope of an exact semi-log curve is exact to 1e-12 and the log-linear CEI matches the
//! analytic area to 1e-12; OLS reproduces NIST StRD Longley to 1e-8. What is refused (with a
//! [`MixDesignError`] naming the field and value): non-finite input, percentages and gravities out of
//! range, Gmb >= Gmm, unsorted or repeated gyrations, logs that do not cover N_ini/N_des, rank-deficient
//! regressions, zero-width normalisation sets. CEI/TDI of a curve that never reaches 92/98 %Gmm are
//! undefined (`None` with the reason), never 0.
//!
//! Written by hand, and why: the volumetric and compaction formulas are a few lines each and no Rust crate
//! provides them; the SOM is 40 lines (no maintained seeded SOM crate). Linear algebra is faer's, the
//! distributions statrs'.
//!
//! The crate depends on `units-and-materials` only; it never depends on the DEM (`dem-core`, `sgc-sim`):
//! the gyratory simulator hands its curves to [`compaction::CompactionCurve::from_pct_gmm`].
//!
//! # Example
//!
//! ```
//! use mixdesign::compaction::{CompactionCurve, CompactionParams};
//! use mixdesign::volumetrics::VolumetricInput;
//!
//! let v = VolumetricInput { gmb: 2.442, gmm: 2.535, pb_pct: 5.3, gsb: 2.703, gb: 1.030, p200_pct: Some(5.9) }
//!     .compute()?;
//! assert!((v.vma_pct - 14.444).abs() < 1e-3);
//!
//! let n: Vec<u32> = (1..=160).collect();
//! let pct: Vec<f64> = n.iter().map(|&g| 85.0 + 5.5 * (g as f64).log10()).collect();
//! let r = CompactionCurve::from_pct_gmm(n, pct)?.analyse(&CompactionParams::default())?;
//! assert!((r.compaction_slope - 5.5).abs() < 1e-12);
//! assert!(r.cei.is_some() && r.tdi.is_none()); // 98 %Gmm is never reached
//! # Ok::<(), mixdesign::MixDesignError>(())
//! ```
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

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
