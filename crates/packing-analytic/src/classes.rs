//! Size classes and validated mixtures of them (Eq 2.1).

use crate::error::{in_range, positive, PackingError};
use serde::{Deserialize, Serialize};

/// One size class of a discrete mixture.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SizeClass {
    /// Characteristic diameter in mm (for a sieve fraction: the geometric mean of its sieves).
    pub diameter_mm: f64,
    /// Solid-volume fraction X of the class (Eq 2.1: the fractions sum to 1).
    pub volume_fraction: f64,
    /// Initial packing density of the class alone (solid fraction, `(0, 1]`; Eq 2.11).
    pub initial_packing_density: f64,
}

impl SizeClass {
    /// Initial specific volume V = 1 / rho of the class alone.
    pub fn specific_volume(&self) -> f64 {
        1.0 / self.initial_packing_density
    }

    fn validate(&self, index: usize) -> Result<(), PackingError> {
        let ctx = || format!("size class {} (1-based)", index + 1);
        positive("diameter_mm", ctx, self.diameter_mm)?;
        in_range("volume_fraction", ctx, self.volume_fraction, 0.0, 1.0 + 1e-9, false, "[0, 1]")?;
        in_range("initial_packing_density", ctx, self.initial_packing_density, 0.0, 1.0, true, "(0, 1]")?;
        Ok(())
    }
}

/// Tolerance on the sum of volume fractions accepted by [`Mixture::new`].
pub const FRACTION_SUM_TOLERANCE: f64 = 1e-6;

/// A validated mixture: classes with positive fraction, ordered coarse to fine
/// (`d_1 >= d_2 >= ... >= d_n`, as Eq 2.2 assumes), fractions summing to 1.
///
/// Classes with zero fraction are dropped (an empty sieve is not an error); a mixture with no
/// solid at all is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mixture {
    classes: Vec<SizeClass>,
}

impl Mixture {
    /// Validates `classes` whose fractions already sum to 1 (within [`FRACTION_SUM_TOLERANCE`]).
    pub fn new(classes: &[SizeClass]) -> Result<Self, PackingError> {
        let total = Self::check(classes)?;
        if (total - 1.0).abs() > FRACTION_SUM_TOLERANCE {
            return Err(PackingError::FractionsDoNotSumToOne { total, tolerance: FRACTION_SUM_TOLERANCE });
        }
        Ok(Self::build(classes, total))
    }

    /// Validates `classes` and rescales their fractions to sum to 1.
    pub fn normalised(classes: &[SizeClass]) -> Result<Self, PackingError> {
        let total = Self::check(classes)?;
        Ok(Self::build(classes, total))
    }

    fn check(classes: &[SizeClass]) -> Result<f64, PackingError> {
        for (i, c) in classes.iter().enumerate() {
            c.validate(i)?;
        }
        let total: f64 = classes.iter().map(|c| c.volume_fraction).sum();
        if total <= 0.0 {
            return Err(PackingError::EmptyMixture { classes: classes.len(), total });
        }
        Ok(total)
    }

    fn build(classes: &[SizeClass], total: f64) -> Self {
        let mut v: Vec<SizeClass> = classes
            .iter()
            .filter(|c| c.volume_fraction > 0.0)
            .map(|c| SizeClass { volume_fraction: c.volume_fraction / total, ..*c })
            .collect();
        v.sort_by(|a, b| b.diameter_mm.total_cmp(&a.diameter_mm));
        Mixture { classes: v }
    }

    /// The classes, coarse to fine, with positive fractions summing to 1.
    pub fn classes(&self) -> &[SizeClass] {
        &self.classes
    }

    /// Number of (non-empty) classes.
    pub fn len(&self) -> usize {
        self.classes.len()
    }

    /// Always false: a validated mixture has at least one class.
    pub fn is_empty(&self) -> bool {
        self.classes.is_empty()
    }
}

/// Sieve fractions of a gradation as size classes.
///
/// `sieves_mm` strictly decreasing, `percent_passing` non-increasing in `[0, 100]`; the class
/// between two sieves has the geometric mean diameter and the difference of passing as its
/// fraction (mass and volume fractions coincide when the specific gravity is uniform). The
/// material passing the smallest sieve becomes a pan class of diameter `pan_diameter_mm` (for
/// example half the smallest sieve); it is dropped when `pan_diameter_mm` is `None`. Material
/// retained on the largest sieve is an error (give a sieve with 100 % passing first).
/// `initial_packing_density(d)` gives each class its initial packing density.
pub fn sieve_classes(
    sieves_mm: &[f64],
    percent_passing: &[f64],
    pan_diameter_mm: Option<f64>,
    initial_packing_density: impl Fn(f64) -> f64,
) -> Result<Vec<SizeClass>, PackingError> {
    if sieves_mm.len() != percent_passing.len() || sieves_mm.is_empty() {
        return Err(PackingError::OutOfRange {
            field: "percent_passing",
            context: format!("{} sieves, {} passing values", sieves_mm.len(), percent_passing.len()),
            value: percent_passing.len() as f64,
            range: "one value per sieve, at least one sieve",
        });
    }
    for (i, (&s, &p)) in sieves_mm.iter().zip(percent_passing).enumerate() {
        let ctx = || format!("sieve {} (1-based, {s} mm)", i + 1);
        positive("sieve_mm", ctx, s)?;
        in_range("percent_passing", ctx, p, 0.0, 100.0, false, "[0, 100]")?;
        if i > 0 {
            if s >= sieves_mm[i - 1] {
                return Err(PackingError::OutOfRange {
                    field: "sieve_mm",
                    context: format!("sieve {} (1-based): sizes must decrease", i + 1),
                    value: s,
                    range: "< previous sieve",
                });
            }
            if p > percent_passing[i - 1] + 1e-9 {
                return Err(PackingError::OutOfRange {
                    field: "percent_passing",
                    context: format!("sieve {} (1-based, {s} mm): passing must not increase on a smaller sieve", i + 1),
                    value: p,
                    range: "<= passing of the previous sieve",
                });
            }
        }
    }
    if percent_passing[0] < 100.0 - 1e-9 {
        return Err(PackingError::OutOfRange {
            field: "percent_passing",
            context: format!("largest sieve {} mm: material retained on it has no size", sieves_mm[0]),
            value: percent_passing[0],
            range: "[100, 100] (everything passes the largest sieve)",
        });
    }
    let mut out = Vec::new();
    for i in 1..sieves_mm.len() {
        let d = (sieves_mm[i - 1] * sieves_mm[i]).sqrt();
        let x = (percent_passing[i - 1] - percent_passing[i]) / 100.0;
        out.push(SizeClass { diameter_mm: d, volume_fraction: x, initial_packing_density: initial_packing_density(d) });
    }
    if let Some(pan) = pan_diameter_mm {
        positive("pan_diameter_mm", || "pan class".into(), pan)?;
        let x = percent_passing[percent_passing.len() - 1] / 100.0;
        out.push(SizeClass {
            diameter_mm: pan,
            volume_fraction: x,
            initial_packing_density: initial_packing_density(pan),
        });
    }
    Ok(out)
}

/// A binary test mixture: a 10 mm class with volume fraction `x_coarse` and packing density
/// `rho_c`, and a `10 ratio` mm class with the rest at `rho_f` (shared by the model tests).
#[cfg(test)]
pub(crate) fn binary_for_tests(ratio: f64, x_coarse: f64, rho_c: f64, rho_f: f64) -> Mixture {
    Mixture::new(&[
        SizeClass { diameter_mm: 10.0, volume_fraction: x_coarse, initial_packing_density: rho_c },
        SizeClass { diameter_mm: 10.0 * ratio, volume_fraction: 1.0 - x_coarse, initial_packing_density: rho_f },
    ])
    .unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(d: f64, x: f64) -> SizeClass {
        SizeClass { diameter_mm: d, volume_fraction: x, initial_packing_density: 0.6 }
    }

    #[test]
    fn orders_and_drops_empty() {
        let m = Mixture::new(&[c(1.0, 0.5), c(4.0, 0.0), c(2.0, 0.5)]).unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m.classes()[0].diameter_mm, 2.0);
    }

    #[test]
    fn refuses_bad_input() {
        assert!(matches!(Mixture::new(&[]), Err(PackingError::EmptyMixture { .. })));
        assert!(matches!(Mixture::new(&[c(1.0, 0.0)]), Err(PackingError::EmptyMixture { .. })));
        assert!(matches!(Mixture::new(&[c(1.0, 0.7)]), Err(PackingError::FractionsDoNotSumToOne { .. })));
        let e = Mixture::new(&[c(f64::NAN, 1.0)]).unwrap_err();
        assert!(e.to_string().contains("diameter_mm"), "{e}");
        let e = Mixture::new(&[SizeClass { initial_packing_density: 1.2, ..c(1.0, 1.0) }]).unwrap_err();
        assert!(e.to_string().contains("initial_packing_density"), "{e}");
        let e = Mixture::new(&[c(1.0, -0.1), c(2.0, 1.1)]).unwrap_err();
        assert!(e.to_string().contains("volume_fraction"), "{e}");
        assert!((Mixture::normalised(&[c(1.0, 0.7)]).unwrap().classes()[0].volume_fraction - 1.0).abs() < 1e-15);
    }

    #[test]
    fn sieve_fractions() {
        let v = sieve_classes(&[4.0, 2.0, 1.0], &[100.0, 40.0, 10.0], Some(0.5), |_| 0.6).unwrap();
        assert_eq!(v.len(), 3);
        assert!((v[0].diameter_mm - 8f64.sqrt()).abs() < 1e-12);
        assert!((v[0].volume_fraction - 0.6).abs() < 1e-12);
        assert!((v[2].volume_fraction - 0.1).abs() < 1e-12);
        assert!(sieve_classes(&[4.0, 2.0], &[100.0, 101.0], None, |_| 0.6).is_err());
        assert!(sieve_classes(&[4.0, 4.0], &[100.0, 50.0], None, |_| 0.6).is_err());
        assert!(sieve_classes(&[4.0, 2.0], &[90.0, 50.0], None, |_| 0.6).is_err());
        assert!(sieve_classes(&[4.0, 2.0], &[100.0, f64::NAN], None, |_| 0.6).is_err());
    }
}
