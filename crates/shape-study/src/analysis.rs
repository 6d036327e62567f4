//! The study's analysis (section 5.5): from the merged sweep's case records to the dissertation's statistics.
//!
//! * Figure 5.15: Pearson correlations of the five specimen-mean descriptors, and of each with the initial
//!   density and the compaction slope.
//! * Table 5.5: the initial density (ID, %Gmm at N_ini) regressed on flatness + elongation, and on roundness +
//!   sphericity + regularity, each after a Box-Cox transform of ID whose lambda maximises the profile likelihood
//!   (`mixdesign::stats::box_cox_search`, grid -5..5 by 0.25 as the dissertation's 3 and 2.75 suggest). The
//!   dissertation writes its equations as `ID^lambda = (1 + lambda b0) + lambda b1 x1 + ...` from the ANOVA
//!   estimates `b` of `z = (ID^lambda - 1) / lambda` (notes-shape-study); both forms are reported. Each model is
//!   also fitted at the dissertation's lambda, so signs and significances can be compared at equal transforms.
//! * Table 5.6: the compaction slope (CS) on roundness + regularity, untransformed as printed, with the Box-Cox
//!   lambda reported; and a screening fit of CS on all five descriptors.
//! * Figures 5.20-5.21: the coarse coordination number against flatness x elongation and sphericity (OLS slope,
//!   and the means above and below F = E = 0.75, the dissertation's split).
//! * Table 5.7 / Figure 5.23: the Eq 5.15 fit per mixture and the correlation of P1..P4 with each descriptor.
//! * Figure 5.19: initial density against F&E percentage per ratio, and the percentage after which it falls: the
//!   breakpoint `p0` of the hinge model `ID = a` for `p <= p0`, `a - b (p - p0)` above (least squares, `p0` over
//!   the measured percentages).
//!
//! Statistics need more cases than coefficients: a model with fewer than `k + 3` successful cases is reported
//! as not fitted (with the count), never as a number.

use crate::case::{CaseRecord, DESCRIPTOR_NAMES};
use crate::error::StudyError;
use crate::spec::CaseShape;
use mixdesign::stats::{box_cox_search, ols, OlsFit};
use serde::{Deserialize, Serialize};

/// The dissertation's Box-Cox lambdas (Table 5.5: 3 for F + E, 2.75 for R + S + Reg; Table 5.6 untransformed).
pub const DISSERTATION_LAMBDA: [f64; 3] = [3.0, 2.75, 1.0];

/// One regression model of the analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// `ID ~ flatness + elongation` etc.
    pub name: String,
    /// The response (`initial_density_pct` or `compaction_slope`).
    pub response: String,
    /// Regressors.
    pub regressors: Vec<String>,
    /// Box-Cox lambda of largest profile likelihood (grid -5..5 by 0.25).
    pub box_cox_lambda: Option<f64>,
    /// The lambda the fit below uses.
    pub lambda_used: f64,
    /// The fit of `z = (y^lambda - 1) / lambda` (of `y` itself at lambda 1).
    pub fit: Option<OlsFit>,
    /// The equation's coefficients in the dissertation's form: `y^lambda = c0 + c1 x1 + ...`, `c0 = 1 + lambda
    /// b0`, `cj = lambda bj` (at lambda 1: the plain OLS estimates).
    pub equation: Vec<f64>,
    /// The response of each case the fit used (Figure 5.16's x axis).
    pub observed: Vec<f64>,
    /// The fit's prediction of it, back-transformed to the response's units.
    pub predicted: Vec<f64>,
    /// The same model at the dissertation's lambda.
    pub at_dissertation_lambda: Option<OlsFit>,
    /// Why the model is not fitted, when it is not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_fitted: Option<String>,
}

/// The flat-and-elongated result of one ratio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlatElongatedCurve {
    /// L:S.
    pub ratio: f64,
    /// (F&E volume %, initial density %) of its cases, by percentage.
    pub points: Vec<(f64, f64)>,
    /// Breakpoint of the hinge model, % (None with fewer than 4 points).
    pub breakpoint_pct: Option<f64>,
    /// Density loss per F&E percent above the breakpoint.
    pub slope_above: Option<f64>,
}

/// The analysis of a merged study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Cases that ran to their end (spectrum cases, F&E cases).
    pub cases_ok: [usize; 2],
    /// Cases the engine stopped: (id, report).
    pub failed: Vec<(String, String)>,
    /// Descriptor names, in the order of the matrices.
    pub descriptors: Vec<String>,
    /// Pearson correlation of the specimen-mean descriptors (Figure 5.15), 5 x 5; all zero (not computed) with
    /// fewer than [`MIN_CORRELATION_CASES`] shape-map cases, as in an F&E-only study.
    pub correlation: Vec<Vec<f64>>,
    /// Correlation of each descriptor with the initial density.
    pub correlation_with_id: Vec<f64>,
    /// Correlation of each descriptor with the compaction slope.
    pub correlation_with_cs: Vec<f64>,
    /// Table 5.5's two models and Table 5.6's, then the screening fit of CS on all five.
    pub models: Vec<Model>,
    /// CN against F x E and sphericity: OLS slopes (per unit), and the mean (std) CN above / below F = E = 0.75.
    pub coordination: Option<Coordination>,
    /// Correlation of the Eq 5.15 parameters P1..P4 (rows) with the five descriptors (columns).
    pub force_pdf_correlation: Option<Vec<Vec<f64>>>,
    /// Flat-and-elongated curves, one per ratio.
    pub flat_elongated: Vec<FlatElongatedCurve>,
    /// The distribution of the clumps' coordination in three specimens: the least, the median and the most
    /// spherical spectrum case with counts (Figure 5.22).
    pub coordination_distributions: Vec<CoordinationDistribution>,
}

/// One specimen's coordination distribution (Figure 5.22): how many clumps in the central zone have 0, 1, 2, ...
/// coarse contacts, with the moments that say how Gaussian it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoordinationDistribution {
    /// Case id.
    pub id: String,
    /// The specimen's mean sphericity.
    pub sphericity: f64,
    /// `counts[k]`: clumps with `k` contacts.
    pub counts: Vec<usize>,
    /// Mean (the case's CN) and population standard deviation.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// Skewness `m3 / m2^1.5` (0 for a Gaussian).
    pub skewness: f64,
    /// Excess kurtosis `m4 / m2^2 - 3` (0 for a Gaussian).
    pub excess_kurtosis: f64,
}

/// The distribution of one specimen's per-clump contact counts ([`CoordinationDistribution`]); `None` for
/// fewer than three clumps or no spread.
pub fn coordination_distribution(id: &str, sphericity: f64, per_clump: &[u32]) -> Option<CoordinationDistribution> {
    if per_clump.len() < 3 {
        return None;
    }
    let n = per_clump.len() as f64;
    let v: Vec<f64> = per_clump.iter().map(|&c| f64::from(c)).collect();
    let mean = v.iter().sum::<f64>() / n;
    let m = |p: i32| v.iter().map(|x| (x - mean).powi(p)).sum::<f64>() / n;
    let (m2, m3, m4) = (m(2), m(3), m(4));
    if m2 <= 0.0 {
        return None;
    }
    let top = per_clump.iter().copied().max().unwrap_or(0) as usize;
    let mut counts = vec![0usize; top + 1];
    for &c in per_clump {
        counts[c as usize] += 1;
    }
    Some(CoordinationDistribution {
        id: id.to_string(),
        sphericity,
        counts,
        mean,
        std: m2.sqrt(),
        skewness: m3 / m2.powf(1.5),
        excess_kurtosis: m4 / (m2 * m2) - 3.0,
    })
}

/// Coordination against shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coordination {
    /// d CN / d (F E) (OLS of CN on the product of mean flatness and elongation).
    pub slope_fe: f64,
    /// d CN / d S.
    pub slope_sphericity: f64,
    /// Mean and std of CN where both F and E exceed 0.75, and the count.
    pub above_075: (f64, f64, usize),
    /// Mean and std of CN elsewhere, and the count.
    pub below_075: (f64, f64, usize),
}

/// Shape-map cases below which the descriptor correlations are not computed.
pub const MIN_CORRELATION_CASES: usize = 3;

/// Pearson correlation; NaN-free: a constant column gives 0.
pub fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    if n < 2.0 {
        return 0.0;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

fn mean_std(v: &[f64]) -> (f64, f64, usize) {
    let n = v.len();
    if n == 0 {
        return (0.0, 0.0, 0);
    }
    let m = v.iter().sum::<f64>() / n as f64;
    let s = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64).sqrt();
    (m, s, n)
}

fn model(
    name: &str,
    response: &str,
    regs: &[usize],
    y: &[f64],
    x: &[[f64; 5]],
    dis_lambda: f64,
    transform: bool,
) -> Model {
    let regressors: Vec<String> = regs.iter().map(|&k| DESCRIPTOR_NAMES[k].to_string()).collect();
    let mut m = Model {
        name: name.into(),
        response: response.into(),
        regressors: regressors.clone(),
        box_cox_lambda: None,
        lambda_used: dis_lambda,
        fit: None,
        equation: Vec::new(),
        observed: Vec::new(),
        predicted: Vec::new(),
        at_dissertation_lambda: None,
        not_fitted: None,
    };
    if y.len() < regs.len() + 3 {
        m.not_fitted =
            Some(format!("{} cases for {} coefficients (needs {})", y.len(), regs.len() + 1, regs.len() + 3));
        return m;
    }
    let cols: Vec<Vec<f64>> = regs.iter().map(|&k| x.iter().map(|r| r[k]).collect()).collect();
    let names: Vec<&str> = regressors.iter().map(|s| s.as_str()).collect();
    let positive = y.iter().all(|v| *v > 0.0);
    if positive {
        m.box_cox_lambda = box_cox_search(&cols, y, -5.0, 5.0, 0.25).ok().map(|s| s.best_lambda);
    }
    let lambda = if transform { m.box_cox_lambda.unwrap_or(1.0) } else { 1.0 };
    m.lambda_used = lambda;
    let z = |l: f64| -> Option<Vec<f64>> {
        if l == 1.0 {
            Some(y.to_vec())
        } else if positive {
            y.iter().map(|&v| mixdesign::stats::box_cox(v, l).ok()).collect()
        } else {
            None
        }
    };
    match z(lambda).map(|zz| ols(&names, &cols, &zz)) {
        Some(Ok(f)) => {
            m.equation = f
                .coefficients
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    if lambda == 1.0 {
                        c.estimate
                    } else if j == 0 {
                        1.0 + lambda * c.estimate
                    } else {
                        lambda * c.estimate
                    }
                })
                .collect();
            // Back to the response's units: y = (1 + lambda z)^(1/lambda) (Figure 5.16's axes).
            m.observed = y.to_vec();
            m.predicted = f
                .fitted
                .iter()
                .map(|&zf| if lambda == 1.0 { zf } else { (1.0 + lambda * zf).max(0.0).powf(1.0 / lambda) })
                .collect();
            m.fit = Some(f);
        }
        Some(Err(e)) => m.not_fitted = Some(e.to_string()),
        None => m.not_fitted = Some("a non-positive response cannot be Box-Cox transformed".into()),
    }
    m.at_dissertation_lambda = z(dis_lambda).and_then(|zz| ols(&names, &cols, &zz).ok());
    m
}

/// Breakpoint of the hinge model through `pts` (module docs); (p0, slope above).
pub fn hinge(pts: &[(f64, f64)]) -> Option<(f64, f64)> {
    if pts.len() < 4 {
        return None;
    }
    let mut best: Option<(f64, f64, f64)> = None;
    for &(p0, _) in &pts[..pts.len() - 2] {
        // y = a - b max(p - p0, 0): linear least squares in (a, b).
        let u: Vec<f64> = pts.iter().map(|(p, _)| (p - p0).max(0.0)).collect();
        let n = pts.len() as f64;
        let (su, sy) = (u.iter().sum::<f64>(), pts.iter().map(|q| q.1).sum::<f64>());
        let suu: f64 = u.iter().map(|v| v * v).sum();
        let suy: f64 = u.iter().zip(pts).map(|(v, q)| v * q.1).sum();
        let det = n * suu - su * su;
        if det.abs() < 1e-12 {
            continue;
        }
        let slope = (n * suy - su * sy) / det;
        let a = (sy - slope * su) / n;
        let sse: f64 = u.iter().zip(pts).map(|(v, q)| (q.1 - a - slope * v).powi(2)).sum();
        if best.is_none_or(|b| sse < b.2) {
            best = Some((p0, -slope, sse));
        }
    }
    best.map(|b| (b.0, b.1))
}

/// The analysis of the case records (module docs). `records` pairs each case id with its record.
pub fn analyse(records: &[(String, CaseRecord)]) -> Result<Analysis, StudyError> {
    let mut failed = Vec::new();
    let mut spectrum: Vec<(&str, &CaseRecord)> = Vec::new();
    let mut fe: Vec<&CaseRecord> = Vec::new();
    for (id, r) in records {
        if r.status != "ok" {
            failed.push((id.clone(), r.failure.clone().unwrap_or_default()));
            continue;
        }
        match r.shape {
            CaseShape::Spectrum { .. } => spectrum.push((id, r)),
            CaseShape::FlatElongated { .. } => fe.push(r),
        }
    }
    if spectrum.is_empty() && fe.is_empty() {
        return Err(StudyError::Analysis(format!("no case ran to its end ({} failed)", failed.len())));
    }
    let mut with_counts: Vec<(&str, &CaseRecord)> =
        spectrum.iter().copied().filter(|(_, r)| r.coordination_counts.len() >= 3).collect();
    with_counts.sort_by(|a, b| a.1.descriptors.mean[3].total_cmp(&b.1.descriptors.mean[3]));
    let mut picks: Vec<usize> = match with_counts.len() {
        0 => Vec::new(),
        n => vec![0, n / 2, n - 1],
    };
    picks.dedup();
    let coordination_distributions = picks
        .into_iter()
        .filter_map(|k| {
            let (id, r) = with_counts[k];
            coordination_distribution(id, r.descriptors.mean[3], &r.coordination_counts)
        })
        .collect();
    let spectrum: Vec<&CaseRecord> = spectrum.into_iter().map(|(_, r)| r).collect();
    let x: Vec<[f64; 5]> = spectrum.iter().map(|r| r.descriptors.mean).collect();
    // Each response with the descriptors of the cases that have it, row for row.
    let (x_id, id): (Vec<[f64; 5]>, Vec<f64>) =
        spectrum.iter().filter_map(|r| r.initial_density_pct.map(|d| (r.descriptors.mean, d))).unzip();
    let (x_cs, cs): (Vec<[f64; 5]>, Vec<f64>) =
        spectrum.iter().filter_map(|r| r.compaction_slope.map(|d| (r.descriptors.mean, d))).unzip();
    let col_of = |x: &[[f64; 5]], k: usize| -> Vec<f64> { x.iter().map(|r| r[k]).collect() };
    let col = |k: usize| col_of(&x, k);
    let correlation = if x.len() < MIN_CORRELATION_CASES {
        vec![vec![0.0; 5]; 5]
    } else {
        (0..5).map(|i| (0..5).map(|j| pearson(&col(i), &col(j))).collect()).collect()
    };
    let models = if x.is_empty() {
        Vec::new()
    } else {
        vec![
            model("ID ~ F + E (Table 5.5)", "initial_density_pct", &[0, 1], &id, &x_id, DISSERTATION_LAMBDA[0], true),
            model(
                "ID ~ R + S + Reg (Table 5.5)",
                "initial_density_pct",
                &[2, 3, 4],
                &id,
                &x_id,
                DISSERTATION_LAMBDA[1],
                true,
            ),
            model("CS ~ R + Reg (Table 5.6)", "compaction_slope", &[2, 4], &cs, &x_cs, DISSERTATION_LAMBDA[2], false),
            model("CS ~ F + E + R + S + Reg (screening)", "compaction_slope", &[0, 1, 2, 3, 4], &cs, &x_cs, 1.0, false),
        ]
    };
    let with_cn: Vec<(&[f64; 5], f64)> =
        spectrum.iter().filter_map(|r| r.coordination.map(|c| (&r.descriptors.mean, c))).collect();
    let coordination = if with_cn.len() >= 3 {
        let cn: Vec<f64> = with_cn.iter().map(|p| p.1).collect();
        let fe_prod: Vec<f64> = with_cn.iter().map(|p| p.0[0] * p.0[1]).collect();
        let sph: Vec<f64> = with_cn.iter().map(|p| p.0[3]).collect();
        let slope = |xs: &[f64]| ols(&["x"], &[xs.to_vec()], &cn).map(|f| f.coefficients[1].estimate).unwrap_or(0.0);
        let above: Vec<f64> = with_cn.iter().filter(|p| p.0[0] > 0.75 && p.0[1] > 0.75).map(|p| p.1).collect();
        let below: Vec<f64> = with_cn.iter().filter(|p| !(p.0[0] > 0.75 && p.0[1] > 0.75)).map(|p| p.1).collect();
        Some(Coordination {
            slope_fe: slope(&fe_prod),
            slope_sphericity: slope(&sph),
            above_075: mean_std(&above),
            below_075: mean_std(&below),
        })
    } else {
        None
    };
    let with_fit: Vec<(&[f64; 5], [f64; 5])> =
        spectrum.iter().filter_map(|r| r.force_pdf_fit.map(|f| (&r.descriptors.mean, f))).collect();
    let force_pdf_correlation = (with_fit.len() >= 3).then(|| {
        (0..4)
            .map(|p| {
                let pv: Vec<f64> = with_fit.iter().map(|w| w.1[p]).collect();
                (0..5).map(|k| pearson(&pv, &with_fit.iter().map(|w| w.0[k]).collect::<Vec<_>>())).collect()
            })
            .collect()
    });
    let mut ratios: Vec<f64> = fe
        .iter()
        .filter_map(|r| if let CaseShape::FlatElongated { ratio, .. } = r.shape { Some(ratio) } else { None })
        .collect();
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    let flat_elongated = ratios
        .iter()
        .map(|&q| {
            let mut points: Vec<(f64, f64)> = fe
                .iter()
                .filter(|r| matches!(r.shape, CaseShape::FlatElongated { ratio, .. } if ratio == q))
                .filter_map(|r| r.initial_density_pct.map(|d| (r.fe_volume_pct, d)))
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let h = hinge(&points);
            FlatElongatedCurve { ratio: q, points, breakpoint_pct: h.map(|v| v.0), slope_above: h.map(|v| v.1) }
        })
        .collect();
    Ok(Analysis {
        cases_ok: [spectrum.len(), fe.len()],
        failed,
        descriptors: DESCRIPTOR_NAMES.iter().map(|s| s.to_string()).collect(),
        correlation,
        correlation_with_id: (0..5).map(|k| pearson(&col_of(&x_id, k), &id)).collect(),
        correlation_with_cs: (0..5).map(|k| pearson(&col_of(&x_cs, k), &cs)).collect(),
        models,
        coordination,
        force_pdf_correlation,
        flat_elongated,
        coordination_distributions,
    })
}

impl Analysis {
    /// The analysis as text (the CLI's report).
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "cases run to their end: {} shape, {} flat-and-elongated; failed: {}",
            self.cases_ok[0],
            self.cases_ok[1],
            self.failed.len()
        );
        for (id, why) in &self.failed {
            let _ = writeln!(s, "  failed {id}: {why}");
        }
        let short = ["F", "E", "R", "S", "Reg"];
        if self.cases_ok[0] < MIN_CORRELATION_CASES {
            let _ = writeln!(
                s,
                "\ndescriptor correlations (Figure 5.15): not computed, {} shape-map cases (needs {})",
                self.cases_ok[0], MIN_CORRELATION_CASES
            );
        } else {
            let _ = writeln!(s, "\ndescriptor correlations (Figure 5.15), and with ID and CS:");
            let _ = writeln!(
                s,
                "{:>6} {}",
                "",
                short.iter().map(|n| format!("{n:>7}")).collect::<String>() + "      ID      CS"
            );
            for (i, row) in self.correlation.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "{:>6} {}{:>8.3}{:>8.3}",
                    short[i],
                    row.iter().map(|v| format!("{v:>7.3}")).collect::<String>(),
                    self.correlation_with_id[i],
                    self.correlation_with_cs[i]
                );
            }
        }
        for m in &self.models {
            let _ = writeln!(s, "\n{}", m.name);
            if let Some(why) = &m.not_fitted {
                let _ = writeln!(s, "  not fitted: {why}");
                continue;
            }
            let _ = writeln!(
                s,
                "  Box-Cox lambda (profile likelihood): {}; fitted at lambda {}",
                m.box_cox_lambda.map_or("-".into(), |l| format!("{l}")),
                m.lambda_used
            );
            if let Some(f) = &m.fit {
                let _ = writeln!(
                    s,
                    "  {:<12} {:>12} {:>10} {:>8} {:>9} {:>12}",
                    "term", "estimate", "std err", "t", "p", "equation"
                );
                for (c, e) in f.coefficients.iter().zip(&m.equation) {
                    let _ = writeln!(
                        s,
                        "  {:<12} {:>12.5e} {:>10.3e} {:>8.2} {:>9.2e} {:>12.5e}",
                        c.name, c.estimate, c.std_error, c.t_value, c.p_value, e
                    );
                }
                let _ = writeln!(
                    s,
                    "  n {}  R^2 {:.3}  adj. R^2 {:.3}  root MSE {:.4e}  F {:.2} (p {:.2e})",
                    f.n, f.r2, f.adj_r2, f.root_mse, f.anova.f_value, f.anova.p_value
                );
            }
        }
        if let Some(c) = &self.coordination {
            let _ = writeln!(
                s,
                "\ncoordination (Figures 5.20-5.21): dCN/d(F E) {:.3}, dCN/dS {:.3}; F, E > 0.75: {:.3} +/- {:.3} \
                 (n {}); otherwise {:.3} +/- {:.3} (n {})",
                c.slope_fe,
                c.slope_sphericity,
                c.above_075.0,
                c.above_075.1,
                c.above_075.2,
                c.below_075.0,
                c.below_075.1,
                c.below_075.2
            );
        }
        for d in &self.coordination_distributions {
            let _ = writeln!(
                s,
                "\ncoordination distribution (Figure 5.22) {} (S {:.3}): mean {:.3} std {:.3} skewness {:.3} \
                 excess kurtosis {:.3}",
                d.id, d.sphericity, d.mean, d.std, d.skewness, d.excess_kurtosis
            );
            let _ = writeln!(
                s,
                "  contacts: clumps  {}",
                d.counts.iter().enumerate().map(|(k, c)| format!("{k}:{c}")).collect::<Vec<_>>().join("  ")
            );
        }
        if let Some(p) = &self.force_pdf_correlation {
            let _ = writeln!(s, "\nEq 5.15 parameters against shape (Table 5.7), correlations:");
            for (k, row) in p.iter().enumerate() {
                let _ = writeln!(s, "  P{} {}", k + 1, row.iter().map(|v| format!("{v:>7.3}")).collect::<String>());
            }
        }
        for c in &self.flat_elongated {
            let _ = writeln!(
                s,
                "\nflat and elongated {}:1 (Figure 5.19): breakpoint {} %, loss above it {} %Gmm per %",
                c.ratio,
                c.breakpoint_pct.map_or("-".into(), |v| format!("{v}")),
                c.slope_above.map_or("-".into(), |v| format!("{v:.4}"))
            );
            for (p, d) in &c.points {
                let _ = writeln!(s, "  {p:>6.1} % F&E  ID {d:.3} %");
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hinge_finds_a_known_breakpoint() {
        let pts: Vec<(f64, f64)> = [0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0]
            .iter()
            .map(|&p| (p, 55.0 - 0.1 * f64::max(p - 15.0, 0.0)))
            .collect();
        let (p0, b) = hinge(&pts).unwrap();
        assert_eq!(p0, 15.0);
        assert!((b - 0.1).abs() < 1e-9);
        assert!(hinge(&pts[..3]).is_none());
    }

    #[test]
    fn the_coordination_distribution_of_a_symmetric_sample_has_no_skew() {
        let d = coordination_distribution("c", 0.7, &[2, 3, 3, 4, 4, 4, 5, 5, 6]).unwrap();
        assert_eq!(d.counts, vec![0, 0, 1, 2, 3, 2, 1]);
        assert!((d.mean - 4.0).abs() < 1e-12 && d.skewness.abs() < 1e-12);
        assert!((d.std - (12.0f64 / 9.0).sqrt()).abs() < 1e-12);
        assert!(coordination_distribution("c", 0.7, &[3, 3, 3]).is_none());
        assert!(coordination_distribution("c", 0.7, &[3, 3]).is_none());
    }

    #[test]
    fn pearson_is_one_on_a_line_and_zero_on_a_constant() {
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-15);
        assert_eq!(pearson(&[1.0, 2.0, 3.0], &[5.0, 5.0, 5.0]), 0.0);
    }
}
