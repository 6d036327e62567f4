//! The constrained tessellation and the cell filling.

use approx::assert_relative_eq;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use voronoi_cvt::cvt::{
    coefficient_of_variation, power_newton, random_moves, DistributionError, KolmogorovSmirnov, PowerNewtonParams,
    RandomMoveParams, TargetVolumes, Wasserstein,
};
use voronoi_cvt::fill::{
    best_centre, containment_violation, fill_cells, max_scale, mesh_volume, random_rotation, FillParams,
};
use voronoi_cvt::{tessellate, tessellate_power, Cell, CellSummary, Domain, TessellationParams, VoronoiError};

fn tp() -> TessellationParams {
    TessellationParams::default()
}

#[test]
fn normal_targets_sum_to_the_domain_and_report_their_cv() {
    let t = TargetVolumes::normal(2000, 0.8, 0.1, 2.0).unwrap();
    assert_relative_eq!(t.as_slice().iter().sum::<f64>(), 2.0, max_relative = 1e-13);
    assert!(t.as_slice().windows(2).all(|w| w[0] <= w[1]));
    // Censoring 10.6 % of the normal at 0.1 of the mean lowers the CV from 0.8.
    assert!(t.cv() > 0.6 && t.cv() < 0.8, "cv {}", t.cv());
    let small = TargetVolumes::normal(1000, 0.2, 0.1, 1.0).unwrap();
    // No censoring at cv = 0.2 (z > -4.5 is never reached below -3.3): the CV is the normal's,
    // short of 0.2 only by the quantile grid (the mid-point quantiles miss the far tails).
    assert_relative_eq!(small.cv(), 0.2, max_relative = 2e-2);
    assert!(TargetVolumes::normal(10, 0.0, 0.1, 1.0).unwrap().cv() < 1e-15);
    assert!(matches!(TargetVolumes::normal(10, f64::NAN, 0.1, 1.0), Err(VoronoiError::InvalidParameter { .. })));
    assert!(matches!(TargetVolumes::normal(10, 0.5, 0.0, 1.0), Err(VoronoiError::InvalidParameter { .. })));
    assert!(matches!(
        TargetVolumes::from_volumes(&[1.0, -2.0], 1.0),
        Err(VoronoiError::InvalidTarget { index: 1, .. })
    ));
    assert!(matches!(TargetVolumes::from_volumes(&[], 1.0), Err(VoronoiError::NoSeeds)));
}

#[test]
fn distribution_errors_vanish_only_on_the_target() {
    let t = TargetVolumes::from_volumes(&[1.0, 2.0, 3.0, 4.0], 10.0).unwrap();
    assert_eq!(Wasserstein.error(t.as_slice(), &t), 0.0);
    assert_eq!(KolmogorovSmirnov.error(t.as_slice(), &t), 0.0);
    let v = [1.5, 1.5, 3.0, 4.0];
    assert_relative_eq!(Wasserstein.error(&v, &t), 1.0 / 10.0, max_relative = 1e-15);
    assert_relative_eq!(KolmogorovSmirnov.error(&v, &t), 0.25, max_relative = 1e-15);
}

#[test]
fn random_moves_lower_the_error_monotonically_and_match_a_full_rebuild() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(21);
    let seeds = d.random_seeds(200, &mut rng);
    let t = TargetVolumes::normal(200, 0.8, 0.1, 1.0).unwrap();
    let p = RandomMoveParams { target_error: 0.12, max_iterations: 3000, seed: 5, record_every: 50 };
    let r = random_moves(&d, &seeds, &t, &Wasserstein, &p, &tp()).unwrap();
    assert!(r.history.windows(2).all(|w| w[1].error <= w[0].error), "history must not rise");
    assert!(r.error < r.history[0].error);
    assert!(r.converged, "error {} after {} trials", r.error, r.iterations);
    // The incremental (moved cell and its old and new neighbours) rebuild equals a full one.
    let full: Vec<CellSummary> = tessellate(&d, &r.seeds, &tp()).unwrap();
    for (a, b) in r.cells.iter().zip(&full) {
        assert_relative_eq!(a.volume, b.volume, max_relative = 1e-12);
        assert_eq!(a.neighbours(), b.neighbours());
    }
    // Same seed, same result.
    let again = random_moves(&d, &seeds, &t, &Wasserstein, &p, &tp()).unwrap();
    assert_eq!(again.seeds, r.seeds);
}

#[test]
fn power_newton_gives_every_cell_its_target_volume() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(22);
    let seeds = d.random_seeds(300, &mut rng);
    let t = TargetVolumes::normal(300, 0.8, 0.1, 1.0).unwrap();
    let r = power_newton(&d, &seeds, &t, &Wasserstein, &PowerNewtonParams::default(), &tp()).unwrap();
    assert!(r.converged);
    // Each cell within 1e-6 of its target; sorted, the distribution error is below that.
    assert!(r.error < 1e-6, "error {}", r.error);
    let v: Vec<f64> = r.cells.iter().map(|c| c.volume).collect();
    assert_relative_eq!(coefficient_of_variation(&v), t.cv(), max_relative = 1e-5);
    // The cells are those of the power diagram of the returned seeds and weights.
    let check: Vec<CellSummary> = tessellate_power(&d, &r.seeds, &r.weights, &tp()).unwrap();
    for (a, b) in r.cells.iter().zip(&check) {
        assert_relative_eq!(a.volume, b.volume, max_relative = 1e-12);
    }
    // A slice of given volumes (as a gradation above the PCS would give) works the same way.
    let given: Vec<f64> = (0..300).map(|i| 1.0 + (i % 7) as f64).collect();
    let t2 = TargetVolumes::from_volumes(&given, 1.0).unwrap();
    let p = PowerNewtonParams { lloyd_steps: 0, ..PowerNewtonParams::default() };
    let r2 = power_newton(&d, &seeds, &t2, &KolmogorovSmirnov, &p, &tp()).unwrap();
    assert!(r2.converged);
    let r3 = random_moves(&d, &seeds[..10], &t2, &Wasserstein, &RandomMoveParams::default(), &tp());
    assert!(matches!(r3, Err(VoronoiError::LengthMismatch { .. })));
    // A target error that no error can reach or fall below is refused, not run for zero moves.
    let t10 = TargetVolumes::from_volumes(&given[..10], 1.0).unwrap();
    for bad in [f64::NAN, f64::INFINITY, -1.0] {
        let p = RandomMoveParams { target_error: bad, ..RandomMoveParams::default() };
        let r = random_moves(&d, &seeds[..10], &t10, &Wasserstein, &p, &tp());
        assert!(matches!(r, Err(VoronoiError::InvalidParameter { name: "target_error", .. })), "{bad}: {r:?}");
    }
}

/// A UV sphere of radius 1 (vertices on the sphere, triangles counter-clockwise from outside),
/// stretched to the semi-axes `(a, b, c)`.
fn ellipsoid(a: f64, b: f64, c: f64) -> (Vec<[f64; 3]>, Vec<[usize; 3]>) {
    let (nu, nv) = (24, 12);
    let mut v = vec![[0.0, 0.0, c]];
    for j in 1..nv {
        let th = std::f64::consts::PI * j as f64 / nv as f64;
        for i in 0..nu {
            let ph = std::f64::consts::TAU * i as f64 / nu as f64;
            v.push([a * th.sin() * ph.cos(), b * th.sin() * ph.sin(), c * th.cos()]);
        }
    }
    v.push([0.0, 0.0, -c]);
    let ring = |j: usize, i: usize| 1 + (j - 1) * nu + (i % nu);
    let mut t = Vec::new();
    for i in 0..nu {
        t.push([0, ring(1, i), ring(1, i + 1)]);
        t.push([v.len() - 1, ring(nv - 1, i + 1), ring(nv - 1, i)]);
    }
    for j in 1..nv - 1 {
        for i in 0..nu {
            t.push([ring(j, i), ring(j + 1, i), ring(j + 1, i + 1)]);
            t.push([ring(j, i), ring(j + 1, i + 1), ring(j, i + 1)]);
        }
    }
    (v, t)
}

#[test]
fn largest_scale_of_an_octahedron_in_a_cube_is_the_half_side() {
    let d = Domain::unit_cube();
    let cells: Vec<Cell> = tessellate(&d, &[[0.5; 3]], &tp()).unwrap();
    let octa =
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert_relative_eq!(max_scale(&cells[0], [0.5; 3], &id, &octa), 0.5, max_relative = 1e-15);
    // Off-centre at x = 0.3 the nearest wall is 0.3 away.
    assert_relative_eq!(max_scale(&cells[0], [0.3, 0.5, 0.5], &id, &octa), 0.3, max_relative = 1e-14);
}

#[test]
fn best_centre_of_an_octahedron_in_an_off_centre_box_cell() {
    // Two seeds split the cube at x = 0.3, their bisector.
    let d = Domain::unit_cube();
    let cells: Vec<Cell> = tessellate(&d, &[[0.15, 0.5, 0.5], [0.45, 0.5, 0.5]], &tp()).unwrap();
    let octa =
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    // the cell is [0, 0.3] x [0, 1]^2: the octahedron fits at scale 0.15, centred at x = 0.15
    let (c, s) = best_centre(&cells[0], &id, &octa).unwrap();
    assert_relative_eq!(s, 0.15, max_relative = 1e-12);
    assert_relative_eq!(c[0], 0.15, max_relative = 1e-12);
    // in the cell [0.3, 1] x [0, 1]^2 the width 0.7 limits it: scale 0.35 at x = 0.65
    let (c, s) = best_centre(&cells[1], &id, &octa).unwrap();
    assert_relative_eq!(s, 0.35, max_relative = 1e-12);
    assert_relative_eq!(c[0], 0.65, max_relative = 1e-12);
}

#[test]
fn optimised_placement_fills_more_and_stays_inside() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(31);
    let seeds = d.random_seeds(40, &mut rng);
    let cells: Vec<Cell> = tessellate(&d, &seeds, &tp()).unwrap();
    let (v, t) = ellipsoid(1.0, 0.7, 0.5);
    let unit = mesh_volume(&v, &t).unwrap();
    let plain = FillParams { target_solid_fraction: 1.0, seed: 3, orientation_trials: 1, optimise_evaluations: 0 };
    let opt = FillParams { optimise_evaluations: 120, ..plain };
    let a = fill_cells(&cells, &v, unit, &plain).unwrap();
    let b = fill_cells(&cells, &v, unit, &opt).unwrap();
    for ((pa, pb), c) in a.placements.iter().zip(&b.placements).zip(&cells) {
        assert!(containment_violation(c, pb, &v) <= 1e-12, "cell {}", c.seed);
        // the optimum starts from the same orientation at the LP centre, so it is never smaller
        assert!(pb.max_scale >= pa.max_scale * (1.0 - 1e-12));
    }
    assert!(b.solid_fraction > 1.5 * a.solid_fraction, "{} vs {}", b.solid_fraction, a.solid_fraction);
}

#[test]
fn flat_cells_get_small_finite_particles() {
    // a 2 x 1 x 0.01 slab: every cell is flat, so the particle is capped by the thickness
    let slab = Domain::cuboid([0.0; 3], [2.0, 1.0, 0.01]).unwrap();
    let seeds = slab.random_seeds(30, &mut Pcg64::seed_from_u64(5));
    let cells: Vec<Cell> = tessellate(&slab, &seeds, &tp()).unwrap();
    let (v, t) = ellipsoid(1.0, 0.7, 0.5);
    let unit = mesh_volume(&v, &t).unwrap();
    for evals in [0, 60] {
        let p = FillParams { target_solid_fraction: 0.5, seed: 1, orientation_trials: 1, optimise_evaluations: evals };
        let r = fill_cells(&cells, &v, unit, &p).unwrap();
        assert_eq!(r.placements.len(), 30);
        for (pl, c) in r.placements.iter().zip(&cells) {
            // the particle's thinnest width is about 1 (twice the semi-axis 0.5; the polyhedron's
            // vertex width is a little less in some directions), so the thickness 0.01 caps the scale
            assert!(pl.scale.is_finite() && pl.scale > 0.0 && pl.scale < 0.0105, "scale {}", pl.scale);
            assert!(pl.center.iter().all(|x| x.is_finite()));
            assert!(containment_violation(c, pl, &v) <= 1e-12);
        }
        assert!(r.solid_fraction > 0.0 && r.solid_fraction < 0.5);
    }
}

#[test]
fn filled_particles_lie_inside_their_cells() {
    let d = Domain::unit_cube();
    let mut rng = Pcg64::seed_from_u64(23);
    let seeds = d.random_seeds(150, &mut rng);
    let cells: Vec<Cell> = tessellate(&d, &seeds, &tp()).unwrap();
    let (v, t) = ellipsoid(1.0, 0.7, 0.5);
    let unit = mesh_volume(&v, &t).unwrap();
    assert_relative_eq!(unit, 4.0 / 3.0 * std::f64::consts::PI * 0.35, max_relative = 3e-2);
    for phi in [0.01, 0.3, 1.0] {
        let r = fill_cells(
            &cells,
            &v,
            unit,
            &FillParams { target_solid_fraction: phi, seed: 9, orientation_trials: 2, optimise_evaluations: 0 },
        )
        .unwrap();
        assert_eq!(r.placements.len(), 150);
        for (p, c) in r.placements.iter().zip(&cells) {
            let worst = containment_violation(c, p, &v);
            assert!(worst <= 1e-12, "phi {phi}: cell {} vertex outside by {worst}", c.seed);
            assert!(p.scale <= p.max_scale && p.scale <= p.target_scale);
            assert!(p.solid_fraction <= phi * (1.0 + 1e-12));
            if p.max_scale >= p.target_scale {
                assert_relative_eq!(p.solid_fraction, phi, max_relative = 1e-12);
            }
        }
        // A small target fits every cell exactly; a full one never does.
        if phi == 0.01 {
            assert_eq!(r.capped, 0);
            assert_relative_eq!(r.solid_fraction, 0.01, max_relative = 1e-12);
        }
        if phi == 1.0 {
            assert_eq!(r.capped, 150);
            assert!(r.solid_fraction < 1.0);
        }
    }
    // Refusals.
    assert!(matches!(
        fill_cells(&cells, &[[f64::NAN, 0.0, 0.0]], 1.0, &FillParams::default()),
        Err(VoronoiError::InvalidParticle { index: 0, .. })
    ));
    assert!(matches!(fill_cells(&cells, &v, 0.0, &FillParams::default()), Err(VoronoiError::InvalidParameter { .. })));
    let bad = FillParams { target_solid_fraction: 1.5, ..FillParams::default() };
    assert!(matches!(fill_cells(&cells, &v, unit, &bad), Err(VoronoiError::InvalidParameter { .. })));
}

#[test]
fn random_rotations_are_proper_rotations() {
    let mut rng = Pcg64::seed_from_u64(24);
    for _ in 0..100 {
        let r = random_rotation(&mut rng);
        for i in 0..3 {
            for j in 0..3 {
                let dot: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
                assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        assert!((det - 1.0).abs() < 1e-14);
    }
}
