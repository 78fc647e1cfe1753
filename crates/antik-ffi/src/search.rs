//! MoveIt's semantics: getPositionIK and searchPositionIK.

use crate::args::*;
use crate::error::*;
use crate::options::*;
use crate::*;
use antik::{Pose, Robot};
use glam::DAffine3;
use std::time::{Duration, Instant};

/// Whether `q` reaches `target` within the solver's tolerances (and a rounding's
/// worth) by the robot's own FK, inside the limits.
pub(crate) fn verified(s: &AntikSolver, target: &DAffine3, q: &[f64]) -> bool {
    let Ok(t) = s.robot.fk(q) else {
        return false;
    };
    let pos = (t.translation - target.translation).length();
    let r = t.matrix3.transpose() * target.matrix3;
    let cos = ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0).clamp(-1.0, 1.0);
    let slack = 1.0 + 1e-6;
    s.robot.within_limits(q)
        && pos <= s.opts.pos_tol * slack
        && cos.acos() <= s.opts.rot_tol * slack
}

/// The pose at `pose` (`pose_width` values) and the seed (dof values), checked.
///
/// # Safety
/// `pose` holds `pose_width` values, `seed` dof values (or NULL).
pub(crate) unsafe fn one_pose(
    s: &AntikSolver,
    pose: *const f64,
    pose_width: usize,
    seed: *const f64,
) -> Result<(DAffine3, Vec<f64>), Fail> {
    if pose_width != 7 && pose_width != 16 {
        return Err(invalid(format!(
            "pose_width {pose_width}: need 7 (x y z qw qx qy qz) or 16 (a 4×4 matrix)"
        )));
    }
    // SAFETY: as the caller's.
    let v = unsafe { slice(pose, pose_width, "pose") }?;
    let target = pose_at(v, pose_width, 0).map_err(|why| invalid(format!("pose: {why}")))?;
    let seed = unsafe { slice(seed, s.robot.dof(), "seed") }?.to_vec();
    if let Some(why) = s.solver.seed_error(&seed) {
        return Err(invalid(format!("seed: {why}")));
    }
    Ok((target, seed))
}

/// MoveIt's getPositionIK: the solution of `pose` (`pose_width` values as in
/// [`antik_solve`]) nearest `seed` (dof values) into `q_out` (dof values),
/// deterministic (the same arguments, the same answer: one solve, no random
/// re-seeding), verified by FK. Returns 0, or [`AntikCode::NoSolution`] with the
/// best attempt in `q_out` (inside the limits), or another negative code.
///
/// # Safety
/// `solver` is a live solver; `pose` holds `pose_width` doubles, `seed` and `q_out`
/// dof each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_position_ik(
    solver: *const AntikSolver,
    pose: *const f64,
    pose_width: usize,
    seed: *const f64,
    q_out: *mut f64,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        let s = unsafe { borrow(solver, "solver") }?;
        let (target, seed) = unsafe { one_pose(s, pose, pose_width, seed) }?;
        let out = unsafe { slice_mut(q_out, s.robot.dof(), "q_out") }?;
        let o = s
            .closest
            .solve_poses(&[Pose::new(target, 0).seeded(seed)])?;
        let Some(best) = o[0].solutions.first() else {
            return Err(Fail(AntikCode::NoSolution, "no solution".into()));
        };
        out.copy_from_slice(&best.q);
        if o[0].converged() && verified(s, &target, &best.q) {
            Ok(())
        } else {
            Err(Fail(
                AntikCode::NoSolution,
                format!("no solution within the tolerances ({})", o[0].status),
            ))
        }
    })
}

/// MoveIt's searchPositionIK: a solution of `pose` nearest `seed` found within
/// `timeout_s` seconds (returning at it, within a few colony iterations), every
/// joint within `consistency_limits[j]` of the seed's (dof values, or NULL for
/// none; 0 holds a joint), verified by FK: 0 with it in `q_out`, or
/// [`AntikCode::Timeout`] (`q_out` holds the best attempt, or NaN), or another
/// negative code. Attempts after the first draw other random streams; the search
/// runs on the CPU, whatever the solver's backend.
///
/// # Safety
/// As [`antik_position_ik`]; `consistency_limits` is NULL or holds dof doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_search_ik(
    solver: *const AntikSolver,
    pose: *const f64,
    pose_width: usize,
    seed: *const f64,
    timeout_s: f64,
    consistency_limits: *const f64,
    q_out: *mut f64,
) -> i32 {
    code(|| {
        let t0 = Instant::now();
        // At most a day (the solver's largest budget), so that no deadline or
        // budget overflows.
        let most = antik::MAX_BUDGET_MS / 1e3;
        if !(timeout_s.is_finite() && timeout_s > 0.0 && timeout_s <= most) {
            return Err(invalid(format!(
                "timeout_s {timeout_s}: need a positive number of seconds, at most {most} (a day)"
            )));
        }
        // SAFETY: as the caller's.
        let s = unsafe { borrow(solver, "solver") }?;
        let (target, seed) = unsafe { one_pose(s, pose, pose_width, seed) }?;
        let out = unsafe { slice_mut(q_out, s.robot.dof(), "q_out") }?;
        out.fill(f64::NAN);
        let robot = match consistency_limits.is_null() {
            true => s.robot.clone(),
            false => {
                let c = unsafe { slice(consistency_limits, s.robot.dof(), "consistency_limits") }?;
                consistent(&s.robot, &seed, c)?
            }
        };
        search(
            s,
            &robot,
            &target,
            &seed,
            t0 + Duration::from_secs_f64(timeout_s),
            out,
        )
    })
}

/// The robot with every joint's limits narrowed to the seed's value ± its
/// consistency limit.
pub(crate) fn consistent(robot: &Robot, seed: &[f64], c: &[f64]) -> Result<Robot, Fail> {
    if let Some(j) = c.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        return Err(invalid(format!(
            "consistency_limits[{j}]: need a finite number ≥ 0"
        )));
    }
    let limits: Vec<[f64; 2]> = robot
        .limits()
        .iter()
        .zip(seed.iter().zip(c))
        .map(|(&[lo, hi], (&q, &d))| [(q - d).max(lo), (q + d).min(hi)])
        .collect();
    Ok(robot.with_limits(&limits)?)
}

/// Solves `target` on `robot` (the solver's, or narrowed), nearest `seed`, attempt
/// after attempt (each on the next random stream, its time budget what is left)
/// until one is verified or `deadline` passes.
pub(crate) fn search(
    s: &AntikSolver,
    robot: &Robot,
    target: &DAffine3,
    seed: &[f64],
    deadline: Instant,
    out: &mut [f64],
) -> Result<(), Fail> {
    let mut best: Option<(f64, Vec<f64>)> = None;
    // How far an attempt runs past its budget (its last iteration, the final
    // polish, the choice): the next attempt's budget leaves room for it, and no
    // attempt starts that could not end by the deadline.
    let mut over = 0.0f64;
    let total = deadline
        .saturating_duration_since(Instant::now())
        .as_secs_f64();
    for row in 0u64.. {
        let started = Instant::now();
        let left = deadline.saturating_duration_since(started).as_secs_f64();
        if left <= over.max(0.002 * total) {
            break;
        }
        // The solver's budget is at least its smallest; an attempt with less left
        // than that does not start.
        let budget = left - over;
        if budget * 1e3 < antik::MIN_BUDGET_MS {
            break;
        }
        let c = s.collision.as_ref();
        let solver = build(
            robot,
            &s.opts,
            c,
            AntikPrefer::Closest,
            AntikBackend::Cpu,
            budget * 1e3,
        )?;
        let o = solver.solve_poses(&[Pose::new(*target, row).seeded(seed.to_vec())])?;
        over = over.max(started.elapsed().as_secs_f64() - budget);
        for sol in &o[0].solutions {
            if sol.converged && verified(s, target, &sol.q) {
                out.copy_from_slice(&sol.q);
                return Ok(());
            }
            let err = sol.pos_err / s.opts.pos_tol + sol.rot_err / s.opts.rot_tol;
            if best.as_ref().is_none_or(|b| err < b.0) {
                best = Some((err, sol.q.clone()));
            }
        }
    }
    if let Some((_, q)) = best {
        out.copy_from_slice(&q);
    }
    Err(Fail(
        AntikCode::Timeout,
        "no solution within the tolerances, the consistency limits and the timeout".into(),
    ))
}
