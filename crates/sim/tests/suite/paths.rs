//! Bucklebots in corridors and dead ends (the paths of Figs. 1 and 4): a bucklebot sent along a
//! corridor stays inside it at every step, at the default step and at a long one ("no
//! tunnelling"), and a noisy bucklebot goes to the closed end of a short dead end and comes back.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic on failure

use bucklebot_contact::generate::{corridor, dead_end};
use bucklebot_contact::geometry::{Segment, Vec2};
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::observables::{beam_shape, center_of_mass};
use bucklebot_sim::{BodyParams, Environment, State, Stepper, StepperConfig, System};

/// The paper's microbot on the 0.102 mm shim cut to 119 mm: 𝓕 ≈ 160, λ ≈ 0.38, with its noise
/// (D_r = 1/1.3 s as D_r T_o).
fn bucklebot_body() -> BodyParams {
    let length_m = 0.119;
    let beam = BeamSpec::polyester(0.102e-3, length_m).unwrap();
    let groups = MicrobotSpec::paper().groups(length_m, beam.bending_stiffness()).unwrap();
    BodyParams::from_groups(&groups)
}

/// Half width W/2 of a corridor along the x axis: every point that must stay inside.
fn check_inside(stepper: &Stepper, state: &State, env: &Environment, half_width: f64, step: usize, dt: f64) {
    let body = stepper.system().bodies[0];
    for (i, pose) in state.poses.iter().enumerate() {
        assert!(
            pose.position.y.abs() < half_width,
            "step {step} (dt {dt}): centre of microbot {i} outside: {pose:?}"
        );
        let c = env.capsule(&body, pose);
        for p in [c.rear(), c.front()] {
            assert!(p.y.abs() < half_width, "step {step} (dt {dt}): core of microbot {i} outside: {p:?}");
        }
        // The surface may press into the wall by the penalty's penetration only (≪ 1e-3 ℓ).
        assert!(
            c.rear().y.abs().max(c.front().y.abs()) + c.radius < half_width + 1e-3,
            "step {step} (dt {dt}): microbot {i} sinks into a wall: {c:?}"
        );
    }
    let com = center_of_mass(state);
    assert!(com.y.abs() < half_width, "step {step} (dt {dt}): centre outside: {com:?}");
    for p in beam_shape(stepper, state, 0, 61) {
        assert!(p.y.abs() < half_width, "step {step} (dt {dt}): beam point s = {} outside: y = {}", p.s, p.y);
    }
}

/// A noisy bucklebot aimed at 0.35 rad into the side of a corridor 1.0 ℓ wide (its steady width
/// is 0.73 ℓ) is followed at every step: no body core, centre or beam point ever leaves the
/// corridor, at the default step 0.02 ℓ/V_f and at 0.25 ℓ/V_f (12.5×: a microbot moves 2 of its
/// widths per step). The long steps do reach the walls (the centres come close to them).
#[test]
fn bucklebot_in_a_corridor_never_leaves_it() {
    let body = bucklebot_body();
    let half_width = 0.5;
    let walls =
        corridor(2.0 * half_width, &[Vec2::new(-1.0, 0.0), Vec2::new(12.0, 0.0)], true, true).unwrap();
    let env =
        Environment::for_lambda(World::new(LengthUnit::BeamLength).with_walls(walls), body.lambda).unwrap();
    let placed = settled_bucklebot(body, StepperConfig::default(), 30.0, Vec2::new(0.2, 0.0), 0.35).unwrap();
    for (travel_per_step, steps) in [(0.02, 250), (0.25, 40)] {
        let dt = travel_per_step / body.force;
        let mut stepper = Stepper::new(System::bucklebot(body), StepperConfig::default(), Some((11, 0)))
            .unwrap()
            .with_environment(env.clone());
        let mut state = stepper.adopt(placed.clone());
        let mut closest = 0.0_f64;
        for k in 0..steps {
            stepper.step(&mut state, dt).unwrap_or_else(|e| panic!("step {k} (dt {dt}): {e}"));
            check_inside(&stepper, &state, &env, half_width, k, dt);
            for pose in &state.poses {
                closest = closest.max(pose.position.y.abs());
            }
        }
        // It pressed against a wall: a microbot centre within a microbot width of it.
        assert!(closest > half_width - 0.5 * body.lambda, "never reached a wall at dt {dt}: |y| ≤ {closest}");
    }
}

/// Whether the beam's centreline (41 points) crosses itself.
fn beam_crosses_itself(stepper: &Stepper, state: &State) -> bool {
    let pts: Vec<Vec2> = beam_shape(stepper, state, 0, 41).iter().map(|p| Vec2::new(p.x, p.y)).collect();
    for i in 0..pts.len() - 1 {
        for j in i + 2..pts.len() - 1 {
            let d = bucklebot_contact::geometry::segment_segment(
                &Segment::new(pts[i], pts[i + 1]),
                &Segment::new(pts[j], pts[j + 1]),
            )
            .distance;
            if d < 1e-12 {
                return true;
            }
        }
    }
    false
}

/// One step, which must succeed and leave the beam's centreline not crossing itself (an
/// independent check of the beam's self-contact).
fn checked_step(stepper: &mut Stepper, state: &mut State, dt: f64) {
    let t = state.time;
    stepper.step(state, dt).unwrap_or_else(|e| panic!("step at t = {t}: {e}"));
    assert!(!beam_crosses_itself(stepper, state), "the beam crosses itself at t = {}", state.time);
}

/// A noisy bucklebot (𝓕 ≈ 160, 0.73 ℓ wide) sent from outside into a dead end 1.2 ℓ wide and 3 ℓ
/// long reaches the closed end (its centre within 1.25 ℓ of it) and is back out of the entrance
/// without wandering (arc length under twice the round trip), for at least two of three noise
/// seeds, at the default step with a world (0.005 ℓ/V_f).
///
/// In a dead end 1.0 ℓ wide the model's bucklebot often does not come back promptly: both
/// microbots end up nose-first in the two corners of the end wall, held there by wall friction
/// (μ = 0.5), until the noise turns it out (docs/CONTACT.md, "Dwell at a closed end"). That is the
/// model's physics at that friction, not a failure of contact, so it is not what this test asks.
#[test]
fn bucklebot_goes_to_the_end_of_a_dead_end_and_comes_back() {
    let body = bucklebot_body();
    let (width, length) = (1.2, 3.0);
    let walls = dead_end(width, length).unwrap();
    let env =
        Environment::for_lambda(World::new(LengthUnit::BeamLength).with_walls(walls), body.lambda).unwrap();
    let placed = settled_bucklebot(body, StepperConfig::default(), 30.0, Vec2::new(-0.45, 0.0), 0.0).unwrap();
    let dt = 0.005 / body.force;
    let cap = 40.0 / body.force; // 40 ℓ/V_f: the round trip is about 6
    let mut back = 0;
    for seed in 0..3 {
        let mut stepper = Stepper::new(System::bucklebot(body), StepperConfig::default(), Some((2024, seed)))
            .unwrap()
            .with_environment(env.clone());
        let mut state = stepper.adopt(placed.clone());
        let (mut entered, mut reached) = (false, false);
        let mut last = center_of_mass(&state);
        let mut inside_arc = 0.0;
        while state.time < cap {
            checked_step(&mut stepper, &mut state, dt);
            let c = center_of_mass(&state);
            if entered {
                inside_arc += (c - last).norm();
            }
            last = c;
            entered |= c.x > 0.0;
            reached |= c.x > length - 1.25;
            assert!(c.y.abs() < 0.5 * width, "seed {seed}: centre left the path: {c:?}");
            if entered && c.x <= 0.0 {
                break;
            }
        }
        let c = center_of_mass(&state);
        if reached && c.x <= 0.0 {
            back += 1;
            // Not wandering: its arc length inside is under twice the round trip of its centre (which
            // turns about 0.4 ℓ short of the end wall); the turn itself adds 1–2 ℓ. A noisy single
            // microbot travels 2.5 round trips on average in the dead end of Fig. 4a.
            let round_trip = 2.0 * (length - 0.4);
            assert!(
                inside_arc < 2.0 * round_trip,
                "seed {seed}: arc {inside_arc} vs round trip {round_trip}"
            );
        }
    }
    assert!(back >= 2, "only {back} of 3 bucklebots came back out of the dead end");
}
