//! Shared helpers for the engine's integration tests, included by the front door's
//! and the command line's too (not every binary uses every helper).
#![allow(dead_code)]

use antik_core::kernel::gpu::GpuBackend;
use antik_core::math::Iso;
use antik_core::robot::{Chain, FreeChain, builtin};
use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;

pub use antik_core::math::SplitMix64 as Rng;
pub use antik_core::robot::chain::random_q;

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

/// Poses reachable by construction: FK of random in-limit joint vectors.
pub fn random_targets(chain: &Chain, n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<Iso>) {
    let mut rng = Rng(seed);
    let qs: Vec<Vec<f64>> = (0..n).map(|_| random_q(chain, &mut rng)).collect();
    let ts = qs.iter().map(|q| chain.fk(q)).collect();
    (qs, ts)
}

/// `path` under the repository's root (the bundled robots and worlds of `data/`).
pub fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// The paper's 6-DOF chain with joints 1 and 6 fixed (its 4-DOF search), as section 4
/// of the paper solves it.
pub fn paper_chain() -> Result<FreeChain, antik_core::Error> {
    builtin("paper")?.reduce(&[(1, 0.0), (6, FRAC_PI_2)])
}

/// The paper's target pose: grasp at P = (3, 0, 47.5).
pub fn paper_target() -> Result<Iso, antik_core::Error> {
    Ok(builtin("paper")?.fk(&[0.0, 0.0, -FRAC_PI_2, 0.0, FRAC_PI_2, FRAC_PI_2]))
}

/// example-robot-data's robots folder (`ANTIK_ROBOT_DATA`), or `None` with a message;
/// with `REQUIRE_ROBOT_DATA=1` a missing folder fails the test instead.
pub fn robot_data() -> Option<PathBuf> {
    match std::env::var_os("ANTIK_ROBOT_DATA").map(PathBuf::from) {
        Some(p) if p.join("panda_description").is_dir() => Some(p),
        other => {
            let why =
                format!("ANTIK_ROBOT_DATA ({other:?}) is not example-robot-data's robots folder");
            if std::env::var("REQUIRE_ROBOT_DATA").is_ok_and(|v| v == "1") {
                panic!("REQUIRE_ROBOT_DATA=1 but {why}");
            }
            eprintln!("skipped: {why}");
            None
        }
    }
}

/// The magic, version and padded header of an `.npy` file of `descr` and `shape`.
pub fn npy_header(descr: &str, shape: &str) -> Vec<u8> {
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend((h.len() as u16).to_le_bytes());
    b.extend(h.as_bytes());
    b
}
