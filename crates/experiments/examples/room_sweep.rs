//! Fig. 4c–d's room with the parameters the paper does not give changed one at a time: what the
//! stored fraction and τ_c depend on (docs/CONTACT.md, "Movable discs and clusters").
//!
//! ```text
//! cargo run --release -p bucklebot-experiments --example room_sweep -- \
//!     KIND DRAG MU_BEAM_DISC MU_MICROBOT_DISC DURATION_S RUNS [THREADS [WORLD]]
//! ```
//!
//! KIND is `bucklebot` or `microbots`; DRAG the discs' drag over the microbot's (fig4cd: 0.5);
//! the two μ replace the world's beam–disc and microbot–disc friction (defaults 0.2 and 0.3);
//! the runs are fig4cd's (its seed, Δt = 5 ms, a sample every 0.2 s, the shipped
//! `worlds/room_50_discs.toml`, 𝓕 ≈ 380, massless discs, gap 2 mm), so with
//! `bucklebot 0.5 0.2 0.3 120 5` it repeats the figure's bucklebot curve. Prints one line per run
//! and one for the ensemble mean of the runs that finished (a failed run's line is over the samples
//! it reached, and its error follows it): the coagulation fit N₀/(1 + t/τ_c) over the whole run and the
//! stored fraction 1 − N∞/N(0), N∞ the mean of N over the last quarter (as fig4cd), then the
//! mean N at ten even times and over each tenth of the run (whether it levels off). WORLD (a
//! world file in mm, default the shipped room) tries another room. With `STEP_DIVISOR=k` in the
//! environment the runs take steps of Δt/k, sampled at the same times (a convergence check in
//! the step; their noise is drawn per step, so the runs are other draws).

use bucklebot_experiments::rooms::{fig4cd, fit_series, load_setup, simulate, Kind};
use bucklebot_sim::Environment;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

type Failure = Box<dyn std::error::Error + Send + Sync>;

fn arg<T: std::str::FromStr>(args: &[String], i: usize, name: &str) -> Result<T, Failure> {
    let s = args.get(i).ok_or_else(|| format!("missing {name} (see the example's doc comment)"))?;
    s.parse().map_err(|_| format!("{name} = {s:?} is not a number").into())
}

/// Stored fraction (late-quarter mean) and τ_c of one series ([`fit_series`], as fig4cd).
fn summary(t: &[f64], n: &[f64]) -> Result<(f64, f64), Failure> {
    let fit = fit_series(t, n)?;
    Ok((fit.stored_fraction, fit.coagulation.tau))
}

fn main() -> Result<(), Failure> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = match args.first().map(String::as_str) {
        Some("bucklebot") => Kind::Bucklebot,
        Some("microbots") => Kind::TwoMicrobots,
        other => return Err(format!("KIND must be bucklebot or microbots, not {other:?}").into()),
    };
    let drag: f64 = arg(&args, 1, "DRAG")?;
    let mu_beam: f64 = arg(&args, 2, "MU_BEAM_DISC")?;
    let mu_bot: f64 = arg(&args, 3, "MU_MICROBOT_DISC")?;
    let duration_s: f64 = arg(&args, 4, "DURATION_S")?;
    let runs: usize = arg(&args, 5, "RUNS")?;
    let threads: usize = if args.len() > 6 { arg(&args, 6, "THREADS")? } else { 2 };
    let world = match args.get(7) {
        Some(path) => PathBuf::from(path),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds/room_50_discs.toml"),
    };
    let mut setup =
        load_setup(&world, fig4cd::TARGET_FORCE, drag, fig4cd::DISC_MASS, fig4cd::CLUSTER_GAP_MM)?;
    let mut w = setup.env.world().clone();
    w.params.friction.beam_disc = mu_beam;
    w.params.friction.microbot_disc = mu_bot;
    setup.env = Environment::for_lambda(w, setup.beam.groups.lambda)?;
    let mut plan = fig4cd::plan(duration_s);
    // STEP_DIVISOR = k: steps of Δt/k, the samples kept every 0.2 s (a convergence check).
    if let Ok(k) = std::env::var("STEP_DIVISOR") {
        let k: usize = k.parse().map_err(|_| format!("STEP_DIVISOR = {k:?} is not a whole number"))?;
        if k == 0 {
            return Err("STEP_DIVISOR must be at least 1".into());
        }
        plan.dt_s /= k as f64;
        plan.sample_every *= k;
    }
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let r = next.fetch_add(1, Ordering::Relaxed);
                if r >= runs {
                    break;
                }
                let rec = simulate(&setup, kind, r, &plan).map_err(|e| e.to_string());
                if let Ok(mut v) = results.lock() {
                    v.push((r, rec));
                }
            });
        }
    });
    let mut results = results.into_inner().map_err(|_| "a run panicked")?;
    results.sort_by_key(|(r, _)| *r);
    println!(
        "# {} drag {drag} mu_beam_disc {mu_beam} mu_microbot_disc {mu_bot} duration {duration_s} s dt {} s world {}",
        kind.label(),
        plan.dt_s,
        world.display()
    );
    println!("run\tstored\ttau_c_s\tn_end\tlargest\tat_wall\tfailed\twall_ms_per_s");
    let mut series = Vec::new();
    for (r, rec) in results {
        let rec = rec?;
        let t: Vec<f64> = rec.samples.iter().map(|s| s.t_s).collect();
        let n: Vec<f64> = rec.samples.iter().map(|s| s.n as f64).collect();
        // A run that failed before its third sample has nothing to fit (as fig4cd's per-run fits).
        let (stored, tau) = if t.len() >= 3 { summary(&t, &n)? } else { (f64::NAN, f64::NAN) };
        let wall = rec.samples.iter().filter(|s| s.at_wall).count() as f64 / rec.samples.len().max(1) as f64;
        println!(
            "{r}\t{stored:.3}\t{tau:.1}\t{}\t{}\t{wall:.2}\t{}\t{:.0}",
            n.last().copied().unwrap_or(f64::NAN),
            rec.clusters.largest(),
            rec.failure.is_some(),
            1e3 * rec.wall_s / rec.simulated_s.max(1e-12)
        );
        match &rec.failure {
            // A failed run's own row is over the samples it reached; it stays out of the mean.
            Some(why) => println!("# run {r} {why}"),
            None => series.push((t, n)),
        }
    }
    // The ensemble mean of the runs that finished.
    let m = series.iter().map(|(t, _)| t.len()).min().unwrap_or(0);
    if m >= 2 {
        let t = series[0].0[..m].to_vec();
        let n: Vec<f64> =
            (0..m).map(|k| series.iter().map(|(_, n)| n[k]).sum::<f64>() / series.len() as f64).collect();
        let (stored, tau) = summary(&t, &n)?;
        println!("mean\t{stored:.3}\t{tau:.1}\t{:.1}", n[m - 1]);
        // Whether N levels off: the mean at ten even times, and over each tenth of the run.
        println!("# t_s\tmean_n\tmean_n_over_the_tenth_before");
        for k in 1..=10 {
            let end = (k * (m - 1)) / 10;
            // Disjoint tenths: the first starts at t = 0, each later one after the last's end.
            let start = if k == 1 { 0 } else { ((k - 1) * (m - 1)) / 10 + 1 };
            let tenth = n[start..=end].iter().sum::<f64>() / (end - start + 1) as f64;
            println!("# {:.0}\t{:.2}\t{tenth:.2}", t[end], n[end]);
        }
    }
    Ok(())
}
