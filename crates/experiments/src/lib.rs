//! The paper's experiments as library functions, below the figures that `cargo xtask reproduce`
//! draws from them: a crate user can run the same experiments (mazes and paths, free-space noisy
//! ensembles, rooms of movable discs) with configs of their own, and `xtask` only chooses the
//! configs, writes the files and draws the plots.
//!
//! | module | what |
//! |---|---|
//! | [`paper`] | the paper's hardware (the Hexbug Nano microbot, the polyester shims) and our rule that turns a target 𝓕 into a physical beam ([`paper::beam_for_force`]) |
//! | [`arena`] | one noisy microbot or bucklebot sent into a world of walls and stepped until its outcome is decided ([`arena::run`]); the probing protocol of Fig. 4's paths ([`arena::Trip`]) |
//! | [`ensembles`] | free-space ensembles of noisy runs, a single microbot or a bucklebot from its steady arch ([`ensembles::simulate`]), and their observables beyond the MSD (Fig. 2d) |
//! | [`rooms`] | a bucklebot or two microbots among the movable discs of a walled room, the discs' clusters sampled ([`rooms::simulate`], Fig. 4c–d) |
//! | [`stats`] | mean and sample standard deviation, median, a bootstrap interval of a power-law exponent |
//! | [`walls`] | the settings of Fig. 3a–b's wall launches (seed, forces, approach angles) |
//! | [`error`] | [`ExperimentError`]: the layer below's error with its source, or a bad setting |
//!
//! A bucklebot on the paper's thinnest shim at 𝓕 ≈ 160, sent into a straight corridor open at
//! both ends, runs until its centre has travelled 100 mm:
//!
//! ```
//! use bucklebot_contact::geometry::{Segment, Vec2};
//! use bucklebot_contact::world::{LengthUnit, World};
//! use bucklebot_experiments::arena::{self, Kind, Outcome, Robot, RunSpec};
//!
//! # fn main() -> Result<(), bucklebot_experiments::ExperimentError> {
//! let beam = arena::beam_on_thin_shim(160.0)?;
//! let corridor = |y: f64| Segment::new(Vec2::new(-500.0, y), Vec2::new(500.0, y));
//! let world = World::new(LengthUnit::Millimetre).with_walls(vec![corridor(-150.0), corridor(150.0)]);
//! let spec = RunSpec {
//!     world_mm: &world,
//!     robot: Robot { kind: Kind::Bucklebot, beam },
//!     start_mm: Vec2::zeros(),
//!     heading: 0.0,
//!     seed: 1,
//!     run: 0,
//!     dt_travel: 0.005,
//!     cap_s: 5.0,
//!     sample_every: 10,
//!     frame_every_s: None,
//! };
//! let result = arena::run(&spec, &mut |probe| probe.travelled_mm > 100.0)?;
//! assert_eq!(result.outcome, Outcome::Done);
//! assert!(result.travelled_mm > 100.0 && result.time_s < 5.0);
//! # Ok(())
//! # }
//! ```

pub mod arena;
pub mod ensembles;
pub mod error;
pub mod paper;
pub mod rooms;
pub mod stats;
pub mod walls;

pub use error::{ExperimentError, Result};
