//! Seed files read row by row beside the poses (`antik solve --seeds`): row k seeds
//! pose k, with all joints of the robot. CSV with columns `q1..qn` or `seed1..seedn`
//! (a row whose fields are all empty has no seed), a NumPy `.npy` array of shape
//! (N, n), float64 or float32 (a row of NaN has no seed), or JSON lines (`.jsonl`:
//! one object a non-blank line, its `q` or `seed` a list of n numbers, or null or
//! absent for no seed; a solution file's lines). Bounded as the pose files:
//! a line at most [`crate::io::poses::MAX_LINE`] bytes, a header that names a column
//! twice is refused, and the file must be a regular file.

use crate::error::{Error, Result};
use crate::io::poses::{LineCap, NpyRows, joint_fields, line_cap};
use crate::text::clip;
use std::path::Path;

/// A seed row: `Ok(None)` for a row without a seed, `Err(why)` (naming the file, row
/// and column) for one that is not a seed.
pub type SeedRow = std::result::Result<Option<Vec<f64>>, String>;

/// A seed file, read row by row.
pub struct SeedReader {
    src: Source,
    file: String,
    row: u64,
}

enum Source {
    Csv {
        rdr: Box<csv::Reader<LineCap<crate::io::poses::Source>>>,
        cols: Vec<usize>,
        names: Vec<String>,
        record: csv::StringRecord,
    },
    Npy(NpyRows),
    Jsonl {
        rdr: std::io::BufReader<LineCap<crate::io::poses::Source>>,
        dof: usize,
        buf: Vec<u8>,
    },
}

/// The format of a seed file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeedFormat {
    /// CSV with columns `q1..qn` or `seed1..seedn`.
    Csv,
    /// A NumPy `.npy` array (N, n).
    Npy,
    /// JSON lines, each with `q` or `seed`.
    Jsonl,
}

impl SeedFormat {
    /// The format of `path` by its extension: `.npy`, `.jsonl` (or `.ndjson`),
    /// else CSV.
    pub fn of(path: &Path) -> SeedFormat {
        match crate::io::extension(path).as_str() {
            "npy" => SeedFormat::Npy,
            "jsonl" | "ndjson" => SeedFormat::Jsonl,
            _ => SeedFormat::Csv,
        }
    }
}

impl SeedReader {
    /// Opens `path` for a robot of `dof` joints and reads its header.
    pub fn open(path: &Path, dof: usize) -> Result<Self> {
        let file = path.display().to_string();
        // A FIFO would block the open, a device never end: regular files only.
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if !meta.is_file() {
            return Err(Error::file(&file, "the seeds are not a regular file"));
        }
        let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        Self::from_reader(
            Box::new(f),
            SeedFormat::of(path),
            Some(meta.len()),
            &file,
            dof,
        )
    }

    /// The seeds in `src`, in `format` (`len`: its length where known; `file` names
    /// it in messages).
    pub fn from_reader(
        src: crate::io::poses::Source,
        format: SeedFormat,
        len: Option<u64>,
        file: &str,
        dof: usize,
    ) -> Result<Self> {
        let file = file.to_string();
        match format {
            SeedFormat::Npy => {
                return Ok(SeedReader {
                    src: Source::Npy(NpyRows::from_reader(src, len, &file, dof)?),
                    file,
                    row: 0,
                });
            }
            SeedFormat::Jsonl => {
                return Ok(SeedReader {
                    src: Source::Jsonl {
                        rdr: std::io::BufReader::new(line_cap(src)),
                        dof,
                        buf: Vec::new(),
                    },
                    file,
                    row: 0,
                });
            }
            SeedFormat::Csv => {}
        }
        let mut rdr = csv::ReaderBuilder::new()
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(line_cap(src));
        let header = rdr
            .headers()
            .map_err(|e| {
                Error::file(
                    &file,
                    format!("cannot read the header: {}", clip(&e.to_string(), 200)),
                )
            })?
            .clone();
        crate::io::poses::no_repeated_column(&header, &file)?;
        let find = |prefix: &str| -> Option<Vec<usize>> {
            (1..=dof)
                .map(|k| header.iter().position(|h| h == format!("{prefix}{k}")))
                .collect()
        };
        let (cols, prefix) = match (find("q"), find("seed")) {
            (Some(c), _) => (c, "q"),
            (None, Some(c)) => (c, "seed"),
            _ => {
                return Err(Error::file(
                    &file,
                    format!(
                        "need columns q1..q{dof} or seed1..seed{dof} (one per joint of the robot)"
                    ),
                ));
            }
        };
        Ok(SeedReader {
            src: Source::Csv {
                rdr: Box::new(rdr),
                cols,
                names: (1..=dof).map(|k| format!("{prefix}{k}")).collect(),
                record: csv::StringRecord::new(),
            },
            file,
            row: 0,
        })
    }

    /// The file's name.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Rows read so far.
    pub fn rows_read(&self) -> u64 {
        self.row
    }

    /// The next row, `None` at the end of the file.
    pub fn next_row(&mut self) -> Result<Option<SeedRow>> {
        match &mut self.src {
            Source::Npy(rows) => {
                let Some(v) = rows.next_row()? else {
                    return Ok(None);
                };
                self.row += 1;
                if v.iter().all(|x| x.is_nan()) {
                    return Ok(Some(Ok(None)));
                }
                Ok(Some(match v.iter().position(|x| !x.is_finite()) {
                    Some(k) => Err(format!(
                        "{} row {}, joint {}: {} is not a finite number",
                        self.file,
                        self.row,
                        k + 1,
                        crate::text::num(v[k])
                    )),
                    None => Ok(Some(v)),
                }))
            }
            Source::Jsonl { rdr, dof, buf } => {
                use std::io::BufRead;
                let text = loop {
                    buf.clear();
                    let got = rdr
                        .read_until(b'\n', buf)
                        .map_err(|e| Error::file(&self.file, clip(&e.to_string(), 200)))?;
                    if got == 0 {
                        return Ok(None);
                    }
                    let bytes = buf.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(buf);
                    match std::str::from_utf8(bytes) {
                        Ok(t) if t.trim().is_empty() => continue,
                        Ok(t) => break Ok(t.to_string()),
                        Err(_) => break Err(()),
                    }
                };
                self.row += 1;
                let at = format!("{} row {}", self.file, self.row);
                let Ok(text) = text else {
                    return Ok(Some(Err(format!("{at}: not UTF-8 text"))));
                };
                Ok(Some(
                    jsonl_seed(&text, *dof).map_err(|why| format!("{at}: {why}")),
                ))
            }
            Source::Csv {
                rdr,
                cols,
                names,
                record,
            } => {
                match rdr.read_record(record) {
                    Ok(false) => return Ok(None),
                    Ok(true) => {}
                    Err(e) => return Err(Error::file(&self.file, clip(&e.to_string(), 200))),
                }
                self.row += 1;
                let fields: Vec<&str> = cols.iter().map(|&c| record.get(c).unwrap_or("")).collect();
                Ok(Some(joint_fields(&fields).map_err(|k| {
                    format!(
                        "{} row {}, column `{}`: `{}` is not a finite number",
                        self.file,
                        self.row,
                        names[k],
                        clip(fields[k], 40)
                    )
                })))
            }
        }
    }

    /// The next row, which must exist: pose `pose_row` (1-based) needs it.
    pub fn need(&mut self, pose_row: u64) -> Result<SeedRow> {
        self.next_row()?.ok_or_else(|| {
            Error::file(
                &self.file,
                format!(
                    "has {} rows, fewer than the poses (row {pose_row} has no seed row)",
                    self.row
                ),
            )
        })
    }
}

/// One JSON line's seed: its `q` (or `seed`) of `dof` finite numbers; null or absent
/// is no seed.
fn jsonl_seed(text: &str, dof: usize) -> std::result::Result<Option<Vec<f64>>, String> {
    let v: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| format!("not a JSON object: {}", clip(&e.to_string(), 120)))?;
    let o = v.as_object().ok_or("not a JSON object")?;
    let (key, q) = match (o.get("q"), o.get("seed")) {
        (Some(q), _) => ("q", q),
        (None, Some(q)) => ("seed", q),
        (None, None) => return Ok(None),
    };
    if q.is_null() {
        return Ok(None);
    }
    let list = q.as_array().filter(|a| a.len() == dof).ok_or_else(|| {
        format!("`{key}` is not a list of {dof} numbers (one per joint of the robot)")
    })?;
    list.iter()
        .enumerate()
        .map(|(k, x)| {
            x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                format!(
                    "`{key}`[{k}]: {} is not a finite number",
                    clip(&x.to_string(), 40)
                )
            })
        })
        .collect::<std::result::Result<Vec<f64>, String>>()
        .map(Some)
}
