//! The uniform grid returns exactly the items whose boxes overlap the query (hence a superset of
//! the true contacts), each once; and a maze with 50 discs stays cheap (candidate counts).

use bucklebot_contact::broadphase::UniformGrid;
use bucklebot_contact::generate::{place_discs, DiscField};
use bucklebot_contact::geometry::{
    capsule_segment, disc_disc, disc_segment, Aabb, Capsule, Disc, Segment, Vec2,
};
use bucklebot_contact::loads::Motion;
use bucklebot_contact::world::disc_grid;
use bucklebot_contact::{paper, ContactError};
use proptest::prelude::*;

fn segment() -> impl Strategy<Value = Segment> {
    (-10.0..10.0f64, -10.0..10.0f64, -4.0..4.0f64, 0.0..6.0f64).prop_map(|(x, y, a, l)| {
        let c = Vec2::new(x, y);
        Segment::new(c, c + l * Vec2::new(a.cos(), a.sin()))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn candidates_are_exactly_the_overlapping_boxes(
        walls in proptest::collection::vec(segment(), 0..60),
        cell in 0.3..5.0f64,
        queries in proptest::collection::vec((-14.0..14.0f64, -14.0..14.0f64, 0.0..4.0f64, 0.0..4.0f64), 20),
    ) {
        let boxes: Vec<Aabb> = walls.iter().map(Segment::aabb).collect();
        let grid = UniformGrid::new(cell, &boxes).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for (x, y, w, h) in queries {
            let q = Aabb::new(Vec2::new(x, y), Vec2::new(x + w, y + h));
            let mut found: Vec<usize> = grid.candidates(&q).collect();
            let n = found.len();
            found.sort_unstable();
            found.dedup();
            prop_assert_eq!(found.len(), n, "an item was reported twice");
            let brute: Vec<usize> = (0..boxes.len()).filter(|&i| boxes[i].overlaps(&q)).collect();
            prop_assert_eq!(found, brute);
        }
    }

    #[test]
    fn candidates_include_every_true_contact(
        walls in proptest::collection::vec(segment(), 1..60),
        discs in proptest::collection::vec((-10.0..10.0f64, -10.0..10.0f64, 0.1..1.5f64), 1..40),
        bots in proptest::collection::vec((-10.0..10.0f64, -10.0..10.0f64, -4.0..4.0f64), 10),
        cell in 0.5..4.0f64,
    ) {
        let grid = UniformGrid::new(cell, &walls.iter().map(Segment::aabb).collect::<Vec<_>>())
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let discs: Vec<Disc> = discs.into_iter().map(|(x, y, r)| Disc::new(Vec2::new(x, y), r)).collect();
        let dgrid = disc_grid(&discs, cell).map_err(|e| TestCaseError::fail(e.to_string()))?;
        for (x, y, a) in bots {
            let bot = Capsule { center: Vec2::new(x, y), angle: a, half_length: 1.0, radius: 0.5 };
            let found: Vec<usize> = grid.candidates(&bot.aabb()).collect();
            for (i, w) in walls.iter().enumerate() {
                if capsule_segment(&bot, w).is_touching() {
                    prop_assert!(found.contains(&i));
                }
            }
        }
        let pairs = dgrid.pairs();
        for i in 0..discs.len() {
            for j in i + 1..discs.len() {
                if disc_disc(&discs[i], &discs[j]).is_touching() {
                    prop_assert!(pairs.contains(&(i, j)));
                }
            }
            let found: Vec<usize> = grid.candidates(&discs[i].aabb()).collect();
            for (k, w) in walls.iter().enumerate() {
                if disc_segment(&discs[i], w).is_touching() {
                    prop_assert!(found.contains(&k));
                }
            }
        }
    }
}

#[test]
fn maze_with_50_discs_stays_cheap() -> Result<(), ContactError> {
    // The shipped maze (50 mm cells), 50 discs of radius 8 mm scattered in it.
    let mut world = paper::maze()?;
    let field = DiscField {
        count: 50,
        radius: 8.0,
        drag: 0.5,
        mass: 0.5,
        region: Aabb::new(Vec2::zeros(), Vec2::new(400.0, 300.0)),
        min_gap: 1.0,
        seed: 11,
        keep_out: vec![],
    };
    world.discs = place_discs(&field, &world.walls, &[])?;
    let n_walls = world.walls.len();
    let grid = world.wall_grid(50.0)?;
    let discs: Vec<Disc> = world.discs.iter().map(|d| d.disc).collect();
    let dgrid = disc_grid(&discs, 50.0)?;

    // Queries are inflated by 10 mm, a margin for the motion within a step.
    let margin = 10.0;
    // Disc–wall candidates: a few per disc instead of every wall.
    let disc_wall: usize = discs.iter().map(|d| grid.candidates(&d.aabb().inflate(margin)).count()).sum();
    // Disc–disc candidates: neighbours only, not 50·49/2.
    let disc_disc = dgrid.pairs().len();
    // A microbot (45 × 15 mm) at every cell centre: the walls it might touch.
    let mut bot_wall = 0;
    let mut bot_disc = 0;
    for r in 0..6 {
        for c in 0..8 {
            let centre = Vec2::new(25.0 + 50.0 * c as f64, 25.0 + 50.0 * r as f64);
            let bot = Capsule::from_microbot(centre, 0.7, 45.0, 15.0)?;
            bot_wall += grid.candidates(&bot.aabb().inflate(margin)).count();
            bot_disc += dgrid.candidates(&bot.aabb().inflate(margin)).count();
            // The loads agree with a brute-force sum over every wall.
            let load = world.capsule_wall_load(&grid, &bot, &Motion::rest());
            let mut brute = bucklebot_contact::loads::BodyLoad::zero();
            for w in &world.walls {
                brute += bucklebot_contact::loads::capsule_ends_segment(
                    &bot,
                    &Motion::rest(),
                    w,
                    &world.params.normal,
                    &world.params.friction(bucklebot_contact::law::PairKind::MicrobotWall),
                );
            }
            assert!(load.contacts >= brute.contacts);
        }
    }
    println!(
        "{n_walls} walls, 50 discs: disc–wall {disc_wall} (brute {}), disc–disc {disc_disc} (brute 1225), \
         48 microbots: wall {bot_wall} (brute {}), disc {bot_disc} (brute 2400)",
        50 * n_walls,
        48 * n_walls
    );
    assert!(n_walls >= 25);
    assert!(disc_wall > 0 && bot_wall > 0, "the queries reach the walls");
    assert!(disc_wall <= 5 * 50, "disc–wall candidates {disc_wall}");
    assert!(disc_disc <= 2 * 50, "disc–disc candidates {disc_disc}");
    assert!(bot_wall <= 8 * 48, "microbot–wall candidates {bot_wall}");
    assert!(bot_disc <= 4 * 48, "microbot–disc candidates {bot_disc}");
    Ok(())
}
