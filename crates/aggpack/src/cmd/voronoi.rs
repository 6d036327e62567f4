//! `aggpack voronoi SEEDS.csv --box x0,y0,z0,x1,y1,z1 [--json]`: the bounded Voronoi cells of
//! the seeds (a CSV with columns `x,y,z`), one per seed in seed order, with volume, centroid and
//! neighbours (0-based seed indices; walls left out). `--cylinder cx,cy,r,z0,z1 --sides N`
//! tessellates a cylinder approximated by the N-sided prism inscribed in it instead.

use anyhow::{bail, Context, Result};
use clap::Parser;
use serde::Serialize;
use std::path::PathBuf;
use voronoi_cvt::{tessellate, Cell, Domain, TessellationParams};

/// Arguments of `aggpack voronoi`.
#[derive(Parser, Debug)]
pub struct Args {
    /// CSV file of seeds with a header `x,y,z`.
    pub seeds: PathBuf,
    /// The box as x0,y0,z0,x1,y1,z1.
    #[arg(long = "box", value_delimiter = ',', allow_negative_numbers = true)]
    pub bounds: Option<Vec<f64>>,
    /// A cylinder cx,cy,r,z0,z1 (approximated by an inscribed prism of --sides sides).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, conflicts_with = "bounds")]
    pub cylinder: Option<Vec<f64>>,
    /// Number of prism sides for --cylinder (3 to 4096).
    #[arg(long, default_value_t = 32)]
    pub sides: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// One cell of `aggpack voronoi --json` (lengths in the seeds' unit).
#[derive(Serialize)]
pub struct CellOut {
    /// Row of the cell's seed in the file, 0-based.
    pub seed_index: usize,
    /// Cell volume.
    pub volume: f64,
    /// Cell centroid.
    pub centroid: [f64; 3],
    /// Seed indices (0-based) of the cells sharing a face (walls left out).
    pub neighbours: Vec<usize>,
    /// Faces, walls included.
    pub faces: usize,
}

/// The document of `aggpack voronoi --json` (docs/json/voronoi.md).
#[derive(Serialize)]
pub struct VoronoiReport {
    /// Volume of the domain.
    pub domain_volume: f64,
    /// Sum of the cell volumes.
    pub total_volume: f64,
    /// |total - domain| / domain.
    pub relative_gap: f64,
    /// The cells in seed order.
    pub cells: Vec<CellOut>,
}

/// Tessellates the seeds of `args` and builds the report.
pub fn report(args: &Args) -> Result<VoronoiReport> {
    let domain = domain_from(&args.bounds, &args.cylinder, args.sides)?;
    let dv = domain.volume();
    if !(dv.is_finite() && dv > 0.0) {
        bail!(
            "{}: the domain volume is {dv}: give coordinates whose extents multiply to a finite volume",
            domain_flag(args)
        );
    }
    let seeds = read_seeds(&args.seeds)?;
    let cells: Vec<Cell> = tessellate(&domain, &seeds, &TessellationParams::default())
        .with_context(|| format!("tessellating {}", args.seeds.display()))?;
    let total: f64 = cells.iter().map(|c| c.volume).sum();
    let r = VoronoiReport {
        domain_volume: dv,
        total_volume: total,
        relative_gap: (total - dv).abs() / dv,
        cells: cells
            .iter()
            .map(|c| CellOut {
                seed_index: c.seed,
                volume: c.volume,
                centroid: c.centroid,
                neighbours: c.neighbours(),
                faces: c.faces.len(),
            })
            .collect(),
    };
    crate::out::check_finite(&r).with_context(|| format!("{} with {}", domain_flag(args), args.seeds.display()))?;
    Ok(r)
}

fn domain_flag(args: &Args) -> &'static str {
    if args.cylinder.is_some() {
        "--cylinder"
    } else {
        "--box"
    }
}

/// The most prism sides `--sides` accepts (each side is a bounding plane of every cell).
pub const MAX_SIDES: usize = 4096;

/// Builds the domain from `--box` or `--cylinder`.
pub fn domain_from(bounds: &Option<Vec<f64>>, cylinder: &Option<Vec<f64>>, sides: usize) -> Result<Domain> {
    if cylinder.is_some() && !(3..=MAX_SIDES).contains(&sides) {
        bail!("--sides {sides}: the prism of --cylinder needs 3 to {MAX_SIDES} sides");
    }
    match (bounds, cylinder) {
        (Some(b), None) if b.len() != 6 => bail!("--box needs 6 numbers x0,y0,z0,x1,y1,z1, got {}", b.len()),
        (None, Some(c)) if c.len() != 5 => bail!("--cylinder needs 5 numbers cx,cy,r,z0,z1, got {}", c.len()),
        (Some(b), None) => Ok(Domain::cuboid([b[0], b[1], b[2]], [b[3], b[4], b[5]]).context("--box")?),
        (None, Some(c)) => Ok(Domain::prism([c[0], c[1]], c[2], c[3], c[4], sides).context("--cylinder")?),
        _ => bail!("give the domain as --box x0,y0,z0,x1,y1,z1 or --cylinder cx,cy,r,z0,z1"),
    }
}

/// Reads seeds from a CSV with columns `x,y,z` (any order, other columns ignored).
pub fn read_seeds(path: &std::path::Path) -> Result<Vec<[f64; 3]>> {
    let bytes = crate::files::read_bytes(path)?;
    let name = crate::files::name(path);
    let mut rdr = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(bytes.as_slice());
    let headers = rdr.headers().with_context(|| format!("{name}: reading the header"))?.clone();
    let col = |col: &str| -> Result<usize> {
        headers
            .iter()
            .position(|h| h.eq_ignore_ascii_case(col))
            .with_context(|| format!("{name}: no column `{col}` (the header must name x,y,z)"))
    };
    let (ix, iy, iz) = (col("x")?, col("y")?, col("z")?);
    let mut seeds = Vec::new();
    for (row, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{name}: data row {} (1-based)", row + 1))?;
        let mut p = [0.0; 3];
        for (k, (i, column)) in [(ix, "x"), (iy, "y"), (iz, "z")].into_iter().enumerate() {
            let text = rec.get(i).unwrap_or("");
            let v: f64 = text.parse().with_context(|| {
                format!("{name}: data row {} (1-based), column {column}: `{text}` is not a number", row + 1)
            })?;
            if !v.is_finite() {
                bail!("{name}: data row {} (1-based), column {column}: {v} is not finite", row + 1);
            }
            p[k] = v;
        }
        seeds.push(p);
    }
    Ok(seeds)
}

/// Runs `aggpack voronoi`.
pub fn run(args: Args) -> Result<()> {
    let out = report(&args)?;
    if args.json {
        crate::out::json(&out)?;
    } else {
        outln!("{:>6} {:>14} {:>6}  neighbours (seed indices, 0-based)", "seed", "volume", "faces");
        for c in &out.cells {
            let nb: Vec<String> = c.neighbours.iter().map(|j| j.to_string()).collect();
            outln!("{:>6} {:>14.8e} {:>6}  {}", c.seed_index, c.volume, c.faces, nb.join(" "));
        }
        outln!(
            "{} cells, total volume {:.15e} (domain {:.15e}, relative gap {:.1e})",
            out.cells.len(),
            out.total_volume,
            out.domain_volume,
            out.relative_gap
        );
    }
    Ok(())
}

/// The voronoi section of `aggpack demo`: a constrained tessellation of 300 cells in the unit
/// cube, normal volumes with CV 0.8 (censored at 0.1 of the mean), by the dissertation's random
/// moves to 10 % error and by the power-diagram Newton method, each with its reached volume CV,
/// distribution error and run time.
pub fn demo_section() -> Result<(String, serde_json::Value)> {
    use rand::SeedableRng;
    use std::fmt::Write as _;
    use voronoi_cvt::cvt::{
        coefficient_of_variation, power_newton, random_moves, PowerNewtonParams, RandomMoveParams, TargetVolumes,
        Wasserstein,
    };
    let n = 300;
    let d = Domain::unit_cube();
    let seeds = d.random_seeds(n, &mut rand_pcg::Pcg64::seed_from_u64(2026));
    let target = TargetVolumes::normal(n, 0.8, 0.1, 1.0)?;
    let tp = TessellationParams::default();
    let moves = RandomMoveParams { target_error: 0.1, max_iterations: 20_000, seed: 7, record_every: 1000 };
    let rm = random_moves(&d, &seeds, &target, &Wasserstein, &moves, &tp)?;
    let pn = power_newton(&d, &seeds, &target, &Wasserstein, &PowerNewtonParams::default(), &tp)?;
    let mut s = String::new();
    let _ = writeln!(s, "== voronoi-cvt: constrained Voronoi tessellation, {n} cells in the unit cube ==");
    let _ = writeln!(s, "target: normal cell volumes, CV 0.8 censored at 0.1 mean -> CV {:.3}", target.cv());
    let _ = writeln!(s, "{:<34} {:>9} {:>10} {:>11} {:>9}", "method", "volume CV", "W1 error", "iterations", "time s");
    let mut methods = Vec::new();
    for (name, key, r) in
        [("random moves (dissertation)", "moves", &rm), ("power diagram, Newton weights", "power", &pn)]
    {
        let v: Vec<f64> = r.cells.iter().map(|c| c.volume).collect();
        methods.push(DemoMethod {
            method: key,
            volume_cv: coefficient_of_variation(&v),
            distribution_error: r.error,
            iterations: r.iterations,
            time_s: r.elapsed_s,
        });
        let _ = writeln!(
            s,
            "{:<34} {:>9.3} {:>10.2e} {:>11} {:>9.3}",
            name,
            coefficient_of_variation(&v),
            r.error,
            r.iterations,
            r.elapsed_s
        );
    }
    let json = serde_json::json!({
        "cells": n,
        "target_cv": target.cv(),
        "methods": crate::out::value(&methods)?,
    });
    Ok((s, json))
}

/// One method of the demo's constrained tessellation.
#[derive(Serialize)]
struct DemoMethod {
    method: &'static str,
    volume_cv: f64,
    distribution_error: f64,
    iterations: usize,
    time_s: f64,
}
