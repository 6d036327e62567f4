//! What a run reports: per gyration, the final measures, the phase times and the whole report.

use super::*;

/// What one gyration produced.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GyrationRecord {
    /// Gyration number (1-based).
    pub gyration: u32,
    /// Plate gap at the end of the gyration, mm.
    pub height_mm: f64,
    /// %Gmm (see the module docs for the volume convention).
    pub pct_gmm: f64,
    /// Mean relative ram-force error over the gyration, (F - F_t) / F_t.
    pub servo_mean_error: f64,
    /// Largest |relative ram-force error| over the gyration.
    pub servo_max_abs_error: f64,
    /// Kinetic energy, J.
    pub kinetic_j: f64,
    /// Elastic energy in the contacts, J.
    pub elastic_j: f64,
    /// Work of the walls on the particles since the start, J.
    pub wall_work_j: f64,
    /// Energy dissipated since the start, J.
    pub dissipated_j: f64,
    /// Inertial number imposed by the gyration, `theta omega d_c sqrt(rho/P)`.
    pub inertial_number_gyration: f64,
    /// Inertial number of the plate motion, `mean|v_plate|/h d_c sqrt(rho/P)`.
    pub inertial_number_plate: f64,
    /// Sphere-sphere contacts.
    pub contacts: usize,
    /// Largest relative ram-force excess over the gyration, `max (F - F_t) / F_t` (0 if never above).
    pub servo_max_overshoot: f64,
}

impl GyrationRecord {
    /// Words of [`GyrationRecord::to_words`].
    pub const WORDS: usize = 13;

    /// The record as raw words (integers, and `f64` bits), for checkpoints and bitwise comparisons.
    pub fn to_words(&self) -> [u64; Self::WORDS] {
        [
            u64::from(self.gyration),
            self.height_mm.to_bits(),
            self.pct_gmm.to_bits(),
            self.servo_mean_error.to_bits(),
            self.servo_max_abs_error.to_bits(),
            self.kinetic_j.to_bits(),
            self.elastic_j.to_bits(),
            self.wall_work_j.to_bits(),
            self.dissipated_j.to_bits(),
            self.inertial_number_gyration.to_bits(),
            self.inertial_number_plate.to_bits(),
            self.contacts as u64,
            self.servo_max_overshoot.to_bits(),
        ]
    }

    /// The inverse of [`GyrationRecord::to_words`].
    pub fn from_words(w: &[u64; Self::WORDS]) -> Self {
        let f = f64::from_bits;
        GyrationRecord {
            gyration: w[0] as u32,
            height_mm: f(w[1]),
            pct_gmm: f(w[2]),
            servo_mean_error: f(w[3]),
            servo_max_abs_error: f(w[4]),
            kinetic_j: f(w[5]),
            elastic_j: f(w[6]),
            wall_work_j: f(w[7]),
            dissipated_j: f(w[8]),
            inertial_number_gyration: f(w[9]),
            inertial_number_plate: f(w[10]),
            contacts: w[11] as usize,
            servo_max_overshoot: f(w[12]),
        }
    }
}

/// Measurements on the final state (section 3.3's zone: r < 3R/4, H/4..3H/4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalMeasures {
    /// Solid fraction in the central zone.
    pub zone_solid_fraction: f64,
    /// Solid fraction of the whole specimen (particles only, between the plates).
    pub specimen_solid_fraction: f64,
    /// CN_c in the zone (Eq 3.12); `None` without coarse particles in the zone.
    pub cn_c: Option<f64>,
    /// Coarse contact probability (section 3.3.3), `None` without coarse particles.
    pub coarse_contact_probability: Option<f64>,
    /// Fine contact probability, `None` without fine particles.
    pub fine_contact_probability: Option<f64>,
    /// Coarse particles with centre in the zone.
    pub coarse_in_zone: usize,
}

/// Wall time of each phase, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct PhaseTimes {
    /// Cloud generation and scene build.
    pub build_s: f64,
    /// Gravity deposition.
    pub settle_s: f64,
    /// Loading.
    pub load_s: f64,
    /// Gyration.
    pub gyrate_s: f64,
}

/// The report of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SgcReport {
    /// Spec name.
    pub name: String,
    /// Seed.
    pub seed: u64,
    /// Speed-up of the gyration.
    pub speedup: f64,
    /// Particles simulated.
    pub particles: usize,
    /// Coarse particles.
    pub coarse_particles: usize,
    /// Spheres in the scene (the particles, or with clump specimens the free spheres and the clumps' members).
    pub spheres: usize,
    /// Realised fine mass fraction, %.
    pub fine_mass_percent: f64,
    /// Mould diameter, mm.
    pub mould_diameter_mm: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps, all phases.
    pub steps: u64,
    /// Steps of the gyration phase.
    pub gyration_steps: u64,
    /// Simulated seconds per gyration.
    pub gyration_period_s: f64,
    /// Height after loading, before the tilt, mm.
    pub loaded_height_mm: f64,
    /// The ram force the servo holds, `F_t = p A` (the pressure on the mould's cross-section), N.
    pub target_ram_force_n: f64,
    /// Per-gyration outputs.
    pub gyrations: Vec<GyrationRecord>,
    /// Final-state measures.
    pub measures: FinalMeasures,
    /// Coarse-coarse contacts of each coarse particle in the zone (`measure::coarse_contact_counts`; their mean
    /// is `measures.cn_c`); empty without coarse particles in the zone.
    pub coordination_counts: Vec<u32>,
    /// Normalised contact-force distribution of the final state (Eq 5.14) and its Eq 5.15 fit; `None` when
    /// `output.force_pdf` is off or the state has too few contacts for the fit.
    pub force_pdf: Option<crate::force_pdf::ForcePdf>,
    /// Wall time of the whole run, s.
    pub wall_time_s: f64,
    /// Wall time per phase.
    pub phase_times: PhaseTimes,
    /// Particle-steps per wall second in the gyration phase.
    pub particle_steps_per_s: f64,
}

impl SgcReport {
    /// Heights per gyration, mm.
    pub fn heights_mm(&self) -> Vec<f64> {
        self.gyrations.iter().map(|g| g.height_mm).collect()
    }
    /// %Gmm per gyration.
    pub fn pct_gmm(&self) -> Vec<f64> {
        self.gyrations.iter().map(|g| g.pct_gmm).collect()
    }
    /// Mean ram force over each gyration, N: `F_t (1 + e)` with `e` the record's `servo_mean_error`, the mean of
    /// `(F - F_t) / F_t` over the gyration's steps, so this is the mean of the measured force `F` itself.
    pub fn ram_force_n(&self) -> Vec<f64> {
        self.gyrations.iter().map(|g| self.target_ram_force_n * (1.0 + g.servo_mean_error)).collect()
    }
    /// The curve for `mixdesign`'s analysis (initial density, slope, locking points, CEI).
    pub fn curve(&self) -> Result<mixdesign::compaction::CompactionCurve, SgcError> {
        let n: Vec<u32> = self.gyrations.iter().map(|g| g.gyration).collect();
        mixdesign::compaction::CompactionCurve::from_pct_gmm(n, self.pct_gmm())
            .map_err(|e| SgcError::Data { what: "compaction curve", detail: e.to_string() })
    }
}

/// What the final measures of a sphere specimen are made of: the zone's solid fraction, CN_c with its counts, and
/// the coarse and fine contact probabilities (section 3.3.3, gap tolerance 0.02 of the smaller diameter).
pub(super) type ZoneMeasures = (f64, Option<crate::measure::Coordination>, Vec<u32>, Option<f64>, Option<f64>);

pub(super) fn zone_measures(
    pos: &[V3],
    radii: &[f64],
    is_coarse: &[bool],
    pairs: &[(usize, usize)],
    zone: &CentralZone,
) -> Result<ZoneMeasures, SgcError> {
    let zone_sf = solid_fraction(pos, radii, zone)?.solid_fraction;
    let coord = coarse_coordination(pos, is_coarse, pairs, zone).ok();
    let counts = coarse_contact_counts(pos, is_coarse, pairs, zone).unwrap_or_default();
    let pc = contact_probability(pos, radii, is_coarse, zone, true, 0.02).ok();
    let pf = contact_probability(pos, radii, is_coarse, zone, false, 0.02).ok();
    Ok((zone_sf, coord, counts, pc.map(|p| p.probability), pf.map(|p| p.probability)))
}

/// The final measures of a sphere specimen from its sphere centres and radii, as [`Gyrator::finish`] takes them:
/// the dissertation's central zone of a mould of `mould_radius_m` between plates `height_m` apart, contacts by
/// overlap, and the specimen's solid fraction `V_solid cos(theta) / (A h)`. With the per-coarse-particle contact
/// counts (their mean is CN_c). A peer's final frame measured by this gives what a run of ours reports.
pub fn sphere_measures(
    pos: &[V3],
    radii: &[f64],
    is_coarse: &[bool],
    mould_radius_m: f64,
    height_m: f64,
    internal_angle_rad: f64,
) -> Result<(FinalMeasures, Vec<u32>), SgcError> {
    if pos.len() != radii.len() || pos.len() != is_coarse.len() {
        return Err(SgcError::Data {
            what: "particles",
            detail: format!("{} centres, {} radii, {} coarse flags", pos.len(), radii.len(), is_coarse.len()),
        });
    }
    let zone = CentralZone::dissertation([0.0, 0.0], mould_radius_m, 0.0, height_m)?;
    let pairs = contacts_by_overlap(pos, radii, 0.0)?;
    let (zone_sf, coord, counts, pc, pf) = zone_measures(pos, radii, is_coarse, &pairs, &zone)?;
    let v_solid: f64 = radii.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
    let area = PI * mould_radius_m * mould_radius_m;
    Ok((
        FinalMeasures {
            zone_solid_fraction: zone_sf,
            specimen_solid_fraction: v_solid * internal_angle_rad.cos() / (area * height_m),
            cn_c: coord.map(|c| c.cn_c),
            coarse_contact_probability: pc,
            fine_contact_probability: pf,
            coarse_in_zone: coord.map_or(0, |c| c.coarse_in_zone),
        },
        counts,
    ))
}
