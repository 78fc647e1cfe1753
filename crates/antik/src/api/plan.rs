//! Cartesian paths planned whole ([`Solver::plan_path`]): the rungs of a ladder
//! graph (each waypoint's solutions with their 2π copies, at each sampled angle
//! about a free tool axis), the dynamic program of [`crate::solve::ladder`] fed
//! in chunks of waypoints, and, where the rungs are samples of a self-motion,
//! tracks (each solution carried on to the next waypoint by a local solve) and a
//! smoothing of the chosen path along it.

use super::{Solver, Status};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::pose_error::Tolerance;
use crate::robot::{Chain, JointKind};
use crate::solve::ladder::{EdgeCheck, JumpCost, Ladder, LadderPlan, StepCost};
use crate::solve::largest_step;
use crate::solve::lm::{LmOptions, refine_lm};
use glam::{DAffine3, DVec3};

/// Waypoints solved at once: the memory of a plan is that of its back-pointers and
/// one chunk's solutions, whatever the path's length.
const CHUNK: usize = 512;

/// The clearance (robot units) below which [`StateCost::clearance`] costs.
pub const CLEARANCE_SCALE: f64 = 0.1;

/// How [`Solver::plan_path`] plans.
#[derive(Clone, Debug, PartialEq)]
pub struct PathOptions {
    /// A jump is a step in which some joint moves more than this (default 0.5).
    pub max_step: f64,
    /// The cost of a step (default [`StepCost::L2`]).
    pub cost: StepCost,
    /// With a collision model: check every step at the joints between, every this
    /// much of the largest joint change (at least `max_step` / [`MAX_EDGE_CHECKS`]);
    /// a step that collides counts as a jump.
    pub edge_check: Option<f64>,
    /// Sample the rotation about a tool axis at each waypoint.
    pub free_axis: Option<FreeAxis>,
    /// A cost of each chosen solution, added to the steps' (default none).
    pub state: StateCost,
    /// Where the rungs are samples (no closed form gives every branch): sweeps of
    /// smoothing of the chosen path along the self-motion, and about the free axis
    /// (default 30; 0: none).
    pub smooth: usize,
    /// Where the rungs are samples: fresh samples every this many waypoints (1:
    /// every waypoint), and at any waypoint no track reaches; between them each
    /// rung holds the tracks, every solution of the waypoint before carried on to
    /// this one by a local solve (default 10).
    pub resample: usize,
    /// The most memory (bytes) the plan may take, estimated before anything is
    /// allocated ([`Solver::plan_bytes`]; default
    /// [`crate::io::memory::default_max_memory`], 4 GiB or what the machine has if less):
    /// a longer path is refused, naming this option.
    pub max_memory: u64,
    /// The robot's joints before the path (all joints; MoveIt's Cartesian paths
    /// start from the current state): the step from them to the first waypoint
    /// counts in the cost (not as a jump), so the plan starts at the branch and 2π
    /// copy nearest them. Without one, plans of equal cost go to the copies
    /// nearest zero.
    pub start: Option<Vec<f64>>,
    /// What a jump's step costs in what the plan minimises (default
    /// [`JumpCost::Step`]: a path that must jump jumps where it moves least;
    /// [`JumpCost::Free`] is far faster where most steps jump, a file of unrelated
    /// poses). The plan's reported cost counts every step either way.
    pub jump_cost: JumpCost,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            max_step: 0.5,
            cost: StepCost::L2,
            edge_check: None,
            free_axis: None,
            state: StateCost::default(),
            smooth: 30,
            resample: 10,
            max_memory: crate::io::memory::default_max_memory(),
            start: None,
            jump_cost: JumpCost::Step,
        }
    }
}

/// A free rotation about a tool axis, sampled (as Tesseract's `sampleToolZAxis`).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeAxis {
    /// The axis in the tool's frame (unit).
    pub axis: [f64; 3],
    /// The range of angles (rad), `[from, to]`.
    pub range: [f64; 2],
    /// The step between sampled angles (rad).
    pub step: f64,
}

/// The most sweeps of smoothing ([`PathOptions::smooth`]).
pub const MAX_SMOOTH: usize = 10_000;

/// The most configurations checked between two waypoints by the edge check
/// ([`PathOptions::edge_check`] is at least `max_step` over this).
pub const MAX_EDGE_CHECKS: usize = 10_000;

/// The largest weight of a state cost term ([`StateCost`]): each term is at most
/// its weight a waypoint, so the plan's sum stays finite.
pub const MAX_STATE_WEIGHT: f64 = 1e9;

/// A state cost: per chosen solution, the sum of each term in [0, 1] times its
/// weight (all weights 0 by default: none), each weight at most
/// [`MAX_STATE_WEIGHT`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateCost {
    /// Weight of 1 − 2 × the margin to the limits (0 with every joint at the centre
    /// of its range, 1 with one at a limit; the margin of [`crate::Prefer::Margin`]).
    pub margin: f64,
    /// Weight of 1 / (1 + Yoshikawa's manipulability).
    pub manipulability: f64,
    /// Weight of max(0, 1 − clearance / [`CLEARANCE_SCALE`]) (1 in contact, 0 at
    /// 0.1 robot units and beyond); needs a collision model.
    pub clearance: f64,
}

/// `TERM=WEIGHT,…` (`margin`, `manipulability`, `clearance`; each at most once,
/// each weight a number ≥ 0): the state cost of `antik path --state-cost`. The
/// error names the term at fault; the caller names the option.
impl std::str::FromStr for StateCost {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<StateCost, String> {
        let mut s = StateCost::default();
        let mut seen = Vec::new();
        for term in text.split(',') {
            let Some((name, w)) = term.split_once('=') else {
                return Err(format!("`{term}`: expected TERM=WEIGHT"));
            };
            let w: f64 = match w.trim().parse() {
                Ok(w) if f64::is_finite(w) && w >= 0.0 => w,
                _ => return Err(format!("`{term}`: the weight must be a number ≥ 0")),
            };
            let name = name.trim();
            if seen.contains(&name) {
                return Err(format!("`{name}`: given twice"));
            }
            seen.push(name);
            match name {
                "margin" => s.margin = w,
                "manipulability" => s.manipulability = w,
                "clearance" => s.clearance = w,
                other => {
                    return Err(format!(
                        "`{other}`: expected margin, manipulability or clearance"
                    ));
                }
            }
        }
        Ok(s)
    }
}

impl StateCost {
    fn is_none(&self) -> bool {
        self.margin == 0.0 && self.manipulability == 0.0 && self.clearance == 0.0
    }

    /// The state cost of `q` (all joints).
    fn of(&self, solver: &Solver, q: &[f64]) -> f64 {
        if self.is_none() {
            return 0.0;
        }
        let free = solver.free_chain();
        let x = free.free_of(q);
        let mut c = 0.0;
        if self.margin > 0.0 {
            c += self.margin * (1.0 - 2.0 * crate::solve::margin(free, &x));
        }
        if self.manipulability > 0.0 {
            let m = crate::solve::manipulability(free, &x);
            c += self.manipulability / (1.0 + m);
        }
        if let (true, Some(model)) = (self.clearance > 0.0, &solver.options().collision) {
            let d = model
                .closest(&model.centers(&free.chain, q))
                .map_or(f64::INFINITY, |k| k.clearance);
            c += self.clearance * (1.0 - d / CLEARANCE_SCALE).clamp(0.0, 1.0);
        }
        c
    }
}

impl PathOptions {
    /// Checks the options for `solver`; the sampled angles (`[0]` without a free
    /// axis).
    fn check(&self, solver: &Solver) -> Result<Vec<f64>> {
        let dof = solver.dof();
        let collision = solver.options().collision.is_some();
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return Err(Error::param(
                "max_step",
                crate::text::num(self.max_step),
                "must be a positive number (rad, or robot units)",
            ));
        }
        if let StepCost::Weighted(w) = &self.cost
            && (w.len() != dof || w.iter().any(|v| !(v.is_finite() && *v > 0.0)))
        {
            return Err(Error::param(
                "weights",
                format!("{w:?}"),
                format!("need one positive number for each of the {dof} joints"),
            ));
        }
        if let Some(e) = self.edge_check {
            if !(e.is_finite() && e > 0.0) {
                return Err(Error::param(
                    "edge_check",
                    crate::text::num(e),
                    "must be a positive step",
                ));
            }
            if !collision {
                return Err(Error::param(
                    "edge_check",
                    crate::text::num(e),
                    "means nothing without a collision model (spheres or a world)",
                ));
            }
            // A step no jump is at most max_step: at most MAX_EDGE_CHECKS checks.
            let floor = self.max_step / MAX_EDGE_CHECKS as f64;
            if e < floor {
                return Err(Error::param(
                    "edge_check",
                    crate::text::num(e),
                    format!(
                        "at most {MAX_EDGE_CHECKS} checks a step: at least max_step / {MAX_EDGE_CHECKS} = {}",
                        crate::text::num(floor)
                    ),
                ));
            }
        }
        self.check_state(collision)?;
        if let Some(q) = &self.start
            && let Some(why) = super::solver::joints_error(&solver.free_chain().chain, q, false)
        {
            return Err(Error::param("start", "", why));
        }
        if self.resample == 0 {
            return Err(Error::param(
                "resample",
                "0",
                "must be 1 (every waypoint) or more",
            ));
        }
        if self.smooth > MAX_SMOOTH {
            return Err(Error::param(
                "smooth",
                self.smooth,
                format!("at most {MAX_SMOOTH} sweeps"),
            ));
        }
        match &self.free_axis {
            None => Ok(vec![0.0]),
            Some(f) => f.angles(),
        }
    }

    fn check_state(&self, collision: bool) -> Result<()> {
        let s = &self.state;
        for (name, w) in [
            ("state_cost margin", s.margin),
            ("state_cost manipulability", s.manipulability),
            ("state_cost clearance", s.clearance),
        ] {
            // Each term is at most the weight a waypoint; a weight beyond 1e9 says
            // nothing more and would overflow the plan's sum.
            if !(w.is_finite() && (0.0..=MAX_STATE_WEIGHT).contains(&w)) {
                return Err(Error::param(
                    name,
                    crate::text::num(w),
                    "must be a weight from 0 to 1e9",
                ));
            }
        }
        if s.clearance > 0.0 && !collision {
            return Err(Error::param(
                "state_cost clearance",
                crate::text::num(s.clearance),
                "needs a collision model (spheres or a world)",
            ));
        }
        Ok(())
    }
}

impl FreeAxis {
    /// The tool axis named `x`, `y` or `z` (any case), as a unit vector.
    pub fn axis_named(name: &str) -> Option<[f64; 3]> {
        ["x", "y", "z"]
            .iter()
            .position(|a| name.eq_ignore_ascii_case(a))
            .map(|k| {
                let mut v = [0.0; 3];
                v[k] = 1.0;
                v
            })
    }

    /// The sampled angles, after checking the axis and the range.
    fn angles(&self) -> Result<Vec<f64>> {
        let [a, b] = self.range;
        let norm = self.axis.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !norm.is_finite() || (norm - 1.0).abs() >= 1e-9 {
            return Err(Error::param(
                "free_axis",
                format!("{:?}", self.axis),
                "must be a unit vector",
            ));
        }
        if !(a.is_finite() && b.is_finite() && a <= b && self.step.is_finite() && self.step > 0.0) {
            return Err(Error::param(
                "free_range",
                format!(
                    "[{}, {}] step {}",
                    crate::text::num(a),
                    crate::text::num(b),
                    crate::text::num(self.step)
                ),
                "need finite from ≤ to and a positive step",
            ));
        }
        // A turn about the tool axis: each end within one turn of 0.
        let turn = std::f64::consts::TAU + 1e-9;
        if a.abs() > turn || b.abs() > turn {
            return Err(Error::param(
                "free_range",
                format!("[{}, {}]", crate::text::num(a), crate::text::num(b)),
                "each end must lie within ±2π rad",
            ));
        }
        // Counted in f64: no count that overflows or wraps.
        let n = ((b - a) / self.step + 1e-9).floor() + 1.0;
        if n > 360.0 {
            return Err(Error::param(
                "free_step",
                crate::text::num(self.step),
                format!("{} angles a waypoint: at most 360", crate::text::num(n)),
            ));
        }
        Ok((0..n as usize).map(|i| a + i as f64 * self.step).collect())
    }

    /// The turn by `angle` about the axis.
    fn turn(&self, angle: f64) -> DAffine3 {
        DAffine3::from_axis_angle(DVec3::from(self.axis), angle)
    }

    /// The coordinate axis (0, 1, 2 for x, y, z) and its sign, when the axis is
    /// one.
    fn coordinate(&self) -> Option<(usize, f64)> {
        let k = (0..3).find(|&k| self.axis[k].abs() == 1.0)?;
        Some((k, self.axis[k]))
    }
}

/// A Cartesian path planned whole ([`Solver::plan_path`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PathPlan {
    /// Per waypoint, the chosen joints (all of them; `None`: no solution).
    pub q: Vec<Option<Vec<f64>>>,
    /// Per waypoint, with a free axis, the chosen angle about it.
    pub angle: Vec<Option<f64>>,
    /// Per waypoint, how many solutions its rung had.
    pub rungs: Vec<usize>,
    /// How many waypoints the smoothing moved (0 where it did not run).
    pub smoothed: usize,
    /// The plan's choice and totals: jumps, cost, state cost, segments, and per
    /// waypoint its step, jump flag and segment (`choice` indexes the rung a
    /// smoothed solution started from).
    pub plan: LadderPlan,
}

/// A solution found for a waypoint: its joints and the sampled free-axis angle.
type Found = (Vec<f64>, Option<f64>);

/// One distinct solution a waypoint's IK found, before its 2π copies: its joints,
/// the sampled angle about the free axis, and the values of its copies per joint.
struct Base {
    angle: Option<f64>,
    values: Vec<Vec<f64>>,
}

impl Base {
    /// How many copies it has.
    fn copies(&self) -> usize {
        crate::solve::ladder::copies(&self.values)
    }

    /// Its `c`-th copy (the last joint varies fastest).
    fn copy(&self, c: usize) -> Vec<f64> {
        crate::solve::ladder::copy_of(&self.values, c)
    }
}

/// A waypoint's rung kept until the plan is walked back: every base's copy values
/// in one block (a few allocations a waypoint rather than one a joint and base), so
/// that a long path's memory is mostly its back-pointers.
struct Kept {
    /// Every base's values, joint by joint, base by base.
    values: Box<[f64]>,
    /// How many values each joint of each base has (bases × joints).
    lens: Box<[u16]>,
    angles: Box<[Option<f64>]>,
    /// Where each base's copies start in the rung, and the rung's size last.
    offsets: Box<[u32]>,
}

impl Kept {
    fn of(bases: Vec<Base>) -> Kept {
        let mut offsets = vec![0u32];
        let (mut values, mut lens, mut angles) = (Vec::new(), Vec::new(), Vec::new());
        for b in bases {
            offsets.push(offsets[offsets.len() - 1] + b.copies() as u32);
            angles.push(b.angle);
            for v in b.values {
                lens.push(v.len() as u16);
                values.extend(v);
            }
        }
        Kept {
            values: values.into(),
            lens: lens.into(),
            angles: angles.into(),
            offsets: offsets.into(),
        }
    }

    fn len(&self) -> usize {
        self.offsets[self.offsets.len() - 1] as usize
    }

    /// The rung's distinct solutions again, as [`Kept::of`] took them.
    fn bases(&self) -> Vec<Base> {
        let n = self.lens.len() / self.angles.len().max(1);
        let mut at = 0;
        self.angles
            .iter()
            .enumerate()
            .map(|(i, &angle)| {
                let values = self.lens[i * n..(i + 1) * n]
                    .iter()
                    .map(|&l| {
                        let v = self.values[at..at + l as usize].to_vec();
                        at += l as usize;
                        v
                    })
                    .collect();
                Base { angle, values }
            })
            .collect()
    }

    /// Entry `c` of the rung: its joints and its base's angle.
    fn entry(&self, c: usize) -> (Vec<f64>, Option<f64>) {
        // The base whose copies hold c: the last offset at or below it.
        let i = self.offsets.partition_point(|&o| o as usize <= c) - 1;
        let n = self.lens.len() / self.angles.len();
        let lens = &self.lens[i * n..(i + 1) * n];
        let start: usize = self.lens[..i * n].iter().map(|&l| l as usize).sum();
        let mut base = Vec::with_capacity(n);
        let mut at = start;
        for &l in lens {
            base.push(self.values[at..at + l as usize].to_vec());
            at += l as usize;
        }
        let copy = c - self.offsets[i] as usize;
        (crate::solve::ladder::copy_of(&base, copy), self.angles[i])
    }
}

/// The chosen solution and free-axis angle of every waypoint (`None` where it has
/// none).
fn chosen(choice: &[Option<usize>], kept: &[Kept]) -> (Vec<Option<Vec<f64>>>, Vec<Option<f64>>) {
    choice
        .iter()
        .zip(kept)
        .map(|(c, k)| {
            let entry = c.map(|c| k.entry(c));
            let angle = entry.as_ref().and_then(|e| e.1);
            (entry.map(|e| e.0), angle)
        })
        .unzip()
}

/// The chosen joints as slices.
fn as_path(q: &[Option<Vec<f64>>]) -> Vec<Option<&[f64]>> {
    q.iter().map(|q| q.as_deref()).collect()
}

/// The values of joint `k` of `chain` at `v` and its whole-turn copies inside the
/// limits (just `v` for a fixed or prismatic joint, or one whose range is shorter).
fn turn_values(chain: &Chain, free: &[usize], k: usize, v: f64) -> Vec<f64> {
    use std::f64::consts::TAU;
    let j = &chain.joints[k];
    let [lo, hi] = j.limits;
    if j.kind != JointKind::Revolute || !free.contains(&k) {
        return vec![v];
    }
    let first = v - TAU * ((v - lo) / TAU).floor();
    let values: Vec<f64> = (0..)
        .map(|i| first + i as f64 * TAU)
        .take_while(|x| *x <= hi + 1e-12)
        .map(|x| x.clamp(lo, hi))
        .collect();
    if values.is_empty() { vec![v] } else { values }
}

/// A waypoint's rung: its distinct solutions (the same to 1e-9 up to whole turns
/// count once) and every copy of each, in order.
fn rung_of(chain: &Chain, free: &[usize], found: Vec<Found>) -> Vec<Base> {
    let mut seen = std::collections::HashSet::new();
    let mut bases = Vec::new();
    for (q, angle) in found {
        let values: Vec<Vec<f64>> = (0..q.len())
            .map(|k| turn_values(chain, free, k, q[k]))
            .collect();
        let key: Vec<i64> = values.iter().map(|v| (v[0] * 1e9).round() as i64).collect();
        if seen.insert(key) {
            bases.push(Base { angle, values });
        }
    }
    bases
}

/// Whether the joints between `p` and `q` (linearly, every `step` of the largest
/// joint change) are collision-free with `model`.
fn edge_free(
    model: &crate::collision::Model,
    chain: &Chain,
    p: &[f64],
    q: &[f64],
    step: f64,
) -> bool {
    let big = largest_step(p, q);
    let n = (big / step).ceil().max(1.0) as usize;
    (1..n).all(|k| {
        let s = k as f64 / n as f64;
        let x: Vec<f64> = p.iter().zip(q).map(|(a, b)| a + (b - a) * s).collect();
        model.free(&model.centers(chain, &x))
    })
}

impl Solver {
    /// Plans `targets` as one Cartesian path, whole (a ladder graph, as Descartes
    /// builds): each waypoint's converged solutions, with every 2π copy of their
    /// free revolute joints inside the limits, are a rung (so build the solver with
    /// [`crate::SolverBuilder::all_solutions`] for every branch of an arm with a
    /// closed form, or [`crate::SolverBuilder::solutions`] for a sampled set), and a
    /// dynamic program picks one per waypoint: first the fewest jumps (a step in
    /// which some joint moves more than `opts.max_step`, or, with `opts.edge_check`
    /// and a collision model, that collides at the joints between), then the least
    /// summed `opts.cost` of the other steps plus `opts.state` of the chosen
    /// solutions. With `opts.free_axis` each waypoint's rotation about a tool axis
    /// is sampled too. Where the rungs are samples, the greedy trajectory's answers
    /// join them (the plan is never worse than greedy) and the chosen path is then
    /// smoothed along the self-motion (`opts.smooth`). A waypoint without a
    /// solution splits the path. Errors name a bad option.
    pub fn plan_path(&self, targets: &[DAffine3], opts: &PathOptions) -> Result<PathPlan> {
        let targets: Vec<Option<DAffine3>> = targets.iter().copied().map(Some).collect();
        self.plan_poses(&targets, opts)
    }

    /// [`Solver::plan_path`] with waypoints that may be missing (`None`: an
    /// unusable row, which splits the path like a waypoint without a solution).
    pub fn plan_poses(&self, targets: &[Option<DAffine3>], opts: &PathOptions) -> Result<PathPlan> {
        self.plan_poses_with(targets, opts, &mut |_, _| {})
    }

    /// [`Solver::plan_poses`], saying how far it is: `progress(done, total)` after
    /// each chunk of waypoints whose rungs are built (the smoothing after them is
    /// short).
    pub fn plan_poses_with(
        &self,
        targets: &[Option<DAffine3>],
        opts: &PathOptions,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Result<PathPlan> {
        let angles = opts.check(self)?;
        if targets.is_empty() {
            return Err(Error::param("poses", 0, "no waypoints to plan"));
        }
        self.check_memory(targets.len(), opts)?;
        let sampled = !self.branch_search();
        let mut greedy = self.greedy_answers(targets, opts, &angles, sampled)?;
        let chain = &self.free_chain().chain;
        let model = self.options().collision.as_deref();
        let edge = |p: &[f64], q: &[f64]| match (model, opts.edge_check) {
            (Some(m), Some(step)) => edge_free(m, chain, p, q, step),
            _ => true,
        };
        let every_step = model.is_none() || opts.edge_check.is_none();
        // First with the jumps' steps free (one pass a rung): the fewest jumps do
        // not depend on what a jump costs, and a plan without one is then the
        // least-cost plan either way. Only a plan that jumps is planned again with
        // its jumps' steps counted, from the rungs kept.
        let mut ladder = Ladder::new(opts.max_step, opts.cost.clone(), &edge)
            .starting_at(opts.start.clone())
            .free_jumps(true);
        let mut kept: Vec<Kept> = Vec::with_capacity(targets.len());
        let smoother = Smoother {
            solver: self,
            opts,
            targets,
            edge: &edge,
        };
        let mut tracks = Vec::new();
        for start in (0..targets.len()).step_by(CHUNK) {
            let end = (start + CHUNK).min(targets.len());
            let mut found = if sampled {
                smoother.tracked(start..end, &angles, &mut tracks)?
            } else {
                self.found(&targets[start..end], opts, &angles)?
            };
            for (f, g) in found.iter_mut().zip(&mut greedy[start..end]) {
                f.extend(g.take());
            }
            for f in found {
                let b = rung_of(chain, &self.free_chain().free, f);
                self.feed(&mut ladder, &b, opts, every_step);
                kept.push(Kept::of(b));
            }
            progress(end, targets.len());
        }
        let mut choice = ladder.finish();
        let (mut q, mut angle) = chosen(&choice, &kept);
        let mut first = LadderPlan::of(
            choice.clone(),
            &as_path(&q),
            opts.max_step,
            &opts.cost,
            &edge,
        );
        if opts.jump_cost == JumpCost::Step && first.jumps > 0 {
            let mut exact = Ladder::new(opts.max_step, opts.cost.clone(), &edge)
                .starting_at(opts.start.clone());
            for k in &kept {
                self.feed(&mut exact, &k.bases(), opts, every_step);
            }
            choice = exact.finish();
            (q, angle) = chosen(&choice, &kept);
            first = LadderPlan::of(
                choice.clone(),
                &as_path(&q),
                opts.max_step,
                &opts.cost,
                &edge,
            );
        }
        let rungs = kept.iter().map(Kept::len).collect();
        drop(kept);
        let smoothed = if sampled && opts.smooth > 0 {
            smoother.smooth(&first, &mut q, &mut angle)
        } else {
            0
        };
        // The steps (and their edge checks) again only where the smoothing moved
        // a waypoint.
        let mut plan = if smoothed > 0 {
            LadderPlan::of(choice, &as_path(&q), opts.max_step, &opts.cost, &edge)
        } else {
            first
        };
        plan.state = q.iter().flatten().map(|q| opts.state.of(self, q)).sum();
        Ok(PathPlan {
            q,
            angle,
            rungs,
            smoothed,
            plan,
        })
    }

    /// The memory (bytes) that planning `waypoints` waypoints with `opts` takes at
    /// most, estimated before anything is allocated: per waypoint its rung's
    /// back-pointers (4 bytes a solution and 2π copy), its kept solutions, its
    /// answer and the plan's rows; a rung holds at most the solutions wanted at
    /// every sampled angle (three times that where the rungs are samples: fresh
    /// ones, tracks carried on, the greedy answer), each with every copy its
    /// revolute joints' limits allow. Saturates instead of overflowing.
    pub fn plan_bytes(&self, waypoints: usize, opts: &PathOptions) -> Result<u64> {
        let angles = opts.check(self)?.len() as u64;
        let free = self.free_chain();
        let dof = free.chain.joints.len() as u64;
        let k = self.options().solutions.max(1) as u64;
        // A closed form's branches: at most 16 a pose (a 6R arm's count).
        let bases = if self.branch_search() {
            k.min(16) * angles
        } else {
            3 * k * angles + 1
        };
        let (mut copies, mut values) = (1u64, 0u64);
        for &j in &free.free {
            let joint = &free.chain.joints[j];
            let [lo, hi] = joint.limits;
            // The whole turns of a value inside the limits (one more only where
            // the value sits exactly on a limit).
            let c = if joint.kind == JointKind::Revolute && (hi - lo).is_finite() {
                ((hi - lo) / std::f64::consts::TAU).ceil().clamp(1.0, 1e6) as u64
            } else {
                1
            };
            copies = copies.saturating_mul(c);
            values += c;
        }
        values += dof;
        let entries = bases.saturating_mul(copies);
        let rung = entries
            .saturating_mul(4)
            .saturating_add(bases.saturating_mul(values * 8 + dof * 2 + 24))
            .saturating_add(160);
        // The answer, the plan's rows, the greedy answer, the input's pose.
        let rows = 3 * (dof * 8 + 40) + 200;
        // The current chunk's rungs in full (solutions as vectors).
        let chunk = (CHUNK as u64)
            .saturating_mul(entries.min(1 << 20))
            .saturating_mul(dof * 8 + 32);
        Ok((waypoints as u64)
            .saturating_mul(rung.saturating_add(rows))
            .saturating_mul(3)
            .saturating_div(2)
            .saturating_add(chunk)
            .saturating_add(64 << 20))
    }

    /// Refuses a plan of `waypoints` whose estimated memory is above
    /// `opts.max_memory`.
    fn check_memory(&self, waypoints: usize, opts: &PathOptions) -> Result<()> {
        let need = self.plan_bytes(waypoints, opts)?;
        if need > opts.max_memory {
            return Err(Error::param(
                "max_memory",
                format!("{} MiB", opts.max_memory >> 20),
                format!(
                    "planning {waypoints} waypoints takes up to {} MiB (every solution of every waypoint is kept until the plan is walked back); plan the path in parts, or allow more",
                    need.div_ceil(1 << 20)
                ),
            ));
        }
        Ok(())
    }

    /// Pushes a waypoint's rung (its distinct solutions `b`, each with its copies
    /// and state cost) into `ladder`: joint by joint over the copies where every
    /// step may be taken (no edge check), otherwise over every copy, edges checked.
    fn feed(&self, ladder: &mut Ladder<'_>, b: &[Base], opts: &PathOptions, every_step: bool) {
        let entries = || {
            b.iter()
                .enumerate()
                .flat_map(|(i, base)| (0..base.copies()).map(move |c| (i, c)))
        };
        let state: Option<Vec<f64>> = (!opts.state.is_none()).then(|| {
            entries()
                .map(|(i, c)| opts.state.of(self, &b[i].copy(c)))
                .collect()
        });
        if every_step {
            let rung = b.iter().map(|base| base.values.clone()).collect();
            ladder.push_turns(rung, state.as_deref());
        } else {
            let rung = entries().map(|(i, c)| b[i].copy(c));
            ladder.push(rung.collect(), state.as_deref());
        }
    }

    /// Per waypoint of `targets`, its converged solutions at every sampled angle.
    fn found(
        &self,
        targets: &[Option<DAffine3>],
        opts: &PathOptions,
        angles: &[f64],
    ) -> Result<Vec<Vec<Found>>> {
        let mut expanded = Vec::new();
        let mut owner = Vec::new();
        for (k, t) in targets.iter().enumerate() {
            let Some(t) = t else { continue };
            for a in angles {
                let turn = opts
                    .free_axis
                    .as_ref()
                    .map_or(DAffine3::IDENTITY, |f| f.turn(*a));
                expanded.push(*t * turn);
                owner.push((k, opts.free_axis.as_ref().map(|_| *a)));
            }
        }
        let outcomes = self.solve(&expanded)?;
        let mut found = vec![Vec::new(); targets.len()];
        for (o, &(k, a)) in outcomes.into_iter().zip(&owner) {
            for s in o.solutions.into_iter().filter(|s| s.converged) {
                found[k].push((s.q, a));
            }
        }
        Ok(found)
    }

    /// Where the rungs are samples and angle 0 is sampled, per waypoint the greedy
    /// trajectory's answer (at angle 0); otherwise none.
    fn greedy_answers(
        &self,
        targets: &[Option<DAffine3>],
        opts: &PathOptions,
        angles: &[f64],
        sampled: bool,
    ) -> Result<Vec<Option<Found>>> {
        let mut out = vec![None; targets.len()];
        let Some(zero) = angles.iter().position(|a| *a == 0.0) else {
            return Ok(out);
        };
        if !sampled {
            return Ok(out);
        }
        let valid: Vec<(usize, DAffine3)> = targets
            .iter()
            .enumerate()
            .filter_map(|(k, t)| t.map(|t| (k, t)))
            .collect();
        let ts: Vec<DAffine3> = valid.iter().map(|v| v.1).collect();
        let angle = opts.free_axis.as_ref().map(|_| angles[zero]);
        for ((k, _), o) in valid
            .iter()
            .zip(self.solve_trajectory(&ts, None, opts.max_step)?)
        {
            if matches!(o.status, Status::Converged | Status::BranchChange) {
                out[*k] = o.solutions.into_iter().next().map(|s| (s.q, angle));
            }
        }
        Ok(out)
    }
}

/// Smooths a planned path whose rungs were samples of a self-motion (a redundant
/// arm, or a free tool axis): sweep after sweep, each solution moves toward the
/// middle of its neighbours and back onto its pose (a local solve from there), kept
/// where the cost of its two steps and its state cost fall, the steps stay no jumps,
/// the limits hold and (with a collision model) it and its edges are free.
struct Smoother<'a> {
    solver: &'a Solver,
    opts: &'a PathOptions,
    targets: &'a [Option<DAffine3>],
    edge: EdgeCheck<'a>,
}

impl Smoother<'_> {
    /// The sampled rungs of waypoints `range`: fresh samples every
    /// [`PathOptions::resample`] waypoints (and wherever no track arrives), and
    /// `tracks`, the solutions of the waypoint before, carried on by a local solve
    /// (kept where it converges inside the limits, within the step, at an angle in
    /// range, and collision-free with a model).
    fn tracked(
        &self,
        range: std::ops::Range<usize>,
        angles: &[f64],
        tracks: &mut Vec<Found>,
    ) -> Result<Vec<Vec<Found>>> {
        use rayon::prelude::*;
        let every = self.opts.resample;
        let fresh_at: Vec<Option<DAffine3>> = range
            .clone()
            .map(|t| self.targets[t].filter(|_| t % every == 0))
            .collect();
        let mut fresh = self.solver.found(&fresh_at, self.opts, angles)?;
        let cap = 2 * fresh.iter().map(Vec::len).max().unwrap_or(0).max(8);
        let mut out = Vec::with_capacity(range.len());
        for (k, t) in range.enumerate() {
            let Some(target) = self.targets[t] else {
                tracks.clear();
                out.push(Vec::new());
                continue;
            };
            let mut rung: Vec<Found> = tracks
                .par_iter()
                .filter_map(|(q, a)| self.carry(target, q, *a))
                .collect();
            if rung.is_empty() && fresh[k].is_empty() {
                fresh[k] = self
                    .solver
                    .found(&[Some(target)], self.opts, angles)?
                    .remove(0);
            }
            rung.append(&mut fresh[k]);
            // Tracks that met are one; the oldest are kept first, up to the cap.
            let mut seen = std::collections::HashSet::new();
            rung.retain(|(q, _)| {
                seen.insert(
                    q.iter()
                        .map(|v| (v * 1e6).round() as i64)
                        .collect::<Vec<_>>(),
                )
            });
            tracks.clear();
            tracks.extend(rung.iter().take(cap).cloned());
            out.push(rung);
        }
        Ok(out)
    }

    /// The solution `q` (at `angle`) of the waypoint before carried on to `target`.
    fn carry(&self, target: DAffine3, q: &[f64], angle: Option<f64>) -> Option<Found> {
        let free = self.solver.free_chain();
        let (goal, lm) = self.goal(target, angle);
        let r = refine_lm(free, &goal, &free.free_of(q), &lm);
        if !r.converged || !free.within_limits(&r.x) {
            return None;
        }
        let next = free.full_q(&r.x);
        if largest_step(q, &next) > self.opts.max_step {
            return None;
        }
        let a = self.angle_of(target, &next, angle)?;
        if let Some(m) = &self.solver.options().collision
            && !m.free(&m.centers(&free.chain, &next))
        {
            return None;
        }
        Some((next, a))
    }

    /// Smooths `q` and `angle` in place along the steps of `plan` that are no
    /// jumps; how many waypoints moved.
    fn smooth(
        &self,
        plan: &LadderPlan,
        q: &mut [Option<Vec<f64>>],
        angle: &mut [Option<f64>],
    ) -> usize {
        let n = q.len();
        let linked =
            |t: usize| t > 0 && t < n && q[t - 1].is_some() && q[t].is_some() && !plan.jump[t];
        let linked: Vec<bool> = (0..n).map(linked).collect();
        let mut moved = vec![false; n];
        for sweep in 0..self.opts.smooth {
            let mut better = 0;
            let order: Box<dyn Iterator<Item = usize>> = if sweep % 2 == 0 {
                Box::new(0..n)
            } else {
                Box::new((0..n).rev())
            };
            for t in order {
                let prev = (t > 0 && linked[t]).then(|| q[t - 1].clone()).flatten();
                let next = (t + 1 < n && linked[t + 1])
                    .then(|| q[t + 1].clone())
                    .flatten();
                let (Some(cur), Some(target)) = (&q[t], self.targets[t]) else {
                    continue;
                };
                if prev.is_none() && next.is_none() {
                    continue;
                }
                if let Some((nq, na)) =
                    self.improve(target, cur, angle[t], prev.as_deref(), next.as_deref())
                {
                    q[t] = Some(nq);
                    angle[t] = na;
                    moved[t] = true;
                    better += 1;
                }
            }
            if better == 0 {
                break;
            }
        }
        moved.iter().filter(|m| **m).count()
    }

    /// The cost of `q` between its neighbours.
    fn local(&self, q: &[f64], prev: Option<&[f64]>, next: Option<&[f64]>) -> f64 {
        let c = &self.opts.cost;
        prev.map_or(0.0, |p| c.of(p, q))
            + next.map_or(0.0, |n| c.of(q, n))
            + self.opts.state.of(self.solver, q)
    }

    /// A better solution of `target` than `cur` between `prev` and `next`, and its
    /// angle about the free axis; `None` when none was found.
    fn improve(
        &self,
        target: DAffine3,
        cur: &[f64],
        angle: Option<f64>,
        prev: Option<&[f64]>,
        next: Option<&[f64]>,
    ) -> Option<(Vec<f64>, Option<f64>)> {
        let free = self.solver.free_chain();
        let middle: Vec<f64> = match (prev, next) {
            (Some(p), Some(n)) => p.iter().zip(n).map(|(a, b)| 0.5 * (a + b)).collect(),
            (Some(p), None) => p.to_vec(),
            (None, Some(n)) => n.to_vec(),
            (None, None) => return None,
        };
        let before = self.local(cur, prev, next);
        let (goal, lm) = self.goal(target, angle);
        let x0 = free.free_of(cur);
        let xm = free.free_of(&middle);
        for f in [1.0, 0.5, 0.25] {
            let start: Vec<f64> = x0.iter().zip(&xm).map(|(a, b)| a + f * (b - a)).collect();
            let r = refine_lm(free, &goal, &start, &lm);
            if !r.converged || !free.within_limits(&r.x) {
                continue;
            }
            let q = free.full_q(&r.x);
            let Some(a) = self.angle_of(target, &q, angle) else {
                continue;
            };
            if self.local(&q, prev, next) < before - 1e-12 && self.admissible(&q, prev, next) {
                return Some((q, a));
            }
        }
        None
    }

    /// The local solve's goal at `target` (turned by `angle` about the free axis)
    /// and its options: with a free coordinate axis, the rotation about it is left
    /// free.
    fn goal(&self, target: DAffine3, angle: Option<f64>) -> (Iso, LmOptions) {
        let axis = self.opts.free_axis.as_ref();
        let turned = match (axis, angle) {
            (Some(f), Some(a)) => target * f.turn(a),
            _ => target,
        };
        let mut tol = self.solver.options().tolerance();
        if let Some((k, _)) = axis.and_then(FreeAxis::coordinate) {
            // Per component within the whole pose's tolerance: the norms stay inside.
            let mut t = match tol {
                Tolerance::Pose { pos, rot } => {
                    let (p, r) = (pos / 3f64.sqrt(), rot / 2f64.sqrt());
                    [p, p, p, r, r, r]
                }
                Tolerance::Axes(t) => t,
            };
            t[3 + k] = f64::INFINITY;
            tol = Tolerance::Axes(t);
        }
        let lm = LmOptions {
            max_iter: 30,
            tol,
            ..LmOptions::default()
        };
        (Iso::from(turned), lm)
    }

    /// The angle about the free axis at which `q` meets `target` within the
    /// solver's tolerance (`angle` itself without a free coordinate axis), inside
    /// the sampled range; `None` when there is none.
    fn angle_of(&self, target: DAffine3, q: &[f64], angle: Option<f64>) -> Option<Option<f64>> {
        let Some(f) = &self.opts.free_axis else {
            return Some(angle);
        };
        let Some((k, sign)) = f.coordinate() else {
            return Some(angle);
        };
        let free = self.solver.free_chain();
        let reached = free.fk(&free.free_of(q));
        let r = target.matrix3.transpose() * DAffine3::from(reached).matrix3;
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let m = |a: usize, b: usize| r.col(b)[a];
        let theta = sign * (m(j, i) - m(i, j)).atan2(m(i, i) + m(j, j));
        let [lo, hi] = f.range;
        let tau = std::f64::consts::TAU;
        let theta = [theta, theta - tau, theta + tau]
            .into_iter()
            .find(|t| *t >= lo - 1e-12 && *t <= hi + 1e-12)?;
        let (_, _, met) = self
            .solver
            .options()
            .tolerance()
            .check(&reached, &Iso::from(target * f.turn(theta)));
        met.then_some(Some(theta))
    }

    /// Whether `q` may replace a solution between `prev` and `next`: steps no jumps,
    /// edges allowed, and collision-free with a collision model.
    fn admissible(&self, q: &[f64], prev: Option<&[f64]>, next: Option<&[f64]>) -> bool {
        let step_ok =
            |a: &[f64], b: &[f64]| largest_step(a, b) <= self.opts.max_step && (self.edge)(a, b);
        if prev.is_some_and(|p| !step_ok(p, q)) || next.is_some_and(|n| !step_ok(q, n)) {
            return false;
        }
        match &self.solver.options().collision {
            Some(m) => m.free(&m.centers(&self.solver.free_chain().chain, q)),
            None => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_cost_reads_each_term_once_with_a_weight_of_at_least_0() {
        let s: StateCost = "margin=1, clearance=0.5".parse().unwrap();
        assert_eq!((s.margin, s.manipulability, s.clearance), (1.0, 0.0, 0.5));
        for (text, why) in [
            ("margin", "expected TERM=WEIGHT"),
            ("margin=-1", "≥ 0"),
            ("margin=nan", "≥ 0"),
            ("reach=1", "expected margin, manipulability or clearance"),
            ("margin=1,margin=2", "given twice"),
        ] {
            let e = text.parse::<StateCost>().unwrap_err();
            assert!(e.contains(why), "{text}: {e}");
        }
    }

    #[test]
    fn a_free_axis_is_named_x_y_or_z() {
        assert_eq!(FreeAxis::axis_named("x"), Some([1.0, 0.0, 0.0]));
        assert_eq!(FreeAxis::axis_named("Z"), Some([0.0, 0.0, 1.0]));
        assert_eq!(FreeAxis::axis_named("w"), None);
        assert_eq!(FreeAxis::axis_named(""), None);
    }

    #[test]
    fn a_base_s_copies_are_every_combination_of_its_joints_turns() {
        // (ladder::flatten orders a rung's copies the same way.)
        let b = Base {
            angle: None,
            values: vec![vec![1.0, 2.0], vec![3.0], vec![4.0, 5.0, 6.0]],
        };
        let all: Vec<Vec<f64>> = (0..b.copies()).map(|c| b.copy(c)).collect();
        assert_eq!(all.len(), 6);
        assert_eq!(all[0], vec![1.0, 3.0, 4.0]);
        assert_eq!(all[1], vec![1.0, 3.0, 5.0]);
        assert_eq!(all[5], vec![2.0, 3.0, 6.0]);
        // Kept holds the same entries, base after base.
        let c = Base {
            angle: Some(0.5),
            values: vec![vec![7.0], vec![8.0, 9.0], vec![10.0]],
        };
        let k = Kept::of(vec![b, c]);
        assert_eq!(k.len(), 8);
        assert_eq!(k.entry(5), (vec![2.0, 3.0, 6.0], None));
        assert_eq!(k.entry(6), (vec![7.0, 8.0, 10.0], Some(0.5)));
        assert_eq!(k.entry(7), (vec![7.0, 9.0, 10.0], Some(0.5)));
    }
}
