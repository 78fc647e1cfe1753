//! The plan file of `antik path` ([`crate::Solver::plan_poses_with`]'s answer, a
//! row a waypoint): written by [`write_plan`], read back, every field checked, by
//! [`read_plan`] (for `antik render --plan` and `antik view --plan`).
//!
//! Columns: `id,segment,step,jump,rung,status,free_angle,q1..qN`. `segment` is
//! empty where the waypoint has no solution, `status` is `ok`, `no-solution` or
//! `invalid: WHY`, `free_angle` is empty without a free axis, and the joints of a
//! waypoint without a solution are `nan`.

use super::csv_field;
use super::poses::PoseRecord;
use crate::{Error, PathPlan, Result, Robot};
use std::io::Write;
use std::path::Path;

/// One waypoint of a plan file read back: its joints (`None`: no solution), whether
/// the step into it is a jump, and its segment.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanRow {
    /// The waypoint's joints, `None` where it has no solution.
    pub q: Option<Vec<f64>>,
    /// Whether the step into it is a jump.
    pub jump: bool,
    /// Its segment, `None` where it has no solution.
    pub segment: Option<u64>,
}

/// Writes the plan of the waypoints `records` (the pose file's rows, in order) for
/// an arm of `n` joints: a header and a row a waypoint.
pub fn write_plan(
    records: &[PoseRecord],
    plan: &PathPlan,
    n: usize,
    out: &mut dyn Write,
) -> std::io::Result<()> {
    let mut header = String::from("id,segment,step,jump,rung,status,free_angle");
    for k in 1..=n {
        header += &format!(",q{k}");
    }
    writeln!(out, "{header}")?;
    let p = &plan.plan;
    for (t, r) in records.iter().enumerate() {
        let status = match (&plan.q[t], &r.pose) {
            (Some(_), _) => "ok".to_string(),
            (None, Err(why)) => format!("invalid: {why}"),
            (None, Ok(_)) => "no-solution".to_string(),
        };
        let angle = plan.angle[t].map_or(String::new(), |v| v.to_string());
        let segment = p.segment[t].map_or(String::new(), |s| s.to_string());
        let mut line = format!(
            "{},{segment},{},{},{},{},{angle}",
            csv_field(&r.id),
            p.step[t],
            p.jump[t],
            plan.rungs[t],
            csv_field(&status)
        );
        match &plan.q[t] {
            Some(q) => q.iter().for_each(|v| line += &format!(",{v}")),
            None => (0..n).for_each(|_| line += ",nan"),
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// Reads a plan file of `robot` back, every field checked: an error names the file,
/// the row and the column. A plan of other joints than the robot's, a joint that is
/// no number, a row with some joints and not others, or no rows is refused.
pub fn read_plan(robot: &Robot, file: &Path) -> Result<Vec<PlanRow>> {
    let name = file.display().to_string();
    let bad = |m: String| Error::file(&name, m);
    let (mut reader, headers) = super::csv_reader(file)?;
    let column = |c: &str| headers.iter().position(|h| h == c);
    let n = robot.dof();
    let (Some(jump), Some(segment)) = (column("jump"), column("segment")) else {
        return Err(bad(
            "no `jump` and `segment` columns: not an `antik path` output".into(),
        ));
    };
    let q: Vec<usize> = (1..=n)
        .map(|k| {
            column(&format!("q{k}")).ok_or_else(|| {
                bad(format!(
                    "no column `q{k}`: not a plan of {}'s {n} joints",
                    robot.name()
                ))
            })
        })
        .collect::<Result<_>>()?;
    if column(&format!("q{}", n + 1)).is_some() {
        return Err(bad(format!(
            "a column `q{}`: a plan of more joints than {}'s {n}",
            n + 1,
            robot.name()
        )));
    }
    let mut rows = Vec::new();
    for (r, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(format!("row {}: {e}", r + 1)))?;
        rows.push(plan_row(&record, r, &headers, &q, jump, segment).map_err(bad)?);
    }
    if rows.is_empty() {
        return Err(bad("no waypoints".into()));
    }
    Ok(rows)
}

/// The waypoint of data row `r` (0-based), from the columns `q`, `jump` and
/// `segment`; an error says the row and column.
fn plan_row(
    record: &csv::StringRecord,
    r: usize,
    headers: &csv::StringRecord,
    q: &[usize],
    jump: usize,
    segment: usize,
) -> std::result::Result<PlanRow, String> {
    let at = |c: usize| format!("row {}, column `{}`", r + 1, &headers[c]);
    let values: Vec<f64> = q
        .iter()
        .map(|&c| {
            record[c]
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("{}: `{}` is no number", at(c), &record[c]))
        })
        .collect::<std::result::Result<_, _>>()?;
    let jump = match record[jump].trim() {
        "true" => true,
        "false" => false,
        other => return Err(format!("{}: `{other}`: expected true or false", at(jump))),
    };
    let segment = match record[segment].trim() {
        "" => None,
        s => Some(
            s.parse::<u64>()
                .map_err(|_| format!("{}: `{s}` is no segment number", at(segment)))?,
        ),
    };
    let solved = values.iter().all(|v| v.is_finite());
    if !solved && values.iter().any(|v| v.is_finite()) {
        return Err(format!("row {}: some joints are numbers, some not", r + 1));
    }
    Ok(PlanRow {
        q: solved.then_some(values),
        jump,
        segment,
    })
}
