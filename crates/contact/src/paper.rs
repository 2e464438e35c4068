//! The worlds of the paper's figures, in millimetres, exactly as shipped in the workspace's
//! `worlds/` folder (the tests check that each file builds to the same world).
//!
//! The paper gives few dimensions (scale bars of 50 mm, a slit of δ = 6 cm in Fig. 3c); the
//! rest are choices of this project, made at the paper's scale (a 45 mm × 15 mm microbot, beams
//! of ℓ ≈ 100–300 mm, speeds ≈ 150 mm/s):
//!
//! | function | file | what |
//! |---|---|---|
//! | [`room`] | `room.toml` | an 800 × 600 mm rectangular room (free runs, MSD, wall approach of Fig. 3a) |
//! | [`slit`] | `slit.toml` | a 1 m wall on y = 0 with a gap δ = 60 mm centred at x = 0 (Fig. 3c–d); bodies start below (y < 0) |
//! | [`maze`] | `maze.toml` | [`crate::maze::PAPER_LAYOUT`] with 50 mm cells: 400 × 300 mm, entrance left of the bottom row, exit right of the top row (Fig. 1b–c) |
//! | [`dead_end`] | `dead_end.toml` | a 120 mm wide corridor, open at x = 0, closed at x = 800 mm (Fig. 4a) |
//! | [`closed_paths`] | `closed_paths.toml` | two 120 mm wide closed paths opening on x = 0: short, straight, 1000 mm along y = 0; long, L-shaped, 1800 mm from y = 300 mm (Fig. 4b: back after 14 s and 25 s at ≈ 150 mm/s) |
//! | [`room_50_discs`] | `room_50_discs.toml` | a 600 × 600 mm room with 50 discs of radius 12.5 mm from seed 2024, at least 5 mm apart and from the walls, the central 80 mm kept free for the robot (Fig. 4c–d) |

use crate::error::Result;
use crate::file::{
    CorridorSpec, DiscFieldSpec, KeepOutSpec, MazeSpec, RectangleSpec, RegionSpec, SlitSpec, WorldFile,
};
use crate::maze::{PAPER_CELL_MM, PAPER_LAYOUT};
use crate::world::{LengthUnit, World, DEFAULT_DISC_DRAG, DEFAULT_DISC_MASS};

/// Names of the shipped world files, without the `.toml` extension.
pub const WORLD_FILES: [&str; 6] = ["room", "slit", "maze", "dead_end", "closed_paths", "room_50_discs"];

/// The slit of Fig. 3c, mm.
pub const SLIT_GAP_MM: f64 = 60.0;
/// Width of the shipped closed paths, mm.
pub const PATH_WIDTH_MM: f64 = 120.0;

fn file(name: &str, description: &str) -> WorldFile {
    WorldFile {
        unit: LengthUnit::Millimetre,
        name: name.into(),
        description: description.into(),
        friction: None,
        segments: vec![],
        polylines: vec![],
        polygons: vec![],
        rectangles: vec![],
        slits: vec![],
        corridors: vec![],
        mazes: vec![],
        discs: vec![],
        disc_fields: vec![],
    }
}

/// The spec of the shipped world `name` (one of [`WORLD_FILES`]); `None` for another name.
pub fn spec(name: &str) -> Option<WorldFile> {
    let mut f = file(name, "");
    match name {
        "room" => {
            f.description = "800 x 600 mm rectangular room".into();
            f.rectangles.push(RectangleSpec { min: [0.0, 0.0], max: [800.0, 600.0] });
        }
        "slit" => {
            f.description = "1 m wall on y = 0 with a 60 mm gap at x = 0 (Fig. 3c)".into();
            f.slits.push(SlitSpec {
                y_wall: 0.0,
                gap_center_x: 0.0,
                gap: SLIT_GAP_MM,
                x_min: -500.0,
                x_max: 500.0,
                thickness: 0.0,
            });
        }
        "maze" => {
            f.description = "8 x 6 perfect maze of 50 mm cells (Fig. 1b-c)".into();
            f.mazes.push(MazeSpec { cell: PAPER_CELL_MM, origin: [0.0, 0.0], layout: PAPER_LAYOUT.into() });
        }
        "dead_end" => {
            f.description = "120 mm corridor, open at x = 0, closed at x = 800 mm (Fig. 4a)".into();
            f.corridors.push(CorridorSpec {
                width: PATH_WIDTH_MM,
                centerline: vec![[0.0, 0.0], [800.0, 0.0]],
                closed_end: true,
                closed_start: false,
            });
        }
        "closed_paths" => {
            f.description = "short (1000 mm) and long (1800 mm, L-shaped) closed paths (Fig. 4b)".into();
            f.corridors.push(CorridorSpec {
                width: PATH_WIDTH_MM,
                centerline: vec![[0.0, 0.0], [1000.0, 0.0]],
                closed_end: true,
                closed_start: false,
            });
            f.corridors.push(CorridorSpec {
                width: PATH_WIDTH_MM,
                centerline: vec![[0.0, 300.0], [900.0, 300.0], [900.0, 1200.0]],
                closed_end: true,
                closed_start: false,
            });
        }
        "room_50_discs" => {
            f.description = "600 x 600 mm room with 50 movable discs (Fig. 4c-d)".into();
            f.rectangles.push(RectangleSpec { min: [0.0, 0.0], max: [600.0, 600.0] });
            f.disc_fields.push(DiscFieldSpec {
                count: 50,
                radius: 12.5,
                region: RegionSpec { min: [0.0, 0.0], max: [600.0, 600.0] },
                seed: 2024,
                min_gap: 5.0,
                keep_out: vec![KeepOutSpec { center: [300.0, 300.0], radius: 80.0 }],
                drag: DEFAULT_DISC_DRAG,
                mass: DEFAULT_DISC_MASS,
            });
        }
        _ => return None,
    }
    Some(f)
}

fn build(name: &str) -> Result<World> {
    match spec(name) {
        Some(f) => f.build(),
        None => {
            Err(crate::error::ContactError::InvalidWorld { key: name.into(), reason: "no such world".into() })
        }
    }
}

/// `room.toml`.
pub fn room() -> Result<World> {
    build("room")
}

/// `slit.toml`.
pub fn slit() -> Result<World> {
    build("slit")
}

/// `maze.toml`.
pub fn maze() -> Result<World> {
    build("maze")
}

/// `dead_end.toml`.
pub fn dead_end() -> Result<World> {
    build("dead_end")
}

/// `closed_paths.toml`.
pub fn closed_paths() -> Result<World> {
    build("closed_paths")
}

/// `room_50_discs.toml`.
pub fn room_50_discs() -> Result<World> {
    build("room_50_discs")
}
