//! A reusable dense LU with partial pivoting on faer's in-place kernels.
//!
//! The Newton loops here solve many small systems of one size. faer's high-level
//! `Mat::partial_piv_lu` allocates on each call; this wrapper keeps the matrix, the permutation
//! and the scratch memory and reuses them, and checks the factor for a zero or non-finite pivot
//! (faer's partial-pivoting LU does not report singularity).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{MatMut, MatRef, Par};

/// Dense `n × n` LU workspace.
pub struct DenseLu {
    /// Column-major `n × n` storage, overwritten by the factors.
    data: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    buffer: MemBuffer,
    n: usize,
}

impl std::fmt::Debug for DenseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseLu").field("n", &self.n).finish()
    }
}

/// The factors held by a [`DenseLu`] ([`DenseLu::factors`]), to restore them later.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LuFactors {
    /// Order.
    pub n: usize,
    /// L and U, column-major, as [`DenseLu::data_mut`] holds them after a factorization.
    pub data: Vec<f64>,
    /// Row permutation and its inverse.
    pub perm: Vec<usize>,
    /// Inverse of `perm`.
    pub perm_inv: Vec<usize>,
}

impl DenseLu {
    /// A copy of what the workspace holds (the factors after [`DenseLu::factor`]).
    pub fn factors(&self) -> LuFactors {
        LuFactors {
            n: self.n,
            data: self.data.clone(),
            perm: self.perm.clone(),
            perm_inv: self.perm_inv.clone(),
        }
    }

    /// Puts `factors` back (from a workspace of the same order); `false`, and nothing changed, if
    /// the order or a length differs or a permutation index is out of range.
    pub fn set_factors(&mut self, factors: &LuFactors) -> bool {
        let n = self.n;
        let ok = factors.n == n
            && factors.data.len() == n * n
            && factors.perm.len() == n
            && factors.perm_inv.len() == n
            && factors.perm.iter().chain(&factors.perm_inv).all(|&i| i < n);
        if ok {
            self.data.copy_from_slice(&factors.data);
            self.perm.copy_from_slice(&factors.perm);
            self.perm_inv.copy_from_slice(&factors.perm_inv);
        }
        ok
    }

    /// Workspace for `n × n` systems.
    pub fn new(n: usize) -> Self {
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
            solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
        ]);
        Self {
            data: vec![0.0; n * n],
            perm: vec![0; n],
            perm_inv: vec![0; n],
            buffer: MemBuffer::new(req),
            n,
        }
    }

    /// The matrix to fill before [`DenseLu::factor`], column-major (`a[i + j n] = A_ij`);
    /// overwritten by the factors.
    pub fn data_mut(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Factorizes the matrix in place. Returns `false` if a pivot is zero or not finite.
    pub fn factor(&mut self) -> bool {
        let stack = MemStack::new(&mut self.buffer);
        let n = self.n;
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut self.data, n, n),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            stack,
            Default::default(),
        );
        let max_pivot = (0..n).map(|i| self.data[i * (n + 1)].abs()).fold(0.0, f64::max);
        (0..n).all(|i| {
            let p = self.data[i * (n + 1)];
            p.is_finite() && p.abs() > 1e-14 * max_pivot
        })
    }

    /// Solves in place with the last factorization; returns `false` if the result is not finite.
    pub fn solve(&mut self, rhs: &mut [f64]) -> bool {
        let n = self.n;
        let perm = perm_ref(&self.perm, &self.perm_inv);
        let mut rhs_mat = faer::MatMut::from_column_major_slice_mut(rhs, n, 1);
        let stack = MemStack::new(&mut self.buffer);
        let lu = MatRef::from_column_major_slice(&self.data, n, n);
        solve::solve_in_place(lu, lu, perm, rhs_mat.as_mut(), Par::Seq, stack);
        rhs.iter().all(|v| v.is_finite())
    }
}

fn perm_ref<'a>(perm: &'a [usize], perm_inv: &'a [usize]) -> faer::perm::PermRef<'a, usize> {
    faer::perm::PermRef::new_checked(perm, perm_inv, perm.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_system_and_flags_a_singular_one() {
        let mut lu = DenseLu::new(3);
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                lu.data_mut()[i + 3 * j] = a[i][j];
            }
        }
        assert!(lu.factor());
        let mut b = [3.0, 2.0, 4.0]; // x = (1, 1, 1)
        assert!(lu.solve(&mut b));
        for v in b {
            assert!((v - 1.0).abs() < 1e-14);
        }
        for i in 0..3 {
            for j in 0..3 {
                lu.data_mut()[i + 3 * j] = (i + j) as f64;
            }
        }
        assert!(!lu.factor());
    }
}
