//! Base placement (`antik::place`, `antik place`): a base known by construction is
//! found, the placement agrees with brute force (IK at every base of a grid), the
//! solutions are graded by an FK written out from Franka's DH table (not antik's),
//! the world moves with the base, and maps of another robot or tolerance, and bad
//! input, are refused.

use crate::support::{Rng, random_q, run, scratch_dir};
use antik::place::{BaseGrid, PlaceOptions, base_pose, confirm, place, vote};

/// The arm's base at `b` (`x, y, yaw, z`) behind `mount`, as an [`Iso`].
fn base_at(b: [f64; 4], mount: &Iso) -> Iso {
    Iso::from(base_pose(b, &(*mount).into()))
}
use antik::reach::{Grid, ReachMap, ReachOptions, orientations, reach_map};
use antik::{Robot, Solver};
use antik_core::math::Iso;
use glam::DAffine3;
use std::sync::OnceLock;

/// Franka's modified DH table (a, d, α) and the flange 0.107 m along z, multiplied
/// out here: the judge of every solution (antik's FK is not used).
fn panda_fk(q: &[f64]) -> Iso {
    use std::f64::consts::FRAC_PI_2 as H;
    let rows = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -H),
        (0.0, 0.316, H),
        (0.0825, 0.0, H),
        (-0.0825, 0.384, -H),
        (0.0, 0.0, H),
        (0.088, 0.0, H),
    ];
    let mut t = Iso::IDENTITY;
    for (k, &(a, d, alpha)) in rows.iter().enumerate() {
        // Craig: Rx(α) · Tx(a) · Rz(θ) · Tz(d).
        t = t
            .mul(&Iso::rot_x(alpha))
            .mul(&Iso::trans(a, 0.0, 0.0))
            .mul(&Iso::rot_z(q[k]))
            .mul(&Iso::trans(0.0, 0.0, d));
    }
    t.mul(&Iso::trans(0.0, 0.0, 0.107))
}

/// Franka's joint limits (rad), from its datasheet.
const PANDA_LIMITS: [[f64; 2]; 7] = [
    [-2.8973, 2.8973],
    [-1.7628, 1.7628],
    [-2.8973, 2.8973],
    [-3.0718, -0.0698],
    [-2.8973, 2.8973],
    [-0.0175, 3.7525],
    [-2.8973, 2.8973],
];

/// Whether `q` reaches `task` (world frame) from the arm base `base`, by the judge:
/// inside Franka's limits, within 1e-4 m and 1e-3 rad.
fn judged(q: &[f64], base: &Iso, task: &Iso) -> bool {
    let inside = q
        .iter()
        .zip(PANDA_LIMITS)
        .all(|(v, [lo, hi])| *v >= lo - 1e-9 && *v <= hi + 1e-9);
    let got = base.mul(&panda_fk(q));
    let dp = (0..3)
        .map(|i| (got.t[i] - task.t[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let tr: f64 = (0..3)
        .map(|i| (0..3).map(|j| got.r[j][i] * task.r[j][i]).sum::<f64>())
        .sum();
    let angle = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    inside && dp < 1e-4 && angle < 1e-3
}

fn panda() -> &'static Robot {
    static R: OnceLock<Robot> = OnceLock::new();
    R.get_or_init(|| Robot::builtin("panda").unwrap())
}

/// The Panda's 10 cm map (50 orientations), built once for the tests here.
fn panda_map() -> &'static ReachMap {
    static M: OnceLock<ReachMap> = OnceLock::new();
    M.get_or_init(|| {
        let solver = Solver::builder(panda()).max_iter(6).build().unwrap();
        let opts = ReachOptions {
            resolution: 0.1,
            ..ReachOptions::default()
        };
        reach_map(&solver, &opts, &mut |_, _| true).unwrap()
    })
}

/// `n` tasks the Panda reaches from `base`: FK of random joints, moved by `base`.
fn tasks_from(base: &Iso, n: usize, seed: u64) -> Vec<Iso> {
    let chain = panda().chain();
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| base.mul(&chain.fk(&random_q(chain, &mut rng))))
        .collect()
}

fn affine(t: &[Iso]) -> Vec<DAffine3> {
    t.iter().map(|&i| i.into()).collect()
}

#[test]
fn the_vote_finds_a_base_known_by_construction() {
    // A map by hand: reached only in a box of voxels, and only at orientations
    // whose tool z axis points along +x: one base (position, yaw, height, behind a
    // mount) puts every task in it.
    let grid = Grid::new([-1.0, 1.0, -1.0, 1.0, -0.5, 1.0], 0.1).unwrap();
    let rots = orientations(30);
    let (nv, no) = (grid.len(), rots.len());
    let zx = |q: &[f64; 4]| Iso::from_quat(q[0], q[1], q[2], q[3]).r[0][2];
    let inside = |c: [f64; 3]| {
        (0.2..0.6).contains(&c[0]) && (-0.1..0.2).contains(&c[1]) && (0.1..0.4).contains(&c[2])
    };
    let mut reached = vec![false; nv * no];
    for v in 0..nv {
        for (o, q) in rots.iter().enumerate() {
            reached[v * no + o] = inside(grid.center(v)) && zx(q) > 0.0;
        }
    }
    let map = ReachMap {
        centers: (0..nv).map(|v| grid.center(v)).collect(),
        orientations: rots.clone(),
        rejected: vec![false; nv * no],
        index: vec![0.0; nv],
        manipulability: vec![1.0; nv],
        q: None,
        dof: 7,
        solved: nv * no,
        seeded: 0,
        fingerprint: String::new(),
        part: None,
        reached,
        grid,
    };
    let mount = Iso::trans(0.05, 0.0, 0.3).mul(&Iso::rot_z(0.3));
    let truth = [0.4, -0.2, std::f64::consts::TAU * 3.0 / 8.0, 0.1];
    let arm = base_at(truth, &mount);
    // Tasks at the box's voxel centres (a base moved by a voxel leaves a face of
    // them out), their orientations well inside the reached set.
    let good: Vec<&[f64; 4]> = rots.iter().filter(|q| zx(q) > 0.7).collect();
    assert!(good.len() >= 3);
    let mut tasks = Vec::new();
    for (k, v) in (0..nv).filter(|&v| inside(map.grid.center(v))).enumerate() {
        let q = good[k % good.len()];
        let t = Iso {
            t: map.grid.center(v),
            ..Iso::from_quat(q[0], q[1], q[2], q[3])
        };
        tasks.push(arm.mul(&t));
    }
    assert_eq!(tasks.len(), 36);
    let opts = PlaceOptions {
        region: [0.0, 1.0, -0.6, 0.4],
        step: Some(0.1),
        heights: vec![0.0, 0.1, 0.2, 0.3],
        yaw_steps: 8,
        mount: mount.into(),
        confirm: 1,
        climb: 0,
    };
    let grid = BaseGrid::new(&opts, 0.1).unwrap();
    assert_eq!(grid.shape(), [11, 11, 8, 4]);
    let v = vote(&map, &affine(&tasks), grid, &mount.into(), &|_| false);
    let best = v.top(1)[0];
    let b = v.grid.base(best);
    for k in 0..4 {
        assert!(
            (b[k] - truth[k]).abs() < 1e-9,
            "best {b:?}, truth {truth:?}"
        );
    }
    assert!(v.estimate[best] > 0.99, "{}", v.estimate[best]);
    // One yaw step off, or one height off, and the estimate falls.
    for (i, _) in v.estimate.iter().enumerate() {
        let c = v.grid.base(i);
        let off = (c[0] - truth[0]).abs() + (c[1] - truth[1]).abs() > 0.15
            || (c[2] - truth[2]).abs() > 1e-9
            || (c[3] - truth[3]).abs() > 0.15;
        if off {
            assert!(v.estimate[i] < 0.9, "{c:?}: {}", v.estimate[i]);
        }
    }
    // A blocked base is never a candidate.
    let blocked = |b: &DAffine3| {
        (b.translation.x - arm.t[0]).abs() < 1e-9 && (b.translation.y - arm.t[1]).abs() < 1e-9
    };
    let grid = BaseGrid::new(&opts, 0.1).unwrap();
    let v = vote(&map, &affine(&tasks), grid, &mount.into(), &blocked);
    let other = v.grid.base(v.top(1)[0]);
    assert!((other[0] - truth[0]).abs() + (other[1] - truth[1]).abs() > 1e-9);
}

#[test]
fn a_panda_base_known_by_construction_is_found_and_confirmed() {
    let truth = [0.7, -0.3, 1.0, 0.0];
    let arm = base_at(truth, &Iso::IDENTITY);
    let tasks = tasks_from(&arm, 40, 3);
    let solver = Solver::builder(panda()).build().unwrap();
    let opts = PlaceOptions {
        region: [0.2, 1.2, -0.8, 0.2],
        step: Some(0.05),
        yaw_steps: 8,
        ..PlaceOptions::default()
    };
    let p = place(&solver, panda_map(), &affine(&tasks), &opts).unwrap();
    assert!(p.candidates.len() >= 10);
    let best = &p.candidates[0];
    assert_eq!(best.confirmed, 1.0, "{best:?}");
    let d = ((best.base[0] - truth[0]).powi(2) + (best.base[1] - truth[1]).powi(2)).sqrt();
    assert!(
        d < 0.05 * 2f64.sqrt() + 1e-9,
        "best {:?}, truth {truth:?}",
        best.base
    );
    // Ranked: the share confirmed never rises down the list.
    assert!(
        p.candidates
            .windows(2)
            .all(|w| w[0].confirmed >= w[1].confirmed)
    );
    // Every solution, graded by Franka's DH table, reaches its task from that base.
    let at = base_at(best.base, &Iso::IDENTITY);
    for (t, q) in tasks.iter().zip(&best.q) {
        assert!(judged(q.as_ref().unwrap(), &at, t));
    }
}

#[test]
fn placement_agrees_with_brute_force_on_a_small_grid() {
    // Tasks from two bases (a set no single base need reach in full); brute force
    // solves every task at every base of a 7 × 7 × 4 grid.
    let mut tasks = tasks_from(&base_at([0.6, -0.2, 0.0, 0.0], &Iso::IDENTITY), 20, 7);
    tasks.extend(tasks_from(
        &base_at([0.9, 0.1, 0.0, 0.0], &Iso::IDENTITY),
        10,
        8,
    ));
    let solver = Solver::builder(panda()).build().unwrap();
    let opts = PlaceOptions {
        region: [0.4, 1.0, -0.5, 0.1],
        step: Some(0.1),
        yaw_steps: 4,
        ..PlaceOptions::default()
    };
    let p = place(&solver, panda_map(), &affine(&tasks), &opts).unwrap();
    let grid = &p.vote.grid;
    let bases: Vec<Iso> = (0..grid.len())
        .map(|i| base_at(grid.base(i), &Iso::IDENTITY))
        .collect();
    let brute = confirm(&solver, &affine(&tasks), &affine(&bases)).unwrap();
    let share = |i: usize| {
        let ok = brute[i]
            .iter()
            .zip(&tasks)
            .filter(|(q, t)| q.as_ref().is_some_and(|q| judged(q, &bases[i], t)))
            .count();
        ok as f64 / tasks.len() as f64
    };
    let shares: Vec<f64> = (0..grid.len()).map(share).collect();
    let mut sorted = shares.clone();
    sorted.sort_by(|a, b| b.total_cmp(a));
    let best = &p.candidates[0];
    assert!(
        shares[best.index] >= sorted[2],
        "the best base reaches {}, brute force's top 3 {:?}",
        shares[best.index],
        &sorted[..3]
    );
    // The confirmation is brute force's own answer at those bases (same rows).
    let mut gap = 0.0;
    for c in &p.candidates {
        assert_eq!(c.confirmed, shares[c.index], "{:?}", c.base);
    }
    for c in p
        .candidates
        .iter()
        .filter(|c| p.vote.top(10).contains(&c.index))
    {
        gap += (c.confirmed - c.estimate).abs() / 10.0;
    }
    // The climb ends on a base no confirmed grid neighbour beats, and never below
    // the best of the vote's top 10.
    let confirmed: std::collections::HashMap<usize, f64> = p
        .candidates
        .iter()
        .map(|c| (c.index, c.confirmed))
        .collect();
    let top10 = p.vote.top(10);
    assert!(top10.iter().all(|i| shares[*i] <= best.confirmed));
    assert!(
        grid.neighbours(best.index)
            .iter()
            .all(|n| confirmed.get(n).is_none_or(|&s| s <= best.confirmed))
    );
    println!(
        "brute force: best {:.3}, top 3 {:?}; placement's best {:.3}; top-10 mean |confirmed − estimate| {:.3}",
        sorted[0],
        &sorted[..3],
        best.confirmed,
        gap
    );
    // A 10 cm map of 50 orientations underestimates reachable tasks (measured
    // figures at 5 cm in docs/BENCHMARKS.md).
    assert!(
        gap < 0.15,
        "the vote's estimate is {gap} off the confirmed share"
    );
}

#[test]
fn the_world_moves_with_the_base() {
    let robot = panda();
    let spheres = std::fs::read_to_string("data/robots/panda_spheres.yml").unwrap();
    // A box in the world frame, and a base 1 m away turned by 90°.
    let world = "cuboid:\n  box: {dims: [0.2, 0.2, 0.2], pose: [1.45, 0.0, 0.5, 1, 0, 0, 0]}\n";
    let c =
        antik::Collision::from_yaml(robot, &spheres, "panda_spheres.yml", Some((world, "w.yml")))
            .unwrap();
    let solver = Solver::builder(robot)
        .collision(&c)
        .solutions(4)
        .build()
        .unwrap();
    let base = base_at([1.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0], &Iso::IDENTITY);
    let placed = solver.placed_at(&base.into()).unwrap();
    // The world in the arm's frame: the box 0.45 m along the arm's −y.
    let m = placed.options().collision.as_ref().unwrap();
    let shape = &m.world[0].1;
    assert!(shape.distance([0.0, -0.45, 0.5]) < -0.09);
    assert!(shape.distance([0.45, 0.0, 0.5]) > 0.2);
    // Solutions for tasks around the box are clear of it in the world frame, by the
    // spheres placed by hand.
    let tasks = tasks_from(&base, 30, 11);
    let arm: Vec<DAffine3> = tasks.iter().map(|t| base.inverse().mul(t).into()).collect();
    let out = placed.solve(&arm).unwrap();
    let boxed = |p: [f64; 3]| {
        let d: [f64; 3] = std::array::from_fn(|i| (p[i] - [1.45, 0.0, 0.5][i]).abs() - 0.1);
        let outside = d.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
        outside + d[0].max(d[1]).max(d[2]).min(0.0)
    };
    let mut solved = 0;
    for o in &out {
        for s in o.solutions.iter().filter(|_| o.converged()) {
            solved += 1;
            for sp in c.spheres_at(robot, &s.q).unwrap() {
                let p = base.point(sp.center);
                assert!(boxed(p) >= sp.radius - 1e-6, "{} at {p:?}", sp.link);
            }
        }
    }
    assert!(solved > 20);
    // The base's own spheres inside an obstacle block the base; elsewhere not.
    assert!(solver.base_collides(&Iso::trans(1.45, 0.0, 0.45).into()));
    assert!(!solver.base_collides(&base.into()));
}

#[test]
fn maps_of_another_robot_or_tolerance_are_refused() {
    use antik::reach::{check_meta, solver_meta};
    let meta = |s: &Solver| serde_json::Value::Object(solver_meta(s)).to_string();
    let p = Solver::builder(panda()).build().unwrap();
    assert!(check_meta(&meta(&p), &p, "m.npz").is_ok());
    let ur5 = Robot::builtin("ur5").unwrap();
    let u = Solver::builder(&ur5).build().unwrap();
    let e = check_meta(&meta(&u), &p, "m.npz").unwrap_err().to_string();
    assert!(e.contains("m.npz") && e.contains("ur5"), "{e}");
    let loose = Solver::builder(panda()).pos_tol(1e-3).build().unwrap();
    let e = check_meta(&meta(&loose), &p, "m.npz")
        .unwrap_err()
        .to_string();
    assert!(e.contains("pos_tol"), "{e}");
    let held = Solver::builder(panda()).fix(1, 0.0).build().unwrap();
    let e = check_meta(&meta(&held), &p, "m.npz")
        .unwrap_err()
        .to_string();
    assert!(e.contains("another model"), "{e}");
    let free = Solver::builder(panda()).position_only().build().unwrap();
    let e = check_meta(&meta(&free), &p, "m.npz")
        .unwrap_err()
        .to_string();
    assert!(e.contains("per-axis"), "{e}");
    let mut with_world = solver_meta(&p);
    with_world.insert("has_world".into(), true.into());
    let e = check_meta(
        &serde_json::Value::Object(with_world).to_string(),
        &p,
        "m.npz",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("world"), "{e}");
    assert!(check_meta("not json", &p, "m.npz").is_err());
}

/// A UR5 map `name` in `dir` by `antik reach`: `tiny`, one voxel of 4
/// orientations; else the whole reach at 20 cm, 8 orientations.
fn ur5_map(dir: &std::path::Path, name: &str, tiny: bool) -> std::path::PathBuf {
    let m = dir.join(name);
    let grid: &[&str] = if tiny {
        &[
            "--resolution",
            "0.1",
            "--orientations",
            "4",
            "--bounds",
            "0.3,0.4,0,0.1,0.3,0.4",
        ]
    } else {
        &["--resolution", "0.2", "--orientations", "8"]
    };
    let mut args = vec![
        "reach",
        "--robot",
        "ur5",
        "--quiet",
        "--out",
        m.to_str().unwrap(),
    ];
    args.extend(grid);
    let (code, _, err) = run(&args);
    assert_eq!(code, Some(0), "{err}");
    m
}

#[test]
fn the_command_line_refuses_another_robots_map() {
    // A UR5 map given to a Panda placement exits 3.
    let dir = scratch_dir("place-refuse");
    let m = ur5_map(&dir, "ur5.npz", true);
    let tasks = dir.join("t.csv");
    std::fs::write(&tasks, "x,y,z,qw,qx,qy,qz\n0.5,0,0.5,0,1,0,0\n").unwrap();
    let out = dir.join("p.npz");
    let place = |robot: &str, extra: &[&str]| {
        let mut args = vec![
            "place",
            "--robot",
            robot,
            "--tasks",
            tasks.to_str().unwrap(),
            "--map",
            m.to_str().unwrap(),
            "--region",
            "0,0.1,0,0.1",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        run(&args)
    };
    let (code, _, err) = place("panda", &[]);
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("ur5.npz") && err.contains("robot `ur5`"),
        "{err}"
    );
    let (code, _, err) = place("ur5", &["--pos-tol", "1e-3"]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("pos_tol"), "{err}");
    assert!(!out.exists());
    let (code, stdout, err) = place("ur5", &["--confirm", "2", "--yaw-steps", "2"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        stdout.starts_with("rank,x,y,yaw,z,score,estimate,confirmed\n1,"),
        "{stdout}"
    );
    // A map file that is not one, or lacks a member, exits 3 naming it.
    let junk = dir.join("junk.npz");
    std::fs::write(&junk, b"PK not a zip").unwrap();
    let (code, _, err) = run(&[
        "place",
        "--robot",
        "ur5",
        "--tasks",
        tasks.to_str().unwrap(),
        "--map",
        junk.to_str().unwrap(),
        "--region",
        "0,0.1,0,0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("junk.npz"), "{err}");
}

#[test]
fn bad_placement_input_is_refused() {
    let dir = scratch_dir("place-bad");
    let m = ur5_map(&dir, "m.npz", true);
    let good = dir.join("t.csv");
    std::fs::write(&good, "x,y,z,qw,qx,qy,qz\n0.5,0,0.5,0,1,0,0\n").unwrap();
    let nan = dir.join("nan.csv");
    std::fs::write(
        &nan,
        "x,y,z,qw,qx,qy,qz\n0.5,0,0.5,0,1,0,0\n0.5,nan,0.5,0,1,0,0\n",
    )
    .unwrap();
    let skew = dir.join("skew.csv");
    std::fs::write(&skew, "x,y,z,qw,qx,qy,qz\n0.5,0,0.5,0,2,0,0\n").unwrap();
    let out = dir.join("p.npz");
    let place = |tasks: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "place",
            "--robot",
            "ur5",
            "--tasks",
            tasks.to_str().unwrap(),
            "--map",
            m.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        if !extra.contains(&"--region") {
            args.extend(["--region", "0,0.1,0,0.1"]);
        }
        args.extend(extra);
        run(&args)
    };
    for (extra, code, says) in [
        (vec!["--region", "1,0,0,1"], 2, "empty"),
        (vec!["--region", "0,1,0"], 2, "four numbers"),
        (vec!["--region", "0,nan,0,1"], 2, "finite"),
        (vec!["--yaw-steps", "0"], 2, "yaw"),
        (vec!["--step", "0"], 2, "step"),
        (vec!["--step", "-0.1"], 2, "step"),
        (vec!["--z-range", "0,1,0"], 2, "step"),
        (vec!["--z-range", "1,0,0.1"], 2, "a ≤ b"),
        (vec!["--confirm", "0"], 2, "confirm"),
        (vec!["--mount", "0,0,0,1,0,0"], 2, "seven"),
        (vec!["--mount", "0,0,0,2,0,0,0"], 2, "mount"),
        (
            vec!["--region", "-100,100,-100,100", "--step", "0.0001"],
            2,
            "candidate",
        ),
    ] {
        let (c, _, err) = place(&good, &extra);
        assert_eq!(c, Some(code), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?}");
    }
    let (c, _, err) = place(&nan, &[]);
    assert_eq!(c, Some(3), "{err}");
    assert!(err.contains("nan.csv") && err.contains("row 2"), "{err}");
    let (c, _, err) = place(&skew, &[]);
    assert_eq!(c, Some(3), "{err}");
    assert!(err.contains("skew.csv"), "{err}");
    // The output may not overwrite an input.
    let (c, _, err) = run(&[
        "place",
        "--robot",
        "ur5",
        "--tasks",
        good.to_str().unwrap(),
        "--map",
        m.to_str().unwrap(),
        "--region",
        "0,0.1,0,0.1",
        "--out",
        m.to_str().unwrap(),
    ]);
    assert_ne!(c, Some(0), "{err}");
    assert!(ReachMap::read_npz(&m).is_ok());
}

#[test]
fn a_placement_npz_holds_what_the_readme_says() {
    let dir = scratch_dir("place-npz");
    let m = ur5_map(&dir, "m.npz", false);
    let ur5 = Robot::builtin("ur5").unwrap();
    let mut rng = Rng(2);
    let arm = base_at([0.3, 0.2, 0.5, 0.1], &Iso::IDENTITY);
    let mut csv = String::from("x,y,z,qw,qx,qy,qz\n");
    for _ in 0..6 {
        let t = arm.mul(&Iso::from(
            ur5.fk(&random_q(ur5.chain(), &mut rng)).unwrap(),
        ));
        let q = t.to_quat();
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            t.t[0], t.t[1], t.t[2], q[0], q[1], q[2], q[3]
        );
    }
    let tasks = dir.join("t.csv");
    std::fs::write(&tasks, csv).unwrap();
    let out = dir.join("p.npz");
    let svg = dir.join("p.svg");
    let (code, stdout, err) = run(&[
        "place",
        "--robot",
        "ur5",
        "--tasks",
        tasks.to_str().unwrap(),
        "--map",
        m.to_str().unwrap(),
        "--region",
        "0,0.6,0,0.4",
        "--step",
        "0.2",
        "--yaw-steps",
        "4",
        "--z-range",
        "0,0.2,0.1",
        "--confirm",
        "5",
        "--mount",
        "0,0,0,1,0,0,0",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(stdout.lines().count(), 6, "{stdout}");
    let a = antik::io::npz::read_npz(&std::fs::read(&out).unwrap(), "p.npz").unwrap();
    let shape = |k: &str| a[k].0.clone();
    assert_eq!(shape("score"), [4, 3, 4, 3]);
    assert_eq!(shape("estimate"), [4, 3, 4, 3]);
    assert_eq!(shape("candidates"), [5, 4]);
    assert_eq!(shape("confirmed"), [5]);
    assert_eq!(shape("q"), [6, 6]);
    assert_eq!(shape("reached"), [6]);
    let antik::io::npz::Values::Text(meta) = &a["meta"].1 else {
        panic!("meta is not a text");
    };
    let meta: serde_json::Value = serde_json::from_str(meta).unwrap();
    assert_eq!(meta["robot"], "ur5");
    assert_eq!(meta["yaw_steps"], 4);
    assert_eq!(meta["map_meta"]["robot"], "ur5");
    // The best base reaches every task (the grid holds the base they came from).
    let antik::io::npz::Values::F64(c) = &a["confirmed"].1 else {
        panic!()
    };
    assert_eq!(c[0], 1.0);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

#[test]
fn the_inverse_map_holds_each_reached_querys_base_in_the_tool_frame() {
    let dir = scratch_dir("place-inverse");
    let m = ur5_map(&dir, "m.npz", false);
    let inv = dir.join("inv.npz");
    let (code, _, err) = run(&[
        "invert",
        "--map",
        m.to_str().unwrap(),
        "--out",
        inv.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (map, _) = ReachMap::read_npz(&m).unwrap();
    let b = antik::io::npz::read_npz(&std::fs::read(&inv).unwrap(), "inv.npz").unwrap();
    assert_eq!(b["base"].0, [map.reached_count(), 7]);
    let inverse = map.inverse();
    for (k, e) in inverse.base.iter().enumerate().step_by(97) {
        let i =
            inverse.voxel[k] as usize * map.orientations.len() + inverse.orientation[k] as usize;
        let tool = map.target(i);
        let back = tool.mul(&Iso {
            t: [e[0], e[1], e[2]],
            ..Iso::from_quat(e[3], e[4], e[5], e[6])
        });
        assert!(back.t.iter().all(|v| v.abs() < 1e-12), "{back:?}");
        assert!((back.r[0][0] + back.r[1][1] + back.r[2][2] - 3.0).abs() < 1e-12);
    }
}

/// The boxes of data/worlds/shelf.yml (centre, dimensions), written out here for
/// the judge.
const SHELF: [([f64; 3], [f64; 3]); 7] = [
    ([1.1, 0.0, 0.19], [0.4, 1.0, 0.38]),
    ([1.1, 0.0, 0.39], [0.4, 1.0, 0.02]),
    ([1.1, 0.0, 0.74], [0.4, 1.0, 0.02]),
    ([1.1, 0.0, 1.09], [0.4, 1.0, 0.02]),
    ([1.31, 0.0, 0.55], [0.02, 1.04, 1.1]),
    ([1.1, 0.51, 0.55], [0.4, 0.02, 1.1]),
    ([1.1, -0.51, 0.55], [0.4, 0.02, 1.1]),
];

/// The signed distance from `p` (world frame) to the shelf and the floor.
fn shelf_distance(p: [f64; 3]) -> f64 {
    SHELF.iter().fold(p[2], |best, (c, dims)| {
        let d: [f64; 3] = std::array::from_fn(|i| (p[i] - c[i]).abs() - dims[i] / 2.0);
        let outside = d.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
        best.min(outside + d[0].max(d[1]).max(d[2]).min(0.0))
    })
}

#[test]
fn a_panda_on_a_mobile_base_reaches_the_shelf() {
    // The README's scene: 50 grasps inside a shelf, the Panda 35 cm up on a mobile
    // base, the shelf and the floor in the world.
    let robot = panda();
    let c = antik::Collision::from_files(
        robot,
        std::path::Path::new("data/robots/panda_spheres.yml"),
        Some(std::path::Path::new("data/worlds/shelf.yml")),
    )
    .unwrap();
    assert_eq!(c.model().world.len(), SHELF.len() + 1);
    let records =
        antik::io::poses::read_poses(std::path::Path::new("data/poses/shelf_grasps.csv")).unwrap();
    let tasks: Vec<DAffine3> = records.iter().map(|r| *r.pose.as_ref().unwrap()).collect();
    assert_eq!(tasks.len(), 50);
    let solver = Solver::builder(robot).collision(&c).build().unwrap();
    let mount = Iso::trans(0.0, 0.0, 0.35);
    let opts = PlaceOptions {
        region: [-0.3, 0.6, -0.8, 0.8],
        step: Some(0.05),
        yaw_steps: 8,
        mount: mount.into(),
        ..PlaceOptions::default()
    };
    let p = place(&solver, panda_map(), &tasks, &opts).unwrap();
    let best = &p.candidates[0];
    assert!(best.confirmed >= 0.95, "{best:?}");
    // Judged: Franka's DH table reaches each task from the base, and every sphere,
    // placed by the base, is clear of the shelf and the floor.
    let at = base_at(best.base, &mount);
    let poses: Vec<Iso> = tasks.iter().map(|&t| Iso::from(t)).collect();
    for (t, q) in poses.iter().zip(&best.q) {
        let Some(q) = q else { continue };
        assert!(judged(q, &at, t));
        for s in c.spheres_at(robot, q).unwrap() {
            let p = at.point(s.center);
            let moving = !matches!(s.link.as_str(), "base");
            if moving {
                assert!(shelf_distance(p) >= s.radius - 1e-6, "{} at {p:?}", s.link);
            }
        }
    }
    // Brute force on a coarser grid finds no base that reaches more.
    let coarse = PlaceOptions {
        step: Some(0.15),
        yaw_steps: 4,
        ..opts.clone()
    };
    let grid = BaseGrid::new(&coarse, 0.15).unwrap();
    let bases: Vec<DAffine3> = (0..grid.len())
        .map(|i| grid.pose(i, &mount.into()))
        .collect();
    let brute = confirm(&solver, &tasks, &bases).unwrap();
    let most = brute
        .iter()
        .map(|b| b.iter().filter(|q| q.is_some()).count())
        .max()
        .unwrap();
    println!(
        "shelf: best base {:?} reaches {:.3} (estimate {:.3}); brute force over {} bases at most {:.3}",
        best.base,
        best.confirmed,
        best.estimate,
        bases.len(),
        most as f64 / 50.0
    );
    assert!(most as f64 / 50.0 <= best.confirmed);
}
