//! `cargo xtask voronoi-fixtures` and `cargo xtask bench-voronoi`: voro++ as the oracle and
//! the peer of the `voronoi-cvt` crate.
//!
//! * `voronoi-fixtures [--check]` writes a few seed sets to `fixtures/voronoi/<name>.seeds.csv`,
//!   runs the Debian `voro++` command-line tool on each (`voro++ -o -c "%i %v %n" ...`, walls as
//!   `-wp` planes for the prism) and commits its output as `<name>.voro.txt` with a sidecar
//!   `<name>.meta.toml` (domain, command, voro++ version). The seeds are regenerated from fixed
//!   seeds, so `--check` verifies that the committed seed files are what this code writes.
//! * `bench-voronoi` times voro++ and `voronoi-cvt` on 10k and 100k random seeds in the unit
//!   cube in one run (voro++ end to end: read, compute, write; ours in-process with 1 and 2
//!   threads, and end to end writing the same text), and compares neighbour sets and volumes.

use anyhow::{bail, Context, Result};
use clap::Args;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use voronoi_cvt::{tessellate, CellSummary, Domain, DomainShape, TessellationParams};

/// Arguments of `voronoi-fixtures`.
#[derive(Args, Debug)]
pub struct FixtureArgs {
    /// Only check that the committed seed files match what this code generates (no voro++ needed).
    #[arg(long)]
    pub check: bool,
}

/// Arguments of `bench-voronoi`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Seed counts to run.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000")]
    pub sizes: Vec<usize>,
    /// Repetitions per timing (the best is reported).
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    /// Cells of the constrained-tessellation curves (0 to skip them).
    #[arg(long, default_value_t = 2000)]
    pub cvt_cells: usize,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lies in the workspace").to_path_buf()
}

/// A fixture: name, domain and seeds, all regenerated from fixed generator seeds.
struct FixtureSet {
    name: &'static str,
    domain: Domain,
    seeds: Vec<[f64; 3]>,
    note: &'static str,
}

fn fixture_sets() -> Vec<FixtureSet> {
    let mut sets = Vec::new();
    let cube = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(1);
    sets.push(FixtureSet {
        name: "random_50_cube",
        seeds: cube.random_seeds(50, &mut rng),
        domain: cube.clone(),
        note: "50 uniform random seeds in the unit cube (Pcg64 seed 1)",
    });
    let mut rng = Pcg64::seed_from_u64(2);
    sets.push(FixtureSet {
        name: "random_500_cube",
        seeds: cube.random_seeds(500, &mut rng),
        domain: cube.clone(),
        note: "500 uniform random seeds in the unit cube (Pcg64 seed 2)",
    });
    let slab = Domain::cuboid([0.0, 0.0, 0.0], [2.0, 1.0, 0.25]).expect("valid box");
    let mut rng = Pcg64::seed_from_u64(3);
    sets.push(FixtureSet {
        name: "random_200_slab",
        seeds: slab.random_seeds(200, &mut rng),
        domain: slab,
        note: "200 uniform random seeds in the flat box 2 x 1 x 0.25 (Pcg64 seed 3)",
    });
    let mut rng = Pcg64::seed_from_u64(4);
    let mut grid = Vec::new();
    for k in 0..5 {
        for j in 0..5 {
            for i in 0..5 {
                let jitter = |rng: &mut Pcg64| 0.1 * (rng.random::<f64>() - 0.5);
                grid.push([
                    (i as f64 + 0.5 + jitter(&mut rng)) / 5.0,
                    (j as f64 + 0.5 + jitter(&mut rng)) / 5.0,
                    (k as f64 + 0.5 + jitter(&mut rng)) / 5.0,
                ]);
            }
        }
    }
    sets.push(FixtureSet {
        name: "perturbed_grid_125_cube",
        seeds: grid,
        domain: cube.clone(),
        note: "5x5x5 grid in the unit cube, each seed moved by up to +-0.05 spacing (Pcg64 seed 4)",
    });
    let prism = Domain::prism([0.0, 0.0], 1.0, 0.0, 1.0, 12).expect("valid prism");
    let mut rng = Pcg64::seed_from_u64(5);
    sets.push(FixtureSet {
        name: "random_300_prism12",
        seeds: prism.random_seeds(300, &mut rng),
        domain: prism,
        note: "300 uniform random seeds in a 12-sided prism of circumradius 1 and height 1 (Pcg64 seed 5); \
               voro++ gets the prism's bounding box and the 12 sides as -wp plane walls",
    });
    sets
}

fn seeds_csv(seeds: &[[f64; 3]]) -> String {
    let mut s = String::from("x,y,z\n");
    for p in seeds {
        let _ = writeln!(s, "{:?},{:?},{:?}", p[0], p[1], p[2]);
    }
    s
}

/// The voro++ arguments for a domain: walls first, then the box.
fn voro_args(domain: &Domain) -> Vec<String> {
    let mut args = Vec::new();
    let (lo, hi) = domain.bounding_box();
    if let DomainShape::Prism { .. } = domain.shape() {
        for w in &domain.walls()[2..] {
            args.push("-wp".into());
            for v in [w.normal[0], w.normal[1], w.normal[2], w.offset] {
                args.push(format!("{v:?}"));
            }
        }
    }
    for a in 0..3 {
        args.push(format!("{:?}", lo[a]));
        args.push(format!("{:?}", hi[a]));
    }
    args
}

fn voro_version() -> Result<String> {
    let out = Command::new("voro++").arg("--version").output().context("running voro++ (apt-get install voro++)")?;
    let text = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    Ok(text.lines().next().unwrap_or("").trim().to_string())
}

/// Runs voro++ on `seeds` in `domain` with the given format; returns the output text and the
/// wall time of the voro++ process (seconds).
fn run_voro(domain: &Domain, seeds: &[[f64; 3]], format: &str, dir: &Path, stem: &str) -> Result<(String, f64)> {
    let input = dir.join(stem);
    let mut s = String::with_capacity(seeds.len() * 64);
    for (i, p) in seeds.iter().enumerate() {
        let _ = writeln!(s, "{i} {:?} {:?} {:?}", p[0], p[1], p[2]);
    }
    std::fs::write(&input, s)?;
    let mut cmd = Command::new("voro++");
    cmd.arg("-o").arg("-c").arg(format).args(voro_args(domain)).arg(&input);
    let t = Instant::now();
    let status = cmd.status().context("running voro++ (apt-get install voro++)")?;
    let wall = t.elapsed().as_secs_f64();
    if !status.success() {
        bail!("voro++ failed on {}", input.display());
    }
    let out = std::fs::read_to_string(input.with_extension("vol")).context("reading the voro++ output")?;
    Ok((out, wall))
}

/// Parses "%i %v %n" lines into id -> (volume, sorted seed neighbours).
fn parse_voro(text: &str) -> Result<HashMap<usize, (f64, Vec<usize>)>> {
    let mut m = HashMap::new();
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        let (Some(id), Some(v)) = (it.next(), it.next()) else { continue };
        let id: usize = id.parse().with_context(|| format!("voro++ line {}: id", ln + 1))?;
        let v: f64 = v.parse().with_context(|| format!("voro++ line {}: volume", ln + 1))?;
        let mut nb: Vec<usize> =
            it.filter_map(|t| t.parse::<i64>().ok()).filter(|&j| j >= 0).map(|j| j as usize).collect();
        nb.sort_unstable();
        m.insert(id, (v, nb));
    }
    Ok(m)
}

/// `cargo xtask voronoi-fixtures`.
pub fn fixtures(args: FixtureArgs) -> Result<()> {
    let dir = workspace_root().join("fixtures/voronoi");
    std::fs::create_dir_all(&dir)?;
    let sets = fixture_sets();
    if args.check {
        for set in &sets {
            let path = dir.join(format!("{}.seeds.csv", set.name));
            let committed = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
            if committed != seeds_csv(&set.seeds) {
                bail!("{} differs from what `cargo xtask voronoi-fixtures` writes", path.display());
            }
        }
        println!("voronoi fixtures: {} seed sets match", sets.len());
        return Ok(());
    }
    let version = voro_version()?;
    let tmp = std::env::temp_dir().join(format!("aggpack-voronoi-fixtures-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    for set in &sets {
        std::fs::write(dir.join(format!("{}.seeds.csv", set.name)), seeds_csv(&set.seeds))?;
        let (out, _) = run_voro(&set.domain, &set.seeds, "%i %v %n", &tmp, set.name)?;
        let n = out.lines().count();
        if n != set.seeds.len() {
            bail!("voro++ returned {n} cells for {} seeds in {}", set.seeds.len(), set.name);
        }
        std::fs::write(dir.join(format!("{}.voro.txt", set.name)), &out)?;
        let (lo, hi) = set.domain.bounding_box();
        let mut meta = String::new();
        let _ = writeln!(meta, "source = \"voro++ command-line tool ({version}), Debian package voro++\"");
        let _ = writeln!(
            meta,
            "command = \"voro++ -o -c '%i %v %n' {} {}.in\"",
            voro_args(&set.domain).join(" "),
            set.name
        );
        let _ = writeln!(meta, "notes = \"{}\"", set.note);
        let _ = writeln!(meta, "printed_precision = \"volumes with %g: 6 significant digits\"");
        let _ = writeln!(meta, "tolerance = \"neighbour sets exact; volumes 1e-5 relative\"");
        match set.domain.shape() {
            DomainShape::Cuboid => {
                let _ = writeln!(meta, "domain = \"cuboid\"\nlo = {lo:?}\nhi = {hi:?}");
            }
            DomainShape::Prism { center_xy, radius, sides } => {
                let _ = writeln!(
                    meta,
                    "domain = \"prism\"\ncenter_xy = {center_xy:?}\nradius = {radius:?}\nz0 = {:?}\nz1 = {:?}\nsides \
                        = {sides}",
                    lo[2], hi[2]
                );
            }
        }
        std::fs::write(dir.join(format!("{}.meta.toml", set.name)), meta)?;
        println!("{}: {} cells written", set.name, n);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}

fn best_of<T>(repeats: usize, mut f: impl FnMut() -> Result<T>) -> Result<(T, f64)> {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let r = f()?;
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    Ok((out.expect("at least one run"), best))
}

fn our_text(cells: &[CellSummary]) -> String {
    let mut s = String::with_capacity(cells.len() * 80);
    for c in cells {
        let _ = write!(s, "{} {}", c.seed, c.volume);
        for (nb, _) in &c.faces {
            match nb {
                voronoi_cvt::Neighbour::Seed(j) => {
                    let _ = write!(s, " {j}");
                }
                voronoi_cvt::Neighbour::Wall(w) => {
                    let _ = write!(s, " -{}", w + 1);
                }
            }
        }
        s.push('\n');
    }
    s
}

/// `cargo xtask bench-voronoi`.
pub fn bench(args: BenchArgs) -> Result<()> {
    let version = voro_version()?;
    let tmp = std::env::temp_dir().join(format!("aggpack-bench-voronoi-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    let domain = Domain::unit_cube();
    println!(
        "bench-voronoi: {version} vs voronoi-cvt, unit cube, uniform random seeds (Pcg64 seed 42), best of {}",
        args.repeats
    );
    println!(
        "{:>8} {:>12} {:>12} {:>12} {:>12} {:>10} {:>10} {:>12} {:>12}",
        "seeds", "voro++ s", "ours 1t s", "ours 2t s", "ours e2e s", "1t/voro", "2t/voro", "nb mismatch", "max dV/V"
    );
    for &n in &args.sizes {
        let mut rng = Pcg64::seed_from_u64(42);
        let seeds = domain.random_seeds(n, &mut rng);
        let ((voro_out, _), voro_s) =
            best_of(args.repeats, || run_voro(&domain, &seeds, "%i %v %n", &tmp, &format!("bench_{n}")))?;
        let voro = parse_voro(&voro_out)?;
        let serial = TessellationParams { parallel: false, ..TessellationParams::default() };
        let (cells, one_s) = best_of(args.repeats, || Ok(tessellate::<CellSummary>(&domain, &seeds, &serial)?))?;
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
        let par = TessellationParams::default();
        let (_, two_s) =
            best_of(args.repeats, || pool.install(|| Ok(tessellate::<CellSummary>(&domain, &seeds, &par)?)))?;
        // End to end like the voro++ CLI: read the input text, compute, write the same text.
        let input = tmp.join(format!("bench_{n}"));
        let out_path = tmp.join(format!("ours_{n}.vol"));
        let (_, e2e_s) = best_of(args.repeats, || {
            let text = std::fs::read_to_string(&input)?;
            let pts: Vec<[f64; 3]> = text
                .lines()
                .map(|l| {
                    let v: Vec<f64> = l.split_whitespace().skip(1).map(|t| t.parse().unwrap_or(f64::NAN)).collect();
                    [v[0], v[1], v[2]]
                })
                .collect();
            let cells = tessellate::<CellSummary>(&domain, &pts, &serial)?;
            std::fs::write(&out_path, our_text(&cells))?;
            Ok(())
        })?;
        let mut mismatch = 0;
        let mut max_dv = 0.0f64;
        for c in &cells {
            let (v, nb) = voro.get(&c.seed).with_context(|| format!("voro++ has no cell {}", c.seed))?;
            if *nb != c.neighbours() {
                mismatch += 1;
            }
            max_dv = max_dv.max((c.volume - v).abs() / v);
        }
        println!(
            "{:>8} {:>12.4} {:>12.4} {:>12.4} {:>12.4} {:>10.2} {:>10.2} {:>12} {:>12.2e}",
            n,
            voro_s,
            one_s,
            two_s,
            e2e_s,
            one_s / voro_s,
            two_s / voro_s,
            mismatch,
            max_dv
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
    if args.cvt_cells > 0 {
        cvt_curves(args.cvt_cells)?;
    }
    Ok(())
}

/// Error against iterations and run time of both constrained-tessellation methods.
fn cvt_curves(n: usize) -> Result<()> {
    use voronoi_cvt::cvt::{
        power_newton, random_moves, PowerNewtonParams, RandomMoveParams, TargetVolumes, Wasserstein,
    };
    let domain = Domain::unit_cube();
    let seeds = domain.random_seeds(n, &mut Pcg64::seed_from_u64(1));
    let target = TargetVolumes::normal(n, 0.8, 0.1, 1.0)?;
    let tess = TessellationParams::default();
    println!();
    println!(
        "constrained tessellation: {n} cells in the unit cube, normal volumes CV 0.8 censored at 0.1 mean \
         (realised CV {:.3}), error = normalised Wasserstein-1 of the sorted volumes",
        target.cv()
    );
    let p = RandomMoveParams { target_error: 0.05, max_iterations: 200_000, seed: 3, record_every: 1000 };
    let moves = random_moves(&domain, &seeds, &target, &Wasserstein, &p, &tess)?;
    println!(
        "random moves (dissertation): {} trials, {} accepted, final error {:.4} in {:.2} s",
        moves.iterations, moves.accepted, moves.error, moves.elapsed_s
    );
    println!("{:>10} {:>10} {:>10}", "trials", "error", "seconds");
    let mut next = 0.21;
    for h in &moves.history {
        if h.error <= next || h.iteration == moves.iterations {
            println!("{:>10} {:>10.4} {:>10.3}", h.iteration, h.error, h.elapsed_s);
            while next >= h.error {
                next -= 0.01;
            }
        }
    }
    let newton = power_newton(&domain, &seeds, &target, &Wasserstein, &PowerNewtonParams::default(), &tess)?;
    println!(
        "power Newton (fast): {} tessellations, final error {:.2e} in {:.2} s",
        newton.iterations, newton.error, newton.elapsed_s
    );
    println!("{:>10} {:>10} {:>10}", "tess.", "error", "seconds");
    for h in &newton.history {
        println!("{:>10} {:>10.2e} {:>10.3}", h.iteration, h.error, h.elapsed_s);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn committed_voronoi_seed_files_match_the_generator() {
        super::fixtures(super::FixtureArgs { check: true }).unwrap();
    }
}
