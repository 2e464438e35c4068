//! Contact between bucklebots and their world: walls, slits, rooms, mazes and movable discs;
//! the microbot as a capsule, the beam as its discretized centreline; a smooth penalty normal
//! law and regularized Coulomb friction, with forces **and** their exact Jacobians for an
//! implicit stepper; a uniform-grid broad phase; and world files that a user writes by hand
//! (Xi et al., PNAS 121(45), 2024; MODEL.md §8 leaves contact to the project).
//!
//! **Geometry.** Walls are zero-thickness two-sided segments, given as segments, open
//! polylines, closed polygons (rooms), slits (a wall with a gap δ), corridors with a closed end
//! and ASCII mazes. A microbot of length L and width W is the capsule of core half length
//! (L − W)/2 and radius W/2 ([`geometry::Capsule::from_microbot`]); a disc is a centre and a
//! radius; the beam is its node chain with a contact radius. Every shape is a core (point or
//! segment) swollen by a radius, so a contact has penetration
//! $\delta = r_1 + r_2 - d_{\text{core}}$ (> 0 when overlapping, −gap otherwise) and a unit
//! normal from the obstacle toward the body ([`geometry::Contact`]).
//!
//! **Laws.** With stiffness k, smoothing s, friction coefficient μ and regularization speed
//! v_ε ([`law`]):
//!
//! $$ f_n(\delta) = \begin{cases} 0 & \delta\le 0\\ k\delta^2/(2s) & 0<\delta<s\\ k(\delta - s/2) & \delta\ge s\end{cases}
//! \qquad f_t = -\mu f_n\\,\frac{v_t}{\sqrt{v_t^2+v_\varepsilon^2}}, \quad |f_t| < \mu f_n . $$
//!
//! The normal force derives from an energy, so its Jacobian is symmetric; k is picked from
//! the largest expected force and the allowed penetration
//! ([`law::NormalLaw::for_microbot`]: e.g. 1 % of W at 𝓕 = 1000). The microbot–wall μ is its
//! own parameter: the paper attributes wall following to it. Disc–floor drag belongs to the
//! disc ([`world::DiscBody`]).
//!
//! **Loads.** Every pair reduces to point–segment primitives ([`kernel`]): a microbot against
//! a wall is its two core ends against the wall plus the wall's ends against its core, so a
//! microbot flat on a wall is held at both ends and its torque is continuous in the angle. The
//! result is the generalized force on `(x, y, ψ)` (torque about the centre) with
//! `∂F/∂q` and `∂F/∂q̇` ([`loads::BodyLoad`], [`loads::PairLoad`]); beam contact is a set of
//! nodal loads with a sparse Jacobian ([`loads::NodalLoads`]) for the elastica problem.
//!
//! **Units.** None assumed: every length, force, speed and stiffness must be in one consistent
//! unit system (mm and mN, or ℓ, B/ℓ² and T_o). The defaults of [`law::ContactParams`] are
//! sized for the stepper's dimensionless units; world files declare `unit = "mm"` or
//! `"beam_length"` and [`World::in_beam_lengths`] converts.
//!
//! **Why not parry2d.** parry2d-f64 (recent releases) computes distances and contact manifolds between
//! convex shapes but (i) works on glam vectors, not the workspace's `nalgebra::Vector2<f64>`,
//! (ii) gives no derivatives, which the implicit stepper needs (the Jacobians here are the
//! larger part of the work), and (iii) all shapes here are points and segments with radii,
//! whose closest points are a few lines of closed form (Ericson's segment–segment) checked by
//! brute force in the tests. A uniform grid is a hundred lines and serves 50 discs and a maze.
//! So this crate depends on nalgebra, serde, thiserror and toml only.
//!
//! | module / type | contents |
//! |---|---|
//! | [`geometry`] | [`geometry::Segment`], [`geometry::Polyline`], [`geometry::Polygon`], [`geometry::Slit`], [`geometry::Disc`], [`geometry::Capsule`], [`geometry::Aabb`]; exact queries [`geometry::point_segment`], [`geometry::segment_segment`], [`geometry::capsule_segment`], [`geometry::capsule_disc`], [`geometry::capsule_capsule`], [`geometry::disc_disc`], [`geometry::disc_segment`], [`geometry::point_segment_contact`] → [`geometry::Contact`] |
//! | [`law`] | [`law::NormalLaw`], [`law::Friction`], [`law::FrictionTable`], [`law::ContactParams`], [`law::PairKind`] |
//! | [`kernel`] | the point–segment primitive with exact Jacobians, [`kernel::ContactLoad`] (7-slot layout) |
//! | [`loads`] | [`loads::capsule_segment`], [`loads::capsule_disc`], [`loads::capsule_capsule`], [`loads::disc_disc`], [`loads::disc_segment`], [`loads::node_segment`], [`loads::vertex_beam`], [`loads::disc_beam`] → [`loads::BodyLoad`], [`loads::PairLoad`], [`loads::NodalLoads`] |
//! | [`broadphase`] | [`broadphase::UniformGrid`]: `candidates(aabb)`, `pairs()` |
//! | [`world`] | [`World`] (walls, [`world::DiscBody`], params), wall loads on microbots, discs and the beam through the grid |
//! | [`file`](mod@file) | the world-file schema [`file::WorldFile`]; [`World::from_toml_str`], [`World::from_file`], [`World::to_toml_string`] |
//! | [`generate`], [`maze`], [`paper`] | rooms, slits, corridors, closed paths, seeded disc fields, ASCII mazes; the shipped worlds of the figures |
//! | [`ContactError`] | the crate's error |
//!
//! # Example
//!
//! ```
//! use bucklebot_contact::geometry::{Capsule, Vec2};
//! use bucklebot_contact::law::NormalLaw;
//! use bucklebot_contact::loads::Motion;
//! use bucklebot_contact::World;
//!
//! // A hand-written room, 300 mm × 200 mm, converted to beam lengths (ℓ = 150 mm).
//! let world = World::from_toml_str(r#"
//!     unit = "mm"
//!     [friction]
//!     microbot_wall = 0.6
//!     [[rectangle]]
//!     min = [0.0, 0.0]
//!     max = [300.0, 200.0]
//! "#)?;
//! let mut world = world.in_beam_lengths(150.0)?;
//! // Penetration at most 1 % of the microbot width (W = 15 mm = 0.1 ℓ) under a force of 2000 B/ℓ².
//! world.params.normal = NormalLaw::for_microbot(2000.0, 0.1, 0.01)?;
//! let grid = world.wall_grid(0.3)?;
//!
//! // A microbot (45 mm × 15 mm) lying along the bottom wall, pressed 0.5 mm into it and
//! // sliding along +x at speed 10 (ℓ/T_o).
//! let (length, width) = (0.3, 0.1);
//! let bot = Capsule::from_microbot(Vec2::new(1.0, 0.5 * width - 0.5 / 150.0), 0.0, length, width)?;
//! let load = world.capsule_wall_load(&grid, &bot, &Motion::translating(Vec2::new(10.0, 0.0)));
//!
//! assert_eq!(load.contacts, 2); // held at both ends
//! assert!(load.force[1] > 0.0); // pushed out of the wall (+y)
//! // Friction opposes the sliding and is at most μ times the normal force.
//! assert!(load.force[0] < 0.0 && -load.force[0] <= 0.6 * load.force[1]);
//! // Flat on the wall, the normal forces balance; the only torque is that of friction acting
//! // at the contact points, midway between the surfaces: (W − δ)/2 below the centre.
//! let arm = 0.5 * (width - load.max_depth);
//! assert!((load.force[2] - arm * load.force[0]).abs() < 1e-9 * load.force[1]);
//! // The Jacobian an implicit step needs: pushing deeper raises the normal force.
//! assert!(load.d_position[(1, 1)] < 0.0);
//! # Ok::<(), bucklebot_contact::ContactError>(())
//! ```

pub mod broadphase;
pub mod error;
pub mod file;
pub mod generate;
pub mod geometry;
pub mod kernel;
pub mod law;
pub mod loads;
pub mod maze;
pub mod paper;
pub mod rng;
pub mod world;

pub use error::ContactError;
pub use world::World;
