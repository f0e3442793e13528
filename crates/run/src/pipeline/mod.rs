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
//! box for the camera. Every pass is one [`drive`] of the simulation into
//! its [`Sink`]s, and what needs the samples once (the still's poses)
//! rides a pass the run makes anyway. Data flows one way; each stage only
//! reads what the one before it hands over (world samples, then RGBA
//! frames).

mod capture;
mod draw;
mod drive;
pub mod flight;
mod options;
mod plan;
mod simulate;

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::time::Instant;

pub use capture::{Captured, capture};
pub use drive::{End, Sink, drive};
pub use options::{
    FrameSelection, NoSamples, Outputs, RunOptions, RunReport, StartOutside, default_workers,
};
pub use plan::Plan;
pub use simulate::CsvSink;

use crate::error::Error;
use crate::output::csv::CsvWriter;
use crate::output::frames::FrameWriter;
use crate::output::plots::{SeriesSetup, TimeSeries};
use crate::output::video::VideoSink;
use crate::render::content::scenario_references;
use crate::render::{Bounds, RenderOptions, Renderer, Stage};
use crate::scenario::Scenario;
use crate::sim::WorldSample;
use draw::{Drawn, draw_run};
use simulate::{SimOutcome, simulate};

/// Samples in flight between the simulation and the render thread. A
/// world sample is under a kilobyte a vehicle (so under 256 KB for the
/// most vehicles a world may have, 256), which bounds memory at 64 MB for
/// the largest world and well under 1 MB for one drone, while letting the
/// simulation run ahead of a slow frame.
const SAMPLE_QUEUE: usize = 256;

/// The bounding box of the centre of mass over the whole run, up to the
/// first non-finite state if any (a first pass of the simulation, millions
/// of steps a second, so cheap), and of the reference path, so that the
/// camera keeps it in view.
pub fn trajectory_bounds(scenario: &Scenario) -> Bounds {
    world_extent(scenario).0
}

/// [`trajectory_bounds`], with the largest cable tension of the run, N
/// (0 without cables): what the stage of a world's pictures needs
/// ([`dress_stage`]).
pub fn world_extent(scenario: &Scenario) -> (Bounds, f64) {
    static NEVER: AtomicBool = AtomicBool::new(false);
    let (bounds, tension, _, _) = extent(scenario, &mut [], &NEVER).expect("never stopped");
    (bounds, tension)
}

/// The stage of `scenario`'s frames, laid out as [`run`] lays it out
/// (a first pass of the simulation, then the world's dressing): what a
/// test measures the frames' framing, legend and labels on.
pub fn frame_stage(scenario: &Scenario, render: &RenderOptions) -> Stage {
    static NEVER: AtomicBool = AtomicBool::new(false);
    let (stage, _) = framed_stage(scenario, render, &mut [], &NEVER).expect("never stopped");
    stage
}

/// The extent of `scenario`'s run, from a pass of its simulation up to
/// the first non-finite state if any, which `riders` ride: the bounding
/// box of every body's positions from the start, of the slack cables'
/// hanging curves and of the finite points of each vehicle's reference
/// path; the largest cable tension, N (0 without cables); the least
/// distance from the origin to a vehicle or a reference point, m (where
/// the inertial triad would sit under a drone, [`Stage::origin_gap`]).
/// `None` where `stop` was seen set during the pass.
fn extent(
    scenario: &Scenario,
    riders: &mut [&mut dyn Sink],
    stop: &'static AtomicBool,
) -> Option<(Bounds, f64, f64, End)> {
    let mut bounds = Bounds::point(scenario.spec().initial.position);
    let mut tension = 0.0;
    let mut gap = f64::INFINITY;
    let mut measure = |sample: &WorldSample| {
        for v in &sample.vehicles {
            gap = gap.min(v.state.position.norm());
        }
        let vehicles = sample.vehicles.iter().map(|v| v.state.position);
        bounds = bounds
            .including(vehicles)
            .including(sample.loads.iter().map(|l| l.position))
            .including(crate::render::content::cable_points(
                &scenario.world,
                sample,
            ));
        tension = crate::render::content::most_tension(tension, sample);
        ControlFlow::Continue(())
    };
    let mut sinks: Vec<&mut dyn Sink> = vec![&mut measure];
    sinks.extend(riders.iter_mut().map(|r| &mut **r as &mut dyn Sink));
    let end = drive(scenario.simulation(), &mut sinks, stop);
    if end.interrupted {
        return None;
    }
    for reference in scenario_references(scenario) {
        let wanted = reference
            .iter()
            .map(|p| p.position)
            .filter(|p| p.iter().all(|v| v.is_finite()));
        for p in wanted.clone() {
            gap = gap.min(p.norm());
        }
        bounds = bounds.including(wanted);
    }
    Some((bounds, tension, gap, end))
}

/// The stage of `scenario`'s frames, from a first pass of its simulation
/// for the camera's bounds and the largest cable tension, which `riders`
/// ride; `None` where `stop` was seen set during the pass.
fn framed_stage(
    scenario: &Scenario,
    render: &RenderOptions,
    riders: &mut [&mut dyn Sink],
    stop: &'static AtomicBool,
) -> Option<(Stage, End)> {
    let (bounds, tension, gap, end) = extent(scenario, riders, stop)?;
    let spec = scenario.spec();
    let mut stage = Stage::new(bounds, &spec.params, render);
    stage.origin_gap = gap;
    stage.closed_loop = spec.controller.is_some();
    crate::render::content::dress_stage(&mut stage, scenario, tension);
    Some((stage, end))
}

/// Run `scenario`, writing what `options` asks for.
pub fn run(scenario: &Scenario, options: &RunOptions) -> Result<RunReport, Error> {
    run_with(scenario, options, &mut [])
}

/// [`run`], with `riders` (the still's poses) handed every sample of the
/// run once: in the first pass where the run draws, else in its only one,
/// so that they cost no pass of their own.
pub fn run_with(
    scenario: &Scenario,
    options: &RunOptions,
    riders: &mut [&mut dyn Sink],
) -> Result<RunReport, Error> {
    let started = Instant::now();
    let outputs = &options.outputs;
    crate::stop::install();

    // Everything that can be refused is refused before any work: the video
    // format and ffmpeg, the adapter and the size, the output folders.
    if let Some(path) = &outputs.video {
        crate::output::video::check(path, options.render.width, options.render.height)?;
    }
    let spec = scenario.spec();
    if outputs.renders() {
        // Before any file is opened: a run too large for its disk is
        // refused, a very large one says what it will write.
        Plan::new(
            options.selection.frame_count(spec.sample_count(), spec.fps),
            options.render.width,
            options.render.height,
        )
        .check_before_start(outputs.frames.as_deref(), options.verbose)?;
    }
    let csv = outputs
        .csv
        .as_deref()
        .map(|path| CsvWriter::for_scenario(path, scenario))
        .transpose()?;
    let series = outputs
        .plots
        .as_ref()
        .map(|_| TimeSeries::new(SeriesSetup::of_world(&scenario.name, &scenario.world)));

    if !outputs.renders() {
        let outcome = simulate(scenario, csv, series, None, riders);
        return finish(scenario, options, started, outcome, None);
    }

    // First pass: the bounding box of the centre of mass, for the camera.
    // A stop here ends the run before any output folder is touched.
    let Some((stage, first)) = framed_stage(scenario, &options.render, riders, crate::stop::flag())
    else {
        return Err(Error::Interrupted {
            frames: 0,
            untouched: Vec::new(),
        });
    };
    let renderer = Renderer::new(&options.render)?;
    if options.verbose {
        crate::note!(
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
    let fps = f64::from(scenario.spec().fps) / options.selection.every as f64;
    let video = outputs
        .video
        .as_deref()
        .map(|path| VideoSink::start(path, options.render.width, options.render.height, fps))
        .transpose()?;

    let (sender, receiver) = sync_channel(SAMPLE_QUEUE);
    let simulation = std::thread::scope(|scope| {
        let producer = scope.spawn(|| simulate(scenario, csv, series, Some(sender), &mut []));
        let drawn = draw_run(scenario, options, renderer, &stage, receiver, frames, video);
        let outcome = producer
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (outcome, drawn)
    });
    let (outcome, drawn) = simulation;
    let mut report = finish(scenario, options, started, outcome, Some(drawn?))?;
    report.simulated_samples += first.samples;
    Ok(report)
}

/// The render thread's feed: every sample, drawn or not (the traces need
/// them all). A render thread that hung up ends the run: its error says
/// why.
impl Sink for SyncSender<WorldSample> {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        match self.send(sample.clone()) {
            Ok(()) => ControlFlow::Continue(()),
            Err(_) => ControlFlow::Break(()),
        }
    }
}

/// A path with its size on disk, bytes (0 if it cannot be read).
fn with_size(path: PathBuf) -> (PathBuf, u64) {
    // Standard output has no size to look up (a file named `-` is not it).
    let stdout = path.as_os_str() == crate::output::atomic::STDOUT;
    let size = match std::fs::metadata(&path) {
        Ok(meta) if !stdout && meta.is_file() => meta.len(),
        _ => 0,
    };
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
    let end = outcome.end;
    let mut report = RunReport {
        stats: end.stats,
        vehicle_stats: end.vehicle_stats,
        world_stats: (!scenario.world.cables.is_empty()).then_some(end.world_stats),
        simulate: end.busy,
        simulated_samples: end.samples,
        failure: end.failure,
        interrupted: end.interrupted,
        ..RunReport::default()
    };
    if let Some(written) = outcome.csv? {
        report.written.push(written);
    }
    report.untouched.extend(outcome.csv_untouched);
    report.flights = outcome.watch.flights().to_vec();
    report.lost = outcome.watch.lost(&scenario.world.vehicle_names());
    if let (Some(series), Some((dir, size))) = (outcome.series, &options.outputs.plots) {
        let plotted = series.write(dir, *size)?;
        report.plots = Some(plotted);
    }
    if let Some(drawn) = drawn {
        report.frames = drawn.render.frames;
        report.render = drawn.render;
        report.write = drawn.write;
        report.written.extend(drawn.written);
        report.untouched.extend(drawn.untouched);
        report.interrupted |= drawn.interrupted;
    }
    report.wall = started.elapsed();
    Ok(report)
}
