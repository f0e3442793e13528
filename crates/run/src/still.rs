//! The stroboscopic still, the run layer's part: collect the samples at
//! the poses and the path from a pass of the run (one the run makes anyway
//! where it can: [`Poses`]), hand them to the renderer's layout
//! ([`crate::render::still`], which says what the figure shows), render
//! it, and write it: a PNG drawn by the GPU, or (by the file's extension)
//! the same scene as vectors, SVG or PDF ([`crate::render::vector`]),
//! drawn on the CPU with no GPU at all.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::output::png::{Channels, Speed, write_png};
use crate::pipeline::{Sink, drive};
use crate::render::content::{
    BodyTraces, WorldTraces, cable_marks, ground_height, most_tension, push_world,
    scenario_references, surrounding_lengths, tension_scale, world_traces,
};
pub use crate::render::still::{DEFAULT_COUNT, DRONE_ALPHA, MAX_COUNT, Spread, Still};
use crate::render::still::{
    PoseSample, StillBody, StillInput, StillLoad, StillWorld, TRACE_CAPACITY, pose_indices,
};
use crate::render::{Bounds, ReadbackError, RenderError, RenderOptions, Renderer, Trace};
use crate::scenario::Scenario;
use crate::sim::WorldSample;

/// The still's default size, pixels (width, height): a full page width
/// at 300 dpi is 8 inches.
pub const DEFAULT_SIZE: (u32, u32) = (2400, 1600);

/// What a still is written as, chosen by its file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StillFormat {
    /// `.png`: pixels, drawn by the GPU.
    Png,
    /// `.svg`: vectors, text as text, sized by `--print-width`.
    Svg,
    /// `.pdf`: the SVG as a one-page PDF, the font embedded.
    Pdf,
}

impl StillFormat {
    /// The extensions a still may have, as `--help` lists them.
    pub const EXTENSIONS: &'static str = ".png, .svg or .pdf";

    /// The format of `path` by its extension (any case); `None` for any
    /// other extension, or none.
    pub fn of(path: &Path) -> Option<StillFormat> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "png" => Some(StillFormat::Png),
            "svg" => Some(StillFormat::Svg),
            "pdf" => Some(StillFormat::Pdf),
            _ => None,
        }
    }

    /// True where writing it needs a GPU adapter (the PNG only).
    pub fn needs_gpu(self) -> bool {
        self == StillFormat::Png
    }
}

/// What a still needs beyond the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct StillOptions {
    /// The file to write: `.png`, `.svg` or `.pdf` ([`StillFormat`]).
    pub path: PathBuf,
    /// Size, view, background and backend; the camera is always fit.
    pub render: RenderOptions,
    /// Poses drawn, 1 to [`MAX_COUNT`]: at t = 0, the last sample and
    /// evenly between (one pose: t = 0 only).
    pub count: usize,
    /// Print what was written to stderr.
    pub verbose: bool,
}

/// The still's part of a run, a sink of its samples: the samples at the
/// poses and the path of every body, collected as the run goes (riding a
/// pass the run makes anyway: [`crate::pipeline::run_with`]), then laid
/// out by [`Poses::layout`].
pub struct Poses<'a> {
    scenario: &'a Scenario,
    indices: Vec<u64>,
    traces: WorldTraces,
    /// Each vehicle's samples at the poses.
    poses: Vec<Vec<PoseSample>>,
    /// The first vehicle's rotor efficiencies at its poses.
    efficiency: Vec<[f64; 4]>,
    world: StillWorld,
    tension: f64,
    /// The time of the last pose kept, s.
    last_pose: Option<f64>,
}

impl<'a> Poses<'a> {
    /// The collection of `count` poses of `scenario`'s run.
    pub fn new(scenario: &'a Scenario, count: usize) -> Self {
        let world_spec = &scenario.world;
        let indices = pose_indices(scenario.spec().sample_count(), count);
        // The first drone's path in full; the other bodies' (vehicles,
        // then loads) at the frames' capacity, so that memory stays flat
        // however many there are.
        let mut traces = world_traces(world_spec, Trace::DEFAULT_CAPACITY);
        if let Some(first) = traces.first_mut() {
            *first = Trace::new(TRACE_CAPACITY);
        }
        let vehicles = world_spec.vehicles.len();
        Poses {
            scenario,
            poses: vec![Vec::with_capacity(indices.len()); vehicles],
            efficiency: Vec::with_capacity(indices.len()),
            indices,
            traces,
            world: StillWorld {
                names: world_spec.body_names().map(str::to_string).collect(),
                loads: world_spec
                    .loads
                    .iter()
                    .map(|l| StillLoad {
                        radius: l.radius,
                        ..StillLoad::default()
                    })
                    .collect(),
                ..StillWorld::default()
            },
            tension: 0.0,
            last_pose: None,
        }
    }
}

impl Sink for Poses<'_> {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        let world_spec = &self.scenario.world;
        push_world(&mut self.traces, sample);
        self.tension = most_tension(self.tension, sample);
        if self.indices.binary_search(&sample.index).is_err() {
            return ControlFlow::Continue(());
        }
        if let Some(first) = sample.vehicles.first() {
            let efficiency = first.environment.map_or([1.0; 4], |e| e.efficiency);
            self.efficiency.push(efficiency);
        }
        let vehicles = sample.vehicles.iter().enumerate();
        for (poses, (i, vehicle)) in self.poses.iter_mut().zip(vehicles) {
            poses.push(PoseSample {
                t: vehicle.t,
                position: vehicle.state.position,
                rotation: vehicle.state.rotation,
                desired_rotation: vehicle.control.map(|c| c.desired_rotation),
                saturated: vehicle.control.map_or([false; 4], |c| c.saturated),
                angular_velocity: vehicle.control.is_none().then_some(vehicle.state.body_rate),
                thrust: Some(crate::render::content::rotor_thrust(
                    &world_spec.params(i),
                    vehicle,
                )),
            });
        }
        for (load, at) in self.world.loads.iter_mut().zip(&sample.loads) {
            load.positions.push(at.position);
        }
        if !world_spec.cables.is_empty() {
            // Marked where a cable came taut since the pose before.
            let since = self.last_pose.replace(sample.t);
            let traces = &self.traces;
            self.world.cables.push(cable_marks(world_spec, sample, |c| {
                traces
                    .came_taut(c)
                    .is_some_and(|t| since.is_none_or(|before| t > before))
            }));
        }
        ControlFlow::Continue(())
    }
}

impl Poses<'_> {
    /// The still of the run collected (a whole run: one that failed or
    /// was stopped has no still): the renderer places the poses and paths.
    pub fn layout(self, options: &StillOptions) -> Result<Still, Error> {
        let scenario = self.scenario;
        let world_spec = &scenario.world;
        let spec = scenario.spec();
        let mut world = self.world;
        let mut paths = self.traces.iter().map(Trace::points);
        let first_path = paths.next().unwrap_or_default();
        let mut poses = self.poses.into_iter();
        let first_poses = poses.next().unwrap_or_default();
        for ((pose_samples, path), name) in poses.zip(paths.by_ref()).zip(&world.names[1..]) {
            world.vehicles.push(StillBody {
                name: name.clone(),
                poses: pose_samples,
                path,
            });
        }
        for (load, path) in world.loads.iter_mut().zip(paths) {
            load.path = path;
        }
        world.tension_max = tension_scale(world_spec, self.tension);
        let references = scenario_references(scenario);
        world.references = references.iter().skip(1).map(|r| r.to_vec()).collect();
        // A replay takes no step: its title says so, with the output interval.
        let (integrator, step) = match &scenario.recording {
            Some(_) => ("replayed".to_string(), 1.0 / f64::from(spec.fps)),
            None => (spec.integrator.to_string(), spec.step()),
        };
        let input = StillInput {
            name: &scenario.name,
            description: &scenario.description,
            integrator: &integrator,
            step,
            params: &spec.params,
            initial_position: spec.initial.position,
            poses: &first_poses,
            path: &first_path,
            reference: references.first().map_or(&[][..], |r| &r[..]),
            world: &world,
        };
        let mut still = crate::render::still::layout(&input, &options.render)?;
        // Honest scale: the drone within a quarter of the lengths round it.
        let path =
            Bounds::point(spec.initial.position).including(first_path.iter().map(|p| p.position));
        still
            .stage
            .limit_drone_scale(surrounding_lengths(world_spec, &path));
        if let Some(height) = ground_height(world_spec) {
            still.set_ground(height)?;
        }
        still.set_efficiency(
            &self.efficiency,
            "a rotor crossed out: failed there; its disc part filled, rim dashed: degraded",
        )?;
        Ok(still)
    }
}

/// Lay out the still of `scenario`: simulate the run once, keep the
/// samples at the poses and the paths of every body, and let the renderer
/// place them; an error where the run fails or is stopped.
pub fn layout(scenario: &Scenario, options: &StillOptions) -> Result<Still, Error> {
    let mut poses = Poses::new(scenario, options.count);
    let end = drive(
        scenario.simulation(),
        &mut [&mut poses],
        crate::stop::flag(),
    );
    if let Some(failure) = end.failure {
        return Err(failure.into());
    }
    if end.interrupted {
        return Err(Error::Interrupted {
            frames: 0,
            untouched: Vec::new(),
        });
    }
    poses.layout(options)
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

/// Lay out, render and write the still of `scenario`, as its path's
/// extension says (a PNG where it says nothing known).
pub fn render_still(scenario: &Scenario, options: &StillOptions) -> Result<StillReport, Error> {
    write_still(scenario, options, layout(scenario, options)?)
}

/// Render and write `still`, laid out from `scenario`'s run, as its path's
/// extension says (a PNG where it says nothing known), with its caption.
pub fn write_still(
    scenario: &Scenario,
    options: &StillOptions,
    still: Still,
) -> Result<StillReport, Error> {
    let format = StillFormat::of(&options.path).unwrap_or(StillFormat::Png);
    let report = match format {
        StillFormat::Png => write_png_still(&still, options)?,
        StillFormat::Svg | StillFormat::Pdf => {
            let picture = crate::render::vector::picture(
                &still.stage,
                &still.content,
                options.render.print_width,
            )?;
            let path = &options.path;
            if format == StillFormat::Svg {
                crate::output::vector::write_svg(path, &picture.svg)?;
            } else {
                crate::output::vector::write_pdf(path, &picture.svg)?;
            }
            StillReport {
                path: path.clone(),
                poses: still.content.poses.len(),
                size: (still.stage.width, still.stage.height),
            }
        }
    };
    // The caption beside it: FILE.caption.txt for FILE.png (or .svg, .pdf).
    let path = &options.path;
    if path.as_os_str() != crate::output::atomic::STDOUT {
        let caption = still.stage.caption(&scenario.description, &still.content);
        crate::output::manifest::write_caption(&caption_path(path), &caption)?;
    }
    if options.verbose {
        crate::note!(
            "still: wrote {} ({}x{}, {} poses{})",
            report.path.display(),
            report.size.0,
            report.size.1,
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

/// Render `still` on the GPU and write it as a PNG.
fn write_png_still(still: &Still, options: &StillOptions) -> Result<StillReport, Error> {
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
    Ok(StillReport {
        path: path.clone(),
        poses: still.content.poses.len(),
        size: (frame.width, frame.height),
    })
}

/// The caption file of the still `path`: `FILE.caption.txt` for
/// `FILE.png`, `FILE.svg` or `FILE.pdf`.
pub fn caption_path(path: &std::path::Path) -> PathBuf {
    path.with_extension("caption.txt")
}
