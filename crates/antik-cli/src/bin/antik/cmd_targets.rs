//! `antik solve` with several targets on a URDF tree: the pose file's header (or
//! its first JSON line) declares the targets; the robot is loaded whole; rows are
//! solved by [`antik::TargetSolver`] batch by batch and written as they come.

use super::Args;
use crate::{EXIT_INPUT, Exit, bad_input};
use antik::io::output::check_output;
use antik::io::targets::{TargetFormat, TargetReader, TargetRecord, TargetRow, TargetWriter};
use antik::{Target, TargetOptions, TargetSolver, Tree};
use std::path::Path;
use std::time::Instant;

/// The target file when this run is one of several targets: a URDF robot with no
/// `--tip` or `--base`, and a pose file whose header declares targets (or
/// `--floating-base`, which needs both).
pub fn request(a: &Args) -> anyhow::Result<Option<TargetReader>> {
    let urdf = antik::io::extension(Path::new(&a.robot)) == "urdf";
    if a.floating_base && !urdf {
        return Err(bad_input(format!(
            "--floating-base: {} is not a URDF (a floating base is the root link of a URDF tree)",
            antik::io::clip(&a.robot, 120)
        )));
    }
    if !urdf || a.solve.tip.is_some() || a.solve.base.is_some() {
        if a.floating_base {
            usage_bail!("--floating-base solves a whole tree: leave out --base and --tip");
        }
        refuse_tree_options(a)?;
        return Ok(None);
    }
    let reader = TargetReader::open(&a.poses)?;
    if reader.is_none() && a.floating_base {
        return Err(bad_input(format!(
            "{}: --floating-base needs targets declared by the header (`<link>.x,<link>.y,…`)",
            a.poses.display()
        )));
    }
    if reader.is_none() {
        refuse_tree_options(a)?;
    }
    Ok(reader)
}

/// The options of several targets, refused on a one-pose run.
fn refuse_tree_options(a: &Args) -> anyhow::Result<()> {
    if !a.look_at.is_empty() {
        usage_bail!(
            "--look-at is for several targets on a URDF tree (a pose file that declares them)"
        );
    }
    if a.posture.is_some() || a.posture_weight.is_some() {
        usage_bail!(
            "--posture is for several targets on a URDF tree (a pose file that declares them)"
        );
    }
    if !a.weight.is_empty() {
        usage_bail!(
            "--weight is for several targets on a URDF tree (a pose file that declares them)"
        );
    }
    Ok(())
}

/// Options of a one-pose run that several targets do not take yet: an error names
/// the first given.
fn refuse_chain_options(a: &Args) -> anyhow::Result<()> {
    let given: [(bool, &str); 11] = [
        (!a.collision.hold.is_empty(), "--hold"),
        (a.solve.solutions != 1, "--solutions"),
        (a.prefer != antik::Prefer::First, "--prefer"),
        (!a.fix.is_empty(), "--fix"),
        (a.resume, "--resume"),
        (a.seeds.is_some(), "--seeds"),
        (a.reference.is_some(), "--reference"),
        (a.budget_ms.is_some(), "--budget-ms"),
        (
            a.collision.spheres.is_some() || a.collision.world.is_some(),
            "--spheres/--world",
        ),
        (
            a.format == antik::io::solutions::SolutionFormat::Npy,
            "--format npy",
        ),
        (
            a.solve.position_only,
            "--position-only (declare position targets by their columns)",
        ),
    ];
    if let Some((_, flag)) = given.iter().find(|(g, _)| *g) {
        usage_bail!(
            "{flag} is not supported with several targets on a tree yet (this run's pose file declares targets)"
        );
    }
    Ok(())
}

/// The targets the file declares, with `--pos-tol`/`--rot-tol`, each `--tol
/// LABEL=…`, `--weight LABEL=W` and `--tool LINK=…` applied; an option naming no
/// declared target is an error.
fn targets(a: &Args, reader: &TargetReader) -> anyhow::Result<Vec<Target>> {
    let mut ts: Vec<Target> = reader
        .targets
        .iter()
        .map(|d| {
            let t = if d.pose {
                Target::pose(&d.link)
            } else {
                Target::position(&d.link)
            };
            let t = t.tol(a.solve.pos_tol, a.solve.rot_tol);
            match &d.reference {
                Some(r) => t.relative_to(r),
                None => t,
            }
        })
        .collect();
    let labels: Vec<String> = ts.iter().map(Target::label).collect();
    let find = |label: &str, flag: &str| -> anyhow::Result<usize> {
        labels.iter().position(|l| l == label).ok_or_else(|| {
            crate::usage(format!(
                "--{flag} {label}: no such target in {} (targets: {})",
                a.poses.display(),
                antik::io::clip(&labels.join(", "), 300)
            ))
        })
    };
    for s in &a.look_at {
        let (label, axis) = crate::common::parse_look_at(s)?;
        let k = find(label, "look-at")?;
        if reader.targets[k].pose || reader.targets[k].reference.is_some() {
            usage_bail!(
                "--look-at {label}: the file's target `{label}` must be a position (three columns) in the root's frame"
            );
        }
        ts[k] =
            Target::look_at(&reader.targets[k].link, axis).tol(a.solve.pos_tol, a.solve.rot_tol);
    }
    for s in &a.solve.tol {
        let (label, v) = crate::common::labelled(s, "tol")?;
        let k = find(label, "tol")?;
        ts[k] = match *v.as_slice() {
            [p, r] => ts[k].clone().tol(p, r),
            [x, y, z, rx, ry, rz] => ts[k].clone().axis_tol([x, y, z, rx, ry, rz]),
            _ => usage_bail!(
                "--tol `{}`: expected LINK=POS,ROT or LINK=X,Y,Z,RX,RY,RZ",
                antik::io::clip(s, 80)
            ),
        };
    }
    for s in &a.weight {
        let (label, v) = crate::common::labelled(s, "weight")?;
        let k = find(label, "weight")?;
        let &[w] = v.as_slice() else {
            usage_bail!("--weight `{}`: expected LINK=W", antik::io::clip(s, 80));
        };
        ts[k] = ts[k].clone().weight(w);
    }
    for (link, pose) in &a.solve.tool.tool {
        let mut used = false;
        for (t, d) in ts.iter_mut().zip(&reader.targets) {
            if &d.link == link {
                *t = t.clone().tool(*pose);
                used = true;
            }
        }
        if !used {
            usage_bail!(
                "--tool {link}=…: no target of {} is on link `{link}`",
                a.poses.display()
            );
        }
    }
    Ok(ts)
}

/// `--posture` and `--posture-weight`.
fn posture(a: &Args, n: usize) -> anyhow::Result<Option<antik::Posture>> {
    let Some(p) = &a.posture else {
        if a.posture_weight.is_some() {
            usage_bail!("--posture-weight needs --posture");
        }
        return Ok(None);
    };
    let reference = match p.as_str() {
        "middle" => None,
        q => Some(crate::common::parse_q(q, "posture", n)?),
    };
    let weight = match a.posture_weight.as_deref() {
        None => Vec::new(),
        Some(w) if !w.contains(',') => {
            let v: f64 = w
                .trim()
                .parse()
                .map_err(|_| crate::usage(format!("--posture-weight `{w}`: not a number")))?;
            vec![v; n]
        }
        Some(w) => crate::common::parse_q(w, "posture-weight", n)?,
    };
    Ok(Some(antik::Posture {
        reference,
        weight,
        rounds: 20,
    }))
}

/// The summary's counts.
#[derive(Default)]
struct Tally {
    rows: usize,
    invalid: usize,
    ok: usize,
    starts: usize,
    iterations: usize,
    pos: Vec<f64>,
    rot: Vec<f64>,
}

impl Tally {
    /// The summary line.
    fn print(&mut self, out: &str, secs: f64) {
        let solved = (self.rows - self.invalid).max(1) as f64;
        warn!(
            "antik: {} rows ({} invalid), {}/{} converged ({:.2}%), {:.2} starts and {:.1} iterations a row, median of the largest pos_err {:.1e}, rot_err {:.1e}, {:.2} s, {:.0} rows/s -> {out}",
            self.rows,
            self.invalid,
            self.ok,
            self.rows - self.invalid,
            100.0 * self.ok as f64 / solved,
            self.starts as f64 / solved,
            self.iterations as f64 / solved,
            median(&mut self.pos),
            median(&mut self.rot),
            secs,
            self.rows as f64 / secs,
        );
    }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Solves the file's rows on the tree and writes them.
pub fn run(a: &Args, mut reader: TargetReader) -> anyhow::Result<()> {
    refuse_chain_options(a)?;
    if a.batch == 0 {
        usage_bail!("--batch must be at least 1");
    }
    let tree = Tree::from_urdf(&a.robot)?;
    let (solver, opts) = build_solver(a, &reader, &tree)?;
    let seed = match &a.seed_q {
        Some(s) => Some(crate::common::parse_q(s, "seed-q", tree.dof())?),
        None => None,
    };
    let to_stdout = a.out.as_os_str() == "-";
    if !to_stdout {
        check_output(&a.out, &[a.poses.as_path(), Path::new(&a.robot)])?;
    }
    let format = match a.format {
        antik::io::solutions::SolutionFormat::Jsonl => TargetFormat::Jsonl,
        _ => TargetFormat::Csv,
    };
    let mut writer = TargetWriter::create(
        &a.out,
        format,
        tree.joint_names(),
        solver.labels().to_vec(),
        a.floating_base,
        a.trajectory,
    )?;
    if !a.quiet {
        warn!(
            "antik: {} free joints, {} target(s) in {} group(s) sharing no joint ({} a chain: the chain solver){}; LM from the seed, then random starts (up to {} a group)",
            tree.dof(),
            solver.labels().len(),
            solver.groups(),
            solver.chain_groups(),
            if a.floating_base {
                ", floating base"
            } else {
                ""
            },
            opts.starts
        );
    }
    let t0 = Instant::now();
    let mut tally = Tally::default();
    let mut records: Vec<TargetRecord> = Vec::new();
    // A trajectory's state: the last answer, which seeds the next row.
    let mut last: Last = seed.clone().map(|q| (q, glam::DAffine3::IDENTITY));
    let ctx = Batch {
        a,
        solver: &solver,
        tree: &tree,
        seed: seed.as_deref(),
    };
    loop {
        let first = reader.rows_read();
        if reader.next_batch(a.batch, &mut records)? == 0 {
            break;
        }
        let traj = a.trajectory.then_some(&mut last);
        ctx.solve(&records, first, traj, &mut writer, &mut tally)?;
    }
    if tally.rows == 0 {
        return Err(bad_input(format!("{}: no rows", a.poses.display())));
    }
    if tally.invalid == tally.rows {
        return Err(bad_input(format!(
            "{}: every row is invalid; nothing solved",
            a.poses.display()
        )));
    }
    writer.finish()?;
    if !a.quiet {
        let out = if to_stdout {
            "standard output".into()
        } else {
            a.out.display().to_string()
        };
        tally.print(&out, t0.elapsed().as_secs_f64());
    }
    Ok(())
}

/// The solver of the file's targets, with the options the flags give; an error
/// of the file's targets names the file.
fn build_solver(
    a: &Args,
    reader: &TargetReader,
    tree: &Tree,
) -> anyhow::Result<(TargetSolver, TargetOptions)> {
    let targets = targets(a, reader)?;
    let opts = TargetOptions {
        starts: a.restarts,
        iterations: a.start_iter,
        floating_base: a.floating_base,
        seed: a.solve.seed,
        chains: a.chain_groups,
        chain_starts: a.solve.starts,
        backend: a.backend,
        posture: posture(a, tree.dof())?,
    };
    let solver = TargetSolver::new(tree, &targets, &opts).map_err(|e| match e {
        antik::Error::Parameter {
            name,
            value,
            message,
        } if name == "target" || name == "targets" => bad_input(format!(
            "{}: target `{value}`: {message}",
            a.poses.display()
        )),
        e => crate::flag_error(e),
    })?;
    Ok((solver, opts))
}

/// What every batch is solved with.
struct Batch<'a> {
    a: &'a Args,
    solver: &'a TargetSolver,
    tree: &'a Tree,
    seed: Option<&'a [f64]>,
}

/// A trajectory's last answer: the free joints and the root's pose.
type Last = Option<(Vec<f64>, glam::DAffine3)>;

impl Batch<'_> {
    /// Solves one batch (a trajectory's rows in order from `traj`'s last answer,
    /// which it updates) and writes it; invalid rows are written `invalid`.
    fn solve(
        &self,
        records: &[TargetRecord],
        first: u64,
        traj: Option<&mut Last>,
        writer: &mut TargetWriter,
        tally: &mut Tally,
    ) -> anyhow::Result<()> {
        let a = self.a;
        let mut rows_at = Vec::new();
        let mut poses = Vec::new();
        for (k, r) in records.iter().enumerate() {
            match &r.poses {
                Ok(p) => {
                    rows_at.push(k);
                    poses.push(p.iter().map(|&i| i.into()).collect::<Vec<glam::DAffine3>>());
                }
                Err(why) => {
                    if a.strict {
                        return Err(Exit {
                            code: EXIT_INPUT,
                            message: format!("{}: {why} (--strict)", a.poses.display()),
                        }
                        .into());
                    }
                    if tally.invalid < 5 && !a.quiet {
                        warn!("antik: {}: {why}", a.poses.display());
                    }
                }
            }
        }
        // Every row is keyed by its own row index, so batching changes nothing.
        let ids: Vec<u64> = rows_at.iter().map(|&k| first + k as u64).collect();
        let (outs, steps) = match traj {
            Some(last) => {
                let (o, s) = self.solver.solve_trajectory(&ids, &poses, last.clone())?;
                if let Some(o) = o.last() {
                    *last = Some((o.x.clone(), o.base.into()));
                }
                (o, s)
            }
            None => {
                let seeds = self.seed.map(|s| vec![s.to_vec(); poses.len()]);
                let o = self
                    .solver
                    .solve_targets_indexed(&ids, &poses, seeds.as_deref())?;
                let n = o.len();
                (o, vec![None; n])
            }
        };
        let nan_q = vec![f64::NAN; self.tree.dof()];
        let nan_e = vec![(f64::NAN, f64::NAN); self.solver.labels().len()];
        let mut next = outs.into_iter().zip(steps);
        let mut solved = rows_at.iter().peekable();
        for (k, r) in records.iter().enumerate() {
            tally.rows += 1;
            if solved.peek() == Some(&&k) {
                solved.next();
                let (o, step) = next.next().expect("one outcome a valid row");
                let worst = o.worst();
                tally.ok += o.converged as usize;
                tally.starts += o.starts;
                tally.iterations += o.iterations;
                tally.pos.push(worst.0);
                tally.rot.push(worst.1);
                let [qw, qx, qy, qz] = o.base.to_quat();
                let t = o.base.t;
                let jump = step.is_some_and(|s| s > a.max_step);
                writer.write(&TargetRow {
                    id: &r.id,
                    status: match (o.converged, jump) {
                        (true, false) => "ok",
                        (true, true) => "branch-change",
                        (false, _) => "no_solution",
                    },
                    converged: o.converged,
                    worst,
                    iterations: o.iterations,
                    base: [t[0], t[1], t[2], qw, qx, qy, qz],
                    step,
                    q: &o.x,
                    errors: &o.errors,
                })?;
            } else {
                tally.invalid += 1;
                writer.write(&TargetRow {
                    id: &r.id,
                    status: "invalid",
                    converged: false,
                    worst: (f64::NAN, f64::NAN),
                    iterations: 0,
                    base: [f64::NAN; 7],
                    step: None,
                    q: &nan_q,
                    errors: &nan_e,
                })?;
            }
        }
        Ok(())
    }
}
