//! Interaction functions of the Yu-Standish models.
//!
//! * [`occupation_a`] and [`filling_b`]: the linear packing model's interaction functions A and B
//!   (Eq 2.3a, 2.3b; Yu-Standish's g and f). The ratio is always small/large, `r in [0, 1]`
//!   (ERRATA for Eq 2.2: the printed `d_i/d_j` exceeds 1 in the second sum).
//! * [`mixing_c`] and [`mixing_d`]: the mixture model's binary coefficients C and D (Eq 2.6a, 2.6b)
//!   with the ERRATA corrections: `10.97 r^2` (printed `1097 r^2`) and the full-precision
//!   coefficients of Eq 2.6a also inside Eq 2.15 (printed truncated there).
//!
//! Arguments outside `[0, 1]` are clamped: callers validate their sizes, and the clamp keeps
//! floating-point noise (a ratio of `1 + 1e-16`) from producing NaN in `(1 - r)^3.7`.

/// Size ratio above which the mixture coefficients C and D vanish (Eq 2.6).
pub const MIXING_CUTOFF_RATIO: f64 = 0.741;

/// Critical size ratio of Yu and Standish (1991): `2/sqrt(3) - 1 = 0.1547`, printed 0.154 (Eq 2.7).
pub const YU_STANDISH_LIMIT_RATIO: f64 = 0.154;

/// Size ratio of the Bailey method (Eq 2.12, 2.13): 0.22.
pub const BAILEY_LIMIT_RATIO: f64 = 0.22;

#[inline]
fn clamp01(r: f64) -> f64 {
    r.clamp(0.0, 1.0)
}

/// Occupation function A(r) = (1-r)^2.0 + 0.4 r (1-r)^3.7 (Eq 2.3a; Yu-Standish g).
///
/// Applies to components larger than the dominant one; `r` = small/large. A(0) = 1, A(1) = 0.
#[inline]
pub fn occupation_a(r: f64) -> f64 {
    let r = clamp01(r);
    let q = 1.0 - r;
    q * q + 0.4 * r * q.powf(3.7)
}

/// Filling function B(r) = (1-r)^3.3 + 2.8 r (1-r)^2.7 (Eq 2.3b; Yu-Standish f).
///
/// Applies to components smaller than the dominant one; `r` = small/large. B(0) = 1, B(1) = 0.
#[inline]
pub fn filling_b(r: f64) -> f64 {
    let r = clamp01(r);
    let q = 1.0 - r;
    q.powf(3.3) + 2.8 * r * q.powf(2.7)
}

/// Digits of the C polynomial (Eq 2.6a) to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum CCoefficients {
    /// Eq 2.6a's digits 1.4566, 0.1126, 5.8455, 7.9488, 3.1222 (ERRATA; also in Yu-Standish code).
    #[default]
    FullPrecision,
    /// Eq 2.15's printed, truncated digits 1.456, 0.112, 5.845, 7.948, 3.12 (kept to test the print).
    PrintedEq215,
}

/// Mixture-model coefficient C(r, rho0) (Eq 2.6a), zero for `r >= 0.741`.
///
/// `r` = small/large size ratio, `rho0` = average initial packing density of the mixing zone.
#[inline]
pub fn mixing_c(r: f64, rho0: f64, digits: CCoefficients) -> f64 {
    let r = clamp01(r);
    if r >= MIXING_CUTOFF_RATIO {
        return 0.0;
    }
    let (e, c1, c2, c3, c4) = match digits {
        CCoefficients::FullPrecision => (1.4566, 0.1126, 5.8455, 7.9488, 3.1222),
        CCoefficients::PrintedEq215 => (1.456, 0.112, 5.845, 7.948, 3.12),
    };
    let poly = -1.0002 + r * (c1 + r * (c2 + r * (-c3 + r * c4)));
    10.288 * 10f64.powf(-e * rho0) * poly
}

/// Mixture-model coefficient D(r, rho0) (Eq 2.6b), zero for `r >= 0.741`.
///
/// ERRATA: the printed `1097 r^2` is `10.97 r^2` (the polynomial then vanishes near the cut-off,
/// like C's). The digits -1.3092, 15.039, -1.0029, 0.3589 are the Yu-Standish code's, printed
/// rounded as -1.309, 15.04, -1.003, 0.359 (they change D by < 0.1 %).
#[inline]
pub fn mixing_d(r: f64, rho0: f64) -> f64 {
    let r = clamp01(r);
    if r >= MIXING_CUTOFF_RATIO {
        return 0.0;
    }
    let p_rho = -1.3092 + rho0 * (15.039 + rho0 * (-37.453 + rho0 * (40.869 + rho0 * -17.110)));
    let p_r = -1.0029 + r * (0.3589 + r * (10.970 + r * (-22.197 + r * 12.434)));
    p_rho * p_r
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// Spot values of g and f from the public Yu-Standish codes (notes-packing-models 1.1), 4 dp.
    #[test]
    fn a_and_b_spot_values() {
        for &(r, g, f) in &[
            (0.1, 0.8371, 0.9170),
            (0.154, 0.7489, 0.8504),
            (0.3, 0.5221, 0.6289),
            (0.5, 0.2654, 0.3170),
            (0.741, 0.0691, 0.0656),
        ] {
            assert_abs_diff_eq!(occupation_a(r), g, epsilon = 5e-5);
            assert_abs_diff_eq!(filling_b(r), f, epsilon = 5e-5);
        }
        assert_eq!(occupation_a(0.0), 1.0);
        assert_eq!(filling_b(0.0), 1.0);
        assert_eq!(occupation_a(1.0), 0.0);
        assert_eq!(filling_b(1.0), 0.0);
        assert!(occupation_a(1.0 + 1e-15).is_finite());
    }

    /// Spot values of C and D at rho0 = 0.6 (notes-packing-models 1.3), 4 dp.
    #[test]
    fn c_and_d_spot_values() {
        for &(r, c, d) in &[(0.1, -1.2901, -0.7389), (0.3, -0.8659, -0.3420), (0.5, -0.3864, -0.0660)] {
            assert_abs_diff_eq!(mixing_c(r, 0.6, CCoefficients::FullPrecision), c, epsilon = 5e-4);
            assert_abs_diff_eq!(mixing_d(r, 0.6), d, epsilon = 5e-4);
        }
        // Both polynomials (nearly) vanish at the cut-off, which is what makes 10.97 the right reading.
        let below = MIXING_CUTOFF_RATIO - 1e-12;
        assert!(mixing_c(below, 0.6, CCoefficients::FullPrecision).abs() < 1e-3);
        assert!(mixing_d(below, 0.6).abs() < 5e-3);
        assert_eq!(mixing_c(0.75, 0.6, CCoefficients::FullPrecision), 0.0);
        assert_eq!(mixing_d(0.75, 0.6), 0.0);
        // The truncated digits of Eq 2.15 differ by well under 1 %.
        let a = mixing_c(0.2, 0.6, CCoefficients::FullPrecision);
        let b = mixing_c(0.2, 0.6, CCoefficients::PrintedEq215);
        assert!((a - b).abs() / a.abs() < 0.01);
    }
}
