//! Contact with a world: walls, movable discs, and the microbots with each other, inside the
//! implicit step.
//!
//! An [`Environment`] is a [`bucklebot_contact::World`] in beam lengths plus the microbot's
//! contact shape (a capsule of length λ and width W, its front end at the collar) and the beam's
//! contact radius. [`crate::Stepper::with_environment`] puts it into the step:
//!
//! * **Microbots** against walls, against discs and against each other: the generalized contact
//!   force (F_x, F_y, torque) and its Jacobians in position and velocity (velocity = the
//!   backward-Euler difference (x − x_old)/Δt, so friction is implicit) enter the body rows of
//!   the monolithic Newton system.
//! * **The beam** against walls and discs: its nodes r_k = r(0) + Σ_j C_kj e_t(θ_j) (C the
//!   Chebyshev cumulative-integration matrix) carry the nodal loads F_k of the contact crate. A
//!   nodal load is read as a line density f_k = F_k / w_k (w_k the Clenshaw–Curtis weight of the
//!   node), so that the internal force is n(s_i) = n(0) − Σ_k C_ik f_k: the beam equation at
//!   each collocation node sees its local n, the end body receives −n(1) = −n(0) + Σ F_k exactly
//!   (total force conserved), and the chain rule through ∂r_k/∂θ_j gives the Jacobian.
//! * **Discs** are overdamped (drag, optional mass) and move in a second, implicit solve after
//!   the microbots and beams (a partitioned step: the bots see the discs at their old positions,
//!   the discs see the bots at their new ones). Only discs that feel a force or moved in the last
//!   step are unknowns; a disc at rest with no load stays exactly where it is, so 50 discs in a
//!   room cost little more than the few being pushed.
//! * **No tunnelling.** An accepted step never leaves a microbot's core on or across a wall, a
//!   beam element crossing a wall, a disc centre across a wall, or any centre path crossing a
//!   wall; such a step is rejected and redone smaller (halved, or split by its Brownian bridge).

use crate::error::SimError;
use crate::system::{Anchor, BodyParams, State, System};
use bucklebot_contact::geometry::{segment_segment, Aabb, Capsule, Disc, Segment, Vec2};
use bucklebot_contact::law::{NormalLaw, PairKind};
use bucklebot_contact::loads::{Beam, BodyLoad, Motion, NodalLoads};
use bucklebot_contact::World;
use bucklebot_elastica::cheb::Cheb;
use bucklebot_microbot::Pose;
use nalgebra::{DMatrix, DVector};

/// Default microbot width W/ℓ: a 15 mm wide Hexbug on a 150 mm beam.
pub const DEFAULT_MICROBOT_WIDTH: f64 = 0.1;
/// Width over length of the Hexbug Nano's body (15 mm / 45 mm).
pub const HEXBUG_WIDTH_OVER_LENGTH: f64 = 1.0 / 3.0;
/// Default contact radius of the beam's centreline (ℓ): 1 % of the beam length. Larger than a
/// real shim's half thickness (0.05 mm), so that the node chain cannot slip past a wall end
/// between two nodes; it is a numerical, not a physical, thickness.
pub const DEFAULT_BEAM_RADIUS: f64 = 0.01;

/// A world for the stepper, in beam lengths.
#[derive(Debug, Clone)]
pub struct Environment {
    world: World,
    /// The same walls and discs with the beam's contact law (see [`Environment::set_beam_law`]).
    beam_world: World,
    beam_law_set: bool,
    grid: bucklebot_contact::broadphase::UniformGrid,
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
    pub fn with_shapes(world: World, microbot_width: f64, beam_radius: f64) -> Result<Self, SimError> {
        if world.unit != bucklebot_contact::world::LengthUnit::BeamLength {
            return Err(invalid(
                "world unit",
                f64::NAN,
                "the stepper needs the world in beam lengths (World::in_beam_lengths)",
            ));
        }
        world.validate().map_err(|_| invalid("world", f64::NAN, "the world does not validate"))?;
        if !(microbot_width.is_finite() && microbot_width > 0.0) {
            return Err(invalid("microbot_width", microbot_width, "must be finite and > 0"));
        }
        if !(beam_radius.is_finite() && beam_radius > 0.0) {
            return Err(invalid("beam_radius", beam_radius, "must be finite and > 0"));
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
        let grid = world.wall_grid(cell).map_err(|_| invalid("wall grid", cell, "could not be built"))?;
        let beam_world = world.clone();
        Ok(Self { world, beam_world, beam_law_set: false, grid, microbot_width, beam_radius })
    }

    /// The world (beam lengths).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Sets friction's regularization speed v_ε (ℓ/T_o) for every pair.
    pub fn set_slip_velocity(&mut self, slip_velocity: f64) {
        self.world.params.slip_velocity = slip_velocity;
        self.beam_world.params.slip_velocity = slip_velocity;
    }

    /// The normal law of beam contact (walls and discs on the beam's nodes; default: the world's).
    pub fn beam_law(&self) -> NormalLaw {
        self.beam_world.params.normal
    }

    /// Sets the normal law of beam contact. The beam's rows are quasi-static (no Δt in front of
    /// their forces), so the stiff law that holds a microbot makes them ill-conditioned; see
    /// [`crate::Stepper::with_environment`] for the law it picks.
    pub fn set_beam_law(&mut self, law: NormalLaw) {
        self.beam_world.params.normal = law;
        self.beam_law_set = true;
    }

    /// Whether [`Environment::set_beam_law`] was called.
    pub fn beam_law_is_set(&self) -> bool {
        self.beam_law_set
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

    /// A beam node (a point with the beam's contact radius) at `p` moving at `v` against a disc
    /// moving at `disc_velocity`: the node's load, or `None` if they do not touch. Nodes rather
    /// than elements: each node's law is smooth in its position, whereas the closest element of
    /// the chain can switch and make the force jump (seen as Newton failures with the beam
    /// wrapped on a disc). A disc (radius ≥ half the node spacing) cannot slip between nodes.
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
            &self.beam_world.params.normal,
            &self.beam_world.params.friction(PairKind::BeamDisc),
        );
        pl.is_touching().then(|| BodyLoad {
            force: pl.force_a(),
            d_position: pl.d_position.fixed_view::<3, 3>(0, 0).into_owned(),
            d_velocity: pl.d_velocity.fixed_view::<3, 3>(0, 0).into_owned(),
            contacts: pl.contacts,
            max_depth: pl.max_depth,
        })
    }

    fn walls_near(&self, query: &Aabb) -> impl Iterator<Item = &Segment> + '_ {
        let n = self.world.walls.len();
        self.grid.candidates(query).filter(move |&i| i < n).map(|i| &self.world.walls[i])
    }
}

fn capsule_at(params: &BodyParams, width: f64, center: Vec2, angle: f64) -> Capsule {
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

/// Where a beam starts (r(0)) for the unknowns/poses: the collar or the fixed clamp.
fn beam_origin(system: &System, anchor: Anchor, pose_of: impl Fn(usize) -> (Vec2, f64)) -> Vec2 {
    match anchor {
        Anchor::Body(i) => {
            let (x, psi) = pose_of(i);
            x + 0.5 * system.bodies[i].lambda * Vec2::new(psi.cos(), psi.sin())
        }
        Anchor::Fixed { position, .. } => position,
    }
}

/// Node positions r_k = r(0) + Σ_j C_kj (cos θ_j, sin θ_j).
pub(crate) fn beam_nodes(cum: &[f64], origin: Vec2, sc: &[(f64, f64)], out: &mut Vec<Vec2>) {
    let np = sc.len();
    out.clear();
    for k in 0..np {
        let row = &cum[k * np..(k + 1) * np];
        let mut p = origin;
        for (cjk, (s, c)) in row.iter().zip(sc) {
            p.x += cjk * c;
            p.y += cjk * s;
        }
        out.push(p);
    }
}

/// Node positions of every beam of `state`.
pub(crate) fn state_nodes(system: &System, cum: &[f64], state: &State) -> Vec<Vec<Vec2>> {
    system
        .beams
        .iter()
        .zip(&state.beams)
        .map(|(link, beam)| {
            let origin = beam_origin(system, link.start, |i| (state.poses[i].position, state.poses[i].angle));
            let sc: Vec<(f64, f64)> = beam.theta.iter().map(|t| t.sin_cos()).collect();
            let mut out = Vec::new();
            beam_nodes(cum, origin, &sc, &mut out);
            out
        })
        .collect()
}

/// What the step's contact terms read (fixed during one step).
pub(crate) struct ContactFrame<'a> {
    pub env: &'a Environment,
    /// Discs at the start of the step (obstacles for the bots).
    pub discs: &'a [Disc],
    /// Beam nodes at the start of the step.
    pub old_nodes: &'a [Vec<Vec2>],
    /// Cumulative integration matrix.
    pub cum: &'a [f64],
    /// Clenshaw–Curtis weights.
    pub weights: &'a [f64],
    /// Set when an evaluation found a contact (Newton then insists on descent once it stalls).
    pub touched: std::cell::Cell<bool>,
}

/// Dense Jacobian accumulator (column-major), shared with the stepper.
pub(crate) trait JacAdd {
    fn add(&mut self, row: usize, col: usize, v: f64);
    fn wanted(&self) -> bool;
}

impl ContactFrame<'_> {
    /// Contact forces on the microbots (walls, discs, each other): subtracts Δt·F from the body
    /// rows and −(Δt ∂F/∂q + ∂F/∂q̇) from their Jacobian.
    #[allow(clippy::too_many_arguments)]
    pub fn add_body_terms(
        &self,
        system: &System,
        old: &State,
        dt: f64,
        x: &[f64],
        offset: impl Fn(usize) -> usize,
        r: &mut [f64],
        j: &mut impl JacAdd,
    ) {
        let env = self.env;
        let k = system.bodies.len();
        let mut caps = Vec::with_capacity(k);
        for (i, body) in system.bodies.iter().enumerate() {
            let o = offset(i);
            let old_pose = &old.poses[i];
            let center = Vec2::new(x[o], x[o + 1]);
            let cap = capsule_at(body, env.microbot_width, center, x[o + 2]);
            let motion = Motion::new((center - old_pose.position) / dt, (x[o + 2] - old_pose.angle) / dt);
            caps.push((cap, motion));
            let bx = cap.aabb();
            let mut load = if env.walls_near(&bx).next().is_some() {
                env.world.capsule_wall_load(&env.grid, &cap, &motion)
            } else {
                BodyLoad::zero()
            };
            for disc in self.discs {
                if disc.aabb().overlaps(&bx) {
                    let pl = env.world.capsule_disc_load(&cap, &motion, disc, Vec2::zeros());
                    if pl.is_touching() {
                        load.force += pl.force_a();
                        load.d_position += pl.d_position.fixed_view::<3, 3>(0, 0);
                        load.d_velocity += pl.d_velocity.fixed_view::<3, 3>(0, 0);
                        load.contacts += pl.contacts;
                    }
                }
            }
            if load.is_touching() {
                self.touched.set(true);
                apply_body(&load, o, dt, r, j);
            }
        }
        for a in 0..k {
            for b in a + 1..k {
                let (ca, ma) = caps[a];
                let (cb, mb) = caps[b];
                if !ca.aabb().overlaps(&cb.aabb()) {
                    continue;
                }
                let pl = env.world.capsule_capsule_load(&ca, &ma, &cb, &mb);
                if !pl.is_touching() {
                    continue;
                }
                self.touched.set(true);
                let offs = [offset(a), offset(b)];
                for p in 0..6 {
                    let row = offs[p / 3] + p % 3;
                    r[row] -= dt * pl.force[p];
                    if j.wanted() {
                        for q in 0..6 {
                            let col = offs[q / 3] + q % 3;
                            j.add(row, col, -(dt * pl.d_position[(p, q)] + pl.d_velocity[(p, q)]));
                        }
                    }
                }
            }
        }
    }

    /// Contact loads on beam `b` (walls and discs) through its nodes; see the module docs.
    /// `ob` is the beam's first unknown, `sc` the (sin, cos) of its θ.
    #[allow(clippy::too_many_arguments)]
    pub fn add_beam_terms(
        &self,
        system: &System,
        b: usize,
        dt: f64,
        x: &[f64],
        sc: &[(f64, f64)],
        ob: usize,
        offset: impl Fn(usize) -> usize,
        r: &mut [f64],
        j: &mut impl JacAdd,
    ) {
        let env = self.env;
        let link = system.beams[b];
        let np = sc.len();
        let n_deg = np - 1;
        let pose_of = |i: usize| {
            let o = offset(i);
            (Vec2::new(x[o], x[o + 1]), x[o + 2])
        };
        let origin = beam_origin(system, link.start, pose_of);
        let mut nodes = Vec::with_capacity(np);
        beam_nodes(self.cum, origin, sc, &mut nodes);
        let old_nodes = &self.old_nodes[b];
        // The end nodes are the collars, covered by the microbots' capsules: the beam's contact
        // chain is its interior nodes (loads on node k of the chain act on node k + 1).
        let interior = &nodes[1..n_deg];
        let velocities: Vec<Vec2> =
            interior.iter().zip(&old_nodes[1..n_deg]).map(|(p, q)| (p - q) / dt).collect();
        let beam = Beam { nodes: interior, velocities: &velocities, radius: env.beam_radius };
        let mut bx = Aabb::from_points(interior[0], interior[0]);
        for p in interior {
            bx = bx.union(&Aabb::from_points(*p, *p));
        }
        let bx = bx.inflate(env.beam_radius);
        let mut loads = if env.walls_near(&bx).next().is_some() {
            env.beam_world.beam_wall_loads(&env.grid, &beam)
        } else {
            NodalLoads::zero(interior.len())
        };
        for disc in self.discs {
            let db = disc.aabb();
            if !db.overlaps(&bx) {
                continue;
            }
            for (k, (p, v)) in interior.iter().zip(&velocities).enumerate() {
                if let Some(load) = env.node_disc_load(*p, *v, disc, Vec2::zeros()) {
                    loads.add_node(k, &load);
                }
            }
        }
        if loads.contacts == 0 {
            return;
        }
        self.touched.set(true);
        loads.forces.insert(0, Vec2::zeros());
        loads.forces.push(Vec2::zeros());
        for blk in &mut loads.blocks {
            blk.row += 1;
            blk.col += 1;
        }
        self.apply_nodal(system, link, &loads, dt, x, sc, ob, n_deg, &offset, r, j);
    }

    #[allow(clippy::too_many_arguments)]
    fn apply_nodal(
        &self,
        system: &System,
        link: crate::system::BeamLink,
        loads: &NodalLoads,
        dt: f64,
        x: &[f64],
        sc: &[(f64, f64)],
        ob: usize,
        n_deg: usize,
        offset: &impl Fn(usize) -> usize,
        r: &mut [f64],
        j: &mut impl JacAdd,
    ) {
        let np = n_deg + 1;
        let cum = self.cum;
        // Residual: interior rows see n_i = n − Σ_k G_ik F_k with G_ik = C_ik / w_k.
        let g = |i: usize, k: usize| cum[i * np + k] / self.weights[k];
        let mut total = Vec2::zeros();
        for f in &loads.forces {
            total += f;
        }
        for i in 1..n_deg {
            let (s, c) = sc[i];
            let mut dn = Vec2::zeros();
            for (k, f) in loads.forces.iter().enumerate() {
                if f.x != 0.0 || f.y != 0.0 {
                    dn += g(i, k) * f;
                }
            }
            // −n_x s + n_y c with n → n − dn adds +dn_x s − dn_y c.
            r[ob + i] += dn.x * s - dn.y * c;
            j.add(ob + i, ob + i, dn.x * c + dn.y * s);
        }
        let end_body = match link.end {
            Anchor::Body(e) => Some(e),
            Anchor::Fixed { .. } => None,
        };
        if let Some(e) = end_body {
            let o = offset(e);
            let half = 0.5 * system.bodies[e].lambda;
            let (s, c) = x[o + 2].sin_cos();
            r[o] -= dt * total.x;
            r[o + 1] -= dt * total.y;
            r[o + 2] -= dt * half * (c * total.y - s * total.x);
            j.add(o + 2, o + 2, -dt * half * (-s * total.y - c * total.x));
        }
        if !j.wanted() {
            return;
        }
        // dF/dq over q = (θ_0 … θ_N, start body x, y, ψ): rows 2k + a.
        let start_body = match link.start {
            Anchor::Body(a) => Some(a),
            Anchor::Fixed { .. } => None,
        };
        let nq = np + 3;
        let mut dfdq = vec![0.0; 2 * np * nq];
        let (half_s, sin_s, cos_s) = match start_body {
            Some(a) => {
                let o = offset(a);
                let (s, c) = x[o + 2].sin_cos();
                (0.5 * system.bodies[a].lambda, s, c)
            }
            None => (0.0, 0.0, 0.0),
        };
        for blk in &loads.blocks {
            let a_mat = blk.d_position + blk.d_velocity / dt;
            let l = blk.col;
            for a in 0..2 {
                let row = (2 * blk.row + a) * nq;
                let (ax, ay) = (a_mat[(a, 0)], a_mat[(a, 1)]);
                for jj in 0..np {
                    let cl = cum[l * np + jj];
                    if cl != 0.0 {
                        let (s, c) = sc[jj];
                        dfdq[row + jj] += cl * (-ax * s + ay * c);
                    }
                }
                if start_body.is_some() {
                    dfdq[row + np] += ax;
                    dfdq[row + np + 1] += ay;
                    dfdq[row + np + 2] += half_s * (-ax * sin_s + ay * cos_s);
                }
            }
        }
        let col_of = |q: usize| -> Option<usize> {
            if q < np {
                Some(ob + q)
            } else {
                start_body.map(|a| offset(a) + (q - np))
            }
        };
        let active: Vec<usize> = (0..np).filter(|k| loads.blocks.iter().any(|b| b.row == *k)).collect();
        for i in 1..n_deg {
            let (s, c) = sc[i];
            for q in 0..nq {
                let Some(col) = col_of(q) else { continue };
                let mut v = 0.0;
                for &k in &active {
                    v += g(i, k) * (s * dfdq[2 * k * nq + q] - c * dfdq[(2 * k + 1) * nq + q]);
                }
                if v != 0.0 {
                    j.add(ob + i, col, v);
                }
            }
        }
        if let Some(e) = end_body {
            let o = offset(e);
            let half = 0.5 * system.bodies[e].lambda;
            let (s, c) = x[o + 2].sin_cos();
            for q in 0..nq {
                let Some(col) = col_of(q) else { continue };
                let (mut fx, mut fy) = (0.0, 0.0);
                for &k in &active {
                    fx += dfdq[2 * k * nq + q];
                    fy += dfdq[(2 * k + 1) * nq + q];
                }
                j.add(o, col, -dt * fx);
                j.add(o + 1, col, -dt * fy);
                j.add(o + 2, col, -dt * half * (c * fy - s * fx));
            }
        }
    }
}

fn apply_body(load: &BodyLoad, o: usize, dt: f64, r: &mut [f64], j: &mut impl JacAdd) {
    for a in 0..3 {
        r[o + a] -= dt * load.force[a];
        if j.wanted() {
            for b in 0..3 {
                j.add(o + a, o + b, -(dt * load.d_position[(a, b)] + load.d_velocity[(a, b)]));
            }
        }
    }
}

/// The bots after their solve, as the discs see them.
pub(crate) struct BotsAfter<'a> {
    pub capsules: &'a [(Capsule, Motion)],
    /// The capsules' boxes.
    pub boxes: &'a [Aabb],
    /// Each beam's interior nodes and their velocities.
    pub beams: &'a [(Vec<Vec2>, Vec<Vec2>)],
}

/// Force on disc `i` at `x` (all discs' positions) with velocity `v`, from walls, bots, beams and
/// other discs; with the 2×2 derivative blocks wrt its own position and velocity and the
/// disc–disc coupling blocks (other disc index, ∂F_i/∂x_other, ∂F_i/∂v_other).
#[allow(clippy::type_complexity)]
fn disc_force(
    env: &Environment,
    i: usize,
    pos: &[Vec2],
    vel: &[Vec2],
    bots: &BotsAfter,
) -> (
    Vec2,
    nalgebra::Matrix2<f64>,
    nalgebra::Matrix2<f64>,
    Vec<(usize, nalgebra::Matrix2<f64>, nalgebra::Matrix2<f64>)>,
    bool,
) {
    let world = &env.world;
    let radius = world.discs[i].disc.radius;
    let disc = Disc::new(pos[i], radius);
    let v = vel[i];
    let bx = disc.aabb();
    let mut load = world.disc_wall_load(&env.grid, &disc, v);
    let mut touching = load.is_touching();
    let mut couple = Vec::new();
    for ((cap, motion), cb) in bots.capsules.iter().zip(bots.boxes) {
        if cb.overlaps(&bx) {
            let pl = world.capsule_disc_load(cap, motion, &disc, v);
            if pl.is_touching() {
                touching = true;
                load.force += pl.force_b();
                load.d_position += pl.d_position.fixed_view::<3, 3>(3, 3);
                load.d_velocity += pl.d_velocity.fixed_view::<3, 3>(3, 3);
            }
        }
    }
    for (nodes, velocities) in bots.beams {
        for (p, pv) in nodes.iter().zip(velocities) {
            // The same primitive as the bots' solve, seen from the disc (action and reaction).
            let node = Disc::new(*p, env.beam_radius);
            if !node.aabb().overlaps(&bx) {
                continue;
            }
            let pl = bucklebot_contact::loads::disc_disc(
                &disc,
                v,
                &node,
                *pv,
                &env.beam_world.params.normal,
                &env.beam_world.params.friction(PairKind::BeamDisc),
            );
            if pl.is_touching() {
                touching = true;
                add_own_block(&mut load, &pl);
            }
        }
    }
    for (k, other) in world.discs.iter().enumerate() {
        if k == i {
            continue;
        }
        let od = Disc::new(pos[k], other.disc.radius);
        if !od.aabb().overlaps(&bx) {
            continue;
        }
        let pl = world.disc_disc_load(&disc, v, &od, vel[k]);
        if pl.is_touching() {
            touching = true;
            add_own_block(&mut load, &pl);
            couple.push((
                k,
                pl.d_position.fixed_view::<2, 2>(0, 3).into_owned(),
                pl.d_velocity.fixed_view::<2, 2>(0, 3).into_owned(),
            ));
        }
    }
    let dp = load.d_position.fixed_view::<2, 2>(0, 0).into_owned();
    let dv = load.d_velocity.fixed_view::<2, 2>(0, 0).into_owned();
    (Vec2::new(load.force[0], load.force[1]), dp, dv, couple, touching)
}

/// Adds body A's translational part of a pair load (a disc's own force and 2×2 blocks) to `load`.
fn add_own_block(load: &mut BodyLoad, pl: &bucklebot_contact::loads::PairLoad) {
    load.force[0] += pl.force[0];
    load.force[1] += pl.force[1];
    for a in 0..2 {
        for b in 0..2 {
            load.d_position[(a, b)] += pl.d_position[(a, b)];
            load.d_velocity[(a, b)] += pl.d_velocity[(a, b)];
        }
    }
}

/// The discs' implicit step: returns their new positions and velocities. Inactive discs (no
/// force, at rest) stay put; a disc enters the solve when it feels a force at the current
/// configuration, and the set grows until no resting disc is loaded.
pub(crate) fn step_discs(
    env: &Environment,
    old: &State,
    bots: &BotsAfter,
    dt: f64,
    inertia: f64,
) -> Result<(Vec<Vec2>, Vec<Vec2>), String> {
    let nd = env.world.discs.len();
    let old_pos: Vec<Vec2> = (0..nd).map(|i| old.discs[i]).collect();
    let old_vel: Vec<Vec2> = (0..nd).map(|i| old.disc_velocities[i]).collect();
    let mut pos = old_pos.clone();
    let mut vel = vec![Vec2::zeros(); nd];
    let mut active = vec![false; nd];
    // Seeds: discs near a bot or that moved.
    let mut reach: Option<Aabb> = None;
    for b in bots.boxes {
        reach = Some(reach.map_or(*b, |r| r.union(b)));
    }
    for (nodes, _) in bots.beams {
        for p in nodes {
            let b = Aabb::from_points(*p, *p).inflate(env.beam_radius);
            reach = Some(reach.map_or(b, |r| r.union(&b)));
        }
    }
    for i in 0..nd {
        let d = env.world.discs[i];
        let moved = old_vel[i] != Vec2::zeros();
        let near = reach.is_some_and(|r| r.overlaps(&Disc::new(pos[i], d.disc.radius).aabb()));
        if moved || near {
            let (f, ..) = disc_force(env, i, &pos, &vel, bots);
            if moved || f != Vec2::zeros() {
                active[i] = true;
            }
        }
    }
    for _round in 0..nd + 1 {
        let idx: Vec<usize> = (0..nd).filter(|&i| active[i]).collect();
        if idx.is_empty() {
            break;
        }
        solve_active(env, &idx, &old_pos, &old_vel, &mut pos, &mut vel, bots, dt, inertia)?;
        // Resting neighbours of the moved discs that now feel a force join.
        let mut grew = false;
        for i in 0..nd {
            if active[i] {
                continue;
            }
            let di = Disc::new(pos[i], env.world.discs[i].disc.radius).aabb();
            let near_moved =
                idx.iter().any(|&k| Disc::new(pos[k], env.world.discs[k].disc.radius).aabb().overlaps(&di));
            if near_moved {
                let (f, ..) = disc_force(env, i, &pos, &vel, bots);
                if f != Vec2::zeros() {
                    active[i] = true;
                    grew = true;
                }
            }
        }
        if !grew {
            break;
        }
    }
    // Tunnelling guard for the discs.
    for i in 0..nd {
        if pos[i] == old_pos[i] {
            continue;
        }
        let path = Segment::new(old_pos[i], pos[i]);
        let radius = env.world.discs[i].disc.radius;
        let q = path.aabb().inflate(radius);
        for w in env.walls_near(&q) {
            if segments_cross(&path, w) {
                return Err(format!("disc {i} crossed a wall"));
            }
        }
    }
    Ok((pos, vel))
}

#[allow(clippy::too_many_arguments)]
fn solve_active(
    env: &Environment,
    idx: &[usize],
    old_pos: &[Vec2],
    old_vel: &[Vec2],
    pos: &mut [Vec2],
    vel: &mut [Vec2],
    bots: &BotsAfter,
    dt: f64,
    inertia: f64,
) -> Result<(), String> {
    let na = idx.len();
    let mut slot = vec![usize::MAX; pos.len()];
    for (a, &i) in idx.iter().enumerate() {
        slot[i] = a;
    }
    let mut rhs = DVector::zeros(2 * na);
    let mut jac = DMatrix::zeros(2 * na, 2 * na);
    for iter in 0..60 {
        jac.fill(0.0);
        for &i in idx {
            vel[i] = (pos[i] - old_pos[i]) / dt;
        }
        for (a, &i) in idx.iter().enumerate() {
            let d = env.world.discs[i];
            let (f, dp, dv, couple, _) = disc_force(env, i, pos, vel, bots);
            // Mass relative to the microbot's M: the mass term is mass · ζ⁻² (DiscBody docs).
            let mass = d.mass * inertia;
            let res = mass * (vel[i] - old_vel[i]) + d.drag * (pos[i] - old_pos[i]) - dt * f;
            rhs[2 * a] = -res.x;
            rhs[2 * a + 1] = -res.y;
            let diag = mass / dt + d.drag;
            for p in 0..2 {
                jac[(2 * a + p, 2 * a + p)] += diag;
                for q in 0..2 {
                    jac[(2 * a + p, 2 * a + q)] -= dt * dp[(p, q)] + dv[(p, q)];
                }
            }
            for (k, cp, cv) in couple {
                let b = slot[k];
                if b == usize::MAX {
                    continue;
                }
                for p in 0..2 {
                    for q in 0..2 {
                        jac[(2 * a + p, 2 * b + q)] -= dt * cp[(p, q)] + cv[(p, q)];
                    }
                }
            }
        }
        let lu = jac.clone().lu();
        let Some(delta) = lu.solve(&rhs) else {
            return Err("singular disc Jacobian".into());
        };
        let mut biggest = 0.0_f64;
        for (a, &i) in idx.iter().enumerate() {
            let mut dx = Vec2::new(delta[2 * a], delta[2 * a + 1]);
            let radius = env.world.discs[i].disc.radius;
            let norm = dx.norm();
            if norm > 0.25 * radius {
                dx *= 0.25 * radius / norm;
            }
            biggest = biggest.max(dx.norm());
            pos[i] += dx;
        }
        if !biggest.is_finite() {
            return Err("disc update is not finite".into());
        }
        if biggest < 1e-12 + 1e-10 * dt {
            for &i in idx {
                vel[i] = (pos[i] - old_pos[i]) / dt;
            }
            let _ = iter;
            return Ok(());
        }
    }
    Err("disc Newton did not converge".into())
}

/// Whether two segments intersect (touching counts), by exact orientation tests.
fn segments_cross(p: &Segment, q: &Segment) -> bool {
    let orient = |a: Vec2, b: Vec2, c: Vec2| {
        let v = (b - a).perp(&(c - a));
        if v > 0.0 {
            1
        } else if v < 0.0 {
            -1
        } else {
            0
        }
    };
    let on = |a: Vec2, b: Vec2, c: Vec2| {
        c.x >= a.x.min(b.x) && c.x <= a.x.max(b.x) && c.y >= a.y.min(b.y) && c.y <= a.y.max(b.y)
    };
    let (d1, d2) = (orient(q.a, q.b, p.a), orient(q.a, q.b, p.b));
    let (d3, d4) = (orient(p.a, p.b, q.a), orient(p.a, p.b, q.b));
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && on(q.a, q.b, p.a))
        || (d2 == 0 && on(q.a, q.b, p.b))
        || (d3 == 0 && on(p.a, p.b, q.a))
        || (d4 == 0 && on(p.a, p.b, q.b))
}

/// Cores closer than this (ℓ) count as met: far beyond any physical penetration, and it catches
/// the nearly collinear overlaps that exact orientation tests miss by round-off.
const CORE_MET: f64 = 1e-9;

/// Whether two segments cross or (nearly) touch.
fn segments_meet(p: &Segment, q: &Segment) -> bool {
    segments_cross(p, q) || segment_segment(p, q).distance < CORE_MET
}

/// Rejects a bot configuration that a wall cuts: a microbot's core on or across a wall, a beam
/// element crossing one, or a centre / node path crossing one; two microbots whose cores touch;
/// a microbot whose core reaches a disc's centre.
pub(crate) fn check_bots(
    env: &Environment,
    old_caps: &[Capsule],
    new_caps: &[Capsule],
    old_nodes: &[Vec<Vec2>],
    new_nodes: &[Vec<Vec2>],
    discs: &[Disc],
) -> Result<(), String> {
    let boxes: Vec<Aabb> = new_caps.iter().map(Capsule::aabb).collect();
    let swept: Vec<Aabb> = boxes.iter().zip(old_caps).map(|(b, a)| b.union(&a.aabb())).collect();
    for (i, a) in new_caps.iter().enumerate() {
        for (k, b) in new_caps.iter().enumerate().skip(i + 1) {
            if boxes[i].overlaps(&boxes[k]) && segments_meet(&a.axis(), &b.axis()) {
                return Err(format!("the cores of microbots {i} and {k} met"));
            }
            // Near each other, neither may jump by more than the smaller radius relative to the
            // other: two capsules cannot then pass through each other between two checks.
            if swept[i].overlaps(&swept[k]) {
                let rel = (b.center - a.center) - (old_caps[k].center - old_caps[i].center);
                let turn = (b.angle - old_caps[k].angle).abs() * (b.half_length + b.radius)
                    + (a.angle - old_caps[i].angle).abs() * (a.half_length + a.radius);
                if rel.norm() + turn > a.radius.min(b.radius) {
                    return Err(format!("microbots {i} and {k} moved too far relative to each other"));
                }
            }
        }
        for d in discs {
            if swept[i].overlaps(&d.aabb()) {
                let moved = (a.center - old_caps[i].center).norm()
                    + (a.angle - old_caps[i].angle).abs() * (a.half_length + a.radius);
                if moved > a.radius.min(d.radius) {
                    return Err(format!("microbot {i} moved too far next to a disc"));
                }
            }
        }
        for (k, d) in discs.iter().enumerate() {
            if boxes[i].contains(d.center)
                && bucklebot_contact::geometry::point_segment(d.center, &a.axis()).distance < CORE_MET
            {
                return Err(format!("microbot {i}'s core reached the centre of disc {k}"));
            }
        }
    }
    for (i, (a, b)) in old_caps.iter().zip(new_caps).enumerate() {
        let q = boxes[i].union(&a.aabb());
        let path = Segment::new(a.center, b.center);
        for w in env.walls_near(&q) {
            if segments_meet(&b.axis(), w) {
                return Err(format!("microbot {i}'s core reached a wall"));
            }
            if segments_cross(&path, w) {
                return Err(format!("microbot {i} crossed a wall"));
            }
        }
    }
    for (bi, (old, new)) in old_nodes.iter().zip(new_nodes).enumerate() {
        // Interior chain only (the end nodes are the collars, inside the capsules' reach).
        let m = new.len();
        if m < 4 {
            continue;
        }
        for k in 1..m - 1 {
            let path = Segment::new(old[k], new[k]);
            let seg = Segment::new(new[k], new[(k + 1).min(m - 2)]);
            let q = seg.aabb().union(&path.aabb());
            for w in env.walls_near(&q) {
                if k + 1 < m - 1 && segments_meet(&seg, w) {
                    return Err(format!("beam {bi} element {k} crosses a wall"));
                }
                if segments_cross(&path, w) {
                    return Err(format!("beam {bi} node {k} crossed a wall"));
                }
            }
        }
    }
    Ok(())
}
