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
