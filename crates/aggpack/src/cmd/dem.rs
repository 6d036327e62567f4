//! `aggpack dem run SCENE.toml`: run a dem-core scene file (examples in `fixtures/examples/dem/`; `-` reads
//! it from stdin, its relative paths then from the working directory).
//!
//! Writes ParaView files (binary VTK XML: `particles_STEP.vtu`, `walls_STEP.vtp`, and the time series `dem.pvd`
//! that ParaView opens as one), CSV (`particles_STEP.csv`) and checkpoints
//! (`checkpoint.bin`, atomic) at the intervals of `[output]`, the final `x y z r` file, and a summary
//! (`--json`: steps, wall time, particle-steps per second, energies, packing fraction and mean coordination
//! number in the `[analysis]` box). A run stopped by the engine's detectors exits with status 1 and its report.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use dem_core::analysis::analyse_box;
use dem_core::io::{write_cloud, write_csv};
use dem_core::SceneFile;

/// `aggpack dem ...`
#[derive(Parser, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: DemCommand,
}

#[derive(Subcommand, Debug)]
enum DemCommand {
    /// Run a scene file.
    Run(RunArgs),
}

#[derive(Parser, Debug)]
struct RunArgs {
    /// The scene file (TOML; `-`: stdin).
    scene: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Override `[simulation] steps`.
    #[arg(long)]
    steps: Option<u64>,
    /// Override `[simulation] threads` (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Resume from a checkpoint written by the same scene; runs the remaining steps.
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Output directory (overrides `[output] dir`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress on stderr (a bar on a terminal, else a line every few seconds).
    #[arg(long)]
    quiet: bool,
    /// The most spheres `[particles.generate] count` may ask for (memory and time grow with them).
    #[arg(long, default_value_t = DEFAULT_MAX_SPHERES)]
    max_spheres: usize,
}

/// The default of `--max-spheres`.
pub const DEFAULT_MAX_SPHERES: usize = 2_000_000;

/// Jamming limit of random sequential addition of equal spheres in 3D, phi = 0.38278 (Torquato, Uche &
/// Stillinger 2006, Phys. Rev. E 74, 061308, Table I): a generated count above it can never be placed.
const RSA_JAMMING_FRACTION: f64 = 0.38278;

/// The most cells of the placement grid of `[particles.generate]` (edge = one sphere diameter).
const MAX_GRID_CELLS: f64 = 1e8;

/// Refuses a `[particles.generate]` section that cannot be run before anything is allocated: a count
/// above `max`, more spheres than random sequential addition can place in the box, or a placement grid
/// too fine for memory (a tiny radius in a large box).
fn check_generate(file: &SceneFile, max: usize) -> Result<()> {
    let Some(g) = &file.particles.generate else {
        return Ok(());
    };
    if g.count > max {
        bail!(
            "[particles.generate] count = {}: more spheres than the limit of {max} (memory and run time grow \
             with them); --max-spheres raises it",
            g.count
        );
    }
    let r = g.radius_m;
    if !(r.is_finite() && r > 0.0) {
        return Ok(()); // the scene builder names the radius
    }
    let mut volume = 1.0;
    let mut cells = 1.0;
    for c in 0..3 {
        let span = g.box_max_m[c] - g.box_min_m[c];
        if !(span.is_finite() && span > 2.0 * r) {
            return Ok(()); // the scene builder names the box
        }
        volume *= span;
        cells *= ((span - 2.0 * r) / (2.0 * r)).floor() + 1.0;
    }
    let phi = g.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) / volume;
    if phi > RSA_JAMMING_FRACTION {
        bail!(
            "[particles.generate] count = {}: the spheres would fill {phi:.3} of the box, more than random \
             sequential addition can place ({RSA_JAMMING_FRACTION}); give a larger box or fewer spheres",
            g.count
        );
    }
    if cells.is_nan() || cells > MAX_GRID_CELLS {
        bail!(
            "[particles.generate] radius_m = {r:e}: the placement grid of this box would have {cells:.3e} cells \
             (more than {MAX_GRID_CELLS:e}); give a larger radius or a smaller box"
        );
    }
    Ok(())
}

/// Whether `dir` holds files a run writes (frames, checkpoint, the final cloud named `final_cloud`).
fn earlier_output(dir: &std::path::Path, final_cloud: Option<&std::path::Path>) -> Option<PathBuf> {
    if let Some(f) = final_cloud {
        if dir.join(f).exists() {
            return Some(dir.join(f));
        }
    }
    let entries = std::fs::read_dir(dir).ok()?;
    entries.flatten().map(|e| e.path()).find(|p| {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        name == "checkpoint.bin"
            || name == "dem.pvd"
            || ["particles_", "walls_"].iter().any(|pre| name.starts_with(pre))
                && [".vtu", ".vtp", ".csv"].iter().any(|ext| name.ends_with(ext))
    })
}

/// Energies at the end of the run.
#[derive(serde::Serialize)]
pub struct Energies {
    /// Kinetic energy.
    pub kinetic_j: f64,
    /// Potential energy in gravity.
    pub potential_gravity_j: f64,
    /// Elastic energy stored in the contacts.
    pub elastic_j: f64,
    /// Work done by the walls.
    pub wall_work_j: f64,
    /// Dissipated by damping.
    pub damping_j: f64,
    /// Dissipated by friction.
    pub friction_j: f64,
    /// Dissipated in all.
    pub dissipated_j: f64,
}

/// The document of `aggpack dem run --json` (docs/json/dem-run.md).
#[derive(serde::Serialize)]
pub struct DemReport {
    /// The scene file.
    pub scene: String,
    /// Contact law.
    pub law: String,
    /// Spheres in the scene.
    pub spheres: usize,
    /// Worker threads.
    pub threads: usize,
    /// Steps run by this command.
    pub steps: u64,
    /// Step counter of the scene (after a resume: the steps before it too).
    pub step_count: u64,
    /// Time step.
    pub dt_s: f64,
    /// Wall time of the stepping.
    pub wall_time_s: f64,
    /// Spheres times steps per wall-clock second.
    pub particle_steps_per_s: f64,
    /// Memory per contact of the contact store.
    pub bytes_per_contact: usize,
    /// Energies at the end.
    pub energies: Energies,
    /// Mean contacts per sphere over all spheres.
    pub coordination_number_all: f64,
    /// Packing fraction in the `[analysis]` box (`null` without one).
    pub packing_fraction: Option<f64>,
    /// Its estimated error (sphere caps cut by the box).
    pub packing_fraction_error: Option<f64>,
    /// Mean coordination number of the spheres in the box.
    pub coordination_number: Option<f64>,
    /// Spheres whose centre is in the box.
    pub spheres_in_box: Option<usize>,
    /// Why the engine stopped the run early (`null`: it ran to the end).
    pub stopped: Option<String>,
    /// Folder of the output files (`null`: the scene writes none).
    pub output_dir: Option<String>,
}

/// Entry point.
pub fn run(a: Args) -> Result<()> {
    match a.command {
        DemCommand::Run(r) => run_scene(r),
    }
}

fn run_scene(a: RunArgs) -> Result<()> {
    let mut file = if crate::files::is_std(&a.scene) {
        SceneFile::parse(&crate::files::read_text(&a.scene)?, std::path::Path::new("stdin"))?
    } else {
        SceneFile::load(&a.scene)?
    };
    if let Some(t) = a.threads {
        file.simulation.threads = Some(t);
    }
    let steps = a.steps.unwrap_or(file.simulation.steps);
    let out_dir: PathBuf = match (&a.out, &file.output.dir) {
        (Some(d), _) => d.clone(),
        (None, Some(d)) => file.base_dir.join(d),
        (None, None) => PathBuf::from("."),
    };
    check_generate(&file, a.max_spheres).with_context(|| crate::files::name(&a.scene))?;
    let mut scene = file.build()?;
    if let Some(ck) = &a.resume {
        scene.restore_checkpoint(ck).with_context(|| format!("resuming from {}", ck.display()))?;
    }
    let o = file.output.clone();
    let writes = o.vtk_every > 0 || o.csv_every > 0 || o.checkpoint_every > 0 || o.final_cloud.is_some();
    if writes {
        // Policy: a run does not mix its files with an earlier run's; --resume continues one (its frames
        // and checkpoint are replaced as the run passes them), --force replaces one.
        if a.resume.is_none() && !crate::files::force() {
            if let Some(f) = earlier_output(&out_dir, o.final_cloud.as_deref()) {
                bail!(
                    "the output directory {} holds the output of an earlier run ({}); give --force to replace \
                     it, --out DIR for another directory, or --resume to continue it",
                    out_dir.display(),
                    f.display()
                );
            }
        }
        std::fs::create_dir_all(&out_dir)
            .with_context(|| format!("creating the output directory {}", out_dir.display()))?;
        eprintln!("dem run: output files go to {}", out_dir.display());
    }
    let n = scene.spheres().len();
    let start_step = scene.step_count();
    let todo = steps.saturating_sub(start_step);
    let mut bar = crate::progress::Progress::new("dem run", "steps", a.quiet);
    bar.phase("step", todo);
    let extent = {
        let sp = scene.spheres();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in &sp.pos {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        (0..3).map(|c| hi[c] - lo[c]).fold(0.0, f64::max).max(1e-3)
    };
    let mut series = crate::paraview::Series::new(out_dir.join("dem.pvd"));
    let t0 = Instant::now();
    let mut stop = None;
    let chunk = 100u64;
    let mut done = 0u64;
    let (mut written, mut checkpointed) = (0usize, false);
    while done < todo {
        let k = chunk.min(todo - done);
        for _ in 0..k {
            let rep = scene.step();
            done += 1;
            let s = scene.step_count();
            if rep.stop.is_some() {
                stop = rep.stop;
                break;
            }
            if o.vtk_every > 0 && s % o.vtk_every == 0 {
                let t = s as f64 * file.simulation.dt_s;
                let p = out_dir.join(format!("particles_{s:09}.vtu"));
                crate::paraview::write_spheres(&p, scene.spheres())?;
                series.push(t, 0, &p)?;
                written += 1;
                if !scene.walls().is_empty() {
                    let w = out_dir.join(format!("walls_{s:09}.vtp"));
                    crate::paraview::write_walls(&w, scene.walls(), extent)?;
                    series.push(t, 1, &w)?;
                    written += 1;
                }
            }
            if o.csv_every > 0 && s % o.csv_every == 0 {
                write_csv(&out_dir.join(format!("particles_{s:09}.csv")), scene.spheres())?;
                written += 1;
            }
            if o.checkpoint_every > 0 && s % o.checkpoint_every == 0 {
                scene.write_checkpoint(&out_dir.join("checkpoint.bin"))?;
                checkpointed = true;
            }
        }
        bar.set(done, Some(format!("kinetic energy {:.3e} J", scene.last_report().kinetic_j)));
        if stop.is_some() {
            break;
        }
    }
    let wall_s = t0.elapsed().as_secs_f64();
    bar.finish();
    if written > 0 || checkpointed {
        let ck = if checkpointed { " and checkpoint.bin" } else { "" };
        eprintln!("dem run: wrote {written} frame files{ck} to {}", out_dir.display());
    }
    if let Some(f) = &o.final_cloud {
        write_cloud(&out_dir.join(f), scene.spheres())?;
        crate::files::announce(&out_dir.join(f));
    }
    let e = scene.energy();
    let z = scene.contact_counts();
    let analysis = file.analysis.as_ref().map(|b| analyse_box(scene.spheres(), &z, b.box_min_m, b.box_max_m));
    let z_all = z.iter().map(|&c| c as f64).sum::<f64>() / n.max(1) as f64;
    let energies = Energies {
        kinetic_j: e.kinetic_j,
        potential_gravity_j: e.potential_gravity_j,
        elastic_j: e.elastic_j,
        wall_work_j: e.wall_work_j,
        damping_j: e.damping_j,
        friction_j: e.friction_j,
        dissipated_j: e.dissipated_j,
    };
    let summary = DemReport {
        scene: crate::files::name(&a.scene),
        law: scene.law_name().to_string(),
        spheres: n,
        threads: scene.threads(),
        steps: done,
        step_count: scene.step_count(),
        dt_s: scene.dt_s(),
        wall_time_s: wall_s,
        particle_steps_per_s: if wall_s > 0.0 { n as f64 * done as f64 / wall_s } else { 0.0 },
        bytes_per_contact: scene.bytes_per_contact(),
        energies,
        coordination_number_all: z_all,
        packing_fraction: analysis.map(|x| x.packing_fraction),
        packing_fraction_error: analysis.map(|x| x.packing_fraction_error),
        coordination_number: analysis.map(|x| x.coordination_number),
        spheres_in_box: analysis.map(|x| x.spheres_in_box),
        stopped: stop.map(|s| s.to_string()),
        output_dir: if writes { Some(out_dir.display().to_string()) } else { None },
    };
    crate::out::check_finite(&summary).with_context(|| crate::files::name(&a.scene))?;
    if a.json {
        crate::out::json(&summary)?;
    } else {
        outln!(
            "{} spheres, {} steps in {:.2} s ({:.3e} particle-steps/s), law {}",
            n,
            done,
            wall_s,
            summary.particle_steps_per_s,
            scene.law_name()
        );
        outln!(
            "energy: kinetic {:.3e} J, elastic {:.3e} J, dissipated {:.3e} J; mean coordination {z_all:.3}",
            e.kinetic_j,
            e.elastic_j,
            e.dissipated_j
        );
        if let Some(x) = analysis {
            outln!(
                "box: packing fraction {:.4} (+-{:.4}), coordination {:.3} over {} spheres",
                x.packing_fraction,
                x.packing_fraction_error,
                x.coordination_number,
                x.spheres_in_box
            );
        }
    }
    if let Some(s) = stop {
        bail!("the run stopped: {s}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The ParaView frames, the series and the CSV frames of a run are an earlier run's output; other files are not.
    #[test]
    fn frames_and_series_are_earlier_output() {
        let dir = std::env::temp_dir().join(format!("aggpack-dem-earlier-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("notes.txt"), "").unwrap();
        assert_eq!(super::earlier_output(&dir, None), None);
        for f in ["walls_000000100.vtp", "dem.pvd", "particles_000000100.vtu", "particles_000000100.csv"] {
            std::fs::write(dir.join(f), "").unwrap();
            assert_eq!(super::earlier_output(&dir, None), Some(dir.join(f)), "{f}");
            std::fs::remove_file(dir.join(f)).unwrap();
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
