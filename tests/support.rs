//! Shared helpers for the integration tests.

use antik::backend::gpu::GpuBackend;
use antik::math::Iso;
use antik::robot::Chain;

/// The GPU backend, or `None` (with a message) where no adapter exists. With
/// `REQUIRE_GPU=1` a missing adapter fails the test instead.
pub fn gpu() -> Option<GpuBackend> {
    match GpuBackend::new() {
        Ok(g) => Some(g),
        Err(e) => {
            if std::env::var("REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("REQUIRE_GPU=1 but no GPU backend: {e}");
            }
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

/// A tiny deterministic generator for test inputs (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi].
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
}

/// A uniformly random joint vector within the chain's limits.
pub fn random_q(chain: &Chain, rng: &mut Rng) -> Vec<f64> {
    chain
        .joints
        .iter()
        .map(|j| rng.range(j.limits[0], j.limits[1]))
        .collect()
}

/// Poses reachable by construction: FK of random in-limit joint vectors.
pub fn random_targets(chain: &Chain, n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<Iso>) {
    let mut rng = Rng(seed);
    let qs: Vec<Vec<f64>> = (0..n).map(|_| random_q(chain, &mut rng)).collect();
    let ts = qs.iter().map(|q| chain.fk(q)).collect();
    (qs, ts)
}
