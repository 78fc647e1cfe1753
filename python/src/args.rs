//! What crosses between Python and the library: errors, memory limits, pose rows
//! and transforms.

use numpy::PyArray1;
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;

pub(crate) fn to_py(e: antik::Error) -> PyErr {
    match &e {
        antik::Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        antik::Error::Interrupted => PyKeyboardInterrupt::new_err(e.to_string()),
        antik::Error::Gpu(_) => PyRuntimeError::new_err(e.to_string()),
        antik::Error::Parameter { name, .. } if name == "max_memory" => {
            PyMemoryError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// `max_memory` in MiB, or the library's default (4 GiB, or what the machine has
/// free if less).
pub(crate) fn mib_or_default(mib: Option<u64>) -> u64 {
    mib.map_or_else(antik::reach::default_max_memory, |m| {
        m.saturating_mul(1 << 20)
    })
}

/// Flat pose rows of `width` values each (7, 12 or 16, as `target_from_row`
/// takes them), `len` values in all: ValueError naming `what` otherwise.
pub(crate) fn check_width(width: usize, len: usize, what: &str) -> PyResult<()> {
    if !matches!(width, 7 | 12 | 16) || !len.is_multiple_of(width) {
        return Err(PyValueError::new_err(format!(
            "{what}: need 7 (x y z qw qx qy qz), 12 (3×4 matrix) or 16 (4×4 matrix) values a pose"
        )));
    }
    Ok(())
}

/// Task poses from flat rows of `width` (7, 12 or 16) values: ValueError naming the
/// first that is not a rigid pose.
pub(crate) fn tasks_of(flat: &[f64], width: usize) -> PyResult<Vec<glam::DAffine3>> {
    check_width(width, flat.len(), "tasks")?;
    if flat.is_empty() {
        return Err(PyValueError::new_err("tasks: need one or more poses"));
    }
    flat.chunks(width)
        .enumerate()
        .map(|(k, v)| {
            antik::io::poses::target_from_row(v)
                .and_then(|t| {
                    antik::place::task_poses(&[t])
                        .map(|_| t)
                        .map_err(|e| e.to_string())
                })
                .map_err(|why| PyValueError::new_err(format!("tasks: row {k}: {why}")))
        })
        .collect()
}

/// `[x, y, z, qw, qx, qy, qz]` as a rigid transform (ValueError naming `what`).
pub(crate) fn transform_of(v: &[f64; 7], what: &str) -> PyResult<glam::DAffine3> {
    antik::io::poses::target_from_quat(v)
        .map_err(|why| PyValueError::new_err(format!("{what}: {why}")))
}

/// Two float64 arrays back to Python.
pub(crate) type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A placement's arrays as the binding takes them: `(name, shape, values)`.
pub(crate) type FlatArrays = Vec<(String, Vec<usize>, Vec<f64>)>;
