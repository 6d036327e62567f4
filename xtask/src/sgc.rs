//! The compactor studies: `cargo xtask sgc-binary` (section 3.3, Figures 3.9 and 3.10, Table 3.3),
//! `cargo xtask sgc-multisize` (section 3.5, Figure 3.13) and `cargo xtask sgc-cn-probe` (what moves CN_c at
//! the CDT: one case over seeds with one variable changed, every state measured under several contact
//! criteria, results in `fixtures/studies/sgc-cn-probe.json`). (`cargo xtask convergence sgc` lives in
//! `convergence_sgc.rs`.)
//!
//! **CN_c criteria.** The compared CN_c is the dissertation's stated one (Eq 3.12, a contact = overlap > 0).
//! Every case also stores CN_c counting only overlaps above 0.5-5 % of the smaller radius and only contacts
//! whose elastic normal force `2 E R* delta` (the linear law at rest) exceeds 0.1-1 times the mean
//! ([`cn_c_criteria`]); `--contact-min-overlap` prints one of them beside the default. They are options for
//! reading the gap to section 3.3.2 (docs/REPRODUCTION.md, "What moves CN_c at the CDT"), never the default.
//!
//! **Scale.** The dissertation ran 12,000-50,000 spheres in a 150 mm mould for 25 gyrations; this
//! 2-core host runs hundreds to a few thousand spheres for a few gyrations. The studies therefore
//! fix the *fine* diameter (1 mm) and scale the coarse one (`d_c = d_f / sr`), so that the time step
//! (set by the fines) is the same for every size ratio; choose the speed-up `S` per size ratio so that
//! the coarse particles' inertial number `I = theta omega S d_c sqrt(rho / P)` is the same
//! (3e-3 by default; `cargo xtask convergence sgc` moved h(N) by < 0.01 mm up to I = 3.4e-3); and
//! size each mixed case by the specimen's geometry, refusing (recording as "not run",
//! with the count it would need) a case beyond the particle cap. Every specimen has the same shape in
//! coarse diameters (7 wide, 6 high by default), so wall effects are alike across cases. The
//! monosized end points (0 % and 100 % fines) are one run, shared by every size ratio: with a linear
//! contact law, `k_n ~ E d`, gravity negligible beside 600 kPa and `I` held fixed, a monosized
//! packing is scale-free.
//!
//! **Results file.** `sgc-binary` writes `fixtures/studies/sgc-binary.json` (provenance: command,
//! seed, counts, speed-ups, wall times) after every case and resumes from it; `cargo xtask
//! reproduce-tables` reads that file (tables 3.3 and 3.3.2-cn in `tables/sgc.rs`) and never runs
//! the DEM. Contact probabilities are recomputed from the final VTK snapshot at several RDF bin
//! widths (the dissertation does not state its bin), to show how the definition moves them.

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use sgc_sim::measure::{coarse_coordination, contact_probability, contacts_by_overlap, solid_fraction, CentralZone};
use sgc_sim::spec::SpecimenSpec;
use sgc_sim::{SgcReport, SgcSpec, Silent};
use std::path::{Path, PathBuf};
use std::time::Instant;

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

/// The DEM parameters of Table 3.1 not set per case: rho 2600 kg/m3, 600 kPa, 1.16 deg.
const RHO_KG_M3: f64 = 2600.0;
const PRESSURE_PA: f64 = 600e3;
const THETA_RAD: f64 = 1.16 * std::f64::consts::PI / 180.0;
const OMEGA_RAD_S: f64 = std::f64::consts::PI;
/// Seed of every study case.
pub(crate) const SEED: u64 = 31;
/// RDF bin half-widths (relative to the contact distance) at which the contact probabilities are
/// recomputed from the final state; 0.02 is the one the tables use.
const BIN_WIDTHS: [f64; 4] = [0.0, 0.01, 0.02, 0.05];

pub(crate) fn base(
    name: &str,
    particles: usize,
    speedup: f64,
    gyrations: u32,
    threads: usize,
    specimen: SpecimenSpec,
    min_mould_diameters: f64,
) -> Result<SgcSpec> {
    let text = format!(
        "name = \"{name}\"\nseed = {SEED}\nthreads = {threads}\n[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \
            \"binary\"\nparticles = {particles}\ncoarse_diameter_mm = 2.0\nsize_ratio = 0.5\nfine_mass_percent = \
                0.0\n[gyration]\nspeedup = {speedup}\ngyrations = {gyrations}\n"
    );
    let mut s = SgcSpec::parse(&text, name)?;
    s.specimen = specimen;
    // Mould diameter from the solid volume: a specimen about as high as wide at 60 % solids,
    // and at least `min_mould_diameters` largest diameters (7 for the binary study).
    let set = sgc_sim::specimen::particles(&s.specimen)?;
    let d = (4.0 * set.solid_volume_m3() / (0.6 * std::f64::consts::PI)).cbrt() * 1e3;
    let dmax = set.radii_m.iter().cloned().fold(0.0, f64::max) * 2e3;
    s.mould.diameter_mm = d.max(min_mould_diameters * dmax);
    s.validate()?;
    Ok(s)
}

/// Coarse and fine particle counts of a binary specimen 7 coarse diameters wide and `height_diameters`
/// high at 62 % solids, with at least `min_coarse` coarse particles (made higher if needed).
pub fn specimen_counts(height_diameters: f64, min_coarse: usize, sr: f64, mff_pct: f64) -> (f64, f64) {
    specimen_counts_wide(7.0, height_diameters, min_coarse, sr, mff_pct)
}

/// [`specimen_counts`] for a mould `width_diameters` coarse diameters wide.
pub fn specimen_counts_wide(
    width_diameters: f64,
    height_diameters: f64,
    min_coarse: usize,
    sr: f64,
    mff_pct: f64,
) -> (f64, f64) {
    // Solid volume in coarse-particle volumes: 0.62 (pi/4) w^2 h / (pi/6).
    let (f, vol_c) = (mff_pct / 100.0, 0.62 * 1.5 * width_diameters * width_diameters * height_diameters);
    let nc = ((1.0 - f) * vol_c).max(min_coarse as f64);
    let nf = if f < 1.0 { nc * f / (1.0 - f) / sr.powi(3) } else { 0.0 };
    (nc, nf)
}

/// The speed-up giving inertial number `i` to particles of diameter `d_mm` (notes-sgc 3.1:
/// `I = theta omega S d sqrt(rho / P)`), kept within 10..400.
fn speedup_for(i: f64, d_mm: f64) -> f64 {
    let s = i / (THETA_RAD * OMEGA_RAD_S * d_mm * 1e-3 * (RHO_KG_M3 / PRESSURE_PA).sqrt());
    s.clamp(10.0, 400.0).round()
}

/// One case of a study, as stored in `fixtures/studies/*.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    /// Unique key (size ratio, fine fraction, counts).
    pub key: String,
    /// Size ratio; `None` for the monosized end points and the multi-size blends.
    pub size_ratio: Option<f64>,
    /// Fine fraction asked for, % (binary: fine mass fraction; multi-size: share of the fine stockpile).
    pub mff_target_pct: f64,
    /// Realised fine mass fraction, % (multi-size: mass below the coarse threshold among the simulated sizes).
    pub mff_pct: f64,
    /// Particles simulated.
    pub particles: usize,
    /// Coarse particles simulated.
    pub coarse_particles: usize,
    /// Largest diameter, mm.
    pub coarse_diameter_mm: f64,
    /// Mould diameter, mm.
    pub mould_diameter_mm: f64,
    /// Seed.
    pub seed: u64,
    /// Speed-up of the gyration.
    pub speedup: f64,
    /// Gyrations.
    pub gyrations: u32,
    /// Inertial number of the imposed gyration for the largest particles (first gyration).
    pub inertial_number: f64,
    /// Final plate height, mm.
    pub height_mm: f64,
    /// Solid fraction in the zone r < 3R/4, H/4..3H/4 (section 3.3.2).
    pub zone_solid_fraction: f64,
    /// Solid fraction of the whole specimen.
    pub specimen_solid_fraction: f64,
    /// CN_c (Eq 3.12) in the zone; `None` without coarse particles there.
    pub cn_c: Option<f64>,
    /// Coarse particles with centre in the zone.
    pub coarse_in_zone: usize,
    /// Zone coarse particles with k = 0, 1, 2, ... coarse contacts (overlap > 0).
    pub coarse_contact_histogram: Vec<usize>,
    /// `(bin half-width, P_c)`: fraction of zone coarse particles with a coarse particle within
    /// `(r_i + r_j)(1 + w)` (section 3.3.3 as we read it).
    pub p_coarse: Vec<(f64, Option<f64>)>,
    /// The same for the fine particles.
    pub p_fine: Vec<(f64, Option<f64>)>,
    /// Wall time of the run, s.
    pub wall_time_s: f64,
    /// Time steps, all phases.
    pub steps: u64,
    /// Overlap limit of the run (fraction of the smaller radius).
    #[serde(default = "default_overlap_limit")]
    pub overlap_limit: f64,
    /// `(x, CN_c)` counting a coarse-coarse contact only when its overlap exceeds `x` times the smaller radius
    /// (from the final snapshot); empty for cases run before this was stored.
    #[serde(default)]
    pub cn_c_min_overlap: Vec<(f64, Option<f64>)>,
    /// `(f, CN_c)` counting a coarse-coarse contact only when its elastic normal force `2 E R* delta` exceeds
    /// `f` times the mean over all particle-particle contacts (from the final snapshot).
    #[serde(default)]
    pub cn_c_min_force: Vec<(f64, Option<f64>)>,
}

impl CaseResult {
    /// CN_c with the overlap criterion `x` (fraction of the smaller radius), if stored.
    pub fn cn_c_at_overlap(&self, x: f64) -> Option<f64> {
        self.cn_c_min_overlap.iter().find(|p| (p.0 - x).abs() < 1e-12).and_then(|p| p.1)
    }
    /// CN_c with the force criterion `f` (fraction of the mean normal force), if stored.
    pub fn cn_c_at_force(&self, f: f64) -> Option<f64> {
        self.cn_c_min_force.iter().find(|p| (p.0 - f).abs() < 1e-12).and_then(|p| p.1)
    }
}

/// `(threshold, CN_c)` per threshold of a contact criterion; `None` without coarse particles in the zone.
pub type CriterionCn = Vec<(f64, Option<f64>)>;

/// One contact of a snapshot: `(i, j, overlap / smaller radius, elastic normal force N)`.
type SnapshotContact = (usize, usize, f64, f64);

/// CN_c of the zone's coarse particles under the overlap criteria `xs` (overlap > x min(r_i, r_j)) and the
/// force criteria `fs` (elastic normal force `2 E R* delta` > f times the mean over all contacts), from
/// positions and radii alone (the linear law's force at rest; the damping term is left out).
pub fn cn_c_criteria(
    pos: &[[f64; 3]],
    radii: &[f64],
    is_coarse: &[bool],
    zone: &CentralZone,
    youngs_modulus_pa: f64,
    xs: &[f64],
    fs: &[f64],
) -> Result<(CriterionCn, CriterionCn)> {
    let pairs = contacts_by_overlap(pos, radii, 0.0)?;
    // (i, j, overlap / smaller radius, elastic normal force)
    let c: Vec<SnapshotContact> = pairs
        .iter()
        .map(|&(i, j)| {
            let d =
                ((pos[i][0] - pos[j][0]).powi(2) + (pos[i][1] - pos[j][1]).powi(2) + (pos[i][2] - pos[j][2]).powi(2))
                    .sqrt();
            let delta = radii[i] + radii[j] - d;
            let rstar = radii[i] * radii[j] / (radii[i] + radii[j]);
            (i, j, delta / radii[i].min(radii[j]), 2.0 * youngs_modulus_pa * rstar * delta)
        })
        .collect();
    let mean_f = c.iter().map(|x| x.3).sum::<f64>() / c.len().max(1) as f64;
    let zone_coarse: Vec<usize> = (0..pos.len()).filter(|&i| is_coarse[i] && zone.contains(pos[i])).collect();
    let cn = |keep: &dyn Fn(&SnapshotContact) -> bool| -> Option<f64> {
        if zone_coarse.is_empty() {
            return None;
        }
        let mut k = vec![0usize; pos.len()];
        for x in c.iter().filter(|x| is_coarse[x.0] && is_coarse[x.1] && keep(x)) {
            k[x.0] += 1;
            k[x.1] += 1;
        }
        Some(zone_coarse.iter().map(|&i| k[i]).sum::<usize>() as f64 / zone_coarse.len() as f64)
    };
    Ok((
        xs.iter().map(|&x| (x, cn(&|p| p.2 > x))).collect(),
        fs.iter().map(|&f| (f, cn(&|p| p.3 > f * mean_f))).collect(),
    ))
}

fn default_overlap_limit() -> f64 {
    0.5
}

/// A case left out, and why.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Skipped {
    /// Size ratio.
    pub size_ratio: f64,
    /// Fine mass fraction, %.
    pub mff_pct: f64,
    /// Why.
    pub reason: String,
}

/// A study's results file.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct StudyFile {
    /// `sgc-binary` or `sgc-multisize`.
    pub study: String,
    /// The command line of the last invocation.
    pub command: String,
    /// Every invocation that added cases, in order.
    #[serde(default)]
    pub commands: Vec<String>,
    /// Scale and method notes.
    pub notes: String,
    /// Cases run.
    pub cases: Vec<CaseResult>,
    /// Cases not run.
    pub skipped: Vec<Skipped>,
    /// Sum of the cases' wall times, s.
    pub total_wall_time_s: f64,
}

impl StudyFile {
    /// The case with this key.
    pub fn case(&self, key: &str) -> Option<&CaseResult> {
        self.cases.iter().find(|c| c.key == key)
    }
    /// P_c (`coarse`) or P_f at bin half-width `w`.
    pub fn probability(c: &CaseResult, coarse: bool, w: f64) -> Option<f64> {
        let v = if coarse { &c.p_coarse } else { &c.p_fine };
        v.iter().find(|p| (p.0 - w).abs() < 1e-12).and_then(|p| p.1)
    }
}

/// Reads a study file.
pub fn read_study(path: &Path) -> Result<StudyFile> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

fn write_study(path: &Path, f: &StudyFile) -> Result<()> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(path, serde_json::to_string_pretty(f)? + "\n").with_context(|| format!("writing {}", path.display()))
}

/// Final state of a run: the spheres of its last snapshot.
struct FinalState {
    pos: Vec<[f64; 3]>,
    radii: Vec<f64>,
    is_coarse: Vec<bool>,
}

/// Reads a compactor snapshot as `aggpack sgc run` writes it (`<name>_<gyration>.vtu`: binary VTK XML vertices
/// with `radius_m` and `coarse`).
fn read_snapshot(path: &Path) -> Result<FinalState> {
    let piece = vtk_xml::read(path)?;
    let array = |name: &str| {
        piece.array("PointData", name).with_context(|| format!("{}: no point array {name}", path.display()))
    };
    let radii = array("radius_m")?.f64s().with_context(|| format!("{}: radius_m is not a float", path.display()))?;
    let coarse = array("coarse")?.i64s().with_context(|| format!("{}: coarse is not an integer", path.display()))?;
    let pos = piece.points;
    if pos.is_empty() || radii.len() != pos.len() || coarse.len() != pos.len() {
        bail!(
            "{}: incomplete snapshot ({} points, {} radii, {} coarse flags)",
            path.display(),
            pos.len(),
            radii.len(),
            coarse.len()
        );
    }
    Ok(FinalState { pos, radii, is_coarse: coarse.iter().map(|&c| c == 1).collect() })
}

/// Keeps the spheres of the run's last snapshot.
#[derive(Default)]
struct LastSnapshot(Option<FinalState>);

impl sgc_sim::Observer for LastSnapshot {
    fn snapshot(&mut self, f: &sgc_sim::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        self.0 = Some(FinalState { pos: f.centres.to_vec(), radii: f.radii.to_vec(), is_coarse: f.coarse.to_vec() });
        Ok(())
    }
}

/// Runs one case and measures it (the report's CN_c, plus probabilities at several bin widths and the
/// coarse contact histogram from the final snapshot).
fn run_case(
    key: &str,
    size_ratio: Option<f64>,
    mff_target_pct: f64,
    mut spec: SgcSpec,
    extra_overlap: Option<f64>,
) -> Result<CaseResult> {
    spec.output.vtk_every = spec.gyration.gyrations;
    let mut last = LastSnapshot::default();
    let r: SgcReport = sgc_sim::run(&spec, &mut last)?;
    let st = last.0.context("the run handed over no final snapshot")?;
    let h = r.gyrations.last().map_or(f64::NAN, |g| g.height_mm) * 1e-3;
    let zone = CentralZone::dissertation([0.0, 0.0], 0.5e-3 * r.mould_diameter_mm, 0.0, h)?;
    let pairs = contacts_by_overlap(&st.pos, &st.radii, 0.0)?;
    let mut k = vec![0usize; st.pos.len()];
    for &(i, j) in &pairs {
        if st.is_coarse[i] && st.is_coarse[j] {
            k[i] += 1;
            k[j] += 1;
        }
    }
    let mut hist = Vec::new();
    for i in (0..st.pos.len()).filter(|&i| st.is_coarse[i] && zone.contains(st.pos[i])) {
        if hist.len() <= k[i] {
            hist.resize(k[i] + 1, 0);
        }
        hist[k[i]] += 1;
    }
    let cn_check = coarse_coordination(&st.pos, &st.is_coarse, &pairs, &zone).ok().map(|c| c.cn_c);
    let prob = |coarse: bool| -> Vec<(f64, Option<f64>)> {
        BIN_WIDTHS
            .iter()
            .map(|&w| {
                (
                    w,
                    contact_probability(&st.pos, &st.radii, &st.is_coarse, &zone, coarse, w)
                        .ok()
                        .map(|p| p.probability),
                )
            })
            .collect()
    };
    let (p_coarse, p_fine) = (prob(true), prob(false));
    let mut xs = CN_OVERLAP_FRACTIONS.to_vec();
    if let Some(x) = extra_overlap.filter(|x| !xs.iter().any(|y| (y - x).abs() < 1e-12)) {
        xs.push(x);
    }
    let (cn_c_min_overlap, cn_c_min_force) = cn_c_criteria(
        &st.pos,
        &st.radii,
        &st.is_coarse,
        &zone,
        spec.material.youngs_modulus_pa,
        &xs,
        &CN_FORCE_FRACTIONS,
    )?;
    if let (Some(a), Some(b)) = (r.measures.cn_c, cn_check) {
        if (a - b).abs() > 0.05 {
            eprintln!(
                "  note: CN_c from the snapshot {b:.3} differs from the report's {a:.3} (snapshot taken at the \
                last gyration's end)"
            );
        }
    }
    Ok(CaseResult {
        key: key.into(),
        size_ratio,
        mff_target_pct,
        mff_pct: r.fine_mass_percent,
        particles: r.particles,
        coarse_particles: r.coarse_particles,
        coarse_diameter_mm: 2e3 * st.radii.iter().cloned().fold(0.0, f64::max),
        mould_diameter_mm: r.mould_diameter_mm,
        seed: r.seed,
        speedup: r.speedup,
        gyrations: spec.gyration.gyrations,
        inertial_number: r.gyrations.first().map_or(f64::NAN, |g| g.inertial_number_gyration),
        height_mm: h * 1e3,
        zone_solid_fraction: r.measures.zone_solid_fraction,
        specimen_solid_fraction: r.measures.specimen_solid_fraction,
        cn_c: r.measures.cn_c,
        coarse_in_zone: r.measures.coarse_in_zone,
        coarse_contact_histogram: hist,
        p_coarse,
        p_fine,
        wall_time_s: r.wall_time_s,
        steps: r.steps,
        overlap_limit: spec.material.overlap_limit,
        cn_c_min_overlap,
        cn_c_min_force,
    })
}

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

fn record_command(file: &mut StudyFile, cmd: String) {
    if file.commands.is_empty() && !file.command.is_empty() {
        file.commands.push(file.command.clone());
    }
    file.commands.push(cmd.clone());
    file.command = cmd;
}

fn save_case(path: &Path, file: &mut StudyFile, c: CaseResult) -> Result<()> {
    file.cases.retain(|x| x.key != c.key);
    file.cases.push(c);
    file.total_wall_time_s = file.cases.iter().map(|c| c.wall_time_s).sum();
    write_study(path, file)
}

fn print_case(c: &CaseResult) {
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

fn print_header() {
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
fn remeasure(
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

fn summarise_ratio(file: &StudyFile, sr: f64, min_overlap: Option<f64>) -> Result<()> {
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

/// One force-PDF run, as stored in `fixtures/studies/sgc-force-pdf.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ForcePdfCase {
    /// `linear` (Table 3.1) or `burgers` (Table 5.4).
    pub contact: String,
    /// Spheres.
    pub particles: usize,
    /// Diameter, mm.
    pub diameter_mm: f64,
    /// Gyrations.
    pub gyrations: u32,
    /// Speed-up.
    pub speedup: f64,
    /// Seed.
    pub seed: u64,
    /// Contacts in the PDF (particle-particle).
    pub contacts: usize,
    /// Eq 5.15 fit: P1..P4.
    pub p: [f64; 4],
    /// R^2 of the fit on the densities.
    pub r_squared: f64,
    /// Histogram bin centres and densities of F_norm (Eq 5.14).
    pub histogram: Vec<(f64, f64)>,
    /// Zone solid fraction after the last gyration.
    pub zone_solid_fraction: f64,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// The results file of `sgc-force-pdf`.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct ForcePdfFile {
    /// The command line.
    pub command: String,
    /// Notes.
    pub notes: String,
    /// Runs.
    pub cases: Vec<ForcePdfCase>,
}

/// Options of `cargo xtask sgc-cn-probe`: what moves CN_c at the CDT (one binary case, several seeds, one
/// variable changed against the study's defaults; the state is measured after loading and after chosen
/// gyrations, under several contact criteria and zone heights).
#[derive(clap::Args, Debug)]
pub struct ProbeArgs {
    /// Label of this variant (rows are grouped by it).
    #[arg(long)]
    label: String,
    /// Size ratio.
    #[arg(long, default_value_t = 0.66)]
    ratio: f64,
    /// Fine mass fraction, % (default: the ratio's published CDT fraction, Table 3.2).
    #[arg(long)]
    mff: Option<f64>,
    /// Seeds (one run each).
    #[arg(long, value_delimiter = ',', default_value = "31,32,33")]
    seeds: Vec<u64>,
    /// Mould width in coarse diameters (the study: 7).
    #[arg(long, default_value_t = 7.0)]
    width_diameters: f64,
    /// Specimen height in coarse diameters at 62 % solids (the study: 5).
    #[arg(long, default_value_t = 5.0)]
    height_diameters: f64,
    /// Gyrations after which the state is measured (the loaded state, gyration 0, always is).
    #[arg(long, value_delimiter = ',', default_value = "1,5")]
    at_gyrations: Vec<u32>,
    /// Particle friction angle, degrees (Table 3.1: 35, mu = tan 35 = 0.70).
    #[arg(long, default_value_t = 35.0)]
    friction_deg: f64,
    /// Wall (mould and plates) friction angle, degrees (default: the particles').
    #[arg(long)]
    wall_friction_deg: Option<f64>,
    /// Tangential to normal stiffness ratio k_t / k_n (YADE's FrictMat Poisson ratio; Table 3.1: 0.30).
    #[arg(long, default_value_t = 0.3)]
    kt_ratio: f64,
    /// Young's modulus, Pa (Table 3.1: 5e7).
    #[arg(long, default_value_t = 5e7)]
    youngs_modulus_pa: f64,
    /// Ram pressure, kPa (600; a small value gives the deposited state, seated at that pressure).
    #[arg(long, default_value_t = 600.0)]
    pressure_kpa: f64,
    /// Restitution of the contact dashpot (spec default 0.5).
    #[arg(long)]
    restitution: Option<f64>,
    /// Coarse inertial number of the gyration (sets S, as in the study).
    #[arg(long, default_value_t = 3e-3)]
    inertial_number: f64,
    /// Speed-up of the gyration, overriding the one from `--inertial-number` (which is capped at 400).
    #[arg(long)]
    speedup: Option<f64>,
    /// Cundall non-viscous damping (YADE's NewtonIntegrator `damping`, 0.2 in its examples; the spec's 0).
    #[arg(long)]
    cundall_damping: Option<f64>,
    /// Overlap limit (fraction of the smaller radius).
    #[arg(long, default_value_t = 0.9)]
    overlap_limit: f64,
    /// Longest loading allowed, s (spec default 2; stiff particles seat slowly, their servo speed being capped
    /// by the force step of one new contact).
    #[arg(long)]
    max_load_s: Option<f64>,
    /// Results file (default fixtures/studies/sgc-cn-probe.json; rows are appended).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the grouped summary of the results file and exit.
    #[arg(long)]
    summary: bool,
    /// After the last state, also measure the unloaded specimen: the ram lifted at 20 mm/s until it leaves the
    /// specimen, the mould stopped, then `UNLOAD_RELAX_S` of rest under gravity (rows labelled `<label>/unloaded`).
    #[arg(long)]
    unload: bool,
}

/// Rest under gravity after the ram is lifted (`--unload`), s.
pub const UNLOAD_RELAX_S: f64 = 0.05;

/// Overlap thresholds (fraction of the smaller radius) of the alternative contact criteria.
pub const PROBE_OVERLAP_FRACTIONS: [f64; 5] = [0.005, 0.01, 0.02, 0.03, 0.05];
/// Normal-force thresholds (fraction of the mean particle-particle normal force).
pub const PROBE_FORCE_FRACTIONS: [f64; 4] = [0.1, 0.25, 0.5, 1.0];

/// One measured state of one probe run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProbeRow {
    /// Variant label.
    pub label: String,
    /// Command line.
    pub command: String,
    /// Size ratio.
    pub size_ratio: f64,
    /// Realised fine mass fraction, %.
    pub mff_pct: f64,
    /// Seed.
    pub seed: u64,
    /// Particles, coarse particles.
    pub particles: usize,
    /// Coarse particles.
    pub coarse_particles: usize,
    /// Mould width and specimen height asked for, coarse diameters.
    pub width_diameters: f64,
    /// Specimen height asked for, coarse diameters.
    pub height_diameters: f64,
    /// Friction angle, degrees.
    pub friction_deg: f64,
    /// k_t / k_n.
    pub kt_ratio: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Pressure, kPa.
    pub pressure_kpa: f64,
    /// Speed-up.
    pub speedup: f64,
    /// Gyrations done at this state (0: loaded).
    pub gyration: u32,
    /// Plate height, mm.
    pub height_mm: f64,
    /// Zone solid fraction (zone height from the plate height).
    pub zone_solid_fraction: f64,
    /// Coarse particles in the zone.
    pub coarse_in_zone: usize,
    /// CN_c, overlap > 0, zone from the current plate height (the study's definition).
    pub cn_c: f64,
    /// `(fraction, CN_c)` counting a contact only when overlap > fraction * smaller radius.
    pub cn_c_overlap: Vec<(f64, f64)>,
    /// `(fraction, CN_c)` counting a contact only when its normal force > fraction * mean normal force.
    pub cn_c_force: Vec<(f64, f64)>,
    /// CN_c with the zone height taken from the loaded height (gyration 0 plate height).
    pub cn_c_zone_loaded: f64,
    /// CN_c with the zone height taken from the top of the highest particle.
    pub cn_c_zone_top: f64,
    /// CN_c over every coarse particle of the specimen (no zone).
    pub cn_c_all: f64,
    /// `2 C / N` with only contacts whose both ends are in the zone.
    pub cn_c_both_in_zone: f64,
    /// Mean number of contacts of any kind of the zone's coarse particles (sphere-sphere).
    pub z_coarse_all: f64,
    /// Mean coarse-coarse overlap / smaller radius.
    pub mean_coarse_overlap_rel: f64,
    /// Share of the zone's coarse particles with fewer than 2 coarse contacts.
    pub coarse_below_2: f64,
    /// Fine solid-volume share (by centres) in the zone, the lower half and the upper half of the specimen.
    pub fine_share_zone_lower_upper: [f64; 3],
    /// Wall time of the run up to this state, s.
    pub wall_time_s: f64,
}

/// The results file of `sgc-cn-probe`.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct ProbeFile {
    /// Notes.
    pub notes: String,
    /// Rows, in run order.
    pub rows: Vec<ProbeRow>,
}

/// Measures of one dem-core state for the probe. Coarse: radius above 0.75 of the largest (binary specimens).
#[allow(clippy::too_many_arguments)]
fn probe_measure(
    contacts: &[dem_core::ContactForce],
    pos: &[[f64; 3]],
    radii: &[f64],
    mould_radius_m: f64,
    plate_h_m: f64,
    loaded_h_m: f64,
) -> Result<ProbeMeasures> {
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let is_coarse: Vec<bool> = radii.iter().map(|&r| r > 0.75 * r_max).collect();
    let zone = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, plate_h_m)?;
    let top = pos.iter().zip(radii).map(|(p, r)| p[2] + r).fold(0.0, f64::max);
    let zone_loaded = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, loaded_h_m)?;
    let zone_top = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, top)?;
    let cc: Vec<&dem_core::ContactForce> = contacts.iter().filter(|c| is_coarse[c.i] && is_coarse[c.j]).collect();
    let mean_f = contacts.iter().map(|c| c.normal_magnitude_n.max(0.0)).sum::<f64>() / contacts.len().max(1) as f64;
    // Mean coarse-coarse contacts per coarse particle of `zone`, counting the contacts that pass `keep`.
    let cn = |zone: &CentralZone, keep: &dyn Fn(&dem_core::ContactForce) -> bool| -> f64 {
        let mut k = vec![0usize; pos.len()];
        for c in cc.iter().filter(|c| keep(c)) {
            k[c.i] += 1;
            k[c.j] += 1;
        }
        let inz: Vec<usize> = (0..pos.len()).filter(|&i| is_coarse[i] && zone.contains(pos[i])).collect();
        inz.iter().map(|&i| k[i]).sum::<usize>() as f64 / inz.len().max(1) as f64
    };
    let rmin = |c: &dem_core::ContactForce| radii[c.i].min(radii[c.j]);
    let in_zone: Vec<usize> = (0..pos.len()).filter(|&i| is_coarse[i] && zone.contains(pos[i])).collect();
    let mut kc = vec![0usize; pos.len()];
    let mut kall = vec![0usize; pos.len()];
    for c in contacts {
        kall[c.i] += 1;
        kall[c.j] += 1;
        if is_coarse[c.i] && is_coarse[c.j] {
            kc[c.i] += 1;
            kc[c.j] += 1;
        }
    }
    let nz = in_zone.len().max(1) as f64;
    let both = cc.iter().filter(|c| zone.contains(pos[c.i]) && zone.contains(pos[c.j])).count();
    let all_coarse = is_coarse.iter().filter(|&&b| b).count().max(1) as f64;
    let vol = |i: usize| radii[i].powi(3);
    let share = |f: &dyn Fn(usize) -> bool| -> f64 {
        let (mut vf, mut vt) = (0.0, 0.0);
        for i in (0..pos.len()).filter(|&i| f(i)) {
            vt += vol(i);
            if !is_coarse[i] {
                vf += vol(i);
            }
        }
        vf / vt.max(f64::MIN_POSITIVE)
    };
    let half = 0.5 * plate_h_m;
    Ok(ProbeMeasures {
        zone_solid_fraction: solid_fraction(pos, radii, &zone)?.solid_fraction,
        coarse_in_zone: in_zone.len(),
        cn_c: cn(&zone, &|_| true),
        cn_c_overlap: PROBE_OVERLAP_FRACTIONS.iter().map(|&x| (x, cn(&zone, &|c| c.overlap_m > x * rmin(c)))).collect(),
        cn_c_force: PROBE_FORCE_FRACTIONS
            .iter()
            .map(|&x| (x, cn(&zone, &|c| c.normal_magnitude_n > x * mean_f)))
            .collect(),
        cn_c_zone_loaded: cn(&zone_loaded, &|_| true),
        cn_c_zone_top: cn(&zone_top, &|_| true),
        cn_c_all: 2.0 * cc.len() as f64 / all_coarse,
        cn_c_both_in_zone: 2.0 * both as f64 / nz,
        z_coarse_all: in_zone.iter().map(|&i| kall[i]).sum::<usize>() as f64 / nz,
        mean_coarse_overlap_rel: cc.iter().map(|c| c.overlap_m / rmin(c)).sum::<f64>() / cc.len().max(1) as f64,
        coarse_below_2: in_zone.iter().filter(|&&i| kc[i] < 2).count() as f64 / nz,
        fine_share_zone_lower_upper: [
            share(&|i| zone.contains(pos[i])),
            share(&|i| pos[i][2] < half),
            share(&|i| pos[i][2] >= half),
        ],
    })
}

/// What [`probe_measure`] returns.
struct ProbeMeasures {
    zone_solid_fraction: f64,
    coarse_in_zone: usize,
    cn_c: f64,
    cn_c_overlap: Vec<(f64, f64)>,
    cn_c_force: Vec<(f64, f64)>,
    cn_c_zone_loaded: f64,
    cn_c_zone_top: f64,
    cn_c_all: f64,
    cn_c_both_in_zone: f64,
    z_coarse_all: f64,
    mean_coarse_overlap_rel: f64,
    coarse_below_2: f64,
    fine_share_zone_lower_upper: [f64; 3],
}

/// The default results file of the probe.
pub fn probe_path() -> PathBuf {
    study_path("sgc-cn-probe")
}

/// `cargo xtask sgc-cn-probe`.
pub fn cn_probe(a: ProbeArgs) -> Result<()> {
    let path = a.out.clone().unwrap_or_else(probe_path);
    let mut file: ProbeFile = if path.exists() {
        serde_json::from_str(&std::fs::read_to_string(&path)?).with_context(|| format!("parsing {}", path.display()))?
    } else {
        ProbeFile::default()
    };
    if a.summary {
        print_probe_summary(&file);
        return Ok(());
    }
    file.notes = "sgc-cn-probe: one binary case per row and state (gyration 0 = seated under the ram), Table 3.1 \
                  material unless the row says otherwise; fine diameter 1 mm; CN_c variants per ProbeRow field docs \
                  (xtask/src/sgc.rs); one thread, release build, shared 2-core machine."
        .into();
    let command = format!("cargo xtask sgc-cn-probe {}", std::env::args().skip(2).collect::<Vec<_>>().join(" "));
    let sr = a.ratio;
    let mff = match a.mff {
        Some(m) => m,
        None => published_thresholds(sr)?.with_context(|| format!("Table 3.2 has no size ratio {sr}"))?[0],
    };
    let (nc, nf) = specimen_counts_wide(a.width_diameters, a.height_diameters, 30, sr, mff);
    let n = (nc + nf).round() as usize;
    let dc = a.fine_diameter_mm() / sr;
    let s = a.speedup.unwrap_or_else(|| speedup_for(a.inertial_number, dc));
    let last = a.at_gyrations.iter().copied().max().unwrap_or(0);
    println!("sgc-cn-probe {}: sr {sr}, MFF {mff} %, N {n}, S {s}, seeds {:?}", a.label, a.seeds);
    for &seed in &a.seeds {
        let key = format!("probe-{}-{seed}", a.label);
        let specimen =
            SpecimenSpec::Binary { particles: n, coarse_diameter_mm: dc, size_ratio: sr, fine_mass_percent: mff };
        let mut spec = base(&key, n, s, last.max(1), 1, specimen, a.width_diameters)?;
        spec.seed = seed;
        spec.material.overlap_limit = a.overlap_limit;
        spec.material.friction_angle_deg = a.friction_deg;
        spec.material.wall_friction_angle_deg = a.wall_friction_deg;
        spec.material.poisson_ratio = a.kt_ratio;
        spec.material.youngs_modulus_pa = a.youngs_modulus_pa;
        if let Some(e) = a.restitution {
            spec.material.restitution = e;
        }
        if let Some(d) = a.cundall_damping {
            spec.material.cundall_damping = d;
        }
        spec.loading.pressure_kpa = a.pressure_kpa;
        if let Some(t) = a.max_load_s {
            spec.loading.max_load_s = t;
        }
        if a.pressure_kpa < 100.0 {
            // A light ram seats slowly (its servo speed is capped by the force step per contact).
            spec.loading.max_load_s = spec.loading.max_load_s.max(20.0);
        }
        spec.validate()?;
        let t0 = Instant::now();
        let mut g = sgc_sim::compactor::Gyrator::<dem_core::law::LinearCoulomb>::prepare(&spec, &mut Silent)?;
        let loaded_h = g.height_m();
        let mould_r = 0.5e-3 * spec.mould.diameter_mm;
        let radii = g.scene().spheres().radius.clone();
        let (vf, vt) = radii.iter().fold((0.0, 0.0), |(f, t), &r| {
            let v = r.powi(3);
            (if r < 0.75 * dc * 0.5e-3 { f + v } else { f }, t + v)
        });
        let mut stages: Vec<(u32, bool)> = a.at_gyrations.iter().map(|&n| (n, false)).collect();
        stages.push((0, false));
        stages.sort_unstable();
        stages.dedup();
        if a.unload {
            stages.push((last, true));
        }
        for (st, unloaded) in stages {
            while g.gyrations_done() < st {
                g.step()?;
            }
            if unloaded {
                unload(g.scene_mut())?;
            }
            let m = probe_measure(
                &g.scene().contact_forces(),
                &g.scene().spheres().pos,
                &radii,
                mould_r,
                g.height_m(),
                loaded_h,
            )?;
            let row = ProbeRow {
                label: if unloaded { format!("{}/unloaded", a.label) } else { a.label.clone() },
                command: command.clone(),
                size_ratio: sr,
                mff_pct: 100.0 * vf / vt,
                seed,
                particles: n,
                coarse_particles: radii.iter().filter(|&&r| r >= 0.75 * dc * 0.5e-3).count(),
                width_diameters: a.width_diameters,
                height_diameters: a.height_diameters,
                friction_deg: a.friction_deg,
                kt_ratio: a.kt_ratio,
                youngs_modulus_pa: a.youngs_modulus_pa,
                pressure_kpa: a.pressure_kpa,
                speedup: s,
                gyration: st,
                height_mm: g.height_m() * 1e3,
                zone_solid_fraction: m.zone_solid_fraction,
                coarse_in_zone: m.coarse_in_zone,
                cn_c: m.cn_c,
                cn_c_overlap: m.cn_c_overlap,
                cn_c_force: m.cn_c_force,
                cn_c_zone_loaded: m.cn_c_zone_loaded,
                cn_c_zone_top: m.cn_c_zone_top,
                cn_c_all: m.cn_c_all,
                cn_c_both_in_zone: m.cn_c_both_in_zone,
                z_coarse_all: m.z_coarse_all,
                mean_coarse_overlap_rel: m.mean_coarse_overlap_rel,
                coarse_below_2: m.coarse_below_2,
                fine_share_zone_lower_upper: m.fine_share_zone_lower_upper,
                wall_time_s: t0.elapsed().as_secs_f64(),
            };
            println!(
                "  seed {seed} N {n} gyr {st:>2}: h {:.2} mm phi {:.3} CN_c {:.2} (ov>1% {:.2}, >2% {:.2}, F>0.5 mean \
                    {:.2}, all coarse {:.2}) Z {:.2} Nc_z {} fine share zone/low/up {:.3}/{:.3}/{:.3} {:.1} s",
                row.height_mm,
                row.zone_solid_fraction,
                row.cn_c,
                row.cn_c_overlap[1].1,
                row.cn_c_overlap[2].1,
                row.cn_c_force[2].1,
                row.cn_c_all,
                row.z_coarse_all,
                row.coarse_in_zone,
                row.fine_share_zone_lower_upper[0],
                row.fine_share_zone_lower_upper[1],
                row.fine_share_zone_lower_upper[2],
                row.wall_time_s
            );
            file.rows.push(row);
        }
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d)?;
        }
        std::fs::write(&path, serde_json::to_string_pretty(&file)? + "\n")
            .with_context(|| format!("writing {}", path.display()))?;
    }
    print_probe_summary(&file);
    Ok(())
}

/// Lifts the top plate (the plane facing down) at 20 mm/s until no particle touches it, stops every wall, and lets
/// the specimen rest [`UNLOAD_RELAX_S`] under gravity.
fn unload<L: dem_core::ContactLaw>(scene: &mut dem_core::Scene<L>) -> Result<()> {
    use dem_core::{WallMotion, WallShape};
    let top = scene
        .walls()
        .iter()
        .position(|w| matches!(w.shape, WallShape::Plane { normal, .. } if normal[2] < -0.5))
        .context("no top plate")?;
    for i in 0..scene.walls().len() {
        if let Some(w) = scene.wall_mut(i) {
            w.motion = WallMotion::default();
            if i == top {
                w.motion.velocity_m_s = [0.0, 0.0, 0.02];
            }
        }
    }
    let dt = scene.dt_s();
    let mut guard = 0u64;
    while scene.wall_load(top).is_some_and(|l| l.contacts > 0) {
        scene.step();
        guard += 1;
        if guard as f64 * dt > 1.0 {
            bail!("the top plate did not leave the specimen within 1 s of lifting");
        }
    }
    if let Some(w) = scene.wall_mut(top) {
        w.motion = WallMotion::default();
    }
    scene.run((UNLOAD_RELAX_S / dt).ceil() as u64);
    if let Some(s) = scene.stopped() {
        bail!("unloading stopped: {s:?}");
    }
    Ok(())
}

impl ProbeArgs {
    fn fine_diameter_mm(&self) -> f64 {
        1.0
    }
}

/// Mean and standard error of the mean.
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n.max(1.0);
    if v.len() < 2 {
        return (m, f64::NAN);
    }
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Probe rows grouped by (label, size ratio, gyration), in first-appearance order.
pub fn probe_groups(file: &ProbeFile) -> Vec<(String, f64, u32, Vec<&ProbeRow>)> {
    let mut out: Vec<(String, f64, u32, Vec<&ProbeRow>)> = Vec::new();
    for r in &file.rows {
        match out.iter_mut().find(|g| g.0 == r.label && (g.1 - r.size_ratio).abs() < 1e-9 && g.2 == r.gyration) {
            Some(g) => g.3.push(r),
            None => out.push((r.label.clone(), r.size_ratio, r.gyration, vec![r])),
        }
    }
    out
}

fn print_probe_summary(file: &ProbeFile) {
    println!(
        "\n{:<22} {:>5} {:>3} {:>2} {:>6} {:>12} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5} {:>6}",
        "label",
        "sr",
        "gyr",
        "n",
        "phi",
        "CN_c (s.e.)",
        "ov.5%",
        "ov1%",
        "ov2%",
        "ov5%",
        "F>.5m",
        "F>1m",
        "Hload",
        "both",
        "Z",
        "wall"
    );
    for (label, sr, gyr, rows) in probe_groups(file) {
        let col = |f: &dyn Fn(&ProbeRow) -> f64| mean_se(&rows.iter().map(|r| f(r)).collect::<Vec<_>>()).0;
        let (m, se) = mean_se(&rows.iter().map(|r| r.cn_c).collect::<Vec<_>>());
        println!(
            "{:<22} {:>5} {:>3} {:>2} {:>6.3} {:>5.2} ({:.2}) {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2} \
                {:>6.2} {:>5.2} {:>6.1}",
            label,
            sr,
            gyr,
            rows.len(),
            col(&|r| r.zone_solid_fraction),
            m,
            se,
            col(&|r| r.cn_c_overlap[0].1),
            col(&|r| r.cn_c_overlap[1].1),
            col(&|r| r.cn_c_overlap[2].1),
            col(&|r| r.cn_c_overlap[4].1),
            col(&|r| r.cn_c_force[2].1),
            col(&|r| r.cn_c_force[3].1),
            col(&|r| r.cn_c_zone_loaded),
            col(&|r| r.cn_c_both_in_zone),
            col(&|r| r.z_coarse_all),
            col(&|r| r.wall_time_s),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speedup_gives_the_asked_inertial_number() {
        let s = speedup_for(3e-3, 2.0);
        let i = THETA_RAD * OMEGA_RAD_S * s * 2e-3 * (RHO_KG_M3 / PRESSURE_PA).sqrt();
        assert!((i - 3e-3).abs() < 3e-3 * 0.01, "S {s}, I {i}");
        assert_eq!(speedup_for(1.0, 2.0), 400.0);
        assert_eq!(speedup_for(1e-9, 2.0), 10.0);
    }

    #[test]
    fn specimen_counts_fill_the_specimen_volume() {
        // Solid volume 0.62 (pi/4) 7^2 5 d_c^3 = 0.62 * 1.5 * 49 * 5 coarse-particle volumes.
        let full = 0.62 * 1.5 * 49.0 * 5.0;
        let (nc, nf) = specimen_counts(5.0, 60, 0.5, 0.0);
        assert!((nc - full).abs() < 1e-9 && nf == 0.0);
        let (nc, nf) = specimen_counts(5.0, 60, 0.5, 23.0);
        assert!((nc + nf * 0.125 - full).abs() < 1e-9, "{nc} {nf}");
        assert!((nf * 0.125 / (nc + nf * 0.125) - 0.23).abs() < 1e-12);
        // Few coarse particles at high fine fractions: the specimen grows to the minimum count.
        let (nc, _) = specimen_counts(5.0, 60, 0.5, 89.5);
        assert_eq!(nc, 60.0);
    }

    #[test]
    fn cn_c_criteria_count_by_overlap_and_force() {
        // Three coarse spheres (r = 1 mm) in a row, A-B overlapping by 1.5 % of r, B-C by 3 %, and a fine sphere
        // far away; all centres in the zone.
        let r = 1e-3;
        let pos = [[0.0, 0.0, 0.0], [2.0 * r - 0.015 * r, 0.0, 0.0], [4.0 * r - 0.045 * r, 0.0, 0.0], [0.0, 0.0, 0.05]];
        let radii = [r, r, r, 0.25 * r];
        let coarse = [true, true, true, false];
        let zone = CentralZone { axis_xy_m: [0.0, 0.0], radius_m: 1.0, z_lo_m: -1.0, z_hi_m: 1.0 };
        let (o, f) = cn_c_criteria(&pos, &radii, &coarse, &zone, 5e7, &[0.0, 0.02, 0.05], &[0.5, 1.0]).unwrap();
        let at = |v: &[(f64, Option<f64>)], x: f64| v.iter().find(|p| p.0 == x).unwrap().1.unwrap();
        assert!((at(&o, 0.0) - 4.0 / 3.0).abs() < 1e-12, "{o:?}");
        assert!((at(&o, 0.02) - 2.0 / 3.0).abs() < 1e-12, "{o:?}");
        assert_eq!(at(&o, 0.05), 0.0);
        // Equal radii: forces in proportion to the overlaps, mean 2.25 % r: both above half the mean, one above it.
        assert!((at(&f, 0.5) - 4.0 / 3.0).abs() < 1e-12, "{f:?}");
        assert!((at(&f, 1.0) - 2.0 / 3.0).abs() < 1e-12, "{f:?}");
        // No coarse particle in the zone: no CN_c.
        let empty = CentralZone { axis_xy_m: [5.0, 5.0], radius_m: 0.1, z_lo_m: -1.0, z_hi_m: 1.0 };
        let (o, _) = cn_c_criteria(&pos, &radii, &coarse, &empty, 5e7, &[0.0], &[1.0]).unwrap();
        assert_eq!(o[0].1, None);
    }

    #[test]
    fn mean_and_standard_error() {
        let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-12);
        assert!((se - (5.0f64 / 12.0).sqrt()).abs() < 1e-12);
        assert!(mean_se(&[1.0]).1.is_nan());
    }

    #[test]
    fn snapshot_reads_back() {
        let dir = std::env::temp_dir().join(format!("xtask-sgc-vtu-{}", std::process::id()));
        let c = [[0.0, 1.0, 2.0], [1e-3, -2.5e-4, 3.0]];
        let (r, coarse, id) = ([5e-4, 2.5e-4], [1u8, 0], [0i64, 1]);
        let fields = [
            vtk_xml::Field::scalar("radius_m", &r),
            vtk_xml::Field { name: "coarse", components: 1, values: vtk_xml::Values::U8(&coarse) },
            vtk_xml::Field { name: "particle_id", components: 1, values: vtk_xml::Values::I64(&id) },
        ];
        let p = dir.join("case_0005.vtu");
        vtk_xml::write_vtu(&p, &c, vtk_xml::Topology::Vertices, &fields, &[]).unwrap();
        let st = read_snapshot(&p).unwrap();
        assert_eq!(st.pos, c.to_vec());
        assert_eq!(st.radii, r.to_vec());
        assert_eq!(st.is_coarse, vec![true, false]);
        // A file without the coarse flags is refused, naming the array.
        let q = dir.join("bare.vtu");
        vtk_xml::write_vtu(&q, &c, vtk_xml::Topology::Vertices, &fields[..1], &[]).unwrap();
        let e = read_snapshot(&q).err().unwrap().to_string();
        assert!(e.contains("coarse"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
