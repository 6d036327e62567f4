//! The validated [`Gradation`] type: sieve sizes in mm with cumulative percent passing.

use crate::error::GradationError;
use serde::{Deserialize, Serialize};

/// Percent passing within this many percentage points of 0 or 100 is treated as exactly 0 or 100
/// when deciding whether a size beyond the sieve range is known (a lab sheet's `100.0` may be
/// `99.999 999` after a blend's arithmetic).
pub const PASSING_EPS_PCT: f64 = 1e-9;

/// A sieve analysis: strictly decreasing sieve sizes (mm) with non-increasing cumulative percent
/// passing in `[0, 100]`. The basis (mass or volume) is the caller's; a blend of stockpiles of
/// different specific gravities is on a mass basis unless converted with
/// [`crate::blend::mass_to_volume_pct`].
///
/// # Example
/// ```
/// use gradation::Gradation;
/// let g = Gradation::new(vec![12.5, 9.5, 4.75, 2.36], vec![100.0, 97.0, 30.0, 16.0]).unwrap();
/// // log-linear interpolation at the quarter-inch half sieve
/// let p = g.passing_at(6.25).unwrap();
/// assert!(p > 30.0 && p < 97.0);
/// assert!(Gradation::new(vec![9.5, 12.5], vec![90.0, 100.0]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gradation {
    sieves_mm: Vec<f64>,
    #[serde(rename = "passing_pct")]
    percent_passing: Vec<f64>,
}

impl Gradation {
    /// Validates and builds a gradation. Errors name the sieve and the value: empty input,
    /// length mismatch, NaN/infinite values, non-positive or duplicate or non-decreasing sieves,
    /// passing outside `[0, 100]`, passing that increases on a finer sieve.
    pub fn new(sieves_mm: Vec<f64>, mut percent_passing: Vec<f64>) -> Result<Gradation, GradationError> {
        // -0 % (typed as such) is 0 %: otherwise it prints as "-0.0".
        for p in percent_passing.iter_mut() {
            *p += 0.0;
        }
        if sieves_mm.len() != percent_passing.len() {
            return Err(GradationError::LengthMismatch { sieves: sieves_mm.len(), passing: percent_passing.len() });
        }
        if sieves_mm.is_empty() {
            return Err(GradationError::Empty);
        }
        for (index, &s) in sieves_mm.iter().enumerate() {
            if !s.is_finite() {
                return Err(GradationError::NotFinite { field: "sieve_mm", index, value: s });
            }
            if s <= 0.0 {
                return Err(GradationError::NonPositiveSieve { index, sieve_mm: s });
            }
        }
        for (index, &p) in percent_passing.iter().enumerate() {
            if !p.is_finite() {
                return Err(GradationError::NotFinite { field: "percent_passing", index, value: p });
            }
        }
        for i in 1..sieves_mm.len() {
            let (prev, s) = (sieves_mm[i - 1], sieves_mm[i]);
            if s == prev {
                return Err(GradationError::DuplicateSieve { sieve_mm: s, first: i - 1, second: i });
            }
            if let Some(j) = sieves_mm[..i].iter().position(|&x| x == s) {
                return Err(GradationError::DuplicateSieve { sieve_mm: s, first: j, second: i });
            }
            if s > prev {
                return Err(GradationError::SievesNotDecreasing { sieve_mm: s, previous_mm: prev });
            }
        }
        for (i, &p) in percent_passing.iter().enumerate() {
            if !(0.0..=100.0).contains(&p) {
                return Err(GradationError::PassingOutOfRange { sieve_mm: sieves_mm[i], value: p });
            }
            if i > 0 && p > percent_passing[i - 1] {
                return Err(GradationError::NonMonotonePassing {
                    sieve_mm: sieves_mm[i],
                    value: p,
                    coarser_mm: sieves_mm[i - 1],
                    coarser_value: percent_passing[i - 1],
                });
            }
        }
        Ok(Gradation { sieves_mm, percent_passing })
    }

    /// Builds from `(sieve_mm, percent_passing)` pairs.
    pub fn from_pairs(pairs: &[(f64, f64)]) -> Result<Gradation, GradationError> {
        Gradation::new(pairs.iter().map(|p| p.0).collect(), pairs.iter().map(|p| p.1).collect())
    }

    /// Sieve sizes in mm, coarse to fine.
    pub fn sieves_mm(&self) -> &[f64] {
        &self.sieves_mm
    }

    /// Cumulative percent passing on each sieve.
    pub fn percent_passing(&self) -> &[f64] {
        &self.percent_passing
    }

    /// Number of sieves.
    pub fn len(&self) -> usize {
        self.sieves_mm.len()
    }

    /// Always false (a gradation has at least one sieve); present for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.sieves_mm.is_empty()
    }

    /// Cumulative percent retained on each sieve: `100 - passing`.
    pub fn percent_retained(&self) -> Vec<f64> {
        self.percent_passing.iter().map(|p| 100.0 - p).collect()
    }

    /// Percent retained on each sieve individually (the sieve fraction between this sieve and
    /// the next coarser one): `P(i-1) - P(i)`, with `P(-1) = 100` above the top sieve. The pan
    /// (material finer than the finest sieve) is [`Gradation::pan_pct`]; the values and the pan
    /// sum to 100.
    pub fn retained_per_fraction(&self) -> Vec<f64> {
        let mut prev = 100.0;
        self.percent_passing
            .iter()
            .map(|&p| {
                let r = prev - p;
                prev = p;
                r
            })
            .collect()
    }

    /// Percent finer than the finest sieve (the pan).
    pub fn pan_pct(&self) -> f64 {
        *self.percent_passing.last().unwrap_or(&0.0)
    }

    /// Coarsest sieve (mm).
    pub fn coarsest_mm(&self) -> f64 {
        self.sieves_mm[0]
    }

    /// Finest sieve (mm).
    pub fn finest_mm(&self) -> f64 {
        *self.sieves_mm.last().unwrap_or(&0.0)
    }

    /// Percent passing at any size, interpolated linearly in log size between the two
    /// neighbouring sieves (the usual lab convention, e.g. the Bailey calculators' `passingAt`),
    /// exact at the sieves. Above the top sieve the answer is 100 only when the top sieve passes
    /// 100 %; below the finest sieve it is 0 only when the finest passes 0 %; otherwise the size
    /// is refused with [`GradationError::OutsideSieveRange`].
    pub fn passing_at(&self, size_mm: f64) -> Result<f64, GradationError> {
        if !size_mm.is_finite() || size_mm <= 0.0 {
            return Err(GradationError::InvalidParameter { field: "size_mm", value: size_mm, range: "finite and > 0" });
        }
        let outside = || GradationError::OutsideSieveRange {
            size_mm,
            finest_mm: self.finest_mm(),
            coarsest_mm: self.coarsest_mm(),
        };
        let n = self.sieves_mm.len();
        if size_mm >= self.sieves_mm[0] {
            if size_mm == self.sieves_mm[0] {
                return Ok(self.percent_passing[0]);
            }
            return if self.percent_passing[0] >= 100.0 - PASSING_EPS_PCT { Ok(100.0) } else { Err(outside()) };
        }
        if size_mm <= self.sieves_mm[n - 1] {
            if size_mm == self.sieves_mm[n - 1] {
                return Ok(self.percent_passing[n - 1]);
            }
            return if self.percent_passing[n - 1] <= PASSING_EPS_PCT { Ok(0.0) } else { Err(outside()) };
        }
        // sieves decrease: find i with s[i] > size >= s[i+1]
        let i = self.sieves_mm.iter().position(|&s| s <= size_mm).unwrap_or(n - 1) - 1;
        let (s0, s1) = (self.sieves_mm[i], self.sieves_mm[i + 1]);
        let (p0, p1) = (self.percent_passing[i], self.percent_passing[i + 1]);
        if size_mm == s1 {
            return Ok(p1);
        }
        let t = (size_mm.ln() - s1.ln()) / (s0.ln() - s1.ln());
        Ok(p1 + t * (p0 - p1))
    }

    /// The same gradation on another set of sieves (each evaluated with [`Gradation::passing_at`]).
    pub fn resample(&self, sieves_mm: &[f64]) -> Result<Gradation, GradationError> {
        let p = sieves_mm.iter().map(|&s| self.passing_at(s)).collect::<Result<Vec<_>, _>>()?;
        Gradation::new(sieves_mm.to_vec(), p)
    }

    /// Size (mm) at which the passing equals `percent` (inverse of the log-linear interpolation);
    /// `None` when the curve does not reach it inside the sieve range.
    pub fn size_at_passing(&self, percent: f64) -> Option<f64> {
        for i in 0..self.sieves_mm.len().saturating_sub(1) {
            let (p0, p1) = (self.percent_passing[i], self.percent_passing[i + 1]);
            if p0 >= percent && percent >= p1 && p0 > p1 {
                let t = (percent - p1) / (p0 - p1);
                let (l0, l1) = (self.sieves_mm[i].ln(), self.sieves_mm[i + 1].ln());
                return Some((l1 + t * (l0 - l1)).exp());
            }
        }
        None
    }
}

impl<'de> Deserialize<'de> for Gradation {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Raw {
            sieves_mm: Vec<f64>,
            percent_passing: Vec<f64>,
        }
        let r = Raw::deserialize(d)?;
        Gradation::new(r.sieves_mm, r.percent_passing).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g() -> Gradation {
        Gradation::new(vec![12.5, 9.5, 4.75, 2.36, 1.18], vec![100.0, 97.0, 30.0, 16.0, 2.0]).unwrap()
    }

    /// -0 % is stored as +0 (so that it prints as 0), and errors give the zero-based index.
    #[test]
    fn negative_zero_and_indexed_errors() {
        let g = Gradation::new(vec![4.75, 2.36], vec![100.0, -0.0]).unwrap();
        assert!(g.percent_passing()[1].is_sign_positive());
        let e = Gradation::new(vec![4.75, 2.36], vec![100.0, f64::NAN]).unwrap_err().to_string();
        assert!(e.contains("percent_passing[1] (zero-based)"), "{e}");
    }

    #[test]
    fn retained_and_pan_sum_to_100() {
        let g = g();
        let s: f64 = g.retained_per_fraction().iter().sum::<f64>() + g.pan_pct();
        assert!((s - 100.0).abs() < 1e-12);
        assert_eq!(g.retained_per_fraction()[2], 67.0);
    }

    #[test]
    fn interpolation_log_linear() {
        let g = g();
        // halfway in log between 9.5 and 4.75
        let mid = (9.5f64 * 4.75).sqrt();
        assert!((g.passing_at(mid).unwrap() - 63.5).abs() < 1e-12);
        assert_eq!(g.passing_at(19.0).unwrap(), 100.0);
        assert!(matches!(g.passing_at(0.6), Err(GradationError::OutsideSieveRange { .. })));
        assert!(g.passing_at(f64::NAN).is_err());
        let s = g.size_at_passing(63.5).unwrap();
        assert!((s - mid).abs() < 1e-12);
    }
}
