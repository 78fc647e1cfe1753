//! `antik reach`: a reachability map, voxels × orientations, to `.npz` (and an SVG).

use crate::common::{CollisionArgs, SolveArgs};
use antik::Robot;
use antik::io::output::Output;
use antik::io::output::check_outputs;
use antik::reach::{ReachMap, ReachOptions, reach_map_from};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `antik reach`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name (any case), `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// Voxel side (robot units, metres for the built-ins).
    #[arg(long, default_value_t = 0.05)]
    resolution: f64,
    /// Orientations per voxel (a super-Fibonacci spiral over SO(3), the same at every
    /// voxel).
    #[arg(long, default_value_t = 50)]
    orientations: usize,
    /// The grid's extent: `xmin,xmax,ymin,ymax,zmin,zmax` [default: the arm's reach
    /// about its first joint].
    #[arg(
        long,
        value_name = "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX",
        allow_hyphen_values = true
    )]
    bounds: Option<String>,
    /// Keep every query's solution (`q`, NaN where none) in the map.
    #[arg(long)]
    keep_solutions: bool,
    /// Solve every voxel on its own (no seeds from the neighbouring voxels).
    #[arg(long)]
    no_neighbours: bool,
    /// Voxels solved together (seeds come from earlier blocks).
    #[arg(long, default_value_t = 64)]
    block: usize,
    /// The map (`.npz`; written as `OUT.partial` until done).
    #[arg(long)]
    out: PathBuf,
    /// Also an SVG of the reachability index: z-slices and the x–y projection of the
    /// maximum.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Backend.
    #[arg(long, value_parser = crate::common::named::<antik::Backend>(), default_value = "cpu")]
    backend: antik::Backend,
    /// Hold joint J (1-based) at value V: `--fix 1=0`.
    #[arg(long = "fix", value_name = "J=V", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// After the map: check up to this many reached queries (their kept solution
    /// inside the limits, meeting the target, collision-free with a collision model;
    /// with --keep-solutions only), unreached queries of boundary voxels and rejected
    /// queries (a dense multistart of --check-starts f64 LM runs each, with the map's
    /// tolerances and collision model), and print what was confirmed and what the
    /// map missed.
    #[arg(long, value_name = "SAMPLES")]
    check: Option<usize>,
    /// Random f64 LM starts a query of --check's multistart (at least 1).
    #[arg(long, default_value_t = 200, requires = "check")]
    check_starts: usize,
    /// Most memory the map may take, in MiB (estimated before anything is
    /// allocated, from the voxels, the orientations, --keep-solutions and --block)
    /// [default: 4096, or what the machine has free if less].
    #[arg(long)]
    max_memory: Option<u64>,
    /// Continue an interrupted run from `OUT.partial` (same options): the segments
    /// it finished are kept, the others solved (the map equals an uninterrupted
    /// one's).
    #[arg(long)]
    resume: bool,
    /// No progress bar, no summary.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    collision: CollisionArgs,
    #[command(flatten)]
    solve: SolveArgs,
}

/// `--bounds` as six numbers.
fn parse_bounds(s: &str) -> anyhow::Result<[f64; 6]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| crate::usage(format!("--bounds {s:?}: expected six numbers")))?;
    match v.try_into() {
        Ok(b) => Ok(b),
        Err(v) => Err(crate::usage(format!(
            "--bounds {s:?}: expected six numbers xmin,xmax,ymin,ymax,zmin,zmax, got {}",
            v.len()
        ))),
    }
}

pub fn run(mut a: Args) -> anyhow::Result<()> {
    let (robot, solver, opts, cancel) = setup(&mut a)?;
    if !a.quiet {
        warn!("antik: using {}", solver.backend_info());
    }
    let _ = ctrlc::set_handler({
        let c = cancel.clone();
        move || c.store(true, Ordering::SeqCst)
    });
    let meta = meta(&a, &robot, &solver, &opts)?;
    let (mut out, map, done) = checkpoint(&a, &solver, &opts, &meta)?;
    let t0 = std::time::Instant::now();
    let map = build(&a, &solver, &opts, &mut out, map, done, &cancel)?;
    let secs = t0.elapsed().as_secs_f64();
    map.write_npz_into(&mut out, &meta)?;
    out.finish()?;
    if let Some(p) = &a.plot {
        crate::plot::reach_svg(&p.display().to_string(), &map, robot.name())?;
    }
    if !a.quiet {
        let q = map.queries();
        warn!(
            "{} voxels × {} orientations = {q} queries: {} rejected early, {} solved ({} seeded by a neighbour), {} reached ({:.2} %); {:.1} s, {:.0} queries/s",
            map.centers.len(),
            map.orientations.len(),
            map.rejected_count(),
            map.solved,
            map.seeded,
            map.reached_count(),
            100.0 * map.reached_count() as f64 / q.max(1) as f64,
            secs,
            q as f64 / secs
        );
    }
    if let Some(n) = a.check {
        report(&antik::reach::reach_check(
            &solver,
            &map,
            n,
            a.check_starts,
            a.solve.seed,
        ))?;
    }
    Ok(())
}

/// The robot, the solver, the map's options and the cancel flag of `a`, checked
/// (its paths against one another before any work).
fn setup(a: &mut Args) -> anyhow::Result<(Robot, antik::Solver, ReachOptions, Arc<AtomicBool>)> {
    if a.block == 0 {
        usage_bail!("--block must be at least 1");
    }
    let mut robot = a.solve.tool.apply(Robot::load(
        &a.robot,
        a.solve.base.as_deref(),
        a.solve.tip.as_deref(),
    )?)?;
    let path = std::path::Path::new(&a.robot);
    let mut inputs: Vec<&std::path::Path> = if path.is_file() { vec![path] } else { vec![] };
    inputs.extend(a.collision.inputs());
    crate::common::no_stdout_npz(&a.out, "reach")?;
    let mut outputs = vec![("out", a.out.as_path())];
    outputs.extend(a.plot.as_deref().map(|p| ("plot", p)));
    check_outputs(&outputs, &inputs)?;
    if a.check.is_some() && a.check_starts == 0 {
        usage_bail!("--check-starts must be at least 1");
    }
    let opts = ReachOptions {
        max_memory: a
            .max_memory
            .map_or_else(antik::reach::default_max_memory, |m| {
                m.saturating_mul(1 << 20)
            }),
        resolution: a.resolution,
        orientations: a.orientations,
        bounds: a.bounds.as_deref().map(parse_bounds).transpose()?,
        keep_solutions: a.keep_solutions,
        neighbours: !a.no_neighbours,
        block: a.block,
        part: None,
    };
    a.solve.max_iter = Some(a.solve.max_iter.unwrap_or(6));
    let collision = a.collision.load(&mut robot)?;
    let cancel = Arc::new(AtomicBool::new(false));
    let mut b = a
        .solve
        .builder(&robot)?
        .backend(a.backend)
        .cancel(cancel.clone());
    for (j, v) in crate::common::parse_fixes(&a.fix)? {
        b = b.fix(j, v);
    }
    if let Some(c) = &collision {
        b = b.collision(c);
    }
    let solver = b.build()?;
    crate::common::warn_fixed_collision(&solver);
    Ok((robot, solver, opts, cancel))
}

/// The map's description (the `.npz`'s `meta`) and the partial's fingerprint: the
/// options as given and the map's fingerprint (robot, collision model, options).
fn meta(
    a: &Args,
    robot: &Robot,
    solver: &antik::Solver,
    opts: &ReachOptions,
) -> anyhow::Result<String> {
    let mut m = serde_json::json!({
        "robot": robot.name(),
        "source": a.robot,
        "dof": robot.dof(),
        "resolution": a.resolution,
        "orientations": a.orientations,
        "bounds": opts.bounds,
        "block": a.block,
        "neighbours": !a.no_neighbours,
        "keep_solutions": a.keep_solutions,
        "pos_tol": a.solve.pos_tol,
        "rot_tol": a.solve.rot_tol,
        "tol": a.solve.tol.first(),
        "position_only": a.solve.position_only,
        "max_iter": a.solve.max_iter,
        "ants": a.solve.ants,
        "starts": format!("{:?}", a.solve.starts),
        "seed": a.solve.seed,
        "fix": a.fix,
        "spheres": a.collision.spheres,
        "world": a.collision.world,
        "max_memory": a.max_memory,
        "antik": env!("CARGO_PKG_VERSION"),
        "fingerprint": ReachMap::fingerprint_for(solver, opts)?,
    });
    // What `antik place` checks: the robot's model, the tolerances, the world.
    if let Some(o) = m.as_object_mut() {
        o.extend(antik::reach::solver_meta(solver));
    }
    Ok(m.to_string())
}

/// The map's remaining segments solved, a checkpoint line in `out` after each, with
/// a progress bar; Ctrl-C (`cancel`) ends the run with the finished segments kept.
fn build(
    a: &Args,
    solver: &antik::Solver,
    opts: &ReachOptions,
    out: &mut Output,
    map: ReachMap,
    done: usize,
    cancel: &AtomicBool,
) -> anyhow::Result<ReachMap> {
    let segments = map.segments(opts).len();
    let bar = if a.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(0);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} queries, {per_sec}, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let partial = out.partial().display().to_string();
    let mut written = done;
    let file = out.file();
    let built = reach_map_from(
        solver,
        opts,
        map,
        done,
        &mut |m, voxels| {
            use std::io::Write;
            let line = m.segment_line(written, voxels);
            writeln!(file, "{line}")
                .and_then(|()| file.flush())
                .map_err(|e| antik::Error::write(&partial, e))?;
            written += 1;
            Ok(())
        },
        &mut |d, total| {
            bar.set_length(total as u64);
            bar.set_position(d as u64);
            !cancel.load(Ordering::SeqCst)
        },
    );
    bar.finish_and_clear();
    match built {
        Err(antik::Error::Interrupted) => Err(crate::Exit {
            code: crate::EXIT_INTERRUPTED,
            message: format!(
                "interrupted: {written} of {segments} segments are in {partial}; run again with --resume to continue"
            ),
        }
        .into()),
        r => Ok(r?),
    }
}

/// `--check`'s report on standard output.
fn report(c: &antik::reach::ReachCheck) -> anyhow::Result<()> {
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    let (clear, free) = if c.collision {
        (" collision-free", ", collision-free")
    } else {
        ("", "")
    };
    if c.solutions_kept {
        outln!(
            "reached, confirmed by FK within the tolerances and the limits{free}: {}/{} ({:.2} %)",
            c.reached_confirmed,
            c.reached_checked,
            pct(c.reached_confirmed, c.reached_checked)
        );
    } else {
        outln!(
            "reached: not checked, the map keeps no solutions (run with --keep-solutions to check them)"
        );
    }
    outln!(
        "unreached in boundary voxels, solved{clear} by {} random f64 LM starts: {}/{} ({:.2} %)",
        c.starts,
        c.boundary_solved,
        c.boundary_checked,
        pct(c.boundary_solved, c.boundary_checked)
    );
    outln!(
        "rejected early, solved{clear} by {} random f64 LM starts: {}/{}",
        c.starts,
        c.rejected_solved,
        c.rejected_checked
    );
    Ok(())
}

/// The run's output: afresh (its fingerprint `meta` beside it), or with `--resume`
/// the partial of an interrupted run of the same map (the same fingerprint: robot,
/// collision model and options, by content), its finished segments restored into
/// the map and checked ([`ReachMap::restore`]; a torn last line is dropped).
/// Returns the output, the map and the segments it holds.
fn checkpoint(
    a: &Args,
    solver: &antik::Solver,
    opts: &ReachOptions,
    meta: &str,
) -> anyhow::Result<(Output, ReachMap, usize)> {
    use std::io::{Read, Seek, SeekFrom};
    let resumed = if a.resume {
        Output::resume(&a.out)?
    } else {
        None
    };
    let Some(mut out) = resumed else {
        if a.resume && !a.quiet {
            warn!(
                "antik: no partial of {} to resume; starting afresh",
                a.out.display()
            );
        }
        let map = ReachMap::empty(solver, opts)?;
        let out = Output::create(&a.out)?;
        out.write_meta(meta)?;
        return Ok((out, map, 0));
    };
    let partial = out.partial().display().to_string();
    let Some(old) = Output::read_meta(&a.out)? else {
        return Err(crate::bad_input(format!(
            "--resume: {partial} has no fingerprint beside it ({partial}.meta), so what it holds cannot be trusted; run without --resume to start afresh"
        )));
    };
    if let Some(why) = meta_difference(&old, meta) {
        return Err(crate::bad_input(format!(
            "--resume: {partial} was written for another map ({why}); run without --resume to start afresh"
        )));
    }
    let mut text = String::new();
    out.file()
        .read_to_string(&mut text)
        .map_err(|e| antik::Error::write(&partial, e))?;
    let (map, done, kept) = ReachMap::restore(solver, opts, &partial, &text)?;
    let segments = map.segments(opts).len();
    let f = out.file();
    f.set_len(kept as u64)
        .and_then(|()| f.seek(SeekFrom::End(0)).map(|_| ()))
        .map_err(|e| antik::Error::write(&partial, e))?;
    if !a.quiet {
        warn!("antik: resuming {partial}: {done} of {segments} segments done");
    }
    Ok((out, map, done))
}

/// Why the fingerprint `old` of a partial is not this run's `new` (`None`: the
/// same map): the map's fingerprint (the robot's model, the collision model and
/// the options, by content) or antik's version, with the described options that
/// differ named.
fn meta_difference(old: &str, new: &str) -> Option<String> {
    let (Ok(a), Ok(b)) = (
        serde_json::from_str::<serde_json::Value>(old),
        serde_json::from_str::<serde_json::Value>(new),
    ) else {
        return Some("its fingerprint file is unreadable".into());
    };
    if a.get("fingerprint") == b.get("fingerprint") && a.get("antik") == b.get("antik") {
        return None;
    }
    let show = |v: Option<&serde_json::Value>| {
        antik::io::clip(&v.map_or("none".into(), |v| v.to_string()), 60)
    };
    let named: Vec<String> = b
        .as_object()
        .into_iter()
        .flat_map(|o| o.keys())
        .filter(|k| !["fingerprint", "max_memory"].contains(&k.as_str()))
        .filter(|k| a.get(k.as_str()) != b.get(k.as_str()))
        .map(|k| {
            format!(
                "{k}: {} there, {} here",
                show(a.get(k.as_str())),
                show(b.get(k.as_str()))
            )
        })
        .collect();
    Some(if named.is_empty() {
        "the robot's model, the collision model or the options that change answers differ".into()
    } else {
        format!("the options differ: {}", named.join("; "))
    })
}
