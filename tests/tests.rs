//! antik's integration tests, one binary (modules below).

mod backends;
mod shaders;
mod support;
