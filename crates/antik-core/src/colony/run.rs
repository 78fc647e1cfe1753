//! The colony loop (§2.3, steps 1–6) over a batch of P independent problems.
//!
//! Each problem has its own pheromone, best-so-far and stopping state. One
//! iteration: every problem's group of m ants walks (on a [`Kernel`] for
//! synchronous walks, on the host for sequential ones), then the host applies the
//! local updates (eq. 7), picks the group's best ant, asks the fuzzy controller
//! for Q, applies the global update (eq. 8) and checks stopping.
//!
//! # References
//! The paper: eqs. (4)–(8), Table 1, §2.3.

use super::fuzzy::FuzzyQ;
use super::params::{ColonyParams, Walk};
use super::pheromone::UpdateRule;
use super::pheromone::update_rule;
use super::ranking::{better, rank_ants};
use super::state::{Best, Candidate, ProblemState, Secondary, StopRule, Termination, TimeSplit};
use crate::error::{Error, Result};
use crate::kernel::encoding::Codec;
use crate::kernel::rng::{ant_key, seed32};
use crate::kernel::spec::WalkSpec;
use crate::kernel::walk::walk_ant;
use crate::kernel::{Kernel, WalkOutput};
use crate::math::Iso;
use crate::pose_error::norm1;
use crate::robot::FreeChain;
use crate::robot::MAX_VARS;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// A batch of colonies advancing together.
pub struct Colony {
    pub(super) params: ColonyParams,
    pub(super) chain: FreeChain,
    pub(super) codec: Codec,
    pub(super) fuzzy: FuzzyQ,
    pub(super) rule: UpdateRule,
    pub(super) spec: Arc<WalkSpec>,
    pub(super) targets: Vec<Iso>,
    pub(super) pheromone: Vec<f32>,
    pub(super) states: Vec<ProblemState>,
    pub(super) active: Vec<u32>,
    pub(super) last_active: Vec<u32>,
    pub(super) out: WalkOutput,
    /// Per slot of the last step: its ants, best first.
    pub(super) ranked: Vec<u64>,
    /// Per slot of the last step: how many of its ants count (see `WalkSpec::valid_ants`).
    pub(super) valid: Vec<u32>,
    /// Per slot and ant: the packed path the bookkeeping uses (the walked path, or
    /// with Lamarckian learning the refined point's digits).
    pub(super) learned: Vec<u32>,
    pub(super) iteration: usize,
    pub(super) stop: StopRule,
    pub(super) time: TimeSplit,
    pub(super) secondary: Option<Secondary>,
}

impl Colony {
    /// A batch over `chain` with one problem per target, seeded by `seed`.
    pub fn new(
        params: ColonyParams,
        chain: FreeChain,
        targets: Vec<Iso>,
        seed: u64,
        stop: StopRule,
    ) -> Result<Self> {
        params.validate()?;
        let n = chain.n();
        if n > MAX_VARS {
            return Err(Error::param(
                "free joints",
                n,
                format!("at most {MAX_VARS} free joints"),
            ));
        }
        if targets.is_empty() {
            return Err(Error::param("targets", 0, "need at least one target"));
        }
        let limits: Vec<[f64; 2]> = (0..n).map(|k| chain.joint(k).limits).collect();
        let mut codec = Codec::new(params.encoding, params.d, limits)?;
        if params.relative {
            codec = codec.with_relative(&chain.parallel_signs());
        }
        let kinds: Vec<_> = (0..n).map(|k| chain.joint(k).kind).collect();
        let codes: Vec<u32> = kinds.iter().map(|k| k.code()).collect();
        let spec = WalkSpec {
            kinds,
            fixed32: chain.fixed32.clone(),
            vars: codec.vars32(&codes),
            encoding: params.encoding,
            pheromone: params.pheromone,
            d: params.d,
            ants: params.ants,
            seed: seed32(seed),
            targets: targets.iter().copied().map(Iso::to_f32).collect(),
            keys: (0..targets.len() as u64)
                .map(crate::kernel::rng::row_key)
                .collect(),
            local_steps: params.local_steps as u32,
            lambda: params.lambda as f32,
            ls_done: params.ls_done as f32,
            ls_stall: params.ls_stall as f32,
            lazy: params.lazy,
            mask: None,
            world: None,
        };
        let fuzzy = FuzzyQ::new(params.fuzzy, params.max_iter, n as f64 + 1.0)?;
        let rule = update_rule(&params, spec.columns());
        let p = targets.len();
        let words = spec.words();
        let pheromone = vec![params.tau0 as f32; p * spec.table_len()];
        let states = vec![
            ProblemState {
                best_path: vec![0; words],
                best_f: f32::NEG_INFINITY,
                best_err: f32::INFINITY,
                best_iter: 0,
                iterations: 0,
                status: None,
                best_x: vec![0.0; n],
            };
            p
        ];
        Ok(Colony {
            params,
            chain,
            codec,
            fuzzy,
            rule,
            spec: Arc::new(spec),
            targets,
            pheromone,
            states,
            active: (0..p as u32).collect(),
            last_active: Vec::new(),
            out: WalkOutput::default(),
            ranked: Vec::new(),
            valid: Vec::new(),
            learned: Vec::new(),
            iteration: 0,
            stop,
            time: TimeSplit::default(),
            secondary: None,
        })
    }

    /// Keys each problem's random stream by its global row (default: 0, 1, 2, … in
    /// target order), so that a pose gets the same answer whatever batch it is in.
    pub fn with_rows(mut self, rows: &[u64]) -> Result<Self> {
        if rows.len() != self.targets.len() {
            return Err(Error::param(
                "rows",
                rows.len(),
                format!("need one row index per target ({})", self.targets.len()),
            ));
        }
        Arc::make_mut(&mut self.spec).keys = rows
            .iter()
            .map(|&r| crate::kernel::rng::row_key(r))
            .collect();
        Ok(self)
    }

    /// Partial poses: the per-axis tolerances of the targets (infinite = free); the
    /// colony's F and local search then see only the constrained components, in the
    /// target's frame ([`WalkSpec::mask`]). `None` (the default) is the whole pose.
    pub fn with_tolerance(mut self, tol: &crate::pose_error::Tolerance) -> Self {
        Arc::make_mut(&mut self.spec).mask = tol.mask().map(|m| m.map(|v| v as f32));
        self
    }

    /// Collision-aware walks: the obstacles, moving spheres and self pairs of
    /// `model` enter F and the ants' position errors, and the local search pays for
    /// every check closer than `margin` ([`crate::kernel::world`]). Without
    /// obstacles or self pairs a joint changes, nothing changes.
    pub fn with_world(mut self, model: Option<&crate::collision::Model>, margin: f64) -> Self {
        Arc::make_mut(&mut self.spec).world = model
            .and_then(|m| crate::kernel::spec::KernelWorld::new(m, &self.chain, margin))
            .map(Arc::new);
        self
    }

    /// Ranks the ants of a step whose local search converged ([`crate::kernel::spec::hit`])
    /// by `cost` (smaller first) instead of by their error, ahead of the ants that
    /// did not converge with as many joints inside the limits: the best-ranked ants,
    /// which deposit pheromone, are then the converged ones the cost prefers, and the
    /// pheromone learns towards them (the preference as a secondary term of F). With
    /// `None` (the default) the ranking is by F alone.
    pub fn with_secondary(mut self, cost: Option<Secondary>) -> Self {
        self.secondary = cost;
        self
    }

    /// The parameters.
    pub fn params(&self) -> &ColonyParams {
        &self.params
    }

    /// The encoding.
    pub fn codec(&self) -> &Codec {
        &self.codec
    }

    /// The walk spec the backends consume.
    pub fn spec(&self) -> &Arc<WalkSpec> {
        &self.spec
    }

    /// Iterations run so far.
    pub fn iteration(&self) -> usize {
        self.iteration
    }

    /// Per-problem states.
    pub fn states(&self) -> &[ProblemState] {
        &self.states
    }

    /// Problems still running.
    pub fn active(&self) -> &[u32] {
        &self.active
    }

    /// Whether every problem has stopped.
    pub fn done(&self) -> bool {
        self.active.is_empty()
    }

    /// The pheromone of problem `p`.
    pub fn pheromone(&self, p: usize) -> &[f32] {
        let e = self.spec.table_len();
        &self.pheromone[p * e..(p + 1) * e]
    }

    /// Where the time went so far.
    pub fn time(&self) -> TimeSplit {
        self.time
    }

    /// The reduced chain.
    pub fn chain(&self) -> &FreeChain {
        &self.chain
    }

    /// The last walk's output, slot `s` being problem `last_active()[s]`.
    pub fn last_walk(&self) -> &WalkOutput {
        &self.out
    }

    /// The ants of slot `s` of the last step (problem `last_active()[s]`), best first
    /// by F (compared as Σ C_i, then the error).
    pub fn candidates(&self, s: usize) -> impl Iterator<Item = Candidate<'_>> + '_ {
        let m = self.spec.ants;
        let v = self.valid[s] as usize;
        self.ranked[s * m..s * m + v]
            .iter()
            .map(move |&a| self.candidate(s, a as usize))
    }

    /// Ant `a` of slot `s` of the last step as a candidate.
    pub fn candidate(&self, s: usize, a: usize) -> Candidate<'_> {
        let i = s * self.spec.ants + a;
        Candidate {
            ant: a,
            x: self.ant_x(s, a),
            score: self.out.score[i],
        }
    }

    /// The final joint values of ant `a` of slot `s` in the last step.
    pub fn ant_x(&self, s: usize, a: usize) -> &[f32] {
        let (m, n) = (self.spec.ants, self.spec.n());
        let i = s * m + a;
        &self.out.x[i * n..(i + 1) * n]
    }

    /// The problems of the last walk, in slot order.
    pub fn last_active(&self) -> &[u32] {
        &self.last_active
    }

    /// Stops every problem in `ps` (solved elsewhere, for example by refinement;
    /// sorted or not).
    pub fn finish_many(&mut self, ps: &[usize], why: Termination) {
        for &p in ps {
            if self.states[p].status.is_none() {
                self.states[p].status = Some(why);
            }
        }
        let states = &self.states;
        self.active.retain(|&a| states[a as usize].status.is_none());
    }

    /// The best-so-far solution of problem `p`, decoded and evaluated in f64.
    pub fn best(&self, p: usize) -> Best {
        let s = &self.states[p];
        let digits = crate::kernel::spec::unpack_path(&s.best_path, self.spec.columns());
        let x = if self.params.local_steps > 0 {
            s.best_x.iter().map(|&v| v as f64).collect()
        } else {
            self.codec.decode(&digits)
        };
        let err = norm1(&self.chain.fk(&x), &self.targets[p]);
        Best {
            digits,
            x,
            err,
            f: s.best_f,
            iteration: s.best_iter,
        }
    }

    /// Runs until every problem stops, calling `each` after every iteration.
    pub fn run(&mut self, backend: &mut dyn Kernel, mut each: impl FnMut(&Colony)) -> Result<()> {
        if self.params.walk == Walk::Synchronous {
            backend.prepare(self.spec.clone())?;
        }
        while !self.done() {
            self.step(backend)?;
            each(self);
        }
        Ok(())
    }

    /// Prepares `backend` for this batch (done by [`Colony::run`]).
    pub fn prepare(&self, backend: &mut dyn Kernel) -> Result<()> {
        backend.prepare(self.spec.clone())
    }

    /// One iteration of every active problem: [`Colony::walk_rank`], then
    /// [`Colony::learn`] for every problem walked. For synchronous walks the backend
    /// must have been prepared for this batch.
    pub fn step(&mut self, backend: &mut dyn Kernel) -> Result<()> {
        if self.done() {
            return Ok(());
        }
        self.walk_rank(backend)?;
        self.learn(false);
        Ok(())
    }

    /// The first half of an iteration: every active problem's ants walk (and search
    /// locally), are ranked best first, the best-so-far is kept and the stopping
    /// rules are applied; the pheromone is left as it was, for [`Colony::learn`].
    pub fn walk_rank(&mut self, backend: &mut dyn Kernel) -> Result<()> {
        if self.done() {
            return Ok(());
        }
        self.iteration += 1;
        let it = self.iteration;
        let m = self.spec.ants;
        let words = self.spec.words();
        match self.params.walk {
            Walk::Synchronous => {
                let t = backend.walk(&self.pheromone, &self.active, it as u32, &mut self.out)?;
                self.time.add_walk(&t);
            }
            Walk::Sequential => {
                let t0 = Instant::now();
                self.walk_sequential();
                self.time.walk += t0.elapsed();
            }
        }
        let t0 = Instant::now();
        let lamarck = self.lamarck();
        let n = self.spec.n();
        let (params, stop) = (&self.params, self.stop);
        let codec = &self.codec;
        let out = &self.out;
        let secondary = self.secondary.as_deref();
        let active = &self.active;
        let max_iter = params.max_iter;
        let slots = self.active.len();
        self.ranked.resize(slots * m, 0);
        self.valid.resize(slots, 0);
        // Pair each active slot with its problem's state.
        let spec = &*self.spec;
        let mut work: Vec<(usize, &mut ProblemState, &mut [u64], &mut u32)> =
            Vec::with_capacity(slots);
        {
            let mut states = self.states.iter_mut().enumerate();
            let mut ranked = self.ranked.chunks_mut(m);
            let mut valid = self.valid.iter_mut();
            for (slot, &p) in self.active.iter().enumerate() {
                let (_, state) = states
                    .by_ref()
                    .find(|(i, _)| *i == p as usize)
                    .expect("active problems are sorted");
                let r = ranked.next().expect("one rank row per slot");
                let v = valid.next().expect("one count per slot");
                work.push((slot, state, r, v));
            }
        }
        work.par_iter_mut()
            .with_min_len(16)
            .for_each(|(slot, state, ranked, valid)| {
                let walked = &out.paths[*slot * m * words..(*slot + 1) * m * words];
                let sc = &out.score[*slot * m..(*slot + 1) * m];
                let xs = &out.x[*slot * m * n..(*slot + 1) * m * n];
                // With lazy ants only those up to the first converged one count.
                let m = spec.valid_ants(sc);
                **valid = m as u32;
                let ranked = &mut ranked[..m];
                let p = active[*slot] as usize;
                rank_ants(spec, sc, xs, secondary.map(|c| (c, p)), ranked);
                let g = ranked[0] as usize;
                state.iterations = it;
                if state.best_f == f32::NEG_INFINITY
                    || better(sc[g].f, sc[g].err, state.best_f, state.best_err)
                {
                    state.best_f = sc[g].f;
                    state.best_err = sc[g].err;
                    state.best_iter = it;
                    // The path the bookkeeping uses: the refined point's digits
                    // (Lamarckian), or the path as walked.
                    if lamarck {
                        codec.encode_packed32(&xs[g * n..(g + 1) * n], &mut state.best_path);
                    } else {
                        state
                            .best_path
                            .copy_from_slice(&walked[g * words..(g + 1) * words]);
                    }
                    state.best_x.copy_from_slice(&xs[g * n..(g + 1) * n]);
                }
                state.status = if stop.err_tol.is_some_and(|tol| state.best_err <= tol) {
                    Some(Termination::Converged)
                } else if it >= max_iter {
                    Some(Termination::MaxIterations)
                } else if stop.stall.is_some_and(|s| it - state.best_iter >= s) {
                    Some(Termination::Stalled)
                } else {
                    None
                };
            });
        drop(work);
        self.last_active.clone_from(&self.active);
        let states = &self.states;
        self.active.retain(|&p| states[p as usize].status.is_none());
        self.time.host += t0.elapsed();
        Ok(())
    }

    /// Sequential walks (§2.3 read literally): ant k walks on the pheromone left by
    /// ants 1..k−1 of its group, local-updating each edge as it goes.
    fn walk_sequential(&mut self) {
        let spec = &*self.spec;
        let (m, words, e) = (spec.ants, spec.words(), spec.table_len());
        let it = self.iteration as u32;
        let slots = self.active.len();
        self.out.resize(slots, m, words, spec.n());
        let rule = &self.rule;
        let local = self.params.local_update && self.params.learn;
        let mut tables: Vec<(u32, &mut [f32])> = Vec::with_capacity(slots);
        {
            let mut iter = self.pheromone.chunks_mut(e).enumerate();
            for &p in &self.active {
                let (_, t) = iter
                    .by_ref()
                    .find(|(i, _)| *i == p as usize)
                    .expect("sorted");
                tables.push((p, t));
            }
        }
        let n = spec.n();
        let out = &mut self.out;
        tables
            .par_iter_mut()
            .zip(out.paths.par_chunks_mut(m * words))
            .zip(out.x.par_chunks_mut(m * n).zip(out.score.par_chunks_mut(m)))
            .for_each(|(((p, table), paths), (xs, scores))| {
                let target = &spec.targets[*p as usize];
                for a in 0..m {
                    let path = &mut paths[a * words..(a + 1) * words];
                    scores[a] = walk_ant(
                        spec,
                        table,
                        target,
                        ant_key(spec.seed, spec.keys[*p as usize], it, a as u32),
                        path,
                        &mut xs[a * n..(a + 1) * n],
                    );
                    if local {
                        rule.local_update(table, path);
                    }
                }
            });
    }
}
