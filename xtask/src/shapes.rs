//! `cargo xtask shape-map`: the calibration map of the five descriptors over a (D2, D3, D8) grid
//! (like dissertation Figure 5.6) as CSV and SVG, the error/time curve of the spherical-harmonic
//! degree, and the clump error-vs-spheres curves for three particle shapes.
//!
//! Outputs go to `docs/shape-gen/`: `shape_map.csv`, `shape_map.svg`, `degree_curve.csv`,
//! `clump_curve.csv`.

use anyhow::Result;
use shape_gen::clump::{clump_quality, odec, OdecParams, SeedOrder};
use shape_gen::field::ShBasis;
use shape_gen::inverse::{population_stats, DESCRIPTOR_NAMES};
use shape_gen::mesh::{geodesic_sphere, TriMesh};
use shape_gen::{Generator, Spectrum};
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

/// Options of `cargo xtask shape-map`.
#[derive(clap::Args)]
pub struct ShapeMapArgs {
    /// Particles per grid point.
    #[arg(long, default_value_t = 20)]
    n: usize,
    /// Seed of every population (common random numbers across the grid).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Skip the clump curves.
    #[arg(long)]
    no_clumps: bool,
}

/// One grid point of the map: (D2, D3, D8) and the five mean descriptors.
type MapRow = ((f64, f64, f64), [f64; 5]);

const D2S: [f64; 6] = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25];
const D3S: [f64; 5] = [0.0, 0.025, 0.05, 0.075, 0.1];
const D8S: [f64; 4] = [0.0, 0.01, 0.02, 0.03];

/// Runs the task.
pub fn shape_map(a: ShapeMapArgs) -> Result<()> {
    let out = crate::fixtures::workspace_root().join("docs").join("shape-gen");
    std::fs::create_dir_all(&out)?;
    let sphere = Arc::new(geodesic_sphere(4));
    let template = Spectrum::default();
    let basis = Arc::new(ShBasis::new(&sphere, template.max_degree));

    // 1. calibration map
    let t0 = Instant::now();
    let mut csv = String::from(
        "d2,d3,d8,n,flatness,elongation,roundness,sphericity,regularity,\
         sd_flatness,sd_elongation,sd_roundness,sd_sphericity,sd_regularity\n",
    );
    let mut rows = Vec::new();
    for &d2 in &D2S {
        for &d3 in &D3S {
            for &d8 in &D8S {
                let s = Spectrum { d2, d3, d8, ..template };
                match population_stats(&sphere, &basis, &s, a.seed, a.n) {
                    Ok(st) => {
                        let _ = writeln!(
                            csv,
                            "{d2},{d3},{d8},{},{}",
                            st.n,
                            st.mean.iter().chain(st.sd.iter()).map(|v| format!("{v:.5}")).collect::<Vec<_>>().join(",")
                        );
                        rows.push(((d2, d3, d8), st.mean));
                    }
                    Err(e) => {
                        let _ = writeln!(csv, "{d2},{d3},{d8},0,,,,,,,,,,  # {e}");
                    }
                }
            }
        }
    }
    std::fs::write(out.join("shape_map.csv"), &csv)?;
    println!(
        "shape map: {} grid points x {} particles in {:.1} s -> docs/shape-gen/shape_map.csv",
        rows.len(),
        a.n,
        t0.elapsed().as_secs_f64()
    );
    std::fs::write(out.join("shape_map.svg"), sweep_svg(&rows))?;
    println!("  sensitivity panels (one D_k swept, others 0) -> docs/shape-gen/shape_map.svg");

    // 2. degree curve: time per particle vs point variance captured
    let mut dc = String::from("max_degree,variance_captured,ms_per_particle,mean_roundness,mean_regularity\n");
    let full = Spectrum { max_degree: 64, ..Spectrum::new(0.1, 0.05, 0.02) }.point_std().powi(2);
    println!("degree curve (D2 0.1, D3 0.05, D8 0.02, 40 particles each):");
    for l in [8usize, 12, 16, 24, 32, 40] {
        let s = Spectrum { max_degree: l, ..Spectrum::new(0.1, 0.05, 0.02) };
        let g = Generator::spherical_harmonic(&s, 4)?;
        let t = Instant::now();
        let mut ds = Vec::new();
        for i in 0..40 {
            ds.push(g.generate(a.seed, i)?.0.descriptors()?);
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / 40.0;
        let st = shape_gen::inverse::summarize(&ds);
        let cap = s.point_std().powi(2) / full;
        let _ = writeln!(dc, "{l},{cap:.5},{ms:.2},{:.4},{:.4}", st.mean[2], st.mean[4]);
        println!(
            "  L = {l:>2}: variance captured {cap:.4}, {ms:.2} ms/particle (serial), roundness {:.3}, regularity {:.3}",
            st.mean[2], st.mean[4]
        );
    }
    std::fs::write(out.join("degree_curve.csv"), dc)?;

    // 3. clump curves
    if !a.no_clumps {
        let mut cc = String::from(
            "shape,order,spheres,volume_error,mean_surface_deviation,max_surface_deviation,\
             inertia_error,coverage,run_time_ms\n",
        );
        let shapes: Vec<(&str, TriMesh)> = vec![
            ("ellipsoid_2_1_0.5", sphere.mapped(|v| [2.0 * v[0], v[1], 0.5 * v[2]])),
            (
                "particle_d2_0.1_d3_0.05_d8_0.02",
                Generator::spherical_harmonic(&Spectrum::new(0.1, 0.05, 0.02), 4)?.generate(a.seed, 0)?.0.mesh,
            ),
            (
                "particle_d2_0.2_d3_0.08_d8_0.03",
                Generator::spherical_harmonic(&Spectrum::new(0.2, 0.08, 0.03), 4)?.generate(a.seed, 0)?.0.mesh,
            ),
        ];
        println!("clump curves (grid 128 cells on the long side; errors relative, deviations / equivalent radius):");
        for (name, mesh) in &shapes {
            for order in [SeedOrder::LargestFirst, SeedOrder::Random] {
                for n in [1usize, 2, 5, 10, 20, 50, 100, 200] {
                    let p = OdecParams { pmax: 0.0, max_spheres: n, order, dmax: 0.02, rmin: 0.02, seed: 1 };
                    let t = Instant::now();
                    let c = odec(mesh, &p)?;
                    let ms = t.elapsed().as_secs_f64() * 1e3;
                    let q = clump_quality(mesh, &c.spheres, 128)?;
                    let _ = writeln!(
                        cc,
                        "{name},{order:?},{},{:.5},{:.5},{:.5},{:.5},{:.4},{ms:.2}",
                        q.spheres,
                        q.volume_error,
                        q.mean_surface_deviation,
                        q.max_surface_deviation,
                        q.inertia_error,
                        c.coverage
                    );
                    println!(
                        "  {name:<32} {order:<12?} N={:>3}: vol {:+.4} mean dev {:.4} max dev {:.4} inertia {:.4} \
                            cover {:.3} {ms:.1} ms",
                        q.spheres,
                        q.volume_error,
                        q.mean_surface_deviation,
                        q.max_surface_deviation,
                        q.inertia_error,
                        c.coverage
                    );
                }
            }
        }
        std::fs::write(out.join("clump_curve.csv"), cc)?;
    }
    Ok(())
}

/// Five panels (one per descriptor), each with three curves: the descriptor against D2 (D3 = D8 = 0),
/// against D3 (D2 = D8 = 0) and against D8 (D2 = D3 = 0), on a common x axis 0..0.25.
fn sweep_svg(rows: &[MapRow]) -> String {
    let (w, h, pw, ph) = (1100.0, 260.0, 200.0, 180.0);
    let mut s = format!(
        "<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' font-family='sans-serif' font-size='11'>\n"
    );
    let colors = ["#1f77b4", "#d62728", "#2ca02c"];
    for (k, name) in DESCRIPTOR_NAMES.iter().enumerate() {
        let (x0, y0) = (40.0 + k as f64 * 212.0, 30.0);
        let ymax = if k == 4 { 6.0 } else { 1.0 };
        let _ = writeln!(s, "<rect x='{x0}' y='{y0}' width='{pw}' height='{ph}' fill='none' stroke='black'/>");
        let _ = writeln!(s, "<text x='{}' y='20'>{name}</text>", x0 + 60.0);
        let _ = writeln!(
            s,
            "<text x='{}' y='{}'>0</text><text x='{}' y='{}'>{ymax}</text>",
            x0 - 12.0,
            y0 + ph,
            x0 - 14.0,
            y0 + 8.0
        );
        let _ = writeln!(s, "<text x='{}' y='{}'>D = 0 .. 0.25</text>", x0 + 60.0, y0 + ph + 14.0);
        for (c, sel) in [0usize, 1, 2].iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|((d2, d3, d8), _)| {
                    let d = [*d2, *d3, *d8];
                    (0..3).all(|j| j == *sel || d[j] == 0.0)
                })
                .map(|((d2, d3, d8), m)| ([*d2, *d3, *d8][*sel], m[k]))
                .collect();
            let path: Vec<String> = pts
                .iter()
                .map(|(x, y)| format!("{:.1},{:.1}", x0 + x / 0.25 * pw, y0 + ph - (y / ymax).clamp(0.0, 1.0) * ph))
                .collect();
            let _ = writeln!(
                s,
                "<polyline fill='none' stroke='{}' stroke-width='2' points='{}'/>",
                colors[c],
                path.join(" ")
            );
        }
    }
    let _ = writeln!(
        s,
        "<text x='40' y='250' fill='{}'>D2 sweep</text><text x='120' y='250' fill='{}'>D3 \
        sweep</text><text x='200' y='250' fill='{}'>D8 sweep</text>",
        colors[0], colors[1], colors[2]
    );
    s.push_str("</svg>\n");
    s
}
