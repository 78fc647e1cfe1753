//! A Cartesian path planned whole: a ladder graph whose rungs are a waypoint's
//! solutions, and a dynamic program that picks one solution per waypoint, first
//! with the fewest jumps (a step in which some joint moves more than the
//! threshold), then with the least cost (the sum of the steps' lengths), as
//! Descartes does. Layers stream: only back-pointers are kept per waypoint.
//!
//! A waypoint without a solution (an empty rung) splits the path: the plan starts
//! again after it, and the split counts as a segment boundary, not as a jump.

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

impl StepCost {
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

/// The largest joint difference between `a` and `b`.
pub fn largest_step(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((y - x).abs()))
}

/// The joint whose values spread most over `rung` (0 for an empty one).
fn widest_joint(rung: &[Vec<f64>]) -> usize {
    let n = rung.first().map_or(0, Vec::len);
    (0..n)
        .max_by(|&a, &b| {
            let spread = |k: usize| {
                let (lo, hi) = rung
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
                        (l.min(q[k]), h.max(q[k]))
                    });
                hi - lo
            };
            spread(a).total_cmp(&spread(b))
        })
        .unwrap_or(0)
}

/// What the dynamic program minimises, in order.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
struct Score {
    jumps: usize,
    cost: f64,
}

impl Score {
    fn better(self, o: Score) -> bool {
        self.jumps < o.jumps || (self.jumps == o.jumps && self.cost < o.cost)
    }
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
    /// The summed cost of the steps that are not jumps.
    pub cost: f64,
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
    /// The plan of `choice` through `rungs`.
    pub fn of(
        choice: Vec<Option<usize>>,
        rungs: &[Vec<Vec<f64>>],
        max_step: f64,
        cost: &StepCost,
        edge: EdgeCheck<'_>,
    ) -> LadderPlan {
        let n = choice.len();
        let (mut jump, mut step, mut segment) = (vec![false; n], vec![0.0; n], vec![None; n]);
        let (mut jumps, mut total, mut segments) = (0, 0.0, 0usize);
        let mut prev: Option<&[f64]> = None;
        for t in 0..n {
            let Some(k) = choice[t] else {
                prev = None;
                continue;
            };
            let q = rungs[t][k].as_slice();
            match prev {
                None => segments += 1,
                Some(p) => {
                    step[t] = largest_step(p, q);
                    if step[t] > max_step || !edge(p, q) {
                        jump[t] = true;
                        jumps += 1;
                        segments += 1;
                    } else {
                        total += cost.of(p, q);
                    }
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
            segments,
        }
    }
}

/// The ladder's dynamic program, fed one rung at a time: it keeps the last rung
/// and one back-pointer per solution of every rung (4 bytes each).
pub struct Ladder<'a> {
    edge: EdgeCheck<'a>,
    max_step: f64,
    cost: StepCost,
    /// The previous rung's solutions (borrowed: the caller holds the rungs) and
    /// their scores.
    last: &'a [Vec<f64>],
    scores: Vec<Score>,
    /// Per waypoint, per solution, the solution before it (`u32::MAX`: none).
    back: Vec<Vec<u32>>,
    /// Per finished stretch (waypoints between empty rungs): its last waypoint
    /// and its best final solution.
    ends: Vec<(usize, usize)>,
}

impl<'a> Ladder<'a> {
    /// An empty ladder: jumps are steps with a joint change above `max_step`, or
    /// that `edge` refuses.
    pub fn new(max_step: f64, cost: StepCost, edge: EdgeCheck<'a>) -> Ladder<'a> {
        Ladder {
            edge,
            max_step,
            cost,
            last: &[],
            scores: Vec::new(),
            back: Vec::new(),
            ends: Vec::new(),
        }
    }

    /// Adds the next waypoint's solutions (possibly none).
    pub fn push(&mut self, rung: &'a [Vec<f64>]) {
        if rung.is_empty() {
            self.end_stretch();
            self.back.push(Vec::new());
            return;
        }
        let mut back = vec![u32::MAX; rung.len()];
        let mut scores = Vec::with_capacity(rung.len());
        // A jump adds no cost: the best way in by a jump is the best previous score
        // plus one jump, whatever the solution. A step that is no jump moves every
        // joint by at most `max_step`: only the previous solutions within that of
        // it along the joint they spread most over are candidates (sorted by it).
        let mut jump_in: Option<(Score, u32)> = None;
        for (i, s) in self.scores.iter().enumerate() {
            let via = Score {
                jumps: s.jumps + 1,
                cost: s.cost,
            };
            if jump_in.is_none_or(|(b, _)| via.better(b)) {
                jump_in = Some((via, i as u32));
            }
        }
        let axis = widest_joint(self.last);
        let mut order: Vec<u32> = (0..self.last.len() as u32).collect();
        order.sort_by(|&a, &b| self.last[a as usize][axis].total_cmp(&self.last[b as usize][axis]));
        let keys: Vec<f64> = order.iter().map(|&i| self.last[i as usize][axis]).collect();
        for (j, q) in rung.iter().enumerate() {
            let mut best = jump_in;
            let from = keys.partition_point(|&v| v < q[axis] - self.max_step);
            for (&i, &v) in order[from..].iter().zip(&keys[from..]) {
                if v > q[axis] + self.max_step {
                    break;
                }
                let (p, s) = (&self.last[i as usize], self.scores[i as usize]);
                if largest_step(p, q) > self.max_step || !(self.edge)(p, q) {
                    continue;
                }
                let step = Score {
                    jumps: s.jumps,
                    cost: s.cost + self.cost.of(p, q),
                };
                if best.is_none_or(|(b, bi)| step.better(b) || (!b.better(step) && i < bi)) {
                    best = Some((step, i));
                }
            }
            match best {
                Some((score, i)) => {
                    scores.push(score);
                    back[j] = i;
                }
                None => scores.push(Score {
                    jumps: 0,
                    cost: 0.0,
                }),
            }
        }
        self.scores = scores;
        self.last = rung;
        self.back.push(back);
    }

    /// Closes the stretch that ends at the last waypoint pushed, if any.
    fn end_stretch(&mut self) {
        if self.last.is_empty() {
            return;
        }
        let mut best = 0;
        for (k, s) in self.scores.iter().enumerate() {
            if s.better(self.scores[best]) {
                best = k;
            }
        }
        self.ends.push((self.back.len() - 1, best));
        self.last = &[];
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
        ladder.push(r);
    }
    LadderPlan::of(ladder.finish(), rungs, max_step, cost, edge)
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let p = LadderPlan::of(choice, rungs, max_step, cost, &any_edge);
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
            assert!((p.cost - c).abs() < 1e-12, "case {case}: {} vs {c}", p.cost);
            for (t, r) in rungs.iter().enumerate() {
                assert_eq!(p.choice[t].is_some(), !r.is_empty());
            }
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
                    let p = LadderPlan::of(c, &rungs, 0.5, &StepCost::L2, &free);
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
        // One joint: 0, 0.1, then only 2.0 reachable (a forced jump), then nothing,
        // then 2.1.
        let r = |v: &[f64]| v.iter().map(|&x| vec![x]).collect::<Vec<_>>();
        let rungs = vec![
            r(&[0.0, 3.0]),
            r(&[0.1, 2.9]),
            r(&[2.0]),
            vec![],
            r(&[2.1, -1.0]),
        ];
        let p = plan(&rungs, 0.5, &StepCost::L2, &any_edge);
        // Through 3.0, 2.9, 2.0 would be one jump too (2.9 → 2.0 is 0.9): the cost
        // decides, 0.1 against 0.1 — either way one jump, cost 0.1.
        assert_eq!(p.jumps, 1);
        assert!((p.cost - 0.1).abs() < 1e-12);
        assert_eq!(p.choice[3], None);
        assert_eq!(
            p.choice[4],
            Some(0),
            "2.1, nearest the last segment is not asked: {p:?}"
        );
        assert_eq!(p.segments, 3);
        assert_eq!(p.segment, vec![Some(0), Some(0), Some(1), None, Some(2)]);
        assert!(p.jump[2] && !p.jump[4]);
    }
}
