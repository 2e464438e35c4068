//! The world: fixed walls, movable discs and the contact parameters, with the loads of walls on
//! microbots, discs and the beam (broad phase included).
//!
//! Lengths are in [`World::unit`]: millimetres for the shipped world files, or the beam length
//! ℓ for the dimensionless stepper ([`World::in_beam_lengths`] converts). The contact
//! parameters are *not* rescaled by a change of unit: they belong to the unit system the
//! stepper simulates in (see [`ContactParams`]; [`ContactParams::scaled`] converts them if
//! needed).

use crate::broadphase::UniformGrid;
use crate::error::{ContactError, Result};
use crate::geometry::{
    capsule_segment, Aabb, Capsule, Contact, Disc, Polygon, Polyline, Segment, Slit, Vec2,
};
use crate::law::{ContactParams, PairKind};
use crate::loads::{
    self, disc_segment, node_segment, vertex_beam, Beam, BeamContact, BodyLoad, Motion, NodalLoads, PairLoad,
};
use serde::{Deserialize, Serialize};

/// The length unit of a world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    /// Millimetres (`unit = "mm"` in a world file).
    #[serde(rename = "mm")]
    Millimetre,
    /// The beam length ℓ (`unit = "beam_length"`): the stepper's dimensionless lengths.
    #[serde(rename = "beam_length")]
    BeamLength,
}

impl LengthUnit {
    /// The spelling used in world files.
    pub fn as_str(&self) -> &'static str {
        match self {
            LengthUnit::Millimetre => "mm",
            LengthUnit::BeamLength => "beam_length",
        }
    }
}

/// Default disc–floor drag, in units of the microbot drag γ (an assumption: light cylinders
/// slide about twice as easily as a microbot is slowed; calibrate against τ_c of Fig. 4d).
pub const DEFAULT_DISC_DRAG: f64 = 0.5;
/// Default disc mass, in units of the microbot mass M.
pub const DEFAULT_DISC_MASS: f64 = 0.5;

/// A movable disc: its shape and how the floor resists it.
///
/// `drag` is the disc–floor drag coefficient (force per speed) relative to the microbot's γ,
/// and `mass` its mass relative to the microbot's M. In the stepper's units (T_o) the microbot's
/// drag is 1 and its mass term is ζ⁻² (`BodyParams::inertia`), so a disc's drag enters as is
/// and its mass as `mass · ζ⁻²`: with overdamped microbots (ζ⁻² = 0) the discs are overdamped too.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiscBody {
    /// Shape and initial position.
    pub disc: Disc,
    /// Disc–floor drag coefficient.
    pub drag: f64,
    /// Mass.
    pub mass: f64,
}

/// Walls, movable discs and contact parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Short name.
    pub name: String,
    /// What the world is for (free text).
    pub description: String,
    /// Unit of every length below.
    pub unit: LengthUnit,
    /// Fixed walls (zero thickness, two-sided).
    pub walls: Vec<Segment>,
    /// Movable discs, at their initial positions.
    pub discs: Vec<DiscBody>,
    /// Contact laws and friction coefficients.
    pub params: ContactParams,
}

fn bad(key: impl Into<String>, reason: impl Into<String>) -> ContactError {
    ContactError::InvalidWorld { key: key.into(), reason: reason.into() }
}

impl World {
    /// An empty world in `unit` with the default parameters.
    pub fn new(unit: LengthUnit) -> Self {
        Self {
            name: String::new(),
            description: String::new(),
            unit,
            walls: Vec::new(),
            discs: Vec::new(),
            params: ContactParams::default(),
        }
    }

    /// Add walls.
    pub fn with_walls(mut self, walls: impl IntoIterator<Item = Segment>) -> Self {
        self.walls.extend(walls);
        self
    }

    /// Add an open polyline's segments.
    pub fn add_polyline(&mut self, polyline: &Polyline) {
        self.walls.extend(polyline.segments());
    }

    /// Add a closed polygon's segments.
    pub fn add_polygon(&mut self, polygon: &Polygon) {
        self.walls.extend(polygon.segments());
    }

    /// Add a slit's walls.
    pub fn add_slit(&mut self, slit: &Slit) -> Result<()> {
        self.walls.extend(slit.walls()?);
        Ok(())
    }

    /// Check every wall (finite, positive length), disc (finite centre, radius > 0, drag and
    /// mass ≥ 0) and parameter; errors name the entry (`walls[3]`, `discs[7].radius`).
    pub fn validate(&self) -> Result<()> {
        for (i, w) in self.walls.iter().enumerate() {
            if !w.is_finite() {
                return Err(bad(format!("walls[{i}]"), "ends must be finite"));
            }
            if w.length() <= 0.0 {
                return Err(bad(format!("walls[{i}]"), "ends coincide (zero length)"));
            }
        }
        for (i, d) in self.discs.iter().enumerate() {
            if !(d.disc.center.x.is_finite() && d.disc.center.y.is_finite()) {
                return Err(bad(format!("discs[{i}].center"), "must be finite"));
            }
            if !(d.disc.radius.is_finite() && d.disc.radius > 0.0) {
                return Err(bad(format!("discs[{i}].radius"), format!("must be > 0, got {}", d.disc.radius)));
            }
            if !(d.drag.is_finite() && d.drag >= 0.0) {
                return Err(bad(format!("discs[{i}].drag"), format!("must be >= 0, got {}", d.drag)));
            }
            if !(d.mass.is_finite() && d.mass >= 0.0) {
                return Err(bad(format!("discs[{i}].mass"), format!("must be >= 0, got {}", d.mass)));
            }
        }
        self.params.validate().map_err(|e| bad("contact parameters", e.to_string()))
    }

    /// The world with every length multiplied by `factor`, now in `unit` (parameters kept).
    pub fn scaled(&self, factor: f64, unit: LengthUnit) -> Result<Self> {
        crate::error::positive("scale factor", factor)?;
        Ok(Self {
            unit,
            walls: self.walls.iter().map(|w| Segment::new(w.a * factor, w.b * factor)).collect(),
            discs: self
                .discs
                .iter()
                .map(|d| DiscBody { disc: Disc::new(d.disc.center * factor, d.disc.radius * factor), ..*d })
                .collect(),
            ..self.clone()
        })
    }

    /// The world in units of the beam length ℓ, given ℓ in mm.
    pub fn in_beam_lengths(&self, beam_length_mm: f64) -> Result<Self> {
        match self.unit {
            LengthUnit::BeamLength => Ok(self.clone()),
            LengthUnit::Millimetre => {
                crate::error::positive("beam_length_mm", beam_length_mm)?;
                self.scaled(1.0 / beam_length_mm, LengthUnit::BeamLength)
            }
        }
    }

    /// The world in millimetres, given ℓ in mm.
    pub fn in_mm(&self, beam_length_mm: f64) -> Result<Self> {
        match self.unit {
            LengthUnit::Millimetre => Ok(self.clone()),
            LengthUnit::BeamLength => {
                crate::error::positive("beam_length_mm", beam_length_mm)?;
                self.scaled(beam_length_mm, LengthUnit::Millimetre)
            }
        }
    }

    /// Bounding box of walls and discs (`None` for an empty world).
    pub fn bounds(&self) -> Option<Aabb> {
        self.wall_boxes()
            .into_iter()
            .chain(self.discs.iter().map(|d| d.disc.aabb()))
            .reduce(|a, b| a.union(&b))
    }

    /// Bounding boxes of the walls, in order.
    pub fn wall_boxes(&self) -> Vec<Aabb> {
        self.walls.iter().map(Segment::aabb).collect()
    }

    /// The broad-phase grid of the walls. Take `cell` at least the largest interaction range
    /// (the microbot length, a disc diameter): queries then visit few cells.
    pub fn wall_grid(&self, cell: f64) -> Result<UniformGrid> {
        UniformGrid::new(cell, &self.wall_boxes())
    }

    /// Walls whose boxes overlap `query`.
    fn near<'a>(&'a self, grid: &'a UniformGrid, query: &Aabb) -> impl Iterator<Item = usize> + 'a {
        grid.candidates(query).filter(|&i| i < self.walls.len())
    }

    /// Distinct ends of the walls `indices` (shared polyline corners once).
    fn vertices(&self, indices: impl Iterator<Item = usize>) -> Vec<Vec2> {
        let mut v: Vec<Vec2> = indices.flat_map(|i| [self.walls[i].a, self.walls[i].b]).collect();
        v.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
        v.dedup();
        v
    }

    /// The load of the walls on a microbot: each end of its core against every nearby wall,
    /// and every distinct nearby wall end against its core (a corner shared by two walls once).
    /// Friction: `params.friction.microbot_wall`.
    pub fn capsule_wall_load(&self, grid: &UniformGrid, capsule: &Capsule, motion: &Motion) -> BodyLoad {
        let law = &self.params.normal;
        let fr = self.params.friction(PairKind::MicrobotWall);
        let query = capsule.aabb();
        let mut out = BodyLoad::zero();
        let near: Vec<usize> = self.near(grid, &query).collect();
        for &i in &near {
            out += loads::capsule_ends_segment(capsule, motion, &self.walls[i], law, &fr);
        }
        for v in self.vertices(near.into_iter()) {
            out += loads::vertex_capsule(v, capsule, motion, law, &fr);
        }
        out
    }

    /// Exact contacts ([`capsule_segment`]) of a microbot with the walls it overlaps, as
    /// `(wall index, contact)`: for observables such as "is the microbot at a wall".
    pub fn touching_walls(&self, grid: &UniformGrid, capsule: &Capsule) -> Vec<(usize, Contact)> {
        self.near(grid, &capsule.aabb())
            .map(|i| (i, capsule_segment(capsule, &self.walls[i])))
            .filter(|(_, c)| c.is_touching())
            .collect()
    }

    /// The load of the walls on a disc (friction `params.friction.disc_wall`).
    pub fn disc_wall_load(&self, grid: &UniformGrid, disc: &Disc, velocity: Vec2) -> BodyLoad {
        let fr = self.params.friction(PairKind::DiscWall);
        let mut out = BodyLoad::zero();
        for i in self.near(grid, &disc.aabb()) {
            out += disc_segment(disc, velocity, &self.walls[i], &self.params.normal, &fr);
        }
        out
    }

    /// The load of the walls on the beam's nodes: every node against every nearby wall, and
    /// every distinct nearby wall end against the element chain (friction
    /// `params.friction.beam_wall`).
    pub fn beam_wall_loads(&self, grid: &UniformGrid, beam: &Beam) -> NodalLoads {
        let law = &self.params.normal;
        let fr = self.params.friction(PairKind::BeamWall);
        let mut out = NodalLoads::zero(beam.nodes.len());
        let mut near = Vec::new();
        for (k, &r) in beam.nodes.iter().enumerate() {
            let q = Aabb::from_points(r, r).inflate(beam.radius);
            let v = beam.velocities.get(k).copied().unwrap_or_else(Vec2::zeros);
            for i in self.near(grid, &q) {
                out.add_node(k, &node_segment(r, beam.radius, v, &self.walls[i], law, &fr));
            }
        }
        for e in beam.nodes.windows(2) {
            let q = Aabb::from_points(e[0], e[1]).inflate(beam.radius);
            near.extend(self.near(grid, &q));
        }
        near.sort_unstable();
        near.dedup();
        for v in self.vertices(near.into_iter()) {
            for c in vertex_beam(v, beam, law, &fr) {
                out.add_element(&c);
            }
        }
        out
    }

    /// A microbot (A) against a disc (B) with this world's parameters.
    pub fn capsule_disc_load(
        &self,
        capsule: &Capsule,
        motion: &Motion,
        disc: &Disc,
        velocity: Vec2,
    ) -> PairLoad {
        loads::capsule_disc(
            capsule,
            motion,
            disc,
            velocity,
            &self.params.normal,
            &self.params.friction(PairKind::MicrobotDisc),
        )
    }

    /// Two microbots with this world's parameters.
    pub fn capsule_capsule_load(
        &self,
        a: &Capsule,
        motion_a: &Motion,
        b: &Capsule,
        motion_b: &Motion,
    ) -> PairLoad {
        loads::capsule_capsule(
            a,
            motion_a,
            b,
            motion_b,
            &self.params.normal,
            &self.params.friction(PairKind::MicrobotMicrobot),
        )
    }

    /// Two discs with this world's parameters.
    pub fn disc_disc_load(&self, a: &Disc, velocity_a: Vec2, b: &Disc, velocity_b: Vec2) -> PairLoad {
        loads::disc_disc(
            a,
            velocity_a,
            b,
            velocity_b,
            &self.params.normal,
            &self.params.friction(PairKind::DiscDisc),
        )
    }

    /// A disc against the beam with this world's parameters (see [`loads::disc_beam`]).
    pub fn disc_beam_contacts(&self, disc: &Disc, velocity: Vec2, beam: &Beam) -> Vec<BeamContact> {
        loads::disc_beam(disc, velocity, beam, &self.params.normal, &self.params.friction(PairKind::BeamDisc))
    }
}

/// The discs' broad-phase grid at their current positions (rebuild it every step).
pub fn disc_grid(discs: &[Disc], cell: f64) -> Result<UniformGrid> {
    UniformGrid::new(cell, &discs.iter().map(Disc::aabb).collect::<Vec<_>>())
}
