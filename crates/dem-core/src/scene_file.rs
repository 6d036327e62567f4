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
//! clump_r_ave = "member" # burgers with clumps: R_ave from the member spheres, or "clump" (equivalent radii)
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
//! [clumps]                   # optional: rigid clumps of overlapping spheres (with or without [particles])
//! templates = "templates.txt" # `template x y z r` per member sphere, in the template's own frame (m)
//! bodies = "bodies.txt"      # `template x y z qw qx qy qz` per clump: where the template's origin goes (m)
//! material = 0               #   and its orientation (a quaternion, normalised on reading)
//!
//! [[walls]]
//! type = "plane"             # or "cylinder" with base_m, axis, radius_m, length_m
//! point_m = [0.0, 0.0, 0.0]
//! normal = [0.0, 0.0, 1.0]
//!
//! [output]                   # optional
//! dir = "out"
//! vtk_every = 0              # ParaView files (binary VTK XML .vtu/.vtp and a .pvd series) every N steps
//! csv_every = 0
//! checkpoint_every = 0
//! final_cloud = "final.txt"
//!
//! [analysis]                 # optional: box for packing fraction and coordination number
//! box_min_m = [0.006, 0.006, 0.006]
//! box_max_m = [0.012, 0.012, 0.014]
//! ```
//!
//! ## Clump files
//! One line per member sphere in the templates file and one per clump in the bodies file, numbers separated by
//! spaces, tabs or commas; `#` starts a comment. A template is numbered by its first column (0, 1, ... as the user
//! likes, gaps allowed); a body names one. A member's world centre is `x_body + q (x_member)`, its radius the
//! template's: the clump is the template moved rigidly, and dem-core computes its mass and inertia from the union
//! of its members ([`crate::Clumps`]). Example: `fixtures/examples/dem/clumps_in_a_box.toml`.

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
    /// Which radius clump members bring to the Burgers R_ave (`member`, the default, or `clump`).
    #[serde(default)]
    pub clump_r_ave: crate::ClumpRAve,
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
#[derive(Debug, Clone, Default, Deserialize)]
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

/// `[clumps]`: rigid clumps from a templates file and a bodies file (see the module docs).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpsSection {
    /// Templates file (`template x y z r` per member), relative to the scene file.
    pub templates: PathBuf,
    /// Bodies file (`template x y z qw qx qy qz` per clump), relative to the scene file.
    pub bodies: PathBuf,
    /// Material index of every clump.
    #[serde(default)]
    pub material: u16,
}

/// Most member spheres a template may have.
pub const MAX_TEMPLATE_MEMBERS: usize = 10_000;

/// Parses a templates file: `template x y z r` per line, members of a template in file order.
pub fn parse_clump_templates(
    text: &str,
    path: &Path,
) -> Result<std::collections::BTreeMap<u32, Vec<(V3, f64)>>, DemError> {
    let mut out: std::collections::BTreeMap<u32, Vec<(V3, f64)>> = Default::default();
    for (n, v) in numbers(text, path, 5, "template x y z r")? {
        let bad = |m: String| DemError::SceneFile { path: path.to_path_buf(), message: format!("line {n}: {m}") };
        let t = whole(v[0]).ok_or_else(|| bad(format!("template = {} is not a whole number >= 0", v[0])))?;
        if !(v[4].is_finite() && v[4] > 0.0) {
            return Err(bad(format!("r = {} must be > 0", v[4])));
        }
        let members = out.entry(t).or_default();
        if members.len() >= MAX_TEMPLATE_MEMBERS {
            return Err(bad(format!("template {t} has more than {MAX_TEMPLATE_MEMBERS} members")));
        }
        members.push(([v[1], v[2], v[3]], v[4]));
    }
    if out.is_empty() {
        return Err(DemError::SceneFile { path: path.to_path_buf(), message: "no template member in the file".into() });
    }
    Ok(out)
}

/// One clump of a bodies file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpBody {
    /// Template number.
    pub template: u32,
    /// Where the template's origin goes (m).
    pub position_m: V3,
    /// Orientation, a unit quaternion `[w, x, y, z]` (template frame to world).
    pub orientation: crate::math::Quat,
}

/// Parses a bodies file: `template x y z qw qx qy qz` per line; quaternions are normalised (a zero one is
/// refused).
pub fn parse_clump_bodies(text: &str, path: &Path) -> Result<Vec<ClumpBody>, DemError> {
    let mut out = Vec::new();
    for (n, v) in numbers(text, path, 8, "template x y z qw qx qy qz")? {
        let bad = |m: String| DemError::SceneFile { path: path.to_path_buf(), message: format!("line {n}: {m}") };
        let template = whole(v[0]).ok_or_else(|| bad(format!("template = {} is not a whole number >= 0", v[0])))?;
        let q = [v[4], v[5], v[6], v[7]];
        let qn = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(qn.is_finite() && qn > 1e-12) {
            return Err(bad(format!("quaternion {q:?} has no direction (norm {qn})")));
        }
        out.push(ClumpBody { template, position_m: [v[1], v[2], v[3]], orientation: crate::math::quat_normalize(q) });
    }
    if out.is_empty() {
        return Err(DemError::SceneFile { path: path.to_path_buf(), message: "no body in the file".into() });
    }
    Ok(out)
}

fn whole(x: f64) -> Option<u32> {
    (x >= 0.0 && x.fract() == 0.0 && x <= u32::MAX as f64).then_some(x as u32)
}

/// Lines of exactly `k` finite numbers (comments and blank lines skipped), with their line numbers.
fn numbers(text: &str, path: &Path, k: usize, layout: &str) -> Result<Vec<(usize, Vec<f64>)>, DemError> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim().trim_start_matches('\u{feff}');
        if line.is_empty() {
            continue;
        }
        let bad = |m: String| DemError::SceneFile { path: path.to_path_buf(), message: format!("line {}: {m}", i + 1) };
        let words: Vec<&str> = line.split(|c: char| c.is_whitespace() || c == ',').filter(|w| !w.is_empty()).collect();
        if words.len() != k {
            return Err(bad(format!("{} numbers, expected {k} ({layout})", words.len())));
        }
        let mut v = Vec::with_capacity(k);
        for (w, name) in words.iter().zip(layout.split(' ')) {
            let x: f64 = w.parse().map_err(|_| bad(format!("{name} = {w:?} is not a number")))?;
            if !x.is_finite() {
                return Err(bad(format!("{name} = {w} is not finite")));
            }
            v.push(x);
        }
        out.push((i + 1, v));
    }
    Ok(out)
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

impl WallSection {
    /// The wall this section describes (the pivot defaults to the point or the base).
    pub fn wall(&self) -> Wall {
        match *self {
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
            } => Wall::cylinder(base_m, axis, radius_m, length_m).with_material(material).with_motion(WallMotion {
                velocity_m_s,
                angular_velocity_rad_s,
                pivot_m: pivot_m.unwrap_or(base_m),
            }),
        }
    }
}

/// `[output]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output directory, relative to the scene file.
    #[serde(default)]
    pub dir: Option<PathBuf>,
    /// ParaView interval in steps (0: none): `particles_STEP.vtu`, `walls_STEP.vtp` and the series `dem.pvd`.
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
    /// `[particles]` (may be left out when `[clumps]` gives every particle).
    #[serde(default)]
    pub particles: ParticlesSection,
    /// `[clumps]`.
    #[serde(default)]
    pub clumps: Option<ClumpsSection>,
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

    /// The builder this file describes (particles loaded or generated, clumps placed; not yet validated).
    pub fn builder(&self) -> Result<SceneBuilder, DemError> {
        let mut b = self.settings_builder()?;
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
            (None, None) if self.clumps.is_some() => {}
            _ => {
                return Err(self.err(
                    "[particles] needs exactly one of `cloud` or `[particles.generate]` (or leave it out and give \
                     [clumps])"
                        .into(),
                ))
            }
        };
        if let Some(c) = &self.clumps {
            for spec in self.clump_specs(c)? {
                b.clump(spec);
            }
        }
        Ok(b)
    }

    /// The builder of everything but `[particles]` and `[clumps]`: materials, `[simulation]`, walls (the analysis box
    /// checked), for a caller that adds its own spheres and clumps before [`Self::build_from`].
    pub fn settings_builder(&self) -> Result<SceneBuilder, DemError> {
        let s = &self.simulation;
        let mut b = SceneBuilder::new();
        for m in &self.materials {
            b.material(*m);
        }
        b.dt_s(s.dt_s).gravity_m_s2(s.gravity_m_s2).cundall_damping(s.cundall_damping);
        b.threads(s.threads.unwrap_or(1))
            .allow_unsafe_dt(s.allow_unsafe_dt)
            .track_dissipation(s.track_dissipation)
            .wall_radius(s.wall_radius)
            .clump_r_ave(self.contact.clump_r_ave);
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
        for w in &self.walls {
            b.wall(w.wall());
        }
        Ok(b)
    }

    /// The clumps of `[clumps]`: every body's template moved to its place (members in world coordinates).
    pub fn clump_specs(&self, c: &ClumpsSection) -> Result<Vec<crate::scene::ClumpSpec>, DemError> {
        let read = |p: &PathBuf| {
            let path = self.base_dir.join(p);
            std::fs::read_to_string(&path).map(|t| (t, path.clone())).map_err(|e| DemError::io(&path, e))
        };
        let (tt, tp) = read(&c.templates)?;
        let templates = parse_clump_templates(&tt, &tp)?;
        let (bt, bp) = read(&c.bodies)?;
        let bodies = parse_clump_bodies(&bt, &bp)?;
        let mut out = Vec::with_capacity(bodies.len());
        for (k, b) in bodies.iter().enumerate() {
            let members = templates.get(&b.template).ok_or_else(|| DemError::SceneFile {
                path: bp.clone(),
                message: format!(
                    "body {k} names template {}, which {} does not define (it has {:?})",
                    b.template,
                    tp.display(),
                    templates.keys().collect::<Vec<_>>()
                ),
            })?;
            let members = members
                .iter()
                .map(|&(x, r)| (crate::math::add(b.position_m, crate::math::quat_rotate(b.orientation, x)), r))
                .collect();
            out.push(crate::scene::ClumpSpec { members, vel_m_s: [0.0; 3], material: c.material });
        }
        Ok(out)
    }

    /// Builds the scene with the law named in `[contact]`.
    pub fn build(&self) -> Result<AnyScene, DemError> {
        self.build_from(self.builder()?)
    }

    /// Builds the scene of builder `b` (from [`Self::builder`] or [`Self::settings_builder`]) with the law named
    /// in `[contact]` and the file's materials and pairs.
    pub fn build_from(&self, b: SceneBuilder) -> Result<AnyScene, DemError> {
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
    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        each!(self, s => s.time_s())
    }
    /// Why the run stopped, if it did.
    pub fn stopped(&self) -> Option<crate::StopReport> {
        each!(self, s => s.stopped())
    }
    /// The clumps, if any (member indices in user order).
    pub fn clumps(&self) -> Option<&crate::Clumps> {
        each!(self, s => s.clumps())
    }
    /// The sphere-sphere contacts of the last step with their forces, sorted by (i, j) in user order.
    pub fn contact_forces(&self) -> Vec<crate::ContactForce> {
        each!(self, s => s.contact_forces())
    }
    /// The sphere-wall contacts of the last step with their forces.
    pub fn wall_contact_forces(&self) -> Vec<crate::WallContactForce> {
        each!(self, s => s.wall_contact_forces())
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
