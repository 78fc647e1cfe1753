//! The front door's integration tests, one binary (modules below): the `Robot` and
//! `Solver` API, robot files, and the pose and solution formats with the solve
//! pipeline behind them.

mod api;
mod robot_files;
mod solve;
mod support;
mod trees;
