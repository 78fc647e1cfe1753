//! `antik fk`: forward kinematics of a robot at given joint values.

use antik::Robot;

/// `antik fk`.
#[derive(clap::Args)]
pub struct Args {
    /// Built-in robot name or robot file.
    #[arg(long)]
    robot: String,
    /// Joint values, comma separated (one per joint).
    #[arg(long, allow_hyphen_values = true)]
    q: String,
    /// URDF: the chain's base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF: the chain's tip link.
    #[arg(long)]
    tip: Option<String>,
    #[command(flatten)]
    tool: crate::common::ToolArg,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let robot = a
        .tool
        .apply(Robot::load(&a.robot, a.base.as_deref(), a.tip.as_deref())?)?;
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
    if q.len() != robot.dof() {
        usage_bail!(
            "--q: {} has {} joints, got {} values",
            robot.name(),
            robot.dof(),
            q.len()
        );
    }
    let t = robot.fk(&q)?;
    let (m, p) = (t.matrix3, t.translation);
    for r in 0..3 {
        outln!(
            "{:>12.6} {:>12.6} {:>12.6} {:>12.6}",
            m.x_axis[r],
            m.y_axis[r],
            m.z_axis[r],
            p[r]
        );
    }
    outln!("{:>12.6} {:>12.6} {:>12.6} {:>12.6}", 0.0, 0.0, 0.0, 1.0);
    if !robot.within_limits(&q) {
        warn!("antik: note: q is outside the joint limits");
    }
    Ok(())
}
