//! `cargo xtask peer-trajectories`: reruns LIGGGHTS on the small scenes of `xtask/peers/` (`pair_impact`,
//! `pair_roll`, `pair_spin`, `wall_roll`, `cyl_roll`,
//! `tilt_roll`) and YADE on `frictionless_yade.py` (linear and Hertz), and writes their trajectories to
//! `fixtures/peers/liggghts/<scene>.csv` and `fixtures/peers/yade/{linear,hertz}_frictionless.csv`, which
//! `crates/dem-core/tests/{liggghts,yade}_trajectories.rs` compare dem-core against step for step. The peers
//! are development tools here (`scripts/install-peers.sh`); the tests read only the committed files.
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

/// The scenes: input script and the other files it reads, in `xtask/peers/`.
const SCENES: [(&str, &[&str]); 6] = [
    ("pair_impact", &["pair_impact.data"]),
    ("pair_roll", &["pair_impact.data"]),
    ("pair_spin", &["pair_spin.data"]),
    ("wall_roll", &["wall_roll.data"]),
    ("cyl_roll", &["cyl_roll.data"]),
    ("tilt_roll", &["tilt_roll.data", "tilt_plane.stl"]),
];

/// The YADE scenes: the argument of `xtask/peers/frictionless_yade.py` (the law) and the fixture in
/// `fixtures/peers/yade/`.
const YADE_SCENES: [(&str, &str); 2] = [("linear", "linear_frictionless.csv"), ("hertz", "hertz_frictionless.csv")];

const HEADER: &str = "step,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s";
const YADE_HEADER: &str = "iteration,body,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s";

/// Our YADE script's rows (11 values separated by spaces) as CSV.
fn yade_to_csv(rows: &str) -> Result<String> {
    let mut out = format!("{YADE_HEADER}\n");
    for row in rows.lines() {
        let f: Vec<&str> = row.split_whitespace().collect();
        if f.len() != 11 {
            bail!("YADE row has {} fields, 11 expected: {row}", f.len());
        }
        out.push_str(&f.join(","));
        out.push('\n');
    }
    Ok(out)
}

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

/// Writes `csv` to `path`, or with `check` compares it with the file there.
fn write_or_check(path: &std::path::Path, csv: &str, check: bool, secs: f64) -> Result<()> {
    if check {
        let committed = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let d = largest_difference(&committed, csv)?;
        println!("{}: largest scaled difference from the committed file {d:.2e}", path.display());
        if d > 1e-12 {
            bail!("{} differs from the peer's output now by {d:.2e}", path.display());
        }
    } else {
        std::fs::write(path, csv)?;
        println!("wrote {} ({secs:.2} s)", path.display());
    }
    Ok(())
}

/// Runs `program args` in a fresh directory holding `files` from `xtask/peers/`; returns the directory.
fn run_in_fresh_dir(program: &str, args: &[&str], files: &[&str], tag: &str) -> Result<std::path::PathBuf> {
    let peers = workspace_root().join("xtask/peers");
    let work = std::env::temp_dir().join(format!("aggpack-peer-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&work)?;
    for f in files {
        std::fs::copy(peers.join(f), work.join(f)).with_context(|| format!("copying {f}"))?;
    }
    let out =
        Command::new(program).args(args).current_dir(&work).output().with_context(|| format!("running {program}"))?;
    if !out.status.success() {
        bail!("{program} failed on {tag} (in {}): {}", work.display(), String::from_utf8_lossy(&out.stderr));
    }
    Ok(work)
}

/// Runs the scenes and writes (or checks) the fixtures.
pub fn run(args: PeerTrajectoryArgs) -> Result<()> {
    for bin in ["liggghts", "yade"] {
        if !on_path(bin) {
            bail!("`{bin}` is not on PATH (run scripts/install-peers.sh)");
        }
    }
    let root = workspace_root();
    let out_dir = root.join("fixtures/peers/liggghts");
    std::fs::create_dir_all(&out_dir)?;
    for (scene, inputs) in SCENES {
        let t0 = std::time::Instant::now();
        let input = format!("{scene}.liggghts.in");
        // The screen to a file, not `none`: LIGGGHTS 3.8's mesh walls write to it and crash without one.
        let args_l = ["-in", input.as_str(), "-log", "log.txt", "-screen", "screen.txt"];
        let files: Vec<&str> = std::iter::once(input.as_str()).chain(inputs.iter().copied()).collect();
        let work = run_in_fresh_dir("liggghts", &args_l, &files, scene)?;
        let dump = std::fs::read_to_string(work.join("trajectory.txt")).context("reading LIGGGHTS's dump")?;
        write_or_check(
            &out_dir.join(format!("{scene}.csv")),
            &dump_to_csv(&dump)?,
            args.check,
            t0.elapsed().as_secs_f64(),
        )?;
        std::fs::remove_dir_all(&work).ok();
    }
    let yade_dir = root.join("fixtures/peers/yade");
    std::fs::create_dir_all(&yade_dir)?;
    const YADE_SCRIPT: &str = "frictionless_yade.py";
    for (law, fixture) in YADE_SCENES {
        let t0 = std::time::Instant::now();
        let work = run_in_fresh_dir("yade", &["-n", "-x", YADE_SCRIPT, law], &[YADE_SCRIPT], "yade")?;
        let rows = std::fs::read_to_string(work.join("trajectory.txt")).context("reading YADE's rows")?;
        write_or_check(&yade_dir.join(fixture), &yade_to_csv(&rows)?, args.check, t0.elapsed().as_secs_f64())?;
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
        let y = yade_to_csv("0 1 1 2 3 4 5 6 7 8 9\n").unwrap();
        assert_eq!(y, format!("{YADE_HEADER}\n0,1,1,2,3,4,5,6,7,8,9\n"));
        assert!(yade_to_csv("0 1 2\n").is_err());
    }
}
