//! Closest-point queries against brute-force sampling, sign conventions, and symmetry under
//! swapping the two shapes.

use bucklebot_contact::geometry::{
    capsule_capsule, capsule_disc, capsule_segment, disc_capsule, disc_disc, disc_segment, point_segment,
    point_segment_contact, segment_segment, unit, Capsule, Contact, Disc, Segment, Vec2,
};
use proptest::prelude::*;

const SAMPLES: usize = 2000;

fn vec2() -> impl Strategy<Value = Vec2> {
    (-3.0..3.0f64, -3.0..3.0f64).prop_map(|(x, y)| Vec2::new(x, y))
}

fn segment() -> impl Strategy<Value = Segment> {
    (vec2(), vec2()).prop_map(|(a, b)| Segment::new(a, b))
}

fn capsule() -> impl Strategy<Value = Capsule> {
    (vec2(), -4.0..4.0f64, 0.0..1.5f64, 0.05..0.8f64)
        .prop_map(|(center, angle, half_length, radius)| Capsule { center, angle, half_length, radius })
}

fn disc() -> impl Strategy<Value = Disc> {
    (vec2(), 0.05..1.0f64).prop_map(|(c, r)| Disc::new(c, r))
}

/// Brute-force distance from `p` to `s` by sampling, with the sampling's resolution.
fn brute_point_segment(p: Vec2, s: &Segment) -> (f64, f64) {
    let min = (0..=SAMPLES)
        .map(|i| (p - s.point_at(i as f64 / SAMPLES as f64)).norm())
        .fold(f64::INFINITY, f64::min);
    (min, s.length() / SAMPLES as f64)
}

/// Brute-force distance between two segments: sample each and project on the other (exact
/// point–segment distances, themselves checked against sampling below).
fn brute_segment_segment(s1: &Segment, s2: &Segment) -> (f64, f64) {
    let one = |a: &Segment, b: &Segment| {
        (0..=SAMPLES)
            .map(|i| point_segment(a.point_at(i as f64 / SAMPLES as f64), b).distance)
            .fold(f64::INFINITY, f64::min)
    };
    (one(s1, s2).min(one(s2, s1)), s1.length().max(s2.length()) / SAMPLES as f64)
}

/// The contact satisfies its conventions: unit normal, and moving the body by ε along the
/// normal lowers the depth by ε.
fn check_conventions(c: &Contact, depth_after_shift: impl Fn(Vec2) -> f64) -> Result<(), TestCaseError> {
    prop_assert!((c.normal.norm() - 1.0).abs() < 1e-12);
    prop_assert!((c.gap() + c.depth).abs() < 1e-15);
    let eps = 1e-7;
    let moved = depth_after_shift(eps * c.normal);
    prop_assert!((c.depth - moved - eps).abs() < 1e-9, "depth {} → {} after ε along n", c.depth, moved);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn point_segment_matches_sampling(p in vec2(), s in segment()) {
        let pr = point_segment(p, &s);
        let (brute, res) = brute_point_segment(p, &s);
        prop_assert!(pr.distance <= brute + 1e-12);
        prop_assert!(brute <= pr.distance + res);
        prop_assert!((0.0..=1.0).contains(&pr.t));
        prop_assert!((s.point_at(pr.t) - pr.point).norm() < 1e-12);
        prop_assert!(((p - pr.point).norm() - pr.distance).abs() < 1e-12);
    }

    #[test]
    fn segment_segment_matches_sampling(s1 in segment(), s2 in segment()) {
        let cp = segment_segment(&s1, &s2);
        let (brute, res) = brute_segment_segment(&s1, &s2);
        prop_assert!(cp.distance <= brute + 1e-9);
        prop_assert!(brute <= cp.distance + res + 1e-12);
        prop_assert!((s1.point_at(cp.s) - cp.on_first).norm() < 1e-12);
        prop_assert!((s2.point_at(cp.t) - cp.on_second).norm() < 1e-12);
    }

    #[test]
    fn capsule_segment_matches_sampling(c in capsule(), s in segment()) {
        let k = capsule_segment(&c, &s);
        let (core, res) = brute_segment_segment(&c.axis(), &s);
        prop_assert!(-k.depth <= core - c.radius + 1e-9);
        prop_assert!(core - c.radius <= -k.depth + res + 1e-12);
        if segment_segment(&c.axis(), &s).distance > 1e-6 {
            check_conventions(&k, |d| capsule_segment(&Capsule { center: c.center + d, ..c }, &s).depth)?;
        }
    }

    #[test]
    fn capsule_disc_matches_sampling(c in capsule(), d in disc()) {
        let k = capsule_disc(&c, &d);
        let (core, res) = brute_point_segment(d.center, &c.axis());
        let gap = core - c.radius - d.radius;
        prop_assert!(-k.depth <= gap + 1e-12 && gap <= -k.depth + res + 1e-12);
        if core > 1e-6 {
            check_conventions(&k, |s| capsule_disc(&Capsule { center: c.center + s, ..c }, &d).depth)?;
            // Swapping: same depth and point, opposite normal.
            let sw = disc_capsule(&d, &c);
            prop_assert!((sw.depth - k.depth).abs() < 1e-12);
            prop_assert!((sw.normal + k.normal).norm() < 1e-12);
            prop_assert!((sw.point - k.point).norm() < 1e-12);
        }
    }

    #[test]
    fn capsule_capsule_matches_sampling_and_swaps(a in capsule(), b in capsule()) {
        let k = capsule_capsule(&a, &b);
        let (core, res) = brute_segment_segment(&a.axis(), &b.axis());
        let gap = core - a.radius - b.radius;
        prop_assert!(-k.depth <= gap + 1e-9 && gap <= -k.depth + res + 1e-12);
        let exact = segment_segment(&a.axis(), &b.axis()).distance;
        if exact > 1e-6 {
            check_conventions(&k, |s| capsule_capsule(&Capsule { center: a.center + s, ..a }, &b).depth)?;
        }
        // Swapping: the same depth; for non-parallel cores also the same point and the
        // opposite normal (parallel cores have many closest pairs).
        let sw = capsule_capsule(&b, &a);
        prop_assert!((sw.depth - k.depth).abs() < 1e-9);
        let skew = (a.angle - b.angle).sin().abs();
        if exact > 1e-6 && skew > 0.05 && a.half_length > 0.0 && b.half_length > 0.0 {
            prop_assert!((sw.normal + k.normal).norm() < 1e-6);
            prop_assert!((sw.point - k.point).norm() < 1e-6);
        }
    }

    #[test]
    fn disc_queries_match_closed_forms(a in disc(), b in disc(), s in segment()) {
        let k = disc_disc(&a, &b);
        let d = (a.center - b.center).norm();
        prop_assert!((k.depth - (a.radius + b.radius - d)).abs() < 1e-12);
        let sw = disc_disc(&b, &a);
        prop_assert!((sw.depth - k.depth).abs() < 1e-12);
        prop_assert!((sw.normal + k.normal).norm() < 1e-12);
        prop_assert!((sw.point - k.point).norm() < 1e-12);
        check_conventions(&k, |sh| disc_disc(&Disc::new(a.center + sh, a.radius), &b).depth)?;

        let w = disc_segment(&a, &s);
        let (core, res) = brute_point_segment(a.center, &s);
        prop_assert!(-w.depth <= core - a.radius + 1e-12 && core - a.radius <= -w.depth + res + 1e-12);
        prop_assert_eq!(w, point_segment_contact(a.center, a.radius, &s));
        if core > 1e-6 {
            check_conventions(&w, |sh| disc_segment(&Disc::new(a.center + sh, a.radius), &s).depth)?;
        }
    }

    #[test]
    fn contact_point_is_midway_between_the_surfaces(c in capsule(), s in segment()) {
        let k = capsule_segment(&c, &s);
        let cp = segment_segment(&c.axis(), &s);
        prop_assume!(cp.distance > 1e-6);
        let body_surface = cp.on_first - c.radius * k.normal;
        prop_assert!((k.point - 0.5 * (body_surface + cp.on_second)).norm() < 1e-12);
    }
}

#[test]
fn sign_conventions_on_a_floor() -> Result<(), bucklebot_contact::ContactError> {
    let floor = Segment::new(Vec2::new(-10.0, 0.0), Vec2::new(10.0, 0.0));
    // A microbot (L = 3, W = 1) lying on the floor, 0.1 into it: pushed up.
    let bot = Capsule::from_microbot(Vec2::new(0.0, 0.4), 0.0, 3.0, 1.0)?;
    let k = capsule_segment(&bot, &floor);
    assert!((k.depth - 0.1).abs() < 1e-12);
    assert!((k.normal - Vec2::y()).norm() < 1e-12);
    assert!(k.is_touching());
    // The same microbot standing on its rear end, 0.2 above the floor: a gap of 0.2.
    let up = Capsule::from_microbot(Vec2::new(0.0, 1.7), std::f64::consts::FRAC_PI_2, 3.0, 1.0)?;
    let k = capsule_segment(&up, &floor);
    assert!((k.gap() - 0.2).abs() < 1e-12 && !k.is_touching());
    assert!((k.normal - Vec2::y()).norm() < 1e-12);
    // Below the floor, the normal points down: from the obstacle toward the body.
    let below = Capsule::from_microbot(Vec2::new(0.0, -0.4), 0.3, 3.0, 1.0)?;
    assert!(capsule_segment(&below, &floor).normal.y < 0.0);
    // Discs: the obstacle pushes the body along +normal.
    let k = disc_disc(&Disc::new(Vec2::new(1.5, 0.0), 1.0), &Disc::new(Vec2::zeros(), 1.0));
    assert!((k.normal - Vec2::x()).norm() < 1e-12 && (k.depth - 0.5).abs() < 1e-12);
    assert!((k.point - Vec2::new(0.75, 0.0)).norm() < 1e-12);
    assert!((unit(0.0) - Vec2::x()).norm() < 1e-15);
    Ok(())
}
