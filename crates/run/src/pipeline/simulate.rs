//! The simulation stage: steps the run, writes the CSV rows, collects the
//! plot series and hands each sample to the render thread.

use std::path::PathBuf;
use std::sync::mpsc::SyncSender;
use std::time::{Duration, Instant};

use super::FrameSelection;
use super::flight::FlightWatch;
use super::with_size;
use crate::output::OutputError;
use crate::output::csv::CsvWriter;
use crate::output::plots::TimeSeries;
use crate::scenario::Scenario;
use crate::sim::run::RunStats;
use crate::sim::world::{CableStep, StepWatch, WorldStats};
use crate::sim::{SimError, StepSample, WorldSample};

/// What the simulation thread hands back.
pub(super) struct SimOutcome {
    pub(super) stats: RunStats,
    pub(super) vehicle_stats: Vec<RunStats>,
    pub(super) world_stats: Option<WorldStats>,
    pub(super) busy: Duration,
    pub(super) csv: Result<Option<(PathBuf, u64)>, OutputError>,
    /// The CSV's path where a stop came before its first row (not written).
    pub(super) csv_untouched: Option<PathBuf>,
    /// The controlled vehicles' flights.
    pub(super) watch: FlightWatch,
    pub(super) series: Option<TimeSeries>,
    pub(super) failure: Option<SimError>,
    pub(super) interrupted: bool,
}

/// Samples after which the CSV's size is projected from what they took
/// and checked against its disk's free space: a few milliseconds into the
/// run, long before a file too large for its disk has filled it.
const PROJECT_AFTER_SAMPLES: u64 = 2000;

/// Refuse a CSV (a regular file; not standard output or a FIFO) whose rows
/// so far, scaled to the run's `samples`, would not fit in the free space
/// of its disk, rather than start writing a file that cannot be finished.
/// The partial file is removed; the old one stays.
fn check_csv_fits(writer: &mut CsvWriter, samples: u64) -> Result<(), OutputError> {
    use crate::output::atomic::Target;
    let Ok(Target::Replace(file)) = Target::of(writer.path()) else {
        return Ok(());
    };
    let rows = writer.rows().max(1);
    let per_sample = rows as f64 / PROJECT_AFTER_SAMPLES as f64;
    let bytes = writer.bytes_written()? as f64;
    let total_rows = (samples as f64 * per_sample).round();
    let needed = bytes / rows as f64 * total_rows;
    let Some(available) = super::plan::available_bytes(&file) else {
        return Ok(());
    };
    if needed > available as f64 {
        return Err(OutputError::WontFit {
            path: writer.path().to_path_buf(),
            rows: total_rows as u64,
            per_row: (bytes / rows as f64) as u64,
            needed: needed as u64,
            available,
        });
    }
    Ok(())
}

/// The simulation stage: steps the run, writes the CSV rows and collects
/// the plot series, and hands every sample (marked when it is drawn) to the
/// render thread. Stops at a stop signal, or when the render thread hangs up.
pub(super) fn simulate(
    scenario: &Scenario,
    mut csv: Option<CsvWriter>,
    mut series: Option<TimeSeries>,
    sender: Option<SyncSender<(WorldSample, bool)>>,
    selection: FrameSelection,
) -> SimOutcome {
    let mut busy = Duration::ZERO;
    let mut simulation = scenario.simulation().with_stop(crate::stop::flag());
    let first = selection.first_index(scenario.spec().fps);
    let mut failure = None;
    let mut csv_error = None;
    let mut interrupted = false;
    let mut watch = FlightWatch::default();
    loop {
        if crate::stop::requested() {
            interrupted = true;
            break;
        }
        let t0 = Instant::now();
        // The figures see every integration step, so that an event
        // shorter than a sample interval (a touchdown) is not lost.
        // Their time is left out of the stepping's.
        let mut plotting = Duration::ZERO;
        let next = match series.as_mut() {
            Some(series) => simulation.next_watched(&mut Timed {
                series,
                plotting: &mut plotting,
            }),
            None => simulation.next(),
        };
        busy += t0.elapsed().saturating_sub(plotting);
        let Some(next) = next else {
            // A stop inside a long sample interval ends the iterator too.
            interrupted = simulation.stats().stopped;
            break;
        };
        let sample = match next {
            Ok(sample) => sample,
            Err(e) => {
                if let Some(series) = series.as_mut() {
                    series.end_early(&e);
                }
                failure = Some(e);
                break;
            }
        };
        let index = sample.index;
        if let Some(writer) = csv.as_mut() {
            let written = writer.write(&sample).and_then(|()| {
                if index + 1 == PROJECT_AFTER_SAMPLES {
                    check_csv_fits(writer, scenario.world.sample_count())
                } else {
                    Ok(())
                }
            });
            if let Err(e) = written {
                csv_error = Some(e);
                break;
            }
        }
        if let Some(series) = series.as_mut() {
            series.push_world(&sample);
        }
        watch.push(&sample);
        if let Some(sender) = &sender
            && sender
                .send((sample, selection.draws(index, first)))
                .is_err()
        {
            break; // the render thread stopped: its error says why
        }
    }
    drop(sender);
    // The rows written before a failure or a stop are complete: keep them.
    // A stop before the first row leaves the old file as it was.
    let mut csv_untouched = None;
    let csv = match (csv_error, csv) {
        (Some(e), _) => Err(e),
        (None, Some(writer)) if interrupted && writer.rows() == 0 => {
            csv_untouched = Some(writer.path().to_path_buf());
            Ok(None)
        }
        (None, Some(writer)) => writer.finish().map(|path| Some(with_size(path))),
        (None, None) => Ok(None),
    };
    SimOutcome {
        stats: simulation.stats(),
        vehicle_stats: simulation.vehicle_stats(),
        world_stats: (!scenario.world.cables.is_empty()).then(|| simulation.world_stats()),
        busy,
        csv,
        csv_untouched,
        watch,
        series,
        failure,
        interrupted,
    }
}

/// The figures told every integration step, timed.
struct Timed<'a> {
    series: &'a mut TimeSeries,
    plotting: &'a mut Duration,
}

impl StepWatch for Timed<'_> {
    fn vehicle_step(&mut self, step: &StepSample) {
        let t = Instant::now();
        self.series.push_step(step);
        *self.plotting += t.elapsed();
    }

    fn cable_step(&mut self, step: &CableStep) {
        let t = Instant::now();
        self.series.push_cable_step(step);
        *self.plotting += t.elapsed();
    }
}
