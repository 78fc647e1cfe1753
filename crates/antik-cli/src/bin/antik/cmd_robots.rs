//! `antik robots`: the built-in robots.

use antik::Robot;

/// `antik robots`.
#[derive(clap::Args)]
pub struct Args {
    /// Also print each robot's joints and limits.
    #[arg(long)]
    verbose: bool,
    /// A URDF's joints, loaded whole, in the URDF's order (the solution columns of
    /// several targets): each free joint with its kind and limits, each mimic joint
    /// with its master; then the links.
    #[arg(long, value_name = "FILE.urdf")]
    joints: Option<std::path::PathBuf>,
}

/// `antik robots --joints FILE`.
fn list_joints(path: &std::path::Path) -> anyhow::Result<()> {
    let tree = antik::Tree::from_urdf(path)?;
    let inner = tree.inner();
    outln!(
        "{}: {} free joints, {} links, root `{}`",
        tree.name(),
        tree.dof(),
        inner.links.len(),
        tree.root()
    );
    for j in &inner.joints {
        let kind = match (j.kind, j.continuous) {
            (_, true) => "continuous",
            (antik_core::robot::JointKind::Prismatic, _) => "prismatic",
            _ => "revolute",
        };
        match &j.mimic {
            None => {
                let [lo, hi] = inner.vars[j.var].limits;
                let (lo, hi) = (antik::io::num(lo + 0.0), antik::io::num(hi + 0.0));
                outln!("  {:<28} {kind:<10} [{lo}, {hi}]", j.name);
            }
            Some(m) => outln!(
                "  {:<28} {kind:<10} mimics `{m}` (value = {} · `{}` + {})",
                j.name,
                j.multiplier,
                inner.joints[inner.vars[j.var].joint].name,
                j.offset
            ),
        }
    }
    for (name, v) in &inner.held {
        outln!(
            "  {name:<28} held at {} (its limits leave it that value)",
            antik::io::num(*v + 0.0)
        );
    }
    outln!("links: {}", tree.links().join(", "));
    Ok(())
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if let Some(p) = &a.joints {
        return list_joints(p);
    }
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
