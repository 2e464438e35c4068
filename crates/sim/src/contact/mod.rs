//! Contact inside the implicit step: walls, movable discs, the microbots with each other, the
//! beam with walls, discs, the microbots' bodies and itself.
//!
//! An [`Environment`] is a [`bucklebot_contact::World`] in beam lengths plus the contact shapes:
//! each microbot a capsule of length λ and width W with its front end at the collar, each beam
//! a chain of points of the beam's contact radius r (`chain`: evenly spaced, at most r apart,
//! interpolated from the Chebyshev nodes). [`crate::Stepper::with_environment`] puts it into
//! the step.
//!
//! * **One primitive for every pair.** Every contact is a point with a radius against a segment
//!   with a radius ([`bucklebot_contact::kernel`]), named by what its two sides belong to
//!   (`prims::Prim`): a microbot's core end against a wall, a wall end against a core, a core end
//!   against another microbot's core, a disc against a core; a chain point against a wall, a disc,
//!   a microbot's core, or another chain point (of another beam, or of the same beam farther than
//!   [`SELF_SEPARATION`] radii along it). A broad phase (the world's wall grid, boxes of eight
//!   chain points) lists the candidates, so the cost grows with the contacts, not with the pairs.
//! * **Forces and exact Jacobians in the monolithic Newton system.** A microbot's load enters its
//!   body rows (Δt·F, with −Δt ∂F/∂q − ∂F/∂q̇ in the Jacobian; velocities are the backward-Euler
//!   differences, so friction is implicit). A chain point's load is a nodal load of the beam
//!   (`chain`): n(s_i) = n(0) − Σ_m H_im F_m in the beam rows, the total on the body at the beam's
//!   end, and the chain rule through ∂p_m/∂θ_j = D_mj (−sin θ_j, cos θ_j) and the start collar.
//!   Self-contact, beam–body contact and the microbots' contacts are therefore all implicit.
//! * **Newton that cannot jump.** An update is admissible (`guard`) only if nothing crosses a wall,
//!   a microbot's core, or the beam (no core on a wall, no path of a centre or chain point
//!   through a wall, no chain element across a wall, a core or another element, no two parts
//!   closer than half their reach at any time of the move), if no contact that was open opens
//!   deeper than the law's depth at its design force (nor a closed one deeper than twice its
//!   depth), and if no sliding contact is thrown across the stick zone to sliding the other way.
//!   Newton halves the update until it is admissible. The first rules exclude the spurious roots
//!   of two-sided zero-thickness walls; the last two keep the iterates where the Jacobian
//!   describes the laws (a full step from outside a contact, or across the regularized friction's
//!   steep stick zone, lands far beyond the root and cycles).
//! * **Discs** are overdamped (drag, optional mass) and move in a second implicit solve after
//!   the microbots and beams (`discs`: a partitioned step; the bots see each disc where its last
//!   velocity takes it, the discs see the bots at their new positions). Only discs that feel a
//!   force or moved in the last step are unknowns.

pub(crate) mod assemble;
pub(crate) mod boxes;
pub(crate) mod chain;
pub(crate) mod discs;
pub(crate) mod guard;
pub(crate) mod prims;

use crate::error::SimError;
use crate::system::{BodyParams, State};
use bucklebot_contact::geometry::{Aabb, Capsule, Disc, Segment, Vec2};
use bucklebot_contact::law::{NormalLaw, PairKind};
use bucklebot_contact::loads::BodyLoad;
use bucklebot_contact::World;
use bucklebot_elastica::cheb::Cheb;
use bucklebot_microbot::Pose;

/// Default microbot width W/ℓ: a 15 mm wide Hexbug on a 150 mm beam.
pub const DEFAULT_MICROBOT_WIDTH: f64 = 0.1;
/// Width over length of the Hexbug Nano's body (15 mm / 45 mm).
pub const HEXBUG_WIDTH_OVER_LENGTH: f64 = 1.0 / 3.0;
/// Default contact radius of the beam's centreline (ℓ): 1 % of the beam length. Larger than a
/// real shim's half thickness (0.05–0.13 mm, 4·10⁻⁴–10⁻³ ℓ): a numerical thickness, which sets
/// the spacing of the contact chain (at most r, so about 1/r points).
pub const DEFAULT_BEAM_RADIUS: f64 = 0.01;
/// Chain points of one beam closer along it than this many contact radii do not repel each other:
/// on a straight beam they are that far apart, and a bend that brings them within 2r has a
/// radius of curvature about r.
pub const SELF_SEPARATION: f64 = 4.0;
/// A chain point within this many contact radii (along the beam) of the collar of a microbot does
/// not touch that microbot's body: it leaves the body at its front end, along its axis.
pub const COLLAR_EXCLUSION: f64 = 3.0;
/// Radius of a wall's end for the beam, in contact radii: the end of a wall meets the beam's
/// chain as a disc of this radius (walls are two-sided segments of zero thickness; a real wall's
/// end is rounded, and a sharp one would meet the chain's polyline between two points at less
/// than twice the design force).
pub const WALL_END_RADIUS: f64 = 1.0;
/// Penetration of two rigid bodies (microbots, discs, walls) at the design force, as a fraction
/// of the microbot width W.
pub const RIGID_PENETRATION: f64 = 0.01;
/// Penetration of a beam contact at the design force, as a fraction of the contact radius r.
pub const BEAM_PENETRATION: f64 = 0.5;
/// Depth of the rigid law's barrier, as a fraction of the microbot width W: no finite force
/// presses two rigid bodies this far into each other (a microbot crosses a zero-thickness wall
/// only at W/2).
pub const RIGID_LIMIT: f64 = 0.1;
/// Depth of the beam law's barrier, as a fraction of the contact radius r: no finite force
/// presses a chain point onto a wall's line (or two chain points within r of each other).
pub const BEAM_LIMIT: f64 = 1.0;

/// The normal laws of contact and the forces they are designed for.
///
/// Contact between rigid bodies (microbot–wall, microbot–microbot, microbot–disc, disc–wall,
/// disc–disc) uses `rigid`; every contact of the beam (a chain point against anything) uses
/// `beam`. Each law is quadratic from first touch up to its design depth, where it carries its
/// design force, and linear beyond with a barrier at [`RIGID_LIMIT`] W or [`BEAM_LIMIT`] r
/// ([`NormalLaw::with_limit`]): C¹, with no kink at first touch, and able to carry any force —
/// a beam pinched between a microbot and a wall, or a microbot levered into a wall by the beam,
/// can press harder than the drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaws {
    /// Law of the rigid bodies.
    pub rigid: NormalLaw,
    /// Law of the beam's chain points.
    pub beam: NormalLaw,
    /// Force at which `rigid` reaches its design depth (B/ℓ²).
    pub rigid_force: f64,
    /// Force at which `beam` reaches its design depth (B/ℓ²).
    pub beam_force: f64,
}

impl ContactLaws {
    /// The laws for a structure whose contacts carry at most `force` (B/ℓ²; the push of all its
    /// microbots, e.g. 2𝓕 for a bucklebot): a rigid contact carrying it sinks
    /// [`RIGID_PENETRATION`] of the microbot width, a beam contact [`BEAM_PENETRATION`] of the
    /// beam's contact radius.
    pub fn sized(force: f64, microbot_width: f64, beam_radius: f64) -> Result<Self, SimError> {
        let force = force.max(1.0);
        let rigid = quadratic_law(force, RIGID_PENETRATION * microbot_width, RIGID_LIMIT * microbot_width)?;
        let beam = quadratic_law(force, BEAM_PENETRATION * beam_radius, BEAM_LIMIT * beam_radius)?;
        Ok(Self { rigid, beam, rigid_force: force, beam_force: force })
    }

    /// The depths (rigid, beam) at which the laws carry their design forces.
    fn design_depths(&self) -> (f64, f64) {
        (self.rigid.penetration(self.rigid_force), self.beam.penetration(self.beam_force))
    }
}

/// The law that carries `force` at `depth`, quadratic up to it (f = force (δ/depth)²), then
/// linear with a barrier at `limit` ([`NormalLaw::with_limit`]).
fn quadratic_law(force: f64, depth: f64, limit: f64) -> Result<NormalLaw, SimError> {
    NormalLaw::new(2.0 * force / depth, depth)
        .and_then(|law| law.with_limit(limit))
        .map_err(|source| SimError::Contact { what: "a contact law (design force and depth)", source })
}

/// A world for the stepper, in beam lengths.
#[derive(Debug, Clone)]
pub struct Environment {
    world: World,
    grid: bucklebot_contact::broadphase::UniformGrid,
    /// Distinct wall ends (corners shared by walls once).
    vertices: Vec<Vec2>,
    /// The two entries of `vertices` of each wall.
    wall_vertices: Vec<[u32; 2]>,
    laws: ContactLaws,
    laws_set: bool,
    /// The depths the laws reach at their design forces, (rigid, beam): constants of the laws,
    /// read for every primitive in every Newton update (computed once: the law's inverse).
    design_depths: (f64, f64),
    /// Microbot width W/ℓ (the capsule's diameter).
    pub microbot_width: f64,
    /// Beam contact radius (ℓ).
    pub beam_radius: f64,
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> SimError {
    SimError::InvalidParameter { name, value, reason }
}

impl Environment {
    /// An environment from a world already in beam lengths (see
    /// [`World::in_beam_lengths`]), with the default microbot width and beam radius.
    pub fn new(world: World) -> Result<Self, SimError> {
        Self::with_shapes(world, DEFAULT_MICROBOT_WIDTH, DEFAULT_BEAM_RADIUS)
    }

    /// An environment for microbots of length ratio λ = L/ℓ: width W = λ·W/L with the Hexbug's
    /// W/L = 15/45 (MicrobotSpec::paper), default beam radius.
    pub fn for_lambda(world: World, lambda: f64) -> Result<Self, SimError> {
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(invalid("lambda", lambda, "must be finite and > 0 for a contact shape"));
        }
        Self::with_shapes(world, lambda * HEXBUG_WIDTH_OVER_LENGTH, DEFAULT_BEAM_RADIUS)
    }

    /// An environment with a given microbot width W/ℓ and beam contact radius (ℓ).
    ///
    /// The contact laws start as the world's law for rigid bodies and the same for the beam;
    /// [`crate::Stepper::with_environment`] sizes both for the system it steps
    /// ([`ContactLaws::sized`]) unless [`Environment::set_laws`] was called.
    pub fn with_shapes(world: World, microbot_width: f64, beam_radius: f64) -> Result<Self, SimError> {
        if world.unit != bucklebot_contact::world::LengthUnit::BeamLength {
            return Err(invalid(
                "world unit",
                f64::NAN,
                "the stepper needs the world in beam lengths (World::in_beam_lengths)",
            ));
        }
        world.validate().map_err(|source| SimError::Contact { what: "the world", source })?;
        if !(microbot_width.is_finite() && microbot_width > 0.0) {
            return Err(invalid("microbot_width", microbot_width, "must be finite and > 0"));
        }
        if !(beam_radius.is_finite() && beam_radius > 0.0 && beam_radius <= 0.25) {
            return Err(invalid("beam_radius", beam_radius, "must be finite, > 0 and <= 0.25"));
        }
        for d in &world.discs {
            if d.drag <= 0.0 {
                return Err(invalid(
                    "disc drag",
                    d.drag,
                    "a disc needs drag > 0 (its mass is relative to the microbot's)",
                ));
            }
        }
        let cell = world.discs.iter().map(|d| 2.0 * d.disc.radius).fold(0.25_f64, f64::max);
        let grid = world
            .wall_grid(cell)
            .map_err(|source| SimError::Contact { what: "the world's wall grid", source })?;
        let mut vertices: Vec<Vec2> = world.walls.iter().flat_map(|w| [w.a, w.b]).collect();
        vertices.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
        vertices.dedup();
        let index = |p: Vec2| -> u32 {
            vertices
                .binary_search_by(|q| q.x.total_cmp(&p.x).then(q.y.total_cmp(&p.y)))
                .map_or(0, |i| i as u32)
        };
        let wall_vertices = world.walls.iter().map(|w| [index(w.a), index(w.b)]).collect();
        let law = world.params.normal;
        let laws = ContactLaws {
            rigid: law,
            beam: law,
            rigid_force: law.force(law.smoothing),
            beam_force: law.force(law.smoothing),
        };
        Ok(Self {
            world,
            grid,
            vertices,
            wall_vertices,
            laws,
            laws_set: false,
            design_depths: laws.design_depths(),
            microbot_width,
            beam_radius,
        })
    }

    /// The world (beam lengths).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Sets friction's regularization speed v_ε (ℓ/T_o) for every pair.
    pub fn set_slip_velocity(&mut self, slip_velocity: f64) {
        self.world.params.slip_velocity = slip_velocity;
    }

    /// The contact laws.
    pub fn laws(&self) -> ContactLaws {
        self.laws
    }

    /// Sets the contact laws (the stepper then keeps them).
    pub fn set_laws(&mut self, laws: ContactLaws) {
        self.laws = laws;
        self.design_depths = laws.design_depths();
        self.world.params.normal = laws.rigid;
        self.laws_set = true;
    }

    /// The depth at which the law of a beam (`beam`) or rigid contact carries its design force.
    pub(crate) fn design_depth(&self, beam: bool) -> f64 {
        if beam {
            self.design_depths.1
        } else {
            self.design_depths.0
        }
    }

    /// Whether [`Environment::set_laws`] was called.
    pub fn laws_are_set(&self) -> bool {
        self.laws_set
    }

    /// The normal law of beam contact.
    pub fn beam_law(&self) -> NormalLaw {
        self.laws.beam
    }

    /// The contact capsule of a microbot with `params` at `pose`: length max(λ, W), width W,
    /// centred on the body's x (its front end is the collar x + (λ/2) e_∥).
    pub fn capsule(&self, params: &BodyParams, pose: &Pose) -> Capsule {
        capsule_at(params, self.microbot_width, pose.position, pose.angle)
    }

    /// The discs of the world at the positions of `state` (the world's own positions if the
    /// state has none).
    pub fn discs(&self, state: &State) -> Vec<Disc> {
        self.world
            .discs
            .iter()
            .enumerate()
            .map(|(i, d)| Disc::new(state.discs.get(i).copied().unwrap_or(d.disc.center), d.disc.radius))
            .collect()
    }

    /// Whether body `i` of `system` at `pose` touches a wall.
    pub fn touches_wall(&self, params: &BodyParams, pose: &Pose) -> bool {
        !self.world.touching_walls(&self.grid, &self.capsule(params, pose)).is_empty()
    }

    /// A beam chain point at `p` moving at `v` against a disc moving at `disc_velocity`: the
    /// point's load (beam law, beam–disc friction), or `None` if they do not touch.
    pub fn node_disc_load(&self, p: Vec2, v: Vec2, disc: &Disc, disc_velocity: Vec2) -> Option<BodyLoad> {
        let node = Disc::new(p, self.beam_radius);
        if !node.aabb().overlaps(&disc.aabb()) {
            return None;
        }
        let pl = bucklebot_contact::loads::disc_disc(
            &node,
            v,
            disc,
            disc_velocity,
            &self.laws.beam,
            &self.world.params.friction(PairKind::BeamDisc),
        );
        pl.is_touching().then(|| BodyLoad {
            force: pl.force_a(),
            d_position: pl.d_position.fixed_view::<3, 3>(0, 0).into_owned(),
            d_velocity: pl.d_velocity.fixed_view::<3, 3>(0, 0).into_owned(),
            contacts: pl.contacts,
            max_depth: pl.max_depth,
        })
    }

    /// Indices of the walls whose boxes overlap `query`.
    pub(crate) fn walls_near(&self, query: &Aabb) -> impl Iterator<Item = usize> + '_ {
        let n = self.world.walls.len();
        self.grid.candidates(query).filter(move |&i| i < n)
    }

    /// Wall `i`.
    #[inline]
    pub(crate) fn wall(&self, i: usize) -> &Segment {
        &self.world.walls[i]
    }

    /// Distinct wall end `v`.
    #[inline]
    pub(crate) fn vertex(&self, v: usize) -> Vec2 {
        self.vertices[v]
    }

    /// The distinct-vertex indices of wall `i`.
    #[inline]
    pub(crate) fn wall_vertices(&self, i: usize) -> [u32; 2] {
        self.wall_vertices[i]
    }
}

pub(crate) fn capsule_at(params: &BodyParams, width: f64, center: Vec2, angle: f64) -> Capsule {
    let length = params.lambda.max(width);
    Capsule { center, angle, half_length: 0.5 * (length - width), radius: 0.5 * width }
}

/// Chebyshev cumulative integration on the nodes, row-major: (C v)_k = ∫_0^{s_k} p(s) ds for the
/// interpolant p of the node values v.
pub(crate) fn cumulative_matrix(cheb: &Cheb) -> Vec<f64> {
    let np = cheb.degree + 1;
    let mut c = vec![0.0; np * np];
    let mut e = vec![0.0; np];
    for j in 0..np {
        e.fill(0.0);
        e[j] = 1.0;
        let anti = cheb.antiderivative(&cheb.coefficients(&e));
        for (k, s) in cheb.nodes.iter().enumerate() {
            c[k * np + j] = cheb.eval_coefficients(&anti, *s);
        }
    }
    c
}

/// Dense Jacobian accumulator (column-major), shared with the stepper.
pub(crate) trait JacAdd {
    fn add(&mut self, row: usize, col: usize, v: f64);
    fn wanted(&self) -> bool;
}

#[cfg(test)]
mod tests {
    use super::*;
    use bucklebot_contact::geometry::{Segment, Vec2};
    use bucklebot_contact::world::LengthUnit;

    /// A world the contact crate refuses is an error that keeps the contact crate's reason (the
    /// offending key), not a generic "does not validate".
    #[test]
    fn an_invalid_world_names_its_key() {
        let p = Vec2::new(0.3, 0.2);
        let world = World::new(LengthUnit::BeamLength).with_walls([Segment::new(p, p)]);
        let err = Environment::with_shapes(world, 0.1, 0.01).expect_err("a zero-length wall");
        assert!(matches!(err, SimError::Contact { .. }), "{err:?}");
        let message = err.to_string();
        assert!(message.starts_with("the world: ") && message.contains("walls[0]"), "{message}");
        assert!(std::error::Error::source(&err).is_some(), "the contact crate's error is its source");
    }
}
