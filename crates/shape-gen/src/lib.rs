//! # shape-gen
//!
//! Star-shaped virtual aggregate particles whose shape descriptors can be dialled in, after
//! Mollon & Zhao (2014) as used in the dissertation (Sections 5.2-5.3), their five 3D shape
//! descriptors, the classes of Tables 5.1-5.3, the inverse problem, mesh export, and the
//! overlapping-sphere (ODEC) clump approximation that the DEM consumes.
//!
//! ## The chain
//! 1. [`mesh::geodesic_sphere`]: the 2562-vertex geodesic sphere (icosahedron subdivided 4 times).
//! 2. [`spectrum::Spectrum`]: D0 = 1, D1 = 0, D2, D3, D8 and the decay of Eq 5.8 (the printed
//!    "/2" is ambiguous: both readings are offered, see [`spectrum`]).
//! 3. [`field`]: the Gaussian radius field with covariance sum_l 2 D_l^2 P_l(cos alpha) (Eq 5.6
//!    corrected per ERRATA), by the dissertation's route ([`field::KlField`], Eq 5.5, covariance
//!    on the mesh + faer eigen-decomposition, cached in the object per spectrum) or the fast
//!    spherical-harmonic route ([`field::ShField`]), which draws the same random field.
//! 4. [`particle::Generator`]: seeded particles (`Pcg64`, one stream per particle), rejection of
//!    draws whose radius is not positive.
//! 5. [`descriptors`](mod@descriptors): flatness, elongation (Eq 5.1), roundness (Eq 5.2, curvature form),
//!    regularity (Eq 5.3, area form, clamped), sphericity (Eq 5.4), with volume, centroid,
//!    inertia and principal axes from [`mesh::TriMesh::mass_properties`].
//! 6. [`classes`] (Tables 5.1-5.3), [`inverse`] (targets -> spectrum), [`export`] (OBJ, STL),
//!    [`clump`] (ODEC, Ferellec-McDowell: Dmax, Rmin, Pmax).
//!
//! ## Accuracy (tested)
//! * Sphere (all D_k = 0): flatness = elongation = 1 exactly, sphericity 0.999431 (the polyhedron's
//!   sqrt(R_insc/R_circ) = sqrt(0.998862)), roundness 1, regularity at its clamp 6.
//! * Ellipsoid 2 : 1 : 0.5 on the mesh: flatness and elongation 0.5 to 1e-12, sphericity 0.5 to 1e-3.
//! * Descriptors are invariant to rotation, translation and scale (1e-7 or better).
//! * The inscribed radius (sphericity, roundness) is a local maximum found from two starts: on
//!   average 0.23 % below the largest of 7-start searches (docs/PERFORMANCE.md).
//! * Both field routes reproduce the point variance sum 2 D_l^2 within Monte Carlo error, and their
//!   descriptor statistics agree (integration test `tests/paths_agree.rs`).
//!
//! ## What it refuses
//! NaN, infinite or negative spectrum descriptors, a degree outside 8..=64, a spectrum so strong
//! that no draw in `max_attempts` keeps every radius positive ([`ShapeError::RadiusNotPositive`]
//! with the point standard deviation), meshes with non-positive volume, out-of-range ODEC or fit
//! parameters. No function returns NaN for valid input.
//!
//! ## Written by hand, and why
//! The geodesic sphere (40 lines), the real spherical harmonics (the recurrences are 30 lines;
//! `sphrs` adds a dependency for less control over ordering), Welzl's minimum enclosing sphere
//! and the ODEC clump: no maintained crate does these for f64 meshes in this form. The 3D
//! Nelder-Mead (the inverse problem, the reference inscribed sphere) and the dense 4-variable
//! simplex LP of the inscribed sphere are the workspace's shared ones, in the `numerics` crate.
//! Eigen-solves use faer (the 2562 x 2562 covariance) and nalgebra (3 x 3), and so do the small
//! least-squares solves of the curvature fit (nalgebra's LU); the convex hull and the
//! point-to-mesh distance use parry3d-f64.
//!
//! # Example
//! ```
//! use shape_gen::{particle::Generator, spectrum::Spectrum};
//! let spectrum = Spectrum { max_degree: 8, ..Spectrum::new(0.1, 0.05, 0.0) };
//! let generator = Generator::spherical_harmonic(&spectrum, 2)?; // 162-vertex mesh for speed
//! let (particle, _draws) = generator.generate(42, 0)?;
//! let d = particle.descriptors()?;
//! assert!(d.flatness > 0.0 && d.flatness <= 1.0 && d.elongation <= 1.0);
//! assert!(d.sphericity > 0.0 && d.sphericity <= 1.0);
//! # Ok::<(), shape_gen::ShapeError>(())
//! ```
#![warn(missing_docs)]
// Index loops read like the equations they implement (3x3 and 5x5 systems, simplex vertices).
#![allow(clippy::needless_range_loop)]

pub mod classes;
pub mod clump;
pub mod descriptors;
pub mod error;
pub mod export;
pub mod field;
pub mod inverse;
pub mod mesh;
pub mod particle;
pub mod spectrum;
pub mod stretch;

pub use clump::{odec, Clump, ClumpSphere, OdecParams};
pub use descriptors::{descriptors, ShapeDescriptors};
pub use error::ShapeError;
pub use particle::{Generator, Particle};
pub use spectrum::{DecayReading, Spectrum};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
