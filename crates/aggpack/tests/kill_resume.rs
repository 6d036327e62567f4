//! Kill tests through the binary: an `sgc run --checkpoint-every 1` killed with SIGKILL at seeded random
//! moments, some of them while a checkpoint is being written, and resumed each time, ends with the bits of an
//! uninterrupted run; a sweep shard killed in the middle of a case keeps its finished cases and reruns the
//! interrupted one; a truncated or altered checkpoint is refused with a message that says so.
//!
//! `AGGPACK_KILLS` sets the number of kills of the SGC test (default 3, for CI; `cargo xtask kill-test` runs it
//! with 20).
#![cfg(unix)]

mod common;

use common::{aggpack, fixture, text};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant, SystemTime};

/// A scratch folder on the target's disk (not a memory file system: a checkpoint write then lasts long
/// enough, with its fsync, to be killed in).
fn scratch(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("kill-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// The summary without what depends on the clock (wall and phase times, rates).
fn without_times(mut v: serde_json::Value) -> String {
    if let Some(o) = v.as_object_mut() {
        for k in ["wall_time_s", "particle_steps_per_s", "phase_times"] {
            o.remove(k);
        }
    }
    serde_json::to_string(&v).expect("json")
}

/// The tiny compaction with `gyrations` gyrations, written into `dir`.
fn spec_with(dir: &Path, gyrations: u32) -> PathBuf {
    let t = std::fs::read_to_string(fixture("fixtures/examples/sgc/tiny.toml")).expect("tiny.toml");
    assert!(t.contains("gyrations = 2"), "tiny.toml changed: adapt the kill test");
    let p = dir.join("kill.toml");
    std::fs::write(&p, t.replace("gyrations = 2", &format!("gyrations = {gyrations}"))).expect("write spec");
    p
}

fn sgc(spec: &Path, ckpt: &Path, resume: bool) -> Child {
    let mut c = aggpack();
    c.args(["sgc", "run"]).arg(spec).args(["--json", "--quiet", "--checkpoint-every", "1", "--checkpoint-file"]);
    c.arg(ckpt);
    if resume {
        c.arg("--resume").arg(ckpt);
    }
    c.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("start aggpack")
}

fn finish(child: Child) -> serde_json::Value {
    let o = child.wait_with_output().expect("wait");
    assert!(o.status.success(), "aggpack failed: {}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("summary JSON")
}

fn mtime(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

#[test]
fn sgc_run_killed_at_random_moments_resumes_to_the_same_bits() {
    let kills: usize = std::env::var("AGGPACK_KILLS").ok().and_then(|v| v.parse().ok()).unwrap_or(3);
    let dir = scratch("sgc");
    let spec = spec_with(&dir, 4);
    let (ckpt, tmp) = (dir.join("kill.sgc-checkpoint"), dir.join("kill.sgc-checkpoint.tmp"));

    let t0 = Instant::now();
    let reference = without_times(finish(sgc(&spec, &dir.join("ref.sgc-checkpoint"), false)));
    let run_s = t0.elapsed().as_secs_f64();

    let mut rng = rand_pcg::Pcg64::seed_from_u64(20);
    let (mut killed, mut in_write, mut attempts) = (0usize, 0usize, 0usize);
    let summary = loop {
        let mut child = sgc(&spec, &ckpt, ckpt.exists());
        // Alternately: a kill at a random moment of the run, and one at the next checkpoint write after a
        // random wait (the temporary file appears, or changes, and the kill comes before its rename); and a
        // kill into a write until one has landed there.
        let want_write = killed % 2 == 1 || (killed + 1 >= kills && in_write == 0);
        if killed >= kills && in_write > 0 {
            break finish(child);
        }
        attempts += 1;
        assert!(attempts < 10 * kills + 20, "{attempts} attempts for {kills} kills, {in_write} during a write");
        let stale = mtime(&tmp);
        std::thread::sleep(Duration::from_secs_f64(rng.random_range(0.05..0.9) * run_s));
        if want_write {
            while child.try_wait().expect("poll").is_none() && (!tmp.exists() || mtime(&tmp) == stale) {
                std::thread::sleep(Duration::from_micros(50));
            }
        }
        if child.try_wait().expect("poll").is_some() {
            // Finished before the kill: it must have completed the run, like any uninterrupted run.
            let s = finish(child);
            if killed >= kills && in_write > 0 {
                break s;
            }
            assert_eq!(without_times(s), reference, "a run that finished between kills differs");
            std::fs::remove_file(&ckpt).ok();
            continue;
        }
        child.kill().expect("SIGKILL");
        let _ = child.wait();
        killed += 1;
        if want_write && tmp.exists() && mtime(&tmp) != stale {
            in_write += 1;
        }
    };
    eprintln!("{killed} kills ({in_write} during a checkpoint write) in {attempts} attempts; reference {run_s:.1} s");
    assert_eq!(without_times(summary), reference, "the resumed run differs from the uninterrupted one");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_damaged_checkpoint_is_refused_with_a_clear_error() {
    let dir = scratch("damaged");
    let spec = spec_with(&dir, 1);
    let ckpt = dir.join("ok.sgc-checkpoint");
    finish(sgc(&spec, &ckpt, false));
    let good = std::fs::read(&ckpt).expect("checkpoint");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let mut cases: Vec<(String, Vec<u8>)> = Vec::new();
    for cut in [good.len() - 1, good.len() - 16, good.len() / 2, 20] {
        cases.push((format!("truncated to {cut} bytes"), good[..cut].to_vec()));
    }
    for _ in 0..4 {
        let (at, bit) = (rng.random_range(8..good.len()), rng.random_range(0..8));
        let mut b = good.clone();
        b[at] ^= 1 << bit;
        cases.push((format!("bit {bit} of byte {at} flipped"), b));
    }
    let mut longer = good.clone();
    longer.extend_from_slice(b"more");
    cases.push(("extended".into(), longer));
    for (what, bytes) in cases {
        let bad = dir.join("bad.sgc-checkpoint");
        std::fs::write(&bad, &bytes).expect("write");
        let o = aggpack().args(["sgc", "run"]).arg(&spec).arg("--resume").arg(&bad).output().expect("run");
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{what}: {err}");
        assert!(err.contains("damaged") && err.contains("bad.sgc-checkpoint"), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A sweep of three tiny cases, one gyration each.
fn manifest(dir: &Path) -> PathBuf {
    let tiny = std::fs::read_to_string(fixture("fixtures/examples/sgc/tiny.toml")).expect("tiny.toml");
    let mut base: toml::Table = tiny.parse().expect("tiny.toml");
    base.remove("name");
    let mut m = toml::Table::new();
    m.insert("name".into(), "kill".into());
    m.insert("base_seed".into(), 5.into());
    m.insert("base".into(), base.into());
    let mut text = toml::to_string(&m).expect("manifest");
    for (id, fines) in [("a", 20.0), ("b", 30.0), ("c", 40.0)] {
        text.push_str(&format!(
            "\n[[case]]\nid = \"{id}\"\n\
             set = {{ \"specimen.fine_mass_percent\" = {fines}, \"gyration.gyrations\" = 1 }}\n"
        ));
    }
    let p = dir.join("kill-sweep.toml");
    std::fs::write(&p, text).expect("write manifest");
    p
}

fn sweep(args: &[&str], manifest: &Path, out: &Path) -> std::process::Command {
    let mut c = aggpack();
    c.args(["sweep"]).args(args).arg(manifest).arg("--out").arg(out);
    c
}

/// The merged results without the clock's values.
fn merged(manifest: &Path, out: &Path) -> Vec<(String, String)> {
    let o = sweep(&["merge"], manifest, out).output().expect("merge");
    assert!(o.status.success(), "merge: {}", text(&o.stderr));
    let v: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).expect("merged JSON");
    v.into_iter().map(|r| (r["id"].as_str().unwrap_or("").to_string(), without_times(r["result"].clone()))).collect()
}

#[test]
fn a_sweep_shard_killed_mid_case_keeps_its_finished_cases_and_reruns_the_interrupted_one() {
    let dir = scratch("sweep");
    let m = manifest(&dir);
    let (ref_out, out) = (dir.join("ref"), dir.join("out"));
    let t0 = Instant::now();
    let o = sweep(&["run"], &m, &ref_out).output().expect("sweep");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let case_s = t0.elapsed().as_secs_f64() / 3.0;
    let reference = merged(&m, &ref_out);

    // Killed during the second case: after the first case's line is in the shard file.
    let shard = out.join("shard-0-of-1.jsonl");
    let mut child = sweep(&["run"], &m, &out).stdout(Stdio::null()).stderr(Stdio::null()).spawn().expect("sweep");
    while std::fs::read_to_string(&shard).map_or(true, |s| !s.ends_with('\n')) {
        assert!(child.try_wait().expect("poll").is_none(), "the shard ended before the kill");
        std::thread::sleep(Duration::from_millis(5));
    }
    // Early in the second case: the cases' times vary by a factor 1.3 with their seeds, and more on a loaded
    // host, so a later kill can find the second case already written.
    std::thread::sleep(Duration::from_secs_f64(0.05 * case_s));
    assert!(child.try_wait().expect("poll").is_none(), "the second case ended before the kill");
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    let finished = std::fs::read_to_string(&shard).expect("shard file");
    assert_eq!(finished.lines().count(), 1, "{finished}");
    // And a torn line, as a kill in the middle of writing one leaves.
    let torn = format!("{}{}", finished, &finished[..finished.len() / 2]);
    std::fs::write(&shard, torn).expect("tear");

    let o = sweep(&["run"], &m, &out).output().expect("sweep");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("report JSON");
    assert_eq!(report["skipped"], serde_json::json!(["a"]), "{report}");
    assert_eq!(report["ran"], serde_json::json!(["b", "c"]), "{report}");
    let after = std::fs::read_to_string(&shard).expect("shard file");
    assert!(after.starts_with(&finished), "the finished case's line changed");
    assert_eq!(merged(&m, &out), reference, "the resumed sweep differs from the uninterrupted one");
    std::fs::remove_dir_all(&dir).ok();
}
