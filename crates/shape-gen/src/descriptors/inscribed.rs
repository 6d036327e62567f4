//! The largest inscribed sphere, R_insc of the sphericity: sequential linear programming on the exact
//! distance to the surface (the Chebyshev centre of the linearised nearest faces, by
//! `numerics::simplex`), its screened two-start form, and the Nelder-Mead reference.

use super::distance::{inside, LocalDistance, SurfaceDistance, LOCAL_BALL};
use crate::error::{Result, ShapeError};
use crate::mesh::{dot, TriMesh};
use numerics::nelder_mead::{nelder_mead, NelderMead};
use numerics::simplex::{maximise, Simplex};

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
/// particles (by up to 31 %); with `runs = 2` (the default of [`descriptors`](super::descriptors)) see the figures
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
pub(super) struct FaceModel {
    pub(super) d: f64,
    pub(super) g: [f64; 3],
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
