//! The solver handle and its options.

use crate::args::*;
use crate::error::*;
use crate::options::*;
use crate::*;
use antik::{Backend, Collision, Prefer, Robot, Solver};

/// A solver (opaque): the robot, its options, the built `antik::Solver` and its
/// twin that puts the solution nearest the seed first.
pub struct AntikSolver {
    pub(crate) robot: Robot,
    pub(crate) opts: AntikSolverOptions,
    pub(crate) collision: Option<Collision>,
    pub(crate) solver: Solver,
    pub(crate) closest: Solver,
}

// The collision pointer in a solver's options is not used after `antik_solver_new`
// (the model is kept by value), so the handle is safe to share.
unsafe impl Send for AntikSolver {}
unsafe impl Sync for AntikSolver {}

/// The default options (see [`AntikSolverOptions`]).
#[unsafe(no_mangle)]
pub extern "C" fn antik_solver_options_default() -> AntikSolverOptions {
    AntikSolverOptions {
        backend: AntikBackend::Cpu as i32,
        pos_tol: 1e-5,
        rot_tol: 1e-4,
        solutions: 1,
        seed: 1,
        max_iter: 64,
        prefer: AntikPrefer::First as i32,
        budget_ms: 0.0,
        collision: std::ptr::null(),
    }
}

/// The `antik::Solver` of `robot` with `opts` (and `collision`), with `prefer`,
/// on `backend`, with a time budget a pose of `budget_ms` (0: none).
pub(crate) fn build(
    robot: &Robot,
    opts: &AntikSolverOptions,
    collision: Option<&Collision>,
    prefer: AntikPrefer,
    backend: AntikBackend,
    budget_ms: f64,
) -> Result<Solver, Fail> {
    let mut b = Solver::builder(robot)
        .backend(match backend {
            AntikBackend::Cpu => Backend::Cpu,
            AntikBackend::Gpu => Backend::Gpu,
            AntikBackend::Auto => Backend::Auto,
        })
        .pos_tol(opts.pos_tol)
        .rot_tol(opts.rot_tol)
        .solutions(opts.solutions as usize)
        .seed(opts.seed)
        .max_iter(opts.max_iter as usize)
        .prefer(match prefer {
            AntikPrefer::First => Prefer::First,
            AntikPrefer::Closest => Prefer::Closest,
            AntikPrefer::Margin => Prefer::Margin,
            AntikPrefer::Manipulability => Prefer::Manipulability,
            AntikPrefer::Clearance => Prefer::Clearance,
        });
    if budget_ms != 0.0 {
        b = b.budget_ms(budget_ms);
    }
    if let Some(c) = collision {
        b = b.collision(c);
    }
    Ok(b.build()?)
}

/// A solver over `robot` with `opts` (NULL: the defaults), or NULL. It keeps what
/// it needs: the robot and the collision model may be freed after.
///
/// # Safety
/// `robot` is a live robot; `opts` is NULL or a valid options struct whose
/// `collision` is NULL or a live model.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_solver_new(
    robot: *const AntikRobot,
    opts: *const AntikSolverOptions,
) -> *mut AntikSolver {
    handle(|| {
        // SAFETY: as the caller's.
        let r = unsafe { borrow(robot, "robot") }?;
        let mut o = unsafe { opts.as_ref() }
            .copied()
            .unwrap_or_else(|| antik_solver_options_default());
        let collision = unsafe { o.collision.as_ref() }.map(|c| c.collision.clone());
        o.collision = std::ptr::null();
        if !o.budget_ms.is_finite() || o.budget_ms < 0.0 {
            return Err(invalid("budget_ms: need 0 (none) or a positive number"));
        }
        let (prefer, backend) = (AntikPrefer::of(o.prefer)?, AntikBackend::of(o.backend)?);
        let c = collision.as_ref();
        let solver = build(&r.robot, &o, c, prefer, backend, o.budget_ms)?;
        let closest = build(&r.robot, &o, c, AntikPrefer::Closest, backend, o.budget_ms)?;
        Ok(AntikSolver {
            robot: r.robot.clone(),
            opts: o,
            collision,
            solver,
            closest,
        })
    })
}

/// Frees a solver (NULL: nothing).
///
/// # Safety
/// `solver` is NULL or a solver not freed before, and not in use by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_solver_free(solver: *mut AntikSolver) {
    if !solver.is_null() {
        // SAFETY: a handle from Box::into_raw, freed once.
        drop(unsafe { Box::from_raw(solver) });
    }
}
