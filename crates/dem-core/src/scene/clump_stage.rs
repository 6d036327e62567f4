//! The clump stage: rigid-body integration of clumps from their members' forces (the second half-step) and
//! their motion in the first half-step, over blocks of [`CLUMP_BLOCK`] clumps run by the scene's threads.
//!
//! Each clump's computation reads only its own members and writes only its own state and its members'
//! positions, velocities and angular velocities (a sphere is a member of one clump at most), so the blocks
//! run in any order on any thread; what they find (the first non-finite clump, the largest member
//! displacement) is kept per block and reduced in block order, so the results are the same bits on any
//! thread count.

use super::team::run_blocks;
use super::{Scene, Shared};
use crate::law::ContactLaw;
use crate::math::{
    add, axpy, cross, dot, quat_from_rotation_vector, quat_mul, quat_normalize, quat_rotate, quat_rotate_inv, scale,
    sub, V3,
};

/// Clumps per block of the clump stage.
pub(super) const CLUMP_BLOCK: usize = 64;

/// What one block of the clump stage found.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct ClumpPartial {
    /// First member (storage index) of the block's first clump whose motion or load is not finite.
    nonfinite: Option<u32>,
    /// Largest squared displacement of a member from its position at the last neighbour rebuild (m2).
    max_disp2: f64,
}

/// World angular velocity from angular momentum: omega = R I_b^-1 R^T L.
pub(super) fn body_omega(q: crate::math::Quat, principal: V3, l: V3) -> V3 {
    let lb = quat_rotate_inv(q, l);
    quat_rotate(q, [lb[0] / principal[0], lb[1] / principal[1], lb[2] / principal[2]])
}

impl<L: ContactLaw> Scene<L> {
    /// Folds the clump blocks' findings into `partials[0]` in block order (the first non-finite clump, unless
    /// the spheres' stage found one first; the largest displacement).
    fn reduce_clump_parts(&mut self) {
        let p0 = &mut self.partials[0];
        for p in &self.clump_parts {
            if p0.nonfinite.is_none() {
                p0.nonfinite = p.nonfinite;
            }
            p0.max_disp2 = p0.max_disp2.max(p.max_disp2);
        }
    }

    /// Clump motion of the first half-step: kick and drift of each clump's centre, its angular momentum kicked and
    /// its orientation turned, and its members placed and given the clump's velocities.
    pub(super) fn move_clumps(&mut self, dt: f64) {
        let h = 0.5 * dt;
        let Some(cl) = self.clumps.as_mut() else { return };
        let ncl = cl.len();
        let sp = &mut self.spheres;
        let (pos, vel, om, xr) =
            (Shared::new(&mut sp.pos), Shared::new(&mut sp.vel), Shared::new(&mut sp.omega), Shared::new(&mut self.xr));
        let radius = &sp.radius;
        let at_build = &self.nl.pos_at_build;
        let (cpos, cvel, cq, cang, com) = (
            Shared::new(&mut cl.pos),
            Shared::new(&mut cl.vel),
            Shared::new(&mut cl.orientation),
            Shared::new(&mut cl.ang_mom),
            Shared::new(&mut cl.omega),
        );
        let (mass, force, torque, principal) = (&cl.mass_kg, &cl.force, &cl.torque, &cl.principal_kg_m2);
        let (start, members, offset) = (&cl.member_start, &cl.members, &cl.member_offset);
        let parts = Shared::new(&mut self.clump_parts);
        run_blocks(self.pool.as_ref(), &self.clump_split, |b| {
            let (mut md2, mut bad) = (0.0f64, None);
            for c in b * CLUMP_BLOCK..((b + 1) * CLUMP_BLOCK).min(ncl) {
                // SAFETY: clump c belongs to block b alone, and its members (indices < the spheres' length) to
                // clump c alone, so no other block touches these entries during the loop.
                unsafe {
                    let m = mass[c];
                    let v = cvel.at(c);
                    *v = axpy(*v, h / m, force[c]);
                    let x = cpos.at(c);
                    *x = axpy(*x, dt, *v);
                    let l = cang.at(c);
                    *l = axpy(*l, h, torque[c]);
                    let w0 = body_omega(*cq.at(c), principal[c], *l);
                    let q = quat_normalize(quat_mul(quat_from_rotation_vector(scale(w0, dt)), *cq.at(c)));
                    *cq.at(c) = q;
                    let w = body_omega(q, principal[c], *l);
                    *com.at(c) = w;
                    for k in start[c] as usize..start[c + 1] as usize {
                        let s = members[k] as usize;
                        let r = quat_rotate(q, offset[k]);
                        let p = add(*x, r);
                        *pos.at(s) = p;
                        *xr.at(s) = [p[0], p[1], p[2], radius[s]];
                        *vel.at(s) = add(*v, cross(w, r));
                        *om.at(s) = w;
                        let d = sub(p, at_build[s]);
                        md2 = md2.max(dot(d, d));
                    }
                    if bad.is_none() && !(x.iter().all(|v| v.is_finite()) && q.iter().all(|v| v.is_finite())) {
                        bad = Some(members[start[c] as usize]);
                    }
                }
            }
            // SAFETY: entry b belongs to block b.
            unsafe { *parts.at(b) = ClumpPartial { nonfinite: bad, max_disp2: md2 } };
        });
        self.reduce_clump_parts();
    }

    /// The clumps' second half-step: each clump's force and torque summed from its members (with gravity and the
    /// Cundall damping `self.cundall`), its velocity and angular momentum kicked by `h`, and its members given the
    /// clump's velocities.
    pub(super) fn clump_second_half(&mut self, h: f64) {
        let (gravity, alpha) = (self.gravity, self.cundall);
        let Some(cl) = self.clumps.as_mut() else { return };
        let ncl = cl.len();
        let sp = &mut self.spheres;
        let (vel, om) = (Shared::new(&mut sp.vel), Shared::new(&mut sp.omega));
        let (pos, sforce, storque) = (&sp.pos, &sp.force, &sp.torque);
        let (cvel, cang, com, cf, ct) = (
            Shared::new(&mut cl.vel),
            Shared::new(&mut cl.ang_mom),
            Shared::new(&mut cl.omega),
            Shared::new(&mut cl.force),
            Shared::new(&mut cl.torque),
        );
        let (cpos, mass, orientation, principal) = (&cl.pos, &cl.mass_kg, &cl.orientation, &cl.principal_kg_m2);
        let (start, members) = (&cl.member_start, &cl.members);
        let parts = Shared::new(&mut self.clump_parts);
        run_blocks(self.pool.as_ref(), &self.clump_split, |b| {
            let mut bad = None;
            for c in b * CLUMP_BLOCK..((b + 1) * CLUMP_BLOCK).min(ncl) {
                let mut f = scale(gravity, mass[c]);
                let mut t = [0.0; 3];
                for &s in &members[start[c] as usize..start[c + 1] as usize] {
                    let s = s as usize;
                    f = add(f, sforce[s]);
                    t = add(t, add(cross(sub(pos[s], cpos[c]), sforce[s]), storque[s]));
                }
                // SAFETY: clump c belongs to block b alone, and its members to clump c alone (as in
                // `move_clumps`).
                unsafe {
                    let (v, w_old) = (cvel.at(c), *com.at(c));
                    if alpha > 0.0 {
                        for a in 0..3 {
                            f[a] -= alpha * f[a].abs() * v[a].signum();
                            t[a] -= alpha * t[a].abs() * w_old[a].signum();
                        }
                    }
                    *cf.at(c) = f;
                    *ct.at(c) = t;
                    *v = axpy(*v, h / mass[c], f);
                    let l = cang.at(c);
                    *l = axpy(*l, h, t);
                    let w = body_omega(orientation[c], principal[c], *l);
                    *com.at(c) = w;
                    for &s in &members[start[c] as usize..start[c + 1] as usize] {
                        let s = s as usize;
                        *vel.at(s) = add(*v, cross(w, sub(pos[s], cpos[c])));
                        *om.at(s) = w;
                    }
                }
                if bad.is_none() && !(f.iter().all(|v| v.is_finite()) && t.iter().all(|v| v.is_finite())) {
                    bad = Some(members[start[c] as usize]);
                }
            }
            // SAFETY: entry b belongs to block b.
            unsafe { *parts.at(b) = ClumpPartial { nonfinite: bad, max_disp2: 0.0 } };
        });
        self.reduce_clump_parts();
    }
}
