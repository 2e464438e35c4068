//! Closed-form results for the bucklebot model: an elastic beam of length $\ell$ and bending
//! stiffness $B$ held between two self-propelled microbots of length $L$ pushing with force $F$
//! (Xi et al., PNAS 121(45), 2024; conventions in `MODEL.md`).
//!
//! Everything here is exact or reduces to a scalar root: Euler loads, the onset of buckling
//! $f_c(\lambda)$, the $\lambda = 0$ steady state (the pinned elastica, in complete elliptic
//! integrals), the smallest passable slit, and log–log power-law fits. There is no discretized
//! beam solver; this crate is the reference the numerical crates are tested against.
//!
//! All quantities are dimensionless: lengths in $\ell$, forces in $B/\ell^2$, angles in
//! radians. The groups are the elasto-active number $\mathcal F = F\ell^2/B$ and the length
//! ratio $\lambda = L/\ell$. The central results:
//!
//! - onset (SI Section E): $\lambda = 2\cot(\sqrt{f_c}/2)/\sqrt{f_c}$, so $f_c(0) = \pi^2$
//!   and $f_c \approx 4/\lambda$ for large $\lambda$ (the paper misprints
//!   $\cot\sqrt{f_c/2}$);
//! - pinned elastica ($\lambda = 0$, MODEL.md §5): $\mathcal F\cos\psi = 4(2j-1)^2K(k)^2$,
//!   $k = \sin(\psi/2)$, width $w = 2E(k)/K(k) - 1$, speed $V/V_f = \sin\psi$, shape
//!   $\sin(\theta/2) = k\\,\operatorname{cd}(2(2j-1)K s\mid k)$;
//! - Euler loads (SI Section F): $\pi^2$, $4\pi^2$, $\pi^2/4$;
//! - slit (SI Section F): $\delta_{\min}/\ell = \pi/\sqrt{\mathcal F}$ (the paper misprints
//!   $\pi^2/\mathcal F$).
//!
//! | module | contents |
//! |---|---|
//! | [`euler`] | [`euler::EndConditions`], [`euler::euler_load`] |
//! | [`onset`] | [`onset::lambda_at_onset`], [`onset::critical_force`], [`onset::critical_force_mode`] |
//! | [`pinned`] | [`pinned::force_from_psi`], [`pinned::psi_from_force`], [`pinned::width_from_psi`], [`pinned::steady`] → [`pinned::PinnedSteady`], [`pinned::theta`] |
//! | [`slit`] | [`slit::min_slit_width`] |
//! | [`fit`] | [`fit::power_law`] |
//! | [`tail`] | [`tail::characteristic`], [`tail::hopf`] → [`tail::TailHopf`]: the straight tail's stability (quasi-static beam) |
//!
//! Fallible functions validate their arguments and return [`AnalyticError`]; they never panic.
//! The few plain-`f64` functions ([`onset::lambda_at_onset`], [`pinned::width_from_psi`])
//! return `NaN` outside their domain.
//!
//! # Example
//!
//! ```
//! use bucklebot_analytic::{onset, pinned, slit};
//!
//! // A point-like bucklebot (λ = 0) first buckles at 𝓕 = π² …
//! let fc = onset::critical_force(0.0)?;
//! assert!((fc - std::f64::consts::PI.powi(2)).abs() < 1e-12);
//!
//! // … and at 𝓕 = 50 it walks at sin ψ of its free speed, narrower than its length.
//! let st = pinned::steady(50.0, 1)?;
//! assert!(st.psi > 1.0 && st.v_over_vf > 0.85 && st.width < 0.7);
//! assert!((pinned::force_from_psi(st.psi, 1)? - 50.0).abs() < 1e-12);
//!
//! // Its shape starts at ψ, crosses zero half way and ends at −ψ.
//! assert!((pinned::theta(st.psi, 1, 1.0)? + st.psi).abs() < 1e-14);
//!
//! // It squeezes through slits down to π/√𝓕.
//! assert!(slit::min_slit_width(50.0)? < st.width);
//! # Ok::<(), bucklebot_analytic::AnalyticError>(())
//! ```

mod error;
mod jacobi;
mod roots;

pub mod euler;
pub mod fit;
pub mod onset;
pub mod pinned;
pub mod slit;
pub mod tail;

pub use error::AnalyticError;
