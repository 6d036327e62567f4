//! The thread team: the block ranges of the threads, balanced by the pair kernel's work, and how a stage's
//! blocks are run (alone, on the crew, or as rayon loops).

use super::{block_span, Scene, BLOCK};
use crate::law::ContactLaw;
use crate::math::{dot, sub};

/// Runs `f(b)` for every block `b` of `split[0]..split[last]`: without a pool, in ascending order; on the crew
/// this thread leads, thread `t` takes range `split[t]..split[t + 1]`, in ascending order (so that the two
/// threads of a crew of two never run their blocks at the cut at the same time: `crew::member_blocks`), and a
/// thread done with its range takes the blocks the other has not reached; else as a rayon parallel loop over
/// single blocks. `f` must give the same result whichever
/// thread runs a block and in whatever order: the kernel that sums the partner sides (which needs each group's
/// blocks in turn on one thread) runs here only without a pool, on a crew as the first part of
/// `crew::run_two_if_leading`, where no block changes hands.
pub(super) fn run_blocks(
    pool: Option<&std::sync::Arc<rayon::ThreadPool>>,
    split: &[usize],
    f: impl Fn(usize) + Sync + Send,
) {
    let nb = *split.last().unwrap_or(&0);
    match pool {
        None => (0..nb).for_each(f),
        // Inside a run (`Scene::with_crew`) the crew's member t runs range t at every stage, so a block's spheres
        // and slots stay in one core's cache from stage to stage and step to step; a member that finishes early
        // takes the blocks another has not reached, from the end of that range. A lone step lets rayon share
        // single blocks out (a sleeping thread then costs no wait). Which thread runs a block does not change
        // any result.
        Some(p) => {
            if crate::crew::leading_members(p) + 1 != split.len() || !crate::crew::run_if_leading(p, split, &f) {
                p.install(|| {
                    use rayon::prelude::*;
                    (0..nb).into_par_iter().with_max_len(1).for_each(f)
                });
            }
        }
    }
}

/// `parts + 1` block indices cutting blocks of the given costs into contiguous ranges of about equal cost.
pub(super) fn balanced_ranges(cost: &[f64], parts: usize) -> Vec<usize> {
    let total: f64 = cost.iter().sum();
    let mut cut = vec![0usize];
    let mut acc = 0.0;
    for (b, c) in cost.iter().enumerate() {
        acc += c;
        while cut.len() < parts && acc >= total * cut.len() as f64 / parts as f64 {
            cut.push(b + 1);
        }
    }
    cut.resize(parts + 1, cost.len());
    cut
}

/// The threads of a scene ([`Scene::crew`]).
#[derive(Clone)]
pub struct Crew(Option<std::sync::Arc<rayon::ThreadPool>>);

impl Crew {
    /// Runs `f` with the threads held as a crew, as [`Scene::with_crew`] does: every [`Scene::step`] of a scene
    /// of this team inside `f` runs its stages on the crew. Without threads (one-thread scene), or with more
    /// threads than the process has cores, it just runs `f` (the stages then go to rayon).
    /// While `f` runs, the other threads spin (then yield) waiting for stages: hold the team around stepping
    /// loops, not around long work of another kind. Results do not depend on it.
    pub fn hold<R>(&self, f: impl FnOnce() -> R) -> R {
        match &self.0 {
            Some(p) if crate::crew::leading_members(p) == 0 => crate::crew::with_crew(p, f),
            _ => f(),
        }
    }
}

impl std::fmt::Debug for Crew {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Crew({} threads)", self.0.as_ref().map_or(1, |p| p.current_num_threads()))
    }
}

impl<L: ContactLaw> Scene<L> {
    /// A handle on the scene's threads, to hold them as a crew around a loop that also borrows the scene
    /// ([`Crew::hold`]; what [`Self::with_crew`] does for a closure that gets the scene).
    pub fn crew(&self) -> Crew {
        Crew(self.pool.clone())
    }

    /// Runs `f` with the scene's threads held as a crew (directly without a pool): `f` runs on the calling
    /// thread, the pool's other threads spin waiting for its stages, and each thread runs the same range of blocks
    /// at every stage (`crew` module: no fork-join and no sleeping thread to wake per stage, and each block's
    /// data stays in one core's cache). [`Self::run`] holds the crew for its steps; a driver that steps a scene
    /// in its own loop gets the same by wrapping the loop in this (while `f` runs, the other threads spin, so
    /// keep long serial work outside). Results do not depend on it.
    pub fn with_crew<R>(&mut self, f: impl FnOnce(&mut Self) -> R) -> R {
        match self.pool.clone() {
            Some(p) if crate::crew::leading_members(&p) == 0 => {
                let (r, times) = crate::crew::with_crew_timed(&p, || f(self));
                if let Some(t) = times {
                    self.crew_times.add(&t);
                }
                r
            }
            _ => f(self),
        }
    }

    /// The load balance between this scene's threads: how long its [`Self::run`] and [`Self::with_crew`] calls
    /// held them as a crew since the scene was built, and how long each waited for the others in that time
    /// (member 0 is the calling thread). Empty on one thread, or where the pool has more threads than the
    /// process has cores (no crew is made then). A diagnostic: it does not affect any result.
    pub fn crew_times(&self) -> &crate::crew::CrewTimes {
        &self.crew_times
    }

    /// The pair kernel's work in each block (about 6 units per touching slot at the last rebuild, 1 per slot, 1
    /// per sphere), from the list and the positions at its build; 0 for the spacer block.
    pub(super) fn block_costs(&self) -> Vec<f64> {
        let n = self.spheres.len();
        let nb = self.partials.len();
        let nl = &self.nl;
        let r = &self.spheres.radius;
        let x = &nl.pos_at_build;
        (0..nb)
            .map(|b| {
                let (lo, hi) = block_span(b, n, self.spacer);
                let mut c = 0.0;
                if nl.start.len() == n + 1 && x.len() == n {
                    for i in lo..hi {
                        c += 1.0;
                        for s in nl.start[i] as usize..nl.start[i + 1] as usize {
                            let j = nl.partner[s] as usize;
                            let d = sub(x[i], x[j]);
                            let rs = r[i] + r[j];
                            c += if dot(d, d) < rs * rs { 7.0 } else { 1.0 };
                        }
                    }
                }
                c
            })
            .collect()
    }

    /// The two summation groups and the threads' block ranges, balanced by the pair kernel's work in each block
    /// (about 6 units per touching slot at the last rebuild, 1 per slot, 1 per sphere): recomputed at every
    /// neighbour rebuild and on restore from the list and the positions at its build, so it does not depend on
    /// the thread count.
    pub(crate) fn balance_split(&mut self) {
        let cost = self.block_costs();
        self.balance_split_with(cost);
    }

    /// [`Self::balance_split`] with the block costs given ([`Self::block_costs`]).
    pub(super) fn balance_split_with(&mut self, cost: Vec<f64>) {
        let n = self.spheres.len();
        let nb = self.partials.len();
        let nl = &self.nl;
        // With a spacer block, group 1 starts past it (`place_spacer` put it at the balanced cut).
        self.group_split =
            if self.spacer == usize::MAX { balanced_ranges(&cost, 2)[1] } else { self.spacer / BLOCK + 1 };
        let cut = (self.group_split * BLOCK).min(n);
        self.group_reach = [(0, cut), (cut, n)].map(|(lo, hi)| {
            let mut reach = (usize::MAX, 0);
            if nl.start.len() == n + 1 {
                for &j in &nl.partner[nl.start[lo] as usize..nl.start[hi] as usize] {
                    let j = j as usize;
                    if j < lo || j >= hi {
                        reach = (reach.0.min(j), reach.1.max(j + 1));
                    }
                }
            }
            if reach.0 >= reach.1 {
                (0, 0)
            } else {
                reach
            }
        });
        self.group_remote = [(0, cut), (cut, n)].map(|(lo, hi)| {
            let mut v: Vec<u32> = if nl.start.len() == n + 1 {
                nl.partner[nl.start[lo] as usize..nl.start[hi] as usize]
                    .iter()
                    .copied()
                    .filter(|&j| (j as usize) < lo || j as usize >= hi)
                    .collect()
            } else {
                Vec::new()
            };
            v.sort_unstable();
            v.dedup();
            v
        });
        // Sums beyond a group's own spheres are reset lazily (see `pair_block`): with new groups, start clean.
        for r in self.rev_ft.iter_mut() {
            r.fill([0.0; 6]);
        }
        let nt = self.split.len() - 1;
        self.split = if nt == 2 { vec![0, self.group_split, nb] } else { balanced_ranges(&cost, nt) };
    }
}
