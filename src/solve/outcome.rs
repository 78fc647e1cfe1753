//! What a solve returns: per pose an [`Outcome`] with a typed [`Status`] and its
//! [`Solution`]s, best first.

/// How a pose ended.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Status {
    /// At least one solution meets the tolerances with every joint in its limits.
    Converged,
    /// Converged, on a trajectory, but its largest joint step from the path's last
    /// converged solution exceeds the path's `max_step`: a jump to another branch.
    BranchChange,
    /// None does; the solutions hold the best attempt (inside the limits).
    NoSolution,
    /// With a collision model: the best attempt meets the pose inside the limits,
    /// but collides (with the world or the robot itself); no collision-free solution
    /// was found.
    Collision,
    /// The target (or its seed) is not usable: not solved. Names the row and why.
    Invalid(String),
}

impl Status {
    /// Whether the pose has a solution (converged, on its branch or not).
    pub fn converged(&self) -> bool {
        matches!(self, Status::Converged | Status::BranchChange)
    }
}

impl std::fmt::Display for Status {
    /// The solution files' `status` column: `ok`, `branch-change`, `no-solution` or
    /// `invalid: why`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Status::Converged => f.write_str("ok"),
            Status::BranchChange => f.write_str("branch-change"),
            Status::NoSolution => f.write_str("no-solution"),
            Status::Collision => f.write_str("collision"),
            Status::Invalid(why) => write!(f, "invalid: {why}"),
        }
    }
}

/// One returned joint solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// All joint values of the chain (fixed joints included).
    pub q: Vec<f64>,
    /// Position error.
    pub pos_err: f64,
    /// Rotation error.
    pub rot_err: f64,
    /// Whether it meets the tolerances (inside the limits, and collision-free with a
    /// collision model).
    pub converged: bool,
    /// With a collision model: its clearance and what it is measured between.
    pub clearance: Option<Clearance>,
}

/// A configuration's clearance from the world and the robot itself.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    /// Robot units, signed: the smallest distance between a sphere and an obstacle,
    /// or two spheres of links that may collide, minus their radii (buffers not
    /// included); negative is a collision.
    pub distance: f64,
    /// The link of the closest pair.
    pub link: String,
    /// What it is closest to: an obstacle's name, or another link.
    pub other: String,
}

/// The outcome of one target pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// How the pose ended.
    pub status: Status,
    /// Best first: the distinct solutions found, or the best attempt; empty when
    /// invalid.
    pub solutions: Vec<Solution>,
    /// Colony iterations used.
    pub iterations: usize,
    /// On a trajectory: the largest joint step of the first solution from the path's
    /// last converged solution (`None` for the first pose of a path, a pose without
    /// a solution, or outside trajectories).
    pub step: Option<f64>,
}

impl Outcome {
    /// An invalid pose's outcome.
    pub fn invalid(why: impl Into<String>) -> Outcome {
        Outcome {
            status: Status::Invalid(why.into()),
            solutions: Vec::new(),
            iterations: 0,
            step: None,
        }
    }

    /// Whether the best solution meets the tolerances.
    pub fn converged(&self) -> bool {
        self.status.converged()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_text_is_the_files_column() {
        assert_eq!(Status::Converged.to_string(), "ok");
        assert_eq!(Status::BranchChange.to_string(), "branch-change");
        assert_eq!(Status::NoSolution.to_string(), "no-solution");
        assert_eq!(
            Status::Invalid("row 3: NaN".into()).to_string(),
            "invalid: row 3: NaN"
        );
        assert!(Status::BranchChange.converged() && !Status::NoSolution.converged());
    }
}
