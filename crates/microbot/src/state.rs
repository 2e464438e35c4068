//! Kinematic state of one microbot: pose and velocities.
//!
//! These types carry no unit of their own: they hold whatever consistent unit system the caller
//! works in (SI, or lengths in ℓ and time in $T_o$ or $T_i$), as [`crate::abp`] does.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Where a microbot is and where it points.
///
/// Conventions: `position` is the centre $\mathbf x$ of the body; `angle` is the orientation
/// $\psi$ in radians, measured counter-clockwise from the $+x$ axis, so the heading is
/// $\mathbf e_\parallel = (\cos\psi, \sin\psi)$ (MODEL.md §3). The angle is **not** wrapped to
/// $(-\pi, \pi]$: it is the continuous (unwrapped) orientation, so that its increments are the
/// rotational diffusion and the windings of a circling microbot can be counted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Centre $\mathbf x$ (length unit of the caller).
    pub position: Vector2<f64>,
    /// Orientation $\psi$ (rad, counter-clockwise from $+x$, unwrapped).
    pub angle: f64,
}

impl Pose {
    /// A pose at `(x, y)` with orientation `angle` (rad).
    pub fn new(x: f64, y: f64, angle: f64) -> Self {
        Self { position: Vector2::new(x, y), angle }
    }

    /// The unit heading $\mathbf e_\parallel = (\cos\psi, \sin\psi)$.
    pub fn heading(&self) -> Vector2<f64> {
        let (s, c) = libm::sincos(self.angle);
        Vector2::new(c, s)
    }
}

/// Pose and velocities of one microbot (for the inertial form).
///
/// `velocity` is $\dot{\mathbf x}$ (length per time) and `angular_velocity` is $\dot\psi$
/// (rad per time, positive counter-clockwise), in the caller's unit system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MicrobotState {
    /// Pose $(\mathbf x, \psi)$.
    pub pose: Pose,
    /// Translational velocity $\dot{\mathbf x}$.
    pub velocity: Vector2<f64>,
    /// Angular velocity $\dot\psi$ (rad per time unit).
    pub angular_velocity: f64,
}

impl MicrobotState {
    /// A microbot at rest at `pose`.
    pub fn at_rest(pose: Pose) -> Self {
        Self { pose, velocity: Vector2::zeros(), angular_velocity: 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_is_unit_and_follows_angle() {
        let p = Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let e = p.heading();
        assert!(e.x.abs() < 1e-15 && (e.y - 1.0).abs() < 1e-15);
        let q = Pose::new(0.0, 0.0, 0.3);
        assert!((q.heading().norm() - 1.0).abs() < 1e-15);
        let s = MicrobotState::at_rest(q);
        assert_eq!(s.velocity, Vector2::zeros());
    }
}
