//! Solution files read back (CSV or JSON lines, as [`super::SolutionWriter`] writes
//! them): each row's id, solution number, whether it converged, and its joints.

use crate::{Error, Result, Robot};
use std::path::Path;

/// One row of a solution file that has joints.
#[derive(Clone, Debug, PartialEq)]
pub struct SolvedRow {
    /// The row's `id` (its 0-based row where the file has none).
    pub id: String,
    /// The `solution` field as written (several solutions a pose), if any.
    pub solution: Option<String>,
    /// The `converged` field (`true` where the file has none).
    pub converged: bool,
    /// The joints, one a joint of the robot.
    pub q: Vec<f64>,
}

/// The rows with joints of a solution file of `robot` (`.jsonl`/`.json`: JSON
/// lines, anything else CSV); rows without joints (no solution) are skipped. An
/// error names the file, and the row and column of a bad value, or the joints that
/// do not match the robot's.
pub fn read_solutions(robot: &Robot, file: &Path) -> Result<Vec<SolvedRow>> {
    let jsonl = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("jsonl") || e.eq_ignore_ascii_case("json"));
    if jsonl {
        read_jsonl(robot, file)
    } else {
        read_csv(robot, file)
    }
}

fn read_csv(robot: &Robot, f: &Path) -> Result<Vec<SolvedRow>> {
    let name = f.display().to_string();
    let bad = |m: String| Error::file(&name, m);
    let (mut reader, headers) = crate::io::csv_reader(f)?;
    let column = |c: &str| headers.iter().position(|h| h.trim() == c);
    let n = robot.dof();
    let found = (1..)
        .take_while(|k| column(&format!("q{k}")).is_some())
        .count();
    if found != n {
        return Err(bad(format!(
            "columns q1..q{found}: {} has {n} joints{}",
            robot.name(),
            if found == 0 {
                " (no column q1: not an antik solve output)"
            } else {
                ""
            }
        )));
    }
    let q: Vec<usize> = (1..=n).filter_map(|k| column(&format!("q{k}"))).collect();
    let (id, sol, conv) = (column("id"), column("solution"), column("converged"));
    let mut rows = Vec::new();
    for (r, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(format!("row {}: {e}", r + 1)))?;
        if q.iter().all(|&c| record[c].trim().is_empty()) {
            continue;
        }
        let values = q
            .iter()
            .map(|&c| {
                let v = record[c].trim();
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        bad(format!(
                            "row {}, column `{}`: `{v}` is not a number",
                            r + 1,
                            &headers[c]
                        ))
                    })
            })
            .collect::<Result<Vec<f64>>>()?;
        rows.push(SolvedRow {
            id: id.map_or(r.to_string(), |c| record[c].to_string()),
            solution: sol.map(|c| record[c].to_string()),
            converged: conv.is_none_or(|c| record[c].trim() != "false"),
            q: values,
        });
    }
    Ok(rows)
}

fn read_jsonl(robot: &Robot, f: &Path) -> Result<Vec<SolvedRow>> {
    use std::io::BufRead as _;
    let name = f.display().to_string();
    let bad = |m: String| Error::file(&name, m);
    let file = std::fs::File::open(f).map_err(|e| Error::io(f, e))?;
    let n = robot.dof();
    let mut rows = Vec::new();
    for (r, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| bad(format!("line {}: {e}", r + 1)))?;
        if line.trim().is_empty() {
            continue;
        }
        let v: serde_json::Value = serde_json::from_str(&line)
            .map_err(|e| bad(format!("line {}: not JSON ({e})", r + 1)))?;
        let Some(q) = v.get("q").filter(|q| !q.is_null()) else {
            continue;
        };
        let q: Vec<f64> = q
            .as_array()
            .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
            .unwrap_or_default();
        if q.len() != n {
            return Err(bad(format!(
                "line {}: `q` has {} joint values, {} has {n} joints",
                r + 1,
                q.len(),
                robot.name()
            )));
        }
        rows.push(SolvedRow {
            id: v
                .get("id")
                .and_then(|x| x.as_str())
                .map_or(r.to_string(), str::to_string),
            solution: v.get("solution").map(|s| s.to_string()),
            converged: v.get("converged").and_then(|c| c.as_bool()).unwrap_or(true),
            q,
        });
    }
    Ok(rows)
}
