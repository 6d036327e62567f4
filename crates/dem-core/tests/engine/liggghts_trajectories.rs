//! dem-core against LIGGGHTS-PUBLIC 3.8 on six small scenes, step for step.
//!
//! The trajectories in `fixtures/peers/liggghts/` are LIGGGHTS's own output (`cargo xtask peer-trajectories`
//! reruns it from the inputs in `xtask/peers/`): positions, velocities and angular velocities every 10 or 50
//! steps. The scenes here are the same, built through dem-core's API. Every scene has two materials whose
//! pair values (restitution, friction, rolling friction) are not the means of the materials' own, so they also
//! check [`PairOverride`].
//!
//! - `pair_impact`: two unequal spheres (r = 1 and 0.5 mm) of two materials (E, nu, density, e, mu all
//!   differ), an oblique impact without gravity; Hertz-Mindlin with history (`model hertz tangential history`).
//! - `pair_roll`: the same with rolling friction (`rolling_friction cdt`).
//! - `pair_spin`: the same as `pair_impact` with both spheres spinning at the start
//!   ([`SceneBuilder::spinning_sphere`]).
//! - `wall_roll`: under gravity, a sphere thrown obliquely at the plane z = 0 (of the second material) and a
//!   smaller one sliding on it until it rolls; Hertz-Mindlin with constant directional torque rolling friction
//!   (`rolling_friction cdt`), sphere-wall contacts only.
//! - `cyl_roll`: the same law, three spheres inside a cylinder of radius 5 mm (the second material) whose
//!   surface moves along its axis (LIGGGHTS `zcylinder ... shear z 0.05`), under gravity: each meets the curved
//!   wall once or more over 4000 steps. The overlap there is the difference of two lengths of about 5 mm, so
//!   its rounding is about 1e-12 of a micrometre overlap: dem-core computes it in LIGGGHTS's order
//!   (`(R - rho) - r`); in another order the two codes part by 7e-9 at the end, the later impacts multiplying the
//!   first's 6e-12.
//! - `tilt_roll`: the same law, two spheres and a plane (a LIGGGHTS mesh of two triangles) turning about the y axis
//!   at 12.6 rad/s (`move/mesh rotate`): one resting on it at the start, left behind and landing on it later, one
//!   thrown at it. They agree to 6e-12 (dem-core turns the plane one step at a time, so its normal rounds
//!   differently). LIGGGHTS's mesh is at rest in the force at t = 0 (its mover sets the velocity from step 1): the
//!   test starts the plane after `build` to do the same; turning from t = 0, as a dem-core wall given its motion in
//!   the builder does, the resting sphere leaves its 7-step first contact otherwise and lands elsewhere.
//!
//! The two codes do the same arithmetic in a different order, so they agree to rounding: the tolerance is
//! 1e-9 of each quantity's scale (1 mm, 1 m/s, 100 rad/s), where a wrong effective radius, mass, modulus or
//! pair value would differ by 1e-2 or more at the end of the contact.
use dem_core::law::{HertzMindlin, HertzMindlinRolling};
use dem_core::{ContactLaw, Material, PairOverride, Scene, SceneBuilder, SphereSpec, Wall, WallMotion};

type V3 = [f64; 3];

/// One row of a trajectory: step, LIGGGHTS atom id (1-based), then x, v, omega.
type Row = (u64, usize, [f64; 9]);

fn trajectory(name: &str) -> Vec<Row> {
    let path = format!("{}/../../fixtures/peers/liggghts/{name}.csv", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(f.len(), 11, "{path}: {l}");
            (f[0] as u64, f[1] as usize, std::array::from_fn(|k| f[2 + k]))
        })
        .collect()
}

/// Steps `sc` to every dumped step and returns the largest scaled difference from LIGGGHTS, with where it was.
fn worst_difference<L: ContactLaw>(sc: &mut Scene<L>, rows: &[Row]) -> (f64, String) {
    const SCALE: [f64; 9] = [1e-3, 1e-3, 1e-3, 1.0, 1.0, 1.0, 100.0, 100.0, 100.0];
    let mut worst = (0.0, String::new());
    for &(step, id, want) in rows {
        while sc.step_count() < step {
            let r = sc.step();
            assert!(r.stop.is_none(), "stopped: {:?}", r.stop);
        }
        let sp = sc.spheres();
        let i = id - 1;
        let got = [
            sp.pos[i][0],
            sp.pos[i][1],
            sp.pos[i][2],
            sp.vel[i][0],
            sp.vel[i][1],
            sp.vel[i][2],
            sp.omega[i][0],
            sp.omega[i][1],
            sp.omega[i][2],
        ];
        for k in 0..9 {
            let d = (got[k] - want[k]).abs() / SCALE[k];
            assert!(d.is_finite(), "step {step}, atom {id}, component {k}: {} against {}", got[k], want[k]);
            if d > worst.0 {
                worst = (d, format!("step {step}, atom {id}, component {k}: {} against {}", got[k], want[k]));
            }
        }
    }
    worst
}

fn grain() -> Material {
    Material { rolling_friction: 0.05, ..Material::settle_benchmark() }
}

fn second() -> Material {
    Material {
        density_kg_m3: 2200.0,
        youngs_modulus_pa: 2e8,
        poisson_ratio: 0.2,
        friction_coefficient: 0.3,
        restitution: 0.7,
        rolling_friction: 0.1,
    }
}

/// The two spheres of `pair_impact`, `pair_roll` and (with `spins`) `pair_spin`.
fn pair_builder(mats: &[Material; 2], spins: [[f64; 3]; 2]) -> SceneBuilder {
    let mut b = SceneBuilder::new();
    let (a, c) = (b.material(mats[0]), b.material(mats[1]));
    let s1 = SphereSpec { pos_m: [0.0, 0.0, 0.0], vel_m_s: [0.8, 0.1, 0.0], radius_m: 1e-3, material: a };
    let s2 = SphereSpec { pos_m: [1.6e-3, 0.0, 0.7e-3], vel_m_s: [-0.4, 0.0, 0.2], radius_m: 0.5e-3, material: c };
    b.spinning_sphere(s1, spins[0]).spinning_sphere(s2, spins[1]);
    b.dt_s(1e-6).gravity_m_s2([0.0; 3]).cundall_damping(0.0).skin_m(0.5e-3);
    b
}

/// LIGGGHTS's off-diagonal pair values of the pair scenes: restitution 0.45 (mean 0.6), friction 0.25 (mean 0.5),
/// and `rolling` (pair_roll: 0.03, mean 0.075).
fn impact_pairs(rolling: Option<f64>) -> [PairOverride; 1] {
    [PairOverride {
        materials: [0, 1],
        restitution: Some(0.45),
        friction_coefficient: Some(0.25),
        rolling_friction: rolling,
    }]
}

const NO_SPIN: [[f64; 3]; 2] = [[0.0; 3]; 2];

/// The sphere-wall values of the wall scenes (`wall_roll`, `cyl_roll`, `tilt_roll`; LIGGGHTS's matrices
/// restitution 0.5 0.4 / 0.4 0.7, friction 0.7 0.2 / 0.2 0.3, rolling 0.05 0.02 / 0.02 0.1).
fn wall_pairs() -> [PairOverride; 1] {
    [PairOverride {
        materials: [0, 1],
        restitution: Some(0.4),
        friction_coefficient: Some(0.2),
        rolling_friction: Some(0.02),
    }]
}

#[test]
fn unequal_spheres_of_two_materials_match_liggghts() {
    let rows = trajectory("pair_impact");
    let mats = [Material::settle_benchmark(), second()];
    // LIGGGHTS's matrices: restitution 0.5 0.45 / 0.45 0.7, friction 0.7 0.25 / 0.25 0.3.
    let pairs = impact_pairs(None);
    let b = pair_builder(&mats, NO_SPIN);
    let law = HertzMindlin::from_materials(&mats).with_pairs(&mats, &pairs).unwrap();
    let mut sc = b.build(law).unwrap();
    let (worst, at) = worst_difference(&mut sc, &rows);
    println!("largest scaled difference from LIGGGHTS {worst:.2e} ({at})");
    assert!(worst < 1e-9, "largest scaled difference {worst:.3e} at {at}");
    // The contact happened: sphere 1 left with a velocity other than its initial one.
    assert!((sc.spheres().vel[0][0] - 0.8).abs() > 0.1);

    // With the means instead (restitution 0.6, friction 0.5), the same scene departs from LIGGGHTS by far more.
    let mut mean = pair_builder(&mats, NO_SPIN).build(HertzMindlin::from_materials(&mats)).unwrap();
    let (worst_mean, _) = worst_difference(&mut mean, &rows);
    assert!(worst_mean > 1e-3, "the pair values made no difference ({worst_mean:.3e})");
}

#[test]
fn spinning_spheres_match_liggghts() {
    let rows = trajectory("pair_spin");
    let mats = [Material::settle_benchmark(), second()];
    let b = pair_builder(&mats, [[10.0, -20.0, 50.0], [30.0, 0.0, -40.0]]);
    let mut sc = b.build(HertzMindlin::from_materials(&mats).with_pairs(&mats, &impact_pairs(None)).unwrap()).unwrap();
    assert_eq!(sc.spheres().omega[1], [30.0, 0.0, -40.0]);
    let (worst, at) = worst_difference(&mut sc, &rows);
    println!("largest scaled difference from LIGGGHTS {worst:.2e} ({at})");
    assert!(worst < 1e-9, "largest scaled difference {worst:.2e} at {at}");
    // A bad spin is refused by name.
    let bad = pair_builder(&mats, [[0.0; 3], [0.0, f64::NAN, 0.0]]);
    let e = match bad.build(HertzMindlin::from_materials(&mats)) {
        Ok(_) => panic!("a NaN spin was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("spheres[1].omega_rad_s"), "{e}");
}

#[test]
fn unequal_spheres_with_rolling_friction_match_liggghts() {
    let rows = trajectory("pair_roll");
    let mats = [grain(), second()];
    // LIGGGHTS's matrices as in `pair_impact`, and rolling friction 0.05 0.03 / 0.03 0.1.
    let law = HertzMindlinRolling::from_materials(&mats).with_pairs(&mats, &impact_pairs(Some(0.03))).unwrap();
    let mut sc = pair_builder(&mats, NO_SPIN).build(law).unwrap();
    let (worst, at) = worst_difference(&mut sc, &rows);
    println!("largest scaled difference from LIGGGHTS {worst:.2e} ({at})");
    assert!(worst < 1e-9, "largest scaled difference {worst:.3e} at {at}");
    // Rolling friction changed the outcome: the same scene without it ends elsewhere.
    // (A law without rolling refuses a rolling value: the pair is given without it.)
    let plain = HertzMindlin::from_materials(&mats).with_pairs(&mats, &impact_pairs(None)).unwrap();
    let (worst_plain, _) = worst_difference(&mut pair_builder(&mats, NO_SPIN).build(plain).unwrap(), &rows);
    assert!(worst_plain > 1e-6, "rolling friction made no difference ({worst_plain:.3e})");
}

#[test]
fn spheres_on_a_plane_with_rolling_friction_match_liggghts() {
    let rows = trajectory("wall_roll");
    let mats = [grain(), second()];
    let pairs = wall_pairs();
    let mut b = SceneBuilder::new();
    let (a, c) = (b.material(mats[0]), b.material(mats[1]));
    b.sphere(SphereSpec { pos_m: [0.0, 0.0, 1.2e-3], vel_m_s: [0.5, 0.2, -0.8], radius_m: 1e-3, material: a });
    b.sphere(SphereSpec { pos_m: [5e-3, 0.0, 0.6e-3], vel_m_s: [0.3, 0.0, 0.0], radius_m: 0.6e-3, material: a });
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]).with_material(c));
    b.dt_s(1e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).skin_m(0.5e-3);
    let law = HertzMindlinRolling::from_materials(&mats).with_pairs(&mats, &pairs).unwrap();
    let mut sc = b.build(law).unwrap();
    let (worst, at) = worst_difference(&mut sc, &rows);
    println!("largest scaled difference from LIGGGHTS {worst:.2e} ({at})");
    assert!(worst < 1e-9, "largest scaled difference {worst:.3e} at {at}");
    // The sliding sphere spun up (friction) and the thrown one bounced.
    assert!(sc.spheres().omega[1][1] > 10.0 && sc.spheres().vel[0][2] > 0.0);
}

#[test]
fn spheres_inside_a_moving_cylinder_match_liggghts() {
    let rows = trajectory("cyl_roll");
    let mats = [grain(), second()];
    let pairs = wall_pairs();
    let build = |surface_speed_m_s: f64| {
        let mut b = SceneBuilder::new();
        let (a, c) = (b.material(mats[0]), b.material(mats[1]));
        let sphere = |pos_m, vel_m_s, radius_m| SphereSpec { pos_m, vel_m_s, radius_m, material: a };
        b.spinning_sphere(sphere([3.5e-3, 0.0, 5e-3], [0.6, 0.3, -0.2], 1e-3), [0.0, 40.0, -30.0]);
        b.sphere(sphere([0.0, -4.35e-3, 8e-3], [0.5, 0.0, 0.0], 0.6e-3));
        b.spinning_sphere(sphere([-2e-3, 2.5e-3, 2e-3], [-0.3, 0.4, 0.1], 0.8e-3), [20.0, 0.0, 60.0]);
        // LIGGGHTS's `zcylinder` is infinite: this one reaches 50 mm past the spheres at both ends. Its surface
        // moves along the axis (LIGGGHTS `shear z 0.05`), which changes only the contacts' sliding velocity.
        let motion = WallMotion { velocity_m_s: [0.0, 0.0, surface_speed_m_s], ..Default::default() };
        b.wall(Wall::cylinder([0.0, 0.0, -0.05], [0.0, 0.0, 1.0], 5e-3, 0.1).with_material(c).with_motion(motion));
        b.dt_s(1e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).skin_m(0.5e-3);
        let law = HertzMindlinRolling::from_materials(&mats).with_pairs(&mats, &pairs).unwrap();
        b.build(law).unwrap()
    };
    let mut sc = build(0.05);
    let (worst, at) = worst_difference(&mut sc, &rows);
    println!("largest scaled difference from LIGGGHTS {worst:.2e} ({at})");
    assert!(worst < 1e-9, "largest scaled difference {worst:.3e} at {at}");
    // All three met the wall: the thrown ones came back towards the axis, the running one stayed on it.
    let sp = sc.spheres();
    assert!(sp.vel[0][0] < 0.0 && sp.vel[2][1] < 0.0);
    let rho = (sp.pos[1][0].powi(2) + sp.pos[1][1].powi(2)).sqrt();
    assert!(rho > 4.35e-3, "{rho}");
    // The wall's motion mattered: a cylinder at rest ends elsewhere.
    let (worst_still, _) = worst_difference(&mut build(0.0), &rows);
    assert!(worst_still > 1e-6, "the wall's motion made no difference ({worst_still:.3e})");
}

#[test]
fn spheres_on_a_turning_plane_match_liggghts() {
    let rows = trajectory("tilt_roll");
    let mats = [grain(), second()];
    let pairs = wall_pairs();
    // LIGGGHTS `move/mesh rotate ... axis 0 1 0 period 0.5`: 2 pi / 0.5 s about +y through the origin.
    let omega = [0.0, 2.0 * std::f64::consts::PI / 0.5, 0.0];
    // `from_start`: the plane turns from t = 0, as dem-core's walls do. LIGGGHTS's mesh has no velocity until its
    // mover first runs, in step 1, so the force at t = 0 (the one the first half-kick uses) sees the plane at
    // rest; building the plane at rest and starting it after `build` (which computes that force) does the same.
    let build = |omega_rad_s: V3, from_start: bool| {
        let mut b = SceneBuilder::new();
        let (a, c) = (b.material(mats[0]), b.material(mats[1]));
        let sphere = |pos_m, vel_m_s, radius_m| SphereSpec { pos_m, vel_m_s, radius_m, material: a };
        b.sphere(sphere([6e-3, 3e-3, 0.999e-3], [0.0; 3], 1e-3));
        b.spinning_sphere(sphere([-6e-3, 4e-3, 1.5e-3], [0.2, 0.1, -0.3], 0.6e-3), [0.0, 30.0, 0.0]);
        let motion = WallMotion { angular_velocity_rad_s: omega_rad_s, ..Default::default() };
        let plane = Wall::plane([0.0; 3], [0.0, 0.0, 1.0]).with_material(c);
        b.wall(if from_start { plane.with_motion(motion) } else { plane });
        b.dt_s(2e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).skin_m(0.5e-3);
        let law = HertzMindlinRolling::from_materials(&mats).with_pairs(&mats, &pairs).unwrap();
        let mut sc = b.build(law).unwrap();
        sc.wall_mut(0).unwrap().motion = motion;
        sc
    };
    let mut sc = build(omega, false);
    let (worst, at) = worst_difference(&mut sc, &rows);
    println!("largest scaled difference from LIGGGHTS {worst:.2e} ({at})");
    assert!(worst < 1e-9, "largest scaled difference {worst:.3e} at {at}");
    // The resting sphere was left behind by the plane, landed on it again and was set turning.
    let sp = sc.spheres();
    assert!(sp.pos[0][2] < 0.0 && sp.omega[0][1] > 10.0, "{:?} {:?}", sp.pos[0], sp.omega[0]);
    // The start matters here: the resting sphere's first contact lasts 7 steps, and with the plane turning at
    // t = 0 it leaves with another velocity and lands elsewhere.
    let (worst_start, _) = worst_difference(&mut build(omega, true), &rows);
    assert!(worst_start > 1e-3, "the start made no difference ({worst_start:.3e})");
    // So does the turning: a plane at rest ends elsewhere.
    let (worst_still, _) = worst_difference(&mut build([0.0; 3], true), &rows);
    assert!(worst_still > 1e-3, "the wall's turning made no difference ({worst_still:.3e})");
}
