//! Batch IK as users need it: the colony (on any backend) proposes starting points
//! for every pose, the f64 Levenberg–Marquardt refinement takes them to the
//! tolerances, and each pose stops as soon as it has its solutions.

use crate::backend::Backend;
use crate::colony::walk::unpack_path;
use crate::colony::{Colony, ColonyParams, StopRule, Termination};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::refine::{LmOptions, Refined, refine};
use crate::robot::{FreeChain, JointKind};
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Local refinement after the colony.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Refine {
    /// The colony alone (solutions on its grid).
    None,
    /// Levenberg–Marquardt in f64 from the colony's best ants.
    Lm,
}

/// What `solve` does for every pose.
#[derive(Clone, Debug)]
pub struct SolveOptions {
    /// Colony parameters (its `max_iter` is the most colony iterations per pose).
    pub colony: ColonyParams,
    /// Position tolerance (robot units).
    pub pos_tol: f64,
    /// Rotation tolerance (rad).
    pub rot_tol: f64,
    /// Solutions wanted per pose.
    pub solutions: usize,
    /// Refinement.
    pub refine: Refine,
    /// Two solutions are the same when no joint differs by more than this (rad for
    /// revolute joints, compared modulo 2π; robot units for prismatic ones).
    pub distinct: f64,
    /// LM iterations per start.
    pub lm_iter: usize,
    /// LM restarts from random joint values at each refinement round.
    pub restarts: usize,
    /// With `solutions > 1`: stop a pose that has at least one solution after this many
    /// refinement rounds in a row without a new one.
    pub patience: usize,
    /// Seed.
    pub seed: u64,
    /// When set (for example by a Ctrl-C handler), solving stops at the next colony
    /// iteration with [`Error::Interrupted`].
    pub cancel: Option<Arc<AtomicBool>>,
}

impl SolveOptions {
    /// Defaults: a small fast colony (Gray range encoding, 32 ants, at most 128
    /// iterations) and LM from its best ants plus random restarts; 1e-5 and 1e-4 rad.
    pub fn new() -> Self {
        let colony = ColonyParams {
            preset: "solve".into(),
            ants: 32,
            rank: 4,
            max_iter: 128,
            ..ColonyParams::tuned()
        };
        SolveOptions {
            colony,
            pos_tol: 1e-5,
            rot_tol: 1e-4,
            solutions: 1,
            refine: Refine::Lm,
            distinct: 1e-3,
            lm_iter: 100,
            restarts: 4,
            patience: 3,
            seed: 1,
            cancel: None,
        }
    }

    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("pos-tol", self.pos_tol),
            ("rot-tol", self.rot_tol),
            ("distinct", self.distinct),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be a positive number"));
            }
        }
        if self.solutions == 0 || self.solutions > 64 {
            return Err(Error::param(
                "solutions",
                self.solutions,
                "must be in 1..=64",
            ));
        }
        self.colony.validate()
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// One returned solution.
#[derive(Clone, Debug)]
pub struct Solution {
    /// All joint values of the chain (fixed joints included).
    pub q: Vec<f64>,
    /// Position error.
    pub pos_err: f64,
    /// Rotation error.
    pub rot_err: f64,
    /// Whether it meets both tolerances.
    pub converged: bool,
}

/// The outcome of one pose.
#[derive(Clone, Debug)]
pub struct PoseOutcome {
    /// Best first; when nothing converged, the single best attempt.
    pub solutions: Vec<Solution>,
    /// Colony iterations used.
    pub iterations: usize,
    /// LM iterations spent over all starts.
    pub lm_iterations: usize,
}

impl PoseOutcome {
    /// Whether the best solution meets the tolerances.
    pub fn converged(&self) -> bool {
        self.solutions.first().is_some_and(|s| s.converged)
    }
}

/// Joint-space distance used to tell solutions apart.
pub fn joint_distance(chain: &FreeChain, a: &[f64], b: &[f64]) -> f64 {
    let tau = std::f64::consts::TAU;
    (0..a.len())
        .map(|k| {
            let d = a[k] - b[k];
            match chain.joint(k).kind {
                JointKind::Revolute => {
                    let w = d.rem_euclid(tau);
                    w.min(tau - w)
                }
                JointKind::Prismatic => d.abs(),
            }
        })
        .fold(0.0, f64::max)
}

#[derive(Default)]
struct Work {
    sols: Vec<Refined>,
    best: Option<Refined>,
    lm_iterations: usize,
    iterations: usize,
    /// Refinement rounds in a row that found no new solution.
    barren: usize,
    done: bool,
}

impl Work {
    /// Refines from `x0`; keeps the result as the best attempt if it is, and as a
    /// solution if it converged and is distinct from those found.
    fn try_start(
        &mut self,
        chain: &FreeChain,
        target: &Iso,
        x0: &[f64],
        lm: &LmOptions,
        opts: &SolveOptions,
    ) {
        let r = refine(chain, target, x0, lm);
        self.lm_iterations += r.iterations;
        if self
            .best
            .as_ref()
            .is_none_or(|b| score(&r, opts) < score(b, opts))
        {
            self.best = Some(r.clone());
        }
        if r.converged
            && self
                .sols
                .iter()
                .all(|q| joint_distance(chain, &q.x, &r.x) > opts.distinct)
        {
            self.sols.push(r);
        }
    }
}

fn score(r: &Refined, o: &SolveOptions) -> f64 {
    r.pos_err / o.pos_tol + r.rot_err / o.rot_tol
}

/// Bytes of memory a batch of `batch` poses needs, roughly (the colony's pheromone
/// and walk buffers, on the host and, for the GPU backend, again on the device).
pub fn estimate_batch_bytes(chain: &FreeChain, opts: &SolveOptions, batch: usize) -> u64 {
    let n = chain.n() as u64;
    let p = &opts.colony;
    let columns = p.d as u64 * n;
    let words = columns.div_ceil(8);
    let table = columns * crate::colony::walk::block(p.pheromone) as u64 * 4;
    let ants = p.ants as u64;
    let per_pose = 2 * (table + ants * (words * 4 + 8)) + 512 + opts.solutions as u64 * n * 16;
    per_pose.saturating_mul(batch as u64)
}

/// Solves every target; the result is in target order. Target k is keyed as row k
/// (see [`solve_rows`]).
pub fn solve_batch(
    chain: &FreeChain,
    targets: &[Iso],
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<Vec<PoseOutcome>> {
    let rows: Vec<u64> = (0..targets.len() as u64).collect();
    solve_rows(chain, targets, &rows, opts, backend)
}

/// Solves every target, target k being row `rows[k]` of the whole run: a pose's
/// random numbers depend on the seed and its row only, so its answer is the same
/// whatever batch it is solved in, on any number of threads.
pub fn solve_rows(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<Vec<PoseOutcome>> {
    opts.validate()?;
    if targets.is_empty() {
        return Ok(Vec::new());
    }
    let cancelled = || {
        opts.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    };
    let params = opts.colony.clone();
    let max_iter = params.max_iter;
    let stop = match opts.refine {
        Refine::None => StopRule {
            err_tol: Some((opts.pos_tol.min(opts.rot_tol)) as f32),
            stall: None,
        },
        Refine::Lm => StopRule::default(),
    };
    let mut colony =
        Colony::new(params, chain.clone(), targets.to_vec(), opts.seed, stop)?.with_rows(rows)?;
    colony.prepare(backend)?;
    let lm = LmOptions {
        max_iter: opts.lm_iter,
        pos_tol: opts.pos_tol,
        rot_tol: opts.rot_tol,
        ..LmOptions::default()
    };
    let mut work: Vec<Work> = (0..targets.len()).map(|_| Work::default()).collect();
    let m = colony.params().ants;
    let starts = (2 * opts.solutions).min(m);
    let mut next_refine = 1;
    let seed32 = crate::colony::rng::seed32(opts.seed);
    while !colony.done() {
        if cancelled() {
            return Err(Error::Interrupted);
        }
        colony.step(backend)?;
        let it = colony.iteration();
        if opts.refine == Refine::None || (it != next_refine && it < max_iter) {
            continue;
        }
        next_refine *= 2;
        let out = colony.last_walk();
        let words = colony.spec().words();
        let columns = colony.spec().columns();
        let codec = colony.codec();
        let slots = colony.last_active().to_vec();
        let fresh: Vec<(usize, Work)> = slots
            .par_iter()
            .enumerate()
            .filter(|(_, p)| !work[**p as usize].done)
            .map(|(s, &p)| {
                let p = p as usize;
                let target = &targets[p];
                let mut w = Work {
                    sols: work[p].sols.clone(),
                    best: work[p].best.clone(),
                    lm_iterations: work[p].lm_iterations,
                    barren: work[p].barren,
                    ..Work::default()
                };
                let found_before = w.sols.len();
                // This slot's ants, best F first; distinct paths only.
                let fs = &out.f[s * m..(s + 1) * m];
                let errs = &out.err[s * m..(s + 1) * m];
                let mut order: Vec<usize> = (0..m).collect();
                order.sort_by(|&a, &b| {
                    crate::colony::solver::rank_order(fs[a], errs[a], fs[b], errs[b])
                        .then(a.cmp(&b))
                });
                let mut tried: Vec<&[u32]> = Vec::new();
                for &a in &order {
                    if tried.len() >= starts || w.sols.len() >= opts.solutions {
                        break;
                    }
                    let path = &out.paths[(s * m + a) * words..(s * m + a + 1) * words];
                    if tried.contains(&path) {
                        continue;
                    }
                    tried.push(path);
                    let x0 = codec.decode(&unpack_path(path, columns));
                    w.try_start(chain, target, &x0, &lm, opts);
                }
                // Restarts from uniformly random in-limit joints, seeded by (seed, pose, iteration).
                for r in 0..opts.restarts {
                    if w.sols.len() >= opts.solutions {
                        break;
                    }
                    let mut h = crate::colony::rng::pcg_hash(crate::colony::rng::ant_key(
                        seed32,
                        crate::colony::rng::row_key(rows[p]),
                        it as u32,
                        0x8000_0000 | r as u32,
                    ));
                    let x0: Vec<f64> = (0..chain.n())
                        .map(|k| {
                            h = crate::colony::rng::pcg_hash(h);
                            let [lo, hi] = chain.joint(k).limits;
                            lo + (hi - lo) * (h as f64 / u32::MAX as f64)
                        })
                        .collect();
                    w.try_start(chain, target, &x0, &lm, opts);
                }
                w.barren = if w.sols.len() > found_before {
                    0
                } else {
                    w.barren + 1
                };
                // Done with all K, or with at least one and `patience` rounds in a row
                // without a new branch (the arm may have fewer than K).
                w.done = w.sols.len() >= opts.solutions
                    || (!w.sols.is_empty() && w.barren >= opts.patience);
                w.iterations = it;
                (p, w)
            })
            .collect();
        let mut finished = Vec::new();
        for (p, w) in fresh {
            if w.done {
                finished.push(p);
            }
            work[p] = w;
        }
        colony.finish_many(&finished, Termination::Converged);
    }
    let outcomes = work
        .into_iter()
        .enumerate()
        .map(|(p, mut w)| {
            let to_solution = |r: &Refined| {
                // Every returned row is inside the limits, converged or not.
                let mut x = r.x.clone();
                let inside = crate::refine::within_limits(chain, &x);
                let (pos_err, rot_err) = if inside {
                    (r.pos_err, r.rot_err)
                } else {
                    crate::refine::clamp_to_limits(chain, &mut x);
                    let t = chain.fk(&x);
                    (
                        crate::problem::pos_err(&t, &targets[p]),
                        crate::problem::rot_err(&t, &targets[p]),
                    )
                };
                Solution {
                    q: chain.full_q(&x),
                    pos_err,
                    rot_err,
                    converged: r.converged && inside,
                }
            };
            if opts.refine == Refine::None {
                let mut b = colony.best(p);
                // The paper's encoding spans ±9.9999 whatever the limits: the
                // colony's best may lie outside them, and is returned clamped.
                crate::refine::clamp_to_limits(chain, &mut b.x);
                let t = chain.fk(&b.x);
                let (pe, re) = (
                    crate::problem::pos_err(&t, &targets[p]),
                    crate::problem::rot_err(&t, &targets[p]),
                );
                w.best = Some(Refined {
                    converged: pe <= opts.pos_tol && re <= opts.rot_tol,
                    x: b.x,
                    pos_err: pe,
                    rot_err: re,
                    iterations: 0,
                });
                w.iterations = colony.states()[p].iterations;
                if w.best.as_ref().is_some_and(|b| b.converged) {
                    w.sols = vec![w.best.clone().expect("set")];
                }
            }
            if w.iterations == 0 {
                w.iterations = colony.states()[p].iterations;
            }
            w.sols
                .sort_by(|a, b| score(a, opts).total_cmp(&score(b, opts)));
            w.sols.truncate(opts.solutions);
            let solutions = if w.sols.is_empty() {
                w.best.iter().map(to_solution).collect()
            } else {
                w.sols.iter().map(to_solution).collect()
            };
            PoseOutcome {
                solutions,
                iterations: w.iterations,
                lm_iterations: w.lm_iterations,
            }
        })
        .collect();
    Ok(outcomes)
}
