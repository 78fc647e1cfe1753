//! `antik solve`: many target poses in, joint solutions out.

use crate::common::{SolveArgs, make_backend};
use antik::backend::BackendChoice;
use antik::experiment::median;
use antik::io::load_robot_with;
use antik::io::poses::read_poses;
use antik::io::solutions::{SolutionRow, SolutionWriter};
use antik::solve::solve_batch;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// `antik solve`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// Target poses: `.csv`, `.npy` or `.jsonl`.
    #[arg(long)]
    poses: PathBuf,
    /// Solutions: `.csv`, `.npy` or `.jsonl` (written as `OUT.partial` until done).
    #[arg(long)]
    out: PathBuf,
    /// Backend.
    #[arg(long, value_enum, default_value = "auto")]
    backend: BackendChoice,
    /// Hold joint J (1-based) at value V: `--fix 1=0 --fix 6=1.5708`.
    #[arg(long = "fix", value_name = "J=V")]
    fix: Vec<String>,
    /// Poses solved per batch (rows are written after each batch).
    #[arg(long, default_value_t = 4096)]
    batch: usize,
    /// Abort on the first invalid row instead of marking it invalid.
    #[arg(long)]
    strict: bool,
    /// No progress bar, no summary.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    solve: SolveArgs,
}

fn parse_fix(s: &str) -> anyhow::Result<(usize, f64)> {
    let (j, v) = s
        .split_once('=')
        .ok_or_else(|| anyhow::anyhow!("--fix `{s}`: expected J=V, for example 6=1.5708"))?;
    let j: usize = j
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("--fix `{s}`: joint `{j}` is not a number"))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("--fix `{s}`: value `{v}` is not a number"))?;
    Ok((j, v))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let opts = a.solve.options()?;
    if a.batch == 0 {
        anyhow::bail!("--batch must be at least 1");
    }
    let chain = load_robot_with(&a.robot, a.solve.base.as_deref(), a.solve.tip.as_deref())?;
    let fixed: Vec<(usize, f64)> = a
        .fix
        .iter()
        .map(|s| parse_fix(s))
        .collect::<anyhow::Result<_>>()?;
    let free = chain.reduce(&fixed)?;
    let records = read_poses(&a.poses)?;
    let invalid = records.iter().filter(|r| r.pose.is_err()).count();
    if invalid > 0 {
        for r in records.iter().filter_map(|r| r.pose.as_ref().err()).take(5) {
            eprintln!("antik: {}: {r}", a.poses.display());
        }
        if a.strict {
            anyhow::bail!("{}: {invalid} invalid row(s) (--strict)", a.poses.display());
        }
        eprintln!("antik: {invalid} invalid row(s) will be written as `invalid` and not solved");
    }
    let mut backend = make_backend(a.backend, a.quiet)?;
    let mut writer = SolutionWriter::create(&a.out, chain.dof(), opts.solutions > 1)?;
    let bar = if a.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(records.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} poses, {per_sec}, {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let t0 = Instant::now();
    let (mut solved, mut ok) = (0usize, 0usize);
    let (mut pes, mut res) = (Vec::new(), Vec::new());
    for chunk in records.chunks(a.batch) {
        let targets: Vec<_> = chunk
            .iter()
            .filter_map(|r| r.pose.as_ref().ok().copied())
            .collect();
        let outcomes = solve_batch(&free, &targets, &opts, backend.as_mut())?;
        let mut it = outcomes.into_iter();
        let mut rows = Vec::new();
        for rec in chunk {
            match &rec.pose {
                Err(why) => rows.push(SolutionRow {
                    id: rec.id.clone(),
                    solution: 0,
                    converged: false,
                    pos_err: f64::NAN,
                    rot_err: f64::NAN,
                    iterations: 0,
                    status: format!("invalid: {why}"),
                    q: Vec::new(),
                }),
                Ok(_) => {
                    let o = it.next().expect("one outcome per valid pose");
                    solved += 1;
                    if o.converged() {
                        ok += 1;
                    }
                    pes.push(o.solutions[0].pos_err);
                    res.push(o.solutions[0].rot_err);
                    for (k, s) in o.solutions.iter().enumerate() {
                        rows.push(SolutionRow {
                            id: rec.id.clone(),
                            solution: k,
                            converged: s.converged,
                            pos_err: s.pos_err,
                            rot_err: s.rot_err,
                            iterations: o.iterations,
                            status: if s.converged {
                                "ok".into()
                            } else {
                                "no-solution".into()
                            },
                            q: s.q.clone(),
                        });
                    }
                }
            }
        }
        writer.write(&rows)?;
        bar.inc(chunk.len() as u64);
        bar.set_message(format!(
            "{:.2}% converged",
            100.0 * ok as f64 / solved.max(1) as f64
        ));
    }
    writer.finish()?;
    bar.finish_and_clear();
    if solved == 0 {
        anyhow::bail!(
            "{}: every row is invalid; nothing was solved (the rows are in {})",
            a.poses.display(),
            a.out.display()
        );
    }
    let secs = t0.elapsed().as_secs_f64();
    if !a.quiet {
        eprintln!(
            "antik: {} poses ({} invalid), {ok}/{solved} converged ({:.2}%), median pos_err {:.1e}, rot_err {:.1e}, {:.2} s, {:.0} poses/s -> {}",
            records.len(),
            invalid,
            100.0 * ok as f64 / solved.max(1) as f64,
            median(&pes),
            median(&res),
            secs,
            records.len() as f64 / secs,
            a.out.display()
        );
    }
    Ok(())
}
