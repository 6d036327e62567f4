//! dem-core's linear and Hertz laws against YADE 2023.02a, the engine of the dissertation, step for step.
//!
//! `fixtures/peers/yade/linear_frictionless.csv` is YADE's own output (`xtask/peers/frictionless_yade.py linear`,
//! rerun by `cargo xtask peer-trajectories`): `Ip2_FrictMat_FrictMat_FrictPhys` with
//! `Law2_ScGeom_FrictPhys_CundallStrack`, frictionless, no damping, no gravity; two unequal spheres in an oblique
//! impact, and a third sphere thrown at a wall. `hertz_frictionless.csv` (`frictionless_yade.py hertz`) is the same
//! scene under `Ip2_FrictMat_FrictMat_MindlinPhys` with `Law2_ScGeom_MindlinPhys_Mindlin` (F_n = 4/3 E* sqrt(R*)
//! delta^1.5, no damping). YADE integrates by leapfrog, so its velocities are half a step off dem-core's velocity
//! Verlet ones; the positions are the same sequence in both, and are what is compared.
//!
//! What it shows:
//! - Sphere-sphere: k_n = 2 E R* is YADE's 2 E_a R_a E_b R_b / (E_a R_a + E_b R_b) for one material; the positions
//!   agree to 1e-15 of 1 mm.
//! - Sphere-wall: YADE takes the wall as a second spring of the sphere's own radius, k_n = E r; dem-core by
//!   default as a sphere of infinite radius (R* = r, [`WallRadius::HalfSpace`]), k_n = 2 E r, as LIGGGHTS's walls
//!   do. So a default dem-core wall is twice as stiff as a YADE wall of the same material.
//!   [`WallRadius::EqualSphere`] (R* = r / 2) is YADE's convention: with it the positions agree to 1e-15 of 1 mm
//!   too. So does a wall material with E / 3 under the default (pair modulus 2 E E_w / (E + E_w) = E / 2).
//! - Hertz: YADE's MindlinPhys takes the wall the same way (R* = r / 2); with [`WallRadius::EqualSphere`] the
//!   positions agree to 1e-15 of 1 mm, with the default the sphere at the wall is 3.1e-3 of 1 mm off.
//!
//! With friction the two codes' tangential springs differ slightly (YADE also turns the shear force with the
//! spin of the contact; dem-core projects it into the new tangent plane, as LIGGGHTS does): over this impact
//! the positions differ by about 1e-4 of 1 mm. That case is not a fixture.
use dem_core::law::{FrictionlessHertz, FrictionlessLinear};
use dem_core::ContactLaw;
use dem_core::{Material, SceneBuilder, SphereSpec, Wall, WallRadius};

/// Positions by (iteration, body): YADE's `O.iter` when its PyRunner ran, which is after that iteration's
/// integration, i.e. after `iteration + 1` steps.
fn yade_positions(fixture: &str) -> Vec<(u64, usize, [f64; 3])> {
    let path = format!("{}/../../fixtures/peers/yade/{fixture}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(f.len(), 11, "{path}: {l}");
            (f[0] as u64 + 1, f[1] as usize, [f[2], f[3], f[4]])
        })
        .collect()
}

/// The largest position difference from YADE's linear law per dem-core sphere (in units of 1 mm), with the wall
/// material's Young's modulus `wall_e_pa` and the wall convention `wall_radius`.
fn differences(wall_e_pa: f64, wall_radius: WallRadius) -> [f64; 3] {
    differences_for("linear_frictionless.csv", FrictionlessLinear::from_materials, wall_e_pa, wall_radius)
}

/// [`differences`] for the law `law` against the YADE fixture `fixture`.
fn differences_for<L: ContactLaw>(
    fixture: &str,
    law: impl Fn(&[Material]) -> L,
    wall_e_pa: f64,
    wall_radius: WallRadius,
) -> [f64; 3] {
    let grain = Material { friction_coefficient: 0.0, restitution: 1.0, ..Material::settle_benchmark() };
    let wall = Material { youngs_modulus_pa: wall_e_pa, ..grain };
    let mut b = SceneBuilder::new();
    let (g, w) = (b.material(grain), b.material(wall));
    b.sphere(SphereSpec { pos_m: [0.0, 0.0, 0.0], vel_m_s: [0.8, 0.1, 0.0], radius_m: 1e-3, material: g });
    b.sphere(SphereSpec { pos_m: [1.6e-3, 0.0, 0.7e-3], vel_m_s: [-0.4, 0.0, 0.2], radius_m: 0.5e-3, material: g });
    b.sphere(SphereSpec { pos_m: [5e-3, 0.0, -0.9e-3], vel_m_s: [0.3, 0.0, -0.2], radius_m: 0.6e-3, material: g });
    b.wall(Wall::plane([0.0, 0.0, -1.5e-3], [0.0, 0.0, 1.0]).with_material(w));
    b.dt_s(1e-6).gravity_m_s2([0.0; 3]).cundall_damping(0.0).skin_m(0.5e-3).wall_radius(wall_radius);
    let mut sc = b.build(law(&[grain, wall])).unwrap();
    // YADE body ids 0, 1, 3 (2 is the wall) are dem-core spheres 0, 1, 2.
    let ours = |body: usize| match body {
        0 => 0,
        1 => 1,
        3 => 2,
        b => panic!("unexpected YADE body {b}"),
    };
    let mut worst = [0.0f64; 3];
    for (step, body, want) in yade_positions(fixture) {
        while sc.step_count() < step {
            assert!(sc.step().stop.is_none());
        }
        let i = ours(body);
        for (got, want) in sc.spheres().pos[i].iter().zip(want) {
            let d = (got - want).abs() / 1e-3;
            assert!(d.is_finite());
            worst[i] = worst[i].max(d);
        }
    }
    worst
}

#[test]
fn the_frictionless_linear_law_matches_yade_with_yades_wall_stiffness() {
    // A wall of E / 3 has YADE's wall stiffness E r.
    let d = differences(5e7 / 3.0, WallRadius::HalfSpace);
    println!("largest position difference from YADE (of 1 mm), spheres 0, 1, wall sphere: {d:?}");
    assert!(d.iter().all(|&x| x < 1e-12), "{d:?}");
}

#[test]
fn a_wall_of_the_same_material_is_twice_as_stiff_as_yades() {
    let d = differences(5e7, WallRadius::HalfSpace);
    println!("with the grain's own E for the wall: {d:?}");
    // The sphere pair is unaffected; the sphere at the wall rebounds sooner than in YADE.
    assert!(d[0] < 1e-12 && d[1] < 1e-12, "{d:?}");
    assert!(d[2] > 1e-4, "{d:?}");
}

#[test]
fn yades_wall_convention_matches_yade_with_the_grains_own_material() {
    let d = differences(5e7, WallRadius::EqualSphere);
    println!("R* = r / 2 at the wall, the grain's own E: {d:?}");
    assert!(d.iter().all(|&x| x < 1e-12), "{d:?}");
}

#[test]
fn the_frictionless_hertz_law_matches_yades_mindlin() {
    let hertz = |w| differences_for("hertz_frictionless.csv", FrictionlessHertz::from_materials, 5e7, w);
    let d = hertz(WallRadius::EqualSphere);
    println!("Hertz, R* = r / 2 at the wall: {d:?}");
    assert!(d.iter().all(|&x| x < 1e-12), "{d:?}");
    // With the default walls (LIGGGHTS's) the pair still agrees and the sphere at the wall does not.
    let d = hertz(WallRadius::HalfSpace);
    println!("Hertz, R* = r at the wall: {d:?}");
    assert!(d[0] < 1e-12 && d[1] < 1e-12 && d[2] > 1e-4, "{d:?}");
}
