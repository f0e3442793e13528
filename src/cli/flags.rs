//! The flags of one run, in groups with a help heading each (each flag
//! defined once, with its help text, default and unit).

use std::path::PathBuf;

use clap::builder::TypedValueParser;

use super::Command;
use super::values::{
    Size, parse_size, parse_still_count, parse_still_path, parse_whole, parse_whole_fps,
};
use crate::output::plots::PlotSize;
use crate::pipeline::FrameSelection;
use crate::render::{Backend, Background, CameraMode, RenderOptions, View, check_msaa};
use crate::sim::Integrator;

/// A --replay-preset by name.
fn parse_preset(name: &str) -> Result<crate::replay::Preset, String> {
    crate::replay::Preset::from_name(name).ok_or_else(|| {
        let names = crate::replay::Preset::ALL.map(|p| p.name());
        format!("expected one of {}, not {name:?}", names.join(", "))
    })
}

/// Simulate a quadrotor from first principles and write what it does.
#[derive(Debug, clap::Parser)]
#[command(
    name = "quadframe",
    version,
    about,
    long_about = None,
    next_line_help = true,
    subcommand_negates_reqs = true,
    args_conflicts_with_subcommands = true
)]
pub struct Args {
    /// Many runs instead of one: `sweep` and `sweep-merge` (see their --help).
    #[command(subcommand)]
    pub command: Option<Command>,

    /// The scenario run.
    #[command(flatten, next_help_heading = "Scenario")]
    pub source: SourceFlags,

    /// A recorded trajectory drawn instead of a simulated one.
    #[command(flatten, next_help_heading = "Replay")]
    pub recording: ReplayFlags,

    /// The simulated span, its step and its integrator.
    #[command(flatten, next_help_heading = "Simulation")]
    pub simulation: SimulationFlags,

    /// The trajectory's files: the CSV and the figures.
    #[command(flatten, next_help_heading = "Outputs")]
    pub outputs: OutputFlags,

    /// The frames and the video, and which samples they draw.
    #[command(flatten, next_help_heading = "Frames and video")]
    pub animation: AnimationFlags,

    /// How every picture (frames, video, still) is drawn.
    #[command(flatten, next_help_heading = "Pictures")]
    pub pictures: PictureFlags,

    /// The still: one picture of the whole run.
    #[command(flatten, next_help_heading = "Still")]
    pub snapshot: StillFlags,

    /// What is printed while the run goes.
    #[command(flatten, next_help_heading = "Progress")]
    pub progress: ProgressFlags,
}

/// The scenario run.
#[derive(Debug, clap::Args)]
pub struct SourceFlags {
    /// Scenario to run: a built-in name (see --list-scenarios) or a path to
    /// a scenario .toml file (format in docs/scenario-format.md).
    #[arg(
        long,
        short = 's',
        value_name = "NAME|FILE",
        required_unless_present_any = ["list_scenarios", "replay"]
    )]
    pub scenario: Option<String>,

    /// List the built-in scenarios with a line on each, then exit.
    #[arg(long)]
    pub list_scenarios: bool,
}

/// A recorded trajectory drawn instead of a simulated one.
#[derive(Debug, clap::Args)]
pub struct ReplayFlags {
    /// Draw a recorded trajectory instead of simulating one: FILE is a CSV
    /// with a header row. quadframe's own CSV (--csv) replays as it is;
    /// any other needs --replay-preset or --replay-map to say what its
    /// columns are. Poses are interpolated to the output times k/fps
    /// (--fps, default 60): linear in position, slerp in attitude. Every
    /// output works (--frames, --video, --still, --plots, --csv); rotor
    /// speeds and commands not in the file are zero. See docs/replay.md.
    #[arg(
        long,
        value_name = "FILE.csv",
        conflicts_with_all = ["scenario", "list_scenarios", "duration", "dt", "integrator", "allow_long_run", "compare_integrators"]
    )]
    pub replay: Option<PathBuf>,

    /// The columns of a --replay file written by another tool: crazyflie
    /// (cfclient log: Timestamp in ms, stateEstimate.x/y/z in m,
    /// stateEstimate.roll/pitch/yaw in degrees, ENU) or rotorpy (RotorPy's
    /// CSV: time in s, x,y,z in m, qx,qy,qz,qw, ENU). Exact columns in
    /// docs/replay.md. Default: quadframe's own CSV.
    #[arg(long, value_name = "NAME", requires = "replay", conflicts_with = "replay_map", value_parser = parse_preset)]
    pub replay_preset: Option<crate::replay::Preset>,

    /// The columns of a --replay file, described in a TOML file: time
    /// column and unit (s, ms, us), position columns (m), attitude as a
    /// quaternion (w,x,y,z or x,y,z,w), roll/pitch/yaw (deg or rad, ZYX)
    /// or a rotation matrix (9 columns, row by row), frame (ned or enu).
    /// Format in docs/replay.md. Default: quadframe's own CSV.
    #[arg(long, value_name = "FILE.toml", requires = "replay")]
    pub replay_map: Option<PathBuf>,
}

/// The simulated span, its step and its integrator.
#[derive(Debug, clap::Args)]
pub struct SimulationFlags {
    /// Simulated span, seconds. Default: the scenario's `duration`.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,

    /// Largest integration step, seconds; shrunk so that a whole number of
    /// steps fits in one output interval. Default: the scenario's `dt`
    /// (0.001 s where it gives none).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt: Option<f64>,

    /// Output samples per second of simulated time. Default: the
    /// scenario's `fps` (60 where it gives none); of a --replay, 60.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_whole_fps)]
    pub fps: Option<i64>,

    /// End the run at this simulated time, seconds: simulation, frames,
    /// video, CSV and figures all stop there. Default: the scenario's
    /// duration.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub end: Option<f64>,

    /// Accept a run of more than 10^10 integration steps (duration / step;
    /// such a run is refused without it, since at a few million steps a
    /// second it takes hours). Ctrl-C still stops it within a second.
    #[arg(long)]
    pub allow_long_run: bool,

    /// Integration scheme: rkmk4 (4th order), lie-euler (the report's, 1st
    /// order) or lgvi (variational, 2nd order, keeps momentum). Default: the
    /// scenario's `integrator` (rkmk4 where it gives none).
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<Integrator>,
}

/// The trajectory's files: the CSV and the figures.
#[derive(Debug, clap::Args)]
pub struct OutputFlags {
    /// Write the trajectory to FILE as CSV, one row per output sample:
    /// t,x,y,z,vx,vy,vz,wx,wy,wz,r11..r33 (s, m NED, m/s NED, rad/s body,
    /// R body-to-inertial row by row), then xd,yd,zd (reference position,
    /// m NED; 0 without a controller), rpm1..rpm4 (rotor speeds, rpm) and
    /// thrust,mx,my,mz (commanded thrust N, moment N m body); where the
    /// environment is on, also wind_n,wind_e,wind_d (m/s NED), eff1..eff4
    /// (rotor efficiency), ge1..ge4 (ground-effect factor),
    /// contact_n,contact_e,contact_d (N NED) and height (m above the
    /// ground), each group only where its part is on. A world writes one
    /// row per body and cable (long form). See docs/files.md. Default: no
    /// CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,

    /// Write time-series figures into DIR (created if missing), each as
    /// PNG and SVG: position.*, velocity.*, body-rate.*, attitude.* (ZYX
    /// roll/pitch/yaw, deg), rotors.*, orthogonality.* (|R^T R - I|, log)
    /// and, where the run is torque-free and spinning, drift.* (relative
    /// energy and angular-momentum drift, log); where a controller flies
    /// the run, also tracking-error.* (|x - xd|, m, log), attitude-error.*
    /// (|eR| and Psi, log), rotor-limits.* (rotor speeds against their
    /// limits, rpm, with the spans held at one) and thrust-moment.*
    /// (commanded thrust, N, and moment, N m). See docs/plots.md.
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
    /// units), each side 240 to 8000. Its text (6 to 8 pt) and lines (1 pt)
    /// are sized for --print-width, and its PNG is rasterised from its SVG.
    #[arg(long, value_name = "WxH", default_value_t = PlotSize::DEFAULT)]
    pub plot_size: PlotSize,
}

/// The frames and the video, and which samples they draw.
#[derive(Debug, clap::Args)]
pub struct AnimationFlags {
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

    /// Draw every Nth output sample only (the trace still uses them all).
    #[arg(long, value_name = "N", default_value_t = FrameSelection::default().every, allow_negative_numbers = true, value_parser = parse_whole::<u64>.try_map(FrameSelection::check_every))]
    pub every: u64,
}

/// How every picture (frames, video, still) is drawn.
#[derive(Debug, clap::Args)]
pub struct PictureFlags {
    /// Camera: fit (fixed, frames the whole run) or follow (centred on the
    /// vehicle).
    #[arg(long, value_name = "MODE", default_value_t = RenderOptions::DEFAULT.camera)]
    pub camera: CameraMode,

    /// View direction: iso (from south-west, above), front (from the
    /// south), side (from the east) or top (from above, north up).
    #[arg(long, value_name = "VIEW", default_value_t = RenderOptions::DEFAULT.view)]
    pub view: View,

    /// Frame size, pixels, as WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value_t = Size::FRAMES, value_parser = parse_size)]
    pub size: Size,

    /// Background: light (suits printed reports) or dark.
    #[arg(long, value_name = "SHADE", default_value_t = RenderOptions::DEFAULT.background)]
    pub background: Background,

    /// Graphics API: auto (a GPU first, else a CPU rasteriser; honours
    /// WGPU_BACKEND), vulkan or gl.
    #[arg(long, value_name = "API", default_value_t = RenderOptions::DEFAULT.backend)]
    pub backend: Backend,

    /// MSAA samples per pixel: 1 or 4. Default: 4 on a GPU, 1 on a CPU
    /// rasteriser (lines and text are anti-aliased by their shaders anyway).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_whole::<u32>.try_map(check_msaa))]
    pub msaa: Option<u32>,

    /// How wide the pictures will be printed (frames, the still and the
    /// figures), as a length with its unit: 8.5cm (one column of a
    /// two-column paper), 17.8cm (the full page), 85mm, 3.35in, 240pt.
    /// Fonts and lines are sized in points for that width. 1cm to 120cm.
    #[arg(long, value_name = "LENGTH", default_value_t = crate::print::PrintWidth::COLUMN)]
    pub print_width: crate::print::PrintWidth,

    /// Draw each rotor's thrust as an arrow up its axis in the frames and
    /// the still: half the body triad long for the thrust that carries a
    /// quarter of the vehicle's weight (so a failed rotor has none and
    /// ground effect lengthens it), cut at three times that. Default: off.
    #[arg(long)]
    pub thrust_arrows: bool,

    /// The pictures' title (frames and the still): short (one line: the
    /// scenario's name and the time, or the still's poses), full (also
    /// the frame number, the integrator and its step, and the still's
    /// description) or none. Whatever it is, the scenario's description
    /// and the full key of the marks drawn go to a caption file beside
    /// the picture (FILE.caption.txt for a still FILE.png, caption.txt
    /// beside manifest.json for frames). Default: short.
    #[arg(long, value_name = "HOW", default_value_t = RenderOptions::DEFAULT.title)]
    pub title: crate::render::scene::Title,
}

/// The still: one picture of the whole run.
#[derive(Debug, clap::Args)]
pub struct StillFlags {
    /// Write one large picture of the whole run to FILE: the
    /// centre-of-mass path, the body triad and a faint drone at
    /// --still-count evenly spaced times with their times beside them, the
    /// inertial triad, the grid, a title and a legend (see
    /// docs/rendering.md). FILE ends in .png (pixels, drawn by the GPU),
    /// .svg or .pdf (the same picture as vectors, text as text, printed
    /// --print-width wide; drawn on the CPU, no GPU needed). Uses --view,
    /// --background and --backend; its size is --still-size (the SVG's
    /// viewBox, in pixels). Default: no still.
    #[arg(long, value_name = "FILE.png|FILE.svg|FILE.pdf", value_parser = parse_still_path)]
    pub still: Option<PathBuf>,

    /// Poses drawn in the still, 1 to 64, evenly spaced in time from t = 0
    /// to the end.
    #[arg(long, value_name = "N", default_value_t = crate::still::DEFAULT_COUNT, allow_negative_numbers = true, value_parser = parse_still_count)]
    pub still_count: usize,

    /// Size of the still, pixels, as WIDTHxHEIGHT (text and lines scale
    /// with the height).
    #[arg(long, value_name = "WxH", default_value_t = Size::STILL, value_parser = parse_size)]
    pub still_size: Size,
}

/// What is printed while the run goes.
#[derive(Debug, clap::Args)]
pub struct ProgressFlags {
    /// Print nothing but errors.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}
