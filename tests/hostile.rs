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
