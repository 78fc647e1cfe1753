//! `antik._antik`: the compiled core of the Python package. The public Python API
//! (shapes, dtypes, docstrings) is in `antik/__init__.py`; this module takes and
//! returns flat, C-contiguous float64 arrays.

mod args;
mod collision;
mod place;
mod plan;
mod reach;
mod robot;
mod solve;
mod solver;
mod targets;
mod view;

use antik::Robot;
use pyo3::prelude::*;

#[pymodule]
fn _antik(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<solver::PySolver>()?;
    m.add_class::<targets::PyTree>()?;
    m.add_class::<targets::PyTargetSolver>()?;
    m.add("BUILTINS", Robot::builtin_names())?;
    m.add("MAX_SOLUTIONS", antik::MAX_SOLUTIONS)?;
    m.add_function(wrap_pyfunction!(reach::merge_reach, m)?)?;
    m.add_function(wrap_pyfunction!(view::view_html, m)?)?;
    m.add_function(wrap_pyfunction!(view::save_page, m)?)?;
    m.add_function(wrap_pyfunction!(place::heights, m)?)?;
    m.add_function(wrap_pyfunction!(collision::spheres, m)?)?;
    Ok(())
}
