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
        let chain = &antik_core::robot::builtin(name).unwrap();
        let b = ReachBound::of(chain);
        let mut rng = antik_cli::bench::SplitMix64(11);
        for _ in 0..3000 {
            let q = antik_cli::bench::random_q(chain, &mut rng);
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
    let c = antik::reach::reach_check(&solver, &map, 300, 200, 5);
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
    let b = ReachBound::of(&antik_core::robot::builtin("puma560").unwrap());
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
    let partial = dir.join("map.npz.partial");
    let o = interrupted(&args(&out), &partial);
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
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("another map") && err.contains("orientations"),
        "{err}"
    );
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

/// `antik ARGS` on one thread, sent Ctrl-C once its `partial` holds two segments.
fn interrupted(args: &[String], partial: &std::path::Path) -> std::process::Output {
    let child = antik_bin()
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    interrupt_when(&child, || {
        std::fs::read_to_string(partial).map_or(0, |t| t.lines().count()) >= 2
    });
    child.wait_with_output().unwrap()
}

/// A map of a robot file with a world and spheres, interrupted after two segments:
/// its folder, the arguments (all files in the folder) and the uninterrupted map.
fn interrupted_map(tag: &str) -> Option<(std::path::PathBuf, Vec<String>, Vec<u8>)> {
    let dir = crate::support::scratch_dir(tag);
    for (from, to) in [
        ("data/robots/panda.toml", "r.toml"),
        ("data/robots/panda_spheres.yml", "s.yml"),
        ("data/worlds/cubby.yml", "w.yml"),
    ] {
        let from = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(from);
        std::fs::copy(from, dir.join(to)).unwrap();
    }
    let p = |name: &str| dir.join(name).display().to_string();
    let args = |out: &str| -> Vec<String> {
        [
            "reach",
            "--robot",
            &p("r.toml"),
            "--spheres",
            &p("s.yml"),
            "--world",
            &p("w.yml"),
            "--resolution",
            "0.25",
            "--orientations",
            "4",
            "--block",
            "1",
            "--keep-solutions",
            "--quiet",
            "--out",
            out,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let full = p("full.npz");
    let (code, _, err) =
        crate::support::run(&args(&full).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, Some(0), "{err}");
    let out = p("m.npz");
    let o = interrupted(&args(&out), &dir.join("m.npz.partial"));
    if o.status.success() {
        eprintln!("the map finished before the signal: nothing to resume");
        return None;
    }
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut a = args(&out);
    a.push("--resume".into());
    Some((dir, a, std::fs::read(&full).unwrap()))
}

/// The partial's first two lines, `lines`, with the second edited as this map would
/// never have written it: what each edit does, and the lines.
fn tampered(lines: &[&str]) -> Vec<(&'static str, Vec<String>)> {
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let line: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    let arr = |v: &serde_json::Value, k: &str| v[k].as_array().unwrap().clone();
    assert!(arr(&line, "reached").len() >= 2 && !arr(&line, "rejected").is_empty());
    let edits: Vec<(&'static str, Edit)> = vec![
        (
            "a joint outside its limits",
            Box::new(|l| l["q"][0][0] = 9.0.into()),
        ),
        (
            "reached out of order",
            Box::new(move |l| {
                let mut r = arr(l, "reached");
                r.swap(0, 1);
                l["reached"] = r.into();
            }),
        ),
        (
            "a reached query twice",
            Box::new(move |l| {
                let mut r = arr(l, "reached");
                r[1] = r[0].clone();
                l["reached"] = r.into();
            }),
        ),
        (
            "reached and rejected",
            Box::new(move |l| {
                let mut r = arr(l, "reached");
                r[0] = arr(l, "rejected")[0].clone();
                l["reached"] = r.into();
            }),
        ),
        (
            "a negative manipulability",
            Box::new(|l| l["manipulability"][0] = (-1.0).into()),
        ),
        ("an unknown key", Box::new(|l| l["extra"] = 1.into())),
        (
            "a rejected query dropped",
            Box::new(move |l| {
                let mut r = arr(l, "rejected");
                r.pop();
                l["rejected"] = r.into();
            }),
        ),
        (
            "a count that does not add up",
            Box::new(|l| l["solved"] = 1.into()),
        ),
    ];
    let mut out: Vec<(&'static str, Vec<String>)> = edits
        .into_iter()
        .map(|(what, edit)| {
            let mut l = line.clone();
            edit(&mut l);
            (what, vec![lines[0].to_string(), l.to_string()])
        })
        .collect();
    out.push((
        "the first line twice",
        vec![lines[0].into(), lines[0].into()],
    ));
    out
}

#[test]
fn a_resume_refuses_edited_inputs_and_a_partial_it_cannot_trust() {
    let Some((dir, args, full)) = interrupted_map("reach-trust") else {
        return;
    };
    let resume = || {
        let (code, _, err) =
            crate::support::run(&args.iter().map(String::as_str).collect::<Vec<_>>());
        (code, err)
    };
    let partial = dir.join("m.npz.partial");
    let (kept, meta) = (
        std::fs::read(&partial).unwrap(),
        std::fs::read(dir.join("m.npz.partial.meta")).unwrap(),
    );
    // An edited robot, world or sphere file (same paths, other content): refused
    // with exit 3, the partial kept.
    for (file, from, to) in [
        ("r.toml", "d = 0.316", "d = 0.35"),
        ("w.yml", "dims: [0.3, 0.4, 0.18]", "dims: [0.3, 0.4, 0.28]"),
        ("s.yml", "radius: 0.06", "radius: 0.07"),
    ] {
        let path = dir.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{file}");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let (code, err) = resume();
        assert_eq!(code, Some(3), "{file} edited: {err}");
        assert!(err.contains("another map"), "{file}: {err}");
        assert_eq!(
            std::fs::read(&partial).unwrap(),
            kept,
            "{file}: the partial changed"
        );
        std::fs::write(&path, text).unwrap();
    }
    // No fingerprint beside the partial: exit 3 (as solve's resume), not 2.
    std::fs::remove_file(dir.join("m.npz.partial.meta")).unwrap();
    let (code, err) = resume();
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("fingerprint"), "{err}");
    std::fs::write(dir.join("m.npz.partial.meta"), &meta).unwrap();
    // Lines that this map would not have written: each refused, naming the line.
    let text = String::from_utf8(kept.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let tampered = tampered(&lines);
    for (what, ls) in &tampered {
        std::fs::write(&partial, ls.join("\n") + "\n").unwrap();
        let (code, err) = resume();
        assert_eq!(code, Some(3), "{what}: {err}");
        assert!(err.contains("line 2:"), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    // The duplicate says which segment belongs there.
    assert!(resume().1.contains("segment 1 belongs"));
    // Untouched, it resumes to the uninterrupted map, byte for byte.
    std::fs::write(&partial, &kept).unwrap();
    let (code, err) = resume();
    assert_eq!(code, Some(0), "{err}");
    assert!(
        std::fs::read(dir.join("m.npz")).unwrap() == full,
        "the resumed map differs from the uninterrupted one"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_restored_map_holds_every_digit() {
    // Every solution and manipulability of a map, written as checkpoint lines and
    // restored: bit for bit the same (JSON's shortest digits parse back exactly).
    let robot = Robot::builtin("ur5").unwrap();
    let solver = Solver::builder(&robot)
        .max_iter(6)
        .backend(antik::Backend::Cpu)
        .build()
        .unwrap();
    let opts = ReachOptions {
        resolution: 0.3,
        orientations: 6,
        keep_solutions: true,
        block: 1,
        ..ReachOptions::default()
    };
    // The lines a run writes, one after each segment.
    let mut text = String::new();
    let empty = antik::reach::ReachMap::empty(&solver, &opts).unwrap();
    let mut k = 0;
    let map = antik::reach::reach_map_from(
        &solver,
        &opts,
        empty,
        0,
        &mut |m, voxels| {
            text += &(m.segment_line(k, voxels) + "\n");
            k += 1;
            Ok(())
        },
        &mut |_, _| true,
    )
    .unwrap();
    let segments = map.segments(&opts);
    let (back, done, bytes) =
        antik::reach::ReachMap::restore(&solver, &opts, "t.partial", &text).unwrap();
    assert_eq!((done, bytes), (segments.len(), text.len()));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(back.q.as_ref().unwrap()),
        bits(map.q.as_ref().unwrap())
    );
    assert_eq!(bits(&back.manipulability), bits(&map.manipulability));
    assert_eq!(
        (back.reached, back.rejected),
        (map.reached.clone(), map.rejected.clone())
    );
    // A torn last line is dropped, and only it.
    let torn = format!("{text}{{\"segment\": 9");
    let (_, done, bytes) =
        antik::reach::ReachMap::restore(&solver, &opts, "t.partial", &torn).unwrap();
    assert_eq!((done, bytes), (segments.len(), text.len()));
    // Any f64, through JSON and back, is itself.
    let mut rng = antik_cli::bench::SplitMix64(3);
    for _ in 0..200_000 {
        let x = f64::from_bits(rng.next_u64());
        if x.is_finite() {
            let y: f64 = serde_json::from_str(&serde_json::to_string(&x).unwrap()).unwrap();
            assert_eq!(x.to_bits(), y.to_bits(), "{x:e}");
        }
    }
}

#[test]
fn outputs_may_not_overwrite_each_other_or_an_input() {
    let dir = crate::support::scratch_dir("reach-outputs");
    let m = dir.join("m.npz").display().to_string();
    for other in [
        m.clone(),
        format!("{m}.partial"),
        format!("{}/./m.npz", dir.display()),
    ] {
        let (code, _, err) = crate::support::run(&[
            "reach",
            "--robot",
            "ur5",
            "--resolution",
            "0.4",
            "--orientations",
            "2",
            "--out",
            &m,
            "--plot",
            &other,
        ]);
        assert_eq!(code, Some(2), "{other}: {err}");
        assert!(err.contains("plot") && err.contains("same file"), "{err}");
        assert!(!dir.join("m.npz").exists());
    }
    // A plot path that cannot be written is named as the plot.
    let (code, _, err) = crate::support::run(&[
        "reach",
        "--robot",
        "ur5",
        "--resolution",
        "0.4",
        "--orientations",
        "2",
        "--out",
        &m,
        "--plot",
        "nowhere/m.svg",
    ]);
    assert_ne!(code, Some(0), "{err}");
    assert!(
        err.contains("nowhere/m.svg") && !err.contains("`out`"),
        "{err}"
    );
    for cmd in [
        &["fuzzy"][..],
        &["paper", "--seeds", "1", "--iterations", "2"][..],
    ] {
        let mut a = cmd.to_vec();
        let d = dir.display().to_string();
        a.extend(["--plot", &d]);
        let (code, _, err) = crate::support::run(&a);
        assert_ne!(code, Some(0), "{cmd:?}: {err}");
        assert!(err.contains("directory"), "{cmd:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_check_uses_the_maps_collision_model_and_says_what_it_skips() {
    // A map in a world: the queries it leaves unreached are checked collision-free,
    // so the map's true misses are rare (a plain multistart called most of them
    // solvable, through the obstacles).
    let robot = Robot::builtin("panda").unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let c = antik::Collision::from_files(
        &robot,
        &root.join("data/robots/panda_spheres.yml"),
        Some(&root.join("data/worlds/cubby.yml")),
    )
    .unwrap();
    let solver = Solver::builder(&robot)
        .max_iter(6)
        .collision(&c)
        .backend(antik::Backend::Cpu)
        .build()
        .unwrap();
    let opts = ReachOptions {
        resolution: 0.2,
        orientations: 8,
        keep_solutions: true,
        ..ReachOptions::default()
    };
    let map = reach_map(&solver, &opts, &mut |_, _| true).unwrap();
    let k = antik::reach::reach_check(&solver, &map, 60, 40, 3);
    assert!(k.collision && k.solutions_kept);
    assert_eq!(k.reached_confirmed, k.reached_checked);
    assert!(k.boundary_checked >= 30, "{k:?}");
    assert!(k.boundary_solved * 10 <= k.boundary_checked, "{k:?}");
    assert_eq!(k.rejected_solved, 0);
    // Without kept solutions the reached queries are not checked, and it says so.
    let (code, out, err) = crate::support::run(&[
        "reach",
        "--robot",
        "ur5",
        "--resolution",
        "0.4",
        "--orientations",
        "2",
        "--quiet",
        "--out",
        &crate::support::scratch_dir("reach-check")
            .join("m.npz")
            .display()
            .to_string(),
        "--check",
        "5",
        "--check-starts",
        "3",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("not checked") && !out.contains("0/0"), "{out}");
    let (code, _, err) = crate::support::run(&[
        "reach",
        "--robot",
        "ur5",
        "--out",
        "x.npz",
        "--check",
        "5",
        "--check-starts",
        "0",
    ]);
    assert_eq!(code, Some(2), "{err}");
}

#[test]
fn a_map_too_large_for_its_memory_is_refused_before_it_is_made() {
    let dir = crate::support::scratch_dir("reach-memory");
    let m = dir.join("m.npz").display().to_string();
    let (code, _, err) = crate::support::run(&[
        "reach",
        "--robot",
        "ur5",
        "--orientations",
        "20000",
        "--keep-solutions",
        "--out",
        &m,
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("MiB") && err.contains("max_memory"), "{err}");
    assert!(!dir.join("m.npz.partial").exists());
    // The estimate is the library's: over its bound, an error, not an abort.
    let robot = Robot::builtin("ur5").unwrap();
    let solver = Solver::builder(&robot)
        .backend(antik::Backend::Cpu)
        .build()
        .unwrap();
    let opts = ReachOptions {
        orientations: 20_000,
        keep_solutions: true,
        ..ReachOptions::default()
    };
    let need = antik::reach::ReachMap::memory(&solver, &opts).unwrap();
    assert!(need > 8 << 30, "{need}");
    assert!(antik::reach::ReachMap::empty(&solver, &opts).is_err());
    std::fs::remove_dir_all(&dir).ok();
}
