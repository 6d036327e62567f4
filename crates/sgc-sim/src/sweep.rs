//! Sweeps that outgrow one machine: a manifest of independent cases, run in shards that the
//! cluster's own launcher starts, and merged afterwards. Nothing here schedules work.
//!
//! # Manifest (TOML)
//! ```toml
//! name = "binary-table-3-1"
//! base_seed = 31
//! spec = "binary-base.toml"           # optional, relative to the manifest: the base SPEC
//! [base]                              # optional inline base SPEC (merged over `spec`)
//! gyration.speedup = 10.0
//! [grid]                              # optional: the cartesian product (keys sorted, last fastest)
//! "specimen.binary.size_ratio" = [0.1, 0.25]
//! "specimen.binary.fine_mass_percent" = [0.0, 50.0]
//! [[case]]                            # optional: explicit cases (after the grid's)
//! id = "extra"
//! set = { "gyration.gyrations" = 5 }
//! ```
//! Each case is the base SPEC with its `set` keys (dotted paths) overridden, and a seed
//! `splitmix64(base_seed xor fnv1a(id))`: it depends on the case's id only, not on the shard, the
//! order or the number of shards, so any partition gives the same results.
//!
//! # Shards
//! Case `k` (in manifest order) belongs to shard `k mod N`. The shard `i/N` is taken, in order,
//! from `--shard i/N`, `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT` (minus
//! `SLURM_ARRAY_TASK_MIN` when set), `SLURM_PROCID`/`SLURM_NTASKS` (`srun`),
//! `OMPI_COMM_WORLD_RANK`/`OMPI_COMM_WORLD_SIZE` (Open MPI's `mpirun`), `PMI_RANK`/`PMI_SIZE`
//! (MPICH, Intel MPI), else `0/1`. A shard appends one JSON line per finished case to
//! `OUT/shard-i-of-N.jsonl` and skips cases already there, so a killed shard resumes.
//! [`merge`] reads every shard file, checks that each case appears exactly once and that all lines
//! come from the same manifest (by a hash of its expanded cases), and returns them in manifest order.

use crate::error::SgcError;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// One case of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// Position in the manifest.
    pub index: usize,
    /// Unique id.
    pub id: String,
    /// Deterministic seed of the case.
    pub seed: u64,
    /// The full SPEC of the case (base with overrides).
    pub spec: toml::Value,
}

/// An expanded manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// Name of the sweep.
    pub name: String,
    /// The cases, in order.
    pub cases: Vec<Case>,
    /// Hash of the expanded cases (ids, seeds, specs), hex.
    pub hash: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    name: String,
    base_seed: u64,
    spec: Option<String>,
    base: Option<toml::Table>,
    grid: Option<toml::Table>,
    #[serde(default)]
    case: Vec<RawCase>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCase {
    id: String,
    #[serde(default)]
    set: toml::Table,
}

/// FNV-1a, 64 bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// SplitMix64 finaliser.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of case `id` in a sweep with `base_seed`.
pub fn case_seed(base_seed: u64, id: &str) -> u64 {
    splitmix64(base_seed ^ fnv1a(id.as_bytes()))
}

/// Sets `path` (dotted) in `table` to `value`, creating tables on the way.
pub fn set_dotted(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), SgcError> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts
        .pop()
        .filter(|s| !s.is_empty())
        .ok_or_else(|| SgcError::Data { what: "manifest", detail: format!("empty key {path:?}") })?;
    let mut t = table;
    for p in parts {
        let entry = t.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| SgcError::Data {
            what: "manifest",
            detail: format!("key {path:?}: {p:?} is not a table"),
        })?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// Deep merge of `over` into `base`.
fn merge_tables(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// A label for a grid value in a case id.
fn value_label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    }
}

impl Manifest {
    /// Reads and expands a manifest file.
    pub fn load(path: &Path) -> Result<Self, SgcError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SgcError::Io { path: path.display().to_string(), source })?;
        Self::parse(&text, path.parent().unwrap_or(Path::new(".")), &path.display().to_string())
    }

    /// Expands a manifest given as text; `dir` resolves the relative `spec` path.
    pub fn parse(text: &str, dir: &Path, label: &str) -> Result<Self, SgcError> {
        let raw: RawManifest =
            toml::from_str(text).map_err(|e| SgcError::Parse { path: label.to_string(), message: e.to_string() })?;
        let mut base = toml::Table::new();
        if let Some(spec) = &raw.spec {
            let p = dir.join(spec);
            let t =
                std::fs::read_to_string(&p).map_err(|source| SgcError::Io { path: p.display().to_string(), source })?;
            base = toml::from_str(&t)
                .map_err(|e| SgcError::Parse { path: p.display().to_string(), message: e.to_string() })?;
        }
        if let Some(b) = &raw.base {
            merge_tables(&mut base, b);
        }
        let mut sets: Vec<(String, toml::Table)> = Vec::new();
        if let Some(grid) = &raw.grid {
            let mut combos: Vec<(Vec<String>, toml::Table)> = vec![(Vec::new(), toml::Table::new())];
            for (key, values) in grid {
                let list = values.as_array().ok_or_else(|| SgcError::Parse {
                    path: label.to_string(),
                    message: format!("grid key {key:?} must be an array"),
                })?;
                if list.is_empty() {
                    return Err(SgcError::Parse {
                        path: label.to_string(),
                        message: format!("grid key {key:?} is empty"),
                    });
                }
                let mut next = Vec::new();
                for (names, set) in &combos {
                    for v in list {
                        let mut s = set.clone();
                        set_dotted(&mut s, key, v.clone())?;
                        let short = key.rsplit('.').next().unwrap_or(key);
                        let mut n = names.clone();
                        n.push(format!("{short}={}", value_label(v)));
                        next.push((n, s));
                    }
                }
                combos = next;
            }
            sets.extend(combos.into_iter().map(|(n, s)| (n.join(","), s)));
        }
        for c in raw.case {
            let mut s = toml::Table::new();
            for (k, v) in c.set {
                set_dotted(&mut s, &k, v)?;
            }
            sets.push((c.id, s));
        }
        if sets.is_empty() {
            return Err(SgcError::Parse {
                path: label.to_string(),
                message: "the manifest has no case (add [grid] or [[case]])".into(),
            });
        }
        let mut seen = HashMap::new();
        let mut cases = Vec::new();
        for (index, (id, set)) in sets.into_iter().enumerate() {
            if let Some(prev) = seen.insert(id.clone(), index) {
                return Err(SgcError::Parse {
                    path: label.to_string(),
                    message: format!("case id {id:?} repeats (cases {} and {}, counting from 1)", prev + 1, index + 1),
                });
            }
            let mut spec = base.clone();
            merge_tables(&mut spec, &set);
            let seed = case_seed(raw.base_seed, &id);
            cases.push(Case { index, id, seed, spec: toml::Value::Table(spec) });
        }
        let mut h = fnv1a(raw.name.as_bytes());
        for c in &cases {
            h ^= fnv1a(format!("{}|{}|{}", c.id, c.seed, c.spec).as_bytes());
            h = splitmix64(h);
        }
        Ok(Manifest { name: raw.name, cases, hash: format!("{h:016x}") })
    }

    /// The cases of shard `shard`.
    pub fn shard_cases(&self, shard: Shard) -> impl Iterator<Item = &Case> {
        self.cases.iter().filter(move |c| c.index % shard.count == shard.index)
    }
}

/// One share of a sweep: `index` in `0..count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
    /// Where `index`/`count` came from.
    #[serde(skip)]
    pub source: ShardSource,
}

/// Where the shard numbers came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShardSource {
    /// `--shard i/N`.
    Explicit,
    /// Slurm job array.
    SlurmArray,
    /// `srun` tasks.
    SlurmTasks,
    /// Open MPI.
    OpenMpi,
    /// PMI (MPICH, Intel MPI, Slurm's PMI).
    Pmi,
    /// No launcher: the whole sweep.
    #[default]
    Single,
}

impl Shard {
    fn checked(index: usize, count: usize, source: ShardSource, spec: String) -> Result<Self, SgcError> {
        if count == 0 || index >= count {
            return Err(SgcError::Shard { spec, detail: format!("need 0 <= i < N, got i = {index}, N = {count}") });
        }
        Ok(Shard { index, count, source })
    }

    /// Parses `i/N` (0-based `i`).
    pub fn parse(text: &str) -> Result<Self, SgcError> {
        let bad = |d: &str| SgcError::Shard { spec: text.to_string(), detail: d.to_string() };
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected i/N, e.g. 0/4"))?;
        let i: usize = i.trim().parse().map_err(|_| bad("i is not a non-negative integer"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("N is not a positive integer"))?;
        Self::checked(i, n, ShardSource::Explicit, text.to_string())
    }

    /// The shard from `explicit` if given, else from the launcher's variables read by `var`
    /// (pass `|k| std::env::var(k).ok()`), else `0/1`.
    pub fn detect(explicit: Option<&str>, var: impl Fn(&str) -> Option<String>) -> Result<Self, SgcError> {
        if let Some(s) = explicit {
            return Self::parse(s);
        }
        let num = |k: &str| -> Result<Option<usize>, SgcError> {
            match var(k) {
                None => Ok(None),
                Some(v) => v.trim().parse::<usize>().map(Some).map_err(|_| SgcError::Shard {
                    spec: format!("{k}={v}"),
                    detail: "not a non-negative integer".into(),
                }),
            }
        };
        let pairs: [(&str, &str, ShardSource); 4] = [
            ("SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", ShardSource::SlurmArray),
            ("SLURM_PROCID", "SLURM_NTASKS", ShardSource::SlurmTasks),
            ("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE", ShardSource::OpenMpi),
            ("PMI_RANK", "PMI_SIZE", ShardSource::Pmi),
        ];
        for (ik, nk, source) in pairs {
            if let (Some(mut i), Some(n)) = (num(ik)?, num(nk)?) {
                if source == ShardSource::SlurmArray {
                    if let Some(min) = num("SLURM_ARRAY_TASK_MIN")? {
                        i = i.checked_sub(min).ok_or_else(|| SgcError::Shard {
                            spec: format!("{ik}={i}"),
                            detail: format!("below SLURM_ARRAY_TASK_MIN={min}"),
                        })?;
                    }
                }
                return Self::checked(i, n, source, format!("{ik}={i}, {nk}={n}"));
            }
        }
        Ok(Shard { index: 0, count: 1, source: ShardSource::Single })
    }

    /// The shard's output file in `out_dir`.
    pub fn file(&self, out_dir: &Path) -> PathBuf {
        out_dir.join(format!("shard-{}-of-{}.jsonl", self.index, self.count))
    }
}

/// One finished case, as written to a shard file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The sweep's manifest hash.
    pub manifest: String,
    /// Case position.
    pub index: usize,
    /// Case id.
    pub id: String,
    /// Case seed (JSON: a decimal string, so that readers holding numbers as doubles keep all 64 bits;
    /// a number is read too).
    #[serde(with = "seed_string")]
    pub seed: u64,
    /// What the runner returned.
    pub result: serde_json::Value,
}

/// A `u64` written as a decimal string and read from a string or a number.
mod seed_string {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes the seed as its decimal digits (a JSON number loses digits above 2^53).
    pub fn serialize<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&v.to_string())
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        Number(u64),
        Text(String),
    }

    /// Reads a seed written as a string or as a number.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        match Either::deserialize(d)? {
            Either::Number(n) => Ok(n),
            Either::Text(t) => t.parse().map_err(|_| serde::de::Error::custom(format!("seed \"{t}\" is not a u64"))),
        }
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SgcError + '_ {
    move |source| SgcError::Io { path: path.display().to_string(), source }
}

fn read_results(path: &Path) -> Result<Vec<CaseResult>, SgcError> {
    let f = std::fs::File::open(path).map_err(io(path))?;
    let mut out = Vec::new();
    for (n, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.map_err(io(path))?;
        if line.trim().is_empty() {
            continue;
        }
        // A shard killed mid-write leaves a partial last line: it is re-run, not an error.
        match serde_json::from_str::<CaseResult>(&line) {
            Ok(r) => out.push(r),
            Err(e) => {
                return Err(SgcError::Parse { path: format!("{}:{}", path.display(), n + 1), message: e.to_string() });
            }
        }
    }
    Ok(out)
}

/// Summary of one shard's run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShardReport {
    /// Cases run now.
    pub ran: Vec<String>,
    /// Cases found already done (resumed).
    pub skipped: Vec<String>,
    /// The shard file.
    pub file: String,
}

/// Runs the cases of `shard` with `runner`, appending each result to the shard file as soon as
/// it is done. A runner error stops the shard (the finished cases stay recorded).
pub fn run_shard(
    manifest: &Manifest,
    shard: Shard,
    out_dir: &Path,
    mut runner: impl FnMut(&Case) -> Result<serde_json::Value, SgcError>,
) -> Result<ShardReport, SgcError> {
    std::fs::create_dir_all(out_dir).map_err(io(out_dir))?;
    let file = shard.file(out_dir);
    let mut done: HashMap<String, ()> = HashMap::new();
    if file.exists() {
        // Drop a torn last line (killed while writing) by rewriting the good lines.
        let text = std::fs::read_to_string(&file).map_err(io(&file))?;
        let mut good = String::new();
        for line in text.lines() {
            if let Ok(r) = serde_json::from_str::<CaseResult>(line) {
                if r.manifest != manifest.hash {
                    return Err(SgcError::Shard {
                        spec: file.display().to_string(),
                        detail: format!(
                            "holds results of another manifest ({} vs {}): use a new output folder",
                            r.manifest, manifest.hash
                        ),
                    });
                }
                done.insert(r.id.clone(), ());
                good.push_str(line);
                good.push('\n');
            }
        }
        // Atomically (temporary file, fsync, rename): a shard killed during the rewrite keeps its file.
        dem_core::io::write_atomic(&file, good.as_bytes())
            .map_err(|e| SgcError::Data { what: "shard file", detail: e.to_string() })?;
    }
    let mut out = std::fs::OpenOptions::new().create(true).append(true).open(&file).map_err(io(&file))?;
    let mut report = ShardReport { ran: Vec::new(), skipped: Vec::new(), file: file.display().to_string() };
    for case in manifest.shard_cases(shard) {
        if done.contains_key(&case.id) {
            report.skipped.push(case.id.clone());
            continue;
        }
        let result = runner(case)?;
        let line = CaseResult {
            manifest: manifest.hash.clone(),
            index: case.index,
            id: case.id.clone(),
            seed: case.seed,
            result,
        };
        let text =
            serde_json::to_string(&line).map_err(|e| SgcError::Data { what: "case result", detail: e.to_string() })?;
        // One write of the whole line: a kill leaves the line whole or torn at its end, never split by another.
        out.write_all(format!("{text}\n").as_bytes()).map_err(io(&file))?;
        out.flush().map_err(io(&file))?;
        report.ran.push(case.id.clone());
    }
    Ok(report)
}

/// Gathers the shard files in `out_dir` for `manifest`: every case exactly once, in manifest order.
pub fn merge(manifest: &Manifest, out_dir: &Path) -> Result<Vec<CaseResult>, SgcError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(out_dir)
        .map_err(io(out_dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("shard-") && n.ends_with(".jsonl"))
        })
        .collect();
    files.sort();
    let mut by_id: BTreeMap<usize, CaseResult> = BTreeMap::new();
    for f in &files {
        for r in read_results(f)? {
            if r.manifest != manifest.hash {
                return Err(SgcError::Shard {
                    spec: f.display().to_string(),
                    detail: format!("result {:?} is from another manifest", r.id),
                });
            }
            let case = manifest.cases.iter().find(|c| c.id == r.id).ok_or_else(|| SgcError::Shard {
                spec: f.display().to_string(),
                detail: format!("unknown case {:?}", r.id),
            })?;
            if by_id.insert(case.index, r.clone()).is_some() {
                return Err(SgcError::Shard {
                    spec: f.display().to_string(),
                    detail: format!("case {:?} appears twice", r.id),
                });
            }
        }
    }
    let missing: Vec<&str> =
        manifest.cases.iter().filter(|c| !by_id.contains_key(&c.index)).map(|c| c.id.as_str()).collect();
    if !missing.is_empty() {
        return Err(SgcError::Shard {
            spec: out_dir.display().to_string(),
            detail: format!("{} case(s) missing: {}", missing.len(), missing.join(", ")),
        });
    }
    Ok(by_id.into_values().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: &str = r#"
name = "t"
base_seed = 5
[base]
gyration.speedup = 10.0
[grid]
"specimen.binary.size_ratio" = [0.1, 0.25]
"specimen.binary.fine_mass_percent" = [0.0, 50.0, 100.0]
[[case]]
id = "extra"
set = { "gyration.gyrations" = 3 }
"#;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn grid_expands_with_overrides_and_stable_seeds() {
        let m = Manifest::parse(M, Path::new("."), "m").unwrap();
        assert_eq!(m.cases.len(), 7);
        // Grid keys vary in sorted order, the last fastest.
        assert_eq!(m.cases[0].id, "fine_mass_percent=0,size_ratio=0.1");
        assert_eq!(m.cases[1].id, "fine_mass_percent=0,size_ratio=0.25");
        let spec = m.cases[1].spec.as_table().unwrap();
        assert_eq!(spec["gyration"]["speedup"].as_float(), Some(10.0));
        assert_eq!(spec["specimen"]["binary"]["size_ratio"].as_float(), Some(0.25));
        assert_eq!(m.cases[6].spec["gyration"]["gyrations"].as_integer(), Some(3));
        // Seeds depend on the id only.
        assert_eq!(m.cases[3].seed, case_seed(5, &m.cases[3].id));
        let ids: std::collections::HashSet<u64> = m.cases.iter().map(|c| c.seed).collect();
        assert_eq!(ids.len(), 7);
        assert!(Manifest::parse("name = \"x\"\nbase_seed = 1\n", Path::new("."), "m").is_err());
        assert!(Manifest::parse(
            "name = \"x\"\nbase_seed = 1\n[[case]]\nid = \"a\"\n[[case]]\nid = \"a\"\n",
            Path::new("."),
            "m"
        )
        .is_err());
        assert!(Manifest::parse("name = 3", Path::new("."), "m").is_err());
    }

    #[test]
    fn shards_from_each_launcher() {
        assert_eq!(Shard::detect(None, env(&[])).unwrap(), Shard { index: 0, count: 1, source: ShardSource::Single });
        let s = Shard::detect(
            None,
            env(&[("SLURM_ARRAY_TASK_ID", "4"), ("SLURM_ARRAY_TASK_COUNT", "4"), ("SLURM_ARRAY_TASK_MIN", "1")]),
        )
        .unwrap();
        assert_eq!((s.index, s.count, s.source), (3, 4, ShardSource::SlurmArray));
        let s = Shard::detect(None, env(&[("SLURM_PROCID", "2"), ("SLURM_NTASKS", "3")])).unwrap();
        assert_eq!((s.index, s.count, s.source), (2, 3, ShardSource::SlurmTasks));
        let s = Shard::detect(None, env(&[("OMPI_COMM_WORLD_RANK", "1"), ("OMPI_COMM_WORLD_SIZE", "2")])).unwrap();
        assert_eq!((s.index, s.count, s.source), (1, 2, ShardSource::OpenMpi));
        let s = Shard::detect(None, env(&[("PMI_RANK", "0"), ("PMI_SIZE", "8")])).unwrap();
        assert_eq!((s.index, s.count, s.source), (0, 8, ShardSource::Pmi));
        // Explicit wins; bad values are refused with the variable named.
        let s = Shard::detect(Some("1/3"), env(&[("PMI_RANK", "0"), ("PMI_SIZE", "8")])).unwrap();
        assert_eq!((s.index, s.count, s.source), (1, 3, ShardSource::Explicit));
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let e = Shard::detect(None, env(&[("PMI_RANK", "x"), ("PMI_SIZE", "2")])).unwrap_err();
        assert!(e.to_string().contains("PMI_RANK"));
        assert!(Shard::detect(None, env(&[("PMI_RANK", "2"), ("PMI_SIZE", "2")])).is_err());
    }

    #[test]
    fn shards_partition_run_resume_and_merge() {
        let m = Manifest::parse(M, Path::new("."), "m").unwrap();
        let dir = std::env::temp_dir().join(format!("sgc-sweep-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let runner = |c: &Case| Ok(serde_json::json!({ "seed_mod": c.seed % 97, "id_len": c.id.len() }));
        // Shard 1 of 3 fails half-way through: its first case stays recorded and is skipped later.
        let shard1 = Shard::parse("1/3").unwrap();
        let mut calls = 0;
        let r = run_shard(&m, shard1, &dir, |c| {
            calls += 1;
            if calls == 2 {
                Err(SgcError::Data { what: "test", detail: "killed".into() })
            } else {
                runner(c)
            }
        });
        assert!(r.is_err());
        assert!(merge(&m, &dir).is_err(), "incomplete sweep must not merge");
        for s in ["0/3", "1/3", "2/3"] {
            let rep = run_shard(&m, Shard::parse(s).unwrap(), &dir, runner).unwrap();
            if s == "1/3" {
                assert_eq!(rep.skipped.len(), 1);
            }
        }
        let merged = merge(&m, &dir).unwrap();
        assert_eq!(merged.len(), 7);
        assert!(merged.iter().enumerate().all(|(i, r)| r.index == i && r.id == m.cases[i].id));
        // The same sweep in one shard gives identical results.
        let dir1 = dir.join("single");
        run_shard(&m, Shard::parse("0/1").unwrap(), &dir1, runner).unwrap();
        assert_eq!(merge(&m, &dir1).unwrap(), merged);
        // Another manifest's results are refused.
        let other = Manifest::parse(&M.replace("base_seed = 5", "base_seed = 6"), Path::new("."), "m").unwrap();
        assert!(merge(&other, &dir1).is_err());
        assert!(run_shard(&other, Shard::parse("0/1").unwrap(), &dir1, runner).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
