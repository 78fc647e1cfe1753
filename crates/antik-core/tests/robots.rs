//! Robot models against facts from outside the code: the paper's numbers, FK worked
//! out by hand from published DH tables, and eq. (1) multiplied out independently.

use crate::support::{Rng, paper_chain, paper_target, random_q};
use antik_core::math::Iso;
use antik_core::pose_error::norm1;
use antik_core::robot::{Convention, builtin, builtin_names};
use approx::assert_abs_diff_eq;
use std::f64::consts::{FRAC_PI_2, PI};

type M4 = [[f64; 4]; 4];

fn mat_mul(a: &M4, b: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Eq. (1) of the paper, written out entry by entry.
fn dh_standard(theta: f64, d: f64, a: f64, alpha: f64) -> M4 {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    [
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Craig's modified DH matrix, written out entry by entry.
fn dh_modified(theta: f64, d: f64, a: f64, alpha: f64) -> M4 {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    [
        [ct, -st, 0.0, a],
        [st * ca, ct * ca, -sa, -sa * d],
        [st * sa, ct * sa, ca, ca * d],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn assert_pose(t: &Iso, r: [[f64; 3]; 3], p: [f64; 3], what: &str) {
    for i in 0..3 {
        assert!(
            (t.t[i] - p[i]).abs() < 1e-9,
            "{what}: position {:?} vs {:?}",
            t.t,
            p
        );
        for j in 0..3 {
            assert!(
                (t.r[i][j] - r[i][j]).abs() < 1e-9,
                "{what}: rotation {:?} vs {:?}",
                t.r,
                r
            );
        }
    }
}

const FLIP_X: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
const EYE: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[test]
fn paper_target_is_spec_matrix() {
    // SPEC §1: T = FK(0, 0, −π/2, 0, π/2, π/2) grasps at P = (3, 0, 47.5).
    let t = paper_target().unwrap();
    assert_pose(
        &t,
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [3.0, 0.0, 47.5],
        "paper target",
    );
}

#[test]
fn table3_error_is_0_0890() {
    let chain = paper_chain().unwrap();
    let t = paper_target().unwrap();
    let a = chain.fk(&[0.0034, -1.5700, 0.0021, 1.5701]);
    let err = norm1(&a, &t);
    assert!((err - 0.0890).abs() < 5e-5, "‖A − T‖₁ = {err}");
    // The entrywise sum would be 0.1002: the norm is the induced one.
    let entrywise: f64 = (0..3)
        .map(|i| {
            (0..3).map(|j| (a.r[i][j] - t.r[i][j]).abs()).sum::<f64>() + (a.t[i] - t.t[i]).abs()
        })
        .sum();
    assert!((entrywise - 0.1002).abs() < 5e-5, "entrywise {entrywise}");
}

#[test]
#[allow(clippy::approx_constant)] // 1.5707 is the paper's grid point, not π/2
fn paper_grid_floor_is_6_3e_4() {
    let chain = paper_chain().unwrap();
    let t = paper_target().unwrap();
    let err = norm1(&chain.fk(&[0.0, -1.5707, -0.0001, 1.5707]), &t);
    assert!((err - 6.3e-4).abs() < 0.05e-4, "{err}");
    assert!(norm1(&chain.fk(&[0.0, -FRAC_PI_2, 0.0, FRAC_PI_2]), &t) < 1e-12);
}

#[test]
fn builtins_at_zero_by_hand() {
    // Each worked by hand from the DH table in crates/antik-core/src/robot/builtin.rs.
    type Case = (&'static str, Vec<f64>, [[f64; 3]; 3], [f64; 3]);
    let cases: [Case; 8] = [
        ("puma560", vec![0.0; 6], EYE, [0.4521, -0.15005, 1.1038]),
        (
            "puma560",
            vec![0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0],
            EYE,
            [0.0203, -0.15005, 1.5356],
        ),
        (
            "stanford",
            vec![0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
            [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            [0.0, 0.1337, 0.912],
        ),
        ("kr5", vec![0.0; 6], FLIP_X, [0.9, 0.0, -0.22]),
        ("irb140", vec![0.0; 6], FLIP_X, [0.43, 0.0, -0.093]),
        (
            "ur5",
            vec![0.0; 6],
            [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
            [-0.81725, -0.19145, 0.089159 - 0.09465],
        ),
        ("panda", vec![0.0; 7], FLIP_X, [0.088, 0.0, 0.926]),
        ("lwr4", vec![0.0; 7], EYE, [0.0, 0.0, 1.178]),
    ];
    for (name, q, r, p) in cases {
        let c = builtin(name).unwrap();
        assert_pose(&c.fk(&q), r, p, name);
    }
}

#[test]
fn panda_zero_pose_matches_franka() {
    // From Franka's DH table: at q = 0 the flange sits a7 = 0.088 m forward and
    // d1 + d3 + d5 − d_flange = 0.926 m up, pointing down.
    let c = builtin("panda").unwrap();
    let t = c.fk(&[0.0; 7]);
    assert_abs_diff_eq!(t.t[0], 0.088, epsilon = 1e-12);
    assert_abs_diff_eq!(t.t[2], 0.333 + 0.316 + 0.384 - 0.107, epsilon = 1e-12);
}

#[test]
fn builtins_match_eq1_multiplied_out() {
    let mut rng = Rng(11);
    for name in builtin_names() {
        let dh = antik_core::robot::builtin::builtin_dh(name).unwrap();
        let chain = builtin(name).unwrap();
        for _ in 0..20 {
            let q = random_q(&chain, &mut rng);
            let mut m: M4 = [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ];
            let base = dh.base.rows();
            m = mat_mul(&m, &[base[0], base[1], base[2], [0.0, 0.0, 0.0, 1.0]]);
            for (j, row) in dh.joints.iter().enumerate() {
                let (theta, d) = match row.kind {
                    antik_core::robot::JointKind::Revolute => (q[j] + row.offset, row.d),
                    antik_core::robot::JointKind::Prismatic => (row.theta, q[j] + row.offset),
                };
                let t = match dh.convention {
                    Convention::Standard => dh_standard(theta, d, row.a, row.alpha),
                    Convention::Modified => dh_modified(theta, d, row.a, row.alpha),
                };
                m = mat_mul(&m, &t);
            }
            let tool = dh.tool.rows();
            m = mat_mul(&m, &[tool[0], tool[1], tool[2], [0.0, 0.0, 0.0, 1.0]]);
            let a = chain.fk(&q);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((a.r[i][j] - m[i][j]).abs() < 1e-12, "{name} {q:?}");
                }
                assert!((a.t[i] - m[i][3]).abs() < 1e-12, "{name} {q:?}");
            }
        }
    }
}

#[test]
fn fixed_joints_fold_into_the_chain() {
    let c = builtin("puma560").unwrap();
    let free = c.reduce(&[(1, 0.3), (6, -1.0)]).unwrap();
    assert_eq!(free.n(), 4);
    let x = [0.1, -0.4, 0.7, 0.2];
    let full = free.full_q(&x);
    assert_eq!(full, vec![0.3, 0.1, -0.4, 0.7, 0.2, -1.0]);
    let (a, b) = (free.fk(&x), c.fk(&full));
    assert!(norm1(&a, &b) < 1e-12);
    let f32_err = antik_core::pose_error::norm1_f32(&free.fk32(&x.map(|v| v as f32)), &b.to_f32());
    assert!(f32_err < 1e-5, "f32 FK error {f32_err}");
    assert!(c.reduce(&[(7, 0.0)]).is_err());
    assert!(c.reduce(&[(1, f64::NAN)]).is_err());
    assert!(
        c.reduce(&(1..=6).map(|j| (j, 0.0)).collect::<Vec<_>>())
            .is_err()
    );
    let _ = PI;
}
