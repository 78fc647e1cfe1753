//! `antik sample`: pose files for tests, benchmarks and the ablation: FK of random
//! in-limit joint vectors (reachable by construction), optionally with joints near
//! their limits or held at fixed values, or targets beyond the arm's reach.

use crate::StdoutError;
use antik::bench::{SplitMix64, random_q};
use antik::io::load_robot_with;
use antik::io::output::{Output, check_output};
use antik::math::Iso;
use std::io::Write;
use std::path::PathBuf;

/// `antik sample`.
#[derive(clap::Args)]
pub struct Args {
    /// Robot: built-in name, `.toml` or `.urdf` file.
    #[arg(long)]
    robot: String,
    /// Number of poses.
    #[arg(long, default_value_t = 1000)]
    poses: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Put this many randomly chosen joints within 0.5 % of their range from a limit.
    #[arg(long, default_value_t = 0)]
    near_limit: usize,
    /// Hold joint J (1-based) at V while sampling: `--fix 2=0.3` (solve with the same
    /// `--fix` to get a reachable problem).
    #[arg(long = "fix", value_name = "J=V", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Targets out of reach: the sampled position is pushed out along its ray by 1.2
    /// to 2 times the arm's reach (the largest |p| seen over 10 000 samples).
    #[arg(long)]
    unreachable: bool,
    /// Output CSV (`id, row, x, y, z, qw, qx, qy, qz`), or `-` for standard output;
    /// with `--joints`, the sampled joints go to `q1..qn` columns as well.
    #[arg(long)]
    out: PathBuf,
    /// Also write the sampled joint values (`q1..qn`).
    #[arg(long)]
    joints: bool,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let chain = load_robot_with(&a.robot, a.base.as_deref(), a.tip.as_deref())?;
    let n = chain.dof();
    if a.near_limit > n {
        usage_bail!("--near-limit {}: the robot has {n} joints", a.near_limit);
    }
    let mut fixed = Vec::new();
    for f in &a.fix {
        let (j, v) = f
            .split_once('=')
            .and_then(|(j, v)| {
                Some((
                    j.trim().parse::<usize>().ok()?,
                    v.trim().parse::<f64>().ok()?,
                ))
            })
            .ok_or_else(|| {
                crate::usage(format!("--fix `{}`: expected J=V", antik::io::clip(f, 40)))
            })?;
        fixed.push((j, v));
    }
    // Checks the fixed values against the limits (the same rules as `solve`).
    chain.reduce(&fixed)?;
    let reach = if a.unreachable {
        let mut r = SplitMix64(a.seed ^ 0x5eed);
        (0..10_000)
            .map(|_| {
                let t = chain.fk(&random_q(&chain, &mut r));
                (t.t[0] * t.t[0] + t.t[1] * t.t[1] + t.t[2] * t.t[2]).sqrt()
            })
            .fold(0.0, f64::max)
    } else {
        0.0
    };
    if a.out.as_os_str() == "-" {
        let mut out = std::io::BufWriter::new(std::io::stdout());
        return write_poses(&a, &chain, &fixed, reach, &mut out).map_err(|e| StdoutError(e).into());
    }
    // The robot file is an input no output may replace; the poses go to OUT.partial
    // and get their name when complete.
    let robot = std::path::Path::new(&a.robot);
    let inputs: Vec<&std::path::Path> = if robot.is_file() { vec![robot] } else { vec![] };
    check_output(&a.out, &inputs)?;
    let mut output = Output::create(&a.out)?;
    let partial = output.partial().to_path_buf();
    let mut out = std::io::BufWriter::new(output.file());
    write_poses(&a, &chain, &fixed, reach, &mut out)
        .and_then(|()| out.flush())
        .map_err(|e| antik::Error::write(&partial, e))?;
    drop(out);
    output.finish()?;
    Ok(())
}

/// The pose file's header and rows.
fn write_poses(
    a: &Args,
    chain: &antik::robot::Chain,
    fixed: &[(usize, f64)],
    reach: f64,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let n = chain.dof();
    let mut rng = SplitMix64(a.seed);
    // `row` (the 0-based row) lets a dataset split over machines key each pose.
    let mut header = String::from("id,row,x,y,z,qw,qx,qy,qz");
    if a.joints {
        for k in 1..=n {
            header += &format!(",q{k}");
        }
    }
    writeln!(out, "{header}")?;
    for i in 0..a.poses {
        let mut q = random_q(chain, &mut rng);
        // `near_limit` distinct joints, chosen at random (a partial shuffle).
        let mut order: Vec<usize> = (0..n).collect();
        for i in 0..a.near_limit {
            let j = i + (rng.next_u64() % (n - i) as u64) as usize;
            order.swap(i, j);
            let k = order[i];
            let [lo, hi] = chain.joints[k].limits;
            let eps = 0.005 * (hi - lo) * rng.f64();
            q[k] = if rng.f64() < 0.5 { lo + eps } else { hi - eps };
        }
        for &(j, v) in fixed {
            q[j - 1] = v;
        }
        let mut t: Iso = chain.fk(&q);
        if a.unreachable {
            let r = (t.t[0] * t.t[0] + t.t[1] * t.t[1] + t.t[2] * t.t[2])
                .sqrt()
                .max(1e-9);
            let s = reach * rng.range(1.2, 2.0) / r;
            t.t = [t.t[0] * s, t.t[1] * s, t.t[2] * s];
        }
        let w = t.to_quat();
        let mut line = format!(
            "s{i},{i},{},{},{},{},{},{},{}",
            t.t[0], t.t[1], t.t[2], w[0], w[1], w[2], w[3]
        );
        if a.joints {
            for v in &q {
                line += &format!(",{v}");
            }
        }
        writeln!(out, "{line}")?;
    }
    out.flush()
}
