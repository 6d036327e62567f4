//! `aggpack export liggghts|lammps SCENE.toml -o DIR`: a dem-core scene file as a LIGGGHTS or LAMMPS input deck,
//! data file (and mesh files of moving walls), to run under `mpirun -np N` (`peer-io`).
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
    /// The DEM scene file (TOML, as `aggpack dem run` reads).
    scene: PathBuf,
    /// Output folder (created).
    #[arg(short = 'o', long)]
    out: PathBuf,
    /// Dump atoms and pair contacts every this many steps (default: a tenth of the run).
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
    if text.contains("[mould]") && text.contains("[specimen]") {
        anyhow::bail!(
            "{}: a compactor specimen; `aggpack export` takes DEM scene files (`aggpack dem run` format) only",
            a.scene.display()
        );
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
