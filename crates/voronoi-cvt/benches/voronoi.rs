//! Criterion benches of voronoi-cvt: named scenes with fixed seeds.
//!
//! * `tessellate_10k_random_cube_1t`: 10 000 uniform random seeds in the unit cube, one thread.
//! * `cvt_power_newton_2000_cv08`: 2000 cells, normal volumes with CV 0.8, power-Newton method
//!   (exact volumes, two Lloyd steps).
//! * `cvt_random_moves_2000_cv08_to_10pct`: the dissertation's random moves to 10 % error.
//! * `fill_2000_cells_642_vertices`: one 642-vertex ellipsoid per cell, two orientations each.
//! * `fill_2000_cells_642_vertices_optimised_100`: the same with the placement optimised (LP centre
//!   and scale, Nelder-Mead rotation, 100 evaluations per cell).

use criterion::{criterion_group, criterion_main, Criterion};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use voronoi_cvt::cvt::{power_newton, random_moves, PowerNewtonParams, RandomMoveParams, TargetVolumes, Wasserstein};
use voronoi_cvt::fill::{fill_cells, FillParams};
use voronoi_cvt::{tessellate, Cell, CellSummary, Domain, TessellationParams};

fn ellipsoid_points(n: usize) -> Vec<[f64; 3]> {
    // Fibonacci points on the unit sphere, stretched to 1 : 0.7 : 0.5.
    let g = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let t = g * i as f64;
            [r * t.cos(), 0.7 * r * t.sin(), 0.5 * z]
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let d = Domain::unit_cube();
    let serial = TessellationParams { parallel: false, ..TessellationParams::default() };
    let seeds = d.random_seeds(10_000, &mut Pcg64::seed_from_u64(42));
    let mut g = c.benchmark_group("voronoi");
    g.sample_size(10);
    g.bench_function("tessellate_10k_random_cube_1t", |b| {
        b.iter(|| tessellate::<CellSummary>(&d, &seeds, &serial).unwrap())
    });
    let seeds = d.random_seeds(2000, &mut Pcg64::seed_from_u64(1));
    let target = TargetVolumes::normal(2000, 0.8, 0.1, 1.0).unwrap();
    let tp = TessellationParams::default();
    g.bench_function("cvt_power_newton_2000_cv08", |b| {
        b.iter(|| power_newton(&d, &seeds, &target, &Wasserstein, &PowerNewtonParams::default(), &tp).unwrap())
    });
    let p = RandomMoveParams { target_error: 0.1, max_iterations: 100_000, seed: 3, record_every: 1000 };
    g.bench_function("cvt_random_moves_2000_cv08_to_10pct", |b| {
        b.iter(|| random_moves(&d, &seeds, &target, &Wasserstein, &p, &tp).unwrap())
    });
    let cells: Vec<Cell> = tessellate(&d, &seeds, &tp).unwrap();
    let pts = ellipsoid_points(642);
    let unit = 4.0 / 3.0 * std::f64::consts::PI * 0.35;
    let fp = FillParams { target_solid_fraction: 0.5, seed: 1, orientation_trials: 2, optimise_evaluations: 0 };
    g.bench_function("fill_2000_cells_642_vertices", |b| b.iter(|| fill_cells(&cells, &pts, unit, &fp).unwrap()));
    let fo = FillParams { optimise_evaluations: 100, orientation_trials: 1, ..fp };
    g.bench_function("fill_2000_cells_642_vertices_optimised_100", |b| {
        b.iter(|| fill_cells(&cells, &pts, unit, &fo).unwrap())
    });
    g.finish();
}

criterion_group!(voronoi, benches);
criterion_main!(voronoi);
