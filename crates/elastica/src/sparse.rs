//! A sparse LU on faer whose symbolic factorization is computed once and reused.
//!
//! The pattern (a list of `(row, col)` entries) is fixed at construction: the column ordering
//! (COLAMD) and the symbolic analysis happen there, once. Each Newton iteration only writes the
//! values ([`SparseLu::values_mut`], addressed through [`SparseLu::position`]) and refactorizes
//! numerically.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

/// Sparse `n × n` LU with a fixed pattern.
pub struct SparseLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
    buffer: MemBuffer,
    factored: bool,
}

impl std::fmt::Debug for SparseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseLu").field("n", &self.n).field("nnz", &self.values.len()).finish()
    }
}

impl SparseLu {
    /// Analyses the pattern (duplicates are merged). Returns `None` if faer's symbolic
    /// factorization fails.
    pub fn new(n: usize, entries: &[(usize, usize)]) -> Option<Self> {
        let mut sorted: Vec<(usize, usize)> = entries.iter().map(|&(r, c)| (c, r)).collect();
        sorted.sort_unstable();
        sorted.dedup();
        let mut col_ptr = vec![0usize; n + 1];
        let mut row_idx = Vec::with_capacity(sorted.len());
        for &(c, r) in &sorted {
            col_ptr[c + 1] += 1;
            row_idx.push(r);
        }
        for c in 0..n {
            col_ptr[c + 1] += col_ptr[c];
        }
        let symbolic = {
            let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
            factorize_symbolic_lu(pattern, Default::default()).ok()?
        };
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let values = vec![0.0; row_idx.len()];
        Some(Self {
            n,
            col_ptr,
            row_idx,
            values,
            symbolic,
            numeric: NumericLu::new(),
            buffer: MemBuffer::new(req),
            factored: false,
        })
    }

    /// Index into [`SparseLu::values_mut`] of entry `(row, col)`, if it is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let start = self.col_ptr[col];
        let end = self.col_ptr[col + 1];
        self.row_idx[start..end].binary_search(&row).ok().map(|k| start + k)
    }

    /// The values in the pattern's (column-major, sorted) order.
    pub fn values_mut(&mut self) -> &mut [f64] {
        self.factored = false;
        &mut self.values
    }

    /// Numeric factorization with the stored symbolic analysis. Returns `false` when faer
    /// reports a failure or the values are not finite.
    pub fn factor(&mut self) -> bool {
        if !self.values.iter().all(|v| v.is_finite()) {
            return false;
        }
        let pattern =
            SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx);
        let matrix = SparseColMatRef::new(pattern, &self.values);
        let stack = MemStack::new(&mut self.buffer);
        self.factored = self
            .symbolic
            .factorize_numeric_lu(&mut self.numeric, matrix, Par::Seq, stack, Default::default())
            .is_ok();
        self.factored
    }

    /// Solves in place with the last factorization; `false` if there is none or the result is
    /// not finite.
    pub fn solve(&mut self, rhs: &mut [f64]) -> bool {
        if !self.factored {
            return false;
        }
        let n = self.n;
        let lu =
            faer::sparse::linalg::lu::LuRef::<'_, usize, f64>::new_unchecked(&self.symbolic, &self.numeric);
        let stack = MemStack::new(&mut self.buffer);
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            stack,
        );
        rhs.iter().all(|v| v.is_finite())
    }
}
