//! Generators of wall layouts and disc fields, unit-agnostic (the numbers are in the caller's
//! length unit).
//!
//! | generator | shape |
//! |---|---|
//! | [`room`] | the rectangle `[0, W] × [0, H]`, four walls |
//! | [`slit_wall`] | a wall on `y = 0` over `x ∈ [−X, X]` with a gap δ centred at `x = 0` ([`Slit`]) |
//! | [`corridor`] | walls at ±w/2 around a polyline centreline, ends closed or open (mitred bends) |
//! | [`dead_end`] | the straight corridor of width w from `x = 0` (open) to `x = L_p` (closed) on `y = 0` |
//! | [`closed_paths`] | two dead-end corridors opening on `x = 0`: a short straight one and a long L-shaped one |
//! | [`crate::maze::Maze::walls`] | a maze drawn as ASCII art |
//! | [`place_discs`] | non-overlapping discs at seeded random positions in a region, clear of walls |

use crate::error::{finite, non_negative, positive, ContactError, Result};
use crate::geometry::{perp, point_segment, Aabb, Disc, Polygon, Segment, Slit, Vec2};
use crate::rng::SplitMix64;
use crate::world::DiscBody;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The walls of the room `[0, width] × [0, height]`.
pub fn room(width: f64, height: f64) -> Result<Vec<Segment>> {
    Ok(Polygon::rectangle(Vec2::zeros(), Vec2::new(width, height))?.segments())
}

/// A slit: the wall `y = 0`, `x ∈ [−half_span, half_span]`, with a clear gap `gap` (δ) centred
/// at `x = 0`; `thickness` 0 for segments (see [`Slit`] for the shape).
pub fn slit_wall(gap: f64, half_span: f64, thickness: f64) -> Result<Vec<Segment>> {
    Slit { y_wall: 0.0, gap_center_x: 0.0, gap, x_min: -half_span, x_max: half_span, thickness }.walls()
}

/// Walls of a corridor of clear width `width` around `centerline` (≥ 2 points): two side walls
/// offset by ±w/2 (mitred at bends, which must turn by less than about 130°), plus an end wall
/// across the last point if `closed_end` and across the first if `closed_start`. The path
/// length measured along the centreline is the corridor's length.
pub fn corridor(
    width: f64,
    centerline: &[Vec2],
    closed_start: bool,
    closed_end: bool,
) -> Result<Vec<Segment>> {
    positive("corridor.width", width)?;
    if centerline.len() < 2 {
        return Err(ContactError::InvalidParameter {
            name: "corridor.centerline",
            value: centerline.len() as f64,
            reason: "needs at least 2 points",
        });
    }
    let mut normals = Vec::with_capacity(centerline.len() - 1);
    for w in centerline.windows(2) {
        finite("corridor.centerline", w[0].x + w[0].y + w[1].x + w[1].y)?;
        let d = w[1] - w[0];
        let len = d.norm();
        if len <= 0.0 {
            return Err(ContactError::InvalidParameter {
                name: "corridor.centerline",
                value: len,
                reason: "consecutive points must differ",
            });
        }
        normals.push(perp(d) / len);
    }
    let h = 0.5 * width;
    let m = centerline.len() - 1;
    let mut left = Vec::with_capacity(m + 1);
    let mut right = Vec::with_capacity(m + 1);
    for (k, &c) in centerline.iter().enumerate() {
        let offset = if k == 0 {
            normals[0]
        } else if k == m {
            normals[m - 1]
        } else {
            let (n0, n1) = (normals[k - 1], normals[k]);
            let denom = 1.0 + n0.dot(&n1);
            if denom < 0.1 {
                return Err(ContactError::InvalidParameter {
                    name: "corridor.centerline",
                    value: k as f64,
                    reason: "turns too sharply at this point (more than about 130°)",
                });
            }
            (n0 + n1) / denom
        };
        left.push(c + h * offset);
        right.push(c - h * offset);
    }
    let mut out: Vec<Segment> = left.windows(2).map(|w| Segment::new(w[0], w[1])).collect();
    out.extend(right.windows(2).map(|w| Segment::new(w[0], w[1])));
    if closed_end {
        out.push(Segment::new(left[m], right[m]));
    }
    if closed_start {
        out.push(Segment::new(left[0], right[0]));
    }
    Ok(out)
}

/// A closed dead-end path: the corridor of width `width` along `y = 0` from `x = 0` (open, the
/// start) to `x = length` (closed).
pub fn dead_end(width: f64, length: f64) -> Result<Vec<Segment>> {
    positive("dead_end.length", length)?;
    corridor(width, &[Vec2::zeros(), Vec2::new(length, 0.0)], false, true)
}

/// Centrelines of the two closed paths of [`closed_paths`]: the short one along `y = 0` from
/// `x = 0` to `x = short_length`; the long one along `y = separation` to
/// `x = long_length / 2`, then up (+y) for the other half.
pub fn closed_path_centerlines(
    short_length: f64,
    long_length: f64,
    separation: f64,
) -> Result<[Vec<Vec2>; 2]> {
    positive("short_length", short_length)?;
    positive("long_length", long_length)?;
    positive("separation", separation)?;
    let a = 0.5 * long_length;
    Ok([
        vec![Vec2::zeros(), Vec2::new(short_length, 0.0)],
        vec![Vec2::new(0.0, separation), Vec2::new(a, separation), Vec2::new(a, separation + a)],
    ])
}

/// Two closed paths of width `width` opening on `x = 0`: the short one straight along `y = 0`
/// (length `short_length`), the long one L-shaped starting at `y = separation` (length
/// `long_length` along its centreline). `separation` must exceed `width` so they do not touch.
/// Returns `(short, long)` walls.
pub fn closed_paths(
    width: f64,
    short_length: f64,
    long_length: f64,
    separation: f64,
) -> Result<(Vec<Segment>, Vec<Segment>)> {
    if separation <= width {
        return Err(ContactError::InvalidParameter {
            name: "separation",
            value: separation,
            reason: "must exceed the corridor width",
        });
    }
    let [short, long] = closed_path_centerlines(short_length, long_length, separation)?;
    Ok((corridor(width, &short, false, true)?, corridor(width, &long, false, true)?))
}

/// Seeded random placement of equal discs ([`place_discs`]); lengths in the world's unit,
/// `drag` and `mass` as in [`DiscBody`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscField {
    /// Number of discs.
    pub count: usize,
    /// Their radius.
    pub radius: f64,
    /// Disc–floor drag of each.
    pub drag: f64,
    /// Mass of each.
    pub mass: f64,
    /// Region the discs lie in (whole discs, not only centres).
    pub region: Aabb,
    /// Smallest clearance between two discs, and between a disc and a wall.
    pub min_gap: f64,
    /// Seed of the SplitMix64 stream.
    pub seed: u64,
    /// Discs kept free (e.g. the robot's start), to be cleared by `radius + min_gap`.
    pub keep_out: Vec<Disc>,
}

/// Candidate positions tried per disc before [`place_discs`] gives up.
pub const ATTEMPTS_PER_DISC: usize = 2000;

/// Largest number of discs in one field. The simulator's disc step costs about as much per disc
/// as the beam per element, so tens of thousands of discs are far beyond what a run can use.
pub const MAX_DISCS: usize = 20_000;

/// Jamming coverage of random sequential adsorption of equal discs in the plane (Hinrichsen,
/// Feder and Jøssang 1986: 0.5472): rejection sampling cannot cover more of the region, so a
/// field asking for more is refused at once instead of after `ATTEMPTS_PER_DISC × count` tries.
pub const RSA_JAMMING_COVERAGE: f64 = 0.5472;

/// Place `field.count` discs by rejection sampling: centres uniform in the region shrunk by the
/// radius, accepted when clear of every wall, every disc already placed (`existing` and earlier
/// ones) and every keep-out disc by at least `min_gap`. Deterministic for a given field and
/// walls (SplitMix64 from `seed`). Fails with [`ContactError::Placement`] after
/// [`ATTEMPTS_PER_DISC`] × count candidates.
pub fn place_discs(field: &DiscField, walls: &[Segment], existing: &[DiscBody]) -> Result<Vec<DiscBody>> {
    positive("disc_field.radius", field.radius)?;
    non_negative("disc_field.drag", field.drag)?;
    non_negative("disc_field.mass", field.mass)?;
    non_negative("disc_field.min_gap", field.min_gap)?;
    let r = field.radius;
    let lo = field.region.min + Vec2::new(r, r);
    let hi = field.region.max - Vec2::new(r, r);
    finite("disc_field.region", lo.x + lo.y + hi.x + hi.y)?;
    if field.count > 0 && (hi.x < lo.x || hi.y < lo.y) {
        return Err(ContactError::InvalidParameter {
            name: "disc_field.region",
            value: (field.region.max - field.region.min).min(),
            reason: "is smaller than a disc",
        });
    }
    if field.count > MAX_DISCS {
        return Err(ContactError::InvalidParameter {
            name: "disc_field.count",
            value: field.count as f64,
            reason: "is more than MAX_DISCS = 20000 discs in one field",
        });
    }
    // Each disc excludes a disc of radius r + min_gap/2 from the others.
    let excluded = field.count as f64 * PI * (r + 0.5 * field.min_gap).powi(2);
    let area = (field.region.max.x - field.region.min.x) * (field.region.max.y - field.region.min.y);
    if excluded > RSA_JAMMING_COVERAGE * area {
        return Err(ContactError::InvalidParameter {
            name: "disc_field.count",
            value: field.count as f64,
            reason: "discs (with min_gap) would cover more of the region than random placement can (0.547 of its area)",
        });
    }
    let mut rng = SplitMix64::new(field.seed);
    let mut placed: Vec<DiscBody> = Vec::with_capacity(field.count);
    let budget = ATTEMPTS_PER_DISC.saturating_mul(field.count.max(1));
    let mut attempts = 0;
    while placed.len() < field.count {
        if attempts >= budget {
            return Err(ContactError::Placement { placed: placed.len(), requested: field.count, attempts });
        }
        attempts += 1;
        let c = Vec2::new(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y));
        let clear_of = |d: &Disc| (c - d.center).norm() >= r + d.radius + field.min_gap;
        let ok = walls.iter().all(|w| point_segment(c, w).distance >= r + field.min_gap)
            && existing.iter().chain(placed.iter()).all(|b| clear_of(&b.disc))
            && field.keep_out.iter().all(|k| (c - k.center).norm() >= r + k.radius + field.min_gap);
        if ok {
            placed.push(DiscBody { disc: Disc::new(c, r), drag: field.drag, mass: field.mass });
        }
    }
    Ok(placed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn dead_end_shape() -> Result<()> {
        let w = dead_end(2.0, 10.0)?;
        assert_eq!(w.len(), 3);
        assert!(w.contains(&Segment::new(Vec2::new(0.0, 1.0), Vec2::new(10.0, 1.0))));
        assert!(w.contains(&Segment::new(Vec2::new(10.0, 1.0), Vec2::new(10.0, -1.0))));
        Ok(())
    }

    #[test]
    fn mitred_bend_keeps_the_width() -> Result<()> {
        let w = corridor(2.0, &[Vec2::zeros(), Vec2::new(5.0, 0.0), Vec2::new(5.0, 5.0)], false, true)?;
        // Inner corner at (4, 1), outer at (6, −1).
        assert!(w.iter().any(|s| (s.b - Vec2::new(4.0, 1.0)).norm() < 1e-12));
        assert!(w.iter().any(|s| (s.b - Vec2::new(6.0, -1.0)).norm() < 1e-12));
        assert!(
            corridor(1.0, &[Vec2::zeros(), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.01)], false, false).is_err()
        );
        Ok(())
    }

    #[test]
    fn closed_path_lengths() -> Result<()> {
        let [s, l] = closed_path_centerlines(3.0, 5.0, 2.0)?;
        let len = |p: &[Vec2]| p.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
        assert_relative_eq!(len(&s), 3.0);
        assert_relative_eq!(len(&l), 5.0);
        assert!(closed_paths(2.0, 3.0, 5.0, 1.0).is_err());
        Ok(())
    }

    #[test]
    fn crowded_placement_fails_cleanly() {
        let field = DiscField {
            count: 100,
            radius: 1.0,
            drag: 1.0,
            mass: 1.0,
            region: Aabb::new(Vec2::zeros(), Vec2::new(10.0, 10.0)),
            min_gap: 0.0,
            seed: 1,
            keep_out: vec![],
        };
        // More than random placement can cover (3.14 of the region's area): refused at once.
        assert!(matches!(
            place_discs(&field, &[], &[]),
            Err(ContactError::InvalidParameter { name: "disc_field.count", .. })
        ));
        let huge = DiscField { count: MAX_DISCS + 1, radius: 1e-3, ..field.clone() };
        assert!(matches!(
            place_discs(&huge, &[], &[]),
            Err(ContactError::InvalidParameter { name: "disc_field.count", .. })
        ));
        // Within the coverage bound, but a keep-out disc leaves no room: tried, then refused.
        let blocked = DiscField { count: 10, keep_out: vec![Disc::new(Vec2::new(5.0, 5.0), 7.0)], ..field };
        assert!(matches!(place_discs(&blocked, &[], &[]), Err(ContactError::Placement { placed: 0, .. })));
    }
}
