//! Batch IK as users need it: the memetic colony (on any backend) walks, and every
//! ant improves its own point by a few f32 Levenberg–Marquardt steps in the kernel;
//! the colony learns from the refined ants and yields them, best first, as
//! candidates. The stages ([`stages`]) decide what is finished: they polish the best
//! distinct candidates of each pose in f64 (a few LM iterations, joint limits by an
//! active set), keep the converged and distinct ones, and stop a pose as soon as it
//! has its solutions; the driver runs them round by round.

pub mod analytic;
pub mod branches;
pub use branches::{exact_lm, merge_radius};
mod driver;
mod eigen;
pub mod ladder;
pub mod lm;
mod options;
mod outcome;
mod path;
pub mod plan;
mod prefer;
mod problem;
pub mod stages;
pub mod targets;
mod work;

pub use options::{ALL, Prefer, Refine, SolveOptions, Starts};
pub use options::{ALL_PATIENCE, MAX_TRIED};
pub use outcome::{BranchInfo, Clearance, Label, NEAR_SINGULAR, Outcome, Solution, Status};
pub use path::Paths;
pub use prefer::manipulability;
pub use prefer::margin;
pub use problem::Problem;
pub use work::joint_distance;

use crate::error::Error;
use crate::error::Result;
use crate::kernel::Kernel;
use crate::math::Iso;
use crate::robot::FreeChain;

/// A trajectory's step between two joint vectors: the largest change of one joint
/// (not modulo 2π: a turn by 2π is a step).
#[inline]
pub fn largest_step(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The outcome of one pose.
#[derive(Clone, Debug)]
pub struct PoseOutcome {
    /// Best first; when nothing converged, the single best attempt.
    pub solutions: Vec<Solution>,
    /// Colony iterations used.
    pub iterations: usize,
    /// LM iterations spent over all starts.
    pub lm_iterations: usize,
    /// With a collision model, when nothing converged: the best attempt meets the
    /// pose inside the limits but collides.
    pub collides: bool,
}

impl PoseOutcome {
    /// Whether the best solution meets the tolerances.
    pub fn converged(&self) -> bool {
        self.solutions.first().is_some_and(|s| s.converged)
    }

    /// The pose's [`Outcome`] outside trajectories, its status set here:
    /// converged, collision (the best attempt meets the pose but collides) or no
    /// solution.
    pub fn into_outcome(self) -> Outcome {
        Outcome {
            status: if self.converged() {
                Status::Converged
            } else if self.collides {
                Status::Collision
            } else {
                Status::NoSolution
            },
            iterations: self.iterations,
            solutions: self.solutions,
            step: None,
        }
    }
}

/// Bytes of memory a batch of `batch` poses needs, an upper estimate measured
/// against the peak resident size of `antik solve` (PUMA 560 and Panda, 20 000 to
/// 200 000 poses a batch, one and all solutions): the process itself (16 MiB); per
/// pose the colony's pheromone and walk buffers (again on the device, for the GPU
/// backend), the pose's record, problem, work and outcome; per wanted solution its
/// kept point and its outcome rows. Saturates instead of overflowing.
pub fn estimate_batch_bytes(
    chain: &FreeChain,
    opts: &SolveOptions,
    batch: usize,
    gpu: bool,
) -> u64 {
    let n = chain.n() as u64;
    let dof = chain.chain.dof() as u64;
    let p = &opts.colony;
    let columns = p.d as u64 * n;
    let words = columns.div_ceil(8);
    let table = columns * crate::kernel::spec::block(p.pheromone) as u64 * 4;
    let ants = p.ants as u64;
    // Walked and learned paths, joint values, score and rank of every ant.
    let per_ant = words * 8 + n * 4 + 16 + 8;
    let colony = table + ants * per_ant + words * 4 + n * 4 + 96;
    let device = if gpu {
        table + 2 * ants * (words * 4 + n * 4 + 16)
    } else {
        0
    };
    let host = 1536;
    let per_solution = 320 + 2 * (8 * dof + 56);
    let wanted = opts.wanted().max(opts.solutions) as u64;
    let per_pose = colony + device + host + wanted * per_solution;
    per_pose
        .saturating_mul(batch as u64)
        .saturating_add(16 << 20)
}

/// Solves every target; the result is in target order. Target k is keyed as row k
/// (see [`solve_rows`]).
pub fn solve_batch(
    chain: &FreeChain,
    targets: &[Iso],
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
) -> Result<Vec<PoseOutcome>> {
    let rows: Vec<u64> = (0..targets.len() as u64).collect();
    solve_rows(chain, targets, &rows, opts, backend)
}

/// Where the time of a solve went.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct SolveTime {
    /// The colony: device (or CPU walk), uploads, read-back and host bookkeeping.
    pub colony: crate::colony::TimeSplit,
    /// The host's f64 polish of the candidates and the stopping decisions.
    pub polish: std::time::Duration,
    /// Of that, the collision model's calls (sphere centres, distances, penalty
    /// terms and their Jacobian rows), summed over threads; measured by
    /// [`solve_profiled`] only (0 otherwise).
    pub collision: std::time::Duration,
}

/// Solves every target, target k being row `rows[k]` of the whole run: a pose's
/// random numbers depend on the seed and its row only, so its answer is the same
/// whatever batch it is solved in, on any number of threads.
pub fn solve_rows(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
) -> Result<Vec<PoseOutcome>> {
    solve_rows_timed(chain, targets, rows, opts, backend).map(|(o, _)| o)
}

/// [`solve_rows`], also saying where the time went.
pub fn solve_rows_timed(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    solve_seeded(chain, targets, rows, None, opts, backend)
}

/// Checks arrays parallel to `targets` poses: `rows` row indices (one a target)
/// and, where given, `(values, per, name)` seeds of `per` values a target.
pub fn check_parallel(
    targets: usize,
    rows: usize,
    seeds: Option<(usize, usize, &str)>,
) -> Result<()> {
    if rows != targets {
        return Err(Error::param(
            "rows",
            rows,
            format!("need one row index per target ({targets})"),
        ));
    }
    if let Some((values, per, name)) = seeds
        && values != targets * per
    {
        return Err(Error::param(
            name,
            values,
            format!("need {per} values for each of the {targets} targets"),
        ));
    }
    Ok(())
}

/// [`solve_rows_timed`] with a seed per target: `seeds` holds `n` free-joint values
/// per target (`targets.len() · n` in all), a row of NaN meaning none. A pose's seed
/// is its first start (up to `seed_iter` f64 LM iterations, within the limits); a
/// seed that converges is a solution (with [`Prefer::Closest`] the pose is then
/// done), and one that does not biases the pose's pheromone towards its digits (see
/// [`SolveOptions::seed_focus`]). It is also the reference of [`Prefer::Closest`].
/// A seed outside the joint limits is an error.
pub fn solve_seeded(
    chain: &FreeChain,
    targets: &[Iso],
    rows: &[u64],
    seeds: Option<&[f64]>,
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    let n = chain.n();
    check_parallel(
        targets.len(),
        rows.len(),
        seeds.map(|s| (s.len(), n, "seeds")),
    )?;
    let problems: Vec<Problem> = targets
        .iter()
        .zip(rows)
        .enumerate()
        .map(|(p, (t, &row))| {
            let pb = Problem::new(*t, row);
            match seeds.map(|s| &s[p * n..(p + 1) * n]) {
                Some(x) if x.iter().all(|v| !v.is_nan()) => pb.seeded(x),
                _ => pb,
            }
        })
        .collect();
    solve(chain, &problems, opts, backend)
}

/// Solves every pose of `problems` (see [`Problem`]); outcomes in their order, and
/// where the time went.
pub fn solve(
    chain: &FreeChain,
    problems: &[Problem],
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    driver::solve(chain, problems, opts, backend, None)
}

/// [`solve`], also timing the collision model's calls ([`SolveTime::collision`]):
/// two clock reads and an atomic add a call, for benchmarks.
pub fn solve_profiled(
    chain: &FreeChain,
    problems: &[Problem],
    opts: &SolveOptions,
    backend: &mut dyn Kernel,
) -> Result<(Vec<PoseOutcome>, SolveTime)> {
    let clock = std::sync::atomic::AtomicU64::new(0);
    let (out, mut time) = driver::solve(chain, problems, opts, backend, Some(&clock))?;
    time.collision = std::time::Duration::from_nanos(clock.into_inner());
    Ok((out, time))
}
