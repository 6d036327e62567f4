//! Filling the cells: one star-shaped particle per cell, as large as the cell allows, randomly
//! oriented, scaled to a target solid fraction.
//!
//! A cell is the intersection of half-spaces `n_j . x <= h_j`. A particle is a set of vertices
//! `q_i` relative to its centre, placed at `p_i = c + s R q_i`. Vertex `i` stays inside face `j`
//! for every scale when `n_j . R q_i <= 0`, and otherwise for `s <= (h_j - n_j . c) / (n_j . R q_i)`,
//! so the largest admissible scale is (notes-shape section 2, exact geometry)
//!
//! `s_max = min over i, j with n_j . R q_i > 0 of (h_j - n_j . c) / (n_j . R q_i)`.
//!
//! The cell is convex and the particle's surface lies in the convex hull of its vertices for a
//! triangulated mesh, so vertex containment is containment of the whole particle. The scale used
//! is `s = min(s_max, s_target)` with `s_target = (phi V_cell / V_unit)^(1/3)` (each particle gets
//! the same solid fraction `phi` of its cell where that fits; the dissertation section 6.3.2). So
//! the achieved solid fraction is at most the target, and below it where cells are too slender
//! (Packing2D's note: "the obtained solid fraction is systematically smaller than the prescribed
//! value").
//!
//! **Placement.** With `optimise_evaluations = 0` the centre `c` is the cell centroid and the
//! orientation the best of `orientation_trials` random ones (the dissertation's rule). Otherwise
//! the placement is optimised (notes-shape section 2 suggests Nelder-Mead over the 6 degrees of
//! freedom): for a fixed rotation the best centre and scale are an exact linear program, because
//! vertex i stays in face j for all i if and only if `n_j . c + s sigma_j <= h_j` with the support
//! value `sigma_j = max_i n_j . R q_i` ([`best_centre`]: max s over (c, s), 7 variables and one
//! row per face, solved by `numerics::simplex`); the rotation (a rotation vector applied after the
//! best random one) is then optimised by Nelder-Mead on that LP optimum ([`optimise_placement`]).
//! Containment stays exact (the same vertex test; tested to 1e-12).

use crate::{Cell, VoronoiError};
use numerics::nelder_mead::{nelder_mead, NelderMead};
use numerics::simplex::{maximise, Simplex};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// A 3x3 rotation matrix, row-major.
pub type Rotation = [[f64; 3]; 3];

/// A uniformly random rotation (Shoemake 1992, "Uniform random rotations", Graphics Gems III):
/// a unit quaternion from three uniform numbers.
pub fn random_rotation(rng: &mut impl Rng) -> Rotation {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (w, x, y, z) = (a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos());
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// `R q`.
pub fn rotate(r: &Rotation, q: [f64; 3]) -> [f64; 3] {
    [
        r[0][0] * q[0] + r[0][1] * q[1] + r[0][2] * q[2],
        r[1][0] * q[0] + r[1][1] * q[1] + r[1][2] * q[2],
        r[2][0] * q[0] + r[2][1] * q[1] + r[2][2] * q[2],
    ]
}

/// The largest scale `s_max` at which `c + s R q_i` lies in the cell for every vertex
/// (the formula in the module docs). `f64::INFINITY` if no vertex points towards any face
/// (impossible for a bounded cell and a particle around its centre).
pub fn max_scale(cell: &Cell, center: [f64; 3], rotation: &Rotation, vertices: &[[f64; 3]]) -> f64 {
    let slack: Vec<f64> = cell.faces.iter().map(|f| f.offset - crate::clip::dot(f.normal, center)).collect();
    // Rotate the face normals instead of the vertices: n . R q = (R^T n) . q.
    let rn: Vec<[f64; 3]> = cell
        .faces
        .iter()
        .map(|f| {
            let n = f.normal;
            [
                rotation[0][0] * n[0] + rotation[1][0] * n[1] + rotation[2][0] * n[2],
                rotation[0][1] * n[0] + rotation[1][1] * n[1] + rotation[2][1] * n[2],
                rotation[0][2] * n[0] + rotation[1][2] * n[1] + rotation[2][2] * n[2],
            ]
        })
        .collect();
    let mut s = f64::INFINITY;
    for q in vertices {
        for (n, h) in rn.iter().zip(&slack) {
            let a = n[0] * q[0] + n[1] * q[1] + n[2] * q[2];
            if a > 0.0 {
                s = s.min(h.max(0.0) / a);
            }
        }
    }
    s
}

/// How far the placed particle's worst vertex lies outside its cell (negative or 0 inside).
pub fn containment_violation(cell: &Cell, placement: &Placement, vertices: &[[f64; 3]]) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for q in vertices {
        let r = rotate(&placement.rotation, *q);
        let p = [
            placement.center[0] + placement.scale * r[0],
            placement.center[1] + placement.scale * r[1],
            placement.center[2] + placement.scale * r[2],
        ];
        for f in &cell.faces {
            worst = worst.max(crate::clip::dot(f.normal, p) - f.offset);
        }
    }
    worst
}

/// Knobs of [`fill_cells`].
#[derive(Clone, Copy, Debug)]
pub struct FillParams {
    /// Target solid fraction of every cell, in (0, 1].
    pub target_solid_fraction: f64,
    /// Seed of the orientation generator.
    pub seed: u64,
    /// Random orientations tried per cell; the one with the largest `s_max` is kept (1: plain
    /// random orientation, as the dissertation).
    pub orientation_trials: usize,
    /// Objective evaluations of the placement optimisation (centre by LP, rotation by
    /// Nelder-Mead; module docs); 0 keeps the centroid and the random orientation.
    pub optimise_evaluations: usize,
}

impl Default for FillParams {
    fn default() -> Self {
        Self { target_solid_fraction: 0.6, seed: 0, orientation_trials: 1, optimise_evaluations: 0 }
    }
}

/// One particle in its cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The seed (cell) index.
    pub cell: usize,
    /// The particle centre (the cell centroid, or the optimised centre).
    pub center: [f64; 3],
    /// The orientation.
    pub rotation: Rotation,
    /// The scale used: `min(max_scale, target_scale)`.
    pub scale: f64,
    /// The largest scale that fits.
    pub max_scale: f64,
    /// The scale of the target solid fraction.
    pub target_scale: f64,
    /// Particle volume / cell volume.
    pub solid_fraction: f64,
}

/// The filled tessellation.
#[derive(Clone, Debug)]
pub struct FillReport {
    /// One placement per non-empty cell, in cell order.
    pub placements: Vec<Placement>,
    /// Total particle volume / total volume of the filled cells.
    pub solid_fraction: f64,
    /// Cells where the particle could not reach the target fraction (capped at `max_scale`).
    pub capped: usize,
}

/// Checks a star-shaped particle: finite vertices around the centre and a positive volume.
pub fn check_particle(vertices: &[[f64; 3]], unit_volume: f64) -> Result<(), VoronoiError> {
    if vertices.is_empty() {
        return Err(VoronoiError::InvalidParticle { index: 0, position: [0.0; 3], reason: "no vertices" });
    }
    for (index, &position) in vertices.iter().enumerate() {
        if position.iter().any(|c| !c.is_finite()) {
            return Err(VoronoiError::InvalidParticle { index, position, reason: "non-finite coordinate" });
        }
    }
    if !(unit_volume.is_finite() && unit_volume > 0.0) {
        return Err(VoronoiError::InvalidParameter {
            name: "unit_volume",
            value: unit_volume,
            reason: "the particle volume at scale 1 must be finite and positive",
        });
    }
    Ok(())
}

/// Places one particle (vertices relative to its centre, volume `unit_volume` at scale 1) in
/// every non-empty cell: centre at the cell centroid, random orientation (seeded), scale
/// `min(s_max, s_target)` (module docs).
pub fn fill_cells(
    cells: &[Cell],
    vertices: &[[f64; 3]],
    unit_volume: f64,
    params: &FillParams,
) -> Result<FillReport, VoronoiError> {
    check_particle(vertices, unit_volume)?;
    let phi = params.target_solid_fraction;
    if !(phi.is_finite() && phi > 0.0 && phi <= 1.0) {
        return Err(VoronoiError::InvalidParameter {
            name: "target_solid_fraction",
            value: phi,
            reason: "must lie in (0, 1]",
        });
    }
    let mut rng = Pcg64::seed_from_u64(params.seed);
    let mut placements = Vec::with_capacity(cells.len());
    let (mut solid, mut total, mut capped) = (0.0, 0.0, 0);
    for cell in cells {
        let Some(p) = fill_cell(
            cell,
            vertices,
            unit_volume,
            phi,
            params.orientation_trials,
            params.optimise_evaluations,
            &mut rng,
        ) else {
            continue;
        };
        capped += (p.max_scale < p.target_scale) as usize;
        solid += p.solid_fraction * cell.volume;
        total += cell.volume;
        placements.push(p);
    }
    Ok(FillReport { placements, solid_fraction: if total > 0.0 { solid / total } else { 0.0 }, capped })
}

/// Places one particle in one cell (the step of [`fill_cells`], for a population of different
/// particles): the best of `orientation_trials` random orientations at the centroid, then, when
/// `optimise_evaluations > 0`, [`optimise_placement`] from there; scale `min(s_max, s_target)`
/// for the solid fraction `phi`. `None` for an empty cell. The particle is not checked here
/// (see [`check_particle`]); its vertices must surround the origin (a star-shaped particle
/// around its centre).
pub fn fill_cell(
    cell: &Cell,
    vertices: &[[f64; 3]],
    unit_volume: f64,
    phi: f64,
    orientation_trials: usize,
    optimise_evaluations: usize,
    rng: &mut impl Rng,
) -> Option<Placement> {
    if cell.is_empty() || cell.volume <= 0.0 {
        return None;
    }
    let mut best: Option<(Rotation, f64)> = None;
    for _ in 0..orientation_trials.max(1) {
        let r = random_rotation(rng);
        let s = max_scale(cell, cell.centroid, &r, vertices);
        if best.is_none_or(|(_, b)| s > b) {
            best = Some((r, s));
        }
    }
    let (mut rotation, mut s_max) = best?;
    let mut center = cell.centroid;
    if optimise_evaluations > 0 {
        if let Some((c, r, s)) = optimise_placement(cell, vertices, &rotation, optimise_evaluations) {
            if s > s_max {
                (center, rotation, s_max) = (c, r, s);
            }
        }
    }
    let target_scale = (phi * cell.volume / unit_volume).cbrt();
    let scale = s_max.min(target_scale);
    let v = unit_volume * scale * scale * scale;
    Some(Placement {
        cell: cell.seed,
        center,
        rotation,
        scale,
        max_scale: s_max,
        target_scale,
        solid_fraction: v / cell.volume,
    })
}

/// The centre and the largest scale of the particle in the cell for a fixed `rotation`: the
/// linear program max s subject to n_j . c + s sigma_j <= h_j for every face j, with
/// sigma_j = max_i n_j . R q_i (module docs; exact). The centre is written c = c0 + u - w with
/// c0 the cell centroid and u, w >= 0, so that the origin of the LP is feasible.
/// `None` for an empty cell or an unbounded program (a particle that does not surround its
/// centre).
pub fn best_centre(cell: &Cell, rotation: &Rotation, vertices: &[[f64; 3]]) -> Option<([f64; 3], f64)> {
    if cell.faces.is_empty() {
        return None;
    }
    let c0 = cell.centroid;
    let mut a = Vec::with_capacity(cell.faces.len() * 7);
    let mut b = Vec::with_capacity(cell.faces.len());
    for f in &cell.faces {
        let n = f.normal;
        // R^T n, so that n . R q = (R^T n) . q
        let rn = [
            rotation[0][0] * n[0] + rotation[1][0] * n[1] + rotation[2][0] * n[2],
            rotation[0][1] * n[0] + rotation[1][1] * n[1] + rotation[2][1] * n[2],
            rotation[0][2] * n[0] + rotation[1][2] * n[1] + rotation[2][2] * n[2],
        ];
        let sigma =
            vertices.iter().map(|q| rn[0] * q[0] + rn[1] * q[1] + rn[2] * q[2]).fold(f64::NEG_INFINITY, f64::max);
        a.extend_from_slice(&[n[0], n[1], n[2], -n[0], -n[1], -n[2], sigma]);
        b.push(f.offset - crate::clip::dot(n, c0));
    }
    let c = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let scale = a.iter().chain(&c).fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    let settings = Simplex { pivot_tol: 1e-12 * scale, ..Simplex::default() };
    let x = maximise(&a, &b, &c, &settings).ok()?;
    let c = [c0[0] + x[0] - x[3], c0[1] + x[1] - x[4], c0[2] + x[2] - x[5]];
    // The LP optimum is exact up to rounding; take the exact vertex-wise scale at that centre.
    Some((c, max_scale(cell, c, rotation, vertices)))
}

/// The rotation `exp([omega]) R0` of the rotation vector omega (Rodrigues' formula).
pub fn rotation_from_vector(omega: [f64; 3], r0: &Rotation) -> Rotation {
    let t = (omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]).sqrt();
    let e = if t < 1e-300 {
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    } else {
        let k = [omega[0] / t, omega[1] / t, omega[2] / t];
        let (s, c) = t.sin_cos();
        let v = 1.0 - c;
        [
            [c + k[0] * k[0] * v, k[0] * k[1] * v - k[2] * s, k[0] * k[2] * v + k[1] * s],
            [k[1] * k[0] * v + k[2] * s, c + k[1] * k[1] * v, k[1] * k[2] * v - k[0] * s],
            [k[2] * k[0] * v - k[1] * s, k[2] * k[1] * v + k[0] * s, c + k[2] * k[2] * v],
        ]
    };
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| e[i][k] * r0[k][j]).sum();
        }
    }
    r
}

/// The best placement found from the orientation `r0`: Nelder-Mead ([`numerics::nelder_mead`],
/// Nelder & Mead 1965, standard coefficients, initial steps 0.4 rad, stopped when the simplex is
/// within 1e-9 rad of its best vertex) over the rotation vector, each evaluation the exact LP
/// [`best_centre`], `evaluations` evaluations at most. Returns (centre, rotation, s_max).
pub fn optimise_placement(
    cell: &Cell,
    vertices: &[[f64; 3]],
    r0: &Rotation,
    evaluations: usize,
) -> Option<([f64; 3], Rotation, f64)> {
    let eval = |w: &[f64; 3]| -> f64 {
        match best_centre(cell, &rotation_from_vector(*w, r0), vertices) {
            Some((_, s)) if s.is_finite() => -s,
            _ => f64::INFINITY,
        }
    };
    let settings = NelderMead { x_tol: 1e-9, ..NelderMead::new([0.4; 3], evaluations) };
    let w = nelder_mead(eval, [0.0; 3], &settings).x;
    let r = rotation_from_vector(w, r0);
    let (c, s) = best_centre(cell, &r, vertices)?;
    Some((c, r, s))
}

/// The volume of a closed triangulated surface around the origin (divergence theorem: the sum
/// of the signed tetrahedra `q_a . (q_b x q_c) / 6`), for the `unit_volume` of [`fill_cells`].
/// Triangles must be oriented counter-clockwise seen from outside.
pub fn mesh_volume(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Result<f64, VoronoiError> {
    let mut v = 0.0;
    for t in triangles {
        for &k in t {
            if k >= vertices.len() {
                return Err(VoronoiError::InvalidParticle {
                    index: k,
                    position: [f64::NAN; 3],
                    reason: "triangle refers to a vertex that does not exist",
                });
            }
        }
        let (a, b, c) = (vertices[t[0]], vertices[t[1]], vertices[t[2]]);
        v += crate::clip::dot(a, crate::clip::cross(b, c)) / 6.0;
    }
    Ok(v)
}
