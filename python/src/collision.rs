//! Collision checks of joint vectors, and sphere models made for a robot.

use crate::args::to_py;
use crate::robot::PyRobot;
use crate::solver::PySolver;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Per joint vector: its clearance, the link and what it is closest to, and
/// whether it is collision-free.
type Checked<'py> = (
    Bound<'py, PyArray1<f64>>,
    Vec<String>,
    Vec<String>,
    Bound<'py, PyArray1<bool>>,
);

/// A sphere file's text, its notes, and per link (name, spheres from primitives,
/// spheres fitted, mesh triangles).
type Made = (String, Vec<String>, Vec<(String, usize, usize, usize)>);

#[pymethods]
impl PySolver {
    /// The clearance of each joint vector of `q` (flat rows of n) with the solver's
    /// collision model (`antik::Solver::clearance`, as `antik clearance`): distance
    /// (NaN with nothing to check), link, other, collision-free. ValueError without
    /// a collision model or on a bad row (its index named).
    fn clearance_flat<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Checked<'py>> {
        if !self.inner.has_collision() {
            return Err(PyValueError::new_err(
                "clearance: the solver has no collision model (spheres or a world)",
            ));
        }
        let n = self.n;
        let flat = q.as_slice()?;
        if n == 0 || !q.len().is_multiple_of(n) {
            return Err(PyValueError::new_err(format!("q: need rows of {n} joints")));
        }
        let mut out = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (i, row) in flat.chunks(n).enumerate() {
            let bad = |e: antik::Error| PyValueError::new_err(format!("q row {i}: {e}"));
            let (k, free) = self.inner.check(row).map_err(bad)?;
            out.3.push(free);
            match k {
                Some(k) => {
                    out.0.push(k.distance);
                    out.1.push(k.link);
                    out.2.push(k.other);
                }
                None => {
                    out.0.push(f64::NAN);
                    out.1.push(String::new());
                    out.2.push(String::new());
                }
            }
        }
        Ok((out.0.into_pyarray(py), out.1, out.2, out.3.into_pyarray(py)))
    }
}

/// A sphere model of `robot` (`antik::Collision::sphere_file`, as `antik spheres`
/// writes it): the YAML text, the
/// notes on the geometry, and per link (name, spheres from primitives, spheres
/// fitted, mesh triangles).
#[pyfunction]
#[pyo3(signature = (robot, source, radius, max_error, package_paths, srdf, hold, samples))]
pub(crate) fn spheres(
    py: Python<'_>,
    robot: &PyRobot,
    source: &str,
    radius: f64,
    max_error: Option<f64>,
    package_paths: Vec<(String, PathBuf)>,
    srdf: Option<PathBuf>,
    hold: Vec<(String, f64)>,
    samples: usize,
) -> PyResult<Made> {
    let from: antik::SphereSource = source
        .parse()
        .map_err(|why| PyValueError::new_err(format!("source {why}")))?;
    let robot = robot.inner.with_holds(&hold).map_err(to_py)?;
    let opts = antik::SphereOptions {
        from,
        radius,
        max_error,
        package_paths,
        srdf,
        samples,
        made_by: None,
    };
    let file = py
        .detach(|| antik::Collision::sphere_file(&robot, &opts))
        .map_err(to_py)?;
    let reports = file
        .reports
        .into_iter()
        .map(|r| (r.link, r.primitive_spheres, r.mesh_spheres, r.triangles))
        .collect();
    Ok((file.yaml, file.notes, reports))
}
