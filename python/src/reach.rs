//! Reachability maps: built, read back from a dict, merged.

use crate::args::*;
use crate::solver::PySolver;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

#[pymethods]
impl PySolver {
    /// A reachability map (`antik::reach`) as the dict of `antik.reach` (see
    /// `reach_dict`). With `part` = (k, parts) only that run of segments is solved
    /// (`antik::reach::ReachOptions::part`). A map whose estimated memory exceeds
    /// `max_memory` MiB raises MemoryError before anything is allocated.
    #[pyo3(signature = (resolution, orientations, bounds=None, keep_solutions=false, neighbours=true, block=64, part=None, max_memory=None))]
    fn reach<'py>(
        &self,
        py: Python<'py>,
        resolution: f64,
        orientations: usize,
        bounds: Option<Vec<f64>>,
        keep_solutions: bool,
        neighbours: bool,
        block: usize,
        part: Option<(usize, usize)>,
        max_memory: Option<u64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let bounds = match bounds {
            Some(b) => Some(<[f64; 6]>::try_from(b.as_slice()).map_err(|_| {
                PyValueError::new_err(format!(
                    "bounds: expected six values xmin, xmax, ymin, ymax, zmin, zmax, got {}",
                    b.len()
                ))
            })?),
            None => None,
        };
        if block == 0 {
            return Err(PyValueError::new_err("block: must be at least 1"));
        }
        let opts = antik::reach::ReachOptions {
            resolution,
            orientations,
            bounds,
            keep_solutions,
            neighbours,
            block,
            part,
            max_memory: mib_or_default(max_memory),
        };
        let map = py
            .detach(|| antik::reach::reach_map(&self.inner, &opts, &mut |_, _| true))
            .map_err(to_py)?;
        reach_dict(py, map, &antik::reach::meta_text(&self.inner))
    }
}

/// A forward map and its `meta`: a path to `antik reach`'s `.npz`, or
/// `antik.reach`'s dict.
pub(crate) fn map_of(m: &Bound<'_, PyAny>) -> PyResult<(antik::reach::ReachMap, String)> {
    if let Ok(d) = m.cast::<PyDict>() {
        // The members of `antik reach`'s .npz, checked by the library as a file's.
        return antik::reach::ReachMap::from_arrays(arrays_of_dict(d)?, "map").map_err(to_py);
    }
    let path: PathBuf = m.extract().map_err(|_| {
        PyValueError::new_err("map: expected a path to an .npz or antik.reach's dict")
    })?;
    antik::reach::ReachMap::read_npz(&path).map_err(to_py)
}

/// A map as `antik.reach`'s dict: `centers` (V, 3), `orientations` (O, 4),
/// `reached` and `rejected` (V, O), `index` and `manipulability` (V,), `q` (V, O, n)
/// when kept, `shape` (3,), `bounds` (6,), `resolution`, `solved`, `seeded`,
/// `fingerprint` (the map's, shared by its parts) and `part` ((k, parts) or None).
pub(crate) fn reach_dict<'py>(
    py: Python<'py>,
    map: antik::reach::ReachMap,
    meta: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (nv, no) = (map.centers.len(), map.orientations.len());
    let g = &map.grid;
    let d = PyDict::new(py);
    let flat = |v: Vec<[f64; 3]>| v.into_iter().flatten().collect::<Vec<f64>>();
    d.set_item(
        "centers",
        flat(map.centers.clone())
            .into_pyarray(py)
            .reshape([nv, 3])?,
    )?;
    let quats: Vec<f64> = map.orientations.iter().flatten().copied().collect();
    d.set_item("orientations", quats.into_pyarray(py).reshape([no, 4])?)?;
    d.set_item("reached", map.reached.into_pyarray(py).reshape([nv, no])?)?;
    d.set_item("rejected", map.rejected.into_pyarray(py).reshape([nv, no])?)?;
    d.set_item("index", map.index.into_pyarray(py))?;
    d.set_item("manipulability", map.manipulability.into_pyarray(py))?;
    if let Some(q) = map.q {
        d.set_item("q", q.into_pyarray(py).reshape([nv, no, map.dof])?)?;
    }
    let dims: Vec<i64> = g.dims.iter().map(|&v| v as i64).collect();
    d.set_item("shape", dims.into_pyarray(py))?;
    d.set_item("bounds", g.extent().to_vec().into_pyarray(py))?;
    d.set_item("resolution", g.resolution)?;
    d.set_item("solved", map.solved)?;
    d.set_item("seeded", map.seeded)?;
    d.set_item("fingerprint", map.fingerprint)?;
    d.set_item("part", map.part)?;
    d.set_item("meta", meta)?;
    Ok(d)
}

/// The members an `.npz` of `antik reach` has, from `antik.reach`'s dict (a
/// member that is not an array of its type is named).
pub(crate) fn arrays_of_dict(d: &Bound<'_, PyDict>) -> PyResult<antik::io::npz::Arrays> {
    use antik::io::npz::Values;
    use numpy::PyReadonlyArrayDyn;
    let mut out = antik::io::npz::Arrays::new();
    let bad = |k: &str, what: &str| PyValueError::new_err(format!("map: `{k}` is not {what}"));
    for k in [
        "centers",
        "orientations",
        "index",
        "manipulability",
        "bounds",
        "q",
    ] {
        let Some(v) = d.get_item(k)? else { continue };
        let a: PyReadonlyArrayDyn<'_, f64> = v.extract().map_err(|_| bad(k, "a float64 array"))?;
        let a = a.as_array();
        out.insert(
            k.into(),
            (a.shape().to_vec(), Values::F64(a.iter().copied().collect())),
        );
    }
    for k in ["reached", "rejected"] {
        let Some(v) = d.get_item(k)? else { continue };
        let a: PyReadonlyArrayDyn<'_, bool> = v.extract().map_err(|_| bad(k, "a bool array"))?;
        let a = a.as_array();
        out.insert(
            k.into(),
            (
                a.shape().to_vec(),
                Values::Bool(a.iter().copied().collect()),
            ),
        );
    }
    if let Some(v) = d.get_item("shape")? {
        let a: PyReadonlyArrayDyn<'_, i64> =
            v.extract().map_err(|_| bad("shape", "an int64 array"))?;
        let a = a.as_array();
        out.insert(
            "shape".into(),
            (a.shape().to_vec(), Values::I64(a.iter().copied().collect())),
        );
    }
    if let Some(v) = d.get_item("resolution")? {
        let r: f64 = v.extract().map_err(|_| bad("resolution", "a number"))?;
        out.insert("resolution".into(), (Vec::new(), Values::F64(vec![r])));
    }
    if let Some(v) = d.get_item("meta")? {
        let t: String = v.extract().map_err(|_| bad("meta", "a text"))?;
        out.insert("meta".into(), (Vec::new(), Values::Text(t)));
    }
    Ok(out)
}

/// A map back from `antik.reach`'s dict (`which` names it in errors), its shapes
/// checked against each other.
pub(crate) fn reach_from_dict(
    d: &Bound<'_, PyDict>,
    which: &str,
) -> PyResult<antik::reach::ReachMap> {
    use numpy::PyReadonlyArrayDyn;
    let bad = |m: String| PyValueError::new_err(format!("{which}: {m}"));
    let item = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?
            .ok_or_else(|| bad(format!("no `{k}` (not a map of antik.reach)")))
    };
    fn array<'py, T: numpy::Element + Copy>(
        v: Bound<'py, PyAny>,
        k: &str,
        bad: &dyn Fn(String) -> PyErr,
    ) -> PyResult<(Vec<usize>, Vec<T>)> {
        let a: PyReadonlyArrayDyn<'py, T> = v
            .extract()
            .map_err(|_| bad(format!("`{k}` is not an array of the map's type")))?;
        let view = a.as_array();
        Ok((view.shape().to_vec(), view.iter().copied().collect()))
    }
    let (cs, centers) = array::<f64>(item("centers")?, "centers", &bad)?;
    let (os, quats) = array::<f64>(item("orientations")?, "orientations", &bad)?;
    let (rs, reached) = array::<bool>(item("reached")?, "reached", &bad)?;
    let (js, rejected) = array::<bool>(item("rejected")?, "rejected", &bad)?;
    let (is, index) = array::<f64>(item("index")?, "index", &bad)?;
    let (ms, manipulability) = array::<f64>(item("manipulability")?, "manipulability", &bad)?;
    let (_, dims) = array::<i64>(item("shape")?, "shape", &bad)?;
    let (_, extent) = array::<f64>(item("bounds")?, "bounds", &bad)?;
    let resolution: f64 = item("resolution")?.extract()?;
    let (nv, no) = (
        cs.first().copied().unwrap_or(0),
        os.first().copied().unwrap_or(0),
    );
    let dims: Vec<usize> = dims.iter().map(|&v| v.max(0) as usize).collect();
    let fits = cs == [nv, 3]
        && os == [no, 4]
        && rs == [nv, no]
        && js == [nv, no]
        && is == [nv]
        && ms == [nv]
        && dims.len() == 3
        && dims.iter().product::<usize>() == nv
        && extent.len() == 6;
    if !fits {
        return Err(bad("its arrays' shapes do not fit one another".into()));
    }
    let (q, dof) = match d.get_item("q")? {
        Some(v) => {
            let (qs, q) = array::<f64>(v, "q", &bad)?;
            if qs.len() != 3 || qs[0] != nv || qs[1] != no {
                return Err(bad("`q` is not (V, O, n)".into()));
            }
            (Some(q), qs[2])
        }
        None => (None, 0),
    };
    Ok(antik::reach::ReachMap {
        grid: antik::reach::Grid {
            min: [extent[0], extent[2], extent[4]],
            resolution,
            dims: [dims[0], dims[1], dims[2]],
        },
        centers: centers.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        orientations: quats.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect(),
        reached,
        rejected,
        index,
        manipulability,
        q,
        dof,
        solved: item("solved")?.extract()?,
        seeded: item("seeded")?.extract()?,
        fingerprint: item("fingerprint")?.extract()?,
        part: item("part")?.extract()?,
    })
}

/// The map of the parts of one map (`antik::reach::ReachMap::merge`, with its
/// checks): ValueError naming what does not fit.
#[pyfunction]
pub(crate) fn merge_reach<'py>(
    py: Python<'py>,
    parts: Vec<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let maps = parts
        .iter()
        .enumerate()
        .map(|(k, d)| reach_from_dict(d, &format!("merge_reach: part {} of the list", k + 1)))
        .collect::<PyResult<Vec<_>>>()?;
    let meta: String = match parts.first() {
        Some(d) => d
            .get_item("meta")?
            .map(|m| m.extract())
            .transpose()?
            .unwrap_or_default(),
        None => String::new(),
    };
    let merged = antik::reach::ReachMap::merge(maps)
        .map_err(|e| PyValueError::new_err(format!("merge_reach: {e}")))?;
    reach_dict(py, merged, &meta)
}
