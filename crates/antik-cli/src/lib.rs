//! The reporting modules of the `antik` command line, shared with its benches and
//! tests: [`mod@bench`] (the backends side by side, pose samplers), [`eval`] (success,
//! errors, speed, recall) and [`experiment`] (the paper's §3). They are clients of
//! [`antik::Solver`] and of `antik_core`'s public engine; not a stable interface.

pub mod bench;
pub mod eval;
pub mod experiment;

// The engine's modules, under the names these modules know them by.
use antik_core::{colony, error, kernel, math, robot, solve};
