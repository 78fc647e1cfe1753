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
    for (flag, v) in [
        ("--radius", a.radius),
        ("--max-error", a.max_error.unwrap_or(1.0)),
    ] {
        if !(v.is_finite() && v > 0.0) {
            usage_bail!("{flag} {}: must be a positive length", antik::io::num(v));
        }
    }
    if a.samples == 0 {
        usage_bail!("--samples must be at least 1");
    }
    let robot = a.robot.load()?;
    let robot = robot.with_holds(&a.hold)?;
    let ignored = match &a.srdf {
        Some(p) => format!(
            "self-collision pairs ignored: adjacent links, and the <disable_collisions>\n\
             pairs of {}.",
            p.display()
        ),
        None => format!(
            "self-collision pairs ignored: adjacent links, pairs in contact in at least 95 % \
             of\n{} random configurations, and pairs in contact at home (joints at 0).",
            a.samples
        ),
    };
    let from_geometry = match a.from {
        From::Auto => antik::Collision::has_geometry(&robot),
        From::Collision => true,
        From::Links => false,
    };
    if !from_geometry && a.srdf.is_some() {
        usage_bail!("--srdf applies to spheres from the URDF's geometry (--from collision)");
    }
    let yaml = if from_geometry {
        let mut opts = crate::common::geometry_options(&robot, &a.package_path, a.max_error);
        if let Some(p) = &a.srdf {
            opts.ignore = Some(antik::Collision::srdf_pairs(&robot, p)?);
        }
        let comment = format!(
            "antik spheres --robot {} --from collision --samples {}: the URDF's geometry,\n\
             <collision> primitives covered by spheres that hold all of each and reach at most\n\
             {} m beyond it, meshes by spheres fitted within {} m;\n{ignored}",
            a.robot.robot, a.samples, opts.primitive_error, opts.mesh_error
        );
        let (yaml, notes, reports) =
            antik::Collision::geometry_yaml(&robot, &opts, a.samples, &comment)?;
        for n in notes {
            warn!("warning: {n}");
        }
        for r in &reports {
            warn!(
                "link {}: {} spheres ({} from primitives, {} fitted to {} mesh triangles)",
                r.link,
                r.primitive_spheres + r.mesh_spheres,
                r.primitive_spheres,
                r.mesh_spheres,
                r.triangles
            );
        }
        yaml
    } else {
        let comment = format!(
            "antik spheres --robot {} --from links --radius {} --samples {}: spheres along the\n\
             segments between consecutive link origins, on the link each segment is rigid in;\n\
             {ignored}",
            a.robot.robot, a.radius, a.samples
        );
        antik::Collision::spheres_yaml(&robot, a.radius, a.samples, &comment)?
    };
    if a.out.as_os_str() == "-" {
        out!("{yaml}");
        return Ok(());
    }
    let inputs: Vec<&std::path::Path> = std::iter::once(std::path::Path::new(&a.robot.robot))
        .chain(a.srdf.as_deref())
        .filter(|p| p.is_file())
        .collect();
    antik::io::output::check_output(&a.out, &inputs)?;
    antik::io::output::write_whole(&a.out, yaml.as_bytes())?;
    Ok(())
}
