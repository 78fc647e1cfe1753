//! `--solutions all`: the branch search's recall against a dense multistart (the
//! closed forms and, on the Panda with a joint held, the numeric search), its
//! exactness and labels, the colony's path as the ablation, and the command
//! line's `all`.

use antik::{Backend, Robot, Solver};
use antik_cli::eval::recall;
use std::process::Command;

#[test]
fn all_solutions_recall_the_branches_of_6r_arms() {
    // 40 poses an arm, the reference 400 random f64 LM starts a pose; docs/BENCHMARKS.md's
    // table measures 500 poses and 1000 starts.
    for robot in ["puma560", "kr5", "irb140", "ur5"] {
        let robot_ = Robot::builtin(robot).unwrap();
        let solver = Solver::builder(&robot_)
            .backend(Backend::Cpu)
            .all_solutions()
            .build()
            .unwrap();
        assert!(solver.branch_search());
        let r = recall(&solver, 40, 3, 400).unwrap();
        assert!(r.known_mean >= 3.0, "{robot}: {r:?}");
        assert!(
            r.most <= 8,
            "{robot}: a 6R arm with a closed form has at most 8 branches: {r:?}"
        );
        assert_eq!(r.recall, 1.0, "{robot}: {r:?}");
        assert!(
            r.found_mean <= r.known_mean,
            "no branch twice: {robot}: {r:?}"
        );
    }
}

#[test]
fn the_numeric_branch_search_recalls_a_general_6r_arm() {
    // The Panda with joint 3 held: a 6R arm without a closed form (≤ 16 branches).
    let robot = Robot::builtin("panda").unwrap();
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .fix(3, 0.3)
        .all_solutions()
        .build()
        .unwrap();
    assert!(solver.branch_search());
    let r = recall(&solver, 30, 9, 600).unwrap();
    assert!(r.known_mean >= 1.0 && r.most <= 16, "{r:?}");
    assert!(r.recall >= 0.97, "{r:?}");
}

#[test]
fn every_branch_is_exact_labelled_and_holds_the_sampled_joints() {
    let robot = Robot::builtin("puma560").unwrap();
    let solver = Solver::builder(&robot)
        .backend(Backend::Cpu)
        .all_solutions()
        .build()
        .unwrap();
    let qs = [
        [0.3, -0.5, 0.2, 0.1, 0.6, -0.2],
        [-1.2, 0.4, -0.9, 2.0, -1.1, 0.7],
    ];
    let targets: Vec<_> = qs.iter().map(|q| robot.fk(q).unwrap()).collect();
    let out = solver.solve(&targets).unwrap();
    for (q, o) in qs.iter().zip(&out) {
        let sols: Vec<_> = o.solutions.iter().filter(|s| s.converged).collect();
        assert!((1..=8).contains(&sols.len()), "{}", sols.len());
        assert!(
            sols.iter()
                .any(|s| s.q.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9)),
            "the sampled joints are a branch"
        );
        let mut labels: Vec<String> = sols
            .iter()
            .map(|s| {
                assert!(s.pos_err < 1e-12 && s.rot_err < 1e-12, "{s:?}");
                let b = s.branch.expect("a label from the branch search");
                assert!(b.sigma_min > 0.0 && !b.near_singular());
                b.label.text()
            })
            .collect();
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), sols.len(), "one label a branch: {labels:?}");
    }
}

#[test]
fn branch_hops_find_what_a_few_iterations_miss() {
    // The colony's path (the branch search off): with a patience of 2 the hops
    // must still add branches the ants alone miss.
    let robot = Robot::builtin("kr5").unwrap();
    let solver = |hops: bool| {
        Solver::builder(&robot)
            .backend(Backend::Cpu)
            .all_solutions()
            .branch_search(false)
            .patience(2)
            .hops(hops)
            .build()
            .unwrap()
    };
    let with = recall(&solver(true), 40, 5, 400).unwrap();
    let without = recall(&solver(false), 40, 5, 400).unwrap();
    assert!(with.recall > without.recall, "{with:?} vs {without:?}");
}

fn antik(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_antik"))
        .args(args)
        .output()
        .unwrap()
}

/// A fresh scratch folder for a command-line test: it, and the paths of its pose
/// and solution files.
fn scratch(tag: &str) -> (std::path::PathBuf, String, String) {
    let dir = std::env::temp_dir().join(format!("antik-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str| dir.join(name).display().to_string();
    let (poses, out) = (file("p.csv"), file("s.csv"));
    (dir, poses, out)
}

#[test]
fn solutions_all_on_the_command_line() {
    let (_dir, poses, out) = scratch("branches");
    let o = antik(&[
        "sample", "--robot", "irb140", "--poses", "20", "--seed", "4", "--out", &poses,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let solve = |k: &str| {
        antik(&[
            "solve",
            "--robot",
            "irb140",
            "--solutions",
            k,
            "--poses",
            &poses,
            "--out",
            &out,
        ])
    };
    let o = solve("all");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("distinct solutions a pose on average"),
        "{err}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .contains(",status,branch,sigma_min,q1,"),
        "{text}"
    );
    let rows = text
        .lines()
        .skip(1)
        .filter(|l| l.contains(",true,"))
        .count();
    assert!(
        rows >= 40,
        "at least 2 solutions a pose on average: {rows} rows"
    );
    assert_eq!(solve("some").status.code(), Some(2));
}

#[test]
fn the_numeric_branch_search_answers_every_reachable_pose() {
    // 2000 poses of the Panda with joint 3 held, each sampled from joints inside the
    // limits: a search that found only branches outside the limits answered 4 of
    // them with no solution, where a start kept inside the limits finds one.
    let (dir, poses, out) = scratch("held");
    let held = ["--robot", "panda", "--fix", "3=0.3"];
    let o = antik(
        &[
            &["sample"],
            &held[..],
            &["--poses", "2000", "--out", &poses],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = antik(
        &[
            &["solve"],
            &held[..],
            &["--solutions", "all", "--poses", &poses, "--out", &out],
        ]
        .concat(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("2000/2000 converged"), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains("no-solution"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn both_searches_return_the_same_copy_and_copies_returns_every_one() {
    // The PUMA 560's joints 4 and 6 turn ±266°: a branch has up to four joint
    // vectors 2π apart. By default both searches return one of them, the same
    // (nearest 0); with copies, every one inside the limits.
    let robot = Robot::builtin("puma560").unwrap();
    let chain = antik_core::robot::builtin("puma560").unwrap();
    let (_, targets) = crate::support::random_targets(&chain, 60, 9);
    let poses: Vec<glam::DAffine3> = targets.iter().map(|t| (*t).into()).collect();
    let solve = |branch_search: bool, copies: bool| {
        Solver::builder(&robot)
            .backend(Backend::Cpu)
            .all_solutions()
            .branch_search(branch_search)
            .copies(copies)
            .build()
            .unwrap()
            .solve(&poses)
            .unwrap()
    };
    let (search, colony, every) = (solve(true, false), solve(false, false), solve(true, true));
    let tau = std::f64::consts::TAU;
    let (mut matched, mut copies) = (0, 0);
    for p in 0..poses.len() {
        let found = |o: &antik::Outcome| -> Vec<Vec<f64>> {
            o.solutions
                .iter()
                .filter(|s| s.converged)
                .map(|s| s.q.clone())
                .collect()
        };
        let (a, b, c) = (found(&search[p]), found(&colony[p]), found(&every[p]));
        for q in &a {
            // Nearest 0: no joint could come nearer 0 by a turn inside its limits.
            for (k, v) in q.iter().enumerate() {
                let [lo, hi] = chain.joints[k].limits;
                for u in [v - tau, v + tau] {
                    assert!(
                        !(u >= lo && u <= hi && u.abs() < v.abs()),
                        "pose {p}: joint {} at {v} not the copy nearest 0",
                        k + 1
                    );
                }
            }
        }
        // Every colony solution is a branch of the search, as the same vector.
        for q in &b {
            let near = a
                .iter()
                .any(|s| s.iter().zip(q).all(|(x, y)| (x - y).abs() < 0.05));
            let modulo = a.iter().any(|s| {
                s.iter().zip(q).all(|(x, y)| {
                    let d = (x - y).rem_euclid(tau);
                    d.min(tau - d) < 0.05
                })
            });
            assert_eq!(
                near, modulo,
                "pose {p}: the colony returned another 2π copy of {q:?}"
            );
            matched += usize::from(near);
        }
        // With copies: each branch with every one of its in-limit copies, once.
        let count = |q: &Vec<f64>| -> usize {
            q.iter()
                .zip(&chain.joints)
                .map(|(v, j)| {
                    (-3..=3)
                        .filter(|m| {
                            let u = v + *m as f64 * tau;
                            u >= j.limits[0] && u <= j.limits[1]
                        })
                        .count()
                })
                .product()
        };
        assert_eq!(c.len(), a.iter().map(count).sum::<usize>(), "pose {p}");
        copies += c.len() - a.len();
        for (i, x) in c.iter().enumerate() {
            for y in &c[..i] {
                assert!(
                    x.iter().zip(y).any(|(u, v)| (u - v).abs() > 1e-6),
                    "pose {p}: a copy twice"
                );
            }
            assert!(robot.within_limits(x));
        }
    }
    assert!(matched > 100, "{matched}");
    assert!(copies > 50, "{copies} extra copies");
}
