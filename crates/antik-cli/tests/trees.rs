//! Several targets on URDF trees through the command line: `antik sample --target`
//! into `antik solve`, the solution columns, the chain reader's FK as a second
//! judge, CSV and JSON lines alike, batching, and bad input refused by name with
//! nothing written.

use crate::support::{robot_data, run, scratch_dir};
use std::path::{Path, PathBuf};

fn baxter() -> Option<PathBuf> {
    Some(robot_data()?.join("baxter_description/urdf/baxter.urdf"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// Baxter's two grippers: sampled, solved, every row `ok`, the columns as the
/// manual says, and the solved joints put the grippers on their targets by the
/// chain reader's FK (`antik fk --tip`, a separate code path from the tree's).
#[test]
fn two_grippers_round_trip_and_the_chain_fk_agrees() {
    let Some(urdf) = baxter() else { return };
    let dir = scratch_dir("trees-rt");
    let (poses, out) = (dir.join("t.csv"), dir.join("s.csv"));
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        s(&urdf),
        "--target",
        "left_gripper",
        "--target",
        "right_gripper",
        "--poses",
        "60",
        "--out",
        s(&poses),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&urdf),
        "--poses",
        s(&poses),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("60/60 converged"), "{err}");
    let (h, rows) = csv(&out);
    assert_eq!(
        h[..6],
        [
            "id",
            "converged",
            "pos_err",
            "rot_err",
            "iterations",
            "status"
        ]
    );
    // Joint columns by name in the URDF's order, then each target's errors.
    let (_, listing, _) = run(&["robots", "--joints", s(&urdf)]);
    let free: Vec<&str> = listing
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("  ") && !l.contains("mimics"))
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(h[6..6 + free.len()], free[..]);
    assert_eq!(
        h[6 + free.len()..],
        [
            "left_gripper.pos_err",
            "left_gripper.rot_err",
            "right_gripper.pos_err",
            "right_gripper.rot_err"
        ]
    );
    let (_, targets) = csv(&poses);
    for (k, r) in rows.iter().enumerate().take(5) {
        assert_eq!(r[5], "ok");
        for (side, col) in [("left", 1), ("right", 8)] {
            let names = ["_s0", "_s1", "_e0", "_e1", "_w0", "_w1", "_w2"];
            let q: Vec<String> = names
                .iter()
                .map(|n| r[h.iter().position(|c| *c == format!("{side}{n}")).unwrap()].clone())
                .collect();
            let tip = format!("{side}_gripper");
            let (code, fk, err) = run(&[
                "fk",
                "--robot",
                s(&urdf),
                "--tip",
                &tip,
                "--q",
                &q.join(","),
            ]);
            assert_eq!(code, Some(0), "{err}");
            let want: Vec<f64> = targets[k][col..col + 3]
                .iter()
                .map(|v| v.parse().unwrap())
                .collect();
            let got: Vec<f64> = fk
                .split(|c: char| !(c.is_ascii_digit() || "-.e".contains(c)))
                .filter_map(|t| t.parse().ok())
                .collect();
            // `antik fk` prints the 4×4 matrix (six decimals): the position is its
            // last column.
            let d: f64 = (0..3)
                .map(|i| (got[4 * i + 3] - want[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(d < 1e-5, "row {k} {side}: {got:?} vs {want:?}: {fk}");
        }
    }
}

/// JSON lines in and out give the same joints as CSV, and batching changes nothing.
#[test]
fn json_lines_and_batches_give_the_same_answers() {
    let Some(urdf) = baxter() else { return };
    let dir = scratch_dir("trees-jsonl");
    let poses = dir.join("t.csv");
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        s(&urdf),
        "--target",
        "left_gripper",
        "--target-position",
        "right_gripper",
        "--poses",
        "25",
        "--out",
        s(&poses),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (h, rows) = csv(&poses);
    assert_eq!(h.len(), 1 + 7 + 3, "{h:?}");
    let mut jsonl = String::new();
    for r in &rows {
        let v: Vec<f64> = r[1..].iter().map(|x| x.parse().unwrap()).collect();
        jsonl += &format!(
            "{{\"id\": \"{}\", \"targets\": {{\"left_gripper\": {:?}, \"right_gripper\": {:?}}}}}\n",
            r[0],
            &v[..7],
            &v[7..]
        );
    }
    std::fs::write(dir.join("t.jsonl"), jsonl).unwrap();
    let solve = |poses: &str, out: &str, extra: &[&str]| {
        let mut args = vec!["solve", "--robot", s(&urdf), "--poses", poses, "--out", out];
        args.extend(extra);
        let (code, _, err) = run(&args);
        assert_eq!(code, Some(0), "{err}");
    };
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.jsonl"));
    solve(s(&poses), s(&a), &[]);
    solve(s(&poses), s(&b), &["--batch", "7"]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    solve(s(&dir.join("t.jsonl")), s(&c), &[]);
    let (ha, ra) = csv(&a);
    let text = std::fs::read_to_string(&c).unwrap();
    for (line, r) in text.lines().zip(&ra) {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(v["id"], r[0].as_str());
        assert_eq!(v["status"], "ok");
        let q = v["q"].as_object().unwrap();
        for (name, want) in ha[6..]
            .iter()
            .zip(&r[6..])
            .filter(|(n, _)| !n.contains('.'))
        {
            let got = q[name].as_f64().unwrap();
            assert_eq!(got, want.parse::<f64>().unwrap(), "{name}");
        }
    }
}

/// Every bad target file is refused by name, exit 3, with nothing written.
#[test]
fn bad_targets_are_refused_by_name_and_nothing_is_written() {
    let Some(urdf) = baxter() else { return };
    let dir = scratch_dir("trees-bad");
    let cases: &[(&str, &str, &str)] = &[
        (
            "nolink",
            "id,nolink.x,nolink.y,nolink.z\na,1,2,3\n",
            "nolink",
        ),
        (
            "half",
            "id,left_gripper.x,left_gripper.y,left_gripper.z,left_gripper.qw\na,1,2,3,1\n",
            "half written: missing columns left_gripper.qx, left_gripper.qy, left_gripper.qz",
        ),
        (
            "same",
            "id,left_gripper@left_gripper.x,left_gripper@left_gripper.y,left_gripper@left_gripper.z\na,1,2,3\n",
            "two different links",
        ),
        (
            "fixed",
            "id,base.x,base.y,base.z\na,1,2,3\n",
            "no joint moves link `base`",
        ),
        (
            "twice",
            "id,left_gripper.x,left_gripper.y,left_gripper.z,left_gripper.x\na,1,2,3,4\n",
            "names column `left_gripper.x` twice",
        ),
    ];
    for (name, text, want) in cases {
        let poses = dir.join(format!("{name}.csv"));
        std::fs::write(&poses, text).unwrap();
        let out = dir.join(format!("{name}.out.csv"));
        let (code, _, err) = run(&[
            "solve",
            "--robot",
            s(&urdf),
            "--poses",
            s(&poses),
            "--out",
            s(&out),
        ]);
        assert_eq!(code, Some(3), "{name}: {err}");
        assert!(
            err.contains(want) && err.contains(s(&poses)),
            "{name}: {err}"
        );
        assert!(
            !out.exists() && !dir.join(format!("{name}.out.csv.partial")).exists(),
            "{name}"
        );
    }
}

/// Options that do not fit the file: a floating base on a robot that is not a
/// URDF (exit 3), a per-target option naming no target, a one-pose option, a tool
/// on a link no target uses, a bad weight (exit 2); nothing written.
#[test]
fn bad_options_for_several_targets_are_refused() {
    let Some(urdf) = baxter() else { return };
    let dir = scratch_dir("trees-bad-options");
    let pose = "0.5,0.2,0.3,1,0,0,0";
    let poses = dir.join("ok.csv");
    let mut t = String::from("id");
    for f in ["x", "y", "z", "qw", "qx", "qy", "qz"] {
        t += &format!(",left_gripper.{f}");
    }
    std::fs::write(&poses, format!("{t}\na,{pose}\nb,{pose}\n")).unwrap();
    let out = dir.join("o.csv");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        "ur5",
        "--floating-base",
        "--poses",
        s(&poses),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("--floating-base") && err.contains("not a URDF"),
        "{err}"
    );
    for (extra, want) in [
        (
            &["--tol", "nolink=1e-5,1e-4"][..],
            "--tol nolink: no such target",
        ),
        (
            &["--solutions", "2"][..],
            "--solutions is not supported with several targets",
        ),
        (
            &["--tool", "right_gripper=0,0,0.1,1,0,0,0"][..],
            "no target of",
        ),
        (
            &["--weight", "left_gripper=-1"][..],
            "must be a positive number",
        ),
    ] {
        let mut args = vec![
            "solve",
            "--robot",
            s(&urdf),
            "--poses",
            s(&poses),
            "--out",
            s(&out),
        ];
        args.extend(extra);
        let (code, _, err) = run(&args);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!out.exists());
    }
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        "ur5",
        "--weight",
        "a=1",
        "--poses",
        "data/poses/puma560_1000.csv",
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--weight is for several targets"), "{err}");
}

/// A row with a bad pose is written `invalid` (and the others solved); `--strict`
/// refuses the file; a target out of reach is `no_solution` with its best attempt.
#[test]
fn invalid_rows_and_unreachable_targets() {
    let Some(urdf) = baxter() else { return };
    let dir = scratch_dir("trees-rows");
    let mut h = String::from("id");
    for f in ["x", "y", "z", "qw", "qx", "qy", "qz"] {
        h += &format!(",left_gripper.{f}");
    }
    let poses = dir.join("p.csv");
    std::fs::write(
        &poses,
        format!("{h}\nfar,5,0,0,1,0,0,0\nbad,0.5,0.2,0.3,2,0,0,0\nnan,0.5,nan,0.3,1,0,0,0\n"),
    )
    .unwrap();
    let out = dir.join("o.csv");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&urdf),
        "--poses",
        s(&poses),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (_, rows) = csv(&out);
    assert_eq!(rows[0][5], "no_solution");
    assert!(rows[0][2].parse::<f64>().unwrap() > 3.0);
    assert_eq!(rows[1][5], "invalid");
    assert_eq!(rows[2][5], "invalid");
    assert!(err.contains("row 2") && err.contains("norm"), "{err}");
    assert!(
        err.contains("row 3") && err.contains("left_gripper.y"),
        "{err}"
    );
    let strict = dir.join("strict.csv");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&urdf),
        "--poses",
        s(&poses),
        "--out",
        s(&strict),
        "--strict",
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(!strict.exists());
}

/// A URDF whose mimic joints form a cycle is refused by name (exit 3).
#[test]
fn a_mimic_cycle_is_refused() {
    let dir = scratch_dir("trees-mimic");
    let joint = |n: &str, p: &str, c: &str, m: &str| {
        format!(
            "<joint name=\"{n}\" type=\"revolute\"><parent link=\"{p}\"/><child link=\"{c}\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><mimic joint=\"{m}\"/></joint>"
        )
    };
    let urdf = format!(
        "<robot name=\"m\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}</robot>",
        joint("j1", "a", "b", "j2"),
        joint("j2", "b", "c", "j1")
    );
    let path = dir.join("m.urdf");
    std::fs::write(&path, urdf).unwrap();
    let poses = dir.join("p.csv");
    std::fs::write(&poses, "id,c.x,c.y,c.z\na,1,0,0\n").unwrap();
    let out = dir.join("o.csv");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&path),
        "--poses",
        s(&poses),
        "--out",
        s(&out),
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("m.urdf") && err.contains("cycle"), "{err}");
    assert!(!out.exists());
}

/// `--trajectory`: rows in order, each seeded by the previous answer; `max_step`
/// follows `status`, empty on the first row, and a jump beyond `--max-step` is
/// `branch-change` (random rows jump).
#[test]
fn a_trajectory_writes_its_steps() {
    let Some(urdf) = baxter() else { return };
    let dir = scratch_dir("trees-traj");
    let (poses, out) = (dir.join("t.csv"), dir.join("s.csv"));
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        s(&urdf),
        "--target",
        "left_gripper",
        "--poses",
        "12",
        "--out",
        s(&poses),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&urdf),
        "--poses",
        s(&poses),
        "--out",
        s(&out),
        "--trajectory",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (h, rows) = csv(&out);
    assert_eq!(h[5..7], ["status", "max_step"]);
    assert_eq!(rows[0][6], "");
    for r in &rows[1..] {
        let step: f64 = r[6].parse().unwrap();
        let want = if step > 0.5 { "branch-change" } else { "ok" };
        assert_eq!(r[5], want, "{r:?}");
    }
    assert!(rows.iter().any(|r| r[5] == "branch-change"));
}

/// The GPU backend (lavapipe in CI) solves the chain groups: the same rows converge
/// as on the CPU, and every row does.
#[test]
fn the_gpu_backend_converges_on_the_same_rows() {
    let Some(urdf) = baxter() else { return };
    if crate::support::gpu().is_none() {
        return;
    }
    let dir = scratch_dir("trees-gpu");
    let poses = dir.join("t.csv");
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        s(&urdf),
        "--target",
        "left_gripper",
        "--target",
        "right_gripper",
        "--poses",
        "10",
        "--out",
        s(&poses),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let mut status = Vec::new();
    for backend in ["cpu", "gpu"] {
        let out = dir.join(format!("{backend}.csv"));
        let (code, _, err) = run(&[
            "solve",
            "--robot",
            s(&urdf),
            "--poses",
            s(&poses),
            "--out",
            s(&out),
            "--backend",
            backend,
        ]);
        assert_eq!(code, Some(0), "{backend}: {err}");
        let (_, rows) = csv(&out);
        status.push(rows.iter().map(|r| r[5].clone()).collect::<Vec<_>>());
    }
    assert_eq!(status[0], status[1]);
    assert!(status[0].iter().all(|s| s == "ok"), "{status:?}");
}

/// `--look-at`: PR2's head looks at sampled points while its gripper holds a pose;
/// the point columns of a pose target cannot be a look-at goal (exit 2).
#[test]
fn look_at_goals() {
    let Some(data) = robot_data() else { return };
    let urdf = data.join("pr2_description/urdf/pr2.urdf");
    let dir = scratch_dir("trees-look");
    let (poses, out) = (dir.join("t.csv"), dir.join("s.csv"));
    let (code, _, err) = run(&[
        "sample",
        "--robot",
        s(&urdf),
        "--look-at",
        "head_tilt_link=1,0,0",
        "--target",
        "l_gripper_tool_frame",
        "--poses",
        "40",
        "--out",
        s(&poses),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&urdf),
        "--poses",
        s(&poses),
        "--out",
        s(&out),
        "--look-at",
        "head_tilt_link=1,0,0",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (_, rows) = csv(&out);
    assert!(rows.iter().filter(|r| r[5] == "ok").count() >= 39, "{err}");
    let (code, _, err) = run(&[
        "solve",
        "--robot",
        s(&urdf),
        "--poses",
        s(&poses),
        "--out",
        s(&dir.join("x.csv")),
        "--look-at",
        "l_gripper_tool_frame=1,0,0",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("must be a position"), "{err}");
}
