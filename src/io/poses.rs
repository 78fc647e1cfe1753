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

use crate::error::{Error, Result};
use crate::math::Iso;
use crate::text::clip;
use glam::DAffine3;
use serde::de::{Deserialize, Deserializer, Error as _, MapAccess, Visitor};
use serde_json::value::RawValue;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// Longest accepted line of a CSV or JSONL pose file, bytes.
pub const MAX_LINE: usize = 1 << 20;
/// Longest accepted `.npy` header, bytes.
pub const MAX_NPY_HEADER: usize = 1 << 16;

/// Largest accepted |‖q‖ − 1| of a quaternion (it is then normalised).
pub const QUAT_NORM_TOL: f64 = 1e-3;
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

/// A pose from `x y z qw qx qy qz`.
pub(crate) fn pose_from_quat(v: &[f64; 7]) -> std::result::Result<Iso, String> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("column `{}`: {} is not finite", QUAT[i], v[i]));
    }
    let n = (v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]).sqrt();
    if (n - 1.0).abs() > QUAT_NORM_TOL {
        return Err(format!(
            "quaternion (qw, qx, qy, qz) has norm {n:.6}, not 1"
        ));
    }
    let mut t = Iso::from_quat(v[3] / n, v[4] / n, v[5] / n, v[6] / n);
    t.t = [v[0], v[1], v[2]];
    Ok(t)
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
    let t = Iso::from_rows(&rows);
    match t.not_rigid(ROT_TOL) {
        Some(why) => Err(why),
        None => Ok(t.orthonormalized()),
    }
}

fn pose_err(file: &str, message: impl Into<String>) -> Error {
    Error::Pose {
        file: file.into(),
        location: String::new(),
        message: message.into(),
    }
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
            other => Err(pose_err(
                &path.display().to_string(),
                format!(
                    "unknown pose format `.{}` (expected .csv, .npy or .jsonl)",
                    clip(other, 20)
                ),
            )),
        }
    }
}

enum Inner {
    Csv {
        rdr: Box<csv::Reader<LineCap<Source>>>,
        cols: Vec<usize>,
        names: &'static [&'static str],
        id_col: Option<usize>,
        seed_cols: Vec<usize>,
        path_col: Option<usize>,
        header_len: usize,
        record: csv::StringRecord,
    },
    Jsonl {
        rdr: BufReader<LineCap<Source>>,
        line: u64,
        buf: Vec<u8>,
    },
    Npy {
        rdr: BufReader<Source>,
        per: usize,
        size: usize,
        n: u64,
        buf: Vec<u8>,
    },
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
        let f = File::open(path).map_err(|e| Error::io(path, e))?;
        let len = f.metadata().map_err(|e| Error::io(path, e))?.len();
        let mut r = Self::from_reader(format, Box::new(f), Some(len), &path.display().to_string())?;
        if r.peek_empty()? {
            return Err(pose_err(&r.file, "no poses in the file"));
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
            PoseFormat::Csv => open_csv(src, file)?,
            PoseFormat::Jsonl => Inner::Jsonl {
                rdr: BufReader::new(line_cap(src)),
                line: 0,
                buf: Vec::new(),
            },
            PoseFormat::Npy => open_npy(src, len, file)?,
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
            Inner::Npy { n, .. } => Some(*n),
            _ => None,
        }
    }

    /// Whether the file's rows may carry seeds (CSV columns `seed1..`, or JSON
    /// lines, whose rows each may have a `seed`).
    pub fn may_have_seeds(&self) -> bool {
        match &self.inner {
            Inner::Csv { seed_cols, .. } => !seed_cols.is_empty(),
            Inner::Jsonl { .. } => true,
            Inner::Npy { .. } => false,
        }
    }

    /// The rows handed out so far.
    pub fn rows_read(&self) -> u64 {
        self.rows
    }

    fn peek_empty(&mut self) -> Result<bool> {
        match &mut self.inner {
            Inner::Npy { n, .. } => Ok(*n == 0),
            // A header-only CSV file shows as zero rows once read.
            Inner::Csv { .. } => Ok(false),
            Inner::Jsonl { rdr, .. } => {
                loop {
                    let b = rdr
                        .fill_buf()
                        .map_err(|e| pose_err(&self.file, e.to_string()))?;
                    if b.is_empty() {
                        return Ok(true);
                    }
                    // Skip leading blank lines and a BOM only to decide emptiness.
                    let text = b;
                    let skip = text
                        .iter()
                        .position(|c| !matches!(c, b' ' | b'\t' | b'\r' | b'\n'))
                        .unwrap_or(text.len());
                    if skip < text.len() {
                        return Ok(false);
                    }
                    let l = text.len();
                    rdr.consume(l);
                }
            }
        }
    }

    /// Reads up to `max` poses into `out` (cleared first); returns how many (0 at
    /// the end of the file). Row-level problems come back as `Err` poses; a
    /// file-level problem (an unreadable or over-long line, a truncated array) is an
    /// error.
    pub fn next_batch(&mut self, max: usize, out: &mut Vec<PoseRecord>) -> Result<usize> {
        out.clear();
        let file = self.file.clone();
        while out.len() < max {
            let row = self.rows + 1;
            let rec = match &mut self.inner {
                Inner::Csv {
                    rdr,
                    cols,
                    names,
                    id_col,
                    seed_cols,
                    path_col,
                    header_len,
                    record,
                } => match rdr.read_record(record) {
                    Ok(false) => break,
                    Ok(true) => {
                        let mut r = csv_record(record, cols, names, *id_col, *header_len, row);
                        csv_extras(&mut r, record, seed_cols, *path_col, row);
                        r
                    }
                    Err(e) => match e.kind() {
                        csv::ErrorKind::Io(io) => {
                            return Err(pose_err(&file, io.to_string()));
                        }
                        _ => PoseRecord {
                            seed: None,
                            path: None,
                            id: (row - 1).to_string(),
                            pose: Err(format!("row {row}: {}", clip(&e.to_string(), 200))),
                        },
                    },
                },
                Inner::Jsonl { rdr, line, buf } => {
                    buf.clear();
                    let got = rdr
                        .read_until(b'\n', buf)
                        .map_err(|e| pose_err(&file, e.to_string()))?;
                    if got == 0 {
                        break;
                    }
                    *line += 1;
                    let mut bytes: &[u8] = buf;
                    if *line == 1 {
                        bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
                    }
                    let text = match std::str::from_utf8(bytes) {
                        Ok(t) => t,
                        Err(_) => {
                            out.push(PoseRecord {
                                seed: None,
                                path: None,
                                id: (row - 1).to_string(),
                                pose: Err(format!("line {line}: not UTF-8 text")),
                            });
                            self.rows += 1;
                            continue;
                        }
                    };
                    if text.trim().is_empty() {
                        continue;
                    }
                    jsonl_record(text, *line, row)
                }
                Inner::Npy {
                    rdr,
                    per,
                    size,
                    n,
                    buf,
                } => {
                    if self.rows >= *n {
                        break;
                    }
                    let k = ((*n - self.rows) as usize).min(max - out.len());
                    buf.resize(k * *per * *size, 0);
                    rdr.read_exact(buf).map_err(|e| {
                        pose_err(&file, format!("reading the array at row {row}: {e}"))
                    })?;
                    let mut v = vec![0.0; *per];
                    for r in 0..k {
                        for (j, x) in v.iter_mut().enumerate() {
                            *x = npy_value(buf, (r * *per + j) * *size, *size);
                        }
                        let row = self.rows + 1;
                        out.push(PoseRecord {
                            id: (row - 1).to_string(),
                            pose: values_to_pose(&v).map_err(|m| format!("row {row}: {m}")),
                            seed: None,
                            path: None,
                        });
                        self.rows += 1;
                    }
                    continue;
                }
            };
            out.push(rec);
            self.rows += 1;
        }
        Ok(out.len())
    }
}

/// Refuses a CSV header that names a column twice (which of the two would count is
/// ambiguous).
pub(crate) fn no_repeated_column(header: &csv::StringRecord, file: &str) -> Result<()> {
    for (i, h) in header.iter().enumerate() {
        if h.is_empty() {
            continue;
        }
        if let Some(j) = header.iter().skip(i + 1).position(|x| x == h) {
            return Err(pose_err(
                file,
                format!(
                    "the header names column `{}` twice (columns {} and {})",
                    clip(h, 40),
                    i + 1,
                    i + j + 2
                ),
            ));
        }
    }
    Ok(())
}

fn open_csv(src: Source, file: &str) -> Result<Inner> {
    let mut rdr = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::Headers)
        .from_reader(line_cap(src));
    let header = rdr
        .headers()
        .map_err(|e| {
            pose_err(
                file,
                format!("cannot read the header: {}", clip(&e.to_string(), 200)),
            )
        })?
        .clone();
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(pose_err(file, "empty file (no header)"));
    }
    no_repeated_column(&header, file)?;
    let find = |name: &str| header.iter().position(|h| h == name);
    let id_col = find("id");
    let path_col = find("path");
    // Seed columns: seed1, seed2, … as far as they go.
    let seed_cols: Vec<usize> = (1..).map_while(|k| find(&format!("seed{k}"))).collect();
    let quat: Option<Vec<usize>> = QUAT.iter().map(|c| find(c)).collect();
    let mat: Option<Vec<usize>> = MAT.iter().map(|c| find(c)).collect();
    let (cols, names): (Vec<usize>, &'static [&'static str]) = match (quat, mat) {
        (Some(q), _) => (q, &QUAT),
        (None, Some(m)) => (m, &MAT),
        (None, None) => {
            let missing: Vec<&str> = QUAT.iter().copied().filter(|c| find(c).is_none()).collect();
            return Err(pose_err(
                file,
                format!(
                    "no pose columns: need x,y,z,qw,qx,qy,qz (missing {}) or m00..m23",
                    missing.join(", ")
                ),
            ));
        }
    };
    Ok(Inner::Csv {
        rdr: Box::new(rdr),
        cols,
        names,
        id_col,
        seed_cols,
        path_col,
        header_len: header.len(),
        record: csv::StringRecord::new(),
    })
}

fn csv_record(
    rec: &csv::StringRecord,
    cols: &[usize],
    names: &[&str],
    id_col: Option<usize>,
    header_len: usize,
    row: u64,
) -> PoseRecord {
    // Fields are trimmed here rather than by the reader (which would rebuild every
    // record).
    let field = |c: usize| rec.get(c).map(str::trim);
    let id = id_col
        .and_then(field)
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .unwrap_or_else(|| (row - 1).to_string());
    let mut vals = [0.0f64; 12];
    let mut bad = None;
    for (k, &c) in cols.iter().enumerate() {
        match field(c) {
            None => {
                bad = Some(format!(
                    "row {row}: has {} fields, the header has {header_len}; column `{}` is missing",
                    rec.len(),
                    names[k]
                ));
                break;
            }
            Some(s) => match s.parse::<f64>() {
                Ok(v) => vals[k] = v,
                Err(_) => {
                    bad = Some(format!(
                        "row {row}, column `{}`: `{}` is not a number",
                        names[k],
                        clip(s, 40)
                    ));
                    break;
                }
            },
        }
    }
    let pose = match bad {
        Some(m) => Err(m),
        None => values_to_pose(&vals[..cols.len()]).map_err(|m| format!("row {row}: {m}")),
    };
    PoseRecord {
        id,
        pose,
        seed: None,
        path: None,
    }
}

/// The optional `seedK` and `path` fields of a CSV row: a seed whose fields are all
/// empty is none; a seed field that is not a finite number makes the row invalid.
fn csv_extras(
    r: &mut PoseRecord,
    rec: &csv::StringRecord,
    seed_cols: &[usize],
    path_col: Option<usize>,
    row: u64,
) {
    r.path = path_col
        .and_then(|c| rec.get(c))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_string);
    if seed_cols.is_empty() || r.pose.is_err() {
        return;
    }
    let fields: Vec<&str> = seed_cols
        .iter()
        .map(|&c| rec.get(c).map_or("", str::trim))
        .collect();
    match joint_fields(&fields) {
        Ok(seed) => r.seed = seed,
        Err(k) => {
            r.pose = Err(format!(
                "row {row}, column `seed{}`: `{}` is not a finite number",
                k + 1,
                clip(fields[k], 40)
            ))
        }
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

/// A JSON object's members as raw text, refusing a repeated key.
struct Members(Vec<(String, Box<RawValue>)>);

impl<'de> Deserialize<'de> for Members {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Members;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut m: A,
            ) -> std::result::Result<Members, A::Error> {
                let mut v: Vec<(String, Box<RawValue>)> = Vec::new();
                while let Some((k, val)) = m.next_entry::<String, Box<RawValue>>()? {
                    if v.iter().any(|(x, _)| *x == k) {
                        return Err(A::Error::custom(format!(
                            "key `{}` appears twice",
                            clip(&k, 40)
                        )));
                    }
                    v.push((k, val));
                }
                Ok(Members(v))
            }
        }
        d.deserialize_map(V)
    }
}

impl Members {
    fn get(&self, key: &str) -> Option<&RawValue> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| &**v)
    }
}

fn jsonl_record(text: &str, line: u64, row: u64) -> PoseRecord {
    let idx = (row - 1).to_string();
    let v: Members = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            return PoseRecord {
                seed: None,
                path: None,
                id: idx,
                pose: Err(format!(
                    "line {line}: not a valid JSON object: {}",
                    clip(&e.to_string(), 200)
                )),
            };
        }
    };
    let id = match v.get("id") {
        Some(raw) => {
            let t = raw.get().trim();
            if t.starts_with('"') {
                serde_json::from_str::<String>(t).unwrap_or(idx)
            } else if t.starts_with(|c: char| c == '-' || c.is_ascii_digit()) {
                t.to_string()
            } else {
                idx
            }
        }
        None => idx,
    };
    let num = |key: &str| -> std::result::Result<f64, String> {
        match v.get(key) {
            Some(x) => serde_json::from_str::<f64>(x.get())
                .map_err(|_| format!("line {line}, key `{key}`: not a number")),
            None => Err(format!("line {line}: key `{key}` is missing")),
        }
    };
    let pose = if let Some(m) = v.get("matrix") {
        match serde_json::from_str::<Vec<Vec<f64>>>(m.get()) {
            Ok(rs) if (rs.len() == 3 || rs.len() == 4) && rs.iter().all(|r| r.len() == 4) => {
                values_to_pose(&rs.concat()).map_err(|e| format!("line {line}: {e}"))
            }
            _ => Err(format!(
                "line {line}, key `matrix`: expected 3 or 4 rows of 4 numbers"
            )),
        }
    } else {
        let keys: &[&str] = if v.get("qw").is_some() { &QUAT } else { &MAT };
        keys.iter()
            .map(|k| num(k))
            .collect::<std::result::Result<Vec<f64>, _>>()
            .and_then(|vals| values_to_pose(&vals).map_err(|e| format!("line {line}: {e}")))
    };
    let path = v.get("path").and_then(|raw| {
        let t = raw.get().trim();
        if t.starts_with('"') {
            serde_json::from_str::<String>(t).ok()
        } else if t == "null" {
            None
        } else {
            Some(t.to_string())
        }
    });
    let (pose, seed) = match v.get("seed").map(|raw| raw.get().trim()) {
        None | Some("null") => (pose, None),
        Some(t) => match serde_json::from_str::<Vec<f64>>(t) {
            Ok(q) if q.iter().all(|v| v.is_finite()) => (pose, Some(q)),
            _ => (
                Err(format!(
                    "line {line}, key `seed`: expected an array of finite numbers"
                )),
                None,
            ),
        },
    };
    PoseRecord {
        id,
        pose,
        seed,
        path,
    }
}

/// Reads a `.npy` header from `src` (little-endian float64 or float32, C order) and
/// checks the array's shape with `per_row` (the values a row, or `Err(expected)`)
/// and, where `len` (the file's length) is known, that exactly the array's data
/// follows. Returns the element size (8 or 4), the rows and the values a row.
pub(crate) fn npy_header(
    src: &mut Source,
    len: Option<u64>,
    file: &str,
    per_row: &dyn Fn(&[u64]) -> std::result::Result<usize, String>,
) -> Result<(usize, u64, usize)> {
    let mut pre = [0u8; 10];
    read_full(src, &mut pre).map_err(|_| pose_err(file, "not a .npy file (too short)"))?;
    if &pre[..6] != b"\x93NUMPY" {
        return Err(pose_err(file, "not a .npy file (bad magic)"));
    }
    let (hlen, start) = match pre[6] {
        1 => (u16::from_le_bytes([pre[8], pre[9]]) as usize, 10usize),
        2 | 3 => {
            let mut more = [0u8; 2];
            read_full(src, &mut more).map_err(|_| pose_err(file, "truncated .npy header"))?;
            (
                u32::from_le_bytes([pre[8], pre[9], more[0], more[1]]) as usize,
                12,
            )
        }
        v => return Err(pose_err(file, format!("unsupported .npy version {v}"))),
    };
    if hlen > MAX_NPY_HEADER {
        return Err(pose_err(
            file,
            format!("the .npy header is {hlen} bytes, more than the {MAX_NPY_HEADER} accepted"),
        ));
    }
    let mut hbytes = vec![0u8; hlen];
    read_full(src, &mut hbytes).map_err(|_| pose_err(file, "truncated .npy header"))?;
    let header =
        std::str::from_utf8(&hbytes).map_err(|_| pose_err(file, "the .npy header is not text"))?;
    let field = |key: &str| -> Option<&str> {
        let i = header.find(&format!("'{key}'"))?;
        Some(
            header[i + key.len() + 2..]
                .trim_start()
                .trim_start_matches(':')
                .trim_start(),
        )
    };
    let descr = field("descr").ok_or_else(|| pose_err(file, "the .npy header has no descr"))?;
    let size = if descr.starts_with("'<f8'") {
        8
    } else if descr.starts_with("'<f4'") {
        4
    } else {
        return Err(pose_err(
            file,
            format!(
                "unsupported dtype {} (need little-endian float64 or float32)",
                clip(descr.split(',').next().unwrap_or(""), 20)
            ),
        ));
    };
    if field("fortran_order").is_some_and(|f| f.starts_with("True")) {
        return Err(pose_err(
            file,
            "Fortran-order arrays are not supported (save with C order)",
        ));
    }
    let shape_s = field("shape").ok_or_else(|| pose_err(file, "the .npy header has no shape"))?;
    let inner = shape_s
        .trim_start_matches('(')
        .split(')')
        .next()
        .unwrap_or("");
    let shape: Vec<u64> = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<u64>()
                .map_err(|_| pose_err(file, format!("bad shape {}", clip(shape_s, 40))))
        })
        .collect::<Result<_>>()?;
    let per = per_row(&shape).map_err(|expected| {
        pose_err(
            file,
            format!(
                "shape {:?}: expected {expected}",
                &shape[..shape.len().min(8)]
            ),
        )
    })?;
    let n = shape[0];
    let data = n
        .checked_mul(per as u64 * size as u64)
        .ok_or_else(|| pose_err(file, format!("shape {shape:?} is too large")))?;
    if let Some(len) = len {
        let have = len.saturating_sub((start + hlen) as u64);
        if have < data {
            return Err(pose_err(
                file,
                format!("truncated: {have} bytes of data for shape {shape:?} ({data} needed)"),
            ));
        }
        if have > data {
            return Err(pose_err(
                file,
                format!(
                    "{} bytes after the array's data (shape {shape:?}): not one array",
                    have - data
                ),
            ));
        }
    }
    Ok((size, n, per))
}

fn open_npy(mut src: Source, len: Option<u64>, file: &str) -> Result<Inner> {
    let (size, n, per) = npy_header(&mut src, len, file, &|shape| match shape {
        [_, 4, 4] => Ok(16),
        [_, 3, 4] => Ok(12),
        [_, 7] => Ok(7),
        _ => Err("(N, 4, 4), (N, 3, 4) or (N, 7)".into()),
    })?;
    Ok(Inner::Npy {
        rdr: BufReader::with_capacity(1 << 16, src),
        per,
        size,
        n,
        buf: Vec::new(),
    })
}

/// The rows of a 2-D `.npy` array of shape (N, `cols`), float64 or float32 (seed
/// files: one row of joint values a pose), read as a stream.
pub struct NpyRows {
    rdr: BufReader<Source>,
    size: usize,
    per: usize,
    n: u64,
    row: u64,
    buf: Vec<u8>,
    file: String,
}

impl NpyRows {
    /// Opens `path` and checks its header: shape (N, `cols`).
    pub fn open(path: &Path, cols: usize) -> Result<Self> {
        let f = File::open(path).map_err(|e| Error::io(path, e))?;
        let len = f.metadata().map_err(|e| Error::io(path, e))?.len();
        let file = path.display().to_string();
        let mut src: Source = Box::new(f);
        let (size, n, per) = npy_header(&mut src, Some(len), &file, &|shape| match shape {
            [_, c] if *c == cols as u64 => Ok(cols),
            _ => Err(format!("(N, {cols}): one row of {cols} values a pose")),
        })?;
        Ok(NpyRows {
            rdr: BufReader::with_capacity(1 << 16, src),
            size,
            per,
            n,
            row: 0,
            buf: vec![0; per * size],
            file,
        })
    }

    /// Rows in the array.
    pub fn rows(&self) -> u64 {
        self.n
    }

    /// Rows read so far.
    pub fn rows_read(&self) -> u64 {
        self.row
    }

    /// The next row, or `None` after the last.
    pub fn next_row(&mut self) -> Result<Option<Vec<f64>>> {
        if self.row >= self.n {
            return Ok(None);
        }
        self.rdr.read_exact(&mut self.buf).map_err(|e| {
            pose_err(
                &self.file,
                format!("reading the array at row {}: {e}", self.row + 1),
            )
        })?;
        self.row += 1;
        let size = self.size;
        Ok(Some(
            (0..self.per)
                .map(|j| npy_value(&self.buf, j * size, size))
                .collect(),
        ))
    }
}

/// The little-endian float64 (`size` 8) or float32 (`size` 4) at byte `o` of `buf`.
#[inline]
fn npy_value(buf: &[u8], o: usize, size: usize) -> f64 {
    if size == 8 {
        f64::from_le_bytes(buf[o..o + 8].try_into().expect("8"))
    } else {
        f32::from_le_bytes(buf[o..o + 4].try_into().expect("4")) as f64
    }
}

fn read_full(src: &mut Source, buf: &mut [u8]) -> std::io::Result<()> {
    src.read_exact(buf)
}

/// Reads a whole pose file (format by extension) into memory.
pub fn read_poses(path: &Path) -> Result<Vec<PoseRecord>> {
    let mut r = PoseReader::open(path)?;
    let rows = read_all(&mut r)?;
    if rows.is_empty() {
        return Err(pose_err(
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

fn values_to_pose(v: &[f64]) -> std::result::Result<DAffine3, String> {
    values_to_iso(v).map(DAffine3::from)
}

fn values_to_iso(v: &[f64]) -> std::result::Result<Iso, String> {
    match v.len() {
        7 => pose_from_quat(v.try_into().expect("7")),
        12 => pose_from_matrix(v.try_into().expect("12")),
        16 => {
            let last = [v[12], v[13], v[14], v[15]];
            if last != [0.0, 0.0, 0.0, 1.0] {
                return Err(format!("the last matrix row is {last:?}, not [0, 0, 0, 1]"));
            }
            pose_from_matrix(v[..12].try_into().expect("12"))
        }
        n => Err(format!("expected 7, 12 or 16 values, got {n}")),
    }
}
