//! A robot as a tree: every link and movable joint of a URDF, for several targets
//! at once (two arms on a torso, a humanoid's hands and feet, a hand's fingertips).
//!
//! A link's frame is `F(from) · origin · M(value)`: `from` is the nearest link above
//! it that a joint moves (or the root), so fixed joints fold into `origin`; `M` is
//! the motion of the link's own joint about or along its unit axis (identity for a
//! link on a fixed joint). A `<mimic>` joint is not a variable: its value is
//! `multiplier · master + offset`, and its limits bound the master's. A continuous
//! joint is unbounded. The free variables are the movable joints that mimic none,
//! in the URDF's order.

use super::chain::{JointKind, LinkGeometry, MAX_ANGLE, MAX_LENGTH};
use super::urdf::{geometry_of, joint_err, motion_of, origin_checked, robot_err, unit_axis};
use crate::error::{Error, Result};
use crate::math::Iso;
use std::collections::HashMap;

/// One link of a [`Tree`].
#[derive(Clone, Debug, PartialEq)]
pub struct TreeLink {
    /// Its name.
    pub name: String,
    /// Its parent link (`None` for the root).
    pub parent: Option<usize>,
    /// The link its frame is built on: the nearest link above it that a joint moves,
    /// or the root (`None` for the root).
    pub from: Option<usize>,
    /// From `from`'s frame to this link's frame at the joint's zero (fixed joints
    /// between them folded in).
    pub origin: Iso,
    /// The movable joint whose child it is (an index into [`Tree::joints`]), if any.
    pub joint: Option<usize>,
    /// Its collision geometry as the URDF gives it.
    pub geometry: Vec<LinkGeometry>,
}

/// One movable joint of a [`Tree`].
#[derive(Clone, Debug, PartialEq)]
pub struct TreeJoint {
    /// Its name.
    pub name: String,
    /// Revolute (or continuous) or prismatic.
    pub kind: JointKind,
    /// Its unit axis, in its child link's frame.
    pub axis: [f64; 3],
    /// Its own limits (±∞ for a continuous joint).
    pub limits: [f64; 2],
    /// Whether it is a continuous joint.
    pub continuous: bool,
    /// Its child link (an index into [`Tree::links`]).
    pub link: usize,
    /// The variable it follows (an index into [`Tree::vars`]).
    pub var: usize,
    /// Its value is `multiplier · x[var] + offset` (1 and 0 unless it mimics).
    pub multiplier: f64,
    /// See `multiplier`.
    pub offset: f64,
    /// The joint it mimics, by name.
    pub mimic: Option<String>,
}

/// A free variable of a [`Tree`]: a movable joint that mimics none.
#[derive(Clone, Debug, PartialEq)]
pub struct TreeVar {
    /// The joint (an index into [`Tree::joints`]).
    pub joint: usize,
    /// Its limits: the joint's, narrowed by those of the joints that mimic it.
    pub limits: [f64; 2],
}

/// A URDF robot whole: links in breadth-first order from the root (a parent before
/// its children), movable joints and free variables in the URDF's order.
#[derive(Clone, Debug, PartialEq)]
pub struct Tree {
    /// The robot's name.
    pub name: String,
    /// Where it was read from (for messages).
    pub source: String,
    /// The links, the root first.
    pub links: Vec<TreeLink>,
    /// The movable joints (mimic ones included), in the URDF's order.
    pub joints: Vec<TreeJoint>,
    /// The free variables, in the URDF's order of their joints.
    pub vars: Vec<TreeVar>,
    /// Movable joints whose limits leave one value (`lower = upper`), held there.
    pub held: Vec<(String, f64)>,
}

/// Most movable joints a tree may have.
pub const MAX_TREE_JOINTS: usize = 1024;

impl Tree {
    /// The tree of a parsed URDF (`source` names it in errors): one root link, every
    /// link reached from it, every joint checked as for a chain.
    pub fn from_urdf(robot: &urdf_rs::Robot, source: &str) -> Result<Tree> {
        let (names, children, root) = layout(robot, source)?;
        let mut links: Vec<TreeLink> = Vec::with_capacity(names.len());
        let mut index: HashMap<&str, usize> = HashMap::new();
        let mut joints: Vec<TreeJoint> = Vec::new();
        // Joint index by URDF position, for the URDF order of joints.
        let mut by_urdf: Vec<(usize, usize)> = Vec::new();
        let mut held_joints: Vec<(String, f64)> = Vec::new();
        links.push(TreeLink {
            name: root.to_string(),
            parent: None,
            from: None,
            origin: Iso::IDENTITY,
            joint: None,
            geometry: geometry_of(robot, root),
        });
        index.insert(root, 0);
        let mut k = 0;
        while k < links.len() {
            let parent = k;
            let name = links[k].name.clone();
            for &ji in children
                .get(name.as_str())
                .map_or(&[][..], |v| v.as_slice())
            {
                let j = &robot.joints[ji];
                let mut origin = origin_checked(j, source)?;
                let held = held_at(j, source)?;
                if let Some((kind, axis, value)) = held {
                    origin = origin.mul(&motion(kind, axis, value));
                    held_joints.push((j.name.clone(), value));
                }
                // A fixed parent's frame is its own `from`'s times its origin.
                let (pfrom, poff) = match (links[parent].joint, links[parent].from) {
                    (None, Some(from)) => (from, links[parent].origin),
                    _ => (parent, Iso::IDENTITY),
                };
                let motion = if held.is_some() {
                    None
                } else {
                    tree_motion(j, source)?
                };
                let child = links.len();
                let joint = motion.map(|(kind, limits, continuous, axis)| {
                    joints.push(TreeJoint {
                        name: j.name.clone(),
                        kind,
                        axis,
                        limits,
                        continuous,
                        link: child,
                        var: usize::MAX,
                        multiplier: 1.0,
                        offset: 0.0,
                        mimic: j.mimic.as_ref().map(|m| m.joint.clone()),
                    });
                    by_urdf.push((ji, joints.len() - 1));
                    joints.len() - 1
                });
                links.push(TreeLink {
                    name: j.child.link.clone(),
                    parent: Some(parent),
                    from: Some(pfrom),
                    origin: poff.mul(&origin),
                    joint,
                    geometry: geometry_of(robot, &j.child.link),
                });
                index.insert(j.child.link.as_str(), child);
            }
            k += 1;
        }
        if joints.len() > MAX_TREE_JOINTS {
            return Err(robot_err(
                source,
                format!("more than {MAX_TREE_JOINTS} movable joints"),
            ));
        }
        // The URDF's order for the joints.
        by_urdf.sort();
        let order: Vec<usize> = by_urdf.iter().map(|&(_, j)| j).collect();
        let mut remap = vec![0; joints.len()];
        for (new, &old) in order.iter().enumerate() {
            remap[old] = new;
        }
        let mut sorted: Vec<TreeJoint> = order.iter().map(|&j| joints[j].clone()).collect();
        for l in &mut links {
            if let Some(j) = l.joint.as_mut() {
                *j = remap[*j];
            }
        }
        let vars = resolve_mimics(robot, &mut sorted, source)?;
        Ok(Tree {
            name: robot.name.clone(),
            source: source.to_string(),
            links,
            joints: sorted,
            vars,
            held: held_joints,
        })
    }

    /// Parses URDF text as a tree.
    pub fn parse(text: &str, source: &str) -> Result<Tree> {
        Tree::from_urdf(&super::urdf::read_urdf(text, source)?, source)
    }

    /// Number of free variables.
    pub fn n(&self) -> usize {
        self.vars.len()
    }

    /// The link named `name`.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// The names of the free variables' joints, in order (the solutions' columns).
    pub fn var_names(&self) -> Vec<&str> {
        self.vars
            .iter()
            .map(|v| self.joints[v.joint].name.as_str())
            .collect()
    }

    /// Joint `j`'s value for the variables `x`.
    #[inline]
    pub fn value(&self, j: usize, x: &[f64]) -> f64 {
        let t = &self.joints[j];
        t.multiplier * x[t.var] + t.offset
    }

    /// The links whose frames [`Tree::frames_into`] must compute for the frames of
    /// `links`: each link's `from` links up to the root, and the moving links among
    /// `links` themselves, in increasing order (a parent before its children).
    pub fn frame_order(&self, links: &[usize]) -> Vec<usize> {
        let mut mark = vec![false; self.links.len()];
        for &l in links {
            let mut k = if self.links[l].joint.is_some() || l == 0 {
                Some(l)
            } else {
                self.links[l].from
            };
            while let Some(i) = k {
                if mark[i] {
                    break;
                }
                mark[i] = true;
                k = self.links[i].from;
            }
        }
        (0..self.links.len()).filter(|&i| mark[i]).collect()
    }

    /// The world frames of the links in `order` (from [`Tree::frame_order`]) for the
    /// root at `base` and the variables `x`, into `frames` (indexed by link).
    pub fn frames_into(&self, base: &Iso, x: &[f64], order: &[usize], frames: &mut [Iso]) {
        for &l in order {
            let link = &self.links[l];
            let Some(from) = link.from else {
                frames[l] = *base;
                continue;
            };
            let pre = frames[from].mul(&link.origin);
            frames[l] = match link.joint {
                None => pre,
                Some(j) => {
                    let t = &self.joints[j];
                    pre.mul(&motion(t.kind, t.axis, self.value(j, x)))
                }
            };
        }
    }

    /// The frame of link `l` from frames computed over an order that covers it.
    #[inline]
    pub fn link_frame(&self, l: usize, frames: &[Iso]) -> Iso {
        let link = &self.links[l];
        match (link.joint, link.from) {
            (None, Some(from)) => frames[from].mul(&link.origin),
            _ => frames[l],
        }
    }

    /// The world frame of every link, for the root at `base` and the variables `x`.
    pub fn fk_all(&self, base: &Iso, x: &[f64]) -> Vec<Iso> {
        let all: Vec<usize> = (0..self.links.len()).collect();
        let order = self.frame_order(&all);
        let mut frames = vec![Iso::IDENTITY; self.links.len()];
        self.frames_into(base, x, &order, &mut frames);
        (0..self.links.len())
            .map(|l| self.link_frame(l, &frames))
            .collect()
    }

    /// The moving links from link `l` up to the root (the link itself first when a
    /// joint moves it): whose joints move it.
    pub fn moving_ancestors(&self, l: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut k = if self.links[l].joint.is_some() {
            Some(l)
        } else {
            self.links[l].from
        };
        while let Some(i) = k {
            if self.links[i].joint.is_some() {
                out.push(i);
            }
            k = self.links[i].from;
        }
        out
    }

    /// Whether the variables `x` are inside every limit (mimic joints' included).
    pub fn within_limits(&self, x: &[f64]) -> bool {
        self.vars
            .iter()
            .zip(x)
            .all(|(v, &q)| q >= v.limits[0] && q <= v.limits[1])
    }

    /// Each variable's default value: 0, or its nearest limit when 0 is outside.
    pub fn default_vars(&self) -> Vec<f64> {
        self.vars
            .iter()
            .map(|v| 0.0f64.clamp(v.limits[0], v.limits[1]))
            .collect()
    }
}

/// The motion of a joint of `kind` about or along the unit `axis` by `q`.
#[inline]
pub fn motion(kind: JointKind, a: [f64; 3], q: f64) -> Iso {
    match kind {
        JointKind::Prismatic => Iso {
            r: Iso::IDENTITY.r,
            t: [a[0] * q, a[1] * q, a[2] * q],
        },
        JointKind::Revolute => {
            let (s, c) = q.sin_cos();
            let v = 1.0 - c;
            let r = [
                [
                    c + v * a[0] * a[0],
                    v * a[0] * a[1] - s * a[2],
                    v * a[0] * a[2] + s * a[1],
                ],
                [
                    v * a[1] * a[0] + s * a[2],
                    c + v * a[1] * a[1],
                    v * a[1] * a[2] - s * a[0],
                ],
                [
                    v * a[2] * a[0] - s * a[1],
                    v * a[2] * a[1] + s * a[0],
                    c + v * a[2] * a[2],
                ],
            ];
            Iso { r, t: [0.0; 3] }
        }
    }
}

/// The link names, each link's child joints (indices into the URDF's joints, in its
/// order) and the one root link.
#[allow(clippy::type_complexity)]
fn layout<'a>(
    robot: &'a urdf_rs::Robot,
    source: &str,
) -> Result<(Vec<&'a str>, HashMap<&'a str, Vec<usize>>, &'a str)> {
    let mut names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        let (p, c) = (j.parent.link.as_str(), j.child.link.as_str());
        if let Some(other) = parent_of.insert(c, j.name.as_str()) {
            return Err(robot_err(
                source,
                format!(
                    "link `{}` is the child of two joints, `{}` and `{}` (a URDF is a tree)",
                    crate::text::clip(c, 60),
                    crate::text::clip(other, 60),
                    crate::text::clip(&j.name, 60)
                ),
            ));
        }
        children.entry(p).or_default().push(i);
        for l in [p, c] {
            if !names.contains(&l) {
                names.push(l);
            }
        }
    }
    let roots: Vec<&str> = names
        .iter()
        .copied()
        .filter(|l| !parent_of.contains_key(l))
        .collect();
    let root = match roots.as_slice() {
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
                    "several root links ({}): a tree has one",
                    crate::text::clip(&many.join(", "), 400)
                ),
            ));
        }
    };
    // Every link must hang from the root: a loop elsewhere leaves links unreached.
    let mut reached = 1;
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for &ji in children.get(l).map_or(&[][..], |v| v.as_slice()) {
            reached += 1;
            stack.push(robot.joints[ji].child.link.as_str());
            if reached > names.len() {
                break;
            }
        }
    }
    if reached != names.len() {
        return Err(robot_err(
            source,
            "some joints form a loop: not every link hangs from the root link (a URDF is a tree)",
        ));
    }
    Ok((names, children, root))
}

/// A movable joint as read: kind, limits, continuous, unit axis.
type Motion = (JointKind, [f64; 2], bool, [f64; 3]);

/// A joint's motion in a tree: kind, limits (±∞ for a continuous joint; a mimic
/// joint's limits as given, or ±∞ where it gives none that can move), whether it
/// is continuous, and its unit axis; `None` for a fixed joint.
fn tree_motion(j: &urdf_rs::Joint, source: &str) -> Result<Option<Motion>> {
    use urdf_rs::JointType as T;
    match j.joint_type {
        T::Fixed => return Ok(None),
        T::Floating | T::Planar | T::Spherical => {
            return Err(joint_err(
                source,
                &j.name,
                "type",
                format!(
                    "{:?} joints are not supported (for a free-floating root, solve with a floating base)",
                    j.joint_type
                ),
            ));
        }
        _ => {}
    }
    let axis = unit_axis(j, source)?;
    let continuous = j.joint_type == T::Continuous;
    let inf = [f64::NEG_INFINITY, f64::INFINITY];
    if continuous {
        return Ok(Some((JointKind::Revolute, inf, true, axis)));
    }
    if j.mimic.is_some() {
        let kind = if j.joint_type == T::Prismatic {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let limits = match motion_of(j, source) {
            Ok(Some((_, l))) => l,
            _ => inf,
        };
        return Ok(Some((kind, limits, false, axis)));
    }
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if j.joint_type == T::Revolute && lo.is_finite() && hi.is_finite() && lo < hi {
        // A revolute joint limited beyond any real turn (±10¹⁶, as some URDFs write
        // "unlimited") moves as a continuous one.
        if lo.abs() > MAX_ANGLE || hi.abs() > MAX_ANGLE {
            return Ok(Some((JointKind::Revolute, inf, true, axis)));
        }
    }
    let Some((kind, limits)) = motion_of(j, source)? else {
        return Ok(None);
    };
    Ok(Some((kind, limits, false, axis)))
}

/// A movable joint whose limits leave it one value (`lower = upper`: often a
/// URDF's missing `<limit>`): its kind, axis and that value; the tree holds it
/// there, a fixed joint, rather than refuse the robot.
fn held_at(j: &urdf_rs::Joint, source: &str) -> Result<Option<(JointKind, [f64; 3], f64)>> {
    use urdf_rs::JointType as T;
    let kind = match j.joint_type {
        T::Revolute => JointKind::Revolute,
        T::Prismatic => JointKind::Prismatic,
        _ => return Ok(None),
    };
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if j.mimic.is_some() || !lo.is_finite() || lo != hi {
        return Ok(None);
    }
    Ok(Some((kind, unit_axis(j, source)?, lo)))
}

/// Makes every mimic joint follow the variable of its master (through chains of
/// mimics), narrows each variable's limits by its followers', and returns the
/// variables in the URDF's order. Errors name a missing master, a cycle, an
/// unusable multiplier or offset, and limits that leave nothing.
fn resolve_mimics(
    robot: &urdf_rs::Robot,
    joints: &mut [TreeJoint],
    source: &str,
) -> Result<Vec<TreeVar>> {
    let by_name: HashMap<String, usize> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.clone(), i))
        .collect();
    let spec: HashMap<&str, (f64, f64)> = robot
        .joints
        .iter()
        .filter_map(|j| {
            j.mimic.as_ref().map(|m| {
                (
                    j.name.as_str(),
                    (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0)),
                )
            })
        })
        .collect();
    let mut vars = Vec::new();
    let mut var_of = vec![usize::MAX; joints.len()];
    for (i, j) in joints.iter().enumerate() {
        if j.mimic.is_none() {
            var_of[i] = vars.len();
            vars.push(TreeVar {
                joint: i,
                limits: j.limits,
            });
        }
    }
    for i in 0..joints.len() {
        if joints[i].mimic.is_none() {
            joints[i].var = var_of[i];
            continue;
        }
        let (k, mult, off) = follow_masters(joints, i, &by_name, &spec, source)?;
        let v = var_of[k];
        joints[i].var = v;
        joints[i].multiplier = mult;
        joints[i].offset = off;
        // Its limits bound the master: lo ≤ mult · x + off ≤ hi.
        let [lo, hi] = joints[i].limits;
        let (a, b) = ((lo - off) / mult, (hi - off) / mult);
        let (a, b) = if mult > 0.0 { (a, b) } else { (b, a) };
        let lim = &mut vars[v].limits;
        lim[0] = lim[0].max(a);
        lim[1] = lim[1].min(b);
        if lim[0] > lim[1] || lim[0].is_nan() || lim[1].is_nan() {
            return Err(joint_err(
                source,
                &joints[i].name,
                "limit",
                format!(
                    "as a mimic of `{}` its limits leave that joint no value inside its own",
                    crate::text::clip(&joints[k].name, 60)
                ),
            ));
        }
    }
    Ok(vars)
}

/// Follows joint `i`'s masters to a joint that mimics none: that joint, and the
/// multiplier and offset that give joint `i`'s value from its. Errors name a
/// missing master, a cycle, an unusable multiplier or offset.
fn follow_masters(
    joints: &[TreeJoint],
    i: usize,
    by_name: &HashMap<String, usize>,
    spec: &HashMap<&str, (f64, f64)>,
    source: &str,
) -> Result<(usize, f64, f64)> {
    let (mut mult, mut off) = (1.0, 0.0);
    let mut k = i;
    let mut seen = vec![i];
    while let Some(master) = joints[k].mimic.clone() {
        let (m, o) = spec
            .get(joints[k].name.as_str())
            .copied()
            .unwrap_or((1.0, 0.0));
        if !(m.is_finite() && o.is_finite()) || m == 0.0 || m.abs() > 1e6 || o.abs() > MAX_LENGTH {
            return Err(joint_err(
                source,
                &joints[k].name,
                "mimic",
                format!(
                    "multiplier {} and offset {} must be finite, the multiplier not 0",
                    crate::text::num(m),
                    crate::text::num(o)
                ),
            ));
        }
        // value_k = m · value_master + o.
        off += mult * o;
        mult *= m;
        let Some(&next) = by_name.get(&master) else {
            return Err(joint_err(
                source,
                &joints[k].name,
                "mimic",
                format!(
                    "mimics joint `{}`, which is not a movable joint of the robot",
                    crate::text::clip(&master, 60)
                ),
            ));
        };
        if seen.contains(&next) {
            let names: Vec<String> = seen
                .iter()
                .map(|&s| format!("`{}`", crate::text::clip(&joints[s].name, 40)))
                .collect();
            return Err(joint_err(
                source,
                &joints[i].name,
                "mimic",
                format!(
                    "the joints {} mimic each other in a cycle",
                    names.join(", ")
                ),
            ));
        }
        seen.push(next);
        k = next;
    }
    Ok((k, mult, off))
}

/// A tree error at no joint in particular.
pub fn tree_err(tree: &Tree, message: impl Into<String>) -> Error {
    robot_err(&tree.source, message)
}
