//! `.npz` archives that `numpy.load` reads: a zip of `.npy` arrays (format 1.0,
//! little-endian, C order), stored uncompressed (zip64 where an array is large);
//! and read back ([`read_npz`]): the arrays `numpy.savez` writes of the same types.

use std::io::{Read, Seek, Write};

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
    zip: zip::ZipWriter<Quiet<W>>,
}

/// A writer that, after its first error, takes every write and seek without doing
/// it (keeping the position they would have led to): the zip crate's writer,
/// dropped unfinished after an error (a full disk), finalizes the archive again
/// and prints to standard error when that fails; the first error has been
/// returned, and the partial file is left to be replaced.
struct Quiet<W> {
    inner: W,
    failed: bool,
    /// The position, and the end of what was written (or would have been).
    pos: u64,
    end: u64,
}

impl<W> Quiet<W> {
    fn moved(&mut self, pos: u64) -> u64 {
        self.pos = pos;
        self.end = self.end.max(pos);
        pos
    }
}

impl<W: Write> Write for Quiet<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.failed {
            self.moved(self.pos + buf.len() as u64);
            return Ok(buf.len());
        }
        let n = self.inner.write(buf).inspect_err(|_| self.failed = true)?;
        self.moved(self.pos + n as u64);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if self.failed {
            return Ok(());
        }
        self.inner.flush().inspect_err(|_| self.failed = true)
    }
}

impl<W: Seek> Seek for Quiet<W> {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        use std::io::SeekFrom;
        if self.failed {
            let at = match to {
                SeekFrom::Start(n) => n as i128,
                SeekFrom::Current(d) => self.pos as i128 + d as i128,
                SeekFrom::End(d) => self.end as i128 + d as i128,
            };
            return Ok(self.moved(at.clamp(0, u64::MAX as i128) as u64));
        }
        let at = self.inner.seek(to).inspect_err(|_| self.failed = true)?;
        Ok(self.moved(at))
    }
}

impl<W: Write + Seek> NpzWriter<W> {
    /// An empty archive on `w`.
    pub fn new(w: W) -> Self {
        NpzWriter {
            zip: zip::ZipWriter::new(Quiet {
                inner: w,
                failed: false,
                pos: 0,
                end: 0,
            }),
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
        let q = self.zip.finish().map_err(std::io::Error::other)?;
        if q.failed {
            return Err(std::io::Error::other(
                "the archive could not be written whole",
            ));
        }
        Ok(q.inner)
    }
}

/// One array read back from an archive: its shape and its values.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `<f8`.
    F64(Vec<f64>),
    /// `<i8`.
    I64(Vec<i64>),
    /// `|b1`.
    Bool(Vec<bool>),
    /// A 0-d unicode string, `<U{n}` (trailing NULs dropped).
    Text(String),
}

/// The arrays of an archive, by name (without `.npy`), with their shapes.
pub type Arrays = std::collections::BTreeMap<String, (Vec<usize>, Values)>;

/// [`read_npz`] as the library's error ([`crate::Error::file`], naming the file
/// once).
pub fn read_npz_file(bytes: &[u8], file: &str) -> crate::Result<Arrays> {
    read_npz(bytes, file).map_err(|m| {
        let m = m
            .strip_prefix(&format!("{file}: "))
            .map_or(m.clone(), str::to_string);
        crate::Error::file(file, m)
    })
}

/// Reads every array of the `.npz` archive `bytes` (`file` names it in errors):
/// uncompressed members (`numpy.savez`, and [`NpzWriter`]) of `<f8`, `<i8`, `|b1`
/// or a 0-d `<U{n}`, C order. A member that is compressed, of another type, in
/// Fortran order, with a malformed header, or whose data do not match its shape,
/// is an error naming the file and the member.
pub fn read_npz(bytes: &[u8], file: &str) -> std::result::Result<Arrays, String> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| format!("{file}: not an .npz archive ({e})"))?;
    let mut out = Arrays::new();
    for k in 0..zip.len() {
        let mut m = zip
            .by_index(k)
            .map_err(|e| format!("{file}: member {k}: {e}"))?;
        let name = m
            .name()
            .map_err(|e| format!("{file}: member {k}: {e}"))?
            .to_string();
        let at = |msg: String| format!("{file}: {name}: {msg}");
        let Some(array) = name.strip_suffix(".npy") else {
            return Err(at("not an .npy member".into()));
        };
        if m.compression() != zip::CompressionMethod::Stored {
            return Err(at(format!(
                "compressed ({:?}): save with numpy.savez, not savez_compressed",
                m.compression()
            )));
        }
        let size = m.size();
        if size > bytes.len() as u64 {
            return Err(at(format!("claims {size} bytes, more than the archive's")));
        }
        let mut data = Vec::with_capacity(size as usize);
        m.read_to_end(&mut data).map_err(|e| at(e.to_string()))?;
        let (shape, values) = parse_npy(&data).map_err(at)?;
        out.insert(array.to_string(), (shape, values));
    }
    Ok(out)
}

/// The text after `'key':` in an `.npy` header's dict (from the value on).
pub(crate) fn header_field<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let i = header.find(&format!("'{key}'"))?;
    Some(
        header[i + key.len() + 2..]
            .trim_start()
            .trim_start_matches(':')
            .trim_start(),
    )
}

/// An `.npy` member's shape and values.
fn parse_npy(data: &[u8]) -> std::result::Result<(Vec<usize>, Values), String> {
    if data.len() < 10 {
        return Err("not an .npy array (too short)".into());
    }
    if &data[..6] != b"\x93NUMPY" {
        return Err("not an .npy array (bad magic)".into());
    }
    let (len, start) = match data[6] {
        1 => (u16::from_le_bytes([data[8], data[9]]) as usize, 10usize),
        2 | 3 if data.len() >= 12 => (
            u32::from_le_bytes([data[8], data[9], data[10], data[11]]) as usize,
            12,
        ),
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let head = data
        .get(start..start.saturating_add(len))
        .ok_or("truncated .npy header")?;
    let head = std::str::from_utf8(head).map_err(|_| "the .npy header is not text")?;
    let field = |key: &str| header_field(head, key);
    let descr = field("descr").ok_or("the .npy header has no descr")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .ok_or("the .npy header's descr is not a string")?;
    if field("fortran_order").is_none_or(|f| !f.starts_with("False")) {
        return Err("not in C order (fortran_order must be False)".into());
    }
    let dims = field("shape").ok_or("the .npy header has no shape")?;
    let dims = dims
        .strip_prefix('(')
        .and_then(|d| d.split(')').next())
        .ok_or("the .npy header's shape is not a tuple")?;
    let shape: Vec<usize> = dims
        .split(',')
        .map(str::trim)
        .filter(|d| !d.is_empty())
        .map(|d| {
            d.parse::<usize>()
                .map_err(|_| format!("shape ({dims}): `{d}` is no size"))
        })
        .collect::<std::result::Result<_, _>>()?;
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| format!("shape {shape:?} is too large"))?;
    let body = &data[start + len..];
    let size = match descr {
        "<f8" | "<i8" => 8,
        "|b1" => 1,
        d if d.starts_with("<U") => {
            let n: usize = d[2..].parse().map_err(|_| format!("dtype {d}"))?;
            if !shape.is_empty() {
                return Err(format!(
                    "a text of shape {shape:?}: only 0-d texts are read"
                ));
            }
            n.checked_mul(4)
                .ok_or_else(|| format!("dtype {d} is too large"))?
        }
        d => return Err(format!("dtype {d}: expected <f8, <i8, |b1 or a 0-d <U")),
    };
    let need = count
        .checked_mul(size)
        .ok_or_else(|| format!("shape {shape:?} is too large"))?;
    if body.len() != need {
        return Err(format!(
            "{} bytes of data for shape {shape:?} of {descr} ({need} needed)",
            body.len()
        ));
    }
    Ok((shape, decode(descr, body)?))
}

/// The values of `body`, of a checked size, as `descr` (one `parse_npy` reads).
fn decode(descr: &str, body: &[u8]) -> std::result::Result<Values, String> {
    let words = |w: usize| body.chunks_exact(w);
    Ok(match descr {
        "<f8" => Values::F64(
            words(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
        ),
        "<i8" => Values::I64(
            words(8)
                .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
        ),
        "|b1" => Values::Bool(
            body.iter()
                .map(|&b| match b {
                    0 => Ok(false),
                    1 => Ok(true),
                    v => Err(format!("a bool of value {v}")),
                })
                .collect::<std::result::Result<_, _>>()?,
        ),
        _ => Values::Text(
            words(4)
                .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
                .map(|u| char::from_u32(u).ok_or_else(|| format!("a text with code {u:#x}")))
                .collect::<std::result::Result<String, _>>()?
                .trim_end_matches('\0')
                .to_string(),
        ),
    })
}

#[cfg(test)]
mod tests {
    /// A disk that fills after `room` bytes, counting the writes it is asked for
    /// after that.
    struct Full {
        data: std::io::Cursor<Vec<u8>>,
        room: usize,
        after: usize,
    }

    impl std::io::Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.data.get_ref().len() + buf.len() > self.room {
                self.after += 1;
                return Err(std::io::Error::from_raw_os_error(28));
            }
            self.data.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl std::io::Seek for Full {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.data.seek(pos)
        }
    }

    #[test]
    fn a_full_disk_is_one_error_and_nothing_is_written_after_it() {
        let mut disk = Full {
            data: std::io::Cursor::new(Vec::new()),
            room: 3000,
            after: 0,
        };
        let big = vec![1.0f64; 1000];
        {
            let mut w = NpzWriter::new(&mut disk);
            assert!(w.add("a", &[1000], Array::F64(&big)).is_err());
            // Dropped unfinished: no finalizing write reaches the disk.
        }
        assert_eq!(disk.after, 1, "writes after the failure");
        // Room for the array but not the central directory after it.
        let mut whole = NpzWriter::new(std::io::Cursor::new(Vec::new()));
        whole.add("a", &[1000], Array::F64(&big)).unwrap();
        let size = whole.finish().unwrap().into_inner().len();
        let mut w = NpzWriter::new(Full {
            data: std::io::Cursor::new(Vec::new()),
            room: size - 20,
            after: 0,
        });
        w.add("a", &[1000], Array::F64(&big)).unwrap();
        assert!(w.finish().is_err(), "the central directory did not fit");
    }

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

    fn archive(f: impl Fn(&mut NpzWriter<std::io::Cursor<Vec<u8>>>)) -> Vec<u8> {
        let mut w = NpzWriter::new(std::io::Cursor::new(Vec::new()));
        f(&mut w);
        w.finish().unwrap().into_inner()
    }

    #[test]
    fn what_is_written_reads_back_and_damage_is_named() {
        let bytes = archive(|w| {
            w.add(
                "a",
                &[2, 3],
                Array::F64(&[1.0, -2.5, 3.0, f64::NAN, 0.0, 1e300]),
            )
            .unwrap();
            w.add("n", &[3], Array::I64(&[7, -1, i64::MAX])).unwrap();
            w.add("b", &[1, 2], Array::Bool(&[true, false])).unwrap();
            w.add("meta", &[], Array::Text("{\"robot\": \"ur5\", \"µ\": 1}"))
                .unwrap();
            w.add("empty", &[0, 4], Array::F64(&[])).unwrap();
        });
        let got = read_npz(&bytes, "m.npz").unwrap();
        let Values::F64(a) = &got["a"].1 else {
            panic!()
        };
        assert_eq!(got["a"].0, vec![2, 3]);
        assert!(a[3].is_nan() && a[5] == 1e300 && a[1] == -2.5);
        assert_eq!(got["n"], (vec![3], Values::I64(vec![7, -1, i64::MAX])));
        assert_eq!(got["b"], (vec![1, 2], Values::Bool(vec![true, false])));
        assert_eq!(
            got["meta"],
            (
                vec![],
                Values::Text("{\"robot\": \"ur5\", \"µ\": 1}".into())
            )
        );
        assert_eq!(got["empty"], (vec![0, 4], Values::F64(vec![])));
        // Not a zip; truncated; a damaged member (its checksum fails), named.
        assert!(
            read_npz(b"PK\x03\x04 nonsense", "m.npz")
                .unwrap_err()
                .contains("m.npz")
        );
        assert!(read_npz(&bytes[..bytes.len() / 2], "m.npz").is_err());
        let mut bad = bytes.clone();
        let at = bad.windows(6).position(|w| w == b"(2, 3)").unwrap();
        bad[at..at + 6].copy_from_slice(b"(2, 4)");
        assert!(
            read_npz(&bad, "m.npz")
                .unwrap_err()
                .contains("m.npz: a.npy")
        );
        // Members whose header and data disagree, or that are not read.
        let npy = |descr: &str, shape: &[usize], data: &[u8]| {
            let mut v = header(descr, shape);
            v.extend_from_slice(data);
            v
        };
        let six = [0u8; 48];
        assert!(parse_npy(&npy("<f8", &[2, 3], &six)).is_ok());
        for (member, want) in [
            (
                npy("<f8", &[2, 4], &six),
                "48 bytes of data for shape [2, 4]",
            ),
            (npy("<f8", &[5], &six), "(40 needed)"),
            (npy(">f8", &[6], &six), "dtype >f8"),
            (npy("<f4", &[12], &six), "dtype <f4"),
            (npy("|b1", &[2], &[0, 2]), "a bool of value 2"),
            (npy("<U2", &[3], &[0; 24]), "only 0-d texts"),
            (npy("<f8", &[usize::MAX, 2], &[]), "too large"),
            (b"\x93NUMPY\x09\x00\x00\x00".to_vec(), "version 9"),
            (b"\x93NUMPY".to_vec(), "too short"),
            (b"not numpy at all".to_vec(), "bad magic"),
        ] {
            let e = parse_npy(&member).unwrap_err();
            assert!(e.contains(want), "{want}: {e}");
        }
        let mut fortran = npy("<f8", &[6], &six);
        let at = fortran.windows(5).position(|w| w == b"False").unwrap();
        fortran[at..at + 5].copy_from_slice(b"True ");
        assert!(parse_npy(&fortran).unwrap_err().contains("C order"));
    }

    #[test]
    fn numpy_s_own_archives_read_and_a_compressed_one_is_refused() {
        // Written by numpy 2.4.6: np.savez(a=arange(6).reshape(2, 3) / 4, n=[3, -4]
        // (int64), b=[[True], [False]], meta='{"robot": "panda"}'), and
        // np.savez_compressed(a=zeros(3)).
        let got = read_npz(
            include_bytes!("testdata/numpy_savez.npz"),
            "numpy_savez.npz",
        )
        .unwrap();
        let quarter: Vec<f64> = (0..6).map(|k| k as f64 / 4.0).collect();
        assert_eq!(got["a"], (vec![2, 3], Values::F64(quarter)));
        assert_eq!(got["n"], (vec![2], Values::I64(vec![3, -4])));
        assert_eq!(got["b"], (vec![2, 1], Values::Bool(vec![true, false])));
        assert_eq!(
            got["meta"],
            (vec![], Values::Text("{\"robot\": \"panda\"}".into()))
        );
        let e = read_npz(include_bytes!("testdata/numpy_compressed.npz"), "c.npz").unwrap_err();
        assert!(
            e.contains("c.npz: a.npy: compressed") && e.contains("numpy.savez"),
            "{e}"
        );
    }

    proptest::proptest! {
        #[test]
        fn any_written_arrays_read_back(
            f in proptest::collection::vec(proptest::num::f64::ANY, 0..40),
            n in proptest::collection::vec(proptest::num::i64::ANY, 0..20),
            b in proptest::collection::vec(proptest::bool::ANY, 0..20),
            t in ".{0,30}",
        ) {
            let bytes = archive(|w| {
                w.add("f", &[f.len()], Array::F64(&f)).unwrap();
                w.add("n", &[n.len(), 1], Array::I64(&n)).unwrap();
                w.add("b", &[b.len()], Array::Bool(&b)).unwrap();
                w.add("t", &[], Array::Text(&t)).unwrap();
            });
            let got = read_npz(&bytes, "p.npz").unwrap();
            let Values::F64(g) = &got["f"].1 else { panic!() };
            proptest::prop_assert_eq!(g.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                f.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            proptest::prop_assert_eq!(&got["n"], &(vec![n.len(), 1], Values::I64(n.clone())));
            proptest::prop_assert_eq!(&got["b"], &(vec![b.len()], Values::Bool(b.clone())));
            let want = t.trim_end_matches('\0').to_string();
            proptest::prop_assert_eq!(&got["t"], &(vec![], Values::Text(want)));
        }

        #[test]
        fn any_bytes_are_read_or_refused_without_a_panic(
            bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..400),
        ) {
            let _ = read_npz(&bytes, "x.npz");
        }
    }
}
