//! Contact physics against closed-form answers: restitution, Hertz contact time, inclined plane, energy.

use approx::assert_relative_eq;
use dem_core::law::{FrictionlessHertz, FrictionlessLinear, HertzMindlin};
use dem_core::{ClumpSpec, ContactLaw, Material, Scene, SceneBuilder, SphereSpec, Wall};
use std::f64::consts::PI;

fn mat(e: f64, mu: f64) -> Material {
    Material { restitution: e, friction_coefficient: mu, ..Material::settle_benchmark() }
}

/// Two equal spheres approaching head-on at +-v; returns (rebound speed / impact speed, contact steps).
fn impact<L: ContactLaw>(law: L, m: Material, v: f64, dt: f64) -> (f64, u64) {
    let r = 1e-3;
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    b.sphere(SphereSpec { pos_m: [-r - 1e-6, 0.0, 0.0], vel_m_s: [v, 0.0, 0.0], radius_m: r, material: id });
    b.sphere(SphereSpec { pos_m: [r + 1e-6, 0.0, 0.0], vel_m_s: [-v, 0.0, 0.0], radius_m: r, material: id });
    b.dt_s(dt).gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let mut sc: Scene<L> = b.build(law).unwrap();
    let mut in_contact = 0;
    let mut touched = false;
    for _ in 0..2_000_000 {
        let rep = sc.step();
        assert!(rep.stop.is_none());
        if rep.contacts > 0 {
            in_contact += 1;
            touched = true;
        } else if touched {
            break;
        }
    }
    let v_out = sc.spheres().vel[1][0] - sc.spheres().vel[0][0];
    (v_out / (2.0 * v), in_contact)
}

#[test]
fn restitution_linear_and_hertz_within_one_percent() {
    for e in [0.5, 0.9] {
        let m = mat(e, 0.0);
        let (e_lin, _) = impact(FrictionlessLinear::from_materials(&[m]), m, 0.5, 2e-7);
        assert_relative_eq!(e_lin, e, max_relative = 0.01);
        let (e_hz, _) = impact(FrictionlessHertz::from_materials(&[m]), m, 0.5, 2e-7);
        assert_relative_eq!(e_hz, e, max_relative = 0.01);
    }
}

#[test]
fn hertz_contact_duration_matches_analytic() {
    // Elastic Hertz impact: t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5), v the relative impact speed
    // (Johnson, Contact Mechanics, eq. 11.24; LIGGGHTS `fix check/timestep/gran`).
    let m = mat(1.0, 0.0);
    let v = 0.5;
    let dt = 1e-7;
    let (e, steps) = impact(FrictionlessHertz::from_materials(&[m]), m, v / 2.0, dt);
    let r = 1e-3;
    let mass = m.density_kg_m3 * 4.0 / 3.0 * PI * r * r * r;
    let y = m.youngs_modulus_pa / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
    let tc = 2.868 * ((mass / 2.0).powi(2) / (r / 2.0 * y * y * v)).powf(0.2);
    // The step count resolves t_c to dt / t_c (about 1e-3 here); the constant 2.868 is given to 4 digits.
    assert_relative_eq!(steps as f64 * dt, tc, max_relative = 0.01);
    assert_relative_eq!(e, 1.0, max_relative = 1e-3);
}

/// Sphere or tripod clump on a plane with gravity tilted by `theta` (equivalent to an inclined plane).
/// Returns the mean down-slope acceleration between t = 0.02 s and t = 0.06 s.
fn incline_acceleration(theta: f64, mu: f64, tripod: bool) -> f64 {
    let m = mat(0.5, mu);
    let r = 1e-3;
    let g = 9.81;
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    let z = r * (1.0 - 4e-4);
    if tripod {
        let s = 3.0 * r;
        let members = vec![([0.0, 0.0, z], r), ([s, 0.0, z], r), ([0.5 * s, s * 0.75f64.sqrt(), z], r)];
        b.clump(ClumpSpec { members, vel_m_s: [0.0; 3], material: id });
    } else {
        b.sphere(SphereSpec { pos_m: [0.0, 0.0, z], vel_m_s: [0.0; 3], radius_m: r, material: id });
    }
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    b.dt_s(2e-6).gravity_m_s2([g * theta.sin(), 0.0, -g * theta.cos()]).cundall_damping(0.0);
    let mut sc = b.build(HertzMindlin::from_materials(&[m])).unwrap();
    let vx = |sc: &Scene<HertzMindlin>| match sc.clumps() {
        Some(c) => c.vel[0][0],
        None => sc.spheres().vel[0][0],
    };
    sc.run(10_000);
    let v1 = vx(&sc);
    sc.run(20_000);
    let v2 = vx(&sc);
    assert!(sc.stopped().is_none());
    (v2 - v1) / 0.04
}

#[test]
fn inclined_plane_stick_and_slide() {
    let (g, mu): (f64, f64) = (9.81, 0.5);
    // A tripod clump cannot roll: it sticks below tan(theta) = mu ...
    let th = 0.8 * mu.atan();
    let a = incline_acceleration(th, mu, true);
    assert!(a.abs() < 1e-3 * g * th.sin(), "tripod should stick, a = {a}");
    // ... and slides above with a = g (sin - mu cos).
    let th = 1.5 * mu.atan();
    let a = incline_acceleration(th, mu, true);
    assert_relative_eq!(a, g * (th.sin() - mu * th.cos()), max_relative = 0.01);
    // A sphere rolls without slip for tan(theta) < 7/2 mu (a = 5/7 g sin), and slides above.
    let th = 0.3f64;
    assert_relative_eq!(incline_acceleration(th, mu, false), 5.0 / 7.0 * g * th.sin(), max_relative = 0.01);
    let th = (4.0 * mu).atan();
    assert_relative_eq!(incline_acceleration(th, mu, false), g * (th.sin() - mu * th.cos()), max_relative = 0.01);
}

#[test]
fn frictionless_elastic_box_conserves_energy() {
    use rand::{Rng, SeedableRng};
    let m = mat(1.0, 0.0);
    let r = 1e-3;
    let l = 8e-3;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(42);
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    for ix in 0..3 {
        for iy in 0..3 {
            for iz in 0..3 {
                let p = [1.5e-3 + 2.5e-3 * ix as f64, 1.5e-3 + 2.5e-3 * iy as f64, 1.5e-3 + 2.5e-3 * iz as f64];
                let v = [rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)];
                b.sphere(SphereSpec { pos_m: p, vel_m_s: v, radius_m: r, material: id });
            }
        }
    }
    for (p, n) in [
        ([0.0; 3], [1.0, 0.0, 0.0]),
        ([l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0; 3], [0.0, 1.0, 0.0]),
        ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
        ([0.0; 3], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, l], [0.0, 0.0, -1.0]),
    ] {
        b.wall(Wall::plane(p, n));
    }
    b.dt_s(2e-7).gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let mut sc = b.build(FrictionlessHertz::from_materials(&[m])).unwrap();
    let e0 = sc.energy();
    let total0 = e0.kinetic_j + e0.elastic_j;
    let mut collisions = 0;
    for _ in 0..100_000 {
        let rep = sc.step();
        collisions += rep.contacts + rep.wall_contacts;
    }
    let e1 = sc.energy();
    let total1 = e1.kinetic_j + e1.elastic_j;
    assert!(collisions > 1000, "the test must exercise contacts ({collisions} contact-steps)");
    assert!(((total1 - total0) / total0).abs() < 1e-6, "relative drift {}", (total1 - total0) / total0);
}
