//! Scaling benchmarks (`cargo bench -p bucklebot-benches --bench scaling`): the cost of one
//! backward-Euler step as the work grows, with the exponent b of cost ∝ size^b fitted and printed
//! (docs/PERFORMANCE.md, "Scaling"). Noise-free, dimensionless (𝓕 = 60, λ = 0.3, time in T_o,
//! lengths in ℓ), Δt = 5·10⁻⁴ T_o (0.03 ℓ/V_f, the step of scenarios/chain3.toml).
//!
//! * `scaling/chain`: a chain of N microbots joined by N − 1 beams (N = 2 … 64), started as
//!   `bucklebot_scenario::chain_poses` (end microbots tilted 1.2 rad) and settled for 40 steps;
//! * `scaling/bucklebots`: K bucklebots in one walled room (K = 1 … 64), 2.5 ℓ apart on a square
//!   grid, each from the bucklebot release state;
//! * `scaling/discs`: one bucklebot among D movable discs (D = 50 … 5000; radius 0.125 ℓ on a
//!   square grid of pitch 0.5 ℓ, none within 1 ℓ of the bucklebot, in a room that grows with D).
//!
//! Each sample steps from the same settled state (a stepper checkpoint and the state, restored
//! every 10 steps outside the timing), so every size is timed on the same motion; every case has
//! taken at least one step before, so the one-time overlap check of a stepper's first step is
//! not timed. The printed line per group gives criterion's median cost per step at each size
//! (its `estimates.json`; the medians of the timed calls where criterion's files are not found)
//! and two fits: over all sizes, and over the largest half (the asymptotic exponent). The
//! issue's target is b ≤ 1.2 in each.
//! `BUCKLEBOT_SCALING_MAX` caps the sizes (e.g. 16 for a quick look).

use bucklebot_analytic::fit::power_law;
use bucklebot_contact::geometry::{Disc, Segment};
use bucklebot_contact::world::{DiscBody, LengthUnit};
use bucklebot_contact::World;
use bucklebot_microbot::Pose;
use bucklebot_sim::{Anchor, BeamLink, BodyParams, Environment, State, Stepper, StepperConfig, System};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector2;
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::{Duration, Instant};

const FORCE: f64 = 60.0;
const LAMBDA: f64 = 0.3;
const DT: f64 = 5e-4;
/// Steps from the settled state before it is restored.
const BLOCK: u64 = 10;

/// A stepper and its settled state, restored before every block of steps.
struct Case {
    stepper: Stepper,
    state: State,
}

impl Case {
    fn new(system: System, env: Option<Environment>, poses: Vec<Pose>, settle: usize) -> Self {
        let config = if env.is_some() { StepperConfig::for_contact(FORCE) } else { StepperConfig::default() };
        let mut stepper = Stepper::new(system, config, None).expect("stepper");
        if let Some(env) = env {
            stepper = stepper.with_environment(env);
        }
        let mut state = stepper.initial_state(poses).expect("initial state");
        for _ in 0..settle {
            stepper.step(&mut state, DT).expect("settling step");
        }
        Self { stepper, state }
    }

    /// Times `iters` steps (restoring the settled state every [`BLOCK`] steps, untimed).
    fn time(&mut self, iters: u64) -> Duration {
        let checkpoint = self.stepper.checkpoint();
        let mut total = Duration::ZERO;
        let mut done = 0;
        while done < iters {
            let mut state = self.state.clone();
            self.stepper.restore(&checkpoint).expect("restore");
            for _ in 0..BLOCK.min(iters - done) {
                let start = Instant::now();
                self.stepper.step(&mut state, DT).expect("step");
                total += start.elapsed();
                done += 1;
            }
        }
        self.stepper.restore(&checkpoint).expect("restore");
        total
    }
}

/// The release poses of a bucklebot with its centre at `center` (`chain_poses` of two).
fn bucklebot_poses(center: Vector2<f64>) -> Vec<Pose> {
    let poses = bucklebot_scenario::chain_poses(2, LAMBDA, 1.2);
    let mid = 0.5 * (poses[0].position + poses[1].position);
    poses.into_iter().map(|p| Pose { position: p.position - mid + center, angle: p.angle }).collect()
}

/// A square room `[lo, hi]²` of four walls.
fn room(lo: f64, hi: f64) -> World {
    let c = [Vector2::new(lo, lo), Vector2::new(hi, lo), Vector2::new(hi, hi), Vector2::new(lo, hi)];
    World::new(LengthUnit::BeamLength).with_walls((0..4).map(|k| Segment::new(c[k], c[(k + 1) % 4])))
}

fn body() -> BodyParams {
    BodyParams::new(FORCE, LAMBDA)
}

fn chain(n: usize) -> Case {
    let system = System {
        bodies: vec![body(); n],
        beams: (0..n - 1).map(|k| BeamLink { start: Anchor::Body(k), end: Anchor::Body(k + 1) }).collect(),
    };
    Case::new(system, None, bucklebot_scenario::chain_poses(n, LAMBDA, 1.2), 40)
}

fn bucklebots(k: usize) -> Case {
    let cols = (k as f64).sqrt().ceil() as usize;
    let pitch = 2.5;
    let system = System {
        bodies: vec![body(); 2 * k],
        beams: (0..k)
            .map(|j| BeamLink { start: Anchor::Body(2 * j), end: Anchor::Body(2 * j + 1) })
            .collect(),
    };
    let poses = (0..k)
        .flat_map(|j| bucklebot_poses(Vector2::new((j % cols) as f64 * pitch, (j / cols) as f64 * pitch)))
        .collect();
    let world = room(-2.0, (cols - 1) as f64 * pitch + 2.0);
    let env = Environment::for_lambda(world, LAMBDA).expect("environment");
    Case::new(system, Some(env), poses, 1)
}

fn discs(d: usize) -> Case {
    let (pitch, radius) = (0.5, 0.125);
    // A square grid around the origin with the discs within 1 ℓ of it left out: enough rows
    // for d discs.
    let mut side = (d as f64).sqrt().ceil() as i64 + 1;
    let grid = |side: i64| -> Vec<Vector2<f64>> {
        let half = side / 2;
        (-half..side - half)
            .flat_map(|i| (-half..side - half).map(move |j| Vector2::new(i as f64 * pitch, j as f64 * pitch)))
            .filter(|p| p.norm() > 1.0)
            .collect()
    };
    while grid(side).len() < d {
        side += 1;
    }
    let mut world = room(-(side as f64) * pitch * 0.5 - 1.0, (side as f64) * pitch * 0.5 + 1.0);
    world.discs = grid(side)
        .into_iter()
        .take(d)
        .map(|c| DiscBody { disc: Disc::new(c, radius), drag: 0.5, mass: 0.0 })
        .collect();
    let env = Environment::for_lambda(world, LAMBDA).expect("environment");
    Case::new(System::bucklebot(body()), Some(env), bucklebot_poses(Vector2::zeros()), 1)
}

/// The sizes up to `BUCKLEBOT_SCALING_MAX`.
fn sizes(all: &[usize]) -> Vec<usize> {
    let max = std::env::var("BUCKLEBOT_SCALING_MAX").ok().and_then(|v| v.parse().ok()).unwrap_or(usize::MAX);
    all.iter().copied().filter(|&s| s <= max).collect()
}

/// Benchmarks `make(size)` for every size, then prints the medians and the fitted exponents.
fn scaling(c: &mut Criterion, name: &str, unit: &str, all: &[usize], make: fn(usize) -> Case) {
    let per_step: Mutex<BTreeMap<usize, Vec<f64>>> = Mutex::new(BTreeMap::new());
    let mut group = c.benchmark_group(format!("scaling/{name}"));
    group.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for size in sizes(all) {
        let mut case = make(size);
        group.bench_with_input(BenchmarkId::from_parameter(size), &size, |b, &size| {
            b.iter_custom(|iters| {
                let t = case.time(iters);
                per_step.lock().expect("lock").entry(size).or_default().push(t.as_secs_f64() / iters as f64);
                t
            })
        });
    }
    group.finish();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"));
    let criterion_median = |size: usize| -> Option<f64> {
        let path = target.join(format!("criterion/scaling_{name}/{size}/new/estimates.json"));
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
        v["median"]["point_estimate"].as_f64().map(|ns| ns * 1e-9)
    };
    let medians: Vec<(f64, f64)> = per_step
        .into_inner()
        .expect("lock")
        .into_iter()
        .map(|(size, mut samples)| {
            samples.sort_by(f64::total_cmp);
            (size as f64, criterion_median(size).unwrap_or(samples[samples.len() / 2]))
        })
        .collect();
    if medians.is_empty() {
        return; // every size filtered out on the command line
    }
    write_outputs(&target.join("criterion"), name, unit, &medians);
    let fit = |points: &[(f64, f64)]| -> String {
        let (x, y): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
        power_law(&x, &y).map_or_else(|e| format!("({e})"), |(_, b)| format!("{b:.2}"))
    };
    let table: Vec<String> =
        medians.iter().map(|(s, t)| format!("{unit} = {s:.0}: {:.1} µs", t * 1e6)).collect();
    println!("scaling/{name}: cost per step, median: {}", table.join(", "));
    println!(
        "scaling/{name}: exponent b of cost ∝ {unit}^b: {} over all sizes, {} over the largest half (target ≤ 1.2)",
        fit(&medians),
        fit(&medians[(medians.len() / 2).min(medians.len().saturating_sub(2))..])
    );
}

/// Writes `DIR/scaling_<name>.csv` (size, median seconds per step) and `DIR/scaling_<name>.svg`
/// (log–log, with the line of slope 1 through the smallest size for comparison).
fn write_outputs(dir: &std::path::Path, name: &str, unit: &str, medians: &[(f64, f64)]) {
    use plotters::prelude::*;
    let _ = std::fs::create_dir_all(dir);
    let csv: String = std::iter::once(format!("{unit},median_s_per_step\n"))
        .chain(medians.iter().map(|(s, t)| format!("{s},{t:e}\n")))
        .collect();
    let _ = std::fs::write(dir.join(format!("scaling_{name}.csv")), csv);
    let (Some(&(s0, t0)), Some(&(s1, _))) = (medians.first(), medians.last()) else { return };
    let (t_min, t_max) = medians.iter().fold((f64::MAX, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let path = dir.join(format!("scaling_{name}.svg"));
    let drawn = (|| -> Result<(), Box<dyn std::error::Error>> {
        let root = SVGBackend::new(&path, (520, 400)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("scaling/{name}: cost of one step"), ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (s0 * 0.8..s1 * 1.25).log_scale(),
                (t_min * 1e6 * 0.5..t_max * 1e6 * 2.0).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_desc(unit)
            .y_desc("µs per step (median)")
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()?;
        chart
            .draw_series(LineSeries::new(
                medians.iter().map(|&(s, t)| (s, t * 1e6)),
                RGBColor(0, 114, 178).stroke_width(2),
            ))?
            .label("measured")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(0, 114, 178)));
        chart.draw_series(
            medians.iter().map(|&(s, t)| Circle::new((s, t * 1e6), 3, RGBColor(0, 114, 178).filled())),
        )?;
        chart
            .draw_series(LineSeries::new([(s0, t0 * 1e6), (s1, t0 * 1e6 * s1 / s0)], BLACK))?
            .label("linear (slope 1)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
        root.present()?;
        Ok(())
    })();
    if let Err(e) = drawn {
        eprintln!("scaling/{name}: no plot: {e}");
    }
}

fn scaling_chain(c: &mut Criterion) {
    scaling(c, "chain", "N", &[2, 4, 8, 16, 32, 64], chain);
}

fn scaling_bucklebots(c: &mut Criterion) {
    scaling(c, "bucklebots", "K", &[1, 2, 4, 8, 16, 32, 64], bucklebots);
}

fn scaling_discs(c: &mut Criterion) {
    scaling(c, "discs", "D", &[50, 100, 200, 500, 1000, 2000, 5000], discs);
}

criterion_group!(scaling_benches, scaling_chain, scaling_bucklebots, scaling_discs);
criterion_main!(scaling_benches);
