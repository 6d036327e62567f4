//! Particle count per sieve fraction, for building DEM samples (dissertation Eq 3.14, corrected).
//!
//! Printed: `N = 3 V (p_{m+1} - p_m) / (4 pi ((D_{m+1} + D_m)/2)^3)`, which is the count of
//! spheres of *radius* `(D_{m+1}+D_m)/2`; with `D` a sieve opening (a diameter) it is off by a
//! factor of 8 (ERRATA). Implemented: the particle volume of the fraction's mean diameter
//! `D_bar = (D_upper + D_lower)/2`, `N = V p / (pi D_bar^3 / 6)`, where `p` is the fraction's
//! share of the solid volume (volume basis: the gradation's percentages, which equal mass
//! percentages when the fractions share one specific gravity).

use crate::curve::Gradation;
use crate::error::GradationError;
use serde::Serialize;
use std::f64::consts::PI;

/// Count of one sieve fraction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FractionCount {
    /// Upper sieve (mm).
    pub upper_mm: f64,
    /// Lower sieve (mm).
    pub lower_mm: f64,
    /// Mean diameter `(upper + lower) / 2` (mm).
    pub mean_diameter_mm: f64,
    /// Share of the total solid volume, fraction.
    pub volume_fraction: f64,
    /// Number of spheres of the mean diameter (not rounded).
    pub count: f64,
}

/// Particle counts of every sieve fraction between the top sieve and `min_size_mm`
/// (fractions whose lower sieve is below `min_size_mm`, and the pan, are not counted: the
/// dissertation's DEM keeps only particles coarser than the PCS). `solid_volume_mm3` is the
/// total solid volume of the whole gradation. The fraction above the top sieve has no upper
/// bound, so a top sieve passing less than 100 % is refused.
pub fn particle_counts(
    g: &Gradation,
    solid_volume_mm3: f64,
    min_size_mm: f64,
) -> Result<Vec<FractionCount>, GradationError> {
    if !solid_volume_mm3.is_finite() || solid_volume_mm3 <= 0.0 {
        return Err(GradationError::InvalidParameter {
            field: "solid_volume_mm3",
            value: solid_volume_mm3,
            range: "finite and > 0",
        });
    }
    if !min_size_mm.is_finite() || min_size_mm <= 0.0 {
        return Err(GradationError::InvalidParameter {
            field: "min_size_mm",
            value: min_size_mm,
            range: "finite and > 0",
        });
    }
    if g.percent_passing()[0] < 100.0 - crate::curve::PASSING_EPS_PCT {
        return Err(GradationError::InvalidParameter {
            field: "percent_passing on the top sieve",
            value: g.percent_passing()[0],
            range: "100 (the fraction above the top sieve has no size bound)",
        });
    }
    let s = g.sieves_mm();
    let p = g.percent_passing();
    let mut out = Vec::new();
    for i in 1..s.len() {
        if s[i] < min_size_mm * (1.0 - 1e-12) {
            break;
        }
        let vf = (p[i - 1] - p[i]) / 100.0;
        let d = 0.5 * (s[i - 1] + s[i]);
        out.push(FractionCount {
            upper_mm: s[i - 1],
            lower_mm: s[i],
            mean_diameter_mm: d,
            volume_fraction: vf,
            count: solid_volume_mm3 * vf / (PI * d.powi(3) / 6.0),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_fraction_volume_is_conserved() {
        let g = Gradation::new(vec![12.5, 9.5, 4.75], vec![100.0, 50.0, 0.0]).unwrap();
        let c = particle_counts(&g, 1.0e6, 2.36).unwrap();
        assert_eq!(c.len(), 2);
        let v: f64 = c.iter().map(|f| f.count * PI * f.mean_diameter_mm.powi(3) / 6.0).sum();
        assert!((v - 1.0e6).abs() < 1e-6);
        let top = Gradation::new(vec![9.5, 4.75], vec![90.0, 0.0]).unwrap();
        assert!(particle_counts(&top, 1.0, 1.0).is_err());
    }
}
