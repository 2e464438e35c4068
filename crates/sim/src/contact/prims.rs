//! The contact primitives of a configuration: what touches what, found by a broad phase, and each
//! evaluated at any configuration (for the loads, and for the Newton guard's before/after
//! comparison).

use super::boxes::BoxIndex;
use super::chain::Chain;
use super::{capsule_at, ContactLaws, Environment, COLLAR_EXCLUSION, SELF_SEPARATION, WALL_END_RADIUS};
use crate::layout::Layout;
use crate::system::{Anchor, State, System};
use bucklebot_contact::geometry::{perp, Aabb, Capsule, Disc, Vec2};
use bucklebot_contact::kernel::{
    point_segment_load, point_segment_load_held, ContactLoad, PointSide, SegmentSide,
};
use bucklebot_contact::law::{Friction, NormalLaw, PairKind};

/// One contact primitive, named by the two things it joins.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Prim {
    /// End `end` (0 rear, 1 front) of microbot `body`'s core (with its radius) against wall
    /// `wall`.
    BodyEndWall { body: u32, end: u8, wall: u32 },
    /// Wall end `vertex` (an entry of the environment's distinct vertices) against microbot
    /// `body`'s core.
    VertexBody { vertex: u32, body: u32 },
    /// End `end` of microbot `a`'s core against microbot `b`'s core.
    BodyEndBody { a: u32, end: u8, b: u32 },
    /// Disc `disc` against microbot `body`'s core.
    DiscBody { disc: u32, body: u32 },
    /// Chain point `point` of beam `beam` against wall `wall`.
    PointWall { beam: u32, point: u32, wall: u32 },
    /// Chain point (`beam`, `point`) against chain point (`beam2`, `point2`).
    PointPoint { beam: u32, point: u32, beam2: u32, point2: u32 },
    /// Chain point against microbot `body`'s core.
    PointBody { beam: u32, point: u32, body: u32 },
    /// Chain point against disc `disc`.
    PointDisc { beam: u32, point: u32, disc: u32 },
    /// Wall end `vertex`, rounded to a disc of [`super::WALL_END_RADIUS`] contact radii,
    /// against chain point `point` of `beam`: the rounding keeps a wall's end from reaching the
    /// chain's centre line between two points (where it would meet the chain's polyline at a
    /// depth of 1.5 r instead of 0.87 r), and the contact is smooth as the end slides along.
    VertexPoint { vertex: u32, beam: u32, point: u32 },
}

/// What a side of a primitive moves: nothing fixed, a body's (x, y, ψ), or a chain point's (x, y).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    /// A wall, a wall end, or a disc (fixed during the bots' solve).
    Fixed,
    /// Body `i`.
    Body(usize),
    /// Chain point (beam, point).
    Point(usize, usize),
}

impl Prim {
    /// Whether the primitive involves the beam (its law is the beam's).
    pub fn is_beam(&self) -> bool {
        matches!(
            self,
            Prim::PointWall { .. }
                | Prim::PointPoint { .. }
                | Prim::PointBody { .. }
                | Prim::PointDisc { .. }
                | Prim::VertexPoint { .. }
        )
    }

    /// The friction kind.
    pub fn kind(&self) -> PairKind {
        match self {
            Prim::BodyEndWall { .. } | Prim::VertexBody { .. } => PairKind::MicrobotWall,
            Prim::BodyEndBody { .. } => PairKind::MicrobotMicrobot,
            Prim::DiscBody { .. } => PairKind::MicrobotDisc,
            Prim::PointWall { .. } | Prim::VertexPoint { .. } => PairKind::BeamWall,
            Prim::PointPoint { .. } => PairKind::BeamBeam,
            Prim::PointBody { .. } => PairKind::BeamMicrobot,
            Prim::PointDisc { .. } => PairKind::BeamDisc,
        }
    }

    /// The point side's and the segment side's parts.
    pub fn parts(&self) -> (Part, Part) {
        let u = |v: u32| v as usize;
        match *self {
            Prim::BodyEndWall { body, .. } => (Part::Body(u(body)), Part::Fixed),
            Prim::VertexBody { body, .. } => (Part::Fixed, Part::Body(u(body))),
            Prim::BodyEndBody { a, b, .. } => (Part::Body(u(a)), Part::Body(u(b))),
            Prim::DiscBody { body, .. } => (Part::Fixed, Part::Body(u(body))),
            Prim::PointWall { beam, point, .. } => (Part::Point(u(beam), u(point)), Part::Fixed),
            Prim::PointPoint { beam, point, beam2, point2 } => {
                (Part::Point(u(beam), u(point)), Part::Point(u(beam2), u(point2)))
            }
            Prim::PointBody { beam, point, body } => (Part::Point(u(beam), u(point)), Part::Body(u(body))),
            Prim::PointDisc { beam, point, .. } => (Part::Point(u(beam), u(point)), Part::Fixed),
            Prim::VertexPoint { beam, point, .. } => (Part::Point(u(beam), u(point)), Part::Fixed),
        }
    }
}

/// The shapes of one configuration: capsules, chain points with the (sin, cos) of each beam's θ,
/// and the boxes of the chains' blocks.
#[derive(Debug, Clone, Default)]
pub(crate) struct Snapshot {
    /// One capsule per body.
    pub caps: Vec<Capsule>,
    /// One chain per beam.
    pub chains: Vec<Vec<Vec2>>,
    /// (sin θ_j, cos θ_j) per beam.
    pub sc: Vec<Vec<(f64, f64)>>,
    /// Boxes of the chain blocks per beam (not inflated).
    pub blocks: Vec<Vec<Aabb>>,
}

impl Snapshot {
    /// Fills the snapshot from the step's unknowns `x`.
    pub fn fill(&mut self, system: &System, env: &Environment, chain: &Chain, layout: &Layout, x: &[f64]) {
        let pose = |i: usize| {
            let o = layout.body(i);
            (Vec2::new(x[o], x[o + 1]), x[o + 2])
        };
        self.caps.clear();
        for (i, body) in system.bodies.iter().enumerate() {
            let (c, a) = pose(i);
            self.caps.push(capsule_at(body, env.microbot_width, c, a));
        }
        let nb = system.beams.len();
        self.chains.resize_with(nb, Vec::new);
        self.sc.resize_with(nb, Vec::new);
        self.blocks.resize_with(nb, Vec::new);
        for (b, link) in system.beams.iter().enumerate() {
            let ob = layout.beam(b);
            let sc = &mut self.sc[b];
            sc.clear();
            sc.extend(x[ob..ob + layout.np].iter().map(|t| t.sin_cos()));
            let origin = match link.start {
                Anchor::Body(i) => {
                    let (c, a) = pose(i);
                    c + 0.5 * system.bodies[i].lambda * Vec2::new(a.cos(), a.sin())
                }
                Anchor::Fixed { position, .. } => position,
            };
            chain.points(origin, sc, &mut self.chains[b]);
            Chain::blocks(&self.chains[b], &mut self.blocks[b]);
        }
    }

    /// The snapshot of a state.
    pub fn of_state(system: &System, env: &Environment, chain: &Chain, state: &State) -> Self {
        let layout = Layout::new(chain.np, system.beams.len(), system.bodies.len());
        let mut x = vec![0.0; layout.len()];
        for (b, beam) in state.beams.iter().enumerate() {
            let ob = layout.beam(b);
            x[ob..ob + layout.np].copy_from_slice(&beam.theta);
        }
        for (i, pose) in state.poses.iter().enumerate() {
            let o = layout.body(i);
            x[o] = pose.position.x;
            x[o + 1] = pose.position.y;
            x[o + 2] = pose.angle;
        }
        let mut out = Self::default();
        out.fill(system, env, chain, &layout, &x);
        out
    }
}

/// Everything fixed during one step that the primitives need: the environment, the system, the
/// chain, the configuration at the start of the step (for velocities), and the discs as the
/// bots' solve sees them.
#[derive(Clone, Copy)]
pub(crate) struct Scene<'a> {
    pub env: &'a Environment,
    pub system: &'a System,
    pub chain: &'a Chain,
    pub laws: &'a ContactLaws,
    /// The configuration at the start of the step.
    pub old: &'a Snapshot,
    /// Discs (obstacles of the bots' solve).
    pub discs: &'a [Disc],
    /// Their velocities.
    pub disc_velocities: &'a [Vec2],
    /// Δt (T_o).
    pub dt: f64,
    /// Friction held at given slips (`None`: implicit friction): see [`HeldSlips`].
    pub held: Option<&'a HeldSlips>,
}

/// The slip velocity at which each primitive's friction is evaluated in a solve with friction
/// held ([`point_segment_load_held`]; a primitive not listed is held at zero slip, no friction):
/// the last resort of a step whose implicit friction Newton cannot solve
/// ([`crate::Stepper::held_friction_steps`]).
pub(crate) type HeldSlips = std::collections::HashMap<Prim, f64>;

/// The discs whose boxes overlap the box swept by the move from `a` to `b` (every microbot's
/// box at both ends, every beam block's grown by `r`), in index order, with their boxes: a part's
/// swept box lies inside it, so the per-part loops over discs run over this short list and find
/// the same discs in the same order.
pub(crate) fn discs_near_move(discs: &[Disc], a: &Snapshot, b: &Snapshot, r: f64) -> Vec<(usize, Aabb)> {
    if discs.is_empty() {
        return Vec::new();
    }
    let caps = a.caps.iter().zip(&b.caps).map(|(p, q)| p.aabb().union(&q.aabb()));
    let blocks =
        a.blocks.iter().zip(&b.blocks).flat_map(|(pa, pb)| pa.iter().zip(pb).map(|(p, q)| p.union(q)));
    let Some(region) = caps.chain(blocks.map(|q| q.inflate(r))).reduce(|p, q| p.union(&q)) else {
        return Vec::new();
    };
    discs.iter().map(Disc::aabb).enumerate().filter(|(_, d)| d.overlaps(&region)).collect()
}

/// Geometry and motion of one primitive at one configuration, as the kernel takes it.
pub(crate) struct Sides {
    pub p: Vec2,
    pub r_p: f64,
    pub side_p: PointSide,
    pub a: Vec2,
    pub b: Vec2,
    pub r_s: f64,
    pub side_s: SegmentSide,
}

impl Scene<'_> {
    fn body_motion(&self, snap: &Snapshot, i: usize) -> (Vec2, Vec2, f64) {
        let c = &snap.caps[i];
        let o = &self.old.caps[i];
        (c.center, (c.center - o.center) / self.dt, (c.angle - o.angle) / self.dt)
    }

    fn point_motion(&self, snap: &Snapshot, b: usize, m: usize) -> (Vec2, Vec2) {
        let p = snap.chains[b][m];
        (p, (p - self.old.chains[b][m]) / self.dt)
    }

    /// The kernel's inputs for `prim` at `snap`.
    pub fn sides(&self, prim: &Prim, snap: &Snapshot) -> Sides {
        let r = self.env.beam_radius;
        let rigid_p = |i: usize| {
            let (center, velocity, angular_velocity) = self.body_motion(snap, i);
            PointSide::Rigid { center, velocity, angular_velocity }
        };
        let rigid_s = |i: usize| {
            let (center, velocity, angular_velocity) = self.body_motion(snap, i);
            SegmentSide::Rigid { center, velocity, angular_velocity }
        };
        let end = |cap: &Capsule, e: u8| if e == 0 { cap.rear() } else { cap.front() };
        // A point side against a segment (a, b) of radius r_s, or against a capsule's core.
        let on =
            |p: Vec2, r_p: f64, side_p: PointSide, (a, b): (Vec2, Vec2), r_s: f64, side_s: SegmentSide| {
                Sides { p, r_p, side_p, a, b, r_s, side_s }
            };
        let core = |cap: &Capsule| (cap.rear(), cap.front());
        let beam_point = |beam: u32, point: u32| {
            let (p, v) = self.point_motion(snap, beam as usize, point as usize);
            (p, PointSide::Point { velocity: v })
        };
        match *prim {
            Prim::BodyEndWall { body, end: e, wall } => {
                let cap = &snap.caps[body as usize];
                let w = self.env.wall(wall as usize);
                on(end(cap, e), cap.radius, rigid_p(body as usize), (w.a, w.b), 0.0, SegmentSide::Fixed)
            }
            Prim::VertexBody { vertex, body } => {
                let cap = &snap.caps[body as usize];
                let v = self.env.vertex(vertex as usize);
                on(v, 0.0, PointSide::Fixed, core(cap), cap.radius, rigid_s(body as usize))
            }
            Prim::BodyEndBody { a, end: e, b } => {
                let (ca, cb) = (&snap.caps[a as usize], &snap.caps[b as usize]);
                on(end(ca, e), ca.radius, rigid_p(a as usize), core(cb), cb.radius, rigid_s(b as usize))
            }
            Prim::DiscBody { disc, body } => {
                let d = &self.discs[disc as usize];
                let cap = &snap.caps[body as usize];
                let side_p = PointSide::Point { velocity: self.disc_velocities[disc as usize] };
                on(d.center, d.radius, side_p, core(cap), cap.radius, rigid_s(body as usize))
            }
            Prim::PointWall { beam, point, wall } => {
                let (p, side_p) = beam_point(beam, point);
                let w = self.env.wall(wall as usize);
                on(p, r, side_p, (w.a, w.b), 0.0, SegmentSide::Fixed)
            }
            Prim::PointPoint { beam, point, beam2, point2 } => {
                let (p, side_p) = beam_point(beam, point);
                let (q, w) = self.point_motion(snap, beam2 as usize, point2 as usize);
                on(p, r, side_p, (q, q), r, SegmentSide::Point { velocity: w })
            }
            Prim::PointBody { beam, point, body } => {
                let (p, side_p) = beam_point(beam, point);
                let cap = &snap.caps[body as usize];
                on(p, r, side_p, core(cap), cap.radius, rigid_s(body as usize))
            }
            Prim::VertexPoint { vertex, beam, point } => {
                let (p, side_p) = beam_point(beam, point);
                let q = self.env.vertex(vertex as usize);
                on(p, r, side_p, (q, q), WALL_END_RADIUS * r, SegmentSide::Fixed)
            }
            Prim::PointDisc { beam, point, disc } => {
                let (p, side_p) = beam_point(beam, point);
                let d = &self.discs[disc as usize];
                let side_s = SegmentSide::Point { velocity: self.disc_velocities[disc as usize] };
                on(p, r, side_p, (d.center, d.center), d.radius, side_s)
            }
        }
    }

    /// The normal law and friction of `prim`.
    pub fn law(&self, prim: &Prim) -> (NormalLaw, Friction) {
        let law = if prim.is_beam() { self.laws.beam } else { self.laws.rigid };
        (law, self.env.world.params.friction(prim.kind()))
    }

    /// The depth at which `prim`'s law carries its design force (the scene's laws are its
    /// environment's).
    pub fn design_depth(&self, prim: &Prim) -> f64 {
        self.env.design_depth(prim.is_beam())
    }

    /// The primitive's load at `snap`, or `None` if its shapes do not overlap.
    pub fn eval(&self, prim: &Prim, snap: &Snapshot) -> Option<ContactLoad> {
        let s = self.sides(prim, snap);
        let (law, friction) = self.law(prim);
        match self.held {
            None => point_segment_load(s.p, s.r_p, s.side_p, s.a, s.b, s.r_s, s.side_s, &law, &friction),
            Some(held) => {
                let slip = held.get(prim).copied().unwrap_or(0.0);
                point_segment_load_held(
                    s.p, s.r_p, s.side_p, s.a, s.b, s.r_s, s.side_s, &law, &friction, slip,
                )
            }
        }
    }

    /// Penetration (negative: gap) and slip speed of `prim` at `snap`, as the kernel defines them,
    /// with the unit normal (from the segment side toward the point side).
    pub fn kinematics(&self, prim: &Prim, snap: &Snapshot) -> (f64, f64, Vec2) {
        let s = self.sides(prim, snap);
        let l = s.b - s.a;
        let ll = l.norm_squared();
        let t = if ll > 0.0 { ((s.p - s.a).dot(&l) / ll).clamp(0.0, 1.0) } else { 0.0 };
        let delta = s.p - s.a - t * l;
        let d = delta.norm();
        let depth = s.r_p + s.r_s - d;
        let n = if d > 0.0 {
            delta / d
        } else if ll > 0.0 {
            perp(l) / ll.sqrt()
        } else {
            Vec2::x()
        };
        let c = s.p - 0.5 * delta + 0.5 * (s.r_s - s.r_p) * n;
        let vp = match s.side_p {
            PointSide::Fixed => Vec2::zeros(),
            PointSide::Point { velocity } => velocity,
            PointSide::Rigid { center, velocity, angular_velocity } => {
                velocity + angular_velocity * perp(c - center)
            }
        };
        let vs = match s.side_s {
            SegmentSide::Fixed => Vec2::zeros(),
            SegmentSide::Point { velocity } => velocity,
            SegmentSide::Rigid { center, velocity, angular_velocity } => {
                velocity + angular_velocity * perp(c - center)
            }
            SegmentSide::Nodes { velocity_a, velocity_b } => (1.0 - t) * velocity_a + t * velocity_b,
        };
        (depth, perp(n).dot(&(vp - vs)), n)
    }

    /// Penetration of `prim` at `snap` measured along the unit normal `normal` (of another
    /// configuration): r_p + r_s − (p − c)·normal with c the closest core point. Unlike the
    /// distance, it keeps growing when the point side passes to the other side of the segment
    /// (a two-sided wall, another part of the beam).
    pub fn signed_depth(&self, prim: &Prim, snap: &Snapshot, normal: Vec2) -> f64 {
        let s = self.sides(prim, snap);
        let l = s.b - s.a;
        let ll = l.norm_squared();
        let t = if ll > 0.0 { ((s.p - s.a).dot(&l) / ll).clamp(0.0, 1.0) } else { 0.0 };
        let delta = s.p - s.a - t * l;
        s.r_p + s.r_s - delta.dot(&normal)
    }

    /// Whether chain point `m` of beam `b` is next to the collar of body `i` (no contact between
    /// them; see [`COLLAR_EXCLUSION`]).
    pub fn at_own_collar(&self, b: usize, m: usize, i: usize) -> bool {
        let link = self.system.beams[b];
        let reach = COLLAR_EXCLUSION * self.env.beam_radius;
        let s = self.chain.s[m];
        (link.start == Anchor::Body(i) && s < reach) || (link.end == Anchor::Body(i) && s > 1.0 - reach)
    }

    /// Whether chain points `m` and `n` of one beam are too close along it to repel.
    pub fn neighbours(&self, m: usize, n: usize) -> bool {
        (self.chain.s[m] - self.chain.s[n]).abs() < SELF_SEPARATION * self.env.beam_radius
    }

    /// The first chain point after `m` that is not its [neighbour](Self::neighbours) (the chain's
    /// length if none is): the points are in increasing arc length, so every later point is not
    /// a neighbour either, and a loop over the pairs (m, n > m) of one beam may start there.
    pub fn first_beyond(&self, m: usize) -> usize {
        let len = self.chain.s.len();
        (m + 1..len).find(|&n| !self.neighbours(m, n)).unwrap_or(len)
    }

    /// Every primitive whose shapes' boxes overlap at `snap`, into `out` (cleared first).
    pub fn collect(&self, snap: &Snapshot, out: &mut Vec<Prim>) {
        self.collect_swept(snap, snap, out);
    }

    /// Every primitive whose shapes' boxes, swept from configuration `a` to `b`, overlap: the
    /// candidates of a move (for the Newton filters, which must see a contact that a move jumps
    /// into or through), into `out` (cleared first).
    pub fn collect_swept(&self, a: &Snapshot, b: &Snapshot, out: &mut Vec<Prim>) {
        out.clear();
        let r = self.env.beam_radius;
        // Each chain point's box swept from a to b, grown by the radius.
        let point_boxes = a
            .chains
            .iter()
            .zip(&b.chains)
            .map(|(ca, cb)| {
                ca.iter().zip(cb).map(|(pa, pb)| Aabb::from_points(*pa, *pb).inflate(r)).collect()
            })
            .collect();
        let caps =
            BoxIndex::new(a.caps.iter().zip(&b.caps).map(|(p, q)| p.aabb().union(&q.aabb())).collect());
        let blocks = BlockIndex::new(a, b, r);
        let near_discs = discs_near_move(self.discs, a, b, r);
        let sw = Sweep { a, b, r, point_boxes, near_discs, caps, blocks };
        self.collect_bodies(&sw, out);
        self.collect_chains(&sw, out);
        self.collect_wall_ends(&sw, out);
        self.collect_beam_pairs(&sw, out);
    }

    /// [`collect_swept`](Self::collect_swept)'s microbots: against the walls and wall ends, each
    /// other and the discs.
    fn collect_bodies(&self, sw: &Sweep, out: &mut Vec<Prim>) {
        let (a, b, env) = (sw.a, sw.b, self.env);
        let u = |v: usize| v as u32;
        let mut near: Vec<usize> = Vec::new();
        let mut verts: Vec<u32> = Vec::new();
        let mut near_caps: Vec<usize> = Vec::new();
        let cap_box = |i: usize| sw.caps.boxes()[i];
        let end_box = |i: usize, e: u8| {
            let end = |c: &Capsule| if e == 0 { c.rear() } else { c.front() };
            let (pa, pb) = (end(&a.caps[i]), end(&b.caps[i]));
            Aabb::from_points(pa, pa).union(&Aabb::from_points(pb, pb)).inflate(b.caps[i].radius)
        };
        let near_discs = &sw.near_discs;
        for i in 0..b.caps.len() {
            let bx = cap_box(i);
            near.clear();
            near.extend(env.walls_near(&bx));
            verts.clear();
            for &w in &near {
                let wb = env.wall(w).aabb();
                for e in 0..2u8 {
                    if end_box(i, e).overlaps(&wb) {
                        out.push(Prim::BodyEndWall { body: u(i), end: e, wall: u(w) });
                    }
                }
                verts.extend(env.wall_vertices(w));
            }
            verts.sort_unstable();
            verts.dedup();
            for &v in &verts {
                if bx.contains(env.vertex(v as usize)) {
                    out.push(Prim::VertexBody { vertex: v, body: u(i) });
                }
            }
            sw.caps.overlapping_from(i + 1, &bx, &mut near_caps);
            for &k in &near_caps {
                for e in 0..2u8 {
                    out.push(Prim::BodyEndBody { a: u(i), end: e, b: u(k) });
                    out.push(Prim::BodyEndBody { a: u(k), end: e, b: u(i) });
                }
            }
            for &(d, db) in near_discs {
                if bx.overlaps(&db) {
                    out.push(Prim::DiscBody { disc: u(d), body: u(i) });
                }
            }
        }
    }

    /// [`collect_swept`](Self::collect_swept)'s chain points against the walls, the microbots and
    /// the discs, block by block.
    fn collect_chains(&self, sw: &Sweep, out: &mut Vec<Prim>) {
        let (b, env) = (sw.b, self.env);
        let u = |v: usize| v as u32;
        let mut near: Vec<usize> = Vec::new();
        let mut near_caps: Vec<usize> = Vec::new();
        let (block_box, point_box) = (|bi, k| sw.block_box(bi, k), |bi, m| sw.point_box(bi, m));
        let near_discs = &sw.near_discs;
        for bi in 0..b.blocks.len() {
            let m_len = b.chains[bi].len();
            for k in 0..b.blocks[bi].len() {
                let bb = block_box(bi, k);
                let (first, last) = Chain::block_range(k, m_len);
                // The shared end point of two blocks belongs to the later one.
                let first = if k > 0 { first + 1 } else { first };
                near.clear();
                near.extend(env.walls_near(&bb));
                for &w in &near {
                    let wb = env.wall(w).aabb();
                    if !wb.overlaps(&bb) {
                        continue;
                    }
                    for m in first..=last {
                        if point_box(bi, m).overlaps(&wb) {
                            out.push(Prim::PointWall { beam: u(bi), point: u(m), wall: u(w) });
                        }
                    }
                }
                sw.caps.overlapping(&bb, &mut near_caps);
                for &i in &near_caps {
                    let cb = sw.caps.boxes()[i];
                    for m in first..=last {
                        if !self.at_own_collar(bi, m, i) && point_box(bi, m).overlaps(&cb) {
                            out.push(Prim::PointBody { beam: u(bi), point: u(m), body: u(i) });
                        }
                    }
                }
                for &(d, db) in near_discs {
                    if !db.overlaps(&bb) {
                        continue;
                    }
                    for m in first..=last {
                        if point_box(bi, m).overlaps(&db) {
                            out.push(Prim::PointDisc { beam: u(bi), point: u(m), disc: u(d) });
                        }
                    }
                }
            }
        }
    }

    /// [`collect_swept`](Self::collect_swept)'s rounded wall ends against the chains' points.
    fn collect_wall_ends(&self, sw: &Sweep, out: &mut Vec<Prim>) {
        let (b, r, env) = (sw.b, sw.r, self.env);
        let u = |v: usize| v as u32;
        let mut verts: Vec<u32> = Vec::new();
        let (block_box, point_box) = (|bi, k| sw.block_box(bi, k), |bi, m| sw.point_box(bi, m));
        let end_reach = WALL_END_RADIUS * r;
        for bi in 0..b.blocks.len() {
            let m_len = b.chains[bi].len();
            for k in 0..b.blocks[bi].len() {
                let bb = block_box(bi, k).inflate(end_reach);
                let (first, last) = Chain::block_range(k, m_len);
                let first = if k > 0 { first + 1 } else { first };
                verts.clear();
                for w in env.walls_near(&bb) {
                    for v in env.wall_vertices(w) {
                        if bb.contains(env.vertex(v as usize)) {
                            verts.push(v);
                        }
                    }
                }
                verts.sort_unstable();
                verts.dedup();
                for &v in &verts {
                    let q = env.vertex(v as usize);
                    for m in first..=last {
                        if point_box(bi, m).inflate(end_reach).contains(q) {
                            out.push(Prim::VertexPoint { vertex: v, beam: u(bi), point: u(m) });
                        }
                    }
                }
            }
        }
    }

    /// [`collect_swept`](Self::collect_swept)'s beams with themselves and each other: block pairs,
    /// then point pairs.
    fn collect_beam_pairs(&self, sw: &Sweep, out: &mut Vec<Prim>) {
        let (b, r) = (sw.b, sw.r);
        let u = |v: usize| v as u32;
        let (block_box, point_box) = (|bi, k| sw.block_box(bi, k), |bi, m| sw.point_box(bi, m));
        let mut near_blocks: Vec<usize> = Vec::new();
        for bi in 0..b.blocks.len() {
            let m_len = b.chains[bi].len();
            for k in 0..b.blocks[bi].len() {
                let bk = block_box(bi, k).inflate(r);
                // The blocks (b2, k2) from (bi, k) on whose boxes meet bk, in order.
                sw.blocks.overlapping_from(bi, k, &bk, &mut near_blocks);
                for &flat in &near_blocks {
                    let (b2, k2) = sw.blocks.block(flat);
                    let m2_len = b.chains[b2].len();
                    let (f1, l1) = Chain::block_range(k, m_len);
                    let (f2, l2) = Chain::block_range(k2, m2_len);
                    let f1 = if k > 0 { f1 + 1 } else { f1 };
                    let f2 = if k2 > 0 { f2 + 1 } else { f2 };
                    // Every point box of block k2 lies in its block box: a point whose box
                    // misses that box meets none of them.
                    let bb2 = block_box(b2, k2);
                    let mut beyond = Beyond::new(self);
                    for m in f1..=l1 {
                        let pm = point_box(bi, m);
                        if !pm.overlaps(&bb2) {
                            continue;
                        }
                        let from = if b2 == bi { f2.max(beyond.of(m)) } else { f2 };
                        for n in from..=l2 {
                            if pm.overlaps(&point_box(b2, n)) {
                                out.push(Prim::PointPoint {
                                    beam: u(bi),
                                    point: u(m),
                                    beam2: u(b2),
                                    point2: u(n),
                                });
                            }
                        }
                    }
                }
            }
        }
    }
}

/// A move from configuration `a` to `b` as the broad phase sees it: the swept boxes of its
/// parts and the discs near it.
struct Sweep<'s> {
    a: &'s Snapshot,
    b: &'s Snapshot,
    r: f64,
    /// Each chain point's box swept over the move, grown by r.
    point_boxes: Vec<Vec<Aabb>>,
    near_discs: Vec<(usize, Aabb)>,
    /// Each microbot's box over the move.
    caps: BoxIndex,
    /// Each block's box over the move, grown by r.
    blocks: BlockIndex,
}

/// The blocks of every beam of a move, numbered beam by beam (block `k` of beam `b` is
/// `start[b] + k`), with their boxes over the move grown by r, indexed.
pub(crate) struct BlockIndex {
    boxes: BoxIndex,
    /// Where each beam's blocks start in the numbering, and the total at the end.
    start: Vec<usize>,
}

impl BlockIndex {
    /// The blocks of the move from `a` to `b`, their boxes grown by `r`.
    pub fn new(a: &Snapshot, b: &Snapshot, r: f64) -> Self {
        let mut start = vec![0];
        let mut boxes = Vec::new();
        for (pa, pb) in a.blocks.iter().zip(&b.blocks) {
            boxes.extend(pa.iter().zip(pb).map(|(p, q)| p.union(q).inflate(r)));
            start.push(boxes.len());
        }
        Self { boxes: BoxIndex::new(boxes), start }
    }

    /// The number of block `k` of beam `b`.
    pub fn flat(&self, b: usize, k: usize) -> usize {
        self.start[b] + k
    }

    /// The beam and block of number `flat`.
    pub fn block(&self, flat: usize) -> (usize, usize) {
        let b = self.start.partition_point(|&s| s <= flat) - 1;
        (b, flat - self.start[b])
    }

    /// The blocks numbered from block `k` of beam `b` on whose boxes overlap `query`, in
    /// increasing number (beam, then block), into `out`.
    pub fn overlapping_from(&self, b: usize, k: usize, query: &Aabb, out: &mut Vec<usize>) {
        self.boxes.overlapping_from(self.flat(b, k), query, out);
    }
}

impl Sweep<'_> {
    /// Block `k` of beam `bi` over the move, grown by r.
    fn block_box(&self, bi: usize, k: usize) -> Aabb {
        self.blocks.boxes.boxes()[self.blocks.flat(bi, k)]
    }

    /// Chain point `m` of beam `bi` over the move, grown by r.
    fn point_box(&self, bi: usize, m: usize) -> Aabb {
        self.point_boxes[bi][m]
    }
}

/// [`Scene::first_beyond`] for increasing points `m` of one beam, in amortized constant time:
/// the first non-neighbour of `m` is never before that of an earlier point (the chain's arc
/// lengths increase, so a point after `m` that is a neighbour of an earlier point is one of `m`).
pub(crate) struct Beyond<'a, 'b> {
    scene: &'a Scene<'b>,
    next: usize,
}

impl<'a, 'b> Beyond<'a, 'b> {
    /// A cursor for the points of `scene`'s chain.
    pub fn new(scene: &'a Scene<'b>) -> Self {
        Self { scene, next: 0 }
    }

    /// `scene.first_beyond(m)`; `m` may not decrease between calls.
    #[inline]
    pub fn of(&mut self, m: usize) -> usize {
        let len = self.scene.chain.s.len();
        self.next = self.next.max(m + 1);
        while self.next < len && self.scene.neighbours(m, self.next) {
            self.next += 1;
        }
        debug_assert_eq!(self.next, self.scene.first_beyond(m));
        self.next
    }
}
