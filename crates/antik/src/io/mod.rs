//! Files: pose files ([`poses`]), seed files ([`seeds`]) and solution files
//! ([`solutions`]), all written through [`output::Output`] (partial, then rename);
//! robot files are read by [`crate::Robot`].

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

/// A CSV file that antik wrote, opened to be read back: its reader (every row as
/// wide as the header) and its header; an error names the file.
pub fn csv_reader(file: &Path) -> crate::Result<(csv::Reader<std::fs::File>, csv::StringRecord)> {
    let name = file.display().to_string();
    let mut reader = csv::ReaderBuilder::new()
        .flexible(false)
        .from_path(file)
        .map_err(|e| crate::Error::file(&name, format!("cannot read it: {e}")))?;
    let headers = reader
        .headers()
        .map_err(|e| crate::Error::file(&name, format!("no header: {e}")))?
        .clone();
    Ok((reader, headers))
}

/// A number for a JSON line: itself, or `null` where it is not finite (NaN of an
/// invalid row).
pub(crate) fn json_number(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

/// A CSV field, quoted where it must be (a comma, a quote or a line break in it).
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The largest `.npz` archive read (a reach map with its kept solutions, a
/// placement), bytes.
pub const MAX_ARCHIVE_BYTES: u64 = 16 << 30;

/// The bytes of an input file that must be a regular file (not a FIFO, which would
/// wait for a writer, nor a device, which may never end) of at most `max` bytes,
/// read no further than that however it grows meanwhile. `what` names it in
/// errors, which name the file.
pub fn read_bytes(path: &Path, max: u64, what: &str) -> crate::Result<Vec<u8>> {
    use antik_core::file::ReadError;
    let file = path.display().to_string();
    antik_core::file::read_regular(path, max).map_err(|e| match e {
        ReadError::NotRegular => {
            crate::Error::file(&file, format!("the {what} is not a regular file"))
        }
        ReadError::TooLarge(n) => crate::Error::file(
            &file,
            format!("the {what} holds {n} bytes, more than {} MiB", max >> 20),
        ),
        ReadError::Io(e) => crate::Error::io(path, e),
    })
}

pub mod env;
pub mod memory;
pub mod npz;
pub mod output;
pub mod plan;
pub mod poses;
pub mod seeds;
pub mod solutions;
pub mod targets;
