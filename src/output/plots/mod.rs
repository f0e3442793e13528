//! Time-series figures and the integrator comparison, each written as PNG
//! and SVG (plotters, embedded DejaVu Sans). What each figure shows is in
//! `docs/plots.md`.
//!
//! Samples are streamed in and decimated on the fly (min/max per bucket,
//! [`MAX_POINTS_PER_SERIES`]), so memory stays flat for any run length.
//! Values that are not finite numbers are left out of their line, counted
//! and reported ([`Dropped`]); a run that ended early is plotted up to its
//! last finite sample, and the figures say so.

mod comparison;
mod draw;
pub mod series;
mod text;

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

pub use comparison::ComparisonPlot;
pub use draw::LOG_FLOOR;
use draw::{Figure, Panel};
pub use series::MAX_POINTS_PER_SERIES;
use series::{Series, Unwrap};

use super::OutputError;
use crate::sim::dynamics::Model;
use crate::sim::run::RunSpec;
use crate::sim::{Integrator, Invariants, Sample, SimError, VehicleParams, so3};

/// Size of every figure, pixels (the SVG's user units are the same).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotSize {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
}

impl PlotSize {
    /// 1200x800: a full-width report figure at 150 dpi is 8 x 5.3 inches.
    pub const DEFAULT: PlotSize = PlotSize {
        width: 1200,
        height: 800,
    };
    /// Smallest side accepted, px: below it the labels no longer fit.
    pub const MIN_SIDE: u32 = 240;
    /// Largest side accepted, px.
    pub const MAX_SIDE: u32 = 8000;
}

impl Default for PlotSize {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl fmt::Display for PlotSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

/// A `WIDTHxHEIGHT` that is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "plot size `{0}` is not WIDTHxHEIGHT in pixels with each side from {min} to {max} (e.g. 1200x800)",
    min = PlotSize::MIN_SIDE,
    max = PlotSize::MAX_SIDE
)]
pub struct InvalidPlotSize(pub String);

impl FromStr for PlotSize {
    type Err = InvalidPlotSize;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let range = PlotSize::MIN_SIDE..=PlotSize::MAX_SIDE;
        let (width, height) = crate::output::parse_wxh(s)
            .filter(|(w, h)| range.contains(w) && range.contains(h))
            .ok_or_else(|| InvalidPlotSize(s.to_string()))?;
        Ok(PlotSize { width, height })
    }
}

/// A figure that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file or its folder could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Plotters failed to draw.
    #[error("cannot draw {}: {message}", .path.display())]
    Draw {
        /// The figure's file.
        path: PathBuf,
        /// Plotters' description.
        message: String,
    },
    /// The embedded font did not load (a broken build).
    #[error("the embedded font assets/DejaVuSans.ttf is not a valid font")]
    Font,
}

/// Values of one quantity left out of its figure for not being finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Dropped {
    /// The figure's file stem.
    pub figure: String,
    /// The quantity's legend label.
    pub quantity: String,
    /// How many values were left out.
    pub count: u64,
    /// Time of the first, s.
    pub first_t: f64,
}

impl fmt::Display for Dropped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: dropped {} non-finite value{} of {}, the first at t = {:.6} s",
            self.figure,
            self.count,
            if self.count == 1 { "" } else { "s" },
            self.quantity,
            self.first_t
        )
    }
}

/// What writing the figures did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotReport {
    /// Files written, PNG then SVG for each figure.
    pub files: Vec<PathBuf>,
    /// Quantities that had non-finite values, and how many.
    pub dropped: Vec<Dropped>,
    /// Where the run ended before its duration (state non-finite), the
    /// time, s.
    pub ended_at: Option<f64>,
    /// Figures not drawn, and why.
    pub skipped: Vec<String>,
}

/// One figure's quantities while samples come in.
struct Group {
    stem: &'static str,
    quantity: &'static str,
    y_label: &'static str,
    log: bool,
    series: Vec<Series>,
}

impl Group {
    fn new(
        stem: &'static str,
        quantity: &'static str,
        y_label: &'static str,
        log: bool,
        labels: &[&str],
        expected: u64,
    ) -> Self {
        Group {
            stem,
            quantity,
            y_label,
            log,
            series: labels.iter().map(|l| Series::new(*l, expected)).collect(),
        }
    }

    fn push(&mut self, t: f64, values: &[f64]) {
        for (series, &v) in self.series.iter_mut().zip(values) {
            series.push(t, v);
        }
    }
}

/// File stems of the time-series figures, in the order they are written.
/// `drift` is written only where the run is torque-free and spinning.
pub const TIME_SERIES_FIGURES: [&str; 7] = [
    "position",
    "velocity",
    "body-rate",
    "attitude",
    "rotors",
    "orthogonality",
    "drift",
];

/// File stem of the integrator comparison figure.
pub const COMPARISON_FIGURE: &str = "integrator-comparison";

/// What the time-series figures are of: plain data about the run.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesSetup {
    /// Scenario name, for the titles.
    pub scenario: String,
    /// Integrator, for the titles.
    pub integrator: Integrator,
    /// Integration step used, s.
    pub step: f64,
    /// Output samples the run will give.
    pub samples: u64,
    /// Output samples per second of simulated time.
    pub fps: u32,
    /// The vehicle.
    pub params: VehicleParams,
    /// The invariants at t = 0 where the run is torque-free and spinning:
    /// then the drift figure is drawn.
    pub invariants: Option<Invariants>,
}

impl SeriesSetup {
    /// The setup of a run of `spec` named `scenario`.
    pub fn of(scenario: &str, spec: &RunSpec) -> Self {
        SeriesSetup {
            scenario: scenario.to_string(),
            integrator: spec.integrator,
            step: spec.step(),
            samples: spec.sample_count(),
            fps: spec.fps,
            params: spec.params,
            invariants: Invariants::of(spec, &Model::new(spec.params)),
        }
    }
}

/// The time-series figures of one run, filled sample by sample.
pub struct TimeSeries {
    scenario: String,
    integrator: Integrator,
    step: f64,
    samples: u64,
    t_end: f64,
    model: Model,
    invariants: Option<Invariants>,
    yaw: Unwrap,
    groups: Vec<Group>,
    ended_at: Option<f64>,
}

impl TimeSeries {
    /// Ready to take the samples of the run `setup` describes.
    pub fn new(setup: SeriesSetup) -> Self {
        let n = setup.samples;
        let model = Model::new(setup.params);
        let invariants = setup.invariants;
        let mut groups = vec![
            Group::new(
                "position",
                "Position",
                "position (m, inertial NED)",
                false,
                &["x (north)", "y (east)", "z (down)"],
                n,
            ),
            Group::new(
                "velocity",
                "Velocity",
                "velocity (m/s, inertial NED)",
                false,
                &["vx (north)", "vy (east)", "vz (down)"],
                n,
            ),
            Group::new(
                "body-rate",
                "Body rates",
                "body angular velocity ω (rad/s, body frame)",
                false,
                &["ω1 (nose)", "ω2 (starboard)", "ω3 (down)"],
                n,
            ),
            Group::new(
                "attitude",
                "Attitude",
                "ZYX Euler angles (deg)",
                false,
                &["roll φ", "pitch θ", "yaw ψ (unwrapped)"],
                n,
            ),
            Group::new(
                "rotors",
                "Rotor speeds",
                "rotor speed Ω (rpm)",
                false,
                &[
                    "Ω1 front-right",
                    "Ω2 front-left",
                    "Ω3 rear-left",
                    "Ω4 rear-right",
                ],
                n,
            ),
            Group::new(
                "orthogonality",
                "Orthogonality of R",
                "largest entry of |RᵀR − I|",
                true,
                &["|RᵀR − I|"],
                n,
            ),
        ];
        if invariants.is_some() {
            groups.push(Group::new(
                "drift",
                "Drift of the torque-free invariants",
                "relative drift",
                true,
                &["energy |E − E₀| / E₀", "momentum |L − L₀| / |L₀|"],
                n,
            ));
        }
        TimeSeries {
            scenario: setup.scenario,
            integrator: setup.integrator,
            step: setup.step,
            samples: n,
            t_end: (n.saturating_sub(1)) as f64 / f64::from(setup.fps),
            model,
            invariants,
            yaw: Unwrap::default(),
            groups,
            ended_at: None,
        }
    }

    /// Take one sample. Any of its values may be non-finite: those are
    /// left out of their lines and reported.
    pub fn push(&mut self, sample: &Sample) {
        let t = sample.t;
        let s = &sample.state;
        let [roll, pitch, yaw] = so3::to_euler_zyx(&s.rotation);
        let yaw = self.yaw.next(yaw);
        let rpm = sample.rotor_rpm;
        let drift = self.invariants.map(|inv| inv.drift(&self.model, s));
        let values: [&[f64]; 6] = [
            s.position.as_slice(),
            s.velocity.as_slice(),
            s.body_rate.as_slice(),
            &[roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()],
            &rpm,
            &[s.orthogonality_error()],
        ];
        for (group, v) in self.groups.iter_mut().zip(values) {
            group.push(t, v);
        }
        if let (Some((energy, momentum)), Some(group)) = (drift, self.groups.get_mut(6)) {
            group.push(t, &[energy, momentum]);
        }
    }

    /// Note that the run stopped with `error` (the figures then end at its
    /// last finite sample and say so).
    pub fn end_early(&mut self, error: &SimError) {
        let SimError::NonFinite { t } = error;
        self.ended_at = Some(*t);
    }

    /// Write every figure into `dir` (created if missing).
    pub fn write(self, dir: &Path, size: PlotSize) -> Result<PlotReport, PlotError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
        let mut report = PlotReport {
            ended_at: self.ended_at,
            ..PlotReport::default()
        };
        if self.invariants.is_none() {
            report.skipped.push(
                "drift: not drawn, the run is not torque-free and spinning, so energy and angular momentum are not invariants"
                    .to_string(),
            );
        }
        let mut common_notes = Vec::new();
        if let Some(t) = self.ended_at {
            common_notes.push(format!(
                "The run stopped at t = {t:.4} s: its state became non-finite. Lines end at the last finite sample."
            ));
        }
        if self.samples > MAX_POINTS_PER_SERIES {
            common_notes.push(decimation_note(self.samples));
        }
        let suffix = format!(
            "{} ({}, h = {:.3e} s)",
            self.scenario, self.integrator, self.step
        );
        for group in self.groups {
            let mut notes = common_notes.clone();
            let mut series = Vec::new();
            for s in group.series {
                if let Some((count, first_t)) = s.dropped() {
                    let d = Dropped {
                        figure: group.stem.to_string(),
                        quantity: s.label.clone(),
                        count,
                        first_t,
                    };
                    notes.push(format!(
                        "Left out, not finite: {count} value{} of {}, from t = {first_t:.4} s.",
                        if count == 1 { "" } else { "s" },
                        d.quantity
                    ));
                    report.dropped.push(d);
                }
                series.push(s.finish());
            }
            let mut figure = Figure {
                stem: group.stem.to_string(),
                title: format!("{} — {suffix}", group.quantity),
                panels: vec![Panel {
                    y_label: group.y_label.to_string(),
                    log: group.log,
                    series,
                }],
                notes,
                t_end: self.t_end,
            };
            figure.add_automatic_notes();
            report.files.extend(figure.write(dir, size)?);
        }
        Ok(report)
    }
}

pub(super) fn decimation_note(samples: u64) -> String {
    format!(
        "{samples} samples: each line keeps the smallest and largest value of every {} consecutive samples.",
        samples.div_ceil(MAX_POINTS_PER_SERIES / 2)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::sim::Simulation;

    #[test]
    fn plot_size_parses_and_checks_its_sides() {
        assert_eq!(
            "640x480".parse::<PlotSize>(),
            Ok(PlotSize {
                width: 640,
                height: 480
            })
        );
        assert!("640".parse::<PlotSize>().is_err());
        assert!("100x480".parse::<PlotSize>().is_err());
        assert!("640x99999".parse::<PlotSize>().is_err());
    }

    #[test]
    fn nan_values_are_dropped_and_reported_not_plotted() {
        let scenario = Scenario::built_in("spin").unwrap().unwrap();
        let mut plots = TimeSeries::new(SeriesSetup::of(&scenario.name, &scenario.spec));
        let samples: Vec<Sample> = Simulation::new(&scenario.spec)
            .take(10)
            .map(Result::unwrap)
            .collect();
        for (k, sample) in samples.iter().enumerate() {
            let mut sample = *sample;
            if k >= 6 {
                sample.state.position.x = f64::NAN;
            }
            plots.push(&sample);
        }
        let dir = tempfile::tempdir().unwrap();
        let report = plots.write(dir.path(), "320x240".parse().unwrap()).unwrap();
        assert_eq!(
            report.dropped,
            vec![Dropped {
                figure: "position".into(),
                quantity: "x (north)".into(),
                count: 4,
                first_t: samples[6].t,
            }]
        );
        assert_eq!(report.files.len(), 2 * TIME_SERIES_FIGURES.len());
    }
}
