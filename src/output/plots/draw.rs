//! Drawing a figure with plotters, once for a PNG and once for an SVG, from
//! the same code; the font is the embedded DejaVu Sans.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{SPAN_BAND, at_fraction, linear_tick, y_range};
use super::text::CrispText;
use super::{PlotError, PlotSize};
use crate::output::AtomicFile;
use crate::output::png::{Channels, Speed, write_png};

/// The font family every text of a figure uses. The name is what the SVG
/// files ask for (a CSS font list, falling back to any sans-serif face);
/// the PNGs are rasterised with the embedded face registered under it, so
/// no system font is ever looked up.
const FONT_FAMILY: &str = "DejaVu Sans, sans-serif";

/// DejaVu Sans (licence in `assets/DejaVuSans-LICENSE.txt`).
pub(super) const FONT_BYTES: &[u8] = crate::assets::FONT_TTF;

/// Smallest value drawn on a log axis: exact zeros and anything below are
/// drawn here. It lies below double-precision roundoff of quantities of
/// order one (`eps = 2.2e-16`), so a point on it means "zero to machine
/// precision".
pub const LOG_FLOOR: f64 = 1e-17;

/// Line colours, in series order: the Okabe-Ito palette, readable by
/// colour-blind readers and in greyscale print.
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// One set of axes.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Y-axis label: quantity and unit.
    pub y_label: String,
    /// Logarithmic y axis.
    pub log: bool,
    /// The series: label and points `(t, y)`. Series of the same label in
    /// different panels share a legend entry and a colour.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Horizontal reference lines (limits), drawn dashed and labelled.
    pub guides: Vec<Guide>,
    /// Time spans marked for a series, as bars in its colour in a band
    /// above the data (one row per series, the first on top).
    pub spans: Vec<Span>,
}

/// A labelled horizontal line at a fixed value.
#[derive(Debug, Clone, PartialEq)]
pub struct Guide {
    /// Text drawn at the line's right end, above it.
    pub label: String,
    /// Where it is, in the panel's y unit.
    pub value: f64,
}

/// A stretch of time marked for one series of a panel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Index of the series in its panel.
    pub series: usize,
    /// Start, s.
    pub from: f64,
    /// End, s.
    pub to: f64,
}

/// A figure: a title, stacked panels sharing the time axis and the legend
/// (entry i is series i of every panel), and notes under the plot.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name without extension.
    pub stem: String,
    /// Title line.
    pub title: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Lines printed under the plot: what was dropped, floors, references.
    pub notes: Vec<String>,
    /// End of the time axis, s.
    pub t_end: f64,
}

impl Panel {
    /// An empty panel: no series, guides or spans.
    pub fn new(y_label: impl Into<String>, log: bool) -> Self {
        Panel {
            y_label: y_label.into(),
            log,
            series: Vec::new(),
            guides: Vec::new(),
            spans: Vec::new(),
        }
    }

    /// Whether two of the panel's lines have exactly the same points.
    fn has_coinciding_lines(&self) -> bool {
        let s = &self.series;
        (0..s.len()).any(|i| (i + 1..s.len()).any(|j| s[i].1 == s[j].1))
    }
}

fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

impl Figure {
    /// The legend's labels: every series label, in order of first
    /// appearance over the panels. A series' colour is its label's place.
    pub fn legend(&self) -> Vec<&str> {
        let mut labels: Vec<&str> = Vec::new();
        for (label, _) in self.panels.iter().flat_map(|p| &p.series) {
            if !labels.contains(&label.as_str()) {
                labels.push(label);
            }
        }
        labels
    }

    /// Whether any log panel has a value below [`LOG_FLOOR`].
    pub fn uses_floor(&self) -> bool {
        self.panels.iter().filter(|p| p.log).any(|p| {
            p.series
                .iter()
                .any(|(_, pts)| pts.iter().any(|&(_, y)| y < LOG_FLOOR))
        })
    }

    /// Append the notes the data call for: values on a log floor, lines
    /// drawn on top of each other.
    pub fn add_automatic_notes(&mut self) {
        if self.uses_floor() {
            self.notes.push(format!(
                "Log axis: values below {LOG_FLOOR:.0e}, exact zeros included, are drawn at {LOG_FLOOR:.0e}."
            ));
        }
        if self.panels.iter().any(Panel::has_coinciding_lines) {
            self.notes.push(
                "Lines that coincide are drawn wider the earlier they come in the legend, so each stays visible."
                    .to_string(),
            );
        }
    }

    /// Write `DIR/<stem>.png` and `DIR/<stem>.svg`, each under a temporary
    /// name until complete.
    pub fn write(&self, dir: &Path, size: PlotSize) -> Result<[PathBuf; 2], PlotError> {
        ensure_font()?;
        let (w, h) = (size.width, size.height);
        let png_path = dir.join(format!("{}.png", self.stem));
        let svg_path = dir.join(format!("{}.svg", self.stem));

        let mut pixels = vec![255u8; w as usize * h as usize * 3];
        {
            let root =
                CrispText(BitMapBackend::with_buffer(&mut pixels, (w, h))).into_drawing_area();
            self.draw(&root).map_err(|e| draw_error(&png_path, e))?;
            root.present().map_err(|e| draw_error(&png_path, e))?;
        }
        write_png(&png_path, w, h, &pixels, Channels::Rgb, Speed::Best)?;

        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
            self.draw(&root).map_err(|e| draw_error(&svg_path, e))?;
            root.present().map_err(|e| draw_error(&svg_path, e))?;
        }
        let mut file = AtomicFile::create(&svg_path)?;
        file.write_all(text.as_bytes())
            .map_err(|e| crate::output::OutputError::new(&svg_path, e))?;
        let svg = file.commit()?;
        Ok([png_path, svg])
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (w, h) = root.dim_in_pixel();
        // Sizes are set for 1200x800 and scale with the figure.
        let s = (f64::from(w) / 1200.0).min(f64::from(h) / 800.0);
        let px = |v: f64| (v * s).round().max(1.0) as u32;
        let font = |size: f64| (FONT_FAMILY, size * s).into_font();

        root.fill(&WHITE)?;
        let body = root.titled(&self.title, font(30.0).color(&BLACK))?;
        let body = body.margin(px(6.0), px(10.0), px(10.0), px(10.0));

        let note_style = font(17.0).color(&RGBColor(70, 70, 70));
        let line = f64::from(px(24.0));
        let (plot_area, notes_area) = if self.notes.is_empty() {
            (body, None)
        } else {
            let (_, body_h) = body.dim_in_pixel();
            let notes_h = (line * self.notes.len() as f64 + f64::from(px(8.0))) as u32;
            let (a, b) = body.split_vertically(body_h.saturating_sub(notes_h));
            (a, Some(b))
        };

        // The legend sits in its own column right of the axes, so it can
        // never hide data.
        let legend_style = font(20.0).color(&BLACK);
        let swatch = px(34.0);
        let gap = px(10.0);
        let labels = self.legend();
        let mut label_w = 0;
        for label in &labels {
            label_w = label_w.max(plot_area.estimate_text_size(label, &legend_style)?.0);
        }
        let legend_w = swatch + 3 * gap + label_w;
        let (plot_w, _) = plot_area.dim_in_pixel();
        let (axes_area, legend_area) =
            plot_area.split_horizontally(plot_w.saturating_sub(legend_w));

        let panels = axes_area.split_evenly((self.panels.len().max(1), 1));
        for (i, (panel, area)) in self.panels.iter().zip(&panels).enumerate() {
            let last = i + 1 == self.panels.len();
            let (lo, hi) = y_range(panel);
            let colours: Vec<RGBColor> = panel
                .series
                .iter()
                .map(|(label, _)| {
                    let entry = labels.iter().position(|l| l == label).unwrap_or(0);
                    PALETTE[entry % PALETTE.len()]
                })
                .collect();
            let look = Look {
                colours: &colours,
                with_time_label: last,
                scale: s,
            };
            if panel.log {
                self.draw_panel(area, panel, (lo..hi).log_scale(), &look)?;
            } else {
                self.draw_panel(area, panel, lo..hi, &look)?;
            }
        }

        let top = f64::from(px(30.0));
        for (i, label) in labels.iter().enumerate() {
            let y = (top + line * 1.2 * i as f64) as i32;
            let color = PALETTE[i % PALETTE.len()];
            let x0 = gap as i32;
            let half = px(2.5) as i32;
            legend_area.draw(&Rectangle::new(
                [(x0, y - half), (x0 + swatch as i32, y + half)],
                color.filled(),
            ))?;
            legend_area.draw(&Text::new(
                label.to_string(),
                (x0 + (swatch + gap) as i32, y),
                legend_style.pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
        }

        if let Some(area) = notes_area {
            for (i, note) in self.notes.iter().enumerate() {
                let y = (f64::from(px(4.0)) + line * i as f64) as i32;
                area.draw(&Text::new(
                    note.clone(),
                    (px(8.0) as i32, y),
                    note_style.clone(),
                ))?;
            }
        }
        Ok(())
    }

    fn draw_panel<DB: DrawingBackend, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        y_coord: Y,
        look: &Look,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let (with_time_label, s, log) = (look.with_time_label, look.scale, panel.log);
        let px = |v: f64| (v * s).round().max(1.0) as u32;
        let font = |size: f64| (FONT_FAMILY, size * s).into_font();
        let mut chart = ChartBuilder::on(area)
            .margin_top(px(8.0))
            .margin_right(px(12.0))
            .x_label_area_size(px(if with_time_label { 62.0 } else { 34.0 }))
            .y_label_area_size(px(118.0))
            .build_cartesian_2d(0.0..self.t_end.max(f64::MIN_POSITIVE), y_coord)?;

        let y_span = {
            let r = chart.y_range();
            (r.end - r.start).abs()
        };
        let y_format = move |v: &f64| {
            if log {
                format!("{v:.0e}")
            } else {
                linear_tick(*v, y_span)
            }
        };
        let x_format = |v: &f64| linear_tick(*v, self.t_end);
        let mut mesh = chart.configure_mesh();
        mesh.bold_line_style(RGBColor(205, 205, 205))
            .light_line_style(RGBColor(238, 238, 238))
            .max_light_lines(4)
            .label_style(font(18.0))
            .axis_desc_style(font(21.0))
            .y_desc(panel.y_label.as_str())
            .y_labels(if log { 12 } else { 8 })
            .x_labels(10)
            .y_label_formatter(&y_format)
            .x_label_formatter(&x_format);
        if with_time_label {
            mesh.x_desc("time t (s)");
        }
        mesh.draw()?;

        let n = panel.series.len();
        let stacked = panel.has_coinciding_lines();
        let t_end = self.t_end.max(f64::MIN_POSITIVE);
        let y = chart.y_range();
        // Span bars: row i of the band above the data for series i.
        let rows = panel.spans.iter().map(|m| m.series + 1).max().unwrap_or(0);
        let rows = rows.max(panel.series.len());
        for span in &panel.spans {
            let row = |k: f64| 1.0 - SPAN_BAND * (span.series as f64 + k) / rows as f64;
            let (top, bottom) = (row(0.15), row(0.85));
            let at = |f| at_fraction(y.start, y.end, f, log);
            let colour = look.colours.get(span.series).copied().unwrap_or(BLACK);
            let (from, to) = (span.from.clamp(0.0, t_end), span.to.clamp(0.0, t_end));
            chart.draw_series(std::iter::once(Rectangle::new(
                [(from, at(top)), (to, at(bottom))],
                colour.filled(),
            )))?;
        }
        for guide in &panel.guides {
            let style = BLACK.stroke_width(px(1.5));
            let line = [(0.0, guide.value), (t_end, guide.value)];
            chart.draw_series(DashedLineSeries::new(line, px(10.0), px(6.0), style))?;
            chart.draw_series(std::iter::once(Text::new(
                guide.label.clone(),
                (t_end, guide.value),
                font(17.0)
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Right, VPos::Bottom)),
            )))?;
        }
        for (i, (_, points)) in panel.series.iter().enumerate() {
            let color = look.colours.get(i).copied().unwrap_or(BLACK);
            let width = if stacked {
                2.0 + 2.5 * (n - 1 - i) as f64
            } else {
                2.0
            };
            let style = color.stroke_width(px(width));
            let floor = |&(t, y): &(f64, f64)| (t, if log { y.max(LOG_FLOOR) } else { y });
            chart.draw_series(LineSeries::new(points.iter().map(floor), style))?;
        }
        Ok(())
    }
}

/// How one panel is drawn: its series' colours, whether it carries the
/// time axis label, and the figure's scale (1 at 1200x800).
struct Look<'a> {
    colours: &'a [RGBColor],
    with_time_label: bool,
    scale: f64,
}

fn draw_error<E: std::error::Error + Send + Sync>(
    path: &Path,
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}
