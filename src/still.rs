//! The stroboscopic still, the run layer's part: simulate the run once,
//! hand the samples at the poses and the path to the renderer's layout
//! ([`crate::render::still`], which says what the figure shows), render
//! it, and write the PNG.

use std::path::PathBuf;

use crate::error::Error;
use crate::output::png::{Channels, Speed, write_png};
pub use crate::render::still::{DEFAULT_COUNT, DRONE_ALPHA, MAX_COUNT, Spread, Still, TEXT_SCALE};
use crate::render::still::{PoseSample, StillInput, TRACE_CAPACITY, pose_indices};
use crate::render::{ReadbackError, RenderError, RenderOptions, Renderer, Trace, TracePoint};
use crate::scenario::Scenario;
use crate::sim::WorldSimulation;

/// The still's default size, pixels (width, height): a full page width
/// at 300 dpi is 8 inches.
pub const DEFAULT_SIZE: (u32, u32) = (2400, 1600);

/// What a still needs beyond the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct StillOptions {
    /// The PNG to write.
    pub path: PathBuf,
    /// Size, view, background and backend; the camera is always fit.
    pub render: RenderOptions,
    /// Poses drawn, 1 to [`MAX_COUNT`]: at t = 0, the last sample and
    /// evenly between (one pose: t = 0 only).
    pub count: usize,
    /// Print what was written to stderr.
    pub verbose: bool,
}

/// Lay out the still of `scenario`: simulate the run once, keep the
/// samples at the poses and the path, and let the renderer place them.
pub fn layout(scenario: &Scenario, options: &StillOptions) -> Result<Still, Error> {
    let spec = scenario.spec();
    let indices = pose_indices(spec.sample_count(), options.count);
    let mut trace = Trace::new(TRACE_CAPACITY);
    let mut poses = Vec::with_capacity(indices.len());
    let mut simulation = WorldSimulation::new(&scenario.world).with_stop(crate::interrupt::flag());
    for world in simulation.by_ref() {
        let world = world?;
        let sample = world.first();
        trace.push(TracePoint {
            t: sample.t,
            position: sample.state.position,
        });
        if indices.binary_search(&sample.index).is_ok() {
            poses.push(PoseSample {
                t: sample.t,
                position: sample.state.position,
                rotation: sample.state.rotation,
                desired_rotation: sample.control.map(|c| c.desired_rotation),
                saturated: sample.control.map_or([false; 4], |c| c.saturated),
            });
        }
    }
    if simulation.stats().stopped {
        return Err(Error::Interrupted { frames: 0 });
    }
    let integrator = spec.integrator.to_string();
    let input = StillInput {
        name: &scenario.name,
        description: &scenario.description,
        integrator: &integrator,
        step: spec.step(),
        params: &spec.params,
        initial_position: spec.initial.position,
        poses: &poses,
        path: &trace.points(),
        reference: &crate::pipeline::reference_path(spec),
    };
    Ok(crate::render::still::layout(&input, &options.render)?)
}

/// What a written still holds.
#[derive(Debug, Clone, PartialEq)]
pub struct StillReport {
    /// The file written.
    pub path: PathBuf,
    /// Poses drawn.
    pub poses: usize,
    /// Width and height, pixels.
    pub size: (u32, u32),
}

/// Lay out, render and write the still of `scenario`.
pub fn render_still(scenario: &Scenario, options: &StillOptions) -> Result<StillReport, Error> {
    let still = layout(scenario, options)?;
    let mut renderer = Renderer::new(&options.render)?;
    let mut frames: Vec<_> = renderer
        .render(&still.stage, &still.content)?
        .into_iter()
        .collect();
    frames.extend(renderer.finish()?);
    let frame = frames.pop().ok_or(RenderError::Readback {
        frame: 0,
        source: ReadbackError::Missing,
    })?;
    // Every pixel is opaque: write RGB, a quarter smaller.
    let rgb: Vec<u8> = frame
        .rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let path = &options.path;
    write_png(
        path,
        frame.width,
        frame.height,
        &rgb,
        Channels::Rgb,
        Speed::Best,
    )?;
    let report = StillReport {
        path: path.clone(),
        poses: still.content.poses.len(),
        size: (frame.width, frame.height),
    };
    if options.verbose {
        crate::note!(
            "still: wrote {} ({}x{}, {} poses{})",
            path.display(),
            frame.width,
            frame.height,
            report.poses,
            if still.spread.is_some() {
                ", moved apart in time"
            } else {
                ""
            }
        );
    }
    Ok(report)
}
