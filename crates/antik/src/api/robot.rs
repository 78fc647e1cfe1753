//! The library's front door: a [`Robot`], a [`Solver`] built over it, typed
//! outcomes, glam's `DAffine3` at the boundary. The command line and the Python
//! package are clients of this façade.

use crate::error::{Error, Result};

use crate::robot::{Chain, JointKind};
use glam::DAffine3;
use std::path::Path;

/// A serial arm: a built-in, a TOML DH file or a URDF chain.
#[derive(Clone, Debug)]
pub struct Robot {
    chain: Chain,
}

impl Robot {
    /// A built-in arm by name (any case): `paper`, `puma560`, `stanford`, `kr5`,
    /// `irb140`, `ur5`, `panda`, `lwr4`.
    pub fn builtin(name: &str) -> Result<Robot> {
        crate::io::builtin_robot(name).map(|chain| Robot { chain })
    }

    /// The chain of a URDF file between the links `base` and `tip`.
    pub fn from_urdf(path: impl AsRef<Path>, base: &str, tip: &str) -> Result<Robot> {
        Self::from_urdf_with(path, Some(base), Some(tip))
    }

    /// As [`Robot::from_urdf`]; `None` takes the root link, or the single leaf.
    pub fn from_urdf_with(
        path: impl AsRef<Path>,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Robot> {
        let path = path.as_ref();
        let text = crate::io::read_robot_text(path)?;
        let chain = crate::robot::parse_urdf(&text, base, tip, &path.display().to_string())?;
        Ok(Robot { chain })
    }

    /// A URDF given as text (`source` names it in messages), the chain between
    /// `base` and `tip` (`None`: the root link, or the single leaf).
    pub fn from_urdf_str(
        text: &str,
        base: Option<&str>,
        tip: Option<&str>,
        source: &str,
    ) -> Result<Robot> {
        crate::robot::parse_urdf(text, base, tip, source).map(|chain| Robot { chain })
    }

    /// A TOML DH robot given as text (`source` names it in messages).
    pub fn from_toml_str(text: &str, source: &str) -> Result<Robot> {
        crate::io::parse_robot_toml(text, source).map(|chain| Robot { chain })
    }

    /// A TOML DH robot file (the format in the README).
    pub fn from_toml(path: impl AsRef<Path>) -> Result<Robot> {
        let path = path.as_ref();
        let text = crate::io::read_robot_text(path)?;
        let chain = crate::io::parse_robot_toml(&text, &path.display().to_string())?;
        Ok(Robot { chain })
    }

    /// The name `antik --robot` takes for it: its file, or the built-in's name.
    pub fn spec(&self) -> &str {
        let s = &self.chain.source;
        s.strip_prefix("built-in ").unwrap_or(s)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.chain.name
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// `[lower, upper]` of every joint (rad, or robot units for a prismatic joint).
    pub fn limits(&self) -> Vec<[f64; 2]> {
        self.chain.joints.iter().map(|j| j.limits).collect()
    }

    /// The same robot with every joint's limits narrowed to `limits` (one
    /// `[lower, upper]` a joint, each finite, in order and inside the robot's own;
    /// equal bounds hold the joint): MoveIt's consistency limits around a seed, for
    /// example. An error names the joint.
    pub fn with_limits(&self, limits: &[[f64; 2]]) -> Result<Robot> {
        if limits.len() != self.dof() {
            return Err(Error::param(
                "limits",
                limits.len(),
                format!(
                    "need one [lower, upper] for each of the {} joints",
                    self.dof()
                ),
            ));
        }
        let mut chain = self.chain.clone();
        for (k, (j, &[lo, hi])) in chain.joints.iter_mut().zip(limits).enumerate() {
            let [a, b] = j.limits;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo >= a && hi <= b) {
                return Err(Error::param(
                    "limits",
                    format!("[{}, {}]", crate::text::num(lo), crate::text::num(hi)),
                    format!(
                        "joint {}: need finite lower ≤ upper inside its limits [{}, {}]",
                        k + 1,
                        crate::text::num(a),
                        crate::text::num(b)
                    ),
                ));
            }
            j.limits = [lo, hi];
        }
        Ok(Robot { chain })
    }

    /// The joints beside the chain that carry its hanging links (a gripper's
    /// fingers below the tip): name, the value each is held at, its limits.
    pub fn held_joints(&self) -> Vec<(String, f64, [f64; 2])> {
        self.chain
            .held_joints()
            .into_iter()
            .map(|j| (j.name.clone(), j.value, j.limits))
            .collect()
    }

    /// The same robot with joints beside the chain held at the values given
    /// (`--hold NAME=VALUE`; a finger open for a grasp) instead of their defaults
    /// (0, or the nearest limit when 0 lies outside). An error names a joint that
    /// is not one of [`Robot::held_joints`] or a value outside its limits.
    pub fn with_holds(&self, holds: &[(String, f64)]) -> Result<Robot> {
        let mut chain = self.chain.clone();
        for (name, value) in holds {
            chain.hold(name, *value)?;
        }
        Ok(Robot { chain })
    }

    /// The same robot with its tool frame at `pose` (`x y z qw qx qy qz`, in the
    /// frame of link `link`): what it solves and reports is that frame's pose (a
    /// torch's tip, a gripper's TCP), with no edited robot file (`--tool
    /// LINK=x,y,z,qw,qx,qy,qz`). `link` moves with the chain's last joint (its tip,
    /// or a link rigid on it). An error names the link, or a pose that is not
    /// finite or whose quaternion is not a unit one.
    pub fn with_tool(&self, link: &str, pose: &[f64; 7]) -> Result<Robot> {
        Ok(Robot {
            chain: self.chain.with_tool(link, tool_offset(link, pose)?)?,
        })
    }

    /// Whether each joint is prismatic (else revolute).
    pub fn prismatic(&self) -> Vec<bool> {
        self.chain
            .joints
            .iter()
            .map(|j| j.kind == JointKind::Prismatic)
            .collect()
    }

    /// The tool pose at joint values `q` (one per joint, finite).
    pub fn fk(&self, q: &[f64]) -> Result<DAffine3> {
        self.check_q(q, 0)?;
        Ok(self.chain.fk(q).into())
    }

    /// The tool poses of joint vectors stored one after another (`dof` values each).
    pub fn fk_batch(&self, qs: &[f64]) -> Result<Vec<DAffine3>> {
        let n = self.dof();
        if !qs.len().is_multiple_of(n) {
            return Err(Error::param(
                "q",
                qs.len(),
                format!("need a multiple of {n} values (one vector of {n} a pose)"),
            ));
        }
        qs.chunks(n)
            .enumerate()
            .map(|(i, q)| {
                self.check_q(q, i)?;
                Ok(self.chain.fk(q).into())
            })
            .collect()
    }

    fn check_q(&self, q: &[f64], row: usize) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::param(
                "q",
                q.len(),
                format!("{} has {} joints", self.chain.name, self.dof()),
            ));
        }
        if let Some(k) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::param(
                "q",
                q[k],
                format!("row {row}, joint {}: not finite", k + 1),
            ));
        }
        Ok(())
    }

    /// A robot as the command line names it: a built-in name (any case), or a
    /// `.toml` or `.urdf` file; `base` and `tip` choose a URDF chain's links and are
    /// an error for any other robot (they would be ignored).
    pub fn load(spec: &str, base: Option<&str>, tip: Option<&str>) -> Result<Robot> {
        let urdf = crate::io::extension(Path::new(spec)) == "urdf";
        if !urdf && (base.is_some() || tip.is_some()) {
            let which = if base.is_some() { "base" } else { "tip" };
            return Err(Error::param(
                which,
                crate::text::clip(base.or(tip).unwrap_or_default(), 40),
                format!(
                    "chooses a URDF chain's link; {} is not a URDF",
                    crate::text::clip(spec, 80)
                ),
            ));
        }
        crate::io::load_robot_with(spec, base, tip).map(|chain| Robot { chain })
    }

    /// The built-in robots: their names and what each is.
    pub fn builtins() -> &'static [(&'static str, &'static str)] {
        crate::robot::BUILTINS
    }

    /// Whether every joint of `q` lies within its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof() && self.chain.within_limits(q)
    }

    /// The names of the built-in robots.
    pub fn builtin_names() -> Vec<&'static str> {
        crate::robot::builtin_names()
    }

    /// The underlying chain model: the engine's view (`antik_core`, not a stable
    /// interface).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
}

/// A tool frame's offset from link `link`, `x y z qw qx qy qz` (`--tool
/// LINK=…`), checked: finite, a unit quaternion; an error names the link.
pub(crate) fn tool_offset(link: &str, pose: &[f64; 7]) -> Result<crate::math::Iso> {
    let field = format!("tool {}", crate::text::clip(link, 80));
    if pose.iter().any(|v| !v.is_finite()) {
        return Err(Error::param(&field, "", "the pose is not finite"));
    }
    crate::math::Iso::from_pose7(pose).map_err(|n| {
        Error::param(
            &field,
            "",
            format!("the quaternion's norm is {}, not 1", crate::text::num(n)),
        )
    })
}
