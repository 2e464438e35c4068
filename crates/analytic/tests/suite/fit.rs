//! Power-law fits.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use approx::assert_relative_eq;
use bucklebot_analytic::fit::power_law;
use bucklebot_analytic::AnalyticError;

#[test]
fn exact_power_laws_are_recovered() {
    for (a, b) in [(1.0, 2.0), (3.5, 0.5), (0.02, -1.4), (7.0, 0.0)] {
        let x: Vec<f64> = (1..=20).map(|i| 0.3 * f64::from(i).powf(1.3)).collect();
        let y: Vec<f64> = x.iter().map(|x| a * x.powf(b)).collect();
        let (fa, fb) = power_law(&x, &y).unwrap();
        assert_relative_eq!(fa, a, max_relative = 1e-12);
        assert!((fb - b).abs() < 1e-12, "{fb} vs {b}");
    }
}

#[test]
fn noisy_data_gives_least_squares_slope() {
    // ln y = ln 2 + 1.5 ln x ± 0.1 alternating: symmetric noise leaves the slope close.
    let x: Vec<f64> = (1..=40).map(f64::from).collect();
    let y: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(i, x)| 2.0 * x.powf(1.5) * if i % 2 == 0 { 1.1 } else { 1.0 / 1.1 })
        .collect();
    let (a, b) = power_law(&x, &y).unwrap();
    assert!((b - 1.5).abs() < 0.01 && (a - 2.0).abs() < 0.1, "{a} {b}");
}

#[test]
fn bad_input_is_rejected() {
    let bad = |r: Result<(f64, f64), AnalyticError>| matches!(r, Err(AnalyticError::InvalidParameter { .. }));
    assert!(bad(power_law(&[1.0, 2.0], &[1.0])));
    assert!(bad(power_law(&[1.0], &[1.0])));
    assert!(bad(power_law(&[], &[])));
    assert!(bad(power_law(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0])));
    assert!(bad(power_law(&[1.0, 0.0], &[1.0, 2.0])));
    assert!(bad(power_law(&[1.0, 2.0], &[1.0, -2.0])));
    assert!(bad(power_law(&[1.0, f64::NAN], &[1.0, 2.0])));
    assert!(bad(power_law(&[1.0, 2.0], &[1.0, f64::INFINITY])));
}
