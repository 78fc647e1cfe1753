//! Target pose files (SPEC §3): CSV by column name, NumPy `.npy` (N×4×4, N×3×4 or N×7
//! `x y z qw qx qy qz`, float64 or float32, C order) and JSON lines.
//!
//! What aborts and what fails one row: a file that cannot be read, is empty, has no
//! usable columns, or whose array shape or type is wrong aborts the run. A bad value
//! in one row (not a number, a short row, NaN or infinity, a quaternion whose norm is
//! off 1 by more than 1e-3, a matrix that is not a rotation within 1e-4) fails that
//! row only: it is reported with its row and column and gets an `invalid` row in the
//! output, and the other rows are solved.
//!
//! Files are read as a stream, batch by batch ([`PoseReader`]), so memory does not
//! grow with the number of poses. Bounds: a CSV or JSON line at most
//! [`MAX_LINE`] bytes, an `.npy` header at most [`MAX_NPY_HEADER`] bytes. Ambiguous
//! input is an error: a CSV header that names a column twice aborts, a JSON line that
//! repeats a key fails its row, bytes after an `.npy` array's data abort. A UTF-8
//! byte-order mark is accepted at the start of CSV and JSONL files. Ids are kept as
//! the text of the file (a JSON number id keeps its digits).

mod csv;
mod jsonl;
mod npy;
mod write;

pub(crate) use csv::{no_repeated_column, open_csv};
pub use npy::{MAX_NPY_HEADER, NpyRows};
pub use write::write_samples;

use crate::error::{Error, Result};
use crate::math::Iso;
use crate::text::clip;
use glam::DAffine3;
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Longest accepted line of a CSV or JSONL pose file, bytes.
pub const MAX_LINE: usize = 1 << 20;

pub use crate::math::QUAT_NORM_TOL;
/// Largest accepted deviation of a rotation matrix from orthonormal (it is then
/// re-orthonormalised).
pub const ROT_TOL: f64 = crate::math::POSE_RIGID_TOL;

/// One row of a pose file.
#[derive(Clone, Debug)]
pub struct PoseRecord {
    /// The `id` column, or the 0-based row number.
    pub id: String,
    /// The pose, or why this row is unusable (naming its row and column).
    pub pose: std::result::Result<DAffine3, String>,
    /// The row's seed joints (CSV columns `seed1..seedN`, JSONL key `seed`), if any.
    pub seed: Option<Vec<f64>>,
    /// The row's path (CSV column or JSONL key `path`), grouping a trajectory's rows.
    pub path: Option<String>,
}

const QUAT: [&str; 7] = ["x", "y", "z", "qw", "qx", "qy", "qz"];
const MAT: [&str; 12] = [
    "m00", "m01", "m02", "m03", "m10", "m11", "m12", "m13", "m20", "m21", "m22", "m23",
];

/// A target from `x y z qw qx qy qz`, by the pose files' rule (every value finite,
/// the quaternion within 1e-3 of unit norm, then normalised); the error says what
/// is wrong. For the bindings (Python, C), which take such rows.
pub fn target_from_quat(v: &[f64; 7]) -> std::result::Result<glam::DAffine3, String> {
    pose_from_quat(v).map(Into::into)
}

/// How far a 4×4 matrix's last row may be from `[0, 0, 0, 1]` ([`target_from_row`]).
pub const LAST_ROW_TOL: f64 = 1e-9;

/// A target from one flat row, the one rule of the pose files, Python and the C
/// ABI: 7 values (`x y z qw qx qy qz`, as [`target_from_quat`]), 12 (the top 3×4 of
/// a matrix, row by row: every value finite, the rotation rigid, then
/// orthonormalised) or 16 (a 4×4 matrix, row by row, its last row within
/// [`LAST_ROW_TOL`] of `[0, 0, 0, 1]`, then as 12). The error says what is wrong.
pub fn target_from_row(v: &[f64]) -> std::result::Result<DAffine3, String> {
    values_to_iso(v).map(DAffine3::from)
}

/// A pose from `x y z qw qx qy qz`.
pub(crate) fn pose_from_quat(v: &[f64; 7]) -> std::result::Result<Iso, String> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("column `{}`: {} is not finite", QUAT[i], v[i]));
    }
    Iso::from_pose7(v).map_err(|n| format!("quaternion (qw, qx, qy, qz) has norm {n:.6}, not 1"))
}

/// A pose from the top 3×4 of the matrix, row-major.
pub(crate) fn pose_from_matrix(v: &[f64; 12]) -> std::result::Result<Iso, String> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("column `{}`: {} is not finite", MAT[i], v[i]));
    }
    let rows = [
        [v[0], v[1], v[2], v[3]],
        [v[4], v[5], v[6], v[7]],
        [v[8], v[9], v[10], v[11]],
    ];
    Iso::from_rows(&rows).as_target()
}

/// A `Read` that fails once a line grows past `max` bytes, so one huge line cannot
/// take the memory.
pub(crate) struct LineCap<R> {
    inner: R,
    max: usize,
    run: usize,
    line: u64,
}

impl<R: Read> Read for LineCap<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == b'\n' {
                self.run = 0;
                self.line += 1;
            } else {
                self.run += 1;
                if self.run > self.max {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::InvalidData,
                        format!("line {} is longer than {} bytes", self.line + 1, self.max),
                    ));
                }
            }
        }
        Ok(n)
    }
}

pub(crate) fn line_cap<R: Read>(inner: R) -> LineCap<R> {
    LineCap {
        inner,
        max: MAX_LINE,
        run: 0,
        line: 0,
    }
}

/// The source of a pose stream.
pub type Source = Box<dyn Read + Send>;

/// Pose file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseFormat {
    /// CSV with a header.
    Csv,
    /// NumPy `.npy`.
    Npy,
    /// JSON lines.
    Jsonl,
}

impl PoseFormat {
    /// The format of a file by its extension.
    pub fn of(path: &Path) -> Result<Self> {
        match crate::io::extension(path).as_str() {
            "csv" => Ok(PoseFormat::Csv),
            "npy" => Ok(PoseFormat::Npy),
            "jsonl" | "ndjson" => Ok(PoseFormat::Jsonl),
            other => Err(Error::file(
                &path.display().to_string(),
                format!(
                    "unknown pose format `.{}` (expected .csv, .npy or .jsonl)",
                    clip(other, 20)
                ),
            )),
        }
    }
}

/// One format's rows after the header.
enum Inner {
    Csv(csv::CsvRows),
    Jsonl(jsonl::JsonlRows),
    Npy(npy::NpyPoses),
}

/// Reads a pose file batch by batch.
pub struct PoseReader {
    inner: Inner,
    file: String,
    /// Rows handed out so far.
    rows: u64,
}

impl PoseReader {
    /// Opens a pose file, choosing the format by extension (`.csv`, `.npy`, `.jsonl`
    /// or `.ndjson`), and reads its header.
    pub fn open(path: &Path) -> Result<Self> {
        let format = PoseFormat::of(path)?;
        // A FIFO would wait for a writer, a device may never end.
        if !std::fs::metadata(path)
            .map_err(|e| Error::io(path, e))?
            .is_file()
        {
            return Err(Error::file(
                &path.display().to_string(),
                "the pose file is not a regular file",
            ));
        }
        let f = File::open(path).map_err(|e| Error::io(path, e))?;
        let len = f.metadata().map_err(|e| Error::io(path, e))?.len();
        let mut r = Self::from_reader(format, Box::new(f), Some(len), &path.display().to_string())?;
        let empty = match &mut r.inner {
            Inner::Npy(n) => n.n == 0,
            // A header-only CSV file shows as zero rows once read.
            Inner::Csv(_) => false,
            Inner::Jsonl(j) => j.is_empty(&r.file)?,
        };
        if empty {
            return Err(Error::file(&r.file, "no poses in the file"));
        }
        Ok(r)
    }

    /// A reader over any byte stream; `len` is the stream's length where known (an
    /// `.npy` stream is checked against it). `file` names it in messages.
    pub fn from_reader(
        format: PoseFormat,
        src: Source,
        len: Option<u64>,
        file: &str,
    ) -> Result<Self> {
        let inner = match format {
            PoseFormat::Csv => Inner::Csv(csv::CsvRows::open(src, file)?),
            PoseFormat::Jsonl => Inner::Jsonl(jsonl::JsonlRows::open(src)),
            PoseFormat::Npy => Inner::Npy(npy::NpyPoses::open(src, len, file)?),
        };
        Ok(PoseReader {
            inner,
            file: file.to_string(),
            rows: 0,
        })
    }

    /// The number of poses in the file, where the format tells it up front (`.npy`).
    pub fn total(&self) -> Option<u64> {
        match &self.inner {
            Inner::Npy(n) => Some(n.n),
            _ => None,
        }
    }

    /// Whether the file's rows may carry seeds (CSV columns `seed1..`, or JSON
    /// lines, whose rows each may have a `seed`).
    pub fn may_have_seeds(&self) -> bool {
        match &self.inner {
            Inner::Csv(c) => !c.seed_cols.is_empty(),
            Inner::Jsonl(_) => true,
            Inner::Npy(_) => false,
        }
    }

    /// The rows handed out so far.
    pub fn rows_read(&self) -> u64 {
        self.rows
    }

    /// Reads up to `max` poses into `out` (cleared first); returns how many (0 at
    /// the end of the file). Row-level problems come back as `Err` poses; a
    /// file-level problem (an unreadable or over-long line, a truncated array) is an
    /// error.
    pub fn next_batch(&mut self, max: usize, out: &mut Vec<PoseRecord>) -> Result<usize> {
        out.clear();
        let file = &self.file;
        while out.len() < max {
            let row = self.rows + 1;
            let rec = match &mut self.inner {
                Inner::Csv(c) => c.next(row, file)?,
                Inner::Jsonl(j) => j.next(row, file)?,
                Inner::Npy(n) => {
                    let k = n.read(self.rows, max - out.len(), out, file)?;
                    self.rows += k as u64;
                    break;
                }
            };
            let Some(rec) = rec else { break };
            out.push(rec);
            self.rows += 1;
        }
        Ok(out.len())
    }
}

/// Joint values from text fields (a seed row): `Ok(None)` when every field is
/// empty, else every field must be a finite number; `Err(k)` names the first that
/// is not.
pub fn joint_fields(fields: &[&str]) -> std::result::Result<Option<Vec<f64>>, usize> {
    if fields.iter().all(|f| f.is_empty()) {
        return Ok(None);
    }
    fields
        .iter()
        .enumerate()
        .map(|(k, f)| f.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or(k))
        .collect::<std::result::Result<Vec<f64>, usize>>()
        .map(Some)
}

/// Reads a whole pose file (format by extension) into memory.
pub fn read_poses(path: &Path) -> Result<Vec<PoseRecord>> {
    let mut r = PoseReader::open(path)?;
    let rows = read_all(&mut r)?;
    if rows.is_empty() {
        return Err(Error::file(
            &path.display().to_string(),
            "no poses in the file",
        ));
    }
    Ok(rows)
}

fn read_all(r: &mut PoseReader) -> Result<Vec<PoseRecord>> {
    let mut all = Vec::new();
    let mut batch = Vec::new();
    while r.next_batch(4096, &mut batch)? > 0 {
        all.append(&mut batch);
    }
    Ok(all)
}

fn parse_bytes(format: PoseFormat, bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    let src: Source = Box::new(std::io::Cursor::new(bytes.to_vec()));
    let mut r = PoseReader::from_reader(format, src, Some(bytes.len() as u64), file)?;
    read_all(&mut r)
}

/// Parses CSV text with a header; columns by name, in any order.
pub fn parse_csv(bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    parse_bytes(PoseFormat::Csv, bytes, file)
}

/// Parses a NumPy `.npy` array of poses.
pub fn parse_npy(bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    parse_bytes(PoseFormat::Npy, bytes, file)
}

/// Parses JSON lines: one object per line with the CSV's keys (`x … qz` or
/// `m00 … m23`, optional `id`) or a `matrix` of 3 or 4 rows of 4.
pub fn parse_jsonl(bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    parse_bytes(PoseFormat::Jsonl, bytes, file)
}

fn values_to_iso(v: &[f64]) -> std::result::Result<Iso, String> {
    match v.len() {
        7 => pose_from_quat(v.try_into().expect("7")),
        12 => pose_from_matrix(v.try_into().expect("12")),
        16 => {
            let last = [v[12], v[13], v[14], v[15]];
            let unit = [0.0, 0.0, 0.0, 1.0];
            // Written so that a value that is not a number fails too.
            if !(0..4).all(|k| (last[k] - unit[k]).abs() <= LAST_ROW_TOL) {
                return Err(format!("the last matrix row is {last:?}, not [0, 0, 0, 1]"));
            }
            pose_from_matrix(v[..12].try_into().expect("12"))
        }
        n => Err(format!("expected 7, 12 or 16 values, got {n}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_of_16_is_a_pose_when_its_last_row_is_0001_within_the_tolerance() {
        let mut m = [
            0.0, -1.0, 0.0, 0.1, 1.0, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0, 0.3, 0.0, 0.0, 0.0, 1.0,
        ];
        let t = target_from_row(&m).unwrap();
        assert_eq!(t.translation.to_array(), [0.1, 0.2, 0.3]);
        assert_eq!(target_from_row(&m[..12]).unwrap(), t);
        m[15] = 1.0 + 0.5 * LAST_ROW_TOL;
        assert_eq!(target_from_row(&m).unwrap(), t);
        for bad in [1.0 + 2.0 * LAST_ROW_TOL, f64::NAN, f64::INFINITY] {
            m[15] = bad;
            let e = target_from_row(&m).unwrap_err();
            assert!(e.contains("last matrix row"), "{e}");
        }
        m[15] = 1.0;
        m[12] = f64::NAN;
        assert!(target_from_row(&m).is_err());
    }

    #[test]
    fn a_row_of_another_length_or_not_rigid_is_no_pose() {
        for n in [0, 6, 8, 13, 17] {
            let e = target_from_row(&vec![0.0; n]).unwrap_err();
            assert!(e.contains(&format!("got {n}")), "{e}");
        }
        // A shear is not a rotation; a quaternion far from unit is refused.
        let shear = [1.0, 0.5, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        assert!(target_from_row(&shear).is_err());
        assert!(target_from_row(&[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]).is_err());
        let q = target_from_row(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).unwrap();
        assert_eq!(q, glam::DAffine3::IDENTITY);
    }
}
