//! `antik solve`: many target poses in, joint solutions out, as a stream: poses are
//! read, solved and written batch by batch, so memory does not grow with the file.

use crate::common::BackendArg;
use crate::common::{SolveArgs, make_backend};
use crate::{EXIT_INPUT, EXIT_INTERRUPTED, Exit, bad_input, usage};
use antik::io::load_robot_with;
use antik::io::output::{check_output, partial_path};
use antik::io::poses::{PoseReader, PoseRecord, joint_fields};
use antik::io::solutions::{Layout, SolutionFormat, SolutionWriter, fingerprint};
use antik::robot::FreeChain;
use antik::solve::{
    Outcome, PoseOutcome, Prefer, SolveOptions, Status, estimate_batch_bytes, solve_seeded,
};
use std::collections::HashSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Output format for `--out -`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum FormatArg {
    /// CSV (SPEC §4).
    Csv,
    /// JSON lines.
    Jsonl,
}

/// Which solution comes first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PreferArg {
    /// As found, best error first (fastest).
    First,
    /// Closest to the pose's seed (or `--reference`), Euclidean in joint space.
    Closest,
    /// Largest smallest distance of a joint to a limit, as a fraction of its range.
    Margin,
    /// Largest manipulability √det(J·Jᵀ).
    Manipulability,
}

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
    /// Format of `--out -`.
    #[arg(long, value_enum, default_value = "csv")]
    format: FormatArg,
    /// Backend.
    #[arg(long, value_enum, default_value = "auto")]
    backend: BackendArg,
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
    #[arg(long, value_enum, default_value = "first")]
    prefer: PreferArg,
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
    #[command(flatten)]
    solve: SolveArgs,
}

fn parse_fix(s: &str) -> anyhow::Result<(usize, f64)> {
    let shown = antik::io::clip(s, 40);
    let (j, v) = s.split_once('=').ok_or_else(|| {
        usage(format!(
            "--fix `{shown}`: expected J=V, for example 6=1.5708"
        ))
    })?;
    let j: usize = j
        .trim()
        .parse()
        .map_err(|_| usage(format!("--fix `{shown}`: joint is not a number")))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| usage(format!("--fix `{shown}`: value is not a number")))?;
    Ok((j, v))
}

/// Parses `Q1,..,QN` (all joints of `dof`) for option `name`.
fn parse_q(s: &str, name: &str, dof: usize) -> anyhow::Result<Vec<f64>> {
    let q: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            usage(format!(
                "--{name} `{s}`: expected {dof} comma-separated numbers"
            ))
        })?;
    if q.len() != dof {
        usage_bail!("--{name}: {} values, the robot has {dof} joints", q.len());
    }
    if let Some(k) = q.iter().position(|v| !v.is_finite()) {
        usage_bail!("--{name}: joint {} is not finite", k + 1);
    }
    Ok(q)
}

/// The free joints of a full joint vector `q` as a seed, or why it is not one (the
/// wrong length, or outside a limit).
fn checked_seed(free: &FreeChain, q: &[f64]) -> Result<Vec<f64>, String> {
    if q.len() != free.chain.dof() {
        return Err(format!(
            "seed has {} values, the robot has {} joints",
            q.len(),
            free.chain.dof()
        ));
    }
    let x = free.free_of(q);
    for (k, (&j, &v)) in free.free.iter().zip(&x).enumerate() {
        let [lo, hi] = free.joint(k).limits;
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(format!(
                "seed joint {} = {v} is outside its limits [{lo}, {hi}]",
                j + 1
            ));
        }
    }
    Ok(x)
}

/// A CSV file of seeds read row by row beside the poses.
struct SeedFile {
    src: SeedSource,
    file: String,
    row: u64,
}

enum SeedSource {
    Csv {
        rdr: Box<csv::Reader<std::io::BufReader<std::fs::File>>>,
        cols: Vec<usize>,
        names: Vec<String>,
        record: csv::StringRecord,
    },
    /// A (N, n) float array; a row of NaN is a pose without a seed.
    Npy(antik::io::poses::NpyRows),
}

impl SeedFile {
    fn open(path: &Path, dof: usize) -> anyhow::Result<Self> {
        let file = path.display().to_string();
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("npy"))
        {
            let rows = antik::io::poses::NpyRows::open(path, dof)
                .map_err(|e| bad_input(format!("seeds: {e}")))?;
            return Ok(SeedFile {
                src: SeedSource::Npy(rows),
                file,
                row: 0,
            });
        }
        let f = std::fs::File::open(path)
            .map_err(|e| bad_input(format!("{file}: cannot open the seeds: {e}")))?;
        let mut rdr = csv::ReaderBuilder::new()
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(std::io::BufReader::new(f));
        let header = rdr
            .headers()
            .map_err(|e| bad_input(format!("{file}: cannot read the header: {e}")))?
            .clone();
        let find = |prefix: &str| -> Option<Vec<usize>> {
            (1..=dof)
                .map(|k| header.iter().position(|h| h == format!("{prefix}{k}")))
                .collect()
        };
        let (cols, prefix) = match (find("q"), find("seed")) {
            (Some(c), _) => (c, "q"),
            (None, Some(c)) => (c, "seed"),
            _ => {
                return Err(bad_input(format!(
                    "{file}: need columns q1..q{dof} or seed1..seed{dof} (one per joint of the robot)"
                )));
            }
        };
        Ok(SeedFile {
            src: SeedSource::Csv {
                rdr: Box::new(rdr),
                cols,
                names: (1..=dof).map(|k| format!("{prefix}{k}")).collect(),
                record: csv::StringRecord::new(),
            },
            file,
            row: 0,
        })
    }

    /// The next row: `None` at the end of the file; `Some(Ok(None))` for a row of
    /// empty fields (CSV) or of NaN (`.npy`); `Some(Err(why))` for a row that is not a
    /// seed.
    fn next(&mut self) -> anyhow::Result<Option<Result<Option<Vec<f64>>, String>>> {
        match &mut self.src {
            SeedSource::Npy(rows) => {
                let Some(v) = rows
                    .next_row()
                    .map_err(|e| bad_input(format!("seeds: {e}")))?
                else {
                    return Ok(None);
                };
                self.row += 1;
                if v.iter().all(|x| x.is_nan()) {
                    return Ok(Some(Ok(None)));
                }
                Ok(Some(match v.iter().position(|x| !x.is_finite()) {
                    Some(k) => Err(format!(
                        "{} row {}, joint {}: {} is not a finite number",
                        self.file,
                        self.row,
                        k + 1,
                        v[k]
                    )),
                    None => Ok(Some(v)),
                }))
            }
            SeedSource::Csv {
                rdr,
                cols,
                names,
                record,
            } => {
                match rdr.read_record(record) {
                    Ok(false) => return Ok(None),
                    Ok(true) => {}
                    Err(e) => return Err(bad_input(format!("{}: {e}", self.file))),
                }
                self.row += 1;
                let fields: Vec<&str> = cols.iter().map(|&c| record.get(c).unwrap_or("")).collect();
                Ok(Some(joint_fields(&fields).map_err(|k| {
                    format!(
                        "{} row {}, column `{}`: `{}` is not a finite number",
                        self.file,
                        self.row,
                        names[k],
                        antik::io::clip(fields[k], 40)
                    )
                })))
            }
        }
    }

    /// The next row, which must exist (pose `pose_row`, 1-based, needs it).
    fn need(&mut self, pose_row: u64) -> anyhow::Result<Result<Option<Vec<f64>>, String>> {
        self.next()?.ok_or_else(|| {
            bad_input(format!(
                "{}: has {} rows, fewer than the poses (row {pose_row} has no seed row)",
                self.file, self.row
            ))
        })
    }
}

/// Rows of a trajectory seen so far: which paths ended (a path may not come back),
/// the current one and its last solution (all joints).
#[derive(Default)]
struct Paths {
    closed: HashSet<String>,
    current: Option<String>,
    last: Option<Vec<f64>>,
}

/// Solves one batch as ordered paths: wave w holds the w-th valid pose of every
/// path in the batch, each seeded by its path's previous solution. Returns the
/// outcomes in target order and each target's largest joint step from the
/// previous solution of its path.
#[allow(clippy::too_many_arguments)]
fn solve_paths(
    free: &FreeChain,
    targets: &[antik::math::Iso],
    rows: &[u64],
    keys: &[Option<String>],
    own_seeds: &[f64],
    opts: &SolveOptions,
    state: &mut Paths,
    backend: &mut dyn antik::kernel::Backend,
) -> anyhow::Result<(Vec<PoseOutcome>, Vec<Option<f64>>)> {
    let n = free.n();
    // Paths in order of appearance, each a list of target indices.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut prev: Vec<Option<Vec<f64>>> = Vec::new();
    for (t, key) in keys.iter().enumerate() {
        let key = key.clone().unwrap_or_default();
        if state.current.as_deref() != Some(key.as_str()) {
            if state.closed.contains(&key) {
                return Err(bad_input(format!(
                    "row {}: path `{}` comes back after other paths (--trajectory needs each path's rows together, in order)",
                    rows[t] + 1,
                    antik::io::clip(&key, 40)
                )));
            }
            if let Some(c) = state.current.take() {
                state.closed.insert(c);
            }
            state.current = Some(key);
            groups.push(Vec::new());
            prev.push(None);
        } else if groups.is_empty() {
            // The path goes on from the previous batch.
            groups.push(Vec::new());
            prev.push(state.last.clone());
        }
        groups.last_mut().expect("a group").push(t);
    }
    let mut outcomes: Vec<Option<PoseOutcome>> = (0..targets.len()).map(|_| None).collect();
    let mut steps = vec![None; targets.len()];
    let longest = groups.iter().map(Vec::len).max().unwrap_or(0);
    for w in 0..longest {
        // Seeded by the previous solution (or, first in its path, by its own seed),
        // and solved with `closest`; a path's first pose without a seed is solved
        // with the preference asked for (`first` in place of `closest`).
        let (mut seeded, mut fresh) = (Vec::new(), Vec::new());
        for (g, group) in groups.iter().enumerate() {
            let Some(&t) = group.get(w) else { continue };
            match &prev[g] {
                Some(q) => seeded.push((g, t, q.clone())),
                None if own_seeds[t * n].is_finite() => {
                    seeded.push((g, t, own_seeds[t * n..(t + 1) * n].to_vec()))
                }
                None => fresh.push((g, t)),
            }
        }
        let fresh_prefer = opts.prefer.unseeded();
        let sets = [
            (
                seeded.iter().map(|s| (s.0, s.1)).collect::<Vec<_>>(),
                Prefer::Closest,
            ),
            (fresh, fresh_prefer),
        ];
        for (k, (set, prefer)) in sets.into_iter().enumerate() {
            if set.is_empty() {
                continue;
            }
            let o = SolveOptions {
                prefer,
                ..opts.clone()
            };
            let ts: Vec<antik::math::Iso> = set.iter().map(|&(_, t)| targets[t]).collect();
            let rs: Vec<u64> = set.iter().map(|&(_, t)| rows[t]).collect();
            let seeds: Option<Vec<f64>> =
                (k == 0).then(|| seeded.iter().flat_map(|s| s.2.iter().copied()).collect());
            let (out, _) = solve_seeded(free, &ts, &rs, seeds.as_deref(), &o, backend)?;
            for (&(g, t), oc) in set.iter().zip(out) {
                let x = free.free_of(&oc.solutions[0].q);
                if let Some(p) = &prev[g] {
                    steps[t] = Some(antik::solve::largest_step(&x, p));
                }
                prev[g] = Some(x);
                outcomes[t] = Some(oc);
            }
        }
    }
    state.last = prev.last().cloned().flatten();
    Ok((
        outcomes
            .into_iter()
            .map(|o| o.expect("every target solved"))
            .collect(),
        steps,
    ))
}

/// A pose's outcome as the library's typed outcome (with its trajectory step).
fn outcome_of(
    rec: &PoseRecord,
    o: Option<&PoseOutcome>,
    step: Option<f64>,
    max_step: f64,
) -> Outcome {
    match (&rec.pose, o) {
        (Ok(_), Some(o)) => Outcome {
            status: if !o.converged() {
                Status::NoSolution
            } else if step.is_some_and(|d| d > max_step) {
                Status::BranchChange
            } else {
                Status::Converged
            },
            solutions: o.solutions.clone(),
            iterations: o.iterations,
            step,
        },
        (Err(why), _) => Outcome::invalid(why.clone()),
        (Ok(_), None) => Outcome::invalid("not solved"),
    }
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

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut opts = a.solve.options()?;
    if a.batch == 0 {
        usage_bail!("--batch must be at least 1");
    }
    let chain = load_robot_with(&a.robot, a.solve.base.as_deref(), a.solve.tip.as_deref())?;
    let fixed: Vec<(usize, f64)> = a
        .fix
        .iter()
        .map(|s| parse_fix(s))
        .collect::<anyhow::Result<_>>()?;
    let free = chain.reduce(&fixed)?;
    let n = free.n();
    let seed_q = match &a.seed_q {
        Some(s) => Some(
            checked_seed(&free, &parse_q(s, "seed-q", chain.dof())?)
                .map_err(|e| usage(format!("--seed-q: {e}")))?,
        ),
        None => None,
    };
    opts.prefer = match a.prefer {
        PreferArg::First => Prefer::First,
        PreferArg::Closest => Prefer::Closest,
        PreferArg::Margin => Prefer::Margin,
        PreferArg::Manipulability => Prefer::Manipulability,
    };
    opts.pool = a.pool;
    opts.prefer_in_f = a.prefer_in_f;
    if let Some(ms) = a.budget_ms {
        if !(ms.is_finite() && ms > 0.0) {
            usage_bail!("--budget-ms {ms}: must be a positive number of milliseconds");
        }
        opts.budget = Some(std::time::Duration::from_secs_f64(ms / 1000.0));
    }
    if let Some(r) = &a.reference {
        let q = parse_q(r, "reference", chain.dof())?;
        opts.reference = Some(free.free_of(&q));
    }
    if a.trajectory {
        if a.prefer != PreferArg::First && a.prefer != PreferArg::Closest {
            usage_bail!("--trajectory implies --prefer closest");
        }
        if a.resume {
            usage_bail!("--trajectory does not take --resume");
        }
        if !(a.max_step.is_finite() && a.max_step > 0.0) {
            usage_bail!("--max-step must be a positive number");
        }
    }
    opts.validate()?;
    let to_stdout = a.out.as_os_str() == "-";
    if to_stdout && a.resume {
        usage_bail!("--resume needs an output file, not standard output");
    }
    let format = if to_stdout {
        match a.format {
            FormatArg::Csv => SolutionFormat::Csv,
            FormatArg::Jsonl => SolutionFormat::Jsonl,
        }
    } else {
        // Every file the run reads is an input no output may replace.
        let robot = Path::new(&a.robot);
        let mut inputs = vec![a.poses.as_path()];
        if robot.is_file() {
            inputs.push(robot);
        }
        if let Some(s) = &a.seeds {
            inputs.push(s.as_path());
        }
        check_output(&a.out, &inputs)?;
        SolutionFormat::of(&a.out)?
    };
    let layout = Layout::new(format, chain.dof(), opts.solutions > 1, a.trajectory)?;
    let need = estimate_batch_bytes(&free, &opts, a.batch);
    if need > a.max_memory << 20 {
        usage_bail!(
            "--ants {} with --batch {} needs about {} MiB, more than --max-memory {} MiB; \
             lower --batch (answers do not depend on it) or raise --max-memory",
            opts.colony.ants,
            a.batch,
            need >> 20,
            a.max_memory
        );
    }
    let mut reader = PoseReader::open(&a.poses)?;
    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        // A second handler cannot be set in one process; that only happens in tests.
        let _ = ctrlc::set_handler(move || c.store(true, Ordering::SeqCst));
    }
    opts.cancel = Some(cancel.clone());
    let mut backend = make_backend(a.backend, a.quiet)?;
    // What changes answers, for the partial's fingerprint (--resume checks it).
    let info = backend.info();
    // The CPU's answers do not depend on its threads; a GPU's may on the device.
    let device = if info.kind == "cpu" {
        info.kind.clone()
    } else {
        format!("{} {}", info.kind, info.name)
    };
    let answers = format!(
        "{:?} backend={device} seed_q={:?} seeds={:?} trajectory={} max_step={}",
        SolveOptions {
            cancel: None,
            ..opts.clone()
        },
        seed_q,
        a.seeds
            .as_ref()
            .map(|p| p.canonicalize().unwrap_or_else(|_| p.clone())),
        a.trajectory,
        a.max_step,
    );
    let print = fingerprint(&free, layout, &answers);
    let (mut writer, resumed) = if to_stdout {
        (SolutionWriter::stdout(layout)?, Default::default())
    } else if a.resume {
        SolutionWriter::resume(&a.out, layout, &print, &chain.limits())?
    } else {
        (
            SolutionWriter::create(&a.out, layout, &print)?,
            Default::default(),
        )
    };
    let done = resumed.poses;
    let mut paths = Paths::default();
    let mut seed_file = match &a.seeds {
        Some(p) => Some(SeedFile::open(p, chain.dof())?),
        None => None,
    };
    let out_name = if to_stdout {
        "standard output".to_string()
    } else {
        a.out.display().to_string()
    };
    let partial_name = partial_path(&a.out).display().to_string();
    let bar = if a.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        let b = match reader.total() {
            Some(n) => indicatif::ProgressBar::new(n),
            None => indicatif::ProgressBar::no_length(),
        };
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} poses, {per_sec}, {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let mut batch = Vec::new();
    // Skip what an interrupted run already wrote.
    let mut skipped = 0u64;
    while skipped < done {
        let want = (done - skipped).min(a.batch as u64) as usize;
        let got = reader.next_batch(want, &mut batch)?;
        if got == 0 {
            return Err(bad_input(format!(
                "--resume: {partial_name} holds {done} poses, more than {} has",
                a.poses.display()
            )));
        }
        // The partial's poses must be this file's first ones.
        for (k, rec) in batch.iter().enumerate() {
            let at = skipped as usize + k;
            if let Some(id) = resumed.ids.get(at)
                && *id != rec.id
            {
                return Err(bad_input(format!(
                    "--resume: pose {} of {partial_name} has id `{}`, but row {} of {} has id `{}`: \
                         the partial was written for other poses; remove it or run without --resume",
                    at + 1,
                    antik::io::clip(id, 40),
                    at + 1,
                    a.poses.display(),
                    antik::io::clip(&rec.id, 40)
                )));
            }
        }
        if let Some(sf) = seed_file.as_mut() {
            for k in 0..got as u64 {
                // Whether the skipped row is a valid seed does not matter now.
                let _ = sf.need(skipped + k + 1)?;
            }
        }
        skipped += got as u64;
    }
    bar.inc(done);
    let t0 = Instant::now();
    let (mut solved, mut ok, mut invalid, mut total) = (0usize, 0usize, 0usize, done as usize);
    let mut found = 0usize;
    let (mut pes, mut res) = (LogHistogram::new(), LogHistogram::new());
    let interrupted = |written: usize| -> anyhow::Error {
        Exit {
            code: EXIT_INTERRUPTED,
            message: if to_stdout {
                format!("interrupted after {written} poses")
            } else {
                format!(
                    "interrupted: {written} poses are in {partial_name}; run again with --resume to continue"
                )
            },
        }
        .into()
    };
    loop {
        let first_row = reader.rows_read();
        let got = reader.next_batch(a.batch, &mut batch)?;
        if got == 0 {
            break;
        }
        total += got;
        let mut targets = Vec::with_capacity(got);
        let mut rows = Vec::with_capacity(got);
        let mut seeds: Vec<f64> = Vec::with_capacity(got * n);
        let mut keys = Vec::with_capacity(got);
        let mut any_seed = false;
        for (k, rec) in batch.iter_mut().enumerate() {
            // A row's seed: its own, else its row of --seeds, else --seed-q; one that
            // does not fit makes the row invalid.
            let mut seed = None;
            let from_file = match seed_file.as_mut() {
                Some(sf) => Some(sf.need(first_row + k as u64 + 1)?),
                None => None,
            };
            if rec.pose.is_ok() {
                let own = match (rec.seed.take(), from_file) {
                    (Some(q), _) => Some(Ok(q)),
                    (None, Some(Ok(Some(q)))) => Some(Ok(q)),
                    (None, Some(Err(why))) => Some(Err(why)),
                    (None, Some(Ok(None)) | None) => None,
                };
                match own.map(|q| q.and_then(|q| checked_seed(&free, &q))) {
                    Some(Ok(x)) => seed = Some(x),
                    Some(Err(e)) => {
                        rec.pose = Err(format!("row {}: {e}", first_row + k as u64 + 1))
                    }
                    None => seed = seed_q.clone(),
                }
            }
            match &rec.pose {
                Ok(t) => {
                    targets.push(*t);
                    rows.push(first_row + k as u64);
                    keys.push(rec.path.clone());
                    match seed {
                        Some(x) => {
                            any_seed = true;
                            seeds.extend(x);
                        }
                        None => seeds.extend(std::iter::repeat_n(f64::NAN, n)),
                    }
                }
                Err(why) => {
                    invalid += 1;
                    if a.strict {
                        return Err(Exit {
                            code: EXIT_INPUT,
                            message: format!("{}: {why} (--strict)", a.poses.display()),
                        }
                        .into());
                    }
                    if invalid <= 5 && !a.quiet {
                        bar.suspend(|| eprintln!("antik: {}: {why}", a.poses.display()));
                    }
                }
            }
        }
        let solved_batch = if a.trajectory {
            solve_paths(
                &free,
                &targets,
                &rows,
                &keys,
                &seeds,
                &opts,
                &mut paths,
                backend.as_mut(),
            )
        } else {
            let seeds = any_seed.then_some(seeds.as_slice());
            solve_seeded(&free, &targets, &rows, seeds, &opts, backend.as_mut())
                .map(|(o, _)| {
                    let none = vec![None; o.len()];
                    (o, none)
                })
                .map_err(anyhow::Error::from)
        };
        let (outcomes, steps) = match solved_batch {
            Ok(o) => o,
            Err(e) if matches!(e.downcast_ref(), Some(antik::Error::Interrupted)) => {
                return Err(interrupted(total - got));
            }
            Err(e) => return Err(e),
        };
        let mut steps = steps.into_iter();
        let mut it = outcomes.iter();
        let mut out_poses = Vec::with_capacity(got);
        for rec in &batch {
            let mut step = None;
            let o = if rec.pose.is_ok() {
                let o = it.next().expect("one outcome per valid pose");
                step = steps.next().flatten();
                solved += 1;
                if o.converged() {
                    ok += 1;
                }
                found += o.solutions.iter().filter(|s| s.converged).count();
                pes.add(o.solutions[0].pos_err);
                res.add(o.solutions[0].rot_err);
                Some(o)
            } else {
                None
            };
            out_poses.push(outcome_of(rec, o, step, a.max_step));
        }
        writer.write_outcomes(batch.iter().map(|r| r.id.as_str()).zip(&out_poses))?;
        bar.inc(got as u64);
        bar.set_message(format!(
            "{:.2}% converged",
            100.0 * ok as f64 / solved.max(1) as f64
        ));
        if cancel.load(Ordering::SeqCst) {
            return Err(interrupted(total));
        }
    }
    bar.finish_and_clear();
    if total == 0 {
        return Err(bad_input(format!(
            "{}: no poses in the file",
            a.poses.display()
        )));
    }
    if solved == 0 && done == 0 {
        let whereto = if to_stdout {
            "the invalid rows went to standard output".to_string()
        } else {
            format!("{out_name} is not written; the rows are in {partial_name}")
        };
        return Err(bad_input(format!(
            "{}: every row is invalid; nothing was solved ({whereto})",
            a.poses.display()
        )));
    }
    if let Some(sf) = seed_file.as_mut()
        && sf.next()?.is_some()
    {
        return Err(bad_input(format!(
            "{}: has more rows than {} has poses ({total}); {out_name} is not written, the rows are in {partial_name}",
            sf.file,
            a.poses.display()
        )));
    }
    writer.finish()?;
    let secs = t0.elapsed().as_secs_f64();
    if invalid > 5 && !a.quiet {
        eprintln!("antik: {invalid} invalid row(s) were written as `invalid` and not solved");
    }
    if !a.quiet && opts.solutions > 1 {
        eprintln!(
            "antik: {:.3} distinct solutions a pose on average ({found} in all; the count of a pose is its rows with converged = true)",
            found as f64 / solved.max(1) as f64
        );
    }
    if !a.quiet {
        eprintln!(
            "antik: {total} poses ({invalid} invalid{}), {ok}/{solved} converged ({:.2}%), median pos_err {:.1e}, rot_err {:.1e}, {:.2} s, {:.0} poses/s -> {out_name}",
            if done > 0 {
                format!(", {done} resumed")
            } else {
                String::new()
            },
            100.0 * ok as f64 / solved.max(1) as f64,
            pes.median(),
            res.median(),
            secs,
            (total as u64 - done) as f64 / secs,
        );
    }
    Ok(())
}
