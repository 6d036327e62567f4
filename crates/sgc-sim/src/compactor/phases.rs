//! The scene build and the first two phases: the cloud, the gravity deposition and the seating of the ram.

use super::*;

/// What the scene build fixes (a function of the spec alone, so a resumed run rebuilds it identically).
pub(super) struct Setup {
    pub(super) set: ParticleSet,
    /// Coarse flag of each sphere of the scene (user order; clump members take their particle's).
    pub(super) sphere_coarse: Vec<bool>,
    /// Particle of each sphere and the clump count, for a clump specimen.
    pub(super) layout: Option<ClumpLayout>,
    pub(super) radius: f64,
    pub(super) area: f64,
    pub(super) v_solid: f64,
    pub(super) r_max: f64,
    pub(super) bin_h: f64,
    pub(super) margin: f64,
    pub(super) ids: WallIds,
    pub(super) dt: f64,
}

/// Which particle each sphere of a clump specimen belongs to (free spheres first, then the clumps' members).
#[derive(Debug, Clone)]
pub(super) struct ClumpLayout {
    /// Particle (index into the `ParticleSet`) of each sphere, user order.
    pub(super) particle_of_sphere: Vec<usize>,
    /// Particle of each free sphere, scene order.
    pub(super) free_particles: Vec<usize>,
    /// Particle of each clump, scene order.
    pub(super) clump_particles: Vec<usize>,
}

pub(super) struct WallIds {
    pub(super) top: usize,
    pub(super) mould: usize,
}

pub(super) fn plate_height(scene: &Scene<impl ContactLaw>, top: usize) -> f64 {
    match scene.walls()[top].shape {
        WallShape::Plane { point_m, .. } => point_m[2],
        WallShape::Cylinder { .. } => f64::NAN,
    }
}

pub(super) fn stopped<L: ContactLaw>(scene: &Scene<L>) -> Result<(), SgcError> {
    if let Some(s) = scene.stopped() {
        return Err(SgcError::Simulation { time_s: scene.time_s(), reason: s.to_string() });
    }
    Ok(())
}

/// Force of the specimen on the top plate along `+e_z` and the plate's contact stiffness.
pub(super) fn top_load<L: CompactorLaw>(load: &WallLoad, r_max: f64, m: &MaterialSpec) -> (f64, f64) {
    let f = load.force_n[2];
    let k = if load.contacts > 0 {
        load.contacts as f64 * L::plate_contact_stiffness(m, r_max, f.max(0.0) / load.contacts as f64)
    } else {
        0.0
    };
    (f, k)
}

/// The cloud in the bin and the scene: plates, mould, gravity, the dt of the builder.
pub(super) fn build<L: CompactorLaw>(spec: &SgcSpec) -> Result<(Scene<L>, Setup), SgcError> {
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
    let mats = spec.material.materials();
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
                    bodies[i].iter().map(|(c, r)| (dem_core::math::add(centres[i], *c), *r)).collect();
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

pub(super) const GRAVITY: f64 = 9.81;
/// Taller bins a CVT cloud may try (each 1/0.8 of the last: the seventh is four times the first).
pub(super) const CVT_BIN_TRIES: i32 = 6;

/// The fall time `sqrt(2 h / g)` from the top of the bin, s: the settle runs at least this long.
pub(super) fn fall_time_s(su: &Setup) -> f64 {
    (2.0 * su.bin_h / GRAVITY).sqrt()
}

/// The steps the settle is expected to take: the fall time in steps.
pub(super) fn expected_settle_steps(su: &Setup) -> u64 {
    (fall_time_s(su) / su.dt) as u64
}

/// Gravity deposition until at rest (module docs, phase 2).
pub(super) fn settle<L: CompactorLaw>(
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
pub(super) fn load<L: CompactorLaw>(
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
