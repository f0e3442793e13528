//! The sweep file (TOML): the base scenario, values set in every case, and
//! the plan (a grid, random draws or a table of cases); read with every
//! value's position, so that a bad one is reported at its line and column.
//! The fields are in `docs/sweeps.md`.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::{Spanned, Value};

use super::path::FieldPath;
use super::{MAX_CASES, MAX_FIELDS, SweepError};
use crate::scenario::{Origin, Scenario};

/// The built-in sweeps: name and the text of `scenarios/sweeps/<name>.toml`.
pub const BUILT_IN: [(&str, &str); 1] = [(
    "tumble-rates",
    include_str!("../../scenarios/sweeps/tumble-rates.toml"),
)];

/// Longest sweep file (and base scenario file) read, bytes.
const MAX_FILE_BYTES: u64 = 1 << 20;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSweep {
    name: Option<Spanned<String>>,
    description: Option<Spanned<String>>,
    scenario: Spanned<String>,
    set: Option<BTreeMap<String, Spanned<Value>>>,
    grid: Option<Spanned<Vec<FileAxis>>>,
    random: Option<Spanned<FileRandom>>,
    cases: Option<Spanned<FileCases>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileAxis {
    field: Spanned<String>,
    values: Option<Spanned<Vec<Spanned<Value>>>>,
    start: Option<Spanned<f64>>,
    stop: Option<Spanned<f64>>,
    count: Option<Spanned<i64>>,
    spacing: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRandom {
    seed: Spanned<i64>,
    count: Spanned<i64>,
    draw: Spanned<Vec<Spanned<FileDraw>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDraw {
    field: Spanned<String>,
    distribution: Spanned<String>,
    low: Option<f64>,
    high: Option<f64>,
    mean: Option<f64>,
    std: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileCases {
    fields: Spanned<Vec<Spanned<String>>>,
    rows: Spanned<Vec<Spanned<Vec<Spanned<Value>>>>>,
}

/// A varied field: one column (or one per entry of an array) of the table.
#[derive(Debug, Clone)]
pub struct Param {
    /// Its path.
    pub path: FieldPath,
    /// Where the path is written in the sweep file.
    pub at: Range<usize>,
}

/// A value written in the sweep file, with where.
#[derive(Debug, Clone)]
pub struct Written {
    /// The value.
    pub value: Value,
    /// Where it (or what makes it: a range's `start`, a draw's table) is.
    pub at: Range<usize>,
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

/// A checked sweep file, its base scenario read and checked.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Short name (the default folder `out/<name>/`).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The sweep file as named in errors.
    pub path: String,
    /// Its text.
    pub text: String,
    /// The base scenario as named in the sweep file.
    pub scenario: String,
    /// The base scenario's text, as named in errors, and its file stem.
    pub base: (String, String, String),
    /// Values set in every case.
    pub set: Vec<(FieldPath, Written)>,
    /// The varied fields, in the table's order.
    pub params: Vec<Param>,
    /// The cases.
    pub plan: Plan,
    /// FNV-1a of the sweep file, the base scenario's text and the
    /// version: what tells one sweep's shards from another's.
    pub hash: u64,
}

impl Sweep {
    /// A built-in sweep by name, or else a sweep file.
    pub fn load(name_or_path: &str) -> Result<Sweep, SweepError> {
        if let Some((n, text)) = BUILT_IN.iter().find(|(n, _)| *n == name_or_path) {
            let path = format!("scenarios/sweeps/{n}.toml (built in)");
            return Sweep::parse(&path, text, n, None);
        }
        let path = Path::new(name_or_path);
        if path.extension().is_none() && !name_or_path.contains('/') && !path.exists() {
            return Err(SweepError::Unknown {
                name: name_or_path.to_string(),
            });
        }
        let text = read_bounded(path)?;
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        Sweep::parse(
            name_or_path,
            &text,
            &stem.unwrap_or_default(),
            path.parent(),
        )
    }

    /// Parse and check sweep text; `path` names it in errors; a base
    /// scenario file is looked for beside `dir` (the sweep file's folder).
    pub fn parse(
        path: &str,
        text: &str,
        stem: &str,
        dir: Option<&Path>,
    ) -> Result<Sweep, SweepError> {
        let r = Reader { path, text };
        let file: FileSweep = toml::from_str(text).map_err(|e| {
            let field = e.span().and_then(|s| field_at(text, s.start));
            let message = e
                .message()
                .trim_end()
                .replace("expected i64", "expected a whole number")
                .replace("expected f64", "expected a number");
            let message = match field {
                Some(f) => format!("`{f}`: {message}"),
                None => message,
            };
            r.invalid(e.span(), message)
        })?;
        let name = match &file.name {
            Some(n) => {
                let v = n.get_ref();
                crate::scenario::text::name(v)
                    .map_err(|p| r.invalid(Some(n.span()), format!("`name` {p}")))?;
                v.clone()
            }
            None => crate::scenario::text::name_from_stem(stem),
        };
        let description = file
            .description
            .as_ref()
            .map(|d| d.get_ref().clone())
            .unwrap_or_default();
        let (base_path, base_text, base_stem) = base_text(&r, &file.scenario, dir)?;
        Scenario::parse(&base_path, &base_text, &base_stem)?;

        let mut set = Vec::new();
        for (key, value) in file.set.iter().flatten() {
            flatten(&r, key, value.get_ref(), value.span(), &mut set)?;
        }
        let (params, plan) = r.plan(&file)?;
        if params.len() + set.len() > MAX_FIELDS {
            return Err(r.invalid(
                None,
                format!(
                    "sets or varies {} fields, more than the {MAX_FIELDS} accepted",
                    params.len() + set.len()
                ),
            ));
        }
        let mut hash = Fnv::new();
        for piece in [text, &base_text, env!("CARGO_PKG_VERSION")] {
            hash.write(piece.as_bytes());
            hash.write(&[0]);
        }
        Ok(Sweep {
            name,
            description,
            path: path.to_string(),
            text: text.to_string(),
            scenario: file.scenario.get_ref().clone(),
            base: (base_path, base_text, base_stem),
            set,
            params,
            plan,
            hash: hash.0,
        })
    }

    /// `origin` of byte range `at` of the sweep file.
    pub fn origin(&self, at: &Range<usize>) -> Origin {
        Reader {
            path: &self.path,
            text: &self.text,
        }
        .origin(Some(at.clone()))
    }
}

struct Reader<'a> {
    path: &'a str,
    text: &'a str,
}

impl Reader<'_> {
    fn origin(&self, span: Option<Range<usize>>) -> Origin {
        Origin::File {
            path: self.path.to_string(),
            position: span.map(|s| line_column(self.text, s.start)),
        }
    }

    fn invalid(&self, span: Option<Range<usize>>, message: impl Into<String>) -> SweepError {
        SweepError::Invalid {
            origin: self.origin(span),
            message: message.into(),
        }
    }

    fn field(&self, field: &Spanned<String>, table: &str) -> Result<Param, SweepError> {
        FieldPath::parse(field.get_ref())
            .map(|path| Param {
                path,
                at: field.span(),
            })
            .map_err(|why| self.invalid(Some(field.span()), format!("`{table}.field` {why}")))
    }

    fn plan(&self, file: &FileSweep) -> Result<(Vec<Param>, Plan), SweepError> {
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
            table.push(
                row.get_ref()
                    .iter()
                    .map(|v| Written {
                        value: v.get_ref().clone(),
                        at: v.span(),
                    })
                    .collect(),
            );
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
                Ok(values
                    .get_ref()
                    .iter()
                    .map(|v| Written {
                        value: v.get_ref().clone(),
                        at: v.span(),
                    })
                    .collect())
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
                let log = match axis.spacing.as_ref().map(|s| s.get_ref().as_str()) {
                    None | Some("linear") => false,
                    Some("log") => true,
                    Some(other) => {
                        let s = axis.spacing.as_ref().map(Spanned::span);
                        return Err(self.invalid(
                            s,
                            format!("`grid.spacing` is {other:?}; expected \"linear\" or \"log\""),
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
            if !(low < high) || (positive && low <= 0.0) {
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
                if !(std >= 0.0) {
                    return Err(self.invalid(Some(draw.span()), format!("`random.draw.std` must not be negative, got {std}")));
                }
                Ok(Distribution::Normal { mean, std })
            }
            other => Err(self.invalid(Some(d.distribution.span()), format!("`random.draw.distribution` is {other:?}; expected \"uniform\", \"normal\" or \"log-uniform\""))),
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

/// The `[set]` entries as paths: a quoted key is a whole path, a dotted
/// one (a nested table) is its keys joined.
fn flatten(
    r: &Reader<'_>,
    key: &str,
    value: &Value,
    at: Range<usize>,
    out: &mut Vec<(FieldPath, Written)>,
) -> Result<(), SweepError> {
    if let Value::Table(t) = value {
        for (k, v) in t {
            flatten(r, &format!("{key}.{k}"), v, at.clone(), out)?;
        }
        return Ok(());
    }
    let path = FieldPath::parse(key)
        .map_err(|why| r.invalid(Some(at.clone()), format!("`set` key `{key}` {why}")))?;
    out.push((
        path,
        Written {
            value: value.clone(),
            at,
        },
    ));
    Ok(())
}

/// The base scenario's text, as named in errors, and its stem.
fn base_text(
    r: &Reader<'_>,
    scenario: &Spanned<String>,
    dir: Option<&Path>,
) -> Result<(String, String, String), SweepError> {
    let name = scenario.get_ref();
    if let Some((n, text)) = crate::scenario::BUILT_IN.iter().find(|(n, _)| n == name) {
        return Ok((
            format!("scenarios/{n}.toml (built in)"),
            text.to_string(),
            n.to_string(),
        ));
    }
    let given = Path::new(name);
    let path = match dir {
        Some(d) if given.is_relative() => d.join(given),
        _ => given.to_path_buf(),
    };
    if !path.is_file() {
        let names = crate::scenario::Scenario::built_in_names().join(", ");
        return Err(r.invalid(Some(scenario.span()), format!("`scenario` {name:?} is neither a built-in scenario ({names}) nor a file (looked for {})", path.display())));
    }
    let text = read_bounded(&path)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok((path.display().to_string(), text, stem))
}

/// The text of `path`, refused past [`MAX_FILE_BYTES`].
fn read_bounded(path: &Path) -> Result<String, SweepError> {
    use std::io::Read;
    let error = |source| SweepError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(error)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(error)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(error(std::io::Error::other(format!(
            "more than the {} MiB accepted",
            MAX_FILE_BYTES >> 20
        ))));
    }
    String::from_utf8(bytes).map_err(|_| {
        error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "not UTF-8 text",
        ))
    })
}

/// The dotted key whose key or value holds byte `at`, if the text parses.
fn field_at(text: &str, at: usize) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    fn search(table: &DeTable<'_>, at: usize, prefix: &str, depth: usize) -> Option<String> {
        if depth > 6 {
            return None;
        }
        let holds = |r: Range<usize>| r.start <= at && at < r.end.max(r.start + 1);
        for (key, value) in table {
            let name = if prefix.is_empty() {
                key.get_ref().to_string()
            } else {
                format!("{prefix}.{}", key.get_ref())
            };
            let inner = match value.get_ref() {
                DeValue::Table(t) => search(t, at, &name, depth + 1),
                DeValue::Array(items) => items.iter().find_map(|item| match item.get_ref() {
                    DeValue::Table(t) => search(t, at, &name, depth + 1),
                    _ => None,
                }),
                _ => None,
            };
            if inner.is_some() {
                return inner;
            }
            if holds(key.span()) || holds(value.span()) {
                return Some(name);
            }
        }
        None
    }
    let table = DeTable::parse(text).ok()?;
    search(table.get_ref(), at, "", 0)
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// FNV-1a, 64 bits.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}
