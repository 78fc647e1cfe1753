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
        println!("{name:<10} {desc}");
        if a.verbose {
            let c = antik::robot::builtin(name)?;
            for (i, j) in c.joints.iter().enumerate() {
                println!(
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
                    anyhow::anyhow!("--q: value {} (`{}`) is not a number", i + 1, s.trim())
                })
            })
            .collect::<anyhow::Result<_>>()?;
    if q.len() != chain.dof() {
        anyhow::bail!(
            "--q: {} has {} joints, got {} values",
            chain.name,
            chain.dof(),
            q.len()
        );
    }
    let t = chain.fk(&q);
    for row in t.rows() {
        println!(
            "{:>12.6} {:>12.6} {:>12.6} {:>12.6}",
            row[0], row[1], row[2], row[3]
        );
    }
    println!("{:>12.6} {:>12.6} {:>12.6} {:>12.6}", 0.0, 0.0, 0.0, 1.0);
    if !chain.within_limits(&q) {
        eprintln!("antik: note: q is outside the joint limits");
    }
    Ok(())
}
