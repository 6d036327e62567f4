//! Determinism: 1 vs 2 threads, rerun, and checkpoint-restart, compared bit for bit.

use dem_core::law::HertzMindlin;
use dem_core::{ClumpSpec, Material, Scene, SceneBuilder, SphereSpec, Wall, WallMotion};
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
                let v = [rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)];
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
    assert!(a.neighbour_list().builds > 1, "the run must cross neighbour-list rebuilds");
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
