//! The five shape descriptors of the dissertation (Eqs 5.1-5.4), carried to 3D.
//!
//! * **Flatness** S/I and **elongation** I/L (Eq 5.1a,b): L >= I >= S are the extents of the vertex
//!   set along the principal axes of the solid's inertia tensor (divergence-theorem integrals).
//! * **Sphericity** sqrt(R_insc/R_circ) (Eq 5.4, Riley 1941): R_circ is the minimum enclosing sphere
//!   of the vertices (Welzl 1991, randomised incremental, exact to rounding); R_insc is the
//!   largest inscribed sphere, the maximum over interior points of the exact distance to the
//!   surface, by sequential linear programming (the Chebyshev centre of the linearised nearest
//!   faces, iterated to a certified local maximum) from the centroid and from the best of 12
//!   screened points on the principal axes ([`largest_inscribed_sphere_screened`]). For a convex
//!   mesh the maximum is global; a star-shaped non-convex particle has several local maxima, and
//!   over 200 particles of the default spectrum the two-start search is within 0.23 % of the best
//!   of all methods tried on average (worst 4.3 %), against 1.6 % (worst 16 %) for the earlier
//!   single Nelder-Mead (docs/PERFORMANCE.md).
//! * **Roundness** (Eq 5.2, Wadell 1932, in the curvature form of Zhao & Wang 2016): at each vertex
//!   the curvature tensor is fitted by least squares to the normal curvatures
//!   kappa_ij = -2 n_i.(p_j - p_i)/|p_j - p_i|^2 towards its 1-ring neighbours (exact on a
//!   sphere). A vertex is a *corner* when its radius of curvature 1/kappa_max is smaller than
//!   (1 - [`CORNER_TOLERANCE`]) R_insc; roundness is the area-weighted mean corner radius divided
//!   by R_insc, and 1 when there is no corner. The tolerance keeps the curvature estimator's
//!   discretisation error (under 0.2 % on the 2562-vertex sphere) from flagging a sphere's vertices.
//!   Eq 5.2 as printed averages "overlapping spheres filling the volume"; the corner-circle form is
//!   Wadell's and Mollon & Zhao's (2012) 2D rule, whose exact 3D version is not published.
//! * **Regularity** (Eq 5.3, Mollon & Zhao 2012) log10(P/(P - P_convex)) with the perimeter replaced
//!   by the surface area: log10(A/(A - A_hull)), A_hull the area of the convex hull of the vertices.
//!   For a convex particle A - A_hull is zero (or rounding noise), so the value is clamped at
//!   [`REGULARITY_CLAMP`] = 6 (A - A_hull <= 1e-6 A); the dissertation notes that regularity above
//!   3-4 is already "perfect regularity". log is read as log10 (notes-shape section 0).
//!
//! Every descriptor is invariant to translation, rotation and scaling (tested).
//!
//! One module per stage: [`minimum_enclosing_sphere`] (`enclosing`), the largest inscribed
//! sphere (`inscribed`) on the exact distance to the surface and the point-in-mesh test
//! (`distance`), the curvatures and roundness (`curvature`); the principal extents, the
//! regularity and the assembly of the five descriptors are here.

mod curvature;
mod distance;
mod enclosing;
mod inscribed;

pub use curvature::{max_principal_curvatures, refined_normals, roundness};
pub use distance::inside;
pub use enclosing::minimum_enclosing_sphere;
pub use inscribed::{
    largest_inscribed_sphere, largest_inscribed_sphere_nelder_mead, largest_inscribed_sphere_screened,
    largest_inscribed_sphere_slp,
};

use crate::error::{Result, ShapeError};
use crate::mesh::{dot, sub, TriMesh};
use parry3d_f64::math::Point;
use serde::Serialize;

/// Regularity of a convex particle (where A - A_hull <= 10^-6 A).
pub const REGULARITY_CLAMP: f64 = 6.0;

/// Runs of the inscribed-sphere search in [`descriptors`] (the centroid and the best screened
/// point; see [`largest_inscribed_sphere_screened`]).
pub const INSCRIBED_RUNS: usize = 2;

/// Relative margin below R_insc for a vertex to count as a corner in [`roundness`].
pub const CORNER_TOLERANCE: f64 = 0.01;

/// The five descriptors of a particle and the geometric quantities they come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShapeDescriptors {
    /// S/I (Eq 5.1a).
    pub flatness: f64,
    /// I/L (Eq 5.1b).
    pub elongation: f64,
    /// Wadell roundness, curvature form (Eq 5.2).
    pub roundness: f64,
    /// sqrt(R_insc/R_circ) (Eq 5.4).
    pub sphericity: f64,
    /// log10(A/(A - A_hull)), clamped at [`REGULARITY_CLAMP`] (Eq 5.3, 3D).
    pub regularity: f64,
    /// Long, intermediate and short principal extents L, I, S.
    pub extents: [f64; 3],
    /// Radius of the largest inscribed sphere.
    pub inscribed_radius: f64,
    /// Radius of the minimum enclosing sphere.
    pub circumscribed_radius: f64,
    /// Enclosed volume.
    pub volume: f64,
    /// Surface area A.
    pub area: f64,
    /// Convex-hull area A_hull.
    pub hull_area: f64,
    /// Fraction of the surface area at corner vertices (0 for a sphere).
    pub corner_area_fraction: f64,
}

/// All five descriptors of a closed, outward-oriented mesh.
pub fn descriptors(mesh: &TriMesh) -> Result<ShapeDescriptors> {
    mesh.validate()?;
    let mp = mesh.mass_properties()?;
    let frame = mp.principal_frame();
    let extents_along_axes = axis_extents(mesh, mp.centroid, &frame.axes);
    let mut extents = extents_along_axes;
    extents.sort_by(|a, b| b.total_cmp(a));
    if extents[2].is_nan() || extents[2] <= 0.0 {
        return Err(ShapeError::DegenerateMesh { reason: "zero principal extent (flat mesh)", value: extents[2] });
    }
    let (_, r_circ) = minimum_enclosing_sphere(&mesh.vertices)?;
    let (_, r_insc) =
        largest_inscribed_sphere_screened(mesh, mp.centroid, &frame.axes, extents_along_axes, INSCRIBED_RUNS)?;
    let area = mesh.area();
    let hull_area = convex_hull_area(&mesh.vertices)?;
    let (roundness, corner_area_fraction) = roundness(mesh, r_insc);
    Ok(ShapeDescriptors {
        flatness: extents[2] / extents[1],
        elongation: extents[1] / extents[0],
        roundness,
        sphericity: (r_insc / r_circ).sqrt(),
        regularity: regularity(area, hull_area),
        extents,
        inscribed_radius: r_insc,
        circumscribed_radius: r_circ,
        volume: mp.volume,
        area,
        hull_area,
        corner_area_fraction,
    })
}

/// Extents (max - min of the vertex projections) along the three axes, sorted L >= I >= S.
pub fn principal_extents(mesh: &TriMesh, centroid: [f64; 3], axes: &[[f64; 3]; 3]) -> [f64; 3] {
    let mut e = axis_extents(mesh, centroid, axes);
    e.sort_by(|a, b| b.total_cmp(a));
    e
}

/// Extents (max - min of the vertex projections) along each of the three axes, in axis order.
pub fn axis_extents(mesh: &TriMesh, centroid: [f64; 3], axes: &[[f64; 3]; 3]) -> [f64; 3] {
    let mut e = [0.0; 3];
    for (k, ax) in axes.iter().enumerate() {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in &mesh.vertices {
            let t = dot(sub(v, centroid), *ax);
            lo = lo.min(t);
            hi = hi.max(t);
        }
        e[k] = hi - lo;
    }
    e
}

/// Regularity log10(A/(A - A_hull)) clamped at [`REGULARITY_CLAMP`] (never NaN or infinite).
pub fn regularity(area: f64, hull_area: f64) -> f64 {
    let excess = area - hull_area;
    if excess <= area * 10f64.powf(-REGULARITY_CLAMP) {
        REGULARITY_CLAMP
    } else {
        (area / excess).log10().min(REGULARITY_CLAMP)
    }
}

/// Area of the convex hull of the points (quickhull of parry3d).
pub fn convex_hull_area(points: &[[f64; 3]]) -> Result<f64> {
    let pts: Vec<Point<f64>> = points.iter().map(|p| Point::new(p[0], p[1], p[2])).collect();
    let (hv, hf) = parry3d_f64::transformation::try_convex_hull(&pts).map_err(|_| ShapeError::DegenerateMesh {
        reason: "convex hull failed (coplanar points?)",
        value: points.len() as f64,
    })?;
    Ok(hf
        .iter()
        .map(|f| {
            let (a, b, c) = (hv[f[0] as usize], hv[f[1] as usize], hv[f[2] as usize]);
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{geodesic_sphere, norm};
    use approx::assert_relative_eq;

    #[test]
    fn sphere_descriptors() {
        let m = geodesic_sphere(4);
        let d = descriptors(&m).unwrap();
        assert_eq!(d.flatness, 1.0);
        assert_eq!(d.elongation, 1.0);
        // notes-shape T3: sqrt(0.998862) = 0.999431 on the 2562-vertex polyhedron
        assert_relative_eq!(d.sphericity, 0.99943, epsilon = 5e-6);
        assert_relative_eq!(d.circumscribed_radius, 1.0, epsilon = 1e-12);
        assert_eq!(d.regularity, REGULARITY_CLAMP);
        assert_eq!(d.roundness, 1.0);
        assert_eq!(d.corner_area_fraction, 0.0);
    }

    #[test]
    fn curvature_of_the_sphere_mesh_is_within_0_2_percent() {
        let k = max_principal_curvatures(&geodesic_sphere(4));
        let worst = k.iter().map(|x| (x - 1.0).abs()).fold(0.0, f64::max);
        assert!(worst < 2e-3, "worst curvature error {worst}");
    }

    #[test]
    fn ellipsoid_2_1_half_has_flatness_and_elongation_one_half() {
        let m = geodesic_sphere(4).mapped(|v| [2.0 * v[0], v[1], 0.5 * v[2]]);
        let d = descriptors(&m).unwrap();
        assert_relative_eq!(d.flatness, 0.5, epsilon = 1e-12);
        assert_relative_eq!(d.elongation, 0.5, epsilon = 1e-12);
        // exact value sqrt(c/a) = 0.5; the mesh gives 0.49996 (notes-shape T4)
        assert_relative_eq!(d.sphericity, 0.5, epsilon = 1e-3);
        assert!(d.roundness < 1.0 && d.roundness > 0.0);
        assert_eq!(d.regularity, REGULARITY_CLAMP);
    }

    #[test]
    fn descriptors_are_rotation_translation_and_scale_invariant() {
        let base = geodesic_sphere(3).mapped(|v| {
            let r = 1.0 + 0.15 * v[0] * v[1] + 0.1 * (3.0 * v[2] * v[2] - 1.0) + 0.05 * v[0] * v[2] * v[1] * 4.0;
            [r * v[0], r * v[1], r * v[2]]
        });
        let d0 = descriptors(&base).unwrap();
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let (c2, s2) = (1.1f64.cos(), 1.1f64.sin());
        let moved = base.mapped(|v| {
            let x = [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]];
            let y = [x[0], c2 * x[1] - s2 * x[2], s2 * x[1] + c2 * x[2]];
            [3.7 * y[0] + 5.0, 3.7 * y[1] - 2.0, 3.7 * y[2] + 1.0]
        });
        let d1 = descriptors(&moved).unwrap();
        assert_relative_eq!(d0.flatness, d1.flatness, epsilon = 1e-9);
        assert_relative_eq!(d0.elongation, d1.elongation, epsilon = 1e-9);
        assert_relative_eq!(d0.sphericity, d1.sphericity, epsilon = 2e-6);
        // roundness divides by R_insc, resolved to ~1e-6
        assert_relative_eq!(d0.roundness, d1.roundness, epsilon = 2e-6);
        assert_relative_eq!(d0.regularity, d1.regularity, epsilon = 1e-6);
    }

    #[test]
    fn welzl_handles_small_and_degenerate_sets() {
        let (c, r) = minimum_enclosing_sphere(&[[1.0, 2.0, 3.0]]).unwrap();
        assert_eq!((c, r), ([1.0, 2.0, 3.0], 0.0));
        let (_, r) = minimum_enclosing_sphere(&[[0.0; 3], [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).unwrap();
        assert_relative_eq!(r, 1.0, epsilon = 1e-15);
        // regular tetrahedron: circumradius sqrt(3/8) * edge
        let t = [[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]];
        let (c, r) = minimum_enclosing_sphere(&t).unwrap();
        assert_relative_eq!(r, 3f64.sqrt(), epsilon = 1e-14);
        assert!(norm(c) < 1e-14);
        assert!(minimum_enclosing_sphere(&[]).is_err());
    }

    #[test]
    fn regularity_is_clamped_and_finite() {
        assert_eq!(regularity(1.0, 1.0), REGULARITY_CLAMP);
        assert_eq!(regularity(1.0, 1.0 + 1e-15), REGULARITY_CLAMP);
        assert_relative_eq!(regularity(1.0, 0.9), 1.0, epsilon = 1e-12);
    }
}
