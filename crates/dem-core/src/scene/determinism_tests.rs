//! Determinism: 1 vs 2 threads, rerun, and checkpoint-restart, compared bit for bit (beside the scene, as
//! they read its storage order and neighbour list).

use crate::law::HertzMindlin;
use crate::{ClumpSpec, Material, Scene, SceneBuilder, SphereSpec, StopReason, Wall, WallMotion};
use rand::{Rng, SeedableRng};

/// A small frictional scene with walls (one moving and rotating), clumps and more than one parallel block.
fn scene(threads: usize) -> Scene<HertzMindlin> {
    let m = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let l = 0.02;
    let mut k = 0;
    'fill: for iz in 0..20 {
        for iy in 0..8 {
            for ix in 0..8 {
                let p = [1.2e-3 + 2.05e-3 * ix as f64, 1.2e-3 + 2.05e-3 * iy as f64, 1.2e-3 + 2.05e-3 * iz as f64];
                // Fast enough (1 m/s) that spheres change cells, so the spatial re-sorts change the storage order.
                let v = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
                if k % 50 == 7 && ix < 7 {
                    let a = [p[0] - 0.4e-3, p[1], p[2]];
                    let q = [p[0] + 0.4e-3, p[1], p[2]];
                    b.clump(ClumpSpec { members: vec![(a, 0.6e-3), (q, 0.6e-3)], vel_m_s: v, material: id });
                } else {
                    b.sphere(SphereSpec {
                        pos_m: p,
                        vel_m_s: v,
                        radius_m: 1e-3 * rng.random_range(0.8..1.0),
                        material: id,
                    });
                }
                k += 1;
                if k == 600 {
                    break 'fill;
                }
            }
        }
    }
    for (p, n) in [
        ([0.0; 3], [1.0, 0.0, 0.0]),
        ([l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0; 3], [0.0, 1.0, 0.0]),
        ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
    ] {
        b.wall(Wall::plane(p, n));
    }
    let floor = Wall::plane([0.0; 3], [0.0, 0.0, 1.0]).with_motion(WallMotion {
        velocity_m_s: [0.0, 0.0, 0.01],
        angular_velocity_rad_s: [0.0, 0.5, 0.0],
        pivot_m: [0.01, 0.01, 0.0],
    });
    b.wall(floor);
    b.dt_s(2e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).threads(threads).track_dissipation(true);
    b.build(HertzMindlin::from_materials(&[m])).unwrap()
}

fn fingerprint(s: &Scene<HertzMindlin>) -> Vec<u64> {
    let sp = s.spheres();
    let mut v = Vec::new();
    for i in 0..sp.len() {
        for c in 0..3 {
            v.push(sp.pos[i][c].to_bits());
            v.push(sp.vel[i][c].to_bits());
            v.push(sp.omega[i][c].to_bits());
            v.push(sp.force[i][c].to_bits());
        }
    }
    for w in s.walls() {
        for c in 0..3 {
            v.push(w.load.force_n[c].to_bits());
            v.push(w.load.moment_nm[c].to_bits());
        }
    }
    let e = s.energy();
    v.push(e.kinetic_j.to_bits());
    v.push(e.friction_j.to_bits());
    v
}

/// Three threads, and two threads stepped one step at a time (rayon loops, no crew), take the path where the
/// gather sums the partner side from the slots; one thread and a two-thread run sum it in the pair kernel.
#[test]
fn three_threads_and_single_steps_are_bitwise_identical_to_one_thread() {
    let mut a = scene(1);
    let mut b = scene(3);
    let mut c = scene(2);
    a.run(1200);
    b.run(1200);
    for _ in 0..1200 {
        c.step();
    }
    let fa = fingerprint(&a);
    assert_eq!(fa, fingerprint(&b), "1 vs 3 threads differ");
    assert_eq!(fa, fingerprint(&c), "run vs step on 2 threads differ");
    assert_eq!(a.contact_forces(), b.contact_forces());
}

#[test]
fn one_and_two_threads_and_rerun_are_bitwise_identical() {
    let mut a = scene(1);
    let mut b = scene(2);
    let mut c = scene(1);
    let (mut contact_steps, mut wall_steps) = (0, 0);
    let mut ra = a.last_report();
    for _ in 0..1500 {
        ra = a.step();
        contact_steps += ra.contacts;
        wall_steps += ra.wall_contacts;
    }
    let rb = b.run(1500);
    c.run(1500);
    assert!(ra.stop.is_none(), "{:?}", ra.stop);
    assert!(contact_steps > 10_000 && wall_steps > 1000, "{contact_steps} {wall_steps}");
    assert_eq!(ra.kinetic_j.to_bits(), rb.kinetic_j.to_bits());
    let fa = fingerprint(&a);
    assert_eq!(fa, fingerprint(&b), "1 vs 2 threads differ");
    assert_eq!(fa, fingerprint(&c), "rerun differs");
    assert!(a.neighbour_builds() > 1, "the run must cross neighbour-list rebuilds");
    // The load-balance diagnostic: none on one thread; on two (where the machine has two cores) each member's
    // wait is a part of the time the crew was held.
    assert!(a.crew_times().waited_s.is_empty() && c.crew_times().held_s == 0.0);
    let t = b.crew_times();
    if std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2 {
        assert_eq!(t.waited_s.len(), 2, "{t:?}");
        assert!(t.held_s > 0.0, "{t:?}");
        for f in t.waiting_fraction() {
            assert!((0.0..=1.0).contains(&f), "{t:?}");
        }
    }
}

#[test]
fn checkpoint_across_spatial_sorts_resumes_bitwise() {
    // Checkpoint after the first re-sort (step >= 1000), resume through the next one.
    let mut straight = scene(1);
    straight.run(2300);
    let mut first = scene(2);
    first.run(1100);
    let order_1100 = first.storage_order().to_vec();
    let bytes = first.checkpoint_bytes();
    drop(first);
    let mut resumed = scene(1);
    assert_ne!(resumed.storage_order(), &order_1100[..], "the storage was re-sorted before the checkpoint");
    resumed.restore_checkpoint_bytes(&bytes, std::path::Path::new("memory")).unwrap();
    assert_eq!(resumed.storage_order(), &order_1100[..]);
    resumed.run(1200);
    assert_ne!(resumed.storage_order(), &order_1100[..], "the storage was re-sorted after the checkpoint");
    assert_eq!(fingerprint(&straight), fingerprint(&resumed));
    assert_eq!(straight.contact_forces(), resumed.contact_forces());
    assert_eq!(straight.wall_contact_forces(), resumed.wall_contact_forces());
    assert_eq!(straight.contact_counts(), resumed.contact_counts());
}

/// A checkpoint cut short, extended or with any one byte changed is refused, naming the file and the damage,
/// and the scene is left as it was.
#[test]
fn a_damaged_checkpoint_is_refused() {
    let mut first = scene(1);
    first.run(50);
    let good = first.checkpoint_bytes();
    let path = std::path::Path::new("run.checkpoint");
    let mut target = scene(1);
    let before = fingerprint(&target);
    let refuse = |target: &mut Scene<HertzMindlin>, bytes: &[u8], what: &str, expect: &str| {
        let e = target.restore_checkpoint_bytes(bytes, path).expect_err(what).to_string();
        assert!(e.contains("run.checkpoint") && e.contains(expect), "{what}: {e}");
    };
    for cut in [0, 7, 8, 20, good.len() / 2, good.len() - 16, good.len() - 1] {
        let expect = if cut < 8 { "not a dem-core checkpoint" } else { "damaged" };
        refuse(&mut target, &good[..cut], &format!("cut to {cut}"), expect);
    }
    let mut longer = good.clone();
    longer.push(0);
    refuse(&mut target, &longer, "one byte more", "damaged");
    // Some 2000 bytes spread over the file after the magic, and each trailer byte, one bit each (the bit cycles
    // with the position).
    let stride = (good.len() / 2000).max(1);
    for at in (8..good.len()).step_by(stride).chain(good.len() - 16..good.len()) {
        let mut b = good.clone();
        b[at] ^= 1 << (at % 8);
        refuse(&mut target, &b, &format!("byte {at}"), "damaged");
    }
    assert_eq!(fingerprint(&target), before, "a refused checkpoint changed the scene");
    target.restore_checkpoint_bytes(&good, path).unwrap();
    assert_eq!(fingerprint(&target), fingerprint(&first));
}

/// Every public output is in the user's order although the engine stores the spheres sorted in space.
#[test]
fn outputs_are_in_user_order_after_spatial_sorts() {
    let m = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    let mut specs = Vec::new();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    // A shuffled lattice, so the user order is far from the spatial order.
    let mut cells: Vec<usize> = (0..512).collect();
    for k in (1..cells.len()).rev() {
        cells.swap(k, rng.random_range(0..=k));
    }
    for &c in &cells[..400] {
        let (ix, iy, iz) = (c % 8, (c / 8) % 8, c / 64);
        let p = [1.2e-3 + 2.1e-3 * ix as f64, 1.2e-3 + 2.1e-3 * iy as f64, 1.2e-3 + 2.1e-3 * iz as f64];
        let s = SphereSpec { pos_m: p, vel_m_s: [0.0; 3], radius_m: 1e-3, material: id };
        specs.push(s);
        b.sphere(s);
    }
    let members = vec![([8e-3, 8e-3, 20e-3], 0.8e-3), ([9e-3, 8e-3, 20e-3], 0.8e-3)];
    b.clump(ClumpSpec { members: members.clone(), vel_m_s: [0.0; 3], material: id });
    // User sphere 137 is shot into the floor: the overlap stop must name it.
    let fast = 137;
    b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    b.dt_s(2e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0);
    let mut sc: Scene<HertzMindlin> = b.build(HertzMindlin::from_materials(&[m])).unwrap();
    assert!(sc.storage_order().iter().enumerate().any(|(k, &u)| k != u as usize), "storage is sorted");
    let sp = sc.spheres();
    for (k, s) in specs.iter().enumerate() {
        assert_eq!(sp.pos[k], s.pos_m);
    }
    let cl = sc.clumps().unwrap();
    assert_eq!(cl.members, vec![400, 401]);
    assert_eq!(sp.pos[400], members[0].0);
    sc.run(1500); // crosses the re-sort at step 1000
    let sp = sc.spheres();
    for (k, s) in specs.iter().enumerate() {
        // Fell under gravity from its own start, nothing else: same x, y to rounding of the contacts.
        assert!((sp.pos[k][0] - s.pos_m[0]).abs() < 1e-4 && (sp.pos[k][1] - s.pos_m[1]).abs() < 1e-4, "{k}");
    }
    // Now shoot sphere `fast` into the floor (a new scene: same order, one velocity changed).
    let mut b2 = SceneBuilder::new();
    let id2 = b2.material(m);
    for (k, s) in specs.iter().enumerate() {
        let v = if k == fast { [0.0, 0.0, -500.0] } else { [0.0; 3] };
        b2.sphere(SphereSpec { vel_m_s: v, material: id2, ..*s });
    }
    b2.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    b2.dt_s(2e-6).gravity_m_s2([0.0; 3]).cundall_damping(0.0).allow_unsafe_dt(true);
    let mut sc2: Scene<HertzMindlin> = b2.build(HertzMindlin::from_materials(&[m])).unwrap();
    let rep = sc2.run(100);
    let stop = rep.stop.expect("the fast sphere must stop the run");
    // It hits the sphere below it in the lattice, or the floor if there is none.
    let p = specs[fast].pos_m;
    let below = specs
        .iter()
        .position(|s| s.pos_m[0] == p[0] && s.pos_m[1] == p[1] && (p[2] - s.pos_m[2] - 2.1e-3).abs() < 1e-9);
    match (stop.reason, below) {
        (StopReason::ExcessiveOverlap { i, j: Some(j), .. }, Some(k)) => {
            assert!((i, j) == (fast, k) || (i, j) == (k, fast), "{stop}");
            assert!(stop.particle == fast || stop.particle == k);
        }
        (StopReason::ExcessiveOverlap { i, j: None, wall: Some(0), .. }, None) => assert_eq!(i, fast),
        _ => panic!("unexpected stop {stop} (sphere below: {below:?})"),
    }
}

#[test]
fn checkpoint_restart_is_bitwise() {
    let dir = std::env::temp_dir().join(format!("dem-core-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.ckpt");
    let mut straight = scene(1);
    straight.run(1200);
    let mut first = scene(2);
    first.run(700);
    first.write_checkpoint(&path).unwrap();
    drop(first);
    let mut resumed = scene(1);
    resumed.restore_checkpoint(&path).unwrap();
    assert_eq!(resumed.step_count(), 700);
    resumed.run(500);
    assert_eq!(fingerprint(&straight), fingerprint(&resumed));
    // A corrupt or foreign checkpoint is refused with a clear error, and the scene is left untouched.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = resumed.restore_checkpoint(&path).unwrap_err().to_string();
    assert!(e.contains("truncated") || e.contains("entries"), "{e}");
    std::fs::write(&path, b"hello").unwrap();
    assert!(resumed.restore_checkpoint(&path).unwrap_err().to_string().contains("not a dem-core checkpoint"));
    assert_eq!(resumed.step_count(), 1200);
    std::fs::remove_dir_all(&dir).ok();
}

/// 320 dimers (five blocks of the clump stage) moving fast enough to collide and re-sort: 1, 2 and 3 threads, and
/// two threads stepped one step at a time, give the same bits.
#[test]
fn a_scene_of_many_clumps_is_bitwise_identical_on_any_thread_count() {
    let build = |threads: usize| {
        let m = Material::settle_benchmark();
        let mut b = SceneBuilder::new();
        let id = b.material(m);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        for iz in 0..5 {
            for iy in 0..8 {
                for ix in 0..8 {
                    let p = [1.5e-3 + 2.1e-3 * ix as f64, 1.5e-3 + 2.1e-3 * iy as f64, 1.5e-3 + 2.1e-3 * iz as f64];
                    let v = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
                    let members = vec![([p[0] - 0.4e-3, p[1], p[2]], 0.6e-3), ([p[0] + 0.4e-3, p[1], p[2]], 0.6e-3)];
                    b.clump(ClumpSpec { members, vel_m_s: v, material: id });
                }
            }
        }
        let l = 0.018;
        for (p, n) in [
            ([0.0; 3], [1.0, 0.0, 0.0]),
            ([l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            ([0.0; 3], [0.0, 1.0, 0.0]),
            ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
            ([0.0; 3], [0.0, 0.0, 1.0]),
        ] {
            b.wall(Wall::plane(p, n));
        }
        b.dt_s(2e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.05).threads(threads);
        b.clump_quadrature(crate::ClumpQuadrature { points_per_min_radius: 6 });
        b.build(HertzMindlin::from_materials(&[m])).unwrap()
    };
    let (mut a, mut b, mut c, mut d) = (build(1), build(2), build(3), build(2));
    assert_eq!(a.clumps().unwrap().len(), 320);
    a.run(800);
    b.run(800);
    c.run(800);
    for _ in 0..800 {
        d.step();
    }
    let fa = fingerprint(&a);
    assert_eq!(fa, fingerprint(&b), "1 vs 2 threads differ");
    assert_eq!(fa, fingerprint(&c), "1 vs 3 threads differ");
    assert_eq!(fa, fingerprint(&d), "run vs step on 2 threads differ");
    assert!(a.last_report().contacts > 0, "the clumps never touched");
}
