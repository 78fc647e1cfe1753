//! `antik bench`: the backend comparison on a synthetic batch.

use crate::colony::{Colony, ColonyParams, StopRule, TimeSplit};
use crate::error::Result;
use crate::kernel::Backend;
use crate::math::Iso;
use crate::robot::Chain;
use serde::Serialize;
use std::time::Instant;

/// SplitMix64: a small deterministic generator for synthetic inputs (poses of
/// `bench` and `eval`, test data). Not the colony's generator (that is `colony::rng`).
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) (53 bits).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi].
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
}

/// A uniformly random joint vector within the chain's limits.
pub fn random_q(chain: &Chain, rng: &mut SplitMix64) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| rng.range(j.limits[0], j.limits[1]))
        .collect()
}

/// Random reachable targets: FK of uniformly random in-limit joint vectors.
pub fn random_targets(chain: &Chain, n: usize, seed: u64) -> Vec<Iso> {
    let mut rng = SplitMix64(seed);
    (0..n)
        .map(|_| chain.fk(&random_q(chain, &mut rng)))
        .collect()
}

/// One backend's figures.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    /// Backend description.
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

/// Runs `iterations` iterations of a batch on `backend` (no early stopping).
pub fn bench_backend(
    backend: &mut dyn Backend,
    chain: &Chain,
    targets: &[Iso],
    params: &ColonyParams,
    iterations: usize,
    seed: u64,
) -> Result<BenchRow> {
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
        backend: backend.info().to_string(),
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
