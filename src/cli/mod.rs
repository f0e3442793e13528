//! The face: the flags (`flags.rs`: each defined once, with its help text,
//! default and unit, in groups with a help heading each; `sweep.rs`: the
//! subcommands'), the run that reads them ([`run`]), the report it prints
//! (`report.rs`) and the failure it ends with ([`Failure`], with its exit
//! code). Nothing below this layer sees the command line.

mod failure;
mod flags;
mod paths;
mod replay;
mod report;
mod run;
mod sweep;
mod values;

pub use failure::Failure;
pub use flags::{
    AnimationFlags, Args, OutputFlags, PictureFlags, ProgressFlags, ReplayFlags, SimulationFlags,
    SourceFlags, StillFlags,
};
pub use run::still_options;
pub use sweep::{Command, MergeArgs, SweepArgs};
pub use values::{
    FlagError, Size, parse_size, parse_still_count, parse_still_path, parse_whole_fps,
};

/// Run the command line: a subcommand, or else the one run the flags ask for.
pub fn run(args: &Args) -> Result<(), Failure> {
    match &args.command {
        Some(Command::Sweep(sweep)) => sweep::run(sweep),
        Some(Command::SweepMerge(merge)) => sweep::merge(merge),
        None => Ok(run::run(args)?),
    }
}
