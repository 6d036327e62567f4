//! Gauss-Legendre quadrature, written here because it is twenty lines: the nodes are the roots of
//! P_q found by Newton's method from the Chebyshev guess (Golub-Welsch is not needed at q <= 128).

/// Nodes and weights of the q-point Gauss-Legendre rule on [-1, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussLegendre {
    /// The q-point rule (`q >= 1`; values of 0 are raised to 1). Exact for polynomials of degree
    /// `2q - 1`; nodes accurate to a few ulp for q <= 128.
    pub fn new(q: usize) -> Self {
        let q = q.max(1);
        let mut nodes = vec![0.0; q];
        let mut weights = vec![0.0; q];
        let m = q.div_ceil(2);
        for i in 0..m {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (q as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre(q, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre(q, x);
            if d.is_finite() {
                dp = d;
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[i] = -x;
            nodes[q - 1 - i] = x;
            weights[i] = w;
            weights[q - 1 - i] = w;
        }
        GaussLegendre { nodes, weights }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false (at least one point).
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Integral of `g` over `[a, b]` (0 when `b <= a`).
    #[inline]
    pub fn integrate(&self, a: f64, b: f64, mut g: impl FnMut(f64) -> f64) -> f64 {
        if b <= a {
            return 0.0;
        }
        let h = 0.5 * (b - a);
        let c = 0.5 * (b + a);
        let mut s = 0.0;
        for (x, w) in self.nodes.iter().zip(&self.weights) {
            s += w * g(c + h * x);
        }
        s * h
    }

    /// Calls `visit(x, weight)` for each node mapped to `[a, b]`.
    pub fn for_each(&self, a: f64, b: f64, mut visit: impl FnMut(f64, f64)) {
        if b <= a {
            return;
        }
        let h = 0.5 * (b - a);
        let c = 0.5 * (b + a);
        for (x, w) in self.nodes.iter().zip(&self.weights) {
            visit(c + h * x, w * h);
        }
    }
}

/// P_q(x) and P_q'(x) by the three-term recurrence.
fn legendre(q: usize, x: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = x;
    for k in 2..=q {
        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    let p = if q == 0 { 1.0 } else { p1 };
    let d = q as f64 * (x * p - p0) / (x * x - 1.0);
    (p, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_polynomials() {
        for q in [1usize, 2, 5, 16, 64] {
            let g = GaussLegendre::new(q);
            let deg = 2 * q - 1;
            let exact = (3f64.powi(deg as i32 + 1) - 1.0) / (deg as f64 + 1.0);
            let got = g.integrate(1.0, 3.0, |x| x.powi(deg as i32));
            assert!((got - exact).abs() <= 1e-13 * exact * q as f64, "q={q}: {got} vs {exact}");
            let wsum: f64 = g.weights.iter().sum();
            assert!((wsum - 2.0).abs() < 1e-13);
        }
    }

    #[test]
    fn converges_exponentially_on_smooth() {
        let exact = 1.0 - (-2f64).exp();
        let e8 = (GaussLegendre::new(8).integrate(0.0, 2.0, |x| (-x).exp()) - exact).abs();
        assert!(e8 < 1e-12, "{e8}");
    }
}
