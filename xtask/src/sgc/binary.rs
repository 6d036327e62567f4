//! `cargo xtask sgc-binary`: the binary mixtures of Table 3.1 (section 3.3).

use super::*;

/// Options of `cargo xtask sgc-binary`.
#[derive(clap::Args, Debug)]
pub struct BinaryArgs {
    /// Size ratios (default: the seven of Table 3.1).
    #[arg(long, value_delimiter = ',')]
    ratios: Option<Vec<f64>>,
    /// Fine mass fractions of the mixed cases, % (default: 20, 40, 60, 80 and the published CDT,
    /// DFT(k=1) and DFT(k=2) fractions of Table 3.2 for each size ratio).
    #[arg(long, value_delimiter = ',')]
    mff: Option<Vec<f64>>,
    /// Specimen height in coarse diameters (the mould is 7 coarse diameters wide); the particle
    /// count of a case follows from it at an assumed solid fraction of 0.62.
    #[arg(long, default_value_t = 5.0)]
    height_diameters: f64,
    /// Fewest coarse particles of a mixed case (the specimen is made higher to reach them).
    #[arg(long, default_value_t = 60)]
    coarse: usize,
    /// Largest particle count of one case (a case needing more is not run, and recorded so).
    #[arg(long, default_value_t = 4000)]
    max_particles: usize,
    /// Gyrations per case (the dissertation: 25).
    #[arg(long, default_value_t = 5)]
    gyrations: u32,
    /// Coarse particles' inertial number in gyration; sets S per size ratio (capped to 10..400).
    #[arg(long, default_value_t = 3e-3)]
    inertial_number: f64,
    /// Fine diameter, mm (the coarse one is d_f / sr).
    #[arg(long, default_value_t = 1.0)]
    fine_diameter_mm: f64,
    /// Worker threads per run.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Results file (default fixtures/studies/sgc-binary.json); cases already in it are not rerun.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Stop a run when an overlap exceeds this fraction of the smaller radius (spec default 0.5). At
    /// small size ratios a coarse force chain through one fine contact overlaps it by about
    /// `sigma pi / (2 E sr^2)` fine radii on average (0.47 at sr 0.2 with Table 3.1's E): the
    /// default stops those runs, a larger limit lets them finish and is recorded with the case.
    #[arg(long)]
    overlap_limit: Option<f64>,
    /// Only print the plan (counts, S, estimated cost) and exit.
    #[arg(long)]
    plan: bool,
    /// Rerun the planned mixed cases even when the results file has them (not the monosized end point).
    #[arg(long)]
    rerun: bool,
    /// Alternative contact criterion reported beside the default CN_c (overlap > 0, the dissertation's
    /// stated definition): count a coarse-coarse contact only when its overlap exceeds this fraction of the
    /// smaller radius (a rigid-particle reading of Table 3.1's soft contacts; see REPRODUCTION, "What moves
    /// CN_c"). Every case stores CN_c at the `CN_OVERLAP_FRACTIONS` and `CN_FORCE_FRACTIONS` anyway.
    #[arg(long)]
    contact_min_overlap: Option<f64>,
    /// Measure the alternative CN_c criteria on a kept final snapshot (`aggpack sgc run`'s `.vtu`, written with
    /// `output.vtk_every`) of the case `--ratios R --mff M`
    /// already in the results file, store them in that case, and exit (no DEM run).
    #[arg(long)]
    remeasure_vtk: Option<PathBuf>,
}

/// Overlap thresholds (fraction of the smaller radius) at which every case stores an alternative CN_c.
pub const CN_OVERLAP_FRACTIONS: [f64; 5] = PROBE_OVERLAP_FRACTIONS;
/// Normal-force thresholds (fraction of the mean particle-particle normal force) at which every case stores
/// an alternative CN_c; the force of a snapshot's contact is the linear law's elastic `2 E R* delta`.
pub const CN_FORCE_FRACTIONS: [f64; 4] = PROBE_FORCE_FRACTIONS;

/// Published Table 3.2 fractions (CDT, DFT k=1, DFT k=2) of size ratio `sr`: where the study
/// samples; never an input of a computed value.
pub fn published_thresholds(sr: f64) -> Result<Option<[f64; 3]>> {
    let rows = crate::fixtures::read_published_csv("table_3_2_mff_thresholds.csv")?;
    for r in rows {
        let s: f64 = r["size_ratio"].parse()?;
        if (s - sr).abs() < 0.01 {
            return Ok(Some([r["MFF_CDT_pct"].parse()?, r["MFF_DFT_k1_pct"].parse()?, r["MFF_DFT_k2_pct"].parse()?]));
        }
    }
    Ok(None)
}

/// Key of a binary case.
pub fn binary_key(sr: f64, mff: f64) -> String {
    format!("sr{sr:.3}-mff{mff:.1}")
}

/// Key of the monosized packing, used at 0 % and at 100 % fines of every size ratio (scale-free:
/// module docs).
pub const MONO: &str = "mono";

/// The default results file of a study.
pub fn study_path(name: &str) -> PathBuf {
    crate::fixtures::workspace_root().join("fixtures").join("studies").join(format!("{name}.json"))
}

pub(super) fn record_command(file: &mut StudyFile, cmd: String) {
    if file.commands.is_empty() && !file.command.is_empty() {
        file.commands.push(file.command.clone());
    }
    file.commands.push(cmd.clone());
    file.command = cmd;
}

pub(super) fn save_case(path: &Path, file: &mut StudyFile, c: CaseResult) -> Result<()> {
    file.cases.retain(|x| x.key != c.key);
    file.cases.push(c);
    file.total_wall_time_s = file.cases.iter().map(|c| c.wall_time_s).sum();
    write_study(path, file)
}

pub(super) fn print_case(c: &CaseResult) {
    let f = |o: Option<f64>| o.map_or("-".to_string(), |v| format!("{v:.2}"));
    println!(
        "{:<18} {:>6.1} {:>6} {:>5} {:>5.0} {:>8.2e} {:>7.4} {:>6} {:>4} {:>5} {:>5} {:>7.1}",
        c.key,
        c.mff_pct,
        c.particles,
        c.coarse_particles,
        c.speedup,
        c.inertial_number,
        c.zone_solid_fraction,
        f(c.cn_c),
        c.coarse_in_zone,
        f(StudyFile::probability(c, true, 0.02)),
        f(StudyFile::probability(c, false, 0.02)),
        c.wall_time_s
    );
}

pub(super) fn print_header() {
    println!(
        "{:<18} {:>6} {:>6} {:>5} {:>5} {:>8} {:>7} {:>6} {:>4} {:>5} {:>5} {:>7}",
        "case", "MFF%", "N", "N_c", "S", "I", "phi", "CN_c", "Nc_z", "P_c", "P_f", "wall s"
    );
}

/// `cargo xtask sgc-binary`.
pub fn binary(a: BinaryArgs) -> Result<()> {
    let ratios = a.ratios.clone().unwrap_or_else(|| vec![0.66, 0.50, 0.33, 0.25, 0.20, 0.166, 0.10]);
    let path = a.out.clone().unwrap_or_else(|| study_path("sgc-binary"));
    let mut file = if path.exists() { read_study(&path)? } else { StudyFile::default() };
    file.study = "sgc-binary".into();
    record_command(
        &mut file,
        format!("cargo xtask sgc-binary {}", std::env::args().skip(2).collect::<Vec<_>>().join(" ")),
    );
    file.notes = format!(
        "Table 3.1 parameters (linear spring + Coulomb, E = 5e7 Pa, nu = 0.3, rho = 2600, 35 deg, 600 kPa, 1.16 deg); \
         fine diameter {} mm, coarse d_f/sr; S per size ratio for I = {:.1e} on the coarse particles; {} gyrations; \
         seed {SEED}; every specimen 7 coarse diameters wide and about {} high (at least {} coarse particles), at \
         most {} particles; the monosized end point is one run (d = 2 d_f, same geometry in its own diameters) used \
         at 0 % and 100 % fines; {} thread(s) on a shared 2-core machine, release build.",
        a.fine_diameter_mm, a.inertial_number, a.gyrations, a.height_diameters, a.coarse, a.max_particles, a.threads
    );
    if let Some(vtk) = &a.remeasure_vtk {
        return remeasure(&path, &mut file, vtk, &ratios, a.mff.as_deref().unwrap_or(&[]), a.contact_min_overlap);
    }
    let df = a.fine_diameter_mm;
    let counts = |sr: f64, m: f64| specimen_counts(a.height_diameters, a.coarse, sr, m);
    let mono_n = counts(0.5, 0.0).0.round() as usize;
    // The plan: (key, size ratio, mff, particles, coarse diameter, speed-up).
    let mut plan: Vec<(String, Option<f64>, f64, usize, f64, f64)> =
        vec![(MONO.into(), None, 0.0, mono_n, 2.0 * df, speedup_for(a.inertial_number, 2.0 * df))];
    file.skipped.retain(|s| !ratios.iter().any(|r| (r - s.size_ratio).abs() < 1e-9));
    for &sr in &ratios {
        let published = published_thresholds(sr)?;
        let mut mffs = a.mff.clone().unwrap_or_else(|| vec![20.0, 40.0, 60.0, 80.0]);
        match (&a.mff, published) {
            (None, Some(t)) => mffs.extend(t),
            (Some(list), Some(t)) => {
                // A threshold left out of this invocation is recorded as not run only if no earlier one ran it.
                for m in t.into_iter().filter(|m| !list.iter().any(|x| (x - m).abs() < 0.05)) {
                    if file.case(&binary_key(sr, m)).is_some() {
                        continue;
                    }
                    let (nc, nf) = counts(sr, m);
                    file.skipped.push(Skipped {
                        size_ratio: sr,
                        mff_pct: m,
                        reason: format!(
                            "left out for CPU time: {:.0} fines per coarse particle, {:.0} coarse and {:.0} fine \
                                particles",
                            nf / nc,
                            nc,
                            nf
                        ),
                    });
                }
            }
            _ => {}
        }
        mffs.sort_by(f64::total_cmp);
        mffs.dedup_by(|x, y| (*x - *y).abs() < 0.05);
        let dc = df / sr;
        for m in mffs {
            let (nc, nf) = counts(sr, m);
            let n = (nc + nf).round() as usize;
            if n > a.max_particles {
                // A case an earlier invocation ran (under a larger cap) stays as it is.
                if let Some(c) = file.case(&binary_key(sr, m)) {
                    print_case(c);
                    continue;
                }
                file.skipped.push(Skipped {
                    size_ratio: sr,
                    mff_pct: m,
                    reason: format!(
                        "{:.0} fines per coarse particle: {:.0} coarse and {:.0} fine particles (cap {})",
                        nf / nc,
                        nc,
                        nf,
                        a.max_particles
                    ),
                });
                continue;
            }
            plan.push((binary_key(sr, m), Some(sr), m, n, dc, speedup_for(a.inertial_number, dc)));
        }
    }
    println!("sgc-binary: {} cases planned, results in {}", plan.len(), path.display());
    for s in file.skipped.iter().filter(|s| ratios.iter().any(|r| (r - s.size_ratio).abs() < 1e-9)) {
        println!("  not run: sr {} MFF {:.1} %: {}", s.size_ratio, s.mff_pct, s.reason);
    }
    if a.plan {
        for p in &plan {
            println!("  {:<18} N {:>6}  d_c {:.2} mm  S {:.0}", p.0, p.3, p.4, p.5);
        }
        return Ok(());
    }
    print_header();
    let t_all = Instant::now();
    for (key, sr, m, n, dc, s) in plan {
        if let Some(c) = file.case(&key) {
            // `--rerun` reruns the size ratios' cases, never the shared monosized end point.
            if (!a.rerun || key == MONO) && c.particles.abs_diff(n) <= n / 50 + 2 && c.gyrations == a.gyrations {
                print_case(c);
                continue;
            }
        }
        let specimen = match sr {
            Some(sr) => {
                SpecimenSpec::Binary { particles: n, coarse_diameter_mm: dc, size_ratio: sr, fine_mass_percent: m }
            }
            // Monosized: all coarse (d = 2 d_f) or all fine (d_f).
            None => {
                SpecimenSpec::Binary { particles: n, coarse_diameter_mm: dc, size_ratio: 0.5, fine_mass_percent: m }
            }
        };
        let mut spec = base(&key, n, s, a.gyrations, a.threads, specimen, 7.0)?;
        if let Some(l) = a.overlap_limit {
            spec.material.overlap_limit = l;
            spec.validate()?;
        }
        match run_case(&key, sr, m, spec, a.contact_min_overlap) {
            Ok(c) => {
                print_case(&c);
                save_case(&path, &mut file, c)?;
            }
            // A refused run (e.g. an overlap beyond the limit) is recorded, and the study goes on.
            Err(e) => {
                println!("{key:<18} refused: {e:#}");
                file.skipped.push(Skipped {
                    size_ratio: sr.unwrap_or(f64::NAN),
                    mff_pct: m,
                    reason: format!("run refused (N {n}, overlap limit {}): {e:#}", a.overlap_limit.unwrap_or(0.5)),
                });
                write_study(&path, &file)?;
            }
        }
    }
    write_study(&path, &file)?;
    println!(
        "\nthis invocation: {:.1} s wall; all cases in the file: {:.1} s",
        t_all.elapsed().as_secs_f64(),
        file.total_wall_time_s
    );
    for &sr in &ratios {
        summarise_ratio(&file, sr, a.contact_min_overlap)?;
    }
    Ok(())
}

/// `sgc-binary --remeasure-vtk`: the alternative CN_c criteria of one stored case from its kept snapshot.
pub(super) fn remeasure(
    path: &Path,
    file: &mut StudyFile,
    vtk: &Path,
    ratios: &[f64],
    mff: &[f64],
    extra_overlap: Option<f64>,
) -> Result<()> {
    let (&[sr], &[m]) = (ratios, mff) else { bail!("--remeasure-vtk needs one --ratios and one --mff value") };
    let key = binary_key(sr, m);
    let st = read_snapshot(vtk)?;
    let c = file.cases.iter_mut().find(|c| c.key == key).with_context(|| format!("no case {key} in the file"))?;
    if st.pos.len() != c.particles {
        bail!("{}: {} particles, the case {key} has {}", vtk.display(), st.pos.len(), c.particles);
    }
    let zone = CentralZone::dissertation([0.0, 0.0], 0.5e-3 * c.mould_diameter_mm, 0.0, 1e-3 * c.height_mm)?;
    let pairs = contacts_by_overlap(&st.pos, &st.radii, 0.0)?;
    let cn = coarse_coordination(&st.pos, &st.is_coarse, &pairs, &zone)?.cn_c;
    if c.cn_c.is_some_and(|v| (v - cn).abs() > 1e-9) {
        bail!("{}: CN_c {cn} from the snapshot, {:?} in the case {key}: not its final state", vtk.display(), c.cn_c);
    }
    let mut xs = CN_OVERLAP_FRACTIONS.to_vec();
    xs.extend(extra_overlap.filter(|x| !xs.iter().any(|y| (y - x).abs() < 1e-12)));
    let (o, f) = cn_c_criteria(&st.pos, &st.radii, &st.is_coarse, &zone, 5e7, &xs, &CN_FORCE_FRACTIONS)?;
    println!("{key}: CN_c {cn:.3}; by overlap {o:?}; by force {f:?}");
    (c.cn_c_min_overlap, c.cn_c_min_force) = (o, f);
    record_command(file, format!("cargo xtask sgc-binary {}", std::env::args().skip(2).collect::<Vec<_>>().join(" ")));
    write_study(path, file)
}

/// Derived figures of one size ratio (printed by the study; computed the same way by the tables).
#[derive(Debug, Clone)]
pub struct RatioSummary {
    /// (MFF %, zone solid fraction, CN_c) over the run cases, monosized ends included, by MFF.
    pub curve: Vec<(f64, f64, Option<f64>)>,
    /// MFF of the largest zone solid fraction, and that fraction.
    pub peak: (f64, f64),
    /// Cases at the published CDT, DFT(k=1), DFT(k=2) fractions (`None` where not run).
    pub at: [Option<CaseResult>; 3],
}

/// Collects a size ratio's cases from a binary study file.
pub fn ratio_summary(file: &StudyFile, sr: f64) -> Result<RatioSummary> {
    let mut curve: Vec<(f64, f64, Option<f64>)> = Vec::new();
    let mono = file.case(MONO);
    if let Some(c) = mono {
        curve.push((0.0, c.zone_solid_fraction, c.cn_c));
    }
    for c in file.cases.iter().filter(|c| c.size_ratio.is_some_and(|s| (s - sr).abs() < 1e-9)) {
        curve.push((c.mff_pct, c.zone_solid_fraction, c.cn_c));
    }
    if let Some(c) = mono {
        curve.push((100.0, c.zone_solid_fraction, None));
    }
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    let peak = curve.iter().map(|c| (c.0, c.1)).max_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((f64::NAN, f64::NAN));
    let at = match published_thresholds(sr)? {
        Some(t) => t.map(|m| file.case(&binary_key(sr, m)).cloned()),
        None => [None, None, None],
    };
    Ok(RatioSummary { curve, peak, at })
}

pub(super) fn summarise_ratio(file: &StudyFile, sr: f64, min_overlap: Option<f64>) -> Result<()> {
    let s = ratio_summary(file, sr)?;
    let cn_pub = published_cn_cdt()?.into_iter().find(|p| (p.0 - sr).abs() < 0.01).map(|p| p.1);
    println!("\nsize ratio {sr}: density peak at MFF {:.1} % (phi {:.4})", s.peak.0, s.peak.1);
    for (c, m) in s.curve.iter().map(|c| (c, c.0)) {
        println!("  MFF {m:>5.1}  phi {:.4}  CN_c {}", c.1, c.2.map_or("-".into(), |v| format!("{v:.2}")));
    }
    let names = ["CDT", "DFT(k=1)", "DFT(k=2)"];
    for (i, c) in s.at.iter().enumerate() {
        match c {
            Some(c) => println!(
                "  at {}: MFF {:.1}, CN_c {}, phi {:.4} (peak - phi = {:.4}), P_c {}, P_f {}{}",
                names[i],
                c.mff_pct,
                c.cn_c.map_or("-".into(), |v| format!("{v:.2}")),
                c.zone_solid_fraction,
                s.peak.1 - c.zone_solid_fraction,
                StudyFile::probability(c, true, 0.02).map_or("-".into(), |v| format!("{:.0} %", 100.0 * v)),
                StudyFile::probability(c, false, 0.02).map_or("-".into(), |v| format!("{:.0} %", 100.0 * v)),
                if i == 0 {
                    format!(" (published CN_c {})", cn_pub.map_or("-".into(), |v| format!("{v:.2}")))
                } else {
                    String::new()
                }
            ),
            None => println!("  at {}: not run", names[i]),
        }
        if let (Some(c), Some(x)) = (c, min_overlap) {
            println!(
                "    CN_c counting overlaps > {:.1} % of the smaller radius: {}",
                100.0 * x,
                c.cn_c_at_overlap(x).map_or("- (not stored for this case)".into(), |v| format!("{v:.2}"))
            );
        }
    }
    Ok(())
}

/// Section 3.3.2's CN_c at the CDT per size ratio (published; read from fixtures).
pub fn published_cn_cdt() -> Result<Vec<(f64, f64)>> {
    let rows = crate::fixtures::read_published_csv("section_3_3_2_cn_at_cdt.csv")?;
    rows.iter().map(|r| Ok((r["size_ratio"].parse::<f64>()?, r["cn_c_at_cdt"].parse::<f64>()?))).collect()
}
