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
//!    rate, the ram servoed with the cap `gyration_speed_cap_factor * h theta omega`.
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

use crate::error::SgcError;
use crate::kinematics::Gyration;
use crate::measure::{coarse_coordination, contact_probability, contacts_by_overlap, solid_fraction, CentralZone};
use crate::servo::RamServo;
use crate::spec::{ContactModel, SgcSpec};
use crate::specimen::{cloud, particles, ParticleSet};
use crate::vec3::{scale, sub, V3};
use dem_core::law::{HertzMindlin, LinearCoulomb};
use dem_core::{ContactLaw, Material, Scene, SceneBuilder, SphereSpec, Wall, WallLoad, WallMotion, WallShape};
use serde::Serialize;
use std::f64::consts::PI;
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
    /// Per-gyration outputs.
    pub gyrations: Vec<GyrationRecord>,
    /// Final-state measures.
    pub measures: FinalMeasures,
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
    /// The curve for `mixdesign`'s analysis (initial density, slope, locking points, CEI).
    pub fn curve(&self) -> Result<mixdesign::compaction::CompactionCurve, SgcError> {
        let n: Vec<u32> = self.gyrations.iter().map(|g| g.gyration).collect();
        mixdesign::compaction::CompactionCurve::from_pct_gmm(n, self.pct_gmm())
            .map_err(|e| SgcError::Data { what: "compaction curve", detail: e.to_string() })
    }
}

/// Progress hooks (the CLI shows a progress bar with them).
pub trait Observer {
    /// A phase starts; `expected_steps` is 0 when unknown.
    fn phase(&mut self, _name: &str, _expected_steps: u64) {}
    /// Steps done in the current phase (called every 1000 steps).
    fn progress(&mut self, _steps: u64) {}
    /// A gyration finished.
    fn gyration(&mut self, _record: &GyrationRecord) {}
}

/// An observer that ignores everything.
pub struct Silent;
impl Observer for Silent {}

/// Runs the compactor described by `spec`.
pub fn run(spec: &SgcSpec, observer: &mut dyn Observer) -> Result<SgcReport, SgcError> {
    spec.validate()?;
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
    let mats = [particle, wall];
    let e = m.youngs_modulus_pa;
    match m.contact {
        ContactModel::LinearCoulomb => {
            // Wall contact of the linear law: k_n = 2 E r (R* = r against a wall).
            let law = LinearCoulomb::from_materials(&mats, m.poisson_ratio);
            run_with(spec, &mats, law, move |r_max: f64, _f: f64| 2.0 * e * r_max, observer)
        }
        ContactModel::HertzMindlin => {
            // Tangent stiffness of a Hertz wall contact carrying f: 2 Y* sqrt(r delta),
            // delta = (3 f / (4 Y* sqrt r))^(2/3).
            let ystar = e / (1.0 - m.poisson_ratio * m.poisson_ratio) / 2.0;
            let law = HertzMindlin::from_materials(&mats);
            run_with(
                spec,
                &mats,
                law,
                move |r: f64, f: f64| {
                    let delta = (3.0 * f.max(1e-9) / (4.0 * ystar * r.sqrt())).powf(2.0 / 3.0);
                    2.0 * ystar * (r * delta).sqrt()
                },
                observer,
            )
        }
    }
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
fn top_load(load: &WallLoad, r_max: f64, k_contact: &impl Fn(f64, f64) -> f64) -> (f64, f64) {
    let f = load.force_n[2];
    let k = if load.contacts > 0 {
        load.contacts as f64 * k_contact(r_max, f.max(0.0) / load.contacts as f64)
    } else {
        0.0
    };
    (f, k)
}

fn run_with<L: ContactLaw>(
    spec: &SgcSpec,
    mats: &[Material; 2],
    law: L,
    k_contact: impl Fn(f64, f64) -> f64,
    obs: &mut dyn Observer,
) -> Result<SgcReport, SgcError> {
    let t0 = Instant::now();
    let mut times = PhaseTimes::default();
    let set: ParticleSet = particles(&spec.specimen)?;
    let n = set.radii_m.len();
    let radius = 0.5e-3 * spec.mould.diameter_mm;
    let area = PI * radius * radius;
    let v_solid = set.solid_volume_m3();
    let r_max = set.radii_m.iter().cloned().fold(0.0, f64::max);
    if r_max >= radius / 3.0 {
        return Err(SgcError::Param {
            field: "mould.diameter_mm",
            value: spec.mould.diameter_mm,
            expected: "> 6 largest particle radii",
        });
    }
    let bin_h = (v_solid / (area * spec.preparation.cloud_solid_fraction)).max(4.0 * r_max);
    let centres = cloud(&set, radius, bin_h, spec.seed)?;

    let mut b = SceneBuilder::new();
    let mp = b.material(mats[0]);
    let mw = b.material(mats[1]);
    for (x, &r) in centres.iter().zip(&set.radii_m) {
        b.sphere(SphereSpec { pos_m: *x, vel_m_s: [0.0; 3], radius_m: r, material: mp });
    }
    let margin = 0.2 * spec.mould.diameter_mm * 1e-3 + 2.0 * r_max;
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]).with_material(mw));
    let ids = WallIds {
        top: b.wall(Wall::plane([0.0, 0.0, bin_h], [0.0, 0.0, -1.0]).with_material(mw)),
        mould: b
            .wall(Wall::cylinder([0.0, 0.0, -margin], [0.0, 0.0, 1.0], radius, bin_h + 2.0 * margin).with_material(mw)),
    };
    let g = 9.81;
    b.gravity_m_s2([0.0, 0.0, -g])
        .cundall_damping(spec.material.cundall_damping)
        .threads(spec.threads)
        .overlap_limit(spec.material.overlap_limit);
    let crit = b.critical_dt(&law).map_err(|e| SgcError::Data { what: "scene", detail: e.to_string() })?;
    let dt = crit.dt_s * crit.default_safety;
    b.dt_s(dt);
    let mut scene = b.build(law).map_err(|e| SgcError::Data { what: "scene", detail: e.to_string() })?;
    times.build_s = t0.elapsed().as_secs_f64();

    // --- Gravity deposition.
    let t1 = Instant::now();
    let rho = spec.material.density_kg_m3;
    let m_mean = rho * v_solid / n as f64;
    let d_mean = 2.0 * set.radii_m.iter().sum::<f64>() / n as f64;
    let ke_rest = spec.preparation.rest_kinetic_ratio * n as f64 * m_mean * g * d_mean;
    let t_fall = (2.0 * bin_h / g).sqrt();
    let max_settle_steps = (spec.preparation.max_settle_s / dt).ceil() as u64;
    obs.phase("settle", (t_fall / dt) as u64);
    let mut k = 0u64;
    loop {
        let rep = scene.run(100);
        k += 100;
        stopped(&scene)?;
        if k.is_multiple_of(1000) {
            obs.progress(k);
        }
        if scene.time_s() > t_fall && rep.kinetic_j < ke_rest {
            break;
        }
        if k >= max_settle_steps {
            return Err(SgcError::Simulation {
                time_s: scene.time_s(),
                reason: format!("the cloud did not come to rest within preparation.max_settle_s = {} s (kinetic energy {:e} J, criterion {:e} J)", spec.preparation.max_settle_s, rep.kinetic_j, ke_rest),
            });
        }
    }
    times.settle_s = t1.elapsed().as_secs_f64();

    // --- Loading.
    let t2 = Instant::now();
    let pressure = spec.loading.pressure_kpa * 1e3;
    let servo0 = RamServo::for_pressure(pressure, area, spec.loading.gain_factor, 1.0)?;
    let f_t = servo0.target_force_n();
    let top_z = scene.spheres().pos.iter().zip(&scene.spheres().radius).map(|(x, r)| x[2] + r).fold(0.0, f64::max);
    // Move the plate down to just above the highest particle in one step through its prescribed
    // motion (not by editing its shape), so that the engine sees the travel and rebuilds its wall
    // candidate lists.
    let drop = plate_height(&scene, ids.top) - (top_z + 0.05 * r_max);
    if let Some(w) = scene.wall_mut(ids.top) {
        w.motion.velocity_m_s = [0.0, 0.0, -drop / dt];
    }
    scene.step();
    stopped(&scene)?;
    if let Some(w) = scene.wall_mut(ids.top) {
        w.motion.velocity_m_s = [0.0; 3];
    }
    let k_one = k_contact(r_max, 0.02 * f_t);
    let approach = (spec.loading.approach_speed_mm_s * 1e-3).min(RamServo::safe_approach_speed(f_t, k_one, dt, 0.02));
    let servo_load = servo0.with_max_speed(approach)?;
    let hold_steps = (spec.loading.seated_hold_s / dt).ceil() as u64;
    let max_load_steps = (spec.loading.max_load_s / dt).ceil() as u64;
    obs.phase("load", 0);
    let mut k = 0u64;
    let ramp_steps = (spec.loading.load_ramp_s / dt).ceil().max(1.0);
    let (mut win_sum, mut win_n) = (0.0, 0u64);
    loop {
        let load = scene.wall_load(ids.top).unwrap_or_default();
        let (f, kc) = top_load(&load, r_max, &k_contact);
        let frac = ((k + 1) as f64 / ramp_steps).min(1.0);
        let servo_k = servo_load.with_target(f_t * frac)?;
        if frac >= 1.0 {
            win_sum += servo_load.relative_error(f);
            win_n += 1;
            if win_n >= hold_steps {
                if (win_sum / win_n as f64).abs() < spec.loading.seated_tolerance {
                    break;
                }
                (win_sum, win_n) = (0.0, 0);
            }
        }
        let v = servo_k.plate_speed(f, kc, dt);
        if let Some(w) = scene.wall_mut(ids.top) {
            w.motion.velocity_m_s = [0.0, 0.0, -v];
        }
        scene.step();
        stopped(&scene)?;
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
    let h0 = plate_height(&scene, ids.top);
    times.load_s = t2.elapsed().as_secs_f64();

    // --- Gyration.
    let t3 = Instant::now();
    let pivot: V3 = [0.0, 0.0, 0.5 * h0];
    let gyr = Gyration::new(&spec.gyration.kinematics, pivot)?;
    let theta = gyr.internal_angle_rad();
    let omega = gyr.angular_frequency_rad_s();
    let servo_gyr = servo0.with_max_speed(spec.loading.gyration_speed_cap_factor * h0 * theta.max(1e-6) * omega)?;
    let mould_len = h0 + 2.0 * margin;
    let n_gyr = spec.gyration.gyrations;
    let t_total = gyr.end_of_gyration_s(n_gyr);
    let total_steps = (t_total / dt).ceil() as u64;
    let d_c = set.coarse_diameter_m;
    let sqrt_rho_p = (rho / pressure).sqrt();
    let v_extra = spec.output.mastic_volume_mm3 * 1e-9;
    obs.phase("gyrate", total_steps);
    let mut records = Vec::with_capacity(n_gyr as usize);
    let (mut err_sum, mut err_max, mut speed_sum, mut count) = (0.0, 0.0f64, 0.0, 0u64);
    let mut next = 1u32;
    let step0 = scene.step_count();
    let mut k = 0u64;
    while next <= n_gyr {
        let t = k as f64 * dt;
        let st = gyr.state(t);
        let load = scene.wall_load(ids.top).unwrap_or_default();
        let (f, kc) = top_load(&load, r_max, &k_contact);
        let v = servo_gyr.plate_speed(f, kc, dt);
        if let Some(w) = scene.wall_mut(ids.mould) {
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
        if let Some(w) = scene.wall_mut(ids.top) {
            w.motion.velocity_m_s = [0.0, 0.0, -v];
        }
        let rep = scene.step();
        stopped(&scene)?;
        k += 1;
        if t >= gyr.tilt_ramp_s() {
            let e = servo_gyr.relative_error(f);
            err_sum += e;
            err_max = err_max.max(e.abs());
            speed_sum += v.abs();
            count += 1;
        }
        if k.is_multiple_of(1000) {
            obs.progress(k);
        }
        if k as f64 * dt >= gyr.end_of_gyration_s(next) {
            let h = plate_height(&scene, ids.top);
            let en = scene.energy();
            let cnt = count.max(1) as f64;
            let rec = GyrationRecord {
                gyration: next,
                height_mm: h * 1e3,
                pct_gmm: 100.0 * (v_solid + v_extra) * theta.cos() / (area * h),
                servo_mean_error: err_sum / cnt,
                servo_max_abs_error: err_max,
                kinetic_j: en.kinetic_j,
                elastic_j: en.elastic_j,
                wall_work_j: en.wall_work_j,
                dissipated_j: en.dissipated_j,
                inertial_number_gyration: theta * omega * d_c * sqrt_rho_p,
                inertial_number_plate: speed_sum / cnt / h * d_c * sqrt_rho_p,
                contacts: rep.contacts,
            };
            obs.gyration(&rec);
            if spec.output.vtk_every > 0 && next.is_multiple_of(spec.output.vtk_every) {
                let dir = std::path::PathBuf::from(spec.output.vtk_dir.clone().unwrap_or_else(|| "vtk".into()));
                crate::vtk::write_spheres(
                    &dir.join(format!("{}_{:04}.vtk", spec.name, next)),
                    &scene.spheres().pos,
                    &scene.spheres().radius,
                    &set.is_coarse,
                )?;
            }
            records.push(rec);
            (err_sum, err_max, speed_sum, count) = (0.0, 0.0, 0.0, 0);
            next += 1;
        }
    }
    let gyration_steps = scene.step_count() - step0;
    times.gyrate_s = t3.elapsed().as_secs_f64();

    // --- Final measures.
    let h = plate_height(&scene, ids.top);
    let pos = scene.spheres().pos.clone();
    let radii = scene.spheres().radius.clone();
    let zone = CentralZone::dissertation([0.0, 0.0], radius, 0.0, h)?;
    let zone_sf = solid_fraction(&pos, &radii, &zone)?.solid_fraction;
    let pairs = contacts_by_overlap(&pos, &radii, 0.0)?;
    let coord = coarse_coordination(&pos, &set.is_coarse, &pairs, &zone).ok();
    let pc = contact_probability(&pos, &radii, &set.is_coarse, &zone, true, 0.02).ok().map(|p| p.probability);
    let pf = contact_probability(&pos, &radii, &set.is_coarse, &zone, false, 0.02).ok().map(|p| p.probability);
    let measures = FinalMeasures {
        zone_solid_fraction: zone_sf,
        specimen_solid_fraction: v_solid * theta.cos() / (area * h),
        cn_c: coord.map(|c| c.cn_c),
        coarse_contact_probability: pc,
        fine_contact_probability: pf,
        coarse_in_zone: coord.map_or(0, |c| c.coarse_in_zone),
    };
    let wall_time_s = t0.elapsed().as_secs_f64();
    Ok(SgcReport {
        name: spec.name.clone(),
        seed: spec.seed,
        speedup: spec.gyration.kinematics.speedup,
        particles: n,
        coarse_particles: set.coarse_count(),
        fine_mass_percent: set.fine_mass_percent,
        mould_diameter_mm: spec.mould.diameter_mm,
        dt_s: dt,
        steps: scene.step_count(),
        gyration_steps,
        gyration_period_s: gyr.period_s(),
        loaded_height_mm: h0 * 1e3,
        gyrations: records,
        measures,
        wall_time_s,
        phase_times: times,
        particle_steps_per_s: n as f64 * gyration_steps as f64 / times.gyrate_s.max(1e-9),
    })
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

    struct Print;
    impl Observer for Print {
        fn phase(&mut self, name: &str, _e: u64) {
            eprintln!("phase {name}");
        }
        fn gyration(&mut self, r: &GyrationRecord) {
            eprintln!("{r:?}");
        }
    }

    #[test]
    fn tiny_compaction_is_deterministic_and_physical() {
        let spec = tiny_spec();
        let a = run(&spec, &mut Print).unwrap();
        eprintln!("{:?} {:?} steps {} dt {}", a.phase_times, a.measures, a.steps, a.dt_s);
        let b = run(&spec, &mut Silent).unwrap();
        assert_eq!(a.gyrations.len(), 2);
        for (x, y) in a.gyrations.iter().zip(&b.gyrations) {
            assert_eq!(x.height_mm.to_bits(), y.height_mm.to_bits());
        }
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
            assert!(g.inertial_number_gyration < 2e-3 && g.kinetic_j.is_finite());
        }
    }
}
