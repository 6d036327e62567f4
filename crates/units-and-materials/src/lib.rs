//! # units-and-materials
//!
//! The shared base of the aggpack workspace: every other crate depends on this one and on
//! nothing else of the workspace below it.
//!
//! * [`units`]: conversions used at the edges (in/mm, lb/ft3 and kg/m3, psi and kPa), the
//!   water-density convention, and small newtypes where a mix-up is likely
//!   ([`units::SieveMm`], [`units::Percent`]).
//! * [`sieves`]: the standard sieve series (AASHTO M 92 / ASTM E11) in mm with US names.
//! * [`materials`]: material records (aggregate stockpile, binder, mineral filler) and the blend specific
//!   gravity ([`materials::blend_specific_gravity`], the mass-weighted harmonic mean of AASHTO R 35 / MS-2).
//! * [`error`]: the shared error vocabulary ([`MaterialError`]).
//!
//! SI inside, US customary only at the edges. Everything here is plain data and pure
//! functions: no numerical method lives in this crate, so there is nothing to converge.
#![warn(missing_docs)]

pub mod error;
pub mod materials;
pub mod sieves;
pub mod units;

pub use error::MaterialError;
pub use materials::{AggregateStockpile, Binder, MineralFiller, SieveReading};
pub use sieves::{Sieve, SieveSeries, STANDARD_SIEVES};
pub use units::{Percent, SieveMm, WaterDensity};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
