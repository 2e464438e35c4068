//! Clusters of movable discs and the coagulation fit of their number (Fig. 4c–d, MODEL.md §8).
//!
//! **Clusters.** Two discs are *connected* when the gap between their surfaces is smaller than
//! a threshold `gap`: |c_i − c_j| − r_i − r_j < gap (strictly; with `gap = 0` only overlapping
//! discs connect). A cluster is a connected component of this relation (so a chain of discs,
//! each near the next, is one cluster however long), found by union–find over the candidate
//! pairs of a uniform grid ([`bucklebot_contact::broadphase::UniformGrid`], boxes grown by
//! `gap/2`): linear in the number of discs for a dilute field. N, the paper's "number of
//! elements representing single or connected obstacles", is the number of components: single
//! discs plus clusters ([`Clusters::count`]).
//!
//! **Coagulation fit.** The paper fits N(t) = N₀/(1 + t/τ_c), the solution of a
//! Smoluchowski-like equation with a constant kernel. [`fit_coagulation`] finds (N₀, τ_c) by
//! least squares on N (not on 1/N): for fixed τ the best N₀ is linear,
//! N₀(τ) = Σ N_k g_k / Σ g_k² with g_k = 1/(1 + t_k/τ), and the residual of this profile is
//! minimized over ln τ (a scan, then golden-section search). That form decays to 0; the data
//! saturate. [`fit_saturating`] fits N(t) = N∞ + (N₀ − N∞)/(1 + t/τ), whose N∞ is the model's
//! own late-time value, the same way (for fixed τ the model is linear in N∞ and N₀ − N∞).

use crate::error::SimError;
use crate::stepper::Stepper;
use crate::system::State;
use bucklebot_contact::broadphase::UniformGrid;
use bucklebot_contact::geometry::{capsule_disc, disc_disc, disc_segment, point_segment, Disc, Segment};
use serde::{Deserialize, Serialize};

/// Disjoint sets over `0..n` with union by size and path halving.
#[derive(Debug, Clone)]
pub struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        Self { parent: (0..n).collect(), size: vec![1; n] }
    }

    /// The representative of `i`'s set.
    pub fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Merges the sets of `a` and `b`; whether they were distinct.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        if self.size[ra] < self.size[rb] {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb] = ra;
        self.size[ra] += self.size[rb];
        true
    }
}

/// The clusters of a set of discs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Clusters {
    /// Cluster of each disc, `0..count()`, numbered in the order of their first disc.
    pub labels: Vec<usize>,
    /// Number of discs in each cluster (a single disc is a cluster of size 1).
    pub sizes: Vec<usize>,
}

impl Clusters {
    /// N: single discs plus clusters of two or more (the number of connected components).
    pub fn count(&self) -> usize {
        self.sizes.len()
    }

    /// Discs that are alone.
    pub fn singles(&self) -> usize {
        self.sizes.iter().filter(|&&s| s == 1).count()
    }

    /// Discs that belong to a cluster of two or more.
    pub fn clustered(&self) -> usize {
        self.sizes.iter().filter(|&&s| s > 1).sum()
    }

    /// Size of the largest cluster (0 without discs).
    pub fn largest(&self) -> usize {
        self.sizes.iter().copied().max().unwrap_or(0)
    }
}

/// The clusters of `discs` with connection threshold `gap` (surface to surface, same length
/// unit as the discs, finite and ≥ 0); see the module docs.
pub fn clusters(discs: &[Disc], gap: f64) -> Result<Clusters, SimError> {
    if !(gap.is_finite() && gap >= 0.0) {
        return Err(SimError::InvalidParameter {
            name: "gap",
            value: gap,
            reason: "must be finite and >= 0",
        });
    }
    for d in discs {
        if !(d.center.x.is_finite() && d.center.y.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "disc center",
                value: f64::NAN,
                reason: "must be finite",
            });
        }
        if !(d.radius.is_finite() && d.radius > 0.0) {
            return Err(SimError::InvalidParameter {
                name: "disc radius",
                value: d.radius,
                reason: "must be finite and > 0",
            });
        }
    }
    let n = discs.len();
    let mut sets = UnionFind::new(n);
    if n > 1 {
        let half = 0.5 * gap;
        let boxes: Vec<_> = discs.iter().map(|d| d.aabb().inflate(half)).collect();
        let cell = discs.iter().map(|d| 2.0 * d.radius).fold(0.0, f64::max) + gap;
        let grid = UniformGrid::new(cell, &boxes)
            .map_err(|source| SimError::Contact { what: "the discs' grid", source })?;
        for (i, j) in grid.pairs() {
            let (a, b) = (&discs[i], &discs[j]);
            if (a.center - b.center).norm() - a.radius - b.radius < gap {
                sets.union(i, j);
            }
        }
    }
    let mut label_of_root = vec![usize::MAX; n];
    let mut labels = Vec::with_capacity(n);
    let mut sizes = Vec::new();
    for i in 0..n {
        let root = sets.find(i);
        if label_of_root[root] == usize::MAX {
            label_of_root[root] = sizes.len();
            sizes.push(0);
        }
        let label = label_of_root[root];
        sizes[label] += 1;
        labels.push(label);
    }
    Ok(Clusters { labels, sizes })
}

/// The deepest overlaps of the movable discs in a state, by kind of pair (ℓ; 0 where nothing
/// overlaps): how far the penalty contact lets shapes interpenetrate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DiscOverlaps {
    /// Two discs.
    pub disc_disc: f64,
    /// A disc and a wall.
    pub disc_wall: f64,
    /// A disc and a microbot's capsule.
    pub disc_microbot: f64,
    /// A disc and a point of the beam's contact chain, as the contact model sees the beam: each
    /// chain point is a disc of the beam's contact radius (`Environment::beam_radius`).
    pub disc_beam: f64,
    /// A disc and the polyline through the chain points (swollen by the contact radius): between
    /// two points a disc can sag into the chain by up to r − √(r² − h²/4) for a spacing h ≤ r.
    pub disc_beam_chord: f64,
}

impl DiscOverlaps {
    /// The deepest overlap the contact model sees (every field but `disc_beam_chord`).
    pub fn max(&self) -> f64 {
        self.disc_disc.max(self.disc_wall).max(self.disc_microbot).max(self.disc_beam)
    }
}

/// The deepest overlaps of the discs of `stepper`'s environment at `state` (all pairs, brute
/// force: for observables and tests, not for the step). Without an environment, all zero.
pub fn disc_overlaps(stepper: &Stepper, state: &State) -> DiscOverlaps {
    let mut out = DiscOverlaps::default();
    let Some(env) = stepper.environment() else { return out };
    let discs = env.discs(state);
    let system = stepper.system();
    let capsules: Vec<_> =
        system.bodies.iter().zip(&state.poses).map(|(body, pose)| env.capsule(body, pose)).collect();
    let chains = stepper.chain_points(state);
    let rb = env.beam_radius;
    for (i, d) in discs.iter().enumerate() {
        for other in &discs[i + 1..] {
            out.disc_disc = out.disc_disc.max(disc_disc(d, other).depth);
        }
        for wall in &env.world().walls {
            out.disc_wall = out.disc_wall.max(disc_segment(d, wall).depth);
        }
        for cap in &capsules {
            out.disc_microbot = out.disc_microbot.max(capsule_disc(cap, d).depth);
        }
        for points in &chains {
            for p in points {
                out.disc_beam = out.disc_beam.max(d.radius + rb - (d.center - p).norm());
            }
            for e in points.windows(2) {
                let p = point_segment(d.center, &Segment::new(e[0], e[1])).point;
                out.disc_beam_chord = out.disc_beam_chord.max(d.radius + rb - (d.center - p).norm());
            }
        }
    }
    out
}

/// A least-squares fit of N(t) = N₀/(1 + t/τ_c).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoagulationFit {
    /// N₀ (fitted, not the first data point).
    pub n0: f64,
    /// τ_c, in the unit of the times given; `f64::INFINITY` if the data do not decay (the best
    /// fit is the constant N₀).
    pub tau: f64,
    /// Root-mean-square residual.
    pub rms: f64,
    /// Number of points fitted.
    pub points: usize,
}

impl CoagulationFit {
    /// The fitted N at time `t`.
    pub fn eval(&self, t: f64) -> f64 {
        self.n0 * decay(t, self.tau)
    }
}

/// A least-squares fit of N(t) = N∞ + (N₀ − N∞)/(1 + t/τ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SaturatingFit {
    /// N₀ = N(0) of the model.
    pub n0: f64,
    /// N∞, the model's limit at late times.
    pub n_inf: f64,
    /// τ, in the unit of the times given (`f64::INFINITY`: no decay).
    pub tau: f64,
    /// Root-mean-square residual.
    pub rms: f64,
    /// Number of points fitted.
    pub points: usize,
}

impl SaturatingFit {
    /// The fitted N at time `t`.
    pub fn eval(&self, t: f64) -> f64 {
        self.n_inf + (self.n0 - self.n_inf) * decay(t, self.tau)
    }
}

fn decay(t: f64, tau: f64) -> f64 {
    if tau.is_infinite() {
        1.0
    } else {
        1.0 / (1.0 + t / tau)
    }
}

fn check_series(t: &[f64], n: &[f64], min_points: usize) -> Result<f64, SimError> {
    if t.len() != n.len() {
        return Err(SimError::InvalidParameter {
            name: "series length",
            value: n.len() as f64,
            reason: "times and counts must have the same length",
        });
    }
    if t.len() < min_points {
        return Err(SimError::InvalidParameter {
            name: "series length",
            value: t.len() as f64,
            reason: "too few points for the fit",
        });
    }
    for (&ti, &ni) in t.iter().zip(n) {
        if !(ti.is_finite() && ti >= 0.0) {
            return Err(SimError::InvalidParameter {
                name: "time",
                value: ti,
                reason: "must be finite and >= 0",
            });
        }
        if !ni.is_finite() {
            return Err(SimError::InvalidParameter { name: "count", value: ni, reason: "must be finite" });
        }
    }
    let span = t.iter().copied().fold(0.0, f64::max);
    if span <= 0.0 {
        return Err(SimError::InvalidParameter {
            name: "time span",
            value: span,
            reason: "the times must not all be 0",
        });
    }
    Ok(span)
}

/// Minimizes `cost(τ)` over ln τ in [span·10⁻⁴, span·10⁴]: a scan of 161 points, then golden
/// section in the bracket of the best one. A minimum at the upper end means "no decay" and
/// returns ∞ if the constant model (`cost(∞)`) is at least as good.
fn minimize_tau(span: f64, cost: impl Fn(f64) -> f64) -> f64 {
    let (lo, hi) = ((span * 1e-4).ln(), (span * 1e4).ln());
    let m = 160;
    let x = |k: usize| lo + (hi - lo) * k as f64 / m as f64;
    let mut best = 0;
    let mut best_cost = f64::INFINITY;
    for k in 0..=m {
        let c = cost(x(k).exp());
        if c < best_cost {
            best_cost = c;
            best = k;
        }
    }
    if best == m && cost(f64::INFINITY) <= best_cost {
        return f64::INFINITY;
    }
    let (mut a, mut b) = (x(best.saturating_sub(1)), x((best + 1).min(m)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (cost(c.exp()), cost(d.exp()));
    for _ in 0..200 {
        if (b - a).abs() < 1e-13 {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = cost(c.exp());
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = cost(d.exp());
        }
    }
    (0.5 * (a + b)).exp()
}

/// Fits N(t) = N₀/(1 + t/τ_c) to the points (t_k, N_k) by least squares (at least 2 points,
/// times finite, ≥ 0 and not all 0; counts finite). See the module docs.
pub fn fit_coagulation(t: &[f64], n: &[f64]) -> Result<CoagulationFit, SimError> {
    let span = check_series(t, n, 2)?;
    // For fixed τ: N₀ = Σ n g / Σ g², residual Σ n² − (Σ n g)² / Σ g².
    let n0_of = |tau: f64| {
        let (mut sng, mut sgg) = (0.0, 0.0);
        for (&ti, &ni) in t.iter().zip(n) {
            let g = decay(ti, tau);
            sng += ni * g;
            sgg += g * g;
        }
        sng / sgg
    };
    let cost = |tau: f64| {
        let n0 = n0_of(tau);
        t.iter().zip(n).map(|(&ti, &ni)| (ni - n0 * decay(ti, tau)).powi(2)).sum::<f64>()
    };
    let tau = minimize_tau(span, cost);
    let n0 = n0_of(tau);
    let rms = (cost(tau) / t.len() as f64).sqrt();
    Ok(CoagulationFit { n0, tau, rms, points: t.len() })
}

/// Fits N(t) = N∞ + (N₀ − N∞)/(1 + t/τ) by least squares (at least 3 points; see
/// [`fit_coagulation`] for the checks).
pub fn fit_saturating(t: &[f64], n: &[f64]) -> Result<SaturatingFit, SimError> {
    let span = check_series(t, n, 3)?;
    // For fixed τ: linear least squares in (N∞, A = N₀ − N∞) with basis (1, g).
    let solve = |tau: f64| -> (f64, f64) {
        let k = t.len() as f64;
        let (mut sg, mut sgg, mut sn, mut sng) = (0.0, 0.0, 0.0, 0.0);
        for (&ti, &ni) in t.iter().zip(n) {
            let g = decay(ti, tau);
            sg += g;
            sgg += g * g;
            sn += ni;
            sng += ni * g;
        }
        let det = k * sgg - sg * sg;
        if det.abs() <= 1e-14 * k * sgg {
            // g constant (τ = ∞ or a degenerate grid): the constant model.
            return (sn / k, 0.0);
        }
        let n_inf = (sgg * sn - sg * sng) / det;
        let a = (k * sng - sg * sn) / det;
        (n_inf, a)
    };
    let cost = |tau: f64| {
        let (n_inf, a) = solve(tau);
        t.iter().zip(n).map(|(&ti, &ni)| (ni - n_inf - a * decay(ti, tau)).powi(2)).sum::<f64>()
    };
    let tau = minimize_tau(span, cost);
    let (n_inf, a) = solve(tau);
    let rms = (cost(tau) / t.len() as f64).sqrt();
    Ok(SaturatingFit { n0: n_inf + a, n_inf, tau, rms, points: t.len() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn disc(x: f64, y: f64, r: f64) -> Disc {
        Disc::new(Vector2::new(x, y), r)
    }

    #[test]
    fn a_chain_is_one_cluster() {
        // Five discs of radius 1 on a line, surface gaps 0.25: one cluster at gap 0.5,
        // five singles at gap 0.2.
        let discs: Vec<Disc> = (0..5).map(|k| disc(2.25 * k as f64, 0.0, 1.0)).collect();
        let c = clusters(&discs, 0.5).expect("clusters");
        assert_eq!(c.count(), 1);
        assert_eq!(c.sizes, vec![5]);
        assert_eq!(c.labels, vec![0; 5]);
        assert_eq!((c.singles(), c.clustered(), c.largest()), (0, 5, 5));
        let c = clusters(&discs, 0.2).expect("clusters");
        assert_eq!(c.count(), 5);
        assert_eq!(c.singles(), 5);
    }

    #[test]
    fn two_separate_pairs_and_a_single() {
        let discs = [
            disc(0.0, 0.0, 1.0),
            disc(10.0, 10.0, 1.0),
            disc(2.1, 0.0, 1.0),
            disc(10.0, 12.05, 1.0),
            disc(-5.0, 8.0, 0.5),
        ];
        let c = clusters(&discs, 0.2).expect("clusters");
        assert_eq!(c.count(), 3);
        assert_eq!(c.labels, vec![0, 1, 0, 1, 2]);
        assert_eq!(c.sizes, vec![2, 2, 1]);
        assert_eq!((c.singles(), c.clustered()), (1, 4));
    }

    #[test]
    fn a_gap_at_the_threshold_does_not_connect() {
        // Centres 2.5 apart, radii 1: surface gap exactly 0.5 (exact in binary).
        let discs = [disc(0.0, 0.0, 1.0), disc(2.5, 0.0, 1.0)];
        assert_eq!(clusters(&discs, 0.5).expect("clusters").count(), 2);
        assert_eq!(clusters(&discs, 0.5 + 1e-12).expect("clusters").count(), 1);
        // Touching discs (gap 0) connect for any positive threshold, not for 0; overlapping
        // ones always.
        let touching = [disc(0.0, 0.0, 1.0), disc(0.0, 2.0, 1.0)];
        assert_eq!(clusters(&touching, 0.0).expect("clusters").count(), 2);
        assert_eq!(clusters(&touching, 1e-9).expect("clusters").count(), 1);
        let overlapping = [disc(0.0, 0.0, 1.0), disc(1.9, 0.0, 1.0)];
        assert_eq!(clusters(&overlapping, 0.0).expect("clusters").count(), 1);
        // A disc bridging two others joins them.
        let bridge = [disc(0.0, 0.0, 1.0), disc(4.2, 0.0, 1.0), disc(2.1, 0.0, 1.0)];
        assert_eq!(clusters(&bridge, 0.2).expect("clusters").count(), 1);
    }

    #[test]
    fn empty_and_bad_inputs() {
        assert_eq!(clusters(&[], 1.0).expect("clusters").count(), 0);
        assert_eq!(clusters(&[disc(0.0, 0.0, 1.0)], 1.0).expect("clusters").count(), 1);
        assert!(clusters(&[disc(0.0, 0.0, 1.0)], -1.0).is_err());
        assert!(clusters(&[disc(0.0, 0.0, 1.0)], f64::NAN).is_err());
        assert!(clusters(&[disc(f64::NAN, 0.0, 1.0)], 1.0).is_err());
        assert!(clusters(&[disc(0.0, 0.0, 0.0)], 1.0).is_err());
    }

    #[test]
    fn many_random_discs_match_brute_force() {
        // A dense field (SplitMix-like sequence), grid result = all-pairs union–find.
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let discs: Vec<Disc> = (0..300).map(|_| disc(40.0 * next(), 40.0 * next(), 0.5 + next())).collect();
        for gap in [0.0, 0.3, 1.0] {
            let c = clusters(&discs, gap).expect("clusters");
            let mut sets = UnionFind::new(discs.len());
            for i in 0..discs.len() {
                for j in i + 1..discs.len() {
                    let (a, b) = (&discs[i], &discs[j]);
                    if (a.center - b.center).norm() - a.radius - b.radius < gap {
                        sets.union(i, j);
                    }
                }
            }
            for i in 0..discs.len() {
                for j in 0..discs.len() {
                    assert_eq!(
                        c.labels[i] == c.labels[j],
                        sets.find(i) == sets.find(j),
                        "gap {gap}: {i}, {j}"
                    );
                }
            }
            assert_eq!(c.sizes.iter().sum::<usize>(), discs.len());
        }
    }

    #[test]
    fn coagulation_fit_recovers_known_parameters() {
        let t: Vec<f64> = (0..=120).map(|k| k as f64).collect();
        let exact: Vec<f64> = t.iter().map(|&x| 50.0 / (1.0 + x / 23.3)).collect();
        let fit = fit_coagulation(&t, &exact).expect("fit");
        assert!((fit.n0 - 50.0).abs() < 1e-6 && (fit.tau - 23.3).abs() < 1e-5, "{fit:?}");
        assert!(fit.rms < 1e-6 && fit.points == 121);
        assert!((fit.eval(23.3) - 25.0).abs() < 1e-5);
        // With a deterministic zero-mean wobble of ±1 the parameters stay close.
        let noisy: Vec<f64> = exact.iter().enumerate().map(|(k, n)| n + (1.7 * k as f64).sin()).collect();
        let fit = fit_coagulation(&t, &noisy).expect("fit");
        assert!((fit.n0 / 50.0 - 1.0).abs() < 0.03 && (fit.tau / 23.3 - 1.0).abs() < 0.05, "{fit:?}");
        assert!((fit.rms - 0.5f64.sqrt()).abs() < 0.1, "{fit:?}");
    }

    #[test]
    fn saturating_fit_recovers_known_parameters() {
        let t: Vec<f64> = (0..=200).map(|k| 0.5 * k as f64).collect();
        let n: Vec<f64> = t.iter().map(|&x| 12.0 + 38.0 / (1.0 + x / 7.5)).collect();
        let fit = fit_saturating(&t, &n).expect("fit");
        assert!((fit.n0 - 50.0).abs() < 1e-5, "{fit:?}");
        assert!((fit.n_inf - 12.0).abs() < 1e-5 && (fit.tau - 7.5).abs() < 1e-5, "{fit:?}");
        assert!((fit.eval(7.5) - 31.0).abs() < 1e-5);
        // The pure coagulation form cannot saturate: its fit is worse.
        let pure = fit_coagulation(&t, &n).expect("fit");
        assert!(pure.rms > 100.0 * fit.rms.max(1e-9));
    }

    #[test]
    fn flat_counts_give_an_infinite_time_and_bad_series_are_errors() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let flat = [50.0; 4];
        let fit = fit_coagulation(&t, &flat).expect("fit");
        assert!(fit.tau.is_infinite() && (fit.n0 - 50.0).abs() < 1e-12, "{fit:?}");
        assert!((fit.eval(3.0) - 50.0).abs() < 1e-12);
        let sat = fit_saturating(&t, &flat).expect("fit");
        assert!((sat.eval(2.0) - 50.0).abs() < 1e-9, "{sat:?}");
        assert!(fit_coagulation(&t, &flat[..3]).is_err());
        assert!(fit_coagulation(&[0.0], &[1.0]).is_err());
        assert!(fit_coagulation(&[0.0, 0.0], &[1.0, 1.0]).is_err());
        assert!(fit_coagulation(&[0.0, f64::NAN], &[1.0, 1.0]).is_err());
        assert!(fit_coagulation(&[0.0, 1.0], &[1.0, f64::INFINITY]).is_err());
        assert!(fit_saturating(&[0.0, 1.0], &[1.0, 1.0]).is_err());
    }
}
