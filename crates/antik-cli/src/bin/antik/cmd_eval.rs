//! `antik eval`.

use crate::common::SolveArgs;
use antik::{Robot, Solver};
use antik_cli::eval::eval;

/// `antik eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Robots (built-in names or files; repeatable, or `all` for every built-in).
    #[arg(long = "robot", default_values = ["puma560"])]
    robots: Vec<String>,
    /// Random reachable poses per robot.
    #[arg(long, default_value_t = 1000)]
    poses: usize,
    /// Seed of the poses.
    #[arg(long, default_value_t = 1)]
    pose_seed: u64,
    /// Backends (repeatable).
    #[arg(long = "backend", value_parser = crate::common::named::<antik::Backend>(), default_values = ["cpu"])]
    backends: Vec<antik::Backend>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Measure the recall of the distinct solutions (use with `--solutions all`)
    /// against a dense multistart of this many random f64 LM starts a pose.
    #[arg(long, value_name = "STARTS")]
    recall: Option<usize>,
    #[command(flatten)]
    solve: SolveArgs,
}

/// `f` on every robot with every backend asked for, in that order.
fn each<R>(
    a: &Args,
    robots: &[String],
    mut f: impl FnMut(&Solver) -> antik::Result<R>,
) -> anyhow::Result<Vec<R>> {
    let mut reports = Vec::new();
    for choice in &a.backends {
        for r in robots {
            let robot = a.solve.tool.apply(Robot::load(
                r,
                a.solve.base.as_deref(),
                a.solve.tip.as_deref(),
            )?)?;
            let solver = a.solve.builder(&robot)?.backend(*choice).build()?;
            if !a.json {
                warn!("antik: using {}", solver.backend_info());
            }
            reports.push(f(&solver)?);
        }
    }
    Ok(reports)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.poses == 0 {
        usage_bail!("--poses must be at least 1");
    }
    let robots: Vec<String> = if a.robots.iter().any(|r| r == "all") {
        Robot::builtin_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        a.robots.clone()
    };
    if let Some(starts) = a.recall {
        if starts == 0 {
            usage_bail!("--recall needs at least 1 start");
        }
        let reports = each(&a, &robots, |solver| {
            antik_cli::eval::recall(solver, a.poses, a.pose_seed, starts)
        })?;
        if a.json {
            outln!("{}", serde_json::to_string_pretty(&reports)?);
            return Ok(());
        }
        outln!(
            "{} random reachable poses per robot, {} solutions wanted; reference: {starts} random f64 LM starts a pose",
            a.poses,
            a.solve.solutions
        );
        outln!(
            "{:<10} {:>8} {:>8} {:>8} {:>7} {:>8} {:>10}",
            "robot",
            "known",
            "found",
            "recall",
            "most",
            "beyond",
            "poses/s"
        );
        for r in &reports {
            outln!(
                "{:<10} {:>8.3} {:>8.3} {:>7.2}% {:>7} {:>8.3} {:>10.0}",
                r.robot,
                r.known_mean,
                r.found_mean,
                100.0 * r.recall,
                r.most,
                r.beyond_reference_mean,
                r.poses_per_s
            );
        }
        return Ok(());
    }
    let reports = each(&a, &robots, |solver| eval(solver, a.poses, a.pose_seed))?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&reports)?);
        return Ok(());
    }
    outln!(
        "{} random reachable poses per robot; tolerances {:e} (position), {:e} rad",
        a.poses,
        a.solve.pos_tol,
        a.solve.rot_tol
    );
    outln!(
        "{:<10} {:<14} {:>9} {:>10} {:>10} {:>10} {:>10} {:>7} {:>7} {:>10}",
        "robot",
        "backend",
        "success",
        "pos p50",
        "pos p99",
        "rot p50",
        "rot p99",
        "it p50",
        "it p99",
        "poses/s"
    );
    for r in &reports {
        outln!(
            "{:<10} {:<14} {:>8.2}% {:>10.1e} {:>10.1e} {:>10.1e} {:>10.1e} {:>7.0} {:>7.0} {:>10.0}",
            r.robot,
            r.backend.split(':').next().unwrap_or(""),
            100.0 * r.success,
            r.pos_err.p50,
            r.pos_err.p99,
            r.rot_err.p50,
            r.rot_err.p99,
            r.iterations.p50,
            r.iterations.p99,
            r.poses_per_s
        );
    }
    Ok(())
}
