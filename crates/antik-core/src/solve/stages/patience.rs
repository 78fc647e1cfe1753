//! Stage 3b, patience: a pose is done once it has every solution it wants, or at
//! least one and `patience` colony iterations in a row without a new one (an arm
//! may have fewer branches than asked for).

use crate::solve::problem::Ctx;
use crate::solve::work::Work;

/// Updates pose `w`'s count of barren iterations and whether it is done, after an
/// iteration `it` that began with `found_before` solutions.
pub fn update(ctx: &Ctx, w: &mut Work, found_before: usize, it: usize) {
    w.barren = if w.sols.len() > found_before {
        0
    } else {
        w.barren + 1
    };
    w.done = w.sols.len() >= ctx.want || (!w.sols.is_empty() && w.barren >= ctx.opts.patience);
    w.iterations = it;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::lm::LmStat;
    use crate::solve::stages::testing::{opts, problems, puma};

    #[test]
    fn a_pose_with_a_solution_stops_after_patience_barren_rounds() {
        let chain = puma();
        let ps = problems(&chain, &[vec![0.0; 6]]);
        let mut o = opts();
        o.solutions = 4;
        o.patience = 3;
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut w = Work::new();
        let st = LmStat {
            collides: false,
            converged: true,
            pos_err: 0.0,
            rot_err: 0.0,
            iterations: 1,
        };
        // Round 1 finds one: not barren; rounds 2 and 3 find none; round 4 stops it.
        w.sols.push(([0.0; crate::robot::MAX_VARS], st));
        update(&ctx, &mut w, 0, 1);
        assert!(!w.done && w.barren == 0);
        for it in 2..=3 {
            update(&ctx, &mut w, 1, it);
            assert!(!w.done, "round {it}");
        }
        update(&ctx, &mut w, 1, 4);
        assert!(w.done && w.barren == 3 && w.iterations == 4);
        // Without a solution, barren rounds never stop a pose.
        let mut empty = Work::new();
        for it in 1..10 {
            update(&ctx, &mut empty, 0, it);
        }
        assert!(!empty.done);
    }
}
