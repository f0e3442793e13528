//! The figure of a sweep's result (`--plots`): a metric over the first two
//! numeric varied fields, as a heat map for a grid (a cell per case, grey
//! where the case has no value) or coloured points for draws or a table,
//! or against the first field where only one is numeric; PNG and SVG from
//! the same drawing, read back from the finished table.

use std::io::Write;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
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
    let mut pixels = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        plot.draw(&root).map_err(|e| {
            figure_error(PlotError::Draw {
                path: png.clone(),
                message: e.to_string(),
            })
        })?;
        root.present().map_err(|e| {
            figure_error(PlotError::Draw {
                path: png.clone(),
                message: e.to_string(),
            })
        })?;
    }
    write_png(&png, w, h, &pixels, Channels::Rgb, Speed::Best)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        plot.draw(&root).map_err(|e| {
            figure_error(PlotError::Draw {
                path: svg.clone(),
                message: e.to_string(),
            })
        })?;
        root.present().map_err(|e| {
            figure_error(PlotError::Draw {
                path: svg.clone(),
                message: e.to_string(),
            })
        })?;
    }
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

impl Plot<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (w, h) = root.dim_in_pixel();
        let s = (f64::from(w) / 1200.0).min(f64::from(h) / 800.0);
        let px = |v: f64| (v * s).round() as u32;
        let font = |size: f64| (FONT, size * s).into_font();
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
        let names = &self.c.names;
        let (plot_area, bar_area) = root.split_horizontally(w - px(170.0));
        let Some(yc) = self.y else {
            let xs = levels(rows, self.x);
            let (x0, x1) = (xs[0], *xs.last().unwrap_or(&xs[0]));
            let pad = if x1 > x0 { (x1 - x0) * 0.05 } else { 1.0 };
            let mut chart = ChartBuilder::on(root)
                .caption(&self.title, font(26.0))
                .margin(px(20.0))
                .x_label_area_size(px(60.0))
                .y_label_area_size(px(100.0))
                .build_cartesian_2d(
                    x0 - pad..x1 + pad,
                    lo - (hi - lo) * 0.05..hi + (hi - lo) * 0.05,
                )?;
            chart
                .configure_mesh()
                .x_desc(&names[self.x])
                .y_desc(&names[self.m])
                .label_style(font(16.0))
                .axis_desc_style(font(20.0))
                .draw()?;
            let points = rows.iter().filter_map(|r| Some((r[self.x]?, r[self.m]?)));
            chart.draw_series(
                points.map(|p| Circle::new(p, px(5.0), RGBColor(0, 114, 178).filled())),
            )?;
            return Ok(());
        };
        let grey = RGBColor(190, 190, 190);
        if !self.grid {
            // Random draws or a table: each case a point, coloured.
            let range = |c: usize| {
                let v = levels(rows, c);
                let (a, b) = (v[0], v[v.len() - 1]);
                let pad = if b > a { (b - a) * 0.05 } else { 1.0 };
                a - pad..b + pad
            };
            let mut chart = ChartBuilder::on(&plot_area)
                .caption(&self.title, font(26.0))
                .margin(px(20.0))
                .x_label_area_size(px(60.0))
                .y_label_area_size(px(90.0))
                .build_cartesian_2d(range(self.x), range(yc))?;
            chart
                .configure_mesh()
                .x_desc(&names[self.x])
                .y_desc(&names[yc])
                .label_style(font(16.0))
                .axis_desc_style(font(20.0))
                .draw()?;
            let points = rows.iter().filter_map(|r| {
                let fill = r[self.m].map_or(grey, |v| colour((v - lo) / (hi - lo)));
                Some(Circle::new((r[self.x]?, r[yc]?), px(6.0), fill.filled()))
            });
            chart.draw_series(points)?;
            return self.colour_bar(&bar_area, lo, hi, s);
        }
        let (xs, ys) = (levels(rows, self.x), levels(rows, yc));
        let at = |levels: &[f64], v: f64| levels.iter().position(|&l| l == v);
        let label = |levels: &[f64], i: f64| {
            let k = i.round();
            if (i - k).abs() > 1e-9 || k < 0.0 {
                return String::new();
            }
            levels
                .get(k as usize)
                .map(|v| format!("{v}"))
                .unwrap_or_default()
        };
        let (nx, ny) = (xs.len() as f64, ys.len() as f64);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&self.title, font(26.0))
            .margin(px(20.0))
            .x_label_area_size(px(60.0))
            .y_label_area_size(px(90.0))
            .build_cartesian_2d(-0.5..nx - 0.5, -0.5..ny - 0.5)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(xs.len().min(12))
            .y_labels(ys.len().min(12))
            .x_label_formatter(&|i| label(&xs, *i))
            .y_label_formatter(&|i| label(&ys, *i))
            .x_desc(&names[self.x])
            .y_desc(&names[yc])
            .label_style(font(16.0))
            .axis_desc_style(font(20.0))
            .draw()?;
        let cells = rows.iter().filter_map(|r| {
            let (i, j) = (at(&xs, r[self.x]?)? as f64, at(&ys, r[yc]?)? as f64);
            let fill = r[self.m].map_or(grey, |v| colour((v - lo) / (hi - lo)));
            Some(Rectangle::new(
                [(i - 0.5, j - 0.5), (i + 0.5, j + 0.5)],
                fill.filled(),
            ))
        });
        chart.draw_series(cells)?;
        self.colour_bar(&bar_area, lo, hi, s)
    }

    /// The colour bar beside the map, `lo` to `hi` of the metric.
    fn colour_bar<DB: DrawingBackend>(
        &self,
        bar_area: &DrawingArea<DB, Shift>,
        lo: f64,
        hi: f64,
        s: f64,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let px = |v: f64| (v * s).round() as u32;
        let font = |size: f64| (FONT, size * s).into_font();
        let names = &self.c.names;
        // The colour bar.
        let mut bar = ChartBuilder::on(bar_area)
            .margin_top(px(70.0))
            .margin_bottom(px(80.0))
            .margin_right(px(20.0))
            .y_label_area_size(px(90.0))
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(&names[self.m])
            .label_style(font(14.0))
            .axis_desc_style(font(18.0))
            .draw()?;
        let steps = 100;
        bar.draw_series((0..steps).map(|k| {
            let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            Rectangle::new(
                [(0.0, lo + (hi - lo) * a), (1.0, lo + (hi - lo) * b)],
                colour(a).filled(),
            )
        }))?;
        Ok(())
    }
}
