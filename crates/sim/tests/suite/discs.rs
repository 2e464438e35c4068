//! Movable discs in the step: pushed, carried, assembled into clusters, never penetrated deeply
//! and never out of the room.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may panic on failure

use bucklebot_contact::geometry::Disc;
use bucklebot_contact::world::{DiscBody, LengthUnit};
use bucklebot_contact::World;
use bucklebot_microbot::{MicrobotSpec, Pose};
use bucklebot_sim::clusters::{clusters, disc_overlaps};
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::{BodyParams, Environment, Stepper, StepperConfig, System};
use nalgebra::Vector2;

/// Surface gap below which two discs are one cluster (2 mm on the 183 mm beam of the room runs).
const GAP: f64 = 2.0 / 183.0;

/// A single microbot driving head-on into a disc carries it: once in contact both move at
/// 𝓕/(1 + γ_d) (the drive shared between the two drags), the disc stays on the line of travel
/// and the distance between them stays put. (Before the bots saw the discs where their velocity
/// takes them, the pair crept at 0.2 ℓ/T_o instead of 40.)
#[test]
fn a_disc_pushed_straight_by_a_microbot_moves_with_it() {
    let (force, lambda, drag) = (60.0, 0.3, 0.5);
    let mut world = World::new(LengthUnit::BeamLength);
    world.discs.push(DiscBody { disc: Disc::new(Vector2::new(0.5, 0.0), 0.07), drag, mass: 0.0 });
    let env = Environment::for_lambda(world, lambda).unwrap();
    let mut st = Stepper::new(System::single(BodyParams::new(force, lambda)), StepperConfig::default(), None)
        .unwrap()
        .with_environment(env);
    let mut s = st.initial_state(vec![Pose { position: Vector2::zeros(), angle: 0.0 }]).unwrap();
    let dt = 0.001 / force;
    // Contact after a gap of 0.5 − 0.15 − 0.07 = 0.28 ℓ, i.e. at t ≈ 0.28/𝓕.
    // Contact at t ≈ 0.28/𝓕; the push settles over about kΔt/(1 + γ_d) steps (the bots see a
    // disc where its last velocity takes it): 0.45/𝓕 later it is steady.
    st.advance(&mut s, 0.75 / force, dt).unwrap();
    assert!(s.discs[0].x > 0.5 + 1e-3, "the disc was not pushed: {:?}", s.discs[0]);
    let gap0 = s.discs[0].x - s.poses[0].position.x;
    let (x_disc0, t0) = (s.discs[0].x, s.time);
    for _ in 0..20 {
        let until = s.time + 0.01 / force;
        st.advance(&mut s, until, dt).unwrap();
        let v = s.disc_velocities[0];
        assert!((v.x / (force / (1.0 + drag)) - 1.0).abs() < 1e-3, "disc speed {v:?}");
        assert!((s.velocities[0].x - v.x).abs() < 1e-3 * v.x, "microbot {:?} vs disc {v:?}", s.velocities[0]);
        assert!(s.discs[0].y.abs() < 1e-9 && v.y.abs() < 1e-6, "disc left the line: {:?}", s.discs[0]);
        let gap = s.discs[0].x - s.poses[0].position.x;
        assert!((gap - gap0).abs() < 1e-4, "gap {gap} vs {gap0}");
    }
    // Over the whole push it travelled 𝓕/(1 + γ_d) per unit time.
    let mean = (s.discs[0].x - x_disc0) / (s.time - t0);
    assert!((mean / (force / (1.0 + drag)) - 1.0).abs() < 1e-3, "mean disc speed {mean}");
    // Touching but barely penetrating (penetration ≪ W = λ/3).
    assert!(disc_overlaps(&st, &s).disc_microbot < 1e-3);
}

/// The paper's microbots on the thinnest shim at 𝓕 ≈ 380 (ℓ = 183 mm), as in `xtask reproduce
/// fig4cd`.
fn paper_body() -> (BodyParams, bucklebot_microbot::Groups) {
    let b = bucklebot_elastica::beam::YOUNGS_MODULUS_PA
        * bucklebot_elastica::beam::BEAM_WIDTH_M
        * (0.102e-3f64).powi(3)
        / 12.0;
    let groups = MicrobotSpec::paper().groups(0.183, b).unwrap();
    (BodyParams::from_groups(&groups), groups)
}

/// A noisy bucklebot among the 50 discs of `worlds/room_50_discs.toml` for 10 s of physical time
/// (Δt = 5 ms, the contact degree of 𝓕 as in fig4cd, seed fixed): it pushes discs into clusters (N falls
/// below 50 and some disc has moved), and at every step nothing penetrates deeply — every
/// overlap the contact model sees stays below half the beam's contact radius plus its law's
/// design depth (a node carrying the whole push 2𝓕 sinks 0.005 ℓ; bound 0.01 ℓ = 1.8 mm), the
/// beam's chord between nodes sags into a disc by less than 0.012 ℓ (2.2 mm; geometry: a disc
/// between nodes h = 0.065 ℓ apart sags r − √(r² − h²/4) ≈ 0.0084 ℓ) — and no disc leaves the
/// room (its edge at most 0.001 ℓ into a wall).
#[test]
fn a_bucklebot_gathers_discs_without_penetrating_them_or_losing_them() {
    let (body, groups) = paper_body();
    let l_mm = groups.beam_length_m * 1e3;
    let mut world = bucklebot_contact::paper::room_50_discs().unwrap().in_beam_lengths(l_mm).unwrap();
    for d in &mut world.discs {
        d.drag = 0.5;
        d.mass = 0.0;
    }
    let (lo, hi) = (Vector2::zeros(), Vector2::new(600.0, 600.0) / l_mm);
    let env = Environment::for_lambda(world, groups.lambda).unwrap();
    let config = StepperConfig::for_contact(groups.force);
    let settled = settled_bucklebot(body, config, 30.0, 0.5 * (lo + hi), 0.3).unwrap();
    let mut st =
        Stepper::new(System::bucklebot(body), config, Some((7, 0))).unwrap().with_environment(env.clone());
    let mut s = st.adopt(settled);
    let start = s.discs.clone();
    let n0 = clusters(&env.discs(&s), GAP).unwrap().count();
    assert_eq!(n0, 50);
    let dt = 5e-3 / groups.t_overdamped_s;
    let (mut deepest, mut chord, mut outside) = (0.0f64, 0.0f64, f64::MIN);
    for _ in 0..2000 {
        st.step(&mut s, dt).unwrap();
        let o = disc_overlaps(&st, &s);
        deepest = deepest.max(o.max());
        chord = chord.max(o.disc_beam_chord);
        for d in env.discs(&s) {
            let c = d.center;
            let edge = [
                lo.x - (c.x - d.radius),
                c.x + d.radius - hi.x,
                lo.y - (c.y - d.radius),
                c.y + d.radius - hi.y,
            ];
            outside = outside.max(edge.into_iter().fold(f64::MIN, f64::max));
        }
    }
    println!("deepest overlap {deepest:.2e} ℓ, chord {chord:.2e} ℓ, disc edge beyond a wall {outside:.2e} ℓ");
    assert!(deepest < 0.01, "an overlap reached {deepest} ℓ");
    assert!(chord < 0.012, "the beam's chord sagged {chord} ℓ into a disc");
    assert!(outside < 1e-3, "a disc's edge went {outside} ℓ beyond a wall");
    let moved = s.discs.iter().zip(&start).filter(|(a, b)| (*a - *b).norm() > 0.05).count();
    let n = clusters(&env.discs(&s), GAP).unwrap().count();
    println!("after 10 s: N = {n}, {moved} discs moved by more than 0.05 ℓ");
    assert!(moved >= 2, "only {moved} discs were pushed");
    assert!(n < n0, "no cluster formed: N = {n}");
}

/// A disc pressed into a wall deeper than the rigid law's design depth is refused before the
/// first step, named with its wall; the same disc clear of the wall is accepted.
#[test]
fn a_disc_deep_in_a_wall_is_refused_before_the_first_step() {
    use bucklebot_contact::geometry::{Segment, Vec2};
    let lambda = 0.3;
    for (x, deep) in [(0.98, true), (0.9, false)] {
        let wall = Segment::new(Vec2::new(1.0, -1.0), Vec2::new(1.0, 1.0));
        let mut world = World::new(LengthUnit::BeamLength).with_walls(vec![wall]);
        world.discs.push(DiscBody { disc: Disc::new(Vector2::new(x, 0.0), 0.07), drag: 0.5, mass: 0.0 });
        let env = Environment::for_lambda(world, lambda).unwrap();
        let mut st =
            Stepper::new(System::single(BodyParams::new(60.0, lambda)), StepperConfig::default(), None)
                .unwrap()
                .with_environment(env);
        let s = st.initial_state(vec![Pose { position: Vector2::zeros(), angle: 0.0 }]).unwrap();
        match st.check_overlaps(&s) {
            Err(bucklebot_sim::SimError::Overlap { what, with, depth }) if deep => {
                assert_eq!((what.as_str(), with.as_str()), ("disc 0", "wall 0"));
                assert!((depth - 0.05).abs() < 1e-9, "depth {depth}");
            }
            Ok(()) if !deep => {}
            other => panic!("disc at x = {x}: {other:?}"),
        }
    }
}
