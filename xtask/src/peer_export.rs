//! `cargo xtask peer-export`: scene files exported with `peer-io`, run by LIGGGHTS and LAMMPS under
//! `mpirun -np N` (dev only: `scripts/install-peers.sh`), read back and measured, beside dem-core's run of the
//! same file: packing fraction and coordination in the `[analysis]` box, contacts, 2C/N.
//!
//! `--commit-dumps DIR` copies each run's deck, log tail and dumps there (the small committed dumps that the
//! `peer-io` parser tests read, `fixtures/peers/export/runs/`). Runs go under `nice -n 10`.

use anyhow::{bail, Context, Result};
use clap::Parser;
use dem_core::SceneFile;
use peer_io::dump::{pair_contacts, Atoms};
use peer_io::report::{analyse, FrameReport, ImportOptions};
use peer_io::{export_scene, ExportOptions, Peer};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Arguments.
#[derive(Parser, Debug)]
pub struct PeerExportArgs {
    /// Scene files (default: the linear cylinder and the Hertz steel mould examples).
    scenes: Vec<PathBuf>,
    /// Peers to run (`liggghts`, `lammps`).
    #[arg(long, value_delimiter = ',', default_value = "liggghts,lammps")]
    peers: Vec<String>,
    /// MPI ranks.
    #[arg(long, default_value_t = 2)]
    ranks: usize,
    /// Dump every this many steps (default: half the run: frames at 0, the middle and the end).
    #[arg(long)]
    dump_every: Option<u64>,
    /// Work folder.
    #[arg(long, default_value = "target/peer-export")]
    work: PathBuf,
    /// Copy decks and dumps into this folder.
    #[arg(long)]
    commit_dumps: Option<PathBuf>,
    /// Skip dem-core's runs.
    #[arg(long)]
    no_ours: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Row {
    scene: String,
    code: String,
    ranks: usize,
    wall_s: f64,
    report: FrameReport,
}

fn measure(file: &SceneFile, atoms: &Atoms, pairs: Option<&[peer_io::dump::PairContact]>) -> Result<FrameReport> {
    let opts = ImportOptions {
        box_m: file.analysis.as_ref().map(|a| (a.box_min_m, a.box_max_m)),
        rdf_rel_tol: 0.02,
        ..Default::default()
    };
    Ok(analyse(atoms, pairs, &opts)?)
}

fn ours(file: &SceneFile) -> Result<(FrameReport, f64)> {
    let mut s = file.build()?;
    let t0 = Instant::now();
    let r = s.run(file.simulation.steps);
    if let Some(stop) = r.stop {
        bail!("dem-core stopped: {stop:?}");
    }
    let wall = t0.elapsed().as_secs_f64();
    let sp = s.spheres();
    let atoms = Atoms {
        timestep: s.step_count(),
        id: (1..=sp.len() as u64).collect(),
        type_id: vec![1; sp.len()],
        pos_m: sp.pos.clone(),
        radius_m: sp.radius.clone(),
        force_n: None,
    };
    if s.clumps().is_some() {
        // dem-core's contact list: the pairs between clumps (as the peer's neighbour list excludes those inside one).
        let pairs: Vec<peer_io::dump::PairContact> = s
            .contact_forces()
            .iter()
            .map(|c| peer_io::dump::PairContact {
                id_i: c.i as u64 + 1,
                id_j: c.j as u64 + 1,
                force_on_i_n: c.force_on_i_n(),
            })
            .collect();
        return Ok((measure(file, &atoms, Some(&pairs))?, wall));
    }
    // Contacts by overlap, as the peers' pair dumps list the pairs in touch.
    Ok((measure(file, &atoms, None)?, wall))
}

fn run_peer(file: &SceneFile, peer: Peer, a: &PeerExportArgs, dir: &Path) -> Result<(FrameReport, f64)> {
    let scene = file.build()?;
    let every = a.dump_every.unwrap_or((file.simulation.steps / 2).max(1));
    let deck = export_scene(file, &scene, &ExportOptions { peer, dump_every: every })?;
    if dir.exists() {
        std::fs::remove_dir_all(dir)?;
    }
    deck.write(dir)?;
    let bin = match peer {
        Peer::Liggghts => "liggghts",
        Peer::Lammps => "lmp",
    };
    let mut c = Command::new("nice");
    c.args(["-n", "10"]);
    if a.ranks > 1 {
        c.args(["mpirun", "-np", &a.ranks.to_string(), "--oversubscribe"]);
    }
    c.args([bin, "-in", peer_io::export::INPUT_FILE, "-log", "log.txt", "-screen", "none"])
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .current_dir(dir);
    let t0 = Instant::now();
    let out = c.output().with_context(|| format!("starting {bin} (scripts/install-peers.sh installs it)"))?;
    let wall = t0.elapsed().as_secs_f64();
    if !out.status.success() {
        let log = std::fs::read_to_string(dir.join("log.txt")).unwrap_or_default();
        let tail: String =
            log.lines().rev().take(15).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join("\n");
        bail!("{bin} failed ({}) in {}:\n{tail}\n{}", out.status, dir.display(), String::from_utf8_lossy(&out.stderr));
    }
    let ap = dir.join(peer_io::export::ATOMS_DUMP);
    let pp = dir.join(peer_io::export::PAIRS_DUMP);
    let frames = peer_io::read_dump(&ap)?;
    let pframes = peer_io::read_dump(&pp)?;
    let last = frames.last().context("no frame")?;
    let atoms = Atoms::from_frame(last, &ap.display().to_string())?;
    let pf = pframes.iter().find(|f| f.timestep == last.timestep).context("no pair frame at the last step")?;
    let pairs = pair_contacts(pf, &pp.display().to_string())?;
    Ok((measure(file, &atoms, Some(&pairs))?, wall))
}

/// Entry point.
pub fn run(a: PeerExportArgs) -> Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let scenes = if a.scenes.is_empty() {
        vec![
            root.join("fixtures/examples/dem/small_generated_cylinder.toml"),
            root.join("fixtures/examples/dem/steel_mould_pairs.toml"),
        ]
    } else {
        a.scenes.clone()
    };
    let mut rows = Vec::new();
    for path in &scenes {
        let file = SceneFile::load(path)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if !a.no_ours {
            let (r, w) = ours(&file)?;
            rows.push(Row { scene: stem.clone(), code: "dem-core".into(), ranks: 1, wall_s: w, report: r });
        }
        for p in &a.peers {
            let peer = Peer::parse(p)?;
            let dir = a.work.join(format!("{stem}.{}", peer.name()));
            let (r, w) = run_peer(&file, peer, &a, &dir)?;
            rows.push(Row { scene: stem.clone(), code: peer.name().into(), ranks: a.ranks, wall_s: w, report: r });
            if let Some(dest) = &a.commit_dumps {
                let d = dest.join(format!("{stem}.{}", peer.name()));
                std::fs::create_dir_all(&d)?;
                for f in [peer_io::export::ATOMS_DUMP, peer_io::export::PAIRS_DUMP] {
                    std::fs::copy(dir.join(f), d.join(f)).with_context(|| format!("copying {f}"))?;
                }
            }
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!("| scene | code | ranks | wall s | spheres | contacts | 2C/N | box packing fraction | box Z |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let (pf, z) =
            r.report.box_analysis.map_or((f64::NAN, f64::NAN), |b| (b.packing_fraction, b.coordination_number));
        println!(
            "| {} | {} | {} | {:.1} | {} | {} | {:.3} | {:.4} | {:.3} |",
            r.scene,
            r.code,
            r.ranks,
            r.wall_s,
            r.report.spheres,
            r.report.contacts,
            r.report.coordination_number_all,
            pf,
            z
        );
    }
    Ok(())
}
