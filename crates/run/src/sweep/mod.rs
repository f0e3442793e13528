//! Sweeps: many runs of one scenario, its fields varied over a
//! grid, random draws or a table of cases, on every core, with one summary
//! row per case; split into shards for a cluster's job array and merged
//! back into the table one machine would have written. The user's guide is
//! `docs/sweeps.md`.
//!
//! Files: `file.rs` (the sweep file and its checks), `path.rs` (field paths
//! and setting a value in the base scenario's TOML), `rng.rs` (the
//! repeatable draws), `cases.rs` (the plan's cases), `case.rs` (one case:
//! applied, validated, run, measured), `table.rs` (the summary table, its
//! header and the unfinished table a stopped sweep resumes from),
//! `merge.rs` (joining shards), `run.rs` (the pool of threads), `plot.rs`
//! (the figure of a result).

mod case;
mod cases;
mod file;
mod merge;
mod path;
mod plan;
mod plot;
mod rng;
mod run;
mod table;
mod units;

use std::path::PathBuf;

pub use case::{CaseOutcome, Metrics, Status};
pub use file::{BUILT_IN, BaseText, Param, Sweep, Written};
pub use merge::{MergeReport, merge};
pub use path::FieldPath;
pub use plan::{Distribution, Plan};
pub use plot::METRICS as PLOT_METRICS;
pub use run::{CaseOutputs, Shard, SweepOptions, SweepReport, run};
pub use table::{METRIC_COLUMNS, table_name, unfinished_name};

use crate::output::OutputError;
use crate::scenario::{Origin, ScenarioError};

/// Most cases in one sweep (a grid's product, a random `count`, a table's
/// rows): a million ten-second runs is days of one machine's time, and
/// each case's row is held until the table is written.
pub const MAX_CASES: usize = 1_000_000;
/// Most fields varied (or set) by one sweep.
pub const MAX_FIELDS: usize = 64;

/// A sweep that cannot be run or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file could not be read.
    #[error("cannot read sweep file {}", .path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Neither a built-in sweep nor a file.
    #[error(
        "unknown sweep `{name}`: give a path to a sweep .toml file or one of the built-in sweeps: {valid}",
        valid = BUILT_IN.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
    )]
    Unknown {
        /// What the user gave.
        name: String,
    },
    /// A bad sweep file: syntax, an unknown or bad field path, a wrong
    /// type, an empty grid, a value the scenario refuses in every case.
    #[error("{origin}: {message}")]
    Invalid {
        /// Where in the sweep file.
        origin: Origin,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The base scenario cannot be used.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A flag's value does not fit the sweep (`--shard 5/4`).
    #[error("{flag}: {message}")]
    Flag {
        /// The flag.
        flag: &'static str,
        /// What is wrong and what was expected.
        message: String,
    },
    /// Tables that cannot be merged, or an unfinished table that cannot be
    /// resumed.
    #[error("{}: {message}", .path.display())]
    Table {
        /// The table (or folder) concerned.
        path: PathBuf,
        /// What is wrong and what to do.
        message: String,
    },
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A case's still or figure could not be made.
    #[error("{0}")]
    Figure(Box<crate::error::Error>),
    /// A stop signal arrived; every finished case's row is kept.
    #[error(
        "stopped by a signal after {done} of {total} cases; their rows are in {}: run the same command with --resume to finish the rest",
        .unfinished.display()
    )]
    Interrupted {
        /// Cases with a row.
        done: usize,
        /// Cases of this run (this shard).
        total: usize,
        /// The unfinished table.
        unfinished: PathBuf,
    },
}

impl SweepError {
    /// Process exit code: 2 for bad input, 130 for a signal, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            SweepError::Read { .. }
            | SweepError::Unknown { .. }
            | SweepError::Invalid { .. }
            | SweepError::Scenario(_)
            | SweepError::Flag { .. }
            | SweepError::Table { .. } => 2,
            SweepError::Output(e) if e.is_bad_input() => 2,
            SweepError::Figure(e) => e.exit_code(),
            SweepError::Interrupted { .. } => crate::stop::EXIT_CODE,
            SweepError::Output(_) => 1,
        }
    }
}
