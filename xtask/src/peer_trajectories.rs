//! `cargo xtask peer-trajectories`: reruns LIGGGHTS on the small scenes of `xtask/peers/` (`pair_impact`,
//! `pair_roll`, `wall_roll`) and writes their trajectories to `fixtures/peers/liggghts/<scene>.csv`, which
//! `crates/dem-core/tests/liggghts_trajectories.rs` compares dem-core against step for step. LIGGGHTS is a
//! development tool here (`scripts/install-peers.sh`); the tests read only the committed files.
//!
//! With `--check`, only compares what LIGGGHTS writes now with the committed files (to 1e-12 of each value's
//! scale, as a rerun on another CPU may round differently) and changes nothing.
use crate::bench_peers::peers::on_path;
use crate::fixtures::workspace_root;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::process::Command;

/// Arguments of `peer-trajectories`.
#[derive(Args, Debug)]
pub struct PeerTrajectoryArgs {
    /// Compare with the committed files instead of writing them.
    #[arg(long)]
    pub check: bool,
}

/// The scenes: input script and data file in `xtask/peers/`.
const SCENES: [(&str, &str); 3] =
    [("pair_impact", "pair_impact.data"), ("pair_roll", "pair_impact.data"), ("wall_roll", "wall_roll.data")];

const HEADER: &str = "step,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s";

/// LIGGGHTS's custom dump (`id x y z vx vy vz omegax omegay omegaz`, sorted by id) as CSV rows with the step.
fn dump_to_csv(dump: &str) -> Result<String> {
    let mut out = String::from(HEADER);
    out.push('\n');
    let mut lines = dump.lines();
    let (mut step, mut atoms) = (String::new(), 0usize);
    while let Some(l) = lines.next() {
        if l.starts_with("ITEM: TIMESTEP") {
            step = lines.next().context("dump ends after ITEM: TIMESTEP")?.trim().to_string();
        } else if l.starts_with("ITEM: NUMBER OF ATOMS") {
            atoms = lines.next().context("dump ends after ITEM: NUMBER OF ATOMS")?.trim().parse()?;
        } else if l.starts_with("ITEM: ATOMS") {
            for _ in 0..atoms {
                let row = lines.next().context("dump ends inside an ITEM: ATOMS block")?;
                let f: Vec<&str> = row.split_whitespace().collect();
                if f.len() != 10 {
                    bail!("dump row has {} fields, 10 expected: {row}", f.len());
                }
                out.push_str(&format!("{step},{}\n", f.join(",")));
            }
        }
    }
    Ok(out)
}

/// The largest difference between two trajectory files, each value scaled (1 mm, 1 m/s, 100 rad/s).
fn largest_difference(a: &str, b: &str) -> Result<f64> {
    const SCALE: [f64; 9] = [1e-3, 1e-3, 1e-3, 1.0, 1.0, 1.0, 100.0, 100.0, 100.0];
    let (ra, rb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    if ra.len() != rb.len() {
        bail!("{} rows against {}", ra.len(), rb.len());
    }
    let mut worst: f64 = 0.0;
    for (x, y) in ra.iter().zip(&rb).skip(1) {
        let (fx, fy): (Vec<&str>, Vec<&str>) = (x.split(',').collect(), y.split(',').collect());
        if fx.len() != 11 || fy.len() != 11 || fx[..2] != fy[..2] {
            bail!("rows differ in shape or step/id: {x} / {y}");
        }
        for k in 0..9 {
            let (u, v): (f64, f64) = (fx[2 + k].parse()?, fy[2 + k].parse()?);
            worst = worst.max((u - v).abs() / SCALE[k]);
        }
    }
    Ok(worst)
}

/// Runs the scenes and writes (or checks) the fixtures.
pub fn run(args: PeerTrajectoryArgs) -> Result<()> {
    if !on_path("liggghts") {
        bail!("`liggghts` is not on PATH (run scripts/install-peers.sh)");
    }
    let root = workspace_root();
    let peers = root.join("xtask/peers");
    let out_dir = root.join("fixtures/peers/liggghts");
    std::fs::create_dir_all(&out_dir)?;
    for (scene, data) in SCENES {
        let work = std::env::temp_dir().join(format!("aggpack-peer-{scene}-{}", std::process::id()));
        std::fs::create_dir_all(&work)?;
        let input = format!("{scene}.liggghts.in");
        for f in [input.as_str(), data] {
            std::fs::copy(peers.join(f), work.join(f)).with_context(|| format!("copying {f}"))?;
        }
        let t0 = std::time::Instant::now();
        let st = Command::new("liggghts")
            .args(["-in", &input, "-log", "log.txt", "-screen", "none"])
            .current_dir(&work)
            .status()
            .context("running liggghts")?;
        if !st.success() {
            bail!("liggghts failed on {scene} (see {})", work.join("log.txt").display());
        }
        let dump = std::fs::read_to_string(work.join("trajectory.txt")).context("reading LIGGGHTS's dump")?;
        let csv = dump_to_csv(&dump)?;
        let path = out_dir.join(format!("{scene}.csv"));
        if args.check {
            let committed = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
            let d = largest_difference(&committed, &csv)?;
            println!("{scene}: largest scaled difference from the committed file {d:.2e}");
            if d > 1e-12 {
                bail!("{} differs from LIGGGHTS's output now by {d:.2e}", path.display());
            }
        } else {
            std::fs::write(&path, csv)?;
            println!("{scene}: wrote {} ({:.2} s)", path.display(), t0.elapsed().as_secs_f64());
        }
        std::fs::remove_dir_all(&work).ok();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dump_becomes_rows_with_the_step() {
        let dump = "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n\
                    ITEM: ATOMS id x y z vx vy vz omegax omegay omegaz\n1 1 2 3 4 5 6 7 8 9\n2 9 8 7 6 5 4 3 2 1\n";
        let csv = dump_to_csv(dump).unwrap();
        assert_eq!(csv, format!("{HEADER}\n10,1,1,2,3,4,5,6,7,8,9\n10,2,9,8,7,6,5,4,3,2,1\n"));
        assert_eq!(largest_difference(&csv, &csv).unwrap(), 0.0);
        assert!(dump_to_csv("ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS\n1 2 3\n").is_err());
    }
}
