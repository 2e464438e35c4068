//! probe
#![allow(clippy::unwrap_used)]
use bucklebot_sim::control::*;
use bucklebot_sim::release::release_state;
use bucklebot_sim::stability::growth_rate;
use bucklebot_sim::{BodyParams, Stepper, StepperConfig, System};
fn main() {
    let mut st =
        Stepper::new(System::bucklebot(BodyParams::new(40.0, 0.3)), StepperConfig::default(), None).unwrap();
    let mut s = release_state(&mut st, 0.02).unwrap();
    println!("sigma0 {}", growth_rate(&st, &s).unwrap());
    let mut dt = 2.5;
    let stats = advance_controlled(&mut st, &mut s, 1.5, 2.5, &StepControl::default(), &mut dt).unwrap();
    println!("{stats:?} psi {}", s.poses[0].angle);
}
