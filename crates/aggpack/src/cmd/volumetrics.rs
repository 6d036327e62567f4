//! `aggpack volumetrics FILE` or `aggpack volumetrics --gmb G --gmm G --pb P --gsb G --gb G [--p200 P]`:
//! Superpave volumetrics of a compacted specimen (AASHTO R 35 / MS-2 equations, `mixdesign::volumetrics`)
//! and, with `--nmas`, the M 323 checks with their margins (`mixdesign::spec`; `--spec FILE` overrides
//! the embedded criteria).
//!
//! FILE is TOML: `gmb`, `gmm`, `pb_pct`, `gsb`, `gb`, optional `p200_pct`, `nmas_mm`,
//! `design_esals_millions`, `pct_gmm_at_nini`, `pct_gmm_at_nmax`.

use anyhow::{bail, Context, Result};
use mixdesign::spec::{check, SpecContext, SpecData};
use mixdesign::volumetrics::VolumetricInput;
use serde::Deserialize;
use std::fmt::Write as _;

/// Options of `aggpack volumetrics`.
#[derive(clap::Args, Debug, Default)]
pub struct Args {
    /// Specimen file (TOML). Omit to give the values as flags.
    pub file: Option<String>,
    /// Bulk specific gravity of the compacted specimen (T 166).
    #[arg(long)]
    pub gmb: Option<f64>,
    /// Maximum specific gravity (T 209).
    #[arg(long)]
    pub gmm: Option<f64>,
    /// Binder content, % by total mix.
    #[arg(long)]
    pub pb: Option<f64>,
    /// Bulk specific gravity of the aggregate blend.
    #[arg(long)]
    pub gsb: Option<f64>,
    /// Binder specific gravity.
    #[arg(long)]
    pub gb: Option<f64>,
    /// Percent passing 0.075 mm (by aggregate mass), for the dust proportion.
    #[arg(long)]
    pub p200: Option<f64>,
    /// NMAS in mm: turns on the specification checks.
    #[arg(long)]
    pub nmas: Option<f64>,
    /// Design traffic in millions of ESALs (default 10, the 3-30 M level).
    #[arg(long)]
    pub esals: Option<f64>,
    /// Specification file (TOML, the layout of mixdesign's data/superpave_m323_r35.toml).
    #[arg(long)]
    pub spec: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecimenFile {
    gmb: f64,
    gmm: f64,
    #[serde(alias = "pb")]
    pb_pct: f64,
    gsb: f64,
    gb: f64,
    #[serde(default, alias = "p200")]
    p200_pct: Option<f64>,
    #[serde(default)]
    nmas_mm: Option<f64>,
    #[serde(default)]
    design_esals_millions: Option<f64>,
    #[serde(default)]
    pct_gmm_at_nini: Option<f64>,
    #[serde(default)]
    pct_gmm_at_nmax: Option<f64>,
}

/// The document of `aggpack volumetrics --json` (docs/json/volumetrics.md): the volumetrics and the
/// specification checks (`null` without an NMAS).
#[derive(serde::Serialize)]
pub struct VolumetricsReport {
    /// Va, VMA, VFA, Gse, Pba, Pbe, Ps, Vbe, DP and warnings.
    #[serde(flatten)]
    pub volumetrics: mixdesign::volumetrics::Volumetrics,
    /// The M 323 checks, with `--nmas` (or `nmas_mm` in the file).
    pub spec: Option<mixdesign::spec::SpecReport>,
}

/// Reads the specimen (file or flags), computes the volumetrics and the checks.
pub fn report(a: &Args) -> Result<VolumetricsReport> {
    let (input, nmas, esals, nini, nmax) = match &a.file {
        Some(path) => {
            if a.gmb.is_some() || a.gmm.is_some() || a.pb.is_some() || a.gsb.is_some() || a.gb.is_some() {
                bail!("give either a FILE or the --gmb/--gmm/--pb/--gsb/--gb flags, not both");
            }
            let text = crate::files::read_text(std::path::Path::new(path))?;
            let f: SpecimenFile = toml::from_str(&text).with_context(|| format!("{path}: not a specimen file"))?;
            (
                VolumetricInput {
                    gmb: f.gmb,
                    gmm: f.gmm,
                    pb_pct: f.pb_pct,
                    gsb: f.gsb,
                    gb: f.gb,
                    p200_pct: a.p200.or(f.p200_pct),
                },
                a.nmas.or(f.nmas_mm),
                a.esals.or(f.design_esals_millions),
                f.pct_gmm_at_nini,
                f.pct_gmm_at_nmax,
            )
        }
        None => {
            let need = |v: Option<f64>, flag: &str| v.with_context(|| format!("missing --{flag} (or give a FILE)"));
            (
                VolumetricInput {
                    gmb: need(a.gmb, "gmb")?,
                    gmm: need(a.gmm, "gmm")?,
                    pb_pct: need(a.pb, "pb")?,
                    gsb: need(a.gsb, "gsb")?,
                    gb: need(a.gb, "gb")?,
                    p200_pct: a.p200,
                },
                a.nmas,
                a.esals,
                None,
                None,
            )
        }
    };
    let spec = match (&a.spec, nmas) {
        (Some(p), Some(_)) => {
            SpecData::from_toml_str(&crate::files::read_text(std::path::Path::new(p)).context("--spec")?)
                .with_context(|| p.clone())?
        }
        _ => SpecData::default(),
    };
    evaluate(&input, nmas.map(|n| (n, esals, nini, nmax)), &spec)
}

/// The document of `aggpack volumetrics FILE --json` for a specimen file given as text (`context` names it
/// in errors), checked against the embedded criteria.
pub fn report_from_toml_str(text: &str, context: &str) -> Result<VolumetricsReport> {
    let f: SpecimenFile = toml::from_str(text).with_context(|| format!("{context}: not a specimen file"))?;
    let input =
        VolumetricInput { gmb: f.gmb, gmm: f.gmm, pb_pct: f.pb_pct, gsb: f.gsb, gb: f.gb, p200_pct: f.p200_pct };
    let checks = f.nmas_mm.map(|n| (n, f.design_esals_millions, f.pct_gmm_at_nini, f.pct_gmm_at_nmax));
    evaluate(&input, checks, &SpecData::default())
}

/// What the specification checks need: `(nmas_mm, design ESALs in millions, %Gmm at Nini, %Gmm at Nmax)`.
type CheckInputs = (f64, Option<f64>, Option<f64>, Option<f64>);

/// The volumetrics of `input` and, given [`CheckInputs`], the checks against `spec` (10 million ESALs when the
/// traffic is not given).
fn evaluate(input: &VolumetricInput, checks: Option<CheckInputs>, spec: &SpecData) -> Result<VolumetricsReport> {
    let v = input.compute()?;
    let spec_report = match checks {
        Some((n, esals, nini, nmax)) => {
            let ctx = SpecContext {
                nmas_mm: n,
                design_esals_millions: esals.unwrap_or(10.0),
                pct_gmm_at_nini: nini,
                pct_gmm_at_nmax: nmax,
            };
            Some(check(spec, &v, &ctx)?)
        }
        None => None,
    };
    let r = VolumetricsReport { volumetrics: v, spec: spec_report };
    crate::out::check_finite(&r)?;
    Ok(r)
}

/// Runs `aggpack volumetrics`.
pub fn run(a: Args) -> Result<()> {
    let r = report(&a)?;
    if a.json {
        return crate::out::json(&r);
    }
    let (v, spec_report) = (&r.volumetrics, &r.spec);
    let mut s = String::new();
    let _ = writeln!(s, "Volumetrics (AASHTO R 35 / MS-2)");
    let _ = writeln!(s, "  Va   {:>8.2} %      (%Gmm {:.2})", v.va_pct, v.pct_gmm);
    let _ = writeln!(s, "  VMA  {:>8.2} %", v.vma_pct);
    let _ = writeln!(s, "  VFA  {:>8.2} %", v.vfa_pct);
    let _ = writeln!(s, "  Gse  {:>8.4}", v.gse);
    let _ = writeln!(s, "  Pba  {:>8.3} % of aggregate", v.pba_pct);
    let _ = writeln!(s, "  Pbe  {:>8.3} % of mix", v.pbe_pct);
    if let Some(dp) = v.dust_proportion {
        let _ = writeln!(s, "  DP   {dp:>8.3}");
    }
    for w in &v.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    if let Some(r) = &spec_report {
        let _ = writeln!(s, "Checks against {} (Nini/Ndes/Nmax {:?}):", r.spec_name, r.gyration_levels);
        for c in &r.checks {
            let lim = match (c.min, c.max) {
                (Some(lo), Some(hi)) => format!("{lo}..{hi}"),
                (Some(lo), None) => format!(">= {lo}"),
                (None, Some(hi)) => format!("<= {hi}"),
                (None, None) => String::new(),
            };
            let _ = writeln!(
                s,
                "  {:<24} {:>8.3}  {:<14} {}  margin {:+.3}",
                c.name,
                c.value,
                lim,
                if c.pass { "PASS" } else { "FAIL" },
                c.margin
            );
        }
    }
    out!("{s}");
    Ok(())
}
