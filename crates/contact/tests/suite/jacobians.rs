//! Contact forces and their Jacobians against central differences; friction bounded by μ f_n;
//! action and reaction; symmetric normal stiffness; consistency with the exact geometry.

use bucklebot_contact::geometry::{
    capsule_segment as exact_capsule_segment, segment_segment, Capsule, Disc, Segment, Vec2,
};
use bucklebot_contact::law::{ContactParams, Friction, FrictionTable, NormalLaw};
use bucklebot_contact::loads::{
    capsule_capsule, capsule_disc, capsule_segment, disc_beam, disc_disc, disc_segment, vertex_beam, Beam,
    Motion,
};
use bucklebot_contact::world::{LengthUnit, World};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

const H: f64 = 1e-6;

fn law() -> NormalLaw {
    // k = 100, s = 0.01: depths in the tests are mostly past the ramp, some inside it.
    NormalLaw { stiffness: 100.0, smoothing: 0.01, limit: None }
}

fn friction(mu: f64) -> Friction {
    Friction { mu, slip_velocity: 0.3 }
}

/// `max |a − b| ≤ tol · max(max |b|, 1)`.
fn close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64) -> Result<(), TestCaseError> {
    let scale = b.amax().max(1.0);
    let err = (a - b).amax();
    prop_assert!(err <= tol * scale, "error {err:e} (scale {scale:e})\nanalytic {b}\nnumeric {a}");
    Ok(())
}

/// Central-difference Jacobian of `f` at `x`.
fn fd(f: &dyn Fn(&DVector<f64>) -> DVector<f64>, x: &DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let m = f(x).len();
    let mut j = DMatrix::zeros(m, n);
    for k in 0..n {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[k] += H;
        xm[k] -= H;
        let col = (f(&xp) - f(&xm)) / (2.0 * H);
        j.set_column(k, &col);
    }
    j
}

fn dv(s: &[f64]) -> DVector<f64> {
    DVector::from_row_slice(s)
}

/// Translate `c` along the normal so that the exact penetration against `s` is `depth`
/// (translation along the separation direction changes the core distance one for one).
fn pressed(c: Capsule, s: &Segment, depth: f64) -> Option<Capsule> {
    let cp = segment_segment(&c.axis(), s);
    if cp.distance < 1e-3 {
        return None;
    }
    let n = (cp.on_first - cp.on_second) / cp.distance;
    Some(Capsule { center: c.center + (c.radius - depth - cp.distance) * n, ..c })
}

fn capsule() -> impl Strategy<Value = Capsule> {
    (-1.0..1.0f64, -1.0..1.0f64, -4.0..4.0f64, 0.0..1.2f64, 0.2..0.6f64)
        .prop_map(|(x, y, angle, h, r)| Capsule { center: Vec2::new(x, y), angle, half_length: h, radius: r })
}

fn wall() -> impl Strategy<Value = Segment> {
    (-2.0..2.0f64, -2.0..2.0f64, -4.0..4.0f64, 0.3..3.0f64).prop_map(|(x, y, a, len)| {
        let c = Vec2::new(x, y);
        let d = Vec2::new(a.cos(), a.sin()) * len;
        Segment::new(c - d, c + d)
    })
}

fn motion() -> impl Strategy<Value = Motion> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(vx, vy, w)| Motion::new(Vec2::new(vx, vy), w))
}

fn capsule_at(c: &Capsule, q: &DVector<f64>, at: usize) -> Capsule {
    Capsule { center: Vec2::new(q[at], q[at + 1]), angle: q[at + 2], ..*c }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn capsule_wall_jacobians(c in capsule(), w in wall(), depth in 0.002..0.2f64, m in motion(), mu in 0.0..1.0f64) {
        // A capsule whose axis touches the wall has no pressing direction: drawn again (a reject,
        // which proptest counts), never passed as a success.
        let Some(c) = pressed(c, &w, depth) else { return Err(TestCaseError::reject("the axis touches the wall")) };
        let (l, f) = (law(), friction(mu));
        let q0 = dv(&[c.center.x, c.center.y, c.angle]);
        let v0 = dv(&[m.velocity.x, m.velocity.y, m.angular_velocity]);
        let force = |q: &DVector<f64>, v: &DVector<f64>| {
            let load = capsule_segment(&capsule_at(&c, q, 0), &Motion::new(Vec2::new(v[0], v[1]), v[2]), &w, &l, &f);
            DVector::from_column_slice(load.force.as_slice())
        };
        let load = capsule_segment(&c, &m, &w, &l, &f);
        prop_assert!(load.contacts >= 1);
        // The deepest primitive is the exact capsule–segment depth.
        prop_assert!((load.max_depth - exact_capsule_segment(&c, &w).depth).abs() < 1e-9);
        let an = DMatrix::from_column_slice(3, 3, load.d_position.as_slice());
        close(&fd(&|q| force(q, &v0), &q0), &an, 1e-5)?;
        let an = DMatrix::from_column_slice(3, 3, load.d_velocity.as_slice());
        close(&fd(&|v| force(&q0, v), &v0), &an, 1e-5)?;
        if mu == 0.0 {
            prop_assert!((load.d_position - load.d_position.transpose()).amax() < 1e-9 * load.d_position.amax().max(1.0));
        }
    }

    #[test]
    fn capsule_pair_jacobians(a in capsule(), b in capsule(), depth in 0.002..0.2f64, ma in motion(), mb in motion(), mu in 0.0..1.0f64) {
        // Press b onto a along their separation.
        let cp = segment_segment(&b.axis(), &a.axis());
        prop_assume!(cp.distance > 1e-3);
        let n = (cp.on_first - cp.on_second) / cp.distance;
        let b = Capsule { center: b.center + (a.radius + b.radius - depth - cp.distance) * n, ..b };
        let (l, f) = (law(), friction(mu));
        let q0 = dv(&[a.center.x, a.center.y, a.angle, b.center.x, b.center.y, b.angle]);
        let v0 = dv(&[ma.velocity.x, ma.velocity.y, ma.angular_velocity, mb.velocity.x, mb.velocity.y, mb.angular_velocity]);
        let force = |q: &DVector<f64>, v: &DVector<f64>| {
            let load = capsule_capsule(
                &capsule_at(&a, q, 0), &Motion::new(Vec2::new(v[0], v[1]), v[2]),
                &capsule_at(&b, q, 3), &Motion::new(Vec2::new(v[3], v[4]), v[5]), &l, &f);
            DVector::from_column_slice(load.force.as_slice())
        };
        let load = capsule_capsule(&a, &ma, &b, &mb, &l, &f);
        prop_assert!(load.contacts >= 1);
        prop_assert!((load.max_depth - depth).abs() < 1e-9);
        // Action and reaction.
        prop_assert!((load.force[0] + load.force[3]).abs() < 1e-9 * load.force.amax().max(1.0));
        prop_assert!((load.force[1] + load.force[4]).abs() < 1e-9 * load.force.amax().max(1.0));
        let an = DMatrix::from_column_slice(6, 6, load.d_position.as_slice());
        close(&fd(&|q| force(q, &v0), &q0), &an, 1e-5)?;
        let an = DMatrix::from_column_slice(6, 6, load.d_velocity.as_slice());
        close(&fd(&|v| force(&q0, v), &v0), &an, 1e-5)?;
        // Swapping the bodies permutes the load.
        let sw = capsule_capsule(&b, &mb, &a, &ma, &l, &f);
        prop_assert!((sw.swapped().force - load.force).amax() < 1e-9 * load.force.amax().max(1.0));
    }

    #[test]
    fn capsule_disc_jacobians(c in capsule(), r in 0.1..0.8f64, dir in -4.0..4.0f64, depth in 0.002..0.2f64, m in motion(), vd in motion(), mu in 0.0..1.0f64) {
        // The disc touches the capsule along the direction `dir` from a point of its core.
        let p = c.center + 0.3 * c.half_length * c.direction();
        let u = Vec2::new(dir.cos(), dir.sin());
        let mut d = Disc::new(p + (c.radius + r + 1.0) * u, r);
        let gap = bucklebot_contact::geometry::capsule_disc(&c, &d);
        let n = -gap.normal; // from the capsule toward the disc
        d.center += (gap.depth - depth) * n;
        let (l, f) = (law(), friction(mu));
        let q0 = dv(&[c.center.x, c.center.y, c.angle, d.center.x, d.center.y, 0.0]);
        let v0 = dv(&[m.velocity.x, m.velocity.y, m.angular_velocity, vd.velocity.x, vd.velocity.y, 0.0]);
        let force = |q: &DVector<f64>, v: &DVector<f64>| {
            let load = capsule_disc(&capsule_at(&c, q, 0), &Motion::new(Vec2::new(v[0], v[1]), v[2]),
                &Disc::new(Vec2::new(q[3], q[4]), r), Vec2::new(v[3], v[4]), &l, &f);
            DVector::from_column_slice(load.force.as_slice())
        };
        let load = capsule_disc(&c, &m, &d, vd.velocity, &l, &f);
        prop_assert_eq!(load.contacts, 1);
        prop_assert!((load.max_depth - depth).abs() < 1e-9);
        prop_assert!(load.force[5].abs() < 1e-300); // discs take no torque
        let an = DMatrix::from_column_slice(6, 6, load.d_position.as_slice());
        close(&fd(&|q| force(q, &v0), &q0), &an, 1e-5)?;
        let an = DMatrix::from_column_slice(6, 6, load.d_velocity.as_slice());
        close(&fd(&|v| force(&q0, v), &v0), &an, 1e-5)?;
    }

    #[test]
    fn disc_jacobians_and_friction_bound(a in (-1.0..1.0f64, -1.0..1.0f64), ra in 0.1..0.8f64, rb in 0.1..0.8f64, dir in -4.0..4.0f64, frac in 0.01..0.5f64, va in motion(), vb in motion(), w in wall(), mu in 0.0..1.0f64) {
        let (l, f) = (law(), friction(mu));
        let depth = frac * ra.min(rb);
        let u = Vec2::new(dir.cos(), dir.sin());
        let da = Disc::new(Vec2::new(a.0, a.1), ra);
        let db = Disc::new(da.center + (ra + rb - depth) * u, rb);
        let q0 = dv(&[da.center.x, da.center.y, 0.0, db.center.x, db.center.y, 0.0]);
        let v0 = dv(&[va.velocity.x, va.velocity.y, 0.0, vb.velocity.x, vb.velocity.y, 0.0]);
        let force = |q: &DVector<f64>, v: &DVector<f64>| {
            let load = disc_disc(&Disc::new(Vec2::new(q[0], q[1]), ra), Vec2::new(v[0], v[1]),
                &Disc::new(Vec2::new(q[3], q[4]), rb), Vec2::new(v[3], v[4]), &l, &f);
            DVector::from_column_slice(load.force.as_slice())
        };
        let load = disc_disc(&da, va.velocity, &db, vb.velocity, &l, &f);
        let an = DMatrix::from_column_slice(6, 6, load.d_position.as_slice());
        close(&fd(&|q| force(q, &v0), &q0), &an, 1e-5)?;
        let an = DMatrix::from_column_slice(6, 6, load.d_velocity.as_slice());
        close(&fd(&|v| force(&q0, v), &v0), &an, 1e-5)?;
        // Friction bounded by μ f_n: split A's force along the normal (from B toward A).
        let fa = Vec2::new(load.force[0], load.force[1]);
        let fn_ = fa.dot(&(-u));
        prop_assert!((fn_ - l.force(depth)).abs() < 1e-9 * fn_.max(1.0));
        prop_assert!((fa - fn_ * (-u)).norm() <= mu * fn_ * (1.0 + 1e-12));

        // A disc pressed onto a wall.
        let mid = 0.5 * (w.a + w.b);
        let nw = bucklebot_contact::geometry::perp(w.direction()).normalize();
        let dw = Disc::new(mid + (ra - depth) * nw, ra);
        let q0 = dv(&[dw.center.x, dw.center.y, 0.0]);
        let v0 = dv(&[va.velocity.x, va.velocity.y, 0.0]);
        let force = |q: &DVector<f64>, v: &DVector<f64>| {
            let load = disc_segment(&Disc::new(Vec2::new(q[0], q[1]), ra), Vec2::new(v[0], v[1]), &w, &l, &f);
            DVector::from_column_slice(load.force.as_slice())
        };
        let load = disc_segment(&dw, va.velocity, &w, &l, &f);
        prop_assert_eq!(load.contacts, 1);
        let an = DMatrix::from_column_slice(3, 3, load.d_position.as_slice());
        close(&fd(&|q| force(q, &v0), &q0), &an, 1e-5)?;
        let an = DMatrix::from_column_slice(3, 3, load.d_velocity.as_slice());
        close(&fd(&|v| force(&q0, v), &v0), &an, 1e-5)?;
        let fw = load.translation();
        prop_assert!(fw.dot(&nw) > 0.0);
        prop_assert!((fw - fw.dot(&nw) * nw).norm() <= mu * fw.dot(&nw) * (1.0 + 1e-12));
        // The friction opposes the slip.
        let slip = va.velocity - va.velocity.dot(&nw) * nw;
        prop_assert!(fw.dot(&slip) <= 1e-12);
    }

    #[test]
    fn beam_contact_jacobians(
        bend in -0.6..0.6f64, tilt in -0.5..0.5f64, elem in 0usize..5, t_hit in 0.2..0.8f64, depth in 0.0005..0.008f64,
        vel in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 6), mu in 0.0..1.0f64, rd in 0.1..0.5f64,
    ) {
        // A gently curved 5-element beam along x, a wall end and a disc pressed into element
        // `elem` at parameter `t_hit`.
        let nodes: Vec<Vec2> = (0..6).map(|k| {
            let s = k as f64 / 5.0;
            Vec2::new(s, bend * s * (1.0 - s) + tilt * s)
        }).collect();
        let velocities: Vec<Vec2> = vel.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let radius = 0.01;
        let (l, f) = (law(), friction(mu));
        let (n0, n1) = (nodes[elem], nodes[elem + 1]);
        let on_beam = n0 + t_hit * (n1 - n0);
        let nrm = bucklebot_contact::geometry::perp(n1 - n0).normalize();
        let (x_hit, y_beam) = (on_beam.x, on_beam.y);
        // A vertical wall coming down onto the beam from above: its lower end is the vertex.
        let tip = Vec2::new(x_hit, y_beam) + (radius - depth) * nrm;
        let wall = Segment::new(tip, tip + Vec2::new(0.0, 1.0));
        let mut world = World::new(LengthUnit::BeamLength).with_walls([wall]);
        world.params = ContactParams { normal: l, slip_velocity: f.slip_velocity, friction: FrictionTable { beam_wall: mu, ..FrictionTable::default() } };
        let grid = world.wall_grid(0.2).map_err(|e| TestCaseError::fail(e.to_string()))?;

        let flat = |v: &[Vec2]| DVector::from_iterator(2 * v.len(), v.iter().flat_map(|p| [p.x, p.y]));
        let unflat = |x: &DVector<f64>| (0..x.len() / 2).map(|k| Vec2::new(x[2 * k], x[2 * k + 1])).collect::<Vec<_>>();
        let r0 = flat(&nodes);
        let v0 = flat(&velocities);
        let force = |r: &DVector<f64>, v: &DVector<f64>| {
            let (rn, vn) = (unflat(r), unflat(v));
            let beam = Beam { nodes: &rn, velocities: &vn, radius };
            flat(&world.beam_wall_loads(&grid, &beam).forces)
        };
        let beam = Beam { nodes: &nodes, velocities: &velocities, radius };
        let loads = world.beam_wall_loads(&grid, &beam);
        prop_assert!(loads.contacts >= 1);
        close(&fd(&|r| force(r, &v0), &r0), &loads.dense_d_position(), 1e-5)?;
        close(&fd(&|v| force(&r0, v), &v0), &loads.dense_d_velocity(), 1e-5)?;
        // The wall pushes the beam down (away from the wall), in total.
        let total: Vec2 = loads.forces.iter().sum();
        prop_assert!(total.dot(&nrm) < 0.0);
        for c in vertex_beam(tip, &beam, &l, &f) {
            prop_assert!(c.load.normal_force > 0.0 && c.load.friction_force.abs() < mu * c.load.normal_force + 1e-300);
        }

        // A disc pressed into the beam from below: Jacobian over (disc, nodes).
        let centre = Vec2::new(x_hit, y_beam) - (rd + radius - depth) * nrm;
        let disc = Disc::new(centre, rd);
        let contacts = disc_beam(&disc, Vec2::new(0.3, -0.2), &beam, &l, &f);
        prop_assert_eq!(contacts.len(), 1);
        let c = contacts[0];
        let e = c.element;
        // Slots: 0–1 disc, 3–4 node e, 5–6 node e + 1.
        let q0 = dv(&[centre.x, centre.y, nodes[e].x, nodes[e].y, nodes[e + 1].x, nodes[e + 1].y]);
        let slot = [0usize, 1, 3, 4, 5, 6];
        let force = |q: &DVector<f64>| {
            let mut rn = nodes.clone();
            rn[e] = Vec2::new(q[2], q[3]);
            rn[e + 1] = Vec2::new(q[4], q[5]);
            let b = Beam { nodes: &rn, velocities: &velocities, radius };
            let cs = disc_beam(&Disc::new(Vec2::new(q[0], q[1]), rd), Vec2::new(0.3, -0.2), &b, &l, &f);
            let load = cs.iter().find(|x| x.element == e).map(|x| x.load.force).unwrap_or_default();
            DVector::from_iterator(6, slot.iter().map(|&i| load[i]))
        };
        let an = DMatrix::from_fn(6, 6, |i, j| c.load.d_position[(slot[i], slot[j])]);
        close(&fd(&force, &q0), &an, 1e-5)?;
        // Action and reaction between the disc and the two nodes.
        let f_disc = Vec2::new(c.load.force[0], c.load.force[1]);
        let f_nodes = Vec2::new(c.load.force[3] + c.load.force[5], c.load.force[4] + c.load.force[6]);
        prop_assert!((f_disc + f_nodes).norm() < 1e-9 * f_disc.norm().max(1.0));
    }
}

#[test]
fn flat_capsule_is_held_at_both_ends_and_the_torque_is_continuous(
) -> Result<(), bucklebot_contact::ContactError> {
    // A capsule pressed onto a long wall: at ψ = 0 both ends carry the same force; tilting it
    // changes the torque smoothly (no jump across ψ = 0).
    let wall = Segment::new(Vec2::new(-10.0, 0.0), Vec2::new(10.0, 0.0));
    let l = law();
    let f = Friction::frictionless();
    let torque = |psi: f64| {
        let c = Capsule { center: Vec2::new(0.0, 0.45), angle: psi, half_length: 1.0, radius: 0.5 };
        capsule_segment(&c, &Motion::rest(), &wall, &l, &f)
    };
    let flat = torque(0.0);
    assert_eq!(flat.contacts, 2);
    assert!(flat.force[2].abs() < 1e-12);
    let (tp, tm) = (torque(1e-4).force[2], torque(-1e-4).force[2]);
    assert!(tp < 0.0 && tm > 0.0, "restoring torque toward flat: {tp} {tm}");
    assert!((tp + tm).abs() < 1e-9 * tp.abs().max(1e-300), "{tp} {tm}");
    // Linear in the tilt: no jump at ψ = 0.
    let t2 = torque(2e-4).force[2];
    assert!((t2 / tp - 2.0).abs() < 1e-3, "{tp} {t2}");
    Ok(())
}

#[test]
fn friction_bounded_for_all_slip_speeds() -> Result<(), bucklebot_contact::ContactError> {
    let f = Friction::new(0.7, 0.05)?;
    for k in -60..=60 {
        let v = 10f64.powf(k as f64 / 10.0) * if k % 2 == 0 { 1.0 } else { -1.0 };
        assert!(f.force(3.0, v).abs() < 0.7 * 3.0);
    }
    Ok(())
}

#[test]
fn world_wall_load_at_a_maze_corner_matches_central_differences(
) -> Result<(), bucklebot_contact::ContactError> {
    // The shipped maze in mm, a microbot pushed into the bottom-right outer corner (walls
    // meeting at (400, 0)), tilted, sliding and turning: several primitives at once.
    let mut world = bucklebot_contact::paper::maze()?;
    world.params.normal = NormalLaw::for_microbot(20.0, 15.0, 0.01)?;
    world.params.slip_velocity = 1.0;
    let grid = world.wall_grid(50.0)?;
    let m = Motion::new(Vec2::new(30.0, -20.0), 0.8);
    let make = |q: &DVector<f64>| Capsule::from_microbot(Vec2::new(q[0], q[1]), q[2], 45.0, 15.0);
    let q0 = dv(&[400.0 - 18.0, 7.45, -0.35]);
    let load = world.capsule_wall_load(&grid, &make(&q0)?, &m);
    assert!(load.contacts >= 2, "{load:?}");
    let force = |q: &DVector<f64>| match make(q) {
        Ok(c) => DVector::from_column_slice(world.capsule_wall_load(&grid, &c, &m).force.as_slice()),
        Err(_) => DVector::zeros(3),
    };
    let numeric = fd(&force, &q0);
    let analytic = DMatrix::from_column_slice(3, 3, load.d_position.as_slice());
    let err = (&numeric - &analytic).amax();
    assert!(err <= 1e-5 * analytic.amax(), "error {err:e}\n{analytic}\n{numeric}");
    // Pushed out of the corner: up and to the left.
    assert!(load.force[1] > 0.0 && load.force[0] < 0.0);
    Ok(())
}

proptest! {
    /// Friction held at a given slip ([`point_segment_load_held`]): the same load as the implicit
    /// kernel's when the held slip is the contact's own, no velocity Jacobian, and a position
    /// Jacobian that matches central differences with the held slip fixed (a beam point against
    /// a microbot's core).
    #[test]
    fn held_friction_load_and_jacobian(
        px in -0.3..0.3f64, gap in 0.002..0.02f64, angle in -1.0..1.0f64, held in -2.0..2.0f64,
        vp in (-1.0..1.0f64, -1.0..1.0f64), vs in (-1.0..1.0f64, -1.0..1.0f64), w in -3.0..3.0f64,
        mu in 0.05..1.0f64,
    ) {
        use bucklebot_contact::kernel::{point_segment_load, point_segment_load_held, PointSide, SegmentSide};
        let (l, f) = (law(), friction(mu));
        let (half, rs, rp) = (0.4, 0.05, 0.01);
        let e = |psi: f64| Vec2::new(psi.cos(), psi.sin());
        let n = bucklebot_contact::geometry::perp(e(angle));
        // The point sits over the core at `px` along it, `gap` inside the two radii.
        let p0 = px * e(angle) + (rs + rp - gap) * n;
        let side_p = PointSide::Point { velocity: Vec2::new(vp.0, vp.1) };
        let side_s = |c: Vec2| SegmentSide::Rigid { center: c, velocity: Vec2::new(vs.0, vs.1), angular_velocity: w };
        let eval = |q: &DVector<f64>, hold: Option<f64>| {
            let (p, c, psi) = (Vec2::new(q[0], q[1]), Vec2::new(q[2], q[3]), q[4]);
            let (a, b) = (c - half * e(psi), c + half * e(psi));
            match hold {
                Some(u) => point_segment_load_held(p, rp, side_p, a, b, rs, side_s(c), &l, &f, u),
                None => point_segment_load(p, rp, side_p, a, b, rs, side_s(c), &l, &f),
            }
        };
        let q0 = dv(&[p0.x, p0.y, 0.0, 0.0, angle]);
        let slot = [0usize, 1, 3, 4, 5];
        let own = eval(&q0, None).ok_or_else(|| TestCaseError::fail("no contact"))?;
        let same = eval(&q0, Some(own.slip)).ok_or_else(|| TestCaseError::fail("no contact"))?;
        prop_assert!((own.force - same.force).amax() <= 1e-12 * own.force.amax().max(1.0));
        let load = eval(&q0, Some(held)).ok_or_else(|| TestCaseError::fail("no contact"))?;
        prop_assert!(load.d_velocity.iter().all(|&x| x == 0.0), "a velocity Jacobian: {}", load.d_velocity);
        prop_assert!(load.friction_force.abs() <= mu * load.normal_force * (1.0 + 1e-12));
        prop_assert!(load.slip.to_bits() == own.slip.to_bits(), "slip {} against {}", load.slip, own.slip);
        let force = |q: &DVector<f64>| {
            let fq = eval(q, Some(held)).map(|x| x.force).unwrap_or_default();
            DVector::from_iterator(5, slot.iter().map(|&i| fq[i]))
        };
        let an = DMatrix::from_fn(5, 5, |i, j| load.d_position[(slot[i], slot[j])]);
        close(&fd(&force, &q0), &an, 1e-5)?;
    }
}
