//! # numerics
//!
//! The small numerical methods shared by aggpack's crates, each in one place:
//!
//! * [`nelder_mead`]: the Nelder-Mead simplex minimiser (Nelder & Mead 1965, coefficients 1, 2,
//!   0.5, 0.5) on points of a fixed dimension `N`, stopped on the simplex size, optionally on the
//!   spread of its values, and on an evaluation or iteration budget. `shape-gen` (the inverse
//!   problem, the reference inscribed sphere), `voronoi-cvt` (the placement of a particle in its
//!   cell) and `structure-zones` (the void-ratio calibration) call it.
//! * [`simplex`]: the dense simplex method (Dantzig 1963) on the full tableau with Bland's rule
//!   (Bland 1977), for `max c.x` subject to `A x <= b`, `x >= 0`, `b >= 0`. `voronoi-cvt` (the
//!   best centre and scale of a particle in a cell) and `shape-gen` (the Chebyshev centre of the
//!   linearised faces, the step of the inscribed-sphere search) call it.
//!
//! * [`golden_section`]: golden-section search for the minimum or maximum of a unimodal function on
//!   an interval (Kiefer 1953), for the one-parameter searches of `packing-analytic` and `sgc-sim`.
//! * [`vec3`] and [`quat`]: 3-vector arithmetic on plain `[f64; 3]` and unit quaternions, the
//!   geometry of every crate that works on points (the DEM kernels, the tessellation's cell
//!   clipping, the shape meshes, the compactor's kinematics); `dem_core::math` re-exports them.
//!
//! Small dense linear systems are not solved here: the crates use nalgebra's LU decomposition.
//!
//! ## Written by hand, and why
//! Both methods are short (about 80 lines each) and the problems are tiny (2 or 3 unknowns for
//! Nelder-Mead; 4 to 7 variables and a few dozen rows for the LP) but solved thousands of times:
//! `argmin` would bring a dependency tree and a trait-based problem set-up for one routine, and an
//! LP crate's model building (`good_lp`, `minilp`, `microlp`) costs more than these solves. The
//! callers also rely on details that a general crate does not promise: a fixed evaluation order
//! (the same input gives the same bits), a pivot tolerance relative to the caller's data, and
//! Bland's rule so that the degenerate programs of points on faces cannot cycle.
//!
//! ## Accuracy and limits
//! Nelder-Mead is a heuristic direct search: it finds a local minimum and may stall on a
//! non-smooth objective (Lagarias et al. 1998 prove convergence only in one and two dimensions
//! for strictly convex functions); a NaN value counts as +infinity. The simplex method needs
//! `b >= 0` (so that `x = 0` is a feasible start and no first phase is needed); it reports an
//! unbounded program and stops on a pivot limit. Neither panics on any input.
//!
//! # Example
//! ```
//! use numerics::nelder_mead::{nelder_mead, NelderMead};
//! let settings = NelderMead { x_tol: 1e-9, f_tol: Some(1e-14), ..NelderMead::new([0.5; 2], 2000) };
//! let m = nelder_mead(|p: &[f64; 2]| (p[0] - 1.0).powi(2) + (p[1] - 2.0).powi(2), [0.0; 2], &settings);
//! assert!((m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] - 2.0).abs() < 1e-6);
//! ```
#![warn(missing_docs)]

pub mod golden_section;
pub mod nelder_mead;
pub mod quat;
pub mod simplex;
pub mod vec3;

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
