//! `cargo xtask fuzz [--target T] [--seconds S] [--jobs J]`: builds the fuzzer of
//! `crates/aggpack/tests/fuzz_targets.rs` once, then runs its test binary on each target (one process per
//! target, `J` at a time) for `S` seconds, and prints per target the executions, the rate, the CPU time, the
//! distinct outcomes, the corpus and the crashes, with the file of each crashing input. The inputs found are
//! kept in `target/fuzz/corpus/<target>/` for the next run; crashing inputs go to
//! `target/fuzz/artifacts/<target>/`. `cargo xtask fuzz --make-corpus` rewrites the seed corpus
//! `fixtures/fuzz/corpus/` from the example fixtures.
//!
//! The fuzzer is a mutation fuzzer on stable Rust (libFuzzer through `cargo fuzz` needs a nightly compiler
//! for its sanitizers, and this workspace builds with stable alone); it runs in the test profile, so integer
//! overflow is a crash too. The cargo it calls is `$CARGO` (set by `cargo xtask`), else `cargo`. See
//! docs/fuzzing.md.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The targets: the folders of the seed corpus `fixtures/fuzz/corpus/`, in name order (the test
/// `every_target_is_fuzzed` checks that they are the functions of `aggpack::fuzz`).
fn targets(root: &Path) -> Result<Vec<String>> {
    let dir = root.join("fixtures/fuzz/corpus");
    let mut v: Vec<String> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    Ok(v)
}

/// Options of `cargo xtask fuzz`.
#[derive(clap::Args)]
pub struct FuzzArgs {
    /// Run only this target (default: all, one after the other).
    #[arg(long)]
    target: Option<String>,
    /// Seconds per target.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Seed of the mutations (each target's generator starts from it and the target's name).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Seconds one input may take before it counts as a hang.
    #[arg(long, default_value_t = 60.0)]
    timeout: f64,
    /// Heap the fuzzing process may hold, MB: an allocation past it counts as a crash.
    #[arg(long, default_value_t = 2048)]
    memory_mb: u64,
    /// Targets run at the same time (each in its own process).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Rewrite the seed corpus fixtures/fuzz/corpus/ from fixtures/ and stop.
    #[arg(long)]
    make_corpus: bool,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask is in the workspace").to_path_buf()
}

/// What one target's run gave.
struct Outcome {
    target: String,
    report: Option<serde_json::Value>,
    crash: Option<String>,
}

/// The cargo that runs this task (`$CARGO`, set by `cargo xtask`), else the one on the path.
fn cargo() -> Command {
    Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

/// Builds the fuzzer's test binary and returns its path (cargo's JSON messages name it).
fn build_fuzzer(root: &Path) -> Result<PathBuf> {
    let o = cargo()
        .args(["test", "-p", "aggpack", "--test", "fuzz_targets", "--no-run", "--message-format=json"])
        .current_dir(root)
        .stderr(std::process::Stdio::inherit())
        .output()
        .context("building the fuzz targets")?;
    if !o.status.success() {
        bail!("building the fuzz targets failed");
    }
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "fuzz_targets")
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
        .ok_or_else(|| anyhow::anyhow!("cargo named no fuzz_targets test binary"))
}

/// Runs the fuzzer binary `exe` on target `t` for the options' time and reads its report.
fn fuzz_one(exe: &Path, dir: &Path, t: &str, a: &FuzzArgs) -> Result<Outcome> {
    eprintln!("fuzz {t}: {} s", a.seconds);
    let o = Command::new(exe)
        .args(["--exact", t, "--nocapture", "--test-threads", "1"])
        .env("AGGPACK_FUZZ_SECONDS", a.seconds.to_string())
        .env("AGGPACK_FUZZ_DIR", dir)
        .env("AGGPACK_FUZZ_SEED", a.seed.to_string())
        .env("AGGPACK_FUZZ_TIMEOUT_S", a.timeout.to_string())
        .env("AGGPACK_FUZZ_MEMORY_MB", a.memory_mb.to_string())
        .output()
        .with_context(|| format!("running the fuzzer on {t}"))?;
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    std::fs::write(dir.join(format!("{t}.log")), format!("{stdout}\n{stderr}"))?;
    let report: Option<serde_json::Value> =
        stdout.lines().find_map(|l| l.strip_prefix("fuzz-report ")).and_then(|j| serde_json::from_str(j).ok());
    let crash = if o.status.success() {
        None
    } else if report.is_some() {
        // Panics, caught: the test's failure message lists them with their inputs.
        let list: Vec<&str> = stdout.lines().chain(stderr.lines()).filter(|l| l.contains("(input ")).collect();
        Some(if list.is_empty() { "a failure (see the log)".to_string() } else { list.join("; ") })
    } else {
        // The process was stopped: a hang or an allocation over the limit; keep the input it was running.
        let current = dir.join(format!("current-{t}"));
        let artifacts = dir.join("artifacts").join(t);
        std::fs::create_dir_all(&artifacts)?;
        let bytes = std::fs::read(&current).unwrap_or_default();
        let file = artifacts.join(format!("stop-{:016x}", dem_core::checkpoint::fnv1a64(&bytes)));
        std::fs::write(&file, &bytes)?;
        let why = stderr
            .lines()
            .find(|l| l.starts_with("fuzz") || l.contains("memory allocation"))
            .unwrap_or("stopped without a report (see the log)")
            .trim()
            .to_string();
        Some(format!("{why}; input {}", file.display()))
    };
    eprintln!("fuzz {t}: {}", crash.as_deref().unwrap_or("no crash"));
    Ok(Outcome { target: t.to_string(), report, crash })
}

/// Runs `cargo xtask fuzz`.
pub fn run(a: FuzzArgs) -> Result<()> {
    let root = root();
    if a.make_corpus {
        // The ignored test `make_corpus` of the fuzzer writes it.
        let status = cargo()
            .args(["test", "-p", "aggpack", "--test", "fuzz_targets"])
            .args(["--", "--exact", "make_corpus", "--ignored", "--nocapture"])
            .current_dir(&root)
            .status()
            .context("writing the seed corpus")?;
        if !status.success() {
            bail!("writing the seed corpus failed");
        }
        return Ok(());
    }
    if !(a.seconds.is_finite() && a.seconds > 0.0) {
        bail!("--seconds {}: must be a positive number", a.seconds);
    }
    if !(a.timeout.is_finite() && a.timeout > 0.0) {
        bail!("--timeout {}: must be a positive number", a.timeout);
    }
    if a.jobs == 0 {
        bail!("--jobs 0: must be at least 1");
    }
    let all = targets(&root)?;
    let targets: Vec<&str> = match &a.target {
        Some(t) if all.contains(t) => vec![t.as_str()],
        Some(t) => bail!("--target {t}: no such target; the targets are {}", all.join(", ")),
        None => all.iter().map(String::as_str).collect(),
    };
    let dir = root.join("target").join("fuzz");
    std::fs::create_dir_all(&dir)?;
    let exe = build_fuzzer(&root)?;
    // `jobs` workers take the targets in order; the table keeps that order.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: std::sync::Mutex<Vec<Option<Result<Outcome>>>> =
        std::sync::Mutex::new(targets.iter().map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..a.jobs.min(targets.len()) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(t) = targets.get(k) else { break };
                let r = fuzz_one(&exe, &dir, t, &a);
                if let Ok(mut v) = results.lock() {
                    v[k] = Some(r);
                }
            });
        }
    });
    let mut out = Vec::new();
    for r in results.into_inner().map_err(|_| anyhow::anyhow!("a fuzz worker panicked"))? {
        out.push(r.ok_or_else(|| anyhow::anyhow!("a target was not run"))??);
    }
    println!(
        "{:<16} {:>8} {:>8} {:>12} {:>8} {:>9} {:>7}  crashes",
        "target", "time_s", "cpu_s", "executions", "exec/s", "outcomes", "corpus"
    );
    for o in &out {
        let num = |k: &str| o.report.as_ref().and_then(|r| r[k].as_f64()).unwrap_or(f64::NAN);
        println!(
            "{:<16} {:>8.0} {:>8.0} {:>12} {:>8.0} {:>9} {:>7}  {}",
            o.target,
            num("seconds"),
            num("cpu_s"),
            num("executions"),
            num("executions_per_s"),
            num("outcomes"),
            num("corpus"),
            o.crash.as_deref().unwrap_or("0")
        );
    }
    if out.iter().any(|o| o.crash.is_some()) {
        bail!("a target crashed (logs in target/fuzz/<target>.log, inputs in target/fuzz/artifacts/<target>/)");
    }
    Ok(())
}
