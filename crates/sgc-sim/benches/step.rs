//! The compactor's step against a plain `dem-core` step of the same scene (`cargo bench -p sgc-sim --bench step`).
//!
//! The compactor's step should run at the DEM engine's rate within 20 % at equal N ("the compactor adds walls, not
//! cost"). Both benchmarks start from one loaded specimen: 1000 monodisperse 2 mm spheres (the dem-core settle
//! benchmark's particles), Table 3.1's linear spring with Coulomb friction, a 20 mm mould, the ram seated at 600 kPa,
//! 2000 steps into the tilt at S = 50, one thread. It is prepared once and cached as a compactor checkpoint under
//! `CARGO_TARGET_TMPDIR`.
//! * `sgc_step/compactor_1000`: [`Gyrator::step`]: mould kinematics (axis, base, no-spin angular velocity), ram
//!   servo, one dem-core step with the moving cylinder and plate.
//! * `sgc_step/dem_core_1000`: `Scene::step` on the same restored state with the walls held still: the same
//!   spheres, law, walls and N, without the compactor.
//!
//! Throughput is in elements = particles (criterion's elem/s = particle-steps per second). The machine is shared:
//! read the ratio of the two lines of one run (docs/PERFORMANCE.md, `## sgc-sim`).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use dem_core::law::LinearCoulomb;
use sgc_sim::compactor::Gyrator;
use sgc_sim::{SgcSpec, Silent};
use std::path::PathBuf;
use std::time::Duration;

const N: usize = 1000;

fn spec() -> SgcSpec {
    SgcSpec::parse(
        &format!(
            "name = \"bench\"\nseed = 5\nthreads = 1\n[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \"binary\"\n\
             particles = {N}\ncoarse_diameter_mm = 2.0\nsize_ratio = 0.5\nfine_mass_percent = 0.0\n\
             [gyration]\nspeedup = 50.0\ngyrations = 1\n"
        ),
        "bench",
    )
    .expect("bench spec")
}

/// The loaded specimen 2000 steps into the gyration, from the cached checkpoint or prepared (and cached).
fn loaded(spec: &SgcSpec) -> Gyrator<LinearCoulomb> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sgc-sim-bench");
    let file = dir.join(format!("loaded_{N}.sgc-checkpoint"));
    if let Ok(g) = Gyrator::<LinearCoulomb>::resume(spec, &file) {
        return g;
    }
    let t = std::time::Instant::now();
    let mut g = Gyrator::<LinearCoulomb>::prepare(spec, &mut Silent).expect("the bench specimen prepares");
    for _ in 0..2000 {
        g.step().expect("gyration step");
    }
    eprintln!(
        "prepared the {N}-sphere specimen in {:.1} s (h = {:.3} mm)",
        t.elapsed().as_secs_f64(),
        g.height_m() * 1e3
    );
    let _ = std::fs::create_dir_all(&dir);
    let _ = g.write_checkpoint(&file);
    g
}

fn bench(c: &mut Criterion) {
    let spec = spec();
    let mut compactor = loaded(&spec);
    let mut plain = loaded(&spec);
    let scene = plain.scene_mut();
    for i in 0..scene.walls().len() {
        if let Some(w) = scene.wall_mut(i) {
            w.motion.velocity_m_s = [0.0; 3];
            w.motion.angular_velocity_rad_s = [0.0; 3];
        }
    }
    let mut g = c.benchmark_group("sgc_step");
    g.throughput(Throughput::Elements(N as u64));
    g.sample_size(30).warm_up_time(Duration::from_secs(2)).measurement_time(Duration::from_secs(8));
    g.bench_function(format!("compactor_{N}"), |b| {
        b.iter(|| {
            compactor.step().expect("gyration step");
        })
    });
    g.bench_function(format!("dem_core_{N}"), |b| {
        b.iter(|| {
            let r = plain.scene_mut().step();
            assert!(r.stop.is_none(), "{:?}", r.stop);
        })
    });
    g.finish();
    eprintln!(
        "compactor after the bench: {} gyrations, h = {:.3} mm; plain scene h = {:.3} mm",
        compactor.gyrations_done(),
        compactor.height_m() * 1e3,
        plain.height_m() * 1e3
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
