//! Several targets on a URDF robot loaded whole: a tree handle, a target solver
//! over it, and batch solves into the caller's arrays.

use crate::args::*;
use crate::error::*;
use crate::options::AntikStatus;
use antik::{Target, TargetOptions, TargetSolver, Tree};
use std::ffi::{CString, c_char};

/// A URDF robot loaded whole (opaque).
pub struct AntikTree {
    tree: Tree,
    /// The free joints' names, NUL-terminated, for [`antik_tree_joint_name`].
    names: Vec<CString>,
}

/// A several-target solver (opaque).
pub struct AntikTargetSolver {
    solver: TargetSolver,
    dof: usize,
    targets: usize,
}

/// The options of [`antik_target_solver_new`]; [`antik_target_options_default`]
/// fills them.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AntikTargetOptions {
    /// Most starts of each group of targets that share joints (default 20).
    pub restarts: u32,
    /// Most LM iterations of one start (default 100).
    pub start_iter: u32,
    /// Nonzero: the root link's pose is six more variables (default 0).
    pub floating_base: u8,
    /// Keys every row's random starts (default 0).
    pub seed: u64,
    /// Nonzero: one-target chain groups by the chain solver (default 1).
    pub chain_groups: u8,
    /// Every target's position tolerance, robot units (default 1e-5).
    pub pos_tol: f64,
    /// Every target's rotation tolerance, rad (default 1e-4).
    pub rot_tol: f64,
}

/// The default options.
#[unsafe(no_mangle)]
pub extern "C" fn antik_target_options_default() -> AntikTargetOptions {
    let d = TargetOptions::default();
    AntikTargetOptions {
        restarts: d.starts as u32,
        start_iter: d.iterations as u32,
        floating_base: d.floating_base as u8,
        seed: d.seed,
        chain_groups: d.chains as u8,
        pos_tol: 1e-5,
        rot_tol: 1e-4,
    }
}

fn tree_handle(tree: Tree) -> AntikTree {
    let names = tree
        .joint_names()
        .into_iter()
        .map(|n| CString::new(n.replace('\0', " ")).unwrap_or_default())
        .collect();
    AntikTree { tree, names }
}

/// A URDF file loaded whole (every movable joint, mimic joints following their
/// masters), or NULL.
///
/// # Safety
/// `path` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_tree_from_urdf(path: *const c_char) -> *mut AntikTree {
    handle(|| {
        // SAFETY: as the caller's.
        let path = unsafe { text(path, "path") }?;
        Ok(tree_handle(Tree::from_urdf(path)?))
    })
}

/// URDF text loaded whole, or NULL.
///
/// # Safety
/// `urdf` is a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_tree_from_urdf_string(urdf: *const c_char) -> *mut AntikTree {
    handle(|| {
        // SAFETY: as the caller's.
        let urdf = unsafe { text(urdf, "urdf") }?;
        Ok(tree_handle(Tree::from_urdf_str(urdf, "URDF string")?))
    })
}

/// Frees a tree (NULL is accepted).
///
/// # Safety
/// `tree` is NULL or a tree not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_tree_free(tree: *mut AntikTree) {
    if !tree.is_null() {
        // SAFETY: a handle from Box::into_raw, freed once.
        drop(unsafe { Box::from_raw(tree) });
    }
}

/// The tree's number of free joints (0 for NULL).
///
/// # Safety
/// `tree` is NULL or a live tree.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_tree_dof(tree: *const AntikTree) -> usize {
    // SAFETY: as the caller's.
    unsafe { tree.as_ref() }.map_or(0, |t| t.tree.dof())
}

/// The name of free joint `i` (the URDF's order: the columns of `q_out`), valid
/// while the tree lives; NULL past the last.
///
/// # Safety
/// `tree` is a live tree.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_tree_joint_name(tree: *const AntikTree, i: usize) -> *const c_char {
    // SAFETY: as the caller's.
    match unsafe { tree.as_ref() }.and_then(|t| t.names.get(i)) {
        Some(n) => n.as_ptr(),
        None => {
            remember(
                AntikCode::InvalidArgument,
                &format!("joint {i}: no such joint"),
            );
            std::ptr::null()
        }
    }
}

/// A solver of `n` targets on `tree`: `labels[k]` is a link (`"link@ref"`: its
/// pose in the frame of link `ref`), `whole_pose[k]` nonzero for a whole pose, 0
/// for a position; `options` NULL for the defaults. NULL on failure (a link the
/// tree lacks, a relative target whose two links are one, a link no joint moves:
/// the message names it). The solver keeps what it needs of the tree.
///
/// # Safety
/// `tree` is a live tree; `labels` holds `n` NUL-terminated strings and
/// `whole_pose` `n` values; `options` is NULL or readable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_target_solver_new(
    tree: *const AntikTree,
    labels: *const *const c_char,
    whole_pose: *const u8,
    n: usize,
    options: *const AntikTargetOptions,
) -> *mut AntikTargetSolver {
    handle(|| {
        // SAFETY: as the caller's.
        let (t, labels, whole) = unsafe {
            (
                borrow(tree, "tree")?,
                slice(labels, n, "labels")?,
                slice(whole_pose, n, "whole_pose")?,
            )
        };
        // SAFETY: NULL or readable, as the caller's.
        let o = unsafe { options.as_ref() }
            .copied()
            .unwrap_or_else(|| antik_target_options_default());
        let mut targets = Vec::with_capacity(n);
        for (k, (&l, &w)) in labels.iter().zip(whole).enumerate() {
            // SAFETY: each a NUL-terminated string, as the caller's.
            let label = unsafe { text(l, &format!("labels[{k}]")) }?;
            let (link, reference) = match label.split_once('@') {
                Some((a, r)) => (a, Some(r)),
                None => (label, None),
            };
            let mut x = if w != 0 {
                Target::pose(link)
            } else {
                Target::position(link)
            };
            x = x.tol(o.pos_tol, o.rot_tol);
            if let Some(r) = reference {
                x = x.relative_to(r);
            }
            targets.push(x);
        }
        let opts = TargetOptions {
            starts: o.restarts as usize,
            iterations: o.start_iter as usize,
            floating_base: o.floating_base != 0,
            seed: o.seed,
            chains: o.chain_groups != 0,
            ..TargetOptions::default()
        };
        Ok(AntikTargetSolver {
            solver: TargetSolver::new(&t.tree, &targets, &opts)?,
            dof: t.tree.dof(),
            targets: n,
        })
    })
}

/// Frees a target solver (NULL is accepted).
///
/// # Safety
/// `solver` is NULL or a solver not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn antik_target_solver_free(solver: *mut AntikTargetSolver) {
    if !solver.is_null() {
        // SAFETY: a handle from Box::into_raw, freed once.
        drop(unsafe { Box::from_raw(solver) });
    }
}

/// Solves `rows` rows of several targets: `poses` holds rows·targets·7 values (row
/// by row, a target's `x y z qw qx qy qz` in the solver's order; a position
/// target's rotation is ignored but must be a unit quaternion), `seeds`
/// rows·dof or NULL; row k is row `first_row + k` of the whole set (its random
/// starts depend on it, never on the batch). Writes `q_out` (rows·dof, the best
/// attempt where a row did not converge), `status_out` (rows, [`AntikStatus`]:
/// converged or no solution), and unless NULL `errors_out` (rows·targets·2: each
/// target's position and rotation errors) and `base_out` (rows·7: the root's pose,
/// identity unless the base floats). A pose that is not finite or not rigid fails
/// the call, naming its row and target.
///
/// # Safety
/// `solver` is a live solver; the arrays hold the values said (or are NULL where
/// allowed).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn antik_solve_targets(
    solver: *const AntikTargetSolver,
    poses: *const f64,
    rows: usize,
    seeds: *const f64,
    first_row: u64,
    q_out: *mut f64,
    status_out: *mut i32,
    errors_out: *mut f64,
    base_out: *mut f64,
) -> i32 {
    code(|| {
        // SAFETY: as the caller's.
        let s = unsafe { borrow(solver, "solver") }?;
        let too_large = || invalid("rows: too large");
        let (dof, nt) = (s.dof, s.targets);
        let width = nt.checked_mul(7).ok_or_else(too_large)?;
        let poses = unsafe {
            slice(
                poses,
                rows.checked_mul(width).ok_or_else(too_large)?,
                "poses",
            )
        }?;
        let seeds = if seeds.is_null() {
            None
        } else {
            let len = rows.checked_mul(dof).ok_or_else(too_large)?;
            Some(unsafe { slice(seeds, len, "seeds") }?)
        };
        let q_len = rows.checked_mul(dof).ok_or_else(too_large)?;
        let q_out = unsafe { slice_mut(q_out, q_len, "q_out") }?;
        let status_out = unsafe { slice_mut(status_out, rows, "status_out") }?;
        let mut errors_out = if errors_out.is_null() {
            None
        } else {
            let len = rows.checked_mul(nt * 2).ok_or_else(too_large)?;
            Some(unsafe { slice_mut(errors_out, len, "errors_out") }?)
        };
        let mut base_out = if base_out.is_null() {
            None
        } else {
            let len = rows.checked_mul(7).ok_or_else(too_large)?;
            Some(unsafe { slice_mut(base_out, len, "base_out") }?)
        };
        let labels = s.solver.labels();
        let mut targets = Vec::with_capacity(rows);
        for (r, row) in poses.chunks(width.max(1)).take(rows).enumerate() {
            let mut p = Vec::with_capacity(nt);
            for (t, v) in row.chunks(7).enumerate() {
                let a: [f64; 7] = v.try_into().expect("7 values");
                p.push(
                    antik::io::poses::target_from_quat(&a).map_err(|why| {
                        invalid(format!("row {r}, target `{}`: {why}", labels[t]))
                    })?,
                );
            }
            targets.push(p);
        }
        let seeds: Option<Vec<Vec<f64>>> =
            seeds.map(|v| v.chunks(dof.max(1)).map(<[f64]>::to_vec).collect());
        let outs = s
            .solver
            .solve_targets_at(first_row, &targets, seeds.as_deref())?;
        for (k, o) in outs.iter().enumerate() {
            q_out[k * dof..(k + 1) * dof].copy_from_slice(&o.x);
            status_out[k] = if o.converged {
                AntikStatus::Converged
            } else {
                AntikStatus::NoSolution
            } as i32;
            if let Some(e) = errors_out.as_deref_mut() {
                for (t, (p, r)) in o.errors.iter().enumerate() {
                    e[(k * nt + t) * 2] = *p;
                    e[(k * nt + t) * 2 + 1] = *r;
                }
            }
            if let Some(b) = base_out.as_deref_mut() {
                let [qw, qx, qy, qz] = o.base.to_quat();
                let t = o.base.t;
                b[k * 7..(k + 1) * 7].copy_from_slice(&[t[0], t[1], t[2], qw, qx, qy, qz]);
            }
        }
        Ok(())
    })
}
