//! Partial poses: per-axis tolerances in the target's frame (`--tol`), position-only,
//! and position plus tool axis for a 5-DOF chain. Every check of a returned solution
//! is made again here from its joints, with the chain's own FK.

use crate::support::{Rng, gpu, random_targets};
use antik_core::colony::{Colony, StopRule};
use antik_core::kernel::{CpuBackend, Kernel, WalkOutput};
use antik_core::math::Iso;
use antik_core::pose_error::{Tolerance, axis_errors};
use antik_core::robot::builtin;
use antik_core::solve::{SolveOptions, solve_batch};

const INF: f64 = f64::INFINITY;

/// A uniformly random rotation (a normalised Gaussian quaternion) at `p`.
fn random_orientation(rng: &mut Rng, p: [f64; 3]) -> Iso {
    let g = |r: &mut Rng| {
        // Box–Muller
        let (u, v) = (r.f64().max(1e-300), r.f64());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let q = [g(rng), g(rng), g(rng), g(rng)];
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut t = Iso::from_quat(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
    t.t = p;
    t
}

#[test]
fn axis_errors_of_a_known_offset() {
    // The tool is the target moved by d (in the target's frame), turned about the
    // target's z by 3.1 rad and tilted about x by 0.01 rad.
    let target = Iso::trans(0.3, -0.2, 0.5).mul(&Iso::rot_z(0.7).mul(&Iso::rot_y(0.4)));
    let d = [0.01, -0.02, 0.03];
    let tool = target
        .mul(&Iso::trans(d[0], d[1], d[2]))
        .mul(&Iso::rot_z(3.1).mul(&Iso::rot_x(0.01)));
    // Tool axis z free: the rotation part is the swing of the z axes, 0.01 rad.
    let e = axis_errors(&tool, &target, &[1e-5, 1e-5, 1e-5, 1e-4, 1e-4, INF]);
    for k in 0..3 {
        assert!(
            (e[k] + d[k]).abs() < 1e-12,
            "position component {k}: {}",
            e[k]
        );
    }
    let swing = (e[3] * e[3] + e[4] * e[4]).sqrt();
    assert!((swing - 0.01).abs() < 1e-12, "swing {swing}");
    assert!(e[5].abs() < 1e-15);
    // Position only: the reported rotation error is 0, the position error |d|.
    let (pe, re, met) = Tolerance::position_only(1e-5).check(&tool, &target);
    assert!((pe - (d.iter().map(|v| v * v).sum::<f64>()).sqrt()).abs() < 1e-12);
    assert_eq!(re, 0.0);
    assert!(!met);
    // Within per-axis bounds wide enough on each axis, and not when one is tighter.
    let wide = Tolerance::Axes([0.011, 0.021, 0.031, 0.011, 0.011, INF]);
    assert!(wide.check(&tool, &target).2);
    let tight = Tolerance::Axes([0.011, 0.019, 0.031, 0.011, 0.011, INF]);
    assert!(!tight.check(&tool, &target).2);
    // All axes constrained: the rotation part is the full rotation vector, of angle
    // ≈ 3.1 rad (in (3.09, 3.11)).
    let all = axis_errors(&tool, &target, &[1.0; 6]);
    let angle = (all[3] * all[3] + all[4] * all[4] + all[5] * all[5]).sqrt();
    assert!((angle - 3.1).abs() < 0.01, "angle {angle}");
}

#[test]
fn position_only_reaches_every_reachable_position() {
    // Positions from FK of random joints, with a random orientation the arm need not
    // reach: every position is solved, whatever the orientation asks.
    for robot in [
        "paper", "puma560", "stanford", "kr5", "irb140", "ur5", "panda", "lwr4",
    ] {
        let chain = builtin(robot).unwrap();
        let free = chain.reduce(&[]).unwrap();
        let (_, poses) = random_targets(&chain, 150, 31);
        let mut rng = Rng(9);
        let targets: Vec<Iso> = poses
            .iter()
            .map(|t| random_orientation(&mut rng, t.t))
            .collect();
        let opts = SolveOptions {
            axes: Some([1e-5, 1e-5, 1e-5, INF, INF, INF]),
            ..SolveOptions::new()
        };
        let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
        for (p, o) in out.iter().enumerate() {
            assert!(o.converged(), "{robot} pose {p}: {:?}", o.solutions[0]);
            let q = &o.solutions[0].q;
            for (k, j) in chain.joints.iter().enumerate() {
                assert!(
                    q[k] >= j.limits[0] && q[k] <= j.limits[1],
                    "{robot} pose {p} joint {k}"
                );
            }
            let t = chain.fk(q);
            for k in 0..3 {
                // per axis in the target frame: a box of 1e-5 (norm ≤ √3·1e-5)
                let d = (t.t[k] - targets[p].t[k]).abs();
                assert!(d < 1.8e-5, "{robot} pose {p}: position off by {d}");
            }
            assert_eq!(o.solutions[0].rot_err, 0.0, "no constrained rotation axis");
        }
    }
}

#[test]
fn a_five_dof_chain_reaches_position_and_tool_axis() {
    // PUMA 560 with its wrist roll held: five joints for a position and the tool's z
    // axis (the rotation about it free). The targets come from FK of random joints,
    // the wrist roll included, so each is reachable in position and tool axis only.
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[(6, 0.3)]).unwrap();
    let (_, targets) = random_targets(&chain, 300, 12);
    let opts = SolveOptions {
        axes: Some([1e-5, 1e-5, 1e-5, 1e-4, 1e-4, INF]),
        ..SolveOptions::new()
    };
    let out = solve_batch(&free, &targets, &opts, &mut CpuBackend::new()).unwrap();
    let mut twists = 0;
    for (p, o) in out.iter().enumerate() {
        assert!(o.converged(), "pose {p}: {:?}", o.solutions[0]);
        let q = &o.solutions[0].q;
        assert_eq!(q[5], 0.3, "the held joint stays");
        let (t, g) = (chain.fk(q), &targets[p]);
        let dz: f64 = (0..3).map(|i| t.r[i][2] * g.r[i][2]).sum();
        assert!(
            dz.clamp(-1.0, 1.0).acos() < 1.5e-4,
            "pose {p}: tool axis off"
        );
        let dp: f64 = (0..3)
            .map(|i| (t.t[i] - g.t[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(dp < 1.8e-5, "pose {p}: position off by {dp}");
        // how often the free twist is large: the case the swing error is for
        let dx: f64 = (0..3).map(|i| t.r[i][0] * g.r[i][0]).sum();
        twists += (dx < -0.5) as usize;
    }
    assert!(
        twists > 30,
        "some targets need a twist beyond 2π/3 ({twists})"
    );
    // The whole pose is out of reach for most of these targets.
    let full = solve_batch(
        &free,
        &targets[..50],
        &SolveOptions::new(),
        &mut CpuBackend::new(),
    )
    .unwrap();
    assert!(full.iter().filter(|o| o.converged()).count() < 10);
}

fn walk(b: &mut dyn Kernel, c: &Colony, pher: &[f32], active: &[u32]) -> WalkOutput {
    b.prepare(c.spec().clone()).unwrap();
    let mut out = WalkOutput::default();
    b.walk(pher, active, 1, &mut out).unwrap();
    out
}

#[test]
fn gpu_partial_poses_match_the_cpu() {
    let Some(mut g) = gpu() else { return };
    let chain = builtin("puma560").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let (_, targets) = random_targets(&chain, 40, 3);
    for tol in [
        Tolerance::position_only(1e-5),
        Tolerance::Axes([1e-5, 1e-5, 1e-5, 1e-4, INF, 1e-4]),
        Tolerance::Axes([1e-5, INF, 1e-5, INF, 1e-4, INF]),
    ] {
        for local_steps in [0, 16] {
            let params = antik_core::colony::ColonyParams {
                local_steps,
                ..SolveOptions::new().colony
            };
            let c = Colony::new(
                params,
                free.clone(),
                targets.clone(),
                7,
                StopRule::default(),
            )
            .unwrap()
            .with_tolerance(&tol);
            let mut r = Rng(4);
            let pher: Vec<f32> = (0..c.spec().table_len() * 40)
                .map(|_| (0.01 + r.f64()) as f32)
                .collect();
            let active: Vec<u32> = (0..40).collect();
            let a = walk(&mut CpuBackend::new(), &c, &pher, &active);
            let b = walk(&mut g, &c, &pher, &active);
            assert_eq!(a.paths, b.paths, "{tol:?}: walked digits differ");
            if local_steps == 0 {
                for (i, (x, y)) in a.score.iter().zip(&b.score).enumerate() {
                    assert!(
                        (x.err - y.err).abs() <= 2e-5 * x.err.max(1.0),
                        "{tol:?} ant {i}: masked error {} vs {}",
                        x.err,
                        y.err
                    );
                }
            } else {
                let done = c.spec().ls_done.max(1e-10);
                let hit =
                    |s: &antik_core::kernel::spec::AntScore| s.pos * s.pos + s.rot * s.rot < done;
                let same = a
                    .score
                    .iter()
                    .zip(&b.score)
                    .filter(|(x, y)| hit(x) == hit(y))
                    .count();
                let hits = a.score.iter().filter(|x| hit(x)).count();
                assert!(
                    same * 100 >= a.score.len() * 95,
                    "{tol:?}: hits agree on {same}"
                );
                assert!(hits * 4 > a.score.len(), "{tol:?}: ants converge ({hits})");
            }
        }
    }
}
