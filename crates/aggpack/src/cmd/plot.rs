//! `aggpack plot gradation FILE -o chart.svg|png`: the 0.45-power gradation chart as engineers
//! expect it (x = sieve^0.45 with sieve labels, y = % passing), with the maximum density line,
//! the AASHTO M 323 control points as box markers, optionally the Superpave restricted zone of the
//! gradation's NMAS (`--restricted-zone`, a shaded band), and optional stockpile overlays.

use super::gradation::{read_gradation_file, read_gradation_sheet, AnalysisArgs};
use anyhow::{anyhow, Result};
use gradation::report::GradationReport;
use gradation::superpave::{ControlPointTable, NmasControlPoints};
use gradation::Gradation;
use plotters::coord::Shift;
use plotters::prelude::*;
use units_and_materials::sieves::{standard_sieve_near, trim_mm};

/// The font embedded for chart text (DejaVu Sans subset; see `assets/README.md`).
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");

/// Options of `aggpack plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// What to plot.
    #[command(subcommand)]
    pub what: What,
}

/// Plot kinds.
#[derive(clap::Subcommand, Debug)]
pub enum What {
    /// The 0.45-power gradation chart of a gradation file.
    Gradation(GradationArgs),
    /// %Gmm against log N of a gyratory log, with the slope fit, Nini/Ndes and the locking point.
    Compaction(super::compaction::PlotArgs),
    /// Packing density and zone boundaries against the fine fraction (Figure 3.12).
    Zones(super::zones::PlotArgs),
}

/// Options of `aggpack plot gradation`.
#[derive(clap::Args, Debug)]
pub struct GradationArgs {
    /// Gradation file (TOML, CSV or a workbook: see `aggpack gradation --help`).
    pub file: String,
    /// Worksheet of a workbook (default: the first).
    #[arg(long)]
    pub sheet: Option<String>,
    /// Output file, `.svg` or `.png` (`-`: SVG on stdout; an existing file needs --force).
    #[arg(short, long)]
    pub output: String,
    /// Further gradations to overlay (e.g. the stockpiles of a blend).
    #[arg(long)]
    pub overlay: Vec<String>,
    /// Chart title (default: the gradation's name or file name).
    #[arg(long)]
    pub title: Option<String>,
    /// Shade the Superpave restricted zone for the gradation's NMAS (pre-2002 M 323; the shipped
    /// table `crates/gradation/data/superpave_restricted_zone.toml`).
    #[arg(long)]
    pub restricted_zone: bool,
    /// Analysis options (NMAS rule, MDL anchor, control points).
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

/// Runs `aggpack plot`.
pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Compaction(a) => super::compaction::run_plot(a),
        What::Gradation(a) => {
            let f = read_gradation_sheet(&a.file, a.sheet.as_deref())?;
            let mut overlays = Vec::new();
            for o in &a.overlay {
                let g = read_gradation_file(o)?;
                overlays.push((g.name.clone().unwrap_or_else(|| o.clone()), g.gradation));
            }
            let title = a.title.clone().or(f.name.clone()).unwrap_or_else(|| a.file.clone());
            let report = GradationReport::build(&f.gradation, f.name.clone(), &a.analysis.options()?)?;
            let cp = report
                .control_points_nmas_mm
                .and_then(|n| a.analysis.options().ok().and_then(|o| o.control_points.for_nmas(n).cloned()));
            let zone = if a.restricted_zone {
                let z =
                    report.nmas_mm.and_then(|n| ControlPointTable::superpave_restricted_zone().for_nmas(n).cloned());
                if z.is_none() {
                    eprintln!(
                        "note: no Superpave restricted zone for NMAS {} (the table covers 9.5-37.5 mm); drawn without",
                        report.nmas_mm.map(|n| format!("{n} mm")).unwrap_or_else(|| "undefined".into())
                    );
                }
                z
            } else {
                None
            };
            let marks = Marks { control: cp.as_ref(), restricted_zone: zone.as_ref() };
            write_chart(&a.output, &title, &f.gradation, &overlays, &report, marks)
        }
        What::Zones(a) => super::zones::run_plot(a),
    }
}

fn short_label(size_mm: f64) -> String {
    match standard_sieve_near(size_mm) {
        Some(s) if s.us_name.starts_with('#') => s.us_name.to_string(),
        Some(s) => s.us_name.replace(" in", "\""),
        None => trim_mm(size_mm),
    }
}

/// Specification marks drawn on the chart: M 323 control points and the restricted zone.
#[derive(Clone, Copy, Default)]
pub struct Marks<'a> {
    /// Control points (boxes).
    pub control: Option<&'a NmasControlPoints>,
    /// Restricted zone (a shaded band between its bounds).
    pub restricted_zone: Option<&'a NmasControlPoints>,
}

/// Writes the chart to `.svg` or `.png` (chosen by the extension; `-`: SVG on stdout).
pub fn write_chart(
    output: &str,
    title: &str,
    g: &Gradation,
    overlays: &[(String, Gradation)],
    report: &GradationReport,
    marks: Marks<'_>,
) -> Result<()> {
    // A second registration (in tests running in one process) is harmless.
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let size = (1100, 700);
    crate::files::write_chart(
        std::path::Path::new(output),
        |buf| {
            let root = SVGBackend::with_string(buf, size).into_drawing_area();
            draw(&root, title, g, overlays, report, marks)?;
            root.present().map_err(|e| anyhow!("drawing: {e:?}"))
        },
        |path| {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, title, g, overlays, report, marks)?;
            root.present().map_err(|e| anyhow!("drawing: {e:?}"))
        },
    )
}

/// The chart of [`write_chart`] as SVG text.
pub fn chart_svg(
    title: &str,
    g: &Gradation,
    overlays: &[(String, Gradation)],
    report: &GradationReport,
    marks: Marks<'_>,
) -> Result<String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1100, 700)).into_drawing_area();
        draw(&root, title, g, overlays, report, marks)?;
        root.present().map_err(|e| anyhow!("drawing the gradation chart: {e:?}"))?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    g: &Gradation,
    overlays: &[(String, Gradation)],
    report: &GradationReport,
    marks: Marks<'_>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the chart: {e:?}");
    root.fill(&WHITE).map_err(e)?;
    let t = |d: f64| d.powf(0.45);
    let mut sieves: Vec<f64> = g.sieves_mm().to_vec();
    for (_, o) in overlays {
        sieves.extend_from_slice(o.sieves_mm());
    }
    for c in [marks.control, marks.restricted_zone].into_iter().flatten() {
        sieves.extend(c.points.iter().map(|p| p.sieve_mm));
    }
    if let Some(a) = report.mdl_anchor_mm {
        sieves.push(a);
    }
    sieves.sort_by(|a, b| b.total_cmp(a));
    sieves.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let xmax = t(sieves[0]) * 1.03;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{title}: 0.45-power gradation chart"), ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..xmax, 0.0..100.0)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("sieve size (x = d^0.45)")
        .y_desc("percent passing")
        .x_labels(0)
        .disable_x_mesh()
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    // Sieve grid lines and labels at x = d^0.45 (the engineer's 0.45-power axis).
    for &s in &sieves {
        chart.draw_series(LineSeries::new(vec![(t(s), 0.0), (t(s), 100.0)], RGBColor(220, 220, 220))).map_err(e)?;
        let (px, py) = chart.backend_coord(&(t(s), 0.0));
        root.draw(&Text::new(short_label(s), (px - 12, py + 8), ("sans-serif", 13).into_font())).map_err(e)?;
    }
    if let Some(z) = marks.restricted_zone {
        let poly: Vec<(f64, f64)> = z.polygon().into_iter().map(|(d, p)| (t(d), p)).collect();
        let fill = RGBColor(255, 140, 0);
        chart
            .draw_series(std::iter::once(Polygon::new(poly.clone(), fill.mix(0.35).filled())))
            .map_err(e)?
            .label(format!("Superpave restricted zone (NMAS {} mm; removed from M 323 in 2002)", trim_mm(z.nmas_mm)))
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], fill.mix(0.35).filled()));
        let mut outline = poly;
        outline.push(outline[0]);
        chart.draw_series(std::iter::once(PathElement::new(outline, fill.stroke_width(1)))).map_err(e)?;
    }
    if let Some(a) = report.mdl_anchor_mm {
        chart
            .draw_series(LineSeries::new(vec![(0.0, 0.0), (t(a), 100.0)], BLACK.stroke_width(2)))
            .map_err(e)?
            .label(format!("maximum density line (to {} mm)", trim_mm(a)))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    }
    if let Some(c) = marks.control {
        let w = xmax * 0.008;
        let boxes: Vec<_> = c
            .points
            .iter()
            .map(|p| {
                // The admissible band: a max-only point (<= 90) allows 0 to 90, a min-only one its minimum to 100.
                let (lo, hi) = (p.min.unwrap_or(0.0), p.max.unwrap_or(100.0));
                Rectangle::new(
                    [(t(p.sieve_mm) - w, lo.max(0.0)), (t(p.sieve_mm) + w, hi.min(100.0))],
                    RED.stroke_width(2),
                )
            })
            .collect();
        chart
            .draw_series(boxes)
            .map_err(e)?
            .label(format!("AASHTO M 323 control points (NMAS {} mm)", trim_mm(c.nmas_mm)))
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], RED.stroke_width(2)));
    }
    let palette = [BLUE, GREEN, MAGENTA, CYAN, RGBColor(200, 120, 0)];
    for (k, (name, o)) in overlays.iter().enumerate() {
        let col = palette[(k + 1) % palette.len()];
        let pts: Vec<(f64, f64)> = o.sieves_mm().iter().zip(o.percent_passing()).map(|(&s, &p)| (t(s), p)).collect();
        chart
            .draw_series(LineSeries::new(pts, col.stroke_width(1)))
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(1)));
    }
    let pts: Vec<(f64, f64)> = g.sieves_mm().iter().zip(g.percent_passing()).map(|(&s, &p)| (t(s), p)).collect();
    chart
        .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(3)))
        .map_err(e)?
        .label(report.name.clone().unwrap_or_else(|| "gradation".into()))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, BLUE.filled()))).map_err(e)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    Ok(())
}
