//! NumPy `.npy` pose files (N×4×4, N×3×4 or N×7 `x y z qw qx qy qz`, float64 or
//! float32, little-endian, C order), and 2-D arrays of joint values (seed files).

use super::{PoseRecord, Source, target_from_row};
use crate::error::{Error, Result};
use crate::text::clip;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

/// Longest accepted `.npy` header, bytes.
pub const MAX_NPY_HEADER: usize = 1 << 16;

/// A `.npy` pose stream after its header.
pub(super) struct NpyPoses {
    rdr: BufReader<Source>,
    per: usize,
    size: usize,
    pub(super) n: u64,
    buf: Vec<u8>,
}

impl NpyPoses {
    /// Reads the header of `src` (`len`: its length where known; `file` names it).
    pub(super) fn open(mut src: Source, len: Option<u64>, file: &str) -> Result<NpyPoses> {
        let (size, n, per) = npy_header(&mut src, len, file, &|shape| match shape {
            [_, 4, 4] => Ok(16),
            [_, 3, 4] => Ok(12),
            [_, 7] => Ok(7),
            _ => Err("(N, 4, 4), (N, 3, 4) or (N, 7)".into()),
        })?;
        Ok(NpyPoses {
            rdr: BufReader::with_capacity(1 << 16, src),
            per,
            size,
            n,
            buf: Vec::new(),
        })
    }

    /// Reads up to `max` poses after the `done` already read into `out`; returns how
    /// many.
    pub(super) fn read(
        &mut self,
        done: u64,
        max: usize,
        out: &mut Vec<PoseRecord>,
        file: &str,
    ) -> Result<usize> {
        if done >= self.n {
            return Ok(0);
        }
        let (per, size) = (self.per, self.size);
        let k = ((self.n - done) as usize).min(max);
        self.buf.resize(k * per * size, 0);
        self.rdr.read_exact(&mut self.buf).map_err(|e| {
            crate::Error::file(file, format!("reading the array at row {}: {e}", done + 1))
        })?;
        let mut v = vec![0.0; per];
        for r in 0..k {
            for (j, x) in v.iter_mut().enumerate() {
                *x = npy_value(&self.buf, (r * per + j) * size, size);
            }
            let row = done + r as u64 + 1;
            out.push(PoseRecord {
                id: (row - 1).to_string(),
                pose: target_from_row(&v).map_err(|m| format!("row {row}: {m}")),
                seed: None,
                path: None,
            });
        }
        Ok(k)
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
    let (header, header_bytes) = header_text(src, file)?;
    let (size, shape) = dtype_and_shape(&header, file)?;
    let per = per_row(&shape).map_err(|expected| {
        crate::Error::file(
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
        .ok_or_else(|| crate::Error::file(file, format!("shape {shape:?} is too large")))?;
    if let Some(len) = len {
        let have = len.saturating_sub(header_bytes);
        if have < data {
            return Err(crate::Error::file(
                file,
                format!("truncated: {have} bytes of data for shape {shape:?} ({data} needed)"),
            ));
        }
        if have > data {
            return Err(crate::Error::file(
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

/// The header's text (its dict), and how many bytes the magic, version, length
/// and header take, checked: the magic, a known version, at most
/// [`MAX_NPY_HEADER`] bytes of text.
fn header_text(src: &mut Source, file: &str) -> Result<(String, u64)> {
    let mut pre = [0u8; 10];
    read_full(src, &mut pre)
        .map_err(|_| crate::Error::file(file, "not a .npy file (too short)"))?;
    if &pre[..6] != b"\x93NUMPY" {
        return Err(crate::Error::file(file, "not a .npy file (bad magic)"));
    }
    let (hlen, start) = match pre[6] {
        1 => (u16::from_le_bytes([pre[8], pre[9]]) as usize, 10usize),
        2 | 3 => {
            let mut more = [0u8; 2];
            read_full(src, &mut more)
                .map_err(|_| crate::Error::file(file, "truncated .npy header"))?;
            (
                u32::from_le_bytes([pre[8], pre[9], more[0], more[1]]) as usize,
                12,
            )
        }
        v => {
            return Err(crate::Error::file(
                file,
                format!("unsupported .npy version {v}"),
            ));
        }
    };
    if hlen > MAX_NPY_HEADER {
        return Err(crate::Error::file(
            file,
            format!("the .npy header is {hlen} bytes, more than the {MAX_NPY_HEADER} accepted"),
        ));
    }
    let mut hbytes = vec![0u8; hlen];
    read_full(src, &mut hbytes).map_err(|_| crate::Error::file(file, "truncated .npy header"))?;
    let header = String::from_utf8(hbytes)
        .map_err(|_| crate::Error::file(file, "the .npy header is not text"))?;
    Ok((header, (start + hlen) as u64))
}

/// The element size (8 for `<f8`, 4 for `<f4`) and the shape of a header's dict;
/// Fortran order is refused.
fn dtype_and_shape(header: &str, file: &str) -> Result<(usize, Vec<u64>)> {
    let field = |key: &str| crate::io::npz::header_field(header, key);
    let descr =
        field("descr").ok_or_else(|| crate::Error::file(file, "the .npy header has no descr"))?;
    let size = if descr.starts_with("'<f8'") {
        8
    } else if descr.starts_with("'<f4'") {
        4
    } else {
        return Err(crate::Error::file(
            file,
            format!(
                "unsupported dtype {} (need little-endian float64 or float32)",
                clip(descr.split(',').next().unwrap_or(""), 20)
            ),
        ));
    };
    if field("fortran_order").is_some_and(|f| f.starts_with("True")) {
        return Err(crate::Error::file(
            file,
            "Fortran-order arrays are not supported (save with C order)",
        ));
    }
    let shape_s =
        field("shape").ok_or_else(|| crate::Error::file(file, "the .npy header has no shape"))?;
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
                .map_err(|_| crate::Error::file(file, format!("bad shape {}", clip(shape_s, 40))))
        })
        .collect::<Result<_>>()?;
    Ok((size, shape))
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
        Self::from_reader(Box::new(f), Some(len), &path.display().to_string(), cols)
    }

    /// The rows of the array in `src` (`len`: its length where known; `file` names
    /// it in messages).
    pub fn from_reader(mut src: Source, len: Option<u64>, file: &str, cols: usize) -> Result<Self> {
        let file = file.to_string();
        let (size, n, per) = npy_header(&mut src, len, &file, &|shape| match shape {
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
            crate::Error::file(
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
