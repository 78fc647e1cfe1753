//! Batch IK into the caller's arrays.

use crate::args::*;
use crate::error::*;
use crate::options::*;
use crate::*;
use antik::{Outcome, Pose, Status};
use glam::DAffine3;

/// Pose `k` of `poses` (each `width` values: 7 for `x y z qw qx qy qz`, 16 for a
/// row-major 4×4 matrix), by the library's one rule (`target_from_row`); the error
/// says why it is no pose.
pub(crate) fn pose_at(poses: &[f64], width: usize, k: usize) -> Result<DAffine3, String> {
    antik::io::poses::target_from_row(&poses[k * width..(k + 1) * width])
}

/// Poses solved a call of the solver (what a call holds beside the caller's
/// arrays is bounded by it).
pub(crate) const CHUNK: usize = 1 << 16;

/// The solver's poses from the caller's arrays: targets (a pose that is not finite
/// or rigid is invalid, its seed dropped), seeds (n·dof, or none), rows
/// `first_row..first_row + n`.
pub(crate) fn poses_of(
    poses: &[f64],
    width: usize,
    seeds: Option<&[f64]>,
    dof: usize,
    first_row: usize,
) -> (Vec<Pose>, Vec<Option<String>>) {
    let n = poses.len() / width;
    let mut out = Vec::with_capacity(n);
    let mut bad = vec![None; n];
    for k in 0..n {
        match pose_at(poses, width, k) {
            Ok(t) => {
                let mut p = Pose::new(t, (first_row + k) as u64);
                if let Some(s) = seeds {
                    p = p.seeded(s[k * dof..(k + 1) * dof].to_vec());
                }
                out.push(p);
            }
            Err(why) => {
                bad[k] = Some(why);
                out.push(Pose::new(DAffine3::IDENTITY, (first_row + k) as u64));
            }
        }
    }
    (out, bad)
}

/// A status as the C enum.
pub(crate) fn status_of(s: &Status) -> AntikStatus {
    match s {
        Status::Converged => AntikStatus::Converged,
        Status::BranchChange => AntikStatus::BranchChange,
        Status::NoSolution => AntikStatus::NoSolution,
        Status::Collision => AntikStatus::Collision,
        Status::Invalid(_) => AntikStatus::Invalid,
        // A status of a later antik: no solution, as far as C knows.
        _ => AntikStatus::NoSolution,
    }
}

/// The outputs of a batch: q (n·k·dof), status (n), errors (n·k each, optional).
pub(crate) struct Outputs<'a> {
    pub(crate) q: &'a mut [f64],
    pub(crate) status: &'a mut [i32],
    pub(crate) pos_err: Option<&'a mut [f64]>,
    pub(crate) rot_err: Option<&'a mut [f64]>,
}

impl Outputs<'_> {
    /// Pose `p`'s outcome into the arrays (NaN where it has fewer than `k`
    /// solutions, or is invalid).
    fn put(&mut self, p: usize, k: usize, dof: usize, o: Option<&Outcome>) {
        self.status[p] = o.map_or(AntikStatus::Invalid, |o| status_of(&o.status)) as i32;
        for s in 0..k {
            let c = p * k + s;
            let sol = o.and_then(|o| o.solutions.get(s));
            match sol {
                Some(sol) => self.q[c * dof..(c + 1) * dof].copy_from_slice(&sol.q),
                None => self.q[c * dof..(c + 1) * dof].fill(f64::NAN),
            }
            if let Some(e) = self.pos_err.as_deref_mut() {
                e[c] = sol.map_or(f64::NAN, |s| s.pos_err);
            }
            if let Some(e) = self.rot_err.as_deref_mut() {
                e[c] = sol.map_or(f64::NAN, |s| s.rot_err);
            }
        }
    }
}

/// Solves `n` poses with `solver` (`prefer` overriding its options' where given).
///
/// # Safety
/// As [`antik_solve`].
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn solve_into(
    solver: *const AntikSolver,
    poses: *const f64,
    n: usize,
    width: usize,
    seeds: *const f64,
    k: usize,
    q_out: *mut f64,
    status_out: *mut i32,
    pos_err_out: *mut f64,
    rot_err_out: *mut f64,
    need_seeds: bool,
) -> Result<(), Fail> {
    // SAFETY: as the caller's.
    let s = unsafe { borrow(solver, "solver") }?;
    if width != 7 && width != 16 {
        return Err(invalid(format!(
            "pose_width {width}: need 7 (x y z qw qx qy qz) or 16 (a 4×4 matrix)"
        )));
    }
    if k == 0 || k > 64 {
        return Err(invalid(format!("k {k}: need 1 to 64 solutions a pose")));
    }
    if need_seeds && seeds.is_null() {
        return Err(invalid(
            "seeds: NULL (the solution nearest each seed needs seeds)",
        ));
    }
    let dof = s.robot.dof();
    let too = || invalid("n: too large");
    let poses = unsafe { slice(poses, n.checked_mul(width).ok_or_else(too)?, "poses") }?;
    let seeds = match seeds.is_null() {
        true => None,
        false => Some(unsafe { slice(seeds, n.checked_mul(dof).ok_or_else(too)?, "seeds") }?),
    };
    let nk = n.checked_mul(k).ok_or_else(too)?;
    let mut out = Outputs {
        q: unsafe { slice_mut(q_out, nk.checked_mul(dof).ok_or_else(too)?, "q_out") }?,
        status: unsafe { slice_mut(status_out, n, "status_out") }?,
        pos_err: match pos_err_out.is_null() {
            true => None,
            false => Some(unsafe { slice_mut(pos_err_out, nk, "pos_err_out") }?),
        },
        rot_err: match rot_err_out.is_null() {
            true => None,
            false => Some(unsafe { slice_mut(rot_err_out, nk, "rot_err_out") }?),
        },
    };
    let solver = if need_seeds { &s.closest } else { &s.solver };
    // In chunks, so that what is held beside the caller's arrays is bounded
    // whatever `n` is (pose k stays row k of its random stream).
    let mut first_bad: Option<(usize, String)> = None;
    for start in (0..n).step_by(CHUNK) {
        let end = (start + CHUNK).min(n);
        let seeds = seeds.map(|v| &v[start * dof..end * dof]);
        let (ps, bad) = poses_of(&poses[start * width..end * width], width, seeds, dof, start);
        let good: Vec<Pose> = ps
            .into_iter()
            .zip(&bad)
            .filter(|(_, b)| b.is_none())
            .map(|(p, _)| p)
            .collect();
        let outcomes = solver.solve_poses(&good)?;
        let mut it = outcomes.iter();
        for (p, b) in bad.iter().enumerate() {
            let o = if b.is_none() { it.next() } else { None };
            out.put(start + p, k, dof, o);
            if let (Some(why), None) = (b, &first_bad) {
                first_bad = Some((start + p, why.clone()));
            }
        }
    }
    if let Some((p, why)) = first_bad {
        remember(AntikCode::InvalidArgument, &format!("pose {p}: {why}"));
    }
    Ok(())
}

/// Solves `n` poses (`poses`: n·`pose_width` values, 7 for `x y z qw qx qy qz` or
/// 16 for row-major 4×4 matrices), each seeded by its row of `seeds` (n·dof values,
/// or NULL), into the caller's arrays: `q_out` n·k·dof (a pose's up to `k`
/// solutions in the solver's preference order, NaN where it has fewer),
/// `status_out` n ([`AntikStatus`]), `pos_err_out` and `rot_err_out` n·k each (or
/// NULL). Pose k is row k of its random stream: the answers do not depend on the
/// batch. A pose that is not finite or not rigid gets [`AntikStatus::Invalid`] (the
/// first one's reason in [`antik_last_error`]); the call itself fails (a negative
/// code) only on bad arguments.
///
/// # Safety
/// `solver` is a live solver; the arrays hold the values said (or are NULL where
/// allowed).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_solve(
    solver: *const AntikSolver,
    poses: *const f64,
    n: usize,
    pose_width: usize,
    seeds: *const f64,
    k: usize,
    q_out: *mut f64,
    status_out: *mut i32,
    pos_err_out: *mut f64,
    rot_err_out: *mut f64,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        unsafe {
            solve_into(
                solver,
                poses,
                n,
                pose_width,
                seeds,
                k,
                q_out,
                status_out,
                pos_err_out,
                rot_err_out,
                false,
            )
        }
    })
}

/// [`antik_solve`] with every pose's solutions nearest its seed first (`seeds`
/// required), whatever the solver's preference.
///
/// # Safety
/// As [`antik_solve`]; `seeds` holds n·dof values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_solve_closest(
    solver: *const AntikSolver,
    poses: *const f64,
    n: usize,
    pose_width: usize,
    seeds: *const f64,
    k: usize,
    q_out: *mut f64,
    status_out: *mut i32,
    pos_err_out: *mut f64,
    rot_err_out: *mut f64,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        unsafe {
            solve_into(
                solver,
                poses,
                n,
                pose_width,
                seeds,
                k,
                q_out,
                status_out,
                pos_err_out,
                rot_err_out,
                true,
            )
        }
    })
}
