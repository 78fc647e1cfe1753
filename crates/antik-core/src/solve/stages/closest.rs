//! Stage 7, `closest`: every solution takes, for a revolute joint whose range spans
//! more than 2π, the value nearest the reference (solutions are told apart modulo
//! 2π, so the one collected may be either); then the nearest is moved nearer while
//! it keeps meeting the tolerances (`toward` rounds of
//! [`crate::solve::lm::toward_in_place`]).

use crate::solve::lm::{euclidean, toward_in_place};
use crate::solve::options::{Prefer, Refine};
use crate::solve::prefer::wrap_toward;
use crate::solve::problem::Ctx;
use crate::solve::work::Work;
use rayon::prelude::*;

/// With `closest`: wraps and moves every pose's nearest solution.
pub fn run(ctx: &Ctx, work: &mut [Work]) {
    let opts = ctx.opts;
    if opts.prefer != Prefer::Closest {
        return;
    }
    let (chain, n) = (ctx.chain, ctx.n());
    let polish_toward = opts.toward > 0 && opts.refine == Refine::Lm;
    work.par_iter_mut().enumerate().for_each(|(p, w)| {
        let r = ctx.reference(p);
        for (x, _) in w.sols.iter_mut() {
            wrap_toward(chain, &mut x[..n], |_, _| None, r);
        }
        if !polish_toward {
            return;
        }
        let Some((x, st)) = w
            .sols
            .iter_mut()
            .min_by(|a, b| euclidean(&a.0[..n], r).total_cmp(&euclidean(&b.0[..n], r)))
        else {
            return;
        };
        let before = (*x, *st);
        if let Some(s) = toward_in_place(
            chain,
            ctx.target(p),
            &mut x[..n],
            r,
            &ctx.long_lm,
            opts.toward,
        ) {
            *st = s;
        }
        // The move towards the seed may not bring the solution into collision.
        if !ctx.free(&x[..n]) {
            (*x, *st) = before;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::MAX_VARS;
    use crate::solve::lm::LmStat;
    use crate::solve::stages::testing::{opts, panda, problems};

    #[test]
    fn the_nearest_solution_moves_nearer_the_seed_and_still_meets_the_pose() {
        // A Panda pose, solved at q; the seed is q moved along the self-motion's
        // general direction, so the nearest solution is not q itself.
        let chain = panda();
        let q = vec![0.2, 0.3, -0.1, -1.5, 0.2, 1.4, 0.5];
        let seed: Vec<f64> = q
            .iter()
            .enumerate()
            .map(|(k, v)| v + 0.15 * (k as f64 - 3.0) / 3.0)
            .collect();
        let ps = vec![
            problems(&chain, std::slice::from_ref(&q))[0]
                .clone()
                .seeded(&seed),
        ];
        let mut o = opts();
        o.prefer = Prefer::Closest;
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut x = [0.0; MAX_VARS];
        x[..7].copy_from_slice(&q);
        let exact = LmStat {
            collides: false,
            converged: true,
            pos_err: 0.0,
            rot_err: 0.0,
            iterations: 0,
        };
        let mut work = vec![Work::new()];
        work[0].sols.push((x, exact));
        run(&ctx, &mut work);
        let (y, st) = work[0].sols[0];
        assert!(st.converged);
        assert!(euclidean(&y[..7], &seed) < euclidean(&q, &seed) - 1e-3);
        let (pe, re, met) = o.tolerance().check(&chain.fk(&y[..7]), ctx.target(0));
        assert!(met, "{pe} {re}");
    }
}
