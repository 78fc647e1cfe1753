//! antik's integration tests, one binary (modules below).

mod api;
mod backends;
mod branches;
mod cli;
mod collision;
mod colony;
mod docs;
mod hostile;
mod mesh_files;
mod meshes;
mod modes;
mod modules;
mod partial;
mod place;
mod plans;
mod probe;
mod reach;
mod reliability;
mod robot_files;
mod robots;
mod scenes;
mod shaders;
mod solve;
mod support;
mod urdf;
mod view;
