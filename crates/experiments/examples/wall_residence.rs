//! Fig. 3a–b's residence set at another time step or with more launches: is the exponent b of
//! τ_r ∝ 𝓕^b, and the ordering of τ_r with α, a property of the model or of the figure's Δt and
//! its six launches per point? (docs/CONTACT.md, "Walls and slits".)
//!
//! ```text
//! cargo run --release -p bucklebot-experiments --example wall_residence -- DT LAUNCHES [THREADS]
//! ```
//!
//! DT is the time step in ℓ/V_f (fig3ab: 0.002), LAUNCHES the launches per (𝓕, α). The launches
//! are fig3ab's residence set: the six log-spaced 𝓕 from 20 to 600 on the beams of
//! [`paper::beam_for_force`], α = π/6, π/3, 4π/9, the paper's microbot with D_r = 1/(1.3 s), the
//! encounter defaults with 30 ℓ/V_f at the wall at most, and fig3ab's seed with its numbering
//! (launch k of the set draws stream (0x3ab0, k)), so `0.002 6` repeats the figure's residence
//! launches exactly (the same τ_r, β and fitted b as its `residence.csv` and `results.exponents`)
//! and a larger LAUNCHES keeps the streams' numbering, not their runs. 𝓕 is each beam's own
//! (the target rounded by the whole-millimetre ℓ), as in the figure. Prints
//! one line per (𝓕, α) and, per α, b with its 95 % bootstrap interval
//! ([`power_law_exponent_interval`]) in seconds and in ℓ/V_f; then the forces ordered
//! τ_r(π/6) > τ_r(π/3) > τ_r(4π/9) (censored means, as the figure) and the departures within
//! π/2 ± π/6. Each (𝓕, α) line counts the launches' outcomes (left, stuck, folded, failed,
//! missed) and, as `errors`, the launches whose encounter returned an error (printed with it;
//! they stop fig3ab, here they only leave the cell's means).

use bucklebot_analytic::fit::power_law;
use bucklebot_elastica::continuation::log_space;
use bucklebot_experiments::paper::{self, PhysicalBeam};
use bucklebot_experiments::stats::{mean_sd, power_law_exponent_interval};
use bucklebot_experiments::walls::{
    ALPHAS, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, FORCE_RANGE, MAX_CONTACT, SEED,
};
use bucklebot_sim::encounter::{EncounterConfig, Launcher, Structure, WallEncounter, WallOutcome};
use bucklebot_sim::BodyParams;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

type Failure = Box<dyn std::error::Error + Send + Sync>;

fn arg<T: std::str::FromStr>(args: &[String], i: usize, name: &str) -> Result<T, Failure> {
    let s = args.get(i).ok_or_else(|| format!("missing {name} (see the example's doc comment)"))?;
    s.parse().map_err(|_| format!("{name} = {s:?} is not a number").into())
}

/// One launch: its beam, α and stream number.
struct Task {
    force: usize,
    alpha: usize,
    run: u64,
}

fn main() -> Result<(), Failure> {
    let args: Vec<String> = std::env::args().collect();
    let dt: f64 = arg(&args, 1, "DT")?;
    let launches: usize = arg(&args, 2, "LAUNCHES")?;
    let threads: usize = if args.len() > 3 { arg(&args, 3, "THREADS")? } else { 2 };
    if !(dt > 0.0 && dt.is_finite()) || launches == 0 {
        return Err("DT must be a positive number and LAUNCHES at least 1".into());
    }
    let forces = log_space(FORCE_RANGE.0, FORCE_RANGE.1, 6);
    let beams: Vec<PhysicalBeam> =
        forces.iter().map(|&f| paper::beam_for_force(f)).collect::<Result<_, _>>()?;
    let config = EncounterConfig { max_contact: MAX_CONTACT, dt, ..EncounterConfig::default() };
    let launchers: Vec<Launcher> = beams
        .iter()
        .map(|b| Launcher::new(Structure::Bucklebot, BodyParams::from_groups(&b.groups), config))
        .collect::<Result<_, _>>()?;
    let mut tasks = Vec::new();
    for force in 0..forces.len() {
        for alpha in 0..ALPHAS.len() {
            for _ in 0..launches {
                tasks.push(Task { force, alpha, run: tasks.len() as u64 });
            }
        }
    }
    let start = std::time::Instant::now();
    let results = launch_all(&tasks, &launchers, &beams, threads)?;
    eprintln!("{} launches in {:.1} s", tasks.len(), start.elapsed().as_secs_f64());
    let errors = |force: usize, alpha: usize| {
        tasks
            .iter()
            .zip(&results)
            .filter(|(t, e)| t.force == force && t.alpha == alpha && e.is_none())
            .count()
    };

    // Per (𝓕, α): the launches that left (τ_r in s and ℓ/V_f, β) and the censored mean.
    let cell = |force: usize, alpha: usize| -> Vec<&WallEncounter> {
        tasks
            .iter()
            .zip(&results)
            .filter(|(t, _)| t.force == force && t.alpha == alpha)
            .filter_map(|(_, e)| e.as_ref())
            .collect()
    };
    println!(
        "force lambda alpha left/launches stuck folded failed missed errors tau_s_mean tau_s_sd tau_censored_s beta_deg_mean"
    );
    let (mut ordered, mut compared) = (0, 0);
    let (mut near, mut betas) = (0usize, 0usize);
    for (k, beam) in beams.iter().enumerate() {
        let mut censored = Vec::new();
        for (a, (_, label)) in ALPHAS.iter().enumerate() {
            let runs = cell(k, a);
            let left: Vec<&&WallEncounter> = runs.iter().filter(|e| e.outcome == WallOutcome::Left).collect();
            let tau: Vec<f64> =
                left.iter().filter_map(|e| e.residence_time).map(|r| r * beam.travel_time_s).collect();
            let all: Vec<f64> = runs
                .iter()
                .filter(|e| matches!(e.outcome, WallOutcome::Left | WallOutcome::Stuck))
                .filter_map(|e| e.residence_time)
                .map(|r| r * beam.travel_time_s)
                .collect();
            let beta: Vec<f64> = left.iter().filter_map(|e| e.beta).collect();
            near += beta.iter().filter(|b| (*b - FRAC_PI_2).abs() <= PI / 6.0).count();
            betas += beta.len();
            let (m, sd) = mean_sd(&tau);
            censored.push(mean_sd(&all).0);
            let count = |o: WallOutcome| runs.iter().filter(|e| e.outcome == o).count();
            let failed = errors(k, a);
            println!(
                "{:.1} {:.3} {label} {}/{} {} {} {} {} {failed} {m:.2} {sd:.2} {:.2} {:.0}",
                beam.groups.force,
                beam.groups.lambda,
                left.len(),
                runs.len() + failed,
                count(WallOutcome::Stuck),
                count(WallOutcome::Folded),
                count(WallOutcome::Failed),
                count(WallOutcome::Missed),
                censored[a],
                mean_sd(&beta).0.to_degrees()
            );
        }
        if censored.iter().all(|t| t.is_finite()) {
            compared += 1;
            if censored[0] > censored[1] && censored[1] > censored[2] {
                ordered += 1;
            }
        }
    }
    print_exponents(&beams, &cell);
    println!("ordered at {ordered} of {compared} forces compared");
    println!(
        "departures within pi/2 +- pi/6: {near} of {betas} ({:.0} %)",
        100.0 * near as f64 / betas.max(1) as f64
    );
    Ok(())
}

/// Every task's launch on `threads` threads, in task order; `None` where the launch returned an
/// error (printed).
fn launch_all(
    tasks: &[Task],
    launchers: &[Launcher],
    beams: &[PhysicalBeam],
    threads: usize,
) -> Result<Vec<Option<WallEncounter>>, Failure> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<WallEncounter>>> = Mutex::new((0..tasks.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(t) = tasks.get(i) else { break };
                match launchers[t.force].wall(ALPHAS[t.alpha].0, Some((SEED, t.run))) {
                    Ok(e) => {
                        if let Ok(mut r) = results.lock() {
                            r[i] = Some(e);
                        }
                    }
                    Err(e) => {
                        eprintln!(
                            "launch {} (𝓕 = {:.0}, α = {}): {e}",
                            t.run, beams[t.force].groups.force, ALPHAS[t.alpha].1
                        )
                    }
                }
            });
        }
    });
    Ok(results.into_inner().map_err(|_| "a launch thread panicked")?)
}

/// Per α, b of τ_r ∝ 𝓕^b in seconds and in ℓ/V_f with its 95 % bootstrap interval, over the
/// cells (`cell(force, alpha)`) with at least two launches that left.
fn print_exponents<'a>(beams: &[PhysicalBeam], cell: &dyn Fn(usize, usize) -> Vec<&'a WallEncounter>) {
    for (a, (_, label)) in ALPHAS.iter().enumerate() {
        for (unit, scale) in [("s", true), ("l/V_f", false)] {
            let cells: Vec<(f64, Vec<f64>)> = beams
                .iter()
                .enumerate()
                .map(|(k, beam)| {
                    let factor = if scale { beam.travel_time_s } else { 1.0 };
                    let tau = cell(k, a)
                        .iter()
                        .filter(|e| e.outcome == WallOutcome::Left)
                        .filter_map(|e| e.residence_time)
                        .map(|r| r * factor)
                        .collect();
                    (beam.groups.force, tau)
                })
                .filter(|(_, v): &(f64, Vec<f64>)| v.len() >= 2)
                .collect();
            let (x, y): (Vec<f64>, Vec<f64>) = cells.iter().map(|(f, v)| (*f, mean_sd(v).0)).unzip();
            let b = power_law(&x, &y).map_or(f64::NAN, |(_, b)| b);
            let (lo, hi) = power_law_exponent_interval(&cells, 0.95, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)
                .unwrap_or((f64::NAN, f64::NAN));
            println!(
                "alpha {label}: b = {b:.2} in {unit} (95 % bootstrap [{lo:.2}, {hi:.2}], {} points)",
                x.len()
            );
        }
    }
}
