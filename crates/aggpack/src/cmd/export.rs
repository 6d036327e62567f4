//! `aggpack export liggghts|lammps SCENE.toml -o DIR`: a dem-core scene file as a LIGGGHTS or LAMMPS input deck,
//! data file (and mesh files of moving walls), to run under `mpirun -np N` (`peer-io`).
//!
//! `aggpack export liggghts SPEC.toml -o DIR`: a compactor spec (`aggpack sgc run` format) is prepared and loaded
//! here (`sgc-sim`), and the seated specimen with the mould, the servo ram and the gyration is written for
//! LIGGGHTS (`peer_io::compactor`); `aggpack import DIR` reads the run back as the compactor's report.
//!
//! What the peer expresses differently is printed and written into the deck's header; what it cannot express
//! (a Burgers law, Cundall damping, a tilted cylinder, ...) is refused naming the scene field.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use dem_core::SceneFile;
use peer_io::{export_scene, ExportOptions, Peer};

/// `aggpack export ...`
#[derive(Parser, Debug)]
pub struct Args {
    /// The peer: `liggghts` or `lammps`.
    peer: String,
    /// The DEM scene file (TOML, as `aggpack dem run` reads), or a compactor spec (`aggpack sgc run`).
    scene: PathBuf,
    /// Output folder (created).
    #[arg(short = 'o', long)]
    out: PathBuf,
    /// Dump atoms and pair contacts every this many steps (default: a tenth of the run; a compactor spec: once per
    /// gyration).
    #[arg(long)]
    dump_every: Option<u64>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Entry point.
pub fn run(a: Args) -> Result<()> {
    let peer = Peer::parse(&a.peer).map_err(|_| anyhow::anyhow!("PEER = {:?}: expected liggghts or lammps", a.peer))?;
    let text = std::fs::read_to_string(&a.scene).with_context(|| format!("reading {}", a.scene.display()))?;
    if text.contains("[mould]") || text.contains("[specimen]") {
        return compactor(&a, peer);
    }
    let file = SceneFile::parse(&text, &a.scene)?;
    let scene = file.build()?;
    let every = match a.dump_every {
        Some(0) => anyhow::bail!("--dump-every 0: must be at least 1"),
        Some(k) => k,
        None => (file.simulation.steps / 10).max(1),
    };
    let deck = export_scene(&file, &scene, &ExportOptions { peer, dump_every: every })?;
    deck.write(&a.out)?;
    let run = deck.run_command(2);
    if a.json {
        let v = serde_json::json!({
            "peer": peer.name(),
            "out": a.out.display().to_string(),
            "spheres": scene.spheres().len(),
            "walls": scene.walls().len(),
            "dump_every": every,
            "run": run,
            "notes": deck.notes,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "wrote {} ({} spheres, {} walls) for {}",
            a.out.display(),
            scene.spheres().len(),
            scene.walls().len(),
            peer.name()
        );
        println!("run there: {run}");
        println!(
            "then: aggpack import {}/{} --pairs {}/{}",
            a.out.display(),
            peer_io::export::ATOMS_DUMP,
            a.out.display(),
            peer_io::export::PAIRS_DUMP
        );
        for n in &deck.notes {
            println!("note: {n}");
        }
    }
    Ok(())
}

/// A compactor spec: prepared and loaded here, exported before its first gyration step.
fn compactor(a: &Args, peer: Peer) -> Result<()> {
    use sgc_sim::compactor::{CompactorLaw, Gyrator};
    use sgc_sim::spec::ContactModel;
    let spec = sgc_sim::SgcSpec::load(&a.scene).with_context(|| format!("reading {}", a.scene.display()))?;
    if a.dump_every == Some(0) {
        anyhow::bail!("--dump-every 0: must be at least 1");
    }
    fn go<L: CompactorLaw>(
        spec: &sgc_sim::SgcSpec,
        peer: Peer,
        every: Option<u64>,
    ) -> Result<(peer_io::Deck, peer_io::compactor::CompactorRun)> {
        let g = Gyrator::<L>::prepare(spec, &mut sgc_sim::Silent)?;
        let every = every.unwrap_or_else(|| ((g.kinematics().period_s() / g.dt_s()).ceil() as u64).max(1));
        Ok(peer_io::compactor::export_compactor(spec, &g, &ExportOptions { peer, dump_every: every })?)
    }
    // Refused before the preparation, which takes most of the time.
    peer_io::compactor::check_compactor(&spec, peer)?;
    let (deck, run) = match spec.material.contact {
        ContactModel::LinearCoulomb => go::<dem_core::law::LinearCoulomb>(&spec, peer, a.dump_every)?,
        ContactModel::HertzMindlin => go::<dem_core::law::HertzMindlin>(&spec, peer, a.dump_every)?,
        ContactModel::Burgers => go::<dem_core::law::BurgersLaw>(&spec, peer, a.dump_every)?,
    };
    deck.write(&a.out)?;
    let cmd = deck.run_command(2);
    if a.json {
        let v = serde_json::json!({
            "peer": peer.name(),
            "out": a.out.display().to_string(),
            "compactor": run,
            "run": cmd,
            "notes": deck.notes,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "wrote {} (compactor specimen {}: {} spheres, loaded height {:.3} mm, {} gyrations in {} steps) for {}",
            a.out.display(),
            run.name,
            run.spheres,
            run.loaded_height_m * 1e3,
            run.gyrations,
            run.steps,
            peer.name()
        );
        println!("run there: {cmd}");
        println!("then: aggpack import {}", a.out.display());
        for n in &deck.notes {
            println!("note: {n}");
        }
    }
    Ok(())
}
