//! A placement (`antik place`'s `.npz`) as the page draws it.

use super::Frame;
use crate::error::{Error, Result};
use crate::io::npz::{Arrays, Values};
use glam::DAffine3;

/// A placement read back: the best score over yaw and height at each floor
/// cell, the candidates, and the tasks' solutions at the best base.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaceLayer {
    /// The cells' x (metres).
    pub x: Vec<f64>,
    /// The cells' y.
    pub y: Vec<f64>,
    /// Per cell (`x` major), the best estimate of the share of tasks reached
    /// over yaw and height; NaN where every base there is blocked.
    pub estimate: Vec<f64>,
    /// The candidates confirmed, best first: `x, y, yaw, z` and the share of
    /// tasks reached.
    pub confirmed: Vec<([f64; 4], f64)>,
    /// The mount: the arm's base in the mobile base's frame.
    pub mount: DAffine3,
    /// Per task, its joints at the best base (`None` where not reached).
    pub q: Vec<Option<Vec<f64>>>,
}

impl PlaceLayer {
    /// Reads `antik place`'s `.npz`. An error names the file and the member
    /// missing or malformed.
    pub fn read_npz(path: &std::path::Path) -> Result<PlaceLayer> {
        let file = path.display().to_string();
        let bytes = crate::io::read_bytes(path, crate::io::MAX_ARCHIVE_BYTES, "archive")?;
        let a = crate::io::npz::read_npz_file(&bytes, &file)?;
        Self::from_arrays(&a, &file)
    }

    /// [`PlaceLayer::read_npz`] of arrays already read.
    pub fn from_arrays(a: &Arrays, file: &str) -> Result<PlaceLayer> {
        let get = |k: &str| -> Result<(&Vec<usize>, &Values)> {
            a.get(k).map(|(s, v)| (s, v)).ok_or_else(|| {
                Error::file(
                    file,
                    format!("no member `{k}`: not a placement of antik place"),
                )
            })
        };
        let f64s = |k: &str| -> Result<(&Vec<usize>, &Vec<f64>)> {
            match get(k)? {
                (s, Values::F64(v)) => Ok((s, v)),
                _ => Err(Error::file(file, format!("member `{k}`: not float64"))),
            }
        };
        let (_, x) = f64s("x")?;
        let (_, y) = f64s("y")?;
        let (shape, est) = f64s("estimate")?;
        let blocked = match get("blocked")? {
            (_, Values::Bool(v)) => v.clone(),
            _ => return Err(Error::file(file, "member `blocked`: not bool")),
        };
        let (nx, ny) = (x.len(), y.len());
        let rest: usize = shape.iter().skip(2).product();
        if shape.len() < 3
            || shape[0] != nx
            || shape[1] != ny
            || est.len() != nx * ny * rest
            || blocked.len() != est.len()
        {
            return Err(Error::file(
                file,
                format!("member `estimate`: shape {shape:?} does not match x ({nx}) and y ({ny})"),
            ));
        }
        let mut estimate = vec![f64::NAN; nx * ny];
        for (k, e) in estimate.iter_mut().enumerate() {
            for r in 0..rest {
                let i = k * rest + r;
                if !blocked[i] && est[i].is_finite() && (e.is_nan() || *e < est[i]) {
                    *e = est[i];
                }
            }
        }
        let (cs, cands) = f64s("candidates")?;
        let (_, conf) = f64s("confirmed")?;
        let cols = cs.get(1).copied().unwrap_or(0);
        if cs.len() != 2
            || !(cols == 3 || cols == 4)
            || conf.len() != cs[0]
            || cands.len() != cs[0] * cols
        {
            return Err(Error::file(
                file,
                format!(
                    "member `candidates`: shape {cs:?}, expected (K, 3) or (K, 4) with K `confirmed`"
                ),
            ));
        }
        let mut confirmed: Vec<([f64; 4], f64)> = (0..cs[0])
            .filter(|&k| conf[k].is_finite())
            .map(|k| {
                let c = &cands[k * cols..(k + 1) * cols];
                (
                    [c[0], c[1], c[2], if cols == 4 { c[3] } else { 0.0 }],
                    conf[k],
                )
            })
            .collect();
        confirmed.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mount = mount_of(a, file)?;
        let (qs, qv) = f64s("q")?;
        if qs.len() != 2 || qv.len() != qs[0] * qs[1] {
            return Err(Error::file(
                file,
                format!("member `q`: shape {qs:?}, expected (T, n)"),
            ));
        }
        let n = qs[1];
        let q = (0..qs[0])
            .map(|t| {
                let row = &qv[t * n..(t + 1) * n];
                row.iter().all(|v| v.is_finite()).then(|| row.to_vec())
            })
            .collect();
        if confirmed.is_empty() {
            return Err(Error::file(file, "no confirmed candidate"));
        }
        Ok(PlaceLayer {
            x: x.clone(),
            y: y.clone(),
            estimate,
            confirmed,
            mount,
            q,
        })
    }

    /// The best confirmed base, `x, y, yaw, z`.
    pub fn best(&self) -> [f64; 4] {
        self.confirmed[0].0
    }

    /// The arm's base pose at the best base (its mount included).
    pub fn best_pose(&self) -> DAffine3 {
        crate::place::base_pose(self.best(), &self.mount)
    }

    /// The reached tasks' solutions at the best base, as frames; an error when
    /// their joints are not the robot's `dof`.
    pub fn frames(&self, dof: usize) -> Result<Vec<Frame>> {
        let mut out = Vec::new();
        for (t, q) in self.q.iter().enumerate() {
            if let Some(q) = q {
                if q.len() != dof {
                    return Err(Error::param(
                        "place",
                        format!("{} joints", q.len()),
                        format!("the placement's solutions are not of a robot of {dof} joints"),
                    ));
                }
                out.push(Frame {
                    q: q.clone(),
                    label: format!("task {t}"),
                });
            }
        }
        Ok(out)
    }
}

/// The mount from the placement's meta (`mount`: glam's 12 column values), the
/// identity when absent.
fn mount_of(a: &Arrays, file: &str) -> Result<DAffine3> {
    let Some((_, Values::Text(meta))) = a.get("meta") else {
        return Ok(DAffine3::IDENTITY);
    };
    let v: serde_json::Value = serde_json::from_str(meta)
        .map_err(|e| Error::file(file, format!("meta: not JSON ({e})")))?;
    let Some(m) = v.get("mount").and_then(|m| m.as_array()) else {
        return Ok(DAffine3::IDENTITY);
    };
    let m: Vec<f64> = m.iter().filter_map(|x| x.as_f64()).collect();
    let finite = m.iter().all(|x| x.is_finite());
    match m.len() {
        // `antik place`'s: glam's columns.
        12 if finite => Ok(DAffine3::from_cols_array(&m.try_into().expect("12 values"))),
        // `antik.place`'s: x, y, z, qw, qx, qy, qz.
        7 if finite => crate::io::poses::target_from_quat(&m.try_into().expect("7 values"))
            .map_err(|why| Error::file(file, format!("meta: `mount`: {why}"))),
        _ => Err(Error::file(
            file,
            "meta: `mount` is neither 12 numbers (a transform's columns) nor 7 (x, y, z, qw, qx, qy, qz)",
        )),
    }
}
