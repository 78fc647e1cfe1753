//! Solving pose rows, and the greedy trajectory.

use crate::args::*;
use crate::solver::PySolver;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Poses solved between two checks for Ctrl-C (the GIL is released meanwhile).
pub(crate) const CHUNK: usize = 2048;

#[pymethods]
impl PySolver {
    /// Solves poses given as flat rows of the top 3×4 matrix (12 values each), pose k
    /// as row `rows[k]` of the whole set. Returns (q, converged, pos_err, rot_err,
    /// iterations, status, steps, clearance) with q flat N·K·n (NaN where absent)
    /// and clearance flat N·K (NaN where absent or without a collision model), then
    /// the branch labels and sigma_min flat N·K (empty and NaN without the branch
    /// search). With `path`
    /// the poses are one trajectory (`q0`: the n joints of its start, or none) and
    /// `steps` holds each pose's largest joint change (NaN elsewhere).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (poses, rows, q0, path=false, max_step=0.5, width=12))]
    fn solve_flat<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray1<'py, f64>,
        rows: PyReadonlyArray1<'py, u64>,
        q0: Option<PyReadonlyArray1<'py, f64>>,
        path: bool,
        max_step: f64,
        width: usize,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i64>>,
        Vec<String>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Vec<String>,
        Bound<'py, PyArray1<f64>>,
    )> {
        check_width(width, poses.len(), "poses")?;
        let flat = poses.as_slice()?.to_vec();
        let total = flat.len() / width;
        let rows = rows.as_slice()?.to_vec();
        if rows.len() != total {
            return Err(PyValueError::new_err("rows: need one row index a pose"));
        }
        let targets: Vec<glam::DAffine3> = flat
            .chunks(width)
            .enumerate()
            .map(|(r, v)| {
                antik::io::poses::target_from_row(v)
                    .map_err(|why| PyValueError::new_err(format!("poses: row {r}: {why}")))
            })
            .collect::<PyResult<_>>()?;
        let (n, k) = (self.n, self.k);
        let q0: Option<Vec<f64>> = match q0 {
            Some(a) => {
                let v = a.as_slice()?.to_vec();
                if v.len() != if path { n } else { total * n } {
                    return Err(PyValueError::new_err(format!(
                        "q0: need {n} joint values a pose ({} poses)",
                        total
                    )));
                }
                Some(v)
            }
            None => None,
        };
        let mut steps = vec![f64::NAN; total];
        let mut outs = Vec::with_capacity(total);
        // A path is one sequential solve (its poses depend on each other); other
        // poses go in chunks, with Ctrl-C checked between them.
        let chunk = if path { total.max(1) } else { CHUNK };
        for start in (0..total).step_by(chunk) {
            let end = (start + chunk).min(total);
            let part = &targets[start..end];
            let out = py
                .detach(|| {
                    if path {
                        let out = self.inner.solve_trajectory(part, q0.as_deref(), max_step)?;
                        for (s, o) in steps.iter_mut().zip(&out) {
                            *s = o.step.unwrap_or(f64::NAN);
                        }
                        Ok(out)
                    } else {
                        let seeds = q0.as_deref().map(|q| &q[start * n..end * n]);
                        self.inner.solve_seeded_at(&rows[start..end], part, seeds)
                    }
                })
                .map_err(to_py)?;
            outs.extend(out);
            // Ctrl-C between chunks raises KeyboardInterrupt.
            py.check_signals()?;
        }
        let f = Flat::of(outs, k, n);
        Ok((
            f.q.into_pyarray(py),
            f.conv.into_pyarray(py),
            f.pe.into_pyarray(py),
            f.re.into_pyarray(py),
            f.its.into_pyarray(py),
            f.status,
            steps.into_pyarray(py),
            f.clear.into_pyarray(py),
            f.branch,
            f.sigma.into_pyarray(py),
        ))
    }
}

/// Outcomes as flat arrays of N·K (K solutions a pose, every one wanted: the most
/// of one pose in the call), NaN (or empty) where a pose has fewer.
pub(crate) struct Flat {
    q: Vec<f64>,
    conv: Vec<bool>,
    pe: Vec<f64>,
    re: Vec<f64>,
    its: Vec<i64>,
    status: Vec<String>,
    clear: Vec<f64>,
    branch: Vec<String>,
    sigma: Vec<f64>,
}

impl Flat {
    fn of(outs: Vec<antik::Outcome>, k: usize, n: usize) -> Flat {
        let total = outs.len();
        let k = if k == antik::MAX_SOLUTIONS {
            outs.iter()
                .map(|o| o.solutions.len())
                .max()
                .unwrap_or(1)
                .clamp(1, k)
        } else {
            k
        };
        let mut f = Flat {
            q: vec![f64::NAN; total * k * n],
            conv: vec![false; total * k],
            pe: vec![f64::NAN; total * k],
            re: vec![f64::NAN; total * k],
            its: vec![0; total],
            status: Vec::with_capacity(total),
            clear: vec![f64::NAN; total * k],
            branch: vec![String::new(); total * k],
            sigma: vec![f64::NAN; total * k],
        };
        for (p, o) in outs.into_iter().enumerate() {
            f.its[p] = o.iterations as i64;
            f.status.push(o.status.to_string());
            for (s, sol) in o.solutions.iter().take(k).enumerate() {
                let c = p * k + s;
                f.q[c * n..(c + 1) * n].copy_from_slice(&sol.q);
                f.conv[c] = sol.converged;
                f.pe[c] = sol.pos_err;
                f.re[c] = sol.rot_err;
                if let Some(cl) = &sol.clearance {
                    f.clear[c] = cl.distance;
                }
                if let Some(b) = &sol.branch {
                    f.branch[c] = b.label.text();
                    f.sigma[c] = b.sigma_min;
                }
            }
        }
        f
    }
}
