//! `antik spheres`: write a sphere model for a robot (collision-aware IK).

use std::path::PathBuf;

/// `antik spheres`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    robot: crate::common::RobotArgs,
    /// Where the spheres come from: the URDF's geometry (`collision`, also named
    /// `meshes`: <collision> spheres, boxes, cylinders and capsules covered, meshes
    /// fitted; <visual> where a link has no <collision>), spheres along the links,
    /// or auto (the geometry when the robot has any).
    #[arg(long, value_enum, default_value_t = From::Auto)]
    from: From,
    /// --from links: radius of the spheres along the links (robot units).
    #[arg(long, default_value_t = 0.06)]
    radius: f64,
    /// --from collision: how far the spheres may reach beyond the primitives and
    /// meshes they cover (metres; they always hold all of them) [default: 0.02 for
    /// primitives, 0.01 for meshes].
    #[arg(long)]
    max_error: Option<f64>,
    /// Where `package://NAME/…` mesh names point (repeatable), before
    /// ROS_PACKAGE_PATH and a folder NAME above the URDF's.
    #[arg(long, value_name = "NAME=DIR", value_parser = crate::common::parse_package)]
    package_path: Vec<(String, PathBuf)>,
    /// MoveIt's SRDF: the ignore list written is its <disable_collisions> link
    /// pairs and the adjacent links, instead of the sampled pairs.
    #[arg(long, value_name = "FILE.srdf")]
    srdf: Option<PathBuf>,
    /// Hold a joint beside the chain (a finger below the tip) at a value while the
    /// ignore list is sampled, instead of 0 (or the nearest limit), repeatable.
    #[arg(long, value_name = "JOINT=VALUE", value_parser = crate::common::parse_hold)]
    hold: Vec<(String, f64)>,
    /// Random configurations sampled for the ignore list.
    #[arg(long, default_value_t = 2000)]
    samples: usize,
    /// The sphere file to write (YAML, cuRobo's schema), or `-`.
    #[arg(long)]
    out: PathBuf,
}

/// Where `antik spheres` takes its spheres from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum From {
    Auto,
    #[value(alias = "meshes", alias = "primitives")]
    Collision,
    Links,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let robot = a.robot.load()?;
    let robot = robot.with_holds(&a.hold)?;
    let opts = antik::SphereOptions {
        from: match a.from {
            From::Auto => antik::SphereSource::Auto,
            From::Collision => antik::SphereSource::Geometry,
            From::Links => antik::SphereSource::Links,
        },
        radius: a.radius,
        max_error: a.max_error,
        package_paths: a.package_path.clone(),
        srdf: a.srdf.clone(),
        samples: a.samples,
        made_by: Some(format!("antik spheres --robot {}", a.robot.robot)),
    };
    let file = antik::Collision::sphere_file(&robot, &opts).map_err(crate::flag_error)?;
    for n in &file.notes {
        warn!("warning: {n}");
    }
    for r in &file.reports {
        warn!(
            "link {}: {} spheres ({} from primitives, {} fitted to {} mesh triangles)",
            r.link,
            r.primitive_spheres + r.mesh_spheres,
            r.primitive_spheres,
            r.mesh_spheres,
            r.triangles
        );
    }
    if a.out.as_os_str() == "-" {
        out!("{}", file.yaml);
        return Ok(());
    }
    let inputs: Vec<&std::path::Path> = std::iter::once(std::path::Path::new(&a.robot.robot))
        .chain(a.srdf.as_deref())
        .filter(|p| p.is_file())
        .collect();
    antik::io::output::check_output(&a.out, &inputs)?;
    antik::io::output::write_whole(&a.out, file.yaml.as_bytes())?;
    Ok(())
}
