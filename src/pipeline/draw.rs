//! The render stage: keeps a trace per body, draws the chosen samples and hands
//! each frame to the PNG pool and the video thread.

use std::collections::VecDeque;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::Receiver;

use super::content::{WorldTraces, push_world, world_traces};
use super::drive::Sink;
use super::flight::FlightWatch;
use super::{FrameSelection, RunOptions, frame_content_with, with_size};
use crate::error::Error;
use crate::output::frames::{FrameWriter, WriteStats};
use crate::output::manifest::{AdapterInfo, Manifest, WorldManifest};
use crate::output::video::VideoSink;
use crate::progress::Progress;
use crate::render::{Frame, RenderTimings, Renderer, Stage, Trace, TracePoint};
use crate::scenario::Scenario;
use crate::sim::WorldSample;

/// The frames of a run being drawn, a sink of its samples: a trace per
/// body (the vehicles, then the loads) from every sample, the samples
/// `selection` chooses rendered on `stage`, and each frame handed to
/// `deliver` with its simulated time, s, in order. An error ends the run
/// and is kept for [`Drawing::finish`].
pub(super) struct Drawing<'a, D> {
    scenario: &'a Scenario,
    stage: &'a Stage,
    renderer: Renderer,
    selection: FrameSelection,
    first: u64,
    traces: WorldTraces,
    /// Fixed for the run: computed once, shared by every frame.
    references: Vec<Arc<[TracePoint]>>,
    /// Times of the frames in flight in the renderer's read-back ring.
    times: VecDeque<f64>,
    /// For the manifest: the flights of every sample, drawn or not.
    watch: FlightWatch,
    deliver: D,
    error: Option<Error>,
}

impl<'a, D: FnMut(Frame, f64) -> Result<(), Error>> Drawing<'a, D> {
    pub(super) fn new(
        scenario: &'a Scenario,
        stage: &'a Stage,
        renderer: Renderer,
        selection: FrameSelection,
        deliver: D,
    ) -> Self {
        Drawing {
            scenario,
            stage,
            renderer,
            selection,
            first: selection.first_index(scenario.spec().fps),
            traces: world_traces(&scenario.world, Trace::DEFAULT_CAPACITY),
            references: super::scenario_references(scenario),
            times: VecDeque::new(),
            watch: FlightWatch::default(),
            deliver,
            error: None,
        }
    }

    fn push(&mut self, sample: &WorldSample) -> Result<(), Error> {
        push_world(&mut self.traces, sample);
        self.watch.push(sample);
        if !self.selection.draws(sample.index, self.first) {
            return Ok(());
        }
        self.times.push_back(sample.t);
        let content = frame_content_with(self.scenario, sample, &self.traces, &self.references);
        if let Some(frame) = self.renderer.render(self.stage, &content)? {
            let time = self.times.pop_front().unwrap_or(sample.t);
            (self.deliver)(frame, time)?;
        }
        Ok(())
    }

    /// The error that ended the run, or the frames still in the read-back
    /// ring delivered; then the renderer and the flights of the samples.
    pub(super) fn finish(mut self) -> Result<(Renderer, FlightWatch), Error> {
        if let Some(e) = self.error {
            return Err(e);
        }
        for frame in self.renderer.finish()? {
            let time = self.times.pop_front().unwrap_or_default();
            (self.deliver)(frame, time)?;
        }
        Ok((self.renderer, self.watch))
    }
}

impl<D: FnMut(Frame, f64) -> Result<(), Error>> Sink for Drawing<'_, D> {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        match self.push(sample) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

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

/// The render stage: draws the samples as they come, and hands each frame
/// to the PNG pool and the video thread.
pub(super) fn draw(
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
    let mut interrupted = false;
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
    let mut drawing = Drawing::new(scenario, stage, renderer, options.selection, deliver);
    for sample in samples.iter() {
        if crate::stop::requested() {
            interrupted = true;
            break;
        }
        if drawing.sample(&sample).is_break() {
            break;
        }
    }
    // Hang up first, so that a simulation still running stops now.
    drop(samples);
    let (renderer, watch) = drawing.finish()?;
    progress.finish();
    let mut written = Vec::new();
    let mut write = WriteStats::default();
    if let Some(frames) = frames {
        let dir = frames.dir().to_path_buf();
        let lost = watch.lost(&scenario.world.vehicle_names());
        let manifest = manifest(scenario, options, &renderer, stage, interrupted, lost);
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
    options: &RunOptions,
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
        start_s: options.selection.start,
        every: options.selection.every,
        width: options.render.width,
        height: options.render.height,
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
        view: options.render.view.to_string(),
        camera: options.render.camera.to_string(),
        background: options.render.background.to_string(),
        caption: stage.caption(&scenario.description, &caption_content(scenario)),
        title: options.render.title.to_string(),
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
    let references = super::scenario_references(scenario);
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
