//! `antik render`: an SVG of the robot's spheres at given joints and the world, in
//! three views, or of a plan file's joints over its waypoints.

use crate::common::CollisionArgs;
use antik::Robot;
use antik::io::output::check_output;
use std::path::PathBuf;

/// `antik render`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    robot: crate::common::RobotArgs,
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

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut robot = a.robot.load()?;
    if let Some(plan) = &a.plan {
        if a.collision.given() {
            usage_bail!("--plan draws joints: --spheres and --world are for --q");
        }
        let svg = plan_svg(&robot, plan, &a.out)?;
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
        let inputs: Vec<&std::path::Path> = std::iter::once(std::path::Path::new(&a.robot.robot))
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

/// `antik render --plan`: the plan file's joints over its waypoints, as SVG bytes.
fn plan_svg(
    robot: &Robot,
    file: &std::path::Path,
    out: &std::path::Path,
) -> anyhow::Result<Vec<u8>> {
    if out.as_os_str() != "-" {
        check_output(out, &[file])?;
    }
    let rows = antik::io::plan::read_plan(robot, file)?;
    let jumps = rows.iter().filter(|r| r.jump).count();
    let mut segments: Vec<u64> = rows.iter().filter_map(|r| r.segment).collect();
    segments.dedup();
    let title = format!(
        "{}: {} ({} waypoints, {} without a solution; {jumps} jumps, {} segments)",
        robot.name(),
        file.file_name()
            .map_or(file.display().to_string(), |f| f.to_string_lossy().into()),
        rows.len(),
        rows.iter().filter(|r| r.q.is_none()).count(),
        segments.len()
    );
    let names: Vec<String> = robot
        .chain()
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let limits = robot.chain().limits();
    Ok(crate::plot::joint_path_svg(
        &out.display().to_string(),
        &title,
        &names,
        &limits,
        &rows,
    )?)
}
