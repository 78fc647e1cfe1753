//! `--solutions all`: the recall of the branches against a dense multistart, and
//! the command line's `all`.

use antik::eval::recall;
use antik::{Backend, Robot, Solver};
use std::process::Command;

#[test]
fn all_solutions_recall_the_branches_of_6r_arms() {
    // 40 poses an arm, the reference 400 random f64 LM starts a pose; the README's
    // table measures 100 poses and 1000 starts.
    for robot in ["puma560", "kr5", "irb140"] {
        let robot_ = Robot::builtin(robot).unwrap();
        let solver = Solver::builder(&robot_)
            .backend(Backend::Cpu)
            .all_solutions()
            .build()
            .unwrap();
        let r = recall(&solver, 40, 3, 400).unwrap();
        assert!(r.known_mean >= 3.0, "{robot}: {r:?}");
        assert!(
            r.most <= 8,
            "{robot}: a 6R arm has at most 8 branches: {r:?}"
        );
        assert!(r.recall >= 0.98, "{robot}: {r:?}");
    }
}

#[test]
fn branch_hops_find_what_a_few_iterations_miss() {
    // With a patience of 2 the hops must still add branches the ants alone miss.
    let robot = Robot::builtin("kr5").unwrap();
    let solver = |hops: bool| {
        Solver::builder(&robot)
            .backend(Backend::Cpu)
            .all_solutions()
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

#[test]
fn solutions_all_on_the_command_line() {
    let dir = std::env::temp_dir().join(format!("antik-branches-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let poses = dir.join("p.csv").display().to_string();
    let out = dir.join("s.csv").display().to_string();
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
