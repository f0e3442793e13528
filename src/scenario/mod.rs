//! Scenarios: the built-in cases and the TOML file format a user writes.
//!
//! The built-in scenarios are the example files under `scenarios/`,
//! embedded in the binary, so the examples a user copies are exactly what
//! the built-ins run.

mod error;
mod file;
pub mod limits;

use std::path::Path;

pub use error::{Origin, ScenarioError};

use crate::sim::Integrator;
use crate::sim::run::RunSpec;

/// A checked scenario, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Short name, used for output folders and titles.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// What to simulate.
    pub spec: RunSpec,
}

/// The built-in scenarios: name and the text of `scenarios/<name>.toml`.
pub const BUILT_IN: [(&str, &str); 6] = [
    ("tumble", include_str!("../../scenarios/tumble.toml")),
    ("ascend", include_str!("../../scenarios/ascend.toml")),
    ("spin", include_str!("../../scenarios/spin.toml")),
    ("hover", include_str!("../../scenarios/hover.toml")),
    ("yaw", include_str!("../../scenarios/yaw.toml")),
    ("flip", include_str!("../../scenarios/flip.toml")),
];

/// Command-line values that replace the scenario's own.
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
}

impl Scenario {
    /// Names of the built-in scenarios.
    pub fn built_in_names() -> Vec<&'static str> {
        BUILT_IN.iter().map(|(n, _)| *n).collect()
    }

    /// A built-in scenario by name.
    pub fn built_in(name: &str) -> Option<Result<Scenario, ScenarioError>> {
        BUILT_IN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| Scenario::parse(&format!("scenarios/{n}.toml (built in)"), text, n))
    }

    /// Parse scenario text; `path` names it in errors, `fallback_name` is
    /// its name when the text gives none.
    pub fn parse(path: &str, text: &str, fallback_name: &str) -> Result<Scenario, ScenarioError> {
        file::Reader::new(path, text).read(fallback_name)
    }

    /// A built-in name, or else a path to a scenario file.
    pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
        if let Some(found) = Scenario::built_in(name_or_path) {
            return found;
        }
        let path = Path::new(name_or_path);
        let looks_like_path = path.extension().is_some() || name_or_path.contains('/');
        if !looks_like_path && !path.exists() {
            return Err(ScenarioError::Unknown {
                name: name_or_path.to_string(),
                valid: Scenario::built_in_names(),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".to_string());
        Scenario::parse(name_or_path, &text, &stem)
    }

    /// Apply command-line overrides, checked as the file's fields are.
    pub fn with_overrides(mut self, o: &Overrides) -> Result<Scenario, ScenarioError> {
        let invalid = |flag: &'static str, m: String| ScenarioError::Invalid {
            origin: Origin::Flag(flag),
            message: m,
        };
        if let Some(v) = o.duration {
            limits::duration(v).map_err(|m| invalid("--duration", format!("duration {m}")))?;
            self.spec.duration = v;
        }
        if let Some(v) = o.dt {
            limits::dt(v).map_err(|m| invalid("--dt", format!("dt {m}")))?;
            self.spec.dt = v;
        }
        if let Some(v) = o.fps {
            limits::fps(v).map_err(|m| invalid("--fps", format!("fps {m}")))?;
            self.spec.fps = v as u32;
        }
        if let Some(v) = o.integrator {
            self.spec.integrator = v;
        }
        Ok(self)
    }
}
