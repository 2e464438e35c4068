//! What may not happen between two configurations, and what may not be there at the start.
//!
//! [`check_crossings`] is the tunnelling guard, applied to every Newton update and to every
//! accepted step (from its start to its end): nothing passes through a wall (no microbot core on
//! a wall, no path of a core's centre or ends, of a chain point, through one, no chain element
//! across one), through a microbot (no chain element across a core, no chain point's path through
//! a core in the microbot's own frame), through the beam (no two chain elements across each
//! other, no two chain points closer than r at any time of a move, no two cores meeting or
//! jumping past each other), or through a disc's centre. Walls are two-sided segments of zero
//! thickness; these tests are exact (orientation tests) or conservative. On one beam, elements
//! are tested against each other only where an end of one is a neighbour (closer than
//! [`SELF_SEPARATION`](super::SELF_SEPARATION) radii along the beam) of an end of the other:
//! elsewhere two elements that meet have ends within r of each other, which the points' test
//! refuses (`skipped_element_pairs_change_no_verdict` checks the two agree).
//!
//! [`check_filters`] are Newton's rules for where the contact laws' Jacobian can be trusted: a
//! contact may not open deeper than its law's depth at the design force (nor deepen past twice
//! its depth), and a sliding contact may not be thrown across the stick zone of the regularized
//! friction into sliding the other way.

use super::boxes::BoxIndex;
use super::chain::Chain;
use super::prims::{discs_near_move, Beyond, BlockIndex, Prim, Scene, Snapshot};
use bucklebot_contact::geometry::{segment_segment, Aabb, Capsule, Segment, Vec2};
use bucklebot_contact::law::NormalLaw;

/// Radius of Newton's trust region in space, in contact radii (see [`trust_limit`]).
pub const TRUST_RADII: f64 = 2.0;

/// Cores closer than this (ℓ) count as met: far beyond any physical penetration, and it catches
/// the nearly collinear overlaps that exact orientation tests miss by round-off.
const CORE_MET: f64 = 1e-9;

/// Whether two segments intersect (touching counts), by exact orientation tests.
pub(crate) fn segments_cross(p: &Segment, q: &Segment) -> bool {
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

/// Whether two segments cross or (nearly) touch.
#[inline]
fn segments_meet(p: &Segment, q: &Segment) -> bool {
    if !p.aabb().inflate(CORE_MET).overlaps(&q.aabb()) {
        return false;
    }
    segments_cross(p, q) || segment_segment(p, q).distance < CORE_MET
}

/// Whether the segment d0 → d1 (a linear relative motion) comes within `reach` of the origin.
#[inline]
fn comes_within(d0: Vec2, d1: Vec2, reach: f64) -> bool {
    // Cheap reject: both ends farther than the reach plus the motion.
    let span = (d1 - d0).norm_squared();
    let far = |d: Vec2| d.norm_squared() > reach * reach + span + 2.0 * reach * span.sqrt();
    if far(d0) && far(d1) {
        return false;
    }
    bucklebot_contact::geometry::point_segment(Vec2::zeros(), &Segment::new(d0, d1)).distance < reach
}

/// `p` in the frame of a capsule centred at `center` with heading (cos, sin) = `(co, s)` (its
/// centre at the origin, its axis along +x).
#[inline]
fn in_frame(center: Vec2, (s, co): (f64, f64), p: Vec2) -> Vec2 {
    let d = p - center;
    Vec2::new(co * d.x + s * d.y, -s * d.x + co * d.y)
}

fn at(chain: &Chain, m: usize) -> f64 {
    chain.s[m]
}

/// The squared distance from `p` to the closed box `b` (0 inside).
#[inline]
fn box_distance_sq(b: &Aabb, p: Vec2) -> f64 {
    let dx = (b.min.x - p.x).max(p.x - b.max.x).max(0.0);
    let dy = (b.min.y - p.y).max(p.y - b.max.y).max(0.0);
    dx * dx + dy * dy
}

/// The tunnelling guard between configurations `from` and `to` (see the module docs); `Err`
/// says what went through what.
pub(crate) fn check_crossings(scene: &Scene, from: &Snapshot, to: &Snapshot) -> Result<(), String> {
    // The beams' tests skip element pairs that the points' test covers, which needs chain
    // elements at most about r long: the stepper builds its chain with points r apart in arc
    // length (`Chain::new` with the spacing r; an element's chord is no longer, and the bound
    // holds with a margin of √2 in any case).
    let swept: Vec<Aabb> = to.caps.iter().zip(&from.caps).map(|(b, a)| b.aabb().union(&a.aabb())).collect();
    let mv = GuardMove {
        from,
        to,
        swept: BoxIndex::new(swept),
        near_discs: discs_near_move(scene.discs, from, to, scene.env.beam_radius),
    };
    bodies_and_walls(scene, from, to)?;
    bodies_with_bodies_and_discs(scene, &mv)?;
    beams_with_obstacles(scene, &mv)?;
    beams_with_beams(scene, from, to)
}

/// The move the guard checks, with what its parts share: each microbot's box over the move and
/// the discs near it.
struct GuardMove<'a> {
    from: &'a Snapshot,
    to: &'a Snapshot,
    /// Each microbot's box over the move, indexed: a microbot's checks with a block or another
    /// microbot need their boxes over the move to meet (each check's own box lies in them).
    swept: BoxIndex,
    near_discs: Vec<(usize, Aabb)>,
}

/// The guard's microbots against the walls: no core on a wall, no path of a centre or an end
/// through one.
fn bodies_and_walls(scene: &Scene, from: &Snapshot, to: &Snapshot) -> Result<(), String> {
    let env = scene.env;
    // Microbots and walls.
    for (i, (a, b)) in from.caps.iter().zip(&to.caps).enumerate() {
        let q = a.aabb().union(&b.aabb());
        for w in env.walls_near(&q) {
            let wall = env.wall(w);
            if segments_meet(&b.axis(), wall) {
                return Err(format!("microbot {i}'s core reached wall {w}"));
            }
            for (pa, pb) in [(a.center, b.center), (a.rear(), b.rear()), (a.front(), b.front())] {
                if segments_cross(&Segment::new(pa, pb), wall) {
                    return Err(format!("microbot {i} crossed wall {w}"));
                }
            }
        }
    }
    Ok(())
}

/// The guard's microbots against each other and the discs near the move.
fn bodies_with_bodies_and_discs(scene: &Scene, mv: &GuardMove) -> Result<(), String> {
    let GuardMove { from, to, swept: near_caps, near_discs } = mv;
    let swept = near_caps.boxes();
    // Microbots with each other and with discs.
    let boxes: Vec<Aabb> = to.caps.iter().map(Capsule::aabb).collect();
    let mut near: Vec<usize> = Vec::new();
    for (i, b) in to.caps.iter().enumerate() {
        let a = &from.caps[i];
        near_caps.overlapping_from(i + 1, &swept[i], &mut near);
        for &k in &near {
            let (a2, b2) = (&from.caps[k], &to.caps[k]);
            if boxes[i].overlaps(&boxes[k]) && segments_meet(&b.axis(), &b2.axis()) {
                return Err(format!("the cores of microbots {i} and {k} met"));
            }
            // Near each other, neither may jump by more than the smaller radius relative to the
            // other: two capsules cannot then pass through each other between two checks.
            if swept[i].overlaps(&swept[k]) {
                let rel = (b2.center - b.center) - (a2.center - a.center);
                let turn = (b2.angle - a2.angle).abs() * (b2.half_length + b2.radius)
                    + (b.angle - a.angle).abs() * (b.half_length + b.radius);
                if rel.norm() + turn > b.radius.min(b2.radius) {
                    return Err(format!("microbots {i} and {k} moved too far relative to each other"));
                }
            }
        }
        for &(d, db) in near_discs {
            let disc = &scene.discs[d];
            if swept[i].overlaps(&db) {
                let moved =
                    (b.center - a.center).norm() + (b.angle - a.angle).abs() * (b.half_length + b.radius);
                if moved > b.radius.min(disc.radius) {
                    return Err(format!("microbot {i} moved too far next to disc {d}"));
                }
                if bucklebot_contact::geometry::point_segment(disc.center, &b.axis()).distance < CORE_MET {
                    return Err(format!("microbot {i}'s core reached the centre of disc {d}"));
                }
            }
        }
    }
    Ok(())
}

/// The guard's beams against the walls, the microbots and the discs near the move.
fn beams_with_obstacles(scene: &Scene, mv: &GuardMove) -> Result<(), String> {
    let GuardMove { from, to, swept: near_caps, near_discs } = mv;
    let swept = near_caps.boxes();
    let env = scene.env;
    let mut near: Vec<usize> = Vec::new();
    let r = env.beam_radius;
    let chain = scene.chain;
    let block_box = |bi: usize, k: usize| from.blocks[bi][k].union(&to.blocks[bi][k]).inflate(r);
    // The beams.
    for (bi, (pf, pt)) in from.chains.iter().zip(&to.chains).enumerate() {
        let m_len = pt.len();
        for (k, bt) in to.blocks[bi].iter().enumerate() {
            let (first, last) = Chain::block_range(k, m_len);
            let q = block_box(bi, k);
            for w in env.walls_near(&q) {
                let wall = env.wall(w);
                for m in first..=last {
                    if m < last && segments_meet(&Segment::new(pt[m], pt[m + 1]), wall) {
                        return Err(format!("beam {bi} reaches wall {w} at s = {:.3}", at(chain, m)));
                    }
                    if segments_cross(&Segment::new(pf[m], pt[m]), wall) {
                        return Err(format!("beam {bi} crossed wall {w} at s = {:.3}", at(chain, m)));
                    }
                }
            }
            near_caps.overlapping(&q, &mut near);
            for &i in &near {
                let (ca, cb) = (&from.caps[i], &to.caps[i]);
                let core = cb.axis();
                if bt.overlaps(&core.aabb()) {
                    for m in first..last {
                        if segments_meet(&Segment::new(pt[m], pt[m + 1]), &core) {
                            return Err(format!(
                                "beam {bi} goes through microbot {i} at s = {:.3}",
                                at(chain, m)
                            ));
                        }
                    }
                }
                if !q.overlaps(&swept[i]) {
                    continue;
                }
                // Each point's path in the microbot's frame may not come within half its radius of
                // the core.
                let axis = Segment::new(Vec2::new(-cb.half_length, 0.0), Vec2::new(cb.half_length, 0.0));
                let near_axis = axis.aabb().inflate(0.5 * cb.radius);
                let (fa, fb) = (ca.angle.sin_cos(), cb.angle.sin_cos());
                for m in first..=last {
                    if scene.at_own_collar(bi, m, i) {
                        continue;
                    }
                    let path = Segment::new(in_frame(ca.center, fa, pf[m]), in_frame(cb.center, fb, pt[m]));
                    if !path.aabb().overlaps(&near_axis) {
                        continue;
                    }
                    if segment_segment(&path, &axis).distance < 0.5 * cb.radius {
                        return Err(format!(
                            "beam {bi} passed through microbot {i} at s = {:.3}",
                            at(chain, m)
                        ));
                    }
                }
            }
            for &(d, db) in near_discs {
                let disc = &scene.discs[d];
                if !q.overlaps(&db) {
                    continue;
                }
                for m in first..=last {
                    let path = Segment::new(pf[m], pt[m]);
                    if bucklebot_contact::geometry::point_segment(disc.center, &path).distance
                        < 0.5 * disc.radius
                    {
                        return Err(format!("beam {bi} passed through disc {d} at s = {:.3}", at(chain, m)));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The guard's beams against themselves and each other.
fn beams_with_beams(scene: &Scene, from: &Snapshot, to: &Snapshot) -> Result<(), String> {
    let r = scene.env.beam_radius;
    let chain = scene.chain;
    // The beams with themselves and each other: no elements across, no points within r. Two
    // points farther apart at the start than r plus twice the largest motion cannot come within r.
    let motion = from
        .chains
        .iter()
        .zip(&to.chains)
        .flat_map(|(pf, pt)| pf.iter().zip(pt).map(|(p, q)| (q - p).norm_squared()))
        .fold(0.0_f64, f64::max)
        .sqrt();
    let clear = (r + 2.0 * motion).powi(2);
    let index = BlockIndex::new(from, to, r);
    let mut near: Vec<usize> = Vec::new();
    for (b, blocks) in to.blocks.iter().enumerate() {
        let m_len = to.chains[b].len();
        for (k, bk) in blocks.iter().enumerate() {
            let sk = bk.union(&from.blocks[b][k]).inflate(r);
            // The blocks (b2, k2) from (b, k) on whose boxes over the move meet sk, in order.
            index.overlapping_from(b, k, &sk, &mut near);
            for &flat in &near {
                let (b2, k2) = index.block(flat);
                let bk2 = &to.blocks[b2][k2];
                let m2_len = to.chains[b2].len();
                let (f1, l1) = Chain::block_range(k, m_len);
                let (f2, l2) = Chain::block_range(k2, m2_len);
                let (pt, pt2) = (&to.chains[b], &to.chains[b2]);
                let (pf, pf2) = (&from.chains[b], &from.chains[b2]);
                if bk.overlaps(bk2) {
                    for m in f1..l1 {
                        // On one beam, two elements whose four end pairs are all checked by the
                        // points' test below (none of them neighbours along the beam) need no
                        // test of their own: elements of length h ≤ r at distance δ have two
                        // ends within √(δ² + h²/2) < r of each other. (Let the closest points
                        // cut the elements into parts a₁, a₂ ≥ 0 and b₁, b₂ ≥ 0; average the
                        // squared end distance with weights that make the mean offset along
                        // each element vanish: δ² + a₁a₂ + b₁b₂ ≤ δ² + h²/2.) So elements
                        // that meet have ends that come within r. The end pair nearest along
                        // the beam is (m + 1, n).
                        let from = if b2 == b { f2.max(m + 2) } else { f2 };
                        for n in from..l2 {
                            if b2 == b && !scene.neighbours(m + 1, n) {
                                break;
                            }
                            if segments_meet(
                                &Segment::new(pt[m], pt[m + 1]),
                                &Segment::new(pt2[n], pt2[n + 1]),
                            ) {
                                return Err(format!(
                                    "beam {b} at s = {:.3} crosses beam {b2} at s = {:.3}",
                                    at(chain, m),
                                    at(chain, n)
                                ));
                            }
                        }
                    }
                }
                // The points of block k2 at `from` lie in its box: a point farther than
                // `clear` from the box (with a margin for rounding) is farther from each.
                let box2 = &from.blocks[b2][k2];
                let mut beyond = Beyond::new(scene);
                for m in f1..=l1 {
                    if box_distance_sq(box2, pf[m]) > clear * (1.0 + 1e-9) {
                        continue;
                    }
                    let from = if b2 == b { f2.max(beyond.of(m)) } else { f2 };
                    for n in from..=l2 {
                        let d0 = pf[m] - pf2[n];
                        if d0.norm_squared() > clear {
                            continue;
                        }
                        if comes_within(d0, pt[m] - pt2[n], r) {
                            return Err(format!(
                                "beam {b} at s = {:.3} passed within r of beam {b2} at s = {:.3}",
                                at(chain, m),
                                at(chain, n)
                            ));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// The depth a contact at `depth_from` may open to in one Newton update: its law's depth at the
/// design force, or twice its depth, and no more than half way to the law's barrier
/// ([`filter_limit`] aims at 90 % of it); and the depth past which [`check_filters`] refuses the
/// update (1.5 times that, and at most 90 % of the way to the barrier).
fn allowed_depth(law: &NormalLaw, design_depth: f64, depth_from: f64) -> (f64, f64) {
    let grow = design_depth.max(2.0 * depth_from);
    match law.limit {
        Some(limit) => {
            let from = depth_from.clamp(0.0, limit);
            (grow.min(from + 0.5 * (limit - from)), (1.5 * grow).min(from + 0.9 * (limit - from)))
        }
        None => (grow, 1.5 * grow),
    }
}

/// How far along the update from `from` to `to` Newton's filters allow it to go (α ∈ (0, 1], by
/// linear interpolation of each primitive's depth and slip along the update), over the primitives
/// found at either end: a contact may open to 90 % of its law's depth at the design force (or
/// deepen to twice its depth), depths measured along the normal at `from` (so that a part thrown
/// through a wall or through the beam counts as deep, not as out on the other side), and a
/// contact sliding faster than v_ε is stopped where its slip would cross zero.
///
/// Returns the two limits apart, `(depth, slip)`, so that the stepper can count which one
/// shortened an update ([`crate::NewtonLimits`]).
pub(crate) fn filter_limit(scene: &Scene, from: &Snapshot, to: &Snapshot, prims: &[Prim]) -> (f64, f64) {
    let slip_velocity = scene.env.world.params.slip_velocity;
    let (mut alpha_depth, mut alpha_slip) = (1.0_f64, 1.0_f64);
    for prim in prims {
        let (depth_from, slip_from, normal) = scene.kinematics(prim, from);
        let depth_to = scene.signed_depth(prim, to, normal);
        if depth_to <= 0.0 {
            continue;
        }
        let (law, friction) = scene.law(prim);
        let (allowed, _) = allowed_depth(&law, scene.design_depth(prim), depth_from);
        let target = 0.9 * allowed;
        if depth_to > target && depth_from < target {
            let a = (target - depth_from) / (depth_to - depth_from);
            alpha_depth = alpha_depth.min(a);
        }
        if friction.mu > 0.0 && depth_from > 0.0 && scene.held.is_none() {
            let (_, slip_to, _) = scene.kinematics(prim, to);
            let (uf, ut) = (slip_from / slip_velocity, slip_to / slip_velocity);
            if uf.abs() > 1.0 && ut.abs() > 1.0 && uf * ut < 0.0 {
                alpha_slip = alpha_slip.min(uf / (uf - ut));
            }
        }
    }
    (alpha_depth, alpha_slip)
}

/// Newton's trust region in space: the fraction of the update from `from` to `to` that moves no
/// chain point and no point of a microbot's core by more than `radii` contact radii
/// ([`TRUST_RADII`] by default). Contacts are resolved on the scale of r, and the beam's position is a nonlinear (trigonometric)
/// function of its angles, so a longer update lands where neither the laws' nor the geometry's
/// linearization holds.
pub(crate) fn trust_limit(scene: &Scene, from: &Snapshot, to: &Snapshot, radii: f64) -> f64 {
    let mut moved_sq = 0.0_f64;
    for (a, b) in from.caps.iter().zip(&to.caps) {
        let turn = (b.angle - a.angle).abs() * b.half_length;
        moved_sq = moved_sq.max(((b.center - a.center).norm() + turn).powi(2));
    }
    for (pa, pb) in from.chains.iter().zip(&to.chains) {
        for (p, q) in pa.iter().zip(pb) {
            moved_sq = moved_sq.max((q - p).norm_squared());
        }
    }
    let reach = radii * scene.env.beam_radius;
    if moved_sq > reach * reach {
        reach / moved_sq.sqrt()
    } else {
        1.0
    }
}

/// Newton's filters between iterates `from` and `to`, over the primitives `prims` found at either
/// end (see the module docs; [`filter_limit`] aims well inside them, so that the update it
/// shortens passes even where depth and slip are not linear along it).
pub(crate) fn check_filters(
    scene: &Scene,
    from: &Snapshot,
    to: &Snapshot,
    prims: &[Prim],
) -> Result<(), String> {
    let slip_velocity = scene.env.world.params.slip_velocity;
    for prim in prims {
        let (depth_from, slip_from, normal) = scene.kinematics(prim, from);
        let depth_to = scene.signed_depth(prim, to, normal);
        if depth_to <= 0.0 {
            continue;
        }
        let (law, friction) = scene.law(prim);
        let (allowed, refused) = allowed_depth(&law, scene.design_depth(prim), depth_from);
        if depth_to > refused {
            return Err(format!("{prim:?} would open {depth_to:.2e} deep (allowed {allowed:.2e})"));
        }
        if friction.mu > 0.0 && depth_from > 0.0 && scene.held.is_none() {
            let (_, slip_to, _) = scene.kinematics(prim, to);
            let (uf, ut) = (slip_from / slip_velocity, slip_to / slip_velocity);
            if uf.abs() > 1.0 && ut.abs() > 4.0 && uf * ut < 0.0 {
                return Err(format!("{prim:?} would slide the other way ({uf:.1} → {ut:.1} v_ε)"));
            }
        }
    }
    Ok(())
}

/// A name for each side of a primitive, for error messages.
fn describe(scene: &Scene, prim: &Prim) -> (String, String) {
    let s = |m: u32| scene.chain.s[m as usize];
    let wall = |w: u32| {
        let seg = scene.env.wall(w as usize);
        format!("wall {w} from ({:.3}, {:.3}) to ({:.3}, {:.3}) ℓ", seg.a.x, seg.a.y, seg.b.x, seg.b.y)
    };
    match *prim {
        Prim::BodyEndWall { body, wall: w, .. } => (format!("microbot {body}"), wall(w)),
        Prim::VertexBody { vertex, body } => {
            let v = scene.env.vertex(vertex as usize);
            (format!("microbot {body}"), format!("the wall end at ({:.3}, {:.3}) ℓ", v.x, v.y))
        }
        Prim::BodyEndBody { a, b, .. } => (format!("microbot {a}"), format!("microbot {b}")),
        Prim::DiscBody { disc, body } => (format!("microbot {body}"), format!("disc {disc}")),
        Prim::PointWall { beam, point, wall: w } => (format!("beam {beam} at s = {:.3}", s(point)), wall(w)),
        Prim::PointPoint { beam, point, beam2, point2 } => {
            (format!("beam {beam} at s = {:.3}", s(point)), format!("beam {beam2} at s = {:.3}", s(point2)))
        }
        Prim::PointBody { beam, point, body } => {
            (format!("beam {beam} at s = {:.3}", s(point)), format!("microbot {body}"))
        }
        Prim::PointDisc { beam, point, disc } => {
            (format!("beam {beam} at s = {:.3}", s(point)), format!("disc {disc}"))
        }
        Prim::VertexPoint { vertex, beam, point } => {
            let v = scene.env.vertex(vertex as usize);
            (
                format!("beam {beam} at s = {:.3}", s(point)),
                format!("the wall end at ({:.3}, {:.3}) ℓ", v.x, v.y),
            )
        }
    }
}

/// A start configuration's overlaps: `Err((what, with what, how deep or 0 for a crossing))` for
/// the first primitive that overlaps deeper than its law's depth at the design force, or for a
/// part that lies across another (see [`check_crossings`], applied to `snap` alone).
pub(crate) fn check_start(
    scene: &Scene,
    snap: &Snapshot,
    prims: &[Prim],
) -> Result<(), (String, String, f64)> {
    for prim in prims {
        let (depth, _, _) = scene.kinematics(prim, snap);
        if depth > scene.design_depth(prim) {
            let (a, b) = describe(scene, prim);
            return Err((a, b, depth));
        }
    }
    check_crossings(scene, snap, snap).map_err(|reason| (reason, String::new(), 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{capsule_at, cumulative_matrix, ContactLaws, Environment};
    use crate::system::{BodyParams, System};
    use bucklebot_contact::world::LengthUnit;
    use bucklebot_contact::World;
    use bucklebot_elastica::cheb::Cheb;

    /// The scene of a beam alone in an empty world, at the start configuration `old`.
    fn scene_of<'a>(
        env: &'a Environment,
        system: &'a System,
        chain: &'a Chain,
        laws: &'a ContactLaws,
        old: &'a Snapshot,
    ) -> Scene<'a> {
        Scene { env, system, chain, laws, old, discs: &[], disc_velocities: &[], dt: 0.01, held: None }
    }

    /// The beam's tests against itself, every pair tested (none left to the points' test, as
    /// [`check_crossings`] leaves some): whether any element pair (m, n ≥ m + 2) meets at `to`,
    /// whether any element pair whose end pairs are all non-neighbours meets, and whether any
    /// non-neighbour point pair comes within r during the move.
    fn crosses_itself(scene: &Scene, from: &Snapshot, to: &Snapshot) -> (bool, bool, bool) {
        let (pf, pt) = (&from.chains[0], &to.chains[0]);
        let r = scene.env.beam_radius;
        let len = pt.len();
        let element = |m: usize| Segment::new(pt[m], pt[m + 1]);
        // Elements m < n − 1 whose nearest end pair (m + 1, n) is (`far`) or is not a neighbour pair.
        let meet = |far: bool| {
            (0..len - 1).any(|m| {
                (m + 2..len - 1)
                    .any(|n| far != scene.neighbours(m + 1, n) && segments_meet(&element(m), &element(n)))
            })
        };
        let (far, near) = (meet(true), meet(false));
        let points = (0..len).any(|m| {
            (m + 1..len).any(|n| !scene.neighbours(m, n) && comes_within(pf[m] - pf[n], pt[m] - pt[n], r))
        });
        (far || near, far, points)
    }

    /// A chain of `len` points h apart whose direction turns by up to `turn` per element (a
    /// random walk in curvature: tight folds, loops and crossings), and a copy shifted as a whole
    /// and point by point, each by up to `jitter` in each coordinate.
    /// With `hairpin = k > 0` the chain instead runs straight, turns back through π over k
    /// elements and runs straight again: two legs about 2kh/π apart, which come within r of each
    /// other without crossing when k is small.
    fn random_chains(
        seed: &mut u64,
        len: usize,
        h: f64,
        turn: f64,
        hairpin: usize,
        jitter: f64,
    ) -> (Vec<Vec2>, Vec<Vec2>) {
        let mut uniform = || {
            *seed ^= *seed << 13;
            *seed ^= *seed >> 7;
            *seed ^= *seed << 17;
            (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut theta, mut kappa) = (std::f64::consts::PI * uniform(), 0.0);
        let mut to = vec![Vec2::zeros()];
        for m in 1..len {
            if hairpin > 0 {
                let bend = (len / 2..len / 2 + hairpin).contains(&m);
                theta += if bend { std::f64::consts::PI / hairpin as f64 } else { 0.0 };
            } else {
                kappa = (kappa + 0.5 * turn * uniform()).clamp(-turn, turn);
                theta += kappa;
            }
            let last = to[to.len() - 1];
            to.push(last + h * Vec2::new(theta.cos(), theta.sin()));
        }
        let shift = Vec2::new(uniform(), uniform()) * jitter;
        let from = to.iter().map(|p| p + shift + Vec2::new(uniform(), uniform()) * jitter).collect();
        (from, to)
    }

    /// A bucklebot's beam (degree 14, chain points r = 0.01 apart) in an empty world, its
    /// microbots far from it.
    struct Fixture {
        env: Environment,
        system: System,
        chain: Chain,
        laws: ContactLaws,
        caps: Vec<Capsule>,
        r: f64,
        h: f64,
    }

    impl Fixture {
        fn new() -> Self {
            let r = 0.01;
            let env = Environment::with_shapes(World::new(LengthUnit::BeamLength), 0.1, r).expect("env");
            let body = BodyParams::new(40.0, 0.3);
            let cheb = Cheb::new(14, 0.0, 1.0);
            let chain = Chain::new(&cheb, &cumulative_matrix(&cheb), r);
            let laws = env.laws();
            let h = chain.s[1] - chain.s[0];
            let caps = vec![
                capsule_at(&body, 0.1, Vec2::new(50.0, 0.0), 0.0),
                capsule_at(&body, 0.1, Vec2::new(60.0, 0.0), 0.0),
            ];
            Self { env, system: System::bucklebot(body), chain, laws, caps, r, h }
        }

        /// The configuration with the beam's chain at `points`.
        fn snapshot(&self, points: Vec<Vec2>) -> Snapshot {
            let mut blocks = Vec::new();
            Chain::blocks(&points, &mut blocks);
            Snapshot {
                caps: self.caps.clone(),
                chains: vec![points],
                sc: vec![Vec::new()],
                blocks: vec![blocks],
            }
        }

        /// Case `case` of the random folded chains: its turn, hairpin and jitter (in radii,
        /// `jitters[case % 3]`) cycle with the case, the chains come from `random_chains`.
        fn random_move(&self, seed: &mut u64, case: usize, jitters: [f64; 3]) -> (Snapshot, Snapshot) {
            let turn = [0.05, 0.2, 0.5, 1.0, 0.0][case % 5];
            let hairpin = if case % 5 == 4 { 1 + (case / 5) % 6 } else { 0 };
            let jitter = jitters[case % 3] * self.r;
            let (from, to) = random_chains(seed, self.chain.len(), self.h, turn, hairpin, jitter);
            (self.snapshot(from), self.snapshot(to))
        }

        /// The scene at the start configuration `old`.
        fn scene<'a>(&'a self, old: &'a Snapshot) -> Scene<'a> {
            scene_of(&self.env, &self.system, &self.chain, &self.laws, old)
        }
    }

    /// The element pairs that `check_crossings` skips on one beam change no verdict: over random
    /// folded chains, moved and not, it refuses exactly the moves the full test refuses, and
    /// among them are chains whose far-apart elements cross.
    #[test]
    fn skipped_element_pairs_change_no_verdict() {
        let fx = Fixture::new();
        let (h, chain) = (fx.h, &fx.chain);
        let snapshot = |points: Vec<Vec2>| fx.snapshot(points);
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let (mut refused, mut elements_met, mut far_met, mut points_only) = (0, 0, 0, 0);
        let cases = 3000;
        for case in 0..cases {
            let (from, to) = fx.random_move(&mut seed, case, [0.0, 0.5, 1.0]);
            let scene = fx.scene(&from);
            let (elements, far, points) = crosses_itself(&scene, &from, &to);
            let verdict = check_crossings(&scene, &from, &to);
            assert_eq!(verdict.is_err(), elements || points, "case {case}: {verdict:?}");
            // The lemma itself: elements with no neighbour end pair meet only where points come
            // within r.
            assert!(!far || points, "case {case}: far elements meet, no points within r");
            refused += usize::from(verdict.is_err());
            elements_met += usize::from(elements);
            far_met += usize::from(far);
            points_only += usize::from(points && !elements);
        }
        // A fold of two elements (160° back, then 130° forward across the first): the elements
        // cross, every point pair that comes within r is a neighbour pair, so only the element
        // test of nearby pairs, which is kept, sees it.
        let mut points = Vec::new();
        let mut p = Vec2::zeros();
        for m in 0..chain.len() {
            points.push(p);
            let angle: f64 = match m {
                _ if m < 50 => 0.0,
                50 => 160.0,
                _ => -70.0,
            };
            p += h * Vec2::new(angle.to_radians().cos(), angle.to_radians().sin());
        }
        let fold = snapshot(points);
        let scene = fx.scene(&fold);
        assert_eq!(crosses_itself(&scene, &fold, &fold), (true, false, false));
        assert!(check_crossings(&scene, &fold, &fold).is_err());
        // Both verdicts, element crossings and point approaches without one, all occur often.
        assert!(refused > cases / 5 && refused < cases * 4 / 5, "{refused} of {cases} refused");
        assert!(elements_met > cases / 10, "{elements_met} of {cases} with elements that meet");
        assert!(far_met > cases / 10, "{far_met} of {cases} with far-apart elements that meet");
        assert!(points_only > cases / 20, "{points_only} of {cases} with points within r only");
    }

    /// The broad phase's beam self-pairs (`Scene::collect_swept`, which skips a block for a point
    /// whose box misses the block's box and starts past a point's neighbours with a cursor) are
    /// every non-neighbour point pair whose swept boxes overlap, over random folded chains.
    #[test]
    fn broad_phase_self_pairs_are_every_overlapping_pair() {
        let fx = Fixture::new();
        let r = fx.r;
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let (mut prims, mut total) = (Vec::new(), 0);
        for case in 0..1500 {
            let (from, to) = fx.random_move(&mut seed, case, [0.0, 0.5, 2.0]);
            let scene = fx.scene(&from);
            scene.collect_swept(&from, &to, &mut prims);
            let mut found: Vec<(u32, u32)> = prims
                .iter()
                .filter_map(|p| match *p {
                    Prim::PointPoint { point, point2, .. } => Some((point, point2)),
                    _ => None,
                })
                .collect();
            let boxes: Vec<Aabb> = from.chains[0]
                .iter()
                .zip(&to.chains[0])
                .map(|(a, b)| Aabb::from_points(*a, *b).inflate(r))
                .collect();
            let len = boxes.len();
            let expected: Vec<(u32, u32)> = (0..len)
                .flat_map(|m| (m + 1..len).map(move |n| (m, n)))
                .filter(|&(m, n)| !scene.neighbours(m, n) && boxes[m].overlaps(&boxes[n]))
                .map(|(m, n)| (m as u32, n as u32))
                .collect();
            found.sort_unstable();
            assert_eq!(found, expected, "case {case}");
            total += expected.len();
        }
        assert!(total > 1000, "only {total} overlapping pairs over all cases");
    }
}
