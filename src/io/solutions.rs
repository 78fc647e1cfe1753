//! Solution files (SPEC §4): CSV, JSON lines or NumPy `.npy`, chosen by extension,
//! or CSV / JSON lines on standard output.
//!
//! Rows go to `OUT.partial` after every batch (flushed, so a full disk fails at the
//! first batch, not at the end) and the file is renamed to `OUT` only when the run
//! completes, so an interrupted or failed run keeps what it finished, never replaces
//! an older `OUT` and never leaves a file that looks complete. An `.npy` file is
//! written the same way: rows appended, the header's row count patched after every
//! batch, so a partial file always loads. [`SolutionWriter::resume`] continues a
//! `.partial` left by an interrupted run.

use crate::error::{Error, Result};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// One output row.
#[derive(Clone, Debug)]
pub struct SolutionRow {
    /// Pose id.
    pub id: String,
    /// 0-based solution index (best first).
    pub solution: usize,
    /// Whether it meets the tolerances with every joint inside its limits.
    pub converged: bool,
    /// Position error (NaN for an invalid row).
    pub pos_err: f64,
    /// Rotation error (NaN for an invalid row).
    pub rot_err: f64,
    /// Colony iterations used.
    pub iterations: usize,
    /// `ok`, `no-solution`, or `invalid: why`.
    pub status: String,
    /// All joint values (empty for an invalid row).
    pub q: Vec<f64>,
    /// With trajectories: the largest joint step from the previous row of the path.
    pub step: Option<f64>,
}

/// Solution file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolutionFormat {
    /// CSV (SPEC §4).
    Csv,
    /// JSON lines.
    Jsonl,
    /// NumPy `.npy`, float64, one row a solution.
    Npy,
}

impl SolutionFormat {
    /// The format of `path` by its extension.
    pub fn of(path: &Path) -> Result<Self> {
        match crate::io::extension(path).as_str() {
            "csv" => Ok(SolutionFormat::Csv),
            "jsonl" | "ndjson" => Ok(SolutionFormat::Jsonl),
            "npy" => Ok(SolutionFormat::Npy),
            other => Err(Error::param(
                "out",
                path.display(),
                format!(
                    "unknown solution format `.{}` (expected .csv, .jsonl or .npy)",
                    crate::io::clip(other, 20)
                ),
            )),
        }
    }
}

/// Width of the row count in an `.npy` header, so it can be patched in place.
const NPY_COUNT_WIDTH: usize = 20;

fn npy_header(rows: u64, cols: usize) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows:>NPY_COUNT_WIDTH$}, {cols}), }}"
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out
}

enum Sink {
    Csv(Box<csv::Writer<Box<dyn Write>>>),
    Jsonl(Box<dyn Write>),
    Npy { file: BufWriter<File>, rows: u64 },
}

/// Writes solution rows, to `OUT.partial` until [`SolutionWriter::finish`] (or
/// straight to standard output).
pub struct SolutionWriter {
    sink: Sink,
    /// `(partial, target)`; `None` for standard output.
    files: Option<(PathBuf, PathBuf)>,
    joints: usize,
    multi: bool,
    /// A `max_step` column after `status` (trajectories; CSV and JSON lines).
    steps: bool,
}

/// The `.partial` file next to `path`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    PathBuf::from(partial)
}

fn csv_header(joints: usize, multi: bool, steps: bool) -> Vec<String> {
    let mut h: Vec<String> = vec!["id".into()];
    if multi {
        h.push("solution".into());
    }
    h.extend(["converged", "pos_err", "rot_err", "iterations", "status"].map(String::from));
    if steps {
        h.push("max_step".into());
    }
    h.extend((1..=joints).map(|i| format!("q{i}")));
    h
}

impl SolutionWriter {
    /// Opens `path` (format by extension) for a chain of `joints` joints; `multi`
    /// adds the `solution` column. Rows go to `path.partial` until [`Self::finish`].
    pub fn create(path: &Path, joints: usize, multi: bool) -> Result<Self> {
        Self::create_with(path, joints, multi, false)
    }

    /// [`Self::create`], with `steps` adding the `max_step` column (CSV and JSON
    /// lines only).
    pub fn create_with(path: &Path, joints: usize, multi: bool, steps: bool) -> Result<Self> {
        let format = SolutionFormat::of(path)?;
        if steps && format == SolutionFormat::Npy {
            return Err(Error::param(
                "out",
                path.display(),
                "trajectory output takes .csv or .jsonl",
            ));
        }
        let partial = partial_path(path);
        let file = File::create(&partial).map_err(|e| Error::io(&partial, e))?;
        let mut w = Self::over(format, file, joints, multi, steps, &partial)?;
        w.files = Some((partial, path.to_path_buf()));
        Ok(w)
    }

    /// Writes CSV or JSON lines to standard output (no partial file).
    pub fn stdout(format: SolutionFormat, joints: usize, multi: bool) -> Result<Self> {
        Self::stdout_with(format, joints, multi, false)
    }

    /// [`Self::stdout`], with `steps` adding the `max_step` column.
    pub fn stdout_with(
        format: SolutionFormat,
        joints: usize,
        multi: bool,
        steps: bool,
    ) -> Result<Self> {
        let out: Box<dyn Write> = Box::new(BufWriter::new(std::io::stdout()));
        let sink = match format {
            SolutionFormat::Csv => {
                let mut w = csv::Writer::from_writer(out);
                w.write_record(csv_header(joints, multi, steps))
                    .map_err(|e| Error::io("<stdout>", e.into()))?;
                Sink::Csv(Box::new(w))
            }
            SolutionFormat::Jsonl => Sink::Jsonl(out),
            SolutionFormat::Npy => {
                return Err(Error::param(
                    "format",
                    "npy",
                    "standard output takes csv or jsonl",
                ));
            }
        };
        Ok(SolutionWriter {
            sink,
            files: None,
            joints,
            multi,
            steps,
        })
    }

    fn over(
        format: SolutionFormat,
        file: File,
        joints: usize,
        multi: bool,
        steps: bool,
        partial: &Path,
    ) -> Result<Self> {
        let sink = match format {
            SolutionFormat::Csv => {
                let mut w =
                    csv::Writer::from_writer(Box::new(BufWriter::new(file)) as Box<dyn Write>);
                w.write_record(csv_header(joints, multi, steps))
                    .map_err(|e| Error::io(partial, e.into()))?;
                Sink::Csv(Box::new(w))
            }
            SolutionFormat::Jsonl => Sink::Jsonl(Box::new(BufWriter::new(file))),
            SolutionFormat::Npy => {
                let mut file = BufWriter::new(file);
                file.write_all(&npy_header(0, 5 + joints))
                    .and_then(|_| file.flush())
                    .map_err(|e| Error::io(partial, e))?;
                Sink::Npy { file, rows: 0 }
            }
        };
        Ok(SolutionWriter {
            sink,
            files: None,
            joints,
            multi,
            steps,
        })
    }

    /// Continues `path.partial`, left by an interrupted run with the same options:
    /// checks its header, drops a last pose that may be incomplete, and returns the
    /// writer with the number of poses (input rows) already written. Without a
    /// `.partial` it starts a new file (0 poses written).
    pub fn resume(path: &Path, joints: usize, multi: bool) -> Result<(Self, u64)> {
        let format = SolutionFormat::of(path)?;
        let partial = partial_path(path);
        if !partial.exists() {
            return Ok((Self::create(path, joints, multi)?, 0));
        }
        let io = |e: std::io::Error| Error::io(&partial, e);
        let (keep, poses, rows) = scan_partial(format, &partial, joints, multi)?;
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&partial)
            .map_err(io)?;
        file.set_len(keep).map_err(io)?;
        let mut file = file;
        file.seek(SeekFrom::End(0)).map_err(io)?;
        let sink = match format {
            SolutionFormat::Csv => Sink::Csv(Box::new(
                csv::WriterBuilder::new()
                    .from_writer(Box::new(BufWriter::new(file)) as Box<dyn Write>),
            )),
            SolutionFormat::Jsonl => Sink::Jsonl(Box::new(BufWriter::new(file))),
            SolutionFormat::Npy => {
                let mut w = Sink::Npy {
                    file: BufWriter::new(file),
                    rows,
                };
                patch_npy(&mut w, joints).map_err(io)?;
                w
            }
        };
        Ok((
            SolutionWriter {
                sink,
                files: Some((partial, path.to_path_buf())),
                joints,
                multi,
                steps: false,
            },
            poses,
        ))
    }

    fn name(&self) -> PathBuf {
        self.files
            .as_ref()
            .map(|f| f.0.clone())
            .unwrap_or_else(|| PathBuf::from("<stdout>"))
    }

    /// Appends rows and flushes them to disk.
    pub fn write(&mut self, rows: &[SolutionRow]) -> Result<()> {
        let name = self.name();
        let io = |e: std::io::Error| Error::io(name.clone(), e);
        let (joints, multi, steps) = (self.joints, self.multi, self.steps);
        match &mut self.sink {
            Sink::Csv(w) => {
                // One record and one number formatter for the whole batch: no
                // allocation per field; floats in their shortest round-trip form.
                let mut rec = csv::ByteRecord::new();
                let mut fmt = ryu::Buffer::new();
                let mut int = itoa::Buffer::new();
                for r in rows {
                    rec.clear();
                    rec.push_field(r.id.as_bytes());
                    if multi {
                        rec.push_field(int.format(r.solution).as_bytes());
                    }
                    rec.push_field(if r.converged { b"true" } else { b"false" });
                    for v in [r.pos_err, r.rot_err] {
                        rec.push_field(if v.is_finite() {
                            fmt.format_finite(v).as_bytes()
                        } else {
                            b""
                        });
                    }
                    rec.push_field(int.format(r.iterations).as_bytes());
                    rec.push_field(r.status.as_bytes());
                    if steps {
                        rec.push_field(match r.step {
                            Some(v) if v.is_finite() => fmt.format_finite(v).as_bytes(),
                            _ => b"",
                        });
                    }
                    if r.q.is_empty() {
                        for _ in 0..joints {
                            rec.push_field(b"");
                        }
                    } else {
                        for &v in &r.q {
                            rec.push_field(if v.is_finite() {
                                fmt.format_finite(v).as_bytes()
                            } else {
                                b""
                            });
                        }
                    }
                    w.write_byte_record(&rec).map_err(|e| io(e.into()))?;
                }
                w.flush().map_err(io)?;
            }
            Sink::Jsonl(w) => {
                for r in rows {
                    let mut o = serde_json::json!({
                        "id": r.id, "converged": r.converged,
                        "pos_err": if r.pos_err.is_finite() { serde_json::json!(r.pos_err) } else { serde_json::Value::Null },
                        "rot_err": if r.rot_err.is_finite() { serde_json::json!(r.rot_err) } else { serde_json::Value::Null },
                        "iterations": r.iterations, "status": r.status, "q": r.q,
                    });
                    if multi {
                        o["solution"] = serde_json::json!(r.solution);
                    }
                    if steps {
                        o["max_step"] = match r.step {
                            Some(v) if v.is_finite() => serde_json::json!(v),
                            _ => serde_json::Value::Null,
                        };
                    }
                    writeln!(w, "{o}").map_err(io)?;
                }
                w.flush().map_err(io)?;
            }
            Sink::Npy { file, rows: n } => {
                for r in rows {
                    let head = [
                        r.solution as f64,
                        r.converged as u8 as f64,
                        r.pos_err,
                        r.rot_err,
                        r.iterations as f64,
                    ];
                    for v in head {
                        file.write_all(&v.to_le_bytes()).map_err(io)?;
                    }
                    if r.q.is_empty() {
                        for _ in 0..joints {
                            file.write_all(&f64::NAN.to_le_bytes()).map_err(io)?;
                        }
                    } else {
                        for v in &r.q {
                            file.write_all(&v.to_le_bytes()).map_err(io)?;
                        }
                    }
                    *n += 1;
                }
                patch_npy(&mut self.sink, joints).map_err(io)?;
            }
        }
        Ok(())
    }

    /// Completes the file and gives it its final name.
    pub fn finish(mut self) -> Result<()> {
        let name = self.name();
        let io = |e: std::io::Error| Error::io(name.clone(), e);
        match &mut self.sink {
            Sink::Csv(w) => w.flush().map_err(io)?,
            Sink::Jsonl(w) => w.flush().map_err(io)?,
            Sink::Npy { file, .. } => {
                file.flush().map_err(io)?;
                file.get_ref().sync_all().map_err(io)?;
            }
        }
        if let Some((partial, target)) = &self.files {
            std::fs::rename(partial, target).map_err(|e| Error::io(target, e))?;
        }
        Ok(())
    }
}

/// Rewrites an `.npy` sink's header with its current row count, then returns to the end.
fn patch_npy(sink: &mut Sink, joints: usize) -> std::io::Result<()> {
    if let Sink::Npy { file, rows } = sink {
        file.flush()?;
        let f = file.get_mut();
        f.seek(SeekFrom::Start(0))?;
        f.write_all(&npy_header(*rows, 5 + joints))?;
        f.seek(SeekFrom::End(0))?;
    }
    Ok(())
}

/// Scans a `.partial`: `(bytes to keep, poses kept, rows kept)`. The last pose is kept
/// only when it is certainly complete (one row a pose, ending in a newline);
/// with several solutions a pose the last group is dropped and solved again.
fn scan_partial(
    format: SolutionFormat,
    partial: &Path,
    joints: usize,
    multi: bool,
) -> Result<(u64, u64, u64)> {
    let io = |e: std::io::Error| Error::io(partial, e);
    let len = std::fs::metadata(partial).map_err(io)?.len();
    let mismatch = |what: &str| Error::Pose {
        file: partial.display().to_string(),
        location: String::new(),
        message: format!(
            "cannot resume: {what} (it was written with other options; remove it or run without --resume)"
        ),
    };
    // Group starts and ends: (start offset, end offset, starts a pose).
    let mut rows: Vec<(u64, u64, bool)> = Vec::new();
    let mut header_end;
    match format {
        SolutionFormat::Npy => {
            let cols = 5 + joints;
            let h = npy_header(0, cols).len() as u64;
            let mut f = BufReader::new(File::open(partial).map_err(io)?);
            let mut head = vec![0u8; h as usize];
            if len < h || f.read_exact(&mut head).is_err() {
                // No complete header: start over.
                let mut file = File::create(partial).map_err(io)?;
                file.write_all(&npy_header(0, cols)).map_err(io)?;
                return Ok((h, 0, 0));
            }
            let expect = npy_header(0, cols);
            // The same header but for the row count: same bytes before the shape,
            // the same column count, the same length.
            let text = String::from_utf8_lossy(&head).to_string();
            let want = String::from_utf8_lossy(&expect).to_string();
            let before = |t: &str| t.split("'shape': (").next().map(str::to_string);
            let cols_of = |t: &str| {
                t.split("'shape': (")
                    .nth(1)
                    .and_then(|r| r.split(')').next())
                    .and_then(|r| r.split(',').nth(1))
                    .map(|c| c.trim().to_string())
            };
            if before(&text) != before(&want) || cols_of(&text) != Some(cols.to_string()) {
                return Err(mismatch("its .npy header does not match"));
            }
            let rb = (cols * 8) as u64;
            let n = (len - h) / rb;
            let mut buf = vec![0u8; 8];
            for r in 0..n {
                f.read_exact(&mut buf).map_err(io)?;
                let sol = f64::from_le_bytes(buf[..8].try_into().expect("8"));
                f.seek_relative(rb as i64 - 8).map_err(io)?;
                rows.push((h + r * rb, h + (r + 1) * rb, !multi || sol == 0.0));
            }
            header_end = h;
        }
        SolutionFormat::Csv | SolutionFormat::Jsonl => {
            let mut f = BufReader::new(File::open(partial).map_err(io)?);
            let mut line = Vec::new();
            let mut pos = 0u64;
            header_end = 0;
            let expect = csv_header(joints, multi, false).join(",");
            let mut first = true;
            loop {
                line.clear();
                let got = f.read_until(b'\n', &mut line).map_err(io)? as u64;
                if got == 0 || line.last() != Some(&b'\n') {
                    break;
                }
                let text = String::from_utf8_lossy(&line);
                let text = text.trim_end_matches(['\n', '\r']);
                if format == SolutionFormat::Csv && first {
                    first = false;
                    if text != expect {
                        return Err(mismatch("its CSV header does not match"));
                    }
                    header_end = pos + got;
                    pos += got;
                    continue;
                }
                let starts = if !multi {
                    true
                } else if format == SolutionFormat::Csv {
                    let mut r = csv::ReaderBuilder::new()
                        .has_headers(false)
                        .from_reader(text.as_bytes());
                    let mut rec = csv::StringRecord::new();
                    r.read_record(&mut rec).unwrap_or(false) && rec.get(1) == Some("0")
                } else {
                    match serde_json::from_str::<serde_json::Value>(text) {
                        Ok(v) => v.get("solution").and_then(|s| s.as_u64()) == Some(0),
                        Err(_) => break,
                    }
                };
                if format == SolutionFormat::Jsonl
                    && serde_json::from_str::<serde_json::Value>(text).is_err()
                {
                    break;
                }
                rows.push((pos, pos + got, starts));
                pos += got;
            }
            if format == SolutionFormat::Csv && first {
                // Not even a header: start over with one.
                let mut file = File::create(partial).map_err(io)?;
                let h = format!("{expect}\n");
                file.write_all(h.as_bytes()).map_err(io)?;
                return Ok((h.len() as u64, 0, 0));
            }
        }
    }
    if multi {
        // Drop the last group: it may lack solutions.
        if let Some(last) = rows.iter().rposition(|r| r.2) {
            rows.truncate(last);
        } else {
            rows.clear();
        }
    }
    let poses = rows.iter().filter(|r| r.2).count() as u64;
    let keep = rows.last().map(|r| r.1).unwrap_or(header_end);
    header_end = keep;
    Ok((header_end, poses, rows.len() as u64))
}
