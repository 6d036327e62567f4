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
use dem_core::law::{BurgersLaw, HertzMindlin, LinearCoulomb};
use dem_core::math::{scale, sub, V3};
use dem_core::{ContactLaw, Material, Scene, SceneBuilder, SphereSpec, Wall, WallLoad, WallMotion, WallShape};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

mod gyrator;
mod law;
mod phases;
mod report;
#[cfg(test)]
mod tests;

pub use gyrator::{Gyrator, MouldGeometry};
pub use law::CompactorLaw;
use phases::*;
use report::*;
pub use report::{sphere_measures, FinalMeasures, GyrationRecord, PhaseTimes, SgcReport};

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
    // The scene's threads are held as a crew for the whole phase (dem-core `Crew`): no per-step
    // fork-join and no sleeping thread to wake at each stage. Results do not depend on it.
    let team = g.scene.crew();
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
