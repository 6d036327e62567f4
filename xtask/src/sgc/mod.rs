//! The compactor studies: `cargo xtask sgc-binary` (section 3.3, Figures 3.9 and 3.10, Table 3.3),
//! `cargo xtask sgc-multisize` (section 3.5, Figure 3.13) and `cargo xtask sgc-cn-probe` (what moves CN_c at
//! the CDT: one case over seeds with one variable changed, every state measured under several contact
//! criteria, results in `fixtures/studies/sgc-cn-probe.json`). (`cargo xtask convergence sgc` lives in
//! `convergence_sgc.rs`.)
//!
//! **CN_c criteria.** The compared CN_c is the dissertation's stated one (Eq 3.12, a contact = overlap > 0).
//! Every case also stores CN_c counting only overlaps above 0.5-5 % of the smaller radius and only contacts
//! whose elastic normal force `2 E R* delta` (the linear law at rest) exceeds 0.1-1 times the mean
//! ([`cn_c_criteria`]); `--contact-min-overlap` prints one of them beside the default. They are options for
//! reading the gap to section 3.3.2 (docs/REPRODUCTION.md, "What moves CN_c at the CDT"), never the default.
//!
//! **Scale.** The dissertation ran 12,000-50,000 spheres in a 150 mm mould for 25 gyrations; this
//! 2-core host runs hundreds to a few thousand spheres for a few gyrations. The studies therefore
//! fix the *fine* diameter (1 mm) and scale the coarse one (`d_c = d_f / sr`), so that the time step
//! (set by the fines) is the same for every size ratio; choose the speed-up `S` per size ratio so that
//! the coarse particles' inertial number `I = theta omega S d_c sqrt(rho / P)` is the same
//! (3e-3 by default; `cargo xtask convergence sgc` moved h(N) by < 0.01 mm up to I = 3.4e-3); and
//! size each mixed case by the specimen's geometry, refusing (recording as "not run",
//! with the count it would need) a case beyond the particle cap. Every specimen has the same shape in
//! coarse diameters (7 wide, 6 high by default), so wall effects are alike across cases. The
//! monosized end points (0 % and 100 % fines) are one run, shared by every size ratio: with a linear
//! contact law, `k_n ~ E d`, gravity negligible beside 600 kPa and `I` held fixed, a monosized
//! packing is scale-free.
//!
//! **Results file.** `sgc-binary` writes `fixtures/studies/sgc-binary.json` (provenance: command,
//! seed, counts, speed-ups, wall times) after every case and resumes from it; `cargo xtask
//! reproduce-tables` reads that file (tables 3.3 and 3.3.2-cn in `tables/sgc.rs`) and never runs
//! the DEM. Contact probabilities are recomputed from the final VTK snapshot at several RDF bin
//! widths (the dissertation does not state its bin), to show how the definition moves them.

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use sgc_sim::measure::{coarse_coordination, contact_probability, contacts_by_overlap, solid_fraction, CentralZone};
use sgc_sim::spec::SpecimenSpec;
use sgc_sim::{SgcReport, SgcSpec, Silent};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod binary;
mod multisize;
mod probe;
mod run;
mod study;
#[cfg(test)]
mod tests;

pub use binary::*;
pub use multisize::*;
pub use probe::*;
use run::*;
pub use study::*;

/// The DEM parameters of Table 3.1 not set per case: rho 2600 kg/m3, 600 kPa, 1.16 deg.
pub(super) const RHO_KG_M3: f64 = 2600.0;
pub(super) const PRESSURE_PA: f64 = 600e3;
pub(super) const THETA_RAD: f64 = 1.16 * std::f64::consts::PI / 180.0;
pub(super) const OMEGA_RAD_S: f64 = std::f64::consts::PI;
/// Seed of every study case.
pub(crate) const SEED: u64 = 31;
/// RDF bin half-widths (relative to the contact distance) at which the contact probabilities are
/// recomputed from the final state; 0.02 is the one the tables use.
pub(super) const BIN_WIDTHS: [f64; 4] = [0.0, 0.01, 0.02, 0.05];

pub(crate) fn base(
    name: &str,
    particles: usize,
    speedup: f64,
    gyrations: u32,
    threads: usize,
    specimen: SpecimenSpec,
    min_mould_diameters: f64,
) -> Result<SgcSpec> {
    let text = format!(
        "name = \"{name}\"\nseed = {SEED}\nthreads = {threads}\n[mould]\ndiameter_mm = 20.0\n[specimen]\nkind = \
            \"binary\"\nparticles = {particles}\ncoarse_diameter_mm = 2.0\nsize_ratio = 0.5\nfine_mass_percent = \
                0.0\n[gyration]\nspeedup = {speedup}\ngyrations = {gyrations}\n"
    );
    let mut s = SgcSpec::parse(&text, name)?;
    s.specimen = specimen;
    // Mould diameter from the solid volume: a specimen about as high as wide at 60 % solids,
    // and at least `min_mould_diameters` largest diameters (7 for the binary study).
    let set = sgc_sim::specimen::particles(&s.specimen)?;
    let d = (4.0 * set.solid_volume_m3() / (0.6 * std::f64::consts::PI)).cbrt() * 1e3;
    let dmax = set.radii_m.iter().cloned().fold(0.0, f64::max) * 2e3;
    s.mould.diameter_mm = d.max(min_mould_diameters * dmax);
    s.validate()?;
    Ok(s)
}

/// Coarse and fine particle counts of a binary specimen 7 coarse diameters wide and `height_diameters`
/// high at 62 % solids, with at least `min_coarse` coarse particles (made higher if needed).
pub fn specimen_counts(height_diameters: f64, min_coarse: usize, sr: f64, mff_pct: f64) -> (f64, f64) {
    specimen_counts_wide(7.0, height_diameters, min_coarse, sr, mff_pct)
}

/// [`specimen_counts`] for a mould `width_diameters` coarse diameters wide.
pub fn specimen_counts_wide(
    width_diameters: f64,
    height_diameters: f64,
    min_coarse: usize,
    sr: f64,
    mff_pct: f64,
) -> (f64, f64) {
    // Solid volume in coarse-particle volumes: 0.62 (pi/4) w^2 h / (pi/6).
    let (f, vol_c) = (mff_pct / 100.0, 0.62 * 1.5 * width_diameters * width_diameters * height_diameters);
    let nc = ((1.0 - f) * vol_c).max(min_coarse as f64);
    let nf = if f < 1.0 { nc * f / (1.0 - f) / sr.powi(3) } else { 0.0 };
    (nc, nf)
}

/// The speed-up giving inertial number `i` to particles of diameter `d_mm` (notes-sgc 3.1:
/// `I = theta omega S d sqrt(rho / P)`), kept within 10..400.
pub(super) fn speedup_for(i: f64, d_mm: f64) -> f64 {
    let s = i / (THETA_RAD * OMEGA_RAD_S * d_mm * 1e-3 * (RHO_KG_M3 / PRESSURE_PA).sqrt());
    s.clamp(10.0, 400.0).round()
}
