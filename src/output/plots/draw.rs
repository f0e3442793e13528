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
    /// The series, by legend entry: label and points `(t, y)`.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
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
        let labels: Vec<&str> = self
            .panels
            .first()
            .map(|p| p.series.iter().map(|(l, _)| l.as_str()).collect())
            .unwrap_or_default();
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
            if panel.log {
                let (lo, hi) = log_range(panel);
                self.draw_panel(area, panel, (lo..hi).log_scale(), last, s, true)?;
            } else {
                let (lo, hi) = linear_range(panel);
                self.draw_panel(area, panel, lo..hi, last, s, false)?;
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
        with_time_label: bool,
        s: f64,
        log: bool,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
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
        for (i, (_, points)) in panel.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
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

fn draw_error<E: std::error::Error + Send + Sync>(
    path: &Path,
    e: DrawingAreaErrorKind<E>,
) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Smallest and largest value of the panel's series, if it has any.
fn extent(panel: &Panel) -> Option<(f64, f64)> {
    let values = panel
        .series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|&(_, y)| y));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    lo.is_finite().then_some((lo, hi))
}

/// Whole decades around the panel's values, floored at [`LOG_FLOOR`].
fn log_range(panel: &Panel) -> (f64, f64) {
    let Some((lo, hi)) = extent(panel) else {
        return (LOG_FLOOR, 1.0);
    };
    let (lo, hi) = (lo.max(LOG_FLOOR), hi.max(LOG_FLOOR));
    // The 1e-9 keeps an exact power of ten (the floor) on its own decade.
    let lo = 10f64.powi((lo.log10() + 1e-9).floor() as i32);
    // At least four decades, so that the axis always carries labels.
    let hi = 10f64.powi((hi.log10() - 1e-9).ceil() as i32).max(lo * 1e4);
    (lo, hi)
}

/// The panel's values with 5% padding; a flat series gets a span of at
/// least `1e-6` or `1e-3` of its value, so roundoff is not blown up to fill
/// the axes.
fn linear_range(panel: &Panel) -> (f64, f64) {
    let Some((lo, hi)) = extent(panel) else {
        return (-1.0, 1.0);
    };
    let centre = 0.5 * (lo + hi);
    let half = (0.5 * (hi - lo)).max(1e-6).max(1e-3 * centre.abs());
    (centre - 1.05 * half, centre + 1.05 * half)
}

/// A tick label with as many decimals as the axis span needs.
fn linear_tick(v: f64, span: f64) -> String {
    let magnitude = v.abs().max(span);
    if magnitude >= 1e6 || (span < 1e-3 && magnitude < 1e-2) {
        return format!("{v:.2e}");
    }
    let step = span / 8.0;
    let decimals = if step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        0
    };
    // No "-0" for a tick at zero.
    let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
        0.0
    } else {
        v
    };
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_fit_the_span() {
        assert_eq!(linear_tick(2.0, 3.0), "2.0");
        assert_eq!(linear_tick(-0.000001, 3.0), "0.0");
        assert_eq!(linear_tick(14480.0, 30.0), "14480");
        assert_eq!(linear_tick(0.25, 0.5), "0.25");
    }

    #[test]
    fn log_range_is_whole_decades_with_zeros_on_the_floor() {
        let panel = Panel {
            y_label: String::new(),
            log: true,
            series: vec![("a".into(), vec![(0.0, 0.0), (1.0, 3e-16), (2.0, 2e-3)])],
        };
        let (lo, hi) = log_range(&panel);
        assert!((lo / LOG_FLOOR - 1.0).abs() < 1e-12 && (hi / 1e-2 - 1.0).abs() < 1e-12);
        let zeros = Panel {
            series: vec![("a".into(), vec![(0.0, 0.0)])],
            ..panel
        };
        let (lo, hi) = log_range(&zeros);
        assert!((hi / lo / 1e4 - 1.0).abs() < 1e-9);
    }
}
