//! Reading robots, pose files and writing solutions.

mod robot_file;

pub use robot_file::{parse_robot_dh, parse_robot_toml};

use crate::error::{Error, Result};
use crate::robot::{Chain, builtin, builtin_names};
use std::path::Path;

/// Loads a robot by built-in name or from a `.toml` or `.urdf` file (URDF: the chain
/// from the root link to the single leaf).
pub fn load_robot(spec: &str) -> Result<Chain> {
    load_robot_with(spec, None, None)
}

/// As [`load_robot`], choosing the URDF chain's base and tip links.
pub fn load_robot_with(spec: &str, base: Option<&str>, tip: Option<&str>) -> Result<Chain> {
    if builtin_names().contains(&spec) {
        return builtin(spec);
    }
    let path = Path::new(spec);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext == "toml" {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        return parse_robot_toml(&text, spec);
    }
    if ext == "urdf" {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        return crate::robot::parse_urdf(&text, base, tip, spec);
    }
    Err(Error::UnknownRobot {
        name: spec.into(),
        builtins: builtin_names().join(", "),
    })
}

pub mod poses;
pub mod solutions;
