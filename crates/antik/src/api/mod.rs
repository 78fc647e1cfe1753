//! The library's front door: a [`Robot`], a [`Solver`] built over it by a
//! [`SolverBuilder`], poses in ([`Pose`], or glam's `DAffine3`), typed
//! [`Outcome`]s out. The `antik` command line and the Python package are clients of
//! this façade: seeds, their validation, the rigidity check of targets and
//! trajectories ([`Paths`]) live here once.
//!
//! ```
//! use antik::{Backend, Robot, Solver, Status};
//!
//! let robot = Robot::builtin("puma560")?;
//! // A reachable target: the pose of a known joint vector.
//! let target = robot.fk(&[0.3, -0.5, 0.2, 0.1, 0.4, -0.2])?;
//! let solver = Solver::builder(&robot).backend(Backend::Cpu).solutions(2).build()?;
//! let out = solver.solve(&[target])?;
//! assert_eq!(out[0].status, Status::Converged);
//! let reached = robot.fk(&out[0].solutions[0].q)?;
//! assert!((reached.translation - target.translation).length() < 1e-5);
//! # Ok::<(), antik::Error>(())
//! ```

mod builder;
mod collision;
mod plan;
mod robot;
mod solver;
mod spheres;
mod targets;

pub use targets::{
    Posture, Target, TargetOptions, TargetOutcome, TargetSample, TargetSolver, Tree,
};

pub use crate::solve::{
    BranchInfo, Clearance, Label, NEAR_SINGULAR, Outcome, Paths, Prefer, Refine, Solution, Starts,
    Status,
};

/// Most solutions of one pose ([`SolverBuilder::solutions`], and what
/// [`SolverBuilder::all_solutions`] asks for).
pub const MAX_SOLUTIONS: usize = crate::solve::ALL;

/// How many distinct solutions a pose, as a user types it: a number, or `all`
/// (any case) for every distinct solution found (at most [`MAX_SOLUTIONS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solutions {
    /// At most this many.
    Count(usize),
    /// Every distinct solution found.
    All,
}

impl Solutions {
    /// The most solutions a pose it asks for.
    pub fn most(self) -> usize {
        match self {
            Solutions::Count(k) => k,
            Solutions::All => MAX_SOLUTIONS,
        }
    }
}

/// A whole number or `all`; the error quotes the text (the caller names the
/// option).
impl std::str::FromStr for Solutions {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Solutions, String> {
        if s.eq_ignore_ascii_case("all") {
            return Ok(Solutions::All);
        }
        s.parse::<usize>()
            .map(Solutions::Count)
            .map_err(|_| format!("{s:?}: expected a number of solutions or `all`"))
    }
}
pub use crate::solve::ladder::{JumpCost, LadderPlan, StepCost, StepCostError};
pub use builder::{MAX_BUDGET_MS, MIN_BUDGET_MS, SolverBuilder};
pub use collision::{
    Collision, CollisionSource, GeometryOptions, LinkReport, MeshPaths, Obstacle, PlacedSphere,
};
pub use plan::{
    CLEARANCE_SCALE, FreeAxis, MAX_EDGE_CHECKS, MAX_SMOOTH, MAX_STATE_WEIGHT, PathOptions,
    PathPlan, StateCost,
};
pub use robot::Robot;
pub use solver::Solver;
pub use spheres::{SphereFile, SphereOptions, SphereSource};

use glam::DAffine3;

/// Which backend a [`Solver`] runs the colony on: `Cpu` (rayon), `Gpu` (wgpu/WGSL;
/// an error when no adapter exists) or `Auto` (the default: a hardware GPU when one
/// exists, else the CPU); named `cpu`, `gpu`, `auto` (`FromStr`, `Display`).
pub use crate::kernel::Backend;

/// One pose to solve: its target, its global row (the key of its random stream:
/// a pose's answer depends on the seed and its row only, whatever batch, thread or
/// machine solves it) and optionally a seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// The target pose of the tool.
    pub target: DAffine3,
    /// Its row in the whole set (0-based).
    pub row: u64,
    /// A seed: all joints of the robot (fixed ones included and ignored), its first
    /// start and the reference of [`Prefer::Closest`]. A seed of the wrong length,
    /// not finite or outside a joint's limits makes the pose invalid.
    pub seed: Option<Vec<f64>>,
}

impl Pose {
    /// Row `row`'s target, without a seed.
    pub fn new(target: DAffine3, row: u64) -> Pose {
        Pose {
            target,
            row,
            seed: None,
        }
    }

    /// The same pose with the seed `q` (all joints).
    pub fn seeded(mut self, q: Vec<f64>) -> Pose {
        self.seed = Some(q);
        self
    }
}
