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
//! [`Solver::solve_path`] and [`Paths`]. Files: [`io`] (pose, seed and solution
//! files, and the partial-then-rename [`io::output::Output`]). The command line
//! `antik` and the Python package are clients of this front door; the README is
//! their manual.
//!
//! Cargo features: `gpu` (wgpu and pollster) and `cli` (the `antik` binary and its
//! reporting modules [`mod@bench`], [`eval`], [`experiment`]), both on by default;
//! `internals` makes the engine's modules public (for the crate's own tests and
//! benches; not a stable interface).

/// Declares the engine's modules: crate-private, or public and hidden with the
/// `internals` feature (the tests and benches).
macro_rules! engine {
    ($($(#[$doc:meta])* $m:ident;)*) => {
        $(
            $(#[$doc])*
            #[cfg(feature = "internals")]
            #[doc(hidden)]
            pub mod $m;
            $(#[$doc])*
            #[cfg(not(feature = "internals"))]
            pub(crate) mod $m;
        )*
    };
}

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

mod api;
pub mod error;
pub mod io;

engine! {
    /// Collision models: spheres on links, a world of primitives, clearances.
    collision;
    /// The host side of the colony: fuzzy Q, pheromone, the colony loop.
    colony;
    /// What runs per ant: the walk spec, the backends, the CPU twins of the shader.
    kernel;
    /// Rigid transforms and trigonometry shared with the shader.
    math;
    /// Error norms, tolerances and the objective F.
    problem;
    /// The host's f64 Levenberg–Marquardt polish.
    refine;
    /// The one chain form, DH tables, URDF, built-ins.
    robot;
    /// The solve pipeline: options, problems, stages, driver, trajectories.
    solve;
    /// Text for messages.
    text;
}

pub mod reach;

#[cfg(feature = "cli")]
pub mod bench;
#[cfg(feature = "cli")]
pub mod eval;
#[cfg(feature = "cli")]
pub mod experiment;

pub use api::{
    Backend, BranchInfo, Clearance, Collision, CollisionSource, Label, MAX_SOLUTIONS,
    NEAR_SINGULAR, Obstacle, Outcome, Paths, PlacedSphere, Pose, Prefer, Refine, Robot, Solution,
    Solver, SolverBuilder, Starts, Status,
};
pub use error::{Error, Result};
pub use kernel::BackendInfo;
