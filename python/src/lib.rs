//! `antik._antik`: the compiled core of the Python package. The public Python API
//! (shapes, dtypes, docstrings) is in `antik/__init__.py`; this module takes and
//! returns flat, C-contiguous float64 arrays.

use antik::{Backend, Robot, Solver};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyboardInterrupt, PyMemoryError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Poses solved between two checks for Ctrl-C (the GIL is released meanwhile).
const CHUNK: usize = 2048;

/// `max_memory` in MiB, or the library's default (4 GiB, or what the machine has
/// free if less).
fn mib_or_default(mib: Option<u64>) -> u64 {
    mib.map_or_else(antik::reach::default_max_memory, |m| {
        m.saturating_mul(1 << 20)
    })
}

fn to_py(e: antik::Error) -> PyErr {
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

/// A serial arm (built-in, TOML DH file or URDF chain).
#[pyclass(name = "Robot", module = "antik._antik", frozen)]
struct PyRobot {
    inner: Robot,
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

/// Flat pose rows of `width` values each (7, 12 or 16, as `target_from_row`
/// takes them), `len` values in all: ValueError naming `what` otherwise.
fn check_width(width: usize, len: usize, what: &str) -> PyResult<()> {
    if !matches!(width, 7 | 12 | 16) || !len.is_multiple_of(width) {
        return Err(PyValueError::new_err(format!(
            "{what}: need 7 (x y z qw qx qy qz), 12 (3×4 matrix) or 16 (4×4 matrix) values a pose"
        )));
    }
    Ok(())
}

/// A solver over one robot.
#[pyclass(name = "Solver", module = "antik._antik", frozen)]
struct PySolver {
    inner: Solver,
    n: usize,
    k: usize,
}

#[pymethods]
impl PySolver {
    #[new]
    #[pyo3(signature = (robot, backend, pos_tol, rot_tol, solutions, seed, max_iter, fix, prefer, tol=None, all_solutions=false, budget_ms=None, spheres=None, world=None, self_collision=true, margin=None, spheres_text=None, world_text=None, kernel_collision=false, copies=false, package_paths=Vec::new(), srdf=None, hold=Vec::new()))]
    fn new(
        py: Python<'_>,
        robot: &PyRobot,
        backend: &str,
        pos_tol: f64,
        rot_tol: f64,
        solutions: usize,
        seed: u64,
        max_iter: usize,
        fix: Vec<(usize, f64)>,
        prefer: &str,
        tol: Option<[f64; 6]>,
        all_solutions: bool,
        budget_ms: Option<f64>,
        spheres: Option<PathBuf>,
        world: Option<PathBuf>,
        self_collision: bool,
        margin: Option<f64>,
        spheres_text: Option<String>,
        world_text: Option<String>,
        kernel_collision: bool,
        copies: bool,
        package_paths: Vec<(String, PathBuf)>,
        srdf: Option<PathBuf>,
        hold: Vec<(String, f64)>,
    ) -> PyResult<Self> {
        // Joints beside the chain held (a gripper's fingers): their links' geometry
        // is placed there.
        let held = robot.inner.with_holds(&hold).map_err(to_py)?;
        let robot = &held;
        // The library's names (antik::Prefer, antik::Backend), one list for every front.
        let prefer: antik::Prefer = prefer.parse().map_err(to_py)?;
        let b: Backend = backend.parse().map_err(to_py)?;
        let mut builder = Solver::builder(robot)
            .backend(b)
            .pos_tol(pos_tol)
            .rot_tol(rot_tol)
            .solutions(solutions)
            .seed(seed)
            .prefer(prefer)
            .copies(copies)
            .max_iter(max_iter);
        if let Some(t) = tol {
            builder = builder.axis_tol(t);
        }
        if all_solutions {
            builder = builder.all_solutions();
        }
        if let Some(ms) = budget_ms {
            builder = builder.budget_ms(ms);
        }
        for (j, v) in fix {
            builder = builder.fix(j, v);
        }
        let sources = Sources {
            spheres: (&spheres, &spheres_text),
            world: (&world, &world_text),
            package_paths,
            srdf,
        };
        if !hold.is_empty()
            && spheres.is_none()
            && spheres_text.is_none()
            && world.is_none()
            && world_text.is_none()
        {
            return Err(PyValueError::new_err(
                "hold means nothing without a collision model (spheres or a world)",
            ));
        }
        let collision = load_collision(py, robot, sources, self_collision)?;
        if collision.is_none() && !self_collision {
            return Err(PyValueError::new_err(
                "self_collision=False means nothing without a collision model (spheres or a world)",
            ));
        }
        if let Some(c) = &collision {
            builder = builder.collision(c);
        }
        // The builder refuses these without a collision model.
        if let Some(m) = margin {
            builder = builder.margin(m);
        }
        if kernel_collision {
            builder = builder.kernel_collision(true);
        }
        let inner = py.detach(|| builder.build()).map_err(to_py)?;
        Ok(PySolver {
            inner,
            n: robot.dof(),
            k: solutions,
        })
    }

    /// Whether solves take the branch search (`antik::Solver::branch_search`).
    #[getter]
    fn branch_search(&self) -> bool {
        self.inner.branch_search()
    }

    #[getter]
    fn backend_info(&self) -> String {
        self.inner.backend_info().to_string()
    }

    /// Solves poses given as flat rows of the top 3×4 matrix (12 values each), pose k
    /// as row `rows[k]` of the whole set. Returns (q, converged, pos_err, rot_err,
    /// iterations, status, steps, clearance) with q flat N·K·n (NaN where absent)
    /// and clearance flat N·K (NaN where absent or without a collision model), then
    /// the branch labels and sigma_min flat N·K (empty and NaN without the branch
    /// search). With `path`
    /// the poses are one trajectory (`q0`: the n joints of its start, or none) and
    /// `steps` holds each pose's largest joint change (NaN elsewhere).
    /// A Cartesian path planned whole (`antik::Solver::plan_poses`): flat pose
    /// rows as `solve_flat` takes them; returns the chosen joints (N·n, NaN where
    /// a waypoint has none), per waypoint its segment (-1: none), step, jump flag,
    /// rung size and free-axis angle (NaN without one), and the jumps, cost,
    /// segments, state cost and smoothed waypoints. `state` holds the weights of
    /// the margin, manipulability and clearance terms.
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (poses, width, max_step, cost, weights, edge_check, free_axis, free_range, free_step, state=[0.0, 0.0, 0.0], smooth=30, resample=10, max_memory=None, start=None, jump_cost="step"))]
    fn plan_flat<'py>(
        &self,
        py: Python<'py>,
        poses: PyReadonlyArray1<'py, f64>,
        width: usize,
        max_step: f64,
        cost: &str,
        weights: Option<Vec<f64>>,
        edge_check: Option<f64>,
        free_axis: Option<&str>,
        free_range: [f64; 2],
        free_step: f64,
        state: [f64; 3],
        smooth: usize,
        resample: usize,
        max_memory: Option<u64>,
        start: Option<Vec<f64>>,
        jump_cost: &str,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<f64>>,
        (usize, f64, usize, f64, usize),
    )> {
        check_width(width, poses.len(), "poses")?;
        let flat = poses.as_slice()?.to_vec();
        let targets: Vec<Option<glam::DAffine3>> = flat
            .chunks(width)
            .map(|v| antik::io::poses::target_from_row(v).ok())
            .collect();
        let cost = antik::StepCost::named(cost, weights).map_err(|_| {
            PyValueError::new_err(format!(
                "cost `{cost}`: expected \"l2\", \"linf\" or \"weighted\" (weighted takes weights, the others none)"
            ))
        })?;
        let free_axis = match free_axis {
            None => None,
            Some(name) => Some(antik::FreeAxis::axis_named(name).ok_or_else(|| {
                PyValueError::new_err(format!("free_axis: expected 'x', 'y' or 'z', got {name:?}"))
            })?),
        };
        let opts = antik::PathOptions {
            max_step,
            cost,
            edge_check,
            free_axis: free_axis.map(|axis| antik::FreeAxis {
                axis,
                range: free_range,
                step: free_step,
            }),
            state: antik::StateCost {
                margin: state[0],
                manipulability: state[1],
                clearance: state[2],
            },
            smooth,
            resample,
            max_memory: mib_or_default(max_memory),
            start,
            jump_cost: jump_cost.parse().map_err(to_py)?,
        };
        let plan = py
            .detach(|| self.inner.plan_poses(&targets, &opts))
            .map_err(to_py)?;
        let n = self.n;
        let q: Vec<f64> = plan
            .q
            .iter()
            .flat_map(|q| q.clone().unwrap_or_else(|| vec![f64::NAN; n]))
            .collect();
        let p = &plan.plan;
        let segment: Vec<i64> = p
            .segment
            .iter()
            .map(|s| s.map_or(-1, |v| v as i64))
            .collect();
        let rungs: Vec<i64> = plan.rungs.iter().map(|&r| r as i64).collect();
        let angle: Vec<f64> = plan.angle.iter().map(|a| a.unwrap_or(f64::NAN)).collect();
        Ok((
            q.into_pyarray(py),
            segment.into_pyarray(py),
            p.step.clone().into_pyarray(py),
            p.jump.clone().into_pyarray(py),
            rungs.into_pyarray(py),
            angle.into_pyarray(py),
            (p.jumps, p.cost, p.segments, p.state, plan.smoothed),
        ))
    }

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

    /// A reachability map (`antik::reach`) as the dict of `antik.reach` (see
    /// `reach_dict`). With `part` = (k, parts) only that run of segments is solved
    /// (`antik::reach::ReachOptions::part`). A map whose estimated memory exceeds
    /// `max_memory` MiB raises MemoryError before anything is allocated.
    #[pyo3(signature = (resolution, orientations, bounds=None, keep_solutions=false, neighbours=true, block=64, part=None, max_memory=None))]
    fn reach<'py>(
        &self,
        py: Python<'py>,
        resolution: f64,
        orientations: usize,
        bounds: Option<Vec<f64>>,
        keep_solutions: bool,
        neighbours: bool,
        block: usize,
        part: Option<(usize, usize)>,
        max_memory: Option<u64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let bounds = match bounds {
            Some(b) => Some(<[f64; 6]>::try_from(b.as_slice()).map_err(|_| {
                PyValueError::new_err(format!(
                    "bounds: expected six values xmin, xmax, ymin, ymax, zmin, zmax, got {}",
                    b.len()
                ))
            })?),
            None => None,
        };
        if block == 0 {
            return Err(PyValueError::new_err("block: must be at least 1"));
        }
        let opts = antik::reach::ReachOptions {
            resolution,
            orientations,
            bounds,
            keep_solutions,
            neighbours,
            block,
            part,
            max_memory: mib_or_default(max_memory),
        };
        let map = py
            .detach(|| antik::reach::reach_map(&self.inner, &opts, &mut |_, _| true))
            .map_err(to_py)?;
        reach_dict(py, map, &antik::reach::meta_text(&self.inner))
    }
}

/// Task poses from flat rows of `width` (7, 12 or 16) values: ValueError naming the
/// first that is not a rigid pose.
fn tasks_of(flat: &[f64], width: usize) -> PyResult<Vec<glam::DAffine3>> {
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

/// A forward map and its `meta`: a path to `antik reach`'s `.npz`, or
/// `antik.reach`'s dict.
fn map_of(m: &Bound<'_, PyAny>) -> PyResult<(antik::reach::ReachMap, String)> {
    if let Ok(d) = m.cast::<PyDict>() {
        // The members of `antik reach`'s .npz, checked by the library as a file's.
        return antik::reach::ReachMap::from_arrays(arrays_of_dict(d)?, "map").map_err(to_py);
    }
    let path: PathBuf = m.extract().map_err(|_| {
        PyValueError::new_err("map: expected a path to an .npz or antik.reach's dict")
    })?;
    antik::reach::ReachMap::read_npz(&path).map_err(to_py)
}

/// `[x, y, z, qw, qx, qy, qz]` as a rigid transform (ValueError naming `what`).
fn transform_of(v: &[f64; 7], what: &str) -> PyResult<glam::DAffine3> {
    antik::io::poses::target_from_quat(v)
        .map_err(|why| PyValueError::new_err(format!("{what}: {why}")))
}

/// A placement's arrays into `d` (flat; `shape` the grid's, `k` and `t` the
/// candidates and tasks).
fn placement_dict<'py>(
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

/// Outcomes as flat arrays of N·K (K solutions a pose, every one wanted: the most
/// of one pose in the call), NaN (or empty) where a pose has fewer.
struct Flat {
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

/// A map as `antik.reach`'s dict: `centers` (V, 3), `orientations` (O, 4),
/// `reached` and `rejected` (V, O), `index` and `manipulability` (V,), `q` (V, O, n)
/// when kept, `shape` (3,), `bounds` (6,), `resolution`, `solved`, `seeded`,
/// `fingerprint` (the map's, shared by its parts) and `part` ((k, parts) or None).
fn reach_dict<'py>(
    py: Python<'py>,
    map: antik::reach::ReachMap,
    meta: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (nv, no) = (map.centers.len(), map.orientations.len());
    let g = &map.grid;
    let d = PyDict::new(py);
    let flat = |v: Vec<[f64; 3]>| v.into_iter().flatten().collect::<Vec<f64>>();
    d.set_item(
        "centers",
        flat(map.centers.clone())
            .into_pyarray(py)
            .reshape([nv, 3])?,
    )?;
    let quats: Vec<f64> = map.orientations.iter().flatten().copied().collect();
    d.set_item("orientations", quats.into_pyarray(py).reshape([no, 4])?)?;
    d.set_item("reached", map.reached.into_pyarray(py).reshape([nv, no])?)?;
    d.set_item("rejected", map.rejected.into_pyarray(py).reshape([nv, no])?)?;
    d.set_item("index", map.index.into_pyarray(py))?;
    d.set_item("manipulability", map.manipulability.into_pyarray(py))?;
    if let Some(q) = map.q {
        d.set_item("q", q.into_pyarray(py).reshape([nv, no, map.dof])?)?;
    }
    let dims: Vec<i64> = g.dims.iter().map(|&v| v as i64).collect();
    d.set_item("shape", dims.into_pyarray(py))?;
    d.set_item("bounds", g.extent().to_vec().into_pyarray(py))?;
    d.set_item("resolution", g.resolution)?;
    d.set_item("solved", map.solved)?;
    d.set_item("seeded", map.seeded)?;
    d.set_item("fingerprint", map.fingerprint)?;
    d.set_item("part", map.part)?;
    d.set_item("meta", meta)?;
    Ok(d)
}

/// The members an `.npz` of `antik reach` has, from `antik.reach`'s dict (a
/// member that is not an array of its type is named).
fn arrays_of_dict(d: &Bound<'_, PyDict>) -> PyResult<antik::io::npz::Arrays> {
    use antik::io::npz::Values;
    use numpy::PyReadonlyArrayDyn;
    let mut out = antik::io::npz::Arrays::new();
    let bad = |k: &str, what: &str| PyValueError::new_err(format!("map: `{k}` is not {what}"));
    for k in [
        "centers",
        "orientations",
        "index",
        "manipulability",
        "bounds",
        "q",
    ] {
        let Some(v) = d.get_item(k)? else { continue };
        let a: PyReadonlyArrayDyn<'_, f64> = v.extract().map_err(|_| bad(k, "a float64 array"))?;
        let a = a.as_array();
        out.insert(
            k.into(),
            (a.shape().to_vec(), Values::F64(a.iter().copied().collect())),
        );
    }
    for k in ["reached", "rejected"] {
        let Some(v) = d.get_item(k)? else { continue };
        let a: PyReadonlyArrayDyn<'_, bool> = v.extract().map_err(|_| bad(k, "a bool array"))?;
        let a = a.as_array();
        out.insert(
            k.into(),
            (
                a.shape().to_vec(),
                Values::Bool(a.iter().copied().collect()),
            ),
        );
    }
    if let Some(v) = d.get_item("shape")? {
        let a: PyReadonlyArrayDyn<'_, i64> =
            v.extract().map_err(|_| bad("shape", "an int64 array"))?;
        let a = a.as_array();
        out.insert(
            "shape".into(),
            (a.shape().to_vec(), Values::I64(a.iter().copied().collect())),
        );
    }
    if let Some(v) = d.get_item("resolution")? {
        let r: f64 = v.extract().map_err(|_| bad("resolution", "a number"))?;
        out.insert("resolution".into(), (Vec::new(), Values::F64(vec![r])));
    }
    if let Some(v) = d.get_item("meta")? {
        let t: String = v.extract().map_err(|_| bad("meta", "a text"))?;
        out.insert("meta".into(), (Vec::new(), Values::Text(t)));
    }
    Ok(out)
}

/// A map back from `antik.reach`'s dict (`which` names it in errors), its shapes
/// checked against each other.
fn reach_from_dict(d: &Bound<'_, PyDict>, which: &str) -> PyResult<antik::reach::ReachMap> {
    use numpy::PyReadonlyArrayDyn;
    let bad = |m: String| PyValueError::new_err(format!("{which}: {m}"));
    let item = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?
            .ok_or_else(|| bad(format!("no `{k}` (not a map of antik.reach)")))
    };
    fn array<'py, T: numpy::Element + Copy>(
        v: Bound<'py, PyAny>,
        k: &str,
        bad: &dyn Fn(String) -> PyErr,
    ) -> PyResult<(Vec<usize>, Vec<T>)> {
        let a: PyReadonlyArrayDyn<'py, T> = v
            .extract()
            .map_err(|_| bad(format!("`{k}` is not an array of the map's type")))?;
        let view = a.as_array();
        Ok((view.shape().to_vec(), view.iter().copied().collect()))
    }
    let (cs, centers) = array::<f64>(item("centers")?, "centers", &bad)?;
    let (os, quats) = array::<f64>(item("orientations")?, "orientations", &bad)?;
    let (rs, reached) = array::<bool>(item("reached")?, "reached", &bad)?;
    let (js, rejected) = array::<bool>(item("rejected")?, "rejected", &bad)?;
    let (is, index) = array::<f64>(item("index")?, "index", &bad)?;
    let (ms, manipulability) = array::<f64>(item("manipulability")?, "manipulability", &bad)?;
    let (_, dims) = array::<i64>(item("shape")?, "shape", &bad)?;
    let (_, extent) = array::<f64>(item("bounds")?, "bounds", &bad)?;
    let resolution: f64 = item("resolution")?.extract()?;
    let (nv, no) = (
        cs.first().copied().unwrap_or(0),
        os.first().copied().unwrap_or(0),
    );
    let dims: Vec<usize> = dims.iter().map(|&v| v.max(0) as usize).collect();
    let fits = cs == [nv, 3]
        && os == [no, 4]
        && rs == [nv, no]
        && js == [nv, no]
        && is == [nv]
        && ms == [nv]
        && dims.len() == 3
        && dims.iter().product::<usize>() == nv
        && extent.len() == 6;
    if !fits {
        return Err(bad("its arrays' shapes do not fit one another".into()));
    }
    let (q, dof) = match d.get_item("q")? {
        Some(v) => {
            let (qs, q) = array::<f64>(v, "q", &bad)?;
            if qs.len() != 3 || qs[0] != nv || qs[1] != no {
                return Err(bad("`q` is not (V, O, n)".into()));
            }
            (Some(q), qs[2])
        }
        None => (None, 0),
    };
    Ok(antik::reach::ReachMap {
        grid: antik::reach::Grid {
            min: [extent[0], extent[2], extent[4]],
            resolution,
            dims: [dims[0], dims[1], dims[2]],
        },
        centers: centers.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        orientations: quats.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect(),
        reached,
        rejected,
        index,
        manipulability,
        q,
        dof,
        solved: item("solved")?.extract()?,
        seeded: item("seeded")?.extract()?,
        fingerprint: item("fingerprint")?.extract()?,
        part: item("part")?.extract()?,
    })
}

/// The map of the parts of one map (`antik::reach::ReachMap::merge`, with its
/// checks): ValueError naming what does not fit.
#[pyfunction]
fn merge_reach<'py>(
    py: Python<'py>,
    parts: Vec<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let maps = parts
        .iter()
        .enumerate()
        .map(|(k, d)| reach_from_dict(d, &format!("merge_reach: part {} of the list", k + 1)))
        .collect::<PyResult<Vec<_>>>()?;
    let meta: String = match parts.first() {
        Some(d) => d
            .get_item("meta")?
            .map(|m| m.extract())
            .transpose()?
            .unwrap_or_default(),
        None => String::new(),
    };
    let merged = antik::reach::ReachMap::merge(maps)
        .map_err(|e| PyValueError::new_err(format!("merge_reach: {e}")))?;
    reach_dict(py, merged, &meta)
}

/// A placement's arrays as the binding takes them: `(name, shape, values)`.
type FlatArrays = Vec<(String, Vec<usize>, Vec<f64>)>;

/// Two float64 arrays back to Python.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A placement from its arrays as flat float64 (`antik.place`'s dict, or read
/// from `antik place`'s `.npz`): `(name, shape, values)`, `blocked` as 0/1, and
/// the meta text.
fn place_of(arrays: FlatArrays, meta: Option<String>) -> PyResult<antik::view::PlaceLayer> {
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

/// The page of `antik.view`: its HTML and its warnings.
#[pyfunction]
#[pyo3(signature = (robot, q, labels, kind, targets, target_width, frame_targets, reach=None,
    place_path=None, place_arrays=None, place_meta=None, spheres=None, world=None,
    spheres_text=None, world_text=None, package_paths=Vec::new(), title=None,
    triangles=antik::view::TRIANGLE_BUDGET))]
fn view_html(
    py: Python<'_>,
    robot: &PyRobot,
    q: Vec<f64>,
    labels: Vec<String>,
    kind: &str,
    targets: Vec<f64>,
    target_width: usize,
    frame_targets: Vec<i64>,
    reach: Option<Bound<'_, PyAny>>,
    place_path: Option<PathBuf>,
    place_arrays: Option<FlatArrays>,
    place_meta: Option<String>,
    spheres: Option<PathBuf>,
    world: Option<PathBuf>,
    spheres_text: Option<String>,
    world_text: Option<String>,
    package_paths: Vec<(String, PathBuf)>,
    title: Option<String>,
    triangles: usize,
) -> PyResult<(String, Vec<String>, Vec<PathBuf>)> {
    use antik::view::{Frame, View};
    // The files given, which the page's save may not replace (with the robot's
    // own file and meshes, which the page records).
    let given: Vec<PathBuf> = [&spheres, &world, &place_path]
        .into_iter()
        .flatten()
        .cloned()
        .chain(reach.as_ref().and_then(|m| m.extract::<PathBuf>().ok()))
        .collect();
    let r = &robot.inner;
    let n = r.dof();
    let collision = load_collision(
        py,
        r,
        Sources {
            spheres: (&spheres, &spheres_text),
            world: (&world, &world_text),
            package_paths: package_paths.clone(),
            srdf: None,
        },
        true,
    )?;
    let mut paths = antik::Collision::geometry_options(r).paths;
    paths.packages = package_paths;
    let mut v = View::new(r).mesh_paths(paths).triangle_budget(triangles);
    if !q.is_empty() {
        let frames = q
            .chunks(n)
            .zip(labels)
            .map(|(q, label)| Frame {
                q: q.to_vec(),
                label,
            })
            .collect();
        v = v.frames(frames).map_err(to_py)?;
        if kind == "path" {
            v = v.as_path();
        }
    }
    if let Some(m) = reach {
        let (map, meta) = map_of(&m)?;
        let layer = antik::view::ReachLayer::of_map(&map, &meta, r, "reach").map_err(to_py)?;
        v = v.reach(layer);
    }
    let layer = match (place_path, place_arrays) {
        (Some(p), _) => Some(antik::view::PlaceLayer::read_npz(&p).map_err(to_py)?),
        (None, Some(a)) => Some(place_of(a, place_meta)?),
        (None, None) => None,
    };
    if let Some(l) = layer {
        v = v.place(l).map_err(to_py)?;
    }
    if target_width > 0 {
        let poses = targets
            .chunks(target_width)
            .enumerate()
            .map(|(k, row)| {
                antik::io::poses::target_from_row(row)
                    .map_err(|why| PyValueError::new_err(format!("targets: row {k}: {why}")))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let of = frame_targets
            .iter()
            .map(|&t| usize::try_from(t).ok().filter(|&t| t < poses.len()))
            .collect();
        v = v.targets(poses, of);
    }
    if let Some(c) = &collision {
        v = v.collision(c);
    }
    if let Some(t) = &title {
        v = v.title(t);
    }
    let page = v.build().map_err(to_py)?;
    let mut inputs = page.inputs;
    inputs.extend(given);
    Ok((page.html, page.warnings, inputs))
}

/// Writes a page of `antik.view` to `out` (`antik::view::Page::save`): whole,
/// through `OUT.partial`; never over one of `inputs` (the robot's file and meshes,
/// the files the page was made from), a folder, or a path without a file name.
/// The heights of a z range `(a, b, step)`, by the library's rule
/// (`antik::place::heights`).
#[pyfunction]
fn heights(lo: f64, hi: f64, step: f64) -> PyResult<Vec<f64>> {
    antik::place::heights(lo, hi, step)
        .map_err(|why| PyValueError::new_err(format!("z_range ({lo}, {hi}, {step}): {why}")))
}

#[pyfunction]
fn save_page(py: Python<'_>, html: String, out: PathBuf, inputs: Vec<PathBuf>) -> PyResult<()> {
    let page = antik::view::Page {
        html,
        warnings: Vec::new(),
        inputs,
    };
    py.detach(|| page.save(&out, &[])).map_err(to_py)
}

#[pymodule]
fn _antik(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PySolver>()?;
    m.add("BUILTINS", Robot::builtin_names())?;
    m.add("MAX_SOLUTIONS", antik::MAX_SOLUTIONS)?;
    m.add_function(wrap_pyfunction!(merge_reach, m)?)?;
    m.add_function(wrap_pyfunction!(view_html, m)?)?;
    m.add_function(wrap_pyfunction!(save_page, m)?)?;
    m.add_function(wrap_pyfunction!(heights, m)?)?;
    Ok(())
}

/// A solver's collision inputs: each a path or YAML text, and `package://` folders.
struct Sources<'a> {
    spheres: (&'a Option<PathBuf>, &'a Option<String>),
    world: (&'a Option<PathBuf>, &'a Option<String>),
    package_paths: Vec<(String, PathBuf)>,
    srdf: Option<PathBuf>,
}

/// The collision model of `robot` from `s` (notes as Python warnings), without
/// its self pairs unless `self_collision`.
fn load_collision(
    py: Python<'_>,
    robot: &antik::Robot,
    s: Sources<'_>,
    self_collision: bool,
) -> PyResult<Option<antik::Collision>> {
    use antik::CollisionSource as Src;
    fn source<'a>(
        (path, text): (&'a Option<PathBuf>, &'a Option<String>),
        name: &'static str,
    ) -> Option<Src<'a>> {
        match (path, text) {
            (Some(p), _) => Some(Src::File(p.as_path())),
            (None, Some(t)) => Some(Src::Text(t.as_str(), name)),
            (None, None) => None,
        }
    }
    let mut opts = antik::Collision::geometry_options(robot);
    opts.paths.packages = s.package_paths;
    let given = s.spheres.0.is_some() || s.spheres.1.is_some();
    if s.srdf.is_some() && !given && s.world.0.is_none() && s.world.1.is_none() {
        return Err(PyValueError::new_err(
            "srdf means nothing without a collision model (spheres or a world)",
        ));
    }
    let srdf = s.srdf.as_deref();
    let srdf = srdf
        .map(|p| antik::Collision::srdf_pairs(robot, p))
        .transpose()
        .map_err(to_py)?;
    opts.ignore = srdf.clone();
    let loaded = antik::Collision::from_sources_with(
        robot,
        source(s.spheres, "spheres (a dict)"),
        source(s.world, "world (a dict)"),
        &opts,
    )
    .map_err(to_py)?;
    Ok(loaded.map(|(c, notes)| {
        for n in notes {
            let message = std::ffi::CString::new(n).unwrap_or_default();
            let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
            let _ = PyErr::warn(py, &category, &message, 1);
        }
        let c = match (&srdf, given) {
            (Some(pairs), true) => c.ignoring(pairs),
            _ => c,
        };
        if self_collision {
            c
        } else {
            c.without_self_collision()
        }
    }))
}
