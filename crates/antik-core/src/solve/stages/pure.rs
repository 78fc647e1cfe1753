//! Stage 6, the pure colony (no refinement, `Refine::None`): a pose's answer is the
//! colony's best-so-far point, clamped into the limits (the paper's encoding spans
//! ±9.9999 whatever the limits), checked against the tolerances.

use crate::colony::Colony;
use crate::robot::MAX_VARS;
use crate::solve::lm::LmStat;
use crate::solve::problem::Ctx;
use crate::solve::work::Work;

/// Sets every pose's answer from the colony's best.
pub fn answers(ctx: &Ctx, colony: &Colony, work: &mut [Work]) {
    let (chain, n, tol) = (ctx.chain, ctx.n(), ctx.opts.tolerance());
    for (p, w) in work.iter_mut().enumerate() {
        let b = colony.best(p);
        let mut x = [0.0f64; MAX_VARS];
        x[..n].copy_from_slice(&b.x);
        chain.clamp_to_limits(&mut x[..n]);
        let (pe, re, met) = tol.check(&chain.fk(&x[..n]), ctx.target(p));
        let st = LmStat {
            collides: false,
            converged: met,
            pos_err: pe,
            rot_err: re,
            iterations: 0,
        };
        w.best = Some((x, st));
        w.iterations = colony.states()[p].iterations;
        if st.converged {
            w.sols = vec![(x, st)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CpuBackend;
    use crate::solve::options::Refine;
    use crate::solve::stages::testing::{opts, problems, puma};

    #[test]
    fn the_colonys_best_is_the_answer_inside_the_limits() {
        let chain = puma();
        let ps = problems(&chain, &[vec![0.3, -0.5, 0.2, 0.1, 0.4, -0.2]]);
        let mut o = opts();
        o.refine = Refine::None;
        o.colony.local_steps = 0;
        o.colony.max_iter = 3;
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut colony = ctx.colony().unwrap();
        let mut backend = CpuBackend::new();
        colony.prepare(&mut backend).unwrap();
        while !colony.done() {
            colony.step(&mut backend).unwrap();
        }
        let mut work = vec![Work::new()];
        answers(&ctx, &colony, &mut work);
        let (x, st) = work[0].best.unwrap();
        assert!(chain.within_limits(&x[..6]));
        assert_eq!(work[0].iterations, 3);
        assert!(st.pos_err > 0.0 && st.pos_err.is_finite());
    }
}
