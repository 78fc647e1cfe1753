//! What the format modules and the resume share: a parsed row's key, the scan of a
//! partial's rows into poses, and the checks of a row's status and joints.

use super::Layout;

pub(super) enum ScanError {
    Io(std::io::Error),
    Bad(String),
}

impl From<std::io::Error> for ScanError {
    fn from(e: std::io::Error) -> Self {
        ScanError::Io(e)
    }
}

/// What a checked partial keeps.
pub(super) struct Scan {
    /// Bytes to keep.
    pub(super) keep: u64,
    /// Rows kept.
    pub(super) rows: u64,
    /// The id of each pose kept (`None` for `.npy`).
    pub(super) ids: Vec<Option<String>>,
}

/// One parsed row of a partial: its pose's id (`None` in `.npy`) and solution index.
#[derive(Debug)]
pub(super) struct RowKey {
    pub(super) id: Option<String>,
    pub(super) solution: usize,
}

/// Groups rows into poses: a pose's rows carry solution 0, 1, … in order, under one
/// id. Returns whether `r` starts a new pose.
pub(super) fn starts_pose(
    layout: Layout,
    r: &RowKey,
    last: Option<&RowKey>,
    line: u64,
) -> std::result::Result<bool, String> {
    if !layout.multi || r.solution == 0 {
        return Ok(true);
    }
    match last {
        Some(l) if l.solution + 1 == r.solution && l.id == r.id => Ok(false),
        _ => Err(format!(
            "row {line}: solution {} does not follow the pose's row before it",
            r.solution
        )),
    }
}

/// Rows of a partial as scanned: per row its end offset, whether it starts a pose,
/// and its pose's id; the grouping of a pose's rows is checked as they come.
pub(super) struct Rows {
    pub(super) layout: Layout,
    pub(super) rows: Vec<(u64, bool, Option<String>)>,
    pub(super) last: Option<RowKey>,
}

impl Rows {
    pub(super) fn push(
        &mut self,
        key: RowKey,
        end: u64,
        line: u64,
    ) -> std::result::Result<(), ScanError> {
        let starts =
            starts_pose(self.layout, &key, self.last.as_ref(), line).map_err(ScanError::Bad)?;
        self.rows.push((end, starts, key.id.clone()));
        self.last = Some(key);
        Ok(())
    }

    /// What is kept: with several solutions a pose the last pose's group is dropped
    /// (it may lack solutions).
    pub(super) fn kept(mut self, header_end: u64) -> Scan {
        if self.layout.multi {
            let last = self.rows.iter().rposition(|r| r.1).unwrap_or(0);
            self.rows.truncate(last);
        }
        let keep = self.rows.last().map_or(header_end, |r| r.0);
        let ids = self
            .rows
            .iter()
            .filter(|r| r.1)
            .map(|r| r.2.clone())
            .collect();
        Scan {
            keep,
            rows: self.rows.len() as u64,
            ids,
        }
    }
}

/// Nothing to keep: the partial was cut inside its header.
pub(super) const EMPTY: Scan = Scan {
    keep: 0,
    rows: 0,
    ids: Vec::new(),
};

pub(super) const STATUSES: [&str; 4] = ["ok", "branch-change", "no-solution", "collision"];

/// Checks a row's status against its `converged` flag and whether it has joints.
pub(super) fn check_status(
    status: &str,
    converged: bool,
    has_q: bool,
) -> std::result::Result<(), String> {
    let invalid = status.starts_with("invalid: ");
    if !(invalid || STATUSES.contains(&status)) {
        return Err(format!(
            "unknown status `{}`",
            crate::text::clip(status, 40)
        ));
    }
    let should = status == "ok" || status == "branch-change";
    if converged != should {
        return Err(format!("status `{status}` with converged = {converged}"));
    }
    if invalid == has_q {
        return Err(if invalid {
            "an invalid row with joint values".into()
        } else {
            "a solved row without joint values".into()
        });
    }
    Ok(())
}

/// Checks joint values against the robot's limits.
pub(super) fn check_q(q: &[f64], limits: &[[f64; 2]]) -> std::result::Result<(), String> {
    if q.len() != limits.len() {
        return Err(format!(
            "{} joint values, the robot has {} joints",
            q.len(),
            limits.len()
        ));
    }
    for (k, (v, [lo, hi])) in q.iter().zip(limits).enumerate() {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(format!(
                "joint {} = {} is outside its limits [{lo}, {hi}] (another robot's file?)",
                k + 1,
                crate::io::num(*v)
            ));
        }
    }
    Ok(())
}

/// Whether `s` is a branch label's text (`s+e-w+`, parts left out, or empty).
pub(super) fn is_label(s: &str) -> bool {
    let b = s.as_bytes();
    b.len().is_multiple_of(2)
        && b.chunks(2)
            .all(|c| matches!(c[0], b's' | b'e' | b'w') && matches!(c[1], b'+' | b'-'))
}
