//! `aggpack sweep run MANIFEST [--shard i/N] [--out DIR]` and `aggpack sweep merge MANIFEST [--out DIR]`.
//! `-` reads the manifest from stdin: its `spec` path then resolves from the working directory, and `--out` is
//! required (the default output folder sits beside the manifest file).
//!
//! The shard comes from `--shard`, else from the launcher (Slurm array, `srun`, Open MPI, PMI): see
//! `sgc_sim::sweep`. Each case is an `aggpack sgc` run (its JSON summary is stored per case), or a shape-study case
//! (`study = "shape"`, `aggpack study`: its record is stored).

use anyhow::Context;
use sgc_sim::sweep::{merge, run_shard, Manifest, Shard};
use sgc_sim::SgcSpec;

/// Options of `aggpack sweep`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Run one shard of the sweep (all of it without a launcher).
    Run {
        /// The manifest (TOML; `-` reads stdin).
        manifest: std::path::PathBuf,
        /// Shard `i/N` (0-based); default: from the launcher's variables, else 0/1.
        #[arg(long)]
        shard: Option<String>,
        /// Output folder (default: `<manifest stem>.out` beside the manifest).
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Threads of each case (default: the case's spec); results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// The most particles a case may ask for (as `sgc run --max-particles`).
        #[arg(long, default_value_t = super::sgc::DEFAULT_MAX_PARTICLES)]
        max_particles: usize,
    },
    /// Gather the shards into one JSON array (every case exactly once).
    Merge {
        /// The manifest (TOML; `-` reads stdin).
        manifest: std::path::PathBuf,
        /// Output folder of the shards.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
    },
}

/// The output folder: `--out`, else `<manifest stem>.out` beside the manifest (a manifest from stdin has none).
fn out_dir(manifest: &std::path::Path, out: Option<std::path::PathBuf>) -> anyhow::Result<std::path::PathBuf> {
    match out {
        Some(dir) => Ok(dir),
        None if crate::files::is_std(manifest) => {
            anyhow::bail!("a manifest read from stdin (`-`) has no folder to put its results beside: give --out DIR")
        }
        None => Ok(manifest.with_extension("out")),
    }
}

/// Reads the manifest file, or stdin for `-` (its relative `spec` path then from the working directory).
fn load(manifest: &std::path::Path) -> anyhow::Result<Manifest> {
    if crate::files::is_std(manifest) {
        let text = crate::files::read_text(manifest)?;
        return Ok(Manifest::parse(&text, std::path::Path::new("."), "stdin")?);
    }
    Ok(Manifest::load(manifest)?)
}

/// Runs `aggpack sweep`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.action {
        Action::Run { manifest, shard, out, threads, max_particles } => {
            let dir = out_dir(&manifest, out)?;
            let m = load(&manifest)?;
            let shard = Shard::detect(shard.as_deref(), |k| std::env::var(k).ok())?;
            eprintln!(
                "sweep {}: shard {}/{} ({:?}), {} cases in all",
                m.name,
                shard.index,
                shard.count,
                shard.source,
                m.cases.len()
            );
            for case in m.cases.iter().filter(|c| !shape_study::spec::CaseSpec::is_shape_case(&c.spec)) {
                let spec = SgcSpec::from_value(case.spec.clone(), &case.id)?;
                super::sgc::check_size(&spec, max_particles).with_context(|| {
                    format!("{}: case {} ({})", crate::files::name(&manifest), case.index + 1, case.id)
                })?;
            }
            let rep = run_shard(&m, shard, &dir, |case| {
                if shape_study::spec::CaseSpec::is_shape_case(&case.spec) {
                    let t0 = std::time::Instant::now();
                    let v = super::study::run_case(case, threads, &mut snapshots(&mut sgc_sim::Silent))?;
                    eprintln!(
                        "  case {} {} in {:.1} s",
                        case.id,
                        v["status"].as_str().unwrap_or("?"),
                        t0.elapsed().as_secs_f64()
                    );
                    return Ok(v);
                }
                let spec = SgcSpec::from_value(case.spec.clone(), &case.id)?;
                let spec = SgcSpec {
                    seed: case.seed,
                    name: case.id.clone(),
                    threads: threads.unwrap_or(spec.threads),
                    ..spec
                };
                let r = sgc_sim::run(&spec, &mut snapshots(&mut sgc_sim::Silent))?;
                crate::out::check_finite(&r).map_err(|e| sgc_sim::SgcError::Data {
                    what: "the case's report",
                    detail: format!("case {}: {e}", case.id),
                })?;
                eprintln!("  case {} done in {:.1} s", case.id, r.wall_time_s);
                Ok(super::sgc::summary(&r))
            })
            .with_context(|| format!("sweep {}", crate::files::name(&manifest)))?;
            crate::out::json_line(&rep)?;
        }
        Action::Merge { manifest, out } => {
            let dir = out_dir(&manifest, out)?;
            let merged = merge(&load(&manifest)?, &dir)?;
            crate::out::json(&merged)?;
        }
    }
    Ok(())
}

/// A case's observer: silent, writing the snapshots its spec asks for (`output.vtk_every`).
fn snapshots(silent: &mut sgc_sim::Silent) -> crate::paraview::WithSnapshots<'_, sgc_sim::Silent> {
    crate::paraview::WithSnapshots { inner: silent, out: crate::paraview::SgcSnapshots::new(false) }
}
