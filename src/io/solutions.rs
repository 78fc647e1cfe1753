//! Solution files (SPEC §4): CSV, JSON lines or NumPy `.npy`, chosen by extension.
//!
//! Rows go to `OUT.partial` as poses finish and the file is renamed to `OUT` only
//! when the run completes, so an interrupted run keeps what it finished and never
//! leaves a file that looks complete.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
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
}

enum Sink {
    Csv(Box<csv::Writer<BufWriter<File>>>),
    Jsonl(BufWriter<File>),
    Npy(Vec<f64>, usize),
}

/// Writes solution rows, to `OUT.partial` until [`SolutionWriter::finish`].
pub struct SolutionWriter {
    sink: Sink,
    partial: PathBuf,
    target: PathBuf,
    joints: usize,
    multi: bool,
}

impl SolutionWriter {
    /// Opens `path` (format by extension) for a chain of `joints` joints; `multi`
    /// adds the `solution` column.
    pub fn create(path: &Path, joints: usize, multi: bool) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let open = || {
            File::create(&partial)
                .map(BufWriter::new)
                .map_err(|e| Error::io(&partial, e))
        };
        let sink = match ext.as_str() {
            "csv" => {
                let mut w = csv::Writer::from_writer(open()?);
                let mut h: Vec<String> = vec!["id".into()];
                if multi {
                    h.push("solution".into());
                }
                h.extend(
                    ["converged", "pos_err", "rot_err", "iterations", "status"].map(String::from),
                );
                h.extend((1..=joints).map(|i| format!("q{i}")));
                w.write_record(&h)
                    .map_err(|e| Error::io(&partial, e.into()))?;
                Sink::Csv(Box::new(w))
            }
            "jsonl" | "ndjson" => Sink::Jsonl(open()?),
            "npy" => Sink::Npy(Vec::new(), 0),
            other => {
                return Err(Error::param(
                    "out",
                    path.display(),
                    format!("unknown solution format `.{other}` (expected .csv, .jsonl or .npy)"),
                ));
            }
        };
        Ok(SolutionWriter {
            sink,
            partial,
            target: path.to_path_buf(),
            joints,
            multi,
        })
    }

    /// Appends rows and flushes them to disk.
    pub fn write(&mut self, rows: &[SolutionRow]) -> Result<()> {
        let io = |e: std::io::Error| Error::io(self.partial.clone(), e);
        match &mut self.sink {
            Sink::Csv(w) => {
                for r in rows {
                    let mut rec: Vec<String> = vec![r.id.clone()];
                    if self.multi {
                        rec.push(r.solution.to_string());
                    }
                    let num = |v: f64| {
                        if v.is_finite() {
                            format!("{v:e}")
                        } else {
                            String::new()
                        }
                    };
                    rec.extend([
                        r.converged.to_string(),
                        num(r.pos_err),
                        num(r.rot_err),
                        r.iterations.to_string(),
                        r.status.clone(),
                    ]);
                    if r.q.is_empty() {
                        rec.extend((0..self.joints).map(|_| String::new()));
                    } else {
                        rec.extend(r.q.iter().map(|v| format!("{v}")));
                    }
                    w.write_record(&rec).map_err(|e| io(e.into()))?;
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
                    if self.multi {
                        o["solution"] = serde_json::json!(r.solution);
                    }
                    writeln!(w, "{o}").map_err(io)?;
                }
                w.flush().map_err(io)?;
            }
            Sink::Npy(buf, n) => {
                for r in rows {
                    buf.extend([
                        r.solution as f64,
                        r.converged as u8 as f64,
                        r.pos_err,
                        r.rot_err,
                        r.iterations as f64,
                    ]);
                    if r.q.is_empty() {
                        buf.extend((0..self.joints).map(|_| f64::NAN));
                    } else {
                        buf.extend(&r.q);
                    }
                    *n += 1;
                }
            }
        }
        Ok(())
    }

    /// Completes the file and gives it its final name.
    pub fn finish(self) -> Result<()> {
        let io = |e: std::io::Error| Error::io(self.partial.clone(), e);
        match self.sink {
            Sink::Csv(mut w) => w.flush().map_err(io)?,
            Sink::Jsonl(mut w) => w.flush().map_err(io)?,
            Sink::Npy(buf, n) => {
                let cols = 5 + self.joints;
                let mut header =
                    format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {cols}), }}");
                while (10 + header.len() + 1) % 64 != 0 {
                    header.push(' ');
                }
                header.push('\n');
                let mut f = BufWriter::new(File::create(&self.partial).map_err(io)?);
                f.write_all(b"\x93NUMPY\x01\x00").map_err(io)?;
                f.write_all(&(header.len() as u16).to_le_bytes())
                    .map_err(io)?;
                f.write_all(header.as_bytes()).map_err(io)?;
                for v in buf {
                    f.write_all(&v.to_le_bytes()).map_err(io)?;
                }
                f.flush().map_err(io)?;
            }
        }
        std::fs::rename(&self.partial, &self.target).map_err(|e| Error::io(&self.target, e))
    }
}
