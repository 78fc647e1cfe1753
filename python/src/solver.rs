//! `Solver`: the builder's options and the collision model it loads.

use crate::args::*;
use crate::robot::PyRobot;
use antik::{Backend, Solver};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A solver over one robot.
#[pyclass(name = "Solver", module = "antik._antik", frozen)]
pub(crate) struct PySolver {
    pub(crate) inner: Solver,
    pub(crate) n: usize,
    pub(crate) k: usize,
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
}

/// A solver's collision inputs: each a path or YAML text, and `package://` folders.
pub(crate) struct Sources<'a> {
    pub(crate) spheres: (&'a Option<PathBuf>, &'a Option<String>),
    pub(crate) world: (&'a Option<PathBuf>, &'a Option<String>),
    pub(crate) package_paths: Vec<(String, PathBuf)>,
    pub(crate) srdf: Option<PathBuf>,
}

/// The collision model of `robot` from `s` (notes as Python warnings), without
/// its self pairs unless `self_collision`.
pub(crate) fn load_collision(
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
