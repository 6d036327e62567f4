//! # gradation
//!
//! Aggregate gradations for asphalt mixture design, strict with bad input:
//!
//! * [`Gradation`]: validated sieve sizes (mm, strictly decreasing) with cumulative percent
//!   passing (0..=100, non-increasing), per-fraction retained, log-linear interpolation.
//! * [`blend()`](blend::blend): stockpiles by mass; blend specific gravity; mass/volume basis.
//! * [`superpave`]: NMAS and maximum size (threshold 10 % Superpave or 15 % Bailey), the
//!   0.45-power maximum density line with its anchor as a parameter, AASHTO M 323 control points
//!   shipped as a TOML the user can override (unverified numbers are marked), the pre-2002
//!   Superpave restricted zone in the same format (its bounds tested to be the MDL band), and the
//!   M 323 coarse/fine classification at the primary control sieve.
//! * [`bailey`]: control sieves (Table 4.7), CA / FAc / FAf ratios and the fine-graded ratios,
//!   the volumetric blend design from a chosen unit weight with the PCS correction and filler
//!   (reproduces Table 2.3).
//! * [`rrsb`]: Rosin-Rammler (RRSB) fit, Eqs 2.16, 3.13 (corrected), 4.10, by nonlinear least
//!   squares with the basis and the sieve set as explicit options.
//! * [`representative`]: the section 3.5 representative size; [`rdpi`]: Eqs 4.11-4.13 with the
//!   corrected sign; [`particles`]: Eq 3.14 (corrected) particle counts for DEM samples.
//! * [`io`]: TOML and CSV input; `xlsx` (feature `xlsx`): the CSV's columns from a workbook sheet.
//!
//! Accuracy: everything except the RRSB fit is closed-form arithmetic (exact to rounding). The
//! fit converges to `1e-8` relative on synthetic data; against the dissertation it reproduces
//! Table 2.3 to 0.05 mm / 0.03 and Table 4.8 to rms 0.03 mm / 0.02 (docs/REPRODUCTION.md).
//!
//! Refused with a [`GradationError`] naming the sieve/field and value: empty input, NaN,
//! duplicate or unordered sieves, passing outside 0..=100 or increasing on a finer sieve,
//! blend proportions not summing to 100, sizes outside the sieve range where the passing is
//! unknown, RRSB fits of steps (zero-width distributions), undefined NMAS.
//!
//! # Example
//! ```
//! use gradation::{blend, nmas_mm, rrsb, Gradation};
//! let ca = Gradation::new(vec![12.5, 9.5, 4.75, 2.36, 1.18, 0.6], vec![100.0, 97.0, 30.0, 16.0, 2.0, 1.0]).unwrap();
//! let fa = Gradation::new(vec![4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075], vec![97.0, 82.5, 65.0, 45.0, 16.0, 1.9, 0.2])
//!     .unwrap();
//! # let fa = Gradation::new(
//! #     [vec![12.5, 9.5], fa.sieves_mm().to_vec()].concat(),
//! #     [vec![100.0, 100.0], fa.percent_passing().to_vec()].concat(),
//! # )
//! # .unwrap();
//! # let ca = Gradation::new(
//! #     [ca.sieves_mm().to_vec(), vec![0.3]].concat(),
//! #     [ca.percent_passing().to_vec(), vec![0.0]].concat(),
//! # )
//! # .unwrap();
//! let mix = blend(&[(&ca, 66.0), (&fa, 34.0)]).unwrap();
//! assert_eq!(nmas_mm(&mix, 10.0).unwrap(), 9.5);
//! let fit = rrsb::fit(&mix, &rrsb::RrsbOptions::default()).unwrap();
//! assert!(fit.d_r_mm > 3.0 && fit.d_r_mm < 6.0);
//! ```
#![warn(missing_docs)]

pub mod bailey;
pub mod blend;
mod curve;
pub mod error;
pub mod io;
pub mod particles;
pub mod rdpi;
pub mod report;
pub mod representative;
pub mod rrsb;
pub mod superpave;
#[cfg(feature = "xlsx")]
pub mod xlsx;

pub use blend::{blend, blend_named, blend_specific_gravity};
pub use curve::{Gradation, PASSING_EPS_PCT};
pub use error::GradationError;
pub use particles::{particle_counts, FractionCount};
pub use representative::{representative_size_mm, RepresentativeSizeMethod};
pub use superpave::{max_size_mm, mdl_percent_passing, nmas_mm, MdlAnchor};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
