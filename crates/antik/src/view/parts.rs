//! What a page draws of the robot: each link's geometry on the body it moves
//! with. A URDF's `<visual>` elements (its `<collision>` ones where a link has no
//! visual), meshes read, decimated and quantised; a DH robot's links as capsules
//! between its joints. A mesh that cannot be read becomes a box, with a warning.

use crate::collision::mesh::{self, MeshPaths, TriMesh};
use crate::math::Iso;
use crate::robot::Chain;
use crate::robot::chain::{GeometryShape, LinkFrame, LinkGeometry};
use std::collections::HashMap;
use std::path::Path;

/// The colour of a link whose robot file gives none (sRGB, 0–1).
pub const ROBOT_COLOR: [f64; 3] = [0.96, 0.62, 0.11];

/// A shape of the page, in its part's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A box of these full dimensions.
    Box([f64; 3]),
    /// A ball of this radius.
    Sphere(f64),
    /// A cylinder along z: radius and length.
    Cylinder(f64, f64),
    /// A capsule along z: radius and the length between its hemispheres' centres.
    Capsule(f64, f64),
    /// A triangle mesh (already scaled).
    Mesh(TriMesh),
}

/// One piece of a robot's drawing.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The body it moves with: 0 the base, k the frame after joint k's motion.
    pub body: usize,
    /// Its link's name.
    pub link: String,
    /// Its frame in its body's frame.
    pub pose: Iso,
    /// Its shape.
    pub geometry: Geometry,
    /// Its colour (sRGB, 0–1).
    pub color: [f64; 3],
}

/// A robot's parts and what could not be drawn as asked.
#[derive(Clone, Debug, Default)]
pub struct Parts {
    /// The parts.
    pub parts: Vec<Part>,
    /// Warnings: meshes drawn as boxes, links with nothing to draw.
    pub warnings: Vec<String>,
    /// What the parts were made from: `visual`, `collision` or `joints`.
    pub source: &'static str,
    /// The mesh files read (inputs a page written from them may not replace).
    pub files: Vec<std::path::PathBuf>,
}

/// A URDF's visual elements by link: (origin, shape, colour).
type Visuals = HashMap<String, Vec<(LinkGeometry, Option<[f64; 3]>)>>;

/// The visual elements of a URDF, with their colours (a material's own colour,
/// or the robot's material of that name).
fn visuals(robot: &urdf_rs::Robot) -> Visuals {
    let named: HashMap<&str, [f64; 3]> = robot
        .materials
        .iter()
        .filter_map(|m| Some((m.name.as_str(), rgb(m.color.as_ref()?))))
        .collect();
    let mut out = Visuals::new();
    for link in &robot.links {
        let list = link
            .visual
            .iter()
            .map(|v| {
                let color = v.material.as_ref().and_then(|m| {
                    m.color
                        .as_ref()
                        .map(rgb)
                        .or_else(|| named.get(m.name.as_str()).copied())
                });
                (
                    crate::robot::urdf_element(&v.origin, &v.geometry, true),
                    color,
                )
            })
            .collect();
        out.insert(link.name.clone(), list);
    }
    out
}

/// The links of a URDF that are not on `chain` (above its base, or beside it
/// off a link above its base), rigid on the base: each where it is with every
/// joint at 0, its collision geometry with it.
fn links_off_chain(robot: &urdf_rs::Robot, chain: &Chain) -> Vec<LinkFrame> {
    let by_child: HashMap<&str, &urdf_rs::Joint> = robot
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), j))
        .collect();
    // A link's pose in the tree's root, through its parent joints at 0.
    let in_root = |name: &str| -> Option<Iso> {
        let mut t = Iso::IDENTITY;
        let mut at = name;
        for _ in 0..=robot.links.len() {
            let Some(j) = by_child.get(at) else {
                return Some(t);
            };
            let o = Iso::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
            t = o.mul(&t);
            at = j.parent.link.as_str();
        }
        None // a loop
    };
    let Some(base) = chain.links.first().and_then(|b| in_root(&b.name)) else {
        return Vec::new();
    };
    let from_base = base.inverse();
    robot
        .links
        .iter()
        .filter(|l| chain.links.iter().all(|c| c.name != l.name))
        .filter_map(|l| {
            let offset = from_base.mul(&in_root(&l.name)?);
            let finite = offset
                .t
                .iter()
                .chain(offset.r.iter().flatten())
                .all(|v| v.is_finite());
            finite.then(|| LinkFrame {
                name: l.name.clone(),
                joint: 0,
                offset,
                geometry: l
                    .collision
                    .iter()
                    .map(|c| crate::robot::urdf_element(&c.origin, &c.geometry, false))
                    .collect(),
                hang: Vec::new(),
                anchor: Iso::IDENTITY,
            })
        })
        .collect()
}

fn rgb(c: &urdf_rs::Color) -> [f64; 3] {
    let v = c.rgba.0;
    [v[0], v[1], v[2]].map(|x| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.5
        }
    })
}

/// The parts of `chain`: from the URDF text `urdf` (its visual elements; a link's
/// collision geometry where it has none) with meshes found through `paths`, or,
/// without a URDF, capsules along the chain. Meshes keep at most `budget`
/// triangles in all (shared by size).
pub fn robot_parts(chain: &Chain, urdf: Option<&str>, paths: &MeshPaths, budget: usize) -> Parts {
    let Some(robot) = urdf.and_then(|t| urdf_rs::read_from_string(t).ok()) else {
        return Parts {
            parts: capsules(chain),
            warnings: Vec::new(),
            source: "joints",
            files: Vec::new(),
        };
    };
    let vis = visuals(&robot);
    let mut out = Parts {
        source: "visual",
        ..Parts::default()
    };
    let mut meshes: Vec<(usize, TriMesh)> = Vec::new();
    let off = links_off_chain(&robot, chain);
    for l in chain.links.iter().chain(&off) {
        let own = vis.get(&l.name).filter(|v| !v.is_empty());
        let list: Vec<(LinkGeometry, Option<[f64; 3]>)> = match own {
            Some(v) => v.clone(),
            None => l.geometry.iter().map(|g| (g.clone(), None)).collect(),
        };
        if own.is_none() && !list.is_empty() {
            out.source = if out.parts.is_empty() {
                "collision"
            } else {
                out.source
            };
        }
        for (g, color) in list {
            let pose = l.offset.mul(&Iso::from_xyz_rpy(g.origin.0, g.origin.1));
            let shapes = match shape(&g.shape, paths, &mut out.files) {
                Ok(s) => s,
                Err(why) => {
                    let stand_in = stand_in(chain, l);
                    out.warnings.push(format!(
                        "link `{}`: {why}; drawn as a box {}",
                        l.name, stand_in.1
                    ));
                    vec![(Geometry::Box(stand_in.0), None)]
                }
            };
            for (geometry, own) in shapes {
                let geometry = match geometry {
                    Geometry::Mesh(m) => {
                        meshes.push((out.parts.len(), m));
                        Geometry::Box([0.0; 3])
                    }
                    s => s,
                };
                out.parts.push(Part {
                    body: l.joint,
                    link: l.name.clone(),
                    pose,
                    geometry,
                    // A mesh's own colours (COLLADA's materials), else the URDF's.
                    color: own.or(color).unwrap_or(ROBOT_COLOR),
                });
            }
        }
    }
    let total: usize = meshes.iter().map(|(_, m)| m.triangles.len()).sum();
    for (k, m) in meshes {
        let share = (budget as f64 * m.triangles.len() as f64 / total.max(1) as f64) as usize;
        out.parts[k].geometry = Geometry::Mesh(decimate(m, share.max(12)));
    }
    if out.parts.is_empty() {
        out.warnings
            .push("the URDF has no visual or collision geometry: links drawn as capsules".into());
        out.parts = capsules(chain);
        out.source = "joints";
    }
    out
}

/// Shapes, each with its own colour if it has one.
type Pieces = Vec<(Geometry, Option<[f64; 3]>)>;

/// A URDF shape as a page's shapes (a mesh in one piece a colour of its own,
/// where its file gives colours); an error says why a mesh cannot be read.
fn shape(
    s: &GeometryShape,
    paths: &MeshPaths,
    files: &mut Vec<std::path::PathBuf>,
) -> Result<Pieces, String> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let one = |g: Geometry| Ok(vec![(g, None)]);
    match *s {
        GeometryShape::Sphere { radius } if positive(radius) => one(Geometry::Sphere(radius)),
        GeometryShape::Box { size } if size.iter().all(|&v| positive(v)) => {
            one(Geometry::Box(size))
        }
        GeometryShape::Cylinder { radius, length } if positive(radius) && positive(length) => {
            one(Geometry::Cylinder(radius, length))
        }
        GeometryShape::Capsule { radius, length } if positive(radius) && length >= 0.0 => {
            one(Geometry::Capsule(radius, length))
        }
        GeometryShape::Mesh {
            ref filename,
            scale,
        } => {
            mesh::check_scale(scale)?;
            let path = paths.resolve(filename)?;
            files.push(path.clone());
            let (whole, bytes) = mesh::read(&path)?;
            let pieces = coloured(&bytes, &path).unwrap_or_else(|| vec![(whole, None)]);
            Ok(pieces
                .into_iter()
                .map(|(m, c)| (Geometry::Mesh(m.placed(scale, &Iso::IDENTITY)), c))
                .collect())
        }
        _ => Err(format!("{s:?}: not a positive size")),
    }
}

/// A mesh file's pieces by colour, when its pieces have diffuse colours of their
/// own (COLLADA's and OBJ's materials, by [`mesh::pieces`]): `None` when one has
/// none, or a piece is not a clean mesh (the whole mesh, read and checked by
/// [`mesh::read`], is drawn then).
fn coloured(bytes: &[u8], path: &Path) -> Option<Vec<(TriMesh, Option<[f64; 3]>)>> {
    let pieces = mesh::pieces(bytes, path).ok()?;
    if pieces.is_empty() {
        return None;
    }
    let mut by: Vec<([u8; 3], TriMesh)> = Vec::new();
    for p in pieces {
        let c = p.color?;
        let key = c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
        let k = match by.iter().position(|(k, _)| *k == key) {
            Some(k) => k,
            None => {
                by.push((key, TriMesh::default()));
                by.len() - 1
            }
        };
        let t = &mut by[k].1;
        let base = t.vertices.len() as u32;
        t.vertices.extend(p.mesh.vertices);
        for f in p.mesh.triangles {
            if f[0] != f[1] && f[1] != f[2] && f[0] != f[2] {
                t.triangles.push(f.map(|i| base + i));
            }
        }
    }
    by.retain(|(_, m)| !m.triangles.is_empty());
    (!by.is_empty()).then(|| {
        by.into_iter()
            .map(|(k, m)| (m, Some(k.map(|v| f64::from(v) / 255.0))))
            .collect()
    })
}

/// The box a link is drawn as when its mesh cannot be read: the bounding box of
/// its collision primitives, else of its own origin and the origins of the joints
/// next on the chain (at least 4 cm a side); and which of them it is.
fn stand_in(chain: &Chain, l: &LinkFrame) -> ([f64; 3], &'static str) {
    let mut pts: Vec<[f64; 3]> = Vec::new();
    for g in &l.geometry {
        let r = match g.shape {
            GeometryShape::Sphere { radius } => [radius; 3],
            GeometryShape::Box { size } => size.map(|v| v / 2.0),
            GeometryShape::Cylinder { radius, length } => [radius, radius, length / 2.0],
            GeometryShape::Capsule { radius, length } => [radius, radius, length / 2.0 + radius],
            GeometryShape::Mesh { .. } => continue,
        };
        let at = Iso::from_xyz_rpy(g.origin.0, g.origin.1);
        for i in 0..8 {
            let c = [0, 1, 2].map(|a| if i >> a & 1 == 1 { r[a] } else { -r[a] });
            pts.push(at.point(c));
        }
    }
    let what = if pts.iter().all(|p| p.iter().all(|v| v.is_finite())) && !pts.is_empty() {
        "(the bounds of its collision primitives)"
    } else {
        pts.clear();
        // The next joint's origin, in the link's frame.
        let next = chain.fixed.get(l.joint).map(|f| f.t).unwrap_or([0.0; 3]);
        let into = l.offset.inverse();
        pts.push([0.0; 3]);
        pts.push(into.point(next));
        "(its origin to the next joint)"
    };
    let mut size = [0.0; 3];
    for a in 0..3 {
        let lo = pts.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(|p| p[a]).fold(f64::NEG_INFINITY, f64::max);
        size[a] = (hi - lo).max(0.04);
    }
    (size, what)
}

/// A DH robot's links: a capsule from each joint's origin to the next one's (and
/// to the tool), on the body between them; a ball at the base.
fn capsules(chain: &Chain) -> Vec<Part> {
    let (_, tip) = chain.reach();
    let radius = (0.035 * tip).clamp(0.005, 0.2);
    let mut parts = vec![Part {
        body: 0,
        link: chain
            .links
            .first()
            .map_or("base".into(), |l| l.name.clone()),
        pose: Iso::IDENTITY,
        geometry: Geometry::Cylinder(radius * 2.0, radius),
        color: [0.35, 0.35, 0.38],
    }];
    for (k, f) in chain.fixed.iter().enumerate() {
        let len = f.t.iter().map(|v| v * v).sum::<f64>().sqrt();
        if len < 1e-9 {
            continue;
        }
        let link = chain
            .links
            .iter()
            .find(|l| l.joint == k)
            .map_or(format!("link{k}"), |l| l.name.clone());
        parts.push(Part {
            body: k,
            link,
            pose: segment(f.t),
            geometry: Geometry::Capsule(radius, len),
            color: ROBOT_COLOR,
        });
    }
    parts
}

/// The frame whose z axis runs from the origin to `t`, centred between them.
pub(crate) fn segment(t: [f64; 3]) -> Iso {
    let d = glam::DVec3::from_array(t);
    let q = glam::DQuat::from_rotation_arc(glam::DVec3::Z, d.normalize());
    let mut iso = Iso::from_quat(q.w, q.x, q.y, q.z);
    iso.t = (d * 0.5).to_array();
    iso
}

/// The mesh with at most `budget` triangles, by vertex clustering: vertices in one
/// cell of a grid become one (their mean), triangles that collapse are dropped.
/// The cell starts at 1/1024 of the mesh's largest side and doubles until the
/// budget is met.
pub fn decimate(mut m: TriMesh, budget: usize) -> TriMesh {
    if m.triangles.len() <= budget {
        return m;
    }
    let (lo, hi) = bounds(&m.vertices);
    let side = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max).max(1e-9);
    let mut cell = side / 1024.0;
    loop {
        let c = cluster(&m, lo, cell);
        if c.triangles.len() <= budget || cell > side {
            m = c;
            break;
        }
        cell *= 2.0;
    }
    m
}

fn cluster(m: &TriMesh, lo: [f64; 3], cell: f64) -> TriMesh {
    let mut id: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sum: Vec<([f64; 3], f64)> = Vec::new();
    let map: Vec<u32> = m
        .vertices
        .iter()
        .map(|v| {
            let key = [0, 1, 2].map(|a| ((v[a] - lo[a]) / cell).floor() as i64);
            let next = sum.len() as u32;
            let k = *id.entry(key).or_insert(next);
            if k == next {
                sum.push(([0.0; 3], 0.0));
            }
            let s = &mut sum[k as usize];
            for a in 0..3 {
                s.0[a] += v[a];
            }
            s.1 += 1.0;
            k
        })
        .collect();
    let mut seen = std::collections::HashSet::new();
    let triangles = m
        .triangles
        .iter()
        .map(|t| t.map(|i| map[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .filter(|t| {
            // One triangle per set of corners, whichever way round.
            let mut k = *t;
            k.sort_unstable();
            seen.insert(k)
        })
        .collect();
    TriMesh {
        vertices: sum.iter().map(|(s, n)| s.map(|v| v / n)).collect(),
        triangles,
    }
}

/// The smallest and largest coordinates of `v`.
pub use crate::collision::fit::bounds_of as bounds;

/// Reads the URDF the chain came from, when its source is a URDF file.
pub fn urdf_of(chain: &Chain) -> Option<String> {
    let p = Path::new(&chain.source);
    let is_urdf = p
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf") || e.eq_ignore_ascii_case("xml"));
    if !is_urdf || !p.is_file() {
        return None;
    }
    std::fs::read_to_string(p).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_meets_its_budget_and_keeps_the_bounds() {
        // A sphere-like mesh of many small triangles: a fine latitude-longitude grid.
        let (nu, nv) = (200usize, 100usize);
        let mut m = TriMesh::default();
        for j in 0..=nv {
            for i in 0..nu {
                let (th, ph) = (
                    std::f64::consts::PI * j as f64 / nv as f64,
                    std::f64::consts::TAU * i as f64 / nu as f64,
                );
                m.vertices
                    .push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
            }
        }
        for j in 0..nv {
            for i in 0..nu {
                let a = (j * nu + i) as u32;
                let b = (j * nu + (i + 1) % nu) as u32;
                let (c, d) = (a + nu as u32, b + nu as u32);
                m.triangles.push([a, b, d]);
                m.triangles.push([a, d, c]);
            }
        }
        let before = m.triangles.len();
        let d = decimate(m, 2000);
        assert!(
            d.triangles.len() <= 2000 && d.triangles.len() > 200,
            "{before} → {}",
            d.triangles.len()
        );
        let (lo, hi) = bounds(&d.vertices);
        for a in 0..3 {
            assert!(lo[a] < -0.9 && hi[a] > 0.9, "axis {a}: {lo:?} {hi:?}");
        }
        assert!(d.vertices.iter().all(|v| {
            let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            r > 0.85 && r < 1.0 + 1e-9
        }));
    }

    #[test]
    fn a_dh_robot_is_drawn_as_capsules_that_join_its_joints() {
        let r = crate::Robot::builtin("ur5").unwrap();
        let c = r.chain();
        let p = robot_parts(c, None, &MeshPaths::default(), 1000);
        assert_eq!(p.source, "joints");
        // Each capsule's ends are the origins of consecutive joints at any q.
        let q = [0.3, -1.0, 1.2, 0.4, -0.5, 0.9];
        let (after, before) = c.joint_frames(&q);
        let body = |k: usize| if k == 0 { Iso::IDENTITY } else { after[k - 1] };
        for part in &p.parts[1..] {
            let Geometry::Capsule(_, len) = part.geometry else {
                panic!()
            };
            let f = body(part.body).mul(&part.pose);
            let end = f.point([0.0, 0.0, len / 2.0]);
            let want = if part.body < before.len() {
                before[part.body].t
            } else {
                c.fk(&q).t
            };
            let gap: f64 = (0..3)
                .map(|a| (end[a] - want[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(gap < 1e-9, "body {}: {gap}", part.body);
        }
    }
}
