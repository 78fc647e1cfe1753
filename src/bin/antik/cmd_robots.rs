//! `antik robots` and `antik fk`.

use antik::io::load_robot;
use antik::robot::BUILTINS;

/// `antik robots`.
#[derive(clap::Args)]
pub struct Args {
    /// Also print each robot's joints and limits.
    #[arg(long)]
    verbose: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    for (name, desc) in BUILTINS {
        outln!("{name:<10} {desc}");
        if a.verbose {
            let c = antik::robot::builtin(name)?;
            for (i, j) in c.joints.iter().enumerate() {
                outln!(
                    "    q{:<2} {:?} limits [{:.4}, {:.4}]",
                    i + 1,
                    j.kind,
                    j.limits[0],
                    j.limits[1]
                );
            }
        }
    }
    Ok(())
}

/// `antik fk`.
#[derive(clap::Args)]
pub struct FkArgs {
    /// Built-in robot name or robot file.
    #[arg(long)]
    robot: String,
    /// Joint values, comma separated (one per joint).
    #[arg(long, allow_hyphen_values = true)]
    q: String,
}

pub fn fk(a: FkArgs) -> anyhow::Result<()> {
    let chain = load_robot(&a.robot)?;
    let q: Vec<f64> =
        a.q.split(',')
            .enumerate()
            .map(|(i, s)| {
                s.trim().parse::<f64>().map_err(|_| {
                    crate::usage(format!(
                        "--q: value {} (`{}`) is not a number",
                        i + 1,
                        antik::io::clip(s.trim(), 40)
                    ))
                })
            })
            .collect::<anyhow::Result<_>>()?;
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        usage_bail!("--q: value {} is {}, not a finite number", i + 1, q[i]);
    }
    if q.len() != chain.dof() {
        usage_bail!(
            "--q: {} has {} joints, got {} values",
            chain.name,
            chain.dof(),
            q.len()
        );
    }
    let t = chain.fk(&q);
    for row in t.rows() {
        outln!(
            "{:>12.6} {:>12.6} {:>12.6} {:>12.6}",
            row[0],
            row[1],
            row[2],
            row[3]
        );
    }
    outln!("{:>12.6} {:>12.6} {:>12.6} {:>12.6}", 0.0, 0.0, 0.0, 1.0);
    if !chain.within_limits(&q) {
        eprintln!("antik: note: q is outside the joint limits");
    }
    Ok(())
}
