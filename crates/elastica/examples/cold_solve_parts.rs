//! Where a cold steady solve's time goes: the cold start's guess (the λ-dependent onset and the
//! λ = 0 elliptic amplitude), the whole solve with its Newton counts, and the dense LU (the
//! crate's own kernel, `DenseLu`) against faer's and nalgebra's on the same matrix, at the steady
//! solver's 20 unknowns and at 23, 31 and 45, a bucklebot step's sizes (docs/PERFORMANCE.md, "The
//! cold solve against issue 12's 3 µs"). `cargo run --release -p bucklebot-elastica --example
//! cold_solve_parts`
use bucklebot_analytic::{onset, pinned};
use bucklebot_elastica::dense::DenseLu;
use bucklebot_elastica::{ElasticaError, SteadyConfig, SteadyProblem, SteadySolver};
use std::hint::black_box;
use std::time::Instant;

/// Best of 20 batches of `n` calls, µs per call.
fn best_us(n: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..20 {
        let t = Instant::now();
        for _ in 0..n {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / n as f64);
    }
    best * 1e6
}

/// faer's in-place partial-pivoting LU and solve of `m` (what `DenseLu` called before its own
/// kernel), its scratch allocated once: µs per factorization and solve.
fn faer_lu_us(m: &[f64], rhs: &[f64], n: usize) -> f64 {
    use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
    use faer::linalg::lu::partial_pivoting::{factor, solve};
    use faer::{MatMut, MatRef, Par};
    let req = StackReq::any_of(&[
        factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
        solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
    ]);
    let mut buffer = MemBuffer::new(req);
    let (mut a, mut b) = (m.to_vec(), rhs.to_vec());
    let (mut perm, mut perm_inv) = (vec![0usize; n], vec![0usize; n]);
    best_us(20000, || {
        a.copy_from_slice(m);
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut a, n, n),
            &mut perm,
            &mut perm_inv,
            Par::Seq,
            MemStack::new(&mut buffer),
            Default::default(),
        );
        b.copy_from_slice(rhs);
        let lu = MatRef::from_column_major_slice(&a, n, n);
        let p = faer::perm::PermRef::new_checked(&perm, &perm_inv, n);
        solve::solve_in_place(
            lu,
            lu,
            p,
            MatMut::from_column_major_slice_mut(&mut b, n, 1),
            Par::Seq,
            MemStack::new(&mut buffer),
        );
        black_box(&b);
    })
}

fn main() -> Result<(), ElasticaError> {
    let config = SteadyConfig::default();
    for (force, lambda) in [(20.0, 0.0), (100.0, 0.3), (1000.0, 1.0)] {
        let fc = best_us(20000, || {
            black_box(onset::critical_force_mode(black_box(lambda), 1).ok());
        });
        let psi = best_us(20000, || {
            black_box(pinned::psi_from_force(black_box(force), 1).ok());
        });
        let mut solver = SteadySolver::new(config)?;
        let problem = SteadyProblem::new(force, lambda);
        let stats = solver.solve(&problem)?.stats;
        let solve = best_us(20000, || {
            black_box(solver.solve(black_box(&problem)).ok());
        });
        println!(
            "𝓕 {force}, λ {lambda}: solve {solve:.2} µs ({} Newton iterations, {} factorizations); guess: onset {fc:.3} µs, elliptic amplitude {psi:.3} µs",
            stats.iterations, stats.factorizations
        );
    }
    for n in [config.degree, 23, 31, 45] {
        // A well-conditioned test matrix of the solver's order (diagonally dominant).
        let m: Vec<f64> = (0..n * n)
            .map(|k| ((k * 7919 % 1000) as f64 / 1000.0) + if k % (n + 1) == 0 { 5.0 } else { 0.0 })
            .collect();
        let rhs: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut lu = DenseLu::new(n);
        let mut b = rhs.clone();
        let own = best_us(20000, || {
            lu.data_mut().copy_from_slice(&m);
            lu.factor();
            b.copy_from_slice(&rhs);
            lu.solve(&mut b);
            black_box(&b);
        });
        let faer = faer_lu_us(&m, &rhs, n);
        let nalgebra = best_us(20000, || {
            let a = nalgebra::DMatrix::from_column_slice(n, n, &m);
            black_box(a.lu().solve(&nalgebra::DVector::from_column_slice(&rhs)));
        });
        println!(
            "n = {n}: LU and one solve, DenseLu {own:.2} µs, faer (in place, scratch kept) {faer:.2} µs, nalgebra (allocating) {nalgebra:.2} µs"
        );
    }
    Ok(())
}
