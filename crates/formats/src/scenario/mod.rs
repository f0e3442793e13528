//! Scenarios: the built-in cases and the TOML file format a user writes.
//!
//! The built-in scenarios are the example files under `scenarios/`,
//! embedded in the binary, so the examples a user copies are exactly what
//! the built-ins run.

mod control;
mod environment;
mod environment_air;
mod environment_format;
mod error;
mod file;
mod format;
pub mod keys;
pub use keys::capped;
pub mod limits;
mod load_share;
mod reference;
mod relaxed;
pub mod text;
mod values;
mod vehicle;
mod world;
mod world_checks;

use std::io::Read;
use std::path::Path;

pub use error::{LimitError, Num, Origin, ScenarioError};

use crate::recording::Recording;
use crate::sim::Integrator;
use crate::sim::run::RunSpec;
use crate::sim::{WorldSimulation, WorldSpec};

/// A checked scenario, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Short name, used for output folders and titles.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// What to simulate: its vehicles, loads and cables.
    pub world: WorldSpec,
    /// A recorded motion to draw in place of simulating the first (only)
    /// vehicle (`crate::replay`); `None` for every scenario read
    /// from a file.
    pub recording: Option<std::sync::Arc<Recording>>,
}

/// The built-in scenarios: name and the text of `scenarios/<name>.toml`.
pub const BUILT_IN: [(&str, &str); 23] = [
    ("tumble", include_str!("../../../../scenarios/tumble.toml")),
    ("ascend", include_str!("../../../../scenarios/ascend.toml")),
    ("spin", include_str!("../../../../scenarios/spin.toml")),
    ("hover", include_str!("../../../../scenarios/hover.toml")),
    ("yaw", include_str!("../../../../scenarios/yaw.toml")),
    ("flip", include_str!("../../../../scenarios/flip.toml")),
    ("hold", include_str!("../../../../scenarios/hold.toml")),
    ("circle", include_str!("../../../../scenarios/circle.toml")),
    (
        "figure-eight",
        include_str!("../../../../scenarios/figure-eight.toml"),
    ),
    (
        "waypoints",
        include_str!("../../../../scenarios/waypoints.toml"),
    ),
    (
        "recover",
        include_str!("../../../../scenarios/recover.toml"),
    ),
    (
        "slung-hover",
        include_str!("../../../../scenarios/slung-hover.toml"),
    ),
    (
        "slung-jerk",
        include_str!("../../../../scenarios/slung-jerk.toml"),
    ),
    (
        "slung-elastic",
        include_str!("../../../../scenarios/slung-elastic.toml"),
    ),
    ("pair", include_str!("../../../../scenarios/pair.toml")),
    (
        "formation",
        include_str!("../../../../scenarios/formation.toml"),
    ),
    ("land", include_str!("../../../../scenarios/land.toml")),
    (
        "ground-effect",
        include_str!("../../../../scenarios/ground-effect.toml"),
    ),
    ("gust", include_str!("../../../../scenarios/gust.toml")),
    (
        "rotor-out",
        include_str!("../../../../scenarios/rotor-out.toml"),
    ),
    (
        "relaxed-hover",
        include_str!("../../../../scenarios/relaxed-hover.toml"),
    ),
    (
        "crazyflie-step",
        include_str!("../../../../scenarios/crazyflie-step.toml"),
    ),
    (
        "crazyflie-circle",
        include_str!("../../../../scenarios/crazyflie-circle.toml"),
    ),
];

/// Command-line values that replace the scenario's own, checked against
/// the same bounds as the file's fields.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// `--duration`, s.
    pub duration: Option<f64>,
    /// `--dt`, s.
    pub dt: Option<f64>,
    /// `--fps`, samples per second.
    pub fps: Option<i64>,
    /// `--integrator`.
    pub integrator: Option<Integrator>,
    /// `--allow-long-run`: accept a run of more than
    /// [`limits::MAX_STEPS`] integration steps.
    pub allow_long_run: bool,
}

impl Scenario {
    /// The run of this scenario: the world stepped, or the recording
    /// replayed where there is one. Every output is drawn from it.
    pub fn simulation(&self) -> WorldSimulation {
        match &self.recording {
            Some(recording) => WorldSimulation::replay(&self.world, recording.clone()),
            None => WorldSimulation::new(&self.world),
        }
    }

    /// The first vehicle's run: the whole run of a single-drone scenario.
    pub fn spec(&self) -> RunSpec {
        self.world.run(0)
    }

    /// Names of the built-in scenarios.
    pub fn built_in_names() -> Vec<&'static str> {
        BUILT_IN.iter().map(|(n, _)| *n).collect()
    }

    /// The built-in scenarios as `(name, description)` pairs, in the order
    /// `quadframe --list-scenarios` prints them.
    pub fn built_in_descriptions() -> Vec<(&'static str, String)> {
        BUILT_IN
            .iter()
            .map(|(name, _)| {
                let scenario = Scenario::built_in(name).and_then(Result::ok);
                (*name, scenario.map(|s| s.description).unwrap_or_default())
            })
            .collect()
    }

    /// A built-in scenario by name.
    pub fn built_in(name: &str) -> Option<Result<Scenario, ScenarioError>> {
        BUILT_IN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| Scenario::parse(&built_in_path(n), text, n))
    }

    /// Parse scenario text; `path` names it in errors, `fallback_name` is
    /// its name when the text gives none (made a safe folder name by
    /// [`text::name_from_stem`]).
    pub fn parse(path: &str, text: &str, fallback_name: &str) -> Result<Scenario, ScenarioError> {
        Scenario::parse_with(path, text, fallback_name, &Overrides::default())
    }

    /// [`Scenario::parse`], with `overrides` applied and checked, and then
    /// the whole run checked ([`limits::run_length`]).
    pub fn parse_with(
        path: &str,
        text: &str,
        fallback_name: &str,
        overrides: &Overrides,
    ) -> Result<Scenario, ScenarioError> {
        file::Reader::new(path, text).read(fallback_name, overrides)
    }

    /// A built-in name, or else a path to a scenario file.
    pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
        Scenario::load_with(name_or_path, &Overrides::default())
    }

    /// [`Scenario::load`], with `overrides` applied and checked, and then
    /// the whole run checked.
    pub fn load_with(name_or_path: &str, overrides: &Overrides) -> Result<Scenario, ScenarioError> {
        if let Some((n, text)) = BUILT_IN.iter().find(|(n, _)| *n == name_or_path) {
            return Scenario::parse_with(&built_in_path(n), text, n, overrides);
        }
        let path = Path::new(name_or_path);
        let looks_like_path = path.extension().is_some() || name_or_path.contains('/');
        if !looks_like_path && !path.exists() {
            return Err(ScenarioError::Unknown {
                name: name_or_path.to_string(),
                valid: Scenario::built_in_names(),
            });
        }
        let text = read_bounded(path)?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Scenario::parse_with(name_or_path, &text, &stem, overrides)
    }
}

fn built_in_path(name: &str) -> String {
    format!("scenarios/{name}.toml (built in)")
}

/// The text of the file at `path`, refused past [`limits::MAX_FILE_BYTES`]
/// (so that `/dev/zero` or a huge file is not read into memory).
fn read_bounded(path: &Path) -> Result<String, ScenarioError> {
    let read_error = |source| ScenarioError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = crate::stop::open_input(path).map_err(read_error)?;
    let mut bytes = Vec::new();
    file.take(limits::MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > limits::MAX_FILE_BYTES {
        return Err(ScenarioError::TooBig {
            path: path.to_path_buf(),
            max: limits::MAX_FILE_BYTES,
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (byte {} is not)",
                e.utf8_error().valid_up_to() + 1
            ),
        ))
    })
}
