//! [`SolverBuilder`]: every option of a solve, set one by one and checked together
//! by [`SolverBuilder::build`].

use super::{Backend, Robot, Solver};
use crate::error::{Error, Result};
use crate::solve::{Prefer, Refine, SolveOptions, Starts};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// Longest time budget a pose may have: a day, in milliseconds.
pub const MAX_BUDGET_MS: f64 = 86_400_000.0;
/// Shortest time budget a pose may have, in milliseconds (a microsecond).
pub const MIN_BUDGET_MS: f64 = 1e-3;

/// Builds a [`Solver`]; every setter's range is checked by [`SolverBuilder::build`].
#[derive(Clone, Debug)]
pub struct SolverBuilder<'a> {
    robot: &'a Robot,
    opts: SolveOptions,
    backend: Backend,
    fixed: Vec<(usize, f64)>,
    position_only: bool,
    budget_ms: Option<f64>,
    reference: Option<Vec<f64>>,
    /// Whether a margin was asked for (it means nothing without a collision model).
    margin_set: bool,
}

macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident: $t:ty => |$o:ident, $v:ident| $set:expr;)*) => {
        $(
            $(#[$doc])*
            pub fn $name(mut self, $v: $t) -> Self {
                let $o = &mut self.opts;
                $set;
                self
            }
        )*
    };
}

impl<'a> SolverBuilder<'a> {
    pub(crate) fn new(robot: &'a Robot) -> Self {
        SolverBuilder {
            robot,
            opts: SolveOptions::new(),
            backend: Backend::Auto,
            fixed: Vec::new(),
            position_only: false,
            budget_ms: None,
            reference: None,
            margin_set: false,
        }
    }

    /// The backend (default [`Backend::Auto`]).
    pub fn backend(mut self, b: Backend) -> Self {
        self.backend = b;
        self
    }

    setters! {
        /// Distinct solutions wanted per pose (1..=64, default 1).
        solutions: usize => |o, k| o.solutions = k;
        /// Position tolerance, robot units (default 1e-5).
        pos_tol: f64 => |o, v| o.pos_tol = v;
        /// Rotation tolerance, rad (default 1e-4).
        rot_tol: f64 => |o, v| o.rot_tol = v;
        /// Per-axis tolerances in the target's frame (x, y, z in robot units, rx, ry,
        /// rz in rad), replacing the position and rotation tolerances; an infinite
        /// one leaves its axis free: a partial pose.
        axis_tol: [f64; 6] => |o, t| o.axes = Some(t);
        /// Most colony iterations per pose (default 64).
        max_iter: usize => |o, n| o.colony.max_iter = n;
        /// Seed of the random streams (default 1).
        seed: u64 => |o, s| o.seed = s;
        /// Which solution comes first (default [`Prefer::First`]); [`Prefer::Closest`]
        /// needs a seed for every pose, or a [`SolverBuilder::reference`].
        prefer: Prefer => |o, p| o.prefer = p;
        /// With a preference: whether the colony ranks its converged ants by it
        /// (default false: measured, it changes little).
        prefer_in_f: bool => |o, on| o.prefer_in_f = on;
        /// With a preference: distinct solutions collected per pose before choosing
        /// (1..=64, default 8).
        pool: usize => |o, k| o.pool = k;
        /// With [`Prefer::Closest`]: rounds that move the chosen solution towards the
        /// seed while it keeps meeting the tolerances, and a second start mirrored
        /// through the seed (0 = neither; default 16).
        toward: usize => |o, k| o.toward = k;
        /// With several solutions (and `closest` where the seed fails): branch hops
        /// (default on).
        hops: bool => |o, on| o.hops = on;
        /// With every solution wanted of a chain of at most six free joints: the
        /// branch search (closed forms, hops and random f64 starts, every branch
        /// polished to the floor) instead of the colony; on by default.
        branch_search: bool => |o, on| o.branch_search = on;
        /// Every in-limit 2π copy of a solution as a solution of its own: a revolute
        /// joint whose range spans more than 2π reaches a pose at several values.
        /// Off by default: one copy a solution, for [`Prefer::Closest`] the one nearest
        /// the seed (or the reference), for [`Prefer::Margin`] the one nearest the
        /// middle of the range, else the one nearest the pose's seed, else nearest 0.
        copies: bool => |o, on| o.copies = on;
        /// With several solutions: colony iterations in a row without a new solution
        /// after which a pose that has one stops (default 3).
        patience: usize => |o, k| o.patience = k;
        /// Joint-space distance below which two solutions are one (rad, robot units
        /// for prismatic joints; default 1e-3).
        distinct: f64 => |o, v| o.distinct = v;
        /// Candidates polished in f64 per pose and iteration, per wanted solution
        /// (default 2).
        polish: usize => |o, k| o.polish = k;
        /// f64 LM iterations of each polish (default 3).
        lm_iter: usize => |o, k| o.lm_iter = k;
        /// With several solutions: factor on the pheromone of each branch found,
        /// every iteration (1 = none, the default).
        repel: f64 => |o, v| o.repel = v;
        /// Local refinement after the colony (default [`Refine::Lm`]).
        refine: Refine => |o, r| o.refine = r;
        /// Ants per pose and iteration (default 8).
        ants: usize => |o, k| o.colony.ants = k;
        /// Digits per joint of the colony's encoding (default 4).
        digits: usize => |o, k| o.colony.d = k;
        /// Global evaporation α of the colony (its learning rate, default 0.1).
        alpha: f64 => |o, v| o.colony.alpha = v;
        /// Ants of each group that deposit pheromone (default 2).
        rank: usize => |o, k| o.colony.rank = k;
        /// f32 LM steps of every ant in the kernel (0 = the pure colony; default 16).
        local_steps: usize => |o, k| o.colony.local_steps = k;
        /// An ant's local search stops as stalled when, after two steps or more, its
        /// squared error is above this times that of two steps before (0 = never;
        /// default 0.9).
        ls_stall: f64 => |o, v| o.colony.ls_stall = v;
        /// Deposit pheromone on the refined points' digits (default) rather than on
        /// the walked paths.
        lamarck: bool => |o, on| o.colony.lamarck = on;
        /// Where the ants start: the colony (default) or random multistart.
        starts: Starts => |o, s| *o = o.clone().with_starts(s);
    }

    /// Collision-aware IK: every solution collision-free with `c`'s spheres and world
    /// (made for this robot).
    pub fn collision(mut self, c: &super::Collision) -> Self {
        self.opts.collision = Some(c.model.clone());
        self
    }

    /// With a collision model: distances below `m` (robot units; default 0.01, at
    /// most the arm's reach) are penalised by the polish, which so keeps a margin
    /// where it can. Without a collision model, [`SolverBuilder::build`] refuses it.
    pub fn margin(mut self, m: f64) -> Self {
        self.opts.margin = m;
        self.margin_set = true;
        self
    }

    /// With a collision model: whether the colony's kernel sees the obstacles (an
    /// ant's penetration into them counts in F and in its error, so the colony ranks
    /// and learns from clear ants and a colliding ant is no hit). Off by default:
    /// measured, it does not raise success on the bundled scenes (the host's polish,
    /// hops and checks already see the obstacles) and costs time. On without a
    /// collision model, [`SolverBuilder::build`] refuses it.
    pub fn kernel_collision(mut self, on: bool) -> Self {
        self.opts.kernel_collision = on;
        self
    }

    /// Every distinct solution found within the budget: 64 solutions wanted, and a
    /// pose stops after 8 colony iterations in a row without a new one (a later
    /// [`SolverBuilder::patience`] overrides that).
    pub fn all_solutions(mut self) -> Self {
        self.opts = self.opts.all_solutions();
        self
    }

    /// Position only: every position axis within the position tolerance, the
    /// orientation free.
    pub fn position_only(mut self) -> Self {
        self.position_only = true;
        self
    }

    /// A time budget per pose, in milliseconds (at least 0.001, at most a day): a
    /// pose stops once its share of the CPU time reaches it; with a preference it
    /// collects solutions until then (answers then depend on the machine's speed).
    pub fn budget_ms(mut self, ms: f64) -> Self {
        self.budget_ms = Some(ms);
        self
    }

    /// A time budget per pose (see [`SolverBuilder::budget_ms`]).
    pub fn budget(self, b: Duration) -> Self {
        self.budget_ms(b.as_secs_f64() * 1e3)
    }

    /// With [`Prefer::Closest`]: the joints (all of the robot's) to be close to for a
    /// pose without a seed.
    pub fn reference(mut self, q: Vec<f64>) -> Self {
        self.reference = Some(q);
        self
    }

    /// Holds joint `joint` (1-based) at `value`, which must lie inside its limits
    /// (a joint held twice is an error).
    pub fn fix(mut self, joint: usize, value: f64) -> Self {
        self.fixed.push((joint, value));
        self
    }

    /// When set (for example by a Ctrl-C handler), solving stops at the next colony
    /// iteration with [`Error::Interrupted`].
    pub fn cancel(mut self, flag: Arc<AtomicBool>) -> Self {
        self.opts.cancel = Some(flag);
        self
    }

    /// Checks the options, reduces the chain and creates the backend.
    pub fn build(self) -> Result<Solver> {
        let mut opts = self.opts;
        if self.position_only {
            if opts.axes.is_some() {
                return Err(Error::param(
                    "position-only",
                    "true",
                    "per-axis tolerances are given too: give one of them",
                ));
            }
            let (p, f) = (opts.pos_tol, f64::INFINITY);
            opts.axes = Some([p, p, p, f, f, f]);
        }
        if let Some(ms) = self.budget_ms {
            if !(ms.is_finite() && (MIN_BUDGET_MS..=MAX_BUDGET_MS).contains(&ms)) {
                return Err(Error::param(
                    "budget_ms",
                    crate::text::num(ms),
                    format!(
                        "must be a number of milliseconds from {} to {} (a day)",
                        crate::text::num(MIN_BUDGET_MS),
                        crate::text::num(MAX_BUDGET_MS)
                    ),
                ));
            }
            opts.budget = Some(Duration::from_secs_f64(ms / 1e3));
        }
        let chain = self.robot.chain();
        if opts.collision.is_none() {
            let without = "means nothing without a collision model (spheres or a world)";
            if self.margin_set {
                return Err(Error::param(
                    "margin",
                    crate::text::num(opts.margin),
                    without,
                ));
            }
            if opts.kernel_collision {
                return Err(Error::param("kernel_collision", "true", without));
            }
        }
        let reach = chain.reach().1;
        if opts.margin.is_finite() && opts.margin > reach {
            return Err(Error::param(
                "margin",
                crate::text::num(opts.margin),
                format!(
                    "more than the arm's reach ({} robot units)",
                    crate::text::num(reach)
                ),
            ));
        }
        if let Some(m) = &opts.collision {
            m.fits(chain)
                .map_err(|why| Error::param("collision", "", why))?;
        }
        let free = chain.reduce(&self.fixed)?;
        // Only the checks a free joint changes (fewer when joints are fixed).
        if let Some(m) = &opts.collision {
            let pruned = m.for_free_joints(chain, &free.free);
            if pruned.pairs.len() != m.pairs.len() || pruned.fixed != m.fixed {
                opts.collision = Some(Arc::new(pruned));
            }
        }
        if let Some(q) = &self.reference {
            if let Some(why) = crate::robot::chain::joints_error(chain, q, false) {
                return Err(Error::param("reference", "", why));
            }
            opts.reference = Some(free.free_of(q));
        }
        opts.validate()?;
        let backend = crate::kernel::create(self.backend)?;
        Ok(Solver::new(free, opts, backend))
    }
}
