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

/// The largest `.npz` archive read (a reach map with its kept solutions, a
/// placement), bytes.
pub const MAX_ARCHIVE_BYTES: u64 = 16 << 30;

/// The bytes of an input file that must be a regular file (not a FIFO, which would
/// wait for a writer, nor a device, which may never end) of at most `max` bytes,
/// read no further than that however it grows meanwhile. `what` names it in
/// errors, which name the file.
pub fn read_bytes(path: &Path, max: u64, what: &str) -> crate::Result<Vec<u8>> {
    use std::io::Read;
    let file = path.display().to_string();
    let regular = |m: std::fs::Metadata| m.is_file();
    if !regular(std::fs::metadata(path).map_err(|e| crate::Error::io(path, e))?) {
        return Err(crate::Error::file(
            &file,
            format!("the {what} is not a regular file"),
        ));
    }
    let f = std::fs::File::open(path).map_err(|e| crate::Error::io(path, e))?;
    let meta = f.metadata().map_err(|e| crate::Error::io(path, e))?;
    if !regular(meta.clone()) || meta.len() > max {
        return Err(crate::Error::file(
            &file,
            format!(
                "the {what} is not a regular file of at most {} MiB",
                max >> 20
            ),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| crate::Error::io(path, e))?;
    if bytes.len() as u64 > max {
        return Err(crate::Error::file(
            &file,
            format!("the {what} grew past {} MiB while read", max >> 20),
        ));
    }
    Ok(bytes)
}

pub mod memory;
pub mod npz;
pub mod output;
pub mod poses;
pub mod seeds;
pub mod solutions;
