//! `aggpack zones`: CDT/DFT thresholds and the structure zone of a coarse/fine pair (chapter 3).
//!
//! The pair is given directly (`--coarse-void-ratio E --fine-void-ratio E --size-ratio SR`) or
//! through stockpile gradation files (`--coarse-stockpile FILE --fine-stockpile FILE`), whose
//! representative sizes (RRSB d_r, section 3.5) give the size ratio and whose bulk specific
//! gravities give G_c, G_f unless `--gsb-coarse`/`--gsb-fine` are given. `--k K` adds DFT(k),
//! `--mff PCT` classifies a blend, `--plot FILE.svg|png` draws packing density and zone boundaries
//! against the fine fraction (Figure 3.12; also `aggpack plot zones`).

use anyhow::{anyhow, bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use structure_zones::{BinaryBlend, StockpilePair, Thresholds, Zone};

const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans-subset.ttf");

/// The coarse/fine pair and the thresholds asked for (shared by `zones` and `plot zones`).
#[derive(clap::Args, Debug, Clone)]
pub struct PairArgs {
    /// Void ratio of the coarse material alone, e_c.
    #[arg(long)]
    pub coarse_void_ratio: f64,
    /// Void ratio of the fine material alone, e_f.
    #[arg(long)]
    pub fine_void_ratio: f64,
    /// Size ratio D_f / D_c (or give the two stockpile files).
    #[arg(long)]
    pub size_ratio: Option<f64>,
    /// Coarse stockpile gradation file (TOML or CSV): representative size by RRSB.
    #[arg(long)]
    pub coarse_stockpile: Option<String>,
    /// Fine stockpile gradation file.
    #[arg(long)]
    pub fine_stockpile: Option<String>,
    /// Bulk specific gravity of the coarse material (default: from the file, else equal to the fine's).
    #[arg(long)]
    pub gsb_coarse: Option<f64>,
    /// Bulk specific gravity of the fine material.
    #[arg(long)]
    pub gsb_fine: Option<f64>,
    /// Also compute DFT(k) for this k >= 0.
    #[arg(long)]
    pub k: Option<f64>,
    /// Classify a blend with this mass of fine fraction (%).
    #[arg(long)]
    pub mff: Option<f64>,
}

/// Options of `aggpack zones`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The pair.
    #[command(flatten)]
    pub pair: PairArgs,
    /// Write the zone chart (packing density and boundaries vs fine fraction) to FILE.svg|png.
    #[arg(long)]
    pub plot: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Options of `aggpack plot zones` (the same pair, the output file required).
#[derive(clap::Args, Debug, Clone)]
pub struct PlotArgs {
    /// The pair.
    #[command(flatten)]
    pub pair: PairArgs,
    /// Output file, `.svg` or `.png`.
    #[arg(short, long)]
    pub output: String,
}

/// The JSON report.
#[derive(Debug, Serialize)]
pub struct ZonesReport {
    /// e_c.
    pub coarse_void_ratio: f64,
    /// e_f.
    pub fine_void_ratio: f64,
    /// D_f / D_c.
    pub size_ratio: f64,
    /// Representative size D_c of the coarse stockpile (RRSB d_r), when from stockpile files.
    pub coarse_representative_mm: Option<f64>,
    /// Representative size D_f of the fine stockpile, when from stockpile files.
    pub fine_representative_mm: Option<f64>,
    /// G_sb coarse.
    pub gsb_coarse: f64,
    /// G_sb fine.
    pub gsb_fine: f64,
    /// CN_c (Eq 3.6).
    pub cn_c: f64,
    /// SRF used.
    pub srf: f64,
    /// SRF clamped to 0 below sr = 0.0671.
    pub srf_clamped: bool,
    /// VFF at CDT (%).
    pub vff_cdt_pct: f64,
    /// MFF at CDT (%).
    pub mff_cdt_pct: f64,
    /// MFF at DFT(k=1) (%).
    pub mff_dft_k1_pct: f64,
    /// MFF at DFT(k=2) (%).
    pub mff_dft_k2_pct: f64,
    /// The k of `--k`.
    pub k: Option<f64>,
    /// MFF at DFT(k) (%), with `--k`.
    pub mff_dft_k_pct: Option<f64>,
    /// The blend's MFF, with `--mff`.
    pub mff_pct: Option<f64>,
    /// Its zone (CP, CDP, FDP, FP).
    pub zone: Option<String>,
    /// The k at which its MFF is the dense-fine threshold (none below DFT(k=0)).
    pub k_at_mff: Option<f64>,
}

fn stockpile(path: &str) -> Result<(f64, Option<f64>)> {
    let f = super::gradation::read_gradation_file(path)?;
    let d = gradation::representative_size_mm(&f.gradation, &Default::default())
        .with_context(|| format!("{path}: representative size"))?;
    Ok((d, f.bulk_specific_gravity))
}

/// Builds the blend from the arguments.
pub fn blend_from(a: &PairArgs) -> Result<(BinaryBlend, Option<(f64, f64)>)> {
    let (sr, reps, gc_file, gf_file) = match (a.size_ratio, &a.coarse_stockpile, &a.fine_stockpile) {
        (Some(sr), None, None) if sr > 1.0 && sr.is_finite() => bail!(
            "--size-ratio {sr}: the size ratio is D_f / D_c, at most 1; {:.4} would be the ratio the other way round",
            1.0 / sr
        ),
        (Some(sr), None, None) => (sr, None, None, None),
        (None, Some(c), Some(f)) => {
            let (dc, gc) = stockpile(c)?;
            let (df, gf) = stockpile(f)?;
            if dc < df {
                bail!(
                    "the coarse stockpile {c} has a representative size of {dc:.3} mm, smaller than the fine \
                     stockpile {f}'s {df:.3} mm: are --coarse-stockpile and --fine-stockpile swapped?"
                );
            }
            let pair = StockpilePair { coarse_representative_mm: dc, fine_representative_mm: df };
            (pair.size_ratio()?, Some((dc, df)), gc, gf)
        }
        _ => bail!("give either --size-ratio or both --coarse-stockpile and --fine-stockpile"),
    };
    let gc = a.gsb_coarse.or(gc_file);
    let gf = a.gsb_fine.or(gf_file);
    let (gc, gf) = match (gc, gf) {
        (Some(c), Some(f)) => (c, f),
        (None, None) => (1.0, 1.0),
        (Some(_), None) => {
            bail!("--gsb-coarse given without --gsb-fine (or a fine stockpile with bulk_specific_gravity)")
        }
        (None, Some(_)) => {
            bail!("--gsb-fine given without --gsb-coarse (or a coarse stockpile with bulk_specific_gravity)")
        }
    };
    let b = BinaryBlend::new(a.coarse_void_ratio, a.fine_void_ratio, sr)?.with_specific_gravities(gc, gf)?;
    Ok((b, reps))
}

/// Computes the report.
pub fn report(a: &PairArgs) -> Result<(ZonesReport, BinaryBlend, Thresholds)> {
    let (b, reps) = blend_from(a)?;
    let t = b.thresholds()?;
    let mff_k = a.k.map(|k| b.mff_dft_pct(k)).transpose().context("--k")?;
    if let (Some(k), Some(m)) = (a.k, mff_k) {
        if !m.is_finite() {
            bail!("--k {k}: MFF at DFT(k) is {m}; give a k the threshold can be computed for");
        }
    }
    let zone = a.mff.map(|m| b.zone(m)).transpose()?;
    let k_at = a.mff.and_then(|m| b.k_at(m).ok());
    let r = ZonesReport {
        coarse_void_ratio: b.coarse_void_ratio,
        fine_void_ratio: b.fine_void_ratio,
        size_ratio: b.size_ratio,
        coarse_representative_mm: reps.map(|r| r.0),
        fine_representative_mm: reps.map(|r| r.1),
        gsb_coarse: b.gsb_coarse,
        gsb_fine: b.gsb_fine,
        cn_c: t.coarse_cn,
        srf: t.srf,
        srf_clamped: t.srf_clamped,
        vff_cdt_pct: t.vff_cdt_pct,
        mff_cdt_pct: t.mff_cdt_pct,
        mff_dft_k1_pct: t.mff_dft_k1_pct,
        mff_dft_k2_pct: t.mff_dft_k2_pct,
        k: a.k,
        mff_dft_k_pct: mff_k,
        mff_pct: a.mff,
        zone: zone.map(|z| z.abbreviation().to_string()),
        k_at_mff: k_at,
    };
    crate::out::check_finite(&r)?;
    Ok((r, b, t))
}

fn text(r: &ZonesReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "Binary structure zones (dissertation ch. 3)");
    let _ = writeln!(
        s,
        "  e_c {:.3}, e_f {:.3}, sr {:.4}{}, G_c {:.3}, G_f {:.3}",
        r.coarse_void_ratio,
        r.fine_void_ratio,
        r.size_ratio,
        match (r.coarse_representative_mm, r.fine_representative_mm) {
            (Some(c), Some(f)) => format!(" (D_c {c:.3} mm, D_f {f:.3} mm)"),
            _ => String::new(),
        },
        r.gsb_coarse,
        r.gsb_fine
    );
    let _ = writeln!(
        s,
        "  CN_c {:.2}, SRF {:.4}{}",
        r.cn_c,
        r.srf,
        if r.srf_clamped { " (clamped to 0: sr below 0.0671)" } else { "" }
    );
    let _ = writeln!(s, "  MFF at CDT       {:6.2} %   (CP up to here)", r.mff_cdt_pct);
    let _ = writeln!(s, "  MFF at DFT(k=1)  {:6.2} %   (CDP up to here)", r.mff_dft_k1_pct);
    let _ = writeln!(s, "  MFF at DFT(k=2)  {:6.2} %   (FDP up to here, FP beyond)", r.mff_dft_k2_pct);
    if let (Some(k), Some(m)) = (r.k, r.mff_dft_k_pct) {
        let _ = writeln!(s, "  MFF at DFT(k={k})  {m:6.2} %");
    }
    if let (Some(m), Some(z)) = (r.mff_pct, &r.zone) {
        let _ = writeln!(
            s,
            "  blend at {m:.2} % fine: zone {z}{}",
            match r.k_at_mff {
                Some(k) => format!(" (DFT k = {k:.3})"),
                None => String::new(),
            }
        );
    }
    s
}

/// Runs `aggpack zones`.
pub fn run(a: Args) -> Result<()> {
    if a.plot.as_deref() == Some("-") {
        bail!("--plot -: stdout holds the report; give a file name, or `aggpack plot zones -o -` for the chart alone");
    }
    let (r, b, t) = report(&a.pair)?;
    if let Some(p) = &a.plot {
        write_plot(p, &b, &t, a.pair.mff)?;
    }
    if a.json {
        crate::out::json(&r)?;
    } else {
        out!("{}", text(&r));
    }
    Ok(())
}

/// Runs `aggpack plot zones`.
pub fn run_plot(a: PlotArgs) -> Result<()> {
    let (_, b, t) = report(&a.pair)?;
    write_plot(&a.output, &b, &t, a.pair.mff)
}

/// Writes the zone chart (Figure 3.12): the packing density of the size-ratio -> 0 limit
/// against the mass of fine fraction, with the CDT, DFT(1), DFT(2) boundaries and zone names.
pub fn write_plot(output: &str, b: &BinaryBlend, t: &Thresholds, mff: Option<f64>) -> Result<()> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let size = (1000, 650);
    crate::files::write_chart(
        std::path::Path::new(output),
        |buf| {
            let root = SVGBackend::with_string(buf, size).into_drawing_area();
            draw(&root, b, t, mff)?;
            root.present().map_err(|e| anyhow!("drawing: {e:?}"))
        },
        |path| {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, b, t, mff)?;
            root.present().map_err(|e| anyhow!("drawing: {e:?}"))
        },
    )
}

/// The chart of [`write_plot`] as SVG text.
pub fn plot_svg(b: &BinaryBlend, t: &Thresholds, mff: Option<f64>) -> Result<String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (1000, 650)).into_drawing_area();
        draw(&root, b, t, mff)?;
        root.present().map_err(|e| anyhow!("drawing the zone chart: {e:?}"))?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    b: &BinaryBlend,
    t: &Thresholds,
    mff: Option<f64>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing the zone chart: {e:?}");
    root.fill(&WHITE).map_err(e)?;
    let curve: Vec<(f64, f64)> =
        (0..=200).map(|i| i as f64 / 2.0).map(|m| (m, b.limit_packing_density(m).unwrap_or(f64::NAN))).collect();
    let ymin = curve.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let ymax = curve.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let (y0, y1) = ((ymin - 0.05).max(0.0), (ymax + 0.05).min(1.0));
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "Structure zones: e_c {:.2}, e_f {:.2}, sr {:.3}",
                b.coarse_void_ratio, b.fine_void_ratio, b.size_ratio
            ),
            ("sans-serif", 24),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..100f64, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("mass of fine fraction (%)")
        .y_desc("packing density (size-ratio -> 0 limit)")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    chart.draw_series(LineSeries::new(curve, BLUE.stroke_width(2))).map_err(e)?;
    let bounds = [(t.mff_cdt_pct, "CDT"), (t.mff_dft_k1_pct, "DFT k=1"), (t.mff_dft_k2_pct, "DFT k=2")];
    for (x, name) in bounds {
        chart.draw_series(LineSeries::new(vec![(x, y0), (x, y1)], RED.stroke_width(2))).map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{name} {x:.1} %"),
                (x + 0.5, y1 - 0.01),
                ("sans-serif", 15),
            )))
            .map_err(e)?;
    }
    let mids = [
        (0.5 * t.mff_cdt_pct, Zone::CoarsePack),
        (0.5 * (t.mff_cdt_pct + t.mff_dft_k1_pct), Zone::CoarseDensePack),
        (0.5 * (t.mff_dft_k1_pct + t.mff_dft_k2_pct), Zone::FineDensePack),
        (0.5 * (t.mff_dft_k2_pct + 100.0), Zone::FinePack),
    ];
    for (x, z) in mids {
        chart
            .draw_series(std::iter::once(Text::new(z.abbreviation(), (x - 1.5, y0 + 0.02), ("sans-serif", 20))))
            .map_err(e)?;
    }
    if let Some(m) = mff {
        let y = b.limit_packing_density(m)?;
        chart.draw_series(std::iter::once(Circle::new((m, y), 6, BLACK.filled()))).map_err(e)?;
    }
    Ok(())
}

/// The structure zone of a Bailey design: its coarse and fine groups as a binary pair, void ratios from
/// the design's packing densities (e = 1/phi - 1), representative sizes by RRSB (section 3.5) of each
/// group's gradation (its stockpiles blended by their mass in the design), bulk specific gravities of
/// the groups (mass-weighted harmonic means), and the zone of the blend's fine fraction (fine + filler).
pub fn bailey_zones(
    design: &gradation::io::BaileyDesignFile,
    bailey: &gradation::bailey::BaileyBlend,
) -> Result<(ZonesReport, BinaryBlend, Thresholds)> {
    let masses: Vec<f64> = bailey.stockpile_mass_pct.iter().map(|(_, m)| *m).collect();
    let nc = design.coarse.len();
    let group = |files: &[(gradation::io::GradationFile, f64)], m: &[f64], what: &str| -> Result<(f64, f64)> {
        let total: f64 = m.iter().sum();
        if files.len() != m.len() || total.is_nan() || total <= 0.0 {
            bail!("the {what} group of the Bailey design has no mass in the blend");
        }
        let pct: Vec<f64> = m.iter().map(|x| 100.0 * x / total).collect();
        let parts: Vec<(&gradation::Gradation, f64)> =
            files.iter().zip(&pct).map(|((f, _), &w)| (&f.gradation, w)).collect();
        // A group of one stockpile is that stockpile (no blending round-off).
        let g = match files {
            [(f, _)] => f.gradation.clone(),
            _ => gradation::blend(&parts).with_context(|| format!("{what} group of the Bailey design"))?,
        };
        let d = gradation::representative_size_mm(&g, &Default::default())
            .with_context(|| format!("{what} group of the Bailey design: representative size"))?;
        let mut gw = Vec::new();
        for ((f, _), &w) in files.iter().zip(&pct) {
            let gsb = f
                .bulk_specific_gravity
                .ok_or_else(|| anyhow!("a {what} stockpile of the Bailey design has no bulk_specific_gravity"))?;
            gw.push((w, gsb));
        }
        let gsb = match gw[..] {
            [(_, g)] => g,
            _ => gradation::blend_specific_gravity(&gw)?,
        };
        Ok((d, gsb))
    };
    let (dc, gc) = group(&design.coarse, &masses[..nc.min(masses.len())], "coarse")?;
    let (df, gf) =
        group(&design.fine, &masses[nc.min(masses.len())..(nc + design.fine.len()).min(masses.len())], "fine")?;
    let ec = 1.0 / bailey.coarse_packing_density - 1.0;
    let ef = 1.0 / bailey.fine_packing_density - 1.0;
    let sr = StockpilePair { coarse_representative_mm: dc, fine_representative_mm: df }.size_ratio()?;
    let a = PairArgs {
        coarse_void_ratio: ec,
        fine_void_ratio: ef,
        size_ratio: Some(sr),
        coarse_stockpile: None,
        fine_stockpile: None,
        gsb_coarse: Some(gc),
        gsb_fine: Some(gf),
        k: None,
        mff: Some(bailey.fine_pct + bailey.filler_pct),
    };
    let (mut r, b, t) = report(&a)?;
    r.coarse_representative_mm = Some(dc);
    r.fine_representative_mm = Some(df);
    Ok((r, b, t))
}

/// The demo's zone lines and report: the demo stockpiles (CA medium, FA medium) as a binary pair
/// ([`bailey_zones`]).
pub fn demo_zone(
    design: &gradation::io::BaileyDesignFile,
    bailey: &gradation::bailey::BaileyBlend,
) -> Result<(String, serde_json::Value)> {
    let (r, b, t) = bailey_zones(design, bailey)?;
    let mff = bailey.fine_pct + bailey.filler_pct;
    let z = b.zone(mff)?;
    let (dc, df) = (r.coarse_representative_mm.unwrap_or(f64::NAN), r.fine_representative_mm.unwrap_or(f64::NAN));
    let (ec, ef) = (r.coarse_void_ratio, r.fine_void_ratio);
    let mut s = String::from("== Structure zone (binary model of ch. 3 on the demo stockpiles) ==\n");
    let _ = writeln!(
        s,
        "  D_c {dc:.3} mm, D_f {df:.3} mm (sr {:.4}); e_c {ec:.3}, e_f {ef:.3} from the packing densities",
        b.size_ratio
    );
    let _ = writeln!(
        s,
        "  MFF at CDT {:.1} %, DFT(k=1) {:.1} %, DFT(k=2) {:.1} %; the blend has {mff:.1} % fine: {z}",
        t.mff_cdt_pct, t.mff_dft_k1_pct, t.mff_dft_k2_pct
    );
    Ok((s, crate::out::value(&r)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> PairArgs {
        PairArgs {
            coarse_void_ratio: 0.69,
            fine_void_ratio: 0.42,
            size_ratio: Some(0.1435),
            coarse_stockpile: None,
            fine_stockpile: None,
            gsb_coarse: Some(2.556),
            gsb_fine: Some(2.612),
            k: Some(0.3),
            mff: Some(40.0),
        }
    }

    #[test]
    fn report_has_the_keys() {
        let (r, _, _) = report(&args()).unwrap();
        let v = serde_json::to_value(&r).unwrap();
        for k in ["mff_cdt_pct", "mff_dft_k1_pct", "mff_dft_k2_pct", "mff_dft_k_pct", "zone"] {
            assert!(v.get(k).is_some(), "missing {k}");
        }
        assert_eq!(r.zone.as_deref(), Some("CDP"));
    }

    #[test]
    fn bad_arguments() {
        let mut a = args();
        a.size_ratio = None;
        assert!(report(&a).is_err());
        let mut a = args();
        a.gsb_fine = None;
        assert!(report(&a).unwrap_err().to_string().contains("gsb"));
        let mut a = args();
        a.size_ratio = Some(0.999);
        a.coarse_void_ratio = 0.6;
        assert!(format!("{:#}", report(&a).unwrap_err()).contains("CDT is undefined"));
    }

    #[test]
    fn plot_writes_svg() {
        let dir = std::env::temp_dir().join(format!("aggpack-zones-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("zones.svg");
        let (_, b, t) = report(&args()).unwrap();
        write_plot(p.to_str().unwrap(), &b, &t, Some(40.0)).unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains("<svg") && s.contains("CDT"));
        assert!(write_plot("x.pdf", &b, &t, None).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
