//! One panel of a figure: its axes, ticks, span bars, guides and lines,
//! sized in points ([`Points`]); and the wrapping of a figure's text.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{SPAN_BAND, at_fraction, linear_tick};
use super::draw::{
    FONT_FAMILY, Figure, LOG_FLOOR, PANEL_AXIS_PT, PLOTTERS_FONT_SCALE, Panel, Points, TIME_AXIS_PT,
};

impl Figure {
    pub(super) fn draw_panel<DB: DrawingBackend, Y>(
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
            .y_label_area_size(look.y_label_area)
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
pub(super) fn wrap<DB: DrawingBackend>(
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
/// time axis label, the figure's pixels per point, and the width left of
/// the axes for the tick labels, px.
pub(super) struct Look<'a> {
    pub(super) colours: &'a [RGBColor],
    pub(super) with_time_label: bool,
    pub(super) pt: f64,
    pub(super) y_label_area: u32,
}
