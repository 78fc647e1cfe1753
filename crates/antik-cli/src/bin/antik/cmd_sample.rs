//! `antik sample`: pose files for tests, benchmarks and the ablation: FK of random
//! in-limit joint vectors (reachable by construction), optionally with joints near
//! their limits or held at fixed values, or targets beyond the arm's reach.

use crate::StdoutError;
use antik::Robot;
use antik::io::output::{Output, check_output};
use antik::io::poses::write_samples as write_poses;
use antik::sample::Sampler;
use std::path::PathBuf;

/// `antik sample`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// Number of poses.
    #[arg(long, default_value_t = 1000)]
    poses: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Put this many randomly chosen joints within 0.5 % of their range from a limit.
    #[arg(long, default_value_t = 0)]
    near_limit: usize,
    /// Hold joint J (1-based) at V while sampling: `--fix 2=0.3` (solve with the same
    /// `--fix` to get a reachable problem).
    #[arg(long = "fix", value_name = "J=V", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Targets out of reach: the sampled position is pushed out along its ray by 1.2
    /// to 2 times the arm's reach (the largest |p| seen over 10 000 samples).
    #[arg(long)]
    unreachable: bool,
    /// Output CSV (`id, row, x, y, z, qw, qx, qy, qz`), or `-` for standard output;
    /// with `--joints`, the sampled joints go to `q1..qn` columns as well.
    #[arg(long)]
    out: PathBuf,
    /// Also write the sampled joint values (`q1..qn`).
    #[arg(long)]
    joints: bool,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
    #[command(flatten)]
    tool: crate::common::ToolArg,
    /// Only collision-free joints: with --spheres (and --world).
    #[command(flatten)]
    collision: crate::common::CollisionArgs,
    /// With a collision model: the most random configurations drawn for one pose
    /// before giving up (the poses found are kept in OUT.partial, and the run exits
    /// with 1).
    #[arg(long, default_value_t = antik::sample::DEFAULT_TRIES)]
    max_tries: usize,
    /// Several targets on a URDF tree: a link whose whole pose is a target
    /// (`LINK@REF`: in the frame of link REF), repeatable; the file's header then
    /// declares the targets, as `antik solve` reads them.
    #[arg(long, value_name = "LINK")]
    target: Vec<String>,
    /// Several targets: a link whose position alone is a target, repeatable.
    #[arg(long, value_name = "LINK")]
    target_position: Vec<String>,
    /// Several targets: a look-at goal, `LINK=AX,AY,AZ`, repeatable: its three
    /// columns are a point on the link's axis 1 from its origin (solve it with the
    /// same `--look-at`).
    #[arg(long, value_name = "LINK=AX,AY,AZ", allow_hyphen_values = true)]
    look_at: Vec<String>,
    /// Several targets: the root link at a random pose (within 1 of the origin, any
    /// rotation), for a floating-base solve.
    #[arg(long)]
    floating_base: bool,
}

/// `antik sample --target …`: rows of several targets on a URDF tree.
fn run_targets(a: &Args) -> anyhow::Result<()> {
    let conflicting = [
        (a.base.is_some() || a.tip.is_some(), "--base/--tip"),
        (a.near_limit > 0, "--near-limit"),
        (!a.fix.is_empty(), "--fix"),
        (a.unreachable, "--unreachable"),
        (
            a.collision.spheres.is_some() || a.collision.world.is_some(),
            "--spheres/--world",
        ),
    ];
    if let Some((_, f)) = conflicting.iter().find(|(g, _)| *g) {
        usage_bail!("{f} does not apply to several targets (--target) yet");
    }
    if antik::io::extension(std::path::Path::new(&a.robot)) != "urdf" {
        return Err(crate::bad_input(format!(
            "--target: {} is not a URDF (several targets are on a URDF tree)",
            antik::io::clip(&a.robot, 120)
        )));
    }
    let tree = antik::Tree::from_urdf(&a.robot)?;
    let mut targets = Vec::new();
    for (list, pose) in [(&a.target, true), (&a.target_position, false)] {
        for l in list {
            let (link, reference) = match l.split_once('@') {
                Some((x, r)) => (x, Some(r)),
                None => (l.as_str(), None),
            };
            let mut t = if pose {
                antik::Target::pose(link)
            } else {
                antik::Target::position(link)
            };
            if let Some(r) = reference {
                t = t.relative_to(r);
            }
            for (tl, p) in &a.tool.tool {
                if tl == link {
                    t = t.tool(*p);
                }
            }
            targets.push(t);
        }
    }
    for l in &a.look_at {
        let (link, axis) = crate::common::parse_look_at(l)?;
        let mut t = antik::Target::look_at(link, axis);
        for (tl, p) in &a.tool.tool {
            if tl == link {
                t = t.tool(*p);
            }
        }
        targets.push(t);
    }
    let opts = antik::TargetOptions {
        floating_base: a.floating_base,
        ..antik::TargetOptions::default()
    };
    let solver = antik::TargetSolver::new(&tree, &targets, &opts).map_err(crate::flag_error)?;
    let samples = solver.sample(a.poses, a.seed);
    let names = tree.joint_names();
    let joints = a.joints.then_some((names.as_slice(), a.floating_base));
    let (labels, whole) = (solver.labels(), solver.whole_poses());
    let write = |out: &mut dyn std::io::Write| {
        antik::io::targets::write_target_samples(&samples, labels, &whole, joints, out)
    };
    if a.out.as_os_str() == "-" {
        let mut out = std::io::BufWriter::new(std::io::stdout());
        write(&mut out).map_err(StdoutError)?;
        return Ok(());
    }
    check_output(&a.out, &[std::path::Path::new(&a.robot)])?;
    let mut output = Output::create(&a.out)?;
    let partial = output.partial().to_path_buf();
    let mut out = std::io::BufWriter::new(output.file());
    write(&mut out).map_err(|e| antik::Error::write(&partial, e))?;
    drop(out);
    output.finish()?;
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if !a.target.is_empty() || !a.target_position.is_empty() || !a.look_at.is_empty() {
        return run_targets(&a);
    }
    if a.floating_base {
        usage_bail!("--floating-base is for several targets (--target LINK …)");
    }
    let mut robot = a
        .tool
        .apply(Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?)?;
    let fixed = crate::common::parse_fixes(&a.fix)?;
    let mut sampler = Sampler::new(&robot, a.seed, a.near_limit, &fixed, a.unreachable)?;
    if a.max_tries == 0 {
        usage_bail!("--max-tries must be at least 1");
    }
    if let Some(c) = a.collision.load(&mut robot)? {
        // A link no free joint moves inside an obstacle: nothing is collision-free.
        let mut b = antik::Solver::builder(&robot)
            .backend(antik::Backend::Cpu)
            .collision(&c);
        for &(j, v) in &fixed {
            b = b.fix(j, v);
        }
        if let Some(why) = crate::common::fixed_collision(&b.build()?) {
            anyhow::bail!("{why}: no configuration is collision-free");
        }
        sampler = sampler.collision_free(&c).tries(a.max_tries);
    }
    // Fewer poses than asked: what was written stays where it is (standard output,
    // or OUT.partial, not renamed), and the run fails saying so.
    let short = |written: usize, at: &str| -> anyhow::Error {
        crate::Exit {
            code: crate::EXIT_RUNTIME,
            message: format!(
                "only {written} of {} collision-free poses found: one pose found no collision-free configuration in --max-tries {} random ones (the world leaves little free); the {written} are in {at}",
                a.poses, a.max_tries
            ),
        }
        .into()
    };
    if a.out.as_os_str() == "-" {
        let mut out = std::io::BufWriter::new(std::io::stdout());
        let written = write_poses(
            sampler.by_ref().take(a.poses),
            a.joints.then_some(robot.dof()),
            &mut out,
        )
        .map_err(StdoutError)?;
        if sampler.exhausted() {
            return Err(short(written, "standard output"));
        }
        return Ok(());
    }
    // The robot file is an input no output may replace; the poses go to OUT.partial
    // and get their name when complete.
    let path = std::path::Path::new(&a.robot);
    let mut inputs: Vec<&std::path::Path> = if path.is_file() { vec![path] } else { vec![] };
    inputs.extend(a.collision.inputs());
    check_output(&a.out, &inputs)?;
    let mut output = Output::create(&a.out)?;
    let partial = output.partial().to_path_buf();
    let mut out = std::io::BufWriter::new(output.file());
    let written = write_poses(
        sampler.by_ref().take(a.poses),
        a.joints.then_some(robot.dof()),
        &mut out,
    )
    .map_err(|e| antik::Error::write(&partial, e))?;
    drop(out);
    if sampler.exhausted() {
        return Err(short(written, &partial.display().to_string()));
    }
    output.finish()?;
    Ok(())
}
