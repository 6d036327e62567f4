//! `cargo xtask sgc-force-pdf`: the normalised contact-force PDF (Eq 5.14) and its Eq 5.15 fit after
//! compaction, for Table 5.7: monosized sphere specimens (Table 3.1's linear contacts and Table 5.4's Burgers
//! mastic contacts) for its nearly spherical first class, and clump specimens of its shape classes 2-4 with
//! Burgers contacts. Results in `fixtures/studies/sgc-force-pdf.json`, compared with Table 5.7 by
//! `cargo xtask reproduce-tables` (tables/sgc.rs).
//!
//! # Clump templates of a shape class (Table 5.7's flatness F = S/I, elongation E = I/L, sphericity)
//! 1. A star-shaped particle from shape-gen's spherical-harmonic generator (level-3 geodesic mesh, 642 vertices)
//!    with a mild spectrum (D2 0.04, D3 0.03, D8 0.01: a rough, nearly round body), moved to its principal frame.
//! 2. Stretched along its intermediate and short axes by factors found by a fixed-point iteration
//!    (`a_I <- a_I E_t / E`, `a_S <- a_S (F_t / F)(E_t / E)`, 6 rounds) so that its descriptors (shape-gen's
//!    Eq 5.1 extents) hit the class's F and E. Sphericity (Eq 5.4) is not a free parameter of this construction:
//!    it is reported against the class's.
//! 3. ODEC (shape-gen `clump::odec`, Ferellec-McDowell, largest tangent sphere first; Dmax 0.1, Rmin 0.1 of
//!    the equivalent radius, Pmax 0.05, at most `--max-spheres / (F E)` spheres) gives the member spheres; their
//!    union volume error and mean surface deviation against the mesh are reported (shape-gen `clump_quality`, 64
//!    voxels along the long side). Measured on one particle per class: 24 / 44 / 97 spheres give a mean surface
//!    deviation of 0.044 / 0.046 / 0.057 equivalent radii and union volumes 13 / 14 / 23 % below the mesh's
//!    (sgc-sim rescales every clump to its particle's volume); 12 spheres for the flattest class cover only 14 %
//!    of its vertices (deviation 0.51).
//!
//! `--templates` particles per class (seeds 1..K) make the templates; sgc-sim scales each clump to the coarse
//! diameter's volume and turns it at random (sgc_sim::clumps).

use crate::sgc::{base, study_path, ForcePdfCase, ForcePdfFile, SEED};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use sgc_sim::spec::{ClumpTemplate, ClumpTemplates, ContactModel, SpecimenSpec};
use sgc_sim::Silent;
use shape_gen::clump::{clump_quality, odec, OdecParams, SeedOrder};
use shape_gen::mesh::TriMesh;
use shape_gen::{Generator, Spectrum};
use std::time::Instant;

/// Options of `cargo xtask sgc-force-pdf`.
#[derive(clap::Args, Debug)]
pub struct ForcePdfArgs {
    /// Monosized spheres per sphere specimen.
    #[arg(long, default_value_t = 600)]
    particles: usize,
    /// Sphere diameter (the clumps' volume-equivalent diameter), mm.
    #[arg(long, default_value_t = 2.0)]
    diameter_mm: f64,
    /// Gyrations (the dissertation's chapter 5: 75).
    #[arg(long, default_value_t = 5)]
    gyrations: u32,
    /// Speed-up (the Burgers dashpots are divided by it: the Deborah numbers stay the machine's).
    #[arg(long, default_value_t = 100.0)]
    speedup: f64,
    /// Worker threads per run.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Table 5.7 rows (1-based) to compute with clump specimens.
    #[arg(long, value_delimiter = ',', default_values_t = vec![2usize, 3, 4])]
    classes: Vec<usize>,
    /// Clumps per clump specimen.
    #[arg(long, default_value_t = 300)]
    clumps: usize,
    /// Templates (particles) per shape class.
    #[arg(long, default_value_t = 4)]
    templates: usize,
    /// ODEC spheres per template for a round particle: a class gets `max_spheres / (F E)` (a flat particle needs
    /// more spheres of the size of its thickness: 24, 44 and 97 for classes 2, 3, 4, where the clump surface lies
    /// 0.04-0.06 equivalent radii from the mesh on average).
    #[arg(long, default_value_t = 12)]
    max_spheres: usize,
    /// Gyrations of the clump specimens (default: --gyrations).
    #[arg(long)]
    clump_gyrations: Option<u32>,
    /// Cloud solid fraction of the clump specimens (halved until the cloud forms).
    #[arg(long, default_value_t = 0.2)]
    cloud_fraction: f64,
    /// Time-step factor of the clump specimens (sgc_sim::spec::ClumpTemplates::dt_factor).
    #[arg(long, default_value_t = 0.5)]
    dt_factor: f64,
    /// Overlap limit of the clump specimens (fraction of the smaller member radius).
    #[arg(long, default_value_t = 0.9)]
    overlap_limit: f64,
    /// Keep the sphere cases already in the results file (run only the clump classes).
    #[arg(long)]
    clumps_only: bool,
}

/// One clump-specimen run (Table 5.7 classes 2-4).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClumpPdfCase {
    /// Table 5.7 row (1-based).
    pub class: usize,
    /// The class's flatness, elongation, sphericity (Table 5.7's shape columns: the input).
    pub target: [f64; 3],
    /// Mean flatness, elongation, sphericity of the template meshes.
    pub achieved: [f64; 3],
    /// Templates, mean ODEC spheres per template, mean union volume error of the clumps against their meshes.
    pub templates: usize,
    /// Mean members per template.
    pub members_mean: f64,
    /// Mean (V_union - V_mesh) / V_mesh of the templates.
    pub clump_volume_error_mean: f64,
    /// Mean distance of the mesh vertices from the clump surface, in equivalent radii (shape-gen clump_quality).
    pub clump_surface_deviation_mean: f64,
    /// Contact law (`burgers`: Table 5.4, dashpots / S).
    pub contact: String,
    /// Clumps in the specimen.
    pub clumps: usize,
    /// Member spheres in the specimen.
    pub spheres: usize,
    /// Volume-equivalent diameter, mm.
    pub diameter_mm: f64,
    /// Mould diameter, mm.
    pub mould_diameter_mm: f64,
    /// Gyrations.
    pub gyrations: u32,
    /// Speed-up.
    pub speedup: f64,
    /// Seed.
    pub seed: u64,
    /// Member-member contacts between clumps in the PDF (PFC's clump contacts: one per pebble pair).
    pub contacts: usize,
    /// Eq 5.15 fit: P1..P4.
    pub p: [f64; 4],
    /// R^2 of the fit.
    pub r_squared: f64,
    /// Histogram bin centres and densities of F_norm (Eq 5.14).
    pub histogram: Vec<(f64, f64)>,
    /// Zone solid fraction after the last gyration (clumps as volume-equivalent spheres at their centres).
    pub zone_solid_fraction: f64,
    /// Specimen height after the last gyration, mm.
    pub height_mm: f64,
    /// Mean servo error of each gyration.
    pub servo_mean_error: Vec<f64>,
    /// Template build time, s.
    pub template_s: f64,
    /// Solid fraction of the cloud the clumps were deposited from.
    pub cloud_solid_fraction: f64,
    /// Wall time of the compaction, s.
    pub wall_time_s: f64,
}

/// The results file: the sphere cases (`cases`, read by the sgc-studies tables as before) and the clump cases.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ForcePdfStudy {
    /// Command, notes, sphere cases.
    #[serde(flatten)]
    pub spheres: ForcePdfFile,
    /// Clump-specimen cases.
    #[serde(default)]
    pub clump_cases: Vec<ClumpPdfCase>,
    /// Clump classes whose run the compactor refused (with the engine's report).
    #[serde(default)]
    pub clump_refused: Vec<ClumpRefusal>,
}

/// A clump class the compactor refused.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ClumpRefusal {
    /// Table 5.7 row (1-based).
    pub class: usize,
    /// Clumps in the specimen.
    pub clumps: usize,
    /// Mean ODEC spheres per template.
    pub members_mean: f64,
    /// The error.
    pub reason: String,
}

/// Reads the results file.
pub fn read_study() -> Result<ForcePdfStudy> {
    let path = study_path("sgc-force-pdf");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Templates of a class, their mean (F, E, S), mean member count, union volume error and surface deviation.
type ClassTemplates = (Vec<ClumpTemplate>, [f64; 3], f64, f64, f64);

/// The class's templates and their mean descriptors (module docs).
fn class_templates(target: [f64; 3], k: usize, max_spheres: usize) -> Result<ClassTemplates> {
    let generator = Generator::spherical_harmonic(&Spectrum::new(0.04, 0.03, 0.01), 3)?;
    let (f_t, e_t) = (target[0], target[1]);
    let mut out = Vec::new();
    let (mut ach, mut members, mut verr, mut dev) = ([0.0; 3], 0.0, 0.0, 0.0);
    for j in 0..k {
        let (particle, _) = generator.generate(SEED, j as u64)?;
        let principal: TriMesh = shape_gen::stretch::to_principal_frame(&particle.mesh)?;
        let (mut a_i, mut a_s) = (e_t, f_t * e_t);
        let mut mesh = principal.mapped(|v| [v[0], a_i * v[1], a_s * v[2]]);
        for _ in 0..6 {
            let d = shape_gen::descriptors(&mesh)?;
            a_s *= (f_t / d.flatness) * (e_t / d.elongation);
            a_i *= e_t / d.elongation;
            mesh = principal.mapped(|v| [v[0], a_i * v[1], a_s * v[2]]);
        }
        let d = shape_gen::descriptors(&mesh)?;
        let params =
            OdecParams { dmax: 0.05, rmin: 0.1, pmax: 0.05, max_spheres, order: SeedOrder::LargestFirst, seed: 1 };
        let clump = odec(&mesh, &params)?;
        let q = clump_quality(&mesh, &clump.spheres, 64)?;
        for (a, v) in ach.iter_mut().zip([d.flatness, d.elongation, d.sphericity]) {
            *a += v / k as f64;
        }
        members += clump.spheres.len() as f64 / k as f64;
        verr += q.volume_error / k as f64;
        dev += q.mean_surface_deviation / k as f64;
        out.push(ClumpTemplate {
            name: format!("class F{} E{} #{j}", f_t, e_t),
            members: clump.spheres.iter().map(|s| [s.centre[0], s.centre[1], s.centre[2], s.radius]).collect(),
        });
    }
    Ok((out, ach, members, verr, dev))
}

/// `cargo xtask sgc-force-pdf` (module docs).
pub fn run(a: ForcePdfArgs) -> Result<()> {
    let path = study_path("sgc-force-pdf");
    let previous = read_study().ok();
    let mut file = ForcePdfStudy {
        spheres: ForcePdfFile {
            command: format!("cargo xtask sgc-force-pdf {}", std::env::args().skip(2).collect::<Vec<_>>().join(" ")),
            notes: format!(
                "spheres: monosized, {} of {} mm, mould sized to the volume; {} gyrations at S = {} (Burgers dashpots \
                 / S); seed {SEED}; contact forces between particles (walls left out); {} thread(s), release build. \
                 Clumps: {} per specimen of {} templates per Table 5.7 class (shape-gen + ODEC, at most {} spheres), \
                 Burgers (Table 5.4), {} gyrations.",
                a.particles,
                a.diameter_mm,
                a.gyrations,
                a.speedup,
                a.threads,
                a.clumps,
                a.templates,
                a.max_spheres,
                a.clump_gyrations.unwrap_or(a.gyrations)
            ),
            cases: Vec::new(),
        },
        clump_cases: Vec::new(),
        clump_refused: Vec::new(),
    };
    println!(
        "{:<8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>8}",
        "contact", "contacts", "P1", "P2", "P3", "P4", "R2", "phi", "wall s"
    );
    if a.clumps_only {
        let prev = previous.as_ref().context("--clumps-only: no results file to keep the sphere cases of")?;
        file.spheres.cases = prev.spheres.cases.clone();
        file.spheres.command = prev.spheres.command.clone() + " ; " + &file.spheres.command;
    } else {
        for (name, model) in [("linear", ContactModel::LinearCoulomb), ("burgers", ContactModel::Burgers)] {
            let specimen = SpecimenSpec::Binary {
                particles: a.particles,
                coarse_diameter_mm: a.diameter_mm,
                size_ratio: 0.5,
                fine_mass_percent: 0.0,
            };
            let mut spec = base(&format!("pdf-{name}"), a.particles, a.speedup, a.gyrations, a.threads, specimen, 7.0)?;
            spec.material.contact = model;
            spec.output.force_pdf = true;
            spec.validate()?;
            let r = sgc_sim::run(&spec, &mut Silent)?;
            let pdf = r.force_pdf.as_ref().context("the run returned no force PDF (too few contacts)")?;
            let f = &pdf.fit;
            let c = ForcePdfCase {
                contact: name.into(),
                particles: r.particles,
                diameter_mm: a.diameter_mm,
                gyrations: a.gyrations,
                speedup: a.speedup,
                seed: r.seed,
                contacts: pdf.contacts,
                p: [f.p1, f.p2, f.p3, f.p4],
                r_squared: f.r_squared,
                histogram: pdf.histogram.centres.iter().cloned().zip(pdf.histogram.density.iter().cloned()).collect(),
                zone_solid_fraction: r.measures.zone_solid_fraction,
                wall_time_s: r.wall_time_s,
            };
            println!(
                "{name:<8} {:>8} {:>8.4} {:>8.3} {:>8.3} {:>8.4} {:>6.3} {:>7.4} {:>8.1}",
                c.contacts, c.p[0], c.p[1], c.p[2], c.p[3], c.r_squared, c.zone_solid_fraction, c.wall_time_s
            );
            file.spheres.cases.push(c);
        }
    }
    let rows = crate::fixtures::read_published_csv("table_5_7_force_pdf_fits.csv")?;
    let num = |r: &std::collections::BTreeMap<String, String>, k: &str| -> Result<f64> {
        r.get(k).with_context(|| format!("table 5.7: no column {k}"))?.parse::<f64>().with_context(|| k.to_string())
    };
    let gyrations = a.clump_gyrations.unwrap_or(a.gyrations);
    for &class in &a.classes {
        let r = rows.get(class.wrapping_sub(1)).with_context(|| format!("--classes: Table 5.7 has no row {class}"))?;
        // The class's shape is the input (it defines the class); its P1..P4 are only compared, in tables/sgc.rs.
        let target = [num(r, "flatness")?, num(r, "elongation")?, num(r, "sphericity")?];
        let t0 = Instant::now();
        let n_spheres = (a.max_spheres as f64 / (target[0] * target[1])).round() as usize;
        let (templates, achieved, members, verr, dev) = class_templates(target, a.templates, n_spheres)?;
        let template_s = t0.elapsed().as_secs_f64();
        let specimen = SpecimenSpec::Binary {
            particles: a.clumps,
            coarse_diameter_mm: a.diameter_mm,
            size_ratio: 0.5,
            fine_mass_percent: 0.0,
        };
        // The flattest class reaches 1.2 d from its centre: a mould of 8 d keeps it under a third of the radius.
        let mut spec = base(&format!("pdf-class{class}"), a.clumps, a.speedup, gyrations, a.threads, specimen, 8.0)?;
        spec.material.contact = ContactModel::Burgers;
        // The members of the flat classes are 0.1-0.3 d: Table 5.4's soft mastic at 600 kPa indents them by more
        // than the default half radius on the plate (as the binary study's small fines, sgc/binary.rs).
        spec.material.overlap_limit = a.overlap_limit;
        spec.output.force_pdf = true;
        let clumps = ClumpTemplates {
            templates,
            quadrature_points_per_min_radius: 10,
            dt_factor: a.dt_factor,
            assignment: None,
        };
        // The compactor wants a mould wider than 6 reaches of the largest clump (its bounding radius).
        let reach = sgc_sim::clumps::prepare(&clumps)?.iter().map(|t| t.bounding_radius).fold(0.0, f64::max);
        spec.mould.diameter_mm = spec.mould.diameter_mm.max(6.1 * reach * a.diameter_mm);
        spec.clumps = Some(clumps);
        spec.preparation.cloud_solid_fraction = a.cloud_fraction;
        spec.validate()?;
        // Random sequential addition of flat clumps jams earlier than of spheres: halve the cloud fraction until
        // the cloud forms (the bin gets taller, the deposition longer; the fraction used is stored).
        let res = loop {
            match sgc_sim::run(&spec, &mut Silent) {
                Err(sgc_sim::SgcError::Data { what: "cloud", .. }) if spec.preparation.cloud_solid_fraction > 0.03 => {
                    spec.preparation.cloud_solid_fraction *= 0.5;
                    eprintln!("class {class}: cloud jammed, cloud fraction {}", spec.preparation.cloud_solid_fraction);
                }
                r => break r,
            }
        };
        let res = match res {
            Ok(r) => r,
            Err(e) => {
                println!("class {class}: refused: {e}");
                file.clump_refused.retain(|r| r.class != class);
                file.clump_refused.push(ClumpRefusal {
                    class,
                    clumps: a.clumps,
                    members_mean: members,
                    reason: format!("{e} (cloud fraction {})", spec.preparation.cloud_solid_fraction),
                });
                write(&path, &file, previous.as_ref())?;
                continue;
            }
        };
        let pdf = res.force_pdf.as_ref().context("the run returned no force PDF (too few contacts)")?;
        let f = &pdf.fit;
        let c = ClumpPdfCase {
            class,
            target,
            achieved,
            templates: a.templates,
            members_mean: members,
            clump_volume_error_mean: verr,
            clump_surface_deviation_mean: dev,
            contact: "burgers".into(),
            clumps: res.coarse_particles,
            spheres: res.spheres,
            diameter_mm: a.diameter_mm,
            mould_diameter_mm: res.mould_diameter_mm,
            gyrations,
            speedup: a.speedup,
            seed: res.seed,
            contacts: pdf.contacts,
            p: [f.p1, f.p2, f.p3, f.p4],
            r_squared: f.r_squared,
            histogram: pdf.histogram.centres.iter().cloned().zip(pdf.histogram.density.iter().cloned()).collect(),
            zone_solid_fraction: res.measures.zone_solid_fraction,
            height_mm: res.heights_mm().last().copied().unwrap_or(f64::NAN),
            servo_mean_error: res.gyrations.iter().map(|g| g.servo_mean_error).collect(),
            template_s,
            cloud_solid_fraction: spec.preparation.cloud_solid_fraction,
            wall_time_s: res.wall_time_s,
        };
        println!(
            "class {class} (F {:.2}/{:.2} E {:.2}/{:.2} S {:.2}/{:.2}, {:.1} spheres, vol err {:+.3}, dev {:.3}): \
             {} contacts, P {:.4} {:.3} {:.3} {:.4}, R2 {:.3}, phi {:.3}, wall {:.0} s",
            achieved[0],
            target[0],
            achieved[1],
            target[1],
            achieved[2],
            target[2],
            members,
            verr,
            dev,
            c.contacts,
            c.p[0],
            c.p[1],
            c.p[2],
            c.p[3],
            c.r_squared,
            c.zone_solid_fraction,
            c.wall_time_s
        );
        file.clump_cases.push(c);
        write(&path, &file, previous.as_ref())?;
    }
    write(&path, &file, previous.as_ref())?;
    println!("written {}", path.display());
    Ok(())
}

/// Writes the results so far; classes not rerun keep their previous results.
fn write(path: &std::path::Path, file: &ForcePdfStudy, previous: Option<&ForcePdfStudy>) -> Result<()> {
    let mut out = file.clone();
    if let Some(prev) = previous {
        let ran =
            |k: usize| out.clump_cases.iter().any(|n| n.class == k) || out.clump_refused.iter().any(|n| n.class == k);
        let keep_cases: Vec<ClumpPdfCase> = prev.clump_cases.iter().filter(|c| !ran(c.class)).cloned().collect();
        let keep_refused: Vec<ClumpRefusal> = prev.clump_refused.iter().filter(|c| !ran(c.class)).cloned().collect();
        out.clump_cases.extend(keep_cases);
        out.clump_refused.extend(keep_refused);
        out.clump_cases.sort_by_key(|c| c.class);
        out.clump_refused.sort_by_key(|c| c.class);
    }
    std::fs::create_dir_all(path.parent().context("study folder")?)?;
    std::fs::write(path, serde_json::to_string_pretty(&out)? + "\n")?;
    Ok(())
}
