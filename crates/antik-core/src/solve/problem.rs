//! One pose as the pipeline sees it ([`Problem`]: its target, its row key and its
//! seed), and the context every stage reads ([`Ctx`]): the chain, the poses, the
//! options and the LM settings derived from them.

use super::options::{MAX_TRIED, Prefer, Refine, SolveOptions};
use crate::colony::{Colony, StopRule};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::robot::{FreeChain, MAX_VARS};
use crate::solve::lm::{Clear, LmOptions, LmStat, lm_clear_in_place, lm_in_place};
use std::sync::atomic::Ordering;

/// One pose to solve.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The target, rigid (re-orthonormalised).
    pub target: Iso,
    /// Its global row: the key of its random stream, so that its answer does not
    /// depend on the batch it is solved in.
    pub row: u64,
    /// Its seed (free joints, inside their limits): its first start, and the
    /// reference of [`Prefer::Closest`].
    pub seed: Option<[f64; MAX_VARS]>,
}

impl Problem {
    /// A pose without a seed.
    pub fn new(target: Iso, row: u64) -> Problem {
        Problem {
            target,
            row,
            seed: None,
        }
    }

    /// The same pose seeded by the free joints `x`.
    pub fn seeded(mut self, x: &[f64]) -> Problem {
        let mut s = [0.0; MAX_VARS];
        s[..x.len()].copy_from_slice(x);
        self.seed = Some(s);
        self
    }
}

/// What every stage reads: the chain, the poses, the options, and what follows
/// from them.
pub struct Ctx<'a> {
    /// The reduced chain.
    pub chain: &'a FreeChain,
    /// The poses.
    pub problems: &'a [Problem],
    /// The options (validated).
    pub opts: &'a SolveOptions,
    /// The per-iteration polish of a candidate.
    pub lm: LmOptions,
    /// A longer LM run: from a seed, a hop, and the `closest` polish.
    pub long_lm: LmOptions,
    /// Distinct solutions a pose collects before it stops.
    pub want: usize,
    /// Candidates polished per pose and iteration.
    pub per_round: usize,
    /// With a collision model: what a polish keeps clear of.
    pub clear: Option<Clear<'a>>,
    /// More free joints than constrained axes: a self-motion to slide along.
    pub redundant: bool,
    /// With the branch search ([`super::branches::applies`]): the arm's structure.
    pub structure: Option<super::branches::Structure>,
}

impl<'a> Ctx<'a> {
    /// Checks the poses against the chain and the options: seeds inside the limits,
    /// a reference of the right length, a seed or a reference for every pose of
    /// `closest`.
    pub fn new(
        chain: &'a FreeChain,
        problems: &'a [Problem],
        opts: &'a SolveOptions,
    ) -> Result<Ctx<'a>> {
        let n = chain.n();
        for p in problems {
            let Some(s) = &p.seed else { continue };
            for (k, &v) in s[..n].iter().enumerate() {
                let [lo, hi] = chain.joint(k).limits;
                if !(v.is_finite() && v >= lo && v <= hi) {
                    return Err(Error::param(
                        "seed",
                        crate::text::num(v),
                        format!(
                            "row {}: free joint {} must be finite and within its limits [{lo}, {hi}]",
                            p.row,
                            k + 1
                        ),
                    ));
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
            && let Some(p) = problems.iter().find(|p| p.seed.is_none())
        {
            return Err(Error::param(
                "prefer",
                "closest",
                format!("row {}: needs a seed for every pose, or a reference", p.row),
            ));
        }
        let lm = LmOptions {
            max_iter: opts.lm_iter,
            tol: opts.tolerance(),
            clamp: true,
            ..LmOptions::default()
        };
        let long_lm = LmOptions {
            max_iter: opts.seed_iter,
            ..lm
        };
        let want = opts.wanted();
        let clear = opts.collision.as_deref().map(|model| Clear {
            model,
            margin: opts.margin,
            clock: None,
        });
        Ok(Ctx {
            chain,
            problems,
            opts,
            lm,
            long_lm,
            want,
            per_round: opts.polish * want,
            clear,
            redundant: {
                let axes = opts
                    .tolerance()
                    .mask()
                    .map_or(6, |m| m.iter().filter(|v| **v > 0.0).count());
                chain.n() > axes
            },
            structure: super::branches::applies(chain, opts)
                .then(|| super::branches::Structure::of(chain)),
        })
    }

    /// Polishes `x` towards pose `p`'s target by f64 LM. With a collision model a
    /// solution must also be collision-free: a point that meets the pose but
    /// collides is polished again keeping clear of collisions (a redundant arm
    /// slides along its self-motion out of them), and is kept, marked `collides`,
    /// when that fails (branch hops start from it).
    pub fn refine(&self, p: usize, x: &mut [f64], lm: &LmOptions) -> LmStat {
        let target = self.target(p);
        let mut st = lm_in_place(self.chain, target, x, lm);
        let Some(c) = &self.clear else { return st };
        if !st.converged || c.free(self.chain, x) {
            return st;
        }
        // A non-redundant arm cannot slide: its branch is a point; the hops look for
        // another.
        if !self.redundant {
            st.converged = false;
            st.collides = true;
            return st;
        }
        let mut y = [0.0f64; MAX_VARS];
        let n = x.len();
        y[..n].copy_from_slice(x);
        let clear = lm_clear_in_place(self.chain, target, &mut y[..n], lm, c);
        if clear.converged {
            x.copy_from_slice(&y[..n]);
            return LmStat {
                iterations: st.iterations + clear.iterations,
                ..clear
            };
        }
        st.iterations += clear.iterations;
        st.converged = false;
        st.collides = true;
        st
    }

    /// Whether the free joints `x` are collision-free (true without a model).
    pub fn free(&self, x: &[f64]) -> bool {
        self.clear.as_ref().is_none_or(|c| c.free(self.chain, x))
    }

    /// Free joints.
    pub fn n(&self) -> usize {
        self.chain.n()
    }

    /// Pose `p`'s target.
    pub fn target(&self, p: usize) -> &Iso {
        &self.problems[p].target
    }

    /// Pose `p`'s seed.
    pub fn seed(&self, p: usize) -> Option<&[f64]> {
        self.problems[p].seed.as_ref().map(|s| &s[..self.n()])
    }

    /// What `closest` is close to for pose `p`: its seed, else the reference
    /// (checked by [`Ctx::new`] when the preference is `closest`).
    pub fn reference(&self, p: usize) -> &[f64] {
        self.seed(p)
            .or(self.opts.reference.as_deref())
            .expect("checked: a seed or a reference")
    }

    /// Whether the solve was asked to stop.
    pub fn cancelled(&self) -> bool {
        self.opts
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// The colony of this batch: one problem per pose, keyed by its row, with the
    /// tolerance mask and the preference's secondary order. An ant's local search is
    /// done once its error is well inside the tolerances (the f64 polish takes it
    /// the rest of the way); with one solution a pose the ants after the first that
    /// converged are not needed (lazy ants).
    pub fn colony(&self) -> Result<Colony> {
        let opts = self.opts;
        let stop = match opts.refine {
            Refine::None => StopRule {
                err_tol: Some(finest(opts) as f32),
                stall: None,
            },
            Refine::Lm => StopRule::default(),
        };
        let mut params = opts.colony.clone();
        let t = 0.1 * finest(opts);
        params.ls_done = params.ls_done.max(t * t);
        params.lazy = self.want == 1 && params.local_steps > 0;
        let targets: Vec<Iso> = self.problems.iter().map(|p| p.target).collect();
        let rows: Vec<u64> = self.problems.iter().map(|p| p.row).collect();
        let seed_of = |p: usize| self.seed(p);
        Ok(
            Colony::new(params, self.chain.clone(), targets, opts.seed, stop)?
                .with_rows(&rows)?
                .with_tolerance(&opts.tolerance())
                .with_world(
                    opts.collision.as_deref().filter(|_| opts.kernel_collision),
                    opts.margin,
                )
                .with_secondary(super::prefer::secondary(
                    self.chain,
                    self.problems.len(),
                    &seed_of,
                    opts,
                )),
        )
    }
}

/// The smallest finite tolerance of a pose's axes (both parts).
pub fn finest(o: &SolveOptions) -> f64 {
    let (p, q) = o.tolerance().scales();
    p.into_iter().chain(q).fold(f64::INFINITY, f64::min)
}

const _: () = assert!(MAX_TRIED <= u16::MAX as usize);
