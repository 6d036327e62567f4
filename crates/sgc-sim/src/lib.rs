//! `sgc-sim`: the Superpave gyratory compactor (AASHTO T 312) on `dem-core`, and the DEM packing
//! measurements the dissertation used (chapter 3 sections 3.3-3.5, chapter 5 section 6.4).
//!
//! * [`kinematics`]: the gyration in the physical frame: mould axis tilted by the internal angle,
//!   tilt direction precessing, no spin (parallel transport, `Omega = a x a_dot`).
//! * [`servo`]: the constant-pressure ram, `v = u_ff + alpha (F_t - F) / (K_c dt)`: proportional on the measured
//!   plate stiffness, plus a bounded feed-forward of the specimen's own measured velocity ([`servo::CreepFollower`])
//!   so the first gyration of a collapsing specimen holds 1 % (docs/sgc.md "Ram servo").
//! * [`clumps`]: clump specimens (coarse particles as rigid clumps of member-sphere templates scaled to their
//!   volume), a member-level cloud, particle-level measures.
//! * [`measure`]: solid fraction in the central zone, CN_c (Eq 3.12), contact probability
//!   (section 3.3.3), on plain particle data.
//! * [`force_pdf`]: the normalised contact-force distribution (Eq 5.14) and its fit (Eq 5.15).
//! * [`sweep`]: manifests of independent cases, shards from the launcher's rank variables, merge.
//!
//! * [`compactor`]: preparation, loading and gyration on `dem-core`, per-gyration outputs
//!   ([`run`] with a [`SgcSpec`], see `fixtures/examples/sgc/` and `docs/sgc.md`); linear-Coulomb,
//!   Hertz-Mindlin or Burgers contacts ([`compactor::CompactorLaw`]; Burgers dashpots divided by the
//!   speed-up so the Deborah numbers stay the machine's, [`spec::burgers_for_speedup`]); checkpoints
//!   every K gyrations and [`resume`], bit for bit; the contact-force distribution of the final state.
//!
//! Step cost: the compactor's step runs at the plain `dem-core` step's rate (benchmark `benches/step.rs`,
//! 1000 spheres: ratio 1.00-1.05, docs/PERFORMANCE.md).
//!
//! Accuracy and refusals are stated on each module.
//!
//! # Example
//! ```
//! use sgc_sim::kinematics::{Gyration, GyrationParams};
//! use dem_core::math::{angle_between, dot};
//!
//! // T 312: 1.16 deg internal angle, 30 gyrations per minute.
//! let g = Gyration::new(&GyrationParams::default(), [0.0, 0.0, 0.0575]).unwrap();
//! let s = g.state(g.end_of_gyration_s(3) + 0.1);
//! assert!((angle_between(s.axis, [0.0, 0.0, 1.0]) - 1.16f64.to_radians()).abs() < 1e-12);
//! // No spin: the mould's angular velocity has no component along its axis.
//! assert!(dot(s.angular_velocity_rad_s, s.axis).abs() < 1e-15);
//! ```
#![warn(missing_docs)]
// Component loops `for i in 0..3` over 3-vectors read as the formulas do; iterators would hide that.
#![allow(clippy::needless_range_loop)]

pub mod clumps;
pub mod compactor;
pub mod cvt_cloud;
pub mod error;
pub mod force_pdf;
pub mod kinematics;
pub mod measure;
pub mod servo;
pub mod snapshot;
pub mod spec;
pub mod specimen;
pub mod sweep;

pub use compactor::{resume, run, GyrationRecord, Observer, SgcReport, Silent};
pub use error::SgcError;
pub use snapshot::Snapshot;
pub use spec::SgcSpec;

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
