//! # packing-analytic
//!
//! Analytical packing models of an aggregate blend, as chapter 2 of the dissertation uses them to
//! estimate VMA and the aggregate skeleton, plus de Larrard's compressible packing model as an
//! independent second opinion.
//!
//! | module | what | source |
//! |---|---|---|
//! | [`interaction`] | A, B (occupation, filling), C, D (mixing) | Eqs 2.3, 2.6 (ERRATA: `10.97 r^2`, full digits) |
//! | [`discrete`] | linear, mixture and linear-mixture models on size classes | Eqs 2.2-2.10 (ERRATA: small/large ratio, `V_i X_i` first term) |
//! | [`continuous`] | the same on a continuous RRSB distribution; predictive and calibrated CPS | Eqs 2.14-2.16, section 2.2.3 (ERRATA: SUMR uses B on `[d_min, N]`, LUMR uses A on `[M, d_max]`) |
//! | [`skeleton`] | size ranges, disruption factor, Suzuki-Oshima coordination number | Eqs 2.13, 2.17-2.24 (ERRATA: Eq 2.21 rewritten) |
//! | [`unit_weight`] | initial packing densities from unit weights | Eq 2.11 (with the chosen unit weight, as Table 2.3) |
//! | [`cpm`] | de Larrard's compressible packing model | de Larrard (1999) |
//! | [`furnas`] | the exact binary limit for a size ratio -> 0 | Furnas (1931), Westman and Hugill (1930) |
//!
//! Every ambiguous printed equation is an explicit option with the corrected reading as the
//! default: [`V0Reading`] (V0 of Eq 2.15 divided by W, as Yu-Standish, or not, as printed),
//! [`LinearSums`] (own V_j or the dominant V_i in Eq 2.2), [`UnmixedVolume`], the limit ratio
//! (0.154 of Eq 2.7 or 0.22 of Eq 2.13), [`skeleton::VoidReading`] (Eq 2.18b), the coordination
//! number's [`skeleton::NeighbourSet`] and [`skeleton::MonoPorosity`].
//!
//! ## Accuracy
//! * Discrete models: closed-form sums, exact to rounding (a few ulp per term).
//! * Continuous model: W and V0 exact from the RRSB CDF; the double C integral and the un-mixed
//!   integrals by Gauss-Legendre in ln x on panels split at every kink. The error falls
//!   exponentially with the points per panel q: over the 25 Vavrik mixtures the predictive VMA is
//!   within 2e-3 points of the converged value at q = 4, 1e-5 at q = 6, 3e-8 at q = 8 and 1e-13 at
//!   q = 12 (the default; about 5 ms per mixture); `cargo xtask convergence packing` prints the
//!   error-time curve and `docs/PERFORMANCE.md` keeps it.
//! * Exact limits tested: size ratio -> 0 gives the Furnas lines (linear model and CPM), equal sizes
//!   give ideal mixing and the mono-size packing, V >= 1 always (proptest).
//! * Against the dissertation: the corrected model over-predicts the lab VMA of Table 2.2; see
//!   `docs/REPRODUCTION.md` (section packing-analytic and structure-zones) for the figures.
//!
//! ## What it refuses
//! NaN or non-positive sizes, fractions outside [0, 1] or not summing to 1 ([`Mixture::normalised`]
//! rescales), packing densities outside (0, 1], an empty mixture, RRSB spreads outside
//! [0.05, 50], a specific volume below 1 (Eq 2.6 extrapolated too far: [`PackingError::SpecificVolumeBelowOne`]),
//! the impossible printed Eq 2.18b, and (on request) zones outside Eq 2.6's fit range.
//!
//! Written by hand because no crate implements these models; the Gauss-Legendre rule is twenty
//! lines and not worth a dependency.
//!
//! # Example
//! ```
//! use packing_analytic::{linear_mixture_model, LinearMixtureOptions, Mixture, SizeClass};
//! let mix = Mixture::new(&[
//!     SizeClass { diameter_mm: 8.0, volume_fraction: 0.6, initial_packing_density: 0.55 },
//!     SizeClass { diameter_mm: 2.0, volume_fraction: 0.25, initial_packing_density: 0.60 },
//!     SizeClass { diameter_mm: 0.3, volume_fraction: 0.15, initial_packing_density: 0.65 },
//! ])?;
//! let rep = linear_mixture_model(&mix, &LinearMixtureOptions::default())?;
//! assert!(rep.specific_volume >= 1.0 && rep.vma_pct() > 0.0 && rep.vma_pct() < 45.0);
//! # Ok::<(), packing_analytic::PackingError>(())
//! ```
#![warn(missing_docs)]

pub mod classes;
pub mod continuous;
pub mod cpm;
pub mod discrete;
pub mod error;
pub mod furnas;
pub mod interaction;
pub mod quadrature;
pub mod skeleton;
pub mod unit_weight;

pub use classes::{sieve_classes, Mixture, SizeClass};
pub use continuous::{CalibratedCps, ContinuousModel, ContinuousOptions, ControlPoint, Grading, InitialPacking, Rrsb};
pub use discrete::{
    linear_mixture_model, linear_model, mixture_model, FitRangePolicy, LinearMixtureOptions, LinearMixtureReport,
    LinearSums, MixtureOptions, UnmixedVolume, V0Reading,
};
pub use error::PackingError;

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
