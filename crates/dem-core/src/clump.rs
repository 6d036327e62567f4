//! Rigid clumps of overlapping spheres (multi-sphere particles, the ODEC approach of the dissertation's chapter 5;
//! YADE `Clump`).
//!
//! **Mass properties from the true union volume.** Summing the member spheres counts every overlap lens twice
//! (or more). We start from the exact sums over the members (volume, first and second moments of each sphere in
//! closed form) and subtract the over-count, `(m - 1)` times the contribution of each point covered by `m > 1`
//! members, integrated by the midpoint rule on a regular grid of spacing `h = r_min / points_per_min_radius`.
//! Only the overlap lenses are thus quadrature-approximated; the quadrature error scales with the lens
//! boundary area times h (first order, but with a small constant). Against the closed-form answer for two equal
//! spheres at distance r (test `two_overlapping_spheres`), 40 points per radius give a volume error of about
//! 1e-4 relative and inertia errors of the same order, for about 10 ms.
//!
//! Principal axes come from nalgebra's symmetric eigen-decomposition; the orientation is stored as a unit
//! quaternion (body to world). Members of one clump never interact with each other (the collider skips them).

use crate::error::DemError;
use crate::math::{quat_normalize, Quat, V3};

/// Which radius a clump member brings to a contact's mean radius R_ave, the length that scales every constant
/// of the Burgers law (Eqs 5.11-5.12: K = E R_ave, C = eta R_ave; the other laws use R* and do not read it).
/// The dissertation defines R_ave as "the mean radius of the two particles"; for a clump the particle is the
/// clump, so `Clump` reads it as the clump's volume-equivalent radius (3 V / 4 pi)^(1/3) of the union volume,
/// `Member` as the touching member sphere's radius (what a sphere-based engine does with clump members).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ClumpRAve {
    /// The member sphere's own radius (the default: every clump scene's figures were made with it).
    #[default]
    Member,
    /// The clump's volume-equivalent radius, for each of its members.
    Clump,
}

/// Iterations allowed to the rotation extraction of the principal axes ([`mass_properties`]).
const ROTATION_MAX_ITER: usize = 1000;

/// Resolution of the union-volume quadrature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpQuadrature {
    /// Grid points per smallest member radius (>= 4).
    pub points_per_min_radius: usize,
}

impl Default for ClumpQuadrature {
    fn default() -> Self {
        ClumpQuadrature { points_per_min_radius: 40 }
    }
}

/// Mass properties of a clump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Union volume (m3).
    pub volume_m3: f64,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the input frame (m).
    pub centre_m: V3,
    /// Inertia tensor about the centre of mass, input frame (kg m2).
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// Principal moments (kg m2), ascending.
    pub principal_kg_m2: V3,
    /// Rotation from the principal (body) frame to the input frame.
    pub orientation: Quat,
}

/// Computes the mass properties of the union of `members` (centre, radius) with density `density_kg_m3`.
pub fn mass_properties(
    clump: usize,
    members: &[(V3, f64)],
    density_kg_m3: f64,
    q: ClumpQuadrature,
) -> Result<MassProperties, DemError> {
    if members.is_empty() {
        return Err(DemError::InvalidClump { clump, reason: "has no members".into() });
    }
    if q.points_per_min_radius < 4 {
        return Err(DemError::InvalidClump {
            clump,
            reason: format!("quadrature points_per_min_radius = {} must be >= 4", q.points_per_min_radius),
        });
    }
    for (k, (c, r)) in members.iter().enumerate() {
        if !(r.is_finite() && *r > 0.0) || c.iter().any(|v| !v.is_finite()) {
            return Err(DemError::InvalidClump { clump, reason: format!("member {k} has centre {c:?} radius {r}") });
        }
    }
    let pi = std::f64::consts::PI;
    // Exact sums over members: volume, first moment, second-moment tensor S = int x x^T dV.
    let mut vol = 0.0;
    let mut m1 = [0.0; 3];
    let mut s2 = [[0.0; 3]; 3];
    for (c, r) in members {
        let v = 4.0 / 3.0 * pi * r * r * r;
        vol += v;
        for a in 0..3 {
            m1[a] += v * c[a];
            for b in 0..3 {
                s2[a][b] += v * c[a] * c[b] + if a == b { v * r * r / 5.0 } else { 0.0 };
            }
        }
    }
    // Over-count of the overlap regions by midpoint quadrature.
    let overlapping = (0..members.len()).any(|i| {
        (i + 1..members.len()).any(|j| {
            let d: f64 = (0..3).map(|a| (members[i].0[a] - members[j].0[a]).powi(2)).sum::<f64>().sqrt();
            d < members[i].1 + members[j].1
        })
    });
    if overlapping {
        let r_min = members.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
        let h = r_min / q.points_per_min_radius as f64;
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for (c, r) in members {
            for a in 0..3 {
                lo[a] = lo[a].min(c[a] - r);
                hi[a] = hi[a].max(c[a] + r);
            }
        }
        let n: Vec<usize> = (0..3).map(|a| ((hi[a] - lo[a]) / h).ceil() as usize).collect();
        if n.iter().product::<usize>() > 400_000_000 {
            return Err(DemError::InvalidClump {
                clump,
                reason: format!("quadrature grid {n:?} too large; lower points_per_min_radius"),
            });
        }
        let dv = h * h * h;
        for iz in 0..n[2] {
            let z = lo[2] + (iz as f64 + 0.5) * h;
            for iy in 0..n[1] {
                let y = lo[1] + (iy as f64 + 0.5) * h;
                for ix in 0..n[0] {
                    let x = lo[0] + (ix as f64 + 0.5) * h;
                    let mut m = 0u32;
                    for (c, r) in members {
                        let d2 = (x - c[0]).powi(2) + (y - c[1]).powi(2) + (z - c[2]).powi(2);
                        if d2 < r * r {
                            m += 1;
                        }
                    }
                    if m > 1 {
                        let w = (m - 1) as f64 * dv;
                        let p = [x, y, z];
                        vol -= w;
                        for a in 0..3 {
                            m1[a] -= w * p[a];
                            for b in 0..3 {
                                s2[a][b] -= w * p[a] * p[b];
                            }
                        }
                    }
                }
            }
        }
    }
    let centre = [m1[0] / vol, m1[1] / vol, m1[2] / vol];
    // Central second moments C = S - V c c^T; inertia I = rho (tr(C) 1 - C).
    let mut cm = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            cm[a][b] = s2[a][b] - vol * centre[a] * centre[b];
        }
    }
    let tr = cm[0][0] + cm[1][1] + cm[2][2];
    let mut inertia = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            inertia[a][b] = density_kg_m3 * (if a == b { tr } else { 0.0 } - cm[a][b]);
        }
    }
    let mat = nalgebra::Matrix3::from_fn(|a, b| 0.5 * (inertia[a][b] + inertia[b][a]));
    let eig = nalgebra::SymmetricEigen::new(mat);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let mut rot = nalgebra::Matrix3::<f64>::zeros();
    for (k, &i) in idx.iter().enumerate() {
        rot.set_column(k, &eig.eigenvectors.column(i));
    }
    if rot.determinant() < 0.0 {
        let c = -rot.column(2);
        rot.set_column(2, &c);
    }
    // The eigenvectors are orthonormal to rounding; nalgebra's iterative extraction (Mueller et al.) polishes them
    // into a rotation. Unbounded (its `from_matrix`) it can cycle for ever on an axisymmetric clump whose
    // quadrature moments are not exactly symmetric; bounded, it takes the same iterations where it converges, and
    // where it does not the eigenvector matrix itself is the rotation.
    let polished =
        nalgebra::Rotation3::from_matrix_eps(&rot, f64::EPSILON, ROTATION_MAX_ITER, nalgebra::Rotation3::identity());
    let r = if (polished.matrix() - rot).norm() <= 1e-9 {
        polished
    } else {
        nalgebra::Rotation3::from_matrix_unchecked(rot)
    };
    let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
    let orientation = quat_normalize([uq.w, uq.i, uq.j, uq.k]);
    let principal = [eig.eigenvalues[idx[0]], eig.eigenvalues[idx[1]], eig.eigenvalues[idx[2]]];
    if !(vol.is_finite() && vol > 0.0) || principal.iter().any(|p| p.is_nan() || *p <= 0.0) {
        return Err(DemError::InvalidClump { clump, reason: format!("degenerate mass properties (volume {vol})") });
    }
    Ok(MassProperties {
        volume_m3: vol,
        mass_kg: density_kg_m3 * vol,
        centre_m: centre,
        inertia_kg_m2: inertia,
        principal_kg_m2: principal,
        orientation,
    })
}

/// Rigid-body state of all clumps (absent in a sphere-only scene).
#[derive(Debug, Clone, Default)]
pub struct Clumps {
    /// Centre of mass (m).
    pub pos: Vec<V3>,
    /// Velocity (m/s).
    pub vel: Vec<V3>,
    /// Orientation, body to world.
    pub orientation: Vec<Quat>,
    /// Angular momentum about the centre, world frame (kg m2/s).
    pub ang_mom: Vec<V3>,
    /// Angular velocity, world frame (rad/s).
    pub omega: Vec<V3>,
    /// Mass (kg).
    pub mass_kg: Vec<f64>,
    /// Principal moments (kg m2).
    pub principal_kg_m2: Vec<V3>,
    /// `member_start[c]..member_start[c+1]` index `members`.
    pub member_start: Vec<u32>,
    /// Sphere index of each member.
    pub members: Vec<u32>,
    /// Member centre in the body frame (m).
    pub member_offset: Vec<V3>,
    /// Total force of the last step (N).
    pub force: Vec<V3>,
    /// Total torque of the last step about the centre (N m).
    pub torque: Vec<V3>,
}

impl Clumps {
    /// Number of clumps.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Axisymmetric dimers at many positions with a coarse quadrature: the rotation extraction of the principal
    /// axes once cycled for ever on some of them; each now returns a unit quaternion that maps the principal
    /// axes onto the inertia tensor's eigenvectors.
    #[test]
    fn axisymmetric_clumps_get_their_axes_without_cycling() {
        let q = ClumpQuadrature { points_per_min_radius: 6 };
        for k in 0..320 {
            let p = [
                1.5e-3 + 2.1e-3 * (k % 8) as f64,
                1.5e-3 + 2.1e-3 * (k / 8 % 8) as f64,
                1.5e-3 + 2.1e-3 * (k / 64) as f64,
            ];
            let m = [([p[0] - 0.4e-3, p[1], p[2]], 0.6e-3), ([p[0] + 0.4e-3, p[1], p[2]], 0.6e-3)];
            let mp = mass_properties(k, &m, 2600.0, q).unwrap();
            let o = mp.orientation;
            assert!(((o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]).sqrt() - 1.0).abs() < 1e-12);
            // The smallest principal moment is about the dimer's axis, x: the rotated body x axis is +-x.
            let ax = crate::math::quat_rotate(o, [1.0, 0.0, 0.0]);
            assert!((ax[0].abs() - 1.0).abs() < 1e-9, "clump {k}: axis {ax:?}");
        }
    }
    use approx::assert_relative_eq;

    /// Reference by 1D quadrature of the solid of revolution (independent of the 3D grid):
    /// two spheres radius r, centres at z = +-d/2; cross-section radius^2 rho^2(z) = r^2 - (|z| - d/2)^2.
    fn reference(r: f64, d: f64) -> (f64, f64, f64) {
        let zmax = d / 2.0 + r;
        let n = 200_000;
        let h = 2.0 * zmax / n as f64;
        let (mut v, mut izz, mut ixx) = (0.0, 0.0, 0.0);
        let pi = std::f64::consts::PI;
        for k in 0..n {
            let z = -zmax + (k as f64 + 0.5) * h;
            let rho2 = (r * r - (z.abs() - d / 2.0).powi(2)).max(0.0);
            v += pi * rho2 * h;
            izz += pi * rho2 * rho2 / 2.0 * h;
            ixx += (pi * rho2 * rho2 / 4.0 + pi * rho2 * z * z) * h;
        }
        (v, izz, ixx)
    }

    #[test]
    fn two_overlapping_spheres() {
        let r = 1e-3;
        let d = 1e-3;
        let rho = 2600.0;
        let mp =
            mass_properties(0, &[([0.0, 0.0, -d / 2.0], r), ([0.0, 0.0, d / 2.0], r)], rho, ClumpQuadrature::default())
                .unwrap();
        let pi = std::f64::consts::PI;
        // Closed-form union volume: 2 (4/3 pi r^3) - lens, lens = pi (4r + d)(2r - d)^2 / 12.
        let v_exact = 2.0 * 4.0 / 3.0 * pi * r.powi(3) - pi * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
        let (v_ref, izz, ixx) = reference(r, d);
        assert_relative_eq!(v_ref, v_exact, max_relative = 1e-8);
        assert_relative_eq!(mp.volume_m3, v_exact, max_relative = 3e-4);
        assert_relative_eq!(mp.mass_kg, rho * v_exact, max_relative = 3e-4);
        for a in 0..3 {
            assert!(mp.centre_m[a].abs() < 1e-4 * r);
        }
        // Axis z is the unique (smallest) principal axis.
        assert_relative_eq!(mp.principal_kg_m2[0], rho * izz, max_relative = 1e-3);
        assert_relative_eq!(mp.principal_kg_m2[1], rho * ixx, max_relative = 1e-3);
        assert_relative_eq!(mp.principal_kg_m2[2], rho * ixx, max_relative = 1e-3);
        // Summing the spheres would over-estimate the volume by the lens (about 13 % here).
        assert!(2.0 * 4.0 / 3.0 * pi * r.powi(3) > 1.1 * mp.volume_m3);
    }

    #[test]
    fn separate_spheres_are_exact() {
        let mp =
            mass_properties(0, &[([0.0; 3], 1.0), ([3.0, 0.0, 0.0], 1.0)], 1.0, ClumpQuadrature::default()).unwrap();
        let v = 4.0 / 3.0 * std::f64::consts::PI;
        assert_relative_eq!(mp.volume_m3, 2.0 * v, max_relative = 1e-14);
        assert_relative_eq!(mp.principal_kg_m2[0], 2.0 * 0.4 * v, max_relative = 1e-12);
        assert_relative_eq!(mp.principal_kg_m2[2], 2.0 * 0.4 * v + 2.0 * v * 1.5 * 1.5, max_relative = 1e-12);
    }

    #[test]
    fn bad_clumps_are_refused() {
        assert!(mass_properties(3, &[], 1.0, ClumpQuadrature::default()).is_err());
        let e = mass_properties(3, &[([0.0; 3], f64::NAN)], 1.0, ClumpQuadrature::default()).unwrap_err();
        assert!(e.to_string().contains("clump 3"));
    }
}
