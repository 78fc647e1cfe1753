//! A Cartesian path planned whole: a ladder graph whose rungs are a waypoint's
//! solutions, and a dynamic program that picks one solution per waypoint, first
//! with the fewest jumps (a step in which some joint moves more than the
//! threshold), then with the least cost: the sum of every step's length, the
//! jumps' included (a plan that must jump jumps where it moves least), as
//! Descartes does. Plans of equal cost (2π copies of one path) go to the one
//! whose joints lie nearest zero; a start state (the robot's current joints)
//! adds the step from it to the first waypoint. Layers stream: only
//! back-pointers are kept per waypoint.
//!
//! A waypoint without a solution (an empty rung) splits the path: the plan starts
//! again after it, and the split counts as a segment boundary, not as a jump.

/// What a jump's step costs in what the plan minimises.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum JumpCost {
    /// Its length, as any step's: a path that must jump jumps where it moves least.
    #[default]
    Step,
    /// Nothing: the fewest jumps, then the least cost of the other steps (far
    /// faster where most steps jump).
    Free,
}

crate::named!(JumpCost, "jump_cost", {
    Step => "step": "a jump's step counts as any step's",
    Free => "free": "a jump's step costs nothing (faster where most steps jump)",
});

/// How a step between two solutions is measured.
#[derive(Clone, Debug, PartialEq)]
pub enum StepCost {
    /// Euclidean length of the joint difference.
    L2,
    /// Largest joint difference.
    Linf,
    /// Euclidean length with each joint's difference scaled by its weight.
    Weighted(Vec<f64>),
}

/// Why a step cost's name and weights do not make one ([`StepCost::named`]); each
/// interface words it with its own option names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StepCostError {
    /// A name other than `l2`, `linf` and `weighted`.
    #[error("expected l2, linf or weighted")]
    Unknown,
    /// `weighted` without weights.
    #[error("the weighted cost needs weights")]
    NoWeights,
    /// Weights with a cost that takes none.
    #[error("weights need the weighted cost")]
    Unused,
}

impl StepCost {
    /// The step cost named `name` (`l2`, `linf` or `weighted`, any case), with
    /// `weights` (one a joint, checked with the plan's options) for `weighted` and
    /// for it only.
    pub fn named(name: &str, weights: Option<Vec<f64>>) -> Result<StepCost, StepCostError> {
        let weighted = name.eq_ignore_ascii_case("weighted");
        match weights {
            Some(w) if weighted => Ok(StepCost::Weighted(w)),
            None if weighted => Err(StepCostError::NoWeights),
            Some(_) => Err(StepCostError::Unused),
            None if name.eq_ignore_ascii_case("l2") => Ok(StepCost::L2),
            None if name.eq_ignore_ascii_case("linf") => Ok(StepCost::Linf),
            None => Err(StepCostError::Unknown),
        }
    }

    /// The cost of stepping from `a` to `b`.
    pub fn of(&self, a: &[f64], b: &[f64]) -> f64 {
        let d = a.iter().zip(b).map(|(x, y)| y - x);
        match self {
            StepCost::L2 => d.map(|v| v * v).sum::<f64>().sqrt(),
            StepCost::Linf => d.fold(0.0, |m, v| m.max(v.abs())),
            StepCost::Weighted(w) => d.zip(w).map(|(v, w)| (v * w).powi(2)).sum::<f64>().sqrt(),
        }
    }
}

/// The two joints whose values spread most over `rung` (the same twice with one
/// joint; 0 for an empty rung).
fn widest_joints(rung: &[Vec<f64>]) -> (usize, usize) {
    let n = rung.first().map_or(0, Vec::len);
    let spread = |k: usize| {
        let (lo, hi) = rung
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
                (l.min(q[k]), h.max(q[k]))
            });
        hi - lo
    };
    let mut by: Vec<(f64, usize)> = (0..n).map(|k| (spread(k), k)).collect();
    by.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    match by[..] {
        [] => (0, 0),
        [(_, a)] => (a, a),
        [(_, a), (_, b), ..] => (a, b),
    }
}

/// The previous rung indexed for the steps that are no jumps: such a step moves
/// every joint by at most `width`, so only solutions in the neighbouring cells
/// (of size `width`) along the widest joint `a`, and within `width` along the
/// next widest `b`, are candidates.
struct Window {
    a: usize,
    b: usize,
    width: f64,
    /// Per entry, sorted by cell then by joint `b`: its cell, its joint `b` and its
    /// index in the rung.
    cells: Vec<i64>,
    keys: Vec<f64>,
    order: Vec<u32>,
}

impl Window {
    fn new(rung: &[Vec<f64>], width: f64) -> Window {
        let (a, b) = widest_joints(rung);
        let cell = |v: f64| (v / width).floor() as i64;
        let mut order: Vec<u32> = (0..rung.len() as u32).collect();
        order.sort_by(|&x, &y| {
            let (p, q) = (&rung[x as usize], &rung[y as usize]);
            cell(p[a]).cmp(&cell(q[a])).then(p[b].total_cmp(&q[b]))
        });
        Window {
            a,
            b,
            width,
            cells: order.iter().map(|&i| cell(rung[i as usize][a])).collect(),
            keys: order.iter().map(|&i| rung[i as usize][b]).collect(),
            order,
        }
    }

    /// The candidates before `q`, into `out`.
    fn candidates(&self, q: &[f64], out: &mut Vec<u32>) {
        out.clear();
        let c = (q[self.a] / self.width).floor() as i64;
        let cells = [c.saturating_sub(1), c, c.saturating_add(1)];
        for (n, &cc) in cells.iter().enumerate() {
            if n > 0 && cc == cells[n - 1] {
                continue;
            }
            let lo = self.cells.partition_point(|&x| x < cc);
            let hi = lo + self.cells[lo..].partition_point(|&x| x <= cc);
            let from = lo + self.keys[lo..hi].partition_point(|&v| v < q[self.b] - self.width);
            for k in from..hi {
                if self.keys[k] > q[self.b] + self.width {
                    break;
                }
                out.push(self.order[k]);
            }
        }
    }
}

/// A rung of distinct solutions and their whole-turn copies: per solution, per
/// joint, its values (a solution's copy `c` takes joint by joint the digits of `c`
/// in the mixed radix of the value counts, the last joint fastest).
pub type TurnRung = Vec<Vec<Vec<f64>>>;

/// How many copies a solution of a [`TurnRung`] has.
pub fn copies(base: &[Vec<f64>]) -> usize {
    base.iter().map(Vec::len).product()
}

/// Copy `c` of a solution of a [`TurnRung`].
pub fn copy_of(base: &[Vec<f64>], mut c: usize) -> Vec<f64> {
    let mut q = vec![0.0; base.len()];
    for (k, v) in base.iter().enumerate().rev() {
        q[k] = v[c % v.len()];
        c /= v.len();
    }
    q
}

/// Every copy of every solution of `rung`, in order.
pub fn flatten(rung: &[Vec<Vec<f64>>]) -> Vec<Vec<f64>> {
    rung.iter()
        .flat_map(|b| (0..copies(b)).map(move |c| copy_of(b, c)))
        .collect()
}

/// The next copy's digits of `base` (the last joint fastest).
fn next_digits(digits: &mut [usize], base: &[Vec<f64>]) {
    for k in (0..digits.len()).rev() {
        digits[k] += 1;
        if digits[k] < base[k].len() {
            return;
        }
        digits[k] = 0;
    }
}

/// Which copy of a previous solution lies within `max_step` of each copy of a
/// solution, joint by joint: per joint, per value of the solution, the offset of
/// the previous value within reach (its digit times its stride), and the joint's
/// change (the same for every pair within reach, a whole turn apart).
struct Matching {
    offsets: Vec<Vec<Option<usize>>>,
    delta: Vec<f64>,
}

impl Matching {
    fn of(source: &[Vec<f64>], target: &[Vec<f64>], max_step: f64) -> Option<Matching> {
        let n = target.len();
        let mut offsets = Vec::with_capacity(n);
        let mut delta = vec![0.0; n];
        let mut stride = 1;
        let mut strides = vec![0; n];
        for k in (0..n).rev() {
            strides[k] = stride;
            stride *= source[k].len();
        }
        for k in 0..n {
            let mut any = false;
            let row: Vec<Option<usize>> = target[k]
                .iter()
                .map(|&t| {
                    let d = source[k].iter().position(|&s| (t - s).abs() <= max_step)?;
                    if !any {
                        delta[k] = t - source[k][d];
                        any = true;
                    }
                    Some(d * strides[k])
                })
                .collect();
            if !any {
                return None;
            }
            offsets.push(row);
        }
        Some(Matching { offsets, delta })
    }

    /// The previous copy within reach of the copy with `digits`, if any.
    fn source(&self, digits: &[usize]) -> Option<usize> {
        let mut at = 0;
        for (row, &d) in self.offsets.iter().zip(digits) {
            at += row[d]?;
        }
        Some(at)
    }
}

/// What the dynamic program minimises, in order: the jumps, the cost (every step
/// and the state costs), and between costs equal to rounding (a path and its 2π
/// copies) the joints' summed distance from zero.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
struct Score {
    jumps: usize,
    cost: f64,
    zero: f64,
}

/// Costs this close (relative) are one cost: their plans differ by rounding.
const SAME_COST: f64 = 1e-10;

/// The most solutions in a leaf of a [`JumpTree`].
const LEAF: usize = 12;

/// A tree of boxes over a rung's solutions (split at the median of the widest
/// joint), each node with its box and its cheapest score: for the best jump into
/// a solution, by branch and bound.
struct JumpTree {
    /// Per node: its box (lows, highs), its cheapest cost, its children (or, for a
    /// leaf, the range of `items` it holds).
    nodes: Vec<Node>,
    items: Vec<u32>,
}

struct Node {
    lo: Vec<f64>,
    hi: Vec<f64>,
    cheapest: f64,
    kids: Option<(usize, usize)>,
    range: std::ops::Range<usize>,
}

impl JumpTree {
    fn new(points: &[Vec<f64>], from: &[u32], scores: &[Score]) -> JumpTree {
        let mut t = JumpTree {
            nodes: Vec::new(),
            items: from.to_vec(),
        };
        t.build(points, scores, 0..from.len());
        t
    }

    fn build(
        &mut self,
        points: &[Vec<f64>],
        scores: &[Score],
        range: std::ops::Range<usize>,
    ) -> usize {
        let n = points[self.items[range.start] as usize].len();
        let (mut lo, mut hi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
        let mut cheapest = f64::INFINITY;
        for &i in &self.items[range.clone()] {
            for k in 0..n {
                lo[k] = lo[k].min(points[i as usize][k]);
                hi[k] = hi[k].max(points[i as usize][k]);
            }
            cheapest = cheapest.min(scores[i as usize].cost);
        }
        let at = self.nodes.len();
        self.nodes.push(Node {
            lo: lo.clone(),
            hi: hi.clone(),
            cheapest,
            kids: None,
            range: range.clone(),
        });
        if range.len() > LEAF {
            let k = (0..n)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = range.start + range.len() / 2;
            self.items[range.clone()].select_nth_unstable_by(mid - range.start, |&a, &b| {
                points[a as usize][k].total_cmp(&points[b as usize][k])
            });
            let left = self.build(points, scores, range.start..mid);
            let right = self.build(points, scores, mid..range.end);
            self.nodes[at].kids = Some((left, right));
        }
        at
    }

    /// Visits the solutions near `q` first: `f(i, None)` evaluates solution `i`;
    /// `f(i, Some(bound))` asks whether a box whose solutions cost at least
    /// `bound` (with the step to `q`) is worth opening (`i`: a solution in it).
    fn search(&self, q: &[f64], cost: &StepCost, f: &mut dyn FnMut(u32, Option<f64>) -> bool) {
        let zeros = vec![0.0; q.len()];
        let mut gap = vec![0.0; q.len()];
        let mut bound = |n: &Node| {
            for k in 0..q.len() {
                gap[k] = (n.lo[k] - q[k]).max(q[k] - n.hi[k]).max(0.0);
            }
            n.cheapest + cost.of(&zeros, &gap)
        };
        let mut stack = vec![(0usize, bound(&self.nodes[0]))];
        while let Some((at, b)) = stack.pop() {
            let node = &self.nodes[at];
            if !f(self.items[node.range.start], Some(b)) {
                continue;
            }
            match node.kids {
                None => {
                    for &i in &self.items[node.range.clone()] {
                        f(i, None);
                    }
                }
                Some((l, r)) => {
                    let (bl, br) = (bound(&self.nodes[l]), bound(&self.nodes[r]));
                    // The nearer child last: searched first.
                    if bl <= br {
                        stack.push((r, br));
                        stack.push((l, bl));
                    } else {
                        stack.push((l, bl));
                        stack.push((r, br));
                    }
                }
            }
        }
    }
}

impl Score {
    fn better(self, o: Score) -> bool {
        if self.jumps != o.jumps {
            return self.jumps < o.jumps;
        }
        let tol = SAME_COST * (1.0 + self.cost.abs().max(o.cost.abs()));
        if (self.cost - o.cost).abs() > tol {
            return self.cost < o.cost;
        }
        self.zero < o.zero
    }

    /// The score of a step from `self` to a solution whose joints' summed
    /// distance from zero is `zero`: one more jump when `jump`, the step's `cost`
    /// and the solution's state cost added.
    fn then(self, jump: bool, cost: f64, zero: f64, state: f64) -> Score {
        Score {
            jumps: self.jumps + jump as usize,
            cost: self.cost + cost + state,
            zero: self.zero + zero,
        }
    }
}

/// Keeps `cand` (from previous solution `i`) as the best way in when it is
/// better, or as good and from an earlier solution.
fn keep_better(best: &mut Option<(Score, u32)>, cand: Score, i: u32) {
    if best.is_none_or(|(b, bi)| cand.better(b) || (!b.better(cand) && i < bi)) {
        *best = Some((cand, i));
    }
}

/// The summed absolute joint values of `q`.
fn l1(q: &[f64]) -> f64 {
    q.iter().map(|v| v.abs()).sum()
}

/// A planned path: per waypoint the chosen rung (`None`: the waypoint has no
/// solution), and the plan's totals.
#[derive(Clone, Debug, PartialEq)]
pub struct LadderPlan {
    /// Per waypoint, the index of the chosen solution in its rung.
    pub choice: Vec<Option<usize>>,
    /// Per waypoint, whether the step into it is a jump.
    pub jump: Vec<bool>,
    /// Per waypoint, the largest joint change from the waypoint before (0 for the
    /// first waypoint and the first after an empty rung).
    pub step: Vec<f64>,
    /// Per waypoint, its segment: a new one starts after a jump and after a
    /// waypoint without a solution (which belongs to no segment: `None`).
    pub segment: Vec<Option<usize>>,
    /// The number of jumps.
    pub jumps: usize,
    /// The summed cost of every step, the jumps' included.
    pub cost: f64,
    /// The summed state cost of the chosen solutions (0 without one): the dynamic
    /// program minimises `cost + state` after the jumps.
    pub state: f64,
    /// The number of segments.
    pub segments: usize,
}

/// Whether a step may be taken continuously (an edge check: say, no collision at
/// the joints between); a step that may not counts as a jump.
pub type EdgeCheck<'a> = &'a (dyn Fn(&[f64], &[f64]) -> bool + Sync);

/// Every step may be taken.
pub fn any_edge(_: &[f64], _: &[f64]) -> bool {
    true
}

impl LadderPlan {
    /// The plan of `choice` whose solutions are `path` (per waypoint the chosen
    /// joints, `None` where `choice` is `None`).
    pub fn of(
        choice: Vec<Option<usize>>,
        path: &[Option<&[f64]>],
        max_step: f64,
        cost: &StepCost,
        edge: EdgeCheck<'_>,
    ) -> LadderPlan {
        let n = choice.len();
        let (mut jump, mut step, mut segment) = (vec![false; n], vec![0.0; n], vec![None; n]);
        let (mut jumps, mut total, mut segments) = (0, 0.0, 0usize);
        let mut prev: Option<&[f64]> = None;
        for t in 0..n {
            let Some(q) = path[t] else {
                prev = None;
                continue;
            };
            match prev {
                None => segments += 1,
                Some(p) => {
                    step[t] = super::largest_step(p, q);
                    if step[t] > max_step || !edge(p, q) {
                        jump[t] = true;
                        jumps += 1;
                        segments += 1;
                    }
                    total += cost.of(p, q);
                }
            }
            segment[t] = Some(segments - 1);
            prev = Some(q);
        }
        LadderPlan {
            choice,
            jump,
            step,
            segment,
            jumps,
            cost: total,
            state: 0.0,
            segments,
        }
    }

    /// The plan of `choice` through `rungs` (each waypoint's solutions).
    pub fn of_rungs(
        choice: Vec<Option<usize>>,
        rungs: &[Vec<Vec<f64>>],
        max_step: f64,
        cost: &StepCost,
        edge: EdgeCheck<'_>,
    ) -> LadderPlan {
        let path: Vec<Option<&[f64]>> = choice
            .iter()
            .zip(rungs)
            .map(|(c, r)| c.map(|k| r[k].as_slice()))
            .collect();
        LadderPlan::of(choice, &path, max_step, cost, edge)
    }
}

/// The ladder's dynamic program, fed one rung at a time: it keeps the last rung
/// and one back-pointer per solution of every rung (4 bytes each), so a path of
/// any length plans in the memory of its back-pointers.
pub struct Ladder<'a> {
    edge: EdgeCheck<'a>,
    max_step: f64,
    cost: StepCost,
    /// The previous rung's solutions and their scores.
    last: Vec<Vec<f64>>,
    /// The previous rung as [`Ladder::push_turns`] took it (then `last` is empty).
    turns: TurnRung,
    scores: Vec<Score>,
    /// Per waypoint, per solution, the solution before it (`u32::MAX`: none).
    back: Vec<Vec<u32>>,
    /// Per finished stretch (waypoints between empty rungs): its last waypoint
    /// and its best final solution.
    ends: Vec<(usize, usize)>,
    /// The robot's joints before the first waypoint, whose step to it counts.
    start: Option<Vec<f64>>,
    /// Whether a jump's step is free (costs nothing): the best way in by a jump is
    /// then the cheapest previous solution's, whatever the solution (one pass a
    /// rung, not a search a solution).
    free_jumps: bool,
}

impl<'a> Ladder<'a> {
    /// An empty ladder: jumps are steps with a joint change above `max_step`, or
    /// that `edge` refuses.
    pub fn new(max_step: f64, cost: StepCost, edge: EdgeCheck<'a>) -> Ladder<'a> {
        Ladder {
            edge,
            max_step,
            cost,
            last: Vec::new(),
            turns: Vec::new(),
            scores: Vec::new(),
            back: Vec::new(),
            ends: Vec::new(),
            start: None,
            free_jumps: false,
        }
    }

    /// With `free`, a jump's step costs nothing in the program (the plan takes the
    /// fewest jumps, then the least cost of the other steps; it need not jump
    /// where it moves least): far faster where many steps must jump.
    pub fn free_jumps(mut self, free: bool) -> Self {
        self.free_jumps = free;
        self
    }

    /// The joints the robot stands at before the path: the step from them to the
    /// first waypoint with a solution counts in the cost (not as a jump), so the
    /// plan starts at the copy and branch nearest them.
    pub fn starting_at(mut self, q: Option<Vec<f64>>) -> Self {
        self.start = q;
        self
    }

    /// The score of solution `q` (state cost `state`) where a stretch begins: from
    /// the start state before the path's first solutions, else from nothing.
    fn first(&self, q: &[f64], state: f64) -> Score {
        let from_start = match &self.start {
            Some(s) if self.ends.is_empty() && self.back.iter().all(Vec::is_empty) => {
                self.cost.of(s, q)
            }
            _ => 0.0,
        };
        Score {
            jumps: 0,
            cost: 0.0,
            zero: 0.0,
        }
        .then(false, from_start, l1(q), state)
    }

    /// [`Ladder::jumps_into`] where a jump costs nothing: each solution's best way
    /// in by a jump is from the cheapest previous solution of the fewest jumps (the
    /// first of the cheapest); `zero(j)`: solution j's distance from zero (L1).
    fn free_jumps_into(
        &self,
        zero: &dyn Fn(usize) -> f64,
        state: &(dyn Fn(usize) -> f64 + Sync),
        scores: &mut [Option<(Score, u32)>],
    ) {
        let Some(fewest) = self.scores.iter().map(|s| s.jumps).min() else {
            return;
        };
        let i = (0..self.scores.len() as u32)
            .filter(|&i| self.scores[i as usize].jumps == fewest)
            .min_by(|&a, &b| {
                self.scores[a as usize]
                    .cost
                    .total_cmp(&self.scores[b as usize].cost)
            })
            .expect("a previous solution of the fewest jumps");
        let s = self.scores[i as usize];
        for (j, slot) in scores.iter_mut().enumerate() {
            if slot.is_none_or(|(b, _)| b.jumps > fewest) {
                let cand = s.then(true, 0.0, zero(j), state(j));
                if slot.is_none_or(|(b, _)| cand.better(b)) {
                    *slot = Some((cand, i));
                }
            }
        }
    }

    /// Into `scores`, the best way into each solution of `rung` by a jump where no
    /// step that is none keeps the fewest jumps (those whose best way in so far
    /// has more): from the previous solutions of the fewest jumps (a jump from any
    /// other has more), the step's cost counted, or free with `free_jumps`.
    fn jumps_into(
        &self,
        prev: &[Vec<f64>],
        rung: &[Vec<f64>],
        state: &(dyn Fn(usize) -> f64 + Sync),
        scores: &mut [Option<(Score, u32)>],
    ) {
        if self.free_jumps {
            return self.free_jumps_into(&|j| l1(&rung[j]), state, scores);
        }
        let Some(fewest) = self.scores.iter().map(|s| s.jumps).min() else {
            return;
        };
        let from: Vec<u32> = (0..self.scores.len() as u32)
            .filter(|&i| self.scores[i as usize].jumps == fewest)
            .collect();
        // The previous solutions of the fewest jumps in a tree of boxes, each box
        // with its cheapest score: a solution's best jump in passes over every box
        // whose cheapest score plus the step to the box is above the best found.
        let tree = JumpTree::new(prev, &from, &self.scores);
        let one = |j: usize, q: &Vec<f64>, best: Option<(Score, u32)>| {
            let mut best = best.filter(|(b, _)| b.jumps <= fewest + 1);
            let st = state(j);
            let zero = l1(q);
            tree.search(q, &self.cost, &mut |i: u32, bound: Option<f64>| {
                let s = self.scores[i as usize];
                let above = |b: &Score, c: f64| c > b.cost * (1.0 + SAME_COST) + SAME_COST;
                if let Some(lb) = bound {
                    return best.as_ref().is_none_or(|(b, _)| !above(b, lb + st));
                }
                let p = &prev[i as usize];
                let cand = s.then(true, self.cost.of(p, q), zero, st);
                keep_better(&mut best, cand, i);
                true
            });
            best
        };
        use rayon::prelude::*;
        scores
            .par_iter_mut()
            .zip(rung)
            .enumerate()
            .for_each(|(j, (slot, q))| {
                if slot.is_none_or(|(s, _)| s.jumps > fewest) {
                    *slot = one(j, q, *slot).or(*slot);
                }
            });
    }

    /// Adds the next waypoint's solutions (possibly none), each with its state cost
    /// (`None`: 0), which the plan's cost includes.
    pub fn push(&mut self, rung: Vec<Vec<f64>>, state: Option<&[f64]>) {
        if !self.turns.is_empty() {
            self.last = flatten(&std::mem::take(&mut self.turns));
        }
        let state_of = |j: usize| state.map_or(0.0, |s| s[j]);
        if rung.is_empty() {
            self.end_stretch();
            self.back.push(Vec::new());
            return;
        }
        if self.last.is_empty() {
            self.scores = rung
                .iter()
                .enumerate()
                .map(|(j, q)| self.first(q, state_of(j)))
                .collect();
            self.last = rung;
            self.back.push(vec![u32::MAX; self.scores.len()]);
            return;
        }
        // A step that is no jump moves every joint by at most `max_step`: only the
        // previous solutions near it along the two joints they spread most over
        // are candidates ([`Window`]). A jump is taken only where no such step
        // keeps the fewest jumps.
        let window = Window::new(&self.last, self.max_step);
        let mut near = Vec::new();
        let mut best: Vec<Option<(Score, u32)>> = Vec::with_capacity(rung.len());
        for (j, q) in rung.iter().enumerate() {
            let mut b: Option<(Score, u32)> = None;
            window.candidates(q, &mut near);
            for &i in &near {
                let (p, s) = (&self.last[i as usize], self.scores[i as usize]);
                if super::largest_step(p, q) > self.max_step || !(self.edge)(p, q) {
                    continue;
                }
                let step = s.then(false, self.cost.of(p, q), l1(q), state_of(j));
                keep_better(&mut b, step, i);
            }
            best.push(b);
        }
        self.jumps_into(&self.last, &rung, &state_of, &mut best);
        self.take_best(best);
        self.last = rung;
    }

    /// Takes a rung's best ways in as its scores and back-pointers.
    fn take_best(&mut self, best: Vec<Option<(Score, u32)>>) {
        let (scores, back) = best
            .into_iter()
            .map(|b| b.expect("every solution has a way in, a jump at worst"))
            .unzip();
        self.scores = scores;
        self.back.push(back);
    }

    /// [`Ladder::push`] for a rung of distinct solutions and their whole-turn
    /// copies ([`TurnRung`]; its entries in the order of [`flatten`]), the same
    /// plan in far fewer comparisons: with `max_step` under π, a copy has at most
    /// one copy of each previous solution within `max_step`, found joint by joint,
    /// and a step's cost is the same between any two copies it joins (up to
    /// copies clamped at a limit by 1e-12). The edge check is not consulted: use
    /// it where every step may be taken. Falls back to [`Ladder::push`] otherwise.
    pub fn push_turns(&mut self, rung: TurnRung, state: Option<&[f64]>) {
        if rung.is_empty() || !self.last.is_empty() || self.max_step >= 3.0 {
            return self.push(flatten(&rung), state);
        }
        let state_of = |j: usize| state.map_or(0.0, |s| s[j]);
        if self.turns.is_empty() {
            // A stretch begins.
            let flat = flatten(&rung);
            self.scores = flat
                .iter()
                .enumerate()
                .map(|(j, q)| self.first(q, state_of(j)))
                .collect();
            self.back.push(vec![u32::MAX; flat.len()]);
            self.turns = rung;
            return;
        }
        let total: usize = rung.iter().map(|b| copies(b)).sum();
        let mut best: Vec<Option<(Score, u32)>> = vec![None; total];
        // Each copy's distance from zero (L1, joint by joint), once.
        let mut zeros = Vec::with_capacity(total);
        for target in &rung {
            let mut digits = vec![0usize; target.len()];
            for _ in 0..copies(target) {
                zeros.push(digits.iter().zip(target).map(|(&d, v)| v[d].abs()).sum());
                next_digits(&mut digits, target);
            }
        }
        let prev = std::mem::take(&mut self.turns);
        let mut to = 0;
        for target in &rung {
            let mut from = 0;
            for source in &prev {
                if let Some(m) = Matching::of(source, target, self.max_step) {
                    let step = self.cost.of(&vec![0.0; m.delta.len()], &m.delta);
                    let mut digits = vec![0usize; target.len()];
                    for c in 0..copies(target) {
                        if let Some(src) = m.source(&digits) {
                            let (i, s) = ((from + src) as u32, self.scores[from + src]);
                            let j = to + c;
                            let cand = s.then(false, step, zeros[j], state_of(j));
                            keep_better(&mut best[j], cand, i);
                        }
                        next_digits(&mut digits, target);
                    }
                }
                from += copies(source);
            }
            to += copies(target);
        }
        // Jumps only where no step keeps the fewest jumps.
        let fewest = self.scores.iter().map(|s| s.jumps).min().unwrap_or(0);
        if best.iter().any(|b| b.is_none_or(|(s, _)| s.jumps > fewest)) {
            if self.free_jumps {
                // From the cheapest: no joints needed but each copy's distance from 0.
                self.free_jumps_into(&|j| zeros[j], &state_of, &mut best);
            } else {
                self.jumps_into(&flatten(&prev), &flatten(&rung), &state_of, &mut best);
            }
        }
        self.take_best(best);
        self.turns = rung;
    }

    /// Closes the stretch that ends at the last waypoint pushed, if any.
    fn end_stretch(&mut self) {
        if self.last.is_empty() && self.turns.is_empty() {
            return;
        }
        let mut best = 0;
        for (k, s) in self.scores.iter().enumerate() {
            if s.better(self.scores[best]) {
                best = k;
            }
        }
        self.ends.push((self.back.len() - 1, best));
        self.last.clear();
        self.turns.clear();
        self.scores.clear();
    }

    /// The chosen solution of every waypoint, walked back from each stretch's best
    /// end.
    pub fn finish(mut self) -> Vec<Option<usize>> {
        self.end_stretch();
        let mut choice = vec![None; self.back.len()];
        for &(end, best) in &self.ends {
            let (mut t, mut k) = (end, best);
            loop {
                choice[t] = Some(k);
                let b = self.back[t][k];
                if b == u32::MAX {
                    break;
                }
                (t, k) = (t - 1, b as usize);
            }
        }
        choice
    }
}

/// Plans a path through `rungs` (each waypoint's solutions): [`Ladder`] then
/// [`LadderPlan::of`].
pub fn plan(
    rungs: &[Vec<Vec<f64>>],
    max_step: f64,
    cost: &StepCost,
    edge: EdgeCheck<'_>,
) -> LadderPlan {
    let mut ladder = Ladder::new(max_step, cost.clone(), edge);
    for r in rungs {
        ladder.push(r.clone(), None);
    }
    LadderPlan::of_rungs(ladder.finish(), rungs, max_step, cost, edge)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_cost_is_named_with_weights_for_weighted_only() {
        assert_eq!(StepCost::named("l2", None), Ok(StepCost::L2));
        assert_eq!(StepCost::named("LINF", None), Ok(StepCost::Linf));
        let w = vec![1.0, 2.0];
        assert_eq!(
            StepCost::named("weighted", Some(w.clone())),
            Ok(StepCost::Weighted(w.clone()))
        );
        assert_eq!(
            StepCost::named("weighted", None),
            Err(StepCostError::NoWeights)
        );
        assert_eq!(
            StepCost::named("l2", Some(w.clone())),
            Err(StepCostError::Unused)
        );
        assert_eq!(StepCost::named("l3", Some(w)), Err(StepCostError::Unused));
        assert_eq!(StepCost::named("l3", None), Err(StepCostError::Unknown));
    }

    /// Every choice of one solution per waypoint (empty rungs skipped), by brute
    /// force: the least (jumps, cost).
    fn brute(rungs: &[Vec<Vec<f64>>], max_step: f64, cost: &StepCost) -> (usize, f64) {
        let mut best = (usize::MAX, f64::INFINITY);
        let mut idx = vec![0usize; rungs.len()];
        loop {
            let choice: Vec<Option<usize>> = rungs
                .iter()
                .zip(&idx)
                .map(|(r, &i)| (!r.is_empty()).then_some(i))
                .collect();
            let p = LadderPlan::of_rungs(choice, rungs, max_step, cost, &any_edge);
            if p.jumps < best.0 || (p.jumps == best.0 && p.cost < best.1) {
                best = (p.jumps, p.cost);
            }
            // The next index vector.
            let mut t = 0;
            loop {
                if t == rungs.len() {
                    return best;
                }
                idx[t] += 1;
                if idx[t] < rungs[t].len() {
                    break;
                }
                idx[t] = 0;
                t += 1;
            }
        }
    }

    #[test]
    fn the_plan_is_the_brute_force_optimum_on_small_ladders() {
        let mut rng = crate::math::SplitMix64(0x2545_f491_4f6c_dd1d);
        let mut u = || rng.f64();
        for case in 0..300 {
            let waypoints = 2 + case % 5;
            let cost = match case % 3 {
                0 => StepCost::L2,
                1 => StepCost::Linf,
                _ => StepCost::Weighted(vec![1.0, 0.5, 2.0]),
            };
            let rungs: Vec<Vec<Vec<f64>>> = (0..waypoints)
                .map(|_| {
                    // Some empty rungs; up to 4 solutions of 3 joints.
                    let k = (u() * 5.0) as usize;
                    (0..if u() < 0.1 { 0 } else { k.max(1) })
                        .map(|_| (0..3).map(|_| 2.0 * u() - 1.0).collect())
                        .collect()
                })
                .collect();
            let p = plan(&rungs, 0.6, &cost, &any_edge);
            let (j, c) = brute(&rungs, 0.6, &cost);
            assert_eq!(p.jumps, j, "case {case}: {rungs:?}");
            assert!((p.cost - c).abs() < 1e-9, "case {case}: {} vs {c}", p.cost);
            for (t, r) in rungs.iter().enumerate() {
                assert_eq!(p.choice[t].is_some(), !r.is_empty());
            }
        }
    }

    #[test]
    fn state_costs_join_the_steps_cost_as_brute_force_says() {
        let mut rng = crate::math::SplitMix64(0x9e37_79b9_7f4a_7c15);
        let mut u = || rng.f64();
        for case in 0..200 {
            let waypoints = 2 + case % 4;
            let rungs: Vec<Vec<Vec<f64>>> = (0..waypoints)
                .map(|_| {
                    let k = 1 + (u() * 4.0) as usize;
                    (0..k)
                        .map(|_| (0..2).map(|_| u() - 0.5).collect())
                        .collect()
                })
                .collect();
            let state: Vec<Vec<f64>> = rungs
                .iter()
                .map(|r| r.iter().map(|_| 0.5 * u()).collect())
                .collect();
            let mut ladder = Ladder::new(0.6, StepCost::L2, &any_edge);
            for (r, s) in rungs.iter().zip(&state) {
                ladder.push(r.clone(), Some(s));
            }
            let choice = ladder.finish();
            let total = |c: &[Option<usize>]| {
                let p = LadderPlan::of_rungs(c.to_vec(), &rungs, 0.6, &StepCost::L2, &any_edge);
                let st: f64 = c.iter().zip(&state).map(|(k, s)| s[k.unwrap()]).sum();
                (p.jumps, p.cost + st)
            };
            let got = total(&choice);
            // Brute force over every choice.
            let mut best = (usize::MAX, f64::INFINITY);
            let mut idx = vec![0usize; waypoints];
            'all: loop {
                let c: Vec<Option<usize>> = idx.iter().map(|&i| Some(i)).collect();
                let v = total(&c);
                if v.0 < best.0 || (v.0 == best.0 && v.1 < best.1) {
                    best = v;
                }
                for t in 0..waypoints {
                    idx[t] += 1;
                    if idx[t] < rungs[t].len() {
                        continue 'all;
                    }
                    idx[t] = 0;
                }
                break;
            }
            assert_eq!(got.0, best.0, "case {case}");
            assert!(
                (got.1 - best.1).abs() < 1e-9,
                "case {case}: {got:?} vs {best:?}"
            );
        }
    }

    #[test]
    fn the_dynamic_program_over_turns_plans_as_over_every_copy() {
        use std::f64::consts::TAU;
        let mut rng = crate::math::SplitMix64(0x1234_5678_9abc_def0);
        let mut u = || rng.f64();
        for case in 0..300 {
            let (waypoints, joints) = (2 + case % 6, 1 + case % 3);
            let max_step = 0.2 + 2.5 * u();
            // Each solution's joints with one to three copies a whole turn apart,
            // drifting along the path so that copies meet and part.
            let rungs: Vec<TurnRung> = (0..waypoints)
                .map(|_| {
                    (0..1 + (u() * 3.0) as usize)
                        .map(|_| {
                            (0..joints)
                                .map(|_| {
                                    let v = -TAU + 2.0 * u();
                                    (0..1 + (u() * 3.0) as usize)
                                        .map(|k| v + k as f64 * TAU)
                                        .collect()
                                })
                                .collect()
                        })
                        .collect()
                })
                .collect();
            let flat: Vec<Vec<Vec<f64>>> = rungs.iter().map(|r| flatten(r)).collect();
            let state: Vec<Vec<f64>> = flat
                .iter()
                .map(|r| r.iter().map(|_| 0.3 * u()).collect())
                .collect();
            let cost = if case % 2 == 0 {
                StepCost::L2
            } else {
                StepCost::Linf
            };
            let run = |turns: bool| {
                let mut l = Ladder::new(max_step, cost.clone(), &any_edge);
                for ((r, f), s) in rungs.iter().zip(&flat).zip(&state) {
                    if turns {
                        l.push_turns(r.clone(), Some(s));
                    } else {
                        l.push(f.clone(), Some(s));
                    }
                }
                let c = l.finish();
                let p = LadderPlan::of_rungs(c.clone(), &flat, max_step, &cost, &any_edge);
                let st: f64 = c.iter().zip(&state).map(|(k, s)| s[k.unwrap()]).sum();
                (p.jumps, p.cost + st)
            };
            let (a, b) = (run(true), run(false));
            assert_eq!(a.0, b.0, "case {case}: jumps");
            assert!((a.1 - b.1).abs() < 1e-9, "case {case}: {a:?} vs {b:?}");
        }
    }

    #[test]
    fn a_refused_edge_counts_as_a_jump_and_the_plan_goes_round_it() {
        // One joint, two ways from 0 to 0.4: through 0.2 or through -0.1 then 0.3
        // (longer); an obstacle between 0.15 and 0.25 refuses the short way.
        let r = |v: &[f64]| v.iter().map(|&x| vec![x]).collect::<Vec<_>>();
        let rungs = vec![r(&[0.0]), r(&[0.2, -0.1]), r(&[0.4, 0.3]), r(&[0.4])];
        let free = |p: &[f64], q: &[f64]| {
            let (a, b) = (p[0].min(q[0]), p[0].max(q[0]));
            b < 0.15 || a > 0.25
        };
        let open = plan(&rungs, 0.5, &StepCost::L2, &any_edge);
        assert_eq!((open.jumps, open.choice[1]), (0, Some(0)));
        let walled = plan(&rungs, 0.5, &StepCost::L2, &free);
        // Every way crosses 0.15–0.25 somewhere: one jump, taken where it is cheapest.
        assert_eq!(walled.jumps, 1);
        let (brute_jumps, _) = {
            let mut best = (usize::MAX, f64::INFINITY);
            for a in 0..2 {
                for b in 0..2 {
                    let c = vec![Some(0), Some(a), Some(b), Some(0)];
                    let p = LadderPlan::of_rungs(c, &rungs, 0.5, &StepCost::L2, &free);
                    if (p.jumps, p.cost) < best {
                        best = (p.jumps, p.cost);
                    }
                }
            }
            best
        };
        assert_eq!(walled.jumps, brute_jumps);
    }

    #[test]
    fn a_forced_jump_and_a_gap_split_the_path() {
        // One joint: 0 or 3, then 0.1 or 2.9, then only 2.0 reachable (a forced
        // jump), then nothing, then 2.1 or -1.
        let r = |v: &[f64]| v.iter().map(|&x| vec![x]).collect::<Vec<_>>();
        let rungs = vec![
            r(&[0.0, 3.0]),
            r(&[0.1, 2.9]),
            r(&[2.0]),
            vec![],
            r(&[2.1, -1.0]),
        ];
        let p = plan(&rungs, 0.5, &StepCost::L2, &any_edge);
        // One jump either way; the jump counts: 0.1 + 0.9 through 3.0 and 2.9
        // against 0.1 + 1.9 through 0 and 0.1.
        assert_eq!(p.jumps, 1);
        assert!((p.cost - 1.0).abs() < 1e-12, "{p:?}");
        assert_eq!(&p.choice[..3], &[Some(1), Some(1), Some(0)]);
        assert_eq!(p.choice[3], None);
        // After the gap nothing comes before: the solution nearest zero.
        assert_eq!(p.choice[4], Some(1), "{p:?}");
        assert_eq!(p.segments, 3);
        assert_eq!(p.segment, vec![Some(0), Some(0), Some(1), None, Some(2)]);
        assert!(p.jump[2] && !p.jump[4]);
    }

    #[test]
    fn the_jump_is_taken_where_it_moves_least_and_ties_go_toward_zero() {
        // Every way jumps once into 2.9; from 2.0 it is the shortest.
        let r = |v: &[f64]| v.iter().map(|&x| vec![x]).collect::<Vec<_>>();
        let p = plan(&[r(&[0.0, 2.0]), r(&[2.9])], 0.5, &StepCost::L2, &any_edge);
        assert_eq!((p.jumps, p.choice[0]), (1, Some(1)));
        assert!((p.cost - 0.9).abs() < 1e-12);
        // With free jumps the program does not look: the solution nearest zero.
        let mut l = Ladder::new(0.5, StepCost::L2, &any_edge).free_jumps(true);
        l.push(r(&[0.0, 2.0]), None);
        l.push(r(&[2.9]), None);
        assert_eq!(l.finish(), vec![Some(0), Some(0)]);
        // A path and its copy a whole turn up: the same cost, the one nearer zero.
        use std::f64::consts::TAU;
        let rungs = vec![
            r(&[0.3 + TAU, 0.3]),
            r(&[0.5 + TAU, 0.5]),
            r(&[0.6 + TAU, 0.6]),
        ];
        let p = plan(&rungs, 0.5, &StepCost::L2, &any_edge);
        assert_eq!(p.choice, vec![Some(1), Some(1), Some(1)], "{p:?}");
        // A start state near the copy above takes it.
        let mut l = Ladder::new(0.5, StepCost::L2, &any_edge).starting_at(Some(vec![0.2 + TAU]));
        for rung in &rungs {
            l.push(rung.clone(), None);
        }
        assert_eq!(l.finish(), vec![Some(0), Some(0), Some(0)]);
    }
}
