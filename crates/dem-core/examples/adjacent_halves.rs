//! What two threads pay when each streams through its own half of the same arrays (a development measurement,
//! not a benchmark of dem-core; docs/PERFORMANCE.md, "Two threads at the cut").
//!
//! `cargo run --release -p dem-core --example adjacent_halves -- [passes]`
//!
//! Two orders are timed. *Array by array*: each thread runs through its whole half of one array, then the next.
//! *Block by block*, as the crew does: each half is 4 blocks of 3 KiB per array; a thread takes its blocks in
//! ascending order, and for each block every array's slice. The thread below the cut then reaches it at the end of
//! a pass, the one above at the start.
//!
//! Two threads each read-modify-write their half (12 KiB) of 24 arrays, ascending, with a spinning barrier after
//! every pass, as the crew's members do with their blocks of the scene's arrays. Between the two halves of each
//! array lies a gap of G bytes that neither thread touches. With G = 0 the first thread's hardware prefetchers run
//! on past the end of its half into the lines the other thread is writing, and those lines then cross between
//! the cores (figures: docs/PERFORMANCE.md, "Two threads at the cut"). Printed: ns per pass for each gap and
//! order, and for one thread doing both halves. The scene applies this: a spacer block between the two summation
//! groups (`SPACER_MIN_SPHERES` in dem-core's `scene/mod.rs`) and a free tail after every array a step writes.
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

const ARRAYS: usize = 24;
const HALF_BYTES: usize = 12 * 1024;
const HALF: usize = HALF_BYTES / 8;
/// Blocks per half in the block-by-block order.
const BLOCKS: usize = 4;

#[repr(align(128))]
struct Line<T>(T);

/// One array: two halves of `HALF` values with `gap` values between them, the first half starting on a page.
struct Gapped {
    buf: Vec<f64>,
    first: usize,
    gap: usize,
}

impl Gapped {
    fn new(gap: usize) -> Self {
        let buf = vec![0.0; 2 * HALF + gap + 512];
        let first = buf.as_ptr().align_offset(4096).min(511);
        Gapped { buf, first, gap }
    }
    fn half(&self, t: usize) -> *mut f64 {
        let off = self.first + if t == 0 { 0 } else { HALF + self.gap };
        // SAFETY: off + HALF <= buf.len().
        unsafe { self.buf.as_ptr().add(off) as *mut f64 }
    }
}

struct Ptrs(Vec<*mut f64>);
// SAFETY: each thread writes only its own half of every array.
unsafe impl Send for Ptrs {}
unsafe impl Sync for Ptrs {}

fn pass(p: *mut f64) {
    pass_range(p, HALF);
}

fn pass_range(p: *mut f64, len: usize) {
    for i in 0..len {
        // SAFETY: the caller's range, inside its half.
        unsafe { *p.add(i) = *p.add(i) * 0.999_999 + 1e-9 };
    }
}

fn two_threads(gap_bytes: usize, passes: usize, by_block: bool) -> f64 {
    let arrays: Vec<Gapped> = (0..ARRAYS).map(|_| Gapped::new(gap_bytes / 8)).collect();
    let halves: [Ptrs; 2] = [0, 1].map(|t| Ptrs(arrays.iter().map(|a| a.half(t)).collect()));
    let (count, gen) = (Line(AtomicUsize::new(0)), Line(AtomicU64::new(0)));
    let barrier = |g: &mut u64| {
        *g += 1;
        if count.0.fetch_add(1, Ordering::AcqRel) == 1 {
            count.0.store(0, Ordering::Relaxed);
            gen.0.store(*g, Ordering::Release);
        } else {
            while gen.0.load(Ordering::Acquire) < *g {
                std::hint::spin_loop();
            }
        }
    };
    let times: Vec<f64> = std::thread::scope(|s| {
        let hs: Vec<_> = halves
            .iter()
            .map(|h| {
                let barrier = &barrier;
                s.spawn(move || {
                    let mut g = 0;
                    barrier(&mut g);
                    let t0 = Instant::now();
                    for _ in 0..passes {
                        if by_block {
                            for b in 0..BLOCKS {
                                for &p in &h.0 {
                                    // SAFETY: block b of the caller's half.
                                    pass_range(unsafe { p.add(b * HALF / BLOCKS) }, HALF / BLOCKS);
                                }
                            }
                        } else {
                            for &p in &h.0 {
                                pass(p);
                            }
                        }
                        barrier(&mut g);
                    }
                    t0.elapsed().as_secs_f64() * 1e9 / passes as f64
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    times.iter().copied().fold(0.0, f64::max)
}

fn main() {
    let passes: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(20_000);
    let arrays: Vec<Gapped> = (0..ARRAYS).map(|_| Gapped::new(0)).collect();
    let t0 = Instant::now();
    for _ in 0..passes {
        for a in &arrays {
            pass(a.half(0));
            pass(a.half(1));
        }
    }
    println!("one thread, both halves: {:.0} ns per pass", t0.elapsed().as_secs_f64() * 1e9 / passes as f64);
    for gap in [0, 64, 256, 512, 1024, 2048, 4096, 8192] {
        println!(
            "two threads, gap {gap:5} B: array by array {:.0}, block by block {:.0} ns per pass",
            two_threads(gap, passes, false),
            two_threads(gap, passes, true)
        );
    }
}
