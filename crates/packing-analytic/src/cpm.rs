//! de Larrard's compressible packing model (CPM; de Larrard 1999, "Concrete Mixture
//! Proportioning"), the second model to compare the linear-mixture model against. Unlike
//! Yu-Standish it has a compaction index K, so it can represent gyratory compaction.
//!
//! * Virtual packing density of class i dominant (classes coarse to fine, y solid fractions,
//!   beta the residual packing density of each class alone):
//!   `gamma_i = beta_i / (1 - sum_{j<i} [1 - beta_i + b_ij beta_i (1 - 1/beta_j)] y_j
//!   - sum_{j>i} [1 - a_ij beta_i/beta_j] y_j)`,
//!   `gamma = min_i gamma_i`, with the loosening effect `a_ij = sqrt(1 - (1 - d_j/d_i)^1.02)`
//!   (finer j) and the wall effect `b_ij = 1 - (1 - d_i/d_j)^1.50` (coarser j).
//! * Actual packing density Phi: the root of `K = sum_i (y_i/beta_i) / (1/Phi - 1/gamma_i)` on
//!   `(0, gamma)`; the right side rises monotonically, so bisection is exact to 1e-15.
//! * Residual density from a measured one: `beta = Phi_measured (1 + 1/K_test)` (the one-class
//!   case of the K equation).
//!
//! Placement indices recalled from de Larrard (1999), to be treated as defaults a user overrides:
//! pouring 4.1, rodding 4.5, vibration 4.75, vibration + 10 kPa 9.0, virtual infinity. As a, b -> 0
//! (size ratio -> 0) the virtual density reduces to the Furnas lines (tested).

use crate::classes::Mixture;
use crate::error::{in_range, positive, PackingError};
use serde::Serialize;

/// Compaction index of simple pouring (loose unit weight), de Larrard (1999).
pub const K_POURING: f64 = 4.1;
/// Compaction index of rodding (rodded unit weight).
pub const K_RODDING: f64 = 4.5;
/// Compaction index of vibration.
pub const K_VIBRATION: f64 = 4.75;
/// Compaction index of vibration plus 10 kPa compression.
pub const K_VIBRATION_COMPRESSION: f64 = 9.0;

/// Loosening effect of a finer class on a coarser one, `a = sqrt(1 - (1 - r)^1.02)`, r = fine/coarse.
pub fn loosening_a(r: f64) -> f64 {
    (1.0 - (1.0 - r.clamp(0.0, 1.0)).powf(1.02)).max(0.0).sqrt()
}

/// Wall effect of a coarser class on a finer one, `b = 1 - (1 - r)^1.5`, r = fine/coarse.
pub fn wall_b(r: f64) -> f64 {
    1.0 - (1.0 - r.clamp(0.0, 1.0)).powf(1.5)
}

/// Residual packing density from one measured at compaction index `k_test`: `beta = Phi (1 + 1/K)`.
pub fn residual_packing_density(measured_packing_density: f64, k_test: f64) -> Result<f64, PackingError> {
    let ctx = || "residual packing density".to_string();
    in_range("measured_packing_density", ctx, measured_packing_density, 0.0, 1.0, true, "(0, 1]")?;
    positive("k_test", ctx, k_test)?;
    let beta = measured_packing_density * (1.0 + 1.0 / k_test);
    if beta > 1.0 {
        return Err(PackingError::OutOfRange {
            field: "residual packing density",
            context: format!("measured {measured_packing_density} at K = {k_test}"),
            value: beta,
            range: "(0, 1]",
        });
    }
    Ok(beta)
}

/// Result of the CPM.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CpmReport {
    /// Virtual packing density gamma = min gamma_i.
    pub virtual_packing_density: f64,
    /// Index of the limiting (dominant) class.
    pub dominant_index: usize,
    /// gamma_i per class.
    pub per_class: Vec<f64>,
    /// Compaction index used.
    pub compaction_index: f64,
    /// Actual packing density Phi at that K.
    pub packing_density: f64,
    /// Porosity 1 - Phi.
    pub porosity: f64,
}

/// Virtual packing densities; `mix` carries the residual packing densities beta in
/// `initial_packing_density`.
pub fn virtual_packing_density(mix: &Mixture) -> (Vec<f64>, usize, f64) {
    let c = mix.classes();
    let per: Vec<f64> = (0..c.len())
        .map(|i| {
            let bi = c[i].initial_packing_density;
            let mut s = 0.0;
            for (j, cj) in c.iter().enumerate() {
                let bj = cj.initial_packing_density;
                if j < i {
                    let b = wall_b(c[i].diameter_mm / cj.diameter_mm);
                    s += (1.0 - bi + b * bi * (1.0 - 1.0 / bj)) * cj.volume_fraction;
                } else if j > i {
                    let a = loosening_a(cj.diameter_mm / c[i].diameter_mm);
                    s += (1.0 - a * bi / bj) * cj.volume_fraction;
                }
            }
            bi / (1.0 - s)
        })
        .collect();
    let mut k = 0;
    for (i, &g) in per.iter().enumerate() {
        if g < per[k] {
            k = i;
        }
    }
    let g = per[k];
    (per, k, g)
}

fn k_of_phi(mix: &Mixture, gammas: &[f64], phi: f64) -> f64 {
    mix.classes()
        .iter()
        .zip(gammas)
        .map(|(c, &g)| (c.volume_fraction / c.initial_packing_density) / (1.0 / phi - 1.0 / g))
        .sum()
}

/// The CPM at compaction index `compaction_index` (> 0; `f64::INFINITY` gives the virtual density).
pub fn compressible_packing_model(mix: &Mixture, compaction_index: f64) -> Result<CpmReport, PackingError> {
    if compaction_index.is_nan() || compaction_index <= 0.0 {
        return Err(PackingError::OutOfRange {
            field: "compaction_index",
            context: "compressible packing model".into(),
            value: compaction_index,
            range: "(0, inf]",
        });
    }
    let (per, dom, gamma) = virtual_packing_density(mix);
    if !gamma.is_finite() || gamma <= 0.0 {
        return Err(PackingError::NotFinite {
            field: "virtual packing density",
            context: "compressible packing model".into(),
            value: gamma,
        });
    }
    let phi = if compaction_index.is_infinite() {
        gamma
    } else {
        let (mut lo, mut hi) = (0.0f64, gamma);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if k_of_phi(mix, &per, mid) < compaction_index {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    Ok(CpmReport {
        virtual_packing_density: gamma,
        dominant_index: dom,
        per_class: per,
        compaction_index,
        packing_density: phi,
        porosity: 1.0 - phi,
    })
}

/// The compaction index K that gives `target_porosity` (closed form: the K equation at that Phi).
pub fn calibrate_compaction_index(mix: &Mixture, target_porosity: f64) -> Result<f64, PackingError> {
    in_range("target_porosity", || "CPM calibration".into(), target_porosity, 0.0, 1.0, true, "(0, 1)")?;
    let (per, _, gamma) = virtual_packing_density(mix);
    let phi = 1.0 - target_porosity;
    if phi >= gamma {
        return Err(PackingError::Calibration {
            why: format!("packing density {phi:.4} is at or above the virtual packing density {gamma:.4}"),
        });
    }
    Ok(k_of_phi(mix, &per, phi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::classes::SizeClass;
    use crate::furnas;
    use approx::assert_relative_eq;

    use crate::classes::binary_for_tests as mix;

    /// Size ratio -> 0: the virtual packing density follows the Furnas lines, to O(r^0.5) from
    /// a = sqrt(1.02 r).
    #[test]
    fn virtual_density_tends_to_furnas() {
        for &r in &[1e-6, 1e-10] {
            for &x in &[0.2, 0.5, 0.8] {
                let (_, _, g) = virtual_packing_density(&mix(r, x, 0.64, 0.6));
                let v = furnas::binary_specific_volume(x, 1.0 / 0.64, 1.0 / 0.6);
                assert_relative_eq!(1.0 / g, v, max_relative = 3.0 * r.sqrt());
            }
        }
    }

    #[test]
    fn one_class_and_k() {
        let m = Mixture::new(&[SizeClass { diameter_mm: 1.0, volume_fraction: 1.0, initial_packing_density: 0.7 }])
            .unwrap();
        let rep = compressible_packing_model(&m, 4.1).unwrap();
        // One class: Phi = beta K / (1 + K).
        assert_relative_eq!(rep.packing_density, 0.7 * 4.1 / 5.1, max_relative = 1e-12);
        assert_relative_eq!(residual_packing_density(rep.packing_density, 4.1).unwrap(), 0.7, max_relative = 1e-12);
        assert_relative_eq!(compressible_packing_model(&m, f64::INFINITY).unwrap().packing_density, 0.7);
        assert!(compressible_packing_model(&m, 0.0).is_err());
        assert!(residual_packing_density(0.9, 4.1).is_err());
    }

    #[test]
    fn packing_rises_with_k_and_calibration_inverts() {
        let m = mix(0.2, 0.6, 0.65, 0.62);
        let mut last = 0.0;
        for k in [2.0, 4.1, 9.0, 50.0] {
            let p = compressible_packing_model(&m, k).unwrap().packing_density;
            assert!(p > last);
            last = p;
        }
        let rep = compressible_packing_model(&m, 9.0).unwrap();
        let k = calibrate_compaction_index(&m, rep.porosity).unwrap();
        assert_relative_eq!(k, 9.0, max_relative = 1e-9);
        assert!(calibrate_compaction_index(&m, 0.01).is_err());
        // Extreme ratios stay finite.
        for r in [0.01, 0.999] {
            let p = compressible_packing_model(&mix(r, 0.5, 0.65, 0.62), 9.0).unwrap();
            assert!(p.packing_density.is_finite() && p.packing_density < 1.0);
        }
    }
}
