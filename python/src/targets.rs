//! `Tree` and `TargetSolver`: several targets on a URDF robot loaded whole.

use crate::args::*;
use antik::{Target, TargetOptions, TargetSolver, Tree};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A URDF robot loaded whole.
#[pyclass(name = "Tree", module = "antik._antik", frozen)]
pub(crate) struct PyTree {
    pub(crate) inner: Tree,
}

#[pymethods]
impl PyTree {
    #[staticmethod]
    fn from_urdf(path: PathBuf) -> PyResult<Self> {
        Tree::from_urdf(&path)
            .map(|inner| PyTree { inner })
            .map_err(to_py)
    }

    #[getter]
    fn n(&self) -> usize {
        self.inner.dof()
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names()
    }

    #[getter]
    fn links(&self) -> Vec<String> {
        self.inner.links()
    }

    #[getter]
    fn root(&self) -> String {
        self.inner.root().to_string()
    }

    /// Limits flat `[lo1, hi1, …]` (±inf for a continuous joint).
    fn limits_flat(&self) -> Vec<f64> {
        self.inner.limits().into_iter().flatten().collect()
    }

    /// The 4×4 poses (flat) of `links` at each joint vector of `q` (flat, n a
    /// row), the root at `base` (x y z qw qx qy qz) when given.
    #[pyo3(signature = (q, links, base=None))]
    fn fk_flat<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        links: Vec<String>,
        base: Option<[f64; 7]>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = q.as_slice()?;
        let n = self.inner.dof();
        if n == 0 || !q.len().is_multiple_of(n) {
            return Err(PyValueError::new_err(format!(
                "q: need {n} joint values a row"
            )));
        }
        let base = match base {
            Some(b) => transform_of(&b, "base")?,
            None => glam::DAffine3::IDENTITY,
        };
        let names: Vec<&str> = links.iter().map(String::as_str).collect();
        let mut out = Vec::with_capacity(q.len() / n * names.len() * 16);
        for row in q.chunks(n) {
            for a in self.inner.fk_based(row, &base, &names).map_err(to_py)? {
                let (m, t) = (a.matrix3, a.translation);
                for (r, ti) in [(0, t.x), (1, t.y), (2, t.z)] {
                    out.extend([m.x_axis[r], m.y_axis[r], m.z_axis[r], ti]);
                }
                out.extend([0.0, 0.0, 0.0, 1.0]);
            }
        }
        Ok(out.into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        format!(
            "antik.Tree({:?}, n={}, links={})",
            self.inner.name(),
            self.inner.dof(),
            self.inner.links().len()
        )
    }
}

/// What a target asks, as Python gives it: a tuple of its label (`link` or
/// `link@ref`), whether it is a whole pose, its tolerance (position, rotation),
/// its per-axis tolerances, its weight, its tool frame and its look-at axis.
#[derive(Clone, Debug, PartialEq, FromPyObject)]
pub(crate) struct TargetArg(
    String,
    bool,
    Option<(f64, f64)>,
    Option<[f64; 6]>,
    Option<f64>,
    Option<[f64; 7]>,
    Option<[f64; 3]>,
);

fn target_of(t: &TargetArg) -> Target {
    let TargetArg(label, pose, tol, axis_tol, weight, tool, look_at) = t;
    let (link, reference) = match label.split_once('@') {
        Some((l, r)) => (l, Some(r)),
        None => (label.as_str(), None),
    };
    let mut x = match (look_at, *pose) {
        (Some(a), _) => Target::look_at(link, *a),
        (None, true) => Target::pose(link),
        (None, false) => Target::position(link),
    };
    if let Some(r) = reference {
        x = x.relative_to(r);
    }
    if let Some((p, r)) = tol {
        x = x.tol(*p, *r);
    }
    if let Some(a) = axis_tol {
        x = x.axis_tol(*a);
    }
    if let Some(w) = weight {
        x = x.weight(*w);
    }
    if let Some(p) = tool {
        x = x.tool(*p);
    }
    x
}

/// The library's several-target solver over a tree, for the targets of one call.
#[pyclass(name = "TargetSolver", module = "antik._antik", frozen)]
pub(crate) struct PyTargetSolver {
    inner: TargetSolver,
    n: usize,
    targets: usize,
}

/// What a solve returns: q, converged, pos_err, rot_err, per-target errors
/// (N·T·2), base (N·7), iterations.
type Solved<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
);

/// What a sample returns: per target its rows, the joints, the root's poses.
type Sampled<'py> = (
    Vec<Bound<'py, PyArray1<f64>>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

#[pymethods]
impl PyTargetSolver {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (tree, targets, floating_base=false, restarts=20, start_iter=100, seed=0, chain_groups=true, posture=None, posture_middle=false, posture_weight=Vec::new()))]
    fn new(
        tree: &PyTree,
        targets: Vec<TargetArg>,
        floating_base: bool,
        restarts: usize,
        start_iter: usize,
        seed: u64,
        chain_groups: bool,
        posture: Option<Vec<f64>>,
        posture_middle: bool,
        posture_weight: Vec<f64>,
    ) -> PyResult<Self> {
        let ts: Vec<Target> = targets.iter().map(target_of).collect();
        let opts = TargetOptions {
            starts: restarts,
            iterations: start_iter,
            floating_base,
            seed,
            chains: chain_groups,
            posture: (posture_middle || posture.is_some()).then_some(antik::Posture {
                reference: posture,
                weight: posture_weight,
                rounds: 20,
            }),
            ..TargetOptions::default()
        };
        Ok(PyTargetSolver {
            inner: TargetSolver::new(&tree.inner, &ts, &opts).map_err(to_py)?,
            n: tree.inner.dof(),
            targets: ts.len(),
        })
    }

    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels().to_vec()
    }

    #[getter]
    fn groups(&self) -> (usize, usize) {
        (self.inner.groups(), self.inner.chain_groups())
    }

    /// Solves N rows: `poses` holds, per target in order, N flat rows of
    /// `widths[t]` values (see `rows_of`); `q0` flat N·n seeds or none; row k is
    /// row `first_row + k` of the whole set.
    #[pyo3(signature = (poses, widths, q0=None, first_row=0))]
    fn solve_flat<'py>(
        &self,
        py: Python<'py>,
        poses: Vec<PyReadonlyArray1<'py, f64>>,
        widths: Vec<usize>,
        q0: Option<PyReadonlyArray1<'py, f64>>,
        first_row: u64,
    ) -> PyResult<Solved<'py>> {
        let targets = self.rows_of(&poses, &widths)?;
        let rows = targets.len();
        let seeds: Option<Vec<Vec<f64>>> = match q0 {
            Some(a) => {
                let v = a.as_slice()?;
                if v.len() != rows * self.n {
                    return Err(PyValueError::new_err(format!(
                        "q0: need {} joint values a row ({rows} rows)",
                        self.n
                    )));
                }
                Some(v.chunks(self.n.max(1)).map(<[f64]>::to_vec).collect())
            }
            None => None,
        };
        let outs = py
            .detach(|| {
                self.inner
                    .solve_targets_at(first_row, &targets, seeds.as_deref())
            })
            .map_err(to_py)?;
        Ok(solved_arrays(py, outs, self.n))
    }

    /// Solves N rows in order as one trajectory (`TargetSolver::solve_trajectory`):
    /// `poses` as for `solve_flat`, `q0` the n joints it starts from or none. Returns
    /// what `solve_flat` does, then each row's largest joint step from the previous
    /// (NaN for the first without `q0`).
    #[pyo3(signature = (poses, widths, q0=None, first_row=0))]
    fn trajectory_flat<'py>(
        &self,
        py: Python<'py>,
        poses: Vec<PyReadonlyArray1<'py, f64>>,
        widths: Vec<usize>,
        q0: Option<Vec<f64>>,
        first_row: u64,
    ) -> PyResult<(Solved<'py>, Bound<'py, PyArray1<f64>>)> {
        let targets = self.rows_of(&poses, &widths)?;
        let ids: Vec<u64> = (0..targets.len() as u64).map(|k| first_row + k).collect();
        let start = q0.map(|q| (q, glam::DAffine3::IDENTITY));
        let (outs, steps) = py
            .detach(|| self.inner.solve_trajectory(&ids, &targets, start))
            .map_err(to_py)?;
        let steps: Vec<f64> = steps.into_iter().map(|s| s.unwrap_or(f64::NAN)).collect();
        Ok((solved_arrays(py, outs, self.n), steps.into_pyarray(py)))
    }

    /// `count` rows of reachable targets (as `antik sample --target`): per target
    /// flat rows of 7, the joints (count·n) and the root's poses (count·7).
    #[pyo3(signature = (count, seed=0))]
    fn sample_flat<'py>(&self, py: Python<'py>, count: usize, seed: u64) -> PyResult<Sampled<'py>> {
        const MOST: usize = 10_000_000;
        if count > MOST {
            return Err(PyValueError::new_err(format!(
                "count {count}: at most {MOST} rows a call"
            )));
        }
        let samples = py.detach(|| self.inner.sample(count, seed));
        let mut per = vec![Vec::with_capacity(count * 7); self.targets];
        let (mut q, mut base) = (Vec::new(), Vec::new());
        for s in samples {
            for (t, p) in s.poses.iter().enumerate() {
                per[t].extend(p);
            }
            q.extend(s.q);
            let r = glam::DQuat::from_mat3(&s.base.matrix3).normalize();
            let t = s.base.translation;
            base.extend([t.x, t.y, t.z, r.w, r.x, r.y, r.z]);
        }
        Ok((
            per.into_iter().map(|v| v.into_pyarray(py)).collect(),
            q.into_pyarray(py),
            base.into_pyarray(py),
        ))
    }
}

impl PyTargetSolver {
    /// Rows of poses from per-target flat arrays of 7 values a row.
    /// Rows of poses from per-target flat arrays, `widths[t]` values a row: 7, 12
    /// or 16 for a pose (the library's one rule, `target_from_row`), 3 for a
    /// position.
    fn rows_of(
        &self,
        poses: &[PyReadonlyArray1<'_, f64>],
        widths: &[usize],
    ) -> PyResult<Vec<Vec<glam::DAffine3>>> {
        if poses.len() != self.targets || widths.len() != self.targets {
            return Err(PyValueError::new_err(format!(
                "poses: need {} arrays and widths, one a target",
                self.targets
            )));
        }
        let flats: Vec<&[f64]> = poses
            .iter()
            .map(|p| p.as_slice())
            .collect::<Result<_, _>>()?;
        let labels = self.inner.labels();
        let width = |t: usize| -> PyResult<usize> {
            match widths[t] {
                w @ (3 | 7 | 12 | 16) => Ok(w),
                w => Err(PyValueError::new_err(format!(
                    "targets[{:?}]: {w} values a row: need 3, 7, 12 or 16",
                    labels[t]
                ))),
            }
        };
        let rows = match flats.first() {
            Some(f) => f.len() / width(0)?,
            None => 0,
        };
        let mut targets = vec![Vec::with_capacity(self.targets); rows];
        for (t, f) in flats.iter().enumerate() {
            let w = width(t)?;
            if f.len() != rows * w {
                return Err(PyValueError::new_err(format!(
                    "targets[{:?}]: need {rows} rows of {w} values, as the first target",
                    labels[t]
                )));
            }
            for (r, v) in f.chunks(w).enumerate() {
                let pose = if w == 3 {
                    antik::io::poses::target_from_row(&[v[0], v[1], v[2], 1.0, 0.0, 0.0, 0.0])
                } else {
                    antik::io::poses::target_from_row(v)
                };
                targets[r].push(pose.map_err(|why| {
                    PyValueError::new_err(format!("targets[{:?}]: row {r}: {why}", labels[t]))
                })?);
            }
        }
        Ok(targets)
    }
}

/// A solve's outcomes as the arrays `solve_flat` returns.
fn solved_arrays<'py>(py: Python<'py>, outs: Vec<antik::TargetOutcome>, n: usize) -> Solved<'py> {
    let rows = outs.len();
    let mut q = Vec::with_capacity(rows * n);
    let (mut conv, mut pe, mut re, mut errs, mut base, mut its) =
        (vec![], vec![], vec![], vec![], vec![], vec![]);
    for o in outs {
        q.extend(&o.x);
        conv.push(o.converged);
        let (p, r) = o.worst();
        pe.push(p);
        re.push(r);
        for (a, b) in &o.errors {
            errs.extend([*a, *b]);
        }
        let [qw, qx, qy, qz] = o.base.to_quat();
        base.extend([o.base.t[0], o.base.t[1], o.base.t[2], qw, qx, qy, qz]);
        its.push(o.iterations as i64);
    }
    (
        q.into_pyarray(py),
        conv.into_pyarray(py),
        pe.into_pyarray(py),
        re.into_pyarray(py),
        errs.into_pyarray(py),
        base.into_pyarray(py),
        its.into_pyarray(py),
    )
}
