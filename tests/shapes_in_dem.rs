//! A shape-gen particle in a dem-core scene, as `aggpack pack` and the shape study hand them over: the
//! ODEC clump of a generated particle becomes a `ClumpSpec`.
//!
//! - The clump's union volume, centre and principal moments, computed twice by independent quadratures
//!   (shape-gen's voxel midpoint rule, dem-core's grid scaled to the smallest member radius), agree within
//!   the sum of their stated errors, and shape-gen's converges onto dem-core's as its grid is refined.
//! - Dropped onto a floor, the clump comes to rest and the floor carries its weight.

use approx::assert_relative_eq;
use dem_core::clump::mass_properties;
use dem_core::law::HertzMindlin;
use dem_core::{ClumpQuadrature, ClumpSpec, Material, SceneBuilder, Wall};
use shape_gen::clump::union_mass_properties;
use shape_gen::{odec, ClumpSphere, Generator, OdecParams, Spectrum};

/// Equivalent radius of the particle in the scene (m): the generated mesh has mean radius 1.
const SCALE_M: f64 = 2e-3;

fn clump_of_a_generated_particle(seed: u64) -> Vec<ClumpSphere> {
    // Elongated, somewhat angular (D2 = 0.15, D3 = 0.05, D8 = 0.01), on the 642-vertex mesh.
    let spectrum = Spectrum { max_degree: 8, ..Spectrum::new(0.15, 0.05, 0.01) };
    let generator = Generator::spherical_harmonic(&spectrum, 3).unwrap();
    let (particle, _) = generator.generate(seed, 0).unwrap();
    let clump = odec(&particle.mesh, &OdecParams { max_spheres: 40, ..OdecParams::default() }).unwrap();
    assert!(clump.spheres.len() >= 5, "a non-spherical particle needs several spheres: {}", clump.spheres.len());
    clump.spheres
}

fn members_m(spheres: &[ClumpSphere]) -> Vec<([f64; 3], f64)> {
    spheres.iter().map(|s| (s.centre.map(|c| c * SCALE_M), s.radius * SCALE_M)).collect()
}

#[test]
fn both_crates_integrate_the_same_union_of_spheres() {
    let rho = 2650.0;
    for seed in [3, 11] {
        let spheres = clump_of_a_generated_particle(seed);
        let dem = mass_properties(0, &members_m(&spheres), rho, ClumpQuadrature::default()).unwrap();
        // shape-gen works in mesh units at unit density: scale volume by L^3, moments by rho L^5.
        let l = SCALE_M;
        let mut last_err = f64::INFINITY;
        for cells in [48, 96, 192] {
            let (v, c, moments, _h) = union_mass_properties(&spheres, cells).unwrap();
            let err = (v * l.powi(3) / dem.volume_m3 - 1.0).abs();
            // The midpoint rule's error is O(h) at worst (shape-gen's docs): it falls with the grid until it
            // reaches the reference's own error (dem-core's grid: below 1e-4 here; 1.2e-5 to 1.3e-3 measured).
            assert!(err < last_err || err < 1e-4, "seed {seed}, {cells} cells: volume error {err:.2e} did not fall");
            last_err = err;
            if cells == 192 {
                // Stated errors: shape-gen ~1e-3 relative at 128 cells on a sphere (less at 192), dem-core 3e-4
                // (volume). Measured at 192 cells: 2e-5 and 4e-5 (volume), under 2e-4 (moments).
                assert!(err < 1e-3, "seed {seed}: volumes differ by {err:.2e}");
                for a in 0..3 {
                    assert_relative_eq!(c[a] * l, dem.centre_m[a], epsilon = 2e-3 * l);
                    assert_relative_eq!(moments[a] * rho * l.powi(5), dem.principal_kg_m2[a], max_relative = 1e-3);
                }
            }
        }
    }
}

#[test]
fn a_generated_clump_comes_to_rest_on_a_floor_and_the_floor_carries_its_weight() {
    let spheres = clump_of_a_generated_particle(3);
    let mut members = members_m(&spheres);
    // Lowest point 0.2 mm above the floor.
    let z0 = members.iter().map(|(c, r)| c[2] - r).fold(f64::INFINITY, f64::min);
    for m in &mut members {
        m.0[2] += 0.2e-3 - z0;
    }
    let mat = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    let id = b.material(mat);
    b.clump(ClumpSpec { members, vel_m_s: [0.0; 3], material: id });
    let floor = b.wall(Wall::plane([0.0; 3], [0.0, 0.0, 1.0]));
    let g = 9.81;
    // Non-viscous damping so that the clump settles in a short test (the scene sets it; it is off by default).
    b.dt_s(2e-6).gravity_m_s2([0.0, 0.0, -g]).cundall_damping(0.3);
    let mut sc = b.build(HertzMindlin::from_materials(&[mat])).unwrap();
    let weight = sc.clumps().unwrap().mass_kg[0] * g;
    // It lands, tips over onto a stable face (about 0.15 s) and stops.
    let report = sc.run(125_000); // 0.25 s
    assert!(report.stop.is_none(), "{:?}", report.stop);
    let v = sc.clumps().unwrap().vel[0];
    assert!(v.iter().all(|x| x.abs() < 1e-6), "still moving: {v:?} m/s");
    let load = sc.wall_load(floor).unwrap();
    assert!(load.contacts >= 1);
    assert_relative_eq!(-load.force_n[2], weight, max_relative = 1e-3);
}
