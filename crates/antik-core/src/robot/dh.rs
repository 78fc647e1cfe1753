//! Denavit–Hartenberg tables, standard and modified (Craig), and their reduction
//! to the one chain form.

use super::chain::{Chain, Joint, JointKind, LinkFrame, MAX_ANGLE, MAX_LENGTH};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::text::num;

/// Which DH convention a table uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// `T = Rz(θ)·Tz(d)·Tx(a)·Rx(α)` (the paper's eq. 1).
    Standard,
    /// Craig's `T = Rx(α)·Tx(a)·Rz(θ)·Tz(d)`.
    Modified,
}

/// One row of a DH table, with the Robotics Toolbox's semantics:
/// revolute `θ = q + offset` with `d` constant, prismatic `d = q + offset` with `θ` constant.
#[derive(Clone, Debug, PartialEq)]
pub struct DhJoint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Link offset d (constant for revolute joints).
    pub d: f64,
    /// Joint angle θ (constant for prismatic joints).
    pub theta: f64,
    /// Link length a.
    pub a: f64,
    /// Link twist α.
    pub alpha: f64,
    /// Offset added to q.
    pub offset: f64,
    /// Limits on q.
    pub limits: [f64; 2],
}

impl DhJoint {
    /// A revolute joint.
    pub fn revolute(d: f64, a: f64, alpha: f64, limits: [f64; 2]) -> Self {
        DhJoint {
            kind: JointKind::Revolute,
            d,
            theta: 0.0,
            a,
            alpha,
            offset: 0.0,
            limits,
        }
    }

    /// A prismatic joint.
    pub fn prismatic(theta: f64, a: f64, alpha: f64, limits: [f64; 2]) -> Self {
        DhJoint {
            kind: JointKind::Prismatic,
            d: 0.0,
            theta,
            a,
            alpha,
            offset: 0.0,
            limits,
        }
    }

    /// The same joint with a different offset.
    pub fn with_offset(mut self, offset: f64) -> Self {
        self.offset = offset;
        self
    }
}

/// A robot given by a DH table.
#[derive(Clone, Debug, PartialEq)]
pub struct DhRobot {
    /// Name.
    pub name: String,
    /// Convention of the table.
    pub convention: Convention,
    /// Length unit, informational.
    pub unit: Option<String>,
    /// Transform before joint 1.
    pub base: Iso,
    /// Transform after the last joint.
    pub tool: Iso,
    /// The table's rows.
    pub joints: Vec<DhJoint>,
}

/// Largest accepted deviation of a base or tool rotation from orthonormal.
pub const RIGID_TOL: f64 = 1e-6;

impl DhRobot {
    /// Checks every value and reduces the table to the one chain form.
    /// `source` names the file (or `built-in NAME`) in error messages.
    pub fn to_chain(&self, source: &str) -> Result<Chain> {
        let field_err = |joint: Option<usize>, field: &str, message: String| Error::RobotField {
            source_name: source.to_string(),
            location: joint.map(|j| format!("joint {j}: ")).unwrap_or_default(),
            field: field.to_string(),
            message,
        };
        if self.joints.is_empty() {
            return Err(Error::Robot {
                source_name: source.into(),
                message: "the robot has no joints".into(),
            });
        }
        for (name, m) in [("base", &self.base), ("tool", &self.tool)] {
            if let Some(v) = m.t.iter().find(|v| v.abs() > MAX_LENGTH) {
                return Err(field_err(
                    None,
                    name,
                    format!(
                        "translation {} is beyond the bound of ±{MAX_LENGTH:e} robot units",
                        num(*v)
                    ),
                ));
            }
            if let Some(why) = m.not_rigid(RIGID_TOL) {
                return Err(field_err(
                    None,
                    name,
                    format!("not a rigid transform: {why}"),
                ));
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            j.check(Some(i + 1), &field_err)?;
        }
        let mut fixed = vec![self.base];
        let mut joints = Vec::new();
        // The links (for collision models): `base` at the base transform, `linkK` at
        // the frame after row K (DH frame K), `tool` at the tool.
        let mut links = vec![LinkFrame {
            name: "base".into(),
            joint: 0,
            offset: self.base,
            geometry: Vec::new(),
            hang: Vec::new(),
            anchor: Iso::IDENTITY,
        }];
        let mut after_last = Iso::IDENTITY;
        for (i, j) in self.joints.iter().enumerate() {
            let (before, after) = j.parts(self.convention);
            let last = fixed.last_mut().expect("non-empty");
            *last = last.mul(&before);
            fixed.push(after);
            joints.push(Joint {
                name: format!("joint{}", i + 1),
                kind: j.kind,
                limits: j.limits,
            });
            links.push(LinkFrame {
                name: format!("link{}", i + 1),
                joint: i + 1,
                offset: after,
                geometry: Vec::new(),
                hang: Vec::new(),
                anchor: Iso::IDENTITY,
            });
            after_last = after;
        }
        links.push(LinkFrame {
            name: "tool".into(),
            joint: self.joints.len(),
            offset: after_last.mul(&self.tool),
            geometry: Vec::new(),
            hang: Vec::new(),
            anchor: Iso::IDENTITY,
        });
        let last = fixed.last_mut().expect("non-empty");
        *last = last.mul(&self.tool);
        Ok(Chain {
            name: self.name.clone(),
            source: source.to_string(),
            unit: self.unit.clone(),
            fixed,
            joints,
            links,
        })
    }
}

impl DhJoint {
    /// Checks the joint's values: finite, within the bounds on lengths and angles,
    /// limits in order.
    fn check(
        &self,
        jn: Option<usize>,
        field_err: &dyn Fn(Option<usize>, &str, String) -> Error,
    ) -> Result<()> {
        for (field, v) in [
            ("d", self.d),
            ("theta", self.theta),
            ("a", self.a),
            ("alpha", self.alpha),
            ("offset", self.offset),
        ] {
            if !v.is_finite() {
                return Err(field_err(
                    jn,
                    field,
                    format!("must be finite, got {}", num(v)),
                ));
            }
            let is_length = matches!(
                (field, self.kind),
                ("d" | "a", _) | ("offset", JointKind::Prismatic)
            );
            let bound = if is_length { MAX_LENGTH } else { MAX_ANGLE };
            if v.abs() > bound {
                let unit = if is_length { "robot units" } else { "rad" };
                return Err(field_err(
                    jn,
                    field,
                    format!("{} is beyond the bound of ±{bound:e} {unit}", num(v)),
                ));
            }
        }
        let [lo, hi] = self.limits;
        let (l, h) = (num(lo), num(hi));
        if !lo.is_finite() || !hi.is_finite() {
            return Err(field_err(
                jn,
                "limits",
                format!("must be finite, got [{l}, {h}]"),
            ));
        }
        let bound = match self.kind {
            JointKind::Revolute => MAX_ANGLE,
            JointKind::Prismatic => MAX_LENGTH,
        };
        if lo.abs() > bound || hi.abs() > bound {
            return Err(field_err(
                jn,
                "limits",
                format!("[{l}, {h}] is beyond the bound of ±{bound:e}"),
            ));
        }
        if lo > hi {
            return Err(field_err(jn, "limits", format!("lower {l} > upper {h}")));
        }
        Ok(())
    }

    /// The joint's fixed parts before and after its motion (about or along z).
    fn parts(&self, convention: Convention) -> (Iso, Iso) {
        let j = self;
        match (convention, j.kind) {
            // Rz(q+o)·Tz(d)·Tx(a)·Rx(α) = Rz(q) · [Rz(o)·Tz(d)·Tx(a)·Rx(α)]
            (Convention::Standard, JointKind::Revolute) => (
                Iso::IDENTITY,
                Iso::rot_z(j.offset)
                    .mul(&Iso::trans(0.0, 0.0, j.d))
                    .mul(&Iso::trans(j.a, 0.0, 0.0))
                    .mul(&Iso::rot_x(j.alpha)),
            ),
            // Rz(θ)·Tz(q+o)·Tx(a)·Rx(α) = Tz(q) · [Rz(θ)·Tz(o)·Tx(a)·Rx(α)]  (Rz, Tz commute)
            (Convention::Standard, JointKind::Prismatic) => (
                Iso::IDENTITY,
                Iso::rot_z(j.theta)
                    .mul(&Iso::trans(0.0, 0.0, j.offset))
                    .mul(&Iso::trans(j.a, 0.0, 0.0))
                    .mul(&Iso::rot_x(j.alpha)),
            ),
            // Rx(α)·Tx(a)·Rz(q+o)·Tz(d) = [Rx(α)·Tx(a)·Rz(o)·Tz(d)] · Rz(q)
            (Convention::Modified, JointKind::Revolute) => (
                Iso::rot_x(j.alpha)
                    .mul(&Iso::trans(j.a, 0.0, 0.0))
                    .mul(&Iso::rot_z(j.offset))
                    .mul(&Iso::trans(0.0, 0.0, j.d)),
                Iso::IDENTITY,
            ),
            // Rx(α)·Tx(a)·Rz(θ)·Tz(q+o) = [Rx(α)·Tx(a)·Rz(θ)·Tz(o)] · Tz(q)
            (Convention::Modified, JointKind::Prismatic) => (
                Iso::rot_x(j.alpha)
                    .mul(&Iso::trans(j.a, 0.0, 0.0))
                    .mul(&Iso::rot_z(j.theta))
                    .mul(&Iso::trans(0.0, 0.0, j.offset)),
                Iso::IDENTITY,
            ),
        }
    }
}
