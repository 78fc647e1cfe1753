//! The IK modes beyond "any solution": seeds, preferences among solutions,
//! trajectories, and their bad input. Each test asserts the mode's property.

use crate::support::{Rng, random_targets};
use antik_core::kernel::CpuBackend;
use antik_core::math::Iso;
use antik_core::robot::{Chain, builtin};
use antik_core::solve::{Prefer, SolveOptions, manipulability, margin, solve_batch, solve_seeded};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_antik"))
        .args(args)
        .output()
        .unwrap()
}

/// `antik solve --robot ROBOT --poses POSES --out OUT --backend cpu --quiet EXTRA…`.
fn solve_cli(robot: &str, poses: &Path, out: &Path, extra: &[&str]) -> Output {
    let (p, o) = (poses.to_str().unwrap(), out.to_str().unwrap());
    let mut a = vec![
        "solve",
        "--robot",
        robot,
        "--poses",
        p,
        "--out",
        o,
        "--backend",
        "cpu",
        "--quiet",
    ];
    a.extend_from_slice(extra);
    run(&a)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("antik-modes-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn pose_csv(path: &PathBuf, targets: &[Iso], extra: impl Fn(usize) -> (String, String)) {
    let (h, _) = extra(0);
    let mut s = format!("id,x,y,z,qw,qx,qy,qz{h}\n");
    for (i, t) in targets.iter().enumerate() {
        let q = t.to_quat();
        let (_, e) = extra(i);
        s += &format!(
            "{i},{},{},{},{},{},{},{}{e}\n",
            t.t[0], t.t[1], t.t[2], q[0], q[1], q[2], q[3]
        );
    }
    std::fs::write(path, s).unwrap();
}

fn rows(path: &PathBuf) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().clone();
    r.records()
        .map(|x| {
            let x = x.unwrap();
            h.iter()
                .zip(x.iter())
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect()
        })
        .collect()
}

fn perturbed(chain: &Chain, q: &[f64], rng: &mut Rng, lo: f64, hi: f64) -> Vec<f64> {
    q.iter()
        .enumerate()
        .map(|(k, &v)| {
            let [a, b] = chain.joints[k].limits;
            let d = lo + (hi - lo) * rng.f64();
            let s = if rng.f64() < 0.5 { -d } else { d };
            (v + s).clamp(a, b)
        })
        .collect()
}

/// A run of `closest`: the arm, the known solutions, the seeds (n a pose, in a row)
/// and what was returned.
struct ClosestRun {
    chain: Chain,
    known: Vec<Vec<f64>>,
    seeds: Vec<f64>,
    sol: Vec<Vec<f64>>,
}

/// `closest` with seeds 0.1–0.3 rad from known solutions (random targets and
/// perturbations from seeds `seeds.0` and `seeds.1`), `toward` rounds as given;
/// every pose must converge inside the limits.
fn closest_runs(robot: &str, n: usize, seeds: (u64, u64), toward: usize) -> ClosestRun {
    let chain = builtin(robot).unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (qs, targets) = random_targets(&chain, n, seeds.0);
    let mut rng = Rng(seeds.1);
    let seeds: Vec<f64> = qs
        .iter()
        .flat_map(|q| perturbed(&chain, q, &mut rng, 0.1, 0.3))
        .collect();
    let opts = SolveOptions {
        prefer: Prefer::Closest,
        toward,
        ..SolveOptions::new()
    };
    let rows: Vec<u64> = (0..n as u64).collect();
    let (out, _) = solve_seeded(
        &free,
        &targets,
        &rows,
        Some(&seeds),
        &opts,
        &mut CpuBackend::new(),
    )
    .unwrap();
    for (p, o) in out.iter().enumerate() {
        assert!(o.converged(), "{robot} pose {p}: closest did not converge");
        let q = &o.solutions[0].q;
        for (k, v) in q.iter().enumerate() {
            let [lo, hi] = chain.joints[k].limits;
            assert!(
                *v >= lo && *v <= hi,
                "{robot} pose {p}: joint {} outside its limits",
                k + 1
            );
        }
    }
    let sol = out.iter().map(|o| o.solutions[0].q.clone()).collect();
    ClosestRun {
        chain,
        known: qs,
        seeds,
        sol,
    }
}

#[test]
fn a_seed_near_a_solution_returns_that_branch() {
    // Seeds 0.1–0.3 rad from a known solution: `closest` returns the seed's branch,
    // within the seed's own distance (0.3 rad, joint by joint) of the known solution
    // (near a singularity two branches merge, and the tolerance lets the solution
    // slide along them, so a tighter bound would not name a branch).
    for robot in ["puma560", "ur5", "kr5"] {
        let run = closest_runs(robot, 200, (17, 5), SolveOptions::new().toward);
        let same = run
            .sol
            .iter()
            .zip(&run.known)
            .filter(|(s, q)| s.iter().zip(q.iter()).all(|(a, b)| (a - b).abs() < 0.3))
            .count();
        assert!(same >= 198, "{robot}: {same}/200 on the seed's branch");
    }
}

#[test]
fn seeds_outside_the_limits_or_of_the_wrong_length_are_errors() {
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, 2, 1);
    let opts = SolveOptions::new();
    let mut seeds = vec![0.0; 12];
    seeds[7] = 100.0;
    let e = solve_seeded(
        &free,
        &targets,
        &[0, 1],
        Some(&seeds),
        &opts,
        &mut CpuBackend::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("row 1") && e.contains("free joint 2"), "{e}");
    let e = solve_seeded(
        &free,
        &targets,
        &[0, 1],
        Some(&seeds[..11]),
        &opts,
        &mut CpuBackend::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("seeds"), "{e}");
    // Closest needs a seed for every pose or a reference.
    let mut seeds = vec![0.0; 12];
    seeds[6] = f64::NAN;
    let o = SolveOptions {
        prefer: Prefer::Closest,
        ..SolveOptions::new()
    };
    let e = solve_seeded(
        &free,
        &targets,
        &[0, 1],
        Some(&seeds),
        &o,
        &mut CpuBackend::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("reference"), "{e}");
}

#[test]
fn preferences_order_the_solutions_by_their_objective() {
    for robot in ["panda", "lwr4"] {
        let chain = builtin(robot).unwrap();
        let free = chain.reduce(&[]).unwrap();
        let (_, targets) = random_targets(&chain, 40, 3);
        let first = solve_batch(
            &free,
            &targets,
            &SolveOptions::new(),
            &mut CpuBackend::new(),
        )
        .unwrap();
        for (prefer, f) in [
            (
                Prefer::Margin,
                margin as fn(&antik_core::robot::FreeChain, &[f64]) -> f64,
            ),
            (Prefer::Manipulability, manipulability),
        ] {
            let o = SolveOptions {
                prefer,
                solutions: 3,
                ..SolveOptions::new()
            };
            let out = solve_batch(&free, &targets, &o, &mut CpuBackend::new()).unwrap();
            let mut better = 0;
            for (a, b) in out.iter().zip(&first) {
                assert!(a.converged(), "{robot} {prefer:?}");
                let v: Vec<f64> = a.solutions.iter().map(|s| f(&free, &s.q)).collect();
                assert!(
                    v.windows(2).all(|w| w[0] >= w[1]),
                    "{robot} {prefer:?}: not best first: {v:?}"
                );
                better += (v[0] >= f(&free, &b.solutions[0].q) - 1e-12) as usize;
            }
            assert!(
                better >= 38,
                "{robot} {prefer:?}: {better}/40 at least as good as `first`"
            );
        }
    }
}

#[test]
fn a_smooth_path_is_followed_without_branch_changes() {
    // A smooth joint-space curve through FK: a smooth tool path, reachable by
    // construction; `--trajectory` follows it with small steps and no flag.
    for robot in ["puma560", "panda", "ur5"] {
        let chain = builtin(robot).unwrap();
        let n = chain.dof();
        let mid: Vec<f64> = chain
            .joints
            .iter()
            .map(|j| 0.5 * (j.limits[0] + j.limits[1]).clamp(-1.0, 1.0) + 0.3)
            .collect();
        let poses = 300;
        let q_at = |i: usize| -> Vec<f64> {
            let t = i as f64 / poses as f64 * std::f64::consts::TAU;
            (0..n)
                .map(|k| mid[k] + 0.4 * (t + k as f64).sin())
                .collect()
        };
        let targets: Vec<Iso> = (0..poses).map(|i| chain.fk(&q_at(i))).collect();
        let p = tmp(&format!("path-{robot}.csv"));
        let out = tmp(&format!("path-{robot}-out.csv"));
        // The path starts where the curve does (its first row seeded by the curve's
        // joints), so the curve's own joint steps are the yardstick.
        let header: String = (1..=n).map(|k| format!(",seed{k}")).collect();
        let q0 = q_at(0);
        pose_csv(&p, &targets, |i| {
            let v: String = if i == 0 {
                q0.iter().map(|v| format!(",{v}")).collect()
            } else {
                ",".repeat(n)
            };
            (header.clone(), v)
        });
        let o = solve_cli(robot, &p, &out, &["--trajectory"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let r = rows(&out);
        assert_eq!(r.len(), poses);
        // The path's own largest joint step between neighbours.
        let own = (1..poses)
            .map(|i| {
                q_at(i)
                    .iter()
                    .zip(q_at(i - 1))
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for (i, row) in r.iter().enumerate() {
            assert_eq!(row["converged"], "true", "{robot} row {i}");
            assert_eq!(row["status"], "ok", "{robot} row {i}");
            if i > 0 {
                let s: f64 = row["max_step"].parse().unwrap();
                worst = worst.max(s / own);
            }
        }
        eprintln!("{robot}: largest step {worst:.2}× the curve's");
        // A non-redundant arm follows the curve's own branch; a redundant one may
        // slide along its self-motion, so only jumps are ruled out there.
        let bound = if n > 6 { 10.0 } else { 3.0 };
        assert!(worst <= bound, "{robot}: largest step {worst}× the curve's");
    }
}

#[test]
fn trajectory_bad_input() {
    let chain = builtin("puma560").unwrap();
    let (_, targets) = random_targets(&chain, 4, 2);
    let p = tmp("order.csv");
    let out = tmp("order-out.csv");
    // Path a, b, then a again: an error naming the row, exit 3.
    pose_csv(&p, &targets, |i| {
        (",path".into(), format!(",{}", ["a", "b", "a", "b"][i]))
    });
    let o = solve_cli("puma560", &p, &out, &["--trajectory"]);
    assert_eq!(o.status.code(), Some(3));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("row 3") && e.contains("path `a`"), "{e}");
    // Seeds that are no numbers make their row invalid; one outside the limits is
    // a start, clamped into them.
    pose_csv(&p, &targets, |i| {
        (
            ",seed1,seed2,seed3,seed4,seed5,seed6".into(),
            [",0,0,0,0,0,0", ",0,0,0,0,0,9", ",,,,,,", ",0,0,0,0,0,x"][i].into(),
        )
    });
    let o = solve_cli("puma560", &p, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&out);
    assert_eq!(r[0]["converged"], "true");
    assert_eq!(r[1]["converged"], "true", "{}", r[1]["status"]);
    assert_eq!(r[2]["converged"], "true", "empty seed fields: no seed");
    assert!(
        r[3]["status"].contains("column `seed6`"),
        "{}",
        r[3]["status"]
    );
    // `closest` with a row without a seed and no --reference: that row is invalid,
    // named, and the others are solved.
    let o = solve_cli("puma560", &p, &out, &["--prefer", "closest"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&out);
    assert_eq!(r[0]["converged"], "true");
    assert!(
        r[2]["status"].contains("row 3: no seed, and --prefer closest needs one"),
        "{}",
        r[2]["status"]
    );
    // --seed-q of the wrong length, closest without any seed or reference, a
    // trajectory with another preference: usage errors before any work.
    pose_csv(&p, &targets, |_| (String::new(), String::new()));
    for args in [
        &["--seed-q", "0,0,0"][..],
        &["--prefer", "closest"][..],
        &["--trajectory", "--prefer", "margin"][..],
    ] {
        let o = solve_cli("puma560", &p, &out, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn a_seeds_file_seeds_its_rows_and_must_match_the_poses() {
    let chain = builtin("ur5").unwrap();
    let (qs, targets) = random_targets(&chain, 3, 4);
    let p = tmp("sf-poses.csv");
    let out = tmp("sf-out.csv");
    let seeds = tmp("sf-seeds.csv");
    pose_csv(&p, &targets, |_| (String::new(), String::new()));
    let q = |i: usize| -> String {
        qs[i]
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    // Row 0 seeded at its own solution (no colony iteration needed), row 1 without a
    // seed, row 2 with a bad one (its row invalid).
    std::fs::write(
        &seeds,
        format!("q1,q2,q3,q4,q5,q6\n{}\n,,,,,\n0,0,zz,0,0,0\n", q(0)),
    )
    .unwrap();
    let with_seeds = || solve_cli("ur5", &p, &out, &["--seeds", seeds.to_str().unwrap()]);
    let o = with_seeds();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&out);
    assert_eq!(
        r[0]["iterations"], "0",
        "the seed converged before the colony"
    );
    assert_eq!(r[1]["converged"], "true");
    assert!(r[2]["status"].contains("column `q3`"), "{}", r[2]["status"]);
    // Fewer seed rows than poses: exit 3, no output file.
    std::fs::remove_file(&out).ok();
    std::fs::write(&seeds, format!("q1,q2,q3,q4,q5,q6\n{}\n", q(0))).unwrap();
    let o = with_seeds();
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("fewer than the poses"));
    assert!(!out.exists());
}

#[test]
fn a_npy_seeds_file_seeds_its_rows_and_must_match_the_poses() {
    let chain = builtin("ur5").unwrap();
    let (qs, targets) = random_targets(&chain, 3, 4);
    let p = tmp("nf-poses.csv");
    let out = tmp("nf-out.csv");
    let seeds = tmp("nf-seeds.npy");
    pose_csv(&p, &targets, |_| (String::new(), String::new()));
    let write = |rows: &[Vec<f64>], cols: usize| {
        let mut b = crate::support::npy_header("<f8", &format!("({}, {cols})", rows.len()));
        for r in rows {
            for v in r {
                b.extend(v.to_le_bytes());
            }
        }
        std::fs::write(&seeds, b).unwrap();
    };
    // Row 0 seeded at its own solution, row 1 without a seed (NaN), row 2 with an
    // infinite joint 3 (its row invalid).
    let mut bad = vec![0.0; 6];
    bad[2] = f64::INFINITY;
    write(&[qs[0].clone(), vec![f64::NAN; 6], bad], 6);
    let with_seeds = || solve_cli("ur5", &p, &out, &["--seeds", seeds.to_str().unwrap()]);
    let o = with_seeds();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&out);
    assert_eq!(
        r[0]["iterations"], "0",
        "the seed converged before the colony"
    );
    assert_eq!(r[1]["converged"], "true");
    assert!(r[2]["status"].contains("joint 3"), "{}", r[2]["status"]);
    // The wrong number of joints, and fewer rows than poses: exit 3, no output.
    for (rows, cols, says) in [
        (vec![vec![0.0; 5]; 3], 5, "expected (N, 6)"),
        (vec![qs[0].clone()], 6, "fewer than the poses"),
    ] {
        std::fs::remove_file(&out).ok();
        write(&rows, cols);
        let o = with_seeds();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{err}");
        assert!(err.contains(says), "{err}");
        assert!(!out.exists());
    }
}

#[test]
fn a_time_budget_stops_each_pose() {
    // A budget far below one iteration's share: every pose stops after its first
    // colony iteration, solved or not; without it the unreachable ones run all 64.
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, mut targets) = random_targets(&chain, 20, 8);
    for t in targets.iter_mut().step_by(2) {
        t.t = [3.0, 0.0, 1.0]; // far out of reach
    }
    let mut opts = SolveOptions::new();
    let free_run = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    assert!(free_run.iter().step_by(2).all(|o| o.iterations == 64));
    opts.budget = Some(std::time::Duration::from_nanos(1));
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    for (p, o) in out.iter().enumerate() {
        assert_eq!(o.iterations, 1, "pose {p}");
        assert_eq!(o.converged(), p % 2 == 1, "pose {p}");
    }
    opts.budget = Some(std::time::Duration::ZERO);
    assert!(solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).is_err());
    let o = run(&[
        "solve",
        "--robot",
        "puma560",
        "--poses",
        "x.csv",
        "--budget-ms",
        "-1",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn margin_and_closest_take_the_nearest_multiple_of_two_pi() {
    // The UR5's joints span ±2π, so a pose has each joint's value and that value
    // ∓ 2π: `margin` returns the one nearest the middle of the range (|q| ≤ π),
    // `closest` the one nearest the reference.
    let chain = builtin("ur5").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, 60, 19);
    let opts = SolveOptions {
        prefer: Prefer::Margin,
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    for (p, o) in out.iter().enumerate() {
        assert!(o.converged(), "pose {p}");
        for (k, v) in o.solutions[0].q.iter().enumerate() {
            assert!(
                v.abs() <= std::f64::consts::PI + 1e-9,
                "pose {p} joint {k}: {v}"
            );
        }
    }
    let reference = vec![4.0; 6];
    let opts = SolveOptions {
        prefer: Prefer::Closest,
        reference: Some(reference.clone()),
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    for (p, o) in out.iter().enumerate() {
        assert!(o.converged(), "pose {p}");
        for (k, v) in o.solutions[0].q.iter().enumerate() {
            // no other value of the joint inside its limits is nearer 4 rad
            let [lo, hi] = chain.joints[k].limits;
            for u in [v - std::f64::consts::TAU, v + std::f64::consts::TAU] {
                assert!(
                    u < lo || u > hi || (u - 4.0).abs() >= (v - 4.0).abs(),
                    "pose {p} joint {k}: {v}, but {u} is nearer"
                );
            }
        }
    }
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn closest_is_never_farther_than_the_known_solution() {
    // The known solution is one answer: the one returned is at most as far from the
    // seed (to the tolerances' slack). Without the mirrored start and the hops, the
    // LM from the seed sometimes lands on the farther of two branches near an elbow
    // singularity, or a failed seed leaves the colony's wrist-flipped branch.
    for robot in ["puma560", "ur5", "kr5", "irb140"] {
        let n = 300;
        let ClosestRun {
            chain,
            known: qs,
            seeds,
            sol,
        } = closest_runs(robot, n, (23, 9), SolveOptions::new().toward);
        let m = chain.dof();
        let farther: Vec<usize> = (0..n)
            .filter(|&p| {
                let s = &seeds[p * m..(p + 1) * m];
                dist(&sol[p], s) > dist(&qs[p], s) + 1e-3
            })
            .collect();
        assert!(
            farther.is_empty(),
            "{robot}: farther than the known solution at {farther:?}"
        );
    }
}

/// The part of `v` in the null space of the 6×n Jacobian of `chain` at `q` (central
/// differences: position, and the rotation vector of R(q + h)·R(q − h)ᵀ).
fn null_part(chain: &Chain, q: &[f64], v: &[f64]) -> Vec<f64> {
    let n = q.len();
    let h = 1e-6;
    let mut jac = vec![[0.0f64; 6]; n];
    for (k, col) in jac.iter_mut().enumerate() {
        let (mut a, mut b) = (q.to_vec(), q.to_vec());
        a[k] += h;
        b[k] -= h;
        let (ta, tb) = (chain.fk(&a), chain.fk(&b));
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = (0..3).map(|l| ta.r[i][l] * tb.r[j][l]).sum();
            }
        }
        *col = [
            (ta.t[0] - tb.t[0]) / (2.0 * h),
            (ta.t[1] - tb.t[1]) / (2.0 * h),
            (ta.t[2] - tb.t[2]) / (2.0 * h),
            (r[2][1] - r[1][2]) / (4.0 * h),
            (r[0][2] - r[2][0]) / (4.0 * h),
            (r[1][0] - r[0][1]) / (4.0 * h),
        ];
    }
    // v − Jᵀ(J·Jᵀ)⁻¹J·v, the 6×6 system by Gaussian elimination.
    let mut a = [[0.0f64; 7]; 6];
    for i in 0..6 {
        for j in 0..6 {
            a[i][j] = (0..n).map(|k| jac[k][i] * jac[k][j]).sum();
        }
        a[i][6] = (0..n).map(|k| jac[k][i] * v[k]).sum();
    }
    for c in 0..6 {
        let p = (c..6)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .unwrap();
        a.swap(c, p);
        for r in 0..6 {
            if r != c {
                let f = a[r][c] / a[c][c];
                for j in c..7 {
                    a[r][j] -= f * a[c][j];
                }
            }
        }
    }
    let y: Vec<f64> = (0..6).map(|i| a[i][6] / a[i][i]).collect();
    (0..n)
        .map(|k| v[k] - (0..6).map(|i| jac[k][i] * y[i]).sum::<f64>())
        .collect()
}

#[test]
fn closest_on_a_redundant_arm_is_the_nearest_point_of_the_self_motion_set() {
    // At the solution nearest the seed on its self-motion set, q − seed is normal to
    // the set: its part in the Jacobian's null space vanishes (where no joint is held
    // at a limit). The LM alone stops wherever it meets the tolerances.
    for robot in ["panda", "lwr4"] {
        let n = 150;
        let ClosestRun {
            chain, seeds, sol, ..
        } = closest_runs(robot, n, (23, 9), SolveOptions::new().toward);
        let lm = closest_runs(robot, n, (23, 9), 0).sol;
        let m = chain.dof();
        let (mut near, mut lm_near, mut free, mut optimal) = (0.0, 0.0, 0, 0);
        for p in 0..n {
            let s = &seeds[p * m..(p + 1) * m];
            near += dist(&sol[p], s);
            lm_near += dist(&lm[p], s);
            assert!(
                dist(&sol[p], s) <= dist(&lm[p], s) + 1e-9,
                "{robot} pose {p}: farther than without the polish"
            );
            let inside = sol[p].iter().enumerate().all(|(k, v)| {
                let [lo, hi] = chain.joints[k].limits;
                v - lo > 1e-6 && hi - v > 1e-6
            });
            if inside {
                free += 1;
                let v: Vec<f64> = sol[p].iter().zip(s).map(|(a, b)| a - b).collect();
                let z = null_part(&chain, &sol[p], &v);
                let zr = z.iter().map(|x| x * x).sum::<f64>().sqrt() / dist(&sol[p], s);
                if zr <= 0.01 {
                    optimal += 1;
                }
            }
        }
        assert!(
            free >= n / 2,
            "{robot}: only {free} solutions off the limits"
        );
        assert!(
            optimal * 100 >= free * 98,
            "{robot}: {optimal}/{free} at the nearest point"
        );
        assert!(
            near < 0.99 * lm_near,
            "{robot}: mean distance {} vs the LM's {}",
            near / n as f64,
            lm_near / n as f64
        );
    }
}
