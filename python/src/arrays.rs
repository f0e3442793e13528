//! NumPy arrays from Rust buffers, through `numpy.frombuffer` over a
//! `bytearray` (so the arrays are writable and own their memory, and the
//! module needs only the stable ABI, not NumPy's C API).

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyByteArray, PyTuple};

/// The most bytes a call keeps in memory for its arrays by default
/// (`max_bytes=` raises it): 2 GiB, a minute of 1280x720 frames at 60 fps
/// is 13 GiB, so long in-memory renders are refused unless asked for.
pub const MAX_BYTES: u64 = 2 << 30;

fn numpy(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))
        .map(|m| m.bind(py))
}

/// An array of `dtype` and `shape` over `bytes` (copied once).
fn array<'py>(
    py: Python<'py>,
    bytes: &[u8],
    dtype: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let buffer = PyByteArray::new(py, bytes);
    let flat = numpy(py)?.call_method1("frombuffer", (buffer, dtype))?;
    flat.call_method1("reshape", (PyTuple::new(py, shape)?,))
}

/// A float64 array of `shape` over `values` (row-major).
pub fn f64s<'py>(py: Python<'py>, values: &[f64], shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    array(py, &bytes, "float64", shape)
}

/// A bool array of `shape` over `values`.
pub fn bools<'py>(
    py: Python<'py>,
    values: &[bool],
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let bytes: Vec<u8> = values.iter().map(|&b| u8::from(b)).collect();
    array(py, &bytes, "bool", shape)
}

/// A uint8 array of `shape` over `bytes`.
pub fn u8s<'py>(py: Python<'py>, bytes: &[u8], shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    array(py, bytes, "uint8", shape)
}

/// `value` as a C-contiguous float64 array: its shape and its values,
/// row-major (what `numpy.ascontiguousarray(value, dtype=float64)` gives).
pub fn read_f64s(value: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let py = value.py();
    let array = numpy(py)?.call_method1("ascontiguousarray", (value, "float64"))?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    let bytes: Vec<u8> = array.call_method0("tobytes")?.extract()?;
    let values = bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().unwrap_or([0; 8])))
        .collect();
    Ok((shape, values))
}
