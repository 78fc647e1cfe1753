//! Cartesian paths planned whole ([`Solver::plan_path`]): the planner is the
//! engine's ([`crate::solve::plan`]); here [`Solver`] answers what it asks.

use super::{Solver, Status};
use crate::error::Result;
use crate::robot::FreeChain;
use crate::solve::SolveOptions;
use crate::solve::plan::{self, PathSolver};
use glam::DAffine3;

pub use plan::{
    CLEARANCE_SCALE, FreeAxis, MAX_EDGE_CHECKS, MAX_SMOOTH, MAX_STATE_WEIGHT, PathOptions,
    PathPlan, StateCost,
};

impl PathSolver for Solver {
    fn free_chain(&self) -> &FreeChain {
        Solver::free_chain(self)
    }

    fn options(&self) -> &SolveOptions {
        Solver::options(self)
    }

    fn branch_search(&self) -> bool {
        Solver::branch_search(self)
    }

    fn converged(&self, targets: &[DAffine3]) -> Result<Vec<Vec<Vec<f64>>>> {
        Ok(self
            .solve(targets)?
            .into_iter()
            .map(|o| {
                o.solutions
                    .into_iter()
                    .filter(|s| s.converged)
                    .map(|s| s.q)
                    .collect()
            })
            .collect())
    }

    fn trajectory(&self, targets: &[DAffine3], max_step: f64) -> Result<Vec<Option<Vec<f64>>>> {
        Ok(self
            .solve_trajectory(targets, None, max_step)?
            .into_iter()
            .map(|o| match o.status {
                Status::Converged | Status::BranchChange => {
                    o.solutions.into_iter().next().map(|s| s.q)
                }
                _ => None,
            })
            .collect())
    }
}

impl Solver {
    /// Plans `targets` as one Cartesian path, whole (a ladder graph, as Descartes
    /// builds): each waypoint's converged solutions, with every 2π copy of their
    /// free revolute joints inside the limits, are a rung (so build the solver with
    /// [`crate::SolverBuilder::all_solutions`] for every branch of an arm with a
    /// closed form, or [`crate::SolverBuilder::solutions`] for a sampled set), and a
    /// dynamic program picks one per waypoint: first the fewest jumps (a step in
    /// which some joint moves more than `opts.max_step`, or, with `opts.edge_check`
    /// and a collision model, that collides at the joints between), then the least
    /// summed `opts.cost` of the other steps plus `opts.state` of the chosen
    /// solutions. With `opts.free_axis` each waypoint's rotation about a tool axis
    /// is sampled too. Where the rungs are samples, the greedy trajectory's answers
    /// join them (the plan is never worse than greedy) and the chosen path is then
    /// smoothed along the self-motion (`opts.smooth`). A waypoint without a
    /// solution splits the path. Errors name a bad option.
    pub fn plan_path(&self, targets: &[DAffine3], opts: &PathOptions) -> Result<PathPlan> {
        let targets: Vec<Option<DAffine3>> = targets.iter().copied().map(Some).collect();
        self.plan_poses(&targets, opts)
    }

    /// [`Solver::plan_path`] with waypoints that may be missing (`None`: an
    /// unusable row, which splits the path like a waypoint without a solution).
    pub fn plan_poses(&self, targets: &[Option<DAffine3>], opts: &PathOptions) -> Result<PathPlan> {
        self.plan_poses_with(targets, opts, &mut |_, _| {})
    }

    /// [`Solver::plan_poses`], saying how far it is: `progress(done, total)` after
    /// each chunk of waypoints whose rungs are built (the smoothing after them is
    /// short).
    pub fn plan_poses_with(
        &self,
        targets: &[Option<DAffine3>],
        opts: &PathOptions,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<PathPlan> {
        plan::plan(self, targets, opts, progress)
    }

    /// The memory (bytes) that planning `waypoints` waypoints with `opts` takes at
    /// most, estimated before anything is allocated: per waypoint its rung's
    /// back-pointers (4 bytes a solution and 2π copy), its kept solutions, its
    /// answer and the plan's rows; a rung holds at most the solutions wanted at
    /// every sampled angle (three times that where the rungs are samples: fresh
    /// ones, tracks carried on, the greedy answer), each with every copy its
    /// revolute joints' limits allow. Saturates instead of overflowing.
    pub fn plan_bytes(&self, waypoints: usize, opts: &PathOptions) -> Result<u64> {
        plan::plan_bytes(self, waypoints, opts)
    }
}
