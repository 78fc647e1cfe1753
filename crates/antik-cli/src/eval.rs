//! `antik eval`: random reachable poses (FK of uniformly random in-limit joint
//! vectors), solved, with success rate, error percentiles and throughput.

use crate::bench::random_targets;
use crate::error::Result;
use crate::math::Iso;
use crate::robot::FreeChain;
use crate::solve::lm::{refine, refine_lm};
use crate::solve::{Outcome, SolveOptions, joint_distance};
use antik::{Pose, Solver};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Percentiles of a quantity.
#[derive(Clone, Debug, Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

fn percentiles(v: &mut [f64]) -> Percentiles {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| {
        if v.is_empty() {
            f64::NAN
        } else {
            v[((v.len() - 1) as f64 * q).round() as usize]
        }
    };
    Percentiles {
        p50: at(0.5),
        p95: at(0.95),
        p99: at(0.99),
        max: at(1.0),
    }
}

/// What `antik eval` reports for one backend.
#[derive(Clone, Debug, Serialize)]
pub struct EvalReport {
    /// Robot name.
    pub robot: String,
    /// Backend description.
    pub backend: String,
    /// Poses.
    pub poses: usize,
    /// Fraction that met both tolerances with every joint inside its limits.
    pub success: f64,
    /// Position tolerance.
    pub pos_tol: f64,
    /// Rotation tolerance.
    pub rot_tol: f64,
    /// Position error of the best solution.
    pub pos_err: Percentiles,
    /// Rotation error of the best solution.
    pub rot_err: Percentiles,
    /// Colony iterations per pose.
    pub iterations: Percentiles,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Poses per second.
    pub poses_per_s: f64,
    /// Mean distinct solutions per pose (with `--solutions K`).
    pub solutions_mean: f64,
}

/// `n` random reachable poses of the solver's robot (seeded), solved: the targets,
/// the outcomes and the seconds the solve took.
fn solve_random(solver: &Solver, n: usize, seed: u64) -> Result<(Vec<Iso>, Vec<Outcome>, f64)> {
    let targets = random_targets(&solver.free_chain().chain, n, seed);
    let poses: Vec<Pose> = (0..n)
        .map(|k| Pose::new(targets[k].into(), k as u64))
        .collect();
    let t0 = Instant::now();
    let out = solver.solve_poses(&poses)?;
    Ok((targets, out, t0.elapsed().as_secs_f64()))
}

/// Solves `n` random reachable poses of the solver's robot (seeded) and reports.
pub fn eval(solver: &Solver, n: usize, seed: u64) -> Result<EvalReport> {
    let (chain, opts) = (&solver.free_chain().chain, solver.options());
    let (_, out, secs) = solve_random(solver, n, seed)?;
    let ok = out
        .iter()
        .filter(|o| o.converged() && o.solutions.iter().all(|s| chain.within_limits(&s.q)))
        .count();
    let mut pe: Vec<f64> = out.iter().map(|o| o.solutions[0].pos_err).collect();
    let mut re: Vec<f64> = out.iter().map(|o| o.solutions[0].rot_err).collect();
    let mut it: Vec<f64> = out.iter().map(|o| o.iterations as f64).collect();
    Ok(EvalReport {
        robot: chain.name.clone(),
        backend: solver.backend_info().to_string(),
        poses: n,
        success: ok as f64 / n.max(1) as f64,
        pos_tol: opts.pos_tol,
        rot_tol: opts.rot_tol,
        pos_err: percentiles(&mut pe),
        rot_err: percentiles(&mut re),
        iterations: percentiles(&mut it),
        seconds: secs,
        poses_per_s: n as f64 / secs,
        solutions_mean: out
            .iter()
            .map(|o| o.solutions.iter().filter(|s| s.converged).count() as f64)
            .sum::<f64>()
            / n.max(1) as f64,
    })
}

/// Every distinct solution of `target` that `starts` f64 Levenberg–Marquardt runs from
/// uniformly random joints inside the limits reach (the reference of a recall
/// measurement: a dense multistart, independent of the colony). Solutions meet the
/// tolerances of `opts` inside the limits; two are one when no joint differs by more
/// than `opts.distinct` (revolute joints modulo 2π).
pub fn branches(
    chain: &FreeChain,
    target: &Iso,
    starts: usize,
    seed: u64,
    opts: &SolveOptions,
) -> Vec<Vec<f64>> {
    let lm = crate::solve::lm::reference_lm(opts);
    let mut found: Vec<Vec<f64>> = Vec::new();
    for x0 in crate::solve::lm::random_starts(chain, starts, seed) {
        let r = refine(chain, target, &x0, &lm);
        if !r.converged {
            continue;
        }
        // Polished to the floor, so that a branch is one point rather than its
        // tolerance tube (near a singularity the tube is wide); kept where the
        // polish stays inside the limits and meets the tolerances.
        let p = refine_lm(chain, target, &r.x, &crate::solve::exact_lm());
        let (pe, re, met) = lm.tol.check(&chain.fk(&p.x), target);
        let (x, pe, re) = if met && chain.within_limits(&p.x) {
            (p.x, pe, re)
        } else {
            let (pe, re, _) = lm.tol.check(&chain.fk(&r.x), target);
            (r.x, pe, re)
        };
        // The branch search's merge rule.
        let reach = crate::solve::merge_radius(pe, re, opts.distinct);
        if found.iter().all(|s| joint_distance(chain, s, &x) > reach) {
            found.push(x);
        }
    }
    found
}

/// Recall of a multi-solution solve against [`branches`].
#[derive(Clone, Debug, Serialize)]
pub struct RecallReport {
    /// Robot name.
    pub robot: String,
    /// Poses.
    pub poses: usize,
    /// Random f64 LM starts per pose of the reference search.
    pub starts: usize,
    /// Mean branches per pose: the union of the reference's and the solve's.
    pub known_mean: f64,
    /// Mean branches per pose among the converged solutions the solve returned.
    pub found_mean: f64,
    /// Share of the known branches the solve returned.
    pub recall: f64,
    /// Mean branches per pose the solve found and the reference search missed.
    pub beyond_reference_mean: f64,
    /// Seconds of the solve (the reference search not included).
    pub seconds: f64,
    /// Poses per second of the solve.
    pub poses_per_s: f64,
    /// Most branches of one pose.
    pub most: usize,
}

/// Joint distance within which two solutions are one branch in [`recall`] (both
/// sides' solutions polished to the floor first, the reference's by [`branches`]).
pub const BRANCH: f64 = 0.01;

/// Groups solutions into branches: each joins the first earlier one within [`BRANCH`].
fn branch_set<'a>(chain: &FreeChain, sols: impl Iterator<Item = &'a [f64]>) -> Vec<&'a [f64]> {
    let mut set: Vec<&[f64]> = Vec::new();
    for s in sols {
        if set.iter().all(|b| joint_distance(chain, b, s) > BRANCH) {
            set.push(s);
        }
    }
    set
}

/// Solves `n` random reachable poses of the solver's robot for many solutions
/// (typically every solution, [`antik::SolverBuilder::all_solutions`]) and measures the recall of the
/// branches against a dense multistart of `starts` f64 LM runs a pose: the
/// solutions of both are grouped into branches ([`BRANCH`]), and a known branch
/// counts as returned when a returned solution lies within [`BRANCH`] of it.
pub fn recall(solver: &Solver, n: usize, seed: u64, starts: usize) -> Result<RecallReport> {
    let (free, opts) = (solver.free_chain(), solver.options());
    let chain = &free.chain;
    let (targets, out, secs) = solve_random(solver, n, seed)?;
    let reference: Vec<Vec<Vec<f64>>> = targets
        .par_iter()
        .enumerate()
        .map(|(p, t)| branches(free, t, starts, seed ^ ((p as u64 + 1) * 0x9E37_79B9), opts))
        .collect();
    let (mut known, mut hit, mut found, mut beyond, mut most) = (0usize, 0usize, 0usize, 0, 0);
    for (o, refs) in out.iter().zip(&reference) {
        // The free joints of each solution (the reference's are free joints).
        let sols: Vec<Vec<f64>> = o
            .solutions
            .iter()
            .filter(|s| s.converged)
            .map(|s| free.free_of(&s.q))
            .collect();
        let got = branch_set(free, sols.iter().map(|v| &v[..]));
        found += got.len();
        let matched =
            |a: &[f64], set: &[&[f64]]| set.iter().any(|b| joint_distance(free, a, b) <= BRANCH);
        let refs = branch_set(free, refs.iter().map(|v| &v[..]));
        let extra = got.iter().filter(|g| !matched(g, &refs)).count();
        beyond += extra;
        let k = refs.len() + extra;
        known += k;
        most = most.max(k);
        hit += refs.iter().filter(|r| matched(r, &got)).count() + extra;
    }
    let per = |v: usize| v as f64 / n.max(1) as f64;
    Ok(RecallReport {
        robot: chain.name.clone(),
        poses: n,
        starts,
        known_mean: per(known),
        found_mean: per(found),
        recall: hit as f64 / known.max(1) as f64,
        beyond_reference_mean: per(beyond),
        seconds: secs,
        poses_per_s: n as f64 / secs,
        most,
    })
}
