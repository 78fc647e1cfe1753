//! The enums and the options struct a caller fills.

use crate::error::*;
use crate::*;

/// A pose's outcome in [`antik_solve`]'s status array.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AntikStatus {
    /// At least one solution meets the tolerances inside the limits.
    Converged = 0,
    /// Converged, on a trajectory, with a jump beyond its step bound.
    BranchChange = 1,
    /// No solution: the outputs hold the best attempt, inside the limits.
    NoSolution = 2,
    /// With a collision model: the best attempt meets the pose but collides.
    Collision = 3,
    /// The pose (or its seed) is not usable; not solved (NaN outputs).
    Invalid = 4,
}

/// Which backend a solver runs the colony on.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AntikBackend {
    /// The rayon CPU backend.
    Cpu = 0,
    /// The wgpu/WGSL backend; [`antik_solver_new`] fails when no adapter exists.
    Gpu = 1,
    /// A hardware GPU when one exists, else the CPU.
    Auto = 2,
}

/// Which of a pose's solutions come first.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AntikPrefer {
    /// As found, best error first (the fastest).
    First = 0,
    /// Nearest the pose's seed (Euclidean in joint space).
    Closest = 1,
    /// Largest smallest distance of a joint to a limit.
    Margin = 2,
    /// Largest manipulability.
    Manipulability = 3,
    /// Largest clearance (needs a collision model).
    Clearance = 4,
}

impl AntikBackend {
    /// The backend an options field names, or why not (a C enum is an int: any
    /// value may come).
    pub(crate) fn of(v: i32) -> Result<AntikBackend, Fail> {
        match v {
            0 => Ok(AntikBackend::Cpu),
            1 => Ok(AntikBackend::Gpu),
            2 => Ok(AntikBackend::Auto),
            _ => Err(invalid(format!(
                "backend {v}: need ANTIK_BACKEND_CPU (0), ANTIK_BACKEND_GPU (1) or ANTIK_BACKEND_AUTO (2)"
            ))),
        }
    }
}

impl AntikPrefer {
    /// The preference an options field names, or why not.
    pub(crate) fn of(v: i32) -> Result<AntikPrefer, Fail> {
        match v {
            0 => Ok(AntikPrefer::First),
            1 => Ok(AntikPrefer::Closest),
            2 => Ok(AntikPrefer::Margin),
            3 => Ok(AntikPrefer::Manipulability),
            4 => Ok(AntikPrefer::Clearance),
            _ => Err(invalid(format!(
                "prefer {v}: need ANTIK_PREFER_FIRST (0) to ANTIK_PREFER_CLEARANCE (4)"
            ))),
        }
    }
}

/// A solver's options; [`antik_solver_options_default`] gives the defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AntikSolverOptions {
    /// The backend, an [`AntikBackend`] value (default `ANTIK_BACKEND_CPU`); an
    /// `int32_t`, checked: another value is refused.
    pub backend: i32,
    /// Position tolerance, robot units (default 1e-5).
    pub pos_tol: f64,
    /// Rotation tolerance, rad (default 1e-4).
    pub rot_tol: f64,
    /// Solutions wanted a pose, 1 to 64 (default 1).
    pub solutions: u32,
    /// The seed of the random streams (default 1).
    pub seed: u64,
    /// Most colony iterations a pose (default 64).
    pub max_iter: u32,
    /// Which solutions come first, an [`AntikPrefer`] value (default
    /// `ANTIK_PREFER_FIRST`); an `int32_t`, checked: another value is refused.
    pub prefer: i32,
    /// A time budget a pose in milliseconds, 0 for none (default 0; answers then
    /// depend on the machine's speed).
    pub budget_ms: f64,
    /// A collision model made for the solver's robot, or NULL (default NULL):
    /// solutions must then be collision-free.
    pub collision: *const AntikCollision,
}
