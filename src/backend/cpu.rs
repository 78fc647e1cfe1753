//! The rayon CPU backend: synchronous walks in f32, the reference for the GPU one.
//! Its twin kernel is `shaders/walk.wgsl` (`walk` ↔ [`crate::colony::walk::walk_ant`]).

use super::{Backend, BackendInfo, WalkOutput, WalkTiming};
use crate::colony::WalkSpec;
use crate::colony::rng::ant_key;
use crate::colony::walk::walk_ant;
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
        // One task per ant; rayon splits them over the cores.
        out.paths
            .par_chunks_mut(words)
            .zip(out.f.par_iter_mut().zip(out.err.par_iter_mut()))
            .enumerate()
            .with_min_len(64)
            .for_each(|(i, (path, (f, err)))| {
                let (slot, a) = (i / m, i % m);
                let p = active[slot] as usize;
                let table = &pheromone[p * e..(p + 1) * e];
                let key = ant_key(spec.seed, p as u32, iteration, a as u32);
                let (ff, ee) = walk_ant(spec, table, &spec.targets[p], key, path);
                *f = ff;
                *err = ee;
            });
        Ok(WalkTiming {
            kernel: t0.elapsed(),
            ..Default::default()
        })
    }
}
