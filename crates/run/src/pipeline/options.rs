//! What a run is asked to do, and what it did: plain data the face builds
//! and reads; the run's stages take nothing else.

use std::path::PathBuf;
use std::time::Duration;

use crate::output::frames::WriteStats;
use crate::output::plots::{PlotReport, PlotSize};
use crate::render::{RenderOptions, RenderTimings};
use crate::sim::SimError;
use crate::sim::run::RunStats;
use crate::sim::world::WorldStats;

/// Which samples become frames: from `start` on, every `every`-th. (The end
/// of the selection is the end of the run: `--end` shortens the simulation.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameSelection {
    /// First simulated time drawn, s.
    pub start: f64,
    /// Draw one sample in this many.
    pub every: u64,
}

impl Default for FrameSelection {
    fn default() -> Self {
        FrameSelection {
            start: 0.0,
            every: 1,
        }
    }
}

impl FrameSelection {
    /// Index of the first sample drawn at `fps`.
    pub(super) fn first_index(&self, fps: u32) -> u64 {
        // The 1e-9 keeps a start that falls on a sample (0.5 s at 60 fps)
        // from rounding up to the next one.
        (self.start * f64::from(fps) - 1e-9).ceil().max(0.0) as u64
    }

    /// Number of frames drawn from `samples` samples at `fps`.
    pub fn frame_count(&self, samples: u64, fps: u32) -> u64 {
        samples
            .saturating_sub(self.first_index(fps))
            .div_ceil(self.every)
    }

    pub(super) fn draws(&self, index: u64, first: u64) -> bool {
        index >= first && (index - first).is_multiple_of(self.every)
    }

    /// `start` if it lies in a run that ends at `end`: from 0 to `end`, s.
    pub fn check_start(start: f64, end: f64) -> Result<f64, StartOutside> {
        if start >= 0.0 && start <= end {
            Ok(start)
        } else {
            Err(StartOutside { start, end })
        }
    }

    /// `every` if a selection can draw one sample in that many: 1 or more.
    pub fn check_every(every: u64) -> Result<u64, NoSamples> {
        if every >= 1 {
            Ok(every)
        } else {
            Err(NoSamples(every))
        }
    }
}

/// An `every` of no samples ([`FrameSelection::check_every`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("expected a whole number of samples, 1 or more (1 draws every sample), not {0}")]
pub struct NoSamples(pub u64);

/// A first time drawn outside the run ([`FrameSelection::check_start`]).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error(
    "start must be from 0 s to the end of the run, {} s; got {}",
    crate::scenario::Num(*.end),
    crate::scenario::Num(*.start)
)]
pub struct StartOutside {
    /// The start asked for, s.
    pub start: f64,
    /// The run's end, s.
    pub end: f64,
}

/// What a run writes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outputs {
    /// Trajectory CSV.
    pub csv: Option<PathBuf>,
    /// Time-series figures into this folder, at this size.
    pub plots: Option<(PathBuf, PlotSize)>,
    /// PNG sequence and manifest into this folder.
    pub frames: Option<PathBuf>,
    /// Video file: .mp4, .webm or .gif.
    pub video: Option<PathBuf>,
}

impl Outputs {
    /// True when the run draws pictures.
    pub fn renders(&self) -> bool {
        self.frames.is_some() || self.video.is_some()
    }
}

/// How to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// What to write.
    pub outputs: Outputs,
    /// Which samples become frames.
    pub selection: FrameSelection,
    /// Size, view, camera, background and backend.
    pub render: RenderOptions,
    /// PNG encoder threads (at least one).
    pub workers: usize,
    /// Print the adapter, a progress bar and the summary to stderr.
    pub verbose: bool,
}

/// One encoder thread per core.
pub fn default_workers() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct RunReport {
    /// Figures of the simulation (of the whole world: see
    /// [`WorldSimulation::stats`](crate::sim::WorldSimulation::stats)).
    pub stats: RunStats,
    /// Each vehicle's own figures, in the world's order.
    pub vehicle_stats: Vec<RunStats>,
    /// The cables' figures (jerks, slackenings, energy lost), where the
    /// world has cables.
    pub world_stats: Option<WorldStats>,
    /// Frames drawn (each written to every picture output).
    pub frames: u64,
    /// Wall time of the whole run, from the first pass to the last file.
    pub wall: Duration,
    /// Time spent stepping the simulation (the main pass; the first pass
    /// for the camera costs about as much again).
    pub simulate: Duration,
    /// Samples simulated, all passes together (the first pass for the
    /// camera, where the run draws, is one; what rides it costs none).
    pub simulated_samples: u64,
    /// Renderer: geometry build, submit and read-back.
    pub render: RenderTimings,
    /// PNG encoder threads.
    pub write: WriteStats,
    /// Files written, with their sizes in bytes (a frame folder counts
    /// once, with all its files).
    pub written: Vec<(PathBuf, u64)>,
    /// Outputs asked for but not written, because a stop came before their
    /// first frame or row: whatever was at the path is as it was.
    pub untouched: Vec<PathBuf>,
    /// The figures, where asked for.
    pub plots: Option<PlotReport>,
    /// Set when a stop signal ended the run early.
    pub interrupted: bool,
    /// Each controlled vehicle's flight (largest error and tilt).
    pub flights: Vec<super::flight::Flight>,
    /// `name why` of each vehicle the controller lost (see
    /// [`super::flight`]); the run then exits 1, its outputs whole.
    pub lost: Vec<String>,
    /// Set when the state became non-finite; everything before is written.
    pub failure: Option<SimError>,
}

impl RunReport {
    /// Frames per second of wall time, end to end.
    pub fn fps(&self) -> f64 {
        self.frames as f64 / self.wall.as_secs_f64().max(1e-9)
    }

    /// Bytes written, all files together.
    pub fn bytes(&self) -> u64 {
        self.written.iter().map(|(_, b)| b).sum()
    }
}
