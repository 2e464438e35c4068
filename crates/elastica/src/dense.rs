//! A reusable dense LU with partial pivoting.
//!
//! The Newton loops here solve many small systems of one size (20 unknowns for the steady
//! solver, 23–45 for a bucklebot's step). This workspace keeps the matrix, the permutation and
//! the scratch memory and reuses them, and checks the factor for a zero or non-finite pivot.
//!
//! **Small systems** (below [`SPARSE_MIN`]) are factored by the crate's own kernel: the
//! unblocked right-looking LU with partial pivoting (the algorithm of LAPACK's `getf2`). The
//! pivot is the first entry of largest magnitude on or below the diagonal; whole rows are
//! swapped; the column below the pivot is multiplied by the pivot's reciprocal (`getf2` divides
//! instead below the smallest normal number, where the reciprocal overflows; such a pivot fails
//! [`DenseLu::factor`]'s pivot test anyway); the trailing matrix takes a rank-one update. The
//! kernel takes two pivots per pass over the trailing matrix and four columns at a time, in the
//! one-pivot order, so its bits are those of the textbook loops (test
//! `the_kernel_gives_the_bits_of_the_textbook_algorithm`). At 20–45 unknowns it is 1.5–2×
//! faster than faer's recursive, blocked LU, whose set-up dominates at these sizes
//! (docs/PERFORMANCE.md, "The cold solve against issue 12's 3 µs").
//!
//! Its loops are compiled for the widest vector instructions the processor has, chosen when the
//! program runs (pulp's `Arch::dispatch`, the dispatcher faer itself uses). **The bits do not
//! depend on that choice:** each entry is updated by a multiplication and a subtraction, never
//! fused (Rust does not contract `a − b·c` into a fused multiply-add), and no sum is split
//! across vector lanes, so a factorization gives the same bits with AVX2 as with the baseline
//! SSE2 (test `the_factors_are_the_same_bits_at_every_vector_width`). faer's matrix products,
//! on which its LU's updates run, use fused multiply-adds where the processor has them, so the
//! dense LU's rounding depended on the machine before. That holds for the dense LU only: the
//! sparse path, faer's eigensolvers and the C library's `sin` and `cos` (glibc picks fused
//! variants at run time) can still round differently on another processor, and whole runs are
//! not shown to match across machines.
//!
//! The factors are stored as faer's were (L below the diagonal, its unit diagonal implied, U on
//! and above it; `perm[i]` the row of A that is row i of PA), so [`LuFactors`] saved by earlier
//! versions still solve (test `factors_saved_by_faer_still_solve`).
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

/// Order from which [`DenseLu`] factors sparsely: below it, dense LU is as fast (a bucklebot has
/// 40–45 unknowns, a chain of three 43), and every system of the paper stays on the dense path.
pub const SPARSE_MIN: usize = 128;

/// Dense `n × n` LU workspace.
pub struct DenseLu {
    /// Column-major `n × n` storage, overwritten by the factors.
    data: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    /// The permuted right-hand side of a dense solve.
    scratch: Vec<f64>,
    /// The vector instructions the dense kernels run with (detected once).
    arch: pulp::Arch,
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
    /// the order or a length differs, or (below [`SPARSE_MIN`], where the solve uses it) `perm`
    /// is not a permutation with inverse `perm_inv`. A large system's factors hold the matrix
    /// itself and an unused permutation.
    pub fn set_factors(&mut self, factors: &LuFactors) -> bool {
        let n = self.n;
        let permutation = || factors.perm.iter().enumerate().all(|(i, &p)| p < n && factors.perm_inv[p] == i);
        let ok = factors.n == n
            && factors.data.len() == n * n
            && factors.perm.len() == n
            && factors.perm_inv.len() == n
            && factors.perm.iter().chain(&factors.perm_inv).all(|&i| i < n)
            && (self.is_sparse() || permutation());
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
        Self {
            data: vec![0.0; n * n],
            perm: vec![0; n],
            perm_inv: vec![0; n],
            scratch: vec![0.0; n],
            arch: pulp::Arch::new(),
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
        let n = self.n;
        self.arch.dispatch(kernel::Factor { a: &mut self.data, n, perm: &mut self.perm });
        for (i, &p) in self.perm.iter().enumerate() {
            self.perm_inv[p] = i;
        }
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
    ///
    /// # Panics
    /// Below [`SPARSE_MIN`], if `rhs` does not hold n entries (a caller's error, as it was in
    /// faer's solve).
    pub fn solve(&mut self, rhs: &mut [f64]) -> bool {
        if self.is_sparse() {
            return self.sparse.as_mut().is_some_and(|(_, lu)| lu.solve(rhs));
        }
        let n = self.n;
        assert_eq!(rhs.len(), n, "a right-hand side of {n} entries");
        self.arch.dispatch(kernel::Solve {
            lu: &self.data,
            n,
            perm: &self.perm,
            rhs,
            scratch: &mut self.scratch,
        });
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

/// The dense kernels: LU with partial pivoting and its two triangular solves, column-major,
/// written as plain loops over contiguous columns for the compiler to vectorize (each run
/// through [`pulp::Arch::dispatch`], which compiles it for the processor's vector width; the
/// bits are the same at every width: see the module's documentation).
mod kernel {
    /// Factors the column-major `n × n` matrix `a` in place: PA = LU, `perm[i]` the row of A
    /// that is row i of PA. A zero pivot leaves its column unscaled (the caller checks the
    /// pivots).
    pub(super) struct Factor<'a> {
        pub a: &'a mut [f64],
        pub n: usize,
        pub perm: &'a mut [usize],
    }

    impl pulp::WithSimd for Factor<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) {
            let Self { a, n, perm } = self;
            for (i, p) in perm.iter_mut().enumerate() {
                *p = i;
            }
            // Two pivots at a time: the trailing matrix takes both rank-one updates in one pass
            // (each entry loaded and stored once for two updates), in the order of the one-pivot
            // algorithm, so the bits are those of LAPACK's `getf2`.
            let mut k = 0;
            while k + 1 < n {
                pivot(a, n, perm, k);
                let (done, rest) = a.split_at_mut((k + 1) * n);
                let next = &mut rest[..n];
                let u = next[k];
                for (t, &l) in next[k + 1..].iter_mut().zip(&done[k * n + k + 1..]) {
                    *t -= l * u;
                }
                pivot(a, n, perm, k + 1);
                let (done, trailing) = a.split_at_mut((k + 2) * n);
                let (first, second) = done[k * n..].split_at(n);
                rank_two_update(trailing, n, k, first, second);
                k += 2;
            }
            if k < n {
                pivot(a, n, perm, k);
            }
        }
    }

    /// Column `k`'s pivot: the first entry of largest magnitude on or below the diagonal, its row
    /// swapped with row `k` across the whole matrix, the column below it divided by it
    /// (multiplied by its reciprocal; left as it is if the pivot is 0).
    #[inline(always)]
    fn pivot(a: &mut [f64], n: usize, perm: &mut [usize], k: usize) {
        let column = &a[k * n..(k + 1) * n];
        let mut pivot_row = k;
        let mut largest = column[k].abs();
        for (i, v) in column.iter().enumerate().skip(k + 1) {
            if v.abs() > largest {
                largest = v.abs();
                pivot_row = i;
            }
        }
        if pivot_row != k {
            perm.swap(k, pivot_row);
            for j in 0..n {
                a.swap(k + j * n, pivot_row + j * n);
            }
        }
        let pivot = a[k + k * n];
        if pivot != 0.0 {
            let reciprocal = 1.0 / pivot;
            for v in &mut a[k * n + k + 1..(k + 1) * n] {
                *v *= reciprocal;
            }
        }
    }

    /// The columns after `k + 1` (`trailing`, whole columns of `n`) less the two rank-one terms
    /// of pivots `k` and `k + 1` (`first`, `second`: those two columns of the factors): row
    /// `k + 1` of U first, then every entry below as `(a − l₀ u₀) − l₁ u₁`, four columns at a
    /// time (one load of each multiplier for four columns).
    #[inline(always)]
    fn rank_two_update(trailing: &mut [f64], n: usize, k: usize, first: &[f64], second: &[f64]) {
        let l10 = first[k + 1];
        // Slices of one length, so that the loops run without bounds checks.
        let (l0, l1) = (&first[k + 2..n], &second[k + 2..n]);
        let m = l0.len();
        let top = |column: &mut [f64]| {
            let u0 = column[k];
            column[k + 1] -= l10 * u0;
            (u0, column[k + 1])
        };
        let mut quads = trailing.chunks_exact_mut(4 * n);
        for quad in &mut quads {
            let (c0, rest) = quad.split_at_mut(n);
            let (c1, rest) = rest.split_at_mut(n);
            let (c2, c3) = rest.split_at_mut(n);
            let ((a0, b0), (a1, b1), (a2, b2), (a3, b3)) = (top(c0), top(c1), top(c2), top(c3));
            let (c0, c1) = (&mut c0[k + 2..k + 2 + m], &mut c1[k + 2..k + 2 + m]);
            let (c2, c3) = (&mut c2[k + 2..k + 2 + m], &mut c3[k + 2..k + 2 + m]);
            for i in 0..m {
                let (p, q) = (l0[i], l1[i]);
                c0[i] = (c0[i] - p * a0) - q * b0;
                c1[i] = (c1[i] - p * a1) - q * b1;
                c2[i] = (c2[i] - p * a2) - q * b2;
                c3[i] = (c3[i] - p * a3) - q * b3;
            }
        }
        for column in quads.into_remainder().chunks_exact_mut(n) {
            let (u0, u1) = top(column);
            for (t, (&p, &q)) in column[k + 2..k + 2 + m].iter_mut().zip(l0.iter().zip(l1)) {
                *t = (*t - p * u0) - q * u1;
            }
        }
    }

    /// Solves LU x = P b in place of `rhs` with the factors of [`Factor`].
    pub(super) struct Solve<'a> {
        pub lu: &'a [f64],
        pub n: usize,
        pub perm: &'a [usize],
        pub rhs: &'a mut [f64],
        pub scratch: &'a mut [f64],
    }

    impl pulp::WithSimd for Solve<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) {
            let Self { lu, n, perm, rhs, scratch } = self;
            for (x, &p) in scratch.iter_mut().zip(perm) {
                *x = rhs[p];
            }
            // L (unit diagonal), column by column.
            for j in 0..n {
                let x = scratch[j];
                let (_, below) = scratch.split_at_mut(j + 1);
                for (t, &l) in below.iter_mut().zip(&lu[j * n + j + 1..(j + 1) * n]) {
                    *t -= l * x;
                }
            }
            // U, column by column from the last.
            for j in (0..n).rev() {
                let x = scratch[j] / lu[j + j * n];
                scratch[j] = x;
                for (t, &u) in scratch[..j].iter_mut().zip(&lu[j * n..j * n + j]) {
                    *t -= u * x;
                }
            }
            rhs.copy_from_slice(scratch);
        }
    }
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

    /// A dense random matrix of order `n`, entries uniform in (−½, ½), column-major: no
    /// diagonal dominance, so partial pivoting swaps rows in most columns (the tests assert it).
    fn dense(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed ^ 0x9e37_79b9;
        (0..n * n)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            })
            .collect()
    }

    /// How many of the pivots took a row other than their own (`perm[k] ≠ k` counts each row
    /// that ended up elsewhere).
    fn moved_rows(perm: &[usize]) -> usize {
        perm.iter().enumerate().filter(|(i, p)| *i != **p).count()
    }

    /// ‖A x − b‖∞ / (‖A‖∞ ‖x‖∞): the backward error of a solve, about n ε for partial pivoting
    /// on a matrix without element growth.
    fn backward_error(a: &[f64], x: &[f64], b: &[f64], n: usize) -> f64 {
        let norm_a = (0..n).map(|i| (0..n).map(|j| a[i + j * n].abs()).sum::<f64>()).fold(0.0, f64::max);
        let norm_x = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let r = (0..n)
            .map(|i| ((0..n).map(|j| a[i + j * n] * x[j]).sum::<f64>() - b[i]).abs())
            .fold(0.0, f64::max);
        r / (norm_a * norm_x)
    }

    /// faer's partial-pivoting LU of `a` (what [`DenseLu`] used below [`SPARSE_MIN`] until
    /// 2026-12-25), as [`LuFactors`].
    fn faer_factors(a: &[f64], n: usize) -> LuFactors {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::linalg::lu::partial_pivoting::factor;
        let mut data = a.to_vec();
        let (mut perm, mut perm_inv) = (vec![0; n], vec![0; n]);
        let scratch = factor::lu_in_place_scratch::<usize, f64>(n, n, faer::Par::Seq, Default::default());
        let mut buffer = MemBuffer::new(scratch);
        factor::lu_in_place(
            faer::MatMut::from_column_major_slice_mut(&mut data, n, n),
            &mut perm,
            &mut perm_inv,
            faer::Par::Seq,
            MemStack::new(&mut buffer),
            Default::default(),
        );
        LuFactors { n, data, perm, perm_inv }
    }

    #[test]
    fn small_systems_solve_to_round_off_and_match_faers_pivots() {
        for n in [1, 2, 5, 20, 23, 45, 77, SPARSE_MIN - 1] {
            let a = dense(n, n as u64);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
            let mut lu = DenseLu::new(n);
            lu.data_mut().copy_from_slice(&a);
            assert!(lu.factor(), "n = {n}");
            let mut x = b.clone();
            assert!(lu.solve(&mut x));
            let backward = backward_error(&a, &x, &b, n);
            assert!(backward < 1e-14, "n = {n}: backward error {backward}");
            // The same pivots as faer's partial pivoting (the largest entry of each column),
            // rows moved in most columns, and factors equal to faer's to round-off.
            let faer = faer_factors(&a, n);
            let ours = lu.factors();
            assert!(n < 5 || moved_rows(&ours.perm) > n / 2, "n = {n}: perm {:?}", ours.perm);
            assert_eq!(ours.perm, faer.perm, "n = {n}");
            assert_eq!(ours.perm_inv, faer.perm_inv, "n = {n}");
            let diff = ours.data.iter().zip(&faer.data).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
            assert!(diff < 1e-12, "n = {n}: factors differ by {diff}");
            // P A = L U, entry by entry.
            for i in 0..n {
                for j in 0..n {
                    let lu_ij: f64 = (0..=i.min(j))
                        .map(|k| {
                            let l = if k == i { 1.0 } else { ours.data[i + k * n] };
                            l * ours.data[k + j * n]
                        })
                        .sum();
                    let pa = a[ours.perm[i] + j * n];
                    assert!((lu_ij - pa).abs() < 1e-13, "n = {n}: (PA − LU)[{i}, {j}] = {}", lu_ij - pa);
                }
            }
        }
        // A NaN anywhere is refused, by the factorization or by the solve.
        let n = 20;
        let mut a = dense(n, 3);
        a[7 + 11 * n] = f64::NAN;
        let mut lu = DenseLu::new(n);
        lu.data_mut().copy_from_slice(&a);
        let mut x = vec![1.0; n];
        assert!(!lu.factor() || !lu.solve(&mut x));
    }

    #[test]
    fn the_factors_are_the_same_bits_at_every_vector_width() {
        // `DenseLu`'s dispatched kernels against the same kernels run through pulp's scalar path
        // (the baseline instruction set: SSE2 on x86-64) and, where the processor has them,
        // through AVX2 explicitly, so that the comparison is between two widths.
        #[cfg(target_arch = "x86_64")]
        let v3 = pulp::x86::V3::try_new();
        #[cfg(target_arch = "x86_64")]
        if v3.is_none() {
            eprintln!("no AVX2/FMA here: the vector-width test compares the scalar path with itself");
        }
        for n in [3, 20, 23, 45, 100] {
            let a = dense(n, 7 * n as u64);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.41).sin()).collect();
            let mut lu = DenseLu::new(n);
            lu.data_mut().copy_from_slice(&a);
            assert!(lu.factor());
            let mut x = b.clone();
            assert!(lu.solve(&mut x));
            assert!(n < 5 || moved_rows(&lu.perm) > n / 2, "n = {n}: perm {:?}", lu.perm);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            // Factors, permutation and solution of the kernels run on `arch`.
            let on = |arch: pulp::Arch| {
                let (mut data, mut perm, mut y, mut scratch) =
                    (a.clone(), vec![0; n], b.clone(), vec![0.0; n]);
                arch.dispatch(kernel::Factor { a: &mut data, n, perm: &mut perm });
                arch.dispatch(kernel::Solve {
                    lu: &data,
                    n,
                    perm: &perm,
                    rhs: &mut y,
                    scratch: &mut scratch,
                });
                (data, perm, y)
            };
            let mut widths = vec![("scalar", on(pulp::Arch::Scalar))];
            #[cfg(target_arch = "x86_64")]
            if let Some(v3) = v3 {
                widths.push(("AVX2", on(pulp::Arch::V3(v3))));
            }
            for (name, (data, perm, y)) in &widths {
                assert_eq!(bits(&lu.data), bits(data), "n = {n}: factors, {name}");
                assert_eq!(&lu.perm, perm, "n = {n}: {name}");
                assert_eq!(bits(&x), bits(y), "n = {n}: solution, {name}");
            }
        }
    }

    /// The textbook right-looking LU with partial pivoting, one pivot at a time, as plain loops
    /// over the whole matrix: the reference for the kernel's bits.
    fn textbook_lu(a: &mut [f64], n: usize) -> Vec<usize> {
        let mut perm: Vec<usize> = (0..n).collect();
        for k in 0..n {
            let mut p = k;
            for i in k + 1..n {
                if a[i + k * n].abs() > a[p + k * n].abs() {
                    p = i;
                }
            }
            perm.swap(k, p);
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
            let pivot = a[k + k * n];
            if pivot != 0.0 {
                let r = 1.0 / pivot;
                for i in k + 1..n {
                    a[i + k * n] *= r;
                }
            }
            for j in k + 1..n {
                for i in k + 1..n {
                    a[i + j * n] -= a[i + k * n] * a[k + j * n];
                }
            }
        }
        perm
    }

    #[test]
    fn the_kernel_gives_the_bits_of_the_textbook_algorithm() {
        for n in [1, 2, 3, 4, 5, 8, 9, 20, 23, 31, 45, SPARSE_MIN - 1] {
            let a = dense(n, 3 * n as u64 + 1);
            let mut lu = DenseLu::new(n);
            lu.data_mut().copy_from_slice(&a);
            assert!(lu.factor());
            let mut reference = a.clone();
            let perm = textbook_lu(&mut reference, n);
            assert!(n < 5 || moved_rows(&perm) > n / 2, "n = {n}: perm {perm:?}");
            assert_eq!(lu.perm, perm, "n = {n}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lu.data), bits(&reference), "n = {n}");
        }
    }

    #[test]
    fn factors_saved_by_faer_still_solve() {
        // A checkpoint written before the crate's own kernel holds faer's factors: restored,
        // they solve the system to round-off.
        let n = 31;
        let a = dense(n, 11);
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.23).cos()).collect();
        let mut lu = DenseLu::new(n);
        let saved = faer_factors(&a, n);
        assert!(moved_rows(&saved.perm) > n / 2, "perm {:?}", saved.perm);
        // A permutation that repeats a row, or whose inverse does not match, is refused.
        let mut repeated = saved.clone();
        repeated.perm[1] = repeated.perm[0];
        let mut mismatched = saved.clone();
        mismatched.perm_inv.swap(0, 1);
        assert!(!lu.set_factors(&repeated) && !lu.set_factors(&mismatched));
        assert!(lu.set_factors(&saved));
        let mut x = b.clone();
        assert!(lu.solve(&mut x));
        let residual = (0..n)
            .map(|i| ((0..n).map(|j| a[i + j * n] * x[j]).sum::<f64>() - b[i]).abs())
            .fold(0.0, f64::max);
        assert!(residual < 1e-12, "residual {residual}");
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
