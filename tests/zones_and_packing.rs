//! structure-zones (chapter 3's binary thresholds) against packing-analytic (chapter 2's packing models) in
//! the limit where both are exact: a size ratio far below the SRF line's zero (sr = 0.0671), where fines
//! fill every coarse void. There the coarse-dominant threshold (Eq 3.5 with SRF = 0) must be the densest
//! binary of Furnas (1931), and the linear packing model (Eqs 2.2-2.4) must peak there. The two crates
//! share no code: Eq 3.5 works in void ratios and fine fractions, the packing models in specific volumes.

use approx::assert_relative_eq;
use packing_analytic::discrete::{linear_model, LinearSums};
use packing_analytic::{furnas, Mixture, SizeClass};
use structure_zones::BinaryBlend;

/// Void ratios (e_c, e_f) of the chapter's materials and two extremes.
const PAIRS: &[(f64, f64)] = &[(0.69, 0.42), (0.60, 0.75), (0.45, 0.45), (1.2, 0.3), (0.35, 1.5)];

#[test]
fn the_coarse_dominant_threshold_is_the_densest_furnas_binary() {
    for &(ec, ef) in PAIRS {
        let b = BinaryBlend::new(ec, ef, 0.01).unwrap();
        let t = b.thresholds().unwrap();
        assert!(t.srf_clamped, "sr 0.01 is below the SRF line's zero: SRF is clamped to 0");
        // Furnas: coarse solid fraction X_c* = V_f / (V_c + V_f - 1), V = 1 + e.
        let (xc, phi) = furnas::optimum(1.0 + ec, 1.0 + ef);
        assert_relative_eq!(t.vff_cdt_pct, 100.0 * (1.0 - xc), max_relative = 1e-12);
        // Equal gravities: mass and volume fractions are the same, and the limit density at the CDT is
        // Furnas's 1 - eps_c eps_f.
        assert_relative_eq!(t.mff_cdt_pct, t.vff_cdt_pct, max_relative = 1e-12);
        assert_relative_eq!(b.limit_packing_density(t.mff_cdt_pct).unwrap(), phi, max_relative = 1e-12);
        // Unequal gravities: Eq 3.11a is the volume fraction weighed by G.
        let (gc, gf) = (2.556, 2.712);
        let bg = b.with_specific_gravities(gc, gf).unwrap();
        let xf = 1.0 - xc;
        assert_relative_eq!(bg.mff_cdt_pct().unwrap(), 100.0 * gf * xf / (gc * xc + gf * xf), max_relative = 1e-12);
    }
}

/// Fine solid fraction (%) where the linear model of a coarse/fine binary is densest, on a 0.01 % grid.
fn densest_fine_pct(ec: f64, ef: f64, size_ratio: f64) -> (f64, f64) {
    let mut best = (f64::NAN, 0.0);
    for k in 1..10_000 {
        let xf = k as f64 * 1e-4;
        let mix = Mixture::new(&[
            SizeClass { diameter_mm: 10.0, volume_fraction: 1.0 - xf, initial_packing_density: 1.0 / (1.0 + ec) },
            SizeClass {
                diameter_mm: 10.0 * size_ratio,
                volume_fraction: xf,
                initial_packing_density: 1.0 / (1.0 + ef),
            },
        ])
        .unwrap();
        let phi = 1.0 / linear_model(&mix, LinearSums::OwnComponent).specific_volume;
        if phi > best.1 {
            best = (100.0 * xf, phi);
        }
    }
    best
}

#[test]
fn the_linear_packing_model_peaks_at_the_coarse_dominant_threshold_as_the_size_ratio_vanishes() {
    // The interaction functions of Eq 2.3 are linear in the ratio r near 0 (A ~ 0.5 r, B ~ 2.4 r), so the
    // densest binary moves onto the CDT at first order: gap(r) = k r + O(r^2).
    for &(ec, ef) in PAIRS {
        let cdt = BinaryBlend::new(ec, ef, 0.001).unwrap().vff_cdt_pct().unwrap();
        let (_, phi_furnas) = furnas::optimum(1.0 + ec, 1.0 + ef);
        let gap = |sr: f64| {
            let (at, phi) = densest_fine_pct(ec, ef, sr);
            assert!(phi <= phi_furnas + 1e-12, "no binary beats the Furnas limit: {phi} > {phi_furnas}");
            (at - cdt).abs()
        };
        let k = gap(0.01) / 0.01;
        assert!(k > 0.0 && k < 100.0, "e {ec}/{ef}: {k} points per unit ratio");
        for sr in [0.03, 0.003, 0.001] {
            // 25 % for the O(r^2) term at r = 0.03, and the scan's grid (0.01 points).
            let g = gap(sr);
            assert!((g - k * sr).abs() <= 0.25 * k * sr + 0.01, "e {ec}/{ef}, sr {sr}: gap {g:.4} vs {:.4}", k * sr);
        }
        // At sr = 0.001 the peak is within a few hundredths of a point of the CDT.
        assert!(gap(0.001) <= 0.001 * k + 0.01);
    }
}
