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
}

pub fn run(a: Args) -> anyhow::Result<()> {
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
