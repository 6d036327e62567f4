//! `cargo xtask peer-compactor [SPECS...]`: a compactor specimen prepared by `sgc-sim`, exported to LIGGGHTS
//! (`peer_io::compactor`), run under `mpirun -np N` for each rank count (dev only: `scripts/install-peers.sh`) and
//! read back, beside dem-core's gyrations of the same loaded specimen: with its contact history (the compactor's
//! own run), with the history cleared (`Scene::clear_contact_history`, the state the peer starts from), and from
//! that state with the servo the peer runs (`Gyrator::hold_servo_gain`: LIGGGHTS's proportional controller at the
//! seated plate stiffness, no creep feed-forward), which separates the two codes from their two servos.
//!
//! Prints %Gmm per gyration, the final height, CN_c and the zone solid fraction of each run, and the spread of
//! the peer over rank counts (its run-to-run floor: the rank count changes the summation order). LIGGGHTS writes
//! its screen output to `screen.txt` (with `-screen none` LIGGGHTS-PUBLIC 3.8 crashes reading a mesh file).

use anyhow::{bail, Context, Result};
use clap::Parser;
use dem_core::law::{HertzMindlin, LinearCoulomb};
use peer_io::{ExportOptions, Peer};
use sgc_sim::compactor::{CompactorLaw, Gyrator};
use sgc_sim::spec::ContactModel;
use sgc_sim::{SgcReport, SgcSpec};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The ram moved by this fraction of the loaded height: dem-core's perturbed run.
const NUDGE: f64 = 1e-12;
/// The name of that run.
const NUDGED: &str = "dem-core, history cleared, ram moved 1e-12 h";
/// dem-core from the peer's state with the peer's servo.
const PEER_SERVO: &str = "dem-core, history cleared, LIGGGHTS's servo";

/// Arguments.
#[derive(Parser, Debug)]
pub struct PeerCompactorArgs {
    /// Compactor specs (default: the linear and Hertz peer specimens of fixtures/examples/sgc).
    specs: Vec<PathBuf>,
    /// MPI rank counts of the LIGGGHTS runs.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    ranks: Vec<usize>,
    /// Work folder.
    #[arg(long, default_value = "target/peer-compactor")]
    work: PathBuf,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// One run's compaction as both codes report it.
#[derive(serde::Serialize)]
struct Run {
    spec: String,
    code: String,
    ranks: usize,
    wall_s: f64,
    pct_gmm: Vec<f64>,
    height_mm: Vec<f64>,
    cn_c: Option<f64>,
    zone_solid_fraction: f64,
}

fn ours_run(spec: &str, code: &str, r: &SgcReport, wall_s: f64) -> Run {
    Run {
        spec: spec.into(),
        code: code.into(),
        ranks: 1,
        wall_s,
        pct_gmm: r.pct_gmm(),
        height_mm: r.heights_mm(),
        cn_c: r.measures.cn_c,
        zone_solid_fraction: r.measures.zone_solid_fraction,
    }
}

/// Gyrates a copy of the prepared specimen (restored from its checkpoint bytes: the same bits) to the end, with
/// the contact history cleared or not, and the ram moved down by `nudge` times the loaded height (a round-off
/// sized change whose growth over the run is dem-core's run-to-run floor, as the rank count is the peer's).
/// With `hold`, the servo's gain is held at that plate stiffness (the peer's controller).
fn gyrate<L: CompactorLaw>(
    spec: &SgcSpec,
    bytes: &[u8],
    clear: bool,
    nudge: f64,
    hold: Option<f64>,
) -> Result<(SgcReport, f64)> {
    let mut g = Gyrator::<L>::from_checkpoint_bytes(spec, bytes, Path::new("prepared"))?;
    if let Some(k) = hold {
        g.hold_servo_gain(k)?;
    }
    if clear {
        g.scene_mut().clear_contact_history();
    }
    if nudge != 0.0 {
        let m = g.mould();
        if let Some(w) = g.scene_mut().wall_mut(m.top_wall) {
            if let dem_core::WallShape::Plane { point_m, .. } = &mut w.shape {
                point_m[2] -= nudge * m.loaded_height_m;
            }
        }
    }
    let t0 = Instant::now();
    while g.gyrations_done() < spec.gyration.gyrations {
        g.step()?;
    }
    let wall = t0.elapsed().as_secs_f64();
    Ok((g.finish(false)?, wall))
}

fn liggghts(dir: &Path, ranks: usize) -> Result<f64> {
    let mut c = Command::new("nice");
    c.args(["-n", "10"]);
    if ranks > 1 {
        c.args(["mpirun", "-np", &ranks.to_string(), "--oversubscribe"]);
    }
    c.args(["liggghts", "-in", peer_io::export::INPUT_FILE, "-log", "log.txt", "-screen", "screen.txt"])
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .current_dir(dir);
    let t0 = Instant::now();
    let out = c.output().context("starting liggghts (scripts/install-peers.sh installs it)")?;
    let wall = t0.elapsed().as_secs_f64();
    if !out.status.success() {
        let log = std::fs::read_to_string(dir.join("log.txt")).unwrap_or_default();
        let tail: String =
            log.lines().rev().take(15).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join("\n");
        bail!("liggghts failed ({}) in {}:\n{tail}", out.status, dir.display());
    }
    Ok(wall)
}

fn compare<L: CompactorLaw>(path: &Path, spec: &SgcSpec, a: &PeerCompactorArgs, runs: &mut Vec<Run>) -> Result<()> {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let g = Gyrator::<L>::prepare(spec, &mut sgc_sim::Silent)?;
    let every = ((g.kinematics().period_s() / g.dt_s()).ceil() as u64).max(1);
    let (deck, info) =
        peer_io::compactor::export_compactor(spec, &g, &ExportOptions { peer: Peer::Liggghts, dump_every: every })?;
    let bytes = g.checkpoint_bytes();
    let k_c = Some(info.seated_plate_stiffness_n_m);
    for (code, clear, nudge, hold) in [
        ("dem-core", false, 0.0, None),
        ("dem-core, history cleared", true, 0.0, None),
        (NUDGED, true, NUDGE, None),
        (PEER_SERVO, true, 0.0, k_c),
    ] {
        let (r, w) = gyrate::<L>(spec, &bytes, clear, nudge, hold)?;
        runs.push(ours_run(&stem, code, &r, w));
    }
    for &n in &a.ranks {
        let dir = a.work.join(format!("{stem}.liggghts.np{n}"));
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
        deck.write(&dir)?;
        let wall = liggghts(&dir, n)?;
        let r = peer_io::compactor::import(&dir)?;
        runs.push(Run {
            spec: stem.clone(),
            code: "LIGGGHTS".into(),
            ranks: n,
            wall_s: wall,
            pct_gmm: r.gyrations.iter().map(|g| g.pct_gmm).collect(),
            height_mm: r.gyrations.iter().map(|g| g.height_mm).collect(),
            cn_c: r.measures.cn_c,
            zone_solid_fraction: r.measures.zone_solid_fraction,
        });
    }
    Ok(())
}

/// Entry point.
pub fn run(a: PeerCompactorArgs) -> Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let specs = if a.specs.is_empty() {
        vec![root.join("fixtures/examples/sgc/peer-linear.toml"), root.join("fixtures/examples/sgc/peer-hertz.toml")]
    } else {
        a.specs.clone()
    };
    let mut runs = Vec::new();
    for path in &specs {
        let mut spec = SgcSpec::load(path).with_context(|| format!("reading {}", path.display()))?;
        spec.threads = 1;
        match spec.material.contact {
            ContactModel::LinearCoulomb => compare::<LinearCoulomb>(path, &spec, &a, &mut runs)?,
            ContactModel::HertzMindlin => compare::<HertzMindlin>(path, &spec, &a, &mut runs)?,
            ContactModel::Burgers => bail!("{}: the peers have no Burgers law", path.display()),
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&runs)?);
        return Ok(());
    }
    println!("| spec | code | ranks | wall s | %Gmm N=1 | %Gmm last | height last (mm) | CN_c | zone solid fraction |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in &runs {
        let f = |v: &[f64], k: usize| v.get(k).map_or("-".to_string(), |x| format!("{x:.3}"));
        let last = r.pct_gmm.len().saturating_sub(1);
        println!(
            "| {} | {} | {} | {:.1} | {} | {} ({} gyr.) | {} | {} | {:.4} |",
            r.spec,
            r.code,
            r.ranks,
            r.wall_s,
            f(&r.pct_gmm, 0),
            f(&r.pct_gmm, last),
            r.pct_gmm.len(),
            f(&r.height_mm, last),
            r.cn_c.map_or("-".into(), |c| format!("{c:.3}")),
            r.zone_solid_fraction
        );
    }
    // Each code's floor (the peer over rank counts, dem-core against its perturbed run) and the distance of
    // dem-core's run from the peer's state (history cleared) to the peer's mean, per gyration and in CN_c.
    for spec in specs.iter().filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned())) {
        let of = |code: &str| runs.iter().filter(|r| r.spec == spec && r.code == code).collect::<Vec<&Run>>();
        let (peer, cleared, nudged) = (of("LIGGGHTS"), of("dem-core, history cleared"), of(NUDGED));
        let (Some(c), Some(p)) = (cleared.first(), nudged.first()) else { continue };
        let n = peer.iter().map(|r| r.pct_gmm.len()).chain([c.pct_gmm.len(), p.pct_gmm.len()]).min().unwrap_or(0);
        if peer.is_empty() || n == 0 {
            continue;
        }
        let spread = |v: &[f64]| {
            v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - v.iter().cloned().fold(f64::INFINITY, f64::min)
        };
        let peer_floor =
            (0..n).map(|k| spread(&peer.iter().map(|r| r.pct_gmm[k]).collect::<Vec<_>>())).fold(0.0, f64::max);
        let ours_floor = (0..n).map(|k| (c.pct_gmm[k] - p.pct_gmm[k]).abs()).fold(0.0, f64::max);
        let mean = |k: usize| peer.iter().map(|r| r.pct_gmm[k]).sum::<f64>() / peer.len() as f64;
        let gap = (0..n).map(|k| (c.pct_gmm[k] - mean(k)).abs()).fold(0.0, f64::max);
        if let Some(h) = of(PEER_SERVO).first().filter(|h| h.pct_gmm.len() >= n) {
            let gap_servo = (0..n).map(|k| (h.pct_gmm[k] - mean(k)).abs()).fold(0.0, f64::max);
            println!(
                "{spec}: dem-core from the peer's state with the peer's servo against the LIGGGHTS mean: largest \
                 {gap_servo:.3}, first gyration {:+.3}, last {:+.3}",
                h.pct_gmm[0] - mean(0),
                h.pct_gmm[n - 1] - mean(n - 1)
            );
        }
        let cn = |r: &&Run| r.cn_c.unwrap_or(f64::NAN);
        let peer_cn: Vec<f64> = peer.iter().map(cn).collect();
        let peer_cn_mean = peer_cn.iter().sum::<f64>() / peer_cn.len() as f64;
        println!(
            "{spec}: %Gmm floor (largest over gyrations): LIGGGHTS over rank counts {peer_floor:.3}, dem-core \
             perturbed {ours_floor:.3}; dem-core from the peer's state against the LIGGGHTS mean: largest {gap:.3}, \
             last gyration {:+.3}",
            c.pct_gmm[n - 1] - mean(n - 1)
        );
        println!(
            "{spec}: CN_c floor: LIGGGHTS {:.3}, dem-core {:.3}; dem-core from the peer's state against the LIGGGHTS \
             mean {:+.3}",
            spread(&peer_cn),
            (cn(c) - cn(p)).abs(),
            cn(c) - peer_cn_mean
        );
    }
    Ok(())
}
