//! The TOML scene file of `aggpack dem run` (examples in `fixtures/examples/dem/`).
//!
//! ```toml
//! [simulation]
//! dt_s = 1.184e-5                   # required
//! steps = 50000                     # required
//! gravity_m_s2 = [0.0, 0.0, -9.81]  # required (zeros for none)
//! cundall_damping = 0.0             # required (0 for none)
//! threads = 1                       # optional; results do not depend on it
//! skin_m = 5e-4                     # optional, default a quarter of the smallest diameter
//! dt_safety = 0.35                  # optional, default the law's; in (0, 1]
//! allow_unsafe_dt = false           # optional
//! overlap_limit = 0.25              # optional; in (0, 2], of the smaller radius
//! track_dissipation = false         # optional
//! wall_radius = "half_space"        # optional: R* = r at a wall (LIGGGHTS), or "equal_sphere", R* = r / 2 (YADE)
//!
//! [contact]
//! law = "hertz_mindlin"  # linear_coulomb | frictionless_linear | hertz_mindlin | hertz_mindlin_rolling
//!                        # | frictionless_hertz | burgers
//! kt_over_kn = 0.3       # linear_coulomb only; in (0, 1]
//! # [contact.burgers]    # burgers only: e_agg_pa, nu_agg, nu_mastic, e_m_pa, eta_m_pa_s, e_k_pa, eta_k_pa_s
//!
//! [[materials]]
//! density_kg_m3 = 2600.0
//! youngs_modulus_pa = 5e7
//! poisson_ratio = 0.3
//! friction_coefficient = 0.7
//! restitution = 0.5
//!
//! [[pairs]]                # optional: values for one pair of materials in place of their mean
//! materials = [0, 1]         # (LIGGGHTS peratomtypepair); any of restitution, friction_coefficient,
//! friction_coefficient = 0.3 # rolling_friction
//!
//! [particles]
//! cloud = "cloud_1000.txt"   # x y z r in metres, relative to this file; or [particles.generate]
//! material = 0
//!
//! [[walls]]
//! type = "plane"             # or "cylinder" with base_m, axis, radius_m, length_m
//! point_m = [0.0, 0.0, 0.0]
//! normal = [0.0, 0.0, 1.0]
//!
//! [output]                   # optional
//! dir = "out"
//! vtk_every = 0
//! csv_every = 0
//! checkpoint_every = 0
//! final_cloud = "final.txt"
//!
//! [analysis]                 # optional: box for packing fraction and coordination number
//! box_min_m = [0.006, 0.006, 0.006]
//! box_max_m = [0.012, 0.012, 0.014]
//! ```

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use serde::Deserialize;

use crate::error::DemError;
use crate::law::{
    BurgersLaw, BurgersParams, FrictionlessHertz, FrictionlessLinear, HertzMindlin, HertzMindlinRolling, LinearCoulomb,
};
use crate::math::V3;
use crate::scene::{Scene, SceneBuilder, StepReport};
use crate::walls::{Wall, WallMotion, WallRadius};
use crate::{EnergyReport, Material, PairOverride, Spheres};

/// `[simulation]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Time step (s).
    pub dt_s: f64,
    /// Steps to run.
    pub steps: u64,
    /// Gravity (m/s2).
    pub gravity_m_s2: V3,
    /// Cundall damping in [0, 1).
    pub cundall_damping: f64,
    /// Worker threads.
    #[serde(default)]
    pub threads: Option<usize>,
    /// Verlet skin (m).
    #[serde(default)]
    pub skin_m: Option<f64>,
    /// Admissible fraction of the critical step.
    #[serde(default)]
    pub dt_safety: Option<f64>,
    /// Accept an unsafe dt.
    #[serde(default)]
    pub allow_unsafe_dt: bool,
    /// Overlap stop limit (fraction of the smaller radius).
    #[serde(default)]
    pub overlap_limit: Option<f64>,
    /// Tally damping and friction dissipation.
    #[serde(default)]
    pub track_dissipation: bool,
    /// How walls enter the effective radius (`half_space`, the default, or `equal_sphere`).
    #[serde(default)]
    pub wall_radius: WallRadius,
}

/// `[contact]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// Law name.
    pub law: String,
    /// k_t / k_n of `linear_coulomb`.
    #[serde(default)]
    pub kt_over_kn: Option<f64>,
    /// Burgers parameters of `burgers`.
    #[serde(default)]
    pub burgers: Option<BurgersParams>,
}

/// `[particles.generate]`: random sequential addition of equal spheres in a box.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSection {
    /// Number of spheres.
    pub count: usize,
    /// Radius (m).
    pub radius_m: f64,
    /// Box corner (m).
    pub box_min_m: V3,
    /// Box corner (m).
    pub box_max_m: V3,
    /// Seed of the Pcg64 generator.
    pub seed: u64,
}

/// `[particles]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesSection {
    /// Cloud file (`x y z r`), relative to the scene file.
    #[serde(default)]
    pub cloud: Option<PathBuf>,
    /// Generated spheres.
    #[serde(default)]
    pub generate: Option<GenerateSection>,
    /// Material index.
    #[serde(default)]
    pub material: u16,
}

/// `[[walls]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, tag = "type", rename_all = "lowercase")]
pub enum WallSection {
    /// A plane.
    Plane {
        /// Point (m).
        point_m: V3,
        /// Normal towards the spheres.
        normal: V3,
        /// Material.
        #[serde(default)]
        material: u16,
        /// Velocity (m/s).
        #[serde(default)]
        velocity_m_s: V3,
        /// Angular velocity (rad/s).
        #[serde(default)]
        angular_velocity_rad_s: V3,
        /// Pivot (m); default the point.
        #[serde(default)]
        pivot_m: Option<V3>,
    },
    /// A cylinder's inner surface.
    Cylinder {
        /// Base centre (m).
        base_m: V3,
        /// Axis direction.
        axis: V3,
        /// Radius (m).
        radius_m: f64,
        /// Length (m).
        length_m: f64,
        /// Material.
        #[serde(default)]
        material: u16,
        /// Velocity (m/s).
        #[serde(default)]
        velocity_m_s: V3,
        /// Angular velocity (rad/s).
        #[serde(default)]
        angular_velocity_rad_s: V3,
        /// Pivot (m); default the base.
        #[serde(default)]
        pivot_m: Option<V3>,
    },
}

/// `[output]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output directory, relative to the scene file.
    #[serde(default)]
    pub dir: Option<PathBuf>,
    /// VTK interval in steps (0: none).
    #[serde(default)]
    pub vtk_every: u64,
    /// CSV interval in steps (0: none).
    #[serde(default)]
    pub csv_every: u64,
    /// Checkpoint interval in steps (0: none).
    #[serde(default)]
    pub checkpoint_every: u64,
    /// Final `x y z r` file name in the output directory.
    #[serde(default)]
    pub final_cloud: Option<PathBuf>,
}

/// `[analysis]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSection {
    /// Box corner (m).
    pub box_min_m: V3,
    /// Box corner (m).
    pub box_max_m: V3,
}

/// A parsed scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[simulation]`.
    pub simulation: SimulationSection,
    /// `[contact]`.
    pub contact: ContactSection,
    /// `[[materials]]`.
    pub materials: Vec<Material>,
    /// `[[pairs]]`: values for pairs of materials in place of the mixing rule.
    #[serde(default)]
    pub pairs: Vec<PairOverride>,
    /// `[particles]`.
    pub particles: ParticlesSection,
    /// `[[walls]]`.
    #[serde(default)]
    pub walls: Vec<WallSection>,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSection,
    /// `[analysis]`.
    #[serde(default)]
    pub analysis: Option<AnalysisSection>,
    /// Directory of the file (relative paths resolve against it).
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// The file.
    #[serde(skip)]
    pub path: PathBuf,
}

impl SceneFile {
    /// Parses TOML text; `path` names the file in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Self, DemError> {
        let mut f: SceneFile = toml::from_str(text)
            .map_err(|e| DemError::SceneFile { path: path.to_path_buf(), message: e.to_string() })?;
        f.path = path.to_path_buf();
        f.base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(f)
    }

    /// Reads and parses a scene file.
    pub fn load(path: &Path) -> Result<Self, DemError> {
        let text = std::fs::read_to_string(path).map_err(|e| DemError::io(path, e))?;
        Self::parse(&text, path)
    }

    fn err(&self, message: String) -> DemError {
        DemError::SceneFile { path: self.path.clone(), message }
    }

    /// The builder this file describes (particles loaded or generated; not yet validated).
    pub fn builder(&self) -> Result<SceneBuilder, DemError> {
        let s = &self.simulation;
        let mut b = SceneBuilder::new();
        for m in &self.materials {
            b.material(*m);
        }
        b.dt_s(s.dt_s).gravity_m_s2(s.gravity_m_s2).cundall_damping(s.cundall_damping);
        b.threads(s.threads.unwrap_or(1))
            .allow_unsafe_dt(s.allow_unsafe_dt)
            .track_dissipation(s.track_dissipation)
            .wall_radius(s.wall_radius);
        if let Some(v) = s.skin_m {
            b.skin_m(v);
        }
        if let Some(v) = s.dt_safety {
            b.dt_safety(v);
        }
        if let Some(v) = s.overlap_limit {
            b.overlap_limit(v);
        }
        if let Some(a) = &self.analysis {
            for c in 0..3 {
                let (lo, hi) = (a.box_min_m[c], a.box_max_m[c]);
                if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                    return Err(self.err(format!(
                        "analysis: box_min_m {:?} and box_max_m {:?} must be finite with max > min on every axis",
                        a.box_min_m, a.box_max_m
                    )));
                }
            }
        }
        let p = &self.particles;
        match (&p.cloud, &p.generate) {
            (Some(c), None) => {
                let path = self.base_dir.join(c);
                let cloud = crate::io::read_cloud(&path)?;
                b.cloud(&cloud, p.material);
            }
            (None, Some(g)) => {
                b.cloud(&generate(g).map_err(|m| self.err(format!("particles.generate: {m}")))?, p.material);
            }
            _ => return Err(self.err("[particles] needs exactly one of `cloud` or `[particles.generate]`".into())),
        };
        for w in &self.walls {
            let wall =
                match *w {
                    WallSection::Plane { point_m, normal, material, velocity_m_s, angular_velocity_rad_s, pivot_m } => {
                        Wall::plane(point_m, normal).with_material(material).with_motion(WallMotion {
                            velocity_m_s,
                            angular_velocity_rad_s,
                            pivot_m: pivot_m.unwrap_or(point_m),
                        })
                    }
                    WallSection::Cylinder {
                        base_m,
                        axis,
                        radius_m,
                        length_m,
                        material,
                        velocity_m_s,
                        angular_velocity_rad_s,
                        pivot_m,
                    } => Wall::cylinder(base_m, axis, radius_m, length_m).with_material(material).with_motion(
                        WallMotion { velocity_m_s, angular_velocity_rad_s, pivot_m: pivot_m.unwrap_or(base_m) },
                    ),
                };
            b.wall(wall);
        }
        Ok(b)
    }

    /// Builds the scene with the law named in `[contact]`.
    pub fn build(&self) -> Result<AnyScene, DemError> {
        let b = self.builder()?;
        let m = &self.materials;
        let pr = &self.pairs;
        let c = &self.contact;
        let only = |what: &str, ok: bool| -> Result<(), DemError> {
            if ok {
                Ok(())
            } else {
                Err(self.err(format!("contact.{what} is not used by law {:?}", c.law)))
            }
        };
        if c.law != "burgers" {
            only("burgers", c.burgers.is_none())?;
        }
        if c.law != "linear_coulomb" {
            only("kt_over_kn", c.kt_over_kn.is_none())?;
        }
        Ok(match c.law.as_str() {
            "linear_coulomb" => {
                let r =
                    c.kt_over_kn.ok_or_else(|| self.err("contact.kt_over_kn is required for linear_coulomb".into()))?;
                // The sticking contact's tangential-rotational mode has omega^2 = 3.5 k_t / m (a sphere's
                // 1/m + R^2/I = 3.5/m), the normal one k_n / m: with k_t <= k_n and a safety fraction <= 1 of
                // sqrt(m / k_n), omega dt <= sqrt(3.5) < 2, inside velocity Verlet's limit.
                crate::error::positive("contact.kt_over_kn", r)?;
                crate::error::in_range(
                    "contact.kt_over_kn",
                    r,
                    0.0,
                    1.0,
                    "must be in (0, 1]: the critical step covers the tangential spring only up to k_t = k_n",
                )?;
                AnyScene::LinearCoulomb(b.build(LinearCoulomb::from_materials(m, r).with_pairs(m, pr)?)?)
            }
            "frictionless_linear" => {
                AnyScene::FrictionlessLinear(b.build(FrictionlessLinear::from_materials(m).with_pairs(m, pr)?)?)
            }
            "hertz_mindlin" => AnyScene::HertzMindlin(b.build(HertzMindlin::from_materials(m).with_pairs(m, pr)?)?),
            "hertz_mindlin_rolling" => {
                AnyScene::HertzMindlinRolling(b.build(HertzMindlinRolling::from_materials(m).with_pairs(m, pr)?)?)
            }
            "frictionless_hertz" => {
                AnyScene::FrictionlessHertz(b.build(FrictionlessHertz::from_materials(m).with_pairs(m, pr)?)?)
            }
            "burgers" => {
                let p = c.burgers.ok_or_else(|| self.err("[contact.burgers] is required for law burgers".into()))?;
                AnyScene::Burgers(b.build(BurgersLaw::new(&p, m)?.with_pairs(m, pr)?)?)
            }
            other => {
                return Err(self.err(format!(
                    "contact.law = {other:?} is unknown (linear_coulomb, frictionless_linear, hertz_mindlin, \
                     hertz_mindlin_rolling, frictionless_hertz, burgers)"
                )))
            }
        })
    }
}

/// Spheres a `[particles.generate]` section may ask for. The scene's state takes some hundreds of bytes per
/// sphere (positions, velocities, forces, contacts), so this is a few gigabytes; a larger scene is out of the
/// reach of the generator, and the count is refused before anything is allocated.
pub const MAX_GENERATED_SPHERES: usize = 10_000_000;

/// Tries in a row that find no room, after which random sequential addition gives up: near its jamming limit
/// (about 38 % of the volume for equal spheres) the chance of a free spot falls to nothing, and a box asked
/// for more spheres than it holds would otherwise be tried `1000 * count` times.
pub const GENERATE_MISSES_IN_A_ROW: u64 = 1_000_000;

impl GenerateSection {
    /// Refuses, before anything is allocated, a count above [`MAX_GENERATED_SPHERES`], a radius that is not a
    /// positive number, a box that cannot hold one sphere, is more than 10^15 diameters across, or whose
    /// volume is less than the spheres' (they could not fit whatever the arrangement).
    pub fn check(&self) -> Result<(), String> {
        if self.count > MAX_GENERATED_SPHERES {
            return Err(format!(
                "count = {} is more than the {MAX_GENERATED_SPHERES} spheres the generator makes",
                self.count
            ));
        }
        let r = self.radius_m;
        if !(r.is_finite() && r > 0.0) {
            return Err(format!("radius_m = {r} must be > 0"));
        }
        let span: Vec<f64> = (0..3).map(|c| self.box_max_m[c] - self.box_min_m[c]).collect();
        if span.iter().any(|d| !(d.is_finite() && *d > 2.0 * r)) {
            return Err(format!(
                "box {:?}..{:?} cannot hold a sphere of radius_m = {r}",
                self.box_min_m, self.box_max_m
            ));
        }
        if span.iter().any(|d| d / (2.0 * r) > 1e15) {
            return Err(format!(
                "box {:?}..{:?} is more than 10^15 sphere diameters across (radius_m = {r})",
                self.box_min_m, self.box_max_m
            ));
        }
        let spheres_m3 = self.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let box_m3 = span[0] * span[1] * span[2];
        if spheres_m3 > box_m3 {
            return Err(format!(
                "count = {} spheres of radius_m = {r} ({spheres_m3:e} m3) are more than the box's {box_m3:e} m3: \
                 the box is too full",
                self.count
            ));
        }
        Ok(())
    }
}

/// Random sequential addition of `count` equal spheres, fully inside the box, without overlap. The spheres
/// are binned in a sparse grid of cells one diameter wide (a hash map: a few spheres in a large box take
/// little memory); each candidate is checked against the spheres of its 27 neighbouring cells.
fn generate(g: &GenerateSection) -> Result<Vec<[f64; 4]>, String> {
    g.check()?;
    let r = g.radius_m;
    let lo: Vec<f64> = (0..3).map(|c| g.box_min_m[c] + r).collect();
    let hi: Vec<f64> = (0..3).map(|c| g.box_max_m[c] - r).collect();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(g.seed);
    let edge = 2.0 * r;
    let mut grid: std::collections::HashMap<[u64; 3], Vec<u32>> = std::collections::HashMap::new();
    let mut out: Vec<[f64; 4]> = Vec::with_capacity(g.count.min(1 << 16));
    let max_tries = 1000 * g.count as u64 + 1000;
    let (mut tries, mut misses) = (0u64, 0u64);
    while out.len() < g.count {
        tries += 1;
        if tries > max_tries || misses >= GENERATE_MISSES_IN_A_ROW {
            return Err(format!(
                "placed only {} of {} spheres in {} tries ({misses} in a row without room): the box is too full",
                out.len(),
                g.count,
                tries - 1
            ));
        }
        let p: Vec<f64> = (0..3).map(|c| lo[c] + rng.random::<f64>() * (hi[c] - lo[c])).collect();
        let cell: Vec<u64> = (0..3).map(|c| ((p[c] - lo[c]) / edge) as u64).collect();
        let mut ok = true;
        'o: for z in cell[2].saturating_sub(1)..=cell[2].saturating_add(1) {
            for y in cell[1].saturating_sub(1)..=cell[1].saturating_add(1) {
                for x in cell[0].saturating_sub(1)..=cell[0].saturating_add(1) {
                    for &k in grid.get(&[x, y, z]).into_iter().flatten() {
                        let q = out[k as usize];
                        let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                        if d2 < 4.0 * r * r {
                            ok = false;
                            break 'o;
                        }
                    }
                }
            }
        }
        if ok {
            grid.entry([cell[0], cell[1], cell[2]]).or_default().push(out.len() as u32);
            out.push([p[0], p[1], p[2], r]);
            misses = 0;
        } else {
            misses += 1;
        }
    }
    Ok(out)
}

/// A scene with one of the shipped laws (the only combinations instantiated).
pub enum AnyScene {
    /// Linear spring + Coulomb.
    LinearCoulomb(Scene<LinearCoulomb>),
    /// Linear spring, frictionless.
    FrictionlessLinear(Scene<FrictionlessLinear>),
    /// Hertz-Mindlin.
    HertzMindlin(Scene<HertzMindlin>),
    /// Hertz-Mindlin with rolling resistance.
    HertzMindlinRolling(Scene<HertzMindlinRolling>),
    /// Hertz, frictionless.
    FrictionlessHertz(Scene<FrictionlessHertz>),
    /// Burgers.
    Burgers(Scene<BurgersLaw>),
}

macro_rules! each {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            AnyScene::LinearCoulomb($s) => $e,
            AnyScene::FrictionlessLinear($s) => $e,
            AnyScene::HertzMindlin($s) => $e,
            AnyScene::HertzMindlinRolling($s) => $e,
            AnyScene::FrictionlessHertz($s) => $e,
            AnyScene::Burgers($s) => $e,
        }
    };
}

impl AnyScene {
    /// One step.
    pub fn step(&mut self) -> StepReport {
        each!(self, s => s.step())
    }
    /// Up to `n` steps.
    pub fn run(&mut self, n: u64) -> StepReport {
        each!(self, s => s.run(n))
    }
    /// The spheres.
    pub fn spheres(&self) -> &Spheres {
        each!(self, s => s.spheres())
    }
    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        each!(self, s => s.walls())
    }
    /// Energies.
    pub fn energy(&self) -> EnergyReport {
        each!(self, s => s.energy())
    }
    /// Per-sphere contact counts.
    pub fn contact_counts(&self) -> Vec<u32> {
        each!(self, s => s.contact_counts())
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        each!(self, s => s.step_count())
    }
    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        each!(self, s => s.dt_s())
    }
    /// Worker threads the scene runs on (a request of 0 runs on 1).
    pub fn threads(&self) -> usize {
        each!(self, s => s.threads())
    }
    /// Bytes per neighbour slot.
    pub fn bytes_per_contact(&self) -> usize {
        each!(self, s => s.bytes_per_contact())
    }
    /// Last step report.
    pub fn last_report(&self) -> StepReport {
        each!(self, s => s.last_report())
    }
    /// Law name as in the scene file.
    pub fn law_name(&self) -> &'static str {
        match self {
            AnyScene::LinearCoulomb(_) => "linear_coulomb",
            AnyScene::FrictionlessLinear(_) => "frictionless_linear",
            AnyScene::HertzMindlin(_) => "hertz_mindlin",
            AnyScene::HertzMindlinRolling(_) => "hertz_mindlin_rolling",
            AnyScene::FrictionlessHertz(_) => "frictionless_hertz",
            AnyScene::Burgers(_) => "burgers",
        }
    }
    /// Writes a checkpoint atomically.
    pub fn write_checkpoint(&self, path: &Path) -> Result<(), DemError> {
        each!(self, s => s.write_checkpoint(path))
    }
    /// Restores a checkpoint.
    pub fn restore_checkpoint(&mut self, path: &Path) -> Result<(), DemError> {
        each!(self, s => s.restore_checkpoint(path))
    }
    /// The checkpoint as bytes (see [`Scene::checkpoint_bytes`]).
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        each!(self, s => s.checkpoint_bytes())
    }
    /// Restores a checkpoint given as bytes; `path` only names the source in errors.
    pub fn restore_checkpoint_bytes(&mut self, bytes: &[u8], path: &Path) -> Result<(), DemError> {
        each!(self, s => s.restore_checkpoint_bytes(bytes, path))
    }
}
