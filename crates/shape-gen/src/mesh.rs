//! Triangle meshes: the geodesic sphere, mass properties and principal axes.
//!
//! Mass properties use the divergence theorem on the tetrahedra (origin, a, b, c) of each face
//! (Tonon 2004, "Explicit exact formulas for the 3-D tetrahedron inertia tensor"): exact for the
//! polyhedron, to rounding.

use crate::error::{Result, ShapeError};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

/// A closed, outward-oriented (counter-clockwise seen from outside) triangle mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside.
    pub faces: Vec<[u32; 3]>,
}

/// The geodesic sphere of radius 1: an icosahedron whose faces are split into four `level` times,
/// each new (edge-midpoint) vertex projected onto the sphere. Level 4 gives 2562 vertices, 5120
/// faces and 7680 edges, the mesh of Mollon & Zhao (2014) used in the dissertation (Section 5.3.1).
///
/// The icosahedron is the golden-ratio one (0, +-1, +-phi), so from level 1 on there are vertices on
/// the six coordinate axes and the mesh is symmetric in the three coordinate planes.
pub fn geodesic_sphere(level: u32) -> TriMesh {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, phi, 0.0],
        [1.0, phi, 0.0],
        [-1.0, -phi, 0.0],
        [1.0, -phi, 0.0],
        [0.0, -1.0, phi],
        [0.0, 1.0, phi],
        [0.0, -1.0, -phi],
        [0.0, 1.0, -phi],
        [phi, 0.0, -1.0],
        [phi, 0.0, 1.0],
        [-phi, 0.0, -1.0],
        [-phi, 0.0, 1.0],
    ];
    let mut vertices: Vec<[f64; 3]> = raw.iter().map(|v| normalize(*v)).collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut cache: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<[f64; 3]>| -> u32 {
            let key = if a < b { (a, b) } else { (b, a) };
            *cache.entry(key).or_insert_with(|| {
                let (p, q) = (vertices[a as usize], vertices[b as usize]);
                vertices.push(normalize([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                (vertices.len() - 1) as u32
            })
        };
        for f in &faces {
            let ab = midpoint(f[0], f[1], &mut vertices);
            let bc = midpoint(f[1], f[2], &mut vertices);
            let ca = midpoint(f[2], f[0], &mut vertices);
            next.push([f[0], ab, ca]);
            next.push([f[1], bc, ab]);
            next.push([f[2], ca, bc]);
            next.push([ab, bc, ca]);
        }
        faces = next;
    }
    TriMesh { vertices, faces }
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / n, v[1] / n, v[2] / n]
}

/// Volume, centroid and inertia of a solid of unit density bounded by a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Enclosed volume (mesh units cubed).
    pub volume: f64,
    /// Centroid of the solid.
    pub centroid: [f64; 3],
    /// Inertia tensor about the centroid, unit density: I = tr(S) 1 - S with S the central
    /// second-moment matrix.
    pub inertia: [[f64; 3]; 3],
    /// Central second-moment matrix S = integral of (x - c)(x - c)^T dV.
    pub second_moment: [[f64; 3]; 3],
}

/// Principal frame of a solid: axes sorted from the longest (largest second moment) to the shortest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalFrame {
    /// Unit axes, rows: `[0]` the long (L) axis, `[1]` intermediate (I), `[2]` short (S).
    pub axes: [[f64; 3]; 3],
    /// Principal moments of inertia about those axes (smallest first, matching the long axis).
    pub moments: [f64; 3],
}

impl TriMesh {
    /// Checks the mesh is usable: at least 4 vertices and 4 faces, finite coordinates, valid indices.
    pub fn validate(&self) -> Result<()> {
        if self.vertices.len() < 4 || self.faces.len() < 4 {
            return Err(ShapeError::DegenerateMesh {
                reason: "fewer than 4 vertices or faces",
                value: self.faces.len() as f64,
            });
        }
        for v in &self.vertices {
            for &c in v {
                if !c.is_finite() {
                    return Err(ShapeError::DegenerateMesh { reason: "non-finite vertex coordinate", value: c });
                }
            }
        }
        let n = self.vertices.len() as u32;
        for f in &self.faces {
            if f.iter().any(|&i| i >= n) {
                return Err(ShapeError::DegenerateMesh { reason: "face index out of range", value: f64::from(n) });
            }
        }
        Ok(())
    }

    /// Number of distinct edges.
    pub fn edge_count(&self) -> usize {
        let mut edges = std::collections::HashSet::new();
        for f in &self.faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                edges.insert(if a < b { (a, b) } else { (b, a) });
            }
        }
        edges.len()
    }

    /// Surface area.
    pub fn area(&self) -> f64 {
        self.faces.iter().map(|f| 0.5 * norm(cross(self.edge(f, 0, 1), self.edge(f, 0, 2)))).sum()
    }

    fn edge(&self, f: &[u32; 3], a: usize, b: usize) -> [f64; 3] {
        sub(self.vertices[f[b] as usize], self.vertices[f[a] as usize])
    }

    /// Returns a copy scaled by `s` about the origin.
    pub fn scaled(&self, s: f64) -> TriMesh {
        TriMesh {
            vertices: self.vertices.iter().map(|v| [v[0] * s, v[1] * s, v[2] * s]).collect(),
            faces: self.faces.clone(),
        }
    }

    /// Returns a copy with every vertex mapped by `f`.
    pub fn mapped(&self, f: impl Fn([f64; 3]) -> [f64; 3]) -> TriMesh {
        TriMesh { vertices: self.vertices.iter().map(|&v| f(v)).collect(), faces: self.faces.clone() }
    }

    /// Volume, centroid and central inertia by the divergence theorem over face tetrahedra (Tonon 2004).
    /// Refuses a mesh whose volume is not positive (inside-out or flat).
    pub fn mass_properties(&self) -> Result<MassProperties> {
        let mut vol6 = 0.0;
        let mut first = [0.0; 3];
        let mut second = [[0.0; 3]; 3];
        for f in &self.faces {
            let a = self.vertices[f[0] as usize];
            let b = self.vertices[f[1] as usize];
            let c = self.vertices[f[2] as usize];
            let det = dot(a, cross(b, c));
            vol6 += det;
            let s = [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]];
            for i in 0..3 {
                first[i] += det * s[i];
                for j in 0..3 {
                    // integral over the tetrahedron (0,a,b,c) of x_i x_j = det/120 (sum_k v_k v_k^T + s s^T)_ij
                    second[i][j] += det * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
                }
            }
        }
        let volume = vol6 / 6.0;
        if (volume.is_nan() || volume <= 0.0) || !volume.is_finite() {
            return Err(ShapeError::DegenerateMesh { reason: "mesh volume is not positive", value: volume });
        }
        let centroid = [first[0] / 24.0 / volume, first[1] / 24.0 / volume, first[2] / 24.0 / volume];
        let mut s = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] = second[i][j] / 120.0 - volume * centroid[i] * centroid[j];
            }
        }
        let tr = s[0][0] + s[1][1] + s[2][2];
        let mut inertia = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                inertia[i][j] = if i == j { tr - s[i][j] } else { -s[i][j] };
            }
        }
        Ok(MassProperties { volume, centroid, inertia, second_moment: s })
    }

    /// Area-weighted outward vertex normals (unit length).
    pub fn vertex_normals(&self) -> Vec<[f64; 3]> {
        let mut n = vec![[0.0; 3]; self.vertices.len()];
        for f in &self.faces {
            let fn_ = cross(self.edge(f, 0, 1), self.edge(f, 0, 2));
            for &i in f {
                let v = &mut n[i as usize];
                v[0] += fn_[0];
                v[1] += fn_[1];
                v[2] += fn_[2];
            }
        }
        n.into_iter()
            .map(|v| {
                let l = norm(v);
                if l > 0.0 {
                    [v[0] / l, v[1] / l, v[2] / l]
                } else {
                    v
                }
            })
            .collect()
    }

    /// One third of the area of the faces around each vertex (barycentric vertex area).
    pub fn vertex_areas(&self) -> Vec<f64> {
        let mut a = vec![0.0; self.vertices.len()];
        for f in &self.faces {
            let fa = 0.5 * norm(cross(self.edge(f, 0, 1), self.edge(f, 0, 2))) / 3.0;
            for &i in f {
                a[i as usize] += fa;
            }
        }
        a
    }

    /// The 1-ring neighbours of every vertex (sorted, without repeats).
    pub fn neighbours(&self) -> Vec<Vec<u32>> {
        let mut nb: Vec<Vec<u32>> = vec![Vec::with_capacity(6); self.vertices.len()];
        for f in &self.faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                nb[a as usize].push(b);
                nb[b as usize].push(a);
            }
        }
        for l in &mut nb {
            l.sort_unstable();
            l.dedup();
        }
        nb
    }
}

impl MassProperties {
    /// Principal axes of the solid, from the eigen-decomposition of the central second-moment
    /// matrix (the same axes as the inertia tensor's). Entries below 1e-13 of the trace are rounding
    /// noise of the mesh sums and are set to zero first, so a mesh whose inertia is exactly
    /// diagonal by symmetry (the geodesic sphere, an axis-aligned ellipsoid on it) keeps the
    /// coordinate axes instead of an arbitrary rotation inside a degenerate eigenspace.
    pub fn principal_frame(&self) -> PrincipalFrame {
        let s = self.second_moment;
        let tr = (s[0][0] + s[1][1] + s[2][2]).abs();
        let m = Matrix3::from_fn(|i, j| if s[i][j].abs() < 1e-13 * tr { 0.0 } else { 0.5 * (s[i][j] + s[j][i]) });
        let eig = m.symmetric_eigen();
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let mut axes = [[0.0; 3]; 3];
        let mut moments = [0.0; 3];
        for (row, &k) in idx.iter().enumerate() {
            let v: Vector3<f64> = eig.eigenvectors.column(k).into();
            axes[row] = [v[0], v[1], v[2]];
            moments[row] = tr - eig.eigenvalues[k];
        }
        PrincipalFrame { axes, moments }
    }
}

pub(crate) use numerics::vec3::{cross, dot, norm, sub};

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn geodesic_sphere_level_4_has_2562_vertices() {
        let m = geodesic_sphere(4);
        assert_eq!(m.vertices.len(), 2562);
        assert_eq!(m.faces.len(), 5120);
        assert_eq!(m.edge_count(), 7680);
        let euler = m.vertices.len() as i64 - m.edge_count() as i64 + m.faces.len() as i64;
        assert_eq!(euler, 2);
        for v in &m.vertices {
            assert!((norm(*v) - 1.0).abs() < 4.0 * f64::EPSILON);
        }
        for axis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            for sign in [1.0, -1.0] {
                let t = [axis[0] * sign, axis[1] * sign, axis[2] * sign];
                assert!(m.vertices.iter().any(|&v| norm(sub(v, t)) < 1e-15), "no vertex on axis {t:?}");
            }
        }
        // each level: V = 10 4^l + 2
        for l in 0..4 {
            assert_eq!(geodesic_sphere(l).vertices.len(), 10 * 4usize.pow(l) + 2);
        }
    }

    #[test]
    fn sphere_mesh_volume_and_area_match_independent_sums() {
        let m = geodesic_sphere(4);
        let mp = m.mass_properties().unwrap();
        // notes-shape T2: 4.179739 and 12.551354 (6-7 printed digits)
        assert_relative_eq!(mp.volume, 4.179739, max_relative = 2e-7);
        assert_relative_eq!(m.area(), 12.551354, max_relative = 2e-7);
        // independent: sum of face-area * plane-distance / 3 (pyramids from the centre)
        let alt: f64 = m
            .faces
            .iter()
            .map(|f| {
                let (a, b, c) = (m.vertices[f[0] as usize], m.vertices[f[1] as usize], m.vertices[f[2] as usize]);
                let n = cross(sub(b, a), sub(c, a));
                dot(n, a) / 6.0
            })
            .sum();
        assert_relative_eq!(mp.volume, alt, max_relative = 1e-13);
        for c in mp.centroid {
            assert!(c.abs() < 1e-15);
        }
    }

    fn unit_cube() -> TriMesh {
        let vertices = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let faces = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        TriMesh { vertices, faces }
    }

    #[test]
    fn unit_cube_mass_properties_are_exact() {
        let mp = unit_cube().mass_properties().unwrap();
        assert_relative_eq!(mp.volume, 1.0, epsilon = 1e-15);
        for i in 0..3 {
            assert_relative_eq!(mp.centroid[i], 0.5, epsilon = 1e-15);
            for j in 0..3 {
                let want = if i == j { 1.0 / 6.0 } else { 0.0 };
                assert_relative_eq!(mp.inertia[i][j], want, epsilon = 1e-15);
            }
        }
    }

    #[test]
    fn inside_out_mesh_is_refused() {
        let mut m = unit_cube();
        for f in &mut m.faces {
            f.swap(1, 2);
        }
        assert!(matches!(m.mass_properties(), Err(ShapeError::DegenerateMesh { .. })));
        let flat = TriMesh { vertices: vec![[0.0; 3]; 4], faces: vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]] };
        assert!(flat.mass_properties().is_err());
    }

    #[test]
    fn principal_frame_orders_long_to_short() {
        let m = geodesic_sphere(3).mapped(|v| [0.5 * v[0], 2.0 * v[1], v[2]]);
        let f = m.mass_properties().unwrap().principal_frame();
        assert_relative_eq!(f.axes[0][1].abs(), 1.0, epsilon = 1e-12);
        assert_relative_eq!(f.axes[1][2].abs(), 1.0, epsilon = 1e-12);
        assert_relative_eq!(f.axes[2][0].abs(), 1.0, epsilon = 1e-12);
        assert!(f.moments[0] < f.moments[1] && f.moments[1] < f.moments[2]);
    }
}
