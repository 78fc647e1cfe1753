//! `.npz` archives that `numpy.load` reads: a zip of `.npy` arrays (format 1.0,
//! little-endian, C order), stored uncompressed (zip64 where an array is large).

use std::io::{Seek, Write};

/// The values of one array.
#[derive(Clone, Copy, Debug)]
pub enum Array<'a> {
    /// `<f8`.
    F64(&'a [f64]),
    /// `<i8`.
    I64(&'a [i64]),
    /// `|b1`.
    Bool(&'a [bool]),
    /// A 0-d unicode string, `<U{n}`.
    Text(&'a str),
}

impl Array<'_> {
    fn descr(&self) -> String {
        match self {
            Array::F64(_) => "<f8".into(),
            Array::I64(_) => "<i8".into(),
            Array::Bool(_) => "|b1".into(),
            Array::Text(s) => format!("<U{}", s.chars().count().max(1)),
        }
    }

    fn len(&self) -> usize {
        match self {
            Array::F64(v) => v.len(),
            Array::I64(v) => v.len(),
            Array::Bool(v) => v.len(),
            Array::Text(_) => 1,
        }
    }
}

/// The `.npy` header of an array of `shape` with type `descr`, padded with spaces
/// and a newline to a multiple of 64 bytes.
fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape {
        [] => "()".to_string(),
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    while (10 + dict.len() + 1) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes an `.npz` archive array by array.
pub struct NpzWriter<W: Write + Seek> {
    zip: zip::ZipWriter<W>,
}

impl<W: Write + Seek> NpzWriter<W> {
    /// An empty archive on `w`.
    pub fn new(w: W) -> Self {
        NpzWriter {
            zip: zip::ZipWriter::new(w),
        }
    }

    /// Adds array `name` (`name.npy` in the archive) of `shape` (its product the
    /// number of values; `[]` for a 0-d text).
    pub fn add(&mut self, name: &str, shape: &[usize], data: Array) -> std::io::Result<()> {
        let count: usize = shape.iter().product();
        if count != data.len() {
            return Err(std::io::Error::other(format!(
                "array {name}: shape {shape:?} holds {count} values, given {}",
                data.len()
            )));
        }
        let head = header(&data.descr(), shape);
        let bytes = head.len() as u64
            + match data {
                Array::F64(v) => 8 * v.len() as u64,
                Array::I64(v) => 8 * v.len() as u64,
                Array::Bool(v) => v.len() as u64,
                Array::Text(s) => 4 * s.chars().count().max(1) as u64,
            };
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored)
            .large_file(bytes >= u32::MAX as u64);
        self.zip
            .start_file(format!("{name}.npy"), opts)
            .map_err(std::io::Error::other)?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, &mut self.zip);
        out.write_all(&head)?;
        match data {
            Array::F64(v) => v.iter().try_for_each(|x| out.write_all(&x.to_le_bytes()))?,
            Array::I64(v) => v.iter().try_for_each(|x| out.write_all(&x.to_le_bytes()))?,
            Array::Bool(v) => v.iter().try_for_each(|&x| out.write_all(&[x as u8]))?,
            Array::Text(s) => {
                let chars: Vec<char> = if s.is_empty() {
                    vec!['\0']
                } else {
                    s.chars().collect()
                };
                chars
                    .iter()
                    .try_for_each(|&c| out.write_all(&(c as u32).to_le_bytes()))?
            }
        }
        out.flush()
    }

    /// Finishes the archive (its central directory) and returns the writer.
    pub fn finish(self) -> std::io::Result<W> {
        self.zip.finish().map_err(std::io::Error::other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_64_byte_aligned_and_name_the_shape() {
        for shape in [&[][..], &[3][..], &[2, 5][..], &[4, 50, 7][..]] {
            let h = header("<f8", shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
            assert_eq!(*h.last().unwrap(), b'\n');
        }
        let h = String::from_utf8(header("|b1", &[2, 5])[10..].to_vec()).unwrap();
        assert!(h.starts_with("{'descr': '|b1', 'fortran_order': False, 'shape': (2, 5), }"));
        let h = String::from_utf8(header("<i8", &[7])[10..].to_vec()).unwrap();
        assert!(h.contains("'shape': (7,)"), "{h}");
    }

    #[test]
    fn an_archive_lists_its_arrays_and_refuses_a_wrong_shape() {
        let mut w = NpzWriter::new(std::io::Cursor::new(Vec::new()));
        w.add("a", &[2, 2], Array::F64(&[1.0, 2.0, 3.0, 4.0]))
            .unwrap();
        w.add("flags", &[3], Array::Bool(&[true, false, true]))
            .unwrap();
        w.add("meta", &[], Array::Text("{\"robot\": \"ur5\"}"))
            .unwrap();
        assert!(w.add("bad", &[3], Array::F64(&[1.0])).is_err());
        let bytes = w.finish().unwrap().into_inner();
        // The local file headers name each member; the data are stored as written.
        let text = String::from_utf8_lossy(&bytes);
        for name in ["a.npy", "flags.npy", "meta.npy"] {
            assert!(text.contains(name), "{name} missing");
        }
        let at = bytes
            .windows(8)
            .position(|w| w == 1.0f64.to_le_bytes())
            .unwrap();
        assert_eq!(&bytes[at + 8..at + 16], &2.0f64.to_le_bytes());
    }
}
