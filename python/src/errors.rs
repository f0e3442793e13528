//! The exceptions, and the crate's errors as them, with the message the
//! command line prints after `error: `.
//!
//! ```text
//! quadframe.Error(Exception)                everything quadframe raises
//! +-- quadframe.InputError(Error, ValueError)   bad input (the CLI's exit 2)
//! |   +-- quadframe.ScenarioError               the scenario or an override
//! +-- quadframe.RunError(Error, RuntimeError)   a failed run (the CLI's exit 1)
//!     +-- quadframe.SimulationError             the state became non-finite
//! ```
//!
//! A stop (Ctrl-C) raises Python's own `KeyboardInterrupt`.

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyType};
use quadframe_core::error::Error;

/// The classes, defined in Python so that they can have two bases.
const CLASSES: &std::ffi::CStr = c"
class Error(Exception):
    '''Everything quadframe raises (but KeyboardInterrupt).'''

class InputError(Error, ValueError):
    '''Bad input: what the command line refuses with exit code 2.'''

class ScenarioError(InputError):
    '''The scenario, one of its fields, or an override is wrong; the message names the
    file:line:column (or the override) and what was expected.'''

class RunError(Error, RuntimeError):
    '''A failed run: what the command line ends with exit code 1.'''

class SimulationError(RunError):
    '''The state became non-finite. `trajectory` holds the samples before it.'''
";

/// The names of [`CLASSES`], each added to the module.
const NAMES: [&str; 5] = [
    "Error",
    "InputError",
    "ScenarioError",
    "RunError",
    "SimulationError",
];

/// Define the exception classes and add them to `module`.
pub fn add(module: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = module.py();
    let namespace = PyDict::new(py);
    namespace.set_item("__name__", "quadframe")?;
    py.run(CLASSES, Some(&namespace), None)?;
    for name in NAMES {
        let class = namespace
            .get_item(name)?
            .ok_or_else(|| PyErr::new::<pyo3::exceptions::PyRuntimeError, _>(name))?;
        module.add(name, class)?;
    }
    Ok(())
}

/// The module's class `name` (one of [`NAMES`]).
fn class<'py>(py: Python<'py>, name: &'static str) -> PyResult<Bound<'py, PyType>> {
    static MODULE: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    let module = MODULE.get_or_try_init(py, || py.import("quadframe").map(Bound::unbind))?;
    Ok(module.bind(py).getattr(name)?.cast_into()?)
}

/// An exception of class `name` with `message`.
pub fn raise(py: Python<'_>, name: &'static str, message: String) -> PyErr {
    match class(py, name) {
        Ok(class) => PyErr::from_type(class, message),
        Err(e) => e,
    }
}

/// The crate's error as the exception of its kind.
pub fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let class = match &e {
        Error::Interrupted { .. } => None,
        Error::Scenario(_) => Some("ScenarioError"),
        Error::Simulation(_) => Some("SimulationError"),
        _ if e.exit_code() == 2 => Some("InputError"),
        _ => Some("RunError"),
    };
    // What `main` prints after `error: `.
    let text = format!("{:#}", anyhow::Error::new(e));
    match class {
        Some(class) => raise(py, class, text),
        None => PyKeyboardInterrupt::new_err(text),
    }
}

/// A scenario error (or an override's) as `ScenarioError`.
pub fn scenario(py: Python<'_>, e: quadframe_core::scenario::ScenarioError) -> PyErr {
    to_py(py, Error::Scenario(e))
}
