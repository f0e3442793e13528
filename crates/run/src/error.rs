//! The run's error: the error of every layer below the run in one type,
//! with the exit code each maps to (2 for bad input, 1 for a failed run,
//! 130 for a signal). A sweep runs its cases through the pipeline and the
//! still, which return this error, so the sweep's error wraps it, not the
//! other way round; the face's `cli::Failure` holds either.

use crate::output::OutputError;
use crate::output::plots::PlotError;
use crate::output::video::VideoError;
use crate::render::RenderError;
use crate::scenario::ScenarioError;
use crate::sim::SimError;

/// Why a run failed. Bad input exits 2, anything else 1.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scenario or a flag was wrong.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The simulation failed.
    #[error(transparent)]
    Simulation(#[from] SimError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Rendering failed, or the request exceeds what the adapter can do.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// A stop signal arrived; everything written so far is complete.
    #[error("stopped by a signal after {frames} frames; every file written is complete{}", untouched_note(.untouched))]
    Interrupted {
        /// Frames written.
        frames: u64,
        /// Outputs not written because the stop came before their first
        /// frame or row: whatever was there is as it was.
        untouched: Vec<std::path::PathBuf>,
    },
    /// The frames asked for cannot fit in the free space of their disk.
    #[error(
        "{frames} frames into {} need at least {} but its disk has {} free: shorten the run, \
         lower --fps or --size, or draw fewer frames with --every",
        .path.display(), crate::output::human_bytes(*.needed as f64),
        crate::output::human_bytes(*.available as f64)
    )]
    WontFit {
        /// The frames folder.
        path: std::path::PathBuf,
        /// Frames planned.
        frames: u64,
        /// Fewest bytes they take.
        needed: u64,
        /// Free bytes on its file system.
        available: u64,
    },
    /// A figure could not be made.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The video could not be written, or cannot be (bad format, no ffmpeg).
    #[error(transparent)]
    Video(#[from] VideoError),
    /// The controller lost a vehicle (see `pipeline::flight`); every output
    /// was written whole.
    #[error("the controller lost {}: every output is written, but the flight failed (docs/files.md: a lost vehicle exits 1)", .0.join("; "))]
    Lost(Vec<String>),
}

impl Error {
    /// Process exit code: 2 for bad input, 1 for a failed run.
    pub fn exit_code(&self) -> u8 {
        // Whatever failed once a stop signal arrived (a FIFO's open given
        // up, a case cut short) failed because of it.
        if crate::stop::requested() {
            return crate::stop::EXIT_CODE;
        }
        match self {
            Error::Scenario(_) | Error::WontFit { .. } => 2,
            Error::Render(e) if e.is_bad_input() => 2,
            Error::Video(e) if e.is_bad_input() => 2,
            Error::Output(e) if e.is_bad_input() => 2,
            Error::Interrupted { .. } => crate::stop::EXIT_CODE,
            Error::Simulation(_)
            | Error::Lost(_)
            | Error::Output(_)
            | Error::Plot(_)
            | Error::Render(_)
            | Error::Video(_) => 1,
        }
    }
}

/// The end of the interrupted run's message: the outputs left as they were.
fn untouched_note(untouched: &[std::path::PathBuf]) -> String {
    if untouched.is_empty() {
        return String::new();
    }
    let names: Vec<String> = untouched.iter().map(|p| p.display().to_string()).collect();
    format!(
        "; not written, left as they were (the stop came before their first frame or row): {}",
        names.join(", ")
    )
}
