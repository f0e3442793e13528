//! The frames run: a first pass of the simulation for the trajectory's
//! bounding box, then simulation -> renderer -> PNG writer, and the
//! manifest. Data flows one way; each stage only reads what the one
//! before it hands over (plain `Copy` samples, then RGBA frames).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::cli::{Args, Error};
use crate::output::csv::CsvWriter;
use crate::output::frames::{FrameWriter, WriteStats};
use crate::output::{AtomicFile, OutputError};
use crate::progress::Progress;
use crate::render::{
    AdapterSummary, Bounds, PoseMark, RenderOptions, RenderTimings, Renderer, SceneContent, Stage,
    Trace, TracePoint,
};
use crate::scenario::Scenario;
use crate::sim::{Sample, SimError, Simulation};

/// What a frames run needs beyond the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct FramesOptions {
    /// Folder the frames and manifest go to.
    pub dir: PathBuf,
    /// Size, view, camera, background and backend.
    pub render: RenderOptions,
    /// Also write the trajectory CSV here.
    pub csv: Option<PathBuf>,
    /// Encoder threads. Default: one per core.
    pub workers: usize,
    /// Print the adapter and the summary to stderr.
    pub verbose: bool,
}

impl FramesOptions {
    /// Options from the command line.
    pub fn from_args(args: &Args, dir: &Path) -> FramesOptions {
        FramesOptions {
            dir: dir.to_path_buf(),
            render: RenderOptions {
                width: args.size.width,
                height: args.size.height,
                view: args.view,
                camera: args.camera,
                background: args.background,
                backend: args.backend,
                msaa: args.msaa,
            },
            // The command line writes its CSV in the simulation pass.
            csv: None,
            workers: default_workers(),
            verbose: !args.quiet,
        }
    }
}

/// One encoder thread per core.
pub fn default_workers() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Where a frames run spent its time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FramesReport {
    /// Frames written.
    pub frames: u64,
    /// Wall time of the whole run, from the first pass to the manifest.
    pub wall: Duration,
    /// Both simulation passes.
    pub simulate: Duration,
    /// Renderer: geometry build, submit and read-back.
    pub render: RenderTimings,
    /// Encoder threads: encoding and writing, and the producer's waits.
    pub write: WriteStats,
    /// True when a stop signal ended the run early.
    pub interrupted: bool,
}

impl FramesReport {
    /// Frames per second of wall time, end to end.
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.wall.as_secs_f64().max(1e-9)
    }
}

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
    width: u32,
    height: u32,
    frame_count: u64,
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

/// The bounding box of the centre of mass over the whole run: a first
/// pass of the simulation (millions of steps a second, so cheap).
pub fn trajectory_bounds(scenario: &Scenario) -> Result<Bounds, SimError> {
    let mut bounds = Bounds::point(scenario.spec.initial.position);
    for sample in Simulation::new(&scenario.spec) {
        bounds.include(sample?.state.position);
    }
    Ok(bounds)
}

/// Render `scenario` to PNG frames as `options` says.
pub fn render_frames(scenario: &Scenario, options: &FramesOptions) -> Result<FramesReport, Error> {
    let started = Instant::now();
    let spec = &scenario.spec;

    // First pass: the bounding box of the centre of mass, for the camera.
    let bounds = trajectory_bounds(scenario)?;
    let mut simulate = started.elapsed();

    let mut renderer = Renderer::new(&options.render)?;
    if options.verbose {
        eprintln!(
            "adapter: {} ({}x MSAA)",
            renderer.adapter(),
            renderer.sample_count()
        );
    }
    let stage = Stage::new(bounds, &spec.params, &options.render);
    let mut writer = FrameWriter::create(&options.dir, options.workers)?;
    let mut csv = options.csv.as_deref().map(CsvWriter::create).transpose()?;

    let mut trace = Trace::new(Trace::DEFAULT_CAPACITY);
    let mut simulation = Simulation::new(spec);
    crate::interrupt::install();
    let progress = Progress::new(spec.sample_count(), !options.verbose);
    let mut interrupted = false;
    loop {
        if crate::interrupt::requested() {
            interrupted = true;
            break;
        }
        let t0 = Instant::now();
        let next = simulation.next();
        simulate += t0.elapsed();
        let Some(sample) = next else { break };
        let sample = sample?;
        if let Some(csv) = csv.as_mut() {
            csv.write(&sample)?;
        }
        trace.push(TracePoint {
            t: sample.t,
            position: sample.state.position,
        });
        let content = frame_content(scenario, &sample, &trace);
        if let Some(frame) = renderer.render(&stage, &content)? {
            writer.write(frame)?;
            progress.inc();
        }
    }
    for frame in renderer.finish()? {
        writer.write(frame)?;
        progress.inc();
    }
    let write = writer.finish()?;
    progress.finish();
    if let Some(csv) = csv {
        csv.finish()?;
    }

    let manifest = Manifest {
        quadframe_version: env!("CARGO_PKG_VERSION"),
        scenario: &scenario.name,
        description: &scenario.description,
        vehicle: &spec.params,
        integrator: spec.integrator.to_string(),
        step_s: spec.step(),
        duration_s: spec.duration,
        fps: spec.fps,
        width: options.render.width,
        height: options.render.height,
        frame_count: write.frames,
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
    };
    let path = options.dir.join("manifest.json");
    let mut file = AtomicFile::create(&path)?;
    serde_json::to_writer_pretty(&mut file, &manifest)
        .map_err(|e| OutputError::new(&path, std::io::Error::other(e)))?;
    file.commit()?;

    let report = FramesReport {
        frames: write.frames,
        wall: started.elapsed(),
        simulate,
        render: renderer.timings(),
        write,
        interrupted,
    };
    if options.verbose {
        print_report(scenario, options, &report);
    }
    Ok(report)
}

fn print_report(scenario: &Scenario, options: &FramesOptions, r: &FramesReport) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3 / r.frames.max(1) as f64;
    eprintln!(
        "{}: {} frames {}x{} in {:.2} s = {:.1} fps; per frame: simulate {:.2} ms, build {:.2} ms, \
         submit {:.2} ms, read back {:.2} ms, encode {:.2} ms on {} threads (producer waited {:.2} ms)",
        scenario.name,
        r.frames,
        options.render.width,
        options.render.height,
        r.wall.as_secs_f64(),
        r.fps(),
        ms(r.simulate),
        ms(r.render.build),
        ms(r.render.submit),
        ms(r.render.readback),
        ms(r.write.encode),
        r.write.workers,
        ms(r.write.blocked),
    );
    eprintln!(
        "wrote {} frames and manifest.json to {}",
        r.frames,
        options.dir.display()
    );
}
