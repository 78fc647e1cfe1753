//! Reachability maps (`antik::reach`, `antik reach`): the early rejection is sound,
//! a map's reached queries are confirmed and its misses rare, the `.npz` holds what
//! the README says, and bad options exit with a clear error.

use crate::support::{antik_bin, interrupt_when};
use antik::reach::{ReachBound, ReachOptions, orientations, reach_map};
use antik::{Robot, Solver};

#[test]
fn early_rejection_never_rejects_a_reachable_pose() {
    // FK of random in-limit joints of every built-in arm, at the tightest slack:
    // not one reached pose is rejected.
    for name in Robot::builtin_names() {
        let chain = &antik::robot::builtin(name).unwrap();
        let b = ReachBound::of(chain);
        let mut rng = antik::bench::SplitMix64(11);
        for _ in 0..3000 {
            let q = antik::bench::random_q(chain, &mut rng);
            let t = chain.fk(&q);
            assert!(
                !b.rejects(t.t, Some(&t.r), 0.0, 0.0),
                "{name}: rejected the FK of {q:?}"
            );
            assert!(
                !b.rejects(t.t, None, 0.0, 0.0),
                "{name}: rejected the position of {q:?}"
            );
        }
        // And beyond the reach, everything is rejected.
        let far = [
            b.origin[0] + 1.01 * b.radius + 1e-3,
            b.origin[1],
            b.origin[2],
        ];
        assert!(b.rejects(far, None, 1e-5, 1e-4), "{name}");
    }
}

#[test]
fn a_coarse_map_is_confirmed_and_misses_little() {
    let robot = Robot::builtin("ur5").unwrap();
    let solver = Solver::builder(&robot).max_iter(6).build().unwrap();
    let opts = ReachOptions {
        resolution: 0.2,
        orientations: 12,
        keep_solutions: true,
        ..ReachOptions::default()
    };
    let mut calls = 0;
    let map = reach_map(&solver, &opts, &mut |done, total| {
        calls += 1;
        assert!(done <= total);
        true
    })
    .unwrap();
    assert!(calls > 1);
    let (nv, no) = (map.centers.len(), 12);
    assert_eq!(map.queries(), nv * no);
    assert_eq!(map.orientations, orientations(12));
    let reached = map.reached_count();
    assert!(
        reached > nv,
        "only {reached} of {} queries reached",
        nv * no
    );
    assert!(map.rejected_count() > 0);
    for v in 0..nv {
        let hits = map.reached[v * no..(v + 1) * no]
            .iter()
            .filter(|&&r| r)
            .count();
        assert_eq!(map.index[v], hits as f64 / no as f64);
        assert_eq!(map.manipulability[v] > 0.0, hits > 0, "voxel {v}");
    }
    let c = antik::eval::reach_check(&solver, &map, 300, 200, 5);
    assert_eq!(c.reached_confirmed, c.reached_checked);
    assert!(c.reached_checked == 300);
    assert!(c.boundary_checked > 100);
    assert!(
        c.boundary_solved * 100 <= c.boundary_checked,
        "{} of {} boundary misses solved by the multistart",
        c.boundary_solved,
        c.boundary_checked
    );
    assert_eq!(c.rejected_solved, 0);
    // The same map again: identical (answers depend on the rows and seeds only);
    // and in three parts, merged: identical too (segments lend no seeds across).
    let bits = |m: &antik::reach::ReachMap| -> Vec<u64> {
        m.q.as_ref().unwrap().iter().map(|v| v.to_bits()).collect()
    };
    let again = reach_map(&solver, &opts, &mut |_, _| true).unwrap();
    assert!(again.reached == map.reached && bits(&again) == bits(&map));
    let small = ReachOptions {
        block: 2,
        ..opts.clone()
    };
    let whole = reach_map(&solver, &small, &mut |_, _| true).unwrap();
    let parts: Vec<_> = (0..3)
        .map(|k| {
            let o = ReachOptions {
                part: Some((k, 3)),
                ..small.clone()
            };
            reach_map(&solver, &o, &mut |_, _| true).unwrap()
        })
        .collect();
    assert!(
        parts
            .iter()
            .all(|p| p.reached_count() < whole.reached_count())
    );
    let merged = antik::reach::ReachMap::merge(parts).unwrap();
    assert!(
        merged.reached == whole.reached,
        "the merged parts reach otherwise"
    );
    assert!(merged.index == whole.index);
    assert!(
        bits(&merged) == bits(&whole),
        "the merged parts' solutions differ"
    );
    let bad = ReachOptions {
        part: Some((3, 3)),
        ..small
    };
    assert!(reach_map(&solver, &bad, &mut |_, _| true).is_err());
}

#[test]
fn a_position_only_map_reaches_every_voxel_inside_the_reach() {
    // Free orientation: a voxel well inside the arm's reach is reached at every
    // "orientation" (they do not matter), one beyond it nowhere.
    let robot = Robot::builtin("puma560").unwrap();
    let solver = Solver::builder(&robot)
        .position_only()
        .max_iter(6)
        .build()
        .unwrap();
    let opts = ReachOptions {
        resolution: 0.3,
        orientations: 2,
        ..ReachOptions::default()
    };
    let map = reach_map(&solver, &opts, &mut |_, _| true).unwrap();
    let b = ReachBound::of(&antik::robot::builtin("puma560").unwrap());
    let mut inside = 0;
    for (v, c) in map.centers.iter().enumerate() {
        let d = ((c[0] - b.origin[0]).powi(2)
            + (c[1] - b.origin[1]).powi(2)
            + (c[2] - b.origin[2]).powi(2))
        .sqrt();
        if d > b.radius {
            assert_eq!(map.index[v], 0.0, "voxel {v} beyond the reach");
        }
        inside += (map.index[v] == 1.0) as usize;
    }
    assert!(inside > 10, "{inside} voxels reached");
}

fn antik(args: &[&str]) -> (Option<i32>, String) {
    let out = antik_bin().args(args).output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn the_cli_writes_a_map_and_refuses_bad_options() {
    let dir = std::env::temp_dir().join(format!("antik-reach-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("map.npz");
    let svg = dir.join("map.svg");
    let (code, err) = antik(&[
        "reach",
        "--robot",
        "ur5",
        "--resolution",
        "0.25",
        "--orientations",
        "8",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--keep-solutions",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("rejected early") && err.contains("reached"),
        "{err}"
    );
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"PK\x03\x04", "a zip archive");
    let text = String::from_utf8_lossy(&bytes);
    for name in [
        "centers.npy",
        "orientations.npy",
        "reached.npy",
        "rejected.npy",
        "index.npy",
        "manipulability.npy",
        "q.npy",
        "shape.npy",
        "bounds.npy",
        "resolution.npy",
        "meta.npy",
    ] {
        assert!(text.contains(name), "{name} missing from the map");
    }
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    for (args, needle, want) in [
        (vec!["--resolution", "0"], "resolution", 2),
        (vec!["--resolution", "nan"], "resolution", 2),
        (vec!["--orientations", "0"], "orientations", 2),
        (vec!["--bounds", "0,1,0,1"], "six numbers", 2),
        (vec!["--bounds", "1,0,0,1,0,1"], "bounds", 2),
        (vec!["--resolution", "0.0001"], "voxels", 2),
    ] {
        let o = dir.join("bad.npz");
        let mut a = vec!["reach", "--robot", "ur5", "--out", o.to_str().unwrap()];
        a.extend(args.iter());
        let (code, err) = antik(&a);
        assert_eq!(code, Some(want), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!o.exists(), "{args:?} left a map");
    }
    let (code, err) = antik(&["reach", "--robot", "nosuch", "--out", "x.npz"]);
    assert_eq!(code, Some(3), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interrupted_map_resumes_to_the_uninterrupted_one() {
    let dir = std::env::temp_dir().join(format!("antik-reach-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (full, out) = (dir.join("full.npz"), dir.join("map.npz"));
    let args = |o: &std::path::Path| -> Vec<String> {
        [
            "reach",
            "--robot",
            "ur5",
            "--resolution",
            "0.12",
            "--orientations",
            "10",
            "--block",
            "1",
            "--keep-solutions",
            "--quiet",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([o.display().to_string()])
        .collect()
    };
    let a: Vec<String> = args(&full);
    let (code, err) = antik(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, Some(0), "{err}");
    let child = antik_bin()
        .args(args(&out))
        .env("RAYON_NUM_THREADS", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let partial = dir.join("map.npz.partial");
    interrupt_when(&child, || {
        std::fs::read_to_string(&partial).map_or(0, |t| t.lines().count()) >= 2
    });
    let o = child.wait_with_output().unwrap();
    if o.status.success() {
        // It finished before the signal arrived: nothing to resume.
        assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&full).unwrap());
        return;
    }
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("--resume") && err.contains("segments"),
        "{err}"
    );
    assert!(!out.exists());
    // Other options: refused, the partial kept.
    let mut other = args(&out);
    other[6] = "11".into();
    other.push("--resume".into());
    let (code, err) = antik(&other.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("other options"), "{err}");
    assert!(partial.exists());
    // A torn last line (a kill mid-write) is dropped, and the map resumes.
    let mut text = std::fs::read(&partial).unwrap();
    text.extend_from_slice(b"{\"segment\": 9, \"rej");
    std::fs::write(&partial, text).unwrap();
    let mut again = args(&out);
    again.push("--resume".into());
    let (code, err) = antik(&again.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, Some(0), "{err}");
    assert!(
        std::fs::read(&out).unwrap() == std::fs::read(&full).unwrap(),
        "the resumed map differs from the uninterrupted one"
    );
    std::fs::remove_dir_all(&dir).ok();
}
