//! The read-only contact lists (`Scene::contact_forces`, `Scene::wall_contact_forces`), the summed wall
//! stiffness of `WallLoad`, and wall geometry edited through `Scene::wall_mut`.

#![allow(clippy::needless_range_loop)] // Component loops over x, y, z read clearer with an index.

use approx::assert_relative_eq;
use dem_core::law::{FrictionlessHertz, HertzMindlin};
use dem_core::{Material, Scene, SceneBuilder, SphereSpec, Wall, WallShape};

fn hertz_y_eff(m: &Material) -> f64 {
    // 1/Y* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (LIGGGHTS Yeff), one material.
    m.youngs_modulus_pa / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio))
}

/// Two spheres pressed together at rest, no gravity: right after the build the forces are those of t = 0
/// (zero velocities), so the normal force is the pure Hertz force 4/3 Y* sqrt(R* d) d.
#[test]
fn two_pressed_spheres_carry_the_hertz_force_and_obey_newtons_third_law() {
    let m = Material::settle_benchmark();
    let r = 1e-3;
    let overlap = 0.01 * r;
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    // Added in the order (larger x first) so that the engine's owner is not the user's first sphere.
    let c = [0.3e-3, -0.2e-3, 0.1e-3];
    let dir = [0.6, 0.0, 0.8];
    let half = 0.5 * (2.0 * r - overlap);
    b.sphere(SphereSpec {
        pos_m: [c[0] + half * dir[0], c[1], c[2] + half * dir[2]],
        vel_m_s: [0.0; 3],
        radius_m: r,
        material: id,
    });
    b.sphere(SphereSpec {
        pos_m: [c[0] - half * dir[0], c[1], c[2] - half * dir[2]],
        vel_m_s: [0.0; 3],
        radius_m: r,
        material: id,
    });
    b.dt_s(1e-7).gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let scene: Scene<HertzMindlin> = b.build(HertzMindlin::from_materials(&[m])).unwrap();
    let list = scene.contact_forces();
    assert_eq!(list.len(), 1);
    let cf = list[0];
    assert_eq!((cf.i, cf.j), (0, 1));
    let delta = 2.0 * r - 2.0 * half;
    assert_relative_eq!(cf.overlap_m, delta, max_relative = 1e-9);
    let expected = 4.0 / 3.0 * hertz_y_eff(&m) * (0.5 * r * delta).sqrt() * delta;
    assert_relative_eq!(cf.normal_magnitude_n, expected, max_relative = 1e-12);
    // The normal points from j (the lower-left sphere) into i, along +dir; the force pushes i along it.
    for a in 0..3 {
        assert_relative_eq!(cf.normal[a], dir[a], epsilon = 1e-9);
        assert_relative_eq!(cf.normal_force_n[a], expected * dir[a], epsilon = 1e-12 * expected);
        assert!(cf.tangential_force_n[a].abs() <= 1e-12 * expected, "{cf:?}");
        // Contact point at the middle of the overlap (here the centre c), branch x_j - x_i.
        assert_relative_eq!(cf.contact_point_m[a], c[a], epsilon = 1e-12);
        assert_relative_eq!(cf.branch_m[a], -2.0 * half * dir[a], epsilon = 1e-12);
    }
    // Newton's third law: the integrator's sphere forces are +-the listed pair force.
    let f = cf.force_on_i_n();
    let sp = scene.spheres();
    for a in 0..3 {
        assert_relative_eq!(sp.force[0][a], f[a], epsilon = 1e-12 * expected);
        assert_eq!(sp.force[0][a], -sp.force[1][a]);
    }
    assert!(scene.wall_contact_forces().is_empty());
}

/// A frictional bed of 36 spheres falling into a box of five walls, with Cundall damping `alpha`.
fn bed(alpha: f64) -> (Scene<HertzMindlin>, usize, Material) {
    let m = Material { restitution: 0.3, ..Material::settle_benchmark() };
    let r = 1e-3;
    let l = 6.2e-3;
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    let mut k = 0;
    for iz in 0..4 {
        for iy in 0..3 {
            for ix in 0..3 {
                let jitter = 1e-5 * ((k * 7 % 5) as f64 - 2.0);
                b.sphere(SphereSpec {
                    pos_m: [
                        1.05e-3 + 2.05e-3 * ix as f64 + jitter,
                        1.05e-3 + 2.05e-3 * iy as f64,
                        1.0e-3 + 1.9e-3 * iz as f64,
                    ],
                    vel_m_s: [0.0; 3],
                    radius_m: r * (0.9 + 0.02 * (k % 5) as f64),
                    material: id,
                });
                k += 1;
            }
        }
    }
    let floor = b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    for (p, n) in [
        ([0.0; 3], [1.0, 0.0, 0.0]),
        ([l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0; 3], [0.0, 1.0, 0.0]),
        ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
    ] {
        b.wall(Wall::plane(p, n));
    }
    let g = [0.0, 0.0, -9.81];
    b.dt_s(2e-6).gravity_m_s2(g).cundall_damping(alpha);
    (b.build(HertzMindlin::from_materials(&[m])).unwrap(), floor, m)
}

/// While the bed falls and collides, each sphere's force is gravity plus its listed contacts (to rounding), the
/// wall list sums to the wall loads, and the summed wall stiffness is the sum of the Hertz stiffnesses of the
/// listed wall contacts.
#[test]
fn listed_forces_add_up_to_the_sphere_forces_and_the_wall_loads() {
    let (mut scene, _, m) = bed(0.0);
    let g = scene.gravity_m_s2();
    let mut seen = (0, 0);
    let check = |s: &Scene<HertzMindlin>| {
        let sp = s.spheres();
        let n = sp.len();
        let mut sum = vec![[0.0f64; 3]; n];
        let mut scale_n = vec![0.0f64; n];
        for c in s.contact_forces() {
            assert!(c.i < c.j && c.overlap_m > 0.0);
            let f = c.force_on_i_n();
            for a in 0..3 {
                sum[c.i][a] += f[a];
                sum[c.j][a] -= f[a];
                scale_n[c.i] += f[a].abs();
                scale_n[c.j] += f[a].abs();
            }
        }
        let walls = s.wall_contact_forces();
        let mut load = vec![[0.0f64; 3]; s.walls().len()];
        let mut stiff = vec![0.0f64; s.walls().len()];
        for c in &walls {
            let f = c.force_on_sphere_n();
            for a in 0..3 {
                sum[c.sphere][a] += f[a];
                scale_n[c.sphere] += f[a].abs();
                load[c.wall][a] -= f[a];
            }
            let y = hertz_y_eff(&m);
            stiff[c.wall] += 4.0 / 3.0 * y * (sp.radius[c.sphere] * c.overlap_m).sqrt();
        }
        for i in 0..n {
            let w = sp.mass_kg[i];
            for a in 0..3 {
                let expect = sum[i][a] + w * g[a];
                let tol = 1e-12 * (scale_n[i] + w * 9.81);
                assert!((sp.force[i][a] - expect).abs() <= tol, "sphere {i} axis {a}: {} vs {expect}", sp.force[i][a]);
            }
        }
        for (w, wall) in s.walls().iter().enumerate() {
            assert_eq!(wall.load.contacts, walls.iter().filter(|c| c.wall == w).count());
            for a in 0..3 {
                assert_relative_eq!(wall.load.force_n[a], load[w][a], epsilon = 1e-12 + 1e-9 * load[w][a].abs());
            }
            assert_relative_eq!(wall.load.stiffness_n_m, stiff[w], max_relative = 1e-9, epsilon = 1e-300);
        }
    };
    for _ in 0..60 {
        scene.run(100);
        check(&scene);
        seen.0 += scene.contact_forces().len();
        seen.1 += scene.wall_contact_forces().len();
    }
    assert!(seen.0 > 200 && seen.1 > 200, "{seen:?}");
}

/// Once the damped bed has settled, the listed wall contacts carry its weight (the floor most of it).
#[test]
fn the_settled_bed_weight_is_carried_by_the_listed_wall_contacts() {
    let (mut scene, floor, _) = bed(0.7);
    scene.run(50_000);
    let weight: f64 = scene.spheres().mass_kg.iter().sum::<f64>() * 9.81;
    // Averaged over 10,000 steps, sampled every 50: the damped bed still rattles slightly.
    let (mut on_walls, mut on_floor) = (0.0, 0.0);
    for _ in 0..200 {
        scene.run(50);
        let list = scene.wall_contact_forces();
        on_walls += list.iter().map(|c| c.force_on_sphere_n()[2]).sum::<f64>() / 200.0;
        on_floor += list.iter().filter(|c| c.wall == floor).map(|c| c.force_on_sphere_n()[2]).sum::<f64>() / 200.0;
    }
    let ke = scene.last_report().kinetic_j;
    assert!(ke < 1e-9, "not settled: {ke}");
    assert_relative_eq!(on_walls, weight, max_relative = 1e-3);
    assert!(on_floor > 0.5 * weight && on_floor <= on_walls * (1.0 + 1e-12) + 1e-12, "{on_floor} {on_walls}");
    assert!(scene.wall_load(floor).unwrap().stiffness_n_m > 0.0);
}

/// A plate moved only by editing its `shape` through `wall_mut` (no prescribed velocity) must still be seen by
/// the sphere it reaches: the edit counts as wall travel, so the wall candidates are rebuilt in time.
#[test]
fn a_plate_moved_by_editing_its_shape_is_not_passed_unseen() {
    let m = Material::settle_benchmark();
    let r = 1e-3;
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    // A slow start (1 cm/s) gives the energy detector a budget: the edited plate does work it cannot see.
    b.sphere(SphereSpec { pos_m: [0.0, 0.0, 5e-3], vel_m_s: [0.0, 0.0, -1e-2], radius_m: r, material: id });
    let plate = b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    b.dt_s(1e-7).gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let mut scene: Scene<FrictionlessHertz> = b.build(FrictionlessHertz::from_materials(&[m])).unwrap();
    let dz = 1e-5; // 0.02 skin per edit: far below the rebuild threshold each time
    let mut first_contact = None;
    for k in 1..=403 {
        let z = k as f64 * dz;
        scene.wall_mut(plate).unwrap().shape = WallShape::Plane { point_m: [0.0, 0.0, z], normal: [0.0, 0.0, 1.0] };
        let rep = scene.step();
        assert!(rep.stop.is_none(), "{:?}", rep.stop);
        let bottom = scene.spheres().pos[0][2] - r;
        if z > bottom + 1e-12 {
            assert_eq!(rep.wall_contacts, 1, "plate at z = {z} m not in contact");
            first_contact.get_or_insert(k);
            let c = scene.wall_contact_forces();
            assert_eq!(c.len(), 1);
            assert!(c[0].normal_magnitude_n > 0.0);
            assert_relative_eq!(c[0].overlap_m, z - (scene.spheres().pos[0][2] - r), max_relative = 1e-6);
        } else if z < bottom - 1e-12 {
            assert_eq!(rep.wall_contacts, 0);
        }
    }
    assert!(first_contact.is_some());
    assert!(scene.spheres().vel[0][2] > -1e-2, "the plate pushes the sphere up");
}

/// `Scene::clear_contact_history`: two spheres stacked between two plates and sliding past each other build their
/// Mindlin springs, which the clear forgets (the next step's tangential force is one step's increment again, as at
/// the first step), while the overlaps, and so the normal forces, are kept.
#[test]
fn clearing_the_contact_history_forgets_the_springs_and_keeps_the_overlaps() {
    // No dashpot (e = 1) and heavy spheres: the slip rate stays what it was set to, so the springs grow linearly.
    let m = Material { restitution: 1.0, density_kg_m3: 1e9, ..Material::settle_benchmark() };
    let r = 1e-3;
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    b.sphere(SphereSpec { pos_m: [0.0, 0.0, 0.999 * r], vel_m_s: [1e-6, 0.0, 0.0], radius_m: r, material: id });
    b.sphere(SphereSpec { pos_m: [0.0, 0.0, 2.997 * r], vel_m_s: [-1e-6, 0.0, 0.0], radius_m: r, material: id });
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    b.wall(Wall::plane([0.0, 0.0, 3.996 * r], [0.0, 0.0, -1.0]));
    b.dt_s(1e-8).gravity_m_s2([0.0; 3]).cundall_damping(0.0);
    let mut scene: Scene<HertzMindlin> = b.build(HertzMindlin::from_materials(&[m])).unwrap();
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let ft = |s: &Scene<HertzMindlin>| {
        let wall: f64 = s.wall_contact_forces().iter().map(|c| norm(c.tangential_force_n)).sum();
        let pair: f64 = s.contact_forces().iter().map(|c| norm(c.tangential_force_n)).sum();
        assert_eq!((s.wall_contact_forces().len(), s.contact_forces().len()), (2, 1));
        (wall, pair)
    };
    scene.step();
    let first = ft(&scene);
    scene.run(20_000);
    let built = ft(&scene);
    assert!(built.0 > 1e3 * first.0 && built.1 > 1e3 * first.1, "{first:?} -> {built:?}");
    let overlap = scene.contact_forces()[0].overlap_m;
    scene.clear_contact_history();
    scene.step();
    let after = ft(&scene);
    assert!(after.0 < 2.0 * first.0 && after.1 < 2.0 * first.1, "{first:?}, cleared {after:?}");
    assert_relative_eq!(scene.contact_forces()[0].overlap_m, overlap, max_relative = 1e-2);
}
