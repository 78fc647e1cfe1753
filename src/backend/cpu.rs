//! The rayon CPU backend: synchronous walks in f32, the reference for the GPU one.
//! Its twin kernel is `shaders/walk.wgsl` (`walk` ↔ [`crate::colony::walk::walk_ant`]).

use super::{Backend, BackendInfo, WalkOutput, WalkTiming};
use crate::colony::WalkSpec;
use crate::colony::rng::ant_key;
use crate::colony::walk::{walk_ant, walk_ants};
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
        let (m, words, e) = (spec.ants, spec.words(), spec.table_len());
        out.resize(active.len(), m, words);
        // Tasks of LANES ants of one problem, walked side by side; rayon splits the
        // tasks over the cores.
        const LANES: usize = 4;
        let groups = m.div_ceil(LANES);
        out.paths
            .par_chunks_mut(m * words)
            .zip(out.f.par_chunks_mut(m).zip(out.err.par_chunks_mut(m)))
            .zip(active.par_iter())
            .with_min_len(4)
            .for_each(|((paths, (fs, errs)), &p)| {
                let p = p as usize;
                let table = &pheromone[p * e..(p + 1) * e];
                let target = &spec.targets[p];
                let key = |a: usize| ant_key(spec.seed, spec.keys[p], iteration, a as u32);
                for g in 0..groups {
                    let a0 = g * LANES;
                    if a0 + LANES <= m {
                        let keys = [key(a0), key(a0 + 1), key(a0 + 2), key(a0 + 3)];
                        let mut res = [(0.0f32, 0.0f32); LANES];
                        walk_ants::<LANES>(
                            spec,
                            table,
                            target,
                            keys,
                            &mut paths[a0 * words..(a0 + LANES) * words],
                            &mut res,
                        );
                        for l in 0..LANES {
                            (fs[a0 + l], errs[a0 + l]) = res[l];
                        }
                    } else {
                        for a in a0..m {
                            let (f, err) = walk_ant(
                                spec,
                                table,
                                target,
                                key(a),
                                &mut paths[a * words..(a + 1) * words],
                            );
                            fs[a] = f;
                            errs[a] = err;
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
