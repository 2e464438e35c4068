//! World files: the shipped ones parse and match their specs; unknown keys and bad values are
//! rejected with the key named; round trips; units; the seeded disc field.

use bucklebot_contact::geometry::{point_segment, Vec2};
use bucklebot_contact::maze::Maze;
use bucklebot_contact::paper::{self, WORLD_FILES};
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::{ContactError, World};
use std::path::PathBuf;

fn worlds_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../worlds")
}

fn same(a: &World, b: &World) {
    assert_eq!(a.unit, b.unit);
    assert_eq!(a.walls, b.walls);
    assert_eq!(a.discs, b.discs);
    assert_eq!(a.params, b.params);
}

#[test]
fn shipped_world_files_parse_and_match_their_specs() -> Result<(), ContactError> {
    for name in WORLD_FILES {
        let path = worlds_dir().join(format!("{name}.toml"));
        let w = World::from_file(&path)?;
        w.validate()?;
        assert_eq!(w.name, name);
        assert!(!w.walls.is_empty(), "{name}");
        let spec = paper::spec(name)
            .ok_or(ContactError::InvalidWorld { key: name.into(), reason: "no spec".into() })?;
        same(&w, &spec.build()?);
    }
    assert!(paper::spec("nope").is_none());
    Ok(())
}

#[test]
fn shipped_worlds_have_the_documented_shapes() -> Result<(), ContactError> {
    let room = paper::room()?;
    assert_eq!(room.walls.len(), 4);
    let b = room.bounds().ok_or(ContactError::InvalidWorld { key: "room".into(), reason: "empty".into() })?;
    assert_eq!((b.min, b.max), (Vec2::zeros(), Vec2::new(800.0, 600.0)));

    let slit = paper::slit()?;
    assert_eq!(slit.walls.len(), 2);
    assert!((slit.walls[1].a.x - slit.walls[0].b.x - 60.0).abs() < 1e-12);

    let maze = paper::maze()?;
    let b = maze.bounds().ok_or(ContactError::InvalidWorld { key: "maze".into(), reason: "empty".into() })?;
    assert_eq!((b.min, b.max), (Vec2::zeros(), Vec2::new(400.0, 300.0)));
    let m = Maze::paper();
    assert_eq!(m.path((5, 0), (0, 7)).map(|p| p.len()), Some(33));

    let dead = paper::dead_end()?;
    assert_eq!(dead.walls.len(), 3);

    let paths = paper::closed_paths()?;
    assert_eq!(paths.walls.len(), 3 + 5);

    let discs = paper::room_50_discs()?;
    assert_eq!(discs.discs.len(), 50);
    for (i, a) in discs.discs.iter().enumerate() {
        let c = a.disc.center;
        assert!((c - Vec2::new(300.0, 300.0)).norm() >= 80.0 + 12.5 + 5.0);
        for w in &discs.walls {
            assert!(point_segment(c, w).distance >= 12.5 + 5.0 - 1e-9);
        }
        for b in &discs.discs[i + 1..] {
            assert!((c - b.disc.center).norm() >= 25.0 + 5.0 - 1e-9);
        }
    }
    // Pinned: the field must not drift with a change of generator or placement order.
    let first = discs.discs[0].disc.center;
    assert!((first - Vec2::new(FIRST_DISC[0], FIRST_DISC[1])).norm() < 1e-9, "first disc at {first:?}");
    // Deterministic.
    same(&discs, &paper::room_50_discs()?);
    Ok(())
}

/// Centre of the first disc of `room_50_discs.toml` (seed 2024), mm.
const FIRST_DISC: [f64; 2] = [370.5901835715131, 68.4083473804233];

#[test]
fn unknown_keys_are_rejected_by_name() {
    let cases = [
        ("unit = \"mm\"\ncolour = 1\n", "colour"),
        ("unit = \"mm\"\n[[disc]]\ncenter = [0.0, 0.0]\nradius = 1.0\nradiu = 2.0\n", "radiu"),
        ("unit = \"mm\"\n[friction]\nmicrobot_wal = 0.5\n", "microbot_wal"),
        ("unit = \"mm\"\n[[slit]]\ny_wall = 0.0\ngap = 1.0\nx_min = -5.0\nx_max = 5.0\nwidth = 1.0\n", "width"),
        (
            "unit = \"mm\"\n[[disc_field]]\ncount = 1\nradius = 1.0\nseed = 1\nregion = { min = [0.0, 0.0], max = [9.0, 9.0], pad = 1 }\n",
            "pad",
        ),
        ("unit = \"cm\"\n", "cm"),
        ("name = \"no unit\"\n", "unit"),
        ("unit = \"mm\"\n[[segment]]\na = [0.0, 0.0]\n", "b"),
    ];
    for (text, key) in cases {
        match World::from_toml_str(text) {
            Err(ContactError::Parse { message, .. }) => {
                assert!(message.contains(key), "message for `{key}` does not name it: {message}");
            }
            other => panic!("expected a parse error naming `{key}`, got {other:?}"),
        }
    }
}

#[test]
fn bad_values_name_their_key() {
    let cases = [
        ("unit = \"mm\"\n[[disc]]\ncenter = [0.0, 0.0]\nradius = -1.0\n", "disc[0].radius"),
        ("unit = \"mm\"\n[[polyline]]\npoints = [[0.0, 0.0]]\n", "polyline[0].points"),
        ("unit = \"mm\"\n[[polyline]]\npoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]\n", "polyline[0].points[2]"),
        ("unit = \"mm\"\n[[slit]]\ny_wall = 0.0\ngap = 20.0\nx_min = -5.0\nx_max = 5.0\n", "slit[0]"),
        ("unit = \"mm\"\n[[maze]]\ncell = 1.0\nlayout = \"+-*+\\n|  |\\n+--+\"\n", "maze[0].layout"),
        ("unit = \"mm\"\n[[maze]]\ncell = 0.0\nlayout = \"+--+\\n|  |\\n+--+\"\n", "maze[0].cell"),
        ("unit = \"mm\"\n[friction]\nmicrobot_wall = -0.5\n", "friction"),
        (
            "unit = \"mm\"\n[[disc_field]]\ncount = 500\nradius = 1.0\nseed = 1\nregion = { min = [0.0, 0.0], max = [9.0, 9.0] }\n",
            "disc_field[0]",
        ),
    ];
    for (text, key) in cases {
        match World::from_toml_str(text) {
            Err(ContactError::InvalidWorld { key: k, reason }) => assert_eq!(k, key, "{reason}"),
            other => panic!("expected an invalid-world error for `{key}`, got {other:?}"),
        }
    }
    let missing = World::from_file(worlds_dir().join("missing.toml"));
    assert!(matches!(missing, Err(ContactError::Io { .. })));
}

#[test]
fn every_entry_kind_parses() -> Result<(), ContactError> {
    // The schema example of the `file` module.
    let text = r#"
        unit = "mm"
        name = "example"
        [friction]
        microbot_wall = 0.7
        [[segment]]
        a = [0.0, 0.0]
        b = [100.0, 0.0]
        [[polyline]]
        points = [[0.0, 50.0], [50.0, 50.0], [50.0, 100.0]]
        [[polygon]]
        vertices = [[200.0, 0.0], [260.0, 0.0], [230.0, 40.0]]
        [[rectangle]]
        min = [-300.0, -300.0]
        max = [300.0, 300.0]
        [[slit]]
        y_wall = 150.0
        gap = 60.0
        x_min = -300.0
        x_max = 300.0
        thickness = 4.0
        [[corridor]]
        width = 60.0
        centerline = [[-250.0, -200.0], [0.0, -200.0]]
        [[maze]]
        cell = 50.0
        origin = [-250.0, 200.0]
        layout = """
        +--+--+
        |     |
        +  +--+
        """
        [[disc]]
        center = [100.0, 100.0]
        radius = 12.5
        [[disc_field]]
        count = 10
        radius = 12.5
        region = { min = [-280.0, -150.0], max = [280.0, 130.0] }
        seed = 7
        min_gap = 5.0
        keep_out = [{ center = [0.0, 0.0], radius = 60.0 }]
    "#;
    // The indented layout is not a valid maze (corners must start the line): dedent it.
    let text: String = text.lines().map(|l| l.trim_start()).collect::<Vec<_>>().join("\n");
    let w = World::from_toml_str(&text)?;
    assert_eq!(w.walls.len(), 1 + 2 + 3 + 4 + 8 + 3 + 4);
    assert_eq!(w.discs.len(), 11);
    assert!((w.params.friction.microbot_wall - 0.7).abs() < 1e-15);
    assert!((w.discs[0].drag - bucklebot_contact::world::DEFAULT_DISC_DRAG).abs() < 1e-15);
    Ok(())
}

#[test]
fn round_trip_and_units() -> Result<(), ContactError> {
    let w = paper::room_50_discs()?;
    let text = w.to_toml_string()?;
    let back = World::from_toml_str(&text)?;
    same(&w, &back);

    let ell = 150.0;
    let d = w.in_beam_lengths(ell)?;
    assert_eq!(d.unit, LengthUnit::BeamLength);
    assert!((d.walls[1].a - w.walls[1].a / ell).norm() < 1e-15);
    assert!((d.discs[3].disc.radius - 12.5 / ell).abs() < 1e-15);
    assert!((d.discs[3].drag - w.discs[3].drag).abs() < 1e-15);
    let mm = d.in_mm(ell)?;
    for (a, b) in mm.walls.iter().zip(&w.walls) {
        assert!((a.a - b.a).norm() < 1e-9 && (a.b - b.b).norm() < 1e-9);
    }
    // A file in beam lengths is taken as is.
    let f =
        World::from_toml_str("unit = \"beam_length\"\n[[rectangle]]\nmin = [0.0, 0.0]\nmax = [2.0, 1.0]\n")?;
    assert_eq!(f.in_beam_lengths(ell)?.walls, f.walls);
    assert!(w.in_beam_lengths(-1.0).is_err());
    Ok(())
}
