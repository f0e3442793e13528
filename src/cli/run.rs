//! The run the flags ask for: the scenario with its overrides, the option
//! structs the lower layers take, the pipeline, the still, the comparison.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::Args;
use super::paths::{self, Written};
use super::report;
use crate::error::Error;
use crate::output::plots;
use crate::pipeline::{self, FrameSelection, Outputs, RunOptions};
use crate::render::{CameraMode, RenderOptions, Renderer};
use crate::scenario::{Num, Overrides, Scenario, ScenarioError, limits};
use crate::still::{StillFormat, StillOptions};

/// The folder a scenario's outputs go to when no flag names one:
/// `out/<scenario name>/`.
fn default_dir(scenario: &Scenario) -> PathBuf {
    PathBuf::from("out").join(&scenario.name)
}

/// Run the command line.
pub fn run(args: &Args) -> Result<(), Error> {
    if args.source.list_scenarios {
        list_scenarios();
        return Ok(());
    }
    crate::stop::install();
    if args.recording.replay.is_none() {
        // Not silently ignored: they describe a --replay file.
        let flag = match (&args.recording.replay_map, &args.recording.replay_preset) {
            (Some(_), _) => Some("--replay-map"),
            (None, Some(_)) => Some("--replay-preset"),
            (None, None) => None,
        };
        if let Some(flag) = flag {
            return Err(Error::Scenario(ScenarioError::flag(
                flag,
                "describes the columns of a --replay file, and no --replay is given",
            )));
        }
    }
    let name = args.source.scenario.as_deref().unwrap_or_default();
    let overrides = Overrides {
        duration: args.simulation.duration,
        dt: args.simulation.dt,
        fps: args.simulation.fps,
        integrator: args.simulation.integrator,
        // With --end the step limit is checked on the run as cut short
        // (in `selection`), not on the whole file's.
        allow_long_run: args.simulation.allow_long_run || args.simulation.end.is_some(),
    };
    let (mut scenario, replayed) = match &args.recording.replay {
        Some(path) => {
            let (scenario, loaded) = super::replay::load(args, path)?;
            (scenario, Some(loaded))
        }
        None => (Scenario::load_with(name, &overrides)?, None),
    };
    if args.outputs.compare_integrators && !scenario.world.is_single() {
        return Err(Error::Scenario(ScenarioError::flag(
            "--compare-integrators",
            format!(
                "compares the integrators on one drone alone; `{}` is a world of {} vehicle(s) and {} load(s)",
                scenario.name,
                scenario.world.vehicles.len(),
                scenario.world.loads.len()
            ),
        )));
    }
    let selection = selection(args, &mut scenario)?;
    let options = RunOptions {
        outputs: outputs(args, &scenario),
        selection,
        render: RenderOptions {
            width: args.pictures.size.width,
            height: args.pictures.size.height,
            view: args.pictures.view,
            camera: args.pictures.camera,
            background: args.pictures.background,
            backend: args.pictures.backend,
            msaa: args.pictures.msaa,
            print_width: args.pictures.print_width,
            thrust_arrows: args.pictures.thrust_arrows,
            title: args.pictures.title,
        },
        workers: pipeline::default_workers(),
        verbose: !args.progress.quiet,
    };
    let still = args
        .snapshot
        .still
        .as_deref()
        .map(|path| still_options(args, path));
    let input = match &args.recording.replay {
        Some(path) => Some(path.as_path()),
        None => Scenario::built_in(name).is_none().then(|| Path::new(name)),
    };
    let written = written(args, &options, &scenario);
    paths::check_places(&written)?;
    paths::check_clashes(&written, input)?;
    if let Some(still) = &still
        && StillFormat::of(&still.path).is_none_or(StillFormat::needs_gpu)
    {
        // Refused now, not after the main run has written everything else.
        // A vector still needs no GPU.
        Renderer::new(&still.render)?;
    }

    // The still's poses ride a pass the run makes anyway.
    let mut poses = still
        .as_ref()
        .map(|still| crate::still::Poses::new(&scenario, still.count));
    let report = pipeline::run_with(&scenario, &options, &mut [&mut poses])?;
    if !args.progress.quiet {
        match &replayed {
            Some(loaded) => super::replay::print_summary(&scenario, loaded, &report),
            None => report::print_summary(&scenario, &report),
        }
        if options.outputs.renders() {
            report::print_stages(&scenario, &options, &report);
        }
        if let (Some(plotted), Some((dir, _))) = (&report.plots, &options.outputs.plots) {
            report::print_plot_report("plots", plotted, dir);
        }
        report::print_written(&report);
    }
    if report.interrupted {
        return Err(Error::Interrupted {
            frames: report.frames,
            untouched: report.untouched.clone(),
        });
    }
    if let Some(failure) = report.failure {
        return Err(failure.into());
    }
    if let (Some(still), Some(poses)) = (&still, poses) {
        crate::still::write_still(&scenario, still, poses.layout(still)?)?;
    }
    if args.outputs.compare_integrators {
        compare_integrators(&scenario, args)?;
    }
    if !report.lost.is_empty() {
        return Err(Error::Lost(report.lost.clone()));
    }
    Ok(())
}

/// The still's options from the flags: its own size, 4x MSAA unless
/// `--msaa` says otherwise (one picture affords it even on a CPU), and
/// always the fit camera.
pub fn still_options(args: &Args, path: &Path) -> StillOptions {
    StillOptions {
        path: path.to_path_buf(),
        render: RenderOptions {
            width: args.snapshot.still_size.width,
            height: args.snapshot.still_size.height,
            view: args.pictures.view,
            camera: CameraMode::Fit,
            background: args.pictures.background,
            backend: args.pictures.backend,
            msaa: Some(args.pictures.msaa.unwrap_or(4)),
            print_width: args.pictures.print_width,
            thrust_arrows: args.pictures.thrust_arrows,
            title: args.pictures.title,
        },
        count: args.snapshot.still_count,
        verbose: !args.progress.quiet,
    }
}

/// Every path the run will write, with the flag that asks for it.
fn written(args: &Args, options: &RunOptions, scenario: &Scenario) -> Vec<(&'static str, Written)> {
    let outputs = &options.outputs;
    let mut written = Vec::new();
    if let Some(path) = &outputs.csv {
        written.push(("--csv", Written::File(path.clone())));
    }
    if let Some(path) = &outputs.video {
        written.push(("--video", Written::File(path.clone())));
    }
    if let Some(path) = &args.snapshot.still {
        written.push(("--still", Written::File(path.clone())));
    }
    if let Some(dir) = &outputs.frames {
        written.push(("--frames", Written::Frames(dir.clone())));
    }
    if let Some((dir, _)) = &outputs.plots {
        written.push(("--plots", Written::Figures(dir.clone(), paths::TIME_SERIES)));
    }
    if args.outputs.compare_integrators {
        let dir = comparison_dir(scenario, args);
        written.push((
            "--compare-integrators",
            Written::Figures(dir, paths::COMPARISON),
        ));
    }
    written
}

/// The outputs asked for; with none at all, frames into `out/<name>/`.
fn outputs(args: &Args, scenario: &Scenario) -> Outputs {
    let mut outputs = Outputs {
        csv: args.outputs.csv.clone(),
        plots: args.outputs.plots.clone().map(|dir| {
            (
                dir,
                args.outputs.plot_size.printed(args.pictures.print_width),
            )
        }),
        frames: args.animation.frames.clone(),
        video: args.animation.video.clone(),
    };
    let asked = outputs.csv.is_some()
        || outputs.plots.is_some()
        || outputs.renders()
        || args.snapshot.still.is_some()
        || args.outputs.compare_integrators;
    if !asked {
        let dir = default_dir(scenario);
        if !args.progress.quiet {
            crate::note!(
                "no output flag given: writing frames to {}/ (see --help for --frames, --video, --csv, --plots)",
                dir.display()
            );
        }
        outputs.frames = Some(dir);
    }
    outputs
}

/// Check `--start` and `--end` against the run, and apply `--end`.
fn selection(args: &Args, scenario: &mut Scenario) -> Result<FrameSelection, Error> {
    let invalid =
        |flag: &'static str, message: String| Error::Scenario(ScenarioError::flag(flag, message));
    let duration = scenario.world.timing.duration;
    if let Some(end) = args.simulation.end {
        if !(end > 0.0 && end <= duration) {
            return Err(invalid(
                "--end",
                format!(
                    "end must be after 0 s and at most the run's duration, {} s; got {}",
                    Num(duration),
                    Num(end)
                ),
            ));
        }
        scenario.world.timing.duration = end;
        if !args.simulation.allow_long_run {
            let whole = std::iter::once(limits::world_length(&scenario.world, false))
                .chain(
                    (0..scenario.world.vehicles.len())
                        .map(|i| limits::run_length(&scenario.world.run(i), false)),
                )
                .find(Result::is_err);
            if let Some(Err(e)) = whole {
                return Err(invalid("--end", format!("the run to --end {}", e)));
            }
        }
    }
    let start = args.animation.start.unwrap_or(0.0);
    let start = FrameSelection::check_start(start, scenario.world.timing.duration)
        .map_err(|e| invalid("--start", e.to_string()))?;
    Ok(FrameSelection {
        start,
        every: args.animation.every,
    })
}

fn list_scenarios() {
    let mut out = std::io::stdout().lock();
    let built_ins = Scenario::built_in_descriptions();
    let width = built_ins.iter().map(|(n, _)| n.len()).max().unwrap_or(0);
    for (name, description) in built_ins {
        let _ = writeln!(out, "{name:<width$} {description}");
    }
}

/// Where the integrator comparison goes: the --plots DIR, or the
/// scenario's default folder.
fn comparison_dir(scenario: &Scenario, args: &Args) -> PathBuf {
    let plots = args.outputs.plots.clone();
    plots.unwrap_or_else(|| default_dir(scenario))
}

fn compare_integrators(scenario: &Scenario, args: &Args) -> Result<(), Error> {
    let dir = comparison_dir(scenario, args);
    let spec = scenario.spec();
    let mut plot = plots::ComparisonPlot::new(&scenario.name, spec.sample_count(), spec.fps);
    let comparison = crate::sim::compare::compare_integrators_until(
        &spec,
        Some(crate::stop::flag()),
        |integrator, e| plot.push(integrator, e),
    );
    if comparison.stopped {
        return Err(Error::Interrupted {
            frames: 0,
            untouched: Vec::new(),
        });
    }
    let report = plot.write(
        &comparison,
        &dir,
        args.outputs.plot_size.printed(args.pictures.print_width),
    )?;
    if !args.progress.quiet {
        crate::note!(
            "compare: attitude against {}, position against {}",
            comparison.attitude_reference,
            comparison.position_reference
        );
        for run in &comparison.runs {
            crate::note_inline!(
                "compare: {:<9} max attitude error {:.2e} rad, max position error {:.2e} m",
                run.integrator.name(),
                run.max_attitude,
                run.max_position
            );
            match run.ended_at {
                Some(t) => crate::note!(", non-finite at t = {t:.6} s"),
                None => crate::note!(),
            }
        }
        report::print_plot_report("compare", &report, &dir);
    }
    Ok(())
}
