//! What a step reports: the step report, the stop detectors and their report, the energy ledger.

use super::Scene;
use crate::law::{ContactGeom, ContactLaw};
use crate::math::{dot, scale, sub};
use crate::walls::{sphere_wall, WallLoad};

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
                "excessive overlap {overlap_m:e} m ({ratio:.3} of the smaller radius) between sphere {i} and {} in \
                    step {}",
                match (j, wall) {
                    (Some(j), _) => format!("sphere {j}"),
                    (None, Some(w)) => format!("wall {w}"),
                    _ => "?".into(),
                },
                self.step
            )?,
            StopReason::EnergyBlowUp { kinetic_j, budget_j } => write!(
                f,
                "energy blow-up in step {}: kinetic energy {kinetic_j:e} J exceeds twice the energy supplied \
                    {budget_j:e} J (fastest sphere {})",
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

impl<L: ContactLaw> Scene<L> {
    /// The time step to suggest after a stop: half the current one, and no more than the admissible step of
    /// the critical estimate (a run with `allow_unsafe_dt` may be far above it).
    pub(super) fn suggested_dt(&self) -> f64 {
        (0.5 * self.dt_s).min(self.admissible_dt())
    }

    /// The admissible step of the critical estimate: its default safety fraction times the critical step.
    pub(super) fn admissible_dt(&self) -> f64 {
        self.critical.default_safety * self.critical.dt_s
    }

    /// Stops with `particle` given in storage order.
    pub(super) fn stop_now(&mut self, reason: StopReason, particle: usize) -> StepReport {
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
                    r_ave_m: 0.5 * (sp.r_ave_radius_of(i) + sp.r_ave_radius_of(j)),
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
                        r_ave_m: sp.r_ave_radius_of(i),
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
    pub(super) fn reduce(&mut self, rebuilt: bool, dt: f64) -> StepReport {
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
