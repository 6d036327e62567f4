//! The studies' results files: cases, skipped cases, provenance (`fixtures/studies/*.json`).

use super::*;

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
pub(super) type SnapshotContact = (usize, usize, f64, f64);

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

pub(super) fn default_overlap_limit() -> f64 {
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

pub(super) fn write_study(path: &Path, f: &StudyFile) -> Result<()> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(path, serde_json::to_string_pretty(f)? + "\n").with_context(|| format!("writing {}", path.display()))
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
