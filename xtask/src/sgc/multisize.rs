//! `cargo xtask sgc-multisize`: blends of the Table 3.4 stockpiles (section 3.5).

use super::*;

/// Options of `cargo xtask sgc-multisize`.
#[derive(clap::Args, Debug)]
pub struct MultisizeArgs {
    /// Shares of the fine stockpile, % (default: section 3.5's CDT, DFT(k=1), DFT(k=2) (18, 46, 74) and 0, 100).
    #[arg(long, value_delimiter = ',')]
    shares: Option<Vec<f64>>,
    /// Particles per case.
    #[arg(long, default_value_t = 4000)]
    particles: usize,
    /// Smallest simulated size (the sieve below is dropped), mm.
    #[arg(long, default_value_t = 1.18)]
    cutoff_mm: f64,
    /// Coarse/fine boundary for CN_c (the PCS: 0.22 NMAS, Eq 3.15), mm.
    #[arg(long, default_value_t = 2.36)]
    coarse_threshold_mm: f64,
    /// Gyrations per case.
    #[arg(long, default_value_t = 5)]
    gyrations: u32,
    /// Speed-up of the gyration (100: I = 3e-3 for the 7.1 mm mean coarse size).
    #[arg(long, default_value_t = 100.0)]
    speedup: f64,
    /// Smallest mould diameter in largest-particle diameters (the compactor needs > 3); the few
    /// 9.5-12.5 mm particles would otherwise set a mould far wider than the specimen is high.
    #[arg(long, default_value_t = 3.5)]
    min_mould_diameters: f64,
    /// Worker threads per run.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Overlap limit (fraction of the smaller radius): the blends span size ratios down to 0.14, where
    /// Table 3.1's soft contacts indent the small particles by more than the spec default 0.5.
    #[arg(long, default_value_t = 0.9)]
    overlap_limit: f64,
    /// Results file (default fixtures/studies/sgc-multisize.json); cases already in it are not rerun.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Key of a multi-size case.
pub fn blend_key(share: f64) -> String {
    format!("blend-fine{share:.1}")
}

/// `cargo xtask sgc-multisize`: blends of the Table 3.4 stockpiles (share of the fine stockpile).
pub fn multisize(a: MultisizeArgs) -> Result<()> {
    let rows = crate::fixtures::read_published_csv("table_3_4_stockpiles.csv")?;
    let sieves: Vec<f64> = rows.iter().map(|r| r["sieve_mm"].parse()).collect::<Result<_, _>>()?;
    let coarse: Vec<f64> = rows.iter().map(|r| r["coarse_pct_passing"].parse()).collect::<Result<_, _>>()?;
    let fine: Vec<f64> = rows.iter().map(|r| r["fine_pct_passing"].parse()).collect::<Result<_, _>>()?;
    // Section 3.5's analytical thresholds (18, 46, 74 %) are where it samples, never an input.
    let shares = a.shares.clone().unwrap_or_else(|| vec![0.0, 18.0, 46.0, 74.0, 100.0]);
    let path = a.out.clone().unwrap_or_else(|| study_path("sgc-multisize"));
    let mut file = if path.exists() { read_study(&path)? } else { StudyFile::default() };
    file.study = "sgc-multisize".into();
    record_command(
        &mut file,
        format!("cargo xtask sgc-multisize {}", std::env::args().skip(2).collect::<Vec<_>>().join(" ")),
    );
    file.notes = format!(
        "Table 3.4 stockpiles blended by mass; sizes >= {} mm simulated (Eq 3.14 counts, corrected), coarse >= {} mm \
         (PCS); {} particles, S = {}, {} gyrations, seed {SEED}, Table 3.1 material; mould at least {} largest \
         diameters; overlap limit {} of the smaller radius; {} thread(s), release build.",
        a.cutoff_mm,
        a.coarse_threshold_mm,
        a.particles,
        a.speedup,
        a.gyrations,
        a.min_mould_diameters,
        a.overlap_limit,
        a.threads
    );
    println!("sgc-multisize: {} blends, results in {}", shares.len(), path.display());
    print_header();
    for &w in &shares {
        let key = blend_key(w);
        if let Some(c) = file.case(&key) {
            if c.particles.abs_diff(a.particles) <= a.particles / 50 + 2 && c.gyrations == a.gyrations {
                print_case(c);
                continue;
            }
        }
        let pp: Vec<f64> = coarse.iter().zip(&fine).map(|(c, f)| (1.0 - w / 100.0) * c + w / 100.0 * f).collect();
        let mut spec = base(
            &key,
            a.particles,
            a.speedup,
            a.gyrations,
            a.threads,
            SpecimenSpec::Gradation {
                particles: a.particles,
                sieves_mm: sieves.clone(),
                percent_passing: pp,
                cutoff_mm: a.cutoff_mm,
                coarse_threshold_mm: a.coarse_threshold_mm,
            },
            a.min_mould_diameters,
        )?;
        spec.material.overlap_limit = a.overlap_limit;
        spec.validate()?;
        let c = run_case(&key, None, w, spec, None)?;
        print_case(&c);
        save_case(&path, &mut file, c)?;
    }
    write_study(&path, &file)?;
    println!("all cases in the file: {:.1} s wall", file.total_wall_time_s);
    Ok(())
}
