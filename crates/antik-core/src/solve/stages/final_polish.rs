//! Stage 5, the final polish: a pose left without a solution (unreachable, or not
//! found within the budget) has its best attempt polished to the end (up to
//! `final_iter` f64 LM iterations), so that a best approximation is a local
//! optimum rather than wherever the short per-iteration polish stopped.

use crate::solve::lm::LmOptions;
use crate::solve::options::Refine;
use crate::solve::problem::Ctx;
use crate::solve::work::Work;
use rayon::prelude::*;

/// Polishes the best attempt of every pose without a solution.
pub fn run(ctx: &Ctx, work: &mut [Work]) {
    let opts = ctx.opts;
    if opts.refine != Refine::Lm || opts.final_iter == 0 {
        return;
    }
    let lm = LmOptions {
        max_iter: opts.final_iter,
        ..ctx.lm
    };
    let n = ctx.n();
    work.par_iter_mut().enumerate().for_each(|(p, w)| {
        if !w.sols.is_empty() {
            return;
        }
        if let Some((mut x, _)) = w.best {
            let st = ctx.refine(p, &mut x[..n], &lm);
            w.consider(ctx.chain, &x, st, opts);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::MAX_VARS;
    use crate::solve::lm::LmStat;
    use crate::solve::stages::testing::{opts, problems, puma};

    #[test]
    fn a_best_attempt_is_polished_to_a_solution_where_one_is_near() {
        let chain = puma();
        let q = vec![0.3, -0.5, 0.2, 0.1, 0.4, -0.2];
        let ps = problems(&chain, std::slice::from_ref(&q));
        let o = opts();
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut w = Work::new();
        let mut x = [0.0; MAX_VARS];
        for k in 0..6 {
            x[k] = q[k] + 0.2;
        }
        let far = LmStat {
            collides: false,
            converged: false,
            pos_err: 1.0,
            rot_err: 1.0,
            iterations: 0,
        };
        w.best = Some((x, far));
        let mut work = vec![w];
        run(&ctx, &mut work);
        assert_eq!(
            work[0].sols.len(),
            1,
            "the 3-iteration polish would not have"
        );
        assert!(work[0].best.unwrap().1.converged);
    }
}
