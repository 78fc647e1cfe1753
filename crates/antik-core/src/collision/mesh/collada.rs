//! A COLLADA (`.dae`) reader over roxmltree: the triangles of every geometry at
//! every node that instances it, in metres.
//!
//! - **Scene.** The visual scene that `<scene>` names (else the first one) is
//!   walked from its root nodes. Each `<instance_geometry>` (and the geometry under
//!   an `<instance_controller>`'s skin, at its bind shape) is placed at its own
//!   node's transform: a geometry instanced by two nodes is there twice, and a
//!   geometry that no node instances is not there at all.
//! - **Transforms.** A node's transform is the product of its `<matrix>`,
//!   `<translate>`, `<rotate>`, `<scale>` and `<lookat>` elements in document order,
//!   and a node's world transform is its parent's times its own (parent · child).
//!   `<instance_node>` places a library node there (at most 32 deep).
//! - **Units.** `<asset><unit meter>` scales everything, geometry and node
//!   translations alike. `<up_axis>` is not applied (as RViz and MoveIt do not).
//! - **Refusals.** A count larger than the data that follow it, an index past its
//!   source, a unit that is not a positive number, a matrix with a perspective row,
//!   a transform that is singular or not finite, more than [`MAX_TRIANGLES`]
//!   triangles in all: errors in words, before anything of that size is allocated.
//!
//! A mirroring transform (negative determinant) keeps the triangles' outward
//! orientation by reversing their order.

use super::{MAX_TRIANGLES, Piece, TriMesh};
use glam::{DMat4, DVec3};
use roxmltree::{Document, Node, ParsingOptions};
use std::collections::HashMap;
use std::rc::Rc;

/// The deepest chain of `<instance_node>` followed (a cycle ends there).
const MAX_DEPTH: usize = 32;

/// The most XML nodes a file may have.
const MAX_NODES: u32 = 50_000_000;

/// A geometry's primitives: positions, triangles into them, and the material
/// symbol of each primitive element.
struct Geometry {
    positions: Vec<[f64; 3]>,
    prims: Vec<(Option<String>, Vec<[u32; 3]>)>,
}

/// The document's elements by `id`, its unit, and its geometries as read so far.
struct Reader<'a, 'i> {
    ids: HashMap<&'a str, Node<'a, 'i>>,
    unit: f64,
    geometries: HashMap<&'a str, Rc<Geometry>>,
    pieces: Vec<Piece>,
    triangles: usize,
}

/// Reads a COLLADA file's bytes into its placed pieces, one a primitive element at
/// a node (see the module's notes).
pub fn read(bytes: &[u8]) -> Result<Vec<Piece>, String> {
    let text = std::str::from_utf8(bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes))
        .map_err(|e| format!("not UTF-8 text ({e})"))?;
    let opts = ParsingOptions {
        allow_dtd: false,
        nodes_limit: MAX_NODES,
    };
    let doc = Document::parse_with_options(text, opts)
        .map_err(|e| format!("not XML: {}", crate::text::clip(&e.to_string(), 200)))?;
    let root = doc.root_element();
    if root.tag_name().name() != "COLLADA" {
        return Err(format!(
            "not COLLADA (its root element is <{}>)",
            crate::text::clip(root.tag_name().name(), 60)
        ));
    }
    let mut r = Reader {
        ids: HashMap::new(),
        unit: unit(root)?,
        geometries: HashMap::new(),
        pieces: Vec::new(),
        triangles: 0,
    };
    for n in root.descendants().filter(Node::is_element) {
        if let Some(id) = n.attribute("id") {
            r.ids.entry(id).or_insert(n);
        }
    }
    let scene = visual_scene(&r, root)?;
    let top = DMat4::from_scale(DVec3::splat(r.unit));
    for n in children(scene, "node") {
        r.node(n, top, 0)?;
    }
    Ok(r.pieces)
}

/// The root `<asset>`'s `<unit meter>`, 1 without one.
fn unit(root: Node) -> Result<f64, String> {
    let Some(u) = child(root, "asset").and_then(|a| child(a, "unit")) else {
        return Ok(1.0);
    };
    let Some(m) = u.attribute("meter") else {
        return Ok(1.0);
    };
    match m.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "<unit meter=\"{}\">: the unit must be a positive number of metres",
            crate::text::clip(m, 40)
        )),
    }
}

/// The visual scene `<scene>` instances, else the first one.
fn visual_scene<'a, 'i>(r: &Reader<'a, 'i>, root: Node<'a, 'i>) -> Result<Node<'a, 'i>, String> {
    let named = child(root, "scene")
        .and_then(|s| child(s, "instance_visual_scene"))
        .and_then(|i| i.attribute("url"));
    if let Some(url) = named {
        return r.target(url, "visual_scene");
    }
    root.descendants()
        .find(|n| n.has_tag_name("visual_scene"))
        .ok_or_else(|| "no <visual_scene>: no node places the file's geometry".to_string())
}

impl<'a, 'i> Reader<'a, 'i> {
    /// The element `url` (`#id`) names, which must be a `<tag>`.
    fn target(&self, url: &str, tag: &str) -> Result<Node<'a, 'i>, String> {
        let id = url.strip_prefix('#').unwrap_or(url);
        match self.ids.get(id) {
            Some(n) if n.tag_name().name() == tag => Ok(*n),
            Some(n) => Err(format!(
                "`{}` names a <{}>, not a <{tag}>",
                crate::text::clip(url, 80),
                n.tag_name().name()
            )),
            None => Err(format!(
                "`{}`: no <{tag}> has that id",
                crate::text::clip(url, 80)
            )),
        }
    }

    /// Places node `n` (and what it holds) under the parent transform `parent`.
    fn node(&mut self, n: Node<'a, 'i>, parent: DMat4, depth: usize) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!(
                "nodes nested more than {MAX_DEPTH} deep (an <instance_node> cycle?)"
            ));
        }
        let name = n.attribute("id").or(n.attribute("name")).unwrap_or("");
        let at = parent * local(n).map_err(|e| format!("node `{}`: {e}", clip(name)))?;
        let det = at.determinant();
        if !at.is_finite() || det.abs() < 1e-300 {
            return Err(format!(
                "node `{}`: its transform is singular or not finite",
                clip(name)
            ));
        }
        for c in n.children().filter(Node::is_element) {
            match c.tag_name().name() {
                "node" => self.node(c, at, depth + 1)?,
                "instance_node" => {
                    let url = c.attribute("url").unwrap_or("");
                    let t = self.target(url, "node")?;
                    self.node(t, at, depth + 1)?;
                }
                "instance_geometry" => {
                    let url = c.attribute("url").unwrap_or("");
                    let g = self.target(url, "geometry")?;
                    self.place(g, c, at)?;
                }
                "instance_controller" => {
                    let url = c.attribute("url").unwrap_or("");
                    let ctrl = self.target(url, "controller")?;
                    if let Some(skin) = child(ctrl, "skin") {
                        let g = self.target(skin.attribute("source").unwrap_or(""), "geometry")?;
                        let bind = match child(skin, "bind_shape_matrix") {
                            Some(m) => matrix(m)?,
                            None => DMat4::IDENTITY,
                        };
                        self.place(g, c, at * bind)?;
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The geometry `g` placed at `at` by the instance element `inst` (whose
    /// `<bind_material>` gives its materials).
    fn place(&mut self, g: Node<'a, 'i>, inst: Node<'a, 'i>, at: DMat4) -> Result<(), String> {
        let id = g.attribute("id").unwrap_or("");
        let geom = match self.geometries.get(id) {
            Some(geom) => geom.clone(),
            None => {
                let geom = Rc::new(
                    geometry(self, g).map_err(|e| format!("geometry `{}`: {e}", clip(id)))?,
                );
                self.geometries.insert(id, geom.clone());
                geom
            }
        };
        let more: usize = geom.prims.iter().map(|p| p.1.len()).sum();
        self.triangles = self.triangles.saturating_add(more);
        if self.triangles > MAX_TRIANGLES {
            return Err(format!("more than {MAX_TRIANGLES} triangles"));
        }
        let mirror = at.determinant() < 0.0;
        for (symbol, tris) in &geom.prims {
            let color = symbol.as_deref().and_then(|s| self.color(inst, s));
            let mut index = vec![u32::MAX; geom.positions.len()];
            let mut mesh = TriMesh::default();
            for t in tris {
                let mut out = [0u32; 3];
                for (k, &i) in t.iter().enumerate() {
                    if index[i as usize] == u32::MAX {
                        index[i as usize] = mesh.vertices.len() as u32;
                        let p = at.transform_point3(DVec3::from_array(geom.positions[i as usize]));
                        mesh.vertices.push(p.to_array());
                    }
                    out[k] = index[i as usize];
                }
                if mirror {
                    out.swap(1, 2);
                }
                mesh.triangles.push(out);
            }
            if !mesh.triangles.is_empty() {
                self.pieces.push(Piece { mesh, color });
            }
        }
        Ok(())
    }

    /// The diffuse colour of the material that the instance `inst` binds to
    /// `symbol` (or, without a binding, the material whose id is `symbol`).
    fn color(&self, inst: Node<'a, 'i>, symbol: &str) -> Option<[f64; 3]> {
        let bound = inst
            .descendants()
            .filter(|n| n.has_tag_name("instance_material"))
            .find(|n| n.attribute("symbol") == Some(symbol))
            .and_then(|n| n.attribute("target"));
        let material = self.target(bound.unwrap_or(symbol), "material").ok()?;
        let effect = child(material, "instance_effect")?.attribute("url")?;
        let effect = self.target(effect, "effect").ok()?;
        let technique = effect.descendants().find(|n| {
            matches!(
                n.tag_name().name(),
                "phong" | "lambert" | "blinn" | "constant"
            )
        })?;
        let slot = if technique.has_tag_name("constant") {
            "emission"
        } else {
            "diffuse"
        };
        let c = numbers(child(child(technique, slot)?, "color")?).ok()?;
        (c.len() >= 3 && c[..3].iter().all(|v| v.is_finite()))
            .then(|| [c[0], c[1], c[2]].map(|v| v.clamp(0.0, 1.0)))
    }
}

/// A node's own transform: its transform elements multiplied in document order.
fn local(n: Node) -> Result<DMat4, String> {
    let mut m = DMat4::IDENTITY;
    for c in n.children().filter(Node::is_element) {
        let v = || numbers(c);
        let step = match c.tag_name().name() {
            "matrix" => matrix(c)?,
            "translate" => DMat4::from_translation(vec3(&v()?, "translate")?),
            "scale" => DMat4::from_scale(vec3(&v()?, "scale")?),
            "rotate" => {
                let r = v()?;
                if r.len() != 4 {
                    return Err(format!("<rotate> holds {} numbers, not 4", r.len()));
                }
                let axis = DVec3::new(r[0], r[1], r[2]);
                if !axis.is_finite() || axis.length() <= 1e-12 || !r[3].is_finite() {
                    return Err("<rotate> needs a nonzero axis and a finite angle".into());
                }
                DMat4::from_axis_angle(axis.normalize(), r[3].to_radians())
            }
            "lookat" => {
                let l = v()?;
                if l.len() != 9 {
                    return Err(format!("<lookat> holds {} numbers, not 9", l.len()));
                }
                // A frame at the eye whose −z looks at the interest point, y up.
                let at = |k: usize| DVec3::new(l[k], l[k + 1], l[k + 2]);
                let z = (at(0) - at(3)).normalize();
                let x = at(6).cross(z).normalize();
                DMat4::from_cols(
                    x.extend(0.0),
                    z.cross(x).extend(0.0),
                    z.extend(0.0),
                    at(0).extend(1.0),
                )
            }
            "skew" => return Err("<skew> transforms are not read".into()),
            _ => continue,
        };
        m *= step;
    }
    Ok(m)
}

/// A `<matrix>` (16 numbers, row by row), refused with a perspective row.
fn matrix(c: Node) -> Result<DMat4, String> {
    let v = numbers(c)?;
    if v.len() != 16 {
        return Err(format!(
            "<{}> holds {} numbers, not 16",
            c.tag_name().name(),
            v.len()
        ));
    }
    let last = [v[12], v[13], v[14], v[15]];
    if last
        .iter()
        .zip([0.0, 0.0, 0.0, 1.0])
        .any(|(a, b)| (a - b).abs() > 1e-9)
    {
        return Err(format!(
            "<{}> has the last row {} {} {} {}, not 0 0 0 1 (a perspective transform)",
            c.tag_name().name(),
            last[0],
            last[1],
            last[2],
            last[3]
        ));
    }
    let a: [f64; 16] = v.try_into().expect("16 numbers");
    Ok(DMat4::from_cols_array(&a).transpose())
}

fn vec3(v: &[f64], what: &str) -> Result<DVec3, String> {
    match v {
        [x, y, z] => Ok(DVec3::new(*x, *y, *z)),
        _ => Err(format!("<{what}> holds {} numbers, not 3", v.len())),
    }
}

/// A `<geometry>`'s `<mesh>`: its positions and its triangles (polygons cut into
/// fans; lines and points skipped; a geometry that is not a mesh has none).
fn geometry<'a, 'i>(r: &Reader<'a, 'i>, g: Node<'a, 'i>) -> Result<Geometry, String> {
    let mut out = Geometry {
        positions: Vec::new(),
        prims: Vec::new(),
    };
    let Some(mesh) = child(g, "mesh") else {
        return Ok(out);
    };
    // Positions by the source they come from (one a geometry, in practice).
    let mut sources: HashMap<&str, (u32, usize)> = HashMap::new();
    for prim in mesh.children().filter(Node::is_element) {
        let tag = prim.tag_name().name();
        if !matches!(
            tag,
            "triangles" | "polylist" | "polygons" | "trifans" | "tristrips"
        ) {
            continue;
        }
        let (src, offset, stride) = vertex_input(r, prim)?;
        let (base, len) = match sources.get(src.attribute("id").unwrap_or("")) {
            Some(&b) => b,
            None => {
                let p = positions(r, src)?;
                let b = (out.positions.len() as u32, p.len());
                out.positions.extend(p);
                sources.insert(src.attribute("id").unwrap_or(""), b);
                b
            }
        };
        let tris = primitive(prim, offset, stride, len).map_err(|e| format!("<{tag}>: {e}"))?;
        let tris = tris.into_iter().map(|t| t.map(|i| base + i)).collect();
        out.prims
            .push((prim.attribute("material").map(str::to_string), tris));
    }
    Ok(out)
}

/// A primitive's position source, the offset of its vertex index in each vertex
/// of `<p>`, and the stride of `<p>`.
fn vertex_input<'a, 'i>(
    r: &Reader<'a, 'i>,
    prim: Node<'a, 'i>,
) -> Result<(Node<'a, 'i>, usize, usize), String> {
    let mut stride = 1usize;
    let mut found = None;
    for i in children(prim, "input") {
        let offset: usize = match i.attribute("offset") {
            Some(o) => o
                .trim()
                .parse()
                .ok()
                .filter(|&o: &usize| o < 64)
                .ok_or_else(|| format!("<input offset=\"{}\">: not an offset", clip(o)))?,
            None => 0,
        };
        stride = stride.max(offset + 1);
        let url = i.attribute("source").unwrap_or("");
        match i.attribute("semantic") {
            Some("VERTEX") => {
                let v = r.target(url, "vertices")?;
                let pos = children(v, "input")
                    .find(|p| p.attribute("semantic") == Some("POSITION"))
                    .ok_or("<vertices> has no POSITION input")?;
                found = Some((
                    r.target(pos.attribute("source").unwrap_or(""), "source")?,
                    offset,
                ));
            }
            Some("POSITION") if found.is_none() => {
                found = Some((r.target(url, "source")?, offset));
            }
            _ => {}
        }
    }
    let (src, offset) =
        found.ok_or_else(|| format!("<{}> has no VERTEX input", prim.tag_name().name()))?;
    Ok((src, offset, stride))
}

/// A `<source>`'s points: its `<float_array>` read through its accessor (the
/// first three values of each point).
fn positions(r: &Reader, src: Node) -> Result<Vec<[f64; 3]>, String> {
    let id = src.attribute("id").unwrap_or("");
    let err = |e: String| format!("source `{}`: {e}", clip(id));
    let acc = child(src, "technique_common")
        .and_then(|t| child(t, "accessor"))
        .ok_or_else(|| err("no <accessor>".into()))?;
    let array = match acc.attribute("source") {
        Some(url) => r.target(url, "float_array")?,
        None => child(src, "float_array").ok_or_else(|| err("no <float_array>".into()))?,
    };
    let values = numbers(array).map_err(err)?;
    if let Some(c) = array.attribute("count") {
        let c: u64 = c
            .trim()
            .parse()
            .map_err(|_| err(format!("count `{}` is not a number", clip(c))))?;
        if c > values.len() as u64 {
            return Err(err(format!(
                "<float_array count=\"{c}\"> holds {} numbers",
                values.len()
            )));
        }
    }
    let attr = |name: &str, default: u64| -> Result<u64, String> {
        match acc.attribute(name) {
            Some(v) => v
                .trim()
                .parse()
                .map_err(|_| err(format!("accessor {name} `{}` is not a number", clip(v)))),
            None => Ok(default),
        }
    };
    let (count, stride, offset) = (attr("count", 0)?, attr("stride", 1)?, attr("offset", 0)?);
    if stride < 3 {
        return Err(err(format!(
            "accessor stride {stride}: a point needs 3 values"
        )));
    }
    count
        .checked_mul(stride)
        .and_then(|n| n.checked_add(offset))
        .filter(|&n| n <= values.len() as u64)
        .ok_or_else(|| {
            err(format!(
                "accessor count {count} × stride {stride} is more than its {} numbers",
                values.len()
            ))
        })?;
    let mut out = Vec::with_capacity(count as usize);
    for k in 0..count as usize {
        let at = offset as usize + k * stride as usize;
        let p = [values[at], values[at + 1], values[at + 2]];
        if p.iter().any(|v| !v.is_finite()) {
            return Err(err(format!("point {} is not finite", k + 1)));
        }
        out.push(p);
    }
    Ok(out)
}

/// How a primitive's `<p>` lists its vertices: `stride` indices a vertex, the
/// position's at `offset`, into a source of `len` points.
#[derive(Clone, Copy)]
struct Layout {
    offset: usize,
    stride: usize,
    len: usize,
}

impl Layout {
    /// The position index of vertex `k` of `p` (which holds it).
    fn vertex(self, p: &[u64], k: usize) -> Result<u32, String> {
        let i = p[k * self.stride + self.offset];
        if i >= self.len as u64 {
            return Err(format!(
                "index {i} is past its source's {} points",
                self.len
            ));
        }
        Ok(i as u32)
    }
}

fn too_many(n: u64, have: usize, what: &str) -> String {
    format!("count {n} is more than the {have} {what} its <p> holds")
}

/// The triangles of one primitive element (indices into its position source of
/// `len` points): every vertex of `<p>` is `stride` indices, its position's at
/// `offset`.
fn primitive(
    prim: Node,
    offset: usize,
    stride: usize,
    len: usize,
) -> Result<Vec<[u32; 3]>, String> {
    let count: Option<u64> = match prim.attribute("count") {
        Some(c) => Some(
            c.trim()
                .parse()
                .map_err(|_| format!("count `{}` is not a number", clip(c)))?,
        ),
        None => None,
    };
    let at = Layout {
        offset,
        stride,
        len,
    };
    let out = match prim.tag_name().name() {
        "triangles" => triangles(prim, count, at)?,
        "polylist" => polylist(prim, count, at)?,
        _ => lists(prim, count, at)?,
    };
    if out.len() > MAX_TRIANGLES {
        return Err(format!("more than {MAX_TRIANGLES} triangles"));
    }
    Ok(out)
}

/// A `<triangles>` element's triangles.
fn triangles(prim: Node, count: Option<u64>, at: Layout) -> Result<Vec<[u32; 3]>, String> {
    let p = indices(child(prim, "p"))?;
    let have = p.len() / (3 * at.stride);
    let n = count.unwrap_or(have as u64);
    if n > have as u64 {
        return Err(too_many(n, have, "triangles"));
    }
    let mut out = Vec::with_capacity(n as usize);
    for t in 0..n as usize {
        let ids = [
            at.vertex(&p, 3 * t)?,
            at.vertex(&p, 3 * t + 1)?,
            at.vertex(&p, 3 * t + 2)?,
        ];
        keep(ids, &mut out);
    }
    Ok(out)
}

/// A `<polylist>` element's polygons, each cut into a fan.
fn polylist(prim: Node, count: Option<u64>, at: Layout) -> Result<Vec<[u32; 3]>, String> {
    let p = indices(child(prim, "p"))?;
    let vcount = indices(child(prim, "vcount"))?;
    let n = count.unwrap_or(vcount.len() as u64);
    if n > vcount.len() as u64 {
        return Err(too_many(n, vcount.len(), "polygons"));
    }
    let vcount = &vcount[..n as usize];
    let total = vcount
        .iter()
        .try_fold(0u64, |a, &v| a.checked_add(v))
        .unwrap_or(u64::MAX);
    if total.saturating_mul(at.stride as u64) > p.len() as u64 {
        return Err(format!(
            "<vcount> asks for {total} vertices; its <p> holds {}",
            p.len() / at.stride
        ));
    }
    let (mut out, mut ids, mut from) = (Vec::new(), Vec::new(), 0usize);
    for &v in vcount {
        ids.clear();
        for k in 0..v as usize {
            ids.push(at.vertex(&p, from + k)?);
        }
        from += v as usize;
        fan(&ids, &mut out);
    }
    Ok(out)
}

/// A `<polygons>`, `<trifans>` or `<tristrips>` element: one `<p>` a polygon,
/// fan or strip (a polygon's holes, `<ph>`'s `<h>`, are filled).
fn lists(prim: Node, count: Option<u64>, at: Layout) -> Result<Vec<[u32; 3]>, String> {
    let strip = prim.has_tag_name("tristrips");
    let lists =
        prim.children()
            .filter(Node::is_element)
            .filter_map(|c| match c.tag_name().name() {
                "p" => Some(c),
                "ph" => child(c, "p"),
                _ => None,
            });
    let (mut out, mut polys) = (Vec::new(), 0u64);
    for pn in lists {
        let p = indices(Some(pn))?;
        let ids = (0..p.len() / at.stride)
            .map(|k| at.vertex(&p, k))
            .collect::<Result<Vec<u32>, String>>()?;
        if strip {
            for k in 0..ids.len().saturating_sub(2) {
                let t = if k % 2 == 0 {
                    [ids[k], ids[k + 1], ids[k + 2]]
                } else {
                    [ids[k + 1], ids[k], ids[k + 2]]
                };
                keep(t, &mut out);
            }
        } else {
            fan(&ids, &mut out);
        }
        polys += 1;
        if out.len() > MAX_TRIANGLES {
            return Err(format!("more than {MAX_TRIANGLES} triangles"));
        }
    }
    if let Some(n) = count.filter(|&n| n > polys) {
        return Err(too_many(n, polys as usize, "lists"));
    }
    Ok(out)
}

/// A polygon's fan of triangles from its first vertex (those that repeat a
/// vertex dropped).
fn fan(ids: &[u32], out: &mut Vec<[u32; 3]>) {
    for k in 1..ids.len().saturating_sub(1) {
        keep([ids[0], ids[k], ids[k + 1]], out);
    }
}

/// Keeps a triangle of three distinct vertices.
fn keep(t: [u32; 3], out: &mut Vec<[u32; 3]>) {
    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
        out.push(t);
    }
}

/// The whole text of an element (all its text children).
fn text_of<'a>(n: Node<'a, '_>) -> impl Iterator<Item = &'a str> {
    n.children()
        .filter(|c| c.is_text())
        .filter_map(|c| c.text())
}

/// An element's text as values of `T` (an error names the first that is not one,
/// as `what`).
fn values<T: std::str::FromStr>(n: Node, what: &str) -> Result<Vec<T>, String> {
    let mut out = Vec::new();
    for part in text_of(n) {
        for tok in part.split_ascii_whitespace() {
            out.push(tok.parse::<T>().map_err(|_| {
                format!("<{}>: `{}` is not {what}", n.tag_name().name(), clip(tok))
            })?);
        }
    }
    Ok(out)
}

/// An element's text as numbers.
fn numbers(n: Node) -> Result<Vec<f64>, String> {
    values(n, "a number")
}

/// An element's text as non-negative integers (none for a missing element).
fn indices(n: Option<Node>) -> Result<Vec<u64>, String> {
    n.map_or(Ok(Vec::new()), |n| values(n, "an index"))
}

fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

fn children<'a, 'i>(n: Node<'a, 'i>, tag: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(move |c| c.has_tag_name(tag))
}

fn clip(s: &str) -> String {
    crate::text::clip(s, 60)
}
