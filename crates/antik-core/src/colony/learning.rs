//! What the colony learns from its ants: the pheromone updates (eqs. 7–8) by the
//! preset's rule, Lamarckian deposits on the refined points' digits, and the
//! repulsion from (or attraction to) solutions found.

use super::params::{Reinforce, Walk};
use super::run::Colony;
use super::state::ProblemState;
use crate::robot::MAX_VARS;
use rayon::prelude::*;
use std::time::Instant;

impl Colony {
    /// Steers problem `p`'s ants away from the joint values `x`: the pheromone on the
    /// digits of `x`'s encoding is multiplied by `factor` (down to τmin). A no-op when
    /// the colony does not learn (random starts).
    pub fn repel(&mut self, p: usize, x: &[f64], factor: f32) {
        if !self.params.learn {
            return;
        }
        let (path, words, e) = (self.path_of(x), self.spec.words(), self.spec.table_len());
        self.rule.scale(
            &mut self.pheromone[p * e..(p + 1) * e],
            &path[..words],
            factor,
        );
    }

    /// The packed digits of the joint values `x`.
    fn path_of(&self, x: &[f64]) -> [u32; MAX_VARS] {
        let mut path = [0u32; MAX_VARS];
        let mut x32 = [0.0f32; MAX_VARS];
        for (k, v) in x.iter().enumerate() {
            x32[k] = *v as f32;
        }
        self.codec
            .encode_packed32(&x32[..x.len()], &mut path[..self.spec.words()]);
        path
    }

    /// Draws problem `p`'s ants towards the joint values `x` (a seed): in every
    /// column the pheromone of the digits other than `x`'s is multiplied by `factor`
    /// (down to τmin). A no-op when the colony does not learn (random starts).
    pub fn attract(&mut self, p: usize, x: &[f64], factor: f32) {
        if !self.params.learn {
            return;
        }
        let (path, words, e) = (self.path_of(x), self.spec.words(), self.spec.table_len());
        self.rule.focus(
            &mut self.pheromone[p * e..(p + 1) * e],
            &path[..words],
            factor,
        );
    }

    /// Whether the pheromone learns from the refined points' digits.
    pub(super) fn lamarck(&self) -> bool {
        self.params.learn && self.params.lamarck && self.params.local_steps > 0
    }

    /// The second half of an iteration: the pheromone of every problem of the last
    /// walk learns from its ranked ants (local updates, rank-based deposits, the
    /// fuzzy-Q global update). With `unfinished_only`, problems that have stopped (by
    /// the colony's rules or by [`Colony::finish_many`]) are left out: their
    /// pheromone is never read again.
    pub fn learn(&mut self, unfinished_only: bool) {
        if !self.params.learn {
            return;
        }
        let t0 = Instant::now();
        let it = self.iteration;
        let m = self.spec.ants;
        let words = self.spec.words();
        let e = self.spec.table_len();
        let local = self.params.local_update && self.params.walk == Walk::Synchronous;
        let lamarck = self.lamarck();
        let n = self.spec.n();
        let (rule, fuzzy, params) = (&self.rule, &self.fuzzy, &self.params);
        let codec = &self.codec;
        let out = &self.out;
        let slots = self.last_active.len();
        self.learned.resize(slots * m * words, 0);
        #[allow(clippy::type_complexity)]
        let mut work: Vec<(usize, &mut [f32], &ProblemState, &mut [u32])> =
            Vec::with_capacity(slots);
        {
            let mut tables = self
                .pheromone
                .chunks_mut(e)
                .zip(self.states.iter())
                .enumerate();
            let mut learned = self.learned.chunks_mut(m * words);
            for (slot, &p) in self.last_active.iter().enumerate() {
                let (_, (table, state)) = tables
                    .by_ref()
                    .find(|(i, _)| *i == p as usize)
                    .expect("active problems are sorted");
                let l = learned.next().expect("one path row per slot");
                if !(unfinished_only && state.status.is_some()) {
                    work.push((slot, table, state, l));
                }
            }
        }
        let (ranked, valid) = (&self.ranked, &self.valid);
        work.par_iter_mut()
            .with_min_len(16)
            .for_each(|(slot, table, state, learned)| {
                let walked = &out.paths[*slot * m * words..(*slot + 1) * m * words];
                let sc = &out.score[*slot * m..(*slot + 1) * m];
                let xs = &out.x[*slot * m * n..(*slot + 1) * m * n];
                let v = valid[*slot] as usize;
                let ranked = &ranked[*slot * m..*slot * m + v];
                // The paths the pheromone learns from: the refined points' digits
                // (Lamarckian), or the paths as walked.
                let paths: &[u32] = if lamarck {
                    for a in 0..v {
                        codec.encode_packed32(
                            &xs[a * n..(a + 1) * n],
                            &mut learned[a * words..(a + 1) * words],
                        );
                    }
                    learned
                } else {
                    walked
                };
                if local {
                    for a in 0..v {
                        rule.local_update(table, &paths[a * words..(a + 1) * words]);
                    }
                }
                let g = ranked[0] as usize;
                let group = &paths[g * words..(g + 1) * words];
                let q = fuzzy.q(it as f64, sc[g].f as f64) as f32;
                // Rank-based extra deposits (AS_rank): the r-th best other ant of the
                // group gets Q·(k − r)/(k + 1), r = 1..k−1, before the best's own update.
                for (r, &a) in ranked.iter().enumerate().skip(1).take(params.rank - 1) {
                    let w = (params.rank - r) as f32 / (params.rank + 1) as f32;
                    let a = a as usize;
                    rule.deposit(table, &paths[a * words..(a + 1) * words], q * w);
                }
                match params.reinforce {
                    Reinforce::GroupBest => rule.global_update(table, group, q),
                    Reinforce::BestSoFar => rule.global_update(table, &state.best_path, q),
                }
            });
        self.time.host += t0.elapsed();
    }
}
