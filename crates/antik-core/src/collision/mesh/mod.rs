//! The mesh files of a URDF's geometry: where a name points (`package://`,
//! `file://`, a path beside the URDF), reading STL (binary and ASCII) and OBJ
//! through mesh-loader and COLLADA through [`collada`], and the checks a mesh must pass before spheres are
//! fitted to it (finite vertices, at least one triangle, a positive scale).
//!
//! COLLADA's `<unit meter>` and node transforms are applied; its `<up_axis>` is not,
//! as RViz and MoveIt do not (ROS meshes are in their link's frame whatever the tag
//! says).

pub mod collada;

use crate::math::Iso;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The largest mesh file read, bytes.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// The most triangles one mesh may have.
pub const MAX_TRIANGLES: usize = 4_000_000;

use crate::collision::shapes::MAX_EXTENT;

/// Where `package://NAME/…` names are looked up, and the folder relative names are
/// read from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshPaths {
    /// The URDF's folder: relative names are read from it, and a folder named as
    /// the package above it is the package's last resort.
    pub urdf_dir: Option<PathBuf>,
    /// `NAME=DIR` pairs, tried first, in order.
    pub packages: Vec<(String, PathBuf)>,
    /// Folders searched after [`MeshPaths::packages`], each a package or a folder of
    /// packages (the front door's are those of `ROS_PACKAGE_PATH`).
    pub search: Vec<PathBuf>,
}

impl MeshPaths {
    /// The file a URDF's mesh name points to, or why it points nowhere.
    pub fn resolve(&self, name: &str) -> Result<PathBuf, String> {
        if let Some(rest) = name.strip_prefix("package://") {
            return self.package(rest);
        }
        if let Some(rest) = name.strip_prefix("file://") {
            return Ok(PathBuf::from(rest));
        }
        if name.contains("://") {
            return Err(format!(
                "`{}`: only package://, file:// and paths are read",
                crate::text::clip(name, 200)
            ));
        }
        let p = Path::new(name);
        Ok(match (&self.urdf_dir, p.is_absolute()) {
            (Some(dir), false) => dir.join(p),
            _ => p.to_path_buf(),
        })
    }

    /// `NAME/REST` through the package pairs, the search folders, then a folder
    /// named NAME at or above the URDF's.
    fn package(&self, rest: &str) -> Result<PathBuf, String> {
        let (pkg, file) = rest.split_once('/').unwrap_or((rest, ""));
        if pkg.is_empty() || file.is_empty() {
            return Err(format!("`package://{rest}`: needs package://NAME/FILE"));
        }
        // The file stays inside its package: no `..`, no root, no drive.
        let inside = Path::new(file).components().all(|c| {
            matches!(
                c,
                std::path::Component::Normal(_) | std::path::Component::CurDir
            )
        });
        if !inside || pkg == ".." || pkg == "." || pkg.contains('\\') {
            return Err(format!(
                "`package://{}`: a package's file must lie inside it (no `..`, no absolute path)",
                crate::text::clip(rest, 200)
            ));
        }
        let hit = |root: PathBuf| -> Option<PathBuf> {
            let p = root.join(file);
            p.exists().then_some(p)
        };
        for (name, dir) in &self.packages {
            if name == pkg {
                return hit(dir.clone()).ok_or_else(|| {
                    format!(
                        "`package://{rest}`: no file `{file}` in `{}` (--package-path {pkg}=…)",
                        dir.display()
                    )
                });
            }
        }
        for dir in &self.search {
            let own = dir.file_name().is_some_and(|n| n == pkg);
            let found = if own { hit(dir.clone()) } else { None };
            if let Some(p) = found.or_else(|| hit(dir.join(pkg))) {
                return Ok(p);
            }
        }
        let mut up = self.urdf_dir.as_deref();
        while let Some(dir) = up {
            let own = dir.file_name().is_some_and(|n| n == pkg);
            let found = if own { hit(dir.to_path_buf()) } else { None };
            if let Some(p) = found.or_else(|| hit(dir.join(pkg))) {
                return Ok(p);
            }
            up = dir.parent();
        }
        Err(format!(
            "`package://{rest}`: package `{pkg}` not found; name its folder with \
             --package-path {pkg}=DIR (or ROS_PACKAGE_PATH)"
        ))
    }
}

/// A triangle mesh in metres: vertices (welded: equal positions are one vertex)
/// and triangles of vertex indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// The mesh with every vertex taken through `pose` after scaling by `scale`.
    pub fn placed(mut self, scale: [f64; 3], pose: &Iso) -> TriMesh {
        for v in &mut self.vertices {
            *v = pose.point([v[0] * scale[0], v[1] * scale[1], v[2] * scale[2]]);
        }
        self
    }

    /// Whether every edge has exactly two triangles, crossing it in opposite
    /// directions (a closed, consistently oriented surface: inside is defined).
    pub fn is_closed(&self) -> bool {
        let mut edges: HashMap<(u32, u32), i32> = HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a, b)).or_insert(0) += 1;
            }
        }
        !self.triangles.is_empty()
            && edges
                .iter()
                .all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1))
    }

    /// The mesh with its holes capped, when its only defect is a few small holes:
    /// the edges with no twin form simple loops, each closed by a fan of triangles
    /// whose area is at most 2 % of the mesh's in all; and how many loops were
    /// capped. `None` when the mesh cannot be closed so (an edge used twice in one
    /// direction, a vertex where two holes meet, or holes too large).
    pub fn capped(&self) -> Option<(TriMesh, usize)> {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        if edges.values().any(|&n| n > 1) {
            return None;
        }
        let mut next: HashMap<u32, u32> = HashMap::new();
        for &(a, b) in edges.keys() {
            if !edges.contains_key(&(b, a)) && next.insert(a, b).is_some() {
                return None;
            }
        }
        let mut mesh = self.clone();
        let mut loops = 0;
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        let mut used = std::collections::HashSet::new();
        for s in starts {
            if used.contains(&s) {
                continue;
            }
            let mut ring = vec![s];
            let mut v = s;
            loop {
                used.insert(v);
                v = *next.get(&v)?;
                if v == s {
                    break;
                }
                if used.contains(&v) || ring.len() > next.len() {
                    return None;
                }
                ring.push(v);
            }
            if ring.len() < 3 {
                return None;
            }
            for i in 1..ring.len() - 1 {
                mesh.triangles.push([ring[0], ring[i + 1], ring[i]]);
            }
            loops += 1;
        }
        let caps = TriMesh {
            vertices: Vec::new(),
            triangles: mesh.triangles[self.triangles.len()..].to_vec(),
        };
        let cap_area = TriMesh {
            vertices: mesh.vertices.clone(),
            ..caps
        }
        .area();
        (cap_area <= 0.02 * self.area() && mesh.is_closed()).then_some((mesh, loops))
    }

    /// The mesh's surface area.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                0.5 * norm(cross(sub(b, a), sub(c, a)))
            })
            .sum()
    }
}

/// Reads the mesh file at `path` (its kind by its extension, or its first bytes):
/// all its meshes as one, vertices welded, degenerate index triples dropped. An
/// error (in words, naming the file) when it cannot be read, is malformed, has a
/// vertex that is not finite, or has no triangle.
pub fn read(path: &Path) -> Result<(TriMesh, Vec<u8>), String> {
    use crate::file::ReadError;
    let shown = path.display();
    let bytes = crate::file::read_regular(path, MAX_MESH_BYTES).map_err(|e| match e {
        ReadError::NotRegular => format!("mesh `{shown}`: not a regular file"),
        ReadError::TooLarge(n) => format!(
            "mesh `{shown}`: {n} bytes, more than the {} MiB read",
            MAX_MESH_BYTES >> 20
        ),
        ReadError::Io(e) => format!("mesh `{shown}`: {e}"),
    })?;
    let mesh = parse(&bytes, path).map_err(|e| format!("mesh `{shown}`: {e}"))?;
    Ok((mesh, bytes))
}

/// The kinds of mesh file read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// STL, binary or ASCII.
    Stl,
    /// COLLADA (`.dae`).
    Collada,
    /// Wavefront OBJ.
    Obj,
}

impl Kind {
    /// The kind of a file: by its extension (any case), else by its first bytes
    /// (`solid` or an 84-byte header whose triangle count fits its size: STL; an
    /// XML `<COLLADA` element: COLLADA; `v `, `f `, `o `, `g ` or `#` lines: OBJ).
    pub fn of(path: &Path, bytes: &[u8]) -> Option<Kind> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("stl") => return Some(Kind::Stl),
            Some("dae") => return Some(Kind::Collada),
            Some("obj") => return Some(Kind::Obj),
            _ => {}
        }
        let head = &bytes[..bytes.len().min(1024)];
        let text = String::from_utf8_lossy(head);
        let t = text.trim_start_matches('\u{feff}').trim_start();
        if t.starts_with("solid") {
            return Some(Kind::Stl);
        }
        if (t.starts_with("<?xml") || t.starts_with('<')) && text.contains("<COLLADA") {
            return Some(Kind::Collada);
        }
        if bytes.len() >= 84 {
            let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
            if 84 + 50 * n == bytes.len() as u64 {
                return Some(Kind::Stl);
            }
        }
        let obj = t.lines().take(20).any(|l| {
            let l = l.trim_start();
            ["v ", "f ", "o ", "g ", "vn ", "vt ", "mtllib "]
                .iter()
                .any(|k| l.starts_with(k))
        });
        obj.then_some(Kind::Obj)
    }
}

/// The triangles of one part of a mesh file (a COLLADA primitive at one node, an
/// OBJ group or material, an STL file whole), and its material's diffuse colour
/// (red, green, blue in [0, 1]) when it has one.
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    /// The triangles (vertices in metres, not welded between pieces).
    pub mesh: TriMesh,
    /// The material's diffuse colour.
    pub color: Option<[f64; 3]>,
}

/// The largest OBJ material file read, bytes.
const MAX_MTL_BYTES: u64 = 16 << 20;

/// The pieces of a mesh file's bytes (`path` gives its kind, by [`Kind::of`], and
/// the folder of an OBJ's material file): COLLADA by [`collada`], STL and
/// OBJ through mesh-loader. Vertices are checked finite and faces to name vertices
/// they have; nothing else is checked here (see [`parse`]).
pub fn pieces(bytes: &[u8], path: &Path) -> Result<Vec<Piece>, String> {
    let kind = Kind::of(path, bytes).ok_or(
        "not a mesh file antik reads (STL, COLLADA .dae or OBJ, by its extension or its first bytes)",
    )?;
    if kind == Kind::Collada {
        return collada::read(bytes);
    }
    let loader = mesh_loader::Loader::default().merge_meshes(false);
    // A malformed file must be an error, never a panic of the reader.
    let scene = std::panic::catch_unwind(|| match kind {
        Kind::Stl => loader.load_stl_from_slice(bytes, path),
        _ => loader.load_obj_from_slice_with_reader(&unindented(bytes), path, material_file),
    })
    .map_err(|_| "malformed (the mesh reader failed on it)".to_string())?
    .map_err(|e| crate::text::clip(&e.to_string(), 300))?;
    let mut out = Vec::with_capacity(scene.meshes.len());
    // Colours only where every mesh has its material.
    let aligned = scene.materials.len() == scene.meshes.len();
    for (k, m) in scene.meshes.iter().enumerate() {
        let mut mesh = TriMesh::default();
        for (i, v) in m.vertices.iter().enumerate() {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(format!("vertex {} is not finite", i + 1));
            }
            mesh.vertices.push(v.map(f64::from));
        }
        for f in &m.faces {
            if f.iter().any(|&i| i as usize >= m.vertices.len()) {
                return Err("a face names a vertex it does not have".into());
            }
            mesh.triangles.push(*f);
        }
        let color = aligned
            .then(|| scene.materials.get(k))
            .flatten()
            .and_then(|mat| mat.color.diffuse)
            .filter(|c| c[..3].iter().all(|v| v.is_finite()))
            .map(|c| [c[0], c[1], c[2]].map(|v| f64::from(v).clamp(0.0, 1.0)));
        out.push(Piece { mesh, color });
    }
    Ok(out)
}

/// An OBJ's lines without their leading blanks (OBJ allows indented lines;
/// mesh-loader would skip them).
fn unindented(bytes: &[u8]) -> std::borrow::Cow<'_, [u8]> {
    let indented = |i: usize| matches!(bytes.get(i), Some(b' ' | b'\t'));
    let any = indented(0)
        || bytes
            .iter()
            .enumerate()
            .any(|(i, &b)| (b == b'\n' || b == b'\r') && indented(i + 1));
    if !any {
        return std::borrow::Cow::Borrowed(bytes);
    }
    let mut out = Vec::with_capacity(bytes.len());
    let mut start = true;
    for &b in bytes {
        if start && (b == b' ' || b == b'\t') {
            continue;
        }
        start = b == b'\n' || b == b'\r';
        out.push(b);
    }
    std::borrow::Cow::Owned(out)
}

/// An OBJ's material file: none when it is missing (the geometry is read without
/// colours), an error when it is not a regular file or larger than 16 MiB.
fn material_file(path: &Path) -> std::io::Result<Vec<u8>> {
    use crate::file::ReadError;
    match crate::file::read_regular(path, MAX_MTL_BYTES) {
        Ok(bytes) => Ok(bytes),
        Err(ReadError::Io(e)) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(ReadError::Io(e)) => Err(e),
        Err(_) => Err(std::io::Error::other(format!(
            "material file `{}`: not a regular file of at most {} MiB",
            path.display(),
            MAX_MTL_BYTES >> 20
        ))),
    }
}

/// [`read`] of bytes already read (`path` gives the kind and the folder of an OBJ's
/// material file): the pieces of [`pieces`] as one mesh.
pub fn parse(bytes: &[u8], path: &Path) -> Result<TriMesh, String> {
    let mut mesh = TriMesh::default();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    for p in pieces(bytes, path)? {
        let mut ids = Vec::with_capacity(p.mesh.vertices.len());
        for v in &p.mesh.vertices {
            // +0 and −0 are one position.
            let key = v.map(|x| (x + 0.0).to_bits());
            let next = mesh.vertices.len() as u32;
            let id = *index.entry(key).or_insert(next);
            if id == next {
                mesh.vertices.push(*v);
            }
            ids.push(id);
        }
        for f in &p.mesh.triangles {
            let t = f.map(|i| ids[i as usize]);
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                mesh.triangles.push(t);
            }
            if mesh.triangles.len() > MAX_TRIANGLES {
                return Err(format!("more than {MAX_TRIANGLES} triangles"));
            }
        }
    }
    if mesh.triangles.is_empty() {
        return Err("no triangle (an empty mesh)".into());
    }
    Ok(mesh)
}

/// The URDF `scale` checked: three finite positive numbers.
pub fn check_scale(scale: [f64; 3]) -> Result<(), String> {
    if scale
        .iter()
        .all(|s| s.is_finite() && *s > 0.0 && *s <= MAX_EXTENT)
    {
        Ok(())
    } else {
        Err(format!(
            "scale {} {} {}: each must be a positive number",
            crate::text::num(scale[0]),
            crate::text::num(scale[1]),
            crate::text::num(scale[2])
        ))
    }
}

/// Whether every vertex of a placed mesh lies within ±1e4 m.
pub fn within_extent(mesh: &TriMesh) -> bool {
    mesh.vertices
        .iter()
        .all(|v| v.iter().all(|x| x.abs() <= MAX_EXTENT))
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// A closed box mesh of these half sizes about the origin, outward triangles
/// (vertex `i` at ±h by the bits of `i`: x by bit 0, y by bit 1, z by bit 2).
pub fn box_mesh(h: [f64; 3]) -> TriMesh {
    let vertices = (0..8)
        .map(|i| {
            [
                if i & 1 == 1 { h[0] } else { -h[0] },
                if i & 2 == 2 { h[1] } else { -h[1] },
                if i & 4 == 4 { h[2] } else { -h[2] },
            ]
        })
        .collect();
    let triangles = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    TriMesh {
        vertices,
        triangles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0, 1]³ as ASCII STL, outward triangles.
    fn cube_stl_ascii() -> String {
        let m = box_mesh([0.5; 3]);
        let mut s = String::from("solid cube\n");
        for t in &m.triangles {
            s += "facet normal 0 0 0\nouter loop\n";
            for &i in t {
                let p = m.vertices[i as usize].map(|x| x + 0.5);
                s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
            }
            s += "endloop\nendfacet\n";
        }
        s + "endsolid cube\n"
    }

    #[test]
    fn an_ascii_stl_cube_is_welded_and_closed() {
        let m = parse(cube_stl_ascii().as_bytes(), Path::new("cube.stl")).unwrap();
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.triangles.len(), 12);
        assert!(m.is_closed());
        assert!((m.area() - 6.0).abs() < 1e-12);
        let mut open = m.clone();
        open.triangles.pop();
        assert!(!open.is_closed());
        // A hole of one triangle in six faces is too large to cap (9 % of the area).
        assert!(open.capped().is_none());
        // In a 24-sided prism (1.2 % of the area) it is capped by one triangle.
        let prism = std::fs::read("../../data/robots/puma/meshes/link6_collision.stl").unwrap();
        let mut m = parse(&prism, Path::new("flange.stl")).unwrap();
        assert!(m.is_closed());
        let gone = m.triangles.remove(0);
        assert!(!m.is_closed());
        let (capped, loops) = m.capped().unwrap();
        assert!(capped.is_closed() && loops == 1);
        let mut back = capped.triangles[95].to_vec();
        let mut want = gone.to_vec();
        back.sort_unstable();
        want.sort_unstable();
        assert_eq!(back, want);
    }

    #[test]
    fn package_names_resolve_through_pairs_search_folders_and_above_the_urdf() {
        let root = std::env::temp_dir().join(format!("antik-mesh-paths-{}", std::process::id()));
        let pkg = root.join("share").join("my_robot");
        std::fs::create_dir_all(pkg.join("meshes")).unwrap();
        std::fs::write(pkg.join("meshes/a.stl"), "x").unwrap();
        let urdf_dir = pkg.join("urdf");
        std::fs::create_dir_all(&urdf_dir).unwrap();
        let name = "package://my_robot/meshes/a.stl";
        let want = pkg.join("meshes/a.stl");
        // Above the URDF.
        let above = MeshPaths {
            urdf_dir: Some(urdf_dir.clone()),
            ..Default::default()
        };
        assert_eq!(above.resolve(name).unwrap(), want);
        // A search folder of packages, and the package itself.
        for dir in [root.join("share"), pkg.clone()] {
            let p = MeshPaths {
                search: vec![dir],
                ..Default::default()
            };
            assert_eq!(p.resolve(name).unwrap(), want);
        }
        // A pair wins, and a pair that lacks the file says so.
        let other = root.join("other");
        std::fs::create_dir_all(other.join("meshes")).unwrap();
        std::fs::write(other.join("meshes/a.stl"), "y").unwrap();
        let paired = MeshPaths {
            urdf_dir: Some(urdf_dir.clone()),
            packages: vec![("my_robot".into(), other.clone())],
            search: Vec::new(),
        };
        assert_eq!(paired.resolve(name).unwrap(), other.join("meshes/a.stl"));
        let e = paired
            .resolve("package://my_robot/meshes/b.stl")
            .unwrap_err();
        assert!(e.contains("no file `meshes/b.stl`"), "{e}");
        let e = MeshPaths::default()
            .resolve("package://nope/x.stl")
            .unwrap_err();
        assert!(e.contains("--package-path nope=DIR"), "{e}");
        assert!(MeshPaths::default().resolve("http://x/y.stl").is_err());
        // Nothing outside the package, whichever way it is asked.
        for name in [
            "package://my_robot/../../x.stl",
            "package://my_robot/meshes/../../../etc/passwd",
            "package://my_robot//etc/passwd",
            "package://../share/my_robot/meshes/a.stl",
        ] {
            let e = above.resolve(name).unwrap_err();
            assert!(e.contains("must lie inside it"), "{name}: {e}");
        }
        assert_eq!(
            above.resolve("package://my_robot/./meshes/a.stl").unwrap(),
            pkg.join("./meshes/a.stl")
        );
        // Relative names are read beside the URDF; file:// as given.
        assert_eq!(
            above.resolve("../meshes/a.stl").unwrap(),
            urdf_dir.join("../meshes/a.stl")
        );
        assert_eq!(
            above.resolve("file:///a/b.stl").unwrap(),
            PathBuf::from("/a/b.stl")
        );
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn bad_meshes_are_errors_in_words() {
        let e = parse(b"solid x\nendsolid x\n", Path::new("e.stl")).unwrap_err();
        assert!(e.contains("no triangle"), "{e}");
        let nan = cube_stl_ascii().replacen("vertex 0 0 0", "vertex nan 0 0", 1);
        let e = parse(nan.as_bytes(), Path::new("n.stl"));
        assert!(e.is_err());
        assert!(parse(b"\x00\x01garbage", Path::new("g.dae")).is_err());
        assert!(parse(b"v 0 0 0\nf 1 2 3\n", Path::new("bad.obj")).is_err());
        assert!(check_scale([1.0, 0.0, 1.0]).is_err());
        assert!(check_scale([1.0, -1.0, 1.0]).is_err());
        assert!(check_scale([1.0, f64::NAN, 1.0]).is_err());
        assert!(check_scale([0.001, 0.001, 0.001]).is_ok());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// Any bytes under any of the three names: a mesh or an error, never a
        /// panic; a mesh has finite vertices and triangles that name them.
        #[test]
        fn any_bytes_are_a_mesh_or_an_error(
            bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400),
            kind in 0usize..3,
            ascii in proptest::prelude::any::<bool>(),
        ) {
            let name = ["m.stl", "m.dae", "m.obj"][kind];
            let bytes = if ascii {
                bytes.iter().map(|b| b" 0123456789.-e\nvfsolidfacetvertex<>/"[*b as usize % 36]).collect()
            } else {
                bytes
            };
            if let Ok(m) = parse(&bytes, Path::new(name)) {
                proptest::prop_assert!(m.vertices.iter().flatten().all(|x| x.is_finite()));
                proptest::prop_assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.vertices.len()));
            }
        }
    }
}
