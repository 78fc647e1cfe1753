//! The library's front door: a [`Robot`], a [`Solver`] built over it, typed
//! outcomes, glam's `DAffine3` at the boundary.
//!
//! ```
//! use antik::{Backend, Robot, Solver, Status};
//! use glam::DAffine3;
//!
//! let robot = Robot::builtin("puma560")?;
//! // A reachable target: the pose of a known joint vector.
//! let target: DAffine3 = robot.fk(&[0.3, -0.5, 0.2, 0.1, 0.4, -0.2])?;
//! let solver = Solver::builder(&robot).backend(Backend::Cpu).solutions(2).build()?;
//! let out = solver.solve(&[target])?;
//! assert_eq!(out[0].status, Status::Converged);
//! let q = &out[0].solutions[0].q;
//! let reached = robot.fk(q)?;
//! assert!((reached.translation - target.translation).length() < 1e-5);
//! # Ok::<(), antik::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::kernel::{self, BackendChoice, BackendInfo};
use crate::math::Iso;
use crate::robot::{Chain, FreeChain, JointKind};
use crate::solve::{Prefer, SolveOptions, Starts};
use glam::{DAffine3, DMat3, DVec3};
use std::path::Path;
use std::sync::Mutex;

impl From<Iso> for DAffine3 {
    fn from(t: Iso) -> Self {
        let r = &t.r;
        DAffine3 {
            matrix3: DMat3::from_cols(
                DVec3::new(r[0][0], r[1][0], r[2][0]),
                DVec3::new(r[0][1], r[1][1], r[2][1]),
                DVec3::new(r[0][2], r[1][2], r[2][2]),
            ),
            translation: DVec3::from_array(t.t),
        }
    }
}

impl From<DAffine3> for Iso {
    fn from(a: DAffine3) -> Self {
        let (c0, c1, c2) = (a.matrix3.x_axis, a.matrix3.y_axis, a.matrix3.z_axis);
        Iso {
            r: [[c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z]],
            t: a.translation.to_array(),
        }
    }
}

/// A serial arm: a built-in, a TOML DH file or a URDF chain.
#[derive(Clone, Debug)]
pub struct Robot {
    chain: Chain,
}

impl Robot {
    /// A built-in arm by name (any case): `paper`, `puma560`, `stanford`, `kr5`,
    /// `irb140`, `ur5`, `panda`, `lwr4`.
    pub fn builtin(name: &str) -> Result<Robot> {
        crate::io::builtin_robot(name).map(|chain| Robot { chain })
    }

    /// The chain of a URDF file between the links `base` and `tip`.
    pub fn from_urdf(path: impl AsRef<Path>, base: &str, tip: &str) -> Result<Robot> {
        Self::from_urdf_with(path, Some(base), Some(tip))
    }

    /// As [`Robot::from_urdf`]; `None` takes the root link, or the single leaf.
    pub fn from_urdf_with(
        path: impl AsRef<Path>,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Robot> {
        let path = path.as_ref();
        let text = crate::io::read_robot_text(path)?;
        let chain = crate::robot::parse_urdf(&text, base, tip, &path.display().to_string())?;
        Ok(Robot { chain })
    }

    /// A TOML DH robot file (the format in the README).
    pub fn from_toml(path: impl AsRef<Path>) -> Result<Robot> {
        let path = path.as_ref();
        let text = crate::io::read_robot_text(path)?;
        let chain = crate::io::parse_robot_toml(&text, &path.display().to_string())?;
        Ok(Robot { chain })
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.chain.name
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// `[lower, upper]` of every joint (rad, or robot units for a prismatic joint).
    pub fn limits(&self) -> Vec<[f64; 2]> {
        self.chain.joints.iter().map(|j| j.limits).collect()
    }

    /// Whether each joint is prismatic (else revolute).
    pub fn prismatic(&self) -> Vec<bool> {
        self.chain
            .joints
            .iter()
            .map(|j| j.kind == JointKind::Prismatic)
            .collect()
    }

    /// The tool pose at joint values `q` (one per joint, finite).
    pub fn fk(&self, q: &[f64]) -> Result<DAffine3> {
        self.check_q(q, 0)?;
        Ok(self.chain.fk(q).into())
    }

    /// The tool poses of joint vectors stored one after another (`dof` values each).
    pub fn fk_batch(&self, qs: &[f64]) -> Result<Vec<DAffine3>> {
        let n = self.dof();
        if !qs.len().is_multiple_of(n) {
            return Err(Error::param(
                "q",
                qs.len(),
                format!("need a multiple of {n} values (one vector of {n} a pose)"),
            ));
        }
        qs.chunks(n)
            .enumerate()
            .map(|(i, q)| {
                self.check_q(q, i)?;
                Ok(self.chain.fk(q).into())
            })
            .collect()
    }

    fn check_q(&self, q: &[f64], row: usize) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::param(
                "q",
                q.len(),
                format!("{} has {} joints", self.chain.name, self.dof()),
            ));
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::param(
                "q",
                q[k],
                format!("row {row}, joint {}: not finite", k + 1),
            ));
        }
        Ok(())
    }

    /// The underlying chain model.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
}

/// Which backend a [`Solver`] runs the colony on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// The rayon CPU backend.
    Cpu,
    /// The wgpu/WGSL backend; an error when no adapter exists.
    Gpu,
    /// A hardware GPU when one exists, else the CPU.
    #[default]
    Auto,
}

impl From<Backend> for BackendChoice {
    fn from(b: Backend) -> Self {
        match b {
            Backend::Cpu => BackendChoice::Cpu,
            Backend::Gpu => BackendChoice::Gpu,
            Backend::Auto => BackendChoice::Auto,
        }
    }
}

pub use crate::solve::{Outcome, Solution, Status};

/// Builds a [`Solver`]; every setter's range is checked by [`SolverBuilder::build`].
#[derive(Clone, Debug)]
pub struct SolverBuilder<'a> {
    robot: &'a Robot,
    opts: SolveOptions,
    backend: Backend,
    fixed: Vec<(usize, f64)>,
}

impl SolverBuilder<'_> {
    /// The backend (default [`Backend::Auto`]).
    pub fn backend(mut self, b: Backend) -> Self {
        self.backend = b;
        self
    }
    /// Distinct solutions wanted per pose (1..=64, default 1).
    pub fn solutions(mut self, k: usize) -> Self {
        self.opts.solutions = k;
        self
    }
    /// Every distinct solution found within the budget (up to
    /// [`crate::solve::ALL`] a pose; see [`SolveOptions::all_solutions`]).
    pub fn all_solutions(mut self) -> Self {
        self.opts = self.opts.all_solutions();
        self
    }
    /// Position tolerance, robot units (default 1e-5).
    pub fn pos_tol(mut self, v: f64) -> Self {
        self.opts.pos_tol = v;
        self
    }
    /// Rotation tolerance, rad (default 1e-4).
    pub fn rot_tol(mut self, v: f64) -> Self {
        self.opts.rot_tol = v;
        self
    }
    /// Per-axis tolerances in the target's frame (x, y, z in robot units, rx, ry,
    /// rz in rad), replacing the position and rotation tolerances; an infinite one
    /// leaves its axis free: a partial pose (see [`crate::problem::Tolerance::Axes`]).
    pub fn axis_tol(mut self, tol: [f64; 6]) -> Self {
        self.opts.axes = Some(tol);
        self
    }
    /// Position only: every position axis within the position tolerance set so far,
    /// the orientation free.
    pub fn position_only(mut self) -> Self {
        let (p, f) = (self.opts.pos_tol, f64::INFINITY);
        self.opts.axes = Some([p, p, p, f, f, f]);
        self
    }
    /// Most colony iterations per pose (default 64).
    pub fn max_iter(mut self, n: usize) -> Self {
        self.opts.colony.max_iter = n;
        self
    }
    /// Seed of the random streams (default 1).
    pub fn seed(mut self, s: u64) -> Self {
        self.opts.seed = s;
        self
    }
    /// Where the ants start: the colony (default) or random multistart.
    pub fn starts(mut self, s: Starts) -> Self {
        self.opts = self.opts.with_starts(s);
        self
    }
    /// Which solution comes first (default [`Prefer::First`]); [`Prefer::Closest`]
    /// needs seeds ([`Solver::solve_seeded_at`]).
    pub fn prefer(mut self, p: Prefer) -> Self {
        self.opts.prefer = p;
        self
    }
    /// A time budget per pose (see [`SolveOptions::budget`]).
    pub fn budget(mut self, b: std::time::Duration) -> Self {
        self.opts.budget = Some(b);
        self
    }
    /// With a preference: whether the colony ranks its converged ants by it
    /// (default false; see [`SolveOptions::prefer_in_f`]).
    pub fn prefer_in_f(mut self, on: bool) -> Self {
        self.opts.prefer_in_f = on;
        self
    }
    /// Holds joint `joint` (1-based) at `value`, which must lie inside its limits.
    pub fn fix(mut self, joint: usize, value: f64) -> Self {
        self.fixed.push((joint, value));
        self
    }
    /// Every option at once (advanced: colony parameters, polish, patience).
    pub fn options(mut self, opts: SolveOptions) -> Self {
        self.opts = opts;
        self
    }

    /// Checks the options, reduces the chain and creates the backend.
    pub fn build(self) -> Result<Solver> {
        self.opts.validate()?;
        let free = self.robot.chain.reduce(&self.fixed)?;
        let backend = kernel::create(self.backend.into())?;
        let info = backend.info();
        Ok(Solver {
            free,
            opts: self.opts,
            backend: Mutex::new(backend),
            info,
        })
    }
}

/// Solves batches of target poses for one robot. `Send + Sync`: several threads may
/// share one (their solves take turns on its backend).
pub struct Solver {
    free: FreeChain,
    opts: SolveOptions,
    backend: Mutex<Box<dyn kernel::Backend + Send>>,
    info: BackendInfo,
}

impl std::fmt::Debug for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solver")
            .field("robot", &self.free.chain.name)
            .field("backend", &self.info)
            .finish()
    }
}

impl Solver {
    /// A builder over `robot` with the defaults of `antik solve`.
    pub fn builder(robot: &Robot) -> SolverBuilder<'_> {
        SolverBuilder {
            robot,
            opts: SolveOptions::new(),
            backend: Backend::Auto,
            fixed: Vec::new(),
        }
    }

    /// Which backend and device it runs on.
    pub fn backend_info(&self) -> &BackendInfo {
        &self.info
    }

    /// The options it solves with.
    pub fn options(&self) -> &SolveOptions {
        &self.opts
    }

    /// Solves every target (target k is row k: see [`Solver::solve_rows`]).
    pub fn solve(&self, targets: &[DAffine3]) -> Result<Vec<Outcome>> {
        self.solve_rows(0, targets)
    }

    /// Solves `targets` as rows `first_row, first_row + 1, …` of a larger set: a
    /// pose's answer depends on the seed and its row only, so splitting a set into
    /// chunks (threads, processes, machines) gives the same answers.
    pub fn solve_rows(&self, first_row: u64, targets: &[DAffine3]) -> Result<Vec<Outcome>> {
        let rows: Vec<u64> = (0..targets.len() as u64).map(|k| first_row + k).collect();
        self.solve_at(&rows, targets)
    }

    /// Solves `targets[k]` as row `rows[k]` of a larger set (rows in any order).
    pub fn solve_at(&self, rows_in: &[u64], targets: &[DAffine3]) -> Result<Vec<Outcome>> {
        self.solve_seeded_at(rows_in, targets, None)
    }

    /// [`Solver::solve_at`] with a seed per target: `q0` holds all joints of the
    /// robot per target (`targets.len() · n`, fixed joints included and ignored), a
    /// target whose seed starts with NaN having none. A seed is its pose's first
    /// start and the reference of [`Prefer::Closest`]; one outside the limits is an
    /// error.
    pub fn solve_seeded_at(
        &self,
        rows_in: &[u64],
        targets: &[DAffine3],
        q0: Option<&[f64]>,
    ) -> Result<Vec<Outcome>> {
        self.solve_with(rows_in, targets, q0, &self.opts)
    }

    /// Solves `targets` as one ordered path (a trajectory): every pose is seeded by
    /// the previous pose's solution and solved with [`Prefer::Closest`]; the first by
    /// `q0` (all joints) when given, else with the solver's own preference (`first`
    /// for `closest`). Returns the outcomes and each pose's largest joint change from
    /// the previous pose's solution (NaN for the first, and after a pose without a
    /// solution, which seeds nothing). The poses are solved one after another.
    pub fn solve_path(
        &self,
        targets: &[DAffine3],
        q0: Option<&[f64]>,
    ) -> Result<(Vec<Outcome>, Vec<f64>)> {
        let dof = self.free.chain.dof();
        if let Some(q) = q0
            && q.len() != dof
        {
            return Err(Error::param(
                "q0",
                q.len(),
                format!("need the {dof} joint values of the path's start"),
            ));
        }
        let closest = SolveOptions {
            prefer: Prefer::Closest,
            ..self.opts.clone()
        };
        let first = SolveOptions {
            prefer: self.opts.prefer.unseeded(),
            ..self.opts.clone()
        };
        let mut prev: Option<Vec<f64>> = q0.map(<[f64]>::to_vec);
        let mut last: Option<Vec<f64>> = None;
        let (mut out, mut steps) = (Vec::with_capacity(targets.len()), Vec::new());
        for (k, t) in targets.iter().enumerate() {
            let opts = if prev.is_some() { &closest } else { &first };
            let o = self
                .solve_with(&[k as u64], std::slice::from_ref(t), prev.as_deref(), opts)?
                .pop()
                .expect("one outcome");
            let q = (o.status == Status::Converged).then(|| o.solutions[0].q.clone());
            steps.push(match (&last, &q) {
                (Some(a), Some(b)) => crate::solve::largest_step(a, b),
                _ => f64::NAN,
            });
            if q.is_some() {
                prev.clone_from(&q);
            }
            last = q;
            out.push(o);
        }
        Ok((out, steps))
    }

    fn solve_with(
        &self,
        rows_in: &[u64],
        targets: &[DAffine3],
        q0: Option<&[f64]>,
        opts: &SolveOptions,
    ) -> Result<Vec<Outcome>> {
        let dof = self.free.chain.dof();
        if let Some(q) = q0
            && q.len() != targets.len() * dof
        {
            return Err(Error::param(
                "q0",
                q.len(),
                format!(
                    "need {dof} joint values for each of the {} targets",
                    targets.len()
                ),
            ));
        }
        let mut seeds: Vec<f64> = Vec::new();
        if rows_in.len() != targets.len() {
            return Err(Error::param(
                "rows",
                rows_in.len(),
                format!("need one row index per target ({})", targets.len()),
            ));
        }
        let mut isos = Vec::with_capacity(targets.len());
        let mut rows = Vec::with_capacity(targets.len());
        let mut invalid: Vec<Option<String>> = Vec::with_capacity(targets.len());
        for (k, t) in targets.iter().enumerate() {
            let iso: Iso = (*t).into();
            if let Some(why) = iso.not_rigid(crate::math::POSE_RIGID_TOL) {
                invalid.push(Some(format!("target {k}: not a rigid transform: {why}")));
                continue;
            }
            invalid.push(None);
            isos.push(iso.orthonormalized());
            rows.push(rows_in[k]);
            if let Some(q) = q0 {
                let q = &q[k * dof..(k + 1) * dof];
                if q[0].is_nan() {
                    seeds.extend(std::iter::repeat_n(f64::NAN, self.free.n()));
                } else {
                    seeds.extend(self.free.free_of(q));
                }
            }
        }
        let solved = {
            let mut b = self
                .backend
                .lock()
                .map_err(|_| Error::Gpu("the backend was poisoned by a panic".into()))?;
            let b: &mut dyn kernel::Backend = b.as_mut();
            let seeds = q0.map(|_| seeds.as_slice());
            crate::solve::solve_seeded(&self.free, &isos, &rows, seeds, opts, b)?.0
        };
        let mut it = solved.into_iter();
        Ok(invalid
            .into_iter()
            .map(|bad| match bad {
                Some(why) => Outcome::invalid(why),
                None => {
                    let o = it.next().expect("one outcome per valid target");
                    Outcome {
                        status: if o.converged() {
                            Status::Converged
                        } else {
                            Status::NoSolution
                        },
                        iterations: o.iterations,
                        solutions: o.solutions,
                        step: None,
                    }
                }
            })
            .collect())
    }
}
