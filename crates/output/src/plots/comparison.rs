//! The integrator comparison figure: attitude and position error against
//! time, log axes, one line per integrator. It is handed the errors (the
//! sink of [`crate::sim::compare::compare_integrators`]) and then the
//! comparison's summary; it runs nothing itself.

use std::path::Path;

use super::draw::{Figure, Panel};
use super::series::Series;
use super::{
    COMPARISON_FIGURE, Dropped, OutputError, PlotError, PlotReport, PlotSize, decimation_note,
};
use crate::sim::Integrator;
use crate::sim::compare::{Comparison, ErrorSample};

/// The comparison figure's lines, filled error sample by error sample.
///
/// ```text
/// let mut plot = ComparisonPlot::new(&scenario.name, spec.sample_count(), spec.fps);
/// let comparison = compare_integrators(spec, |i, e| plot.push(i, e));
/// let report = plot.write(&comparison, dir, size)?;
/// ```
pub struct ComparisonPlot {
    scenario: String,
    samples: u64,
    fps: u32,
    attitude: Vec<Series>,
    position: Vec<Series>,
}

impl ComparisonPlot {
    /// Ready for the errors of a run of `scenario` with `samples` output
    /// samples at `fps`.
    pub fn new(scenario: &str, samples: u64, fps: u32) -> Self {
        let attitude: Vec<Series> = Integrator::ALL
            .iter()
            .map(|i| Series::new(series_label(*i), samples))
            .collect();
        ComparisonPlot {
            scenario: scenario.to_string(),
            samples,
            fps,
            position: attitude.clone(),
            attitude,
        }
    }

    /// Take the errors of `integrator` at one output time.
    pub fn push(&mut self, integrator: Integrator, error: &ErrorSample) {
        let k = Integrator::ALL
            .iter()
            .position(|&x| x == integrator)
            .unwrap_or(0);
        self.attitude[k].push(error.t, error.attitude);
        self.position[k].push(error.t, error.position);
    }

    /// Write the figure, with `comparison`'s references and end times in
    /// its notes, into `dir` (created if missing).
    pub fn write(
        self,
        comparison: &Comparison,
        dir: &Path,
        size: PlotSize,
    ) -> Result<PlotReport, PlotError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
        let mut report = PlotReport {
            ended_at: comparison.reference_ended_at,
            ..PlotReport::default()
        };
        let mut notes = vec![
            format!("Attitude reference: {}.", comparison.attitude_reference),
            format!("Position reference: {}.", comparison.position_reference),
        ];
        if let Some(t) = comparison.reference_ended_at {
            notes.push(format!(
                "The reference run became non-finite at t = {t:.4} s; errors end there."
            ));
        }
        for run in &comparison.runs {
            if let Some(t) = run.ended_at {
                notes.push(format!(
                    "{} became non-finite at t = {t:.4} s; its lines end there.",
                    run.integrator
                ));
            }
        }
        let mut panels = Vec::new();
        for (quantity, y_label, series) in [
            (
                "attitude error",
                "attitude error ∠(R_refᵀR) (rad)",
                self.attitude,
            ),
            (
                "position error",
                "position error |x − x_ref| (m)",
                self.position,
            ),
        ] {
            let mut kept = Vec::new();
            for s in series {
                if let Some((count, first_t)) = s.dropped() {
                    let d = Dropped {
                        figure: COMPARISON_FIGURE.to_string(),
                        quantity: format!("{quantity} of {}", s.label),
                        count,
                        first_t,
                    };
                    notes.push(format!("Left out, not finite: {d}."));
                    report.dropped.push(d);
                }
                let (bucket, count) = s.decimation();
                let note = decimation_note(bucket, count);
                if bucket > 1 && !notes.contains(&note) {
                    notes.push(note);
                }
                kept.push(s.finish());
            }
            panels.push(Panel {
                series: kept,
                ..Panel::new(y_label, true)
            });
        }
        let mut figure = Figure {
            stem: COMPARISON_FIGURE.to_string(),
            title: format!(
                "Integrator error — {}, every scheme at h = {:.3e} s",
                self.scenario, comparison.step
            ),
            panels,
            notes,
            t_end: (self.samples.saturating_sub(1)) as f64 / f64::from(self.fps),
        };
        figure.add_automatic_notes();
        report.files.extend(figure.write(dir, size)?);
        Ok(report)
    }
}

fn series_label(integrator: Integrator) -> String {
    let order = match integrator.order() {
        1 => "1st",
        2 => "2nd",
        3 => "3rd",
        _ => "4th",
    };
    format!("{integrator} ({order} order)")
}
