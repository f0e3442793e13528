//! Drawing a figure with plotters into an SVG, and its PNG rasterised from
//! that SVG (`raster.rs`), so the two are one drawing; the font is the
//! embedded DejaVu Sans. Every font and line is sized in points for the
//! printed width ([`PlotSize::print`]): see [`Points`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{linear_tick, y_range};
use super::panel::{Look, wrap};
use super::{PlotError, PlotSize};
use crate::AtomicFile;
use crate::png::{Channels, Speed, write_png};

/// The font family every text of a figure uses. The name is what the SVG
/// files ask for (a CSS font list, falling back to any sans-serif face);
/// the PNGs are rasterised with the embedded face registered under it, so
/// no system font is ever looked up.
pub(super) const FONT_FAMILY: &str = "DejaVu Sans, sans-serif";

/// DejaVu Sans (licence in `assets/DejaVuSans-LICENSE.txt`).
pub(super) const FONT_BYTES: &[u8] = crate::assets::FONT_TTF;

/// Smallest value drawn on a log axis: exact zeros and anything below are
/// drawn here. It lies below double-precision roundoff of quantities of
/// order one (`eps = 2.2e-16`), so a point on it means "zero to machine
/// precision".
pub const LOG_FLOOR: f64 = 1e-17;

/// Line colour of series `i`: [`crate::palette::SERIES`] (x, y, z are the
/// pictures' axes 1, 2, 3), repeating.
pub(super) fn series_colour(i: usize) -> RGBColor {
    let [r, g, b] = crate::palette::SERIES[i % crate::palette::SERIES.len()];
    RGBColor(r, g, b)
}

/// The sizes of a figure's text and lines, points (1/72 in) at its printed
/// width: they read well at one column (8.5 cm, the default).
pub struct Points;

impl Points {
    /// Tick labels.
    pub const TICK: f64 = 7.0;
    /// Axis labels and the title.
    pub const LABEL: f64 = 8.0;
    /// Legend entries, guide labels and notes.
    pub const LEGEND: f64 = 6.0;
    /// Data lines.
    pub const LINE: f64 = 1.0;
    /// Guide lines (limits), dashed.
    pub const GUIDE: f64 = 0.75;
}

/// Height under the last panel's axes for the time axis' ticks and
/// label, pt; under the others, for their tick marks.
pub(super) const TIME_AXIS_PT: f64 = 21.0;
pub(super) const PANEL_AXIS_PT: f64 = 3.0;

/// plotters writes an SVG `font-size` of its size over 1.24; sizes given
/// it are multiplied by this, so that the SVG's `font-size` is the size
/// meant.
pub(super) const PLOTTERS_FONT_SCALE: f64 = 1.24;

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

impl Guide {
    /// The line at `value` labelled `label`.
    pub fn new(label: impl Into<String>, value: f64) -> Self {
        Guide {
            label: label.into(),
            value,
        }
    }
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

    /// Whether two of the panel's lines have exactly the same points (two
    /// empty ones, all of their values left out, draw nothing).
    pub(super) fn has_coinciding_lines(&self) -> bool {
        let s = &self.series;
        (0..s.len()).any(|i| !s[i].1.is_empty() && (i + 1..s.len()).any(|j| s[i].1 == s[j].1))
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
    /// name until complete: the SVG drawn, the PNG rasterised from it.
    pub fn write(&self, dir: &Path, size: PlotSize) -> Result<[PathBuf; 2], PlotError> {
        ensure_font()?;
        let (w, h) = (size.width, size.height);
        let png_path = dir.join(format!("{}.png", self.stem));
        let svg_path = dir.join(format!("{}.svg", self.stem));
        let text = self.svg(size).map_err(|message| PlotError::Draw {
            path: svg_path.clone(),
            message,
        })?;
        let pixels = super::raster::rasterise(&text, w, h, &png_path)?;
        write_png(&png_path, w, h, &pixels, Channels::Rgb, Speed::Best)?;
        let mut file = AtomicFile::create(&svg_path)?;
        file.write_all(text.as_bytes())
            .map_err(|e| crate::OutputError::new(&svg_path, e))?;
        let svg = file.commit()?;
        Ok([png_path, svg])
    }

    /// The figure as SVG text.
    pub fn svg(&self, size: PlotSize) -> Result<String, String> {
        let mut text = String::new();
        {
            let root =
                SVGBackend::with_string(&mut text, (size.width, size.height)).into_drawing_area();
            self.draw(&root, size.px_per_point())
                .map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(text)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        pt: f64,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let px = |v: f64| (v * pt).round().max(1.0) as u32;
        let font = |size: f64| (FONT_FAMILY, size * pt * PLOTTERS_FONT_SCALE).into_font();

        root.fill(&WHITE)?;
        let body = root.margin(px(3.0), px(3.0), px(3.0), px(3.0));
        let (body_w, _) = body.dim_in_pixel();
        let title_style = font(Points::LABEL).color(&BLACK);
        let title_lines = wrap(&body, &self.title, &title_style, body_w)?;
        let title_line = f64::from(px(Points::LABEL * 1.25));
        let (title_area, body) =
            body.split_vertically((title_line * title_lines.len() as f64).ceil() as u32);
        for (i, line) in title_lines.iter().enumerate() {
            title_area.draw(&Text::new(
                line.clone(),
                ((body_w / 2) as i32, (title_line * i as f64) as i32),
                title_style.pos(Pos::new(HPos::Center, VPos::Top)),
            ))?;
        }

        // The legend: rows of entries under the title, so that it can never
        // hide data and the axes keep the figure's width.
        let legend_style = font(Points::LEGEND).color(&BLACK);
        let labels = self.legend();
        let swatch = px(8.0);
        let gap = px(2.0);
        let spacing = px(7.0);
        let mut rows: Vec<Vec<(i32, usize)>> = vec![Vec::new()];
        let mut x = 0u32;
        for (i, label) in labels.iter().enumerate() {
            let width = swatch + gap + body.estimate_text_size(label, &legend_style)?.0;
            if x > 0 && x + width > body_w {
                rows.push(Vec::new());
                x = 0;
            }
            if let Some(row) = rows.last_mut() {
                row.push((x as i32, i));
            }
            x += width + spacing;
        }
        let legend_line = f64::from(px(Points::LEGEND * 1.5));
        let legend_h = if labels.is_empty() {
            0
        } else {
            (legend_line * rows.len() as f64).ceil() as u32
        };
        let (legend_area, body) = body.split_vertically(legend_h);
        for (r, row) in rows.iter().enumerate() {
            let y = (legend_line * (r as f64 + 0.5)) as i32;
            for &(x0, i) in row {
                let half = (px(Points::LINE * 1.5) / 2).max(1) as i32;
                legend_area.draw(&Rectangle::new(
                    [(x0, y - half), (x0 + swatch as i32, y + half)],
                    series_colour(i).filled(),
                ))?;
                legend_area.draw(&Text::new(
                    labels[i].to_string(),
                    (x0 + (swatch + gap) as i32, y),
                    legend_style.pos(Pos::new(HPos::Left, VPos::Center)),
                ))?;
            }
        }

        // Notes under the axes, wrapped to the figure's width.
        let note_style = font(Points::LEGEND).color(&RGBColor(70, 70, 70));
        let mut note_lines = Vec::new();
        for note in &self.notes {
            note_lines.extend(wrap(&body, note, &note_style, body_w)?);
        }
        let note_line = f64::from(px(Points::LEGEND * 1.25));
        let (_, body_h) = body.dim_in_pixel();
        let notes_h = if note_lines.is_empty() {
            0
        } else {
            (note_line * note_lines.len() as f64 + f64::from(px(2.0))).ceil() as u32
        };
        let (axes_area, notes_area) = body.split_vertically(body_h.saturating_sub(notes_h));
        for (i, line) in note_lines.iter().enumerate() {
            let y = (f64::from(px(2.0)) + note_line * i as f64) as i32;
            notes_area.draw(&Text::new(line.clone(), (0, y), note_style.clone()))?;
        }

        // One width of tick labels for every panel, so that their time
        // axes line up: the widest label any of them can have.
        let tick_style = font(Points::TICK).color(&BLACK);
        let mut tick_w = 0;
        for panel in &self.panels {
            let (lo, hi) = y_range(panel);
            let span = (hi - lo).abs();
            let widest = lo.abs().max(hi.abs());
            let candidates = if panel.log {
                vec![format!("{lo:.0e}"), format!("{hi:.0e}")]
            } else {
                vec![
                    linear_tick(lo, span),
                    linear_tick(hi, span),
                    linear_tick(-widest, span),
                ]
            };
            for label in candidates {
                tick_w = tick_w.max(axes_area.estimate_text_size(&label, &tick_style)?.0);
            }
        }
        let y_label_area = tick_w + px(5.0);
        // Equal plots: the last panel is taller by the time axis' labels.
        let count = self.panels.len().max(1) as u32;
        let (_, axes_h) = axes_area.dim_in_pixel();
        let time_axis = px(TIME_AXIS_PT - PANEL_AXIS_PT);
        let each = axes_h.saturating_sub(time_axis) / count;
        let mut panels = Vec::with_capacity(count as usize);
        let mut rest = axes_area;
        for _ in 1..count {
            let (panel, below) = rest.split_vertically(each);
            panels.push(panel);
            rest = below;
        }
        panels.push(rest);
        for (i, (panel, area)) in self.panels.iter().zip(&panels).enumerate() {
            let last = i + 1 == self.panels.len();
            let (lo, hi) = y_range(panel);
            let colours: Vec<RGBColor> = panel
                .series
                .iter()
                .map(|(label, _)| {
                    series_colour(labels.iter().position(|l| l == label).unwrap_or(0))
                })
                .collect();
            let look = Look {
                colours: &colours,
                with_time_label: last,
                pt,
                y_label_area,
            };
            if panel.log {
                self.draw_panel(area, panel, (lo..hi).log_scale(), &look)?;
            } else {
                self.draw_panel(area, panel, lo..hi, &look)?;
            }
        }
        Ok(())
    }
}
