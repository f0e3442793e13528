//! The run as a streaming pipeline of threads:
//!
//! ```text
//! simulation thread --samples--> render thread --frames--> PNG encoder pool
//!   (CSV rows, plot series)        (trace, GPU)        \--> video thread (ffmpeg / GIF)
//! ```
//!
//! Every channel is bounded, so memory does not grow with the length of the
//! run, and the stages overlap: the run goes as fast as its slowest stage.
//! A first, cheap pass of the simulation gives the trajectory's bounding
//! box for the camera. Data flows one way; each stage only reads what the
//! one before it hands over (plain `Copy` samples, then RGBA frames).

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::time::{Duration, Instant};

use crate::error::Error;
use crate::output::OutputError;
use crate::output::csv::CsvWriter;
use crate::output::frames::{FrameWriter, WriteStats};
use crate::output::manifest::{AdapterInfo, Manifest};
use crate::output::plots::{PlotReport, PlotSize, SeriesSetup, TimeSeries};
use crate::output::video::VideoSink;
use crate::progress::Progress;
use crate::render::{
    Bounds, Frame, PoseMark, RenderOptions, RenderTimings, Renderer, SceneContent, Stage, Trace,
    TracePoint,
};
use crate::scenario::Scenario;
use crate::sim::run::RunStats;
use crate::sim::{Sample, SimError, Simulation};

/// Samples in flight between the simulation and the render thread. A
/// sample is a few hundred bytes, so this bounds memory at well under 1 MB
/// while letting the simulation run ahead of a slow frame.
const SAMPLE_QUEUE: usize = 256;

/// Which samples become frames: from `start` on, every `every`-th. (The end
/// of the window is the end of the run: `--end` shortens the simulation.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// First simulated time drawn, s.
    pub start: f64,
    /// Draw one sample in this many.
    pub every: u64,
}

impl Default for Window {
    fn default() -> Self {
        Window {
            start: 0.0,
            every: 1,
        }
    }
}

impl Window {
    /// Index of the first sample drawn at `fps`.
    fn first_index(&self, fps: u32) -> u64 {
        // The 1e-9 keeps a start that falls on a sample (0.5 s at 60 fps)
        // from rounding up to the next one.
        (self.start * f64::from(fps) - 1e-9).ceil().max(0.0) as u64
    }

    /// Number of frames drawn from `samples` samples at `fps`.
    pub fn frame_count(&self, samples: u64, fps: u32) -> u64 {
        samples
            .saturating_sub(self.first_index(fps))
            .div_ceil(self.every)
    }

    fn draws(&self, index: u64, first: u64) -> bool {
        index >= first && (index - first).is_multiple_of(self.every)
    }
}

/// What a run writes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outputs {
    /// Trajectory CSV.
    pub csv: Option<PathBuf>,
    /// Time-series figures into this folder, at this size.
    pub plots: Option<(PathBuf, PlotSize)>,
    /// PNG sequence and manifest into this folder.
    pub frames: Option<PathBuf>,
    /// Video file: .mp4, .webm or .gif.
    pub video: Option<PathBuf>,
}

impl Outputs {
    /// True when the run draws pictures.
    pub fn renders(&self) -> bool {
        self.frames.is_some() || self.video.is_some()
    }
}

/// How to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// What to write.
    pub outputs: Outputs,
    /// Which samples become frames.
    pub window: Window,
    /// Size, view, camera, background and backend.
    pub render: RenderOptions,
    /// PNG encoder threads (at least one).
    pub workers: usize,
    /// Print the adapter, a progress bar and the summary to stderr.
    pub verbose: bool,
}

/// One encoder thread per core.
pub fn default_workers() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct RunReport {
    /// Figures of the simulation.
    pub stats: RunStats,
    /// Frames drawn (each written to every picture output).
    pub frames: u64,
    /// Wall time of the whole run, from the first pass to the last file.
    pub wall: Duration,
    /// Time spent stepping the simulation (the main pass; the first pass
    /// for the camera costs about as much again).
    pub simulate: Duration,
    /// Renderer: geometry build, submit and read-back.
    pub render: RenderTimings,
    /// PNG encoder threads.
    pub write: WriteStats,
    /// Files written, with their sizes in bytes (a frame folder counts
    /// once, with all its files).
    pub written: Vec<(PathBuf, u64)>,
    /// The figures, where asked for.
    pub plots: Option<PlotReport>,
    /// Set when a stop signal ended the run early.
    pub interrupted: bool,
    /// Set when the state became non-finite; everything before is written.
    pub failure: Option<SimError>,
}

impl RunReport {
    /// Frames per second of wall time, end to end.
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.wall.as_secs_f64().max(1e-9)
    }

    /// Bytes written, all files together.
    pub fn bytes(&self) -> u64 {
        self.written.iter().map(|(_, b)| b).sum()
    }
}

/// What frame `sample` of `scenario` shows: the vehicle at the sample, the
/// trace so far, and the overlay line (name, time, frame number).
pub fn frame_content(scenario: &Scenario, sample: &Sample, trace: &Trace) -> SceneContent {
    let last = scenario.spec.sample_count().saturating_sub(1);
    SceneContent {
        poses: vec![PoseMark {
            position: sample.state.position,
            rotation: sample.state.rotation,
            alpha: 1.0,
            label: None,
        }],
        trace: trace.points(),
        time: sample.t,
        overlay: vec![format!(
            "{}   t = {:.3} s   frame {} / {}",
            scenario.name, sample.t, sample.index, last
        )],
    }
}

/// The bounding box of the centre of mass over the whole run, up to the
/// first non-finite state if any: a first pass of the simulation (millions
/// of steps a second, so cheap).
pub fn trajectory_bounds(scenario: &Scenario) -> Bounds {
    let positions = Simulation::new(&scenario.spec)
        .map_while(Result::ok)
        .map(|sample| sample.state.position);
    Bounds::point(scenario.spec.initial.position).including(positions)
}

/// Run `scenario`, writing what `options` asks for.
pub fn run(scenario: &Scenario, options: &RunOptions) -> Result<RunReport, Error> {
    let started = Instant::now();
    let outputs = &options.outputs;
    crate::interrupt::install();

    // Everything that can be refused is refused before any work: the video
    // format and ffmpeg, the adapter and the size, the output folders.
    if let Some(path) = &outputs.video {
        crate::output::video::check(path, options.render.width, options.render.height)?;
    }
    let csv = outputs.csv.as_deref().map(CsvWriter::create).transpose()?;
    let series = outputs
        .plots
        .as_ref()
        .map(|_| TimeSeries::new(SeriesSetup::of(&scenario.name, &scenario.spec)));

    if !outputs.renders() {
        let outcome = simulate(scenario, csv, series, None, options.window);
        return finish(scenario, options, started, outcome, None);
    }

    // First pass: the bounding box of the centre of mass, for the camera.
    let bounds = trajectory_bounds(scenario);
    let renderer = Renderer::new(&options.render)?;
    if options.verbose {
        eprintln!(
            "adapter: {} ({}x MSAA)",
            renderer.adapter(),
            renderer.sample_count()
        );
    }
    let frames = outputs
        .frames
        .as_deref()
        .map(|dir| FrameWriter::create(dir, options.workers, &scenario.name))
        .transpose()?;
    let fps = f64::from(scenario.spec.fps) / options.window.every as f64;
    let video = outputs
        .video
        .as_deref()
        .map(|path| VideoSink::start(path, options.render.width, options.render.height, fps))
        .transpose()?;
    let stage = Stage::new(bounds, &scenario.spec.params, &options.render);

    let (sender, receiver) = sync_channel(SAMPLE_QUEUE);
    let window = options.window;
    let simulation = std::thread::scope(|scope| {
        let producer = scope.spawn(|| simulate(scenario, csv, series, Some(sender), window));
        let drawn = draw(scenario, options, renderer, &stage, receiver, frames, video);
        let outcome = producer
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (outcome, drawn)
    });
    let (outcome, drawn) = simulation;
    finish(scenario, options, started, outcome, Some(drawn?))
}

/// What the simulation thread hands back.
struct SimOutcome {
    stats: RunStats,
    busy: Duration,
    csv: Result<Option<(PathBuf, u64)>, OutputError>,
    series: Option<TimeSeries>,
    failure: Option<SimError>,
    interrupted: bool,
}

/// The simulation stage: steps the run, writes the CSV rows and collects
/// the plot series, and hands every sample (marked when it is drawn) to the
/// render thread. Stops at a stop signal, or when the render thread hangs up.
fn simulate(
    scenario: &Scenario,
    mut csv: Option<CsvWriter>,
    mut series: Option<TimeSeries>,
    sender: Option<SyncSender<(Sample, bool)>>,
    window: Window,
) -> SimOutcome {
    let mut busy = Duration::ZERO;
    let mut simulation = Simulation::new(&scenario.spec);
    let first = window.first_index(scenario.spec.fps);
    let mut failure = None;
    let mut csv_error = None;
    let mut interrupted = false;
    loop {
        if crate::interrupt::requested() {
            interrupted = true;
            break;
        }
        let t0 = Instant::now();
        let next = simulation.next();
        busy += t0.elapsed();
        let Some(next) = next else { break };
        let sample = match next {
            Ok(sample) => sample,
            Err(e) => {
                if let Some(series) = series.as_mut() {
                    series.end_early(&e);
                }
                failure = Some(e);
                break;
            }
        };
        if let Some(writer) = csv.as_mut()
            && let Err(e) = writer.write(&sample)
        {
            csv_error = Some(e);
            break;
        }
        if let Some(series) = series.as_mut() {
            series.push(&sample);
        }
        if let Some(sender) = &sender
            && sender
                .send((sample, window.draws(sample.index, first)))
                .is_err()
        {
            break; // the render thread stopped: its error says why
        }
    }
    drop(sender);
    // The rows written before a failure or a stop are complete: keep them.
    let csv = match (csv_error, csv) {
        (Some(e), _) => Err(e),
        (None, Some(writer)) => writer.finish().map(|path| Some(with_size(path))),
        (None, None) => Ok(None),
    };
    SimOutcome {
        stats: simulation.stats(),
        busy,
        csv,
        series,
        failure,
        interrupted,
    }
}

/// What the render thread hands back.
struct Drawn {
    /// Timings, with the frame count drawn.
    render: RenderTimings,
    write: WriteStats,
    written: Vec<(PathBuf, u64)>,
    interrupted: bool,
}

/// The render stage: keeps the trace, draws the marked samples, and hands
/// each frame to the PNG pool and the video thread.
fn draw(
    scenario: &Scenario,
    options: &RunOptions,
    mut renderer: Renderer,
    stage: &Stage,
    samples: Receiver<(Sample, bool)>,
    mut frames: Option<FrameWriter>,
    mut video: Option<VideoSink>,
) -> Result<Drawn, Error> {
    let spec = &scenario.spec;
    let planned = options.window.frame_count(spec.sample_count(), spec.fps);
    let progress = Progress::new(planned, !options.verbose);
    let mut trace = Trace::new(Trace::DEFAULT_CAPACITY);
    let mut interrupted = false;
    let mut deliver = |frame: Frame, time: f64| -> Result<(), Error> {
        if let Some(video) = video.as_mut() {
            video.send(time, frame.rgba.clone())?;
        }
        if let Some(frames) = frames.as_mut() {
            frames.write(frame.index, frame.width, frame.height, frame.rgba)?;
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
        let manifest = manifest(scenario, options, &renderer, stage, interrupted);
        let (stats, path) = frames.finish(manifest)?;
        write = stats;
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

fn manifest(
    scenario: &Scenario,
    options: &RunOptions,
    renderer: &Renderer,
    stage: &Stage,
    interrupted: bool,
) -> Manifest {
    let spec = &scenario.spec;
    let adapter = renderer.adapter();
    // The lowercase variant names, as serde wrote them before.
    let name = |debug: String| debug.to_lowercase();
    Manifest {
        scenario: scenario.name.clone(),
        description: scenario.description.clone(),
        vehicle: spec.params,
        integrator: spec.integrator.to_string(),
        step_s: spec.step(),
        duration_s: spec.duration,
        fps: spec.fps,
        start_s: options.window.start,
        every: options.window.every,
        width: options.render.width,
        height: options.render.height,
        frame_count: 0,
        interrupted,
        adapter: AdapterInfo {
            name: adapter.name.clone(),
            backend: adapter.backend.clone(),
            device_type: adapter.device_type.clone(),
            driver: adapter.driver.clone(),
        },
        msaa_samples: renderer.sample_count(),
        view: name(format!("{:?}", options.render.view)),
        camera: name(format!("{:?}", options.render.camera)),
        background: name(format!("{:?}", options.render.background)),
        drone_scale: stage.drone_scale,
        grid_spacing_m: stage.grid.spacing,
        body_axis_length_m: stage.body_axis_length,
        inertial_axis_length_m: stage.inertial_axis_length,
    }
}

/// A path with its size on disk, bytes (0 if it cannot be read).
fn with_size(path: PathBuf) -> (PathBuf, u64) {
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    (path, size)
}

/// The end of a run: the CSV's fate, the figures, the report.
fn finish(
    scenario: &Scenario,
    options: &RunOptions,
    started: Instant,
    outcome: SimOutcome,
    drawn: Option<Drawn>,
) -> Result<RunReport, Error> {
    let mut report = RunReport {
        stats: outcome.stats,
        simulate: outcome.busy,
        failure: outcome.failure,
        interrupted: outcome.interrupted,
        ..RunReport::default()
    };
    if let Some(written) = outcome.csv? {
        report.written.push(written);
    }
    if let (Some(series), Some((dir, size))) = (outcome.series, &options.outputs.plots) {
        let plotted = series.write(dir, *size)?;
        report.plots = Some(plotted);
    }
    if let Some(drawn) = drawn {
        report.frames = drawn.render.frames;
        report.render = drawn.render;
        report.write = drawn.write;
        report.written.extend(drawn.written);
        report.interrupted |= drawn.interrupted;
    }
    report.wall = started.elapsed();
    if options.verbose && options.outputs.renders() {
        print_stages(scenario, options, &report);
    }
    Ok(report)
}

fn print_stages(scenario: &Scenario, options: &RunOptions, r: &RunReport) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3 / r.frames.max(1) as f64;
    eprintln!(
        "{}: {} frames {}x{}; per frame: simulate {:.2} ms, build {:.2} ms, submit {:.2} ms, \
         read back {:.2} ms, encode {:.2} ms on {} threads (render thread waited {:.2} ms)",
        scenario.name,
        r.frames,
        options.render.width,
        options.render.height,
        ms(r.simulate),
        ms(r.render.build),
        ms(r.render.submit),
        ms(r.render.readback),
        ms(r.write.encode),
        r.write.workers,
        ms(r.write.blocked),
    );
}
