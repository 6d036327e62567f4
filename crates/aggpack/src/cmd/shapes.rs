//! `aggpack shapes`: virtual aggregate particles with target shape descriptors (shape-gen).
//!
//! * `aggpack shapes generate --d2 .. --d3 .. --d8 .. -n N --seed S [--json] [--obj|--stl FILE] [--vtk FILE.vtp]`
//!   draws N particles (Mollon & Zhao 2014 random field, fast spherical-harmonic path, 2562-vertex
//!   mesh) and prints their flatness, elongation, roundness, sphericity and regularity with the
//!   classes of Tables 5.1-5.3.
//! * `aggpack shapes fit --flatness .. --elongation .. [--roundness ..] [--sphericity ..] [--regularity ..]`
//!   finds (D2, D3, D8) whose population has those mean descriptors and reports how close it gets.

use anyhow::{Context, Result};
use shape_gen::classes::{form_designation, roundness_class, sphericity_class, RoundnessScheme};
use shape_gen::export::{layout_grid, write_obj, write_stl};
use shape_gen::inverse::{
    fit_observed, max_fit_evaluations, summarize, DescriptorTargets, FitParams, DESCRIPTOR_NAMES,
};
use shape_gen::{DecayReading, Generator, ShapeDescriptors, Spectrum};
use std::fmt::Write as _;

/// Options of `aggpack shapes`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: ShapesCommand,
}

#[derive(clap::Subcommand)]
enum ShapesCommand {
    /// Generate particles from a spectrum and print their descriptors.
    Generate(GenerateArgs),
    /// Find the spectrum (D2, D3, D8) whose particles have the given mean descriptors.
    Fit(FitArgs),
}

/// Spectrum options shared by both subcommands.
#[derive(clap::Args, Clone)]
struct SpectrumArgs {
    /// Decay slope a for modes 4..7 (Eq 5.8; Das 2007: -2).
    #[arg(long, default_value_t = -2.0, allow_negative_numbers = true)]
    decay_a: f64,
    /// Decay slope b for modes above 8 (Eq 5.8; Das 2007: -2).
    #[arg(long, default_value_t = -2.0, allow_negative_numbers = true)]
    decay_b: f64,
    /// Read Eq 5.8's "/2" as halving the slopes (ERRATA) instead of the default amplitude slopes.
    #[arg(long)]
    half_slope: bool,
    /// Highest spherical-harmonic degree (8..=64).
    #[arg(long, default_value_t = 24)]
    max_degree: usize,
}

impl SpectrumArgs {
    fn spectrum(&self, d2: f64, d3: f64, d8: f64) -> Spectrum {
        Spectrum {
            d2,
            d3,
            d8,
            decay_a: self.decay_a,
            decay_b: self.decay_b,
            reading: if self.half_slope { DecayReading::HalfSlope } else { DecayReading::AmplitudeSlope },
            max_degree: self.max_degree,
        }
    }
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// D2 (elongation/flatness mode), fraction of the mean radius.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    d2: f64,
    /// D3 (angularity mode).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    d3: f64,
    /// D8 (roughness mode).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    d8: f64,
    /// Number of particles.
    #[arg(short = 'n', long, default_value_t = 10)]
    n: usize,
    /// Seed of the population.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print JSON (per particle: flatness, elongation, roundness, sphericity, regularity, ...).
    #[arg(long)]
    json: bool,
    /// Write the particles as OBJ (laid out on a grid; `-`: stdout).
    #[arg(long)]
    obj: Option<std::path::PathBuf>,
    /// Write the particles as ASCII STL.
    #[arg(long)]
    stl: Option<std::path::PathBuf>,
    /// Write the particles for ParaView as binary VTK XML polydata (FILE.vtp: triangles with a `particle_id`
    /// per triangle; `-`: stdout).
    #[arg(long)]
    vtk: Option<std::path::PathBuf>,
    /// The most particles `-n` may ask for (memory grows with them).
    #[arg(long, default_value_t = 100_000)]
    max_particles: usize,
    #[command(flatten)]
    spectrum: SpectrumArgs,
}

#[derive(clap::Args)]
struct FitArgs {
    /// Target mean flatness S/I.
    #[arg(long)]
    flatness: Option<f64>,
    /// Target mean elongation I/L.
    #[arg(long)]
    elongation: Option<f64>,
    /// Target mean roundness.
    #[arg(long)]
    roundness: Option<f64>,
    /// Target mean sphericity.
    #[arg(long)]
    sphericity: Option<f64>,
    /// Target mean regularity (log10 scale, clamped at 6).
    #[arg(long)]
    regularity: Option<f64>,
    /// Particles per objective evaluation.
    #[arg(long, default_value_t = 24)]
    particles: usize,
    /// Particles of the validation population.
    #[arg(long, default_value_t = 200)]
    validation: usize,
    /// Seed of the fit population.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Geodesic-sphere level of the particles (4: the dissertation's 2562 vertices).
    #[arg(long, default_value_t = 4)]
    mesh_level: u32,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// No progress on stderr (a bar on a terminal, else a line every few seconds).
    #[arg(long)]
    quiet: bool,
    /// The most particles --particles or --validation may ask for.
    #[arg(long, default_value_t = 100_000)]
    max_particles: usize,
    #[command(flatten)]
    spectrum: SpectrumArgs,
}

/// Runs `aggpack shapes`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        ShapesCommand::Generate(a) => generate(a),
        ShapesCommand::Fit(a) => run_fit(a),
    }
}

fn generate(a: GenerateArgs) -> Result<()> {
    if a.n == 0 {
        anyhow::bail!("-n must be at least 1 (got 0)");
    }
    if a.n > a.max_particles {
        anyhow::bail!(
            "-n {}: more particles than the limit of {} (each holds a 2562-vertex mesh); \
             --max-particles raises it",
            a.n,
            a.max_particles
        );
    }
    let outputs = [(&a.obj, "--obj"), (&a.stl, "--stl"), (&a.vtk, "--vtk")];
    let to_stdout = outputs.iter().filter(|(p, _)| p.as_deref().is_some_and(crate::files::is_std)).count();
    if to_stdout > 1 || (to_stdout == 1 && a.json) {
        anyhow::bail!("only one of --obj, --stl, --vtk and --json can write to stdout (-)");
    }
    if let Some(p) = &a.vtk {
        crate::paraview::check_extension(p, "vtp", "--vtk")?;
    }
    for (p, flag) in outputs {
        if let Some(p) = p {
            crate::files::check_output(p).context(flag)?;
        }
    }
    let spectrum = a.spectrum.spectrum(a.d2, a.d3, a.d8);
    let g = Generator::spherical_harmonic(&spectrum, 4).context("building the particle generator")?;
    let pop = g.population_with_descriptors(a.seed, a.n).context("generating particles")?;
    let meshes: Vec<_> = pop.iter().map(|(p, _)| p.mesh.clone()).collect();
    let descs: Vec<ShapeDescriptors> = pop.iter().map(|(_, d)| *d).collect();
    let laid = layout_grid(&meshes, 3.0 * descs.iter().map(|d| d.circumscribed_radius).fold(1.0, f64::max));
    let write = |path: &Option<std::path::PathBuf>, f: &dyn Fn(&mut dyn std::io::Write) -> Result<()>| -> Result<()> {
        match path {
            Some(p) => crate::files::write_with(p, f),
            None => Ok(()),
        }
    };
    write(&a.obj, &|w| Ok(write_obj(&laid, w)?))?;
    write(&a.stl, &|w| Ok(write_stl(&laid, w)?))?;
    write(&a.vtk, &|w| crate::paraview::write_meshes_to(w, &laid))?;
    if a.json {
        crate::out::json(&population_json(&spectrum, a.seed, g.sphere().vertices.len(), &descs)?)?;
    } else {
        crate::out::check_finite(&descs).context("particle descriptors")?;
        if to_stdout > 0 {
            eprint!("{}", descriptor_table(&spectrum, &descs)); // stdout holds the meshes
        } else {
            out!("{}", descriptor_table(&spectrum, &descs));
        }
    }
    Ok(())
}

/// The descriptor table of a population, with the classes of Tables 5.1-5.3 and the summary.
fn descriptor_table(spectrum: &Spectrum, descs: &[ShapeDescriptors]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "particles from D2 = {}, D3 = {}, D8 = {} (a = {}, b = {}, {:?}, degree {}), 2562-vertex mesh",
        spectrum.d2,
        spectrum.d3,
        spectrum.d8,
        spectrum.decay_a,
        spectrum.decay_b,
        spectrum.reading,
        spectrum.max_degree
    );
    let _ = writeln!(
        t,
        "{:>4} {:>9} {:>10} {:>9} {:>10} {:>10}  {:<5} {:<3} {:<3}",
        "#", "flatness", "elongation", "roundness", "sphericity", "regularity", "form", "S", "R"
    );
    for (i, d) in descs.iter().enumerate() {
        let form = form_designation(d.elongation, d.flatness).unwrap_or_else(|_| "-".into());
        let sc = sphericity_class(d.sphericity).map(|c| format!("S{c}")).unwrap_or_else(|_| "-".into());
        let rc = roundness_class(d.roundness, RoundnessScheme::Powers1953)
            .map(|c| format!("R{c}"))
            .unwrap_or_else(|_| "-".into());
        let _ = writeln!(
            t,
            "{:>4} {:>9.4} {:>10.4} {:>9.4} {:>10.4} {:>10.3}  {:<5} {:<3} {:<3}",
            i, d.flatness, d.elongation, d.roundness, d.sphericity, d.regularity, form, sc, rc
        );
    }
    let s = summarize(descs);
    let _ = writeln!(
        t,
        "mean {:>9.4} {:>10.4} {:>9.4} {:>10.4} {:>10.3}",
        s.mean[0], s.mean[1], s.mean[2], s.mean[3], s.mean[4]
    );
    let _ = writeln!(t, "sd   {:>9.4} {:>10.4} {:>9.4} {:>10.4} {:>10.3}", s.sd[0], s.sd[1], s.sd[2], s.sd[3], s.sd[4]);
    let _ = writeln!(
        t,
        "classes: form ExFy (Table 5.1), sphericity S1-S5 (Table 5.3, Riley), roundness R1-R6 (Table 5.2, Powers 1953)"
    );
    let below = descs.iter().filter(|d| d.area < d.hull_area).count();
    if below > 0 {
        let _ = writeln!(
            t,
            "regularity: {below} of {} particles have a surface area below their convex hull's (A < A_hull, a waist or \
             other saddle region), where Eq 5.3 log10(A / (A - A_hull)) is undefined; they are reported at the clamp \
             {:.3} (no surface excess), and the mean includes them (docs/REPRODUCTION.md, shape-gen)",
            descs.len(),
            shape_gen::descriptors::REGULARITY_CLAMP
        );
    }
    t
}

fn run_fit(a: FitArgs) -> Result<()> {
    let targets = DescriptorTargets {
        flatness: a.flatness,
        elongation: a.elongation,
        roundness: a.roundness,
        sphericity: a.sphericity,
        regularity: a.regularity,
    };
    let params = FitParams {
        n_particles: a.particles,
        n_validation: a.validation,
        seed: a.seed,
        level: a.mesh_level,
        template: a.spectrum.spectrum(0.0, 0.0, 0.0),
        ..FitParams::default()
    };
    for (n, flag) in [(a.particles, "--particles"), (a.validation, "--validation")] {
        if n > a.max_particles {
            anyhow::bail!(
                "{flag} {n}: more particles than the limit of {}; --max-particles raises it",
                a.max_particles
            );
        }
    }
    let mut bar = crate::progress::Progress::new("shapes fit", "evaluations", a.quiet);
    bar.phase("fit", max_fit_evaluations(&params) as u64);
    let r = fit_observed(&targets, &params, &mut |k, best| {
        bar.set(k as u64, Some(format!("best squared error {best:.3e}")));
    })
    .context("fitting the spectrum")?;
    bar.finish();
    crate::out::check_finite(&r).context("the fitted spectrum")?;
    if a.json {
        crate::out::json(&r)?;
        return Ok(());
    }
    outln!(
        "fitted spectrum: D2 = {:.4}, D3 = {:.4}, D8 = {:.4} ({} evaluations)",
        r.spectrum.d2,
        r.spectrum.d3,
        r.spectrum.d8,
        r.evaluations
    );
    outln!("{:<11} {:>8} {:>9} {:>8} {:>9}", "descriptor", "target", "achieved", "sd", "residual");
    for k in 0..5 {
        let t = [targets.flatness, targets.elongation, targets.roundness, targets.sphericity, targets.regularity][k];
        outln!(
            "{:<11} {:>8} {:>9.4} {:>8.4} {:>9}",
            DESCRIPTOR_NAMES[k],
            t.map_or("-".into(), |v| format!("{v:.4}")),
            r.achieved.mean[k],
            r.achieved.sd[k],
            r.residual[k].map_or("-".into(), |v| format!("{v:+.4}"))
        );
    }
    outln!(
        "rms residual over the targets: {:.4} (validation population of {}, seed {})",
        r.rms_residual,
        r.achieved.n,
        a.seed + 1
    );
    Ok(())
}

/// The demo section: one generated population (20 particles of the dissertation-like spectrum
/// D2 = 0.1, D3 = 0.05, D8 = 0.02) with its descriptor table.
pub fn demo_section() -> Result<(String, serde_json::Value)> {
    let spectrum = Spectrum::new(0.1, 0.05, 0.02);
    let seed = 2026;
    let g = Generator::spherical_harmonic(&spectrum, 4)?;
    let descs: Vec<ShapeDescriptors> = g.population_with_descriptors(seed, 20)?.into_iter().map(|(_, d)| d).collect();
    let text = format!("== shape-gen: virtual aggregate particles ==\n{}", descriptor_table(&spectrum, &descs));
    Ok((text, population_json(&spectrum, seed, g.sphere().vertices.len(), &descs)?))
}

/// The population document of `shapes generate --json` (docs/json/shapes-generate.md).
fn population_json(
    spectrum: &Spectrum,
    seed: u64,
    mesh_vertices: usize,
    descs: &[ShapeDescriptors],
) -> Result<serde_json::Value> {
    crate::out::check_finite(descs).context("particle descriptors")?;
    let particles: Vec<serde_json::Value> = descs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let mut v = serde_json::to_value(d).unwrap_or_default();
            v["index"] = i.into();
            v["form_class"] = form_designation(d.elongation, d.flatness).ok().into();
            v["sphericity_class"] = sphericity_class(d.sphericity).map(|c| format!("S{c}")).ok().into();
            v["roundness_class_powers"] =
                roundness_class(d.roundness, RoundnessScheme::Powers1953).map(|c| format!("R{c}")).ok().into();
            v
        })
        .collect();
    let s = summarize(descs);
    let named = |x: [f64; 5]| -> serde_json::Map<String, serde_json::Value> {
        DESCRIPTOR_NAMES.iter().zip(x).map(|(k, v)| (k.to_string(), v.into())).collect()
    };
    crate::out::check_finite(&s).context("population statistics")?;
    Ok(serde_json::json!({
        "spectrum": spectrum,
        "seed": seed.to_string(),
        "mesh_vertices": mesh_vertices,
        "particles": particles,
        "mean": named(s.mean),
        "sd": named(s.sd),
        // Particles with A < A_hull, where Eq 5.3 is undefined and the regularity is the clamp.
        "regularity_at_clamp_below_hull": descs.iter().filter(|d| d.area < d.hull_area).count(),
    }))
}
