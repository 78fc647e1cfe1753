//! `antik view`: one self-contained HTML page of the robot in 3D (three.js
//! embedded, no network): solutions, a path, a reachability map or a placement,
//! with the world and the collision spheres.

use crate::common::CollisionArgs;
use antik::Robot;
use antik::view::{Frame, PlaceLayer, ReachLayer, View};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// `antik view`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name (any case), `.toml` or `.urdf` file. A URDF is drawn
    /// from its visual meshes (STL, COLLADA, OBJ), a DH robot as capsules.
    #[arg(long)]
    robot: String,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
    #[command(flatten)]
    tool: crate::common::ToolArg,
    /// An `antik solve` output (CSV or JSON lines; or any CSV with columns
    /// q1..qN): its solutions on a slider.
    #[arg(long, group = "what")]
    solutions: Option<PathBuf>,
    /// An `antik path` output (CSV): its waypoints on a slider.
    #[arg(long, group = "what")]
    path: Option<PathBuf>,
    /// A reachability map (`antik reach`'s .npz): its voxels coloured by the
    /// share of orientations reached.
    #[arg(long, value_name = "M.npz", group = "what")]
    reach: Option<PathBuf>,
    /// A placement (`antik place`'s .npz): its scores on the floor, the robot at
    /// the best base and the tasks' solutions there.
    #[arg(long, value_name = "P.npz", group = "what")]
    place: Option<PathBuf>,
    /// Target poses to draw as frames (a pose file, as `antik solve`'s): matched
    /// to --solutions by id, to --path's waypoints and --place's tasks by row.
    #[arg(long)]
    poses: Option<PathBuf>,
    #[command(flatten)]
    collision: CollisionArgs,
    /// At most this many triangles of meshes in all (meshes are decimated to fit).
    #[arg(long, default_value_t = antik::view::TRIANGLE_BUDGET)]
    triangles: usize,
    /// The page's title [default: the robot and what is shown].
    #[arg(long)]
    title: Option<String>,
    /// The HTML file to write.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut robot = a
        .tool
        .apply(Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?)?;
    let inputs: Vec<&Path> = std::iter::once(Path::new(&a.robot))
        .chain(a.solutions.as_deref())
        .chain(a.path.as_deref())
        .chain(a.reach.as_deref())
        .chain(a.place.as_deref())
        .chain(a.poses.as_deref())
        .chain(a.collision.inputs())
        .filter(|p| p.is_file())
        .collect();
    crate::common::check_out(&a.out, &inputs)?;
    for p in [&a.solutions, &a.path, &a.reach, &a.place, &a.poses]
        .into_iter()
        .flatten()
    {
        if !p.is_file() {
            let why = if p.exists() {
                "not a regular file"
            } else {
                "no such file"
            };
            return Err(crate::bad_input(format!("{}: {why}", p.display())));
        }
    }
    let collision = a.collision.load(&mut robot)?;
    let mut paths = antik::Collision::geometry_options(&robot).paths;
    paths.packages = a.collision.package_path.clone();
    let poses = a.poses.as_deref().map(read_targets).transpose()?;
    let view = View::new(&robot)
        .mesh_paths(paths)
        .triangle_budget(a.triangles);
    let (mut view, what) = shown(&a, &robot, view, poses.as_ref())?;
    if let (Some((targets, _)), false) = (
        &poses,
        a.solutions.is_some() || a.path.is_some() || a.place.is_some(),
    ) {
        view = view.targets(targets.clone(), Vec::new());
    }
    if let Some(c) = &collision {
        view = view.collision(c);
    }
    let title = a
        .title
        .clone()
        .unwrap_or_else(|| format!("{}: {what}", robot.name()));
    let page = view.title(&title).build()?;
    for w in &page.warnings {
        warn!("warning: {w}");
    }
    // The file through the library (never over an input, the robot's meshes too).
    if crate::common::is_stdout(&a.out) {
        crate::common::write_out(&a.out, |w| w.write_all(page.html.as_bytes()))?;
    } else {
        page.save(&a.out, &inputs)?;
    }
    warn!(
        "wrote {} ({:.1} MB)",
        a.out.display(),
        page.html.len() as f64 / 1e6
    );
    Ok(())
}

/// What the page shows besides the robot (and a title's words for it).
fn shown<'a>(
    a: &Args,
    robot: &Robot,
    mut view: View<'a>,
    poses: Option<&Targets>,
) -> anyhow::Result<(View<'a>, String)> {
    let mut what = "home".to_string();
    if let Some(f) = &a.solutions {
        let (frames, ids) = read_solutions(robot, f)?;
        what = format!("{} solutions of {}", frames.len(), name(f));
        view = view.frames(frames)?;
        if let Some((targets, by_id)) = poses {
            let of: Vec<Option<usize>> = ids.iter().map(|id| by_id.get(id).copied()).collect();
            view = view.targets(targets.clone(), of);
        }
    } else if let Some(f) = &a.path {
        let rows = antik::io::plan::read_plan(robot, f)?;
        let mut frames = Vec::new();
        let mut rows_of = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            if let Some(q) = &row.q {
                let jump = if row.jump { " (a jump)" } else { "" };
                frames.push(Frame {
                    q: q.clone(),
                    label: format!("waypoint {}{jump}", r + 1),
                });
                rows_of.push(r);
            }
        }
        if frames.is_empty() {
            return Err(crate::bad_input(format!(
                "{}: no waypoint has a solution",
                f.display()
            )));
        }
        what = format!(
            "{} of {} waypoints of {}",
            frames.len(),
            rows.len(),
            name(f)
        );
        view = view.frames(frames)?.as_path();
        if let Some((targets, _)) = poses {
            let of = rows_of
                .iter()
                .map(|&r| (r < targets.len()).then_some(r))
                .collect();
            view = view.targets(targets.clone(), of);
        }
    } else if let Some(f) = &a.reach {
        let (map, meta) = antik::reach::ReachMap::read_npz(f)?;
        let layer = ReachLayer::of_map(&map, &meta, robot, &f.display().to_string())?;
        what = format!(
            "reach map {} ({} voxels reached)",
            name(f),
            layer.centers.len()
        );
        view = view.reach(layer);
    } else if let Some(f) = &a.place {
        let layer = PlaceLayer::read_npz(f)?;
        what = format!("placement {}", name(f));
        view = view
            .place(layer)
            .map_err(|e| crate::bad_input(format!("{}: {e}", f.display())))?;
        if let Some((targets, _)) = poses {
            // The tasks' rows are the placement's own.
            view = view.targets(targets.clone(), Vec::new());
        }
    }
    Ok((view, what))
}

fn name(p: &Path) -> String {
    p.file_name()
        .map_or(p.display().to_string(), |f| f.to_string_lossy().into())
}

/// Target poses and the row of each id.
type Targets = (Vec<glam::DAffine3>, HashMap<String, usize>);

/// The target poses of a pose file, and the row of each id.
fn read_targets(p: &Path) -> anyhow::Result<Targets> {
    let rows = antik::io::poses::read_poses(p)?;
    let mut targets = Vec::with_capacity(rows.len());
    let mut by_id = HashMap::new();
    for (r, row) in rows.into_iter().enumerate() {
        let pose = row
            .pose
            .map_err(|why| crate::bad_input(format!("{}: {why}", p.display())))?;
        by_id.entry(row.id).or_insert(r);
        targets.push(pose);
    }
    Ok((targets, by_id))
}

/// The solutions of an `antik solve` output (CSV or JSON lines), each with its
/// row's id; rows without joints (no solution) are skipped.
fn read_solutions(robot: &Robot, f: &Path) -> anyhow::Result<(Vec<Frame>, Vec<String>)> {
    let rows = antik::io::solutions::read_solutions(robot, f)?;
    if rows.is_empty() {
        return Err(crate::bad_input(format!(
            "{}: no row has a solution",
            f.display()
        )));
    }
    let ids = rows.iter().map(|r| r.id.clone()).collect();
    Ok((rows.into_iter().map(Frame::from_solution).collect(), ids))
}
