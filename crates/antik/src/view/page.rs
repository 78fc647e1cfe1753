//! The page itself: the scene as JSON (numbers in bulk as base64 little-endian
//! arrays), three.js and the viewer's script, in one HTML document.

use super::parts::{Geometry, Parts};
use super::{Frame, PlaceLayer, ReachLayer};
use crate::Robot;
use crate::collision::{Model, Shape};
use crate::error::{Error, Result};
use crate::math::Iso;
use base64::Engine as _;
use glam::DAffine3;
use serde_json::{Value, json};

/// three.js 0.188.0 with its OrbitControls (MIT; `assets/view/THREE_LICENSE`).
const THREE: &str = include_str!("../../assets/view/three-0.188.0.min.js");
const THREE_LICENSE: &str = include_str!("../../assets/view/THREE_LICENSE");
const SCRIPT: &str = include_str!("../../assets/view/view.js");
const STYLE: &str = include_str!("../../assets/view/view.css");

/// The largest page written (bytes).
pub const MAX_PAGE_BYTES: usize = 256 << 20;

/// What a page shows.
pub(super) struct Data<'a> {
    pub title: &'a str,
    pub kind: &'static str,
    pub robot: &'a Robot,
    pub parts: &'a Parts,
    pub frames: &'a [Frame],
    pub collide: Option<&'a [Vec<u32>]>,
    pub collision: Option<&'a Model>,
    pub base: &'a DAffine3,
    pub targets: &'a [DAffine3],
    pub frame_targets: &'a [Option<usize>],
    pub reach: Option<&'a ReachLayer>,
    pub place: Option<&'a PlaceLayer>,
    pub warnings: &'a [String],
}

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn f32s(v: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = v
        .into_iter()
        .flat_map(|x| (x as f32).to_le_bytes())
        .collect();
    b64(&bytes)
}

/// A pose as `x, y, z, qx, qy, qz, qw` (three.js's quaternion order).
fn pose7(p: &Iso) -> [f64; 7] {
    let [w, x, y, z] = p.to_quat();
    [p.t[0], p.t[1], p.t[2], x, y, z, w]
}

fn geometry(g: &Geometry) -> Value {
    match g {
        Geometry::Box(s) => json!({"kind": "box", "size": s}),
        Geometry::Sphere(r) => json!({"kind": "sphere", "radius": r}),
        Geometry::Cylinder(r, l) => json!({"kind": "cylinder", "radius": r, "length": l}),
        Geometry::Capsule(r, l) => json!({"kind": "capsule", "radius": r, "length": l}),
        Geometry::Mesh(m) => {
            // Positions quantised to 16 bits within the mesh's bounds.
            let (lo, hi) = super::parts::bounds(&m.vertices);
            let span = [0, 1, 2].map(|a| (hi[a] - lo[a]).max(1e-12));
            let pos: Vec<u8> = m
                .vertices
                .iter()
                .flat_map(|v| {
                    [0, 1, 2].map(|a| (((v[a] - lo[a]) / span[a]) * 65535.0).round() as u16)
                })
                .flat_map(u16::to_le_bytes)
                .collect();
            let small = m.vertices.len() <= 65536;
            let idx: Vec<u8> = if small {
                m.triangles
                    .iter()
                    .flatten()
                    .flat_map(|&i| (i as u16).to_le_bytes())
                    .collect()
            } else {
                m.triangles
                    .iter()
                    .flatten()
                    .flat_map(|&i| i.to_le_bytes())
                    .collect()
            };
            json!({"kind": "mesh", "min": lo, "max": hi, "pos": b64(&pos),
                   "idx": b64(&idx), "idx16": small, "triangles": m.triangles.len()})
        }
    }
}

fn shape(name: &str, s: &Shape) -> Value {
    match s {
        Shape::Cuboid { half, pose } => {
            json!({"name": name, "kind": "box", "size": half.map(|h| 2.0 * h), "pose": pose7(pose)})
        }
        Shape::Sphere { center, radius } => {
            json!({"name": name, "kind": "sphere", "radius": radius, "pose": pose7(&Iso::trans(center[0], center[1], center[2]))})
        }
        Shape::Capsule { a, b, radius } => {
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let mut p = if len > 1e-12 {
                super::parts::segment(d)
            } else {
                Iso::IDENTITY
            };
            p.t = [0, 1, 2].map(|k| (a[k] + b[k]) / 2.0);
            json!({"name": name, "kind": "capsule", "radius": radius, "length": len, "pose": pose7(&p)})
        }
        Shape::Cylinder {
            radius,
            half_height,
            pose,
        } => {
            json!({"name": name, "kind": "cylinder", "radius": radius, "length": 2.0 * half_height, "pose": pose7(pose)})
        }
        Shape::HalfSpace { normal, point } => {
            let mut p = super::parts::segment(*normal);
            p.t = *point;
            json!({"name": name, "kind": "plane", "pose": pose7(&p)})
        }
    }
}

/// Per frame, every body's pose (base first), as f32.
fn body_poses(robot: &Robot, frames: &[Frame]) -> String {
    let chain = robot.chain();
    let mut all = Vec::with_capacity(frames.len() * (chain.dof() + 1) * 7);
    for f in frames {
        let (after, _) = chain.joint_frames(&f.q);
        all.extend(pose7(&Iso::IDENTITY));
        for a in &after {
            all.extend(pose7(a));
        }
    }
    f32s(all)
}

fn spheres(robot: &Robot, m: &Model) -> Value {
    let links = &robot.chain().links;
    let list: Vec<Value> = m
        .spheres
        .iter()
        .map(|s| {
            let l = &links[s.link];
            let c = l.offset.point(s.center);
            json!([l.joint, c[0], c[1], c[2], s.radius, l.name])
        })
        .collect();
    Value::Array(list)
}

fn reach(r: &ReachLayer) -> Value {
    let share: Vec<u8> = r
        .share
        .iter()
        .map(|s| (s.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    json!({"count": r.centers.len(), "resolution": r.resolution, "orientations": r.orientations,
           "centers": f32s(r.centers.iter().flatten().copied()), "share": b64(&share)})
}

fn place(p: &PlaceLayer) -> Value {
    let best = p.best();
    json!({"x": p.x, "y": p.y,
           "estimate": f32s(p.estimate.iter().map(|&e| if e.is_finite() { e } else { -1.0 })),
           "best": best, "confirmed": p.confirmed.iter().map(|(b, s)| json!([b, s])).collect::<Vec<_>>()})
}

/// The scene as JSON.
fn scene(d: &Data<'_>) -> Value {
    let parts: Vec<Value> = d
        .parts
        .parts
        .iter()
        .map(|p| {
            json!({"body": p.body, "link": p.link, "pose": pose7(&p.pose),
                   "color": p.color, "geometry": geometry(&p.geometry)})
        })
        .collect();
    let world: Vec<Value> = d
        .collision
        .map(|m| m.world.iter().map(|(n, s)| shape(n, s)).collect())
        .unwrap_or_default();
    let targets = f32s(d.targets.iter().flat_map(|t| pose7(&Iso::from(*t))));
    json!({
        "title": d.title,
        "kind": d.kind,
        "robot": d.robot.name(),
        "joints": d.robot.chain().joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "source": d.parts.source,
        "bodies": d.robot.dof() + 1,
        "parts": parts,
        "spheres": d.collision.map(|m| spheres(d.robot, m)),
        "frames": {"count": d.frames.len(), "poses": body_poses(d.robot, d.frames),
                   "labels": d.frames.iter().map(|f| f.label.clone()).collect::<Vec<_>>(),
                   "q": f32s(d.frames.iter().flat_map(|f| f.q.iter().copied())),
                   "collide": d.collide, "target": d.frame_targets},
        "base": pose7(&Iso::from(*d.base)),
        "targets": {"count": d.targets.len(), "poses": targets},
        "world": world,
        "reach": d.reach.map(reach),
        "place": d.place.map(place),
        "warnings": d.warnings,
    })
}

/// JSON text made safe inside a `<script>` element: every `<` (which only stands
/// inside strings) written `\u003c`, and the line and paragraph separators
/// escaped too.
pub(crate) fn json_for_script(json: &str) -> String {
    json.replace('<', "\\u003c")
        .replace('\u{2028}', "\\u2028")
        .replace('\u{2029}', "\\u2029")
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The HTML document. Its content security policy lets it load nothing.
pub(super) fn html(d: &Data<'_>) -> Result<String> {
    // No `<` in the data block: `</script>` cannot end it early, nor `<!--`
    // open a comment that swallows the scripts after it (`\u003c` is `<` to
    // JSON.parse).
    let data = json_for_script(&scene(d).to_string());
    let license = THREE_LICENSE.replace("*/", "* /");
    let mut out = String::with_capacity(data.len() + THREE.len() + SCRIPT.len() + 4096);
    out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
    out += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
            script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:\">\n";
    out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
    out += &format!("<title>{}</title>\n", escape(d.title));
    out += &format!(
        "<meta name=\"generator\" content=\"antik {}\">\n",
        env!("CARGO_PKG_VERSION")
    );
    out += "<style>\n";
    out += STYLE;
    out += "</style>\n</head>\n<body>\n";
    out += "<script type=\"application/json\" id=\"antik-data\">";
    out += &data;
    out += "</script>\n<script>\n/* three.js 0.188.0 with OrbitControls, bundled.\n";
    out += &license;
    out += "*/\n";
    out += THREE;
    out += "\n</script>\n<script>\n";
    out += SCRIPT;
    out += "\n</script>\n</body>\n</html>\n";
    if out.len() > MAX_PAGE_BYTES {
        return Err(Error::param(
            "view",
            format!("{} MiB", out.len() >> 20),
            format!(
                "a page may hold at most {} MiB: show fewer frames or voxels",
                MAX_PAGE_BYTES >> 20
            ),
        ));
    }
    Ok(out)
}
