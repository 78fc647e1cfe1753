//! [`Solver`]: solves batches of poses, and trajectories, for one robot.

use super::{Outcome, Paths, Pose, Prefer, Robot, SolverBuilder};
use crate::error::{Error, Result};
use crate::kernel::{BackendInfo, Kernel};
use crate::math::Iso;
use crate::robot::FreeChain;
use crate::solve::{PoseOutcome, Problem, SolveOptions, SolveTime};
use glam::DAffine3;
use std::sync::Mutex;

/// Solves batches of target poses for one robot. `Send + Sync`: several threads may
/// share one (their solves take turns on its backend).
pub struct Solver {
    free: FreeChain,
    opts: SolveOptions,
    backend: Mutex<Box<dyn Kernel + Send>>,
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
        SolverBuilder::new(robot)
    }

    pub(crate) fn new(
        free: FreeChain,
        opts: SolveOptions,
        backend: Box<dyn Kernel + Send>,
    ) -> Solver {
        let info = backend.info();
        Solver {
            free,
            opts,
            backend: Mutex::new(backend),
            info,
        }
    }

    /// Which backend and device it runs on.
    pub fn backend_info(&self) -> &BackendInfo {
        &self.info
    }

    /// Joints of the robot (the length of every `q`).
    pub fn dof(&self) -> usize {
        self.free.chain.dof()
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
    pub fn solve_at(&self, rows: &[u64], targets: &[DAffine3]) -> Result<Vec<Outcome>> {
        self.solve_seeded_at(rows, targets, None)
    }

    /// [`Solver::solve_at`] with a seed per target: `q0` holds all joints of the
    /// robot per target (`targets.len() · n`, fixed joints included and ignored), a
    /// target whose seed starts with NaN having none (see [`Pose::seed`]).
    pub fn solve_seeded_at(
        &self,
        rows: &[u64],
        targets: &[DAffine3],
        q0: Option<&[f64]>,
    ) -> Result<Vec<Outcome>> {
        self.solve_poses(&self.poses(rows, targets, q0)?)
    }

    /// The poses of parallel rows, targets and flat seeds, checked for length.
    fn poses(&self, rows: &[u64], targets: &[DAffine3], q0: Option<&[f64]>) -> Result<Vec<Pose>> {
        let dof = self.dof();
        crate::solve::check_parallel(targets.len(), rows.len(), q0.map(|q| (q.len(), dof, "q0")))?;
        Ok(targets
            .iter()
            .zip(rows)
            .enumerate()
            .map(|(k, (t, &row))| {
                let pose = Pose::new(*t, row);
                match q0.map(|q| &q[k * dof..(k + 1) * dof]) {
                    Some(q) if !q[0].is_nan() => pose.seeded(q.to_vec()),
                    _ => pose,
                }
            })
            .collect())
    }

    /// Solves every pose; an unusable one (a target that is not a rigid transform, a
    /// seed of the wrong length, not finite or outside a limit) comes back
    /// [`Status::Invalid`](crate::Status::Invalid) saying why, and the others are solved.
    pub fn solve_poses(&self, poses: &[Pose]) -> Result<Vec<Outcome>> {
        let (problems, invalid) = self.problems(poses);
        let solved = self.run(&problems, &self.opts)?.0;
        Ok(merge(
            invalid,
            solved.into_iter().map(PoseOutcome::into_outcome),
        ))
    }

    /// [`Solver::solve_poses`], also saying where the time went (benchmarks).
    pub fn solve_poses_timed(&self, poses: &[Pose]) -> Result<(Vec<Outcome>, SolveTime)> {
        let (problems, invalid) = self.problems(poses);
        let mut b = self
            .backend
            .lock()
            .map_err(|_| Error::Gpu("the backend was poisoned by a panic".into()))?;
        let (solved, time) =
            crate::solve::solve_profiled(&self.free, &problems, &self.opts, b.as_mut())?;
        Ok((
            merge(invalid, solved.into_iter().map(PoseOutcome::into_outcome)),
            time,
        ))
    }

    /// Solves the next poses of a stream of trajectories (see [`Paths`]): `keys[k]`
    /// names pose k's path (`None`: the one unnamed path), the rows of a path
    /// together and in order. Each pose is seeded by its path's last converged
    /// solution and solved with `closest`; an invalid pose comes back invalid and
    /// does not touch its path.
    pub fn solve_trajectories(
        &self,
        paths: &mut Paths,
        poses: &[Pose],
        keys: &[Option<&str>],
    ) -> Result<Vec<Outcome>> {
        if keys.len() != poses.len() {
            return Err(Error::param(
                "keys",
                keys.len(),
                format!("need one path key per pose ({})", poses.len()),
            ));
        }
        let (problems, invalid) = self.problems(poses);
        let valid_keys: Vec<Option<&str>> = keys
            .iter()
            .zip(&invalid)
            .filter(|(_, bad)| bad.is_none())
            .map(|(k, _)| *k)
            .collect();
        let mut solve = |ps: &[Problem], prefer: Prefer| {
            let opts = SolveOptions {
                prefer,
                ..self.opts.clone()
            };
            self.run(ps, &opts).map(|(o, _)| o)
        };
        let solved = paths.solve(
            &self.free,
            &problems,
            &valid_keys,
            self.opts.prefer,
            &mut solve,
        )?;
        Ok(merge(invalid, solved.into_iter()))
    }

    /// Solves `targets` as one ordered path (a trajectory, see [`Paths`]): the first
    /// pose seeded by `q0` (all joints) when given, every pose after by the last
    /// converged solution; a converged pose whose largest joint step from it exceeds
    /// `max_step` gets [`Status::BranchChange`](crate::Status::BranchChange).
    pub fn solve_trajectory(
        &self,
        targets: &[DAffine3],
        q0: Option<&[f64]>,
        max_step: f64,
    ) -> Result<Vec<Outcome>> {
        let mut paths = Paths::new(max_step)?;
        let rows: Vec<u64> = (0..targets.len() as u64).collect();
        let mut poses = self.poses(&rows, targets, None)?;
        if let (Some(q), Some(first)) = (q0, poses.first_mut()) {
            first.seed = Some(q.to_vec());
        }
        self.solve_trajectories(&mut paths, &poses, &vec![None; poses.len()])
    }

    /// The former name of [`Solver::solve_trajectory`] ("path" now names the
    /// planner, [`Solver::plan_path`]).
    #[deprecated(since = "0.1.0", note = "renamed `solve_trajectory`")]
    pub fn solve_path(
        &self,
        targets: &[DAffine3],
        q0: Option<&[f64]>,
        max_step: f64,
    ) -> Result<Vec<Outcome>> {
        self.solve_trajectory(targets, q0, max_step)
    }

    /// The former name of [`Solver::solve_trajectories`].
    #[deprecated(since = "0.1.0", note = "renamed `solve_trajectories`")]
    pub fn solve_paths(
        &self,
        paths: &mut Paths,
        poses: &[Pose],
        keys: &[Option<&str>],
    ) -> Result<Vec<Outcome>> {
        self.solve_trajectories(paths, poses, keys)
    }

    /// Why `q` is not a usable seed (all joints: the length, a value that is not
    /// finite); `None` when it is one. A value outside its joint's limits is
    /// usable: the solve starts from it clamped ([`Solver::clamped_seed`]).
    pub fn seed_error(&self, q: &[f64]) -> Option<String> {
        let free = &mut self.free.free.iter().copied();
        crate::robot::chain::joints_error_of(&self.free.chain, q, false, free)
            .map(|why| format!("seed {why}"))
    }

    /// A seed as the solve starts from it: each free joint clamped into its
    /// limits. A seed is a start, not an answer: a robot's current state (what
    /// MoveIt sends) sits a hair outside a limit as often as not.
    pub fn clamped_seed(&self, q: &[f64]) -> Vec<f64> {
        let mut q = q.to_vec();
        for &k in &self.free.free {
            let [lo, hi] = self.free.chain.joints[k].limits;
            if let Some(v) = q.get_mut(k) {
                *v = v.clamp(lo, hi);
            }
        }
        q
    }

    /// Bytes of memory a batch of `batch` poses needs, roughly (the colony's tables
    /// and buffers, and the solutions), checked for overflow.
    pub fn batch_bytes(&self, batch: usize) -> u64 {
        let gpu = self.info.kind != "cpu";
        crate::solve::estimate_batch_bytes(&self.free, &self.opts, batch, gpu)
    }

    /// Everything that changes a pose's answer besides its target, row and seed (the
    /// reduced chain, the options, the backend's device), as text: the fingerprint
    /// of a partial output file.
    pub fn answers_key(&self) -> String {
        let opts = SolveOptions {
            cancel: None,
            ..self.opts.clone()
        };
        // The CPU's answers do not depend on its threads; a GPU's may on the device.
        let device = if self.info.kind == "cpu" {
            self.info.kind.clone()
        } else {
            format!("{} {}", self.info.kind, self.info.name)
        };
        format!(
            "{:?} {:?} {opts:?} backend={device}",
            self.free.chain, self.free.fixed_values
        )
    }

    /// The robot's model as the map and placement files record it: 16 hex digits
    /// of a hash of the reduced chain (links, joints, limits, the values of the
    /// fixed joints). Two solvers of one robot with the same joints held share it.
    pub fn model_key(&self) -> String {
        let key = format!("{:?} {:?}", self.free.chain, self.free.fixed_values);
        format!("{:016x}", crate::text::fnv1a(key.as_bytes()))
    }

    /// The same solver for the robot standing at `base` (a rigid pose in the frame
    /// of its world): the world's obstacles expressed in the robot's base frame,
    /// on a fresh backend of the same kind. Without a world, the same solver again.
    pub fn placed_at(&self, base: &DAffine3) -> Result<Solver> {
        let mut opts = self.opts.clone();
        if let Some(m) = &opts.collision {
            opts.collision = Some(super::collision::world_into(m, base));
        }
        let choice = if self.info.kind == "cpu" {
            crate::kernel::Backend::Cpu
        } else {
            crate::kernel::Backend::Gpu
        };
        let backend = crate::kernel::create(choice)?;
        Ok(Solver::new(self.free.clone(), opts, backend))
    }

    /// The solver a map for this one's placements is built with: the same robot,
    /// joints held and tolerances, no collision model, at most `max_iter` colony
    /// iterations a query (`antik reach` takes 6), on the CPU.
    pub fn map_solver(&self, max_iter: usize) -> Result<Solver> {
        let mut opts = self.opts.clone();
        opts.collision = None;
        opts.kernel_collision = false;
        opts.colony.max_iter = max_iter.max(1);
        opts.validate()?;
        let backend = crate::kernel::create(crate::kernel::Backend::Cpu)?;
        Ok(Solver::new(self.free.clone(), opts, backend))
    }

    /// Whether the links no joint moves (the base and what is rigid on it) reach
    /// into the world's obstacles when the robot stands at `base` (a pose in the
    /// world's frame): then every configuration there collides.
    pub fn base_collides(&self, base: &DAffine3) -> bool {
        self.base_check()(base)
    }

    /// The closest pair of a link no free joint moves (the base, what is rigid on
    /// it, what only held joints move, at their values) and an obstacle: a
    /// distance the same in every configuration, which counts in every solution's
    /// clearance. Below 0 (a base inside an obstacle), every configuration
    /// collides and every pose's answer is [`crate::Status::Collision`]. `None`
    /// without a world.
    pub fn fixed_clearance(&self) -> Option<crate::Clearance> {
        let m = self.opts.collision.as_deref()?;
        let c = m.centers(&self.free.chain, &self.fixed_q());
        m.fixed_closest(&c).map(crate::Clearance::from)
    }

    /// Whether it solves with a collision model.
    pub fn has_collision(&self) -> bool {
        self.opts.collision.is_some()
    }

    /// The clearance at joints `q` (all joints) with its collision model, as
    /// [`crate::Collision::clearance`] (and `antik clearance`) measure it: `None`
    /// without a model, or with nothing to check. An error names a `q` of the
    /// wrong length or a joint that is not finite.
    pub fn clearance(&self, q: &[f64]) -> Result<Option<crate::Clearance>> {
        Ok(self.check(q)?.0)
    }

    /// [`Solver::clearance`] and [`Solver::is_free`] of joints `q` in one pass
    /// ([`crate::Collision::check`]).
    pub fn check(&self, q: &[f64]) -> Result<(Option<crate::Clearance>, bool)> {
        let Some(m) = self.opts.collision.as_deref() else {
            return Ok((None, true));
        };
        self.check_q(q)?;
        let (k, free) = m.closest_and_free(&m.centers(&self.free.chain, q));
        Ok((k.map(crate::Clearance::from), free))
    }

    /// Whether joints `q` (all joints) are collision-free with its collision model
    /// ([`crate::Collision::is_free`]; true without one). Errors as
    /// [`Solver::clearance`].
    pub fn is_free(&self, q: &[f64]) -> Result<bool> {
        let Some(m) = self.opts.collision.as_deref() else {
            return Ok(true);
        };
        self.check_q(q)?;
        Ok(m.free(&m.centers(&self.free.chain, q)))
    }

    /// Refuses joints `q` that are not all of the robot's, finite.
    fn check_q(&self, q: &[f64]) -> Result<()> {
        match crate::robot::chain::joints_error(&self.free.chain, q, false) {
            Some(why) => Err(Error::param("q", "", why)),
            None => Ok(()),
        }
    }

    /// A full joint vector with the held joints at their values and the free
    /// ones at the middle of their limits (0 where unbounded): where the links no
    /// free joint moves stand.
    fn fixed_q(&self) -> Vec<f64> {
        let mid: Vec<f64> = (0..self.free.n())
            .map(|k| {
                let l = self.free.joint(k).limits;
                let mid = 0.5 * (l[0] + l[1]);
                if mid.is_finite() { mid } else { 0.0 }
            })
            .collect();
        self.free.full_q(&mid)
    }

    /// [`Solver::base_collides`] as a function of the base, the fixed links'
    /// spheres placed in the base frame once.
    pub fn base_check(&self) -> impl Fn(&DAffine3) -> bool + Sync + '_ {
        let world: &[(String, crate::collision::Shape)] = match &self.opts.collision {
            Some(m) => &m.world,
            None => &[],
        };
        let spheres: Vec<([f64; 3], f64)> = match &self.opts.collision {
            Some(m) if !world.is_empty() => {
                let centers = m.centers(&self.free.chain, &self.fixed_q());
                m.spheres
                    .iter()
                    .zip(centers)
                    .filter(|(s, _)| m.fixed[s.link])
                    .map(|(s, c)| (c, s.radius))
                    .collect()
            }
            _ => Vec::new(),
        };
        move |base: &DAffine3| {
            let base = Iso::from(*base);
            spheres.iter().any(|(c, r)| {
                let p = base.point(*c);
                world.iter().any(|(_, w)| w.distance(p) < *r)
            })
        }
    }

    /// Whether its solves take the branch search (every solution of a chain of at
    /// most six free joints, the whole pose constrained, no collision model): each
    /// converged solution then carries its [`crate::BranchInfo`].
    pub fn branch_search(&self) -> bool {
        crate::solve::branches::applies(&self.free, &self.opts)
    }

    /// The reduced chain (fixed joints folded in): the engine's view (`antik_core`,
    /// not a stable interface).
    pub fn free_chain(&self) -> &FreeChain {
        &self.free
    }

    /// The options it solves with: the engine's view (`antik_core`, not a stable
    /// interface).
    pub fn options(&self) -> &SolveOptions {
        &self.opts
    }

    /// The engine's problems of the usable poses, and per pose why it is not usable.
    fn problems(&self, poses: &[Pose]) -> (Vec<Problem>, Vec<Option<String>>) {
        let mut problems = Vec::with_capacity(poses.len());
        let invalid = poses
            .iter()
            .map(|p| {
                let iso = match Iso::from(p.target).as_target() {
                    Ok(iso) => iso,
                    Err(why) => return Some(format!("not a rigid transform: {why}")),
                };
                let problem = Problem::new(iso, p.row);
                match &p.seed {
                    None => problems.push(problem),
                    Some(q) => match self.seed_error(q) {
                        Some(why) => return Some(why),
                        None => {
                            let q = self.clamped_seed(q);
                            problems.push(problem.seeded(&self.free.free_of(&q)))
                        }
                    },
                }
                None
            })
            .collect();
        (problems, invalid)
    }

    /// Runs the engine on `problems` with `opts`, taking the backend.
    fn run(
        &self,
        problems: &[Problem],
        opts: &SolveOptions,
    ) -> Result<(Vec<PoseOutcome>, SolveTime)> {
        let mut b = self
            .backend
            .lock()
            .map_err(|_| Error::Gpu("the backend was poisoned by a panic".into()))?;
        crate::solve::solve(&self.free, problems, opts, b.as_mut())
    }
}

/// The outcomes of all poses in order: the invalid ones from `invalid`, the others
/// from `solved`, in their order.
fn merge(invalid: Vec<Option<String>>, mut solved: impl Iterator<Item = Outcome>) -> Vec<Outcome> {
    invalid
        .into_iter()
        .map(|bad| match bad {
            Some(why) => Outcome::invalid(why),
            None => solved.next().expect("one outcome per usable pose"),
        })
        .collect()
}
