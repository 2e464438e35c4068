//! Summary statistics of the experiments' samples.

use bucklebot_analytic::fit::power_law;
use bucklebot_microbot::noise::NoiseStream;

/// Mean and (sample) standard deviation of `v` (NaN for an empty slice; sd NaN for one value).
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Median of `v` (NaN when empty).
pub fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let m = s.len();
    if m % 2 == 1 {
        s[m / 2]
    } else {
        0.5 * (s[m / 2 - 1] + s[m / 2])
    }
}

/// A percentile bootstrap interval of the exponent $b$ of a power law $y = a x^b$ fitted (least
/// squares on log–log axes, [`bucklebot_analytic::fit::power_law`]) to the means of samples taken
/// at each $x$.
///
/// `cells` holds one `(x, samples)` per point of the fit (each with at least one sample; the
/// caller decides which samples count, as the fit itself does). Each of `resamples` bootstrap
/// replicas redraws every cell's samples with replacement (the cell keeps its size), takes the
/// means and refits; the interval is the replicas' `(1 − level)/2` and `(1 + level)/2` quantiles.
/// The draws come from the noise stream `(seed, 0, 0)` ([`NoiseStream::uniform`]), so an interval
/// is reproducible. `None` when fewer than two cells hold samples, `level` is not in (0, 1), or
/// no replica could be fitted (a mean that is not positive).
///
/// The interval is what the samples alone say about $b$ (the scatter of the launches at each
/// point); it knows nothing of a bias that more samples would not remove (the time step, the
/// resolution).
///
/// ```
/// use bucklebot_experiments::stats::power_law_exponent_interval;
/// // Samples of y = √x with ±10 % scatter at x = 1, 4, 16, 64.
/// let cells: Vec<(f64, Vec<f64>)> =
///     [1.0f64, 4.0, 16.0, 64.0].iter().map(|&x| (x, vec![0.9 * x.sqrt(), x.sqrt(), 1.1 * x.sqrt()])).collect();
/// let (lo, hi) = power_law_exponent_interval(&cells, 0.95, 1000, 1).unwrap();
/// assert!(lo < 0.5 && 0.5 < hi && hi - lo < 0.2);
/// ```
pub fn power_law_exponent_interval(
    cells: &[(f64, Vec<f64>)],
    level: f64,
    resamples: usize,
    seed: u64,
) -> Option<(f64, f64)> {
    let cells: Vec<&(f64, Vec<f64>)> = cells.iter().filter(|(_, v)| !v.is_empty()).collect();
    if cells.len() < 2 || !(level > 0.0 && level < 1.0) {
        return None;
    }
    let x: Vec<f64> = cells.iter().map(|(x, _)| *x).collect();
    let mut noise = NoiseStream::new(seed, 0, 0);
    let mut means = vec![0.0; cells.len()];
    let mut slopes = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        for (m, (_, v)) in means.iter_mut().zip(&cells) {
            let n = v.len();
            let sum: f64 = (0..n).map(|_| v[((noise.uniform() * n as f64) as usize).min(n - 1)]).sum();
            *m = sum / n as f64;
        }
        if let Ok((_, b)) = power_law(&x, &means) {
            slopes.push(b);
        }
    }
    if slopes.is_empty() {
        return None;
    }
    slopes.sort_by(f64::total_cmp);
    let at = |q: f64| slopes[((q * (slopes.len() - 1) as f64).round() as usize).min(slopes.len() - 1)];
    Some((at(0.5 * (1.0 - level)), at(0.5 * (1.0 + level))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_interval_covers_the_true_exponent_at_about_its_level() {
        // 2000 synthetic experiments of y = 2 x^0.5 with lognormal scatter (σ = 0.4 in ln y), six
        // points over a decade and a half, six samples each (fig3ab's design): the 90 % interval
        // must hold b = 0.5 in about 90 % of them (the percentile bootstrap runs a little short
        // with six samples: 82.6 % here, printed with --nocapture; below 80 % it would be wrong),
        // and collapse without scatter. With 2000 experiments the standard error of the coverage
        // is 0.008, so 0.80 sits three of them below it and the bound tests the interval, not
        // the draw (with 200 experiments it was one standard error, and rand_distr's streams
        // gave 0.78).
        let xs = [20.0f64, 40.0, 80.0, 160.0, 320.0, 640.0];
        let mut noise = NoiseStream::new(99, 0, 0);
        let mut covered = 0;
        let trials: u32 = 2000;
        for t in 0..trials {
            let cells: Vec<(f64, Vec<f64>)> = xs
                .iter()
                .map(|&x| {
                    (x, (0..6).map(|_| 2.0 * x.sqrt() * (0.4 * noise.standard_normal()).exp()).collect())
                })
                .collect();
            let (lo, hi) =
                power_law_exponent_interval(&cells, 0.9, 400, u64::from(t)).unwrap_or((f64::NAN, f64::NAN));
            assert!(lo <= hi, "trial {t}: [{lo}, {hi}]");
            if lo <= 0.5 && 0.5 <= hi {
                covered += 1;
            }
        }
        let coverage = f64::from(covered) / f64::from(trials);
        println!("coverage of the 90 % interval: {coverage} over {trials} experiments");
        assert!((0.8..=0.97).contains(&coverage), "coverage {coverage}");
        let exact: Vec<(f64, Vec<f64>)> = xs.iter().map(|&x| (x, vec![x.powf(0.3); 4])).collect();
        let (lo, hi) = power_law_exponent_interval(&exact, 0.95, 50, 0).unwrap_or((f64::NAN, f64::NAN));
        assert!((lo - 0.3).abs() < 1e-12 && (hi - 0.3).abs() < 1e-12, "[{lo}, {hi}]");
    }

    #[test]
    fn exponent_interval_refuses_what_it_cannot_fit() {
        assert!(power_law_exponent_interval(&[(1.0, vec![1.0])], 0.95, 10, 0).is_none());
        assert!(power_law_exponent_interval(&[(1.0, vec![1.0]), (2.0, vec![])], 0.95, 10, 0).is_none());
        let two = [(1.0, vec![1.0, 2.0]), (2.0, vec![3.0])];
        assert!(power_law_exponent_interval(&two, 1.0, 10, 0).is_none());
        assert!(power_law_exponent_interval(&two, 0.5, 10, 0).is_some());
        assert!(power_law_exponent_interval(&[(1.0, vec![-1.0]), (2.0, vec![-2.0])], 0.5, 10, 0).is_none());
    }

    #[test]
    fn statistics_helpers() {
        let (m, s) = mean_sd(&[1.0, 2.0, 3.0]);
        assert!((m - 2.0).abs() < 1e-15 && (s - 1.0).abs() < 1e-15);
        assert!(mean_sd(&[]).0.is_nan() && mean_sd(&[1.0]).1.is_nan());
        assert!((median(&[3.0, 1.0, 2.0]) - 2.0).abs() < 1e-15);
        assert!((median(&[4.0, 1.0, 2.0, 3.0]) - 2.5).abs() < 1e-15);
        assert!(median(&[]).is_nan());
    }
}
