//! The compactor studies: `cargo xtask sgc-binary [--full]`, `cargo xtask sgc-multisize [--full]`,
//! and `cargo xtask convergence sgc` (h(N) error against the slowest gyration, and wall time).
//!
//! Scale: the quick runs fit this 2-core machine in minutes and are far smaller than the
//! dissertation's 12,000-50,000 particles; `--full` runs every case of Table 3.1 at a larger count.
//! Every printed figure states the particle count, the speed-up and the wall time.

use anyhow::Result;
use sgc_sim::spec::SpecimenSpec;
use sgc_sim::{SgcReport, SgcSpec, Silent};
use std::time::Instant;

/// Options of the binary and multi-size studies.
#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    /// Every case of the study at a larger particle count (hours).
    #[arg(long)]
    full: bool,
    /// Worker threads per run.
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

/// Options of `cargo xtask convergence sgc`.
#[derive(clap::Args, Debug)]
pub struct ConvergenceArgs {
    /// Particles of the specimen.
    #[arg(long, default_value_t = 300)]
    particles: usize,
    /// Gyrations per run.
    #[arg(long, default_value_t = 5)]
    gyrations: u32,
    /// Worker threads per run.
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

fn base(
    name: &str,
    particles: usize,
    speedup: f64,
    gyrations: u32,
    threads: usize,
    specimen: SpecimenSpec,
) -> Result<SgcSpec> {
    let text = format!(
        "name = \"{name}\"\nseed = 31\nthreads = {threads}\n[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \"binary\"\nparticles = {particles}\ncoarse_diameter_mm = 2.0\nsize_ratio = 0.5\nfine_mass_percent = 0.0\n[gyration]\nspeedup = {speedup}\ngyrations = {gyrations}\n"
    );
    let mut s = SgcSpec::parse(&text, name)?;
    s.specimen = specimen;
    // Mould diameter from the solid volume: a specimen about as high as wide at 60 % solids,
    // and at least 7 largest diameters.
    let set = sgc_sim::specimen::particles(&s.specimen)?;
    let d = (4.0 * set.solid_volume_m3() / (0.6 * std::f64::consts::PI)).cbrt() * 1e3;
    let dmax = set.radii_m.iter().cloned().fold(0.0, f64::max) * 2e3;
    s.mould.diameter_mm = d.max(7.0 * dmax);
    s.validate()?;
    Ok(s)
}

fn interp(x: &[f64], y: &[f64], at: f64) -> f64 {
    for i in 1..x.len() {
        if at <= x[i] {
            let t = (at - x[i - 1]) / (x[i] - x[i - 1]);
            return y[i - 1] + t * (y[i] - y[i - 1]);
        }
    }
    *y.last().unwrap_or(&f64::NAN)
}

/// Section 3.3.2's CN_c at the CDT per size ratio (published; read from fixtures).
fn published_cn_cdt() -> Result<Vec<(f64, f64)>> {
    let rows = crate::fixtures::read_published_csv("section_3_3_2_cn_at_cdt.csv")?;
    rows.iter().map(|r| Ok((r["size_ratio"].parse::<f64>()?, r["cn_c_at_cdt"].parse::<f64>()?))).collect()
}

/// `cargo xtask sgc-binary`.
pub fn binary(a: StudyArgs) -> Result<()> {
    let (ratios, mffs, particles, speedup, gyr): (Vec<f64>, Vec<f64>, usize, f64, u32) = if a.full {
        (
            vec![0.10, 0.166, 0.20, 0.25, 0.33, 0.50, 0.66],
            (0..=10).map(|k| 10.0 * f64::from(k)).collect(),
            3000,
            50.0,
            25,
        )
    } else {
        (vec![0.50, 0.66], vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0], 600, 100.0, 10)
    };
    println!("sgc-binary: {} size ratios x {} fine fractions, {particles} particles, S = {speedup}, {gyr} gyrations, {} threads", ratios.len(), mffs.len(), a.threads);
    let published = published_cn_cdt()?;
    let t_all = Instant::now();
    let mut out = Vec::new();
    for &sr in &ratios {
        let mut rows: Vec<(f64, SgcReport)> = Vec::new();
        println!(
            "\nsize ratio {sr}\n{:>6} {:>7} {:>9} {:>7} {:>6} {:>6} {:>8} {:>9}",
            "MFF%", "real%", "phi_zone", "CN_c", "P_c", "P_f", "h_N mm", "wall s"
        );
        for &m in &mffs {
            let spec = base(
                &format!("sr{sr}-mff{m}"),
                particles,
                speedup,
                gyr,
                a.threads,
                SpecimenSpec::Binary { particles, coarse_diameter_mm: 2.0, size_ratio: sr, fine_mass_percent: m },
            )?;
            let r = sgc_sim::run(&spec, &mut Silent)?;
            let f = |o: Option<f64>| o.map_or("-".to_string(), |v| format!("{v:.2}"));
            println!(
                "{m:>6.0} {:>7.1} {:>9.4} {:>7} {:>6} {:>6} {:>8.3} {:>9.1}",
                r.fine_mass_percent,
                r.measures.zone_solid_fraction,
                f(r.measures.cn_c),
                f(r.measures.coarse_contact_probability),
                f(r.measures.fine_contact_probability),
                r.gyrations.last().map_or(f64::NAN, |g| g.height_mm),
                r.wall_time_s
            );
            rows.push((m, r));
        }
        // Thresholds from our own monosized packings (e = 1/phi - 1 at 0 % and 100 % fines).
        let phi0 = rows.first().map(|r| r.1.measures.zone_solid_fraction).unwrap_or(f64::NAN);
        let phi1 = rows.last().map(|r| r.1.measures.zone_solid_fraction).unwrap_or(f64::NAN);
        let (ec, ef) = (1.0 / phi0 - 1.0, 1.0 / phi1 - 1.0);
        let x: Vec<f64> = rows.iter().map(|r| r.1.fine_mass_percent).collect();
        let phi: Vec<f64> = rows.iter().map(|r| r.1.measures.zone_solid_fraction).collect();
        let cn: Vec<f64> = rows.iter().map(|r| r.1.measures.cn_c.unwrap_or(0.0)).collect();
        let peak = rows
            .iter()
            .max_by(|a, b| a.1.measures.zone_solid_fraction.total_cmp(&b.1.measures.zone_solid_fraction))
            .map(|r| (r.0, r.1.measures.zone_solid_fraction));
        match structure_zones::BinaryBlend::new(ec, ef, sr).and_then(|b| b.thresholds()) {
            Ok(t) => {
                let cn_cdt = interp(&x, &cn, t.mff_cdt_pct);
                let pubv = published.iter().find(|p| (p.0 - sr).abs() < 0.01).map(|p| p.1);
                println!(
                    "e_c {ec:.3}, e_f {ef:.3}: MFF at CDT {:.1} %, DFT(k=1) {:.1} %, DFT(k=2) {:.1} %",
                    t.mff_cdt_pct, t.mff_dft_k1_pct, t.mff_dft_k2_pct
                );
                println!(
                    "CN_c at CDT {cn_cdt:.2} (published {}), CN_c at DFT(k=1) {:.2}, DFT(k=2) {:.2}; density at DFT(k=1) {:.4} vs peak {:?}",
                    pubv.map_or("-".into(), |v| format!("{v:.2}")),
                    interp(&x, &cn, t.mff_dft_k1_pct),
                    interp(&x, &cn, t.mff_dft_k2_pct),
                    interp(&x, &phi, t.mff_dft_k1_pct),
                    peak
                );
                out.push(serde_json::json!({"size_ratio": sr, "e_c": ec, "e_f": ef, "mff_cdt": t.mff_cdt_pct, "mff_dft1": t.mff_dft_k1_pct, "mff_dft2": t.mff_dft_k2_pct, "cn_c_at_cdt": cn_cdt, "cn_c_at_cdt_published": pubv, "peak": peak, "mff": x, "phi": phi, "cn_c": cn}));
            }
            Err(e) => println!("thresholds not computable from e_c {ec:.3}, e_f {ef:.3}: {e}"),
        }
    }
    println!("\nwhole study: {:.1} s wall", t_all.elapsed().as_secs_f64());
    let path = crate::fixtures::workspace_root().join("target").join("sgc-binary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&out)?)?;
    println!("written {}", path.display());
    Ok(())
}

/// `cargo xtask sgc-multisize`: blends of the Table 3.4 stockpiles, 0-100 % fine stockpile.
pub fn multisize(a: StudyArgs) -> Result<()> {
    let rows = crate::fixtures::read_published_csv("table_3_4_stockpiles.csv")?;
    let sieves: Vec<f64> = rows.iter().map(|r| r["sieve_mm"].parse()).collect::<Result<_, _>>()?;
    let coarse: Vec<f64> = rows.iter().map(|r| r["coarse_pct_passing"].parse()).collect::<Result<_, _>>()?;
    let fine: Vec<f64> = rows.iter().map(|r| r["fine_pct_passing"].parse()).collect::<Result<_, _>>()?;
    let (shares, particles, cutoff): (Vec<f64>, usize, f64) = if a.full {
        ((0..=10).map(|k| 10.0 * f64::from(k)).collect(), 4000, 1.18)
    } else {
        (vec![0.0, 30.0, 60.0, 90.0], 500, 2.36)
    };
    println!("sgc-multisize: Table 3.4 blends, {particles} particles, sizes >= {cutoff} mm, coarse >= 4.75 mm (see docs/sgc.md)");
    println!("{:>7} {:>9} {:>7} {:>8} {:>9}", "fine%", "phi_zone", "CN_c", "h_N mm", "wall s");
    for &w in &shares {
        let pp: Vec<f64> = coarse.iter().zip(&fine).map(|(c, f)| (1.0 - w / 100.0) * c + w / 100.0 * f).collect();
        let spec = base(
            &format!("blend{w}"),
            particles,
            100.0,
            10,
            a.threads,
            SpecimenSpec::Gradation {
                particles,
                sieves_mm: sieves.clone(),
                percent_passing: pp,
                cutoff_mm: cutoff,
                coarse_threshold_mm: 4.75,
            },
        )?;
        let r = sgc_sim::run(&spec, &mut Silent)?;
        println!(
            "{w:>7.0} {:>9.4} {:>7} {:>8.3} {:>9.1}",
            r.measures.zone_solid_fraction,
            r.measures.cn_c.map_or("-".into(), |v| format!("{v:.2}")),
            r.gyrations.last().map_or(f64::NAN, |g| g.height_mm),
            r.wall_time_s
        );
    }
    Ok(())
}

/// `cargo xtask convergence sgc`: one specimen at several speed-ups; h(N) error against the
/// slowest run (the reference) and the wall time of each.
pub fn convergence(a: ConvergenceArgs) -> Result<()> {
    let speedups = [400.0, 200.0, 100.0, 50.0, 25.0];
    let specimen = SpecimenSpec::Binary {
        particles: a.particles,
        coarse_diameter_mm: 2.0,
        size_ratio: 0.5,
        fine_mass_percent: 30.0,
    };
    let mut runs = Vec::new();
    for &s in &speedups {
        let spec = base(&format!("conv-S{s}"), a.particles, s, a.gyrations, a.threads, specimen.clone())?;
        let r = sgc_sim::run(&spec, &mut Silent)?;
        runs.push((s, r));
    }
    let reference = runs.last().map(|r| r.1.heights_mm()).unwrap_or_default();
    println!(
        "convergence sgc: {} particles, {} gyrations, reference S = {}",
        a.particles,
        a.gyrations,
        speedups[speedups.len() - 1]
    );
    println!(
        "{:>6} {:>12} {:>12} {:>10} {:>10} {:>10}",
        "S", "max|dh| mm", "dh(N) mm", "I_gyr", "wall s", "gyr wall s"
    );
    let mut default = None;
    for (s, r) in &runs {
        let h = r.heights_mm();
        let err = h.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let last = h.last().zip(reference.last()).map_or(f64::NAN, |(a, b)| a - b);
        let i = r.gyrations.first().map_or(f64::NAN, |g| g.inertial_number_gyration);
        println!("{s:>6} {err:>12.4} {last:>12.4} {i:>10.2e} {:>10.1} {:>10.1}", r.wall_time_s, r.phase_times.gyrate_s);
        if err < 0.1 && default.is_none() && *s < speedups[0] * 2.0 {
            default = Some(*s);
        }
    }
    println!("largest speed-up with max |h(N) - h_ref(N)| < 0.1 mm: {default:?}");
    Ok(())
}
