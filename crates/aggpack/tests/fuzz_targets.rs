//! The fuzzer of the targets of `aggpack::fuzz`: a mutation fuzzer on stable Rust, without coverage
//! instrumentation. Each target starts from its seed corpus `fixtures/fuzz/corpus/<target>/` and the inputs
//! that once crashed it, `fixtures/fuzz/regressions/<target>/`; it then runs mutants of its corpus (bit flips,
//! byte changes, insertions of tokens that parsers trip on, deletions, duplications, splices of two inputs,
//! truncations, numbers replaced by extreme ones) and keeps a mutant whose [`aggpack::fuzz::Outcome`] no
//! earlier input had, so that it walks deeper into each parser's paths of acceptance and refusal.
//!
//! A panic, a hang (an input running longer than the time limit) or an allocation that would take the heap
//! past the memory limit is a crash: a panic is caught, its input saved and the test fails at the end; a hang
//! or an allocation over the limit stops the process, with the input left in `current-<target>`.
//!
//! `cargo test` runs a fixed number of mutants per target from a fixed seed (the counts below, or
//! `AGGPACK_FUZZ_EXECUTIONS`). `cargo xtask fuzz` runs one target per process for a given time instead, with
//! these variables (docs/fuzzing.md):
//! - `AGGPACK_FUZZ_SECONDS`: run each target this long instead of a fixed number of mutants;
//! - `AGGPACK_FUZZ_DIR`: the folder of the working corpus (`corpus/<target>/`, kept between runs), the
//!   crashing inputs (`artifacts/<target>/`) and the input being run (`current-<target>`); default
//!   `fuzz/` in the test's temporary folder;
//! - `AGGPACK_FUZZ_SEED` (default 1), `AGGPACK_FUZZ_TIMEOUT_S` (default 60), `AGGPACK_FUZZ_MEMORY_MB` (default
//!   2048: the heap of the whole process).
//!
//! Each target prints one line `fuzz-report {json}`: executions, seconds (wall and CPU), distinct outcomes,
//! corpus size, crashes.

use rand::{Rng, SeedableRng};
use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::HashSet;
use std::io::{Seek as _, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, Once};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------------------
// The memory limit: the heap of the process, counted by a global allocator.

/// The system allocator, refusing an allocation that would take the live heap past [`LIMIT_BYTES`].
struct Limited;

static LIVE_BYTES: AtomicUsize = AtomicUsize::new(0);
static LIMIT_BYTES: AtomicUsize = AtomicUsize::new(usize::MAX);
static REFUSED: AtomicBool = AtomicBool::new(false);

/// Whether `more` bytes fit under the limit; says why not on stderr, without allocating.
fn fits(more: usize) -> bool {
    let live = LIVE_BYTES.load(Ordering::Relaxed);
    let limit = LIMIT_BYTES.load(Ordering::Relaxed);
    if live.saturating_add(more) <= limit {
        return true;
    }
    if !REFUSED.swap(true, Ordering::Relaxed) {
        let mut buf = [0u8; 256];
        let mut w = &mut buf[..];
        let _ = writeln!(
            w,
            "fuzz: an allocation of {more} bytes would take the heap from {live} past the limit of {limit} bytes \
             (AGGPACK_FUZZ_MEMORY_MB); the input being run is in current-<target>"
        );
        let left = w.len();
        let _ = std::io::stderr().write_all(&buf[..buf.len() - left]);
    }
    false
}

// SAFETY: every call is passed to the system allocator unchanged; the counter only decides whether to pass it.
unsafe impl GlobalAlloc for Limited {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !fits(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: the caller's layout, as `GlobalAlloc::alloc` requires.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !fits(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: as in `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator with this layout.
        unsafe { System.dealloc(ptr, layout) };
        LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() && !fits(new_size - layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: `ptr` came from this allocator with this layout; `new_size` is the caller's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE_BYTES.fetch_add(new_size, Ordering::Relaxed);
            LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Limited = Limited;

// ---------------------------------------------------------------------------------------------------------
// Settings.

fn env<T: std::str::FromStr>(name: &str) -> Option<T> {
    let v = std::env::var(name).ok()?;
    Some(v.parse().unwrap_or_else(|_| panic!("{name} = {v:?} is not a valid value")))
}

/// How long each target runs.
#[derive(Clone, Copy)]
enum Budget {
    Executions(u64),
    Seconds(f64),
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn work_dir() -> PathBuf {
    std::env::var_os("AGGPACK_FUZZ_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz"))
}

/// CPU seconds the process has used (user and system), where the platform says.
fn cpu_seconds() -> Option<f64> {
    #[cfg(unix)]
    {
        // SAFETY: `getrusage` writes into the zeroed struct it is given and reads nothing else.
        let mut u: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: as above; `u` lives for the call.
        if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } == 0 {
            let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
            return Some(s(u.ru_utime) + s(u.ru_stime));
        }
    }
    None
}

fn timeout() -> Duration {
    Duration::from_secs_f64(env("AGGPACK_FUZZ_TIMEOUT_S").unwrap_or(60.0))
}

/// Sets the memory limit once per process.
fn set_limit() {
    static SET: Once = Once::new();
    SET.call_once(|| {
        let mb: usize = env("AGGPACK_FUZZ_MEMORY_MB").unwrap_or(2048);
        LIMIT_BYTES.store(mb.saturating_mul(1 << 20), Ordering::Relaxed);
    });
}

// ---------------------------------------------------------------------------------------------------------
// Panics and hangs.

thread_local! {
    /// While a target runs on this thread: the message and place of its panic, kept instead of printed.
    static CAUGHT: std::cell::RefCell<Option<Option<String>>> = const { std::cell::RefCell::new(None) };
}

/// A panic hook that keeps a fuzzed input's panic (message and place) for the fuzzer, and prints any other.
fn install_hook() {
    static SET: Once = Once::new();
    SET.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let fuzzing = CAUGHT.with(|c| c.borrow().is_some());
            if !fuzzing {
                default(info);
                return;
            }
            let msg = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".into());
            let place = info.location().map(|l| format!("{}:{}", l.file(), l.line())).unwrap_or_default();
            CAUGHT.with(|c| *c.borrow_mut() = Some(Some(format!("panicked at {place}: {msg}"))));
        }));
    });
}

/// The inputs running now, by target, and since when.
static RUNNING: Mutex<Vec<(&'static str, Instant)>> = Mutex::new(Vec::new());

/// Starts, once, the thread that stops the process when an input runs past the time limit.
fn start_watchdog() {
    static SET: Once = Once::new();
    SET.call_once(|| {
        let limit = timeout();
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(200));
            let running = RUNNING.lock().map(|r| r.clone()).unwrap_or_default();
            for (name, since) in running {
                if since.elapsed() > limit {
                    eprintln!(
                        "fuzz {name}: an input has run for more than {} s (a hang); it is in {}",
                        limit.as_secs_f64(),
                        work_dir().join(format!("current-{name}")).display()
                    );
                    std::process::abort();
                }
            }
        });
    });
}

// ---------------------------------------------------------------------------------------------------------
// Mutations.

/// Text that parsers of numbers, TOML, CSV, lengths and sizes trip on.
const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0",
    "-1",
    "0.0",
    "1e15",
    "18446744073709551615",
    "18446744073709551616",
    "4294967295",
    "4294967296",
    "9007199254740993",
    "99999999999999",
    "1000000000",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    ".",
    "\n",
    "\r\n",
    "#",
    "[[",
    "]]",
    "\u{feff}",
    "é",
    "\0",
    "\t",
    " = ",
    "true",
    "\"\"",
    "[]",
    "{}",
];

/// Numbers that break sizes and arithmetic, for a number of the input.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "1e-320",
    "18446744073709551615",
    "4294967296",
    "1000000000000",
    "2",
    "1",
    "0.5",
    "100",
    "-0.0",
];

fn fnv1a64(bytes: &[u8]) -> u64 {
    dem_core::checkpoint::fnv1a64(bytes)
}

/// One random edit of `b`; `other` is a second corpus input to splice from.
fn mutate_once(b: &mut Vec<u8>, other: &[u8], rng: &mut rand_pcg::Pcg64) {
    let at = |rng: &mut rand_pcg::Pcg64, len: usize| if len == 0 { 0 } else { rng.random_range(0..len) };
    match rng.random_range(0..10u32) {
        0 if !b.is_empty() => {
            let i = at(rng, b.len());
            b[i] ^= 1 << rng.random_range(0..8);
        }
        1 if !b.is_empty() => {
            let i = at(rng, b.len());
            b[i] = rng.random();
        }
        2 | 3 => {
            let i = at(rng, b.len() + 1);
            let t = TOKENS[rng.random_range(0..TOKENS.len())];
            b.splice(i..i, t.bytes());
        }
        4 if !b.is_empty() => {
            let i = at(rng, b.len());
            let j = (i + rng.random_range(1..64)).min(b.len());
            b.drain(i..j);
        }
        5 if !b.is_empty() => {
            // A run of bytes repeated (a table row or an array element twice).
            let i = at(rng, b.len());
            let j = (i + rng.random_range(1..128)).min(b.len());
            let chunk: Vec<u8> = b[i..j].to_vec();
            let k = at(rng, b.len() + 1);
            b.splice(k..k, chunk);
        }
        6 if !other.is_empty() => {
            // The start of this input and the end of another.
            let i = at(rng, b.len() + 1);
            let j = at(rng, other.len());
            b.truncate(i);
            b.extend_from_slice(&other[j..]);
        }
        7 => {
            let i = at(rng, b.len() + 1);
            b.truncate(i);
        }
        _ => {
            // A number of the input (a run of digits, signs, dots and exponents) replaced by an extreme one.
            let starts: Vec<usize> =
                (0..b.len()).filter(|&i| b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_digit())).collect();
            if starts.is_empty() {
                return;
            }
            let s = starts[rng.random_range(0..starts.len())];
            let mut e = s;
            while e < b.len() && (b[e].is_ascii_alphanumeric() || b"+-.".contains(&b[e])) {
                e += 1;
            }
            let n = NUMBERS[rng.random_range(0..NUMBERS.len())];
            b.splice(s..e, n.bytes());
        }
    }
}

/// A mutant of `parent`: one to eight edits, fewer more often; or, one time in sixteen, random bytes.
fn mutant(parent: &[u8], other: &[u8], rng: &mut rand_pcg::Pcg64) -> Vec<u8> {
    if rng.random_range(0..16) == 0 {
        let n = rng.random_range(0..256);
        return (0..n).map(|_| rng.random()).collect();
    }
    let mut b = parent.to_vec();
    let edits = 1 + rng.random_range(0..3) * rng.random_range(0..3) + rng.random_range(0..2);
    for _ in 0..edits {
        mutate_once(&mut b, other, rng);
    }
    // Inputs stay small: the parsers' paths, not their speed on large files, are what is fuzzed.
    b.truncate(1 << 20);
    b
}

// ---------------------------------------------------------------------------------------------------------
// The run.

fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut paths: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(d) => d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_file()).collect(),
        Err(_) => Vec::new(),
    };
    paths.sort();
    paths
        .into_iter()
        .map(|p| (p.clone(), std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))))
        .collect()
}

/// A crash: what happened, and where its input was saved.
struct Crash {
    what: String,
    input: PathBuf,
}

/// Runs target `name` on every input it is given, noting new outcomes and catching panics.
struct Fuzzer {
    name: &'static str,
    target: aggpack::fuzz::Target,
    current: std::fs::File,
    artifacts: PathBuf,
    outcomes: HashSet<u64>,
    crashes: Vec<Crash>,
    places: HashSet<String>,
    executions: u64,
}

impl Fuzzer {
    /// Runs one input; true if its outcome is new.
    fn run(&mut self, input: &[u8]) -> bool {
        // The input is on disk while it runs, for a hang or an allocation over the limit to leave behind.
        let _ = self.current.seek(std::io::SeekFrom::Start(0)).and_then(|_| self.current.write_all(input));
        let _ = self.current.set_len(input.len() as u64);
        RUNNING.lock().expect("running list").push((self.name, Instant::now()));
        CAUGHT.with(|c| *c.borrow_mut() = Some(None));
        let target = self.target;
        let result = std::panic::catch_unwind(|| target(input));
        let caught = CAUGHT.with(|c| c.borrow_mut().take()).flatten();
        RUNNING.lock().expect("running list").retain(|(n, _)| *n != self.name);
        self.executions += 1;
        match result {
            Ok(outcome) => self.outcomes.insert(fnv1a64(outcome.as_bytes())),
            Err(_) => {
                let what = caught.unwrap_or_else(|| "panicked".into());
                // One saved input per place of panic.
                let place = what.split(": ").next().unwrap_or("").to_string();
                if self.places.insert(place) {
                    std::fs::create_dir_all(&self.artifacts).expect("artifacts folder");
                    let file = self.artifacts.join(format!("crash-{:016x}", fnv1a64(input)));
                    std::fs::write(&file, input).expect("write crash input");
                    std::fs::write(file.with_extension("txt"), &what).expect("write crash message");
                    self.crashes.push(Crash { what, input: file });
                }
                false
            }
        }
    }
}

/// Fuzzes target `name` within `budget`; fails on any panic, listing each with its saved input.
fn fuzz(name: &'static str, budget: Budget) {
    set_limit();
    install_hook();
    start_watchdog();
    let target = aggpack::fuzz::target(name).unwrap_or_else(|| panic!("no target {name}"));
    let dir = work_dir();
    std::fs::create_dir_all(&dir).expect("fuzz folder");
    let current = std::fs::File::create(dir.join(format!("current-{name}"))).expect("current input file");
    let mut f = Fuzzer {
        name,
        target,
        current,
        artifacts: dir.join("artifacts").join(name),
        outcomes: HashSet::new(),
        crashes: Vec::new(),
        places: HashSet::new(),
        executions: 0,
    };
    let long = matches!(budget, Budget::Seconds(_));
    let kept = dir.join("corpus").join(name);
    let t0 = Instant::now();
    let cpu0 = cpu_seconds();

    let regressions = files(&root().join("fixtures/fuzz/regressions").join(name));
    let seeds = files(&root().join("fixtures/fuzz/corpus").join(name));
    assert!(!seeds.is_empty(), "fixtures/fuzz/corpus/{name}/ has no seed (cargo xtask fuzz --make-corpus)");
    let mut corpus: Vec<Vec<u8>> = Vec::new();
    for (_, input) in regressions.iter().chain(&seeds) {
        f.run(input);
        corpus.push(input.clone());
    }
    // The inputs of earlier long runs, kept where their outcome is still new.
    if long {
        for (_, input) in files(&kept) {
            if f.run(&input) {
                corpus.push(input);
            }
        }
    }
    let start_outcomes = f.outcomes.len();
    let seed: u64 = env("AGGPACK_FUZZ_SEED").unwrap_or(1);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed ^ fnv1a64(name.as_bytes()));
    loop {
        let done = match budget {
            Budget::Executions(n) => f.executions >= n + (regressions.len() + seeds.len()) as u64,
            Budget::Seconds(s) => t0.elapsed().as_secs_f64() >= s,
        };
        if done {
            break;
        }
        let parent = &corpus[rng.random_range(0..corpus.len())];
        let other = &corpus[rng.random_range(0..corpus.len())];
        let input = mutant(parent, other, &mut rng);
        if f.run(&input) && corpus.len() < 10_000 {
            if long {
                std::fs::create_dir_all(&kept).expect("corpus folder");
                std::fs::write(kept.join(format!("{:016x}", fnv1a64(&input))), &input).expect("write corpus input");
            }
            corpus.push(input);
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    let report = serde_json::json!({
        "target": name,
        "seed": seed.to_string(),
        "executions": f.executions,
        "seconds": seconds,
        "cpu_s": cpu_seconds().zip(cpu0).map(|(b, a)| b - a),
        "executions_per_s": f.executions as f64 / seconds.max(1e-9),
        "outcomes": f.outcomes.len(),
        "outcomes_found": f.outcomes.len() - start_outcomes,
        "corpus": corpus.len(),
        "crashes": f.crashes.len(),
    });
    println!("fuzz-report {report}");
    let list: Vec<String> = f.crashes.iter().map(|c| format!("{} (input {})", c.what, c.input.display())).collect();
    assert!(list.is_empty(), "{name}: {} crash(es):\n{}", list.len(), list.join("\n"));
}

/// Errors that differ only in the values they echo are one outcome; errors of different kinds are not.
#[test]
fn outcomes_mask_the_values_of_the_input() {
    use aggpack::fuzz::mask;
    assert_eq!(
        mask("row 12: sieve 12.5x mm, \"abc\" is not a number\nmore"),
        "row ~: sieve ~ mm, \"..\" is not a number"
    );
    assert_eq!(
        mask("row 7: sieve 9.5 mm, \"q\" is not a number"),
        mask("row 12: sieve 12.5x mm, \"abc\" is not a number")
    );
    assert_ne!(mask("percent_passing 120 is over 100 %"), mask("percent_passing -3 is negative"));
    // Debug-quoted input with escaped quotes, and backticks, are masked whole.
    assert_eq!(
        mask("line 3: expected 4 numbers, found 2: \"1 \\\" 2 x\""),
        "line ~: expected ~ numbers, found ~: \"..\""
    );
    assert_eq!(mask("unknown field `abc 9`, expected `name`"), "unknown field \"..\", expected \"..\"");
}

/// The budget of a target: `AGGPACK_FUZZ_SECONDS`, else `AGGPACK_FUZZ_EXECUTIONS`, else `executions`.
fn budget(executions: u64) -> Budget {
    match env::<f64>("AGGPACK_FUZZ_SECONDS") {
        Some(s) => Budget::Seconds(s),
        None => Budget::Executions(env("AGGPACK_FUZZ_EXECUTIONS").unwrap_or(executions)),
    }
}

macro_rules! targets {
    ($($name:ident: $executions:expr),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                fuzz(stringify!($name), budget($executions));
            }
        )*

        #[test]
        fn every_target_is_fuzzed() {
            let here = [$(stringify!($name)),*];
            for (name, _) in aggpack::fuzz::TARGETS {
                assert!(here.contains(name), "{name} has no test here");
            }
            assert_eq!(here.len(), aggpack::fuzz::TARGETS.len());
            // `cargo xtask fuzz` takes its targets from the corpus folders.
            let mut folders: Vec<String> = std::fs::read_dir(root().join("fixtures/fuzz/corpus"))
                .expect("fixtures/fuzz/corpus")
                .filter_map(|e| e.ok())
                .filter(|e| e.path().is_dir())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            folders.sort();
            let mut names: Vec<String> = here.iter().map(|s| s.to_string()).collect();
            names.sort();
            assert_eq!(folders, names, "the folders of fixtures/fuzz/corpus/ and the targets");
        }

        /// Each target's seed corpus has an input that passes every stage (an outcome that is not a refusal,
        /// `stage: error`), so that the fuzzer starts from the whole path; a seed checkpoint that a format
        /// change made unreadable fails here (rewrite the corpus with `cargo xtask fuzz --make-corpus`).
        #[test]
        fn every_seed_corpus_reaches_the_end() {
            for (name, target) in aggpack::fuzz::TARGETS {
                let outcomes: Vec<String> = files(&root().join("fixtures/fuzz/corpus").join(name))
                    .iter()
                    .map(|(_, input)| target(input))
                    .collect();
                assert!(
                    outcomes.iter().any(|o| !o.split("; ").next().unwrap_or("").contains(": ")),
                    "{name}: no seed passes every stage: {outcomes:?}"
                );
            }
        }
    };
}

// Mutants per target in `cargo test`. The checkpoint targets rebuild a scene for each input (and the SGC one a
// specimen): fewer.
targets! {
    gradation_csv: 2000,
    gradation_toml: 2000,
    gradation_xlsx: 1000,
    blend_toml: 2000,
    bailey_toml: 2000,
    packing_input: 2000,
    zones_input: 2000,
    dem_scene: 1500,
    dem_cloud: 2000,
    sgc_spec: 2000,
    sweep_manifest: 1500,
    dem_checkpoint: 1000,
    sgc_checkpoint: 500,
    compaction_csv: 2000,
    compaction_xlsx: 1000,
}

// ---------------------------------------------------------------------------------------------------------
// The seed corpus.

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// The `file = "..."` references of a blend file replaced by the gradations they name (the fuzz target reads no
/// file).
fn inline_files(text: &str, dir: &Path) -> Res<String> {
    let mut t: toml::Table = text.parse()?;
    for key in ["stockpile", "coarse", "fine"] {
        if let Some(toml::Value::Array(list)) = t.get_mut(key) {
            for e in list.iter_mut() {
                if let Some(e) = e.as_table_mut() {
                    if let Some(toml::Value::String(f)) = e.remove("file") {
                        let g: toml::Table = std::fs::read_to_string(dir.join(&f))?.parse()?;
                        for (k, v) in g {
                            e.entry(k).or_insert(v);
                        }
                    }
                }
            }
        }
    }
    Ok(toml::to_string(&t)?)
}

/// Rewrites the seed corpus `fixtures/fuzz/corpus/<target>/` from the example fixtures (`cargo xtask fuzz
/// --make-corpus` runs it).
#[test]
#[ignore = "writes fixtures/fuzz/corpus/: run by cargo xtask fuzz --make-corpus"]
fn make_corpus() -> Res<()> {
    let root = root();
    let ex = root.join("fixtures/examples");
    let corpus = root.join("fixtures/fuzz/corpus");
    let mut n = 0usize;
    let mut put = |target: &str, name: &str, bytes: &[u8]| -> Res<()> {
        let dir = corpus.join(target);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join(name), bytes)?;
        n += 1;
        Ok(())
    };
    let files = |dir: &Path, ext: &str| -> Res<Vec<PathBuf>> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(dir)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.to_string_lossy().ends_with(ext))
            .collect();
        v.sort();
        Ok(v)
    };
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if corpus.exists() {
        std::fs::remove_dir_all(&corpus)?;
    }
    // Gradations: the example and the bad-input files.
    put("gradation_csv", "gradation_block1_luw.csv", &std::fs::read(ex.join("gradation_block1_luw.csv"))?)?;
    for p in files(&ex.join("bad"), ".csv")? {
        if name(&p) != "cases.csv" {
            put("gradation_csv", &name(&p), &std::fs::read(&p)?)?;
        }
    }
    for p in files(&ex, ".toml")?.into_iter().filter(|p| name(p).starts_with("vavrik_")) {
        put("gradation_toml", &name(&p), &std::fs::read(&p)?)?;
    }
    for p in files(&ex.join("bad"), ".toml")? {
        if !name(&p).contains("blend") {
            put("gradation_toml", &name(&p), &std::fs::read(&p)?)?;
        }
    }
    put("gradation_xlsx", "gradation_block1_luw.xlsx", &std::fs::read(ex.join("gradation_block1_luw.xlsx"))?)?;
    // Blends and Bailey designs, their file references inlined.
    let blend = std::fs::read_to_string(ex.join("blend_block1_luw.toml"))?;
    put("blend_toml", "blend_block1_luw.toml", inline_files(&blend, &ex)?.as_bytes())?;
    put("blend_toml", "blend_sum.blend.toml", &std::fs::read(ex.join("bad/blend_sum.blend.toml"))?)?;
    let bailey = std::fs::read_to_string(ex.join("bailey_block1_luw.toml"))?;
    put("bailey_toml", "bailey_block1_luw.toml", inline_files(&bailey, &ex)?.as_bytes())?;
    for f in ["packing_block1_luw.toml", "packing_sieves_example.toml"] {
        put("packing_input", f, &std::fs::read(ex.join(f))?)?;
    }
    // Zones: e_c, e_f, k, mff as f64, then the coarse and fine stockpiles of Table 2.1.
    let mut z = Vec::new();
    for v in [0.75f64, 0.6, 1.5, 40.0] {
        z.extend_from_slice(&v.to_le_bytes());
    }
    z.extend_from_slice(&std::fs::read(ex.join("vavrik_ca_medium.toml"))?);
    z.extend_from_slice(b"\n---\n");
    z.extend_from_slice(&std::fs::read(ex.join("vavrik_fa_medium.toml"))?);
    put("zones_input", "vavrik_ca_fa_medium", &z)?;
    // DEM scenes and a cloud.
    for p in files(&ex.join("dem"), ".toml")? {
        put("dem_scene", &name(&p), &std::fs::read(&p)?)?;
    }
    let ck_scene_text = std::fs::read_to_string(root.join("fixtures/fuzz/checkpoint-scene.toml"))?;
    put("dem_scene", "checkpoint-scene.toml", ck_scene_text.as_bytes())?;
    let mut scene = aggpack::fuzz::checkpoint_scene();
    put("dem_cloud", "checkpoint-scene-cloud.txt", dem_core::io::cloud_text(scene.spheres()).as_bytes())?;
    // Checkpoints of the checkpoint scene, at its start and after 100 steps.
    put("dem_checkpoint", "step-0", &scene.checkpoint_bytes())?;
    scene.run(100);
    put("dem_checkpoint", "step-100", &scene.checkpoint_bytes())?;
    // SGC specs and the sweep, its spec reference inlined as [base].
    let sgc = ex.join("sgc");
    for p in files(&sgc, ".toml")? {
        if !name(&p).starts_with("sweep") {
            put("sgc_spec", &name(&p), &std::fs::read(&p)?)?;
        }
    }
    let sweep_text = std::fs::read_to_string(sgc.join("sweep-tiny.toml"))?;
    put("sweep_manifest", "sweep-tiny.toml", sweep_text.as_bytes())?;
    let mut sweep: toml::Table = sweep_text.parse()?;
    if let Some(toml::Value::String(f)) = sweep.remove("spec") {
        let base: toml::Table = std::fs::read_to_string(sgc.join(f))?.parse()?;
        sweep.insert("base".into(), toml::Value::Table(base));
    }
    put("sweep_manifest", "sweep-tiny-inline.toml", toml::to_string(&sweep)?.as_bytes())?;
    // SGC checkpoints of the tiny spec: after loading, and 300 steps into the first gyration.
    let spec = sgc_sim::SgcSpec::parse(aggpack::fuzz::CHECKPOINT_SPEC, "tiny.toml")?;
    let mut g = sgc_sim::compactor::Gyrator::<dem_core::law::LinearCoulomb>::prepare(&spec, &mut sgc_sim::Silent)?;
    put("sgc_checkpoint", "tiny-loaded", &g.checkpoint_bytes())?;
    for _ in 0..300 {
        g.step()?;
    }
    put("sgc_checkpoint", "tiny-step-300", &g.checkpoint_bytes())?;
    put("compaction_csv", "sgc_log_example.csv", &std::fs::read(ex.join("sgc_log_example.csv"))?)?;
    put("compaction_xlsx", "sgc_log_example.xlsx", &std::fs::read(ex.join("sgc_log_example.xlsx"))?)?;
    println!("wrote {n} seed inputs under {}", corpus.display());
    Ok(())
}
