//! Robots by name or file: a built-in, a TOML DH file or a URDF.

use crate::text::clip;
pub use antik_core::robot::{parse_robot_dh, parse_robot_toml};

use crate::error::{Error, Result};
use crate::robot::{Chain, builtin, builtin_names};
use std::path::Path;

/// Loads a robot by built-in name or from a `.toml` or `.urdf` file (URDF: the chain
/// from the root link to the single leaf).
pub fn load_robot(spec: &str) -> Result<Chain> {
    load_robot_with(spec, None, None)
}

/// Largest robot file read (TOML or URDF), bytes.
pub const MAX_ROBOT_FILE: u64 = 16 << 20;

/// A robot file's text, refusing one larger than [`MAX_ROBOT_FILE`].
pub fn read_robot_text(path: &Path) -> Result<String> {
    read_text(path, "robot file")
}

/// The text of an input file (`kind` names it in messages: "robot file", "world
/// file", "sphere file"), refusing one larger than [`MAX_ROBOT_FILE`], not a regular
/// file, or not UTF-8.
pub fn read_text(path: &Path, kind: &str) -> Result<String> {
    use antik_core::file::ReadError;
    let robot_err = |message: String| Error::Robot {
        source_name: path.display().to_string(),
        message,
    };
    // A device or a FIFO (or a link to one) is not a robot file: its size says
    // nothing, opening a FIFO waits for a writer, and reading it may never end.
    let bytes = antik_core::file::read_regular(path, MAX_ROBOT_FILE).map_err(|e| match e {
        ReadError::NotRegular => robot_err("not a regular file".into()),
        ReadError::TooLarge(_) => robot_err(format!(
            "larger than the {} MiB a {kind} may have",
            MAX_ROBOT_FILE >> 20
        )),
        ReadError::Io(e) => Error::io(path, e),
    })?;
    String::from_utf8(bytes).map_err(|_| robot_err("not UTF-8 text".into()))
}

/// The built-in closest to `name` (edit distance at most 2), for "did you mean".
fn closest_builtin(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    builtin_names()
        .into_iter()
        .map(|b| (edit_distance(&lower, b), b))
        .filter(|(d, _)| *d <= 2)
        .min_by_key(|(d, _)| *d)
        .map(|(_, b)| b)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for j in 0..b.len() {
            let cur = row[j + 1];
            row[j + 1] = if ca == b[j] {
                prev
            } else {
                1 + prev.min(row[j]).min(row[j + 1])
            };
            prev = cur;
        }
    }
    row[b.len()]
}

/// As [`load_robot`], choosing the URDF chain's base and tip links. Built-in names
/// are matched without regard to case.
pub fn load_robot_with(spec: &str, base: Option<&str>, tip: Option<&str>) -> Result<Chain> {
    if let Some(name) = find_builtin(spec) {
        return builtin(name);
    }
    let path = Path::new(spec);
    let ext = super::extension(path);
    if ext == "toml" {
        let text = read_robot_text(path)?;
        return parse_robot_toml(&text, spec);
    }
    if ext == "urdf" {
        let text = read_robot_text(path)?;
        return crate::robot::parse_urdf(&text, base, tip, spec);
    }
    Err(unknown_robot(spec))
}

/// The built-in named `name`, without regard to case.
fn find_builtin(name: &str) -> Option<&'static str> {
    builtin_names()
        .into_iter()
        .find(|b| b.eq_ignore_ascii_case(name))
}

fn unknown_robot(spec: &str) -> Error {
    Error::UnknownRobot {
        name: clip(spec, 80),
        builtins: builtin_names().join(", "),
        suggestion: closest_builtin(spec)
            .map(|b| format!("; did you mean `{b}`?"))
            .unwrap_or_default(),
    }
}

/// A built-in robot by name, without regard to case (an unknown name gets the list
/// and a "did you mean").
pub fn builtin_robot(name: &str) -> Result<Chain> {
    find_builtin(name).map_or_else(|| Err(unknown_robot(name)), builtin)
}
