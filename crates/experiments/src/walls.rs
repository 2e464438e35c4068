//! The paper's Fig. 3a–b as `cargo xtask reproduce fig3ab` runs it: a noisy bucklebot launched
//! at a flat wall (`bucklebot_sim::encounter`). Its settings, the rows of its launches, their
//! summaries per (𝓕, α) and the statistics of the figure (the exponents of τ_r ∝ 𝓕^b, the
//! ordering of τ_r with α, the snap regime): the figure and the `wall_residence` example take
//! them from here.

use crate::paper::PhysicalBeam;
use crate::stats::{mean_sd, median, power_law_exponent_interval};
use bucklebot_analytic::fit::power_law;
use bucklebot_sim::encounter::{WallEncounter, WallOutcome};
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};

/// Seed of the launches' noise streams (launch k of the figure draws from `(SEED, k)`).
pub const SEED: u64 = 0x3ab0;
/// Seed of the bootstrap intervals of the exponents (its own, so that they draw no stream a
/// launch uses).
pub const BOOTSTRAP_SEED: u64 = 0x3ab0_b007;
/// Replicas of each exponent's bootstrap interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// Range of the target 𝓕 of the residence set (6 log-spaced values in full mode).
pub const FORCE_RANGE: (f64, f64) = (20.0, 600.0);
/// Target 𝓕 of the β-versus-α sweep and of the single-microbot launches (the paper's Fig. 3a).
pub const SWEEP_FORCE: f64 = 60.0;
/// Longest time at the wall after the first contact, ℓ/V_f (full mode): a launch still there is
/// stuck (censored).
pub const MAX_CONTACT: f64 = 30.0;
/// The approach angles α of the residence set and their labels (also the tail model's of
/// `fig3b-model`).
pub const ALPHAS: [(f64, &str); 3] = [(PI / 6.0, "π/6"), (PI / 3.0, "π/3"), (4.0 * PI / 9.0, "4π/9")];

/// Which set of the figure a launch belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Set {
    /// τ_r versus 𝓕 at the three α.
    Residence,
    /// β versus α at [`SWEEP_FORCE`].
    Reflection,
    /// A single microbot at [`SWEEP_FORCE`]'s microbot, α = π/3.
    Single,
}

/// One launch, as a row of fig3ab's `launches.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct LaunchRow {
    /// The launch's set.
    pub set: Set,
    /// 𝓕 of its beam.
    pub force: f64,
    /// λ of its beam.
    pub lambda: f64,
    /// ℓ (mm).
    pub length_mm: f64,
    /// ℓ/V_f (s).
    pub travel_time_s: f64,
    /// Approach angle α.
    pub alpha: f64,
    /// α's label (`π/6`, `60°`, …).
    pub alpha_label: String,
    /// Stream number (the launch draws `(SEED, run)`).
    pub run: u64,
    /// How the launch ended.
    pub outcome: WallOutcome,
    /// First contact (ℓ/V_f).
    pub first_contact_l_over_vf: Option<f64>,
    /// τ_r (ℓ/V_f).
    pub residence_l_over_vf: Option<f64>,
    /// τ_r (s).
    pub residence_s: Option<f64>,
    /// β.
    pub beta: Option<f64>,
    /// Following time (ℓ/V_f).
    pub following_l_over_vf: f64,
    /// Distance followed along the wall (ℓ).
    pub follow_distance: f64,
    /// Smallest ψ of the launch.
    pub min_bending_angle: f64,
    /// ψ at its end.
    pub final_bending_angle: f64,
    /// Its duration (ℓ/V_f).
    pub duration_l_over_vf: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Steps split by the Brownian bridge.
    pub bridged_steps: usize,
    /// Steps the contact checks refused.
    pub contact_rejections: usize,
    /// The error of a failed launch.
    pub failure: Option<String>,
}

impl LaunchRow {
    /// The row of launch `e` (set `set`, approach `alpha` labelled `alpha_label`, stream number
    /// `run`) made on `beam`.
    pub fn new(
        set: Set,
        alpha: f64,
        alpha_label: &str,
        run: u64,
        beam: &PhysicalBeam,
        e: &WallEncounter,
    ) -> Self {
        LaunchRow {
            set,
            force: beam.groups.force,
            lambda: beam.groups.lambda,
            length_mm: beam.length_m * 1e3,
            travel_time_s: beam.travel_time_s,
            alpha,
            alpha_label: alpha_label.to_string(),
            run,
            outcome: e.outcome,
            first_contact_l_over_vf: e.first_contact,
            residence_l_over_vf: e.residence_time,
            residence_s: e.residence_time.map(|r| r * beam.travel_time_s),
            beta: e.beta,
            following_l_over_vf: e.following_time,
            follow_distance: e.follow_distance,
            min_bending_angle: e.min_bending_angle,
            final_bending_angle: e.final_bending_angle,
            duration_l_over_vf: e.duration,
            steps: e.steps,
            bridged_steps: e.bridged_steps,
            contact_rejections: e.contact_rejections,
            failure: e.failure.clone(),
        }
    }
}

/// The launches of one (set, 𝓕, α) cell, as a row of fig3ab's `residence.csv` (and
/// `reflection.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The cell's set.
    pub set: Set,
    /// 𝓕.
    pub force: f64,
    /// λ.
    pub lambda: f64,
    /// ℓ (mm).
    pub length_mm: f64,
    /// α.
    pub alpha: f64,
    /// α's label.
    pub alpha_label: String,
    /// Launches.
    pub launches: usize,
    /// Launches that left.
    pub left: usize,
    /// Launches still at the wall at the end (censored).
    pub stuck: usize,
    /// Launches that folded.
    pub folded: usize,
    /// Launches that failed.
    pub failed: usize,
    /// Launches that missed the wall.
    pub missed: usize,
    /// Mean τ_r (s) of the launches that left.
    pub residence_mean_s: f64,
    /// Its standard deviation.
    pub residence_sd_s: f64,
    /// Median τ_r (s) of the launches that left.
    pub residence_median_s: f64,
    /// Mean τ_r (ℓ/V_f) of the launches that left.
    pub residence_mean_l_over_vf: f64,
    /// Its standard deviation.
    pub residence_sd_l_over_vf: f64,
    /// Mean over left and stuck launches, the stuck ones at their censored time (a lower bound).
    pub residence_censored_mean_s: f64,
    /// Mean β of the launches that left.
    pub beta_mean: f64,
    /// Its standard deviation.
    pub beta_sd: f64,
    /// Σ following time / Σ residence time over the launches that left.
    pub following_fraction: f64,
}

/// The summary of the launches `rows` of one cell of `set` (`None` without launches; the cell's
/// 𝓕, λ, ℓ and α are its first launch's).
pub fn summarize(set: Set, rows: &[&LaunchRow]) -> Option<Summary> {
    let first = rows.first()?;
    let count = |o: WallOutcome| rows.iter().filter(|r| r.outcome == o).count();
    let left: Vec<&&LaunchRow> = rows.iter().filter(|r| r.outcome == WallOutcome::Left).collect();
    let tau_s: Vec<f64> = left.iter().filter_map(|r| r.residence_s).collect();
    let tau_u: Vec<f64> = left.iter().filter_map(|r| r.residence_l_over_vf).collect();
    let censored: Vec<f64> = rows
        .iter()
        .filter(|r| matches!(r.outcome, WallOutcome::Left | WallOutcome::Stuck))
        .filter_map(|r| r.residence_s)
        .collect();
    let betas: Vec<f64> = left.iter().filter_map(|r| r.beta).collect();
    let (tm, tsd) = mean_sd(&tau_s);
    let (um, usd) = mean_sd(&tau_u);
    let (bm, bsd) = mean_sd(&betas);
    let follow: f64 = left.iter().map(|r| r.following_l_over_vf).sum();
    let resid: f64 = tau_u.iter().sum();
    Some(Summary {
        set,
        force: first.force,
        lambda: first.lambda,
        length_mm: first.length_mm,
        alpha: first.alpha,
        alpha_label: first.alpha_label.clone(),
        launches: rows.len(),
        left: left.len(),
        stuck: count(WallOutcome::Stuck),
        folded: count(WallOutcome::Folded),
        failed: count(WallOutcome::Failed),
        missed: count(WallOutcome::Missed),
        residence_mean_s: tm,
        residence_sd_s: tsd,
        residence_median_s: median(&tau_s),
        residence_mean_l_over_vf: um,
        residence_sd_l_over_vf: usd,
        residence_censored_mean_s: mean_sd(&censored).0,
        beta_mean: bm,
        beta_sd: bsd,
        following_fraction: if resid > 0.0 { follow / resid } else { f64::NAN },
    })
}

/// The β of every residence launch at `force` that left.
pub fn residence_betas(rows: &[LaunchRow], force: f64) -> Vec<f64> {
    rows.iter()
        .filter(|r| {
            r.set == Set::Residence && r.outcome == WallOutcome::Left && r.force.to_bits() == force.to_bits()
        })
        .filter_map(|r| r.beta)
        .collect()
}

/// Whether β lies within π/2 ± π/6 (a departure about perpendicular to the wall).
pub fn near_normal(beta: f64) -> bool {
    (beta - FRAC_PI_2).abs() <= PI / 6.0
}

/// The snap regime: the residence forces where at least 75 % of the departures (all α) lie
/// within π/2 ± π/6.
pub fn snap_forces(residence_forces: &[f64], rows: &[LaunchRow]) -> Vec<f64> {
    residence_forces
        .iter()
        .copied()
        .filter(|&f| {
            let betas = residence_betas(rows, f);
            let near = betas.iter().filter(|b| near_normal(**b)).count();
            !betas.is_empty() && near as f64 >= 0.75 * betas.len() as f64
        })
        .collect()
}

/// The fit τ_r ∝ 𝓕^b at one α ([`fit_exponents`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Exponent {
    /// α's label.
    pub alpha: String,
    /// Points (forces) in the fit.
    pub points: usize,
    /// b with τ_r in seconds (NaN without a fit).
    pub seconds: f64,
    /// b with τ_r in ℓ/V_f.
    pub l_over_vf: f64,
    /// The 95 % bootstrap interval of `seconds` (`None` if it cannot be had).
    pub seconds_interval_95: Option<(f64, f64)>,
    /// The same of `l_over_vf`.
    pub l_over_vf_interval_95: Option<(f64, f64)>,
    /// Points of the snap regime's fit.
    pub snap_points: usize,
    /// b in seconds over the snap regime's forces.
    pub snap_seconds: f64,
    /// b in ℓ/V_f over the snap regime's forces.
    pub snap_l_over_vf: f64,
}

/// Per α of [`ALPHAS`]: the fits τ_r ∝ 𝓕^b of the cells' means (cells with at least 2
/// launches that left), in seconds and in ℓ/V_f, over every force and over `snap` (the snap
/// regime's forces); the fits over every force get a 95 % bootstrap interval, the residence
/// times of the launches that left redrawn within each cell ([`power_law_exponent_interval`],
/// seeded by [`BOOTSTRAP_SEED`]).
pub fn fit_exponents(rows: &[LaunchRow], residence: &[Summary], snap: &[f64]) -> Vec<Exponent> {
    let fit = |label: &str, unit: fn(&Summary) -> f64, only_snap: bool| -> (usize, f64) {
        let (x, y): (Vec<f64>, Vec<f64>) = residence
            .iter()
            .filter(|s| s.alpha_label == label && s.left >= 2 && unit(s).is_finite())
            .filter(|s| !only_snap || snap.iter().any(|f| f.to_bits() == s.force.to_bits()))
            .map(|s| (s.force, unit(s)))
            .unzip();
        (x.len(), power_law(&x, &y).map_or(f64::NAN, |(_, b)| b))
    };
    let interval = |label: &str, mean: fn(&Summary) -> f64, unit: fn(&LaunchRow) -> Option<f64>| {
        let cells: Vec<(f64, Vec<f64>)> = residence
            .iter()
            .filter(|s| s.alpha_label == label && s.left >= 2 && mean(s).is_finite())
            .map(|s| {
                let at = |r: &&LaunchRow| {
                    r.set == Set::Residence
                        && r.outcome == WallOutcome::Left
                        && r.alpha_label == label
                        && r.force.to_bits() == s.force.to_bits()
                };
                (s.force, rows.iter().filter(at).filter_map(unit).collect())
            })
            .collect();
        power_law_exponent_interval(&cells, 0.95, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)
    };
    ALPHAS
        .iter()
        .map(|&(_, l)| {
            let (points, seconds) = fit(l, |s| s.residence_mean_s, false);
            let (_, l_over_vf) = fit(l, |s| s.residence_mean_l_over_vf, false);
            let (snap_points, snap_seconds) = fit(l, |s| s.residence_mean_s, true);
            let (_, snap_l_over_vf) = fit(l, |s| s.residence_mean_l_over_vf, true);
            Exponent {
                alpha: l.to_string(),
                points,
                seconds,
                l_over_vf,
                seconds_interval_95: interval(l, |s| s.residence_mean_s, |r| r.residence_s),
                l_over_vf_interval_95: interval(l, |s| s.residence_mean_l_over_vf, |r| r.residence_l_over_vf),
                snap_points,
                snap_seconds,
                snap_l_over_vf,
            }
        })
        .collect()
}

/// The residence forces where τ(π/6) > τ(π/3) > τ(4π/9) (censored means), of the forces where
/// all three are known: (ordered, compared).
pub fn ordering(residence_forces: &[f64], residence: &[Summary]) -> (usize, usize) {
    let (mut ordered, mut compared) = (0usize, 0usize);
    for &f in residence_forces {
        let t: Vec<f64> = ALPHAS
            .iter()
            .map(|&(_, l)| {
                residence
                    .iter()
                    .find(|s| s.force.to_bits() == f.to_bits() && s.alpha_label == l)
                    .map_or(f64::NAN, |s| s.residence_censored_mean_s)
            })
            .collect();
        if t.iter().all(|v| v.is_finite()) {
            compared += 1;
            if t[0] > t[1] && t[1] > t[2] {
                ordered += 1;
            }
        }
    }
    (ordered, compared)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A launch of the residence set at `force` and α `label` that left after `tau` seconds
    /// (ℓ/V_f = 1 s) with departure angle `beta`.
    fn left(force: f64, label: &str, tau: f64, beta: f64) -> LaunchRow {
        LaunchRow {
            set: Set::Residence,
            force,
            lambda: 0.3,
            length_mm: 100.0,
            travel_time_s: 1.0,
            alpha: 0.0,
            alpha_label: label.into(),
            run: 0,
            outcome: WallOutcome::Left,
            first_contact_l_over_vf: Some(0.1),
            residence_l_over_vf: Some(tau),
            residence_s: Some(tau),
            beta: Some(beta),
            following_l_over_vf: tau,
            follow_distance: 0.0,
            min_bending_angle: 0.5,
            final_bending_angle: 0.5,
            duration_l_over_vf: tau,
            steps: 1,
            bridged_steps: 0,
            contact_rejections: 0,
            failure: None,
        }
    }

    /// Residence times exactly c_α 𝓕^{b_α} (three launches per cell, spread ±10 % around it in
    /// a ratio that keeps the cell's mean on the power law): the fits give b_α to round-off, the
    /// intervals contain it, and with c_α falling with α every force is ordered; departures at
    /// π/2 put every force in the snap regime, at 0 none.
    #[test]
    fn power_laws_are_fitted_exactly_and_ordered() {
        let forces = [20.0, 80.0, 320.0];
        let laws = [(100.0, 0.3), (10.0, 0.5), (1.0, 0.7)];
        let mut rows = Vec::new();
        for &f in &forces {
            for (&(_, label), &(c, b)) in ALPHAS.iter().zip(&laws) {
                let tau = c * f64::powf(f, b);
                for spread in [0.9, 1.0, 1.1] {
                    rows.push(left(f, label, spread * tau, FRAC_PI_2));
                }
            }
        }
        let residence: Vec<Summary> = forces
            .iter()
            .flat_map(|&f| ALPHAS.iter().map(move |&(_, l)| (f, l)))
            .filter_map(|(f, l)| {
                let cell: Vec<&LaunchRow> =
                    rows.iter().filter(|r| r.force.to_bits() == f.to_bits() && r.alpha_label == l).collect();
                summarize(Set::Residence, &cell)
            })
            .collect();
        assert_eq!(residence.len(), 9);
        assert!(residence.iter().all(|s| s.left == 3 && (s.following_fraction - 1.0).abs() < 1e-15));
        assert_eq!(snap_forces(&forces, &rows), forces.to_vec());
        let exponents = fit_exponents(&rows, &residence, &[]);
        for (e, &(_, b)) in exponents.iter().zip(&laws) {
            assert_eq!(e.points, 3);
            assert!((e.seconds - b).abs() < 1e-12 && (e.l_over_vf - b).abs() < 1e-12, "{e:?}");
            let (lo, hi) = e.seconds_interval_95.expect("an interval");
            assert!(lo <= b && b <= hi, "{e:?}");
            assert_eq!(e.snap_points, 0, "no snap forces given");
        }
        assert_eq!(ordering(&forces, &residence), (3, 3));
        let sideways: Vec<LaunchRow> =
            rows.iter().map(|r| LaunchRow { beta: Some(0.0), ..r.clone() }).collect();
        assert!(snap_forces(&forces, &sideways).is_empty());
    }
}
