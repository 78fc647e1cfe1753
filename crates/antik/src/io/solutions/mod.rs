//! Solution files (SPEC §4): CSV, JSON lines or NumPy `.npy`, chosen by extension,
//! or CSV / JSON lines on standard output.
//!
//! What a file holds is one [`Layout`]: the format, the joints, whether a pose may
//! have several rows (the `solution` column) and whether rows carry a trajectory's
//! `max_step`. Rows go to `OUT.partial` after every batch (flushed, so a full disk
//! fails at the first batch, not at the end) through an [`Output`](crate::io::output::Output), which creates
//! the partial exclusively, locks it and renames it to `OUT` only when the run
//! completes, so an interrupted or failed run keeps what it finished, never replaces
//! an older `OUT` and never leaves a file that looks complete. An `.npy` file is
//! written the same way: rows appended, the header's row count patched after every
//! batch, so a partial file always loads.
//!
//! [`SolutionWriter::resume`] continues a `.partial` left by an interrupted run after
//! checking it: the fingerprint recorded beside it must be this run's (the same
//! robot, joints, layout and options), and every row must parse as a row this
//! layout writes, with its joints inside the robot's limits; a last row cut short is
//! dropped, and with several solutions a pose the last pose's group (which may be
//! incomplete). Anything else is refused with the reason.

mod csv;
mod jsonl;
mod npy;
mod read;
mod resume;
mod rows;
mod sink;
mod writer;

pub use read::{SolvedRow, read_solutions};
pub use writer::{Resumed, SolutionWriter};

use crate::error::{Error, Result};
use crate::solve::{Outcome, Status};
use std::path::Path;

/// Solution file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolutionFormat {
    /// CSV (SPEC §4).
    Csv,
    /// JSON lines.
    Jsonl,
    /// NumPy `.npy`, float64, one row a solution.
    Npy,
}

antik_core::named!(SolutionFormat, "format", {
    Csv => "csv": "CSV (SPEC §4)",
    Jsonl => "jsonl": "JSON lines",
    Npy => "npy": "NumPy .npy, float64, one row a solution (not to standard output)",
});

impl SolutionFormat {
    /// The format of `path` by its extension.
    pub fn of(path: &Path) -> Result<Self> {
        match crate::io::extension(path).as_str() {
            "csv" => Ok(SolutionFormat::Csv),
            "jsonl" | "ndjson" => Ok(SolutionFormat::Jsonl),
            "npy" => Ok(SolutionFormat::Npy),
            other => Err(Error::param(
                "out",
                path.display(),
                format!(
                    "unknown solution format `.{}` (expected .csv, .jsonl or .npy)",
                    crate::text::clip(other, 20)
                ),
            )),
        }
    }

    fn name(self) -> &'static str {
        match self {
            SolutionFormat::Csv => "csv",
            SolutionFormat::Jsonl => "jsonl",
            SolutionFormat::Npy => "npy",
        }
    }
}

/// What a solution file holds: its format and columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The format.
    pub format: SolutionFormat,
    /// Joints of the chain (the `q1..qn` columns).
    pub joints: usize,
    /// Several rows a pose: the `solution` column (0-based, best first).
    pub multi: bool,
    /// Trajectories: the `max_step` column (CSV and JSON lines only).
    pub steps: bool,
    /// Collision-aware IK: the `clearance` column (and in JSON lines the `closest`
    /// pair's names).
    pub clearance: bool,
    /// The branch search (`--solutions all`): the `branch` (label) and `sigma_min`
    /// columns.
    pub branches: bool,
}

impl Layout {
    /// A layout, checked: `steps` takes CSV or JSON lines.
    pub fn new(format: SolutionFormat, joints: usize, multi: bool, steps: bool) -> Result<Self> {
        if steps && format == SolutionFormat::Npy {
            return Err(Error::param(
                "out",
                "npy",
                "trajectory output takes .csv or .jsonl",
            ));
        }
        Ok(Layout {
            format,
            joints,
            multi,
            steps,
            clearance: false,
            branches: false,
        })
    }

    /// The same with the `branch` and `sigma_min` columns.
    pub fn with_branches(mut self, on: bool) -> Self {
        self.branches = on;
        self
    }

    /// The same with the `clearance` column.
    pub fn with_clearance(mut self, on: bool) -> Self {
        self.clearance = on;
        self
    }

    /// The CSV header.
    pub fn csv_header(&self) -> Vec<String> {
        let mut h: Vec<String> = vec!["id".into()];
        if self.multi {
            h.push("solution".into());
        }
        h.extend(["converged", "pos_err", "rot_err", "iterations", "status"].map(String::from));
        if self.steps {
            h.push("max_step".into());
        }
        if self.clearance {
            h.push("clearance".into());
        }
        if self.branches {
            h.extend(["branch", "sigma_min"].map(String::from));
        }
        h.extend((1..=self.joints).map(|i| format!("q{i}")));
        h
    }

    /// Columns of an `.npy` row: solution, converged, pos_err, rot_err, iterations,
    /// [clearance,] [branch code, sigma_min,] then the joints.
    fn npy_cols(&self) -> usize {
        5 + self.extra() + self.joints
    }

    /// The `.npy` columns between the iterations and the joints.
    fn extra(&self) -> usize {
        usize::from(self.clearance) + 2 * usize::from(self.branches)
    }

    /// The layout's part of a fingerprint.
    pub fn describe(&self) -> String {
        format!(
            "{} joints={} multi={} steps={} clearance={}{}",
            self.format.name(),
            self.joints,
            self.multi,
            self.steps,
            self.clearance,
            if self.branches { " branches=true" } else { "" }
        )
    }
}

/// One output row: a pose's solution (or its invalid row), borrowed from its outcome.
#[derive(Clone, Copy, Debug)]
pub struct SolutionRow<'a> {
    /// Pose id.
    pub id: &'a str,
    /// 0-based solution index (best first).
    pub solution: usize,
    /// Whether it meets the tolerances with every joint inside its limits.
    pub converged: bool,
    /// Position error (NaN for an invalid row).
    pub pos_err: f64,
    /// Rotation error (NaN for an invalid row).
    pub rot_err: f64,
    /// Colony iterations used.
    pub iterations: usize,
    /// The row's status: `Converged` (written `ok`), `BranchChange`, `NoSolution`, `Collision`
    /// or `Invalid`.
    pub status: &'a Status,
    /// All joint values (empty for an invalid row).
    pub q: &'a [f64],
    /// With trajectories: the largest joint step from the path's last solution.
    pub step: Option<f64>,
    /// With a collision model: the clearance and its closest pair.
    pub clearance: Option<&'a crate::solve::Clearance>,
    /// From the branch search: the label and `sigma_min`.
    pub branch: Option<&'a crate::solve::BranchInfo>,
}

/// The rows of one pose's outcome: one per solution (the best attempt when none
/// converged), or one `invalid` row.
pub fn rows_of<'a>(id: &'a str, o: &'a Outcome) -> impl Iterator<Item = SolutionRow<'a>> + 'a {
    const NO: Status = Status::NoSolution;
    const OK: Status = Status::Converged;
    let invalid = matches!(o.status, Status::Invalid(_)).then_some(SolutionRow {
        id,
        solution: 0,
        converged: false,
        pos_err: f64::NAN,
        rot_err: f64::NAN,
        iterations: 0,
        status: &o.status,
        q: &[],
        step: None,
        clearance: None,
        branch: None,
    });
    let solved = invalid.is_none();
    invalid
        .into_iter()
        .chain(
            o.solutions
                .iter()
                .enumerate()
                .filter(move |_| solved)
                .map(move |(k, s)| SolutionRow {
                    id,
                    solution: k,
                    converged: s.converged,
                    pos_err: s.pos_err,
                    rot_err: s.rot_err,
                    iterations: o.iterations,
                    status: if k == 0 {
                        &o.status
                    } else if s.converged {
                        &OK
                    } else {
                        &NO
                    },
                    q: &s.q,
                    step: if k == 0 { o.step } else { None },
                    clearance: s.clearance.as_ref(),
                    branch: s.branch.as_ref(),
                }),
        )
}

/// A run's fingerprint, recorded beside its partial file: antik's version, the
/// robot's name and joints, the layout, and a hash of `answers`: the caller's text
/// of everything else that changes answers (the reduced chain, the options, the
/// seeds; [`crate::Solver::answers_key`]). One line of JSON.
pub fn fingerprint(robot: &str, joints: usize, layout: Layout, answers: &str) -> String {
    serde_json::json!({
        "antik": env!("CARGO_PKG_VERSION"),
        "robot": robot,
        "joints": joints,
        "layout": layout.describe(),
        "options": format!("{:016x}", crate::text::fnv1a(answers.as_bytes())),
    })
    .to_string()
}

/// What differs between two fingerprints, for the refusal's message.
fn fingerprint_difference(old: &str, new: &str) -> String {
    let (Ok(a), Ok(b)) = (
        serde_json::from_str::<serde_json::Value>(old),
        serde_json::from_str::<serde_json::Value>(new),
    ) else {
        return "its fingerprint is unreadable".into();
    };
    let show = |v: Option<&serde_json::Value>| {
        crate::text::clip(&v.map_or("none".into(), |v| v.to_string()), 60)
    };
    let mut diffs = Vec::new();
    for key in ["antik", "robot", "joints", "layout", "options"] {
        let (x, y) = (a.get(key), b.get(key));
        if x != y {
            diffs.push(match key {
                "antik" => format!("antik {} there, {} here", show(x), show(y)),
                "options" => "the robot's model or the options that change answers differ".into(),
                k => format!("{k}: {} there, {} here", show(x), show(y)),
            });
        }
    }
    if diffs.is_empty() {
        "its fingerprint differs".into()
    } else {
        diffs.join("; ")
    }
}

#[cfg(test)]
mod tests {
    use super::csv::csv_row;
    use super::jsonl::jsonl_row;
    use super::*;
    use crate::solve::Solution;

    fn layout(multi: bool) -> Layout {
        Layout::new(SolutionFormat::Csv, 2, multi, false).unwrap()
    }

    #[test]
    fn a_pose_writes_one_row_a_solution_with_its_status() {
        let sol = |converged| Solution {
            q: vec![0.5, -0.25],
            pos_err: 1e-9,
            rot_err: 0.0,
            converged,
            clearance: None,
            branch: None,
        };
        let o = Outcome {
            status: Status::BranchChange,
            solutions: vec![sol(true), sol(true), sol(false)],
            iterations: 2,
            step: Some(0.7),
        };
        let rows: Vec<SolutionRow> = rows_of("p", &o).collect();
        let statuses: Vec<String> = rows.iter().map(|r| r.status.to_string()).collect();
        assert_eq!(statuses, ["branch-change", "ok", "no-solution"]);
        assert_eq!((rows[0].step, rows[1].step), (Some(0.7), None));
        let bad = Outcome::invalid("row 3: NaN");
        let rows: Vec<SolutionRow> = rows_of("q", &bad).collect();
        assert_eq!(rows.len(), 1);
        assert!(rows[0].q.is_empty() && !rows[0].converged);
    }

    #[test]
    fn resume_reads_back_what_is_written_and_refuses_the_rest() {
        let limits = [[-1.0, 1.0]; 2];
        let header = layout(true).csv_header();
        let ok = csv_row(
            layout(true),
            "p,0,true,1e-9,,3,ok,0.5,-0.25",
            &header,
            &limits,
        )
        .unwrap();
        assert_eq!((ok.id.as_deref(), ok.solution), (Some("p"), 0));
        for (line, why) in [
            ("p,0,true,1e-9,,3,no-solution,0.5,-0.25", "converged = true"),
            ("p,0,true,1e-9,,3,ok,0.5,2", "outside its limits"),
            ("p,x,true,1e-9,,3,ok,0.5,0", "not an index"),
            ("p,0,true,1e-9,,3,ok,0.5", "fields"),
            (
                "p,0,false,,,0,invalid: bad,0.5,0",
                "invalid row with joint values",
            ),
        ] {
            let e = csv_row(layout(true), line, &header, &limits).unwrap_err();
            assert!(e.contains(why), "{line}: {e}");
        }
        let j = jsonl_row(
            layout(false),
            r#"{"id":"p","converged":true,"pos_err":null,"rot_err":0.0,"iterations":1,"status":"ok","q":[0.5,0.0]}"#,
            &limits,
        );
        assert!(j.is_ok(), "{j:?}");
        let j = jsonl_row(
            layout(false),
            r#"{"id":"p","converged":true,"pos_err":0,"rot_err":0,"iterations":1,"status":"ok","q":[0.5,0.0],"extra":1}"#,
            &limits,
        );
        assert!(j.unwrap_err().contains("not this run's"));
    }

    #[test]
    fn fingerprints_say_what_differs() {
        let a = fingerprint("puma560", 6, layout(false), "x");
        assert_eq!(a, fingerprint("puma560", 6, layout(false), "x"));
        let b = fingerprint("kr5", 6, layout(true), "y");
        let why = fingerprint_difference(&a, &b);
        assert!(
            why.contains("robot: \"puma560\" there, \"kr5\" here"),
            "{why}"
        );
        assert!(why.contains("layout") && why.contains("options"), "{why}");
    }
}
