#![doc = include_str!("../README.md")]

pub mod api;
pub mod backend;
pub mod bench;
pub mod colony;
pub mod error;
pub mod eval;
pub mod experiment;
pub mod io;
pub mod math;
pub mod problem;
pub mod refine;
pub mod robot;
pub mod solve;

pub use api::{Backend, Outcome, Robot, Solution, Solver, SolverBuilder, Status};
pub use error::{Error, Result};
pub use solve::Starts;
