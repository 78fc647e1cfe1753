#![doc = include_str!("../README.md")]

pub mod api;
pub mod error;

// The engine's modules: public for the binary, the tests, the benches and the
// Python crate, hidden from the documentation; the façade above is the API.
#[doc(hidden)]
pub mod colony;
#[doc(hidden)]
pub mod io;
#[doc(hidden)]
pub mod kernel;
#[doc(hidden)]
pub mod math;
#[doc(hidden)]
pub mod problem;
#[doc(hidden)]
pub mod refine;
#[doc(hidden)]
pub mod robot;
#[doc(hidden)]
pub mod solve;
#[doc(hidden)]
pub mod text;

// Reporting for the command line (`antik bench`, `eval`, `paper`): the `cli` feature.
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod bench;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod eval;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod experiment;

pub use api::{Backend, Outcome, Robot, Solution, Solver, SolverBuilder, Status};
pub use error::{Error, Result};
pub use kernel::BackendInfo;
pub use problem::Tolerance;
pub use robot::Chain;
pub use solve::{Prefer, SolveOptions, Starts};
