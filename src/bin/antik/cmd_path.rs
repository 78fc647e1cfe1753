//! `antik path`: a Cartesian path planned whole (`Solver::plan_path`): every
//! waypoint's solutions a rung of a ladder graph, one chosen per waypoint by a
//! dynamic program, the fewest jumps first, then the least cost.

use crate::common::{CollisionArgs, SolveArgs};
use crate::plot::PlanRow;
use antik::io::output::check_output;
use antik::{Robot, StepCost};
use std::io::Write;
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
    Ok(match (a.cost.as_str(), &a.weights) {
        ("l2", None) => StepCost::L2,
        ("linf", None) => StepCost::Linf,
        ("weighted", Some(w)) => {
            let w: Vec<f64> = w
                .split(',')
                .map(|t| t.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| crate::usage(format!("--weights `{w}`: expected {dof} numbers")))?;
            if w.len() != dof || w.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                usage_bail!("--weights: need {dof} positive numbers, one a joint");
            }
            StepCost::Weighted(w)
        }
        ("weighted", None) => usage_bail!("--cost weighted needs --weights"),
        (_, Some(_)) if a.cost != "weighted" => usage_bail!("--weights needs --cost weighted"),
        (other, _) => usage_bail!("--cost `{other}`: expected l2, linf or weighted"),
    })
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if !(a.max_step.is_finite() && a.max_step > 0.0) {
        usage_bail!(
            "--max-step {}: must be a positive number",
            antik::io::num(a.max_step)
        );
    }
    let mut robot = Robot::load(&a.robot, a.solve.base.as_deref(), a.solve.tip.as_deref())?;
    let cost = step_cost(&a, robot.dof())?;
    let samples = match a.samples.as_str() {
        "all" => antik::MAX_SOLUTIONS,
        s => match s.parse::<usize>() {
            Ok(k) if (1..=antik::MAX_SOLUTIONS).contains(&k) => k,
            _ => usage_bail!(
                "--samples `{s}`: expected a number from 1 to {} or `all`",
                antik::MAX_SOLUTIONS
            ),
        },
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
    crate::common::write_out(&a.out, |out| write_plan(&records, &plan, robot.dof(), out))?;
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
    let mut s = antik::StateCost::default();
    let Some(text) = text else { return Ok(s) };
    let mut seen = Vec::new();
    for term in text.split(',') {
        let Some((name, w)) = term.split_once('=') else {
            usage_bail!("--state-cost `{term}`: expected TERM=WEIGHT");
        };
        let w: f64 = match w.trim().parse() {
            Ok(w) if f64::is_finite(w) && w >= 0.0 => w,
            _ => usage_bail!("--state-cost `{term}`: the weight must be a number ≥ 0"),
        };
        if seen.contains(&name.trim()) {
            usage_bail!("--state-cost `{}`: given twice", name.trim());
        }
        seen.push(name.trim());
        match name.trim() {
            "margin" => s.margin = w,
            "manipulability" => s.manipulability = w,
            "clearance" => s.clearance = w,
            other => {
                usage_bail!("--state-cost `{other}`: expected margin, manipulability or clearance")
            }
        }
    }
    Ok(s)
}

/// The free axis the options name, if any.
fn free_axis(a: &Args) -> anyhow::Result<Option<antik::FreeAxis>> {
    let Some(name) = &a.free_axis else {
        if a.free_range.is_some() || a.free_step.is_some() {
            usage_bail!("--free-range and --free-step need --free-axis");
        }
        return Ok(None);
    };
    let axis = match name.as_str() {
        "x" => [1.0, 0.0, 0.0],
        "y" => [0.0, 1.0, 0.0],
        "z" => [0.0, 0.0, 1.0],
        other => usage_bail!("--free-axis `{other}`: expected x, y or z"),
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

/// The plan's rows.
fn write_plan(
    records: &[antik::io::poses::PoseRecord],
    plan: &antik::PathPlan,
    n: usize,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let mut header = String::from("id,segment,step,jump,rung,status,free_angle");
    for k in 1..=n {
        header += &format!(",q{k}");
    }
    writeln!(out, "{header}")?;
    let p = &plan.plan;
    for (t, r) in records.iter().enumerate() {
        let status = match (&plan.q[t], &r.pose) {
            (Some(_), _) => "ok".to_string(),
            (None, Err(why)) => format!("invalid: {why}"),
            (None, Ok(_)) => "no-solution".to_string(),
        };
        let angle = plan.angle[t].map_or(String::new(), |v| v.to_string());
        let segment = p.segment[t].map_or(String::new(), |s| s.to_string());
        let mut line = format!(
            "{},{segment},{},{},{},{},{angle}",
            csv_field(&r.id),
            p.step[t],
            p.jump[t],
            plan.rungs[t],
            csv_field(&status)
        );
        match &plan.q[t] {
            Some(q) => q.iter().for_each(|v| line += &format!(",{v}")),
            None => (0..n).for_each(|_| line += ",nan"),
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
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

/// A CSV field, quoted where it needs to be.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Reads an `antik path` output for `robot`, every field checked: an error names
/// the file, the row and the column.
pub fn read_plan(robot: &Robot, file: &std::path::Path) -> anyhow::Result<Vec<PlanRow>> {
    let name = file.display();
    let bad = |m: String| crate::bad_input(format!("{name}: {m}"));
    let mut reader = csv::ReaderBuilder::new()
        .flexible(false)
        .from_path(file)
        .map_err(|e| bad(format!("cannot read it: {e}")))?;
    let headers = reader
        .headers()
        .map_err(|e| bad(format!("no header: {e}")))?
        .clone();
    let column = |c: &str| headers.iter().position(|h| h == c);
    let n = robot.dof();
    let (Some(jump), Some(segment)) = (column("jump"), column("segment")) else {
        return Err(bad(
            "no `jump` and `segment` columns: not an `antik path` output".into(),
        ));
    };
    let q: Vec<usize> = (1..=n)
        .map(|k| {
            column(&format!("q{k}")).ok_or_else(|| {
                bad(format!(
                    "no column `q{k}`: not a plan of {}'s {n} joints",
                    robot.name()
                ))
            })
        })
        .collect::<anyhow::Result<_>>()?;
    if column(&format!("q{}", n + 1)).is_some() {
        return Err(bad(format!(
            "a column `q{}`: a plan of more joints than {}'s {n}",
            n + 1,
            robot.name()
        )));
    }
    let mut rows = Vec::new();
    for (r, record) in reader.records().enumerate() {
        let at = |c: usize| format!("row {}, column `{}`", r + 1, &headers[c]);
        let record = record.map_err(|e| bad(format!("row {}: {e}", r + 1)))?;
        let values: Vec<f64> = q
            .iter()
            .map(|&c| {
                record[c]
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| bad(format!("{}: `{}` is no number", at(c), &record[c])))
            })
            .collect::<anyhow::Result<_>>()?;
        let jump = match record[jump].trim() {
            "true" => true,
            "false" => false,
            other => {
                return Err(bad(format!(
                    "{}: `{other}`: expected true or false",
                    at(jump)
                )));
            }
        };
        let segment = match record[segment].trim() {
            "" => None,
            s => Some(
                s.parse::<u64>()
                    .map_err(|_| bad(format!("{}: `{s}` is no segment number", at(segment))))?,
            ),
        };
        let solved = values.iter().all(|v| v.is_finite());
        if !solved && values.iter().any(|v| v.is_finite()) {
            return Err(bad(format!(
                "row {}: some joints are numbers, some not",
                r + 1
            )));
        }
        rows.push(PlanRow {
            q: solved.then_some(values),
            jump,
            segment,
        });
    }
    if rows.is_empty() {
        return Err(bad("no waypoints".into()));
    }
    Ok(rows)
}

/// `antik render --plan`: the plan file's joints over its waypoints, as SVG bytes.
pub fn plan_svg(
    robot: &Robot,
    file: &std::path::Path,
    out: &std::path::Path,
) -> anyhow::Result<Vec<u8>> {
    if out.as_os_str() != "-" {
        check_output(out, &[file])?;
    }
    let rows = read_plan(robot, file)?;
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
