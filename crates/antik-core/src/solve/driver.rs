//! The driver: runs the stages of [`super::stages`] over a batch of poses, round by
//! round, until every pose is done (argmin's executor: the stages yield, the driver
//! decides).

use super::branches;
use super::options::Refine;
use super::problem::{Ctx, Problem};
use super::stages::{choose, closest, final_polish, learn, polish, pure, seeded};
use super::work::Work;
use super::{PoseOutcome, SolveOptions, SolveTime};
use crate::error::{Error, Result};
use crate::kernel::Kernel;
use crate::robot::FreeChain;
use std::sync::atomic::AtomicU64;
use std::time::{Duration, Instant};

/// Solves every pose of `problems`; outcomes in their order, with where the time went
/// (the collision model's calls too, summed over threads, when `clock` is given).
pub fn solve(
    chain: &FreeChain,
    problems: &[Problem],
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
    clock: Option<&AtomicU64>,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    opts.validate()?;
    if problems.is_empty() {
        return Ok((Vec::new(), SolveTime::default()));
    }
    let mut ctx = Ctx::new(chain, problems, opts)?;
    if let Some(c) = ctx.clear.as_mut() {
        c.clock = clock;
    }
    if branches::applies(chain, opts) {
        return enumerate(&ctx);
    }
    let mut colony = ctx.colony()?;
    colony.prepare(backend)?;
    let mut work = vec![Work::new(); problems.len()];
    // The host's time: the seeds, the polish rounds, the final stages.
    let mut polish = Duration::ZERO;
    let mut timed = |f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        f();
        polish += t0.elapsed();
    };
    if opts.refine == Refine::Lm && problems.iter().any(|p| p.seed.is_some()) {
        timed(&mut || {
            seeded::start(&ctx, &mut work);
            seeded::steer(&ctx, &work, &mut colony);
        });
    }
    while !colony.done() {
        if ctx.cancelled() {
            return Err(Error::Interrupted);
        }
        let started = Instant::now();
        colony.walk_rank(backend)?;
        if opts.refine == Refine::None {
            colony.learn(false);
            continue;
        }
        timed(&mut || {
            let finished = polish::round(&ctx, &colony, &mut work, started);
            learn::learn(&ctx, &mut colony, &work, &finished);
        });
    }
    timed(&mut || final_polish::run(&ctx, &mut work));
    if opts.refine == Refine::None {
        pure::answers(&ctx, &colony, &mut work);
    }
    timed(&mut || closest::run(&ctx, &mut work));
    let time = SolveTime {
        colony: colony.time(),
        polish,
        ..SolveTime::default()
    };
    Ok((choose::outcomes(&ctx, &colony, work), time))
}

/// Every branch of every pose by the enumeration ([`branches`]), the poses in
/// parallel; the colony is not run.
fn enumerate(ctx: &Ctx) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    use rayon::prelude::*;
    let t0 = Instant::now();
    let structure = ctx
        .structure
        .clone()
        .unwrap_or_else(|| branches::Structure::of(ctx.chain));
    let e = branches::Enumerate::new(ctx.chain, &structure, ctx.opts);
    let mut work: Vec<Work> = ctx
        .problems
        .par_iter()
        .map(|p| {
            if ctx.cancelled() {
                return Work::new();
            }
            branches::work(&e, &p.target, p.seed.as_ref(), p.row, ctx.opts)
        })
        .collect();
    if ctx.cancelled() {
        return Err(Error::Interrupted);
    }
    final_polish::run(ctx, &mut work);
    closest::run(ctx, &mut work);
    let out = work
        .into_iter()
        .enumerate()
        .map(|(p, w)| choose::outcome(ctx, p, w))
        .collect();
    let time = SolveTime {
        polish: t0.elapsed(),
        ..SolveTime::default()
    };
    Ok((out, time))
}
