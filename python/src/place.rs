//! Base placement.

use crate::args::*;
use crate::reach::{map_of, reach_dict};
use crate::solver::PySolver;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

#[pymethods]
impl PySolver {
    /// The map a placement builds when none is given (`antik::place::default_map`),
    /// as `antik.reach`'s dict with its `meta`.
    fn place_map<'py>(
        &self,
        py: Python<'py>,
        map_resolution: f64,
        map_orientations: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (map, meta) = py
            .detach(|| antik::place::default_map(&self.inner, map_resolution, map_orientations))
            .map_err(to_py)?;
        reach_dict(py, map, &meta)
    }

    /// A base placement (`antik::place::place_from`) of `tasks` (flat rows of
    /// `width`) over the grid of `region`, `heights`, `yaw_steps` and `step`, the
    /// arm's base at `mount` on the planar base: `map` a path, a dict, or None (a
    /// map built with `map_resolution` and `map_orientations`), checked against
    /// this solver. With `top_only`, only the vote's `confirm` best bases
    /// (`top_bases`, rows x, y, yaw, z) and its time; else the placement's arrays,
    /// the top candidates' solutions taken from `top_q` (K·T·n) and `top_reached`
    /// (K·T) when given (solved elsewhere), the climb here.
    #[pyo3(signature = (tasks, width, map, region, heights, yaw_steps, step, mount, confirm, climb, map_resolution=0.05, map_orientations=50, top_only=false, top_q=None, top_reached=None))]
    fn place<'py>(
        &self,
        py: Python<'py>,
        tasks: PyReadonlyArray1<'py, f64>,
        width: usize,
        map: Option<Bound<'py, PyAny>>,
        region: [f64; 4],
        heights: Vec<f64>,
        yaw_steps: usize,
        step: Option<f64>,
        mount: [f64; 7],
        confirm: usize,
        climb: usize,
        map_resolution: f64,
        map_orientations: usize,
        top_only: bool,
        top_q: Option<PyReadonlyArray1<'py, f64>>,
        top_reached: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        use antik::place::{BaseGrid, PlaceOptions};
        let tasks = tasks_of(tasks.as_slice()?, width)?;
        let opts = PlaceOptions {
            region,
            step,
            heights,
            yaw_steps,
            mount: transform_of(&mount, "mount")?,
            confirm,
            climb,
        };
        // The grid's own checks before any map is built.
        BaseGrid::new(&opts, step.unwrap_or(map_resolution)).map_err(to_py)?;
        let (map, meta) = match map {
            Some(m) => {
                let (map, meta) = map_of(&m)?;
                antik::reach::check_meta(&meta, &self.inner, "map").map_err(to_py)?;
                (map, meta)
            }
            None => py
                .detach(|| antik::place::default_map(&self.inner, map_resolution, map_orientations))
                .map_err(to_py)?,
        };
        let d = PyDict::new(py);
        d.set_item("map_meta", &meta)?;
        if top_only {
            let (v, top) = py
                .detach(|| antik::place::vote_top(&self.inner, &map, &tasks, &opts))
                .map_err(to_py)?;
            let bases: Vec<f64> = top.iter().flat_map(|&i| v.grid.base(i)).collect();
            d.set_item("top_bases", bases.into_pyarray(py))?;
            return Ok(d);
        }
        let n = self.n;
        let given = match (top_q, top_reached) {
            (Some(q), Some(r)) => {
                let (q, r) = (q.as_slice()?, r.as_slice()?);
                let t = tasks.len();
                if r.len() % t.max(1) != 0 || q.len() != r.len() * n {
                    return Err(PyValueError::new_err(
                        "top_q, top_reached: need K·T·n and K·T values",
                    ));
                }
                Some(
                    r.chunks(t)
                        .zip(q.chunks(t * n))
                        .map(|(rr, qq)| {
                            rr.iter()
                                .zip(qq.chunks(n))
                                .map(|(&ok, v)| ok.then(|| v.to_vec()))
                                .collect()
                        })
                        .collect(),
                )
            }
            (None, None) => None,
            _ => {
                return Err(PyValueError::new_err(
                    "top_q and top_reached: give both or neither",
                ));
            }
        };
        let p = py
            .detach(|| antik::place::place_from(&self.inner, &map, &tasks, &opts, given))
            .map_err(to_py)?;
        placement_dict(py, &d, p, n)?;
        Ok(d)
    }

    /// Each task's first solution with the planar base at each of `bases` (flat
    /// rows `x, y, yaw, z`), the arm's base at `mount` on it
    /// (`antik::place::confirm`): `q` (K·T·n, NaN where none) and `reached` (K·T).
    #[allow(clippy::type_complexity)]
    fn place_confirm<'py>(
        &self,
        py: Python<'py>,
        tasks: PyReadonlyArray1<'py, f64>,
        width: usize,
        bases: PyReadonlyArray1<'py, f64>,
        mount: [f64; 7],
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>)> {
        let tasks = tasks_of(tasks.as_slice()?, width)?;
        let poses = antik::place::task_poses(&tasks).map_err(to_py)?;
        let mount = transform_of(&mount, "mount")?;
        let b = bases.as_slice()?;
        if !b.len().is_multiple_of(4) || b.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(
                "bases: need rows of four finite values x, y, yaw, z",
            ));
        }
        let arms: Vec<glam::DAffine3> = b
            .chunks(4)
            .map(|c| antik::place::base_pose([c[0], c[1], c[2], c[3]], &mount))
            .collect();
        let solved = py
            .detach(|| antik::place::confirm(&self.inner, &poses, &arms))
            .map_err(to_py)?;
        let n = self.n;
        let q: Vec<f64> = solved
            .iter()
            .flatten()
            .flat_map(|s| s.clone().unwrap_or_else(|| vec![f64::NAN; n]))
            .collect();
        let reached: Vec<bool> = solved.iter().flatten().map(Option::is_some).collect();
        Ok((q.into_pyarray(py), reached.into_pyarray(py)))
    }
}

/// A placement's arrays into `d` (flat; `shape` the grid's, `k` and `t` the
/// candidates and tasks).
pub(crate) fn placement_dict<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    p: antik::place::Placement,
    n: usize,
) -> PyResult<()> {
    let g = &p.vote.grid;
    d.set_item("shape", g.shape().to_vec())?;
    d.set_item("x", g.x.clone().into_pyarray(py))?;
    d.set_item("y", g.y.clone().into_pyarray(py))?;
    d.set_item("yaw", g.yaw.clone().into_pyarray(py))?;
    d.set_item("z", g.z.clone().into_pyarray(py))?;
    let c = &p.candidates;
    let col = |f: &dyn Fn(&antik::place::Candidate) -> f64| c.iter().map(f).collect::<Vec<f64>>();
    let bases: Vec<f64> = c.iter().flat_map(|c| c.base).collect();
    let (q, reached) = p.flat_solutions(n);
    d.set_item("k", c.len())?;
    d.set_item("t", c.first().map_or(0, |c| c.q.len()))?;
    d.set_item("bases", bases.into_pyarray(py))?;
    d.set_item("candidate_score", col(&|c| c.score).into_pyarray(py))?;
    d.set_item("candidate_estimate", col(&|c| c.estimate).into_pyarray(py))?;
    d.set_item("confirmed", col(&|c| c.confirmed).into_pyarray(py))?;
    d.set_item("candidate_q", q.into_pyarray(py))?;
    d.set_item("candidate_reached", reached.into_pyarray(py))?;
    d.set_item("vote_seconds", p.vote_seconds)?;
    d.set_item("confirm_seconds", p.confirm_seconds)?;
    let v = p.vote;
    d.set_item("score", v.score.into_pyarray(py))?;
    d.set_item("estimate", v.estimate.into_pyarray(py))?;
    d.set_item("blocked", v.blocked.into_pyarray(py))?;
    Ok(())
}

/// A placement from its arrays as flat float64 (`antik.place`'s dict, or read
/// from `antik place`'s `.npz`): `(name, shape, values)`, `blocked` as 0/1, and
/// the meta text.
pub(crate) fn place_of(
    arrays: FlatArrays,
    meta: Option<String>,
) -> PyResult<antik::view::PlaceLayer> {
    use antik::io::npz::{Arrays, Values};
    let mut a = Arrays::new();
    for (name, shape, v) in arrays {
        let values = if name == "blocked" {
            Values::Bool(v.iter().map(|&x| x != 0.0).collect())
        } else {
            Values::F64(v)
        };
        a.insert(name, (shape, values));
    }
    if let Some(m) = meta {
        a.insert("meta".into(), (Vec::new(), Values::Text(m)));
    }
    antik::view::PlaceLayer::from_arrays(&a, "place (a dict)").map_err(to_py)
}

/// The heights of a z range `(a, b, step)`, by the library's rule
/// (`antik::place::heights`).
#[pyfunction]
pub(crate) fn heights(lo: f64, hi: f64, step: f64) -> PyResult<Vec<f64>> {
    antik::place::heights(lo, hi, step)
        .map_err(|why| PyValueError::new_err(format!("z_range ({lo}, {hi}, {step}): {why}")))
}
