//! Batch IK: random joints → FK → solve → FK round trips on every built-in, several
//! solutions, pose files in every format, and bad input that fails only its row.

use crate::support::random_targets;
use antik::io::poses::{parse_csv, parse_jsonl, parse_npy, read_poses};
use antik::io::solutions::{Layout, SolutionFormat, SolutionRow, SolutionWriter};
use antik_core::kernel::CpuBackend;
use antik_core::math::Iso;
use antik_core::pose_error::{pos_err, rot_err};
use antik_core::robot::{builtin, builtin_names};
use antik_core::solve::Status;
use antik_core::solve::{Refine, SolveOptions, joint_distance, solve_batch};
use proptest::prelude::*;

#[test]
fn every_builtin_meets_the_accuracy_bar() {
    // The bar: ≥ 99.5 % of random reachable poses within 1e-5 (robot units)
    // and 1e-4 rad, every joint inside its limits. 400 poses per robot here.
    let opts = SolveOptions::new();
    for name in builtin_names() {
        let chain = builtin(name).unwrap();
        let free = chain.reduce(&[]).unwrap();
        let (_, targets) = random_targets(&chain, 400, 77);
        let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
        let mut ok = 0;
        for (o, t) in out.iter().zip(&targets) {
            let s = &o.solutions[0];
            // Check with FK computed here, not the solver's own numbers.
            let a = chain.fk(&s.q);
            let good =
                pos_err(&a, t) <= 1e-5 && rot_err(&a, t) <= 1e-4 && chain.within_limits(&s.q);
            assert_eq!(
                good, s.converged,
                "{name}: converged flag must match the errors"
            );
            ok += good as usize;
        }
        let rate = ok as f64 / targets.len() as f64;
        assert!(
            rate >= 0.995,
            "{name}: {:.2} % within tolerance",
            100.0 * rate
        );
    }
}

#[test]
fn several_solutions_are_distinct_and_all_valid() {
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, 20, 5);
    let opts = SolveOptions {
        solutions: 4,
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    let mut multi = 0;
    for (o, t) in out.iter().zip(&targets) {
        assert!(o.solutions.len() <= 4);
        for (i, s) in o.solutions.iter().enumerate() {
            assert!(s.converged);
            let a = chain.fk(&s.q);
            assert!(pos_err(&a, t) <= 1e-5 && rot_err(&a, t) <= 1e-4 && chain.within_limits(&s.q));
            for r in &o.solutions[..i] {
                assert!(
                    joint_distance(&free, &free.free_of(&s.q), &free.free_of(&r.q)) > opts.distinct
                );
            }
        }
        multi += (o.solutions.len() > 1) as usize;
    }
    assert!(
        multi >= 15,
        "a 6R arm has several branches for most poses; got {multi}/20 with more than one"
    );
}

#[test]
fn fixed_joints_stay_fixed() {
    let chain = builtin("paper").unwrap();
    let free = chain
        .reduce(&[(1, 0.0), (6, std::f64::consts::FRAC_PI_2)])
        .unwrap();
    let t = crate::support::paper_target().unwrap();
    let out = solve_batch(&free, &[t], &SolveOptions::new(), &mut CpuBackend::new()).unwrap();
    let s = &out[0].solutions[0];
    assert!(s.converged, "{s:?}");
    assert_eq!(s.q[0], 0.0);
    assert_eq!(s.q[5], std::f64::consts::FRAC_PI_2);
}

#[test]
fn unreachable_targets_get_a_best_attempt_not_an_error() {
    let chain = builtin("ur5").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let far = Iso::trans(5.0, 0.0, 0.0);
    let opts = SolveOptions {
        colony: antik_core::colony::ColonyParams {
            max_iter: 8,
            ..SolveOptions::new().colony
        },
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &[far], &opts, &mut CpuBackend::new()).unwrap();
    assert!(!out[0].converged());
    assert_eq!(out[0].solutions.len(), 1);
    assert!(out[0].solutions[0].pos_err > 3.0);
    assert!(chain.within_limits(&out[0].solutions[0].q));
}

#[test]
fn colony_alone_is_selectable() {
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, 2, 1);
    // The pure colony (no local search, no polish) stays on its grid.
    let opts = SolveOptions {
        refine: Refine::None,
        colony: antik_core::colony::ColonyParams {
            max_iter: 20,
            local_steps: 0,
            ..SolveOptions::new().colony
        },
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    assert!(
        out.iter()
            .all(|o| o.iterations == 20 && !o.converged() && o.lm_iterations == 0)
    );
    // With the kernel's local search and no host polish: the ants' own f32 points.
    let opts = SolveOptions {
        refine: Refine::None,
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    for o in &out {
        assert_eq!(o.lm_iterations, 0);
        assert!(o.solutions[0].pos_err < 1e-3, "{:?}", o.solutions[0]);
    }
}

const GOOD: &str = "id,x,y,z,qw,qx,qy,qz\na,0.1,0.2,0.3,1,0,0,0\n";

#[test]
fn csv_columns_by_name_in_any_order() {
    let rows = parse_csv(b"qz,qy,qx,qw,z,y,x,extra\n0,0,0,1,3,2,1,hello\n", "p.csv").unwrap();
    assert_eq!(rows[0].id, "0");
    assert_eq!(
        rows[0].pose.as_ref().unwrap().translation.to_array(),
        [1.0, 2.0, 3.0]
    );
    let rows = parse_csv(
        b"m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,id\n1,0,0,4,0,1,0,5,0,0,1,6,p\n",
        "p.csv",
    )
    .unwrap();
    assert_eq!(rows[0].id, "p");
    assert_eq!(
        rows[0].pose.as_ref().unwrap().translation.to_array(),
        [4.0, 5.0, 6.0]
    );
    assert_eq!(parse_csv(GOOD.as_bytes(), "p.csv").unwrap()[0].id, "a");
}

#[test]
fn bad_rows_fail_alone_naming_row_and_column() {
    let text = "id,x,y,z,qw,qx,qy,qz\n\
                ok,0.1,0.2,0.3,1,0,0,0\n\
                word,0.1,abc,0.3,1,0,0,0\n\
                short,0.1,0.2\n\
                nan,NaN,0.2,0.3,1,0,0,0\n\
                inf,0.1,0.2,inf,1,0,0,0\n\
                quat,0.1,0.2,0.3,0.5,0,0,0\n\
                fine,0.1,0.2,0.3,0.70710678,0.70710678,0,0\n";
    let rows = parse_csv(text.as_bytes(), "p.csv").unwrap();
    assert_eq!(rows.len(), 7);
    let err = |i: usize| rows[i].pose.as_ref().unwrap_err().clone();
    assert!(rows[0].pose.is_ok() && rows[6].pose.is_ok());
    assert!(
        err(1).contains("row 2") && err(1).contains("`y`") && err(1).contains("abc"),
        "{}",
        err(1)
    );
    assert!(
        err(2).contains("row 3") && err(2).contains("fields"),
        "{}",
        err(2)
    );
    assert!(
        err(3).contains("`x`") && err(3).contains("not finite"),
        "{}",
        err(3)
    );
    assert!(err(4).contains("`z`"), "{}", err(4));
    assert!(err(5).contains("norm 0.5"), "{}", err(5));
    let m = "m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23\n2,0,0,0,0,1,0,0,0,0,1,0\n1,0,0,0,0,1,0,0,0,0,-1,0\n";
    let rows = parse_csv(m.as_bytes(), "m.csv").unwrap();
    assert!(
        rows[0]
            .pose
            .as_ref()
            .unwrap_err()
            .contains("not a rotation")
    );
    assert!(rows[1].pose.as_ref().unwrap_err().contains("determinant"));
}

#[test]
fn bad_files_abort_with_the_file_named() {
    let e = parse_csv(b"", "empty.csv").unwrap_err().to_string();
    assert!(e.contains("empty.csv"), "{e}");
    let e = parse_csv(b"id,x,y,z,qw\n1,2,3,4,5\n", "cols.csv")
        .unwrap_err()
        .to_string();
    assert!(e.contains("cols.csv") && e.contains("qx"), "{e}");
    let dir = std::env::temp_dir().join(format!("antik-poses-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let header_only = dir.join("h.csv");
    std::fs::write(&header_only, "x,y,z,qw,qx,qy,qz\n").unwrap();
    assert!(
        read_poses(&header_only)
            .unwrap_err()
            .to_string()
            .contains("no poses")
    );
    let txt = dir.join("p.txt");
    std::fs::write(&txt, GOOD).unwrap();
    assert!(
        read_poses(&txt)
            .unwrap_err()
            .to_string()
            .contains("unknown pose format")
    );
    assert!(
        read_poses(&dir.join("missing.csv"))
            .unwrap_err()
            .to_string()
            .contains("missing.csv")
    );
    std::fs::remove_dir_all(&dir).ok();
}

fn npy(descr: &str, shape: &str, data: &[f64]) -> Vec<u8> {
    let mut b = crate::support::npy_header(descr, shape);
    for v in data {
        if descr == "<f4" {
            b.extend((*v as f32).to_le_bytes());
        } else {
            b.extend(v.to_le_bytes());
        }
    }
    b
}

#[test]
fn npy_and_jsonl_poses() {
    let m = [
        1.0, 0.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.6, 0.0, 0.0, 1.0, 0.7, 0.0, 0.0, 0.0, 1.0,
    ];
    for descr in ["<f8", "<f4"] {
        let rows = parse_npy(&npy(descr, "(2, 4, 4)", &[m, m].concat()), "p.npy").unwrap();
        assert_eq!(rows.len(), 2);
        assert!((rows[1].pose.as_ref().unwrap().translation.z - 0.7).abs() < 1e-6);
    }
    let rows = parse_npy(
        &npy("<f8", "(1, 7)", &[1.0, 2.0, 3.0, 1.0, 0.0, 0.0, 0.0]),
        "p.npy",
    )
    .unwrap();
    assert_eq!(
        rows[0].pose.as_ref().unwrap().translation.to_array(),
        [1.0, 2.0, 3.0]
    );
    assert!(
        parse_npy(&npy("<i8", "(1, 7)", &[0.0; 7]), "p.npy")
            .unwrap_err()
            .to_string()
            .contains("dtype")
    );
    assert!(
        parse_npy(&npy("<f8", "(1, 5)", &[0.0; 5]), "p.npy")
            .unwrap_err()
            .to_string()
            .contains("shape")
    );
    assert!(
        parse_npy(&npy("<f8", "(3, 7)", &[0.0; 7]), "p.npy")
            .unwrap_err()
            .to_string()
            .contains("truncated")
    );
    assert!(parse_npy(b"hello", "p.npy").is_err());
    let j = "{\"id\": 5, \"x\": 1, \"y\": 2, \"z\": 3, \"qw\": 1, \"qx\": 0, \"qy\": 0, \"qz\": 0}\n\n{\"matrix\": [[1,0,0,1],[0,1,0,2],[0,0,1,3]]}\nnot json\n{\"x\": 1}\n";
    let rows = parse_jsonl(j.as_bytes(), "p.jsonl").unwrap();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[0].id, "5");
    assert_eq!(
        rows[1].pose.as_ref().unwrap().translation.to_array(),
        [1.0, 2.0, 3.0]
    );
    assert!(rows[2].pose.as_ref().unwrap_err().contains("line 4"));
    assert!(rows[3].pose.as_ref().unwrap_err().contains("missing"));
}

#[test]
fn solutions_file_appears_only_when_complete() {
    let dir = std::env::temp_dir().join(format!("antik-sol-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for ext in ["csv", "jsonl", "npy"] {
        let out = dir.join(format!("s.{ext}"));
        let layout = Layout::new(SolutionFormat::of(&out).unwrap(), 2, false, false).unwrap();
        let mut w = SolutionWriter::create(&out, layout, "{}").unwrap();
        let row = SolutionRow {
            id: "a",
            solution: 0,
            converged: true,
            pos_err: 1e-9,
            rot_err: 2e-9,
            iterations: 3,
            status: &Status::Converged,
            q: &[0.5, -0.25],
            step: None,
            clearance: None,
            branch: None,
        };
        w.write(std::slice::from_ref(&row)).unwrap();
        let partial = dir.join(format!("s.{ext}.partial"));
        assert!(
            !out.exists(),
            "{ext}: the final name must not exist before finish"
        );
        if ext != "npy" {
            assert!(
                std::fs::read_to_string(&partial).unwrap().contains("0.5"),
                "{ext}: rows are on disk as they finish"
            );
        }
        w.finish().unwrap();
        assert!(out.exists() && !partial.exists());
    }
    let csv = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "id,converged,pos_err,rot_err,iterations,status,q1,q2"
    );
    std::fs::remove_dir_all(&dir).ok();
}

proptest! {
    #[test]
    fn csv_parser_never_panics(text in "[ -~\\n]{0,300}") {
        let _ = parse_csv(text.as_bytes(), "fuzz.csv");
        let _ = parse_jsonl(text.as_bytes(), "fuzz.jsonl");
        let _ = parse_npy(text.as_bytes(), "fuzz.npy");
    }

    #[test]
    fn robot_parser_never_panics(text in "[ -~\\n]{0,300}") {
        let _ = antik::io::parse_robot_toml(&text, "fuzz.toml");
        let _ = antik_core::robot::parse_urdf(&text, None, None, "fuzz.urdf");
    }

    #[test]
    fn csv_numbers_round_trip(x in -10.0f64..10.0, y in -10.0f64..10.0, z in -10.0f64..10.0, a in -3.0f64..3.0) {
        let q = [(a / 2.0).cos(), 0.0, (a / 2.0).sin(), 0.0];
        let text = format!("x,y,z,qw,qx,qy,qz\n{x},{y},{z},{},{},{},{}\n", q[0], q[1], q[2], q[3]);
        let rows = parse_csv(text.as_bytes(), "p.csv").unwrap();
        let t: Iso = (*rows[0].pose.as_ref().unwrap()).into();
        prop_assert_eq!(t.t, [x, y, z]);
        prop_assert!((rot_err(&t, &Iso::rot_y(a)) ).abs() < 1e-9);
    }
}

/// The ablation's workloads, as tests of what they must reach.
mod workloads {
    use crate::support::{Rng, random_q};
    use antik_core::kernel::CpuBackend;
    use antik_core::math::Iso;
    use antik_core::pose_error::{pos_err, rot_err};
    use antik_core::robot::builtin;
    use antik_core::solve::{SolveOptions, Starts, solve_batch};

    /// Joint vectors with `k` distinct joints within 0.5 % of a limit.
    fn near_limit(
        chain: &antik_core::robot::Chain,
        n: usize,
        k: usize,
        seed: u64,
    ) -> Vec<Vec<f64>> {
        let mut rng = Rng(seed);
        (0..n)
            .map(|_| {
                let mut q = random_q(chain, &mut rng);
                let mut order: Vec<usize> = (0..q.len()).collect();
                for i in 0..k {
                    let j = i + (rng.next_u64() % (q.len() - i) as u64) as usize;
                    order.swap(i, j);
                    let [lo, hi] = chain.joints[order[i]].limits;
                    let eps = 0.005 * (hi - lo) * rng.f64();
                    q[order[i]] = if rng.f64() < 0.5 { lo + eps } else { hi - eps };
                }
                q
            })
            .collect()
    }

    fn success(
        chain: &antik_core::robot::Chain,
        fixed: &[(usize, f64)],
        ts: &[Iso],
        opts: &SolveOptions,
    ) -> f64 {
        let free = chain.reduce(fixed).unwrap();
        let out = solve_batch(&free, ts, opts, &mut CpuBackend::new()).unwrap();
        let mut ok = 0;
        for (o, t) in out.iter().zip(ts) {
            let s = &o.solutions[0];
            let a = chain.fk(&s.q);
            assert!(chain.within_limits(&s.q));
            ok += (pos_err(&a, t) <= 1e-5 && rot_err(&a, t) <= 1e-4) as usize;
        }
        ok as f64 / ts.len() as f64
    }

    #[test]
    fn near_limit_poses_are_solved_by_both_starts() {
        for name in ["puma560", "panda", "kr5"] {
            let chain = builtin(name).unwrap();
            let ts: Vec<Iso> = near_limit(&chain, 300, 3, 31)
                .iter()
                .map(|q| chain.fk(q))
                .collect();
            for starts in [Starts::Colony, Starts::Random] {
                let rate = success(&chain, &[], &ts, &SolveOptions::new().with_starts(starts));
                assert!(rate >= 0.99, "{name} {starts:?}: {:.2} %", 100.0 * rate);
            }
        }
    }

    #[test]
    fn two_held_joints_on_a_redundant_arm() {
        let chain = builtin("panda").unwrap();
        let fixed = [(1, 0.2), (5, 0.4)];
        let mut rng = Rng(32);
        let ts: Vec<Iso> = (0..300)
            .map(|_| {
                let mut q = random_q(&chain, &mut rng);
                q[0] = 0.2;
                q[4] = 0.4;
                chain.fk(&q)
            })
            .collect();
        let rate = success(&chain, &fixed, &ts, &SolveOptions::new());
        assert!(rate >= 0.995, "{:.2} %", 100.0 * rate);
    }

    #[test]
    fn unreachable_targets_get_at_least_a_known_feasible_error() {
        // The target is a reachable pose pushed out of reach; the joints that reach
        // the original pose are inside the limits and miss the target by the push
        // alone, with no rotation error. The best approximation must do no worse.
        let chain = builtin("puma560").unwrap();
        let free = chain.reduce(&[]).unwrap();
        let mut rng = Rng(33);
        let mut ts = Vec::new();
        let mut known = Vec::new();
        for _ in 0..60 {
            let q = random_q(&chain, &mut rng);
            let a = chain.fk(&q);
            let mut t = a;
            let r = (a.t[0] * a.t[0] + a.t[1] * a.t[1] + a.t[2] * a.t[2]).sqrt();
            // Out to 2 m: the PUMA 560 reaches less than 1 m.
            let s = 2.0 / r;
            t.t = [a.t[0] * s, a.t[1] * s, a.t[2] * s];
            known.push(pos_err(&a, &t));
            ts.push(t);
        }
        let out = solve_batch(&free, &ts, &SolveOptions::new(), &mut CpuBackend::new()).unwrap();
        for ((o, t), k) in out.iter().zip(&ts).zip(&known) {
            let s = &o.solutions[0];
            assert!(!s.converged && chain.within_limits(&s.q));
            let a = chain.fk(&s.q);
            let e = (pos_err(&a, t).powi(2) + rot_err(&a, t).powi(2)).sqrt();
            assert!(e <= k * (1.0 + 1e-6), "error {e} > the known {k}");
        }
    }

    #[test]
    fn several_branches_of_a_6r_arm() {
        let chain = builtin("puma560").unwrap();
        let free = chain.reduce(&[]).unwrap();
        let (_, ts) = crate::support::random_targets(&chain, 60, 34);
        let opts = SolveOptions {
            solutions: 8,
            ..SolveOptions::new()
        };
        let out = solve_batch(&free, &ts, &opts, &mut CpuBackend::new()).unwrap();
        let mean = out.iter().map(|o| o.solutions.len()).sum::<usize>() as f64 / 60.0;
        assert!(mean >= 4.0, "{mean} branches a pose");
        for (o, t) in out.iter().zip(&ts) {
            for s in &o.solutions {
                let a = chain.fk(&s.q);
                assert!(s.converged && pos_err(&a, t) <= 1e-5 && rot_err(&a, t) <= 1e-4);
            }
        }
    }
}
