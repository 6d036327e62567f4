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

use crate::error::{Result, ShapeError};
use crate::mesh::{cross, dot, norm, sub, TriMesh};
use nalgebra::{Const, DimMin, SMatrix, SVector};
use numerics::nelder_mead::{nelder_mead, NelderMead};
use numerics::simplex::{maximise, Simplex};
use parry3d_f64::math::Point;
use rand::seq::SliceRandom;
use rand::SeedableRng;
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

/// Largest inscribed sphere (centre, radius): the local maximum, nearest the centroid `start`, of
/// the distance to the surface over interior points, by sequential linear programming
/// ([`largest_inscribed_sphere_slp`]). The distance is exact (point-triangle, Ericson 2005) with
/// faces grouped in clusters of 16 consecutive faces (the subdivision children of one level-2
/// face of the geodesic sphere) and pruned by bounding spheres. The optimum is checked to be
/// inside the mesh by ray-crossing parity; if it is not, the centroid's distance is returned.
pub fn largest_inscribed_sphere(mesh: &TriMesh, start: [f64; 3]) -> Result<([f64; 3], f64)> {
    largest_inscribed_sphere_slp(mesh, start).map(|(x, r, _)| (x, r))
}

/// Sequential linear programming for the largest inscribed sphere (the Chebyshev centre of the
/// faces nearest the current point, iterated). At the point x every face f whose distance can be
/// the smallest within the trust box |delta|_inf <= T has the model d_f + g_f . delta, which is a
/// lower bound of its true distance (the distance to a convex set is convex) and exact for a face
/// touched in its interior; the small LP max t s.t. t <= every model, |delta|_inf <= T is solved
/// by `chebyshev_step` with constraint generation (the 8 nearest faces, then the 8 most violated
/// ones per round), and x + delta is accepted: its exact distance is at least t, so every step is an
/// improvement. T doubles when the step reaches the box and shrinks to twice the step otherwise;
/// the iteration stops when the LP predicts a gain below 1e-10 of the radius (no ascent direction
/// of the model is left: a local maximum, certified for the linearised faces). Returns (centre,
/// radius, iterations). Compared with a 6000-evaluation Nelder-Mead reference over 200 particles
/// in docs/PERFORMANCE.md.
pub fn largest_inscribed_sphere_slp(mesh: &TriMesh, start: [f64; 3]) -> Result<([f64; 3], f64, usize)> {
    SurfaceDistance::new(mesh).inscribed_slp(start)
}

impl SurfaceDistance {
    /// [`largest_inscribed_sphere_slp`] on a prepared surface.
    fn inscribed_slp(&self, start: [f64; 3]) -> Result<([f64; 3], f64, usize)> {
        let dist = self;
        let d0 = dist.distance(start);
        if (d0.is_nan() || d0 <= 0.0) || !dist.inside(start) {
            return Err(ShapeError::DegenerateMesh { reason: "centroid is not inside the mesh", value: d0 });
        }
        let (mut x, mut d) = (start, d0);
        let mut trust = 0.02 * d0;
        let mut iterations = 0;
        let mut models = Vec::new();
        let mut work = Vec::new();
        while iterations < MAX_SLP_ITERATIONS {
            iterations += 1;
            dist.face_models(x, d + 2.0 * 3f64.sqrt() * trust, &mut models);
            if models.is_empty() {
                break;
            }
            let first = models.len().min(8);
            if models.len() > first {
                models.select_nth_unstable_by(first, |a, b| a.d.total_cmp(&b.d));
            }
            work.clear();
            work.extend_from_slice(&models[..first]);
            let mut step = None;
            for _ in 0..models.len() {
                let Some((delta, t)) = chebyshev_step(&work, trust) else { break };
                let before = work.len();
                let mut violated: Vec<(f64, usize)> = models
                    .iter()
                    .enumerate()
                    .filter_map(|(i, f)| {
                        let v = t - (f.d + dot(f.g, delta));
                        (v > 1e-10 * d0).then_some((v, i))
                    })
                    .collect();
                if violated.is_empty() {
                    step = Some((delta, t));
                    break;
                }
                violated.sort_by(|a, b| b.0.total_cmp(&a.0));
                work.extend(violated.iter().take(8).map(|&(_, i)| models[i]));
                if work.len() == before || work.len() > MAX_LP_ROWS {
                    break;
                }
            }
            let Some((delta, t)) = step else { break };
            if t - d <= 1e-10 * d0 {
                break;
            }
            let y = [x[0] + delta[0], x[1] + delta[1], x[2] + delta[2]];
            let dy = dist.distance(y);
            if dy.is_nan() || dy <= d {
                // rounding: the model promised more than the exact distance gives
                trust *= 0.25;
                if trust < 1e-12 * d0 {
                    break;
                }
                continue;
            }
            let size = delta.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            trust =
                if size >= 0.999 * trust { (2.0 * trust).min(TRUST_CAP * d0) } else { (2.0 * size).max(1e-12 * d0) };
            x = y;
            d = dy;
        }
        if x != start && !dist.inside(x) {
            return Ok((start, d0, iterations));
        }
        Ok((x, d, iterations))
    }
}

/// Largest inscribed sphere (centre, radius) of a mesh, searched from the centroid `start` and
/// from the best screened points along the principal axes `axes` (rows, as
/// [`crate::mesh::PrincipalFrame::axes`]) with extents `extents`: the exact distance to the
/// surface is evaluated at `start` and at start +- f e_k a_k (f = 0.15, 0.3; 13 points), and
/// [`largest_inscribed_sphere_slp`] runs from `start` and from the `runs - 1` screened points of
/// largest distance (inside the mesh); the best local maximum is kept. A star-shaped,
/// non-convex particle has several local maxima: over 200 particles of the default spectrum the
/// maximum nearest the centroid is below the largest found by 7 full starts in 45 % of the
/// particles (by up to 31 %); with `runs = 2` (the default of [`descriptors`]) see the figures
/// in docs/PERFORMANCE.md.
pub fn largest_inscribed_sphere_screened(
    mesh: &TriMesh,
    start: [f64; 3],
    axes: &[[f64; 3]; 3],
    extents: [f64; 3],
    runs: usize,
) -> Result<([f64; 3], f64)> {
    let dist = SurfaceDistance::new(mesh);
    let (mut best_x, mut best, _) = dist.inscribed_slp(start)?;
    if runs <= 1 {
        return Ok((best_x, best));
    }
    let mut screened: Vec<(f64, [f64; 3])> = Vec::with_capacity(12);
    for (k, ax) in axes.iter().enumerate() {
        for f in [-0.3, -0.15, 0.15, 0.3] {
            let h = f * extents[k];
            let x = [start[0] + h * ax[0], start[1] + h * ax[1], start[2] + h * ax[2]];
            screened.push((dist.distance(x), x));
        }
    }
    screened.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut done = 1;
    for &(_, x) in &screened {
        if done >= runs {
            break;
        }
        if !dist.inside(x) {
            continue;
        }
        done += 1;
        if let Ok((y, r, _)) = dist.inscribed_slp(x) {
            if r > best {
                (best_x, best) = (y, r);
            }
        }
    }
    Ok((best_x, best))
}

/// The previous method, kept as the reference of the accuracy comparison: Nelder-Mead on the
/// exact distance from `start` with steps 0.25 R, then one restart with steps 0.05 R, with the
/// evaluation budgets `budget` (the accuracy/time knob: [200, 100] was the old default). The
/// simplex often stops on the budget, not on its tolerance 1e-6 R (the objective is a minimum of
/// distances, non-smooth at the optimum), so its result depends on the budget.
pub fn largest_inscribed_sphere_nelder_mead(
    mesh: &TriMesh,
    start: [f64; 3],
    budget: [usize; 2],
) -> Result<([f64; 3], f64)> {
    let dist = SurfaceDistance::new(mesh);
    let d0 = dist.distance(start);
    if (d0.is_nan() || d0 <= 0.0) || !inside(mesh, start) {
        return Err(ShapeError::DegenerateMesh { reason: "centroid is not inside the mesh", value: d0 });
    }
    let (mut best_x, mut best) = (start, d0);
    let mut h = 0.25 * d0;
    let local = std::cell::RefCell::new(LocalDistance::new(&dist, start, LOCAL_BALL * d0, LOCAL_BALL * d0));
    for budget in budget {
        let f = |x: &[f64; 3]| -local.borrow_mut().distance(&dist, *x);
        let settings = NelderMead { x_tol: 1e-6 * d0, f_tol: Some(1e-10 * d0), ..NelderMead::new([h, -h, h], budget) };
        let m = nelder_mead(f, best_x, &settings);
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

/// Largest trust box of [`largest_inscribed_sphere_slp`], relative to the start distance (larger
/// boxes take longer steps but linearise many more faces).
const TRUST_CAP: f64 = 0.1;

/// Iteration limit of [`largest_inscribed_sphere_slp`] (the median run takes about 9).
const MAX_SLP_ITERATIONS: usize = 60;

/// Largest LP of one step of [`largest_inscribed_sphere_slp`]; a step whose constraint generation
/// would exceed it ends the iteration (at the last accepted point).
const MAX_LP_ROWS: usize = 96;

/// The linear model of one face's distance at the current point: d_f + g_f . delta, with
/// g_f = (x - q_f)/|x - q_f| the unit direction from the face's closest point. The distance to a
/// convex set is convex, so the model never exceeds the true distance (a certified lower bound).
#[derive(Clone, Copy, Debug)]
struct FaceModel {
    d: f64,
    g: [f64; 3],
}

/// Maximises t subject to t <= d_f + g_f . delta for every model and |delta_i| <= trust: the
/// Chebyshev centre of the linearised faces in a box, by the dense simplex method
/// ([`numerics::simplex`]: the tableau of Dantzig 1963 with Bland's rule against cycling, ratios
/// within 1e-15 counted as ties). Variables are shifted to be non-negative: delta = u - trust,
/// t = s + t0 with t0 chosen so that u = s = 0 is feasible.
/// Returns (delta, t); `None` if the pivot limit is reached (never seen; the caller stops).
fn chebyshev_step(models: &[FaceModel], trust: f64) -> Option<([f64; 3], f64)> {
    let m = models.len();
    let rows = m + 3;
    let t0 = models.iter().map(|f| f.d - trust * (f.g[0] + f.g[1] + f.g[2])).fold(f64::INFINITY, f64::min);
    // columns u1 u2 u3 s
    let mut a = Vec::with_capacity(4 * rows);
    let mut b = Vec::with_capacity(rows);
    for f in models {
        a.extend_from_slice(&[-f.g[0], -f.g[1], -f.g[2], 1.0]);
        b.push(f.d - t0 - trust * (f.g[0] + f.g[1] + f.g[2]));
    }
    for i in 0..3 {
        let mut row = [0.0; 4];
        row[i] = 1.0;
        a.extend_from_slice(&row);
        b.push(2.0 * trust);
    }
    let settings = Simplex { pivot_tol: 1e-12, tie_tol: 1e-15, max_pivots: Some(50 * rows) };
    let z = maximise(&a, &b, &[0.0, 0.0, 0.0, 1.0], &settings).ok()?;
    Some(([z[0] - trust, z[1] - trust, z[2] - trust], z[3] + t0))
}

/// Point-in-mesh test by the parity of ray crossings (Moeller-Trumbore) along a fixed direction
/// with irrational components, so that hits on edges have measure zero.
pub fn inside(mesh: &TriMesh, x: [f64; 3]) -> bool {
    let crossings = mesh.faces.iter().filter(|f| ray_crosses(x, &f.map(|i| mesh.vertices[i as usize]))).count();
    crossings % 2 == 1
}

/// The fixed ray direction of [`inside`] (irrational components, unit length to 1e-10).
const RAY: [f64; 3] = [0.573_462_981_3, 0.613_281_742_9, 0.543_218_919_7];

/// Whether the ray x + t RAY, t > 0, crosses the triangle (Moeller-Trumbore).
fn ray_crosses(x: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let (a, b, c) = (t[0], t[1], t[2]);
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let pv = cross(RAY, e2);
    let det = dot(e1, pv);
    if det.abs() < 1e-300 {
        return false;
    }
    let inv = 1.0 / det;
    let tv = sub(x, a);
    let u = dot(tv, pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let qv = cross(tv, e1);
    let v = dot(RAY, qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    dot(e2, qv) * inv > 0.0
}

/// Largest radius (relative to the start distance) of the ball over which [`LocalDistance`] keeps
/// its candidate faces.
const LOCAL_BALL: f64 = 0.3;

/// The exact distance restricted to the faces that can be nearest anywhere in a ball B(x0, rho): for x in the ball,
/// d(x) <= d(x0) + rho, and a face whose bounding-sphere lower bound at x0 exceeds d(x0) + 2 rho is farther than that
/// from every x in the ball, so leaving it out changes no distance (the result is the same number as
/// [`SurfaceDistance::distance`]). A query outside the ball rebuilds the set around the query point with twice the miss
/// distance as radius; when the last queries all fell in the inner quarter of the ball (a converging simplex), the ball
/// shrinks to twice their spread, so the late evaluations of a minimiser scan a few dozen faces instead of thousands.
struct LocalDistance {
    centre: [f64; 3],
    rho: f64,
    rho_max: f64,
    candidates: Vec<u32>,
    /// Queries in the current window, its first query and the largest distance from it.
    hits: usize,
    anchor: [f64; 3],
    spread: f64,
}

impl LocalDistance {
    fn new(dist: &SurfaceDistance, centre: [f64; 3], rho: f64, rho_max: f64) -> Self {
        let mut l =
            LocalDistance { centre, rho, rho_max, candidates: Vec::new(), hits: 0, anchor: centre, spread: 0.0 };
        l.rebuild(dist, centre, rho);
        l
    }

    fn rebuild(&mut self, dist: &SurfaceDistance, centre: [f64; 3], rho: f64) {
        let d0 = dist.distance(centre);
        let reach = d0 + 2.0 * rho;
        self.candidates.clear();
        for (k, (c, r)) in dist.clusters.iter().enumerate() {
            if norm(sub(centre, *c)) - r > reach {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(dist.tris.len());
            for f in lo..hi {
                let (c, r) = dist.spheres[f];
                if norm(sub(centre, c)) - r <= reach {
                    self.candidates.push(f as u32);
                }
            }
        }
        self.centre = centre;
        self.rho = rho;
        self.hits = 0;
        self.spread = 0.0;
    }

    fn distance(&mut self, dist: &SurfaceDistance, p: [f64; 3]) -> f64 {
        let m = norm(sub(p, self.centre));
        if m > self.rho {
            self.rebuild(dist, p, (2.0 * m).min(self.rho_max));
        } else {
            // a window of queries around its first one: shrink the ball once 16 of them stayed close
            if self.hits == 0 {
                self.anchor = p;
            }
            self.hits += 1;
            self.spread = self.spread.max(norm(sub(p, self.anchor)));
            if self.hits >= 16 {
                if self.spread < 0.25 * self.rho {
                    let (c, rho) = (self.anchor, (2.0 * self.spread).max(1e-9 * self.rho_max));
                    self.rebuild(dist, c, rho);
                } else {
                    self.hits = 0;
                    self.spread = 0.0;
                }
            }
        }
        let mut best2 = f64::INFINITY;
        for &f in &self.candidates {
            let (c, r) = dist.spheres[f as usize];
            let dc = norm(sub(p, c)) - r;
            if dc > 0.0 && dc * dc >= best2 {
                continue;
            }
            let q = closest_point_on_triangle(p, &dist.tris[f as usize]);
            let d = sub(p, q);
            best2 = best2.min(dot(d, d));
        }
        best2.sqrt()
    }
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
        // bounding sphere about the mean of the points
        let bound = |pts: &[[f64; 3]]| {
            let n = pts.len() as f64;
            let c = pts.iter().fold([0.0; 3], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n]);
            let r2 = pts.iter().map(|p| dot(sub(*p, c), sub(*p, c))).fold(0.0, f64::max);
            (c, r2.sqrt())
        };
        let spheres = tris.iter().map(|t| bound(t)).collect();
        let clusters = tris.chunks(CLUSTER).map(|ch| bound(ch.as_flattened())).collect();
        SurfaceDistance { tris, spheres, clusters }
    }

    /// The linear models (see [`FaceModel`]) of every face whose exact distance from `p` is at
    /// most `reach`.
    fn face_models(&self, p: [f64; 3], reach: f64, out: &mut Vec<FaceModel>) {
        out.clear();
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            if norm(sub(p, *c)) - r > reach {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(self.tris.len());
            for f in lo..hi {
                let (c, r) = self.spheres[f];
                if norm(sub(p, c)) - r > reach {
                    continue;
                }
                let q = closest_point_on_triangle(p, &self.tris[f]);
                let v = sub(p, q);
                let d = norm(v);
                if d <= reach && d > 0.0 {
                    out.push(FaceModel { d, g: [v[0] / d, v[1] / d, v[2] / d] });
                }
            }
        }
    }

    /// [`inside`] with the clusters' bounding spheres pruning the faces the ray cannot cross.
    fn inside(&self, x: [f64; 3]) -> bool {
        let mut crossings = 0usize;
        for (k, (c, r)) in self.clusters.iter().enumerate() {
            let w = sub(*c, x);
            let t = dot(w, RAY);
            let d2 = if t >= 0.0 { dot(w, w) - t * t } else { dot(w, w) };
            if d2 > r * r {
                continue;
            }
            let lo = k * CLUSTER;
            let hi = (lo + CLUSTER).min(self.tris.len());
            crossings += self.tris[lo..hi].iter().filter(|t| ray_crosses(x, t)).count();
        }
        crossings % 2 == 1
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
