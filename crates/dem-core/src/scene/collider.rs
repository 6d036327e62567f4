//! Stage Collider: the neighbour-list rebuild (sphere pairs within the skin, histories carried over) and the
//! wall contact candidates.

use super::{storage::TAIL_BYTES, team::run_blocks, Scene, BLOCK, SPACER_SLOTS};
use crate::law::ContactLaw;
use crate::math::{add, dot, scale, sub};
use crate::neighbour::BuildInput;

impl<L: ContactLaw> Scene<L> {
    /// A neighbour pair whose centres coincide (storage order), if any.
    pub(super) fn coincident_pair(&self) -> Option<(usize, usize)> {
        let (x, r) = (&self.spheres.pos, &self.spheres.radius);
        let nl = &self.nl;
        self.sphere_indices().find_map(|i| {
            (nl.start[i] as usize..nl.start[i + 1] as usize).map(|s| nl.partner[s] as usize).find_map(|j| {
                let d = sub(x[i], x[j]);
                (dot(d, d) <= (1e-12 * (r[i] + r[j])).powi(2)).then_some((i, j))
            })
        })
    }

    pub(super) fn rebuild_neighbours(&mut self) {
        let old_hist = std::mem::take(&mut self.hist);
        // With room for its free tail (`pad_tails`), so that it is not copied again.
        let tail = TAIL_BYTES.div_ceil(std::mem::size_of::<L::History>().max(1));
        let mut new_hist: Vec<L::History> = Vec::with_capacity(old_hist.len() + 64 + tail);
        let body: &[u32] = &self.spheres.body;
        let skip = self.spacer_range();
        let pad = if skip.is_empty() { 0 } else { SPACER_SLOTS };
        let inp =
            BuildInput { pos: &self.spheres.pos, radius: &self.spheres.radius, body, tie: &self.user_of, skip, pad };
        // The owners' lists are found block by block on the scene's threads (the crew, inside a run).
        let (pool, split, nb) = (self.pool.as_ref(), &self.split, self.partials.len());
        self.nl.build_chunked(
            &inp,
            BLOCK,
            |chunks, find| {
                if chunks == nb && split.last() == Some(&nb) {
                    run_blocks(pool, split, find)
                } else {
                    (0..chunks).for_each(find)
                }
            },
            |_, old| {
                new_hist.push(old.map(|o| old_hist[o]).unwrap_or_default());
            },
        );
        self.hist = new_hist;
        self.rebuild_wall_candidates();
        let m = self.nl.len();
        self.pair_f.resize(m, [0.0; 3]);
        if L::TANGENTIAL || L::ROLLING {
            self.pair_t.resize(m, [0.0; 3]);
        }
        // Slots moved: mark all possibly set, so the next evaluation resets the separated ones.
        self.active.clear();
        self.active.resize(m, true);
        let cost = self.place_spacer();
        self.balance_split_with(cost);
        self.refresh_slot_owner();
        self.pad_tails();
    }

    /// Wall candidates: walls within r + skin of each sphere; histories carried over by (sphere, wall).
    pub(super) fn rebuild_wall_candidates(&mut self) {
        let n = self.spheres.len();
        let skin = self.nl.skin_m;
        let old_start = std::mem::take(&mut self.wall_cand_start);
        let old_cand = std::mem::take(&mut self.wall_cand);
        let old_hist = std::mem::take(&mut self.wall_hist);
        self.wall_travel_m = 0.0;
        if self.walls.is_empty() {
            return;
        }
        self.wall_cand_start.reserve(n + 1);
        self.wall_cand_start.push(0);
        let r_max = self.spheres.radius_range().1;
        let spacer = self.spacer_range();
        let real = || self.spheres.pos.iter().enumerate().filter(|(k, _)| !spacer.contains(k)).map(|(_, x)| x);
        let (lo, hi) = real().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), x| {
            ([lo[0].min(x[0]), lo[1].min(x[1]), lo[2].min(x[2])], [hi[0].max(x[0]), hi[1].max(x[1]), hi[2].max(x[2])])
        });
        let c = scale(add(lo, hi), 0.5);
        let reach = real().map(|x| crate::math::norm(sub(*x, c))).fold(0.0, f64::max);
        self.wall_ref_c = c;
        self.wall_ref_r = reach + r_max + skin;
        for k in 0..n {
            if spacer.contains(&k) {
                self.wall_cand_start.push(self.wall_cand.len() as u32);
                continue;
            }
            let x = self.spheres.pos[k];
            let r = self.spheres.radius[k];
            let (os, oe) =
                if k + 1 < old_start.len() { (old_start[k] as usize, old_start[k + 1] as usize) } else { (0, 0) };
            for (w, wall) in self.walls.iter().enumerate() {
                if crate::walls::sphere_wall_near(&wall.shape, x, r, skin) {
                    let h = (os..oe).find(|&c| old_cand[c] as usize == w).map(|c| old_hist[c]).unwrap_or_default();
                    self.wall_cand.push(w as u16);
                    self.wall_hist.push(h);
                }
            }
            self.wall_cand_start.push(self.wall_cand.len() as u32);
        }
        self.wall_f.clear();
        self.wall_f.resize(self.wall_cand.len(), [0.0; 3]);
    }
}
