//! antik's engine, beneath its front door ([`antik`](https://docs.rs/antik)'s
//! `Robot` and `Solver`): the one chain form every robot reduces to, collision
//! models, what runs per ant (the WGSL kernel and its CPU twin), the host side of
//! the fuzzy ant colony, the f64 polish and the solve pipeline.
//!
//! It is public for antik's own crates (the façade, the command line, the C ABI,
//! the Python package) and for readers of the method; it is **not a stable
//! interface**: items move and change between versions without notice. Use the
//! `antik` crate.

pub mod collision;
pub mod colony;
pub mod error;
pub mod file;
pub mod kernel;
pub mod math;
pub mod memory;
pub mod pose_error;
pub mod robot;
pub mod solve;
pub mod text;

pub use error::{Error, Result};
