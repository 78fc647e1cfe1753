//! `antik view`: the pages it writes (self-contained, within size, the robot's
//! motion and collisions encoded), its refusals of bad input, and the pages in
//! a real browser: headless Chromium through `tests/browser/view.mjs` (no
//! console error, no network request, the robot drawn in its colour, the slider
//! and the sphere toggle changing the picture, collisions in red, one golden
//! screenshot per kind of view). The browser test skips without Chromium, node
//! and `tests/browser/node_modules` unless REQUIRE_BROWSER=1 (CI sets it).

use crate::support::{run, scratch_dir};
use std::path::{Path, PathBuf};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The JSON scene of a page.
fn scene(html: &str) -> serde_json::Value {
    let start = html.find("id=\"antik-data\">").unwrap() + "id=\"antik-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

fn f32s(b64: &str) -> Vec<f32> {
    use base64::Engine as _;
    let b = base64::engine::general_purpose::STANDARD
        .decode(b64)
        .unwrap();
    b.chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// A pose file of `n` waypoints: the UR5's tool along a joint-space sweep.
fn ur5_path(dir: &Path, n: usize) -> PathBuf {
    let r = antik::Robot::builtin("ur5").unwrap();
    let mut text = String::from("id,x,y,z,qw,qx,qy,qz\n");
    for k in 0..n {
        let t = k as f64 / (n - 1) as f64;
        let q = [-1.0 + 2.0 * t, -1.2, 1.4 - 0.6 * t, -1.6, -1.5, 0.3];
        let p = r.fk(&q).unwrap();
        let (_, rot, tr) = p.to_scale_rotation_translation();
        text += &format!(
            "w{k},{},{},{},{},{},{},{}\n",
            tr.x, tr.y, tr.z, rot.w, rot.x, rot.y, rot.z
        );
    }
    let f = dir.join("path_poses.csv");
    std::fs::write(&f, text).unwrap();
    f
}

/// A plan of the UR5 along [`ur5_path`]'s `n` waypoints: the pose file and
/// `antik path`'s output.
fn ur5_plan(dir: &Path, n: usize) -> (PathBuf, PathBuf) {
    let poses = ur5_path(dir, n);
    let plan = dir.join("plan.csv");
    ok(&[
        "path",
        "--robot",
        "ur5",
        "--poses",
        s(&poses),
        "--out",
        s(&plan),
    ]);
    (poses, plan)
}

/// A UR5 sphere model, a world with a box where the tool is at `HIT`, and a
/// solutions file of two rows: `FREE` then `HIT`.
const FREE: [f64; 6] = [0.0, -1.57, 0.0, -1.57, 0.0, 0.0];
const HIT: [f64; 6] = [0.8, -0.6, 1.2, -0.5, 1.5, 0.0];
fn ur5_collision(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let spheres = dir.join("ur5_spheres.yml");
    let (code, _, err) = run(&[
        "spheres",
        "--robot",
        "ur5",
        "--from",
        "links",
        "--radius",
        "0.05",
        "--samples",
        "200",
        "--out",
        s(&spheres),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let r = antik::Robot::builtin("ur5").unwrap();
    let p = r.fk(&HIT).unwrap().translation;
    let world = dir.join("box.yml");
    std::fs::write(
        &world,
        format!(
            "cuboid:\n  crate:\n    dims: [0.25, 0.25, 0.25]\n    pose: [{}, {}, {}, 1, 0, 0, 0]\n",
            p.x, p.y, p.z
        ),
    )
    .unwrap();
    let c = antik::Collision::from_files(&r, &spheres, Some(&world)).unwrap();
    assert!(c.is_free(&r, &FREE).unwrap() && !c.is_free(&r, &HIT).unwrap());
    let sols = dir.join("two.csv");
    let row = |q: &[f64]| {
        q.iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    std::fs::write(
        &sols,
        format!(
            "id,q1,q2,q3,q4,q5,q6\nfree,{}\nhit,{}\n",
            row(&FREE),
            row(&HIT)
        ),
    )
    .unwrap();
    (spheres, world, sols)
}

/// A two-link URDF whose second link's visual mesh is not a mesh.
fn broken_urdf(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("broken.stl"), b"solid nothing\nthis is not STL\n").unwrap();
    let urdf = dir.join("broken.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="broken">
  <link name="base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="arm">
    <visual><geometry><mesh filename="broken.stl"/></geometry></visual>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.1 0.1 0.5"/></geometry></collision>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#,
    )
    .unwrap();
    urdf
}

#[test]
fn a_page_holds_everything_and_encodes_the_motion() {
    let dir = scratch_dir("view-page");
    let (poses, plan) = ur5_plan(&dir, 12);
    let out = dir.join("path.html");
    let (code, _, err) = run(&[
        "view",
        "--robot",
        "ur5",
        "--path",
        s(&plan),
        "--poses",
        s(&poses),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    // Nothing to fetch: no address but the XHTML namespace three.js names, and a
    // policy that forbids loading anything.
    let addresses: Vec<&str> = html
        .match_indices("http")
        .map(|(i, _)| &html[i..(i + 40).min(html.len())])
        .filter(|a| a.starts_with("http://") || a.starts_with("https://"))
        .filter(|a| !a.starts_with("http://www.w3.org/1999/xhtml"))
        .collect();
    assert!(addresses.is_empty(), "{addresses:?}");
    assert!(html.contains("Content-Security-Policy\" content=\"default-src 'none'"));
    assert!(html.contains("The MIT License") && html.contains("three.js authors"));
    // The frames are the plan's rows; their last body pose composed with the
    // tool's fixed part is the robot's FK at the plan's joints, which reaches the
    // waypoint.
    let d = scene(&html);
    assert_eq!(d["kind"], "path");
    let r = antik::Robot::builtin("ur5").unwrap();
    let mut reader = csv::Reader::from_path(&plan).unwrap();
    let head = reader.headers().unwrap().clone();
    let cols: Vec<usize> = (1..=6)
        .map(|k| head.iter().position(|h| h == format!("q{k}")).unwrap())
        .collect();
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|rec| {
            let rec = rec.unwrap();
            cols.iter().map(|&c| rec[c].parse().unwrap()).collect()
        })
        .collect();
    let n = d["frames"]["count"].as_u64().unwrap() as usize;
    assert_eq!(n, rows.len());
    let poses_b = f32s(d["frames"]["poses"].as_str().unwrap());
    let targets = f32s(d["targets"]["poses"].as_str().unwrap());
    let tool = r.chain().fixed[6];
    for (k, q) in rows.iter().enumerate() {
        let at = 7 * (k * 7 + 6);
        let p = &poses_b[at..at + 7];
        let body = glam::DAffine3::from_rotation_translation(
            glam::DQuat::from_xyzw(p[3] as f64, p[4] as f64, p[5] as f64, p[6] as f64),
            glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64),
        );
        let tip = body * glam::DAffine3::from(tool);
        let fk = r.fk(q).unwrap();
        assert!(
            (tip.translation - fk.translation).length() < 1e-5,
            "frame {k}"
        );
        let t = d["frames"]["target"][k].as_u64().unwrap() as usize;
        let goal = glam::DVec3::new(
            targets[7 * t] as f64,
            targets[7 * t + 1] as f64,
            targets[7 * t + 2] as f64,
        );
        assert!(
            (goal - fk.translation).length() < 1e-4,
            "frame {k}: target {t}"
        );
    }
}

#[test]
fn links_above_the_chains_base_are_drawn_where_they_stand() {
    // A torso on a mobile base; the chain starts at the arm's base on the torso.
    let dir = scratch_dir("view-above");
    let urdf = dir.join("mobile.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="mobile">
  <link name="base"><visual><geometry><cylinder radius="0.3" length="0.2"/></geometry></visual></link>
  <link name="torso"><visual><origin xyz="0 0 0.25"/><geometry><box size="0.2 0.2 0.5"/></geometry></visual></link>
  <link name="arm_base"/>
  <link name="arm"><visual><geometry><box size="0.05 0.05 0.4"/></geometry></visual></link>
  <link name="tip"/>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="torso"/>
    <origin xyz="0.1 0 0.3"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3" effort="1" velocity="1"/></joint>
  <joint name="mount" type="fixed"><parent link="torso"/><child link="arm_base"/>
    <origin xyz="0 0.1 0.5" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="j1" type="revolute"><parent link="arm_base"/><child link="arm"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#,
    )
    .unwrap();
    let out = dir.join("mobile.html");
    ok(&[
        "view",
        "--robot",
        s(&urdf),
        "--base",
        "arm_base",
        "--tip",
        "tip",
        "--out",
        s(&out),
    ]);
    let d = scene(&std::fs::read_to_string(&out).unwrap());
    let part = |link: &str| {
        d["parts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["link"] == link)
            .unwrap_or_else(|| panic!("no part of {link}"))
            .clone()
    };
    // In the arm base's frame (rotated +90° about z, 0.8 m up, 0.1 m to the
    // side of the base's centre): the base's centre at x = -0.1, y = 0.1, z = -0.8.
    let (base, torso) = (part("base"), part("torso"));
    assert_eq!(base["body"], 0);
    let p = |v: &serde_json::Value| -> Vec<f64> {
        v["pose"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let want = [-0.1, 0.1, -0.8];
    assert!(
        p(&base).iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9),
        "{:?}",
        p(&base)
    );
    let want = [-0.1, 0.0, -0.25];
    assert!(
        p(&torso)
            .iter()
            .zip(want)
            .all(|(a, b)| (a - b).abs() < 1e-9),
        "{:?}",
        p(&torso)
    );
    assert_eq!(part("arm")["body"], 1);
}

#[test]
fn a_row_outside_the_limits_says_so() {
    let dir = scratch_dir("view-limits");
    let f = dir.join("q.csv");
    std::fs::write(
        &f,
        "id,q1,q2,q3,q4,q5,q6\nin,0,0,0,0,0,0\nout,0,0,0,0,0,100\n",
    )
    .unwrap();
    let out = dir.join("v.html");
    ok(&[
        "view",
        "--robot",
        "ur5",
        "--solutions",
        s(&f),
        "--out",
        s(&out),
    ]);
    let d = scene(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(d["frames"]["labels"][0], "in");
    assert_eq!(d["frames"]["labels"][1], "out — outside the joint limits");
}

#[test]
fn bad_input_is_refused_naming_it() {
    let dir = scratch_dir("view-bad");
    let out = dir.join("v.html");
    let o = s(&out);
    // A missing file.
    let (code, _, err) = run(&[
        "view",
        "--robot",
        "ur5",
        "--solutions",
        "no/such.csv",
        "--out",
        o,
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("no/such.csv") && err.contains("no such file"),
        "{err}"
    );
    let (code, _, err) = run(&["view", "--robot", "ur5", "--poses", s(&dir), "--out", o]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("not a regular file"), "{err}");
    // Solutions of another robot: 7 joints for the UR5's 6, CSV and JSON lines.
    let seven = dir.join("seven.csv");
    std::fs::write(&seven, "id,q1,q2,q3,q4,q5,q6,q7\na,0,0,0,0,0,0,0\n").unwrap();
    let (code, _, err) = run(&[
        "view",
        "--robot",
        "ur5",
        "--solutions",
        s(&seven),
        "--out",
        o,
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("seven.csv") && err.contains("q1..q7") && err.contains("6 joints"),
        "{err}"
    );
    let jl = dir.join("seven.jsonl");
    std::fs::write(&jl, "{\"id\":\"a\",\"q\":[0,0,0,0,0,0,0]}\n").unwrap();
    let (code, _, err) = run(&["view", "--robot", "ur5", "--solutions", s(&jl), "--out", o]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("seven.jsonl") && err.contains("line 1"),
        "{err}"
    );
    // A value that is not a number names its row and column.
    let nan = dir.join("nan.csv");
    std::fs::write(&nan, "id,q1,q2,q3,q4,q5,q6\na,0,0,0,0,0,0\nb,0,0,x,0,0,0\n").unwrap();
    let (code, _, err) = run(&["view", "--robot", "ur5", "--solutions", s(&nan), "--out", o]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("row 2, column `q3`"), "{err}");
    // A placement that is not one, a map of another robot.
    let fake = dir.join("fake.npz");
    std::fs::write(&fake, b"PK not really").unwrap();
    let (code, _, err) = run(&["view", "--robot", "ur5", "--place", s(&fake), "--out", o]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("fake.npz"), "{err}");
    let map = dir.join("puma.npz");
    let (code, _, err) = run(&[
        "reach",
        "--robot",
        "puma560",
        "--resolution",
        "0.3",
        "--orientations",
        "4",
        "--out",
        s(&map),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run(&["view", "--robot", "ur5", "--reach", s(&map), "--out", o]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("puma.npz") && err.contains("puma560"), "{err}");
    // Never an input overwritten, never a page left behind.
    let (code, _, err) = run(&[
        "view",
        "--robot",
        "ur5",
        "--solutions",
        s(&nan),
        "--out",
        s(&nan),
    ]);
    assert_ne!(code, Some(0), "{err}");
    assert!(std::fs::read_to_string(&nan).unwrap().starts_with("id,q1"));
    assert!(!out.exists());
}

#[test]
fn an_unreadable_mesh_is_drawn_as_a_box_with_a_warning() {
    let dir = scratch_dir("view-broken");
    let urdf = broken_urdf(&dir);
    let out = dir.join("broken.html");
    let (code, _, err) = run(&[
        "view",
        "--robot",
        s(&urdf),
        "--tip",
        "tip",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning: link `arm`") && err.contains("broken.stl"),
        "{err}"
    );
    let d = scene(&std::fs::read_to_string(&out).unwrap());
    let arm: Vec<&serde_json::Value> = d["parts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["link"] == "arm")
        .collect();
    assert_eq!(arm.len(), 1);
    // The bounds of its collision box.
    let size: Vec<f64> = arm[0]["geometry"]["size"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(arm[0]["geometry"]["kind"], "box");
    assert!(
        (size[0] - 0.1).abs() < 1e-9 && (size[2] - 0.5).abs() < 1e-9,
        "{size:?}"
    );
    assert!(
        d["warnings"][0]
            .as_str()
            .unwrap()
            .contains("drawn as a box")
    );
}

/// A page's mesh pieces: their triangles and bounds (min then max).
fn mesh_pieces(d: &serde_json::Value) -> Vec<(u64, Vec<f64>)> {
    d["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| &p["geometry"])
        .filter(|g| g["kind"] == "mesh")
        .map(|g| {
            let b = ["min", "max"]
                .iter()
                .flat_map(|k| g[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()))
                .collect();
            (g["triangles"].as_u64().unwrap(), b)
        })
        .collect()
}

#[test]
fn a_seven_joint_arm_with_meshes_and_1000_solutions_stays_under_10_mb() {
    let Some(data) = crate::meshes::robot_data() else {
        return;
    };
    let dir = scratch_dir("view-size");
    let urdf = data.join("panda_description/urdf/panda.urdf");
    let poses = dir.join("q.csv");
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        s(&urdf),
        "--tip",
        "panda_hand_tcp",
        "--poses",
        "1000",
        "--joints",
        "--out",
        s(&poses),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let out = dir.join("panda.html");
    let pkg = format!("example-robot-data={}", data.parent().unwrap().display());
    let (code, _, err) = run(&[
        "view",
        "--robot",
        s(&urdf),
        "--tip",
        "panda_hand_tcp",
        "--solutions",
        s(&poses),
        "--poses",
        s(&poses),
        "--package-path",
        &pkg,
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.len() < 10_000_000, "{} bytes", html.len());
    let d = scene(&html);
    assert_eq!(d["source"], "visual");
    assert_eq!(d["frames"]["count"], 1000);
    let meshes = mesh_pieces(&d).len();
    assert!(meshes >= 10, "{meshes} meshes");
    // Held to 20 000 triangles, each piece keeps its place: its bounds within
    // 2 cm of the full mesh's.
    let small = dir.join("small.html");
    let (code, _, err) = run(&[
        "view",
        "--robot",
        s(&urdf),
        "--tip",
        "panda_hand_tcp",
        "--package-path",
        &pkg,
        "--triangles",
        "20000",
        "--out",
        s(&small),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let e = scene(&std::fs::read_to_string(&small).unwrap());
    let (full, held) = (mesh_pieces(&d), mesh_pieces(&e));
    assert_eq!(full.len(), held.len());
    let total: u64 = held.iter().map(|p| p.0).sum();
    assert!(
        total <= 20_000 && total < full.iter().map(|p| p.0).sum::<u64>() / 4,
        "{total}"
    );
    for (a, b) in full.iter().zip(&held) {
        let off =
            a.1.iter()
                .zip(&b.1)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
        assert!(off < 0.02, "bounds moved by {off}");
    }
}

fn golden(n: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden/view")
        .join(format!("{n}.png"))
        .display()
        .to_string()
}

/// `antik view ARGS --out DIR/NAME.html`, which must succeed: the page's path.
fn view_page(dir: &Path, name: &str, args: &[&str]) -> String {
    let out = dir.join(format!("{name}.html"));
    let mut a = vec!["view"];
    a.extend(args);
    a.extend(["--out", s(&out)]);
    let (code, _, err) = run(&a);
    assert_eq!(code, Some(0), "{name}: {err}");
    out.display().to_string()
}

/// `antik ARGS`, which must succeed.
fn ok(args: &[&str]) {
    let (code, _, err) = run(args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
}

/// Solutions of the Puma with their targets; a path of the UR5; a free row and
/// one in a box.
fn motion_cases(dir: &Path) -> Vec<serde_json::Value> {
    let sols = dir.join("puma_solutions.csv");
    let poses = "data/poses/puma560_1000.csv";
    ok(&[
        "solve",
        "--robot",
        "puma560",
        "--poses",
        poses,
        "--out",
        s(&sols),
    ]);
    let p = view_page(
        dir,
        "solutions",
        &[
            "--robot",
            "puma560",
            "--solutions",
            s(&sols),
            "--poses",
            poses,
        ],
    );
    let mut cases = vec![
        serde_json::json!({"name": "solutions", "page": p, "golden": golden("solutions"), "slideTo": 500, "orbit": true}),
    ];
    let (poses, plan) = ur5_plan(dir, 40);
    let p = view_page(
        dir,
        "path",
        &["--robot", "ur5", "--path", s(&plan), "--poses", s(&poses)],
    );
    cases.push(
        serde_json::json!({"name": "path", "page": p, "golden": golden("path"), "slideTo": 39}),
    );
    let (spheres, world, two) = ur5_collision(dir);
    let p = view_page(
        dir,
        "collision",
        &[
            "--robot",
            "ur5",
            "--solutions",
            s(&two),
            "--spheres",
            s(&spheres),
            "--world",
            s(&world),
        ],
    );
    cases.push(
        serde_json::json!({"name": "collision", "page": p, "golden": golden("collision"),
        "slideTo": 1, "collideAt": 1, "freeAt": 0, "spheres": true}),
    );
    // `<!--<script>` in the title and an obstacle's name: the page still draws.
    let p = hostile_page(dir, &spheres, &world, &two);
    cases.push(serde_json::json!({"name": "hostile names", "page": p}));
    cases
}

/// The page of the UR5's two rows (`two`) among `world`'s box, spheres shown, with
/// the title [`HOSTILE_TITLE`] and [`hostile_world`]'s obstacle.
fn hostile_page(dir: &Path, spheres: &Path, world: &Path, two: &Path) -> String {
    let world = hostile_world(dir, world);
    view_page(
        dir,
        "hostile",
        &[
            "--robot",
            "ur5",
            "--solutions",
            s(two),
            "--spheres",
            s(spheres),
            "--world",
            s(&world),
            "--title",
            HOSTILE_TITLE,
        ],
    )
}

/// A title with `<!--<script>` (which, unescaped in the page's data, would swallow
/// the scripts after it).
const HOSTILE_TITLE: &str = "<!--<script>a page</script>";

/// A copy of `world` whose obstacle is named with `<!--<script>`.
fn hostile_world(dir: &Path, world: &Path) -> PathBuf {
    let w = dir.join("hostile_world.yml");
    let text = std::fs::read_to_string(world).unwrap();
    std::fs::write(
        &w,
        text.replace("crate:", "\"<!--<script>crate</script>\":"),
    )
    .unwrap();
    w
}

#[test]
fn names_that_open_html_comments_or_scripts_stay_in_the_data() {
    let dir = scratch_dir("view-hostile");
    let (spheres, world, two) = ur5_collision(&dir);
    let p = hostile_page(&dir, &spheres, &world, &two);
    let html = std::fs::read_to_string(p).unwrap();
    let start = html.find("id=\"antik-data\">").unwrap() + "id=\"antik-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    assert!(!html[start..end].contains('<'), "a `<` in the data block");
    // Three scripts: the data, three.js, the viewer.
    assert_eq!(html.matches("<script").count(), 3);
    let d = scene(&html);
    assert_eq!(d["title"], HOSTILE_TITLE);
    assert!(
        d.to_string().contains("<!--<script>crate</script>"),
        "the obstacle's name"
    );
}

/// A reach map of the UR5; a placement of the Panda at the shelf.
fn map_cases(dir: &Path) -> Vec<serde_json::Value> {
    let map = dir.join("ur5_map.npz");
    ok(&[
        "reach",
        "--robot",
        "ur5",
        "--resolution",
        "0.12",
        "--orientations",
        "10",
        "--out",
        s(&map),
    ]);
    let p = view_page(dir, "reach", &["--robot", "ur5", "--reach", s(&map)]);
    let mut cases = vec![
        serde_json::json!({"name": "reach", "page": p, "golden": golden("reach"), "robotPixels": 100, "legend": "orientations reached"}),
    ];
    let pmap = dir.join("panda_map.npz");
    ok(&[
        "reach",
        "--robot",
        "panda",
        "--resolution",
        "0.12",
        "--orientations",
        "12",
        "--out",
        s(&pmap),
    ]);
    let places = dir.join("places.npz");
    let shelf = [
        "--spheres",
        "data/robots/panda_spheres.yml",
        "--world",
        "data/worlds/shelf.yml",
    ];
    let tasks = "data/poses/shelf_grasps.csv";
    let mut a = vec![
        "place",
        "--robot",
        "panda",
        "--tasks",
        tasks,
        "--map",
        s(&pmap),
        "--region",
        "-0.3,0.6,-0.8,0.8",
        "--yaw-steps",
        "8",
        "--mount",
        "0,0,0.35,1,0,0,0",
        "--out",
        s(&places),
    ];
    a.extend(shelf);
    ok(&a);
    let mut a = vec!["--robot", "panda", "--place", s(&places), "--poses", tasks];
    a.extend(shelf);
    let p = view_page(dir, "place", &a);
    cases.push(serde_json::json!({"name": "place", "page": p, "golden": golden("place"), "slideTo": 20, "spheres": true, "legend": "share of tasks reached"}));
    cases
}

/// A mesh that cannot be read; the Panda's own meshes, where example-robot-data
/// is at hand.
fn mesh_cases(dir: &Path) -> Vec<serde_json::Value> {
    let urdf = broken_urdf(dir);
    let p = view_page(dir, "broken", &["--robot", s(&urdf), "--tip", "tip"]);
    let mut cases = vec![
        serde_json::json!({"name": "broken", "page": p, "warnings": ["link `arm`", "drawn as a box"]}),
    ];
    if let Some(data) = crate::meshes::robot_data() {
        let urdf = data.join("panda_description/urdf/panda.urdf");
        let q = dir.join("panda_q.csv");
        let tip = ["--robot", s(&urdf), "--tip", "panda_hand_tcp"];
        let mut a = vec!["sample"];
        a.extend(tip);
        a.extend(["--poses", "100", "--joints", "--out", s(&q)]);
        ok(&a);
        let pkg = format!("example-robot-data={}", data.parent().unwrap().display());
        let mut a = tip.to_vec();
        a.extend(["--solutions", s(&q), "--package-path", &pkg]);
        let p = view_page(dir, "panda", &a);
        cases.push(serde_json::json!({"name": "panda meshes", "page": p, "golden": golden("meshes"), "slideTo": 50}));
    }
    cases
}

/// Chromium, node and the test's node modules, or why not.
fn browser() -> Result<(), String> {
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    if !Path::new(&chromium).is_file() {
        return Err(format!("no Chromium at {chromium}"));
    }
    let node = std::process::Command::new("node").arg("--version").output();
    if node.map(|o| !o.status.success()).unwrap_or(true) {
        return Err("no node".into());
    }
    let modules =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser/node_modules/playwright-core");
    if !modules.is_dir() {
        return Err("no tests/browser/node_modules (run `npm ci --prefix tests/browser`)".into());
    }
    Ok(())
}

#[test]
fn every_kind_of_view_draws_in_chromium() {
    if let Err(why) = browser() {
        if std::env::var("REQUIRE_BROWSER").is_ok_and(|v| v == "1") {
            panic!("REQUIRE_BROWSER=1 but {why}");
        }
        eprintln!("skipped: {why}");
        return;
    }
    let dir = scratch_dir("view-browser");
    let mut cases = motion_cases(&dir);
    cases.extend(map_cases(&dir));
    cases.extend(mesh_cases(&dir));
    let file = dir.join("cases.json");
    std::fs::write(&file, serde_json::to_string_pretty(&cases).unwrap()).unwrap();
    let out = std::process::Command::new("node")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser/view.mjs"))
        .arg(&file)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{log}");
    assert!(out.status.success(), "{log}");
}
