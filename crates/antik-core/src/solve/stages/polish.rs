//! Stage 3, the polish of a colony round: for every pose the colony walked, its
//! refined ants in the order of the LM's objective (the squared 6-vector error),
//! the `polish`·K best distinct ones (not near one tried this round or a solution)
//! polished by `lm_iter` f64 LM iterations; then the branch hops from the new
//! solutions ([`super::hops`]), the patience ([`super::patience`]) and the budget
//! ([`super::budget`]).

use super::{budget, hops, patience};
use crate::colony::Colony;
use crate::robot::MAX_VARS;
use crate::solve::options::{MAX_TRIED, Prefer};
use crate::solve::problem::Ctx;
use crate::solve::work::{Work, joint_distance_1, joint_within};
use rayon::prelude::*;
use std::time::Instant;

/// Scratch of one rayon task: the ants tried this round, the candidates in order.
type Scratch = ([u16; MAX_TRIED], [(f32, u16); MAX_TRIED]);

/// The round's polish of every pose of the last walk (its iteration started at
/// `started`, for the budget); returns the poses that are done.
pub fn round(ctx: &Ctx, colony: &Colony, work: &mut [Work], started: Instant) -> Vec<usize> {
    let it = colony.iteration();
    let opts = ctx.opts;
    let mut slots = pair(colony.last_active(), work);
    // Scratch buffers made once per rayon task, not zeroed per pose.
    let scratch = || -> Scratch { ([0u16; MAX_TRIED], [(0.0f32, 0u16); MAX_TRIED]) };
    slots
        .par_iter_mut()
        .with_min_len(8)
        .for_each_init(scratch, |(tried, order), (s, p, w)| {
            let (found_before, colliding_before) = (w.sols.len(), w.colliding.len());
            candidates(ctx, colony, *s, *p, w, tried, order);
            // With a collision model the hops also look for a clear branch.
            let clear_wanted = ctx.clear.is_some() && w.sols.len() < ctx.want;
            if opts.hops && (opts.solutions > 1 || opts.prefer == Prefer::Closest || clear_wanted) {
                let refine = |x: &mut [f64]| ctx.refine(*p, x, &ctx.long_lm);
                let from = (found_before, colliding_before);
                hops::hop(ctx.chain, w, from, ctx.want, &refine, opts);
            }
            patience::update(ctx, w, found_before, it);
        });
    if let Some(b) = opts.budget {
        budget::charge(
            slots.iter_mut().map(|(_, _, w)| &mut **w),
            started.elapsed(),
            b,
        );
    }
    slots
        .iter()
        .filter(|(_, _, w)| w.done)
        .map(|(_, p, _)| *p)
        .collect()
}

/// Pairs each slot of the last walk with its pose's work (slots are in pose order).
fn pair<'w>(active: &[u32], work: &'w mut [Work]) -> Vec<(usize, usize, &'w mut Work)> {
    let mut slots = Vec::with_capacity(active.len());
    let mut all = work.iter_mut().enumerate();
    for (s, &p) in active.iter().enumerate() {
        let (_, w) = all
            .by_ref()
            .find(|(i, _)| *i == p as usize)
            .expect("active problems are sorted");
        slots.push((s, p as usize, w));
    }
    slots
}

/// Polishes slot `s`'s (pose `p`'s) best distinct candidates into `w`.
fn candidates(
    ctx: &Ctx,
    colony: &Colony,
    s: usize,
    p: usize,
    w: &mut Work,
    tried: &mut [u16; MAX_TRIED],
    order: &mut [(f32, u16); MAX_TRIED],
) {
    let (chain, opts, n) = (ctx.chain, ctx.opts, ctx.n());
    // The ants polished this round, by index (`tried[..count]`).
    let mut count = 0;
    // The candidates in the order of the LM's objective (the squared 6-vector error
    // of the ant's point), at most MAX_TRIED of them, by insertion into a fixed
    // buffer (`order[..len]`).
    let mut len = 0;
    for c in colony.candidates(s) {
        let key = c.score.pos * c.score.pos + c.score.rot * c.score.rot;
        let key = if key >= 0.0 { key } else { f32::INFINITY };
        if len == MAX_TRIED && key >= order[len - 1].0 {
            continue;
        }
        let mut i = len.min(MAX_TRIED - 1);
        while i > 0 && order[i - 1].0 > key {
            order[i] = order[i - 1];
            i -= 1;
        }
        order[i] = (key, c.ant as u16);
        len = (len + 1).min(MAX_TRIED);
    }
    for &(_, ant) in &order[..len] {
        let c = colony.candidate(s, ant as usize);
        if count >= ctx.per_round || w.sols.len() >= ctx.want {
            break;
        }
        let mut x = [0.0f64; MAX_VARS];
        for k in 0..n {
            x[k] = c.x[k] as f64;
        }
        // Distinct candidates only: not near one tried this round or a solution.
        if tried[..count].iter().any(|&t| {
            let tx = colony.ant_x(s, t as usize);
            (0..n).all(|k| joint_distance_1(chain, k, tx[k] as f64, x[k]) <= opts.distinct)
        }) || w
            .sols
            .iter()
            .any(|q| joint_within(chain, &q.0[..n], &x[..n], opts.distinct))
        {
            continue;
        }
        tried[count] = c.ant as u16;
        count += 1;
        let st = ctx.refine(p, &mut x[..n], &ctx.lm);
        w.consider(chain, &x, st, opts);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CpuBackend;
    use crate::solve::stages::testing::{opts, problems, puma};

    #[test]
    fn a_round_polishes_the_walked_poses_and_says_which_are_done() {
        let chain = puma();
        let qs = vec![
            vec![0.3, -0.5, 0.2, 0.1, 0.4, -0.2],
            vec![-1.0, 0.4, -0.6, 1.2, -0.8, 0.3],
        ];
        let ps = problems(&chain, &qs);
        let o = opts();
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut colony = ctx.colony().unwrap();
        let mut backend = CpuBackend::new();
        colony.prepare(&mut backend).unwrap();
        colony.walk_rank(&mut backend).unwrap();
        let mut work = vec![Work::new(); 2];
        let done = round(&ctx, &colony, &mut work, Instant::now());
        // Reachable poses are solved at the first round (the README's p50 of one
        // iteration), each with one solution meeting the tolerances.
        assert_eq!(done, vec![0, 1]);
        for w in &work {
            assert_eq!(w.sols.len(), 1);
            assert!(w.sols[0].1.converged && w.iterations == 1);
        }
    }
}
