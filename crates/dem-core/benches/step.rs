//! Criterion benchmarks of the dem-core time step (`cargo bench -p dem-core --bench step`).
//!
//! Scenes (named with fixed seeds, SI units):
//! * `settle_hertz_mindlin/{1000,5000,20000}_t{1,2}`: the settle benchmark scene of `cargo xtask bench-peers`
//!   (d = 2 mm monodisperse, E = 5e7 Pa, nu 0.3, mu 0.7, e 0.5, six plane walls, gravity, dt = 0.3 Rayleigh,
//!   0.5 mm skin) in its dense phase: the cloud is settled for 10,000 steps once and cached under
//!   `CARGO_TARGET_TMPDIR`, then every iteration is one step on the resting bed (Z ~ 4).
//! * `settle_hertz_mindlin_run10/{1000,5000,20000}_t{1,2}`: the same, ten steps per iteration through
//!   `Scene::run`, which holds the scene's threads as a crew for the ten steps (the path of long runs; a lone
//!   `Scene::step` runs its stages as fork-joins).
//! * `settle_linear_coulomb/{1000,5000,20000}`: the same bed with the linear spring + Coulomb law (k_n = 2 E R*,
//!   k_t / k_n = 0.25), dt = 0.3 sqrt(m / k_n).
//! * `law_variants_5000/*`: one bed, five laws: Hertz-Mindlin, frictionless Hertz, linear Coulomb, frictionless
//!   linear, Burgers (Table 5.4 constants). Their bytes per contact are printed at set-up (what item 6 of the
//!   issue asks to show: a frictionless scene carries no tangential history).
//! * `clumps/*`: 1000 rigid two-sphere clumps (r = 1 mm, centres 1 mm apart) settled in a box, with
//!   Hertz-Mindlin and with Burgers (Table 5.4) contacts, beside the 2000-sphere settled bed with both laws: four
//!   scenes of 2000 spheres, so the clump + Burgers step is compared with the sphere Hertz-Mindlin step at equal
//!   sphere count.
//!
//! Throughput is reported as elements = particles, so criterion's "elem/s" is particle-steps per second.
//! The machine is shared: compare ratios within one run (`docs/PERFORMANCE.md`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use dem_core::law::{BurgersLaw, BurgersParams, FrictionlessHertz, FrictionlessLinear, HertzMindlin, LinearCoulomb};
use dem_core::{ClumpQuadrature, ClumpSpec, ContactLaw, Material, Scene, SceneBuilder, Wall};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::path::PathBuf;
use std::time::Duration;

const D: f64 = 2e-3;
const R: f64 = 1e-3;
const SEED: u64 = 12345;
const SETTLE_STEPS: u64 = 10_000;

fn material() -> Material {
    Material::settle_benchmark()
}

/// Box side, cloud height and box height of the settle scene for `n` spheres (bed ~20 mm at phi 0.6,
/// cloud at solid fraction 0.3).
fn settle_box(n: usize) -> (f64, f64, f64) {
    let v = std::f64::consts::PI / 6.0 * D * D * D;
    let side = (n as f64 * v / (0.6 * 0.020)).sqrt();
    let cloud = n as f64 * v / (0.3 * (side - D).powi(2)) + D;
    (side, cloud, cloud + 2.0 * D)
}

/// Rayleigh time step of the settle material (LIGGGHTS `fix check/timestep/gran`).
fn rayleigh_dt() -> f64 {
    let m = material();
    std::f64::consts::PI * R * (m.density_kg_m3 / m.shear_modulus_pa()).sqrt() / (0.1631 * m.poisson_ratio + 0.8766)
}

/// Random sequential addition of `n` points with minimum spacing `dmin` in [lo, hi] (cell grid, Pcg64).
fn rsa(n: usize, lo: [f64; 3], hi: [f64; 3], dmin: f64, seed: u64) -> Vec<[f64; 3]> {
    let ext: [f64; 3] = std::array::from_fn(|k| hi[k] - lo[k]);
    let nc: [usize; 3] = std::array::from_fn(|k| ((ext[k] / dmin).floor() as usize).max(1));
    let mut cells: Vec<Vec<usize>> = vec![Vec::new(); nc[0] * nc[1] * nc[2]];
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut pts: Vec<[f64; 3]> = Vec::with_capacity(n);
    let mut tries = 0usize;
    while pts.len() < n {
        tries += 1;
        assert!(tries < 200 * n, "RSA failed for n = {n}");
        let p: [f64; 3] = std::array::from_fn(|k| lo[k] + rng.random::<f64>() * ext[k]);
        let c: [usize; 3] = std::array::from_fn(|k| (((p[k] - lo[k]) / ext[k] * nc[k] as f64) as usize).min(nc[k] - 1));
        let mut ok = true;
        'search: for i in c[0].saturating_sub(1)..=(c[0] + 1).min(nc[0] - 1) {
            for j in c[1].saturating_sub(1)..=(c[1] + 1).min(nc[1] - 1) {
                for k in c[2].saturating_sub(1)..=(c[2] + 1).min(nc[2] - 1) {
                    for &q in &cells[(i * nc[1] + j) * nc[2] + k] {
                        let o = pts[q];
                        if (p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2) < dmin * dmin {
                            ok = false;
                            break 'search;
                        }
                    }
                }
            }
        }
        if ok {
            cells[(c[0] * nc[1] + c[1]) * nc[2] + c[2]].push(pts.len());
            pts.push(p);
        }
    }
    pts
}

/// Adds the six walls of a box [0, side]^2 x [0, height] (normals inward).
fn six_walls(b: &mut SceneBuilder, side: f64, height: f64, m: u16) {
    for (p, nrm) in [
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([side, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, side, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, height], [0.0, 0.0, -1.0]),
    ] {
        b.wall(Wall::plane(p, nrm).with_material(m));
    }
}

/// A builder with `spheres`, the settle box, gravity, no Cundall damping and the 0.5 mm skin; dt not set.
fn bed_builder(n: usize, spheres: &[[f64; 4]], threads: usize) -> SceneBuilder {
    let (side, _, height) = settle_box(n);
    let mut b = SceneBuilder::new();
    let m = b.material(material());
    b.gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).skin_m(0.25 * D).threads(threads);
    b.cloud(spheres, m);
    six_walls(&mut b, side, height, m);
    b
}

/// The settled bed of the `n`-sphere settle scene (10,000 Hertz-Mindlin steps from the RSA cloud), cached.
fn settled_bed(n: usize) -> Vec<[f64; 4]> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dem-core-bench");
    let file = dir.join(format!("settled_{n}_seed{SEED}.txt"));
    if let Ok(text) = std::fs::read_to_string(&file) {
        let v: Vec<[f64; 4]> = text
            .lines()
            .filter_map(|l| {
                let x: Vec<f64> = l.split_whitespace().filter_map(|t| t.parse().ok()).collect();
                (x.len() == 4).then(|| [x[0], x[1], x[2], x[3]])
            })
            .collect();
        if v.len() == n {
            return v;
        }
    }
    let (side, cloud_h, _) = settle_box(n);
    let cloud: Vec<[f64; 4]> = rsa(n, [R, R, R], [side - R, side - R, cloud_h - R], D * 1.0001, SEED)
        .into_iter()
        .map(|p| [p[0], p[1], p[2], R])
        .collect();
    let mut b = bed_builder(n, &cloud, 2);
    b.dt_s(0.3 * rayleigh_dt());
    let mut s = b.build(HertzMindlin::from_materials(&[material()])).expect("settle scene builds");
    let rep = s.run(SETTLE_STEPS);
    assert!(rep.stop.is_none(), "settling stopped: {:?}", rep.stop);
    let sp = s.spheres();
    let bed: Vec<[f64; 4]> = sp.pos.iter().zip(&sp.radius).map(|(p, r)| [p[0], p[1], p[2], *r]).collect();
    let _ = std::fs::create_dir_all(&dir);
    let text: String = bed.iter().map(|s| format!("{:e} {:e} {:e} {:e}\n", s[0], s[1], s[2], s[3])).collect();
    let _ = std::fs::write(&file, text);
    bed
}

/// Builds a bed scene with `law` at `dt_fraction` of the law's own critical step (or the settle dt if None).
fn bed_scene<L: ContactLaw>(n: usize, bed: &[[f64; 4]], threads: usize, law: L, dt_fraction: Option<f64>) -> Scene<L> {
    let mut b = bed_builder(n, bed, threads);
    let dt = match dt_fraction {
        None => 0.3 * rayleigh_dt(),
        Some(f) => f * b.critical_dt(&law).expect("critical dt").dt_s,
    };
    b.dt_s(dt);
    let mut s = b.build(law).expect("bed scene builds");
    let rep = s.run(20);
    assert!(rep.stop.is_none(), "warm-up stopped: {:?}", rep.stop);
    s
}

/// `steps` steps per iteration: one lone `Scene::step` (stages as rayon loops), or `Scene::run(steps)` (the
/// scene's threads held as a crew for the run).
fn time_steps<L: ContactLaw>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    s: &mut Scene<L>,
    steps: u64,
) {
    c.throughput(Throughput::Elements(steps * s.spheres().len() as u64));
    c.bench_function(id, |bch| {
        bch.iter(|| {
            let r = if steps == 1 { s.step() } else { s.run(steps) };
            assert!(r.stop.is_none());
            r.contacts
        })
    });
}

fn bench_settle(c: &mut Criterion) {
    for (group, steps) in [("settle_hertz_mindlin_run10", 10), ("settle_hertz_mindlin", 1)] {
        let mut g = c.benchmark_group(group);
        g.sample_size(20).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
        for n in [1000usize, 5000, 20000] {
            let bed = settled_bed(n);
            for t in [1usize, 2] {
                let mut s = bed_scene(n, &bed, t, HertzMindlin::from_materials(&[material()]), None);
                time_steps(&mut g, BenchmarkId::from_parameter(format!("{n}_t{t}")), &mut s, steps);
            }
        }
        g.finish();
    }
    let mut g = c.benchmark_group("settle_linear_coulomb");
    g.sample_size(20).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    for n in [1000usize, 5000, 20000] {
        let bed = settled_bed(n);
        let mut s = bed_scene(n, &bed, 1, LinearCoulomb::from_materials(&[material()], 0.25), Some(0.3));
        time_steps(&mut g, BenchmarkId::from_parameter(n), &mut s, 1);
    }
    g.finish();
}

fn bench_variants(c: &mut Criterion) {
    let n = 5000;
    let bed = settled_bed(n);
    let m = [material()];
    let mut g = c.benchmark_group("law_variants_5000");
    g.sample_size(20).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    let mut s = bed_scene(n, &bed, 1, HertzMindlin::from_materials(&m), None);
    eprintln!("bytes per contact: hertz_mindlin {}", s.bytes_per_contact());
    time_steps(&mut g, BenchmarkId::from_parameter("hertz_mindlin"), &mut s, 1);
    let mut s = bed_scene(n, &bed, 1, FrictionlessHertz::from_materials(&m), None);
    eprintln!("bytes per contact: frictionless_hertz {}", s.bytes_per_contact());
    time_steps(&mut g, BenchmarkId::from_parameter("frictionless_hertz"), &mut s, 1);
    let mut s = bed_scene(n, &bed, 1, LinearCoulomb::from_materials(&m, 0.25), Some(0.3));
    eprintln!("bytes per contact: linear_coulomb {}", s.bytes_per_contact());
    time_steps(&mut g, BenchmarkId::from_parameter("linear_coulomb"), &mut s, 1);
    let mut s = bed_scene(n, &bed, 1, FrictionlessLinear::from_materials(&m), Some(0.3));
    eprintln!("bytes per contact: frictionless_linear {}", s.bytes_per_contact());
    time_steps(&mut g, BenchmarkId::from_parameter("frictionless_linear"), &mut s, 1);
    let law = BurgersLaw::new(&BurgersParams::table_5_4_example(), &m).expect("Table 5.4 Burgers law");
    let mut s = bed_scene(n, &bed, 1, law, Some(0.3));
    eprintln!("bytes per contact: burgers {}", s.bytes_per_contact());
    time_steps(&mut g, BenchmarkId::from_parameter("burgers"), &mut s, 1);
    g.finish();
}

/// The settle box with `clumps` (members in world coordinates), gravity and the 0.5 mm skin; dt not set.
fn clump_builder(nc: usize, clumps: &[Vec<([f64; 3], f64)>]) -> SceneBuilder {
    let (side, cloud_h, height) = settle_box(2 * nc);
    let mut b = SceneBuilder::new();
    let m = b.material(material());
    b.gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0).skin_m(0.25 * D).threads(1);
    b.clump_quadrature(ClumpQuadrature { points_per_min_radius: 8 });
    for members in clumps {
        b.clump(ClumpSpec { members: members.clone(), vel_m_s: [0.0; 3], material: m });
    }
    six_walls(&mut b, side, height.max(cloud_h * 1.5 + 3e-3), m);
    b
}

fn bench_clumps(c: &mut Criterion) {
    // 1000 clumps of two r = 1 mm spheres with centres 1 mm apart (bounding radius 1.5 mm), random axes,
    // RSA-placed in the 2000-sphere settle box and settled for 5000 Hertz-Mindlin steps at set-up; the same
    // packing is then rebuilt with the Burgers law. Beside them the 2000-sphere settled bed with both laws:
    // the four entries have 2000 spheres each, so their times per step compare sphere-steps per second at
    // equal sphere count (clumps against spheres, Burgers against Hertz-Mindlin).
    let nc = 1000;
    let (side, cloud_h, _) = settle_box(2 * nc);
    let centres = rsa(nc, [1.5e-3; 3], [side - 1.5e-3, side - 1.5e-3, cloud_h * 1.5], 3.0001e-3, SEED);
    let mut rng = Pcg64::seed_from_u64(SEED + 1);
    let cloud: Vec<Vec<([f64; 3], f64)>> = centres
        .iter()
        .map(|p| {
            let u: [f64; 3] = loop {
                let u: [f64; 3] = std::array::from_fn(|_| 2.0 * rng.random::<f64>() - 1.0);
                let l2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                if l2 > 1e-4 && l2 <= 1.0 {
                    let l = l2.sqrt();
                    break [u[0] / l, u[1] / l, u[2] / l];
                }
            };
            let h = 0.5e-3;
            vec![
                ([p[0] + h * u[0], p[1] + h * u[1], p[2] + h * u[2]], R),
                ([p[0] - h * u[0], p[1] - h * u[1], p[2] - h * u[2]], R),
            ]
        })
        .collect();
    let mut b = clump_builder(nc, &cloud);
    b.dt_s(0.3 * rayleigh_dt());
    let mut s = b.build(HertzMindlin::from_materials(&[material()])).expect("clump scene builds");
    let rep = s.run(5000);
    assert!(rep.stop.is_none(), "clump settling stopped: {:?}", rep.stop);
    let sp = s.spheres();
    let cl = s.clumps().expect("clumps");
    let settled: Vec<Vec<([f64; 3], f64)>> = (0..cl.len())
        .map(|k| {
            let m = &cl.members[cl.member_start[k] as usize..cl.member_start[k + 1] as usize];
            m.iter().map(|&i| (sp.pos[i as usize], sp.radius[i as usize])).collect()
        })
        .collect();
    let burgers = || BurgersLaw::new(&BurgersParams::table_5_4_example(), &[material()]).expect("Table 5.4 law");
    let mut b = clump_builder(nc, &settled);
    b.dt_s(0.3 * b.critical_dt(&burgers()).expect("critical dt").dt_s);
    let mut sb = b.build(burgers()).expect("Burgers clump scene builds");
    let rep = sb.run(20);
    assert!(rep.stop.is_none(), "Burgers clump warm-up stopped: {:?}", rep.stop);
    let bed = settled_bed(2 * nc);
    let mut g = c.benchmark_group("clumps");
    g.sample_size(20).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    let mut h = bed_scene(2 * nc, &bed, 1, HertzMindlin::from_materials(&[material()]), None);
    time_steps(&mut g, BenchmarkId::from_parameter("spheres_2000_hertz_mindlin"), &mut h, 1);
    let mut hb = bed_scene(2 * nc, &bed, 1, burgers(), Some(0.3));
    time_steps(&mut g, BenchmarkId::from_parameter("spheres_2000_burgers"), &mut hb, 1);
    time_steps(&mut g, BenchmarkId::from_parameter("1000x2_hertz_mindlin"), &mut s, 1);
    time_steps(&mut g, BenchmarkId::from_parameter("1000x2_burgers"), &mut sb, 1);
    g.finish();
}

criterion_group!(benches, bench_settle, bench_variants, bench_clumps);
criterion_main!(benches);
