//! `Robot`: a chain, its FK and its metadata.

use crate::args::*;
use antik::Robot;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A serial arm (built-in, TOML DH file or URDF chain).
#[pyclass(name = "Robot", module = "antik._antik", frozen)]
pub(crate) struct PyRobot {
    pub(crate) inner: Robot,
}

#[pymethods]
impl PyRobot {
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        Robot::builtin(name)
            .map(|inner| PyRobot { inner })
            .map_err(to_py)
    }

    #[staticmethod]
    #[pyo3(signature = (path, base=None, tip=None))]
    fn from_urdf(path: PathBuf, base: Option<&str>, tip: Option<&str>) -> PyResult<Self> {
        Robot::from_urdf_with(&path, base, tip)
            .map(|inner| PyRobot { inner })
            .map_err(to_py)
    }

    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        Robot::from_toml(&path)
            .map(|inner| PyRobot { inner })
            .map_err(to_py)
    }

    #[getter]
    fn n(&self) -> usize {
        self.inner.dof()
    }

    /// The robot with its tool frame at `pose` (`x y z qw qx qy qz`) in the frame
    /// of `link` (`antik::Robot::with_tool`).
    fn with_tool(&self, link: &str, pose: [f64; 7]) -> PyResult<Self> {
        Ok(PyRobot {
            inner: self.inner.with_tool(link, &pose).map_err(to_py)?,
        })
    }

    /// Where it was read from: its file, or `built-in NAME`.
    #[getter]
    fn source(&self) -> String {
        self.inner.chain().source.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// Limits as a flat list `[lo1, hi1, lo2, hi2, …]`.
    fn limits_flat(&self) -> Vec<f64> {
        self.inner.limits().into_iter().flatten().collect()
    }

    /// FK of joint vectors stored one after another; returns the 4×4 matrices flat.
    fn fk_flat<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = q.as_slice()?;
        let poses = self.inner.fk_batch(q).map_err(to_py)?;
        let mut out = Vec::with_capacity(poses.len() * 16);
        for a in poses {
            let m = a.matrix3;
            let t = a.translation;
            for (r, ti) in [(0, t.x), (1, t.y), (2, t.z)] {
                out.extend([m.x_axis[r], m.y_axis[r], m.z_axis[r], ti]);
            }
            out.extend([0.0, 0.0, 0.0, 1.0]);
        }
        Ok(out.into_pyarray(py))
    }

    /// `count` random poses by `antik::sample::Sampler` (as `antik sample`): the
    /// poses flat (`count`·7: x y z qw qx qy qz) and the joints they came from
    /// (`count`·n).
    #[pyo3(signature = (count, seed=0, near_limit=0, fix=Vec::new(), unreachable=false))]
    fn sample_flat<'py>(
        &self,
        py: Python<'py>,
        count: usize,
        seed: u64,
        near_limit: usize,
        fix: Vec<(usize, f64)>,
        unreachable: bool,
    ) -> PyResult<ArrayPair<'py>> {
        const MOST: usize = 100_000_000;
        if count > MOST {
            return Err(PyValueError::new_err(format!(
                "count {count}: at most {MOST} poses a call"
            )));
        }
        let sampler = antik::sample::Sampler::new(&self.inner, seed, near_limit, &fix, unreachable)
            .map_err(to_py)?;
        let (poses, q) = py.detach(|| {
            let mut poses = Vec::with_capacity(count * 7);
            let mut q = Vec::with_capacity(count * self.inner.dof());
            for s in sampler.take(count) {
                poses.extend(s.pose);
                q.extend(s.q);
            }
            (poses, q)
        });
        Ok((poses.into_pyarray(py), q.into_pyarray(py)))
    }

    fn __repr__(&self) -> String {
        format!(
            "antik.Robot({:?}, n={})",
            self.inner.name(),
            self.inner.dof()
        )
    }
}
