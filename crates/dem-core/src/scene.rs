//! The scene: state, the builder that validates it, and the step pipeline.
//!
//! A step runs these stages, in this fixed order (YADE's engine list; the order is fixed by construction, so it
//! cannot be wrong): `NewtonIntegrator` first half (kick + drift, walls advance, clumps move their members) ->
//! `Collider` (neighbour-list rebuild when a sphere moved more than skin/2) -> `InteractionLoop` (pair kernel over
//! the half list, monomorphised over the [`ContactLaw`]) -> `ForceGather` (per-sphere sum of its pair forces in
//! fixed slot order, `WallLoop`, gravity, optional Cundall damping, final kick) -> clump force gather and kick.
//! Stages a scene does not need are not run: no walls, no wall loop; no clumps, no clump stage; the dissipation
//! tally and Cundall damping are compile-time variants of the loops.
//!
//! **Determinism.** All parallel loops run over fixed blocks of [`BLOCK`] spheres; every block writes only its
//! own spheres and its own slots; block partial sums (energies, wall loads) are reduced in block order. A
//! sphere's force is (own slots + partner side from summation group 0) + partner side from group 1, each part
//! summed in slot order: the two groups are contiguous block ranges chosen from the neighbour list alone (equal
//! pair-kernel work), never from the thread count. On one thread the kernel sums both groups' partner sides as it
//! goes; on two, each thread runs one group and sums its partner side; on more, the gather sums them from the
//! slots, grouped the same way. So the result is bitwise the same for any thread count (`tests/determinism.rs`
//! runs 1, 2 and 3 threads).
//!
//! **Storage.** The spheres are stored sorted in space (every [`SORT_INTERVAL_STEPS`]), and a scene of at least
//! [`SPACER_MIN_SPHERES`] spheres keeps a spacer block, storage that holds no sphere, between the two summation
//! groups, and a free tail after every array a step writes (`TAIL_BYTES`): so that two threads never stream
//! through adjacent memory. Neither changes any result, and no output holds the spacer (only the storage views
//! [`Scene::storage_order`] and [`Scene::neighbour_list`] show it).
//!
//! **Threads.** [`Scene::run`] and [`Scene::in_pool`] hold the pool's threads as a crew (`crew` module): thread
//! t runs the same block range at every stage and waits for the next stage spinning, instead of a fork-join per
//! stage that lets it fall asleep and moves blocks between cores. A lone [`Scene::step`] runs its stages as
//! rayon parallel loops over single blocks, and so does a scene with more threads than the process has cores
//! (a spinning crew would then take the cores its own members wait for).

use crate::clump::{mass_properties, ClumpQuadrature, Clumps};
use crate::error::{finite_vec, in_range, non_negative, positive, DemError};
use crate::law::lanes::{cross3, dot3, neg, splat, GeomLanes, L as Lane, L3, LANES};
use crate::law::{ContactGeom, ContactLaw, CriticalDt};
use crate::material::Material;
use crate::math::{
    add, axpy, cross, dot, quat_from_rotation_vector, quat_mul, quat_normalize, quat_rotate, quat_rotate_inv, scale,
    sub, V3,
};
use crate::neighbor::{BuildInput, NeighborList};
use crate::particles::{Spheres, FREE};
use crate::touch_scan;
use crate::walls::{sphere_wall, Wall, WallLoad, WallRadius, WallShape};

/// Spheres per parallel block (fixed, so reductions do not depend on the thread count).
pub const BLOCK: usize = 128;

/// Scenes of at least this many spheres carry a spacer block: [`BLOCK`] storage entries that hold no particle,
/// kept between the two summation groups' spheres (its first index is always the first sphere past group 0's
/// blocks), so that every per-sphere array has 3-6 KiB that no thread touches between the spheres of the two
/// members of a crew of two.
///
/// Why: two cores read-modify-writing adjacent ranges of one array lose time to each other. The hardware
/// prefetchers of the core below the cut run on past the end of its range into lines the other core writes,
/// and those lines then cross between the cores at every stage. Measured with the `adjacent_halves` example on
/// a Zen 3 host whose two vCPUs sat far apart (400 ns round trip), block by block: 14-15 us per pass with no
/// gap, 3.9-5.8 us with 2-4 KiB, 9.2 us for one thread doing both halves (docs/PERFORMANCE.md, session 13).
/// The spacer lies in the storage, not in any result: it is in no block anyone runs (see `block_span`), in no
/// neighbour list, and in no public view; the summation groups and block contents are the ones the scene has
/// without it, so the results are the same bits.
pub const SPACER_MIN_SPHERES: usize = 2 * BLOCK;

/// Neighbour-list slots of the spacer block (owned by its first entry, which is their partner): the same gap in
/// every per-slot array (1 KiB of activity flags, 24 KiB of pair forces) between the two groups' slots.
pub const SPACER_SLOTS: usize = 1024;

/// Bytes kept free after the end of every array a step writes (reserved capacity that nothing touches), so
/// that the next allocation, whose first entries the other thread of a crew of two writes, does not start where
/// this array's last entries end (the same effect as the one [`SPACER_MIN_SPHERES`] keeps away from the cut).
/// Measured on the Zen 3 host with its vCPUs far apart, a two-thread step at N = 1000 (median over 8 interleaved
/// runs of the per-step p10, ns per particle-step): 75.2 before, 72.7 with the spacer alone, 67.5 with the spacer
/// and these tails; the tails alone (a padding allocator, no spacer) changed nothing (docs/PERFORMANCE.md,
/// session 14).
const TAIL_BYTES: usize = 4096;

/// Makes sure `v` has [`TAIL_BYTES`] of capacity past its end (reallocating once if not).
fn pad_tail<T>(v: &mut Vec<T>) {
    let want = TAIL_BYTES.div_ceil(std::mem::size_of::<T>().max(1));
    if v.capacity() - v.len() < want {
        v.reserve_exact(want);
    }
}

/// The most worker threads a scene accepts (each is an OS thread; results never depend on the count).
pub const MAX_THREADS: usize = 256;

/// Steps between spatial sorts of the sphere storage (done at the next neighbour rebuild; LAMMPS's default
/// `atom_modify sort 1000`).
pub const SORT_INTERVAL_STEPS: u64 = 1000;

/// A sphere to add.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereSpec {
    /// Centre (m).
    pub pos_m: V3,
    /// Velocity (m/s).
    pub vel_m_s: V3,
    /// Radius (m).
    pub radius_m: f64,
    /// Material index.
    pub material: u16,
}

/// A clump to add: member spheres (centre, radius) in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpSpec {
    /// Members (centre m, radius m).
    pub members: Vec<(V3, f64)>,
    /// Velocity of the centre of mass (m/s).
    pub vel_m_s: V3,
    /// Material index.
    pub material: u16,
}

/// Builds and validates a [`Scene`].
#[derive(Debug, Clone, Default)]
pub struct SceneBuilder {
    materials: Vec<Material>,
    spheres: Vec<SphereSpec>,
    /// Initial angular velocities of spheres given one ([`Self::spinning_sphere`]): (sphere index, rad/s).
    spins: Vec<(usize, V3)>,
    clumps: Vec<ClumpSpec>,
    walls: Vec<Wall>,
    dt_s: Option<f64>,
    gravity: Option<V3>,
    cundall: Option<f64>,
    skin_m: Option<f64>,
    threads: usize,
    dt_safety: Option<f64>,
    allow_unsafe_dt: bool,
    overlap_limit: Option<f64>,
    track_dissipation: bool,
    wall_radius: WallRadius,
    quadrature: ClumpQuadrature,
    /// Unit tests only: build without the spacer block, to compare against.
    #[cfg(test)]
    pub(crate) no_spacer: bool,
}

impl SceneBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        SceneBuilder { threads: 1, ..Default::default() }
    }

    /// Adds a material and returns its index.
    pub fn material(&mut self, m: Material) -> u16 {
        self.materials.push(m);
        (self.materials.len() - 1) as u16
    }

    /// Adds a sphere.
    pub fn sphere(&mut self, s: SphereSpec) -> &mut Self {
        self.spheres.push(s);
        self
    }

    /// Adds a sphere that starts with angular velocity `omega_rad_s` (rad/s, world frame), as the `omega`
    /// columns of a LIGGGHTS data file's Velocities section or YADE's `state.angVel` set it.
    pub fn spinning_sphere(&mut self, s: SphereSpec, omega_rad_s: V3) -> &mut Self {
        self.spins.push((self.spheres.len(), omega_rad_s));
        self.spheres.push(s);
        self
    }

    /// Adds spheres at rest from an `x y z r` cloud with one material.
    pub fn cloud(&mut self, cloud: &[[f64; 4]], material: u16) -> &mut Self {
        for c in cloud {
            self.spheres.push(SphereSpec { pos_m: [c[0], c[1], c[2]], vel_m_s: [0.0; 3], radius_m: c[3], material });
        }
        self
    }

    /// Adds a rigid clump.
    pub fn clump(&mut self, c: ClumpSpec) -> &mut Self {
        self.clumps.push(c);
        self
    }

    /// Adds a wall and returns its index.
    pub fn wall(&mut self, w: Wall) -> usize {
        self.walls.push(w);
        self.walls.len() - 1
    }

    /// Time step (s). Required.
    pub fn dt_s(&mut self, dt: f64) -> &mut Self {
        self.dt_s = Some(dt);
        self
    }

    /// Gravity vector (m/s2). Required (give zeros for none).
    pub fn gravity_m_s2(&mut self, g: V3) -> &mut Self {
        self.gravity = Some(g);
        self
    }

    /// Cundall non-viscous damping coefficient in [0, 1). Required (0 for none).
    pub fn cundall_damping(&mut self, alpha: f64) -> &mut Self {
        self.cundall = Some(alpha);
        self
    }

    /// Verlet skin (m); default a quarter of the smallest diameter (`neighbor 0.25 d`).
    pub fn skin_m(&mut self, s: f64) -> &mut Self {
        self.skin_m = Some(s);
        self
    }

    /// Number of worker threads (default 1). Results do not depend on it.
    pub fn threads(&mut self, n: usize) -> &mut Self {
        self.threads = n;
        self
    }

    /// Admissible fraction of the critical time step (default: the law's, e.g. 0.35 of Rayleigh for Hertz).
    pub fn dt_safety(&mut self, f: f64) -> &mut Self {
        self.dt_safety = Some(f);
        self
    }

    /// Accept a dt above the safety fraction (the run may blow up; the step report will say so).
    pub fn allow_unsafe_dt(&mut self, yes: bool) -> &mut Self {
        self.allow_unsafe_dt = yes;
        self
    }

    /// Stop when an overlap exceeds this fraction of the smaller radius (default 0.25; at most 2, a sphere inside
    /// the other).
    pub fn overlap_limit(&mut self, f: f64) -> &mut Self {
        self.overlap_limit = Some(f);
        self
    }

    /// Tally the power dissipated by damping and friction in every contact (costs a few percent).
    pub fn track_dissipation(&mut self, yes: bool) -> &mut Self {
        self.track_dissipation = yes;
        self
    }

    /// How walls enter a contact's effective radius: [`WallRadius::HalfSpace`] (R* = r, LIGGGHTS; the default)
    /// or [`WallRadius::EqualSphere`] (R* = r / 2, YADE's FrictPhys).
    pub fn wall_radius(&mut self, w: WallRadius) -> &mut Self {
        self.wall_radius = w;
        self
    }

    /// Resolution of the clump union-volume quadrature.
    pub fn clump_quadrature(&mut self, q: ClumpQuadrature) -> &mut Self {
        self.quadrature = q;
        self
    }

    /// The critical time step this law would see for these particles (clump masses included).
    pub fn critical_dt<L: ContactLaw>(&self, law: &L) -> Result<CriticalDt, DemError> {
        let (sp, _) = self.assemble()?;
        Ok(law.critical_dt(&sp, &self.materials))
    }

    fn assemble(&self) -> Result<(Spheres, Option<Clumps>), DemError> {
        for (i, m) in self.materials.iter().enumerate() {
            m.validate(i)?;
        }
        let nmat = self.materials.len();
        let mut sp = Spheres::default();
        for (i, s) in self.spheres.iter().enumerate() {
            finite_vec(&format!("spheres[{i}].pos_m"), s.pos_m)?;
            finite_vec(&format!("spheres[{i}].vel_m_s"), s.vel_m_s)?;
            positive(&format!("spheres[{i}].radius_m"), s.radius_m)?;
            if s.material as usize >= nmat {
                return Err(DemError::UnknownMaterial {
                    particle: i,
                    material: s.material as usize,
                    n_materials: nmat,
                });
            }
            let rho = self.materials[s.material as usize].density_kg_m3;
            let m = rho * 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3);
            sp.push(s.pos_m, s.vel_m_s, s.radius_m, m, s.material);
        }
        for &(i, w) in &self.spins {
            finite_vec(&format!("spheres[{i}].omega_rad_s"), w)?;
            sp.omega[i] = w;
        }
        if self.clumps.is_empty() {
            return Ok((sp, None));
        }
        sp.body = vec![FREE; sp.len()];
        let mut cl = Clumps::default();
        cl.member_start.push(0);
        for (c, spec) in self.clumps.iter().enumerate() {
            if spec.material as usize >= nmat {
                return Err(DemError::UnknownMaterial {
                    particle: sp.len(),
                    material: spec.material as usize,
                    n_materials: nmat,
                });
            }
            finite_vec(&format!("clumps[{c}].vel_m_s"), spec.vel_m_s)?;
            let rho = self.materials[spec.material as usize].density_kg_m3;
            let mp = mass_properties(c, &spec.members, rho, self.quadrature)?;
            cl.pos.push(mp.centre_m);
            cl.vel.push(spec.vel_m_s);
            cl.orientation.push(mp.orientation);
            cl.ang_mom.push([0.0; 3]);
            cl.omega.push([0.0; 3]);
            cl.mass_kg.push(mp.mass_kg);
            cl.principal_kg_m2.push(mp.principal_kg_m2);
            cl.force.push([0.0; 3]);
            cl.torque.push([0.0; 3]);
            for (x, r) in &spec.members {
                let idx = sp.len();
                sp.push(*x, spec.vel_m_s, *r, mp.mass_kg, spec.material);
                sp.inv_mass[idx] = 0.0;
                sp.inv_inertia[idx] = 0.0;
                sp.body.push(c as u32);
                cl.members.push(idx as u32);
                cl.member_offset.push(quat_rotate_inv(mp.orientation, sub(*x, mp.centre_m)));
            }
            cl.member_start.push(cl.members.len() as u32);
        }
        Ok((sp, Some(cl)))
    }

    /// Validates everything and builds the scene with contact law `law`.
    pub fn build<L: ContactLaw>(&self, mut law: L) -> Result<Scene<L>, DemError> {
        let dt = positive("dt_s", self.dt_s.ok_or(DemError::Missing { field: "dt_s" })?)?;
        let gravity = finite_vec("gravity_m_s2", self.gravity.ok_or(DemError::Missing { field: "gravity_m_s2" })?)?;
        let cundall = self.cundall.ok_or(DemError::Missing { field: "cundall_damping" })?;
        if !(cundall.is_finite() && (0.0..1.0).contains(&cundall)) {
            return Err(DemError::param("cundall_damping", cundall, "must lie in [0, 1)"));
        }
        if self.materials.is_empty() {
            return Err(DemError::Missing { field: "materials" });
        }
        if law.n_materials() != self.materials.len() {
            return Err(DemError::param(
                "contact law materials",
                law.n_materials() as f64,
                "the law must be built from the scene's materials",
            ));
        }
        let (mut sp, clumps) = self.assemble()?;
        if sp.is_empty() {
            return Err(DemError::NoParticles);
        }
        let nmat = self.materials.len();
        let mut walls = Vec::with_capacity(self.walls.len());
        for (i, w) in self.walls.iter().enumerate() {
            let w = w.validated(i)?;
            if w.material as usize >= nmat {
                return Err(DemError::InvalidWall {
                    wall: i,
                    reason: format!("material {} does not exist", w.material),
                });
            }
            if let crate::walls::WallShape::Cylinder { radius_m, .. } = w.shape {
                let (_, r_max) = sp.radius_range();
                if r_max >= radius_m {
                    return Err(DemError::InvalidWall {
                        wall: i,
                        reason: format!("cylinder radius {radius_m} m is not larger than the largest sphere {r_max} m"),
                    });
                }
            }
            walls.push(w);
        }
        let threads = if self.threads == 0 { 1 } else { self.threads };
        if threads > MAX_THREADS {
            return Err(DemError::InvalidParameter {
                field: "threads".into(),
                value: threads as f64,
                reason: "must be at most 256 (one OS thread each)",
            });
        }
        let (r_min, _) = sp.radius_range();
        let skin = positive("skin_m", self.skin_m.unwrap_or(0.5 * r_min))?;
        let overlap_limit = positive("overlap_limit", self.overlap_limit.unwrap_or(0.25))?;
        in_range(
            "overlap_limit",
            overlap_limit,
            0.0,
            2.0,
            "must be in (0, 2] (of the smaller radius; 2 is a sphere inside the other)",
        )?;
        // Time step check.
        let crit = law.critical_dt(&sp, &self.materials);
        let safety = positive("dt_safety", self.dt_safety.unwrap_or(crit.default_safety))?;
        // A fraction of the critical step: above 1 the check would pass steps beyond the estimate itself
        // (`allow_unsafe_dt` is the way to run there).
        in_range(
            "dt_safety",
            safety,
            0.0,
            1.0,
            "must be in (0, 1] (a fraction of the critical step; see allow_unsafe_dt)",
        )?;
        let dt_max = safety * crit.dt_s;
        if dt > dt_max && !self.allow_unsafe_dt {
            return Err(DemError::TimeStepTooLarge {
                dt_s: dt,
                critical_dt_s: crit.dt_s,
                safety,
                suggested_dt_s: dt_max,
                criterion: crit.criterion,
            });
        }
        law.prepare(dt)?;
        non_negative("dt_s", dt)?;
        let pool = if threads > 1 {
            Some(std::sync::Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| DemError::ThreadPool { threads, message: e.to_string() })?,
            ))
        } else {
            None
        };
        let n_user = sp.len();
        #[cfg(test)]
        let want_spacer = !self.no_spacer;
        #[cfg(not(test))]
        let want_spacer = true;
        if want_spacer && n_user >= SPACER_MIN_SPHERES {
            // Placed between the groups by the first sort, below.
            sp.push_spacers(BLOCK, sp.pos[0], r_min);
        }
        let n = sp.len();
        let nb = n.div_ceil(BLOCK);
        for f in sp.force.iter_mut() {
            *f = [0.0; 3];
        }
        let nw = walls.len();
        let wall_shape_prev = walls.iter().map(|w| w.shape).collect();
        let mut scene = Scene {
            law,
            materials: self.materials.clone(),
            spheres: sp,
            clumps,
            walls,
            wall_cand_start: Vec::new(),
            wall_cand: Vec::new(),
            wall_hist: Vec::new(),
            wall_f: Vec::new(),
            wall_travel_m: 0.0,
            wall_ref_c: [0.0; 3],
            wall_ref_r: 0.0,
            wall_shape_prev,
            nl: NeighborList::new(skin),
            user_of: (0..n as u32).collect(),
            n_user,
            spacer: usize::MAX,
            next_sort_step: SORT_INTERVAL_STEPS,
            user_view: std::sync::OnceLock::new(),
            user_clumps: std::sync::OnceLock::new(),
            hist: Vec::new(),
            pair_f: Vec::new(),
            pair_t: Vec::new(),
            active: Vec::new(),
            own_ft: vec![[0.0; 6]; n],
            touch_scratch: Vec::new(),
            xr: Vec::new(),
            slot_owner: Vec::new(),
            kick3: (Vec::new(), Vec::new()),
            rev_ft: [vec![[0.0; 6]; n], vec![[0.0; 6]; n]],
            dt_s: dt,
            gravity,
            cundall,
            step: 0,
            time_s: 0.0,
            pool,
            threads,
            partials: vec![Partial::default(); nb],
            split: (0..=threads.max(1)).map(|t| nb * t / threads.max(1)).collect(),
            group_split: nb / 2,
            group_reach: [(0, 0); 2],
            group_remote: [Vec::new(), Vec::new()],
            wall_partials: vec![[0.0; 8]; nb * nw],
            overlap_limit,
            track_dissipation: self.track_dissipation,
            wall_r_eff: self.wall_radius.factor(),
            ledger: EnergyLedger::default(),
            stopped: None,
            critical: crit,
            last: StepReport::default(),
            crew_times: Default::default(),
        };
        scene.sort_spheres();
        scene.rebuild_neighbours();
        // Coincident centres have no contact normal: refused as the largest possible overlap, before the
        // forces would turn them into NaN.
        if let Some((i, j)) = scene.coincident_pair() {
            let (ri, rj) = (scene.spheres.radius[i], scene.spheres.radius[j]);
            return Err(DemError::InitialOverlap {
                i: scene.user_index(i),
                partner: format!("sphere {} (coincident centres)", scene.user_index(j)),
                overlap_m: ri + rj,
                ratio: (ri + rj) / ri.min(rj),
            });
        }
        // Initial overlap check and forces at t = 0 (velocity Verlet needs them).
        scene.forces_and_final_kick(false);
        let rep = scene.reduce(false, dt);
        if let Some(StopReport { reason: StopReason::NonFinite, particle, .. }) = rep.stop {
            return Err(DemError::InitialState { particle, reason: "the contact forces are not finite".into() });
        }
        if let Some(StopReport { reason: StopReason::ExcessiveOverlap { i, j, wall, ratio, overlap_m }, .. }) = rep.stop
        {
            let partner = match (j, wall) {
                (Some(j), _) => format!("sphere {j}"),
                (None, Some(w)) => format!("wall {w}"),
                _ => "?".to_string(),
            };
            return Err(DemError::InitialOverlap { i, partner, overlap_m, ratio });
        }
        scene.stopped = None;
        let e = scene.energy();
        scene.ledger =
            EnergyLedger { initial_total_j: e.kinetic_j + e.potential_gravity_j + e.elastic_j, ..Default::default() };
        scene.ledger.initial_potential_j = e.potential_gravity_j;
        scene.last = StepReport { step: 0, ..rep };
        scene.last.stop = None;
        Ok(scene)
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopReason {
    /// A position, velocity or force became NaN or infinite.
    NonFinite,
    /// An overlap exceeded the limit; `j` is `None` for a wall contact (then `wall` names it).
    ExcessiveOverlap {
        /// First sphere.
        i: usize,
        /// Second sphere, if a sphere-sphere contact.
        j: Option<usize>,
        /// Wall index, if a wall contact.
        wall: Option<usize>,
        /// Overlap (m).
        overlap_m: f64,
        /// Overlap over the smaller radius.
        ratio: f64,
    },
    /// The kinetic energy exceeds twice the energy supplied (initial + gravity + walls).
    EnergyBlowUp {
        /// Kinetic energy (J).
        kinetic_j: f64,
        /// Energy supplied (J).
        budget_j: f64,
    },
}

/// The report of a stopped run: what, where, when, and what to try.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopReport {
    /// What happened.
    pub reason: StopReason,
    /// The step at which it was detected.
    pub step: u64,
    /// The sphere involved (for an energy blow-up: the fastest sphere).
    pub particle: usize,
    /// A time step to try (s): half the one used, at most the admissible step of the critical estimate.
    pub suggested_dt_s: f64,
    /// The time step in use (s).
    pub dt_s: f64,
    /// The admissible step of the critical estimate (s): the safety fraction times the critical step.
    pub admissible_dt_s: f64,
}

impl std::fmt::Display for StopReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.reason {
            StopReason::NonFinite => write!(f, "non-finite state at sphere {} in step {}", self.particle, self.step)?,
            StopReason::ExcessiveOverlap { i, j, wall, overlap_m, ratio } => write!(
                f,
                "excessive overlap {overlap_m:e} m ({ratio:.3} of the smaller radius) between sphere {i} and {} in step {}",
                match (j, wall) {
                    (Some(j), _) => format!("sphere {j}"),
                    (None, Some(w)) => format!("wall {w}"),
                    _ => "?".into(),
                },
                self.step
            )?,
            StopReason::EnergyBlowUp { kinetic_j, budget_j } => write!(
                f,
                "energy blow-up in step {}: kinetic energy {kinetic_j:e} J exceeds twice the energy supplied {budget_j:e} J (fastest sphere {})",
                self.step, self.particle
            )?,
        }
        match self.reason {
            // An overlap at a stable step comes from the load: a smaller step will not change it.
            StopReason::ExcessiveOverlap { .. } if self.dt_s <= self.admissible_dt_s => write!(
                f,
                "; the time step {:e} s is within the stability limit, so the contact is overloaded: a stiffer \
                 material, a larger overlap_limit or a smaller load (a smaller dt, {:e} s, helps only after an impact)",
                self.dt_s, self.suggested_dt_s
            ),
            _ => write!(f, "; try dt <= {:e} s", self.suggested_dt_s),
        }
    }
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Step number after this step.
    pub step: u64,
    /// Simulated time after this step (s).
    pub time_s: f64,
    /// Sphere-sphere contacts (overlap > 0).
    pub contacts: usize,
    /// Sphere-wall contacts.
    pub wall_contacts: usize,
    /// Whether the neighbour list was rebuilt.
    pub rebuilt: bool,
    /// Kinetic energy (J), translation and rotation.
    pub kinetic_j: f64,
    /// Largest overlap over the smaller radius.
    pub max_overlap_ratio: f64,
    /// Power dissipated by damping this step (W), when tallied.
    pub damping_w: f64,
    /// Power dissipated by friction this step (W), when tallied.
    pub friction_w: f64,
    /// Set when the run stopped; further steps do nothing.
    pub stop: Option<StopReport>,
}

/// Energy accounting.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyReport {
    /// Kinetic energy, translation + rotation (J).
    pub kinetic_j: f64,
    /// Gravitational potential energy -sum m g . x (J).
    pub potential_gravity_j: f64,
    /// Elastic energy stored in contacts (J).
    pub elastic_j: f64,
    /// Work done by the walls on the spheres since the start (J).
    pub wall_work_j: f64,
    /// Energy dissipated by viscous damping since the start (J; 0 unless tallied).
    pub damping_j: f64,
    /// Energy dissipated by Coulomb sliding and rolling since the start (J; 0 unless tallied).
    pub friction_j: f64,
    /// Total dissipated by the balance: initial + wall work - kinetic - potential - elastic (J). Includes
    /// Cundall and Burgers dashpot dissipation and the integrator's error.
    pub dissipated_j: f64,
}

#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct EnergyLedger {
    pub(crate) initial_total_j: f64,
    pub(crate) initial_potential_j: f64,
    pub(crate) wall_work_j: f64,
    pub(crate) wall_work_pos_j: f64,
    pub(crate) damping_j: f64,
    pub(crate) friction_j: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct Partial {
    max_disp2: f64,
    nonfinite: Option<u32>,
    contacts: u32,
    wall_contacts: u32,
    max_ratio: f64,
    ratio_at: (u32, u32, u32),
    damping_w: f64,
    friction_w: f64,
    ke: f64,
    pe: f64,
    wall_power: f64,
    fastest: (f64, u32),
}

/// A raw pointer that blocks share; each block touches only its own indices.
struct Shared<T>(*mut T);
impl<T> Clone for Shared<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Shared<T> {}
// SAFETY: used only to hand disjoint index ranges of one slice to parallel blocks (see each use).
unsafe impl<T: Send> Send for Shared<T> {}
// SAFETY: as above.
unsafe impl<T: Send> Sync for Shared<T> {}
impl<T> Shared<T> {
    fn new(s: &mut [T]) -> Self {
        Shared(s.as_mut_ptr())
    }
    /// # Safety
    /// `lo <= hi`, `hi` in bounds, and no other block may access indices `lo..hi` during the parallel loop.
    #[inline(always)]
    unsafe fn slice<'a>(self, lo: usize, hi: usize) -> &'a mut [T] {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts_mut(self.0.add(lo), hi - lo) }
    }

    /// # Safety
    /// `i` must be in bounds and no other block may access index `i` during the parallel loop.
    #[inline(always)]
    unsafe fn at<'a>(self, i: usize) -> &'a mut T {
        // SAFETY: guaranteed by the caller.
        unsafe { &mut *self.0.add(i) }
    }
}

/// Whether `y` is finite, without a branch: y - y is NaN exactly when y is NaN or infinite.
#[inline(always)]
#[allow(clippy::eq_op)] // y - y is the point.
fn finite_nb(y: f64) -> bool {
    y - y == 0.0
}

/// What the pair kernel of one block reads and writes (see [`pair_block`]).
struct PairCtx<'a, L: ContactLaw> {
    law: &'a L,
    sp: &'a Spheres,
    nl: &'a NeighborList,
    hist: Shared<L::History>,
    pf: Shared<V3>,
    pt: Shared<V3>,
    act: Shared<bool>,
    parts: Shared<Partial>,
    own: Shared<[f64; 6]>,
    touch: Shared<Vec<[u32; 2]>>,
    xr: &'a [[f64; 4]],
    slot_owner: &'a [u32],
    rev: [Shared<[f64; 6]>; 2],
    group_split: usize,
    nb: usize,
    group_reach: [(usize, usize); 2],
    group_remote: &'a [Vec<u32>; 2],
    prefetch: bool,
    gravity: V3,
    dt: f64,
    nmat: usize,
    n: usize,
    /// First storage index of the spacer block, or `usize::MAX` (see [`block_span`]).
    spacer: usize,
}

// SAFETY: the raw pointers are only used on the disjoint indices of one block (see `pair_block`); the rest are
// shared references to `Sync` data.
unsafe impl<L: ContactLaw> Sync for PairCtx<'_, L> {}

/// Whether block `b` is the first its summation group runs (of `nb` blocks, group 1 from `gs`): block 0 for
/// group 0, block `gs` for group 1 (every group runs its blocks in ascending order, [`run_blocks`]).
#[inline(always)]
fn opens_group(b: usize, gs: usize, nb: usize) -> bool {
    (b == 0 && gs > 0) || (b == gs && b < nb)
}

/// Prefetches (for writing with `W`) the first and last byte of `size` bytes at `base + stride * k` for each `k`
/// of `idx`: a hint, no effect on results.
#[inline(always)]
fn prefetch_rows<const W: bool>(base: *const u8, stride: usize, size: usize, idx: &[u32]) {
    for &k in idx {
        let p = base.wrapping_add(stride * k as usize);
        for q in [p, p.wrapping_add(size - 1)] {
            // SAFETY: prefetches never fault and have no memory effect.
            #[cfg(target_arch = "x86_64")]
            unsafe {
                if W {
                    std::arch::asm!("prefetchw [{0}]", in(reg) q, options(nostack, preserves_flags, readonly));
                } else {
                    std::arch::asm!("prefetcht0 [{0}]", in(reg) q, options(nostack, preserves_flags, readonly));
                }
            }
        }
    }
}

/// Positions, radii, velocities and angular velocities of both spheres of [`LANES`] contacts, by component.
struct KinLanes {
    xi: L3,
    xj: L3,
    ri: Lane,
    rj: Lane,
    vi: L3,
    vj: L3,
    wi: L3,
    wj: L3,
}

/// Loads [`KinLanes`] for owners `is` and partners `js`: where the build targets AVX2 or AVX-512 (four lanes),
/// one vector load per sphere and quantity (the `[x, y, z, r]` record, masked three-component loads of
/// velocity and angular velocity, which read nothing past a vector) and a 4 x 4 transpose, instead of a scalar
/// load and an insert per component and lane; elsewhere component by component. The same values either way.
///
/// # Safety
/// Every index must be < the number of spheres (= `xr.len()`).
#[inline(always)]
unsafe fn load_kin(xr: &[[f64; 4]], sp: &Spheres, is: &[usize; LANES], js: &[usize; LANES]) -> KinLanes {
    #[cfg(all(
        target_arch = "x86_64",
        dem_lanes4,
        any(target_feature = "avx2", all(target_feature = "avx512f", target_feature = "avx512vl"))
    ))]
    // SAFETY: LANES = 4 with AVX2 or AVX-512 VL; indices as the caller promises; the records are 32-byte loads
    // inside the record array, and the three-component loads have the fourth lane masked off (a masked lane
    // reads nothing and cannot fault).
    unsafe {
        use std::arch::x86_64::*;
        /// Columns of four rows.
        #[inline(always)]
        fn tr(r: [__m256d; 4]) -> [Lane; 4] {
            // SAFETY: register shuffles only; `Lane` is `wide::f64x4`, 32 bytes of four f64 like `__m256d`.
            unsafe {
                let (t0, t1) = (_mm256_unpacklo_pd(r[0], r[1]), _mm256_unpackhi_pd(r[0], r[1]));
                let (t2, t3) = (_mm256_unpacklo_pd(r[2], r[3]), _mm256_unpackhi_pd(r[2], r[3]));
                [
                    _mm256_permute2f128_pd::<0x20>(t0, t2),
                    _mm256_permute2f128_pd::<0x20>(t1, t3),
                    _mm256_permute2f128_pd::<0x31>(t0, t2),
                    _mm256_permute2f128_pd::<0x31>(t1, t3),
                ]
                .map(|v| std::mem::transmute::<__m256d, Lane>(v))
            }
        }
        /// x, y, z of a 3-vector and a zero: AVX-512's zero-masked load, else AVX's `vmaskmovpd`.
        #[inline(always)]
        unsafe fn load3(p: *const f64) -> __m256d {
            #[cfg(all(target_feature = "avx512f", target_feature = "avx512vl"))]
            // SAFETY: lanes 0-2 are the caller's three doubles; lane 3 is masked off.
            unsafe {
                _mm256_maskz_loadu_pd(0b0111, p)
            }
            #[cfg(not(all(target_feature = "avx512f", target_feature = "avx512vl")))]
            // SAFETY: as above.
            unsafe {
                _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1))
            }
        }
        let rec = |ix: &[usize; LANES]| tr(ix.map(|i| _mm256_loadu_pd(xr.as_ptr().add(i) as *const f64)));
        let v3 = |a: &[V3], ix: &[usize; LANES]| {
            let c = tr(ix.map(|i| load3(a.as_ptr().add(i) as *const f64)));
            [c[0], c[1], c[2]]
        };
        let (a, b) = (rec(is), rec(js));
        KinLanes {
            xi: [a[0], a[1], a[2]],
            ri: a[3],
            xj: [b[0], b[1], b[2]],
            rj: b[3],
            vi: v3(&sp.vel, is),
            vj: v3(&sp.vel, js),
            wi: v3(&sp.omega, is),
            wj: v3(&sp.omega, js),
        }
    }
    #[cfg(not(all(
        target_arch = "x86_64",
        dem_lanes4,
        any(target_feature = "avx2", all(target_feature = "avx512f", target_feature = "avx512vl"))
    )))]
    // SAFETY: indices as the caller promises.
    unsafe {
        let v3 = |a: &[V3], ix: &[usize; LANES]| -> L3 {
            std::array::from_fn(|q| Lane::new(std::array::from_fn(|l| (*a.get_unchecked(ix[l]))[q])))
        };
        let r = |ix: &[usize; LANES]| Lane::new(std::array::from_fn(|l| (*xr.get_unchecked(ix[l]))[3]));
        KinLanes {
            xi: v3(&sp.pos, is),
            xj: v3(&sp.pos, js),
            ri: r(is),
            rj: r(js),
            vi: v3(&sp.vel, is),
            vj: v3(&sp.vel, js),
            wi: v3(&sp.omega, is),
            wj: v3(&sp.omega, js),
        }
    }
}

/// Stage InteractionLoop of block `b`: the pair kernel over the owners' half-list slots, in two passes. Pass 1
/// tests every slot of the block for touch without a branch (a separated slot only resets its state if it was
/// set) and lists the touching ones in owner and slot order; pass 2 evaluates them [`LANES`] at a time
/// ([`ContactLaw::interact_lanes`], bitwise the same as one at a time) and then, lane by lane in list order,
/// stores each slot's force and sums the owner's side of the gather (gravity, then its own slots in slot
/// order), so no sum depends on the lane grouping or the thread count.
///
/// # Safety
/// Block `b` must be processed by one caller at a time; every slot of an owner in block `b` and every owner
/// in it are touched only here (each slot belongs to one owner).
#[inline(always)]
unsafe fn pair_block<L: ContactLaw, const TALLY: bool, const SCATTER: bool>(c: &PairCtx<'_, L>, b: usize) {
    let (lo, hi) = block_span(b, c.n, c.spacer);
    let sp = c.sp;
    let nl = c.nl;
    let torque_on = L::TANGENTIAL || L::ROLLING;
    // SAFETY: scratch list b belongs to block b.
    let buf = unsafe { c.touch.at(b) };
    let (s_lo, s_hi) = (nl.start[lo] as usize, nl.start[hi] as usize);
    // Touching slots from buf[0], stale ones from buf[half]; each list has room for every slot plus one
    // vector store's overhang.
    let half = s_hi - s_lo + touch_scan::OVERHANG;
    if buf.len() < 2 * half {
        // With a free tail, as every array a step writes (`pad_tail`): the blocks' lists are allocated by
        // whichever thread runs a block first, so one member's list may otherwise end where the other's begins.
        buf.reserve_exact(2 * half - buf.len());
        pad_tail(buf);
        buf.resize(2 * half, [0; 2]);
    }
    let (mut nt, mut ns) = (0usize, 0usize);
    let bp = buf.as_mut_ptr();
    let scan = touch_scan::Slots {
        partner: nl.partner.as_ptr(),
        owner: c.slot_owner.as_ptr(),
        xr: c.xr.as_ptr(),
        active: c.act.0,
        touching: bp,
        // SAFETY: half < buf.len().
        stale: unsafe { bp.add(half) },
    };
    for i in lo..hi {
        let g = if sp.inv_mass[i] != 0.0 { scale(c.gravity, sp.mass_kg[i]) } else { [0.0; 3] };
        // SAFETY: owner i belongs to block b.
        unsafe { *c.own.at(i) = [g[0], g[1], g[2], 0.0, 0.0, 0.0] };
    }
    // SAFETY: the slots s_lo..s_hi (owned by block b's spheres) are < start[n] = partner.len() = active.len() =
    // slot_owner.len(); every partner and owner is < n = xr.len() (built so by the collider, checked on
    // checkpoint restore); both lists have room for every slot plus the overhang.
    unsafe { touch_scan::scan(&scan, s_lo, s_hi, &mut nt, &mut ns) };
    // Separated since their last evaluation: zero force, torque and history.
    for &[s, _] in &buf[half..half + ns] {
        // SAFETY: slot s belongs to block b.
        unsafe {
            *c.pf.at(s as usize) = [0.0; 3];
            if torque_on {
                *c.pt.at(s as usize) = [0.0; 3];
            }
            *c.hist.at(s as usize) = L::History::default();
        }
    }
    let mut p = Partial::default();
    let g = (b >= c.group_split) as usize;
    let rev = c.rev[g];
    if SCATTER && opens_group(b, c.group_split, c.nb) {
        // The group's first block: its sums beyond its own spheres (read, not reset, by the other group's
        // gather) start from zero. Written by this thread before its own scatter, so those lines are local
        // when the scatter adds to them.
        let (lo, hi) = c.group_reach[g];
        // SAFETY: only this group's thread writes its sums in this stage; lo..hi is within the spheres.
        unsafe { rev.slice(lo, hi) }.fill([0.0; 6]);
        if c.prefetch {
            // The other thread's spheres this group reads: ask for their lines before the blocks need them.
            let r = &c.group_remote[g];
            prefetch_rows::<false>(c.xr.as_ptr() as *const u8, 32, 32, r);
            prefetch_rows::<false>(sp.vel.as_ptr() as *const u8, 24, 24, r);
            prefetch_rows::<false>(sp.omega.as_ptr() as *const u8, 24, 24, r);
        }
    }
    let mut k = 0usize;
    while k < nt {
        let cnt = (nt - k).min(LANES);
        // Lanes past the list's end repeat its last entry; their results are dropped.
        let e: [[u32; 2]; LANES] = std::array::from_fn(|l| buf[k + l.min(cnt - 1)]);
        let (mut mi, mut mj) = ([0.0; LANES], [0.0; LANES]);
        let mut pair = [0usize; LANES];
        let mut is = [0usize; LANES];
        let mut js = [0usize; LANES];
        for l in 0..LANES {
            let (s, i) = (e[l][0] as usize, e[l][1] as usize);
            // SAFETY: as in pass 1 (i < n, j < n).
            unsafe {
                let j = *nl.partner.get_unchecked(s) as usize;
                is[l] = i;
                js[l] = j;
                mi[l] = *sp.mass_kg.get_unchecked(i);
                mj[l] = *sp.mass_kg.get_unchecked(j);
                pair[l] = *sp.material.get_unchecked(i) as usize * c.nmat + *sp.material.get_unchecked(j) as usize;
            }
        }
        // SAFETY: every i and j is < n, the length of all per-sphere arrays and of `xr`.
        let k4 = unsafe { load_kin(c.xr, sp, &is, &js) };
        let (xi, xj, vi, vj, wi, wj) = (k4.xi, k4.xj, k4.vi, k4.vj, k4.wi, k4.wj);
        let (ri, rj, mi, mj) = (k4.ri, k4.rj, Lane::new(mi), Lane::new(mj));
        // The geometry of the scalar kernel, lane by lane (same operations, same order).
        let d: L3 = std::array::from_fn(|q| xi[q] - xj[q]);
        let radsum = ri + rj;
        let r = dot3(&d, &d).sqrt();
        let rinv = splat(1.0) / r;
        let en: L3 = std::array::from_fn(|q| d[q] * rinv);
        let delta = radsum - r;
        let vr: L3 = std::array::from_fn(|q| vi[q] - vj[q]);
        let vn = dot3(&vr, &en);
        let cri = ri - splat(0.5) * delta;
        let crj = rj - splat(0.5) * delta;
        let vtr: L3 = if L::TANGENTIAL {
            let nvn = neg(vn);
            let vt: L3 = std::array::from_fn(|q| vr[q] + nvn * en[q]);
            let wr: L3 = std::array::from_fn(|q| wi[q] * cri + wj[q] * crj);
            let x = cross3(&en, &wr);
            std::array::from_fn(|q| vt[q] + x[q])
        } else {
            [splat(0.0); 3]
        };
        let g = GeomLanes {
            en,
            overlap_m: delta,
            r_eff_m: ri * rj / radsum,
            r_ave_m: splat(0.5) * radsum,
            m_eff_kg: mi * mj / (mi + mj),
            vn,
            vtr,
            w_rel: if L::ROLLING { std::array::from_fn(|q| wi[q] - wj[q]) } else { [splat(0.0); 3] },
            pair,
        };
        // SAFETY: the slots of this group are owned by block b's owners.
        let mut hl: [L::History; LANES] = std::array::from_fn(|l| unsafe { *c.hist.at(e[l][0] as usize) });
        let out = c.law.interact_lanes(&g, &mut hl, c.dt);
        let f: L3 = std::array::from_fn(|q| out.tangential_n[q] + out.normal_n * en[q]);
        let (tor_i, tor_j) = if torque_on {
            let tor = cross3(&en, &out.tangential_n);
            let (nci, ncj) = (neg(cri), neg(crj));
            (
                std::array::from_fn(|q| tor[q] * nci + out.rolling_nm[q]),
                std::array::from_fn(|q| tor[q] * ncj - out.rolling_nm[q]),
            )
        } else {
            ([splat(0.0); 3], [splat(0.0); 3])
        };
        let (delta, ri, rj) = (delta.to_array(), ri.to_array(), rj.to_array());
        let arr = |x: &L3| -> [[f64; LANES]; 3] { std::array::from_fn(|q| x[q].to_array()) };
        let (f, tor_i, tor_j) = (arr(&f), arr(&tor_i), arr(&tor_j));
        let (damping_w, friction_w) = (out.damping_w.to_array(), out.friction_w.to_array());
        for l in 0..cnt {
            let (s, i, j) = (e[l][0] as usize, e[l][1] as usize, js[l]);
            let fl = [f[0][l], f[1][l], f[2][l]];
            // SAFETY: slot s and owner i belong to block b.
            unsafe {
                *c.hist.at(s) = hl[l];
                *c.pf.at(s) = fl;
                let o = c.own.at(i);
                o[0] += fl[0];
                o[1] += fl[1];
                o[2] += fl[2];
                // SAFETY (SCATTER): only one block of this summation group runs at a time, so no other
                // reference to this group's rev[j] exists.
                if SCATTER {
                    let r = rev.at(j);
                    r[0] -= fl[0];
                    r[1] -= fl[1];
                    r[2] -= fl[2];
                }
                if torque_on {
                    let ti: V3 = std::array::from_fn(|q| tor_i[q][l]);
                    let tj: V3 = std::array::from_fn(|q| tor_j[q][l]);
                    o[3] += ti[0];
                    o[4] += ti[1];
                    o[5] += ti[2];
                    *c.pt.at(s) = tj;
                    if SCATTER {
                        let r = rev.at(j);
                        r[3] += tj[0];
                        r[4] += tj[1];
                        r[5] += tj[2];
                    }
                }
            }
            p.contacts += 1;
            let rmin = ri[l].min(rj[l]);
            if delta[l] > p.max_ratio * rmin {
                p.max_ratio = delta[l] / rmin;
                p.ratio_at = (i as u32, j as u32, u32::MAX);
            }
            if TALLY {
                p.damping_w += damping_w[l];
                p.friction_w += friction_w[l];
            }
        }
        k += cnt;
    }
    // SAFETY: partial b belongs to block b.
    unsafe {
        let q = c.parts.at(b);
        q.contacts = p.contacts;
        q.max_ratio = p.max_ratio;
        q.ratio_at = p.ratio_at;
        q.damping_w = p.damping_w;
        q.friction_w = p.friction_w;
    }
}

/// [`pair_block`] compiled for AVX2 (chosen at run time; the arithmetic and so the bits are the same).
///
/// # Safety
/// As [`pair_block`], and the CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn pair_block_avx2<L: ContactLaw, const TALLY: bool, const SCATTER: bool>(c: &PairCtx<'_, L>, b: usize) {
    // SAFETY: forwarded.
    unsafe { pair_block::<L, TALLY, SCATTER>(c, b) }
}

/// Whether this CPU runs the AVX2 build of the pair kernel (detected once; `AGGPACK_NO_AVX2` set in the
/// environment forces the baseline build, for comparisons).
fn use_avx2() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            std::env::var_os("AGGPACK_NO_AVX2").is_none() && std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// Runs `f(b)` for every block `b` of `split[0]..split[last]`: without a pool, in ascending order; on the crew
/// this thread leads, thread `t` takes range `split[t]..split[t + 1]`, in ascending order (so that the two
/// threads of a crew of two never run their blocks at the cut at the same time: `crew::member_blocks`), and a
/// thread done with its range takes the blocks the other has not reached; else as a rayon parallel loop over
/// single blocks. `f` must give the same result whichever
/// thread runs a block and in whatever order: the kernel that sums the partner sides (which needs each group's
/// blocks in turn on one thread) runs here only without a pool, on a crew as the first part of
/// `crew::run_two_if_leading`, where no block changes hands.
fn run_blocks(pool: Option<&std::sync::Arc<rayon::ThreadPool>>, split: &[usize], f: impl Fn(usize) + Sync + Send) {
    let nb = *split.last().unwrap_or(&0);
    match pool {
        None => (0..nb).for_each(f),
        // Inside a run (`Scene::in_pool`) the crew's member t runs range t at every stage, so a block's spheres
        // and slots stay in one core's cache from stage to stage and step to step; a member that finishes early
        // takes the blocks another has not reached, from the end of that range. A lone step lets rayon share
        // single blocks out (a sleeping thread then costs no wait). Which thread runs a block does not change
        // any result.
        Some(p) => {
            if crate::crew::leading_members(p) + 1 != split.len() || !crate::crew::run_if_leading(p, split, &f) {
                p.install(|| {
                    use rayon::prelude::*;
                    (0..nb).into_par_iter().with_max_len(1).for_each(f)
                });
            }
        }
    }
}

/// The storage indices `lo..hi` of block `b` of `n` entries: empty for the spacer block, which starts at
/// `spacer` (`usize::MAX` when the scene has none; [`SPACER_MIN_SPHERES`]).
#[inline(always)]
fn block_span(b: usize, n: usize, spacer: usize) -> (usize, usize) {
    let lo = b * BLOCK;
    if lo == spacer {
        (lo, lo)
    } else {
        (lo, ((b + 1) * BLOCK).min(n))
    }
}

/// The order that puts the `spacers` just past the first `at` entries of `spheres` (both lists of storage
/// indices).
fn spacer_at(spheres: &[u32], spacers: &[u32], at: usize) -> Vec<u32> {
    let at = at.min(spheres.len() / BLOCK * BLOCK);
    spheres[..at].iter().chain(spacers).chain(&spheres[at..]).copied().collect()
}

/// `parts + 1` block indices cutting blocks of the given costs into contiguous ranges of about equal cost.
fn balanced_ranges(cost: &[f64], parts: usize) -> Vec<usize> {
    let total: f64 = cost.iter().sum();
    let mut cut = vec![0usize];
    let mut acc = 0.0;
    for (b, c) in cost.iter().enumerate() {
        acc += c;
        while cut.len() < parts && acc >= total * cut.len() as f64 / parts as f64 {
            cut.push(b + 1);
        }
    }
    cut.resize(parts + 1, cost.len());
    cut
}

/// The threads of a scene ([`Scene::thread_team`]).
#[derive(Clone)]
pub struct ThreadTeam(Option<std::sync::Arc<rayon::ThreadPool>>);

impl ThreadTeam {
    /// Runs `f` with the threads held as a crew, as [`Scene::in_pool`] does: every [`Scene::step`] of a scene
    /// of this team inside `f` runs its stages on the crew. Without threads (one-thread scene), or with more
    /// threads than the process has cores, it just runs `f` (the stages then go to rayon).
    /// While `f` runs, the other threads spin (then yield) waiting for stages: hold the team around stepping
    /// loops, not around long work of another kind. Results do not depend on it.
    pub fn hold<R>(&self, f: impl FnOnce() -> R) -> R {
        match &self.0 {
            Some(p) if crate::crew::leading_members(p) == 0 => crate::crew::with_crew(p, f),
            _ => f(),
        }
    }
}

impl std::fmt::Debug for ThreadTeam {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ThreadTeam({} threads)", self.0.as_ref().map_or(1, |p| p.current_num_threads()))
    }
}

/// A DEM scene with contact law `L`.
pub struct Scene<L: ContactLaw> {
    pub(crate) law: L,
    pub(crate) materials: Vec<Material>,
    pub(crate) spheres: Spheres,
    pub(crate) clumps: Option<Clumps>,
    pub(crate) walls: Vec<Wall>,
    /// Wall contact candidates (walls within r + skin at the last rebuild), per sphere in compressed rows.
    pub(crate) wall_cand_start: Vec<u32>,
    /// Wall index of each candidate.
    pub(crate) wall_cand: Vec<u16>,
    /// Contact history of each wall candidate.
    pub(crate) wall_hist: Vec<L::History>,
    /// Force on the sphere of each wall candidate in the last step (N); meaningful only where in touch.
    pub(crate) wall_f: Vec<V3>,
    /// Largest distance a wall point near the spheres may have travelled since the last rebuild (m).
    pub(crate) wall_travel_m: f64,
    /// Centre of the spheres at the last rebuild (m), for bounds on wall travel.
    pub(crate) wall_ref_c: V3,
    /// Radius about `wall_ref_c` holding every sphere with its radius and a skin at the last rebuild (m).
    pub(crate) wall_ref_r: f64,
    /// Wall shapes the last force evaluation used (to bound edits made through `wall_mut`).
    pub(crate) wall_shape_prev: Vec<WallShape>,
    pub(crate) nl: NeighborList,
    /// User index (order of addition) of the sphere stored at each position: the storage is sorted spatially
    /// (see [`SORT_INTERVAL_STEPS`]); every public output is in user order.
    pub(crate) user_of: Vec<u32>,
    /// Spheres of the scene (the storage may hold a spacer block more: [`SPACER_MIN_SPHERES`]); user indices
    /// from here on are the spacer's entries.
    pub(crate) n_user: usize,
    /// First storage index of the spacer block, or `usize::MAX` when the scene has none.
    pub(crate) spacer: usize,
    /// The step from which the next neighbour rebuild also sorts the storage.
    pub(crate) next_sort_step: u64,
    /// The spheres in user order, made on demand after each step.
    user_view: std::sync::OnceLock<Spheres>,
    /// The clumps with member indices in user order, made on demand after each step.
    user_clumps: std::sync::OnceLock<Option<Clumps>>,
    pub(crate) hist: Vec<L::History>,
    pub(crate) pair_f: Vec<V3>,
    /// Per slot, the partner's torque (N m); only with friction or rolling (the owner's side is summed in the
    /// pair kernel).
    pub(crate) pair_t: Vec<V3>,
    /// Per slot: whether its force, torque or history may be non-zero (it touched at its last evaluation), so
    /// separated slots cost a one-byte load instead of reading their force and history.
    pub(crate) active: Vec<bool>,
    /// Per sphere, the sum of gravity and its own slots' force and torque, written by the pair kernel and read
    /// by the gather (the gather's summation order, so results do not depend on it).
    own_ft: Vec<[f64; 6]>,
    /// Per block, the scratch list of touching (slot, owner) pairs of the pair kernel.
    touch_scratch: Vec<Vec<[u32; 2]>>,
    /// Per sphere, its position and radius in one 32-byte record (x, y, z, r), written with every position
    /// update (first half-step, clump motion, reorder, restore): pass 1 of the pair kernel reads a partner with
    /// one vector load ([`touch_scan`]).
    xr: Vec<[f64; 4]>,
    /// Per slot, its owner (derived from the list's `start` at every rebuild and restore).
    slot_owner: Vec<u32>,
    /// Per sphere and component, the half-step kick factors h / m and h / I (h = dt / 2), so that the first
    /// half-step runs as element-wise loops over the flattened arrays (SIMD) instead of sphere by sphere;
    /// recomputed after every reorder. The products are the ones the per-sphere form computes, so the same bits.
    kick3: (Vec<f64>, Vec<f64>),
    /// Per summation group and sphere, the partner side of its contacts (force, torque) with owners in that
    /// group, summed by the pair kernel on one or two threads (each thread runs one group, its blocks in
    /// ascending order, on both thread counts). A group's entries for its own
    /// spheres are zero between steps (reset by the gather after reading); those for the other group's spheres
    /// are zeroed by the group's thread at the start of its next pair stage, and both arrays at every neighbour
    /// rebuild. A sphere's force is (own + group 0) + group 1, with the same grouping on every thread count.
    rev_ft: [Vec<[f64; 6]>; 2],
    pub(crate) dt_s: f64,
    pub(crate) gravity: V3,
    pub(crate) cundall: f64,
    pub(crate) step: u64,
    pub(crate) time_s: f64,
    pub(crate) pool: Option<std::sync::Arc<rayon::ThreadPool>>,
    threads: usize,
    partials: Vec<Partial>,
    /// Block ranges of the threads (`threads + 1` block indices), balanced by work at each neighbour rebuild.
    split: Vec<usize>,
    /// First block of the second summation group (see `rev_ft`).
    group_split: usize,
    /// Per summation group, the sphere index range holding every partner of its slots outside its own spheres
    /// (empty when there is none).
    group_reach: [(usize, usize); 2],
    /// Per summation group, the spheres outside it that its slots have as partners (sorted): what its thread
    /// reads from the other thread's spheres, prefetched at the start of each stage on a crew of two.
    group_remote: [Vec<u32>; 2],
    wall_partials: Vec<[f64; 8]>,
    overlap_limit: f64,
    track_dissipation: bool,
    /// R* / r at a wall ([`WallRadius::factor`]).
    wall_r_eff: f64,
    pub(crate) ledger: EnergyLedger,
    pub(crate) stopped: Option<StopReport>,
    critical: CriticalDt,
    pub(crate) last: StepReport,
    crew_times: crate::crew::CrewTimes,
}

impl<L: ContactLaw> Scene<L> {
    /// The user index (order of addition to the builder) of the sphere stored at `internal`.
    #[inline]
    pub(crate) fn user_index(&self, internal: usize) -> usize {
        self.user_of[internal] as usize
    }
    /// The spheres, in user order (the order they were added: free spheres first, then clump members clump by
    /// clump). The engine stores them sorted in space; this is a copy in user order made on the first call
    /// after each step (O(N)), so read it when needed rather than every step of a long run.
    pub fn spheres(&self) -> &Spheres {
        self.user_view.get_or_init(|| {
            let mut v = self.spheres.scattered(&self.user_of);
            v.truncate(self.n_user);
            v
        })
    }
    /// The clumps, if any, with member indices in user order (a copy made on the first call after each step).
    pub fn clumps(&self) -> Option<&Clumps> {
        self.user_clumps
            .get_or_init(|| {
                self.clumps.as_ref().map(|c| {
                    let mut c = c.clone();
                    for m in c.members.iter_mut() {
                        *m = self.user_of[*m as usize];
                    }
                    c
                })
            })
            .as_ref()
    }
    /// Drops the user-order copies (the state changed).
    pub(crate) fn invalidate_views(&mut self) {
        self.user_view.take();
        self.user_clumps.take();
    }
    /// The walls (geometry, motion, last load).
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// A wall, to change its prescribed motion or its geometry between steps. Edits of the geometry are
    /// safe: before the next step the engine bounds how far the edit moved the wall surface near the spheres
    /// and adds it to the wall travel, so the wall candidate lists are rebuilt once it reaches skin/2
    /// (a plate moved by editing `shape` cannot pass through spheres unseen).
    pub fn wall_mut(&mut self, i: usize) -> Option<&mut Wall> {
        self.walls.get_mut(i)
    }
    /// The load on wall `i` during the last step.
    pub fn wall_load(&self, i: usize) -> Option<WallLoad> {
        self.walls.get(i).map(|w| w.load)
    }
    /// The materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }
    /// The contact law.
    pub fn law(&self) -> &L {
        &self.law
    }
    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }
    /// Gravity (m/s2).
    pub fn gravity_m_s2(&self) -> V3 {
        self.gravity
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }
    /// The critical time-step estimate the builder checked against.
    pub fn critical_dt(&self) -> CriticalDt {
        self.critical
    }
    /// The user index of the sphere at each storage position (the engine sorts its storage spatially every
    /// [`SORT_INTERVAL_STEPS`] steps, at a neighbour rebuild, for memory locality). Entries of
    /// `spheres().len()` and more mark the spacer block, storage that holds no sphere ([`SPACER_MIN_SPHERES`]).
    pub fn storage_order(&self) -> &[u32] {
        &self.user_of
    }
    /// The neighbour list (sphere indices are the engine's storage order, not the user's). With a spacer block
    /// ([`SPACER_MIN_SPHERES`]) its first entry holds [`SPACER_SLOTS`] slots with itself as partner, which no step
    /// evaluates; no other slot has a spacer entry as partner.
    pub fn neighbour_list(&self) -> &NeighborList {
        &self.nl
    }
    /// The report of the last step.
    pub fn last_report(&self) -> StepReport {
        self.last
    }
    /// Why the run stopped, if it did.
    pub fn stopped(&self) -> Option<StopReport> {
        self.stopped
    }
    /// Bytes stored per neighbour-list slot: partner and reverse index, pair force, the partner's torque (only
    /// with friction or rolling), the law's history and the slot's activity flag.
    pub fn bytes_per_contact(&self) -> usize {
        let torque = if L::TANGENTIAL || L::ROLLING { std::mem::size_of::<V3>() } else { 0 };
        2 * std::mem::size_of::<u32>()
            + std::mem::size_of::<V3>()
            + torque
            + std::mem::size_of::<L::History>()
            + std::mem::size_of::<bool>()
    }

    /// Advances one step and reports. Once a stop was detected, does nothing and returns the stop again.
    ///
    /// On a pool, one step runs its stages as rayon parallel loops over single blocks (a thread that is slow to
    /// wake costs no waiting; the gather then sums the partner sides from the slots); inside [`Self::run`] or
    /// [`Self::in_pool`] the stages go to the crew.
    pub fn step(&mut self) -> StepReport {
        match self.pool.clone() {
            Some(p) if crate::crew::leading_members(&p) == 0 => p.install(|| self.step_here()),
            _ => self.step_here(),
        }
    }

    /// [`Self::step`] on the calling thread (inside [`Self::in_pool`] when there is a pool).
    fn step_here(&mut self) -> StepReport {
        if let Some(s) = self.stopped {
            return StepReport { stop: Some(s), ..self.last };
        }
        self.invalidate_views();
        let dt = self.dt_s;
        self.first_half();
        let max_disp2 = self.partials.iter().map(|p| p.max_disp2).fold(0.0, f64::max);
        let nonfinite = self.partials.iter().find_map(|p| p.nonfinite);
        self.step += 1;
        self.time_s = self.step as f64 * dt;
        if let Some(i) = nonfinite {
            return self.stop_now(StopReason::NonFinite, i as usize);
        }
        let rebuilt = self.nl.needs_rebuild(max_disp2) || 2.0 * self.wall_travel_m > self.nl.skin_m;
        if rebuilt {
            if self.step >= self.next_sort_step {
                self.sort_spheres();
                self.next_sort_step = self.step + SORT_INTERVAL_STEPS;
            }
            self.rebuild_neighbours();
        }
        self.forces_and_final_kick(true);
        let rep = self.reduce(rebuilt, dt);
        self.last = rep;
        rep
    }

    /// Runs up to `n` steps; stops early if a step stops. Returns the last report.
    pub fn run(&mut self, n: u64) -> StepReport {
        self.in_pool(|s| {
            let mut rep = s.last;
            for _ in 0..n {
                rep = s.step_here();
                if rep.stop.is_some() {
                    break;
                }
            }
            rep
        })
    }

    /// A handle on the scene's threads, to hold them as a crew around a loop that also borrows the scene
    /// ([`ThreadTeam::hold`]; what [`Self::in_pool`] does for a closure that gets the scene).
    pub fn thread_team(&self) -> ThreadTeam {
        ThreadTeam(self.pool.clone())
    }

    /// Runs `f` with the scene's threads held as a crew (directly without a pool): `f` runs on the calling
    /// thread, the pool's other threads spin waiting for its stages, and each thread runs the same range of blocks
    /// at every stage (`crew` module: no fork-join and no sleeping thread to wake per stage, and each block's
    /// data stays in one core's cache). [`Self::run`] holds the crew for its steps; a driver that steps a scene
    /// in its own loop gets the same by wrapping the loop in this (while `f` runs, the other threads spin, so
    /// keep long serial work outside). Results do not depend on it.
    pub fn in_pool<R>(&mut self, f: impl FnOnce(&mut Self) -> R) -> R {
        match self.pool.clone() {
            Some(p) if crate::crew::leading_members(&p) == 0 => {
                let (r, times) = crate::crew::with_crew_timed(&p, || f(self));
                if let Some(t) = times {
                    self.crew_times.add(&t);
                }
                r
            }
            _ => f(self),
        }
    }

    /// The load balance between this scene's threads: how long its [`Self::run`] and [`Self::in_pool`] calls
    /// held them as a crew since the scene was built, and how long each waited for the others in that time
    /// (member 0 is the calling thread). Empty on one thread, or where the pool has more threads than the
    /// process has cores (no crew is made then). A diagnostic: it does not affect any result.
    pub fn crew_times(&self) -> &crate::crew::CrewTimes {
        &self.crew_times
    }

    /// A neighbour pair whose centres coincide (storage order), if any.
    fn coincident_pair(&self) -> Option<(usize, usize)> {
        let (x, r) = (&self.spheres.pos, &self.spheres.radius);
        let nl = &self.nl;
        self.sphere_indices().find_map(|i| {
            (nl.start[i] as usize..nl.start[i + 1] as usize).map(|s| nl.partner[s] as usize).find_map(|j| {
                let d = sub(x[i], x[j]);
                (dot(d, d) <= (1e-12 * (r[i] + r[j])).powi(2)).then_some((i, j))
            })
        })
    }

    /// The time step to suggest after a stop: half the current one, and no more than the admissible step of
    /// the critical estimate (a run with `allow_unsafe_dt` may be far above it).
    fn suggested_dt(&self) -> f64 {
        (0.5 * self.dt_s).min(self.admissible_dt())
    }

    /// The admissible step of the critical estimate: its default safety fraction times the critical step.
    fn admissible_dt(&self) -> f64 {
        self.critical.default_safety * self.critical.dt_s
    }

    /// Stops with `particle` given in storage order.
    fn stop_now(&mut self, reason: StopReason, particle: usize) -> StepReport {
        let particle = self.user_index(particle);
        let s = StopReport {
            reason,
            step: self.step,
            particle,
            suggested_dt_s: self.suggested_dt(),
            dt_s: self.dt_s,
            admissible_dt_s: self.admissible_dt(),
        };
        self.stopped = Some(s);
        self.last = StepReport { step: self.step, time_s: self.time_s, stop: Some(s), ..self.last };
        self.last
    }

    /// Sorts the sphere storage spatially (cell order, ties by storage index) and moves every per-sphere and
    /// per-slot array with it; `user_of` keeps the user order. Ownership of a pair does not change (ties are
    /// broken by user index), so histories keep their sign.
    ///
    /// The spacer block keeps its place among the spheres: as many spheres before it as before the sort (at
    /// construction, half the blocks); the next [`Self::place_spacer`] moves it to the groups' cut.
    fn sort_spheres(&mut self) {
        let n_user = self.n_user;
        let (real, spacers): (Vec<u32>, Vec<u32>) =
            (0..self.spheres.len() as u32).partition(|&k| (self.user_of[k as usize] as usize) < n_user);
        let order = if spacers.is_empty() {
            crate::neighbor::spatial_order(&self.spheres.pos, &self.spheres.radius, self.nl.skin_m)
        } else {
            let pos: Vec<V3> = real.iter().map(|&k| self.spheres.pos[k as usize]).collect();
            let rad: Vec<f64> = real.iter().map(|&k| self.spheres.radius[k as usize]).collect();
            let sorted: Vec<u32> = crate::neighbor::spatial_order(&pos, &rad, self.nl.skin_m)
                .into_iter()
                .map(|o| real[o as usize])
                .collect();
            let at = if self.spacer == usize::MAX { n_user.div_ceil(BLOCK) / 2 * BLOCK } else { self.spacer };
            spacer_at(&sorted, &spacers, at)
        };
        self.reorder(&order);
    }

    /// Moves the spacer block to just past the first `blocks` blocks of spheres, the spheres keeping their order:
    /// every array is rotated by one block (the per-slot arrays by the spacer's slots) between the spacer's old
    /// and new place, and the partners are renumbered in one pass. The cut often steps back and forth by one
    /// block from rebuild to rebuild (20 moves in 41 rebuilds while 20k spheres settle), so this costs a few
    /// blocks' worth of copying where a full re-order ([`Self::reorder`]) would copy and re-sort everything.
    fn move_spacer(&mut self, blocks: usize) {
        if self.spacer == usize::MAX {
            return;
        }
        let (a, c) = (self.spacer / BLOCK, blocks.min(self.n_user / BLOCK));
        if a == c {
            return;
        }
        let (lo, hi) = (a.min(c) * BLOCK, (a.max(c) + 1) * BLOCK);
        // Up: the spacer sits first in lo..hi and goes last (rotate left); down: the reverse.
        let up = c > a;
        fn rot<T>(v: &mut [T], lo: usize, hi: usize, k: usize, left: bool) {
            if v.len() >= hi {
                if left {
                    v[lo..hi].rotate_left(k);
                } else {
                    v[lo..hi].rotate_right(k);
                }
            }
        }
        let (old0, new0) = (a * BLOCK, c * BLOCK);
        let map = |k: u32| -> u32 {
            let ku = k as usize;
            if ku < lo || ku >= hi {
                k
            } else if (old0..old0 + BLOCK).contains(&ku) {
                (ku - old0 + new0) as u32
            } else if up {
                k - BLOCK as u32
            } else {
                k + BLOCK as u32
            }
        };
        let b = BLOCK;
        let sp = &mut self.spheres;
        for v in [&mut sp.pos, &mut sp.vel, &mut sp.omega, &mut sp.force, &mut sp.torque] {
            rot(v, lo, hi, b, up);
        }
        for v in [&mut sp.radius, &mut sp.mass_kg, &mut sp.inv_mass, &mut sp.inv_inertia] {
            rot(v, lo, hi, b, up);
        }
        rot(&mut sp.material, lo, hi, b, up);
        rot(&mut sp.body, lo, hi, b, up);
        rot(&mut self.user_of, lo, hi, b, up);
        rot(&mut self.xr, lo, hi, b, up);
        rot(&mut self.own_ft, lo, hi, b, up);
        for v in self.rev_ft.iter_mut() {
            rot(v, lo, hi, b, up);
        }
        rot(&mut self.kick3.0, 3 * lo, 3 * hi, 3 * b, up);
        rot(&mut self.kick3.1, 3 * lo, 3 * hi, 3 * b, up);
        if let Some(cl) = self.clumps.as_mut() {
            for m in cl.members.iter_mut() {
                *m = map(*m);
            }
        }
        // Compressed rows (the list, the wall candidates): rotate the row lengths, sum them again from `lo`.
        fn rows(start: &mut [u32], lo: usize, hi: usize, up: bool) {
            if start.len() > hi {
                let mut len: Vec<u32> = (lo..hi).map(|k| start[k + 1] - start[k]).collect();
                rot(&mut len, 0, hi - lo, BLOCK, up);
                for (k, l) in (lo..hi).zip(len) {
                    start[k + 1] = start[k] + l;
                }
            }
        }
        let nl = &mut self.nl;
        rot(&mut nl.pos_at_build, lo, hi, b, up);
        if nl.start.len() > hi {
            let (s_lo, s_hi) = (nl.start[lo] as usize, nl.start[hi] as usize);
            let pad = (nl.start[old0 + 1] - nl.start[old0]) as usize;
            for j in nl.partner.iter_mut() {
                *j = map(*j);
            }
            rot(&mut nl.partner, s_lo, s_hi, pad, up);
            rot(&mut self.hist, s_lo, s_hi, pad, up);
            rot(&mut self.pair_f, s_lo, s_hi, pad, up);
            rot(&mut self.pair_t, s_lo, s_hi, pad, up);
            rot(&mut self.active, s_lo, s_hi, pad, up);
            rows(&mut nl.start, lo, hi, up);
            let n = self.spheres.len();
            nl.rebuild_reverse(n);
        }
        // The spacer has no wall candidates: only the row lengths move.
        rows(&mut self.wall_cand_start, lo, hi, up);
        self.invalidate_views();
        self.locate_spacer();
        debug_assert_eq!(self.spacer, new0);
    }

    /// Re-orders the storage (the sphere stored at `order[k]` moves to `k`) and moves every per-sphere and
    /// per-slot array with it.
    fn reorder(&mut self, order: &[u32]) {
        if order.iter().enumerate().all(|(k, &o)| k == o as usize) {
            self.locate_spacer();
            return;
        }
        let n = order.len();
        let mut inv = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            inv[o as usize] = k as u32;
        }
        self.spheres.permute(order);
        self.refresh_kick3();
        self.refresh_xr();
        self.user_of = order.iter().map(|&o| self.user_of[o as usize]).collect();
        self.locate_spacer();
        if let Some(cl) = self.clumps.as_mut() {
            for m in cl.members.iter_mut() {
                *m = inv[*m as usize];
            }
        }
        let map = self.nl.renumber(order, &inv);
        if !map.is_empty() {
            self.hist = map.iter().map(|&s| self.hist[s as usize]).collect();
            self.pair_f = map.iter().map(|&s| self.pair_f[s as usize]).collect();
            if !self.pair_t.is_empty() {
                self.pair_t = map.iter().map(|&s| self.pair_t[s as usize]).collect();
            }
            self.active = map.iter().map(|&s| self.active[s as usize]).collect();
        }
        if self.wall_cand_start.len() == n + 1 {
            let mut start = Vec::with_capacity(n + 1);
            let mut cand = Vec::with_capacity(self.wall_cand.len());
            let mut hist = Vec::with_capacity(self.wall_cand.len());
            let mut wf = Vec::with_capacity(self.wall_cand.len());
            start.push(0u32);
            for &o in order {
                for c in self.wall_cand_start[o as usize] as usize..self.wall_cand_start[o as usize + 1] as usize {
                    cand.push(self.wall_cand[c]);
                    hist.push(self.wall_hist[c]);
                    wf.push(self.wall_f[c]);
                }
                start.push(cand.len() as u32);
            }
            self.wall_cand_start = start;
            self.wall_cand = cand;
            self.wall_hist = hist;
            self.wall_f = wf;
        }
    }

    /// The storage indices of the spacer block (empty when the scene has none).
    pub(crate) fn spacer_range(&self) -> std::ops::Range<usize> {
        if self.spacer == usize::MAX {
            0..0
        } else {
            self.spacer..self.spacer + BLOCK
        }
    }

    /// The storage indices that hold spheres (all but the spacer block's) that the neighbour list covers.
    pub(crate) fn sphere_indices(&self) -> impl Iterator<Item = usize> + '_ {
        let n = self.nl.start.len().saturating_sub(1);
        let spacer = self.spacer_range();
        (0..n).filter(move |k| !spacer.contains(k))
    }

    /// Gives every array a step writes its free tail ([`TAIL_BYTES`]); after each rebuild and restore.
    pub(crate) fn pad_tails(&mut self) {
        let sp = &mut self.spheres;
        for v in [&mut sp.pos, &mut sp.vel, &mut sp.omega, &mut sp.force, &mut sp.torque, &mut self.wall_f] {
            pad_tail(v);
        }
        for v in [&mut self.pair_f, &mut self.pair_t] {
            pad_tail(v);
        }
        pad_tail(&mut self.xr);
        let [r0, r1] = &mut self.rev_ft;
        for v in [&mut self.own_ft, r0, r1] {
            pad_tail(v);
        }
        pad_tail(&mut self.kick3.0);
        pad_tail(&mut self.kick3.1);
        pad_tail(&mut self.hist);
        pad_tail(&mut self.wall_hist);
        pad_tail(&mut self.active);
        pad_tail(&mut self.partials);
    }

    /// Finds the spacer block in the storage (from `user_of`).
    pub(crate) fn locate_spacer(&mut self) {
        let n_user = self.n_user as u32;
        self.spacer = self.user_of.iter().position(|&u| u >= n_user).unwrap_or(usize::MAX);
        debug_assert!(self.spacer == usize::MAX || self.spacer.is_multiple_of(BLOCK));
    }

    /// The pair kernel's work in each block (about 6 units per touching slot at the last rebuild, 1 per slot, 1
    /// per sphere), from the list and the positions at its build; 0 for the spacer block.
    fn block_costs(&self) -> Vec<f64> {
        let n = self.spheres.len();
        let nb = self.partials.len();
        let nl = &self.nl;
        let r = &self.spheres.radius;
        let x = &nl.pos_at_build;
        (0..nb)
            .map(|b| {
                let (lo, hi) = block_span(b, n, self.spacer);
                let mut c = 0.0;
                if nl.start.len() == n + 1 && x.len() == n {
                    for i in lo..hi {
                        c += 1.0;
                        for s in nl.start[i] as usize..nl.start[i + 1] as usize {
                            let j = nl.partner[s] as usize;
                            let d = sub(x[i], x[j]);
                            let rs = r[i] + r[j];
                            c += if dot(d, d) < rs * rs { 7.0 } else { 1.0 };
                        }
                    }
                }
                c
            })
            .collect()
    }

    /// Moves the spacer block to the cut that balances the pair kernel's work between the two summation groups
    /// (the cut a scene without a spacer takes: the same blocks of spheres on either side).
    /// Returns the block costs for the storage as it is after the move.
    fn place_spacer(&mut self) -> Vec<f64> {
        let cost = self.block_costs();
        if self.spacer == usize::MAX {
            return cost;
        }
        let sb = self.spacer / BLOCK;
        let mut real = cost.clone();
        real.remove(sb);
        let cut = balanced_ranges(&real, 2)[1];
        if cut == sb {
            return cost;
        }
        self.move_spacer(cut);
        // A block's cost depends on its spheres alone, and every block but the spacer's keeps its spheres.
        real.insert(self.spacer / BLOCK, 0.0);
        debug_assert_eq!(real, self.block_costs());
        real
    }

    fn rebuild_neighbours(&mut self) {
        let old_hist = std::mem::take(&mut self.hist);
        // With room for its free tail (`pad_tails`), so that it is not copied again.
        let tail = TAIL_BYTES.div_ceil(std::mem::size_of::<L::History>().max(1));
        let mut new_hist: Vec<L::History> = Vec::with_capacity(old_hist.len() + 64 + tail);
        let body: &[u32] = &self.spheres.body;
        let skip = self.spacer_range();
        let pad = if skip.is_empty() { 0 } else { SPACER_SLOTS };
        let inp =
            BuildInput { pos: &self.spheres.pos, radius: &self.spheres.radius, body, tie: &self.user_of, skip, pad };
        // The owners' lists are found block by block on the scene's threads (the crew, inside a run).
        let (pool, split, nb) = (self.pool.as_ref(), &self.split, self.partials.len());
        self.nl.build_chunked(
            &inp,
            BLOCK,
            |chunks, find| {
                if chunks == nb && split.last() == Some(&nb) {
                    run_blocks(pool, split, find)
                } else {
                    (0..chunks).for_each(find)
                }
            },
            |_, old| {
                new_hist.push(old.map(|o| old_hist[o]).unwrap_or_default());
            },
        );
        self.hist = new_hist;
        self.rebuild_wall_candidates();
        let m = self.nl.len();
        self.pair_f.resize(m, [0.0; 3]);
        if L::TANGENTIAL || L::ROLLING {
            self.pair_t.resize(m, [0.0; 3]);
        }
        // Slots moved: mark all possibly set, so the next evaluation resets the separated ones.
        self.active.clear();
        self.active.resize(m, true);
        let cost = self.place_spacer();
        self.balance_split_with(cost);
        self.refresh_slot_owner();
        self.pad_tails();
    }

    /// The two summation groups and the threads' block ranges, balanced by the pair kernel's work in each block
    /// (about 6 units per touching slot at the last rebuild, 1 per slot, 1 per sphere): recomputed at every
    /// neighbour rebuild and on restore from the list and the positions at its build, so it does not depend on
    /// the thread count.
    pub(crate) fn balance_split(&mut self) {
        let cost = self.block_costs();
        self.balance_split_with(cost);
    }

    /// [`Self::balance_split`] with the block costs given ([`Self::block_costs`]).
    fn balance_split_with(&mut self, cost: Vec<f64>) {
        let n = self.spheres.len();
        let nb = self.partials.len();
        let nl = &self.nl;
        // With a spacer block, group 1 starts past it (`place_spacer` put it at the balanced cut).
        self.group_split =
            if self.spacer == usize::MAX { balanced_ranges(&cost, 2)[1] } else { self.spacer / BLOCK + 1 };
        let cut = (self.group_split * BLOCK).min(n);
        self.group_reach = [(0, cut), (cut, n)].map(|(lo, hi)| {
            let mut reach = (usize::MAX, 0);
            if nl.start.len() == n + 1 {
                for &j in &nl.partner[nl.start[lo] as usize..nl.start[hi] as usize] {
                    let j = j as usize;
                    if j < lo || j >= hi {
                        reach = (reach.0.min(j), reach.1.max(j + 1));
                    }
                }
            }
            if reach.0 >= reach.1 {
                (0, 0)
            } else {
                reach
            }
        });
        self.group_remote = [(0, cut), (cut, n)].map(|(lo, hi)| {
            let mut v: Vec<u32> = if nl.start.len() == n + 1 {
                nl.partner[nl.start[lo] as usize..nl.start[hi] as usize]
                    .iter()
                    .copied()
                    .filter(|&j| (j as usize) < lo || j as usize >= hi)
                    .collect()
            } else {
                Vec::new()
            };
            v.sort_unstable();
            v.dedup();
            v
        });
        // Sums beyond a group's own spheres are reset lazily (see `pair_block`): with new groups, start clean.
        for r in self.rev_ft.iter_mut() {
            r.fill([0.0; 6]);
        }
        let nt = self.split.len() - 1;
        self.split = if nt == 2 { vec![0, self.group_split, nb] } else { balanced_ranges(&cost, nt) };
    }

    /// Wall candidates: walls within r + skin of each sphere; histories carried over by (sphere, wall).
    fn rebuild_wall_candidates(&mut self) {
        let n = self.spheres.len();
        let skin = self.nl.skin_m;
        let old_start = std::mem::take(&mut self.wall_cand_start);
        let old_cand = std::mem::take(&mut self.wall_cand);
        let old_hist = std::mem::take(&mut self.wall_hist);
        self.wall_travel_m = 0.0;
        if self.walls.is_empty() {
            return;
        }
        self.wall_cand_start.reserve(n + 1);
        self.wall_cand_start.push(0);
        let r_max = self.spheres.radius_range().1;
        let spacer = self.spacer_range();
        let real = || self.spheres.pos.iter().enumerate().filter(|(k, _)| !spacer.contains(k)).map(|(_, x)| x);
        let (lo, hi) = real().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), x| {
            ([lo[0].min(x[0]), lo[1].min(x[1]), lo[2].min(x[2])], [hi[0].max(x[0]), hi[1].max(x[1]), hi[2].max(x[2])])
        });
        let c = scale(add(lo, hi), 0.5);
        let reach = real().map(|x| crate::math::norm(sub(*x, c))).fold(0.0, f64::max);
        self.wall_ref_c = c;
        self.wall_ref_r = reach + r_max + skin;
        for k in 0..n {
            if spacer.contains(&k) {
                self.wall_cand_start.push(self.wall_cand.len() as u32);
                continue;
            }
            let x = self.spheres.pos[k];
            let r = self.spheres.radius[k];
            let (os, oe) =
                if k + 1 < old_start.len() { (old_start[k] as usize, old_start[k + 1] as usize) } else { (0, 0) };
            for (w, wall) in self.walls.iter().enumerate() {
                if crate::walls::sphere_wall_near(&wall.shape, x, r, skin) {
                    let h = (os..oe).find(|&c| old_cand[c] as usize == w).map(|c| old_hist[c]).unwrap_or_default();
                    self.wall_cand.push(w as u16);
                    self.wall_hist.push(h);
                }
            }
            self.wall_cand_start.push(self.wall_cand.len() as u32);
        }
        self.wall_f.clear();
        self.wall_f.resize(self.wall_cand.len(), [0.0; 3]);
    }

    /// Recomputes [`Self::xr`] from the positions and radii.
    pub(crate) fn refresh_xr(&mut self) {
        let sp = &self.spheres;
        self.xr = sp.pos.iter().zip(&sp.radius).map(|(x, &r)| [x[0], x[1], x[2], r]).collect();
        pad_tail(&mut self.xr);
    }

    /// Recomputes [`Self::slot_owner`] from the neighbour list.
    pub(crate) fn refresh_slot_owner(&mut self) {
        let st = &self.nl.start;
        self.slot_owner.clear();
        for i in 0..st.len().saturating_sub(1) {
            self.slot_owner.extend(std::iter::repeat_n(i as u32, (st[i + 1] - st[i]) as usize));
        }
    }

    /// Recomputes [`Self::kick3`] from the masses and inertias in storage order.
    pub(crate) fn refresh_kick3(&mut self) {
        let h = 0.5 * self.dt_s;
        let sp = &self.spheres;
        let rep3 = |v: &[f64]| v.iter().flat_map(|&a| [h * a; 3]).collect::<Vec<f64>>();
        self.kick3 = (rep3(&sp.inv_mass), rep3(&sp.inv_inertia));
        pad_tail(&mut self.kick3.0);
        pad_tail(&mut self.kick3.1);
    }

    /// Kick, drift, wall motion, clump motion; fills `partials` with displacement and finiteness.
    fn first_half(&mut self) {
        let dt = self.dt_s;
        let h = 0.5 * dt;
        let n = self.spheres.len();
        if self.kick3.0.len() != 3 * n {
            self.refresh_kick3();
        }
        let (hm3, hi3) = (&self.kick3.0, &self.kick3.1);
        let sp = &mut self.spheres;
        let pos = Shared::new(&mut sp.pos);
        let vel = Shared::new(&mut sp.vel);
        let om = Shared::new(&mut sp.omega);
        let parts = Shared::new(&mut self.partials);
        let force = &sp.force;
        let torque = &sp.torque;
        let at_build = &self.nl.pos_at_build;
        if self.xr.len() != n {
            self.xr.resize(n, [0.0; 4]);
        }
        let xr = Shared::new(&mut self.xr);
        let radius: &[f64] = &sp.radius;
        // On two threads, each group's thread asks early for the cache lines it shares with the other.
        let pf_on = self.split.len() == 3;
        let (remote, gsplit, nbk) = (&self.group_remote, self.group_split, self.partials.len());
        let spacer = self.spacer;
        run_blocks(self.pool.as_ref(), &self.split, |b| {
            let (lo, hi) = block_span(b, n, spacer);
            if pf_on && opens_group(b, gsplit, nbk) {
                // This group's spheres that the other group's contacts read: take their lines for writing now.
                let other = &remote[(b < gsplit) as usize];
                prefetch_rows::<true>(xr.0 as *const u8, 32, 32, other);
            }
            let mut p = Partial::default();
            // Kick and drift as element-wise loops over the block's flattened components (they vectorise; the
            // per-sphere form v + (h / m) f does the same operations on the same values).
            // SAFETY: block b touches only spheres lo..hi and partial b.
            let (x, v, w) = unsafe { (pos.slice(lo, hi), vel.slice(lo, hi), om.slice(lo, hi)) };
            let (x, v, w) = (x.as_flattened_mut(), v.as_flattened_mut(), w.as_flattened_mut());
            let (f, t) = (force[lo..hi].as_flattened(), torque[lo..hi].as_flattened());
            let (hm, hii) = (&hm3[3 * lo..3 * hi], &hi3[3 * lo..3 * hi]);
            let mut bad = false;
            for e in 0..x.len() {
                v[e] += hm[e] * f[e];
                w[e] += hii[e] * t[e];
                x[e] += dt * v[e];
                bad |= !finite_nb(x[e]) | !finite_nb(v[e]);
            }
            // SAFETY: as above.
            for (k, q) in unsafe { xr.slice(lo, hi) }.iter_mut().enumerate() {
                *q = [x[3 * k], x[3 * k + 1], x[3 * k + 2], radius[lo + k]];
            }
            let ab = &at_build[lo..hi];
            // The largest |x - x_build|^2, in four independent running maxima (a single one is a chain of
            // dependent max operations, one per sphere); NaN never wins, as with f64::max.
            let mut m = [0.0f64; 4];
            let d2 = |i: usize| {
                let d = sub([x[3 * i], x[3 * i + 1], x[3 * i + 2]], ab[i]);
                dot(d, d)
            };
            let len = hi - lo;
            let mut i = 0;
            while i + 4 <= len {
                for (q, mq) in m.iter_mut().enumerate() {
                    let v = d2(i + q);
                    *mq = if v > *mq { v } else { *mq };
                }
                i += 4;
            }
            for k in i..len {
                let v = d2(k);
                m[0] = if v > m[0] { v } else { m[0] };
            }
            let (m01, m23) = (if m[1] > m[0] { m[1] } else { m[0] }, if m[3] > m[2] { m[3] } else { m[2] });
            p.max_disp2 = if m23 > m01 { m23 } else { m01 };
            if bad {
                // SAFETY: as above.
                p.nonfinite = (lo..hi)
                    .find(|&i| unsafe {
                        let (x, v) = (pos.at(i), vel.at(i));
                        !(x.iter().all(|c| c.is_finite()) && v.iter().all(|c| c.is_finite()))
                    })
                    .map(|i| i as u32);
            }
            // SAFETY: partial b belongs to block b.
            unsafe { *parts.at(b) = p };
        });
        let mut travel: f64 = 0.0;
        let (c, reach) = (self.wall_ref_c, self.wall_ref_r);
        for (wall, prev) in self.walls.iter_mut().zip(self.wall_shape_prev.iter_mut()) {
            // Edits through `wall_mut` since the last step, then the prescribed motion of this step.
            let edit = crate::walls::shape_change_bound(prev, &wall.shape, c, reach);
            let m = wall.motion;
            let arm = crate::math::norm(sub(m.pivot_m, c)) + reach;
            wall.advance(dt);
            let moved = (crate::math::norm(m.velocity_m_s) + crate::math::norm(m.angular_velocity_rad_s) * arm) * dt;
            travel = travel.max(edit + moved);
            *prev = wall.shape;
        }
        self.wall_travel_m += travel;
        if let Some(cl) = self.clumps.as_mut() {
            let mut md2: f64 = 0.0;
            for c in 0..cl.len() {
                let m = cl.mass_kg[c];
                cl.vel[c] = axpy(cl.vel[c], h / m, cl.force[c]);
                cl.pos[c] = axpy(cl.pos[c], dt, cl.vel[c]);
                cl.ang_mom[c] = axpy(cl.ang_mom[c], h, cl.torque[c]);
                let w0 = body_omega(cl.orientation[c], cl.principal_kg_m2[c], cl.ang_mom[c]);
                let q = quat_normalize(quat_mul(quat_from_rotation_vector(scale(w0, dt)), cl.orientation[c]));
                cl.orientation[c] = q;
                let w = body_omega(q, cl.principal_kg_m2[c], cl.ang_mom[c]);
                cl.omega[c] = w;
                for k in cl.member_start[c] as usize..cl.member_start[c + 1] as usize {
                    let s = cl.members[k] as usize;
                    let r = quat_rotate(q, cl.member_offset[k]);
                    sp.pos[s] = add(cl.pos[c], r);
                    self.xr[s] = [sp.pos[s][0], sp.pos[s][1], sp.pos[s][2], sp.radius[s]];
                    sp.vel[s] = add(cl.vel[c], cross(w, r));
                    sp.omega[s] = w;
                    let d = sub(sp.pos[s], self.nl.pos_at_build[s]);
                    md2 = md2.max(dot(d, d));
                }
                if !(cl.pos[c].iter().all(|v| v.is_finite()) && q.iter().all(|v| v.is_finite()))
                    && self.partials[0].nonfinite.is_none()
                {
                    self.partials[0].nonfinite = Some(cl.members[cl.member_start[c] as usize]);
                }
            }
            self.partials[0].max_disp2 = self.partials[0].max_disp2.max(md2);
        }
    }

    /// Pair kernel, force gather with walls and gravity, final kick (when `kick`), clump stage.
    fn forces_and_final_kick(&mut self, kick: bool) {
        let tally = self.track_dissipation;
        let walls = !self.walls.is_empty();
        let cundall = self.cundall > 0.0;
        match (tally, walls, cundall) {
            (false, false, false) => self.forces_impl::<false, false, false>(kick),
            (false, true, false) => self.forces_impl::<false, true, false>(kick),
            (true, false, false) => self.forces_impl::<true, false, false>(kick),
            (true, true, false) => self.forces_impl::<true, true, false>(kick),
            (false, false, true) => self.forces_impl::<false, false, true>(kick),
            (false, true, true) => self.forces_impl::<false, true, true>(kick),
            (true, false, true) => self.forces_impl::<true, false, true>(kick),
            (true, true, true) => self.forces_impl::<true, true, true>(kick),
        }
        if let Some(cl) = self.clumps.as_mut() {
            clump_second_half(
                cl,
                &mut self.spheres,
                self.gravity,
                self.cundall,
                if kick { 0.5 * self.dt_s } else { 0.0 },
                &mut self.partials[0],
            );
        }
    }

    #[allow(clippy::needless_range_loop)] // Index loops mirror the slot layout shared with other arrays.
    fn forces_impl<const TALLY: bool, const WALLS: bool, const CUNDALL: bool>(&mut self, kick: bool) {
        let n = self.spheres.len();
        if self.xr.len() != n {
            self.refresh_xr();
        }
        if self.slot_owner.len() != self.nl.len() {
            self.refresh_slot_owner();
        }
        debug_assert!(self
            .xr
            .iter()
            .zip(self.spheres.pos.iter().zip(&self.spheres.radius))
            .all(|(q, (x, &r))| q.map(f64::to_bits) == [x[0], x[1], x[2], r].map(f64::to_bits)));
        debug_assert!((0..self.nl.start.len().saturating_sub(1))
            .all(|i| { (self.nl.start[i]..self.nl.start[i + 1]).all(|s| self.slot_owner[s as usize] as usize == i) }));
        let dt = self.dt_s;
        let h = if kick { 0.5 * dt } else { 0.0 };
        let nb = self.partials.len();
        let nmat = self.materials.len();
        let law = &self.law;
        let torque_on = L::TANGENTIAL || L::ROLLING;
        debug_assert!(self.nl.partner.iter().all(|&j| (j as usize) < n));
        debug_assert_eq!(self.nl.start.len(), n + 1);
        if self.touch_scratch.len() != nb {
            self.touch_scratch.resize_with(nb, Vec::new);
        }
        // The gather's writes to the spheres (through these pointers) and the kernel's reads (through `ctx.sp`)
        // touch disjoint spheres whenever they run at the same time (`run_two_if_leading` below).
        let spm = &mut self.spheres;
        let force = Shared::new(&mut spm.force);
        let torque = Shared::new(&mut spm.torque);
        let vel = Shared::new(&mut spm.vel);
        let om = Shared::new(&mut spm.omega);
        let nl = &self.nl;
        let ctx = PairCtx::<L> {
            law,
            sp: &self.spheres,
            nl,
            hist: Shared::new(&mut self.hist),
            pf: Shared::new(&mut self.pair_f),
            pt: Shared::new(&mut self.pair_t),
            act: Shared::new(&mut self.active),
            parts: Shared::new(&mut self.partials),
            own: Shared::new(&mut self.own_ft),
            touch: Shared::new(&mut self.touch_scratch),
            xr: &self.xr,
            slot_owner: &self.slot_owner,
            rev: {
                let [a, b] = &mut self.rev_ft;
                [Shared::new(a), Shared::new(b)]
            },
            group_split: self.group_split,
            nb,
            group_reach: self.group_reach,
            group_remote: &self.group_remote,
            prefetch: self.split.len() == 3,
            gravity: self.gravity,
            dt,
            nmat,
            n,
            spacer: self.spacer,
        };
        // Stage InteractionLoop: the pair kernel over the half list, owners in fixed blocks (`pair_block`).
        // With `scatter` the kernel also sums each partner's side into its summation group's `rev_ft` (each group
        // is run by one thread, block after block, so the scatter cannot race); otherwise the gather sums it from
        // the slots, grouped the same way. Same order, same bits.
        let pool = self.pool.as_ref();
        // The kernel sums the partner sides itself when one thread runs each summation group: on one thread, or
        // on a crew of two (each member's range is one group); otherwise the gather sums them from the slots.
        let scatter = match pool {
            None => true,
            Some(p) => self.split.len() == 3 && crate::crew::leading_members(p) == 2,
        };
        let split = &self.split;
        #[cfg(target_arch = "x86_64")]
        // SAFETY: each block index is run once, the blocks of a group by one thread in turn; the CPU has AVX2.
        let pair_avx_s = |b| unsafe { pair_block_avx2::<L, TALLY, true>(&ctx, b) };
        #[cfg(target_arch = "x86_64")]
        // SAFETY: each block index is run once; the CPU has AVX2 (checked).
        let pair_avx = |b| unsafe { pair_block_avx2::<L, TALLY, false>(&ctx, b) };
        // SAFETY: each block index is run once, the blocks of a group by one thread in turn.
        let pair_s = |b| unsafe { pair_block::<L, TALLY, true>(&ctx, b) };
        // SAFETY: each block index is run once.
        let pair_g = |b| unsafe { pair_block::<L, TALLY, false>(&ctx, b) };
        let pair: &(dyn Fn(usize) + Sync) = match (use_avx2(), scatter) {
            #[cfg(target_arch = "x86_64")]
            (true, true) => &pair_avx_s,
            #[cfg(target_arch = "x86_64")]
            (true, false) => &pair_avx,
            (_, true) => &pair_s,
            (_, false) => &pair_g,
        };
        // Slots of owners in group 1 start here.
        let sph_split = (self.group_split * BLOCK).min(n);
        let group_slot = self.nl.start.get(sph_split).copied().unwrap_or(0) as usize;
        let reach = self.group_reach;
        let remote = &self.group_remote;
        let (gsplit, nbk) = (self.group_split, nb);
        let pf_on = scatter && self.split.len() == 3;
        let parts = Shared::new(&mut self.partials);
        let gravity = self.gravity;
        // Stage ForceGather (+ WallLoop, gravity, Cundall, final kick).
        let nw = self.walls.len();
        let walls = &self.walls;
        let wall_r_eff = self.wall_r_eff;
        let wh = Shared::new(&mut self.wall_hist);
        let wf = Shared::new(&mut self.wall_f);
        let wall_cand_start = &self.wall_cand_start;
        let wall_cand = &self.wall_cand;
        let wp = Shared::new(&mut self.wall_partials);
        let alpha = self.cundall;
        let spm = &self.spheres;
        let pos = &spm.pos;
        let radius = &spm.radius;
        let mass = &spm.mass_kg;
        let inv_m = &spm.inv_mass;
        let inv_i = &spm.inv_inertia;
        let material = &spm.material;
        let pair_f = &self.pair_f;
        let pair_t = &self.pair_t;
        let own_ft = &self.own_ft;
        let [rev0, rev1] = &mut self.rev_ft;
        let rev = [Shared::new(rev0), Shared::new(rev1)];
        // This group's spheres that the other group's contacts touched: their sums from the other thread (to
        // read), and their velocities (read by the other thread's kernel; to write).
        let gather_prefetch = |g: usize| {
            // Whole `Shared` values (a closure would otherwise capture the bare pointer fields).
            let (rv, v, w) = (rev, vel, om);
            let mine = &remote[1 - g];
            prefetch_rows::<false>(rv[1 - g].0 as *const u8, 48, 48, mine);
            prefetch_rows::<true>(v.0 as *const u8, 24, 24, mine);
            prefetch_rows::<true>(w.0 as *const u8, 24, 24, mine);
        };
        let spacer = self.spacer;
        let gather = |b: usize| {
            let (lo, hi) = block_span(b, n, spacer);
            // SAFETY: partial b and wall partials b*nw..(b+1)*nw belong to block b.
            let p = unsafe { parts.at(b) };
            if WALLS {
                for w in 0..nw {
                    // SAFETY: as above.
                    unsafe { *wp.at(b * nw + w) = [0.0; 8] };
                }
            }
            let (mut ke, mut pe, mut wall_power, mut wall_contacts) = (0.0, 0.0, 0.0, 0u32);
            let mut fastest = (0.0f64, 0u32);
            for k in lo..hi {
                let free = inv_m[k] != 0.0;
                let o = own_ft[k];
                // The partner side per summation group: 0 - (its slots' forces) and 0 + (their torques), in slot
                // order; summed by the kernel on one or two threads (and reset here for the next step), from the
                // slots otherwise. Then (own + group 0) + group 1.
                // A group's sum is read only where it can be non-zero (the group's own spheres and its partners
                // beyond them, `reach`); elsewhere it is +0.0, added as such (same bits), and its cache lines stay
                // with the thread that writes them.
                let [(rf0, rt0), (rf1, rt1)] = if scatter {
                    #[inline(always)]
                    fn take(rev: Shared<[f64; 6]>, k: usize, read: bool, own: bool) -> (V3, V3) {
                        if read {
                            // SAFETY: sphere k belongs to the caller's block, so no other block reads or resets
                            // this group's rev[k].
                            unsafe {
                                let r = rev.at(k);
                                let v = *r;
                                // A group's sums beyond its own spheres are zeroed by the group's thread at the
                                // start of its next pair stage (`pair_block`), so their cache lines do not
                                // go back and forth between the cores here.
                                if own {
                                    *r = [0.0; 6];
                                }
                                ([v[0], v[1], v[2]], [v[3], v[4], v[5]])
                            }
                        } else {
                            ([0.0; 3], [0.0; 3])
                        }
                    }
                    let in1 = k >= sph_split;
                    [
                        take(rev[0], k, !in1 || (reach[0].0 <= k && k < reach[0].1), !in1),
                        take(rev[1], k, in1 || (reach[1].0 <= k && k < reach[1].1), in1),
                    ]
                } else {
                    let mut acc = [([0.0; 3], [0.0; 3]); 2];
                    let mut add_slot = |g: usize, s: u32| {
                        // SAFETY: every reverse slot is a slot index < partner.len() = pair_f.len() (= pair_t.len()
                        // when torques are on), built so by the collider and on restore.
                        let s = s as usize;
                        let a = &mut acc[g];
                        a.0 = sub(a.0, unsafe { *pair_f.get_unchecked(s) });
                        if torque_on {
                            // SAFETY: as above.
                            a.1 = add(a.1, unsafe { *pair_t.get_unchecked(s) });
                        }
                    };
                    // The kernel's order: each group's slots ascending (blocks ascending, slots ascending within a
                    // block; the reverse slots of k are ascending).
                    let seg = &nl.rev_slot[nl.rev_start[k] as usize..nl.rev_start[k + 1] as usize];
                    let cut = seg.partition_point(|&s| (s as usize) < group_slot);
                    seg[..cut].iter().for_each(|&s| add_slot(0, s));
                    seg[cut..].iter().for_each(|&s| add_slot(1, s));
                    acc
                };
                let mut f = add(add([o[0], o[1], o[2]], rf0), rf1);
                let mut t = add(add([o[3], o[4], o[5]], rt0), rt1);
                // SAFETY: sphere k belongs to block b.
                let (v, w) = unsafe { (vel.at(k), om.at(k)) };
                if WALLS {
                    let x = pos[k];
                    let r = radius[k];
                    for cidx in wall_cand_start[k] as usize..wall_cand_start[k + 1] as usize {
                        let wi = wall_cand[cidx] as usize;
                        let wall = &walls[wi];
                        // SAFETY: candidate cidx belongs to sphere k, so to block b.
                        let hs = unsafe { wh.at(cidx) };
                        let Some((en, delta, c)) = sphere_wall(&wall.shape, x, r) else {
                            if *hs != L::History::default() {
                                *hs = L::History::default();
                            }
                            continue;
                        };
                        let vw = wall.velocity_at(c);
                        let vr = sub(*v, vw);
                        let vn = dot(vr, en);
                        let cr = r - 0.5 * delta;
                        let vtr =
                            if L::TANGENTIAL { add(axpy(vr, -vn, en), cross(en, scale(*w, cr))) } else { [0.0; 3] };
                        let g = ContactGeom {
                            en,
                            overlap_m: delta,
                            r_eff_m: wall_r_eff * r,
                            r_ave_m: r,
                            m_eff_kg: mass[k],
                            vn,
                            vtr,
                            w_rel: *w,
                            pair: material[k] as usize * nmat + wall.material as usize,
                        };
                        let out = law.interact(&g, hs, dt);
                        let fw = axpy(out.tangential_n, out.normal_n, en);
                        // SAFETY: candidate cidx belongs to sphere k, so to block b.
                        unsafe { *wf.at(cidx) = fw };
                        f = add(f, fw);
                        if torque_on {
                            t = add(t, add(scale(cross(en, out.tangential_n), -cr), out.rolling_nm));
                        }
                        wall_contacts += 1;
                        wall_power += dot(fw, vw);
                        if delta > p.max_ratio * r {
                            p.max_ratio = delta / r;
                            p.ratio_at = (k as u32, u32::MAX, wi as u32);
                        }
                        if TALLY {
                            p.damping_w += out.damping_w;
                            p.friction_w += out.friction_w;
                        }
                        // SAFETY: wall partial of block b.
                        let acc = unsafe { wp.at(b * nw + wi) };
                        let mo = cross(sub(c, wall.motion.pivot_m), fw);
                        for a in 0..3 {
                            acc[a] -= fw[a];
                            acc[3 + a] -= mo[a];
                        }
                        acc[6] += 1.0;
                        acc[7] += out.stiffness_n_m;
                    }
                }
                if CUNDALL && free {
                    for a in 0..3 {
                        f[a] -= alpha * f[a].abs() * v[a].signum();
                        t[a] -= alpha * t[a].abs() * w[a].signum();
                    }
                }
                // SAFETY: sphere k belongs to block b.
                unsafe {
                    *force.at(k) = f;
                    *torque.at(k) = t;
                }
                if free {
                    *v = axpy(*v, h * inv_m[k], f);
                    *w = axpy(*w, h * inv_i[k], t);
                    let v2 = dot(*v, *v);
                    ke += 0.5 * mass[k] * v2 + 0.5 * dot(*w, *w) / inv_i[k];
                    pe -= mass[k] * dot(gravity, pos[k]);
                    if v2 > fastest.0 {
                        fastest = (v2, k as u32);
                    }
                    if p.nonfinite.is_none() && !(f[0].is_finite() && f[1].is_finite() && f[2].is_finite()) {
                        p.nonfinite = Some(k as u32);
                    }
                }
            }
            p.ke = ke;
            p.pe = pe;
            p.wall_power = wall_power;
            p.wall_contacts = wall_contacts;
            p.fastest = fastest;
        };
        // Block b of group g needs the other group's kernel done when it holds spheres that kernel reads (their
        // velocities, rewritten here) or sums into (`reach`: a range around them).
        let group_of = |b: usize| (b >= gsplit) as usize;
        let needs_other = |b: usize| {
            let (lo, hi) = block_span(b, n, spacer);
            let (rlo, rhi) = reach[1 - group_of(b)];
            lo < rhi && rlo < hi
        };
        let pool = self.pool.as_ref();
        let two_part = pf_on && pool.is_some_and(|p| crate::crew::leading_members(p) == 2);
        // On a crew of two, the kernel and the gather run as one two-part stage: a thread gathers the blocks that
        // depend on its own kernel alone right after it, and waits for the other thread only before the blocks at
        // the cut (which its group runs last, so their prefetches have landed). Same work, same bits.
        // Member t runs group t (`balance_split`); it asks for its cut blocks' lines as soon as it sees the other
        // kernel done, while it still has other blocks to gather.
        debug_assert!(!two_part || *split == [0, gsplit, nbk]);
        let ran = two_part
            && pool.is_some_and(|p| {
                crate::crew::run_two_if_leading(p, split, pair, &gather, &needs_other, &gather_prefetch)
            });
        if !ran {
            // The summing kernel runs a group's blocks in turn on one thread: never as a crew stage, where a member
            // may take another's blocks.
            debug_assert!(!scatter || pool.is_none());
            run_blocks(pool, split, pair);
            run_blocks(pool, split, |b| {
                if pf_on && opens_group(b, gsplit, nbk) {
                    gather_prefetch(group_of(b));
                }
                gather(b)
            });
        }
    }

    /// Energy accounting now (the elastic energy is recomputed from the contacts, so call it when needed, not
    /// every step of a production run).
    pub fn energy(&self) -> EnergyReport {
        let sp = &self.spheres;
        let nmat = self.materials.len();
        let (mut ke, mut pe) = (0.0, 0.0);
        for k in 0..sp.len() {
            if sp.inv_mass[k] != 0.0 {
                ke += 0.5 * sp.mass_kg[k] * dot(sp.vel[k], sp.vel[k])
                    + 0.5 * dot(sp.omega[k], sp.omega[k]) / sp.inv_inertia[k];
                pe -= sp.mass_kg[k] * dot(self.gravity, sp.pos[k]);
            }
        }
        if let Some(cl) = &self.clumps {
            for c in 0..cl.len() {
                ke += 0.5 * cl.mass_kg[c] * dot(cl.vel[c], cl.vel[c]) + 0.5 * dot(cl.omega[c], cl.ang_mom[c]);
                pe -= cl.mass_kg[c] * dot(self.gravity, cl.pos[c]);
            }
        }
        let mut el = 0.0;
        for i in self.sphere_indices() {
            for s in self.nl.start[i] as usize..self.nl.start[i + 1] as usize {
                let j = self.nl.partner[s] as usize;
                let d = sub(sp.pos[i], sp.pos[j]);
                let radsum = sp.radius[i] + sp.radius[j];
                let r = dot(d, d).sqrt();
                if r >= radsum {
                    continue;
                }
                let g = ContactGeom {
                    en: scale(d, 1.0 / r),
                    overlap_m: radsum - r,
                    r_eff_m: sp.radius[i] * sp.radius[j] / radsum,
                    r_ave_m: 0.5 * radsum,
                    m_eff_kg: sp.mass_kg[i] * sp.mass_kg[j] / (sp.mass_kg[i] + sp.mass_kg[j]),
                    vn: 0.0,
                    vtr: [0.0; 3],
                    w_rel: [0.0; 3],
                    pair: sp.material[i] as usize * nmat + sp.material[j] as usize,
                };
                el += self.law.elastic_energy(&g, &self.hist[s]);
            }
            let cands = if self.walls.is_empty() {
                0..0
            } else {
                self.wall_cand_start[i] as usize..self.wall_cand_start[i + 1] as usize
            };
            for cidx in cands {
                let wall = &self.walls[self.wall_cand[cidx] as usize];
                if let Some((en, delta, _)) = sphere_wall(&wall.shape, sp.pos[i], sp.radius[i]) {
                    let g = ContactGeom {
                        en,
                        overlap_m: delta,
                        r_eff_m: self.wall_r_eff * sp.radius[i],
                        r_ave_m: sp.radius[i],
                        m_eff_kg: sp.mass_kg[i],
                        vn: 0.0,
                        vtr: [0.0; 3],
                        w_rel: [0.0; 3],
                        pair: sp.material[i] as usize * nmat + wall.material as usize,
                    };
                    el += self.law.elastic_energy(&g, &self.wall_hist[cidx]);
                }
            }
        }
        let l = &self.ledger;
        EnergyReport {
            kinetic_j: ke,
            potential_gravity_j: pe,
            elastic_j: el,
            wall_work_j: l.wall_work_j,
            damping_j: l.damping_j,
            friction_j: l.friction_j,
            dissipated_j: l.initial_total_j + l.wall_work_j - ke - pe - el,
        }
    }

    /// Number of sphere-sphere contacts (overlap > 0) of each sphere, in user order.
    pub fn contact_counts(&self) -> Vec<u32> {
        let sp = &self.spheres;
        let mut z = vec![0u32; sp.len()];
        for i in self.sphere_indices() {
            for s in self.nl.start[i] as usize..self.nl.start[i + 1] as usize {
                let j = self.nl.partner[s] as usize;
                let d = sub(sp.pos[i], sp.pos[j]);
                let radsum = sp.radius[i] + sp.radius[j];
                if dot(d, d) < radsum * radsum {
                    z[self.user_of[i] as usize] += 1;
                    z[self.user_of[j] as usize] += 1;
                }
            }
        }
        z.truncate(self.n_user);
        z
    }

    /// Reduces block partials in block order, updates wall loads and the ledger, runs the stop detectors.
    fn reduce(&mut self, rebuilt: bool, dt: f64) -> StepReport {
        let nw = self.walls.len();
        let mut rep = StepReport { step: self.step, time_s: self.time_s, rebuilt, ..Default::default() };
        let mut pe = 0.0;
        let mut wall_power = 0.0;
        let mut ratio_at = (0u32, 0u32, 0u32);
        let mut nonfinite = None;
        let mut fastest = (0.0f64, 0u32);
        for p in &self.partials {
            rep.contacts += p.contacts as usize;
            rep.wall_contacts += p.wall_contacts as usize;
            rep.kinetic_j += p.ke;
            pe += p.pe;
            wall_power += p.wall_power;
            rep.damping_w += p.damping_w;
            rep.friction_w += p.friction_w;
            if p.max_ratio > rep.max_overlap_ratio {
                rep.max_overlap_ratio = p.max_ratio;
                ratio_at = p.ratio_at;
            }
            if nonfinite.is_none() {
                nonfinite = p.nonfinite;
            }
            if p.fastest.0 > fastest.0 {
                fastest = p.fastest;
            }
        }
        if let Some(cl) = &self.clumps {
            for c in 0..cl.len() {
                rep.kinetic_j +=
                    0.5 * cl.mass_kg[c] * dot(cl.vel[c], cl.vel[c]) + 0.5 * dot(cl.omega[c], cl.ang_mom[c]);
                pe -= cl.mass_kg[c] * dot(self.gravity, cl.pos[c]);
            }
        }
        for (w, wall) in self.walls.iter_mut().enumerate() {
            let mut load = WallLoad::default();
            for b in 0..self.partials.len() {
                let a = &self.wall_partials[b * nw + w];
                for c in 0..3 {
                    load.force_n[c] += a[c];
                    load.moment_nm[c] += a[3 + c];
                }
                load.contacts += a[6] as usize;
                load.stiffness_n_m += a[7];
            }
            wall.load = load;
        }
        self.ledger.wall_work_j += wall_power * dt;
        self.ledger.wall_work_pos_j += (wall_power * dt).max(0.0);
        self.ledger.damping_j += rep.damping_w * dt;
        self.ledger.friction_j += rep.friction_w * dt;
        let step = self.step;
        let suggested = self.suggested_dt();
        let admissible = self.admissible_dt();
        let stop = |reason, particle: usize| {
            let s =
                StopReport { reason, step, particle, suggested_dt_s: suggested, dt_s: dt, admissible_dt_s: admissible };
            Some(s)
        };
        let user = |k: u32| self.user_of[k as usize] as usize;
        if let Some(i) = nonfinite {
            rep.stop = stop(StopReason::NonFinite, user(i));
        } else if rep.max_overlap_ratio > self.overlap_limit {
            let (i, j, w) = ratio_at;
            let (ri, rj) = (
                self.spheres.radius[i as usize],
                if j != u32::MAX { self.spheres.radius[j as usize] } else { f64::INFINITY },
            );
            rep.stop = stop(
                StopReason::ExcessiveOverlap {
                    i: user(i),
                    j: (j != u32::MAX).then(|| user(j)),
                    wall: (w != u32::MAX).then_some(w as usize),
                    overlap_m: rep.max_overlap_ratio * ri.min(rj),
                    ratio: rep.max_overlap_ratio,
                },
                user(i),
            );
        } else if self.step > 0 {
            let budget = self.ledger.initial_total_j + self.ledger.wall_work_pos_j - pe;
            let floor = 1e-3 * (self.ledger.initial_total_j - self.ledger.initial_potential_j).abs() + 1e-300;
            if rep.kinetic_j > 2.0 * budget.max(0.0) + floor {
                rep.stop =
                    stop(StopReason::EnergyBlowUp { kinetic_j: rep.kinetic_j, budget_j: budget }, user(fastest.1));
            }
        }
        if rep.stop.is_some() {
            self.stopped = rep.stop;
        }
        rep
    }
}

/// World angular velocity from angular momentum: omega = R I_b^-1 R^T L.
fn body_omega(q: crate::math::Quat, principal: V3, l: V3) -> V3 {
    let lb = quat_rotate_inv(q, l);
    quat_rotate(q, [lb[0] / principal[0], lb[1] / principal[1], lb[2] / principal[2]])
}

fn clump_second_half(cl: &mut Clumps, sp: &mut Spheres, gravity: V3, alpha: f64, h: f64, p0: &mut Partial) {
    for c in 0..cl.len() {
        let mut f = scale(gravity, cl.mass_kg[c]);
        let mut t = [0.0; 3];
        for k in cl.member_start[c] as usize..cl.member_start[c + 1] as usize {
            let s = cl.members[k] as usize;
            f = add(f, sp.force[s]);
            t = add(t, add(cross(sub(sp.pos[s], cl.pos[c]), sp.force[s]), sp.torque[s]));
        }
        if alpha > 0.0 {
            for a in 0..3 {
                f[a] -= alpha * f[a].abs() * cl.vel[c][a].signum();
                t[a] -= alpha * t[a].abs() * cl.omega[c][a].signum();
            }
        }
        cl.force[c] = f;
        cl.torque[c] = t;
        cl.vel[c] = axpy(cl.vel[c], h / cl.mass_kg[c], f);
        cl.ang_mom[c] = axpy(cl.ang_mom[c], h, t);
        let w = body_omega(cl.orientation[c], cl.principal_kg_m2[c], cl.ang_mom[c]);
        cl.omega[c] = w;
        for k in cl.member_start[c] as usize..cl.member_start[c + 1] as usize {
            let s = cl.members[k] as usize;
            sp.vel[s] = add(cl.vel[c], cross(w, sub(sp.pos[s], cl.pos[c])));
            sp.omega[s] = w;
        }
        if p0.nonfinite.is_none() && !(f.iter().all(|v| v.is_finite()) && t.iter().all(|v| v.is_finite())) {
            p0.nonfinite = Some(cl.members[cl.member_start[c] as usize]);
        }
    }
}

#[cfg(test)]
#[path = "spacer_tests.rs"]
mod spacer_tests;
