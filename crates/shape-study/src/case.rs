//! One mixture of the study, end to end: sizes, templates, the clump specimen, the virtual compaction and
//! what the analysis needs from it.
//!
//! The compactor spec of a case is the study's default (below) with the study file's `[compactor]` table merged
//! over it, then the case's own name, seed, mould, specimen (the sizes of [`crate::sizes`], every particle
//! coarse) and clumps (the templates of [`crate::templates`] and their assignment):
//! * contacts: Burgers (Table 5.4, Eqs 5.11-5.12; dashpots divided by the speed-up, `sgc_sim::spec`);
//! * 600 kPa, 1.16 degrees, 30 gyrations per minute, 75 gyrations (N_des), N_ini 6;
//! * speed-up [`DEFAULT_SPEEDUP`], clump time-step factor 0.5, overlap limit 0.9 of the smaller member radius;
//! * the preparation is sgc-sim's: a non-overlapping cloud above the mould (random sequential addition of the
//!   clumps themselves, at `preparation.cloud_solid_fraction`; `[compactor.preparation] cloud = "cvt"` for the
//!   section 5.3.2 tessellation, `sgc_sim::cvt_cloud`), gravity deposition, then the ram.
//!
//! The initial density is %Gmm at N_ini (the solid fraction of the coarse skeleton between the plates: the
//! fines are in the contact law, `output.mastic_volume_mm3 = 0`), the compaction slope the OLS slope of %Gmm on
//! log10 N from N_ini to N_des (`mixdesign::compaction`).

use crate::error::StudyError;
use crate::spec::{CaseShape, CaseSpec};
use crate::templates::{assignment, templates, Template};
use serde::{Deserialize, Serialize};
use sgc_sim::spec::{ClumpTemplate, ClumpTemplates, SpecimenSpec};
use sgc_sim::SgcSpec;
use std::time::Instant;

/// The gyration speed-up of a study case unless `[compactor.gyration] speedup` says otherwise.
pub const DEFAULT_SPEEDUP: f64 = 100.0;

/// The smallest mould diameter in clump reaches (the compactor refuses 6 and below; 5 % more).
pub const MOULD_REACHES: f64 = 6.3;

/// Mean and population standard deviation of the five descriptors over the specimen's particles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DescriptorSummary {
    /// Flatness, elongation, roundness, sphericity, regularity: means.
    pub mean: [f64; 5],
    /// Their standard deviations.
    pub std: [f64; 5],
}

/// The names of the five descriptors, in the order of every `[f64; 5]` of this crate.
pub const DESCRIPTOR_NAMES: [&str; 5] = ["flatness", "elongation", "roundness", "sphericity", "regularity"];

/// What one case records (a sweep line's `result`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// `"ok"`, or `"failed"` with `failure` set (the sweep goes on).
    pub status: String,
    /// The engine's or the generator's report when the case failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// The case's shape input.
    pub shape: CaseShape,
    /// Particles in the specimen.
    pub particles: usize,
    /// The specimen's descriptors (over its particles; each particle its template's).
    pub descriptors: DescriptorSummary,
    /// Volume share of flat-and-elongated particles, % (F&E cases; 0 otherwise).
    pub fe_volume_pct: f64,
    /// Templates, mean members per template, and member spheres in the specimen.
    pub templates: usize,
    /// Mean members per template.
    pub members_mean: f64,
    /// Member spheres in the specimen.
    pub spheres: usize,
    /// Mean and largest union-volume error of the templates' clumps.
    pub clump_volume_error: [f64; 2],
    /// Mean and largest mean surface deviation (equivalent radii) of the templates' clumps.
    pub clump_surface_deviation: [f64; 2],
    /// Mould diameter, mm.
    pub mould_diameter_mm: f64,
    /// Gyrations 1..N.
    pub gyrations: Vec<u32>,
    /// %Gmm (solid fraction of the simulated skeleton, %) per gyration.
    pub pct_gmm: Vec<f64>,
    /// Specimen height per gyration, mm.
    pub height_mm: Vec<f64>,
    /// N_ini.
    pub n_ini: u32,
    /// Initial density: %Gmm at N_ini.
    pub initial_density_pct: Option<f64>,
    /// Compaction slope: d %Gmm / d log10 N from N_ini to N_des.
    pub compaction_slope: Option<f64>,
    /// R^2 of the slope's fit.
    pub compaction_slope_r2: Option<f64>,
    /// Coarse (clump-clump) coordination in the central zone after the last gyration (Eq 3.12).
    pub coordination: Option<f64>,
    /// Coarse contacts of each clump in the central zone after the last gyration (the distribution of Figure
    /// 5.22; its mean is `coordination`).
    #[serde(default)]
    pub coordination_counts: Vec<u32>,
    /// Zone solid fraction after the last gyration.
    pub zone_solid_fraction: Option<f64>,
    /// Eq 5.15 fit of the normalised contact-force PDF (P1..P4, R^2), when the state has enough contacts.
    pub force_pdf_fit: Option<[f64; 5]>,
    /// Contacts in the force PDF.
    pub force_pdf_contacts: usize,
    /// Histogram of the normalised force (bin centres, densities).
    pub force_pdf_histogram: Option<(Vec<f64>, Vec<f64>)>,
    /// Speed-up, time step (s), steps of the gyration phase.
    pub speedup: f64,
    /// Time step, s.
    pub dt_s: Option<f64>,
    /// Steps, all phases.
    pub steps: u64,
    /// Wall time: templates, build, deposition, loading, gyration, total (s).
    pub wall_time_s: WallTimes,
    /// Particle-steps per wall second in the gyration phase, a particle being one clump (`sgc_sim`'s
    /// `SgcReport::particle_steps_per_s`); times `spheres / particles` it is the member spheres' sphere-steps.
    #[serde(alias = "sphere_steps_per_s")]
    pub particle_steps_per_s: Option<f64>,
    /// Threads of the compactor.
    pub threads: usize,
}

/// Wall times of a case's stages, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct WallTimes {
    /// Particles, descriptors, ODEC and clump quality.
    pub templates: f64,
    /// Cloud and scene build.
    pub build: f64,
    /// Gravity deposition.
    pub settle: f64,
    /// Loading.
    pub load: f64,
    /// Gyration.
    pub gyrate: f64,
    /// The whole case.
    pub total: f64,
}

fn summary(templates: &[Template], assign: &[usize]) -> DescriptorSummary {
    let n = assign.len().max(1) as f64;
    let mut mean = [0.0; 5];
    for &k in assign {
        for (m, v) in mean.iter_mut().zip(templates[k].descriptors) {
            *m += v / n;
        }
    }
    let mut std = [0.0; 5];
    for &k in assign {
        for ((s, v), m) in std.iter_mut().zip(templates[k].descriptors).zip(mean) {
            *s += (v - m).powi(2) / n;
        }
    }
    DescriptorSummary { mean, std: std.map(f64::sqrt) }
}

fn mean_max(v: impl Iterator<Item = f64> + Clone) -> [f64; 2] {
    let n = v.clone().count().max(1) as f64;
    [v.clone().sum::<f64>() / n, v.fold(f64::NEG_INFINITY, f64::max)]
}

/// The study's compactor defaults (module docs) as a TOML table, before the study's overrides.
fn default_compactor() -> toml::Table {
    let text = format!(
        "threads = 1\n[material]\ncontact = \"burgers\"\noverlap_limit = 0.9\n[gyration]\nspeedup = {DEFAULT_SPEEDUP}\n\
         gyrations = 75\n"
    );
    text.parse().expect("the default compactor table is valid TOML")
}

fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// A case's compactor spec, its templates, each particle's template and the particles' diameters (mm).
pub type CaseSetup = (SgcSpec, Vec<Template>, Vec<usize>, Vec<f64>);

/// The compactor spec of a case (module docs), its templates and the particles' assignment.
pub fn compactor_spec(case: &CaseSpec, id: &str, seed: u64) -> Result<CaseSetup, StudyError> {
    let c = &case.common;
    let diameters = c.size_distribution.diameters_mm(c.particles)?;
    let tpl = templates(&case.shape_case, &c.shape, &c.clump, seed)?;
    let assign = assignment(&case.shape_case, &tpl, &diameters, seed);
    let volume_mm3: f64 = diameters.iter().map(|d| std::f64::consts::PI / 6.0 * d.powi(3)).sum();
    let d_volume = (4.0 * volume_mm3 / (c.mould.solid_fraction * std::f64::consts::PI)).cbrt();
    let clumps = ClumpTemplates {
        templates: tpl.iter().map(|t| ClumpTemplate { name: t.name.clone(), members: t.members.clone() }).collect(),
        quadrature_points_per_min_radius: 10,
        dt_factor: 0.5,
        assignment: Some(assign.clone()),
    };
    // The compactor needs the mould radius above three clump reaches (centre to the farthest member surface).
    let unit = sgc_sim::clumps::prepare(&clumps)?;
    let reach = |t: &sgc_sim::clumps::UnitTemplate| {
        t.members.iter().map(|(c, r)| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() + r).fold(0.0, f64::max)
    };
    let reach_mm = assign.iter().zip(&diameters).map(|(&k, d)| d * reach(&unit[k])).fold(0.0, f64::max);
    let mould = d_volume.max(c.mould.min_largest_diameters * diameters[0]).max(MOULD_REACHES * reach_mm);
    let mut table = default_compactor();
    merge(&mut table, &c.compactor);
    table.insert("name".into(), toml::Value::String(id.to_string()));
    table.insert("seed".into(), toml::Value::Integer((seed >> 1) as i64));
    let mut m = toml::Table::new();
    m.insert("diameter_mm".into(), toml::Value::Float(mould));
    table.insert("mould".into(), toml::Value::Table(m));
    let specimen =
        SpecimenSpec::Sizes { diameters_mm: diameters.clone(), coarse_threshold_mm: c.size_distribution.min_mm };
    table.insert(
        "specimen".into(),
        toml::Value::try_from(&specimen).map_err(|e| StudyError::Analysis(format!("specimen: {e}")))?,
    );
    let mut clump_table = match toml::Value::try_from(&clumps) {
        Ok(toml::Value::Table(t)) => t,
        _ => return Err(StudyError::Analysis("clump templates do not serialise".into())),
    };
    if let Some(toml::Value::Table(o)) = c.compactor.get("clumps_options") {
        merge(&mut clump_table, o);
    }
    table.insert("clumps".into(), toml::Value::Table(clump_table));
    let spec = SgcSpec::from_value(toml::Value::Table(table), &format!("case {id}"))?;
    Ok((spec, tpl, assign, diameters))
}

/// Runs one case (module docs). An engine stop (blow-up, an overlap beyond the limit, a servo that cannot
/// seat) is returned as a record with `status = "failed"` and the engine's report, so a sweep records it and
/// goes on; a case that cannot be set up at all (bad spec) is an error.
pub fn run(
    case: &CaseSpec,
    id: &str,
    seed: u64,
    observer: &mut impl sgc_sim::Observer,
) -> Result<CaseRecord, StudyError> {
    let t0 = Instant::now();
    let (spec, tpl, assign, diameters) = compactor_spec(case, id, seed)?;
    let templates_s = t0.elapsed().as_secs_f64();
    let c = &case.common;
    let total_v: f64 = diameters.iter().map(|d| d.powi(3)).sum();
    let fe_v: f64 = assign
        .iter()
        .zip(&diameters)
        .filter(|(k, _)| tpl[**k].flat_elongated)
        .map(|(_, d)| d.powi(3))
        .fold(0.0, |a, v| a + v);
    let members_mean = tpl.iter().map(|t| t.members.len() as f64).sum::<f64>() / tpl.len() as f64;
    let spheres: usize = assign.iter().map(|&k| tpl[k].members.len()).sum();
    let mut record = CaseRecord {
        status: "ok".into(),
        failure: None,
        shape: case.shape_case.clone(),
        particles: diameters.len(),
        descriptors: summary(&tpl, &assign),
        fe_volume_pct: 100.0 * fe_v / total_v,
        templates: tpl.len(),
        members_mean,
        spheres,
        clump_volume_error: mean_max(tpl.iter().map(|t| t.volume_error)),
        clump_surface_deviation: mean_max(tpl.iter().map(|t| t.mean_surface_deviation)),
        mould_diameter_mm: spec.mould.diameter_mm,
        gyrations: Vec::new(),
        pct_gmm: Vec::new(),
        height_mm: Vec::new(),
        n_ini: c.n_ini,
        initial_density_pct: None,
        compaction_slope: None,
        compaction_slope_r2: None,
        coordination: None,
        coordination_counts: Vec::new(),
        zone_solid_fraction: None,
        force_pdf_fit: None,
        force_pdf_contacts: 0,
        force_pdf_histogram: None,
        speedup: spec.gyration.kinematics.speedup,
        dt_s: None,
        steps: 0,
        wall_time_s: WallTimes { templates: templates_s, ..Default::default() },
        particle_steps_per_s: None,
        threads: spec.threads,
    };
    if spec.gyration.gyrations <= c.n_ini {
        return Err(StudyError::param(
            "compactor.gyration.gyrations",
            spec.gyration.gyrations,
            format!("> n_ini = {}", c.n_ini),
        ));
    }
    let report = match sgc_sim::run(&spec, observer) {
        Ok(r) => r,
        Err(e) => {
            record.status = "failed".into();
            record.failure = Some(e.to_string());
            record.wall_time_s.total = t0.elapsed().as_secs_f64();
            return Ok(record);
        }
    };
    let curve = report.curve()?;
    let (id_pct, _) =
        curve.pct_gmm_at(c.n_ini, "initial density").map_err(|e| StudyError::Analysis(format!("case {id}: {e}")))?;
    let (slope, _, r2, _) = curve
        .compaction_slope(c.n_ini, spec.gyration.gyrations)
        .map_err(|e| StudyError::Analysis(format!("case {id}: {e}")))?;
    record.gyrations = report.gyrations.iter().map(|g| g.gyration).collect();
    record.pct_gmm = report.pct_gmm();
    record.height_mm = report.heights_mm();
    record.initial_density_pct = Some(id_pct);
    record.compaction_slope = Some(slope);
    record.compaction_slope_r2 = Some(r2);
    record.coordination = report.measures.cn_c;
    record.coordination_counts = report.coordination_counts.clone();
    record.zone_solid_fraction = Some(report.measures.zone_solid_fraction);
    if let Some(p) = &report.force_pdf {
        record.force_pdf_fit = Some([p.fit.p1, p.fit.p2, p.fit.p3, p.fit.p4, p.fit.r_squared]);
        record.force_pdf_contacts = p.contacts;
        record.force_pdf_histogram = Some((p.histogram.centres.clone(), p.histogram.density.clone()));
    }
    record.dt_s = Some(report.dt_s);
    record.steps = report.steps;
    record.particle_steps_per_s = Some(report.particle_steps_per_s);
    let pt = &report.phase_times;
    record.wall_time_s = WallTimes {
        templates: templates_s,
        build: pt.build_s,
        settle: pt.settle_s,
        load: pt.load_s,
        gyrate: pt.gyrate_s,
        total: t0.elapsed().as_secs_f64(),
    };
    Ok(record)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::StudySpec;

    /// A case small enough for the test suite: 24 clumps of at most 3 spheres, 8 gyrations.
    const TINY: &str = "name = \"tiny\"\nparticles = 24\n[design]\nkind = \"list\"\nspectra = [[0.1, 0.05, 0.01]]\n\
                        [shape]\nmesh_level = 2\ntemplates = 2\n[clump]\nmax_spheres = 3\n\
                        [compactor.gyration]\ngyrations = 8\n";

    fn tiny_case() -> CaseSpec {
        let study = StudySpec::parse(TINY, "tiny").unwrap();
        let m = sgc_sim::sweep::Manifest::parse(&study.manifest().unwrap(), std::path::Path::new("."), "m").unwrap();
        CaseSpec::from_value(&m.cases[0].spec, "case").unwrap()
    }

    #[test]
    fn a_tiny_case_runs_end_to_end_and_repeats_bit_for_bit() {
        let case = tiny_case();
        let a = run(&case, "shape-001", 5, &mut sgc_sim::Silent).unwrap();
        assert_eq!(a.status, "ok", "{:?}", a.failure);
        assert_eq!((a.particles, a.templates, a.gyrations.len()), (24, 2, 8));
        assert!(a.spheres >= 24 && a.spheres <= 72 && a.members_mean <= 3.0);
        // Flatness, elongation, roundness, sphericity lie in [0, 1]; regularity in [0, REGULARITY_CLAMP].
        let upper = [1.0, 1.0, 1.0, 1.0, shape_gen::descriptors::REGULARITY_CLAMP];
        for ((m, s), hi) in a.descriptors.mean.iter().zip(a.descriptors.std).zip(upper) {
            assert!((0.0..=hi).contains(m) && s >= 0.0, "{:?}", a.descriptors);
        }
        // ODEC inscribes tangent spheres: the union under-fills the mesh.
        assert!(a.clump_volume_error[0] < 0.0 && a.clump_volume_error[1] > -1.0);
        let id = a.initial_density_pct.unwrap();
        assert_eq!(id, a.pct_gmm[5], "initial density is %Gmm at N_ini = 6");
        assert!((20.0..80.0).contains(&id), "{id}");
        assert!(a.pct_gmm.iter().all(|p| p.is_finite()));
        assert!(a.compaction_slope.unwrap().is_finite());
        if let Some(cn) = a.coordination {
            let mean =
                a.coordination_counts.iter().map(|&c| f64::from(c)).sum::<f64>() / a.coordination_counts.len() as f64;
            assert!((mean - cn).abs() < 1e-12, "{mean} vs {cn}");
        }
        let b = run(&case, "shape-001", 5, &mut sgc_sim::Silent).unwrap();
        assert_eq!(a.pct_gmm, b.pct_gmm);
        assert_eq!(a.coordination_counts, b.coordination_counts);
        let c = run(&case, "shape-001", 6, &mut sgc_sim::Silent).unwrap();
        assert_ne!(a.pct_gmm, c.pct_gmm, "another seed, another specimen");
    }

    #[test]
    fn a_case_with_fewer_gyrations_than_n_ini_is_refused() {
        let mut case = tiny_case();
        case.common.compactor = "[gyration]\ngyrations = 4\n".parse().unwrap();
        let e = run(&case, "shape-001", 5, &mut sgc_sim::Silent).unwrap_err().to_string();
        assert!(e.contains("compactor.gyration.gyrations"), "{e}");
    }
}
