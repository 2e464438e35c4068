//! Contact that holds under stress: bucklebots driven through slits into dead ends narrower than themselves,
//! with ten times the paper's rotational noise and long steps, at 𝓕 up to 1000. After every step
//! an independent check (exact orientation tests written here, not the stepper's own guard)
//! finds no crossing of the beam with itself, of the beam with a microbot's core, of two cores,
//! and nothing outside the dead end; and no step fails. A short noisy maze run holds the
//! stepper's targets: no failure, median Newton iterations at most 5, under 1 % split steps.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic on failure

use bucklebot_contact::generate::dead_end;
use bucklebot_contact::geometry::{Segment, Vec2};
use bucklebot_contact::maze::Maze;
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::{
    BodyParams, Environment, NewtonLimits, State, StepTally, Stepper, StepperConfig, System,
};

/// The paper's microbot on the 0.102 mm shim cut for `force`: (body with the paper's noise, λ).
fn bucklebot_body(force: f64) -> BodyParams {
    let b1 = BeamSpec::polyester(0.102e-3, 1.0).unwrap().bending_stiffness();
    let spec = MicrobotSpec::paper();
    let length_m = ((force * b1 / spec.active_force_n).sqrt() * 1e3).round() * 1e-3;
    let beam = BeamSpec::polyester(0.102e-3, length_m).unwrap();
    BodyParams::from_groups(&spec.groups(length_m, beam.bending_stiffness()).unwrap())
}

/// Whether two closed segments share a point (exact orientation tests; collinear overlaps count).
fn cross(p: &Segment, q: &Segment) -> bool {
    let o = |a: Vec2, b: Vec2, c: Vec2| {
        let v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        (v > 0.0) as i32 - (v < 0.0) as i32
    };
    let on = |a: Vec2, b: Vec2, c: Vec2| {
        c.x >= a.x.min(b.x) && c.x <= a.x.max(b.x) && c.y >= a.y.min(b.y) && c.y <= a.y.max(b.y)
    };
    let (d1, d2, d3, d4) = (o(q.a, q.b, p.a), o(q.a, q.b, p.b), o(p.a, p.b, q.a), o(p.a, p.b, q.b));
    (d1 * d2 < 0 && d3 * d4 < 0)
        || (d1 == 0 && on(q.a, q.b, p.a))
        || (d2 == 0 && on(q.a, q.b, p.b))
        || (d3 == 0 && on(p.a, p.b, q.a))
        || (d4 == 0 && on(p.a, p.b, q.b))
}

/// Every independent check of one state; `Err` names what crossed what.
fn check(stepper: &Stepper, state: &State, walls: &[Segment]) -> Result<(), String> {
    let env = stepper.environment().unwrap();
    let system = stepper.system();
    let cores: Vec<Segment> =
        system.bodies.iter().zip(&state.poses).map(|(b, p)| env.capsule(b, p).axis()).collect();
    for (i, a) in cores.iter().enumerate() {
        for (k, b) in cores.iter().enumerate().skip(i + 1) {
            if cross(a, b) {
                return Err(format!("cores {i} and {k} cross"));
            }
        }
        for (w, wall) in walls.iter().enumerate() {
            if cross(a, wall) {
                return Err(format!("core {i} crosses wall {w}"));
            }
        }
    }
    for (b, chain) in stepper.chain_points(state).iter().enumerate() {
        let elements: Vec<Segment> = chain.windows(2).map(|e| Segment::new(e[0], e[1])).collect();
        for (m, e) in elements.iter().enumerate() {
            for (n, f) in elements.iter().enumerate().skip(m + 2) {
                if cross(e, f) {
                    return Err(format!("beam {b} crosses itself (elements {m} and {n})"));
                }
            }
            for (i, core) in cores.iter().enumerate() {
                if cross(e, core) {
                    return Err(format!("beam {b} element {m} crosses microbot {i}"));
                }
            }
            for (w, wall) in walls.iter().enumerate() {
                if cross(e, wall) {
                    return Err(format!("beam {b} element {m} crosses wall {w}"));
                }
            }
        }
    }
    Ok(())
}

/// Bucklebots at 𝓕 ≈ 200 and 1000 with ten times the paper's rotational noise, in a box whose far
/// wall has a slit 0.3 or 0.4 ℓ wide opening on a dead end (their steady width is 0.6–0.7 ℓ,
/// microbots included), at steps of 0.01 ℓ/V_f and the stepper's contact knobs: they are pressed
/// on the slit's wall, folded into the slit or crushed in the dead end, and their beams on their
/// own microbots; nothing ever crosses, nothing leaves the box, no step fails, and at least one
/// of the two noise seeds of each case pressed on the slit's wall or got in (the surface of a microbot or a chain point within 2 contact
/// radii of it, or past it).
///
/// (A dead end whose mouth is open to the side, with no wall across the approach, does not
/// stress the contact: the beam hooks on the two wall ends with the microbots outside the side
/// walls, and the bucklebot stays there.)
///
/// One test per case, so that the cases run on separate test threads.
#[test]
fn crushed_in_a_narrow_dead_end_nothing_crosses() {
    crush(0.3, 200.0, 0..2, -0.8, 1, 1500);
}

/// The 0.3 ℓ dead end at 𝓕 = 1000 (see [`crushed_in_a_narrow_dead_end_nothing_crosses`]).
#[test]
fn crushed_hard_in_a_narrow_dead_end_nothing_crosses() {
    crush(0.3, 1000.0, 0..2, -0.8, 1, 1500);
}

/// The 0.4 ℓ dead end at 𝓕 = 200 (see [`crushed_in_a_narrow_dead_end_nothing_crosses`]).
#[test]
fn crushed_in_a_wider_dead_end_nothing_crosses() {
    crush(0.4, 200.0, 0..2, -0.8, 1, 1500);
}

/// The 0.4 ℓ dead end at 𝓕 = 1000 (see [`crushed_in_a_narrow_dead_end_nothing_crosses`]).
#[test]
fn crushed_hard_in_a_wider_dead_end_nothing_crosses() {
    crush(0.4, 1000.0, 0..2, -0.8, 1, 1500);
}

/// A long test (run with `--ignored`, about 11 min): 𝓕 ≈ 1000 bucklebots started closer to the
/// slit (centre at x = −0.5 ℓ), noise seeds 0–23, in the 0.3 ℓ and the 0.4 ℓ slit, 48 runs of
/// 1500 steps: they fold into the slit, and every step is taken. Until the last resort's
/// held-friction path, 2 of the 48 failed a step at every split on the polar-method noise
/// streams (width 0.4, seeds 16 and 19: the full step refused by the guard or a filter, the
/// splits failing down to Δt·2⁻²⁰, where the Jacobian is singular to the pivot test); each then
/// took one step on that path. On `rand_distr`'s streams one run took one such step (width 0.3,
/// seed 19), and since the dense LU is the crate's own kernel (its round-off differs from
/// faer's) two do: width 0.3, seed 20 (step 1033) and width 0.4, seed 3 (step 386);
/// docs/CONTACT.md, "Known failures". The test runs all 48, names the ones that failed and
/// prints (with `--nocapture`) the ones that took a held-friction step.
#[test]
#[ignore = "long (about 11 min): 48 folded bucklebots at 𝓕 = 1000; the regular tests run width 0.4, seed 3"]
fn long_folded_in_a_slit_at_high_force() {
    let (mut failed, mut runs) = (Vec::new(), 0);
    for width in [0.3, 0.4] {
        for seed in 0..24 {
            runs += 1;
            match std::panic::catch_unwind(|| crush(width, 1000.0, seed..seed + 1, -0.5, 0, 1500)) {
                // The runs that reached the held-friction path (docs/CONTACT.md, "Known failures").
                Ok(held) if held > 0 => eprintln!("width {width}, seed {seed}: {held} held-friction step(s)"),
                Ok(_) => {}
                Err(_) => failed.push(format!("width {width}, seed {seed}")),
            }
        }
    }
    assert!(failed.is_empty(), "{} of {runs} failed: {}", failed.len(), failed.join("; "));
}

/// A fold whose step only the last resort's held-friction path takes (width 0.4, 𝓕 = 1000,
/// seed 3, step 386; docs/CONTACT.md, "Known failures"): its first 400 steps pass, nothing
/// crosses, it presses on the slit, and the held-friction path is what took a step (see
/// [`long_folded_in_a_slit_at_high_force`]).
#[test]
fn folded_in_a_slit_at_high_force_takes_every_step() {
    let held = crush(0.4, 1000.0, 3..4, -0.5, 1, 400);
    assert!(held >= 1, "no step took the held-friction path: this run no longer tests it");
}

/// Bucklebots of free force `force` started on their arch with their centre at x = `start_x`
/// before the slit of `width`, one per noise seed, `steps` steps each: see [`crushed_in_a_narrow_dead_end_nothing_crosses`];
/// at least `min_pressed` of them press on the slit's wall or get in. Returns the steps the
/// held-friction path took over all of them.
fn crush(
    width: f64,
    force: f64,
    seeds: std::ops::Range<u64>,
    start_x: f64,
    min_pressed: usize,
    steps: usize,
) -> usize {
    let quiet = bucklebot_body(force);
    let noisy = BodyParams { rot_diffusion: 10.0 * quiet.rot_diffusion, ..quiet };
    let length = 2.0;
    // The dead end's mouth at x = 0, its closed end at x = length; a box 2 ℓ × 3 ℓ before it,
    // its far wall (x = 0) open on the dead end.
    let (half_box, box_depth) = (1.5, 2.0);
    let mut walls = dead_end(width, length).unwrap();
    for sign in [-1.0, 1.0] {
        walls.push(Segment::new(Vec2::new(0.0, sign * 0.5 * width), Vec2::new(0.0, sign * half_box)));
        walls.push(Segment::new(Vec2::new(0.0, sign * half_box), Vec2::new(-box_depth, sign * half_box)));
    }
    walls.push(Segment::new(Vec2::new(-box_depth, -half_box), Vec2::new(-box_depth, half_box)));
    let env =
        Environment::for_lambda(World::new(LengthUnit::BeamLength).with_walls(walls.clone()), quiet.lambda)
            .unwrap();
    let config = StepperConfig::for_contact(force);
    let placed = settled_bucklebot(quiet, config, 30.0, Vec2::new(start_x, 0.0), 0.0).unwrap();
    let radius = env.beam_radius;
    let (mut pressed, mut held) = (0, 0);
    for seed in seeds {
        let case = format!("width {width}, 𝓕 = {force}, seed {seed}");
        let mut stepper = Stepper::new(System::bucklebot(noisy), config, Some((seed, 0)))
            .unwrap()
            .with_environment(env.clone());
        let mut state = stepper.adopt(placed.clone());
        let dt = 0.01 / force;
        let mut front = f64::NEG_INFINITY;
        for k in 0..steps {
            stepper.step(&mut state, dt).unwrap_or_else(|e| {
                // How hard the steps before this one were: the splits (each a failed attempt
                // redone as two halves) and the iterations of the accepted solves.
                let report = StepTally::of(&stepper).report();
                panic!(
                    "{case}, step {k}: {e} (before it: {} splits over {k} steps, {} accepted solves, \
                     {:.1} Newton iterations per solve; {})",
                    report.split_steps,
                    report.newton_iteration_counts.iter().sum::<u64>(),
                    report.mean_newton_iterations.unwrap_or(f64::NAN),
                    stepper.newton_limits()
                )
            });
            check(&stepper, &state, &walls).unwrap_or_else(|e| panic!("{case}, step {k}: {e}"));
            for p in &state.poses {
                let inside_box = p.position.x > -box_depth && p.position.y.abs() < half_box;
                let inside_dead_end = p.position.x < length && p.position.y.abs() < 0.5 * width;
                assert!(inside_box || inside_dead_end, "{case}, step {k}: left the world: {p:?}");
                let core = env.capsule(&quiet, p);
                front = front.max(core.front().x.max(core.rear().x) + core.radius);
            }
            for chain in stepper.chain_points(&state) {
                front = chain.iter().fold(front, |f, p| f.max(p.x));
            }
        }
        pressed += usize::from(front > -2.0 * radius);
        held += stepper.held_friction_steps();
    }
    assert!(pressed >= min_pressed, "width {width}, 𝓕 = {force}: only {pressed} pressed on the slit's wall");
    held
}

/// The paper's 𝓕 ≈ 160 bucklebot, noisy, in a seeded 4 × 4 perfect maze of 120 mm cells (1.4 of
/// its steady width) for 10 s at the contact figures' step (0.005 ℓ/V_f), four noise seeds: no
/// step fails, the median number of Newton iterations per accepted solve is at most 5, and under
/// 1 % of the steps are split.
#[test]
fn noisy_maze_run_meets_the_step_targets() {
    let body = bucklebot_body(160.0);
    let ell_mm = 119.0;
    let maze = Maze::generate(4, 4, 2026).unwrap();
    let walls = maze.walls(120.0 / ell_mm, Vec2::zeros()).unwrap();
    let env =
        Environment::for_lambda(World::new(LengthUnit::BeamLength).with_walls(walls.clone()), body.lambda)
            .unwrap();
    let config = StepperConfig::for_contact(body.force);
    let start = Vec2::new(60.0, 60.0) / ell_mm;
    let quiet = BodyParams { rot_diffusion: 0.0, ..body };
    let placed = settled_bucklebot(quiet, config, 30.0, start, 0.0).unwrap();
    let t_o = ell_mm * 1e-3 / 0.154 * body.force; // T_o = 𝓕 ℓ/V_f in s
    let dt = 0.005 / body.force;
    let steps = (10.0 / t_o / dt).round() as usize;
    let (mut tally, mut limits) = (StepTally::default(), NewtonLimits::default());
    for seed in 0..4u64 {
        let mut stepper = Stepper::new(System::bucklebot(body), config, Some((seed, 0)))
            .unwrap()
            .with_environment(env.clone());
        let mut state = stepper.adopt(placed.clone());
        for k in 0..steps {
            stepper.step(&mut state, dt).unwrap_or_else(|e| panic!("seed {seed}, step {k}: {e}"));
        }
        check(&stepper, &state, &walls).unwrap();
        tally.merge(&StepTally::of(&stepper));
        limits.merge(&stepper.newton_limits());
    }
    let (median, fraction) = (tally.median_iterations(), tally.split_fraction());
    println!(
        "{} solves, median {median} Newton iterations (mean {:.2}), {} splits ({:.2} %); {limits}",
        tally.steps,
        tally.mean_iterations(),
        tally.bridged,
        100.0 * fraction
    );
    assert!(median <= 5.0, "median Newton iterations {median}");
    assert!(fraction < 0.01, "split fraction {fraction}");
}
