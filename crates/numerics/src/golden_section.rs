//! One-dimensional golden-section search (Kiefer 1953): packing-analytic's predictive CPS (the
//! maximum of V^T(d), Eq 2.14a), sgc-sim's Eq 5.15 force-PDF fit (its offset P1) and `xtask`'s
//! one-parameter fits. Written here because it is twenty lines.
//!
//! The bracket shrinks by the golden ratio 0.618... per evaluation, so reaching a bracket width
//! `tol` from `b - a` takes `log(tol / (b - a)) / log(0.618)` evaluations (about 45 from a unit
//! bracket to 1e-9). The result is the midpoint of the final bracket, within `tol / 2` of the
//! minimiser of a unimodal function; on a function with several minima in `[a, b]` it is one of
//! them. At most [`MAX_ITERATIONS`] steps are taken, so a NaN-valued or flat function ends too.

/// Iteration cap of [`golden_section_min`] (200 golden steps shrink any f64 bracket below 1 ulp).
pub const MAX_ITERATIONS: usize = 200;

/// The minimiser of `f` on `[a, b]` by golden-section search, to a bracket width `tol` (same units
/// as `a` and `b`). Assumes `f` unimodal on the bracket; `a > b` is accepted (swapped).
pub fn golden_section_min(a: f64, b: f64, tol: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (mut a, mut b) = if a <= b { (a, b) } else { (b, a) };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..MAX_ITERATIONS {
        if b - a <= tol {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// The maximiser of `f` on `[a, b]`: [`golden_section_min`] of `-f`.
pub fn golden_section_max(a: f64, b: f64, tol: f64, f: impl Fn(f64) -> f64) -> f64 {
    golden_section_min(a, b, tol, |x| -f(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parabola's vertex is found to the requested bracket width, from either end order.
    #[test]
    fn parabola_vertex_to_tolerance() {
        for &tol in &[1e-3, 1e-7, 1e-10] {
            let x = golden_section_min(-3.0, 5.0, tol, |x| (x - 1.25).powi(2));
            assert!((x - 1.25).abs() <= tol, "tol {tol}: {x}");
            let y = golden_section_max(5.0, -3.0, tol, |x| -(x - 1.25).powi(2));
            assert!((y - 1.25).abs() <= tol, "tol {tol}: {y}");
        }
    }

    /// A minimiser at the bracket's end is approached to the tolerance; a NaN function ends.
    #[test]
    fn edge_minimum_and_nan_terminate() {
        let x = golden_section_min(0.0, 1.0, 1e-9, |x| x);
        assert!(x.abs() <= 1e-9);
        let y = golden_section_min(0.0, 1.0, 0.0, |_| f64::NAN);
        assert!((0.0..=1.0).contains(&y));
    }
}
