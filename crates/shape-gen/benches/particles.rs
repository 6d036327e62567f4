//! Criterion benches of shape-gen: one particle with all descriptors on the fast path (degree 24,
//! the default, and 40), a 2000-particle population (batched draws, rayon), the Karhunen-Loeve
//! basis, and an ODEC clump.

use criterion::{criterion_group, criterion_main, Criterion};
use shape_gen::clump::{odec, OdecParams};
use shape_gen::field::KlField;
use shape_gen::mesh::geodesic_sphere;
use shape_gen::{Generator, Spectrum};
use std::hint::black_box;
use std::time::Duration;

fn dissertation_spectrum() -> Spectrum {
    Spectrum::new(0.1, 0.05, 0.02)
}

fn one_particle(c: &mut Criterion) {
    let g = Generator::spherical_harmonic(&dissertation_spectrum(), 4).unwrap();
    let mut i = 0u64;
    c.bench_function("particle_2562_fast_path_with_descriptors", |b| {
        b.iter(|| {
            i += 1;
            let (p, _) = g.generate(7, i).unwrap();
            black_box(p.descriptors().unwrap())
        })
    });
    c.bench_function("particle_2562_fast_path_generate_only", |b| {
        b.iter(|| {
            i += 1;
            black_box(g.generate(7, i).unwrap())
        })
    });
    let (p, _) = g.generate(7, 0).unwrap();
    c.bench_function("descriptors_2562_only", |b| b.iter(|| black_box(p.descriptors().unwrap())));
    // the degree knob: L = 40 resolves what the 2562-vertex mesh can carry (notes-shape)
    let g40 = Generator::spherical_harmonic(&Spectrum { max_degree: 40, ..dissertation_spectrum() }, 4).unwrap();
    c.bench_function("particle_2562_fast_path_with_descriptors_degree40", |b| {
        b.iter(|| {
            i += 1;
            let (p, _) = g40.generate(7, i).unwrap();
            black_box(p.descriptors().unwrap())
        })
    });
}

fn population(c: &mut Criterion) {
    let g = Generator::spherical_harmonic(&dissertation_spectrum(), 4).unwrap();
    let mut group = c.benchmark_group("population");
    group.sample_size(10).measurement_time(Duration::from_secs(30));
    group.bench_function("population_2000_with_descriptors", |b| {
        b.iter(|| black_box(g.population_with_descriptors(11, 2000).unwrap().len()))
    });
    group.finish();
}

fn kl_basis(c: &mut Criterion) {
    let mut group = c.benchmark_group("karhunen_loeve");
    group.sample_size(10);
    let m3 = geodesic_sphere(3);
    let s = Spectrum { max_degree: 16, ..dissertation_spectrum() };
    group.bench_function("kl_basis_642_vertices_degree_16", |b| {
        b.iter(|| black_box(KlField::new(&m3, &s).unwrap().rank()))
    });
    group.finish();
}

fn clumps(c: &mut Criterion) {
    let g = Generator::spherical_harmonic(&dissertation_spectrum(), 4).unwrap();
    let (p, _) = g.generate(7, 0).unwrap();
    let params = OdecParams { max_spheres: 50, pmax: 0.0, ..OdecParams::default() };
    let mut group = c.benchmark_group("clump");
    group.sample_size(10);
    group.bench_function("odec_2562_50_spheres", |b| {
        b.iter(|| black_box(odec(&p.mesh, &params).unwrap().spheres.len()))
    });
    group.finish();
}

criterion_group!(benches, one_particle, population, kl_basis, clumps);
criterion_main!(benches);
