//! The collider: a cell grid with a Verlet skin producing a half neighbour list (YADE's collider stage, LAMMPS's
//! `neighbor bin`).
//!
//! **Half list, owned by the larger sphere.** A pair (i, j) is stored once, under its *owner*: the sphere with
//! the larger radius (the higher index on a tie). The grid's cell edge is `2 r_min + skin`, and an owner i
//! searches `ceil((2 r_i + skin) / edge)` cells in each direction for partners no larger than itself. A small
//! sphere therefore searches only its 27 neighbouring cells, and only the (few) large spheres search wide: for a
//! binary mixture of size ratio q = r_small / r_large the work per rebuild is about
//! `N_small * 27 * n_cell + N_large * (2/q + 1)^3 * n_cell` candidate checks (n_cell = spheres per cell, < 1 for
//! the small cell edge), which stays linear in N down to q = 0.1, and remains correct (but with the large
//! spheres' searches growing as 1/q^3) down to q = 0.01. The total number of cells is capped at 8 N + 64
//! (the edge grows when the box is very sparse), so memory stays O(N).
//!
//! The list is rebuilt when any sphere has moved more than skin/2 since the last build, which guarantees that no
//! pair closer than contact is missed. Contact histories are keyed by (owner, partner) and carried over.
//!
//! For the deterministic gather each sphere also gets the list of slots where it is the partner (`rev_*`),
//! in ascending slot order, so force accumulation order never depends on the thread count.

use crate::math::V3;

/// A half neighbour list in compressed-row form, plus its reverse index.
#[derive(Debug, Clone, Default)]
pub(crate) struct NeighbourList {
    /// Skin distance (m).
    pub(crate) skin_m: f64,
    /// `start[i]..start[i+1]` are the slots owned by sphere i.
    pub(crate) start: Vec<u32>,
    /// Partner of each slot.
    pub(crate) partner: Vec<u32>,
    /// `rev_start[k]..rev_start[k+1]` index `rev_slot`: the slots whose partner is k, ascending.
    pub(crate) rev_start: Vec<u32>,
    /// Slots where a sphere is the partner.
    pub(crate) rev_slot: Vec<u32>,
    /// Positions at the last build.
    pub(crate) pos_at_build: Vec<V3>,
    /// Number of builds so far.
    pub(crate) builds: u64,
    // Scratch, kept to avoid allocation.
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    sphere_cell: Vec<u32>,
    old_start: Vec<u32>,
    old_partner: Vec<u32>,
}

/// Parameters of one build.
pub(crate) struct BuildInput<'a> {
    /// Positions.
    pub(crate) pos: &'a [V3],
    /// Radii.
    pub(crate) radius: &'a [f64],
    /// Clump index per sphere (empty for a sphere-only scene): members of one clump never interact.
    pub(crate) body: &'a [u32],
    /// Tie-break key for ownership between equal radii (the user's sphere index, so that ownership, and with
    /// it the sign convention of every history, does not change when the storage is re-ordered); empty: the
    /// storage index.
    pub(crate) tie: &'a [u32],
    /// Storage indices that hold no particle (the scene's spacer block): they get no slots, are nobody's
    /// partner and do not count in the grid's extent.
    pub(crate) skip: std::ops::Range<usize>,
    /// Slots given to the first skipped index, each with that index as its own partner: storage between the
    /// slots of the spheres before and after the skipped ones (the scene's spacer slots; nothing evaluates them).
    pub(crate) pad: usize,
}

/// The cell grid of a build: lower corner, cells per axis, inverse edge.
struct Grid {
    lo: V3,
    dims: [usize; 3],
    inv: f64,
}

impl Grid {
    /// Edge `2 r_min + skin`, grown until there are at most 8 n + 64 cells.
    fn new(pos: &[V3], skip: std::ops::Range<usize>, r_min: f64, skin: f64) -> Grid {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let kept = pos.len() - skip.len().min(pos.len());
        for (_, p) in pos.iter().enumerate().filter(|(k, _)| !skip.contains(k)) {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        let mut edge = 2.0 * r_min + skin;
        let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let max_cells = (8 * kept + 64) as f64;
        loop {
            let cells: f64 = ext.iter().map(|e| (e / edge).floor() + 1.0).product();
            if cells <= max_cells {
                break;
            }
            edge *= 1.25;
        }
        let dims = [(ext[0] / edge) as usize + 1, (ext[1] / edge) as usize + 1, (ext[2] / edge) as usize + 1];
        Grid { lo, dims, inv: 1.0 / edge }
    }

    #[inline]
    fn cell(&self, p: &V3) -> [usize; 3] {
        [
            (((p[0] - self.lo[0]) * self.inv) as usize).min(self.dims[0] - 1),
            (((p[1] - self.lo[1]) * self.inv) as usize).min(self.dims[1] - 1),
            (((p[2] - self.lo[2]) * self.inv) as usize).min(self.dims[2] - 1),
        ]
    }

    fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }
}

/// A spatial order of the spheres (LAMMPS `atom_modify sort`): the storage index of the sphere to put at each
/// position, sorted by cell of the neighbour grid (the axis with the most cells first, then the next), ties by
/// storage index, so the result is deterministic. Spheres close in space end up close in memory.
pub(crate) fn spatial_order(pos: &[V3], radius: &[f64], skin: f64) -> Vec<u32> {
    let n = pos.len();
    if n == 0 {
        return Vec::new();
    }
    let r_min = radius.iter().fold(f64::INFINITY, |a, &r| a.min(r));
    let g = Grid::new(pos, 0..0, r_min, skin);
    let mut count = vec![0u32; g.len() + 1];
    // The axis with the most cells varies slowest: a contiguous range of the order (a thread's blocks) is then
    // a slab across the longest extent, the one with the smallest cut (LAMMPS's `processors` grid makes the
    // same choice for two ranks). Ties go to the higher axis (z on a cube).
    let mut axes = [0usize, 1, 2];
    axes.sort_by_key(|&a| (g.dims[a], a));
    let [a0, a1, a2] = axes;
    let cells: Vec<u32> = pos
        .iter()
        .map(|p| {
            let c = g.cell(p);
            ((c[a2] * g.dims[a1] + c[a1]) * g.dims[a0] + c[a0]) as u32
        })
        .collect();
    for &c in &cells {
        count[c as usize + 1] += 1;
    }
    for k in 0..g.len() {
        count[k + 1] += count[k];
    }
    let mut order = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        order[count[c as usize] as usize] = i as u32;
        count[c as usize] += 1;
    }
    order
}

impl NeighbourList {
    /// An empty list with skin `skin_m`.
    pub fn new(skin_m: f64) -> Self {
        NeighbourList { skin_m, ..Default::default() }
    }

    /// Number of slots (candidate pairs).
    pub fn len(&self) -> usize {
        self.partner.len()
    }

    /// Whether any sphere moved more than skin/2 since the last build (given the squared maximum displacement).
    pub fn needs_rebuild(&self, max_disp2: f64) -> bool {
        self.start.is_empty() || 4.0 * max_disp2 > self.skin_m * self.skin_m
    }

    /// Rebuilds the list; `carry` is called as `carry(new_slot, old_slot)` for every pair present before, so the
    /// caller can move its per-slot history (slots not carried must be reset by the caller). Serial: the scene
    /// calls [`Self::build_chunked`] on its threads; the tests compare the two.
    #[cfg(test)]
    pub fn build(&mut self, inp: &BuildInput, carry: impl FnMut(usize, Option<usize>)) {
        self.build_chunked(inp, usize::MAX, |nc, f| (0..nc).for_each(f), carry)
    }

    /// [`Self::build`] with the owners' partner lists found in chunks of `chunk` owners by `run(chunks, f)`,
    /// which must call `f(c)` once for every chunk `c < chunks`, in any order and on any threads (the scene runs
    /// them on its threads). The list is the same whatever the chunking and the order.
    pub fn build_chunked(
        &mut self,
        inp: &BuildInput,
        chunk: usize,
        run: impl FnOnce(usize, &(dyn Fn(usize) + Sync)),
        mut carry: impl FnMut(usize, Option<usize>),
    ) {
        let n = inp.pos.len();
        std::mem::swap(&mut self.start, &mut self.old_start);
        std::mem::swap(&mut self.partner, &mut self.old_partner);
        self.start.clear();
        self.partner.clear();
        if n == 0 {
            self.start.push(0);
            return;
        }
        let r_min = inp.radius.iter().fold(f64::INFINITY, |a, &r| a.min(r));
        let skin = self.skin_m;
        let skip = inp.skip.clone();
        let grid = Grid::new(inp.pos, skip.clone(), r_min, skin);
        let (dims, inv) = (grid.dims, grid.inv);
        let ncell = grid.len();
        let cell_of = |p: &V3| grid.cell(p);
        // Counting sort of spheres into cells.
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.sphere_cell.clear();
        for (i, p) in inp.pos.iter().enumerate() {
            if skip.contains(&i) {
                self.sphere_cell.push(u32::MAX);
                continue;
            }
            let c = cell_of(p);
            let id = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
            self.sphere_cell.push(id as u32);
            self.cell_start[id + 1] += 1;
        }
        for k in 0..ncell {
            self.cell_start[k + 1] += self.cell_start[k];
        }
        self.cell_items.clear();
        self.cell_items.resize(n - skip.len().min(n), 0);
        {
            let mut fill: Vec<u32> = self.cell_start[..ncell].to_vec();
            for (i, &c) in self.sphere_cell.iter().enumerate() {
                if c == u32::MAX {
                    continue;
                }
                self.cell_items[fill[c as usize] as usize] = i as u32;
                fill[c as usize] += 1;
            }
        }
        let has_body = !inp.body.is_empty();
        let tie = |k: usize| if inp.tie.is_empty() { k as u32 } else { inp.tie[k] };
        let chunk = chunk.clamp(1, n);
        let chunks = n.div_ceil(chunk);
        /// One chunk's owners: their partners (each owner's sorted), counts, and each new slot's old slot + 1
        /// (0: new pair).
        #[derive(Default)]
        struct Found {
            partner: Vec<u32>,
            count: Vec<u32>,
            old: Vec<u32>,
        }
        let found: Vec<std::sync::Mutex<Found>> = (0..chunks).map(|_| Default::default()).collect();
        let (cell_start, cell_items) = (&self.cell_start, &self.cell_items);
        let (old_start, old_partner) = (&self.old_start, &self.old_partner);
        let find = |c: usize| {
            let mut out = Found::default();
            let mut scratch: Vec<u32> = Vec::with_capacity(64);
            for i in c * chunk..((c + 1) * chunk).min(n) {
                if skip.contains(&i) {
                    let pad = if i == skip.start { inp.pad } else { 0 };
                    out.partner.extend(std::iter::repeat_n(i as u32, pad));
                    out.old.extend(std::iter::repeat_n(0, pad));
                    out.count.push(pad as u32);
                    continue;
                }
                let pi = inp.pos[i];
                let ri = inp.radius[i];
                let reach = ((2.0 * ri + skin) * inv).ceil() as isize;
                let ci = cell_of(&pi);
                let ti = tie(i);
                let body_i = if has_body { inp.body[i] } else { crate::particles::FREE };
                scratch.clear();
                let rng = |c: usize, d: usize| -> (usize, usize) {
                    let a = (c as isize - reach).max(0) as usize;
                    let b = ((c as isize + reach) as usize).min(d - 1);
                    (a, b)
                };
                let (x0, x1) = rng(ci[0], dims[0]);
                let (y0, y1) = rng(ci[1], dims[1]);
                let (z0, z1) = rng(ci[2], dims[2]);
                for cz in z0..=z1 {
                    for cy in y0..=y1 {
                        let row = (cz * dims[1] + cy) * dims[0];
                        let a = cell_start[row + x0] as usize;
                        let b = cell_start[row + x1 + 1] as usize;
                        // Branch-free: in a dense bed about half the candidates fail the ownership test and
                        // most of the rest the distance test, each about as often as not, so branches on them
                        // would mispredict at nearly every candidate. Every candidate is written at the end of
                        // the list, which grows only by those kept.
                        let items = &cell_items[a..b];
                        scratch.reserve(items.len());
                        let mut len = scratch.len();
                        let base = scratch.as_mut_ptr();
                        for &j in items {
                            let ju = j as usize;
                            let rj = inp.radius[ju];
                            let owns = (rj < ri) | ((rj == ri) & (tie(ju) > ti));
                            let other_body = !has_body || body_i == crate::particles::FREE || body_i != inp.body[ju];
                            let pj = inp.pos[ju];
                            let d = [pi[0] - pj[0], pi[1] - pj[1], pi[2] - pj[2]];
                            let cut = ri + rj + skin;
                            let near = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < cut * cut;
                            // SAFETY: `len` < the length before this row + `items.len()` <= the capacity.
                            unsafe { base.add(len).write(j) };
                            len += (owns & other_body & near) as usize;
                        }
                        // SAFETY: the first `len` entries are initialised (written above or before).
                        unsafe { scratch.set_len(len) };
                    }
                }
                scratch.sort_unstable();
                // Carry history: both old and new partner lists of i are sorted, so merge.
                let (os, oe) =
                    if i + 1 < old_start.len() { (old_start[i] as usize, old_start[i + 1] as usize) } else { (0, 0) };
                let mut o = os;
                for &j in &scratch {
                    while o < oe && old_partner[o] < j {
                        o += 1;
                    }
                    out.old.push(if o < oe && old_partner[o] == j { o as u32 + 1 } else { 0 });
                }
                out.partner.extend_from_slice(&scratch);
                out.count.push(scratch.len() as u32);
            }
            *found[c].lock().unwrap_or_else(|e| e.into_inner()) = out;
        };
        run(chunks, &find);
        self.start.push(0);
        for f in found {
            let f = f.into_inner().unwrap_or_else(|e| e.into_inner());
            let base = self.partner.len();
            for (k, &o) in f.old.iter().enumerate() {
                carry(base + k, o.checked_sub(1).map(|o| o as usize));
            }
            self.partner.extend_from_slice(&f.partner);
            let mut at = base as u32;
            for c in f.count {
                at += c;
                self.start.push(at);
            }
        }
        self.build_reverse(n);
        self.pos_at_build.clear();
        self.pos_at_build.extend_from_slice(inp.pos);
        self.builds += 1;
    }

    /// Restores a list from a checkpoint (the reverse index is recomputed).
    pub(crate) fn restore(&mut self, start: Vec<u32>, partner: Vec<u32>, pos_at_build: Vec<V3>, builds: u64) {
        let n = start.len().saturating_sub(1);
        self.start = start;
        self.partner = partner;
        self.pos_at_build = pos_at_build;
        self.builds = builds;
        self.build_reverse(n);
    }

    /// Renumbers the spheres: the sphere stored at `order[k]` moves to `k` (`inv` is the inverse). Each owner
    /// keeps its pairs, re-sorted by the partners' new indices. Returns, for each new slot, its old slot, so
    /// the caller can move per-slot data.
    pub(crate) fn renumber(&mut self, order: &[u32], inv: &[u32]) -> Vec<u32> {
        let n = order.len();
        if self.start.len() != n + 1 {
            return Vec::new();
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut partner = Vec::with_capacity(self.partner.len());
        let mut map = Vec::with_capacity(self.partner.len());
        let mut row: Vec<(u32, u32)> = Vec::with_capacity(64);
        start.push(0);
        for &o in order {
            let o = o as usize;
            row.clear();
            for s in self.start[o]..self.start[o + 1] {
                row.push((inv[self.partner[s as usize] as usize], s));
            }
            row.sort_unstable();
            for &(j, s) in &row {
                partner.push(j);
                map.push(s);
            }
            start.push(partner.len() as u32);
        }
        self.start = start;
        self.partner = partner;
        if self.pos_at_build.len() == n {
            self.pos_at_build = order.iter().map(|&o| self.pos_at_build[o as usize]).collect();
        }
        self.build_reverse(n);
        map
    }

    /// Recomputes the reverse index after the caller changed `start` and `partner` in place.
    pub(crate) fn rebuild_reverse(&mut self, n: usize) {
        self.build_reverse(n);
    }

    /// The reverse index (`rev_start`, `rev_slot`) of the current list.
    fn build_reverse(&mut self, n: usize) {
        self.rev_start.clear();
        self.rev_start.resize(n + 1, 0);
        for &j in &self.partner {
            self.rev_start[j as usize + 1] += 1;
        }
        for k in 0..n {
            self.rev_start[k + 1] += self.rev_start[k];
        }
        self.rev_slot.clear();
        self.rev_slot.resize(self.partner.len(), 0);
        let mut fill: Vec<u32> = self.rev_start[..n].to_vec();
        for (s, &j) in self.partner.iter().enumerate() {
            self.rev_slot[fill[j as usize] as usize] = s as u32;
            fill[j as usize] += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute(pos: &[V3], rad: &[f64], skin: f64) -> Vec<(u32, u32)> {
        let mut v = vec![];
        for i in 0..pos.len() {
            for j in 0..pos.len() {
                let owner = rad[j] < rad[i] || (rad[j] == rad[i] && j > i);
                if !owner {
                    continue;
                }
                let d: f64 = (0..3).map(|c| (pos[i][c] - pos[j][c]).powi(2)).sum::<f64>();
                let cut = rad[i] + rad[j] + skin;
                if d < cut * cut {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v.sort();
        v
    }

    /// Skipped entries (the scene's spacer) get only their pad slots, are nobody's partner and do not change
    /// the list of the others, even where they sit among them.
    #[test]
    fn skipped_entries_are_left_out_of_the_list() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
        let n = 300;
        let mut pos: Vec<V3> = (0..n).map(|_| std::array::from_fn(|_| rng.random::<f64>() * 0.03)).collect();
        let rad: Vec<f64> = (0..n).map(|_| 0.001 + 0.002 * rng.random::<f64>()).collect();
        let skip = 128..256;
        // The skipped entries sit on top of kept spheres (and one far away, which must not widen the grid).
        for k in skip.clone() {
            pos[k] = pos[k % 100];
        }
        pos[200] = [1e3, 1e3, 1e3];
        let kept: Vec<usize> = (0..n).filter(|k| !skip.contains(k)).collect();
        let kpos: Vec<V3> = kept.iter().map(|&k| pos[k]).collect();
        let krad: Vec<f64> = kept.iter().map(|&k| rad[k]).collect();
        let mut full = NeighbourList::new(0.001);
        let pad = 9;
        full.build(&BuildInput { pos: &pos, radius: &rad, body: &[], tie: &[], skip: skip.clone(), pad }, |_, _| {});
        let pairs: Vec<(u32, u32)> = (0..n)
            .filter(|k| !skip.contains(k))
            .flat_map(|i| {
                let full = &full;
                (full.start[i]..full.start[i + 1]).map(move |s| (i as u32, full.partner[s as usize]))
            })
            .collect();
        let expect: Vec<(u32, u32)> = brute(&kpos, &krad, 0.001)
            .into_iter()
            .map(|(i, j)| (kept[i as usize] as u32, kept[j as usize] as u32))
            .collect();
        let mut got = pairs.clone();
        got.sort();
        assert_eq!(got, expect);
        for k in skip.clone() {
            let row = &full.partner[full.start[k] as usize..full.start[k + 1] as usize];
            let want = if k == skip.start { pad } else { 0 };
            assert!(row.len() == want && row.iter().all(|&j| j as usize == k), "entry {k}: {row:?}");
        }
        assert_eq!(full.len(), expect.len() + pad);
    }

    #[test]
    fn chunked_builds_equal_the_serial_build_in_any_order() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let pos: Vec<V3> = (0..700).map(|_| std::array::from_fn(|_| rng.random::<f64>() * 0.05)).collect();
        let rad: Vec<f64> = (0..700).map(|_| 0.001 + 0.002 * rng.random::<f64>()).collect();
        let inp = BuildInput { pos: &pos, radius: &rad, body: &[], tie: &[], skip: 0..0, pad: 0 };
        let mut serial = NeighbourList::new(0.001);
        serial.build(&inp, |_, _| {});
        // A second build, moved a little, carries histories: compare the carry maps too.
        let moved: Vec<V3> = pos.iter().map(|p| [p[0] + 1e-4, p[1], p[2] - 1e-4]).collect();
        let inp2 = BuildInput { pos: &moved, radius: &rad, body: &[], tie: &[], skip: 0..0, pad: 0 };
        let mut carry_serial = vec![];
        let mut a = serial.clone();
        a.build(&inp2, |s, o| carry_serial.push((s, o)));
        for chunk in [1, 7, 128, 699, 700, 5000] {
            let mut b = serial.clone();
            let mut carry = vec![];
            // Chunks found in reverse order, as another thread might.
            b.build_chunked(&inp2, chunk, |nc, f| (0..nc).rev().for_each(f), |s, o| carry.push((s, o)));
            assert_eq!(
                (&b.start, &b.partner, &b.rev_start, &b.rev_slot),
                (&a.start, &a.partner, &a.rev_start, &a.rev_slot)
            );
            assert_eq!(carry, carry_serial, "chunk {chunk}");
        }
        assert!(carry_serial.iter().any(|c| c.1.is_some()) && !a.partner.is_empty());
    }

    #[test]
    fn matches_brute_force_for_size_ratio_0_01() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut pos = vec![];
        let mut rad = vec![];
        for k in 0..400 {
            pos.push([rng.random::<f64>() * 0.2, rng.random::<f64>() * 0.2, rng.random::<f64>() * 0.2]);
            rad.push(if k % 50 == 0 { 0.05 } else { 0.0005 + 0.002 * rng.random::<f64>() });
        }
        let mut nl = NeighbourList::new(0.001);
        nl.build(&BuildInput { pos: &pos, radius: &rad, body: &[], tie: &[], skip: 0..0, pad: 0 }, |_, _| {});
        let mut got = vec![];
        for i in 0..pos.len() {
            for s in nl.start[i]..nl.start[i + 1] {
                got.push((i as u32, nl.partner[s as usize]));
            }
        }
        got.sort();
        assert_eq!(got, brute(&pos, &rad, 0.001));
        // Reverse index lists every slot exactly once.
        let mut seen = vec![0u8; nl.len()];
        for k in 0..pos.len() {
            for &s in &nl.rev_slot[nl.rev_start[k] as usize..nl.rev_start[k + 1] as usize] {
                assert_eq!(nl.partner[s as usize] as usize, k);
                seen[s as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
    }
}
