//! Min-max normalisation (Tables 4.10/4.13) and the Box-Cox transformation with a lambda search
//! (Eq 5.13, Neter et al. 1996; corrected: the power form holds for lambda != 0, not only lambda > 0).

use crate::error::{finite, MixDesignError};
use crate::stats::ols::ols;
use serde::{Deserialize, Serialize};

/// The range a min-max normalisation used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MinMax {
    /// Smallest value of the set.
    pub min: f64,
    /// Largest value of the set.
    pub max: f64,
}

impl MinMax {
    /// (x - min) / (max - min).
    pub fn normalise(&self, x: f64) -> f64 {
        (x - self.min) / (self.max - self.min)
    }
    /// The inverse: min + z (max - min).
    pub fn denormalise(&self, z: f64) -> f64 {
        self.min + z * (self.max - self.min)
    }
}

/// Min-max normalisation over a set, (x - min)/(max - min), as the dissertation normalises initial
/// density and compaction slope over its 15 mixtures (Tables 4.10 and 4.13; notes-ch3-5 verified the
/// residual RMS against the printed Root MSE). A set of zero width is refused.
pub fn min_max_normalise(values: &[f64]) -> Result<(Vec<f64>, MinMax), MixDesignError> {
    if values.len() < 2 {
        return Err(MixDesignError::TooFewPoints {
            what: "min-max normalisation".into(),
            needed: 2,
            found: values.len(),
        });
    }
    for (i, &v) in values.iter().enumerate() {
        finite("value", v, &format!("min-max normalisation, item {i}"))?;
    }
    let min = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if max <= min {
        return Err(MixDesignError::OutOfRange {
            field: "values",
            value: min,
            range: "a set with max > min",
            context: "min-max normalisation of a zero-width set".into(),
        });
    }
    let mm = MinMax { min, max };
    Ok((values.iter().map(|&v| mm.normalise(v)).collect(), mm))
}

/// Box-Cox transform (Eq 5.13, corrected): (y^lambda - 1)/lambda for lambda != 0, ln y for lambda = 0.
/// Needs y > 0.
pub fn box_cox(y: f64, lambda: f64) -> Result<f64, MixDesignError> {
    if y.is_nan() || y <= 0.0 || !y.is_finite() {
        return Err(MixDesignError::OutOfRange { field: "y", value: y, range: "(0, inf)", context: "Box-Cox".into() });
    }
    finite("lambda", lambda, "Box-Cox")?;
    Ok(if lambda == 0.0 { y.ln() } else { (y.powf(lambda) - 1.0) / lambda })
}

/// The inverse used by Table 5.5: y = (1 + lambda z)^(1/lambda) (exp z for lambda = 0). Refused where
/// 1 + lambda z <= 0 (outside the range of the transform).
pub fn box_cox_inverse(z: f64, lambda: f64) -> Result<f64, MixDesignError> {
    finite("z", z, "inverse Box-Cox")?;
    finite("lambda", lambda, "inverse Box-Cox")?;
    if lambda == 0.0 {
        return Ok(z.exp());
    }
    let b = 1.0 + lambda * z;
    if b <= 0.0 {
        return Err(MixDesignError::OutOfRange {
            field: "z",
            value: z,
            range: "1 + lambda z > 0",
            context: format!("inverse Box-Cox with lambda {lambda}"),
        });
    }
    Ok(b.powf(1.0 / lambda))
}

/// Result of a lambda search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxCoxSearch {
    /// The lambda of largest profile log-likelihood.
    pub best_lambda: f64,
    /// (lambda, profile log-likelihood) over the grid.
    pub profile: Vec<(f64, f64)>,
}

/// Profile-likelihood search of the Box-Cox lambda for a regression of y on `columns` (Box and Cox
/// 1964; Neter et al. 1996 Sec 3.9): L(lambda) = -n/2 ln(SSE(lambda)/n) + (lambda - 1) sum ln y, over the
/// grid `lo, lo + step, ..., hi` (the dissertation searched -5..5; its results 3 and 2.75 suggest a
/// 0.25 step).
pub fn box_cox_search(
    columns: &[Vec<f64>],
    y: &[f64],
    lo: f64,
    hi: f64,
    step: f64,
) -> Result<BoxCoxSearch, MixDesignError> {
    if !step.is_finite() || step <= 0.0 || !lo.is_finite() || !hi.is_finite() || hi < lo {
        return Err(MixDesignError::InvalidParams(format!(
            "Box-Cox grid needs lo <= hi, step > 0; got {lo}, {hi}, {step}"
        )));
    }
    let nsteps = ((hi - lo) / step).round() as usize;
    if nsteps > 100_000 {
        return Err(MixDesignError::InvalidParams(format!("Box-Cox grid of {nsteps} points is too fine")));
    }
    let names: Vec<String> = (0..columns.len()).map(|j| format!("x{j}")).collect();
    let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let sum_ln: f64 = y.iter().map(|&v| v.ln()).sum();
    let n = y.len() as f64;
    let mut profile = Vec::with_capacity(nsteps + 1);
    for s in 0..=nsteps {
        let lambda = lo + s as f64 * step;
        let z = y.iter().map(|&v| box_cox(v, lambda)).collect::<Result<Vec<_>, _>>()?;
        let fit = ols(&name_refs, columns, &z)?;
        let ll = -0.5 * n * (fit.anova.error_ss / n).ln() + (lambda - 1.0) * sum_ln;
        profile.push((lambda, ll));
    }
    let best = profile.iter().cloned().fold((f64::NAN, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    if !best.1.is_finite() {
        return Err(MixDesignError::InvalidParams("Box-Cox profile is not finite (perfect fit?)".into()));
    }
    Ok(BoxCoxSearch { best_lambda: best.0, profile })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation() {
        let (z, mm) = min_max_normalise(&[2.0, 4.0, 3.0]).unwrap();
        assert_eq!(z, vec![0.0, 1.0, 0.5]);
        assert_eq!(mm.denormalise(0.5), 3.0);
        assert!(min_max_normalise(&[1.0, 1.0]).is_err());
        assert!(min_max_normalise(&[1.0, f64::NAN]).is_err());
        assert!(min_max_normalise(&[1.0]).is_err());
    }

    #[test]
    fn box_cox_round_trip_and_domain() {
        for &l in &[-2.0, 0.0, 0.5, 2.75, 3.0] {
            let z = box_cox(80.0, l).unwrap();
            assert!((box_cox_inverse(z, l).unwrap() - 80.0).abs() < 1e-10 * 80.0);
        }
        assert!(box_cox(0.0, 1.0).is_err());
        assert!(box_cox(-1.0, 1.0).is_err());
        assert!(box_cox_inverse(-1.0, 2.0).is_err());
    }

    #[test]
    fn search_recovers_a_known_power() {
        // y^3 is exactly linear in x (plus a deterministic wobble): the search must pick lambda near 3.
        let x: Vec<f64> = (0..40).map(|i| i as f64 / 39.0).collect();
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, &v)| (50000.0 + 90000.0 * v + 300.0 * ((i * 7 % 11) as f64 - 5.0)).cbrt())
            .collect();
        let s = box_cox_search(&[x], &y, -5.0, 5.0, 0.25).unwrap();
        assert!((s.best_lambda - 3.0).abs() <= 0.5, "{}", s.best_lambda);
        assert_eq!(s.profile.len(), 41);
        assert!(box_cox_search(&[vec![1.0, 2.0, 3.0]], &[1.0, -2.0, 3.0], -1.0, 1.0, 0.5).is_err());
    }
}
