//! Where the rungs are samples of a self-motion: tracks carried from waypoint to
//! waypoint, and the smoothing of the chosen path along it.

use super::rungs::Found;
use super::{FreeAxis, PathOptions, PathSolver, found};
use crate::error::Result;
use crate::math::Iso;
use crate::pose_error::Tolerance;
use crate::solve::ladder::{EdgeCheck, LadderPlan};
use crate::solve::largest_step;
use crate::solve::lm::{LmOptions, refine_lm};
use glam::DAffine3;

/// Smooths a planned path whose rungs were samples of a self-motion (a redundant
/// arm, or a free tool axis): sweep after sweep, each solution moves toward the
/// middle of its neighbours and back onto its pose (a local solve from there), kept
/// where the cost of its two steps and its state cost fall, the steps stay no jumps,
/// the limits hold and (with a collision model) it and its edges are free.
pub(super) struct Smoother<'a> {
    pub(super) solver: &'a dyn PathSolver,
    pub(super) opts: &'a PathOptions,
    pub(super) targets: &'a [Option<DAffine3>],
    pub(super) edge: EdgeCheck<'a>,
}

impl Smoother<'_> {
    /// The sampled rungs of waypoints `range`: fresh samples every
    /// [`PathOptions::resample`] waypoints (and wherever no track arrives), and
    /// `tracks`, the solutions of the waypoint before, carried on by a local solve
    /// (kept where it converges inside the limits, within the step, at an angle in
    /// range, and collision-free with a model).
    pub(super) fn tracked(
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
        let mut fresh = found(self.solver, &fresh_at, self.opts, angles)?;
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
                fresh[k] = found(self.solver, &[Some(target)], self.opts, angles)?.remove(0);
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
    pub(super) fn smooth(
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
