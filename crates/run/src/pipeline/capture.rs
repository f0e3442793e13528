//! The frames of a run handed to a caller, one by one, for callers that are
//! not the command line (the Python package): the same camera, stage and
//! frame content as [`super::run`], so the same pixels, but drawn on the
//! calling thread (the simulation runs beside it), stopped by a flag the
//! caller owns (no signal handler is installed), and with the optional PNG
//! folder written as `--frames` writes it.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::sync_channel;

use super::draw::{draw, manifest};
use super::drive::drive;
use super::{FrameSelection, Plan, SAMPLE_QUEUE, framed_stage};
use crate::error::Error;
use crate::output::frames::FrameWriter;
use crate::render::{Frame, RenderOptions, Renderer};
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
    let Some((stage, _)) = framed_stage(scenario, render, &mut [], stop) else {
        return Ok(Captured {
            interrupted: true,
            ..Captured::default()
        });
    };
    let renderer = Renderer::new(render)?;
    let workers = super::default_workers();
    let mut writer = frames
        .map(|dir| FrameWriter::create(dir, workers, &scenario.name))
        .transpose()?;

    let mut captured = Captured::default();
    let deliver = |frame: Frame, time: f64| -> Result<(), Error> {
        each(&frame, time)?;
        if let Some(writer) = writer.as_mut() {
            writer.write(frame.index, frame.width, frame.height, frame.rgba)?;
        }
        captured.frames += 1;
        Ok(())
    };
    let (sender, receiver) = sync_channel(SAMPLE_QUEUE);
    let (end, drawn) = std::thread::scope(|scope| {
        let producer = scope.spawn(move || {
            let mut feed = sender;
            drive(scenario.simulation(), &mut [&mut feed], stop)
        });
        let drawn = draw(
            scenario, selection, renderer, &stage, receiver, stop, deliver,
        );
        let end = producer
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (end, drawn)
    });
    let (renderer, watch, interrupted) = drawn?;
    captured.failure = end.failure;
    captured.interrupted = end.interrupted || interrupted;
    if let Some(writer) = writer {
        let lost = watch.lost(&scenario.world.vehicle_names());
        let manifest = manifest(
            scenario,
            render,
            selection,
            &renderer,
            &stage,
            captured.interrupted,
            lost,
        );
        writer.finish(manifest)?;
    }
    Ok(captured)
}
