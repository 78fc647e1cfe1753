//! Sphere models made for a robot ([`Collision::sphere_file`]): the rule `antik
//! spheres`, Python's `antik.spheres` and the C ABI's `antik_spheres` share.

use super::{Collision, GeometryOptions, LinkReport, Robot};
use crate::error::{Error, Result};
use std::path::PathBuf;

/// Where a sphere model comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SphereSource {
    /// The URDF's geometry when the robot has any, else spheres along the links.
    #[default]
    Auto,
    /// The URDF's geometry: `<collision>` spheres, boxes, cylinders and capsules
    /// covered, meshes fitted (`<visual>` where a link has no `<collision>`).
    Geometry,
    /// Spheres along the segments between consecutive link origins.
    Links,
}

/// `auto`, `collision` (also `meshes`, `primitives`) or `links`, any case: the
/// names of `antik spheres --from`.
impl std::str::FromStr for SphereSource {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<SphereSource, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(SphereSource::Auto),
            "collision" | "meshes" | "primitives" => Ok(SphereSource::Geometry),
            "links" => Ok(SphereSource::Links),
            _ => Err(format!("`{s}`: expected auto, collision or links")),
        }
    }
}

/// How [`Collision::sphere_file`] makes a sphere model (the defaults of `antik
/// spheres`).
#[derive(Clone, Debug, PartialEq)]
pub struct SphereOptions {
    /// Where the spheres come from (default [`SphereSource::Auto`]).
    pub from: SphereSource,
    /// From the links: the spheres' radius (robot units, default 0.06).
    pub radius: f64,
    /// From the geometry: how far the spheres may reach beyond the primitives and
    /// meshes they cover (metres; default 0.02 for primitives, 0.01 for meshes).
    pub max_error: Option<f64>,
    /// From the geometry: where `package://NAME/…` mesh names point, before
    /// `ROS_PACKAGE_PATH` and a folder NAME above the URDF's.
    pub package_paths: Vec<(String, PathBuf)>,
    /// From the geometry: MoveIt's SRDF, whose `<disable_collisions>` pairs (and
    /// the adjacent links) are the ignore list instead of the sampled pairs.
    pub srdf: Option<PathBuf>,
    /// Random configurations sampled for the ignore list (default 2000).
    pub samples: usize,
    /// What starts the file's comment (default `antik spheres --robot SPEC`, SPEC
    /// [`Robot::spec`]: the command that makes the same file).
    pub made_by: Option<String>,
}

impl Default for SphereOptions {
    fn default() -> Self {
        SphereOptions {
            from: SphereSource::Auto,
            radius: 0.06,
            max_error: None,
            package_paths: Vec::new(),
            srdf: None,
            samples: 2000,
            made_by: None,
        }
    }
}

/// A sphere file made by [`Collision::sphere_file`].
#[derive(Clone, Debug, PartialEq)]
pub struct SphereFile {
    /// The file's text: YAML, cuRobo's schema, its comment saying how it was made.
    pub yaml: String,
    /// Where its spheres came from: [`SphereSource::Geometry`] or
    /// [`SphereSource::Links`].
    pub from: SphereSource,
    /// Notes on the geometry read (visual elements taken, open meshes).
    pub notes: Vec<String>,
    /// From the geometry: the spheres a link, and the triangles fitted.
    pub reports: Vec<LinkReport>,
}

impl Collision {
    /// A sphere file for `robot` made as `opts` says: from its URDF's geometry
    /// ([`Collision::geometry_yaml`]) or along its links
    /// ([`Collision::spheres_yaml`]). The file's comment starts with
    /// [`SphereOptions::made_by`], then names the source, the errors or the radius,
    /// the samples and the ignore list. An error names the option at fault
    /// (`radius`, `max_error`, `samples`, `srdf`) or what the geometry lacks.
    pub fn sphere_file(robot: &Robot, opts: &SphereOptions) -> Result<SphereFile> {
        for (name, v) in [
            ("radius", opts.radius),
            ("max_error", opts.max_error.unwrap_or(1.0)),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(
                    name,
                    crate::text::num(v),
                    "must be a positive length",
                ));
            }
        }
        if opts.samples == 0 {
            return Err(Error::param("samples", 0, "must be at least 1"));
        }
        let from = match opts.from {
            SphereSource::Auto if Collision::has_geometry(robot) => SphereSource::Geometry,
            SphereSource::Auto => SphereSource::Links,
            f => f,
        };
        if from == SphereSource::Links && opts.srdf.is_some() {
            return Err(Error::param(
                "srdf",
                opts.srdf
                    .as_deref()
                    .map_or(String::new(), |p| p.display().to_string()),
                "applies to spheres from the URDF's geometry, not to spheres along the links",
            ));
        }
        let made_by = opts
            .made_by
            .clone()
            .unwrap_or_else(|| format!("antik spheres --robot {}", robot.spec()));
        let ignored = match &opts.srdf {
            Some(p) => format!(
                "self-collision pairs ignored: adjacent links, and the <disable_collisions>\n\
                 pairs of {}.",
                p.display()
            ),
            None => format!(
                "self-collision pairs ignored: adjacent links, pairs in contact in at least 95 % \
                 of\n{} random configurations, and pairs in contact at home (joints at 0).",
                opts.samples
            ),
        };
        if from == SphereSource::Links {
            let comment = format!(
                "{made_by} --from links --radius {} --samples {}: spheres along the\n\
                 segments between consecutive link origins, on the link each segment is rigid in;\n\
                 {ignored}",
                opts.radius, opts.samples
            );
            let yaml = Collision::spheres_yaml(robot, opts.radius, opts.samples, &comment)?;
            return Ok(SphereFile {
                yaml,
                from,
                notes: Vec::new(),
                reports: Vec::new(),
            });
        }
        let mut g: GeometryOptions = Collision::geometry_options(robot);
        g.paths.packages = opts.package_paths.clone();
        if let Some(e) = opts.max_error {
            g.primitive_error = e;
            g.mesh_error = e;
        }
        if let Some(p) = &opts.srdf {
            g.ignore = Some(Collision::srdf_pairs(robot, p)?);
        }
        let comment = format!(
            "{made_by} --from collision --samples {}: the URDF's geometry,\n\
             <collision> primitives covered by spheres that hold all of each and reach at most\n\
             {} m beyond it, meshes by spheres fitted within {} m;\n{ignored}",
            opts.samples, g.primitive_error, g.mesh_error
        );
        let (yaml, notes, reports) = Collision::geometry_yaml(robot, &g, opts.samples, &comment)?;
        Ok(SphereFile {
            yaml,
            from,
            notes,
            reports,
        })
    }
}
