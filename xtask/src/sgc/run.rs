//! One compactor case run and measured, with its final snapshot kept in memory.

use super::*;

/// Final state of a run: the spheres of its last snapshot.
pub(super) struct FinalState {
    pub(super) pos: Vec<[f64; 3]>,
    pub(super) radii: Vec<f64>,
    pub(super) is_coarse: Vec<bool>,
}

/// Reads a compactor snapshot as `aggpack sgc run` writes it (`<name>_<gyration>.vtu`: binary VTK XML vertices
/// with `radius_m` and `coarse`).
pub(super) fn read_snapshot(path: &Path) -> Result<FinalState> {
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
pub(super) struct LastSnapshot(Option<FinalState>);

impl sgc_sim::Observer for LastSnapshot {
    fn snapshot(&mut self, f: &sgc_sim::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        self.0 = Some(FinalState { pos: f.centres.to_vec(), radii: f.radii.to_vec(), is_coarse: f.coarse.to_vec() });
        Ok(())
    }
}

/// Runs one case and measures it (the report's CN_c, plus probabilities at several bin widths and the
/// coarse contact histogram from the final snapshot).
pub(super) fn run_case(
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
