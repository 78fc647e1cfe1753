//! Reading robots, pose files and writing solutions.

mod robot_file;

pub use robot_file::{parse_robot_dh, parse_robot_toml};

use crate::error::{Error, Result};
use crate::robot::{Chain, builtin, builtin_names};
use std::path::Path;

/// Loads a robot by built-in name or from a `.toml` file.
pub fn load_robot(spec: &str) -> Result<Chain> {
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
    Err(Error::UnknownRobot {
        name: spec.into(),
        builtins: builtin_names().join(", "),
    })
}
