//! `antik robots`: the built-in robots.

use antik::Robot;

/// `antik robots`.
#[derive(clap::Args)]
pub struct Args {
    /// Also print each robot's joints and limits.
    #[arg(long)]
    verbose: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    for (name, desc) in Robot::builtins() {
        outln!("{name:<10} {desc}");
        if a.verbose {
            let r = Robot::builtin(name)?;
            for (i, (l, p)) in r.limits().iter().zip(r.prismatic()).enumerate() {
                let kind = if p { "Prismatic" } else { "Revolute" };
                outln!("    q{:<2} {kind} limits [{:.4}, {:.4}]", i + 1, l[0], l[1]);
            }
        }
    }
    Ok(())
}
