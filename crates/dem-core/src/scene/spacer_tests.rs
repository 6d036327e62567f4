//! The spacer block ([`super::SPACER_MIN_SPHERES`]): invisible in every output, in no list and no block anyone
//! runs, and without effect on the results (the same bits as a scene built without it).
use super::storage::TAIL_BYTES;
use super::*;
use crate::law::HertzMindlin;
use crate::walls::Wall;
use rand::{Rng, SeedableRng};

/// A frictional bed of `n` spheres falling in a box, with fast spheres so that the storage is re-sorted and
/// the groups' cut moves.
fn bed(n: usize, threads: usize, spacer: bool) -> Scene<HertzMindlin> {
    let m = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(21);
    let l = 0.02;
    for k in 0..n {
        let (ix, iy, iz) = (k % 8, (k / 8) % 8, k / 64);
        let p = [1.2e-3 + 2.3e-3 * ix as f64, 1.2e-3 + 2.3e-3 * iy as f64, 1.2e-3 + 2.3e-3 * iz as f64];
        // Thrown down onto the floor: the lower layers pack first, so the cut of equal work moves down.
        let v = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-3.0..-1.0)];
        b.sphere(SphereSpec { pos_m: p, vel_m_s: v, radius_m: 1e-3 * rng.random_range(0.8..1.0), material: id });
    }
    for (p, nrm) in [
        ([0.0; 3], [1.0, 0.0, 0.0]),
        ([l, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0; 3], [0.0, 1.0, 0.0]),
        ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
        ([0.0; 3], [0.0, 0.0, 1.0]),
    ] {
        b.wall(Wall::plane(p, nrm));
    }
    b.dt_s(2e-6).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).threads(threads).track_dissipation(true);
    b.no_spacer = !spacer;
    b.build(HertzMindlin::from_materials(&[m])).unwrap()
}

fn bits(s: &Scene<HertzMindlin>) -> Vec<u64> {
    let sp = s.spheres();
    let mut v: Vec<u64> = (0..sp.len())
        .flat_map(|i| [sp.pos[i], sp.vel[i], sp.omega[i], sp.force[i], sp.torque[i]])
        .flat_map(|x| x.map(f64::to_bits))
        .collect();
    v.extend(s.walls().iter().flat_map(|w| w.load.force_n.map(f64::to_bits)));
    let e = s.energy();
    v.extend([e.kinetic_j, e.elastic_j, e.friction_j, e.potential_gravity_j].map(f64::to_bits));
    v.extend(s.contact_counts().iter().map(|&c| c as u64));
    v
}

/// Checks where the spacer sits and that nothing refers to it.
fn check_spacer(s: &Scene<HertzMindlin>, n: usize) {
    assert!(s.spacer != usize::MAX && s.spacer.is_multiple_of(BLOCK), "spacer at {}", s.spacer);
    assert_eq!(s.group_split, s.spacer / BLOCK + 1, "group 1 starts past the spacer");
    assert_eq!(s.spheres.len(), n + BLOCK);
    let spacer = s.spacer_range();
    for k in 0..s.spheres.len() {
        assert_eq!(spacer.contains(&k), s.user_of[k] as usize >= n, "storage {k}");
    }
    let nl = &s.nl;
    for i in 0..s.spheres.len() {
        let row = &nl.partner[nl.start[i] as usize..nl.start[i + 1] as usize];
        if i == s.spacer {
            assert!(row.len() == SPACER_SLOTS && row.iter().all(|&j| j as usize == i));
        } else if spacer.contains(&i) {
            assert!(row.is_empty());
        } else {
            assert!(row.iter().all(|&j| !spacer.contains(&(j as usize))), "sphere {i} has a spacer partner");
        }
    }
    for k in spacer.clone() {
        assert_eq!(s.wall_cand_start[k], s.wall_cand_start[k + 1], "a wall candidate on spacer {k}");
        assert_eq!(s.spheres.vel[k], [0.0; 3]);
        assert_eq!(s.spheres.inv_mass[k], 0.0);
    }
    assert_eq!(s.spheres().len(), n);
    assert_eq!(s.contact_counts().len(), n);
    assert!(s.contact_forces().iter().all(|c| c.i < n && c.j < n));
    assert!(s.storage_order().len() == n + BLOCK);
    // Every array a step writes has its free tail.
    assert!(s.spheres.pos.capacity() - s.spheres.pos.len() >= TAIL_BYTES / 24);
    assert!(s.pair_f.capacity() - s.pair_f.len() >= TAIL_BYTES / 24);
    assert!(s.active.capacity() - s.active.len() >= TAIL_BYTES);
}

#[test]
fn small_scenes_have_no_spacer() {
    let s = bed(SPACER_MIN_SPHERES - 1, 1, true);
    assert_eq!(s.spacer, usize::MAX);
    assert_eq!(s.spheres.len(), SPACER_MIN_SPHERES - 1);
}

#[test]
fn the_spacer_changes_no_bit_on_one_and_two_threads() {
    let n = 700;
    let mut plain = bed(n, 1, false);
    let mut one = bed(n, 1, true);
    let mut two = bed(n, 2, true);
    check_spacer(&one, n);
    let mut moved = 0;
    let mut last = one.spacer;
    for k in 0..30 {
        plain.run(40);
        one.run(40);
        two.run(40);
        check_spacer(&one, n);
        check_spacer(&two, n);
        assert_eq!(one.spacer, two.spacer);
        moved += (one.spacer != last) as usize;
        last = one.spacer;
        assert_eq!(plain.group_split * BLOCK, one.spacer, "the same cut as without a spacer, step {}", 40 * (k + 1));
        assert!(bits(&plain) == bits(&one), "step {}: spacer changed the result", 40 * (k + 1));
        assert!(bits(&one) == bits(&two), "step {}: 1 and 2 threads differ", 40 * (k + 1));
    }
    assert!(plain.nl.builds > 3, "the run must cross rebuilds ({})", plain.nl.builds);
    assert!(plain.step_count() > SORT_INTERVAL_STEPS, "and a spatial sort");
    assert!(moved >= 2, "the cut must move during the run (moved {moved} times)");
}
