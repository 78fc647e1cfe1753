//! The mesh readers. COLLADA against files whose true geometry is known by hand (nodes
//! instancing one geometry twice, nested transforms, units, mirrors, every
//! primitive kind, materials, hostile counts), against an independent reader
//! (assimp, Debian's `assimp-utils`, exporting every `.dae` of example-robot-data
//! to STL), and under arbitrary and mutated bytes.

use crate::support::robot_data;
use antik_core::collision::fit::{bounds_of, fit};
use antik_core::collision::mesh::{self, TriMesh};
use std::path::{Path, PathBuf};

/// A unit-free cube's geometry (half size 0.05, outward triangles) as a COLLADA
/// `<geometry id=ID>` with material symbol `mat`.
fn cube_geometry(id: &str) -> String {
    let cube = mesh::box_mesh([0.05; 3]);
    let pos: String = cube
        .vertices
        .iter()
        .flatten()
        .map(|v| format!("{v} "))
        .collect();
    let p: Vec<String> = cube
        .triangles
        .iter()
        .flatten()
        .map(|i| i.to_string())
        .collect();
    format!(
        r##"<geometry id="{id}"><mesh>
  <source id="{id}-pos"><float_array id="{id}-arr" count="24">{pos}</float_array>
    <technique_common><accessor source="#{id}-arr" count="8" stride="3">
      <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
    </accessor></technique_common></source>
  <vertices id="{id}-v"><input semantic="POSITION" source="#{id}-pos"/></vertices>
  <triangles material="mat" count="12"><input semantic="VERTEX" source="#{id}-v" offset="0"/>
    <p>{}</p></triangles>
</mesh></geometry>"##,
        p.join(" ")
    )
}

/// A COLLADA file of these geometries and visual scene nodes, in `unit` metres.
fn dae(unit: &str, geometries: &str, nodes: &str) -> String {
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="u" meter="{unit}"/><up_axis>Z_UP</up_axis></asset>
  <library_effects><effect id="red-fx"><profile_COMMON><technique sid="c"><phong>
    <diffuse><color>0.8 0.1 0.1 1</color></diffuse></phong></technique></profile_COMMON></effect></library_effects>
  <library_materials><material id="red"><instance_effect url="#red-fx"/></material></library_materials>
  <library_geometries>{geometries}</library_geometries>
  <library_visual_scenes><visual_scene id="scene">{nodes}</visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>"##
    )
}

fn read(text: &str) -> Result<TriMesh, String> {
    mesh::parse(text.as_bytes(), Path::new("t.dae"))
}

fn center(m: &TriMesh) -> [f64; 3] {
    let (lo, hi) = bounds_of(&m.vertices);
    [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]))
}

fn near(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

/// The signed volume of a closed mesh (positive for outward triangles).
fn volume(m: &TriMesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0
        })
        .sum()
}

/// The vertices of `m` within `tol` of a point.
fn vertices_near(m: &TriMesh, p: [f64; 3], tol: f64) -> usize {
    m.vertices.iter().filter(|v| near(**v, p, tol)).count()
}

#[test]
fn a_geometry_instanced_by_two_nodes_is_there_twice_and_an_uninstanced_one_not_at_all() {
    let geoms = cube_geometry("cube") + &cube_geometry("unused");
    let nodes = r##"<node id="a"><translate>1 0 0</translate><instance_geometry url="#cube"/></node>
        <node id="b"><translate>0 2 0</translate><instance_geometry url="#cube"/></node>"##;
    let m = read(&dae("1", &geoms, nodes)).unwrap();
    assert_eq!(m.triangles.len(), 24);
    assert_eq!(m.vertices.len(), 16);
    // Both copies, and nothing at the origin (where the unused one would be).
    assert_eq!(vertices_near(&m, [1.05, 0.05, 0.05], 1e-12), 1);
    assert_eq!(vertices_near(&m, [0.05, 2.05, 0.05], 1e-12), 1);
    assert_eq!(vertices_near(&m, [0.05, 0.05, 0.05], 1e-3), 0);
    // The spheres fitted to it hold a point inside the first copy and the second.
    let f = fit(&m, 0.01).unwrap();
    for p in [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]] {
        assert!(
            f.spheres.iter().any(|(c, r)| near(*c, p, *r)),
            "{p:?} in no sphere"
        );
    }
}

#[test]
fn nested_transforms_compose_parent_then_child_and_units_scale_translations() {
    // A parent turned 90° about z with a child 0.3 along x: the child at (0, 0.3).
    let nodes = r##"<node id="p"><rotate>0 0 1 90</rotate>
        <node id="c"><translate>0.3 0 0</translate><instance_geometry url="#cube"/></node></node>"##;
    let m = read(&dae("1", &cube_geometry("cube"), nodes)).unwrap();
    assert!(near(center(&m), [0.0, 0.3, 0.0], 1e-12), "{:?}", center(&m));
    // In millimetres: a 300 mm offset is 0.3 m, the 100 mm cube 0.1 mm.
    let nodes =
        r##"<node id="p"><translate>300 0 0</translate><instance_geometry url="#cube"/></node>"##;
    let m = read(&dae("0.001", &cube_geometry("cube"), nodes)).unwrap();
    assert!(near(center(&m), [0.3, 0.0, 0.0], 1e-12), "{:?}", center(&m));
    let (lo, hi) = bounds_of(&m.vertices);
    assert!((hi[0] - lo[0] - 1e-4).abs() < 1e-15);
    // A matrix (row by row) then a scale: the order of the elements counts.
    let nodes = r##"<node id="m"><matrix>1 0 0 0.5  0 1 0 0  0 0 1 0  0 0 0 1</matrix>
        <scale>2 2 2</scale><instance_geometry url="#cube"/></node>"##;
    let m = read(&dae("1", &cube_geometry("cube"), nodes)).unwrap();
    assert!(near(center(&m), [0.5, 0.0, 0.0], 1e-12));
    let (lo, hi) = bounds_of(&m.vertices);
    assert!((hi[2] - lo[2] - 0.2).abs() < 1e-12);
    // A library node placed twice by <instance_node>, under a translated parent.
    let text = dae("1", &cube_geometry("cube"), r##"<node id="top"><translate>0 0 1</translate>
        <node id="i1"><translate>1 0 0</translate><instance_node url="#lib"/></node>
        <node id="i2"><instance_node url="#lib"/></node></node>"##)
    .replace(
        "<library_visual_scenes>",
        r##"<library_nodes><node id="lib"><translate>0 1 0</translate><instance_geometry url="#cube"/></node></library_nodes><library_visual_scenes>"##,
    );
    let m = read(&text).unwrap();
    assert_eq!(m.triangles.len(), 24);
    assert_eq!(vertices_near(&m, [1.05, 1.05, 1.05], 1e-12), 1);
    assert_eq!(vertices_near(&m, [0.05, 1.05, 1.05], 1e-12), 1);
}

#[test]
fn a_mirror_keeps_the_surface_outward_and_every_primitive_kind_is_read() {
    let nodes = r##"<node id="m"><scale>-1 1 1</scale><instance_geometry url="#cube"/></node>"##;
    let m = read(&dae("1", &cube_geometry("cube"), nodes)).unwrap();
    assert!(m.is_closed());
    assert!((volume(&m) - 1e-3).abs() < 1e-15, "{}", volume(&m));
    // The cube's faces as quads (polylist and polygons), as a strip and as fans:
    // the same closed cube of the same volume.
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let flat: Vec<String> = quads.iter().flatten().map(|i| i.to_string()).collect();
    let polylist = format!(
        r##"<polylist count="6"><input semantic="VERTEX" source="#cube-v" offset="0"/>
        <vcount>4 4 4 4 4 4</vcount><p>{}</p></polylist>"##,
        flat.join(" ")
    );
    let lists = |tag: &str| {
        let ps: String = quads
            .iter()
            .map(|q| {
                let q = if tag == "tristrips" {
                    [q[0], q[1], q[3], q[2]]
                } else {
                    *q
                };
                format!("<p>{} {} {} {}</p>", q[0], q[1], q[2], q[3])
            })
            .collect();
        format!(
            r##"<{tag} count="6"><input semantic="VERTEX" source="#cube-v" offset="0"/>{ps}</{tag}>"##
        )
    };
    let base = cube_geometry("cube");
    let a = base.find("<triangles").unwrap();
    let b = base.find("</triangles>").unwrap() + "</triangles>".len();
    let node = r##"<node id="n"><instance_geometry url="#cube"/></node>"##;
    for prim in [
        polylist,
        lists("polygons"),
        lists("trifans"),
        lists("tristrips"),
    ] {
        let g = format!("{}{prim}{}", &base[..a], &base[b..]);
        let m = read(&dae("1", &g, node)).unwrap();
        assert_eq!(m.triangles.len(), 12, "{prim}");
        assert!(m.is_closed(), "{prim}");
        assert!((volume(&m) - 1e-3).abs() < 1e-15, "{prim}");
    }
    // A pentagon in a polylist is cut into three triangles; an interleaved <p>
    // (a NORMAL input at offset 1) is read at the VERTEX offset.
    let g = base.replace(
        r##"<triangles material="mat" count="12"><input semantic="VERTEX" source="#cube-v" offset="0"/>"##,
        r##"<triangles material="mat" count="12"><input semantic="VERTEX" source="#cube-v" offset="0"/><input semantic="NORMAL" source="#cube-v" offset="1"/>"##,
    );
    let doubled: Vec<String> = g[g.find("<p>").unwrap() + 3..g.find("</p>").unwrap()]
        .split_whitespace()
        .flat_map(|i| [i.to_string(), "0".to_string()])
        .collect();
    let i = g.find("<p>").unwrap() + 3;
    let j = g.find("</p>").unwrap();
    let g = format!("{}{}{}", &g[..i], doubled.join(" "), &g[j..]);
    let m = read(&dae("1", &g, node)).unwrap();
    assert!(m.is_closed() && m.triangles.len() == 12);
    let pent = base[..a].to_string()
        + r##"<polylist count="1"><input semantic="VERTEX" source="#cube-v" offset="0"/><vcount>5</vcount><p>0 1 3 7 6</p></polylist>"##
        + &base[b..];
    assert_eq!(read(&dae("1", &pent, node)).unwrap().triangles.len(), 3);
}

#[test]
fn materials_colour_their_pieces() {
    let node = r##"<node id="n"><instance_geometry url="#cube"><bind_material><technique_common>
        <instance_material symbol="mat" target="#red"/></technique_common></bind_material></instance_geometry></node>"##;
    let text = dae("1", &cube_geometry("cube"), node);
    let p = mesh::pieces(text.as_bytes(), Path::new("c.dae")).unwrap();
    assert_eq!(p.len(), 1);
    assert_eq!(p[0].color, Some([0.8, 0.1, 0.1]));
    // Unbound: no colour (the symbol is no material's id).
    let node = r##"<node id="n"><instance_geometry url="#cube"/></node>"##;
    let p = mesh::pieces(
        dae("1", &cube_geometry("cube"), node).as_bytes(),
        Path::new("c.dae"),
    )
    .unwrap();
    assert_eq!(p[0].color, None);
}

#[test]
fn hostile_files_are_refused_in_words_and_fast() {
    let node = r##"<node id="n"><instance_geometry url="#cube"/></node>"##;
    let good = dae("1", &cube_geometry("cube"), node);
    assert!(read(&good).is_ok());
    let cases = [
        (
            good.replace(r#"count="12""#, r#"count="4000000000""#),
            "count 4000000000 is more than the 12 triangles",
        ),
        (
            good.replace(
                r#"float_array id="cube-arr" count="24""#,
                r#"float_array id="cube-arr" count="4000000000""#,
            ),
            "count=\"4000000000\"> holds 24 numbers",
        ),
        (
            good.replace(
                r##"accessor source="#cube-arr" count="8""##,
                r##"accessor source="#cube-arr" count="9""##,
            ),
            "more than its 24 numbers",
        ),
        (
            good.replace(r#"meter="1""#, r#"meter="-1""#),
            "positive number of metres",
        ),
        (
            good.replace(r#"meter="1""#, r#"meter="nan""#),
            "positive number of metres",
        ),
        (
            good.replace(
                "<instance_geometry",
                "<matrix>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0.5 1</matrix><instance_geometry",
            ),
            "perspective",
        ),
        (
            good.replace(
                "<instance_geometry",
                "<scale>0 1 1</scale><instance_geometry",
            ),
            "singular",
        ),
        (good.replace("<p>0 2 3", "<p>0 2 99"), "index 99 is past"),
        (good.replace("<p>0 2 3", "<p>0 -2 3"), "not an index"),
        (
            good.replace("url=\"#cube\"", "url=\"#nope\""),
            "no <geometry> has that id",
        ),
        (
            good.replace("<scene><instance_visual_scene url=\"#scene\"/></scene>", "")
                .replace("<visual_scene id=\"scene\">", "<visual_scene_x>")
                .replace("</visual_scene>", "</visual_scene_x>"),
            "no <visual_scene>",
        ),
        (
            "<!DOCTYPE x [<!ENTITY a \"aaaa\">]><COLLADA/>".to_string(),
            "not XML",
        ),
        ("<mesh/>".to_string(), "not COLLADA"),
    ];
    for (text, want) in cases {
        let t = std::time::Instant::now();
        let e = read(&text).unwrap_err();
        assert!(e.contains(want), "{e} (wanted {want})");
        assert!(t.elapsed().as_secs() < 5);
    }
    // An <instance_node> cycle ends at the depth limit.
    let cyc = good.replace(
        node,
        r##"<node id="loop"><instance_node url="#loop"/></node>"##,
    );
    assert!(read(&cyc).unwrap_err().contains("nested more than"));
}

/// The vertices of a COLLADA file's triangles as assimp reads them: exported to
/// OBJ (its exporter places each mesh at its node's world transform; its
/// `--pretransform-vertices` drops a lone node's translation, so it is not used),
/// turned back from assimp's y-up into the file's own frame (assimp turns a
/// `Z_UP` file so that z is y; antik, as RViz, does not).
fn assimp_vertices(dae: &Path, out: &Path) -> Vec<[f64; 3]> {
    let run = std::process::Command::new("assimp")
        .arg("export")
        .arg(dae)
        .arg(out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "assimp could not read {}",
        dae.display()
    );
    let m = mesh::parse(&std::fs::read(out).unwrap(), out)
        .unwrap_or_else(|e| panic!("{}: assimp wrote {e}", dae.display()));
    let z_up = std::fs::read_to_string(dae).unwrap().contains("Z_UP");
    m.vertices
        .iter()
        .map(|v| if z_up { [v[0], -v[2], v[1]] } else { *v })
        .collect()
}

/// The largest distance from a point of `a` to the nearest of `b`, through a grid.
fn one_sided(a: &[[f64; 3]], b: &[[f64; 3]], cell: f64) -> f64 {
    let key = |p: &[f64; 3]| p.map(|v| (v / cell).floor() as i64);
    let mut grid: std::collections::HashMap<[i64; 3], Vec<[f64; 3]>> = Default::default();
    for p in b {
        grid.entry(key(p)).or_default().push(*p);
    }
    let mut worst = 0.0f64;
    for p in a {
        let k = key(p);
        let mut best = f64::INFINITY;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for q in grid
                        .get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                        .into_iter()
                        .flatten()
                    {
                        let d = (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>().sqrt();
                        best = best.min(d);
                    }
                }
            }
        }
        worst = worst.max(best);
    }
    worst
}

#[test]
fn every_collada_file_of_example_robot_data_matches_assimp() {
    let Some(root) = robot_data() else { return };
    if std::process::Command::new("assimp")
        .arg("version")
        .output()
        .is_err()
    {
        let why = "assimp (Debian's assimp-utils) is not installed";
        if std::env::var("REQUIRE_ROBOT_DATA").is_ok_and(|v| v == "1") {
            panic!("REQUIRE_ROBOT_DATA=1 but {why}");
        }
        eprintln!("skipped: {why}");
        return;
    }
    let mut files = Vec::new();
    dae_files(&root, &mut files);
    assert!(files.len() > 200, "{} .dae files", files.len());
    let tmp = std::env::temp_dir().join(format!("antik-assimp-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    use rayon::prelude::*;
    let worst = files
        .par_iter()
        .enumerate()
        .map(|(k, f)| {
            let ours = mesh::parse(&std::fs::read(f).unwrap(), f).unwrap();
            let theirs = assimp_vertices(f, &tmp.join(format!("{k}.obj")));
            // Within 2 µm both ways (assimp reads single precision).
            let (lo, hi) = bounds_of(&ours.vertices);
            let size = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
            let tol = 2e-6f64.max(2e-6 * size);
            let d = one_sided(&ours.vertices, &theirs, tol).max(one_sided(
                &theirs,
                &ours.vertices,
                tol,
            ));
            assert!(d <= tol, "{}: {d} m from assimp's vertices", f.display());
            d / tol
        })
        .reduce(|| 0.0, f64::max);
    eprintln!(
        "{} COLLADA files: every vertex within {worst:.2} of the tolerance of assimp's",
        files.len()
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

fn dae_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            dae_files(&p, out);
        } else if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("dae")) {
            out.push(p);
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
    /// A valid file with bytes overwritten, cut or repeated: a mesh of finite
    /// vertices and triangles that name them, or an error; never a panic.
    #[test]
    fn mutated_collada_is_a_mesh_or_an_error(
        edits in proptest::collection::vec((0usize..4000, proptest::prelude::any::<u8>(), 0u8..3), 1..8),
    ) {
        let node = r##"<node id="a"><rotate>0 0 1 30</rotate><node id="b"><translate>1 0 0</translate><instance_geometry url="#cube"/></node></node>"##;
        let mut bytes = dae("0.01", &cube_geometry("cube"), node).into_bytes();
        for (at, b, how) in edits {
            let at = at % bytes.len();
            match how {
                0 => bytes[at] = b" 0123456789.-e<>/\"#x"[b as usize % 20],
                1 => bytes.truncate(at.max(1)),
                _ => {
                    let tail = bytes[at..].to_vec();
                    bytes.extend(tail);
                }
            }
        }
        if let Ok(m) = mesh::parse(&bytes, Path::new("m.dae")) {
            proptest::prop_assert!(m.vertices.iter().flatten().all(|x| x.is_finite()));
            proptest::prop_assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.vertices.len()));
        }
    }
}

/// An OBJ's text, every line indented by `pad`.
fn indented(text: &str, pad: &str) -> String {
    text.lines().map(|l| format!("{pad}{l}\n")).collect()
}

#[test]
fn indented_obj_lines_are_read_as_the_same_lines_unindented() {
    let obj = |text: &str| mesh::parse(text.as_bytes(), Path::new("m.obj"));
    let square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\n";
    for pad in ["", "  ", "\t", " \t "] {
        // A pentagon: three triangles; a relative face: the last three vertices.
        let m = obj(&indented(&format!("{square}f 1 2 3 5 4\n"), pad)).unwrap();
        assert_eq!(m.triangles.len(), 3, "pad {pad:?}");
        assert!((m.area() - 1.25).abs() < 1e-12, "pad {pad:?}");
        let m = obj(&indented(&format!("{square}f -1 -2 -3\n"), pad)).unwrap();
        assert_eq!(m.triangles.len(), 1, "pad {pad:?}");
        let (lo, _) = bounds_of(&m.vertices);
        assert_eq!(lo, [0.0, 1.0, 0.0], "pad {pad:?}");
        // Bad indices: 0, past the end, negative past the start.
        for bad in ["f 0 1 2", "f 1 2 9", "f -9 1 2"] {
            let e = obj(&indented(&format!("{square}{bad}\n"), pad));
            assert!(e.is_err(), "pad {pad:?}: `{bad}` was read as {e:?}");
        }
    }
    // CRLF line ends with indented lines.
    let m = obj(&indented(&format!("{square}f 1 2 3\n"), "  ").replace('\n', "\r\n")).unwrap();
    assert_eq!(m.triangles.len(), 1);
}

#[test]
fn an_obj_reads_its_material_file_only_when_it_is_a_small_regular_file() {
    let dir = std::env::temp_dir().join(format!("antik-obj-mtl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
    let obj = dir.join("a.obj");
    std::fs::write(&obj, text).unwrap();
    // Missing: the geometry without colours.
    let p = mesh::pieces(text.as_bytes(), &obj).unwrap();
    assert_eq!(p.iter().map(|p| p.mesh.triangles.len()).sum::<usize>(), 1);
    std::fs::write(dir.join("m.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    let p = mesh::pieces(text.as_bytes(), &obj).unwrap();
    assert!(p.iter().any(|p| p.color == Some([1.0, 0.0, 0.0])), "{p:?}");
    // A folder, a FIFO or a link to an endless device is not read (nor waited
    // on): the geometry without colours.
    std::fs::remove_file(dir.join("m.mtl")).unwrap();
    let uncoloured = || {
        let p = mesh::pieces(text.as_bytes(), &obj).unwrap();
        assert!(p.iter().all(|p| p.color.is_none()) && p.len() == 1, "{p:?}");
    };
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", dir.join("m.mtl")).unwrap();
        uncoloured();
        std::fs::remove_file(dir.join("m.mtl")).unwrap();
        let fifo = std::process::Command::new("mkfifo")
            .arg(dir.join("m.mtl"))
            .status();
        if fifo.is_ok_and(|s| s.success()) {
            uncoloured();
            std::fs::remove_file(dir.join("m.mtl")).unwrap();
        }
    }
    std::fs::create_dir(dir.join("m.mtl")).unwrap();
    uncoloured();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_file_of_no_known_kind_is_named_so() {
    let e = mesh::parse(b"just some words\n", Path::new("mesh.bin")).unwrap_err();
    assert!(e.contains("not a mesh file antik reads"), "{e}");
    assert!(!e.contains("{path"), "{e}");
    // Kinds by any case of extension, or by content without one.
    let stl = "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n";
    for name in ["a.STL", "a.Stl", "noext"] {
        assert_eq!(
            mesh::parse(stl.as_bytes(), Path::new(name))
                .unwrap()
                .triangles
                .len(),
            1,
            "{name}"
        );
    }
    let node = r##"<node id="n"><instance_geometry url="#cube"/></node>"##;
    let d = dae("1", &cube_geometry("cube"), node);
    assert_eq!(
        mesh::parse(d.as_bytes(), Path::new("CUBE.DAE"))
            .unwrap()
            .triangles
            .len(),
        12
    );
    assert_eq!(
        mesh::parse(d.as_bytes(), Path::new("cube"))
            .unwrap()
            .triangles
            .len(),
        12
    );
}

/// Bytes of `good` with `edits` applied: bytes overwritten from `alphabet`, the
/// file cut, or a tail repeated.
fn mutated(good: &[u8], edits: &[(usize, u8, u8)], alphabet: &[u8]) -> Vec<u8> {
    let mut bytes = good.to_vec();
    for &(at, b, how) in edits {
        let at = at % bytes.len().max(1);
        match how {
            0 if !bytes.is_empty() => bytes[at] = alphabet[b as usize % alphabet.len()],
            1 => bytes.truncate(at.max(1)),
            _ => {
                let tail = bytes[at.min(bytes.len())..].to_vec();
                bytes.extend(tail);
            }
        }
    }
    bytes
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Valid STL (binary and ASCII) and OBJ files mutated: a mesh of finite
    /// vertices and triangles that name them, or an error; never a panic.
    #[test]
    fn mutated_stl_and_obj_are_a_mesh_or_an_error(
        edits in proptest::collection::vec((0usize..4000, proptest::prelude::any::<u8>(), 0u8..3), 1..8),
        kind in 0usize..3,
    ) {
        let cube = mesh::box_mesh([0.05; 3]);
        let good: Vec<u8> = match kind {
            0 => {
                let mut s = String::from("solid c\n");
                for t in &cube.triangles {
                    s += "facet normal 0 0 0\nouter loop\n";
                    for &i in t {
                        let v = cube.vertices[i as usize];
                        s += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
                    }
                    s += "endloop\nendfacet\n";
                }
                (s + "endsolid c\n").into_bytes()
            }
            1 => {
                let mut b = vec![0u8; 80];
                b.extend((cube.triangles.len() as u32).to_le_bytes());
                for t in &cube.triangles {
                    b.extend([0u8; 12]);
                    for &i in t {
                        for x in cube.vertices[i as usize] {
                            b.extend((x as f32).to_le_bytes());
                        }
                    }
                    b.extend([0u8; 2]);
                }
                b
            }
            _ => {
                let mut s = String::new();
                for v in &cube.vertices {
                    s += &format!("  v {} {} {}\n", v[0], v[1], v[2]);
                }
                for t in &cube.triangles {
                    s += &format!("\tf {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
                }
                s.into_bytes()
            }
        };
        let name = ["m.stl", "m.stl", "m.obj"][kind];
        let bytes = mutated(&good, &edits, b" 0123456789.-e\nvf/#solidfacetvertex");
        if let Ok(m) = mesh::parse(&bytes, Path::new(name)) {
            proptest::prop_assert!(m.vertices.iter().flatten().all(|x| x.is_finite()));
            proptest::prop_assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.vertices.len()));
        }
    }

    /// A valid SRDF mutated, and arbitrary text: its pairs or an error naming
    /// the file; never a panic.
    #[test]
    fn mutated_srdf_is_pairs_or_an_error(
        edits in proptest::collection::vec((0usize..400, proptest::prelude::any::<u8>(), 0u8..3), 1..6),
    ) {
        let good = "<?xml version='1.0'?>\n<robot name='r'>\n  <disable_collisions link1='a' link2='b' reason='Adjacent'/>\n  <disable_collisions link1='b' link2='c' reason='Never'/>\n</robot>\n";
        let bytes = mutated(good.as_bytes(), &edits, b" <>/='abcr\n!-?x");
        if let Ok(text) = std::str::from_utf8(&bytes) {
            match antik_core::collision::srdf::disabled_pairs(text, "r.srdf") {
                Ok(pairs) => proptest::prop_assert!(pairs.iter().all(|(a, b)| !a.is_empty() && !b.is_empty())),
                Err(e) => proptest::prop_assert!(e.to_string().contains("r.srdf"), "{e}"),
            }
        }
    }
}
