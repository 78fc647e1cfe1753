//! [`Collision`]: a robot's collision spheres and its world, for collision-aware IK.

use super::Robot;
use crate::collision::{Model, parse_spheres_in, parse_world};
use crate::error::{Error, Result};
use std::path::Path;
use std::sync::Arc;

/// A robot's collision spheres and the world around it (cuRobo's schemas, YAML:
/// see the README), for [`crate::SolverBuilder::collision`]. A solution must then
/// be collision-free: no sphere inside an obstacle, no two spheres of links that
/// may collide overlapping (beyond their self-collision buffers).
#[derive(Clone, Debug)]
pub struct Collision {
    pub(crate) model: Arc<Model>,
}

impl Collision {
    /// The model itself: the engine's view (`antik_core`, not a stable interface).
    pub fn model(&self) -> &Model {
        &self.model
    }
}

/// A collision sphere placed at given joints ([`Collision::spheres_at`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedSphere {
    /// Its link.
    pub link: String,
    /// Its centre in the base frame.
    pub center: [f64; 3],
    /// Its radius.
    pub radius: f64,
    /// Whether it collides (with an obstacle, or a sphere of a link it may collide
    /// with).
    pub collides: bool,
}

impl Collision {
    /// The default bound on how far a sphere model made from collision primitives
    /// reaches beyond them (metres): [`GeometryOptions::primitive_error`].
    pub const GEOMETRY_ERROR: f64 = GeometryOptions::PRIMITIVE_ERROR;

    /// The spheres of `robot` from a sphere file's text, and the world from a world
    /// file's text (`None`: no obstacles); the sources name them in messages.
    pub fn from_yaml(
        robot: &Robot,
        spheres: &str,
        spheres_source: &str,
        world: Option<(&str, &str)>,
    ) -> Result<Collision> {
        Self::from_yaml_in(robot, spheres, spheres_source, None, world)
    }

    /// [`Collision::from_yaml`], a `collision_spheres` that names a file read from
    /// `dir` (the sphere file's folder).
    fn from_yaml_in(
        robot: &Robot,
        spheres: &str,
        spheres_source: &str,
        dir: Option<&Path>,
        world: Option<(&str, &str)>,
    ) -> Result<Collision> {
        // A file its `collision_spheres` names is read beside it.
        let reader = dir.map(|d| {
            move |file: &str| -> Result<(String, String)> {
                let path = d.join(file);
                Ok((
                    crate::io::read_text(&path, "sphere file")?,
                    path.display().to_string(),
                ))
            }
        });
        let read = reader
            .as_ref()
            .map(|r| r as crate::collision::Referenced<'_>);
        let mut model = parse_spheres_in(spheres, spheres_source, robot.chain(), read)?;
        if let Some((text, source)) = world {
            model.world = parse_world(text, source)?;
        }
        Ok(Collision {
            model: Arc::new(model),
        })
    }

    /// [`Collision::from_yaml`] from files (regular files, at most 16 MiB each).
    pub fn from_files(robot: &Robot, spheres: &Path, world: Option<&Path>) -> Result<Collision> {
        let found = Self::from_sources(
            robot,
            Some(CollisionSource::File(spheres)),
            world.map(CollisionSource::File),
        )?;
        Ok(found.expect("a sphere file was given").0)
    }

    /// A sphere file (YAML, cuRobo's schema, with `comment` at its top) for `robot`:
    /// spheres of `radius` along the segments between consecutive link origins, on
    /// the link each segment is rigid in, and a self-collision ignore list of the
    /// adjacent links, the link pairs in contact in ≥ 95 % of `samples` random
    /// configurations and those in contact at home (a coarse model: for a real arm, prefer spheres fitted
    /// to its meshes, as cuRobo's).
    /// A prismatic joint's link is covered over its whole travel. An error when the
    /// radius is not a positive length within 1e4, or the model would have more than
    /// 4096 spheres (the most a sphere file may hold).
    pub fn spheres_yaml(
        robot: &Robot,
        radius: f64,
        samples: usize,
        comment: &str,
    ) -> Result<String> {
        use crate::collision::generate::{along_links, sampled_ignore, to_yaml};
        let chain = robot.chain();
        let model = along_links(chain, radius)?;
        let ignore = sampled_ignore(&model, chain, samples, 1);
        to_yaml(&model, &ignore, comment)
    }

    /// The default [`GeometryOptions`] for `robot`: 0.02 m for primitives, 0.01 m
    /// for meshes, mesh files found beside its URDF, through `ROS_PACKAGE_PATH`,
    /// and (for `package://NAME/…`) in a folder NAME at or above the URDF's;
    /// fitted spheres cached in `ANTIK_CACHE_DIR` (empty: not cached), else
    /// `$XDG_CACHE_HOME/antik`, else `~/.cache/antik`.
    pub fn geometry_options(robot: &Robot) -> GeometryOptions {
        let source = Path::new(&robot.chain().source);
        let dir = source
            .is_file()
            .then(|| source.parent().map(|d| d.to_path_buf()))
            .flatten()
            .map(|d| {
                if d.as_os_str().is_empty() {
                    ".".into()
                } else {
                    d
                }
            });
        GeometryOptions {
            cache: crate::io::env::fit_cache_dir(),
            ..GeometryOptions::new(MeshPaths {
                urdf_dir: dir,
                packages: Vec::new(),
                search: crate::io::env::ros_package_path(),
            })
        }
    }

    /// Whether `robot`'s links carry geometry a sphere model can be made from (a
    /// URDF's `<collision>` spheres, boxes, cylinders, capsules or meshes, or
    /// `<visual>` ones where a link has no `<collision>`).
    pub fn has_geometry(robot: &Robot) -> bool {
        robot.chain().links.iter().any(|l| !l.geometry.is_empty())
    }

    /// A sphere file (YAML, cuRobo's schema, `comment` at its top) for `robot` from
    /// its links' geometry: primitives covered by spheres that hold all of each and
    /// reach at most `opts.primitive_error` beyond it, meshes by spheres fitted
    /// within `opts.mesh_error` (see the README), and the ignore list of
    /// [`Collision::spheres_yaml`]; with notes (visual geometry taken, open meshes)
    /// and the sphere count a link. An error names a malformed primitive's or
    /// mesh's link and file, or says there is no geometry.
    pub fn geometry_yaml(
        robot: &Robot,
        opts: &GeometryOptions,
        samples: usize,
        comment: &str,
    ) -> Result<(String, Vec<String>, Vec<LinkReport>)> {
        let (model, ignore, notes, reports) = geometry_model(robot, opts, samples)?;
        let yaml = crate::collision::generate::to_yaml(&model, &ignore, comment)?;
        Ok((yaml, notes, reports))
    }

    /// The collision model of `robot` made from its links' geometry
    /// ([`Collision::geometry_yaml`], 2000 samples for the ignore list), with the
    /// world from a world file's text (`None`: no obstacles); and the notes.
    pub fn from_geometry(
        robot: &Robot,
        opts: &GeometryOptions,
        world: Option<(&str, &str)>,
    ) -> Result<(Collision, Vec<String>)> {
        let (model, ignore, notes, _) = geometry_model(robot, opts, 2000)?;
        let mut model = model.with_ignored(&ignore);
        if let Some((text, source)) = world {
            model.world = parse_world(text, source)?;
        }
        Ok((
            Collision {
                model: Arc::new(model),
            },
            notes,
        ))
    }

    /// The link pairs an SRDF file (MoveIt's) disables, by name: its
    /// `<disable_collisions link1 link2>` elements. An error names the file (and
    /// the line) when it is unreadable or malformed, or names a link that is
    /// neither on `robot`'s model nor in its URDF file.
    pub fn srdf_pairs(robot: &Robot, srdf: &Path) -> Result<Vec<(String, String)>> {
        let text = crate::io::read_text(srdf, "SRDF file")?;
        let source = srdf.display().to_string();
        let pairs = crate::collision::srdf::disabled_pairs(&text, &source)?;
        let chain = robot.chain();
        let links: Vec<String> = chain.links.iter().map(|l| l.name.clone()).collect();
        // The URDF's other links (beyond the chain's tip, say) are no error.
        let known = crate::collision::srdf::urdf_links(&chain.source);
        crate::collision::srdf::resolve(&pairs, &links, &known, &source)?;
        Ok(pairs)
    }

    /// The model without the self pairs between the links of `pairs` (by name, as
    /// [`Collision::srdf_pairs`] gives them; names not on the model pass).
    pub fn ignoring(&self, pairs: &[(String, String)]) -> Collision {
        let links = &self.model.links;
        let at = |l: &String| links.iter().position(|x| x == l);
        let idx: Vec<(usize, usize)> = pairs
            .iter()
            .filter_map(|(a, b)| Some((at(a)?, at(b)?)))
            .collect();
        Collision {
            model: Arc::new((*self.model).clone().ignoring(&idx)),
        }
    }

    /// The same without self-collision checks (the world only).
    pub fn without_self_collision(&self) -> Collision {
        Collision {
            model: Arc::new((*self.model).clone().without_self_collision()),
        }
    }

    /// Whether the model was made for `robot` (its geometry, not only its link
    /// names): an error on `collision` when not.
    pub fn fits(&self, robot: &Robot) -> Result<()> {
        self.model
            .fits(robot.chain())
            .map_err(|why| Error::param("collision", "", why))
    }

    /// The spheres, the obstacles, and the sphere pairs checked for self-collision.
    pub fn counts(&self) -> (usize, usize, usize) {
        let m = &self.model;
        (m.spheres.len(), m.world.len(), m.pairs.len())
    }

    /// The clearance of `robot` at joints `q` (all joints) and what it is measured
    /// between; `None` when there is nothing to check (no obstacles and no pairs).
    pub fn clearance(&self, robot: &Robot, q: &[f64]) -> Result<Option<crate::Clearance>> {
        Ok(self.check(robot, q)?.0)
    }

    /// [`Collision::clearance`] and [`Collision::is_free`] of `robot` at joints `q`
    /// in one pass (what `antik clearance` prints).
    pub fn check(&self, robot: &Robot, q: &[f64]) -> Result<(Option<crate::Clearance>, bool)> {
        self.fits(robot)?;
        robot.fk(q)?;
        let (k, free) = self
            .model
            .closest_and_free(&self.model.centers(robot.chain(), q));
        Ok((k.map(crate::Clearance::from), free))
    }

    /// The spheres of `robot` at joints `q` (all joints): centres in the base frame,
    /// radii, links, and whether each collides.
    pub fn spheres_at(&self, robot: &Robot, q: &[f64]) -> Result<Vec<PlacedSphere>> {
        self.fits(robot)?;
        robot.fk(q)?;
        let m = &self.model;
        let c = m.centers(robot.chain(), q);
        let hit = m.colliding(&c);
        Ok(m.spheres
            .iter()
            .zip(c)
            .zip(hit)
            .map(|((s, center), collides)| PlacedSphere {
                link: m.links[s.link].clone(),
                center,
                radius: s.radius,
                collides,
            })
            .collect())
    }

    /// The world's obstacles as wireframes for pictures: per obstacle its name and
    /// segments in the base frame (a half-space as a grid square of half-side
    /// `extent` around its point).
    pub fn obstacle_edges(&self, extent: f64) -> Vec<(String, Vec<[[f64; 3]; 2]>)> {
        self.model
            .world
            .iter()
            .map(|(name, shape)| (name.clone(), shape.edges(extent)))
            .collect()
    }

    /// Whether `robot` at joints `q` (all joints) is collision-free: no sphere inside
    /// an obstacle, no checked pair overlapping beyond its buffers.
    pub fn is_free(&self, robot: &Robot, q: &[f64]) -> Result<bool> {
        self.fits(robot)?;
        robot.fk(q)?;
        let c = self.model.centers(robot.chain(), q);
        Ok(self.model.free(&c))
    }
}

/// Where a sphere model or a world comes from ([`Collision::from_sources`]).
#[derive(Clone, Copy, Debug)]
pub enum CollisionSource<'a> {
    /// A YAML file (a regular file, at most 16 MiB).
    File(&'a Path),
    /// YAML (or JSON) text, and the name messages give it.
    Text(&'a str, &'a str),
}

impl<'a> CollisionSource<'a> {
    /// The text, the name messages give it, and a file's folder; `kind` names the
    /// file in messages.
    fn read(self, kind: &str) -> Result<(String, String, Option<&'a Path>)> {
        match self {
            CollisionSource::File(p) => Ok((
                crate::io::read_text(p, kind)?,
                p.display().to_string(),
                Some(
                    p.parent()
                        .filter(|d| !d.as_os_str().is_empty())
                        .unwrap_or(Path::new(".")),
                ),
            )),
            CollisionSource::Text(t, name) => Ok((t.to_string(), name.to_string(), None)),
        }
    }
}

impl Collision {
    /// The collision model of `robot` from a sphere model and a world, each a file or
    /// text; without a sphere model, made from the robot's geometry
    /// ([`Collision::from_geometry`] with [`Collision::geometry_options`]). `None`
    /// when neither is given. The notes say what was taken or not covered.
    pub fn from_sources(
        robot: &Robot,
        spheres: Option<CollisionSource<'_>>,
        world: Option<CollisionSource<'_>>,
    ) -> Result<Option<(Collision, Vec<String>)>> {
        Self::from_sources_with(robot, spheres, world, &Self::geometry_options(robot))
    }

    /// [`Collision::from_sources`], a model made from the robot's geometry made
    /// with `opts`.
    pub fn from_sources_with(
        robot: &Robot,
        spheres: Option<CollisionSource<'_>>,
        world: Option<CollisionSource<'_>>,
        opts: &GeometryOptions,
    ) -> Result<Option<(Collision, Vec<String>)>> {
        let world = world.map(|w| w.read("world file")).transpose()?;
        let world = world.as_ref().map(|(t, s, _)| (t.as_str(), s.as_str()));
        Ok(match spheres {
            Some(s) => {
                let (text, source, dir) = s.read("sphere file")?;
                Some((
                    Self::from_yaml_in(robot, &text, &source, dir, world)?,
                    Vec::new(),
                ))
            }
            None if world.is_some() => Some(Self::from_geometry(robot, opts, world)?),
            None => None,
        })
    }
}

/// A generated model, its ignored link pairs, notes on what was taken or not
/// covered, and a report a link.
type Generated = (Model, Vec<(usize, usize)>, Vec<String>, Vec<LinkReport>);

fn geometry_model(robot: &Robot, opts: &GeometryOptions, samples: usize) -> Result<Generated> {
    opts.check()?;
    let chain = robot.chain();
    let (model, notes, reports) = crate::collision::cover::from_geometry(chain, opts)?;
    let ignore = match &opts.ignore {
        Some(names) => {
            let links: Vec<String> = chain.links.iter().map(|l| l.name.clone()).collect();
            let mut ignore = crate::collision::adjacent_links(chain);
            for (a, b) in names {
                let at = |l: &String| links.iter().position(|x| x == l);
                if let (Some(i), Some(j)) = (at(a), at(b)) {
                    ignore.push((i, j));
                }
            }
            ignore
        }
        None => crate::collision::generate::sampled_ignore(&model, chain, samples.max(1), 1),
    };
    Ok((model, ignore, notes, reports))
}

/// How a sphere model is made from a robot's geometry (error bounds, where mesh
/// files are found): [`Collision::from_geometry`], [`Collision::geometry_yaml`].
pub use crate::collision::cover::{GeometryOptions, LinkReport};
pub use crate::collision::mesh::MeshPaths;

pub use crate::collision::Obstacle;

/// `model` for the robot standing at `base` (a rigid pose in its world's frame):
/// the world's obstacles expressed in the robot's base frame.
pub(crate) fn world_into(model: &Model, base: &glam::DAffine3) -> Arc<Model> {
    let into = crate::math::Iso::from(*base).inverse();
    let mut model = model.clone();
    for (_, shape) in &mut model.world {
        *shape = shape.moved(&into);
    }
    Arc::new(model)
}

impl Collision {
    /// The same model for the robot standing at `base` (a rigid pose in the frame
    /// of its world): the world's obstacles expressed in the robot's base frame.
    pub fn placed_at(&self, base: &glam::DAffine3) -> Collision {
        Collision {
            model: world_into(&self.model, base),
        }
    }

    /// The same model with `obstacle` added to its world under `name`; an error
    /// naming it when a size is not positive, a value not finite or beyond 10⁴ m, a
    /// pose not rigid, or the normal zero.
    pub fn with_obstacle(&self, name: &str, obstacle: Obstacle) -> Result<Collision> {
        let bad = |field: &str, message: String| {
            let field = format!("{}.{field}", crate::text::clip(name, 60));
            crate::collision::field_err("world", &field, message)
        };
        let shape = obstacle
            .to_shape()
            .map_err(|(field, why)| bad(&field, why))?;
        let mut model = (*self.model).clone();
        if model.world.len() >= crate::collision::MAX_OBSTACLES {
            return Err(bad(
                "",
                format!("more than {} obstacles", crate::collision::MAX_OBSTACLES),
            ));
        }
        model.world.push((name.to_string(), shape));
        Ok(Collision {
            model: Arc::new(model),
        })
    }
}
