//! Active Brownian dynamics of one microbot: noise increments, free-microbot integrators and the
//! closed forms they are tested against.
//!
//! # Units
//!
//! Everything in this module works in **any consistent unit system**, which the caller picks:
//! SI (metres, seconds, newtons — from [`crate::MicrobotSpec::abp_params`] and
//! [`crate::MicrobotSpec::inertial_params`]), or dimensionless (lengths in the beam length ℓ,
//! time in $T_o$ — [`crate::Groups::abp_overdamped`] — or in $T_i$ —
//! [`crate::Groups::abp_inertial`], [`crate::Groups::inertial_params`]). Parameters and states
//! must all come from the same system; the types do not mix them because they carry none.
//!
//! # The model
//!
//! A microbot with heading $\mathbf e_\parallel = (\cos\psi, \sin\psi)$, translational drag
//! $\gamma$, rotational drag $\Gamma$, mass $M$ and moment of inertia $I$ obeys
//!
//! $$ M\ddot{\mathbf x} + \gamma\dot{\mathbf x} = \gamma V\\,\mathbf e_\parallel + \sqrt{2\gamma^2 D_t}\\,\boldsymbol\xi(t),
//! \qquad I\ddot\psi + \Gamma\dot\psi = \Gamma\omega_b + \sqrt{2\Gamma^2 D_r}\\,\xi_\psi(t), $$
//!
//! with $V$ the free speed (the active force is $F = \gamma V$), $\omega_b$ the bias rate, and
//! $\xi$ unit white noises. Rotational diffusion enters as a **random torque**
//! $\tau_{\rm noise} = \sqrt{2\Gamma^2 D_r}\\,\xi_\psi$. Its amplitude is fixed so that a free
//! microbot has angular diffusion exactly $D_r$: overdamped, $\Gamma\dot\psi = \Gamma\omega_b +
//! \tau_{\rm noise}$ gives $\dot\psi = \omega_b + \sqrt{2D_r}\,\xi_\psi$, whose increment over
//! $\Delta t$ is $\omega_b\Delta t + \sqrt{2D_r\Delta t}\\,N(0,1)$ ([`rotational_increment`]); with
//! inertia, $\dot\psi$ is an Ornstein–Uhlenbeck process whose long-time angular diffusion is again
//! $\sigma^2/(2\Gamma^2) = D_r$, whatever $I$. The translational noise likewise gives exactly
//! $D_t$ ([`translational_increment`]). The coupled stepper adds these increments: over a step,
//! the noise torque impulse is $\Gamma$ × [`rotational_increment`] and the noise force impulse is
//! $\gamma$ × [`translational_increment`] (dimensionless, in $T_o$ units, $\Gamma = \lambda^2/12$
//! and $\gamma = 1$).
//!
//! Overdamped ($M, I \to 0$), a free microbot is the active Brownian particle
//! $\dot{\mathbf x} = V\mathbf e_\parallel + \sqrt{2D_t}\\,\boldsymbol\xi$,
//! $\dot\psi = \omega_b + \sqrt{2D_r}\\,\xi_\psi$, with mean squared displacement
//! ([`msd_closed_form`])
//!
//! $$ \langle|\Delta\mathbf x(t)|^2\rangle = \frac{2V^2}{D_r^2}\left(D_r t - 1 + e^{-D_r t}\right) + 4D_t t, $$
//!
//! ballistic ($V^2t^2$) for $t \ll 1/D_r$ and diffusive with $D_{\rm eff} = V^2/(2D_r) + D_t$ for
//! $t \gg 1/D_r$. Without noise a biased microbot circles counter-clockwise (for $\omega_b > 0$)
//! with radius $V/|\omega_b|$ ([`circle_radius`]).
//!
//! # Random-number budget
//!
//! Every call of [`rotational_increment`] draws exactly one normal deviate and every call of
//! [`translational_increment`] exactly two, even when $D_r$ or $D_t$ is zero; the steppers call
//! them in that order (rotation first). Streams thus stay aligned across parameter changes
//! (runs with and without translational noise share their rotational noise), and the overdamped
//! and inertial steppers consume the same deviates.

use crate::error::{finite, non_negative, positive, MicrobotError, Result};
use crate::noise::NoiseStream;
use crate::state::{MicrobotState, Pose};
use nalgebra::{Complex, Vector2};
use serde::{Deserialize, Serialize};

/// Active-Brownian parameters of one microbot, in the caller's consistent unit system
/// (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AbpParams {
    /// Free speed $V$ (length/time, ≥ 0).
    pub speed: f64,
    /// Rotational diffusion $D_r$ (1/time, ≥ 0).
    pub rot_diffusion: f64,
    /// Bias rate $\omega_b$ (rad/time; positive turns counter-clockwise).
    pub bias_rate: f64,
    /// Translational diffusion $D_t$ (length²/time, ≥ 0).
    pub trans_diffusion: f64,
}

impl AbpParams {
    /// An unbiased microbot with speed $V$ and rotational diffusion $D_r$, without translational
    /// noise.
    pub fn new(speed: f64, rot_diffusion: f64) -> Self {
        Self { speed, rot_diffusion, bias_rate: 0.0, trans_diffusion: 0.0 }
    }

    /// Checks that every field is finite and that `speed`, `rot_diffusion` and
    /// `trans_diffusion` are non-negative.
    pub fn validate(&self) -> Result<()> {
        non_negative("speed", self.speed)?;
        non_negative("rot_diffusion", self.rot_diffusion)?;
        finite("bias_rate", self.bias_rate)?;
        non_negative("trans_diffusion", self.trans_diffusion)?;
        Ok(())
    }
}

/// Mass and drag of one microbot for the inertial form, in the caller's consistent unit system.
///
/// SI: [`crate::MicrobotSpec::inertial_params`] ($M$, $\gamma = F/V_f$, $I = ML^2/12$,
/// $\Gamma = \gamma L^2/12$). Dimensionless in $T_i$ units: [`crate::Groups::inertial_params`]
/// ($1$, $\zeta$, $\lambda^2/12$, $\zeta\lambda^2/12$).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InertialParams {
    /// Mass $M$ (> 0).
    pub mass: f64,
    /// Translational drag $\gamma$ (force·time/length, ≥ 0).
    pub drag: f64,
    /// Moment of inertia $I$ (> 0).
    pub inertia: f64,
    /// Rotational drag $\Gamma$ (moment·time, ≥ 0).
    pub rot_drag: f64,
}

impl InertialParams {
    /// Checks that `mass` and `inertia` are positive and the drags non-negative, all finite.
    pub fn validate(&self) -> Result<()> {
        positive("mass", self.mass)?;
        non_negative("drag", self.drag)?;
        positive("inertia", self.inertia)?;
        non_negative("rot_drag", self.rot_drag)?;
        Ok(())
    }
}

/// The angle increment over `dt` of a free overdamped microbot:
/// $\omega_b\\,\Delta t + \sqrt{2D_r\Delta t}\\,\xi$, $\xi \sim N(0,1)$ (rad).
///
/// This is what the random torque $\sqrt{2\Gamma^2D_r}\\,\xi_\psi(t)$ plus the bias torque
/// $\Gamma\omega_b$ do to $\psi$ when nothing else acts; the torque impulse over the step is
/// $\Gamma$ times this. Draws exactly one normal deviate, even when $D_r = 0$.
pub fn rotational_increment(params: &AbpParams, dt: f64, noise: &mut NoiseStream) -> f64 {
    let xi = noise.standard_normal();
    params.bias_rate * dt + (2.0 * params.rot_diffusion * dt).sqrt() * xi
}

/// The translational noise displacement over `dt`: $\sqrt{2D_t\Delta t}\\,(\xi_x, \xi_y)$ with
/// independent $\xi \sim N(0,1)$ (length).
///
/// The force impulse over the step is $\gamma$ times this. Draws exactly two normal deviates,
/// even when $D_t = 0$.
pub fn translational_increment(params: &AbpParams, dt: f64, noise: &mut NoiseStream) -> Vector2<f64> {
    let (a, b) = noise.normal_pair();
    let s = (2.0 * params.trans_diffusion * dt).sqrt();
    Vector2::new(s * a, s * b)
}

/// $\sin(h)/h$, accurate near 0.
fn sinc(h: f64) -> f64 {
    if h.abs() < 1e-4 {
        let h2 = h * h;
        1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)
    } else {
        libm::sin(h) / h
    }
}

/// The mean of the heading over a step in which $\psi$ goes linearly from `psi0` to
/// `psi0 + dpsi`: $\mathbf e_\parallel(\psi_0 + \Delta\psi/2)\\,\operatorname{sinc}(\Delta\psi/2)$.
fn mean_heading(psi0: f64, dpsi: f64) -> Vector2<f64> {
    let half = 0.5 * dpsi;
    let (s, c) = libm::sincos(psi0 + half);
    let k = sinc(half);
    Vector2::new(k * c, k * s)
}

/// One step of the overdamped free microbot.
///
/// The angle is advanced exactly: $\psi_{n+1} = \psi_n +$ [`rotational_increment`]. The position
/// moves by $V\Delta t$ times the mean heading over the step, taking $\psi$ linear in time between
/// $\psi_n$ and $\psi_{n+1}$ — for a noise-free biased microbot this *is* the exact circular arc,
/// so it circles with radius $V/|\omega_b|$ to round-off at any step — plus
/// [`translational_increment`].
///
/// With rotational noise the scheme is weakly first order: its mean squared displacement exceeds
/// [`msd_closed_form`] by a relative $D_r\Delta t/6$ at one step, rising to $D_r\Delta t/3$ at
/// lags of many steps (the cross-step correlations use
/// $\int_0^1 e^{-D_r\Delta t\\,u^2}du$ for the exact $(1 - e^{-D_r\Delta t})/(D_r\Delta t)$), so
/// always below $D_r\Delta t/2$. The tests check simulations against the exact MSD of this
/// discrete scheme within statistical error, at every lag from one step.
///
/// Parameters are not validated here (hot loop): call [`AbpParams::validate`] once.
pub fn step_overdamped(pose: Pose, params: &AbpParams, dt: f64, noise: &mut NoiseStream) -> Pose {
    let dpsi = rotational_increment(params, dt, noise);
    let dx_noise = translational_increment(params, dt, noise);
    let angle = pose.angle + dpsi;
    // The increment actually applied (after rounding), so that noise-free arcs telescope.
    let applied = angle - pose.angle;
    let position = pose.position + (params.speed * dt) * mean_heading(pose.angle, applied) + dx_noise;
    Pose { position, angle }
}

/// One step of the inertial free microbot (semi-implicit).
///
/// Both velocities are updated implicitly in the drag term, so the step is stable for any drag,
/// mass and `dt` (the velocity memory factor $M/(M + \gamma\Delta t)$ lies in $(0, 1]$):
///
/// $$ I\frac{\omega_{n+1}-\omega_n}{\Delta t} = -\Gamma\omega_{n+1} + \Gamma\frac{\Delta\psi_{\rm noise}}{\Delta t},
/// \qquad \psi_{n+1} = \psi_n + \Delta t\\,\omega_{n+1}, $$
///
/// $$ M\frac{\mathbf v_{n+1}-\mathbf v_n}{\Delta t} = -\gamma\mathbf v_{n+1} + \gamma V\bar{\mathbf e}_\parallel + \gamma\frac{\Delta\mathbf x_{\rm noise}}{\Delta t},
/// \qquad \mathbf x_{n+1} = \mathbf x_n + \Delta t\\,\mathbf v_{n+1}, $$
///
/// where $\Delta\psi_{\rm noise}$ is [`rotational_increment`] (bias included),
/// $\Delta\mathbf x_{\rm noise}$ is [`translational_increment`], $\bar{\mathbf e}_\parallel$ the
/// mean heading between $\psi_n$ and $\psi_{n+1}$, and the propulsion force is $\gamma V$. The noise
/// impulses are those of the torque $\sqrt{2\Gamma^2D_r}\\,\xi$ and force $\sqrt{2\gamma^2D_t}\\,\xi$,
/// so as $M, I \to 0$ (or $\zeta \to \infty$) the step becomes [`step_overdamped`] with the same
/// deviates, and the long-time diffusivities are $D_r$ and $D_t$ at any inertia.
///
/// Parameters are not validated here: call [`AbpParams::validate`] and
/// [`InertialParams::validate`] once.
pub fn step_inertial(
    state: MicrobotState,
    params: &AbpParams,
    inertial: &InertialParams,
    dt: f64,
    noise: &mut NoiseStream,
) -> MicrobotState {
    let dpsi_noise = rotational_increment(params, dt, noise);
    let dx_noise = translational_increment(params, dt, noise);
    let InertialParams { mass, drag, inertia, rot_drag } = *inertial;

    let omega = (inertia * state.angular_velocity + rot_drag * dpsi_noise) / (inertia + rot_drag * dt);
    let angle = state.pose.angle + dt * omega;
    let applied = angle - state.pose.angle;
    let drive = (params.speed * dt) * mean_heading(state.pose.angle, applied) + dx_noise;
    let velocity = (mass * state.velocity + drag * drive) / (mass + drag * dt);
    let position = state.pose.position + dt * velocity;
    MicrobotState { pose: Pose { position, angle }, velocity, angular_velocity: omega }
}

/// Integrates a free overdamped microbot for `steps` steps of `dt` with [`step_overdamped`],
/// returning `(t, pose)` at $t = k\\,\Delta t$ for $k = 0, s, 2s, \dots \le$ `steps`
/// (`s = sample_every`; the initial pose comes first).
///
/// Errors: invalid `params` ([`AbpParams::validate`]), `dt` not finite and positive,
/// `sample_every == 0`.
pub fn simulate_free(
    pose0: Pose,
    params: &AbpParams,
    dt: f64,
    steps: usize,
    sample_every: usize,
    noise: &mut NoiseStream,
) -> Result<Vec<(f64, Pose)>> {
    params.validate()?;
    positive("dt", dt)?;
    finite("pose0.angle", pose0.angle)?;
    finite("pose0.position.x", pose0.position.x)?;
    finite("pose0.position.y", pose0.position.y)?;
    if sample_every == 0 {
        return Err(MicrobotError::InvalidParameter {
            name: "sample_every",
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    let mut out = Vec::with_capacity(steps / sample_every + 1);
    out.push((0.0, pose0));
    let mut pose = pose0;
    for k in 1..=steps {
        pose = step_overdamped(pose, params, dt, noise);
        if k % sample_every == 0 {
            out.push((k as f64 * dt, pose));
        }
    }
    Ok(out)
}

/// $\varphi(z) = (z - 1 + e^{-z})/z^2 = \sum_{k\ge0} (-z)^k/(k+2)!$, accurate for all $z$ with
/// $\operatorname{Re} z \ge 0$ (series near 0, no overflow for large $|z|$).
fn phi(z: Complex<f64>) -> Complex<f64> {
    if z.norm() < 0.5 {
        let mut term = Complex::new(0.5, 0.0); // (−z)^0 / 2!
        let mut sum = term;
        for k in 1..24 {
            term = term * (-z) / f64::from(k + 2);
            sum += term;
        }
        sum
    } else {
        let inv = Complex::new(1.0, 0.0) / z;
        inv * (Complex::new(1.0, 0.0) - (Complex::new(1.0, 0.0) - (-z).exp()) * inv)
    }
}

/// The exact mean squared displacement of a free overdamped active Brownian particle at lag `t`:
///
/// $$ \mathrm{MSD}(t) = \frac{2V^2}{D_r^2}\left(D_r t - 1 + e^{-D_r t}\right) + 4D_t t, $$
///
/// evaluated without cancellation for small $D_r t$ (series), and equal to $V^2t^2 + 4D_t t$ at
/// $D_r = 0$. Units: length² in the caller's system. Returns `NaN` if `t`, `rot_diffusion` or
/// `trans_diffusion` is negative or any argument is not finite.
pub fn msd_closed_form(t: f64, speed: f64, rot_diffusion: f64, trans_diffusion: f64) -> f64 {
    msd_closed_form_biased(t, speed, rot_diffusion, 0.0, trans_diffusion)
}

/// The exact mean squared displacement of a free overdamped active Brownian particle with bias
/// rate $\omega_b$ (a circle swimmer; van Teeffelen & Löwen 2008):
///
/// $$ \mathrm{MSD}(t) = 2V^2\\,\operatorname{Re}\\!\left[\frac{t}{a} - \frac{1 - e^{-at}}{a^2}\right] + 4D_t t,
/// \qquad a = D_r - i\omega_b, $$
///
/// which is [`msd_closed_form`] at $\omega_b = 0$ and the chord $2R^2(1 - \cos\omega_b t)$,
/// $R = V/\omega_b$, at $D_r = 0$. Returns `NaN` on the same invalid inputs as
/// [`msd_closed_form`].
pub fn msd_closed_form_biased(
    t: f64,
    speed: f64,
    rot_diffusion: f64,
    bias_rate: f64,
    trans_diffusion: f64,
) -> f64 {
    let ok = t.is_finite()
        && t >= 0.0
        && speed.is_finite()
        && rot_diffusion.is_finite()
        && rot_diffusion >= 0.0
        && bias_rate.is_finite()
        && trans_diffusion.is_finite()
        && trans_diffusion >= 0.0;
    if !ok {
        return f64::NAN;
    }
    let z = Complex::new(rot_diffusion * t, -bias_rate * t);
    2.0 * speed * speed * t * t * phi(z).re + 4.0 * trans_diffusion * t
}

/// The long-time effective diffusion coefficient,
/// $D_{\rm eff} = \dfrac{V^2 D_r}{2(D_r^2 + \omega_b^2)} + D_t$, so that
/// $\mathrm{MSD} \simeq 4D_{\rm eff}\\,t$ for $t \gg 1/D_r$ (length²/time). A noise-free biased
/// microbot stays on its circle ($D_{\rm eff} = D_t$); a noise-free unbiased one with $V > 0$ is
/// ballistic ($D_{\rm eff} = \infty$).
pub fn effective_diffusion(speed: f64, rot_diffusion: f64, bias_rate: f64, trans_diffusion: f64) -> f64 {
    let rate2 = rot_diffusion * rot_diffusion + bias_rate * bias_rate;
    if rate2 > 0.0 {
        speed * speed * rot_diffusion / (2.0 * rate2) + trans_diffusion
    } else if speed.abs() > 0.0 {
        f64::INFINITY
    } else {
        trans_diffusion
    }
}

/// The radius $R = V/|\omega_b|$ of the circle a noise-free biased microbot runs on (length;
/// infinite when $\omega_b = 0$).
pub fn circle_radius(speed: f64, bias_rate: f64) -> f64 {
    (speed / bias_rate).abs()
}

/// The centre of that circle for a microbot at `pose`:
/// $\mathbf x + (V/\omega_b)(-\sin\psi, \cos\psi)$ — to its left for $\omega_b > 0$
/// (counter-clockwise motion), to its right for $\omega_b < 0$ (non-finite when $\omega_b = 0$).
pub fn circle_center(pose: &Pose, speed: f64, bias_rate: f64) -> Vector2<f64> {
    let r = speed / bias_rate;
    let e = pose.heading();
    pose.position + r * Vector2::new(-e.y, e.x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn phi_series_and_closed_form_agree_at_the_switch() {
        for &(re, im) in &[(0.499, 0.0), (0.3, 0.39), (0.0, 0.4999), (0.2, -0.45)] {
            let z = Complex::new(re, im);
            let direct = (z - 1.0 + (-z).exp()) / (z * z);
            let series = phi(z);
            assert!((direct - series).norm() < 1e-13, "{z}: {direct} vs {series}");
        }
        assert_relative_eq!(phi(Complex::new(0.0, 0.0)).re, 0.5);
        // No overflow far out.
        assert!(phi(Complex::new(1e200, 1e200)).re.is_finite());
    }

    #[test]
    fn msd_limits() {
        // Ballistic, diffusive, D_r = 0, and the noise-free circle (chord²).
        assert_relative_eq!(msd_closed_form(1e-6, 2.0, 1.0, 0.0), 4.0e-12, max_relative = 1e-6);
        assert_relative_eq!(msd_closed_form(3.0, 2.0, 0.0, 0.5), 36.0 + 6.0, max_relative = 1e-15);
        let t = 1e4;
        assert_relative_eq!(msd_closed_form(t, 1.0, 1.0, 0.0), 2.0 * (t - 1.0), max_relative = 1e-12);
        assert_relative_eq!(
            4.0 * effective_diffusion(1.0, 1.0, 0.0, 0.1) * t,
            msd_closed_form(t, 1.0, 1.0, 0.1),
            max_relative = 1e-3
        );
        let (v, w) = (1.5, 0.7);
        for &t in &[0.1, 1.0, 4.0, 9.0] {
            let r = v / w;
            let chord2 = 2.0 * r * r * (1.0 - f64::cos(w * t));
            assert_relative_eq!(msd_closed_form_biased(t, v, 0.0, w, 0.0), chord2, max_relative = 1e-12);
        }
        assert!(effective_diffusion(1.0, 0.0, 0.0, 0.1).is_infinite());
        assert_relative_eq!(effective_diffusion(1.0, 0.0, 2.0, 0.1), 0.1);
        assert_relative_eq!(effective_diffusion(0.0, 0.0, 0.0, 0.1), 0.1);
        assert!(msd_closed_form(-1.0, 1.0, 1.0, 0.0).is_nan());
        assert!(msd_closed_form(1.0, 1.0, -1.0, 0.0).is_nan());
        assert!(msd_closed_form(1.0, f64::NAN, 1.0, 0.0).is_nan());
    }

    #[test]
    fn increments_draw_fixed_counts() {
        let p = AbpParams::new(1.0, 0.0);
        let mut a = NoiseStream::new(3, 1, 0);
        let mut b = NoiseStream::new(3, 1, 0);
        assert!(rotational_increment(&p, 0.1, &mut a).abs() < 1e-300);
        let _ = translational_increment(&p, 0.1, &mut a);
        for _ in 0..3 {
            let _ = b.standard_normal();
        }
        assert_eq!(a.standard_normal().to_bits(), b.standard_normal().to_bits());
    }

    #[test]
    fn validation() {
        assert!(AbpParams::new(1.0, 1.0).validate().is_ok());
        assert!(AbpParams::new(-1.0, 1.0).validate().is_err());
        assert!(AbpParams::new(1.0, f64::NAN).validate().is_err());
        let bad = AbpParams { bias_rate: f64::INFINITY, ..AbpParams::new(1.0, 1.0) };
        assert!(bad.validate().is_err());
        let ip = InertialParams { mass: 1.0, drag: 1.0, inertia: 0.0, rot_drag: 1.0 };
        assert!(ip.validate().is_err());
        let mut s = NoiseStream::new(0, 0, 0);
        let p0 = Pose::new(0.0, 0.0, 0.0);
        assert!(simulate_free(p0, &AbpParams::new(1.0, 1.0), 0.0, 10, 1, &mut s).is_err());
        assert!(simulate_free(p0, &AbpParams::new(1.0, 1.0), 0.1, 10, 0, &mut s).is_err());
        let out = simulate_free(p0, &AbpParams::new(1.0, 1.0), 0.1, 10, 3, &mut s);
        assert_eq!(out.map(|v| v.len()).ok(), Some(4));
    }
}
