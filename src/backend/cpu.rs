//! The rayon CPU backend: synchronous walks in f32, the reference for the GPU one.
//! Its twin kernel is `shaders/walk.wgsl` (`walk` ↔ [`crate::colony::walk::walk_ants`]).

use super::{Backend, BackendInfo, WalkOutput, WalkTiming};
use crate::colony::WalkSpec;
use crate::colony::rng::ant_key;
use crate::colony::walk::{SKIPPED, hit, walk_ants};
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Walks every ant on the CPU, in parallel over problems and ants.
#[derive(Default)]
pub struct CpuBackend {
    spec: Option<Arc<WalkSpec>>,
}

impl CpuBackend {
    /// A CPU backend on rayon's global pool.
    pub fn new() -> Self {
        CpuBackend { spec: None }
    }
}

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "cpu".into(),
            name: format!("{} threads", rayon::current_num_threads()),
            api: "rayon".into(),
            device_type: "cpu".into(),
        }
    }

    fn prepare(&mut self, spec: Arc<WalkSpec>) -> Result<()> {
        self.spec = Some(spec);
        Ok(())
    }

    fn walk(
        &mut self,
        pheromone: &[f32],
        active: &[u32],
        iteration: u32,
        out: &mut WalkOutput,
    ) -> Result<WalkTiming> {
        let spec = self
            .spec
            .as_deref()
            .ok_or_else(|| Error::param("backend", "cpu", "walk before prepare"))?;
        let t0 = Instant::now();
        let (m, words, e, n) = (spec.ants, spec.words(), spec.table_len(), spec.n());
        out.resize(active.len(), m, words, n);
        // Tasks of LANES ants of one problem, walked side by side; rayon splits the
        // tasks over the cores. A remainder is walked as one-lane groups.
        const LANES: usize = 4;
        out.paths
            .par_chunks_mut(m * words)
            .zip(out.x.par_chunks_mut(m * n).zip(out.score.par_chunks_mut(m)))
            .zip(active.par_iter())
            .with_min_len(4)
            .for_each(|((paths, (xs, scores)), &p)| {
                let p = p as usize;
                let table = &pheromone[p * e..(p + 1) * e];
                let target = &spec.targets[p];
                let key = |a: usize| ant_key(spec.seed, spec.keys[p], iteration, a as u32);
                let mut a0 = 0;
                // Lazy ants: one at a time (an ant that converges stops its search
                // early, which a group of lanes cannot), up to the first that
                // converged; the rest are marked skipped.
                let lazy = spec.lazy && spec.local_steps > 0;
                while a0 < m {
                    if a0 + LANES <= m && !lazy {
                        let keys = [key(a0), key(a0 + 1), key(a0 + 2), key(a0 + 3)];
                        walk_ants::<LANES>(
                            spec,
                            table,
                            target,
                            keys,
                            &mut paths[a0 * words..(a0 + LANES) * words],
                            &mut xs[a0 * n..(a0 + LANES) * n],
                            &mut scores[a0..a0 + LANES],
                        );
                        a0 += LANES;
                    } else {
                        walk_ants::<1>(
                            spec,
                            table,
                            target,
                            [key(a0)],
                            &mut paths[a0 * words..(a0 + 1) * words],
                            &mut xs[a0 * n..(a0 + 1) * n],
                            &mut scores[a0..a0 + 1],
                        );
                        a0 += 1;
                        if lazy && hit(&scores[a0 - 1], spec.ls_done) {
                            scores[a0..].fill(SKIPPED);
                            break;
                        }
                    }
                }
            });
        Ok(WalkTiming {
            kernel: t0.elapsed(),
            ..Default::default()
        })
    }
}
