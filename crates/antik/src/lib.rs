//! Batch inverse kinematics for serial robot arms with the fuzzy ant colony
//! algorithm ("Application of fuzzy ant colony algorithm to robotics arm inverse
//! kinematics problem"), run data-parallel: the ant walks and the objective in a
//! WGSL compute shader through wgpu (Vulkan, Metal, DX12), one GPU thread per ant,
//! or on the CPU with rayon, with the same random numbers and the same digits; the
//! fuzzy pheromone control and the pheromone bookkeeping on the host.
//!
//! The front door is a [`Robot`] and a [`Solver`] built over it:
//!
//! ```
//! use antik::{Backend, Pose, Prefer, Robot, Solver, Status};
//!
//! // A built-in arm (or Robot::from_urdf(path, base, tip), Robot::from_toml(path)).
//! let robot = Robot::builtin("puma560")?;
//! let q = [0.1, -0.4, 0.3, 0.2, 0.5, -0.1];
//! let target = robot.fk(&q)?; // a glam::DAffine3
//! let solver = Solver::builder(&robot)
//!     .backend(Backend::Cpu)
//!     .solutions(4)
//!     .build()?;
//! let out = solver.solve(&[target])?;
//! assert_eq!(out[0].status, Status::Converged);
//! for s in &out[0].solutions {
//!     // Every solution reaches the target, inside the joint limits.
//!     let reached = robot.fk(&s.q)?;
//!     assert!((reached.translation - target.translation).length() < 1e-5);
//!     assert!(robot.within_limits(&s.q));
//! }
//! // Seeded poses, and the solution closest to the seed.
//! let near = Solver::builder(&robot).prefer(Prefer::Closest).build()?;
//! let seed: Vec<f64> = q.iter().map(|v| v + 0.1).collect();
//! let out = near.solve_poses(&[Pose::new(target, 0).seeded(seed)])?;
//! assert!(out[0].converged());
//! # Ok::<(), antik::Error>(())
//! ```
//!
//! Outcomes carry a typed [`Status`]; a pose's answer depends on the seed and its
//! row only, so batches, threads and machines do not change answers. Trajectories:
//! [`Solver::solve_trajectory`] and [`Paths`]. Files: [`io`] (pose, seed and solution
//! files, and the partial-then-rename [`io::output::Output`]). The command line
//! `antik` and the Python package are clients of this front door; the README and
//! `docs/GUIDE.md` are their manual.
//!
//! Cargo features: `gpu` (wgpu and pollster, on by default). The engine beneath
//! this front door is the crate `antik_core` (public, not a stable interface).

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;

mod api;
pub mod io;
pub mod place;
pub mod reach;
pub mod sample;
pub mod view;

// The engine's modules, under the names the façade's code knows them by.
use antik_core::{collision, kernel, math, pose_error, robot, solve, text};

pub use antik_core::error;
pub use api::{
    Backend, BranchInfo, CLEARANCE_SCALE, Clearance, Collision, CollisionSource, FreeAxis,
    GeometryOptions, JumpCost, Label, LadderPlan, LinkReport, MAX_BUDGET_MS, MAX_EDGE_CHECKS,
    MAX_SMOOTH, MAX_SOLUTIONS, MAX_STATE_WEIGHT, MIN_BUDGET_MS, MeshPaths, NEAR_SINGULAR, Obstacle,
    Outcome, PathOptions, PathPlan, Paths, PlacedSphere, Pose, Posture, Prefer, Refine, Robot,
    Solution, Solutions, Solver, SolverBuilder, SphereFile, SphereOptions, SphereSource, Starts,
    StateCost, Status, StepCost, StepCostError, Target, TargetOptions, TargetOutcome, TargetSample,
    TargetSolver, Tree,
};
pub use error::{Error, Result};
pub use kernel::BackendInfo;
