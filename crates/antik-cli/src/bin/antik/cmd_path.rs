//! `antik path`: a Cartesian path planned whole (`Solver::plan_path`): every
//! waypoint's solutions a rung of a ladder graph, one chosen per waypoint by a
//! dynamic program, the fewest jumps first, then the least cost.

use crate::common::{CollisionArgs, SolveArgs};
use antik::{Robot, StepCost};
use std::path::PathBuf;

/// `antik path`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// The waypoints, in order (a pose file: CSV, `.npy` or JSON lines).
    #[arg(long)]
    poses: PathBuf,
    /// The planned path (CSV: `id, segment, step, jump, rung, status, free_angle,
    /// q1..qN`: the segment, the largest joint change from the waypoint before,
    /// whether that step is a jump, the rung's size, `ok`, `no-solution` or
    /// `invalid: …`, the free axis's angle; `-`: standard output).
    #[arg(long)]
    out: PathBuf,
    /// A jump is a step in which some joint moves more than this (rad, or robot
    /// units for a prismatic joint).
    #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
    max_step: f64,
    /// The cost of a step: `l2` (Euclidean joint distance), `linf` (largest joint
    /// change) or `weighted` (Euclidean with --weights).
    #[arg(long, default_value = "l2")]
    cost: String,
    /// With `--cost weighted`: one positive weight a joint, `W1,..,WN`.
    #[arg(long)]
    weights: Option<String>,
    /// Solutions a waypoint (the rung): a number, or `all` (every branch of an arm
    /// with a closed form; up to 64 distinct ones otherwise), each with its 2π
    /// copies inside the limits.
    #[arg(long, default_value = "all")]
    samples: String,
    /// With --spheres/--world: check every step at the joints between, every this
    /// much of the largest joint change (rad); a step that collides counts as a jump.
    #[arg(long, value_name = "STEP", allow_hyphen_values = true)]
    edge_check: Option<f64>,
    /// A tool axis (`x`, `y` or `z`) whose rotation is free: it is sampled at each
    /// waypoint over --free-range every --free-step.
    #[arg(long)]
    free_axis: Option<String>,
    /// With --free-axis: `FROM,TO` (rad) [default: -3.14159,3.14159].
    #[arg(long, allow_hyphen_values = true)]
    free_range: Option<String>,
    /// With --free-axis: the step between sampled angles (rad) [default: 0.1745, 10°].
    #[arg(long, allow_hyphen_values = true)]
    free_step: Option<f64>,
    /// Most memory the plan may take, in MiB (estimated before anything is
    /// allocated, from the waypoints, the solutions kept a waypoint and their 2π
    /// copies) [default: 4096, or what the machine has free if less].
    #[arg(long)]
    max_memory: Option<u64>,
    /// The robot's joints before the path, comma separated (its current state): the
    /// step from them to the first waypoint counts, so the plan starts at the
    /// branch and 2π copy nearest them [default: none; plans of equal cost then
    /// take the copies nearest zero].
    #[arg(long, allow_hyphen_values = true, value_name = "Q")]
    start: Option<String>,
    /// Whether a jump's step counts in the cost the plan minimises: `step` (a path
    /// that must jump jumps where it moves least) or `free` (the fewest jumps, then
    /// the other steps' cost; far faster where most steps jump).
    #[arg(long, default_value = "step", value_parser = crate::common::named::<antik::JumpCost>())]
    jump_cost: antik::JumpCost,
    /// A cost of each chosen solution added to the steps': `TERM=WEIGHT,..` with
    /// terms `margin` (1 − 2 × the margin to the limits), `manipulability`
    /// (1 / (1 + Yoshikawa's)) and `clearance` (max(0, 1 − clearance / 0.1); needs
    /// --spheres or --world), each in [0, 1].
    #[arg(long, value_name = "TERMS")]
    state_cost: Option<String>,
    /// Where the rungs are samples (no closed form): sweeps of smoothing of the
    /// chosen path along the self-motion and the free axis (0: none).
    #[arg(long, default_value_t = 30, allow_hyphen_values = true)]
    smooth: usize,
    /// Where the rungs are samples: fresh samples every N waypoints (1: every
    /// one), the solutions of the waypoint before carried on between them.
    #[arg(
        long,
        default_value_t = 10,
        value_name = "N",
        allow_hyphen_values = true
    )]
    resample: usize,
    #[command(flatten)]
    collision: CollisionArgs,
    #[command(flatten)]
    solve: SolveArgs,
}

/// The step cost the options name.
fn step_cost(a: &Args, dof: usize) -> anyhow::Result<StepCost> {
    // Weights are read only for the cost that takes them (the library refuses them
    // with any other).
    let weights = match &a.weights {
        None => None,
        Some(_) if !a.cost.eq_ignore_ascii_case("weighted") => Some(Vec::new()),
        Some(w) => {
            let w: Vec<f64> = w
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| crate::usage(format!("--weights `{w}`: expected {dof} numbers")))?;
            if w.len() != dof || w.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                usage_bail!("--weights: need {dof} positive numbers, one a joint");
            }
            Some(w)
        }
    };
    StepCost::named(&a.cost, weights).map_err(|e| {
        crate::usage(match e {
            antik::StepCostError::NoWeights => "--cost weighted needs --weights".into(),
            antik::StepCostError::Unused => "--weights needs --cost weighted".into(),
            antik::StepCostError::Unknown => {
                format!("--cost `{}`: expected l2, linf or weighted", a.cost)
            }
        })
    })
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if !(a.max_step.is_finite() && a.max_step > 0.0) {
        usage_bail!(
            "--max-step {}: must be a positive number",
            antik::io::num(a.max_step)
        );
    }
    let mut robot = a.solve.tool.apply(Robot::load(
        &a.robot,
        a.solve.base.as_deref(),
        a.solve.tip.as_deref(),
    )?)?;
    let cost = step_cost(&a, robot.dof())?;
    let samples = match a
        .samples
        .parse::<antik::Solutions>()
        .map(antik::Solutions::most)
    {
        Ok(k) if (1..=antik::MAX_SOLUTIONS).contains(&k) => k,
        _ => usage_bail!(
            "--samples `{}`: expected a number from 1 to {} or `all`",
            a.samples,
            antik::MAX_SOLUTIONS
        ),
    };
    let path = std::path::Path::new(&a.robot);
    let mut inputs: Vec<&std::path::Path> = if path.is_file() { vec![path] } else { vec![] };
    inputs.push(&a.poses);
    inputs.extend(a.collision.inputs());
    crate::common::check_out(&a.out, &inputs)?;
    let collision = a.collision.load(&mut robot)?;
    let mut b = a.solve.builder(&robot)?.backend(antik::Backend::Cpu);
    b = if samples == antik::MAX_SOLUTIONS {
        b.all_solutions()
    } else {
        b.solutions(samples)
    };
    if let Some(c) = &collision {
        b = b.collision(c);
    }
    let solver = b.build()?;
    crate::common::warn_fixed_collision(&solver);
    let records = antik::io::poses::read_poses(&a.poses)?;
    // A row that is no pose (NaN, not rigid) is invalid and splits the path there.
    let targets: Vec<Option<glam::DAffine3>> = records
        .iter()
        .map(|r| r.pose.as_ref().ok().copied())
        .collect();
    let opts = path_options(&a, cost, robot.dof())?;
    if a.resample == 0 {
        usage_bail!("--resample 0: expected 1 (every waypoint) or more");
    }
    if a.edge_check.is_some() && collision.is_none() {
        usage_bail!("--edge-check needs --spheres or --world");
    }
    if opts.state.clearance > 0.0 && collision.is_none() {
        usage_bail!("--state-cost clearance needs --spheres or --world");
    }
    let bar = progress_bar(targets.len());
    let plan = solver.plan_poses_with(&targets, &opts, &mut |done, _| {
        bar.set_position(done as u64)
    })?;
    bar.finish_and_clear();
    if plan.q.iter().all(Option::is_none) {
        return Err(nothing_solved(&a.poses, &records));
    }
    crate::common::write_out(&a.out, |out| {
        antik::io::plan::write_plan(&records, &plan, robot.dof(), out)
    })?;
    let p = &plan.plan;
    let starts: Vec<&str> = (0..records.len())
        .filter(|&t| p.segment[t].is_some() && (t == 0 || p.segment[t] != p.segment[t - 1]))
        .map(|t| records[t].id.as_str())
        .collect();
    let state = if opts.state == antik::StateCost::default() {
        String::new()
    } else {
        format!(", state cost {}", antik::io::num(p.state))
    };
    eprintln!(
        "antik path: {} waypoints, {} without a solution; {} jumps, {} segments (starting at {}); cost {}{state}",
        records.len(),
        p.choice.iter().filter(|c| c.is_none()).count(),
        p.jumps,
        p.segments,
        antik::io::clip(&starts.join(", "), 300),
        antik::io::num(p.cost)
    );
    Ok(())
}

/// The options of the plan from the command line's.
fn path_options(a: &Args, cost: antik::StepCost, dof: usize) -> anyhow::Result<antik::PathOptions> {
    Ok(antik::PathOptions {
        max_step: a.max_step,
        cost,
        edge_check: a.edge_check,
        free_axis: free_axis(a)?,
        state: state_cost(a.state_cost.as_deref())?,
        smooth: a.smooth,
        resample: a.resample,
        max_memory: a
            .max_memory
            .map_or_else(antik::reach::default_max_memory, |m| {
                m.saturating_mul(1 << 20)
            }),
        start: a
            .start
            .as_deref()
            .map(|q| crate::common::parse_q(q, "start", dof))
            .transpose()?,
        jump_cost: a.jump_cost,
    })
}

/// A progress bar on a terminal (a long plan, with edge checks and a free axis,
/// takes a minute); hidden otherwise.
fn progress_bar(waypoints: usize) -> indicatif::ProgressBar {
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::new(waypoints as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} waypoints, {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// The state cost `--state-cost` names.
fn state_cost(text: Option<&str>) -> anyhow::Result<antik::StateCost> {
    text.map_or(Ok(antik::StateCost::default()), |t| {
        t.parse()
            .map_err(|why| crate::usage(format!("--state-cost {why}")))
    })
}

/// The free axis the options name, if any.
fn free_axis(a: &Args) -> anyhow::Result<Option<antik::FreeAxis>> {
    let Some(name) = &a.free_axis else {
        if a.free_range.is_some() || a.free_step.is_some() {
            usage_bail!("--free-range and --free-step need --free-axis");
        }
        return Ok(None);
    };
    let Some(axis) = antik::FreeAxis::axis_named(name) else {
        usage_bail!("--free-axis `{name}`: expected x, y or z");
    };
    let range = match &a.free_range {
        None => [-std::f64::consts::PI, std::f64::consts::PI],
        Some(r) => {
            // Every part a number: junk is an error, not skipped.
            let v: Result<Vec<f64>, _> = r.split(',').map(|t| t.trim().parse::<f64>()).collect();
            match v.as_deref() {
                Ok(&[x, y]) if x.is_finite() && y.is_finite() && x <= y => [x, y],
                _ => {
                    usage_bail!("--free-range `{r}`: expected FROM,TO (two numbers) with FROM ≤ TO")
                }
            }
        }
    };
    let step = a.free_step.unwrap_or(10f64.to_radians());
    if !(step.is_finite() && step > 0.0) {
        usage_bail!("--free-step: must be a positive angle");
    }
    Ok(Some(antik::FreeAxis { axis, range, step }))
}

/// The error of a path of which no waypoint has a solution: bad input (exit 3)
/// where every row is no pose, otherwise no solution (exit 1).
fn nothing_solved(
    file: &std::path::Path,
    records: &[antik::io::poses::PoseRecord],
) -> anyhow::Error {
    let invalid: Vec<&String> = records
        .iter()
        .filter_map(|r| r.pose.as_ref().err())
        .collect();
    let why = match invalid.first() {
        Some(e) => format!(", {} of them no pose; the first: {e}", invalid.len()),
        None => String::new(),
    };
    let message = format!(
        "{}: no waypoint of the path has a solution ({} rows{why})",
        file.display(),
        records.len()
    );
    if invalid.len() == records.len() {
        crate::bad_input(message)
    } else {
        anyhow::anyhow!(message)
    }
}
