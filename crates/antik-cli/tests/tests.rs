//! antik's integration tests, one binary (modules below).

mod branches;
mod cli;
mod collision;
mod colony;
mod docs;
mod hostile;
mod meshes;
mod modes;
mod modules;
mod place;
mod plans;
mod probe;
mod reach;
mod reliability;
mod scenes;
mod support;
mod trees;
mod urdf;
mod view;
