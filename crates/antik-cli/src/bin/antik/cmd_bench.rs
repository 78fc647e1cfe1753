//! `antik bench`.

use crate::common::{ClearArgs, CollisionArgs, ColonyArgs, make_device};
use antik::Robot;
use antik_cli::bench::{BenchRow, SolveTime, bench_backend, random_poses};
use antik_cli::experiment::Walk;

/// `antik bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot (built-in name or file).
    #[arg(long, default_value = "puma560")]
    robot: String,
    /// URDF: the chain's base link (default: the root).
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link (default: the single leaf).
    #[arg(long)]
    tip: Option<String>,
    #[command(flatten)]
    tool: crate::common::ToolArg,
    /// Problems (random reachable poses) in the batch.
    #[arg(long, default_value_t = 10_000)]
    problems: usize,
    /// Iterations per problem.
    #[arg(long, default_value_t = 20)]
    iters: usize,
    /// Backends to compare (repeatable): cpu, gpu, auto.
    #[arg(long = "backend", value_parser = crate::common::named::<antik::Backend>(), default_values = ["cpu", "gpu"])]
    backends: Vec<antik::Backend>,
    /// Repeats; the median wall time is reported.
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Seed of the poses and the colony.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Benchmark `solve` end to end (the memetic colony and the host's polish, with
    /// the `solve` defaults) at each of `--sizes`, instead of colony walk steps.
    #[arg(long)]
    solve: bool,
    /// Batch sizes for `--solve` [default: 1,100,10000,100000].
    #[arg(long, value_delimiter = ',')]
    sizes: Option<Vec<usize>>,
    #[command(flatten)]
    colony: ColonyArgs,
    /// `--solve` with a collision model: targets of collision-free joints, solved
    /// collision-free; the time in collision terms is reported apart.
    #[command(flatten)]
    collision: CollisionArgs,
    #[command(flatten)]
    clear: ClearArgs,
}

/// One `bench --solve` row.
#[derive(serde::Serialize)]
struct SolveRow {
    backend: String,
    poses: usize,
    seconds: f64,
    poses_per_s: f64,
    success: f64,
    split: SolveTime,
    /// Time in collision terms (centres, distances, penalty rows), summed over the
    /// threads and divided by their number.
    collision_s: f64,
}

fn run_solve(a: &Args) -> anyhow::Result<()> {
    let mut robot = load_robot(a)?;
    let collision = a.collision.load(&mut robot)?;
    let mut rows = Vec::new();
    for choice in &a.backends {
        let mut builder = antik::Solver::builder(&robot).backend(*choice);
        if let Some(c) = &collision {
            builder = builder.collision(c);
        }
        builder = a.clear.apply(builder);
        let solver = match builder.build() {
            Ok(s) => s,
            Err(e) => {
                warn!("antik: skipping {choice:?}: {e}");
                continue;
            }
        };
        if !a.json {
            warn!("antik: using {}", solver.backend_info());
        }
        for &n in a.sizes.as_deref().unwrap_or(&[1, 100, 10_000, 100_000]) {
            let poses = match &collision {
                Some(c) => antik_cli::bench::random_free_poses(&robot, c, n, a.seed)?,
                None => random_poses(&robot, n, a.seed),
            };
            let mut runs = Vec::new();
            let threads = rayon::current_num_threads() as f64;
            for _ in 0..a.repeat {
                let t0 = std::time::Instant::now();
                let (out, split) = solver.solve_poses_timed(&poses)?;
                let secs = t0.elapsed().as_secs_f64();
                let coll = split.collision.as_secs_f64() / threads;
                let ok = out.iter().filter(|o| o.converged()).count();
                runs.push((secs, ok, split, coll));
            }
            runs.sort_by(|x, y| x.0.total_cmp(&y.0));
            let (secs, ok, split, collision_s) = runs[runs.len() / 2];
            let n = poses.len();
            rows.push(SolveRow {
                backend: solver.backend_info().to_string(),
                poses: n,
                seconds: secs,
                poses_per_s: n as f64 / secs,
                success: ok as f64 / n as f64,
                split,
                collision_s,
            });
        }
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    outln!(
        "{:<40} {:>8} {:>9} {:>10} {:>8} | {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
        "backend",
        "poses",
        "wall s",
        "poses/s",
        "success",
        "dev %",
        "up %",
        "read %",
        "host %",
        "pol %",
        "coll %"
    );
    for r in &rows {
        let t = r.seconds.max(1e-12);
        let pc = |d: std::time::Duration| 100.0 * d.as_secs_f64() / t;
        outln!(
            "{:<40} {:>8} {:>9.4} {:>10.0} {:>7.2}% | {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1} {:>6.1}",
            r.backend,
            r.poses,
            r.seconds,
            r.poses_per_s,
            100.0 * r.success,
            pc(r.split.colony.walk),
            pc(r.split.colony.upload),
            pc(r.split.colony.readback),
            pc(r.split.colony.host),
            pc(r.split.polish),
            100.0 * r.collision_s / t
        );
    }
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.solve {
        if a.sizes.as_ref().is_some_and(|s| s.contains(&0)) || a.repeat == 0 {
            usage_bail!("--sizes and --repeat must be at least 1");
        }
        return run_solve(&a);
    }
    // Options of `--solve` mean nothing to the colony's walk steps.
    let given = [
        ("--sizes", a.sizes.is_some()),
        ("--spheres", a.collision.spheres.is_some()),
        ("--world", a.collision.world.is_some()),
        ("--no-self-collision", a.collision.no_self_collision),
        ("--margin", a.clear.margin.is_some()),
        ("--kernel-collision", a.clear.kernel_collision),
    ];
    if let Some((flag, _)) = given.iter().find(|(_, on)| *on) {
        usage_bail!(
            "{flag} is an option of `bench --solve` (without --solve, bench times the colony's walk steps)"
        );
    }
    let params = a.colony.params("tuned")?;
    if params.walk == Walk::Sequential {
        usage_bail!(
            "bench compares backends, which run synchronous walks; pick a synchronous preset or --walk synchronous"
        );
    }
    if a.problems == 0 || a.iters == 0 || a.repeat == 0 {
        usage_bail!("--problems, --iters and --repeat must be at least 1");
    }
    let robot = load_robot(&a)?;
    let mut rows: Vec<BenchRow> = Vec::new();
    for choice in &a.backends {
        let mut device = match make_device(*choice, a.json) {
            Ok(b) => b,
            Err(e) if *choice == antik::Backend::Gpu && a.backends.len() > 1 => {
                warn!("antik: skipping gpu: {e}");
                continue;
            }
            Err(e) => return Err(e),
        };
        let mut runs = Vec::new();
        for _ in 0..a.repeat {
            runs.push(bench_backend(
                &mut device,
                &robot,
                a.problems,
                &params,
                a.iters,
                a.seed,
            )?);
        }
        runs.sort_by(|x, y| x.seconds.total_cmp(&y.seconds));
        rows.push(runs[runs.len() / 2].clone());
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    outln!(
        "{} poses of {}, {} ants, {} iterations, {} columns, preset {}; median of {}",
        a.problems,
        robot.name(),
        params.ants,
        a.iters,
        rows.first().map(|r| r.columns).unwrap_or(0),
        params.preset,
        a.repeat
    );
    outln!(
        "{:<44} {:>9} {:>11} {:>12} {:>12} | {:>8} {:>8} {:>8} {:>8}",
        "backend",
        "wall s",
        "problems/s",
        "walks/s",
        "walks/walk-s",
        "walk %",
        "upload %",
        "read %",
        "host %"
    );
    for r in &rows {
        let total = r.seconds;
        let pct = |d: std::time::Duration| 100.0 * d.as_secs_f64() / total;
        outln!(
            "{:<44} {:>9.3} {:>11.0} {:>12.3e} {:>12.3e} | {:>8.1} {:>8.1} {:>8.1} {:>8.1}",
            r.backend,
            r.seconds,
            r.problems_per_s,
            r.walks_per_s,
            r.walks_per_walk_s,
            pct(r.split.walk),
            pct(r.split.upload),
            pct(r.split.readback),
            pct(r.split.host)
        );
    }
    Ok(())
}

/// The robot `--robot`, `--base`, `--tip` and `--tool` name.
fn load_robot(a: &Args) -> anyhow::Result<Robot> {
    a.tool
        .apply(Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?)
}
