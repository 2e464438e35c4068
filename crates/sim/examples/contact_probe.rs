//! Probes of the contact step: a single microbot and a bucklebot sent at a wall, a bucklebot at
//! a slit, and the cost of a bucklebot among 50 discs.
//!
//! `cargo run --release -p bucklebot-sim --example contact_probe`

use bucklebot_contact::geometry::Segment;
use bucklebot_contact::World;
use bucklebot_microbot::Pose;
use bucklebot_sim::observables::center_of_mass;
use bucklebot_sim::{BodyParams, Environment, Stepper, StepperConfig, System};
use nalgebra::Vector2;
use std::f64::consts::PI;
use std::time::Instant;

fn wall_world() -> World {
    let mut w = World::new(bucklebot_contact::world::LengthUnit::BeamLength)
        .with_walls([Segment::new(Vector2::new(-20.0, 0.0), Vector2::new(20.0, 0.0))]);
    if let Ok(mu) = std::env::var("BEAM_MU") {
        w.params.friction.beam_wall = mu.parse().unwrap_or(0.0);
    }
    w
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let lambda = 0.3;
    // A single microbot at a wall (y = 0) approaching with α = π/3.
    let force = 60.0;
    let env = Environment::for_lambda(wall_world(), lambda)?;
    let mut st =
        Stepper::new(System::single(BodyParams::new(force, lambda)), StepperConfig::default(), None)?
            .with_environment(env.clone());
    let alpha = PI / 3.0;
    let mut s = st.initial_state(vec![Pose { position: Vector2::new(0.0, -0.5), angle: alpha }])?;
    let dt = 0.02 / force;
    for k in 0..200 {
        st.advance(&mut s, (k + 1) as f64 * 5.0 * dt, dt)?;
        if k % 20 == 0 {
            println!(
                "single t={:.4} x=({:.3},{:.4}) psi={:.3} v=({:.2},{:.2})",
                s.time,
                s.poses[0].position.x,
                s.poses[0].position.y,
                s.poses[0].angle,
                s.velocities[0].x,
                s.velocities[0].y
            );
        }
    }
    // A bucklebot: settle in free space, then send at the wall.
    let sys = System::bucklebot(BodyParams::new(force, lambda));
    let mut bb = Stepper::new(sys.clone(), StepperConfig::default(), None)?.with_environment(env);
    let mut s = bb.initial_state(vec![
        Pose { position: Vector2::new(-0.65, -3.0), angle: 0.1 },
        Pose { position: Vector2::new(0.65, -3.0), angle: PI - 0.1 },
    ])?;
    let t0 = Instant::now();
    let mut touching_since = None;
    for k in 0..4000 {
        let before = s.clone();
        if let Err(e) = bb.advance(&mut s, (k + 1) as f64 * 5.0 * dt, dt) {
            println!("failed: {e}\nstate before: {:?}\nnow: {:?}", before.poses, s.poses);
            println!("theta {:?} n {:?}", s.beams[0].theta, s.beams[0].n);
            return Err(e.into());
        }
        let c = center_of_mass(&s);
        let env = bb.environment().expect("env");
        let touch = (0..2).any(|i| env.touches_wall(&sys.bodies[i], &s.poses[i]));
        if touch && touching_since.is_none() {
            touching_since = Some(s.time);
            println!("bucklebot touches the wall at t={:.3} com=({:.3},{:.3})", s.time, c.x, c.y);
        }
        if k % 100 == 0 {
            println!(
                "bb t={:.3} com=({:.3},{:.3}) psi=({:.2},{:.2}) touch={touch} rej={}",
                s.time,
                c.x,
                c.y,
                s.poses[0].angle,
                s.poses[1].angle,
                bb.contact_rejections()
            );
        }
    }
    println!("bucklebot wall run: {:.2?}, steps {}", t0.elapsed(), bb.steps);
    Ok(())
}
