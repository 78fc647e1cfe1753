//! The front door's test helpers: the engine's (random poses, the paper's target,
//! the repository's files).

#[path = "../../antik-core/tests/support.rs"]
mod engine;
pub use engine::{Rng, npy_header, paper_target, random_q, random_targets, repo, robot_data};
