//! Reporting for the command line (the `cli` feature): `antik bench` (the backend
//! comparison on a synthetic batch), the synthetic poses of `bench`, `eval` and
//! `sample`, and the [`Device`] the colony runs on directly.

pub use crate::colony::{ColonyParams, TimeSplit};
pub use crate::solve::SolveTime;

use crate::colony::{Colony, StopRule};
use crate::error::Result;
use crate::kernel::{BackendInfo, Kernel};
use crate::math::Iso;
use crate::robot::Chain;
use antik::{Backend as Choice, Pose, Robot};
use serde::Serialize;
use std::time::Instant;

/// A backend created once, for the commands that run the colony directly (`bench`,
/// `paper`): its device, queue and pipelines are built when it is made.
pub struct Device {
    backend: Box<dyn Kernel + Send>,
    info: BackendInfo,
}

impl Device {
    /// The backend asked for (see [`antik::Backend`]).
    pub fn new(choice: Choice) -> Result<Device> {
        let backend = crate::kernel::create(choice)?;
        let info = backend.info();
        Ok(Device { backend, info })
    }

    /// Which backend and device it is.
    pub fn info(&self) -> &BackendInfo {
        &self.info
    }

    pub(crate) fn backend(&mut self) -> &mut dyn Kernel {
        self.backend.as_mut()
    }
}

pub use crate::math::SplitMix64;

/// A uniformly random joint vector within the chain's limits.
pub fn random_q(chain: &Chain, rng: &mut SplitMix64) -> Vec<f64> {
    crate::robot::chain::random_q(chain, rng)
}

/// Random reachable poses of `robot`, rows 0, 1, …: FK of uniformly random in-limit
/// joint vectors.
pub fn random_poses(robot: &Robot, n: usize, seed: u64) -> Vec<Pose> {
    random_targets(robot.chain(), n, seed)
        .into_iter()
        .enumerate()
        .map(|(k, t)| Pose::new(t.into(), k as u64))
        .collect()
}

/// Reachable poses of `robot` from random joints that are collision-free with `c`
/// (the [`antik::sample::Sampler`] of `antik sample --spheres --world`), rows 0, 1, …; fewer than `n`
/// when the world leaves almost no configuration free.
pub fn random_free_poses(
    robot: &Robot,
    c: &antik::Collision,
    n: usize,
    seed: u64,
) -> Result<Vec<Pose>> {
    let chain = robot.chain();
    Ok(antik::sample::Sampler::new(robot, seed, 0, &[], false)?
        .collision_free(c)
        .take(n)
        .enumerate()
        .map(|(k, s)| Pose::new(chain.fk(&s.q).into(), k as u64))
        .collect())
}

/// Random reachable targets: FK of uniformly random in-limit joint vectors.
#[doc(hidden)]
pub fn random_targets(chain: &Chain, n: usize, seed: u64) -> Vec<Iso> {
    let mut rng = SplitMix64(seed);
    (0..n)
        .map(|_| chain.fk(&random_q(chain, &mut rng)))
        .collect()
}

/// One backend's figures.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// Kernel description.
    pub backend: String,
    /// Problems in the batch.
    pub problems: usize,
    /// Ants per problem.
    pub ants: usize,
    /// Iterations run.
    pub iterations: usize,
    /// Columns per walk.
    pub columns: usize,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Problems finished per second (problems / wall time).
    pub problems_per_s: f64,
    /// Ant walks per second over the wall time.
    pub walks_per_s: f64,
    /// Ant walks per second over the walk (kernel) time alone.
    pub walks_per_walk_s: f64,
    /// Where the time went.
    pub split: TimeSplit,
}

/// Runs `iterations` iterations of a batch of `problems` random reachable poses of
/// `robot` (seeded by `seed`, as the colony) on `device` (no early stopping).
pub fn bench_backend(
    device: &mut Device,
    robot: &Robot,
    problems: usize,
    params: &ColonyParams,
    iterations: usize,
    seed: u64,
) -> Result<BenchRow> {
    let chain = robot.chain();
    let targets = &random_targets(chain, problems, seed);
    let info = device.info.clone();
    let backend = device.backend();
    let params = ColonyParams {
        max_iter: iterations,
        ..params.clone()
    };
    let free = chain.reduce(&[])?;
    let mut colony = Colony::new(
        params.clone(),
        free,
        targets.to_vec(),
        seed,
        StopRule::default(),
    )?;
    colony.prepare(backend)?;
    let t0 = Instant::now();
    while !colony.done() {
        colony.step(backend)?;
    }
    let secs = t0.elapsed().as_secs_f64();
    let split = colony.time();
    let walks = (targets.len() * params.ants * iterations) as f64;
    Ok(BenchRow {
        backend: info.to_string(),
        problems: targets.len(),
        ants: params.ants,
        iterations,
        columns: colony.spec().columns(),
        seconds: secs,
        problems_per_s: targets.len() as f64 / secs,
        walks_per_s: walks / secs,
        walks_per_walk_s: walks / split.walk.as_secs_f64().max(1e-12),
        split,
    })
}
