//! Stage 4, learning: the pheromone of the poses still open learns from the round's
//! refined ants (that of the finished ones would never be read again); with several
//! solutions a pose and `repel` < 1, the colony is steered away from the branches
//! found, so that its ants look for the others (niching; random starts ignore it).

use crate::colony::{Colony, Termination};
use crate::solve::problem::Ctx;
use crate::solve::work::Work;

/// Stops the poses `finished`, lets the colony learn, and repels it from every
/// solution found.
pub fn learn(ctx: &Ctx, colony: &mut Colony, work: &[Work], finished: &[usize]) {
    colony.finish_many(finished, Termination::Converged);
    colony.learn(true);
    let opts = ctx.opts;
    if opts.solutions > 1 && opts.repel < 1.0 {
        let active = colony.active().to_vec();
        for p in active {
            for (x, _) in &work[p as usize].sols {
                colony.repel(p as usize, &x[..ctx.n()], opts.repel as f32);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CpuBackend;
    use crate::solve::stages::testing::{opts, problems, puma};

    #[test]
    fn finished_poses_stop_and_open_ones_learn() {
        let chain = puma();
        let qs = vec![vec![0.3, -0.5, 0.2, 0.1, 0.4, -0.2], vec![0.0; 6]];
        let ps = problems(&chain, &qs);
        let o = opts();
        let ctx = Ctx::new(&chain, &ps, &o).unwrap();
        let mut colony = ctx.colony().unwrap();
        let mut backend = CpuBackend::new();
        colony.prepare(&mut backend).unwrap();
        colony.walk_rank(&mut backend).unwrap();
        let before: Vec<f32> = colony.pheromone(1).to_vec();
        learn(&ctx, &mut colony, &[Work::new(), Work::new()], &[0]);
        assert_eq!(colony.active(), &[1]);
        assert_ne!(colony.pheromone(1), &before[..], "pose 1 learned");
    }
}
