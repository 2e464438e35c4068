//! Contact forces on the bodies, with the Jacobians an implicit stepper needs.
//!
//! Each function sums the [`kernel`](crate::kernel) primitives of one pair of shapes and
//! returns the **generalized force** on the bodies' coordinates — `(F_x, F_y, torque about the
//! centre)` for a microbot (coordinates `x, y, ψ`), `(F_x, F_y, 0)` for a disc or a beam node —
//! with `d_position = ∂F/∂q` and `d_velocity = ∂F/∂q̇`. Forces and Jacobians are exact
//! derivatives of the laws in [`crate::law`] (the tests check them against central
//! differences). A pair that does not overlap gives zero with `contacts == 0`.
//!
//! **Which points carry a contact.** A microbot against a wall (and a microbot against a
//! microbot) is the sum of four point–segment primitives: each end of the capsule's core
//! against the wall, and each end of the wall against the capsule's core. A capsule lying flat
//! on a wall thus touches at its two ends, with balanced forces and a torque that varies
//! continuously with the angle — the single-closest-point model instead flips its torque when
//! the capsule passes parallel, which makes wall following chatter. Every primitive is
//! continuous in the configuration, so the sum is too; the price is that a contact between a
//! capsule end and a wall end is counted by two primitives (twice the stiffness there, which only
//! lowers the penetration). The maximal depth over the four primitives equals the exact
//! [`crate::geometry::capsule_segment`] depth whenever the cores do not cross.
//!
//! The beam is its discretized centreline (nodes `r_k`) with a contact radius. Beam nodes touch
//! walls as points with that radius ([`node_segment`]), and every wall end and disc touches the
//! beam's element chain ([`vertex_beam`], [`disc_beam`]) at the closest element of each run of
//! consecutive elements within reach: one contact per touching stretch of beam, never double
//! counted at a node. These loads act on the nodes ([`NodalLoads`]), which is how beam contact
//! enters the elastica problem.
//!
//! Discs and beam nodes carry no rotation: friction at their contacts uses their translational
//! velocity (a disc slides, it does not roll), and they receive no torque.

use crate::geometry::{Capsule, Disc, Segment, Vec2};
use crate::kernel::{point_segment_load, ContactLoad, PointSide, SegmentSide};
use crate::law::{Friction, NormalLaw};
use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector3};

/// A 6-vector: two bodies' `(x, y, ψ)`.
pub type Vector6 = SVector<f64, 6>;
/// A 6×6 matrix over two bodies' `(x, y, ψ)`.
pub type Matrix6 = SMatrix<f64, 6, 6>;

/// Velocity of a body: translation and (for a microbot) rotation rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Velocity of the centre.
    pub velocity: Vec2,
    /// ψ̇ (ignored for discs and nodes).
    pub angular_velocity: f64,
}

impl Motion {
    /// A body at rest.
    pub fn rest() -> Self {
        Self::default()
    }

    /// Translation `velocity` and rotation rate `angular_velocity`.
    pub fn new(velocity: Vec2, angular_velocity: f64) -> Self {
        Self { velocity, angular_velocity }
    }

    /// Pure translation.
    pub fn translating(velocity: Vec2) -> Self {
        Self { velocity, angular_velocity: 0.0 }
    }
}

/// Contact load on one body from fixed obstacles (walls).
///
/// `force = (F_x, F_y, τ)` with τ the torque about the body's centre (0 for discs and nodes);
/// `d_position = ∂force/∂(x, y, ψ)`, `d_velocity = ∂force/∂(ẋ, ẏ, ψ̇)`. Sums with `+=`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyLoad {
    /// Generalized force.
    pub force: Vector3<f64>,
    /// ∂force/∂q.
    pub d_position: Matrix3<f64>,
    /// ∂force/∂q̇.
    pub d_velocity: Matrix3<f64>,
    /// Number of active primitives.
    pub contacts: usize,
    /// Largest penetration among them (0 if none).
    pub max_depth: f64,
}

impl Default for BodyLoad {
    fn default() -> Self {
        Self::zero()
    }
}

impl BodyLoad {
    /// No load.
    pub fn zero() -> Self {
        Self {
            force: Vector3::zeros(),
            d_position: Matrix3::zeros(),
            d_velocity: Matrix3::zeros(),
            contacts: 0,
            max_depth: 0.0,
        }
    }

    /// The translational part `(F_x, F_y)`.
    pub fn translation(&self) -> Vec2 {
        Vec2::new(self.force[0], self.force[1])
    }

    /// Whether any primitive is active.
    pub fn is_touching(&self) -> bool {
        self.contacts > 0
    }

    fn add_primitive(&mut self, load: &ContactLoad, slots: [Option<usize>; 7]) {
        scatter(load, &slots, &mut self.force, &mut self.d_position, &mut self.d_velocity);
        self.contacts += 1;
        self.max_depth = self.max_depth.max(load.contact.depth);
    }
}

impl core::ops::AddAssign for BodyLoad {
    fn add_assign(&mut self, rhs: Self) {
        self.force += rhs.force;
        self.d_position += rhs.d_position;
        self.d_velocity += rhs.d_velocity;
        self.contacts += rhs.contacts;
        self.max_depth = self.max_depth.max(rhs.max_depth);
    }
}

/// Contact load on two moving bodies A and B.
///
/// Layout `[A: x, y, ψ | B: x, y, ψ]` (ψ slots zero for discs): `force` is the generalized
/// force on both, `d_position = ∂force/∂q`, `d_velocity = ∂force/∂q̇`. Action and reaction:
/// the translational parts are opposite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairLoad {
    /// Generalized force on A (slots 0–2) and B (slots 3–5).
    pub force: Vector6,
    /// ∂force/∂q.
    pub d_position: Matrix6,
    /// ∂force/∂q̇.
    pub d_velocity: Matrix6,
    /// Number of active primitives.
    pub contacts: usize,
    /// Largest penetration among them (0 if none).
    pub max_depth: f64,
}

impl Default for PairLoad {
    fn default() -> Self {
        Self::zero()
    }
}

impl PairLoad {
    /// No load.
    pub fn zero() -> Self {
        Self {
            force: Vector6::zeros(),
            d_position: Matrix6::zeros(),
            d_velocity: Matrix6::zeros(),
            contacts: 0,
            max_depth: 0.0,
        }
    }

    /// Generalized force on A.
    pub fn force_a(&self) -> Vector3<f64> {
        self.force.fixed_rows::<3>(0).into_owned()
    }

    /// Generalized force on B.
    pub fn force_b(&self) -> Vector3<f64> {
        self.force.fixed_rows::<3>(3).into_owned()
    }

    /// Whether any primitive is active.
    pub fn is_touching(&self) -> bool {
        self.contacts > 0
    }

    /// The same load with A and B exchanged.
    pub fn swapped(&self) -> Self {
        let perm = |i: usize| (i + 3) % 6;
        let mut out = *self;
        for i in 0..6 {
            out.force[perm(i)] = self.force[i];
            for j in 0..6 {
                out.d_position[(perm(i), perm(j))] = self.d_position[(i, j)];
                out.d_velocity[(perm(i), perm(j))] = self.d_velocity[(i, j)];
            }
        }
        out
    }

    fn add_primitive(&mut self, load: &ContactLoad, slots: [Option<usize>; 7]) {
        scatter(load, &slots, &mut self.force, &mut self.d_position, &mut self.d_velocity);
        self.contacts += 1;
        self.max_depth = self.max_depth.max(load.contact.depth);
    }
}

impl core::ops::AddAssign for PairLoad {
    fn add_assign(&mut self, rhs: Self) {
        self.force += rhs.force;
        self.d_position += rhs.d_position;
        self.d_velocity += rhs.d_velocity;
        self.contacts += rhs.contacts;
        self.max_depth = self.max_depth.max(rhs.max_depth);
    }
}

fn scatter<const N: usize>(
    load: &ContactLoad,
    slots: &[Option<usize>; 7],
    force: &mut SVector<f64, N>,
    d_position: &mut SMatrix<f64, N, N>,
    d_velocity: &mut SMatrix<f64, N, N>,
) {
    for (i, si) in slots.iter().enumerate() {
        let Some(ti) = *si else { continue };
        force[ti] += load.force[i];
        for (j, sj) in slots.iter().enumerate() {
            let Some(tj) = *sj else { continue };
            d_position[(ti, tj)] += load.d_position[(i, j)];
            d_velocity[(ti, tj)] += load.d_velocity[(i, j)];
        }
    }
}

const P_RIGID: [Option<usize>; 7] = [Some(0), Some(1), Some(2), None, None, None, None];
const S_RIGID: [Option<usize>; 7] = [None, None, None, Some(0), Some(1), Some(2), None];

fn rigid_point(c: &Capsule, m: &Motion) -> PointSide {
    PointSide::Rigid { center: c.center, velocity: m.velocity, angular_velocity: m.angular_velocity }
}

fn rigid_segment(c: &Capsule, m: &Motion) -> SegmentSide {
    SegmentSide::Rigid { center: c.center, velocity: m.velocity, angular_velocity: m.angular_velocity }
}

/// A microbot (capsule) against a fixed wall segment: four primitives (see the module docs),
/// [`capsule_ends_segment`] plus [`vertex_capsule`] for both wall ends.
pub fn capsule_segment(
    capsule: &Capsule,
    motion: &Motion,
    wall: &Segment,
    law: &NormalLaw,
    friction: &Friction,
) -> BodyLoad {
    let mut out = capsule_ends_segment(capsule, motion, wall, law, friction);
    out += vertex_capsule(wall.a, capsule, motion, law, friction);
    out += vertex_capsule(wall.b, capsule, motion, law, friction);
    out
}

/// The two ends of a capsule's core (as discs of the capsule's radius) against a wall segment.
pub fn capsule_ends_segment(
    capsule: &Capsule,
    motion: &Motion,
    wall: &Segment,
    law: &NormalLaw,
    friction: &Friction,
) -> BodyLoad {
    let mut out = BodyLoad::zero();
    for end in [capsule.rear(), capsule.front()] {
        let side = rigid_point(capsule, motion);
        if let Some(l) = point_segment_load(
            end,
            capsule.radius,
            side,
            wall.a,
            wall.b,
            0.0,
            SegmentSide::Fixed,
            law,
            friction,
        ) {
            out.add_primitive(&l, P_RIGID);
        }
    }
    out
}

/// A fixed point (a wall end, a corner) against a capsule.
pub fn vertex_capsule(
    vertex: Vec2,
    capsule: &Capsule,
    motion: &Motion,
    law: &NormalLaw,
    friction: &Friction,
) -> BodyLoad {
    let mut out = BodyLoad::zero();
    let side = rigid_segment(capsule, motion);
    if let Some(l) = point_segment_load(
        vertex,
        0.0,
        PointSide::Fixed,
        capsule.rear(),
        capsule.front(),
        capsule.radius,
        side,
        law,
        friction,
    ) {
        out.add_primitive(&l, S_RIGID);
    }
    out
}

/// A microbot (A) against a disc (B).
pub fn capsule_disc(
    capsule: &Capsule,
    motion: &Motion,
    disc: &Disc,
    disc_velocity: Vec2,
    law: &NormalLaw,
    friction: &Friction,
) -> PairLoad {
    let mut out = PairLoad::zero();
    let side_p = PointSide::Point { velocity: disc_velocity };
    let side_s = rigid_segment(capsule, motion);
    if let Some(l) = point_segment_load(
        disc.center,
        disc.radius,
        side_p,
        capsule.rear(),
        capsule.front(),
        capsule.radius,
        side_s,
        law,
        friction,
    ) {
        out.add_primitive(&l, [Some(3), Some(4), None, Some(0), Some(1), Some(2), None]);
    }
    out
}

/// Two microbots (A, B): four primitives, each capsule's core ends against the other's core.
pub fn capsule_capsule(
    a: &Capsule,
    motion_a: &Motion,
    b: &Capsule,
    motion_b: &Motion,
    law: &NormalLaw,
    friction: &Friction,
) -> PairLoad {
    let mut out = PairLoad::zero();
    for (body, mb, other, mo, slots) in [
        (a, motion_a, b, motion_b, [Some(0), Some(1), Some(2), Some(3), Some(4), Some(5), None]),
        (b, motion_b, a, motion_a, [Some(3), Some(4), Some(5), Some(0), Some(1), Some(2), None]),
    ] {
        for end in [body.rear(), body.front()] {
            if let Some(l) = point_segment_load(
                end,
                body.radius,
                rigid_point(body, mb),
                other.rear(),
                other.front(),
                other.radius,
                rigid_segment(other, mo),
                law,
                friction,
            ) {
                out.add_primitive(&l, slots);
            }
        }
    }
    out
}

/// Two discs (A, B).
pub fn disc_disc(
    a: &Disc,
    velocity_a: Vec2,
    b: &Disc,
    velocity_b: Vec2,
    law: &NormalLaw,
    friction: &Friction,
) -> PairLoad {
    let mut out = PairLoad::zero();
    if let Some(l) = point_segment_load(
        a.center,
        a.radius,
        PointSide::Point { velocity: velocity_a },
        b.center,
        b.center,
        b.radius,
        SegmentSide::Point { velocity: velocity_b },
        law,
        friction,
    ) {
        out.add_primitive(&l, [Some(0), Some(1), None, Some(3), Some(4), None, None]);
    }
    out
}

/// A disc against a fixed wall segment (ψ slots zero).
pub fn disc_segment(
    disc: &Disc,
    velocity: Vec2,
    wall: &Segment,
    law: &NormalLaw,
    friction: &Friction,
) -> BodyLoad {
    node_segment(disc.center, disc.radius, velocity, wall, law, friction)
}

/// A point with a radius (a beam node) against a fixed wall segment (ψ slots zero).
pub fn node_segment(
    node: Vec2,
    radius: f64,
    velocity: Vec2,
    wall: &Segment,
    law: &NormalLaw,
    friction: &Friction,
) -> BodyLoad {
    let mut out = BodyLoad::zero();
    if let Some(l) = point_segment_load(
        node,
        radius,
        PointSide::Point { velocity },
        wall.a,
        wall.b,
        0.0,
        SegmentSide::Fixed,
        law,
        friction,
    ) {
        out.add_primitive(&l, P_RIGID);
    }
    out
}

/// The beam seen by the contact model: its discretized centreline and a contact radius.
///
/// `radius` is the beam's half thickness, or larger: the real one (t/ℓ ≈ 10⁻³) is comparable to
/// the penetration the normal law allows, so a contact radius of a few allowed penetrations
/// keeps nodes from tunnelling through zero-thickness walls between steps. `velocities` is
/// empty (beam at rest) or one per node.
#[derive(Debug, Clone, Copy)]
pub struct Beam<'a> {
    /// Centreline nodes `r_0 … r_N`, in order.
    pub nodes: &'a [Vec2],
    /// Node velocities (empty: at rest).
    pub velocities: &'a [Vec2],
    /// Contact radius.
    pub radius: f64,
}

impl Beam<'_> {
    fn velocity(&self, k: usize) -> Vec2 {
        self.velocities.get(k).copied().unwrap_or_else(Vec2::zeros)
    }

    /// Number of elements (`nodes.len() − 1`, or 0).
    pub fn elements(&self) -> usize {
        self.nodes.len().saturating_sub(1)
    }
}

/// One contact between the beam's element `element` (nodes `element`, `element + 1`) and a
/// point body. In `load`'s 7-slot layout, slots 0–1 are the point body (a disc centre; zero for
/// a wall end), slots 3–4 node `element`, slots 5–6 node `element + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamContact {
    /// The element index.
    pub element: usize,
    /// The primitive's load.
    pub load: ContactLoad,
}

/// Closest element of each run of consecutive elements within reach of `p` (radius `r`).
fn beam_touches(p: Vec2, r: f64, beam: &Beam) -> Vec<usize> {
    let reach = r + beam.radius;
    let mut out = Vec::new();
    let mut best: Option<(usize, f64)> = None;
    for e in 0..beam.elements() {
        let d = crate::geometry::point_segment(p, &Segment::new(beam.nodes[e], beam.nodes[e + 1])).distance;
        if d < reach {
            if best.is_none_or(|(_, db)| d < db) {
                best = Some((e, d));
            }
        } else if let Some((eb, _)) = best.take() {
            out.push(eb);
        }
    }
    if let Some((eb, _)) = best {
        out.push(eb);
    }
    out
}

fn beam_load(
    p: Vec2,
    r: f64,
    side_p: PointSide,
    e: usize,
    beam: &Beam,
    law: &NormalLaw,
    friction: &Friction,
) -> Option<BeamContact> {
    let side_s = SegmentSide::Nodes { velocity_a: beam.velocity(e), velocity_b: beam.velocity(e + 1) };
    point_segment_load(p, r, side_p, beam.nodes[e], beam.nodes[e + 1], beam.radius, side_s, law, friction)
        .map(|load| BeamContact { element: e, load })
}

/// A fixed wall end (vertex) against the beam: one contact per touching stretch of beam.
pub fn vertex_beam(vertex: Vec2, beam: &Beam, law: &NormalLaw, friction: &Friction) -> Vec<BeamContact> {
    beam_touches(vertex, 0.0, beam)
        .into_iter()
        .filter_map(|e| beam_load(vertex, 0.0, PointSide::Fixed, e, beam, law, friction))
        .collect()
}

/// A disc against the beam: one contact per touching stretch of beam.
pub fn disc_beam(
    disc: &Disc,
    velocity: Vec2,
    beam: &Beam,
    law: &NormalLaw,
    friction: &Friction,
) -> Vec<BeamContact> {
    beam_touches(disc.center, disc.radius, beam)
        .into_iter()
        .filter_map(|e| {
            beam_load(disc.center, disc.radius, PointSide::Point { velocity }, e, beam, law, friction)
        })
        .collect()
}

/// A 2×2 block of the nodal Jacobian: `∂f_row/∂r_col` and `∂f_row/∂ṙ_col`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodalBlock {
    /// Node receiving the force.
    pub row: usize,
    /// Node whose position (velocity) it depends on.
    pub col: usize,
    /// `∂f_row/∂r_col`.
    pub d_position: Matrix2<f64>,
    /// `∂f_row/∂ṙ_col`.
    pub d_velocity: Matrix2<f64>,
}

/// Contact forces on the beam's nodes from fixed obstacles, with a sparse Jacobian.
///
/// `forces[k]` is the force on node k; `blocks` lists 2×2 Jacobian blocks, possibly several for
/// the same `(row, col)` (sum them). The elastica stepper turns these nodal loads into its θ
/// unknowns through `∂r_k/∂θ` (the chain rule is the stepper's: it knows its discretization).
#[derive(Debug, Clone, PartialEq)]
pub struct NodalLoads {
    /// Force on each node.
    pub forces: Vec<Vec2>,
    /// Jacobian blocks.
    pub blocks: Vec<NodalBlock>,
    /// Number of active primitives.
    pub contacts: usize,
    /// Largest penetration among them (0 if none).
    pub max_depth: f64,
}

impl NodalLoads {
    /// Zero loads on `nodes` nodes.
    pub fn zero(nodes: usize) -> Self {
        Self { forces: vec![Vec2::zeros(); nodes], blocks: Vec::new(), contacts: 0, max_depth: 0.0 }
    }

    /// Add a node's load against a wall (from [`node_segment`]).
    pub fn add_node(&mut self, node: usize, load: &BodyLoad) {
        if load.contacts == 0 {
            return;
        }
        self.forces[node] += load.translation();
        self.blocks.push(NodalBlock {
            row: node,
            col: node,
            d_position: load.d_position.fixed_view::<2, 2>(0, 0).into_owned(),
            d_velocity: load.d_velocity.fixed_view::<2, 2>(0, 0).into_owned(),
        });
        self.contacts += load.contacts;
        self.max_depth = self.max_depth.max(load.max_depth);
    }

    /// Add a fixed vertex's contact with an element (from [`vertex_beam`]); slots 0–2 (the
    /// vertex) are dropped.
    pub fn add_element(&mut self, contact: &BeamContact) {
        let e = contact.element;
        let l = &contact.load;
        let nodes = [e, e + 1];
        for (i, &ni) in nodes.iter().enumerate() {
            self.forces[ni] += Vec2::new(l.force[3 + 2 * i], l.force[4 + 2 * i]);
            for (j, &nj) in nodes.iter().enumerate() {
                self.blocks.push(NodalBlock {
                    row: ni,
                    col: nj,
                    d_position: l.d_position.fixed_view::<2, 2>(3 + 2 * i, 3 + 2 * j).into_owned(),
                    d_velocity: l.d_velocity.fixed_view::<2, 2>(3 + 2 * i, 3 + 2 * j).into_owned(),
                });
            }
        }
        self.contacts += 1;
        self.max_depth = self.max_depth.max(l.contact.depth);
    }

    /// The dense `2n × 2n` Jacobian `∂f/∂r` (for tests and small problems).
    pub fn dense_d_position(&self) -> nalgebra::DMatrix<f64> {
        let n = self.forces.len();
        let mut m = nalgebra::DMatrix::zeros(2 * n, 2 * n);
        for b in &self.blocks {
            let mut v = m.view_mut((2 * b.row, 2 * b.col), (2, 2));
            v += b.d_position;
        }
        m
    }

    /// The dense `2n × 2n` Jacobian `∂f/∂ṙ`.
    pub fn dense_d_velocity(&self) -> nalgebra::DMatrix<f64> {
        let n = self.forces.len();
        let mut m = nalgebra::DMatrix::zeros(2 * n, 2 * n);
        for b in &self.blocks {
            let mut v = m.view_mut((2 * b.row, 2 * b.col), (2, 2));
            v += b.d_velocity;
        }
        m
    }
}
