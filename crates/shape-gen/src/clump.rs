//! Overlapping-sphere clumps of a particle: ODEC in the Ferellec-McDowell form.
//!
//! Ferellec & McDowell (2008, 2010), after the ODEC method (Ashmawy et al. 2003, Das 2007):
//! for a surface vertex p with inward normal n, the largest sphere tangent to the surface at p
//! that contains no other vertex has centre p + r n and radius
//! r(p) = min over vertices q with t = (q - p).n > 0 of |q - p|^2 / (2 t)
//! (the sphere through p and q tangent at p), computed here in closed form instead of by growing
//! the radius in steps. A vertex q is *covered* by a sphere (c, r) when | |q - c| - r | <= Dmax.
//! Spheres are added from uncovered vertices until the uncovered fraction is <= Pmax, no usable
//! vertex is left, or `max_spheres` is reached; a sphere with r < Rmin is discarded (its vertex
//! is not tried again). Dmax and Rmin are fractions of the equivalent radius (3V/4pi)^(1/3), so
//! the parameters are scale-free.
//!
//! Vertex order: [`SeedOrder::Random`] is Ferellec-McDowell's (a seeded random uncovered vertex);
//! [`SeedOrder::LargestFirst`] takes the uncovered vertex with the largest tangent sphere, which
//! converges in volume with fewer spheres.
//!
//! The output ([`ClumpSphere`], particle frame = the mesh's coordinates) is what dem-core's clump
//! type takes. Quality ([`clump_quality`]): volume error, surface deviation and inertia error of the
//! union of spheres against the mesh, the union integrated on a voxel grid of stated resolution.

use crate::error::{Result, ShapeError};
use crate::mesh::{dot, norm, sub, TriMesh};
use nalgebra::Matrix3;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// One member sphere of a clump, in the particle frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClumpSphere {
    /// Centre (mesh coordinates).
    pub centre: [f64; 3],
    /// Radius (mesh units).
    pub radius: f64,
}

/// Which uncovered vertex seeds the next sphere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum SeedOrder {
    /// A seeded random uncovered vertex (Ferellec & McDowell).
    #[default]
    Random,
    /// The uncovered vertex whose tangent sphere is largest.
    LargestFirst,
}

/// ODEC parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OdecParams {
    /// Coverage distance Dmax, as a fraction of the equivalent radius.
    pub dmax: f64,
    /// Smallest sphere radius Rmin, as a fraction of the equivalent radius.
    pub rmin: f64,
    /// Accepted fraction of uncovered vertices Pmax (Packing2D default 0.05).
    pub pmax: f64,
    /// Upper bound on the sphere count.
    pub max_spheres: usize,
    /// Vertex order.
    pub order: SeedOrder,
    /// Seed of the random order.
    pub seed: u64,
}

impl Default for OdecParams {
    fn default() -> Self {
        OdecParams { dmax: 0.05, rmin: 0.05, pmax: 0.05, max_spheres: 200, order: SeedOrder::Random, seed: 1 }
    }
}

impl OdecParams {
    /// Refuses non-finite or out-of-range parameters.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [("dmax", self.dmax), ("rmin", self.rmin)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ShapeError::InvalidParameter { field, value, reason: "must be finite and > 0" });
            }
        }
        if !(self.pmax.is_finite() && (0.0..1.0).contains(&self.pmax)) {
            return Err(ShapeError::InvalidParameter { field: "pmax", value: self.pmax, reason: "must be in [0, 1)" });
        }
        if self.max_spheres == 0 {
            return Err(ShapeError::InvalidParameter { field: "max_spheres", value: 0.0, reason: "must be >= 1" });
        }
        Ok(())
    }
}

/// A clump and how it was stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Clump {
    /// Member spheres, in the order they were added (every prefix is itself a clump).
    pub spheres: Vec<ClumpSphere>,
    /// Fraction of vertices covered within Dmax at the end.
    pub coverage: f64,
}

/// Builds the ODEC clump of a closed, outward-oriented mesh.
pub fn odec(mesh: &TriMesh, params: &OdecParams) -> Result<Clump> {
    params.validate()?;
    mesh.validate()?;
    let mp = mesh.mass_properties()?;
    let r_eq = (3.0 * mp.volume / (4.0 * std::f64::consts::PI)).cbrt();
    let (dmax, rmin) = (params.dmax * r_eq, params.rmin * r_eq);
    let normals = crate::descriptors::refined_normals(mesh);
    let n = mesh.vertices.len();
    let r_cap = mesh.vertices.iter().map(|&v| norm(sub(v, mp.centroid))).fold(0.0, f64::max);
    let tangent_radius = |i: usize| -> f64 {
        let p = mesh.vertices[i];
        let nin = [-normals[i][0], -normals[i][1], -normals[i][2]];
        let mut r = r_cap;
        for (j, &q) in mesh.vertices.iter().enumerate() {
            if j == i {
                continue;
            }
            let d = sub(q, p);
            let t = dot(d, nin);
            if t > 0.0 {
                r = r.min(dot(d, d) / (2.0 * t));
            }
        }
        r
    };
    let all_radii: Option<Vec<f64>> = match params.order {
        SeedOrder::LargestFirst => Some((0..n).map(tangent_radius).collect()),
        SeedOrder::Random => None,
    };
    let mut covered = vec![false; n];
    let mut tried = vec![false; n];
    let mut n_covered = 0usize;
    let mut spheres = Vec::new();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(params.seed);
    while spheres.len() < params.max_spheres && (n - n_covered) as f64 > params.pmax * n as f64 {
        let candidates: Vec<usize> = (0..n).filter(|&i| !covered[i] && !tried[i]).collect();
        if candidates.is_empty() {
            break;
        }
        let i = match &all_radii {
            Some(r) => {
                *candidates.iter().max_by(|&&a, &&b| r[a].total_cmp(&r[b]).then(b.cmp(&a))).unwrap_or(&candidates[0])
            }
            None => candidates[rng.random_range(0..candidates.len())],
        };
        tried[i] = true;
        let r = all_radii.as_ref().map_or_else(|| tangent_radius(i), |v| v[i]);
        if r < rmin {
            continue;
        }
        let p = mesh.vertices[i];
        let c = [p[0] - r * normals[i][0], p[1] - r * normals[i][1], p[2] - r * normals[i][2]];
        for (j, &q) in mesh.vertices.iter().enumerate() {
            if !covered[j] && (norm(sub(q, c)) - r).abs() <= dmax {
                covered[j] = true;
                n_covered += 1;
            }
        }
        spheres.push(ClumpSphere { centre: c, radius: r });
    }
    Ok(Clump { spheres, coverage: n_covered as f64 / n as f64 })
}

/// Accuracy of a clump against its mesh.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClumpQuality {
    /// Number of spheres.
    pub spheres: usize,
    /// (V_union - V_mesh)/V_mesh, signed.
    pub volume_error: f64,
    /// Mean distance from the mesh vertices to the clump surface, / equivalent radius.
    pub mean_surface_deviation: f64,
    /// Largest such distance (one-sided Hausdorff, vertices to clump), / equivalent radius.
    pub max_surface_deviation: f64,
    /// Largest relative error of the three principal moments of inertia (sorted) of the union.
    pub inertia_error: f64,
    /// Voxel size of the union integration, / equivalent radius.
    pub grid_spacing: f64,
}

/// Volume, centroid and principal moments of a union of spheres, by the midpoint rule on a voxel
/// grid with `cells` cells along the longest side of its bounding box (unit density). The error is
/// O(h) at worst and ~1e-3 relative for 128 cells on a sphere (tested).
pub fn union_mass_properties(spheres: &[ClumpSphere], cells: usize) -> Result<(f64, [f64; 3], [f64; 3], f64)> {
    if spheres.is_empty() || cells == 0 {
        return Err(ShapeError::InvalidParameter {
            field: "spheres",
            value: spheres.len() as f64,
            reason: "need spheres and cells",
        });
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for s in spheres {
        if !(s.radius > 0.0 && s.radius.is_finite()) || s.centre.iter().any(|c| !c.is_finite()) {
            return Err(ShapeError::InvalidParameter {
                field: "radius",
                value: s.radius,
                reason: "sphere must be finite with r > 0",
            });
        }
        for k in 0..3 {
            lo[k] = lo[k].min(s.centre[k] - s.radius);
            hi[k] = hi[k].max(s.centre[k] + s.radius);
        }
    }
    let h = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max) / cells as f64;
    let dims: Vec<usize> = (0..3).map(|k| (((hi[k] - lo[k]) / h).ceil() as usize).max(1)).collect();
    let mut mark = vec![false; dims[0] * dims[1] * dims[2]];
    for s in spheres {
        let r2 = s.radius * s.radius;
        let range = |k: usize| {
            let a = (((s.centre[k] - s.radius - lo[k]) / h).floor().max(0.0)) as usize;
            let b = ((((s.centre[k] + s.radius - lo[k]) / h).ceil()) as usize).min(dims[k]);
            a..b
        };
        for i in range(0) {
            let x = lo[0] + (i as f64 + 0.5) * h - s.centre[0];
            for j in range(1) {
                let y = lo[1] + (j as f64 + 0.5) * h - s.centre[1];
                let rem = r2 - x * x - y * y;
                if rem < 0.0 {
                    continue;
                }
                for k in range(2) {
                    let z = lo[2] + (k as f64 + 0.5) * h - s.centre[2];
                    if z * z <= rem {
                        mark[(i * dims[1] + j) * dims[2] + k] = true;
                    }
                }
            }
        }
    }
    let (mut count, mut m1, mut m2) = (0usize, [0.0; 3], [[0.0; 3]; 3]);
    for i in 0..dims[0] {
        for j in 0..dims[1] {
            for k in 0..dims[2] {
                if mark[(i * dims[1] + j) * dims[2] + k] {
                    let p = [lo[0] + (i as f64 + 0.5) * h, lo[1] + (j as f64 + 0.5) * h, lo[2] + (k as f64 + 0.5) * h];
                    count += 1;
                    for a in 0..3 {
                        m1[a] += p[a];
                        for b in 0..3 {
                            m2[a][b] += p[a] * p[b];
                        }
                    }
                }
            }
        }
    }
    let cell = h * h * h;
    let volume = count as f64 * cell;
    let c = [m1[0] / count as f64, m1[1] / count as f64, m1[2] / count as f64];
    // central second moments, with the cell's own h^2/12 per axis
    let s = Matrix3::from_fn(|a, b| {
        (m2[a][b] / count as f64 - c[a] * c[b] + if a == b { h * h / 12.0 } else { 0.0 }) * volume
    });
    Ok((volume, c, principal_moments(&s), h))
}

fn principal_moments(s: &Matrix3<f64>) -> [f64; 3] {
    let tr = s.trace();
    let inertia = Matrix3::identity() * tr - s;
    let e = inertia.symmetric_eigen().eigenvalues;
    let mut m = [e[0], e[1], e[2]];
    m.sort_by(|a, b| a.total_cmp(b));
    m
}

/// Quality of `spheres` as an approximation of `mesh` (see [`ClumpQuality`]); `cells` is the voxel
/// count along the longest side for the union integrals.
pub fn clump_quality(mesh: &TriMesh, spheres: &[ClumpSphere], cells: usize) -> Result<ClumpQuality> {
    let mp = mesh.mass_properties()?;
    let r_eq = (3.0 * mp.volume / (4.0 * std::f64::consts::PI)).cbrt();
    let (volume, _, moments, h) = union_mass_properties(spheres, cells)?;
    let s = Matrix3::from_fn(|a, b| mp.second_moment[a][b]);
    let mesh_moments = principal_moments(&s);
    let inertia_error = (0..3).map(|k| ((moments[k] - mesh_moments[k]) / mesh_moments[k]).abs()).fold(0.0, f64::max);
    let (mut sum, mut worst) = (0.0, 0.0f64);
    for &q in &mesh.vertices {
        let d = spheres.iter().map(|s| norm(sub(q, s.centre)) - s.radius).fold(f64::INFINITY, f64::min).abs();
        sum += d;
        worst = worst.max(d);
    }
    Ok(ClumpQuality {
        spheres: spheres.len(),
        volume_error: (volume - mp.volume) / mp.volume,
        mean_surface_deviation: sum / mesh.vertices.len() as f64 / r_eq,
        max_surface_deviation: worst / r_eq,
        inertia_error,
        grid_spacing: h / r_eq,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::geodesic_sphere;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn sphere_gives_one_sphere() {
        let m = geodesic_sphere(3);
        let c = odec(&m, &OdecParams::default()).unwrap();
        assert_eq!(c.spheres.len(), 1);
        let s = c.spheres[0];
        assert!(norm(s.centre) < 1e-2);
        assert_relative_eq!(s.radius, 1.0, epsilon = 1e-2);
        let (v, ..) = union_mass_properties(&c.spheres, 128).unwrap();
        assert_relative_eq!(v, 4.0 / 3.0 * PI * s.radius.powi(3), max_relative = 1e-3);
        assert!(c.coverage >= 0.95);
    }

    #[test]
    fn union_of_two_spheres_matches_the_lens_formula() {
        // V = 2 (4/3 pi r^3) - lens, lens = pi (4r + d)(2r - d)^2 / 12
        let (r, d) = (1.0, 1.2);
        let s = [ClumpSphere { centre: [0.0; 3], radius: r }, ClumpSphere { centre: [d, 0.0, 0.0], radius: r }];
        let exact = 2.0 * 4.0 / 3.0 * PI - PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
        let (v, c, ..) = union_mass_properties(&s, 160).unwrap();
        assert_relative_eq!(v, exact, max_relative = 2e-3);
        assert_relative_eq!(c[0], d / 2.0, epsilon = 1e-3);
        // coincident spheres: the union is one sphere (where pair-overlap corrections fail)
        let two = [s[0], s[0]];
        let (v2, _, m2, _) = union_mass_properties(&two, 128).unwrap();
        let (v1, _, m1, _) = union_mass_properties(&s[..1], 128).unwrap();
        assert_eq!(v1, v2);
        assert_eq!(m1, m2);
        assert_relative_eq!(m1[0], 2.0 / 5.0 * (4.0 / 3.0 * PI), max_relative = 3e-3);
    }

    #[test]
    fn volume_error_falls_as_spheres_are_added() {
        let m = geodesic_sphere(3).mapped(|v| [2.0 * v[0], v[1], 0.5 * v[2]]);
        let p =
            OdecParams { pmax: 0.0, max_spheres: 40, order: SeedOrder::LargestFirst, dmax: 0.02, rmin: 0.02, seed: 3 };
        let c = odec(&m, &p).unwrap();
        assert!(c.spheres.len() >= 20);
        let errs: Vec<f64> = [1, 5, 10, 20]
            .iter()
            .map(|&k| clump_quality(&m, &c.spheres[..k], 96).unwrap().volume_error.abs())
            .collect();
        for w in errs.windows(2) {
            assert!(w[1] < w[0], "volume error did not fall: {errs:?}");
        }
    }

    #[test]
    fn coverage_reaches_one_minus_pmax_when_odec_stops_on_it() {
        let m = geodesic_sphere(3).mapped(|v| [1.5 * v[0], v[1], 0.7 * v[2]]);
        let p = OdecParams { pmax: 0.1, max_spheres: 10_000, ..OdecParams::default() };
        let c = odec(&m, &p).unwrap();
        assert!(c.coverage >= 0.9, "coverage {}", c.coverage);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let m = geodesic_sphere(1);
        for p in [
            OdecParams { dmax: 0.0, ..OdecParams::default() },
            OdecParams { rmin: f64::NAN, ..OdecParams::default() },
            OdecParams { pmax: 1.0, ..OdecParams::default() },
            OdecParams { max_spheres: 0, ..OdecParams::default() },
        ] {
            assert!(matches!(odec(&m, &p), Err(ShapeError::InvalidParameter { .. })));
        }
        assert!(union_mass_properties(&[], 10).is_err());
    }
}
