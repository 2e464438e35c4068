//! Scenario files as a library: load a scenario (TOML, documented key by key in
//! docs/SCENARIOS.md), validate it with errors that name the file, the line, the table and the
//! key, and run it into an output folder: the trajectory CSV, the frames and discs CSVs and
//! `summary.json`, the files `bucklebot simulate` writes (the CLI only parses its arguments and
//! calls [`Scenario::run`]).
//!
//! ```
//! use bucklebot_scenario::{RunControl, Scenario, Status};
//!
//! // A bucklebot at 𝓕 = Fℓ²/B = 40, λ = L/ℓ = 0.3, released from a nearly straight beam.
//! let text = r#"
//! [system]
//! kind = "bucklebot"
//! [dimensionless]
//! force = 40
//! lambda = 0.3
//! [run]
//! duration = 0.05
//! "#;
//! let scenario = Scenario::from_toml_str(text)?;
//! assert_eq!(scenario.plan().bodies, 2);
//! let dir = std::env::temp_dir().join(format!("bucklebot-doc-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&dir);
//! let summary = scenario.run(&dir, &RunControl::default())?;
//! assert_eq!(summary.status, Status::Finished);
//! assert!(dir.join("trajectory.csv").exists() && dir.join("summary.json").exists());
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), bucklebot_scenario::ScenarioError>(())
//! ```
//!
//! [`view::view_folder`] turns an output folder into one self-contained HTML page that plays its
//! runs (`bucklebot view`); given a figure's folder of `cargo xtask reproduce`, it writes the
//! figure's page instead ([`figure_page`]: its plots, comparison with the paper and data files).
//!
//! Units. A `[physical]` scenario is written in seconds and millimetres, a `[dimensionless]` one
//! in ℓ and T_o = γℓ³/B; the [`Plan`] is always dimensionless and [`Units`] carries the scales back
//! to the user's units for the output.

pub mod error;
pub mod figure_page;
pub mod file;
pub mod movie;
pub mod output;
mod run;
pub mod view;
pub mod vtk;

pub use error::ScenarioError;
pub use file::{Initial, Kind, Overrides, Plan, Units};
pub use run::{chain_poses, Existing, RunControl, RunReport, Scene, Shard, Status, Summary, CHUNK_STEPS};

use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_sim::Environment;
use error::Result;
use nalgebra::Vector2;
use std::path::{Path, PathBuf};

/// A validated scenario with its world loaded, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    name: String,
    plan: Plan,
    world: Option<Placed>,
}

/// The plan's world, loaded and in beam lengths, with the start of the structure (ℓ).
#[derive(Debug, Clone)]
pub(crate) struct Placed {
    pub(crate) env: Environment,
    pub(crate) center: Vector2<f64>,
    pub(crate) rotation: f64,
}

impl Scenario {
    /// Parses and validates a scenario given as text; a `[world] file` is read relative to the
    /// current directory. Errors name the scenario as `<string>`.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        Self::from_toml_str_with("<string>", text, Path::new("."), Overrides::default())
    }

    /// Parses and validates `text`, the contents of the scenario called `name` (used in every
    /// error message); a `[world] file` is read relative to `folder`; `overrides` replace the
    /// file's duration and seed.
    pub fn from_toml_str_with(name: &str, text: &str, folder: &Path, overrides: Overrides) -> Result<Self> {
        let plan = file::parse(name, text, overrides)?;
        let world = load_world(&plan, folder, name)?;
        let scenario = Self { name: name.to_string(), plan, world };
        scenario.check_output_size()?;
        Ok(scenario)
    }

    /// Reads, parses and validates the scenario file at `path` (its world file relative to the
    /// scenario's folder).
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_path_with(path, Overrides::default())
    }

    /// [`Scenario::from_path`] with the duration or seed replaced.
    pub fn from_path_with(path: impl AsRef<Path>, overrides: Overrides) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|source| ScenarioError::Read { path: path.to_path_buf(), source })?;
        let folder = path.parent().unwrap_or_else(|| Path::new("."));
        Self::from_toml_str_with(&path.display().to_string(), &text, folder, overrides)
    }

    /// The scenario's name (its path, or `<string>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The validated, dimensionless plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The world the scenario runs in (in beam lengths), if any.
    pub fn environment(&self) -> Option<&Environment> {
        self.world.as_ref().map(|w| &w.env)
    }

    /// The output the run will write, estimated (bytes, all runs): rows, frames and discs at
    /// about 16 bytes per number and separator.
    pub fn estimated_output_bytes(&self) -> f64 {
        let p = &self.plan;
        let per_number = 16.0;
        let columns = 2.0 + 3.0 * p.bodies as f64 + 2.0 + p.beams() as f64;
        let rows = p.duration / p.sample_interval + 2.0;
        let frames = p.frame_times.len() as f64;
        let discs = self.world.as_ref().map_or(0, |w| w.env.world().discs.len()) as f64;
        let frame_rows = frames * (p.beams() * p.frame_points) as f64 * 7.0;
        let disc_rows = frames * discs * 5.0;
        p.runs as f64 * per_number * (rows * columns + frame_rows + disc_rows)
    }

    fn check_output_size(&self) -> Result<()> {
        let bytes = self.estimated_output_bytes();
        let budget = self.plan.max_output_gb * 1e9;
        if bytes > budget {
            return Err(ScenarioError::Invalid(format!(
                "{}: the run would write about {:.3} GB ({} runs of trajectory rows, frames and discs), more than [output] max_output_gb = {}; raise it, or write fewer rows, frames or frame_points",
                self.name,
                bytes / 1e9,
                self.plan.runs,
                self.plan.max_output_gb
            )));
        }
        Ok(())
    }
}

/// Loads `[world] file` (relative to `folder`) and converts it to beam lengths: a world in mm
/// needs a physical scenario (its beam length).
fn load_world(plan: &Plan, folder: &Path, name: &str) -> Result<Option<Placed>> {
    let Some(w) = &plan.world else { return Ok(None) };
    let path: PathBuf = folder.join(&w.file);
    let world_error = |source| ScenarioError::World {
        scenario: name.to_string(),
        path: path.clone(),
        source: Box::new(source),
    };
    let world = World::from_file(&path).map_err(world_error)?;
    let scale = match (world.unit, &plan.units) {
        (LengthUnit::BeamLength, _) => 1.0,
        (LengthUnit::Millimetre, Units::Physical { .. }) => plan.units.length_scale(),
        (LengthUnit::Millimetre, Units::Dimensionless) => {
            return Err(ScenarioError::Invalid(format!(
                "{name}: [world] {} is in mm; a [dimensionless] scenario needs a world with unit = \"beam_length\" (or use [physical])",
                path.display()
            )))
        }
    };
    let world = world.in_beam_lengths(scale).map_err(world_error)?;
    let env = Environment::for_lambda(world, plan.body.lambda).map_err(|source| ScenarioError::Setup {
        context: format!("{name}: [world]"),
        source: Box::new(source),
        hint: String::new(),
    })?;
    Ok(Some(Placed { env, center: Vector2::new(w.center[0], w.center[1]) / scale, rotation: w.rotation }))
}
