//! URDF robots (urdf-rs): the serial chain between a base and a tip link, reduced to
//! the one chain form. Meshes, inertias and everything else FK does not need are
//! ignored.

use super::chain::{Chain, Joint, JointKind, MAX_ANGLE, MAX_LENGTH};
use crate::error::{Error, Result};
use crate::math::Iso;
use std::collections::HashMap;

fn robot_err(source: &str, message: impl Into<String>) -> Error {
    Error::Robot {
        source_name: source.into(),
        message: message.into(),
    }
}

fn joint_err(source: &str, joint: &str, field: &str, message: impl Into<String>) -> Error {
    Error::RobotField {
        source_name: source.into(),
        location: format!("joint `{joint}`: "),
        field: field.into(),
        message: message.into(),
    }
}

/// The rotation taking +z onto the unit vector `a`.
fn z_to(a: [f64; 3]) -> Iso {
    let q = glam::DQuat::from_rotation_arc(glam::DVec3::Z, glam::DVec3::from_array(a));
    Iso::from_quat(q.w, q.x, q.y, q.z)
}

/// The chain from link `base` (default: the root link) to link `tip` (default: the
/// single leaf link) of a parsed URDF. `source` names the file in errors.
pub fn chain_from_urdf(
    robot: &urdf_rs::Robot,
    base: Option<&str>,
    tip: Option<&str>,
    source: &str,
) -> Result<Chain> {
    let by_child: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    let parents: std::collections::HashSet<&str> = robot
        .joints
        .iter()
        .map(|j| j.parent.link.as_str())
        .collect();
    let links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let known = |name: &str, what: &str| -> Result<()> {
        if links.contains(&name) || by_child.contains_key(name) || parents.contains(name) {
            Ok(())
        } else {
            Err(robot_err(
                source,
                format!(
                    "{what} link `{name}` is not in the robot (links: {})",
                    links.join(", ")
                ),
            ))
        }
    };
    let roots: Vec<&str> = links
        .iter()
        .copied()
        .filter(|l| !by_child.contains_key(l))
        .collect();
    let base = match base {
        Some(b) => {
            known(b, "base")?;
            b
        }
        None => match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(robot_err(
                    source,
                    "no root link (every link is some joint's child: a loop?)",
                ));
            }
            many => {
                return Err(robot_err(
                    source,
                    format!(
                        "several root links ({}); choose one with --base",
                        many.join(", ")
                    ),
                ));
            }
        },
    };
    let tip = match tip {
        Some(t) => {
            known(t, "tip")?;
            t
        }
        None => {
            let leaves: Vec<&str> = links
                .iter()
                .copied()
                .filter(|l| !parents.contains(l))
                .collect();
            match leaves.as_slice() {
                [l] => *l,
                [] => return Err(robot_err(source, "no leaf link; choose the tip with --tip")),
                many => {
                    return Err(robot_err(
                        source,
                        format!(
                            "several leaf links ({}); choose one with --tip",
                            many.join(", ")
                        ),
                    ));
                }
            }
        }
    };
    // Walk up from the tip to the base.
    let mut path = Vec::new();
    let mut link = tip;
    let mut seen = std::collections::HashSet::new();
    while link != base {
        if !seen.insert(link) {
            return Err(robot_err(
                source,
                format!("the kinematic tree has a loop through link `{link}`"),
            ));
        }
        match by_child.get(link) {
            Some(j) => {
                path.push(*j);
                link = j.parent.link.as_str();
            }
            None => {
                return Err(robot_err(
                    source,
                    format!("tip link `{tip}` is not below base link `{base}`"),
                ));
            }
        }
    }
    path.reverse();
    let mut fixed = Vec::new();
    let mut joints = Vec::new();
    let mut acc = Iso::IDENTITY;
    for j in path {
        let name = j.name.as_str();
        if j.mimic.is_some() {
            return Err(joint_err(
                source,
                name,
                "mimic",
                "mimic joints are not supported",
            ));
        }
        let o = &j.origin;
        if o.xyz.0.iter().chain(o.rpy.0.iter()).any(|v| !v.is_finite()) {
            return Err(joint_err(source, name, "origin", "must be finite"));
        }
        if let Some(v) = o.xyz.0.iter().find(|v| v.abs() > MAX_LENGTH) {
            return Err(joint_err(
                source,
                name,
                "origin",
                format!("xyz {v} is beyond the bound of ±{MAX_LENGTH:e} m"),
            ));
        }
        let origin = Iso::from_xyz_rpy(o.xyz.0, o.rpy.0);
        use urdf_rs::JointType as T;
        let kind = match j.joint_type {
            T::Fixed => {
                acc = acc.mul(&origin);
                continue;
            }
            T::Revolute | T::Continuous => JointKind::Revolute,
            T::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(joint_err(
                    source,
                    name,
                    "type",
                    format!("{other:?} joints are not supported in a serial chain"),
                ));
            }
        };
        let a = j.axis.xyz.0;
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if !norm.is_finite() || norm < 1e-9 {
            return Err(joint_err(
                source,
                name,
                "axis",
                format!("must be a non-zero vector, got {a:?}"),
            ));
        }
        let ra = z_to([a[0] / norm, a[1] / norm, a[2] / norm]);
        let limits = match j.joint_type {
            T::Continuous => [-std::f64::consts::PI, std::f64::consts::PI],
            _ => {
                let (lo, hi) = (j.limit.lower, j.limit.upper);
                if !lo.is_finite() || !hi.is_finite() || lo > hi {
                    return Err(joint_err(
                        source,
                        name,
                        "limit",
                        format!("need finite lower ≤ upper, got [{lo}, {hi}]"),
                    ));
                }
                let bound = if j.joint_type == T::Prismatic {
                    MAX_LENGTH
                } else {
                    MAX_ANGLE
                };
                if lo.abs() > bound || hi.abs() > bound {
                    return Err(joint_err(
                        source,
                        name,
                        "limit",
                        format!("[{lo}, {hi}] is beyond the bound of ±{bound:e}"),
                    ));
                }
                if lo == hi {
                    return Err(joint_err(
                        source,
                        name,
                        "limit",
                        format!("lower = upper = {lo}: the joint cannot move (missing <limit>?)"),
                    ));
                }
                [lo, hi]
            }
        };
        fixed.push(acc.mul(&origin).mul(&ra));
        joints.push(Joint {
            name: name.to_string(),
            kind,
            limits,
        });
        acc = ra.inverse();
    }
    fixed.push(acc);
    if joints.is_empty() {
        return Err(robot_err(
            source,
            format!("no movable joint between `{base}` and `{tip}`"),
        ));
    }
    Ok(Chain {
        name: robot.name.clone(),
        unit: Some("m".into()),
        fixed,
        joints,
    })
}

/// Parses URDF text.
pub fn parse_urdf(
    text: &str,
    base: Option<&str>,
    tip: Option<&str>,
    source: &str,
) -> Result<Chain> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        robot_err(
            source,
            format!(
                "not a valid URDF: {}",
                crate::text::clip(&e.to_string(), 300)
            ),
        )
    })?;
    chain_from_urdf(&robot, base, tip, source)
}
