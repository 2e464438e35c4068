//! Fig. 2d's high-𝓕 claim against the inputs the model leaves to us: unequal microbots (a spread
//! of their forces) and noise stronger than a free microbot's (docs/STABILITY.md, "The high-𝓕
//! regime").
//!
//! ```text
//! cargo run --release -p bucklebot-experiments --example spread_sweep -- [RUNS [DURATION_S [DT_S]]]
//! ```
//!
//! For each (force spread, noise factor) of a fixed grid, runs fig2d's two main bucklebots
//! (𝓕 ≈ 40 on a 0.191 mm × 152 mm beam, 𝓕 ≈ 1000 on 0.102 mm × 297 mm; fig2d's seeds, step,
//! sampling and burn-in, so the first row repeats the first RUNS runs of fig2d's main curves)
//! with RUNS runs (default 16) of DURATION_S seconds (default 72, fig2d's) at a step of DT_S
//! seconds (default fig2d's 2 ms; a sample every 10 ms when the step divides 10 ms, else every
//! nearest whole number of steps), and prints per bucklebot the MSD at the longest lag (60 s, or the run's length if shorter), the long-time
//! exponent over fig2d's window (5τ to 30 s), the mean |ω| over 1 s windows and the mean speed,
//! then the MSD ratio 𝓕 ≈ 40 / 𝓕 ≈ 1000 at that lag (the paper: about 100). A force spread s
//! gives microbot b of each run the force 𝓕 (1 + s z_b), z_b normal (ensembles::Microbots); the
//! paper states F = 20 ± 3 mN (s = 0.15) and V_f = 154 ± 15 mm/s (0.10) across its microbots.
//! The noise factor multiplies D_r; the drag factor c the microbots' rotational drag (the paper's
//! Γ = γL²/12 times c, the free microbot's D_r kept, so the random torque's strength grows as c²).

use bucklebot_experiments::ensembles::{
    lags_in_samples, mean_abs_turn_rate, simulate, steady_state, window_exponent, Ensemble, Kind, Microbots,
    Sampling, Trajectory,
};
use bucklebot_experiments::paper::{beam_for_force, microbot};
use bucklebot_microbot::observables::msd;
use nalgebra::Vector2;
use rayon::prelude::*;

type Failure = Box<dyn std::error::Error + Send + Sync>;

/// fig2d's seed; its main curves at 𝓕 ≈ 40 and 1000 are ensembles 1 and 2.
const SEED: u64 = 0x2d00;
/// The grid: (force spread, noise factor, rotational drag factor).
const GRID: [(f64, f64, f64); 11] = [
    (0.0, 1.0, 1.0),
    (0.05, 1.0, 1.0),
    (0.15, 1.0, 1.0),
    (0.3, 1.0, 1.0),
    (0.0, 2.0, 1.0),
    (0.0, 4.0, 1.0),
    (0.0, 8.0, 1.0),
    (0.15, 4.0, 1.0),
    (0.0, 1.0, 2.0),
    (0.0, 1.0, 2.83),
    (0.0, 1.0, 4.0),
];

fn arg<T: std::str::FromStr>(args: &[String], i: usize, name: &str, default: T) -> Result<T, Failure> {
    match args.get(i) {
        None => Ok(default),
        Some(s) => s.parse().map_err(|_| format!("{name} = {s:?} is not a number").into()),
    }
}

/// What one ensemble's runs give: MSD at the longest lag (mm²), the exponent over the window,
/// the mean |ω| (rad/s), the mean speed (mm/s) and the fallbacks.
struct Row {
    msd_mm2: f64,
    exponent: f64,
    turn_rate: f64,
    speed_mm_s: f64,
    fallbacks: usize,
}

fn analyse(runs: &[Trajectory], sample_s: f64, max_lag_s: f64, window_s: (f64, f64)) -> Row {
    let n = runs.iter().map(|t| t.positions_mm.len()).min().unwrap_or(0);
    // 32 lags log-spaced from 0.05 s to the longest, as fig2d.
    let lags = lags_in_samples((0.05, max_lag_s), 32, sample_s, n.saturating_sub(1));
    let positions: Vec<Vec<Vector2<f64>>> = runs.iter().map(|t| t.positions_mm.clone()).collect();
    let points = msd(&positions, &lags);
    let t: Vec<f64> = lags.iter().map(|&k| k as f64 * sample_s).collect();
    let m: Vec<f64> = points.iter().map(|p| p.msd).collect();
    let (mut distance, mut count) = (0.0, 0usize);
    for r in runs {
        for w in r.positions_mm.windows(2) {
            distance += (w[1] - w[0]).norm();
            count += 1;
        }
    }
    Row {
        msd_mm2: m.last().copied().unwrap_or(f64::NAN),
        exponent: window_exponent(&t, &m, window_s),
        turn_rate: mean_abs_turn_rate(runs, sample_s, 1.0),
        speed_mm_s: distance / (count.max(1) as f64 * sample_s),
        fallbacks: runs.iter().map(|r| r.fallbacks).sum(),
    }
}

fn main() -> Result<(), Failure> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: usize = arg(&args, 0, "RUNS", 16)?;
    let duration_s: f64 = arg(&args, 1, "DURATION_S", 72.0)?;
    let dt_s: f64 = arg(&args, 2, "DT_S", 2e-3)?;
    let sample_every = ((0.01 / dt_s).round() as usize).max(1);
    let bot = microbot();
    let tau = 1.0 / bot.rot_diffusion_per_s;
    let plan = Sampling { dt_s, sample_every, burn_in_s: 2.0 };
    let window_s = (5.0 * tau, 30.0_f64.min(duration_s));
    let max_lag_s = 60.0_f64.min(duration_s);
    let mut bucklebots = Vec::new();
    for (k, target) in [(1u64, 40.0), (2, 1000.0)] {
        let beam = beam_for_force(target)?;
        let g = beam.groups;
        let (steady, psi, v) = steady_state(g.force, g.lambda)?;
        println!(
            "bucklebot 𝓕 = {:.1}, λ = {:.3} ({:.3} mm × {:.0} mm beam), steady ψ = {psi:.4}, V/V_f = {v:.4}",
            g.force,
            g.lambda,
            beam.thickness_m * 1e3,
            beam.length_m * 1e3
        );
        bucklebots.push((SEED + k, beam, steady, psi, v));
    }
    println!(
        "{runs} runs of {duration_s} s per ensemble, Δt = {dt_s} s; MSD at a {max_lag_s} s lag, exponent over {:.1}–{:.0} s",
        window_s.0, window_s.1
    );
    println!("spread  noise  drag | MSD 40 (mm²)  b 40   |ω| 40  v 40 | MSD 1000 (mm²)  b 1000  |ω| 1000  v 1000 | ratio | fallbacks");
    for (spread, noise, drag) in GRID {
        let microbots = Microbots { force_spread: spread, noise_factor: noise, rot_drag: drag };
        let ensembles: Vec<Ensemble> = bucklebots
            .iter()
            .map(|(seed, beam, steady, psi, v)| Ensemble {
                label: format!("𝓕 = {:.0}", beam.groups.force),
                role: "main",
                kind: Kind::Bucklebot {
                    beam: *beam,
                    steady: Box::new(steady.clone()),
                    psi_steady: *psi,
                    v_over_vf_steady: *v,
                },
                runs,
                duration_s,
                seed: *seed,
                microbots,
            })
            .collect();
        let tasks: Vec<(usize, usize)> =
            (0..ensembles.len()).flat_map(|e| (0..runs).map(move |r| (e, r))).collect();
        let done: Vec<((usize, usize), Trajectory)> = tasks
            .par_iter()
            .map(|&(e, r)| simulate(&ensembles[e], r, &plan, &bot).map(|t| ((e, r), t)))
            .collect::<Result<_, _>>()?;
        let rows: Vec<Row> = (0..ensembles.len())
            .map(|e| {
                let mine: Vec<Trajectory> =
                    done.iter().filter(|((k, _), _)| *k == e).map(|(_, t)| t.clone()).collect();
                analyse(&mine, plan.sample_s(), max_lag_s, window_s)
            })
            .collect();
        let (a, b) = (&rows[0], &rows[1]);
        println!(
            "{spread:>6.2} {noise:>6.1} {drag:>5.2} | {:>12.4e} {:>5.2} {:>7.3} {:>5.1} | {:>14.4e} {:>7.2} {:>8.3} {:>7.1} | {:>5.2} | {}",
            a.msd_mm2,
            a.exponent,
            a.turn_rate,
            a.speed_mm_s,
            b.msd_mm2,
            b.exponent,
            b.turn_rate,
            b.speed_mm_s,
            a.msd_mm2 / b.msd_mm2,
            a.fallbacks + b.fallbacks
        );
    }
    Ok(())
}
