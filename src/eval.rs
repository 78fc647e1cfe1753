//! `antik eval`: random reachable poses (FK of uniformly random in-limit joint
//! vectors), solved, with success rate, error percentiles and throughput.

use crate::backend::Backend;
use crate::bench::random_targets;
use crate::error::Result;
use crate::robot::Chain;
use crate::solve::{SolveOptions, solve_batch};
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
    /// Mean LM iterations per pose (all starts).
    pub lm_iterations_mean: f64,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Poses per second.
    pub poses_per_s: f64,
    /// Mean distinct solutions per pose (with `--solutions K`).
    pub solutions_mean: f64,
}

/// Solves `n` random reachable poses of `chain` (seeded) and reports.
pub fn eval(
    chain: &Chain,
    n: usize,
    seed: u64,
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<EvalReport> {
    let targets = random_targets(chain, n, seed);
    let free = chain.reduce(&[])?;
    let t0 = Instant::now();
    let out = solve_batch(&free, &targets, opts, backend)?;
    let secs = t0.elapsed().as_secs_f64();
    let ok = out
        .iter()
        .filter(|o| o.converged() && o.solutions.iter().all(|s| chain.within_limits(&s.q)))
        .count();
    let mut pe: Vec<f64> = out.iter().map(|o| o.solutions[0].pos_err).collect();
    let mut re: Vec<f64> = out.iter().map(|o| o.solutions[0].rot_err).collect();
    let mut it: Vec<f64> = out.iter().map(|o| o.iterations as f64).collect();
    Ok(EvalReport {
        robot: chain.name.clone(),
        backend: backend.info().to_string(),
        poses: n,
        success: ok as f64 / n.max(1) as f64,
        pos_tol: opts.pos_tol,
        rot_tol: opts.rot_tol,
        pos_err: percentiles(&mut pe),
        rot_err: percentiles(&mut re),
        iterations: percentiles(&mut it),
        lm_iterations_mean: out.iter().map(|o| o.lm_iterations as f64).sum::<f64>()
            / n.max(1) as f64,
        seconds: secs,
        poses_per_s: n as f64 / secs,
        solutions_mean: out
            .iter()
            .map(|o| o.solutions.iter().filter(|s| s.converged).count() as f64)
            .sum::<f64>()
            / n.max(1) as f64,
    })
}
