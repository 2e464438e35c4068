//! The catalogue of benchmark cases (`bucklebot-benches`' library) holds what the benches and
//! the peer-timing programs assume of it. These tests live here, not in the benches package, so
//! that `cargo test --workspace` does not build criterion (benches/Cargo.toml).

use bucklebot_benches::{exact, median_seconds, SWEEP_CASES};

#[test]
fn sweeps_have_1000_log_spaced_forces() {
    for case in SWEEP_CASES {
        let f = case.forces();
        assert_eq!(f.len(), 1000);
        assert!((f[0] - 10.0).abs() <= 0.0 && (f[999] - 1000.0).abs() <= 0.0);
        let ratio = f[1] / f[0];
        assert!(f.windows(2).all(|w| (w[1] / w[0] - ratio).abs() < 1e-12));
    }
}

#[test]
fn exact_exists_only_at_zero_lambda() {
    assert!(exact(100.0, 0.0).is_some_and(|e| e.psi > 1.0));
    assert!(exact(100.0, 0.3).is_none());
}

#[test]
fn median_of_constant_work_is_positive() {
    let t = median_seconds(5, 10, || (0..100).map(f64::from).sum::<f64>());
    assert!(t > 0.0 && t < 1e-3);
}
