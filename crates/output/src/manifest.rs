//! `manifest.json` beside the frames: what run made them, and whether it
//! is finished. [`write_in_progress`] marks a folder whose run has started
//! (so a run killed midway never leaves an earlier run's manifest over its
//! frames); [`write`] puts the final one in its place.

use std::path::{Path, PathBuf};

use super::frames::FRAME_PATTERN;
use super::{AtomicFile, OutputError};
use crate::sim::cable::Cable;
use crate::sim::{VehicleParams, WorldSpec};

/// File name of the manifest in a frames folder.
pub const MANIFEST_NAME: &str = "manifest.json";

/// `state` of a manifest whose run is writing frames now (or was killed).
pub const IN_PROGRESS: &str = "in progress";
/// `state` of a finished run's manifest (`interrupted` says if a signal
/// ended it early).
pub const FINISHED: &str = "finished";
/// `state` of a run that failed after it started: its frames are incomplete.
pub const FAILED: &str = "failed";

/// The adapter that drew the frames, in words.
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize)]
pub struct AdapterInfo {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// Graphics API, e.g. "Gl" or "Vulkan".
    pub backend: String,
    /// Kind of device: DiscreteGpu, IntegratedGpu, Cpu, ...
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
}

/// What a run's frames are: plain data, written as `manifest.json`.
/// [`crate::frames::FrameWriter::finish`] fills `frame_count`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Manifest {
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: String,
    /// Vehicle parameters.
    pub vehicle: VehicleParams,
    /// Integrator name.
    pub integrator: String,
    /// Integration step used, s.
    pub step_s: f64,
    /// Simulated span, s.
    pub duration_s: f64,
    /// Output samples per second of simulated time.
    pub fps: u32,
    /// First simulated time drawn, s.
    pub start_s: f64,
    /// One sample in this many is drawn.
    pub every: u64,
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Frames this run wrote (fewer than planned when interrupted).
    pub frame_count: u64,
    /// True when a stop signal (Ctrl-C, SIGTERM) ended the run early.
    pub interrupted: bool,
    /// The adapter.
    pub adapter: AdapterInfo,
    /// MSAA samples per pixel.
    pub msaa_samples: u32,
    /// Camera view, as the flag spells it.
    pub view: String,
    /// Camera mode, as the flag spells it.
    pub camera: String,
    /// Background, as the flag spells it.
    pub background: String,
    /// The frames' caption: the scenario's description and
    /// the key of every mark drawn, also written to `caption.txt` beside
    /// this manifest.
    pub caption: String,
    /// How much title the frames carry (`--title`).
    pub title: String,
    /// Drawn size over true size of the drone.
    pub drone_scale: f64,
    /// Grid spacing, m.
    pub grid_spacing_m: f64,
    /// Length of the drawn body axes, m.
    pub body_axis_length_m: f64,
    /// Length of the drawn inertial axes, m.
    pub inertial_axis_length_m: f64,
    /// The bodies and cables of a world of several bodies, written as
    /// `bodies` and `cables`; `None` (nothing written) for a single drone,
    /// whose manifest stays as it was. `vehicle` above is the first
    /// vehicle's parameters.
    #[serde(flatten)]
    pub world: Option<WorldManifest>,
    /// The vehicles the controller lost, each `name why` (see
    /// `pipeline::flight`); not written where none was, so a run that kept
    /// its vehicles has the manifest it had.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lost: Vec<String>,
}

/// What a world of several bodies is made of, for the manifest.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WorldManifest {
    /// The vehicles, then the loads.
    pub bodies: Vec<BodyEntry>,
    /// The cables (may be empty).
    pub cables: Vec<CableEntry>,
}

/// One body of a world.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BodyEntry {
    /// Its name (the CSV's `body` column).
    pub name: String,
    /// `vehicle` or `load`.
    pub kind: &'static str,
    /// Mass, kg.
    pub mass_kg: f64,
    /// A load's drawing radius, m (not written for a vehicle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
}

/// One cable of a world.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CableEntry {
    /// Its name (the CSV's `body` column).
    pub name: String,
    /// The vehicle it hangs from, by name.
    pub vehicle: String,
    /// The load it holds, by name.
    pub load: String,
    /// Rest length L, m.
    pub length_m: f64,
    /// `inextensible` or `elastic`.
    pub law: &'static str,
    /// An elastic cable's stiffness k, N/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stiffness_n_per_m: Option<f64>,
    /// An elastic cable's damping c, N s/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_n_s_per_m: Option<f64>,
}

impl WorldManifest {
    /// The bodies and cables of `world`, or `None` where it is a single
    /// drone ([`WorldSpec::is_single`]).
    pub fn of(world: &WorldSpec) -> Option<Self> {
        if world.is_single() {
            return None;
        }
        let vehicles = world.vehicles.iter().map(|v| BodyEntry {
            name: v.name.clone(),
            kind: "vehicle",
            mass_kg: v.params.mass,
            radius_m: None,
        });
        let loads = world.loads.iter().map(|l| BodyEntry {
            name: l.name.clone(),
            kind: "load",
            mass_kg: l.mass,
            radius_m: Some(l.radius),
        });
        let cables = world.cables.iter().map(|c| {
            let (law, stiffness, damping) = match c.law {
                Cable::Inextensible => ("inextensible", None, None),
                Cable::Elastic { stiffness, damping } => {
                    ("elastic", Some(stiffness), Some(damping))
                }
            };
            CableEntry {
                name: c.name.clone(),
                vehicle: world
                    .vehicles
                    .get(c.vehicle)
                    .map_or_else(String::new, |v| v.name.clone()),
                load: world
                    .loads
                    .get(c.load)
                    .map_or_else(String::new, |l| l.name.clone()),
                length_m: c.length,
                law,
                stiffness_n_per_m: stiffness,
                damping_n_s_per_m: damping,
            }
        });
        Some(WorldManifest {
            bodies: vehicles.chain(loads).collect(),
            cables: cables.collect(),
        })
    }
}

/// The manifest as written: the version, the run's data, the frame
/// pattern and the state.
#[derive(serde::Serialize)]
struct Written<'a> {
    quadframe_version: &'static str,
    #[serde(flatten)]
    manifest: &'a Manifest,
    frame_pattern: &'static str,
    state: &'static str,
}

/// The manifest of a run that has started and not finished.
#[derive(serde::Serialize)]
struct Started<'a> {
    quadframe_version: &'static str,
    scenario: &'a str,
    frame_pattern: &'static str,
    state: &'static str,
    /// The writing process.
    pid: u32,
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<PathBuf, OutputError> {
    let mut file = AtomicFile::create(path)?;
    serde_json::to_writer_pretty(&mut file, value)
        .map_err(|e| OutputError::new(path, std::io::Error::other(e)))?;
    file.commit()
}

/// Mark `dir` as written by a run of `scenario` now in progress.
pub fn write_in_progress(dir: &Path, scenario: &str) -> Result<PathBuf, OutputError> {
    write_state(dir, scenario, IN_PROGRESS)
}

/// Mark `dir`'s run as failed after it started (its frames are not all there).
pub fn write_failed(dir: &Path, scenario: &str) -> Result<PathBuf, OutputError> {
    write_state(dir, scenario, FAILED)
}

fn write_state(dir: &Path, scenario: &str, state: &'static str) -> Result<PathBuf, OutputError> {
    let started = Started {
        quadframe_version: env!("CARGO_PKG_VERSION"),
        scenario,
        frame_pattern: FRAME_PATTERN,
        state,
        pid: std::process::id(),
    };
    write_json(&dir.join(MANIFEST_NAME), &started)
}

/// The caption file beside the manifest.
pub const CAPTION_NAME: &str = "caption.txt";

/// Write `caption` (and a newline) to `path`, atomically.
pub fn write_caption(path: &Path, caption: &str) -> Result<PathBuf, OutputError> {
    use std::io::Write;
    let mut file = AtomicFile::create(path)?;
    writeln!(file, "{caption}").map_err(|e| OutputError::new(path, e))?;
    file.commit()
}

/// Write the final manifest of a finished run into `dir`, and its caption
/// beside it ([`CAPTION_NAME`]).
pub fn write(dir: &Path, manifest: &Manifest) -> Result<PathBuf, OutputError> {
    write_caption(&dir.join(CAPTION_NAME), &manifest.caption)?;
    let written = Written {
        quadframe_version: env!("CARGO_PKG_VERSION"),
        manifest,
        frame_pattern: FRAME_PATTERN,
        state: FINISHED,
    };
    write_json(&dir.join(MANIFEST_NAME), &written)
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::scenario::Scenario;
    use crate::sim::world::{CableSpec, LoadSpec, Vehicle};

    fn keys(value: &serde_json::Value) -> Vec<String> {
        value.as_object().unwrap().keys().cloned().collect()
    }

    #[test]
    fn a_single_drone_has_no_world_entries_and_a_world_lists_its_bodies_and_cables() {
        let mut world = Scenario::built_in("hover").unwrap().unwrap().world;
        assert_eq!(WorldManifest::of(&world), None);
        let second = Vehicle::new("second", &world.run(0));
        world.vehicles.push(second);
        world.loads.push(LoadSpec {
            name: "crate".to_string(),
            mass: 0.01,
            radius: 0.02,
            position: Vector3::new(0.0, 0.0, -0.5),
            velocity: Vector3::zeros(),
        });
        for (name, vehicle, law) in [
            ("a", 0, Cable::Inextensible),
            (
                "b",
                1,
                Cable::Elastic {
                    stiffness: 40.0,
                    damping: 0.5,
                },
            ),
        ] {
            world.cables.push(CableSpec {
                name: name.to_string(),
                vehicle,
                load: 0,
                length: 0.5,
                law,
            });
        }
        let entries = WorldManifest::of(&world).unwrap();
        let json = serde_json::to_value(&entries).unwrap();
        assert_eq!(keys(&json), ["bodies", "cables"]);
        let bodies = json["bodies"].as_array().unwrap();
        let names: Vec<(&str, &str)> = bodies
            .iter()
            .map(|b| (b["name"].as_str().unwrap(), b["kind"].as_str().unwrap()))
            .collect();
        assert_eq!(
            names,
            [
                (world.vehicles[0].name.as_str(), "vehicle"),
                ("second", "vehicle"),
                ("crate", "load")
            ]
        );
        assert_eq!(keys(&bodies[0]), ["kind", "mass_kg", "name"]);
        assert_eq!(bodies[2]["radius_m"], 0.02);
        let cables = json["cables"].as_array().unwrap();
        assert_eq!(cables[0]["vehicle"], world.vehicles[0].name.as_str());
        assert_eq!(cables[0]["law"], "inextensible");
        assert!(cables[0].get("stiffness_n_per_m").is_none());
        assert_eq!(cables[1]["vehicle"], "second");
        assert_eq!(cables[1]["load"], "crate");
        assert_eq!(cables[1]["law"], "elastic");
        assert_eq!(cables[1]["stiffness_n_per_m"], 40.0);
        assert_eq!(cables[1]["damping_n_s_per_m"], 0.5);
        assert_eq!(cables[1]["length_m"], 0.5);
    }
}
