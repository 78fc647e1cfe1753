//! One pose's working state through the stages ([`Work`]): the distinct solutions
//! found, the best attempt, and the counters the stopping rules read.

use super::options::SolveOptions;
use crate::robot::{FreeChain, JointKind, MAX_VARS};
use crate::solve::lm::LmStat;

/// The distance of joint k's values `a` and `b` (modulo 2π for a revolute joint).
#[inline]
pub fn joint_distance_1(chain: &FreeChain, k: usize, a: f64, b: f64) -> f64 {
    let d = a - b;
    match chain.joint(k).kind {
        JointKind::Revolute => {
            (d - std::f64::consts::TAU * (d / std::f64::consts::TAU).round()).abs()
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

/// Whether `a` and `b` lie within `reach` of each other by [`joint_distance`],
/// stopping at the first joint that does not.
pub fn joint_within(chain: &FreeChain, a: &[f64], b: &[f64], reach: f64) -> bool {
    (0..a.len()).all(|k| joint_distance_1(chain, k, a[k], b[k]) <= reach)
}

/// One pose's progress: solutions found, the best attempt, counters. Fixed-size
/// joint vectors, so the per-pose work does not allocate but to keep a solution.
#[derive(Clone, Debug)]
pub struct Work {
    /// The distinct converged solutions found (free joints), in the order found.
    pub sols: Vec<([f64; MAX_VARS], LmStat)>,
    /// The best attempt: converged first, else the smallest squared error.
    pub best: Option<([f64; MAX_VARS], LmStat)>,
    /// f64 LM iterations spent over all starts.
    pub lm_iterations: usize,
    /// Colony iterations the pose took part in.
    pub iterations: usize,
    /// Colony iterations in a row that found no new solution.
    pub barren: usize,
    /// Seconds charged against the budget.
    pub spent: f64,
    /// The pose needs no more colony iterations.
    pub done: bool,
    /// With a collision model: distinct points that meet the pose but collide
    /// (branch hops start from them too).
    pub colliding: Vec<[f64; MAX_VARS]>,
}

impl Work {
    pub fn new() -> Self {
        Work {
            sols: Vec::new(),
            best: None,
            lm_iterations: 0,
            iterations: 0,
            barren: 0,
            spent: 0.0,
            done: false,
            colliding: Vec::new(),
        }
    }

    /// Keeps a refined point as the best attempt if it is, and as a solution if it
    /// converged and is distinct from those found.
    pub fn consider(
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
            } else if s.collides {
                (1, score(s, opts))
            } else {
                (2, s.pos_err * s.pos_err + s.rot_err * s.rot_err)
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
                .all(|q| !joint_within(chain, &q.0[..n], &x[..n], opts.distinct))
        {
            self.sols.push((*x, st));
        }
        if st.collides
            && self.colliding.len() < 64
            && self
                .colliding
                .iter()
                .all(|q| !joint_within(chain, &q[..n], &x[..n], opts.distinct))
        {
            self.colliding.push(*x);
        }
    }
}

/// A solution's error scaled by the tolerances (a free part counts 0).
pub fn score(r: &LmStat, o: &SolveOptions) -> f64 {
    // A free part's error is 0 whatever its scale.
    let (p, q) = o.tolerance().scales();
    r.pos_err / p.unwrap_or(1.0) + r.rot_err / q.unwrap_or(1.0)
}
