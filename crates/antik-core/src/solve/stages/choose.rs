//! Stage 8, choice and ranking: a pose's solutions ordered by the preference
//! (smaller key first, ties by the tolerance-scaled error), the first `solutions` of
//! them kept, or the best attempt when none converged; every returned row inside
//! the limits (a last check clamps any that would not be, and then reports the
//! errors of the clamped joints).

use crate::colony::Colony;
use crate::robot::MAX_VARS;
use crate::solve::PoseOutcome;
use crate::solve::lm::{LmStat, euclidean};
use crate::solve::options::Prefer;
use crate::solve::outcome::{Clearance, Solution};
use crate::solve::prefer::{manipulability, margin, wrap_toward};
use crate::solve::problem::Ctx;
use crate::solve::work::{Work, score};

/// Every pose's outcome.
pub fn outcomes(ctx: &Ctx, colony: &Colony, work: Vec<Work>) -> Vec<PoseOutcome> {
    work.into_iter()
        .enumerate()
        .map(|(p, mut w)| {
            if w.iterations == 0 {
                w.iterations = colony.states()[p].iterations;
            }
            outcome(ctx, p, w)
        })
        .collect()
}

/// Pose `p`'s outcome from its work.
pub fn outcome(ctx: &Ctx, p: usize, mut w: Work) -> PoseOutcome {
    let (chain, opts, n) = (ctx.chain, ctx.opts, ctx.n());
    // A revolute joint whose range spans more than 2π has several values for one
    // pose. With `copies` each is a solution; else one canonical copy: `margin`
    // takes the one nearest the middle of the range, `closest` took the one nearest
    // its reference in its own stage, the others the one nearest the seed, else 0.
    if opts.copies {
        w.sols = w
            .sols
            .iter()
            .flat_map(|(x, st)| copies(chain, x).into_iter().map(move |c| (c, *st)))
            .collect();
    } else {
        let zero = [0.0; MAX_VARS];
        let toward = ctx.seed(p).unwrap_or(&zero[..n]);
        for (x, _) in w.sols.iter_mut() {
            match opts.prefer {
                Prefer::Closest => {}
                Prefer::Margin => {
                    wrap_toward(chain, &mut x[..n], |lo, hi| Some(0.5 * (lo + hi)), &[])
                }
                _ => wrap_toward(chain, &mut x[..n], |_, _| None, toward),
            }
        }
    }
    // The preference orders the solutions (smaller key first), ties by error.
    let key = |x: &[f64; MAX_VARS], st: &LmStat| -> f64 {
        let x = &x[..n];
        match opts.prefer {
            Prefer::First => score(st, opts),
            Prefer::Closest => euclidean(x, ctx.reference(p)),
            Prefer::Margin => -margin(chain, x),
            Prefer::Manipulability => -manipulability(chain, x),
            Prefer::Clearance => -clearance(ctx, x).map_or(0.0, |c| c.distance),
        }
    };
    let mut keyed: Vec<(f64, f64, usize)> = w
        .sols
        .iter()
        .enumerate()
        .map(|(i, (x, st))| (key(x, st), score(st, opts), i))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    w.sols = keyed
        .iter()
        .take(opts.solutions)
        .map(|k| w.sols[k.2])
        .collect();
    let chosen = if w.sols.is_empty() {
        w.best.as_slice()
    } else {
        &w.sols[..]
    };
    let solutions: Vec<Solution> = chosen.iter().map(|(x, st)| inside(ctx, p, x, st)).collect();
    // A best attempt that meets the pose inside the limits but collides.
    let collides = w.sols.is_empty()
        && ctx.clear.is_some()
        && solutions.first().is_some_and(|s| {
            let x = ctx.chain.free_of(&s.q);
            let met = ctx
                .opts
                .tolerance()
                .check(&ctx.chain.fk(&x), ctx.target(p))
                .2;
            met && ctx.chain.within_limits(&x) && !ctx.free(&x)
        });
    PoseOutcome {
        solutions,
        iterations: w.iterations,
        lm_iterations: w.lm_iterations,
        collides,
    }
}

/// `x` (free joints) and every other copy of it inside the limits that differs by
/// turns of 2π of revolute joints, `x` first.
fn copies(chain: &crate::robot::FreeChain, x: &[f64; MAX_VARS]) -> Vec<[f64; MAX_VARS]> {
    use crate::robot::JointKind;
    let tau = std::f64::consts::TAU;
    let mut out = vec![*x];
    for k in 0..chain.n() {
        let j = chain.joint(k);
        if j.kind != JointKind::Revolute || j.limits[1] - j.limits[0] < tau {
            continue;
        }
        let [lo, hi] = j.limits;
        let v = x[k];
        // The turns m with lo ≤ v + 2πm ≤ hi (v itself, m = 0, may be outside).
        let (first, last) = (
            ((lo - v) / tau).ceil() as i64,
            ((hi - v) / tau).floor() as i64,
        );
        let turns: Vec<f64> = (first..=last)
            .map(|m| v + m as f64 * tau)
            .filter(|u| *u >= lo && *u <= hi && *u != v)
            .collect();
        let more: Vec<[f64; MAX_VARS]> = out
            .iter()
            .flat_map(|c| {
                turns.iter().map(move |&u| {
                    let mut c = *c;
                    c[k] = u;
                    c
                })
            })
            .collect();
        out.extend(more);
    }
    out
}

/// The clearance of the free joints `x` and its closest pair (with a collision
/// model).
fn clearance(ctx: &Ctx, x: &[f64]) -> Option<Clearance> {
    let c = ctx.clear.as_ref()?;
    let q = ctx.chain.full_q(x);
    c.timed(|| c.model.closest(&c.model.centers(&ctx.chain.chain, &q)))
        .map(Clearance::from)
}

/// A returned solution, inside the limits converged or not.
fn inside(ctx: &Ctx, p: usize, x: &[f64; MAX_VARS], st: &LmStat) -> Solution {
    let chain = ctx.chain;
    let mut x = x[..ctx.n()].to_vec();
    let within = chain.within_limits(&x);
    let (pos_err, rot_err) = if within {
        (st.pos_err, st.rot_err)
    } else {
        chain.clamp_to_limits(&mut x);
        let (pe, re, _) = ctx.opts.tolerance().check(&chain.fk(&x), ctx.target(p));
        (pe, re)
    };
    // The exact check of every returned solution (and its clearance, one pass).
    let (free, clearance) = match &ctx.clear {
        None => (true, None),
        Some(c) => {
            let q = chain.full_q(&x);
            let (k, free) =
                c.timed(|| c.model.closest_and_free(&c.model.centers(&chain.chain, &q)));
            (free, k.map(Clearance::from))
        }
    };
    let converged = st.converged && within && free;
    Solution {
        clearance,
        branch: match &ctx.structure {
            Some(s) if converged => Some(crate::solve::branches::info(chain, s, &x)),
            _ => None,
        },
        q: chain.full_q(&x),
        pos_err,
        rot_err,
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::stages::testing::{opts, problems, puma};

    fn stat(pos_err: f64) -> LmStat {
        LmStat {
            collides: false,
            converged: true,
            pos_err,
            rot_err: 0.0,
            iterations: 0,
        }
    }

    fn point(q: &[f64]) -> [f64; MAX_VARS] {
        let mut x = [0.0; MAX_VARS];
        x[..q.len()].copy_from_slice(q);
        x
    }

    #[test]
    fn solutions_come_in_the_preferences_order() {
        let chain = puma();
        let ps = problems(&chain, &[vec![0.0; 6]]);
        let near_limit = point(&[2.7, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let central = point(&[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let mut w = Work::new();
        w.sols = vec![(near_limit, stat(1e-7)), (central, stat(5e-6))];
        // `first`: by error.
        let o = opts();
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        assert_eq!(outcome(&ctx, 0, w.clone()).solutions[0].q[0], 2.7);
        // `margin`: the one farther from the limits, whatever its error.
        let mut o = opts();
        o.prefer = Prefer::Margin;
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        assert_eq!(outcome(&ctx, 0, w.clone()).solutions[0].q[0], 0.1);
        // `solutions` caps what is kept.
        assert_eq!(outcome(&ctx, 0, w).solutions.len(), 1);
    }

    #[test]
    fn a_row_outside_the_limits_is_clamped_and_not_converged() {
        let chain = puma();
        let ps = problems(&chain, &[vec![0.0; 6]]);
        let o = opts();
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut w = Work::new();
        let hi = chain.joint(0).limits[1];
        w.best = Some((point(&[hi + 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]), stat(0.0)));
        let out = outcome(&ctx, 0, w);
        assert_eq!(out.solutions[0].q[0], hi);
        assert!(!out.solutions[0].converged && out.solutions[0].pos_err > 0.0);
    }
}
