//! Cartesian paths planned whole ([`plan`]): the rungs of a ladder graph (each
//! waypoint's solutions with their 2π copies, at each sampled angle about a free
//! tool axis), the dynamic program of [`crate::solve::ladder`] fed in chunks of
//! waypoints, and, where the rungs are samples of a self-motion, tracks (each
//! solution carried on to the next waypoint by a local solve) and a smoothing of
//! the chosen path along it. The planner asks a solver ([`PathSolver`]) for its
//! chain, its options and two kinds of solve; the front door's `Solver` answers.

mod options;
mod rungs;
mod smooth;

pub use options::{
    CLEARANCE_SCALE, FreeAxis, MAX_EDGE_CHECKS, MAX_SMOOTH, MAX_STATE_WEIGHT, PathOptions,
    StateCost,
};

use crate::error::{Error, Result};
use crate::robot::{FreeChain, JointKind};
use crate::solve::SolveOptions;
use crate::solve::ladder::{JumpCost, Ladder, LadderPlan};
use glam::DAffine3;
use rungs::{Base, Found, Kept, as_path, chosen, edge_free, rung_of};
use smooth::Smoother;

/// Waypoints solved at once: the memory of a plan is that of its back-pointers and
/// one chunk's solutions, whatever the path's length.
const CHUNK: usize = 512;

/// What the planner asks of a solver: its chain and options, whether its solves
/// take the branch search (every branch of a closed form: the rungs are then
/// whole, not samples), and two batch solves.
pub trait PathSolver: Sync {
    /// The reduced chain (fixed joints folded in).
    fn free_chain(&self) -> &FreeChain;
    /// The options it solves with (its tolerance, its collision model, the
    /// solutions wanted a pose).
    fn options(&self) -> &SolveOptions;
    /// Whether its solves take the branch search.
    fn branch_search(&self) -> bool;
    /// Per target, its converged solutions (all joints), best first.
    fn converged(&self, targets: &[DAffine3]) -> Result<Vec<Vec<Vec<f64>>>>;
    /// The greedy trajectory through `targets` (each pose seeded by the answer
    /// before, steps above `max_step` refused): per waypoint its first solution
    /// where it converged or changed branch, else `None`.
    fn trajectory(&self, targets: &[DAffine3], max_step: f64) -> Result<Vec<Option<Vec<f64>>>>;
}

/// A Cartesian path planned whole ([`plan`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PathPlan {
    /// Per waypoint, the chosen joints (all of them; `None`: no solution).
    pub q: Vec<Option<Vec<f64>>>,
    /// Per waypoint, with a free axis, the chosen angle about it.
    pub angle: Vec<Option<f64>>,
    /// Per waypoint, how many solutions its rung had.
    pub rungs: Vec<usize>,
    /// How many waypoints the smoothing moved (0 where it did not run).
    pub smoothed: usize,
    /// The plan's choice and totals: jumps, cost, state cost, segments, and per
    /// waypoint its step, jump flag and segment (`choice` indexes the rung a
    /// smoothed solution started from).
    pub plan: LadderPlan,
}

/// Plans `targets` (`None`: a waypoint that splits the path) as one Cartesian path
/// whole, with `solver`'s chain, options and solves, saying how far it is:
/// `progress(done, total)` after each chunk of waypoints whose rungs are built (the
/// smoothing after them is short). Errors name a bad option.
pub fn plan(
    solver: &dyn PathSolver,
    targets: &[Option<DAffine3>],
    opts: &PathOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<PathPlan> {
    let angles = opts.check(solver)?;
    if targets.is_empty() {
        return Err(Error::param("poses", 0, "no waypoints to plan"));
    }
    check_memory(solver, targets.len(), opts)?;
    let sampled = !solver.branch_search();
    let mut greedy = greedy_answers(solver, targets, opts, &angles, sampled)?;
    let chain = &solver.free_chain().chain;
    let model = solver.options().collision.as_deref();
    let edge = |p: &[f64], q: &[f64]| match (model, opts.edge_check) {
        (Some(m), Some(step)) => edge_free(m, chain, p, q, step),
        _ => true,
    };
    let every_step = model.is_none() || opts.edge_check.is_none();
    // First with the jumps' steps free (one pass a rung): the fewest jumps do
    // not depend on what a jump costs, and a plan without one is then the
    // least-cost plan either way. Only a plan that jumps is planned again with
    // its jumps' steps counted, from the rungs kept.
    let mut ladder = Ladder::new(opts.max_step, opts.cost.clone(), &edge)
        .starting_at(opts.start.clone())
        .free_jumps(true);
    let mut kept: Vec<Kept> = Vec::with_capacity(targets.len());
    let smoother = Smoother {
        solver,
        opts,
        targets,
        edge: &edge,
    };
    let mut tracks = Vec::new();
    for start in (0..targets.len()).step_by(CHUNK) {
        let end = (start + CHUNK).min(targets.len());
        let mut found = if sampled {
            smoother.tracked(start..end, &angles, &mut tracks)?
        } else {
            found(solver, &targets[start..end], opts, &angles)?
        };
        for (f, g) in found.iter_mut().zip(&mut greedy[start..end]) {
            f.extend(g.take());
        }
        for f in found {
            let b = rung_of(chain, &solver.free_chain().free, f);
            feed(solver, &mut ladder, &b, opts, every_step);
            kept.push(Kept::of(b));
        }
        progress(end, targets.len());
    }
    let mut choice = ladder.finish();
    let (mut q, mut angle) = chosen(&choice, &kept);
    let mut first = LadderPlan::of(
        choice.clone(),
        &as_path(&q),
        opts.max_step,
        &opts.cost,
        &edge,
    );
    if opts.jump_cost == JumpCost::Step && first.jumps > 0 {
        let mut exact =
            Ladder::new(opts.max_step, opts.cost.clone(), &edge).starting_at(opts.start.clone());
        for k in &kept {
            feed(solver, &mut exact, &k.bases(), opts, every_step);
        }
        choice = exact.finish();
        (q, angle) = chosen(&choice, &kept);
        first = LadderPlan::of(
            choice.clone(),
            &as_path(&q),
            opts.max_step,
            &opts.cost,
            &edge,
        );
    }
    let rungs = kept.iter().map(Kept::len).collect();
    drop(kept);
    let smoothed = if sampled && opts.smooth > 0 {
        smoother.smooth(&first, &mut q, &mut angle)
    } else {
        0
    };
    // The steps (and their edge checks) again only where the smoothing moved
    // a waypoint.
    let mut plan = if smoothed > 0 {
        LadderPlan::of(choice, &as_path(&q), opts.max_step, &opts.cost, &edge)
    } else {
        first
    };
    plan.state = q.iter().flatten().map(|q| opts.state.of(solver, q)).sum();
    Ok(PathPlan {
        q,
        angle,
        rungs,
        smoothed,
        plan,
    })
}

/// The memory (bytes) that planning `waypoints` waypoints with `opts` takes at
/// most, estimated before anything is allocated: per waypoint its rung's
/// back-pointers (4 bytes a solution and 2π copy), its kept solutions, its
/// answer and the plan's rows; a rung holds at most the solutions wanted at
/// every sampled angle (three times that where the rungs are samples: fresh
/// ones, tracks carried on, the greedy answer), each with every copy its
/// revolute joints' limits allow. Saturates instead of overflowing.
pub fn plan_bytes(solver: &dyn PathSolver, waypoints: usize, opts: &PathOptions) -> Result<u64> {
    let angles = opts.check(solver)?.len() as u64;
    let free = solver.free_chain();
    let dof = free.chain.joints.len() as u64;
    let k = solver.options().solutions.max(1) as u64;
    // A closed form's branches: at most 16 a pose (a 6R arm's count).
    let bases = if solver.branch_search() {
        k.min(16) * angles
    } else {
        3 * k * angles + 1
    };
    let (mut copies, mut values) = (1u64, 0u64);
    for &j in &free.free {
        let joint = &free.chain.joints[j];
        let [lo, hi] = joint.limits;
        // The whole turns of a value inside the limits (one more only where
        // the value sits exactly on a limit).
        let c = if joint.kind == JointKind::Revolute && (hi - lo).is_finite() {
            ((hi - lo) / std::f64::consts::TAU).ceil().clamp(1.0, 1e6) as u64
        } else {
            1
        };
        copies = copies.saturating_mul(c);
        values += c;
    }
    values += dof;
    let entries = bases.saturating_mul(copies);
    let rung = entries
        .saturating_mul(4)
        .saturating_add(bases.saturating_mul(values * 8 + dof * 2 + 24))
        .saturating_add(160);
    // The answer, the plan's rows, the greedy answer, the input's pose.
    let rows = 3 * (dof * 8 + 40) + 200;
    // The current chunk's rungs in full (solutions as vectors).
    let chunk = (CHUNK as u64)
        .saturating_mul(entries.min(1 << 20))
        .saturating_mul(dof * 8 + 32);
    Ok((waypoints as u64)
        .saturating_mul(rung.saturating_add(rows))
        .saturating_mul(3)
        .saturating_div(2)
        .saturating_add(chunk)
        .saturating_add(64 << 20))
}

/// Refuses a plan of `waypoints` whose estimated memory is above
/// `opts.max_memory`.
fn check_memory(solver: &dyn PathSolver, waypoints: usize, opts: &PathOptions) -> Result<()> {
    let need = plan_bytes(solver, waypoints, opts)?;
    if need > opts.max_memory {
        return Err(Error::param(
            "max_memory",
            format!("{} MiB", opts.max_memory >> 20),
            format!(
                "planning {waypoints} waypoints takes up to {} MiB (every solution of every waypoint is kept until the plan is walked back); plan the path in parts, or allow more",
                need.div_ceil(1 << 20)
            ),
        ));
    }
    Ok(())
}

/// Pushes a waypoint's rung (its distinct solutions `b`, each with its copies
/// and state cost) into `ladder`: joint by joint over the copies where every
/// step may be taken (no edge check), otherwise over every copy, edges checked.
fn feed(
    solver: &dyn PathSolver,
    ladder: &mut Ladder<'_>,
    b: &[Base],
    opts: &PathOptions,
    every_step: bool,
) {
    let entries = || {
        b.iter()
            .enumerate()
            .flat_map(|(i, base)| (0..base.copies()).map(move |c| (i, c)))
    };
    let state: Option<Vec<f64>> = (!opts.state.is_none()).then(|| {
        entries()
            .map(|(i, c)| opts.state.of(solver, &b[i].copy(c)))
            .collect()
    });
    if every_step {
        let rung = b.iter().map(|base| base.values.clone()).collect();
        ladder.push_turns(rung, state.as_deref());
    } else {
        let rung = entries().map(|(i, c)| b[i].copy(c));
        ladder.push(rung.collect(), state.as_deref());
    }
}

/// Per waypoint of `targets`, its converged solutions at every sampled angle.
pub(super) fn found(
    solver: &dyn PathSolver,
    targets: &[Option<DAffine3>],
    opts: &PathOptions,
    angles: &[f64],
) -> Result<Vec<Vec<Found>>> {
    let mut expanded = Vec::new();
    let mut owner = Vec::new();
    for (k, t) in targets.iter().enumerate() {
        let Some(t) = t else { continue };
        for a in angles {
            let turn = opts
                .free_axis
                .as_ref()
                .map_or(DAffine3::IDENTITY, |f| f.turn(*a));
            expanded.push(*t * turn);
            owner.push((k, opts.free_axis.as_ref().map(|_| *a)));
        }
    }
    let solved = solver.converged(&expanded)?;
    let mut found = vec![Vec::new(); targets.len()];
    for (qs, &(k, a)) in solved.into_iter().zip(&owner) {
        for q in qs {
            found[k].push((q, a));
        }
    }
    Ok(found)
}

/// Where the rungs are samples and angle 0 is sampled, per waypoint the greedy
/// trajectory's answer (at angle 0); otherwise none.
fn greedy_answers(
    solver: &dyn PathSolver,
    targets: &[Option<DAffine3>],
    opts: &PathOptions,
    angles: &[f64],
    sampled: bool,
) -> Result<Vec<Option<Found>>> {
    let mut out = vec![None; targets.len()];
    let Some(zero) = angles.iter().position(|a| *a == 0.0) else {
        return Ok(out);
    };
    if !sampled {
        return Ok(out);
    }
    let valid: Vec<(usize, DAffine3)> = targets
        .iter()
        .enumerate()
        .filter_map(|(k, t)| t.map(|t| (k, t)))
        .collect();
    let ts: Vec<DAffine3> = valid.iter().map(|v| v.1).collect();
    let angle = opts.free_axis.as_ref().map(|_| angles[zero]);
    for ((k, _), q) in valid.iter().zip(solver.trajectory(&ts, opts.max_step)?) {
        out[*k] = q.map(|q| (q, angle));
    }
    Ok(out)
}
