//! What `scenario` may be, read through the crate's own reader so that
//! every refusal is the command line's: a built-in name, a path (a `str`
//! or an `os.PathLike`), TOML text, or a dict of the file's fields
//! (written as TOML text, then read as the file would be).

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use quadframe_core::scenario::{Overrides, Scenario, ScenarioError};
use quadframe_core::sim::Integrator;

use crate::errors;

/// How errors name TOML text given as a string.
pub const STRING_PATH: &str = "<string>";
/// How errors name a dict's fields (the TOML written from them).
pub const DICT_PATH: &str = "<dict>";
/// The name of a scenario given as text or a dict that names none.
const FALLBACK_NAME: &str = "scenario";
/// Deepest nesting of a dict scenario (tables in tables, arrays in arrays):
/// the file format nests three deep, so this only stops a runaway.
const MAX_DEPTH: usize = 16;
/// Most entries in a dict scenario, all levels together.
const MAX_ENTRIES: usize = 1_000_000;

/// The command line's overrides, as keyword arguments.
#[derive(Debug, Default)]
pub struct Args {
    pub duration: Option<f64>,
    pub dt: Option<f64>,
    pub fps: Option<i64>,
    pub integrator: Option<String>,
    pub allow_long_run: bool,
}

impl Args {
    fn overrides(&self) -> Result<Overrides, ScenarioError> {
        let integrator = self
            .integrator
            .as_deref()
            .map(|name| {
                name.parse::<Integrator>()
                    .map_err(|e| ScenarioError::flag("integrator", e.to_string()))
            })
            .transpose()?;
        Ok(Overrides {
            duration: self.duration,
            dt: self.dt,
            fps: self.fps,
            integrator,
            allow_long_run: self.allow_long_run,
        })
    }
}

/// `scenario` read and checked, with `args` applied.
pub fn load(scenario: &Bound<'_, PyAny>, args: &Args) -> PyResult<Scenario> {
    let py = scenario.py();
    let overrides = args.overrides().map_err(|e| errors::scenario(py, e))?;
    let loaded = if let Ok(dict) = scenario.cast::<PyDict>() {
        let text = dict_to_toml(dict)?;
        Scenario::parse_with(DICT_PATH, &text, FALLBACK_NAME, &overrides)
    } else if let Ok(text) = scenario.cast::<PyString>() {
        let text = text.to_cow()?;
        from_str(&text, &overrides)
    } else if scenario.hasattr("__fspath__")? {
        let path: std::path::PathBuf = scenario.extract()?;
        Scenario::load_with(&path.to_string_lossy(), &overrides)
    } else {
        let kind = scenario.get_type().name()?;
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "scenario must be a built-in name, a path, TOML text or a dict; got {kind}"
        )));
    };
    loaded.map_err(|e| errors::scenario(py, e))
}

/// A string: a built-in name, else an existing file, else TOML text where
/// it looks like some (a newline, `=` or `[`), else a name or path (whose
/// refusal lists the built-in names, as `--scenario` does).
fn from_str(text: &str, overrides: &Overrides) -> Result<Scenario, ScenarioError> {
    let is_built_in = Scenario::built_in_names().contains(&text);
    let is_file = !is_built_in && std::path::Path::new(text).is_file();
    let looks_like_toml = text.contains(['\n', '=', '[']);
    if !is_built_in && !is_file && looks_like_toml {
        Scenario::parse_with(STRING_PATH, text, FALLBACK_NAME, overrides)
    } else {
        Scenario::load_with(text, overrides)
    }
}

/// A dict of a scenario file's fields as TOML text.
pub fn dict_to_toml(dict: &Bound<'_, PyDict>) -> PyResult<String> {
    let mut entries = 0;
    let table = table(dict, "", 0, &mut entries)?;
    toml::to_string(&table).map_err(|e| {
        pyo3::exceptions::PyValueError::new_err(format!("the dict has no TOML form: {e}"))
    })
}

/// A dict value with no TOML form, as `ScenarioError`, naming its key.
fn not_toml(py: Python<'_>, key: &str, message: String) -> PyErr {
    let at = if key.is_empty() { "the dict" } else { key };
    errors::raise(py, "ScenarioError", format!("{DICT_PATH}: {at}: {message}"))
}

fn table(
    dict: &Bound<'_, PyDict>,
    key: &str,
    depth: usize,
    entries: &mut usize,
) -> PyResult<toml::Table> {
    let py = dict.py();
    let mut out = toml::Table::new();
    for (k, v) in dict.iter() {
        let Ok(name) = k.extract::<String>() else {
            let message = format!("keys must be strings; got {}", k.repr()?);
            return Err(not_toml(py, key, message));
        };
        let path = if key.is_empty() {
            name.clone()
        } else {
            format!("{key}.{name}")
        };
        out.insert(name, value(&v, &path, depth + 1, entries)?);
    }
    Ok(out)
}

/// One value as TOML: bool, int, float, str, list/tuple (array), dict
/// (table), or anything NumPy-like with `tolist()`.
fn value(
    v: &Bound<'_, PyAny>,
    key: &str,
    depth: usize,
    entries: &mut usize,
) -> PyResult<toml::Value> {
    let py = v.py();
    *entries += 1;
    if depth > MAX_DEPTH || *entries > MAX_ENTRIES {
        return Err(not_toml(
            py,
            key,
            format!("nested deeper than {MAX_DEPTH} or more than {MAX_ENTRIES} entries"),
        ));
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let Ok(n) = v.extract::<i64>() else {
            let message = format!("{} does not fit in 64 bits", v.repr()?);
            return Err(not_toml(py, key, message));
        };
        return Ok(toml::Value::Integer(n));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(table(d, key, depth, entries)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (k, item) in v.try_iter()?.enumerate() {
            items.push(value(&item?, &format!("{key}[{k}]"), depth + 1, entries)?);
        }
        return Ok(toml::Value::Array(items));
    }
    if v.hasattr("tolist")? {
        // A NumPy array or scalar: its Python form.
        return value(&v.call_method0("tolist")?, key, depth, entries);
    }
    let kind = v.get_type().name()?;
    Err(not_toml(
        py,
        key,
        format!("a {kind} has no TOML form (expected a bool, int, float, str, list or dict)"),
    ))
}
