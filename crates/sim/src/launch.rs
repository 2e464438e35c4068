//! Launching structures into a world: a bucklebot settled on its steady arch in free space, then
//! placed and aimed (the experiments of Figs. 1, 3 and 4 send steady bucklebots at walls, slits
//! and paths).

use crate::error::SimError;
use crate::observables::{center_of_mass, center_velocity};
use crate::release::release_state;
use crate::stepper::{Stepper, StepperConfig};
use crate::system::{BodyParams, State, System};
use nalgebra::{Rotation2, Vector2};

impl State {
    /// The state rotated by `angle` about `pivot`, then translated by `shift`: poses,
    /// velocities, beam angles (θ + angle) and forces n rotate; discs are left as they are.
    pub fn transformed(&self, pivot: Vector2<f64>, angle: f64, shift: Vector2<f64>) -> State {
        let rot = Rotation2::new(angle);
        let mut out = self.clone();
        for pose in &mut out.poses {
            pose.position = pivot + rot * (pose.position - pivot) + shift;
            pose.angle += angle;
        }
        for v in &mut out.velocities {
            *v = rot * *v;
        }
        for beam in &mut out.beams {
            beam.theta.iter_mut().for_each(|t| *t += angle);
            beam.n = rot * beam.n;
        }
        out
    }
}

impl Stepper {
    /// `state` (e.g. from [`settled_bucklebot`] and [`State::transformed`]) with this stepper's
    /// discs at their world positions, at rest, and the time reset to 0.
    pub fn adopt(&self, mut state: State) -> State {
        let discs: Vec<Vector2<f64>> = self
            .environment()
            .map(|e| e.world().discs.iter().map(|d| d.disc.center).collect())
            .unwrap_or_default();
        state.disc_velocities = vec![Vector2::zeros(); discs.len()];
        state.discs = discs;
        state.time = 0.0;
        state
    }
}

/// A noise-free bucklebot of microbots `body` released from a slightly bent beam and run in free
/// space for `duration` ℓ/V_f (30 suffices from 𝓕 ≈ 15 up), then placed with its centre of mass
/// at `center`, travelling along `heading` (rad). The state's time is 0 and it carries no discs
/// (see [`Stepper::adopt`]).
pub fn settled_bucklebot(
    body: BodyParams,
    config: StepperConfig,
    duration: f64,
    center: Vector2<f64>,
    heading: f64,
) -> Result<State, SimError> {
    if !(body.force.is_finite() && body.force > 0.0) {
        return Err(SimError::InvalidParameter { name: "force", value: body.force, reason: "must be > 0" });
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimError::InvalidParameter { name: "duration", value: duration, reason: "must be > 0" });
    }
    let quiet = BodyParams { rot_diffusion: 0.0, trans_diffusion: 0.0, bias_rate: 0.0, ..body };
    let mut stepper = Stepper::new(System::bucklebot(quiet), config, None)?;
    let mut state = release_state(&mut stepper, 0.02)?;
    let unit = 1.0 / body.force;
    stepper.advance(&mut state, duration * unit, 0.02 * unit)?;
    let v = center_velocity(&state);
    let travel = if v.norm() > 0.0 { v.y.atan2(v.x) } else { std::f64::consts::FRAC_PI_2 };
    let com = center_of_mass(&state);
    let mut out = state.transformed(com, heading - travel, center - com);
    out.time = 0.0;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observables::bending_angle;

    /// A settled bucklebot is placed and aimed as asked, and keeps going that way.
    #[test]
    fn settled_bucklebot_goes_where_it_is_aimed() {
        let body = BodyParams::new(60.0, 0.3);
        let heading = 0.7;
        let center = Vector2::new(2.0, -1.0);
        let state =
            settled_bucklebot(body, StepperConfig::default(), 30.0, center, heading).expect("settled");
        assert!((center_of_mass(&state) - center).norm() < 1e-12);
        let mut stepper =
            Stepper::new(System::bucklebot(body), StepperConfig::default(), None).expect("stepper");
        let mut s = stepper.adopt(state.clone());
        let psi0 = bending_angle(&s);
        stepper.advance(&mut s, 1.0 / 60.0, 0.02 / 60.0).expect("advance");
        let d = center_of_mass(&s) - center;
        assert!((d.y.atan2(d.x) - heading).abs() < 1e-3, "travel direction {}", d.y.atan2(d.x));
        assert!((bending_angle(&s) - psi0).abs() < 1e-4);
    }
}
