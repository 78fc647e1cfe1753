//! `antik solve`: many target poses in, joint solutions out, as a stream: poses are
//! read, solved and written batch by batch, so memory does not grow with the file.
//! A client of the library's front door: the poses go through [`antik::Solver`]
//! (and [`antik::Paths`] for trajectories); seeds are checked by
//! [`antik::Solver::seed_error`].

use crate::common::{ClearArgs, CollisionArgs, SolveArgs, named};
use crate::{EXIT_INPUT, EXIT_INTERRUPTED, Exit, bad_input};
use antik::io::output::{check_output, partial_path};
use antik::io::poses::{PoseReader, PoseRecord};
use antik::io::seeds::SeedReader;
use antik::io::solutions::{Layout, Resumed, SolutionFormat, SolutionWriter, fingerprint};
use antik::{Outcome, Paths, Pose, Prefer, Robot, Solver, Status};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// `antik solve`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name (any case), `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// Target poses: `.csv`, `.npy` or `.jsonl`.
    #[arg(long)]
    poses: PathBuf,
    /// Solutions: `.csv`, `.npy` or `.jsonl` (written as `OUT.partial` until done),
    /// or `-` for standard output (see `--format`).
    #[arg(long)]
    out: PathBuf,
    /// Format of `--out -` (`csv` or `jsonl`).
    #[arg(long, value_parser = named::<SolutionFormat>(), default_value = "csv")]
    format: SolutionFormat,
    /// Backend.
    #[arg(long, value_parser = named::<antik::Backend>(), default_value = "auto")]
    backend: antik::Backend,
    /// Hold joint J (1-based) at value V (inside its limits): `--fix 1=0 --fix 6=1.5708`.
    #[arg(long = "fix", value_name = "J=V", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Poses solved per batch (rows are written after each batch). Answers do not
    /// depend on it.
    #[arg(long, default_value_t = 4096)]
    batch: usize,
    /// Most memory a batch may take, in MiB (estimated from `--ants`, `--batch` and
    /// the robot; raise it deliberately).
    #[arg(long, default_value_t = 1024)]
    max_memory: u64,
    /// Continue an interrupted run from `OUT.partial` (same options), solving only
    /// the rows not yet written.
    #[arg(long)]
    resume: bool,
    /// Abort on the first invalid row instead of marking it invalid.
    #[arg(long)]
    strict: bool,
    /// No progress bar, no summary.
    #[arg(long)]
    quiet: bool,
    /// Seed joints for every pose (all joints of the chain, as the output's q1..qn):
    /// each pose's first start. A pose file's own seed (CSV columns `seed1..seedn`,
    /// JSONL key `seed`) takes precedence. A seed outside the limits is rejected.
    #[arg(long, value_name = "Q1,..,QN", allow_hyphen_values = true)]
    seed_q: Option<String>,
    /// Seeds from a file, row k for pose k, all joints: CSV (columns `q1..qn` or
    /// `seed1..seedn`; a row of empty fields has none) or `.npy` (float64 or float32,
    /// shape (N, n); a row of NaN has none). A pose file's own seed takes precedence;
    /// `--seeds` takes precedence over `--seed-q`.
    #[arg(long, value_name = "FILE.csv|FILE.npy")]
    seeds: Option<PathBuf>,
    /// Which solution comes first; all but `first` collect up to `--pool` distinct
    /// solutions a pose before choosing.
    #[arg(long, value_parser = named::<Prefer>(), default_value = "first")]
    prefer: Prefer,
    /// With `--prefer closest`: the joints (all, as q1..qn) to be close to for poses
    /// without a seed.
    #[arg(long, value_name = "Q1,..,QN", allow_hyphen_values = true)]
    reference: Option<String>,
    /// Distinct solutions a pose collects before a preference chooses.
    #[arg(long, default_value_t = 8)]
    pool: usize,
    /// A time budget per pose, in ms: a pose stops once its share of the CPU time
    /// reaches it (answers then depend on the machine's speed); with a preference it
    /// collects solutions until then instead of `--pool`.
    #[arg(long, value_name = "MS")]
    budget_ms: Option<f64>,
    /// With a preference: the colony ranks its converged ants by it, so that its
    /// pheromone learns towards preferred solutions (default: by error only; measured,
    /// it changes little).
    #[arg(long, default_value_t = false, action = clap::ArgAction::Set)]
    prefer_in_f: bool,
    /// The poses are ordered paths (rows of one `path` value contiguous; without a
    /// `path` column the whole file is one path): each pose is seeded by the previous
    /// solution of its path and `--prefer closest` is implied; the output gets a
    /// `max_step` column (largest joint step from the previous row).
    #[arg(long)]
    trajectory: bool,
    /// With `--trajectory`: a converged row whose largest joint step exceeds this
    /// (rad, or robot units for prismatic joints) gets status `branch-change`.
    #[arg(long, default_value_t = 0.5)]
    max_step: f64,
    /// Several targets on a URDF tree: the root link's pose is six more variables
    /// (a humanoid's or a quadruped's pelvis), written as `base.x,…,base.qz`.
    #[arg(long)]
    floating_base: bool,
    /// Several targets: a position target of the file made a look-at goal,
    /// `LINK=AX,AY,AZ`: the link's axis (in its frame, or its tool's) points through
    /// the target's point, within --rot-tol (its own `--tol`'s rotation); repeatable.
    #[arg(long, value_name = "LINK=AX,AY,AZ", allow_hyphen_values = true)]
    look_at: Vec<String>,
    /// Several targets: a target's weight in the objective, `LINK=W` (`LINK@REF=W`
    /// for a relative one; default 1), repeatable.
    #[arg(long, value_name = "LINK=W")]
    weight: Vec<String>,
    /// Several targets: most starts of each group of targets that share joints (the
    /// seed, then random configurations inside the limits).
    #[arg(long, default_value_t = 20)]
    restarts: usize,
    /// Several targets: most LM iterations of one start.
    #[arg(long, default_value_t = 100)]
    start_iter: usize,
    /// Several targets: a group of one target on a chain from the root (an arm of
    /// a two-arm robot, a finger, a leg) is solved by the chain solver (`false`:
    /// by the several-target LM, as the groups that share joints are).
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    chain_groups: bool,
    /// Several targets: a posture goal below the targets, `middle` (the middle of
    /// every limit: the joint-limit margin) or the free joints `Q1,..,QN`; once a
    /// group meets its targets, null-space steps move its joints towards it.
    #[arg(long, value_name = "middle|Q1,..,QN", allow_hyphen_values = true)]
    posture: Option<String>,
    /// Several targets: the posture goal's weight, one for every joint or
    /// `W1,..,WN` (0 leaves a joint out).
    #[arg(long, value_name = "W|W1,..,WN")]
    posture_weight: Option<String>,
    #[command(flatten)]
    collision: CollisionArgs,
    #[command(flatten)]
    clear: ClearArgs,
    #[command(flatten)]
    solve: SolveArgs,
}

#[path = "cmd_targets.rs"]
mod targets;

/// The run's solver, its `--seed-q` and whether a pose needs a seed of its own.
struct Setup {
    robot: Robot,
    solver: Solver,
    seed_q: Option<Vec<f64>>,
    /// `closest` outside trajectories without a reference: every pose needs a seed.
    need_seed: bool,
    cancel: Arc<AtomicBool>,
}

impl Setup {
    fn new(a: &Args) -> anyhow::Result<Setup> {
        if a.batch == 0 {
            usage_bail!("--batch must be at least 1");
        }
        let mut robot = a.solve.tool.apply(Robot::load(
            &a.robot,
            a.solve.base.as_deref(),
            a.solve.tip.as_deref(),
        )?)?;
        let collision = a.collision.load(&mut robot)?;
        let dof = robot.dof();
        let cancel = Arc::new(AtomicBool::new(false));
        let mut b = a
            .solve
            .builder(&robot)?
            .prefer(a.prefer)
            .pool(a.pool)
            .prefer_in_f(a.prefer_in_f)
            .cancel(cancel.clone())
            .backend(a.backend);
        for (j, v) in crate::common::parse_fixes(&a.fix)? {
            b = b.fix(j, v);
        }
        if let Some(ms) = a.budget_ms {
            b = b.budget_ms(ms);
        }
        if let Some(c) = &collision {
            b = b.collision(c);
        }
        b = a.clear.apply(b);
        if let Some(r) = &a.reference {
            b = b.reference(crate::common::parse_q(r, "reference", dof)?);
        }
        if a.trajectory {
            if a.prefer != Prefer::First && a.prefer != Prefer::Closest {
                usage_bail!("--trajectory implies --prefer closest");
            }
            if a.resume {
                usage_bail!("--trajectory does not take --resume");
            }
            Paths::new(a.max_step)?;
        }
        let solver = b.build()?;
        crate::common::warn_fixed_collision(&solver);
        if !a.quiet {
            warn!("antik: using {}", solver.backend_info());
        }
        let seed_q = match &a.seed_q {
            Some(s) => {
                let q = crate::common::parse_q(s, "seed-q", dof)?;
                if let Some(why) = solver.seed_error(&q) {
                    usage_bail!("--seed-q: {why}");
                }
                Some(q)
            }
            None => None,
        };
        let need_seed = a.prefer == Prefer::Closest && !a.trajectory && a.reference.is_none();
        Ok(Setup {
            robot,
            solver,
            seed_q,
            need_seed,
            cancel,
        })
    }

    /// Refuses a batch whose estimated memory exceeds `--max-memory`.
    fn check_memory(&self, a: &Args) -> anyhow::Result<()> {
        let need = self.solver.batch_bytes(a.batch);
        let cap = a.max_memory.saturating_mul(1 << 20);
        if need > cap {
            usage_bail!(
                "--ants {} with --batch {} needs about {} MiB, more than --max-memory {} MiB; \
                 lower --batch (answers do not depend on it) or raise --max-memory",
                a.solve.ants,
                a.batch,
                need.div_ceil(1 << 20),
                a.max_memory
            );
        }
        Ok(())
    }
}

/// The output, checked before any work: its format, and no input as its name.
fn open_output(a: &Args, s: &Setup) -> anyhow::Result<(SolutionWriter, Resumed)> {
    let to_stdout = a.out.as_os_str() == "-";
    if to_stdout && a.resume {
        usage_bail!("--resume needs an output file, not standard output");
    }
    if !to_stdout {
        // Every file the run reads is an input no output may replace; a directory
        // is no output.
        let robot = Path::new(&a.robot);
        let mut inputs = vec![a.poses.as_path()];
        if robot.is_file() {
            inputs.push(robot);
        }
        if let Some(p) = &a.seeds {
            inputs.push(p.as_path());
        }
        inputs.extend(a.collision.inputs());
        check_output(&a.out, &inputs)?;
    }
    let format = if to_stdout {
        if a.format == SolutionFormat::Npy {
            usage_bail!("--format npy: an .npy file needs a file to write, not standard output");
        }
        a.format
    } else {
        SolutionFormat::of(&a.out)?
    };
    let layout = Layout::new(format, s.robot.dof(), a.solve.solutions > 1, a.trajectory)?
        .with_clearance(a.collision.given())
        .with_branches(s.solver.branch_search());
    if to_stdout {
        return Ok((SolutionWriter::stdout(layout)?, Resumed::default()));
    }
    // What changes answers, for the partial's fingerprint (--resume checks it).
    let answers = format!(
        "{} seed_q={:?} seeds={:?} trajectory={} max_step={}",
        s.solver.answers_key(),
        s.seed_q,
        a.seeds
            .as_ref()
            .map(|p| p.canonicalize().unwrap_or_else(|_| p.clone())),
        a.trajectory,
        a.max_step,
    );
    let print = fingerprint(s.robot.name(), s.robot.dof(), layout, &answers);
    if a.resume {
        let limits = s.robot.limits();
        Ok(SolutionWriter::resume(&a.out, layout, &print, &limits)?)
    } else {
        Ok((
            SolutionWriter::create(&a.out, layout, &print)?,
            Resumed::default(),
        ))
    }
}

/// Skips the poses (and seed rows) an interrupted run already wrote, checking that
/// they are this file's first poses.
fn skip_resumed(
    a: &Args,
    reader: &mut PoseReader,
    seeds: &mut Option<SeedReader>,
    resumed: &Resumed,
) -> anyhow::Result<()> {
    let (done, partial) = (resumed.poses, partial_path(&a.out));
    let mut batch = Vec::new();
    while reader.rows_read() < done {
        let want = (done - reader.rows_read()).min(a.batch as u64) as usize;
        let first = reader.rows_read();
        if reader.next_batch(want, &mut batch)? == 0 {
            return Err(bad_input(format!(
                "--resume: {} holds {done} poses, more than {} has",
                partial.display(),
                a.poses.display()
            )));
        }
        for (k, rec) in batch.iter().enumerate() {
            let at = first as usize + k;
            if let Some(sf) = seeds.as_mut() {
                // Whether the skipped row is a valid seed does not matter now.
                let _ = sf.need(at as u64 + 1)?;
            }
            match resumed.ids.get(at) {
                Some(id) if *id != rec.id => {
                    return Err(bad_input(format!(
                        "--resume: pose {} of {} has id `{}`, but row {} of {} has id `{}`: \
                         the partial was written for other poses; remove it or run without --resume",
                        at + 1,
                        partial.display(),
                        antik::io::clip(id, 40),
                        at + 1,
                        a.poses.display(),
                        antik::io::clip(&rec.id, 40)
                    )));
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// One batch's poses for the solver: the usable rows as [`Pose`]s (with their path
/// keys), and for each record its outcome when it is not usable (a bad row, a bad
/// seed). A row's seed: its own, else its row of `--seeds`, else `--seed-q`.
struct Batch {
    poses: Vec<Pose>,
    keys: Vec<Option<String>>,
    invalid: Vec<Option<Outcome>>,
}

impl Batch {
    fn of(
        s: &Setup,
        records: &mut [PoseRecord],
        first_row: u64,
        seeds: &mut Option<SeedReader>,
    ) -> anyhow::Result<Batch> {
        let mut b = Batch {
            poses: Vec::with_capacity(records.len()),
            keys: Vec::with_capacity(records.len()),
            invalid: Vec::with_capacity(records.len()),
        };
        for (k, rec) in records.iter_mut().enumerate() {
            let row = first_row + k as u64;
            let from_file = match seeds.as_mut() {
                Some(sf) => Some(sf.need(row + 1)?),
                None => None,
            };
            let target = match &rec.pose {
                Ok(t) => *t,
                Err(why) => {
                    b.invalid.push(Some(Outcome::invalid(why.clone())));
                    continue;
                }
            };
            let seed = match (rec.seed.take(), from_file) {
                (Some(q), _) | (None, Some(Ok(Some(q)))) => Ok(Some(q)),
                (None, Some(Err(why))) => Err(why),
                (None, Some(Ok(None)) | None) => Ok(s.seed_q.clone()),
            };
            let seed = seed.and_then(|q| match q {
                Some(q) => s.solver.seed_error(&q).map_or(Ok(Some(q)), Err),
                None if s.need_seed => Err(
                    "no seed, and --prefer closest needs one for every pose (or --reference)"
                        .into(),
                ),
                None => Ok(None),
            });
            match seed {
                Ok(seed) => {
                    let pose = Pose::new(target, row);
                    b.poses.push(Pose { seed, ..pose });
                    b.keys.push(rec.path.clone());
                    b.invalid.push(None);
                }
                Err(why) => b
                    .invalid
                    .push(Some(Outcome::invalid(format!("row {}: {why}", row + 1)))),
            }
        }
        Ok(b)
    }

    /// Solves the usable poses; the outcomes of every record, in order.
    fn solve(self, solver: &Solver, paths: Option<&mut Paths>) -> antik::Result<Vec<Outcome>> {
        let solved = match paths {
            Some(p) => {
                let keys: Vec<Option<&str>> = self.keys.iter().map(|k| k.as_deref()).collect();
                solver.solve_trajectories(p, &self.poses, &keys)?
            }
            None => solver.solve_poses(&self.poses)?,
        };
        let mut solved = solved.into_iter();
        Ok(self
            .invalid
            .into_iter()
            .map(|bad| bad.unwrap_or_else(|| solved.next().expect("one outcome per pose")))
            .collect())
    }
}

/// What the summary line counts.
struct Summary {
    total: usize,
    done: u64,
    solved: usize,
    ok: usize,
    invalid: usize,
    collision: usize,
    found: usize,
    pos: LogHistogram,
    rot: LogHistogram,
}

impl Summary {
    fn new(done: u64) -> Summary {
        Summary {
            total: done as usize,
            done,
            solved: 0,
            ok: 0,
            invalid: 0,
            collision: 0,
            found: 0,
            pos: LogHistogram::new(),
            rot: LogHistogram::new(),
        }
    }

    /// Counts a batch; the invalid rows' reasons (the first five are shown).
    fn add<'a>(&mut self, outcomes: &'a [Outcome]) -> Vec<&'a str> {
        let mut invalid = Vec::new();
        self.total += outcomes.len();
        for o in outcomes {
            if let Status::Invalid(why) = &o.status {
                self.invalid += 1;
                invalid.push(why.as_str());
                continue;
            }
            self.solved += 1;
            self.ok += usize::from(o.converged());
            self.collision += usize::from(o.status == Status::Collision);
            self.found += o.solutions.iter().filter(|s| s.converged).count();
            self.pos.add(o.solutions[0].pos_err);
            self.rot.add(o.solutions[0].rot_err);
        }
        invalid
    }

    fn share(&self) -> f64 {
        100.0 * self.ok as f64 / self.solved.max(1) as f64
    }

    fn print(&self, a: &Args, out_name: &str, secs: f64) {
        if self.invalid > 5 {
            warn!(
                "antik: {} invalid row(s) were written as `invalid` and not solved",
                self.invalid
            );
        }
        if a.solve.solutions > 1 {
            warn!(
                "antik: {:.3} distinct solutions a pose on average ({} in all; the count of a pose is its rows with converged = true)",
                self.found as f64 / self.solved.max(1) as f64,
                self.found
            );
        }
        let resumed = if self.done > 0 {
            format!(", {} resumed", self.done)
        } else {
            String::new()
        };
        // The rows that meet the pose only in collision, said where there are any.
        let collided = if self.collision > 0 {
            format!(", {} in collision", self.collision)
        } else {
            String::new()
        };
        warn!(
            "antik: {} poses ({} invalid{resumed}), {}/{} converged ({:.2}%){collided}, median pos_err {:.1e}, rot_err {:.1e}, {:.2} s, {:.0} poses/s -> {out_name}",
            self.total,
            self.invalid,
            self.ok,
            self.solved,
            self.share(),
            self.pos.median(),
            self.rot.median(),
            secs,
            (self.total as u64 - self.done) as f64 / secs,
        );
    }
}

/// The progress bar on a terminal's standard error.
fn progress(a: &Args, reader: &PoseReader) -> indicatif::ProgressBar {
    if a.quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = match reader.total() {
        Some(n) => indicatif::ProgressBar::new(n),
        None => indicatif::ProgressBar::no_length(),
    };
    b.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} poses, {per_sec}, {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

pub fn run(a: Args) -> anyhow::Result<()> {
    match targets::request(&a)? {
        Some(reader) => targets::run(&a, reader),
        None => run_poses(a),
    }
}

/// `antik solve` of one pose a row.
fn run_poses(a: Args) -> anyhow::Result<()> {
    let setup = Setup::new(&a)?;
    setup.check_memory(&a)?;
    let mut reader = PoseReader::open(&a.poses)?;
    if setup.need_seed && a.seeds.is_none() && a.seed_q.is_none() && !reader.may_have_seeds() {
        usage_bail!(
            "--prefer closest needs seeds (--seeds, --seed-q or seed columns) or --reference"
        );
    }
    let (mut writer, resumed) = open_output(&a, &setup)?;
    let mut seeds = match &a.seeds {
        Some(p) => Some(SeedReader::open(p, setup.robot.dof())?),
        None => None,
    };
    let _ = ctrlc::set_handler({
        // A second handler cannot be set in one process; that only happens in tests.
        let c = setup.cancel.clone();
        move || c.store(true, Ordering::SeqCst)
    });
    skip_resumed(&a, &mut reader, &mut seeds, &resumed)?;
    let mut paths = if a.trajectory {
        Some(Paths::new(a.max_step)?)
    } else {
        None
    };
    let to_stdout = a.out.as_os_str() == "-";
    let partial = partial_path(&a.out).display().to_string();
    let out_name = if to_stdout {
        "standard output".into()
    } else {
        a.out.display().to_string()
    };
    let interrupted = |written: usize| -> anyhow::Error {
        let message = if to_stdout {
            format!("interrupted after {written} poses")
        } else {
            format!(
                "interrupted: {written} poses are in {partial}; run again with --resume to continue"
            )
        };
        Exit {
            code: EXIT_INTERRUPTED,
            message,
        }
        .into()
    };
    let bar = progress(&a, &reader);
    bar.inc(resumed.poses);
    let mut sum = Summary::new(resumed.poses);
    let (t0, mut records) = (Instant::now(), Vec::new());
    loop {
        let first_row = reader.rows_read();
        if reader.next_batch(a.batch, &mut records)? == 0 {
            break;
        }
        let batch = Batch::of(&setup, &mut records, first_row, &mut seeds)?;
        let outcomes = match batch.solve(&setup.solver, paths.as_mut()) {
            Err(antik::Error::Interrupted) => return Err(interrupted(sum.total)),
            Err(e @ antik::Error::Trajectory { .. }) => {
                return Err(bad_input(format!("{}: {e}", a.poses.display())));
            }
            other => other?,
        };
        let before = sum.invalid;
        for (k, why) in sum.add(&outcomes).into_iter().enumerate() {
            if a.strict {
                let message = format!("{}: {why} (--strict)", a.poses.display());
                return Err(Exit {
                    code: EXIT_INPUT,
                    message,
                }
                .into());
            }
            if before + k < 5 && !a.quiet {
                bar.suspend(|| warn!("antik: {}: {why}", a.poses.display()));
            }
        }
        writer.write_outcomes(records.iter().map(|r| r.id.as_str()).zip(&outcomes))?;
        bar.inc(records.len() as u64);
        bar.set_message(format!("{:.2}% converged", sum.share()));
        if setup.cancel.load(Ordering::SeqCst) {
            return Err(interrupted(sum.total));
        }
    }
    bar.finish_and_clear();
    finish(&a, &sum, seeds.as_mut(), &out_name, &partial)?;
    writer.finish()?;
    if !a.quiet {
        sum.print(&a, &out_name, t0.elapsed().as_secs_f64());
    }
    Ok(())
}

/// The checks of a complete run before the output gets its name: some poses, not
/// all invalid, no seed rows left over.
fn finish(
    a: &Args,
    sum: &Summary,
    seeds: Option<&mut SeedReader>,
    out_name: &str,
    partial: &str,
) -> anyhow::Result<()> {
    if sum.total == 0 {
        return Err(bad_input(format!(
            "{}: no poses in the file",
            a.poses.display()
        )));
    }
    if sum.solved == 0 && sum.done == 0 {
        let whereto = if a.out.as_os_str() == "-" {
            "the invalid rows went to standard output".to_string()
        } else {
            format!("{out_name} is not written; the rows are in {partial}")
        };
        return Err(bad_input(format!(
            "{}: every row is invalid; nothing was solved ({whereto})",
            a.poses.display()
        )));
    }
    if let Some(sf) = seeds
        && sf.next_row()?.is_some()
    {
        return Err(bad_input(format!(
            "{}: has more rows than {} has poses ({}); {out_name} is not written, the rows are in {partial}",
            sf.file(),
            a.poses.display(),
            sum.total
        )));
    }
    Ok(())
}

/// Counts of values in bins of 1/100 of a decade from 1e-16 to 1e4, for the summary's
/// medians in constant memory (to within 2.3 %).
struct LogHistogram {
    bins: Vec<u64>,
    n: u64,
}

impl LogHistogram {
    const LO: f64 = -16.0;
    const PER_DECADE: f64 = 100.0;
    const BINS: usize = 2000;

    fn new() -> Self {
        LogHistogram {
            bins: vec![0; Self::BINS + 2],
            n: 0,
        }
    }

    fn add(&mut self, v: f64) {
        let k = if v.is_nan() {
            return;
        } else if v <= 0.0 {
            0
        } else {
            let b = ((v.log10() - Self::LO) * Self::PER_DECADE).floor() + 1.0;
            b.clamp(0.0, Self::BINS as f64 + 1.0) as usize
        };
        self.bins[k] += 1;
        self.n += 1;
    }

    fn median(&self) -> f64 {
        if self.n == 0 {
            return f64::NAN;
        }
        let half = self.n.div_ceil(2);
        let mut seen = 0;
        for (k, c) in self.bins.iter().enumerate() {
            seen += c;
            if seen >= half {
                return if k == 0 {
                    0.0
                } else {
                    // The bin's geometric centre.
                    10f64.powf(Self::LO + (k as f64 - 0.5) / Self::PER_DECADE)
                };
            }
        }
        f64::INFINITY
    }
}
