//! `antik place`: where to put the robot for a set of task poses (a vote over a grid
//! of planar bases from a reachability map, the best confirmed by IK).

use crate::common::{CollisionArgs, SolveArgs};
use antik::Robot;
use antik::io::output::check_outputs;
use antik::place::{PlaceOptions, Placement};
use antik::reach::ReachMap;
use std::path::{Path, PathBuf};

/// `antik place`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name (any case), `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// The task poses, in the world frame (CSV, .npy or JSONL, as `antik solve`'s
    /// poses).
    #[arg(long)]
    tasks: PathBuf,
    /// The planar base's region: `x0,x1,y0,y1` (world frame).
    #[arg(long, value_name = "X0,X1,Y0,Y1", allow_hyphen_values = true)]
    region: String,
    /// The planar base's height [default: 0].
    #[arg(long, allow_hyphen_values = true, conflicts_with = "z_range")]
    z: Option<f64>,
    /// Heights searched: `a,b,s` (from a to b in steps of s).
    #[arg(long, value_name = "A,B,S", allow_hyphen_values = true)]
    z_range: Option<String>,
    /// Yaw angles searched: 2π·k/K for k in 0..K.
    #[arg(long, default_value_t = 8)]
    yaw_steps: usize,
    /// The grid's step in x and y [default: the map's voxel side].
    #[arg(long, allow_hyphen_values = true)]
    step: Option<f64>,
    /// A forward map of this robot (`antik reach`'s .npz, made with the same
    /// tolerances and without --world) [default: one built here with
    /// --map-resolution and --map-orientations].
    #[arg(long, value_name = "M.npz")]
    map: Option<PathBuf>,
    /// Voxel side of the map built without --map.
    #[arg(long, default_value_t = 0.05)]
    map_resolution: f64,
    /// Orientations per voxel of the map built without --map.
    #[arg(long, default_value_t = 50)]
    map_orientations: usize,
    /// Candidates confirmed by IK on every task (the best by the vote).
    #[arg(long, default_value_t = 10)]
    confirm: usize,
    /// Steps of the climb after the confirmation (0: none): the best confirmed
    /// candidate's grid neighbours (one step along x, y, yaw, z) confirmed by IK,
    /// the best of them taken while it reaches more tasks.
    #[arg(long, default_value_t = 8)]
    climb: usize,
    /// The arm's base in the planar base's frame: `x,y,z,qw,qx,qy,qz`.
    #[arg(long, value_name = "X,Y,Z,QW,QX,QY,QZ", allow_hyphen_values = true)]
    mount: Option<String>,
    /// The placement (.npz; written as `OUT.partial` until done).
    #[arg(long)]
    out: PathBuf,
    /// Also an SVG of the score over x–y at the best yaw and height, the tasks and
    /// the best base marked.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Backend of the IK.
    #[arg(long, value_parser = crate::common::named::<antik::Backend>(), default_value = "cpu")]
    backend: antik::Backend,
    /// Hold joint J (1-based) at value V: `--fix 1=0`.
    #[arg(long = "fix", value_name = "J=V", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// No summary on standard error.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    collision: CollisionArgs,
    #[command(flatten)]
    solve: SolveArgs,
}

/// `N` comma-separated numbers of option `name`.
fn numbers<const N: usize>(name: &str, s: &str, what: &str) -> anyhow::Result<[f64; N]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| crate::usage(format!("--{name} {s:?}: expected {what}")))?;
    let n = v.len();
    v.try_into()
        .map_err(|_| crate::usage(format!("--{name} {s:?}: expected {what}, got {n} values")))
}

/// The heights of `--z` or `--z-range`.
fn heights(a: &Args) -> anyhow::Result<Vec<f64>> {
    let Some(r) = &a.z_range else {
        return Ok(vec![a.z.unwrap_or(0.0)]);
    };
    let [lo, hi, s] = numbers::<3>("z-range", r, "three numbers a,b,s")?;
    antik::place::heights(lo, hi, s).map_err(|why| crate::usage(format!("--z-range {r:?}: {why}")))
}

/// `--mount` as a rigid transform.
fn mount(a: &Args) -> anyhow::Result<glam::DAffine3> {
    let Some(m) = &a.mount else {
        return Ok(glam::DAffine3::IDENTITY);
    };
    let v = numbers::<7>("mount", m, "seven numbers x,y,z,qw,qx,qy,qz")?;
    antik::io::poses::target_from_quat(&v)
        .map_err(|why| crate::usage(format!("--mount {m:?}: {why}")))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut robot = a.solve.tool.apply(Robot::load(
        &a.robot,
        a.solve.base.as_deref(),
        a.solve.tip.as_deref(),
    )?)?;
    let path = Path::new(&a.robot);
    let mut inputs: Vec<&Path> = if path.is_file() { vec![path] } else { vec![] };
    inputs.push(&a.tasks);
    inputs.extend(a.map.as_deref());
    inputs.extend(a.collision.inputs());
    crate::common::no_stdout_npz(&a.out, "place")?;
    let mut outputs = vec![("out", a.out.as_path())];
    outputs.extend(a.plot.as_deref().map(|p| ("plot", p)));
    check_outputs(&outputs, &inputs)?;
    let region = numbers::<4>("region", &a.region, "four numbers x0,x1,y0,y1")?;
    let opts = PlaceOptions {
        region,
        step: a.step,
        heights: heights(&a)?,
        yaw_steps: a.yaw_steps,
        mount: mount(&a)?,
        confirm: a.confirm,
        climb: a.climb,
    };
    let records = antik::io::poses::read_poses(&a.tasks)?;
    let mut tasks = Vec::with_capacity(records.len());
    for r in &records {
        match &r.pose {
            Ok(p) => tasks.push(*p),
            Err(why) => {
                return Err(crate::bad_input(format!(
                    "{}: {why} (every task must be a pose)",
                    a.tasks.display()
                )));
            }
        }
    }
    let collision = a.collision.load(&mut robot)?;
    let fixes = crate::common::parse_fixes(&a.fix)?;
    let mut b = a.solve.builder(&robot)?.backend(a.backend);
    for &(j, v) in &fixes {
        b = b.fix(j, v);
    }
    if let Some(c) = &collision {
        b = b.collision(c);
    }
    let solver = b.build()?;
    // Checked before any map is read or built.
    antik::place::BaseGrid::new(&opts, a.step.unwrap_or(a.map_resolution))?;
    let t0 = std::time::Instant::now();
    let (map, map_meta) = load_map(&a, &solver)?;
    let t_map = t0.elapsed().as_secs_f64();
    let placed = antik::place::place(&solver, &map, &tasks, &opts)?;
    if placed.candidates.first().is_none_or(|c| c.confirmed <= 0.0) {
        return Err(anyhow::anyhow!(
            "no base reaches any of the {} tasks: {} candidates voted, {} confirmed by IK, each 0 %; nothing written (widen --region or --z, or check the tasks against the robot's reach)",
            tasks.len(),
            placed.vote.score.len(),
            placed.candidates.len()
        ));
    }
    let meta = meta(&a, &robot, &solver, &opts, &map_meta);
    placed.write_npz(&a.out, robot.dof(), &meta)?;
    if let Some(p) = &a.plot {
        crate::plot::place_svg(&p.display().to_string(), &placed, &tasks, robot.name())?;
    }
    summary(&placed)?;
    if !a.quiet {
        let best = placed.candidates.first().map_or(String::new(), |c| {
            format!(
                "; best base x {} y {} yaw {} z {}: {:.1} % of {} tasks confirmed (the vote's estimate {:.1} %)",
                short(c.base[0]),
                short(c.base[1]),
                short(c.base[2]),
                short(c.base[3]),
                100.0 * c.confirmed,
                tasks.len(),
                100.0 * c.estimate
            )
        });
        warn!(
            "{} candidates ({} blocked by the world); map {:.2} s, vote {:.3} s, confirmation of {} by IK {:.2} s{best}",
            placed.vote.score.len(),
            placed.vote.blocked.iter().filter(|&&b| b).count(),
            t_map,
            placed.vote_seconds,
            placed.candidates.len(),
            placed.confirm_seconds
        );
    }
    Ok(())
}

/// The forward map: `--map`, checked against the solver, or one built here with
/// the map's defaults of `antik reach` (6 colony iterations, no collision model).
fn load_map(a: &Args, solver: &antik::Solver) -> anyhow::Result<(ReachMap, String)> {
    if let Some(p) = &a.map {
        let (map, meta) = ReachMap::read_npz(p)?;
        antik::reach::check_meta(&meta, solver, &p.display().to_string())?;
        return Ok((map, meta));
    }
    Ok(antik::place::default_map(
        solver,
        a.map_resolution,
        a.map_orientations,
    )?)
}

/// The placement's `meta`: the options as given, the robot, the map's own meta.
fn meta(
    a: &Args,
    robot: &Robot,
    solver: &antik::Solver,
    opts: &PlaceOptions,
    map_meta: &str,
) -> String {
    let m = opts.mount.to_cols_array();
    serde_json::json!({
        "robot": robot.name(),
        "source": a.robot,
        "dof": robot.dof(),
        "model": solver.model_key(),
        "tasks": a.tasks.display().to_string(),
        "region": opts.region,
        "step": a.step,
        "z": opts.heights,
        "yaw_steps": opts.yaw_steps,
        "mount": m,
        "confirm": opts.confirm,
        "climb": opts.climb,
        "map": a.map.as_ref().map(|p| p.display().to_string()),
        "map_meta": serde_json::from_str::<serde_json::Value>(map_meta).unwrap_or_default(),
        "pos_tol": a.solve.pos_tol,
        "rot_tol": a.solve.rot_tol,
        "tol": a.solve.tol.first(),
        "position_only": a.solve.position_only,
        "seed": a.solve.seed,
        "fix": a.fix,
        "spheres": a.collision.spheres,
        "world": a.collision.world,
        "antik": env!("CARGO_PKG_VERSION"),
    })
    .to_string()
}

/// A base coordinate for the summary line: three decimals, or a power of ten
/// where it is far from the metre scale.
fn short(v: f64) -> String {
    if v.abs() < 1e6 {
        format!("{v:.3}")
    } else {
        format!("{v:.3e}")
    }
}

/// The confirmed candidates as CSV on standard output, best first.
fn summary(p: &Placement) -> anyhow::Result<()> {
    let mut s = String::from("rank,x,y,yaw,z,score,estimate,confirmed\n");
    for (k, c) in p.candidates.iter().enumerate() {
        let [x, y, yaw, z] = c.base.map(antik::io::num);
        s += &format!(
            "{},{x},{y},{yaw},{z},{},{},{}\n",
            k + 1,
            antik::io::num(c.score),
            antik::io::num(c.estimate),
            antik::io::num(c.confirmed)
        );
    }
    out!("{s}");
    Ok(())
}
