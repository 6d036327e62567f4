//! Criterion benches: the discrete linear-mixture model on one sieve mixture, and the 25 Vavrik
//! mixtures of Table 2.3 through the continuous model (predictive CPS of each).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use packing_analytic::{
    linear_mixture_model, sieve_classes, ContinuousModel, ContinuousOptions, InitialPacking, LinearMixtureOptions,
    Mixture, Rrsb,
};

/// Table 2.3 inputs (D_m, n, CPD, FPD) of the 25 Vavrik mixtures: bench inputs only.
const VAVRIK: [(f64, f64, f64, f64); 25] = [
    (3.9900, 0.9031, 0.475, 0.703),
    (4.2285, 0.9306, 0.517, 0.703),
    (4.4641, 0.9926, 0.528, 0.703),
    (4.6625, 1.0392, 0.554, 0.703),
    (4.9124, 1.1258, 0.581, 0.703),
    (4.1262, 0.8577, 0.469, 0.703),
    (4.3629, 0.8848, 0.495, 0.703),
    (4.6566, 0.9279, 0.520, 0.703),
    (4.8984, 0.9812, 0.547, 0.703),
    (5.1158, 1.0460, 0.573, 0.703),
    (3.1793, 0.9593, 0.470, 0.703),
    (3.9114, 0.9955, 0.500, 0.703),
    (4.1520, 1.0530, 0.526, 0.703),
    (4.3138, 1.0980, 0.550, 0.703),
    (4.4639, 1.1579, 0.580, 0.703),
    (4.1793, 0.9701, 0.480, 0.680),
    (4.4242, 1.0227, 0.500, 0.680),
    (4.6240, 1.0743, 0.528, 0.680),
    (4.8200, 1.1287, 0.554, 0.680),
    (4.9991, 1.1795, 0.580, 0.680),
    (3.8723, 0.8296, 0.480, 0.708),
    (4.1092, 0.8751, 0.500, 0.708),
    (4.3267, 0.9220, 0.528, 0.708),
    (4.5856, 0.9779, 0.550, 0.708),
    (4.8412, 1.0581, 0.580, 0.708),
];

fn discrete(c: &mut Criterion) {
    // A Bailey blend's nine sieves plus a pan class.
    let sieves = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];
    let passing = [100.0, 97.0, 52.0, 37.0, 27.0, 18.0, 9.0, 5.5, 4.6];
    let classes = sieve_classes(&sieves, &passing, Some(0.0375), |d| if d >= 2.36 { 0.528 } else { 0.703 }).unwrap();
    let mix = Mixture::normalised(&classes).unwrap();
    let opts = LinearMixtureOptions::default();
    c.bench_function("discrete_lmpm_one_sieve_mixture", |b| {
        b.iter(|| linear_mixture_model(black_box(&mix), black_box(&opts)).unwrap())
    });
}

fn continuous(c: &mut Criterion) {
    let mut g = c.benchmark_group("continuous");
    g.sample_size(10);
    g.bench_function("vavrik_25_mixtures_predictive_cps", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for &(dm, n, cpd, fpd) in &VAVRIK {
                let m = ContinuousModel::new(
                    Rrsb { size_mm: dm, n },
                    InitialPacking::CoarseFine { split_mm: 2.36, coarse: cpd, fine: fpd },
                    ContinuousOptions::default(),
                )
                .unwrap();
                s += m.predictive().unwrap().porosity;
            }
            black_box(s)
        })
    });
    g.finish();
}

criterion_group!(benches, discrete, continuous);
criterion_main!(benches);
