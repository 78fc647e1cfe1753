//! URDF robots (urdf-rs): the serial chain between a base and a tip link, reduced to
//! the one chain form. Meshes, inertias and everything else FK does not need are
//! ignored.

use super::chain::{
    Chain, GeometryShape, HeldJoint, Joint, JointKind, LinkFrame, LinkGeometry, MAX_ANGLE,
    MAX_LENGTH,
};
use crate::error::{Error, Result};
use crate::math::Iso;
use std::collections::HashMap;

pub(super) fn robot_err(source: &str, message: impl Into<String>) -> Error {
    Error::Robot {
        source_name: source.into(),
        message: message.into(),
    }
}

pub(super) fn joint_err(
    source: &str,
    joint: &str,
    field: &str,
    message: impl Into<String>,
) -> Error {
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
/// single leaf link) of a parsed URDF. `source` names the file in errors. The
/// robot's links and joints must form a tree: a link with two parent joints, or a
/// loop of joints, is an error naming them.
pub fn chain_from_urdf(
    robot: &urdf_rs::Robot,
    base: Option<&str>,
    tip: Option<&str>,
    source: &str,
) -> Result<Chain> {
    let tree = Tree::of(robot, source)?;
    let (base, tip) = (tree.base(base)?, tree.tip(tip)?);
    let path = tree.path(base, tip)?;
    let mut fixed = Vec::new();
    let mut joints = Vec::new();
    let mut acc = Iso::IDENTITY;
    // The path's links: the base at the chain's base, each joint's child after it.
    let mut links = vec![LinkFrame {
        name: base.to_string(),
        joint: 0,
        offset: Iso::IDENTITY,
        geometry: geometry_of(robot, base),
        hang: Vec::new(),
        anchor: Iso::IDENTITY,
    }];
    for j in path {
        let origin = origin_of(j, source)?;
        let Some((kind, limits)) = motion_of(j, source)? else {
            // A fixed joint folds into the transform before the next joint.
            acc = acc.mul(&origin);
            links.push(LinkFrame {
                name: j.child.link.clone(),
                joint: joints.len(),
                offset: acc,
                geometry: geometry_of(robot, &j.child.link),
                hang: Vec::new(),
                anchor: Iso::IDENTITY,
            });
            continue;
        };
        let ra = axis_of(j, source)?;
        fixed.push(acc.mul(&origin).mul(&ra));
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            limits,
        });
        acc = ra.inverse();
        links.push(LinkFrame {
            name: j.child.link.clone(),
            joint: joints.len(),
            offset: acc,
            geometry: geometry_of(robot, &j.child.link),
            hang: Vec::new(),
            anchor: Iso::IDENTITY,
        });
    }
    fixed.push(acc);
    tree.hanging_links(robot, &mut links);
    if joints.is_empty() {
        return Err(robot_err(
            source,
            format!("no movable joint between `{base}` and `{tip}`"),
        ));
    }
    Ok(Chain {
        name: robot.name.clone(),
        source: source.to_string(),
        unit: Some("m".into()),
        fixed,
        joints,
        links,
    })
}

/// The `<collision>` elements of the link named `name`, as read; its `<visual>`
/// elements (marked so) when it has no `<collision>` element.
pub(super) fn geometry_of(robot: &urdf_rs::Robot, name: &str) -> Vec<LinkGeometry> {
    let Some(link) = robot.links.iter().find(|l| l.name == name) else {
        return Vec::new();
    };
    if link.collision.is_empty() {
        let of = |v: &urdf_rs::Visual| urdf_element(&v.origin, &v.geometry, true);
        return link.visual.iter().map(of).collect();
    }
    let of = |c: &urdf_rs::Collision| urdf_element(&c.origin, &c.geometry, false);
    link.collision.iter().map(of).collect()
}

/// One `<collision>` or `<visual>` element as read.
pub fn urdf_element(
    origin: &urdf_rs::Pose,
    geometry: &urdf_rs::Geometry,
    visual: bool,
) -> LinkGeometry {
    use urdf_rs::Geometry as G;
    LinkGeometry {
        origin: (origin.xyz.0, origin.rpy.0),
        shape: match geometry {
            G::Sphere { radius } => GeometryShape::Sphere { radius: *radius },
            G::Box { size } => GeometryShape::Box { size: size.0 },
            G::Cylinder { radius, length } => GeometryShape::Cylinder {
                radius: *radius,
                length: *length,
            },
            G::Capsule { radius, length } => GeometryShape::Capsule {
                radius: *radius,
                length: *length,
            },
            G::Mesh { filename, scale } => GeometryShape::Mesh {
                filename: filename.clone(),
                scale: scale.as_ref().map_or([1.0; 3], |s| s.0),
            },
        },
        visual,
    }
}

/// A URDF's links and joints, checked to be a tree.
struct Tree<'a> {
    source: &'a str,
    by_child: HashMap<&'a str, &'a urdf_rs::Joint>,
    parents: std::collections::HashSet<&'a str>,
    links: Vec<&'a str>,
}

impl<'a> Tree<'a> {
    fn of(robot: &'a urdf_rs::Robot, source: &'a str) -> Result<Tree<'a>> {
        let mut by_child: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for j in &robot.joints {
            if let Some(other) = by_child.insert(j.child.link.as_str(), j) {
                return Err(robot_err(
                    source,
                    format!(
                        "link `{}` is the child of two joints, `{}` and `{}` (a URDF is a tree)",
                        crate::text::clip(&j.child.link, 60),
                        crate::text::clip(&other.name, 60),
                        crate::text::clip(&j.name, 60)
                    ),
                ));
            }
        }
        let parents = robot
            .joints
            .iter()
            .map(|j| j.parent.link.as_str())
            .collect();
        let links = robot.links.iter().map(|l| l.name.as_str()).collect();
        let tree = Tree {
            source,
            by_child,
            parents,
            links,
        };
        tree.no_loop()?;
        Ok(tree)
    }

    /// Refuses a loop of joints: from every joint's child, the way up through the
    /// parents must end at a root.
    fn no_loop(&self) -> Result<()> {
        let mut done: std::collections::HashSet<&str> = std::collections::HashSet::new();
        for &start in self.by_child.keys() {
            let mut seen = Vec::new();
            let mut link = start;
            while let Some(j) = self.by_child.get(link) {
                if done.contains(link) {
                    break;
                }
                if seen.contains(&link) {
                    let names: Vec<String> = seen
                        .iter()
                        .skip_while(|l| **l != link)
                        .map(|l| format!("`{}`", crate::text::clip(&self.by_child[l].name, 40)))
                        .collect();
                    return Err(robot_err(
                        self.source,
                        format!(
                            "the joints {} form a loop through link `{}` (a URDF is a tree)",
                            names.join(", "),
                            crate::text::clip(link, 60)
                        ),
                    ));
                }
                seen.push(link);
                link = j.parent.link.as_str();
            }
            done.extend(seen);
        }
        Ok(())
    }

    fn known(&self, name: &str, what: &str) -> Result<()> {
        if self.links.contains(&name)
            || self.by_child.contains_key(name)
            || self.parents.contains(name)
        {
            Ok(())
        } else {
            Err(robot_err(
                self.source,
                format!(
                    "{what} link `{}` is not in the robot (links: {})",
                    crate::text::clip(name, 60),
                    crate::text::clip(&self.links.join(", "), 400)
                ),
            ))
        }
    }

    /// The chain's base: `base`, else the single root link.
    fn base<'b>(&self, base: Option<&'b str>) -> Result<&'b str>
    where
        'a: 'b,
    {
        self.end(
            base,
            "base",
            |l| !self.by_child.contains_key(l),
            [
                "no root link (every link is some joint's child: a loop?)",
                "several root links",
            ],
        )
    }

    /// The chain's tip: `tip`, else the single leaf link.
    fn tip<'b>(&self, tip: Option<&'b str>) -> Result<&'b str>
    where
        'a: 'b,
    {
        self.end(
            tip,
            "tip",
            |l| !self.parents.contains(l),
            [
                "no leaf link; choose the tip with --tip",
                "several leaf links",
            ],
        )
    }

    /// One end of the chain (`what`: `base` or `tip`): the link given, which must
    /// exist, else the only link that is `alone` (a root, a leaf); `words`: what to
    /// say where none is, and of several.
    fn end<'b>(
        &self,
        given: Option<&'b str>,
        what: &str,
        alone: impl Fn(&&str) -> bool,
        words: [&str; 2],
    ) -> Result<&'b str>
    where
        'a: 'b,
    {
        if let Some(b) = given {
            self.known(b, what)?;
            return Ok(b);
        }
        let found: Vec<&str> = self.links.iter().copied().filter(alone).collect();
        match found.as_slice() {
            [r] => Ok(*r),
            [] => Err(robot_err(self.source, words[0])),
            many => Err(robot_err(
                self.source,
                format!(
                    "{} ({}); choose one with --{what}",
                    words[1],
                    crate::text::clip(&many.join(", "), 400)
                ),
            )),
        }
    }

    /// Adds the links that hang below the chain's `links` through joints that are
    /// not the chain's (a gripper's fingers below the tip, a camera beside a link):
    /// each at the first link of the chain above it, times those joints, each held
    /// at its default ([`HeldJoint::default_value`]; [`Chain::hold`] moves it). A
    /// joint beside the chain that antik cannot move (a malformed one, a planar
    /// or floating one) is carried at its origin.
    fn hanging_links(&self, robot: &urdf_rs::Robot, links: &mut Vec<LinkFrame>) {
        for &name in &self.links {
            if links.iter().any(|l| l.name == name) {
                continue;
            }
            let mut link = name;
            let mut hang = Vec::new();
            let mut found = None;
            for _ in 0..=self.links.len() {
                let Some(j) = self.by_child.get(link) else {
                    break;
                };
                hang.push(held_joint(j, self.source));
                link = j.parent.link.as_str();
                // Only a link of the chain anchors (a hanging one moves with holds).
                if let Some(at) = links.iter().find(|l| l.name == link && l.hang.is_empty()) {
                    found = Some((at.joint, at.offset));
                    break;
                }
            }
            if let Some((joint, anchor)) = found {
                hang.reverse();
                let offset = hang.iter().fold(anchor, |acc, h| acc.mul(&h.transform()));
                links.push(LinkFrame {
                    name: name.to_string(),
                    joint,
                    offset,
                    geometry: geometry_of(robot, name),
                    hang,
                    anchor,
                });
            }
        }
    }

    /// The joints from `base` down to `tip`, walked up from the tip.
    fn path(&self, base: &str, tip: &str) -> Result<Vec<&'a urdf_rs::Joint>> {
        let mut path = Vec::new();
        let mut link = tip;
        while link != base {
            match self.by_child.get(link) {
                Some(j) => {
                    path.push(*j);
                    link = j.parent.link.as_str();
                }
                None => {
                    return Err(robot_err(
                        self.source,
                        format!(
                            "tip link `{}` is not below base link `{}`",
                            crate::text::clip(tip, 60),
                            crate::text::clip(base, 60)
                        ),
                    ));
                }
            }
        }
        path.reverse();
        Ok(path)
    }
}

/// A joint's origin, checked: finite, within the bound on lengths.
/// A joint beside the chain, held at its default value.
fn held_joint(j: &urdf_rs::Joint, source: &str) -> HeldJoint {
    let origin = Iso::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
    let motion = motion_of(j, source).ok().flatten();
    let axis = axis_of(j, source).ok();
    let (kind, limits, axis) = match (motion, axis) {
        (Some((kind, limits)), Some(axis)) => (Some(kind), limits, axis),
        _ => (None, [0.0, 0.0], Iso::IDENTITY),
    };
    HeldJoint {
        name: j.name.clone(),
        kind,
        origin,
        axis,
        limits,
        value: HeldJoint::default_value(limits),
    }
}

fn origin_of(j: &urdf_rs::Joint, source: &str) -> Result<Iso> {
    if j.mimic.is_some() {
        return Err(joint_err(
            source,
            &j.name,
            "mimic",
            "mimic joints are not supported",
        ));
    }
    origin_checked(j, source)
}

/// A joint's origin, checked: finite, within the bound on lengths (a mimic joint's
/// too: the tree follows its master).
pub(super) fn origin_checked(j: &urdf_rs::Joint, source: &str) -> Result<Iso> {
    let name = j.name.as_str();
    let o = &j.origin;
    if o.xyz.0.iter().chain(o.rpy.0.iter()).any(|v| !v.is_finite()) {
        return Err(joint_err(source, name, "origin", "must be finite"));
    }
    if let Some(v) = o.xyz.0.iter().find(|v| v.abs() > MAX_LENGTH) {
        return Err(joint_err(
            source,
            name,
            "origin",
            format!(
                "xyz {} is beyond the bound of ±{MAX_LENGTH:e} m",
                crate::text::num(*v)
            ),
        ));
    }
    Ok(Iso::from_xyz_rpy(o.xyz.0, o.rpy.0))
}

/// A joint's motion and limits; `None` for a fixed joint.
pub(super) fn motion_of(j: &urdf_rs::Joint, source: &str) -> Result<Option<(JointKind, [f64; 2])>> {
    use urdf_rs::JointType as T;
    let name = j.name.as_str();
    let kind = match j.joint_type {
        T::Fixed => return Ok(None),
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
    if j.joint_type == T::Continuous {
        return Ok(Some((kind, [-std::f64::consts::PI, std::f64::consts::PI])));
    }
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    let shown = |v: f64| crate::text::num(v);
    if !lo.is_finite() || !hi.is_finite() || lo > hi {
        return Err(joint_err(
            source,
            name,
            "limit",
            format!(
                "need finite lower ≤ upper, got [{}, {}]",
                shown(lo),
                shown(hi)
            ),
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
            format!(
                "[{}, {}] is beyond the bound of ±{bound:e}",
                shown(lo),
                shown(hi)
            ),
        ));
    }
    if lo == hi {
        return Err(joint_err(
            source,
            name,
            "limit",
            format!(
                "lower = upper = {}: the joint cannot move (missing <limit>?)",
                shown(lo)
            ),
        ));
    }
    Ok(Some((kind, [lo, hi])))
}

/// The rotation taking +z onto a joint's unit axis.
fn axis_of(j: &urdf_rs::Joint, source: &str) -> Result<Iso> {
    unit_axis(j, source).map(z_to)
}

/// A joint's axis as a unit vector, checked: finite and not zero.
pub(super) fn unit_axis(j: &urdf_rs::Joint, source: &str) -> Result<[f64; 3]> {
    let a = j.axis.xyz.0;
    // Scaled by its largest component where the squares would overflow or vanish.
    let big = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let norm = if (1e-100..1e100).contains(&big) {
        (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
    } else {
        big * a.iter().map(|v| (v / big) * (v / big)).sum::<f64>().sqrt()
    };
    if !norm.is_finite() || norm < 1e-9 {
        return Err(joint_err(
            source,
            &j.name,
            "axis",
            format!(
                "must be a finite non-zero vector, got [{}, {}, {}]",
                crate::text::num(a[0]),
                crate::text::num(a[1]),
                crate::text::num(a[2])
            ),
        ));
    }
    Ok([a[0] / norm, a[1] / norm, a[2] / norm])
}

/// Deepest element nesting accepted in a URDF (real ones nest about five deep).
pub const MAX_XML_DEPTH: usize = 64;
/// Most elements accepted in a URDF (the largest real robots have tens of
/// thousands).
pub const MAX_XML_ELEMENTS: usize = 500_000;

/// Checks the shape of XML text before it is parsed: element nesting at most
/// [`MAX_XML_DEPTH`] and at most [`MAX_XML_ELEMENTS`] elements (comments, CDATA,
/// declarations, processing instructions and quoted attribute values skipped), so
/// that a hostile file can neither overflow the parser's stack nor take minutes.
fn xml_bounds(text: &str, source: &str) -> Result<()> {
    let b = text.as_bytes();
    let (mut i, mut depth, mut elements) = (0usize, 0usize, 0usize);
    let skip_to = |from: usize, end: &[u8]| -> usize {
        b[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(b.len(), |k| from + k + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_to(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_to(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_to(i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            i = skip_to(i + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i + 2, b">");
        } else {
            // An element's start tag: to its `>`, outside quoted values.
            let mut j = i + 1;
            let mut quote = 0u8;
            while j < b.len() {
                match (quote, b[j]) {
                    (0, b'"' | b'\'') => quote = b[j],
                    (q, c) if q != 0 && c == q => quote = 0,
                    (0, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            elements += 1;
            if j >= b.len() || b[j - 1] != b'/' {
                depth += 1;
            }
            if depth > MAX_XML_DEPTH {
                return Err(robot_err(
                    source,
                    format!("elements nest deeper than {MAX_XML_DEPTH} levels: not a URDF"),
                ));
            }
            if elements > MAX_XML_ELEMENTS {
                return Err(robot_err(
                    source,
                    format!("more than {MAX_XML_ELEMENTS} elements: not a URDF antik reads"),
                ));
            }
            i = j + 1;
        }
    }
    Ok(())
}

/// Parses URDF text.
pub fn parse_urdf(
    text: &str,
    base: Option<&str>,
    tip: Option<&str>,
    source: &str,
) -> Result<Chain> {
    chain_from_urdf(&read_urdf(text, source)?, base, tip, source)
}

/// URDF text read, its shape checked first ([`MAX_XML_DEPTH`], [`MAX_XML_ELEMENTS`]).
pub(super) fn read_urdf(text: &str, source: &str) -> Result<urdf_rs::Robot> {
    xml_bounds(text, source)?;
    urdf_rs::read_from_string(text).map_err(|e| {
        robot_err(
            source,
            format!(
                "not a valid URDF: {}",
                crate::text::clip(&e.to_string(), 300)
            ),
        )
    })
}
