//! Time-series figures and the integrator comparison, each written as PNG
//! and SVG (plotters, embedded DejaVu Sans). What each figure shows is in
//! `docs/plots.md`.
//!
//! Every integration step is streamed in (not only the output samples, so
//! that an event shorter than a sample interval, a touchdown, is not lost)
//! and decimated on the fly (min/max per bucket, [`MAX_POINTS_PER_SERIES`]),
//! so memory stays flat for any run length.
//! Values that are not finite numbers are left out of their line, counted
//! and reported ([`Dropped`]); a run that ended early is plotted up to its
//! last finite sample, and the figures say so.

mod axes;
mod comparison;
mod control;
mod draw;
mod environment;
mod panel;
pub mod raster;
pub mod series;
mod time_series;
mod world;

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

pub use comparison::ComparisonPlot;
pub use control::{CONTROL_FIGURES, ControlSetup};
pub use draw::{LOG_FLOOR, Points};
pub use environment::{ENVIRONMENT_FIGURES, EnvironmentSetup};
pub use series::MAX_POINTS_PER_SERIES;
pub use time_series::{SeriesSetup, TimeSeries};
pub use world::{WORLD_FIGURES, WorldSetup, swing_angle};

use super::OutputError;
use crate::print::PrintWidth;

/// Size of every figure: pixels (the SVG's user units are the same), and
/// the width it is printed at, which sets its fonts and lines in points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotSize {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// Printed width (`--print-width`): the text is 6 to 8 pt and the
    /// lines 1 pt at it.
    pub print: PrintWidth,
}

impl PlotSize {
    /// 1200x800 printed one column wide (8.5 cm, 359 dpi).
    pub const DEFAULT: PlotSize = PlotSize {
        width: 1200,
        height: 800,
        print: PrintWidth::COLUMN,
    };
    /// Smallest side accepted, px: below it the labels no longer fit.
    pub const MIN_SIDE: u32 = 240;
    /// Largest side accepted, px.
    pub const MAX_SIDE: u32 = 8000;

    /// The same pixels printed `print` wide.
    pub fn printed(self, print: PrintWidth) -> PlotSize {
        PlotSize { print, ..self }
    }

    /// Pixels per point (1/72 in) at the printed width.
    pub fn px_per_point(&self) -> f64 {
        self.print.px_per_point(self.width)
    }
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
        let (width, height) = crate::parse_wxh(s)
            .filter(|(w, h)| range.contains(w) && range.contains(h))
            .ok_or_else(|| InvalidPlotSize(s.to_string()))?;
        Ok(PlotSize {
            width,
            height,
            ..PlotSize::DEFAULT
        })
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
    /// The largest drift of each quantity a world's `world-drift` figure
    /// shows, over every sample (not only the points kept for plotting);
    /// empty where it is not drawn.
    pub drifts: Vec<Drift>,
}

/// The largest drift of one conserved quantity of a world.
#[derive(Debug, Clone, PartialEq)]
pub struct Drift {
    /// The quantity's legend label, e.g. `energy |E − E₀| / ΣE₀`.
    pub quantity: String,
    /// The largest of its finite values, relative (or absolute where its
    /// scale is 0, see `docs/plots.md`).
    pub largest: f64,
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

/// Every figure `--plots` may write: the time series, then the
/// closed-loop figures, then the environment's, then a world's (the
/// lists, joined here, so that each name is written once).
pub const PLOTS_FIGURES: [&str;
    TIME_SERIES_FIGURES.len()
        + CONTROL_FIGURES.len()
        + ENVIRONMENT_FIGURES.len()
        + WORLD_FIGURES.len()] = {
    const LISTS: [&[&str]; 4] = [
        &TIME_SERIES_FIGURES,
        &CONTROL_FIGURES,
        &ENVIRONMENT_FIGURES,
        &WORLD_FIGURES,
    ];
    let mut all = [""; TIME_SERIES_FIGURES.len()
        + CONTROL_FIGURES.len()
        + ENVIRONMENT_FIGURES.len()
        + WORLD_FIGURES.len()];
    let (mut i, mut list) = (0, 0);
    while list < LISTS.len() {
        let mut j = 0;
        while j < LISTS[list].len() {
            all[i] = LISTS[list][j];
            i += 1;
            j += 1;
        }
        list += 1;
    }
    all
};

/// File stem of the integrator comparison figure.
pub const COMPARISON_FIGURE: &str = "integrator-comparison";

/// The kept points of each of `series` of the figure `stem`, with a note
/// in `notes` and an entry in `dropped` for each that had non-finite values.
fn finish_series(
    stem: &str,
    series: Vec<series::Series>,
    notes: &mut Vec<String>,
    dropped: &mut Vec<Dropped>,
) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut kept = Vec::with_capacity(series.len());
    for s in series {
        if let Some((count, first_t)) = s.dropped() {
            notes.push(format!(
                "Left out, not finite: {count} value{} of {}, from t = {first_t:.4} s.",
                if count == 1 { "" } else { "s" },
                s.label
            ));
            dropped.push(Dropped {
                figure: stem.to_string(),
                quantity: s.label.clone(),
                count,
                first_t,
            });
        }
        let (bucket, count) = s.decimation();
        let note = decimation_note(bucket, count);
        if bucket > 1 && !notes.contains(&note) {
            notes.push(note);
        }
        kept.push(s.finish());
    }
    kept
}

/// The figures of one run as they are made: each titled `quantity —
/// title_suffix`, its notes those every figure of the run carries
/// (`common`), then its series' (by [`finish_series`]), then its own; its
/// time axis ending at `t_end`.
pub(super) struct Figures<'a> {
    /// What follows the quantity in every title.
    pub(super) title_suffix: &'a str,
    common: &'a [String],
    t_end: f64,
    dropped: &'a mut Vec<Dropped>,
    /// The figures made so far, in order.
    pub(super) made: Vec<draw::Figure>,
}

impl<'a> Figures<'a> {
    /// None made yet; what is left out for not being finite goes into
    /// `dropped`.
    pub(super) fn new(
        title_suffix: &'a str,
        common: &'a [String],
        t_end: f64,
        dropped: &'a mut Vec<Dropped>,
    ) -> Self {
        Figures {
            title_suffix,
            common,
            t_end,
            dropped,
            made: Vec::new(),
        }
    }

    /// Make the figure `stem` of `quantity` with `panels` and the notes
    /// `own` last.
    pub(super) fn add(
        &mut self,
        stem: &str,
        quantity: &str,
        panels: Vec<(draw::Panel, Vec<series::Series>)>,
        own: &[&str],
    ) {
        let mut notes = self.common.to_vec();
        let panels = panels
            .into_iter()
            .map(|(panel, series)| draw::Panel {
                series: finish_series(stem, series, &mut notes, self.dropped),
                ..panel
            })
            .collect();
        notes.extend(own.iter().map(|note| note.to_string()));
        self.made.push(draw::Figure {
            stem: stem.to_string(),
            title: format!("{quantity} — {}", self.title_suffix),
            panels,
            notes,
            t_end: self.t_end,
        });
    }
}

/// The note of a line of `count` values that keeps the smallest and the
/// largest of every `bucket` consecutive ones.
pub(super) fn decimation_note(bucket: u64, count: u64) -> String {
    format!(
        "{count} values a line: each line keeps the smallest and largest of every {bucket} consecutive ones, so no peak is lost."
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plots_figures_are_the_time_series_then_the_closed_loop_then_the_environment_then_the_world_ones()
     {
        let all: Vec<&str> = TIME_SERIES_FIGURES
            .iter()
            .chain(&CONTROL_FIGURES)
            .chain(&ENVIRONMENT_FIGURES)
            .chain(&WORLD_FIGURES)
            .copied()
            .collect();
        assert_eq!(all, PLOTS_FIGURES);
    }

    #[test]
    fn plot_size_parses_and_checks_its_sides() {
        assert_eq!(
            "640x480".parse::<PlotSize>(),
            Ok(PlotSize {
                width: 640,
                height: 480,
                print: PrintWidth::COLUMN,
            })
        );
        assert!("640".parse::<PlotSize>().is_err());
        assert!("100x480".parse::<PlotSize>().is_err());
        assert!("640x99999".parse::<PlotSize>().is_err());
    }
}
