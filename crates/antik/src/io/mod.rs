//! Files: pose files ([`poses`]), seed files ([`seeds`]) and solution files
//! ([`solutions`]), all written through [`output::Output`] (partial, then rename);
//! robot files are read by [`crate::Robot`].

mod robot_file;
mod robots;

pub use robots::{
    MAX_ROBOT_FILE, builtin_robot, load_robot, load_robot_with, parse_robot_dh, parse_robot_toml,
    read_robot_text, read_text,
};

use std::path::Path;

/// A file's extension, lower case (empty when it has none).
pub fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

pub use crate::text::{clip, num};

pub mod npz;
pub mod output;
pub mod poses;
pub mod seeds;
pub mod solutions;
