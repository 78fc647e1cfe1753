//! The check of an interrupted run's partial: every row parsed as this layout's,
//! its joints inside the limits, its poses' ids; a last row cut short dropped.

use super::csv::csv_row;
use super::jsonl::jsonl_row;
use super::npy::scan_npy;
use super::rows::{EMPTY, Rows, Scan, ScanError};
use super::{Layout, SolutionFormat};
use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};

/// Scans and checks a partial (see [`SolutionWriter::resume`]).
pub(super) fn scan_partial(
    layout: Layout,
    file: &mut File,
    limits: &[[f64; 2]],
) -> std::result::Result<Scan, ScanError> {
    file.seek(SeekFrom::Start(0))?;
    let len = file.metadata()?.len();
    let rows = Rows {
        layout,
        rows: Vec::new(),
        last: None,
    };
    match layout.format {
        SolutionFormat::Npy => scan_npy(rows, file, len, limits),
        SolutionFormat::Csv | SolutionFormat::Jsonl => scan_lines(rows, file, len, limits),
    }
}

/// A CSV or JSON-lines partial: (CSV) the header this layout writes, then whole
/// lines; a last line without its newline was cut short and is dropped.
pub(super) fn scan_lines(
    mut rows: Rows,
    file: &mut File,
    len: u64,
    limits: &[[f64; 2]],
) -> std::result::Result<Scan, ScanError> {
    let layout = rows.layout;
    let mut f = BufReader::new(file).take(len);
    let (mut line, mut pos, mut number) = (Vec::new(), 0u64, 0u64);
    let header = layout.csv_header();
    let mut need_header = layout.format == SolutionFormat::Csv;
    let mut head_end = 0;
    let cap = crate::io::poses::MAX_LINE as u64;
    loop {
        line.clear();
        let got = (&mut f).take(cap + 1).read_until(b'\n', &mut line)? as u64;
        if got == 0 {
            break;
        }
        if line.last() != Some(&b'\n') {
            if got > cap {
                return Err(ScanError::Bad(format!(
                    "line {} is longer than {cap} bytes",
                    number + 1
                )));
            }
            break;
        }
        number += 1;
        let text = std::str::from_utf8(&line[..line.len() - 1])
            .map_err(|_| ScanError::Bad(format!("line {number} is not UTF-8 text")))?;
        pos += got;
        if need_header {
            need_header = false;
            if text != header.join(",") {
                return Err(ScanError::Bad(format!(
                    "its CSV header is not this run's (`{}`)",
                    crate::io::clip(text, 80)
                )));
            }
            head_end = pos;
            continue;
        }
        let key = match layout.format {
            SolutionFormat::Csv => csv_row(layout, text, &header, limits),
            _ => jsonl_row(layout, text, limits),
        }
        .map_err(|why| ScanError::Bad(format!("line {number}: {why}")))?;
        rows.push(key, pos, number)?;
    }
    if need_header {
        return Ok(EMPTY);
    }
    Ok(rows.kept(head_end))
}
