//! Trajectories: poses that are ordered paths, each pose seeded by the last
//! converged solution of its path and solved with `closest`, so that the joints
//! follow the path on one branch.
//!
//! One behaviour everywhere (the command line, Rust and Python): a path's state is
//! its last *converged* solution. A pose without a solution is reported
//! (`no-solution`) and does not steer the path: the next pose is seeded by, and its
//! step measured from, the last converged solution. A path's state does not depend
//! on how its poses are batched, nor on invalid rows between them (they never reach
//! here). A path's first pose (or every pose until one converges) is seeded by its
//! own seed where it has one, and otherwise solved with the preference asked for
//! (`closest` becoming `first`). A converged pose whose largest joint step from the
//! last converged solution exceeds `max_step` gets [`Status::BranchChange`].
//!
//! The poses of a batch are solved in waves: wave w holds the w-th pose of every
//! path in the batch, so many paths solve side by side.

use super::options::Prefer;
use super::outcome::{Outcome, Status};
use super::problem::Problem;
use super::{PoseOutcome, largest_step};
use crate::error::{Error, Result};
use crate::robot::FreeChain;
use std::collections::HashSet;

/// How [`Paths::solve`] solves a set of poses with a preference.
pub type SolveWith<'a> = dyn FnMut(&[Problem], Prefer) -> Result<Vec<PoseOutcome>> + 'a;

/// The state of the paths of a stream of poses: which paths ended (a path may not
/// come back after another), the current one and its last converged solution.
#[derive(Clone, Debug)]
pub struct Paths {
    max_step: f64,
    closed: HashSet<String>,
    current: Option<String>,
    /// The current path's last converged solution (free joints).
    last: Option<Vec<f64>>,
}

impl Paths {
    /// Paths whose converged poses may step at most `max_step` (rad, or robot units
    /// for a prismatic joint) from the last converged solution before the step is a
    /// `branch-change`. `max_step` must be a positive number.
    pub fn new(max_step: f64) -> Result<Paths> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(Error::param(
                "max-step",
                crate::text::num(max_step),
                "must be a positive number",
            ));
        }
        Ok(Paths {
            max_step,
            closed: HashSet::new(),
            current: None,
            last: None,
        })
    }

    /// The largest step before a `branch-change`.
    pub fn max_step(&self) -> f64 {
        self.max_step
    }

    /// Solves the next poses of the stream: `problems[k]` belongs to the path named
    /// `keys[k]` (`None`: the one unnamed path), the rows of a path together and in
    /// order. `solve` solves a set of poses with a preference.
    pub fn solve(
        &mut self,
        chain: &FreeChain,
        problems: &[Problem],
        keys: &[Option<&str>],
        prefer: Prefer,
        solve: &mut SolveWith<'_>,
    ) -> Result<Vec<Outcome>> {
        let n = chain.n();
        let (groups, mut prev) = self.group(problems, keys)?;
        let mut outcomes: Vec<Option<Outcome>> = vec![None; problems.len()];
        let longest = groups.iter().map(Vec::len).max().unwrap_or(0);
        for w in 0..longest {
            // Seeded by the path's last converged solution, else by the pose's own
            // seed (closest); without either, with the preference asked for.
            let (mut seeded, mut fresh) = (Vec::new(), Vec::new());
            for (g, group) in groups.iter().enumerate() {
                let Some(&t) = group.get(w) else { continue };
                match &prev[g] {
                    Some(q) => seeded.push((g, problems[t].clone().seeded(q))),
                    None if problems[t].seed.is_some() => seeded.push((g, problems[t].clone())),
                    None => fresh.push((g, problems[t].clone())),
                }
            }
            let waves = [(seeded, Prefer::Closest), (fresh, prefer.unseeded())];
            for (set, p) in waves {
                if set.is_empty() {
                    continue;
                }
                let ps: Vec<Problem> = set.iter().map(|(_, pb)| pb.clone()).collect();
                let solved = solve(&ps, p)?;
                for ((g, _), o) in set.iter().zip(solved) {
                    let t = groups[*g][w];
                    outcomes[t] = Some(self.outcome(chain, &mut prev[*g], o, n));
                }
            }
        }
        // The current path goes on in the next batch from its last converged solution.
        if let Some(p) = prev.pop() {
            self.last = p;
        }
        Ok(outcomes
            .into_iter()
            .map(|o| o.expect("every pose solved"))
            .collect())
    }

    /// The poses' paths in order of appearance (indices into the batch), each with
    /// its last converged solution so far.
    #[allow(clippy::type_complexity)]
    fn group(
        &mut self,
        problems: &[Problem],
        keys: &[Option<&str>],
    ) -> Result<(Vec<Vec<usize>>, Vec<Option<Vec<f64>>>)> {
        if keys.len() != problems.len() {
            return Err(Error::param(
                "paths",
                keys.len(),
                format!("need one path key per pose ({})", problems.len()),
            ));
        }
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut prev: Vec<Option<Vec<f64>>> = Vec::new();
        for (t, key) in keys.iter().enumerate() {
            let key = key.unwrap_or_default();
            if self.current.as_deref() != Some(key) {
                if self.closed.contains(key) {
                    return Err(Error::Trajectory {
                        row: problems[t].row,
                        message: format!(
                            "path `{}` comes back after other paths (a trajectory needs each path's rows together, in order)",
                            crate::text::clip(key, 40)
                        ),
                    });
                }
                if let Some(c) = self.current.replace(key.to_string()) {
                    self.closed.insert(c);
                }
                self.last = None;
                groups.push(Vec::new());
                prev.push(None);
            } else if groups.is_empty() {
                // The path goes on from the previous batch.
                groups.push(Vec::new());
                prev.push(self.last.clone());
            }
            groups.last_mut().expect("a group").push(t);
        }
        Ok((groups, prev))
    }

    /// A pose's outcome on its path: its step from the path's last converged
    /// solution, which it replaces when it converged.
    fn outcome(
        &self,
        chain: &FreeChain,
        last: &mut Option<Vec<f64>>,
        o: PoseOutcome,
        n: usize,
    ) -> Outcome {
        let converged = o.converged();
        let mut step = None;
        if converged {
            let x = chain.free_of(&o.solutions[0].q);
            debug_assert_eq!(x.len(), n);
            step = last.as_ref().map(|p| largest_step(&x, p));
            *last = Some(x);
        }
        let collides = o.collides;
        Outcome {
            status: match step {
                _ if !converged && collides => Status::Collision,
                _ if !converged => Status::NoSolution,
                Some(d) if d > self.max_step => Status::BranchChange,
                _ => Status::Converged,
            },
            solutions: o.solutions,
            iterations: o.iterations,
            step,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::Solution;
    use crate::solve::stages::testing::puma;

    fn pose(q: &[f64], converged: bool) -> PoseOutcome {
        PoseOutcome {
            solutions: vec![Solution {
                q: q.to_vec(),
                pos_err: 0.0,
                rot_err: 0.0,
                converged,
                clearance: None,
                branch: None,
            }],
            iterations: 1,
            lm_iterations: 0,
            collides: false,
        }
    }

    /// A stand-in solver: pose k's answer is `answers[row]`, recording the seed it got.
    fn fake(
        answers: Vec<(Vec<f64>, bool)>,
        seeds: &mut Vec<(u64, Option<f64>, Prefer)>,
    ) -> impl FnMut(&[Problem], Prefer) -> Result<Vec<PoseOutcome>> + '_ {
        move |ps, p| {
            Ok(ps
                .iter()
                .map(|pb| {
                    seeds.push((pb.row, pb.seed.map(|s| s[0]), p));
                    let (q, c) = &answers[pb.row as usize];
                    pose(q, *c)
                })
                .collect())
        }
    }

    #[test]
    fn an_unconverged_pose_does_not_steer_the_path() {
        let chain = puma();
        let t = chain.fk(&[0.0; 6]);
        let ps: Vec<Problem> = (0..3).map(|r| Problem::new(t, r)).collect();
        let answers = vec![
            (vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0], true),
            (vec![2.0, 1.0, 0.0, 0.0, 0.0, 0.0], false),
            (vec![0.12, 0.0, 0.0, 0.0, 0.0, 0.0], true),
        ];
        let mut seeds = Vec::new();
        let mut paths = Paths::new(0.5).unwrap();
        let out = paths
            .solve(
                &chain,
                &ps,
                &[None; 3],
                Prefer::First,
                &mut fake(answers, &mut seeds),
            )
            .unwrap();
        assert_eq!(out[1].status, Status::NoSolution);
        assert_eq!(out[1].step, None);
        // Pose 2 is seeded by, and measured from, pose 0: not the failed attempt.
        assert_eq!(seeds[2], (2, Some(0.1), Prefer::Closest));
        assert_eq!(out[2].status, Status::Converged);
        assert!((out[2].step.unwrap() - 0.02).abs() < 1e-12);
        assert_eq!(seeds[0].2, Prefer::First);
    }

    #[test]
    fn a_path_goes_on_across_batches_and_an_empty_batch_does_not_reset_it() {
        let chain = puma();
        let t = chain.fk(&[0.0; 6]);
        let answers = vec![
            (vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0], true),
            (vec![0.9, 0.0, 0.0, 0.0, 0.0, 0.0], true),
        ];
        let mut seeds = Vec::new();
        let mut paths = Paths::new(0.5).unwrap();
        let mut f = fake(answers, &mut seeds);
        paths
            .solve(
                &chain,
                &[Problem::new(t, 0)],
                &[Some("a")],
                Prefer::First,
                &mut f,
            )
            .unwrap();
        // A batch of only invalid rows reaches the paths as no poses at all.
        paths
            .solve(&chain, &[], &[], Prefer::First, &mut f)
            .unwrap();
        let out = paths
            .solve(
                &chain,
                &[Problem::new(t, 1)],
                &[Some("a")],
                Prefer::First,
                &mut f,
            )
            .unwrap();
        assert_eq!(out[0].status, Status::BranchChange);
        assert!((out[0].step.unwrap() - 0.8).abs() < 1e-12);
        drop(f);
        assert_eq!(seeds[1], (1, Some(0.1), Prefer::Closest));
    }

    #[test]
    fn a_path_may_not_come_back_and_max_step_is_checked() {
        let chain = puma();
        let t = chain.fk(&[0.0; 6]);
        let ps: Vec<Problem> = (0..3).map(|r| Problem::new(t, r)).collect();
        let answers = vec![(vec![0.0; 6], true); 3];
        let mut seeds = Vec::new();
        let mut paths = Paths::new(0.5).unwrap();
        let keys = [Some("a"), Some("b"), Some("a")];
        let e = paths
            .solve(
                &chain,
                &ps,
                &keys,
                Prefer::First,
                &mut fake(answers, &mut seeds),
            )
            .unwrap_err();
        assert!(e.to_string().contains("comes back"), "{e}");
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Paths::new(bad).is_err());
        }
    }
}
