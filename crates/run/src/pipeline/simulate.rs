//! The simulation stage: drives the run into the CSV rows, the plot
//! series and the flights, and hands each sample to the render thread.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::mpsc::SyncSender;

use super::drive::{End, Sink, drive};
use super::flight::FlightWatch;
use super::with_size;
use crate::output::OutputError;
use crate::output::csv::CsvWriter;
use crate::output::plots::TimeSeries;
use crate::scenario::Scenario;
use crate::sim::world::CableStep;
use crate::sim::{StepSample, WorldSample};

/// What the simulation thread hands back.
pub(super) struct SimOutcome {
    pub(super) end: End,
    pub(super) csv: Result<Option<(PathBuf, u64)>, OutputError>,
    /// The CSV's path where a stop came before its first row (not written).
    pub(super) csv_untouched: Option<PathBuf>,
    /// The controlled vehicles' flights.
    pub(super) watch: FlightWatch,
    pub(super) series: Option<TimeSeries>,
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

/// The CSV as a sink: the rows of each sample, and, early in the run, its
/// projected size checked against its disk. A write that fails ends the
/// run; [`CsvSink::finish`] gives its error.
pub struct CsvSink {
    writer: CsvWriter,
    samples: u64,
    error: Option<OutputError>,
}

impl CsvSink {
    /// The rows of a run of `samples` samples, into `writer`.
    pub fn new(writer: CsvWriter, samples: u64) -> Self {
        CsvSink {
            writer,
            samples,
            error: None,
        }
    }

    /// The file completed, with its size, bytes; or the error that ended
    /// the run. The rows written before a failure or a stop are complete.
    pub fn finish(self) -> Result<(PathBuf, u64), OutputError> {
        match self.error {
            Some(e) => Err(e),
            None => self.writer.finish().map(with_size),
        }
    }
}

impl Sink for CsvSink {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        let written = self.writer.write(sample).and_then(|()| {
            if sample.index + 1 == PROJECT_AFTER_SAMPLES {
                check_csv_fits(&mut self.writer, self.samples)
            } else {
                Ok(())
            }
        });
        match written {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

/// The figures see every integration step, so that an event shorter than
/// a sample interval (a touchdown) is not lost.
impl Sink for TimeSeries {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        self.push_world(sample);
        ControlFlow::Continue(())
    }

    fn watches_steps(&self) -> bool {
        true
    }

    fn step(&mut self, step: &StepSample) {
        self.push_step(step);
    }

    fn cable_step(&mut self, step: &CableStep) {
        self.push_cable_step(step);
    }
}

/// The simulation stage: drives the run into the CSV rows, the plot
/// series, the flights and `riders`, and hands every sample to the render
/// thread through `feed`. Stops at a stop signal, or when the render
/// thread hangs up.
pub(super) fn simulate(
    scenario: &Scenario,
    csv: Option<CsvWriter>,
    mut series: Option<TimeSeries>,
    mut feed: Option<SyncSender<WorldSample>>,
    riders: &mut [&mut dyn Sink],
) -> SimOutcome {
    let mut csv = csv.map(|writer| CsvSink::new(writer, scenario.world.sample_count()));
    let mut watch = FlightWatch::default();
    let mut flights = |sample: &WorldSample| {
        watch.push(sample);
        ControlFlow::Continue(())
    };
    let mut sinks: Vec<&mut dyn Sink> = vec![&mut csv, &mut series, &mut flights];
    sinks.extend(riders.iter_mut().map(|r| &mut **r as &mut dyn Sink));
    sinks.push(&mut feed);
    let end = drive(scenario.simulation(), &mut sinks, crate::stop::flag());
    // Hang up first, so that the render thread finishes beside the CSV.
    drop(feed);
    if let (Some(series), Some(e)) = (series.as_mut(), &end.failure) {
        series.end_early(e);
    }
    // A stop before the first row leaves the old file as it was.
    let mut csv_untouched = None;
    let csv = match csv {
        Some(csv) if end.interrupted && csv.error.is_none() && csv.writer.rows() == 0 => {
            csv_untouched = Some(csv.writer.path().to_path_buf());
            Ok(None)
        }
        Some(csv) => csv.finish().map(Some),
        None => Ok(None),
    };
    SimOutcome {
        end,
        csv,
        csv_untouched,
        watch,
        series,
    }
}
