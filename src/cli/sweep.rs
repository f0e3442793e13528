//! The sweep subcommands' flags, and their runs: `quadframe sweep` and
//! `quadframe sweep-merge` (docs/sweeps.md).

use std::path::PathBuf;

use clap::{Subcommand, ValueEnum};

use super::Failure;
use super::values::{Size, parse_size};
use crate::error::Error;
use crate::output::plots::PlotSize;
use crate::render::{CameraMode, RenderOptions, Renderer};
use crate::still::StillOptions;
use crate::sweep::{self, CaseOutputs, PLOT_METRICS, Shard, Sweep, SweepOptions};

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario many times over a grid, random draws or a table of
    /// cases, on every core, one summary row per case.
    ///
    /// The sweep file (docs/sweeps.md) names a base scenario and the fields
    /// to vary; each case is validated like a scenario file, run without
    /// rendering, and measured. DIR/summary.csv gets one row per case: its
    /// values, its status and reason, its final state and its metrics
    /// (largest tilt from level, largest position error, non-finite time,
    /// energy and momentum drift, rotor saturation time).
    Sweep(SweepArgs),
    /// Join the tables of a sweep's shards into the table of the whole.
    ///
    /// The shards' summary-shard-K-of-N.csv (from `sweep --shard K/N`)
    /// become the DIR/summary.csv one unsharded run writes, byte for byte;
    /// tables of another sweep or quadframe version, and a missing or
    /// doubled shard, are refused.
    SweepMerge(MergeArgs),
}

/// What each case writes besides its row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CaseOutput {
    /// cases/case-NNNN/trajectory.csv, as --csv writes it.
    Csv,
    /// cases/case-NNNN/still.png, the stroboscopic still (rendered).
    Still,
}

/// `quadframe sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The sweep: a sweep .toml file or a built-in sweep's name
    /// (tumble-rates).
    #[arg(value_name = "SWEEP")]
    pub sweep: String,

    /// Folder of the summary table and each case's outputs (created if
    /// missing). Default: out/<sweep name>/.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Threads running cases, one simulation each, 1 to 1024. Default:
    /// every core.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,

    /// Run only the K-th of N equal parts of the cases (K from 1), into
    /// DIR/summary-shard-K-of-N.csv; join the parts with sweep-merge. For
    /// a Slurm job array: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT
    /// with --array=1-N.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,

    /// Finish a sweep stopped part-way (Ctrl-C, a killed job): keep the
    /// rows of DIR's unfinished table and run only the cases without one.
    #[arg(long)]
    pub resume: bool,

    /// Each case's own outputs, comma-separated, into
    /// DIR/cases/case-NNNN/ beside the case's scenario.toml: csv (its
    /// trajectory, as --csv writes it) and still (its still, rendered).
    /// Default: none (no rendering).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub outputs: Vec<CaseOutput>,

    /// Draw the result's figure, DIR/sweep-<metric>.png and .svg: the
    /// --plot-metric over the first two varied fields (a heat map), or
    /// over the first where only one is numeric.
    #[arg(long)]
    pub plots: bool,

    /// The metric the figure shows.
    #[arg(long, value_name = "NAME", default_value = "max_tilt_deg", value_parser = clap::builder::PossibleValuesParser::new(PLOT_METRICS))]
    pub plot_metric: String,

    /// Size of the figure, WIDTHxHEIGHT in pixels, each side 240 to 8000.
    #[arg(long, value_name = "WxH", default_value_t = PlotSize::DEFAULT)]
    pub plot_size: PlotSize,

    /// How wide the figure will be printed, as a length with its unit:
    /// 8.5cm (one column), 17.8cm (the full page), 85mm, 3.35in, 240pt;
    /// 1cm to 120cm. Its text is set at 6 to 8 pt and its lines at 0.5
    /// to 1 pt for that width.
    #[arg(long, value_name = "LENGTH", default_value_t = crate::print::PrintWidth::COLUMN)]
    pub print_width: crate::print::PrintWidth,

    /// Size of each case's still, pixels, as WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1200x800", value_parser = parse_size)]
    pub still_size: Size,

    /// Print nothing but errors.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// `quadframe sweep-merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' tables: summary-shard-K-of-N.csv files, or folders
    /// holding them.
    #[arg(value_name = "DIR|FILE", required = true)]
    pub inputs: Vec<PathBuf>,

    /// Folder the merged summary.csv goes to. Default: the first folder
    /// given (or the first table's folder).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Print nothing but errors.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Run `quadframe sweep`.
pub fn run(args: &SweepArgs) -> Result<(), Failure> {
    crate::stop::install();
    let sweep = Sweep::load(&args.sweep)?;
    let threads = match args.threads {
        Some(n) => n as usize,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let still = args
        .outputs
        .contains(&CaseOutput::Still)
        .then(|| StillOptions {
            path: PathBuf::new(),
            render: RenderOptions {
                width: args.still_size.width,
                height: args.still_size.height,
                camera: CameraMode::Fit,
                msaa: Some(4),
                ..RenderOptions::DEFAULT
            },
            count: crate::still::DEFAULT_COUNT,
            verbose: false,
        });
    if let Some(still) = &still {
        // Refused now, not after the first case.
        Renderer::new(&still.render).map_err(Error::from)?;
    }
    let options = SweepOptions {
        out: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(&sweep.name)),
        threads,
        shard: args.shard.unwrap_or(Shard::WHOLE),
        resume: args.resume,
        outputs: CaseOutputs {
            csv: args.outputs.contains(&CaseOutput::Csv),
            still,
        },
        plot: args.plots.then(|| {
            (
                args.plot_metric.clone(),
                args.plot_size.printed(args.print_width),
            )
        }),
        verbose: !args.quiet,
    };
    let total = sweep.plan.count();
    if options.shard.count > total {
        crate::note!(
            "--shard: {} parts of {total} cases: some parts have no case (their tables have no rows)",
            options.shard.count
        );
    }
    let report = sweep::run(&sweep, &options)?;
    if !args.quiet {
        let rate = report.ran as f64 / report.wall.as_secs_f64().max(1e-9);
        crate::note!(
            "sweep {}: {} cases ({} run now{}, {} not ok) in {:.2} s, {rate:.1} cases/s on {threads} threads",
            sweep.name,
            report.cases,
            report.ran,
            if report.resumed > 0 {
                format!(", {} kept from the unfinished table", report.resumed)
            } else {
                String::new()
            },
            report.failed,
            report.wall.as_secs_f64(),
        );
        crate::note!("wrote {}", report.table.display());
        for path in report.figure.iter().flatten() {
            crate::note!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// Run `quadframe sweep-merge`.
pub fn merge(args: &MergeArgs) -> Result<(), Failure> {
    let out = match &args.out {
        Some(dir) => dir.clone(),
        None => {
            let first = &args.inputs[0];
            if first.is_dir() {
                first.clone()
            } else {
                first.parent().map(PathBuf::from).unwrap_or_default()
            }
        }
    };
    let report = sweep::merge(&args.inputs, &out)?;
    if !args.quiet {
        crate::note!(
            "merged {} shards, {} cases: wrote {}",
            report.parts,
            report.cases,
            report.table.display()
        );
    }
    Ok(())
}
