//! Ordinary least squares with the ANOVA table, as SAS PROC REG prints it (the dissertation's tables).
//!
//! The fit solves min ||X b - y|| by a Householder QR factorisation (faer) of the column-scaled design
//! matrix X = [1, x_1, ..., x_k]; (X'X)^-1 = R^-1 R^-T gives the standard errors. QR rather than the
//! normal equations keeps the accuracy of ill-conditioned problems: the Longley data of NIST StRD
//! (condition number about 1e7 after scaling) is reproduced to better than 1e-8 relative (test
//! `longley_nist_strd`). p-values from Student's t and Fisher's F distributions (statrs).
//!
//! Refused: fewer observations than parameters + 1 (no error degree of freedom), non-finite data,
//! rank-deficient design (|R_jj| <= n eps max|R_ii| after scaling).

use crate::error::MixDesignError;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// One regression coefficient with its t test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// Name (`"intercept"` or the regressor's name).
    pub name: String,
    /// Estimate.
    pub estimate: f64,
    /// Standard error.
    pub std_error: f64,
    /// t value = estimate / standard error.
    pub t_value: f64,
    /// Two-sided p value, Pr > |t| with the error degrees of freedom.
    pub p_value: f64,
}

/// The analysis-of-variance table of a regression with intercept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Anova {
    /// Model degrees of freedom (number of regressors).
    pub model_df: usize,
    /// Model (regression) sum of squares, sum (yhat - ybar)^2.
    pub model_ss: f64,
    /// Model mean square.
    pub model_ms: f64,
    /// Error degrees of freedom, n - k - 1.
    pub error_df: usize,
    /// Error (residual) sum of squares.
    pub error_ss: f64,
    /// Error mean square (the residual variance estimate).
    pub error_ms: f64,
    /// Corrected total sum of squares, sum (y - ybar)^2.
    pub total_ss: f64,
    /// F = model MS / error MS.
    pub f_value: f64,
    /// Pr > F.
    pub p_value: f64,
}

/// A fitted regression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OlsFit {
    /// Intercept first, then the regressors in the order given.
    pub coefficients: Vec<Coefficient>,
    /// ANOVA table.
    pub anova: Anova,
    /// R^2 = 1 - SSE/SST.
    pub r2: f64,
    /// Adjusted R^2 = 1 - (1 - R^2)(n - 1)/(n - k - 1).
    pub adj_r2: f64,
    /// Root MSE = sqrt(error MS).
    pub root_mse: f64,
    /// Number of observations.
    pub n: usize,
    /// Fitted values.
    pub fitted: Vec<f64>,
}

impl OlsFit {
    /// The estimate of a coefficient by name.
    pub fn estimate(&self, name: &str) -> Option<f64> {
        self.coefficients.iter().find(|c| c.name == name).map(|c| c.estimate)
    }
    /// Predicts at one point (regressors in the order of the fit).
    pub fn predict(&self, x: &[f64]) -> f64 {
        self.coefficients[0].estimate + self.coefficients[1..].iter().zip(x).map(|(c, xi)| c.estimate * xi).sum::<f64>()
    }
}

/// Fits y = b0 + sum b_j x_j by least squares. `columns[j]` holds regressor j over the observations.
pub fn ols(names: &[&str], columns: &[Vec<f64>], y: &[f64]) -> Result<OlsFit, MixDesignError> {
    let n = y.len();
    let k = columns.len();
    let p = k + 1;
    if names.len() != k {
        return Err(MixDesignError::LengthMismatch {
            what: "regression",
            left_name: "names",
            left: names.len(),
            right_name: "columns",
            right: k,
        });
    }
    for c in columns {
        if c.len() != n {
            return Err(MixDesignError::LengthMismatch {
                what: "regression",
                left_name: "regressor column",
                left: c.len(),
                right_name: "response",
                right: n,
            });
        }
    }
    if n < p + 1 {
        return Err(MixDesignError::TooFewPoints {
            what: format!("a regression on {k} regressors"),
            needed: p + 1,
            found: n,
        });
    }
    for (i, &v) in y.iter().enumerate() {
        crate::error::finite("response", v, &format!("observation {i}"))?;
    }
    for (j, c) in columns.iter().enumerate() {
        for (i, &v) in c.iter().enumerate() {
            crate::error::finite("regressor", v, &format!("{} at observation {i}", names[j]))?;
        }
    }
    let col = |j: usize, i: usize| if j == 0 { 1.0 } else { columns[j - 1][i] };
    // Column scaling to unit 2-norm: the QR is then well balanced; scale is undone below.
    let scale: Vec<f64> = (0..p).map(|j| (0..n).map(|i| col(j, i) * col(j, i)).sum::<f64>().sqrt()).collect();
    if let Some(j) = scale.iter().position(|&s| s == 0.0) {
        return Err(MixDesignError::RankDeficient { what: format!("regressor {} is identically zero", names[j - 1]) });
    }
    let x = Mat::<f64>::from_fn(n, p, |i, j| col(j, i) / scale[j]);
    let ym = Mat::<f64>::from_fn(n, 1, |i, _| y[i]);
    let qr = x.qr();
    let r = qr.thin_R();
    let rmax = (0..p).map(|j| r[(j, j)].abs()).fold(0.0, f64::max);
    for j in 0..p {
        if r[(j, j)].abs() <= (n as f64) * f64::EPSILON * rmax * 10.0 {
            let what = if j == 0 { "intercept".to_string() } else { names[j - 1].to_string() };
            return Err(MixDesignError::RankDeficient { what: format!("regression (column {what})") });
        }
    }
    let sol = qr.solve_lstsq(&ym);
    let beta: Vec<f64> = (0..p).map(|j| sol[(j, 0)] / scale[j]).collect();
    // R^-1 (upper triangular, faer's triangular inverse; its strictly lower part stays zero).
    let mut rinv = Mat::<f64>::zeros(p, p);
    faer::linalg::triangular_inverse::invert_upper_triangular(rinv.as_mut(), r, faer::Par::Seq);
    // diag((X'X)^-1) of the unscaled problem: sum_l Rinv[j][l]^2 / scale_j^2.
    let diag: Vec<f64> =
        (0..p).map(|j| (j..p).map(|l| rinv[(j, l)] * rinv[(j, l)]).sum::<f64>() / (scale[j] * scale[j])).collect();
    let fitted: Vec<f64> = (0..n).map(|i| (0..p).map(|j| beta[j] * col(j, i)).sum()).collect();
    let ybar = y.iter().sum::<f64>() / n as f64;
    let sse: f64 = y.iter().zip(&fitted).map(|(a, b)| (a - b) * (a - b)).sum();
    let sst: f64 = y.iter().map(|a| (a - ybar) * (a - ybar)).sum();
    let ssm: f64 = fitted.iter().map(|f| (f - ybar) * (f - ybar)).sum();
    let error_df = n - p;
    let mse = sse / error_df as f64;
    let model_ms = ssm / k as f64;
    let f_value = model_ms / mse;
    let fdist = FisherSnedecor::new(k as f64, error_df as f64)
        .map_err(|e| MixDesignError::InvalidParams(format!("F distribution: {e}")))?;
    let tdist = StudentsT::new(0.0, 1.0, error_df as f64)
        .map_err(|e| MixDesignError::InvalidParams(format!("t distribution: {e}")))?;
    let p_f = if f_value.is_finite() { fdist.sf(f_value) } else { 0.0 };
    let coefficients = (0..p)
        .map(|j| {
            let se = (mse * diag[j]).sqrt();
            let t = beta[j] / se;
            let pv = if t.is_finite() { 2.0 * tdist.sf(t.abs()) } else { 0.0 };
            Coefficient {
                name: if j == 0 { "intercept".into() } else { names[j - 1].to_string() },
                estimate: beta[j],
                std_error: se,
                t_value: t,
                p_value: pv,
            }
        })
        .collect();
    let r2 = if sst > 0.0 { 1.0 - sse / sst } else { 1.0 };
    let adj_r2 = 1.0 - (1.0 - r2) * (n as f64 - 1.0) / error_df as f64;
    Ok(OlsFit {
        coefficients,
        anova: Anova {
            model_df: k,
            model_ss: ssm,
            model_ms,
            error_df,
            error_ss: sse,
            error_ms: mse,
            total_ss: sst,
            f_value,
            p_value: p_f,
        },
        r2,
        adj_r2,
        root_mse: mse.sqrt(),
        n,
        fitted,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line() {
        let x = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        let y: Vec<f64> = x.iter().map(|v| 2.0 + 3.0 * v + if *v == 3.0 { 0.1 } else { 0.0 }).collect();
        let f = ols(&["x"], &[x], &y).unwrap();
        // Hand: mean x 3, Sxx 10, Sxy = 30 (the bump at the mean does not change the slope).
        assert!((f.estimate("x").unwrap() - 3.0).abs() < 1e-12);
        assert!((f.estimate("intercept").unwrap() - 2.02).abs() < 1e-12);
        // SSE = 0.1^2 (1 - 1/5) = 0.008; SST = 90 + 0.008.
        assert!((f.anova.error_ss - 0.008).abs() < 1e-12);
        assert!((f.anova.total_ss - 90.008).abs() < 1e-10);
    }

    #[test]
    fn refused() {
        assert!(matches!(ols(&["x"], &[vec![1.0, 2.0]], &[1.0, 2.0]), Err(MixDesignError::TooFewPoints { .. })));
        assert!(matches!(
            ols(&["a", "b"], &[vec![1.0, 2.0, 3.0, 4.0], vec![2.0, 4.0, 6.0, 8.0]], &[1.0, 2.0, 3.0, 5.0]),
            Err(MixDesignError::RankDeficient { .. })
        ));
        assert!(ols(&["x"], &[vec![1.0, 2.0, f64::NAN]], &[1.0, 2.0, 3.0]).is_err());
        assert!(ols(&["x"], &[vec![1.0, 2.0, 3.0]], &[1.0, 2.0]).is_err());
        assert!(matches!(
            ols(&["x"], &[vec![5.0; 4]], &[1.0, 2.0, 3.0, 4.0]),
            Err(MixDesignError::RankDeficient { .. })
        ));
    }
}

#[cfg(test)]
mod longley {
    use super::*;
    use serde::Deserialize;

    #[derive(Deserialize)]
    struct Certified {
        coefficients: Vec<f64>,
        std_errors: Vec<f64>,
        residual_sd: f64,
        r_squared: f64,
        model_df: usize,
        model_ss: f64,
        model_ms: f64,
        f_value: f64,
        error_df: usize,
        error_ss: f64,
        error_ms: f64,
    }

    /// NIST StRD Longley (higher difficulty): every certified statistic, including the ANOVA table.
    /// Tolerance 1e-8 relative: NIST expects a good solver to reach 7-9 digits on this ill-conditioned
    /// problem (condition number of X'X about 1e16 unscaled); QR on scaled columns gets about 1e-10.
    #[test]
    fn longley_nist_strd() {
        let csv = include_str!("../../../../fixtures/examples/nist_longley.csv");
        let cert: Certified =
            toml::from_str(include_str!("../../../../fixtures/examples/nist_longley_certified.toml")).unwrap();
        let rows: Vec<Vec<f64>> = csv
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with('y'))
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 16);
        let y: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let cols: Vec<Vec<f64>> = (1..7).map(|j| rows.iter().map(|r| r[j]).collect()).collect();
        let f = ols(&["x1", "x2", "x3", "x4", "x5", "x6"], &cols, &y).unwrap();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        let tol = 1e-8;
        for (c, (&b, &se)) in f.coefficients.iter().zip(cert.coefficients.iter().zip(&cert.std_errors)) {
            assert!(rel(c.estimate, b) < tol, "{} {} vs {b}", c.name, c.estimate);
            assert!(rel(c.std_error, se) < tol, "{} se {} vs {se}", c.name, c.std_error);
        }
        assert!(rel(f.root_mse, cert.residual_sd) < tol);
        assert!(rel(f.r2, cert.r_squared) < tol);
        assert_eq!((f.anova.model_df, f.anova.error_df), (cert.model_df, cert.error_df));
        assert!(rel(f.anova.model_ss, cert.model_ss) < tol);
        assert!(rel(f.anova.model_ms, cert.model_ms) < tol);
        assert!(rel(f.anova.error_ss, cert.error_ss) < tol);
        assert!(rel(f.anova.error_ms, cert.error_ms) < tol);
        assert!(rel(f.anova.f_value, cert.f_value) < tol);
        // F(6, 9) = 330.285 has p = 4.984e-10 and t = 4.016 (year) with 9 df has two-sided p = 0.0030368, both
        // from an independent quadrature of the regularised incomplete beta function.
        assert!(rel(f.anova.p_value, 4.984030528e-10) < 1e-6, "{}", f.anova.p_value);
        assert!(rel(f.coefficients[6].p_value, 0.0030368033) < 1e-6, "{}", f.coefficients[6].p_value);
    }
}
