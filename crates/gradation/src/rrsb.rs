//! Rosin-Rammler-Sperling-Bennett (RRSB, Weibull) fit of a gradation.
//!
//! Model (dissertation Eq 2.16, Eq 3.13 corrected per ERRATA, Eq 4.10):
//! `P_pass(d) = 100 [1 - exp(-(d / d_r)^n)]`, equivalently `P_ret(d) = 100 exp(-(d / d_r)^n)`.
//! `d_r` (the dissertation's `D_m`, `s_rp`, `d_r`) is the size with 63.2 % passing and `n` the
//! spread. The printed Eq 3.13 (`100 - e^...`) is garbled; Eq 2.16 calls `d_m` a "mean size",
//! but it is this scale parameter.
//!
//! The fit is ordinary (unweighted) nonlinear least squares on the cumulative curve, solved by
//! Levenberg-Marquardt in `(ln d_r, ln n)` (which keeps both positive) with the analytic
//! Jacobian, started from the linearised Weibull-plot fit `ln(-ln R) = n ln d - n ln d_r`. It is
//! written by hand: the problem has two unknowns and a closed-form Jacobian, so the 2x2 normal
//! equations are solved directly and no optimisation crate is needed.
//!
//! [`FitBasis`] selects % passing or % retained. For an unweighted fit of the cumulative curve
//! the two give the same residuals up to sign, hence the same parameters; the option is kept
//! explicit because Tables 2.3 and 4.8 state different bases (ERRATA) and a weighted variant
//! would differ. What changes the result is the sieve set ([`SieveSelection`]): Table 2.3 fits
//! all nine sieves including the 12.5 mm / 100 % point, Table 4.8 drops the 12.5 mm sieve.
//!
//! Accuracy: the iteration stops when the relative decrease of the sum of squares falls below
//! `1e-15` or the step in `(ln d_r, ln n)` below `1e-12`; on noise-free synthetic RRSB data it
//! recovers `d_r` and `n` to better than `1e-8` relative (tested).
//!
//! Refused (with [`GradationError::FitDegenerate`]): fewer than two sieves with passing strictly
//! between 0 and 100 (a step or a single point does not determine two parameters), or a fit
//! whose spread runs away above [`MAX_SPREAD_N`] (a zero-width distribution).

use crate::curve::Gradation;
use crate::error::GradationError;
use serde::Serialize;

/// Above this spread the distribution is treated as a step (zero width) and the fit refused.
pub const MAX_SPREAD_N: f64 = 50.0;
/// Passing within this of 0 or 100 does not count as an interior point.
const INTERIOR_EPS: f64 = 1e-9;

/// Which cumulative curve the residuals are taken on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FitBasis {
    /// Cumulative % passing (Eq 2.16, 3.13; Table 2.3).
    #[default]
    PercentPassing,
    /// Cumulative % retained (Eq 4.10; Table 4.8).
    PercentRetained,
}

/// Which sieves enter the fit.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub enum SieveSelection {
    /// Every sieve of the gradation, including 100 % and 0 % points (Table 2.3, section 3.5).
    #[default]
    All,
    /// Sieves no larger than this size (Table 4.8: 9.5 mm, i.e. 12.5 mm dropped).
    AtMostMm(f64),
    /// Exactly these sieves (each must be in the gradation's range; interpolated if absent).
    Only(Vec<f64>),
}

/// Options of [`fit`].
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct RrsbOptions {
    /// Residual basis.
    pub basis: FitBasis,
    /// Sieve set.
    pub sieves: SieveSelection,
}

/// A fitted RRSB curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RrsbFit {
    /// Size parameter `d_r` (mm): 63.2 % passing.
    pub d_r_mm: f64,
    /// Spread `n` (dimensionless).
    pub n: f64,
    /// Root-mean-square residual in percentage points over the fitted sieves.
    pub rms_residual: f64,
    /// Number of sieves fitted.
    pub n_points: usize,
    /// Levenberg-Marquardt iterations used.
    pub iterations: usize,
}

impl RrsbFit {
    /// Percent passing of the fitted curve at `size_mm`.
    pub fn passing_at(&self, size_mm: f64) -> f64 {
        rrsb_passing(size_mm, self.d_r_mm, self.n)
    }
}

/// The RRSB law as cumulative percent passing by mass at `size_mm`, `P(d) = 100 [1 - exp(-(d/d_r)^n)]`
/// (Eq 2.16; Eq 3.13 corrected per ERRATA), `d_r_mm` the size with 63.2 % passing and `n` the spread. The
/// cumulative percent retained of Eqs 4.10 and 5.9, `R(d) = 100 exp(-(d/d_r)^n)`, is `100 - P(d)`. The
/// workspace's one home of the law: the fit here and `shape-study`'s particle sizes call it.
pub fn rrsb_passing(size_mm: f64, d_r_mm: f64, n: f64) -> f64 {
    100.0 * (1.0 - (-(size_mm / d_r_mm).powf(n)).exp())
}

fn select(g: &Gradation, sel: &SieveSelection) -> Result<Vec<(f64, f64)>, GradationError> {
    let pts: Vec<(f64, f64)> = match sel {
        SieveSelection::All => g.sieves_mm().iter().copied().zip(g.percent_passing().iter().copied()).collect(),
        SieveSelection::AtMostMm(m) => {
            if !m.is_finite() || *m <= 0.0 {
                return Err(GradationError::InvalidParameter { field: "sieves.at_most_mm", value: *m, range: "> 0" });
            }
            g.sieves_mm()
                .iter()
                .copied()
                .zip(g.percent_passing().iter().copied())
                .filter(|(s, _)| *s <= m * (1.0 + 1e-12))
                .collect()
        }
        SieveSelection::Only(v) => v.iter().map(|&s| g.passing_at(s).map(|p| (s, p))).collect::<Result<_, _>>()?,
    };
    Ok(pts)
}

/// Fits the RRSB curve to a gradation (see the module docs for the method and its accuracy).
pub fn fit(g: &Gradation, opts: &RrsbOptions) -> Result<RrsbFit, GradationError> {
    let pts = select(g, &opts.sieves)?;
    fit_points(&pts, opts.basis)
}

/// Fits the RRSB curve to `(size_mm, percent_passing)` points.
pub fn fit_points(pts: &[(f64, f64)], basis: FitBasis) -> Result<RrsbFit, GradationError> {
    let interior: Vec<(f64, f64)> =
        pts.iter().copied().filter(|&(_, p)| p > INTERIOR_EPS && p < 100.0 - INTERIOR_EPS).collect();
    if interior.len() < 2 {
        return Err(GradationError::FitDegenerate {
            reason: format!(
                "need at least two sieves with passing strictly between 0 and 100 %, got {} \
                 (a one-size or step gradation has no spread)",
                interior.len()
            ),
        });
    }
    for &(s, p) in pts {
        if !s.is_finite() || s <= 0.0 || !p.is_finite() || !(0.0..=100.0).contains(&p) {
            return Err(GradationError::FitDegenerate { reason: format!("invalid point ({s} mm, {p} %)") });
        }
    }
    // Linearised start: y = ln(-ln(1 - P/100)) = n x - n ln d_r, x = ln d.
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for &(s, p) in &interior {
        let x = s.ln();
        let y = (-(1.0 - p / 100.0).ln()).ln();
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let m = interior.len() as f64;
    let den = m * sxx - sx * sx;
    let mut n0 = if den.abs() > 1e-300 { (m * sxy - sx * sy) / den } else { 1.0 };
    if !n0.is_finite() || n0 <= 0.01 {
        n0 = 1.0;
    }
    let c = (sy - n0 * sx) / m; // = -n ln d_r
    let mut a = -c / n0; // ln d_r
    if !a.is_finite() {
        a = interior[0].0.ln();
    }
    let mut b = n0.min(MAX_SPREAD_N).ln(); // ln n
    let sign = match basis {
        FitBasis::PercentPassing => 1.0,
        FitBasis::PercentRetained => -1.0,
    };
    // residual r = sign (P_data - P_model): retained residuals are -(passing residuals).
    let sse_of = |a: f64, b: f64| -> f64 {
        let (dr, n) = (a.exp(), b.exp());
        pts.iter().map(|&(s, p)| (sign * (p - rrsb_passing(s, dr, n))).powi(2)).sum()
    };
    let mut sse = sse_of(a, b);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let max_iter = 500;
    let mut converged = false;
    while iterations < max_iter {
        iterations += 1;
        let (dr, n) = (a.exp(), b.exp());
        // J = d(model)/d(a,b) on the chosen basis; residual r = sign (p - model_pass)
        let (mut jtj00, mut jtj01, mut jtj11, mut jtr0, mut jtr1) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(s, p) in pts {
            let u = (s / dr).powf(n);
            let e = (-u).exp();
            let model = 100.0 * (1.0 - e);
            let da = -100.0 * e * u * n * sign;
            let db = 100.0 * e * u * (s / dr).ln() * n * sign;
            let r = sign * (p - model);
            jtj00 += da * da;
            jtj01 += da * db;
            jtj11 += db * db;
            jtr0 += da * r;
            jtr1 += db * r;
        }
        let mut accepted = false;
        for _ in 0..60 {
            let (m00, m11) = (jtj00 * (1.0 + lambda) + 1e-300, jtj11 * (1.0 + lambda) + 1e-300);
            let det = m00 * m11 - jtj01 * jtj01;
            if det.abs() < 1e-300 || !det.is_finite() {
                lambda *= 10.0;
                continue;
            }
            let da = (m11 * jtr0 - jtj01 * jtr1) / det;
            let db = (m00 * jtr1 - jtj01 * jtr0) / det;
            let (na, nb) = (a + da, b + db);
            let nsse = if na.is_finite() && nb.is_finite() && nb < MAX_SPREAD_N.ln() + 2.0 {
                sse_of(na, nb)
            } else {
                f64::INFINITY
            };
            if nsse.is_finite() && nsse <= sse {
                let rel = (sse - nsse) / sse.max(1e-300);
                let step = da.abs().max(db.abs());
                a = na;
                b = nb;
                sse = nsse;
                lambda = (lambda / 3.0).max(1e-12);
                accepted = true;
                if rel < 1e-15 || step < 1e-12 {
                    converged = true;
                }
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            // no descent direction left: at a minimum to machine precision
            converged = true;
        }
        if converged {
            break;
        }
    }
    let (d_r_mm, n) = (a.exp(), b.exp());
    let rms_residual = (sse / pts.len() as f64).sqrt();
    if !converged {
        return Err(GradationError::FitNotConverged { iterations, rms_residual });
    }
    if !(d_r_mm.is_finite() && n.is_finite()) || n > MAX_SPREAD_N {
        return Err(GradationError::FitDegenerate {
            reason: format!("spread n ran away to {n:.3e} (> {MAX_SPREAD_N}): the gradation is a step (zero width)"),
        });
    }
    Ok(RrsbFit { d_r_mm, n, rms_residual, n_points: pts.len(), iterations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_synthetic() {
        let sieves = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];
        let pts: Vec<(f64, f64)> = sieves.iter().map(|&s| (s, rrsb_passing(s, 4.2, 0.93))).collect();
        let f = fit_points(&pts, FitBasis::PercentPassing).unwrap();
        assert!((f.d_r_mm - 4.2).abs() < 1e-8 * 4.2, "{f:?}");
        assert!((f.n - 0.93).abs() < 1e-8, "{f:?}");
        let r = fit_points(&pts, FitBasis::PercentRetained).unwrap();
        assert!((r.d_r_mm - f.d_r_mm).abs() < 1e-9);
    }

    #[test]
    fn refuses_steps() {
        let pts = [(9.5, 100.0), (4.75, 0.0)];
        assert!(matches!(fit_points(&pts, FitBasis::PercentPassing), Err(GradationError::FitDegenerate { .. })));
        let pts = [(9.5, 100.0), (6.0, 50.0), (4.75, 0.0)];
        assert!(fit_points(&pts, FitBasis::PercentPassing).is_err());
    }
}

#[cfg(test)]
mod selection_tests {
    use super::*;

    #[test]
    fn sieve_selection_is_explicit() {
        let sieves = [12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];
        let p: Vec<f64> = sieves.iter().map(|&s| rrsb_passing(s, 3.0, 0.8)).collect();
        let mut p2 = p.clone();
        p2[0] = 100.0; // a 12.5 mm point off the curve
        let g = Gradation::new(sieves.to_vec(), p2).unwrap();
        let all = fit(&g, &RrsbOptions::default()).unwrap();
        let dropped = fit(&g, &RrsbOptions { sieves: SieveSelection::AtMostMm(9.5), ..Default::default() }).unwrap();
        let only =
            fit(&g, &RrsbOptions { sieves: SieveSelection::Only(sieves[1..].to_vec()), ..Default::default() }).unwrap();
        assert_eq!(dropped.n_points, 8);
        assert!((dropped.d_r_mm - 3.0).abs() < 1e-8 && (only.d_r_mm - dropped.d_r_mm).abs() < 1e-12);
        assert!((all.d_r_mm - 3.0).abs() > 1e-4, "the 12.5 mm point must move the fit");
        let two_points = RrsbOptions { sieves: SieveSelection::Only(vec![50.0, 0.01]), ..Default::default() };
        assert!(fit(&g, &two_points).is_err());
    }
}
