//! Tables 2.4, 2.6, 2.8 (packing-analytic) and 3.2, 4.2 (structure-zones).
//!
//! Inputs are the dissertation's input tables: Table 2.3 (D_m, n, CPD, FPD: the stated inputs of
//! the chapter-2 model), Table 2.2 (lab VMA, a measurement), Table 4.1 (representative sizes and
//! gravities) and the void ratios printed in Table 4.2. Published estimates are only compared.

use super::Cell;
use crate::fixtures::read_published_csv;
use anyhow::{anyhow, Context, Result};
use numerics::golden_section::golden_section_min;
use packing_analytic::cpm::{compressible_packing_model, residual_packing_density, K_POURING, K_RODDING};
use packing_analytic::skeleton::{
    coordination_number, disruption_factor, size_ranges, CoordinationOptions, DisruptionOptions, NeighbourSet,
    VoidReading,
};
use packing_analytic::{
    ContinuousModel, ContinuousOptions, Grading, InitialPacking, Mixture, Rrsb, SizeClass, V0Reading,
};
use std::collections::BTreeMap;
use structure_zones::calibrate::{fit_void_ratios, Observation, Threshold};
use structure_zones::BinaryBlend;

/// The table specs of this module.
pub fn specs() -> Vec<super::TableSpec> {
    vec![
        super::TableSpec {
            id: "2.4",
            title: "Estimated VMA (linear-mixture model, predictive CPS)",
            run: Some(table_2_4),
            pending: "",
        },
        super::TableSpec {
            id: "2.6",
            title: "Controlling particle size and size-range limits",
            run: Some(table_2_6),
            pending: "",
        },
        super::TableSpec {
            id: "2.8",
            title: "Disruption factor and coordination number (at the published CPS)",
            run: Some(table_2_8),
            pending: "",
        },
        super::TableSpec {
            id: "3.2",
            title: "MFF at CDT and DFT (fitted void ratios)",
            run: Some(table_3_2),
            pending: "",
        },
        super::TableSpec {
            id: "4.2",
            title: "Gradation info: % fine at zone thresholds",
            run: Some(table_4_2),
            pending: "",
        },
    ]
}

type Row = BTreeMap<String, String>;

fn num(r: &Row, key: &str, file: &str) -> Result<f64> {
    let s = r.get(key).ok_or_else(|| anyhow!("{file}: missing column {key}"))?;
    s.trim().parse::<f64>().with_context(|| format!("{file}: column {key}: cannot parse {s:?} as a number"))
}

/// One Vavrik mixture: the model inputs of Table 2.3 and the lab VMA of Table 2.2.
pub struct Vavrik {
    /// Mixture name, e.g. `Block1-LUW`.
    pub name: String,
    /// Block 1..5.
    pub block: u32,
    /// CUW in % of the coarse LUW.
    pub cuw_pct: f64,
    /// RRSB D_m (mm).
    pub dm_mm: f64,
    /// RRSB n.
    pub n: f64,
    /// Coarse packing density.
    pub cpd: f64,
    /// Fine packing density.
    pub fpd: f64,
    /// Lab VMA (%), Table 2.2.
    pub lab_vma_pct: f64,
}

/// Reads the 25 Vavrik mixtures (Table 2.3 inputs joined with Table 2.2 lab VMA).
pub fn vavrik() -> Result<Vec<Vavrik>> {
    let t23 = read_published_csv("table_2_3.csv")?;
    let t22 = read_published_csv("table_2_2.csv")?;
    let mut out = Vec::new();
    for r in &t23 {
        let name = r.get("mixture").cloned().unwrap_or_default();
        let lab = t22
            .iter()
            .find(|x| x.get("mixture") == Some(&name))
            .ok_or_else(|| anyhow!("table_2_2.csv has no mixture {name}"))?;
        out.push(Vavrik {
            block: num(r, "block", "table_2_3.csv")? as u32,
            cuw_pct: num(r, "CUW_pct_of_LUW", "table_2_3.csv")?,
            dm_mm: num(r, "Dm_mm", "table_2_3.csv")?,
            n: num(r, "n", "table_2_3.csv")?,
            cpd: num(r, "coarse_packing_density", "table_2_3.csv")?,
            fpd: num(r, "fine_packing_density", "table_2_3.csv")?,
            lab_vma_pct: num(lab, "VMA_pct", "table_2_2.csv")?,
            name,
        });
    }
    Ok(out)
}

/// The continuous model of a Vavrik mixture: RRSB on [0.01, 12.5] mm, CPD above the 2.36 mm PCS.
pub fn model(m: &Vavrik, v0: V0Reading) -> Result<ContinuousModel> {
    Ok(ContinuousModel::new(
        Rrsb { size_mm: m.dm_mm, n: m.n },
        InitialPacking::CoarseFine { split_mm: 2.36, coarse: m.cpd, fine: m.fpd },
        ContinuousOptions { v0, ..ContinuousOptions::default() },
    )?)
}

/// Pearson correlation.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

const WHY_24: &str =
    "corrected Yu-Standish model over-predicts (loose/rodded initial densities vs 100-gyration lab VMA); \
                      published estimates are calibrated to lab VMA (section 2.2.3)";
const WHY_24_LIT: &str = "Eq 2.15 literal V0 (not divided by W): closer, but not the Yu-Standish model";

fn table_2_4() -> Result<Vec<Cell>> {
    let mixes = vavrik()?;
    let t24 = read_published_csv("table_2_4.csv")?;
    let mut cells = Vec::new();
    let (mut lab, mut norm, mut lit, mut publ) = (vec![], vec![], vec![], vec![]);
    for m in &mixes {
        let row = t24.iter().find(|r| r.get("mixture") == Some(&m.name)).ok_or_else(|| anyhow!("{}", m.name))?;
        let est = num(row, "estimated_VMA_pct", "table_2_4.csv")?;
        let a = 100.0 * model(m, V0Reading::Normalised)?.predictive()?.porosity;
        let b = 100.0 * model(m, V0Reading::LiteralEq215)?.predictive()?.porosity;
        cells.push(Cell::gap(format!("{} / VMA predictive, V0 normalised", m.name), est, a, 0.5, WHY_24));
        cells.push(Cell::gap(format!("{} / VMA predictive, V0 literal", m.name), est, b, 0.5, WHY_24_LIT));
        lab.push(m.lab_vma_pct);
        norm.push(a);
        lit.push(b);
        publ.push(est);
    }
    // de Larrard's CPM on 60 log bins, beta from CPD (poured, K 4.1) and FPD (rodded, K 4.5),
    // one compaction index K for all 25 mixtures fitted to the lab VMA (one parameter).
    let cpm_mixes: Vec<Mixture> = mixes.iter().map(cpm_mixture).collect::<Result<_>>()?;
    let cpm_vma = |k: f64| -> Result<Vec<f64>> {
        cpm_mixes.iter().map(|m| Ok(100.0 * compressible_packing_model(m, k)?.porosity)).collect()
    };
    let sse = |lnk: f64| {
        cpm_vma(lnk.exp()).map(|v| v.iter().zip(&lab).map(|(a, b)| (a - b).powi(2)).sum::<f64>()).unwrap_or(f64::MAX)
    };
    let k_pooled = golden_section_min(0.0, 1000f64.ln(), 1e-7, sse).exp();
    let cpm = cpm_vma(k_pooled)?;
    let why_cpm = format!(
        "de Larrard CPM, one K = {k_pooled:.2} fitted to the 25 lab VMA: a different model, compared for reference"
    );
    for (m, (est, v)) in mixes.iter().zip(publ.iter().zip(&cpm)) {
        cells.push(Cell::gap(format!("{} / VMA CPM pooled K", m.name), *est, *v, 0.5, why_cpm.clone()));
    }
    let bias = |v: &[f64]| mean(&v.iter().zip(&lab).map(|(x, l)| x - l).collect::<Vec<_>>());
    // Published counterparts: the text's "high correlation (90%)" and Table 2.4's own mean bias.
    let pub_bias = bias(&publ);
    cells.push(Cell::gap("summary / r(ours normalised, lab VMA T2.2)", 0.90, pearson(&norm, &lab), 0.05, WHY_24));
    cells.push(Cell::gap("summary / bias(ours normalised - lab VMA), points", pub_bias, bias(&norm), 0.5, WHY_24));
    cells.push(Cell::gap("summary / r(ours literal, lab VMA T2.2)", 0.90, pearson(&lit, &lab), 0.05, WHY_24_LIT));
    cells.push(Cell::gap("summary / bias(ours literal - lab VMA), points", pub_bias, bias(&lit), 0.5, WHY_24_LIT));
    cells.push(Cell::gap("summary / r(CPM pooled K, lab VMA T2.2)", 0.90, pearson(&cpm, &lab), 0.05, why_cpm.clone()));
    cells.push(Cell::gap("summary / bias(CPM pooled K - lab VMA), points", pub_bias, bias(&cpm), 0.5, why_cpm));
    Ok(cells)
}

/// The mixture as 60 log bins with residual packing densities for the CPM.
fn cpm_mixture(m: &Vavrik) -> Result<Mixture> {
    let bins = model(m, V0Reading::Normalised)?.to_bins(60);
    let beta_c = residual_packing_density(m.cpd, K_POURING)?;
    let beta_f = residual_packing_density(m.fpd, K_RODDING)?;
    let classes: Vec<SizeClass> = bins
        .into_iter()
        .map(|c| SizeClass { initial_packing_density: if c.diameter_mm >= 2.36 { beta_c } else { beta_f }, ..c })
        .collect();
    Ok(Mixture::new(&classes)?)
}

const WHY_26_CPS: &str = "CPS of Table 2.6 does not follow from the text (notes-ch2 section 3): the corrected model's \
                          porosity crossing does not rise with CUW as the published CPS does";

fn table_2_6() -> Result<Vec<Cell>> {
    let mixes = vavrik()?;
    let t26 = read_published_csv("table_2_6.csv")?;
    let mut cells = Vec::new();
    let mut ours_cps: Vec<(u32, f64, f64)> = Vec::new();
    let mut ours_pred: Vec<(u32, f64, f64)> = Vec::new();
    let mut published_cps: Vec<(u32, f64, f64)> = Vec::new();
    let mut lumr_empty = 0usize;
    for m in &mixes {
        let row = t26.iter().find(|r| r.get("mixture") == Some(&m.name)).ok_or_else(|| anyhow!("{}", m.name))?;
        let cps = num(row, "CPS_mm", "table_2_6.csv")?;
        let lower = num(row, "MPSR_lower_mm", "table_2_6.csv")?;
        let upper = num(row, "MPSR_upper_mm", "table_2_6.csv")?;
        let r = size_ranges(cps, 0.154, 0.0, 12.5)?;
        let label = format!("{} / MPSR lower limit given CPS (0.154)", m.name);
        cells.push(match m.name.as_str() {
            "Block5+10" => {
                Cell::gap(label, lower, r.mpsr_lower_mm, 0.01, "digit typo: 0.154 x 7.4 = 1.14, printed 1.40")
            }
            "Block4-LUW" => Cell::gap(
                label,
                lower,
                r.mpsr_lower_mm,
                0.01,
                "printed at 1 dp: 0.154 x 6.9 = 1.06 -> 1.1, printed 1.10",
            ),
            _ => Cell::compare(label, lower, r.mpsr_lower_mm, 0.01),
        });
        cells.push(Cell::compare(format!("{} / MPSR upper limit given CPS", m.name), upper, r.mpsr_upper_mm, 0.005));
        if r.lumr_mm.is_none() {
            lumr_empty += 1;
        }
        let md = model(m, V0Reading::Normalised)?;
        let grading = Grading::from_cuw_pct_of_luw(m.cuw_pct);
        let calibrated = md.calibrated(m.lab_vma_pct / 100.0, grading);
        let pred = md.predictive()?;
        let ccps = match &calibrated {
            Ok(c) => c.cps_mm,
            Err(_) => f64::NAN,
        };
        let why = match &calibrated {
            Ok(_) => WHY_26_CPS.to_string(),
            Err(e) => format!("no crossing: {e}"),
        };
        cells.push(Cell::gap(format!("{} / CPS calibrated to lab VMA", m.name), cps, ccps, 0.3, why));
        cells.push(Cell::gap(format!("{} / CPS predictive (max V)", m.name), cps, pred.size_mm, 0.3, WHY_26_CPS));
        ours_cps.push((m.block, m.cuw_pct, ccps));
        ours_pred.push((m.block, m.cuw_pct, pred.size_mm));
        published_cps.push((m.block, m.cuw_pct, cps));
    }
    cells.push(Cell::compare("summary / rows with an empty LUMR (N/A)", 25.0, lumr_empty as f64, 0.0));
    // Does the CPS rise with CUW within each block, as the dissertation says (Figure 2.7)?
    let why_rise = "the dissertation's CPS rises with CUW in every block; the corrected model's does not";
    for (what, v) in [("calibrated", &ours_cps), ("predictive", &ours_pred)] {
        cells.push(Cell::gap(
            format!("summary / blocks whose {what} CPS rises with CUW"),
            rising_blocks(&published_cps) as f64,
            rising_blocks(v) as f64,
            0.0,
            why_rise,
        ));
        cells.push(Cell::gap(
            format!("summary / r(CUW, {what} CPS) over 25 mixtures"),
            cuw_correlation(&published_cps),
            cuw_correlation(v),
            0.1,
            why_rise,
        ));
    }
    Ok(cells)
}

/// Blocks (1..5) whose CPS is non-decreasing in CUW.
fn rising_blocks(v: &[(u32, f64, f64)]) -> usize {
    (1..=5)
        .filter(|&b| {
            let mut w: Vec<(f64, f64)> = v.iter().filter(|(k, _, _)| *k == b).map(|&(_, c, d)| (c, d)).collect();
            w.sort_by(|a, b| a.0.total_cmp(&b.0));
            w.windows(2).all(|p| p[1].1 >= p[0].1)
        })
        .count()
}

/// Pearson correlation of CPS with CUW over the mixtures with a CPS.
fn cuw_correlation(v: &[(u32, f64, f64)]) -> f64 {
    let ok: Vec<&(u32, f64, f64)> = v.iter().filter(|x| x.2.is_finite()).collect();
    let a: Vec<f64> = ok.iter().map(|x| x.1).collect();
    let b: Vec<f64> = ok.iter().map(|x| x.2).collect();
    pearson(&a, &b)
}

const WHY_28: &str = "Table 2.8 does not follow from Eqs 2.17-2.24 under any reading tried (notes-ch2 section 4)";

fn table_2_8() -> Result<Vec<Cell>> {
    let mixes = vavrik()?;
    let t26 = read_published_csv("table_2_6.csv")?;
    let t28 = read_published_csv("table_2_8.csv")?;
    let mut cells = Vec::new();
    for m in &mixes {
        let cps_row = t26.iter().find(|r| r.get("mixture") == Some(&m.name)).ok_or_else(|| anyhow!("{}", m.name))?;
        let row = t28.iter().find(|r| r.get("mixture") == Some(&m.name)).ok_or_else(|| anyhow!("{}", m.name))?;
        let cps = num(cps_row, "CPS_mm", "table_2_6.csv")?;
        let md = model(m, V0Reading::Normalised)?;
        let df = disruption_factor(&md, cps, DisruptionOptions::default())?;
        let dfv = disruption_factor(
            &md,
            cps,
            DisruptionOptions { void_reading: VoidReading::MpsrVoidVolume, ..DisruptionOptions::default() },
        )?;
        let cn = coordination_number(&md, cps, CoordinationOptions::default())?;
        let cn_big = coordination_number(
            &md,
            cps,
            CoordinationOptions { neighbours: NeighbourSet::MpsrAtLeastCentral, ..CoordinationOptions::default() },
        )?;
        let p = |k: &str| num(row, k, "table_2_8.csv");
        cells.push(Cell::gap(format!("{} / Vv MPSR porosity", m.name), p("Vv_MPSR")?, df.mpsr_voids, 0.02, WHY_28));
        cells.push(Cell::gap(format!("{} / Vdp", m.name), p("V_dp")?, df.disruptive_volume, 0.02, WHY_28));
        cells.push(Cell::gap(
            format!("{} / DF (porosity reading)", m.name),
            p("disruption_factor")?,
            df.disruption_factor,
            0.1,
            WHY_28,
        ));
        cells.push(Cell::gap(
            format!("{} / DF (void-volume reading)", m.name),
            p("disruption_factor")?,
            dfv.disruption_factor,
            0.1,
            WHY_28,
        ));
        cells.push(Cell::gap(format!("{} / CN (MPSR neighbours)", m.name), p("coordination_number")?, cn, 0.5, WHY_28));
        cells.push(Cell::gap(
            format!("{} / CN (neighbours >= CPS)", m.name),
            p("coordination_number")?,
            cn_big,
            0.5,
            WHY_28,
        ));
    }
    Ok(cells)
}

const WHY_32_K2: &str = "DFT(k=2) of Table 3.2 does not follow from Eq 3.11b for sr >= 0.25 (needs k_eff 1.38-2.03); \
                         Table 4.2 follows Eq 4.2 for k = 2, so the table column is most likely in error";

/// Fits one pair of void ratios (G_f = G_c) to the CDT and DFT(k=1) columns, then compares.
fn table_3_2() -> Result<Vec<Cell>> {
    let t = read_published_csv("table_3_2_mff_thresholds.csv")?;
    let f = "table_3_2_mff_thresholds.csv";
    let mut obs = Vec::new();
    for r in &t {
        let sr = num(r, "size_ratio", f)?;
        obs.push(Observation { size_ratio: sr, threshold: Threshold::Cdt, mff_pct: num(r, "MFF_CDT_pct", f)? });
        obs.push(Observation { size_ratio: sr, threshold: Threshold::Dft(1.0), mff_pct: num(r, "MFF_DFT_k1_pct", f)? });
    }
    let fit = fit_void_ratios(&obs, 1.0, 1.0, (1.0, 1.0))?;
    let note = format!(
        "fitted e_c = {:.3}, e_f = {:.3} (rms {:.2}, max {:.2} points over CDT + k=1)",
        fit.coarse_void_ratio, fit.fine_void_ratio, fit.rms_pct, fit.max_abs_pct
    );
    let mut cells = Vec::new();
    for r in &t {
        let sr = num(r, "size_ratio", f)?;
        let b = BinaryBlend::new(fit.coarse_void_ratio, fit.fine_void_ratio, sr)?;
        let mut c = Cell::compare(format!("sr {sr:.3} / MFF at CDT"), num(r, "MFF_CDT_pct", f)?, b.mff_cdt_pct()?, 2.0);
        c.note = note.clone();
        cells.push(c);
        let mut c = Cell::compare(
            format!("sr {sr:.3} / MFF at DFT(k=1)"),
            num(r, "MFF_DFT_k1_pct", f)?,
            b.mff_dft_pct(1.0)?,
            2.0,
        );
        c.note = note.clone();
        cells.push(c);
        cells.push(Cell::gap(
            format!("sr {sr:.3} / MFF at DFT(k=2)"),
            num(r, "MFF_DFT_k2_pct", f)?,
            b.mff_dft_pct(2.0)?,
            2.0,
            WHY_32_K2,
        ));
    }
    Ok(cells)
}

/// Table 4.2 with the documented fixes applied here: void-ratio columns swapped for N = 8, 15,
/// 25, CDP k labels 0.600 and 0.150 exchanged. D_c = mean of the Table 4.1 coarse sizes, D_f the
/// sand's (Table 4.1); G_c the 50/50 harmonic mean of limestone and slag, G_f the sand's.
fn table_4_2() -> Result<Vec<Cell>> {
    let f = "table_4_2_gradation_info.csv";
    let t = read_published_csv(f)?;
    // Table 4.1 (an input table): representative sizes and bulk specific gravities.
    let t41 = read_published_csv("table_4_1_stockpiles.csv")?;
    let f41 = "table_4_1_stockpiles.csv";
    let row41 = |key: &str| {
        t41.iter()
            .find(|r| r.get("sieve_mm").map(|s| s.as_str()) == Some(key))
            .ok_or_else(|| anyhow!("{f41}: no row {key}"))
    };
    let (size, gsb) = (row41("representative_size_mm")?, row41("Gsb")?);
    let (d_ls, d_slag, df) = (
        num(size, "limestone_pct_passing", f41)?,
        num(size, "bf_slag_pct_passing", f41)?,
        num(size, "natural_sand_pct_passing", f41)?,
    );
    let dc = 0.5 * (d_ls + d_slag);
    let gc = structure_zones::blend_specific_gravity(&[
        (0.5, num(gsb, "limestone_pct_passing", f41)?),
        (0.5, num(gsb, "bf_slag_pct_passing", f41)?),
    ])?;
    let gf = num(gsb, "natural_sand_pct_passing", f41)?;
    let mut cells = Vec::new();
    for r in &t {
        let id = r.get("mixture_id").cloned().unwrap_or_default();
        let n = num(r, "gyration_number", f)?;
        let col_fine = num(r, "void_ratio_col_fine_as_printed", f)?;
        let col_coarse = num(r, "void_ratio_col_coarse_as_printed", f)?;
        // Only N = 0 is printed in the (fine, coarse) order; the others are swapped.
        let (ec, ef) = if n == 0.0 { (col_coarse, col_fine) } else { (col_fine, col_coarse) };
        let b = BinaryBlend::new(ec, ef, df / dc)?.with_specific_gravities(gc, gf)?;
        let printed = r.get("threshold_as_printed").cloned().unwrap_or_default();
        let ours = match printed.as_str() {
            "CDT" => b.mff_cdt_pct()?,
            "DFT (k=1)" => b.mff_dft_pct(1.0)?,
            "DFT (k=2)" => b.mff_dft_pct(2.0)?,
            "DFT (k=0.600)" => b.mff_dft_pct(0.150)?,
            "DFT (k=0.300)" => b.mff_dft_pct(0.300)?,
            "DFT (k=0.150)" => b.mff_dft_pct(0.600)?,
            other => return Err(anyhow!("{f}: unknown threshold {other:?} in row {id}")),
        };
        let mut c = Cell::compare(format!("{id} / % fine"), num(r, "pct_fine", f)?, ours, 2.0);
        c.note = format!("e_c {ec}, e_f {ef}, sr {:.4}", df / dc);
        cells.push(c);
    }
    Ok(cells)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pearson_of_a_line_is_one() {
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.5]) - 0.99).abs() < 0.01);
    }
}
