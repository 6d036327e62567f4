//! Stage ForceGather with the WallLoop: per sphere, its own slots and the partner sides summed in fixed
//! order, the wall contacts, gravity, Cundall damping and the final kick; then the clump stage.

use super::wall_loop::{wall_contacts, WallCtx};
use super::{
    block_span, interaction::opens_group, interaction::pair_block, interaction::pair_block_avx2,
    interaction::prefetch_rows, interaction::use_avx2, interaction::PairCtx, team::run_blocks, Scene, Shared, BLOCK,
};
use crate::law::ContactLaw;
use crate::math::{add, axpy, dot, sub, V3};

impl<L: ContactLaw> Scene<L> {
    /// Pair kernel, force gather with walls and gravity, final kick (when `kick`), clump stage.
    pub(super) fn forces_and_final_kick(&mut self, kick: bool) {
        let tally = self.track_dissipation;
        let walls = !self.walls.is_empty();
        let cundall = self.cundall > 0.0;
        match (tally, walls, cundall) {
            (false, false, false) => self.forces_impl::<false, false, false>(kick),
            (false, true, false) => self.forces_impl::<false, true, false>(kick),
            (true, false, false) => self.forces_impl::<true, false, false>(kick),
            (true, true, false) => self.forces_impl::<true, true, false>(kick),
            (false, false, true) => self.forces_impl::<false, false, true>(kick),
            (false, true, true) => self.forces_impl::<false, true, true>(kick),
            (true, false, true) => self.forces_impl::<true, false, true>(kick),
            (true, true, true) => self.forces_impl::<true, true, true>(kick),
        }
        if self.clumps.is_some() {
            self.clump_second_half(if kick { 0.5 * self.dt_s } else { 0.0 });
        }
    }

    #[allow(clippy::needless_range_loop)] // Index loops mirror the slot layout shared with other arrays.
    pub(super) fn forces_impl<const TALLY: bool, const WALLS: bool, const CUNDALL: bool>(&mut self, kick: bool) {
        let n = self.spheres.len();
        if self.xr.len() != n {
            self.refresh_xr();
        }
        if self.slot_owner.len() != self.nl.len() {
            self.refresh_slot_owner();
        }
        debug_assert!(self
            .xr
            .iter()
            .zip(self.spheres.pos.iter().zip(&self.spheres.radius))
            .all(|(q, (x, &r))| q.map(f64::to_bits) == [x[0], x[1], x[2], r].map(f64::to_bits)));
        debug_assert!((0..self.nl.start.len().saturating_sub(1))
            .all(|i| { (self.nl.start[i]..self.nl.start[i + 1]).all(|s| self.slot_owner[s as usize] as usize == i) }));
        let dt = self.dt_s;
        let h = if kick { 0.5 * dt } else { 0.0 };
        let nb = self.partials.len();
        let nmat = self.materials.len();
        let law = &self.law;
        let torque_on = L::TANGENTIAL || L::ROLLING;
        debug_assert!(self.nl.partner.iter().all(|&j| (j as usize) < n));
        debug_assert_eq!(self.nl.start.len(), n + 1);
        if self.touch_scratch.len() != nb {
            self.touch_scratch.resize_with(nb, Vec::new);
        }
        // The gather's writes to the spheres (through these pointers) and the kernel's reads (through `ctx.sp`)
        // touch disjoint spheres whenever they run at the same time (`run_two_if_leading` below).
        let spm = &mut self.spheres;
        let force = Shared::new(&mut spm.force);
        let torque = Shared::new(&mut spm.torque);
        let vel = Shared::new(&mut spm.vel);
        let om = Shared::new(&mut spm.omega);
        let nl = &self.nl;
        let ctx = PairCtx::<L> {
            law,
            sp: &self.spheres,
            nl,
            hist: Shared::new(&mut self.hist),
            pf: Shared::new(&mut self.pair_f),
            pt: Shared::new(&mut self.pair_t),
            act: Shared::new(&mut self.active),
            parts: Shared::new(&mut self.partials),
            own: Shared::new(&mut self.own_ft),
            touch: Shared::new(&mut self.touch_scratch),
            xr: &self.xr,
            slot_owner: &self.slot_owner,
            rev: {
                let [a, b] = &mut self.rev_ft;
                [Shared::new(a), Shared::new(b)]
            },
            group_split: self.group_split,
            nb,
            group_reach: self.group_reach,
            group_remote: &self.group_remote,
            prefetch: self.split.len() == 3,
            gravity: self.gravity,
            dt,
            nmat,
            n,
            spacer: self.spacer,
        };
        // Stage InteractionLoop: the pair kernel over the half list, owners in fixed blocks (`pair_block`).
        // With `scatter` the kernel also sums each partner's side into its summation group's `rev_ft` (each group
        // is run by one thread, block after block, so the scatter cannot race); otherwise the gather sums it from
        // the slots, grouped the same way. Same order, same bits.
        let pool = self.pool.as_ref();
        // The kernel sums the partner sides itself when one thread runs each summation group: on one thread, or
        // on a crew of two (each member's range is one group); otherwise the gather sums them from the slots.
        let scatter = match pool {
            None => true,
            Some(p) => self.split.len() == 3 && crate::crew::leading_members(p) == 2,
        };
        let split = &self.split;
        #[cfg(target_arch = "x86_64")]
        // SAFETY: each block index is run once, the blocks of a group by one thread in turn; the CPU has AVX2.
        let pair_avx_s = |b| unsafe { pair_block_avx2::<L, TALLY, true>(&ctx, b) };
        #[cfg(target_arch = "x86_64")]
        // SAFETY: each block index is run once; the CPU has AVX2 (checked).
        let pair_avx = |b| unsafe { pair_block_avx2::<L, TALLY, false>(&ctx, b) };
        // SAFETY: each block index is run once, the blocks of a group by one thread in turn.
        let pair_s = |b| unsafe { pair_block::<L, TALLY, true>(&ctx, b) };
        // SAFETY: each block index is run once.
        let pair_g = |b| unsafe { pair_block::<L, TALLY, false>(&ctx, b) };
        let pair: &(dyn Fn(usize) + Sync) = match (use_avx2(), scatter) {
            #[cfg(target_arch = "x86_64")]
            (true, true) => &pair_avx_s,
            #[cfg(target_arch = "x86_64")]
            (true, false) => &pair_avx,
            (_, true) => &pair_s,
            (_, false) => &pair_g,
        };
        // Slots of owners in group 1 start here.
        let sph_split = (self.group_split * BLOCK).min(n);
        let group_slot = self.nl.start.get(sph_split).copied().unwrap_or(0) as usize;
        let reach = self.group_reach;
        let remote = &self.group_remote;
        let (gsplit, nbk) = (self.group_split, nb);
        let pf_on = scatter && self.split.len() == 3;
        let parts = Shared::new(&mut self.partials);
        let gravity = self.gravity;
        // Stage ForceGather (+ WallLoop, gravity, Cundall, final kick).
        let nw = self.walls.len();
        let wp = Shared::new(&mut self.wall_partials);
        let wc = WallCtx {
            law,
            walls: &self.walls,
            cand_start: &self.wall_cand_start,
            cand: &self.wall_cand,
            hist: Shared::new(&mut self.wall_hist),
            force: Shared::new(&mut self.wall_f),
            partials: wp,
            r_eff: self.wall_r_eff,
            nmat,
            dt,
            pos: &self.spheres.pos,
            radius: &self.spheres.radius,
            r_ave_radius: &self.spheres.r_ave_radius,
            mass: &self.spheres.mass_kg,
            material: &self.spheres.material,
        };
        let alpha = self.cundall;
        let spm = &self.spheres;
        let pos = &spm.pos;
        let mass = &spm.mass_kg;
        let inv_m = &spm.inv_mass;
        let inv_i = &spm.inv_inertia;
        let pair_f = &self.pair_f;
        let pair_t = &self.pair_t;
        let own_ft = &self.own_ft;
        let [rev0, rev1] = &mut self.rev_ft;
        let rev = [Shared::new(rev0), Shared::new(rev1)];
        // This group's spheres that the other group's contacts touched: their sums from the other thread (to
        // read), and their velocities (read by the other thread's kernel; to write).
        let gather_prefetch = |g: usize| {
            // Whole `Shared` values (a closure would otherwise capture the bare pointer fields).
            let (rv, v, w) = (rev, vel, om);
            let mine = &remote[1 - g];
            prefetch_rows::<false>(rv[1 - g].0 as *const u8, 48, 48, mine);
            prefetch_rows::<true>(v.0 as *const u8, 24, 24, mine);
            prefetch_rows::<true>(w.0 as *const u8, 24, 24, mine);
        };
        let spacer = self.spacer;
        let gather = |b: usize| {
            let (lo, hi) = block_span(b, n, spacer);
            // SAFETY: partial b and wall partials b*nw..(b+1)*nw belong to block b.
            let p = unsafe { parts.at(b) };
            if WALLS {
                for w in 0..nw {
                    // SAFETY: as above.
                    unsafe { *wp.at(b * nw + w) = [0.0; 8] };
                }
            }
            let (mut ke, mut pe, mut wall_sums) = (0.0, 0.0, (0u32, 0.0));
            let mut fastest = (0.0f64, 0u32);
            for k in lo..hi {
                let free = inv_m[k] != 0.0;
                let o = own_ft[k];
                // The partner side per summation group: 0 - (its slots' forces) and 0 + (their torques), in slot
                // order; summed by the kernel on one or two threads (and reset here for the next step), from the
                // slots otherwise. Then (own + group 0) + group 1.
                // A group's sum is read only where it can be non-zero (the group's own spheres and its partners
                // beyond them, `reach`); elsewhere it is +0.0, added as such (same bits), and its cache lines stay
                // with the thread that writes them.
                let [(rf0, rt0), (rf1, rt1)] = if scatter {
                    #[inline(always)]
                    fn take(rev: Shared<[f64; 6]>, k: usize, read: bool, own: bool) -> (V3, V3) {
                        if read {
                            // SAFETY: sphere k belongs to the caller's block, so no other block reads or resets
                            // this group's rev[k].
                            unsafe {
                                let r = rev.at(k);
                                let v = *r;
                                // A group's sums beyond its own spheres are zeroed by the group's thread at the
                                // start of its next pair stage (`pair_block`), so their cache lines do not
                                // go back and forth between the cores here.
                                if own {
                                    *r = [0.0; 6];
                                }
                                ([v[0], v[1], v[2]], [v[3], v[4], v[5]])
                            }
                        } else {
                            ([0.0; 3], [0.0; 3])
                        }
                    }
                    let in1 = k >= sph_split;
                    [
                        take(rev[0], k, !in1 || (reach[0].0 <= k && k < reach[0].1), !in1),
                        take(rev[1], k, in1 || (reach[1].0 <= k && k < reach[1].1), in1),
                    ]
                } else {
                    let mut acc = [([0.0; 3], [0.0; 3]); 2];
                    let mut add_slot = |g: usize, s: u32| {
                        // SAFETY: every reverse slot is a slot index < partner.len() = pair_f.len() (= pair_t.len()
                        // when torques are on), built so by the collider and on restore.
                        let s = s as usize;
                        let a = &mut acc[g];
                        a.0 = sub(a.0, unsafe { *pair_f.get_unchecked(s) });
                        if torque_on {
                            // SAFETY: as above.
                            a.1 = add(a.1, unsafe { *pair_t.get_unchecked(s) });
                        }
                    };
                    // The kernel's order: each group's slots ascending (blocks ascending, slots ascending within a
                    // block; the reverse slots of k are ascending).
                    let seg = &nl.rev_slot[nl.rev_start[k] as usize..nl.rev_start[k + 1] as usize];
                    let cut = seg.partition_point(|&s| (s as usize) < group_slot);
                    seg[..cut].iter().for_each(|&s| add_slot(0, s));
                    seg[cut..].iter().for_each(|&s| add_slot(1, s));
                    acc
                };
                let mut f = add(add([o[0], o[1], o[2]], rf0), rf1);
                let mut t = add(add([o[3], o[4], o[5]], rt0), rt1);
                // SAFETY: sphere k belongs to block b.
                let (v, w) = unsafe { (vel.at(k), om.at(k)) };
                if WALLS {
                    // SAFETY: sphere k belongs to block b.
                    unsafe { wall_contacts::<L, TALLY>(&wc, b, k, v, w, &mut f, &mut t, p, &mut wall_sums) };
                }
                if CUNDALL && free {
                    for a in 0..3 {
                        f[a] -= alpha * f[a].abs() * v[a].signum();
                        t[a] -= alpha * t[a].abs() * w[a].signum();
                    }
                }
                // SAFETY: sphere k belongs to block b.
                unsafe {
                    *force.at(k) = f;
                    *torque.at(k) = t;
                }
                if free {
                    *v = axpy(*v, h * inv_m[k], f);
                    *w = axpy(*w, h * inv_i[k], t);
                    let v2 = dot(*v, *v);
                    ke += 0.5 * mass[k] * v2 + 0.5 * dot(*w, *w) / inv_i[k];
                    pe -= mass[k] * dot(gravity, pos[k]);
                    if v2 > fastest.0 {
                        fastest = (v2, k as u32);
                    }
                    if p.nonfinite.is_none() && !(f[0].is_finite() && f[1].is_finite() && f[2].is_finite()) {
                        p.nonfinite = Some(k as u32);
                    }
                }
            }
            p.ke = ke;
            p.pe = pe;
            p.wall_power = wall_sums.1;
            p.wall_contacts = wall_sums.0;
            p.fastest = fastest;
        };
        // Block b of group g needs the other group's kernel done when it holds spheres that kernel reads (their
        // velocities, rewritten here) or sums into (`reach`: a range around them).
        let group_of = |b: usize| (b >= gsplit) as usize;
        let needs_other = |b: usize| {
            let (lo, hi) = block_span(b, n, spacer);
            let (rlo, rhi) = reach[1 - group_of(b)];
            lo < rhi && rlo < hi
        };
        let pool = self.pool.as_ref();
        let two_part = pf_on && pool.is_some_and(|p| crate::crew::leading_members(p) == 2);
        // On a crew of two, the kernel and the gather run as one two-part stage: a thread gathers the blocks that
        // depend on its own kernel alone right after it, and waits for the other thread only before the blocks at
        // the cut (which its group runs last, so their prefetches have landed). Same work, same bits.
        // Member t runs group t (`balance_split`); it asks for its cut blocks' lines as soon as it sees the other
        // kernel done, while it still has other blocks to gather.
        debug_assert!(!two_part || *split == [0, gsplit, nbk]);
        let ran = two_part
            && pool.is_some_and(|p| {
                crate::crew::run_two_if_leading(p, split, pair, &gather, &needs_other, &gather_prefetch)
            });
        if !ran {
            // The summing kernel runs a group's blocks in turn on one thread: never as a crew stage, where a member
            // may take another's blocks.
            debug_assert!(!scatter || pool.is_none());
            run_blocks(pool, split, pair);
            run_blocks(pool, split, |b| {
                if pf_on && opens_group(b, gsplit, nbk) {
                    gather_prefetch(group_of(b));
                }
                gather(b)
            });
        }
    }
}
