//! The five shape descriptors of the dissertation (Eqs 5.1-5.4), carried to 3D.
//!
//! * **Flatness** S/I and **elongation** I/L (Eq 5.1a,b): L >= I >= S are the extents of the vertex
//!   set along the principal axes of the solid's inertia tensor (divergence-theorem integrals).
//! * **Sphericity** sqrt(R_insc/R_circ) (Eq 5.4, Riley 1941): R_circ is the minimum enclosing sphere
//!   of the vertices (Welzl 1991, randomised incremental, exact to rounding); R_insc is the
//!   largest inscribed sphere, the maximum over interior points of the distance to the surface,
//!   found by Nelder-Mead from the centroid with exact point-triangle distances (about 1e-6).
//!   For a convex mesh the maximum is global; for a star-shaped non-convex one it is the local
//!   maximum nearest the centroid.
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

use crate::error::{Result, ShapeError};
use crate::mesh::{cross, dot, norm, sub, TriMesh};
use crate::optimize::nelder_mead;
use parry3d_f64::math::Point;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::Serialize;

/// Regularity of a convex particle (where A - A_hull <= 10^-6 A).
pub const REGULARITY_CLAMP: f64 = 6.0;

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
    let extents = principal_extents(mesh, mp.centroid, &frame.axes);
    if extents[2].is_nan() || extents[2] <= 0.0 {
        return Err(ShapeError::DegenerateMesh { reason: "zero principal extent (flat mesh)", value: extents[2] });
    }
    let (_, r_circ) = minimum_enclosing_sphere(&mesh.vertices)?;
    let (_, r_insc) = largest_inscribed_sphere(mesh, mp.centroid)?;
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
    e.sort_by(|a, b| b.total_cmp(a));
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

/// Minimum enclosing sphere (centre, radius) of a point set, Welzl's algorithm in its iterative
/// move-to-front-free form with a fixed-seed shuffle (deterministic). Containment uses a relative
/// tolerance of 1e-12 so that co-spherical inputs (the geodesic sphere) terminate.
pub fn minimum_enclosing_sphere(points: &[[f64; 3]]) -> Result<([f64; 3], f64)> {
    if points.is_empty() {
        return Err(ShapeError::DegenerateMesh { reason: "no points", value: 0.0 });
    }
    let mut p: Vec<[f64; 3]> = points.to_vec();
    p.shuffle(&mut rand_pcg::Pcg64::seed_from_u64(0x5eed));
    let scale = p.iter().map(|q| norm(sub(*q, p[0]))).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let tol = 1e-12 * scale;
    let inside = |b: &([f64; 3], f64), q: [f64; 3]| norm(sub(q, b.0)) <= b.1 + tol;
    let mut b = (p[0], 0.0);
    for i in 1..p.len() {
        if inside(&b, p[i]) {
            continue;
        }
        b = (p[i], 0.0);
        for j in 0..i {
            if inside(&b, p[j]) {
                continue;
            }
            b = ball2(p[i], p[j]);
            for k in 0..j {
                if inside(&b, p[k]) {
                    continue;
                }
                b = ball3(p[i], p[j], p[k]);
                for l in 0..k {
                    if inside(&b, p[l]) {
                        continue;
                    }
                    b = ball4(p[i], p[j], p[k], p[l]);
                }
            }
        }
    }
    Ok(b)
}

fn ball2(a: [f64; 3], b: [f64; 3]) -> ([f64; 3], f64) {
    let c = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0];
    (c, norm(sub(a, c)))
}

fn ball3(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3]) -> ([f64; 3], f64) {
    let a = sub(p1, p0);
    let b = sub(p2, p0);
    let axb = cross(a, b);
    let d = 2.0 * dot(axb, axb);
    if d <= 1e-30 * dot(a, a).max(dot(b, b)).powi(2) {
        // collinear: the diametral ball of the farthest pair
        let cands = [ball2(p0, p1), ball2(p0, p2), ball2(p1, p2)];
        return cands.into_iter().max_by(|x, y| x.1.total_cmp(&y.1)).unwrap_or(ball2(p0, p1));
    }
    let t = sub(
        [dot(a, a) * b[0], dot(a, a) * b[1], dot(a, a) * b[2]],
        [dot(b, b) * a[0], dot(b, b) * a[1], dot(b, b) * a[2]],
    );
    let o = cross(t, axb);
    let c = [p0[0] + o[0] / d, p0[1] + o[1] / d, p0[2] + o[2] / d];
    (c, norm(sub(p0, c)))
}

fn ball4(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3], p3: [f64; 3]) -> ([f64; 3], f64) {
    let (a, b, c) = (sub(p1, p0), sub(p2, p0), sub(p3, p0));
    let det = dot(a, cross(b, c));
    let scale = norm(a).max(norm(b)).max(norm(c));
    if det.abs() <= 1e-14 * scale.powi(3) {
        // coplanar support: the largest of the three-point balls containing p3
        let cands = [ball3(p0, p1, p3), ball3(p0, p2, p3), ball3(p1, p2, p3), ball3(p0, p1, p2)];
        return cands.into_iter().max_by(|x, y| x.1.total_cmp(&y.1)).unwrap_or(ball2(p0, p3));
    }
    // solve 2 [a;b;c] x = [|a|^2, |b|^2, |c|^2] by Cramer's rule
    let (aa, bb, cc) = (dot(a, a), dot(b, b), dot(c, c));
    let bxc = cross(b, c);
    let cxa = cross(c, a);
    let axb = cross(a, b);
    let x = [
        (aa * bxc[0] + bb * cxa[0] + cc * axb[0]) / (2.0 * det),
        (aa * bxc[1] + bb * cxa[1] + cc * axb[1]) / (2.0 * det),
        (aa * bxc[2] + bb * cxa[2] + cc * axb[2]) / (2.0 * det),
    ];
    let centre = [p0[0] + x[0], p0[1] + x[1], p0[2] + x[2]];
    (centre, norm(x))
}

/// Largest inscribed sphere (centre, radius): maximises the distance to the surface over interior
/// points by Nelder-Mead from `start` (the centroid), with one restart; the radius is resolved to
/// about 1e-6 of itself. The distance is exact (point-triangle, Ericson 2005) with faces grouped
/// in clusters of 16 consecutive faces (the subdivision children of one level-2 face of the
/// geodesic sphere) and pruned by bounding spheres. The optimum is checked to be inside the mesh
/// by ray-crossing parity; if it is not, the centroid's distance is returned.
pub fn largest_inscribed_sphere(mesh: &TriMesh, start: [f64; 3]) -> Result<([f64; 3], f64)> {
    let dist = SurfaceDistance::new(mesh);
    let d0 = dist.distance(start);
    if (d0.is_nan() || d0 <= 0.0) || !inside(mesh, start) {
        return Err(ShapeError::DegenerateMesh { reason: "centroid is not inside the mesh", value: d0 });
    }
    let (mut best_x, mut best) = (start, d0);
    let mut h = 0.25 * d0;
    for budget in [200, 100] {
        let m = nelder_mead(|x| -dist.distance(*x), best_x, [h, -h, h], 1e-6 * d0, 1e-10 * d0, budget);
        let gain = -m.value - best;
        if gain > 0.0 {
            best = -m.value;
            best_x = m.x;
        }
        if gain <= 1e-9 * d0 {
            break;
        }
        h = 0.05 * best;
    }
    if best_x != start && !inside(mesh, best_x) {
        return Ok((start, d0));
    }
    Ok((best_x, best))
}

/// Point-in-mesh test by the parity of ray crossings (Moeller-Trumbore) along a fixed direction
/// with irrational components, so that hits on edges have measure zero.
pub fn inside(mesh: &TriMesh, x: [f64; 3]) -> bool {
    let dir = [0.573_462_981_3, 0.613_281_742_9, 0.543_218_919_7];
    let mut crossings = 0usize;
    for f in &mesh.faces {
        let (a, b, c) = (mesh.vertices[f[0] as usize], mesh.vertices[f[1] as usize], mesh.vertices[f[2] as usize]);
        let e1 = sub(b, a);
        let e2 = sub(c, a);
        let pv = cross(dir, e2);
        let det = dot(e1, pv);
        if det.abs() < 1e-300 {
            continue;
        }
        let inv = 1.0 / det;
        let tv = sub(x, a);
        let u = dot(tv, pv) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let qv = cross(tv, e1);
        let v = dot(dir, qv) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        if dot(e2, qv) * inv > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// Exact unsigned distance from a point to a triangle mesh, with bounding-sphere pruning.
struct SurfaceDistance {
    tris: Vec<[[f64; 3]; 3]>,
    spheres: Vec<([f64; 3], f64)>,
    clusters: Vec<([f64; 3], f64)>,
}

const CLUSTER: usize = 16;

impl SurfaceDistance {
    fn new(mesh: &TriMesh) -> Self {
        let tris: Vec<[[f64; 3]; 3]> = mesh.faces.iter().map(|f| f.map(|i| mesh.vertices[i as usize])).collect();
        let bound = |pts: &mut dyn Iterator<Item = [f64; 3]>| {
            let pts: Vec<[f64; 3]> = pts.collect();
            let n = pts.len() as f64;
            let c = pts.iter().fold([0.0; 3], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n]);
            let r = pts.iter().map(|p| norm(sub(*p, c))).fold(0.0, f64::max);
            (c, r)
        };
        let spheres = tris.iter().map(|t| bound(&mut t.iter().copied())).collect();
        let clusters = tris.chunks(CLUSTER).map(|ch| bound(&mut ch.iter().flat_map(|t| t.iter().copied()))).collect();
        SurfaceDistance { tris, spheres, clusters }
    }

    fn distance(&self, p: [f64; 3]) -> f64 {
        // upper bound: every point of a cluster is within r of its centre
        let mut best2 = f64::INFINITY;
        let mut lbs = [0.0f64; 1024];
        let use_buf = self.clusters.len() <= lbs.len();
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            let dc = norm(sub(p, *c));
            best2 = best2.min((dc + r) * (dc + r));
            if use_buf {
                lbs[k] = (dc - r).max(0.0);
            }
        }
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            let lb = if use_buf { lbs[k] } else { (norm(sub(p, *c)) - r).max(0.0) };
            if lb * lb >= best2 {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(self.tris.len());
            for f in lo..hi {
                let (c, r) = self.spheres[f];
                let dc = norm(sub(p, c)) - r;
                if dc > 0.0 && dc * dc >= best2 {
                    continue;
                }
                let q = closest_point_on_triangle(p, &self.tris[f]);
                let d = sub(p, q);
                best2 = best2.min(dot(d, d));
            }
        }
        best2.sqrt()
    }
}

/// Closest point of triangle `t` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest_point_on_triangle(p: [f64; 3], t: &[[f64; 3]; 3]) -> [f64; 3] {
    let (a, b, c) = (t[0], t[1], t[2]);
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]];
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [b[0] + w * (c[0] - b[0]), b[1] + w * (c[1] - b[1]), b[2] + w * (c[2] - b[2])];
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    [a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w]
}

/// Per-vertex maximum principal curvature (1/length; positive where convex).
///
/// Two stages per vertex: (1) the normal is refined by a least-squares fit of the height
/// h = d x + e y + a x^2 + b xy + c y^2 of the 1-ring over the tangent plane of the area-weighted
/// normal (the linear terms tilt the normal); (2) the curvature tensor is fitted to the normal
/// curvatures kappa_ij = -2 n.(p_j - p_i)/|p_j - p_i|^2, which are exact chords on a sphere.
pub fn max_principal_curvatures(mesh: &TriMesh) -> Vec<f64> {
    let normals = refined_normals(mesh);
    let nb = mesh.neighbours();
    mesh.vertices
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let ring: Vec<[f64; 3]> = nb[i].iter().map(|&j| sub(mesh.vertices[j as usize], p)).collect();
            let n = normals[i];
            // stage 2: curvature tensor from chord normal curvatures
            let (e1, e2) = tangent_frame(n);
            let mut m = [[0.0; 3]; 3];
            let mut rhs = [0.0; 3];
            for d in &ring {
                let dd = dot(*d, *d);
                if dd <= 0.0 {
                    continue;
                }
                let kappa = -2.0 * dot(*d, n) / dd;
                let (x, y) = (dot(*d, e1), dot(*d, e2));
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
            match solve_n(m, rhs) {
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
    let normals = mesh.vertex_normals();
    let nb = mesh.neighbours();
    mesh.vertices
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let mut n = normals[i];
            let (e1, e2) = tangent_frame(n);
            let mut m5 = [[0.0; 5]; 5];
            let mut r5 = [0.0; 5];
            for &j in &nb[i] {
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
            if let Some(sol) = solve_n(m5, r5) {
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

/// Solves the small dense system m x = r by Gaussian elimination with partial pivoting; `None`
/// when a pivot is below 1e-12 of the largest entry (too few neighbours, degenerate ring).
fn solve_n<const N: usize>(mut m: [[f64; N]; N], mut r: [f64; N]) -> Option<[f64; N]> {
    let scale = m.iter().flatten().fold(0.0f64, |a, b| a.max(b.abs()));
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    for col in 0..N {
        let piv = (col..N).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[piv][col].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(col, piv);
        r.swap(col, piv);
        for row in (col + 1)..N {
            let f = m[row][col] / m[col][col];
            for k in col..N {
                m[row][k] -= f * m[col][k];
            }
            r[row] -= f * r[col];
        }
    }
    let mut x = [0.0; N];
    for row in (0..N).rev() {
        let mut s = r[row];
        for k in (row + 1)..N {
            s -= m[row][k] * x[k];
        }
        x[row] = s / m[row][row];
    }
    Some(x)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::geodesic_sphere;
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
