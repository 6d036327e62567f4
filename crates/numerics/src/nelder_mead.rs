//! The Nelder-Mead simplex minimiser (Nelder & Mead 1965) with the standard coefficients:
//! reflection 1, expansion 2, contraction 0.5 (outside and inside), shrink 0.5.
//!
//! Each iteration sorts the N + 1 vertices by value (a stable sort: ties keep their order), tests
//! the stopping rule, then replaces the worst vertex x_w by a point on the line from the centroid
//! c of the other N, `c + t (x_w - c)`: the reflection (t = -1), the expansion (t = -2) when the
//! reflection beats the best vertex, or the outside (t = -0.5) or inside (t = 0.5) contraction
//! when the reflection is no better than the second worst; when the contraction is no better than
//! both the worst vertex and the reflection, every vertex but the best x_b moves halfway towards it,
//! `x_b + 0.5 (x - x_b)`. The centroid is accumulated as `sum x_i / N` in vertex order. The
//! iteration is the one of Lagarias, Reeds, Wright & Wright (1998) with their coefficients; its
//! evaluation order is fixed, so that the same input gives the same bits.

/// Settings of [`nelder_mead`]: the initial simplex, the stopping rule and the budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMead<const N: usize> {
    /// The initial simplex is `x0` and `x0 + step[i] e_i`, i = 0..N.
    pub step: [f64; N],
    /// Stop when every vertex is within `x_tol` of the best one in the max norm (and the values
    /// satisfy `f_tol`).
    pub x_tol: f64,
    /// With `Some(t)`, the stop also needs the values' spread (worst - best) within `t`; with
    /// `None` the simplex size alone decides.
    pub f_tol: Option<f64>,
    /// Evaluation budget: no iteration starts once this many evaluations are spent (the initial
    /// N + 1 are always made; the last iteration may add up to N more).
    pub max_evaluations: usize,
    /// Iteration budget: at most this many iterations (each one sort, test and step).
    pub max_iterations: usize,
}

impl<const N: usize> NelderMead<N> {
    /// Steps `step`, at most `max_evaluations` evaluations, no iteration limit, and a stop only on
    /// the budget (`x_tol` 0, no `f_tol`); set the tolerances with struct update syntax.
    pub fn new(step: [f64; N], max_evaluations: usize) -> Self {
        NelderMead { step, x_tol: 0.0, f_tol: None, max_evaluations, max_iterations: usize::MAX }
    }
}

/// Result of [`nelder_mead`].
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum<const N: usize> {
    /// Best point found.
    pub x: [f64; N],
    /// Objective there (+infinity where it was NaN).
    pub value: f64,
    /// Objective evaluations used.
    pub evaluations: usize,
    /// Iterations started (each one sort and stopping test, the last one possibly without a step).
    pub iterations: usize,
}

/// Minimises `f` from `x0` by the Nelder-Mead method (module docs) with the initial simplex, the
/// stopping rule and the budgets of `settings`. A NaN value counts as +infinity, so a NaN region is
/// left like a wall. Returns the best vertex of the last simplex. With `N = 0` the only point is
/// `x0`.
pub fn nelder_mead<const N: usize>(
    mut f: impl FnMut(&[f64; N]) -> f64,
    x0: [f64; N],
    settings: &NelderMead<N>,
) -> Minimum<N> {
    let mut evals = 0;
    let mut eval = |x: &[f64; N], evals: &mut usize| {
        *evals += 1;
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut pts: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
    pts.push((x0, eval(&x0, &mut evals)));
    if N == 0 {
        return Minimum { x: x0, value: pts[0].1, evaluations: evals, iterations: 0 };
    }
    for i in 0..N {
        let mut x = x0;
        x[i] += settings.step[i];
        pts.push((x, eval(&x, &mut evals)));
    }
    let mut iterations = 0;
    while evals < settings.max_evaluations && iterations < settings.max_iterations {
        iterations += 1;
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread = pts[N].1 - pts[0].1;
        let size = pts
            .iter()
            .skip(1)
            .map(|p| (0..N).map(|k| (p.0[k] - pts[0].0[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        if settings.f_tol.is_none_or(|t| spread.abs() <= t) && size <= settings.x_tol {
            break;
        }
        let mut c = [0.0; N];
        for p in &pts[..N] {
            for (ck, xk) in c.iter_mut().zip(&p.0) {
                *ck += xk / N as f64;
            }
        }
        let worst = pts[N];
        let lin = |t: f64| {
            let mut x = [0.0; N];
            for k in 0..N {
                x[k] = c[k] + t * (worst.0[k] - c[k]);
            }
            x
        };
        let xr = lin(-1.0);
        let fr = eval(&xr, &mut evals);
        if fr < pts[0].1 {
            let xe = lin(-2.0);
            let fe = eval(&xe, &mut evals);
            pts[N] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < pts[N - 1].1 {
            pts[N] = (xr, fr);
        } else {
            let xc = if fr < worst.1 { lin(-0.5) } else { lin(0.5) };
            let fc = eval(&xc, &mut evals);
            if fc < worst.1.min(fr) {
                pts[N] = (xc, fc);
            } else {
                let best = pts[0].0;
                for p in pts.iter_mut().skip(1) {
                    for (xk, bk) in p.0.iter_mut().zip(&best) {
                        *xk = bk + 0.5 * (*xk - bk);
                    }
                    p.1 = eval(&p.0, &mut evals);
                }
            }
        }
    }
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    Minimum { x: pts[0].0, value: pts[0].1, evaluations: evals, iterations }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quadratic(x: &[f64; 3]) -> f64 {
        (x[0] - 1.0).powi(2) + 2.0 * (x[1] + 0.5).powi(2) + (x[2] - 3.0).powi(2)
    }

    #[test]
    fn finds_the_minimum_of_a_shifted_quadratic() {
        let s = NelderMead { x_tol: 1e-9, f_tol: Some(1e-14), ..NelderMead::new([0.5; 3], 2000) };
        let m = nelder_mead(quadratic, [0.0; 3], &s);
        assert!((m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] + 0.5).abs() < 1e-6 && (m.x[2] - 3.0).abs() < 1e-6, "{m:?}");
        assert!(m.evaluations < 2000 && m.iterations > 0, "{m:?}");
    }

    #[test]
    fn minimises_rosenbrock_in_two_dimensions() {
        let s = NelderMead { x_tol: 1e-10, ..NelderMead::new([0.2, 0.2], usize::MAX) };
        let s = NelderMead { max_iterations: 5000, ..s };
        let m =
            nelder_mead(|p: &[f64; 2]| 100.0 * (p[1] - p[0] * p[0]).powi(2) + (1.0 - p[0]).powi(2), [-1.2, 1.0], &s);
        assert!((m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] - 1.0).abs() < 1e-6, "{m:?}");
        assert!(m.iterations < 5000, "{m:?}");
    }

    #[test]
    fn keeps_to_its_budgets() {
        let m = nelder_mead(quadratic, [0.0; 3], &NelderMead::new([0.5; 3], 50));
        // the last iteration starts below the budget and adds at most N + 1 evaluations (a shrink)
        assert!((50..50 + 4).contains(&m.evaluations), "{m:?}");
        let s = NelderMead { max_iterations: 7, ..NelderMead::new([0.5; 3], usize::MAX) };
        assert_eq!(nelder_mead(quadratic, [0.0; 3], &s).iterations, 7);
        // no iteration at all: the best of the initial simplex
        let m = nelder_mead(quadratic, [0.0; 3], &NelderMead::new([0.5; 3], 0));
        assert_eq!((m.evaluations, m.iterations, m.x), (4, 0, [0.0, 0.0, 0.5]));
    }

    #[test]
    fn counts_nan_as_infinity_and_takes_no_dimension() {
        // NaN left of 0: the search stays right of it and finds the minimum at 2
        let f = |x: &[f64; 1]| if x[0] < 0.0 { f64::NAN } else { (x[0] - 2.0).powi(2) };
        let m = nelder_mead(f, [0.5], &NelderMead { x_tol: 1e-10, ..NelderMead::new([1.0], 1000) });
        assert!((m.x[0] - 2.0).abs() < 1e-6 && m.value.is_finite(), "{m:?}");
        let m = nelder_mead(|_: &[f64; 0]| f64::NAN, [], &NelderMead::new([], 10));
        assert_eq!((m.value, m.evaluations), (f64::INFINITY, 1));
    }

    #[test]
    fn gives_the_same_bits_twice() {
        let s = NelderMead::new([0.3; 3], 300);
        assert_eq!(nelder_mead(quadratic, [0.1; 3], &s), nelder_mead(quadratic, [0.1; 3], &s));
    }
}
