//! What the colony keeps per problem and reports: its state, its best so far, why
//! it stopped, the stopping rule, where the time went.

use crate::kernel::WalkTiming;
use crate::kernel::spec::AntScore;
use std::sync::Arc;
use std::time::Duration;

/// Why a problem stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Termination {
    /// Its best error met the requested tolerance.
    Converged,
    /// Max_Iter iterations ran.
    MaxIterations,
    /// No improvement for the requested number of iterations.
    Stalled,
}

/// When problems stop early (the paper runs to Max_Iter).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StopRule {
    /// Stop a problem once its best `‖A − T‖₁` (f32, as the ants see it) is at most this.
    pub err_tol: Option<f32>,
    /// Stop a problem after this many iterations without improvement.
    pub stall: Option<usize>,
}

/// One problem's state.
#[derive(Clone, Debug)]
pub struct ProblemState {
    /// Best-so-far packed path.
    pub best_path: Vec<u32>,
    /// Its F (f32, from the walk).
    pub best_f: f32,
    /// Its `‖A − T‖₁` in f32.
    pub best_err: f32,
    /// Iteration (1-based) at which it was found.
    pub best_iter: usize,
    /// Iterations run.
    pub iterations: usize,
    /// Set once the problem stops.
    pub status: Option<Termination>,
    /// Best-so-far final joint values (after the local search), f32.
    pub best_x: Vec<f32>,
}

/// One ant of the last step, offered as a candidate solution of its problem.
#[derive(Clone, Copy, Debug)]
pub struct Candidate<'a> {
    /// The ant's index in its group.
    pub ant: usize,
    /// The ant's final joint values (after its local search, if any).
    pub x: &'a [f32],
    /// Its F, ‖A − T‖₁ and errors.
    pub score: AntScore,
}

/// Where the time of a run went.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct TimeSplit {
    /// In the backend's walk (kernel or CPU walk).
    pub walk: Duration,
    /// Uploading pheromone and parameters.
    pub upload: Duration,
    /// Reading paths and F back.
    pub readback: Duration,
    /// Host bookkeeping: local and global updates, fuzzy Q, best-so-far, stopping.
    pub host: Duration,
}

impl TimeSplit {
    pub(super) fn add_walk(&mut self, t: &WalkTiming) {
        self.walk += t.kernel;
        self.upload += t.upload;
        self.readback += t.readback;
    }
}

/// The best solution of one problem, evaluated in f64.
#[derive(Clone, Debug)]
pub struct Best {
    /// Digits of the path.
    pub digits: Vec<u8>,
    /// Decoded free variables.
    pub x: Vec<f64>,
    /// `‖A − T‖₁` in f64.
    pub err: f64,
    /// F in f32 as the colony saw it.
    pub f: f32,
    /// Iteration it was found.
    pub iteration: usize,
}

/// A secondary order among the ants whose local search converged: a non-negative
/// cost of problem `p`'s point `x` (the free joints), smaller first (see
/// [`super::Colony::with_secondary`]).
pub type Secondary = Arc<SecondaryFn>;

/// The cost function of a [`Secondary`] order.
pub type SecondaryFn = dyn Fn(usize, &[f32]) -> f32 + Send + Sync;
