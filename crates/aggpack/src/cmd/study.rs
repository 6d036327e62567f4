//! `aggpack study`: the chapter-5 shape study (crate `shape-study`).
//!
//! * `study expand STUDY.toml [-o MANIFEST.toml]`: the study file as a sweep manifest, run with
//!   `aggpack sweep run MANIFEST.toml --out DIR [--shard i/N]` (Slurm arrays and `mpirun` as any sweep).
//! * `study case MANIFEST.toml --id ID`: one case in the foreground, its record as JSON (a check of a setting).
//! * `study analyse MANIFEST.toml [--out DIR] [--json]`: the merged sweep's analysis (Tables 5.5-5.6 and the
//!   figures' data) as text or JSON, and with `--plots DIR` the figures ([`super::study_plots`]).

use anyhow::Context;
use sgc_sim::sweep::{merge, Case, Manifest};
use shape_study::case::CaseRecord;
use shape_study::spec::{CaseSpec, StudySpec};
use std::path::PathBuf;

/// Options of `aggpack study`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Expand a study file into a sweep manifest.
    Expand {
        /// The study file (TOML; example: fixtures/examples/study/shape-reduced.toml).
        study: PathBuf,
        /// Write the manifest here (default: standard output).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Run one case of an expanded study and print its record (JSON).
    Case {
        /// The manifest.
        manifest: PathBuf,
        /// The case id.
        #[arg(long)]
        id: String,
        /// Threads of the compactor (default: the case's).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Analyse a merged study: correlations, Box-Cox, the Table 5.5-5.6 models, coordination, F&E.
    Analyse {
        /// The manifest.
        manifest: PathBuf,
        /// Output folder of the shards (default: `<manifest stem>.out` beside it).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Analyse the cases found so far instead of refusing an incomplete sweep.
        #[arg(long)]
        partial: bool,
        /// Write the figures (5.16-5.21) into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Figure format: svg or png.
        #[arg(long, default_value = "svg")]
        format: String,
    },
}

/// A progress observer for the foreground case: a line on stderr per gyration.
struct Progress;
impl sgc_sim::Observer for Progress {
    fn phase(&mut self, name: &str, _expected_steps: u64) {
        eprintln!("  phase {name}");
    }
    fn gyration(&mut self, r: &sgc_sim::GyrationRecord) {
        eprintln!("  gyration {:>3}: {:.3} %Gmm, h {:.3} mm", r.gyration, r.pct_gmm, r.height_mm);
    }
}

/// Runs one shape-study case of a sweep (the runner `aggpack sweep run` calls for `study = "shape"` cases).
pub fn run_case(
    case: &Case,
    threads: Option<usize>,
    observer: &mut impl sgc_sim::Observer,
) -> Result<serde_json::Value, sgc_sim::SgcError> {
    let err = |e: shape_study::StudyError| sgc_sim::SgcError::Data { what: "shape-study case", detail: e.to_string() };
    let mut spec = CaseSpec::from_value(&case.spec, &case.id).map_err(err)?;
    if let Some(t) = threads {
        spec.common.compactor.insert("threads".into(), toml::Value::Integer(t as i64));
    }
    let record = shape_study::case::run(&spec, &case.id, case.seed, observer).map_err(err)?;
    let mut v = serde_json::to_value(&record)
        .map_err(|e| sgc_sim::SgcError::Data { what: "shape-study record", detail: e.to_string() })?;
    v["provenance"] = serde_json::json!({
        "aggpack_version": env!("CARGO_PKG_VERSION"),
        "cpu": cpu_model(),
        "case_id": case.id,
    });
    Ok(v)
}

/// The CPU model from /proc/cpuinfo (empty where there is none).
pub fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_default()
}

/// The records of a merged (or partial) sweep, with their ids.
pub fn records(
    manifest: &std::path::Path,
    out: Option<PathBuf>,
    partial: bool,
) -> anyhow::Result<Vec<(String, CaseRecord)>> {
    let m = Manifest::load(manifest)?;
    let dir = out.unwrap_or_else(|| manifest.with_extension("out"));
    let merged = if partial {
        let mut all = Vec::new();
        for e in std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))? {
            let p = e?.path();
            if p.extension().is_some_and(|x| x == "jsonl") {
                for (n, line) in std::fs::read_to_string(&p)?.lines().enumerate() {
                    if let Ok(r) = serde_json::from_str::<sgc_sim::sweep::CaseResult>(line) {
                        if r.manifest == m.hash {
                            all.push(r);
                        }
                    } else if !line.trim().is_empty() {
                        eprintln!("{}:{}: not a case line (left out)", p.display(), n + 1);
                    }
                }
            }
        }
        all.sort_by_key(|r| r.index);
        all
    } else {
        merge(&m, &dir)?
    };
    merged
        .into_iter()
        .map(|r| {
            let rec: CaseRecord = serde_json::from_value(r.result.clone())
                .with_context(|| format!("case {}: not a shape-study record", r.id))?;
            Ok((r.id, rec))
        })
        .collect()
}

/// Runs `aggpack study`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.action {
        Action::Expand { study, output } => {
            let s = StudySpec::load(&study)?;
            let text = s.manifest()?;
            let n = s.cases()?.len();
            match output {
                Some(p) => {
                    crate::files::write_bytes(&p, text.as_bytes())?;
                    eprintln!("study {}: {n} cases in {}", s.name, crate::files::name(&p));
                }
                None => crate::out::text(&text)?,
            }
        }
        Action::Case { manifest, id, threads } => {
            let m = Manifest::load(&manifest)?;
            let case = m.cases.iter().find(|c| c.id == id).with_context(|| {
                format!(
                    "--id {id}: no such case in {} (first: {:?})",
                    manifest.display(),
                    m.cases.first().map(|c| &c.id)
                )
            })?;
            let mut progress = Progress;
            let mut observer = crate::paraview::WithSnapshots { inner: &mut progress, out: Default::default() };
            let v = run_case(case, threads, &mut observer)?;
            crate::out::json(&v)?;
        }
        Action::Analyse { manifest, out, json, partial, plots, format } => {
            if !matches!(format.as_str(), "svg" | "png") {
                anyhow::bail!("--format {format:?}: use svg or png");
            }
            let recs = records(&manifest, out, partial)?;
            let a = shape_study::analysis::analyse(&recs)?;
            if let Some(dir) = plots {
                for f in super::study_plots::write_all(&dir, &format, &a, &recs)? {
                    eprintln!("wrote {f}");
                }
            }
            if json {
                crate::out::text(&format!("{}\n", serde_json::to_string_pretty(&a)?))?;
            } else {
                crate::out::text(&a.to_text())?;
            }
        }
    }
    Ok(())
}
