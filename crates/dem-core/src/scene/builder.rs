//! The builder: validates materials, spheres, clumps, walls, the time step and the threads, and makes a
//! [`Scene`] with its forces at t = 0.

use super::clump_stage::{ClumpPartial, CLUMP_BLOCK};
use super::{
    report::EnergyLedger, report::StepReport, report::StopReason, report::StopReport, Partial, Scene, BLOCK,
    MAX_THREADS, SORT_INTERVAL_STEPS, SPACER_MIN_SPHERES,
};
use crate::clump::{mass_properties, ClumpQuadrature, ClumpRAve, Clumps};
use crate::error::{finite_vec, in_range, non_negative, positive, DemError};
use crate::law::{ContactLaw, CriticalDt};
use crate::material::Material;
use crate::math::{quat_rotate_inv, sub, V3};
use crate::neighbour::NeighbourList;
use crate::particles::{Spheres, FREE};
use crate::walls::{Wall, WallRadius};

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
    r_ave: ClumpRAve,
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

    /// Which radius clump members bring to R_ave (the Burgers law's length, Eqs 5.11-5.12); default
    /// [`ClumpRAve::Member`].
    pub fn clump_r_ave(&mut self, r: ClumpRAve) -> &mut Self {
        self.r_ave = r;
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

    pub(super) fn assemble(&self) -> Result<(Spheres, Option<Clumps>), DemError> {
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
        if self.r_ave == ClumpRAve::Clump {
            sp.r_ave_radius = sp.radius.clone();
        }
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
            let r_eq = (3.0 * mp.volume_m3 / (4.0 * std::f64::consts::PI)).cbrt();
            for (x, r) in &spec.members {
                let idx = sp.len();
                sp.push(*x, spec.vel_m_s, *r, mp.mass_kg, spec.material);
                sp.inv_mass[idx] = 0.0;
                sp.inv_inertia[idx] = 0.0;
                sp.body.push(c as u32);
                if self.r_ave == ClumpRAve::Clump {
                    sp.r_ave_radius.push(r_eq);
                }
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
        let nbc = clumps.as_ref().map_or(0, |c| c.len()).div_ceil(CLUMP_BLOCK);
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
            nl: NeighbourList::new(skin),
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
            clump_split: (0..=threads.max(1)).map(|t| nbc * t / threads.max(1)).collect(),
            clump_parts: vec![ClumpPartial::default(); nbc],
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
