//! The face: the flags (each defined once, with its help text, default and
//! unit), and the run that reads them ([`run`]) and the report it prints
//! ([`report`]). Nothing below this layer sees the command line.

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
