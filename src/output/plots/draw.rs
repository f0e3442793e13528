//! Drawing a figure with plotters into an SVG, and its PNG rasterised from
//! that SVG (`raster.rs`), so the two are one drawing; the font is the
//! embedded DejaVu Sans. Every font and line is sized in points for the
//! printed width ([`PlotSize::print`]): see [`Points`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{SPAN_BAND, at_fraction, linear_tick, y_range};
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
const TIME_AXIS_PT: f64 = 21.0;
const PANEL_AXIS_PT: f64 = 3.0;

/// plotters writes an SVG `font-size` of its size over 1.24; sizes given
/// it are multiplied by this, so that the SVG's `font-size` is the size
/// meant.
const PLOTTERS_FONT_SCALE: f64 = 1.24;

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

    /// Whether two of the panel's lines have exactly the same points (two
    /// empty ones, all of their values left out, draw nothing).
    fn has_coinciding_lines(&self) -> bool {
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
            .map_err(|e| crate::output::OutputError::new(&svg_path, e))?;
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
            };
            if panel.log {
                self.draw_panel(area, panel, (lo..hi).log_scale(), &look)?;
            } else {
                self.draw_panel(area, panel, lo..hi, &look)?;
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
        let (with_time_label, pt, log) = (look.with_time_label, look.pt, panel.log);
        let px = |v: f64| (v * pt).round().max(1.0) as u32;
        let font = |size: f64| (FONT_FAMILY, size * pt * PLOTTERS_FONT_SCALE).into_font();
        // The quantity and its unit head the panel, left-aligned above the
        // axes: a label along the y axis would not fit a short panel.
        let label_style = font(Points::LABEL).color(&BLACK);
        let (heading, area) = area.split_vertically(px(Points::LABEL * 1.5));
        heading.draw(&Text::new(
            panel.y_label.clone(),
            (0, px(Points::LABEL * 0.5) as i32),
            label_style.pos(Pos::new(HPos::Left, VPos::Top)),
        ))?;
        let mut chart = ChartBuilder::on(&area)
            .margin_top(px(2.0))
            .margin_right(px(9.0))
            // The panels share the time axis: only the last is labelled.
            .x_label_area_size(px(if with_time_label {
                TIME_AXIS_PT
            } else {
                PANEL_AXIS_PT
            }))
            .y_label_area_size(px(27.0))
            .build_cartesian_2d(0.0..self.t_end.max(f64::MIN_POSITIVE), y_coord)?;

        // No more tick labels than fit the panel's height, 1.4 lines each (at
        // least 3: plotters may keep fewer of them in the range); a
        // log axis labels every decade where they fit.
        let (_, plot_h) = chart.plotting_area().dim_in_pixel();
        let fit = (f64::from(plot_h) / (1.4 * Points::TICK * pt)) as usize;
        let (y_span, decades) = {
            let r = chart.y_range();
            let decades = (r.end / r.start).abs().log10().round() as usize;
            ((r.end - r.start).abs(), decades)
        };
        let y_labels = match log {
            true if fit > decades => 12,
            _ => fit.clamp(3, 5),
        };
        let y_format = move |v: &f64| {
            if log {
                format!("{v:.0e}")
            } else {
                linear_tick(*v, y_span)
            }
        };
        let x_format = |v: &f64| {
            if with_time_label {
                linear_tick(*v, self.t_end)
            } else {
                String::new()
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.bold_line_style(RGBColor(205, 205, 205).stroke_width(px(0.4)))
            .light_line_style(RGBColor(238, 238, 238).stroke_width(px(0.3)))
            .axis_style(BLACK.stroke_width(px(0.5)))
            .max_light_lines(4)
            .set_all_tick_mark_size(px(2.0))
            .label_style(font(Points::TICK))
            .axis_desc_style(font(Points::LABEL))
            .y_labels(y_labels)
            .x_labels(6)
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
            let style = BLACK.stroke_width(px(Points::GUIDE));
            let line = [(0.0, guide.value), (t_end, guide.value)];
            chart.draw_series(DashedLineSeries::new(line, px(4.0), px(2.5), style))?;
        }
        for (i, (_, points)) in panel.series.iter().enumerate() {
            let color = look.colours.get(i).copied().unwrap_or(BLACK);
            let width = if stacked {
                Points::LINE * (1.0 + 1.25 * (n - 1 - i) as f64)
            } else {
                Points::LINE
            };
            let style = color.stroke_width(px(width));
            let floor = |&(t, y): &(f64, f64)| (t, if log { y.max(LOG_FLOOR) } else { y });
            chart.draw_series(LineSeries::new(points.iter().map(floor), style))?;
        }
        // Guide labels over the data, each on a light backing so that a
        // line crossing it leaves it readable, clear above its line (its
        // descenders too).
        let label_style = font(Points::LEGEND)
            .color(&BLACK)
            .pos(Pos::new(HPos::Right, VPos::Bottom));
        for guide in &panel.guides {
            let (w, h) = area.estimate_text_size(&guide.label, &label_style)?;
            let lift = px(1.5) as i32;
            let pad = px(0.8) as i32;
            let label = EmptyElement::at((t_end, guide.value))
                + Rectangle::new(
                    [
                        (-(w as i32) - pad, -lift - h as i32 - pad),
                        (pad, -lift + pad),
                    ],
                    WHITE.mix(0.8).filled(),
                )
                + Text::new(guide.label.clone(), (0, -lift), label_style.clone());
            chart.draw_series(std::iter::once(label))?;
        }
        Ok(())
    }
}

/// `text` cut at spaces into lines no wider than `width` px in `style`
/// (a word wider than the line stays whole on its own line).
fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    width: u32,
) -> Result<Vec<String>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && area.estimate_text_size(&candidate, style)?.0 > width {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    Ok(lines)
}

/// How one panel is drawn: its series' colours, whether it carries the
/// time axis label, and the figure's pixels per point.
struct Look<'a> {
    colours: &'a [RGBColor],
    with_time_label: bool,
    pt: f64,
}
