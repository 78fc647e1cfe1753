//! Input files read whole, safely: only a regular file (not a FIFO, which would
//! wait for a writer, nor a device, which may never end), of at most a given size
//! however it grows while read.

use std::path::Path;

/// Why a file was not read.
#[derive(Debug)]
pub enum ReadError {
    /// It is not a regular file (a folder, a FIFO, a device).
    NotRegular,
    /// It is larger than the bound: its size (or the bound plus one, where it grew
    /// while read).
    TooLarge(u64),
    /// Opening or reading it failed.
    Io(std::io::Error),
}

/// The bytes of the regular file at `path`, refused past `max` bytes.
pub fn read_regular(path: &Path, max: u64) -> Result<Vec<u8>, ReadError> {
    use std::io::Read;
    let regular = |m: std::fs::Metadata| m.is_file();
    if !regular(std::fs::metadata(path).map_err(ReadError::Io)?) {
        return Err(ReadError::NotRegular);
    }
    let f = std::fs::File::open(path).map_err(ReadError::Io)?;
    let meta = f.metadata().map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular);
    }
    if meta.len() > max {
        return Err(ReadError::TooLarge(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > max {
        return Err(ReadError::TooLarge(bytes.len() as u64));
    }
    Ok(bytes)
}
