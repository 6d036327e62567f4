//! Stage WallLoop: the contacts of a sphere with its wall candidates, their forces, torques and the walls' loads.

use super::{Partial, Scene, Shared};
use crate::law::{ContactGeom, ContactLaw};
use crate::math::{add, axpy, cross, dot, scale, sub, V3};
use crate::walls::{sphere_wall, Wall};

/// What the WallLoop of one block reads and writes (see [`wall_contacts`]).
pub(super) struct WallCtx<'a, L: ContactLaw> {
    pub(super) law: &'a L,
    pub(super) walls: &'a [Wall],
    /// Wall candidates per sphere, in compressed rows (`Scene::wall_cand_start`, `Scene::wall_cand`).
    pub(super) cand_start: &'a [u32],
    pub(super) cand: &'a [u16],
    pub(super) hist: Shared<L::History>,
    pub(super) force: Shared<V3>,
    /// Per block and wall: force, moment, contacts and stiffness summed over the block's contacts.
    pub(super) partials: Shared<[f64; 8]>,
    /// R* / r at a wall.
    pub(super) r_eff: f64,
    pub(super) nmat: usize,
    pub(super) dt: f64,
    pub(super) pos: &'a [V3],
    pub(super) radius: &'a [f64],
    /// [`crate::Spheres::r_ave_radius`]: empty, or the radius each sphere brings to R_ave.
    pub(super) r_ave_radius: &'a [f64],
    pub(super) mass: &'a [f64],
    pub(super) material: &'a [u16],
}

/// Stage WallLoop of sphere `k` (velocity `v`, angular velocity `w`) of block `b`: adds the forces and torques of
/// its wall contacts to `f` and `t` in candidate order, records the largest overlap in `p`, and sums the
/// contacts and the walls' power in `sums` and the walls' loads in the block's wall partials. A candidate out
/// of touch only resets its history.
///
/// # Safety
/// Sphere `k` must belong to block `b`, and block `b` be processed by one caller at a time (its candidates and
/// wall partials are touched only here).
#[inline(always)]
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)] // Index loops mirror the slot layout.
pub(super) unsafe fn wall_contacts<L: ContactLaw, const TALLY: bool>(
    c: &WallCtx<'_, L>,
    b: usize,
    k: usize,
    v: &V3,
    w: &V3,
    f: &mut V3,
    t: &mut V3,
    p: &mut Partial,
    sums: &mut (u32, f64),
) {
    let torque_on = L::TANGENTIAL || L::ROLLING;
    let (law, walls, nw, nmat, dt) = (c.law, c.walls, c.walls.len(), c.nmat, c.dt);
    let (wall_cand_start, wall_cand, wh, wf, wp) = (c.cand_start, c.cand, c.hist, c.force, c.partials);
    let (wall_r_eff, pos, radius, mass, material) = (c.r_eff, c.pos, c.radius, c.mass, c.material);
    let x = pos[k];
    let r = radius[k];
    let r_ave = if c.r_ave_radius.is_empty() { r } else { c.r_ave_radius[k] };
    for cidx in wall_cand_start[k] as usize..wall_cand_start[k + 1] as usize {
        let wi = wall_cand[cidx] as usize;
        let wall = &walls[wi];
        // SAFETY: candidate cidx belongs to sphere k, so to block b.
        let hs = unsafe { wh.at(cidx) };
        let Some((en, delta, c)) = sphere_wall(&wall.shape, x, r) else {
            if *hs != L::History::default() {
                *hs = L::History::default();
            }
            continue;
        };
        let vw = wall.velocity_at(c);
        let vr = sub(*v, vw);
        let vn = dot(vr, en);
        let cr = r - 0.5 * delta;
        let vtr = if L::TANGENTIAL { add(axpy(vr, -vn, en), cross(en, scale(*w, cr))) } else { [0.0; 3] };
        let g = ContactGeom {
            en,
            overlap_m: delta,
            r_eff_m: wall_r_eff * r,
            r_ave_m: r_ave,
            m_eff_kg: mass[k],
            vn,
            vtr,
            w_rel: *w,
            pair: material[k] as usize * nmat + wall.material as usize,
        };
        let out = law.interact(&g, hs, dt);
        let fw = axpy(out.tangential_n, out.normal_n, en);
        // SAFETY: candidate cidx belongs to sphere k, so to block b.
        unsafe { *wf.at(cidx) = fw };
        *f = add(*f, fw);
        if torque_on {
            *t = add(*t, add(scale(cross(en, out.tangential_n), -cr), out.rolling_nm));
        }
        sums.0 += 1;
        sums.1 += dot(fw, vw);
        if delta > p.max_ratio * r {
            p.max_ratio = delta / r;
            p.ratio_at = (k as u32, u32::MAX, wi as u32);
        }
        if TALLY {
            p.damping_w += out.damping_w;
            p.friction_w += out.friction_w;
        }
        // SAFETY: wall partial of block b.
        let acc = unsafe { wp.at(b * nw + wi) };
        let mo = cross(sub(c, wall.motion.pivot_m), fw);
        for a in 0..3 {
            acc[a] -= fw[a];
            acc[3 + a] -= mo[a];
        }
        acc[6] += 1.0;
        acc[7] += out.stiffness_n_m;
    }
}

impl<L: ContactLaw> Scene<L> {
    /// Wall motion of the first half-step: every wall advances by its prescribed motion over `dt`, and the wall
    /// travel (which triggers a rebuild of the wall candidates at skin/2) grows by a bound on how far the
    /// surface near the spheres moved, edits through `wall_mut` since the last step included.
    pub(super) fn advance_walls(&mut self, dt: f64) {
        let mut travel: f64 = 0.0;
        let (c, reach) = (self.wall_ref_c, self.wall_ref_r);
        for (wall, prev) in self.walls.iter_mut().zip(self.wall_shape_prev.iter_mut()) {
            // Edits through `wall_mut` since the last step, then the prescribed motion of this step.
            let edit = crate::walls::shape_change_bound(prev, &wall.shape, c, reach);
            let m = wall.motion;
            let arm = crate::math::norm(sub(m.pivot_m, c)) + reach;
            wall.advance(dt);
            let moved = (crate::math::norm(m.velocity_m_s) + crate::math::norm(m.angular_velocity_rad_s) * arm) * dt;
            travel = travel.max(edit + moved);
            *prev = wall.shape;
        }
        self.wall_travel_m += travel;
    }
}
