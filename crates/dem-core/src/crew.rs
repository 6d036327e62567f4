//! The crew: the scene's pool threads held for the length of a run, each running the same block range in
//! every stage, handed each stage through a spinning epoch counter instead of a fork-join.
//!
//! A stage can also have two parts ([`run_two_if_leading`]): each member signals when it has done its first
//! part, and waits for the others' signals only before the blocks of its second part that need them (the
//! pair kernel and the force gather, whose blocks depend on the other thread's kernel only at the cut).
//!
//! A member that has finished its own blocks of a stage (of a two-part stage: its second-part blocks, once every
//! first part is done) takes the blocks another member has not yet reached, from the end of that member's order
//! ([`Crew::claim`], one atomic swap per block). On a shared host one vCPU is often slowed for seconds at a time
//! (measured here: the same single-thread loop takes 0.64-1.33 s from run to run); the other then takes over the
//! rest of its range instead of waiting. Which thread runs a block changes no result.
//!
//! Why by hand: a DEM step has three short parallel stages (2-50 us each on the benchmark scenes). Rayon's
//! fork-join puts a worker to sleep after about 30 us without work and wakes it through the kernel, which
//! costs 10-40 us on a shared 2-vCPU host, a whole stage; work stealing also moves blocks between cores from stage to
//! stage, so each stage starts with the other core's cache lines. The crew keeps rayon's threads (its helpers
//! are `in_place_scope` jobs on the scene's pool) but keeps them awake and on fixed blocks while a run lasts, which
//! is the one thing a general work-stealing pool cannot promise. No result depends on it: every block is
//! computed by the same code, whichever thread runs it.
use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// One cache line's worth, so that flags written by different threads do not share a line.
#[repr(align(128))]
struct Padded<T>(T);

/// A stage's work: `job(t)` runs the block range of crew member `t`.
type Job = *const (dyn Fn(usize) + Sync);

/// Spins before a waiting thread starts yielding its core (about a millisecond).
const SPINS_BEFORE_YIELD: u32 = 1 << 14;

/// The handoff between the leader (the thread running the step) and the helpers `1..members`.
pub(crate) struct Crew {
    members: usize,
    /// Bumped by the leader to start a stage; the helpers run it once they see the new value.
    epoch: Padded<AtomicU64>,
    /// The stage's job, written by the leader before bumping `epoch` (release) and read by the helpers after
    /// seeing it (acquire).
    job: UnsafeCell<Option<Job>>,
    /// Per helper, the last epoch it finished.
    done: Vec<Padded<AtomicU64>>,
    /// Per member, the last epoch in which it finished the first part of a two-part stage
    /// ([`run_two_if_leading`]).
    halfway: Vec<Padded<AtomicU64>>,
    /// Per block, the last epoch in which a member took it ([`Self::claim`]); grown by the leader between
    /// stages, while no helper reads it.
    claims: UnsafeCell<Vec<Padded<AtomicU64>>>,
    /// Per member, nanoseconds spent waiting for another member (written by that member only).
    waited_ns: Vec<Padded<AtomicU64>>,
    quit: AtomicBool,
    panicked: AtomicBool,
}

/// How long a crew was held and how long each member waited for the others in that time (member 0 is the thread
/// that leads it): the load balance of a run on several threads, as LAMMPS's timing breakdown gives it per rank.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CrewTimes {
    /// Wall time the crew was held (s).
    pub held_s: f64,
    /// Per member, the time spent waiting for another member (s): a helper waiting for the next stage or for
    /// the leader's half of a two-part stage, the leader waiting for the helpers to finish a stage.
    pub waited_s: Vec<f64>,
}

impl CrewTimes {
    /// Adds `other`'s times to these, member by member.
    pub fn add(&mut self, other: &CrewTimes) {
        self.held_s += other.held_s;
        if self.waited_s.len() < other.waited_s.len() {
            self.waited_s.resize(other.waited_s.len(), 0.0);
        }
        for (a, b) in self.waited_s.iter_mut().zip(&other.waited_s) {
            *a += b;
        }
    }

    /// Per member, the share of the held time spent waiting (0 when nothing was held).
    pub fn waiting_fraction(&self) -> Vec<f64> {
        self.waited_s.iter().map(|w| if self.held_s > 0.0 { w / self.held_s } else { 0.0 }).collect()
    }
}

// SAFETY: `job` and the length of `claims` are changed only by the leader while no helper reads them (between
// stages, ordered by `epoch` and `done`), and the job `job` points to is `Sync`.
unsafe impl Sync for Crew {}

/// Spins (then yields) until `ready()`, adding the time to `waited_ns` when it had to wait at all.
fn wait(waited_ns: &AtomicU64, mut ready: impl FnMut() -> bool) {
    if ready() {
        return;
    }
    let t0 = std::time::Instant::now();
    let mut spins = 0u32;
    while !ready() {
        if spins < SPINS_BEFORE_YIELD {
            spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
    let ns = u64::try_from(t0.elapsed().as_nanos()).unwrap_or(u64::MAX);
    waited_ns.store(waited_ns.load(Ordering::Relaxed).saturating_add(ns), Ordering::Relaxed);
}

impl Crew {
    /// A crew of `members` threads (the leader and `members - 1` helpers).
    pub(crate) fn new(members: usize) -> Crew {
        Crew {
            members,
            epoch: Padded(AtomicU64::new(0)),
            job: UnsafeCell::new(None),
            done: (0..members).map(|_| Padded(AtomicU64::new(0))).collect(),
            halfway: (0..members).map(|_| Padded(AtomicU64::new(0))).collect(),
            claims: UnsafeCell::new(Vec::new()),
            waited_ns: (0..members).map(|_| Padded(AtomicU64::new(0))).collect(),
            quit: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
        }
    }

    /// Members, the leader included.
    pub(crate) fn members(&self) -> usize {
        self.members
    }

    /// The loop of helper `t` (1..members): runs each stage's `job(t)` until [`Self::dismiss`].
    pub(crate) fn serve(&self, t: usize) {
        let mut seen = 0u64;
        loop {
            wait(&self.waited_ns[t].0, || {
                self.epoch.0.load(Ordering::Acquire) != seen || self.quit.load(Ordering::Acquire)
            });
            let e = self.epoch.0.load(Ordering::Acquire);
            if e == seen {
                return; // quit with no stage pending
            }
            seen = e;
            // SAFETY: the leader wrote `job` before publishing epoch `e` and does not touch it until every
            // helper reported `e` done; the job outlives that wait (see `run`).
            let job = unsafe { (*self.job.get()).expect("stage published without a job") };
            // SAFETY: as above, the pointee is alive until this helper stores `done`.
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job)(t) }));
            if r.is_err() {
                self.panicked.store(true, Ordering::Release);
            }
            self.done[t].0.store(e, Ordering::Release);
        }
    }

    /// Runs one stage: `job(t)` for every member `t`, the leader taking `t = 0`; returns when all are done.
    pub(crate) fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let e = self.epoch.0.load(Ordering::Relaxed) + 1;
        // SAFETY: no helper reads `job` now (all finished the previous epoch). The pointer's lifetime is erased;
        // it is only dereferenced before the helpers report epoch `e` done, and this function waits for that.
        unsafe {
            let p: *const (dyn Fn(usize) + Sync + '_) = job;
            *self.job.get() = Some(std::mem::transmute::<*const (dyn Fn(usize) + Sync + '_), Job>(p));
        }
        self.epoch.0.store(e, Ordering::Release);
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(0)));
        if mine.is_err() {
            // A helper waiting for the leader inside the stage ([`Self::wait_halfway`]) stops waiting.
            self.panicked.store(true, Ordering::Release);
        }
        for t in 1..self.members {
            wait(&self.waited_ns[0].0, || self.done[t].0.load(Ordering::Acquire) == e);
        }
        // SAFETY: every helper finished epoch `e`; none reads `job` until the next epoch.
        unsafe { *self.job.get() = None };
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if self.panicked.load(Ordering::Acquire) {
            panic!("a dem-core worker thread panicked");
        }
    }

    /// Makes room for the claims of `blocks` blocks (leader only, between stages).
    fn reserve_claims(&self, blocks: usize) {
        // SAFETY: called by the leader before it publishes the stage, while every helper waits for the next epoch
        // and reads no claim.
        let c = unsafe { &mut *self.claims.get() };
        if c.len() < blocks {
            c.resize_with(blocks, || Padded(AtomicU64::new(0)));
        }
    }

    /// Takes block `b` in the current stage for the calling member: `true` for the stage's first caller, `false`
    /// for any later one (called from inside the stage's job, with `b` below the blocks reserved).
    fn claim(&self, b: usize) -> bool {
        let e = self.epoch.0.load(Ordering::Relaxed);
        // SAFETY: the vector is not resized while a stage runs (`reserve_claims`).
        let c = unsafe { &*self.claims.get() };
        c[b].0.swap(e, Ordering::AcqRel) != e
    }

    /// Member `t` has finished the first part of the current stage (called from inside the stage's job).
    fn signal_halfway(&self, t: usize) {
        self.halfway[t].0.store(self.epoch.0.load(Ordering::Relaxed), Ordering::Release);
    }

    /// Whether every member has finished the first part of the current stage (called from inside its job).
    fn all_halfway(&self) -> bool {
        let e = self.epoch.0.load(Ordering::Relaxed);
        self.halfway.iter().all(|h| h.0.load(Ordering::Acquire) == e)
    }

    /// Waits (inside the current stage's job) until every member has finished the stage's first part; `false`
    /// when a member panicked instead (the caller then skips the rest of its part; the stage re-raises).
    fn wait_halfway(&self, t: usize) -> bool {
        wait(&self.waited_ns[t].0, || self.all_halfway() || self.panicked.load(Ordering::Acquire));
        !self.panicked.load(Ordering::Acquire)
    }

    /// Lets the helpers return from [`Self::serve`].
    pub(crate) fn dismiss(&self) {
        self.quit.store(true, Ordering::Release);
    }
}

thread_local! {
    /// The crew this thread leads, with the pool it was made from (null when none).
    static LEADING: std::cell::Cell<(*const Crew, *const rayon::ThreadPool)> =
        const { std::cell::Cell::new((std::ptr::null(), std::ptr::null())) };
}

/// Whether a crew of `members` spinning threads fits on `cores` cores. A crew with more members than cores
/// would spin on the cores its other members need: each stage then waits for the scheduler (measured: 3 threads
/// on this 2-core machine ran the 1k settle 8x slower on a crew than with rayon's sleeping fork-join).
pub(crate) fn crew_fits(members: usize, cores: usize) -> bool {
    members <= cores
}

/// Cores this process may run on ([`std::thread::available_parallelism`]: affinity and cgroup quota), read once.
fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Runs `f` on the calling thread as the leader of a crew of the pool's threads; `members - 1` of the pool's
/// threads serve it until `f` returns (or unwinds). Inside `f`, [`run_if_leading`] on the same pool runs stages
/// on the crew. When the pool has more threads than the process has cores ([`crew_fits`]) it just runs `f`,
/// and the stages go to rayon's fork-join (same results).
pub(crate) fn with_crew<R>(pool: &rayon::ThreadPool, f: impl FnOnce() -> R) -> R {
    with_crew_timed(pool, f).0
}

/// [`with_crew`], also returning how long the crew was held and how long each member waited (None when no crew
/// was made).
pub(crate) fn with_crew_timed<R>(pool: &rayon::ThreadPool, f: impl FnOnce() -> R) -> (R, Option<CrewTimes>) {
    if !crew_fits(pool.current_num_threads(), cores()) {
        return (f(), None);
    }
    let (r, times) = lead_timed(pool, f);
    (r, Some(times))
}

/// [`with_crew`] without the check on cores.
#[cfg(test)]
fn lead<R>(pool: &rayon::ThreadPool, f: impl FnOnce() -> R) -> R {
    lead_timed(pool, f).0
}

/// [`with_crew_timed`] without the check on cores.
fn lead_timed<R>(pool: &rayon::ThreadPool, f: impl FnOnce() -> R) -> (R, CrewTimes) {
    let t0 = std::time::Instant::now();
    let crew = Crew::new(pool.current_num_threads().max(1));
    /// Dismisses the helpers and forgets the crew when `f` ends, also by unwinding.
    struct Lead<'a>(&'a Crew, (*const Crew, *const rayon::ThreadPool));
    impl Drop for Lead<'_> {
        fn drop(&mut self) {
            LEADING.with(|l| l.set(self.1));
            self.0.dismiss();
        }
    }
    let pool_id = pool as *const rayon::ThreadPool;
    let r = pool.in_place_scope(|s| {
        for t in 1..crew.members() {
            let c = &crew;
            s.spawn(move |_| c.serve(t));
        }
        let before = LEADING.with(|l| l.replace((&crew as *const Crew, pool_id)));
        let _lead = Lead(&crew, before);
        f()
    });
    // Every helper has returned (the scope waited for them).
    let times = CrewTimes {
        held_s: t0.elapsed().as_secs_f64(),
        waited_s: crew.waited_ns.iter().map(|w| w.0.load(Ordering::Relaxed) as f64 * 1e-9).collect(),
    };
    (r, times)
}

/// Runs `f(b)` for the blocks `b` of `split[0]..split[last]` on the crew this thread leads on `pool` (member t
/// takes `split[t]..split[t + 1]`, in ascending order), or returns `false` when it leads none there. `split` must
/// have `members + 1` entries.
pub(crate) fn run_if_leading(pool: &rayon::ThreadPool, split: &[usize], f: &(dyn Fn(usize) + Sync)) -> bool {
    let Some(crew) = crew_led_on(pool, split) else { return false };
    crew.reserve_claims(*split.last().unwrap_or(&0));
    crew.run(&|t| {
        for b in member_blocks(split, t) {
            if !crew.claim(b) {
                break;
            }
            f(b);
        }
        for o in others(split, t) {
            for b in member_blocks(split, o).rev() {
                if !crew.claim(b) {
                    break;
                }
                f(b);
            }
        }
    });
    true
}

/// The other members, from `t + 1` on, wrapping.
fn others(split: &[usize], t: usize) -> impl Iterator<Item = usize> {
    let m = split.len() - 1;
    (1..m).map(move |k| (t + k) % m)
}

/// The crew this thread leads on `pool`, if any; `split` must have an entry per member and one more.
fn crew_led_on<'a>(pool: &rayon::ThreadPool, split: &[usize]) -> Option<&'a Crew> {
    let (crew, p) = LEADING.with(|l| l.get());
    if crew.is_null() || !std::ptr::eq(p, pool) {
        return None;
    }
    // SAFETY: `LEADING` holds a crew only while `with_crew` runs its `f` on this thread (reset on return and
    // on unwind), and the crew lives in that call's frame, which outlives every stage run from inside `f`.
    let crew = unsafe { &*crew };
    assert_eq!(split.len(), crew.members() + 1, "one block range per crew member");
    Some(crew)
}

/// Member t's blocks `split[t]..split[t + 1]`, ascending.
///
/// Every member in ascending order: the member below the cut reaches it at the end of a stage, the member above
/// it at the start, never both at once. When both run their blocks at the cut at the same time (the member above
/// the cut in descending order), the hardware prefetchers of the core below, running on past the end of its
/// range, take lines that the other core is writing just then; where the two vCPUs sit far apart that costs a
/// two-thread step a few per cent (docs/PERFORMANCE.md, "Two threads at the cut"; the `adjacent_halves` example
/// shows the effect alone). The scene also keeps a spacer block between the members' ranges
/// (`scene::SPACER_MIN_SPHERES`).
fn member_blocks(split: &[usize], t: usize) -> impl DoubleEndedIterator<Item = usize> + Clone {
    split[t]..split[t + 1]
}

/// A two-part stage on the crew this thread leads on `pool`, in place of two stages: member t runs `first(b)`
/// for the blocks b of `split[t]..split[t + 1]` (ascending), then
/// `second(b)` for the same blocks in the same order, those with `after_all(b)` last and only once every member
/// has finished its `first` blocks; `ready(t)` runs once, as soon as member t sees that (between two of its other
/// blocks, or after waiting), before its `after_all` blocks. Where the second part of a block depends on no other
/// member's first part, a member goes on without waiting, so one hand-off per step is saved and a member that
/// finished its first part early spends the difference on work instead of waiting. Returns `false` when it leads
/// no crew there (run the two parts as two stages then). `split` must have `members + 1` entries.
pub(crate) fn run_two_if_leading(
    pool: &rayon::ThreadPool,
    split: &[usize],
    first: &(dyn Fn(usize) + Sync),
    second: &(dyn Fn(usize) + Sync),
    after_all: &(dyn Fn(usize) -> bool + Sync),
    ready: &(dyn Fn(usize) + Sync),
) -> bool {
    let Some(crew) = crew_led_on(pool, split) else { return false };
    crew.reserve_claims(*split.last().unwrap_or(&0));
    // A member's second part: its blocks that need no other member, then those that do, in its order.
    let second_order = move |t: usize| {
        let own = member_blocks(split, t);
        own.clone().filter(move |&b| !after_all(b)).chain(own.filter(move |&b| after_all(b)))
    };
    crew.run(&|t| {
        member_blocks(split, t).for_each(first);
        crew.signal_halfway(t);
        let mut seen = false;
        let mut mine = second_order(t).peekable();
        while let Some(&b) = mine.peek() {
            if after_all(b) {
                break;
            }
            mine.next();
            if !crew.claim(b) {
                break;
            }
            second(b);
            if !seen && crew.all_halfway() {
                seen = true;
                ready(t);
            }
        }
        if !seen {
            if !crew.wait_halfway(t) {
                return;
            }
            ready(t);
        }
        // The blocks at the cut (unless another member has already reached them), then the others' blocks from
        // the end of their order, every member's first part being done.
        for b in mine.filter(|&b| after_all(b)) {
            if !crew.claim(b) {
                break;
            }
            second(b);
        }
        for o in others(split, t) {
            for b in second_order(o).rev() {
                if !crew.claim(b) {
                    break;
                }
                second(b);
            }
        }
    });
    true
}

/// The number of members of the crew this thread leads on `pool` (0 when none).
pub(crate) fn leading_members(pool: &rayon::ThreadPool) -> usize {
    let (crew, p) = LEADING.with(|l| l.get());
    if crew.is_null() || !std::ptr::eq(p, pool) {
        0
    } else {
        // SAFETY: as in `crew_led_on`.
        unsafe { (*crew).members() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn every_member_runs_every_stage_once() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let hits: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
        let total = lead(&pool, || {
            for _ in 0..1000 {
                assert!(run_if_leading(&pool, &[0, 1, 2, 3], &|b| {
                    hits[b].fetch_add(1, Ordering::Relaxed);
                }));
            }
            leading_members(&pool)
        });
        assert_eq!(leading_members(&pool), 0);
        assert_eq!(total, 3);
        for h in &hits {
            assert_eq!(h.load(Ordering::Relaxed), 1000);
        }
    }

    #[test]
    fn a_two_part_stage_waits_where_told() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let first: Vec<AtomicUsize> = (0..4).map(|_| AtomicUsize::new(0)).collect();
        let seen: Vec<AtomicUsize> = (0..4).map(|_| AtomicUsize::new(0)).collect();
        lead(&pool, || {
            for step in 1..=500 {
                assert!(run_two_if_leading(
                    &pool,
                    &[0, 2, 4],
                    &|b| {
                        first[b].store(step, Ordering::Release);
                    },
                    &|b| {
                        // Blocks 1 and 2 (next to the cut) wait for both members' first parts.
                        let all = (b == 1 || b == 2) && first.iter().all(|f| f.load(Ordering::Acquire) == step);
                        let own = first[b].load(Ordering::Acquire) == step;
                        seen[b].fetch_add(((b == 0 || b == 3 || all) && own) as usize, Ordering::Relaxed);
                    },
                    &|b| b == 1 || b == 2,
                    &|t| {
                        // Runs once both first parts are done.
                        assert!(first.iter().all(|f| f.load(Ordering::Acquire) == step), "member {t} ready early");
                    },
                ));
            }
        });
        for s in &seen {
            assert_eq!(s.load(Ordering::Relaxed), 500);
        }
    }

    /// Runs `stage` on a crew of two in which the leader (member 0) is slow on its first block at every step,
    /// and returns, per block, how many times it ran and how many of those on the helper. The leader stays in
    /// block 0 until blocks 1 and 2 have run in this stage, or for at most 200 ms: a crew that takes over
    /// finishes them meanwhile, however loaded the host (a fixed sleep would fail when the helper is not
    /// scheduled in time); one that does not leaves them for the leader after the wait.
    fn with_slow_leader(
        steps: usize,
        stage: impl Fn(&rayon::ThreadPool, &(dyn Fn(usize) + Sync)),
    ) -> Vec<(usize, usize)> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let runs: Vec<AtomicUsize> = (0..6).map(|_| AtomicUsize::new(0)).collect();
        let on_helper: Vec<AtomicUsize> = (0..6).map(|_| AtomicUsize::new(0)).collect();
        let leader = std::thread::current().id();
        lead(&pool, || {
            for k in 0..steps {
                stage(&pool, &|b| {
                    let mine = std::thread::current().id() == leader;
                    if b == 0 && mine {
                        let t0 = std::time::Instant::now();
                        while (runs[1].load(Ordering::Acquire) <= k || runs[2].load(Ordering::Acquire) <= k)
                            && t0.elapsed() < std::time::Duration::from_millis(200)
                        {
                            std::thread::yield_now();
                        }
                    }
                    on_helper[b].fetch_add(!mine as usize, Ordering::Relaxed);
                    runs[b].fetch_add(1, Ordering::Release);
                });
            }
        });
        runs.iter().zip(&on_helper).map(|(r, h)| (r.load(Ordering::Relaxed), h.load(Ordering::Relaxed))).collect()
    }

    /// Every block ran once per stage; block 0 (where the leader waits) stayed with the leader, and the helper
    /// took blocks 2 and 1 (the end of the leader's order) in at least 90 % of the stages.
    fn assert_taken_over(counts: &[(usize, usize)], steps: usize) {
        for (b, &(runs, _)) in counts.iter().enumerate() {
            assert_eq!(runs, steps, "block {b} ran {runs} times in {steps} stages");
        }
        assert_eq!(counts[0].1, 0);
        assert!(10 * (counts[1].1 + counts[2].1) >= 18 * steps, "{counts:?}");
    }

    #[test]
    fn a_member_takes_over_the_blocks_a_slow_member_has_not_reached() {
        let counts = with_slow_leader(50, |pool, f| {
            assert!(run_if_leading(pool, &[0, 3, 6], f));
        });
        // The leader holds block 0, so the helper (done with blocks 3, 4, 5) takes blocks 2 and 1 from the end
        // of the leader's range.
        assert_taken_over(&counts, 50);
    }

    #[test]
    fn a_member_takes_over_second_parts_only_once_every_first_part_is_done() {
        let first: Vec<AtomicUsize> = (0..6).map(|_| AtomicUsize::new(0)).collect();
        let step = AtomicUsize::new(0);
        let counts = with_slow_leader(50, |pool, f| {
            let s = step.fetch_add(1, Ordering::Relaxed) + 1;
            assert!(run_two_if_leading(
                pool,
                &[0, 3, 6],
                &|b| first[b].store(s, Ordering::Release),
                &|b| {
                    assert!(first.iter().all(|x| x.load(Ordering::Acquire) == s) || (b != 2 && b != 3));
                    assert_eq!(first[b].load(Ordering::Acquire), s, "block {b}: second part before its first");
                    f(b)
                },
                &|b| b == 2 || b == 3,
                &|_| {},
            ));
        });
        // The leader's order is 0, 1 (on its own part), then 2 (at the cut); the helper takes 2 and 1 from the end.
        assert_taken_over(&counts, 50);
    }

    #[test]
    fn a_helper_waiting_for_a_slow_leader_is_timed() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let ((), t) = lead_timed(&pool, || {
            for _ in 0..5 {
                assert!(run_if_leading(&pool, &[0, 1, 2], &|_| {}));
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        });
        assert_eq!(t.waited_s.len(), 2);
        // The helper waits through the leader's five 2 ms sleeps (between stages and before dismissal).
        assert!(t.waited_s[1] >= 0.009 && t.waited_s[1] <= t.held_s, "{t:?}");
        let mut sum = t.clone();
        sum.add(&t);
        assert_eq!(sum.held_s, 2.0 * t.held_s);
        assert_eq!(sum.waiting_fraction(), t.waiting_fraction());
        assert_eq!(CrewTimes::default().waiting_fraction(), Vec::<f64>::new());
    }

    #[test]
    fn a_panic_inside_a_two_part_stage_does_not_hang() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for bad in [0, 1] {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                lead(&pool, || {
                    run_two_if_leading(
                        &pool,
                        &[0, 1, 2],
                        &|b| {
                            if b == bad {
                                panic!("boom");
                            }
                        },
                        &|_| {},
                        &|_| true,
                        &|_| {},
                    )
                })
            }));
            assert!(r.is_err());
        }
    }

    #[test]
    fn no_crew_with_more_threads_than_cores() {
        assert!(crew_fits(2, 2));
        assert!(crew_fits(1, 16));
        assert!(!crew_fits(3, 2));
        // Here: a pool larger than the machine runs `f` without a crew (its stages would go to rayon).
        let pool = rayon::ThreadPoolBuilder::new().num_threads(cores() + 1).build().unwrap();
        assert_eq!(with_crew(&pool, || leading_members(&pool)), 0);
    }

    #[test]
    fn a_panic_in_the_leader_dismisses_the_helpers() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            lead(&pool, || {
                run_if_leading(&pool, &[0, 1, 2], &|b| {
                    if b == 0 {
                        panic!("boom");
                    }
                })
            })
        }));
        assert!(r.is_err());
        // The pool is still usable (the helper returned) and this thread leads no crew.
        assert_eq!(pool.install(|| 1 + 1), 2);
        assert!(!run_if_leading(&pool, &[0, 1, 2], &|_| {}));
    }
}
