//! What a solve does for every pose: [`SolveOptions`], validated, and the choices it
//! is made of ([`Refine`], [`Starts`], [`Prefer`]).

use crate::colony::ColonyParams;
use crate::error::{Error, Result};
use crate::pose_error::Tolerance;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Local refinement after the colony.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Refine {
    /// The colony alone (its ants' own points, f32).
    None,
    /// Levenberg–Marquardt in f64 from the colony's best ants.
    Lm,
}

crate::named!(Refine, "refine", {
    None => "none": "The colony alone (its ants' own points, f32)",
    Lm => "lm": "Levenberg–Marquardt in f64 from the colony's best ants",
});

/// Where the colony's ants start from, for the ablation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Starts {
    /// The colony: the pheromone learns from the refined ants across iterations.
    Colony,
    /// Random multistart: the same kernel with the pheromone uniform every iteration.
    Random,
}

crate::named!(Starts, "starts", {
    Colony => "colony": "The colony: the pheromone learns from the refined ants across iterations",
    Random => "random": "Random multistart: the same kernel with uniform pheromone every iteration",
});

/// Which of a pose's solutions come first (and, with one solution, which is
/// returned). Every preference but `First` collects up to a pool (8 by default)
/// distinct solutions of the pose before choosing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Prefer {
    /// The solutions in the order found (best error first): the fastest.
    First,
    /// Smallest Euclidean joint distance to the pose's seed, else to
    /// a reference (TRAC-IK's `Distance`).
    Closest,
    /// Largest margin: the smallest distance of a joint to one of its limits, as a
    /// fraction of its range.
    Margin,
    /// Largest manipulability √det(J·Jᵀ) (J the 6×n geometric Jacobian; TRAC-IK's
    /// `Manip1`).
    Manipulability,
    /// Largest clearance from the world and the robot itself (with a collision
    /// model).
    Clearance,
}

crate::named!(Prefer, "prefer", {
    First => "first": "As found, best error first (fastest)",
    Closest => "closest": "Closest to the pose's seed (or the reference), Euclidean in joint space",
    Margin => "margin": "Largest smallest distance of a joint to a limit, as a fraction of its range",
    Manipulability => "manipulability": "Largest manipulability √det(J·Jᵀ)",
    Clearance => "clearance": "Largest clearance from the world and the robot itself (needs a collision model)",
});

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
    /// A revolute joint whose range spans more than 2π reaches one pose at several
    /// values (2π apart). Off (the default): one joint vector a solution, its
    /// canonical copy: for `closest` the one nearest the seed (or the reference), for
    /// `margin` the one nearest the middle of the range, else the one nearest the
    /// pose's seed where it has one, else nearest 0. On: every copy inside the limits
    /// is a solution of its own (in the preference's order, within `solutions`).
    pub copies: bool,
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
    /// With every solution wanted ([`ALL`]) of a chain of at most six free joints,
    /// the whole pose constrained and no collision model: the branch search
    /// ([`crate::solve`]'s enumeration: hops and random f64 starts, every branch
    /// polished to the floor, the arm's branch count as the stopping rule) instead of
    /// the colony. On by default; off, the colony collects the solutions as for
    /// `solutions > 1` (the ablation).
    pub branch_search: bool,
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
    /// the preference ([`crate::colony::Colony::with_secondary`]), so that the pheromone learns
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
    /// With [`Prefer::Closest`]: rounds of [`crate::solve::lm::toward_in_place`] that move the chosen
    /// solution towards the seed (or the reference) while it keeps meeting the
    /// tolerances (0 = none). For a redundant arm this finds the nearest point of the
    /// self-motion set that the LM landed on; for a non-redundant one it uses the
    /// tolerances' slack near a singularity. And a seed that converges gets one more
    /// start, its solution mirrored through the seed (`2·seed − q`), which finds the
    /// nearer of two branches that are close to each other (near an elbow
    /// singularity) when the LM from the seed went to the farther.
    pub toward: usize,
    /// Collision-aware IK: the robot's spheres and the world; a solution must be
    /// collision-free (see [`crate::collision`]).
    pub collision: Option<Arc<crate::collision::Model>>,
    /// With a collision model: distances below this are penalised by the polish
    /// (robot units, metres for most robots).
    pub margin: f64,
    /// With a collision model: the kernel sees the obstacles too (the ants'
    /// penetration in F and their position error; [`crate::kernel::world`]). Off
    /// (the default, as measured: it does not raise success and costs time), only
    /// the host's polish and checks do.
    pub kernel_collision: bool,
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
            copies: false,
            lm_iter: 3,
            polish: 2,
            final_iter: 100,
            repel: 1.0,
            patience: 3,
            hops: true,
            branch_search: true,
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
            collision: None,
            margin: 0.01,
            kernel_collision: false,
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
        // The builder bounds it by the robot's reach.
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(Error::param(
                "margin",
                crate::text::num(self.margin),
                "must be a distance of 0 or more",
            ));
        }
        if self.prefer == Prefer::Clearance && self.collision.is_none() {
            return Err(Error::param(
                "prefer",
                "clearance",
                "needs a collision model (spheres and a world)",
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
