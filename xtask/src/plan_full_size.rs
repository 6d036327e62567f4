//! `cargo xtask plan-full-size`: planning figures for a full-size gyratory specimen (150 mm mould), in one run.
//!
//! 1. **Counts.** The aggregate of a specimen of `--specimen-mass-g` (default 4700 g of mix at `--binder-pct` 5 %
//!    binder by mix mass: 4465 g of aggregate), its solid volume at the blend's bulk specific gravity, split by
//!    `gradation::particle_counts` (one sphere per sieve fraction, of the fraction's arithmetic mean diameter, as
//!    sgc-sim builds its gradation specimens) for every fraction above each cut. The count with the geometric mean
//!    of the sieve pair as the diameter is given beside it. Gradations: the Vavrik Block 1 blend
//!    (`fixtures/examples/blend_block1_luw.toml`) and chapter 5's RRSB (Eq 5.9, d_r 8.58 mm, n 0.746) cut at 12.5
//!    mm and renormalised to 100 % passing there, on the same sieves and at the Vavrik blend's specific gravity.
//!    Clumped coarse particles: every particle retained on 2.36 mm (the PCS of the 9.5 mm NMAS) as a clump of 24
//!    or 97 spheres (`cargo xtask sgc-force-pdf`'s default budget: 24 / 44 / 97 spheres for shape classes 2-4).
//! 2. **Memory.** Child processes of this binary (so that each peak is its own): a dem-core scene of `n` spheres on
//!    a simple cubic lattice at 0.1 % overlap (6 contacts per inner sphere), linear spring + Coulomb with the
//!    compactor's default material, six walls, 200 steps; VmRSS of `/proc/self/status` before building, after
//!    building, after stepping, and VmHWM. Bytes per sphere: least-squares slope of VmHWM against `n`. Every
//!    compactor run (3) reports its own VmHWM too.
//! 3. **dem-core time per gyration.** Reduced compactor specimens of the Vavrik blend (child processes, default
//!    material and speed-up S): at the first cut for each of `--sizes`, at every further cut for
//!    `--cut-particles`; each specimen geometrically similar to the full-size one (mould `150 (N / N_full)^(1/3)`
//!    mm, at least 3.3 largest diameters), `--gyrations` gyrations, on each of `--threads`. The rate
//!    (particle-steps/s of the gyration phase) is fitted as `a N^b` on the first cut's sizes; a further cut's rate
//!    is that law times the ratio measured at `--cut-particles`. Steps per gyration at full size:
//!    `gyration period / dt`, dt that of the reduced specimen of the same cut (the builder's dt follows the
//!    smallest sphere: the linear law's `sqrt(m / k)` with `k = 2 E R*` is proportional to the radius; checked
//!    across the cuts). Two one-thread runs of the largest size at once give the host's two-worker ceiling.
//! 4. **LIGGGHTS strong scaling.** The settle scene of `cargo xtask bench-peers` (`--liggghts-spheres`) on each
//!    of `--ranks`: particle-steps/s of the dense segment, parallel efficiency `E_P = R_P / (P R_1)`, and two
//!    extrapolations to a cluster's rank count: the measured efficiency held, and Amdahl's law with the serial
//!    fraction `s = 2 / S_2 - 1` of the measured two-rank speed-up `S_2`.
//! 5. **Crossover.** The sphere count at which 75 gyrations on the fastest measured thread count exceed
//!    `--max-hours`, or the memory exceeds `--workstation-gib`, whichever is smaller, per cut (the smallest
//!    sphere sets the steps per gyration).
//!
//! The measurements are one run each: read ratios within one invocation; the 1-minute load average is printed.

use crate::bench_peers::peers::{self, Peer};
use crate::bench_peers::scene::SettleScene;
use anyhow::{bail, Context, Result};
use dem_core::law::LinearCoulomb;
use dem_core::{SceneBuilder, Wall};
use gradation::Gradation;
use serde::{Deserialize, Serialize};
use sgc_sim::{SgcSpec, Silent};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Options of `cargo xtask plan-full-size`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// Mould diameter of the full-size specimen, mm.
    #[arg(long, default_value_t = 150.0)]
    mould_mm: f64,
    /// Mass of the specimen (mix), g.
    #[arg(long, default_value_t = 4700.0)]
    specimen_mass_g: f64,
    /// Binder content, % of the mix mass (the aggregate is the rest).
    #[arg(long, default_value_t = 5.0)]
    binder_pct: f64,
    /// Height of the compacted specimen, mm (reported: the aggregate's share of the specimen volume).
    #[arg(long, default_value_t = 115.0)]
    height_mm: f64,
    /// Cuts (smallest sieve kept), mm; the first is the one the rate's scaling with N is measured at.
    #[arg(long, value_delimiter = ',', default_values_t = vec![2.36, 1.18, 0.6])]
    cuts: Vec<f64>,
    /// Particle counts of the reduced specimens at the first cut.
    #[arg(long, value_delimiter = ',', default_values_t = vec![500usize, 1000, 2000, 4000])]
    sizes: Vec<usize>,
    /// Particle count of the reduced specimen at every further cut.
    #[arg(long, default_value_t = 4000)]
    cut_particles: usize,
    /// Gyrations of each reduced specimen.
    #[arg(long, default_value_t = 8)]
    gyrations: u32,
    /// Overlap limit of the reduced specimens (fraction of the smaller radius; the spec default is 0.5).
    #[arg(long, default_value_t = 0.9)]
    overlap_limit: f64,
    /// Cloud solid fraction of the reduced specimens (the spec default is 0.2: a denser cloud settles sooner).
    #[arg(long, default_value_t = 0.3)]
    cloud_fraction: f64,
    /// Kinetic-energy ratio at which the settle ends (the spec default is 1e-3).
    #[arg(long, default_value_t = 1e-2)]
    rest_kinetic_ratio: f64,
    /// Thread counts of the reduced specimens.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 2])]
    threads: Vec<usize>,
    /// Sphere counts of the memory probe.
    #[arg(long, value_delimiter = ',', default_values_t = vec![25_000usize, 50_000, 100_000, 200_000])]
    memory_sizes: Vec<usize>,
    /// Spheres of the LIGGGHTS settle scene (0: no LIGGGHTS runs).
    #[arg(long, default_value_t = 20_000)]
    liggghts_spheres: usize,
    /// LIGGGHTS rank counts.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 2])]
    ranks: Vec<usize>,
    /// Steps of the LIGGGHTS settle segment.
    #[arg(long, default_value_t = 10_000)]
    liggghts_settle_steps: u64,
    /// Steps of the LIGGGHTS dense (timed) segment.
    #[arg(long, default_value_t = 2_000)]
    liggghts_dense_steps: u64,
    /// Rank counts of a cluster to extrapolate LIGGGHTS to.
    #[arg(long, value_delimiter = ',', default_values_t = vec![16usize, 64, 256])]
    cluster_ranks: Vec<usize>,
    /// Crossover: the longest acceptable wall time of 75 gyrations on one machine, h.
    #[arg(long, default_value_t = 24.0)]
    max_hours: f64,
    /// Crossover: a workstation's memory, GiB.
    #[arg(long, default_value_t = 32.0)]
    workstation_gib: f64,
    /// Speed-ups S the full-size times are given for (steps per gyration scale as 1 / S).
    #[arg(long, value_delimiter = ',', default_values_t = vec![800.0, 50.0])]
    speedups: Vec<f64>,
    /// Write every measurement as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Run nothing: the figures from the measurements of an earlier `--json` file (the counts are recomputed).
    #[arg(long)]
    from_json: Option<PathBuf>,
    /// Work directory (default target/plan-full-size).
    #[arg(long)]
    work_dir: Option<PathBuf>,
    /// Internal: run the compactor spec of this JSON file and print its probe line.
    #[arg(long, hide = true)]
    probe_sgc: Option<PathBuf>,
    /// Internal: run the memory probe on this many spheres and print its line.
    #[arg(long, hide = true)]
    probe_memory: Option<usize>,
}

/// The gyrations a planning figure is given for (the dissertation's chapter 5).
const PLAN_GYRATIONS: f64 = 75.0;
/// Sieves the gradations are evaluated on, mm.
const SIEVES_MM: [f64; 9] = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];
/// Chapter 5's RRSB (Eq 5.9).
const RRSB_D_R_MM: f64 = 8.58;
const RRSB_N: f64 = 0.746;
/// Particles retained on this sieve are the coarse ones (clumps), mm.
const COARSE_MM: f64 = 2.36;
/// Spheres per clump: `sgc-force-pdf`'s default ODEC budget for shape classes 2 and 4.
const CLUMP_SPHERES: [usize; 2] = [24, 97];

/// Counts of one gradation at one cut.
#[derive(Debug, Clone, Serialize)]
pub struct CutCount {
    /// Gradation label.
    pub gradation: String,
    /// Cut, mm.
    pub cut_mm: f64,
    /// Spheres (arithmetic mean diameter per fraction, as sgc-sim).
    pub spheres: f64,
    /// Spheres with the geometric mean diameter per fraction.
    pub spheres_geometric: f64,
    /// Of them retained on 2.36 mm.
    pub coarse: f64,
    /// Spheres with the coarse particles as clumps of `CLUMP_SPHERES`.
    pub clump_spheres: [f64; 2],
    /// Smallest sphere diameter, mm.
    pub smallest_mm: f64,
    /// Largest sphere diameter, mm.
    pub largest_mm: f64,
}

/// What one compactor child reports.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SgcProbe {
    /// Cut, mm.
    pub cut_mm: f64,
    /// Threads.
    pub threads: usize,
    /// Spheres in the scene.
    pub spheres: usize,
    /// Mould diameter, mm.
    pub mould_mm: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Gyration period, s.
    pub period_s: f64,
    /// Steps of the gyration phase.
    pub gyration_steps: u64,
    /// Steps of all phases.
    pub steps: u64,
    /// Particle-steps per second of the gyration phase.
    pub particle_steps_per_s: f64,
    /// Wall time of preparation (build, settle, load), s.
    pub prepare_s: f64,
    /// Wall time of the gyration phase, s.
    pub gyrate_s: f64,
    /// VmRSS at the child's start, kB.
    pub rss_start_kb: u64,
    /// VmHWM at the end, kB.
    pub hwm_kb: u64,
}

/// What one memory child reports.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MemoryProbe {
    /// Spheres.
    pub n: usize,
    /// VmRSS before building, kB.
    pub rss_start_kb: u64,
    /// VmRSS after building, kB.
    pub rss_built_kb: u64,
    /// VmRSS after stepping, kB.
    pub rss_stepped_kb: u64,
    /// VmHWM at the end, kB.
    pub hwm_kb: u64,
    /// Sphere-sphere contacts after stepping.
    pub contacts: usize,
    /// Neighbour-list slots after stepping.
    pub slots: usize,
    /// `Scene::bytes_per_contact`.
    pub bytes_per_contact: usize,
}

/// One LIGGGHTS run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LiggghtsRun {
    /// Ranks.
    pub ranks: usize,
    /// Spheres.
    pub n: usize,
    /// Loop time of the dense segment, s.
    pub dense_s: f64,
    /// Particle-steps per second of the dense segment.
    pub particle_steps_per_s: f64,
    /// 1-minute load average before the run.
    pub load1: f64,
}

/// `a N^b` by least squares on logarithms.
pub fn fit_power(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let (a0, b) = fit_line(&points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect::<Vec<_>>())?;
    Some((a0.exp(), b))
}

/// `y = c0 + c1 x` by least squares (None for fewer than two distinct x).
pub fn fit_line(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (points.len() >= 2 && sxx > 0.0).then(|| (my - sxy / sxx * mx, sxy / sxx))
}

/// The counts of `g` at `cut_mm` for a solid volume `v_mm3` (module docs, item 1).
pub fn count(label: &str, g: &Gradation, v_mm3: f64, cut_mm: f64) -> Result<CutCount> {
    let f = gradation::particles::particle_counts(g, v_mm3, cut_mm)?;
    let f: Vec<_> = f.into_iter().filter(|c| c.count > 0.0).collect();
    if f.is_empty() {
        bail!("{label}: no particle above {cut_mm} mm");
    }
    let spheres: f64 = f.iter().map(|c| c.count).sum();
    let geo: f64 =
        f.iter().map(|c| v_mm3 * c.volume_fraction / (PI / 6.0 * (c.upper_mm * c.lower_mm).sqrt().powi(3))).sum();
    let coarse: f64 = f.iter().filter(|c| c.lower_mm >= COARSE_MM * (1.0 - 1e-12)).map(|c| c.count).sum();
    let clump = CLUMP_SPHERES.map(|m| spheres - coarse + coarse * m as f64);
    Ok(CutCount {
        gradation: label.into(),
        cut_mm,
        spheres,
        spheres_geometric: geo,
        coarse,
        clump_spheres: clump,
        smallest_mm: f.last().map_or(f64::NAN, |c| c.mean_diameter_mm),
        largest_mm: f[0].mean_diameter_mm,
    })
}

/// The Vavrik Block 1 blend and its bulk specific gravity.
fn vavrik_blend() -> Result<(Gradation, f64)> {
    let dir = crate::fixtures::workspace_root().join("fixtures/examples");
    let path = dir.join("blend_block1_luw.toml");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut load = |f: &str| {
        let p = dir.join(f);
        let s = std::fs::read_to_string(&p).map_err(|e| gradation::error::GradationError::Parse {
            context: p.display().to_string(),
            message: e.to_string(),
        })?;
        gradation::io::from_toml_str(&s, &p.display().to_string())
    };
    let comps = gradation::io::blend_from_toml_str(&text, &path.display().to_string(), &mut load)?;
    let parts: Vec<(&Gradation, f64)> = comps.iter().map(|c| (&c.stockpile.gradation, c.mass_pct)).collect();
    let g = gradation::blend::blend(&parts)?.resample(&SIEVES_MM)?;
    let gs: Vec<(f64, f64)> = comps
        .iter()
        .map(|c| c.stockpile.bulk_specific_gravity.map(|v| (c.mass_pct, v)).context("a stockpile without Gsb"))
        .collect::<Result<_>>()?;
    Ok((g, gradation::blend::blend_specific_gravity(&gs)?))
}

/// Chapter 5's RRSB on the sieves, renormalised to 100 % passing at the top sieve.
fn rrsb_gradation() -> Result<Gradation> {
    let top = gradation::rrsb::rrsb_passing(SIEVES_MM[0], RRSB_D_R_MM, RRSB_N);
    let p = SIEVES_MM.iter().map(|&d| 100.0 * gradation::rrsb::rrsb_passing(d, RRSB_D_R_MM, RRSB_N) / top).collect();
    Ok(Gradation::new(SIEVES_MM.to_vec(), p)?)
}

fn status_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse().ok()))
        })
        .unwrap_or(0)
}

fn load1() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(f64::NAN)
}

/// The memory probe (module docs, item 2), in this process.
fn memory_probe(n: usize) -> Result<MemoryProbe> {
    let rss_start_kb = status_kb("VmRSS:");
    let r = 1e-3;
    let a = 2.0 * r * (1.0 - 1e-3);
    let nx = (n as f64).cbrt().round().max(1.0) as usize;
    let nz = n.div_ceil(nx * nx);
    let mut b = SceneBuilder::new();
    let [mat, _] = sgc_sim::spec::MaterialSpec::default().materials();
    let m = b.material(mat);
    let cloud: Vec<[f64; 4]> = (0..n)
        .map(|k| {
            let (i, j, l) = (k % nx, (k / nx) % nx, k / (nx * nx));
            [r + a * i as f64, r + a * j as f64, r + a * l as f64, r]
        })
        .collect();
    b.cloud(&cloud, m);
    let (lx, lz) = (2.0 * r + a * (nx - 1) as f64 - 1e-6, 2.0 * r + a * (nz - 1) as f64 - 1e-6);
    for (p, q) in [
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([lx, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, lx, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, lz], [0.0, 0.0, -1.0]),
    ] {
        b.wall(Wall::plane(p, q).with_material(m));
    }
    let law = LinearCoulomb::from_materials(&[mat], sgc_sim::spec::MaterialSpec::default().poisson_ratio);
    let crit = b.critical_dt(&law)?;
    b.dt_s(crit.dt_s * crit.default_safety).gravity_m_s2([0.0; 3]).cundall_damping(0.0).threads(1);
    let mut s = b.build(law)?;
    let rss_built_kb = status_kb("VmRSS:");
    let rep = s.run(200);
    if let Some(stop) = rep.stop {
        bail!("memory probe stopped: {stop:?}");
    }
    Ok(MemoryProbe {
        n,
        rss_start_kb,
        rss_built_kb,
        rss_stepped_kb: status_kb("VmRSS:"),
        hwm_kb: status_kb("VmHWM:"),
        contacts: rep.contacts,
        slots: s.neighbour_slots(),
        bytes_per_contact: s.bytes_per_contact(),
    })
}

/// The compactor probe (module docs, item 3), in this process.
fn sgc_probe(path: &Path) -> Result<SgcProbe> {
    let rss_start_kb = status_kb("VmRSS:");
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let (cut_mm, spec): (f64, SgcSpec) = serde_json::from_str(&text)?;
    spec.validate()?;
    let r = sgc_sim::run(&spec, &mut Silent)?;
    let pt = &r.phase_times;
    Ok(SgcProbe {
        cut_mm,
        threads: spec.threads,
        spheres: r.spheres,
        mould_mm: r.mould_diameter_mm,
        dt_s: r.dt_s,
        period_s: r.gyration_period_s,
        gyration_steps: r.gyration_steps,
        steps: r.steps,
        particle_steps_per_s: r.particle_steps_per_s,
        prepare_s: pt.build_s + pt.settle_s + pt.load_s,
        gyrate_s: pt.gyrate_s,
        rss_start_kb,
        hwm_kb: status_kb("VmHWM:"),
    })
}

/// Starts this binary as a child on `args`.
fn child(args: &[String]) -> Result<std::process::Child> {
    let exe = std::env::current_exe()?;
    Command::new(exe)
        .arg("plan-full-size")
        .args(args)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .context("starting a probe child")
}

/// Waits for a child and parses its last stdout line.
fn finish<T: for<'de> Deserialize<'de>>(c: std::process::Child) -> Result<T> {
    let out = c.wait_with_output()?;
    if !out.status.success() {
        bail!("probe child failed: {}", out.status);
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().context("probe child printed nothing")?;
    Ok(serde_json::from_str(line)?)
}

/// A reduced specimen of the Vavrik blend (module docs, item 3).
fn reduced_spec(
    g: &Gradation,
    cut_mm: f64,
    particles: usize,
    full: &CutCount,
    a: &PlanArgs,
    threads: usize,
) -> Result<SgcSpec> {
    let sieves: Vec<String> = g.sieves_mm().iter().map(|v| format!("{v}")).collect();
    let pass: Vec<String> = g.percent_passing().iter().map(|v| format!("{v:.6}")).collect();
    let d = (a.mould_mm * (particles as f64 / full.spheres).cbrt()).max(3.3 * full.largest_mm);
    let text = format!(
        "name = \"plan-{cut_mm}-{particles}\"\nseed = 5\nthreads = {threads}\n[mould]\ndiameter_mm = {d:.3}\n\
         [specimen]\nkind = \"gradation\"\nparticles = {particles}\nsieves_mm = [{}]\npercent_passing = [{}]\n\
         cutoff_mm = {cut_mm}\ncoarse_threshold_mm = {COARSE_MM}\n[gyration]\ngyrations = {}\n",
        sieves.join(", "),
        pass.join(", "),
        a.gyrations
    );
    let mut s = SgcSpec::parse(&text, "plan-full-size")?;
    s.material.overlap_limit = a.overlap_limit;
    s.preparation.cloud_solid_fraction = a.cloud_fraction;
    s.preparation.rest_kinetic_ratio = a.rest_kinetic_ratio;
    s.validate()?;
    Ok(s)
}

fn write_spec(dir: &Path, tag: &str, cut_mm: f64, spec: &SgcSpec) -> Result<PathBuf> {
    let p = dir.join(format!("{tag}.json"));
    std::fs::write(&p, serde_json::to_string(&(cut_mm, spec))?)?;
    Ok(p)
}

/// Entry point of `cargo xtask plan-full-size`.
pub fn run(a: PlanArgs) -> Result<()> {
    if let Some(n) = a.probe_memory {
        println!("{}", serde_json::to_string(&memory_probe(n)?)?);
        return Ok(());
    }
    if let Some(p) = &a.probe_sgc {
        println!("{}", serde_json::to_string(&sgc_probe(p)?)?);
        return Ok(());
    }
    if a.cuts.is_empty() || a.sizes.len() < 2 || a.threads.is_empty() || a.threads.contains(&0) {
        bail!("give at least one cut, two --sizes and positive --threads");
    }
    let work = a.work_dir.clone().unwrap_or_else(|| crate::fixtures::workspace_root().join("target/plan-full-size"));
    std::fs::create_dir_all(&work)?;
    let t_start = std::time::Instant::now();

    // 1. Counts.
    let (vavrik, gsb) = vavrik_blend()?;
    let rrsb = rrsb_gradation()?;
    let agg_g = a.specimen_mass_g * (1.0 - a.binder_pct / 100.0);
    let v_mm3 = agg_g / gsb * 1e3;
    let area = PI * 0.25 * a.mould_mm * a.mould_mm;
    println!(
        "specimen: {} g of mix at {} % binder = {agg_g:.0} g of aggregate, Gsb {gsb:.3} (Vavrik blend): solid volume \
         {:.0} cm3, {:.1} % of a {} mm mould {} mm high",
        a.specimen_mass_g,
        a.binder_pct,
        v_mm3 * 1e-3,
        100.0 * v_mm3 / (area * a.height_mm),
        a.mould_mm,
        a.height_mm
    );
    let mut counts = Vec::new();
    for (label, g) in [("Vavrik Block 1 blend", &vavrik), ("chapter-5 RRSB", &rrsb)] {
        for &c in &a.cuts {
            counts.push(count(label, g, v_mm3, c)?);
        }
    }
    println!(
        "\n| gradation | cut mm | spheres | (geometric-mean d) | retained on 2.36 | clumps x24 | clumps x97 | \
         d_min mm |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for c in &counts {
        println!(
            "| {} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.3} |",
            c.gradation,
            c.cut_mm,
            c.spheres,
            c.spheres_geometric,
            c.coarse,
            c.clump_spheres[0],
            c.clump_spheres[1],
            c.smallest_mm
        );
    }
    let full: Vec<&CutCount> = counts.iter().filter(|c| c.gradation.starts_with("Vavrik")).collect();
    if let Some(f) = &a.from_json {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(f)?)?;
        let mem: Vec<MemoryProbe> = serde_json::from_value(v["memory"].clone())?;
        let probes: Vec<SgcProbe> = serde_json::from_value(v["sgc"].clone())?;
        let pair: Vec<SgcProbe> = serde_json::from_value(v["independent"].clone())?;
        let lig: Vec<LiggghtsRun> = serde_json::from_value(v["liggghts"].clone())?;
        let mem_fit = fit_line(&mem.iter().map(|m| (m.n as f64, m.hwm_kb as f64 * 1024.0)).collect::<Vec<_>>());
        let lone = probes
            .iter()
            .find(|r| r.threads == 1 && r.cut_mm == a.cuts[0] && Some(r.spheres) == pair.first().map(|p| p.spheres));
        let ceiling = lone.map(|l| pair.iter().map(|r| r.particle_steps_per_s).sum::<f64>() / l.particle_steps_per_s);
        print!("{}", report(&a, &full, &mem, mem_fit, &probes, &pair, ceiling, &lig));
        return Ok(());
    }

    // 2. Memory.
    let mut mem = Vec::new();
    for &n in &a.memory_sizes {
        let m: MemoryProbe = finish(child(&["--probe-memory".into(), n.to_string()])?)?;
        eprintln!(
            "memory N={n}: rss start {} kB, built {} kB, stepped {} kB, hwm {} kB, contacts {}, slots {}",
            m.rss_start_kb, m.rss_built_kb, m.rss_stepped_kb, m.hwm_kb, m.contacts, m.slots
        );
        mem.push(m);
    }
    let mem_fit = fit_line(&mem.iter().map(|m| (m.n as f64, m.hwm_kb as f64 * 1024.0)).collect::<Vec<_>>());

    // 3. dem-core on reduced specimens.
    let mut probes: Vec<SgcProbe> = Vec::new();
    let mut jobs: Vec<(f64, usize, usize)> = Vec::new();
    for &t in &a.threads {
        for &n in &a.sizes {
            jobs.push((a.cuts[0], n, t));
        }
        for &c in &a.cuts[1..] {
            jobs.push((c, a.cut_particles, t));
        }
    }
    for &(c, n, t) in &jobs {
        let fc = full.iter().find(|f| f.cut_mm == c).context("cut")?;
        let spec = reduced_spec(&vavrik, c, n, fc, &a, t)?;
        let p = write_spec(&work, &format!("sgc-{c}-{n}-t{t}"), c, &spec)?;
        let load = load1();
        let r: SgcProbe = finish(child(&["--probe-sgc".into(), p.display().to_string()])?)?;
        eprintln!(
            "sgc cut {c} N={n} t{t}: {} spheres, mould {:.1} mm, dt {:.3e} s, {:.3e} psps, prepare {:.1} s, gyrate \
             {:.1} s, hwm {} kB, load {load:.2}",
            r.spheres, r.mould_mm, r.dt_s, r.particle_steps_per_s, r.prepare_s, r.gyrate_s, r.hwm_kb
        );
        probes.push(r);
    }
    // The host's two-worker ceiling: two one-thread runs of the largest size at once.
    let n_max = *a.sizes.iter().max().unwrap_or(&0);
    let spec = reduced_spec(&vavrik, a.cuts[0], n_max, full[0], &a, 1)?;
    let p = write_spec(&work, "sgc-independent", a.cuts[0], &spec)?;
    let pair = [
        child(&["--probe-sgc".into(), p.display().to_string()])?,
        child(&["--probe-sgc".into(), p.display().to_string()])?,
    ];
    let pair: Vec<SgcProbe> = pair.into_iter().map(finish).collect::<Result<_>>()?;
    let lone = probes.iter().find(|r| r.threads == 1 && r.cut_mm == a.cuts[0] && r.spheres == pair[0].spheres);
    let ceiling = lone.map(|l| pair.iter().map(|r| r.particle_steps_per_s).sum::<f64>() / l.particle_steps_per_s);

    // 4. LIGGGHTS.
    let mut lig = Vec::new();
    if a.liggghts_spheres > 0 && Peer::Liggghts.available(2) {
        let sc = SettleScene::generate(a.liggghts_spheres, 12345)?;
        for &p in &a.ranks {
            let load = load1();
            let r = peers::run(
                Peer::Liggghts,
                &sc,
                p,
                a.liggghts_settle_steps,
                a.liggghts_dense_steps,
                &work.join(format!("liggghts-{}-{p}", a.liggghts_spheres)),
            )?;
            let psps = sc.n as f64 * a.liggghts_dense_steps as f64 / r.dense_s;
            eprintln!("liggghts N={} ranks {p}: dense {:.2} s, {psps:.3e} psps, load {load:.2}", sc.n, r.dense_s);
            lig.push(LiggghtsRun { ranks: p, n: sc.n, dense_s: r.dense_s, particle_steps_per_s: psps, load1: load });
        }
    } else if a.liggghts_spheres > 0 {
        println!("LIGGGHTS not run: `liggghts` or `mpirun` not on PATH (scripts/install-peers.sh)");
    }

    let report = report(&a, &full, &mem, mem_fit, &probes, &pair, ceiling, &lig);
    print!("{report}");
    println!("\nwall time of the whole run: {:.0} s", t_start.elapsed().as_secs_f64());
    if let Some(j) = &a.json {
        let v = serde_json::json!({
            "counts": counts, "memory": mem, "sgc": probes, "independent": pair, "liggghts": lig,
            "solid_volume_mm3": v_mm3, "gsb": gsb,
        });
        std::fs::write(j, serde_json::to_string_pretty(&v)?)?;
    }
    Ok(())
}

fn hours(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.0} s")
    } else if s < 3600.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// The figures (module docs, items 2-5) as Markdown.
#[allow(clippy::too_many_arguments)]
fn report(
    a: &PlanArgs,
    full: &[&CutCount],
    mem: &[MemoryProbe],
    mem_fit: Option<(f64, f64)>,
    probes: &[SgcProbe],
    pair: &[SgcProbe],
    ceiling: Option<f64>,
    lig: &[LiggghtsRun],
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "\nMemory probe (lattice scene, linear spring + Coulomb, 200 steps):\n");
    let _ = writeln!(s, "| spheres | contacts | slots | VmRSS built MB | VmRSS stepped MB | VmHWM MB |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for m in mem {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.1} | {:.1} |",
            m.n,
            m.contacts,
            m.slots,
            m.rss_built_kb as f64 / 1024.0,
            m.rss_stepped_kb as f64 / 1024.0,
            m.hwm_kb as f64 / 1024.0
        );
    }
    let (base, bps) = mem_fit.unwrap_or((f64::NAN, f64::NAN));
    let _ = writeln!(
        s,
        "\nVmHWM = {:.1} MB + {bps:.0} bytes per sphere (least squares); {} bytes per neighbour-list slot",
        base / 1048576.0,
        mem.first().map_or(0, |m| m.bytes_per_contact)
    );

    let _ = writeln!(s, "\nReduced compactor specimens (Vavrik blend, S = {}):\n", sgc_sim::spec::DEFAULT_SPEEDUP);
    let _ = writeln!(
        s,
        "| cut mm | threads | spheres | mould mm | dt s | steps / gyration | psps | prepare s | gyrate s | prepare in \
         gyrations | VmHWM MB | bytes / sphere |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in probes {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.1} | {:.3e} | {:.0} | {:.3e} | {:.1} | {:.1} | {:.0} | {:.1} | {:.0} |",
            r.cut_mm,
            r.threads,
            r.spheres,
            r.mould_mm,
            r.dt_s,
            r.period_s / r.dt_s,
            r.particle_steps_per_s,
            r.prepare_s,
            r.gyrate_s,
            r.prepare_s * f64::from(a.gyrations) / r.gyrate_s,
            r.hwm_kb as f64 / 1024.0,
            (r.hwm_kb as f64 - r.rss_start_kb as f64) * 1024.0 / r.spheres as f64
        );
    }
    for r in pair {
        let _ = writeln!(
            s,
            "independent 1-thread run beside another: {} spheres, {:.3e} psps",
            r.spheres, r.particle_steps_per_s
        );
    }
    if let Some(c) = ceiling {
        let _ = writeln!(s, "host's two-worker ceiling (two 1-thread runs at once / one alone): {c:.2}");
    }
    // dt law check: dt against the smallest radius over the cuts (1 thread).
    let first = probes.iter().find(|r| r.cut_mm == a.cuts[0]);
    for c in full {
        if let (Some(r0), Some(r)) = (first, probes.iter().find(|r| r.cut_mm == c.cut_mm)) {
            let d0 = full[0].smallest_mm;
            let _ = writeln!(
                s,
                "dt at cut {}: {:.4} of the first cut's, smallest diameter {:.4} of it",
                c.cut_mm,
                r.dt_s / r0.dt_s,
                c.smallest_mm / d0
            );
        }
    }

    // Fits and extrapolation per thread count.
    let _ = writeln!(s, "\nFull-size specimen (dem-core, {} gyrations):\n", PLAN_GYRATIONS);
    let s_meas = sgc_sim::spec::DEFAULT_SPEEDUP;
    let heads: Vec<String> = a.speedups.iter().map(|v| format!("S = {v}: per gyration, {PLAN_GYRATIONS}")).collect();
    let _ = writeln!(
        s,
        "| cut mm | spheres | memory GB | threads | rate fit a N^b | cut factor | psps at full size | {} |",
        heads.join(" | ")
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|{}", "---|".repeat(a.speedups.len()));
    // The thread count of the crossover: the one with the highest measured rate at the largest reduced size.
    let largest = |t: usize| {
        probes
            .iter()
            .filter(|r| r.threads == t && r.cut_mm == a.cuts[0])
            .max_by_key(|r| r.spheres)
            .map(|r| r.particle_steps_per_s)
    };
    let t_best =
        a.threads.iter().copied().max_by(|x, y| largest(*x).unwrap_or(0.0).total_cmp(&largest(*y).unwrap_or(0.0)));
    let mut best: Vec<(f64, f64, f64, f64)> = Vec::new(); // (cut, a*factor, b, steps per gyration at the measured S)
    for &t in &a.threads {
        let pts: Vec<(f64, f64)> = probes
            .iter()
            .filter(|r| r.threads == t && r.cut_mm == a.cuts[0])
            .map(|r| (r.spheres as f64, r.particle_steps_per_s))
            .collect();
        let Some((ca, cb)) = fit_power(&pts) else { continue };
        for c in full {
            let Some(r) = probes.iter().find(|r| {
                r.threads == t
                    && r.cut_mm == c.cut_mm
                    && (c.cut_mm != a.cuts[0] || r.spheres == pts.iter().map(|p| p.0 as usize).max().unwrap_or(0))
            }) else {
                continue;
            };
            let factor =
                if c.cut_mm == a.cuts[0] { 1.0 } else { r.particle_steps_per_s / (ca * (r.spheres as f64).powf(cb)) };
            let rate = ca * factor * c.spheres.powf(cb);
            let spg = r.period_s / r.dt_s;
            let cols: Vec<String> = a
                .speedups
                .iter()
                .map(|&sp| {
                    let per = c.spheres * spg * s_meas / sp / rate;
                    format!("{}, {}", hours(per), hours(per * PLAN_GYRATIONS))
                })
                .collect();
            let _ = writeln!(
                s,
                "| {} | {:.0} | {:.2} | {t} | {ca:.3e} N^{cb:.3} | {factor:.3} | {rate:.3e} | {} |",
                c.cut_mm,
                c.spheres,
                (base + bps * c.spheres) / 1e9,
                cols.join(" | ")
            );
            if Some(t) == t_best {
                best.push((c.cut_mm, ca * factor, cb, spg));
            }
        }
    }

    if !lig.is_empty() {
        let _ = writeln!(s, "\nLIGGGHTS, settle scene ({} spheres):\n", lig[0].n);
        let _ = writeln!(s, "| ranks | dense s | psps | speed-up | efficiency | load1 |");
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        let r1 = lig.iter().find(|r| r.ranks == 1).map(|r| r.particle_steps_per_s);
        for r in lig {
            let su = r1.map_or(f64::NAN, |v| r.particle_steps_per_s / v);
            let _ = writeln!(
                s,
                "| {} | {:.2} | {:.3e} | {su:.2} | {:.2} | {:.2} |",
                r.ranks,
                r.dense_s,
                r.particle_steps_per_s,
                su / r.ranks as f64,
                r.load1
            );
        }
        if let (Some(r1), Some(r2)) = (r1, lig.iter().find(|r| r.ranks == 2)) {
            let s2 = r2.particle_steps_per_s / r1;
            let e2 = s2 / 2.0;
            let serial = (2.0 / s2 - 1.0).clamp(0.0, 1.0);
            let _ = writeln!(s, "\nserial fraction (Amdahl, from S_2 = {s2:.2}): {serial:.3}\n");
            let _ = writeln!(
                s,
                "| cut mm | spheres | ranks | spheres / rank | psps (E_2 held) | {0} gyrations | psps (Amdahl) | {0} \
                 gyrations |",
                PLAN_GYRATIONS
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
            for c in full {
                let Some(r) = probes.iter().find(|r| r.cut_mm == c.cut_mm) else { continue };
                let spg = r.period_s / r.dt_s;
                for &p in &a.cluster_ranks {
                    let held = p as f64 * r1 * e2;
                    let amdahl = r1 / (serial + (1.0 - serial) / p as f64);
                    let t = |rate: f64| hours(c.spheres * spg * PLAN_GYRATIONS / rate);
                    let _ = writeln!(
                        s,
                        "| {} | {:.0} | {p} | {:.0} | {held:.3e} | {} | {amdahl:.3e} | {} |",
                        c.cut_mm,
                        c.spheres,
                        c.spheres / p as f64,
                        t(held),
                        t(amdahl)
                    );
                }
            }
        }
    }

    // 5. Crossover.
    let _ = writeln!(
        s,
        "\nCrossover: {} gyrations over {} h on {} thread(s) (the highest measured rate at the largest reduced size), \
         or VmHWM over {} GiB:\n",
        PLAN_GYRATIONS,
        a.max_hours,
        t_best.unwrap_or(0),
        a.workstation_gib
    );
    let _ = writeln!(s, "| smallest sphere (cut) | S | steps / gyration | N by time | N by memory | crossover |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let n_mem = (a.workstation_gib * 1024f64.powi(3) - base) / bps;
    for (cut, ca, cb, spg) in best {
        for &sp in &a.speedups {
            let spg = spg * s_meas / sp;
            // N spg G / (ca N^cb) = T  =>  N = (T ca / (spg G))^(1 / (1 - cb)); none by time for cb >= 1.
            let n_time = if cb < 1.0 {
                (a.max_hours * 3600.0 * ca / (spg * PLAN_GYRATIONS)).powf(1.0 / (1.0 - cb))
            } else {
                f64::INFINITY
            };
            let _ =
                writeln!(s, "| {cut} mm | {sp} | {spg:.0} | {n_time:.3e} | {n_mem:.3e} | {:.3e} |", n_time.min(n_mem));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_fits() {
        // One fraction 4.75-2.36 mm holding all the volume: spheres of 3.555 mm.
        let g = Gradation::new(vec![4.75, 2.36, 1.18], vec![100.0, 0.0, 0.0]).unwrap();
        let c = count("one", &g, 1.0e6, 2.36).unwrap();
        let d: f64 = 3.555;
        assert!((c.spheres - 1.0e6 / (PI / 6.0 * d.powi(3))).abs() < 1e-6);
        assert!(c.spheres_geometric > c.spheres, "the geometric mean is the smaller diameter");
        assert_eq!(c.coarse, c.spheres);
        assert!((c.clump_spheres[0] - 24.0 * c.spheres).abs() < 1e-6);
        assert!((c.smallest_mm - d).abs() < 1e-12);
        let (a, b) = fit_power(&[(500.0, 2.0 * 500f64.powf(0.1)), (4000.0, 2.0 * 4000f64.powf(0.1))]).unwrap();
        assert!((a - 2.0).abs() < 1e-9 && (b - 0.1).abs() < 1e-12);
        assert_eq!(fit_line(&[(1.0, 1.0)]), None);
        // The chapter-5 RRSB passes 100 % at the top sieve.
        assert!((rrsb_gradation().unwrap().percent_passing()[0] - 100.0).abs() < 1e-12);
    }
}
