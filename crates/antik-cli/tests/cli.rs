//! The `antik` binary: outputs, and clear errors with a non-zero exit on bad input.

fn antik(args: &[&str]) -> (bool, String, String) {
    let out = crate::support::antik_bin().args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let (ok, _, err) = antik(args);
    assert!(!ok, "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{err}` should mention `{n}`");
    }
}

#[test]
fn bad_parameters_exit_non_zero_naming_the_parameter() {
    fails_with(&["paper", "--preset", "bogus"], &["preset", "bogus"]);
    fails_with(&["paper", "--digits", "1"], &["`d`"]);
    fails_with(&["paper", "--ants", "0"], &["`ants`"]);
    fails_with(&["paper", "--rho", "1.5"], &["`rho`"]);
    fails_with(&["paper", "--bounds", "1,x"], &["bounds"]);
    fails_with(&["paper", "--seeds", "0"], &["seeds"]);
    fails_with(&["paper", "--backend", "gpu"], &["sequential", "CPU-only"]);
    fails_with(
        &["fk", "--robot", "nosuch", "--q", "0"],
        &["unknown robot", "nosuch"],
    );
    fails_with(&["fk", "--robot", "puma560", "--q", "0,0"], &["6 joints"]);
    fails_with(
        &["fk", "--robot", "puma560", "--q", "0,0,a,0,0,0"],
        &["value 3"],
    );
}

#[test]
fn fk_of_a_robot_file() {
    let (ok, out, err) = antik(&[
        "fk",
        "--robot",
        "data/robots/panda.toml",
        "--q",
        "0,0,0,0,0,0,0",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("0.088000") && out.contains("0.926000"),
        "{out}"
    );
}

#[test]
fn paper_json_has_the_spec_fields() {
    let (ok, out, err) = antik(&["paper", "--json", "--seeds", "2", "--iterations", "100"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["preset"], "paper+overrides");
    assert_eq!(v["walk"], "sequential");
    assert_eq!(v["seeds"], 2);
    assert_eq!(v["iterations"], 100);
    let cps = v["checkpoints"].as_array().unwrap();
    assert!(cps.iter().any(|c| c["iteration"] == 100));
    for c in cps {
        for k in ["median", "min", "max", "seconds"] {
            assert!(c[k].is_number(), "{k}");
        }
    }
    assert_eq!(v["best"]["theta"].as_array().unwrap().len(), 4);
}

#[test]
fn plots_are_svg() {
    let dir = std::env::temp_dir().join(format!("antik-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let q = dir.join("q.svg");
    let conv = dir.join("conv.svg");
    let (ok, _, err) = antik(&["fuzzy", "--plot", q.to_str().unwrap()]);
    assert!(ok, "{err}");
    let (ok, _, err) = antik(&[
        "paper",
        "--seeds",
        "2",
        "--iterations",
        "50",
        "--plot",
        conv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    for f in [q, conv] {
        let s = std::fs::read_to_string(&f).unwrap();
        assert!(s.contains("<svg") && s.len() > 2000, "{}", f.display());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `antik solve --robot ROBOT --poses POSES --out OUT` and then `extra`.
fn solve_args<'a>(robot: &'a str, poses: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["solve", "--robot", robot, "--poses", poses, "--out", out];
    v.extend_from_slice(extra);
    v
}

#[test]
fn solve_the_bundled_poses_and_bad_input() {
    let dir = std::env::temp_dir().join(format!("antik-solve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bundled = "data/poses/puma560_1000.csv";
    let out = dir.join("s.csv");
    let out_s = out.to_str().unwrap();
    let (ok, _, err) = antik(&solve_args(
        "puma560",
        bundled,
        out_s,
        &["--backend", "cpu"],
    ));
    assert!(ok, "{err}");
    assert!(err.contains("1000/1000 converged"), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 1001);
    assert!(text.lines().nth(1).unwrap().starts_with("pose0,true,"));

    // A bad row fails alone; the others are solved.
    let poses = dir.join("p.csv");
    let poses_s = poses.to_str().unwrap();
    std::fs::write(
        &poses,
        "x,y,z,qw,qx,qy,qz\n0.4521,-0.15005,1.1038,1,0,0,0\n0.1,zz,0.3,1,0,0,0\n",
    )
    .unwrap();
    let out2 = dir.join("s2.csv");
    let out2_s = out2.to_str().unwrap();
    let (ok, _, err) = antik(&solve_args(
        "puma560",
        poses_s,
        out2_s,
        &["--backend", "cpu"],
    ));
    assert!(ok, "{err}");
    assert!(err.contains("row 2, column `y`"), "{err}");
    let text = std::fs::read_to_string(&out2).unwrap();
    assert!(
        text.contains("1,false,,,0,\"invalid: row 2, column `y`"),
        "{text}"
    );
    let (ok, _, err) = antik(&solve_args("puma560", poses_s, out2_s, &["--strict"]));
    assert!(!ok && err.contains("--strict"), "{err}");

    // File-level problems abort and leave no output.
    std::fs::write(&poses, "a,b,c\n1,2,3\n").unwrap();
    let out3 = dir.join("s3.csv");
    let out3_s = out3.to_str().unwrap();
    fails_with(
        &solve_args("puma560", poses_s, out3_s, &[]),
        &["p.csv", "no pose columns"],
    );
    assert!(!out3.exists());
    fails_with(
        &solve_args("puma560", "nope.csv", out3_s, &[]),
        &["nope.csv"],
    );
    fails_with(
        &solve_args("puma560", bundled, out3_s, &["--fix", "9=0"]),
        &["fix", "1..=6"],
    );
    fails_with(
        &solve_args("puma560", bundled, out3_s, &["--fix", "x"]),
        &["J=V"],
    );
    fails_with(
        &solve_args("puma560", bundled, out3_s, &["--pos-tol", "0"]),
        &["pos-tol"],
    );
    let xlsx = dir.join("s.xlsx");
    fails_with(
        &solve_args("puma560", bundled, xlsx.to_str().unwrap(), &[]),
        &["xlsx"],
    );
    fails_with(&solve_args("x.urdf", bundled, out3_s, &[]), &["x.urdf"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn eval_reports_json() {
    let (ok, out, err) = antik(&["eval", "--robot", "ur5", "--poses", "50", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v[0]["poses"], 50);
    assert!(v[0]["success"].as_f64().unwrap() >= 0.98);
    assert!(v[0]["poses_per_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn gpu_without_an_adapter_is_a_clear_error_and_auto_falls_back() {
    // No Metal on this platform: wgpu finds no adapter.
    let run = |backend: &str| {
        crate::support::antik_bin()
            .args([
                "eval",
                "--robot",
                "ur5",
                "--poses",
                "5",
                "--backend",
                backend,
            ])
            .env("WGPU_BACKEND", "metal")
            .output()
            .unwrap()
    };
    let gpu = run("gpu");
    let err = String::from_utf8_lossy(&gpu.stderr);
    assert!(!gpu.status.success());
    assert!(
        err.contains("no GPU adapter") && err.contains("cpu backend") && !err.contains("panicked"),
        "{err}"
    );
    let auto = run("auto");
    let err = String::from_utf8_lossy(&auto.stderr);
    assert!(auto.status.success(), "{err}");
    assert!(err.contains("using cpu backend"), "{err}");
}

#[test]
fn bench_reports_the_time_split() {
    let (ok, out, err) = antik(&[
        "bench",
        "--problems",
        "20",
        "--iters",
        "3",
        "--repeat",
        "1",
        "--backend",
        "cpu",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v[0];
    assert_eq!(r["problems"], 20);
    assert!(r["walks_per_s"].as_f64().unwrap() > 0.0);
    for k in ["walk", "upload", "readback", "host"] {
        assert!(r["split"][k].is_object(), "{k}");
    }
    fails_with(&["bench", "--preset", "paper"], &["synchronous"]);
    fails_with(&["bench", "--walk", "sequential"], &["synchronous"]);
}

#[test]
fn tol_bad_input_is_a_usage_error_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("antik-partial-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let poses = dir.join("p.csv");
    std::fs::write(&poses, "id,x,y,z,qw,qx,qy,qz\n0,0.4,0.1,0.3,1,0,0,0\n").unwrap();
    for (tol, says) in [
        ("inf,inf,inf,inf,inf,inf", "all six axes are free"),
        ("1e-5,1e-5,1e-5,inf,inf", "need six"),
        ("1e-5,x,1e-5,inf,inf,inf", "axis y"),
        ("1e-5,1e-5,nan,inf,inf,inf", "axis z"),
        ("1e-5,1e-5,1e-5,-1,inf,inf", "axis rx"),
    ] {
        let out = dir.join("o.csv");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_antik"))
            .args(["solve", "--robot", "puma560", "--poses"])
            .arg(&poses)
            .arg("--out")
            .arg(&out)
            .arg(format!("--tol={tol}"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--tol {tol}: {err}");
        assert!(err.contains(says), "--tol {tol}: {err}");
        assert!(!out.exists(), "--tol {tol}: no output");
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_antik"))
        .args([
            "solve",
            "--robot",
            "puma560",
            "--position-only",
            "--tol=1,1,1,1,1,1",
        ])
        .arg("--poses")
        .arg(&poses)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "--position-only with --tol");
    // Position-only from the command line: the row converges, its rot_err is 0.
    let out = dir.join("po.csv");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_antik"))
        .args(["solve", "--robot", "puma560", "--position-only", "--quiet"])
        .arg("--poses")
        .arg(&poses)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[1], "true", "{text}");
    assert_eq!(row[3].parse::<f64>().unwrap(), 0.0, "{text}");
}

#[test]
fn a_tool_frame_is_sampled_solved_and_refused_by_name() {
    // Poses of the tool frame, sampled and solved with the same --tool: every one
    // converges; FK with it is FK of the tip moved 0.1 along the tip's z.
    let dir = crate::support::scratch_dir("tool");
    let (p, o) = (dir.join("p.csv"), dir.join("o.csv"));
    let tool = "--tool=tool=0,0,0.1,0.9238795325112867,0,0,0.3826834323650898";
    let (code, _, err) = crate::support::run(&[
        "sample",
        "--robot",
        "ur5",
        "--poses",
        "50",
        "--seed",
        "4",
        tool,
        "--out",
        p.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = crate::support::run(&[
        "solve",
        "--robot",
        "ur5",
        "--backend",
        "cpu",
        "--quiet",
        tool,
        "--poses",
        p.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&o).unwrap();
    assert_eq!(
        text.lines()
            .skip(1)
            .filter(|l| l.contains(",true,"))
            .count(),
        50,
        "{text}"
    );
    let fk = |extra: &[&str]| {
        let mut a = vec!["fk", "--robot", "ur5", "--q", "0.1,0.2,0.3,0.4,0.5,0.6"];
        a.extend(extra);
        let (code, out, err) = crate::support::run(&a);
        assert_eq!(code, Some(0), "{err}");
        let v: Vec<f64> = out.split_whitespace().map(|t| t.parse().unwrap()).collect();
        v
    };
    let (bare, with) = (fk(&[]), fk(&[tool]));
    for i in 0..3 {
        // Column 3 (translation) moved by 0.1 × column 2 (the tip's z).
        let want = bare[4 * i + 3] + 0.1 * bare[4 * i + 2];
        assert!(
            (with[4 * i + 3] - want).abs() < 1e-6,
            "row {i}: {} vs {want}",
            with[4 * i + 3]
        );
    }
    for (arg, says) in [
        (
            "--tool=link3=0,0,0,1,0,0,0",
            "--tool link3: the link does not move",
        ),
        (
            "--tool=wrist=0,0,0,1,0,0,0",
            "--tool wrist: the chain has no link",
        ),
        ("--tool=tool=0,0,0,2,0,0,0", "norm is 2"),
        ("--tool=tool=0,0,0.1", "seven numbers"),
    ] {
        let (code, _, err) =
            crate::support::run(&["fk", "--robot", "ur5", "--q", "0,0,0,0,0,0", arg]);
        assert_eq!(code, Some(2), "{arg}: {err}");
        assert!(err.contains(says), "{arg}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
