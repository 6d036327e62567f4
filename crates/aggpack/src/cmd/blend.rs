//! `aggpack blend`: blend stockpiles by mass (a blend file or `--stockpile FILE=PCT`), or by
//! the Bailey method from a chosen unit weight (`--bailey FILE`), and report the blend.

use super::gradation::{loader, read_gradation_file, AnalysisArgs};
use anyhow::{bail, Context, Result};
use gradation::io;
use gradation::report::GradationReport;
use gradation::Gradation;
use serde::Serialize;
use std::fmt::Write as _;

/// Options of `aggpack blend`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Blend file with `[[stockpile]]` entries (`file` or inline gradation, `mass_pct`).
    pub file: Option<String>,
    /// A stockpile and its mass %: `--stockpile ca.toml=65.9` (repeat).
    #[arg(long = "stockpile", value_name = "FILE=PCT")]
    pub stockpiles: Vec<String>,
    /// Bailey design file (CUW, coarse/fine stockpiles with unit weights, filler).
    #[arg(long, conflicts_with_all = ["file", "stockpiles"])]
    pub bailey: Option<String>,
    /// Override the design file's CUW (% of the coarse LUW).
    #[arg(long, requires = "bailey")]
    pub cuw_pct: Option<f64>,
    /// Override the design file's filler (% of aggregate mass).
    #[arg(long, requires = "bailey")]
    pub filler_pct: Option<f64>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Print the blended gradation as CSV (`sieve_mm,percent_passing`) only.
    #[arg(long, conflicts_with = "json")]
    pub csv: bool,
    /// Analysis options of the report.
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

/// JSON output of `aggpack blend`.
#[derive(Serialize)]
pub struct BlendOutput {
    /// Method: `mass` or `bailey`.
    pub method: String,
    /// Mass % of each stockpile (`[{ name, mass_pct }]`).
    #[serde(serialize_with = "gradation::bailey::named_mass_pct")]
    pub proportions: Vec<(String, f64)>,
    /// Bailey details (packing densities, voids), when the Bailey method was used.
    pub bailey: Option<gradation::bailey::BaileyBlend>,
    /// The report of the blended gradation.
    pub report: GradationReport,
    /// The structure zone of a Bailey blend (`zones::bailey_zones`); null for a mass blend.
    pub zone: Option<super::zones::ZonesReport>,
    /// Predicted compactability (Tables 4.10 and 4.13, Eq 4.14 corrected) from the report's RDPI and
    /// RRSB fit; null when either is undefined.
    pub compactability: Option<CompactabilityOutput>,
}

/// Predicted compactability of a gradation: the model inputs and outputs (docs/json/demo.md).
#[derive(Debug, Clone, Serialize)]
pub struct CompactabilityOutput {
    /// RDPI and RRSB parameters of the gradation.
    pub gradation_params: mixdesign::models::GradationParams,
    /// The Tables 4.10 and 4.13 models' normalised initial density and compaction slope.
    pub prediction: mixdesign::models::Compactability,
}

/// `(name, mass %)` pairs that serialise as `[{ name, mass_pct }]`.
pub struct NamedShares<'a>(pub &'a [(String, f64)]);

impl serde::Serialize for NamedShares<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        gradation::bailey::named_mass_pct(self.0, s)
    }
}

/// The result of a blend command, shared with the demo.
pub struct Blended {
    /// Method name.
    pub method: String,
    /// Proportions.
    pub proportions: Vec<(String, f64)>,
    /// Bailey result, if any.
    pub bailey: Option<gradation::bailey::BaileyBlend>,
    /// The blend.
    pub gradation: Gradation,
    /// The Bailey design it came from, if any.
    pub design: Option<io::BaileyDesignFile>,
}

/// Runs a Bailey design given as TOML text (`context` names it in errors).
pub fn bailey_from_str(text: &str, context: &str, cuw: Option<f64>, filler: Option<f64>) -> Result<Blended> {
    let mut d = io::bailey_from_toml_str(text, context, &mut loader(context))?;
    if let Some(c) = cuw {
        d.cuw_pct_of_luw = c;
    }
    if let Some(f) = filler {
        match &mut d.filler {
            Some((_, p)) => *p = f,
            None if f > 0.0 => {
                bail!("{context}: --filler-pct given but the design has no [filler] gradation")
            }
            None => {}
        }
    }
    let b = d.design().with_context(|| format!("Bailey design of {context}"))?;
    Ok(Blended {
        method: "bailey".into(),
        proportions: b.stockpile_mass_pct.clone(),
        gradation: b.gradation.clone(),
        bailey: Some(b),
        design: Some(d),
    })
}

fn mass_blend(args: &Args) -> Result<Blended> {
    let mut comps: Vec<(String, Gradation, f64)> = Vec::new();
    if let Some(f) = &args.file {
        let text = crate::files::read_text(std::path::Path::new(f))?;
        for c in io::blend_from_toml_str(&text, f, &mut loader(f))? {
            let name = c.stockpile.name.clone().unwrap_or_else(|| format!("stockpile {}", comps.len() + 1));
            comps.push((name, c.stockpile.gradation, c.mass_pct));
        }
    }
    for s in &args.stockpiles {
        let (file, pct) = s.rsplit_once('=').with_context(|| format!("--stockpile {s:?}: expected FILE=PCT"))?;
        let pct: f64 =
            pct.trim().parse().with_context(|| format!("--stockpile {s:?}: mass % {pct:?} is not a number"))?;
        let g = read_gradation_file(file)?;
        comps.push((g.name.unwrap_or_else(|| file.to_string()), g.gradation, pct));
    }
    mass_blend_of(comps)
}

/// Parses and runs a mass-blend file given as TOML text (`context` names it in errors); `file = "..."`
/// references are read relative to `context`'s directory by `load`.
pub fn mass_from_str(
    text: &str,
    context: &str,
    load: &mut dyn FnMut(&str) -> Result<gradation::io::GradationFile, gradation::GradationError>,
) -> Result<Blended> {
    let mut comps: Vec<(String, Gradation, f64)> = Vec::new();
    for c in io::blend_from_toml_str(text, context, load)? {
        let name = c.stockpile.name.clone().unwrap_or_else(|| format!("stockpile {}", comps.len() + 1));
        comps.push((name, c.stockpile.gradation, c.mass_pct));
    }
    mass_blend_of(comps)
}

fn mass_blend_of(comps: Vec<(String, Gradation, f64)>) -> Result<Blended> {
    if comps.is_empty() {
        bail!("nothing to blend: give a blend FILE, --stockpile FILE=PCT, or --bailey FILE");
    }
    let parts: Vec<(&str, &Gradation, f64)> = comps.iter().map(|c| (c.0.as_str(), &c.1, c.2)).collect();
    let g = gradation::blend_named(&parts)?;
    Ok(Blended {
        method: "mass".into(),
        proportions: comps.iter().map(|c| (c.0.clone(), c.2)).collect(),
        bailey: None,
        gradation: g,
        design: None,
    })
}

/// The JSON document of `aggpack blend --json` (docs/json/blend.md) for a blend and its report.
pub fn blend_output(b: &Blended, report: GradationReport) -> Result<BlendOutput> {
    let zone = match (&b.design, &b.bailey) {
        (Some(d), Some(bb)) => Some(super::zones::bailey_zones(d, bb)?.0),
        _ => None,
    };
    let compactability = compactability(&report)?;
    let out = BlendOutput {
        method: b.method.clone(),
        proportions: b.proportions.clone(),
        bailey: b.bailey.clone(),
        report,
        zone,
        compactability,
    };
    crate::out::check_finite(&out)?;
    Ok(out)
}

/// Predicted compactability (Tables 4.10 and 4.13) of a reported gradation; `None` without RDPI or RRSB fit.
pub fn compactability(report: &GradationReport) -> Result<Option<CompactabilityOutput>> {
    match (report.rdpi, &report.rrsb) {
        (Some(rdpi), Some(rr)) => {
            let g = mixdesign::models::GradationParams { rdpi, dr_mm: rr.dr_mm, n: rr.n };
            let prediction = mixdesign::models::predict_compactability(&g)?;
            Ok(Some(CompactabilityOutput { gradation_params: g, prediction }))
        }
        _ => Ok(None),
    }
}

/// Text of a blend: proportions, Bailey volumetrics, then the gradation report.
pub fn blend_text(b: &Blended, report: &GradationReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "Blend ({}):", b.method);
    for (n, p) in &b.proportions {
        let _ = writeln!(s, "  {n:<24} {p:>7.2} % of aggregate mass");
    }
    if let Some(bb) = &b.bailey {
        let _ = writeln!(
            s,
            "  coarse {:.2} % (before PCS correction {:.2} %), fine {:.2} %, filler {:.2} %",
            bb.coarse_pct, bb.coarse_pct_uncorrected, bb.fine_pct, bb.filler_pct
        );
        let _ = writeln!(
            s,
            "  coarse packing density {:.4} (voids {:.4}), fine packing density {:.4}",
            bb.coarse_packing_density, bb.voids_in_coarse, bb.fine_packing_density
        );
    }
    s.push_str(&report.to_text());
    s
}

/// Blends as `args` say (a Bailey design, a blend file, `--stockpile`s).
pub fn blend(args: &Args) -> Result<Blended> {
    match &args.bailey {
        Some(f) => {
            let text = crate::files::read_text(std::path::Path::new(f))?;
            bailey_from_str(&text, f, args.cuw_pct, args.filler_pct)
        }
        None => mass_blend(args),
    }
}

/// The document of `aggpack blend --json` (docs/json/blend.md) for a blend.
pub fn output(b: &Blended, analysis: &AnalysisArgs) -> Result<BlendOutput> {
    let report = GradationReport::build(&b.gradation, None, &analysis.options()?)?;
    blend_output(b, report)
}

/// Runs `aggpack blend`.
pub fn run(args: Args) -> Result<()> {
    let b = blend(&args)?;
    if args.csv {
        outln!("sieve_mm,percent_passing");
        for (s, p) in b.gradation.sieves_mm().iter().zip(b.gradation.percent_passing()) {
            outln!("{s},{p:.4}");
        }
        return Ok(());
    }
    let out = output(&b, &args.analysis)?;
    if args.json {
        crate::out::json(&out)?;
    } else {
        out!("{}", blend_text(&b, &out.report));
    }
    Ok(())
}
