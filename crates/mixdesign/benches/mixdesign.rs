//! Criterion benches of `mixdesign`: the gyratory compaction-curve analysis (with the knob that
//! trades accuracy for work: the logging interval and the area rule of the CEI) and the design
//! loop of Figure 4.3. `cargo bench -p mixdesign`; figures in docs/PERFORMANCE.md `## mixdesign`.
//!
//! The scene is a synthetic log %Gmm(N) = 82 + 5.5 log10 N to N = 200 (92 %Gmm at N = 65.79),
//! whose CEI from N_ini = 8 has the closed form a (N2 - N1) + b/ln10 [N ln N - N] (N1 = 8,
//! N2 = 10^(10/5.5)); the bench prints each setting's CEI error against it once, so the error
//! stands next to the time.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use mixdesign::compaction::{AreaRule, CompactionCurve, CompactionParams, SpecimenProperties};
use mixdesign::design_loop::{self, DesignState, DesignTargets, TrialMeasurement, TrialSpecimen};
use std::time::Duration;

const A: f64 = 82.0;
const B: f64 = 5.5;

fn pct_gmm(n: f64) -> f64 {
    A + B * n.log10()
}

/// Exact CEI (baseline 0) from 8 to the 92 %Gmm crossing.
fn exact_cei() -> f64 {
    let (n1, n2) = (8.0f64, 10f64.powf((92.0 - A) / B));
    let prim = |n: f64| A * n + B / std::f64::consts::LN_10 * (n * n.ln() - n);
    prim(n2) - prim(n1)
}

/// The log every `step` gyrations (plus 1 and N_ini = 8), as heights of a 150 mm specimen whose
/// final Gmb is measured (the height ratio carries %Gmm exactly).
fn log(step: u32) -> (Vec<u32>, Vec<f64>, SpecimenProperties) {
    let mut g: Vec<u32> = (1..=200).filter(|&n| n == 1 || n == 8 || n % step == 0).collect();
    g.dedup();
    let gmm = 2.535;
    let h_last = 115.0;
    // %Gmm(N) = 100 Gmb_final h_last / (h_N Gmm)  =>  h_N = 100 Gmb_final h_last / (%Gmm(N) Gmm).
    let final_gmb = pct_gmm(200.0) / 100.0 * gmm;
    let h: Vec<f64> = g.iter().map(|&n| 100.0 * final_gmb * h_last / (pct_gmm(n as f64) * gmm)).collect();
    let spec = SpecimenProperties { specimen_mass_g: None, mould_diameter_mm: 150.0, gmm, final_gmb: Some(final_gmb) };
    (g, h, spec)
}

fn bench_compaction(c: &mut Criterion) {
    let mut group = c.benchmark_group("compaction_analyse_200_gyrations");
    group.sample_size(30).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    let exact = exact_cei();
    for step in [1u32, 5, 10] {
        for (rule, name) in [(AreaRule::Trapezoid, "trapezoid"), (AreaRule::LogLinear, "log_linear")] {
            let (g, h, spec) = log(step);
            let params = CompactionParams { area_rule: rule, ..CompactionParams::default() };
            let curve = CompactionCurve::from_heights(g.clone(), h.clone(), &spec).expect("valid log");
            let cei = curve.analyse(&params).expect("analysis").cei.expect("reaches 92 %Gmm");
            eprintln!(
                "mixdesign bench: log every {step:>2} gyrations, {name:<10}: CEI {cei:.6} vs exact {exact:.6}, \
                 relative error {:.2e}",
                (cei - exact).abs() / exact
            );
            group.bench_with_input(BenchmarkId::new(format!("every_{step}_{name}"), g.len()), &(), |bch, _| {
                bch.iter(|| {
                    let curve = CompactionCurve::from_heights(g.clone(), h.clone(), &spec).unwrap();
                    black_box(curve.analyse(&params).unwrap())
                })
            });
        }
    }
    group.finish();
}

fn bench_design_loop(c: &mut Criterion) {
    let mut group = c.benchmark_group("design_loop");
    group.sample_size(30).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
    let t = DesignTargets::default();
    // Table 4.3, CP-15 (the trial of the Table 4.4 test).
    let cp15 = TrialSpecimen {
        total_volume_cm3: Some(2204.54),
        mass_g: None,
        gmb: 2.091,
        gmm: 2.543,
        pb_pct: 4.5,
        gsb: 2.6,
        gb: 1.030,
        vma_pct: Some(22.8),
        pba_pct: Some(1.68),
    };
    group.bench_function("first_estimate_eqs_4_3_to_4_9", |b| {
        b.iter(|| black_box(design_loop::first_estimate(black_box(&cp15), &t).unwrap()))
    });
    // The model lab of the crate's test: converges in a few trials.
    let lab = |s: &DesignState| {
        let vma = 19.0 - 0.8 * s.percent_filler * 2.0 / 2.8;
        Ok(TrialMeasurement { vma_pct: vma, va_pct: vma - 2.3 * (s.percent_binder - 1.0) })
    };
    let start = DesignState { percent_filler: 4.0, percent_binder: 5.5 };
    let r = design_loop::run(start.clone(), &t, 2.0, 0.2, 10, lab).unwrap();
    eprintln!("mixdesign bench: design loop on the model lab: {} trials, converged {}", r.trials.len(), r.converged);
    group.bench_function("run_model_lab_to_0_2_pct", |b| {
        b.iter(|| black_box(design_loop::run(start.clone(), &t, 2.0, 0.2, 10, lab).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench_compaction, bench_design_loop);
criterion_main!(benches);
