//! Contact laws: a smooth penalty for the normal force and regularized Coulomb friction.
//!
//! **Normal law.** With penetration δ (the `depth` of [`crate::geometry::Contact`]), stiffness
//! k and smoothing length s,
//!
//! $$ f_n(\delta) = \begin{cases} 0 & \delta \le 0 \\ k\\,\delta^2/(2s) & 0 < \delta < s \\
//! k\\,(\delta - s/2) & \delta \ge s \end{cases} $$
//!
//! a quadratic-to-linear ramp: continuous with a continuous derivative (C¹), so a Newton solver
//! sees no kink at first touch, and linear (stiffness k) past s. It is the derivative of the
//! energy [`NormalLaw::energy`], so the normal forces of all contacts are conservative and their
//! position Jacobians symmetric.
//!
//! **Choosing k.** A body pressed with force F penetrates by `δ(F) = F/k + s/2` (past the
//! ramp). [`NormalLaw::for_max_force`] picks k so that the largest expected force gives the
//! allowed penetration: `k = F_max / (δ_max − s/2)` with `s = δ_max/10`. At the paper's forces
//! (𝓕 up to ~1000 in units of B/ℓ², MODEL.md §1) a bucklebot pushes a wall with at most its two
//! microbots' drive, `F_max ≈ 2𝓕`; keeping the penetration below 1 % of the microbot width W
//! ([`NormalLaw::for_microbot`]) with W/ℓ ≥ 0.05 (ℓ ≤ 300 mm) gives `δ_max = 5·10⁻⁴ ℓ` and
//! `k ≈ 4·10⁶ B/ℓ³` — the [`Default`].
//!
//! **Friction.** Regularized Coulomb friction along the tangent, with slip speed v_t (the
//! tangential relative velocity of the contact point), coefficient μ and regularization speed
//! v_ε:
//!
//! $$ f_t = -\mu f_n \frac{v_t}{\sqrt{v_t^2 + v_\varepsilon^2}}, \qquad |f_t| < \mu f_n, $$
//!
//! smooth, odd in v_t, viscous with coefficient μ f_n / v_ε for |v_t| ≪ v_ε and within a
//! relative `v_ε²/(2v_t²)` of Coulomb's μ f_n for |v_t| ≫ v_ε. Take v_ε about 10⁻³ of the
//! typical speed (the free speed is 𝓕 in T_o units): small enough to be Coulomb at sliding
//! speeds, large enough that an implicit step resolves the stick regime.
//!
//! The microbot–wall coefficient is a separate parameter ([`FrictionTable::microbot_wall`]):
//! the paper attributes wall following to the extra friction slowing the microbot at the wall
//! (MODEL.md §8). Disc–floor drag is not a contact law: it is the disc's own
//! [`crate::world::DiscBody::drag`].
//!
//! Units: k is a force per length, s and δ lengths, v_ε a speed, all in the caller's single
//! consistent unit system.

use crate::error::{non_negative, positive, Result};
use serde::{Deserialize, Serialize};

/// Ratio of the smoothing length to the allowed penetration used by
/// [`NormalLaw::for_max_force`].
pub const SMOOTHING_FRACTION: f64 = 0.1;

/// Smooth penalty normal law `f_n(δ)` (quadratic for `δ < s`, linear past it; see the module
/// docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NormalLaw {
    /// k: slope of the linear part (force per length).
    pub stiffness: f64,
    /// s: length of the quadratic ramp (> 0).
    pub smoothing: f64,
    /// δ_max: with a limit, a barrier `k (δ − s)²/(δ_max − δ)` is added past s, so that no
    /// finite force presses a contact to δ_max (see [`NormalLaw::with_limit`]). `None`: the law
    /// stays linear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit: Option<f64>,
}

/// Fraction of the barrier's range (s, δ_max) past which [`NormalLaw`] continues linearly with
/// the barrier's slope there (finite everywhere; there the barrier term is ≈ 98 k (δ_max − s)
/// and its slope ≈ 10⁴ k).
pub const BARRIER_CUTOFF: f64 = 0.99;

impl NormalLaw {
    /// A law with stiffness `k > 0` and smoothing `s > 0`.
    pub fn new(stiffness: f64, smoothing: f64) -> Result<Self> {
        positive("normal stiffness", stiffness)?;
        positive("normal smoothing", smoothing)?;
        Ok(Self { stiffness, smoothing, limit: None })
    }

    /// The law with a barrier at depth `limit > s`: past s the force is
    /// `k (δ − s/2) + k (δ − s)²/(δ_max − δ)`, C¹ at s (the barrier term starts with zero value
    /// and slope) and unbounded as δ → δ_max, so a contact can carry any force without reaching
    /// δ_max: e.g. a beam point pinched between a microbot and a wall, or a microbot levered
    /// into a wall by the beam, where the force exceeds what the law was sized for. (Past
    /// [`BARRIER_CUTOFF`] of (s, δ_max) the law continues linearly, finite for any δ.)
    pub fn with_limit(self, limit: f64) -> Result<Self> {
        if !(limit.is_finite() && limit > self.smoothing) {
            return Err(crate::ContactError::InvalidParameter {
                name: "normal law limit",
                value: limit,
                reason: "must be finite and beyond the smoothing length",
            });
        }
        Ok(Self { limit: Some(limit), ..self })
    }

    /// The law under which a force `max_force` penetrates exactly `max_penetration`
    /// (`s = max_penetration / 10`, `k = F/(δ − s/2)`); smaller forces penetrate less.
    pub fn for_max_force(max_force: f64, max_penetration: f64) -> Result<Self> {
        positive("max_force", max_force)?;
        positive("max_penetration", max_penetration)?;
        let s = SMOOTHING_FRACTION * max_penetration;
        Self::new(max_force / (max_penetration - 0.5 * s), s)
    }

    /// [`NormalLaw::for_max_force`] with the allowed penetration a `fraction` of the microbot
    /// `width` (e.g. `fraction = 0.01` for 1 %).
    pub fn for_microbot(max_force: f64, width: f64, fraction: f64) -> Result<Self> {
        positive("width", width)?;
        positive("fraction", fraction)?;
        Self::for_max_force(max_force, fraction * width)
    }

    /// The barrier's range D = δ_max − s and the cutoff x_c = [`BARRIER_CUTOFF`]·D (in x = δ − s).
    #[inline]
    fn barrier(&self) -> Option<(f64, f64)> {
        self.limit.map(|l| {
            let d = l - self.smoothing;
            (d, BARRIER_CUTOFF * d)
        })
    }

    /// The barrier term b(x) = x²/(D − x) and its first two derivatives at x ≥ 0, continued
    /// linearly past the cutoff.
    #[inline]
    fn barrier_terms(d: f64, xc: f64, x: f64) -> (f64, f64) {
        let b = |x: f64| x * x / (d - x);
        let db = |x: f64| x * (2.0 * d - x) / ((d - x) * (d - x));
        if x <= xc {
            (b(x), db(x))
        } else {
            (b(xc) + db(xc) * (x - xc), db(xc))
        }
    }

    /// The normal force `f_n(δ)` (0 for `δ ≤ 0`).
    #[inline]
    pub fn force(&self, depth: f64) -> f64 {
        let (k, s) = (self.stiffness, self.smoothing);
        if depth <= 0.0 {
            0.0
        } else if depth < s {
            0.5 * k * depth * depth / s
        } else {
            let linear = k * (depth - 0.5 * s);
            match self.barrier() {
                None => linear,
                Some((d, xc)) => linear + k * Self::barrier_terms(d, xc, depth - s).0,
            }
        }
    }

    /// `df_n/dδ` (continuous: 0 at δ = 0, k at s, growing past s with a limit).
    #[inline]
    pub fn derivative(&self, depth: f64) -> f64 {
        let (k, s) = (self.stiffness, self.smoothing);
        if depth <= 0.0 {
            0.0
        } else if depth < s {
            k * depth / s
        } else {
            match self.barrier() {
                None => k,
                Some((d, xc)) => k * (1.0 + Self::barrier_terms(d, xc, depth - s).1),
            }
        }
    }

    /// The energy `E(δ) = ∫₀^δ f_n`, whose derivative is [`NormalLaw::force`].
    pub fn energy(&self, depth: f64) -> f64 {
        let (k, s) = (self.stiffness, self.smoothing);
        if depth <= 0.0 {
            0.0
        } else if depth < s {
            k * depth.powi(3) / (6.0 * s)
        } else {
            let linear = k * s * s / 6.0 + 0.5 * k * (depth * depth - s * s) - 0.5 * k * s * (depth - s);
            match self.barrier() {
                None => linear,
                Some((d, xc)) => {
                    // ∫₀ˣ u²/(D − u) du = −x²/2 − D x − D² ln(1 − x/D), then the linear piece.
                    let int = |x: f64| -0.5 * x * x - d * x - d * d * (-x / d).ln_1p();
                    let x = depth - s;
                    let barrier = if x <= xc {
                        int(x)
                    } else {
                        let (b, db) = Self::barrier_terms(d, xc, xc);
                        int(xc) + b * (x - xc) + 0.5 * db * (x - xc) * (x - xc)
                    };
                    linear + k * barrier
                }
            }
        }
    }

    /// The penetration at which the force is `force` (inverse of [`NormalLaw::force`] for
    /// `force ≥ 0`; in the barrier by bisection).
    pub fn penetration(&self, force: f64) -> f64 {
        let (k, s) = (self.stiffness, self.smoothing);
        if force <= 0.0 {
            0.0
        } else if force < 0.5 * k * s {
            (2.0 * s * force / k).sqrt()
        } else if let Some((d, xc)) = self.barrier() {
            let top = s + xc;
            if force >= self.force(top) {
                return top + (force - self.force(top)) / self.derivative(top);
            }
            let (mut lo, mut hi) = (s, top);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if self.force(mid) < force {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-15 * d.max(hi) {
                    break;
                }
            }
            0.5 * (lo + hi)
        } else {
            force / k + 0.5 * s
        }
    }
}

impl Default for NormalLaw {
    /// For the stepper's dimensionless units (lengths in ℓ, forces in B/ℓ²): force 2000 (two
    /// microbots at 𝓕 = 1000) at penetration 5·10⁻⁴ (1 % of W = 15 mm on ℓ = 300 mm).
    fn default() -> Self {
        let s = SMOOTHING_FRACTION * DEFAULT_PENETRATION;
        Self { stiffness: DEFAULT_MAX_FORCE / (DEFAULT_PENETRATION - 0.5 * s), smoothing: s, limit: None }
    }
}

/// Largest force the [`Default`] normal law is sized for (B/ℓ² units).
pub const DEFAULT_MAX_FORCE: f64 = 2000.0;
/// Penetration at [`DEFAULT_MAX_FORCE`] under the default law (ℓ units).
pub const DEFAULT_PENETRATION: f64 = 5e-4;
/// Default regularization speed v_ε (ℓ/T_o units; 10⁻³ of the free speed at 𝓕 = 10).
pub const DEFAULT_SLIP_VELOCITY: f64 = 1e-2;

/// Regularized Coulomb friction `f_t = −μ f_n v_t/√(v_t² + v_ε²)` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Friction {
    /// μ ≥ 0 (0: frictionless).
    pub mu: f64,
    /// v_ε > 0: regularization speed.
    pub slip_velocity: f64,
}

impl Friction {
    /// Friction with coefficient `mu ≥ 0` and regularization speed `slip_velocity > 0`.
    pub fn new(mu: f64, slip_velocity: f64) -> Result<Self> {
        non_negative("friction coefficient", mu)?;
        positive("slip_velocity", slip_velocity)?;
        Ok(Self { mu, slip_velocity })
    }

    /// No friction (μ = 0).
    pub fn frictionless() -> Self {
        Self { mu: 0.0, slip_velocity: 1.0 }
    }

    /// The tangential force for normal force `normal_force` and slip speed `slip`.
    #[inline]
    pub fn force(&self, normal_force: f64, slip: f64) -> f64 {
        -self.mu * normal_force * slip / self.root(slip)
    }

    /// `∂f_t/∂v_t = −μ f_n v_ε² / (v_t² + v_ε²)^{3/2}` (≤ 0: dissipative).
    #[inline]
    pub fn d_slip(&self, normal_force: f64, slip: f64) -> f64 {
        let r = self.root(slip);
        -self.mu * normal_force * self.slip_velocity * self.slip_velocity / (r * r * r)
    }

    /// `∂f_t/∂f_n = −μ v_t / √(v_t² + v_ε²)`.
    #[inline]
    pub fn d_normal(&self, slip: f64) -> f64 {
        -self.mu * slip / self.root(slip)
    }

    #[inline]
    fn root(&self, slip: f64) -> f64 {
        slip.hypot(self.slip_velocity)
    }
}

/// Which two kinds of bodies touch; selects the friction coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PairKind {
    /// A microbot and a wall.
    MicrobotWall,
    /// A microbot and a disc.
    MicrobotDisc,
    /// Two microbots.
    MicrobotMicrobot,
    /// A disc and a wall.
    DiscWall,
    /// Two discs.
    DiscDisc,
    /// The beam and a wall.
    BeamWall,
    /// The beam and a disc.
    BeamDisc,
    /// The beam and itself, or two beams.
    BeamBeam,
    /// The beam and a microbot's body.
    BeamMicrobot,
}

/// Friction coefficients μ (dimensionless) for each pair of body kinds.
///
/// The paper reports none; the defaults are handbook values for the materials (docs/CONTACT.md,
/// "Contact parameters"): the Hexbug's plastic shell on the cast acrylic walls, 0.5 (dry plastics
/// on acrylic 0.2–0.5; the wall's reflection angle β hardly depends on it); plastic on plastic
/// for microbots and the light cylindrical obstacles with each other and with the walls, 0.3 (dry
/// plastics on plastics 0.2–0.4); the polyester shim on anything, 0.2 (polyester 0.13–0.17 against
/// steel, PET film on itself 0.2–0.4: the slipperiest of the materials).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionTable {
    /// Microbot–wall μ.
    pub microbot_wall: f64,
    /// Microbot–disc μ.
    pub microbot_disc: f64,
    /// Microbot–microbot μ.
    pub microbot_microbot: f64,
    /// Disc–wall μ.
    pub disc_wall: f64,
    /// Disc–disc μ.
    pub disc_disc: f64,
    /// Beam–wall μ (polyester on acrylic). Default 0.2.
    pub beam_wall: f64,
    /// Beam–disc μ. Default 0.2.
    pub beam_disc: f64,
    /// Beam–beam μ (a beam pressed on itself, or two beams). Default 0.2.
    pub beam_beam: f64,
    /// Beam–microbot μ (the beam against a microbot's body). Default 0.2.
    pub beam_microbot: f64,
}

impl Default for FrictionTable {
    fn default() -> Self {
        Self {
            microbot_wall: 0.5,
            microbot_disc: 0.3,
            microbot_microbot: 0.3,
            disc_wall: 0.3,
            disc_disc: 0.3,
            beam_wall: 0.2,
            beam_disc: 0.2,
            beam_beam: 0.2,
            beam_microbot: 0.2,
        }
    }
}

impl FrictionTable {
    /// The coefficient for a pair kind.
    pub fn mu(&self, kind: PairKind) -> f64 {
        match kind {
            PairKind::MicrobotWall => self.microbot_wall,
            PairKind::MicrobotDisc => self.microbot_disc,
            PairKind::MicrobotMicrobot => self.microbot_microbot,
            PairKind::DiscWall => self.disc_wall,
            PairKind::DiscDisc => self.disc_disc,
            PairKind::BeamWall => self.beam_wall,
            PairKind::BeamDisc => self.beam_disc,
            PairKind::BeamBeam => self.beam_beam,
            PairKind::BeamMicrobot => self.beam_microbot,
        }
    }

    /// Every coefficient finite and ≥ 0.
    pub fn validate(&self) -> Result<()> {
        non_negative("friction.microbot_wall", self.microbot_wall)?;
        non_negative("friction.microbot_disc", self.microbot_disc)?;
        non_negative("friction.microbot_microbot", self.microbot_microbot)?;
        non_negative("friction.disc_wall", self.disc_wall)?;
        non_negative("friction.disc_disc", self.disc_disc)?;
        non_negative("friction.beam_wall", self.beam_wall)?;
        non_negative("friction.beam_disc", self.beam_disc)?;
        non_negative("friction.beam_beam", self.beam_beam)?;
        non_negative("friction.beam_microbot", self.beam_microbot)?;
        Ok(())
    }
}

/// Everything the contact model needs besides geometry: the normal law, the friction
/// regularization speed and the friction coefficients.
///
/// The [`Default`] is sized for the stepper's dimensionless units (ℓ, B/ℓ², T_o; see
/// [`NormalLaw::default`] and [`DEFAULT_SLIP_VELOCITY`]). A caller working in other units sets
/// `normal` and `slip_velocity` for them ([`NormalLaw::for_microbot`]); the coefficients are
/// dimensionless. World files set only the coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// The normal law, shared by every pair.
    pub normal: NormalLaw,
    /// v_ε, shared by every pair.
    pub slip_velocity: f64,
    /// μ per pair kind.
    pub friction: FrictionTable,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            normal: NormalLaw::default(),
            slip_velocity: DEFAULT_SLIP_VELOCITY,
            friction: FrictionTable::default(),
        }
    }
}

impl ContactParams {
    /// The friction law of a pair kind.
    pub fn friction(&self, kind: PairKind) -> Friction {
        Friction { mu: self.friction.mu(kind), slip_velocity: self.slip_velocity }
    }

    /// Check every number.
    pub fn validate(&self) -> Result<()> {
        let law = NormalLaw::new(self.normal.stiffness, self.normal.smoothing)?;
        if let Some(limit) = self.normal.limit {
            law.with_limit(limit)?;
        }
        positive("slip_velocity", self.slip_velocity)?;
        self.friction.validate()
    }

    /// The same parameters for lengths multiplied by `factor` (a change of length unit with the
    /// force and time units kept): stiffness / factor, smoothing and v_ε × factor.
    pub fn scaled(&self, factor: f64) -> Result<Self> {
        positive("scale factor", factor)?;
        Ok(Self {
            normal: NormalLaw {
                stiffness: self.normal.stiffness / factor,
                smoothing: self.normal.smoothing * factor,
                limit: self.normal.limit.map(|l| l * factor),
            },
            slip_velocity: self.slip_velocity * factor,
            friction: self.friction,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ramp_is_c1_and_integrates_the_energy() -> Result<()> {
        let law = NormalLaw::new(3.0, 0.2)?;
        let s = law.smoothing;
        assert_relative_eq!(law.force(s - 1e-12), law.force(s + 1e-12), epsilon = 1e-9);
        assert_relative_eq!(law.derivative(s - 1e-12), law.derivative(s + 1e-12), epsilon = 1e-9);
        assert!(law.force(0.0).abs() < 1e-300 && law.derivative(0.0).abs() < 1e-300);
        for &d in &[0.05, 0.15, 0.3, 1.0] {
            assert_consistent(&law, d, 1e-6, [1e-7, 1e-7, 1e-12]);
        }
        Ok(())
    }

    /// At depth `d`: the force is the energy's derivative and the stiffness the force's (central
    /// differences of step `h`), and `penetration` inverts the force, to the relative
    /// tolerances `tol` (in that order).
    fn assert_consistent(law: &NormalLaw, d: f64, h: f64, tol: [f64; 3]) {
        let fd = (law.energy(d + h) - law.energy(d - h)) / (2.0 * h);
        assert_relative_eq!(fd, law.force(d), max_relative = tol[0]);
        let fd = (law.force(d + h) - law.force(d - h)) / (2.0 * h);
        assert_relative_eq!(fd, law.derivative(d), max_relative = tol[1]);
        assert_relative_eq!(law.penetration(law.force(d)), d, max_relative = tol[2]);
    }

    /// The barrier: C¹ at s and at the cutoff, its derivative and energy consistent, inverted by
    /// `penetration`, the force unbounded toward the limit (no finite force reaches it before the
    /// cutoff), and the law below s unchanged.
    #[test]
    fn barrier_is_c1_and_blocks_the_limit() -> Result<()> {
        let plain = NormalLaw::new(3.0, 0.2)?;
        let law = plain.with_limit(0.5)?;
        let s = law.smoothing;
        for d in [0.05, 0.15, s] {
            assert_eq!(law.force(d).to_bits(), plain.force(d).to_bits(), "unchanged below s");
        }
        let xc = s + BARRIER_CUTOFF * (0.5 - s);
        for at in [s, xc] {
            assert_relative_eq!(law.force(at - 1e-12), law.force(at + 1e-12), max_relative = 1e-9);
            assert_relative_eq!(law.derivative(at - 1e-12), law.derivative(at + 1e-12), max_relative = 1e-6);
        }
        let mut last = 0.0;
        for &d in &[0.21, 0.3, 0.4, 0.45, 0.49, 0.495, 0.6, 1.0] {
            assert_consistent(&law, d, 1e-7, [1e-6, 1e-5, 1e-10]);
            assert!(law.force(d) > last && law.force(d).is_finite());
            last = law.force(d);
        }
        // Ten times the linear law's force at the limit still sits short of the limit.
        let f = 10.0 * plain.force(0.5);
        assert!(law.penetration(f) < 0.5 && law.penetration(f) > s);
        assert!(law.force(0.499) > 100.0 * plain.force(0.499));
        assert!(plain.with_limit(0.1).is_err() && plain.with_limit(f64::NAN).is_err());
        Ok(())
    }

    #[test]
    fn max_force_helper_bounds_penetration() -> Result<()> {
        // The paper's largest forces on the widest-ℓ microbot: 1 % of W/ℓ = 0.05.
        let law = NormalLaw::for_microbot(2000.0, 0.05, 0.01)?;
        assert_relative_eq!(law.penetration(2000.0), 5e-4, max_relative = 1e-12);
        assert!(law.penetration(1000.0) < 5e-4);
        let d = NormalLaw::default();
        assert_relative_eq!(d.penetration(DEFAULT_MAX_FORCE), DEFAULT_PENETRATION, max_relative = 1e-12);
        assert!(NormalLaw::for_max_force(-1.0, 1.0).is_err());
        Ok(())
    }

    #[test]
    fn friction_is_bounded_odd_and_dissipative() -> Result<()> {
        let f = Friction::new(0.4, 0.01)?;
        for &v in &[-10.0, -0.01, -1e-5, 0.0, 1e-5, 0.01, 10.0] {
            let ft = f.force(2.0, v);
            assert!(ft.abs() < 0.4 * 2.0 + 1e-15);
            assert!(ft * v <= 0.0);
            assert_relative_eq!(f.force(2.0, -v), -ft);
            assert!(f.d_slip(2.0, v) <= 0.0);
            let h = 1e-7;
            let fd = (f.force(2.0, v + h) - f.force(2.0, v - h)) / (2.0 * h);
            assert_relative_eq!(fd, f.d_slip(2.0, v), max_relative = 1e-5, epsilon = 1e-9);
        }
        assert_relative_eq!(f.force(2.0, 100.0), -0.8, max_relative = 1e-8);
        Ok(())
    }
}
