//! The binary XML writer against the legacy ASCII VTK polydata that dem-core's `write_vtk_particles` wrote
//! (reproduced here as the baseline, byte for byte the same layout): 1e5 particles with radius, velocity,
//! angular velocity and force. `cargo bench -p vtk-xml`; the sizes are printed once.

use criterion::{criterion_group, criterion_main, Criterion};
use std::fmt::Write as _;
use std::path::Path;
use vtk_xml::{write_vtu, Field, Topology};

const N: usize = 100_000;

struct Cloud {
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
    vel: Vec<[f64; 3]>,
    omega: Vec<[f64; 3]>,
    force: Vec<[f64; 3]>,
}

fn cloud() -> Cloud {
    let v =
        |k: f64| (0..N).map(|i| [(i as f64 * k).sin() * 1e-2, (i as f64 * k).cos() * 1e-2, i as f64 * 1e-7]).collect();
    Cloud {
        pos: v(0.37),
        radius: (0..N).map(|i| 3e-4 * (1.0 + (i % 13) as f64 / 7.0)).collect(),
        vel: v(1.1),
        omega: v(2.3),
        force: v(0.7),
    }
}

/// The legacy ASCII polydata layout of dem-core's former `write_vtk_particles`.
fn legacy_ascii(path: &Path, c: &Cloud) -> u64 {
    let n = c.pos.len();
    let mut s = String::with_capacity(n * 200);
    s.push_str("# vtk DataFile Version 3.0\naggpack dem-core particles\nASCII\nDATASET POLYDATA\n");
    let _ = writeln!(s, "POINTS {n} double");
    for p in &c.pos {
        let _ = writeln!(s, "{:e} {:e} {:e}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(s, "1 {i}");
    }
    let _ = write!(s, "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default\n");
    for r in &c.radius {
        let _ = writeln!(s, "{r:e}");
    }
    for (name, arr) in [("velocity", &c.vel), ("angular_velocity", &c.omega), ("force", &c.force)] {
        let _ = writeln!(s, "VECTORS {name} double");
        for v in arr.iter() {
            let _ = writeln!(s, "{:e} {:e} {:e}", v[0], v[1], v[2]);
        }
    }
    std::fs::write(path, s.as_bytes()).unwrap();
    s.len() as u64
}

fn binary_xml(path: &Path, c: &Cloud) -> u64 {
    let fields = [
        Field::scalar("radius_m", &c.radius),
        Field::vector("velocity_m_s", &c.vel),
        Field::vector("angular_velocity_rad_s", &c.omega),
        Field::vector("force_n", &c.force),
    ];
    write_vtu(path, &c.pos, Topology::Vertices, &fields, &[]).unwrap()
}

fn bench(cr: &mut Criterion) {
    let c = cloud();
    let dir = std::env::temp_dir().join(format!("vtk-xml-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (a, b) = (dir.join("legacy.vtk"), dir.join("particles.vtu"));
    println!("1e5 particles: legacy ASCII {} bytes, binary XML {} bytes", legacy_ascii(&a, &c), binary_xml(&b, &c));
    let mut g = cr.benchmark_group("write_1e5_particles");
    g.sample_size(10);
    g.bench_function("legacy_ascii_vtk", |bn| bn.iter(|| legacy_ascii(&a, &c)));
    g.bench_function("binary_xml_vtu", |bn| bn.iter(|| binary_xml(&b, &c)));
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
