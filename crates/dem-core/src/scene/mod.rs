//! The scene: state, the builder that validates it, and the step pipeline.
//!
//! A step runs these stages, in this fixed order (YADE's engine list; the order is fixed by construction, so it
//! cannot be wrong): `NewtonIntegrator` first half (kick + drift, walls advance, clumps move their members) ->
//! `Collider` (neighbour-list rebuild when a sphere moved more than skin/2) -> `InteractionLoop` (pair kernel over
//! the half list, monomorphised over the [`ContactLaw`]) -> `ForceGather` (per-sphere sum of its pair forces in
//! fixed slot order, `WallLoop`, gravity, optional Cundall damping, final kick) -> clump force gather and kick.
//! Stages a scene does not need are not run: no walls, no wall loop; no clumps, no clump stage; the dissipation
//! tally and Cundall damping are compile-time variants of the loops.
//!
//! **Determinism.** All parallel loops run over fixed blocks of `BLOCK` (128) spheres; every block writes only its
//! own spheres and its own slots; block partial sums (energies, wall loads) are reduced in block order. A
//! sphere's force is (own slots + partner side from summation group 0) + partner side from group 1, each part
//! summed in slot order: the two groups are contiguous block ranges chosen from the neighbour list alone (equal
//! pair-kernel work), never from the thread count. On one thread the kernel sums both groups' partner sides as it
//! goes; on two, each thread runs one group and sums its partner side; on more, the gather sums them from the
//! slots, grouped the same way. So the result is bitwise the same for any thread count (`scene/determinism_tests.rs`
//! runs 1, 2 and 3 threads).
//!
//! **Storage.** The spheres are stored sorted in space (every `SORT_INTERVAL_STEPS`, 1000), and a scene of at least
//! `SPACER_MIN_SPHERES` (256) spheres keeps a spacer block, storage that holds no sphere, between the two summation
//! groups, and a free tail after every array a step writes (`TAIL_BYTES`): so that two threads never stream
//! through adjacent memory. Neither changes any result, and no output holds the spacer (only the count
//! [`Scene::neighbour_slots`] includes its slots).
//!
//! **Threads.** [`Scene::run`] and [`Scene::with_crew`] hold the pool's threads as a crew (`crew` module): thread
//! t runs the same block range at every stage and waits for the next stage spinning, instead of a fork-join per
//! stage that lets it fall asleep and moves blocks between cores. A lone [`Scene::step`] runs its stages as
//! rayon parallel loops over single blocks, and so does a scene with more threads than the process has cores
//! (a spinning crew would then take the cores its own members wait for).

use crate::clump::Clumps;
use crate::law::{ContactLaw, CriticalDt};
use crate::material::Material;
use crate::math::V3;
use crate::neighbour::NeighbourList;
use crate::particles::Spheres;
use crate::walls::{Wall, WallLoad, WallShape};

mod builder;
mod clump_stage;
mod collider;
mod gather;
mod integrator;
mod interaction;
mod report;
mod storage;
mod team;
mod wall_loop;

pub use builder::{ClumpSpec, SceneBuilder, SphereSpec};
pub(crate) use report::EnergyLedger;
pub use report::{EnergyReport, StepReport, StopReason, StopReport};
pub use team::Crew;

/// Spheres per parallel block (fixed, so reductions do not depend on the thread count).
pub(crate) const BLOCK: usize = 128;

/// Scenes of at least this many spheres carry a spacer block: [`BLOCK`] storage entries that hold no particle,
/// kept between the two summation groups' spheres (its first index is always the first sphere past group 0's
/// blocks), so that every per-sphere array has 3-6 KiB that no thread touches between the spheres of the two
/// members of a crew of two.
///
/// Why: two cores read-modify-writing adjacent ranges of one array lose time to each other. The hardware
/// prefetchers of the core below the cut run on past the end of its range into lines the other core writes,
/// and those lines then cross between the cores at every stage; a gap of a few KiB removes that (the
/// `adjacent_halves` example; figures in docs/PERFORMANCE.md, "Two threads at the cut").
/// The spacer lies in the storage, not in any result: it is in no block anyone runs (see `block_span`), in no
/// neighbour list, and in no public view; the summation groups and block contents are the ones the scene has
/// without it, so the results are the same bits.
pub(crate) const SPACER_MIN_SPHERES: usize = 2 * BLOCK;

/// Neighbour-list slots of the spacer block (owned by its first entry, which is their partner): the same gap in
/// every per-slot array (1 KiB of activity flags, 24 KiB of pair forces) between the two groups' slots.
pub(crate) const SPACER_SLOTS: usize = 1024;

/// The most worker threads a scene accepts (each is an OS thread; results never depend on the count).
pub const MAX_THREADS: usize = 256;

/// Steps between spatial sorts of the sphere storage (done at the next neighbour rebuild; LAMMPS's default
/// `atom_modify sort 1000`).
pub(crate) const SORT_INTERVAL_STEPS: u64 = 1000;

#[derive(Debug, Clone, Copy, Default)]
struct Partial {
    max_disp2: f64,
    nonfinite: Option<u32>,
    contacts: u32,
    wall_contacts: u32,
    max_ratio: f64,
    ratio_at: (u32, u32, u32),
    damping_w: f64,
    friction_w: f64,
    ke: f64,
    pe: f64,
    wall_power: f64,
    fastest: (f64, u32),
}

/// A raw pointer that blocks share; each block touches only its own indices.
struct Shared<T>(*mut T);
impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Shared<T> {}
// SAFETY: used only to hand disjoint index ranges of one slice to parallel blocks (see each use).
unsafe impl<T: Send> Send for Shared<T> {}
// SAFETY: as above.
unsafe impl<T: Send> Sync for Shared<T> {}
impl<T> Shared<T> {
    fn new(s: &mut [T]) -> Self {
        Shared(s.as_mut_ptr())
    }
    /// # Safety
    /// `lo <= hi`, `hi` in bounds, and no other block may access indices `lo..hi` during the parallel loop.
    #[inline(always)]
    unsafe fn slice<'a>(self, lo: usize, hi: usize) -> &'a mut [T] {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts_mut(self.0.add(lo), hi - lo) }
    }

    /// # Safety
    /// `i` must be in bounds and no other block may access index `i` during the parallel loop.
    #[inline(always)]
    unsafe fn at<'a>(self, i: usize) -> &'a mut T {
        // SAFETY: guaranteed by the caller.
        unsafe { &mut *self.0.add(i) }
    }
}

/// Whether `y` is finite, without a branch: y - y is NaN exactly when y is NaN or infinite.
#[inline(always)]
#[allow(clippy::eq_op)] // y - y is the point.
fn finite_nb(y: f64) -> bool {
    y - y == 0.0
}

/// The storage indices `lo..hi` of block `b` of `n` entries: empty for the spacer block, which starts at
/// `spacer` (`usize::MAX` when the scene has none; [`SPACER_MIN_SPHERES`]).
#[inline(always)]
fn block_span(b: usize, n: usize, spacer: usize) -> (usize, usize) {
    let lo = b * BLOCK;
    if lo == spacer {
        (lo, lo)
    } else {
        (lo, ((b + 1) * BLOCK).min(n))
    }
}

/// A DEM scene with contact law `L`.
pub struct Scene<L: ContactLaw> {
    pub(crate) law: L,
    pub(crate) materials: Vec<Material>,
    pub(crate) spheres: Spheres,
    pub(crate) clumps: Option<Clumps>,
    pub(crate) walls: Vec<Wall>,
    /// Wall contact candidates (walls within r + skin at the last rebuild), per sphere in compressed rows.
    pub(crate) wall_cand_start: Vec<u32>,
    /// Wall index of each candidate.
    pub(crate) wall_cand: Vec<u16>,
    /// Contact history of each wall candidate.
    pub(crate) wall_hist: Vec<L::History>,
    /// Force on the sphere of each wall candidate in the last step (N); meaningful only where in touch.
    pub(crate) wall_f: Vec<V3>,
    /// Largest distance a wall point near the spheres may have travelled since the last rebuild (m).
    pub(crate) wall_travel_m: f64,
    /// Centre of the spheres at the last rebuild (m), for bounds on wall travel.
    pub(crate) wall_ref_c: V3,
    /// Radius about `wall_ref_c` holding every sphere with its radius and a skin at the last rebuild (m).
    pub(crate) wall_ref_r: f64,
    /// Wall shapes the last force evaluation used (to bound edits made through `wall_mut`).
    pub(crate) wall_shape_prev: Vec<WallShape>,
    pub(crate) nl: NeighbourList,
    /// User index (order of addition) of the sphere stored at each position: the storage is sorted spatially
    /// (see [`SORT_INTERVAL_STEPS`]); every public output is in user order.
    pub(crate) user_of: Vec<u32>,
    /// Spheres of the scene (the storage may hold a spacer block more: [`SPACER_MIN_SPHERES`]); user indices
    /// from here on are the spacer's entries.
    pub(crate) n_user: usize,
    /// First storage index of the spacer block, or `usize::MAX` when the scene has none.
    pub(crate) spacer: usize,
    /// The step from which the next neighbour rebuild also sorts the storage.
    pub(crate) next_sort_step: u64,
    /// The spheres in user order, made on demand after each step.
    user_view: std::sync::OnceLock<Spheres>,
    /// The clumps with member indices in user order, made on demand after each step.
    user_clumps: std::sync::OnceLock<Option<Clumps>>,
    pub(crate) hist: Vec<L::History>,
    pub(crate) pair_f: Vec<V3>,
    /// Per slot, the partner's torque (N m); only with friction or rolling (the owner's side is summed in the
    /// pair kernel).
    pub(crate) pair_t: Vec<V3>,
    /// Per slot: whether its force, torque or history may be non-zero (it touched at its last evaluation), so
    /// separated slots cost a one-byte load instead of reading their force and history.
    pub(crate) active: Vec<bool>,
    /// Per sphere, the sum of gravity and its own slots' force and torque, written by the pair kernel and read
    /// by the gather (the gather's summation order, so results do not depend on it).
    own_ft: Vec<[f64; 6]>,
    /// Per block, the scratch list of touching (slot, owner) pairs of the pair kernel.
    touch_scratch: Vec<Vec<[u32; 2]>>,
    /// Per sphere, its position and radius in one 32-byte record (x, y, z, r), written with every position
    /// update (first half-step, clump motion, reorder, restore): pass 1 of the pair kernel reads a partner with
    /// one vector load ([`touch_scan`]).
    xr: Vec<[f64; 4]>,
    /// Per slot, its owner (derived from the list's `start` at every rebuild and restore).
    slot_owner: Vec<u32>,
    /// Per sphere and component, the half-step kick factors h / m and h / I (h = dt / 2), so that the first
    /// half-step runs as element-wise loops over the flattened arrays (SIMD) instead of sphere by sphere;
    /// recomputed after every reorder. The products are the ones the per-sphere form computes, so the same bits.
    kick3: (Vec<f64>, Vec<f64>),
    /// Per summation group and sphere, the partner side of its contacts (force, torque) with owners in that
    /// group, summed by the pair kernel on one or two threads (each thread runs one group, its blocks in
    /// ascending order, on both thread counts). A group's entries for its own
    /// spheres are zero between steps (reset by the gather after reading); those for the other group's spheres
    /// are zeroed by the group's thread at the start of its next pair stage, and both arrays at every neighbour
    /// rebuild. A sphere's force is (own + group 0) + group 1, with the same grouping on every thread count.
    rev_ft: [Vec<[f64; 6]>; 2],
    pub(crate) dt_s: f64,
    pub(crate) gravity: V3,
    pub(crate) cundall: f64,
    pub(crate) step: u64,
    pub(crate) time_s: f64,
    pub(crate) pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    threads: usize,
    partials: Vec<Partial>,
    /// Block ranges of the threads (`threads + 1` block indices), balanced by work at each neighbour rebuild.
    split: Vec<usize>,
    /// The clump stage's block ranges of the threads (`threads + 1` indices of blocks of
    /// [`clump_stage::CLUMP_BLOCK`] clumps; empty blocks without clumps).
    clump_split: Vec<usize>,
    /// Per clump block, what the clump stage found (reduced in block order into `partials[0]`).
    clump_parts: Vec<clump_stage::ClumpPartial>,
    /// First block of the second summation group (see `rev_ft`).
    group_split: usize,
    /// Per summation group, the sphere index range holding every partner of its slots outside its own spheres
    /// (empty when there is none).
    group_reach: [(usize, usize); 2],
    /// Per summation group, the spheres outside it that its slots have as partners (sorted): what its thread
    /// reads from the other thread's spheres, prefetched at the start of each stage on a crew of two.
    group_remote: [Vec<u32>; 2],
    wall_partials: Vec<[f64; 8]>,
    overlap_limit: f64,
    track_dissipation: bool,
    /// R* / r at a wall ([`WallRadius::factor`]).
    wall_r_eff: f64,
    pub(crate) ledger: EnergyLedger,
    pub(crate) stopped: Option<StopReport>,
    critical: CriticalDt,
    pub(crate) last: StepReport,
    crew_times: crate::crew::CrewTimes,
}

impl<L: ContactLaw> Scene<L> {
    /// The user index (order of addition to the builder) of the sphere stored at `internal`.
    #[inline]
    pub(crate) fn user_index(&self, internal: usize) -> usize {
        self.user_of[internal] as usize
    }

    /// The spheres, in user order (the order they were added: free spheres first, then clump members clump by
    /// clump). The engine stores them sorted in space; this is a copy in user order made on the first call
    /// after each step (O(N)), so read it when needed rather than every step of a long run.
    pub fn spheres(&self) -> &Spheres {
        self.user_view.get_or_init(|| {
            let mut v = self.spheres.scattered(&self.user_of);
            v.truncate(self.n_user);
            v
        })
    }

    /// The clumps, if any, with member indices in user order (a copy made on the first call after each step).
    pub fn clumps(&self) -> Option<&Clumps> {
        self.user_clumps
            .get_or_init(|| {
                self.clumps.as_ref().map(|c| {
                    let mut c = c.clone();
                    for m in c.members.iter_mut() {
                        *m = self.user_of[*m as usize];
                    }
                    c
                })
            })
            .as_ref()
    }

    /// Drops the user-order copies (the state changed).
    pub(crate) fn invalidate_views(&mut self) {
        self.user_view.take();
        self.user_clumps.take();
    }

    /// The walls (geometry, motion, last load).
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// A wall, to change its prescribed motion or its geometry between steps. Edits of the geometry are
    /// safe: before the next step the engine bounds how far the edit moved the wall surface near the spheres
    /// and adds it to the wall travel, so the wall candidate lists are rebuilt once it reaches skin/2
    /// (a plate moved by editing `shape` cannot pass through spheres unseen).
    pub fn wall_mut(&mut self, i: usize) -> Option<&mut Wall> {
        self.walls.get_mut(i)
    }

    /// The load on wall `i` during the last step.
    pub fn wall_load(&self, i: usize) -> Option<WallLoad> {
        self.walls.get(i).map(|w| w.load)
    }

    /// Forgets the history of every contact, between spheres and at walls (tangential and rolling springs, a
    /// visco-elastic law's internal state): the state a peer engine starts from when it reads positions and
    /// velocities only. Overlaps, and so the normal elastic forces of the next step, are kept.
    pub fn clear_contact_history(&mut self) {
        self.hist.fill(L::History::default());
        self.wall_hist.fill(L::History::default());
    }

    /// The materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The contact law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Gravity (m/s2).
    pub fn gravity_m_s2(&self) -> V3 {
        self.gravity
    }

    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The critical time-step estimate the builder checked against.
    pub fn critical_dt(&self) -> CriticalDt {
        self.critical
    }

    /// The user index of the sphere at each storage position (the engine sorts its storage spatially every
    /// [`SORT_INTERVAL_STEPS`] steps, at a neighbour rebuild, for memory locality). Entries of
    /// `spheres().len()` and more mark the spacer block, storage that holds no sphere ([`SPACER_MIN_SPHERES`]).
    #[cfg(test)]
    pub(crate) fn storage_order(&self) -> &[u32] {
        &self.user_of
    }

    /// Slots in the neighbour list: the candidate pairs within the skin distance, each stored once (the memory and
    /// the pair-kernel work of a step scale with it; see [`Self::bytes_per_contact`]). With a spacer block
    /// (a scene of 256 spheres or more) its first entry holds 1024 slots with itself as partner, which no step
    /// evaluates, and which this count includes.
    pub fn neighbour_slots(&self) -> usize {
        self.nl.len()
    }

    /// How many times the neighbour list has been built since the scene was (a rebuild follows a displacement
    /// of half the skin distance).
    pub fn neighbour_builds(&self) -> u64 {
        self.nl.builds
    }

    /// The report of the last step.
    pub fn last_report(&self) -> StepReport {
        self.last
    }

    /// Why the run stopped, if it did.
    pub fn stopped(&self) -> Option<StopReport> {
        self.stopped
    }

    /// Bytes stored per neighbour-list slot: partner and reverse index, pair force, the partner's torque (only
    /// with friction or rolling), the law's history and the slot's activity flag.
    pub fn bytes_per_contact(&self) -> usize {
        let torque = if L::TANGENTIAL || L::ROLLING { std::mem::size_of::<V3>() } else { 0 };
        2 * std::mem::size_of::<u32>()
            + std::mem::size_of::<V3>()
            + torque
            + std::mem::size_of::<L::History>()
            + std::mem::size_of::<bool>()
    }

    /// Advances one step and reports. Once a stop was detected, does nothing and returns the stop again.
    ///
    /// On a pool, one step runs its stages as rayon parallel loops over single blocks (a thread that is slow to
    /// wake costs no waiting; the gather then sums the partner sides from the slots); inside [`Self::run`] or
    /// [`Self::with_crew`] the stages go to the crew.
    pub fn step(&mut self) -> StepReport {
        match self.pool.clone() {
            Some(p) if crate::crew::leading_members(&p) == 0 => p.install(|| self.step_here()),
            _ => self.step_here(),
        }
    }

    /// [`Self::step`] on the calling thread (inside [`Self::with_crew`] when there is a pool).
    fn step_here(&mut self) -> StepReport {
        if let Some(s) = self.stopped {
            return StepReport { stop: Some(s), ..self.last };
        }
        self.invalidate_views();
        let dt = self.dt_s;
        self.first_half();
        let max_disp2 = self.partials.iter().map(|p| p.max_disp2).fold(0.0, f64::max);
        let nonfinite = self.partials.iter().find_map(|p| p.nonfinite);
        self.step += 1;
        self.time_s = self.step as f64 * dt;
        if let Some(i) = nonfinite {
            return self.stop_now(StopReason::NonFinite, i as usize);
        }
        let rebuilt = self.nl.needs_rebuild(max_disp2) || 2.0 * self.wall_travel_m > self.nl.skin_m;
        if rebuilt {
            if self.step >= self.next_sort_step {
                self.sort_spheres();
                self.next_sort_step = self.step + SORT_INTERVAL_STEPS;
            }
            self.rebuild_neighbours();
        }
        self.forces_and_final_kick(true);
        let rep = self.reduce(rebuilt, dt);
        self.last = rep;
        rep
    }

    /// Runs up to `n` steps; stops early if a step stops. Returns the last report.
    pub fn run(&mut self, n: u64) -> StepReport {
        self.with_crew(|s| {
            let mut rep = s.last;
            for _ in 0..n {
                rep = s.step_here();
                if rep.stop.is_some() {
                    break;
                }
            }
            rep
        })
    }
}

#[cfg(test)]
mod determinism_tests;
#[cfg(test)]
mod spacer_tests;
