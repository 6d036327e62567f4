//! Criterion bench: thresholds and zone of one binary blend (closed form; for the record).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use structure_zones::BinaryBlend;

fn thresholds(c: &mut Criterion) {
    let b = BinaryBlend::new(0.69, 0.42, 0.1435).unwrap().with_specific_gravities(2.556, 2.612).unwrap();
    c.bench_function("zones_thresholds_and_zone", |bn| {
        bn.iter(|| {
            let t = black_box(&b).thresholds().unwrap();
            black_box((t, b.zone(black_box(40.0)).unwrap()))
        })
    });
}

criterion_group!(benches, thresholds);
criterion_main!(benches);
