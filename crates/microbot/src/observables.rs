//! Observables of trajectories: mean squared displacement, its local and long-time exponents, and
//! circle fits.
//!
//! Like [`crate::abp`], these are unit-agnostic: lags are counted in samples, times and lengths
//! are in whatever units the trajectories use.

use crate::error::{MicrobotError, Result};
use crate::state::Pose;
use nalgebra::{Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// The mean squared displacement at one lag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MsdPoint {
    /// Lag in samples ($t = $ lag × sampling interval).
    pub lag: usize,
    /// $\langle|\mathbf x(t_0 + t) - \mathbf x(t_0)|^2\rangle$ averaged over all starting points
    /// of all trajectories (length²); `NaN` if no trajectory is longer than the lag.
    pub msd: f64,
    /// Standard error of `msd` estimated from the scatter of the per-trajectory time averages
    /// (trajectories are independent; starting points within one are not); `NaN` with fewer than
    /// two contributing trajectories.
    pub stderr: f64,
    /// Number of displacement pairs averaged (over all trajectories).
    pub samples: usize,
}

/// The time-and-ensemble averaged mean squared displacement at each of `lags`.
///
/// Each trajectory is a list of positions at equal sampling intervals (trajectories may differ in
/// length). For lag $k$, trajectory $j$ with $n_j > k$ points contributes the time average $m_j$
/// of $|\mathbf x_{i+k} - \mathbf x_i|^2$ over its $c_j = n_j - k$ starting points $i$. The result
/// is the pooled mean $\bar m = \sum_j c_j m_j / \sum_j c_j$ (the plain ensemble mean when all
/// trajectories have the same length) with the standard error
/// $\sqrt{\tfrac{n}{n-1}\sum_j w_j^2 (m_j - \bar m)^2}$, $w_j = c_j/\sum c$, over the $n$
/// contributing trajectories ($= s/\sqrt n$ for equal lengths). The points come in the order of
/// `lags`. Cost: $O(\sum_j n_j)$ per lag.
pub fn msd(trajectories: &[Vec<Vector2<f64>>], lags: &[usize]) -> Vec<MsdPoint> {
    let mut per_traj: Vec<(f64, usize)> = Vec::with_capacity(trajectories.len());
    lags.iter()
        .map(|&lag| {
            per_traj.clear();
            for traj in trajectories {
                if traj.len() > lag {
                    let count = traj.len() - lag;
                    let sum: f64 = traj.iter().zip(&traj[lag..]).map(|(a, b)| (b - a).norm_squared()).sum();
                    per_traj.push((sum / count as f64, count));
                }
            }
            let samples: usize = per_traj.iter().map(|&(_, c)| c).sum();
            if samples == 0 {
                return MsdPoint { lag, msd: f64::NAN, stderr: f64::NAN, samples };
            }
            let total = samples as f64;
            let mean = per_traj.iter().map(|&(m, c)| m * c as f64).sum::<f64>() / total;
            let n = per_traj.len();
            let stderr = if n < 2 {
                f64::NAN
            } else {
                let s: f64 = per_traj
                    .iter()
                    .map(|&(m, c)| {
                        let w = c as f64 / total;
                        w * w * (m - mean) * (m - mean)
                    })
                    .sum();
                (s * n as f64 / (n as f64 - 1.0)).sqrt()
            };
            MsdPoint { lag, msd: mean, stderr, samples }
        })
        .collect()
}

/// The positions of a sampled trajectory such as [`crate::abp::simulate_free`] returns.
pub fn positions(samples: &[(f64, Pose)]) -> Vec<Vector2<f64>> {
    samples.iter().map(|(_, p)| p.position).collect()
}

/// `count` log-spaced lags from 1 to `max_lag`, as unique increasing integers.
///
/// Returns exactly $\min(\text{count}, \text{max\\_lag})$ lags, the first 1 and the last
/// `max_lag` (when `count ≥ 2`); where rounding $\text{max\\_lag}^{i/(\text{count}-1)}$ would
/// repeat a lag, the next integer is taken instead. `count == 1` gives `[max_lag]`; `count == 0`
/// or `max_lag == 0` gives an empty list.
pub fn log_lags(max_lag: usize, count: usize) -> Vec<usize> {
    if max_lag == 0 || count == 0 {
        return Vec::new();
    }
    let n = count.min(max_lag);
    if n == 1 {
        return vec![max_lag];
    }
    let ln_max = (max_lag as f64).ln();
    let mut out: Vec<usize> = Vec::with_capacity(n);
    for i in 0..n {
        let target = (ln_max * i as f64 / (n - 1) as f64).exp().round();
        // `target` is in [1, max_lag] up to rounding; clamp before converting.
        let target = target.clamp(1.0, max_lag as f64) as usize;
        let lo = out.last().map_or(1, |&p| p + 1);
        let hi = max_lag - (n - 1 - i); // leave room for the remaining lags
        out.push(target.clamp(lo, hi));
    }
    out
}

/// The local exponent $\alpha(t) = d\ln\mathrm{MSD}/d\ln t$ at each point.
///
/// Interior points use the second-order centred difference on the (generally non-uniform) grid
/// $u = \ln t$; the two end points use one-sided differences. Points where $t \le 0$ or
/// $\mathrm{MSD} \le 0$ (e.g. lag 0) give `NaN` there and at their neighbours; fewer than two
/// points give `NaN`s.
///
/// Errors: `t` and `msd` of different lengths.
pub fn local_exponent(t: &[f64], msd: &[f64]) -> Result<Vec<f64>> {
    same_length(t, msd)?;
    let n = t.len();
    let u: Vec<f64> = t.iter().map(|&x| if x > 0.0 { x.ln() } else { f64::NAN }).collect();
    let f: Vec<f64> = msd.iter().map(|&x| if x > 0.0 { x.ln() } else { f64::NAN }).collect();
    if n < 2 {
        return Ok(vec![f64::NAN; n]);
    }
    let clean = |x: f64| if x.is_finite() { x } else { f64::NAN };
    let mut out = Vec::with_capacity(n);
    out.push(clean((f[1] - f[0]) / (u[1] - u[0])));
    for i in 1..n - 1 {
        let h1 = u[i] - u[i - 1];
        let h2 = u[i + 1] - u[i];
        let d =
            (h1 * h1 * f[i + 1] - h2 * h2 * f[i - 1] + (h2 * h2 - h1 * h1) * f[i]) / (h1 * h2 * (h1 + h2));
        out.push(clean(d));
    }
    out.push(clean((f[n - 1] - f[n - 2]) / (u[n - 1] - u[n - 2])));
    Ok(out)
}

/// The long-time exponent: the least-squares slope of $\ln\mathrm{MSD}$ against $\ln t$ over the
/// points with $t \ge$ `t_min` (points with non-positive or non-finite $t$ or MSD are skipped).
///
/// Errors: `t` and `msd` of different lengths; fewer than two usable points at distinct times.
pub fn long_time_exponent(t: &[f64], msd: &[f64], t_min: f64) -> Result<f64> {
    same_length(t, msd)?;
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(msd)
        .filter(|&(&x, &y)| x >= t_min && x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(&x, &y)| (x.ln(), y.ln()))
        .collect();
    let distinct = pts.iter().any(|p| (p.0 - pts[0].0).abs() > 0.0);
    if pts.len() < 2 || !distinct {
        return Err(MicrobotError::TooFewPoints {
            what: "long_time_exponent (points at distinct times)",
            needed: 2,
            found: pts.len().min(1),
        });
    }
    let n = pts.len() as f64;
    let ux = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let uy = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - ux) * (p.0 - ux)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - ux) * (p.1 - uy)).sum();
    Ok(sxy / sxx)
}

/// A circle in the plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Circle {
    /// Centre.
    pub center: Vector2<f64>,
    /// Radius (≥ 0).
    pub radius: f64,
}

/// The algebraic least-squares circle through `points` (Kåsa fit: minimises
/// $\sum_i (|\mathbf x_i - \mathbf c|^2 - r^2)^2$, solved as a linear problem about the centroid).
/// Unbiased for points spread around a whole circle; for short arcs it underestimates the radius.
///
/// Errors: fewer than three points; collinear or non-finite points.
pub fn fit_circle(points: &[Vector2<f64>]) -> Result<Circle> {
    if points.len() < 3 {
        return Err(MicrobotError::TooFewPoints { what: "fit_circle", needed: 3, found: points.len() });
    }
    let n = points.len() as f64;
    let centroid = points.iter().fold(Vector2::zeros(), |acc, p| acc + p) / n;
    // |p|² + D x + E y + F = 0 about the centroid, normal equations A^T A w = A^T b.
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for p in points {
        let q = p - centroid;
        let row = Vector3::new(q.x, q.y, 1.0);
        ata += row * row.transpose();
        atb -= row * q.norm_squared();
    }
    let degenerate = MicrobotError::InvalidParameter {
        name: "points",
        value: n,
        reason: "points are collinear or not finite: no circle fits",
    };
    let w = ata.lu().solve(&atb).ok_or(degenerate)?;
    let c = Vector2::new(-0.5 * w.x, -0.5 * w.y);
    let r2 = c.norm_squared() - w.z;
    if !(r2.is_finite() && r2 >= 0.0 && c.x.is_finite() && c.y.is_finite()) {
        return Err(degenerate);
    }
    Ok(Circle { center: centroid + c, radius: r2.sqrt() })
}

/// `Ok` if the two slices pair up.
fn same_length(t: &[f64], msd: &[f64]) -> Result<()> {
    if t.len() == msd.len() {
        Ok(())
    } else {
        Err(MicrobotError::LengthMismatch {
            left_name: "t",
            left: t.len(),
            right_name: "msd",
            right: msd.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn msd_of_a_straight_line_is_exact() {
        let traj: Vec<Vector2<f64>> = (0..20).map(|i| Vector2::new(f64::from(i), 0.0)).collect();
        let pts = msd(&[traj.clone(), traj], &[0, 1, 5, 19, 20]);
        assert_relative_eq!(pts[0].msd, 0.0);
        assert_relative_eq!(pts[1].msd, 1.0);
        assert_relative_eq!(pts[2].msd, 25.0);
        assert_relative_eq!(pts[2].stderr, 0.0);
        assert_eq!(pts[2].samples, 30);
        assert_eq!(pts[3].samples, 2);
        assert!(pts[4].msd.is_nan() && pts[4].samples == 0);
    }

    #[test]
    fn msd_stderr_matches_sample_formula_for_equal_lengths() {
        let a = vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)];
        let b = vec![Vector2::new(0.0, 0.0), Vector2::new(0.0, 2.0)];
        let c = vec![Vector2::new(0.0, 0.0), Vector2::new(3.0, 0.0)];
        let p = msd(&[a.clone(), b, c], &[1])[0];
        // m = 1, 4, 9: mean 14/3, s² = ((11/3)² + (2/3)² + (13/3)²)/2, se = s/√3.
        let s2 = ((11.0f64 / 3.0).powi(2) + (2.0f64 / 3.0).powi(2) + (13.0f64 / 3.0).powi(2)) / 2.0;
        assert_relative_eq!(p.msd, 14.0 / 3.0, max_relative = 1e-15);
        assert_relative_eq!(p.stderr, (s2 / 3.0).sqrt(), max_relative = 1e-14);
        assert!(msd(&[a], &[1])[0].stderr.is_nan());
    }

    #[test]
    fn log_lags_are_unique_and_span() {
        for &(max, count) in &[(1000usize, 30usize), (10, 10), (10, 30), (2000, 5), (1, 4), (7, 2)] {
            let l = log_lags(max, count);
            assert_eq!(l.len(), count.min(max));
            assert_eq!(l[0], 1);
            assert_eq!(l.last().copied(), Some(max));
            assert!(l.windows(2).all(|w| w[0] < w[1]), "{l:?}");
        }
        assert!(log_lags(0, 5).is_empty() && log_lags(5, 0).is_empty());
        assert_eq!(log_lags(9, 1), vec![9]);
    }

    #[test]
    fn exponents_of_power_laws() {
        let t: Vec<f64> = log_lags(1000, 25).iter().map(|&k| k as f64 * 0.01).collect();
        let m: Vec<f64> = t.iter().map(|&x| 3.0 * x.powf(1.4)).collect();
        for a in local_exponent(&t, &m).unwrap() {
            assert_relative_eq!(a, 1.4, max_relative = 1e-12);
        }
        assert_relative_eq!(long_time_exponent(&t, &m, 1.0).unwrap(), 1.4, max_relative = 1e-12);
        // ln MSD quadratic in ln t: the interior formula is exact on a non-uniform grid.
        let t = [1.0, 2.0, 5.0, 6.0];
        let m: Vec<f64> = t.iter().map(|&x: &f64| (2.0 * x.ln() + 0.3 * x.ln().powi(2)).exp()).collect();
        let a = local_exponent(&t, &m).unwrap();
        for i in 1..3 {
            assert_relative_eq!(a[i], 2.0 + 0.6 * t[i].ln(), max_relative = 1e-12);
        }
        assert!(local_exponent(&t, &m[..3]).is_err());
        assert!(long_time_exponent(&t, &m, 10.0).is_err());
        assert!(long_time_exponent(&[1.0, 1.0], &[1.0, 2.0], 0.0).is_err());
        let e = local_exponent(&[0.0, 1.0, 2.0], &[0.0, 1.0, 4.0]).unwrap();
        assert!(e[0].is_nan() && e[1].is_nan() && (e[2] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn circle_fit() {
        let c = Vector2::new(2.0, -1.0);
        let pts: Vec<Vector2<f64>> = (0..40)
            .map(|i| {
                let a = 0.1 * f64::from(i);
                c + 3.0 * Vector2::new(a.cos(), a.sin())
            })
            .collect();
        let fit = fit_circle(&pts).unwrap();
        assert_relative_eq!(fit.radius, 3.0, max_relative = 1e-12);
        assert!((fit.center - c).norm() < 1e-12);
        let line: Vec<Vector2<f64>> = (0..5).map(|i| Vector2::new(f64::from(i), 0.0)).collect();
        assert!(fit_circle(&line).is_err());
        assert!(fit_circle(&pts[..2]).is_err());
    }
}
