//! Contact in the step: exact static balances and the tunnelling guard.

use bucklebot_contact::geometry::Segment;
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_microbot::Pose;
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::{BodyParams, Environment, SimError, Stepper, StepperConfig, System};
use nalgebra::Vector2;
use std::f64::consts::{FRAC_PI_2, PI};

fn wall_at_zero() -> World {
    World::new(LengthUnit::BeamLength)
        .with_walls([Segment::new(Vector2::new(-1000.0, 0.0), Vector2::new(1000.0, 0.0))])
}

/// A microbot driven head-on into a wall comes to rest where the wall's normal force balances
/// its drive: its front is in by exactly the law's penetration at force 𝓕, it does not turn, and
/// it does not slide.
#[test]
fn microbot_pressed_into_a_wall_rests_at_the_penetration_of_its_force() {
    let (force, lambda) = (100.0, 0.3);
    let env = Environment::for_lambda(wall_at_zero(), lambda).expect("env");
    let mut st = Stepper::new(System::single(BodyParams::new(force, lambda)), StepperConfig::default(), None)
        .expect("stepper")
        .with_environment(env);
    let law = st.environment().expect("env").laws().rigid;
    let mut s =
        st.initial_state(vec![Pose { position: Vector2::new(0.3, -0.5), angle: FRAC_PI_2 }]).expect("s");
    st.advance(&mut s, 0.2, 0.02 / force).expect("advance");
    let expected = -0.5 * lambda + law.penetration(force);
    let p = s.poses[0];
    assert!((p.position.y - expected).abs() < 1e-9, "y = {} vs {expected}", p.position.y);
    assert!((p.position.x - 0.3).abs() < 1e-12 && (p.angle - FRAC_PI_2).abs() < 1e-12);
    assert!(s.velocities[0].norm() < 1e-6);
}

/// Two microbots head-on stop nose to nose. End against end counts two primitives (each core end
/// against the other's core), so each carries 𝓕/2 and the overlap is the penetration at 𝓕/2.
/// That rest is unstable (two pushing rods): round-off grows until they turn and end side by side,
/// parallel, one width apart, travelling together — never through each other.
#[test]
fn two_microbots_head_on_stop_nose_to_nose_then_turn_side_by_side() {
    let (force, lambda) = (50.0, 0.3);
    let env = Environment::for_lambda(World::new(LengthUnit::BeamLength), lambda).expect("env");
    let width = env.microbot_width;
    let body = BodyParams::new(force, lambda);
    let system = System { bodies: vec![body, body], beams: vec![] };
    let mut st = Stepper::new(system, StepperConfig::default(), None).expect("stepper").with_environment(env);
    let law = st.environment().expect("env").laws().rigid;
    let mut s = st
        .initial_state(vec![
            Pose { position: Vector2::new(-0.4, 0.0), angle: 0.0 },
            Pose { position: Vector2::new(0.4, 0.0), angle: PI },
        ])
        .expect("s");
    st.advance(&mut s, 0.02, 0.02 / force).expect("advance");
    let gap = s.poses[1].position.x - s.poses[0].position.x;
    let expected = lambda - law.penetration(0.5 * force);
    assert!((gap - expected).abs() < 1e-9, "centre distance {gap} vs {expected}");
    st.advance(&mut s, 0.2, 0.02 / force).expect("advance");
    let d = s.poses[1].position - s.poses[0].position;
    assert!((d.norm() - width).abs() < 1e-3 * width, "side by side at {d:?}");
    for p in &s.poses {
        assert!((p.angle.sin().abs() - 1.0).abs() < 1e-6, "not parallel to the travel: {p:?}");
    }
}

/// No tunnelling: a fast microbot aimed at a wall with steps far longer than the wall is thin
/// (10 body lengths per step) never ends a step across it: Newton refuses updates that jump a wall
/// (`NewtonSystem::admissible`), and the guard would reject a step that ended across.
#[test]
fn fast_microbot_never_tunnels_through_a_wall() {
    let (force, lambda) = (1000.0, 0.3);
    for noisy in [false, true] {
        let env = Environment::for_lambda(wall_at_zero(), lambda).expect("env");
        let body =
            BodyParams { rot_diffusion: if noisy { 5.0 } else { 0.0 }, ..BodyParams::new(force, lambda) };
        let noise = noisy.then_some((7, 0));
        let mut st = Stepper::new(System::single(body), StepperConfig::default(), noise)
            .expect("stepper")
            .with_environment(env);
        let mut s =
            st.initial_state(vec![Pose { position: Vector2::new(0.0, -0.5), angle: 1.3 }]).expect("s");
        let dt = 3.0 / force;
        let mut closest = f64::NEG_INFINITY;
        for _ in 0..20 {
            if noisy {
                st.step(&mut s, dt).expect("step");
            } else {
                let t = s.time + dt;
                st.advance(&mut s, t, dt).expect("advance");
            }
            let p = s.poses[0];
            assert!(p.position.y < 0.0, "centre crossed the wall: {p:?}");
            closest = closest.max(p.position.y);
        }
        // It did reach the wall (its centre within half a length of it) and stayed on its side.
        assert!(closest > -0.5 * lambda - 1e-3, "never reached the wall: y ≤ {closest} (noisy = {noisy})");
    }
}

/// A settled bucklebot driven into a wall at a steep angle with long steps: no microbot, beam node
/// or centre ever ends a step beyond the wall.
#[test]
fn bucklebot_never_tunnels_through_a_wall() {
    let (force, lambda) = (200.0, 0.3);
    let body = BodyParams::new(force, lambda);
    let state = settled_bucklebot(body, StepperConfig::default(), 30.0, Vector2::new(0.0, -1.0), 1.2)
        .expect("settled");
    let env = Environment::for_lambda(wall_at_zero(), lambda).expect("env");
    let mut st = Stepper::new(System::bucklebot(body), StepperConfig::default(), None)
        .expect("stepper")
        .with_environment(env);
    let mut s = st.adopt(state);
    let dt = 0.5 / force;
    for k in 0..60 {
        let t = s.time + dt;
        match st.advance(&mut s, t, dt) {
            Ok(()) => {}
            Err(e @ SimError::ContactFailed { .. }) => panic!("step {k}: {e}"),
            Err(e) => panic!("step {k}: {e}"),
        }
        for p in &s.poses {
            assert!(p.position.y < 0.0, "a microbot crossed the wall at step {k}");
        }
        for b in 0..s.beams.len() {
            for q in bucklebot_sim::observables::beam_shape(&st, &s, b, 41) {
                assert!(q.y < 0.0, "the beam crossed the wall at step {k}: {q:?}");
            }
        }
    }
}
