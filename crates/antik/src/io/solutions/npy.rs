//! `.npy` solution rows (float64, one row a solution): the header, its row count
//! patched after every batch, rows written and read back by a resume.

use super::rows::{EMPTY, RowKey, Rows, Scan, ScanError, check_q};
use super::sink::Sink;
use super::{Layout, SolutionRow};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};

/// Width of the row count in an `.npy` header, so it can be patched in place.
pub(super) const NPY_COUNT_WIDTH: usize = 20;

pub(super) fn npy_header(rows: u64, cols: usize) -> Vec<u8> {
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

/// `.npy` rows, float64: solution, converged, pos_err, rot_err, iterations, the
/// joints (NaN for an invalid row).
pub(super) fn write_npy(
    file: &mut BufWriter<File>,
    rows: &[SolutionRow<'_>],
    layout: Layout,
) -> std::io::Result<()> {
    for r in rows {
        let head = [
            r.solution as f64,
            r.converged as u8 as f64,
            r.pos_err,
            r.rot_err,
            r.iterations as f64,
        ];
        for v in head {
            file.write_all(&v.to_le_bytes())?;
        }
        if layout.clearance {
            let c = r.clearance.map_or(f64::NAN, |c| c.distance);
            file.write_all(&c.to_le_bytes())?;
        }
        if layout.branches {
            let code = r
                .branch
                .and_then(|b| b.label.code())
                .map_or(f64::NAN, f64::from);
            let sigma = r.branch.map_or(f64::NAN, |b| b.sigma_min);
            file.write_all(&code.to_le_bytes())?;
            file.write_all(&sigma.to_le_bytes())?;
        }
        if r.q.is_empty() {
            for _ in 0..layout.joints {
                file.write_all(&f64::NAN.to_le_bytes())?;
            }
        } else {
            for v in r.q {
                file.write_all(&v.to_le_bytes())?;
            }
        }
    }
    Ok(())
}

/// Rewrites an `.npy` sink's header with its current row count, then returns to the end.
pub(super) fn patch_npy(sink: &mut Sink, cols: usize) -> std::io::Result<()> {
    if let Sink::Npy { file, rows } = sink {
        file.flush()?;
        let f = file.get_mut();
        f.seek(SeekFrom::Start(0))?;
        f.write_all(&npy_header(*rows, cols))?;
        f.seek(SeekFrom::End(0))?;
    }
    Ok(())
}

/// An `.npy` partial: the header this layout writes (but for its row count), then
/// whole rows.
pub(super) fn scan_npy(
    mut rows: Rows,
    file: &mut File,
    len: u64,
    limits: &[[f64; 2]],
) -> std::result::Result<Scan, ScanError> {
    let cols = rows.layout.npy_cols();
    let expect = npy_header(0, cols);
    let h = expect.len() as u64;
    let mut f = BufReader::new(file);
    let mut head = vec![0u8; h as usize];
    if len < h || f.read_exact(&mut head).is_err() {
        return Ok(EMPTY);
    }
    let shape = b"'shape': (";
    let at = expect
        .windows(shape.len())
        .position(|w| w == shape)
        .map_or(0, |i| i + shape.len());
    let counted = at + NPY_COUNT_WIDTH;
    if head[..at] != expect[..at] || head[counted..] != expect[counted..] {
        return Err(ScanError::Bad(
            "its .npy header is not this run's (other columns)".into(),
        ));
    }
    let mut buf = vec![0u8; cols * 8];
    let n = (len - h) / buf.len() as u64;
    for r in 0..n {
        f.read_exact(&mut buf)?;
        let v: Vec<f64> = buf
            .chunks(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8")))
            .collect();
        let key = npy_row(&v, limits, rows.layout.extra())
            .map_err(|why| ScanError::Bad(format!("row {}: {why}", r + 1)))?;
        rows.push(key, h + (r + 1) * buf.len() as u64, r + 1)?;
    }
    Ok(rows.kept(h))
}

pub(super) fn npy_row(
    v: &[f64],
    limits: &[[f64; 2]],
    extra: usize,
) -> std::result::Result<RowKey, String> {
    let index = |x: f64| x >= 0.0 && x.fract() == 0.0 && x < 1e15;
    if !index(v[0]) {
        return Err(format!("solution {} is not an index", crate::io::num(v[0])));
    }
    if v[1] != 0.0 && v[1] != 1.0 {
        return Err(format!("converged {} is not 0 or 1", crate::io::num(v[1])));
    }
    if !index(v[4]) {
        return Err(format!(
            "iterations {} is not a count",
            crate::io::num(v[4])
        ));
    }
    let q = &v[5 + extra..];
    if !q.iter().all(|x| x.is_nan()) {
        check_q(q, limits)?;
    } else if v[1] == 1.0 {
        return Err("a converged row without joint values".into());
    }
    Ok(RowKey {
        id: None,
        solution: v[0] as usize,
    })
}
