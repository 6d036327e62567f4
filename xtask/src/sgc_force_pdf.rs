//! `cargo xtask sgc-force-pdf`: the normalised contact-force PDF (Eq 5.14) and its Eq 5.15 fit after
//! compaction of monosized sphere specimens, with Table 3.1's linear contacts and with Table 5.4's
//! Burgers mastic contacts; results in `fixtures/studies/sgc-force-pdf.json`, compared with Table 5.7
//! by `cargo xtask reproduce-tables` (tables/sgc.rs).

use crate::sgc::{base, study_path, ForcePdfCase, ForcePdfFile, SEED};
use anyhow::{Context, Result};
use sgc_sim::spec::SpecimenSpec;
use sgc_sim::Silent;

/// Options of `cargo xtask sgc-force-pdf`.
#[derive(clap::Args, Debug)]
pub struct ForcePdfArgs {
    /// Monosized spheres per specimen.
    #[arg(long, default_value_t = 600)]
    particles: usize,
    /// Sphere diameter, mm.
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
}

/// `cargo xtask sgc-force-pdf`: the normalised contact-force PDF (Eq 5.14) and its Eq 5.15 fit after
/// compaction of a monosized sphere specimen, with Table 3.1's linear contacts and with Table 5.4's
/// Burgers mastic contacts. Table 5.7's particles are clumps of given shape; spheres stand for its
/// nearly spherical first row (F = 0.98, E = 0.9, S = 0.99) only.
pub fn run(a: ForcePdfArgs) -> Result<()> {
    use sgc_sim::spec::ContactModel;
    let path = study_path("sgc-force-pdf");
    let mut file = ForcePdfFile {
        command: format!("cargo xtask sgc-force-pdf {}", std::env::args().skip(2).collect::<Vec<_>>().join(" ")),
        notes: format!(
            "monosized spheres, {} of {} mm, mould sized to the volume; {} gyrations at S = {} (Burgers dashpots / S); \
             seed {SEED}; contact forces between particles (walls left out); {} thread(s), release build.",
            a.particles, a.diameter_mm, a.gyrations, a.speedup, a.threads
        ),
        cases: Vec::new(),
    };
    println!(
        "{:<8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>8}",
        "contact", "contacts", "P1", "P2", "P3", "P4", "R2", "phi", "wall s"
    );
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
        file.cases.push(c);
    }
    std::fs::create_dir_all(path.parent().context("study folder")?)?;
    std::fs::write(&path, serde_json::to_string_pretty(&file)? + "\n")?;
    println!("written {}", path.display());
    Ok(())
}
