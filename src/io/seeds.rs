//! Seed files read row by row beside the poses (`antik solve --seeds`): row k seeds
//! pose k, with all joints of the robot. CSV with columns `q1..qn` or `seed1..seedn`
//! (a row whose fields are all empty has no seed), or a NumPy `.npy` array of shape
//! (N, n), float64 or float32 (a row of NaN has no seed). Bounded as the pose files:
//! a line at most [`crate::io::poses::MAX_LINE`] bytes, a header that names a column
//! twice is refused, and the file must be a regular file.

use crate::error::{Error, Result};
use crate::io::poses::{LineCap, NpyRows, joint_fields, line_cap};
use crate::text::clip;
use std::path::Path;

fn seeds_err(file: &str, message: impl Into<String>) -> Error {
    Error::Pose {
        file: file.to_string(),
        location: String::new(),
        message: message.into(),
    }
}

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
}

impl SeedReader {
    /// Opens `path` for a robot of `dof` joints and reads its header.
    pub fn open(path: &Path, dof: usize) -> Result<Self> {
        let file = path.display().to_string();
        // A FIFO would block the open, a device never end: regular files only.
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if !meta.is_file() {
            return Err(seeds_err(&file, "the seeds are not a regular file"));
        }
        let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let npy = crate::io::extension(path) == "npy";
        Self::from_reader(Box::new(f), npy, Some(meta.len()), &file, dof)
    }

    /// The seeds in `src`, an `.npy` array when `npy`, else CSV (`len`: its length
    /// where known; `file` names it in messages).
    pub fn from_reader(
        src: crate::io::poses::Source,
        npy: bool,
        len: Option<u64>,
        file: &str,
        dof: usize,
    ) -> Result<Self> {
        let file = file.to_string();
        if npy {
            return Ok(SeedReader {
                src: Source::Npy(NpyRows::from_reader(src, len, &file, dof)?),
                file,
                row: 0,
            });
        }
        let mut rdr = csv::ReaderBuilder::new()
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(line_cap(src));
        let header = rdr
            .headers()
            .map_err(|e| {
                seeds_err(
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
                return Err(seeds_err(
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
            Source::Csv {
                rdr,
                cols,
                names,
                record,
            } => {
                match rdr.read_record(record) {
                    Ok(false) => return Ok(None),
                    Ok(true) => {}
                    Err(e) => return Err(seeds_err(&self.file, clip(&e.to_string(), 200))),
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
            seeds_err(
                &self.file,
                format!(
                    "has {} rows, fewer than the poses (row {pose_row} has no seed row)",
                    self.row
                ),
            )
        })
    }
}
