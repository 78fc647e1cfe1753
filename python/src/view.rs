//! The pages of `antik.view`.

use crate::args::*;
use crate::place::place_of;
use crate::reach::map_of;
use crate::robot::PyRobot;
use crate::solver::{Sources, load_collision};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// The page of `antik.view`: its HTML and its warnings.
#[pyfunction]
#[pyo3(signature = (robot, q, labels, kind, targets, target_width, frame_targets, reach=None,
    place_path=None, place_arrays=None, place_meta=None, spheres=None, world=None,
    spheres_text=None, world_text=None, package_paths=Vec::new(), title=None,
    triangles=antik::view::TRIANGLE_BUDGET))]
pub(crate) fn view_html(
    py: Python<'_>,
    robot: &PyRobot,
    q: Vec<f64>,
    labels: Vec<String>,
    kind: &str,
    targets: Vec<f64>,
    target_width: usize,
    frame_targets: Vec<i64>,
    reach: Option<Bound<'_, PyAny>>,
    place_path: Option<PathBuf>,
    place_arrays: Option<FlatArrays>,
    place_meta: Option<String>,
    spheres: Option<PathBuf>,
    world: Option<PathBuf>,
    spheres_text: Option<String>,
    world_text: Option<String>,
    package_paths: Vec<(String, PathBuf)>,
    title: Option<String>,
    triangles: usize,
) -> PyResult<(String, Vec<String>, Vec<PathBuf>)> {
    use antik::view::{Frame, View};
    // The files given, which the page's save may not replace (with the robot's
    // own file and meshes, which the page records).
    let given: Vec<PathBuf> = [&spheres, &world, &place_path]
        .into_iter()
        .flatten()
        .cloned()
        .chain(reach.as_ref().and_then(|m| m.extract::<PathBuf>().ok()))
        .collect();
    let r = &robot.inner;
    let n = r.dof();
    let collision = load_collision(
        py,
        r,
        Sources {
            spheres: (&spheres, &spheres_text),
            world: (&world, &world_text),
            package_paths: package_paths.clone(),
            srdf: None,
        },
        true,
    )?;
    let mut paths = antik::Collision::geometry_options(r).paths;
    paths.packages = package_paths;
    let mut v = View::new(r).mesh_paths(paths).triangle_budget(triangles);
    if !q.is_empty() {
        let frames = q
            .chunks(n)
            .zip(labels)
            .map(|(q, label)| Frame {
                q: q.to_vec(),
                label,
            })
            .collect();
        v = v.frames(frames).map_err(to_py)?;
        if kind == "path" {
            v = v.as_path();
        }
    }
    if let Some(m) = reach {
        let (map, meta) = map_of(&m)?;
        let layer = antik::view::ReachLayer::of_map(&map, &meta, r, "reach").map_err(to_py)?;
        v = v.reach(layer);
    }
    let layer = match (place_path, place_arrays) {
        (Some(p), _) => Some(antik::view::PlaceLayer::read_npz(&p).map_err(to_py)?),
        (None, Some(a)) => Some(place_of(a, place_meta)?),
        (None, None) => None,
    };
    if let Some(l) = layer {
        v = v.place(l).map_err(to_py)?;
    }
    if target_width > 0 {
        let poses = targets
            .chunks(target_width)
            .enumerate()
            .map(|(k, row)| {
                antik::io::poses::target_from_row(row)
                    .map_err(|why| PyValueError::new_err(format!("targets: row {k}: {why}")))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let of = frame_targets
            .iter()
            .map(|&t| usize::try_from(t).ok().filter(|&t| t < poses.len()))
            .collect();
        v = v.targets(poses, of);
    }
    if let Some(c) = &collision {
        v = v.collision(c);
    }
    if let Some(t) = &title {
        v = v.title(t);
    }
    let page = v.build().map_err(to_py)?;
    let mut inputs = page.inputs;
    inputs.extend(given);
    Ok((page.html, page.warnings, inputs))
}

/// Writes a page of `antik.view` to `out` (`antik::view::Page::save`): whole,
/// through `OUT.partial`; never over one of `inputs` (the robot's file and meshes,
/// the files the page was made from), a folder, or a path without a file name.
#[pyfunction]
pub(crate) fn save_page(
    py: Python<'_>,
    html: String,
    out: PathBuf,
    inputs: Vec<PathBuf>,
) -> PyResult<()> {
    let page = antik::view::Page {
        html,
        warnings: Vec::new(),
        inputs,
    };
    py.detach(|| page.save(&out, &[])).map_err(to_py)
}
