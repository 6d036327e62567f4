//! RRSB fit and Bailey blend timings (the Table 2.3 Block1-LUW blend, nine sieves), and the
//! fit's error against a noise-free synthetic curve, so that error and time are reported together.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use gradation::bailey::{self, BaileyDesign, FillerAddition, Stockpile};
use gradation::rrsb::{fit, fit_points, rrsb_passing, FitBasis, RrsbOptions};
use gradation::Gradation;

const S: [f64; 9] = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];

fn bench(c: &mut Criterion) {
    let ca = Gradation::new(S.to_vec(), vec![100.0, 97.0, 30.0, 16.0, 2.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
    let fa = Gradation::new(S.to_vec(), vec![100.0, 100.0, 97.0, 82.5, 65.0, 45.0, 16.0, 1.9, 0.2]).unwrap();
    let mf = Gradation::new(S.to_vec(), vec![100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 99.0, 88.0]).unwrap();
    let design = BaileyDesign {
        filler: Some(FillerAddition { name: "MF", gradation: &mf, mass_pct: 5.0 }),
        ..BaileyDesign::new(
            100.0,
            vec![Stockpile {
                name: "CA",
                gradation: &ca,
                share_pct: 100.0,
                unit_weight_kg_m3: 1420.8,
                bulk_specific_gravity: 2.692,
            }],
            vec![Stockpile {
                name: "FA",
                gradation: &fa,
                share_pct: 100.0,
                unit_weight_kg_m3: 1806.9,
                bulk_specific_gravity: 2.572,
            }],
            2.36,
        )
    };
    let b = bailey::design_blend(&design).unwrap();
    c.bench_function("bailey_design_block1_luw", |x| x.iter(|| bailey::design_blend(black_box(&design)).unwrap()));
    c.bench_function("rrsb_fit_block1_luw_9_sieves", |x| {
        x.iter(|| fit(black_box(&b.gradation), &RrsbOptions::default()).unwrap())
    });
    let pts: Vec<(f64, f64)> = S.iter().map(|&s| (s, rrsb_passing(s, 4.2, 0.93))).collect();
    let f = fit_points(&pts, FitBasis::PercentPassing).unwrap();
    eprintln!(
        "synthetic RRSB (d_r 4.2, n 0.93): relative error d_r {:.1e}, n {:.1e}, {} iterations",
        (f.d_r_mm - 4.2).abs() / 4.2,
        (f.n - 0.93).abs() / 0.93,
        f.iterations
    );
    c.bench_function("rrsb_fit_synthetic_9_sieves", |x| {
        x.iter(|| fit_points(black_box(&pts), FitBasis::PercentPassing).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
