//! What both peers' decks are made of: the scene's spheres in atom types, its walls, its law, and the values of
//! every pair of atom types computed from dem-core's definitions.

use crate::{Peer, PeerError};
use dem_core::material::{beta_from_restitution, effective_shear_modulus, effective_youngs_modulus, pair_value};
use dem_core::math::V3;
use dem_core::{AnyScene, Material, PairOverride, PairProperty, SceneFile, Spheres, Wall, WallShape};

/// Most atom types a deck gets (a linear law needs one per radius; beyond this the per-pair tables are too large
/// to be useful, and the scene wants a different law).
pub const MAX_ATOM_TYPES: usize = 256;

/// The contact law in the terms both peers share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Hertz normal with the restitution dashpot and, with `friction`, the Mindlin history spring; `rolling`:
    /// the constant-torque rolling friction (LIGGGHTS `cdt`).
    Hertz {
        /// Tangential history spring with Coulomb cap.
        friction: bool,
        /// Rolling friction.
        rolling: bool,
    },
    /// Linear spring k_n = 2 E R* with the restitution dashpot and, with `friction`, the Cundall-Strack spring
    /// k_t = `kt_over_kn` k_n.
    Linear {
        /// Tangential history spring with Coulomb cap.
        friction: bool,
        /// k_t / k_n.
        kt_over_kn: f64,
    },
}

/// An atom type: spheres of one material (and, for a linear law, one radius), or the walls of one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtomType {
    /// Material index of the scene.
    pub material: u16,
    /// The radius of its spheres (linear laws; `None` for Hertz types and walls).
    pub radius_m: Option<f64>,
    /// A wall type (no atom has it).
    pub wall: bool,
}

/// One sphere as the data files list it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atom {
    /// Atom type index (from 0; the decks write it from 1).
    pub type_index: usize,
    /// Centre (m).
    pub pos_m: V3,
    /// Radius (m).
    pub radius_m: f64,
    /// Density (kg/m3).
    pub density_kg_m3: f64,
    /// Velocity (m/s).
    pub vel_m_s: V3,
    /// Angular velocity (rad/s).
    pub omega_rad_s: V3,
    /// The rigid body (clump) the sphere belongs to, from 1 (`bodies[mol - 1]`); 0 for a free sphere.
    pub mol: u32,
}

/// A clump as LAMMPS's `fix rigid/small ... infile` takes it: dem-core's mass properties (of the union of the
/// members, not their sum) and state, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass (m).
    pub xcm_m: V3,
    /// Inertia tensor about the centre, world frame: `xx yy zz xy xz yz` (kg m2).
    pub inertia_kg_m2: [f64; 6],
    /// Velocity of the centre (m/s).
    pub vcm_m_s: V3,
    /// Angular momentum about the centre (kg m2/s).
    pub ang_mom: V3,
}

/// Linear spring-dashpot values of a pair of atom types.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearPair {
    /// k_n = 2 E R* (N/m).
    pub kn_n_m: f64,
    /// k_t = (k_t/k_n) k_n (N/m).
    pub kt_n_m: f64,
    /// gamma_n = 2 |beta| sqrt(k_n m*) (N s/m).
    pub gamma_n_n_s_m: f64,
    /// gamma_t = 2 |beta| sqrt(k_t m*) (N s/m).
    pub gamma_t_n_s_m: f64,
    /// m* (kg).
    pub m_eff_kg: f64,
}

/// A scene as the peers see it.
#[derive(Debug, Clone)]
pub struct PeerModel {
    /// The law.
    pub law: Law,
    /// Materials of the scene.
    pub materials: Vec<Material>,
    /// `[[pairs]]` of the scene.
    pub pairs: Vec<PairOverride>,
    /// Atom types, spheres' first.
    pub types: Vec<AtomType>,
    /// The spheres.
    pub atoms: Vec<Atom>,
    /// The clumps (the members' atoms name theirs by `mol`); empty for a scene of spheres.
    pub bodies: Vec<RigidBody>,
    /// The walls, each with its type index.
    pub walls: Vec<(Wall, usize)>,
    /// Time step (s).
    pub dt_s: f64,
    /// Steps.
    pub steps: u64,
    /// Gravity (m/s2).
    pub gravity_m_s2: V3,
    /// Neighbour skin (m).
    pub skin_m: f64,
    /// R* / r at a wall.
    pub wall_radius_factor: f64,
    /// Simulation box (m): the spheres and walls with a margin, and the walls' travel over the run.
    pub box_lo_m: V3,
    /// Upper corner (m).
    pub box_hi_m: V3,
    /// The scene file.
    pub source: String,
}

/// What a model is built from.
pub(crate) struct Parts<'a> {
    pub(crate) law: Law,
    pub(crate) materials: Vec<Material>,
    pub(crate) pairs: Vec<PairOverride>,
    pub(crate) spheres: &'a Spheres,
    pub(crate) walls: &'a [Wall],
    pub(crate) dt_s: f64,
    pub(crate) steps: u64,
    pub(crate) gravity_m_s2: V3,
    pub(crate) skin_m: Option<f64>,
    pub(crate) wall_radius_factor: f64,
    pub(crate) source: String,
}

pub(crate) fn unsupported(peer: Peer, what: impl Into<String>, why: impl Into<String>) -> PeerError {
    PeerError::Unsupported { peer: peer.name(), what: what.into(), why: why.into() }
}

impl PeerModel {
    /// The model of a scene file and its built scene (the scene's validation has run). Refuses, naming the
    /// field, what `peer` cannot express: Burgers contacts, Cundall damping, clumps.
    pub fn from_scene(file: &SceneFile, scene: &AnyScene, peer: Peer) -> Result<Self, PeerError> {
        let sim = &file.simulation;
        let law = match scene.law_name() {
            "hertz_mindlin" => Law::Hertz { friction: true, rolling: false },
            "frictionless_hertz" => Law::Hertz { friction: false, rolling: false },
            "hertz_mindlin_rolling" => Law::Hertz { friction: true, rolling: true },
            "linear_coulomb" => Law::Linear { friction: true, kt_over_kn: file.contact.kt_over_kn.unwrap_or(0.0) },
            "frictionless_linear" => Law::Linear { friction: false, kt_over_kn: 0.0 },
            other => {
                return Err(unsupported(
                    peer,
                    format!("contact.law = {other:?}"),
                    "neither LIGGGHTS nor LAMMPS has a Burgers visco-elastic contact model",
                ))
            }
        };
        if peer == Peer::Lammps && matches!(law, Law::Hertz { rolling: true, .. }) {
            return Err(unsupported(
                peer,
                "contact.law = \"hertz_mindlin_rolling\"",
                "LAMMPS's rolling resistance is a spring-dashpot-slider (`rolling sds`), not the constant torque of \
                 LIGGGHTS's `cdt` that dem-core implements; export to liggghts instead",
            ));
        }
        if sim.cundall_damping != 0.0 {
            return Err(unsupported(
                peer,
                format!("simulation.cundall_damping = {}", sim.cundall_damping),
                "the peers have no Cundall (YADE local) damping; set it to 0 or keep the scene on dem-core",
            ));
        }
        if file.clumps.is_some() && peer == Peer::Liggghts {
            return Err(unsupported(
                peer,
                "[clumps]",
                "LIGGGHTS-PUBLIC places multisphere bodies only through its random insertion (`fix insert/*`), not \
                 at the scene's positions and orientations; export the clumps to lammps (`fix rigid/small`)",
            ));
        }
        let mut model = PeerModel::from_parts(
            peer,
            Parts {
                law,
                materials: file.materials.clone(),
                pairs: file.pairs.clone(),
                spheres: scene.spheres(),
                walls: scene.walls(),
                dt_s: sim.dt_s,
                steps: sim.steps,
                gravity_m_s2: sim.gravity_m_s2,
                skin_m: sim.skin_m,
                wall_radius_factor: sim.wall_radius.factor(),
                source: file
                    .path
                    .file_name()
                    .map_or_else(|| file.path.display().to_string(), |n| n.to_string_lossy().into_owned()),
            },
        )?;
        if let Some(c) = scene.clumps() {
            model.add_bodies(c)?;
        }
        Ok(model)
    }

    /// Adds dem-core's clumps as rigid bodies: each member's atom names its body, and the members' densities are
    /// scaled so that they sum to the clump's mass (the peer applies gravity per atom and sums it on the body;
    /// overlapping members would otherwise count their overlap twice).
    fn add_bodies(&mut self, c: &dem_core::Clumps) -> Result<(), PeerError> {
        let sphere_mass = |a: &Atom| a.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * a.radius_m.powi(3);
        for k in 0..c.len() {
            let members = &c.members[c.member_start[k] as usize..c.member_start[k + 1] as usize];
            let raw: f64 = members.iter().map(|&i| sphere_mass(&self.atoms[i as usize])).sum();
            if !(raw > 0.0 && c.mass_kg[k] > 0.0) {
                return Err(PeerError::Input {
                    what: format!("clump {k}"),
                    message: format!("mass {} kg of members {raw} kg", c.mass_kg[k]),
                });
            }
            let scale = c.mass_kg[k] / raw;
            for &i in members {
                let a = &mut self.atoms[i as usize];
                a.density_kg_m3 *= scale;
                a.mol = k as u32 + 1;
            }
            // I_world = R diag(I_principal) R^T, R the orientation (body to world).
            let q = c.orientation[k];
            let axes: [V3; 3] = std::array::from_fn(|d| {
                let mut e = [0.0; 3];
                e[d] = 1.0;
                dem_core::math::quat_rotate(q, e)
            });
            let ip = c.principal_kg_m2[k];
            let t = |a: usize, b: usize| (0..3).map(|d| ip[d] * axes[d][a] * axes[d][b]).sum::<f64>();
            self.bodies.push(RigidBody {
                mass_kg: c.mass_kg[k],
                xcm_m: c.pos[k],
                inertia_kg_m2: [t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2), t(1, 2)],
                vcm_m_s: c.vel[k],
                ang_mom: c.ang_mom[k],
            });
        }
        Ok(())
    }

    /// The model of spheres and walls with their law and materials (a scene file's, or a compactor's).
    pub(crate) fn from_parts(peer: Peer, p: Parts<'_>) -> Result<Self, PeerError> {
        let law = p.law;
        let sp = p.spheres;
        if sp.is_empty() {
            return Err(PeerError::Input { what: "particles".into(), message: "the scene has no sphere".into() });
        }
        // Atom types of the spheres.
        let mut types: Vec<AtomType> = Vec::new();
        let mut atoms = Vec::with_capacity(sp.len());
        for i in 0..sp.len() {
            let t = AtomType {
                material: sp.material[i],
                radius_m: matches!(law, Law::Linear { .. }).then_some(sp.radius[i]),
                wall: false,
            };
            let k = match types.iter().position(|u| *u == t) {
                Some(k) => k,
                None => {
                    if types.len() >= MAX_ATOM_TYPES {
                        return Err(unsupported(
                            peer,
                            format!("a linear contact law with more than {MAX_ATOM_TYPES} radii"),
                            "a linear spring takes one k_n per pair of atom types, so each radius needs its own type",
                        ));
                    }
                    types.push(t);
                    types.len() - 1
                }
            };
            let material = p.materials.get(sp.material[i] as usize).ok_or_else(|| PeerError::Input {
                what: "particles.material".into(),
                message: format!("{} is not a material", sp.material[i]),
            })?;
            atoms.push(Atom {
                type_index: k,
                pos_m: sp.pos[i],
                radius_m: sp.radius[i],
                density_kg_m3: material.density_kg_m3,
                vel_m_s: sp.vel[i],
                omega_rad_s: sp.omega[i],
                mol: 0,
            });
        }
        // One wall type per wall material, after the sphere types.
        let mut walls = Vec::new();
        for w in p.walls {
            let t = AtomType { material: w.material, radius_m: None, wall: true };
            let k = match types.iter().position(|u| *u == t) {
                Some(k) => k,
                None => {
                    types.push(t);
                    types.len() - 1
                }
            };
            walls.push((*w, k));
        }
        let r_min = sp.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let (box_lo_m, box_hi_m) = bounding_box(&atoms, p.walls, p.dt_s * p.steps as f64);
        Ok(PeerModel {
            law,
            materials: p.materials,
            pairs: p.pairs,
            types,
            atoms,
            bodies: Vec::new(),
            walls,
            dt_s: p.dt_s,
            steps: p.steps,
            gravity_m_s2: p.gravity_m_s2,
            skin_m: p.skin_m.unwrap_or(0.5 * r_min),
            wall_radius_factor: p.wall_radius_factor,
            box_lo_m,
            box_hi_m,
            source: p.source,
        })
    }

    /// Number of sphere types (the first ones).
    pub fn sphere_types(&self) -> usize {
        self.types.iter().filter(|t| !t.wall).count()
    }

    fn material(&self, t: usize) -> &Material {
        &self.materials[self.types[t].material as usize]
    }

    /// The pair value of a property for two atom types (the override of their materials or the mean).
    pub fn pair(&self, prop: PairProperty, a: usize, b: usize) -> f64 {
        pair_value(&self.materials, &self.pairs, prop, self.types[a].material as usize, self.types[b].material as usize)
    }

    /// Friction of a type pair as the law uses it (0 for frictionless laws).
    pub fn friction(&self, a: usize, b: usize) -> f64 {
        match self.law {
            Law::Hertz { friction: false, .. } | Law::Linear { friction: false, .. } => 0.0,
            _ => self.pair(PairProperty::Friction, a, b),
        }
    }

    /// Y* and G* of a type pair (Pa).
    pub fn hertz_moduli(&self, a: usize, b: usize) -> (f64, f64) {
        let (ma, mb) = (self.material(a), self.material(b));
        (effective_youngs_modulus(ma, mb), effective_shear_modulus(ma, mb))
    }

    /// Linear spring-dashpot values of a type pair, from dem-core's definitions: E the harmonic mean of the two
    /// moduli, R* = r_a r_b / (r_a + r_b) between spheres and (R*/r) r at a wall, m* likewise. `None` for a
    /// pair of wall types (no contact) or a Hertz law.
    pub fn linear_pair(&self, a: usize, b: usize) -> Option<LinearPair> {
        let Law::Linear { kt_over_kn, .. } = self.law else { return None };
        let (ta, tb) = (self.types[a], self.types[b]);
        let mass = |t: &AtomType| {
            t.radius_m.map(|r| {
                self.materials[t.material as usize].density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
            })
        };
        let (r_eff, m_eff) = match (ta.radius_m, tb.radius_m) {
            (Some(ra), Some(rb)) => {
                let (ma, mb) = (mass(&ta)?, mass(&tb)?);
                (ra * rb / (ra + rb), ma * mb / (ma + mb))
            }
            (Some(r), None) => (self.wall_radius_factor * r, mass(&ta)?),
            (None, Some(r)) => (self.wall_radius_factor * r, mass(&tb)?),
            (None, None) => return None,
        };
        let (ea, eb) = (self.material(a).youngs_modulus_pa, self.material(b).youngs_modulus_pa);
        let kn = 2.0 * (2.0 * ea * eb / (ea + eb)) * r_eff;
        let kt = kt_over_kn * kn;
        let beta = beta_from_restitution(self.pair(PairProperty::Restitution, a, b)).abs();
        Some(LinearPair {
            kn_n_m: kn,
            kt_n_m: kt,
            gamma_n_n_s_m: 2.0 * beta * (kn * m_eff).sqrt(),
            gamma_t_n_s_m: 2.0 * beta * (kt * m_eff).sqrt(),
            m_eff_kg: m_eff,
        })
    }
}

/// The box of the spheres and the walls' reference points, grown by the walls' travel over `duration_s`, with a
/// margin of a tenth of its largest side (at least four of the largest diameters) on every side.
fn bounding_box(atoms: &[Atom], walls: &[Wall], duration_s: f64) -> (V3, V3) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: V3, r: f64| {
        for c in 0..3 {
            lo[c] = lo[c].min(p[c] - r);
            hi[c] = hi[c].max(p[c] + r);
        }
    };
    let r_max = atoms.iter().map(|a| a.radius_m).fold(0.0, f64::max);
    for a in atoms {
        grow(a.pos_m, a.radius_m);
    }
    for w in walls {
        let travel: V3 = std::array::from_fn(|c| w.motion.velocity_m_s[c] * duration_s);
        let pts: Vec<(V3, f64)> = match w.shape {
            WallShape::Plane { point_m, .. } => vec![(point_m, 0.0)],
            WallShape::Cylinder { base_m, axis, radius_m, length_m } => {
                vec![(base_m, radius_m), (std::array::from_fn(|c| base_m[c] + length_m * axis[c]), radius_m)]
            }
        };
        for (p, r) in pts {
            grow(p, r);
            grow(std::array::from_fn(|c| p[c] + travel[c]), r);
        }
    }
    let side = (0..3).map(|c| hi[c] - lo[c]).fold(0.0, f64::max);
    let m = (0.1 * side).max(8.0 * r_max);
    (std::array::from_fn(|c| lo[c] - m), std::array::from_fn(|c| hi[c] + m))
}
