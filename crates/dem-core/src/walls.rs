//! Walls: infinite planes and the inner surface of a finite cylinder, each with prescribed rigid motion, and the
//! total contact force and moment on each wall reported every step.

use crate::error::{finite_vec, positive, unit_vec, DemError};
use crate::math::{add, cross, dot, norm, rotate_about, scale, sub, V3};

/// The geometry of a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallShape {
    /// An infinite plane through `point_m`; spheres live on the side `normal` points to.
    Plane {
        /// A point of the plane (m).
        point_m: V3,
        /// Unit normal pointing into the granular side.
        normal: V3,
    },
    /// The inner surface of a finite cylinder: axis from `base_m` along unit `axis`, length `length_m`, radius
    /// `radius_m`. Spheres inside it are pushed towards the axis; the end caps are not part of it (add planes).
    Cylinder {
        /// Centre of the base circle (m).
        base_m: V3,
        /// Unit axis direction.
        axis: V3,
        /// Inner radius (m).
        radius_m: f64,
        /// Length along the axis (m).
        length_m: f64,
    },
}

/// How a wall enters a sphere-wall contact's effective radius R* (and through it the linear spring's
/// k_n = 2 E R*, the Hertz stiffness 4/3 Y* sqrt(R* delta) and the rolling arm). The peers differ here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WallRadius {
    /// R* = r: the wall as a sphere of infinite radius (a half-space), as LIGGGHTS's walls (`fix wall/gran`,
    /// primitive and mesh: checked step for step, `tests/engine/liggghts_trajectories.rs`). The default.
    #[default]
    HalfSpace,
    /// R* = r / 2: the wall as a second sphere of the sphere's own radius, as YADE's `Ip2_FrictMat_FrictMat_FrictPhys`
    /// (k_n = 2 E_a R_a E_b R_b / (E_a R_a + E_b R_b), a wall's radius taken as the sphere's: k_n = E r for one
    /// material, half of `HalfSpace`'s) and `Ip2_FrictMat_FrictMat_MindlinPhys` do. Checked step for step,
    /// frictionless, for both (`tests/engine/yade_trajectories.rs`).
    EqualSphere,
}

impl WallRadius {
    /// R* / r at a wall.
    pub fn factor(self) -> f64 {
        match self {
            WallRadius::HalfSpace => 1.0,
            WallRadius::EqualSphere => 0.5,
        }
    }
}

/// Prescribed rigid motion of a wall: translation velocity plus rotation with angular velocity
/// `angular_velocity_rad_s` about an axis through `pivot_m` (the pivot moves with the translation). Change it
/// between steps (servo control, gyration) with [`Scene::wall_mut`](crate::Scene::wall_mut).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallMotion {
    /// Translation velocity (m/s).
    pub velocity_m_s: V3,
    /// Angular velocity (rad/s); its direction is the rotation axis.
    pub angular_velocity_rad_s: V3,
    /// A point on the rotation axis (m); also the point the reported moment is taken about.
    pub pivot_m: V3,
}

/// The load the spheres put on a wall during the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WallLoad {
    /// Total force on the wall (N).
    pub force_n: V3,
    /// Total moment on the wall about the pivot (N m).
    pub moment_nm: V3,
    /// Number of sphere contacts.
    pub contacts: usize,
    /// Sum over the contacts of the normal tangent stiffness k_n the law used (N/m): the gain of a wall servo
    /// (PFC's v = alpha (F_target - F) / (K dt)). Hertz: 4/3 Y* sqrt(R* delta); linear: k_n; Burgers: the
    /// Maxwell spring K_mn R_ave.
    pub stiffness_n_m: f64,
}

/// A wall with its motion and last load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// Current geometry.
    pub shape: WallShape,
    /// Prescribed motion.
    pub motion: WallMotion,
    /// Material index.
    pub material: u16,
    /// Load of the last step.
    pub load: WallLoad,
}

impl Wall {
    /// An infinite plane through `point_m` with normal `normal` (towards the spheres), at rest.
    pub fn plane(point_m: V3, normal: V3) -> Self {
        Wall {
            shape: WallShape::Plane { point_m, normal },
            motion: WallMotion { pivot_m: point_m, ..Default::default() },
            material: 0,
            load: WallLoad::default(),
        }
    }

    /// The inner surface of a cylinder, at rest.
    pub fn cylinder(base_m: V3, axis: V3, radius_m: f64, length_m: f64) -> Self {
        Wall {
            shape: WallShape::Cylinder { base_m, axis, radius_m, length_m },
            motion: WallMotion { pivot_m: base_m, ..Default::default() },
            material: 0,
            load: WallLoad::default(),
        }
    }

    /// Sets the material index.
    pub fn with_material(mut self, material: u16) -> Self {
        self.material = material;
        self
    }

    /// Sets the motion.
    pub fn with_motion(mut self, motion: WallMotion) -> Self {
        self.motion = motion;
        self
    }

    /// Validates and normalises the wall; `index` names it in errors.
    pub fn validated(mut self, index: usize) -> Result<Self, DemError> {
        let w = |f: &str| format!("walls[{index}].{f}");
        match &mut self.shape {
            WallShape::Plane { point_m, normal } => {
                finite_vec(&w("point_m"), *point_m)?;
                *normal = unit_vec(&w("normal"), *normal)?;
            }
            WallShape::Cylinder { base_m, axis, radius_m, length_m } => {
                finite_vec(&w("base_m"), *base_m)?;
                *axis = unit_vec(&w("axis"), *axis)?;
                positive(&w("radius_m"), *radius_m)?;
                positive(&w("length_m"), *length_m)?;
            }
        }
        finite_vec(&w("velocity_m_s"), self.motion.velocity_m_s)?;
        finite_vec(&w("angular_velocity_rad_s"), self.motion.angular_velocity_rad_s)?;
        finite_vec(&w("pivot_m"), self.motion.pivot_m)?;
        Ok(self)
    }

    /// Velocity of the wall's material point at `p` (m/s).
    #[inline(always)]
    pub fn velocity_at(&self, p: V3) -> V3 {
        add(self.motion.velocity_m_s, cross(self.motion.angular_velocity_rad_s, sub(p, self.motion.pivot_m)))
    }

    /// Moves the wall rigidly over `dt_s` with its prescribed motion (exact rotation by |w| dt about the axis).
    pub fn advance(&mut self, dt_s: f64) {
        let m = self.motion;
        let w = norm(m.angular_velocity_rad_s);
        let rot = |p: V3| -> V3 {
            if w > 0.0 {
                add(m.pivot_m, rotate_about(sub(p, m.pivot_m), scale(m.angular_velocity_rad_s, 1.0 / w), w * dt_s))
            } else {
                p
            }
        };
        let rotd = |d: V3| -> V3 {
            if w > 0.0 {
                rotate_about(d, scale(m.angular_velocity_rad_s, 1.0 / w), w * dt_s)
            } else {
                d
            }
        };
        let shift = scale(m.velocity_m_s, dt_s);
        match &mut self.shape {
            WallShape::Plane { point_m, normal } => {
                *point_m = add(rot(*point_m), shift);
                *normal = rotd(*normal);
            }
            WallShape::Cylinder { base_m, axis, .. } => {
                *base_m = add(rot(*base_m), shift);
                *axis = rotd(*axis);
            }
        }
        self.motion.pivot_m = add(m.pivot_m, shift);
    }
}

/// Whether a sphere of radius `r` at `x` is within `skin` of touching the wall (wall candidate test).
pub fn sphere_wall_near(shape: &WallShape, x: V3, r: f64, skin: f64) -> bool {
    match *shape {
        WallShape::Plane { point_m, normal } => {
            let d = dot(sub(x, point_m), normal);
            d < r + skin && d > -r - skin
        }
        WallShape::Cylinder { base_m, axis, radius_m, length_m } => {
            let q = sub(x, base_m);
            let h = dot(q, axis);
            if h < -skin || h > length_m + skin {
                return false;
            }
            let rho = norm(sub(q, scale(axis, h)));
            rho + r + skin > radius_m
        }
    }
}

/// Contact of a sphere with a wall (`ig2::sphere_wall`): returns (unit normal into the sphere, overlap,
/// contact point) when they touch.
#[inline(always)]
pub fn sphere_wall(shape: &WallShape, x: V3, r: f64) -> Option<(V3, f64, V3)> {
    match *shape {
        WallShape::Plane { point_m, normal } => {
            let d = dot(sub(x, point_m), normal);
            if d < r && d > -r {
                Some((normal, r - d, sub(x, scale(normal, d))))
            } else {
                None
            }
        }
        WallShape::Cylinder { base_m, axis, radius_m, length_m } => {
            let q = sub(x, base_m);
            let h = dot(q, axis);
            if !(0.0..=length_m).contains(&h) {
                return None;
            }
            let radial = sub(q, scale(axis, h));
            let rho = norm(radial);
            // As LIGGGHTS orders it (`(R - rho) - r`): the overlap is a difference of lengths of the size of R, and
            // another order rounds differently by ~1e-12 of a micrometre overlap.
            let overlap = r - (radius_m - rho);
            if overlap <= 0.0 || rho < 1e-300 {
                return None;
            }
            let u = scale(radial, 1.0 / rho);
            Some((scale(u, -1.0), overlap, add(add(base_m, scale(axis, h)), scale(u, radius_m))))
        }
    }
}

/// An upper bound on how far any point of the wall surface within `reach` of `c` moved between the shapes
/// `a` and `b` (m), infinite when the kind of wall changed. Plane: |change of the signed distance at c| +
/// reach |change of the normal|; cylinder: |change of the base| + 2 (|c - base| + reach) |change of the axis|
/// + |change of the radius| + |change of the length|.
pub fn shape_change_bound(a: &WallShape, b: &WallShape, c: V3, reach: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    match (*a, *b) {
        (WallShape::Plane { point_m: p0, normal: n0 }, WallShape::Plane { point_m: p1, normal: n1 }) => {
            (dot(sub(c, p1), n1) - dot(sub(c, p0), n0)).abs() + reach * norm(sub(n1, n0))
        }
        (
            WallShape::Cylinder { base_m: b0, axis: a0, radius_m: r0, length_m: l0 },
            WallShape::Cylinder { base_m: b1, axis: a1, radius_m: r1, length_m: l1 },
        ) => {
            norm(sub(b1, b0)) + 2.0 * (norm(sub(c, b0)) + reach) * norm(sub(a1, a0)) + (r1 - r0).abs() + (l1 - l0).abs()
        }
        _ => f64::INFINITY,
    }
}
