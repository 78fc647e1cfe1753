//! Reliability, second round: inputs that are not `--poses`, resumes of another run,
//! links and concurrent runs on one output, trajectories across batches, deep XML,
//! closed streams, numbers in messages. Each test reproduces a failure of an earlier
//! version (the point of the reliability issue it answers is named).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_antik"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn no_panic(o: &Output) {
    assert!(!stderr(o).contains("panicked"), "{}", stderr(o));
    assert_ne!(code(o), 101, "{}", stderr(o));
}

struct Dir(PathBuf);

impl Dir {
    fn new(tag: &str) -> Dir {
        let d = std::env::temp_dir().join(format!("antik-hostile-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        Dir(d)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
    fn s(&self, name: &str) -> String {
        self.path(name).to_str().unwrap().to_string()
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

/// `antik sample` of `n` poses of `robot` into `out` (with the joints when `joints`).
fn sample(robot: &str, n: usize, out: &str, joints: bool) {
    let n = n.to_string();
    let mut args = vec!["sample", "--robot", robot, "--poses", &n, "--out", out];
    if joints {
        args.push("--joints");
    }
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
}

fn solve<'a>(robot: &'a str, poses: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "solve",
        "--robot",
        robot,
        "--poses",
        poses,
        "--out",
        out,
        "--backend",
        "cpu",
        "--quiet",
    ];
    v.extend_from_slice(extra);
    v
}

/// Point 1: a seeds file is an input; no output may replace it (also through a link
/// or as the partial's name).
#[test]
fn the_seeds_file_is_an_input() {
    let d = Dir::new("seeds");
    let (p, s) = (d.s("p.csv"), d.s("s.csv"));
    sample("puma560", 5, &p, true);
    sample("puma560", 5, &s, true);
    let before = std::fs::read(&s).unwrap();
    let o = run(&solve("puma560", &p, &s, &["--seeds", &s]));
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("input file"), "{}", stderr(&o));
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&s, d.path("link.csv")).unwrap();
        let o = run(&solve("puma560", &p, &d.s("link.csv"), &["--seeds", &s]));
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        std::fs::hard_link(&s, d.path("hard.csv")).unwrap();
        let o = run(&solve("puma560", &p, &d.s("hard.csv"), &["--seeds", &s]));
        assert_eq!(code(&o), 2, "{}", stderr(&o));
    }
    // The partial's name may not be the input either.
    let sp = d.s("q.csv.partial");
    std::fs::copy(&s, &sp).unwrap();
    let o = run(&solve("puma560", &p, &d.s("q.csv"), &["--seeds", &sp]));
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert_eq!(std::fs::read(&sp).unwrap(), before);
    assert_eq!(std::fs::read(&s).unwrap(), before);
}

/// Point 2: `sample` refuses to overwrite its robot file and writes through a
/// partial file.
#[test]
fn sample_never_overwrites_its_robot() {
    let d = Dir::new("sample");
    let r = d.s("r.toml");
    std::fs::copy("data/robots/panda.toml", &r).unwrap();
    let before = std::fs::read(&r).unwrap();
    let o = run(&["sample", "--robot", &r, "--poses", "3", "--out", &r]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert_eq!(std::fs::read(&r).unwrap(), before);
    // A link at the partial's name is not followed.
    #[cfg(unix)]
    {
        let victim = d.path("victim.txt");
        std::fs::write(&victim, "precious").unwrap();
        std::os::unix::fs::symlink(&victim, d.path("o.csv.partial")).unwrap();
        let o = run(&[
            "sample",
            "--robot",
            "panda",
            "--poses",
            "3",
            "--out",
            &d.s("o.csv"),
        ]);
        assert_eq!(code(&o), 1, "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert!(!d.path("o.csv").exists());
    }
    sample("panda", 3, &d.s("ok.csv"), false);
    assert!(!d.path("ok.csv.partial").exists());
    assert_eq!(
        std::fs::read_to_string(d.path("ok.csv"))
            .unwrap()
            .lines()
            .count(),
        4
    );
}

/// Point 3: a pre-existing `OUT.partial` that is a link is refused, with or without
/// `--resume`; the file it points to is untouched and OUT is not created.
#[cfg(unix)]
#[test]
fn a_link_at_the_partial_is_never_followed() {
    let d = Dir::new("link");
    let p = d.s("p.csv");
    sample("puma560", 5, &p, false);
    let victim = d.path("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    for ext in ["csv", "jsonl", "npy"] {
        let out = d.s(&format!("o.{ext}"));
        std::os::unix::fs::symlink(&victim, format!("{out}.partial")).unwrap();
        for extra in [&[][..], &["--resume"][..]] {
            let o = run(&solve("puma560", &p, &out, extra));
            assert_eq!(code(&o), 1, "{ext} {extra:?}: {}", stderr(&o));
            assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
            assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
            assert!(!Path::new(&out).exists());
        }
        // A dangling link is refused too (it would be created through).
        std::fs::remove_file(format!("{out}.partial")).unwrap();
        std::os::unix::fs::symlink(d.path("nowhere"), format!("{out}.partial")).unwrap();
        let o = run(&solve("puma560", &p, &out, &[]));
        assert_eq!(code(&o), 1, "{}", stderr(&o));
        assert!(!d.path("nowhere").exists());
    }
}

/// Point 4: a second run on the same OUT is refused while the first writes it; the
/// first ends with a complete file of its own rows.
#[test]
fn two_runs_on_one_output() {
    let d = Dir::new("two");
    let p = d.s("p.csv");
    sample("panda", 3000, &p, false);
    let out = d.s("o.csv");
    let mut first = bin()
        .args(solve(
            "panda",
            &p,
            &out,
            &["--batch", "100", "--solutions", "4"],
        ))
        .env("RAYON_NUM_THREADS", "1")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let partial = format!("{out}.partial");
    let t0 = std::time::Instant::now();
    while !Path::new(&partial).exists() && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let second = run(&solve("panda", &p, &out, &[]));
    let done = first.wait().unwrap();
    assert!(done.success());
    if Path::new(&partial).exists() || second.status.success() {
        // The second run can only have started after the first finished.
        assert!(second.status.success(), "{}", stderr(&second));
    } else {
        assert_eq!(code(&second), 1, "{}", stderr(&second));
        assert!(
            stderr(&second).contains("another antik run"),
            "{}",
            stderr(&second)
        );
        let text = std::fs::read(&out).unwrap();
        assert!(!text.contains(&0u8), "no NUL bytes");
        let lines = String::from_utf8(text).unwrap();
        let fields = lines.lines().next().unwrap().split(',').count();
        assert!(
            lines
                .lines()
                .skip(1)
                .all(|l| l.split(',').count() == fields)
        );
        let ids: std::collections::HashSet<&str> = lines
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(ids.len(), 3000);
    }
}

/// Leaves `out.partial` and its fingerprint as an interrupted run leaves them: the
/// run stops (`--strict`) at an invalid row after the poses of `poses`.
fn interrupted(d: &Dir, robot: &str, poses: &str, out: &str, extra: &[&str]) {
    let mut text = std::fs::read_to_string(poses).unwrap();
    text += "bad,0,1,2,zz,1,0,0,0\n";
    let bad = d.s("with_bad_row.csv");
    std::fs::write(&bad, text).unwrap();
    let mut args = solve(robot, &bad, out, extra);
    args.extend(["--strict", "--batch", "7"]);
    let o = run(&args);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(Path::new(&format!("{out}.partial.meta")).exists());
}

fn resume(robot: &str, poses: &str, out: &str, extra: &[&str]) -> Output {
    let mut args = solve(robot, poses, out, extra);
    args.push("--resume");
    run(&args)
}

/// Points 5 and 6: a JSON-lines partial is checked: written with `--solutions 4`
/// and resumed with 1, or for a 7-joint robot resumed on a 6-joint one, it is
/// refused with the reason, and nothing is mixed.
#[test]
fn resume_checks_a_json_lines_partial() {
    let d = Dir::new("jsonl");
    let p = d.s("p.csv");
    sample("panda", 40, &p, false);
    let out = d.s("o.jsonl");
    interrupted(&d, "panda", &p, &out, &["--solutions", "4"]);
    let before = std::fs::read(format!("{out}.partial")).unwrap();
    let o = resume("panda", &p, &out, &[]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot resume"), "{}", stderr(&o));
    assert!(stderr(&o).contains("layout"), "{}", stderr(&o));
    let o = resume("ur5", &p, &out, &["--solutions", "4"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("joints: 7 there, 6 here"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(format!("{out}.partial")).unwrap(), before);
    assert!(!Path::new(&out).exists());
    // The right options finish it: every pose once, its solutions numbered in order.
    let o = resume("panda", &p, &out, &["--solutions", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut ids = Vec::new();
    for l in text.lines() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        if v["solution"] == 0 {
            ids.push(v["id"].as_str().unwrap().to_string());
        }
        assert_eq!(v["q"].as_array().unwrap().len(), 7);
    }
    let distinct: std::collections::HashSet<&String> = ids.iter().collect();
    assert_eq!((ids.len(), distinct.len()), (40, 40));
}

/// Point 7: a CSV partial with a corrupted line is refused, not kept as a row.
#[test]
fn resume_refuses_corrupted_lines() {
    let d = Dir::new("corrupt");
    let p = d.s("p.csv");
    sample("puma560", 30, &p, false);
    for ext in ["csv", "jsonl"] {
        let out = d.s(&format!("o.{ext}"));
        interrupted(&d, "puma560", &p, &out, &[]);
        let partial = format!("{out}.partial");
        let text = std::fs::read_to_string(&partial).unwrap();
        let mut lines: Vec<&str> = text.lines().collect();
        lines[3] = "s2,tru,0.1,0.2,zz";
        std::fs::write(&partial, lines.join("\n") + "\n").unwrap();
        let o = resume("puma560", &p, &out, &[]);
        assert_eq!(code(&o), 3, "{ext}: {}", stderr(&o));
        assert!(stderr(&o).contains("line 4"), "{}", stderr(&o));
        assert!(!Path::new(&out).exists());
    }
}

/// Point 8: a partial of another robot with the same joint count is refused, and a
/// row whose joints are outside this robot's limits is refused even under a
/// matching fingerprint.
#[test]
fn resume_refuses_another_robots_partial() {
    let d = Dir::new("robot");
    let p = d.s("p.csv");
    sample("puma560", 30, &p, false);
    let out = d.s("o.csv");
    interrupted(&d, "puma560", &p, &out, &[]);
    let o = resume("kr5", &p, &out, &[]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("robot: \"puma560\" there, \"kr5\" here"),
        "{}",
        stderr(&o)
    );
    // A row out of the limits (100 rad is outside every joint's range).
    let partial = format!("{out}.partial");
    let text = std::fs::read_to_string(&partial).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut f: Vec<String> = lines[2].split(',').map(String::from).collect();
    let last = f.len() - 1;
    f[last] = "100".into();
    lines[2] = f.join(",");
    std::fs::write(&partial, lines.join("\n") + "\n").unwrap();
    let o = resume("puma560", &p, &out, &[]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("outside its limits"), "{}", stderr(&o));
    // A partial of other poses (other ids) is refused too.
    let other = d.s("other.csv");
    let text = std::fs::read_to_string(&p).unwrap().replace("\ns", "\nt");
    std::fs::write(&other, text).unwrap();
    let out2 = d.s("o2.csv");
    interrupted(&d, "puma560", &p, &out2, &[]);
    let o = resume("puma560", &other, &out2, &[]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("other poses"), "{}", stderr(&o));
    no_panic(&o);
}

/// A PUMA 560 path: a small circle of the tool with an unreachable pose in the
/// middle (5 m away), as targets and as an `.npy` (N, 4, 4) file.
fn path_with_a_gap(d: &Dir) -> (Vec<glam::DAffine3>, String) {
    let robot = antik::Robot::builtin("puma560").unwrap();
    let t0 = robot.fk(&[0.3, 0.8, -2.6, 0.4, 0.6, 0.2]).unwrap();
    let mut path: Vec<glam::DAffine3> = (0..40)
        .map(|k| {
            let th = k as f64 / 40.0 * std::f64::consts::TAU;
            let mut t = t0;
            t.translation += glam::DVec3::new(0.03 * (th.cos() - 1.0), 0.03 * th.sin(), 0.0);
            t
        })
        .collect();
    path[20].translation += glam::DVec3::new(5.0, 0.0, 0.0);
    let mut bytes = support_npy_header(&format!("({}, 4, 4)", path.len()));
    for t in &path {
        let (m, p) = (t.matrix3, t.translation);
        for r in 0..3 {
            for v in [m.x_axis[r], m.y_axis[r], m.z_axis[r], p[r]] {
                bytes.extend(v.to_le_bytes());
            }
        }
        for v in [0.0f64, 0.0, 0.0, 1.0] {
            bytes.extend(v.to_le_bytes());
        }
    }
    let file = d.s("path.npy");
    std::fs::write(&file, bytes).unwrap();
    (path, file)
}

fn support_npy_header(shape: &str) -> Vec<u8> {
    crate::support::npy_header("<f8", shape)
}

/// The CSV rows of a solution file as maps.
fn csv_rows(path: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    r.records()
        .map(|rec| {
            h.iter()
                .zip(rec.unwrap().iter())
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect()
        })
        .collect()
}

/// Points 9 and 10, and one trajectory behaviour: the command line and the library
/// give the same answers on a path with an unreachable pose; the pose after it is
/// seeded by and measured from the last converged pose (a small step, `ok`).
#[test]
fn one_path_one_answer_from_the_cli_and_the_library() {
    let d = Dir::new("path");
    let (path, file) = path_with_a_gap(&d);
    let out = d.s("p.csv");
    let o = run(&solve("puma560", &file, &out, &["--trajectory"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let cli = csv_rows(&out);
    let robot = antik::Robot::builtin("puma560").unwrap();
    let solver = antik::Solver::builder(&robot)
        .backend(antik::Backend::Cpu)
        .build()
        .unwrap();
    let lib = solver.solve_trajectory(&path, None, 0.5).unwrap();
    assert_eq!(cli.len(), lib.len());
    for (k, (c, l)) in cli.iter().zip(&lib).enumerate() {
        assert_eq!(c["status"], l.status.to_string(), "pose {k}");
        let q: Vec<f64> = (1..=6)
            .map(|j| c[&format!("q{j}")].parse().unwrap())
            .collect();
        assert_eq!(q, l.solutions[0].q, "pose {k}");
        let step = l.step.map(|s| s.to_string());
        assert_eq!(
            c["max_step"].parse::<f64>().ok(),
            step.and_then(|s| s.parse().ok()),
            "pose {k}"
        );
    }
    assert_eq!(cli[20]["status"], "no-solution");
    assert_eq!(
        cli[20]["max_step"], "",
        "no step for a pose without a solution"
    );
    assert_eq!(cli[21]["status"], "ok");
    let step: f64 = cli[21]["max_step"].parse().unwrap();
    assert!(
        step < 0.1,
        "measured from pose 19, not the failed attempt: {step}"
    );
}

/// Point 9: a trajectory's answers do not depend on `--batch`, even when a batch
/// holds only invalid rows.
#[test]
fn a_trajectory_does_not_depend_on_batches_or_invalid_rows() {
    let d = Dir::new("batches");
    let p = d.s("p.csv");
    sample("ur5", 12, &p, false);
    // Rows 3 and 4 (1-based) made invalid: with --batch 2 they are a batch of their own.
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for k in [3, 4] {
        let mut f: Vec<String> = lines[k].split(',').map(String::from).collect();
        f[2] = "zz".into();
        lines[k] = f.join(",");
    }
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    let mut outs = Vec::new();
    for batch in ["2", "3", "100"] {
        let out = d.s(&format!("o{batch}.csv"));
        let o = run(&solve("ur5", &p, &out, &["--trajectory", "--batch", batch]));
        assert!(o.status.success(), "{}", stderr(&o));
        outs.push(std::fs::read_to_string(&out).unwrap());
    }
    assert_eq!(outs[0], outs[2]);
    assert_eq!(outs[1], outs[2]);
}

/// Point 11: deeply nested or huge XML is refused quickly, without a crash.
#[test]
fn hostile_xml_is_refused() {
    let d = Dir::new("xml");
    let deep = format!(
        "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
        "<x>".repeat(20_000),
        "</x>".repeat(20_000)
    );
    std::fs::write(d.path("deep.urdf"), deep).unwrap();
    let o = run(&["fk", "--robot", &d.s("deep.urdf"), "--q", "0"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("nest deeper"), "{}", stderr(&o));
    let t0 = std::time::Instant::now();
    let inside = format!(
        "<robot name=\"r\"><link name=\"a\">{}</link></robot>",
        "<x>".repeat(200_000)
    );
    std::fs::write(d.path("inside.urdf"), inside).unwrap();
    let o = run(&["fk", "--robot", &d.s("inside.urdf"), "--q", "0"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(t0.elapsed().as_secs() < 30);
    // In the library too (what Python's Robot.from_urdf calls).
    let e = antik::Robot::from_urdf_str(&"<a>".repeat(5000), None, None, "x.urdf").unwrap_err();
    assert!(e.to_string().contains("nest deeper"), "{e}");
}

/// Point 12 and 18: out-of-range budgets are usage errors with the number as given.
#[test]
fn budgets_are_range_checked() {
    let d = Dir::new("budget");
    let p = d.s("p.csv");
    sample("puma560", 3, &p, false);
    for (ms, shown) in [
        ("1e300", "1e300"),
        ("1e-9", "1e-9"),
        ("-1", "-1"),
        ("nan", "NaN"),
    ] {
        let o = run(&solve("puma560", &p, &d.s("o.csv"), &["--budget-ms", ms]));
        assert_eq!(code(&o), 2, "{ms}: {}", stderr(&o));
        assert!(stderr(&o).contains(shown), "{ms}: {}", stderr(&o));
        assert!(stderr(&o).len() < 400, "{}", stderr(&o));
        no_panic(&o);
    }
}

/// Point 13: a closed standard error loses the warnings, not the run.
#[cfg(unix)]
#[test]
fn a_closed_stderr_does_not_stop_a_run() {
    let d = Dir::new("stderr");
    let p = d.s("p.csv");
    sample("puma560", 20, &p, false);
    let mut text = std::fs::read_to_string(&p).unwrap();
    for i in 0..8 {
        text += &format!("bad{i},0,1,2,zz,1,0,0,0\n");
    }
    std::fs::write(&p, text).unwrap();
    let out = d.s("o.csv");
    // Warnings (invalid rows, the summary) to a closed fd 2, not /dev/null.
    let o = Command::new("sh")
        .args(["-c", "exec \"$0\" \"$@\" 2>&-", env!("CARGO_BIN_EXE_antik")])
        .args([
            "solve",
            "--robot",
            "puma560",
            "--poses",
            &p,
            "--out",
            &out,
            "--backend",
            "cpu",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(Path::new(&out).exists() && !Path::new(&format!("{out}.partial")).exists());
    assert_eq!(csv_rows(&out).len(), 28);
}

/// Point 14: memory stays bounded for seed and robot files: an over-long seed line,
/// `/dev/zero` as seeds or robot, a robot that is a FIFO.
#[cfg(unix)]
#[test]
fn seed_and_robot_files_are_bounded() {
    let d = Dir::new("bounded");
    let p = d.s("p.csv");
    sample("puma560", 3, &p, false);
    let long = format!("q1,q2,q3,q4,q5,q6\n{}\n", "1".repeat(8 << 20));
    std::fs::write(d.path("long.csv"), long).unwrap();
    for seeds in [d.s("long.csv"), "/dev/zero".to_string()] {
        let o = run(&solve("puma560", &p, &d.s("o.csv"), &["--seeds", &seeds]));
        assert_eq!(code(&o), 3, "{seeds}: {}", stderr(&o));
        no_panic(&o);
    }
    std::os::unix::fs::symlink("/dev/zero", d.path("zero.urdf")).unwrap();
    let o = run(&["fk", "--robot", &d.s("zero.urdf"), "--q", "0"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    let fifo = d.path("fifo.toml");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let o = run(&["fk", "--robot", fifo.to_str().unwrap(), "--q", "0"]);
        assert_eq!(code(&o), 3, "{}", stderr(&o));
    }
}

/// Point 15: standard output closed early ends quietly with 141 in every format.
#[test]
fn a_closed_stdout_is_141_in_every_format() {
    let d = Dir::new("pipe");
    let p = d.s("p.csv");
    sample("puma560", 20000, &p, false);
    for format in ["csv", "jsonl"] {
        let mut child = bin()
            .args(solve(
                "puma560",
                &p,
                "-",
                &["--format", format, "--batch", "64"],
            ))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert_eq!(code(&o), 141, "{format}: {}", stderr(&o));
        assert!(stderr(&o).is_empty(), "{format}: {}", stderr(&o));
    }
}

/// Point 16: a URDF with a loop, or a link with two parent joints, is refused even
/// with `--base`.
#[test]
fn urdf_loops_and_two_parents_are_refused() {
    let d = Dir::new("loops");
    let joint = |name: &str, parent: &str, child: &str| {
        format!(
            "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
             <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
        )
    };
    let links = "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/><link name=\"d\"/>";
    let cases = [
        (
            "loop",
            format!(
                "<robot name=\"r\">{links}{}{}{}{}</robot>",
                joint("j0", "d", "a"),
                joint("j1", "a", "b"),
                joint("j2", "b", "c"),
                joint("j3", "c", "a")
            ),
            "loop",
        ),
        (
            "two",
            format!(
                "<robot name=\"r\">{links}{}{}{}</robot>",
                joint("j1", "a", "b"),
                joint("j2", "b", "c"),
                joint("j3", "a", "c")
            ),
            "child of two joints",
        ),
    ];
    for (name, text, what) in cases {
        let f = d.s(&format!("{name}.urdf"));
        std::fs::write(&f, text).unwrap();
        let o = run(&["fk", "--robot", &f, "--q", "0,0"]);
        assert_eq!(code(&o), 3, "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(what), "{name}: {}", stderr(&o));
        let e = antik::Robot::from_urdf(&f, "a", "c").unwrap_err();
        assert!(e.to_string().contains(what), "{name}: {e}");
    }
}

/// Point 17: too many free joints is bad input naming the file; `--max-memory`
/// does not wrap; the memory estimate is an upper bound (checked in its docs'
/// measurement, here for its order).
#[test]
fn free_joints_and_memory_caps() {
    let d = Dir::new("joints");
    let mut toml = String::from("name = \"long\"\nconvention = \"standard\"\n");
    for _ in 0..17 {
        toml += "[[joint]]\nd = 0.1\na = 0.1\nalpha = 0.5\n";
    }
    let f = d.s("long.toml");
    std::fs::write(&f, toml).unwrap();
    let p = d.s("p.csv");
    sample("puma560", 3, &p, false);
    let o = run(&solve(&f, &p, &d.s("o.csv"), &[]));
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("long.toml") && stderr(&o).contains("17 free joints"),
        "{}",
        stderr(&o)
    );
    // Holding one makes it solvable.
    let o = run(&solve(&f, &p, &d.s("o.csv"), &["--fix", "17=0"]));
    assert_ne!(code(&o), 3, "{}", stderr(&o));
    let o = run(&solve(
        "puma560",
        &p,
        &d.s("o.csv"),
        &["--max-memory", "17592186044416"],
    ));
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&solve(
        "puma560",
        &p,
        &d.s("o.csv"),
        &["--max-memory", "28", "--batch", "100000"],
    ));
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("MiB"), "{}", stderr(&o));
}

/// Point 18: numbers in messages are compact; a mirrored tool is a reflection.
#[test]
fn numbers_in_messages_are_compact() {
    let d = Dir::new("numbers");
    let cases = [
        (
            "big.toml",
            "name = \"x\"\nconvention = \"standard\"\n[[joint]]\nd = 1e300\na = 0.0\nalpha = 0.0\n",
            "1e300",
        ),
        (
            "mirror.toml",
            "name = \"x\"\nconvention = \"standard\"\ntool = [[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n[[joint]]\nd = 0.1\na = 0.0\nalpha = 0.0\n",
            "reflection",
        ),
        (
            "lim.toml",
            "name = \"x\"\nconvention = \"standard\"\n[[joint]]\nd = 0.1\na = 0.0\nalpha = 0.0\nlimits = [-1e200, 1e200]\n",
            "1e200",
        ),
    ];
    for (name, text, want) in cases {
        std::fs::write(d.path(name), text).unwrap();
        let o = run(&["fk", "--robot", &d.s(name), "--q", "0"]);
        assert_eq!(code(&o), 3, "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{name}: {}", stderr(&o));
        assert!(stderr(&o).len() < 400, "{name}: {}", stderr(&o));
    }
    let axis = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"revolute\">\
                <parent link=\"a\"/><child link=\"b\"/><axis xyz=\"1e200 0 0\"/>\
                <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
    let r = antik::Robot::from_urdf_str(axis, None, None, "axis.urdf").unwrap();
    let t = r.fk(&[0.5]).unwrap();
    assert!(
        (t.matrix3.y_axis.y - 0.5f64.cos()).abs() < 1e-12,
        "the axis is x"
    );
}

/// Point 19: an output that is a directory fails before any work, as a runtime
/// (output) error; `--out DIR/` too.
#[test]
fn output_paths_are_checked_first() {
    let d = Dir::new("outdir");
    let p = d.s("p.csv");
    sample("puma560", 3, &p, false);
    std::fs::create_dir_all(d.path("dir.csv")).unwrap();
    for out in [d.s("dir.csv"), format!("{}/", d.0.display())] {
        let t0 = std::time::Instant::now();
        let o = run(&solve("puma560", &p, &out, &[]));
        assert_eq!(code(&o), 1, "{out}: {}", stderr(&o));
        assert!(stderr(&o).contains("directory"), "{}", stderr(&o));
        assert!(t0.elapsed().as_secs() < 20);
    }
    assert!(!d.path(".partial").exists());
    assert!(!d.path("dir.csv.partial").exists());
}

/// Point 20: options that would be ignored or are ambiguous are refused.
#[test]
fn ignored_or_ambiguous_options_are_refused() {
    let d = Dir::new("ambiguous");
    let p = d.s("p.csv");
    sample("puma560", 3, &p, true);
    for robot in ["puma560", "data/robots/panda.toml"] {
        let o = run(&solve(robot, &p, &d.s("o.csv"), &["--base", "link0"]));
        assert_eq!(code(&o), 2, "{robot}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a URDF"), "{}", stderr(&o));
    }
    let o = run(&solve(
        "puma560",
        &p,
        &d.s("o.csv"),
        &["--fix", "1=0", "--fix", "1=0.5"],
    ));
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("held twice"), "{}", stderr(&o));
    std::fs::write(
        d.path("s.csv"),
        "q1,q2,q3,q4,q5,q6,q1\n0,0,0,0,0,0,1\n0,0,0,0,0,0,1\n0,0,0,0,0,0,1\n",
    )
    .unwrap();
    let o = run(&solve(
        "puma560",
        &p,
        &d.s("o.csv"),
        &["--seeds", &d.s("s.csv")],
    ));
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("twice"), "{}", stderr(&o));
}
