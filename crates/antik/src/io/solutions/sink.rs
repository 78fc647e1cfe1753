//! Where a solution file's rows go: the partial file, or standard output.

use crate::error::Error;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

pub(super) enum Sink {
    Csv(Box<csv::Writer<Box<dyn Write>>>),
    Jsonl(Box<dyn Write>),
    Npy { file: BufWriter<File>, rows: u64 },
}

/// A failed write of `name`; a closed pipe keeps its kind (`BrokenPipe`).
pub(super) fn csv_write_err(name: &Path, e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::write(name, io),
        other => Error::write(name, std::io::Error::other(format!("{other:?}"))),
    }
}
