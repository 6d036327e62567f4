//! The per-step cost that does not depend on contacts: a sparse lattice of N spheres (default 1024) 10 mm apart,
//! radius 1 mm, no gravity, no walls, so no contact ever forms (a development measurement, not a benchmark;
//! docs/PERFORMANCE.md, "The per-step cost without contacts").
//!
//! `cargo run --release -p dem-core --example sparse_overhead -- THREADS [N]`
//!
//! Prints the best of 10 runs of 5000 steps, in microseconds per step, then the 10th and 50th percentiles of
//! 50,000 steps timed one at a time. What two threads do not divide is the stage hand-offs, the leader's serial
//! reductions and the kick-drift and gather's per-sphere work (figures in the section above).
use dem_core::{law::HertzMindlin, Material, SceneBuilder, SphereSpec};
use std::time::Instant;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let threads: usize = a[1].parse().unwrap();
    let n: usize = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(1024);
    let m = Material::settle_benchmark();
    let mut b = SceneBuilder::new();
    let id = b.material(m);
    for k in 0..n {
        let (ix, iy, iz) = (k % 16, (k / 16) % 16, k / 256);
        b.sphere(SphereSpec {
            pos_m: [0.01 * ix as f64, 0.01 * iy as f64, 0.01 * iz as f64],
            vel_m_s: [0.0; 3],
            radius_m: 1e-3,
            material: id,
        });
    }
    b.dt_s(1e-6).gravity_m_s2([0.0, 0.0, 0.0]).cundall_damping(0.0).threads(threads);
    let mut sc = b.build(HertzMindlin::from_materials(&[m])).unwrap();
    sc.run(2000);
    let mut best = f64::INFINITY;
    for _ in 0..10 {
        let t = Instant::now();
        sc.run(5000);
        best = best.min(t.elapsed().as_secs_f64() / 5000.0 * 1e6);
    }
    // Then every step timed on its own (the crew held around the loop, as `run` holds it): the 10th and 50th
    // percentiles of 50,000 steps, which a host that takes a vCPU away for a while moves less than the best run.
    let team = sc.crew();
    let mut per_step: Vec<f64> = team.hold(|| {
        (0..50_000)
            .map(|_| {
                let t = Instant::now();
                sc.step();
                t.elapsed().as_secs_f64() * 1e6
            })
            .collect()
    });
    per_step.sort_by(f64::total_cmp);
    let pct = |q: f64| per_step[((per_step.len() - 1) as f64 * q) as usize];
    println!(
        "us per step (best of 10 x 5000): {best:.2}; one step at a time: p10 {:.2}, p50 {:.2}",
        pct(0.1),
        pct(0.5)
    );
}
