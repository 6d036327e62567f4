//! Roundness in the curvature form (Zhao & Wang 2016): refined vertex normals, the per-vertex
//! curvature tensor fitted to chord normal curvatures, and the corner rule of Wadell (1932).

use super::CORNER_TOLERANCE;
use crate::mesh::{cross, dot, norm, sub, TriMesh};
use nalgebra::{Const, DimMin, SMatrix, SVector};

/// Per-vertex maximum principal curvature (1/length; positive where convex).
///
/// Two stages per vertex: (1) the normal is refined by a least-squares fit of the height
/// h = d x + e y + a x^2 + b xy + c y^2 of the 1-ring over the tangent plane of the area-weighted
/// normal (the linear terms tilt the normal); (2) the curvature tensor is fitted to the normal
/// curvatures kappa_ij = -2 n.(p_j - p_i)/|p_j - p_i|^2, which are exact chords on a sphere.
pub fn max_principal_curvatures(mesh: &TriMesh) -> Vec<f64> {
    let nb = Rings::new(mesh);
    let normals = refined_normals_with(mesh, &nb);
    mesh.vertices
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let ring = nb.ring(i).iter().map(|&j| sub(mesh.vertices[j as usize], p));
            let n = normals[i];
            // stage 2: curvature tensor from chord normal curvatures
            let (e1, e2) = tangent_frame(n);
            let mut m = [[0.0; 3]; 3];
            let mut rhs = [0.0; 3];
            for d in ring {
                let dd = dot(d, d);
                if dd <= 0.0 {
                    continue;
                }
                let kappa = -2.0 * dot(d, n) / dd;
                let (x, y) = (dot(d, e1), dot(d, e2));
                let tl = (x * x + y * y).sqrt();
                if tl <= 0.0 {
                    continue;
                }
                let (c, s) = (x / tl, y / tl);
                let row = [c * c, 2.0 * c * s, s * s];
                for a in 0..3 {
                    rhs[a] += row[a] * kappa;
                    for b in 0..3 {
                        m[a][b] += row[a] * row[b];
                    }
                }
            }
            match lu_solve(m, rhs) {
                Some([a, b, c]) => {
                    let mean = 0.5 * (a + c);
                    let dev = (0.25 * (a - c) * (a - c) + b * b).sqrt();
                    mean + dev
                }
                None => 0.0,
            }
        })
        .collect()
}

/// Outward unit vertex normals: the area-weighted normal tilted by the linear terms of a
/// least-squares quadric height fit h = d x + e y + a x^2 + b xy + c y^2 to the 1-ring (stage 1 of
/// [`max_principal_curvatures`]). On the 2562-vertex sphere it is radial to ~1e-6 rad.
pub fn refined_normals(mesh: &TriMesh) -> Vec<[f64; 3]> {
    refined_normals_with(mesh, &Rings::new(mesh))
}

/// The 1-ring neighbours of every vertex in one flat array (compressed rows), built once for the
/// normals and the curvatures.
struct Rings {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Rings {
    fn new(mesh: &TriMesh) -> Rings {
        // each directed edge of a closed mesh appears once per face; collect both directions
        let n = mesh.vertices.len();
        let mut count = vec![0u32; n + 1];
        for f in &mesh.faces {
            for &v in f {
                count[v as usize + 1] += 2;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[n] as usize];
        for f in &mesh.faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                items[fill[a as usize] as usize] = b;
                fill[a as usize] += 1;
                items[fill[b as usize] as usize] = a;
                fill[b as usize] += 1;
            }
        }
        // sort and remove repeats in place, row by row
        let mut start = Vec::with_capacity(n + 1);
        let mut out = 0usize;
        start.push(0);
        for i in 0..n {
            let (lo, hi) = (count[i] as usize, count[i + 1] as usize);
            items[lo..hi].sort_unstable();
            let mut last = u32::MAX;
            for k in lo..hi {
                let v = items[k];
                if v != last {
                    items[out] = v;
                    out += 1;
                    last = v;
                }
            }
            start.push(out as u32);
        }
        items.truncate(out);
        Rings { start, items }
    }

    fn ring(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

fn refined_normals_with(mesh: &TriMesh, nb: &Rings) -> Vec<[f64; 3]> {
    let normals = mesh.vertex_normals();
    mesh.vertices
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let mut n = normals[i];
            let (e1, e2) = tangent_frame(n);
            let mut m5 = [[0.0; 5]; 5];
            let mut r5 = [0.0; 5];
            for &j in nb.ring(i) {
                let d = sub(mesh.vertices[j as usize], p);
                let (x, y, h) = (dot(d, e1), dot(d, e2), dot(d, n));
                let row = [x, y, x * x, x * y, y * y];
                for a in 0..5 {
                    r5[a] += row[a] * h;
                    for b in 0..5 {
                        m5[a][b] += row[a] * row[b];
                    }
                }
            }
            if let Some(sol) = lu_solve(m5, r5) {
                let t = [
                    n[0] - sol[0] * e1[0] - sol[1] * e2[0],
                    n[1] - sol[0] * e1[1] - sol[1] * e2[1],
                    n[2] - sol[0] * e1[2] - sol[1] * e2[2],
                ];
                let l = norm(t);
                if l > 0.0 && l.is_finite() {
                    n = [t[0] / l, t[1] / l, t[2] / l];
                }
            }
            n
        })
        .collect()
}

fn tangent_frame(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let helper = if n[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let t = cross(n, helper);
    let l = norm(t);
    let e1 = [t[0] / l, t[1] / l, t[2] / l];
    (e1, cross(n, e1))
}

/// Solves the small dense system m x = r by nalgebra's LU decomposition with partial pivoting
/// (Golub & Van Loan 2013, algorithm 3.4.1); `None` when a pivot is at most 1e-12 of the largest
/// entry (too few neighbours, degenerate ring).
fn lu_solve<const N: usize>(m: [[f64; N]; N], r: [f64; N]) -> Option<[f64; N]>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let scale = m.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    let lu = SMatrix::<f64, N, N>::from_fn(|i, j| m[i][j]).lu();
    if lu.u().diagonal().iter().any(|p| p.abs() <= 1e-12 * scale) {
        return None;
    }
    lu.solve(&SVector::<f64, N>::from(r)).map(Into::into)
}

/// Roundness (curvature form of Wadell's, see the module docs) and the corner area fraction.
pub fn roundness(mesh: &TriMesh, inscribed_radius: f64) -> (f64, f64) {
    let kappa = max_principal_curvatures(mesh);
    let areas = mesh.vertex_areas();
    let threshold = 1.0 / ((1.0 - CORNER_TOLERANCE) * inscribed_radius);
    let (mut wr, mut wa, mut total) = (0.0, 0.0, 0.0);
    for (&k, &a) in kappa.iter().zip(&areas) {
        total += a;
        if k > threshold {
            wr += a / k;
            wa += a;
        }
    }
    if wa <= 0.0 {
        (1.0, 0.0)
    } else {
        ((wr / wa / inscribed_radius).min(1.0), wa / total)
    }
}
