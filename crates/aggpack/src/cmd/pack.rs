//! `aggpack pack`: a constrained-Voronoi sample of particles, for ParaView.
//!
//! The domain (box or cylinder) is cut into `-n` cells whose volumes follow a normal
//! distribution with `--cv` (or the volumes of `--volumes FILE`, one column `volume`), by the
//! power-diagram Newton method (`--method power`, default) or the dissertation's random moves
//! (`--method moves`); each cell gets one star-shaped particle from `shape-gen` (spectrum
//! `--d2 --d3 --d8`, geodesic mesh `--mesh-level`), randomly oriented, moved and turned to be as
//! large as the cell allows (`--optimise N` evaluations; 0: at the centroid) and scaled to
//! `--solid-fraction`. Writes the particles (`-o FILE.vtp`) and optionally the cells (`--cells-vtk FILE.vtp`),
//! both binary VTK XML polydata for ParaView (`crate::paraview`).

use anyhow::{bail, Context, Result};
use clap::{Parser, ValueEnum};
use rand::SeedableRng;
use serde::Serialize;
use shape_gen::mesh::TriMesh;
use shape_gen::{Generator, Spectrum};
use std::path::PathBuf;
use voronoi_cvt::cvt::{power_newton, random_moves, PowerNewtonParams, RandomMoveParams, TargetVolumes, Wasserstein};
use voronoi_cvt::fill::{check_particle, containment_violation, fill_cell, rotate};
use voronoi_cvt::{tessellate_power, Cell, TessellationParams};

/// The finest particle mesh `--mesh-level` accepts (level 6: 40962 vertices a particle).
const MAX_MESH_LEVEL: u32 = 6;

/// How the cells get their volumes.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Method {
    /// Power diagram with Newton-solved weights (exact volumes, fast).
    Power,
    /// The dissertation's accept-if-better random seed moves.
    Moves,
}

/// Arguments of `aggpack pack`.
#[derive(Parser, Debug)]
pub struct Args {
    /// The box as x0,y0,z0,x1,y1,z1.
    #[arg(long = "box", value_delimiter = ',', allow_negative_numbers = true)]
    pub bounds: Option<Vec<f64>>,
    /// A cylinder cx,cy,r,z0,z1 (approximated by an inscribed prism of --sides sides).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, conflicts_with = "bounds")]
    pub cylinder: Option<Vec<f64>>,
    /// Number of prism sides for --cylinder (3 to 4096).
    #[arg(long, default_value_t = 32)]
    pub sides: usize,
    /// Number of cells (particles).
    #[arg(short = 'n', long, default_value_t = 200)]
    pub cells: usize,
    /// Coefficient of variation of the normal cell-volume distribution.
    #[arg(long, default_value_t = 0.8)]
    pub cv: f64,
    /// Target cell volumes instead: a CSV with a column `volume` (rescaled to the domain).
    #[arg(long)]
    pub volumes: Option<PathBuf>,
    /// Constrained-tessellation method.
    #[arg(long, value_enum, default_value_t = Method::Power)]
    pub method: Method,
    /// Target distribution error for --method moves (normalised Wasserstein-1).
    #[arg(long, default_value_t = 0.1)]
    pub target_error: f64,
    /// Trial moves at most for --method moves.
    #[arg(long, default_value_t = 20_000)]
    pub max_iterations: usize,
    /// Target solid fraction of each cell, in (0, 1].
    #[arg(long, default_value_t = 0.5)]
    pub solid_fraction: f64,
    /// Spectrum descriptor D2 (elongation/flatness).
    #[arg(long, default_value_t = 0.1)]
    pub d2: f64,
    /// Spectrum descriptor D3 (angularity).
    #[arg(long, default_value_t = 0.05)]
    pub d3: f64,
    /// Spectrum descriptor D8 (roughness).
    #[arg(long, default_value_t = 0.01)]
    pub d8: f64,
    /// Geodesic mesh level of the particles (4: 2562 vertices as the dissertation; 3: 642).
    #[arg(long, default_value_t = 3)]
    pub mesh_level: u32,
    /// Random orientations tried per cell (the best fit is kept).
    #[arg(long, default_value_t = 1)]
    pub orientation_trials: usize,
    /// Evaluations of the placement optimisation per cell (centre and scale by LP, rotation by
    /// Nelder-Mead); 0 keeps the dissertation's centroid and random orientation.
    #[arg(long, default_value_t = 100)]
    pub optimise: usize,
    /// Particle realisations tried per cell; the one reaching the largest solid fraction is kept
    /// (this biases the population towards shapes that fit their cells).
    #[arg(long, default_value_t = 1)]
    pub realisations: usize,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output file of the particles for ParaView: binary VTK XML polydata (.vtp, triangles with a `particle_id`
    /// per triangle; `-`: stdout; an existing file needs --force).
    #[arg(short = 'o', long, default_value = "pack.vtp")]
    pub output: PathBuf,
    /// Also write the cells for ParaView: binary VTK XML polydata (.vtp, a polygon per face with the `cell_id`).
    #[arg(long)]
    pub cells_vtk: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// The most cells (`-n` or rows of `--volumes`) the command accepts; each cell holds a tessellated
    /// polyhedron and a particle mesh of --mesh-level, so memory and time grow with it.
    #[arg(long, default_value_t = 100_000)]
    pub max_cells: usize,
}

/// The document of `aggpack pack --json` (docs/json/pack.md).
#[derive(Serialize)]
pub struct PackReport {
    /// Cells (particles).
    pub cells: usize,
    /// `power` or `moves`.
    pub method: String,
    /// Seed of every random choice (a decimal string).
    #[serde(serialize_with = "crate::out::seed_string")]
    pub seed: u64,
    /// CV of the target cell volumes.
    pub target_cv: f64,
    /// Normalised Wasserstein-1 distance of the cell volumes to the target.
    pub distribution_error: f64,
    /// Iterations of the constrained tessellation.
    pub cvt_iterations: usize,
    /// Run time of the constrained tessellation.
    pub cvt_time_s: f64,
    /// `--solid-fraction`.
    pub target_solid_fraction: f64,
    /// Reached solid fraction (particle volume over cell volume, all cells).
    pub solid_fraction: f64,
    /// Cells whose particle could not reach the target scale.
    pub capped_cells: usize,
    /// Largest distance of a particle vertex beyond its cell wall (domain units; <= 0 inside).
    pub worst_containment_violation: f64,
    /// Vertices of each particle mesh.
    pub particle_vertices: usize,
    /// The particle file written.
    pub output_file: String,
}

/// The largest cell volume read from `--volumes` (they are rescaled to the domain; this keeps their sum finite).
const MAX_VOLUME: f64 = 1e300;

fn read_volumes(path: &std::path::Path, max_cells: usize) -> Result<Vec<f64>> {
    let bytes = crate::files::read_bytes(path)?;
    let name = crate::files::name(path);
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(bytes.as_slice());
    let headers = rdr.headers().with_context(|| format!("{name}: reading the header"))?.clone();
    let col = headers
        .iter()
        .position(|h| h.eq_ignore_ascii_case("volume"))
        .with_context(|| format!("{name}: no column `volume`"))?;
    let mut v = Vec::new();
    for (row, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{name}: data row {} (1-based)", row + 1))?;
        let text = rec.get(col).unwrap_or("");
        let x: f64 = text.parse().with_context(|| {
            format!("{name}: data row {} (1-based), column volume: `{text}` is not a number", row + 1)
        })?;
        if !(x.is_finite() && x > 0.0 && x <= MAX_VOLUME) {
            bail!("{name}: data row {} (1-based), column volume: {x} is not a volume in (0, {MAX_VOLUME:e}]", row + 1);
        }
        v.push(x);
        if v.len() > max_cells {
            bail!("{name}: more than {max_cells} volumes; --max-cells raises the limit");
        }
    }
    Ok(v)
}

/// Runs `aggpack pack`.
pub fn run(args: Args) -> Result<()> {
    let domain = super::voronoi::domain_from(&args.bounds, &args.cylinder, args.sides)?;
    if args.cells == 0 {
        bail!("-n must be at least 1");
    }
    if args.volumes.is_none() && args.cells > args.max_cells {
        bail!(
            "-n {}: more cells than the limit {} (each needs a tessellated cell and a particle mesh); \
             --max-cells raises it",
            args.cells,
            args.max_cells
        );
    }
    if args.mesh_level > MAX_MESH_LEVEL {
        bail!("--mesh-level {}: at most {MAX_MESH_LEVEL} (level L has 10 * 4^L + 2 vertices)", args.mesh_level);
    }
    if args.orientation_trials == 0 {
        bail!("--orientation-trials must be at least 1 (one orientation is the dissertation's), got 0");
    }
    if args.realisations == 0 {
        bail!("--realisations must be at least 1, got 0");
    }
    crate::paraview::check_extension(&args.output, "vtp", "-o")?;
    crate::files::check_output(&args.output).context("-o")?;
    if let Some(p) = &args.cells_vtk {
        crate::paraview::check_extension(p, "vtp", "--cells-vtk")?;
        crate::files::check_output(p).context("--cells-vtk")?;
    }
    if crate::files::is_std(&args.output) && args.cells_vtk.as_deref().is_some_and(crate::files::is_std) {
        bail!("-o - and --cells-vtk - would both write to stdout: give one of them a file name");
    }
    if crate::files::is_std(&args.output) && args.json {
        bail!("-o - writes the particles to stdout, where --json writes the summary: give -o FILE with --json");
    }
    let target = match &args.volumes {
        Some(p) => {
            let v = read_volumes(p, args.max_cells)?;
            TargetVolumes::from_volumes(&v, domain.volume()).with_context(|| format!("{}", p.display()))?
        }
        None => TargetVolumes::normal(args.cells, args.cv, 0.1, domain.volume()).context("--cv")?,
    };
    let n = target.len();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(args.seed);
    let seeds = domain.random_seeds(n, &mut rng);
    let tess = TessellationParams::default();
    let report = match args.method {
        Method::Power => power_newton(&domain, &seeds, &target, &Wasserstein, &PowerNewtonParams::default(), &tess)?,
        Method::Moves => {
            let p = RandomMoveParams {
                target_error: args.target_error,
                max_iterations: args.max_iterations,
                seed: args.seed,
                record_every: 1000,
            };
            random_moves(&domain, &seeds, &target, &Wasserstein, &p, &tess)?
        }
    };
    let cells: Vec<Cell> = tessellate_power(&domain, &report.seeds, &report.weights, &tess)?;
    let phi = args.solid_fraction;
    if !(phi.is_finite() && phi > 0.0 && phi <= 1.0) {
        bail!("--solid-fraction {phi}: must lie in (0, 1]");
    }
    let spectrum = Spectrum::new(args.d2, args.d3, args.d8);
    let generator = Generator::spherical_harmonic(&spectrum, args.mesh_level).context("particle spectrum")?;
    let (mut solid, mut total, mut capped, mut worst) = (0.0, 0.0, 0, f64::NEG_INFINITY);
    let mut meshes: Vec<TriMesh> = Vec::with_capacity(n);
    let mut nverts = 0;
    for cell in &cells {
        let mut best: Option<(shape_gen::Particle, voronoi_cvt::fill::Placement)> = None;
        for j in 0..args.realisations {
            let index = (cell.seed * args.realisations + j) as u64;
            let (particle, _) = generator.generate(args.seed, index).context("generating a particle")?;
            let unit_volume = particle.mesh.mass_properties().context("particle volume")?.volume;
            check_particle(&particle.mesh.vertices, unit_volume)?;
            nverts = particle.mesh.vertices.len();
            let Some(p) = fill_cell(
                cell,
                &particle.mesh.vertices,
                unit_volume,
                phi,
                args.orientation_trials,
                args.optimise,
                &mut rng,
            ) else {
                break;
            };
            if best.as_ref().is_none_or(|(_, b)| p.solid_fraction > b.solid_fraction) {
                best = Some((particle, p));
            }
        }
        let Some((particle, p)) = best else {
            continue;
        };
        worst = worst.max(containment_violation(cell, &p, &particle.mesh.vertices));
        capped += (p.max_scale < p.target_scale) as usize;
        solid += p.solid_fraction * cell.volume;
        total += cell.volume;
        meshes.push(particle.mesh.mapped(|q| {
            let r = rotate(&p.rotation, q);
            [p.center[0] + p.scale * r[0], p.center[1] + p.scale * r[1], p.center[2] + p.scale * r[2]]
        }));
    }
    crate::files::write_with(&args.output, |w| crate::paraview::write_meshes_to(w, &meshes))?;
    if let Some(p) = &args.cells_vtk {
        crate::files::write_with(p, |w| crate::paraview::write_cells_to(w, &cells))?;
    }
    let s = PackReport {
        cells: n,
        method: format!("{:?}", args.method).to_lowercase(),
        seed: args.seed,
        target_cv: target.cv(),
        distribution_error: report.error,
        cvt_iterations: report.iterations,
        cvt_time_s: report.elapsed_s,
        target_solid_fraction: phi,
        solid_fraction: if total > 0.0 { solid / total } else { 0.0 },
        capped_cells: capped,
        worst_containment_violation: worst,
        particle_vertices: nverts,
        output_file: args.output.display().to_string(),
    };
    crate::out::check_finite(&s).context("the pack summary")?;
    if args.json {
        crate::out::json(&s)?;
    } else {
        let text = format!(
            "{} cells by {} (target CV {:.3}): distribution error {:.2e} after {} iterations in {:.2} s",
            s.cells, s.method, s.target_cv, s.distribution_error, s.cvt_iterations, s.cvt_time_s
        ) + &format!(
            "\nparticles ({} vertices each, shape-gen D2 {} D3 {} D8 {}): solid fraction {:.4} of target {:.4}, \
             {} cells capped by their shape; worst vertex beyond its cell wall by {:.1e} (rounding)",
            s.particle_vertices,
            args.d2,
            args.d3,
            args.d8,
            s.solid_fraction,
            phi,
            s.capped_cells,
            s.worst_containment_violation.max(0.0)
        ) + "\n";
        if crate::files::is_std(&args.output) {
            eprint!("{text}"); // stdout holds the particles
        } else {
            out!("{text}");
        }
    }
    Ok(())
}
