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
use super::plan::{FileAxis, FileCases, FileRandom, Plan};
use super::{MAX_FIELDS, SweepError};
use crate::scenario::keys::toml_problem;
use crate::scenario::text::{line_column, quote};
use crate::scenario::{Origin, Scenario};

/// The built-in sweeps: name and the text of `scenarios/sweeps/<name>.toml`.
pub const BUILT_IN: [(&str, &str); 1] = [(
    "tumble-rates",
    include_str!("../../../../scenarios/sweeps/tumble-rates.toml"),
)];

/// Longest sweep file (and base scenario file) read, bytes.
const MAX_FILE_BYTES: u64 = 1 << 20;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileSweep {
    pub(super) name: Option<Spanned<String>>,
    pub(super) description: Option<Spanned<String>>,
    pub(super) scenario: Spanned<String>,
    pub(super) set: Option<BTreeMap<String, Spanned<Value>>>,
    pub(super) grid: Option<Spanned<Vec<FileAxis>>>,
    pub(super) random: Option<Spanned<FileRandom>>,
    pub(super) cases: Option<Spanned<FileCases>>,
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

impl From<&Spanned<Value>> for Written {
    fn from(v: &Spanned<Value>) -> Written {
        Written {
            value: v.get_ref().clone(),
            at: v.span(),
        }
    }
}

/// The base scenario as read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BaseText {
    /// Its file as errors name it (or the built-in's name).
    pub label: String,
    /// Its text.
    pub text: String,
    /// Its file stem: the scenario's name where the text gives none.
    pub stem: String,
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
    /// The base scenario's text.
    pub base: BaseText,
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
            let message = match toml_problem(text, &e) {
                (Some(f), message) => format!("`{f}`: {message}"),
                (None, message) => message,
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
        for (n, p) in params.iter().enumerate() {
            if let Some(q) = params[..n].iter().find(|q| q.path.overlaps(&p.path)) {
                let (line, _) = line_column(text, q.at.start);
                return Err(r.invalid(
                    Some(p.at.clone()),
                    if q.path == p.path {
                        format!(
                            "`{}` is varied twice (also on line {line}); vary each field once",
                            p.path.text
                        )
                    } else {
                        // Both were set, the later winning, under one
                        // column name twice.
                        format!(
                            "`{}` overlaps `{}` (line {line}): one is part of the other, so a case would set it twice; vary the whole or its entries, not both",
                            p.path.text, q.path.text
                        )
                    },
                ));
            }
        }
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
            base: BaseText {
                label: base_path,
                text: base_text,
                stem: base_stem,
            },
            set,
            params,
            plan,
            hash: hash.0,
        })
    }

    /// `origin` of byte range `at` of the sweep file.
    pub fn origin(&self, at: &Range<usize>) -> Origin {
        Origin::in_text(&self.path, &self.text, Some(at.clone()))
    }
}

pub(super) struct Reader<'a> {
    pub(super) path: &'a str,
    pub(super) text: &'a str,
}

impl Reader<'_> {
    pub(super) fn invalid(
        &self,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> SweepError {
        SweepError::Invalid {
            origin: Origin::in_text(self.path, self.text, span),
            message: message.into(),
        }
    }

    pub(super) fn field(&self, field: &Spanned<String>, table: &str) -> Result<Param, SweepError> {
        FieldPath::parse(field.get_ref())
            .map(|path| Param {
                path,
                at: field.span(),
            })
            .map_err(|why| self.invalid(Some(field.span()), format!("`{table}.field` {why}")))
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
        .map_err(|why| r.invalid(Some(at.clone()), format!("`set` key {} {why}", quote(key))))?;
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
        return Err(r.invalid(
            Some(scenario.span()),
            format!(
                "`scenario` {} is neither a built-in scenario ({names}) nor a file (looked for {})",
                quote(name),
                quote(&path.display().to_string())
            ),
        ));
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
    let file = crate::stop::open_input(path).map_err(error)?;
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
