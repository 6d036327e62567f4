//! The dense simplex method for small linear programs in the form
//! `max c.x` subject to `A x <= b`, `x >= 0`, with `b >= 0`.
//!
//! With `b >= 0` the slack basis (`x = 0`) is feasible, so no first phase is needed. The method
//! works on the full tableau (Dantzig 1963): the entering column is the first one whose reduced
//! cost is below `-pivot_tol`, the leaving row the one of least ratio `b_r / a_r` among the entries
//! above `pivot_tol`, ties broken by the smallest basic variable: Bland's rule, which cannot cycle
//! (Bland 1977), so degenerate programs (points on faces, repeated rows) terminate.

use std::fmt;

/// Settings of [`maximise`]: the tolerances and the pivot budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Simplex {
    /// Absolute tolerance of the pivoting: a reduced cost enters below `-pivot_tol`, and a column
    /// entry above `pivot_tol` is a pivot candidate. Scale it with the data (for example `1e-12`
    /// times the largest `|a_ij|, |c_j|`).
    pub pivot_tol: f64,
    /// Two ratios within `tie_tol` of each other are a tie, broken by Bland's rule (0: exact ties
    /// only).
    pub tie_tol: f64,
    /// Pivot limit; with `None`, 50 per row plus 50 (`50 (rows + 1)`).
    pub max_pivots: Option<usize>,
}

impl Default for Simplex {
    /// `pivot_tol` 1e-12, exact ties, the pivot limit `50 (rows + 1)`.
    fn default() -> Self {
        Simplex { pivot_tol: 1e-12, tie_tol: 0.0, max_pivots: None }
    }
}

/// Why [`maximise`] returned no optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LpError {
    /// `a` does not hold `rows x columns` entries (`b.len()` rows, `c.len()` columns).
    Shape {
        /// `a.len()`.
        entries: usize,
        /// `b.len()`.
        rows: usize,
        /// `c.len()`.
        columns: usize,
    },
    /// The objective grows without bound along an edge of the feasible set.
    Unbounded,
    /// The pivot limit was reached (only on data with rounding trouble: Bland's rule cannot cycle).
    PivotLimit(usize),
}

impl fmt::Display for LpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LpError::Shape { entries, rows, columns } => {
                write!(f, "the constraint matrix has {entries} entries, not {rows} rows x {columns} columns")
            }
            LpError::Unbounded => write!(f, "the linear program is unbounded"),
            LpError::PivotLimit(n) => write!(f, "no optimum after {n} pivots"),
        }
    }
}

impl std::error::Error for LpError {}

/// Maximises `c . x` subject to `a x <= b` (`a` row-major, `b.len()` rows of `c.len()` columns)
/// and `x >= 0` by the simplex method of the module docs. Negative entries of `b` (the rounding of
/// a point on a face) are raised to 0, and so is a NaN entry. Returns the optimal `x`.
pub fn maximise(a: &[f64], b: &[f64], c: &[f64], settings: &Simplex) -> Result<Vec<f64>, LpError> {
    let (rows, n) = (b.len(), c.len());
    if Some(a.len()) != rows.checked_mul(n) {
        return Err(LpError::Shape { entries: a.len(), rows, columns: n });
    }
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
    let (eps, tie) = (settings.pivot_tol, settings.tie_tol);
    let max_pivots = settings.max_pivots.unwrap_or(50 * (rows + 1));
    let mut pivot_row = vec![0.0; cols];
    for _ in 0..max_pivots {
        let Some(enter) = (0..rhs).find(|&j| obj[j] < -eps) else {
            let mut x = vec![0.0; n];
            for (r, &v) in basis.iter().enumerate() {
                if v < n {
                    x[v] = tab[r * cols + rhs];
                }
            }
            return Ok(x);
        };
        let mut leave: Option<(usize, f64)> = None;
        for r in 0..rows {
            let p = tab[r * cols + enter];
            if p > eps {
                let ratio = tab[r * cols + rhs] / p;
                let better = match leave {
                    None => true,
                    Some((l, best)) => ratio < best - tie || (ratio <= best + tie && basis[r] < basis[l]),
                };
                if better {
                    leave = Some((r, ratio));
                }
            }
        }
        let (lr, _) = leave.ok_or(LpError::Unbounded)?;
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
    Err(LpError::PivotLimit(max_pivots))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_textbook_program() {
        // max 3x + 5y, x <= 4, 2y <= 12, 3x + 2y <= 18: optimum (2, 6), value 36 (Hillier-Lieberman)
        let x =
            maximise(&[1.0, 0.0, 0.0, 2.0, 3.0, 2.0], &[4.0, 12.0, 18.0], &[3.0, 5.0], &Simplex::default()).unwrap();
        assert!((x[0] - 2.0).abs() < 1e-12 && (x[1] - 6.0).abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn reports_an_unbounded_program_and_a_wrong_shape() {
        assert_eq!(maximise(&[1.0, -1.0], &[1.0], &[1.0, 1.0], &Simplex::default()), Err(LpError::Unbounded));
        assert!(matches!(maximise(&[1.0], &[1.0], &[1.0, 1.0], &Simplex::default()), Err(LpError::Shape { .. })));
    }

    #[test]
    fn survives_degenerate_rows() {
        // three copies of one constraint and a zero right-hand side
        let a = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0];
        for tie_tol in [0.0, 1e-15] {
            let s = Simplex { tie_tol, ..Simplex::default() };
            let x = maximise(&a, &[1.0, 1.0, 1.0, 0.0], &[1.0, 2.0], &s).unwrap();
            assert!(x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn raises_a_negative_bound_to_zero_and_keeps_to_the_pivot_limit() {
        // x <= -1e-17 (rounding of x <= 0): the optimum of max x is 0
        assert_eq!(maximise(&[1.0], &[-1e-17], &[1.0], &Simplex::default()), Ok(vec![0.0]));
        let s = Simplex { max_pivots: Some(0), ..Simplex::default() };
        assert_eq!(maximise(&[1.0], &[1.0], &[1.0], &s), Err(LpError::PivotLimit(0)));
        // no constraint and nothing to gain: x = 0
        assert_eq!(maximise(&[], &[], &[-1.0], &Simplex::default()), Ok(vec![0.0]));
    }
}
