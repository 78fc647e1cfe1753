//! The stages of a solve, each one job, in the order the driver runs them
//! (the solve's driver):
//!
//! 1. [`seeded`]: every seed is its pose's first start (f64 LM); a seed that does
//!    not converge draws the pose's pheromone towards its digits.
//! 2. The colony round: [`crate::colony::Colony::walk_rank`] (walk, local search in
//!    the kernel, ranking).
//! 3. [`polish`]: each pose's best distinct candidates polished in f64; with them
//!    [`hops`] (branch hops from every new solution) and [`patience`] (when a pose
//!    has what it wants, or stops finding new solutions), and [`budget`] (a pose's
//!    share of the iteration's CPU time).
//! 4. [`learn`]: the colony learns from the round (the poses still open), and is
//!    steered away from the branches found (`repel`).
//! 5. [`final_polish`]: a pose left without a solution has its best attempt
//!    polished to a local optimum.
//! 6. [`pure`]: with no refinement, a pose's answer is the colony's best.
//! 7. [`closest`]: with `closest`, the nearest solution moved nearer the seed.
//! 8. [`choose`]: the solutions ordered by the preference, inside the limits.

pub mod budget;
pub mod choose;
pub mod closest;
pub mod final_polish;
pub mod hops;
pub mod learn;
pub mod patience;
pub mod polish;
pub mod pure;
pub mod seeded;

#[cfg(test)]
pub mod testing {
    //! A small context for the stages' unit tests.

    use crate::robot::{FreeChain, builtin};
    use crate::solve::options::SolveOptions;
    use crate::solve::problem::Problem;

    /// The PUMA 560, reduced with no joint held.
    pub fn puma() -> FreeChain {
        builtin("puma560").unwrap().reduce(&[]).unwrap()
    }

    /// The Panda (7R), reduced with no joint held.
    pub fn panda() -> FreeChain {
        builtin("panda").unwrap().reduce(&[]).unwrap()
    }

    /// The poses of the joint vectors `qs`, rows 0, 1, ….
    pub fn problems(chain: &FreeChain, qs: &[Vec<f64>]) -> Vec<Problem> {
        qs.iter()
            .enumerate()
            .map(|(k, q)| Problem::new(chain.fk(q), k as u64))
            .collect()
    }

    /// The default options.
    pub fn opts() -> SolveOptions {
        SolveOptions::new()
    }
}
