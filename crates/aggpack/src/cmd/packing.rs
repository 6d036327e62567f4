//! `aggpack packing FILE [--json]`: the linear-mixture packing model of chapter 2 on one blend.
//!
//! The file (TOML, example `fixtures/examples/packing_block1_luw.toml`) gives the size
//! distribution either as RRSB parameters (`rrsb = { size_mm, n }`) or as a gradation
//! (`sieves_mm`, `percent_passing`, fitted to RRSB by the gradation crate and also run through
//! the discrete model on its sieve fractions), plus the coarse and fine packing densities
//! (Eq 2.11), the coarse/fine split (PCS), optionally the lab VMA (for the calibrated CPS) and
//! the CUW (Bailey grading rule), and an `[options]` table with every reading of the model.
//! Printed: VMA (predictive CPS), CPS by both definitions, size ranges, DF and CN.

use anyhow::{anyhow, Context, Result};
use packing_analytic::skeleton::{
    coordination_number, disruption_factor, size_ranges, CoordinationOptions, Disruption, DisruptionOptions,
    MonoPorosity, NeighbourSet, SizeRanges, VoidReading,
};
use packing_analytic::{
    linear_mixture_model, sieve_classes, CalibratedCps, ContinuousModel, ContinuousOptions, ControlPoint, Grading,
    InitialPacking, LinearMixtureOptions, Mixture, Rrsb, V0Reading,
};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Options of `aggpack packing`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Packing input file (TOML).
    pub file: String,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// RRSB parameters in a packing file.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RrsbInput {
    /// Size parameter (63.2 % passing), mm.
    pub size_mm: f64,
    /// Spread n.
    pub n: f64,
}

/// The `[options]` table: every reading of the model, with the corrected defaults.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptionsInput {
    /// Mixing-zone ratio (0.154 of Eq 2.7; 0.22 of Eq 2.13).
    pub limit_ratio: f64,
    /// `"normalised"` (Yu-Standish) or `"literal"` (Eq 2.15 as printed).
    pub v0: String,
    /// Smallest size of the distribution (mm).
    pub d_min_mm: f64,
    /// Largest size (mm).
    pub d_max_mm: f64,
    /// Gauss-Legendre points per panel.
    pub points_per_panel: usize,
    /// `"porosity"`, `"void_volume"` or `"printed"` (Eq 2.18b, refused).
    pub void_reading: String,
    /// Disruptive part of the SUMR, `[ratio N, N)`.
    pub disruptive_ratio: f64,
    /// `"mpsr"`, `"mpsr_at_least_central"` or `"all"`.
    pub neighbours: String,
    /// `"central"`, `"coarse"` or `"fine"`.
    pub mono_porosity: String,
}

impl Default for OptionsInput {
    fn default() -> Self {
        let c = ContinuousOptions::default();
        OptionsInput {
            limit_ratio: c.limit_ratio,
            v0: "normalised".into(),
            d_min_mm: c.d_min_mm,
            d_max_mm: c.d_max_mm,
            points_per_panel: c.points_per_panel,
            void_reading: "porosity".into(),
            disruptive_ratio: DisruptionOptions::default().disruptive_ratio,
            neighbours: "mpsr".into(),
            mono_porosity: "central".into(),
        }
    }
}

/// A packing input file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PackingInput {
    /// Name of the blend.
    #[serde(default)]
    pub name: Option<String>,
    /// RRSB distribution (alternative to `sieves_mm`/`percent_passing`).
    #[serde(default)]
    pub rrsb: Option<RrsbInput>,
    /// Sieve sizes (mm), largest first, the first with 100 % passing.
    #[serde(default)]
    pub sieves_mm: Option<Vec<f64>>,
    /// Cumulative % passing per sieve.
    #[serde(default)]
    pub percent_passing: Option<Vec<f64>>,
    /// Packing density of the coarse sizes (Eq 2.11a, at the CUW).
    pub coarse_packing_density: f64,
    /// Packing density of the fine sizes (Eq 2.11b).
    pub fine_packing_density: f64,
    /// Coarse/fine split, the primary control sieve (mm).
    #[serde(default = "default_split")]
    pub split_mm: f64,
    /// Measured VMA (%), for the calibrated CPS.
    #[serde(default)]
    pub lab_vma_pct: Option<f64>,
    /// Chosen unit weight in % of the coarse LUW (Bailey grading rule; default coarse-graded).
    #[serde(default)]
    pub cuw_pct_of_luw: Option<f64>,
    /// Model options.
    #[serde(default)]
    pub options: OptionsInput,
}

fn default_split() -> f64 {
    2.36
}

/// The report of `aggpack packing`.
#[derive(Debug, Clone, Serialize)]
pub struct PackingReport {
    /// Blend name.
    pub name: Option<String>,
    /// RRSB parameters used.
    pub rrsb: RrsbInput,
    /// Where they came from (`"given"` or `"fitted to the gradation, rms X points"`).
    pub rrsb_source: String,
    /// Porosity at the predictive CPS, in % (the model's VMA, Eq 2.14a).
    pub vma_pct: f64,
    /// Predictive CPS: the size maximising V^T (mm).
    pub predictive_cps_mm: f64,
    /// The model at the predictive CPS.
    pub predictive: ControlPoint,
    /// Calibrated CPS (section 2.2.3), when the lab VMA is given and a crossing exists.
    pub calibrated: Option<CalibratedCps>,
    /// Why there is no calibrated CPS, when there is none.
    pub calibrated_note: Option<String>,
    /// The CPS used for ranges, DF and CN (calibrated if available, else predictive).
    pub cps_mm: f64,
    /// Size ranges around that CPS.
    pub size_ranges: SizeRanges,
    /// Disruption factor at that CPS.
    pub disruption: Disruption,
    /// Coordination number of that CPS.
    pub coordination_number: f64,
    /// VMA (%) of the discrete model on the sieve fractions, when a gradation was given.
    pub discrete_vma_pct: Option<f64>,
    /// Controlling sieve-fraction size of the discrete model (mm).
    pub discrete_controlling_size_mm: Option<f64>,
    /// Whether rho0 of the controlling zone is outside Eq 2.6's fit range.
    pub extrapolated: bool,
    /// What the numbers above should be read with: little of the distribution inside [d_min, d_max], or a
    /// controlling size outside it.
    pub warnings: Vec<String>,
    /// The options, echoed.
    pub options: OptionsInput,
}

fn parse_options(o: &OptionsInput) -> Result<(ContinuousOptions, DisruptionOptions, CoordinationOptions)> {
    let v0 = match o.v0.as_str() {
        "normalised" => V0Reading::Normalised,
        "literal" => V0Reading::LiteralEq215,
        other => return Err(anyhow!("options.v0 must be \"normalised\" or \"literal\", got {other:?}")),
    };
    let void_reading = match o.void_reading.as_str() {
        "porosity" => VoidReading::MpsrPorosity,
        "void_volume" => VoidReading::MpsrVoidVolume,
        "printed" => VoidReading::PrintedEq218b,
        other => {
            return Err(anyhow!(
                "options.void_reading must be \"porosity\", \"void_volume\" or \"printed\", got {other:?}"
            ))
        }
    };
    let neighbours = match o.neighbours.as_str() {
        "mpsr" => NeighbourSet::Mpsr,
        "mpsr_at_least_central" => NeighbourSet::MpsrAtLeastCentral,
        "all" => NeighbourSet::All,
        other => {
            return Err(anyhow!(
                "options.neighbours must be \"mpsr\", \"mpsr_at_least_central\" or \"all\", got {other:?}"
            ))
        }
    };
    let mono_porosity = match o.mono_porosity.as_str() {
        "central" => MonoPorosity::CentralSize,
        "coarse" => MonoPorosity::Coarse,
        "fine" => MonoPorosity::Fine,
        other => {
            return Err(anyhow!("options.mono_porosity must be \"central\", \"coarse\" or \"fine\", got {other:?}"))
        }
    };
    Ok((
        ContinuousOptions {
            limit_ratio: o.limit_ratio,
            v0,
            d_min_mm: o.d_min_mm,
            d_max_mm: o.d_max_mm,
            points_per_panel: o.points_per_panel,
            ..ContinuousOptions::default()
        },
        DisruptionOptions { void_reading, disruptive_ratio: o.disruptive_ratio },
        CoordinationOptions { neighbours, mono_porosity },
    ))
}

/// Runs the model on a parsed input.
pub fn analyse(input: &PackingInput) -> Result<PackingReport> {
    let (copts, dopts, nopts) = parse_options(&input.options)?;
    let packing = InitialPacking::CoarseFine {
        split_mm: input.split_mm,
        coarse: input.coarse_packing_density,
        fine: input.fine_packing_density,
    };
    let mut discrete = None;
    let (rrsb, source) = match (&input.rrsb, &input.sieves_mm, &input.percent_passing) {
        (Some(r), None, None) => (*r, "given".to_string()),
        (None, Some(s), Some(p)) => {
            let g = gradation::Gradation::new(s.clone(), p.clone()).context("the gradation of the packing file")?;
            let fit = gradation::rrsb::fit(&g, &gradation::rrsb::RrsbOptions::default())?;
            let pan = g.finest_mm() / 2.0;
            let classes = sieve_classes(g.sieves_mm(), g.percent_passing(), Some(pan), |d| packing.at(d))?;
            let mix = Mixture::normalised(&classes)?;
            let lm = LinearMixtureOptions { limit_ratio: copts.limit_ratio, v0: copts.v0, ..Default::default() };
            let rep = linear_mixture_model(&mix, &lm)?;
            discrete = Some((rep.vma_pct(), rep.controlling().controlling_size_mm));
            (
                RrsbInput { size_mm: fit.d_r_mm, n: fit.n },
                format!("fitted to the gradation (rms {:.2} points over {} sieves)", fit.rms_residual, fit.n_points),
            )
        }
        _ => {
            return Err(anyhow!(
                "give the distribution either as rrsb = {{ size_mm, n }} or as sieves_mm and percent_passing (not both)"
            ))
        }
    };
    let model = ContinuousModel::new(Rrsb { size_mm: rrsb.size_mm, n: rrsb.n }, packing, copts)?;
    let predictive = model.predictive()?;
    let (calibrated, calibrated_note) = match input.lab_vma_pct {
        Some(v) if !(v.is_finite() && v > 0.0 && v < 100.0) => {
            return Err(anyhow!("lab_vma_pct must be a percentage in (0, 100), got {v}"))
        }
        Some(v) => {
            let grading = Grading::from_cuw_pct_of_luw(input.cuw_pct_of_luw.unwrap_or(100.0));
            match model.calibrated(v / 100.0, grading) {
                Ok(c) => (Some(c), None),
                Err(e) => (None, Some(e.to_string())),
            }
        }
        None => (None, Some("no lab_vma_pct given".into())),
    };
    let cps = calibrated.as_ref().map(|c| c.cps_mm).unwrap_or(predictive.size_mm);
    let ranges = size_ranges(cps, copts.limit_ratio, copts.d_min_mm, copts.d_max_mm)?;
    let mut warnings = Vec::new();
    let dist = Rrsb { size_mm: rrsb.size_mm, n: rrsb.n };
    let inside = dist.passing(copts.d_max_mm) - dist.passing(copts.d_min_mm);
    if inside < 0.5 {
        warnings.push(format!(
            "only {:.1} % of the RRSB distribution (D_m {} mm, n {}) lies in [d_min, d_max] = [{}, {}] mm; the model \
             truncates the rest",
            100.0 * inside,
            rrsb.size_mm,
            rrsb.n,
            copts.d_min_mm,
            copts.d_max_mm
        ));
    }
    if !(copts.d_min_mm..=copts.d_max_mm).contains(&cps) {
        warnings.push(format!(
            "the controlling particle size {cps:.4} mm is outside [d_min, d_max] = [{}, {}] mm",
            copts.d_min_mm, copts.d_max_mm
        ));
    }
    let disruption = disruption_factor(&model, cps, dopts)?;
    let cn = coordination_number(&model, cps, nopts)?;
    Ok(PackingReport {
        name: input.name.clone(),
        rrsb,
        rrsb_source: source,
        vma_pct: 100.0 * predictive.porosity,
        predictive_cps_mm: predictive.size_mm,
        extrapolated: packing_analytic::continuous::extrapolated(&predictive),
        warnings,
        predictive,
        calibrated,
        calibrated_note,
        cps_mm: cps,
        size_ranges: ranges,
        disruption,
        coordination_number: cn,
        discrete_vma_pct: discrete.map(|d| d.0),
        discrete_controlling_size_mm: discrete.map(|d| d.1),
        options: input.options.clone(),
    })
}

/// Parses a packing file's text (`context` names it in errors).
pub fn parse(text: &str, context: &str) -> Result<PackingInput> {
    toml::from_str(text).map_err(|e| anyhow!("{context}: {e}"))
}

/// The report as text.
pub fn report_text(r: &PackingReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Linear-mixture packing model (Yu-Standish, dissertation ch. 2){}",
        match &r.name {
            Some(n) => format!(": {n}"),
            None => String::new(),
        }
    );
    let _ = writeln!(s, "  RRSB          D_m = {:.4} mm, n = {:.4} ({})", r.rrsb.size_mm, r.rrsb.n, r.rrsb_source);
    let _ = writeln!(
        s,
        "  VMA           {:.2} % at the predictive CPS {:.3} mm (max of V^T, Eq 2.14a){}",
        r.vma_pct,
        r.predictive_cps_mm,
        if r.extrapolated { "  [rho0 outside Eq 2.6's fit range]" } else { "" }
    );
    match (&r.calibrated, &r.calibrated_note) {
        (Some(c), _) => {
            let _ = writeln!(
                s,
                "  CPS           calibrated {:.3} mm ({:?}-graded; FCPS {:.3}, CCPS {:.3} mm)",
                c.cps_mm, c.grading, c.fine_cps_mm, c.coarse_cps_mm
            );
        }
        (None, Some(n)) => {
            let _ = writeln!(s, "  CPS           calibrated: none ({n})");
        }
        _ => {}
    }
    let z = &r.size_ranges;
    let range = |r: Option<(f64, f64)>| match r {
        Some((a, b)) => format!("{a:.3}-{b:.3} mm"),
        None => "N/A".into(),
    };
    let _ = writeln!(
        s,
        "  size ranges   at CPS {:.3} mm: MPSR {}, SUMR {}, LUMR {}",
        r.cps_mm,
        range(z.mpsr_mm),
        range(z.sumr_mm),
        range(z.lumr_mm)
    );
    let d = &r.disruption;
    let _ = writeln!(
        s,
        "  DF            {:.3} = V_dp {:.4} / V_v {:.4} ({} reading)",
        d.disruption_factor, d.disruptive_volume, d.mpsr_voids, r.options.void_reading
    );
    let _ = writeln!(
        s,
        "  CN            {:.2} (Suzuki-Oshima, {} neighbours)",
        r.coordination_number, r.options.neighbours
    );
    if let (Some(v), Some(dc)) = (r.discrete_vma_pct, r.discrete_controlling_size_mm) {
        let _ = writeln!(s, "  discrete      VMA {v:.2} % on the sieve fractions (controlling fraction {dc:.3} mm)");
    }
    for w in &r.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
    s
}

/// Runs `aggpack packing`.
pub fn run(args: Args) -> Result<()> {
    let text = crate::files::read_text(std::path::Path::new(&args.file))?;
    let input = parse(&text, &args.file)?;
    let r = analyse(&input).with_context(|| args.file.clone())?;
    if args.json {
        crate::out::json(&r)?;
    } else {
        out!("{}", report_text(&r));
    }
    Ok(())
}

/// The demo's packing and zone section: the demo blend fitted to RRSB, run through the model
/// with the Bailey design's packing densities, and the blend's structure zone.
pub fn demo_section() -> Result<(String, serde_json::Value)> {
    let b = super::demo::demo_blend()?;
    let bailey = b.bailey.as_ref().ok_or_else(|| anyhow!("the demo blend has no Bailey design"))?;
    let input = PackingInput {
        name: Some("demo blend (Vavrik Block 1, 100 % LUW)".into()),
        rrsb: None,
        sieves_mm: Some(b.gradation.sieves_mm().to_vec()),
        percent_passing: Some(b.gradation.percent_passing().to_vec()),
        coarse_packing_density: bailey.coarse_packing_density,
        fine_packing_density: bailey.fine_packing_density,
        split_mm: 2.36,
        lab_vma_pct: Some(16.58),
        cuw_pct_of_luw: Some(100.0),
        options: OptionsInput::default(),
    };
    let r = analyse(&input)?;
    let mut s =
        String::from("== Packing (linear-mixture model; lab VMA 16.58 % of Table 2.2 for the calibrated CPS) ==\n");
    s.push_str(&report_text(&r));
    let design = b.design.as_ref().ok_or_else(|| anyhow!("the demo blend has no Bailey design file"))?;
    let (zone_text, zone) = super::zones::demo_zone(design, bailey)?;
    s.push_str(&zone_text);
    Ok((s, serde_json::json!({ "packing": crate::out::value(&r)?, "zone": zone })))
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../../../fixtures/examples/packing_block1_luw.toml");

    #[test]
    fn example_runs() {
        let r = analyse(&parse(EXAMPLE, "example").unwrap()).unwrap();
        assert!(r.vma_pct > 10.0 && r.vma_pct < 40.0);
        assert!(r.calibrated.is_some());
        assert!(r.disruption.disruption_factor.is_finite() && r.coordination_number.is_finite());
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    }

    /// A distribution mostly outside [d_min, d_max], or a controlling size outside it, is said so.
    #[test]
    fn a_distribution_outside_the_size_range_is_warned_of() {
        let text = "coarse_packing_density = 0.528\nfine_packing_density = 0.703\nrrsb = { size_mm = 1e6, n = 1.0 }";
        let r = analyse(&parse(text, "x").unwrap()).unwrap();
        assert!(r.warnings.iter().any(|w| w.contains("lies in [d_min, d_max]")), "{:?}", r.warnings);
        assert!(report_text(&r).contains("warning: only"));
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let e = parse("coarse_packing_density = 0.5", "x").unwrap_err().to_string();
        assert!(e.contains("fine_packing_density"), "{e}");
        let e =
            parse("coarse_packing_density = 0.5\nfine_packing_density = 0.7\nfoo = 1", "x").unwrap_err().to_string();
        assert!(e.contains("foo"), "{e}");
        let i = parse("coarse_packing_density = 0.5\nfine_packing_density = 0.7", "x").unwrap();
        assert!(analyse(&i).unwrap_err().to_string().contains("rrsb"));
        let i =
            parse("coarse_packing_density = 1.5\nfine_packing_density = 0.7\nrrsb = { size_mm = 4.0, n = 1.0 }", "x")
                .unwrap();
        assert!(format!("{:#}", analyse(&i).unwrap_err()).contains("coarse_packing_density"));
        let i = parse(
            "coarse_packing_density = 0.5\nfine_packing_density = 0.7\nrrsb = { size_mm = 4.0, n = 1.0 \
                }\n[options]\nv0 = \"x\"",
            "x",
        )
        .unwrap();
        assert!(analyse(&i).unwrap_err().to_string().contains("options.v0"));
    }
}
