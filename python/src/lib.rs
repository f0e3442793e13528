//! The `quadframe` Python module: the simulation and the renderer of the
//! quadframe crate, from Python, with NumPy arrays in and out and no files
//! in between (docs/python.md).
//!
//! - [`scenario`]: what `scenario` may be (a built-in name, a path, TOML
//!   text, a dict) and the overrides;
//! - [`simulate`]: the trajectory as arrays, the values of `--csv`;
//! - [`render`]: frames as an `(n, h, w, 4)` array or a PNG folder;
//! - [`replay`]: recorded trajectories (a CSV, or arrays) drawn and resampled;
//! - [`crazyflie`]: the Crazyflie firmware's controllers, one tick at a time;
//! - [`watch`]: the work on a thread of its own with the GIL released,
//!   a progress callback and Ctrl-C;
//! - [`arrays`]: NumPy arrays from Rust buffers and back;
//! - [`errors`]: the exceptions, with the command line's messages.

mod arrays;
mod crazyflie;
mod errors;
mod render;
mod replay;
mod scenario;
mod simulate;
mod watch;

use pyo3::prelude::*;
use pyo3::types::PyList;
use quadframe_core::scenario::Scenario;

/// The built-in scenarios, as `(name, description)` pairs, in the order
/// `quadframe --list-scenarios` prints them.
#[pyfunction]
fn list_scenarios(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    PyList::new(py, Scenario::built_in_descriptions())
}

/// A quadrotor simulated from first principles and rendered headless.
///
/// `simulate(scenario, **overrides)` returns the trajectory as NumPy
/// arrays, `render(trajectory_or_scenario, size=(w, h), ...)` its frames,
/// `replay(csv_or_arrays, ...)` a recorded trajectory, `list_scenarios()` the built-in scenarios,
/// `crazyflie.Controller(name)` the Crazyflie firmware's controllers tick by tick. See docs/python.md.
#[pymodule]
fn quadframe(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::add(m)?;
    m.add_function(wrap_pyfunction!(list_scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(replay::replay, m)?)?;
    crazyflie::add(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_BYTES", arrays::MAX_BYTES)?;
    Ok(())
}
