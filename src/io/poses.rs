//! Target pose files (SPEC §3): CSV by column name, NumPy `.npy` (N×4×4, N×3×4 or N×7
//! `x y z qw qx qy qz`, float64 or float32, C order) and JSON lines.
//!
//! What aborts and what fails one row: a file that cannot be read, is empty, has no
//! usable columns, or whose array shape or type is wrong aborts the run. A bad value
//! in one row (not a number, a short row, NaN or infinity, a quaternion whose norm is
//! off 1 by more than 1e-3, a matrix that is not a rotation within 1e-4) fails that
//! row only: it is reported with its row and column and gets an `invalid` row in the
//! output, and the other rows are solved.

use crate::error::{Error, Result};
use crate::math::Iso;
use std::path::Path;

/// Largest accepted |‖q‖ − 1| of a quaternion (it is then normalised).
pub const QUAT_NORM_TOL: f64 = 1e-3;
/// Largest accepted deviation of a rotation matrix from orthonormal (it is then
/// re-orthonormalised).
pub const ROT_TOL: f64 = 1e-4;

/// One row of a pose file.
#[derive(Clone, Debug)]
pub struct PoseRecord {
    /// The `id` column, or the 0-based row number.
    pub id: String,
    /// The pose, or why this row is unusable (naming its row and column).
    pub pose: std::result::Result<Iso, String>,
}

const QUAT: [&str; 7] = ["x", "y", "z", "qw", "qx", "qy", "qz"];
const MAT: [&str; 12] = [
    "m00", "m01", "m02", "m03", "m10", "m11", "m12", "m13", "m20", "m21", "m22", "m23",
];

/// A pose from `x y z qw qx qy qz`.
pub fn pose_from_quat(v: &[f64; 7]) -> std::result::Result<Iso, String> {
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
pub fn pose_from_matrix(v: &[f64; 12]) -> std::result::Result<Iso, String> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(format!("column `{}`: {} is not finite", MAT[i], v[i]));
    }
    let rows = [
        [v[0], v[1], v[2], v[3]],
        [v[4], v[5], v[6], v[7]],
        [v[8], v[9], v[10], v[11]],
    ];
    let t = Iso::from_rows(&rows);
    let defect = t.rigidity_defect();
    if defect > ROT_TOL {
        return Err(if defect.is_finite() {
            format!("the rotation part is not a rotation (off orthonormal by {defect:.2e})")
        } else {
            "the rotation part is not a rotation (determinant ≤ 0)".into()
        });
    }
    Ok(t.orthonormalized())
}

fn pose_err(file: &str, message: impl Into<String>) -> Error {
    Error::Pose {
        file: file.into(),
        location: String::new(),
        message: message.into(),
    }
}

/// Reads a pose file, choosing the format by extension (`.csv`, `.npy`, `.jsonl` or `.ndjson`).
pub fn read_poses(path: &Path) -> Result<Vec<PoseRecord>> {
    let file = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let rows = match ext.as_str() {
        "csv" => parse_csv(&bytes, &file)?,
        "npy" => parse_npy(&bytes, &file)?,
        "jsonl" | "ndjson" => parse_jsonl(&bytes, &file)?,
        other => {
            return Err(pose_err(
                &file,
                format!("unknown pose format `.{other}` (expected .csv, .npy or .jsonl)"),
            ));
        }
    };
    if rows.is_empty() {
        return Err(pose_err(&file, "no poses in the file"));
    }
    Ok(rows)
}

/// Parses CSV text with a header; columns by name, in any order.
pub fn parse_csv(bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    let mut rdr = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let header = rdr
        .headers()
        .map_err(|e| pose_err(file, format!("cannot read the header: {e}")))?
        .clone();
    if header.is_empty() || (header.len() == 1 && header[0].is_empty()) {
        return Err(pose_err(file, "empty file (no header)"));
    }
    let find = |name: &str| header.iter().position(|h| h == name);
    let id_col = find("id");
    let quat: Option<Vec<usize>> = QUAT.iter().map(|c| find(c)).collect();
    let mat: Option<Vec<usize>> = MAT.iter().map(|c| find(c)).collect();
    let (cols, names): (Vec<usize>, &[&str]) = match (quat, mat) {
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
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let row = i + 1;
        let id_default = i.to_string();
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                out.push(PoseRecord {
                    id: id_default,
                    pose: Err(format!("row {row}: {e}")),
                });
                continue;
            }
        };
        let id = id_col
            .and_then(|c| rec.get(c))
            .filter(|s| !s.is_empty())
            .map(str::to_string)
            .unwrap_or(id_default);
        let mut vals = Vec::with_capacity(cols.len());
        let mut bad = None;
        for (k, &c) in cols.iter().enumerate() {
            match rec.get(c) {
                None => {
                    bad = Some(format!(
                        "row {row}: has {} fields, the header has {}; column `{}` is missing",
                        rec.len(),
                        header.len(),
                        names[k]
                    ));
                    break;
                }
                Some(s) => match s.parse::<f64>() {
                    Ok(v) => vals.push(v),
                    Err(_) => {
                        bad = Some(format!(
                            "row {row}, column `{}`: `{s}` is not a number",
                            names[k]
                        ));
                        break;
                    }
                },
            }
        }
        let pose = match bad {
            Some(m) => Err(m),
            None => values_to_pose(&vals).map_err(|m| format!("row {row}: {m}")),
        };
        out.push(PoseRecord { id, pose });
    }
    Ok(out)
}

fn values_to_pose(v: &[f64]) -> std::result::Result<Iso, String> {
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

/// Parses a NumPy `.npy` array of poses.
pub fn parse_npy(bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(pose_err(file, "not a .npy file (bad magic)"));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(pose_err(file, format!("unsupported .npy version {v}"))),
    };
    let header = bytes
        .get(start..start + hlen)
        .ok_or_else(|| pose_err(file, "truncated .npy header"))?;
    let header =
        std::str::from_utf8(header).map_err(|_| pose_err(file, "the .npy header is not text"))?;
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
                descr.split(',').next().unwrap_or("")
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
    let shape: Vec<usize> = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| pose_err(file, format!("bad shape {shape_s}")))
        })
        .collect::<Result<_>>()?;
    let per = match shape.as_slice() {
        [_, 4, 4] => 16,
        [_, 3, 4] => 12,
        [_, 7] => 7,
        other => {
            return Err(pose_err(
                file,
                format!("shape {other:?}: expected (N, 4, 4), (N, 3, 4) or (N, 7)"),
            ));
        }
    };
    let n = shape[0];
    let data = &bytes[start + hlen..];
    if data.len() < n * per * size {
        return Err(pose_err(
            file,
            format!(
                "truncated: {} bytes of data for shape {shape:?}",
                data.len()
            ),
        ));
    }
    let value = |i: usize| -> f64 {
        let b = &data[i * size..(i + 1) * size];
        if size == 8 {
            f64::from_le_bytes(b.try_into().expect("8"))
        } else {
            f32::from_le_bytes(b.try_into().expect("4")) as f64
        }
    };
    Ok((0..n)
        .map(|r| {
            let v: Vec<f64> = (0..per).map(|k| value(r * per + k)).collect();
            PoseRecord {
                id: r.to_string(),
                pose: values_to_pose(&v).map_err(|m| format!("row {}: {m}", r + 1)),
            }
        })
        .collect())
}

/// Parses JSON lines: one object per line with the CSV's keys (`x … qz` or
/// `m00 … m23`, optional `id`) or a `matrix` of 3 or 4 rows of 4.
pub fn parse_jsonl(bytes: &[u8], file: &str) -> Result<Vec<PoseRecord>> {
    let text = std::str::from_utf8(bytes).map_err(|_| pose_err(file, "not UTF-8 text"))?;
    let mut out = Vec::new();
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let row = i + 1;
        let idx = out.len();
        let v: serde_json::Value = match serde_json::from_str(line) {
            Ok(v) => v,
            Err(e) => {
                out.push(PoseRecord {
                    id: idx.to_string(),
                    pose: Err(format!("line {row}: not valid JSON: {e}")),
                });
                continue;
            }
        };
        let id = match v.get("id") {
            Some(serde_json::Value::String(s)) => s.clone(),
            Some(serde_json::Value::Number(n)) => n.to_string(),
            _ => idx.to_string(),
        };
        let num = |key: &str| -> std::result::Result<f64, String> {
            match v.get(key) {
                Some(x) => x
                    .as_f64()
                    .ok_or_else(|| format!("line {row}, key `{key}`: not a number")),
                None => Err(format!("line {row}: key `{key}` is missing")),
            }
        };
        let pose = if let Some(m) = v.get("matrix") {
            let rows = m.as_array().map(|r| {
                r.iter()
                    .map(|x| {
                        x.as_array()
                            .map(|c| c.iter().map(|y| y.as_f64()).collect::<Option<Vec<f64>>>())
                    })
                    .collect::<Option<Option<Vec<Vec<f64>>>>>()
            });
            match rows.flatten().flatten() {
                Some(rs) if (rs.len() == 3 || rs.len() == 4) && rs.iter().all(|r| r.len() == 4) => {
                    values_to_pose(&rs.concat()).map_err(|e| format!("line {row}: {e}"))
                }
                _ => Err(format!(
                    "line {row}, key `matrix`: expected 3 or 4 rows of 4 numbers"
                )),
            }
        } else if v.get("qw").is_some() {
            QUAT.iter()
                .map(|k| num(k))
                .collect::<std::result::Result<Vec<f64>, _>>()
                .and_then(|vals| values_to_pose(&vals).map_err(|e| format!("line {row}: {e}")))
        } else {
            MAT.iter()
                .map(|k| num(k))
                .collect::<std::result::Result<Vec<f64>, _>>()
                .and_then(|vals| values_to_pose(&vals).map_err(|e| format!("line {row}: {e}")))
        };
        out.push(PoseRecord { id, pose });
    }
    Ok(out)
}
