//! Reliability: no destroyed data, limits on every returned row, no panic on any
//! input or output, answers independent of batching, resumable runs, distinct exit
//! codes. Each test reproduces a failure of an earlier version.

use crate::support::random_targets;
use antik::io::poses::{parse_csv, parse_jsonl, parse_npy};
use antik::io::solutions::{Layout, SolutionFormat, SolutionRow, SolutionWriter};
use antik_core::kernel::CpuBackend;
use antik_core::math::Iso;
use antik_core::robot::builtin;
use antik_core::solve::Status;
use antik_core::solve::{SolveOptions, solve_batch, solve_rows};
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

use crate::support::antik_bin as bin;

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

struct Dir(PathBuf);

impl Dir {
    fn new(tag: &str) -> Dir {
        let d = std::env::temp_dir().join(format!("antik-rel-{tag}-{}", std::process::id()));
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

/// `n` reachable PUMA 560 poses as CSV (id, x y z qw qx qy qz).
fn puma_csv(n: usize, seed: u64) -> String {
    let chain = builtin("puma560").unwrap();
    let (_, ts) = random_targets(&chain, n, seed);
    let mut s = String::from("id,x,y,z,qw,qx,qy,qz\n");
    for (i, t) in ts.iter().enumerate() {
        let q = t.to_quat();
        s += &format!(
            "p{i},{},{},{},{},{},{},{}\n",
            t.t[0], t.t[1], t.t[2], q[0], q[1], q[2], q[3]
        );
    }
    s
}

fn solve_cmd<'a>(poses: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "solve",
        "--robot",
        "puma560",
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

#[test]
fn the_output_may_not_be_the_input() {
    let d = Dir::new("same");
    let poses = d.path("p.csv");
    let text = puma_csv(3, 1);
    std::fs::write(&poses, &text).unwrap();
    let p = d.s("p.csv");
    let o = run(&solve_cmd(&p, &p, &[]));
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("input file"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&poses).unwrap(), text);
    // Through a symbolic link, and through another spelling of the path.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&poses, d.path("link.csv")).unwrap();
        let o = run(&solve_cmd(&p, &d.s("link.csv"), &[]));
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        let dotted = format!("{}/./p.csv", d.0.display());
        let o = run(&solve_cmd(&p, &dotted, &[]));
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&poses).unwrap(), text);
    }
}

#[test]
fn a_failed_run_keeps_the_older_output() {
    let d = Dir::new("failed");
    std::fs::write(d.path("bad.csv"), "x,y,z,qw,qx,qy,qz\n1,2,zz,1,0,0,0\n").unwrap();
    std::fs::write(d.path("out.csv"), "precious\n").unwrap();
    let o = run(&solve_cmd(&d.s("bad.csv"), &d.s("out.csv"), &[]));
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("every row is invalid"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(d.path("out.csv")).unwrap(),
        "precious\n"
    );
}

/// Every returned joint vector, converged or not, inside the limits.
fn assert_in_limits(chain: &antik_core::robot::Chain, out: &[antik_core::solve::PoseOutcome]) {
    for o in out {
        for s in &o.solutions {
            assert!(chain.within_limits(&s.q), "outside the limits: {:?}", s.q);
            assert!(s.pos_err.is_finite() && s.rot_err.is_finite());
        }
    }
}

#[test]
fn unreachable_targets_return_joints_inside_the_limits() {
    let opts = SolveOptions {
        colony: antik_core::colony::ColonyParams {
            max_iter: 8,
            ..SolveOptions::new().colony
        },
        ..SolveOptions::new()
    };
    for name in ["puma560", "ur5", "panda", "stanford"] {
        let chain = builtin(name).unwrap();
        let free = chain.reduce(&[]).unwrap();
        let targets = [
            Iso::IDENTITY,
            Iso::trans(10.0, 0.0, 0.0),
            Iso::trans(-3.0, 4.0, -2.0).mul(&Iso::rot_x(2.0)),
            Iso::trans(0.0, 0.0, 0.05).mul(&Iso::rot_y(3.1)),
        ];
        let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
        assert_in_limits(&chain, &out);
        for (o, t) in out.iter().zip(&targets) {
            let s = &o.solutions[0];
            let a = chain.fk(&s.q);
            // The reported errors are those of the returned joints.
            assert!((antik_core::pose_error::pos_err(&a, t) - s.pos_err).abs() < 1e-9);
        }
    }
}

#[test]
fn fixed_values_and_equal_limits() {
    let chain = builtin("puma560").unwrap();
    let e = chain.reduce(&[(1, 100.0)]).unwrap_err().to_string();
    assert!(e.contains("fix") && e.contains("limits"), "{e}");
    let o = run(&[
        "solve",
        "--robot",
        "puma560",
        "--poses",
        "data/poses/puma560_1000.csv",
        "--out",
        "/nonexistent/x.csv",
        "--fix",
        "1=100",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("outside joint 1's limits"),
        "{}",
        stderr(&o)
    );

    // A joint with equal limits is a fixed joint.
    let d = Dir::new("equal");
    let robot = "name = \"eq\"\nconvention = \"standard\"\n\
        [[joint]]\nd = 0.0\na = 1.0\nalpha = 0.0\nlimits = [0.5, 0.5]\n\
        [[joint]]\nd = 0.0\na = 1.0\nalpha = 0.0\nlimits = [-3.0, 3.0]\n";
    std::fs::write(d.path("eq.toml"), robot).unwrap();
    let chain = antik::io::load_robot(&d.s("eq.toml")).unwrap();
    let free = chain.reduce(&[]).unwrap();
    assert_eq!(free.n(), 1);
    let target = chain.fk(&[0.5, 1.0]);
    let far = Iso::trans(0.0, 0.0, 5.0);
    let out = solve_batch(
        &free,
        &[target, far],
        &SolveOptions::new(),
        &mut CpuBackend::new(),
    )
    .unwrap();
    for o in &out {
        assert_eq!(o.solutions[0].q[0], 0.5);
        assert!(chain.within_limits(&o.solutions[0].q));
    }
}

#[test]
fn absurd_robot_values_are_errors_naming_the_field() {
    let joint = |d: &str, a: &str, lim: &str| {
        format!(
            "name = \"x\"\nconvention = \"standard\"\n[[joint]]\nd = {d}\na = {a}\nalpha = 0.0\nlimits = {lim}\n"
        )
    };
    for (text, field) in [
        (joint("1e308", "0.0", "[-1.0, 1.0]"), "`d`"),
        (joint("0.0", "1e308", "[-1.0, 1.0]"), "`a`"),
        (joint("0.0", "1.0", "[-1e308, 1e308]"), "`limits`"),
        (joint("0.0", "1.0", "[-inf, inf]"), "`limits`"),
        (joint("0.0", "1.0", "[0.0, nan]"), "`limits`"),
    ] {
        let e = antik::io::parse_robot_toml(&text, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.toml") && e.contains(field), "{e}");
    }
    let tool = "name = \"x\"\nconvention = \"standard\"\ntool = [[1,0,0,1e9],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n[[joint]]\nd = 0.0\na = 1.0\nalpha = 0.0\n";
    let e = antik::io::parse_robot_toml(tool, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`tool`") && e.contains("bound"), "{e}");
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="1e300 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let e = antik_core::robot::parse_urdf(urdf, None, None, "r.urdf")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`j`") || e.contains("j"), "{e}");
    assert!(e.contains("origin"), "{e}");
}

#[test]
fn fk_of_non_finite_joints_is_an_error() {
    let o = run(&["fk", "--robot", "puma560", "--q", "nan,0,0,0,0,0"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let o = run(&["fk", "--robot", "puma560", "--q", "0,0,inf,0,0,0"]);
    assert_eq!(code(&o), 2);
}

fn npy_bytes(shape: &str, data_bytes: usize) -> Vec<u8> {
    let mut b = crate::support::npy_header("<f8", shape);
    b.extend(std::iter::repeat_n(0u8, data_bytes));
    b
}

#[test]
fn npy_headers_that_overflow_or_leave_data_are_errors() {
    let e = parse_npy(&npy_bytes("(2305843009213693952, 4, 4)", 0), "big.npy")
        .unwrap_err()
        .to_string();
    assert!(e.contains("big.npy") && e.contains("too large"), "{e}");
    let e = parse_npy(&npy_bytes("(18446744073709551615, 7)", 0), "big.npy")
        .unwrap_err()
        .to_string();
    assert!(e.contains("too large"), "{e}");
    let e = parse_npy(&npy_bytes("(1, 7)", 7 * 8 + 8), "extra.npy")
        .unwrap_err()
        .to_string();
    assert!(e.contains("after the array"), "{e}");
    // The same through the command line: an error, not a panic.
    let d = Dir::new("npy");
    std::fs::write(
        d.path("big.npy"),
        npy_bytes("(2305843009213693952, 4, 4)", 16),
    )
    .unwrap();
    let o = run(&solve_cmd(&d.s("big.npy"), &d.s("o.csv"), &[]));
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
}

#[test]
fn closed_or_full_standard_output() {
    // A reader that goes away: quiet, status 141, no panic.
    let mut child = bin()
        .args(["robots", "--verbose"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        o.status.success() || code(&o) == 141,
        "status {:?}: {err}",
        o.status
    );
    let mut child = bin()
        .args(["eval", "--robot", "ur5", "--poses", "20"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(code(&o), 141, "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    // A full device: an error message, status 1.
    if Path::new("/dev/full").exists() {
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = bin().arg("robots").stdout(full).output().unwrap();
        assert_eq!(code(&o), 1, "{}", stderr(&o));
        assert!(stderr(&o).contains("standard output"), "{}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
}

fn solution_row(id: &str, solution: usize) -> SolutionRow<'_> {
    SolutionRow {
        id,
        solution,
        converged: true,
        pos_err: 1e-9,
        rot_err: 2e-9,
        iterations: 1,
        status: &Status::Converged,
        q: &[0.5, -0.25],
        step: None,
        clearance: None,
        branch: None,
    }
}

/// Reads our own `.npy` solution file: (rows, cols, values).
fn read_npy(b: &[u8]) -> (usize, usize, Vec<f64>) {
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    let h = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
    let shape = h
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let mut it = shape.split(',').map(|s| s.trim().parse::<usize>().unwrap());
    let (r, c) = (it.next().unwrap(), it.next().unwrap());
    let data = &b[10 + hlen..];
    assert_eq!(data.len(), r * c * 8, "the header's shape matches the data");
    let v = data
        .chunks(8)
        .map(|x| f64::from_le_bytes(x.try_into().unwrap()))
        .collect();
    (r, c, v)
}

#[test]
fn npy_output_is_loadable_after_every_batch() {
    let d = Dir::new("npyout");
    let out = d.path("s.npy");
    let layout = Layout::new(SolutionFormat::Npy, 2, false, false).unwrap();
    let mut w = SolutionWriter::create(&out, layout, "{}").unwrap();
    let partial = d.path("s.npy.partial");
    assert_eq!(read_npy(&std::fs::read(&partial).unwrap()).0, 0);
    w.write(&[solution_row("p0", 0), solution_row("p1", 0)])
        .unwrap();
    let (r, c, v) = read_npy(&std::fs::read(&partial).unwrap());
    assert_eq!((r, c), (2, 7));
    assert_eq!(v[5], 0.5);
    w.write(&[solution_row("p2", 0)]).unwrap();
    assert_eq!(read_npy(&std::fs::read(&partial).unwrap()).0, 3);
    assert!(!out.exists());
    w.finish().unwrap();
    assert_eq!(read_npy(&std::fs::read(&out).unwrap()).0, 3);
}

#[test]
fn answers_do_not_depend_on_batching_or_threads() {
    let d = Dir::new("batch");
    std::fs::write(d.path("p.csv"), puma_csv(40, 3)).unwrap();
    let p = d.s("p.csv");
    let mut files = Vec::new();
    for (batch, threads) in [("4096", "2"), ("1", "2"), ("7", "1"), ("13", "2")] {
        let out = d.s(&format!("s{batch}.csv"));
        let o = bin()
            .args(solve_cmd(&p, &out, &["--batch", batch, "--solutions", "2"]))
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        files.push(std::fs::read(&out).unwrap());
    }
    for f in &files[1..] {
        assert!(f == &files[0], "batch size or threads changed the answers");
    }
    // The library: one pose alone, keyed by its row, gets the answer it gets in a batch.
    let chain = builtin("ur5").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, ts) = random_targets(&chain, 12, 9);
    let opts = SolveOptions::new();
    let all = solve_batch(&free, &ts, &opts, &mut CpuBackend::new()).unwrap();
    for k in [0usize, 5, 11] {
        let one = solve_rows(
            &free,
            &ts[k..k + 1],
            &[k as u64],
            &opts,
            &mut CpuBackend::new(),
        )
        .unwrap();
        assert_eq!(one[0].solutions[0].q, all[k].solutions[0].q);
        assert_eq!(one[0].iterations, all[k].iterations);
    }
}

#[test]
fn ambiguous_input_is_an_error() {
    let e = parse_csv(b"x,y,z,qw,qx,qy,qz,x\n1,2,3,1,0,0,0,9\n", "dup.csv")
        .unwrap_err()
        .to_string();
    assert!(e.contains("dup.csv") && e.contains("`x` twice"), "{e}");
    let j =
        b"{\"x\": 1, \"y\": 2, \"z\": 3, \"qw\": 1, \"qx\": 0, \"qy\": 0, \"qz\": 0, \"x\": 5}\n";
    let rows = parse_jsonl(j, "dup.jsonl").unwrap();
    let e = rows[0].pose.as_ref().unwrap_err();
    assert!(e.contains("`x` appears twice"), "{e}");
    // A byte-order mark is accepted in JSONL as in CSV.
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend(b"{\"x\": 1, \"y\": 2, \"z\": 3, \"qw\": 1, \"qx\": 0, \"qy\": 0, \"qz\": 0}\n");
    assert!(parse_jsonl(&bom, "bom.jsonl").unwrap()[0].pose.is_ok());
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend(b"x,y,z,qw,qx,qy,qz\n1,2,3,1,0,0,0\n");
    assert!(parse_csv(&bom, "bom.csv").unwrap()[0].pose.is_ok());
    // Ids are kept as the file's text.
    let j = b"{\"id\": 12345678901234567890123, \"x\": 1, \"y\": 2, \"z\": 3, \"qw\": 1, \"qx\": 0, \"qy\": 0, \"qz\": 0}\n{\"id\": 1.50, \"x\": 1, \"y\": 2, \"z\": 3, \"qw\": 1, \"qx\": 0, \"qy\": 0, \"qz\": 0}\n";
    let rows = parse_jsonl(j, "ids.jsonl").unwrap();
    assert_eq!(rows[0].id, "12345678901234567890123");
    assert_eq!(rows[1].id, "1.50");
}

#[test]
fn over_long_lines_and_files_are_bounded_errors() {
    let d = Dir::new("long");
    let mut text = String::from("x,y,z,qw,qx,qy,qz\n");
    text.push_str(&"1,".repeat(1 << 20));
    text.push('\n');
    std::fs::write(d.path("long.csv"), &text).unwrap();
    let o = run(&solve_cmd(&d.s("long.csv"), &d.s("o.csv"), &[]));
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("longer than"), "{}", stderr(&o));
    assert!(stderr(&o).len() < 2000);
    // A robot file larger than the bound.
    let big = d.path("big.urdf");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(17 << 20).unwrap();
    let o = run(&solve_cmd(&d.s("long.csv"), &d.s("o.csv"), &[]));
    assert_eq!(code(&o), 3);
    let o = run(&[
        "solve",
        "--robot",
        &d.s("big.urdf"),
        "--poses",
        "data/poses/puma560_1000.csv",
        "--out",
        &d.s("o.csv"),
    ]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("MiB"), "{}", stderr(&o));
    // A huge robot name gives a bounded message.
    let name = "z".repeat(100_000);
    let o = run(&["fk", "--robot", &name, "--q", "0"]);
    assert_eq!(code(&o), 3);
    assert!(stderr(&o).len() < 1000, "{} bytes", stderr(&o).len());
    // A batch whose memory would be absurd is refused before any work.
    let o = run(&solve_cmd(
        "data/poses/puma560_1000.csv",
        &d.s("o.csv"),
        &["--ants", "4096", "--batch", "100000"],
    ));
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-memory"), "{}", stderr(&o));
}

#[test]
fn robot_names_ignore_case_and_suggest() {
    let o = run(&["fk", "--robot", "PUMA560", "--q", "0,0,0,0,0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["fk", "--robot", "puma650", "--q", "0,0,0,0,0,0"]);
    assert_eq!(code(&o), 3);
    assert!(
        stderr(&o).contains("did you mean `puma560`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn solutions_to_standard_output() {
    for (fmt, first) in [("csv", "id,converged"), ("jsonl", "{")] {
        let o = run(&solve_cmd(
            "data/poses/puma560_1000.csv",
            "-",
            &["--format", fmt, "--max-iter", "4"],
        ));
        assert!(o.status.success(), "{}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.starts_with(first), "{}", &text[..80]);
        let rows = text.lines().count();
        assert_eq!(rows, if fmt == "csv" { 1001 } else { 1000 });
    }
}

#[test]
fn the_first_run_is_quiet() {
    // The README's main command with the `auto` backend prints no driver noise.
    let d = Dir::new("quiet");
    let o = bin()
        .args([
            "solve",
            "--robot",
            "puma560",
            "--poses",
            "data/poses/puma560_1000.csv",
            "--out",
            &d.s("s.csv"),
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    assert!(err.lines().count() <= 2, "{err}");
}

/// Leaves `out.partial` and its fingerprint as an interrupted run with these options
/// leaves them: the run stops (`--strict`) at an invalid row after the poses.
fn interrupted_run(d: &Dir, poses: &str, out: &str, extra: &[&str]) {
    let mut text = std::fs::read_to_string(poses).unwrap();
    text += "bad,1,2,zz,1,0,0,0\n";
    let bad = d.s("with_bad_row.csv");
    std::fs::write(&bad, text).unwrap();
    let mut args = solve_cmd(&bad, out, extra);
    args.push("--strict");
    let o = run(&args);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(Path::new(&format!("{out}.partial.meta")).exists());
}

/// Cuts a finished output file to `keep` bytes as its `.partial`, as a kill would
/// leave it, then resumes; the result must equal the uninterrupted file.
fn resume_matches(d: &Dir, poses: &str, ext: &str, extra: &[&str], cut: f64) {
    let full = d.s(&format!("full.{ext}"));
    let o = run(&solve_cmd(poses, &full, extra));
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&full).unwrap();
    let out = d.s(&format!("res.{ext}"));
    let keep = (bytes.len() as f64 * cut) as usize;
    let mut partial = bytes[..keep].to_vec();
    if ext == "npy" {
        // A kill between batches leaves a header that counts fewer rows than the data.
        let (_, c, _) = read_npy(&bytes);
        let hlen = 10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let rows = (keep.saturating_sub(hlen)) / (c * 8);
        partial.truncate(hlen + rows * c * 8);
    }
    interrupted_run(d, poses, &out, extra);
    std::fs::write(format!("{out}.partial"), &partial).unwrap();
    let mut args = solve_cmd(poses, &out, extra);
    args.push("--resume");
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read(&out).unwrap() == bytes,
        "{ext} {extra:?} cut at {cut}: the resumed file differs"
    );
    assert!(!Path::new(&format!("{out}.partial")).exists());
}

#[test]
fn resume_continues_an_interrupted_run() {
    let d = Dir::new("resume");
    std::fs::write(d.path("p.csv"), puma_csv(30, 4)).unwrap();
    let p = d.s("p.csv");
    for ext in ["csv", "jsonl", "npy"] {
        for cut in [0.0, 0.37, 0.81, 1.0] {
            resume_matches(&d, &p, ext, &["--batch", "4"], cut);
        }
        resume_matches(&d, &p, ext, &["--batch", "4", "--solutions", "3"], 0.5);
    }
    // A partial written with other options is refused.
    std::fs::write(d.path("x.csv.partial"), "id,converged\n").unwrap();
    let x = d.s("x.csv");
    let mut args = solve_cmd(&p, &x, &[]);
    args.push("--resume");
    let o = run(&args);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot resume"), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_the_partial_and_resume_finishes_it() {
    let d = Dir::new("sigint");
    std::fs::write(d.path("p.csv"), puma_csv(3000, 5)).unwrap();
    let p = d.s("p.csv");
    let full = d.s("full.csv");
    let o = run(&solve_cmd(&p, &full, &["--batch", "50"]));
    assert!(o.status.success());
    let out = d.s("s.csv");
    let child = bin()
        .args(solve_cmd(&p, &out, &["--batch", "50"]))
        .env("RAYON_NUM_THREADS", "1")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let partial = format!("{out}.partial");
    crate::support::interrupt_when(&child, || {
        std::fs::metadata(&partial).map(|m| m.len()).unwrap_or(0) >= 2000
    });
    let o = child.wait_with_output().unwrap();
    if o.status.success() {
        // It finished before the signal arrived: nothing to resume.
        assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&full).unwrap());
        return;
    }
    assert_eq!(code(&o), 130, "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    assert!(!Path::new(&out).exists());
    let mut args = solve_cmd(&p, &out, &["--batch", "50"]);
    args.push("--resume");
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&full).unwrap());
}

#[test]
fn exit_codes_are_distinct() {
    // Usage: a bad flag value.
    let o = run(&[
        "solve", "--robot", "puma560", "--poses", "x.csv", "--out", "y.csv", "--batch", "0",
    ]);
    assert_eq!(code(&o), 2);
    // Bad input: a file that is not there or is malformed.
    let o = run(&solve_cmd("missing.csv", "y.csv", &[]));
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    let d = Dir::new("codes");
    std::fs::write(d.path("r.toml"), "name = 1\n").unwrap();
    let o = run(&["fk", "--robot", &d.s("r.toml"), "--q", "0"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    // Runtime: the output cannot be written.
    if Path::new("/dev/full").exists() {
        let f = std::fs::File::create("/dev/full").unwrap();
        let o = bin()
            .args(solve_cmd(
                "data/poses/puma560_1000.csv",
                "-",
                &["--max-iter", "2"],
            ))
            .stdout(f)
            .output()
            .unwrap();
        assert_eq!(code(&o), 1, "{}", stderr(&o));
    }
}
