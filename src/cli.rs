//! The command line: flags, and the run that wires scenario, simulation and
//! outputs together.

use std::io::Write;
use std::path::PathBuf;

use clap::Parser;

use crate::error::Error;
use crate::output::plots::{self, PlotReport, PlotSize};
use crate::pipeline::{self, Outputs, RunOptions, RunReport, Window};
use crate::render::{Backend, Background, CameraMode, RenderOptions, View};
use crate::scenario::{Origin, Overrides, Scenario, ScenarioError};
use crate::sim::Integrator;
use crate::sim::run::RunStats;

/// Simulate a quadrotor from first principles and write what it does.
#[derive(Debug, Parser)]
#[command(name = "quadframe", version, about, long_about = None)]
pub struct Args {
    /// Scenario to run: a built-in name (see --list-scenarios) or a path to
    /// a scenario .toml file (format in docs/scenario-format.md).
    #[arg(
        long,
        short = 's',
        value_name = "NAME|FILE",
        required_unless_present = "list_scenarios"
    )]
    pub scenario: Option<String>,

    /// List the built-in scenarios with a line on each, then exit.
    #[arg(long)]
    pub list_scenarios: bool,

    /// Write the trajectory to FILE as CSV, one row per output sample:
    /// t,x,y,z,vx,vy,vz,wx,wy,wz,r11..r33 (s, m NED, m/s NED, rad/s body,
    /// R body-to-inertial row by row). Default: no CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,

    /// Simulated span, seconds. Default: the scenario's `duration`.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,

    /// Largest integration step, seconds; shrunk so that a whole number of
    /// steps fits in one output interval. Default: the scenario's `dt`
    /// (0.001 s where it gives none).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt: Option<f64>,

    /// Output samples per second of simulated time. Default: the
    /// scenario's `fps` (60 where it gives none).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub fps: Option<i64>,

    /// Integration scheme: rkmk4 (4th order), lie-euler (the report's, 1st
    /// order) or lgvi (variational, 2nd order, keeps momentum). Default: the
    /// scenario's `integrator` (rkmk4 where it gives none).
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<Integrator>,

    /// Render the run as PNG frames into DIR (created if missing): one
    /// frame per output sample, DIR/frame_000000.png ..., and
    /// DIR/manifest.json. Earlier frames in DIR are removed first; nothing
    /// else there is touched. Default: with no output flag at all
    /// (--frames, --video, --still, --csv, --plots, --compare-integrators), frames
    /// go to out/<scenario name>/.
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,

    /// Render the run as a video FILE: .mp4 (H.264, yuv420p; needs ffmpeg),
    /// .webm (VP9; needs ffmpeg) or .gif (written in pure Rust, at most 50
    /// frames per second: faster runs keep one frame in ceil(fps/50) for
    /// the GIF, so 60 fps gives a 30 fps GIF). Plays at
    /// the scenario's fps divided by --every, so in real time. May be given
    /// with --frames: both come from the same pixels. Default: no video.
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,

    /// Draw frames from this simulated time on, seconds (the run is still
    /// simulated from 0, and the trace includes the path before it).
    /// Default: 0.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub start: Option<f64>,

    /// End the run at this simulated time, seconds: simulation, frames,
    /// video, CSV and figures all stop there. Default: the scenario's
    /// duration.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub end: Option<f64>,

    /// Draw every Nth output sample only (the trace still uses them all).
    /// Default: 1.
    #[arg(long, value_name = "N", default_value_t = 1, hide_default_value = true, value_parser = clap::value_parser!(u64).range(1..))]
    pub every: u64,

    /// Camera: fit (fixed, frames the whole run) or follow (centred on the
    /// vehicle). Default: fit.
    #[arg(
        long,
        value_name = "MODE",
        default_value = "fit",
        hide_default_value = true
    )]
    pub camera: CameraMode,

    /// View direction: iso (from south-west, above), front (from the
    /// south), side (from the east) or top (from above, north up).
    /// Default: iso.
    #[arg(
        long,
        value_name = "VIEW",
        default_value = "iso",
        hide_default_value = true
    )]
    pub view: View,

    /// Frame size, pixels, as WIDTHxHEIGHT. Default: 1280x720.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size, hide_default_value = true)]
    pub size: Size,

    /// Background: light (suits printed reports) or dark. Default: light.
    #[arg(
        long,
        value_name = "SHADE",
        default_value = "light",
        hide_default_value = true
    )]
    pub background: Background,

    /// Graphics API: auto (a GPU first, else a CPU rasteriser; honours
    /// WGPU_BACKEND), vulkan or gl. Default: auto.
    #[arg(
        long,
        value_name = "API",
        default_value = "auto",
        hide_default_value = true
    )]
    pub backend: Backend,

    /// MSAA samples per pixel: 1 or 4. Default: 4 on a GPU, 1 on a CPU
    /// rasteriser (lines and text are anti-aliased by their shaders anyway).
    #[arg(long, value_name = "N", value_parser = parse_msaa)]
    pub msaa: Option<u32>,

    /// Write time-series figures into DIR (created if missing), each as
    /// PNG and SVG: position.*, velocity.*, body-rate.*, attitude.* (ZYX
    /// roll/pitch/yaw, deg), rotors.*, orthogonality.* (|R^T R - I|, log)
    /// and, where the run is torque-free and spinning, drift.* (relative
    /// energy and angular-momentum drift, log). See docs/plots.md.
    /// Default: no figures.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,

    /// Also run the scenario with every integrator at the same step and
    /// write integrator-comparison.png/.svg: attitude error (rad) and
    /// position error (m) against time, log axes, measured against the
    /// exact solution where the scenario has one, else against rkmk4 at a
    /// 16 times smaller step. Written into the --plots DIR, or
    /// out/<scenario>/ when --plots is not given.
    #[arg(long)]
    pub compare_integrators: bool,

    /// Size of every figure, WIDTHxHEIGHT in pixels (the SVGs use the same
    /// units), each side 240 to 8000.
    #[arg(long, value_name = "WxH", default_value_t = PlotSize::DEFAULT)]
    pub plot_size: PlotSize,

    /// Write one large picture of the whole run to FILE.png: the
    /// centre-of-mass path, the body triad and a faint drone at
    /// --still-count evenly spaced times with their times beside them, the
    /// inertial triad, the grid, a title and a legend (see
    /// docs/rendering.md). Uses --view, --background and --backend; its
    /// size is --still-size. Default: no still.
    #[arg(long, value_name = "FILE.png", value_parser = crate::still::parse_path)]
    pub still: Option<PathBuf>,

    /// Poses drawn in the still, 1 to 64, evenly spaced in time from t = 0
    /// to the end. Default: 8.
    #[arg(long, value_name = "N", default_value_t = crate::still::DEFAULT_COUNT, value_parser = crate::still::parse_count, hide_default_value = true)]
    pub still_count: usize,

    /// Size of the still, pixels, as WIDTHxHEIGHT (text and lines scale
    /// with the height). Default: 2400x1600.
    #[arg(long, value_name = "WxH", default_value = "2400x1600", value_parser = parse_size, hide_default_value = true)]
    pub still_size: Size,

    /// Print nothing but errors.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// An image size, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
}

/// Parse an MSAA sample count: 1 or 4.
pub fn parse_msaa(text: &str) -> Result<u32, String> {
    match text.trim() {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("expected 1 or 4, not {text:?}")),
    }
}

/// Parse `WIDTHxHEIGHT`, both positive whole numbers of pixels.
pub fn parse_size(text: &str) -> Result<Size, String> {
    let (w, h) = crate::output::parse_wxh(text).ok_or_else(|| {
        format!("expected WIDTHxHEIGHT in pixels, such as 1280x720, not {text:?}")
    })?;
    if w == 0 || h == 0 {
        return Err(format!(
            "width and height must be at least 1 pixel, not {text:?}"
        ));
    }
    Ok(Size {
        width: w,
        height: h,
    })
}

/// Run the command line.
pub fn run(args: &Args) -> Result<(), Error> {
    if args.list_scenarios {
        list_scenarios();
        return Ok(());
    }
    let name = args.scenario.as_deref().unwrap_or_default();
    let overrides = Overrides {
        duration: args.duration,
        dt: args.dt,
        fps: args.fps,
        integrator: args.integrator,
        // The lead wires this to `--allow-long-run`.
        allow_long_run: false,
    };
    let mut scenario = Scenario::load_with(name, &overrides)?;
    let window = window(args, &mut scenario)?;
    let options = RunOptions {
        outputs: outputs(args, &scenario),
        window,
        render: RenderOptions {
            width: args.size.width,
            height: args.size.height,
            view: args.view,
            camera: args.camera,
            background: args.background,
            backend: args.backend,
            msaa: args.msaa,
        },
        workers: pipeline::default_workers(),
        verbose: !args.quiet,
    };
    let report = pipeline::run(&scenario, &options)?;
    if !args.quiet {
        print_summary(
            &scenario,
            &report.stats,
            report.simulate.as_secs_f64(),
            report.wall.as_secs_f64(),
        );
        if let (Some(plotted), Some((dir, _))) = (&report.plots, &options.outputs.plots) {
            print_plot_report("plots", plotted, dir);
        }
        print_written(&report);
    }
    if report.interrupted {
        return Err(Error::Interrupted {
            frames: report.frames,
        });
    }
    if let Some(failure) = report.failure {
        return Err(failure.into());
    }
    if let Some(path) = &args.still {
        crate::still::render_still(
            &scenario,
            &crate::still::StillOptions::from_args(args, path),
        )?;
    }
    if args.compare_integrators {
        compare_integrators(&scenario, args)?;
    }
    Ok(())
}

/// The outputs asked for; with none at all, frames into `out/<name>/`.
fn outputs(args: &Args, scenario: &Scenario) -> Outputs {
    let mut outputs = Outputs {
        csv: args.csv.clone(),
        plots: args.plots.clone().map(|dir| (dir, args.plot_size)),
        frames: args.frames.clone(),
        video: args.video.clone(),
    };
    let asked = outputs.csv.is_some()
        || outputs.plots.is_some()
        || outputs.renders()
        || args.still.is_some()
        || args.compare_integrators;
    if !asked {
        let dir = PathBuf::from("out").join(&scenario.name);
        if !args.quiet {
            eprintln!(
                "no output flag given: writing frames to {}/ (see --help for --frames, --video, --csv, --plots)",
                dir.display()
            );
        }
        outputs.frames = Some(dir);
    }
    outputs
}

/// Check `--start` and `--end` against the run, and apply `--end`.
fn window(args: &Args, scenario: &mut Scenario) -> Result<Window, Error> {
    let invalid = |flag: &'static str, message: String| {
        Error::Scenario(ScenarioError::Invalid {
            origin: Origin::Flag(flag),
            message,
        })
    };
    let duration = scenario.spec.duration;
    if let Some(end) = args.end {
        if !(end > 0.0 && end <= duration) {
            return Err(invalid(
                "--end",
                format!(
                    "end must be after 0 s and at most the run's duration, {duration} s; got {end}"
                ),
            ));
        }
        scenario.spec.duration = end;
    }
    let start = args.start.unwrap_or(0.0);
    let end = scenario.spec.duration;
    if !(start >= 0.0 && start <= end) {
        return Err(invalid(
            "--start",
            format!("start must be from 0 s to the end of the run, {end} s; got {start}"),
        ));
    }
    Ok(Window {
        start,
        every: args.every,
    })
}

fn list_scenarios() {
    let mut out = std::io::stdout().lock();
    for name in Scenario::built_in_names() {
        let description = Scenario::built_in(name)
            .and_then(Result::ok)
            .map(|s| s.description)
            .unwrap_or_default();
        let _ = writeln!(out, "{name:<8} {description}");
    }
}

fn compare_integrators(scenario: &Scenario, args: &Args) -> Result<(), Error> {
    let dir = args
        .plots
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    let (comparison, report) = plots::write_comparison(scenario, &dir, args.plot_size)?;
    if !args.quiet {
        eprintln!(
            "compare: attitude against {}, position against {}",
            comparison.attitude_reference, comparison.position_reference
        );
        for run in &comparison.runs {
            eprint!(
                "compare: {:<9} max attitude error {:.2e} rad, max position error {:.2e} m",
                run.integrator.name(),
                run.max_attitude,
                run.max_position
            );
            match run.ended_at {
                Some(t) => eprintln!(", non-finite at t = {t:.6} s"),
                None => eprintln!(),
            }
        }
        print_plot_report("compare", &report, &dir);
    }
    Ok(())
}

/// The closing line: frames, wall time, frames per second, bytes written
/// and where they went, and the peak memory.
fn print_written(report: &RunReport) {
    let places: Vec<String> = report
        .written
        .iter()
        .map(|(path, _)| path.display().to_string())
        .collect();
    if places.is_empty() {
        return;
    }
    let mut line = String::new();
    if report.frames > 0 {
        line += &format!(
            "{} frames in {:.2} s ({:.1} frames/s), ",
            report.frames,
            report.wall.as_secs_f64(),
            report.fps()
        );
    }
    line += &format!(
        "{} written to {}",
        human_bytes(report.bytes()),
        places.join(", ")
    );
    if let Some(peak) = peak_memory_bytes() {
        line += &format!("; peak memory {}", human_bytes(peak));
    }
    eprintln!("{line}");
}

fn human_bytes(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 => format!("{:.2} GB", b as f64 / f64::from(1u32 << 30)),
        b if b >= 1 << 20 => format!("{:.1} MB", b as f64 / f64::from(1u32 << 20)),
        b if b >= 1 << 10 => format!("{:.1} kB", b as f64 / 1024.0),
        b => format!("{b} B"),
    }
}

/// Peak resident memory of this process (`VmHWM`), bytes, where Linux
/// tells it.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn print_plot_report(what: &str, report: &PlotReport, dir: &std::path::Path) {
    for dropped in &report.dropped {
        eprintln!("{what}: {dropped}");
    }
    if let Some(t) = report.ended_at {
        eprintln!("{what}: the figures end at t = {t:.6} s, where the state became non-finite");
    }
    for skipped in &report.skipped {
        eprintln!("{what}: {skipped}");
    }
    eprintln!(
        "{what}: wrote {} files into {}",
        report.files.len(),
        dir.display()
    );
}

/// The simulation's summary: steps, simulated time, the time spent
/// stepping (`stepping`, s) and the whole run's wall time (`wall`, s),
/// steps per second of stepping, and the invariants.
pub(crate) fn print_summary(scenario: &Scenario, stats: &RunStats, stepping: f64, wall: f64) {
    let spec = &scenario.spec;
    eprintln!(
        "{}: {} steps of {:.3e} s ({}), {:.3} s simulated; stepping took {:.4} s ({:.3e} steps/s), the whole run {:.3} s wall",
        scenario.name,
        stats.steps,
        spec.step(),
        spec.integrator,
        stats.simulated_time,
        stepping,
        stats.steps as f64 / stepping.max(1e-9),
        wall,
    );
    eprint!("max |R^T R - I| = {:.2e}", stats.max_orthogonality_error);
    if let (Some(e), Some(m)) = (stats.energy_drift, stats.momentum_drift) {
        eprint!(", torque-free drift: energy {e:.2e}, angular momentum {m:.2e} (relative)");
    }
    eprintln!();
}
