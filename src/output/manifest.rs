//! `manifest.json` beside the frames: what run made them, and whether it
//! is finished. [`write_in_progress`] marks a folder whose run has started
//! (so a run killed midway never leaves an earlier run's manifest over its
//! frames); [`write`] puts the final one in its place.

use std::path::{Path, PathBuf};

use super::frames::FRAME_PATTERN;
use super::{AtomicFile, OutputError};
use crate::sim::VehicleParams;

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
/// [`crate::output::frames::FrameWriter::finish`] fills `frame_count`.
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
    /// Drawn size over true size of the drone.
    pub drone_scale: f64,
    /// Grid spacing, m.
    pub grid_spacing_m: f64,
    /// Length of the drawn body axes, m.
    pub body_axis_length_m: f64,
    /// Length of the drawn inertial axes, m.
    pub inertial_axis_length_m: f64,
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

/// Write the final manifest of a finished run into `dir`.
pub fn write(dir: &Path, manifest: &Manifest) -> Result<PathBuf, OutputError> {
    let written = Written {
        quadframe_version: env!("CARGO_PKG_VERSION"),
        manifest,
        frame_pattern: FRAME_PATTERN,
        state: FINISHED,
    };
    write_json(&dir.join(MANIFEST_NAME), &written)
}
