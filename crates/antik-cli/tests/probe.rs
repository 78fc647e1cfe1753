//! The fourth round's hostile probe: a test for each finding that no topical
//! file holds (standard output, exit codes, messages, duplicated options).

use crate::support::{run, scratch_dir};
use std::path::Path;

/// Twelve UR5 waypoints along a joint-space sweep, as a pose file.
fn sweep(dir: &Path) -> String {
    let r = antik::Robot::builtin("ur5").unwrap();
    let mut text = String::from("id,x,y,z,qw,qx,qy,qz\n");
    for k in 0..12 {
        let t = k as f64 / 11.0;
        let p = r.fk(&[-0.5 + t, -1.2, 1.2, -1.5, -1.5, 0.3]).unwrap();
        let (_, q, x) = p.to_scale_rotation_translation();
        text += &format!(
            "w{k},{},{},{},{},{},{},{}\n",
            x.x, x.y, x.z, q.w, q.x, q.y, q.z
        );
    }
    let f = dir.join("sweep.csv");
    std::fs::write(&f, text).unwrap();
    f.display().to_string()
}

#[test]
fn out_dash_is_standard_output_or_refused_for_an_archive() {
    let dir = scratch_dir("probe-stdout");
    let poses = sweep(&dir);
    let cwd = Path::new(env!("CARGO_MANIFEST_DIR"));
    // A plan and a page on standard output, no file named `-`.
    let (code, out, err) = run(&["path", "--robot", "ur5", "--poses", &poses, "--out", "-"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.starts_with("id,segment,step,jump,rung,status,free_angle,q1"),
        "{out}"
    );
    assert_eq!(out.lines().count(), 13);
    let (code, out, err) = run(&["view", "--robot", "ur5", "--out", "-"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.starts_with("<!DOCTYPE html>") && out.trim_end().ends_with("</html>"));
    // The archives refuse it, before any work.
    for cmd in [
        vec![
            "reach",
            "--robot",
            "ur5",
            "--resolution",
            "0.3",
            "--out",
            "-",
        ],
        vec!["invert", "--map", "nope.npz", "--out", "-"],
        vec![
            "place",
            "--robot",
            "ur5",
            "--tasks",
            &poses,
            "--region",
            "-1,1,-1,1",
            "--out",
            "-",
        ],
    ] {
        let (code, _, err) = run(&cmd);
        assert_eq!(code, Some(2), "{cmd:?}: {err}");
        assert!(err.contains("not to standard output"), "{err}");
    }
    assert!(!cwd.join("-").exists(), "a file named `-`");
}

/// A UR5 map (`antik reach`, coarse) in `dir`.
fn ur5_map(dir: &Path) -> std::path::PathBuf {
    let m = dir.join("ur5.npz");
    let (code, _, err) = run(&[
        "reach",
        "--robot",
        "ur5",
        "--resolution",
        "0.25",
        "--orientations",
        "8",
        "--out",
        m.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    m
}

/// `antik place` of the UR5 for `tasks` from `map` over a small region, into `out`.
fn place_ur5(tasks: &str, map: &str, out: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let mut a = vec![
        "place",
        "--robot",
        "ur5",
        "--tasks",
        tasks,
        "--map",
        map,
        "--region",
        "-0.2,0.2,-0.2,0.2",
    ];
    a.extend(extra);
    a.extend(["--out", out.to_str().unwrap()]);
    run(&a)
}

/// The archive at `from` with member `name` replaced by `edit` of its values,
/// written to `to`.
fn edited(from: &Path, to: &Path, name: &str, edit: impl Fn(&mut antik::io::npz::Values)) {
    use antik::io::npz::{Array, NpzWriter, Values};
    let mut a = antik::io::npz::read_npz(&std::fs::read(from).unwrap(), "m.npz").unwrap();
    edit(&mut a.get_mut(name).unwrap().1);
    let mut w = NpzWriter::new(std::io::Cursor::new(Vec::new()));
    let mut names: Vec<&String> = a.keys().collect();
    names.sort();
    for k in names {
        let (shape, v) = &a[k];
        let arr = match v {
            Values::F64(v) => Array::F64(v),
            Values::I64(v) => Array::I64(v),
            Values::Bool(v) => Array::Bool(v),
            Values::Text(t) => Array::Text(t),
        };
        w.add(k, shape, arr).unwrap();
    }
    std::fs::write(to, w.finish().unwrap().into_inner()).unwrap();
}

#[test]
fn a_map_proves_what_it_holds() {
    use antik::io::npz::Values;
    let dir = scratch_dir("probe-map");
    let m = ur5_map(&dir);
    let tasks = sweep(&dir);
    let out = dir.join("p.npz");
    let place = |map: &str, extra: &[&str]| place_ur5(&tasks, map, &out, extra);
    let (code, _, err) = place(m.to_str().unwrap(), &[]);
    assert_eq!(code, Some(0), "{err}");
    std::fs::remove_file(&out).unwrap();
    let bad = dir.join("bad.npz");
    type Edit = Box<dyn Fn(&mut Values)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "manipulability",
            Box::new(|v| {
                if let Values::F64(v) = v {
                    v.iter_mut().for_each(|x| *x = -*x - 1.0)
                }
            }),
            "manipulability: voxel 0 is",
        ),
        (
            "rejected",
            Box::new(|v| {
                if let Values::Bool(v) = v {
                    v.iter_mut().for_each(|x| *x = true)
                }
            }),
            "is both",
        ),
        (
            "index",
            Box::new(|v| {
                if let Values::F64(v) = v {
                    v[0] = 0.75
                }
            }),
            "index: voxel 0 is 0.75",
        ),
    ];
    for (member, edit, says) in cases {
        edited(&m, &bad, member, edit);
        for cmd in [
            place(bad.to_str().unwrap(), &[]),
            run(&[
                "invert",
                "--map",
                bad.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ]),
        ] {
            let (code, _, err) = cmd;
            assert_eq!(code, Some(3), "{member}: {err}");
            assert!(
                err.contains(says) && err.contains("bad.npz"),
                "{member}: {err}"
            );
            assert!(!out.exists());
        }
    }
}

#[test]
fn maps_that_are_no_regular_files_and_tasks_out_of_reach_are_said_so() {
    let dir = scratch_dir("probe-map-files");
    let m = ur5_map(&dir);
    let tasks = sweep(&dir);
    let out = dir.join("p.npz");
    let place = |map: &str, extra: &[&str]| place_ur5(&tasks, map, &out, extra);
    // Not regular files: refused at once, no read without bound, no wait.
    let fifo = dir.join("fifo.npz");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    for map in ["/dev/zero", fifo.to_str().unwrap()]
        .into_iter()
        .take(1 + made as usize)
    {
        let t = std::time::Instant::now();
        for (code, _, err) in [
            place(map, &[]),
            run(&["invert", "--map", map, "--out", out.to_str().unwrap()]),
        ] {
            assert_eq!(code, Some(3), "{map}: {err}");
            assert!(err.contains("not a regular file"), "{err}");
        }
        assert!(t.elapsed().as_secs() < 30);
    }
    // A region far from every task: exit 1, nothing written, no best base.
    let (code, _, err) = run(&[
        "place",
        "--robot",
        "ur5",
        "--tasks",
        &tasks,
        "--map",
        m.to_str().unwrap(),
        "--region",
        "30,31,30,31",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("no base reaches any of the 12 tasks") && !err.contains("best base"),
        "{err}"
    );
    assert!(!out.exists());
    // A long climb is bounded by the grid (each candidate is confirmed once).
    let (code, _, err) = place(m.to_str().unwrap(), &["--climb", "1000000"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("confirm fewer"), "{err}");
}

#[test]
fn a_state_cost_weight_that_would_overflow_is_refused() {
    let dir = scratch_dir("probe-state");
    let poses = sweep(&dir);
    let out = dir.join("plan.csv");
    for w in ["1e308", "1e10"] {
        let term = format!("margin={w}");
        let (code, _, err) = run(&[
            "path",
            "--robot",
            "ur5",
            "--poses",
            &poses,
            "--state-cost",
            &term,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(2), "{err}");
        assert!(
            err.contains("state_cost margin") && err.contains("from 0 to 1e9"),
            "{err}"
        );
        assert!(!out.exists());
    }
    // The largest weight is taken, and the plan's state cost is finite.
    let (code, _, err) = run(&[
        "path",
        "--robot",
        "ur5",
        "--poses",
        &poses,
        "--state-cost",
        "margin=1e9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("state cost ") && !err.contains("inf"), "{err}");
}

#[test]
fn an_edge_check_finer_than_its_floor_is_refused_at_once() {
    let dir = scratch_dir("probe-edge");
    let poses = sweep(&dir);
    let out = dir.join("plan.csv");
    let t = std::time::Instant::now();
    let (code, _, err) = run(&[
        "path",
        "--robot",
        "ur5",
        "--poses",
        &poses,
        "--spheres",
        "data/robots/ur5_spheres.yml",
        "--edge-check",
        "1e-9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("edge_check") && err.contains("at most 10000 checks a step"),
        "{err}"
    );
    assert!(t.elapsed().as_secs() < 30);
}

#[test]
fn free_ranges_that_overflow_or_hold_junk_are_refused() {
    let dir = scratch_dir("probe-free");
    let poses = sweep(&dir);
    let out = dir.join("plan.csv");
    for (range, step, says) in [
        ("-1e308,1e308", "1e308", "within ±2π"),
        ("-3,3", "1e-300", "at most 360"),
        ("-1,x,1", "0.1", "two numbers"),
        ("-1,,1", "0.1", "two numbers"),
        ("1,-1", "0.1", "FROM ≤ TO"),
    ] {
        let (code, _, err) = run(&[
            "path",
            "--robot",
            "ur5",
            "--poses",
            &poses,
            "--free-axis",
            "z",
            "--free-range",
            range,
            "--free-step",
            step,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, Some(2), "{range} {step}: {err}");
        assert!(err.contains(says), "{range} {step}: {err}");
    }
}

#[test]
fn a_plan_larger_than_its_memory_bound_is_refused_before_it_starts() {
    let dir = scratch_dir("probe-memory");
    // 3000 waypoints of the sweep, repeated.
    let one = std::fs::read_to_string(sweep(&dir)).unwrap();
    let mut text = String::from("id,x,y,z,qw,qx,qy,qz\n");
    for k in 0..250 {
        for l in one.lines().skip(1) {
            text += &format!("{k}{l}\n");
        }
    }
    let poses = dir.join("long.csv");
    std::fs::write(&poses, text).unwrap();
    let out = dir.join("plan.csv");
    let t = std::time::Instant::now();
    let (code, _, err) = run(&[
        "path",
        "--robot",
        "ur5",
        "--poses",
        poses.to_str().unwrap(),
        "--max-memory",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("max_memory") && err.contains("planning 3000 waypoints takes up to"),
        "{err}"
    );
    assert!(!out.exists());
    assert!(t.elapsed().as_secs() < 30);
    let solver = antik::Solver::builder(&antik::Robot::builtin("ur5").unwrap())
        .all_solutions()
        .build()
        .unwrap();
    let opts = antik::PathOptions::default();
    let small = solver.plan_bytes(10, &opts).unwrap();
    assert!(solver.plan_bytes(1_000_000, &opts).unwrap() > 100 * small);
    assert!(
        solver.plan_bytes(usize::MAX, &opts).unwrap() > 1 << 62,
        "saturates"
    );
}

#[test]
fn fk_takes_base_and_tip() {
    let Some(data) = crate::meshes::robot_data() else {
        return;
    };
    let urdf = data.join("ur_description/urdf/ur5_robot.urdf");
    let u = urdf.to_str().unwrap();
    let (code, out, err) = run(&[
        "fk",
        "--robot",
        u,
        "--tip",
        "tool0",
        "--q",
        "0.1,-0.5,0.4,0.2,0.3,-0.1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let robot = antik::Robot::load(u, None, Some("tool0")).unwrap();
    let t = robot.fk(&[0.1, -0.5, 0.4, 0.2, 0.3, -0.1]).unwrap();
    let row0: Vec<f64> = out
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((row0[3] - t.translation.x).abs() < 1e-6, "{out}");
}

#[test]
fn repeated_or_useless_collision_options_are_refused() {
    let Some(data) = crate::meshes::robot_data() else {
        return;
    };
    let dir = scratch_dir("probe-options");
    let poses = sweep(&dir);
    let o = dir.join("o.csv");
    let solve = |extra: &[&str]| {
        let mut a = vec![
            "solve",
            "--robot",
            "ur5",
            "--poses",
            &poses,
            "--out",
            o.to_str().unwrap(),
        ];
        a.extend(extra);
        run(&a)
    };
    let panda = data.join("panda_description/urdf/panda.urdf");
    let p = panda.to_str().unwrap();
    let pkg = format!("example-robot-data={}", data.display());
    for (extra, says) in [
        (
            vec!["--hold", "a=0.1", "--hold", "a=0.2"],
            "--hold a: given twice",
        ),
        (vec!["--hold", "a=0.1"], "no joints beside its chain"),
        (
            vec!["--package-path", "x=/no/such/folder"],
            "no such folder",
        ),
        (vec!["--package-path", &pkg], "not a URDF robot"),
        (
            vec!["--world", "data/worlds/cubby.yml", "--max-error", "-1"],
            "--max-error -1",
        ),
    ] {
        let (code, _, err) = solve(&extra);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
    }
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        p,
        "--tip",
        "panda_hand",
        "--poses",
        &poses,
        "--out",
        o.to_str().unwrap(),
        "--package-path",
        &pkg,
        "--package-path",
        &pkg,
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("given twice"), "{err}");
}

#[test]
fn an_srdf_alone_is_self_collision_of_the_urdf_s_model() {
    let Some(data) = crate::meshes::robot_data() else {
        return;
    };
    let dir = scratch_dir("probe-srdf");
    let o = dir.join("o.csv");
    let panda = data.join("panda_description/urdf/panda.urdf");
    let p = panda.to_str().unwrap();
    // --srdf alone: self-collision of the model made from the URDF's meshes, with
    // a coarser fit.
    let srdf = data.join("panda_description/srdf/panda.srdf");
    let sampled = dir.join("panda_poses.csv");
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        p,
        "--tip",
        "panda_hand",
        "--poses",
        "5",
        "--out",
        sampled.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        p,
        "--tip",
        "panda_hand",
        "--poses",
        sampled.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
        "--srdf",
        srdf.to_str().unwrap(),
        "--max-error",
        "0.03",
        "--hold",
        "panda_finger_joint1=0.02",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&o).unwrap();
    assert!(
        text.lines().next().unwrap().contains("clearance"),
        "a collision model was used"
    );
}

#[test]
fn the_gpu_backend_prints_no_display_warning_without_a_desktop_session() {
    let dir = scratch_dir("probe-xdg");
    let out = dir.join("o.csv");
    let run = crate::support::antik_bin()
        .args([
            "solve",
            "--robot",
            "puma560",
            "--poses",
            "data/poses/puma560_1000.csv",
            "--backend",
            "gpu",
        ])
        .args(["--out", out.to_str().unwrap()])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
}
