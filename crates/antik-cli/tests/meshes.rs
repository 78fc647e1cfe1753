//! Spheres fitted to vendor meshes (the `example-robot-data` package: Panda, UR5,
//! xArm7, Kinova Jaco 2), judged by exact mesh distance (parry3d-f64), not by
//! antik's own geometry: every vertex and 10⁵ surface points covered, no sphere
//! point farther than the error from the solid.
//!
//! The package's robots folder is `ANTIK_ROBOT_DATA`
//! (`…/share/example-robot-data/robots`); without it these tests say so and pass,
//! unless `REQUIRE_ROBOT_DATA=1` (CI sets it and installs the package).

use crate::support::Rng;
use antik::{Collision, Robot};
use antik_core::collision::fit::{Fit, fit};
use antik_core::collision::mesh::{self, TriMesh};
use antik_core::math::Iso;
use antik_core::robot::chain::GeometryShape;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh as ParryMesh, TriMeshFlags};

pub use crate::support::robot_data;

/// The four arms: URDF (under the robots folder) and tip.
pub const ARMS: [(&str, &str); 4] = [
    ("panda_description/urdf/panda.urdf", "panda_hand"),
    ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    ("xarm_description/urdf/xarm7.urdf", "link7"),
    (
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
    ),
];

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// `n` points on the surface of `m`, uniform by area.
fn surface_points(m: &TriMesh, n: usize, rng: &mut Rng) -> Vec<[f64; 3]> {
    let tri = |t: &[u32; 3]| t.map(|i| m.vertices[i as usize]);
    let areas: Vec<f64> = m
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = tri(t);
            let (u, v) = (
                [0, 1, 2].map(|i| b[i] - a[i]),
                [0, 1, 2].map(|i| c[i] - a[i]),
            );
            let x = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
        })
        .collect();
    let mut cum = Vec::with_capacity(areas.len());
    let mut s = 0.0;
    for a in &areas {
        s += a;
        cum.push(s);
    }
    (0..n)
        .map(|_| {
            let k = cum
                .partition_point(|&c| c < rng.f64() * s)
                .min(cum.len() - 1);
            let [a, b, c] = tri(&m.triangles[k]);
            let (mut u, mut v) = (rng.f64(), rng.f64());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            [0, 1, 2].map(|i| a[i] + u * (b[i] - a[i]) + v * (c[i] - a[i]))
        })
        .collect()
}

/// Judges a fit of `m`: whether its vertices and `samples` surface points are
/// covered, and the largest distance by parry of a sphere point from the solid
/// (the mesh, closed, or capped where holes were; from the surface where open).
fn judge(m: &TriMesh, f: &Fit, samples: usize) -> (bool, f64) {
    let inside = |p: [f64; 3]| f.spheres.iter().any(|(c, r)| dist(p, *c) <= *r);
    let mut rng = Rng(7);
    let covered = m.vertices.iter().all(|v| inside(*v))
        && surface_points(m, samples, &mut rng).into_iter().all(inside);
    let solid = match (f.closed, f.capped) {
        (true, 0) => Some(m.clone()),
        (true, _) => Some(m.capped().unwrap().0),
        (false, _) => None,
    };
    let of = solid.as_ref().unwrap_or(m);
    let vertices = of
        .vertices
        .iter()
        .map(|v| Vector::new(v[0], v[1], v[2]))
        .collect();
    let pm = ParryMesh::with_flags(vertices, of.triangles.clone(), TriMeshFlags::empty()).unwrap();
    let mut worst: f64 = 0.0;
    for (c, r) in &f.spheres {
        for k in 0..96 {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / 96.0;
            let t = k as f64 * 2.399_963_229_728_653;
            let s = (1.0 - z * z).sqrt();
            let p = Vector::new(c[0] + r * s * t.cos(), c[1] + r * s * t.sin(), c[2] + r * z);
            // A mesh projects onto its surface. Inside the solid (by its winding
            // number: vendor meshes are often unions of overlapping closed
            // shells, where parry's pseudo-normals say "outside") the distance
            // is 0.
            // (The winding number is taken only where the distance would count.)
            let d = (p - pm.project_local_point(p, true).point).length();
            if d > worst && !(solid.is_some() && winding(of, [p.x, p.y, p.z]).abs() >= 0.5) {
                worst = d;
            }
        }
    }
    (covered, worst)
}

/// The winding number of `m` about `p` (the sum of its triangles' signed solid
/// angles, Van Oosterom and Strackee 1983, over 4π): 0 outside, ±1 inside a
/// closed shell, ±2 inside two.
fn winding(m: &TriMesh, p: [f64; 3]) -> f64 {
    let mut sum = 0.0;
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| {
            let v = m.vertices[i as usize];
            glam::DVec3::new(v[0] - p[0], v[1] - p[1], v[2] - p[2])
        });
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        sum += 2.0 * num.atan2(den);
    }
    sum / (4.0 * std::f64::consts::PI)
}

/// Each mesh of each arm's links, placed in its link's frame.
fn arm_meshes(root: &std::path::Path) -> Vec<(String, String, TriMesh)> {
    let mut out = Vec::new();
    for (urdf, tip) in ARMS {
        let path = root.join(urdf);
        let robot = Robot::from_urdf_with(&path, None, Some(tip)).unwrap();
        let opts = Collision::geometry_options(&robot);
        for l in &robot.chain().links {
            for g in &l.geometry {
                if let GeometryShape::Mesh { filename, scale } = &g.shape {
                    let file = opts.paths.resolve(filename).unwrap();
                    let (m, _) = mesh::read(&file).unwrap();
                    let (xyz, rpy) = g.origin;
                    out.push((
                        urdf.to_string(),
                        l.name.clone(),
                        m.placed(*scale, &Iso::from_xyz_rpy(xyz, rpy)),
                    ));
                }
            }
        }
    }
    out
}

#[test]
fn fitted_spheres_cover_vendor_meshes_and_stay_within_the_error_by_exact_distance() {
    let Some(root) = robot_data() else { return };
    let e = 0.01;
    let meshes = arm_meshes(&root);
    assert!(meshes.len() >= 25, "{} meshes", meshes.len());
    // 10⁵ surface points a robot at least, shared among its meshes.
    let per_robot = |urdf: &str| meshes.iter().filter(|m| m.0 == urdf).count();
    // Per arm: meshes, triangles, spheres, points checked, the largest reach.
    let mut table: Vec<(String, usize, usize, usize, usize, f64)> = Vec::new();
    for (urdf, link, m) in &meshes {
        let f = fit(m, e).unwrap();
        let samples = 100_000_usize.div_ceil(per_robot(urdf));
        let (covered, worst) = judge(m, &f, samples);
        assert!(
            covered,
            "{urdf} {link}: a surface point outside the spheres"
        );
        assert!(
            worst <= e + 1e-9,
            "{urdf} {link}: a sphere reaches {worst} m beyond the mesh"
        );
        if table.last().is_none_or(|r| &r.0 != urdf) {
            table.push((urdf.clone(), 0, 0, 0, 0, 0.0));
        }
        let r = table.last_mut().expect("pushed");
        r.1 += 1;
        r.2 += m.triangles.len();
        r.3 += f.spheres.len();
        r.4 += m.vertices.len() + samples;
        r.5 = r.5.max(worst);
    }
    for (urdf, n, t, s, p, w) in table {
        eprintln!("| {urdf} | {n} | {t} | {s} | {p} | {w:.5} |");
    }
}

#[test]
fn every_arm_gets_a_model_from_its_meshes() {
    let Some(root) = robot_data() else { return };
    for (urdf, tip) in ARMS {
        let robot = Robot::from_urdf_with(root.join(urdf), None, Some(tip)).unwrap();
        let opts = Collision::geometry_options(&robot);
        let (yaml, notes, reports) = Collision::geometry_yaml(&robot, &opts, 50, "t").unwrap();
        let c = Collision::from_yaml(&robot, &yaml, "fit.yml", None).unwrap();
        let (spheres, _, _) = c.counts();
        let fitted: usize = reports.iter().map(|r| r.mesh_spheres).sum();
        assert!(fitted > 0 && spheres >= fitted, "{urdf}: {reports:?}");
        assert!(
            notes.iter().all(|n| !n.contains("not covered")),
            "{urdf}: {notes:?}"
        );
    }
}

#[test]
fn a_mesh_that_is_missing_or_broken_is_an_error_naming_the_link_and_the_file() {
    let dir = std::env::temp_dir().join(format!("antik-meshes-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("m")).unwrap();
    let urdf = |mesh: &str, scale: &str| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"><collision><geometry>
               <mesh filename="{mesh}" {scale}/></geometry></collision></link>
               <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
               <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    std::fs::write(dir.join("m/empty.stl"), "solid e\nendsolid e\n").unwrap();
    std::fs::write(dir.join("m/junk.dae"), "<COLLADA><nonsense").unwrap();
    let cube = std::fs::read("data/robots/puma/meshes/link6_collision.stl").unwrap();
    std::fs::write(dir.join("m/ok.stl"), &cube).unwrap();
    let cases = [
        (urdf("m/missing.stl", ""), "missing.stl"),
        (urdf("m/empty.stl", ""), "no triangle"),
        (urdf("m/junk.dae", ""), "junk.dae"),
        (urdf("m/ok.stl", r#"scale="1 0 1""#), "scale"),
        (urdf("m/ok.stl", r#"scale="1 -2 1""#), "scale"),
        (
            urdf("package://nowhere/ok.stl", ""),
            "--package-path nowhere=DIR",
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let path = dir.join(format!("r{k}.urdf"));
        std::fs::write(&path, text).unwrap();
        let robot = Robot::from_urdf_with(&path, None, None).unwrap();
        let opts = Collision::geometry_options(&robot);
        let e = Collision::geometry_yaml(&robot, &opts, 5, "")
            .unwrap_err()
            .to_string();
        assert!(e.contains("link `b`") && e.contains(want), "{want}: {e}");
        assert!(e.contains(&format!("r{k}.urdf")), "the URDF is named: {e}");
    }
    // The good one fits, and a relative name is read beside the URDF.
    let path = dir.join("good.urdf");
    std::fs::write(&path, urdf("m/ok.stl", r#"scale="2 2 2""#)).unwrap();
    let robot = Robot::from_urdf_with(&path, None, None).unwrap();
    let opts = Collision::geometry_options(&robot);
    let (_, _, reports) = Collision::geometry_yaml(&robot, &opts, 5, "").unwrap();
    assert_eq!(reports[0].triangles, 96);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_command_line_fits_meshes_through_package_paths_and_refuses_missing_ones() {
    let dir = crate::support::scratch_dir("meshes-cli");
    std::fs::create_dir_all(dir.join("pkg/meshes")).unwrap();
    std::fs::copy(
        "data/robots/puma/meshes/link6_collision.stl",
        dir.join("pkg/meshes/flange.stl"),
    )
    .unwrap();
    let urdf = dir.join("arm.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"/><link name="b"><collision><origin xyz="0 0 0.1"/>
           <geometry><mesh filename="package://my_pkg/meshes/flange.stl"/></geometry></collision></link>
           <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
    )
    .unwrap();
    let (u, out) = (urdf.to_str().unwrap(), dir.join("s.yml"));
    let o = out.to_str().unwrap();
    // Unresolved: exit 3, the package named, nothing written.
    let (code, _, err) = crate::support::run(&["spheres", "--robot", u, "--out", o]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("my_pkg") && err.contains("link `b`"), "{err}");
    assert!(!out.exists() && !dir.join("s.yml.partial").exists());
    let pkg = format!("my_pkg={}", dir.join("pkg").display());
    let (code, _, err) = crate::support::run(&[
        "spheres",
        "--robot",
        u,
        "--from",
        "meshes",
        "--package-path",
        &pkg,
        "--out",
        o,
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("link b:") && err.contains("fitted to 96 mesh triangles"),
        "{err}"
    );
    let robot = Robot::from_urdf_with(&urdf, None, None).unwrap();
    let yaml = std::fs::read_to_string(&out).unwrap();
    let c = Collision::from_yaml(&robot, &yaml, "s.yml", None).unwrap();
    // The flange's centre (0, 0, 0.1) is held; the spheres reach at most 0.01
    // beyond its prism of radius 0.04 and height 0.06.
    let placed = c.spheres_at(&robot, &[0.0]).unwrap();
    assert!(
        placed
            .iter()
            .any(|s| dist(s.center, [0.0, 0.0, 0.1]) <= s.radius)
    );
    for s in &placed {
        let rho = (s.center[0].powi(2) + s.center[1].powi(2)).sqrt();
        assert!(
            rho + s.radius <= 0.05 + 1e-6 && (s.center[2] - 0.1).abs() + s.radius <= 0.04 + 1e-6
        );
    }
    // A bad pair is a usage error.
    let (code, _, err) = crate::support::run(&[
        "spheres",
        "--robot",
        u,
        "--package-path",
        "nodir",
        "--out",
        o,
    ]);
    assert_eq!(code, Some(2), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Whether `c` checks any sphere of link `a` against one of link `b`.
fn checks(c: &Collision, a: &str, b: &str) -> bool {
    let m = c.model();
    let (ia, ib) = (
        m.links.iter().position(|l| l == a).unwrap(),
        m.links.iter().position(|l| l == b).unwrap(),
    );
    m.pairs.iter().any(|&(i, j)| {
        let (x, y) = (m.spheres[i as usize].link, m.spheres[j as usize].link);
        (x, y) == (ia, ib) || (x, y) == (ib, ia)
    })
}

#[test]
fn an_srdf_sets_the_pairs_not_checked_and_names_a_link_the_urdf_lacks() {
    let dir = crate::support::scratch_dir("meshes-srdf");
    let urdf = "data/robots/puma560.urdf";
    let robot = Robot::from_urdf_with(urdf, Some("link0"), Some("tool")).unwrap();
    // link1–link3 are two joints apart: checked unless disabled; `tool` is not on
    // the model (no geometry) but the URDF's, so no error.
    let srdf = dir.join("puma.srdf");
    std::fs::write(
        &srdf,
        "<robot name=\"puma560\">\n<disable_collisions link1=\"link1\" link2=\"link3\" reason=\"Never\"/>\n\
         <disable_collisions link1=\"link6\" link2=\"tool\" reason=\"Adjacent\"/>\n</robot>\n",
    )
    .unwrap();
    let pairs = Collision::srdf_pairs(&robot, &srdf).unwrap();
    let mut opts = Collision::geometry_options(&robot);
    let (plain, _) = Collision::from_geometry(&robot, &opts, None).unwrap();
    opts.ignore = Some(pairs.clone());
    let (with, _) = Collision::from_geometry(&robot, &opts, None).unwrap();
    assert!(checks(&with, "link1", "link4") && !checks(&with, "link1", "link3"));
    // A sphere file's model loses the SRDF's pairs too, and keeps the rest.
    let spheres = "data/robots/panda_spheres.yml";
    let panda = Robot::builtin("panda").unwrap();
    let file = Collision::from_files(&panda, spheres.as_ref(), None).unwrap();
    let (a, b) = ("base", "link5");
    assert!(checks(&file, a, b));
    let less = file.ignoring(&[(a.to_string(), b.to_string())]);
    assert!(!checks(&less, a, b) && checks(&less, "base", "link6"));
    assert!(less.counts().2 < file.counts().2);
    // Without the SRDF the pairs are the sampled ones, another set.
    assert_ne!(plain.counts().2, with.counts().2);
    // The command line: a link the URDF lacks is exit 3 naming it and the file;
    // --srdf without a collision model is a usage error.
    let bad = dir.join("bad.srdf");
    std::fs::write(
        &bad,
        "<robot><disable_collisions link1=\"link1\" link2=\"elbow\"/></robot>",
    )
    .unwrap();
    let out = dir.join("s.yml");
    let (o, b) = (out.to_str().unwrap(), bad.to_str().unwrap());
    let (code, _, err) = crate::support::run(&[
        "spheres", "--robot", urdf, "--tip", "tool", "--srdf", b, "--out", o,
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("`elbow`") && err.contains("bad.srdf"), "{err}");
    assert!(!out.exists());
    // --srdf alone: self-collision of the model made from the URDF (this SRDF
    // leaves adjacent links checked: nothing is free, and that is said).
    let (code, _, err) = crate::support::run(&[
        "sample",
        "--robot",
        urdf,
        "--poses",
        "2",
        "--srdf",
        srdf.to_str().unwrap(),
        "--max-tries",
        "50",
        "--out",
        o,
    ]);
    assert!(
        code == Some(0) || err.contains("collision-free poses found"),
        "{err}"
    );
    assert!(!err.contains("needs --spheres"), "{err}");
    let _ = std::fs::remove_file(dir.join("s.yml.partial"));
    // antik spheres --srdf writes the pairs for review, and they read back.
    let s = srdf.to_str().unwrap();
    let (code, _, err) = crate::support::run(&[
        "spheres", "--robot", urdf, "--tip", "tool", "--srdf", s, "--out", o,
    ]);
    assert_eq!(code, Some(0), "{err}");
    let yaml = std::fs::read_to_string(&out).unwrap();
    assert!(yaml.contains(s), "the comment names the SRDF");
    let back = Collision::from_yaml(&robot, &yaml, "s.yml", None).unwrap();
    assert!(checks(&back, "link1", "link4") && !checks(&back, "link1", "link3"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_vendor_panda_with_its_srdf() {
    let Some(root) = robot_data() else { return };
    let urdf = root.join("panda_description/urdf/panda.urdf");
    let robot = Robot::from_urdf_with(&urdf, None, Some("panda_hand")).unwrap();
    let pairs =
        Collision::srdf_pairs(&robot, &root.join("panda_description/srdf/panda.srdf")).unwrap();
    assert!(pairs.len() >= 30, "{}", pairs.len());
    let mut opts = Collision::geometry_options(&robot);
    opts.ignore = Some(pairs);
    let (c, _) = Collision::from_geometry(&robot, &opts, None).unwrap();
    // "Default" in the SRDF: the hand and link5; not disabled: the hand and link1.
    assert!(!checks(&c, "panda_hand", "panda_link5"));
    assert!(checks(&c, "panda_hand", "panda_link1"));
    // MoveIt's home configuration (the SRDF's `default` state) is free of itself.
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let q = [
        0.0,
        -FRAC_PI_4,
        0.0,
        -3.0 * FRAC_PI_4,
        0.0,
        FRAC_PI_2,
        FRAC_PI_4,
    ];
    let mut full = q.to_vec();
    full.resize(robot.dof(), 0.0);
    assert!(
        c.is_free(&robot, &full).unwrap(),
        "{:?}",
        c.clearance(&robot, &full).unwrap()
    );
}
