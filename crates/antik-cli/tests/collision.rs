//! Collision-aware IK: clearances by hand, scenes solved collision-free, the
//! clearance reported alike by the library and the command line, bad files.

use antik::{Backend, Collision, Robot, Solver, Status};
use antik_cli::bench::SplitMix64;
use glam::DAffine3;
use std::process::Command;

fn antik(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_antik"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("antik-collision-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn scene(robot: &Robot, spheres: &str, world: &str) -> Collision {
    Collision::from_files(robot, spheres.as_ref(), Some(std::path::Path::new(world))).unwrap()
}

/// Targets of random collision-free configurations.
fn free_targets(robot: &Robot, c: &Collision, n: usize, seed: u64) -> Vec<DAffine3> {
    let mut rng = SplitMix64(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let q: Vec<f64> = robot
            .limits()
            .iter()
            .map(|[lo, hi]| rng.range(*lo, *hi))
            .collect();
        if c.is_free(robot, &q).unwrap() {
            out.push(robot.fk(&q).unwrap());
        }
    }
    out
}

#[test]
fn clearance_by_hand_against_a_rotated_box() {
    // One sphere (r = 0.05) at the PUMA 560's link 6 origin, which at q = 0 is the
    // FK position (the PUMA has no tool); a 0.2 m cube 0.5 m beyond it along x,
    // turned 45° about z: its nearest edge is 0.1·√2 from its centre.
    let robot = Robot::builtin("puma560").unwrap();
    let q = [0.0; 6];
    let t = robot.fk(&q).unwrap().translation;
    let spheres = "collision_spheres:\n  link6:\n    - {center: [0, 0, 0], radius: 0.05}\n";
    let h = std::f64::consts::FRAC_PI_8;
    let world = format!(
        "cuboid:\n  crate: {{dims: [0.2, 0.2, 0.2], pose: [{}, {}, {}, {}, 0, 0, {}]}}\n",
        t.x + 0.5,
        t.y,
        t.z,
        h.cos(),
        h.sin()
    );
    let c = Collision::from_yaml(&robot, spheres, "s.yml", Some((&world, "w.yml"))).unwrap();
    let k = c.clearance(&robot, &q).unwrap().unwrap();
    let want = 0.5 - 0.1 * 2f64.sqrt() - 0.05;
    assert!((k.distance - want).abs() < 1e-9, "{k:?}, want {want}");
    assert_eq!((k.link.as_str(), k.other.as_str()), ("link6", "crate"));
    assert!(c.is_free(&robot, &q).unwrap());
    // Moved 0.1 from its centre, inside: the signed distance is to the nearest
    // faces, 0.1 − 0.1/√2 away (the point is at (1, −1)·0.1/√2 in the box frame).
    let inside = world.replace(&format!("{}, ", t.x + 0.5), &format!("{}, ", t.x + 0.1));
    let c = Collision::from_yaml(&robot, spheres, "s.yml", Some((&inside, "w.yml"))).unwrap();
    let k = c.clearance(&robot, &q).unwrap().unwrap();
    let want = -(0.1 - 0.1 / 2f64.sqrt()) - 0.05;
    assert!((k.distance - want).abs() < 1e-9, "{k:?}, want {want}");
    assert!(!c.is_free(&robot, &q).unwrap());
}

#[test]
fn a_base_inside_an_obstacle_collides_in_every_configuration() {
    // A table the base stands in: every configuration collides with it.
    let robot = Robot::builtin("ur5").unwrap();
    let spheres = "collision_spheres:\n  base:\n    - {center: [0, 0, 0], radius: 0.1}\n  link6:\n    - {center: [0, 0, 0], radius: 0.05}\n";
    let world = "cuboid:\n  table: {dims: [1, 1, 0.1], pose: [0, 0, 0, 1, 0, 0, 0]}\n";
    let c = Collision::from_yaml(&robot, spheres, "s.yml", Some((world, "w.yml"))).unwrap();
    let q = [0.0, -1.2, 1.0, 0.0, 0.0, 0.0];
    let k = c.clearance(&robot, &q).unwrap().unwrap();
    assert_eq!(
        (k.link.as_str(), k.other.as_str()),
        ("base", "table"),
        "{k:?}"
    );
    assert!((k.distance + 0.15).abs() < 1e-12, "{k:?}");
    assert!(!c.is_free(&robot, &q).unwrap());
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .collision(&c)
        .max_iter(4)
        .build()
        .unwrap();
    let fixed = solver.fixed_clearance().unwrap();
    assert_eq!(
        (fixed.link.as_str(), fixed.other.as_str()),
        ("base", "table")
    );
    assert!(fixed.distance < 0.0);
    let out = solver.solve(&[robot.fk(&q).unwrap()]).unwrap();
    assert_eq!(out[0].status, Status::Collision, "{:?}", out[0]);
    // The command line says so, names both, and counts the rows in collision.
    let (s, w, p, o) = (
        tmp("base-s.yml"),
        tmp("base-w.yml"),
        tmp("base-p.csv"),
        tmp("base-o.csv"),
    );
    std::fs::write(&s, spheres).unwrap();
    std::fs::write(&w, world).unwrap();
    let t = robot.fk(&q).unwrap();
    let r = glam::DQuat::from_mat3(&t.matrix3);
    std::fs::write(
        &p,
        format!(
            "id,x,y,z,qw,qx,qy,qz\n0,{},{},{},{},{},{},{}\n",
            t.translation.x, t.translation.y, t.translation.z, r.w, r.x, r.y, r.z
        ),
    )
    .unwrap();
    let args = [
        "solve",
        "--robot",
        "ur5",
        "--spheres",
        s.to_str().unwrap(),
        "--world",
        w.to_str().unwrap(),
    ];
    let (code, _, err) = antik(
        &[
            &args[..],
            &[
                "--poses",
                p.to_str().unwrap(),
                "--out",
                o.to_str().unwrap(),
                "--max-iter",
                "4",
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("link `base` is inside obstacle `table`"),
        "{err}"
    );
    assert!(
        err.contains("0/1 converged (0.00%), 1 in collision"),
        "{err}"
    );
    let (code, out, err) = antik(&[
        "clearance",
        "--robot",
        "ur5",
        "--spheres",
        s.to_str().unwrap(),
        "--world",
        w.to_str().unwrap(),
        "--q",
        "0,-1.2,1,0,0,0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("false") && out.contains("table"), "{out}");
}

#[test]
fn the_links_no_joint_moves_count_in_the_clearance() {
    // The Panda's spheres in the cubby, whose floor is 1 cm below the base's
    // spheres: every clearance is the smallest of every sphere's exact distance to
    // every obstacle (parry3d-f64), the base's included.
    use parry3d_f64::query::PointQuery;
    let robot = Robot::builtin("panda").unwrap();
    let c = scene(
        &robot,
        "data/robots/panda_spheres.yml",
        "data/worlds/cubby.yml",
    )
    .without_self_collision();
    let world: serde_json::Value =
        serde_saphyr::from_str(&std::fs::read_to_string("data/worlds/cubby.yml").unwrap()).unwrap();
    let boxes: Vec<(parry3d_f64::shape::Cuboid, parry3d_f64::math::Pose)> = world["cuboid"]
        .as_object()
        .unwrap()
        .values()
        .map(|b| {
            let d: Vec<f64> = b["dims"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let p: Vec<f64> = b["pose"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            assert_eq!(&p[3..], [1.0, 0.0, 0.0, 0.0]);
            (
                parry3d_f64::shape::Cuboid::new(parry3d_f64::math::Vector::new(
                    d[0] / 2.0,
                    d[1] / 2.0,
                    d[2] / 2.0,
                )),
                parry3d_f64::math::Pose::from_translation(parry3d_f64::math::Vector::new(
                    p[0], p[1], p[2],
                )),
            )
        })
        .collect();
    let mut rng = SplitMix64(41);
    let (mut base_closest, mut rows) = (0, 0);
    while rows < 300 {
        let q: Vec<f64> = robot
            .limits()
            .iter()
            .map(|[lo, hi]| rng.range(*lo, *hi))
            .collect();
        let mut want = f64::INFINITY;
        let mut link = String::new();
        for s in c.spheres_at(&robot, &q).unwrap() {
            let p = parry3d_f64::math::Vector::new(s.center[0], s.center[1], s.center[2]);
            let floor = s.center[2] + 0.07;
            let boxed = boxes
                .iter()
                .map(|(b, at)| {
                    // Signed: negative inside.
                    let proj = b.project_point(at, p, false);
                    let d = (proj.point - p).length();
                    if proj.is_inside { -d } else { d }
                })
                .fold(f64::INFINITY, f64::min);
            let d = boxed.min(floor) - s.radius;
            if d < want {
                (want, link) = (d, s.link);
            }
        }
        let got = c.clearance(&robot, &q).unwrap().unwrap();
        assert!(
            (got.distance - want).abs() < 1e-9,
            "q {q:?}: {got:?}, want {want} ({link})"
        );
        base_closest += (link == "base") as usize;
        rows += 1;
    }
    assert!(base_closest > 0, "the base was never the closest");
}

#[test]
fn scenes_are_solved_collision_free_where_plain_ik_collides() {
    let robot = Robot::builtin("ur5").unwrap();
    let c = scene(
        &robot,
        "data/robots/ur5_spheres.yml",
        "data/worlds/table_boxes.yml",
    );
    let targets = free_targets(&robot, &c, 60, 5);
    let plain = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .build()
        .unwrap();
    let aware = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .collision(&c)
        .build()
        .unwrap();
    let colliding = plain
        .solve(&targets)
        .unwrap()
        .iter()
        .filter(|o| o.status == Status::Converged)
        .filter(|o| !c.is_free(&robot, &o.solutions[0].q).unwrap())
        .count();
    // Measured: about 3 in 10 of the UR5's plain answers collide in this scene.
    assert!(colliding >= 6, "{colliding} of 60 plain answers collide");
    let outcomes = aware.solve(&targets).unwrap();
    let mut ok = 0;
    for (o, t) in outcomes.iter().zip(&targets) {
        if o.status != Status::Converged {
            continue;
        }
        ok += 1;
        let s = &o.solutions[0];
        assert!(c.is_free(&robot, &s.q).unwrap(), "{:?}", s.q);
        assert!(robot.within_limits(&s.q));
        let k = s.clearance.as_ref().expect("a clearance with a model");
        let again = c.clearance(&robot, &s.q).unwrap().unwrap();
        assert!((k.distance - again.distance).abs() < 1e-9);
        assert!(k.distance >= 0.0);
        let p = robot.fk(&s.q).unwrap().translation;
        assert!((p - t.translation).length() < 1e-5);
    }
    // Every target has a collision-free solution by construction.
    assert!(ok >= 57, "{ok} of 60 collision-free");
}

#[test]
fn an_enclosed_target_gets_status_collision() {
    // A ball around the tool's position: every solution puts the tool in it.
    let robot = Robot::builtin("panda").unwrap();
    let q = [0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.5];
    let t = robot.fk(&q).unwrap();
    let p = t.translation;
    let spheres = "collision_spheres:\n  tool:\n    - {center: [0, 0, 0], radius: 0.02}\n";
    let world = format!(
        "sphere:\n  ball: {{radius: 0.05, position: [{}, {}, {}]}}\n",
        p.x, p.y, p.z
    );
    let c = Collision::from_yaml(&robot, spheres, "s.yml", Some((&world, "w.yml"))).unwrap();
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .collision(&c)
        .build()
        .unwrap();
    let o = &solver.solve(&[t]).unwrap()[0];
    assert_eq!(o.status, Status::Collision, "{o:?}");
    assert!(!o.solutions[0].converged);
    assert!(o.solutions[0].clearance.as_ref().unwrap().distance < 0.0);
}

#[test]
fn the_command_line_agrees_with_the_library() {
    let robot = Robot::builtin("panda").unwrap();
    let (s, w) = ("data/robots/panda_spheres.yml", "data/worlds/cubby.yml");
    let poses = tmp("cubby_poses.csv");
    let out = tmp("cubby_solutions.csv");
    let (code, _, err) = antik(&[
        "sample",
        "--robot",
        "panda",
        "--poses",
        "40",
        "--seed",
        "3",
        "--spheres",
        s,
        "--world",
        w,
        "--joints",
        "--out",
        poses.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // The sampled configurations are collision-free.
    let (code, table, err) = antik(&[
        "clearance",
        "--robot",
        "panda",
        "--spheres",
        s,
        "--world",
        w,
        "--joints",
        poses.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(table.lines().count(), 41);
    assert!(
        table.lines().skip(1).all(|l| l.ends_with(",true")),
        "{table}"
    );
    let (code, _, err) = antik(&[
        "solve",
        "--robot",
        "panda",
        "--poses",
        poses.to_str().unwrap(),
        "--spheres",
        s,
        "--world",
        w,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let c = scene(&robot, s, w);
    let mut rdr = csv::Reader::from_path(&out).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let (cl, st) = (col("clearance"), col("status"));
    let qs: Vec<usize> = (1..=7).map(|k| col(&format!("q{k}"))).collect();
    let mut rows = 0;
    for r in rdr.records() {
        let r = r.unwrap();
        rows += 1;
        let q: Vec<f64> = qs.iter().map(|&k| r[k].parse().unwrap()).collect();
        let k = c.clearance(&robot, &q).unwrap().unwrap();
        let written: f64 = r[cl].parse().unwrap();
        assert!((written - k.distance).abs() < 1e-9, "{written} vs {k:?}");
        assert_eq!(
            &r[st] == "ok",
            c.is_free(&robot, &q).unwrap() && written >= 0.0
        );
    }
    assert_eq!(rows, 40);
}

#[test]
fn bad_collision_files_and_options_exit_non_zero_naming_them() {
    let bad = tmp("bad_spheres.yml");
    std::fs::write(
        &bad,
        "collision_spheres:\n  link3:\n    - {center: [0, 0], radius: 0.1}\n",
    )
    .unwrap();
    let b = bad.to_str().unwrap();
    let world = tmp("bad_world.yml");
    std::fs::write(
        &world,
        "cuboid:\n  t: {dims: [1, -1, 1], pose: [0, 0, 0, 1, 0, 0, 0]}\n",
    )
    .unwrap();
    let w = world.to_str().unwrap();
    let poses = "data/poses/puma560_1000.csv";
    let ok = "data/robots/panda_spheres.yml";
    let q = "--q 0,0,0,-1,0,1,0";
    for (args, code, needles) in [
        (
            format!("clearance --robot panda --spheres {b} {q}"),
            3,
            vec!["bad_spheres.yml", "link3[0].center"],
        ),
        (
            format!("clearance --robot panda --spheres {ok} --world {w} {q}"),
            3,
            vec!["bad_world.yml", "t.dims[1]"],
        ),
        // Spheres for another robot: its links are not on this chain.
        (
            format!("solve --robot puma560 --poses {poses} --spheres {ok} --out -"),
            3,
            vec!["panda_spheres.yml", "not on the chain"],
        ),
        (
            format!("solve --robot puma560 --poses {poses} --prefer clearance --out -"),
            2,
            vec!["clearance", "spheres"],
        ),
        (
            format!("clearance --robot panda --spheres {ok} --q 0,0,0,nan,0,1,0"),
            2,
            vec!["joint 4"],
        ),
        (
            "clearance --robot panda --spheres /dev/null --q 0,0,0,0,0,1,0".to_string(),
            3,
            vec!["/dev/null", "not a regular file"],
        ),
    ] {
        let args: Vec<&str> = args.split_whitespace().collect();
        let (got, _, err) = antik(&args);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(got, code, "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: `{err}` should name `{n}`");
        }
    }
}

#[test]
fn render_draws_every_sphere_in_three_views_and_marks_collisions() {
    let robot = Robot::builtin("panda").unwrap();
    let (s, w) = (
        "data/robots/panda_spheres.yml",
        "data/worlds/table_boxes.yml",
    );
    let c = scene(&robot, s, w);
    let out = tmp("scene.svg");
    let o = out.to_str().unwrap();
    for (q, collides) in [
        ("0,-0.3,0,-2.2,0,2.0,0.8", false),
        ("0,1.7,0,-0.1,0,2.0,0.8", true),
    ] {
        let qv: Vec<f64> = q.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(c.is_free(&robot, &qv).unwrap(), !collides, "{q}");
        let placed = c.spheres_at(&robot, &qv).unwrap();
        assert_eq!(placed.iter().any(|p| p.collides), collides);
        let (code, _, err) = antik(&[
            "render",
            "--robot",
            "panda",
            "--spheres",
            s,
            "--world",
            w,
            "--q",
            q,
            "--out",
            o,
        ]);
        assert_eq!(code, 0, "{err}");
        let svg = std::fs::read_to_string(&out).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
        // A filled disc and its outline per sphere and view.
        assert_eq!(svg.matches("<circle").count(), 6 * placed.len());
        assert_eq!(svg.contains("stroke=\"#FF0000\""), collides);
        assert!(svg.contains(if collides {
            "in collision"
        } else {
            "collision-free"
        }));
    }
    let (code, _, err) = antik(&[
        "render",
        "--robot",
        "panda",
        "--spheres",
        s,
        "--q",
        "0,0",
        "--out",
        o,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("7 joints"), "{err}");
}

const PUMA_URDF: &str = "data/robots/puma560.urdf";

/// A point of a link's frame at joints `q`, by the FK of the chain cut at that link.
fn on_link(link: &str, joints: usize, q: &[f64], p: [f64; 3]) -> [f64; 3] {
    let cut = Robot::from_urdf(PUMA_URDF, "link0", link).unwrap();
    assert_eq!(cut.dof(), joints);
    let f = cut.fk(&q[..joints]).unwrap();
    f.transform_point3(glam::DVec3::from(p)).to_array()
}

#[test]
fn spheres_made_from_urdf_primitives_hold_them_where_the_links_are() {
    // The bundled PUMA URDF: a box on link2 (0.58 × 0.14 × 0.16 at (0.2159, 0, 0.1)),
    // a ball on link3 (r 0.08 at (0.0203, 0, 0.15)), a mesh on link6 (a closed
    // cylinder, r 0.04, length 0.06, at (0, 0, 0.03), found as package `puma`).
    let robot = Robot::load(PUMA_URDF, None, None).unwrap();
    assert!(Collision::has_geometry(&robot));
    assert!(!Collision::has_geometry(
        &Robot::builtin("puma560").unwrap()
    ));
    let opts = Collision::geometry_options(&robot);
    let (yaml, notes, reports) = Collision::geometry_yaml(&robot, &opts, 200, "test").unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    let flange = reports.iter().find(|r| r.link == "link6").unwrap();
    assert!(flange.mesh_spheres > 0 && flange.primitive_spheres == 0 && flange.triangles == 96);
    let c = Collision::from_yaml(&robot, &yaml, "gen.yml", None).unwrap();
    let mut rng = SplitMix64(5);
    for _ in 0..20 {
        let q: Vec<f64> = robot
            .limits()
            .iter()
            .map(|[lo, hi]| rng.range(*lo, *hi))
            .collect();
        let placed = c.spheres_at(&robot, &q).unwrap();
        let of = |link: &'static str| placed.iter().filter(move |s| s.link == link);
        // The ball is one sphere, exactly.
        let ball = on_link("link3", 3, &q, [0.0203, 0.0, 0.15]);
        let s: Vec<_> = of("link3").collect();
        assert_eq!(s.len(), 1);
        assert!(
            (0..3).all(|k| (s[0].center[k] - ball[k]).abs() < 1e-5)
                && (s[0].radius - 0.08).abs() < 1e-6
        );
        // Whether point `p` lies in a sphere of `link` (within `tol`).
        let held = |link: &'static str, p: [f64; 3], tol: f64| {
            of(link).any(|s| {
                let d = (0..3).map(|k| (p[k] - s.center[k]).powi(2)).sum::<f64>();
                d.sqrt() <= s.radius + tol
            })
        };
        // Every sampled point of the box is inside a sphere of link2, and no sphere
        // of link2 reaches more than 0.02 (+ the file's rounding) beyond the box.
        for _ in 0..200 {
            let l = [
                rng.range(-0.29, 0.29) + 0.2159,
                rng.range(-0.07, 0.07),
                rng.range(-0.08, 0.08) + 0.1,
            ];
            let p = on_link("link2", 2, &q, l);
            assert!(
                held("link2", p, 2e-6),
                "{l:?} of the box not covered at {q:?}"
            );
        }
        // Every sampled point of the flange's mesh (a 24-sided prism in the
        // cylinder of radius 0.04: its sides, and discs inside its caps) is inside
        // a sphere of link6.
        let seg = std::f64::consts::TAU / 24.0;
        let apothem = 0.04 * (seg / 2.0).cos();
        for k in 0..200 {
            let a = std::f64::consts::TAU * rng.range(0.0, 1.0);
            let side = apothem / ((a % seg) - seg / 2.0).cos();
            let (ring, z) = match k % 3 {
                0 => (side, rng.range(-0.03, 0.03)),
                1 => (rng.range(0.0, apothem), 0.03),
                _ => (rng.range(0.0, apothem), -0.03),
            };
            let l = [ring * a.cos(), ring * a.sin(), z + 0.03];
            let p = on_link("link6", 6, &q, l);
            assert!(
                held("link6", p, 1e-9),
                "{l:?} of the flange not covered at {q:?}"
            );
        }
    }
}

#[test]
fn a_world_without_spheres_takes_them_from_the_urdf() {
    let poses = tmp("urdf-world-poses.csv");
    let (out, spheres) = (tmp("urdf-world.csv"), tmp("urdf-world-spheres.yml"));
    let world = "data/worlds/table_boxes.yml";
    let p = poses.to_str().unwrap();
    let (code, _, err) = antik(&[
        "sample", "--robot", PUMA_URDF, "--poses", "200", "--world", world, "--out", p,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        !err.contains("not covered") && !err.contains("warning"),
        "the flange's mesh is fitted, nothing skipped: {err}"
    );
    let o = out.to_str().unwrap();
    let (code, _, err) = antik(&[
        "solve", "--robot", PUMA_URDF, "--poses", p, "--world", world, "--out", o,
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let head = rows.headers().unwrap().clone();
    let (st, cl) = (
        head.iter().position(|h| h == "status").unwrap(),
        head.iter().position(|h| h == "clearance").unwrap(),
    );
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    assert_eq!(recs.len(), 200);
    assert!(
        recs.iter()
            .all(|r| &r[st] == "ok" && r[cl].parse::<f64>().unwrap() >= 0.0)
    );
    // The same model, written out by `antik spheres`, gives the same clearances.
    let s = spheres.to_str().unwrap();
    let (code, _, err) = antik(&["spheres", "--robot", PUMA_URDF, "--out", s]);
    assert_eq!(code, 0, "{err}");
    let robot = Robot::load(PUMA_URDF, None, None).unwrap();
    let c = scene(&robot, s, world);
    let qs: Vec<usize> = head
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with('q'))
        .map(|(i, _)| i)
        .collect();
    for r in recs.iter().take(50) {
        let q: Vec<f64> = qs.iter().map(|&i| r[i].parse().unwrap()).collect();
        let want = c.clearance(&robot, &q).unwrap().unwrap().distance;
        assert!((want - r[cl].parse::<f64>().unwrap()).abs() < 1e-6);
    }
}

#[test]
fn bad_urdf_primitives_and_robots_without_them_are_named() {
    let world = "data/worlds/table_boxes.yml";
    let urdf = std::fs::read_to_string(PUMA_URDF).unwrap();
    let bad = tmp("bad-primitive.urdf");
    std::fs::write(
        &bad,
        urdf.replace("<sphere radius=\"0.08\"/>", "<sphere radius=\"-0.08\"/>"),
    )
    .unwrap();
    let o = tmp("bad-primitive.csv");
    let (code, _, err) = antik(&[
        "solve",
        "--robot",
        bad.to_str().unwrap(),
        "--poses",
        "data/poses/puma560_1000.csv",
        "--world",
        world,
        "--out",
        o.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("link3") && err.contains("collision 1") && err.contains("radius -0.08"),
        "{err}"
    );
    assert!(!o.exists());
    let (code, _, err) = antik(&[
        "spheres",
        "--robot",
        "ur5",
        "--from",
        "collision",
        "--out",
        "-",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("no <collision>"), "{err}");
    let (code, _, err) = antik(&[
        "spheres",
        "--robot",
        PUMA_URDF,
        "--max-error",
        "0",
        "--out",
        "-",
    ]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn with_the_world_in_the_kernel_both_backends_solve_collision_free() {
    let robot = Robot::builtin("ur5").unwrap();
    let c = scene(
        &robot,
        "data/robots/ur5_spheres.yml",
        "data/worlds/ten_boxes.yml",
    );
    let targets = free_targets(&robot, &c, 40, 9);
    let mut backends = vec![Backend::Cpu];
    if crate::support::gpu().is_some() {
        backends.push(Backend::Gpu);
    }
    for b in backends {
        let s = Solver::builder(&robot)
            .backend(b)
            .collision(&c)
            .kernel_collision(true)
            .build()
            .unwrap();
        let out = s.solve(&targets).unwrap();
        let ok = out.iter().filter(|o| o.status == Status::Converged).count();
        assert!(ok >= 39, "{b:?}: {ok} of 40 collision-free");
        for o in out.iter().filter(|o| o.status == Status::Converged) {
            assert!(c.is_free(&robot, &o.solutions[0].q).unwrap());
        }
    }
}

#[test]
fn models_and_worlds_are_bounded() {
    let robot = Robot::builtin("ur5").unwrap();
    let mut spheres = String::from("collision_spheres:\n  link3:\n");
    for k in 0..4097 {
        spheres += &format!(
            "    - {{center: [0, 0, {}], radius: 0.01}}\n",
            k as f64 * 1e-4
        );
    }
    let e = Collision::from_yaml(&robot, &spheres, "many.yml", None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("many.yml") && e.contains("more than 4096 spheres"),
        "{e}"
    );
    let one = "collision_spheres:\n  link3:\n    - {center: [0, 0, 0], radius: 0.05}\n";
    let mut world = String::from("sphere:\n");
    for k in 0..4097 {
        world += &format!(
            "  s{k}: {{radius: 0.01, position: [5, 5, {}]}}\n",
            k as f64 * 1e-3
        );
    }
    let e = Collision::from_yaml(&robot, one, "s.yml", Some((&world, "crowd.yml")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("crowd.yml") && e.contains("more than 4096 obstacles"),
        "{e}"
    );
    // A primitive cover that would need more spheres than a model may hold.
    let urdf = std::fs::read_to_string(PUMA_URDF).unwrap();
    let r = Robot::from_urdf_str(&urdf, Some("link0"), Some("tool"), "puma.urdf").unwrap();
    let mut opts = Collision::geometry_options(&r);
    opts.primitive_error = 0.003;
    let e = Collision::geometry_yaml(&r, &opts, 10, "")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("puma.urdf") && e.contains("allow a larger error"),
        "{e}"
    );
}

#[test]
fn a_world_built_in_rust_equals_its_file() {
    use antik::Obstacle;
    use glam::{DAffine3, DQuat, DVec3};
    let robot = Robot::builtin("ur5").unwrap();
    let spheres = std::fs::read_to_string("data/robots/ur5_spheres.yml").unwrap();
    let world = "cuboid:\n  crate: {dims: [0.2, 0.3, 0.4], pose: [0.5, 0.1, 0.2, 0.9238795, 0, 0, 0.3826834]}\n\
                 sphere:\n  ball: {radius: 0.1, position: [0.3, -0.4, 0.5]}\n\
                 cylinder:\n  can: {radius: 0.05, height: 0.3, pose: [-0.4, 0.2, 0.15, 1, 0, 0, 0]}\n\
                 halfspace:\n  floor: {normal: [0, 0, 2], point: [0, 0, -0.07]}\n";
    let from_file =
        Collision::from_yaml(&robot, &spheres, "s.yml", Some((world, "w.yml"))).unwrap();
    let pose = |x: f64, y: f64, z: f64, q: DQuat| {
        DAffine3::from_rotation_translation(q, DVec3::new(x, y, z))
    };
    let built = Collision::from_yaml(&robot, &spheres, "s.yml", None)
        .unwrap()
        .with_obstacle(
            "crate",
            Obstacle::Cuboid {
                dims: [0.2, 0.3, 0.4],
                pose: pose(
                    0.5,
                    0.1,
                    0.2,
                    DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4),
                ),
            },
        )
        .unwrap()
        .with_obstacle(
            "ball",
            Obstacle::Sphere {
                position: [0.3, -0.4, 0.5],
                radius: 0.1,
            },
        )
        .unwrap()
        .with_obstacle(
            "can",
            Obstacle::Cylinder {
                radius: 0.05,
                height: 0.3,
                pose: pose(-0.4, 0.2, 0.15, DQuat::IDENTITY),
            },
        )
        .unwrap()
        .with_obstacle(
            "floor",
            Obstacle::HalfSpace {
                normal: [0.0, 0.0, 1.0],
                point: [0.0, 0.0, -0.07],
            },
        )
        .unwrap();
    let mut rng = SplitMix64(12);
    for _ in 0..200 {
        let q: Vec<f64> = robot
            .limits()
            .iter()
            .map(|[lo, hi]| rng.range(*lo, *hi))
            .collect();
        let (a, b) = (
            from_file.clearance(&robot, &q).unwrap().unwrap(),
            built.clearance(&robot, &q).unwrap().unwrap(),
        );
        assert!(
            (a.distance - b.distance).abs() < 1e-6,
            "{} vs {}",
            a.distance,
            b.distance
        );
        assert_eq!((a.link, a.other), (b.link, b.other));
    }
    let base = Collision::from_yaml(&robot, &spheres, "s.yml", None).unwrap();
    let e = base
        .with_obstacle(
            "thin",
            Obstacle::Sphere {
                position: [0.0; 3],
                radius: -1.0,
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("thin.radius") && e.contains("positive"), "{e}");
    let sheared =
        DAffine3::from_cols_array(&[1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let e = base
        .with_obstacle(
            "bent",
            Obstacle::Cuboid {
                dims: [0.1; 3],
                pose: sheared,
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("bent.pose"), "{e}");
}

/// The distance from `p` to the segment from `a` to `b`.
fn to_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let e = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let t = if dd > 0.0 {
        ((e[0] * d[0] + e[1] * d[1] + e[2] * d[2]) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = [e[0] - t * d[0], e[1] - t * d[1], e[2] - t * d[2]];
    (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
}

#[test]
fn spheres_along_the_links_cover_every_link_a_prismatic_boom_too() {
    // At random joints inside the limits, every point of every segment between
    // consecutive link origins lies inside one of the model's spheres (the
    // Stanford arm's boom slides along its prismatic joint 3).
    for name in ["stanford", "puma560", "panda", "ur5", "paper"] {
        let robot = Robot::builtin(name).unwrap();
        let chain = antik_core::robot::builtin(name).unwrap();
        let r = if name == "paper" { 6.0 } else { 0.06 };
        let yaml = Collision::spheres_yaml(&robot, r, 50, "test").unwrap();
        let c = Collision::from_yaml(&robot, &yaml, "s.yml", None).unwrap();
        let mut rng = SplitMix64(5);
        for _ in 0..200 {
            let q: Vec<f64> = robot
                .limits()
                .iter()
                .map(|[lo, hi]| rng.range(*lo, *hi))
                .collect();
            let spheres = c.spheres_at(&robot, &q).unwrap();
            let frames = chain.link_frames(&q);
            for w in frames.windows(2) {
                for k in 0..=20 {
                    let t = k as f64 / 20.0;
                    let p: [f64; 3] =
                        std::array::from_fn(|i| w[0].t[i] + (w[1].t[i] - w[0].t[i]) * t);
                    let inside = spheres
                        .iter()
                        .any(|s| to_segment(p, s.center, s.center) <= s.radius * (1.0 + 1e-9));
                    assert!(inside, "{name}: {p:?} at q = {q:?} is in no sphere");
                }
            }
        }
    }
    // A radius so small the model would be huge, or above the files' bound: refused
    // before anything is made, exit 2.
    for r in ["1e-6", "2e4"] {
        let t0 = std::time::Instant::now();
        let (code, _, err) = antik(&[
            "spheres", "--robot", "stanford", "--from", "links", "--radius", r, "--out", "-",
        ]);
        assert_eq!(code, 2, "{r}: {err}");
        assert!(err.contains("radius"), "{err}");
        assert!(t0.elapsed().as_secs() < 60);
    }
}

#[test]
fn sphere_files_come_from_one_rule_whose_errors_name_the_option() {
    // Collision::sphere_file is what `antik spheres` writes, to the byte; its default
    // comment names the command that makes the same file.
    let robot = Robot::builtin("stanford").unwrap();
    let opts = antik::SphereOptions {
        from: antik::SphereSource::Links,
        radius: 0.05,
        samples: 300,
        ..Default::default()
    };
    let file = Collision::sphere_file(&robot, &opts).unwrap();
    assert_eq!(file.from, antik::SphereSource::Links);
    let (code, out, err) = antik(&[
        "spheres",
        "--robot",
        "stanford",
        "--from",
        "links",
        "--radius",
        "0.05",
        "--samples",
        "300",
        "--out",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(file.yaml, out);
    // The built-in has no geometry: auto is the links.
    let auto = antik::SphereOptions {
        radius: 0.05,
        samples: 300,
        ..Default::default()
    };
    assert_eq!(Collision::sphere_file(&robot, &auto).unwrap().yaml, out);
    for (opts, name) in [
        (
            antik::SphereOptions {
                radius: -1.0,
                ..Default::default()
            },
            "radius",
        ),
        (
            antik::SphereOptions {
                max_error: Some(f64::NAN),
                ..Default::default()
            },
            "max_error",
        ),
        (
            antik::SphereOptions {
                samples: 0,
                ..Default::default()
            },
            "samples",
        ),
        (
            antik::SphereOptions {
                srdf: Some("x.srdf".into()),
                ..Default::default()
            },
            "srdf",
        ),
    ] {
        match Collision::sphere_file(&robot, &opts) {
            Err(antik::Error::Parameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    assert_eq!("meshes".parse(), Ok(antik::SphereSource::Geometry));
    assert!("mesh".parse::<antik::SphereSource>().is_err());
    // The command line words them with its flags, exit 2.
    for (args, says) in [
        (vec!["--samples", "0"], "--samples 0: must be at least 1"),
        (
            vec!["--max-error", "0"],
            "--max-error 0: must be a positive length",
        ),
        (
            vec!["--srdf", "x.srdf"],
            "--srdf x.srdf: applies to spheres from the URDF's geometry",
        ),
    ] {
        let mut a = vec!["spheres", "--robot", "stanford", "--out", "-"];
        a.extend(args);
        let (code, _, err) = antik(&a);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(says), "{err}");
    }
}

#[test]
fn a_solver_s_clearance_is_its_collision_model_s() {
    let robot = Robot::builtin("ur5").unwrap();
    let c = Collision::from_files(
        &robot,
        "data/robots/ur5_spheres.yml".as_ref(),
        Some("data/worlds/table_boxes.yml".as_ref()),
    )
    .unwrap();
    let solver = Solver::builder(&robot).collision(&c).build().unwrap();
    let plain = Solver::builder(&robot).build().unwrap();
    assert!(solver.has_collision() && !plain.has_collision());
    let mut rng = SplitMix64(3);
    let (mut free, mut hit) = (0, 0);
    for _ in 0..100 {
        let q = antik_cli::bench::random_q(robot.chain(), &mut rng);
        assert_eq!(
            solver.clearance(&q).unwrap(),
            c.clearance(&robot, &q).unwrap()
        );
        let f = solver.is_free(&q).unwrap();
        assert_eq!(f, c.is_free(&robot, &q).unwrap());
        // The one-pass check says the same as the two calls.
        let both = (c.clearance(&robot, &q).unwrap(), f);
        assert_eq!(solver.check(&q).unwrap(), both);
        assert_eq!(c.check(&robot, &q).unwrap(), both);
        if f {
            free += 1
        } else {
            hit += 1
        }
        assert_eq!(plain.clearance(&q).unwrap(), None);
        assert!(plain.is_free(&q).unwrap());
    }
    assert!(free > 0 && hit > 0, "{free} free, {hit} colliding");
    let e = solver.clearance(&[0.0; 5]).unwrap_err().to_string();
    assert!(e.contains("`q`") && e.contains("5 values"), "{e}");
    assert!(
        solver
            .is_free(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0])
            .is_err()
    );
}

#[test]
fn curobo_sphere_files_say_what_they_mean() {
    let robot = Robot::builtin("panda").unwrap();
    let parse = |text: &str| Collision::from_yaml(&robot, text, "s.yml", None);
    let radius = |c: &Collision| -> Vec<f64> {
        c.spheres_at(&robot, &[0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0])
            .unwrap()
            .iter()
            .map(|s| s.radius)
            .collect()
    };
    let base = "collision_spheres:\n    link3: [{center: [0, 0, 0], radius: 0.06}]\n    link5: [{center: [0, 0, 0], radius: 0.05}]\n";
    // cuRobo inflates every sphere by collision_sphere_buffer (under robot_cfg:
    // kinematics:, where whole robot configs hold it), a number or one per link.
    let whole = format!(
        "robot_cfg:\n  kinematics:\n    urdf_path: robot/franka.urdf\n    base_link: base\n    ee_link: tool\n    collision_sphere_buffer: 0.0025\n    {}",
        base.replace('\n', "\n    ").trim_end()
    );
    assert_eq!(
        radius(&parse(&whole).unwrap()),
        vec![0.06 + 0.0025, 0.05 + 0.0025]
    );
    let per_link = format!("{base}collision_sphere_buffer: {{link5: 0.01}}\n");
    assert_eq!(radius(&parse(&per_link).unwrap()), vec![0.06, 0.05 + 0.01]);
    // collision_link_names keeps those links' spheres only (cuRobo's meaning).
    let only = format!("{base}collision_link_names: [link5, attached_object]\n");
    assert_eq!(radius(&parse(&only).unwrap()), vec![0.05]);
    // An unknown key, or two lists of spheres: refused, naming the key (exit 3 on
    // the command line).
    for (text, key) in [
        (
            format!("{base}collision_sphere_bufer: 0.01\n"),
            "collision_sphere_bufer",
        ),
        (
            format!(
                "{base}robot_cfg:\n  kinematics:\n    {}",
                base.replace('\n', "\n    ").trim_end()
            ),
            "collision_spheres",
        ),
        (
            format!(
                "robot_cfg:\n  kinematics:\n    {}\n    frobnicate: 1",
                base.replace('\n', "\n    ").trim_end()
            ),
            "frobnicate",
        ),
    ] {
        let e = parse(&text)
            .err()
            .unwrap_or_else(|| panic!("accepted:\n{text}"))
            .to_string();
        assert!(e.contains(key), "{e}");
    }
    let path = tmp("unknown-key.yml");
    std::fs::write(&path, format!("{base}frobnicate: 1\n")).unwrap();
    let (code, _, err) = antik(&[
        "clearance",
        "--robot",
        "panda",
        "--spheres",
        path.to_str().unwrap(),
        "--q",
        "0,0,0,-1.5,0,1.5,0",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("frobnicate"), "{err}");
    // A robot config that names its spheres' file reads it beside itself.
    std::fs::create_dir_all(tmp("spheres")).unwrap();
    std::fs::write(tmp("spheres/arm.yml"), base).unwrap();
    std::fs::write(tmp("robot.yml"), "robot_cfg:\n  kinematics:\n    collision_spheres: spheres/arm.yml\n    collision_sphere_buffer: 0.001\n").unwrap();
    let c = Collision::from_files(&robot, &tmp("robot.yml"), None).unwrap();
    assert_eq!(radius(&c), vec![0.06 + 0.001, 0.05 + 0.001]);
}

#[test]
fn yaml_errors_speak_plainly() {
    let robot = Robot::builtin("panda").unwrap();
    let dup = "collision_spheres:\n  link3: [{center: [0, 0, 0], radius: 0.06}]\n  link3: [{center: [0, 0, 0], radius: 0.06}]\n";
    let e = Collision::from_yaml(&robot, dup, "s.yml", None)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("line 3") && e.contains("link3"), "{e}");
    let mut big = String::from("cuboid:\n");
    for i in 0..100_000 {
        big += &format!("  b{i}: {{dims: [1, 1, 1], pose: [9, 9, 9, 1, 0, 0, 0]}}\n");
    }
    let nul = "cuboid:\n  t: {dims: [1, 1, 1], pose: ~}\n";
    let deep = format!("cuboid: {}{}\n", "[".repeat(3000), "]".repeat(3000));
    let s = "data/robots/panda_spheres.yml";
    for text in [
        dup.replace("collision_spheres", "cuboid"),
        big,
        nul.into(),
        deep,
    ] {
        let e = Collision::from_yaml(
            &robot,
            &std::fs::read_to_string(s).unwrap(),
            s,
            Some((&text, "w.yml")),
        )
        .err()
        .unwrap()
        .to_string();
        for internal in [
            "DuplicateKeyPolicy",
            "budget breached",
            "Option<",
            "Nodes {",
            "-->",
        ] {
            assert!(!e.contains(internal), "{e}");
        }
        assert!(e.contains("w.yml") && e.len() < 400, "{e}");
    }
    // A world file too large to read is called a world file.
    let path = tmp("huge-world.yml");
    let f = std::fs::File::create(&path).unwrap();
    f.set_len(17 << 20).unwrap();
    let (code, _, err) = antik(&[
        "clearance",
        "--robot",
        "panda",
        "--spheres",
        s,
        "--world",
        path.to_str().unwrap(),
        "--q",
        "0,0,0,-1.5,0,1.5,0",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("world file") && !err.contains("robot file"),
        "{err}"
    );
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_malformed_urdf_primitive_is_named_without_nested_quotes() {
    let text = std::fs::read_to_string(PUMA_URDF).unwrap();
    let at = text
        .find("<cylinder")
        .expect("the PUMA's URDF has a cylinder");
    let end = at + text[at..].find("/>").unwrap();
    let bad = format!(
        "{}<cylinder radius=\"-0.1\" length=\"0.2\"{}",
        &text[..at],
        &text[end..]
    );
    let path = tmp("bad-primitive.urdf");
    std::fs::write(&path, bad).unwrap();
    let (code, _, err) = antik(&[
        "spheres",
        "--robot",
        path.to_str().unwrap(),
        "--from",
        "collision",
        "--out",
        "-",
    ]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("link `") && !err.contains("`link `"), "{err}");
}

#[test]
fn sampling_in_a_tight_world_says_how_many_it_found() {
    let blocked = tmp("blocked.yml");
    std::fs::write(
        &blocked,
        "cuboid:\n  block: {dims: [4, 4, 4], pose: [0, 0, 0, 1, 0, 0, 0]}\n",
    )
    .unwrap();
    let out = tmp("blocked-poses.csv");
    // With the base's spheres inside the block: said at once, naming both.
    let (code, _, err) = antik(&[
        "sample",
        "--robot",
        "panda",
        "--spheres",
        "data/robots/panda_spheres.yml",
        "--world",
        blocked.to_str().unwrap(),
        "--poses",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("link `base` is inside obstacle `block`"),
        "{err}"
    );
    // A hand's sphere only (nothing fixed): every try collides, and it says so.
    let hand = tmp("hand-spheres.yml");
    std::fs::write(
        &hand,
        "collision_spheres:\n  link7:\n    - {center: [0, 0, 0], radius: 0.05}\n",
    )
    .unwrap();
    let (code, _, err) = antik(&[
        "sample",
        "--robot",
        "panda",
        "--spheres",
        hand.to_str().unwrap(),
        "--world",
        blocked.to_str().unwrap(),
        "--poses",
        "5",
        "--max-tries",
        "2000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("0 of 5") && err.contains("--max-tries"),
        "{err}"
    );
    assert!(!out.exists(), "a short file must not look complete");
    let partial = std::fs::read_to_string(tmp("blocked-poses.csv.partial")).unwrap();
    assert!(partial.starts_with("id,row,"), "{partial}");
    let (code, stdout, _) = antik(&[
        "sample",
        "--robot",
        "panda",
        "--spheres",
        hand.to_str().unwrap(),
        "--world",
        blocked.to_str().unwrap(),
        "--poses",
        "5",
        "--max-tries",
        "100",
        "--out",
        "-",
    ]);
    assert_eq!(code, 1);
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
}

#[test]
fn options_without_a_collision_model_are_refused_alike() {
    let poses = tmp("no-model-poses.csv");
    let (code, _, err) = antik(&[
        "sample",
        "--robot",
        "paper",
        "--poses",
        "5",
        "--out",
        poses.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let out = tmp("no-model-solutions.csv");
    for flags in [
        &["--margin", "0.02"][..],
        &["--kernel-collision"][..],
        &["--no-self-collision"][..],
    ] {
        let mut a = vec![
            "solve",
            "--robot",
            "paper",
            "--poses",
            poses.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(flags);
        let (code, _, err) = antik(&a);
        assert_eq!(code, 2, "{flags:?}: {err}");
        assert!(
            err.contains("collision model") || err.contains("--spheres"),
            "{flags:?}: {err}"
        );
    }
    let robot = Robot::builtin("paper").unwrap();
    assert!(Solver::builder(&robot).margin(0.02).build().is_err());
    assert!(
        Solver::builder(&robot)
            .kernel_collision(true)
            .build()
            .is_err()
    );
    // bench without --solve: its --solve options (even an unreadable sphere file)
    // are refused, naming them.
    for flags in [
        &["--spheres", "no-such.yml"][..],
        &["--sizes", "5"][..],
        &["--margin", "0.1"][..],
    ] {
        let mut a = vec![
            "bench",
            "--problems",
            "4",
            "--iters",
            "1",
            "--backend",
            "cpu",
        ];
        a.extend(flags);
        let (code, _, err) = antik(&a);
        assert_eq!(code, 2, "{flags:?}: {err}");
        assert!(err.contains(flags[0]), "{flags:?}: {err}");
    }
}

#[test]
fn the_margin_is_bounded_by_the_arms_reach_not_one_unit() {
    // The `paper` arm works in centimetres: a 2 cm margin is 2 units.
    let robot = Robot::builtin("paper").unwrap();
    let spheres = Collision::spheres_yaml(&robot, 6.0, 50, "test").unwrap();
    let c = Collision::from_yaml(
        &robot,
        &spheres,
        "s.yml",
        Some((
            "sphere: {ball: {radius: 5, position: [500, 0, 0]}}",
            "w.yml",
        )),
    )
    .unwrap();
    assert!(
        Solver::builder(&robot)
            .collision(&c)
            .margin(2.0)
            .build()
            .is_ok()
    );
    let e = Solver::builder(&robot)
        .collision(&c)
        .margin(1e6)
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("reach"), "{e}");
}

#[test]
fn render_writes_to_standard_output_and_clearance_reads_json_lines() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (code, out, err) = antik(&[
        "render",
        "--robot",
        "panda",
        "--spheres",
        "data/robots/panda_spheres.yml",
        "--q",
        "0,0,0,-1.5,0,1.5,0",
        "--out",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("<svg"), "{out}");
    assert!(!dir.join("-").exists(), "a file named `-`");
    let poses = tmp("jsonl-poses.csv");
    let sols = tmp("jsonl-solutions.jsonl");
    for a in [
        vec![
            "sample",
            "--robot",
            "panda",
            "--poses",
            "4",
            "--out",
            poses.to_str().unwrap(),
        ],
        vec![
            "solve",
            "--robot",
            "panda",
            "--poses",
            poses.to_str().unwrap(),
            "--out",
            sols.to_str().unwrap(),
            "--quiet",
        ],
    ] {
        let (code, _, err) = antik(&a);
        assert_eq!(code, 0, "{err}");
    }
    let (code, out, err) = antik(&[
        "clearance",
        "--robot",
        "panda",
        "--spheres",
        "data/robots/panda_spheres.yml",
        "--joints",
        sols.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.lines().count(), 5, "{out}");
    // The usage line shows that one of --q and --joints is needed, not --q alone.
    let (code, _, err) = antik(&[
        "clearance",
        "--robot",
        "panda",
        "--spheres",
        "data/robots/panda_spheres.yml",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--q <Q>|--joints <JOINTS>"), "{err}");
}

#[test]
fn a_model_of_another_robot_is_refused_though_its_links_are_named_alike() {
    // The UR5's spheres on a PUMA 560 (both DH built-ins name their links base,
    // link1, …, link6, tool): refused by the builder and by every check.
    let (ur5, puma) = (
        Robot::builtin("ur5").unwrap(),
        Robot::builtin("puma560").unwrap(),
    );
    let c = Collision::from_files(&ur5, "data/robots/ur5_spheres.yml".as_ref(), None).unwrap();
    let names = |r: &Robot| {
        r.chain()
            .links
            .iter()
            .map(|l| l.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        names(&ur5),
        names(&puma),
        "the test needs links named alike"
    );
    let e = Solver::builder(&puma)
        .collision(&c)
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("another robot than puma560") && e.contains("named alike"),
        "{e}"
    );
    let q = [0.0; 6];
    for e in [
        c.is_free(&puma, &q).err(),
        c.clearance(&puma, &q).err(),
        c.spheres_at(&puma, &q).err(),
    ] {
        let e = e.unwrap().to_string();
        assert!(e.contains("another robot"), "{e}");
    }
    // The robot it was made for takes it, and so does the same robot with a
    // joint held.
    assert!(Solver::builder(&ur5).collision(&c).build().is_ok());
    assert!(
        Solver::builder(&ur5)
            .collision(&c)
            .fix(3, 0.5)
            .build()
            .is_ok()
    );
}
