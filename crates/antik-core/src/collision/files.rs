//! Sphere and world files in cuRobo's schemas, YAML (serde-saphyr, panic-free).
//!
//! Spheres (a robot config, or its `collision_spheres` file; at the top level or
//! under `robot_cfg: kinematics:`):
//!
//! ```yaml
//! collision_spheres:
//!   panda_link1:
//!     - center: [0.0, -0.08, 0.0]
//!       radius: 0.06
//! self_collision_ignore:          # optional: exactly these link pairs (and pairs
//!   panda_link1: [panda_link2]    # within one link) are not checked
//! self_collision_buffer:          # optional, metres added to each sphere of a pair
//!   panda_link1: 0.0
//! ```
//!
//! World (in the robot's base frame; `pose` is `[x, y, z, qw, qx, qy, qz]`):
//!
//! ```yaml
//! cuboid:   {table: {dims: [1.0, 1.0, 0.1], pose: [0.5, 0, -0.05, 1, 0, 0, 0]}}
//! sphere:   {ball: {radius: 0.1, position: [0.4, 0.2, 0.3]}}
//! capsule:  {pole: {radius: 0.05, base: [0, 0, 0], tip: [0, 0, 0.5], pose: [0.6, 0, 0, 1, 0, 0, 0]}}
//! cylinder: {can: {radius: 0.05, height: 0.2, pose: [0.5, -0.2, 0.1, 1, 0, 0, 0]}}
//! halfspace: {floor: {normal: [0, 0, 1], point: [0, 0, 0]}}   # antik's addition
//! ```
//!
//! A link the robot does not have, a radius that is not positive, a quaternion
//! whose norm is off 1 by more than 1e-3, a value that is not a finite number, an
//! unknown shape or field: an error naming the file and the field.

use super::{Model, Obstacle, Shape, Sphere};
use crate::error::{Error, Result};
use crate::math::Iso;
use crate::robot::Chain;
use crate::text::{clip, num};
use serde_json::Value;

pub use super::shapes::MAX_EXTENT;

/// Most spheres of a robot's model, and most obstacles of a world: the checks of a
/// configuration grow with their product and with the square of the spheres.
pub const MAX_SPHERES: usize = 4096;
/// Most obstacles of a world.
pub const MAX_OBSTACLES: usize = 4096;

/// An error in the field `field` of the file `source`.
pub fn field_err(source: &str, field: &str, message: impl Into<String>) -> Error {
    Error::RobotField {
        source_name: source.to_string(),
        location: String::new(),
        field: clip(field, 120),
        message: message.into(),
    }
}

fn yaml(text: &str, source: &str) -> Result<Value> {
    serde_saphyr::from_str::<Value>(text).map_err(|e| Error::Robot {
        source_name: source.to_string(),
        message: yaml_message(&e),
    })
}

/// A YAML parser's error in plain words, with its line and column (the parser's
/// own text speaks of its options and internals).
fn yaml_message(e: &serde_saphyr::Error) -> String {
    let at = e
        .location()
        .map(|l| format!("line {} column {}: ", l.line(), l.column()))
        .unwrap_or_default();
    let what = match e.without_snippet() {
        serde_saphyr::Error::Budget { .. } => {
            "too large or nested too deeply for a YAML file of this kind (too many nodes, levels or aliases)".to_string()
        }
        inner => {
            let text = inner.render_with_options(serde_saphyr::render_options! {
                formatter: &serde_saphyr::UserMessageFormatter,
                snippets: serde_saphyr::SnippetMode::Off,
            });
            let text = if text.contains("recursion limit") {
                "nested too deeply".to_string()
            } else {
                text
            };
            // The location is given once, in front.
            let text = text.split(" at line ").next().unwrap_or(&text).to_string();
            text.strip_prefix("error: ").unwrap_or(&text).to_string()
        }
    };
    format!(
        "not valid YAML: {at}{}",
        clip(what.lines().next().unwrap_or(""), 300)
    )
}

/// A finite number at `field`, within `±MAX_EXTENT`.
fn number(v: &Value, source: &str, field: &str) -> Result<f64> {
    let x = v
        .as_f64()
        .ok_or_else(|| field_err(source, field, "expected a number"))?;
    if !x.is_finite() || x.abs() > MAX_EXTENT {
        return Err(field_err(
            source,
            field,
            format!("{} is not a finite number within ±{MAX_EXTENT:e}", num(x)),
        ));
    }
    Ok(x)
}

/// `N` finite numbers at `field`.
fn numbers<const N: usize>(v: &Value, source: &str, field: &str) -> Result<[f64; N]> {
    let a = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| field_err(source, field, format!("expected a list of {N} numbers")))?;
    let mut out = [0.0; N];
    for (k, x) in a.iter().enumerate() {
        out[k] = number(x, source, &format!("{field}[{k}]"))?;
    }
    Ok(out)
}

/// `[x, y, z, qw, qx, qy, qz]` at `field`: a rigid pose, the quaternion within 1e-3
/// of unit norm (then normalised).
fn pose(v: &Value, source: &str, field: &str) -> Result<Iso> {
    let p = numbers::<7>(v, source, field)?;
    Iso::from_pose7(&p).map_err(|n| {
        field_err(
            source,
            field,
            format!("the quaternion (qw, qx, qy, qz) has norm {n:.6}, not 1"),
        )
    })
}

/// The object at `field`, with only the keys `allowed`.
fn object<'a>(
    v: &'a Value,
    source: &str,
    field: &str,
    allowed: &[&str],
) -> Result<&'a serde_json::Map<String, Value>> {
    let o = v
        .as_object()
        .ok_or_else(|| field_err(source, field, "expected a mapping"))?;
    if let Some(k) = o.keys().find(|k| !allowed.contains(&k.as_str())) {
        let at = if field.is_empty() {
            k.to_string()
        } else {
            format!("{field}.{k}")
        };
        return Err(field_err(
            source,
            &at,
            format!(
                "unknown field (expected {})",
                clip(&allowed.join(", "), 400)
            ),
        ));
    }
    Ok(o)
}

fn required<'a>(
    o: &'a serde_json::Map<String, Value>,
    key: &str,
    source: &str,
    field: &str,
) -> Result<&'a Value> {
    o.get(key)
        .ok_or_else(|| field_err(source, &format!("{field}.{key}"), "missing"))
}

/// The keys of a sphere file (or of a cuRobo robot config's `robot_cfg:
/// kinematics:`) that shape the model.
const SPHERE_KEYS: [&str; 5] = [
    "collision_spheres",
    "collision_sphere_buffer",
    "collision_link_names",
    "self_collision_ignore",
    "self_collision_buffer",
];

/// cuRobo's other kinematics keys: they describe the robot's kinematics, meshes or
/// joint space (antik takes those from its own robot file), not the spheres, and are
/// passed over. `extra_collision_spheres` are cuRobo's placeholders for an attached
/// object, disabled (negative radii) until one is attached.
pub const CUROBO_KEYS: [&str; 24] = [
    "base_link",
    "ee_link",
    "link_names",
    "urdf_path",
    "usd_path",
    "usd_robot_root",
    "isaac_usd_path",
    "use_usd_kinematics",
    "usd_flip_joints",
    "usd_flip_joint_limits",
    "asset_root_path",
    "mesh_link_names",
    "load_link_names_with_mesh",
    "lock_joints",
    "extra_links",
    "add_object_link",
    "use_external_assets",
    "external_asset_path",
    "external_robot_configs_path",
    "extra_collision_spheres",
    "cspace",
    "debug",
    "use_global_cumul",
    "compute_jacobian",
];

/// The robot's collision model from a sphere file's text (`source` names it): the
/// spheres on `chain`'s links, the buffers, the pairs to check (without
/// `self_collision_ignore`, adjacent links are skipped: links attached to the same
/// joint or one joint apart). A `collision_spheres` that names a file is refused
/// (see [`parse_spheres_in`]).
pub fn parse_spheres(text: &str, source: &str, chain: &Chain) -> Result<Model> {
    parse_spheres_in(text, source, chain, None)
}

/// A reader of the file a `collision_spheres` names (as given in the file): its
/// text and the name messages give it.
pub type Referenced<'a> = &'a dyn Fn(&str) -> Result<(String, String)>;

/// [`parse_spheres`], with a `collision_spheres` that names a file (as cuRobo's
/// robot configs do: `collision_spheres: spheres/franka.yml`) read by `read` (its
/// `collision_spheres` key; `None`: such a file is refused). The keys are cuRobo's, at the
/// top level or under `robot_cfg: kinematics:` (not both): `collision_spheres`
/// (link: list of `{center, radius}`), `collision_sphere_buffer` (metres added to
/// every sphere's radius, as cuRobo inflates them: a number, or one per link),
/// `collision_link_names` (when given, only these links' spheres are used, as in
/// cuRobo), `self_collision_ignore` and `self_collision_buffer`; cuRobo's other
/// kinematics keys ([`CUROBO_KEYS`]) are passed over, and any other key is refused,
/// naming it.
pub fn parse_spheres_in(
    text: &str,
    source: &str,
    chain: &Chain,
    read: Option<Referenced<'_>>,
) -> Result<Model> {
    let doc = yaml(text, source)?;
    let file = SphereFile::of(&doc, source, chain)?;
    let spheres = file.spheres(read)?;
    let buffers = file.buffers("self_collision_buffer")?;
    let ignore = file.ignore()?;
    Ok(Model {
        buffers,
        ..Model::new(chain, spheres)
    }
    .with_ignored(&ignore))
}

/// A sphere file being read: its keys' mapping (the top level, or a robot config's
/// `robot_cfg: kinematics:`), where that is (`at`, a prefix of field names), the
/// file's name and the chain.
struct SphereFile<'a> {
    root: &'a serde_json::Map<String, Value>,
    at: &'static str,
    source: &'a str,
    chain: &'a Chain,
}

impl<'a> SphereFile<'a> {
    /// The keys of `doc`: under `robot_cfg: kinematics:` when the file has it (and
    /// nothing beside it), else the top level; every key known.
    fn of(doc: &'a Value, source: &'a str, chain: &'a Chain) -> Result<SphereFile<'a>> {
        let mut allowed: Vec<&str> = SPHERE_KEYS.to_vec();
        allowed.extend(CUROBO_KEYS);
        let (root, at) = match doc.get("robot_cfg") {
            Some(cfg) => {
                if let Some(k) = doc
                    .as_object()
                    .and_then(|o| o.keys().find(|k| *k != "robot_cfg"))
                {
                    return Err(field_err(
                        source,
                        k,
                        "beside robot_cfg: a whole cuRobo robot config holds its keys under robot_cfg: kinematics: (two lists of spheres, or two of anything, are refused)",
                    ));
                }
                let cfg = object(cfg, source, "robot_cfg", &["kinematics"])?;
                let kin = required(cfg, "kinematics", source, "robot_cfg")?;
                let at = "robot_cfg.kinematics";
                (object(kin, source, at, &allowed)?, "robot_cfg.kinematics.")
            }
            None => (object(doc, source, "", &allowed)?, ""),
        };
        Ok(SphereFile {
            root,
            at,
            source,
            chain,
        })
    }

    /// The field name of `key`.
    fn field(&self, key: &str) -> String {
        format!("{}{key}", self.at)
    }

    /// The link named `name` (at `field` of `source`).
    fn link_of(&self, name: &str, source: &str, field: &str) -> Result<usize> {
        self.chain.link(name).ok_or_else(|| {
            let known: Vec<&str> = self.chain.links.iter().map(|l| l.name.as_str()).collect();
            field_err(
                source,
                field,
                format!(
                    "link `{}` is not on the chain (links: {})",
                    clip(name, 60),
                    clip(&known.join(", "), 300)
                ),
            )
        })
    }

    /// The `collision_spheres` mapping and the name of the file holding it: this
    /// file's, or the one it names (read by `read`).
    fn sphere_list(&self, read: Option<Referenced<'_>>) -> Result<(Value, String)> {
        let key = self.field("collision_spheres");
        let v = self
            .root
            .get("collision_spheres")
            .ok_or_else(|| field_err(self.source, &key, "missing"))?;
        let Some(file) = v.as_str() else {
            return Ok((v.clone(), self.source.to_string()));
        };
        // cuRobo's robot configs name the file of their spheres.
        let Some(read) = read else {
            return Err(field_err(
                self.source,
                &key,
                format!(
                    "names a file (`{}`), and this text has no folder to read it from; give that file",
                    clip(file, 120)
                ),
            ));
        };
        let (text, name) = read(file)?;
        let d = yaml(&text, &name)?;
        let o = object(&d, &name, "", &["collision_spheres"])?;
        let v = o
            .get("collision_spheres")
            .ok_or_else(|| field_err(&name, "collision_spheres", "missing"))?;
        Ok((v.clone(), name))
    }

    /// `collision_link_names`, when given: only these links' spheres are used (names
    /// off the chain, as cuRobo's `attached_object`, have no spheres here).
    fn only(&self) -> Result<Option<Vec<String>>> {
        let Some(v) = self.root.get("collision_link_names") else {
            return Ok(None);
        };
        let field = self.field("collision_link_names");
        let list = v
            .as_array()
            .ok_or_else(|| field_err(self.source, &field, "expected a list of links"))?;
        list.iter()
            .enumerate()
            .map(|(k, n)| {
                n.as_str().map(str::to_string).ok_or_else(|| {
                    field_err(
                        self.source,
                        &format!("{field}[{k}]"),
                        "expected a link name",
                    )
                })
            })
            .collect::<Result<Vec<_>>>()
            .map(Some)
    }

    /// The spheres: each link's list, inflated by `collision_sphere_buffer`, of the
    /// links `collision_link_names` keeps; at most [`MAX_SPHERES`].
    fn spheres(&self, read: Option<Referenced<'_>>) -> Result<Vec<Sphere>> {
        let (list, from) = self.sphere_list(read)?;
        let sf = if from == self.source {
            self.field("collision_spheres")
        } else {
            "collision_spheres".to_string()
        };
        let by_link = list
            .as_object()
            .ok_or_else(|| field_err(&from, &sf, "expected a mapping of links (or a file name)"))?;
        let only = self.only()?;
        let inflate = self.buffers("collision_sphere_buffer")?;
        let mut spheres = Vec::new();
        for (name, list) in by_link {
            if only.as_ref().is_some_and(|o| !o.iter().any(|n| n == name)) {
                continue;
            }
            let field = format!("{sf}.{name}");
            let link = self.link_of(name, &from, &field)?;
            let mut on = link_spheres(list, link, &from, &field)?;
            for s in &mut on {
                s.radius += inflate[link];
                if s.radius.is_nan() || s.radius <= 0.0 {
                    return Err(field_err(
                        self.source,
                        &self.field("collision_sphere_buffer"),
                        format!(
                            "leaves a sphere of link `{}` with radius {} (not positive)",
                            clip(name, 60),
                            num(s.radius)
                        ),
                    ));
                }
            }
            spheres.extend(on);
            if spheres.len() > MAX_SPHERES {
                return Err(field_err(
                    &from,
                    &field,
                    format!("more than {MAX_SPHERES} spheres in the model"),
                ));
            }
        }
        Ok(spheres)
    }

    /// Per link, the metres of the buffer `key`: one number for every link, or a
    /// mapping of links to numbers (absent: 0).
    fn buffers(&self, key: &str) -> Result<Vec<f64>> {
        let field = self.field(key);
        let mut out = vec![0.0; self.chain.links.len()];
        match self.root.get(key) {
            None => {}
            Some(Value::Object(m)) => {
                for (name, v) in m {
                    let f = format!("{field}.{name}");
                    out[self.link_of(name, self.source, &f)?] = number(v, self.source, &f)?;
                }
            }
            Some(v) => out.fill(number(v, self.source, &field).map_err(|_| {
                field_err(
                    self.source,
                    &field,
                    "expected a number of metres, or a mapping of links to numbers",
                )
            })?),
        }
        Ok(out)
    }

    /// The link pairs not checked: `self_collision_ignore`'s, else the adjacent links.
    fn ignore(&self) -> Result<Vec<(usize, usize)>> {
        let Some(v) = self.root.get("self_collision_ignore") else {
            return Ok(adjacent_links(self.chain));
        };
        let field = self.field("self_collision_ignore");
        let m = v
            .as_object()
            .ok_or_else(|| field_err(self.source, &field, "expected a mapping of links"))?;
        let mut pairs = Vec::new();
        for (name, others) in m {
            let field = format!("{field}.{name}");
            let a = self.link_of(name, self.source, &field)?;
            let others = others
                .as_array()
                .ok_or_else(|| field_err(self.source, &field, "expected a list of links"))?;
            for (k, o) in others.iter().enumerate() {
                let f = format!("{field}[{k}]");
                let o = o
                    .as_str()
                    .ok_or_else(|| field_err(self.source, &f, "expected a link name"))?;
                pairs.push((a, self.link_of(o, self.source, &f)?));
            }
        }
        Ok(pairs)
    }
}

/// The spheres of one link's list (`field` names it); a zero radius drops a sphere.
fn link_spheres(list: &Value, link: usize, source: &str, field: &str) -> Result<Vec<Sphere>> {
    let list = list
        .as_array()
        .ok_or_else(|| field_err(source, field, "expected a list of spheres"))?;
    let mut spheres = Vec::new();
    for (k, s) in list.iter().enumerate() {
        let f = format!("{field}[{k}]");
        let o = object(s, source, &f, &["center", "radius"])?;
        let center = numbers::<3>(
            required(o, "center", source, &f)?,
            source,
            &format!("{f}.center"),
        )?;
        let radius = number(
            required(o, "radius", source, &f)?,
            source,
            &format!("{f}.radius"),
        )?;
        // A negative radius (cuRobo's mark of an unused sphere) is refused, naming
        // the field: a radius of 0 drops a sphere.
        if radius < 0.0 {
            return Err(field_err(
                source,
                &format!("{f}.radius"),
                format!("{} is negative", num(radius)),
            ));
        }
        if radius > 0.0 {
            spheres.push(Sphere {
                link,
                center,
                radius,
            });
        }
    }
    Ok(spheres)
}

/// Link pairs that touch by construction: on the same joint, or one joint apart.
pub fn adjacent_links(chain: &Chain) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    for (i, a) in chain.links.iter().enumerate() {
        for (j, b) in chain.links.iter().enumerate().skip(i + 1) {
            if a.joint.abs_diff(b.joint) <= 1 {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// The world's primitives from a world file's text (`source` names it).
pub fn parse_world(text: &str, source: &str) -> Result<Vec<(String, Shape)>> {
    let doc = yaml(text, source)?;
    if doc.is_null() {
        return Ok(Vec::new());
    }
    let kinds = ["cuboid", "sphere", "capsule", "cylinder", "halfspace"];
    let top = object(&doc, source, "world", &kinds).map_err(|e| match e {
        Error::RobotField { field, .. } if field.starts_with("world.") => field_err(
            source,
            &field[6..],
            format!("unknown shape (expected {})", kinds.join(", ")),
        ),
        e => e,
    })?;
    let mut out = Vec::new();
    for (kind, items) in top {
        let items = items
            .as_object()
            .ok_or_else(|| field_err(source, kind, "expected a mapping of named shapes"))?;
        for (name, v) in items {
            let f = format!("{kind}.{name}");
            if out.len() >= MAX_OBSTACLES {
                return Err(field_err(
                    source,
                    &f,
                    format!("more than {MAX_OBSTACLES} obstacles"),
                ));
            }
            let shape = shape(kind, v, source, &f)?;
            out.push((name.clone(), shape));
        }
    }
    Ok(out)
}

/// One obstacle of a world file: the `kind` of shape (`cuboid`, `sphere`,
/// `capsule`, `cylinder`, else `halfspace`) from its mapping `v` at field `f`.
fn shape(kind: &str, v: &Value, source: &str, f: &str) -> Result<Shape> {
    let keys: &[&str] = match kind {
        "cuboid" => &["dims", "pose"],
        "sphere" => &["radius", "position", "pose"],
        "capsule" => &["radius", "base", "tip", "pose"],
        "cylinder" => &["radius", "height", "pose"],
        _ => &["normal", "point"],
    };
    let o = Fields {
        o: object(v, source, f, keys)?,
        source,
        f,
    };
    let obstacle = match kind {
        "cuboid" => Obstacle::Cuboid {
            dims: o.three("dims")?,
            pose: o.pose("pose")?.into(),
        },
        "sphere" => Obstacle::Sphere {
            position: match (o.o.get("position"), o.o.get("pose")) {
                (Some(_), _) => o.three("position")?,
                (None, Some(_)) => o.pose("pose")?.t,
                (None, None) => return Err(field_err(source, &o.field("position"), "missing")),
            },
            radius: o.number("radius")?,
        },
        "capsule" => {
            let at = match o.o.get("pose") {
                Some(_) => o.pose("pose")?,
                None => Iso::IDENTITY,
            };
            Obstacle::Capsule {
                base: at.point(o.three("base")?),
                tip: at.point(o.three("tip")?),
                radius: o.number("radius")?,
            }
        }
        "cylinder" => Obstacle::Cylinder {
            radius: o.number("radius")?,
            height: o.number("height")?,
            pose: o.pose("pose")?.into(),
        },
        _ => Obstacle::HalfSpace {
            normal: o.three("normal")?,
            point: o.three("point")?,
        },
    };
    // The one check of every obstacle, a user's too.
    obstacle
        .to_shape()
        .map_err(|(field, why)| field_err(source, &o.field(&field), why))
}

/// The fields of one obstacle's mapping `o`, at field `f` of `source`.
struct Fields<'a> {
    o: &'a serde_json::Map<String, Value>,
    source: &'a str,
    f: &'a str,
}

impl Fields<'_> {
    fn field(&self, key: &str) -> String {
        format!("{}.{key}", self.f)
    }

    fn get(&self, key: &str) -> Result<&Value> {
        required(self.o, key, self.source, self.f)
    }

    fn three(&self, key: &str) -> Result<[f64; 3]> {
        numbers::<3>(self.get(key)?, self.source, &self.field(key))
    }

    fn number(&self, key: &str) -> Result<f64> {
        number(self.get(key)?, self.source, &self.field(key))
    }

    fn pose(&self, key: &str) -> Result<Iso> {
        pose(self.get(key)?, self.source, &self.field(key))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin;

    #[test]
    fn sphere_and_world_files_parse_and_bad_ones_name_the_field() {
        let chain = builtin("panda").unwrap();
        let text = "collision_spheres:\n  link3:\n    - center: [0, 0, 0]\n      radius: 0.06\n  link7:\n    - {center: [0, 0, 0.05], radius: 0.05}\n    - {center: [0, 0, 0], radius: -1.0}\nself_collision_buffer:\n  link3: 0.01\n";
        let e = parse_spheres(text, "s.yml", &chain)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.yml") && e.contains("link7[1].radius") && e.contains("negative"),
            "{e}"
        );
        let ok = text.replace("radius: -1.0", "radius: 0.0");
        let m = parse_spheres(&ok, "s.yml", &chain).unwrap();
        assert_eq!(m.spheres.len(), 2);
        assert_eq!(m.pairs.len(), 1, "link3 and link7 are not adjacent");
        for (bad, field) in [
            (
                "collision_spheres:\n  elbow: [{center: [0,0,0], radius: 0.1}]\n",
                "collision_spheres.elbow",
            ),
            // YAML's own NaN is refused by the parser, naming the line.
            (
                "collision_spheres:\n  link3: [{center: [0,0,.nan], radius: 0.1}]\n",
                "line 2",
            ),
            (
                "collision_spheres:\n  link3: [{center: [0,0,1e9], radius: 0.1}]\n",
                "center[2]",
            ),
            (
                "collision_spheres:\n  link3: [{centre: [0,0,0], radius: 0.1}]\n",
                "centre",
            ),
        ] {
            let e = parse_spheres(bad, "s.yml", &chain).unwrap_err().to_string();
            assert!(e.contains(field), "{bad}: {e}");
        }
        let world = "cuboid:\n  table: {dims: [1, 1, 0.1], pose: [0.5, 0, -0.05, 1, 0, 0, 0]}\nsphere:\n  ball: {radius: 0.1, position: [0.4, 0.2, 0.3]}\nhalfspace:\n  floor: {normal: [0, 0, 2], point: [0, 0, -0.2]}\n";
        let w = parse_world(world, "w.yml").unwrap();
        assert_eq!(w.len(), 3);
        for (bad, field) in [
            (
                "cuboid:\n  t: {dims: [1, 1, 0.1], pose: [0, 0, 0, 2, 0, 0, 0]}\n",
                "t.pose",
            ),
            ("cone:\n  c: {radius: 1}\n", "cone"),
            (
                "sphere:\n  b: {radius: -0.1, position: [0, 0, 0]}\n",
                "b.radius",
            ),
            (
                "cylinder:\n  c: {radius: 0.1, pose: [0, 0, 0, 1, 0, 0, 0]}\n",
                "c.height",
            ),
        ] {
            let e = parse_world(bad, "w.yml").unwrap_err().to_string();
            assert!(e.contains("w.yml") && e.contains(field), "{bad}: {e}");
        }
    }
}
