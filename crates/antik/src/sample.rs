//! Random poses of an arm (`antik sample`, the tests' and benchmarks' pose files):
//! FK of random in-limit joints, optionally near their limits, held at fixed
//! values, collision-free in a world, or pushed out of reach.

use crate::math::{Iso, SplitMix64};
use crate::robot::Chain;
use crate::robot::chain::random_q;
use crate::{Result, Robot};

/// Pose files for tests, benchmarks and the ablation (`antik sample`): FK of random
/// in-limit joint vectors (reachable by construction), optionally with joints near
/// their limits or held at fixed values, or pushed out of reach.
pub struct Sampler {
    chain: Chain,
    rng: SplitMix64,
    near_limit: usize,
    fixed: Vec<(usize, f64)>,
    /// With unreachable targets: the arm's reach (the largest |p| over 10 000 samples).
    reach: Option<f64>,
    /// Only collision-free joints (with a collision model).
    free: Option<crate::Collision>,
    /// The most configurations drawn for one collision-free sample.
    tries: usize,
    /// Whether a sample ran out of tries (the iterator then ended).
    exhausted: bool,
}

/// The default bound on the configurations [`Sampler`] draws for one collision-free
/// sample.
pub const DEFAULT_TRIES: usize = 1_000_000;

/// One sampled pose.
#[derive(Clone, Debug)]
pub struct Sample {
    /// The joints it was made from.
    pub q: Vec<f64>,
    /// `x, y, z, qw, qx, qy, qz`.
    pub pose: [f64; 7],
}

impl Sampler {
    /// A sampler over `robot` seeded by `seed`: `near_limit` randomly chosen joints
    /// within 0.5 % of their range from a limit, the joints `fixed` (1-based, inside
    /// their limits, each once) held, and with `unreachable` the position pushed out
    /// along its ray to 1.2–2 times the arm's reach.
    pub fn new(
        robot: &Robot,
        seed: u64,
        near_limit: usize,
        fixed: &[(usize, f64)],
        unreachable: bool,
    ) -> Result<Sampler> {
        let chain = robot.chain().clone();
        let n = chain.dof();
        if near_limit > n {
            return Err(crate::Error::param(
                "near-limit",
                near_limit,
                format!("the robot has {n} joints"),
            ));
        }
        // The same rules for held joints as a solve's.
        chain.reduce(fixed)?;
        let reach = unreachable.then(|| {
            let mut r = SplitMix64(seed ^ 0x5eed);
            (0..10_000)
                .map(|_| {
                    let t = chain.fk(&random_q(&chain, &mut r));
                    (t.t[0] * t.t[0] + t.t[1] * t.t[1] + t.t[2] * t.t[2]).sqrt()
                })
                .fold(0.0, f64::max)
        });
        Ok(Sampler {
            chain,
            rng: SplitMix64(seed),
            near_limit,
            fixed: fixed.to_vec(),
            reach,
            free: None,
            tries: DEFAULT_TRIES,
            exhausted: false,
        })
    }

    /// Only joints that are collision-free with `c`: drawn again until they are, at
    /// most `tries` times a sample ([`DEFAULT_TRIES`] by default), after which the
    /// samples end and [`Sampler::exhausted`] says so.
    pub fn collision_free(mut self, c: &crate::Collision) -> Self {
        self.free = Some(c.clone());
        self
    }

    /// The most configurations drawn for one collision-free sample (at least 1).
    pub fn tries(mut self, tries: usize) -> Self {
        self.tries = tries.max(1);
        self
    }

    /// Whether the samples ended because one found no collision-free configuration
    /// in its tries.
    pub fn exhausted(&self) -> bool {
        self.exhausted
    }

    /// Random joints as asked (limits, near-limit joints, held joints).
    fn joints(&mut self) -> Vec<f64> {
        let (chain, rng) = (&self.chain, &mut self.rng);
        let n = chain.dof();
        let mut q = random_q(chain, rng);
        // `near_limit` distinct joints, chosen at random (a partial shuffle).
        let mut order: Vec<usize> = (0..n).collect();
        for i in 0..self.near_limit {
            let j = i + (rng.next_u64() % (n - i) as u64) as usize;
            order.swap(i, j);
            let k = order[i];
            let [lo, hi] = chain.joints[k].limits;
            let eps = 0.005 * (hi - lo) * rng.f64();
            q[k] = if rng.f64() < 0.5 { lo + eps } else { hi - eps };
        }
        for &(j, v) in &self.fixed {
            q[j - 1] = v;
        }
        q
    }
}

impl Iterator for Sampler {
    type Item = Sample;

    fn next(&mut self) -> Option<Sample> {
        let mut q = self.joints();
        if let Some(c) = self.free.clone() {
            // Bounded: a world where no configuration is free ends the samples.
            let mut tries = 1;
            while !c.model().free(&c.model().centers(&self.chain, &q)) {
                if tries >= self.tries || self.exhausted {
                    self.exhausted = true;
                    return None;
                }
                tries += 1;
                q = self.joints();
            }
        }
        let (chain, rng) = (&self.chain, &mut self.rng);
        let mut t: Iso = chain.fk(&q);
        if let Some(reach) = self.reach {
            let r = (t.t[0] * t.t[0] + t.t[1] * t.t[1] + t.t[2] * t.t[2])
                .sqrt()
                .max(1e-9);
            let s = reach * rng.range(1.2, 2.0) / r;
            t.t = [t.t[0] * s, t.t[1] * s, t.t[2] * s];
        }
        let w = t.to_quat();
        Some(Sample {
            q,
            pose: [t.t[0], t.t[1], t.t[2], w[0], w[1], w[2], w[3]],
        })
    }
}
