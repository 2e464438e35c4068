//! World files: TOML that a user writes by hand.
//!
//! Every key is checked: an unknown or misspelt key is an error naming it and its line
//! (`deny_unknown_fields` throughout), as are a wrong type, a missing required key, and a value
//! out of its domain (`disc[3].radius: must be > 0`). Points are `[x, y]` arrays. All lengths
//! are in the file's declared `unit`, `"mm"` or `"beam_length"` (ℓ); `drag` and `mass` are
//! relative to the microbot's (γ, M), and friction coefficients are plain numbers.
//!
//! ```toml
//! unit = "mm"                      # required: "mm" or "beam_length"
//! name = "example"                 # optional
//! description = "what it is for"   # optional
//!
//! [friction]                       # optional; any subset, the rest default
//! microbot_wall = 0.5              # μ of microbot–wall contact (wall following)
//! disc_disc = 0.1                  # also microbot_disc, microbot_microbot, disc_wall, beam_wall, beam_disc
//!
//! [[segment]]                      # one wall
//! a = [0.0, 0.0]
//! b = [100.0, 0.0]
//!
//! [[polyline]]                     # open chain of walls
//! points = [[0.0, 50.0], [50.0, 50.0], [50.0, 100.0]]
//!
//! [[polygon]]                      # closed chain (last vertex joins the first)
//! vertices = [[200.0, 0.0], [260.0, 0.0], [230.0, 40.0]]
//!
//! [[rectangle]]                    # closed axis-aligned room
//! min = [-300.0, -300.0]
//! max = [300.0, 300.0]
//!
//! [[slit]]                         # wall on y = y_wall from x_min to x_max, gap δ at gap_center_x
//! y_wall = 150.0
//! gap_center_x = 0.0               # optional, default 0
//! gap = 60.0
//! x_min = -300.0
//! x_max = 300.0
//! thickness = 0.0                  # optional, default 0 (segments); > 0: rectangles
//!
//! [[corridor]]                     # walls at ±width/2 around a centreline
//! width = 60.0
//! centerline = [[-250.0, -200.0], [0.0, -200.0]]
//! closed_end = true                # optional, default true (wall across the last point)
//! closed_start = false             # optional, default false
//!
//! [[maze]]                         # ASCII maze (see the maze module), lower-left corner at origin
//! cell = 50.0
//! origin = [-250.0, 200.0]         # optional, default [0, 0]
//! layout = """
//! +--+--+
//! |     |
//! +  +--+
//! """
//!
//! [[disc]]                         # one movable disc
//! center = [100.0, 100.0]
//! radius = 12.5
//! drag = 0.5                       # optional, × microbot drag γ (default 0.5)
//! mass = 0.5                       # optional, × microbot mass M (default 0.5)
//!
//! [[disc_field]]                   # seeded random non-overlapping discs, clear of all walls
//! count = 10
//! radius = 12.5
//! region = { min = [-280.0, -150.0], max = [280.0, 130.0] }   # whole discs inside
//! seed = 7
//! min_gap = 5.0                    # optional, default 0: clearance to walls and discs
//! keep_out = [{ center = [0.0, 0.0], radius = 60.0 }]          # optional
//! drag = 0.5                       # optional
//! mass = 0.5                       # optional
//! ```
//!
//! Walls are gathered in the order segment, polyline, polygon, rectangle, slit, corridor, maze;
//! discs are the explicit `[[disc]]`s, then each `[[disc_field]]` in turn (placed clear of the
//! walls and of all discs before it, so a field is reproducible from its seed alone).

use crate::error::{ContactError, Result};
use crate::generate::{corridor, place_discs, DiscField};
use crate::geometry::{Aabb, Disc, Polygon, Segment, Slit, Vec2};
use crate::law::{ContactParams, FrictionTable};
use crate::maze::Maze;
use crate::world::{DiscBody, LengthUnit, World, DEFAULT_DISC_DRAG, DEFAULT_DISC_MASS};
use serde::{Deserialize, Serialize};

/// A point `[x, y]`.
pub type Point = [f64; 2];

fn v(p: Point) -> Vec2 {
    Vec2::new(p[0], p[1])
}

fn p(v: Vec2) -> Point {
    [v.x, v.y]
}

fn default_drag() -> f64 {
    DEFAULT_DISC_DRAG
}
fn default_mass() -> f64 {
    DEFAULT_DISC_MASS
}
fn default_true() -> bool {
    true
}
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The schema of a world file (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldFile {
    /// Length unit of the file.
    pub unit: LengthUnit,
    /// Short name.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Friction coefficients (defaults for the ones not given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionTable>,
    /// `[[segment]]`.
    #[serde(default, rename = "segment", skip_serializing_if = "Vec::is_empty")]
    pub segments: Vec<SegmentSpec>,
    /// `[[polyline]]`.
    #[serde(default, rename = "polyline", skip_serializing_if = "Vec::is_empty")]
    pub polylines: Vec<PolylineSpec>,
    /// `[[polygon]]`.
    #[serde(default, rename = "polygon", skip_serializing_if = "Vec::is_empty")]
    pub polygons: Vec<PolygonSpec>,
    /// `[[rectangle]]`.
    #[serde(default, rename = "rectangle", skip_serializing_if = "Vec::is_empty")]
    pub rectangles: Vec<RectangleSpec>,
    /// `[[slit]]`.
    #[serde(default, rename = "slit", skip_serializing_if = "Vec::is_empty")]
    pub slits: Vec<SlitSpec>,
    /// `[[corridor]]`.
    #[serde(default, rename = "corridor", skip_serializing_if = "Vec::is_empty")]
    pub corridors: Vec<CorridorSpec>,
    /// `[[maze]]`.
    #[serde(default, rename = "maze", skip_serializing_if = "Vec::is_empty")]
    pub mazes: Vec<MazeSpec>,
    /// `[[disc]]`.
    #[serde(default, rename = "disc", skip_serializing_if = "Vec::is_empty")]
    pub discs: Vec<DiscSpec>,
    /// `[[disc_field]]`.
    #[serde(default, rename = "disc_field", skip_serializing_if = "Vec::is_empty")]
    pub disc_fields: Vec<DiscFieldSpec>,
}

/// `[[segment]]`: one wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// First end.
    pub a: Point,
    /// Second end.
    pub b: Point,
}

/// `[[polyline]]`: an open chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolylineSpec {
    /// Vertices (≥ 2).
    pub points: Vec<Point>,
}

/// `[[polygon]]`: a closed chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Vertices (≥ 3), the first not repeated.
    pub vertices: Vec<Point>,
}

/// `[[rectangle]]`: a closed axis-aligned room.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleSpec {
    /// Lower-left corner.
    pub min: Point,
    /// Upper-right corner.
    pub max: Point,
}

/// `[[slit]]`: see [`Slit`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlitSpec {
    /// Line of the wall.
    pub y_wall: f64,
    /// Centre of the gap (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub gap_center_x: f64,
    /// Clear opening δ.
    pub gap: f64,
    /// Left end of the wall.
    pub x_min: f64,
    /// Right end of the wall.
    pub x_max: f64,
    /// Thickness (default 0: segments).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub thickness: f64,
}

/// `[[corridor]]`: see [`crate::generate::corridor`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorridorSpec {
    /// Clear width.
    pub width: f64,
    /// Centreline (≥ 2 points).
    pub centerline: Vec<Point>,
    /// Wall across the last point (default true).
    #[serde(default = "default_true")]
    pub closed_end: bool,
    /// Wall across the first point (default false).
    #[serde(default)]
    pub closed_start: bool,
}

/// `[[maze]]`: see [`crate::maze`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MazeSpec {
    /// Cell size.
    pub cell: f64,
    /// Lower-left corner (default `[0, 0]`).
    #[serde(default)]
    pub origin: Point,
    /// The ASCII layout.
    pub layout: String,
}

/// `[[disc]]`: one movable disc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscSpec {
    /// Centre.
    pub center: Point,
    /// Radius.
    pub radius: f64,
    /// Drag, × microbot γ (default [`DEFAULT_DISC_DRAG`]).
    #[serde(default = "default_drag")]
    pub drag: f64,
    /// Mass, × microbot M (default [`DEFAULT_DISC_MASS`]).
    #[serde(default = "default_mass")]
    pub mass: f64,
}

/// A box `{ min = [..], max = [..] }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Lower-left corner.
    pub min: Point,
    /// Upper-right corner.
    pub max: Point,
}

/// A keep-out disc `{ center = [..], radius = .. }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSpec {
    /// Centre.
    pub center: Point,
    /// Radius.
    pub radius: f64,
}

/// `[[disc_field]]`: see [`DiscField`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscFieldSpec {
    /// Number of discs.
    pub count: usize,
    /// Radius of each.
    pub radius: f64,
    /// Region the whole discs lie in.
    pub region: RegionSpec,
    /// SplitMix64 seed.
    pub seed: u64,
    /// Clearance to walls and other discs (default 0).
    #[serde(default)]
    pub min_gap: f64,
    /// Areas kept free.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub keep_out: Vec<KeepOutSpec>,
    /// Drag, × microbot γ.
    #[serde(default = "default_drag")]
    pub drag: f64,
    /// Mass, × microbot M.
    #[serde(default = "default_mass")]
    pub mass: f64,
}

/// The parser's error on one line: `line L, column C: reason` (its display spreads the source
/// line and a caret over several lines, and a one-line report would keep only the position).
fn one_line(text: &str, e: &toml::de::Error) -> String {
    let reason = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(" ");
    match e.span() {
        Some(span) => {
            let before = text.get(..span.start.min(text.len())).unwrap_or("");
            let line = before.matches('\n').count() + 1;
            let column =
                before.rfind('\n').map_or(before.chars().count(), |i| before[i + 1..].chars().count()) + 1;
            format!("line {line}, column {column}: {reason}")
        }
        None => reason,
    }
}

fn bad(key: String, reason: impl core::fmt::Display) -> ContactError {
    ContactError::InvalidWorld { key, reason: reason.to_string() }
}

fn check_point(key: &str, q: Point) -> Result<Vec2> {
    if q.iter().all(|x| x.is_finite()) {
        Ok(v(q))
    } else {
        Err(bad(key.to_string(), format!("must be finite, got {q:?}")))
    }
}

fn check_chain(key: &str, points: &[Point], min: usize) -> Result<Vec<Vec2>> {
    if points.len() < min {
        return Err(bad(key.to_string(), format!("needs at least {min} points, got {}", points.len())));
    }
    let pts = points
        .iter()
        .enumerate()
        .map(|(j, &q)| check_point(&format!("{key}[{j}]"), q))
        .collect::<Result<Vec<_>>>()?;
    for j in 1..pts.len() {
        if pts[j] == pts[j - 1] {
            return Err(bad(format!("{key}[{j}]"), "repeats the previous point (zero-length wall)"));
        }
    }
    Ok(pts)
}

fn check_positive(key: String, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(bad(key, format!("must be > 0, got {x}")))
    }
}

fn check_non_negative(key: String, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(bad(key, format!("must be >= 0, got {x}")))
    }
}

impl WorldFile {
    /// Parse the TOML text (schema only; [`WorldFile::build`] checks the values).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| ContactError::Parse { path: None, message: one_line(text, &e) })
    }

    /// Build the world: generate walls and discs, check every value.
    pub fn build(&self) -> Result<World> {
        let mut world = World::new(self.unit);
        world.name = self.name.clone();
        world.description = self.description.clone();
        if let Some(f) = &self.friction {
            f.validate().map_err(|e| bad("friction".into(), e))?;
            world.params = ContactParams { friction: *f, ..ContactParams::default() };
        }
        for (i, s) in self.segments.iter().enumerate() {
            let a = check_point(&format!("segment[{i}].a"), s.a)?;
            let b = check_point(&format!("segment[{i}].b"), s.b)?;
            if a == b {
                return Err(bad(format!("segment[{i}]"), "ends coincide (zero-length wall)"));
            }
            world.walls.push(Segment::new(a, b));
        }
        for (i, pl) in self.polylines.iter().enumerate() {
            let pts = check_chain(&format!("polyline[{i}].points"), &pl.points, 2)?;
            world.walls.extend(pts.windows(2).map(|w| Segment::new(w[0], w[1])));
        }
        for (i, pg) in self.polygons.iter().enumerate() {
            let key = format!("polygon[{i}].vertices");
            let pts = check_chain(&key, &pg.vertices, 3)?;
            if pts.first() == pts.last() {
                return Err(bad(key, "repeats the first vertex at the end (polygons close themselves)"));
            }
            world.walls.extend(Polygon { vertices: pts }.segments());
        }
        for (i, r) in self.rectangles.iter().enumerate() {
            let min = check_point(&format!("rectangle[{i}].min"), r.min)?;
            let max = check_point(&format!("rectangle[{i}].max"), r.max)?;
            let rect = Polygon::rectangle(min, max).map_err(|e| bad(format!("rectangle[{i}]"), e))?;
            world.walls.extend(rect.segments());
        }
        for (i, s) in self.slits.iter().enumerate() {
            let slit = Slit {
                y_wall: s.y_wall,
                gap_center_x: s.gap_center_x,
                gap: s.gap,
                x_min: s.x_min,
                x_max: s.x_max,
                thickness: s.thickness,
            };
            world.walls.extend(slit.walls().map_err(|e| bad(format!("slit[{i}]"), e))?);
        }
        for (i, c) in self.corridors.iter().enumerate() {
            let pts = check_chain(&format!("corridor[{i}].centerline"), &c.centerline, 2)?;
            let walls = corridor(c.width, &pts, c.closed_start, c.closed_end)
                .map_err(|e| bad(format!("corridor[{i}]"), e))?;
            world.walls.extend(walls);
        }
        for (i, m) in self.mazes.iter().enumerate() {
            let cell = check_positive(format!("maze[{i}].cell"), m.cell)?;
            let origin = check_point(&format!("maze[{i}].origin"), m.origin)?;
            let maze = Maze::parse(&m.layout).map_err(|e| bad(format!("maze[{i}].layout"), e))?;
            world.walls.extend(maze.walls(cell, origin)?);
        }
        for (i, d) in self.discs.iter().enumerate() {
            let center = check_point(&format!("disc[{i}].center"), d.center)?;
            let radius = check_positive(format!("disc[{i}].radius"), d.radius)?;
            let drag = check_non_negative(format!("disc[{i}].drag"), d.drag)?;
            let mass = check_non_negative(format!("disc[{i}].mass"), d.mass)?;
            world.discs.push(DiscBody { disc: Disc::new(center, radius), drag, mass });
        }
        for (i, f) in self.disc_fields.iter().enumerate() {
            let key = |k: &str| format!("disc_field[{i}].{k}");
            let field = DiscField {
                count: f.count,
                radius: check_positive(key("radius"), f.radius)?,
                drag: check_non_negative(key("drag"), f.drag)?,
                mass: check_non_negative(key("mass"), f.mass)?,
                region: Aabb::new(
                    check_point(&key("region.min"), f.region.min)?,
                    check_point(&key("region.max"), f.region.max)?,
                ),
                min_gap: check_non_negative(key("min_gap"), f.min_gap)?,
                seed: f.seed,
                keep_out: f
                    .keep_out
                    .iter()
                    .enumerate()
                    .map(|(j, k)| {
                        Ok(Disc::new(
                            check_point(&key(&format!("keep_out[{j}].center")), k.center)?,
                            check_non_negative(key(&format!("keep_out[{j}].radius")), k.radius)?,
                        ))
                    })
                    .collect::<Result<Vec<_>>>()?,
            };
            let placed = place_discs(&field, &world.walls, &world.discs)
                .map_err(|e| bad(format!("disc_field[{i}]"), e))?;
            world.discs.extend(placed);
        }
        world.validate()?;
        Ok(world)
    }

    /// The file that lists `world`'s walls and discs explicitly (generators expanded).
    pub fn explicit(world: &World) -> Self {
        Self {
            unit: world.unit,
            name: world.name.clone(),
            description: world.description.clone(),
            friction: Some(world.params.friction),
            segments: world.walls.iter().map(|w| SegmentSpec { a: p(w.a), b: p(w.b) }).collect(),
            polylines: vec![],
            polygons: vec![],
            rectangles: vec![],
            slits: vec![],
            corridors: vec![],
            mazes: vec![],
            discs: world
                .discs
                .iter()
                .map(|d| DiscSpec {
                    center: p(d.disc.center),
                    radius: d.disc.radius,
                    drag: d.drag,
                    mass: d.mass,
                })
                .collect(),
            disc_fields: vec![],
        }
    }

    /// The TOML text.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| bad("world".into(), e))
    }
}

impl World {
    /// Parse and build a world from TOML text (see [`crate::file`] for the schema).
    pub fn from_toml_str(text: &str) -> Result<World> {
        WorldFile::from_toml_str(text)?.build()
    }

    /// Read, parse and build a world file.
    pub fn from_file(path: impl AsRef<std::path::Path>) -> Result<World> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ContactError::Io { path: name.clone(), message: e.to_string() })?;
        let file = toml::from_str::<WorldFile>(&text)
            .map_err(|e| ContactError::Parse { path: Some(name.clone()), message: one_line(&text, &e) })?;
        file.build().map_err(|e| match e {
            ContactError::InvalidWorld { key, reason } => {
                ContactError::InvalidWorld { key: format!("{name}: {key}"), reason }
            }
            other => other,
        })
    }

    /// This world as TOML with every wall and disc listed ([`WorldFile::explicit`]); parsing it
    /// back gives the same walls, discs and friction coefficients.
    pub fn to_toml_string(&self) -> Result<String> {
        WorldFile::explicit(self).to_toml_string()
    }
}
