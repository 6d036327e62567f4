//! `aggpack import ATOMS.dump [--pairs PAIRS.dump]`: a LIGGGHTS or LAMMPS run (or a YADE `export.text` sphere
//! list) read back into aggpack's
//! measurements (`peer-io`): contacts and coordination, packing fraction and coordination in a box (the
//! `[analysis]` box of `--scene`, or `--box-min-m`/`--box-max-m`), and in a cylindrical zone the solid fraction,
//! CN_c (Eq 3.12, with `--coarse-min-radius-m`) and the contact probabilities; with a pair dump the force PDF
//! and its Eq 5.15 fit. The last frame by default, every frame with `--all-frames`.
//!
//! `aggpack import DIR`, where DIR is a compactor export (`aggpack export liggghts SPEC.toml -o DIR`, holding
//! `compactor.toml`) after the peer's run: the compactor's report from the ram log and the last frame (height and
//! %Gmm per gyration, the final measures of the central zone, the force PDF).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Parser;
use peer_io::dump::{pair_contacts, Atoms, FrameKind};
use peer_io::report::{analyse, ImportOptions};
use sgc_sim::measure::CentralZone;

/// `aggpack import ...`
#[derive(Parser, Debug)]
pub struct Args {
    /// The atoms dump (`dump custom` with id, type, x, y, z, radius columns), an `x y z r` sphere list (YADE's
    /// `export.text`), or the folder of a compactor export.
    atoms: PathBuf,
    /// The pair-contact dump of the same run (`dump local` of an exported deck).
    #[arg(long)]
    pairs: Option<PathBuf>,
    /// Take the analysis box from this scene file's `[analysis]`.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Analysis box corner, `x,y,z` in metres.
    #[arg(long, value_delimiter = ',', num_args = 3)]
    box_min_m: Option<Vec<f64>>,
    /// Analysis box corner, `x,y,z` in metres.
    #[arg(long, value_delimiter = ',', num_args = 3)]
    box_max_m: Option<Vec<f64>>,
    /// Zone axis `x,y` in metres.
    #[arg(long, value_delimiter = ',', num_args = 2)]
    zone_axis_m: Option<Vec<f64>>,
    /// Zone radius in metres.
    #[arg(long)]
    zone_radius_m: Option<f64>,
    /// Zone height range `lo,hi` in metres.
    #[arg(long, value_delimiter = ',', num_args = 2)]
    zone_z_m: Option<Vec<f64>>,
    /// Spheres of at least this radius are coarse (CN_c and the coarse contact probability).
    #[arg(long)]
    coarse_min_radius_m: Option<f64>,
    /// Contact-peak width of the contact probability.
    #[arg(long, default_value_t = 0.02)]
    rdf_rel_tol: f64,
    /// Report every frame, not only the last.
    #[arg(long)]
    all_frames: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn v3(flag: &str, v: &[f64]) -> Result<[f64; 3]> {
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        bail!("{flag} {v:?}: expected three finite numbers x,y,z");
    }
    Ok([v[0], v[1], v[2]])
}

fn options(a: &Args) -> Result<ImportOptions> {
    let mut o =
        ImportOptions { rdf_rel_tol: a.rdf_rel_tol, coarse_min_radius_m: a.coarse_min_radius_m, ..Default::default() };
    if let Some(s) = &a.scene {
        let f = dem_core::SceneFile::load(s)?;
        if let Some(b) = f.analysis {
            o.box_m = Some((b.box_min_m, b.box_max_m));
        }
    }
    match (&a.box_min_m, &a.box_max_m) {
        (Some(lo), Some(hi)) => {
            let (lo, hi) = (v3("--box-min-m", lo)?, v3("--box-max-m", hi)?);
            if (0..3).any(|c| hi[c] <= lo[c]) {
                bail!("--box-min-m {lo:?} --box-max-m {hi:?}: max must exceed min on every axis");
            }
            o.box_m = Some((lo, hi));
        }
        (None, None) => {}
        _ => bail!("--box-min-m and --box-max-m go together"),
    }
    match (&a.zone_axis_m, a.zone_radius_m, &a.zone_z_m) {
        (Some(ax), Some(r), Some(z)) => {
            let zone = CentralZone { axis_xy_m: [ax[0], ax[1]], radius_m: r, z_lo_m: z[0], z_hi_m: z[1] };
            zone.validate().context("--zone-axis-m / --zone-radius-m / --zone-z-m")?;
            o.zone = Some(zone);
        }
        (None, None, None) => {}
        _ => bail!("--zone-axis-m, --zone-radius-m and --zone-z-m go together"),
    }
    if let Some(r) = a.coarse_min_radius_m {
        if !(r.is_finite() && r > 0.0) {
            bail!("--coarse-min-radius-m {r}: must be > 0");
        }
    }
    Ok(o)
}

/// Entry point.
pub fn run(a: Args) -> Result<()> {
    if a.atoms.is_dir() || a.atoms.file_name().is_some_and(|n| n == peer_io::compactor::RUN_FILE) {
        return compactor(&a);
    }
    let opts = options(&a)?;
    let apath = a.atoms.display().to_string();
    let text = std::fs::read_to_string(&a.atoms).with_context(|| format!("reading {apath}"))?;
    let mut reports = Vec::new();
    if !peer_io::dump::is_peer_dump(&text) {
        // A YADE text export (x y z r): one configuration, contacts by overlap.
        if a.pairs.is_some() {
            bail!("{apath}: an x y z r sphere list (YADE text export) has no pair dump; leave out --pairs");
        }
        let atoms = peer_io::dump::parse_xyzr(&text, &apath)?;
        reports.push(analyse(&atoms, None, &opts)?);
    } else {
        let frames = peer_io::parse_dump(&text, &apath)?;
        let pair_frames = match &a.pairs {
            Some(p) => Some(peer_io::read_dump(p)?),
            None => None,
        };
        let chosen: Vec<_> = if a.all_frames { frames.iter().collect() } else { frames.last().into_iter().collect() };
        for f in chosen {
            if f.kind != FrameKind::Atoms {
                bail!(
                    "{apath}: the frame at step {} (line {}) lists pair entries; pass the atoms dump first",
                    f.timestep,
                    f.line
                );
            }
            let atoms = Atoms::from_frame(f, &apath)?;
            let pairs = match &pair_frames {
                None => None,
                Some(pf) => {
                    let ppath = a.pairs.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
                    let m = pf
                        .iter()
                        .find(|g| g.timestep == f.timestep)
                        .with_context(|| format!("{ppath}: no frame at step {} (the atoms dump's)", f.timestep))?;
                    Some(pair_contacts(m, &ppath)?)
                }
            };
            reports.push(analyse(&atoms, pairs.as_deref(), &opts)?);
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
        return Ok(());
    }
    for r in &reports {
        println!(
            "step {}: {} spheres, {} contacts ({}), 2C/N = {:.4}",
            r.timestep, r.spheres, r.contacts, r.contacts_from, r.coordination_number_all
        );
        if let Some(b) = &r.box_analysis {
            println!(
                "  box: packing fraction {:.5} +- {:.1e}, coordination {:.4} ({} spheres)",
                b.packing_fraction, b.packing_fraction_error, b.coordination_number, b.spheres_in_box
            );
        }
        if let Some(z) = &r.zone {
            println!("  zone: solid fraction {:.5}", z.solid_fraction.solid_fraction);
            if let Some(c) = &z.coarse_coordination {
                println!("  zone: CN_c {:.4} ({} coarse)", c.cn_c, c.coarse_in_zone);
            }
            if let Some(p) = &z.coarse_contact_probability {
                println!("  zone: coarse contact probability {:.4}", p.probability);
            }
            if let Some(p) = &z.fine_contact_probability {
                println!("  zone: fine contact probability {:.4}", p.probability);
            }
        }
        match (&r.force_pdf, &r.force_pdf_note) {
            (Some(f), _) => println!(
                "  force PDF: {} contacts, mean {:.4e} N, Eq 5.15 fit P1..P4 = {:.4} {:.4} {:.4} {:.4} (R2 {:.3})",
                f.contacts, f.mean_force_n, f.fit.p1, f.fit.p2, f.fit.p3, f.fit.p4, f.fit.r_squared
            ),
            (None, Some(n)) => println!("  force PDF: {n}"),
            _ => {}
        }
    }
    Ok(())
}

/// A compactor export's folder after the peer's run.
fn compactor(a: &Args) -> Result<()> {
    let dir = if a.atoms.is_dir() { a.atoms.clone() } else { a.atoms.parent().map(PathBuf::from).unwrap_or_default() };
    if !dir.join(peer_io::compactor::RUN_FILE).exists() {
        bail!(
            "{}: a folder without {} (a compactor export); pass an atoms dump for other runs",
            a.atoms.display(),
            peer_io::compactor::RUN_FILE
        );
    }
    if a.pairs.is_some() || a.scene.is_some() || a.box_min_m.is_some() || a.zone_radius_m.is_some() || a.all_frames {
        bail!("{}: a compactor export takes no --pairs, --scene, --box-*, --zone-* or --all-frames", dir.display());
    }
    let r = peer_io::compactor::import(&dir)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!(
        "{} on {}: {} spheres, loaded height {:.4} mm ({:.3} N at the first ram-log line), {} of {} gyrations",
        if r.run.name.is_empty() { "compactor specimen" } else { &r.run.name },
        r.run.peer,
        r.run.spheres,
        r.loaded_height_mm,
        r.loaded_ram_force_n,
        r.gyrations.len(),
        r.run.gyrations
    );
    println!("{:>9} {:>11} {:>8} {:>11}", "gyration", "height_mm", "%Gmm", "ram_force_n");
    for g in &r.gyrations {
        println!("{:>9} {:>11.5} {:>8.3} {:>11.4}", g.gyration, g.height_mm, g.pct_gmm, g.ram_force_n);
    }
    let m = &r.measures;
    println!(
        "final (step {}): zone solid fraction {:.4}, specimen solid fraction {:.4}, CN_c {}",
        r.frame_timestep,
        m.zone_solid_fraction,
        m.specimen_solid_fraction,
        m.cn_c.map_or_else(|| "-".to_string(), |c| format!("{c:.3} ({} coarse)", m.coarse_in_zone))
    );
    match (&r.force_pdf, &r.force_pdf_note) {
        (Some(f), _) => println!(
            "force PDF: {} contacts, mean {:.4e} N, Eq 5.15 fit P1..P4 = {:.4} {:.4} {:.4} {:.4} (R2 {:.3})",
            f.contacts, f.mean_force_n, f.fit.p1, f.fit.p2, f.fit.p3, f.fit.p4, f.fit.r_squared
        ),
        (None, Some(n)) => println!("force PDF: {n}"),
        _ => {}
    }
    Ok(())
}
