//! The figure of a sweep's result (`--plots`): a metric over the first two
//! numeric varied fields, as a heat map for a grid (a cell per case, grey
//! where the case has no value) or coloured points for draws or a table,
//! or against the first field where only one is numeric; PNG and SVG from
//! the same drawing, read back from the finished table.

use std::io::Write;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::SweepError;
use super::file::Sweep;
use crate::output::plots::{PlotError, PlotSize};
use crate::output::png::{Channels, Speed, write_png};
use crate::output::{AtomicFile, OutputError};

/// The metrics a figure can show.
pub const METRICS: [&str; 7] = [
    "max_tilt_deg",
    "max_position_error",
    "energy_drift",
    "momentum_drift",
    "saturated_time",
    "non_finite_t",
    "t_end",
];

const FONT: &str = "DejaVu Sans, sans-serif";

/// A table's numeric columns: names and each row's values.
struct Columns {
    names: Vec<String>,
    rows: Vec<Vec<Option<f64>>>,
}

fn read(table: &Path) -> Result<Columns, SweepError> {
    let text = std::fs::read_to_string(table).map_err(|e| OutputError::new(table, e))?;
    let body: String = text.split_inclusive('\n').skip(1).collect();
    let mut reader = csv::Reader::from_reader(body.as_bytes());
    let bad = |e: csv::Error| SweepError::Table {
        path: table.to_path_buf(),
        message: e.to_string(),
    };
    let names = reader
        .headers()
        .map_err(bad)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(bad)?;
        rows.push(
            record
                .iter()
                .map(|c| c.parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect(),
        );
    }
    Ok(Columns { names, rows })
}

/// Colour of `f` in [0, 1]: viridis, by five of its stops.
fn colour(f: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68., 1., 84.),
        (59., 82., 139.),
        (33., 145., 140.),
        (94., 201., 98.),
        (253., 231., 37.),
    ];
    let x = f.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let t = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Distinct values of a column, sorted.
fn levels(rows: &[Vec<Option<f64>>], col: usize) -> Vec<f64> {
    let mut v: Vec<f64> = rows.iter().filter_map(|r| r[col]).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Draw `metric` of the finished `table` into `dir/sweep-<metric>.png/.svg`.
pub fn draw(
    sweep: &Sweep,
    table: &Path,
    metric: &str,
    dir: &Path,
    size: PlotSize,
) -> Result<[PathBuf; 2], SweepError> {
    let figure_error = |e: PlotError| SweepError::Figure(Box::new(crate::error::Error::Plot(e)));
    let columns = read(table)?;
    let Some(m) = columns.names.iter().position(|n| n == metric) else {
        return Err(SweepError::Flag {
            flag: "--plot-metric",
            message: format!(
                "{metric:?} is not a column; expected one of {}",
                METRICS.join(", ")
            ),
        });
    };
    let status = columns
        .names
        .iter()
        .position(|n| n == "status")
        .unwrap_or(1);
    let numeric: Vec<usize> = (1..status)
        .filter(|&c| columns.rows.iter().any(|r| r[c].is_some()))
        .collect();
    let Some(&x) = numeric.first() else {
        return Err(SweepError::Flag {
            flag: "--plots",
            message: "the sweep varies no numeric field to draw against".to_string(),
        });
    };
    let _ = plotters::style::register_font(FONT, FontStyle::Normal, crate::assets::FONT_TTF);
    let title = format!("{}: {metric} over {} cases", sweep.name, columns.rows.len());
    let stem = format!("sweep-{metric}");
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let plot = Plot {
        c: &columns,
        x,
        y: numeric.get(1).copied(),
        m,
        title,
        grid: matches!(sweep.plan, super::Plan::Grid(_)),
    };
    let (w, h) = (size.width, size.height);
    let mut text = String::new();
    let drawn = {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        plot.draw(&root, size.px_per_point())
            .and_then(|()| root.present())
            .map_err(|e| e.to_string())
    };
    drawn.map_err(|message| {
        figure_error(PlotError::Draw {
            path: svg.clone(),
            message,
        })
    })?;
    let pixels =
        crate::output::plots::raster::rasterise(&text, w, h, &png).map_err(figure_error)?;
    write_png(&png, w, h, &pixels, Channels::Rgb, Speed::Best)?;
    let mut file = AtomicFile::create(&svg)?;
    file.write_all(text.as_bytes())
        .map_err(|e| OutputError::new(&svg, e))?;
    file.commit()?;
    Ok([png, svg])
}

struct Plot<'a> {
    c: &'a Columns,
    x: usize,
    y: Option<usize>,
    m: usize,
    title: String,
    /// The cases lie on a grid (a heat map), not scattered (points).
    grid: bool,
}

/// The axes' look: tick labels in `tick`, axis labels in `label`, axis
/// lines `stroke` pixels wide and tick marks `tick_mark` long.
struct AxisStyle<'a> {
    tick: FontDesc<'a>,
    label: FontDesc<'a>,
    stroke: u32,
    tick_mark: u32,
}

/// What writes the label of a tick at a value.
type TickFormat<'a> = &'a dyn Fn(&f64) -> String;

/// A tick label: a round number with no trailing zeros (`0.3`, not
/// `0.30000000000000004`; `12`, not `12.0`).
fn round_label(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        return format!("{v:.2e}");
    }
    let text = format!("{v:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// Round ticks over `lo..=hi`: steps of 1, 2 or 5 times a power of ten,
/// about `count` of them.
fn round_ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        return vec![lo];
    }
    let raw = span / count.max(1) as f64;
    let decade = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * decade);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

impl Plot<'_> {
    /// Draw the axes of `chart`, column `x` across and column `y` up, at
    /// about `labels` ticks a side, each labelled by `format` ([`round_label`]
    /// of its value for a scatter, the level at its place for a heat map,
    /// whose grid lines are then left out).
    fn axes<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        y: usize,
        labels: (usize, usize),
        format: (TickFormat<'_>, TickFormat<'_>),
        grid_lines: bool,
        style: &AxisStyle<'_>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let mut mesh = chart.configure_mesh();
        if !grid_lines {
            mesh.disable_mesh();
        }
        mesh.x_desc(self.axis_label(self.x))
            .y_desc(self.axis_label(y))
            .x_labels(labels.0)
            .y_labels(labels.1)
            .x_label_formatter(format.0)
            .y_label_formatter(format.1)
            .label_style(style.tick.clone())
            .axis_desc_style(style.label.clone())
            .axis_style(BLACK.stroke_width(style.stroke))
            .set_all_tick_mark_size(style.tick_mark)
            .draw()
    }

    /// The label of column `c`: its name and its unit.
    fn axis_label(&self, c: usize) -> String {
        let name = &self.c.names[c];
        let unit = if c == self.m {
            super::units::metric_unit(name)
        } else {
            super::units::field_unit(name)
        };
        super::units::label(name, unit)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        pt: f64,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        use crate::output::plots::Points;
        root.fill(&WHITE)?;
        let (w, _) = root.dim_in_pixel();
        let px = |v: f64| (v * pt).round().max(1.0) as u32;
        // plotters writes an SVG font-size of its size over 1.24.
        let font = |size: f64| (FONT, size * pt * 1.24).into_font();
        let rows = &self.c.rows;
        let values: Vec<f64> = rows.iter().filter_map(|r| r[self.m]).collect();
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if lo.is_finite() {
            (lo, if hi > lo { hi } else { lo + 1.0 })
        } else {
            (0.0, 1.0)
        };
        let style = AxisStyle {
            tick: font(Points::TICK),
            label: font(Points::LABEL),
            stroke: px(0.5),
            tick_mark: px(2.0),
        };
        let round = |v: &f64| round_label(*v);
        let title = font(Points::LABEL);
        fn builder<'a, 'b, DB: DrawingBackend>(
            area: &'a DrawingArea<DB, Shift>,
            title: &str,
            style: &FontDesc<'b>,
            px: impl Fn(f64) -> u32,
        ) -> ChartBuilder<'a, 'b, DB> {
            let mut b = ChartBuilder::on(area);
            b.caption(title, style.clone())
                .margin(px(4.0))
                .x_label_area_size(px(22.0))
                .y_label_area_size(px(34.0));
            b
        }
        let Some(yc) = self.y else {
            let xs = levels(rows, self.x);
            let (x0, x1) = (xs[0], *xs.last().unwrap_or(&xs[0]));
            let pad = if x1 > x0 { (x1 - x0) * 0.05 } else { 1.0 };
            let mut chart = builder(root, &self.title, &title, px).build_cartesian_2d(
                x0 - pad..x1 + pad,
                lo - (hi - lo) * 0.05..hi + (hi - lo) * 0.05,
            )?;
            self.axes(&mut chart, self.m, (6, 6), (&round, &round), true, &style)?;
            let points = rows.iter().filter_map(|r| Some((r[self.x]?, r[self.m]?)));
            // The first series' colour, as in every figure.
            let [r, g, b] = crate::palette::SERIES[0];
            let first_series = RGBColor(r, g, b);
            chart.draw_series(points.map(|p| Circle::new(p, px(1.5), first_series.filled())))?;
            return Ok(());
        };
        // Room right of the map for the colour bar, its ticks and label.
        let (plot_area, bar_area) = root.split_horizontally(w.saturating_sub(px(44.0)));
        // A case's colour by its metric, grey where it has none.
        let fill = |r: &[Option<f64>]| {
            let grey = RGBColor(190, 190, 190);
            r[self.m].map_or(grey, |v| colour((v - lo) / (hi - lo)))
        };
        if !self.grid {
            // Random draws or a table: each case a point, coloured.
            let range = |c: usize| {
                let v = levels(rows, c);
                let (a, b) = (v[0], v[v.len() - 1]);
                let pad = if b > a { (b - a) * 0.05 } else { 1.0 };
                a - pad..b + pad
            };
            let mut chart = builder(&plot_area, &self.title, &title, px)
                .build_cartesian_2d(range(self.x), range(yc))?;
            self.axes(&mut chart, yc, (6, 6), (&round, &round), true, &style)?;
            let points = rows
                .iter()
                .filter_map(|r| Some(Circle::new((r[self.x]?, r[yc]?), px(2.0), fill(r).filled())));
            chart.draw_series(points)?;
            let (_, ys) = chart.plotting_area().get_pixel_range();
            return self.colour_bar(&bar_area, lo, hi, pt, ys);
        }
        let (xs, ys) = (levels(rows, self.x), levels(rows, yc));
        let at = |levels: &[f64], v: f64| levels.iter().position(|&l| l == v);
        // Cells are at their level's index; a tick labels every level
        // where they fit, else round values between.
        let label_of = |levels: &[f64], i: f64| {
            let k = i.round();
            if (i - k).abs() > 1e-9 || k < 0.0 {
                return String::new();
            }
            levels
                .get(k as usize)
                .map(|v| round_label(*v))
                .unwrap_or_default()
        };
        let (nx, ny) = (xs.len() as f64, ys.len() as f64);
        let mut chart = builder(&plot_area, &self.title, &title, px)
            .build_cartesian_2d(-0.5..nx - 0.5, -0.5..ny - 0.5)?;
        let labels = (xs.len().min(8), ys.len().min(8));
        let format: (TickFormat, TickFormat) = (&|i| label_of(&xs, *i), &|i| label_of(&ys, *i));
        self.axes(&mut chart, yc, labels, format, false, &style)?;
        let cells = rows.iter().filter_map(|r| {
            let (i, j) = (at(&xs, r[self.x]?)? as f64, at(&ys, r[yc]?)? as f64);
            Some(Rectangle::new(
                [(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)],
                fill(r).filled(),
            ))
        });
        chart.draw_series(cells)?;
        let (_, ys) = chart.plotting_area().get_pixel_range();
        self.colour_bar(&bar_area, lo, hi, pt, ys)
    }

    /// The colour bar beside the map, `lo` to `hi` of the metric, as tall
    /// as the plot: from backend row `rows.start` to `rows.end`.
    fn colour_bar<DB: DrawingBackend>(
        &self,
        bar_area: &DrawingArea<DB, Shift>,
        lo: f64,
        hi: f64,
        pt: f64,
        rows: std::ops::Range<i32>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        use crate::output::plots::Points;
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        let px = |v: f64| (v * pt).round().max(1.0) as i32;
        let font = |size: f64| (FONT, size * pt * 1.24).into_font();
        // The area's own coordinates: the backend's, less its offset.
        let (x_range, _) = bar_area.get_pixel_range();
        let (top, bottom) = (rows.start, rows.end);
        let (left, right) = (px(3.0), px(9.0));
        let at = |v: f64| bottom as f64 - (v - lo) / (hi - lo) * (bottom - top) as f64;
        let steps = 100;
        for k in 0..steps {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            bar_area.draw(&Rectangle::new(
                [
                    (left, at(lo + (hi - lo) * b).floor() as i32),
                    (right, at(lo + (hi - lo) * a).ceil() as i32),
                ],
                colour(0.5 * (a + b)).filled(),
            ))?;
        }
        bar_area.draw(&Rectangle::new(
            [(left, top), (right, bottom)],
            BLACK.stroke_width(px(0.5) as u32),
        ))?;
        let tick = font(Points::TICK)
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        for v in round_ticks(lo, hi, 5) {
            let y = at(v).round() as i32;
            bar_area.draw(&PathElement::new(
                [(right, y), (right + px(2.0), y)],
                BLACK.stroke_width(px(0.5) as u32),
            ))?;
            bar_area.draw(&Text::new(
                round_label(v),
                (right + px(3.0), y),
                tick.clone(),
            ))?;
        }
        let width = x_range.end - x_range.start;
        let name = self.axis_label(self.m);
        bar_area.draw(&Text::new(
            name,
            (width - px(2.0), (top + bottom) / 2),
            font(Points::LABEL)
                .transform(FontTransform::Rotate270)
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Bottom)),
        ))?;
        Ok(())
    }
}
