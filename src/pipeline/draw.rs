//! The render stage: keeps the trace, draws the chosen samples and hands
//! each frame to the PNG pool and the video thread.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use super::{RunOptions, frame_content, with_size};
use crate::error::Error;
use crate::output::frames::{FrameWriter, WriteStats};
use crate::output::video::{VideoError, VideoWriter};
use crate::output::{AtomicFile, OutputError};
use crate::progress::Progress;
use crate::render::{AdapterSummary, Frame, RenderTimings, Renderer, Stage, Trace, TracePoint};
use crate::scenario::Scenario;
use crate::sim::Sample;

/// Frames in flight to the video thread (each `4 * width * height` bytes).
const VIDEO_QUEUE: usize = 4;

/// The manifest written beside the frames.
#[derive(Debug, serde::Serialize)]
struct Manifest<'a> {
    quadframe_version: &'static str,
    scenario: &'a str,
    description: &'a str,
    vehicle: &'a crate::sim::VehicleParams,
    integrator: String,
    step_s: f64,
    duration_s: f64,
    fps: u32,
    start_s: f64,
    every: u64,
    width: u32,
    height: u32,
    /// Frames this run wrote (fewer than planned when interrupted).
    frame_count: u64,
    /// True when a stop signal (Ctrl-C, SIGTERM) ended the run early.
    pub(super) interrupted: bool,
    frame_pattern: &'static str,
    adapter: &'a AdapterSummary,
    msaa_samples: u32,
    view: crate::render::View,
    camera: crate::render::CameraMode,
    background: crate::render::Background,
    /// Drawn size over true size of the drone.
    drone_scale: f64,
    grid_spacing_m: f64,
    body_axis_length_m: f64,
    inertial_axis_length_m: f64,
}

/// What the render thread hands back.
pub(super) struct Drawn {
    /// Timings, with the frame count drawn.
    pub(super) render: RenderTimings,
    pub(super) write: WriteStats,
    pub(super) written: Vec<(PathBuf, u64)>,
    pub(super) interrupted: bool,
}

/// The render stage: keeps the trace, draws the marked samples, and hands
/// each frame to the PNG pool and the video thread.
pub(super) fn draw(
    scenario: &Scenario,
    options: &RunOptions,
    mut renderer: Renderer,
    stage: &Stage,
    samples: Receiver<(Sample, bool)>,
    mut frames: Option<FrameWriter>,
    mut video: Option<VideoSink>,
) -> Result<Drawn, Error> {
    let spec = &scenario.spec;
    let planned = options.selection.frame_count(spec.sample_count(), spec.fps);
    let progress = Progress::new(planned, !options.verbose);
    let mut trace = Trace::new(Trace::DEFAULT_CAPACITY);
    let mut interrupted = false;
    let mut deliver = |frame: Frame, time: f64| -> Result<(), Error> {
        if let Some(video) = video.as_mut() {
            video.send(time, &frame)?;
        }
        if let Some(frames) = frames.as_mut() {
            frames.write(frame)?;
        }
        progress.inc();
        Ok(())
    };
    // Times of the frames in flight in the renderer's read-back ring.
    let mut times = std::collections::VecDeque::new();
    for (sample, drawn) in samples.iter() {
        if crate::interrupt::requested() {
            interrupted = true;
            break;
        }
        trace.push(TracePoint {
            t: sample.t,
            position: sample.state.position,
        });
        if !drawn {
            continue;
        }
        times.push_back(sample.t);
        let content = frame_content(scenario, &sample, &trace);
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
    progress.finish();
    let mut written = Vec::new();
    let mut write = WriteStats::default();
    if let Some(frames) = frames {
        let dir = frames.dir().to_path_buf();
        write = frames.finish()?;
        let manifest = manifest(
            scenario,
            options,
            &renderer,
            stage,
            write.frames,
            interrupted,
        );
        let path = write_manifest(&dir, &manifest)?;
        written.push((dir, write.bytes + with_size(path).1));
    }
    if let Some(video) = video {
        // Finished, not discarded, after a stop too: the frames so far make
        // a complete video.
        written.push(with_size(video.finish()?));
    }
    Ok(Drawn {
        render: renderer.timings(),
        write,
        written,
        interrupted,
    })
}

fn manifest<'a>(
    scenario: &'a Scenario,
    options: &RunOptions,
    renderer: &'a Renderer,
    stage: &Stage,
    frame_count: u64,
    interrupted: bool,
) -> Manifest<'a> {
    let spec = &scenario.spec;
    Manifest {
        quadframe_version: env!("CARGO_PKG_VERSION"),
        scenario: &scenario.name,
        description: &scenario.description,
        vehicle: &spec.params,
        integrator: spec.integrator.to_string(),
        step_s: spec.step(),
        duration_s: spec.duration,
        fps: spec.fps,
        start_s: options.selection.start,
        every: options.selection.every,
        width: options.render.width,
        height: options.render.height,
        frame_count,
        interrupted,
        frame_pattern: "frame_%06d.png",
        adapter: renderer.adapter(),
        msaa_samples: renderer.sample_count(),
        view: options.render.view,
        camera: options.render.camera,
        background: options.render.background,
        drone_scale: stage.drone_scale,
        grid_spacing_m: stage.grid.spacing,
        body_axis_length_m: stage.body_axis_length,
        inertial_axis_length_m: stage.inertial_axis_length,
    }
}

fn write_manifest(dir: &Path, manifest: &Manifest<'_>) -> Result<PathBuf, OutputError> {
    let path = dir.join("manifest.json");
    let mut file = AtomicFile::create(&path)?;
    serde_json::to_writer_pretty(&mut file, manifest)
        .map_err(|e| OutputError::new(&path, std::io::Error::other(e)))?;
    file.commit()
}

/// The video stage: a thread that feeds frames, in order, to a
/// [`VideoWriter`], behind a bounded channel.
pub(super) struct VideoSink {
    path: PathBuf,
    sender: Option<SyncSender<(f64, Vec<u8>)>>,
    thread: Option<JoinHandle<Result<PathBuf, VideoError>>>,
}

impl VideoSink {
    pub(super) fn start(
        path: &Path,
        width: u32,
        height: u32,
        fps: f64,
    ) -> Result<VideoSink, VideoError> {
        let mut writer = VideoWriter::create(path, width, height, fps)?;
        let (sender, receiver) = sync_channel::<(f64, Vec<u8>)>(VIDEO_QUEUE);
        let thread = std::thread::spawn(move || {
            for (time, rgba) in receiver {
                writer.write_frame(time, &rgba)?;
            }
            writer.finish()
        });
        Ok(VideoSink {
            path: path.to_path_buf(),
            sender: Some(sender),
            thread: Some(thread),
        })
    }

    /// Queue a copy of `frame`; when the thread has stopped, its error.
    fn send(&mut self, time: f64, frame: &Frame) -> Result<(), VideoError> {
        let sent = self
            .sender
            .as_ref()
            .map(|s| s.send((time, frame.rgba.clone())));
        match sent {
            Some(Ok(())) => Ok(()),
            // The writer failed (ffmpeg died, the disk filled): say why.
            _ => Err(self.join().err().unwrap_or_else(|| {
                OutputError::new(
                    &self.path,
                    std::io::Error::other("the video writer stopped"),
                )
                .into()
            })),
        }
    }

    /// Close the input and wait for the writer to end.
    fn join(&mut self) -> Result<PathBuf, VideoError> {
        drop(self.sender.take());
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => Ok(self.path.clone()),
        }
    }

    /// Close the input and wait for the file to be finished.
    fn finish(mut self) -> Result<PathBuf, VideoError> {
        self.join()
    }
}

impl Drop for VideoSink {
    /// On a run's error path, still wait for the writer, so that the video
    /// is finished (or removed) before the process exits, not cut off.
    fn drop(&mut self) {
        let _ = self.join();
    }
}
