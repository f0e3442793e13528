//! `quadframe.render`: the frames `--frames` writes, as an `(n, h, w, 4)`
//! uint8 array in memory (bounded by `max_bytes`) or as the same PNG folder,
//! drawn with the GIL released.

use std::path::PathBuf;

use pyo3::prelude::*;
use quadframe_core::pipeline::{FrameSelection, capture};
use quadframe_core::render::{RenderOptions, check_msaa, names::UnknownName};
use quadframe_core::scenario::{Scenario, ScenarioError};

use crate::arrays::{self, MAX_BYTES};
use crate::scenario::Args;
use crate::{errors, watch};

/// How to draw: the command line's picture flags, as keyword arguments.
pub struct Look {
    pub size: (u32, u32),
    pub view: String,
    pub camera: String,
    pub background: String,
    pub msaa: Option<u32>,
}

impl Look {
    fn options(&self) -> Result<RenderOptions, ScenarioError> {
        let name = |flag, e: UnknownName| ScenarioError::flag(flag, e.to_string());
        let msaa = self
            .msaa
            .map(|n| check_msaa(n).map_err(|e| ScenarioError::flag("msaa", e.to_string())))
            .transpose()?;
        Ok(RenderOptions {
            width: self.size.0,
            height: self.size.1,
            view: self.view.parse().map_err(|e| name("view", e))?,
            camera: self.camera.parse().map_err(|e| name("camera", e))?,
            background: self.background.parse().map_err(|e| name("background", e))?,
            msaa,
            ..RenderOptions::DEFAULT
        })
    }
}

/// Set `XDG_RUNTIME_DIR` where it is unset, as the binary does: Mesa's
/// Vulkan driver loads libwayland, which otherwise prints "XDG_RUNTIME_DIR
/// is invalid or not set" on stderr; any existing folder quiets it.
fn quiet_wayland(py: Python<'_>) -> PyResult<()> {
    let temp = py.import("tempfile")?.call_method0("gettempdir")?;
    let environ = py.import("os")?.getattr("environ")?;
    environ.call_method1("setdefault", ("XDG_RUNTIME_DIR", temp))?;
    Ok(())
}

/// `start` and `every` checked against the run, as `--start` and `--every`.
fn selection(scenario: &Scenario, start: f64, every: u64) -> Result<FrameSelection, ScenarioError> {
    let every = FrameSelection::check_every(every)
        .map_err(|e| ScenarioError::flag("every", e.to_string()))?;
    let start = FrameSelection::check_start(start, scenario.spec().duration)
        .map_err(|e| ScenarioError::flag("start", e.to_string()))?;
    Ok(FrameSelection { start, every })
}

/// Render the frames of a scenario.
///
/// `source`: what `simulate` takes (a built-in name, a path, TOML text or
/// a dict); `duration`, `dt`, `fps`, `integrator`, `allow_long_run`
/// override it as in `simulate`. Or a trajectory (a dict with `t`: what
/// `simulate` and `replay` return, or arrays as `replay` takes them, NED),
/// drawn as its replay at `fps` (default: the rate it was sampled at). `size=(width, height)` in pixels; `view`
/// ("iso", "top", "side", "front"), `camera` ("fit", "follow"),
/// `background` ("light", "dark"), `msaa` (1 or 4; None: by the adapter)
/// as the command line's flags; `start` (s) and `every` choose the
/// samples drawn, as `--start` and `--every`.
///
/// Returns the frames as a uint8 array `(n, height, width, 4)` (RGBA, rows
/// top to bottom), the pixels `--frames` writes; refused (`InputError`)
/// past `max_bytes`. With `frames=DIR` they are written there instead, as
/// `--frames DIR` writes them (PNGs and manifest.json, no size limit but
/// the disk's), and the number of frames written is returned.
/// `progress(done, total)` is called with the GIL about 20 times a second
/// and at the end (frames). Ctrl-C raises `KeyboardInterrupt`; the frames
/// written to a folder until then are complete.
#[pyfunction]
#[pyo3(signature = (source, *, size=(1280, 720), view="iso".to_string(), camera="fit".to_string(),
    background="light".to_string(), msaa=None, start=0.0, every=1, frames=None, duration=None,
    dt=None, fps=None, integrator=None, allow_long_run=false, progress=None, max_bytes=MAX_BYTES))]
#[allow(clippy::too_many_arguments)]
pub fn render<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    size: (u32, u32),
    view: String,
    camera: String,
    background: String,
    msaa: Option<u32>,
    start: f64,
    every: u64,
    frames: Option<PathBuf>,
    duration: Option<f64>,
    dt: Option<f64>,
    fps: Option<i64>,
    integrator: Option<String>,
    allow_long_run: bool,
    progress: Option<&Bound<'py, PyAny>>,
    max_bytes: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let args = Args {
        duration,
        dt,
        fps,
        integrator,
        allow_long_run,
    };
    let look = Look {
        size,
        view,
        camera,
        background,
        msaa,
    };
    let trajectory_fps = fps.and_then(|f| u32::try_from(f).ok());
    let scenario = crate::replay::render_source(source, &args, trajectory_fps)?;
    let checked = look
        .options()
        .and_then(|options| Ok((options, selection(&scenario, start, every)?)));
    let (options, selection) = checked.map_err(|e| errors::scenario(py, e))?;
    let spec = scenario.spec();
    let total = selection.frame_count(spec.sample_count(), spec.fps);
    let frame_bytes = u64::from(options.width) * u64::from(options.height) * 4;
    let bytes = total.saturating_mul(frame_bytes);
    if frames.is_none() && bytes > max_bytes {
        return Err(errors::raise(
            py,
            "InputError",
            format!(
                "{total} frames of {}x{} take {bytes} bytes in memory, more than \
                 max_bytes={max_bytes}: pass frames=DIR to write them as PNGs, draw fewer \
                 (every=, start=, duration=, fps=), or raise max_bytes",
                options.width, options.height
            ),
        ));
    }
    quiet_wayland(py)?;
    let keep = frames.is_none();
    let dir = frames.as_deref();
    let outcome = watch::run(py, progress, total, |watch| {
        let mut pixels: Vec<u8> = Vec::new();
        let captured = capture(
            &scenario,
            &options,
            selection,
            dir,
            watch.stop,
            |frame, _t| {
                if keep {
                    if pixels.is_empty() {
                        pixels.reserve_exact(usize::try_from(bytes).unwrap_or(usize::MAX));
                    }
                    pixels.extend_from_slice(&frame.rgba);
                }
                watch
                    .done
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                Ok(())
            },
        );
        captured.map(|c| (c, pixels))
    })?;
    let (captured, pixels) = outcome.map_err(|e| errors::to_py(py, e))?;
    if let Some(failure) = captured.failure {
        return Err(errors::to_py(py, failure.into()));
    }
    if keep {
        let n = captured.frames as usize;
        let (w, h) = (options.width as usize, options.height as usize);
        arrays::u8s(py, &pixels, &[n, h, w, 4])
    } else {
        Ok(captured.frames.into_pyobject(py)?.into_any())
    }
}
