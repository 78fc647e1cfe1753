//! `antik view`: one self-contained HTML page that draws a robot in 3D with
//! three.js (embedded: the page needs no network), and what antik computed for
//! it: solutions or a path's waypoints (a slider and play), its collision spheres
//! (a toggle) and the links in collision highlighted, the world's obstacles, the
//! target frames, a reachability map's voxels coloured by their share of
//! orientations reached, and a placement's scores as a heatmap on the floor.
//!
//! ```no_run
//! # fn main() -> antik::Result<()> {
//! let robot = antik::Robot::builtin("ur5")?;
//! let q = vec![0.0, -1.2, 1.4, -0.2, 1.5, 0.0];
//! let page = antik::view::View::new(&robot)
//!     .frames(vec![antik::view::Frame { q, label: "home".into() }])?
//!     .build()?;
//! std::fs::write("view.html", page.html).unwrap();
//! # Ok(())
//! # }
//! ```

mod page;
mod parts;
mod place;

pub use page::MAX_PAGE_BYTES;
pub use parts::{Geometry, Part, Parts, ROBOT_COLOR, decimate, robot_parts};
pub use place::PlaceLayer;

use crate::collision::mesh::MeshPaths;
use crate::error::{Error, Result};
use crate::reach::ReachMap;
use crate::{Collision, Robot};
use glam::DAffine3;

/// The most triangles a page keeps of a robot's meshes, by default.
pub const TRIANGLE_BUDGET: usize = 150_000;

/// The most frames (solutions, waypoints) a page holds.
pub const MAX_FRAMES: usize = 100_000;

/// One configuration the page can show.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// All joints of the robot.
    pub q: Vec<f64>,
    /// What the page says of it (a row's id, a waypoint's number).
    pub label: String,
}

impl Frame {
    /// A solution file's row as the page shows it: labelled by its id, its solution
    /// number where it has one, and `— not converged` where it did not converge.
    pub fn from_solution(row: crate::io::solutions::SolvedRow) -> Frame {
        let mut label = match &row.solution {
            Some(s) => format!("{} (solution {s})", row.id),
            None => row.id,
        };
        if !row.converged {
            label += " — not converged";
        }
        Frame { q: row.q, label }
    }
}

/// A reachability map as the page draws it: the voxels with a share above 0.
#[derive(Clone, Debug, PartialEq)]
pub struct ReachLayer {
    /// The voxels' centres (base frame).
    pub centers: Vec<[f64; 3]>,
    /// Each one's share of orientations reached (0–1].
    pub share: Vec<f64>,
    /// The voxels' side.
    pub resolution: f64,
    /// Orientations per voxel.
    pub orientations: usize,
}

impl From<&ReachMap> for ReachLayer {
    fn from(m: &ReachMap) -> ReachLayer {
        let keep: Vec<usize> = (0..m.index.len()).filter(|&v| m.index[v] > 0.0).collect();
        ReachLayer {
            centers: keep.iter().map(|&v| m.centers[v]).collect(),
            share: keep.iter().map(|&v| m.index[v]).collect(),
            resolution: m.grid.resolution,
            orientations: m.orientations.len(),
        }
    }
}

impl ReachLayer {
    /// The layer of a map read with its `meta` (`antik reach`'s), refused (an
    /// error naming `file`) when the meta names another robot or other joints.
    pub fn of_map(map: &ReachMap, meta: &str, robot: &Robot, file: &str) -> Result<ReachLayer> {
        let m: serde_json::Value = serde_json::from_str(meta).unwrap_or_default();
        let named = m.get("robot").and_then(|v| v.as_str());
        let dof = m.get("dof").and_then(|v| v.as_u64());
        let other_name = named.is_some_and(|n| n != robot.name());
        let other_dof = dof.is_some_and(|d| d as usize != robot.dof());
        if other_name || other_dof {
            return Err(Error::file(
                file,
                format!(
                    "a map of {} ({} joints), not of {} ({} joints)",
                    named.unwrap_or("another robot"),
                    dof.map_or("?".to_string(), |d| d.to_string()),
                    robot.name(),
                    robot.dof()
                ),
            ));
        }
        Ok(ReachLayer::from(map))
    }
}

/// A page being put together ([`View::build`] writes it).
#[derive(Clone, Debug)]
pub struct View<'a> {
    robot: &'a Robot,
    collision: Option<Collision>,
    frames: Vec<Frame>,
    targets: Vec<DAffine3>,
    frame_targets: Vec<Option<usize>>,
    reach: Option<ReachLayer>,
    place: Option<PlaceLayer>,
    base: DAffine3,
    paths: MeshPaths,
    urdf: Option<String>,
    budget: usize,
    title: String,
    kind: &'static str,
}

/// A written page.
#[derive(Clone, Debug)]
pub struct Page {
    /// The HTML document.
    pub html: String,
    /// What could not be drawn as asked (also shown on the page).
    pub warnings: Vec<String>,
    /// The files it was made from (the robot file, its meshes): [`Page::save`]
    /// never writes over one of them.
    pub inputs: Vec<std::path::PathBuf>,
}

impl Page {
    /// Writes the page to `out`, whole: through `OUT.partial`, renamed when
    /// complete. Refused (nothing written) when `out` is a folder, has no file
    /// name, or is one of the page's inputs or `more` (after links, hard links
    /// too).
    pub fn save(&self, out: &std::path::Path, more: &[&std::path::Path]) -> Result<()> {
        use std::io::Write as _;
        let mut inputs: Vec<&std::path::Path> = self.inputs.iter().map(|p| p.as_path()).collect();
        inputs.extend(more);
        crate::io::output::check_output(out, &inputs)?;
        let mut o = crate::io::output::Output::create(out)?;
        let partial = o.partial().to_path_buf();
        o.file()
            .write_all(self.html.as_bytes())
            .and_then(|()| o.file().sync_all())
            .map_err(|e| Error::write(&partial, e))?;
        o.finish()
    }
}

impl<'a> View<'a> {
    /// A page of `robot` at its home configuration (every joint at 0, or the
    /// nearest limit), its meshes found beside its URDF and through
    /// `ROS_PACKAGE_PATH`.
    pub fn new(robot: &'a Robot) -> View<'a> {
        let paths = Collision::geometry_options(robot).paths;
        View {
            robot,
            collision: None,
            frames: Vec::new(),
            targets: Vec::new(),
            frame_targets: Vec::new(),
            reach: None,
            place: None,
            base: DAffine3::IDENTITY,
            paths,
            urdf: parts::urdf_of(robot.chain()),
            budget: TRIANGLE_BUDGET,
            title: robot.name().to_string(),
            kind: "robot",
        }
    }

    /// The page's title.
    pub fn title(mut self, title: &str) -> Self {
        self.title = title.to_string();
        self
    }

    /// Where `package://` mesh names point (instead of the default paths).
    pub fn mesh_paths(mut self, paths: MeshPaths) -> Self {
        self.paths = paths;
        self
    }

    /// The URDF text the robot's visual geometry is read from (by default the
    /// robot's own file, when it is a URDF).
    pub fn urdf(mut self, text: &str) -> Self {
        self.urdf = Some(text.to_string());
        self
    }

    /// At most this many triangles of meshes in all ([`TRIANGLE_BUDGET`]).
    pub fn triangle_budget(mut self, n: usize) -> Self {
        self.budget = n.max(100);
        self
    }

    /// Its collision spheres (a toggle), its world's obstacles, and the links in
    /// collision at each frame in red.
    pub fn collision(mut self, c: &Collision) -> Self {
        self.collision = Some(c.clone());
        self
    }

    /// The configurations to show, one per slider step. An error names the first
    /// frame with the wrong number of joints or a value that is not finite.
    pub fn frames(mut self, frames: Vec<Frame>) -> Result<Self> {
        let n = self.robot.dof();
        if frames.len() > MAX_FRAMES {
            return Err(Error::param(
                "frames",
                frames.len(),
                format!("at most {MAX_FRAMES} a page"),
            ));
        }
        for (k, f) in frames.iter().enumerate() {
            if f.q.len() != n {
                return Err(Error::param(
                    "frames",
                    format!("frame {} (`{}`)", k + 1, f.label),
                    format!("{} joint values, {} has {n}", f.q.len(), self.robot.name()),
                ));
            }
            if let Some(j) = f.q.iter().position(|v| !v.is_finite()) {
                return Err(Error::param(
                    "frames",
                    format!("frame {} (`{}`)", k + 1, f.label),
                    format!("q{} is not a number", j + 1),
                ));
            }
        }
        // A row outside the joint limits says so on the page.
        self.frames = frames
            .into_iter()
            .map(|mut f| {
                if !self.robot.within_limits(&f.q) {
                    f.label += " — outside the joint limits";
                }
                f
            })
            .collect();
        self.kind = "solutions";
        Ok(self)
    }

    /// Says the frames are a path's waypoints (the page calls them so).
    pub fn as_path(mut self) -> Self {
        self.kind = "path";
        self
    }

    /// Target frames to draw (world frame), and for each frame the target it
    /// reaches for (highlighted while it is shown), if any.
    /// A placement's frames keep their tasks' rows when `of_frame` is empty.
    pub fn targets(mut self, targets: Vec<DAffine3>, of_frame: Vec<Option<usize>>) -> Self {
        if !of_frame.is_empty() || self.place.is_none() {
            self.frame_targets = of_frame;
        }
        self.targets = targets;
        self
    }

    /// A reachability map's voxels, coloured by their share of orientations.
    pub fn reach(mut self, map: ReachLayer) -> Self {
        self.reach = Some(map);
        self.kind = "reach";
        self
    }

    /// A placement: its scores on the floor, the robot at its best base, and the
    /// solutions of the tasks there as frames.
    pub fn place(mut self, p: PlaceLayer) -> Result<Self> {
        self.base = p.best_pose();
        let frames = p.frames(self.robot.dof())?;
        self = self.frames(frames)?;
        self.frame_targets = (0..p.q.len())
            .filter(|&t| p.q[t].is_some())
            .map(Some)
            .collect();
        self.place = Some(p);
        self.kind = "place";
        Ok(self)
    }

    /// The page. Its robot is drawn from its URDF's visual geometry (its
    /// collision geometry where a link has none, capsules for a DH robot); a
    /// mesh that cannot be read is drawn as a box, with a warning.
    pub fn build(&self) -> Result<Page> {
        let chain = self.robot.chain();
        let drawn = robot_parts(chain, self.urdf.as_deref(), &self.paths, self.budget);
        let warnings = drawn.warnings.clone();
        let home: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| crate::robot::chain::HeldJoint::default_value(j.limits))
            .collect();
        let frames = if self.frames.is_empty() {
            vec![Frame {
                q: home,
                label: "home".into(),
            }]
        } else {
            self.frames.clone()
        };
        let checked = self.checked_collision();
        let collide = match &checked {
            Some(c) => Some(colliding(self.robot, c, &frames)?),
            None => None,
        };
        // A frame's target must be one of the targets drawn.
        let frame_targets: Vec<Option<usize>> = if self.targets.is_empty() {
            Vec::new()
        } else {
            let n = self.targets.len();
            self.frame_targets
                .iter()
                .map(|t| t.filter(|&t| t < n))
                .collect()
        };
        let data = page::Data {
            title: &self.title,
            kind: self.kind,
            robot: self.robot,
            parts: &drawn,
            frames: &frames,
            collide: collide.as_deref(),
            collision: self.collision.as_ref().map(|c| c.model.as_ref()),
            base: &self.base,
            targets: &self.targets,
            frame_targets: &frame_targets,
            reach: self.reach.as_ref(),
            place: self.place.as_ref(),
            warnings: &warnings,
        };
        let html = page::html(&data)?;
        let mut inputs = drawn.files.clone();
        let source = std::path::Path::new(&chain.source);
        if source.is_file() {
            inputs.push(source.to_path_buf());
        }
        Ok(Page {
            html,
            warnings,
            inputs,
        })
    }

    /// The collision model the frames are checked with: the world moved into the
    /// robot's base frame when the robot stands elsewhere.
    fn checked_collision(&self) -> Option<Collision> {
        let c = self.collision.as_ref()?;
        Some(if self.base == DAffine3::IDENTITY {
            c.clone()
        } else {
            c.placed_at(&self.base)
        })
    }
}

/// Per frame, the spheres in collision.
fn colliding(robot: &Robot, c: &Collision, frames: &[Frame]) -> Result<Vec<Vec<u32>>> {
    use rayon::prelude::*;
    frames
        .par_iter()
        .map(|f| {
            let placed = c.spheres_at(robot, &f.q)?;
            Ok((0..placed.len() as u32)
                .filter(|&k| placed[k as usize].collides)
                .collect())
        })
        .collect()
}
