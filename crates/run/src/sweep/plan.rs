//! The sweep file's plan: a grid of axes (lists, or `start`, `stop`,
//! `count` spaced linearly or logarithmically), random draws, or a table of
//! cases; read and checked, each value kept with where it was written.

use std::ops::Range;

use serde::Deserialize;
use toml::{Spanned, Value};

use super::file::{FileSweep, Param, Reader, Written};
use super::{MAX_CASES, SweepError};
use crate::scenario::text::quote;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileAxis {
    pub(super) field: Spanned<String>,
    pub(super) values: Option<Spanned<Vec<Spanned<Value>>>>,
    pub(super) start: Option<Spanned<f64>>,
    pub(super) stop: Option<Spanned<f64>>,
    pub(super) count: Option<Spanned<i64>>,
    pub(super) spacing: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileRandom {
    pub(super) seed: Spanned<i64>,
    pub(super) count: Spanned<i64>,
    pub(super) draw: Spanned<Vec<Spanned<FileDraw>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileDraw {
    pub(super) field: Spanned<String>,
    pub(super) distribution: Spanned<String>,
    pub(super) low: Option<f64>,
    pub(super) high: Option<f64>,
    pub(super) mean: Option<f64>,
    pub(super) std: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileCases {
    pub(super) fields: Spanned<Vec<Spanned<String>>>,
    pub(super) rows: Spanned<Vec<Spanned<Vec<Spanned<Value>>>>>,
}

/// How a random field is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Uniform on [low, high).
    Uniform { low: f64, high: f64 },
    /// Normal.
    Normal { mean: f64, std: f64 },
    /// Uniform in log on [low, high), 0 < low < high.
    LogUniform { low: f64, high: f64 },
}

/// Which cases a sweep runs.
#[derive(Debug, Clone)]
pub enum Plan {
    /// The product of the axes (one per param, the first varying slowest).
    Grid(Vec<Vec<Written>>),
    /// `count` cases of draws, one per param, from `seed`.
    Random {
        seed: u64,
        count: usize,
        draws: Vec<(Distribution, Range<usize>)>,
    },
    /// Explicit cases: one row of values per case, one per param.
    Table(Vec<Vec<Written>>),
}

impl Reader<'_> {
    pub(super) fn plan(&self, file: &FileSweep) -> Result<(Vec<Param>, Plan), SweepError> {
        let given = [
            file.grid.is_some(),
            file.random.is_some(),
            file.cases.is_some(),
        ];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(self.invalid(
                None,
                "give exactly one of `[[grid]]` axes, a `[random]` table or a `[cases]` table",
            ));
        }
        if let Some(grid) = &file.grid {
            if grid.get_ref().is_empty() {
                return Err(self.invalid(
                    Some(grid.span()),
                    "`grid` is empty; expected at least one axis",
                ));
            }
            let mut params = Vec::new();
            let mut axes = Vec::new();
            let mut product: usize = 1;
            for axis in grid.get_ref() {
                params.push(self.field(&axis.field, "grid")?);
                let values = self.axis(axis)?;
                product = product.saturating_mul(values.len());
                if product > MAX_CASES {
                    return Err(self.invalid(
                        Some(axis.field.span()),
                        format!("the grid has more than the {MAX_CASES} cases accepted"),
                    ));
                }
                axes.push(values);
            }
            return Ok((params, Plan::Grid(axes)));
        }
        if let Some(random) = &file.random {
            let r = random.get_ref();
            let count = self.count(&r.count, "random.count")?;
            if r.draw.get_ref().is_empty() {
                return Err(self.invalid(
                    Some(r.draw.span()),
                    "`random.draw` is empty; expected at least one `[[random.draw]]` table",
                ));
            }
            let mut params = Vec::new();
            let mut draws = Vec::new();
            for draw in r.draw.get_ref() {
                params.push(self.field(&draw.get_ref().field, "random.draw")?);
                draws.push((self.distribution(draw)?, draw.span()));
            }
            return Ok((
                params,
                Plan::Random {
                    seed: *r.seed.get_ref() as u64,
                    count,
                    draws,
                },
            ));
        }
        let cases = file.cases.as_ref().expect("one of the three is given");
        let c = cases.get_ref();
        let params: Vec<Param> = c
            .fields
            .get_ref()
            .iter()
            .map(|f| self.field(f, "cases"))
            .collect::<Result<_, _>>()?;
        if params.is_empty() {
            return Err(self.invalid(
                Some(c.fields.span()),
                "`cases.fields` is empty; expected the paths of the fields the rows give",
            ));
        }
        let rows = c.rows.get_ref();
        if rows.is_empty() {
            return Err(self.invalid(
                Some(c.rows.span()),
                "`cases.rows` is empty; expected at least one case",
            ));
        }
        if rows.len() > MAX_CASES {
            return Err(self.invalid(
                Some(c.rows.span()),
                format!(
                    "`cases.rows` has {} cases, more than the {MAX_CASES} accepted",
                    rows.len()
                ),
            ));
        }
        let mut table = Vec::with_capacity(rows.len());
        for (n, row) in rows.iter().enumerate() {
            if row.get_ref().len() != params.len() {
                return Err(self.invalid(
                    Some(row.span()),
                    format!(
                        "`cases.rows` row {} has {} values, but `cases.fields` names {} fields",
                        n + 1,
                        row.get_ref().len(),
                        params.len()
                    ),
                ));
            }
            table.push(row.get_ref().iter().map(Written::from).collect());
        }
        Ok((params, Plan::Table(table)))
    }

    fn count(&self, count: &Spanned<i64>, field: &str) -> Result<usize, SweepError> {
        match usize::try_from(*count.get_ref()) {
            Ok(n) if (1..=MAX_CASES).contains(&n) => Ok(n),
            _ => Err(self.invalid(
                Some(count.span()),
                format!(
                    "`{field}` is {}; expected a whole number from 1 to {MAX_CASES}",
                    count.get_ref()
                ),
            )),
        }
    }

    fn axis(&self, axis: &FileAxis) -> Result<Vec<Written>, SweepError> {
        let span = axis.field.span();
        match (&axis.values, &axis.start, &axis.stop, &axis.count) {
            (Some(values), None, None, None) => {
                if values.get_ref().is_empty() {
                    return Err(self.invalid(
                        Some(values.span()),
                        format!(
                            "`grid.values` of `{}` is empty; expected at least one value",
                            axis.field.get_ref()
                        ),
                    ));
                }
                if let Some(s) = &axis.spacing {
                    return Err(self.invalid(
                        Some(s.span()),
                        "`grid.spacing` goes with `start`, `stop` and `count`, not with `values`",
                    ));
                }
                Ok(values.get_ref().iter().map(Written::from).collect())
            }
            (None, Some(start), Some(stop), Some(count)) => {
                let n = usize::try_from(*count.get_ref()).unwrap_or(0);
                if n == 0 || n > MAX_CASES {
                    return Err(self.invalid(Some(count.span()), format!("`grid.count` of `{}` is {}; expected a whole number from 1 to {MAX_CASES}", axis.field.get_ref(), count.get_ref())));
                }
                let (a, b) = (*start.get_ref(), *stop.get_ref());
                for (v, s, f) in [(a, start.span(), "start"), (b, stop.span(), "stop")] {
                    if !v.is_finite() {
                        return Err(
                            self.invalid(Some(s), format!("`grid.{f}` must be a finite number"))
                        );
                    }
                }
                if n == 1 && a != b {
                    // One value cannot span start to stop: `stop` was
                    // dropped without a word.
                    return Err(self.invalid(
                        Some(count.span()),
                        format!(
                            "`grid.count` of `{}` is 1, but `start` ({a}) and `stop` ({b}) differ: one value cannot go from one to the other; give `count` of at least 2, or `values = [{a}]`",
                            axis.field.get_ref()
                        ),
                    ));
                }
                let log = match axis.spacing.as_ref().map(|s| s.get_ref().as_str()) {
                    None | Some("linear") => false,
                    Some("log") => true,
                    Some(other) => {
                        let s = axis.spacing.as_ref().map(Spanned::span);
                        return Err(self.invalid(
                            s,
                            format!(
                                "`grid.spacing` is {}; expected \"linear\" or \"log\"",
                                quote(other)
                            ),
                        ));
                    }
                };
                if log && !(a > 0.0 && b > 0.0) {
                    return Err(self.invalid(Some(start.span()), "`grid.start` and `grid.stop` must both be greater than zero for log spacing"));
                }
                Ok((0..n)
                    .map(|i| Written {
                        value: Value::Float(spaced(a, b, i, n, log)),
                        at: start.span(),
                    })
                    .collect())
            }
            _ => Err(self.invalid(
                Some(span),
                format!(
                    "grid axis `{}`: give either `values` or all of `start`, `stop` and `count`",
                    axis.field.get_ref()
                ),
            )),
        }
    }

    fn distribution(&self, draw: &Spanned<FileDraw>) -> Result<Distribution, SweepError> {
        let d = draw.get_ref();
        let kind = d.distribution.get_ref().as_str();
        let need = |v: Option<f64>, name: &str| -> Result<f64, SweepError> {
            match v {
                Some(x) if x.is_finite() => Ok(x),
                Some(_) => Err(self.invalid(
                    Some(draw.span()),
                    format!("`random.draw.{name}` must be a finite number"),
                )),
                None => Err(self.invalid(
                    Some(d.distribution.span()),
                    format!("a {kind} draw needs `{name}`"),
                )),
            }
        };
        let extra = |fields: &[(&str, Option<f64>)]| -> Result<(), SweepError> {
            match fields.iter().find(|(_, v)| v.is_some()) {
                Some((name, _)) => Err(self.invalid(
                    Some(d.distribution.span()),
                    format!("a {kind} draw takes no `{name}`"),
                )),
                None => Ok(()),
            }
        };
        let range = |low: f64, high: f64, positive: bool| {
            if low >= high || (positive && low <= 0.0) {
                let why = if positive {
                    "0 < low < high"
                } else {
                    "low < high"
                };
                return Err(self.invalid(
                    Some(draw.span()),
                    format!(
                        "`random.draw` of `{}`: expected {why}, got low = {low}, high = {high}",
                        d.field.get_ref()
                    ),
                ));
            }
            Ok(())
        };
        match kind {
            "uniform" | "log-uniform" => {
                extra(&[("mean", d.mean), ("std", d.std)])?;
                let (low, high) = (need(d.low, "low")?, need(d.high, "high")?);
                range(low, high, kind == "log-uniform")?;
                Ok(if kind == "uniform" { Distribution::Uniform { low, high } } else { Distribution::LogUniform { low, high } })
            }
            "normal" => {
                extra(&[("low", d.low), ("high", d.high)])?;
                let (mean, std) = (need(d.mean, "mean")?, need(d.std, "std")?);
                if std < 0.0 {
                    return Err(self.invalid(Some(draw.span()), format!("`random.draw.std` must not be negative, got {std}")));
                }
                Ok(Distribution::Normal { mean, std })
            }
            other => Err(self.invalid(Some(d.distribution.span()), format!("`random.draw.distribution` is {}; expected \"uniform\", \"normal\" or \"log-uniform\"", quote(other)))),
        }
    }
}

/// Entry `i` of `n` from `a` to `b`, linear or logarithmic; the ends exact.
fn spaced(a: f64, b: f64, i: usize, n: usize, log: bool) -> f64 {
    if n == 1 || i == 0 {
        return a;
    }
    if i + 1 == n {
        return b;
    }
    let f = i as f64 / (n - 1) as f64;
    if log {
        a * (b / a).powf(f)
    } else {
        a + (b - a) * f
    }
}
