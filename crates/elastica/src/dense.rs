//! A reusable dense LU with partial pivoting on faer's in-place kernels.
//!
//! The Newton loops here solve many small systems of one size. faer's high-level
//! `Mat::partial_piv_lu` allocates on each call; this wrapper keeps the matrix, the permutation
//! and the scratch memory and reuses them, and checks the factor for a zero or non-finite pivot
//! (faer's partial-pivoting LU does not report singularity).
//!
//! **Large systems.** From [`SPARSE_MIN`] unknowns up, [`DenseLu::factor`] factors the matrix
//! by a sparse LU instead (the crate's `sparse::SparseLu`: COLAMD ordering, the symbolic analysis
//! reused while the pattern of nonzeros stays the same). The matrix is still filled densely; the
//! factorization then costs about the fill-in of its pattern instead of n³/3 (a chain of 64
//! microbots, 1263 unknowns in blocks of one beam each: docs/PERFORMANCE.md, "Scaling"). The
//! dense storage keeps the matrix itself, so [`DenseLu::factors`] of a large system holds the
//! matrix, and [`DenseLu::set_factors`] factors it again (the same matrix gives the same factors
//! bit for bit, as a resumed run needs).
//!
//! **Filling a large system without touching all of it.** [`DenseLu::fill`] hands out a
//! [`MatrixFill`] that remembers which entries it wrote. The next fill zeroes only those, and the
//! sparse factorization reads its pattern from them, so neither costs the n² of the dense storage
//! (a chain of 64 microbots spent about 60 % of its step zeroing and scanning the matrix before:
//! docs/PERFORMANCE.md, "Scaling"). The pattern and the values are the same as a full scan's, so
//! the factors are bit for bit those of filling through [`DenseLu::data_mut`].

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{MatMut, MatRef, Par};

/// Order from which [`DenseLu`] factors sparsely: below it, dense LU is as fast (a bucklebot has
/// 40–45 unknowns, a chain of three 43), and every system of the paper stays on the dense path.
pub const SPARSE_MIN: usize = 128;

/// Dense `n × n` LU workspace.
pub struct DenseLu {
    /// Column-major `n × n` storage, overwritten by the factors.
    data: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    buffer: MemBuffer,
    n: usize,
    /// From [`SPARSE_MIN`] up: the sparse factorization of `data` and its pattern (the
    /// column-major positions of the nonzeros).
    sparse: Option<(Vec<usize>, crate::sparse::SparseLu)>,
    /// From [`SPARSE_MIN`] up, after a [`DenseLu::fill`] and until [`DenseLu::data_mut`] or
    /// [`DenseLu::set_factors`]: the entries written since the matrix was last zero (every other
    /// entry of `data` is 0).
    written: Option<Written>,
}

/// The entries of a large matrix written since it was last zero.
#[derive(Debug, Clone)]
struct Written {
    /// Whether each column-major position is in `list`.
    mark: Vec<bool>,
    /// The positions written, each once, in the order of their first write.
    list: Vec<usize>,
}

/// A matrix being filled entry by entry ([`DenseLu::fill`], or over a plain column-major slice by
/// [`MatrixFill::zeroed`]): entries add up, and a large [`DenseLu`]'s fill records where it
/// wrote.
pub struct MatrixFill<'a> {
    data: &'a mut [f64],
    n: usize,
    written: Option<&'a mut Written>,
}

impl<'a> MatrixFill<'a> {
    /// Fills the column-major `n × n` matrix `data` (`data[i + j n] = A_ij`), zeroed first.
    ///
    /// # Panics
    /// If `data` does not hold n² entries.
    pub fn zeroed(data: &'a mut [f64], n: usize) -> Self {
        assert_eq!(data.len(), n * n, "a {n} × {n} matrix");
        data.fill(0.0);
        Self { data, n, written: None }
    }

    /// Adds `v` to entry (`row`, `col`).
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, v: f64) {
        let k = row + col * self.n;
        self.data[k] += v;
        if let Some(w) = self.written.as_deref_mut() {
            if !w.mark[k] {
                w.mark[k] = true;
                w.list.push(k);
            }
        }
    }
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

    /// Whether this workspace factors sparsely (order ≥ [`SPARSE_MIN`]).
    pub fn is_sparse(&self) -> bool {
        self.n >= SPARSE_MIN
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
            self.written = None;
            self.data.copy_from_slice(&factors.data);
            self.perm.copy_from_slice(&factors.perm);
            self.perm_inv.copy_from_slice(&factors.perm_inv);
            if self.is_sparse() {
                // The matrix itself was kept: factor it again.
                self.sparse = None;
                return self.factor_sparse();
            }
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
            sparse: None,
            written: None,
        }
    }

    /// The matrix to fill before [`DenseLu::factor`], column-major (`a[i + j n] = A_ij`);
    /// overwritten by the factors.
    pub fn data_mut(&mut self) -> &mut [f64] {
        // The caller may write anywhere: the next factorization scans the whole matrix.
        self.written = None;
        &mut self.data
    }

    /// The matrix, zeroed, to fill entry by entry before [`DenseLu::factor`]. From
    /// [`SPARSE_MIN`] up only the entries the last fill wrote are zeroed (all of them the first
    /// time), and the fill records what it writes.
    pub fn fill(&mut self) -> MatrixFill<'_> {
        let n = self.n;
        if !self.is_sparse() {
            return MatrixFill::zeroed(&mut self.data, n);
        }
        match &mut self.written {
            Some(w) => {
                for &k in &w.list {
                    self.data[k] = 0.0;
                    w.mark[k] = false;
                }
                w.list.clear();
            }
            None => {
                self.data.fill(0.0);
                self.written = Some(Written { mark: vec![false; n * n], list: Vec::new() });
            }
        }
        MatrixFill { data: &mut self.data, n, written: self.written.as_mut() }
    }

    /// Factorizes the matrix (in place, below [`SPARSE_MIN`]; sparsely, keeping the matrix, from
    /// it up). Returns `false` if a pivot is zero or not finite (sparse: if faer's factorization
    /// fails or an entry is not finite).
    pub fn factor(&mut self) -> bool {
        if self.is_sparse() {
            return self.factor_sparse();
        }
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

    /// The sparse factorization of `data`: the pattern of its nonzeros, analysed again only when
    /// it differs from the last one's.
    fn factor_sparse(&mut self) -> bool {
        let n = self.n;
        // The pattern is exactly the nonzeros of this matrix (a function of the matrix alone, so
        // that a restored workspace analyses the same pattern); compared without allocating.
        // After a fill, only the entries it wrote can be nonzero: they are scanned in order
        // instead of the whole matrix.
        let data = &self.data;
        let written = self.written.as_mut().map(|w| {
            w.list.sort_unstable();
            &w.list
        });
        let nonzeros = || nonzero_positions(data, written.map(Vec::as_slice));
        let same = self.sparse.as_ref().is_some_and(|(p, _)| {
            let mut expected = p.iter();
            nonzeros().all(|k| expected.next() == Some(&k)) && expected.next().is_none()
        });
        if !same {
            let pattern: Vec<usize> = nonzeros().collect();
            let entries: Vec<(usize, usize)> = pattern.iter().map(|&k| (k % n, k / n)).collect();
            match crate::sparse::SparseLu::new(n, &entries) {
                Some(lu) => self.sparse = Some((pattern, lu)),
                None => {
                    self.sparse = None;
                    return false;
                }
            }
        }
        let Some((pattern, lu)) = self.sparse.as_mut() else { return false };
        // The pattern's order (column-major, rows sorted) is the sparse LU's value order.
        for (v, &k) in lu.values_mut().iter_mut().zip(pattern.iter()) {
            *v = self.data[k];
        }
        lu.factor()
    }

    /// Solves in place with the last factorization; returns `false` if the result is not finite.
    pub fn solve(&mut self, rhs: &mut [f64]) -> bool {
        if self.is_sparse() {
            return self.sparse.as_mut().is_some_and(|(_, lu)| lu.solve(rhs));
        }
        let n = self.n;
        let perm = perm_ref(&self.perm, &self.perm_inv);
        let mut rhs_mat = faer::MatMut::from_column_major_slice_mut(rhs, n, 1);
        let stack = MemStack::new(&mut self.buffer);
        let lu = MatRef::from_column_major_slice(&self.data, n, n);
        solve::solve_in_place(lu, lu, perm, rhs_mat.as_mut(), Par::Seq, stack);
        rhs.iter().all(|v| v.is_finite())
    }
}

/// The positions of the nonzeros of `data`, in order, among `written` (sorted; every other entry
/// is 0) or among all entries.
fn nonzero_positions<'a>(data: &'a [f64], written: Option<&'a [usize]>) -> impl Iterator<Item = usize> + 'a {
    let (listed, all) = match written {
        Some(list) => (Some(list.iter().copied()), None),
        None => (None, Some(0..data.len())),
    };
    listed.into_iter().flatten().chain(all.into_iter().flatten()).filter(move |&k| data[k] != 0.0)
}

fn perm_ref<'a>(perm: &'a [usize], perm_inv: &'a [usize]) -> faer::perm::PermRef<'a, usize> {
    faer::perm::PermRef::new_checked(perm, perm_inv, perm.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block-tridiagonal matrix of order `n` (blocks of 7, diagonally dominant), with a few
    /// far couplings, column-major.
    fn blocky(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                if (i / 7).abs_diff(j / 7) <= 1 || (i + 3 * j) % 97 == 0 {
                    a[i + j * n] = next();
                }
            }
            a[i + i * n] += 8.0;
        }
        a
    }

    #[test]
    fn large_systems_factor_sparsely_solve_exactly_and_restore_bit_for_bit() {
        let n = SPARSE_MIN + 72;
        let a = blocky(n, 3);
        let mut lu = DenseLu::new(n);
        assert!(lu.is_sparse() && !DenseLu::new(SPARSE_MIN - 1).is_sparse());
        lu.data_mut().copy_from_slice(&a);
        assert!(lu.factor());
        let x_true: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| a[i + j * n] * x_true[j]).sum()).collect();
        let mut x = b.clone();
        assert!(lu.solve(&mut x));
        let err = x.iter().zip(&x_true).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "error {err}");
        // The checkpoint holds the matrix; a fresh workspace restored from it solves bit for bit
        // as the original does, also after the values change with the same pattern.
        let saved = lu.factors();
        let mut again = DenseLu::new(n);
        assert!(again.set_factors(&saved));
        let mut y = b.clone();
        assert!(again.solve(&mut y));
        assert_eq!(x, y);
        let a2: Vec<f64> = a.iter().map(|v| if *v != 0.0 { v * 1.01 } else { 0.0 }).collect();
        for w in [&mut lu, &mut again] {
            w.data_mut().copy_from_slice(&a2);
            assert!(w.factor());
        }
        let (mut p, mut q) = (b.clone(), b.clone());
        assert!(lu.solve(&mut p) && again.solve(&mut q));
        assert_eq!(p, q);
        // A singular matrix (a zero column) is reported.
        let mut singular = a.clone();
        for i in 0..n {
            singular[i + 5 * n] = 0.0;
        }
        lu.data_mut().copy_from_slice(&singular);
        let mut z = b.clone();
        assert!(!lu.factor() || !lu.solve(&mut z));
    }

    /// Fills `lu` with `a` entry by entry through [`DenseLu::fill`] (the nonzeros only, in
    /// the order a residual would write them: rows first).
    fn fill_entries(lu: &mut DenseLu, a: &[f64], n: usize) {
        let mut fill = lu.fill();
        for i in 0..n {
            for j in 0..n {
                if a[i + j * n] != 0.0 {
                    fill.add(i, j, a[i + j * n]);
                }
            }
        }
    }

    #[test]
    fn a_tracked_fill_factors_as_the_full_matrix_does_while_its_pattern_changes() {
        let n = SPARSE_MIN + 40;
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.61).cos()).collect();
        let mut tracked = DenseLu::new(n);
        let mut full = DenseLu::new(n);
        // Patterns that grow, shrink and move (some entries leave, others arrive), then an entry
        // written twice that cancels to 0 (a full scan leaves it out of the pattern too).
        for seed in [3, 3, 5, 4, 4] {
            let mut a = blocky(n, seed);
            if seed == 5 {
                for k in (0..n * n).step_by(11) {
                    a[k] = 0.0;
                }
                for i in 0..n {
                    a[i + i * n] = 9.0;
                }
            }
            fill_entries(&mut tracked, &a, n);
            if seed == 4 {
                let mut fill = tracked.fill();
                for i in 0..n {
                    for j in 0..n {
                        fill.add(i, j, a[i + j * n]);
                    }
                }
                fill.add(1, 2, 0.5);
                fill.add(1, 2, -0.5 - a[1 + 2 * n]);
                a[1 + 2 * n] = 0.0;
            }
            full.data_mut().copy_from_slice(&a);
            assert!(tracked.factor() && full.factor());
            assert_eq!(tracked.data, full.data, "the matrix, seed {seed}");
            assert_eq!(tracked.sparse.as_ref().map(|s| &s.0), full.sparse.as_ref().map(|s| &s.0));
            let (mut x, mut y) = (b.clone(), b.clone());
            assert!(tracked.solve(&mut x) && full.solve(&mut y));
            assert_eq!(x, y, "seed {seed}");
        }
        // After the matrix was handed out whole, or restored, a fill starts from a zero matrix:
        // entries outside the last fill's list, written through `data_mut` or put back by
        // `set_factors`, are zeroed too. The fills below write a sparser pattern than `full`'s.
        let mut a = blocky(n, 6);
        for k in (0..n * n).step_by(11) {
            a[k] = 0.0;
        }
        for i in 0..n {
            a[i + i * n] = 9.0;
        }
        let outside = (0..n * n).find(|&k| a[k] == 0.0 && full.data[k] != 0.0).expect("an entry outside");
        fill_entries(&mut tracked, &a, n);
        tracked.data_mut()[outside] = 1e3;
        fill_entries(&mut tracked, &a, n);
        assert_eq!(tracked.data, a, "after data_mut");
        let saved = full.factors();
        assert!(tracked.set_factors(&saved));
        assert!(saved.data[outside] != 0.0);
        fill_entries(&mut tracked, &a, n);
        assert_eq!(tracked.data, a, "after set_factors");
        // Below SPARSE_MIN the fill zeroes the whole matrix (the factors overwrote it).
        let mut small = DenseLu::new(3);
        small.data_mut().fill(4.0);
        small.fill().add(0, 0, 2.0);
        assert_eq!(small.data, [2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    }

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
