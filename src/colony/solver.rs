//! The colony loop (§2.3, steps 1–6) over a batch of P independent problems.
//!
//! Each problem has its own pheromone, best-so-far and stopping state. One
//! iteration: every problem's group of m ants walks (on a [`Backend`] for
//! synchronous walks, on the host for sequential ones), then the host applies the
//! local updates (eq. 7), picks the group's best ant, asks the fuzzy controller
//! for Q, applies the global update (eq. 8) and checks stopping.
//!
//! # References
//! The paper: eqs. (4)–(8), Table 1, §2.3.

use super::encoding::Codec;
use super::fuzzy::FuzzyQ;
use super::params::{ColonyParams, Reinforce, Walk};
use super::pheromone::UpdateRule;
use super::rng::{ant_key, seed32};
use super::walk::{MAX_VARS, WalkSpec, walk_ant};
use crate::backend::{Backend, WalkOutput, WalkTiming};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::problem::norm1;
use crate::robot::FreeChain;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Why a problem stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Termination {
    /// Its best error met the requested tolerance.
    Converged,
    /// Max_Iter iterations ran.
    MaxIterations,
    /// No improvement for the requested number of iterations.
    Stalled,
}

/// When problems stop early (the paper runs to Max_Iter).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StopRule {
    /// Stop a problem once its best `‖A − T‖₁` (f32, as the ants see it) is at most this.
    pub err_tol: Option<f32>,
    /// Stop a problem after this many iterations without improvement.
    pub stall: Option<usize>,
}

/// The number of joints inside their limits, `Σ C_i`, recovered from F and the error
/// (F = 1/(1 + err) + Σ C_i).
#[inline]
pub fn in_limits(f: f32, err: f32) -> i32 {
    (f - 1.0 / (1.0 + err)).round() as i32
}

/// Whether ant a is better than ant b: higher F, compared as (Σ C_i, then smaller
/// error). That orders exactly as F does in real arithmetic, without f32's rounding of
/// F near n + 1, where the bonus leaves the error few bits.
#[inline]
pub fn better(fa: f32, ea: f32, fb: f32, eb: f32) -> bool {
    rank_order(fa, ea, fb, eb) == std::cmp::Ordering::Less
}

/// Ordering of ants, best first (see [`better`]).
#[inline]
pub fn rank_order(fa: f32, ea: f32, fb: f32, eb: f32) -> std::cmp::Ordering {
    in_limits(fb, eb)
        .cmp(&in_limits(fa, ea))
        .then(ea.total_cmp(&eb))
}

/// One problem's state.
#[derive(Clone, Debug)]
pub struct ProblemState {
    /// Best-so-far packed path.
    pub best_path: Vec<u32>,
    /// Its F (f32, from the walk).
    pub best_f: f32,
    /// Its `‖A − T‖₁` in f32.
    pub best_err: f32,
    /// Iteration (1-based) at which it was found.
    pub best_iter: usize,
    /// Iterations run.
    pub iterations: usize,
    /// Set once the problem stops.
    pub status: Option<Termination>,
}

/// Where the time of a run went.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct TimeSplit {
    /// In the backend's walk (kernel or CPU walk).
    pub walk: Duration,
    /// Uploading pheromone and parameters.
    pub upload: Duration,
    /// Reading paths and F back.
    pub readback: Duration,
    /// Host bookkeeping: local and global updates, fuzzy Q, best-so-far, stopping.
    pub host: Duration,
}

impl TimeSplit {
    fn add_walk(&mut self, t: &WalkTiming) {
        self.walk += t.kernel;
        self.upload += t.upload;
        self.readback += t.readback;
    }
}

/// The best solution of one problem, evaluated in f64.
#[derive(Clone, Debug)]
pub struct Best {
    /// Digits of the path.
    pub digits: Vec<u8>,
    /// Decoded free variables.
    pub x: Vec<f64>,
    /// `‖A − T‖₁` in f64.
    pub err: f64,
    /// F in f32 as the colony saw it.
    pub f: f32,
    /// Iteration it was found.
    pub iteration: usize,
}

/// A batch of colonies advancing together.
pub struct Colony {
    params: ColonyParams,
    chain: FreeChain,
    codec: Codec,
    fuzzy: FuzzyQ,
    rule: UpdateRule,
    spec: Arc<WalkSpec>,
    targets: Vec<Iso>,
    pheromone: Vec<f32>,
    states: Vec<ProblemState>,
    active: Vec<u32>,
    last_active: Vec<u32>,
    out: WalkOutput,
    iteration: usize,
    stop: StopRule,
    time: TimeSplit,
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
            targets: targets.iter().map(Iso::to_f32).collect(),
            keys: (0..targets.len() as u64).map(super::rng::row_key).collect(),
        };
        let fuzzy = FuzzyQ::new(params.fuzzy, params.max_iter, n as f64 + 1.0)?;
        let rule = UpdateRule {
            model: params.pheromone,
            columns: spec.columns(),
            local_keep: (1.0 - params.rho) as f32,
            local_add: (params.rho * params.tau) as f32,
            global_keep: (1.0 - params.alpha) as f32,
            evaporate_rows: params.evaporate_rows,
            bounds: params.bounds.map(|[lo, hi]| {
                // τmin of digit i (0 = most significant) of each variable: lo · taper^((d−1−i)/(d−1)).
                let d = params.d;
                let lower = (0..spec.columns())
                    .map(|c| {
                        (lo * params.taper.powf((d - 1 - c % d) as f64 / (d - 1) as f64)) as f32
                    })
                    .collect();
                (lower, hi as f32)
            }),
        };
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
            iteration: 0,
            stop,
            time: TimeSplit::default(),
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
        Arc::make_mut(&mut self.spec).keys = rows.iter().map(|&r| super::rng::row_key(r)).collect();
        Ok(self)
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
        let digits = super::walk::unpack_path(&s.best_path, self.spec.columns());
        let x = self.codec.decode(&digits);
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
    pub fn run(&mut self, backend: &mut dyn Backend, mut each: impl FnMut(&Colony)) -> Result<()> {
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
    pub fn prepare(&self, backend: &mut dyn Backend) -> Result<()> {
        backend.prepare(self.spec.clone())
    }

    /// One iteration of every active problem. For synchronous walks the backend must
    /// have been prepared for this batch.
    pub fn step(&mut self, backend: &mut dyn Backend) -> Result<()> {
        if self.done() {
            return Ok(());
        }
        self.iteration += 1;
        let it = self.iteration;
        let m = self.spec.ants;
        let words = self.spec.words();
        let e = self.spec.table_len();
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
        let local = self.params.local_update && self.params.walk == Walk::Synchronous;
        let (rule, fuzzy, params, stop) = (&self.rule, &self.fuzzy, &self.params, self.stop);
        let out = &self.out;
        let max_iter = params.max_iter;
        // Pair each active slot with its problem's table and state.
        let mut work: Vec<(usize, &mut [f32], &mut ProblemState)> =
            Vec::with_capacity(self.active.len());
        {
            let mut tables = self
                .pheromone
                .chunks_mut(e)
                .zip(self.states.iter_mut())
                .enumerate();
            for (slot, &p) in self.active.iter().enumerate() {
                let (_, (table, state)) = tables
                    .by_ref()
                    .find(|(i, _)| *i == p as usize)
                    .expect("active problems are sorted");
                work.push((slot, table, state));
            }
        }
        work.par_iter_mut()
            .with_min_len(16)
            .for_each(|(slot, table, state)| {
                let paths = &out.paths[*slot * m * words..(*slot + 1) * m * words];
                let fs = &out.f[*slot * m..(*slot + 1) * m];
                let errs = &out.err[*slot * m..(*slot + 1) * m];
                if local {
                    for a in 0..m {
                        rule.local_update(table, &paths[a * words..(a + 1) * words]);
                    }
                }
                // Group best by (Σ C_i, then error), lowest index on ties (see `better`).
                let mut g = 0;
                let mut gk = in_limits(fs[0], errs[0]);
                for a in 1..m {
                    let k = in_limits(fs[a], errs[a]);
                    if k > gk || (k == gk && errs[a] < errs[g]) {
                        g = a;
                        gk = k;
                    }
                }
                let group = &paths[g * words..(g + 1) * words];
                state.iterations = it;
                if state.best_f == f32::NEG_INFINITY
                    || better(fs[g], errs[g], state.best_f, state.best_err)
                {
                    state.best_f = fs[g];
                    state.best_err = errs[g];
                    state.best_iter = it;
                    state.best_path.copy_from_slice(group);
                }
                let q = fuzzy.q(it as f64, fs[g] as f64) as f32;
                // Rank-based extra deposits (AS_rank): the r-th best other ant of the
                // group gets Q·(k − r)/(k + 1), r = 1..k−1, before the best's own update.
                if params.rank > 1 {
                    let mut order: Vec<(i32, f32, usize)> = (0..m)
                        .map(|a| (in_limits(fs[a], errs[a]), errs[a], a))
                        .collect();
                    order.sort_by(|x, y| {
                        y.0.cmp(&x.0).then(x.1.total_cmp(&y.1)).then(x.2.cmp(&y.2))
                    });
                    for (r, &(_, _, a)) in order.iter().enumerate().skip(1).take(params.rank - 1) {
                        let w = (params.rank - r) as f32 / (params.rank + 1) as f32;
                        rule.deposit(table, &paths[a * words..(a + 1) * words], q * w);
                    }
                }
                match params.reinforce {
                    Reinforce::GroupBest => rule.global_update(table, group, q),
                    Reinforce::BestSoFar => rule.global_update(table, &state.best_path, q),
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
        self.out.resize(slots, m, words);
        let rule = &self.rule;
        let local = self.params.local_update;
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
        let out = &mut self.out;
        tables
            .par_iter_mut()
            .zip(out.paths.par_chunks_mut(m * words))
            .zip(out.f.par_chunks_mut(m).zip(out.err.par_chunks_mut(m)))
            .for_each(|(((p, table), paths), (fs, errs))| {
                let target = &spec.targets[*p as usize];
                for a in 0..m {
                    let path = &mut paths[a * words..(a + 1) * words];
                    let (f, err) = walk_ant(
                        spec,
                        table,
                        target,
                        ant_key(spec.seed, spec.keys[*p as usize], it, a as u32),
                        path,
                    );
                    if local {
                        rule.local_update(table, path);
                    }
                    fs[a] = f;
                    errs[a] = err;
                }
            });
    }
}
