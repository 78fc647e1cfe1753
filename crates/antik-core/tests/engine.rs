//! The engine's integration tests, one binary (modules below): the kernels against
//! each other (CPU, GPU, WGSL), partial poses, the built-in chains against published
//! tables, and the mesh readers against an independent one.

mod backends;
mod mesh_files;
mod partial;
mod robots;
mod shaders;
mod support;
mod trees;
