//! `antik spheres`, `antik clearance` and `antik render`: make a sphere model for a
//! robot, the clearance of given joints, and a picture of them in the world.

use crate::common::CollisionArgs;
use antik::{Collision, Robot};
use std::path::PathBuf;

/// `antik spheres`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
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
    let robot = Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?;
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
            a.robot, a.samples, opts.primitive_error, opts.mesh_error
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
            a.robot, a.radius, a.samples
        );
        antik::Collision::spheres_yaml(&robot, a.radius, a.samples, &comment)?
    };
    if a.out.as_os_str() == "-" {
        out!("{yaml}");
        return Ok(());
    }
    let inputs: Vec<&std::path::Path> = std::iter::once(std::path::Path::new(&a.robot))
        .chain(a.srdf.as_deref())
        .filter(|p| p.is_file())
        .collect();
    antik::io::output::check_output(&a.out, &inputs)?;
    antik::io::output::write_whole(&a.out, yaml.as_bytes())?;
    Ok(())
}

/// `antik clearance`.
#[derive(clap::Args)]
#[group(id = "configurations", required = true, multiple = false)]
pub struct ClearanceArgs {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
    /// Joint values, comma separated (all joints).
    #[arg(long, allow_hyphen_values = true, group = "configurations")]
    q: Option<String>,
    /// A file of joint vectors: CSV with columns `q1..qn` (a solution file, for
    /// example) or `seed1..seedn`, JSON lines (`.jsonl`, each with `q` or `seed`: a
    /// solution file's lines) or an `.npy` array (N, n); one line of output a row,
    /// `row` its 1-based data row (a row without joints, as an `invalid` solution
    /// row, gets empty fields).
    #[arg(long, group = "configurations")]
    joints: Option<PathBuf>,
    #[command(flatten)]
    collision: CollisionArgs,
}

pub fn clearance(a: ClearanceArgs) -> anyhow::Result<()> {
    let mut robot = Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?;
    let Some(c) = a.collision.load(&mut robot)? else {
        usage_bail!("--spheres or --world is needed");
    };
    outln!("row,clearance,link,other,collision_free");
    if let Some(s) = &a.q {
        let q = crate::common::parse_q(s, "q", robot.dof())?;
        outln!("{}", line(&c, &robot, 1, Some(&q))?);
        return Ok(());
    }
    let file = a.joints.as_ref().expect("clap: q or joints");
    let mut rdr = antik::io::seeds::SeedReader::open(file, robot.dof())?;
    while let Some(row) = rdr.next_row()? {
        let q = row.map_err(crate::bad_input)?;
        outln!("{}", line(&c, &robot, rdr.rows_read(), q.as_deref())?);
    }
    Ok(())
}

/// One output line: the clearance of `q` at `row` and whether it is collision-free.
fn line(c: &Collision, robot: &Robot, row: u64, q: Option<&[f64]>) -> anyhow::Result<String> {
    let Some(q) = q else {
        return Ok(format!("{row},,,,"));
    };
    let free = c.is_free(robot, q)?;
    Ok(match c.clearance(robot, q)? {
        Some(k) => format!(
            "{row},{},{},{},{free}",
            k.distance,
            csv_field(&k.link),
            csv_field(&k.other)
        ),
        None => format!("{row},,,,{free}"),
    })
}

/// A CSV field, quoted where it must be.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `antik render`.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
    /// Joint values, comma separated (all joints): the arm's spheres and the world
    /// in three views.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "plan")]
    q: Option<String>,
    /// An `antik path` output (CSV): its joints over the waypoints instead, the
    /// limits shaded, jumps and gaps marked.
    #[arg(long, conflicts_with = "q")]
    plan: Option<PathBuf>,
    #[command(flatten)]
    collision: CollisionArgs,
    /// The SVG file to write, or `-` for standard output.
    #[arg(long)]
    out: PathBuf,
}

pub fn render(a: RenderArgs) -> anyhow::Result<()> {
    let mut robot = Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?;
    if let Some(plan) = &a.plan {
        if a.collision.given() {
            usage_bail!("--plan draws joints: --spheres and --world are for --q");
        }
        let svg = crate::cmd_path::plan_svg(&robot, plan, &a.out)?;
        return write_svg(&a.out, &svg);
    }
    let Some(c) = a.collision.load(&mut robot)? else {
        usage_bail!("--spheres or --world is needed");
    };
    let text = a.q.as_deref().unwrap_or_default();
    let q = crate::common::parse_q(text, "q", robot.dof())?;
    let spheres = c.spheres_at(&robot, &q)?;
    // A half-space is drawn as a square as large as the arm's spheres reach.
    let reach = spheres
        .iter()
        .map(|s| s.center.iter().map(|v| v.abs()).fold(s.radius, f64::max))
        .fold(0.1, f64::max);
    let title = match c.clearance(&robot, &q)? {
        Some(k) => format!(
            "{} at q = [{}]: clearance {:.4} ({} to {}), {}",
            robot.name(),
            text,
            k.distance,
            k.link,
            k.other,
            if c.is_free(&robot, &q)? {
                "collision-free"
            } else {
                "in collision"
            }
        ),
        None => format!("{} at q = [{}]", robot.name(), text),
    };
    let to_stdout = a.out.as_os_str() == "-";
    if !to_stdout {
        let inputs: Vec<&std::path::Path> = std::iter::once(std::path::Path::new(&a.robot))
            .chain(a.collision.inputs())
            .filter(|p| p.is_file())
            .collect();
        antik::io::output::check_output(&a.out, &inputs)?;
    }
    let path = if to_stdout {
        "standard output".to_string()
    } else {
        a.out.display().to_string()
    };
    let svg = crate::plot::scene_svg(&path, &title, &spheres, &c.obstacle_edges(reach))?;
    write_svg(&a.out, &svg)
}

/// An SVG to `out` (whole, through a renamed temporary file) or, for `-`, to
/// standard output.
fn write_svg(out: &std::path::Path, svg: &[u8]) -> anyhow::Result<()> {
    if out.as_os_str() == "-" {
        use std::io::Write as _;
        std::io::stdout()
            .lock()
            .write_all(svg)
            .map_err(crate::StdoutError)?;
        return Ok(());
    }
    antik::io::output::write_whole(out, svg)?;
    Ok(())
}
