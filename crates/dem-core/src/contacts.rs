//! Read-only contact lists with forces, for post-processing (force chains, fabric, stress tensors, the force
//! distributions of the dissertation's Eqs 5.14-5.15) and for servo control.
//!
//! Both lists describe the state after the last [`Scene::step`]: the contacts that were in touch (overlap > 0)
//! when the forces were evaluated, with exactly the forces the integrator applied. Sphere indices are the
//! user's order (the order spheres and clump members were added to the [`crate::SceneBuilder`]), whatever
//! order the engine stores them in internally.
//!
//! The normal/tangential split is recomputed from the stored total pair force: the normal part is
//! `(f . n) n` with `n` the unit normal the kernel used, the tangential part the rest. It equals the law's own
//! split to rounding (the shipped tangential parts act in the tangent plane).

use crate::law::ContactLaw;
use crate::math::{axpy, dot, scale, sub, V3};
use crate::scene::Scene;
use crate::walls::sphere_wall;

/// One sphere-sphere contact in touch during the last step. Forces are those acting on sphere `i`; sphere `j`
/// receives the opposite (Newton's third law holds exactly: the engine stores one force per pair).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// First sphere (user index), always smaller than `j`.
    pub i: usize,
    /// Second sphere (user index).
    pub j: usize,
    /// Unit normal from `j` towards `i`.
    pub normal: V3,
    /// Overlap r_i + r_j - |x_i - x_j| (m), > 0.
    pub overlap_m: f64,
    /// Signed normal force on `i` along `normal` (N): positive pushes the spheres apart (elastic + damping).
    pub normal_magnitude_n: f64,
    /// Normal force vector on `i` (N): `normal_magnitude_n * normal`.
    pub normal_force_n: V3,
    /// Tangential (friction) force on `i` (N), in the tangent plane.
    pub tangential_force_n: V3,
    /// Contact point (m): the middle of the overlap, x_i - (r_i - overlap/2) n (LIGGGHTS' contact radius).
    pub contact_point_m: V3,
    /// Branch vector x_j - x_i (m), centre to centre (the l of the stress tensor sum f (x) l).
    pub branch_m: V3,
}

impl ContactForce {
    /// Total force on `i` (N).
    pub fn force_on_i_n(&self) -> V3 {
        [
            self.normal_force_n[0] + self.tangential_force_n[0],
            self.normal_force_n[1] + self.tangential_force_n[1],
            self.normal_force_n[2] + self.tangential_force_n[2],
        ]
    }
}

/// One sphere-wall contact in touch during the last step. Forces act on the sphere; the wall receives the
/// opposite (their sum over a wall is [`crate::WallLoad::force_n`] with the sign flipped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContactForce {
    /// Sphere (user index).
    pub sphere: usize,
    /// Wall index (as returned by [`crate::SceneBuilder::wall`]).
    pub wall: usize,
    /// Unit normal from the wall into the sphere.
    pub normal: V3,
    /// Overlap (m), > 0.
    pub overlap_m: f64,
    /// Signed normal force on the sphere along `normal` (N).
    pub normal_magnitude_n: f64,
    /// Normal force vector on the sphere (N).
    pub normal_force_n: V3,
    /// Tangential force on the sphere (N).
    pub tangential_force_n: V3,
    /// Contact point on the wall surface (m).
    pub contact_point_m: V3,
}

impl WallContactForce {
    /// Total force on the sphere (N).
    pub fn force_on_sphere_n(&self) -> V3 {
        [
            self.normal_force_n[0] + self.tangential_force_n[0],
            self.normal_force_n[1] + self.tangential_force_n[1],
            self.normal_force_n[2] + self.tangential_force_n[2],
        ]
    }
}

fn split(f: V3, n: V3) -> (f64, V3, V3) {
    let m = dot(f, n);
    let fnv = scale(n, m);
    (m, fnv, sub(f, fnv))
}

impl<L: ContactLaw> Scene<L> {
    /// The sphere-sphere contacts in touch during the last step, with their forces, sorted by (i, j) in user
    /// order. Costs one pass over the neighbour list (call it when needed, not every step of a production run).
    pub fn contact_forces(&self) -> Vec<ContactForce> {
        let sp = &self.spheres;
        let mut out = Vec::new();
        for a in self.sphere_indices() {
            for s in self.nl.start[a] as usize..self.nl.start[a + 1] as usize {
                let b = self.nl.partner[s] as usize;
                // The kernel's own arithmetic, so the test "in touch" and the normal are bitwise the kernel's.
                let d = sub(sp.pos[a], sp.pos[b]);
                let radsum = sp.radius[a] + sp.radius[b];
                let r2 = dot(d, d);
                if r2 >= radsum * radsum {
                    continue;
                }
                let r = r2.sqrt();
                let en = scale(d, 1.0 / r);
                let delta = radsum - r;
                let (m, fnv, ft) = split(self.pair_f[s], en);
                let point = axpy(sp.pos[a], -(sp.radius[a] - 0.5 * delta), en);
                let (ua, ub) = (self.user_index(a), self.user_index(b));
                let c = if ua < ub {
                    ContactForce {
                        i: ua,
                        j: ub,
                        normal: en,
                        overlap_m: delta,
                        normal_magnitude_n: m,
                        normal_force_n: fnv,
                        tangential_force_n: ft,
                        contact_point_m: point,
                        branch_m: sub(sp.pos[b], sp.pos[a]),
                    }
                } else {
                    ContactForce {
                        i: ub,
                        j: ua,
                        normal: scale(en, -1.0),
                        overlap_m: delta,
                        normal_magnitude_n: m,
                        normal_force_n: scale(fnv, -1.0),
                        tangential_force_n: scale(ft, -1.0),
                        contact_point_m: point,
                        branch_m: sub(sp.pos[a], sp.pos[b]),
                    }
                };
                out.push(c);
            }
        }
        out.sort_by_key(|c| (c.i, c.j));
        out
    }

    /// The sphere-wall contacts in touch during the last step, with their forces, sorted by (sphere, wall) in
    /// user order. The geometry is that of the walls when the forces were evaluated (edits made through
    /// [`Scene::wall_mut`] since then do not change it).
    pub fn wall_contact_forces(&self) -> Vec<WallContactForce> {
        let sp = &self.spheres;
        let mut out = Vec::new();
        if self.walls.is_empty() {
            return out;
        }
        for k in 0..sp.len() {
            for c in self.wall_cand_start[k] as usize..self.wall_cand_start[k + 1] as usize {
                let w = self.wall_cand[c] as usize;
                let Some((en, delta, point)) = sphere_wall(&self.wall_shape_prev[w], sp.pos[k], sp.radius[k]) else {
                    continue;
                };
                let (m, fnv, ft) = split(self.wall_f[c], en);
                out.push(WallContactForce {
                    sphere: self.user_index(k),
                    wall: w,
                    normal: en,
                    overlap_m: delta,
                    normal_magnitude_n: m,
                    normal_force_n: fnv,
                    tangential_force_n: ft,
                    contact_point_m: point,
                });
            }
        }
        out.sort_by_key(|c| (c.sphere, c.wall));
        out
    }
}
