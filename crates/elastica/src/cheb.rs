//! Chebyshev–Gauss–Lobatto collocation on an interval `[a, b]`.
//!
//! Nodes $s_j = a + (b-a)(1 - \cos(j\pi/N))/2$, $j = 0..N$, so that $s_0 = a$ and $s_N = b$.
//! The first-derivative matrix is Trefethen's `cheb` (Spectral Methods in MATLAB, ch. 6) with
//! the diagonal set by the negative-sum trick; the second derivative is its square. For an
//! analytic function the interpolant, its derivatives and the Clenshaw–Curtis quadrature converge
//! geometrically in $N$.

use std::f64::consts::PI;

/// Collocation data on `[a, b]` with `N + 1` Chebyshev–Gauss–Lobatto nodes.
#[derive(Debug, Clone)]
pub struct Cheb {
    /// Polynomial degree `N` (there are `N + 1` nodes).
    pub degree: usize,
    /// Left end `a`.
    pub a: f64,
    /// Right end `b`.
    pub b: f64,
    /// Nodes, increasing from `a` to `b`.
    pub nodes: Vec<f64>,
    /// First-derivative matrix, row-major, `(N+1) × (N+1)`, d/ds.
    pub d1: Vec<f64>,
    /// Second-derivative matrix, row-major, `(N+1) × (N+1)`, d²/ds².
    pub d2: Vec<f64>,
    /// Clenshaw–Curtis weights: $\int_a^b f\\,ds \approx \sum_j w_j f(s_j)$.
    pub weights: Vec<f64>,
}

impl Cheb {
    /// Builds the nodes, matrices and weights. `degree >= 2`.
    pub fn new(degree: usize, a: f64, b: f64) -> Self {
        let n = degree;
        let np = n + 1;
        // x_j = cos(jπ/N) on [-1, 1], decreasing; s = a + (b - a)(1 - x)/2 increasing.
        let x: Vec<f64> = (0..np).map(|j| (PI * j as f64 / n as f64).cos()).collect();
        let nodes: Vec<f64> = x.iter().map(|&xj| a + (b - a) * (1.0 - xj) / 2.0).collect();
        let c = |j: usize| -> f64 {
            let base = if j == 0 || j == n { 2.0 } else { 1.0 };
            if j % 2 == 0 {
                base
            } else {
                -base
            }
        };
        // d/dx on the x nodes, then d/ds = -2/(b - a) d/dx.
        let scale = -2.0 / (b - a);
        let mut d1 = vec![0.0; np * np];
        for i in 0..np {
            let mut row_sum = 0.0;
            for j in 0..np {
                if i != j {
                    let v = c(i) / c(j) / (x[i] - x[j]);
                    d1[i * np + j] = v * scale;
                    row_sum += v * scale;
                }
            }
            d1[i * np + i] = -row_sum;
        }
        let mut d2 = vec![0.0; np * np];
        for i in 0..np {
            for k in 0..np {
                let dik = d1[i * np + k];
                if dik == 0.0 {
                    continue;
                }
                for j in 0..np {
                    d2[i * np + j] += dik * d1[k * np + j];
                }
            }
        }
        let weights = clenshaw_curtis(n).into_iter().map(|w| w * (b - a) / 2.0).collect();
        Self { degree: n, a, b, nodes, d1, d2, weights }
    }

    /// Number of nodes, `N + 1`.
    pub fn len(&self) -> usize {
        self.degree + 1
    }

    /// Always false (there are at least three nodes).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Row `i` of the first-derivative matrix.
    pub fn d1_row(&self, i: usize) -> &[f64] {
        let np = self.len();
        &self.d1[i * np..(i + 1) * np]
    }

    /// Row `i` of the second-derivative matrix.
    pub fn d2_row(&self, i: usize) -> &[f64] {
        let np = self.len();
        &self.d2[i * np..(i + 1) * np]
    }

    /// $\int_a^b f\\,ds$ from the nodal values.
    pub fn integrate(&self, values: &[f64]) -> f64 {
        self.weights.iter().zip(values).map(|(w, v)| w * v).sum()
    }

    /// Chebyshev coefficients $c_k$ of the interpolant, $f(x) = \sum_k c_k T_k(x)$.
    pub fn coefficients(&self, values: &[f64]) -> Vec<f64> {
        let n = self.degree;
        let np = n + 1;
        let mut coef = vec![0.0; np];
        for (k, ck) in coef.iter_mut().enumerate() {
            let mut sum = 0.0;
            for (j, v) in values.iter().enumerate().take(np) {
                let w = if j == 0 || j == n { 0.5 } else { 1.0 };
                sum += w * v * (PI * (j * k) as f64 / n as f64).cos();
            }
            let scale = if k == 0 || k == n { 1.0 / n as f64 } else { 2.0 / n as f64 };
            *ck = sum * scale;
        }
        coef
    }

    /// Maps `s` in `[a, b]` to `x` in `[-1, 1]` (with `x(a) = 1`).
    pub fn to_x(&self, s: f64) -> f64 {
        1.0 - 2.0 * (s - self.a) / (self.b - self.a)
    }

    /// Evaluates the Chebyshev series `coef` at `s` (Clenshaw's recurrence).
    pub fn eval_coefficients(&self, coef: &[f64], s: f64) -> f64 {
        clenshaw(coef, self.to_x(s))
    }

    /// Coefficients of the antiderivative $F(s) = \int_a^s f\\,ds'$ (so $F(a) = 0$).
    pub fn antiderivative(&self, coef: &[f64]) -> Vec<f64> {
        // Work in x (x(a) = 1): ∫ T_k dx relations, then ds = -(b - a)/2 dx.
        let n = coef.len();
        let mut c = vec![0.0; n + 1];
        let get = |k: usize| -> f64 {
            if k < n {
                coef[k]
            } else {
                0.0
            }
        };
        for (k, ck) in c.iter_mut().enumerate().skip(1) {
            let prev = if k == 1 { 2.0 * get(0) } else { get(k - 1) };
            *ck = (prev - get(k + 1)) / (2.0 * k as f64);
        }
        // Constant so that G(1) = 0 where G(x) = ∫ f dx; then F = -(b - a)/2 · G.
        let at_one: f64 = c.iter().skip(1).sum();
        c[0] = -at_one;
        let scale = -(self.b - self.a) / 2.0;
        c.iter_mut().for_each(|v| *v *= scale);
        c
    }
}

/// Clenshaw–Curtis weights on `[-1, 1]` for the `N + 1` Lobatto nodes (Trefethen's `clencurt`).
fn clenshaw_curtis(n: usize) -> Vec<f64> {
    let np = n + 1;
    let mut w = vec![0.0; np];
    let theta: Vec<f64> = (0..np).map(|j| PI * j as f64 / n as f64).collect();
    let inner: Vec<usize> = (1..n).collect();
    let mut v = vec![1.0; np];
    if n % 2 == 0 {
        let end = 1.0 / ((n * n) as f64 - 1.0);
        w[0] = end;
        w[n] = end;
        for k in 1..n / 2 {
            for &j in &inner {
                v[j] -= 2.0 * (2.0 * k as f64 * theta[j]).cos() / (4.0 * (k * k) as f64 - 1.0);
            }
        }
        for &j in &inner {
            v[j] -= (n as f64 * theta[j]).cos() / ((n * n) as f64 - 1.0);
        }
    } else {
        let end = 1.0 / (n * n) as f64;
        w[0] = end;
        w[n] = end;
        for k in 1..=(n - 1) / 2 {
            for &j in &inner {
                v[j] -= 2.0 * (2.0 * k as f64 * theta[j]).cos() / (4.0 * (k * k) as f64 - 1.0);
            }
        }
    }
    for &j in &inner {
        w[j] = 2.0 * v[j] / n as f64;
    }
    w
}

/// Clenshaw's recurrence for $\sum_k c_k T_k(x)$.
pub fn clenshaw(coef: &[f64], x: f64) -> f64 {
    let mut b1 = 0.0;
    let mut b2 = 0.0;
    for &c in coef.iter().skip(1).rev() {
        let b0 = 2.0 * x * b1 - b2 + c;
        b2 = b1;
        b1 = b0;
    }
    x * b1 - b2 + coef.first().copied().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_of_exponential_converges_spectrally() {
        let cheb = Cheb::new(16, 0.0, 0.5);
        let f: Vec<f64> = cheb.nodes.iter().map(|s| (3.0 * s).sin()).collect();
        for i in 0..cheb.len() {
            let s = cheb.nodes[i];
            let d1: f64 = cheb.d1_row(i).iter().zip(&f).map(|(d, v)| d * v).sum();
            let d2: f64 = cheb.d2_row(i).iter().zip(&f).map(|(d, v)| d * v).sum();
            assert!((d1 - 3.0 * (3.0 * s).cos()).abs() < 1e-11, "d1 at {s}: {d1}");
            assert!((d2 + 9.0 * (3.0 * s).sin()).abs() < 1e-9, "d2 at {s}: {d2}");
        }
    }

    #[test]
    fn quadrature_and_antiderivative_are_exact_for_smooth_functions() {
        for n in [8, 9, 20] {
            let cheb = Cheb::new(n, 0.2, 1.3);
            let f: Vec<f64> = cheb.nodes.iter().map(|s| s.exp()).collect();
            let exact = 1.3f64.exp() - 0.2f64.exp();
            let tol = if n < 10 { 1e-7 } else { 1e-13 };
            assert!((cheb.integrate(&f) - exact).abs() < tol, "n = {n}");
            let anti = cheb.antiderivative(&cheb.coefficients(&f));
            for s in [0.2, 0.5, 1.0, 1.3] {
                let value = cheb.eval_coefficients(&anti, s);
                assert!((value - (s.exp() - 0.2f64.exp())).abs() < tol, "n = {n}, s = {s}");
            }
        }
    }
}
