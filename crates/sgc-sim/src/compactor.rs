//! The compactor on `dem-core`: preparation, loading, gyration, per-gyration outputs.
//!
//! # Scene
//! Physical frame ([`crate::kinematics`]): the bottom plate is the plane `z = 0`, the top plate a
//! plane with normal `-e_z` driven by the [`RamServo`], the mould the inner surface of a cylinder
//! of the mould's radius whose axis is set every step from the analytic kinematics (axis, base
//! and the no-spin angular velocity about the pivot, so the wall velocity seen by the contacts is
//! `Omega x (x - p)`). The bin above the mould is the same cylinder extended upwards (a bin of
//! the mould's diameter; the dissertation's bin is wider, which only changes the cloud's height).
//!
//! # Phases
//! 1. Cloud ([`crate::specimen::cloud`]) at `preparation.cloud_solid_fraction`.
//! 2. Gravity deposition, at rest when the kinetic energy is below
//!    `rest_kinetic_ratio * N * m_mean * g * d_mean` (checked every 100 steps, not before the free
//!    fall time of the bin height), refused after `max_settle_s`.
//! 3. Loading: the top plate is put just above the highest particle and servoed to the target
//!    force (speed cap `approach_speed_mm_s`, further capped so that one new contact cannot raise
//!    the force by more than 2 % in one step), the target ramping up over `load_ramp_s`; seated once
//!    the mean force error over a window of `seated_hold_s` is below `seated_tolerance`.
//! 4. Gyration: the tilt ramps in, then `gyrations` precessions at `speedup` times the machine
//!    rate, the ram servoed on the plate stiffness dem-core measured, with the specimen's own measured velocity
//!    fed forward ([`crate::servo::CreepFollower`]) and the cap `gyration_speed_cap_factor * h theta omega` counted
//!    from that velocity.
//!
//! # Outputs per gyration (at the same phase, `phi = 2 pi N`)
//! Height `h(N)` (plate gap); `%Gmm(N) = 100 (V_particles + V_mastic) cos(theta) / (A h(N))` (the
//! volume between the plates in the tilted mould is `A h / cos(theta)`, notes-sgc 1.3);
//! the servo's mean and largest relative force error over the gyration; kinetic, elastic,
//! wall-work and dissipated energies; the inertial number imposed by the gyration
//! `I = theta omega d_c sqrt(rho / P)` and the one of the plate motion `|v_plate| / h d_c sqrt(rho / P)`.
//! `V_mastic = output.mastic_volume_mm3`: 0 reports the packing of the simulated particles (the
//! dissertation's "packing density"); a mix whose mastic lives only in the contact law must give
//! its mastic volume to report %Gmm.
//!
//! # Final state
//! Solid fraction, CN_c and contact probabilities in the central zone ([`crate::measure`]), and the normalised
//! contact-force distribution with its Eq 5.15 fit ([`crate::force_pdf::of_scene`], from dem-core's contact
//! list with the forces of the last step).
//!
//! # Contact laws
//! [`CompactorLaw`] composes the compactor with a dem-core law: linear spring + Coulomb (Table 3.1),
//! Hertz-Mindlin, or Burgers (Table 5.4 mastic, dashpots divided by the speed-up so that the Deborah numbers are
//! the machine's: [`crate::spec::burgers_for_speedup`], notes-sgc 3.3). While loading, the servo's stiffness
//! estimate per plate contact is the law's tangent at the largest radius (Burgers: the Maxwell spring, the largest
//! instantaneous tangent); while gyrating it is dem-core's measured sum. The time step is the builder's
//! (dem-core's critical step times its default safety fraction for the law; clump specimens times
//! `clumps.dt_factor`).
//!
//! # Clump specimens
//! With `spec.clumps`, every coarse particle is a clump ([`crate::clumps`]); the final measures are on particles
//! (free spheres and clumps), the force PDF on member contacts.
//!
//! # Checkpoint and resume
//! A [`Gyrator`] is the whole state of the gyration phase: the dem-core scene, the step counter, the servo's
//! per-gyration accumulators, the records so far, the loaded height (which fixes the pivot, the mould length and
//! the speed cap) and the wall times. [`Gyrator::checkpoint_bytes`] writes it with the dem-core checkpoint;
//! [`Gyrator::from_checkpoint_bytes`] rebuilds the scene from the spec (the cloud is a function of the seed) and
//! restores it, so a resumed run continues bit for bit (test: records and final measures `to_bits`-identical
//! to the uninterrupted run, even on another thread count). [`run`] writes a checkpoint every
//! `output.checkpoint_every` gyrations (atomic replace: temporary file, fsync, rename); preparation and loading
//! are not checkpointed (minutes, against the hours of gyration). Nothing random runs after the cloud.

use crate::error::SgcError;
use crate::kinematics::Gyration;
use crate::measure::{
    coarse_contact_counts, coarse_coordination, contact_probability, contacts_by_overlap, solid_fraction, CentralZone,
};
use crate::servo::{CreepFollower, RamServo};
use crate::spec::{CloudMethod, ContactModel, MaterialSpec, OutputSpec, SgcSpec};
use crate::specimen::{cloud, particles, ParticleSet};
use crate::vec3::{scale, sub, V3};
use dem_core::law::{BurgersLaw, HertzMindlin, LinearCoulomb};
use dem_core::{ContactLaw, Material, Scene, SceneBuilder, SphereSpec, Wall, WallLoad, WallMotion, WallShape};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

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

/// The fewest time steps a gyration may span ([`Gyrator::prepare`] refuses a faster one).
pub const MIN_STEPS_PER_GYRATION: f64 = 200.0;

/// Progress hooks (the CLI shows a progress bar with them).
pub trait Observer {
    /// The run's plan, once its scene is built and before it steps: the time step and each phase with the
    /// steps it is expected to take (0 when unknown: the load ends when the ram seats). Not called on a resume.
    fn plan(&mut self, _dt_s: f64, _phases: &[(&'static str, u64)]) {}
    /// A phase starts; `expected_steps` is 0 when unknown.
    fn phase(&mut self, _name: &str, _expected_steps: u64) {}
    /// Steps done in the current phase (called every 1000 steps).
    fn progress(&mut self, _steps: u64) {}
    /// A gyration finished.
    fn gyration(&mut self, _record: &GyrationRecord) {}
    /// The spheres at the end of a gyration that is a multiple of `output.vtk_every` (after
    /// [`Observer::gyration`]). The default drops it: an observer that writes files (the CLI writes ParaView
    /// `.vtu` files and a `.pvd` series) overrides it, and its error stops the run as [`SgcError::Snapshot`].
    fn snapshot(&mut self, _frame: &crate::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        Ok(())
    }
}

/// An observer that ignores everything.
pub struct Silent;
impl Observer for Silent {}

/// A contact law the compactor can run: how the spec builds it and how the ram servo estimates the stiffness of
/// one sphere-plate contact (its gain is `alpha / (K_c dt)`, [`crate::servo`]).
pub trait CompactorLaw: ContactLaw + Sized {
    /// The spec's name of the law.
    const MODEL: ContactModel;
    /// The law for `spec` (Burgers: the dashpots scaled with the speed-up, see [`MaterialSpec::burgers_params_at`]).
    fn from_spec(spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError>;
    /// Tangent normal stiffness of a plate contact of a sphere of radius `r_m` carrying `f_n`, N/m.
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, f_n: f64) -> f64;
}

impl CompactorLaw for LinearCoulomb {
    const MODEL: ContactModel = ContactModel::LinearCoulomb;
    fn from_spec(spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError> {
        Ok(LinearCoulomb::from_materials(mats, spec.material.poisson_ratio))
    }
    /// `k_n = 2 E r` (R* = r against a wall).
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, _f_n: f64) -> f64 {
        2.0 * m.youngs_modulus_pa * r_m
    }
}

impl CompactorLaw for HertzMindlin {
    const MODEL: ContactModel = ContactModel::HertzMindlin;
    fn from_spec(_spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError> {
        Ok(HertzMindlin::from_materials(mats))
    }
    /// `2 Y* sqrt(r delta)` with `delta = (3 f / (4 Y* sqrt r))^(2/3)` (Hertz, wall of the same material).
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, f_n: f64) -> f64 {
        let ystar = m.youngs_modulus_pa / (1.0 - m.poisson_ratio * m.poisson_ratio) / 2.0;
        let delta = (3.0 * f_n.max(1e-9) / (4.0 * ystar * r_m.sqrt())).powf(2.0 / 3.0);
        2.0 * ystar * (r_m * delta).sqrt()
    }
}

impl CompactorLaw for BurgersLaw {
    const MODEL: ContactModel = ContactModel::Burgers;
    fn from_spec(spec: &SgcSpec, mats: &[Material; 2]) -> Result<Self, SgcError> {
        let p = spec.material.burgers_params_at(spec.gyration.kinematics.speedup);
        BurgersLaw::new(&p, mats).map_err(|e| SgcError::Data { what: "material.burgers", detail: e.to_string() })
    }
    /// The instantaneous tangent of a Burgers contact is at most the Maxwell spring `K_mn = k_mn R_ave`
    /// (notes-sgc 4.1, 5; R_ave = r for a wall contact).
    fn plate_contact_stiffness(m: &MaterialSpec, r_m: f64, _f_n: f64) -> f64 {
        m.burgers_params().normal_per_r()[0] * r_m
    }
}

/// What the final measures of a sphere specimen are made of: the zone's solid fraction, CN_c with its counts, and
/// the coarse and fine contact probabilities (section 3.3.3, gap tolerance 0.02 of the smaller diameter).
type ZoneMeasures = (f64, Option<crate::measure::Coordination>, Vec<u32>, Option<f64>, Option<f64>);

fn zone_measures(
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

/// The aggregate and wall materials of the spec.
fn materials(spec: &SgcSpec) -> [Material; 2] {
    let m = &spec.material;
    let particle = Material {
        density_kg_m3: m.density_kg_m3,
        youngs_modulus_pa: m.youngs_modulus_pa,
        poisson_ratio: m.poisson_ratio,
        friction_coefficient: m.friction_angle_deg.to_radians().tan(),
        restitution: m.restitution,
        rolling_friction: 0.0,
    };
    let wall = Material {
        friction_coefficient: m.wall_friction_angle_deg.unwrap_or(m.friction_angle_deg).to_radians().tan(),
        ..particle
    };
    [particle, wall]
}

/// Runs the compactor described by `spec`: preparation, loading, `spec.gyration.gyrations` gyrations, with a
/// checkpoint every `spec.output.checkpoint_every` gyrations.
pub fn run(spec: &SgcSpec, observer: &mut dyn Observer) -> Result<SgcReport, SgcError> {
    spec.validate()?;
    match spec.material.contact {
        ContactModel::LinearCoulomb => drive(Gyrator::<LinearCoulomb>::prepare(spec, observer)?, spec, observer),
        ContactModel::HertzMindlin => drive(Gyrator::<HertzMindlin>::prepare(spec, observer)?, spec, observer),
        ContactModel::Burgers => drive(Gyrator::<BurgersLaw>::prepare(spec, observer)?, spec, observer),
    }
}

/// Continues a run from the checkpoint `path` written by [`run`] (or [`Gyrator::write_checkpoint`]) with the
/// same spec, up to `spec.gyration.gyrations` (which may exceed the original run's: the run is extended).
/// The per-gyration records and the final measures are bitwise those of the uninterrupted run; only the wall
/// times differ (they add the time spent before the checkpoint).
pub fn resume(spec: &SgcSpec, path: &Path, observer: &mut dyn Observer) -> Result<SgcReport, SgcError> {
    spec.validate()?;
    match spec.material.contact {
        ContactModel::LinearCoulomb => drive(Gyrator::<LinearCoulomb>::resume(spec, path)?, spec, observer),
        ContactModel::HertzMindlin => drive(Gyrator::<HertzMindlin>::resume(spec, path)?, spec, observer),
        ContactModel::Burgers => drive(Gyrator::<BurgersLaw>::resume(spec, path)?, spec, observer),
    }
}

/// Gyrates to `spec.gyration.gyrations`, with checkpoints and snapshots to the observer, then measures.
fn drive<L: CompactorLaw>(mut g: Gyrator<L>, spec: &SgcSpec, obs: &mut dyn Observer) -> Result<SgcReport, SgcError> {
    let n_gyr = spec.gyration.gyrations;
    if g.gyrations_done() > n_gyr {
        return Err(SgcError::Param {
            field: "gyration.gyrations",
            value: f64::from(n_gyr),
            expected: "at least the gyrations already done in the checkpoint",
        });
    }
    let total_steps = (g.gyr.end_of_gyration_s(n_gyr) / g.dt).ceil() as u64;
    obs.phase("gyrate", total_steps);
    let ckpt = spec.output.checkpoint_path(&spec.name);
    // The scene's threads are held as a crew for the whole phase (dem-core `ThreadTeam`): no per-step
    // fork-join and no sleeping thread to wake at each stage. Results do not depend on it.
    let team = g.scene.thread_team();
    team.hold(|| -> Result<(), SgcError> {
        while g.gyrations_done() < n_gyr {
            if let Some(rec) = g.step()? {
                let every = spec.output.checkpoint_every;
                if every > 0 && rec.gyration.is_multiple_of(every) {
                    g.write_checkpoint(&ckpt)?;
                }
                obs.gyration(&rec);
                let every = spec.output.vtk_every;
                if every > 0 && rec.gyration.is_multiple_of(every) {
                    let frame = crate::Snapshot {
                        name: &spec.name,
                        dir: spec.output.snapshot_dir(),
                        gyration: rec.gyration,
                        time_s: g.scene.time_s(),
                        centres: &g.scene.spheres().pos,
                        radii: &g.scene.spheres().radius,
                        coarse: &g.sphere_coarse,
                        particle_of_sphere: g.layout.as_ref().map(|l| l.particle_of_sphere.as_slice()),
                    };
                    obs.snapshot(&frame).map_err(|source| SgcError::Snapshot { gyration: rec.gyration, source })?;
                }
            }
            if g.k.is_multiple_of(1000) {
                obs.progress(g.k);
            }
        }
        Ok(())
    })?;
    g.finish(spec.output.force_pdf)
}

/// What the scene build fixes (a function of the spec alone, so a resumed run rebuilds it identically).
struct Setup {
    set: ParticleSet,
    /// Coarse flag of each sphere of the scene (user order; clump members take their particle's).
    sphere_coarse: Vec<bool>,
    /// Particle of each sphere and the clump count, for a clump specimen.
    layout: Option<ClumpLayout>,
    radius: f64,
    area: f64,
    v_solid: f64,
    r_max: f64,
    bin_h: f64,
    margin: f64,
    ids: WallIds,
    dt: f64,
}

/// Which particle each sphere of a clump specimen belongs to (free spheres first, then the clumps' members).
#[derive(Debug, Clone)]
struct ClumpLayout {
    /// Particle (index into the `ParticleSet`) of each sphere, user order.
    particle_of_sphere: Vec<usize>,
    /// Particle of each free sphere, scene order.
    free_particles: Vec<usize>,
    /// Particle of each clump, scene order.
    clump_particles: Vec<usize>,
}

struct WallIds {
    top: usize,
    mould: usize,
}

fn plate_height(scene: &Scene<impl ContactLaw>, top: usize) -> f64 {
    match scene.walls()[top].shape {
        WallShape::Plane { point_m, .. } => point_m[2],
        WallShape::Cylinder { .. } => f64::NAN,
    }
}

fn stopped<L: ContactLaw>(scene: &Scene<L>) -> Result<(), SgcError> {
    if let Some(s) = scene.stopped() {
        return Err(SgcError::Simulation { time_s: scene.time_s(), reason: s.to_string() });
    }
    Ok(())
}

/// Force of the specimen on the top plate along `+e_z` and the plate's contact stiffness.
fn top_load<L: CompactorLaw>(load: &WallLoad, r_max: f64, m: &MaterialSpec) -> (f64, f64) {
    let f = load.force_n[2];
    let k = if load.contacts > 0 {
        load.contacts as f64 * L::plate_contact_stiffness(m, r_max, f.max(0.0) / load.contacts as f64)
    } else {
        0.0
    };
    (f, k)
}

/// The cloud in the bin and the scene: plates, mould, gravity, the dt of the builder.
fn build<L: CompactorLaw>(spec: &SgcSpec) -> Result<(Scene<L>, Setup), SgcError> {
    if spec.material.contact != L::MODEL {
        return Err(SgcError::Data {
            what: "material.contact",
            detail: format!(
                "the spec asks for {:?}, the compactor was built for {:?}",
                spec.material.contact,
                L::MODEL
            ),
        });
    }
    let mats = materials(spec);
    let law = L::from_spec(spec, &mats)?;
    let set: ParticleSet = particles(&spec.specimen)?;
    let radius = 0.5e-3 * spec.mould.diameter_mm;
    let area = PI * radius * radius;
    let v_solid = set.solid_volume_m3();
    // Clump specimens: every coarse particle a clump of a template scaled to its diameter (crate::clumps).
    let templates = spec.clumps.as_ref().map(crate::clumps::prepare).transpose()?;
    let n = set.radii_m.len();
    let clumped: Vec<bool> = (0..n).map(|i| templates.is_some() && set.is_coarse[i]).collect();
    let placements = match &templates {
        Some(t) => crate::clumps::placements(
            clumped.iter().filter(|&&c| c).count(),
            t.len(),
            spec.seed,
            spec.clumps.as_ref().and_then(|c| c.assignment.as_deref()),
        )?,
        None => Vec::new(),
    };
    // Body-frame members of each particle (a sphere: itself), turned to its orientation.
    let mut bodies: Vec<Vec<(V3, f64)>> = Vec::with_capacity(n);
    {
        let mut k = 0;
        for i in 0..n {
            if clumped[i] {
                let pl = placements[k];
                let t = &templates.as_ref().expect("templates")[pl.template];
                bodies.push(crate::clumps::world_members(t, 2.0 * set.radii_m[i], [0.0; 3], pl.orientation));
                k += 1;
            } else {
                bodies.push(vec![([0.0; 3], set.radii_m[i])]);
            }
        }
    }
    // Largest reach from a particle's centre (its radius, or the clump's bounding radius).
    let r_max =
        bodies.iter().flatten().map(|(c, r)| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() + r).fold(0.0, f64::max);
    if r_max >= radius / 3.0 {
        return Err(SgcError::Param {
            field: "mould.diameter_mm",
            value: spec.mould.diameter_mm,
            expected: "> 6 largest particle radii (a clump's bounding radius)",
        });
    }
    let fraction = spec.preparation.cloud_solid_fraction;
    let (bin_h, centres) = match spec.preparation.cloud {
        CloudMethod::Rsa => {
            let bin_h = (v_solid / (area * fraction)).max(4.0 * r_max);
            let centres = if templates.is_some() {
                crate::clumps::cloud(&bodies, radius, bin_h, spec.seed)?
            } else {
                cloud(&set, radius, bin_h, spec.seed)?
            };
            (bin_h, centres)
        }
        CloudMethod::Cvt => {
            // The fraction is the bounding spheres' (a particle must fit its cell); where some do not, the bin
            // grows (the fraction times 0.8 per try, down to a quarter of the spec's) until all do.
            let v_bound: f64 = bodies.iter().map(|b| 4.0 / 3.0 * PI * crate::cvt_cloud::reach(b).powi(3)).sum();
            let mut tries = 0;
            loop {
                let f = fraction * 0.8f64.powi(tries);
                let bin_h = (v_bound / (area * f)).max(4.0 * r_max);
                match crate::cvt_cloud::cvt_cloud(&bodies, radius, bin_h, spec.seed) {
                    Ok(c) => break (bin_h, c),
                    Err(e) if tries >= CVT_BIN_TRIES => return Err(e),
                    Err(_) => tries += 1,
                }
            }
        }
    };

    let mut b = SceneBuilder::new();
    let mp = b.material(mats[0]);
    let mw = b.material(mats[1]);
    let mut sphere_coarse = Vec::with_capacity(n);
    let mut layout =
        ClumpLayout { particle_of_sphere: Vec::new(), free_particles: Vec::new(), clump_particles: Vec::new() };
    for (i, (x, &r)) in centres.iter().zip(&set.radii_m).enumerate() {
        if !clumped[i] {
            b.sphere(SphereSpec { pos_m: *x, vel_m_s: [0.0; 3], radius_m: r, material: mp });
            sphere_coarse.push(set.is_coarse[i]);
            layout.particle_of_sphere.push(i);
            layout.free_particles.push(i);
        }
    }
    if templates.is_some() {
        for i in 0..n {
            if clumped[i] {
                let members: Vec<(V3, f64)> =
                    bodies[i].iter().map(|(c, r)| (crate::vec3::add(centres[i], *c), *r)).collect();
                for _ in &members {
                    sphere_coarse.push(true);
                    layout.particle_of_sphere.push(i);
                }
                layout.clump_particles.push(i);
                b.clump(dem_core::ClumpSpec { members, vel_m_s: [0.0; 3], material: mp });
            }
        }
        b.clump_quadrature(dem_core::ClumpQuadrature {
            points_per_min_radius: spec.clumps.as_ref().map_or(40, |c| c.quadrature_points_per_min_radius),
        });
    }
    let layout = templates.is_some().then_some(layout);
    let margin = 0.2 * spec.mould.diameter_mm * 1e-3 + 2.0 * r_max;
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]).with_material(mw));
    let ids = WallIds {
        top: b.wall(Wall::plane([0.0, 0.0, bin_h], [0.0, 0.0, -1.0]).with_material(mw)),
        mould: b
            .wall(Wall::cylinder([0.0, 0.0, -margin], [0.0, 0.0, 1.0], radius, bin_h + 2.0 * margin).with_material(mw)),
    };
    b.gravity_m_s2([0.0, 0.0, -GRAVITY])
        .cundall_damping(spec.material.cundall_damping)
        .wall_radius(spec.material.wall_radius)
        .clump_r_ave(spec.material.clump_r_ave)
        .threads(spec.threads)
        .overlap_limit(spec.material.overlap_limit);
    let crit = b.critical_dt(&law).map_err(|e| SgcError::Data { what: "scene", detail: e.to_string() })?;
    let dt = crit.dt_s * crit.default_safety * spec.clumps.as_ref().map_or(1.0, |c| c.dt_factor);
    b.dt_s(dt);
    let scene = b.build(law).map_err(|e| SgcError::Data { what: "scene", detail: e.to_string() })?;
    Ok((scene, Setup { set, sphere_coarse, layout, radius, area, v_solid, r_max, bin_h, margin, ids, dt }))
}

const GRAVITY: f64 = 9.81;
/// Taller bins a CVT cloud may try (each 1/0.8 of the last: the seventh is four times the first).
const CVT_BIN_TRIES: i32 = 6;

/// The fall time `sqrt(2 h / g)` from the top of the bin, s: the settle runs at least this long.
fn fall_time_s(su: &Setup) -> f64 {
    (2.0 * su.bin_h / GRAVITY).sqrt()
}

/// The steps the settle is expected to take: the fall time in steps.
fn expected_settle_steps(su: &Setup) -> u64 {
    (fall_time_s(su) / su.dt) as u64
}

/// Gravity deposition until at rest (module docs, phase 2).
fn settle<L: CompactorLaw>(
    scene: &mut Scene<L>,
    su: &Setup,
    spec: &SgcSpec,
    obs: &mut dyn Observer,
) -> Result<(), SgcError> {
    let n = su.set.radii_m.len();
    let rho = spec.material.density_kg_m3;
    let m_mean = rho * su.v_solid / n as f64;
    let d_mean = 2.0 * su.set.radii_m.iter().sum::<f64>() / n as f64;
    let ke_rest = spec.preparation.rest_kinetic_ratio * n as f64 * m_mean * GRAVITY * d_mean;
    let t_fall = fall_time_s(su);
    let max_settle_steps = (spec.preparation.max_settle_s / su.dt).ceil() as u64;
    obs.phase("settle", expected_settle_steps(su));
    let mut k = 0u64;
    loop {
        let rep = scene.run(100);
        k += 100;
        stopped(scene)?;
        if k.is_multiple_of(1000) {
            obs.progress(k);
        }
        if scene.time_s() > t_fall && rep.kinetic_j < ke_rest {
            return Ok(());
        }
        if k >= max_settle_steps {
            return Err(SgcError::Simulation {
                time_s: scene.time_s(),
                reason: format!(
                    "the cloud did not come to rest within preparation.max_settle_s = {} s (kinetic \
                    energy {:e} J, criterion {:e} J)",
                    spec.preparation.max_settle_s, rep.kinetic_j, ke_rest
                ),
            });
        }
    }
}

/// Seats the ram (module docs, phase 3); returns the loaded height, m.
fn load<L: CompactorLaw>(
    scene: &mut Scene<L>,
    su: &Setup,
    spec: &SgcSpec,
    obs: &mut dyn Observer,
) -> Result<f64, SgcError> {
    let dt = su.dt;
    let (top, r_max) = (su.ids.top, su.r_max);
    let pressure = spec.loading.pressure_kpa * 1e3;
    let servo0 = RamServo::for_pressure(pressure, su.area, spec.loading.gain_factor, 1.0)?;
    let f_t = servo0.target_force_n();
    let top_z = scene.spheres().pos.iter().zip(&scene.spheres().radius).map(|(x, r)| x[2] + r).fold(0.0, f64::max);
    // Move the plate down to just above the highest particle in one step through its prescribed
    // motion (not by editing its shape), so that the engine sees the travel and rebuilds its wall
    // candidate lists.
    let drop = plate_height(scene, top) - (top_z + 0.05 * r_max);
    if let Some(w) = scene.wall_mut(top) {
        w.motion.velocity_m_s = [0.0, 0.0, -drop / dt];
    }
    scene.step();
    stopped(scene)?;
    if let Some(w) = scene.wall_mut(top) {
        w.motion.velocity_m_s = [0.0; 3];
    }
    let k_one = L::plate_contact_stiffness(&spec.material, r_max, 0.02 * f_t);
    let approach = (spec.loading.approach_speed_mm_s * 1e-3).min(RamServo::safe_approach_speed(f_t, k_one, dt, 0.02));
    let servo_load = servo0.with_max_speed(approach)?;
    let hold_steps = (spec.loading.seated_hold_s / dt).ceil() as u64;
    let max_load_steps = (spec.loading.max_load_s / dt).ceil() as u64;
    obs.phase("load", 0);
    let mut k = 0u64;
    let ramp_steps = (spec.loading.load_ramp_s / dt).ceil().max(1.0);
    let (mut win_sum, mut win_n) = (0.0, 0u64);
    loop {
        let load = scene.wall_load(top).unwrap_or_default();
        let (f, kc) = top_load::<L>(&load, r_max, &spec.material);
        let frac = ((k + 1) as f64 / ramp_steps).min(1.0);
        let servo_k = servo_load.with_target(f_t * frac)?;
        if frac >= 1.0 {
            win_sum += servo_load.relative_error(f);
            win_n += 1;
            if win_n >= hold_steps {
                if (win_sum / win_n as f64).abs() < spec.loading.seated_tolerance {
                    return Ok(plate_height(scene, top));
                }
                (win_sum, win_n) = (0.0, 0);
            }
        }
        let v = servo_k.plate_speed(f, kc, dt);
        if let Some(w) = scene.wall_mut(top) {
            w.motion.velocity_m_s = [0.0, 0.0, -v];
        }
        scene.step();
        stopped(scene)?;
        k += 1;
        if k.is_multiple_of(1000) {
            obs.progress(k);
        }
        if k >= max_load_steps {
            return Err(SgcError::Simulation {
                time_s: scene.time_s(),
                reason: format!(
                    "the ram did not seat within loading.max_load_s = {} s (force {f:.4e} N, target {f_t:.4e} N)",
                    spec.loading.max_load_s
                ),
            });
        }
    }
}

/// The mould and plates of a loaded specimen ([`Gyrator::mould`]): the bottom plate is the plane `z = 0`, the top
/// plate a plane with normal `-e_z` at the loaded height, the mould a cylinder of `radius_m` and `length_m` centred
/// on the pivot, which lies on the axis at half the loaded height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MouldGeometry {
    /// Inner radius of the mould, m.
    pub radius_m: f64,
    /// Length of the mould cylinder, m (the loaded height and a margin at each end).
    pub length_m: f64,
    /// Fixed point of the gyration, m.
    pub pivot_m: V3,
    /// Plate gap after loading, before the tilt, m.
    pub loaded_height_m: f64,
    /// Cross-section of the mould, m2.
    pub area_m2: f64,
    /// Volume of the simulated particles, m3.
    pub solid_volume_m3: f64,
    /// Scene index of the bottom plate.
    pub bottom_wall: usize,
    /// Scene index of the top plate (the ram).
    pub top_wall: usize,
    /// Scene index of the mould cylinder.
    pub mould_wall: usize,
}

/// A loaded specimen in the mould, gyrating: the compactor's state between steps.
///
/// [`Gyrator::prepare`] builds, deposits and loads it; [`Gyrator::step`] advances one DEM step of the gyration
/// (kinematics of the mould, ram servo, one `dem-core` step); [`Gyrator::checkpoint_bytes`] /
/// [`Gyrator::from_checkpoint_bytes`] save and restore it at any step, bit for bit; [`Gyrator::finish`] measures
/// the final state. [`run`] and [`resume`] drive it.
pub struct Gyrator<L: CompactorLaw> {
    scene: Scene<L>,
    spec: SgcSpec,
    set: ParticleSet,
    sphere_coarse: Vec<bool>,
    layout: Option<ClumpLayout>,
    ids: WallIds,
    gyr: Gyration,
    servo: RamServo,
    dt: f64,
    h0: f64,
    radius: f64,
    area: f64,
    v_solid: f64,
    mould_len: f64,
    pivot: V3,
    /// Steps done in the gyration phase.
    k: u64,
    /// Number of the gyration being done (1-based).
    next: u32,
    /// Scene step count when the gyration phase started.
    step0: u64,
    records: Vec<GyrationRecord>,
    err_sum: f64,
    err_max: f64,
    err_over: f64,
    speed_sum: f64,
    follower: CreepFollower,
    count: u64,
    times: PhaseTimes,
    /// Gyration and total wall time of the run before it was resumed from a checkpoint, s.
    gyrate_before_s: f64,
    wall_before_s: f64,
    started: Instant,
    gyrate_started: Instant,
}

/// Format 3: the servo's overshoot accumulator and creep follower follow the nine floats, and a length and
/// checksum trailer (`dem_core::checkpoint::seal`) closes the file.
const CKPT_MAGIC: &[u8; 8] = b"AGPKSGC3";

/// Reads a checkpoint's little-endian words.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let s =
            self.b.get(self.at..self.at.saturating_add(n)).ok_or_else(|| format!("truncated at byte {}", self.at))?;
        self.at += n;
        Ok(s)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "truncated".to_string())?))
    }
}

/// The spec with what a resumed run may change cleared (threads, gyration count, name, output files).
fn spec_key(spec: &SgcSpec) -> String {
    let mut s = spec.clone();
    s.name.clear();
    s.threads = 1;
    s.gyration.gyrations = 0;
    s.output = OutputSpec { mastic_volume_mm3: spec.output.mastic_volume_mm3, ..OutputSpec::default() };
    serde_json::to_string(&s).unwrap_or_default()
}

impl<L: CompactorLaw> Gyrator<L> {
    /// Builds the scene, deposits the cloud, seats the ram: ready for the first gyration step.
    pub fn prepare(spec: &SgcSpec, obs: &mut dyn Observer) -> Result<Self, SgcError> {
        spec.validate()?;
        let t0 = Instant::now();
        let (mut scene, su) = build::<L>(spec)?;
        // Refused before the settle and the load, which take most of a short run: a gyration must span enough
        // steps for the tilt to be resolved (a speed-up of 1e6 made it 1.3 steps).
        let period = Gyration::new(&spec.gyration.kinematics, [0.0; 3])?.period_s();
        if period / su.dt < MIN_STEPS_PER_GYRATION {
            return Err(SgcError::Param {
                field: "gyration.speedup",
                value: spec.gyration.kinematics.speedup,
                expected: "a speed-up that leaves at least 200 time steps per gyration",
            });
        }
        let gyrate_steps =
            (Gyration::new(&spec.gyration.kinematics, [0.0; 3])?.end_of_gyration_s(spec.gyration.gyrations) / su.dt)
                .ceil() as u64;
        obs.plan(su.dt, &[("settle", expected_settle_steps(&su)), ("load", 0), ("gyrate", gyrate_steps)]);
        let mut times = PhaseTimes { build_s: t0.elapsed().as_secs_f64(), ..PhaseTimes::default() };
        let t1 = Instant::now();
        settle(&mut scene, &su, spec, obs)?;
        times.settle_s = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let h0 = load(&mut scene, &su, spec, obs)?;
        times.load_s = t2.elapsed().as_secs_f64();
        let step0 = scene.step_count();
        Self::assemble(spec, scene, su, h0, step0, times, t0)
    }

    fn assemble(
        spec: &SgcSpec,
        scene: Scene<L>,
        su: Setup,
        h0: f64,
        step0: u64,
        times: PhaseTimes,
        started: Instant,
    ) -> Result<Self, SgcError> {
        let pivot: V3 = [0.0, 0.0, 0.5 * h0];
        let gyr = Gyration::new(&spec.gyration.kinematics, pivot)?;
        let theta = gyr.internal_angle_rad();
        let omega = gyr.angular_frequency_rad_s();
        let servo =
            RamServo::for_pressure(spec.loading.pressure_kpa * 1e3, su.area, spec.loading.gyration_gain_factor, 1.0)?
                .with_max_speed(spec.loading.gyration_speed_cap_factor * h0 * theta.max(1e-6) * omega)?;
        Ok(Gyrator {
            scene,
            spec: spec.clone(),
            ids: su.ids,
            gyr,
            servo,
            dt: su.dt,
            h0,
            radius: su.radius,
            area: su.area,
            v_solid: su.v_solid,
            mould_len: h0 + 2.0 * su.margin,
            pivot,
            k: 0,
            next: 1,
            step0,
            records: Vec::with_capacity(spec.gyration.gyrations as usize),
            err_sum: 0.0,
            err_max: 0.0,
            err_over: 0.0,
            speed_sum: 0.0,
            follower: CreepFollower::new(spec.loading.creep_filter_steps)?,
            count: 0,
            times,
            gyrate_before_s: 0.0,
            wall_before_s: 0.0,
            started,
            gyrate_started: Instant::now(),
            set: su.set,
            sphere_coarse: su.sphere_coarse,
            layout: su.layout,
        })
    }

    /// One step of the gyration phase; returns the record of a gyration that this step completed.
    pub fn step(&mut self) -> Result<Option<GyrationRecord>, SgcError> {
        let dt = self.dt;
        let t = self.k as f64 * dt;
        let st = self.gyr.state(t);
        let load = self.scene.wall_load(self.ids.top).unwrap_or_default();
        let (f, kc) = (load.force_n[2], load.stiffness_n_m);
        let ls = &self.spec.loading;
        let u = if ls.follow_creep { self.follower.observe(f, kc, dt) } else { 0.0 };
        let v = self.servo.plate_speed_following(f, kc, dt, u, ls.follow_overshoot_bound);
        self.follower.applied(v);
        let (pivot, radius, mould_len) = (self.pivot, self.radius, self.mould_len);
        if let Some(w) = self.scene.wall_mut(self.ids.mould) {
            w.shape = WallShape::Cylinder {
                base_m: sub(pivot, scale(st.axis, 0.5 * mould_len)),
                axis: st.axis,
                radius_m: radius,
                length_m: mould_len,
            };
            w.motion = WallMotion {
                velocity_m_s: [0.0; 3],
                angular_velocity_rad_s: st.angular_velocity_rad_s,
                pivot_m: pivot,
            };
        }
        if let Some(w) = self.scene.wall_mut(self.ids.top) {
            w.motion.velocity_m_s = [0.0, 0.0, -v];
        }
        let rep = self.scene.step();
        stopped(&self.scene)?;
        self.k += 1;
        if t >= self.gyr.tilt_ramp_s() {
            let e = self.servo.relative_error(f);
            self.err_sum += e;
            self.err_max = self.err_max.max(e.abs());
            self.err_over = self.err_over.max(e);
            self.speed_sum += v.abs();
            self.count += 1;
        }
        if (self.k as f64 * dt) < self.gyr.end_of_gyration_s(self.next) {
            return Ok(None);
        }
        let h = plate_height(&self.scene, self.ids.top);
        let en = self.scene.energy();
        let cnt = self.count.max(1) as f64;
        let theta = self.gyr.internal_angle_rad();
        let omega = self.gyr.angular_frequency_rad_s();
        let sqrt_rho_p = (self.spec.material.density_kg_m3 / (self.spec.loading.pressure_kpa * 1e3)).sqrt();
        let d_c = self.set.coarse_diameter_m;
        let v_extra = self.spec.output.mastic_volume_mm3 * 1e-9;
        let rec = GyrationRecord {
            gyration: self.next,
            height_mm: h * 1e3,
            pct_gmm: 100.0 * (self.v_solid + v_extra) * theta.cos() / (self.area * h),
            servo_mean_error: self.err_sum / cnt,
            servo_max_abs_error: self.err_max,
            kinetic_j: en.kinetic_j,
            elastic_j: en.elastic_j,
            wall_work_j: en.wall_work_j,
            dissipated_j: en.dissipated_j,
            inertial_number_gyration: theta * omega * d_c * sqrt_rho_p,
            inertial_number_plate: self.speed_sum / cnt / h * d_c * sqrt_rho_p,
            contacts: rep.contacts,
            servo_max_overshoot: self.err_over,
        };
        self.records.push(rec);
        (self.err_sum, self.err_max, self.err_over, self.speed_sum, self.count) = (0.0, 0.0, 0.0, 0.0, 0);
        self.next += 1;
        Ok(Some(rec))
    }

    /// Gyrations completed.
    pub fn gyrations_done(&self) -> u32 {
        self.next - 1
    }
    /// Records of the gyrations completed.
    pub fn records(&self) -> &[GyrationRecord] {
        &self.records
    }
    /// The DEM scene (read it with any `dem-core` or [`crate::measure`] / [`crate::force_pdf`] function).
    pub fn scene(&self) -> &Scene<L> {
        &self.scene
    }
    /// The DEM scene, mutable: stepping it directly bypasses the mould kinematics and the servo (benchmarks).
    pub fn scene_mut(&mut self) -> &mut Scene<L> {
        &mut self.scene
    }
    /// Height of the top plate above the bottom plate, m.
    pub fn height_m(&self) -> f64 {
        plate_height(&self.scene, self.ids.top)
    }
    /// The time step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt
    }
    /// The mould, the plates and the specimen as the gyration phase uses them (an export to a peer rebuilds the
    /// same scene from these).
    pub fn mould(&self) -> MouldGeometry {
        MouldGeometry {
            radius_m: self.radius,
            length_m: self.mould_len,
            pivot_m: self.pivot,
            loaded_height_m: self.h0,
            area_m2: self.area,
            solid_volume_m3: self.v_solid,
            bottom_wall: 0,
            top_wall: self.ids.top,
            mould_wall: self.ids.mould,
        }
    }
    /// The prescribed motion of the mould (time 0: the start of the tilt, the first step of the gyration phase).
    pub fn kinematics(&self) -> &Gyration {
        &self.gyr
    }
    /// The ram servo of the gyration phase (its target force and speed cap).
    pub fn servo(&self) -> &RamServo {
        &self.servo
    }
    /// Whether each sphere of the scene belongs to a coarse particle (scene order).
    pub fn sphere_coarse(&self) -> &[bool] {
        &self.sphere_coarse
    }

    /// The checkpoint: format `AGPKSGC3`, the spec key (the spec without threads, gyration count, name and
    /// output files, as JSON), the compactor state as raw `f64` bits (loaded height, step counters, servo
    /// accumulators, per-gyration records, wall times), then the `dem-core` checkpoint
    /// (`Scene::checkpoint_bytes`), then the length and checksum of all that (`dem_core::checkpoint::seal`: a
    /// truncated or altered file is refused). Little-endian; tied to this version.
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        let mut w = Vec::with_capacity(1 << 16);
        let u = |w: &mut Vec<u8>, v: u64| w.extend_from_slice(&v.to_le_bytes());
        w.extend_from_slice(CKPT_MAGIC);
        let key = spec_key(&self.spec);
        u(&mut w, key.len() as u64);
        w.extend_from_slice(key.as_bytes());
        let t = self.times;
        let gyrate_s = self.gyrate_before_s + self.gyrate_started.elapsed().as_secs_f64();
        let wall_s = self.wall_before_s + self.started.elapsed().as_secs_f64();
        for v in
            [self.h0, self.err_sum, self.err_max, self.speed_sum, t.build_s, t.settle_s, t.load_s, gyrate_s, wall_s]
        {
            u(&mut w, v.to_bits());
        }
        u(&mut w, self.err_over.to_bits());
        for v in self.follower.to_words() {
            u(&mut w, v);
        }
        for v in [self.k, u64::from(self.next), self.step0, self.count, self.records.len() as u64] {
            u(&mut w, v);
        }
        for r in &self.records {
            for v in r.to_words() {
                u(&mut w, v);
            }
        }
        let dem = self.scene.checkpoint_bytes();
        u(&mut w, dem.len() as u64);
        w.extend_from_slice(&dem);
        dem_core::checkpoint::seal(w)
    }

    /// Writes [`Gyrator::checkpoint_bytes`] atomically (temporary file, fsync, rename).
    pub fn write_checkpoint(&self, path: &Path) -> Result<(), SgcError> {
        dem_core::io::write_atomic(path, &self.checkpoint_bytes())
            .map_err(|e| SgcError::Data { what: "checkpoint", detail: e.to_string() })
    }

    /// Reads a checkpoint file (see [`Gyrator::from_checkpoint_bytes`]).
    pub fn resume(spec: &SgcSpec, path: &Path) -> Result<Self, SgcError> {
        let bytes = std::fs::read(path).map_err(|source| SgcError::Io { path: path.display().to_string(), source })?;
        Self::from_checkpoint_bytes(spec, &bytes, path)
    }

    /// Rebuilds the scene from `spec` (a function of the spec alone) and restores the state of `bytes`; refuses
    /// a checkpoint of another spec (other than threads, gyration count, name and output files), of another
    /// contact law, or a damaged one. `path` names the source in errors.
    pub fn from_checkpoint_bytes(spec: &SgcSpec, bytes: &[u8], path: &Path) -> Result<Self, SgcError> {
        spec.validate()?;
        let t0 = Instant::now();
        let bad = |m: String| SgcError::Data { what: "checkpoint", detail: format!("{}: {m}", path.display()) };
        let magic = bytes.get(..8).unwrap_or(bytes);
        if magic == b"AGPKSGC1".as_slice() || magic == b"AGPKSGC2".as_slice() {
            return Err(bad(
                "an sgc-sim checkpoint of an earlier format (made by another sgc-sim release): rerun".into()
            ));
        }
        if magic != CKPT_MAGIC.as_slice() {
            return Err(bad("not an sgc-sim checkpoint".into()));
        }
        let bytes = dem_core::checkpoint::unseal(bytes).map_err(bad)?;
        let mut r = Reader { b: bytes, at: 8 };
        let key_len = r.u64().map_err(&bad)? as usize;
        let key = r.take(key_len).map_err(&bad)?;
        if key != spec_key(spec).as_bytes() {
            return Err(bad(
                "written for another spec (only threads, gyration.gyrations, name and output files may change)".into(),
            ));
        }
        let mut f = [0.0; 9];
        for x in f.iter_mut() {
            *x = f64::from_bits(r.u64().map_err(&bad)?);
        }
        let err_over = f64::from_bits(r.u64().map_err(&bad)?);
        let mut follower = [0u64; 4];
        for x in follower.iter_mut() {
            *x = r.u64().map_err(&bad)?;
        }
        let mut n = [0u64; 5];
        for x in n.iter_mut() {
            *x = r.u64().map_err(&bad)?;
        }
        if n[4] > (bytes.len() / (8 * GyrationRecord::WORDS)) as u64 {
            return Err(bad("damaged record count".into()));
        }
        let mut records = Vec::with_capacity(n[4] as usize);
        for _ in 0..n[4] {
            let mut words = [0u64; GyrationRecord::WORDS];
            for x in words.iter_mut() {
                *x = r.u64().map_err(&bad)?;
            }
            records.push(GyrationRecord::from_words(&words));
        }
        let dem_len = r.u64().map_err(&bad)? as usize;
        let dem = r.take(dem_len).map_err(&bad)?;
        if r.at != bytes.len() {
            return Err(bad("trailing bytes".into()));
        }
        if n[1] == 0 || n[1] > u64::from(u32::MAX) || records.len() as u64 != n[1] - 1 {
            return Err(bad("inconsistent gyration counters".into()));
        }
        let (mut scene, su) = build::<L>(spec)?;
        scene
            .restore_checkpoint_bytes(dem, path)
            .map_err(|e| SgcError::Data { what: "checkpoint", detail: e.to_string() })?;
        let times = PhaseTimes { build_s: f[4], settle_s: f[5], load_s: f[6], gyrate_s: 0.0 };
        let mut g = Self::assemble(spec, scene, su, f[0], n[2], times, t0)?;
        (g.err_sum, g.err_max, g.speed_sum, g.err_over) = (f[1], f[2], f[3], err_over);
        g.follower.restore_words(follower);
        (g.k, g.next, g.count) = (n[0], n[1] as u32, n[3]);
        g.records = records;
        g.gyrate_before_s = f[7];
        g.wall_before_s = f[8];
        Ok(g)
    }

    /// Measures the final state (module docs) and returns the report.
    pub fn finish(self, with_force_pdf: bool) -> Result<SgcReport, SgcError> {
        let gyrate_s = self.gyrate_before_s + self.gyrate_started.elapsed().as_secs_f64();
        let mut times = self.times;
        times.gyrate_s = gyrate_s;
        let theta = self.gyr.internal_angle_rad();
        let h = plate_height(&self.scene, self.ids.top);
        let pos = self.scene.spheres().pos.clone();
        let radii = self.scene.spheres().radius.clone();
        let set = &self.set;
        let zone = CentralZone::dissertation([0.0, 0.0], self.radius, 0.0, h)?;
        let sphere_pairs = contacts_by_overlap(&pos, &radii, 0.0)?;
        let (zone_sf, coord, coordination_counts, pc, pf) = match &self.layout {
            None => zone_measures(&pos, &radii, &set.is_coarse, &sphere_pairs, &zone)?,
            Some(lay) => {
                // Particles: free spheres and clumps (crate::clumps, "Measures").
                let mut centres = vec![[0.0; 3]; set.radii_m.len()];
                for (k, &i) in lay.free_particles.iter().enumerate() {
                    centres[i] = pos[k];
                }
                if let Some(c) = self.scene.clumps() {
                    for (k, &i) in lay.clump_particles.iter().enumerate() {
                        centres[i] = c.pos[k];
                    }
                }
                let view = crate::clumps::ParticleView {
                    centres,
                    radii_m: set.radii_m.clone(),
                    particle_of_sphere: lay.particle_of_sphere.clone(),
                };
                let pairs = view.particle_pairs(&sphere_pairs);
                let zone_sf = solid_fraction(&view.centres, &view.radii_m, &zone)?.solid_fraction;
                let coord = coarse_coordination(&view.centres, &set.is_coarse, &pairs, &zone).ok();
                let counts = coarse_contact_counts(&view.centres, &set.is_coarse, &pairs, &zone).unwrap_or_default();
                (zone_sf, coord, counts, None, None)
            }
        };
        let measures = FinalMeasures {
            zone_solid_fraction: zone_sf,
            specimen_solid_fraction: self.v_solid * theta.cos() / (self.area * h),
            cn_c: coord.map(|c| c.cn_c),
            coarse_contact_probability: pc,
            fine_contact_probability: pf,
            coarse_in_zone: coord.map_or(0, |c| c.coarse_in_zone),
        };
        let force_pdf = if with_force_pdf { crate::force_pdf::of_scene(&self.scene).ok() } else { None };
        let n = set.radii_m.len();
        let gyration_steps = self.scene.step_count() - self.step0;
        let spec = &self.spec;
        Ok(SgcReport {
            name: spec.name.clone(),
            seed: spec.seed,
            speedup: spec.gyration.kinematics.speedup,
            particles: n,
            coarse_particles: set.coarse_count(),
            spheres: self.sphere_coarse.len(),
            fine_mass_percent: set.fine_mass_percent,
            mould_diameter_mm: spec.mould.diameter_mm,
            dt_s: self.dt,
            steps: self.scene.step_count(),
            gyration_steps,
            gyration_period_s: self.gyr.period_s(),
            loaded_height_mm: self.h0 * 1e3,
            target_ram_force_n: self.servo.target_force_n(),
            gyrations: self.records,
            measures,
            coordination_counts,
            force_pdf,
            wall_time_s: self.wall_before_s + self.started.elapsed().as_secs_f64(),
            phase_times: times,
            particle_steps_per_s: n as f64 * gyration_steps as f64 / gyrate_s.max(1e-9),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CI compaction: 120 spheres in a 9 mm mould (about 3 coarse diameters high), 2 gyrations
    /// at S = 100, about two seconds per run.
    pub(crate) fn tiny_spec() -> SgcSpec {
        SgcSpec::parse(
            r#"
name = "tiny"
seed = 7
[mould]
diameter_mm = 9.0
[specimen]
kind = "binary"
particles = 120
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 30.0
[gyration]
speedup = 100.0
gyrations = 2
"#,
            "tiny",
        )
        .unwrap()
    }

    /// A speed-up that leaves a gyration fewer than 200 steps is refused before the settle (which is most of a
    /// short run), and a linear law with k_t/k_n <= 0 (its Poisson ratio) at validation.
    #[test]
    fn a_gyration_shorter_than_its_steps_and_a_negative_stiffness_ratio_are_refused() {
        let mut s = tiny_spec();
        s.gyration.kinematics.speedup = 1e6;
        let t = Instant::now();
        let e = run(&s, &mut Silent).unwrap_err().to_string();
        assert!(e.contains("gyration.speedup") && e.contains("200"), "{e}");
        assert!(t.elapsed().as_secs_f64() < 5.0, "refused only after {:?}", t.elapsed());
        for nu in [-0.5, 0.0] {
            let mut s = tiny_spec();
            s.material.poisson_ratio = nu;
            let e = s.validate().unwrap_err().to_string();
            assert!(e.contains("material.poisson_ratio"), "{e}");
        }
    }

    /// Every field of a report except the wall times, with floats as bits.
    fn bits(r: &SgcReport) -> Vec<(String, u64)> {
        fn walk(prefix: String, v: &serde_json::Value, out: &mut Vec<(String, u64)>) {
            match v {
                serde_json::Value::Object(m) => {
                    for (k, x) in m {
                        if !matches!(k.as_str(), "wall_time_s" | "phase_times" | "particle_steps_per_s") {
                            walk(format!("{prefix}.{k}"), x, out);
                        }
                    }
                }
                serde_json::Value::Array(a) => {
                    for (k, x) in a.iter().enumerate() {
                        walk(format!("{prefix}[{k}]"), x, out);
                    }
                }
                serde_json::Value::Number(n) => {
                    out.push((prefix, n.as_u64().unwrap_or_else(|| n.as_f64().unwrap_or(f64::NAN).to_bits())))
                }
                serde_json::Value::Bool(b) => out.push((prefix, u64::from(*b))),
                serde_json::Value::Null => out.push((prefix, u64::MAX)),
                serde_json::Value::String(s) => out.push((format!("{prefix}={s}"), 0)),
            }
        }
        let mut out = Vec::new();
        walk(String::new(), &serde_json::to_value(r).unwrap(), &mut out);
        out
    }

    /// Keeps a copy of the checkpoint written after gyration 1 (the observer hears of a gyration after its
    /// checkpoint is on disk), as if the run had been killed then.
    struct KeepFirst {
        from: std::path::PathBuf,
        to: std::path::PathBuf,
        /// Gyration, time, spheres, coarse spheres and particle ids of each snapshot handed over.
        snapshots: Vec<(u32, f64, usize, usize, Vec<usize>)>,
    }
    impl Observer for KeepFirst {
        fn gyration(&mut self, r: &GyrationRecord) {
            eprintln!("{r:?}");
            if r.gyration == 1 {
                std::fs::copy(&self.from, &self.to).unwrap();
            }
        }
        fn snapshot(&mut self, f: &crate::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            assert!(
                f.radii.len() == f.centres.len() && f.coarse.len() == f.centres.len() && f.name.starts_with("tiny")
            );
            let coarse = f.coarse.iter().filter(|&&c| c).count();
            self.snapshots.push((f.gyration, f.time_s, f.centres.len(), coarse, f.particle_ids()));
            Ok(())
        }
    }

    /// An observer whose snapshots fail (a disk that is full).
    struct Refuses;
    impl Observer for Refuses {
        fn snapshot(&mut self, _: &crate::Snapshot) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            Err("no space left".into())
        }
    }

    #[test]
    fn tiny_compaction_is_deterministic_physical_and_resumes_bitwise() {
        let dir = std::env::temp_dir().join(format!("sgc-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (ckpt, ckpt1) = (dir.join("tiny.sgc-checkpoint"), dir.join("tiny-g1.sgc-checkpoint"));
        let mut spec = tiny_spec();
        spec.output.checkpoint_every = 1;
        spec.output.checkpoint_file = Some(ckpt.display().to_string());
        spec.output.vtk_every = 1;
        let mut keep = KeepFirst { from: ckpt.clone(), to: ckpt1.clone(), snapshots: Vec::new() };
        let a = run(&spec, &mut keep).unwrap();
        // A snapshot per gyration, of every sphere, the coarse ones flagged, each sphere its own particle.
        let snaps = &keep.snapshots;
        assert_eq!(snaps.iter().map(|s| s.0).collect::<Vec<_>>(), vec![1, 2]);
        assert!(snaps[0].1 > 0.0 && snaps[1].1 > snaps[0].1, "{:?}", (snaps[0].1, snaps[1].1));
        for s in snaps {
            assert!(s.2 == a.particles && s.3 > 0 && s.3 < s.2, "{} spheres, {} coarse", s.2, s.3);
            assert_eq!(s.4, (0..a.particles).collect::<Vec<_>>());
        }
        // An observer's failed snapshot stops the run, naming the gyration and the observer's reason.
        let e = resume(&spec, &ckpt1, &mut Refuses).unwrap_err().to_string();
        assert!(e.contains("snapshot at gyration 2") && e.contains("no space left"), "{e}");
        eprintln!("{:?} {:?} steps {} dt {}", a.phase_times, a.measures, a.steps, a.dt_s);
        // The run resumed from the checkpoint of gyration 1, on another thread count, is the same run.
        let mut rest = spec.clone();
        rest.threads = 2;
        let b = resume(&rest, &ckpt1, &mut Silent).unwrap();
        assert_eq!(b.gyrations.len(), 2);
        for (x, y) in a.gyrations.iter().zip(&b.gyrations) {
            assert_eq!(x.to_words(), y.to_words(), "{x:?} vs {y:?}");
        }
        let (ba, bb) = (bits(&a), bits(&b));
        assert!(ba.len() > 40 && a.force_pdf.is_some(), "{:?}", a.force_pdf);
        assert_eq!(ba, bb);
        // A checkpoint of another spec, a damaged one, or one asked to shrink the run is refused.
        let mut other = spec.clone();
        other.seed += 1;
        let e = resume(&other, &ckpt1, &mut Silent).unwrap_err().to_string();
        assert!(e.contains("another spec"), "{e}");
        let bytes = std::fs::read(&ckpt1).unwrap();
        let cut = dir.join("cut.sgc-checkpoint");
        std::fs::write(&cut, &bytes[..bytes.len() - 9]).unwrap();
        assert!(resume(&spec, &cut, &mut Silent).is_err());
        let mut shrink = spec.clone();
        shrink.gyration.gyrations = 0;
        assert!(resume(&shrink, &ckpt1, &mut Silent).is_err());
        let mut hertz = spec.clone();
        hertz.material.contact = ContactModel::HertzMindlin;
        assert!(Gyrator::<LinearCoulomb>::resume(&hertz, &ckpt1).is_err());
        // The last checkpoint is that of gyration 2: resuming it gyrates no further and measures the same state.
        assert_eq!(bits(&resume(&spec, &ckpt, &mut Silent).unwrap()), bits(&a));
        std::fs::remove_dir_all(&dir).ok();

        assert_eq!(a.gyrations.len(), 2);
        assert!(a.measures.cn_c.is_some() && a.measures.zone_solid_fraction > 0.3);
        let curve = a.curve().unwrap();
        assert_eq!(curve.gyrations(), &[1, 2]);
        // Heights are finite, positive, non-increasing within 1 % (the specimen can breathe a little).
        let h = a.heights_mm();
        assert!(h.iter().all(|x| x.is_finite() && *x > 0.0 && *x < a.loaded_height_mm * 1.01), "{h:?}");
        // A specimen three particles high in a mould 4.5 coarse diameters wide is dominated by wall
        // effects: its packing lies between 40 % and the FCC limit 74 %.
        for g in &a.gyrations {
            assert!(g.pct_gmm > 40.0 && g.pct_gmm < 74.05, "{g:?}");
            // The ram holds 600 kPa within 1 % on average over each gyration, never 5 % off.
            assert!(g.servo_mean_error.abs() < 0.01 && g.servo_max_abs_error < 0.05, "{g:?}");
            assert!(g.servo_max_overshoot < 0.05, "{g:?}");
            assert!(g.inertial_number_gyration < 2e-3 && g.kinetic_j.is_finite());
        }
        // The target is 600 kPa on the mould's cross-section, and the mean ram force stays within 1 % of it.
        let area_m2 = std::f64::consts::PI * (0.5e-3 * a.mould_diameter_mm).powi(2);
        assert!(
            (a.target_ram_force_n - 600e3 * area_m2).abs() <= 1e-9 * a.target_ram_force_n,
            "{}",
            a.target_ram_force_n
        );
        for f in a.ram_force_n() {
            assert!((f / a.target_ram_force_n - 1.0).abs() < 0.01, "{f}");
        }
    }

    /// The servo in the first gyration: 200 monodisperse 2 mm spheres in a 14 mm mould at the default S = 800 collapse
    /// as the tilt comes in faster than the plate's cap `0.1 h theta omega` (with a proportional servo alone, alpha
    /// 0.5: mean error -2.1 % in gyration 1, max 8 %). With the creep feed-forward the mean force of every gyration,
    /// the first included, is within 1 % and never 5 % above the target.
    #[test]
    fn servo_holds_the_first_gyration_of_a_collapsing_specimen() {
        let spec = SgcSpec::parse(
            r#"
name = "collapse"
seed = 31
[mould]
diameter_mm = 14.0
[specimen]
kind = "binary"
particles = 200
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 0.0
[gyration]
gyrations = 2
[output]
force_pdf = false
"#,
            "collapse",
        )
        .unwrap();
        assert_eq!(spec.gyration.kinematics.speedup, crate::spec::DEFAULT_SPEEDUP);
        let r = run(&spec, &mut Silent).unwrap();
        eprintln!("{:#?}", r.gyrations);
        // The specimen does collapse in gyration 1 (by about 0.3 of the mean overlap per 10 steps at the peak).
        assert!(r.loaded_height_mm - r.gyrations[0].height_mm > 0.05, "{} {:?}", r.loaded_height_mm, r.gyrations);
        for g in &r.gyrations {
            assert!(g.servo_mean_error.abs() < 0.01, "{g:?}");
            assert!(g.servo_max_overshoot < 0.05 && g.servo_max_overshoot <= g.servo_max_abs_error, "{g:?}");
        }
    }

    /// A tiny clump specimen (crate::clumps): 40 coarse particles as clumps of two templates (a 3-sphere rod and a
    /// 4-sphere flat plate) with 20 % spherical fines, one gyration: it deposits, seats and gyrates like a sphere
    /// specimen, the same seed gives the same run bit for bit (also resumed from a checkpoint), and the solid
    /// volume is the gradation's.
    #[test]
    fn a_cvt_cloud_prepares_a_specimen_of_its_own_and_leaves_rsa_specs_unchanged() {
        let mut spec = tiny_spec();
        spec.gyration.gyrations = 1;
        let rsa = run(&spec, &mut Silent).unwrap();
        // The default is not written, so specs and checkpoint keys of RSA runs keep their form.
        assert!(!serde_json::to_string(&spec).unwrap().contains("cloud\""));
        spec.preparation.cloud = CloudMethod::Cvt;
        assert!(serde_json::to_string(&spec).unwrap().contains("\"cloud\":\"cvt\""));
        let a = run(&spec, &mut Silent).unwrap();
        let b = run(&spec, &mut Silent).unwrap();
        assert_eq!(a.pct_gmm()[0].to_bits(), b.pct_gmm()[0].to_bits());
        assert_ne!(a.pct_gmm()[0].to_bits(), rsa.pct_gmm()[0].to_bits());
        let g = a.pct_gmm()[0];
        assert!(g.is_finite() && (40.0..70.0).contains(&g), "{g}");
        assert_eq!(a.particles, rsa.particles);
    }

    #[test]
    fn tiny_clump_specimen_compacts_deterministically() {
        let mut spec = SgcSpec::parse(
            r#"
name = "tiny-clumps"
seed = 5
[mould]
diameter_mm = 12.0
[specimen]
kind = "binary"
particles = 120
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 20.0
[preparation]
rest_kinetic_ratio = 1e-2
[loading]
load_ramp_s = 0.01
[gyration]
speedup = 200.0
gyrations = 1
[[clumps.templates]]
name = "rod"
members = [[-0.6, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 0.5], [0.6, 0.0, 0.0, 0.5]]
[[clumps.templates]]
name = "plate"
members = [[-0.4, -0.4, 0.0, 0.45], [0.4, -0.4, 0.0, 0.45], [-0.4, 0.4, 0.0, 0.45], [0.4, 0.4, 0.0, 0.45]]
"#,
            "tiny-clumps",
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("sgc-clump-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ckpt = dir.join("c.sgc-checkpoint");
        spec.output.checkpoint_every = 1;
        spec.output.checkpoint_file = Some(ckpt.display().to_string());
        spec.output.vtk_every = 1;
        let g = Gyrator::<LinearCoulomb>::prepare(&spec, &mut Silent).unwrap();
        let clumps = g.scene().clumps().map_or(0, |c| c.len());
        let n_coarse = g.set.coarse_count();
        assert!(clumps == n_coarse && clumps > 20, "{clumps} clumps for {n_coarse} coarse");
        // Union volume of the engine's clumps against the gradation's coarse volume (quadrature, 10 points/radius).
        let rho = spec.material.density_kg_m3;
        let v_clumps: f64 = g.scene().clumps().unwrap().mass_kg.iter().sum::<f64>() / rho;
        let v_coarse: f64 =
            g.set.radii_m.iter().zip(&g.set.is_coarse).filter(|x| *x.1).map(|(r, _)| 4.0 / 3.0 * PI * r.powi(3)).sum();
        assert!((v_clumps / v_coarse - 1.0).abs() < 5e-3, "{v_clumps} vs {v_coarse}");
        let mut keep = KeepFirst { from: ckpt.clone(), to: dir.join("c1.sgc-checkpoint"), snapshots: Vec::new() };
        let a = drive(g, &spec, &mut keep).unwrap();
        eprintln!("{:?} {:?} {:?}", a.gyrations, a.measures, a.phase_times);
        // The snapshot's spheres carry their particle: the free spheres first, one each, then the members of each
        // clump in a row (3 or 4 of them), every clump coarse.
        assert_eq!(keep.snapshots.len(), 1);
        let (_, _, spheres, coarse, ids) = &keep.snapshots[0];
        let free = a.particles - n_coarse;
        assert_eq!(ids[..free], (0..a.particles).filter(|i| !ids[free..].contains(i)).collect::<Vec<_>>()[..]);
        let runs: Vec<usize> = ids[free..].chunk_by(|x, y| x == y).map(<[usize]>::len).collect();
        assert!(runs.len() == n_coarse && runs.iter().all(|&m| m == 3 || m == 4), "{runs:?}");
        assert_eq!(*coarse, spheres - free);
        let b = run(&spec, &mut Silent).unwrap();
        assert_eq!(bits(&a), bits(&b));
        // Resuming the checkpoint after the last gyration measures the same state.
        assert_eq!(bits(&resume(&spec, &ckpt, &mut Silent).unwrap()), bits(&a));
        std::fs::remove_dir_all(&dir).ok();
        let r = &a.gyrations[0];
        assert!(r.height_mm > 0.0 && r.height_mm < a.loaded_height_mm * 1.01 && r.pct_gmm > 35.0 && r.pct_gmm < 74.05);
        assert!(r.servo_mean_error.abs() < 0.01 && r.servo_max_overshoot < 0.05, "{r:?}");
        assert!(a.measures.cn_c.is_some() && a.measures.coarse_contact_probability.is_none());
        assert!(a.force_pdf.as_ref().is_some_and(|p| p.contacts > 100));
    }

    /// Table 5.4's Burgers mastic at S = 200 with the Deborah-keeping dashpots, at the builder's dt (0.3 of
    /// sqrt(m / K_mn)): the run stays finite, the ram holds its pressure, and the law in the scene carries the
    /// scaled dashpots.
    #[test]
    fn burgers_compaction_is_finite_at_the_builders_dt() {
        let mut spec = tiny_spec();
        spec.material.contact = ContactModel::Burgers;
        spec.gyration.gyrations = 1;
        spec.gyration.kinematics.speedup = 200.0;
        spec.output.force_pdf = false;
        // The Burgers specimen creeps (Kelvin element, tau_k / S = 4 ms against T_gyr = 20 ms): with the
        // proportional servo alone the plate, capped at 0.1 h theta omega, could not follow in the first gyration
        // (mean -1.24 %, max 3.8 %); the creep feed-forward holds it at the default cap.
        let g = Gyrator::<BurgersLaw>::prepare(&spec, &mut Silent).unwrap();
        let scaled = spec.material.burgers_params_at(200.0);
        assert_eq!(g.scene().law().normal.constants_per_r(), scaled.normal_per_r());
        assert_eq!(scaled.eta_k_pa_s, dem_core::law::BurgersParams::table_5_4_example().eta_k_pa_s / 200.0);
        let r = drive(g, &spec, &mut Silent).unwrap();
        eprintln!("burgers {:?} dt {} steps {}", r.gyrations, r.dt_s, r.steps);
        let rec = &r.gyrations[0];
        assert!(rec.height_mm.is_finite() && rec.height_mm > 0.0 && rec.height_mm < r.loaded_height_mm * 1.01);
        assert!(rec.kinetic_j.is_finite() && rec.elastic_j.is_finite() && rec.pct_gmm > 40.0 && rec.pct_gmm < 74.05);
        assert!(rec.servo_mean_error.abs() < 0.01 && rec.servo_max_abs_error < 0.05, "{rec:?}");
    }
}
