//! The rayon CPU backend: synchronous walks in f32, the reference for the GPU one.
//! Its twin kernel is `shaders/walk.wgsl` (`walk` ↔ [`crate::kernel::walk::walk_ants`]).

use super::{BackendInfo, Kernel, WalkOutput, WalkTiming};
use crate::error::{Error, Result};
use crate::kernel::local::{Ants, search_pool_wide};
use crate::kernel::rng::ant_key;
use crate::kernel::spec::WalkSpec;
use crate::kernel::spec::{AntScore, SKIPPED, WalkSpec as Spec, hit};
use crate::kernel::walk::{walk_ants, walk_point};
use crate::math::Iso32;
use crate::robot::MAX_VARS;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Walks every ant on the CPU, in parallel over problems and ants.
pub struct CpuBackend {
    spec: Option<Arc<WalkSpec>>,
    wide: bool,
}

impl Default for CpuBackend {
    fn default() -> Self {
        CpuBackend::new()
    }
}

impl CpuBackend {
    /// A CPU backend on rayon's global pool; its local search runs on 8 AVX2 lanes
    /// where the processor has them (see [`crate::kernel::local::search_pool_wide`]).
    pub fn new() -> Self {
        CpuBackend {
            spec: None,
            wide: true,
        }
    }

    /// The same on 4 lanes at the default target whatever the processor (the same
    /// results, bit for bit).
    pub fn narrow() -> Self {
        CpuBackend {
            spec: None,
            wide: false,
        }
    }

    /// The lanes of its local search: "8×f32 AVX2" or "4×f32".
    pub fn lanes(&self) -> &'static str {
        if self.wide && crate::kernel::local::wide_lanes() {
            "8×f32 AVX2"
        } else {
            "4×f32"
        }
    }
}

impl Kernel for CpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "cpu".into(),
            name: format!(
                "{} threads, {} lanes",
                rayon::current_num_threads(),
                self.lanes()
            ),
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
        if spec.local_steps > 0 {
            // The memetic colony: tasks of SLOTS problems, each a lane pool whose
            // LANES lanes take the problems' ants round-robin (walked when handed out)
            // and refill as soon as an ant's search ends.
            out.paths
                .par_chunks_mut(SLOTS * m * words)
                .zip(out.x.par_chunks_mut(SLOTS * m * n))
                .zip(out.score.par_chunks_mut(SLOTS * m))
                .zip(active.par_chunks(SLOTS))
                .for_each(|(((paths, xs), scores), ps)| {
                    let mut ants = SlotAnts {
                        spec,
                        pheromone,
                        iteration,
                        ps,
                        paths,
                        xs,
                        scores,
                        next: [0; SLOTS],
                        first_hit: [u32::MAX; SLOTS],
                        open: std::array::from_fn(|s| s as u8),
                        open_len: ps.len(),
                        cursor: 0,
                    };
                    search_pool_wide(spec, &mut ants, self.wide);
                    // Lazy ants: those after a problem's first hit are skipped, whether
                    // they were never handed out or still in flight when it hit.
                    if spec.lazy {
                        for (s, &h) in ants.first_hit[..ps.len()].iter().enumerate() {
                            if h != u32::MAX {
                                ants.scores[s * m + h as usize + 1..(s + 1) * m].fill(SKIPPED);
                            }
                        }
                    }
                });
        } else {
            // The pure colony: LANES ants of one problem walked side by side; rayon
            // splits the problems over the cores. A remainder is walked one by one.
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
                    while a0 < m {
                        let w = if a0 + LANES <= m { LANES } else { 1 };
                        let (ps, xs, sc) = (
                            &mut paths[a0 * words..(a0 + w) * words],
                            &mut xs[a0 * n..(a0 + w) * n],
                            &mut scores[a0..a0 + w],
                        );
                        if w == LANES {
                            let keys = std::array::from_fn(|l| key(a0 + l));
                            walk_ants::<LANES>(spec, table, target, keys, ps, xs, sc);
                        } else {
                            walk_ants::<1>(spec, table, target, [key(a0)], ps, xs, sc);
                        }
                        a0 += w;
                    }
                });
        }
        Ok(WalkTiming {
            kernel: t0.elapsed(),
            ..Default::default()
        })
    }
}

/// Lanes of a CPU lane pool (4 f32 lanes: one SSE2 register at the default target).
const LANES: usize = 4;
/// Problems per task of the memetic walk.
const SLOTS: usize = 64;

/// The ants of up to SLOTS problems for a lane pool: handed out round-robin over the
/// problems (ant 0 of each first, then ant 1, …); with lazy ants none of a problem
/// after its first hit.
struct SlotAnts<'a> {
    spec: &'a Spec,
    pheromone: &'a [f32],
    iteration: u32,
    ps: &'a [u32],
    paths: &'a mut [u32],
    xs: &'a mut [f32],
    scores: &'a mut [AntScore],
    /// The next ant of each problem.
    next: [u32; SLOTS],
    /// The lowest ant of each problem that hit (`u32::MAX`: none yet).
    first_hit: [u32; SLOTS],
    /// The problems still handing out ants, and the next of them to ask.
    open: [u8; SLOTS],
    open_len: usize,
    cursor: usize,
}

impl Ants for SlotAnts<'_> {
    fn next(&mut self) -> Option<(u32, [f32; MAX_VARS], Iso32)> {
        let spec = self.spec;
        let (m, words, e) = (spec.ants as u32, spec.words(), spec.table_len());
        while self.open_len > 0 {
            if self.cursor >= self.open_len {
                self.cursor = 0;
            }
            let s = self.open[self.cursor] as usize;
            let a = self.next[s];
            if a >= m || (spec.lazy && self.first_hit[s] != u32::MAX) {
                // Done with this problem: out of the round.
                self.open_len -= 1;
                self.open[self.cursor] = self.open[self.open_len];
                continue;
            }
            self.cursor += 1;
            self.next[s] += 1;
            let p = self.ps[s] as usize;
            let id = s as u32 * m + a;
            let key = ant_key(spec.seed, spec.keys[p], self.iteration, a);
            let mut x = [0.0f32; MAX_VARS];
            let path = &mut self.paths[id as usize * words..(id as usize + 1) * words];
            walk_point(spec, &self.pheromone[p * e..(p + 1) * e], key, path, &mut x);
            return Some((id, x, spec.targets[p]));
        }
        None
    }

    fn done(&mut self, id: u32, x: &[f32], score: AntScore) {
        let spec = self.spec;
        let (m, n) = (spec.ants as u32, spec.n());
        let (s, a) = ((id / m) as usize, id % m);
        let i = id as usize;
        self.xs[i * n..(i + 1) * n].copy_from_slice(x);
        self.scores[i] = score;
        if hit(&score, spec.ls_done) {
            self.first_hit[s] = self.first_hit[s].min(a);
        }
    }
}
