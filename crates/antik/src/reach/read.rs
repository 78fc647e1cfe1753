//! A map read back from its `.npz`, and the check that it was made for a solver's
//! robot and tolerances.

use super::grid::Grid;
use super::map::ReachMap;
use crate::api::Solver;
use crate::error::{Error, Result};
use crate::io::npz::{Arrays, Values};

/// An error about the map file `file` (bad input: exit 3 on the command line).
/// What a map's `meta` records of the solver that built it, for [`check_meta`]:
/// the robot's name, joints and model ([`Solver::model_key`]), the tolerances
/// (`pos_tol`, `rot_tol`, `axes`: per-axis tolerances or null) and whether its
/// collision model had a world.
pub fn solver_meta(solver: &Solver) -> serde_json::Map<String, serde_json::Value> {
    let o = solver.options();
    let world = o.collision.as_ref().is_some_and(|m| !m.world.is_empty());
    let axes = o
        .axes
        .map(|a| a.map(|v| if v.is_finite() { v } else { -1.0 }));
    let mut m = serde_json::Map::new();
    m.insert(
        "robot".into(),
        solver.free_chain().chain.name.clone().into(),
    );
    m.insert("dof".into(), solver.dof().into());
    m.insert("model".into(), solver.model_key().into());
    m.insert("pos_tol".into(), o.pos_tol.into());
    m.insert("rot_tol".into(), o.rot_tol.into());
    m.insert("axes".into(), serde_json::json!(axes));
    m.insert("has_world".into(), world.into());
    m
}

/// [`solver_meta`] as JSON text: the `meta` of a map built by `solver` in a
/// program of its own (the command line writes more options beside these).
pub fn meta_text(solver: &Solver) -> String {
    serde_json::Value::Object(solver_meta(solver)).to_string()
}

/// Whether the map whose `meta` (JSON text) is given answers for `solver`: made
/// for the same robot (name, joints and model, with the same joints held) and the
/// same tolerances, without a world (a map's obstacles stand still beside its
/// base, so the map says nothing of a robot moved among them). `file` names the
/// map in the error.
pub fn check_meta(meta: &str, solver: &Solver, file: &str) -> Result<()> {
    let bad = |m: String| Error::file(file, format!("meta: {m}"));
    let got: serde_json::Value = serde_json::from_str(meta)
        .map_err(|e| bad(format!("not JSON ({e}); not a map of antik reach")))?;
    let want = solver_meta(solver);
    let field = |k: &str| got.get(k).filter(|v| !v.is_null());
    let name = want["robot"].as_str().unwrap_or_default();
    match field("robot").and_then(|v| v.as_str()) {
        Some(r) if r == name => {}
        Some(r) => {
            return Err(bad(format!(
                "the map was made for robot `{}`, not `{name}`",
                crate::text::clip(r, 80)
            )));
        }
        None => return Err(bad("no `robot`: not a map of antik reach".into())),
    }
    if field("dof").and_then(|v| v.as_u64()) != want["dof"].as_u64() {
        return Err(bad(format!(
            "the map's robot has {} joints, `{name}` {}",
            field("dof").map_or("no".into(), |v| v.to_string()),
            want["dof"]
        )));
    }
    if let Some(m) = field("model")
        && Some(m) != want.get("model")
    {
        return Err(bad(format!(
            "the map was made for another model of `{name}` (model {m}, this one's {}): other links, joints, limits or joints held",
            want["model"]
        )));
    }
    for k in ["pos_tol", "rot_tol"] {
        let (g, w) = (field(k).and_then(|v| v.as_f64()), want[k].as_f64());
        let same =
            matches!((g, w), (Some(a), Some(b)) if (a - b).abs() <= 1e-12 * b.abs().max(1e-300));
        if !same {
            return Err(bad(format!(
                "the map was made with {k} {}, this solve's is {}: build the map with the same tolerances",
                g.map_or("(none)".into(), |v| v.to_string()),
                want[k]
            )));
        }
    }
    if let Some(a) = got.get("axes")
        && *a != want["axes"]
    {
        return Err(bad(format!(
            "the map was made with per-axis tolerances {a}, this solve's are {} (-1: free)",
            want["axes"]
        )));
    }
    if field("has_world").and_then(|v| v.as_bool()) == Some(true)
        || field("world").is_some_and(|w| w.as_str().is_some_and(|s| !s.is_empty()))
    {
        return Err(bad(
            "the map was made with a world: its obstacles stand beside its base, so it says nothing of a robot moved among them; build it without --world (spheres for self-collision are fine)".into(),
        ));
    }
    Ok(())
}

impl ReachMap {
    /// Reads a map written by [`ReachMap::write_npz`] (`antik reach`) and its `meta`
    /// text: its members' shapes checked against one another and its grid rebuilt
    /// from `shape`, `bounds` and `resolution`. Errors name the file and member.
    pub fn read_npz(path: &std::path::Path) -> Result<(ReachMap, String)> {
        let file = path.display().to_string();
        let bytes = crate::io::read_bytes(path, crate::io::MAX_ARCHIVE_BYTES, "archive")?;
        let arrays = crate::io::npz::read_npz_file(&bytes, &file)?;
        Self::from_arrays(arrays, &file)
    }

    /// [`ReachMap::read_npz`] of the arrays of an archive already read.
    pub fn from_arrays(mut a: Arrays, file: &str) -> Result<(ReachMap, String)> {
        let mut take = |k: &str| {
            a.remove(k).ok_or_else(|| {
                Error::file(file, format!("no member `{k}`: not a map of antik reach"))
            })
        };
        let f64s = |k: &str, (s, v): (Vec<usize>, Values)| match v {
            Values::F64(v) => Ok((s, v)),
            _ => Err(Error::file(file, format!("{k}: not float64 (<f8)"))),
        };
        let bools = |k: &str, (s, v): (Vec<usize>, Values)| match v {
            Values::Bool(v) => Ok((s, v)),
            _ => Err(Error::file(file, format!("{k}: not bool (|b1)"))),
        };
        let (cs, centers) = f64s("centers", take("centers")?)?;
        let (os, quats) = f64s("orientations", take("orientations")?)?;
        let (rs, reached) = bools("reached", take("reached")?)?;
        let (js, rejected) = bools("rejected", take("rejected")?)?;
        let (is, index) = f64s("index", take("index")?)?;
        let (ms, manipulability) = f64s("manipulability", take("manipulability")?)?;
        let (_, extent) = f64s("bounds", take("bounds")?)?;
        let (_, res) = f64s("resolution", take("resolution")?)?;
        let dims = match take("shape")? {
            (_, Values::I64(v)) if v.len() == 3 && v.iter().all(|&d| d > 0) => {
                [v[0] as usize, v[1] as usize, v[2] as usize]
            }
            _ => {
                return Err(Error::file(
                    file,
                    "shape: not three positive int64 voxel counts",
                ));
            }
        };
        let meta = match take("meta")? {
            (_, Values::Text(t)) => t,
            _ => return Err(Error::file(file, "meta: not a text")),
        };
        let (nv, no) = (
            cs.first().copied().unwrap_or(0),
            os.first().copied().unwrap_or(0),
        );
        let resolution = res.first().copied().unwrap_or(f64::NAN);
        check_shapes(file, dims, [nv, no], [&cs, &os, &rs, &js, &is, &ms])?;
        if extent.len() != 6 || !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::file(
                file,
                "bounds or resolution: not six bounds and a positive voxel side",
            ));
        }
        let grid = Grid {
            min: [extent[0], extent[2], extent[4]],
            resolution,
            dims,
        };
        let orientations = check_grid(file, &grid, &centers, &quats)?;
        check_values(file, no, &reached, &rejected, &index, &manipulability)?;
        let parsed = serde_json::from_str::<serde_json::Value>(&meta).ok();
        let (q, dof) = kept_solutions(file, parsed.as_ref(), a.remove("q"), [nv, no], &reached)?;
        let fingerprint = parsed
            .as_ref()
            .and_then(|m| m.get("fingerprint")?.as_str().map(str::to_string))
            .unwrap_or_default();
        let map = ReachMap {
            grid,
            centers: centers.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
            orientations,
            solved: reached.len() - rejected.iter().filter(|&&r| r).count(),
            reached,
            rejected,
            index,
            manipulability,
            q,
            dof,
            seeded: 0,
            fingerprint,
            part: None,
        };
        Ok((map, meta))
    }
}

/// A map's kept solutions (`q`, (V, O, n), finite where reached) and its robot's
/// joints, checked against its `meta` (antik reach's: a robot and its `dof`).
fn kept_solutions(
    file: &str,
    parsed: Option<&serde_json::Value>,
    q: Option<(Vec<usize>, Values)>,
    [nv, no]: [usize; 2],
    reached: &[bool],
) -> Result<(Option<Vec<f64>>, usize)> {
    let named = parsed.and_then(|m| {
        Some((
            m.get("robot")?.as_str()?.to_string(),
            m.get("dof")?.as_u64()?,
        ))
    });
    let Some((_, meta_dof)) = named.filter(|(r, d)| !r.is_empty() && *d > 0) else {
        return Err(Error::file(
            file,
            "meta: not antik reach's (a JSON object with `robot` and `dof`)",
        ));
    };
    let (q, dof) = match q {
        Some((s, Values::F64(q))) if s.len() == 3 && s[0] == nv && s[1] == no && s[2] > 0 => {
            // A reached query's joints are its solution: finite.
            if let Some(i) = (0..nv * no)
                .find(|&i| reached[i] && q[i * s[2]..(i + 1) * s[2]].iter().any(|v| !v.is_finite()))
            {
                return Err(Error::file(
                    file,
                    format!("q: query {i} is reached but its joints are not finite"),
                ));
            }
            (Some(q), s[2])
        }
        Some((s, _)) => {
            return Err(Error::file(
                file,
                format!("q: shape {s:?}, the map's ({nv}, {no}, n) float64"),
            ));
        }
        None => (None, meta_dof as usize),
    };
    if dof as u64 != meta_dof {
        return Err(Error::file(
            file,
            format!("q: {dof} joints a query, the meta's robot {meta_dof}"),
        ));
    }
    Ok((q, dof))
}

/// The map's orientations from their flat values, each a unit quaternion, and the
/// check that every voxel's centre is where the grid puts it.
fn check_grid(file: &str, grid: &Grid, centers: &[f64], quats: &[f64]) -> Result<Vec<[f64; 4]>> {
    let off = (0..grid.len()).find(|&v| {
        let (c, g) = (&centers[3 * v..3 * v + 3], grid.center(v));
        (0..3).any(|i| {
            let d = (c[i] - g[i]).abs();
            d.is_nan() || d > 1e-6 * (1.0 + g[i].abs())
        })
    });
    if let Some(v) = off {
        return Err(Error::file(
            file,
            format!("centers: voxel {v} is not where shape, bounds and resolution put it"),
        ));
    }
    let orientations: Vec<[f64; 4]> = quats.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    if let Some(o) = orientations.iter().position(|q| {
        let n = q.iter().map(|v| v * v).sum::<f64>();
        n.is_nan() || (n - 1.0).abs() >= 1e-6
    }) {
        return Err(Error::file(
            file,
            format!("orientations: row {o} is not a unit quaternion"),
        ));
    }
    Ok(orientations)
}

/// The values of a map's members, against one another: no query both reached and
/// rejected; every voxel's index the share of its orientations reached; every
/// manipulability finite, not negative, and 0 where nothing is reached.
fn check_values(
    file: &str,
    no: usize,
    reached: &[bool],
    rejected: &[bool],
    index: &[f64],
    manipulability: &[f64],
) -> Result<()> {
    if let Some(i) = (0..reached.len()).find(|&i| reached[i] && rejected[i]) {
        return Err(Error::file(
            file,
            format!("reached and rejected: query {i} is both"),
        ));
    }
    for (v, (&ix, &m)) in index.iter().zip(manipulability).enumerate() {
        let hits = reached[v * no..(v + 1) * no].iter().filter(|&&r| r).count();
        let share = hits as f64 / no as f64;
        if !ix.is_finite() || (ix - share).abs() > 1e-9 {
            return Err(Error::file(
                file,
                format!(
                    "index: voxel {v} is {ix}, but {hits} of its {no} orientations are reached ({share})"
                ),
            ));
        }
        if !m.is_finite() || m < 0.0 || (hits == 0 && m != 0.0) {
            return Err(Error::file(
                file,
                format!(
                    "manipulability: voxel {v} is {m} (a manipulability is finite, not negative, and 0 where nothing is reached)"
                ),
            ));
        }
    }
    Ok(())
}

/// The shapes of `centers`, `orientations`, `reached`, `rejected`, `index` and
/// `manipulability` against `V` voxels (of `dims`) and `O` orientations.
fn check_shapes(
    file: &str,
    dims: [usize; 3],
    [nv, no]: [usize; 2],
    s: [&[usize]; 6],
) -> Result<()> {
    let shape_err = |k: &str, s: &[usize], want: String| {
        Error::file(file, format!("{k}: shape {s:?}, the map's {want}"))
    };
    let [cs, os, rs, js, is, ms] = s;
    if cs != [nv, 3]
        || nv == 0
        || dims.iter().try_fold(1usize, |p, &d| p.checked_mul(d)) != Some(nv)
    {
        return Err(shape_err(
            "centers",
            cs,
            format!("({} voxels of {dims:?}, 3)", dims.iter().product::<usize>()),
        ));
    }
    if os != [no, 4] || no == 0 {
        return Err(shape_err("orientations", os, "(O, 4)".into()));
    }
    for (k, s) in [("reached", rs), ("rejected", js)] {
        if s != [nv, no] {
            return Err(shape_err(k, s, format!("({nv}, {no})")));
        }
    }
    for (k, s) in [("index", is), ("manipulability", ms)] {
        if s != [nv] {
            return Err(shape_err(k, s, format!("({nv},)")));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arrays of a 2 × 1 × 1 map of 2 orientations, as `write_npz` writes them.
    fn arrays() -> Arrays {
        let grid = Grid::new([0.0, 0.2, 0.0, 0.1, 0.0, 0.1], 0.1).unwrap();
        let centers: Vec<f64> = (0..2).flat_map(|v| grid.center(v)).collect();
        let mut a = Arrays::new();
        let mut put = |k: &str, s: &[usize], v: Values| {
            a.insert(k.to_string(), (s.to_vec(), v));
        };
        put("centers", &[2, 3], Values::F64(centers));
        put(
            "orientations",
            &[2, 4],
            Values::F64(vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
        );
        put(
            "reached",
            &[2, 2],
            Values::Bool(vec![true, false, false, true]),
        );
        put("rejected", &[2, 2], Values::Bool(vec![false; 4]));
        put("index", &[2], Values::F64(vec![0.5, 0.5]));
        put("manipulability", &[2], Values::F64(vec![0.1, 0.2]));
        put("shape", &[3], Values::I64(vec![2, 1, 1]));
        put("bounds", &[6], Values::F64(grid.extent().to_vec()));
        put("resolution", &[], Values::F64(vec![0.1]));
        put("meta", &[], Values::Text(r#"{"robot":"x","dof":3}"#.into()));
        a
    }

    fn error(a: Arrays) -> String {
        ReachMap::from_arrays(a, "m.npz").unwrap_err().to_string()
    }

    #[test]
    fn a_map_is_read_back_and_every_damage_is_named() {
        let (map, meta) = ReachMap::from_arrays(arrays(), "m.npz").unwrap();
        assert_eq!(map.grid.dims, [2, 1, 1]);
        assert_eq!(map.dof, 3);
        assert_eq!(map.reached, [true, false, false, true]);
        assert!(meta.contains("\"robot\""));
        for k in ["meta", "reached", "centers", "shape"] {
            let mut a = arrays();
            a.remove(k);
            let e = error(a);
            assert!(e.contains("m.npz") && e.contains(&format!("`{k}`")), "{e}");
        }
        let mut a = arrays();
        a.insert("reached".into(), (vec![2, 3], Values::Bool(vec![false; 6])));
        assert!(error(a).contains("reached: shape [2, 3]"));
        let mut a = arrays();
        a.insert("reached".into(), (vec![2, 2], Values::F64(vec![0.0; 4])));
        assert!(error(a).contains("not bool"));
        let mut a = arrays();
        a.insert("shape".into(), (vec![3], Values::I64(vec![2, 2, 1])));
        assert!(error(a).contains("centers"));
        let mut a = arrays();
        a.insert("centers".into(), (vec![2, 3], Values::F64(vec![0.0; 6])));
        assert!(error(a).contains("voxel 0 is not where"));
        let mut a = arrays();
        a.insert(
            "orientations".into(),
            (
                vec![2, 4],
                Values::F64(vec![2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
            ),
        );
        assert!(error(a).contains("row 0 is not a unit quaternion"));
        let mut a = arrays();
        a.insert(
            "manipulability".into(),
            (vec![2], Values::F64(vec![f64::NAN, 0.0])),
        );
        assert!(error(a).contains("manipulability: voxel 0 is NaN"));
        let mut a = arrays();
        a.insert("resolution".into(), (vec![], Values::F64(vec![-1.0])));
        assert!(error(a).contains("resolution"));
        // Values that disagree with one another.
        let mut a = arrays();
        a.insert(
            "manipulability".into(),
            (vec![2], Values::F64(vec![-0.1, 0.2])),
        );
        assert!(error(a).contains("manipulability: voxel 0 is -0.1"));
        let mut a = arrays();
        a.insert(
            "rejected".into(),
            (vec![2, 2], Values::Bool(vec![true, false, false, false])),
        );
        assert!(error(a).contains("query 0 is both"));
        let mut a = arrays();
        a.insert("index".into(), (vec![2], Values::F64(vec![0.5, 1.0])));
        assert!(error(a).contains("index: voxel 1 is 1, but 1 of its 2"));
        let mut a = arrays();
        a.insert(
            "reached".into(),
            (vec![2, 2], Values::Bool(vec![true, false, false, false])),
        );
        a.insert("index".into(), (vec![2], Values::F64(vec![0.5, 0.0])));
        assert!(error(a).contains("manipulability: voxel 1 is 0.2"));
        let mut a = arrays();
        a.insert("meta".into(), (vec![], Values::Text("{}".into())));
        assert!(error(a).contains("meta: not antik reach's"));
        let mut a = arrays();
        a.insert("q".into(), (vec![2, 2, 4], Values::F64(vec![0.0; 16])));
        assert!(error(a).contains("q: 4 joints a query, the meta's robot 3"));
        let mut a = arrays();
        let mut q = vec![0.0; 12];
        q[0] = f64::NAN;
        a.insert("q".into(), (vec![2, 2, 3], Values::F64(q)));
        assert!(error(a).contains("q: query 0 is reached"));
    }
}
