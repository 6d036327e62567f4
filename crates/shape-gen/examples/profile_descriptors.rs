//! Times each stage of the descriptor computation of one 2562-vertex particle (a profile, not a
//! performance claim: the criterion benches are in `benches/`), and compares the inscribed-sphere
//! methods: `cargo run --release -p shape-gen --example profile_descriptors [-- --population]`.
#![allow(clippy::needless_range_loop)]
use shape_gen::descriptors::*;
use shape_gen::{Generator, Spectrum};

/// CPU time of this thread in ns (first field of /proc/thread-self/schedstat), so that the
/// profile is not spoiled by other processes on a shared machine.
#[derive(Clone, Copy)]
struct Instant(u64);
impl Instant {
    fn now() -> Self {
        let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
        Instant(s.split_whitespace().next().and_then(|x| x.parse().ok()).unwrap_or(0))
    }
    fn elapsed(&self) -> std::time::Duration {
        std::time::Duration::from_nanos(Instant::now().0 - self.0)
    }
}

fn main() {
    let g = Generator::spherical_harmonic(&Spectrum::new(0.1, 0.05, 0.02), 4).unwrap();
    if std::env::args().any(|a| a == "--population") {
        let t = std::time::Instant::now();
        let ps = g.population(11, 2000).unwrap();
        println!("population 2000 (generation only, batched): {:.3} s wall", t.elapsed().as_secs_f64());
        let t = std::time::Instant::now();
        let pd = g.population_with_descriptors(11, 2000).unwrap();
        println!(
            "population 2000 with descriptors: {:.3} s wall ({} threads)",
            t.elapsed().as_secs_f64(),
            rayon::current_num_threads()
        );
        std::hint::black_box((ps, pd));
        return;
    }
    let n = 200u64;
    let parts: Vec<_> = (0..n).map(|i| g.generate(7, i).unwrap().0).collect();
    let t = Instant::now();
    for i in 0..n {
        std::hint::black_box(g.generate(7, i).unwrap());
    }
    let per = |t: Instant| t.elapsed().as_secs_f64() * 1e3 / n as f64;
    println!("generate        {:.3} ms", per(t));
    let t = Instant::now();
    let mut mps = vec![];
    for p in &parts {
        mps.push(p.mesh.mass_properties().unwrap());
    }
    println!("mass props      {:.3} ms", per(t));
    let t = Instant::now();
    for (p, mp) in parts.iter().zip(&mps) {
        let f = mp.principal_frame();
        std::hint::black_box(principal_extents(&p.mesh, mp.centroid, &f.axes));
    }
    println!("frame+extents   {:.3} ms", per(t));
    let t = Instant::now();
    for p in &parts {
        std::hint::black_box(minimum_enclosing_sphere(&p.mesh.vertices).unwrap());
    }
    println!("welzl           {:.3} ms", per(t));
    let t = Instant::now();
    let mut rins = vec![];
    for (p, mp) in parts.iter().zip(&mps) {
        rins.push(largest_inscribed_sphere(&p.mesh, mp.centroid).unwrap().1);
    }
    println!("inscribed       {:.3} ms", per(t));
    let t = Instant::now();
    for p in &parts {
        std::hint::black_box(p.mesh.area());
        std::hint::black_box(convex_hull_area(&p.mesh.vertices).unwrap());
    }
    println!("hull+area       {:.3} ms", per(t));
    let t = Instant::now();
    for (p, r) in parts.iter().zip(&rins) {
        std::hint::black_box(roundness(&p.mesh, *r));
    }
    println!("roundness       {:.3} ms", per(t));
    let t = Instant::now();
    for p in &parts {
        std::hint::black_box(p.descriptors().unwrap());
    }
    println!("all descriptors {:.3} ms", per(t));
    let reference: Vec<f64> = parts
        .iter()
        .zip(&mps)
        .map(|(p, mp)| largest_inscribed_sphere_nelder_mead(&p.mesh, mp.centroid, [4000, 2000]).unwrap().1)
        .collect();
    let t = Instant::now();
    let mut iters = 0;
    let r: Vec<f64> = parts
        .iter()
        .zip(&mps)
        .map(|(p, mp)| {
            let (_, r, it) = largest_inscribed_sphere_slp(&p.mesh, mp.centroid).unwrap();
            iters += it;
            r
        })
        .collect();
    let ms = per(t);
    let e: Vec<f64> = r.iter().zip(&reference).map(|(a, b)| (b - a) / b).collect();
    let max = e.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = e.iter().cloned().fold(f64::INFINITY, f64::min);
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    println!(
        "SLP: {ms:.3} ms, {:.1} iterations, err max {max:.2e} min {min:.2e} mean {mean:.2e}",
        iters as f64 / n as f64
    );
    // multi-start: centroid and +-0.2 extents along the principal axes, all run
    let t = Instant::now();
    let multi: Vec<f64> = parts
        .iter()
        .zip(&mps)
        .map(|(p, mp)| {
            let f = mp.principal_frame();
            let e = axis_extents(&p.mesh, mp.centroid, &f.axes);
            let mut best = largest_inscribed_sphere_slp(&p.mesh, mp.centroid).unwrap().1;
            for k in 0..3 {
                for sgn in [-1.0, 1.0] {
                    let h = sgn * 0.2 * e[k];
                    let x = [
                        mp.centroid[0] + h * f.axes[k][0],
                        mp.centroid[1] + h * f.axes[k][1],
                        mp.centroid[2] + h * f.axes[k][2],
                    ];
                    if inside(&p.mesh, x) {
                        if let Ok((_, r, _)) = largest_inscribed_sphere_slp(&p.mesh, x) {
                            best = best.max(r);
                        }
                    }
                }
            }
            best
        })
        .collect();
    println!("SLP 7 starts: {:.3} ms", per(t));
    let mut screened = vec![];
    for runs in [2, 3] {
        let t = Instant::now();
        let v: Vec<f64> = parts
            .iter()
            .zip(&mps)
            .map(|(p, mp)| {
                let f = mp.principal_frame();
                let e = axis_extents(&p.mesh, mp.centroid, &f.axes);
                largest_inscribed_sphere_screened(&p.mesh, mp.centroid, &f.axes, e, runs).unwrap().1
            })
            .collect();
        println!("screened runs {runs}: {:.3} ms", per(t));
        screened.push(v);
    }
    let truth: Vec<f64> = reference.iter().zip(&multi).zip(&screened[1]).map(|((a, b), c)| a.max(*b).max(*c)).collect();
    for (name, v) in [
        ("NM[4000,2000]", &reference),
        ("SLP single", &r),
        ("SLP 7 starts", &multi),
        ("screened 2", &screened[0]),
        ("screened 3", &screened[1]),
    ] {
        let e: Vec<f64> = v.iter().zip(&truth).map(|(a, b)| (b - a) / b).collect();
        let max = e.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        let n1 = e.iter().filter(|&&x| x > 1e-3).count();
        println!("{name}: vs best-of-all: max {max:.2e} mean {mean:.2e}, {n1} of {} worse than 1e-3", e.len());
    }
    let reference = truth;
    println!("budget, ms, max rel err, mean rel err (vs budget [4000, 2000])");
    for b in [[40, 20], [60, 30], [100, 50], [150, 75], [200, 100], [400, 200]] {
        let t = Instant::now();
        let r: Vec<f64> = parts
            .iter()
            .zip(&mps)
            .map(|(p, mp)| largest_inscribed_sphere_nelder_mead(&p.mesh, mp.centroid, b).unwrap().1)
            .collect();
        let ms = per(t);
        let e: Vec<f64> = r.iter().zip(&reference).map(|(a, b)| (b - a) / b).collect();
        let max = e.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = e.iter().cloned().fold(f64::INFINITY, f64::min);
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        println!("{b:?}, {ms:.3}, {max:.2e} (min {min:.2e}), {mean:.2e}");
    }
}

/// Error of the inscribed radius against the evaluation budget, over the particles, against a
/// reference with a 20x budget.
#[allow(dead_code)]
fn budget_curve() {}
