//! The one contact primitive every pair reduces to: a point with a radius against a segment
//! with a radius, each attached to a moving (or fixed) body, with its force and exact Jacobians.
//!
//! Let `p` be a material point of body P and `[a, b]` a material segment of body S, with radii
//! `r_p`, `r_s`. With `t ∈ [0, 1]` the closest parameter, `Δ = p − a − t(b − a)`, `d = |Δ|`,
//! the normal is `n = Δ/d` and the penetration `δ = r_p + r_s − d`. The contact stores the
//! energy `E = Φ(δ)` with `Φ' = f_n` (the [`crate::law::NormalLaw`]), so the generalized normal
//! force on the coordinates `q` of both bodies is
//!
//! $$ F_n = -\partial_q E = f_n(\delta)\\,\nabla_q d, \qquad
//!    \partial_q F_n = -f_n'(\delta)\\,\nabla_q d\\,\nabla_q d^{\mathsf T} + f_n(\delta)\\,\nabla^2_q d , $$
//!
//! with `∇d` from the envelope theorem (`t` frozen) and `∇²d` by eliminating `t` when it is
//! interior (`∇²d = g_zz − g_zt g_ztᵀ/g_tt`), plus the second-order terms of rigid rotation.
//! Friction acts at the contact point `c` (midway between the surfaces) against the tangential
//! relative velocity `v_t = τ·(v_P(c) − v_S(c))`, `τ = perp(n)`: `F_t = f_t(f_n, v_t) w` with
//! `w = Gᵀτ` the map of the contact point's velocity. Its Jacobians in positions (through `f_n`,
//! `τ`, `c` and `t`) and velocities (`∂f_t/∂v_t · w wᵀ`) are exact as well.
//!
//! Coordinates use a fixed 7-slot layout ([`ContactLoad`]): slots 0–2 for body P
//! (`x, y, ψ`), slots 3–6 for body S (`x, y, ψ` of a rigid body or a disc, or the two beam nodes
//! `a_x, a_y, b_x, b_y`). Slots a body does not have stay zero.

use crate::geometry::{perp, Contact, Vec2};
use crate::law::{Friction, NormalLaw};
use nalgebra::{Matrix2, SMatrix, SVector};

/// A 7-vector in the [`ContactLoad`] slot layout.
pub type Vector7 = SVector<f64, 7>;
/// A 7×7 matrix in the [`ContactLoad`] slot layout.
pub type Matrix7 = SMatrix<f64, 7, 7>;
type Vector6 = SVector<f64, 6>;
type Matrix6 = SMatrix<f64, 6, 6>;
type Matrix2x6 = SMatrix<f64, 2, 6>;
type Matrix2x7 = SMatrix<f64, 2, 7>;
type Matrix6x7 = SMatrix<f64, 6, 7>;

/// Relative core distance below which the normal is undefined (cores touching).
const CORE_TOUCH: f64 = 1e-12;

/// How the point side (body P) of a primitive moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointSide {
    /// A fixed point (a wall's end): no coordinates.
    Fixed,
    /// A translating point (a disc centre, a beam node): slots 0–1 are the point itself.
    Point {
        /// Its velocity.
        velocity: Vec2,
    },
    /// A material point of a rigid body: slots 0–2 are the body's `x, y, ψ`.
    Rigid {
        /// The body's centre (the reference point of its coordinates and torque).
        center: Vec2,
        /// Velocity of the centre.
        velocity: Vec2,
        /// ψ̇.
        angular_velocity: f64,
    },
}

/// How the segment side (body S) of a primitive moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentSide {
    /// A fixed wall: no coordinates.
    Fixed,
    /// A translating point `a = b` (a disc centre): slots 3–4.
    Point {
        /// Its velocity.
        velocity: Vec2,
    },
    /// A material segment of a rigid body (a capsule's core): slots 3–5 are its `x, y, ψ`.
    Rigid {
        /// The body's centre.
        center: Vec2,
        /// Velocity of the centre.
        velocity: Vec2,
        /// ψ̇.
        angular_velocity: f64,
    },
    /// A beam element between two nodes: `a` in slots 3–4, `b` in slots 5–6.
    Nodes {
        /// Velocity of node `a`.
        velocity_a: Vec2,
        /// Velocity of node `b`.
        velocity_b: Vec2,
    },
}

/// One evaluated contact primitive: geometry, scalar forces, and the generalized force with its
/// Jacobians in the 7-slot layout.
///
/// Slots: 0, 1, 2 = body P's `x, y, ψ` (the point's body); 3, 4, 5 = body S's `x, y, ψ` (the
/// segment's body), or, for a beam element, 3, 4 = node `a` and 5, 6 = node `b`. Torques are
/// about each rigid body's centre. `d_position = ∂force/∂q`, `d_velocity = ∂force/∂q̇` (note the
/// sign: these are derivatives of the force, not stiffness matrices `K = −∂F/∂q`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLoad {
    /// Normal (from S toward P), penetration and contact point.
    pub contact: Contact,
    /// Closest parameter on the segment.
    pub t: f64,
    /// f_n ≥ 0 (magnitude of the push along the normal).
    pub normal_force: f64,
    /// f_t: friction on P along `τ = perp(normal)` (S gets the opposite).
    pub friction_force: f64,
    /// v_t: tangential velocity of P relative to S at the contact point, along τ.
    pub slip: f64,
    /// Generalized force on both bodies.
    pub force: Vector7,
    /// `∂force/∂q`.
    pub d_position: Matrix7,
    /// `∂force/∂q̇`.
    pub d_velocity: Matrix7,
}

/// Rotation by +90° as a matrix (`rp · v = perp(v)`).
fn rp() -> Matrix2<f64> {
    Matrix2::new(0.0, -1.0, 1.0, 0.0)
}

/// Evaluate the primitive: the point `p` (radius `r_p`) of body P against the segment `[a, b]`
/// (radius `r_s`) of body S; `None` when they do not overlap (`δ ≤ 0`, no force). The
/// building block of every function in [`crate::loads`]; use it directly for pairs they do not
/// cover (e.g. another bucklebot's beam against a microbot).
#[allow(clippy::too_many_arguments)]
pub fn point_segment_load(
    p: Vec2,
    r_p: f64,
    side_p: PointSide,
    a: Vec2,
    b: Vec2,
    r_s: f64,
    side_s: SegmentSide,
    law: &NormalLaw,
    friction: &Friction,
) -> Option<ContactLoad> {
    load(p, r_p, side_p, a, b, r_s, side_s, law, friction, None)
}

/// [`point_segment_load`] with friction evaluated at a given slip velocity `held_slip` instead of
/// the contact's own: `f_t = f_t(f_n, held_slip)`, which depends on the coordinates through
/// `f_n` and the direction `w` only, so `d_velocity` is zero (friction explicit in velocity,
/// implicit in the normal force and the geometry). `slip` still reports the contact's own.
///
/// A solve whose regularized friction is too steep for Newton (a sliding contact thrown across
/// the stick zone at every update) becomes smooth: friction can no longer reverse within it.
#[allow(clippy::too_many_arguments)]
pub fn point_segment_load_held(
    p: Vec2,
    r_p: f64,
    side_p: PointSide,
    a: Vec2,
    b: Vec2,
    r_s: f64,
    side_s: SegmentSide,
    law: &NormalLaw,
    friction: &Friction,
    held_slip: f64,
) -> Option<ContactLoad> {
    load(p, r_p, side_p, a, b, r_s, side_s, law, friction, Some(held_slip))
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn load(
    p: Vec2,
    r_p: f64,
    side_p: PointSide,
    a: Vec2,
    b: Vec2,
    r_s: f64,
    side_s: SegmentSide,
    law: &NormalLaw,
    friction: &Friction,
    held_slip: Option<f64>,
) -> Option<ContactLoad> {
    let geo = Proximity::of(p, r_p, a, b, r_s)?;
    let maps = BodyMaps::of(side_p, side_s, p, a, b, geo.point, geo.t);
    let (t, n, depth) = (geo.t, geo.n, geo.depth);

    let gq: Vector7 = maps.jz.transpose() * geo.gz;
    let mut hq: Matrix7 = maps.jz.transpose() * geo.hz * maps.jz;
    for &(row, slot, arm) in &maps.rot[..maps.nrot] {
        hq[(slot, slot)] -= geo.gz.fixed_rows::<2>(row).dot(&arm);
    }
    let dndq: Matrix2x7 = geo.dndz * maps.jz;
    let dcdq: Matrix2x7 = geo.dcdz * maps.jz;
    let dtdq: Vector7 = maps.jz.transpose() * geo.dtdz;

    let f_n = law.force(depth);
    let df_n = law.derivative(depth);
    let mut force = f_n * gq;
    let mut d_position = -df_n * gq * gq.transpose() + f_n * hq;
    let mut d_velocity = Matrix7::zeros();

    let tau = perp(n);
    let v_rel = maps.g * maps.qdot;
    let slip = tau.dot(&v_rel);
    let mut f_t = 0.0;
    if friction.mu > 0.0 {
        let u = held_slip.unwrap_or(slip);
        f_t = friction.force(f_n, u);
        let dft_dfn = friction.d_normal(u);
        let w: Vector7 = maps.g.transpose() * tau;
        let dtau: Matrix2x7 = rp() * dndq;
        let (dv, dw) = slip_derivatives(side_p, side_s, &maps, n, tau, dtau, dcdq, dtdq);
        force += f_t * w;
        if held_slip.is_some() {
            let dftdq: Vector7 = dft_dfn * (-df_n * gq);
            d_position += w * dftdq.transpose() + f_t * dw;
        } else {
            let dft_du = friction.d_slip(f_n, slip);
            let dudq: Vector7 = dtau.transpose() * v_rel + dv.transpose() * tau;
            let dftdq: Vector7 = dft_dfn * (-df_n * gq) + dft_du * dudq;
            d_position += w * dftdq.transpose() + f_t * dw;
            d_velocity = dft_du * w * w.transpose();
        }
    }

    Some(ContactLoad {
        contact: Contact { normal: n, depth, point: geo.point },
        t,
        normal_force: f_n,
        friction_force: f_t,
        slip,
        force,
        d_position,
        d_velocity,
    })
}

/// The closest points of a point and a segment that overlap, and their derivatives in the
/// stacked coordinates z = (p, a, b) with the segment parameter t eliminated: the distance's
/// gradient (gz = Cᵀn), its Hessian (hz), dt/dz, dn/dz and the contact point's dc/dz.
struct Proximity {
    t: f64,
    n: Vec2,
    depth: f64,
    point: Vec2,
    gz: Vector6,
    hz: Matrix6,
    dtdz: Vector6,
    dndz: Matrix2x6,
    dcdz: Matrix2x6,
}

impl Proximity {
    /// `None` if the shapes do not overlap (or the depth is NaN).
    #[inline]
    fn of(p: Vec2, r_p: f64, a: Vec2, b: Vec2, r_s: f64) -> Option<Self> {
        let l = b - a;
        let ll = l.norm_squared();
        let (t, interior) = if ll > 0.0 {
            let t = (p - a).dot(&l) / ll;
            if t <= 0.0 {
                (0.0, false)
            } else if t >= 1.0 {
                (1.0, false)
            } else {
                (t, true)
            }
        } else {
            (0.0, false)
        };
        let delta = p - a - t * l;
        let d = delta.norm();
        let depth = r_p + r_s - d;
        if depth <= 0.0 || depth.is_nan() {
            return None;
        }
        let scale = p.amax().max(a.amax()).max(b.amax()).max(r_p + r_s);
        let degenerate = d <= CORE_TOUCH * scale;
        let n = if !degenerate {
            delta / d
        } else if ll > 0.0 {
            perp(l) / ll.sqrt()
        } else {
            Vec2::x()
        };

        // Δ_z for z = (p, a, b) with t frozen: C = [I, −(1−t)I, −tI].
        let mut cz = Matrix2x6::zeros();
        cz.fixed_view_mut::<2, 2>(0, 0).copy_from(&Matrix2::identity());
        cz.fixed_view_mut::<2, 2>(0, 2).copy_from(&(-(1.0 - t) * Matrix2::identity()));
        cz.fixed_view_mut::<2, 2>(0, 4).copy_from(&(-t * Matrix2::identity()));
        let gz: Vector6 = cz.transpose() * n;

        let mut hz = Matrix6::zeros();
        let mut dtdz = Vector6::zeros();
        let mut dndz = Matrix2x6::zeros();
        if !degenerate {
            let pm = Matrix2::identity() - n * n.transpose();
            hz = cz.transpose() * pm * cz / d;
            if interior {
                let mut gzt: Vector6 = -(cz.transpose() * (pm * l)) / d;
                {
                    let mut v = gzt.fixed_rows_mut::<2>(2);
                    v += n;
                }
                {
                    let mut v = gzt.fixed_rows_mut::<2>(4);
                    v -= n;
                }
                let gtt = l.dot(&(pm * l)) / d;
                if gtt > 0.0 {
                    hz -= gzt * gzt.transpose() / gtt;
                    dtdz = -gzt / gtt;
                }
            }
            let dmat = cz - l * dtdz.transpose();
            dndz = pm * dmat / d;
        }
        let dmat = cz - l * dtdz.transpose();
        let point = p - 0.5 * delta + 0.5 * (r_s - r_p) * n;
        let mut dcdz = -0.5 * dmat + 0.5 * (r_s - r_p) * dndz;
        {
            let mut v = dcdz.fixed_view_mut::<2, 2>(0, 0);
            v += Matrix2::identity();
        }
        Some(Self { t, n, depth, point, gz, hz, dtdz, dndz, dcdz })
    }
}

/// The chain rule from z = (p, a, b) to the bodies' coordinates q (7 slots: the point side's
/// x, y, angle, then the segment side's four), with the second-order rotation terms (row of z,
/// slot, arm), the sides' velocities q̇, the relative velocity's map g (v_rel = g q̇) and the
/// contact point's rigid maps e_p, e_s.
struct BodyMaps {
    jz: Matrix6x7,
    rot: [(usize, usize, Vec2); 3],
    nrot: usize,
    qdot: Vector7,
    g: Matrix2x7,
    e_p: Matrix2x7,
    e_s: Matrix2x7,
}

impl BodyMaps {
    #[inline]
    fn of(side_p: PointSide, side_s: SegmentSide, p: Vec2, a: Vec2, b: Vec2, point: Vec2, t: f64) -> Self {
        let mut m = Self {
            jz: Matrix6x7::zeros(),
            rot: [(0, 0, Vec2::zeros()); 3],
            nrot: 0,
            qdot: Vector7::zeros(),
            g: Matrix2x7::zeros(),
            e_p: Matrix2x7::zeros(),
            e_s: Matrix2x7::zeros(),
        };
        let eye = Matrix2::identity();
        match side_p {
            PointSide::Fixed => {}
            PointSide::Point { velocity } => {
                m.jz.fixed_view_mut::<2, 2>(0, 0).copy_from(&eye);
                m.g.fixed_view_mut::<2, 2>(0, 0).copy_from(&eye);
                m.qdot.fixed_rows_mut::<2>(0).copy_from(&velocity);
            }
            PointSide::Rigid { center, velocity, angular_velocity } => {
                m.jz.fixed_view_mut::<2, 2>(0, 0).copy_from(&eye);
                m.jz.fixed_view_mut::<2, 1>(0, 2).copy_from(&perp(p - center));
                m.rot[m.nrot] = (0, 2, p - center);
                m.nrot += 1;
                m.g.fixed_view_mut::<2, 2>(0, 0).copy_from(&eye);
                m.g.fixed_view_mut::<2, 1>(0, 2).copy_from(&perp(point - center));
                m.e_p.fixed_view_mut::<2, 2>(0, 0).copy_from(&eye);
                m.qdot.fixed_rows_mut::<2>(0).copy_from(&velocity);
                m.qdot[2] = angular_velocity;
            }
        }
        match side_s {
            SegmentSide::Fixed => {}
            SegmentSide::Point { velocity } => {
                m.jz.fixed_view_mut::<2, 2>(2, 3).copy_from(&eye);
                m.jz.fixed_view_mut::<2, 2>(4, 3).copy_from(&eye);
                m.g.fixed_view_mut::<2, 2>(0, 3).copy_from(&(-eye));
                m.qdot.fixed_rows_mut::<2>(3).copy_from(&velocity);
            }
            SegmentSide::Rigid { center, velocity, angular_velocity } => {
                m.jz.fixed_view_mut::<2, 2>(2, 3).copy_from(&eye);
                m.jz.fixed_view_mut::<2, 1>(2, 5).copy_from(&perp(a - center));
                m.jz.fixed_view_mut::<2, 2>(4, 3).copy_from(&eye);
                m.jz.fixed_view_mut::<2, 1>(4, 5).copy_from(&perp(b - center));
                m.rot[m.nrot] = (2, 5, a - center);
                m.rot[m.nrot + 1] = (4, 5, b - center);
                m.nrot += 2;
                m.g.fixed_view_mut::<2, 2>(0, 3).copy_from(&(-eye));
                m.g.fixed_view_mut::<2, 1>(0, 5).copy_from(&(-perp(point - center)));
                m.e_s.fixed_view_mut::<2, 2>(0, 3).copy_from(&eye);
                m.qdot.fixed_rows_mut::<2>(3).copy_from(&velocity);
                m.qdot[5] = angular_velocity;
            }
            SegmentSide::Nodes { velocity_a, velocity_b } => {
                m.jz.fixed_view_mut::<2, 2>(2, 3).copy_from(&eye);
                m.jz.fixed_view_mut::<2, 2>(4, 5).copy_from(&eye);
                m.g.fixed_view_mut::<2, 2>(0, 3).copy_from(&(-(1.0 - t) * eye));
                m.g.fixed_view_mut::<2, 2>(0, 5).copy_from(&(-t * eye));
                m.qdot.fixed_rows_mut::<2>(3).copy_from(&velocity_a);
                m.qdot.fixed_rows_mut::<2>(5).copy_from(&velocity_b);
            }
        }
        m
    }
}

/// The slip's derivatives beyond dτ/dq · v_rel: (dv, dw), with dv the change of v_rel through
/// the sides' motions (dv/dq, 2 × 7) and dw the change of w = gᵀτ (7 × 7).
#[allow(clippy::too_many_arguments)] // the pieces of one kernel's friction terms
#[inline]
fn slip_derivatives(
    side_p: PointSide,
    side_s: SegmentSide,
    maps: &BodyMaps,
    n: Vec2,
    tau: Vec2,
    dtau: Matrix2x7,
    dcdq: Matrix2x7,
    dtdq: Vector7,
) -> (Matrix2x7, Matrix7) {
    let mut dv = Matrix2x7::zeros();
    let mut dw: Matrix7 = maps.g.transpose() * dtau;
    // τᵀ·rp = nᵀ.
    if let PointSide::Rigid { angular_velocity, .. } = side_p {
        let m = dcdq - maps.e_p;
        dv += angular_velocity * rp() * m;
        let extra = n.transpose() * m;
        let mut r = dw.row_mut(2);
        r += extra;
    }
    match side_s {
        SegmentSide::Rigid { angular_velocity, .. } => {
            let m = dcdq - maps.e_s;
            dv -= angular_velocity * rp() * m;
            let extra = n.transpose() * m;
            let mut r = dw.row_mut(5);
            r -= extra;
        }
        SegmentSide::Nodes { velocity_a, velocity_b } => {
            dv += (velocity_a - velocity_b) * dtdq.transpose();
            let extra: Matrix2x7 = tau * dtdq.transpose();
            {
                let mut v = dw.fixed_view_mut::<2, 7>(3, 0);
                v += extra;
            }
            let mut v = dw.fixed_view_mut::<2, 7>(5, 0);
            v -= extra;
        }
        _ => {}
    }
    (dv, dw)
}
