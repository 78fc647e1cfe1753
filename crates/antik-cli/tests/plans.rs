//! Cartesian paths planned whole (`Solver::plan_path`): on smooth screw-motion
//! paths of 6R arms with closed forms, against a judge that builds its own rungs
//! from the closed forms (every candidate branch, every 2π copy inside the limits,
//! kept where its FK meets the pose) and runs its own dynamic program; and against
//! the greedy trajectory (`solve_trajectory`).

use crate::support::Rng;
use antik::{Backend, PathOptions, Robot, Solver, Status};
use antik_core::math::Iso;
use antik_core::solve::analytic::Analytic;
use glam::{DAffine3, DMat3, DVec3};

const MAX_STEP: f64 = 0.5;

/// A smooth path of `n` waypoints: from a random configuration's pose, a screw
/// motion of up to 0.25 m and 1.2 rad.
fn screw_path(robot: &Robot, n: usize, rng: &mut Rng) -> Vec<DAffine3> {
    let lim = robot.limits();
    let q: Vec<f64> = lim
        .iter()
        .map(|l| l[0] + (l[1] - l[0]) * rng.f64())
        .collect();
    let t0 = robot.fk(&q).unwrap();
    let mut unit = || DVec3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5).normalize();
    let (v, axis) = (unit() * 0.25, unit());
    let angle = 1.2 * (2.0 * rng.f64() - 1.0);
    (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1) as f64;
            t0 * DAffine3::from_translation(v * s) * DAffine3::from_axis_angle(axis, angle * s)
        })
        .collect()
}

fn iso(t: &DAffine3) -> Iso {
    let m = t.matrix3;
    Iso {
        r: [
            [m.x_axis.x, m.y_axis.x, m.z_axis.x],
            [m.x_axis.y, m.y_axis.y, m.z_axis.y],
            [m.x_axis.z, m.y_axis.z, m.z_axis.z],
        ],
        t: t.translation.to_array(),
    }
}

/// The judge's rung: every closed-form candidate and its 2π copies inside the
/// limits whose FK meets the pose within the solver's tolerances.
fn judge_rung(robot: &Robot, a: &Analytic, t: &DAffine3) -> Vec<Vec<f64>> {
    let mut out = [[0.0; antik_core::robot::MAX_VARS]; 8];
    let n = a.candidates(&iso(t), &mut out);
    let lim = robot.limits();
    let mut rung: Vec<Vec<f64>> = Vec::new();
    for c in &out[..n] {
        // Every copy of each joint inside its limits.
        let mut copies: Vec<Vec<f64>> = vec![Vec::new()];
        for (k, l) in lim.iter().enumerate() {
            let base =
                c[k] - std::f64::consts::TAU * ((c[k] - l[0]) / std::f64::consts::TAU).floor();
            let vals: Vec<f64> = (0..)
                .map(|i| base + i as f64 * std::f64::consts::TAU)
                .take_while(|v| *v <= l[1])
                .collect();
            copies = copies
                .iter()
                .flat_map(|p| vals.iter().map(move |v| [p.clone(), vec![*v]].concat()))
                .collect();
        }
        for q in copies {
            let f = robot.fk(&q).unwrap();
            let pos = (f.translation - t.translation).length();
            let r: DMat3 = f.matrix3.transpose() * t.matrix3;
            let ang = ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0)
                .clamp(-1.0, 1.0)
                .acos();
            let dup = rung
                .iter()
                .any(|p| p.iter().zip(&q).all(|(x, y)| (x - y).abs() < 1e-6));
            if pos <= 1e-5 && ang <= 1e-4 && !dup {
                rung.push(q);
            }
        }
    }
    rung
}

/// The judge's dynamic program: the least (jumps, cost) over every choice, every
/// step counted (a jump's too), with empty rungs splitting the path.
fn judge(rungs: &[Vec<Vec<f64>>]) -> (usize, f64) {
    let step = |p: &[f64], q: &[f64]| {
        let big = p
            .iter()
            .zip(q)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let l2 = p
            .iter()
            .zip(q)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        // Every step counts, a jump's too.
        if big > MAX_STEP { (1, l2) } else { (0, l2) }
    };
    let (mut total_j, mut total_c) = (0, 0.0);
    let mut cur: Vec<(usize, f64)> = Vec::new();
    let mut prev: &[Vec<f64>] = &[];
    let close = |cur: &[(usize, f64)]| {
        cur.iter()
            .copied()
            .min_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))
    };
    for r in rungs {
        if r.is_empty() {
            if let Some((j, c)) = close(&cur) {
                total_j += j;
                total_c += c;
            }
            cur.clear();
            prev = r;
            continue;
        }
        cur = if prev.is_empty() {
            vec![(0, 0.0); r.len()]
        } else {
            r.iter()
                .map(|q| {
                    prev.iter()
                        .zip(&cur)
                        .map(|(p, s)| {
                            let (j, c) = step(p, q);
                            (s.0 + j, s.1 + c)
                        })
                        .min_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))
                        .unwrap()
                })
                .collect()
        };
        prev = r;
    }
    if let Some((j, c)) = close(&cur) {
        total_j += j;
        total_c += c;
    }
    (total_j, total_c)
}

#[test]
fn planned_paths_have_the_fewest_jumps_and_the_least_cost_and_beat_greedy() {
    for (name, seed) in [("puma560", 3u64), ("ur5", 4), ("irb140", 5)] {
        let robot = Robot::builtin(name).unwrap();
        let a = Analytic::of(&robot.chain().reduce(&[]).unwrap()).expect("a closed form");
        let planner = Solver::builder(&robot)
            .backend(Backend::Cpu)
            .all_solutions()
            .build()
            .unwrap();
        let greedy = Solver::builder(&robot)
            .backend(Backend::Cpu)
            .build()
            .unwrap();
        let mut rng = Rng(seed);
        let (mut optimal, mut fewer_than_greedy, paths) = (0, 0, 20);
        for _ in 0..paths {
            let path = screw_path(&robot, 60, &mut rng);
            let plan = planner.plan_path(&path, &PathOptions::default()).unwrap();
            let rungs: Vec<Vec<Vec<f64>>> =
                path.iter().map(|t| judge_rung(&robot, &a, t)).collect();
            let (jumps, cost) = judge(&rungs);
            // Every waypoint the judge reaches, the plan reaches, and no more.
            for (k, r) in rungs.iter().enumerate() {
                assert_eq!(plan.q[k].is_some(), !r.is_empty(), "{name} waypoint {k}");
            }
            assert_eq!(plan.plan.jumps, jumps, "{name}: fewest jumps");
            optimal += usize::from((plan.plan.cost - cost).abs() <= 1e-3);
            // Every chosen solution meets its waypoint and is inside the limits.
            for (q, t) in plan.q.iter().zip(&path) {
                if let Some(q) = q {
                    assert!(robot.within_limits(q));
                    assert!((robot.fk(q).unwrap().translation - t.translation).length() < 1e-5);
                }
            }
            // Greedy: its jumps, counted the same way over its converged answers.
            let g = greedy.solve_trajectory(&path, None, MAX_STEP).unwrap();
            let mut gj = 0;
            let mut last: Option<&[f64]> = None;
            for o in &g {
                if !matches!(o.status, Status::Converged | Status::BranchChange) {
                    last = None;
                    continue;
                }
                let q = o.solutions[0].q.as_slice();
                if let Some(p) = last {
                    gj += usize::from(p.iter().zip(q).any(|(a, b)| (a - b).abs() > MAX_STEP));
                }
                last = Some(q);
            }
            assert!(
                plan.plan.jumps <= gj,
                "{name}: {} jumps planned, greedy {gj}",
                plan.plan.jumps
            );
            fewer_than_greedy += usize::from(plan.plan.jumps < gj);
        }
        eprintln!(
            "{name}: {optimal}/{paths} at the optimal cost, {fewer_than_greedy} with fewer jumps than greedy"
        );
        assert!(
            optimal * 100 >= 99 * paths,
            "{name}: {optimal} of {paths} optimal"
        );
    }
}

#[test]
fn the_command_line_plans_a_file_splits_at_a_bad_row_and_refuses_bad_options() {
    let robot = Robot::builtin("puma560").unwrap();
    let mut rng = Rng(21);
    let path = screw_path(&robot, 30, &mut rng);
    let dir = crate::support::scratch_dir("plans");
    let poses = dir.join("path.csv");
    let mut text = String::from("id,x,y,z,qw,qx,qy,qz\n");
    for (k, t) in path.iter().enumerate() {
        let q = glam::DQuat::from_mat3(&t.matrix3);
        let p = t.translation;
        if k == 12 {
            text += &format!("w{k},nan,{},{},{},{},{},{}\n", p.y, p.z, q.w, q.x, q.y, q.z);
        } else {
            text += &format!(
                "w{k},{},{},{},{},{},{},{}\n",
                p.x, p.y, p.z, q.w, q.x, q.y, q.z
            );
        }
    }
    std::fs::write(&poses, text).unwrap();
    let out = dir.join("plan.csv");
    let (p, o) = (poses.to_str().unwrap(), out.to_str().unwrap());
    let (code, _, err) =
        crate::support::run(&["path", "--robot", "puma560", "--poses", p, "--out", o]);
    assert_eq!(code, Some(0), "{err}");
    let rows: Vec<Vec<String>> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 30);
    assert!(rows[12][5].starts_with("invalid"), "{:?}", rows[12]);
    assert_eq!(rows[12][1], "", "an invalid row belongs to no segment");
    // The same plan as the library's over the valid rows.
    let planner = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .all_solutions()
        .build()
        .unwrap();
    let (a, b) = (&path[..12], &path[13..]);
    let (pa, pb) = (
        planner.plan_path(a, &PathOptions::default()).unwrap(),
        planner.plan_path(b, &PathOptions::default()).unwrap(),
    );
    let want = format!(
        "{} jumps, {} segments",
        pa.plan.jumps + pb.plan.jumps,
        pa.plan.segments + pb.plan.segments
    );
    assert!(err.contains(&want), "{want}: {err}");
    for (row, q) in rows.iter().zip(pa.q.iter().chain([&None]).chain(&pb.q)) {
        if let Some(q) = q {
            let got: Vec<f64> = row[7..].iter().map(|v| v.parse().unwrap()).collect();
            assert!(
                got.iter().zip(q).all(|(x, y)| (x - y).abs() < 1e-12),
                "{row:?} {q:?}"
            );
        }
    }
    std::fs::remove_file(&out).unwrap();
    refusals(&poses, &out);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `antik path` refuses bad options (usage errors naming the option) and paths
/// that cannot be planned; nothing is written.
fn refusals(poses: &std::path::Path, out: &std::path::Path) {
    let (p, o) = (poses.to_str().unwrap(), out.to_str().unwrap());
    for (args, want) in [
        (vec!["--max-step", "0"], "--max-step"),
        (vec!["--cost", "l3"], "--cost"),
        (vec!["--cost", "weighted"], "--weights"),
        (vec!["--cost", "weighted", "--weights", "1,2"], "--weights"),
        (vec!["--samples", "0"], "--samples"),
        (vec!["--edge-check", "0.05"], "--edge-check needs"),
        (vec!["--free-axis", "w"], "--free-axis"),
        (vec!["--free-step", "0.1"], "need --free-axis"),
        (vec!["--state-cost", "margin"], "--state-cost"),
        (vec!["--state-cost", "margin=-1"], "--state-cost"),
        (vec!["--state-cost", "reach=1"], "--state-cost"),
        (vec!["--state-cost", "margin=1,margin=2"], "given twice"),
        (vec!["--state-cost", "clearance=1"], "clearance"),
        (vec!["--smooth", "x"], "--smooth"),
        (vec!["--resample", "0"], "--resample"),
    ] {
        let mut v = vec!["path", "--robot", "puma560", "--poses", p, "--out", o];
        v.extend(args);
        let (code, _, err) = crate::support::run(&v);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(want), "{want}: {err}");
        assert!(!out.exists());
    }
    // No waypoint solvable: exit 1 naming the file; every row no pose: exit 3
    // naming the first bad row. Nothing is written.
    for (rows, code, want) in [
        (
            "w0,5,0,0,1,0,0,0\nw1,0,6,0,1,0,0,0\n",
            1,
            "no waypoint of the path has a solution",
        ),
        ("w0,nan,0,0,1,0,0,0\nw1,0,0,0,2,0,0,0\n", 3, "row 1"),
    ] {
        std::fs::write(poses, format!("id,x,y,z,qw,qx,qy,qz\n{rows}")).unwrap();
        let (c, _, err) =
            crate::support::run(&["path", "--robot", "puma560", "--poses", p, "--out", o]);
        assert_eq!(c, Some(code), "{err}");
        assert!(
            err.contains(want) && err.contains("path.csv"),
            "{want}: {err}"
        );
        assert!(!out.exists());
    }
}

/// 1 − 2 × the smallest distance of a joint to a limit as a fraction of its range,
/// computed here from the limits alone.
fn margin_term(robot: &Robot, q: &[f64]) -> f64 {
    let m = robot
        .chain()
        .limits()
        .iter()
        .zip(q)
        .map(|(l, v)| (v - l[0]).min(l[1] - v) / (l[1] - l[0]))
        .fold(f64::INFINITY, f64::min);
    1.0 - 2.0 * m
}

#[test]
fn a_state_cost_trades_path_length_for_margin_as_the_optimum_must() {
    // With a margin weight the plan minimises cost + weight × Σ margin term, so
    // against the plain plan (which minimises the cost alone, over the same rungs):
    // the same jumps, a cost no lower, a margin sum no higher, and a total no higher
    // than the plain plan's own total. The state cost it reports is the sum
    // computed here from the limits.
    let robot = Robot::builtin("ur5").unwrap();
    let planner = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .all_solutions()
        .build()
        .unwrap();
    let mut rng = Rng(31);
    let mut traded = 0;
    for _ in 0..8 {
        let path = screw_path(&robot, 40, &mut rng);
        let plain = planner.plan_path(&path, &PathOptions::default()).unwrap();
        let w = 2.0;
        let opts = PathOptions {
            state: antik::StateCost {
                margin: w,
                ..Default::default()
            },
            ..PathOptions::default()
        };
        let kept = planner.plan_path(&path, &opts).unwrap();
        let sum = |p: &antik::PathPlan| -> f64 {
            p.q.iter().flatten().map(|q| margin_term(&robot, q)).sum()
        };
        let (m0, m1) = (sum(&plain), sum(&kept));
        assert!(
            (kept.plan.state - w * m1).abs() < 1e-9,
            "{} {}",
            kept.plan.state,
            w * m1
        );
        assert_eq!(kept.plan.jumps, plain.plan.jumps);
        assert!(kept.plan.cost >= plain.plan.cost - 1e-9);
        assert!(m1 <= m0 + 1e-9, "margin sum {m1} > {m0}");
        assert!(kept.plan.cost + w * m1 <= plain.plan.cost + w * m0 + 1e-9);
        traded += usize::from(m1 < m0 - 1e-6);
    }
    eprintln!("the margin weight changed the plan on {traded} of 8 paths");
    assert!(traded > 0, "a margin weight of 2 never changed a UR5 plan");
}

#[test]
fn with_a_world_the_rungs_and_the_steps_between_are_collision_free() {
    let robot = Robot::builtin("ur5").unwrap();
    let c = antik::Collision::from_files(
        &robot,
        "data/robots/ur5_spheres.yml".as_ref(),
        Some("data/worlds/table_boxes.yml".as_ref()),
    )
    .unwrap();
    let planner = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .all_solutions()
        .collision(&c)
        .build()
        .unwrap();
    let checked = PathOptions {
        edge_check: Some(0.05),
        ..PathOptions::default()
    };
    let mut rng = Rng(8);
    let (mut crossing_without, mut planned) = (0, 0);
    for _ in 0..8 {
        let path = screw_path(&robot, 40, &mut rng);
        let plan = planner.plan_path(&path, &checked).unwrap();
        let open = planner.plan_path(&path, &PathOptions::default()).unwrap();
        // The judge: every chosen configuration free, and every step that is not a
        // jump free at 2 cm... of joint motion, finer than the check's 0.05 rad.
        let steps_free = |p: &antik::PathPlan| {
            let mut bad = 0;
            for t in 1..p.q.len() {
                if let (Some(a), Some(b)) = (&p.q[t - 1], &p.q[t])
                    && !p.plan.jump[t]
                {
                    let n = 50;
                    bad += usize::from((0..=n).any(|k| {
                        let s = k as f64 / n as f64;
                        let x: Vec<f64> = a.iter().zip(b).map(|(u, v)| u + (v - u) * s).collect();
                        !c.is_free(&robot, &x).unwrap()
                    }));
                }
            }
            bad
        };
        for q in plan.q.iter().flatten() {
            assert!(c.is_free(&robot, q).unwrap());
        }
        assert_eq!(steps_free(&plan), 0, "a planned step collides");
        crossing_without += steps_free(&open);
        planned += plan.q.iter().flatten().count();
        assert!(plan.plan.jumps >= open.plan.jumps);
    }
    assert!(planned > 100, "{planned} waypoints solved");
    eprintln!("without the edge check, {crossing_without} planned steps collide between waypoints");
}

/// A smooth path of `n` waypoints through the joints: the poses of a straight
/// joint-space line (inside the limits) from a random configuration.
fn joint_line(robot: &Robot, n: usize, rng: &mut Rng) -> Vec<DAffine3> {
    let lim = robot.limits();
    let q0: Vec<f64> = lim
        .iter()
        .map(|l| l[0] + (l[1] - l[0]) * (0.2 + 0.6 * rng.f64()))
        .collect();
    let dq: Vec<f64> = lim.iter().map(|_| 1.5 * (rng.f64() - 0.5)).collect();
    (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1) as f64;
            let q: Vec<f64> = q0
                .iter()
                .zip(&dq)
                .zip(&lim)
                .map(|((a, d), l)| (a + d * s).clamp(l[0], l[1]))
                .collect();
            robot.fk(&q).unwrap()
        })
        .collect()
}

/// The greedy trajectory's (jumps, cost), measured as the planner measures.
fn greedy_score(solver: &Solver, path: &[DAffine3]) -> (usize, f64) {
    let g = solver.solve_trajectory(path, None, MAX_STEP).unwrap();
    let rungs: Vec<Vec<Vec<f64>>> = g
        .iter()
        .map(|o| match o.status {
            Status::Converged | Status::BranchChange => vec![o.solutions[0].q.clone()],
            _ => Vec::new(),
        })
        .collect();
    let choice = rungs.iter().map(|r| (!r.is_empty()).then_some(0)).collect();
    let p = antik::LadderPlan::of_rungs(
        choice,
        &rungs,
        MAX_STEP,
        &antik::StepCost::L2,
        &antik_core::solve::ladder::any_edge,
    );
    (p.jumps, p.cost)
}

/// Whether `q` meets `target` turned by `angle` about z within 1e-5 and 1e-4 rad.
fn meets(robot: &Robot, q: &[f64], target: &DAffine3, angle: f64) -> bool {
    let f = robot.fk(q).unwrap();
    let t = *target * DAffine3::from_rotation_z(angle);
    let r = f.matrix3.transpose() * t.matrix3;
    let rot = ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos();
    (f.translation - t.translation).length() <= 1e-5 && rot <= 1e-4 + 1e-12
}

#[test]
fn a_redundant_arm_s_plan_beats_greedy_on_nine_paths_in_ten() {
    let robot = Robot::builtin("panda").unwrap();
    let sampled = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .solutions(8)
        .build()
        .unwrap();
    let free = PathOptions {
        free_axis: Some(antik::FreeAxis {
            axis: [0.0, 0.0, 1.0],
            range: [-0.3, 0.3],
            step: 0.3,
        }),
        ..PathOptions::default()
    };
    let mut rng = Rng(31);
    let (mut lower, mut lower_free, paths) = (0, 0, 20);
    let mut ratios = Vec::new();
    for _ in 0..paths {
        let path = joint_line(&robot, 30, &mut rng);
        let (gj, gc) = greedy_score(&sampled, &path);
        for (opts, count) in [
            (PathOptions::default(), &mut lower),
            (free.clone(), &mut lower_free),
        ] {
            let plan = sampled.plan_path(&path, &opts).unwrap();
            let p = &plan.plan;
            assert!(
                p.jumps < gj || (p.jumps == gj && p.cost <= gc + 1e-12),
                "plan ({}, {}) against greedy ({gj}, {gc})",
                p.jumps,
                p.cost
            );
            *count += usize::from(p.jumps < gj || p.cost < gc - 1e-9);
            ratios.push(p.cost / gc);
            // The judge: every answer inside the limits and on its pose, turned by
            // its angle (inside the free range) about the tool's z.
            for ((q, a), t) in plan.q.iter().zip(&plan.angle).zip(&path) {
                let Some(q) = q else { continue };
                assert!(robot.within_limits(q));
                let a = match opts.free_axis {
                    Some(_) => a.expect("an angle with a free axis"),
                    None => 0.0,
                };
                assert!((-0.3 - 1e-12..=0.3 + 1e-12).contains(&a), "angle {a}");
                assert!(meets(&robot, q, t, a), "off its pose at angle {a}");
            }
        }
    }
    ratios.sort_by(f64::total_cmp);
    eprintln!(
        "panda: lower cost than greedy on {lower}/{paths}, with a free axis {lower_free}/{paths}; \
         plan/greedy cost median {:.3}, worst {:.3}",
        ratios[ratios.len() / 2],
        ratios[ratios.len() - 1]
    );
    assert!(
        lower * 10 >= paths * 9,
        "{lower}/{paths} cheaper than greedy"
    );
    assert!(
        lower_free * 10 >= paths * 9,
        "{lower_free}/{paths} cheaper with a free axis"
    );
}

/// Where the colony fits: the Panda's rungs from the colony against rungs from
/// random multistart (the same kernel with the pheromone left uniform), at equal
/// colony iterations (so equal work), with the smoothing off (the rungs alone)
/// and on. Printed for the docs, asserted only to be never worse than greedy.
#[test]
fn colony_and_uniform_rungs_for_the_panda() {
    let robot = Robot::builtin("panda").unwrap();
    let mut rng = Rng(47);
    let paths: Vec<Vec<DAffine3>> = (0..12).map(|_| joint_line(&robot, 30, &mut rng)).collect();
    let greedy_solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .solutions(8)
        .build()
        .unwrap();
    let greedy: Vec<(usize, f64)> = paths
        .iter()
        .map(|p| greedy_score(&greedy_solver, p))
        .collect();
    for smooth in [0, 30] {
        let mut row = format!("| {smooth} |");
        for starts in [antik::Starts::Colony, antik::Starts::Random] {
            let s = Solver::builder(&robot)
                .backend(Backend::Cpu)
                .solutions(8)
                .starts(starts)
                .build()
                .unwrap();
            let opts = PathOptions {
                smooth,
                ..PathOptions::default()
            };
            let (mut ratios, mut jumps) = (Vec::new(), 0);
            let t = std::time::Instant::now();
            for (p, &(gj, gc)) in paths.iter().zip(&greedy) {
                let plan = s.plan_path(p, &opts).unwrap();
                assert!(plan.plan.jumps <= gj);
                jumps += plan.plan.jumps;
                ratios.push(plan.plan.cost / gc);
            }
            ratios.sort_by(f64::total_cmp);
            row += &format!(
                " {:.3} / {:.3} ({jumps} jumps, {:.0} ms) |",
                ratios[ratios.len() / 2],
                ratios[0],
                t.elapsed().as_secs_f64() * 1e3
            );
        }
        eprintln!("{row}");
    }
}

#[test]
fn antik_render_draws_a_plan_s_joints_with_its_gaps_and_jumps_and_refuses_another_robot_s() {
    // A PUMA circle through an unreachable pose, planned with a small --max-step so
    // that it jumps: the drawing has, for each joint, one line a stretch of solved
    // waypoints without a jump, one red step a jump, and the file's counts in its
    // title.
    let robot = Robot::builtin("puma560").unwrap();
    let q0 = [0.3, 0.8, -2.6, 0.4, 0.6, 0.2];
    let t0 = robot.fk(&q0).unwrap();
    let dir = crate::support::scratch_dir("render-plan");
    let poses = dir.join("circle.csv");
    let mut text = String::from("id,x,y,z,qw,qx,qy,qz\n");
    let r = glam::DQuat::from_mat3(&t0.matrix3);
    for k in 0..40 {
        let th = std::f64::consts::TAU * k as f64 / 40.0;
        let mut p = t0.translation + glam::DVec3::new(0.2 * (th.cos() - 1.0), 0.0, 0.2 * th.sin());
        if k == 20 {
            p.x += 5.0;
        }
        text += &format!(
            "{k},{},{},{},{},{},{},{}\n",
            p.x, p.y, p.z, r.w, r.x, r.y, r.z
        );
    }
    std::fs::write(&poses, text).unwrap();
    let (plan, svg) = (dir.join("plan.csv"), dir.join("plan.svg"));
    let (p, o, s) = (
        poses.to_str().unwrap(),
        plan.to_str().unwrap(),
        svg.to_str().unwrap(),
    );
    let args = [
        "path",
        "--robot",
        "puma560",
        "--poses",
        p,
        "--out",
        o,
        "--max-step",
        "0.1",
    ];
    let (code, _, err) = crate::support::run(&args);
    assert_eq!(code, Some(0), "{err}");
    let table = std::fs::read_to_string(&plan).unwrap();
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let solved: Vec<bool> = rows.iter().map(|r| r[5] == "ok").collect();
    let jumped: Vec<bool> = rows.iter().map(|r| r[3] == "true").collect();
    let jumps = jumped.iter().filter(|j| **j).count();
    assert!(jumps > 0 && !solved[20], "the test needs a jump and a gap");
    // Stretches of two or more solved waypoints with no jump between.
    let (mut lines, mut run) = (0, 0);
    for t in 0..=rows.len() {
        if t == rows.len() || !solved[t] || jumped[t] {
            lines += usize::from(run >= 2);
            run = 0;
        }
        if t < rows.len() && solved[t] {
            run += 1;
        }
    }
    let (code, _, err) =
        crate::support::run(&["render", "--robot", "puma560", "--plan", o, "--out", s]);
    assert_eq!(code, Some(0), "{err}");
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.contains(&format!(
        "(40 waypoints, 1 without a solution; {jumps} jumps"
    )));
    let data = |colour: &str| {
        drawing
            .lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&format!("stroke=\"{colour}\"")))
            .count()
    };
    // Palette99's first joint colour, and the jumps' red, in every joint's panel.
    assert_eq!(data("#E6194B"), lines, "joint 1's lines");
    assert_eq!(data("#FF0000"), jumps * 6, "the jumps");
    render_refusals(&dir, &plan, &svg);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Refused: another robot's plan (exit 3 naming the column), a bad field (exit 3
/// naming the row and column), --q with --plan and --plan with a world (exit 2);
/// the plan itself as the output is never overwritten.
fn render_refusals(dir: &std::path::Path, plan: &std::path::Path, svg: &std::path::Path) {
    let (o, s) = (plan.to_str().unwrap(), svg.to_str().unwrap());
    let table = std::fs::read_to_string(plan).unwrap();
    let (code, _, err) =
        crate::support::run(&["render", "--robot", "panda", "--plan", o, "--out", s]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("q7"), "{err}");
    let broken = dir.join("broken.csv");
    let mut lines_of: Vec<String> = table.lines().map(String::from).collect();
    let mut f: Vec<String> = lines_of[5].split(',').map(String::from).collect();
    f[9] = "abc".into();
    lines_of[5] = f.join(",");
    std::fs::write(&broken, lines_of.join("\n")).unwrap();
    let b = broken.to_str().unwrap();
    let (code, _, err) =
        crate::support::run(&["render", "--robot", "puma560", "--plan", b, "--out", s]);
    assert_eq!(code, Some(3), "{err}");
    assert!(err.contains("row 5, column `q3`"), "{err}");
    for extra in [
        vec!["--q", "0,0,0,0,0,0"],
        vec!["--world", "data/worlds/table_boxes.yml"],
    ] {
        let mut v = vec!["render", "--robot", "puma560", "--plan", o, "--out", s];
        v.extend(extra);
        let (code, _, err) = crate::support::run(&v);
        assert_eq!(code, Some(2), "{err}");
    }
    let (code, _, _) =
        crate::support::run(&["render", "--robot", "puma560", "--plan", o, "--out", o]);
    assert_ne!(code, Some(0));
    assert_eq!(std::fs::read_to_string(plan).unwrap(), table);
}

#[test]
fn a_step_through_an_obstacle_between_two_clear_waypoints_is_never_planned() {
    // Two UR5 waypoints 0.4 rad apart on joint 1 (less than --max-step). Every
    // branch steps by turning joint 1 alone, at the same cost; a small box sits
    // where the forearm of the branch the plan takes without a world passes half
    // way. Its waypoints stay clear, its step does not, other branches' steps do.
    // Without the edge check the plan takes that step (the scene works); with it,
    // the plan has the fewest jumps that brute force over every collision-free
    // branch and copy finds, and a step it takes without a jump is free at every
    // 1/100 of it.
    let robot = Robot::builtin("ur5").unwrap();
    let spheres = std::fs::read_to_string("data/robots/ur5_spheres.yml").unwrap();
    let qa = [0.0, -1.2, 1.4, -1.8, -1.57, 0.0];
    let mut qb = qa;
    qb[0] += 0.4;
    let path = [robot.fk(&qa).unwrap(), robot.fk(&qb).unwrap()];
    let planner_with = |c: &antik::Collision| {
        Solver::builder(&robot)
            .backend(Backend::Cpu)
            .all_solutions()
            .collision(c)
            .build()
            .unwrap()
    };
    let plain = antik::Collision::from_yaml(&robot, &spheres, "ur5_spheres.yml", None).unwrap();
    let first = planner_with(&plain)
        .plan_path(&path, &PathOptions::default())
        .unwrap();
    let (x0, x1) = (first.q[0].clone().unwrap(), first.q[1].clone().unwrap());
    let mid: Vec<f64> = x0.iter().zip(&x1).map(|(a, b)| 0.5 * (a + b)).collect();
    let forearm: Vec<[f64; 3]> = plain
        .spheres_at(&robot, &mid)
        .unwrap()
        .into_iter()
        .filter(|s| s.link == "link3")
        .map(|s| s.center)
        .collect();
    let p = forearm[forearm.len() / 2];
    let world = format!(
        "cuboid:\n  block: {{dims: [0.03, 0.03, 0.03], pose: [{}, {}, {}, 1, 0, 0, 0]}}\n",
        p[0], p[1], p[2]
    );
    let c = antik::Collision::from_yaml(
        &robot,
        &spheres,
        "ur5_spheres.yml",
        Some((&world, "block.yml")),
    )
    .unwrap();
    assert!(c.is_free(&robot, &x0).unwrap() && c.is_free(&robot, &x1).unwrap());
    assert!(!c.is_free(&robot, &mid).unwrap());
    let planner = planner_with(&c);
    let step_free = |a: &[f64], b: &[f64]| {
        (0..=100).all(|k| {
            let s = k as f64 / 100.0;
            let x: Vec<f64> = a.iter().zip(b).map(|(u, v)| u + (v - u) * s).collect();
            c.is_free(&robot, &x).unwrap()
        })
    };
    let open = planner.plan_path(&path, &PathOptions::default()).unwrap();
    let (a, b) = (open.q[0].as_ref().unwrap(), open.q[1].as_ref().unwrap());
    assert!(
        !open.plan.jump[1] && !step_free(a, b),
        "the scene: the open plan crosses the block"
    );
    let checked = PathOptions {
        edge_check: Some(0.02),
        ..PathOptions::default()
    };
    let plan = planner.plan_path(&path, &checked).unwrap();
    let (a, b) = (plan.q[0].as_ref().unwrap(), plan.q[1].as_ref().unwrap());
    assert!(
        plan.plan.jump[1] || step_free(a, b),
        "a planned step crosses the block: {a:?} -> {b:?}"
    );
    let an = Analytic::of(&robot.chain().reduce(&[]).unwrap()).unwrap();
    let rungs: Vec<Vec<Vec<f64>>> = path
        .iter()
        .map(|t| {
            let mut r = judge_rung(&robot, &an, t);
            r.retain(|q| c.is_free(&robot, q).unwrap());
            r
        })
        .collect();
    let free_pair = rungs[0].iter().any(|x| {
        rungs[1]
            .iter()
            .any(|y| x.iter().zip(y).all(|(u, v)| (u - v).abs() <= MAX_STEP) && step_free(x, y))
    });
    assert!(free_pair, "the scene: another branch steps clear");
    assert_eq!(plan.plan.jumps, 0, "the fewest jumps");
}

#[test]
fn a_plan_takes_the_copies_nearest_zero_or_nearest_its_start() {
    // A UR5 seam (limits ±2π: every joint has two copies): one segment, and each
    // joint shifted by a whole turn over the whole path would cost the same.
    use std::f64::consts::TAU;
    let robot = Robot::builtin("ur5").unwrap();
    let planner = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .all_solutions()
        .build()
        .unwrap();
    let lim = robot.limits();
    let mut rng = Rng(17);
    let mut checked = 0;
    for _ in 0..6 {
        let path = screw_path(&robot, 30, &mut rng);
        let plan = planner.plan_path(&path, &PathOptions::default()).unwrap();
        if plan.plan.jumps > 0 || plan.q.iter().any(Option::is_none) {
            continue;
        }
        let q: Vec<&Vec<f64>> = plan.q.iter().flatten().collect();
        for k in 0..6 {
            for turn in [-TAU, TAU] {
                let fits = q
                    .iter()
                    .all(|p| (lim[k][0]..=lim[k][1]).contains(&(p[k] + turn)));
                if fits {
                    let now: f64 = q.iter().map(|p| p[k].abs()).sum();
                    let then: f64 = q.iter().map(|p| (p[k] + turn).abs()).sum();
                    assert!(
                        now <= then + 1e-9,
                        "joint {} sits a turn from zero: {now} vs {then}",
                        k + 1
                    );
                    checked += 1;
                }
            }
        }
        // From a start a turn away on joint 4, the plan begins at that copy.
        let mut start = q[0].clone();
        let turn = if start[3] + TAU <= lim[3][1] {
            TAU
        } else {
            -TAU
        };
        start[3] += turn;
        let opts = PathOptions {
            start: Some(start.clone()),
            ..PathOptions::default()
        };
        let from = planner.plan_path(&path, &opts).unwrap();
        let first = from.q[0].as_ref().unwrap();
        assert!(
            (first[3] - start[3]).abs() < 1e-6,
            "{first:?} from {start:?}"
        );
        assert_eq!(from.plan.jumps, 0);
    }
    assert!(checked > 0, "no path with a copy to compare");
    let bad = PathOptions {
        start: Some(vec![0.0; 5]),
        ..PathOptions::default()
    };
    let e = planner
        .plan_path(&screw_path(&robot, 5, &mut rng), &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("start") && e.contains("5 values"), "{e}");
}
