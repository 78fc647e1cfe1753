//! Stage 1, seeded starts: every seed is its pose's first start, up to `seed_iter`
//! f64 LM iterations inside the limits. A seed that converges is a solution (with
//! `closest` the pose is done, after a second start mirrored through the seed:
//! near an elbow singularity the LM from the seed sometimes lands on the farther of
//! two close branches); a seed that does not converge draws the pose's pheromone
//! towards its digits ([`steer`]).

use crate::colony::{Colony, Termination};
use crate::robot::MAX_VARS;
use crate::solve::options::Prefer;
use crate::solve::problem::Ctx;
use crate::solve::work::Work;
use rayon::prelude::*;

/// Runs every pose's seed; marks done the poses that have what they want.
pub fn start(ctx: &Ctx, work: &mut [Work]) {
    let (chain, opts, n) = (ctx.chain, ctx.opts, ctx.n());
    work.par_iter_mut().enumerate().for_each(|(p, w)| {
        let Some(s) = ctx.seed(p) else { return };
        let mut x = [0.0f64; MAX_VARS];
        x[..n].copy_from_slice(s);
        let st = ctx.refine(p, &mut x[..n], &ctx.long_lm);
        w.consider(chain, &x, st, opts);
        let closest = st.converged && opts.prefer == Prefer::Closest;
        if closest && opts.toward > 0 {
            // The solution mirrored through the seed: a second start on the seed's
            // other side.
            let mut y = [0.0f64; MAX_VARS];
            for k in 0..n {
                y[k] = 2.0 * s[k] - x[k];
            }
            let st = ctx.refine(p, &mut y[..n], &ctx.long_lm);
            w.consider(chain, &y, st, opts);
        }
        w.done = w.sols.len() >= ctx.want || closest;
    });
}

/// Stops the colony of the poses the seeds finished, and biases the pheromone of
/// the others towards their seed (see [`crate::solve::SolveOptions::seed_focus`]).
pub fn steer(ctx: &Ctx, work: &[Work], colony: &mut Colony) {
    let finished: Vec<usize> = (0..work.len()).filter(|&p| work[p].done).collect();
    colony.finish_many(&finished, Termination::Converged);
    for (p, w) in work.iter().enumerate() {
        if let (false, Some(s)) = (w.done, ctx.seed(p)) {
            colony.attract(p, s, ctx.opts.seed_focus as f32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::stages::testing::{opts, problems, puma};

    #[test]
    fn a_seed_near_a_solution_converges_and_a_far_one_does_not() {
        let chain = puma();
        let q = vec![0.3, -0.5, 0.2, 0.1, 0.4, -0.2];
        let mut ps = problems(&chain, &[q.clone(), q.clone(), q.clone()]);
        let near: Vec<f64> = q.iter().map(|v| v + 0.05).collect();
        ps[0] = ps[0].clone().seeded(&near);
        ps[1] = ps[1].clone().seeded(&[2.5, 1.0, -2.0, 2.5, -1.5, 2.5]);
        let o = opts();
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut work = vec![Work::new(); 3];
        start(&ctx, &mut work);
        assert!(work[0].done && work[0].sols.len() == 1, "{:?}", work[0]);
        let x = &work[0].sols[0].0[..6];
        assert!(x.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6));
        // A seed far away spends its iterations and is kept as the best attempt.
        assert!(work[1].best.is_some());
        // No seed, no start.
        assert!(work[2].best.is_none() && !work[2].done);
    }

    #[test]
    fn closest_mirrors_a_converged_seed() {
        let chain = puma();
        let q = vec![0.3, -0.5, 0.2, 0.1, 0.4, -0.2];
        let ps = vec![
            problems(&chain, std::slice::from_ref(&q))[0]
                .clone()
                .seeded(&q),
        ];
        let mut o = opts();
        o.prefer = Prefer::Closest;
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut work = vec![Work::new()];
        start(&ctx, &mut work);
        assert!(work[0].done);
        // The seed and its mirror are the same point: one solution, two starts.
        assert_eq!(work[0].sols.len(), 1);
    }
}
