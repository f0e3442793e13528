//! The render stage: keeps a trace per body, draws the chosen samples and hands
//! each frame on (to the PNG pool and the video thread).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;

use super::flight::FlightWatch;
use super::{FrameSelection, RunOptions, with_size};
use crate::error::Error;
use crate::output::frames::{FrameWriter, WriteStats};
use crate::output::manifest::{AdapterInfo, Manifest, WorldManifest};
use crate::output::video::VideoSink;
use crate::progress::Progress;
use crate::render::content::{frame_content_with, push_world, scenario_references, world_traces};
use crate::render::{Frame, RenderOptions, RenderTimings, Renderer, Stage, Trace};
use crate::scenario::Scenario;
use crate::sim::WorldSample;

/// What the render thread hands back.
pub(super) struct Drawn {
    /// Timings, with the frame count drawn.
    pub(super) render: RenderTimings,
    pub(super) write: WriteStats,
    pub(super) written: Vec<(PathBuf, u64)>,
    /// Outputs not written (no frame came), left as they were.
    pub(super) untouched: Vec<PathBuf>,
    pub(super) interrupted: bool,
}

/// Draw the `samples` of `scenario`'s run as they come: a trace per body
/// from every sample, the samples `selection` chooses rendered on `stage`,
/// each frame handed to `deliver` with its simulated time, s, in order;
/// until the samples end or `stop` is set (then the flag returned is set).
/// Gives back the renderer and the flights of every sample, drawn or not.
pub(super) fn draw(
    scenario: &Scenario,
    selection: FrameSelection,
    mut renderer: Renderer,
    stage: &Stage,
    samples: Receiver<WorldSample>,
    stop: &AtomicBool,
    mut deliver: impl FnMut(Frame, f64) -> Result<(), Error>,
) -> Result<(Renderer, FlightWatch, bool), Error> {
    let first = selection.first_index(scenario.spec().fps);
    // One trace per body: the vehicles, then the loads.
    let mut traces = world_traces(&scenario.world, Trace::DEFAULT_CAPACITY);
    // Fixed for the run: computed once, shared by every frame.
    let references = scenario_references(scenario);
    let mut interrupted = false;
    let mut watch = FlightWatch::default();
    // Times of the frames in flight in the renderer's read-back ring.
    let mut times = std::collections::VecDeque::new();
    for sample in samples.iter() {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        push_world(&mut traces, &sample);
        watch.push(&sample);
        if !selection.draws(sample.index, first) {
            continue;
        }
        times.push_back(sample.t);
        let content = frame_content_with(scenario, &sample, &traces, &references);
        if let Some(frame) = renderer.render(stage, &content)? {
            let time = times.pop_front().unwrap_or(sample.t);
            deliver(frame, time)?;
        }
    }
    // Hang up first, so that a simulation still running stops now.
    drop(samples);
    for frame in renderer.finish()? {
        let time = times.pop_front().unwrap_or_default();
        deliver(frame, time)?;
    }
    Ok((renderer, watch, interrupted))
}

/// The run's render stage: [`draw`], each frame to the PNG pool and the
/// video thread, with the progress bar; then the frames' manifest and the
/// video finished.
pub(super) fn draw_run(
    scenario: &Scenario,
    options: &RunOptions,
    renderer: Renderer,
    stage: &Stage,
    samples: Receiver<WorldSample>,
    mut frames: Option<FrameWriter>,
    mut video: Option<VideoSink>,
) -> Result<Drawn, Error> {
    let spec = scenario.spec();
    let planned = options.selection.frame_count(spec.sample_count(), spec.fps);
    let progress = Progress::new(planned, !options.verbose);
    let deliver = |frame: Frame, time: f64| -> Result<(), Error> {
        if let Some(video) = video.as_mut() {
            video.send(time, frame.rgba.clone())?;
        }
        if let Some(frames) = frames.as_mut() {
            frames.write(frame.index, frame.width, frame.height, frame.rgba)?;
        }
        progress.inc();
        Ok(())
    };
    let stop = crate::stop::flag();
    let selection = options.selection;
    let (renderer, watch, interrupted) =
        draw(scenario, selection, renderer, stage, samples, stop, deliver)?;
    progress.finish();
    let mut written = Vec::new();
    let mut write = WriteStats::default();
    if let Some(frames) = frames {
        let dir = frames.dir().to_path_buf();
        let lost = watch.lost(&scenario.world.vehicle_names());
        let manifest = manifest(
            scenario,
            &options.render,
            selection,
            &renderer,
            stage,
            interrupted,
            lost,
        );
        let (stats, path) = frames.finish(manifest)?;
        write = stats;
        written.push((dir, write.bytes + with_size(path).1));
    }
    let mut untouched = Vec::new();
    if let Some(video) = video {
        // Finished, not discarded, after a stop too: the frames so far make
        // a complete video. With no frame at all it is not written.
        let path = video.path().to_path_buf();
        match video.finish()? {
            Some(done) => written.push(with_size(done)),
            None => untouched.push(path),
        }
    }
    Ok(Drawn {
        render: renderer.timings(),
        write,
        written,
        untouched,
        interrupted,
    })
}

/// The frame folder's manifest of a run drawn with `renderer` on `stage`.
pub(super) fn manifest(
    scenario: &Scenario,
    render: &RenderOptions,
    selection: FrameSelection,
    renderer: &Renderer,
    stage: &Stage,
    interrupted: bool,
    lost: Vec<String>,
) -> Manifest {
    let spec = scenario.spec();
    let adapter = renderer.adapter();
    Manifest {
        scenario: scenario.name.clone(),
        description: scenario.description.clone(),
        vehicle: spec.params,
        integrator: spec.integrator.to_string(),
        step_s: spec.step(),
        duration_s: spec.duration,
        fps: spec.fps,
        start_s: selection.start,
        every: selection.every,
        width: render.width,
        height: render.height,
        // Set by the frame writer from the frames it wrote.
        frame_count: 0,
        interrupted,
        adapter: AdapterInfo {
            name: adapter.name.clone(),
            backend: adapter.backend.clone(),
            device_type: adapter.device_type.clone(),
            driver: adapter.driver.clone(),
        },
        msaa_samples: renderer.sample_count(),
        view: render.view.to_string(),
        camera: render.camera.to_string(),
        background: render.background.to_string(),
        caption: stage.caption(&scenario.description, &caption_content(scenario)),
        title: render.title.to_string(),
        drone_scale: stage.drone_scale,
        grid_spacing_m: stage.grid.spacing,
        body_axis_length_m: stage.body_axis_length,
        inertial_axis_length_m: stage.inertial_axis_length,
        world: WorldManifest::of(&scenario.world),
        lost,
    }
}

/// What the caption's key is made from for a run's frames: the marks its
/// stage draws (the first drone with its reference and the run's
/// controller flags), with a path, whatever frame it is.
fn caption_content(scenario: &Scenario) -> crate::render::SceneContent {
    use crate::render::{PoseMark, TracePoint};
    let spec = scenario.spec();
    let at = TracePoint {
        t: 0.0,
        position: spec.initial.position,
    };
    let references = scenario_references(scenario);
    crate::render::SceneContent {
        poses: vec![PoseMark {
            desired_rotation: spec.controller.is_some().then(nalgebra::Matrix3::identity),
            ..PoseMark::new(spec.initial.position, spec.initial.rotation, 1.0)
        }],
        trace: vec![at, at],
        reference: references.first().cloned().unwrap_or_default(),
        ..Default::default()
    }
}
