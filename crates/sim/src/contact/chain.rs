//! The beam as the contact model sees it: a chain of points evenly spaced in arc length, each a
//! disc of the beam's contact radius, interpolated from the Chebyshev nodes.
//!
//! With node positions r_k = r(0) + Σ_j C_kj e_t(θ_j) (C the cumulative-integration matrix), the
//! chain point at s_m is their interpolant p_m = Σ_k L_mk r_k (L the Lagrange basis of the
//! nodes at s_m), i.e. p_m = r(0) + Σ_j D_mj e_t(θ_j) with D = L C. A force F on p_m does the
//! virtual work F·δp_m = Σ_k L_mk F·δr_k, so it is the nodal load F_k = L_mk F exactly, and
//! the beam's internal force at a collocation node is n(s_i) = n(0) − Σ_m H_im F_m with
//! H_im = Σ_k (C_ik / w_k) L_mk (w_k the Clenshaw–Curtis weights: a nodal force is a line
//! density F_k / w_k, whose integral from 0 is the C-weighted sum). Σ_k L_mk = 1, so the end of
//! the beam receives the total force exactly.
//!
//! The spacing h of the points is at most the contact radius r: a point of radius 0 (a wall's
//! end) meets the chain's surface within r − √(r² − h²/4) ≤ 0.13 r of the smooth tube, and two
//! chains cannot slip through each other between points.

use bucklebot_contact::geometry::{Aabb, Vec2};
use bucklebot_elastica::cheb::Cheb;

/// Points per broad-phase block of a chain.
pub(crate) const BLOCK: usize = 8;

/// Interpolation data of the contact chain for one Chebyshev degree.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    /// Number of Chebyshev nodes N + 1.
    pub np: usize,
    /// Arc length of each chain point, 0 … 1.
    pub s: Vec<f64>,
    /// D, row-major M × np: p_m = r(0) + Σ_j D_mj (cos θ_j, sin θ_j).
    pub d: Vec<f64>,
    /// H, row-major np × M: n(s_i) = n(0) − Σ_m H_im F_m.
    pub h: Vec<f64>,
}

impl Chain {
    /// The chain for `cheb` with points at most `spacing` apart (at least 2 points).
    pub fn new(cheb: &Cheb, cum: &[f64], spacing: f64) -> Self {
        let np = cheb.degree + 1;
        let segments = ((1.0 / spacing).ceil() as usize).max(1);
        let m = segments + 1;
        let s: Vec<f64> = (0..m).map(|k| k as f64 / segments as f64).collect();
        // The tunnelling guard relies on it (`guard::check_crossings`).
        debug_assert!(s.windows(2).all(|w| w[1] - w[0] <= spacing + 4.0 * f64::EPSILON));
        // Lagrange basis L_mk: the interpolant of the unit vector e_k evaluated at s_m.
        let mut l = vec![0.0; m * np];
        let mut e = vec![0.0; np];
        for k in 0..np {
            e.fill(0.0);
            e[k] = 1.0;
            let coef = cheb.coefficients(&e);
            for (row, &sm) in s.iter().enumerate() {
                // Exact at the nodes (round-off of the series otherwise).
                let value = match cheb.nodes.iter().position(|&x| (x - sm).abs() < 1e-14) {
                    Some(j) => {
                        if j == k {
                            1.0
                        } else {
                            0.0
                        }
                    }
                    None => cheb.eval_coefficients(&coef, sm),
                };
                l[row * np + k] = value;
            }
        }
        let mut d = vec![0.0; m * np];
        for row in 0..m {
            for j in 0..np {
                d[row * np + j] = (0..np).map(|k| l[row * np + k] * cum[k * np + j]).sum();
            }
        }
        let mut h = vec![0.0; np * m];
        for i in 0..np {
            for row in 0..m {
                h[i * m + row] = (0..np).map(|k| cum[i * np + k] / cheb.weights[k] * l[row * np + k]).sum();
            }
        }
        Self { np, s, d, h }
    }

    /// Number of chain points M.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Row m of D.
    #[inline]
    pub fn d_row(&self, m: usize) -> &[f64] {
        &self.d[m * self.np..(m + 1) * self.np]
    }

    /// H_im.
    #[inline]
    pub fn h_at(&self, i: usize, m: usize) -> f64 {
        self.h[i * self.s.len() + m]
    }

    /// The chain points of a beam starting at `origin` with (sin θ_j, cos θ_j) = `sc`.
    pub fn points(&self, origin: Vec2, sc: &[(f64, f64)], out: &mut Vec<Vec2>) {
        out.clear();
        for m in 0..self.len() {
            let mut p = origin;
            for (dj, (s, c)) in self.d_row(m).iter().zip(sc) {
                p.x += dj * c;
                p.y += dj * s;
            }
            out.push(p);
        }
    }

    /// Bounding boxes of consecutive blocks of [`BLOCK`] points (the last block shares its first
    /// point with the one before, so that every element lies in a block), not inflated.
    pub fn blocks(points: &[Vec2], out: &mut Vec<Aabb>) {
        out.clear();
        let m = points.len();
        let mut start = 0;
        while start + 1 < m {
            let end = (start + BLOCK).min(m - 1);
            let mut b = Aabb::from_points(points[start], points[start]);
            for p in &points[start..=end] {
                b = b.union(&Aabb::from_points(*p, *p));
            }
            out.push(b);
            start = end;
        }
    }

    /// The points `(first, last)` (inclusive) of block `k`: consecutive blocks share an end point.
    #[inline]
    pub fn block_range(k: usize, m: usize) -> (usize, usize) {
        let first = k * BLOCK;
        (first, (first + BLOCK).min(m - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::cumulative_matrix;

    /// The chain of a known shape: θ(s) = a s (a circular arc), exact points
    /// (sin(a s)/a, (1 − cos(a s))/a); the mapping H reproduces n of a uniform load.
    #[test]
    fn chain_points_interpolate_an_arc() {
        let cheb = Cheb::new(14, 0.0, 1.0);
        let cum = cumulative_matrix(&cheb);
        let chain = Chain::new(&cheb, &cum, 0.01);
        assert_eq!(chain.len(), 101);
        let a = 2.0;
        let sc: Vec<(f64, f64)> = cheb.nodes.iter().map(|s| (a * s).sin_cos()).collect();
        let mut pts = Vec::new();
        chain.points(Vec2::zeros(), &sc, &mut pts);
        let mut worst = 0.0_f64;
        for (p, s) in pts.iter().zip(&chain.s) {
            let exact = Vec2::new((a * s).sin() / a, (1.0 - (a * s).cos()) / a);
            worst = worst.max((p - exact).norm());
        }
        assert!(worst < 1e-9, "chain error {worst:e}");
        // A uniform unit line load on the chain's points (point loads h, halved at the ends: the
        // trapezoid rule) gives n(s_i) = n(0) − s_i up to the rule's error on the Lagrange basis,
        // which falls as h²: 1.7e-3 at h = 0.01, four times less at h = 0.005.
        let uniform_error = |chain: &Chain| {
            let m = chain.len();
            (0..chain.np)
                .map(|i| {
                    let total: f64 = (0..m)
                        .map(|k| {
                            chain.h_at(i, k) * if k == 0 || k == m - 1 { 0.5 } else { 1.0 } / (m - 1) as f64
                        })
                        .sum();
                    (total - cheb.nodes[i]).abs()
                })
                .fold(0.0, f64::max)
        };
        let coarse = uniform_error(&chain);
        let fine = uniform_error(&Chain::new(&cheb, &cum, 0.005));
        assert!(coarse < 2.5e-3, "uniform load: n off by {coarse:e}");
        assert!(fine < coarse / 3.5, "uniform load: {fine:e} at h/2 against {coarse:e}");
        let m = chain.len();
        // Σ_k L_mk = 1: H at the last node sums any set of point loads exactly.
        for k in 0..m {
            assert!((chain.h_at(chain.np - 1, k) - 1.0).abs() < 1e-12);
        }
    }
}
