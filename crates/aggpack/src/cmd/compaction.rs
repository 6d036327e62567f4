//! `aggpack compaction LOG --gmm G --final-gmb G [--nini N --ndes N]`: the indices of a gyratory
//! compactor's height log (`mixdesign::compaction`): initial density, compaction slope, locking points,
//! CEI and TDI. `--plot FILE` (and `aggpack plot compaction LOG -o FILE`) draws %Gmm against log N with
//! the slope fit, Nini/Ndes and the locking point.
//!
//! LOG is CSV with a header naming `gyration` and `height_mm` columns (other columns are ignored, `#`
//! starts a comment), or an `.xlsx` workbook, the way compactors export (first sheet, or `--sheet`; the
//! header row is the first row holding both names). %Gmm(N) = 100 Gmb_final h_final / (h_N Gmm).

use anyhow::{anyhow, bail, Context, Result};
use mixdesign::compaction::{
    AreaRule, CompactionCurve, CompactionParams, CompactionReport, LockingPointRule, SpecimenProperties,
};
use mixdesign::spec::SpecData;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;

/// The font embedded for chart text (the same asset as `aggpack plot`).
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");

/// The log and the analysis options (shared by `compaction` and `plot compaction`).
#[derive(clap::Args, Debug)]
pub struct AnalysisArgs {
    /// Height log: CSV (`gyration,height_mm`; `height_in`, `height_cm`, `height_m` are converted) or a
    /// workbook; `-` reads stdin.
    pub log: String,
    /// Maximum specific gravity of the mix (T 209).
    #[arg(long)]
    pub gmm: f64,
    /// Measured bulk specific gravity after the last logged gyration (T 166).
    #[arg(long)]
    pub final_gmb: Option<f64>,
    /// Specimen mass in g (needed without --final-gmb; gives the T 312 correction factor with it).
    #[arg(long)]
    pub mass: Option<f64>,
    /// Mould diameter in mm.
    #[arg(long, default_value_t = 150.0)]
    pub diameter: f64,
    /// Initial gyration level (default: from --esals, else 8 as in the dissertation's Ch. 4).
    #[arg(long)]
    pub nini: Option<u32>,
    /// Design gyration level (default: from --esals, else 100).
    #[arg(long)]
    pub ndes: Option<u32>,
    /// Maximum gyration level (reported when the log covers it).
    #[arg(long)]
    pub nmax: Option<u32>,
    /// Design traffic in millions of ESALs: Nini/Ndes/Nmax from the specification's table.
    #[arg(long)]
    pub esals: Option<f64>,
    /// Height resolution of the compactor in mm (heights are rounded to it for the locking points).
    #[arg(long, default_value_t = 0.1)]
    pub resolution: f64,
    /// Locking point reported as `locking_point`: original, 3-2-2, 2-1, 2-2, 2-3.
    #[arg(long, default_value = "2-1")]
    pub lp_rule: String,
    /// Baseline of the CEI/TDI areas in %Gmm (0 = whole area under the curve, Bahia et al. 1998).
    #[arg(long, default_value_t = 0.0)]
    pub cei_baseline: f64,
    /// Area rule: trapezoid or log-linear.
    #[arg(long, default_value = "trapezoid")]
    pub area: String,
    /// Worksheet of an xlsx log (default: the first).
    #[arg(long)]
    pub sheet: Option<String>,
}

/// Options of `aggpack compaction`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The log and the analysis.
    #[command(flatten)]
    pub analysis: AnalysisArgs,
    /// Also draw the curve to this file (`.svg` or `.png`).
    #[arg(long)]
    pub plot: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Options of `aggpack plot compaction`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// Output file (`.svg` or `.png`).
    #[arg(short, long)]
    pub output: String,
    /// The analysis options.
    #[command(flatten)]
    pub analysis: AnalysisArgs,
}

/// Reads a height log: (gyrations, heights in mm). `-` reads stdin; a workbook is known by its
/// extension or its content. Rows in messages count from 1 at the first row under the header.
pub fn read_log(path: &str, sheet: Option<&str>) -> Result<(Vec<u32>, Vec<f64>)> {
    let p = std::path::Path::new(path);
    let path = &crate::files::name(p);
    let bytes = crate::files::read_bytes(p)?;
    log_from_bytes(path, bytes, sheet)
}

/// Parses a height log held in memory: (gyrations, heights in mm). `path` names the log in errors; a workbook
/// is known by the extension of `path` or by its content.
pub fn log_from_bytes(path: &str, bytes: Vec<u8>, sheet: Option<&str>) -> Result<(Vec<u32>, Vec<f64>)> {
    let lower = path.to_ascii_lowercase();
    let workbook = [".xlsx", ".xlsm", ".xls", ".ods"].iter().any(|e| lower.ends_with(e))
        || bytes.starts_with(b"PK\x03\x04")
        || bytes.starts_with(&[0xD0, 0xCF, 0x11, 0xE0]);
    let rows: Vec<Vec<String>> = if workbook {
        read_xlsx(path, bytes, sheet)?
    } else {
        if sheet.is_some() {
            bail!("{path}: --sheet given, but this is not a workbook (.xlsx, .xls, .ods)");
        }
        let text = String::from_utf8(bytes).map_err(|_| anyhow!("{path}: neither a CSV text file nor a workbook"))?;
        csv_rows(&text)
    };
    log_from_rows(&rows, path)
}

/// Reads a CSV height log given as text (`context` names it in errors): (gyrations, heights in mm).
pub fn log_from_csv_str(text: &str, context: &str) -> Result<(Vec<u32>, Vec<f64>)> {
    log_from_rows(&csv_rows(text), context)
}

fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|l| l.split(',').map(|c| c.trim().trim_matches('"').to_string()).collect())
        .collect()
}

fn log_from_rows(rows: &[Vec<String>], path: &str) -> Result<(Vec<u32>, Vec<f64>)> {
    let header = rows
        .iter()
        .position(|r| {
            r.iter().any(|c| c.to_ascii_lowercase().contains("gyration"))
                && r.iter().any(|c| c.to_ascii_lowercase().contains("height"))
        })
        .ok_or_else(|| anyhow!("{path}: no header row with a 'gyration' and a 'height_mm' column"))?;
    let gi = rows[header].iter().position(|c| c.to_ascii_lowercase().contains("gyration")).unwrap_or(0);
    let hi = rows[header].iter().position(|c| c.to_ascii_lowercase().contains("height")).unwrap_or(1);
    let hname = rows[header][hi].clone();
    let to_mm = height_unit_mm(&hname).with_context(|| format!("{path}: column \"{hname}\""))?;
    let (mut g, mut h) = (Vec::new(), Vec::new());
    for (k, r) in rows.iter().enumerate().skip(header + 1) {
        if r.iter().all(|c| c.is_empty()) {
            continue;
        }
        let line = k - header;
        let cell = |i: usize| r.get(i).map(|s| s.as_str()).unwrap_or("");
        let gv: f64 = cell(gi)
            .parse()
            .map_err(|_| anyhow!("{path} data row {line} (1-based): gyration \"{}\" is not a number", cell(gi)))?;
        if !(gv >= 0.0 && gv.fract() == 0.0 && gv <= 1e6) {
            bail!("{path} data row {line} (1-based): gyration {gv} is not a whole number in 0..=1000000");
        }
        let hv: f64 = cell(hi)
            .parse()
            .map_err(|_| anyhow!("{path} data row {line} (1-based): {hname} \"{}\" is not a number", cell(hi)))?;
        if !(hv.is_finite() && hv > 0.0 && hv * to_mm <= 1e4) {
            bail!("{path} data row {line} (1-based): {hname} {hv} is not a specimen height (positive, at most 10 m)");
        }
        g.push(gv as u32);
        h.push(hv * to_mm);
    }
    if g.is_empty() {
        bail!("{path}: no data rows after the header");
    }
    Ok((g, h))
}

/// Millimetres per unit of a height column named `height`, `height_mm`, `height_in`, `height (in)`,
/// `height_cm`, `height_m` (no unit: mm, as compactors log); any other unit is refused.
fn height_unit_mm(name: &str) -> Result<f64> {
    let l = name.to_ascii_lowercase();
    let unit = l.split_once("height").map_or("", |(_, u)| u).trim_matches(|c: char| " _()[]-".contains(c));
    Ok(match unit {
        "" | "mm" => 1.0,
        "in" | "inch" | "inches" => 25.4,
        "cm" => 10.0,
        "m" => 1000.0,
        other => bail!("height unit \"{other}\" unknown: name the column height_mm, height_cm, height_m or height_in"),
    })
}

fn read_xlsx(path: &str, bytes: Vec<u8>, sheet: Option<&str>) -> Result<Vec<Vec<String>>> {
    use calamine::{open_workbook_auto_from_rs, Data, Reader};
    let mut wb =
        open_workbook_auto_from_rs(std::io::Cursor::new(bytes)).with_context(|| format!("opening workbook {path}"))?;
    let name = match sheet {
        Some(s) => s.to_string(),
        None => wb.sheet_names().first().cloned().ok_or_else(|| anyhow!("{path}: the workbook has no sheets"))?,
    };
    let range =
        gradation::xlsx::worksheet_cells(&mut wb, &name).map_err(|e| anyhow!("{path}: worksheet \"{name}\": {e}"))?;
    Ok(range
        .rows()
        .map(|r| {
            r.iter()
                .map(|c| match c {
                    Data::Float(f) => format!("{f}"),
                    Data::Int(i) => format!("{i}"),
                    Data::String(s) => s.trim().to_string(),
                    Data::Empty => String::new(),
                    other => other.to_string(),
                })
                .collect()
        })
        .collect())
}

fn params(a: &AnalysisArgs) -> Result<CompactionParams> {
    let (mut nini, mut ndes, mut nmax) = (8, 100, a.nmax);
    if let Some(e) = a.esals {
        let spec = SpecData::default();
        let t = spec.traffic_level(e)?;
        (nini, ndes) = (t.nini, t.ndes);
        nmax = nmax.or(Some(t.nmax));
    }
    match (a.nini, a.ndes) {
        (Some(i), Some(d)) => (nini, ndes) = (i, d),
        (None, None) => {}
        _ => bail!("give both --nini and --ndes (or neither)"),
    }
    let area_rule = match a.area.as_str() {
        "trapezoid" => AreaRule::Trapezoid,
        "log-linear" | "loglinear" => AreaRule::LogLinear,
        other => bail!("unknown --area \"{other}\"; use trapezoid or log-linear"),
    };
    Ok(CompactionParams {
        nini,
        ndes,
        nmax,
        height_resolution_mm: a.resolution,
        locking_point_rule: LockingPointRule::parse(&a.lp_rule)?,
        cei_baseline_pct_gmm: a.cei_baseline,
        area_rule,
        ..Default::default()
    })
}

/// Reads, builds and analyses.
pub fn analyse(a: &AnalysisArgs) -> Result<(CompactionCurve, CompactionReport)> {
    let (g, h) = read_log(&a.log, a.sheet.as_deref())?;
    analyse_log(g, h, a)
}

/// Analyses a height log already read (`a.log` names it in errors; the file is not read again).
pub fn analyse_log(g: Vec<u32>, h: Vec<f64>, a: &AnalysisArgs) -> Result<(CompactionCurve, CompactionReport)> {
    let spec = SpecimenProperties {
        specimen_mass_g: a.mass,
        mould_diameter_mm: a.diameter,
        gmm: a.gmm,
        final_gmb: a.final_gmb,
    };
    let curve = CompactionCurve::from_heights(g, h, &spec).with_context(|| a.log.clone())?;
    let report = curve.analyse(&params(a)?).with_context(|| a.log.clone())?;
    Ok((curve, report))
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map(|x| format!("{x:.2}{unit}")).unwrap_or_else(|| "undefined".into())
}

/// Runs `aggpack compaction`.
pub fn run(args: Args) -> Result<()> {
    let a = &args.analysis;
    let (curve, r) = analyse(a)?;
    crate::out::check_finite(&r).with_context(|| a.log.clone())?;
    if args.plot.as_deref() == Some("-") {
        bail!(
            "--plot -: stdout holds the report; give a file name, or `aggpack plot compaction -o -` for the \
             chart alone"
        );
    }
    if let Some(p) = &args.plot {
        write_plot(p, &a.log, &curve, &r)?;
    }
    if args.json {
        crate::out::json(&r)?;
        return Ok(());
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Compaction curve {} ({} points, gyrations {}..{})",
        a.log,
        curve.gyrations().len(),
        curve.gyrations()[0],
        curve.gyrations()[curve.gyrations().len() - 1]
    );
    let _ = writeln!(s, "  initial density at Nini = {}: {:.2} %Gmm", r.nini, r.initial_density_pct_gmm);
    let _ = writeln!(s, "  %Gmm at Ndes = {}: {:.2}", r.ndes, r.pct_gmm_at_ndes);
    if let Some(m) = r.pct_gmm_at_nmax {
        let _ = writeln!(s, "  %Gmm at Nmax: {m:.2}");
    }
    let _ = writeln!(
        s,
        "  compaction slope (Nini..Ndes, per log10 N): {:.3} (R^2 {:.4}, {} points)",
        r.compaction_slope, r.compaction_slope_r2, r.compaction_slope_points
    );
    if let Some(lp) = &r.locking_points {
        let f = |v: Option<u32>| v.map(|x| x.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            s,
            "  locking points ({} mm): original {}, 3-2-2 {}, 2-1 {}, 2-2 {}, 2-3 {}",
            r.height_resolution_mm,
            f(lp.original),
            f(lp.original_3_2_2),
            f(lp.lp_2_1),
            f(lp.lp_2_2),
            f(lp.lp_2_3)
        );
    }
    let _ = writeln!(
        s,
        "  CEI (Nini to {} %Gmm, baseline {} %Gmm): {}",
        r.cei_limit_pct_gmm,
        r.cei_baseline_pct_gmm,
        opt(r.cei, "")
    );
    let _ = writeln!(s, "  TDI ({} to {} %Gmm): {}", r.cei_limit_pct_gmm, r.tdi_limit_pct_gmm, opt(r.tdi, ""));
    if let Some(c) = r.correction_factor {
        let _ = writeln!(s, "  T 312 correction factor: {c:.4}");
    }
    for w in &r.warnings {
        let _ = writeln!(s, "  note: {w}");
    }
    out!("{s}");
    Ok(())
}

/// Runs `aggpack plot compaction` (one dispatch line in `cmd/plot.rs`).
pub fn run_plot(a: PlotArgs) -> Result<()> {
    let (curve, r) = analyse(&a.analysis)?;
    write_plot(&a.output, &a.analysis.log, &curve, &r)
}

/// Draws %Gmm against log10 N with the slope fit, Nini/Ndes and the locking point.
pub fn write_plot(output: &str, title: &str, curve: &CompactionCurve, r: &CompactionReport) -> Result<()> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let size = (1000, 650);
    crate::files::write_chart(
        std::path::Path::new(output),
        |buf| {
            let root = SVGBackend::with_string(buf, size).into_drawing_area();
            draw(&root, title, curve, r)?;
            root.present().map_err(|e| anyhow!("drawing: {e:?}"))
        },
        |path| {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, title, curve, r)?;
            root.present().map_err(|e| anyhow!("drawing: {e:?}"))
        },
    )
}

/// The chart of [`write_plot`] as SVG text.
pub fn plot_svg(title: &str, curve: &CompactionCurve, r: &CompactionReport) -> Result<String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1000, 650)).into_drawing_area();
        draw(&root, title, curve, r)?;
        root.present().map_err(|e| anyhow!("drawing the compaction chart: {e}"))?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    curve: &CompactionCurve,
    r: &CompactionReport,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing: {x:?}");
    root.fill(&WHITE).map_err(e)?;
    let pts: Vec<(f64, f64)> = curve
        .gyrations()
        .iter()
        .zip(curve.pct_gmm())
        .filter(|(&g, _)| g > 0)
        .map(|(&g, &p)| ((g as f64).log10(), p))
        .collect();
    let xmax = pts.last().map(|p| p.0).unwrap_or(2.0).max(0.1);
    let ymin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min).floor() - 1.0;
    let ymax = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max).ceil().min(100.0) + 1.0;
    let mut chart = ChartBuilder::on(root)
        .caption(format!("Compaction curve: {title}"), ("sans-serif", 22))
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..xmax * 1.02, ymin..ymax)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("gyrations N (log scale)")
        .y_desc("%Gmm")
        .x_label_formatter(&|x| format!("{:.0}", 10f64.powf(*x)))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))
        .map_err(e)?
        .label("measured")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
    let (a, b) = (r.compaction_slope_intercept, r.compaction_slope);
    let (x0, x1) = ((r.nini as f64).log10(), (r.ndes as f64).log10());
    chart
        .draw_series(LineSeries::new(vec![(x0, a + b * x0), (x1, a + b * x1)], RED.stroke_width(2)))
        .map_err(e)?
        .label(format!("slope {b:.2} %Gmm/decade (Nini..Ndes)"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
    for (n, name) in [(r.nini, "Nini"), (r.ndes, "Ndes")] {
        let x = (n as f64).log10();
        chart.draw_series(LineSeries::new(vec![(x, ymin), (x, ymax)], BLACK.mix(0.4))).map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(format!("{name} = {n}"), (x, ymax - 0.8), ("sans-serif", 14))))
            .map_err(e)?;
    }
    if let Some(lp) = r.locking_point {
        let x = (lp as f64).log10();
        let y = curve.pct_gmm_at(lp, "locking point").map(|v| v.0).unwrap_or(ymin);
        chart
            .draw_series(std::iter::once(Circle::new((x, y), 6, GREEN.filled())))
            .map_err(e)?
            .label(format!("locking point ({}) N = {lp}", r.locking_point_rule))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// The demo section: the predicted compactability of the demo mixture (Tables 4.10 and 4.13 models,
/// corrected Eq 4.14) from its gradation parameters.
pub fn demo_section() -> Result<(String, serde_json::Value)> {
    let (_, report) = super::demo::gradation_section()?;
    let rdpi = report.rdpi.ok_or_else(|| anyhow!("demo mixture has no RDPI: {:?}", report.notes))?;
    let rr = report.rrsb.as_ref().ok_or_else(|| anyhow!("demo mixture has no RRSB fit: {:?}", report.notes))?;
    let g = mixdesign::models::GradationParams { rdpi, dr_mm: rr.dr_mm, n: rr.n };
    let c = mixdesign::models::predict_compactability(&g)?;
    let mut s = String::new();
    let _ = writeln!(s, "== Predicted compactability (dissertation Tables 4.10, 4.13, Eq 4.14 corrected) ==");
    let _ = writeln!(s, "  gradation parameters: RDPI {:.2}, d_r {:.3} mm, n {:.3}", g.rdpi, g.dr_mm, g.n);
    let _ = writeln!(
        s,
        "  normalised initial density: {:.3} without filler, {:.3} with filler",
        c.id_norm_no_filler, c.id_norm_with_filler
    );
    let _ = writeln!(
        s,
        "  normalised compaction slope: {:.3} without filler, {:.3} with filler",
        c.cs_norm_no_filler, c.cs_norm_with_filler
    );
    let _ = writeln!(
        s,
        "  Eq 4.14 balance CS_norm - ID_norm: {:+.3} ({})",
        c.eq_4_14_balance,
        if c.eq_4_14_balance > 0.0 {
            "skeleton-dominated: stronger structure, harder to compact"
        } else {
            "packing-dominated: compacts easily, weaker skeleton"
        }
    );
    if c.extrapolated {
        let _ = writeln!(
            s,
            "  note: outside the range the models were fitted on (Table 4.8): an extrapolation; 0..1 \
            is the dissertation's 15-mixture range"
        );
    }
    let json = serde_json::json!({ "gradation_params": crate::out::value(&g)?, "prediction": crate::out::value(&c)? });
    Ok((s, json))
}
