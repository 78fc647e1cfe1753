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
    /// From the branch search (`--solutions all` on a 6R arm, a converged solution):
    /// its label and how near a singularity it is.
    pub branch: Option<BranchInfo>,
}

/// A branch's shoulder, elbow and wrist signs (`+1` or `−1`), each where the arm's
/// geometry defines it (see the README's "Every branch").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Label {
    /// `+1` when the wrist point lies on the +(z₁ × z₂) side of the base axis.
    pub shoulder: Option<i8>,
    /// `+1` (elbow up) when the elbow lies above the shoulder–wrist line along the
    /// base axis.
    pub elbow: Option<i8>,
    /// `+1` when (z₄ × z₆) · z₅ > 0.
    pub wrist: Option<i8>,
}

impl Label {
    /// The label's text: `s+e-w+`, a part left out where it is not defined.
    pub fn text(&self) -> String {
        let mut s = String::new();
        for (c, v) in [('s', self.shoulder), ('e', self.elbow), ('w', self.wrist)] {
            if let Some(v) = v {
                s.push(c);
                s.push(if v > 0 { '+' } else { '-' });
            }
        }
        s
    }

    /// The label as a number: bit 0 shoulder `+`, bit 1 elbow `+`, bit 2 wrist `+`
    /// (the `.npy` column; NaN there when a part is not defined).
    pub fn code(&self) -> Option<u8> {
        let bit = |v: Option<i8>, b: u8| v.map(|v| if v > 0 { 1 << b } else { 0 });
        Some(bit(self.shoulder, 0)? | bit(self.elbow, 1)? | bit(self.wrist, 2)?)
    }
}

/// What the branch search says of a solution (`--solutions all`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BranchInfo {
    /// Its shoulder, elbow and wrist signs.
    pub label: Label,
    /// The smallest singular value of its Jacobian, the position rows divided by the
    /// arm's scale (unitless; 0 at a singularity).
    pub sigma_min: f64,
}

impl BranchInfo {
    /// Near a singularity: `sigma_min` below [`NEAR_SINGULAR`].
    pub fn near_singular(&self) -> bool {
        self.sigma_min < NEAR_SINGULAR
    }
}

/// Below this `sigma_min` a branch is near a singularity (two branches within the
/// merge distance there are reported as one).
pub const NEAR_SINGULAR: f64 = 1e-2;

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

/// The closest pair a collision model found, as a clearance.
impl From<crate::collision::Closest> for Clearance {
    fn from(k: crate::collision::Closest) -> Clearance {
        Clearance {
            distance: k.clearance,
            link: k.between.0,
            other: k.between.1,
        }
    }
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
