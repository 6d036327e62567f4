//! `cargo xtask convergence sgc`: the compactor's time scaling, error against run time.
//!
//! One specimen is compacted at several speed-ups S of the gyration (the simulated gyration runs S times
//! faster than the machine's 2 s). For each S the study prints the largest difference over N of the plate
//! height h(N) from the slowest run (the reference), the difference from the run at S / 2 (notes-sgc 3.4:
//! "h(N) must not change by more than 0.1 mm when S is halved"), the compaction h(1) - h(N_max) (so the error
//! can be read against how much the specimen actually moved), the imposed inertial number and the wall time.
//! The default speed-up of `SgcSpec` is the largest S whose error against the reference, and that of every
//! slower run, is under 0.1 mm.
//!
//! The default specimen compacts: 1000 monodisperse 2 mm spheres (Table 3.1's material and its 0 % fines
//! case; `--fine-mass-percent` makes it binary with size ratio 0.5) in a 20 mm mould, about 24 mm high once
//! loaded, gyrated 25 times (the dissertation's chapter-3 count). Preparation and loading do not depend on S, so
//! every run gyrates the same loaded specimen and the differences are the time scaling's alone. (The first
//! version of this study, 300 spheres in 5 gyrations, and a 400-sphere binary specimen only 3 diameters high,
//! moved the plate by 0.01-0.05 mm: too little to test anything.) `--csv` writes the table;
//! `docs/sgc/convergence.csv` is the committed run.

use anyhow::{Context, Result};
use sgc_sim::{SgcReport, SgcSpec, Silent};
use std::io::Write;

/// Options of `cargo xtask convergence sgc`.
#[derive(clap::Args, Debug)]
pub struct SgcConvergenceArgs {
    /// Particles of the specimen.
    #[arg(long, default_value_t = 1000)]
    particles: usize,
    /// Fine mass fraction of the binary specimen (size ratio 0.5), %; 0 = monodisperse 2 mm spheres.
    #[arg(long, default_value_t = 0.0)]
    fine_mass_percent: f64,
    /// Mould diameter, mm.
    #[arg(long, default_value_t = 20.0)]
    mould_mm: f64,
    /// Gyrations per run.
    #[arg(long, default_value_t = 25)]
    gyrations: u32,
    /// Speed-ups, fastest first; the last is the reference.
    #[arg(
        long,
        value_delimiter = ',',
        default_values_t = vec![6400.0, 3200.0, 1600.0, 800.0, 400.0, 200.0, 100.0, 50.0, 25.0, 12.5]
    )]
    speedups: Vec<f64>,
    /// Worker threads per run (results do not depend on it).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Skip the twin of the reference (the reference again at S (1 + 1e-6), whose difference from the reference
    /// is the chaotic floor of h(N): no speed-up can be resolved below it).
    #[arg(long)]
    no_twin: bool,
    /// Write the table as CSV here.
    #[arg(long)]
    csv: Option<std::path::PathBuf>,
}

/// The study's spec at speed-up `s`.
fn spec(a: &SgcConvergenceArgs, s: f64) -> Result<SgcSpec> {
    let text = format!(
        "name = \"conv-S{s}\"\nseed = 31\nthreads = {}\n[mould]\ndiameter_mm = {}\n[specimen]\nkind = \"binary\"\n\
         particles = {}\ncoarse_diameter_mm = 2.0\nsize_ratio = 0.5\nfine_mass_percent = {}\n[gyration]\n\
         speedup = {s}\ngyrations = {}\n[output]\nforce_pdf = false\n",
        a.threads, a.mould_mm, a.particles, a.fine_mass_percent, a.gyrations
    );
    Ok(SgcSpec::parse(&text, "convergence sgc")?)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Runs the study.
pub fn run(a: SgcConvergenceArgs) -> Result<()> {
    anyhow::ensure!(a.speedups.len() >= 2, "--speedups: give at least two values");
    anyhow::ensure!(
        a.speedups.windows(2).all(|w| w[0] > w[1]) && a.speedups.iter().all(|s| s.is_finite() && *s > 0.0),
        "--speedups must be positive and strictly decreasing (fastest first), got {:?}",
        a.speedups
    );
    let mut runs: Vec<(f64, SgcReport)> = Vec::new();
    for &s in &a.speedups {
        let sp = spec(&a, s)?;
        let r = sgc_sim::run(&sp, &mut Silent).with_context(|| format!("speed-up {s}"))?;
        eprintln!(
            "S = {s}: h(1) {:.4} h({}) {:.4} mm, wall {:.1} s",
            r.gyrations[0].height_mm,
            a.gyrations,
            r.heights_mm().last().copied().unwrap_or(f64::NAN),
            r.wall_time_s
        );
        runs.push((s, r));
    }
    let reference = runs.last().map(|r| r.1.heights_mm()).unwrap_or_default();
    let s_ref = a.speedups[a.speedups.len() - 1];
    let twin = if a.no_twin {
        None
    } else {
        let r = sgc_sim::run(&spec(&a, s_ref * (1.0 + 1e-6))?, &mut Silent).context("twin of the reference")?;
        Some(max_abs_diff(&r.heights_mm(), &reference))
    };
    let r0 = &runs.last().expect("two runs").1;
    println!(
        "convergence sgc: {} particles (2 mm coarse, size ratio 0.5, {} % fines by mass; Table 3.1 material), \
         mould {:.2} mm, {} gyrations, {} thread(s); reference S = {}",
        a.particles,
        a.fine_mass_percent,
        r0.mould_diameter_mm,
        a.gyrations,
        a.threads,
        a.speedups[a.speedups.len() - 1]
    );
    println!(
        "reference: loaded height {:.4} mm, h(1) {:.4} mm, h({}) {:.4} mm",
        r0.loaded_height_mm,
        reference.first().copied().unwrap_or(f64::NAN),
        a.gyrations,
        reference.last().copied().unwrap_or(f64::NAN)
    );
    println!(
        "{:>6} {:>14} {:>14} {:>14} {:>12} {:>10} {:>10} {:>10} {:>10}",
        "S",
        "max|dh| ref mm",
        "max|dh| S/2 mm",
        "dh(Nmax) mm",
        "h1-hN mm",
        "I_gyr",
        "servo max",
        "wall s",
        "gyr wall s"
    );
    let mut rows = Vec::new();
    for (k, (s, r)) in runs.iter().enumerate() {
        let h = r.heights_mm();
        let err = max_abs_diff(&h, &reference);
        let half = runs.get(k + 1).map_or(f64::NAN, |(_, n)| max_abs_diff(&h, &n.heights_mm()));
        let last = h.last().zip(reference.last()).map_or(f64::NAN, |(x, y)| x - y);
        let compaction = h.first().zip(h.last()).map_or(f64::NAN, |(x, y)| x - y);
        let i = r.gyrations.first().map_or(f64::NAN, |g| g.inertial_number_gyration);
        let servo = r.gyrations.iter().map(|g| g.servo_max_abs_error).fold(0.0, f64::max);
        println!(
            "{s:>6} {err:>14.4} {half:>14.4} {last:>14.4} {compaction:>12.4} {i:>10.2e} {servo:>10.4} {:>10.1} \
                {:>10.1}",
            r.wall_time_s, r.phase_times.gyrate_s
        );
        rows.push((*s, err, half, last, compaction, i, servo, r.wall_time_s, r.phase_times.gyrate_s));
    }
    // The largest S whose error, and that of every slower run, is under 0.1 mm.
    let mut default = None;
    for row in rows.iter().rev() {
        if row.1 < 0.1 {
            default = Some(row.0);
        } else {
            break;
        }
    }
    println!("largest speed-up with max |h(N) - h_ref(N)| < 0.1 mm (and every slower run too): {default:?}");
    if let Some(t) = twin {
        println!("chaotic floor: the reference at S = {} (1 + 1e-6) differs from it by max |dh| = {t:.4} mm", s_ref);
    }
    // The same criterion relative to the height: 0.1 mm of a 115 mm T 312 specimen.
    let rel = 0.1 / 115.0 * r0.loaded_height_mm;
    let mut default_rel = None;
    for row in rows.iter().rev() {
        if row.1 < rel {
            default_rel = Some(row.0);
        } else {
            break;
        }
    }
    println!("largest speed-up with max |dh| < {rel:.4} mm (0.1 mm of a 115 mm specimen, scaled): {default_rel:?}");
    if let Some(path) = &a.csv {
        let mut f = std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?;
        writeln!(
            f,
            "speedup,max_abs_dh_vs_reference_mm,max_abs_dh_vs_half_speedup_mm,dh_last_mm,compaction_h1_minus_hN_mm,\
             inertial_number_gyration,servo_max_abs_error,wall_s,gyration_wall_s"
        )?;
        for r in &rows {
            writeln!(
                f,
                "{},{:.6},{:.6},{:.6},{:.6},{:.4e},{:.5},{:.2},{:.2}",
                r.0, r.1, r.2, r.3, r.4, r.5, r.6, r.7, r.8
            )?;
        }
        writeln!(
            f,
            "# {} particles ({} % fines by mass), mould {} mm, {} gyrations, {} thread(s); reference S = {}",
            a.particles,
            a.fine_mass_percent,
            a.mould_mm,
            a.gyrations,
            a.threads,
            a.speedups[a.speedups.len() - 1]
        )?;
        if let Some(t) = twin {
            writeln!(f, "# chaotic floor (reference vs reference at S (1 + 1e-6)): max |dh| = {t:.6} mm")?;
        }
        for (s, r) in &runs {
            let h: Vec<String> = r.heights_mm().iter().map(|x| format!("{x:.5}")).collect();
            writeln!(f, "# h(N) mm at S = {s}: {}", h.join(" "))?;
        }
    }
    Ok(())
}
