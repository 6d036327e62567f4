//! Storage and ordering: the spatial sort, the spacer block between the summation groups and the free tails
//! after the arrays a step writes ([`SPACER_MIN_SPHERES`]), and the derived per-sphere and per-slot arrays.

use super::{team::balanced_ranges, Scene, BLOCK};
use crate::law::ContactLaw;
use crate::math::V3;

/// Bytes kept free after the end of every array a step writes (reserved capacity that nothing touches), so
/// that the next allocation, whose first entries the other thread of a crew of two writes, does not start where
/// this array's last entries end (the same effect as the one [`SPACER_MIN_SPHERES`] keeps away from the cut).
/// With the spacer they shorten a two-thread step where the two vCPUs sit far apart; alone they change nothing
/// (docs/PERFORMANCE.md, "Two threads at the cut").
pub(super) const TAIL_BYTES: usize = 4096;

/// Makes sure `v` has [`TAIL_BYTES`] of capacity past its end (reallocating once if not).
pub(super) fn pad_tail<T>(v: &mut Vec<T>) {
    let want = TAIL_BYTES.div_ceil(std::mem::size_of::<T>().max(1));
    if v.capacity() - v.len() < want {
        v.reserve_exact(want);
    }
}

/// The order that puts the `spacers` just past the first `at` entries of `spheres` (both lists of storage
/// indices).
pub(super) fn spacer_at(spheres: &[u32], spacers: &[u32], at: usize) -> Vec<u32> {
    let at = at.min(spheres.len() / BLOCK * BLOCK);
    spheres[..at].iter().chain(spacers).chain(&spheres[at..]).copied().collect()
}

impl<L: ContactLaw> Scene<L> {
    /// Sorts the sphere storage spatially (cell order, ties by storage index) and moves every per-sphere and
    /// per-slot array with it; `user_of` keeps the user order. Ownership of a pair does not change (ties are
    /// broken by user index), so histories keep their sign.
    ///
    /// The spacer block keeps its place among the spheres: as many spheres before it as before the sort (at
    /// construction, half the blocks); the next [`Self::place_spacer`] moves it to the groups' cut.
    pub(super) fn sort_spheres(&mut self) {
        let n_user = self.n_user;
        let (real, spacers): (Vec<u32>, Vec<u32>) =
            (0..self.spheres.len() as u32).partition(|&k| (self.user_of[k as usize] as usize) < n_user);
        let order = if spacers.is_empty() {
            crate::neighbour::spatial_order(&self.spheres.pos, &self.spheres.radius, self.nl.skin_m)
        } else {
            let pos: Vec<V3> = real.iter().map(|&k| self.spheres.pos[k as usize]).collect();
            let rad: Vec<f64> = real.iter().map(|&k| self.spheres.radius[k as usize]).collect();
            let sorted: Vec<u32> = crate::neighbour::spatial_order(&pos, &rad, self.nl.skin_m)
                .into_iter()
                .map(|o| real[o as usize])
                .collect();
            let at = if self.spacer == usize::MAX { n_user.div_ceil(BLOCK) / 2 * BLOCK } else { self.spacer };
            spacer_at(&sorted, &spacers, at)
        };
        self.reorder(&order);
    }

    /// Moves the spacer block to just past the first `blocks` blocks of spheres, the spheres keeping their order:
    /// every array is rotated by one block (the per-slot arrays by the spacer's slots) between the spacer's old
    /// and new place, and the partners are renumbered in one pass. The cut often steps back and forth by one
    /// block from rebuild to rebuild (20 moves in 41 rebuilds while 20k spheres settle), so this costs a few
    /// blocks' worth of copying where a full re-order ([`Self::reorder`]) would copy and re-sort everything.
    pub(super) fn move_spacer(&mut self, blocks: usize) {
        if self.spacer == usize::MAX {
            return;
        }
        let (a, c) = (self.spacer / BLOCK, blocks.min(self.n_user / BLOCK));
        if a == c {
            return;
        }
        let (lo, hi) = (a.min(c) * BLOCK, (a.max(c) + 1) * BLOCK);
        // Up: the spacer sits first in lo..hi and goes last (rotate left); down: the reverse.
        let up = c > a;
        fn rot<T>(v: &mut [T], lo: usize, hi: usize, k: usize, left: bool) {
            if v.len() >= hi {
                if left {
                    v[lo..hi].rotate_left(k);
                } else {
                    v[lo..hi].rotate_right(k);
                }
            }
        }
        let (old0, new0) = (a * BLOCK, c * BLOCK);
        let map = |k: u32| -> u32 {
            let ku = k as usize;
            if ku < lo || ku >= hi {
                k
            } else if (old0..old0 + BLOCK).contains(&ku) {
                (ku - old0 + new0) as u32
            } else if up {
                k - BLOCK as u32
            } else {
                k + BLOCK as u32
            }
        };
        let b = BLOCK;
        let sp = &mut self.spheres;
        for v in [&mut sp.pos, &mut sp.vel, &mut sp.omega, &mut sp.force, &mut sp.torque] {
            rot(v, lo, hi, b, up);
        }
        for v in [&mut sp.radius, &mut sp.mass_kg, &mut sp.inv_mass, &mut sp.inv_inertia] {
            rot(v, lo, hi, b, up);
        }
        rot(&mut sp.material, lo, hi, b, up);
        rot(&mut sp.body, lo, hi, b, up);
        rot(&mut self.user_of, lo, hi, b, up);
        rot(&mut self.xr, lo, hi, b, up);
        rot(&mut self.own_ft, lo, hi, b, up);
        for v in self.rev_ft.iter_mut() {
            rot(v, lo, hi, b, up);
        }
        rot(&mut self.kick3.0, 3 * lo, 3 * hi, 3 * b, up);
        rot(&mut self.kick3.1, 3 * lo, 3 * hi, 3 * b, up);
        if let Some(cl) = self.clumps.as_mut() {
            for m in cl.members.iter_mut() {
                *m = map(*m);
            }
        }
        // Compressed rows (the list, the wall candidates): rotate the row lengths, sum them again from `lo`.
        fn rows(start: &mut [u32], lo: usize, hi: usize, up: bool) {
            if start.len() > hi {
                let mut len: Vec<u32> = (lo..hi).map(|k| start[k + 1] - start[k]).collect();
                rot(&mut len, 0, hi - lo, BLOCK, up);
                for (k, l) in (lo..hi).zip(len) {
                    start[k + 1] = start[k] + l;
                }
            }
        }
        let nl = &mut self.nl;
        rot(&mut nl.pos_at_build, lo, hi, b, up);
        if nl.start.len() > hi {
            let (s_lo, s_hi) = (nl.start[lo] as usize, nl.start[hi] as usize);
            let pad = (nl.start[old0 + 1] - nl.start[old0]) as usize;
            for j in nl.partner.iter_mut() {
                *j = map(*j);
            }
            rot(&mut nl.partner, s_lo, s_hi, pad, up);
            rot(&mut self.hist, s_lo, s_hi, pad, up);
            rot(&mut self.pair_f, s_lo, s_hi, pad, up);
            rot(&mut self.pair_t, s_lo, s_hi, pad, up);
            rot(&mut self.active, s_lo, s_hi, pad, up);
            rows(&mut nl.start, lo, hi, up);
            let n = self.spheres.len();
            nl.rebuild_reverse(n);
        }
        // The spacer has no wall candidates: only the row lengths move.
        rows(&mut self.wall_cand_start, lo, hi, up);
        self.invalidate_views();
        self.locate_spacer();
        debug_assert_eq!(self.spacer, new0);
    }

    /// Re-orders the storage (the sphere stored at `order[k]` moves to `k`) and moves every per-sphere and
    /// per-slot array with it.
    pub(super) fn reorder(&mut self, order: &[u32]) {
        if order.iter().enumerate().all(|(k, &o)| k == o as usize) {
            self.locate_spacer();
            return;
        }
        let n = order.len();
        let mut inv = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            inv[o as usize] = k as u32;
        }
        self.spheres.permute(order);
        self.refresh_kick3();
        self.refresh_xr();
        self.user_of = order.iter().map(|&o| self.user_of[o as usize]).collect();
        self.locate_spacer();
        if let Some(cl) = self.clumps.as_mut() {
            for m in cl.members.iter_mut() {
                *m = inv[*m as usize];
            }
        }
        let map = self.nl.renumber(order, &inv);
        if !map.is_empty() {
            self.hist = map.iter().map(|&s| self.hist[s as usize]).collect();
            self.pair_f = map.iter().map(|&s| self.pair_f[s as usize]).collect();
            if !self.pair_t.is_empty() {
                self.pair_t = map.iter().map(|&s| self.pair_t[s as usize]).collect();
            }
            self.active = map.iter().map(|&s| self.active[s as usize]).collect();
        }
        if self.wall_cand_start.len() == n + 1 {
            let mut start = Vec::with_capacity(n + 1);
            let mut cand = Vec::with_capacity(self.wall_cand.len());
            let mut hist = Vec::with_capacity(self.wall_cand.len());
            let mut wf = Vec::with_capacity(self.wall_cand.len());
            start.push(0u32);
            for &o in order {
                for c in self.wall_cand_start[o as usize] as usize..self.wall_cand_start[o as usize + 1] as usize {
                    cand.push(self.wall_cand[c]);
                    hist.push(self.wall_hist[c]);
                    wf.push(self.wall_f[c]);
                }
                start.push(cand.len() as u32);
            }
            self.wall_cand_start = start;
            self.wall_cand = cand;
            self.wall_hist = hist;
            self.wall_f = wf;
        }
    }

    /// The storage indices of the spacer block (empty when the scene has none).
    pub(crate) fn spacer_range(&self) -> std::ops::Range<usize> {
        if self.spacer == usize::MAX {
            0..0
        } else {
            self.spacer..self.spacer + BLOCK
        }
    }

    /// The storage indices that hold spheres (all but the spacer block's) that the neighbour list covers.
    pub(crate) fn sphere_indices(&self) -> impl Iterator<Item = usize> + '_ {
        let n = self.nl.start.len().saturating_sub(1);
        let spacer = self.spacer_range();
        (0..n).filter(move |k| !spacer.contains(k))
    }

    /// Gives every array a step writes its free tail ([`TAIL_BYTES`]); after each rebuild and restore.
    pub(crate) fn pad_tails(&mut self) {
        let sp = &mut self.spheres;
        for v in [&mut sp.pos, &mut sp.vel, &mut sp.omega, &mut sp.force, &mut sp.torque, &mut self.wall_f] {
            pad_tail(v);
        }
        for v in [&mut self.pair_f, &mut self.pair_t] {
            pad_tail(v);
        }
        pad_tail(&mut self.xr);
        let [r0, r1] = &mut self.rev_ft;
        for v in [&mut self.own_ft, r0, r1] {
            pad_tail(v);
        }
        pad_tail(&mut self.kick3.0);
        pad_tail(&mut self.kick3.1);
        pad_tail(&mut self.hist);
        pad_tail(&mut self.wall_hist);
        pad_tail(&mut self.active);
        pad_tail(&mut self.partials);
    }

    /// Finds the spacer block in the storage (from `user_of`).
    pub(crate) fn locate_spacer(&mut self) {
        let n_user = self.n_user as u32;
        self.spacer = self.user_of.iter().position(|&u| u >= n_user).unwrap_or(usize::MAX);
        debug_assert!(self.spacer == usize::MAX || self.spacer.is_multiple_of(BLOCK));
    }

    /// Moves the spacer block to the cut that balances the pair kernel's work between the two summation groups
    /// (the cut a scene without a spacer takes: the same blocks of spheres on either side).
    /// Returns the block costs for the storage as it is after the move.
    pub(super) fn place_spacer(&mut self) -> Vec<f64> {
        let cost = self.block_costs();
        if self.spacer == usize::MAX {
            return cost;
        }
        let sb = self.spacer / BLOCK;
        let mut real = cost.clone();
        real.remove(sb);
        let cut = balanced_ranges(&real, 2)[1];
        if cut == sb {
            return cost;
        }
        self.move_spacer(cut);
        // A block's cost depends on its spheres alone, and every block but the spacer's keeps its spheres.
        real.insert(self.spacer / BLOCK, 0.0);
        debug_assert_eq!(real, self.block_costs());
        real
    }

    /// Recomputes [`Self::xr`] from the positions and radii.
    pub(crate) fn refresh_xr(&mut self) {
        let sp = &self.spheres;
        self.xr = sp.pos.iter().zip(&sp.radius).map(|(x, &r)| [x[0], x[1], x[2], r]).collect();
        pad_tail(&mut self.xr);
    }

    /// Recomputes [`Self::slot_owner`] from the neighbour list.
    pub(crate) fn refresh_slot_owner(&mut self) {
        let st = &self.nl.start;
        self.slot_owner.clear();
        for i in 0..st.len().saturating_sub(1) {
            self.slot_owner.extend(std::iter::repeat_n(i as u32, (st[i + 1] - st[i]) as usize));
        }
    }

    /// Recomputes [`Self::kick3`] from the masses and inertias in storage order.
    pub(crate) fn refresh_kick3(&mut self) {
        let h = 0.5 * self.dt_s;
        let sp = &self.spheres;
        let rep3 = |v: &[f64]| v.iter().flat_map(|&a| [h * a; 3]).collect::<Vec<f64>>();
        self.kick3 = (rep3(&sp.inv_mass), rep3(&sp.inv_inertia));
        pad_tail(&mut self.kick3.0);
        pad_tail(&mut self.kick3.1);
    }
}
