//! `SPEC.toml`: one compactor run, every physical choice explicit.
//!
//! Defaults are the dissertation's chapter 3 setting (Table 3.1: linear spring with Coulomb
//! friction, E = 5e7 Pa, nu = 0.3 used as YADE's shear/normal stiffness ratio, rho = 2600 kg/m3,
//! friction angle 35 deg; 600 kPa; 1.16 deg; 25 gyrations) except where the dissertation is silent
//! (restitution 0.5 through a viscous dashpot, no Cundall damping, the mould diameter and the
//! particle count), which are stated in every report. Examples: `fixtures/examples/sgc/`.

use crate::error::SgcError;
use crate::kinematics::GyrationParams;
use dem_core::law::BurgersParams;
use serde::{Deserialize, Serialize};

/// A complete compactor run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SgcSpec {
    /// Name used in reports and file names.
    #[serde(default = "default_name")]
    pub name: String,
    /// Seed of every random process (the cloud).
    #[serde(default)]
    pub seed: u64,
    /// Worker threads of the DEM engine (results do not depend on it).
    #[serde(default = "one")]
    pub threads: usize,
    /// The mould.
    pub mould: MouldSpec,
    /// The aggregate material and contact model.
    #[serde(default)]
    pub material: MaterialSpec,
    /// The specimen.
    pub specimen: SpecimenSpec,
    /// Cloud and gravity deposition.
    #[serde(default)]
    pub preparation: PreparationSpec,
    /// The ram.
    #[serde(default)]
    pub loading: LoadingSpec,
    /// The gyration.
    #[serde(default)]
    pub gyration: GyrationSpec,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
    /// Clump templates for the coarse particles (chapter 5's shape study); `None`: every particle a sphere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clumps: Option<ClumpTemplates>,
}

/// Rigid clumps of overlapping spheres for the coarse particles ([`crate::clumps`]).
///
/// Each coarse particle of the specimen becomes a clump: a template chosen at random (seeded), scaled so that its
/// union volume is that of the particle's sphere (the gradation and the %Gmm keep their volumes), turned to a
/// uniformly random orientation. Fine particles stay spheres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpTemplates {
    /// The templates.
    pub templates: Vec<ClumpTemplate>,
    /// Grid points per smallest member radius of the union-volume quadrature (dem-core's
    /// `ClumpQuadrature`; its default 40 is for single clumps, 10 keeps a few hundred clumps to seconds; the
    /// union volume is then exact to about 1e-3, docs/sgc.md).
    #[serde(default = "default_quadrature")]
    pub quadrature_points_per_min_radius: usize,
    /// The time step of a clump specimen is the builder's (dem-core's per-sphere estimate with the clump's mass
    /// on each member) times this factor: a clump touches through several members at once and turns, which the
    /// per-sphere estimate does not see (Table 5.7's class 2 with 24 members blew up at the builder's step).
    #[serde(default = "default_clump_dt_factor")]
    pub dt_factor: f64,
    /// Template index (0-based into `templates`) of each coarse particle, in the specimen's order (largest
    /// first); `None`: each clump draws its template uniformly. A study that mixes shapes in set proportions
    /// (chapter 5's flat-and-elongated specimens) assigns them here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub assignment: Option<Vec<usize>>,
}

fn default_clump_dt_factor() -> f64 {
    0.5
}

fn default_quadrature() -> usize {
    10
}

/// One clump template: member spheres in the particle's own frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpTemplate {
    /// A label (e.g. the shape class it stands for).
    #[serde(default)]
    pub name: String,
    /// Members `[x, y, z, r]`, any length unit (the template is rescaled to each particle).
    pub members: Vec<[f64; 4]>,
}

fn default_name() -> String {
    "sgc".into()
}
fn one() -> usize {
    1
}

/// The mould (T 312: 150 mm, or 100 mm).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MouldSpec {
    /// Inside diameter, mm.
    pub diameter_mm: f64,
}

/// Contact model between particles (and with the walls).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// Linear spring `k_n = 2 E R*`, `k_t = ratio k_n`, Coulomb friction (YADE FrictPhys; Table 3.1).
    #[default]
    LinearCoulomb,
    /// Hertz-Mindlin with tangential history (LIGGGHTS `hertz tangential history`).
    HertzMindlin,
    /// Burgers visco-elastic contacts (mastic between aggregates; Eqs 5.11-5.12, Table 5.4), normal and shear,
    /// with a Coulomb slider (`dem_core::law::BurgersLaw`). Parameters from `material.burgers` (default: the
    /// Table 5.4 values); with `material.burgers_keep_deborah` (default) both dashpots of both directions are
    /// divided by the speed-up, which keeps every Deborah number `tau / T_gyr` of the machine (notes-sgc 3.3).
    Burgers,
}

/// Aggregate material (Table 3.1 defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialSpec {
    /// Contact model.
    pub contact: ContactModel,
    /// Particle density, kg/m3 (Table 3.1: 2600).
    pub density_kg_m3: f64,
    /// Young's modulus, Pa (Table 3.1: 5e7).
    pub youngs_modulus_pa: f64,
    /// Poisson ratio (Table 3.1: 0.30); for the linear law it is also `k_t / k_n` (YADE's FrictMat).
    pub poisson_ratio: f64,
    /// Friction angle, degrees (Table 3.1: 35); `mu = tan(angle)`.
    pub friction_angle_deg: f64,
    /// Normal restitution of the viscous dashpot (not in the dissertation; 0.5 here).
    pub restitution: f64,
    /// Cundall non-viscous damping (YADE's NewtonIntegrator damping; 0 here, the dissertation is silent).
    pub cundall_damping: f64,
    /// Friction angle of the mould and plates, degrees (lubricated plates of the SGC; default = particles).
    pub wall_friction_angle_deg: Option<f64>,
    /// How the mould and plates enter a contact's effective radius: `half_space` (R* = r, LIGGGHTS's walls; the
    /// default, and every figure in docs/REPRODUCTION.md) or `equal_sphere` (R* = r / 2, YADE's walls: half the
    /// linear law's k_n = 2 E R*), [`dem_core::WallRadius`]. The dissertation does not say what its walls were.
    pub wall_radius: dem_core::WallRadius,
    /// The run stops when an overlap exceeds this fraction of the smaller radius. Table 3.1's soft
    /// E = 5e7 Pa at 600 kPa gives mean overlaps of about 4 % of the radius and strong force chains
    /// of 5-10 times the mean force, so the default is 0.5 (dem-core's own default, 0.25, stops them).
    pub overlap_limit: f64,
    /// Burgers parameters for `contact = "burgers"` (Eqs 5.11-5.12 inputs, Table 5.4 units: Pa, Pa s); `None`
    /// takes the dissertation's Table 5.4 values. Ignored by the other contact models.
    pub burgers: Option<BurgersParams>,
    /// Divide the Burgers dashpots (eta_m, eta_k; both directions) by the speed-up `S`, so that every
    /// relaxation time scales with the gyration period and the Deborah numbers `tau / T_gyr` stay those of
    /// the machine at `S = 1` (notes-sgc 3.3; time-temperature superposition of the whole test). `false` keeps
    /// the dashpots, which makes the mastic `S` times more viscous relative to the gyration.
    pub burgers_keep_deborah: bool,
    /// Which radius a clump member brings to the Burgers R_ave (Eqs 5.11-5.12, [`dem_core::ClumpRAve`]):
    /// `member` (its own sphere radius, the default) or `clump` (its clump's volume-equivalent radius, the
    /// dissertation's "mean radius of the two particles" read with the clump as the particle). Ignored by the
    /// other contact models and by sphere specimens. Left out of the serialised spec at its default, so that
    /// specs, sweep records and checkpoints written before the key existed keep their form.
    #[serde(skip_serializing_if = "is_member")]
    pub clump_r_ave: dem_core::ClumpRAve,
}

fn is_member(r: &dem_core::ClumpRAve) -> bool {
    *r == dem_core::ClumpRAve::Member
}

impl MaterialSpec {
    /// The aggregate and the wall (mould and plates) as dem-core materials: friction coefficients `tan(phi)` of the
    /// friction angles (the wall's is the particles' unless `wall_friction_angle_deg` is set), no rolling friction.
    pub fn materials(&self) -> [dem_core::Material; 2] {
        let particle = dem_core::Material {
            density_kg_m3: self.density_kg_m3,
            youngs_modulus_pa: self.youngs_modulus_pa,
            poisson_ratio: self.poisson_ratio,
            friction_coefficient: self.friction_angle_deg.to_radians().tan(),
            restitution: self.restitution,
            rolling_friction: 0.0,
        };
        let wall = dem_core::Material {
            friction_coefficient: self.wall_friction_angle_deg.unwrap_or(self.friction_angle_deg).to_radians().tan(),
            ..particle
        };
        [particle, wall]
    }

    /// The Burgers parameters before time scaling (`burgers`, or Table 5.4's).
    pub fn burgers_params(&self) -> BurgersParams {
        self.burgers.unwrap_or_else(BurgersParams::table_5_4_example)
    }

    /// The Burgers parameters the scene uses at speed-up `speedup`: [`burgers_for_speedup`] when
    /// `burgers_keep_deborah`, else unchanged.
    pub fn burgers_params_at(&self, speedup: f64) -> BurgersParams {
        let p = self.burgers_params();
        if self.burgers_keep_deborah {
            burgers_for_speedup(&p, speedup)
        } else {
            p
        }
    }
}

/// Burgers parameters for a gyration sped up by `speedup`: both dashpot viscosities divided by `S`, springs
/// unchanged (notes-sgc 3.3). Every relaxation time `tau = C / K` of Eqs 5.11-5.12 (normal and shear, Maxwell and
/// Kelvin) is then `S` times shorter, like the gyration period, so the Deborah numbers of [`deborah_numbers`]
/// are unchanged.
pub fn burgers_for_speedup(p: &BurgersParams, speedup: f64) -> BurgersParams {
    BurgersParams { eta_m_pa_s: p.eta_m_pa_s / speedup, eta_k_pa_s: p.eta_k_pa_s / speedup, ..*p }
}

/// Deborah numbers `tau / T_gyr` of the four Burgers elements for a gyration period `period_s`, from the contact
/// constants of Eqs 5.11-5.12 (`tau = C / K`, independent of R_ave): `[normal Maxwell, normal Kelvin,
/// shear Maxwell, shear Kelvin]`. Table 5.4 at the machine's 2 s: about `[30, 0.22, 40, 0.22]`.
pub fn deborah_numbers(p: &BurgersParams, period_s: f64) -> [f64; 4] {
    let n = p.normal_per_r();
    let s = p.shear_per_r();
    [n[1] / n[0] / period_s, n[3] / n[2] / period_s, s[1] / s[0] / period_s, s[3] / s[2] / period_s]
}

impl Default for MaterialSpec {
    fn default() -> Self {
        MaterialSpec {
            contact: ContactModel::LinearCoulomb,
            density_kg_m3: 2600.0,
            youngs_modulus_pa: 5e7,
            poisson_ratio: 0.3,
            friction_angle_deg: 35.0,
            restitution: 0.5,
            cundall_damping: 0.0,
            wall_friction_angle_deg: None,
            wall_radius: dem_core::WallRadius::HalfSpace,
            overlap_limit: 0.5,
            burgers: None,
            burgers_keep_deborah: true,
            clump_r_ave: dem_core::ClumpRAve::Member,
        }
    }
}

/// The specimen's particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpecimenSpec {
    /// A binary mixture (section 3.3): coarse and fine spheres.
    Binary {
        /// Total number of particles wanted (the counts are rounded per class).
        particles: usize,
        /// Coarse diameter, mm (section 3.3.3 example: 2 mm).
        coarse_diameter_mm: f64,
        /// Size ratio `D_f / D_c` (Table 3.1: 0.10 ... 0.66).
        size_ratio: f64,
        /// Fine mass fraction, % (Table 3.1: 0 ... 100 by 10).
        fine_mass_percent: f64,
    },
    /// Particles from a gradation (section 3.5): counts per sieve fraction by Eq 3.14 (corrected),
    /// each particle of its fraction's mean diameter, sizes below `cutoff_mm` left out.
    Gradation {
        /// Total number of particles wanted (the solid volume is scaled to it).
        particles: usize,
        /// Sieve sizes, mm, descending.
        sieves_mm: Vec<f64>,
        /// Percent passing per sieve.
        percent_passing: Vec<f64>,
        /// Smallest sieve kept (the PCS, or a cost cut-off), mm.
        cutoff_mm: f64,
        /// Particles of at least this diameter are "coarse" for CN_c (the PCS), mm.
        coarse_threshold_mm: f64,
    },
    /// An explicit list of particle diameters (chapter 5's shape study draws them from its size distribution,
    /// Eq 5.9); with `[clumps]` every coarse particle becomes a clump of its diameter's volume.
    Sizes {
        /// Particle diameters, mm (any order; the specimen sorts them largest first).
        diameters_mm: Vec<f64>,
        /// Particles of at least this diameter are "coarse" (for CN_c, and clumps with `[clumps]`), mm.
        coarse_threshold_mm: f64,
    },
}

/// Cloud and deposition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PreparationSpec {
    /// Solid fraction of the non-overlapping cloud in the bin above the mould (with `cloud = "cvt"`, of the
    /// particles' bounding spheres).
    pub cloud_solid_fraction: f64,
    /// How the cloud is made: `rsa` (random sequential addition of the particles themselves, the default) or
    /// `cvt` (section 5.3.2: a constrained tessellation of the bin, one particle in each cell,
    /// [`crate::cvt_cloud`]; where a particle does not fit its cell the bin grows, `cloud_solid_fraction` times
    /// 0.8 per try, at most six times). Left out of the serialised spec at its default, so that older specs and
    /// checkpoints keep their form.
    #[serde(skip_serializing_if = "CloudMethod::is_rsa")]
    pub cloud: CloudMethod,
    /// At rest when the kinetic energy is below `rest_kinetic_ratio * N * m_mean * g * d_mean`.
    pub rest_kinetic_ratio: f64,
    /// Longest deposition allowed, s (simulated); beyond it the run is refused.
    pub max_settle_s: f64,
}

impl Default for PreparationSpec {
    fn default() -> Self {
        PreparationSpec {
            cloud_solid_fraction: 0.2,
            cloud: CloudMethod::Rsa,
            rest_kinetic_ratio: 1e-3,
            max_settle_s: 3.0,
        }
    }
}

/// How the cloud above the mould is made ([`PreparationSpec::cloud`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CloudMethod {
    /// Random sequential addition of the particles (their member spheres) in the bin.
    #[default]
    Rsa,
    /// Section 5.3.2: cells of a power tessellation of the bin whose volumes follow the particles' bounding
    /// spheres, one particle at each cell's centroid.
    Cvt,
}

impl CloudMethod {
    /// Whether this is the default, `rsa`.
    pub fn is_rsa(&self) -> bool {
        *self == CloudMethod::Rsa
    }
}

/// The ram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadingSpec {
    /// Ram pressure, kPa (T 312: 600).
    pub pressure_kpa: f64,
    /// Servo gain factor alpha in (0, 1] (see [`crate::servo`]).
    pub gain_factor: f64,
    /// Speed cap while loading, mm/s (further capped so one contact cannot jump the force by 2 %).
    pub approach_speed_mm_s: f64,
    /// The target force ramps linearly from 0 to the full load over this time, s (the ram of a real
    /// SGC builds up its pressure; a sudden full load on the few top contacts of a loose deposit
    /// overlaps them beyond the engine's limit).
    pub load_ramp_s: f64,
    /// Seated when the mean force error over a window is below this fraction ...
    pub seated_tolerance: f64,
    /// ... the window being this long, s.
    pub seated_hold_s: f64,
    /// Longest loading allowed, s.
    pub max_load_s: f64,
    /// Speed cap during gyration as a fraction of `h theta omega` (notes-sgc 5: 0.1), counted from the
    /// specimen's own motion when `follow_creep` (the ram never moves faster than that relative to the specimen).
    pub gyration_speed_cap_factor: f64,
    /// Servo gain factor alpha during gyration (see [`crate::servo`]; the ram's relaxation time `dt / alpha`
    /// must exceed the ringing of the particles under the plate, docs/sgc.md "Ram servo").
    pub gyration_gain_factor: f64,
    /// Feed the specimen's own measured velocity forward during gyration ([`crate::servo::CreepFollower`]).
    pub follow_creep: bool,
    /// Filter length of the creep estimate, steps.
    pub creep_filter_steps: f64,
    /// The feed-forward is bounded so that a specimen stopping dead could not push the force more than this
    /// fraction above the target ([`crate::servo::RamServo::plate_speed_following`]).
    pub follow_overshoot_bound: f64,
}

impl Default for LoadingSpec {
    fn default() -> Self {
        LoadingSpec {
            pressure_kpa: 600.0,
            gain_factor: 0.5,
            approach_speed_mm_s: 50.0,
            load_ramp_s: 0.05,
            seated_tolerance: 0.01,
            seated_hold_s: 0.01,
            max_load_s: 2.0,
            gyration_speed_cap_factor: 0.1,
            gyration_gain_factor: 0.3,
            follow_creep: true,
            creep_filter_steps: 40.0,
            follow_overshoot_bound: 0.04,
        }
    }
}

/// The keys of a SPEC.toml's `[gyration]` table.
pub const GYRATION_KEYS: [&str; 5] =
    ["internal_angle_deg", "gyrations_per_minute", "speedup", "tilt_ramp_gyrations", "gyrations"];

/// The gyration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GyrationSpec {
    /// Internal angle, rate, speed-up and tilt ramp.
    #[serde(flatten)]
    pub kinematics: GyrationParams,
    /// Number of gyrations (dissertation ch. 3: 25).
    pub gyrations: u32,
}

/// The default speed-up: the largest S whose h(N) differs from the slowest run (S = 12.5) by less than 0.1 mm over 25
/// gyrations, with every slower S too, on `cargo xtask convergence sgc` (1000 spheres of 2 mm, Table 3.1 material,
/// 20 mm mould, 24 mm high). S = 1600 passes that rule by a margin far inside the chaotic floor (the difference of the
/// reference from itself when S changes by 1e-6) and its ram misses the servo target by up to 10 % in a gyration, so
/// the default is S = 800. The imposed inertial number grows with the particle size: specs of larger aggregates state
/// their own S (figures: docs/PERFORMANCE.md, "The speed-up against error").
pub const DEFAULT_SPEEDUP: f64 = 800.0;

/// [`DEFAULT_SPEEDUP`], the speed-up of a SPEC.toml that does not give one.
pub fn default_speedup() -> f64 {
    DEFAULT_SPEEDUP
}

impl Default for GyrationSpec {
    fn default() -> Self {
        GyrationSpec { kinematics: GyrationParams { speedup: DEFAULT_SPEEDUP, ..Default::default() }, gyrations: 25 }
    }
}

/// Outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Mastic (or binder and fines) volume not represented by particles, mm3: added to the solid
    /// volume in %Gmm. 0 (the default) reports the packing of the simulated particles only.
    pub mastic_volume_mm3: f64,
    /// Hand a snapshot of the spheres to the run's observer every this many gyrations (0: none):
    /// `aggpack sgc run` writes each as `<vtk_dir>/<name>_<gyration>.vtu` (binary VTK XML, with `radius_m`,
    /// `coarse` and `particle_id`) and the series `<vtk_dir>/<name>.pvd` for ParaView.
    pub vtk_every: u32,
    /// Folder of the snapshots (default `vtk`).
    pub vtk_dir: Option<String>,
    /// Write a checkpoint every this many gyrations (0: none; CLI `--checkpoint-every`). The file holds the
    /// compactor's state and the dem-core checkpoint, is replaced atomically (temporary file, fsync, rename),
    /// and `aggpack sgc run SPEC --resume FILE` continues the run bit for bit.
    pub checkpoint_every: u32,
    /// The checkpoint file (default `<name>.sgc-checkpoint` in the working directory).
    pub checkpoint_file: Option<String>,
    /// Compute the normalised contact-force distribution (Eq 5.14) and its Eq 5.15 fit on the final state
    /// (default true; it costs one pass over the contacts).
    pub force_pdf: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            mastic_volume_mm3: 0.0,
            vtk_every: 0,
            vtk_dir: None,
            checkpoint_every: 0,
            checkpoint_file: None,
            force_pdf: true,
        }
    }
}

impl OutputSpec {
    /// Where checkpoints of the run named `name` go.
    pub fn checkpoint_path(&self, name: &str) -> std::path::PathBuf {
        self.checkpoint_file.clone().unwrap_or_else(|| format!("{name}.sgc-checkpoint")).into()
    }
    /// The folder the snapshots are asked for in (`vtk_dir`, default `vtk`).
    pub fn snapshot_dir(&self) -> &std::path::Path {
        std::path::Path::new(self.vtk_dir.as_deref().unwrap_or("vtk"))
    }
}

/// Refuses a particle count below 2 or above the most spheres a scene is generated with
/// ([`dem_core::scene_file::MAX_GENERATED_SPHERES`]), before anything is allocated.
fn particle_count(particles: usize) -> Result<(), SgcError> {
    if (2..=dem_core::scene_file::MAX_GENERATED_SPHERES).contains(&particles) {
        return Ok(());
    }
    Err(SgcError::Param { field: "specimen.particles", value: particles as f64, expected: PARTICLES_EXPECTED })
}

/// The range of [`particle_count`], as its error states it (test `particle_limit_is_stated`).
const PARTICLES_EXPECTED: &str = "2 ..= 10000000";

fn positive(field: &'static str, v: f64) -> Result<(), SgcError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SgcError::Param { field, value: v, expected: "finite and > 0" })
    }
}

impl SgcSpec {
    /// Parses a SPEC.toml text; `label` names it in errors.
    pub fn parse(text: &str, label: &str) -> Result<Self, SgcError> {
        let s: SgcSpec = toml::from_str(text).map_err(|e| {
            let mut message = e.to_string();
            // `[gyration]` flattens the kinematics into itself, and serde then names an unknown key without
            // listing the valid ones (as it does for every other section).
            if let Ok(v) = text.parse::<toml::Table>() {
                if let Some(g) = v.get("gyration").and_then(|g| g.as_table()) {
                    if let Some(k) = g.keys().find(|k| !GYRATION_KEYS.contains(&k.as_str())) {
                        message = format!("unknown field `{k}` in [gyration], expected one of {GYRATION_KEYS:?}");
                    }
                }
            }
            SgcError::Parse { path: label.to_string(), message }
        })?;
        s.validate()?;
        Ok(s)
    }

    /// Reads a SPEC.toml file.
    pub fn load(path: &std::path::Path) -> Result<Self, SgcError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SgcError::Io { path: path.display().to_string(), source })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// From a TOML value (a sweep case).
    pub fn from_value(v: toml::Value, label: &str) -> Result<Self, SgcError> {
        let s: SgcSpec = v
            .try_into()
            .map_err(|e: toml::de::Error| SgcError::Parse { path: label.to_string(), message: e.to_string() })?;
        s.validate()?;
        Ok(s)
    }

    /// Checks every field, the kinematics' and the servos' included (they check them again when built), so that
    /// a bad value is refused before the settle and the load, not after them.
    pub fn validate(&self) -> Result<(), SgcError> {
        positive("mould.diameter_mm", self.mould.diameter_mm)?;
        crate::kinematics::Gyration::new(&self.gyration.kinematics, [0.0; 3])?;
        let g = self.loading.gain_factor;
        if !(g.is_finite() && g > 0.0 && g <= 1.0) {
            return Err(SgcError::Param { field: "loading.gain_factor", value: g, expected: "0 < alpha <= 1" });
        }
        let m = &self.material;
        positive("material.density_kg_m3", m.density_kg_m3)?;
        positive("material.youngs_modulus_pa", m.youngs_modulus_pa)?;
        // The linear law reads the Poisson ratio as k_t / k_n (YADE's FrictMat): it must be a positive ratio.
        if m.contact == ContactModel::LinearCoulomb
            && !(m.poisson_ratio.is_finite() && m.poisson_ratio > 0.0 && m.poisson_ratio <= 1.0)
        {
            return Err(SgcError::Param {
                field: "material.poisson_ratio",
                value: m.poisson_ratio,
                expected: "0 < k_t/k_n <= 1 for contact = linear_coulomb",
            });
        }
        if !(m.friction_angle_deg.is_finite() && (0.0..90.0).contains(&m.friction_angle_deg)) {
            return Err(SgcError::Param {
                field: "material.friction_angle_deg",
                value: m.friction_angle_deg,
                expected: "0 <= angle < 90",
            });
        }
        if !(m.overlap_limit.is_finite() && m.overlap_limit > 0.0 && m.overlap_limit <= 1.0) {
            return Err(SgcError::Param {
                field: "material.overlap_limit",
                value: m.overlap_limit,
                expected: "0 < limit <= 1",
            });
        }
        if let Some(w) = m.wall_friction_angle_deg {
            if !(w.is_finite() && (0.0..90.0).contains(&w)) {
                return Err(SgcError::Param {
                    field: "material.wall_friction_angle_deg",
                    value: w,
                    expected: "0 <= angle < 90",
                });
            }
        }
        match &self.specimen {
            SpecimenSpec::Binary { particles, coarse_diameter_mm, size_ratio, fine_mass_percent } => {
                particle_count(*particles)?;
                positive("specimen.coarse_diameter_mm", *coarse_diameter_mm)?;
                if !(size_ratio.is_finite() && *size_ratio >= 0.01 && *size_ratio <= 1.0) {
                    return Err(SgcError::Param {
                        field: "specimen.size_ratio",
                        value: *size_ratio,
                        expected: "0.01 <= D_f/D_c <= 1",
                    });
                }
                if !(fine_mass_percent.is_finite() && (0.0..=100.0).contains(fine_mass_percent)) {
                    return Err(SgcError::Param {
                        field: "specimen.fine_mass_percent",
                        value: *fine_mass_percent,
                        expected: "0 ..= 100",
                    });
                }
                if *coarse_diameter_mm >= self.mould.diameter_mm / 3.0 {
                    return Err(SgcError::Param {
                        field: "specimen.coarse_diameter_mm",
                        value: *coarse_diameter_mm,
                        expected: "< mould.diameter_mm / 3",
                    });
                }
            }
            SpecimenSpec::Gradation { particles, cutoff_mm, coarse_threshold_mm, .. } => {
                particle_count(*particles)?;
                positive("specimen.cutoff_mm", *cutoff_mm)?;
                positive("specimen.coarse_threshold_mm", *coarse_threshold_mm)?;
            }
            SpecimenSpec::Sizes { diameters_mm, coarse_threshold_mm } => {
                if diameters_mm.len() < 2 {
                    return Err(SgcError::Param {
                        field: "specimen.diameters_mm",
                        value: diameters_mm.len() as f64,
                        expected: "at least 2 particles",
                    });
                }
                for d in diameters_mm {
                    positive("specimen.diameters_mm", *d)?;
                    if *d >= self.mould.diameter_mm / 3.0 {
                        return Err(SgcError::Param {
                            field: "specimen.diameters_mm",
                            value: *d,
                            expected: "< mould.diameter_mm / 3",
                        });
                    }
                }
                positive("specimen.coarse_threshold_mm", *coarse_threshold_mm)?;
            }
        }
        let p = &self.preparation;
        if !(p.cloud_solid_fraction.is_finite() && p.cloud_solid_fraction > 0.0 && p.cloud_solid_fraction <= 0.3) {
            return Err(SgcError::Param {
                field: "preparation.cloud_solid_fraction",
                value: p.cloud_solid_fraction,
                expected: "0 < f <= 0.3 (random sequential addition jams above)",
            });
        }
        positive("preparation.rest_kinetic_ratio", p.rest_kinetic_ratio)?;
        positive("preparation.max_settle_s", p.max_settle_s)?;
        let l = &self.loading;
        positive("loading.pressure_kpa", l.pressure_kpa)?;
        positive("loading.approach_speed_mm_s", l.approach_speed_mm_s)?;
        positive("loading.seated_tolerance", l.seated_tolerance)?;
        positive("loading.load_ramp_s", l.load_ramp_s)?;
        positive("loading.seated_hold_s", l.seated_hold_s)?;
        positive("loading.max_load_s", l.max_load_s)?;
        positive("loading.gyration_speed_cap_factor", l.gyration_speed_cap_factor)?;
        if !(l.gyration_gain_factor.is_finite() && l.gyration_gain_factor > 0.0 && l.gyration_gain_factor <= 1.0) {
            return Err(SgcError::Param {
                field: "loading.gyration_gain_factor",
                value: l.gyration_gain_factor,
                expected: "0 < alpha <= 1",
            });
        }
        if !(l.creep_filter_steps.is_finite() && l.creep_filter_steps >= 1.0) {
            return Err(SgcError::Param {
                field: "loading.creep_filter_steps",
                value: l.creep_filter_steps,
                expected: ">= 1",
            });
        }
        if !(l.follow_overshoot_bound.is_finite() && (0.0..=0.05).contains(&l.follow_overshoot_bound)) {
            return Err(SgcError::Param {
                field: "loading.follow_overshoot_bound",
                value: l.follow_overshoot_bound,
                expected: "0 <= b <= 0.05 (the issue's overshoot limit)",
            });
        }
        if !(self.output.mastic_volume_mm3.is_finite() && self.output.mastic_volume_mm3 >= 0.0) {
            return Err(SgcError::Param {
                field: "output.mastic_volume_mm3",
                value: self.output.mastic_volume_mm3,
                expected: ">= 0",
            });
        }
        if m.contact == ContactModel::Burgers {
            m.burgers_params()
                .validate()
                .map_err(|e| SgcError::Data { what: "material.burgers", detail: e.to_string() })?;
        }
        if self.threads == 0 {
            return Err(SgcError::Param { field: "threads", value: 0.0, expected: ">= 1" });
        }
        if let Some(c) = &self.clumps {
            crate::clumps::validate(c)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// notes-sgc 3.3: dividing both dashpots by S keeps every Deborah number tau / T_gyr when the gyration
    /// period is divided by S; not scaling them multiplies each by S.
    #[test]
    fn dashpot_scaling_keeps_the_deborah_numbers() {
        let p = BurgersParams::table_5_4_example();
        let machine = deborah_numbers(&p, 2.0);
        // Table 5.4 at 30 gyrations per minute: Maxwell ~ eta_m / E_m / 2 s ~ 30, Kelvin eta_k / E_k / 2 s ~ 0.22.
        assert!((machine[0] / 30.2 - 1.0).abs() < 0.01 && (machine[1] / 0.2218 - 1.0).abs() < 0.01, "{machine:?}");
        for s in [1.0, 10.0, 50.0, 100.0, 1000.0] {
            let scaled = deborah_numbers(&burgers_for_speedup(&p, s), 2.0 / s);
            for (a, b) in scaled.iter().zip(&machine) {
                assert!((a / b - 1.0).abs() < 1e-14, "S = {s}: {scaled:?} vs {machine:?}");
            }
            let unscaled = deborah_numbers(&p, 2.0 / s);
            assert!((unscaled[1] / machine[1] / s - 1.0).abs() < 1e-14);
        }
        // The spec applies it by default and not when told otherwise; springs never change.
        let mut m = MaterialSpec { contact: ContactModel::Burgers, ..MaterialSpec::default() };
        assert_eq!(m.burgers_params_at(40.0).eta_m_pa_s, p.eta_m_pa_s / 40.0);
        assert_eq!(m.burgers_params_at(40.0).e_m_pa, p.e_m_pa);
        m.burgers_keep_deborah = false;
        assert_eq!(m.burgers_params_at(40.0), p);
    }

    #[test]
    fn clump_r_ave_is_written_only_when_set() {
        let mut m = MaterialSpec::default();
        assert!(!serde_json::to_string(&m).unwrap().contains("clump_r_ave"));
        m.clump_r_ave = dem_core::ClumpRAve::Clump;
        let text = toml::to_string(&m).unwrap();
        assert!(text.contains("clump_r_ave = \"clump\""), "{text}");
        assert_eq!(toml::from_str::<MaterialSpec>(&text).unwrap(), m);
        let e = toml::from_str::<MaterialSpec>("clump_r_ave = \"members\"").unwrap_err().to_string();
        assert!(e.contains("members") && e.contains("clump"), "{e}");
    }

    /// Every example spec of fixtures/examples/sgc (the sweep manifests aside) parses and validates.
    #[test]
    fn example_specs_parse() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/examples/sgc");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if p.extension().is_some_and(|x| x == "toml") && !name.starts_with("sweep") {
                let s = SgcSpec::load(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
                if name.starts_with("burgers") {
                    assert_eq!(s.material.contact, ContactModel::Burgers);
                    assert_eq!(s.material.burgers_params(), BurgersParams::table_5_4_example());
                }
                n += 1;
            }
        }
        assert!(n >= 2, "{n} example specs in {}", dir.display());
    }

    #[test]
    fn burgers_spec_parses_and_refuses_bad_parameters() {
        let text = r#"
[mould]
diameter_mm = 20.0
[material]
contact = "burgers"
[material.burgers]
e_agg_pa = 55e9
nu_agg = 0.3
nu_mastic = 0.5
e_m_pa = 2e7
eta_m_pa_s = 1e9
e_k_pa = 2e7
eta_k_pa_s = 1e7
[specimen]
kind = "binary"
particles = 100
coarse_diameter_mm = 2.0
size_ratio = 0.5
fine_mass_percent = 0.0
"#;
        let s = SgcSpec::parse(text, "t").unwrap();
        assert_eq!(s.material.burgers_params().e_m_pa, 2e7);
        let bad = text.replace("eta_k_pa_s = 1e7", "eta_k_pa_s = -1.0");
        let e = SgcSpec::parse(&bad, "t").unwrap_err().to_string();
        assert!(e.contains("eta_k"), "{e}");
    }

    #[test]
    fn the_wall_radius_convention_is_read() {
        let base = "[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \"binary\"\nparticles = 100\ncoarse_diameter_mm = \
            2.0\nsize_ratio = 0.5\nfine_mass_percent = 0.0\n";
        assert_eq!(SgcSpec::parse(base, "t").unwrap().material.wall_radius, dem_core::WallRadius::HalfSpace);
        let yade = format!("{base}[material]\nwall_radius = \"equal_sphere\"\n");
        assert_eq!(SgcSpec::parse(&yade, "t").unwrap().material.wall_radius, dem_core::WallRadius::EqualSphere);
        let bad = format!("{base}[material]\nwall_radius = \"soft\"\n");
        let e = SgcSpec::parse(&bad, "t").unwrap_err().to_string();
        assert!(e.contains("soft") && e.contains("equal_sphere"), "{e}");
    }

    /// Kinematics and servo values are refused by `validate`, by the spec's field names, before anything runs.
    #[test]
    fn kinematics_and_seating_gain_are_refused_by_validate() {
        let base = "[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \"binary\"\nparticles = 100\ncoarse_diameter_mm = \
            2.0\nsize_ratio = 0.5\nfine_mass_percent = 0.0\n";
        assert!(SgcSpec::parse(base, "t").is_ok());
        // Every listed [gyration] key is one the spec reads.
        let all = "[gyration]\ninternal_angle_deg = 1.16\ngyrations_per_minute = 30.0\nspeedup = \
            800.0\ntilt_ramp_gyrations = 0.25\ngyrations = 3\n";
        assert!(GYRATION_KEYS.iter().all(|k| all.contains(k)));
        assert_eq!(SgcSpec::parse(&format!("{base}{all}"), "t").unwrap().gyration.gyrations, 3);
        for (extra, field) in [
            ("[gyration]\nspeedup = 0.0\n", "gyration.speedup"),
            ("[gyration]\nspeedup = nan\n", "gyration.speedup"),
            ("[gyration]\ninternal_angle_deg = 12.0\n", "gyration.internal_angle_deg"),
            ("[loading]\ngain_factor = 0.0\n", "loading.gain_factor"),
            ("[loading]\ngain_factor = 1.5\n", "loading.gain_factor"),
            ("[gyration]\ngyraton_angle = 1.0\n", "expected one of [\"internal_angle_deg\""),
        ] {
            let e = SgcSpec::parse(&format!("{base}{extra}"), "t").unwrap_err().to_string();
            assert!(e.contains(field), "{extra}: {e}");
        }
    }

    /// A particle count above the generator's limit is refused by `validate`, naming the field and the range
    /// (which is the dem-core constant's), before anything is allocated; the limit itself is accepted.
    #[test]
    fn particle_limit_is_stated() {
        let max = dem_core::scene_file::MAX_GENERATED_SPHERES;
        assert_eq!(PARTICLES_EXPECTED, format!("2 ..= {max}"));
        let spec = |n: usize| {
            format!(
                "[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \"binary\"\nparticles = {n}\n\
                 coarse_diameter_mm = 2.0\nsize_ratio = 0.5\nfine_mass_percent = 0.0\n"
            )
        };
        assert!(SgcSpec::parse(&spec(max), "t").is_ok());
        for n in [1, max + 1, 10_000_000_000_000] {
            let e = SgcSpec::parse(&spec(n), "t").unwrap_err().to_string();
            assert!(e.contains("specimen.particles") && e.contains(PARTICLES_EXPECTED), "{n}: {e}");
        }
    }
}
