//! The several-target API: trajectories stay on their branch, answers do not depend
//! on how rows are split, and sampled rows are met.

use crate::support::robot_data;
use antik::{Target, TargetOptions, TargetSolver, Tree};

fn g1() -> Option<Tree> {
    let p = robot_data()?.join("g1_description/urdf/g1_29dof_rev_1_0.urdf");
    Some(Tree::from_urdf(p).unwrap())
}

const HANDS_FEET: [&str; 4] = [
    "left_rubber_hand",
    "right_rubber_hand",
    "left_ankle_roll_link",
    "right_ankle_roll_link",
];

/// A smooth path of joints, its FK as the targets: the trajectory solve converges on
/// every row, and its joints move as little as the path's (no jumps).
#[test]
fn a_trajectory_follows_a_smooth_path() {
    let Some(tree) = g1() else { return };
    let targets: Vec<Target> = HANDS_FEET.iter().map(|l| Target::pose(l)).collect();
    let solver = TargetSolver::new(&tree, &targets, &TargetOptions::default()).unwrap();
    let lim = tree.limits();
    let rows: Vec<Vec<glam::DAffine3>> = (0..120)
        .map(|k| {
            let t = k as f64 * 0.02;
            let q: Vec<f64> = lim
                .iter()
                .enumerate()
                .map(|(j, l)| {
                    let (mid, amp) = ((l[0] + l[1]) / 2.0, (l[1] - l[0]) * 0.2);
                    mid + amp * (t + j as f64).sin()
                })
                .collect();
            tree.fk(&q, &HANDS_FEET).unwrap()
        })
        .collect();
    let ids: Vec<u64> = (0..rows.len() as u64).collect();
    let (outs, steps) = solver.solve_trajectory(&ids, &rows, None).unwrap();
    assert!(outs.iter().all(|o| o.converged));
    assert!(steps[0].is_none());
    // The path moves a joint by at most 0.2·range·0.02 a row (< 0.03 rad here).
    let small = steps[1..].iter().filter(|s| s.unwrap() < 0.1).count();
    assert!(
        small >= steps.len() - 3,
        "{small} of {} steps small",
        steps.len() - 1
    );
}

/// Rows solved in one call, in pieces, and one by one give the same bits.
#[test]
fn answers_do_not_depend_on_how_rows_are_split() {
    let Some(tree) = g1() else { return };
    let targets: Vec<Target> = HANDS_FEET.iter().map(|l| Target::pose(l)).collect();
    let opts = TargetOptions {
        floating_base: true,
        ..TargetOptions::default()
    };
    let solver = TargetSolver::new(&tree, &targets, &opts).unwrap();
    let rows: Vec<Vec<glam::DAffine3>> = solver
        .sample(24, 9)
        .into_iter()
        .map(|s| {
            s.poses
                .iter()
                .map(|p| antik::io::poses::target_from_quat(p).unwrap())
                .collect()
        })
        .collect();
    let whole = solver.solve_targets(&rows).unwrap();
    let mut pieces = solver.solve_targets_at(0, &rows[..10], None).unwrap();
    pieces.extend(solver.solve_targets_at(10, &rows[10..], None).unwrap());
    assert_eq!(whole, pieces);
    let one = solver.solve_targets_at(17, &rows[17..18], None).unwrap();
    assert_eq!(one[0], whole[17]);
    assert!(whole.iter().filter(|o| o.converged).count() >= 23);
}

/// The posture goal (the middle of the limits) never costs a target and never moves
/// a row away from the posture: every row converges as without it, at a posture
/// cost no larger, and smaller on the whole.
#[test]
fn the_posture_goal_moves_only_in_the_null_space() {
    let Some(tree) = g1() else { return };
    let targets: Vec<Target> = HANDS_FEET.iter().map(|l| Target::pose(l)).collect();
    let plain = TargetSolver::new(&tree, &targets, &TargetOptions::default()).unwrap();
    let opts = TargetOptions {
        posture: Some(antik::Posture {
            reference: None,
            weight: Vec::new(),
            rounds: 20,
        }),
        ..TargetOptions::default()
    };
    let posed = TargetSolver::new(&tree, &targets, &opts).unwrap();
    let rows: Vec<Vec<glam::DAffine3>> = plain
        .sample(40, 4)
        .into_iter()
        .map(|s| {
            let q = s.q;
            tree.fk(&q, &HANDS_FEET).unwrap()
        })
        .collect();
    let mid: Vec<f64> = tree.limits().iter().map(|l| 0.5 * (l[0] + l[1])).collect();
    let cost = |x: &[f64]| -> f64 { x.iter().zip(&mid).map(|(a, b)| (a - b) * (a - b)).sum() };
    let (a, b) = (
        plain.solve_targets(&rows).unwrap(),
        posed.solve_targets(&rows).unwrap(),
    );
    let (mut ca, mut cb) = (0.0, 0.0);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.converged, y.converged);
        if x.converged {
            assert!(
                cost(&y.x) <= cost(&x.x) + 1e-9,
                "{} > {}",
                cost(&y.x),
                cost(&x.x)
            );
            ca += cost(&x.x);
            cb += cost(&y.x);
        }
    }
    assert!(cb < 0.95 * ca, "{cb} vs {ca}");
    let bad = TargetOptions {
        posture: Some(antik::Posture {
            reference: Some(vec![0.0; 3]),
            weight: Vec::new(),
            rounds: 5,
        }),
        ..TargetOptions::default()
    };
    let e = TargetSolver::new(&tree, &targets, &bad)
        .unwrap_err()
        .to_string();
    assert!(e.contains("posture") && e.contains("29"), "{e}");
}

/// The posture goal on groups the chain solver solves (Baxter's two arms): rows
/// converge as without it, none moves away from the posture.
#[test]
fn the_posture_goal_on_chain_groups() {
    let Some(p) = robot_data().map(|d| d.join("baxter_description/urdf/baxter.urdf")) else {
        return;
    };
    let tree = Tree::from_urdf(p).unwrap();
    let targets = [Target::pose("left_gripper"), Target::pose("right_gripper")];
    let plain = TargetSolver::new(&tree, &targets, &TargetOptions::default()).unwrap();
    assert_eq!(plain.chain_groups(), 2);
    let opts = TargetOptions {
        posture: Some(antik::Posture {
            reference: None,
            weight: Vec::new(),
            rounds: 20,
        }),
        ..TargetOptions::default()
    };
    let posed = TargetSolver::new(&tree, &targets, &opts).unwrap();
    let rows: Vec<Vec<glam::DAffine3>> = plain
        .sample(30, 2)
        .into_iter()
        .map(|s| tree.fk(&s.q, &["left_gripper", "right_gripper"]).unwrap())
        .collect();
    let mid: Vec<f64> = tree.limits().iter().map(|l| 0.5 * (l[0] + l[1])).collect();
    let cost = |x: &[f64]| -> f64 { x.iter().zip(&mid).map(|(a, b)| (a - b) * (a - b)).sum() };
    let (a, b) = (
        plain.solve_targets(&rows).unwrap(),
        posed.solve_targets(&rows).unwrap(),
    );
    for (x, y) in a.iter().zip(&b) {
        assert!(x.converged && y.converged);
        assert!(cost(&y.x) <= cost(&x.x) + 1e-9);
    }
}
