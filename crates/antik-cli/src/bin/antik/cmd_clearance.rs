//! `antik clearance`: the clearance of joint vectors from a world and the robot
//! itself.

use crate::common::CollisionArgs;
use antik::{Collision, Robot};
use std::path::PathBuf;

/// `antik clearance`.
#[derive(clap::Args)]
#[group(id = "configurations", required = true, multiple = false)]
pub struct Args {
    #[command(flatten)]
    robot: crate::common::RobotArgs,
    /// Joint values, comma separated (all joints).
    #[arg(long, allow_hyphen_values = true, group = "configurations")]
    q: Option<String>,
    /// A file of joint vectors: CSV with columns `q1..qn` (a solution file, for
    /// example) or `seed1..seedn`, JSON lines (`.jsonl`, each with `q` or `seed`: a
    /// solution file's lines) or an `.npy` array (N, n); one line of output a row,
    /// `row` its 1-based data row (a row without joints, as an `invalid` solution
    /// row, gets empty fields).
    #[arg(long, group = "configurations")]
    joints: Option<PathBuf>,
    #[command(flatten)]
    collision: CollisionArgs,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut robot = a.robot.load()?;
    let Some(c) = a.collision.load(&mut robot)? else {
        usage_bail!("--spheres or --world is needed");
    };
    outln!("row,clearance,link,other,collision_free");
    if let Some(s) = &a.q {
        let q = crate::common::parse_q(s, "q", robot.dof())?;
        outln!("{}", line(&c, &robot, 1, Some(&q))?);
        return Ok(());
    }
    let file = a.joints.as_ref().expect("clap: q or joints");
    let mut rdr = antik::io::seeds::SeedReader::open(file, robot.dof())?;
    while let Some(row) = rdr.next_row()? {
        let q = row.map_err(crate::bad_input)?;
        outln!("{}", line(&c, &robot, rdr.rows_read(), q.as_deref())?);
    }
    Ok(())
}

/// One output line: the clearance of `q` at `row` and whether it is collision-free.
fn line(c: &Collision, robot: &Robot, row: u64, q: Option<&[f64]>) -> anyhow::Result<String> {
    let Some(q) = q else {
        return Ok(format!("{row},,,,"));
    };
    let (k, free) = c.check(robot, q)?;
    Ok(match k {
        Some(k) => format!(
            "{row},{},{},{},{free}",
            k.distance,
            antik::io::csv_field(&k.link),
            antik::io::csv_field(&k.other)
        ),
        None => format!("{row},,,,{free}"),
    })
}
