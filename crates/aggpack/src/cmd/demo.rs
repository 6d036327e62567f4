//! `aggpack demo` (and `aggpack` with no arguments): the main job on the embedded default
//! mixture, the Vavrik Block 1 mixture at 100 % of the coarse loose unit weight (dissertation
//! Table 2.1 stockpiles CA medium + FA medium), blended by the Bailey method with 5 % mineral
//! filler, followed by its full gradation report. Later crates append one section each.

use super::blend::{bailey_from_str, blend_text, Blended};
use anyhow::Result;
use gradation::report::{GradationReport, ReportOptions};
use std::fmt::Write as _;
use std::time::Instant;

/// The embedded default input (the same file as `fixtures/examples/bailey_block1_luw.toml`).
pub const DEFAULT_DESIGN_TOML: &str = include_str!("../../../../fixtures/examples/bailey_block1_luw.toml");

/// Options of the demo.
#[derive(clap::Args, Default)]
pub struct Args {
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The demo mixture: the Bailey blend of the embedded design (for other crates' demo sections:
/// `super::demo::demo_blend()?.gradation`).
pub fn demo_blend() -> Result<Blended> {
    bailey_from_str(DEFAULT_DESIGN_TOML, "embedded demo design (bailey_block1_luw.toml)", None, None)
}

/// The gradation section of the demo: blend, volumetrics and the full gradation report.
pub fn gradation_section() -> Result<(String, GradationReport)> {
    let b = demo_blend()?;
    let report =
        GradationReport::build(&b.gradation, Some("Vavrik Block 1 at 100 % LUW".into()), &ReportOptions::default())?;
    let mut s = String::new();
    let _ = writeln!(s, "== Gradation: Vavrik Block 1 (CA medium + FA medium), CUW = 100 % LUW, 5 % filler ==");
    s.push_str(&blend_text(&b, &report));
    Ok((s, report))
}

/// The demo's text sections and its JSON document (docs/json/demo.md).
pub fn demo() -> Result<(Vec<String>, serde_json::Value)> {
    let b = demo_blend()?;
    let (text, report) = gradation_section()?;
    let (compaction_text, compactability) = super::compaction::demo_section()?;
    let (packing_text, packing) = super::packing::demo_section()?;
    let (shapes_text, shapes) = super::shapes::demo_section()?;
    let (voronoi_text, voronoi) = super::voronoi::demo_section()?;
    let (sgc_text, sgc) = super::sgc::demo_section()?;
    let blend = serde_json::json!({
        "method": b.method,
        "proportions": crate::out::value(&super::blend::NamedShares(&b.proportions))?,
        "bailey": crate::out::value(&b.bailey)?,
    });
    let json = serde_json::json!({
        "blend": blend,
        "gradation": crate::out::value(&report)?,
        "compactability": compactability,
        "packing": packing["packing"],
        "zone": packing["zone"],
        "shapes": shapes,
        "voronoi": voronoi,
        "compaction_simulation": sgc,
    });
    Ok((vec![text, compaction_text, packing_text, shapes_text, voronoi_text, sgc_text], json))
}

/// Runs the demo.
pub fn run(args: Args) -> Result<()> {
    let t0 = Instant::now();
    let (sections, json) = demo()?;
    if args.json {
        crate::out::json(&json)?;
    } else {
        for s in &sections {
            outln!("{s}");
        }
        outln!("(demo ran in {:.3} s)", t0.elapsed().as_secs_f64());
    }
    Ok(())
}
