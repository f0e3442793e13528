//! The frames of a run handed to a caller, one by one, for callers that are
//! not the command line (the Python package): the same camera, stage and
//! frame content as [`super::run`], so the same pixels, but simulated and
//! drawn on the calling thread, stopped by a flag the caller owns (no
//! signal handler is installed), and with the optional PNG folder written
//! as `--frames` writes it.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use super::content::{push_world, world_traces};
use super::draw::manifest;
use super::{FrameSelection, Plan, RunOptions, frame_content_with, framed_stage};
use crate::error::Error;
use crate::output::frames::FrameWriter;
use crate::render::{Frame, RenderOptions, Renderer, Trace};
use crate::scenario::Scenario;
use crate::sim::SimError;

/// What a capture did.
#[derive(Debug, Default)]
pub struct Captured {
    /// Frames handed over.
    pub frames: u64,
    /// Set when the stop flag ended it early.
    pub interrupted: bool,
    /// Set when the state became non-finite; the frames before it were
    /// handed over.
    pub failure: Option<SimError>,
}

/// Frames of `scenario`: every sample `selection` draws, rendered with
/// `render`, handed to `each` with its simulated time, s, in order; and
/// written as PNGs with a manifest into `frames` where given (refused
/// before any work when its disk cannot hold them). `stop` set (by another
/// thread) ends it at the next sample, with what was handed over kept.
pub fn capture(
    scenario: &Scenario,
    render: &RenderOptions,
    selection: FrameSelection,
    frames: Option<&Path>,
    stop: &'static AtomicBool,
    mut each: impl FnMut(&Frame, f64) -> Result<(), Error>,
) -> Result<Captured, Error> {
    let spec = scenario.spec();
    let planned = selection.frame_count(spec.sample_count(), spec.fps);
    Plan::new(planned, render.width, render.height).check_before_start(frames, false)?;
    let Some(stage) = framed_stage(scenario, render, stop) else {
        return Ok(Captured {
            interrupted: true,
            ..Captured::default()
        });
    };
    let mut renderer = Renderer::new(render)?;
    let workers = super::default_workers();
    let mut writer = frames
        .map(|dir| FrameWriter::create(dir, workers, &scenario.name))
        .transpose()?;

    let mut traces = world_traces(&scenario.world, Trace::DEFAULT_CAPACITY);
    let references = super::scenario_references(scenario);
    let mut captured = Captured::default();
    let mut deliver = |frame: Frame, time: f64, captured: &mut Captured| -> Result<(), Error> {
        each(&frame, time)?;
        if let Some(writer) = writer.as_mut() {
            writer.write(frame.index, frame.width, frame.height, frame.rgba)?;
        }
        captured.frames += 1;
        Ok(())
    };
    // Times of the frames in flight in the renderer's read-back ring.
    let mut times = std::collections::VecDeque::new();
    let first = selection.first_index(spec.fps);
    let mut simulation = scenario.simulation().with_stop(stop);
    let mut watch = super::flight::FlightWatch::default();
    for next in simulation.by_ref() {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let sample = match next {
            Ok(sample) => sample,
            Err(e) => {
                captured.failure = Some(e);
                break;
            }
        };
        push_world(&mut traces, &sample);
        watch.push(&sample);
        if !selection.draws(sample.index, first) {
            continue;
        }
        times.push_back(sample.t);
        let content = frame_content_with(scenario, &sample, &traces, &references);
        if let Some(frame) = renderer.render(&stage, &content)? {
            let time = times.pop_front().unwrap_or(sample.t);
            deliver(frame, time, &mut captured)?;
        }
    }
    captured.interrupted = simulation.stats().stopped || stop.load(Ordering::Relaxed);
    for frame in renderer.finish()? {
        let time = times.pop_front().unwrap_or_default();
        deliver(frame, time, &mut captured)?;
    }
    if let Some(writer) = writer {
        let options = RunOptions {
            outputs: super::Outputs {
                frames: frames.map(Path::to_path_buf),
                ..super::Outputs::default()
            },
            selection,
            render: *render,
            workers,
            verbose: false,
        };
        let lost = watch.lost(&scenario.world.vehicle_names());
        let manifest = manifest(
            scenario,
            &options,
            &renderer,
            &stage,
            captured.interrupted,
            lost,
        );
        writer.finish(manifest)?;
    }
    Ok(captured)
}
