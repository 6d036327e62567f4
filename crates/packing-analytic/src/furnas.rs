//! Furnas (1931) / Westman and Hugill (1930) binary limit for a size ratio tending to 0: the
//! exact closed form every linear packing model must reduce to (notes-packing-models 4.4).

/// Specific volume of a coarse/fine binary in the limit `d_fine/d_coarse -> 0`.
///
/// `x_coarse` is the coarse solid-volume fraction; `v_coarse`, `v_fine` the initial specific
/// volumes. Coarse-dominant line `V_c X_c` (the fines fill the voids), fine-dominant line
/// `X_c + V_f X_f` (the coarse grains are immersed); V is the larger of the two.
pub fn binary_specific_volume(x_coarse: f64, v_coarse: f64, v_fine: f64) -> f64 {
    let x_f = 1.0 - x_coarse;
    (v_coarse * x_coarse).max(x_coarse + v_fine * x_f)
}

/// Coarse fraction of the densest binary, `X_c* = V_f / (V_c + V_f - 1)`, and its packing density
/// `1 - eps_c eps_f` (Furnas).
pub fn optimum(v_coarse: f64, v_fine: f64) -> (f64, f64) {
    let x = v_fine / (v_coarse + v_fine - 1.0);
    let eps_c = 1.0 - 1.0 / v_coarse;
    let eps_f = 1.0 - 1.0 / v_fine;
    (x, 1.0 - eps_c * eps_f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn optimum_is_the_crossing() {
        let (vc, vf) = (1.0 / 0.6, 1.0 / 0.55);
        let (x, phi) = optimum(vc, vf);
        assert_relative_eq!(1.0 / binary_specific_volume(x, vc, vf), phi, max_relative = 1e-14);
        assert_relative_eq!(vc * x, x + vf * (1.0 - x), max_relative = 1e-14);
        // Equal porosity eps: X* = 1/(1+eps), phi = 1 - eps^2.
        let (x, phi) = optimum(1.0 / 0.6, 1.0 / 0.6);
        assert_relative_eq!(x, 1.0 / 1.4, max_relative = 1e-14);
        assert_relative_eq!(phi, 1.0 - 0.16, max_relative = 1e-14);
    }
}
