//! A dense simplex method for the small linear programs of the cell filling.
//!
//! max c.x subject to A x <= b, x >= 0, with b >= 0 (so x = 0 is a feasible start and no first
//! phase is needed), on the full tableau with Bland's rule, which cannot cycle (Bland 1977).
//! Written here because the programs have 7 variables and a few dozen rows, solved thousands of
//! times: an LP crate's model building would cost more than the solve.

/// Maximises `c . x` subject to `a x <= b` (`a` row-major, `b.len()` rows of `c.len()` columns),
/// `x >= 0`. Negative entries of `b` (rounding of a point on a face) are raised to 0. Returns the
/// optimal `x`, or `None` if the program is unbounded or the pivot limit (50 per row) is reached.
pub(crate) fn maximise(a: &[f64], b: &[f64], c: &[f64]) -> Option<Vec<f64>> {
    let (rows, n) = (b.len(), c.len());
    debug_assert_eq!(a.len(), rows * n);
    let cols = n + rows + 1;
    let rhs = cols - 1;
    let mut tab = vec![0.0; rows * cols];
    for r in 0..rows {
        tab[r * cols..r * cols + n].copy_from_slice(&a[r * n..(r + 1) * n]);
        tab[r * cols + n + r] = 1.0;
        tab[r * cols + rhs] = b[r].max(0.0);
    }
    let mut basis: Vec<usize> = (n..n + rows).collect();
    let mut obj = vec![0.0; cols];
    for j in 0..n {
        obj[j] = -c[j];
    }
    let scale = a.iter().chain(c).fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    let eps = 1e-12 * scale;
    let mut pivot_row = vec![0.0; cols];
    for _ in 0..50 * (rows + 1) {
        let Some(enter) = (0..rhs).find(|&j| obj[j] < -eps) else {
            let mut x = vec![0.0; n];
            for (r, &v) in basis.iter().enumerate() {
                if v < n {
                    x[v] = tab[r * cols + rhs];
                }
            }
            return Some(x);
        };
        let mut leave: Option<(usize, f64)> = None;
        for r in 0..rows {
            let p = tab[r * cols + enter];
            if p > eps {
                let ratio = tab[r * cols + rhs] / p;
                let better = match leave {
                    None => true,
                    Some((l, best)) => ratio < best || (ratio == best && basis[r] < basis[l]),
                };
                if better {
                    leave = Some((r, ratio));
                }
            }
        }
        let (lr, _) = leave?;
        let p = tab[lr * cols + enter];
        for k in 0..cols {
            pivot_row[k] = tab[lr * cols + k] / p;
        }
        tab[lr * cols..(lr + 1) * cols].copy_from_slice(&pivot_row);
        for r in 0..rows {
            if r != lr {
                let f = tab[r * cols + enter];
                if f != 0.0 {
                    for k in 0..cols {
                        tab[r * cols + k] -= f * pivot_row[k];
                    }
                }
            }
        }
        let f = obj[enter];
        for k in 0..cols {
            obj[k] -= f * pivot_row[k];
        }
        basis[lr] = enter;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_textbook_program() {
        // max 3x + 5y, x <= 4, 2y <= 12, 3x + 2y <= 18: optimum (2, 6), value 36 (Hillier-Lieberman)
        let x = maximise(&[1.0, 0.0, 0.0, 2.0, 3.0, 2.0], &[4.0, 12.0, 18.0], &[3.0, 5.0]).unwrap();
        assert!((x[0] - 2.0).abs() < 1e-12 && (x[1] - 6.0).abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn reports_an_unbounded_program() {
        assert!(maximise(&[1.0, -1.0], &[1.0], &[1.0, 1.0]).is_none());
    }

    #[test]
    fn survives_degenerate_rows() {
        // three copies of one constraint and a zero right-hand side
        let x = maximise(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0], &[1.0, 1.0, 1.0, 0.0], &[1.0, 2.0]).unwrap();
        assert!(x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12, "{x:?}");
    }
}
