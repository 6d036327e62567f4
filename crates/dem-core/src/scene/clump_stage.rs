//! The clump stage: rigid-body integration of clumps from their members' forces (the second half-step).

use super::{Partial, Scene};
use crate::clump::Clumps;
use crate::law::ContactLaw;
use crate::math::{
    add, axpy, cross, dot, quat_from_rotation_vector, quat_mul, quat_normalize, quat_rotate, quat_rotate_inv, scale,
    sub, V3,
};
use crate::particles::Spheres;

/// World angular velocity from angular momentum: omega = R I_b^-1 R^T L.
pub(super) fn body_omega(q: crate::math::Quat, principal: V3, l: V3) -> V3 {
    let lb = quat_rotate_inv(q, l);
    quat_rotate(q, [lb[0] / principal[0], lb[1] / principal[1], lb[2] / principal[2]])
}

pub(super) fn clump_second_half(cl: &mut Clumps, sp: &mut Spheres, gravity: V3, alpha: f64, h: f64, p0: &mut Partial) {
    for c in 0..cl.len() {
        let mut f = scale(gravity, cl.mass_kg[c]);
        let mut t = [0.0; 3];
        for k in cl.member_start[c] as usize..cl.member_start[c + 1] as usize {
            let s = cl.members[k] as usize;
            f = add(f, sp.force[s]);
            t = add(t, add(cross(sub(sp.pos[s], cl.pos[c]), sp.force[s]), sp.torque[s]));
        }
        if alpha > 0.0 {
            for a in 0..3 {
                f[a] -= alpha * f[a].abs() * cl.vel[c][a].signum();
                t[a] -= alpha * t[a].abs() * cl.omega[c][a].signum();
            }
        }
        cl.force[c] = f;
        cl.torque[c] = t;
        cl.vel[c] = axpy(cl.vel[c], h / cl.mass_kg[c], f);
        cl.ang_mom[c] = axpy(cl.ang_mom[c], h, t);
        let w = body_omega(cl.orientation[c], cl.principal_kg_m2[c], cl.ang_mom[c]);
        cl.omega[c] = w;
        for k in cl.member_start[c] as usize..cl.member_start[c + 1] as usize {
            let s = cl.members[k] as usize;
            sp.vel[s] = add(cl.vel[c], cross(w, sub(sp.pos[s], cl.pos[c])));
            sp.omega[s] = w;
        }
        if p0.nonfinite.is_none() && !(f.iter().all(|v| v.is_finite()) && t.iter().all(|v| v.is_finite())) {
            p0.nonfinite = Some(cl.members[cl.member_start[c] as usize]);
        }
    }
}

impl<L: ContactLaw> Scene<L> {
    /// Clump motion of the first half-step: kick and drift of each clump's centre, its angular momentum kicked and
    /// its orientation turned, and its members placed and given the clump's velocities.
    pub(super) fn move_clumps(&mut self, dt: f64) {
        let h = 0.5 * dt;
        let sp = &mut self.spheres;
        if let Some(cl) = self.clumps.as_mut() {
            let mut md2: f64 = 0.0;
            for c in 0..cl.len() {
                let m = cl.mass_kg[c];
                cl.vel[c] = axpy(cl.vel[c], h / m, cl.force[c]);
                cl.pos[c] = axpy(cl.pos[c], dt, cl.vel[c]);
                cl.ang_mom[c] = axpy(cl.ang_mom[c], h, cl.torque[c]);
                let w0 = body_omega(cl.orientation[c], cl.principal_kg_m2[c], cl.ang_mom[c]);
                let q = quat_normalize(quat_mul(quat_from_rotation_vector(scale(w0, dt)), cl.orientation[c]));
                cl.orientation[c] = q;
                let w = body_omega(q, cl.principal_kg_m2[c], cl.ang_mom[c]);
                cl.omega[c] = w;
                for k in cl.member_start[c] as usize..cl.member_start[c + 1] as usize {
                    let s = cl.members[k] as usize;
                    let r = quat_rotate(q, cl.member_offset[k]);
                    sp.pos[s] = add(cl.pos[c], r);
                    self.xr[s] = [sp.pos[s][0], sp.pos[s][1], sp.pos[s][2], sp.radius[s]];
                    sp.vel[s] = add(cl.vel[c], cross(w, r));
                    sp.omega[s] = w;
                    let d = sub(sp.pos[s], self.nl.pos_at_build[s]);
                    md2 = md2.max(dot(d, d));
                }
                if !(cl.pos[c].iter().all(|v| v.is_finite()) && q.iter().all(|v| v.is_finite()))
                    && self.partials[0].nonfinite.is_none()
                {
                    self.partials[0].nonfinite = Some(cl.members[cl.member_start[c] as usize]);
                }
            }
            self.partials[0].max_disp2 = self.partials[0].max_disp2.max(md2);
        }
    }
}
