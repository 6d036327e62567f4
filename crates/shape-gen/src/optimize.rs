//! A small Nelder-Mead simplex minimiser (Nelder & Mead 1965, standard coefficients 1, 2, 0.5, 0.5).
//!
//! Written here because it is 60 lines and the problems are 3-dimensional and cheap; `argmin`
//! would add a dependency tree for one routine.

/// Result of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum<const N: usize> {
    /// Best point found.
    pub x: [f64; N],
    /// Objective there.
    pub value: f64,
    /// Objective evaluations used.
    pub evaluations: usize,
}

/// Minimises `f` from `x0` with initial simplex steps `step`, until the spread of the simplex values
/// is below `ftol` (absolute) and its size below `xtol`, or `max_evals` evaluations.
pub fn nelder_mead<const N: usize>(
    mut f: impl FnMut(&[f64; N]) -> f64,
    x0: [f64; N],
    step: [f64; N],
    xtol: f64,
    ftol: f64,
    max_evals: usize,
) -> Minimum<N> {
    let mut pts: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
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
    pts.push((x0, eval(&x0, &mut evals)));
    for i in 0..N {
        let mut x = x0;
        x[i] += step[i];
        pts.push((x, eval(&x, &mut evals)));
    }
    while evals < max_evals {
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread = pts[N].1 - pts[0].1;
        let size = pts
            .iter()
            .skip(1)
            .map(|p| (0..N).map(|k| (p.0[k] - pts[0].0[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        if spread.abs() <= ftol && size <= xtol {
            break;
        }
        let mut c = [0.0; N];
        for p in &pts[..N] {
            for k in 0..N {
                c[k] += p.0[k] / N as f64;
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
            let (xc, fc) = if fr < worst.1 {
                let x = lin(-0.5);
                (x, eval(&x, &mut evals))
            } else {
                let x = lin(0.5);
                (x, eval(&x, &mut evals))
            };
            if fc < worst.1.min(fr) {
                pts[N] = (xc, fc);
            } else {
                let best = pts[0].0;
                for p in pts.iter_mut().skip(1) {
                    for k in 0..N {
                        p.0[k] = best[k] + 0.5 * (p.0[k] - best[k]);
                    }
                    p.1 = eval(&p.0, &mut evals);
                }
            }
        }
    }
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    Minimum { x: pts[0].0, value: pts[0].1, evaluations: evals }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_shifted_quadratic() {
        let m = nelder_mead(
            |x: &[f64; 3]| (x[0] - 1.0).powi(2) + 2.0 * (x[1] + 0.5).powi(2) + (x[2] - 3.0).powi(2),
            [0.0; 3],
            [0.5; 3],
            1e-9,
            1e-14,
            2000,
        );
        assert!((m.x[0] - 1.0).abs() < 1e-6 && (m.x[1] + 0.5).abs() < 1e-6 && (m.x[2] - 3.0).abs() < 1e-6, "{m:?}");
    }
}
