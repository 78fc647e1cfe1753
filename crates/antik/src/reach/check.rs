//! A map checked against computations outside the colony (`antik reach --check`).

use super::ReachMap;
use super::bound::Check;
use crate::api::Solver;
use crate::math::Iso;
use crate::robot::FreeChain;
use crate::solve::SolveOptions;
use crate::solve::lm::{Clear, lm_clear_in_place, refine};
use rayon::prelude::*;

/// What [`reach_check`] found: a map checked against computations outside the colony.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReachCheck {
    /// Reached queries whose kept solution was checked (needs the map's `q`).
    pub reached_checked: usize,
    /// Of those, confirmed: FK of the solution within the tolerances of the query's
    /// pose, every joint inside its limits, collision-free with a collision model.
    pub reached_confirmed: usize,
    /// Whether the map keeps its solutions (without them no reached query is
    /// checked).
    pub solutions_kept: bool,
    /// Unreached, not rejected queries in boundary voxels (0 < index < 1) checked.
    pub boundary_checked: usize,
    /// Of those, solved by the dense multistart: the map's misses.
    pub boundary_solved: usize,
    /// Rejected queries checked (any voxel).
    pub rejected_checked: usize,
    /// Of those, solved by the dense multistart (must be 0: rejection is sound).
    pub rejected_solved: usize,
    /// Random f64 LM starts a query of the multistart.
    pub starts: usize,
    /// Whether the multistart kept clear of the solver's collision model.
    pub collision: bool,
}

/// Checks a reachability map against computations outside the colony, with the
/// map's own tolerances, limits and collision model (the solver's): up to
/// `samples` reached queries (their kept solution inside the limits, meeting the
/// target, collision-free; none are checked when the map keeps no solutions), up
/// to `samples` unreached queries of boundary voxels and up to `samples` rejected
/// queries (a dense multistart of `starts` random f64 LM runs each, which with a
/// collision model slides a colliding solution out of collision), chosen at random
/// by `seed`.
pub fn reach_check(
    solver: &Solver,
    map: &ReachMap,
    samples: usize,
    starts: usize,
    seed: u64,
) -> ReachCheck {
    let check = Check::of(solver);
    let opts = solver.options();
    let free = &check.free;
    let mut rng = crate::math::SplitMix64(seed);
    let mut pick = |pred: &dyn Fn(usize) -> bool| -> Vec<usize> {
        let mut all: Vec<usize> = (0..map.queries()).filter(|&i| pred(i)).collect();
        // A partial Fisher–Yates shuffle: the first `samples` at random.
        let k = samples.min(all.len());
        for j in 0..k {
            let last = all.len() - 1;
            let r = j + (rng.f64() * (all.len() - j) as f64) as usize;
            all.swap(j, r.min(last));
        }
        all.truncate(k);
        all
    };
    let no = map.orientations.len();
    let reached = match &map.q {
        Some(_) => pick(&|i| map.reached[i]),
        None => Vec::new(),
    };
    let boundary = pick(&|i| {
        let ix = map.index[i / no];
        !map.reached[i] && !map.rejected[i] && ix > 0.0 && ix < 1.0
    });
    let rejected = pick(&|i| map.rejected[i]);
    let confirmed = reached
        .iter()
        .filter(|&&i| {
            let q = &map.q.as_ref().expect("picked with q")[i * map.dof..(i + 1) * map.dof];
            check.solution(map, i, q).is_ok()
        })
        .count();
    let clear = opts.collision.as_deref().map(|model| Clear {
        model,
        margin: opts.margin,
        clock: None,
    });
    let solved = |set: &[usize]| {
        set.par_iter()
            .filter(|&&i| {
                solvable(
                    free,
                    &map.target(i),
                    starts,
                    seed ^ (i as u64 + 1),
                    opts,
                    clear.as_ref(),
                )
            })
            .count()
    };
    ReachCheck {
        reached_checked: reached.len(),
        reached_confirmed: confirmed,
        solutions_kept: map.q.is_some(),
        boundary_checked: boundary.len(),
        boundary_solved: solved(&boundary),
        rejected_checked: rejected.len(),
        rejected_solved: solved(&rejected),
        starts,
        collision: clear.is_some(),
    }
}

/// Whether one of `starts` f64 Levenberg–Marquardt runs from random joints inside
/// the limits meets `target` within the tolerances of `opts`, inside the limits,
/// and with a collision model (`clear`) collision-free: a run that met the target
/// in collision continues with the collision rows ([`lm_clear_in_place`]).
fn solvable(
    chain: &FreeChain,
    target: &Iso,
    starts: usize,
    seed: u64,
    opts: &SolveOptions,
    clear: Option<&Clear>,
) -> bool {
    let lm = crate::solve::lm::reference_lm(opts);
    crate::solve::lm::random_starts(chain, starts, seed).any(|x0| {
        let r = refine(chain, target, &x0, &lm);
        let inside = |x: &[f64]| lm.tol.check(&chain.fk(x), target).2 && chain.within_limits(x);
        match clear {
            None => r.converged && inside(&r.x),
            Some(c) => {
                if r.converged && inside(&r.x) && c.free(chain, &r.x) {
                    return true;
                }
                let mut x = if r.converged { r.x } else { x0 };
                let st = lm_clear_in_place(chain, target, &mut x, &lm, c);
                st.converged && inside(&x) && c.free(chain, &x)
            }
        }
    })
}
