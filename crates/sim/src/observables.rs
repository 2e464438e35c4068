//! Observables computed from states: center of mass, orientation, speed, bending angle, shapes.

use crate::stepper::Stepper;
use crate::system::{Anchor, State};
use nalgebra::Vector2;
use serde::Serialize;
use std::f64::consts::PI;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// Mean of the body positions (the paper tracks the mid-point of the two markers).
pub fn center_of_mass(state: &State) -> Vector2<f64> {
    let n = state.poses.len().max(1) as f64;
    state.poses.iter().map(|p| p.position).sum::<Vector2<f64>>() / n
}

/// Mean of the body velocities over the last step (ℓ/T_o).
pub fn center_velocity(state: &State) -> Vector2<f64> {
    let n = state.velocities.len().max(1) as f64;
    state.velocities.iter().sum::<Vector2<f64>>() / n
}

/// Heading of the structure: the angle of the sum of the bodies' unit headings (for the steady
/// bucklebot, its direction of travel).
pub fn orientation(state: &State) -> f64 {
    let sum: Vector2<f64> = state.poses.iter().map(|p| p.heading()).sum();
    sum.y.atan2(sum.x)
}

/// Bending angle ψ of a two-body bucklebot: the angle between each microbot's heading and the
/// chord x₁ − x₀, averaged over the two ends (ψ₀ − φ and π − (ψ₁ − φ), wrapped). In the steady
/// state both equal the steady ψ of `bucklebot_elastica::steady`.
pub fn bending_angle(state: &State) -> f64 {
    if state.poses.len() < 2 {
        return 0.0;
    }
    let (a, b) = (&state.poses[0], &state.poses[1]);
    let chord = b.position - a.position;
    let phi = chord.y.atan2(chord.x);
    0.5 * (wrap_angle(a.angle - phi) + wrap_angle(PI - (b.angle - phi)))
}

/// One point of a beam centerline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BeamPoint {
    /// Arc length s.
    pub s: f64,
    /// x(s) (ℓ).
    pub x: f64,
    /// y(s) (ℓ).
    pub y: f64,
    /// θ(s).
    pub theta: f64,
}

/// The centerline of beam `b` at `points ≥ 2` equally spaced arc lengths (spectral interpolation).
pub fn beam_shape(stepper: &Stepper, state: &State, b: usize, points: usize) -> Vec<BeamPoint> {
    let cheb = stepper.cheb();
    let theta = &state.beams[b].theta;
    let link = stepper.system().beams[b];
    let start = match link.start {
        Anchor::Body(i) => stepper.system().collar(i, &state.poses[i]),
        Anchor::Fixed { position, .. } => position,
    };
    let tc = cheb.coefficients(theta);
    let cos: Vec<f64> = theta.iter().map(|t| t.cos()).collect();
    let sin: Vec<f64> = theta.iter().map(|t| t.sin()).collect();
    let xc = cheb.antiderivative(&cheb.coefficients(&cos));
    let yc = cheb.antiderivative(&cheb.coefficients(&sin));
    let points = points.max(2);
    (0..points)
        .map(|k| {
            let s = k as f64 / (points - 1) as f64;
            BeamPoint {
                s,
                x: start.x + cheb.eval_coefficients(&xc, s),
                y: start.y + cheb.eval_coefficients(&yc, s),
                theta: cheb.eval_coefficients(&tc, s),
            }
        })
        .collect()
}
