//! Self-propelled microbots (Hexbug Nano) as active Brownian particles: their parameters in SI
//! and the dimensionless groups they form with a beam, seeded reproducible noise streams,
//! free-microbot dynamics, and the mean squared displacement (Xi et al., PNAS 121(45), 2024;
//! conventions in `MODEL.md` §§1, 3, 8).
//!
//! A microbot of length $L$, mass $M$, active force $F$ and free speed $V_f$ (drag
//! $\gamma = F/V_f$, rotational drag $\Gamma = \gamma L^2/12$, inertia $I = ML^2/12$) with centre
//! $\mathbf x$ and heading $\mathbf e_\parallel = (\cos\psi, \sin\psi)$ obeys, when free,
//!
//! $$ M\ddot{\mathbf x} + \gamma\dot{\mathbf x} = F\mathbf e_\parallel + \sqrt{2\gamma^2D_t}\\,\boldsymbol\xi,
//! \qquad I\ddot\psi + \Gamma\dot\psi = \Gamma\omega_b + \sqrt{2\Gamma^2D_r}\\,\xi_\psi. $$
//!
//! Rotational diffusion is a random torque whose amplitude gives a free microbot exactly the
//! angular diffusion $D_r$; $\omega_b$ is an optional bias rate (the microbot then circles with
//! radius $V_f/|\omega_b|$) and $D_t$ optional translational noise. Overdamped, this is the active
//! Brownian particle $\dot{\mathbf x} = V_f\mathbf e_\parallel + \sqrt{2D_t}\\,\boldsymbol\xi$,
//! $\dot\psi = \omega_b + \sqrt{2D_r}\\,\xi_\psi$, with
//!
//! $$ \mathrm{MSD}(t) = \frac{2V_f^2}{D_r^2}\left(D_rt - 1 + e^{-D_rt}\right) + 4D_tt. $$
//!
//! With a beam of length $\ell$ and bending stiffness $B$ the groups are $\mathcal F = F\ell^2/B$,
//! $\lambda = L/\ell$, $\zeta = \gamma/\sqrt{MB/\ell^3}$, and time units $T_o = \gamma\ell^3/B$
//! (in which a free microbot moves at speed exactly $\mathcal F$) and $T_i = \sqrt{M\ell^3/B}$.
//!
//! **Units.** [`MicrobotSpec`] is SI (its fields say which unit); [`Groups`] is dimensionless
//! except its `_s` and beam fields. [`abp`], [`observables`], [`Pose`] and [`MicrobotState`] work
//! in any consistent unit system the caller chooses, SI or dimensionless: take every parameter
//! from the same source ([`MicrobotSpec::abp_params`] for SI, [`Groups::abp_overdamped`] for
//! $\ell$ and $T_o$, [`Groups::abp_inertial`] with [`Groups::inertial_params`] for $\ell$ and
//! $T_i$).
//!
//! | module / type | contents |
//! |---|---|
//! | [`MicrobotSpec`] | SI parameters, [`MicrobotSpec::paper`], `validate`, $\gamma$, $\Gamma$, $I$, [`MicrobotSpec::groups`] |
//! | [`Groups`] | $\mathcal F$, $\lambda$, $\zeta$, $T_o$, $T_i$, scaled $D_r$, $\omega_b$, $D_t$; dimensionless [`abp::AbpParams`] and [`abp::InertialParams`] |
//! | [`Pose`], [`MicrobotState`] | $(\mathbf x, \psi)$ and velocities |
//! | [`noise`] | [`noise::NoiseStream`]: one seeded ChaCha8 stream per `(seed, run, body)` |
//! | [`abp`] | [`abp::rotational_increment`], [`abp::translational_increment`], [`abp::step_overdamped`], [`abp::step_inertial`], [`abp::simulate_free`]; closed forms [`abp::msd_closed_form`], [`abp::msd_closed_form_biased`], [`abp::effective_diffusion`], [`abp::circle_radius`], [`abp::circle_center`] |
//! | [`observables`] | [`observables::msd`] → [`observables::MsdPoint`], [`observables::log_lags`], [`observables::local_exponent`], [`observables::long_time_exponent`], [`observables::fit_circle`] |
//! | [`MicrobotError`] | the crate's error |
//!
//! **Reproducibility.** A trajectory depends only on its parameters and its stream's
//! `(seed, run, body)`: not on the number of threads or the order of runs. The free-microbot
//! kernels use the pure-Rust `libm` for their transcendental functions; the normal deviates are
//! `rand_distr`'s, whose rare wedge and tail cases use the platform's `exp` and `ln` (the
//! [`noise`] module says what that means for other platforms).
//!
//! # Example
//!
//! ```
//! use bucklebot_microbot::abp::{msd_closed_form, simulate_free};
//! use bucklebot_microbot::noise::NoiseStream;
//! use bucklebot_microbot::observables::{log_lags, msd, positions};
//! use bucklebot_microbot::{MicrobotSpec, Pose};
//!
//! // The paper's microbot on a 100 mm beam, 10 mm wide and 0.191 mm thick (E = 2 GPa).
//! let spec = MicrobotSpec::paper();
//! let b = 2e9 * 10e-3 * 0.191e-3_f64.powi(3) / 12.0;
//! let g = spec.groups(0.1, b)?;
//! assert!((g.force - 0.02 * 0.01 / b).abs() < 1e-12 * g.force);
//!
//! // Free microbots in units of ℓ and T_o: speed 𝓕, rotational diffusion D_r·T_o.
//! let p = g.abp_overdamped();
//! let dt = 0.01 / p.rot_diffusion;
//! let runs: Vec<_> = (0..40)
//!     .map(|run| {
//!         let mut noise = NoiseStream::new(42, run, 0);
//!         simulate_free(Pose::new(0.0, 0.0, 0.0), &p, dt, 400, 1, &mut noise).map(|s| positions(&s))
//!     })
//!     .collect::<Result<_, _>>()?;
//!
//! // Their mean squared displacement follows the active-Brownian closed form, within the
//! // statistical error and the scheme's weak error (relative, below D_r·dt/2).
//! for point in msd(&runs, &log_lags(200, 5)) {
//!     let exact = msd_closed_form(point.lag as f64 * dt, p.speed, p.rot_diffusion, 0.0);
//!     let weak = 0.5 * p.rot_diffusion * dt * exact;
//!     assert!((point.msd - exact).abs() < 5.0 * point.stderr + weak);
//! }
//! # Ok::<(), bucklebot_microbot::MicrobotError>(())
//! ```

mod error;
mod spec;
mod state;

pub mod abp;
pub mod noise;
pub mod observables;

pub use error::MicrobotError;
pub use spec::{Groups, MicrobotSpec, PAPER_REORIENTATION_TIME_S};
pub use state::{MicrobotState, Pose};
