//! Development timing of the shared settle scene (not a benchmark; the criterion benches live in `benches/`).
//! `cargo run --release -p dem-core --example settle -- /work/shared/peers/scenes/cloud_1000.txt 10000 40000 1`
//! `HALVES=1` splits the bed at x = L/2 into two halves behind walls of their own (same N, almost nothing shared
//! at the cut between two threads); `HALVES=blocks` puts the split on a block boundary (the 128 k spheres of
//! smallest x nearest N/2 on the left), so that nothing at all is shared (docs/PERFORMANCE.md, "dem-core against
//! LIGGGHTS, LAMMPS and YADE").
//! `CKPT=FILE` starts the dense segment from a checkpoint (written there when absent); `PCTL=1` times every dense
//! step alone and prints percentiles, the tail (what steps slower than twice the median add) and the rebuild steps.
use dem_core::{law::HertzMindlin, Material, SceneBuilder, Wall};
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let path = std::path::PathBuf::from(&a[1]);
    let s1: u64 = a[2].parse().unwrap();
    let s2: u64 = a[3].parse().unwrap();
    let threads: usize = a[4].parse().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let head = text.lines().next().unwrap();
    let get = |k: &str| -> f64 {
        head.split_whitespace().find_map(|t| t.strip_prefix(&format!("{k}="))).unwrap().parse().unwrap()
    };
    let (l, h) = (get("L"), get("H_BOX"));
    let mut cloud = dem_core::io::read_cloud(&path).unwrap();
    // HALVES: the right half moved along x behind walls of its own, so the two halves of the bed never touch (the
    // same N and the same work per thread, with nothing shared at the cut).
    let halves = std::env::var_os("HALVES").is_some();
    let rmax = cloud.iter().map(|c| c[3]).fold(0.0, f64::max);
    // The left half: the spheres with x below L/2, or with `HALVES=blocks`, the 128 k spheres of smallest x
    // nearest to N/2, so that the cut falls on a block boundary of the engine's 128-sphere blocks.
    let by_blocks = std::env::var("HALVES").is_ok_and(|v| v == "blocks");
    let mut order: Vec<usize> = (0..cloud.len()).collect();
    order.sort_by(|&i, &j| cloud[i][0].total_cmp(&cloud[j][0]).then(i.cmp(&j)));
    let k_left = if by_blocks {
        (cloud.len() as f64 / 256.0).round() as usize * 128
    } else {
        cloud.iter().filter(|c| c[0] < 0.5 * l).count()
    };
    let x_left = order[..k_left].iter().map(|&i| cloud[i][0]).fold(f64::NEG_INFINITY, f64::max);
    let x_right = order[k_left..].iter().map(|&i| cloud[i][0]).fold(f64::INFINITY, f64::min);
    // The right half moves by 5 r_max along x (`HALVES=1`), or (`blocks`) so that 5 r_max
    // separate the two halves' nearest centres; the two inner walls stand between them.
    let (shift, x_wall) = match (halves, by_blocks) {
        (false, _) => (0.0, 0.0),
        (true, false) => (5.0 * rmax, 0.5 * l),
        (true, true) => ((x_left - x_right) + 5.0 * rmax, x_left),
    };
    if halves {
        for &i in &order[k_left..] {
            cloud[i][0] += shift;
        }
    }
    let mut b = SceneBuilder::new();
    let m = b.material(Material::settle_benchmark());
    b.cloud(&cloud, m)
        .dt_s(1.184047084419039e-05)
        .gravity_m_s2([0.0, 0.0, -9.81])
        .cundall_damping(0.0)
        .skin_m(0.0005)
        .threads(threads);
    let lx = l + shift.max(0.0);
    if halves {
        b.wall(Wall::plane([x_wall + rmax, 0.0, 0.0], [-1.0, 0.0, 0.0]));
        b.wall(Wall::plane([x_wall + 4.0 * rmax, 0.0, 0.0], [1.0, 0.0, 0.0]));
    }
    for (p, n) in [
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ([lx, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, l, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, h], [0.0, 0.0, -1.0]),
    ] {
        b.wall(Wall::plane(p, n));
    }
    let mut sc = b.build(HertzMindlin::from_materials(&[Material::settle_benchmark()])).unwrap();
    if std::env::var("DBG").is_ok() {
        for _ in 0..20 {
            let r = sc.run(100);
            let e = sc.energy();
            println!(
                "{} ke {:.4e} contacts {} wc {} ratio {:.3e} | {:?}",
                r.step, r.kinetic_j, r.contacts, r.wall_contacts, r.max_overlap_ratio, e
            );
        }
    }
    // CKPT=path: restore the settled state from `path` when it exists, else settle and write it there.
    let ckpt = std::env::var("CKPT").ok().map(std::path::PathBuf::from);
    let t0 = Instant::now();
    let r1 = match &ckpt {
        Some(p) if p.exists() => {
            sc.restore_checkpoint(p).unwrap();
            sc.last_report()
        }
        _ => sc.run(s1),
    };
    if let Some(p) = &ckpt {
        if !p.exists() {
            sc.write_checkpoint(p).unwrap();
        }
    }
    let t1 = t0.elapsed().as_secs_f64();
    let b0 = sc.neighbour_builds();
    let t0 = Instant::now();
    let c0 = cpu_s();
    // STEP=1: one `step()` call per step (rayon loops) instead of one `run()` (the crew).
    // PCTL=1: time every step on its own (the crew held around the loop, as `run` holds it) and print the
    // 10th / 25th / 50th percentiles: steps in which the host took a vCPU away land in the upper tail, so the
    // low percentiles compare builds on a noisy machine.
    let (mut per_step, mut rebuild_steps): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let r2 = if std::env::var_os("PCTL").is_some() {
        let team = sc.crew();
        team.hold(|| {
            let mut r = sc.last_report();
            for _ in 0..s2 {
                let t = Instant::now();
                r = sc.step();
                let dt = t.elapsed().as_secs_f64();
                if r.rebuilt {
                    rebuild_steps.push(dt);
                } else {
                    per_step.push(dt);
                }
            }
            r
        })
    } else if std::env::var_os("STEP").is_some() {
        let mut r = sc.last_report();
        for _ in 0..s2 {
            r = sc.step();
        }
        r
    } else {
        sc.run(s2)
    };
    let t2 = t0.elapsed().as_secs_f64();
    let c2 = cpu_s() - c0;
    let n = sc.spheres().len() as f64;
    let z = sc.contact_counts();
    println!("settle: {:.3} s  {:.3e} psps  ke {:.3e} stop {:?}", t1, n * s1 as f64 / t1, r1.kinetic_j, r1.stop);
    // A fingerprint of the final state, to compare builds bit for bit.
    let mut h: u64 = 0xcbf29ce484222325;
    for (x, v) in sc.spheres().pos.iter().zip(&sc.spheres().vel) {
        for c in x.iter().chain(v) {
            h = (h ^ c.to_bits()).wrapping_mul(0x100000001b3);
        }
    }
    println!("state fingerprint {h:016x}");
    println!(
        "dense : {:.3} s  {:.3e} psps  ke {:.3e}  contacts {} wall contacts {} rebuilds {}  ns/particle-step {:.1}  Z \
            {:.3}",
        t2,
        n * s2 as f64 / t2,
        r2.kinetic_j,
        r2.contacts,
        r2.wall_contacts,
        sc.neighbour_builds() - b0,
        t2 * 1e9 / (n * s2 as f64),
        z.iter().map(|&v| v as f64).sum::<f64>() / n
    );
    if !per_step.is_empty() {
        per_step.sort_by(f64::total_cmp);
        let q = |f: f64| per_step[((per_step.len() - 1) as f64 * f) as usize] * 1e9 / n;
        println!("per-step ns/particle-step p10 {:.1} p25 {:.1} p50 {:.1}", q(0.1), q(0.25), q(0.5));
        // The tail: what the steps slower than twice the median add to the segment, beyond the median.
        let med = per_step[(per_step.len() - 1) / 2];
        let slow: Vec<f64> = per_step.iter().copied().filter(|&t| t > 2.0 * med).collect();
        let excess: f64 = slow.iter().map(|t| t - med).sum();
        println!(
            "tail: p90 {:.1} p99 {:.1} p99.9 {:.1}; {} steps slower than 2 x the median add {:.1} % to the median's \
                time",
            q(0.9),
            q(0.99),
            q(0.999),
            slow.len(),
            100.0 * excess / (med * per_step.len() as f64)
        );
        rebuild_steps.sort_by(f64::total_cmp);
        let all: f64 = per_step.iter().chain(&rebuild_steps).sum();
        println!(
            "steps with a rebuild: {}, min / median {:.2} / {:.2} ms, {:.1} % of the segment",
            rebuild_steps.len(),
            rebuild_steps.first().map_or(0.0, |v| v * 1e3),
            rebuild_steps.get(rebuild_steps.len() / 2).map_or(0.0, |v| v * 1e3),
            100.0 * rebuild_steps.iter().sum::<f64>() / all
        );
    }
    println!("dense cpu: {:.3} s  {:.1} ns/particle-step (CPU)", c2, c2 * 1e9 / (n * s2 as f64));
    println!("neighbour slots {} per particle {:.2}", sc.neighbour_slots(), sc.neighbour_slots() as f64 / n);
    if a.len() > 5 {
        dem_core::io::write_cloud(std::path::Path::new(&a[5]), sc.spheres()).unwrap();
    }
}

/// User + system CPU seconds of this process (from /proc/self/stat; 0 where that is absent).
fn cpu_s() -> f64 {
    let Ok(st) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    let rest = st.rsplit_once(')').map(|x| x.1).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = 100.0;
    (f.get(11).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0))
        / tick
}
