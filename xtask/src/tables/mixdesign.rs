//! Tables of the `mixdesign` crate: the chapter-2 regression refits (2.5, 2.7, 2.9, 2.10), the
//! filler/binder loop (4.4), the compaction models refitted from the tabulated data (4.10, 4.13), Eq 4.14's
//! root (4.14-root), the SOM classes (4.11) and the inverted Box-Cox models (5.5).
//!
//! Inputs are the dissertation's data tables (lab measurements and the Table 4.8 gradation parameters);
//! the printed statistics are only compared. Where a printed value does not follow from the tabulated
//! data the cell is a GAP with the reason (notes-ch2 section 5, notes-ch3-5).

use super::{Cell, TableSpec};
use crate::fixtures::read_published_csv;
use anyhow::{anyhow, Context, Result};
use mixdesign::design_loop::{first_estimate, DesignTargets, TrialSpecimen};
use mixdesign::models::{
    eq_4_14, eq_4_14_coefficients, Eq414Reading, GradationParams, TABLE_5_5_ANGULARITY, TABLE_5_5_FORM,
};
use mixdesign::stats::{min_max_normalise, ols, OlsFit, Som, SomParams};
use std::collections::BTreeMap;

type Row = BTreeMap<String, String>;

/// The table specs of this module.
pub fn specs() -> Vec<TableSpec> {
    vec![
        TableSpec {
            id: "2.5-refit",
            title: "Lab VMA on estimated VMA (refit on Table 2.4)",
            run: Some(t_2_5),
            pending: "",
        },
        TableSpec { id: "2.7-refit", title: "CPS on coarse packing density (refit)", run: Some(t_2_7), pending: "" },
        TableSpec {
            id: "2.9-refit",
            title: "Accumulated strain on DF and CN (ANOVA refit)",
            run: Some(t_2_9),
            pending: "",
        },
        TableSpec { id: "2.10-refit", title: "CPS on compaction slope (ANOVA refit)", run: Some(t_2_10), pending: "" },
        TableSpec { id: "4.4", title: "Filler and binder design loop (Eqs 4.3-4.9)", run: Some(t_4_4), pending: "" },
        TableSpec { id: "4.10", title: "Compaction models without filler (refit)", run: Some(t_4_10), pending: "" },
        TableSpec { id: "4.11", title: "SOM classes of the compaction parameters", run: Some(t_4_11), pending: "" },
        TableSpec { id: "4.13", title: "Compaction models with filler (refit)", run: Some(t_4_13), pending: "" },
        TableSpec {
            id: "4.14-root",
            title: "Eq 4.14 (corrected) and its root between CDP k",
            run: Some(t_4_14),
            pending: "",
        },
        TableSpec { id: "5.5", title: "Shape regressions (inverted Box-Cox forms)", run: Some(t_5_5), pending: "" },
    ]
}

fn num(r: &Row, key: &str) -> Result<f64> {
    let s = r.get(key).ok_or_else(|| anyhow!("column {key} missing"))?;
    let s = s.trim().trim_start_matches('<').trim();
    s.parse::<f64>().with_context(|| format!("column {key}: \"{s}\" is not a number"))
}

fn by_key<'a>(rows: &'a [Row], key: &str, value: &str) -> Result<&'a Row> {
    rows.iter()
        .find(|r| r.get(key).map(|v| v == value).unwrap_or(false))
        .ok_or_else(|| anyhow!("no row {key} = {value}"))
}

fn sample_sd(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Table 2.5: lab VMA ~ estimated VMA of Table 2.4.
fn t_2_5() -> Result<Vec<Cell>> {
    let t24 = read_published_csv("table_2_4.csv")?;
    let lab: Vec<f64> = t24.iter().map(|r| num(r, "lab_VMA_pct")).collect::<Result<_>>()?;
    let est: Vec<f64> = t24.iter().map(|r| num(r, "estimated_VMA_pct")).collect::<Result<_>>()?;
    let fit = ols(&["estimated_VMA"], std::slice::from_ref(&est), &lab)?;
    let reg = read_published_csv("table_2_5_regression.csv")?;
    let desc = read_published_csv("table_2_5_descriptive.csv")?;
    let why = "printed statistics are of another set of estimates (Table 2.5's est. VMA mean 17.3 vs Table 2.4's \
        15.80; notes-ch2 s5)";
    let mut c = vec![
        Cell::gap(
            "intercept",
            num(by_key(&reg, "variable", "Intercept")?, "parameter")?,
            fit.coefficients[0].estimate,
            0.1,
            why,
        ),
        Cell::gap(
            "slope",
            num(by_key(&reg, "variable", "estimated_VMA_pct")?, "parameter")?,
            fit.coefficients[1].estimate,
            0.02,
            why,
        ),
        Cell::gap("R^2", num(&reg[0], "R_square")?, fit.r2, 0.02, why),
    ];
    for (var, data, is_lab) in [("lab_VMA_pct", &lab, true), ("estimated_VMA_pct", &est, false)] {
        let r = by_key(&desc, "variable", var)?;
        let n = data.len() as f64;
        let stats = [
            ("mean", data.iter().sum::<f64>() / n, 0.05),
            ("std_dev", sample_sd(data), 0.005),
            ("sum", data.iter().sum::<f64>(), 0.005),
            ("minimum", data.iter().cloned().fold(f64::INFINITY, f64::min), 0.005),
            ("maximum", data.iter().cloned().fold(f64::NEG_INFINITY, f64::max), 0.005),
        ];
        for (k, ours, tol) in stats {
            let label = format!("{var} / {k}");
            let p = num(r, k)?;
            c.push(if is_lab { Cell::compare(label, p, ours, tol) } else { Cell::gap(label, p, ours, tol, why) });
        }
    }
    Ok(c)
}

/// Table 2.7: CPS (Table 2.6) ~ coarse packing density (Table 2.3).
fn t_2_7() -> Result<Vec<Cell>> {
    let t23 = read_published_csv("table_2_3.csv")?;
    let t26 = read_published_csv("table_2_6.csv")?;
    let mut x = Vec::new();
    let mut y = Vec::new();
    for r in &t26 {
        let m = r.get("mixture").ok_or_else(|| anyhow!("mixture column"))?;
        x.push(num(by_key(&t23, "mixture", m)?, "coarse_packing_density")?);
        y.push(num(r, "CPS_mm")?);
    }
    let fit = ols(&["CPD"], &[x], &y)?;
    let p = &read_published_csv("table_2_7.csv")?[0];
    Ok(vec![
        Cell::compare("intercept", num(p, "intercept")?, fit.coefficients[0].estimate, 0.02),
        Cell::compare("slope (per unit CPD)", num(p, "slope")?, fit.coefficients[1].estimate, 0.005),
        Cell::compare("F", num(p, "F_value")?, fit.anova.f_value, 0.05),
        Cell::compare(
            "Pr > t below 0.0001 (1 = yes)",
            1.0,
            if fit.coefficients[1].p_value < 1e-4 { 1.0 } else { 0.0 },
            0.0,
        ),
        Cell::gap("R^2", num(p, "R_square")?, fit.r2, 0.01, "the printed F (67.27, 23 df) itself implies R^2 = 0.745"),
    ])
}

/// Table 2.9: accumulated strain (Table 2.2) ~ DF + CN (Table 2.8).
fn t_2_9() -> Result<Vec<Cell>> {
    let t22 = read_published_csv("table_2_2.csv")?;
    let t28 = read_published_csv("table_2_8.csv")?;
    let (mut df, mut cn, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for r in &t22 {
        let s = r.get("accumulated_strain_pct").map(|s| s.trim()).unwrap_or("");
        if s.is_empty() {
            continue; // Block1-10 strain is missing in the source.
        }
        let m = r.get("mixture").ok_or_else(|| anyhow!("mixture column"))?;
        let r8 = by_key(&t28, "mixture", m)?;
        df.push(num(r8, "disruption_factor")?);
        cn.push(num(r8, "coordination_number")?);
        y.push(s.parse::<f64>()?);
    }
    let fit = ols(&["DF", "CN"], &[df, cn], &y)?;
    let an = &read_published_csv("table_2_9_anova.csv")?[0];
    let pa = read_published_csv("table_2_9_parameters.csv")?;
    let why = "printed statistics inconsistent with themselves (MS and F imply SSE 1.34-1.41 and R^2 0.82, not 0.62; \
        notes-ch2 s5)";
    let mut c = Vec::new();
    for (name, j) in [("Intercept", 0), ("DF_disruption_factor", 1), ("CN_coordination_number", 2)] {
        let r = by_key(&pa, "variable", name)?;
        c.push(Cell::gap(format!("{name} / estimate"), num(r, "parameter")?, fit.coefficients[j].estimate, 0.05, why));
        c.push(Cell::gap(
            format!("{name} / std error"),
            num(r, "standard_error")?,
            fit.coefficients[j].std_error,
            0.02,
            why,
        ));
    }
    c.push(Cell::gap("model SS", num(an, "sum_of_squares")?, fit.anova.model_ss, 0.05, why));
    c.push(Cell::gap("F", num(an, "F_value")?, fit.anova.f_value, 0.5, why));
    c.push(Cell::gap("R^2", num(an, "R_square")?, fit.r2, 0.02, why));
    c.push(Cell::compare("observations (Block1-10 strain missing)", 24.0, fit.n as f64, 0.0));
    Ok(c)
}

/// Table 2.10: CPS (Table 2.6) ~ compaction slope (Table 2.2).
fn t_2_10() -> Result<Vec<Cell>> {
    let t22 = read_published_csv("table_2_2.csv")?;
    let t26 = read_published_csv("table_2_6.csv")?;
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for r in &t26 {
        let m = r.get("mixture").ok_or_else(|| anyhow!("mixture column"))?;
        x.push(num(by_key(&t22, "mixture", m)?, "compaction_slope")?);
        y.push(num(r, "CPS_mm")?);
    }
    let fit = ols(&["CS"], &[x], &y)?;
    let an = &read_published_csv("table_2_10_anova.csv")?[0];
    let pa = read_published_csv("table_2_10_parameters.csv")?;
    let why = "printed SS and F imply SST 73.96 while the Table 2.6 CPS have SST 112.78 (notes-ch2 s5)";
    let ri = by_key(&pa, "variable_as_printed", "Intercept")?;
    let rs = by_key(&pa, "variable_as_printed", "Compaction Slope")?;
    Ok(vec![
        Cell::gap("intercept", num(ri, "parameter")?, fit.coefficients[0].estimate, 0.1, why),
        Cell::gap("slope", num(rs, "parameter")?, fit.coefficients[1].estimate, 0.02, why),
        Cell::gap("intercept std error", num(ri, "standard_error")?, fit.coefficients[0].std_error, 0.05, why),
        Cell::gap("slope std error", num(rs, "standard_error")?, fit.coefficients[1].std_error, 0.01, why),
        Cell::gap("model SS", num(an, "sum_of_squares")?, fit.anova.model_ss, 0.5, why),
        Cell::gap("F", num(an, "F_value")?, fit.anova.f_value, 0.5, why),
        Cell::gap("R^2", num(an, "R_square")?, fit.r2, 0.01, why),
        Cell::compare("total SS of the Table 2.6 CPS", 112.78, fit.anova.total_ss, 0.01),
    ])
}

/// Table 4.4 from Table 4.3 (Eqs 4.3-4.9, Eq 4.7 corrected).
fn t_4_4() -> Result<Vec<Cell>> {
    let t43 = read_published_csv("table_4_3_initial_volumetrics.csv")?;
    let t44 = read_published_csv("table_4_4_filler_binder.csv")?;
    let targets = DesignTargets::default();
    let mut c = Vec::new();
    for (i, r) in t43.iter().enumerate() {
        let m = r.get("mixture").ok_or_else(|| anyhow!("mixture column"))?;
        let p = by_key(&t44, "mixture", m)?;
        // Trial binder content: the text says 4-5 %; 4.5 % is assumed (it only enters W_s and Gse).
        let trial = TrialSpecimen {
            total_volume_cm3: Some(num(r, "total_volume_cm3_ave")?),
            mass_g: None,
            gmb: num(r, "Gmb_ave")?,
            gmm: num(r, "Gmm_ave")?,
            pb_pct: 4.5,
            gsb: 2.6,
            gb: 1.030,
            vma_pct: Some(num(r, "VMA_pct_ave")?),
            pba_pct: Some(num(r, "Pba_pct_ave")?),
        };
        let e = first_estimate(&trial, &targets)?;
        let vf_label = format!("{m} / filler volume (cm3)");
        let vf_pub = num(p, "filler_volume_cm3")?;
        // VMA rounding (0.05 % of V_T ~ 1.1 cm3) bounds the filler volume error; W_f = 2.800 V_f scales it.
        let vma_why = match m.as_str() {
            "CP-25" => Some("Table 4.4 used VMA 23.8 for CP-25, Table 4.3 prints 24.3"),
            "CDP-8 (k=0.150)" => Some("Table 4.4 used VMA 18.0, Table 4.3 prints 17.9 for this mixture"),
            _ => None,
        };
        let wf_label = format!("{m} / filler mass (g)");
        let wf_pub = num(p, "filler_mass_g")?;
        match vma_why {
            Some(why) => {
                c.push(Cell::gap(vf_label, vf_pub, e.filler_volume_cm3, 1.3, why));
                c.push(Cell::gap(wf_label, wf_pub, e.filler_mass_g, 3.7, why));
            }
            None => {
                c.push(Cell::compare(vf_label, vf_pub, e.filler_volume_cm3, 1.3));
                c.push(Cell::compare(wf_label, wf_pub, e.filler_mass_g, 3.7));
            }
        }
        let pf_pub = num(p, "percent_filler")?;
        c.push(Cell::gap(
            format!("{m} / %filler"),
            pf_pub,
            e.percent_filler,
            0.1,
            "batch masses W_s not given; W_s = P_s W_T with P_b 4.5 % assumed",
        ));
        // Eq 4.7 (corrected) given the printed %filler: isolates Eq 4.7 from the unknown W_s.
        let vt = num(r, "total_volume_cm3_ave")?;
        let vbe = (targets.vma_target_pct - targets.va_target_pct) / 100.0 * vt * (1.0 - pf_pub / 100.0);
        c.push(Cell::compare(
            format!("{m} / V_be given printed %filler (cm3)"),
            num(p, "req_eff_binder_volume_cm3")?,
            vbe,
            0.06,
        ));
        let mbe_label = format!("{m} / M_be = 1.030 V_be (g)");
        let mbe_pub = num(p, "req_eff_binder_mass_g")?;
        c.push(if i < 8 {
            Cell::compare(mbe_label, mbe_pub, 1.030 * vbe, 0.1)
        } else {
            Cell::gap(
                mbe_label,
                mbe_pub,
                1.030 * vbe,
                0.1,
                "printed masses imply G_b drifting 1.035-1.062 (spreadsheet error)",
            )
        });
        c.push(Cell::gap(
            format!("{m} / absorbed binder (g)"),
            num(p, "absorbed_binder_mass_g")?,
            e.absorbed_binder_mass_g,
            0.1,
            "Eq 4.8 base (W_s + W_f) not derivable from the text",
        ));
        c.push(Cell::gap(
            format!("{m} / %binder"),
            num(p, "percent_binder")?,
            e.percent_binder,
            0.05,
            "depends on the unknown batch masses",
        ));
    }
    Ok(c)
}

fn gradation_params(name: &str) -> Result<GradationParams> {
    let t48 = read_published_csv("table_4_8_gradation_parameters.csv")?;
    let r = by_key(&t48, "mixture", name)?;
    Ok(GradationParams { rdpi: num(r, "RDPI")?, dr_mm: num(r, "dr_mm")?, n: num(r, "n")? })
}

/// Gradation regressors (RDPI, d_r mm, n) per mixture name.
type Regressors = super::gradation::NamedParameters;

/// The Table 4.8 regressors (the filler blends), as printed.
fn table_4_8_regressors() -> Result<Regressors> {
    read_published_csv("table_4_8_gradation_parameters.csv")?
        .iter()
        .map(|r| {
            let m = r.get("mixture").ok_or_else(|| anyhow!("mixture column"))?;
            Ok((m.clone(), (num(r, "RDPI")?, num(r, "dr_mm")?, num(r, "n")?)))
        })
        .collect()
}

/// How a refit is judged.
struct Judge<'a> {
    /// `Some(reason)`: cells out of tolerance are GAPs for this reason; `None`: they FAIL.
    why: Option<&'a str>,
    /// Relative tolerance of the coefficients.
    coef_rel: f64,
    /// Absolute tolerance of R^2 and adjusted R^2.
    r2_abs: f64,
    /// Relative tolerance of the root MSE.
    rmse_rel: f64,
    /// Judge the published model on our inputs by its root MSE, sqrt(SSE / (n - 4)), instead of the
    /// plain rms residual sqrt(SSE / n) (right when the refit is on the same n as the publication).
    dof_corrected: bool,
}

impl Judge<'_> {
    fn cell(&self, label: String, published: f64, ours: f64, tol: f64) -> Cell {
        match self.why {
            Some(w) => Cell::gap(label, published, ours, tol, w),
            None => Cell::compare(label, published, ours, tol),
        }
    }
}

/// Refit of a Table 4.10/4.13 pair: regressors `x` (named `inputs` in the labels), responses min-max
/// normalised over the same mixtures from `compaction` (mixture names mapped by `map`).
fn refit_models(
    x: &Regressors,
    inputs: &str,
    compaction: &str,
    models: &str,
    map: fn(&str) -> String,
    judge: &Judge<'_>,
) -> Result<Vec<Cell>> {
    let tc = read_published_csv(compaction)?;
    let tm = read_published_csv(models)?;
    let (mut rdpi, mut dr, mut n, mut id, mut cs) = (vec![], vec![], vec![], vec![], vec![]);
    for (m, (a, b, c)) in x {
        let rc = by_key(&tc, "mixture", &map(m))?;
        rdpi.push(*a);
        dr.push(*b);
        n.push(*c);
        id.push(num(rc, "initial_density_pctGmm_ave")?);
        cs.push(num(rc, "compaction_slope_ave")?);
    }
    let (idn, _) = min_max_normalise(&id)?;
    let (csn, _) = min_max_normalise(&cs)?;
    let cols = [rdpi, dr, n];
    let mut c = Vec::new();
    for (model, y) in [("normalized_initial_density", idn), ("normalized_CS", csn)] {
        let fit: OlsFit = ols(&["RDPI", "dr", "n"], &cols, &y)?;
        let rows: Vec<&Row> = tm.iter().filter(|r| r.get("model").map(|v| v == model).unwrap_or(false)).collect();
        for (term, j) in [("intercept", 0), ("RDPI", 1), ("dr", 2), ("n", 3)] {
            let r = rows
                .iter()
                .find(|r| r.get("term").map(|v| v == term).unwrap_or(false))
                .ok_or_else(|| anyhow!("{model} {term}"))?;
            let p = num(r, "estimate")?;
            c.push(judge.cell(format!("{model} / {term}"), p, fit.coefficients[j].estimate, judge.coef_rel * p.abs()));
        }
        let r0 = rows.first().ok_or_else(|| anyhow!("{model} rows"))?;
        c.push(judge.cell(format!("{model} / R^2"), num(r0, "R2")?, fit.r2, judge.r2_abs));
        c.push(judge.cell(format!("{model} / adj R^2"), num(r0, "adj_R2")?, fit.adj_r2, judge.r2_abs));
        let rm = num(r0, "root_mse")?;
        c.push(judge.cell(format!("{model} / root MSE"), rm, fit.root_mse, judge.rmse_rel * rm));
        // The published model itself on the tabulated inputs: its residual RMS should be near its Root MSE.
        let coef: Vec<f64> = ["intercept", "RDPI", "dr", "n"]
            .iter()
            .map(|t| {
                rows.iter()
                    .find(|r| r.get("term").map(|v| v == t).unwrap_or(false))
                    .ok_or_else(|| anyhow!("{model} {t}"))
                    .and_then(|r| num(r, "estimate"))
            })
            .collect::<Result<_>>()?;
        let m = if judge.dof_corrected { y.len() as f64 - 4.0 } else { y.len() as f64 };
        let rms = ((0..y.len())
            .map(|i| coef[0] + coef[1] * cols[0][i] + coef[2] * cols[1][i] + coef[3] * cols[2][i] - y[i])
            .map(|r| r * r)
            .sum::<f64>()
            / m)
            .sqrt();
        let what = if judge.dof_corrected { "root MSE" } else { "rms residual" };
        c.push(judge.cell(format!("{model} / published model's {what} on {inputs}"), rm, rms, judge.rmse_rel * rm));
    }
    Ok(c)
}

/// Table 4.10 on the 17 mixtures of Table 4.9 (adj R^2 0.9454 from R^2 0.9557 with 3 regressors
/// implies n = 17: Only Coarse and Only Fine are in), with the no-filler gradation parameters
/// computed as Table 4.8 (`tables::gradation::chapter4_no_filler_parameters`).
fn t_4_10() -> Result<Vec<Cell>> {
    let x = super::gradation::chapter4_no_filler_parameters()?;
    let mut c = refit_models(
        &x,
        "computed no-filler inputs",
        "table_4_9_compaction_no_filler.csv",
        "table_4_10_models_no_filler.csv",
        |m| m.to_string(),
        &Judge { why: None, coef_rel: 0.01, r2_abs: 0.002, rmse_rel: 0.02, dof_corrected: true },
    )?;
    // The evidence that the regressors are not those of Table 4.8 (the filler blends).
    let t48 = refit_models(
        &table_4_8_regressors()?,
        "Table 4.8 inputs",
        "table_4_9_compaction_no_filler.csv",
        "table_4_10_models_no_filler.csv",
        |m| m.to_string(),
        &Judge { why: Some(WHY_4_10_T48), coef_rel: 0.1, r2_abs: 0.02, rmse_rel: 0.2, dof_corrected: false },
    )?;
    c.extend(t48.into_iter().filter(|c| c.label.contains("rms residual")));
    Ok(c)
}

const WHY_4_10_T48: &str =
    "Table 4.8 holds the filler blends' parameters, not the regressors of Table 4.10 (evidence only)";

/// Table 4.12 carries the reversed CDP labels of Table 4.2 (tables/NOTES.md).
fn unreverse_cdp(m: &str) -> String {
    match m {
        "CDP-8 (k=0.150)" => "CDP-8 (k=0.600)".into(),
        "CDP-8 (k=0.600)" => "CDP-8 (k=0.150)".into(),
        other => other.into(),
    }
}

fn t_4_13() -> Result<Vec<Cell>> {
    refit_models(
        &table_4_8_regressors()?,
        "Table 4.8 inputs",
        "table_4_12_compaction_with_filler.csv",
        "table_4_13_models_with_filler.csv",
        unreverse_cdp,
        &Judge {
            why: Some("refit on the 15 mixture means; the dissertation probably fitted replicates (not tabulated)"),
            coef_rel: 0.1,
            r2_abs: 0.02,
            rmse_rel: 0.2,
            dof_corrected: false,
        },
    )
}

/// Eq 4.14 coefficients derived from Table 4.13 and the sign change between the CDP mixtures.
fn t_4_14() -> Result<Vec<Cell>> {
    let e = read_published_csv("eq_4_14.csv")?;
    let co = eq_4_14_coefficients();
    let pc = |t: &str| -> Result<f64> { num(by_key(&e, "term", t)?, "printed_coefficient") };
    let k150 = gradation_params("CDP-8 (k=0.150)")?;
    let k300 = gradation_params("CDP-8 (k=0.300)")?;
    let (a, b) = (eq_4_14(&k150, Eq414Reading::Corrected), eq_4_14(&k300, Eq414Reading::Corrected));
    let root = mixdesign::models::eq_4_14_root_between(0.150, &k150, 0.300, &k300, Eq414Reading::Corrected).ok();
    Ok(vec![
        Cell::compare("intercept", pc("intercept")?, co[0], 0.005),
        Cell::gap(
            "RDPI",
            pc("RDPI")?,
            co[1],
            0.0005,
            "printed 0.062 is a typo: Table 4.13 CS - ID gives 0.0516 (ERRATA)",
        ),
        Cell::compare("d_r", pc("dr")?, co[2], 0.005),
        Cell::compare("n", pc("n")?, co[3], 0.005),
        Cell {
            note: format!(
                "LHS +{a:.4} at k=0.150, {b:.4} at k=0.300; root at k = {} (linear in the Table 4.8 parameters)",
                root.map(|k| format!("{k:.3}")).unwrap_or_else(|| "none".into())
            ),
            ..Cell::compare(
                "root between CDP k=0.150 and 0.300 (1 = yes)",
                1.0,
                if a * b < 0.0 { 1.0 } else { 0.0 },
                0.0,
            )
        },
    ])
}

/// Table 4.11: a seeded 1 x 4 SOM on the min-max normalised Table 4.9 parameters; the partition of the 17
/// mixtures is compared with the printed classes (Rand index, 1 = identical partition).
fn t_4_11() -> Result<Vec<Cell>> {
    let t49 = read_published_csv("table_4_9_compaction_no_filler.csv")?;
    let t411 = read_published_csv("table_4_11_som_classes.csv")?;
    let keys = ["initial_density_pctGmm_ave", "compaction_slope_ave", "locking_point_ave_gyr", "CEI_ave"];
    let mut feats: Vec<Vec<f64>> = vec![Vec::new(); t49.len()];
    for k in keys {
        let col: Vec<f64> = t49.iter().map(|r| num(r, k)).collect::<Result<_>>()?;
        let (z, _) = min_max_normalise(&col)?;
        for (f, v) in feats.iter_mut().zip(z) {
            f.push(v);
        }
    }
    let som = Som::train(&feats, &SomParams::default())?;
    let ours: Vec<usize> = feats.iter().map(|f| som.classify(f)).collect();
    // Table 4.11 names CDP rows "CDP (k=...)" with reversed labels; Table 4.9 uses "CDP-8 (k=...)".
    let printed: Vec<String> = t49
        .iter()
        .map(|r| {
            let m = r.get("mixture").cloned().unwrap_or_default();
            let key = unreverse_cdp(&m).replace("CDP-8", "CDP");
            t411.iter()
                .find(|q| q.get("mixture").map(|v| *v == key).unwrap_or(false))
                .and_then(|q| q.get("class").cloned())
                .ok_or_else(|| anyhow!("Table 4.11 has no class for {m} ({key})"))
        })
        .collect::<Result<_>>()?;
    let n = ours.len();
    let (mut agree, mut pairs) = (0usize, 0usize);
    for i in 0..n {
        for j in i + 1..n {
            pairs += 1;
            if (ours[i] == ours[j]) == (printed[i] == printed[j]) {
                agree += 1;
            }
        }
    }
    let rand = agree as f64 / pairs as f64;
    let classes: std::collections::BTreeSet<usize> = ours.iter().cloned().collect();
    Ok(vec![
        Cell::gap(
            "Rand index of the partition vs Table 4.11",
            1.0,
            rand,
            0.0,
            "SOM size, training schedule and inputs of the dissertation not stated; seeded 1x4 map, seed 7",
        ),
        Cell::compare("number of classes", 4.0, classes.len() as f64, 0.0),
    ])
}

/// Table 5.5: the printed equation coefficients are lambda times the ANOVA estimates (+1 on the
/// intercept); ours are computed from the model definitions in `mixdesign::models`.
fn t_5_5() -> Result<Vec<Cell>> {
    let t = read_published_csv("table_5_5_5_6_shape_regressions.csv")?;
    let mut c = Vec::new();
    let form: Vec<(&str, f64)> = vec![
        ("intercept", TABLE_5_5_FORM.1[0]),
        ("flatness", TABLE_5_5_FORM.1[1]),
        ("elongation", TABLE_5_5_FORM.1[2]),
    ];
    let ang: Vec<(&str, f64)> = vec![
        ("intercept", TABLE_5_5_ANGULARITY.1[0]),
        ("roundness", TABLE_5_5_ANGULARITY.1[1]),
        ("sphericity", TABLE_5_5_ANGULARITY.1[2]),
        ("regularity", TABLE_5_5_ANGULARITY.1[3]),
    ];
    for (model, lambda, terms) in [("ID_form", TABLE_5_5_FORM.0, form), ("ID_angularity", TABLE_5_5_ANGULARITY.0, ang)]
    {
        for (term, b) in terms {
            let r = t
                .iter()
                .find(|r| {
                    r.get("model").map(|v| v == model).unwrap_or(false)
                        && r.get("term").map(|v| v == term).unwrap_or(false)
                })
                .ok_or_else(|| anyhow!("{model} {term}"))?;
            let ours = lambda * b + if term == "intercept" { 1.0 } else { 0.0 };
            c.push(Cell::gap(
                format!("{model} / {term} (equation = lambda b)"),
                num(r, "estimate_in_equation")?,
                ours,
                1.0,
                "printed equation coefficient rounded differently from lambda x the printed ANOVA estimate",
            ));
        }
    }
    for term in ["intercept", "roundness", "regularity"] {
        let r = t
            .iter()
            .find(|r| {
                r.get("model").map(|v| v == "CS").unwrap_or(false) && r.get("term").map(|v| v == term).unwrap_or(false)
            })
            .ok_or_else(|| anyhow!("CS {term}"))?;
        let f = mixdesign::models::table_5_6_compaction_slope;
        // Recover the coefficient from the model function (intercept at R = Reg = 0 is outside (0, 1]: use
        // differences).
        let val = match term {
            "intercept" => 2.0 * f(0.5, 0.0)? - f(1.0, 0.0)?,
            "roundness" => (f(1.0, 0.0)? - f(0.5, 0.0)?) / 0.5,
            _ => f(0.5, 1.0)? - f(0.5, 0.0)?,
        };
        c.push(Cell::compare(format!("Table 5.6 CS / {term}"), num(r, "estimate_in_equation")?, val, 1e-9));
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::super::Status;
    use super::*;

    fn cells(f: fn() -> Result<Vec<Cell>>) -> Vec<Cell> {
        f().expect("table computes")
    }

    /// Table 4.4: filler volume within 1.3 cm3 and effective binder volume within 0.06 cm3 of the print
    /// (the errors notes-ch3-5 reached), except the two rows whose printed VMA differs from Table 4.3.
    #[test]
    fn table_4_4_filler_and_effective_binder() {
        let c = cells(t_4_4);
        let vf: Vec<&Cell> = c.iter().filter(|c| c.label.ends_with("filler volume (cm3)")).collect();
        assert_eq!(vf.len(), 15);
        assert_eq!(vf.iter().filter(|c| c.status == Status::Pass).count(), 13);
        for x in vf.iter().filter(|c| c.status != Status::Pass) {
            assert!(x.label.starts_with("CP-25") || x.label.starts_with("CDP-8 (k=0.150)"), "{}", x.label);
        }
        let vbe: Vec<&Cell> = c.iter().filter(|c| c.label.contains("V_be given")).collect();
        assert_eq!(vbe.len(), 15);
        assert!(vbe.iter().all(|c| c.status == Status::Pass && c.abs_err() <= 0.06));
        assert!(c.iter().all(|c| c.status != Status::Fail));
    }

    /// Table 4.13: the refit on the 15 mixture means is within 10 % of every printed coefficient but one
    /// (the n term of the initial-density model, 11 %), and the published model's residual RMS on the
    /// Table 4.8 inputs is within 6 % of its printed Root MSE.
    #[test]
    fn table_4_13_refit_within_ten_percent() {
        let c = cells(t_4_13);
        let coef: Vec<&Cell> = c
            .iter()
            .filter(|c| ["intercept", "RDPI", "dr", "n"].iter().any(|t| c.label.ends_with(&format!("/ {t}"))))
            .collect();
        assert_eq!(coef.len(), 8);
        assert_eq!(coef.iter().filter(|c| c.rel_err() <= 0.10).count(), 7);
        assert!(coef.iter().all(|c| c.rel_err() <= 0.12));
        for x in c.iter().filter(|c| c.label.contains("rms residual")) {
            assert!(x.rel_err() < 0.06, "{} {}", x.label, x.rel_err());
        }
    }

    /// Table 4.10 refits from the computed no-filler gradations of the 17 Table 4.9 mixtures: every
    /// coefficient within 1 %, R^2 within 0.002 and the root MSE within 2 %, the published models' own
    /// root MSE on our inputs within 2 % of the printed one; on the Table 4.8 (filler) inputs the
    /// published models leave residuals over 3 times their root MSE.
    #[test]
    fn table_4_10_refits_from_the_no_filler_gradations() {
        let c = cells(t_4_10);
        let (ours, t48): (Vec<&Cell>, Vec<&Cell>) = c.iter().partition(|c| !c.label.contains("Table 4.8 inputs"));
        assert_eq!(ours.len(), 16);
        for x in &ours {
            assert_eq!(x.status, Status::Pass, "{} {} vs {}", x.label, x.ours, x.published);
        }
        assert!(ours
            .iter()
            .filter(|c| c.label.ends_with("/ RDPI") || c.label.ends_with("/ n"))
            .all(|c| c.rel_err() < 0.005));
        assert_eq!(t48.len(), 2);
        for x in t48 {
            assert!(x.ours > 3.0 * x.published, "{} {} vs {}", x.label, x.ours, x.published);
            assert_eq!(x.status, Status::Gap);
        }
    }

    #[test]
    fn chapter_2_refits_match_the_notes() {
        // notes-ch2 section 5: Table 2.7 reproduces -21.323 + 50.109 CPD, F 67.26, R^2 0.745.
        let c = cells(t_2_7);
        assert!(c.iter().filter(|c| c.status == Status::Pass).count() == 4);
        let r2 = c.iter().find(|c| c.label == "R^2").unwrap();
        assert!((r2.ours - 0.745).abs() < 0.001);
        // Table 2.9 refit: 1.532 + 0.980 DF - 0.0955 CN, R^2 0.799.
        let c = cells(t_2_9);
        let get = |l: &str| c.iter().find(|c| c.label == l).unwrap().ours;
        assert!((get("Intercept / estimate") - 1.532).abs() < 0.001);
        assert!((get("R^2") - 0.799).abs() < 0.001);
        // Table 2.10 refit: CPS = -13.00 + 2.190 CS, R^2 0.529.
        let c = cells(t_2_10);
        assert!((c.iter().find(|c| c.label == "slope").unwrap().ours - 2.190).abs() < 0.001);
    }
}
