//! Batch IK as users need it: the memetic colony (on any backend) walks, and every
//! ant improves its own point by a few f32 Levenberg–Marquardt steps in the kernel;
//! the colony learns from the refined ants and yields them, best first, as
//! candidates. The strategy here decides what is finished: it polishes the best
//! distinct candidates of each pose in f64 (a few LM iterations, joint limits by an
//! active set), keeps the converged and distinct ones, and stops a pose as soon as it
//! has its solutions.

use crate::colony::{Colony, ColonyParams, StopRule, Termination};
use crate::error::{Error, Result};
use crate::kernel::Backend;
use crate::math::Iso;
use crate::problem::Tolerance;
use crate::refine::{LmOptions, LmStat, euclidean, lm_in_place, toward_in_place};
use crate::robot::MAX_VARS;
use crate::robot::{FreeChain, JointKind};
use rayon::prelude::*;

mod outcome;

pub use outcome::{Outcome, Solution, Status};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Local refinement after the colony.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Refine {
    /// The colony alone (its ants' own points, f32).
    None,
    /// Levenberg–Marquardt in f64 from the colony's best ants.
    Lm,
}

/// Where the colony's ants start from, for the ablation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Starts {
    /// The colony: the pheromone learns from the refined ants across iterations.
    Colony,
    /// Random multistart: the same kernel with the pheromone uniform every iteration.
    Random,
}

/// Which of a pose's solutions come first (and, with one solution, which is
/// returned). Every preference but `First` collects up to [`SolveOptions::pool`]
/// distinct solutions of the pose before choosing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Prefer {
    /// The solutions in the order found (best error first): the fastest.
    First,
    /// Smallest Euclidean joint distance to the pose's seed, else to
    /// [`SolveOptions::reference`] (TRAC-IK's `Distance`).
    Closest,
    /// Largest margin: the smallest distance of a joint to one of its limits, as a
    /// fraction of its range.
    Margin,
    /// Largest manipulability √det(J·Jᵀ) (J the 6×n geometric Jacobian; TRAC-IK's
    /// `Manip1`).
    Manipulability,
}

impl Prefer {
    /// The preference for the first pose of a trajectory when it has no seed:
    /// `closest` has nothing to be close to and becomes `first`.
    pub fn unseeded(self) -> Prefer {
        match self {
            Prefer::Closest => Prefer::First,
            p => p,
        }
    }
}

/// A trajectory's step between two joint vectors: the largest change of one joint
/// (not modulo 2π: a turn by 2π is a step).
pub fn largest_step(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// What `solve` does for every pose.
#[derive(Clone, Debug)]
pub struct SolveOptions {
    /// Colony parameters (its `max_iter` is the most colony iterations per pose; its
    /// `local_steps` the f32 LM steps of every ant in the kernel).
    pub colony: ColonyParams,
    /// Position tolerance (robot units).
    pub pos_tol: f64,
    /// Rotation tolerance (rad).
    pub rot_tol: f64,
    /// Per-axis tolerances in the target's frame instead of `pos_tol` and `rot_tol`
    /// (x, y, z, rx, ry, rz; infinite = free: a partial pose), see
    /// [`Tolerance::Axes`].
    pub axes: Option<[f64; 6]>,
    /// Solutions wanted per pose.
    pub solutions: usize,
    /// Refinement.
    pub refine: Refine,
    /// Two solutions are the same when no joint differs by more than this (rad for
    /// revolute joints, compared modulo 2π; robot units for prismatic ones).
    pub distinct: f64,
    /// f64 LM iterations of the host's polish of one candidate.
    pub lm_iter: usize,
    /// Candidates polished per pose and colony iteration (for K solutions, `polish·K`).
    pub polish: usize,
    /// With `solutions > 1`: after every iteration the pheromone on the digits of each
    /// solution found is multiplied by this (1 = no repulsion).
    pub repel: f64,
    /// f64 LM iterations of the last polish of a pose that found no solution (its
    /// best attempt, so that a best approximation is a local optimum).
    pub final_iter: usize,
    /// With `solutions > 1`, and with [`Prefer::Closest`] for a pose whose seed did
    /// not converge: branch hops (not for the other preferences' pool, whose
    /// candidates the colony's ants spread better over a redundant arm's self-motion
    /// set: the hops made `margin` and `manipulability` choose worse). Every new
    /// solution of a pose
    /// seeds one f64 LM run (`seed_iter` iterations) per revolute joint, from the
    /// solution with that joint turned by π (then wrapped into its limits where it
    /// can be), and every run that converges to a new solution hops again. The
    /// branches of a 6R arm differ by such turns (shoulder, elbow, wrist flip) with
    /// the other joints following; the colony's ants find the first branches, the
    /// hops the small basins they rarely land in.
    pub hops: bool,
    /// With `solutions > 1`: stop a pose that has at least one solution after this many
    /// colony iterations in a row without a new one.
    pub patience: usize,
    /// Seed.
    pub seed: u64,
    /// When set (for example by a Ctrl-C handler), solving stops at the next colony
    /// iteration with [`Error::Interrupted`].
    pub cancel: Option<Arc<AtomicBool>>,
    /// Which solutions come first.
    pub prefer: Prefer,
    /// With [`Prefer::Closest`]: the free joints to be close to where a pose has no
    /// seed.
    pub reference: Option<Vec<f64>>,
    /// With a preference other than `First`: distinct solutions collected per pose
    /// before choosing.
    pub pool: usize,
    /// With a preference other than `First`: the colony ranks its converged ants by
    /// the preference ([`Colony::with_secondary`]), so that the pheromone learns
    /// towards preferred solutions (the preference as a secondary term of F). Off by
    /// default: measured, it moves the chosen solutions' objective by less than 3 %
    /// (the pool fills within an iteration or two, before learning can act).
    pub prefer_in_f: bool,
    /// A time budget per pose: each pose is charged, for every colony iteration it
    /// takes part in, its share of that iteration's CPU time (the iteration's wall
    /// time × the worker threads ÷ the poses in it), and stops once its charge
    /// reaches the budget, with what it has found (as TRAC-IK's timeout; answers then
    /// depend on the machine's speed). With a preference other than `First` the pose
    /// collects distinct solutions until the budget (or [`ALL`] of them, or
    /// `patience`) ends its search, instead of `pool`.
    pub budget: Option<std::time::Duration>,
    /// f64 LM iterations from a pose's seed, its first start.
    pub seed_iter: usize,
    /// A seed that does not converge biases its pose's pheromone: in every column the
    /// values of the digits other than the seed's are multiplied by this.
    pub seed_focus: f64,
    /// With [`Prefer::Closest`]: rounds of [`toward_in_place`] that move the chosen
    /// solution towards the seed (or the reference) while it keeps meeting the
    /// tolerances (0 = none). For a redundant arm this finds the nearest point of the
    /// self-motion set that the LM landed on; for a non-redundant one it uses the
    /// tolerances' slack near a singularity. And a seed that converges gets one more
    /// start, its solution mirrored through the seed (`2·seed − q`), which finds the
    /// nearer of two branches that are close to each other (near an elbow
    /// singularity) when the LM from the seed went to the farther.
    pub toward: usize,
}

impl SolveOptions {
    /// Defaults: the memetic colony (8 ants a pose, Gray range encoding with 4 digits,
    /// positional pheromone, up to 16 f32 LM steps an ant (an ant whose squared error
    /// fell by less than 10 % over two steps stops), Lamarckian deposits by the 2
    /// best with α = 0.1, at most 64 iterations), the 2 best distinct candidates of
    /// every iteration polished by up to 3 f64 LM iterations; 1e-5 and 1e-4 rad.
    pub fn new() -> Self {
        let colony = ColonyParams {
            preset: "solve".into(),
            ants: 8,
            rank: 2,
            d: 4,
            alpha: 0.1,
            max_iter: 64,
            local_steps: 16,
            ls_stall: 0.9,
            ..ColonyParams::tuned()
        };
        SolveOptions {
            colony,
            pos_tol: 1e-5,
            rot_tol: 1e-4,
            axes: None,
            solutions: 1,
            refine: Refine::Lm,
            distinct: 1e-3,
            lm_iter: 3,
            polish: 2,
            final_iter: 100,
            repel: 1.0,
            patience: 3,
            hops: true,
            seed: 1,
            cancel: None,
            prefer: Prefer::First,
            reference: None,
            pool: 8,
            prefer_in_f: false,
            budget: None,
            seed_iter: 20,
            seed_focus: 0.25,
            toward: 16,
        }
    }

    /// Every distinct solution found within the budget: [`ALL`] solutions wanted, and
    /// a pose stops after [`ALL_PATIENCE`] colony iterations in a row without a new
    /// one (with branch hops, the recall measured in the README).
    pub fn all_solutions(mut self) -> Self {
        self.solutions = ALL;
        self.patience = ALL_PATIENCE;
        self
    }

    /// Sets where the ants start: [`Starts::Random`] keeps the pheromone uniform.
    pub fn with_starts(mut self, starts: Starts) -> Self {
        self.colony.learn = starts == Starts::Colony;
        self
    }

    /// When a pose counts as solved: per-axis tolerances where `axes` is set, else
    /// `pos_tol` and `rot_tol`.
    pub fn tolerance(&self) -> Tolerance {
        match self.axes {
            Some(a) => Tolerance::Axes(a),
            None => Tolerance::Pose {
                pos: self.pos_tol,
                rot: self.rot_tol,
            },
        }
    }

    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        Tolerance::Pose {
            pos: self.pos_tol,
            rot: self.rot_tol,
        }
        .validate()?;
        self.tolerance().validate()?;
        if !(self.distinct.is_finite() && self.distinct > 0.0) {
            return Err(Error::param(
                "distinct",
                self.distinct,
                "must be a positive number",
            ));
        }
        if !(self.repel.is_finite() && self.repel > 0.0 && self.repel <= 1.0) {
            return Err(Error::param("repel", self.repel, "must be in (0, 1]"));
        }
        if self.solutions == 0 || self.solutions > 64 {
            return Err(Error::param(
                "solutions",
                self.solutions,
                "must be in 1..=64",
            ));
        }
        if let Some(b) = self.budget
            && b.is_zero()
        {
            return Err(Error::param("budget-ms", 0, "must be positive"));
        }
        if self.pool == 0 || self.pool > 64 {
            return Err(Error::param("pool", self.pool, "must be in 1..=64"));
        }
        if self.polish == 0 || self.polish * self.wanted() > MAX_TRIED {
            return Err(Error::param(
                "polish",
                self.polish,
                format!(
                    "must be at least 1, with polish × solutions (× pool with a preference) ≤ {MAX_TRIED}"
                ),
            ));
        }
        if !(self.seed_focus.is_finite() && self.seed_focus > 0.0 && self.seed_focus <= 1.0) {
            return Err(Error::param(
                "seed-focus",
                self.seed_focus,
                "must be in (0, 1]",
            ));
        }
        if let Some(r) = &self.reference
            && let Some(k) = r.iter().position(|v| !v.is_finite())
        {
            return Err(Error::param(
                "reference",
                r[k],
                format!("joint {} is not finite", k + 1),
            ));
        }
        self.colony.validate()
    }

    /// Distinct solutions a pose collects before it stops: `solutions`, or with a
    /// preference at least `pool`.
    pub fn wanted(&self) -> usize {
        if self.prefer == Prefer::First {
            self.solutions
        } else if self.budget.is_some() {
            ALL
        } else {
            self.solutions.max(self.pool)
        }
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self::new()
    }
}

/// Most candidates polished per pose and iteration.
pub const MAX_TRIED: usize = 128;

/// Most solutions of one pose; `solutions = ALL` asks for every distinct solution
/// found within the budget (`--solutions all`, see [`SolveOptions::all_solutions`]).
pub const ALL: usize = 64;

/// The patience of [`SolveOptions::all_solutions`].
pub const ALL_PATIENCE: usize = 8;

/// The outcome of one pose.
#[derive(Clone, Debug)]
pub struct PoseOutcome {
    /// Best first; when nothing converged, the single best attempt.
    pub solutions: Vec<Solution>,
    /// Colony iterations used.
    pub iterations: usize,
    /// LM iterations spent over all starts.
    pub lm_iterations: usize,
}

impl PoseOutcome {
    /// Whether the best solution meets the tolerances.
    pub fn converged(&self) -> bool {
        self.solutions.first().is_some_and(|s| s.converged)
    }
}

/// The distance of joint k's values `a` and `b` (modulo 2π for a revolute joint).
#[inline]
fn joint_distance_1(chain: &FreeChain, k: usize, a: f64, b: f64) -> f64 {
    let d = a - b;
    match chain.joint(k).kind {
        JointKind::Revolute => {
            let w = d.rem_euclid(std::f64::consts::TAU);
            w.min(std::f64::consts::TAU - w)
        }
        JointKind::Prismatic => d.abs(),
    }
}

/// Joint-space distance used to tell solutions apart.
pub fn joint_distance(chain: &FreeChain, a: &[f64], b: &[f64]) -> f64 {
    (0..a.len())
        .map(|k| joint_distance_1(chain, k, a[k], b[k]))
        .fold(0.0, f64::max)
}

/// One pose's progress: solutions found, the best attempt, counters. Fixed-size
/// joint vectors, so the per-pose work does not allocate but to keep a solution.
struct Work {
    sols: Vec<([f64; MAX_VARS], LmStat)>,
    best: Option<([f64; MAX_VARS], LmStat)>,
    lm_iterations: usize,
    iterations: usize,
    /// Colony iterations in a row that found no new solution.
    barren: usize,
    /// Seconds charged against the budget.
    spent: f64,
    done: bool,
}

impl Work {
    fn new() -> Self {
        Work {
            sols: Vec::new(),
            best: None,
            lm_iterations: 0,
            iterations: 0,
            barren: 0,
            spent: 0.0,
            done: false,
        }
    }

    /// Keeps a refined point as the best attempt if it is, and as a solution if it
    /// converged and is distinct from those found.
    fn consider(
        &mut self,
        chain: &FreeChain,
        x: &[f64; MAX_VARS],
        st: LmStat,
        opts: &SolveOptions,
    ) {
        let n = chain.n();
        self.lm_iterations += st.iterations;
        // The best attempt: converged first (then by the tolerance-scaled score), else
        // the smallest squared 6-vector error, the objective the LM minimises.
        let key = |s: &LmStat| {
            if s.converged {
                (0, score(s, opts))
            } else {
                (1, s.pos_err * s.pos_err + s.rot_err * s.rot_err)
            }
        };
        if self.best.as_ref().is_none_or(|b| {
            let (a, c) = (key(&st), key(&b.1));
            a.0 < c.0 || (a.0 == c.0 && a.1 < c.1)
        }) {
            self.best = Some((*x, st));
        }
        if st.converged
            && self
                .sols
                .iter()
                .all(|q| joint_distance(chain, &q.0[..n], &x[..n]) > opts.distinct)
        {
            self.sols.push((*x, st));
        }
    }
}

/// The preference as the colony's secondary order of converged ants (see
/// [`SolveOptions::prefer_in_f`]): a non-negative cost, smaller first — the joint
/// distance to the pose's seed or the reference (`closest`), 1 − the margin, or
/// 1/(1 + manipulability).
fn secondary<'a>(
    chain: &FreeChain,
    poses: usize,
    seed_of: &dyn Fn(usize) -> Option<&'a [f64]>,
    opts: &SolveOptions,
) -> Option<crate::colony::Secondary> {
    if !opts.prefer_in_f || opts.prefer == Prefer::First {
        return None;
    }
    let n = chain.n();
    let f64s = move |x: &[f32]| -> [f64; MAX_VARS] {
        let mut v = [0.0; MAX_VARS];
        for (a, b) in v.iter_mut().zip(x) {
            *a = *b as f64;
        }
        v
    };
    let chain = chain.clone();
    Some(match opts.prefer {
        Prefer::First => return None,
        Prefer::Closest => {
            let refs: Vec<Vec<f64>> = (0..poses)
                .map(|p| {
                    seed_of(p)
                        .or(opts.reference.as_deref())
                        .map_or_else(|| vec![0.0; n], <[f64]>::to_vec)
                })
                .collect();
            Arc::new(move |p, x| {
                x.iter()
                    .zip(&refs[p])
                    .map(|(a, b)| (*a as f64 - b) * (*a as f64 - b))
                    .sum::<f64>()
                    .sqrt() as f32
            })
        }
        Prefer::Margin => Arc::new(move |_, x| (1.0 - margin(&chain, &f64s(x)[..n])) as f32),
        Prefer::Manipulability => {
            Arc::new(move |_, x| (1.0 / (1.0 + manipulability(&chain, &f64s(x)[..n]))) as f32)
        }
    })
}

/// Moves every revolute joint of `x` by the multiple of 2π, within its limits, that
/// brings it nearest its goal: `goal(lo, hi)` where that gives one, else `r[k]`. The
/// pose is the same.
fn wrap_toward(
    chain: &FreeChain,
    x: &mut [f64],
    goal: impl Fn(f64, f64) -> Option<f64>,
    r: &[f64],
) {
    let tau = std::f64::consts::TAU;
    for (k, v) in x.iter_mut().enumerate() {
        let j = chain.joint(k);
        if j.kind != JointKind::Revolute {
            continue;
        }
        let [lo, hi] = j.limits;
        let g = goal(lo, hi).unwrap_or_else(|| r[k]);
        let m = ((g - *v) / tau).round();
        let best = [m - 1.0, m, m + 1.0]
            .into_iter()
            .map(|m| *v + m * tau)
            .filter(|u| *u >= lo && *u <= hi)
            .min_by(|a, b| (a - g).abs().total_cmp(&(b - g).abs()));
        if let Some(u) = best {
            *v = u;
        }
    }
}

/// `v` turned by π into `[lo, hi]` (+π, else −π); `None` where neither fits.
fn turned(v: f64, [lo, hi]: [f64; 2]) -> Option<f64> {
    let pi = std::f64::consts::PI;
    [v + pi, v - pi].into_iter().find(|u| *u >= lo && *u <= hi)
}

/// Branch hops from the solutions `w.sols[from..]` (see [`SolveOptions::hops`]): from
/// each, one start per revolute joint turned by π, and one per three consecutive
/// revolute joints flipped as a spherical wrist flips (`q_k ± π, −q_{k+1}, q_{k+2} ±
/// π`, exact where the three axes meet at right angles), each polished by f64 LM.
fn hop(
    chain: &FreeChain,
    target: &Iso,
    w: &mut Work,
    from: usize,
    want: usize,
    lm: &LmOptions,
    opts: &SolveOptions,
) {
    let n = chain.n();
    let mut i = from;
    while i < w.sols.len() && w.sols.len() < want {
        let base = w.sols[i].0;
        for k in 0..2 * n {
            if w.sols.len() >= want {
                break;
            }
            let Some(mut x) = hop_start(chain, &base, k) else {
                continue;
            };
            let st = lm_in_place(chain, target, &mut x[..n], lm);
            w.consider(chain, &x, st, opts);
        }
        i += 1;
    }
}

/// Hop `k` from `base`: for k < n joint k turned by π, else the wrist flip of joints
/// j = k − n, j + 1, j + 2; `None` where the joints are not revolute or a turn does
/// not fit the limits.
fn hop_start(chain: &FreeChain, base: &[f64; MAX_VARS], k: usize) -> Option<[f64; MAX_VARS]> {
    let n = chain.n();
    let revolute = |k: usize| chain.joint(k).kind == JointKind::Revolute;
    let mut x = *base;
    if k < n {
        if !revolute(k) {
            return None;
        }
        x[k] = turned(base[k], chain.joint(k).limits)?;
    } else {
        let j = k - n;
        if j + 2 >= n || !(j..j + 3).all(revolute) {
            return None;
        }
        x[j] = turned(base[j], chain.joint(j).limits)?;
        x[j + 2] = turned(base[j + 2], chain.joint(j + 2).limits)?;
        let [lo, hi] = chain.joint(j + 1).limits;
        x[j + 1] = (-base[j + 1]).clamp(lo, hi);
    }
    Some(x)
}

fn score(r: &LmStat, o: &SolveOptions) -> f64 {
    // A free part's error is 0 whatever its scale.
    let (p, q) = o.tolerance().scales();
    r.pos_err / p.unwrap_or(1.0) + r.rot_err / q.unwrap_or(1.0)
}

/// The smallest finite tolerance of a pose's axes (both parts).
fn finest(o: &SolveOptions) -> f64 {
    let (p, q) = o.tolerance().scales();
    p.into_iter().chain(q).fold(f64::INFINITY, f64::min)
}

/// Bytes of memory a batch of `batch` poses needs, roughly (the colony's pheromone
/// and walk buffers, on the host and, for the GPU backend, again on the device).
pub fn estimate_batch_bytes(chain: &FreeChain, opts: &SolveOptions, batch: usize) -> u64 {
    let n = chain.n() as u64;
    let p = &opts.colony;
    let columns = p.d as u64 * n;
    let words = columns.div_ceil(8);
    let table = columns * crate::kernel::spec::block(p.pheromone) as u64 * 4;
    let ants = p.ants as u64;
    let per_pose = 2 * (table + ants * (words * 4 + 8)) + 512 + opts.solutions as u64 * n * 16;
    per_pose.saturating_mul(batch as u64)
}

/// Solves every target; the result is in target order. Target k is keyed as row k
/// (see [`solve_rows`]).
pub fn solve_batch(
    chain: &FreeChain,
    targets: &[Iso],
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<Vec<PoseOutcome>> {
    let rows: Vec<u64> = (0..targets.len() as u64).collect();
    solve_rows(chain, targets, &rows, opts, backend)
}

/// Where the time of a solve went.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct SolveTime {
    /// The colony: device (or CPU walk), uploads, read-back and host bookkeeping.
    pub colony: crate::colony::TimeSplit,
    /// The host's f64 polish of the candidates and the stopping decisions.
    pub polish: std::time::Duration,
}

/// Solves every target, target k being row `rows[k]` of the whole run: a pose's
/// random numbers depend on the seed and its row only, so its answer is the same
/// whatever batch it is solved in, on any number of threads.
pub fn solve_rows(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<Vec<PoseOutcome>> {
    solve_rows_timed(chain, targets, rows, opts, backend).map(|(o, _)| o)
}

/// [`solve_rows`], also saying where the time went.
pub fn solve_rows_timed(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    solve_seeded(chain, targets, rows, None, opts, backend)
}

/// [`solve_rows_timed`] with a seed per target: `seeds` holds `n` free-joint values
/// per target (`targets.len() · n` in all), a row of NaN meaning none. A pose's seed
/// is its first start (up to `seed_iter` f64 LM iterations, within the limits); a
/// seed that converges is a solution (with [`Prefer::Closest`] the pose is then
/// done), and one that does not biases the pose's pheromone towards its digits (see
/// [`SolveOptions::seed_focus`]). It is also the reference of [`Prefer::Closest`].
/// A seed outside the joint limits is an error.
pub fn solve_seeded(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    seeds: Option<&[f64]>,
    opts: &SolveOptions,
    backend: &mut dyn Backend,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    opts.validate()?;
    if targets.is_empty() {
        return Ok((Vec::new(), SolveTime::default()));
    }
    let n = chain.n();
    let seed_of = |p: usize| -> Option<&[f64]> {
        let r = &seeds?[p * n..(p + 1) * n];
        r.iter().all(|v| !v.is_nan()).then_some(r)
    };
    if let Some(s) = seeds {
        if s.len() != targets.len() * n {
            return Err(Error::param(
                "seeds",
                s.len(),
                format!("need {n} values for each of the {} targets", targets.len()),
            ));
        }
        for p in 0..targets.len() {
            let Some(x) = seed_of(p) else { continue };
            for (k, &v) in x.iter().enumerate() {
                let [lo, hi] = chain.joint(k).limits;
                if !(v.is_finite() && v >= lo && v <= hi) {
                    return Err(Error::param(
                        "seed",
                        v,
                        format!(
                            "row {}: free joint {} must be finite and within its limits [{lo}, {hi}]",
                            rows[p],
                            k + 1
                        ),
                    ));
                }
            }
        }
    }
    if let Some(r) = &opts.reference
        && r.len() != n
    {
        return Err(Error::param(
            "reference",
            r.len(),
            format!("need one value for each of the {n} free joints"),
        ));
    }
    if opts.prefer == Prefer::Closest
        && opts.reference.is_none()
        && (0..targets.len()).any(|p| seed_of(p).is_none())
    {
        return Err(Error::param(
            "prefer",
            "closest",
            "needs a seed for every pose or a reference",
        ));
    }
    // What `closest` is close to: the pose's seed, else the reference (checked above).
    let closest_ref = |p: usize| -> &[f64] {
        seed_of(p)
            .or(opts.reference.as_deref())
            .expect("checked: a seed or a reference")
    };
    let want = opts.wanted();
    let mut polish = std::time::Duration::ZERO;
    let cancelled = || {
        opts.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    };
    let stop = match opts.refine {
        Refine::None => StopRule {
            err_tol: Some(finest(opts) as f32),
            stall: None,
        },
        Refine::Lm => StopRule::default(),
    };
    // An ant's local search is done once its error is well inside the tolerances;
    // the f64 polish takes it the rest of the way.
    let mut params = opts.colony.clone();
    let t = 0.1 * finest(opts);
    params.ls_done = params.ls_done.max(t * t);
    // One solution a pose: the ants after the first that converged are not needed.
    params.lazy = want == 1 && params.local_steps > 0;
    let mut colony = Colony::new(params, chain.clone(), targets.to_vec(), opts.seed, stop)?
        .with_rows(rows)?
        .with_tolerance(&opts.tolerance())
        .with_secondary(secondary(chain, targets.len(), &seed_of, opts));
    colony.prepare(backend)?;
    let lm = LmOptions {
        max_iter: opts.lm_iter,
        tol: opts.tolerance(),
        clamp: true,
        ..LmOptions::default()
    };
    let hop_lm = LmOptions {
        max_iter: opts.seed_iter,
        ..lm
    };
    let mut work: Vec<Work> = (0..targets.len()).map(|_| Work::new()).collect();
    let per_round = opts.polish * want;
    // Seeds first: each is its pose's first start, in f64.
    if seeds.is_some() && opts.refine == Refine::Lm {
        let t0 = std::time::Instant::now();
        let seed_lm = LmOptions {
            max_iter: opts.seed_iter,
            ..lm
        };
        work.par_iter_mut().enumerate().for_each(|(p, w)| {
            let Some(s) = seed_of(p) else { return };
            let mut x = [0.0f64; MAX_VARS];
            x[..n].copy_from_slice(s);
            let st = lm_in_place(chain, &targets[p], &mut x[..n], &seed_lm);
            w.consider(chain, &x, st, opts);
            let closest = st.converged && opts.prefer == Prefer::Closest;
            if closest && opts.toward > 0 {
                // The solution mirrored through the seed: a second start on the
                // seed's other side.
                let mut y = [0.0f64; MAX_VARS];
                for k in 0..n {
                    y[k] = 2.0 * s[k] - x[k];
                }
                let st = lm_in_place(chain, &targets[p], &mut y[..n], &seed_lm);
                w.consider(chain, &y, st, opts);
            }
            w.done = w.sols.len() >= want || closest;
        });
        let finished: Vec<usize> = (0..targets.len()).filter(|&p| work[p].done).collect();
        colony.finish_many(&finished, Termination::Converged);
        for p in 0..targets.len() {
            if let (false, Some(s)) = (work[p].done, seed_of(p)) {
                colony.attract(p, s, opts.seed_focus as f32);
            }
        }
        polish += t0.elapsed();
    }
    while !colony.done() {
        if cancelled() {
            return Err(Error::Interrupted);
        }
        let t_it = std::time::Instant::now();
        colony.walk_rank(backend)?;
        let it = colony.iteration();
        if opts.refine == Refine::None {
            colony.learn(false);
            continue;
        }
        let t0 = std::time::Instant::now();
        // Pair each slot of the step with its pose's work (slots are in pose order).
        let mut slots: Vec<(usize, usize, &mut Work)> =
            Vec::with_capacity(colony.last_active().len());
        {
            let mut all = work.iter_mut().enumerate();
            for (s, &p) in colony.last_active().iter().enumerate() {
                let (_, w) = all
                    .by_ref()
                    .find(|(i, _)| *i == p as usize)
                    .expect("active problems are sorted");
                slots.push((s, p as usize, w));
            }
        }
        let colony_ref = &colony;
        // Scratch buffers made once per rayon task, not zeroed per pose.
        let scratch = || ([0u16; MAX_TRIED], [(0.0f32, 0u16); MAX_TRIED]);
        slots
            .par_iter_mut()
            .with_min_len(8)
            .for_each_init(scratch, |(tried, order), (s, p, w)| {
                let target = &targets[*p];
                let found_before = w.sols.len();
                // The ants polished this round, by index (`tried[..count]`).
                let mut count = 0;
                // The candidates in the order of the LM's objective (the squared 6-vector
                // error of the ant's point), at most MAX_TRIED of them, by insertion into
                // a fixed buffer (`order[..len]`).
                let mut len = 0;
                for c in colony_ref.candidates(*s) {
                    let key = c.score.pos * c.score.pos + c.score.rot * c.score.rot;
                    let key = if key >= 0.0 { key } else { f32::INFINITY };
                    if len == MAX_TRIED && key >= order[len - 1].0 {
                        continue;
                    }
                    let mut i = len.min(MAX_TRIED - 1);
                    while i > 0 && order[i - 1].0 > key {
                        order[i] = order[i - 1];
                        i -= 1;
                    }
                    order[i] = (key, c.ant as u16);
                    len = (len + 1).min(MAX_TRIED);
                }
                for &(_, ant) in &order[..len] {
                    let c = colony_ref.candidate(*s, ant as usize);
                    if count >= per_round || w.sols.len() >= want {
                        break;
                    }
                    let mut x = [0.0f64; MAX_VARS];
                    for k in 0..n {
                        x[k] = c.x[k] as f64;
                    }
                    // Distinct candidates only: not near one tried this round or a solution.
                    if tried[..count].iter().any(|&t| {
                        let tx = colony_ref.ant_x(*s, t as usize);
                        (0..n).all(|k| {
                            let d = joint_distance_1(chain, k, tx[k] as f64, x[k]);
                            d <= opts.distinct
                        })
                    }) || w
                        .sols
                        .iter()
                        .any(|q| joint_distance(chain, &q.0[..n], &x[..n]) <= opts.distinct)
                    {
                        continue;
                    }
                    tried[count] = c.ant as u16;
                    count += 1;
                    let st = lm_in_place(chain, target, &mut x[..n], &lm);
                    w.consider(chain, &x, st, opts);
                }
                if opts.hops && (opts.solutions > 1 || opts.prefer == Prefer::Closest) {
                    hop(chain, target, w, found_before, want, &hop_lm, opts);
                }
                w.barren = if w.sols.len() > found_before {
                    0
                } else {
                    w.barren + 1
                };
                // Done with all K, or with at least one and `patience` iterations in a row
                // without a new branch (the arm may have fewer than K).
                w.done = w.sols.len() >= want || (!w.sols.is_empty() && w.barren >= opts.patience);
                w.iterations = it;
            });
        if let Some(b) = opts.budget {
            let charge = t_it.elapsed().as_secs_f64() * rayon::current_num_threads() as f64
                / slots.len().max(1) as f64;
            for (_, _, w) in slots.iter_mut() {
                w.spent += charge;
                w.done |= w.spent >= b.as_secs_f64();
            }
        }
        let finished: Vec<usize> = slots
            .iter()
            .filter(|(_, _, w)| w.done)
            .map(|(_, p, _)| *p)
            .collect();
        drop(slots);
        colony.finish_many(&finished, Termination::Converged);
        // The pheromone of the poses still open learns from this iteration's ants
        // (that of the finished ones would never be read).
        colony.learn(true);
        // Several solutions: the colony is steered away from the branches found, so
        // that its ants look for the others (niching; random starts ignore it).
        if opts.solutions > 1 && opts.repel < 1.0 {
            let active = colony.active().to_vec();
            for p in active {
                for (x, _) in &work[p as usize].sols {
                    colony.repel(p as usize, &x[..n], opts.repel as f32);
                }
            }
        }
        polish += t0.elapsed();
    }
    // Poses left without a solution (unreachable, or not found within the budget):
    // their best attempt is polished to the end (up to `final_iter` f64 LM
    // iterations), so that a best approximation is a local optimum rather than
    // wherever the short per-iteration polish stopped.
    if opts.refine == Refine::Lm && opts.final_iter > 0 {
        let t0 = std::time::Instant::now();
        let final_lm = LmOptions {
            max_iter: opts.final_iter,
            ..lm
        };
        work.par_iter_mut().enumerate().for_each(|(p, w)| {
            if !w.sols.is_empty() {
                return;
            }
            if let Some((mut x, _)) = w.best {
                let st = lm_in_place(chain, &targets[p], &mut x[..n], &final_lm);
                w.consider(chain, &x, st, opts);
            }
        });
        polish += t0.elapsed();
    }
    let tol = opts.tolerance();
    // The pure colony (no refinement): a pose's answer is the colony's best.
    if opts.refine == Refine::None {
        for (p, w) in work.iter_mut().enumerate() {
            let b = colony.best(p);
            let mut x = [0.0f64; MAX_VARS];
            x[..n].copy_from_slice(&b.x);
            // The paper's encoding spans ±9.9999 whatever the limits: the
            // colony's best may lie outside them, and is returned clamped.
            crate::refine::clamp_to_limits(chain, &mut x[..n]);
            let (pe, re, met) = tol.check(&chain.fk(&x[..n]), &targets[p]);
            let st = LmStat {
                converged: met,
                pos_err: pe,
                rot_err: re,
                iterations: 0,
            };
            w.best = Some((x, st));
            w.iterations = colony.states()[p].iterations;
            if st.converged {
                w.sols = vec![(x, st)];
            }
        }
    }
    // `closest`: every solution takes, for a revolute joint whose range spans more
    // than 2π, the value nearest the reference (solutions are told apart modulo 2π,
    // so the one collected may be either); then the nearest is moved nearer while it
    // keeps meeting the tolerances (see [`SolveOptions::toward`]).
    if opts.prefer == Prefer::Closest {
        let t0 = std::time::Instant::now();
        let polish_toward = opts.toward > 0 && opts.refine == Refine::Lm;
        work.par_iter_mut().enumerate().for_each(|(p, w)| {
            let r = closest_ref(p);
            for (x, _) in w.sols.iter_mut() {
                wrap_toward(chain, &mut x[..n], |_, _| None, r);
            }
            if !polish_toward {
                return;
            }
            let Some((x, st)) = w
                .sols
                .iter_mut()
                .min_by(|a, b| euclidean(&a.0[..n], r).total_cmp(&euclidean(&b.0[..n], r)))
            else {
                return;
            };
            if let Some(s) =
                toward_in_place(chain, &targets[p], &mut x[..n], r, &hop_lm, opts.toward)
            {
                *st = s;
            }
        });
        polish += t0.elapsed();
    }
    let time = SolveTime {
        colony: colony.time(),
        polish,
    };
    let outcomes = work
        .into_iter()
        .enumerate()
        .map(|(p, mut w)| {
            let to_solution = |x: &[f64; MAX_VARS], st: &LmStat| {
                // Every returned row is inside the limits, converged or not.
                let mut x = x[..n].to_vec();
                let inside = crate::refine::within_limits(chain, &x);
                let (pos_err, rot_err) = if inside {
                    (st.pos_err, st.rot_err)
                } else {
                    crate::refine::clamp_to_limits(chain, &mut x);
                    let (pe, re, _) = tol.check(&chain.fk(&x), &targets[p]);
                    (pe, re)
                };
                Solution {
                    q: chain.full_q(&x),
                    pos_err,
                    rot_err,
                    converged: st.converged && inside,
                }
            };
            if w.iterations == 0 {
                w.iterations = colony.states()[p].iterations;
            }
            // A revolute joint whose range spans more than 2π has several values for one
            // pose: `margin` takes the one nearest the middle of the range (`closest`
            // took the one nearest its reference above).
            if opts.prefer == Prefer::Margin {
                for (x, _) in w.sols.iter_mut() {
                    wrap_toward(chain, &mut x[..n], |lo, hi| Some(0.5 * (lo + hi)), &[]);
                }
            }
            // The preference orders the solutions (smaller key first), ties by error.
            let key = |x: &[f64; MAX_VARS], st: &LmStat| -> f64 {
                let x = &x[..n];
                match opts.prefer {
                    Prefer::First => score(st, opts),
                    Prefer::Closest => euclidean(x, closest_ref(p)),
                    Prefer::Margin => -margin(chain, x),
                    Prefer::Manipulability => -manipulability(chain, x),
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
            let solutions = if w.sols.is_empty() {
                w.best.iter().map(|(x, st)| to_solution(x, st)).collect()
            } else {
                w.sols.iter().map(|(x, st)| to_solution(x, st)).collect()
            };
            PoseOutcome {
                solutions,
                iterations: w.iterations,
                lm_iterations: w.lm_iterations,
            }
        })
        .collect();
    Ok((outcomes, time))
}

/// The margin of `x` (free joints) to the limits: the smallest distance of a joint to
/// one of its limits, as a fraction of its range (0 at a limit, ½ at every centre).
pub fn margin(chain: &FreeChain, x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(k, &v)| {
            let [lo, hi] = chain.joint(k).limits;
            if hi > lo {
                ((v - lo).min(hi - v) / (hi - lo)).max(0.0)
            } else {
                0.5
            }
        })
        .fold(0.5, f64::min)
}

/// Yoshikawa's manipulability of `x` (free joints): √det(J·Jᵀ) for the 6×n geometric
/// Jacobian J with n ≥ 6, √det(Jᵀ·J) with fewer joints (0 at a singularity).
pub fn manipulability(chain: &FreeChain, x: &[f64]) -> f64 {
    let n = x.len();
    let mut frames = [Iso::IDENTITY; MAX_VARS];
    let tool = chain.frames_into(x, &mut frames);
    let mut jac = [[0.0f64; 6]; MAX_VARS];
    crate::refine::geometric_jacobian(chain, &frames[..n], &tool, &mut jac);
    // The Gram matrix of the smaller side, and its determinant by Cholesky.
    let m = n.min(6);
    let mut g = [[0.0f64; MAX_VARS]; MAX_VARS];
    for i in 0..m {
        for j in 0..m {
            g[i][j] = if n >= 6 {
                (0..n).map(|k| jac[k][i] * jac[k][j]).sum()
            } else {
                (0..6).map(|r| jac[i][r] * jac[j][r]).sum()
            };
        }
    }
    let mut det = 1.0;
    for i in 0..m {
        for j in 0..=i {
            let mut v = g[i][j];
            for k in 0..j {
                v -= g[i][k] * g[j][k];
            }
            if i == j {
                if v <= 0.0 {
                    return 0.0;
                }
                g[i][i] = v.sqrt();
                det *= v;
            } else {
                g[i][j] = v / g[j][j];
            }
        }
    }
    det.sqrt()
}
