//! # voronoi-cvt
//!
//! Bounded 3D Voronoi and power tessellations of seeds in a box or in a cylinder approximated
//! by an N-sided prism, the constrained Voronoi tessellation (CVT) of the dissertation
//! (section 6.3.2, after Mollon & Zhao 2012, Granular Matter 14:621) whose cell volumes follow
//! a target distribution, and the filling of each cell with a star-shaped particle.
//!
//! * [`tessellate`] / [`tessellate_power`]: cells as convex polyhedra ([`Cell`]: volume, centroid,
//!   vertices, faces with the neighbouring seed or wall) or as [`CellSummary`] (volume, centroid,
//!   face areas by neighbour). Each cell is the bounding box clipped by the walls and the
//!   bisector planes of the other seeds, nearest first through a grid, until voro++'s
//!   security-radius criterion proves that no farther seed can cut it (Rycroft 2009).
//! * [`cvt`]: the constrained tessellation. [`cvt::random_moves`] is the dissertation's method
//!   (move one random seed to a random position, keep the move if the distribution error
//!   falls); [`cvt::power_newton`] is the fast method: a power diagram whose weights are found by
//!   Newton's method on the semi-discrete optimal-transport dual so that every cell has its
//!   target volume (Aurenhammer, Hoffmann & Aronov 1998; de Goes et al. 2012), with Lloyd steps.
//! * [`fill`]: the largest scale of a star-shaped particle that keeps every vertex inside its
//!   cell (notes-shape section 2), random orientation, and the scale for a target solid fraction;
//!   optionally the placement optimised (best centre and scale by an exact LP for each rotation,
//!   rotation by Nelder-Mead): for a target of 0.5 with shape-gen particles the reached solid
//!   fraction rises from 0.21 to 0.42 (docs/PERFORMANCE.md).
//!
//! ## Why hand-written
//! `meshless_voronoi` 0.7 (the maintained pure-Rust candidate, evaluated in notes-shape
//! section 3) matches voro++ on random seeds, but it supports only cuboid (or periodic) domains
//! and ordinary Voronoi cells: the prism walls and the power diagram that the fast CVT needs are
//! not there, nor a neighbour-by-wall face tag. The bindings (`voro_rs`) build voro++'s C++ in
//! `build.rs`. The clipping and the grid search here are about 1000 lines, checked against voro++
//! fixtures, and about as fast as voro++ on one thread (docs/PERFORMANCE.md, `cargo xtask bench-voronoi`).
//!
//! ## Accuracy
//! Cell volumes sum to the domain volume to about 1e-15 relative (tested to 1e-12 on random,
//! grid and boundary seeds); neighbour sets equal voro++'s on the committed fixtures
//! (`fixtures/voronoi/`), whose volumes (printed by voro++ with 6 digits) agree to 1e-5.
//! Faces with an area below 1e-28 L^2 (L the domain size) are dropped: they arise only where four
//! or more seeds are cospherical, and there the neighbour set is ambiguous anyway; a vertex within
//! 1e-14 L of a cutting plane counts as on it, so a perfect grid gives only its six face neighbours.
//!
//! The constrained tessellation of 2000 cells reaches 10 % distribution error in about 1 s by
//! random moves and machine precision in 5 tessellations (0.3 s) by the power-Newton method
//! (docs/PERFORMANCE.md). Filled particles lie inside their cells to rounding (tested to 1e-12).
//!
//! ## What it refuses
//! No seeds; NaN or infinite coordinates or weights; seeds outside the domain (a seed on a wall is
//! fine); seeds closer than 1e-10 L (coincident); a flat or non-finite domain; fewer than three
//! prism sides. Each is a [`VoronoiError`] naming the seed and the value. A power cell can be
//! empty; it is returned with volume 0 and no faces.
//!
//! # Example
//! ```
//! use voronoi_cvt::{tessellate, CellSummary, Domain, TessellationParams};
//! use rand::SeedableRng;
//! let domain = Domain::unit_cube();
//! let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
//! let seeds = domain.random_seeds(100, &mut rng);
//! let cells: Vec<CellSummary> = tessellate(&domain, &seeds, &TessellationParams::default()).unwrap();
//! let total: f64 = cells.iter().map(|c| c.volume).sum();
//! assert!((total - 1.0).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

mod clip;
pub mod cvt;
mod domain;
mod error;
pub mod fill;
mod tessellate;

pub use domain::{Domain, DomainShape, WallPlane};
pub use error::VoronoiError;
pub use tessellate::{
    tessellate, tessellate_power, tessellate_with, Cell, CellOutput, CellSummary, ClippedCell, Diagram, Face,
    Neighbour, Power, TessellationParams, Voronoi,
};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
